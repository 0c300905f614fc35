//! The tasks a sweep runs at each point ([`Task`], their names listed once),
//! each with its checked options ([`TaskSpec`]), its result's type and so its
//! CSV columns ([`TaskSpec::columns`]: the [`Columns`] of that type), and its
//! run: the command's computation ([`crate::commands`]) as JSON.

use super::boundary::{BoundaryResult, BoundarySearch};
use super::cells::cell;
use crate::branch::{Branch, BranchSettings, branch};
use crate::commands::{
    self, OptimumOptions, OptimumReport, RelaxOptions, TheoryReport, ThresholdOptions,
    ThresholdReport,
};
use crate::error::{Error, Result};
use crate::params::{Apical, Params, RingParams};
use crate::relax::Relaxed;
use crate::schema::Columns;
use crate::stability::ring::{RingControl, RingThreshold, ring_threshold};
use serde::Serialize;
use serde_json::Value;

/// The tasks a sweep can run, by the name a config gives them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Task {
    /// `threshold`: the critical strain of the box (or of the optimal box).
    Threshold,
    /// `optimum`: the optimal wavelength over N.
    Optimum,
    /// `relax`: a certified relaxation.
    Relax,
    /// `branch`: the buckled branch from the threshold.
    Branch,
    /// `theory`: the continuum theory's closed forms.
    Theory,
    /// `boundary`: where another task's output changes along a parameter.
    Boundary,
    /// `inversion`: the phase inversion Delta_i at the optimal wavenumber.
    Inversion,
    /// `ring_threshold`: the threshold of a ring of the point's cells.
    RingThreshold,
}

impl Task {
    /// Every task, in the order messages list them.
    pub const ALL: [Task; 8] = [
        Task::Threshold,
        Task::Optimum,
        Task::Relax,
        Task::Branch,
        Task::Theory,
        Task::Boundary,
        Task::Inversion,
        Task::RingThreshold,
    ];

    /// Its name in a config (`task = "..."`).
    pub fn name(self) -> &'static str {
        match self {
            Task::Threshold => "threshold",
            Task::Optimum => "optimum",
            Task::Relax => "relax",
            Task::Branch => "branch",
            Task::Theory => "theory",
            Task::Boundary => "boundary",
            Task::Inversion => "inversion",
            Task::RingThreshold => "ring_threshold",
        }
    }

    /// The task called `name`.
    ///
    /// ```
    /// use epiflex::sweep::Task;
    /// assert_eq!(Task::from_name("optimum"), Some(Task::Optimum));
    /// assert_eq!(Task::from_name("optimium"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Task> {
        Task::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The names, comma-separated (for messages).
    pub fn names() -> String {
        Task::ALL.map(Task::name).join(", ")
    }
}

/// A task with its checked options.
#[derive(Debug, Clone)]
pub enum TaskSpec {
    /// The threshold of the box, or of the box of the optimal wavelength.
    Threshold {
        options: ThresholdOptions,
        /// In the box of the optimum's N_opt, at least this many cells, where given.
        at_optimum: Option<usize>,
    },
    /// The optimal wavelength.
    Optimum {
        options: OptimumOptions,
        /// Whether the swept Delta is an offset above the model's own wrinkling
        /// threshold Delta_c.
        delta_above_threshold: bool,
    },
    /// A relaxation from the options' start.
    Relax { options: RelaxOptions },
    /// The buckled branch.
    Branch {
        settings: BranchSettings,
        /// The end as a span past the threshold (strain_max = eps_c + span
        /// |eps_c| at each point), where given.
        span: Option<f64>,
    },
    /// The continuum theory at a tissue length (default N w0).
    Theory { length: Option<f64> },
    /// Where a column of an inner task changes along a parameter.
    Boundary {
        inner: Box<TaskSpec>,
        search: BoundarySearch,
    },
    /// The phase inversion Delta_i at the optimal wavenumber of Delta = 0: the
    /// bracket [from, to] of Delta and the tolerance.
    Inversion { from: f64, to: f64, xtol: f64 },
    /// The threshold of a ring whose cells are the point's (docs/model.md,
    /// "Stability of the circle"), with the ring's own parameters and control;
    /// with `strip_limit`, beside the strip of the same N on a foundation of the
    /// environment's stiffness.
    RingThreshold {
        apical: Apical,
        lumen_pressure: f64,
        environment_stiffness: f64,
        environment_model: crate::params::EnvironmentModel,
        environment_poisson: Option<f64>,
        control: RingControl,
        strip_limit: bool,
    },
}

/// The `ring_threshold` task's row: the ring's threshold and, with
/// `strip_limit`, the strip's of the same N on a Winkler foundation of the
/// environment's stiffness k (every mode m, K_bar = k) or, for an elastic
/// continuum, on the half-space of its K, and the ring's excess
/// eps_c / eps_c(strip) - 1, which falls as 1/R^2 (Winkler) or 1/R (elastic)
/// (docs/model.md, "Stability of the circle", "A ring's environment").
#[derive(Debug, Clone, Serialize, Columns)]
pub struct RingThresholdRow {
    /// The ring's threshold.
    #[serde(flatten)]
    pub threshold: RingThreshold,
    /// The strip's eps_c.
    pub strip_eps_c: Option<f64>,
    /// The strip's first unstable mode m (wavelength N / m cells).
    pub strip_mode: Option<usize>,
    /// eps_c(ring) / eps_c(strip) - 1.
    pub strip_excess: Option<f64>,
}

/// The `threshold` task's row: the command's, and N_opt where the box is the
/// optimum's.
#[derive(Debug, Clone, Serialize, Columns)]
pub struct ThresholdRow {
    /// What `threshold` reports.
    #[serde(flatten)]
    pub report: ThresholdReport,
    /// The box of the optimal wavelength the threshold is of (at_optimum).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n_opt: Option<usize>,
}

/// The `optimum` task's row with `delta_above_threshold`: the command's at
/// Delta = Delta_c + the swept offset.
#[derive(Debug, Clone, Serialize, Columns)]
pub struct AboveThreshold {
    /// What `optimum` reports at the Delta used.
    #[serde(flatten)]
    pub report: OptimumReport,
    /// The model's own wrinkling threshold Delta_c.
    pub delta_c: f64,
    /// The Delta the optimum is of.
    pub delta_used: f64,
}

/// The phase inversion of Fig 3B.
#[derive(Debug, Clone, Copy, Serialize, Columns)]
pub struct Inversion {
    /// The Delta where tau changes sign.
    pub delta_i: f64,
    /// The wavenumber it is sought at: the continuous optimum of Delta = 0.
    pub q0: f64,
    /// Bisection steps.
    pub evaluations: usize,
}

/// A result as JSON (string keys only: serialisation cannot fail).
fn json(x: &impl Serialize) -> Value {
    serde_json::to_value(x).expect("a result serialises to JSON")
}

impl TaskSpec {
    /// The output columns: the leaves of the result's JSON, its parameters
    /// apart (the inputs are columns already).
    pub fn columns(&self) -> Vec<String> {
        match self {
            TaskSpec::Threshold { .. } => ThresholdRow::column_names(),
            TaskSpec::Optimum {
                delta_above_threshold: false,
                ..
            } => OptimumReport::column_names(),
            TaskSpec::Optimum {
                delta_above_threshold: true,
                ..
            } => AboveThreshold::column_names(),
            TaskSpec::Relax { .. } => Relaxed::column_names(),
            TaskSpec::Branch { .. } => Branch::column_names(),
            TaskSpec::Theory { .. } => TheoryReport::column_names(),
            TaskSpec::Boundary { .. } => BoundaryResult::column_names(),
            TaskSpec::Inversion { .. } => Inversion::column_names(),
            TaskSpec::RingThreshold { .. } => RingThresholdRow::column_names(),
        }
    }

    /// The task's JSON at one point.
    pub fn run(&self, p: &Params) -> Result<Value> {
        match self {
            TaskSpec::Threshold {
                options,
                at_optimum: None,
            } => Ok(json(&ThresholdRow {
                report: commands::threshold(p, options)?,
                n_opt: None,
            })),
            // in the box of the optimal wavelength: N_opt of the default range, at
            // least `floor` cells
            TaskSpec::Threshold {
                options,
                at_optimum: Some(floor),
            } => {
                let n = crate::stability::optimum(p, None)?.n_opt.max(*floor);
                Ok(json(&ThresholdRow {
                    report: commands::threshold(&Params { n_cells: n, ..*p }, options)?,
                    n_opt: Some(n),
                }))
            }
            TaskSpec::Optimum {
                options,
                delta_above_threshold: false,
            } => Ok(json(&commands::optimum(p, options)?)),
            TaskSpec::Optimum {
                options,
                delta_above_threshold: true,
            } => Ok(json(&above_threshold(p, options)?)),
            TaskSpec::Relax { options } => Ok(json(&commands::relax(p, options)?)),
            TaskSpec::Branch { settings, span } => {
                let s = match span {
                    Some(f) => {
                        let ec = crate::stability::threshold(p, 1, None)?.eps_c;
                        BranchSettings {
                            strain_max: ec + f * ec.abs(),
                            ..*settings
                        }
                    }
                    None => *settings,
                };
                Ok(json(&branch(p, &s, &mut |_| {})?))
            }
            TaskSpec::Theory { length } => Ok(json(&commands::theory(p, *length)?)),
            TaskSpec::Boundary { inner, search } => {
                let r = search.run(p, |q| Ok(cell(&inner.run(q)?, &search.column)))?;
                Ok(json(&r))
            }
            TaskSpec::Inversion { from, to, xtol } => Ok(json(&inversion(p, *from, *to, *xtol)?)),
            TaskSpec::RingThreshold {
                apical,
                lumen_pressure,
                environment_stiffness,
                environment_model,
                environment_poisson,
                control,
                strip_limit,
            } => {
                let r = RingParams {
                    lumen_pressure: *lumen_pressure,
                    environment_stiffness: *environment_stiffness,
                    environment_model: *environment_model,
                    environment_poisson: *environment_poisson,
                    ..RingParams::new(*p, *apical)
                };
                let threshold = ring_threshold(&r, *control)?;
                let strip = if *strip_limit {
                    let mut q = Params { strain: 0.0, ..*p };
                    // Winkler springs k: the strip's K_bar = k; an elastic
                    // continuum K: the strip's half-space of the same K
                    if r.elastic_environment() {
                        q.stroma = crate::params::Stroma::HalfSpace;
                        q.stroma_modulus = *environment_stiffness;
                    } else {
                        q.stroma_modulus = environment_stiffness / q.q1();
                    }
                    let t = crate::stability::first_unstable_mode(&q)?;
                    Some((t.eps_c, t.mode))
                } else {
                    None
                };
                let excess = strip.and_then(|(e, _)| threshold.eps_c.map(|r| r / e - 1.0));
                Ok(json(&RingThresholdRow {
                    threshold,
                    strip_eps_c: strip.map(|s| s.0),
                    strip_mode: strip.map(|s| s.1),
                    strip_excess: excess,
                }))
            }
        }
    }
}

/// The `optimum` task with `delta_above_threshold`: p's Delta is an offset above
/// the model's own Delta_c ([`model_delta_c`]).
pub(crate) fn above_threshold(p: &Params, o: &OptimumOptions) -> Result<AboveThreshold> {
    let dc = model_delta_c(p)?;
    let q = Params {
        delta: dc + p.delta,
        ..*p
    };
    q.validate()?;
    Ok(AboveThreshold {
        report: commands::optimum(&q, o)?,
        delta_c: dc,
        delta_used: q.delta,
    })
}

/// The model's wrinkling threshold Delta_c > 0 at the parameters of `p` (Delta
/// apart): where eps_c of a long box (200 cells, q = 2 pi / (200 w0)) changes
/// sign, by bisection within 0.3 of the theory's sqrt(2 (1 + 4B)), to 1e-9.
pub(crate) fn model_delta_c(p: &Params) -> Result<f64> {
    if p.stroma_modulus > 0.0 {
        return Err(Error::InvalidParameter {
            name: "stroma_modulus",
            value: p.stroma_modulus.to_string(),
            range: "0 with delta_above_threshold (on a stroma every Delta wrinkles)".into(),
        });
    }
    let long = Params { n_cells: 200, ..*p };
    let f = |d: f64| -> Result<f64> {
        Ok(crate::stability::threshold(&Params { delta: d, ..long }, 1, None)?.eps_c)
    };
    let dc = crate::theory::delta_c(p.bm_rigidity);
    let (lo, hi) = (dc - 0.3, (dc + 0.3).min(0.999 * p.gamma));
    Ok(crate::numeric::bisect(f, lo, hi, 0.0, 30)?.0)
}

/// The phase inversion of Fig 3B: the Delta in [from, to] where tau of the
/// critical mode at q0 (the continuous optimal wavenumber of the same tissue at
/// Delta = 0) changes sign, by bisection to `xtol`. Above it the modulation is
/// anti-phase (tau < 0), below in phase.
pub(crate) fn inversion(p: &Params, from: f64, to: f64, xtol: f64) -> Result<Inversion> {
    let q0 = crate::stability::optimum(&Params { delta: 0.0, ..*p }, None)?
        .q0_continuous
        .ok_or_else(|| {
            Error::NotApplicable(
                "the phase inversion is sought at the optimal wavenumber of Delta = 0, and there \
                 the tissue buckles (no optimum)"
                    .into(),
            )
        })?;
    let tau = |d: f64| -> Result<f64> {
        Ok(
            crate::stability::at_wavenumber(&Params { delta: d, ..*p }, q0)?
                .tau
                .unwrap_or(0.0),
        )
    };
    let (delta_i, evaluations) = crate::numeric::bisect(tau, from, to, xtol, 200)?;
    Ok(Inversion {
        delta_i,
        q0,
        evaluations,
    })
}
