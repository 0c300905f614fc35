//! The commands' computations and their JSON, written once for the CLI's `--json`
//! and for sweeps ([`crate::sweep`]): a sweep's row holds exactly what the
//! command prints.
//!
//! ```
//! use epiflex::{Params, tasks};
//! let r = tasks::threshold(&Params::new(20), &tasks::ThresholdOptions::default()).unwrap();
//! let v = r.to_json();
//! assert!(v["eps_c"].as_f64().unwrap() > 0.0);
//! assert_eq!(v["bifurcation"], "supercritical");
//! ```

use crate::branch::Branch;
use crate::error::{Error, Result};
use crate::minimize::{Method, Settings};
use crate::params::{Params, Stroma};
use crate::relax::Relaxed;
use crate::stability::{self, Optimum, Threshold, WeaklyNonlinear};
use crate::theory::{MuForm, Theory};
use serde_json::{Value, json};

/// What `threshold` computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThresholdOptions {
    /// Fourier mode m (wavelength N/m cells).
    pub mode: usize,
    /// The first mode to go unstable over all m = 1..N/2 instead.
    pub all_modes: bool,
    /// The paper's protocol (nonlinear relaxations) instead of the Bloch root.
    pub by_relaxation: bool,
}

impl Default for ThresholdOptions {
    fn default() -> Self {
        ThresholdOptions {
            mode: 1,
            all_modes: false,
            by_relaxation: false,
        }
    }
}

/// The threshold of one box with the first unstable mode over all m (where every
/// mode is physical) and the weakly nonlinear coefficient.
#[derive(Debug, Clone)]
pub struct ThresholdReport {
    pub threshold: Threshold,
    pub first: Option<Threshold>,
    pub weakly: WeaklyNonlinear,
    pub note: Option<&'static str>,
}

/// The `threshold` command.
pub fn threshold(p: &Params, o: &ThresholdOptions) -> Result<ThresholdReport> {
    if o.by_relaxation && (o.all_modes || o.mode != 1) {
        return Err(Error::InvalidParameter {
            name: "mode",
            value: o.mode.to_string(),
            range: "1 (the relaxation protocol finds the fundamental mode only)".into(),
        });
    }
    let t = if o.by_relaxation {
        crate::continuation::threshold_by_relaxation(p, None)?
    } else if o.all_modes {
        stability::first_unstable_mode(p)?
    } else {
        stability::threshold(p, o.mode, None)?
    };
    let winkler = p.stroma == Stroma::Winkler;
    let note = (p.stroma_modulus > 0.0 && winkler && (o.all_modes || o.mode != 1))
        .then_some("K > 0: K_bar = K q1 is tuned to m = 1; other modes are not physical");
    let first = if (p.stroma_modulus == 0.0 || !winkler) && !o.all_modes && !o.by_relaxation {
        Some(stability::first_unstable_mode(p)?)
    } else {
        None
    };
    // the weakly nonlinear coefficient of the reported mode (MODEL.md); on the
    // exact root where the protocol's eps_c is an extrapolation
    let weakly = if o.by_relaxation {
        stability::weakly_nonlinear(p, &stability::threshold(p, 1, None)?)?
    } else {
        stability::weakly_nonlinear(p, &t)?
    };
    Ok(ThresholdReport {
        threshold: t,
        first,
        weakly,
        note,
    })
}

/// A threshold's own fields.
pub fn threshold_json(t: &Threshold) -> Value {
    json!({
        "eps_c": t.eps_c, "mu_c": t.mu_c, "mu_c_from_strain": t.mu_c_from_strain, "q": t.q,
        "tau": t.tau, "tau_imag": t.tau_imag, "phase": t.phase, "mode": t.mode,
        "n_cells": t.n_cells, "method": t.method,
    })
}

impl ThresholdReport {
    /// `threshold --json`.
    pub fn to_json(&self) -> Value {
        let mut v = threshold_json(&self.threshold);
        if let Some(n) = self.note {
            v["note"] = json!(n);
        }
        if let Some(f) = &self.first {
            v["first_unstable_mode"] = json!({"mode": f.mode, "eps_c": f.eps_c, "q": f.q});
        }
        v["amplitude_slope"] = json!(self.weakly.amplitude_slope);
        v["bifurcation"] = json!(self.weakly.bifurcation);
        v
    }
}

/// What `optimum` scans.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OptimumOptions {
    pub n_min: Option<usize>,
    pub n_max: Option<usize>,
    /// Also the first unstable mode of one box of this many cells.
    pub box_cells: Option<usize>,
}

/// The optimal wavelength, and the long box's first unstable mode when asked.
#[derive(Debug, Clone)]
pub struct OptimumReport {
    pub optimum: Optimum,
    pub long_box: Option<Value>,
}

/// The `optimum` command.
pub fn optimum(p: &Params, o: &OptimumOptions) -> Result<OptimumReport> {
    let range = match (o.n_min, o.n_max) {
        (None, None) => None,
        (lo, hi) => {
            let (dlo, dhi) = stability::default_range(p);
            Some((lo.unwrap_or(dlo), hi.unwrap_or(dhi)))
        }
    };
    let opt = stability::optimum(p, range)?;
    let long_box = match o.box_cells {
        Some(n) => {
            let t = stability::first_unstable_mode(&Params { n_cells: n, ..*p })?;
            Some(json!({
                "box_cells": n, "mode": t.mode, "eps_c": t.eps_c,
                "wavelength_cells": n as f64 / t.mode as f64,
                "note": if p.stroma == Stroma::Winkler && p.stroma_modulus > 0.0 {
                    "Winkler stroma: K_bar = K q1 is tuned to the long box's m = 1, so its other modes are not physical; use --stroma-model half-space"
                } else { "" },
            }))
        }
        None => None,
    };
    Ok(OptimumReport {
        optimum: opt,
        long_box,
    })
}

impl OptimumReport {
    /// `optimum --json`.
    pub fn to_json(&self) -> Value {
        let o = &self.optimum;
        let mut v = json!({
            "regime": o.regime, "n_opt": o.n_opt, "q0": o.q0, "q0_continuous": o.q0_continuous,
            "eps_c_continuous": o.eps_c_continuous, "tau_continuous": o.tau_continuous,
            "mu_c_continuous": o.mu_c_continuous,
            "eps_c": o.eps_c, "tau": o.tau, "phase": o.phase, "scan": o.scan,
            "range": o.range, "search": o.search,
        });
        if let Some(l) = &self.long_box {
            v["long_box"] = l.clone();
        }
        v
    }
}

/// The start and the minimiser of `relax` (the state from `params`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxOptions {
    pub perturb: f64,
    pub harmonic: usize,
    pub noise: f64,
    pub seed: u64,
    pub method: Method,
    pub settings: Settings,
}

impl Default for RelaxOptions {
    fn default() -> Self {
        RelaxOptions {
            perturb: crate::relax::START_AMPLITUDE,
            harmonic: 1,
            noise: 0.0,
            seed: 0,
            method: Method::Newton,
            settings: Settings::default(),
        }
    }
}

/// The flat state of `p` with the options' undulation and noise.
pub fn relax_start(p: &Params, o: &RelaxOptions) -> Result<crate::Tissue> {
    if o.harmonic < 1 || o.harmonic > p.n_cells / 2 {
        return Err(Error::InvalidParameter {
            name: "harmonic",
            value: o.harmonic.to_string(),
            range: format!("1 <= m <= n_cells / 2 = {}", p.n_cells / 2),
        });
    }
    Ok(crate::Tissue::flat(p)?
        .with_harmonic(o.perturb, o.harmonic)
        .with_noise(o.noise, o.seed))
}

/// The `relax` command without its pictures: a certified minimum or the error.
pub fn relax(p: &Params, o: &RelaxOptions) -> Result<Relaxed> {
    for (name, v) in [("tol", o.settings.tol), ("step_tol", o.settings.step_tol)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::InvalidParameter {
                name,
                value: v.to_string(),
                range: "a positive number".into(),
            });
        }
    }
    let start = relax_start(p, o)?;
    let model = crate::Model::new(p)?;
    crate::continuation::relax(
        &model,
        &start,
        o.method,
        &o.settings,
        &mut crate::minimize::Silent,
    )
}

/// `relax --json` of a relaxation of `params`.
pub fn relax_json(params: &Params, r: &Relaxed) -> Value {
    // the harmonic of the largest basal undulation (m = 1 for a buckle; more for
    // wrinkles in a long box), with its amplitude and tau
    let m = r.tissue.dominant_harmonic();
    let shape = r.tissue.mode_shape_of(m);
    json!({
        "energy": r.energy,
        "flat_energy": r.flat_energy,
        "amplitude": r.amplitude,
        "amplitude_error": r.amplitude_error,
        "energy_error": r.energy_error,
        "tau": r.tau,
        "phase": r.phase,
        "max_force": r.max_force,
        "newton_step": r.newton_step,
        "noise_step": r.noise_step,
        "min_eigenvalue": r.min_eigenvalue,
        "lowest_eigenvalues": r.lowest_eigenvalues,
        "sliding_stiffness": r.sliding_stiffness,
        "iterations": r.iterations,
        "converged": r.converged,
        "certified": r.certified,
        "continuation": r.continuation,
        "triangular_cells": r.triangular_cells,
        "collapsed_edges": r.collapsed_edges,
        "method": r.method,
        "load": r.load,
        "strain": r.strain,
        "dominant_mode": {"m": m, "amplitude": shape.amplitude, "tau": shape.tau, "phase": shape.phase},
        "params": params,
    })
}

/// `energy --json` of a state: the energy, its terms, the gradient (basal and
/// apical, per vertex), the largest force, the load mu = -dE/dLx, the strain.
pub fn energy_json(p: &Params, t: &crate::Tissue) -> Result<Value> {
    let model = crate::Model::new(p)?;
    model.check_state(t)?;
    let mut g = vec![0.0; t.dofs.len()];
    let e = model.energy_gradient(&t.dofs, t.box_length, &mut g);
    let basal: Vec<[f64; 2]> = g.chunks_exact(4).map(|c| [c[0], c[1]]).collect();
    let apical: Vec<[f64; 2]> = g.chunks_exact(4).map(|c| [c[2], c[3]]).collect();
    Ok(json!({
        "energy": e,
        "terms": model.terms(t),
        "gradient": {"basal": basal, "apical": apical},
        "max_force": crate::energy::max_force(&g),
        "load": model.load(t),
        "strain": p.strain,
    }))
}

/// `branch --json` (without the files written).
pub fn branch_json(p: &Params, b: &Branch) -> Value {
    json!({
        "params": p,
        "eps_c": b.threshold.eps_c,
        "mu_c": b.threshold.mu_c,
        "amplitude_slope": b.weakly.amplitude_slope,
        "bifurcation": b.weakly.bifurcation,
        "complete": b.complete,
        "stop": b.stop,
        "points": b.points,
    })
}

/// `theory --json`: the closed forms at tissue length `length` (default N w0),
/// the prediction and q0 / mu(2 pi / L) of each form of mu(q).
pub fn theory_json(p: &Params, length: Option<f64>) -> Result<Value> {
    let th = Theory::new(p);
    let l = match length {
        Some(l) if l > 0.0 && l.is_finite() => l,
        Some(l) => {
            return Err(Error::InvalidParameter {
                name: "length",
                value: l.to_string(),
                range: "a positive number".into(),
            });
        }
        None => p.theory_length(),
    };
    let q1 = 2.0 * std::f64::consts::PI / l;
    let mut numeric = serde_json::Map::new();
    for (name, f) in [
        ("series", MuForm::Series),
        ("rational", MuForm::Rational),
        ("polynomial", MuForm::Polynomial),
    ] {
        let q0 = th.q0(f).ok().flatten();
        let mu = match f {
            MuForm::Rational => th.mu_rational_checked(q1).ok().flatten(),
            _ => th.mu(f, q1).ok().filter(|v| v.is_finite()),
        };
        numeric.insert(
            name.into(),
            json!({"q0": q0, "mu_at_2pi_over_L": mu, "eps_at_2pi_over_L": mu.map(|m| m / (2.0 * th.h().powi(2)))}),
        );
    }
    Ok(json!({
        "length": l, "h": th.h(), "prediction": th.predict(l), "closed_forms": th.closed_forms(l),
        "mu_forms": numeric,
        "params": {
            "gamma": p.gamma, "delta": p.delta, "bm_rigidity": p.bm_rigidity,
            "stroma_modulus": p.stroma_modulus, "cell_area": p.cell_area, "n_cells": p.n_cells,
        },
    }))
}
