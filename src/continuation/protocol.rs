//! The paper's protocol as a cross-check of the Bloch analysis: relax the
//! nonlinear model at strains above threshold and extrapolate the squared
//! buckling amplitude to zero (a supercritical pitchfork: |Y|^2 ~ eps - eps_c).

use super::relax;
use crate::energy::Model;
use crate::error::{Error, Result};
use crate::minimize::{Method, Settings, Silent};
use crate::modes::Phase;
use crate::numeric::line_fit;
use crate::params::Params;
use crate::relax::{Relaxed, START_AMPLITUDE};
use crate::stability::Threshold;
use crate::tissue::Tissue;
use std::f64::consts::PI;

/// Amplitude above which a relaxed state counts as buckled.
const BUCKLED: f64 = 1e-5;

fn relax_at(p: &Params, eps: f64, from: Option<&Tissue>) -> Result<Relaxed> {
    let q = p.with_strain(eps);
    let model = Model::new(&q)?;
    let start = match from {
        // continuation: the previous shape rescaled into the new box
        Some(t) => t.rescaled(q.box_length()),
        None => Tissue::flat(&q)?.with_mode(START_AMPLITUDE),
    };
    let s = Settings {
        tol: 1e-10,
        ..Settings::default()
    };
    relax(&model, &start, Method::Newton, &s, &mut Silent)
}

/// Threshold of the fundamental mode by nonlinear relaxations (the paper's protocol).
///
/// Brackets eps_c between a strain that relaxes flat and one that buckles,
/// narrows the bracket by bisection, relaxes at four strains just above it and
/// fits |Y|^2 = s (eps - eps_c); tau is extrapolated linearly in |Y|^2 to 0.
pub fn threshold_by_relaxation(p: &Params, guess: Option<f64>) -> Result<Threshold> {
    p.validate()?;
    let est = guess.unwrap_or_else(|| crate::theory::eps_c_estimate(p, 1));
    let s = est.abs().max(2e-4);
    let buckled = |e: f64| -> Result<bool> { Ok(relax_at(p, e, None)?.amplitude > BUCKLED) };
    // a flat strain below and a buckled strain above
    let (mut lo, mut hi) = (est - 0.3 * s, est + 0.3 * s);
    let mut tries = 0;
    while buckled(lo)? {
        lo -= s * 2f64.powi(tries);
        tries += 1;
        if tries > 20 || lo <= -0.99 {
            return Err(Error::NoThreshold(
                "relax protocol: no flat state found below the estimate".into(),
            ));
        }
    }
    tries = 0;
    while !buckled(hi)? {
        hi += s * 2f64.powi(tries);
        tries += 1;
        if tries > 20 || hi >= 0.99 {
            return Err(Error::NoThreshold(
                "relax protocol: no buckled state found above the estimate".into(),
            ));
        }
    }
    while hi - lo > 0.02 * s {
        let mid = 0.5 * (lo + hi);
        if buckled(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    // four strains above the bracket, each continued from the last shape
    let mut eps = Vec::new();
    let mut amp2 = Vec::new();
    let mut taus = Vec::new();
    let mut prev: Option<Tissue> = None;
    for j in 0..4 {
        let e = hi + 0.03 * s * (j as f64 + 1.0);
        let r = relax_at(p, e, prev.as_ref())?;
        if r.amplitude <= BUCKLED {
            return Err(Error::NoThreshold(format!(
                "relax protocol: flat again at eps = {e}"
            )));
        }
        eps.push(e);
        amp2.push(r.amplitude * r.amplitude);
        taus.push(r.tau.unwrap_or(0.0));
        prev = Some(r.tissue);
    }
    let pairs = |x: &[f64], y: &[f64]| -> Vec<(f64, f64)> {
        x.iter().copied().zip(y.iter().copied()).collect()
    };
    let (slope, icpt, _) = line_fit(&pairs(&eps, &amp2));
    let eps_c = -icpt / slope;
    let (_, tau0, _) = line_fit(&pairs(&amp2, &taus));
    let tau = Some(Phase::reported(tau0));
    Ok(Threshold {
        eps_c,
        mu_c: p.with_strain(eps_c).flat_load(),
        mu_c_from_strain: 2.0 * p.h().powi(2) * eps_c,
        q: 2.0 * PI / p.theory_length(),
        tau,
        tau_imag: None,
        phase: Phase::of(tau),
        mode: 1,
        n_cells: p.n_cells,
        method: "relax",
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::threshold;

    #[test]
    fn relaxation_protocol_agrees_with_bloch() {
        for (n, delta, b, k) in [
            (20, 0.0, 0.0, 0.0),
            (40, 0.0, 0.0, 0.0),
            (20, 0.5, 0.1, 0.0),
            (40, 0.3, 0.0, 0.01),
            (200, 0.0, 0.0, 0.0),
            (200, 0.5, 0.1, 0.0),
        ] {
            let p = Params {
                delta,
                bm_rigidity: b,
                stroma_modulus: k,
                ..Params::new(n)
            };
            let exact = threshold(&p, 1, None).unwrap();
            let relaxed = threshold_by_relaxation(&p, None).unwrap();
            let rel = (relaxed.eps_c / exact.eps_c - 1.0).abs();
            // the fit of |Y|^2 just above threshold carries the pitchfork's curvature:
            // 1e-4 at N = 20, 2e-6 at N = 200 measured
            assert!(
                rel < 5e-4,
                "N = {n}, Delta = {delta}: relax {} vs bloch {}",
                relaxed.eps_c,
                exact.eps_c
            );
            if let (Some(a), Some(b)) = (relaxed.tau, exact.tau)
                && b.abs() > 1e-6
            {
                assert!((a / b - 1.0).abs() < 1e-3, "tau {a} vs {b}");
            }
        }
    }
}
