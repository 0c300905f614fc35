//! The tasks a sweep runs at each point, their options, and the CSV columns of
//! their output: the JSON of the command ([`crate::tasks`]) flattened, nested
//! objects as dotted names, lists as JSON text.

use super::config::{Config, Location, Scalar, error_at};
use crate::branch::{BranchSettings, branch};
use crate::error::{Error, Result};
use crate::minimize::{Method, Settings};
use crate::params::Params;
use crate::tasks as t;
use serde_json::Value;

/// A task with its checked options.
#[derive(Debug, Clone)]
pub enum TaskSpec {
    /// The options, and the box as the optimum's N_opt, at least this many cells
    /// (`at_optimum`, `min_cells`), where given.
    Threshold(t::ThresholdOptions, Option<usize>),
    /// The options, and whether the swept Delta is an offset above the model's
    /// own wrinkling threshold Delta_c (`delta_above_threshold`).
    Optimum(t::OptimumOptions, bool),
    Relax(t::RelaxOptions),
    /// The settings, and the end as a span past the threshold (strain_max =
    /// eps_c + span |eps_c| at each point) where given.
    Branch(BranchSettings, Option<f64>),
    Theory(Option<f64>),
    Boundary(super::boundary::BoundarySpec),
    /// The phase inversion Delta_i at the optimal wavenumber of Delta = 0: the
    /// bracket [from, to] of Delta and the tolerance.
    Inversion(f64, f64, f64),
}

/// The output columns of each task (every key its JSON can have, `params`
/// apart: the inputs are columns already).
const THRESHOLD: &[&str] = &[
    "eps_c",
    "mu_c",
    "mu_c_from_strain",
    "q",
    "tau",
    "tau_imag",
    "phase",
    "mode",
    "method",
    "note",
    "first_unstable_mode.mode",
    "first_unstable_mode.eps_c",
    "first_unstable_mode.q",
    "amplitude_slope",
    "bifurcation",
    "n_opt",
];
const OPTIMUM: &[&str] = &[
    "regime",
    "n_opt",
    "q0",
    "q0_continuous",
    "eps_c_continuous",
    "tau_continuous",
    "mu_c_continuous",
    "eps_c",
    "tau",
    "phase",
    "scan",
    "range",
    "search",
    "long_box.box_cells",
    "long_box.mode",
    "long_box.eps_c",
    "long_box.wavelength_cells",
    "long_box.note",
];
const RELAX: &[&str] = &[
    "energy",
    "flat_energy",
    "amplitude",
    "amplitude_error",
    "energy_error",
    "tau",
    "phase",
    "max_force",
    "newton_step",
    "noise_step",
    "min_eigenvalue",
    "lowest_eigenvalues",
    "sliding_stiffness",
    "iterations",
    "converged",
    "certified",
    "continuation",
    "triangular_cells",
    "collapsed_edges",
    "method",
    "load",
    "dominant_mode.m",
    "dominant_mode.amplitude",
    "dominant_mode.tau",
    "dominant_mode.phase",
];
const BRANCH: &[&str] = &[
    "eps_c",
    "mu_c",
    "amplitude_slope",
    "bifurcation",
    "complete",
    "stop",
    "points",
];
const INVERSION: &[&str] = &["delta_i", "q0", "evaluations"];
const THEORY: &[&str] = &[
    "length",
    "h",
    "prediction.instability",
    "prediction.phase",
    "prediction.tau",
    "closed_forms",
    "mu_forms.series.q0",
    "mu_forms.series.mu_at_2pi_over_L",
    "mu_forms.series.eps_at_2pi_over_L",
    "mu_forms.rational.q0",
    "mu_forms.rational.mu_at_2pi_over_L",
    "mu_forms.rational.eps_at_2pi_over_L",
    "mu_forms.polynomial.q0",
    "mu_forms.polynomial.mu_at_2pi_over_L",
    "mu_forms.polynomial.eps_at_2pi_over_L",
];

/// Reads the options of a task by name, each once, with the file's location in
/// every error; unknown options are errors.
pub(crate) struct Opts<'a> {
    c: &'a Config,
    known: &'static [&'static str],
}

impl<'a> Opts<'a> {
    pub(crate) fn new(c: &'a Config, known: &'static [&'static str]) -> Result<Self> {
        for (k, _, loc) in &c.options {
            if !known.contains(&k.as_str()) {
                return Err(Self::err_at(
                    c,
                    loc,
                    k,
                    format!(
                        "'{k}' is not an option of task {}: expected one of {}",
                        c.task,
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

    pub(crate) fn err_at(c: &Config, loc: &Location, key: &str, msg: String) -> Error {
        Error::Config {
            location: format!("{}:{}:{}", c.source, loc.line, loc.column),
            key: key.into(),
            message: msg,
        }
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
        Self::err_at(
            self.c,
            loc,
            name,
            format!("{} is out of range: {range}", s.cell()),
        )
    }

    pub(crate) fn f64(
        &self,
        name: &str,
        default: f64,
        ok: impl Fn(f64) -> bool,
        range: &str,
    ) -> Result<f64> {
        match self.get(name) {
            None => Ok(default),
            Some((s, l)) => s
                .as_f64()
                .filter(|v| v.is_finite() && ok(*v))
                .ok_or_else(|| self.bad(name, l, s, range)),
        }
    }

    pub(crate) fn opt_usize(&self, name: &str, min: i64) -> Result<Option<usize>> {
        match self.get(name) {
            None => Ok(None),
            Some((s, l)) => s
                .as_int()
                .filter(|&v| v >= min)
                .map(|v| Some(v as usize))
                .ok_or_else(|| self.bad(name, l, s, &format!("an integer >= {min}"))),
        }
    }

    pub(crate) fn string(&self, name: &str, default: &str, allowed: &[&str]) -> Result<String> {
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
            None => Err(error_at(
                &self.c.source,
                &self.c.text,
                0,
                name,
                format!("task {} needs [options] {name} ({range})", self.c.task),
            )),
        }
    }
}

fn method(name: &str) -> Method {
    match name {
        "fire" => Method::Fire,
        "gd" => Method::Gd,
        _ => Method::Newton,
    }
}

impl TaskSpec {
    /// The task of `c` with its options checked.
    pub fn new(c: &Config) -> Result<TaskSpec> {
        Ok(match c.task.as_str() {
            "threshold" => {
                let o = Opts::new(
                    c,
                    &["mode", "all_modes", "method", "at_optimum", "min_cells"],
                )?;
                let floor = o.opt_usize("min_cells", 3)?;
                let at_optimum = o.flag("at_optimum")?;
                if floor.is_some() && !at_optimum {
                    let (_, l) = o.get("min_cells").expect("given");
                    return Err(Opts::err_at(
                        c,
                        l,
                        "min_cells",
                        "min_cells bounds N_opt from below: only with at_optimum = true".into(),
                    ));
                }
                TaskSpec::Threshold(
                    t::ThresholdOptions {
                        mode: o.opt_usize("mode", 1)?.unwrap_or(1),
                        all_modes: o.flag("all_modes")?,
                        by_relaxation: o.string("method", "bloch", &["bloch", "relax"])? == "relax",
                    },
                    at_optimum.then_some(floor.unwrap_or(3)),
                )
            }
            "optimum" => {
                let o = Opts::new(c, &["n_min", "n_max", "box_cells", "delta_above_threshold"])?;
                TaskSpec::Optimum(
                    t::OptimumOptions {
                        n_min: o.opt_usize("n_min", 3)?,
                        n_max: o.opt_usize("n_max", 5)?,
                        box_cells: o.opt_usize("box_cells", 3)?,
                    },
                    o.flag("delta_above_threshold")?,
                )
            }
            "relax" => {
                let o = Opts::new(
                    c,
                    &[
                        "perturb", "harmonic", "noise", "seed", "method", "tol", "step_tol",
                        "max_iter",
                    ],
                )?;
                let m = method(&o.string("method", "newton", &["newton", "fire", "gd"])?);
                let pos = |v: f64| v > 0.0;
                TaskSpec::Relax(t::RelaxOptions {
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
                        tol: o.f64(
                            "tol",
                            crate::minimize::DEFAULT_TOL,
                            pos,
                            "a positive number",
                        )?,
                        step_tol: o.f64(
                            "step_tol",
                            crate::minimize::DEFAULT_STEP_TOL,
                            pos,
                            "a positive number",
                        )?,
                        max_iter: o.opt_usize("max_iter", 1)?.unwrap_or(m.default_max_iter()),
                    },
                })
            }
            "branch" => {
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
                let span = match o.get("span") {
                    Some(_) => Some(o.f64("span", 1.0, |v| v > 0.0, "a positive number")?),
                    None => None,
                };
                let end = match (span, o.get("strain_max")) {
                    (Some(_), Some((_, l))) => {
                        return Err(Opts::err_at(
                            c,
                            l,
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
                TaskSpec::Branch(
                    BranchSettings {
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
                )
            }
            "theory" => {
                let o = Opts::new(c, &["length"])?;
                TaskSpec::Theory(match o.get("length") {
                    None => None,
                    Some(_) => Some(o.f64("length", 0.0, |v| v > 0.0, "a positive number")?),
                })
            }
            "boundary" => TaskSpec::Boundary(super::boundary::BoundarySpec::new(c)?),
            "inversion" => {
                let o = Opts::new(c, &["from", "to", "xtol"])?;
                let from = o.f64("from", -0.2, |_| true, "a number")?;
                let to = o.f64("to", 0.6, |v| v > from, "a number above from")?;
                let xtol = o.f64("xtol", 1e-12, |v| v > 0.0, "a positive number")?;
                TaskSpec::Inversion(from, to, xtol)
            }
            other => unreachable!("task {other} checked by the parser"),
        })
    }

    /// The output columns.
    pub fn columns(&self) -> Vec<String> {
        let v: &[&str] = match self {
            TaskSpec::Threshold(..) => THRESHOLD,
            TaskSpec::Optimum(_, false) => OPTIMUM,
            TaskSpec::Optimum(_, true) => {
                let mut v: Vec<String> = OPTIMUM.iter().map(|s| s.to_string()).collect();
                v.extend(["delta_c".to_string(), "delta_used".to_string()]);
                return v;
            }
            TaskSpec::Relax(_) => RELAX,
            TaskSpec::Branch(..) => BRANCH,
            TaskSpec::Theory(_) => THEORY,
            TaskSpec::Inversion(..) => INVERSION,
            TaskSpec::Boundary(b) => return b.columns(),
        };
        v.iter().map(|s| s.to_string()).collect()
    }

    /// The task's JSON at one point.
    pub fn run(&self, p: &Params) -> Result<Value> {
        match self {
            TaskSpec::Threshold(o, None) => Ok(t::threshold(p, o)?.to_json()),
            // in the box of the optimal wavelength: N_opt of the default range, at
            // least `floor` cells
            TaskSpec::Threshold(o, Some(floor)) => {
                let n = crate::stability::optimum(p, None)?.n_opt.max(*floor);
                let mut v = t::threshold(&Params { n_cells: n, ..*p }, o)?.to_json();
                v["n_opt"] = serde_json::json!(n);
                Ok(v)
            }
            TaskSpec::Optimum(o, above) => optimum_json(p, o, *above),
            TaskSpec::Relax(o) => {
                let r = t::relax(p, o)?;
                Ok(t::relax_json(p, &r))
            }
            TaskSpec::Branch(s, span) => {
                let s = match span {
                    Some(f) => {
                        let ec = crate::stability::threshold(p, 1, None)?.eps_c;
                        BranchSettings {
                            strain_max: ec + f * ec.abs(),
                            ..*s
                        }
                    }
                    None => *s,
                };
                let b = branch(p, &s, &mut |_| {})?;
                Ok(t::branch_json(p, &b))
            }
            TaskSpec::Theory(l) => t::theory_json(p, *l),
            TaskSpec::Boundary(b) => b.run(p),
            TaskSpec::Inversion(from, to, xtol) => inversion(p, *from, *to, *xtol),
        }
    }
}

/// The `optimum` task's JSON; with `above`, p's Delta is an offset above the
/// model's own Delta_c ([`model_delta_c`]) and the JSON adds `delta_c` and the
/// Delta used, `delta_used`.
pub(crate) fn optimum_json(p: &Params, o: &t::OptimumOptions, above: bool) -> Result<Value> {
    if !above {
        return Ok(t::optimum(p, o)?.to_json());
    }
    let dc = model_delta_c(p)?;
    let q = Params {
        delta: dc + p.delta,
        ..*p
    };
    q.validate()?;
    let mut v = t::optimum(&q, o)?.to_json();
    v["delta_c"] = serde_json::json!(dc);
    v["delta_used"] = serde_json::json!(q.delta);
    Ok(v)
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
pub(crate) fn inversion(p: &Params, from: f64, to: f64, xtol: f64) -> Result<Value> {
    let q0 = crate::stability::optimum(&Params { delta: 0.0, ..*p }, None)?
        .q0_continuous
        .ok_or_else(|| {
            Error::NotApplicable(
                "the phase inversion is sought at the optimal wavenumber of Delta = 0, and there the tissue buckles (no optimum)".into(),
            )
        })?;
    let tau = |d: f64| -> Result<f64> {
        Ok(
            crate::stability::at_wavenumber(&Params { delta: d, ..*p }, q0)?
                .tau
                .unwrap_or(0.0),
        )
    };
    let (delta_i, n) = crate::numeric::bisect(tau, from, to, xtol, 200)?;
    Ok(serde_json::json!({"delta_i": delta_i, "q0": q0, "evaluations": n}))
}

/// The value at a dotted path of `v`, as a CSV cell: numbers in their shortest
/// exact form, strings as they are, lists and objects as JSON, null as empty.
pub fn cell(v: &Value, path: &str) -> String {
    let mut at = v;
    for key in path.split('.') {
        match at.get(key) {
            Some(x) => at = x,
            None => return String::new(),
        }
    }
    match at {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        Value::Number(n) => n.to_string(),
        Value::Bool(b) => b.to_string(),
        other => other.to_string(),
    }
}

/// The dotted paths of every leaf of `v` (lists are leaves), `params` apart.
pub fn leaves(v: &Value) -> Vec<String> {
    fn go(v: &Value, prefix: &str, out: &mut Vec<String>) {
        if let Value::Object(m) = v {
            for (k, x) in m {
                if prefix.is_empty() && k == "params" {
                    continue;
                }
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                if x.is_object() {
                    go(x, &path, out);
                } else {
                    out.push(path);
                }
            }
        }
    }
    let mut out = Vec::new();
    go(v, "", &mut out);
    out
}
