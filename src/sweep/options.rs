//! A config's `[options]` read as its task's: each option by name, once, with
//! its range, every error at the option's line and key; options the task does
//! not take are errors.

use super::boundary::BoundarySearch;
use super::config::{Config, Scalar};
use super::task::{Task, TaskSpec};
use crate::branch::BranchSettings;
use crate::commands::{OptimumOptions, RelaxOptions, ThresholdOptions};
use crate::diagnostics::{Location, error_at, error_at_location};
use crate::error::{Error, Result};
use crate::minimize::{DEFAULT_STEP_TOL, DEFAULT_TOL, Method, Settings};
use crate::params::REAL_PARAMETERS;

/// Reads the options of a task by name, each once, with the file's location in
/// every error; unknown options are errors.
struct Opts<'a> {
    c: &'a Config,
    known: &'static [&'static str],
}

impl<'a> Opts<'a> {
    fn new(c: &'a Config, known: &'static [&'static str]) -> Result<Self> {
        for (k, _, loc) in &c.options {
            if !known.contains(&k.as_str()) {
                return Err(error_at_location(
                    &c.source,
                    *loc,
                    k,
                    format!(
                        "'{k}' is not an option of task {}: expected one of {}",
                        c.task.name(),
                        if known.is_empty() {
                            "(none)".to_string()
                        } else {
                            known.join(", ")
                        }
                    ),
                ));
            }
        }
        Ok(Opts { c, known })
    }

    /// An error about the whole config (no option's line): at its start.
    fn err(&self, key: &str, msg: String) -> Error {
        error_at(&self.c.source, &self.c.text, 0, key, msg)
    }

    fn get(&self, name: &str) -> Option<(&Scalar, &Location)> {
        debug_assert!(self.known.contains(&name));
        self.c
            .options
            .iter()
            .find(|(k, _, _)| k == name)
            .map(|(_, s, l)| (s, l))
    }

    fn bad(&self, name: &str, loc: &Location, s: &Scalar, range: &str) -> Error {
        error_at_location(
            &self.c.source,
            *loc,
            name,
            format!("{} is out of range: {range}", s.cell()),
        )
    }

    fn f64(&self, name: &str, default: f64, ok: impl Fn(f64) -> bool, range: &str) -> Result<f64> {
        match self.get(name) {
            None => Ok(default),
            Some((s, l)) => s
                .as_f64()
                .filter(|v| v.is_finite() && ok(*v))
                .ok_or_else(|| self.bad(name, l, s, range)),
        }
    }

    fn opt_f64(&self, name: &str, ok: impl Fn(f64) -> bool, range: &str) -> Result<Option<f64>> {
        match self.get(name) {
            None => Ok(None),
            Some(_) => Ok(Some(self.f64(name, 0.0, ok, range)?)),
        }
    }

    fn opt_usize(&self, name: &str, min: i64) -> Result<Option<usize>> {
        match self.get(name) {
            None => Ok(None),
            Some((s, l)) => s
                .as_int()
                .filter(|&v| v >= min)
                .map(|v| Some(v as usize))
                .ok_or_else(|| self.bad(name, l, s, &format!("an integer >= {min}"))),
        }
    }

    fn string(&self, name: &str, default: &str, allowed: &[&str]) -> Result<String> {
        match self.get(name) {
            None => Ok(default.into()),
            Some((Scalar::Str(v), _)) if allowed.contains(&v.as_str()) => Ok(v.clone()),
            Some((s, l)) => Err(self.bad(name, l, s, &format!("one of {}", allowed.join(", ")))),
        }
    }

    fn flag(&self, name: &str) -> Result<bool> {
        match self.get(name) {
            None => Ok(false),
            Some((Scalar::Bool(b), _)) => Ok(*b),
            Some((s, l)) => Err(self.bad(name, l, s, "true or false")),
        }
    }

    fn required_f64(&self, name: &str, range: &str) -> Result<f64> {
        match self.get(name) {
            Some((s, l)) => s
                .as_f64()
                .filter(|v| v.is_finite())
                .ok_or_else(|| self.bad(name, l, s, range)),
            None => Err(self.err(
                name,
                format!(
                    "task {} needs [options] {name} ({range})",
                    self.c.task.name()
                ),
            )),
        }
    }

    /// An error at option `name`'s line (it is given).
    fn at(&self, name: &str, msg: String) -> Error {
        let (_, l) = self.get(name).expect("the option is given");
        error_at_location(&self.c.source, *l, name, msg)
    }
}

fn method(name: &str) -> Method {
    match name {
        "fire" => Method::Fire,
        "gd" => Method::Gd,
        _ => Method::Newton,
    }
}

/// The task of `c` with its options checked.
pub(super) fn task_spec(c: &Config) -> Result<TaskSpec> {
    Ok(match c.task {
        Task::Threshold => {
            let o = Opts::new(
                c,
                &[
                    "mode",
                    "all_modes",
                    "method",
                    "at_optimum",
                    "min_cells",
                    "threshold_only",
                ],
            )?;
            let floor = o.opt_usize("min_cells", 3)?;
            let at_optimum = o.flag("at_optimum")?;
            if floor.is_some() && !at_optimum {
                return Err(o.at(
                    "min_cells",
                    "min_cells bounds N_opt from below: only with at_optimum = true".into(),
                ));
            }
            TaskSpec::Threshold {
                options: ThresholdOptions {
                    mode: o.opt_usize("mode", 1)?.unwrap_or(1),
                    all_modes: o.flag("all_modes")?,
                    by_relaxation: o.string("method", "bloch", &["bloch", "relax"])? == "relax",
                    threshold_only: o.flag("threshold_only")?,
                },
                at_optimum: at_optimum.then_some(floor.unwrap_or(3)),
            }
        }
        Task::Optimum => {
            let o = Opts::new(c, &["n_min", "n_max", "box_cells", "delta_above_threshold"])?;
            TaskSpec::Optimum {
                options: OptimumOptions {
                    n_min: o.opt_usize("n_min", 3)?,
                    n_max: o.opt_usize("n_max", 5)?,
                    box_cells: o.opt_usize("box_cells", 3)?,
                },
                delta_above_threshold: o.flag("delta_above_threshold")?,
            }
        }
        Task::Relax => {
            let o = Opts::new(
                c,
                &[
                    "perturb", "harmonic", "noise", "seed", "method", "tol", "step_tol", "max_iter",
                ],
            )?;
            let m = method(&o.string("method", "newton", &["newton", "fire", "gd"])?);
            let pos = |v: f64| v > 0.0;
            TaskSpec::Relax {
                options: RelaxOptions {
                    perturb: o.f64(
                        "perturb",
                        crate::relax::START_AMPLITUDE,
                        |_| true,
                        "a number",
                    )?,
                    harmonic: o.opt_usize("harmonic", 1)?.unwrap_or(1),
                    noise: o.f64("noise", 0.0, |_| true, "a number")?,
                    seed: o.opt_usize("seed", 0)?.unwrap_or(0) as u64,
                    method: m,
                    settings: Settings {
                        tol: o.f64("tol", DEFAULT_TOL, pos, "a positive number")?,
                        step_tol: o.f64("step_tol", DEFAULT_STEP_TOL, pos, "a positive number")?,
                        max_iter: o.opt_usize("max_iter", 1)?.unwrap_or(m.default_max_iter()),
                    },
                },
            }
        }
        Task::Branch => {
            let o = Opts::new(
                c,
                &[
                    "strain_max",
                    "span",
                    "first_step",
                    "max_points",
                    "tol",
                    "step_tol",
                ],
            )?;
            // the end: a strain, or a span past each point's own threshold
            let span = o.opt_f64("span", |v| v > 0.0, "a positive number")?;
            let end = match (span, o.get("strain_max")) {
                (Some(_), Some(_)) => {
                    return Err(o.at(
                        "strain_max",
                        "give strain_max or span (the end at eps_c + span |eps_c|), not both"
                            .into(),
                    ));
                }
                (Some(_), None) => 1.0,
                (None, _) => o.required_f64(
                    "strain_max",
                    "eps_c < strain_max < 1, or span > 0 for eps_c + span |eps_c|",
                )?,
            };
            let d = BranchSettings::new(end);
            let pos = |v: f64| v > 0.0;
            TaskSpec::Branch {
                settings: BranchSettings {
                    first_step: o.f64(
                        "first_step",
                        d.first_step,
                        |v| v > 0.0 && v < 0.5,
                        "0 < first_step < 0.5",
                    )?,
                    max_points: o.opt_usize("max_points", 3)?.unwrap_or(d.max_points),
                    tol: o.f64("tol", d.tol, pos, "a positive number")?,
                    step_tol: o.f64("step_tol", d.step_tol, pos, "a positive number")?,
                    ..d
                },
                span,
            }
        }
        Task::Theory => {
            let o = Opts::new(c, &["length"])?;
            TaskSpec::Theory {
                length: o.opt_f64("length", |v| v > 0.0, "a positive number")?,
            }
        }
        Task::Boundary => boundary(c)?,
        Task::RingThreshold => {
            let o = Opts::new(
                c,
                &[
                    "apical",
                    "lumen_pressure",
                    "environment_stiffness",
                    "environment_model",
                    "environment_poisson",
                    "control",
                    "strip_limit",
                ],
            )?;
            let k = o.f64("environment_stiffness", 0.0, |v| v >= 0.0, "a number >= 0")?;
            let control = o.string(
                "control",
                if k > 0.0 { "strain" } else { "pressure" },
                &["pressure", "strain"],
            )?;
            let strip_limit = o.flag("strip_limit")?;
            if (control == "strain" || strip_limit) && k == 0.0 {
                return Err(o.err(
                    "environment_stiffness",
                    "a ring's strain (and its strip limit) is the environment's: give \
                     environment_stiffness > 0"
                        .into(),
                ));
            }
            let model = o.string("environment_model", "winkler", &["winkler", "elastic"])?;
            let poisson = o.opt_f64(
                "environment_poisson",
                |v| (0.0..0.5).contains(&v),
                "0 <= environment_poisson < 0.5 (with environment_model elastic)",
            )?;
            if poisson.is_some() && model != "elastic" {
                return Err(o.err(
                    "environment_poisson",
                    "only with environment_model = \"elastic\"".into(),
                ));
            }
            if model == "elastic" && k == 0.0 {
                return Err(o.err(
                    "environment_model",
                    "elastic needs environment_stiffness K > 0".into(),
                ));
            }
            TaskSpec::RingThreshold {
                apical: crate::params::Apical::parse(&o.string(
                    "apical",
                    "inside",
                    &["inside", "outside"],
                )?)?,
                lumen_pressure: o.f64("lumen_pressure", 0.0, f64::is_finite, "a number")?,
                environment_stiffness: k,
                environment_model: crate::params::EnvironmentModel::parse(&model)?,
                environment_poisson: poisson,
                control: crate::stability::ring::RingControl::parse(&control)?,
                strip_limit,
            }
        }
        Task::Inversion => {
            let o = Opts::new(c, &["from", "to", "xtol"])?;
            let from = o.f64("from", -0.2, |_| true, "a number")?;
            let to = o.f64("to", 0.6, |v| v > from, "a number above from")?;
            let xtol = o.f64("xtol", 1e-12, |v| v > 0.0, "a positive number")?;
            TaskSpec::Inversion { from, to, xtol }
        }
    })
}

/// The `boundary` task: the inner task (threshold, optimum or theory, with its
/// defaults and the optimum's scan range), its column and the search.
fn boundary(c: &Config) -> Result<TaskSpec> {
    let o = Opts::new(
        c,
        &[
            "of", "column", "along", "from", "to", "xtol", "test", "n_min", "n_max",
        ],
    )?;
    let sign = o.string("test", "value", &["value", "sign"])? == "sign";
    let of = o.string("of", "optimum", &["threshold", "optimum", "theory"])?;
    let inner = match of.as_str() {
        "threshold" => TaskSpec::Threshold {
            options: Default::default(),
            at_optimum: None,
        },
        "theory" => TaskSpec::Theory { length: None },
        _ => TaskSpec::Optimum {
            options: OptimumOptions {
                n_min: o.opt_usize("n_min", 3)?,
                n_max: o.opt_usize("n_max", 5)?,
                box_cells: None,
            },
            delta_above_threshold: false,
        },
    };
    let columns = inner.columns();
    let column = o.string(
        "column",
        "regime",
        &columns.iter().map(String::as_str).collect::<Vec<_>>(),
    )?;
    let along = o.string("along", "delta", REAL_PARAMETERS)?;
    if c.input_names().contains(&along) {
        return Err(o.err(
            &along,
            format!("the boundary's parameter {along} may not be fixed or swept as well"),
        ));
    }
    let from = o.f64("from", 0.0, |_| true, "a number")?;
    let to = o.f64("to", 1.0, |_| true, "a number")?;
    let xtol = o.f64(
        "xtol",
        1e-4 * (to - from).abs().max(1e-300),
        |v| v > 0.0,
        "a positive number",
    )?;
    if from == to {
        return Err(o.err("to", "from and to must differ".into()));
    }
    Ok(TaskSpec::Boundary {
        inner: Box::new(inner),
        search: BoundarySearch {
            column,
            along,
            from,
            to,
            xtol,
            sign,
        },
    })
}
