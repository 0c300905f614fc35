//! The nonlinear model's observables: the relaxed (certified) shape of N cells
//! at strain eps, its surfaces over two periods measured by exactly the code that
//! measures an image ([`crate::measure`], the unit of length from the area per
//! cell as `measure --n-cells`), so that model and image are measured the same
//! way. The strain is a nuisance parameter, fixed by the measured amplitude; the
//! box N (the cells of one wavelength) is fitted as an integer beside the
//! parameters ([`super::Problem::solve`]).
//!
//! Derivatives by implicit differentiation of the relaxed state: grad E(x*, p) = 0
//! gives dx*/dp = -H^+ d(grad E)/dp at fixed x (H the exact Hessian, its
//! pseudo-inverse dropping the translations; d(grad E)/dp by central differences
//! of the analytic gradient, the box length Lx = (1 - eps) N w*(p) moving with
//! p and eps), then d obs/dp as the derivative of the measured observables along
//! (dx*/dp, dLx/dp).

use super::observables::{Observable, Values};
use crate::error::{Error, Result};
use crate::measure::{Contours, Unit, measure};
use crate::params::Params;
use crate::tissue::Tissue;

/// The observables of a relaxed shape (eps_c is the flat state's).
#[cfg(test)]
pub const OBSERVED: [Observable; 4] = [
    Observable::Wavelength,
    Observable::Thickness,
    Observable::Amplitude,
    Observable::Tau,
];

/// The two surfaces of `t` over two periods as an image's contours.
pub fn contours(t: &Tissue) -> Result<Contours> {
    let n = t.n_cells() as isize;
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for i in 0..=2 * n {
        let (p, q) = (t.apical(i), t.basal(i));
        a.push((p[0], p[1]));
        b.push((q[0], q[1]));
    }
    Contours::new(a, b)
}

/// The observables of a relaxed shape, measured as an image is (eps_c NaN).
pub fn observe(t: &Tissue) -> Result<Values> {
    let m = measure(&contours(t)?, Unit::Cells(2 * t.n_cells()))?;
    Ok(Values::of([
        (Observable::Wavelength, m.wavelength.value),
        (Observable::Thickness, m.thickness.value),
        (Observable::Amplitude, m.amplitude.value),
        (Observable::Tau, m.tau.value),
    ]))
}

/// The certified relaxed state of `p` (its N and strain), continuing in strain
/// where the direct solve fails far past threshold (as `relax`).
pub fn relaxed(p: &Params) -> Result<Tissue> {
    let r = crate::commands::relax(p, &crate::commands::RelaxOptions::default())?;
    if r.amplitude < 1e-6 {
        return Err(Error::NotApplicable(format!(
            "the model is flat at strain {} ({}, N = {}): no wrinkle to measure (below threshold)",
            p.strain,
            super::forward::describe(p),
            p.n_cells
        )));
    }
    Ok(r.tissue)
}

/// d obs / d theta_i at the relaxed state `t` of `p`, for each (setter, value, step).
pub fn jacobian(p: &Params, t: &Tissue, params: &[(&str, f64, f64)]) -> Result<Vec<Values>> {
    let model = crate::energy::Model::new(p)?;
    let (x, lx) = (&t.dofs, t.box_length);
    let n = x.len();
    let h = model.hessian_dense(x, lx);
    let svd = h.svd(true, true);
    let smax = svd.singular_values.iter().fold(0.0f64, |m, &s| m.max(s));
    let grad = |m: &crate::energy::Model, lx: f64| -> Vec<f64> {
        let mut g = vec![0.0; n];
        m.energy_gradient(x, lx, &mut g);
        g
    };
    let mut out = Vec::with_capacity(params.len());
    for &(name, v, step) in params {
        let at = |v: f64| -> Result<(crate::energy::Model, f64)> {
            let mut q = *p;
            q.set_real(name, v)?;
            q.validate()?;
            // the box follows the parameter: Lx = (1 - eps) N w*(p)
            Ok((crate::energy::Model::new(&q)?, q.box_length()))
        };
        let ((mp, lp), (mm, lm)) = (at(v + step)?, at(v - step)?);
        let dl = (lp - lm) / (2.0 * step);
        // d(grad E)/dtheta at fixed x: the coefficients and the box both move
        let (gp, gm) = (grad(&mp, lp), grad(&mm, lm));
        let b =
            nalgebra::DVector::from_iterator(n, (0..n).map(|k| -(gp[k] - gm[k]) / (2.0 * step)));
        let dx = svd
            .solve(&b, 1e-10 * smax)
            .map_err(|e| Error::Singular(format!("infer: the Hessian solve: {e}")))?;
        // the observables along (dx, dLx), by a central difference of the measurement
        let scale = dx
            .amax()
            .max(dl.abs() / lx * x.iter().fold(0.0f64, |m, v| m.max(v.abs())));
        let s = 1e-5 / scale.max(1e-300);
        let shifted = |sign: f64| -> Result<Values> {
            let t = Tissue {
                dofs: x
                    .iter()
                    .zip(dx.iter())
                    .map(|(a, d)| a + sign * s * d)
                    .collect(),
                box_length: lx + sign * s * dl,
            };
            observe(&t)
        };
        let (op, om) = (shifted(1.0)?, shifted(-1.0)?);
        out.push(Values::zip(&op, &om, |a, b| (a - b) / (2.0 * s)));
    }
    Ok(out)
}
