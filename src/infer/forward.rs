//! The linear model's observables (the flat state's instability) and their
//! derivatives with respect to the parameters.
//!
//! At a wavenumber q (theory frame) the Bloch root gives eps_c(q, p) and tau(q, p)
//! to ~1e-13: smooth functions whose partial derivatives central differences
//! give accurately. The wavenumber itself is then set implicitly, and is
//! differentiated implicitly, never by differencing a minimiser:
//!
//! - wrinkling: q0 minimises eps_c(q, p), so d eps_c/dq = 0 and
//!   dq0/dp = -eps_qp / eps_qq;
//! - buckling: the wavelength is the tissue's measured length L, actual length
//!   (docs/model.md, "Observables of an image"): g(q, p) = q L w0(p) / w_c(q, p) - 2 pi = 0,
//!   w_c = w*(1 - eps_c), so dq/dp = -g_p / g_q.
//!
//! Observables: the wavelength as an image shows it, (2 pi / q) w_c / w0; eps_c;
//! tau of the critical mode; the thickness H = a / w_c - 1 / (2 kappa_A w_c^2) of
//! the flat state at threshold.

use super::observables::{Observable, Values};
use crate::error::{Error, Result};
use crate::params::Params;
use crate::stability::{Regime, at_wavenumber, optimum};
use std::f64::consts::PI;

/// The linear model at one parameter set.
#[derive(Debug, Clone)]
pub struct Prediction {
    pub regime: Regime,
    /// Theory-frame wavenumber of the critical mode.
    pub q: f64,
    /// The wavelength, eps_c, tau and thickness (no amplitude: NaN).
    pub values: Values,
}

/// The observables at a fixed wavenumber q.
fn at_q(p: &Params, q: f64) -> Result<Values> {
    let t = at_wavenumber(p, q)?;
    let w = p.with_strain(t.eps_c).flat_width();
    Ok(Values::of([
        (Observable::Wavelength, 2.0 * PI / q * w / p.w0()),
        (Observable::EpsC, t.eps_c),
        (Observable::Tau, t.tau.unwrap_or(0.0)),
        (Observable::Thickness, p.flat_height(w)),
    ]))
}

/// The critical wavenumber: the continuous optimum where the tissue wrinkles,
/// else the one whose actual wavelength is the measured length.
fn wavenumber(p: &Params, length: Option<f64>) -> Result<(Regime, f64)> {
    let o = optimum(p, None)?;
    match (o.regime, o.q0_continuous, length) {
        (Regime::Wrinkling, Some(q), _) => Ok((Regime::Wrinkling, q)),
        (_, _, Some(l)) => {
            // fixed point of q = 2 pi w_c(q) / (w0 L): w_c changes by eps_c only
            let mut q = 2.0 * PI * p.stress_free_width() / (p.w0() * l);
            for _ in 0..30 {
                let e = at_wavenumber(p, q)?.eps_c;
                let next = 2.0 * PI * p.with_strain(e).flat_width() / (p.w0() * l);
                if (next - q).abs() <= 1e-15 * q {
                    return Ok((Regime::Buckling, next));
                }
                q = next;
            }
            Ok((Regime::Buckling, q))
        }
        _ => Err(Error::NotApplicable(format!(
            "the model buckles at {}: its wavelength is the tissue's length, so the measurements need \
             length (the end-to-end length of the tissue)",
            describe(p)
        ))),
    }
}

/// The parameters in a few words.
pub fn describe(p: &Params) -> String {
    let g = |v: f64| format!("{}", (v * 1e4).round() / 1e4);
    let bulk = if p.has_bulk() {
        format!(", E = {}, nu = {}", g(p.young_modulus), g(p.poisson_ratio))
    } else {
        String::new()
    };
    format!(
        "Gamma = {}, Delta = {}, B = {}, K = {}{bulk}",
        g(p.gamma),
        g(p.delta),
        g(p.bm_rigidity),
        g(p.stroma_modulus)
    )
}

/// The linear model's prediction at `p` (`length`: the measured tissue length,
/// which sets the wavelength where the model buckles).
pub fn predict(p: &Params, length: Option<f64>) -> Result<Prediction> {
    let (regime, q) = wavenumber(p, length)?;
    Ok(Prediction {
        regime,
        q,
        values: at_q(p, q)?,
    })
}

/// d values / d p_i for each parameter (its name, its current value and the
/// difference step), at a prediction.
pub fn jacobian(
    p: &Params,
    at: &Prediction,
    length: Option<f64>,
    params: &[(&str, f64, f64)],
) -> Result<Vec<Values>> {
    let q = at.q;
    let hq = 1e-4 * q;
    let set = |name: &str, v: f64| -> Result<Params> {
        let mut r = *p;
        r.set_real(name, v)?;
        Ok(r)
    };
    // partials in q at fixed p
    let (qp, qm) = (at_q(p, q + hq)?, at_q(p, q - hq)?);
    let d_q = Values::zip(&qp, &qm, |a, b| (a - b) / (2.0 * hq));
    // what sets q: the minimum of eps_c(q) or the measured length
    let g = |r: &Params, q: f64, v: &Values| -> f64 {
        match length {
            Some(l) => q * l * r.w0() / r.with_strain(v[Observable::EpsC]).flat_width() - 2.0 * PI,
            None => 0.0,
        }
    };
    let mut out = Vec::with_capacity(params.len());
    for &(name, v, h) in params {
        let (pp, pm) = (set(name, v + h)?, set(name, v - h)?);
        let (vp, vm) = (at_q(&pp, q)?, at_q(&pm, q)?);
        let d_p = Values::zip(&vp, &vm, |a, b| (a - b) / (2.0 * h));
        let dq = match at.regime {
            Regime::Wrinkling => {
                let e = |r: &Params, q: f64| -> Result<f64> { Ok(at_wavenumber(r, q)?.eps_c) };
                let eps = Observable::EpsC;
                let eps_qq = (qp[eps] - 2.0 * at.values[eps] + qm[eps]) / (hq * hq);
                let eps_qp = (e(&pp, q + hq)? - e(&pm, q + hq)? - e(&pp, q - hq)?
                    + e(&pm, q - hq)?)
                    / (4.0 * hq * h);
                -eps_qp / eps_qq
            }
            Regime::Buckling => {
                let g_q = (g(p, q + hq, &qp) - g(p, q - hq, &qm)) / (2.0 * hq);
                let g_p = (g(&pp, q, &vp) - g(&pm, q, &vm)) / (2.0 * h);
                -g_p / g_q
            }
        };
        out.push(Values::zip(&d_p, &d_q, |a, b| a + b * dq));
    }
    Ok(out)
}
