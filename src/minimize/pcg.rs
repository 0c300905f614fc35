//! Newton for objectives with a dense non-local Hessian term ([`NonLocal`]): the
//! step solves H p = -g by preconditioned conjugate gradients, the operator the
//! sparse part's envelope matrix plus the non-local term by its own (FFT) product,
//! the preconditioner the envelope Cholesky of the sparse part plus a diagonal
//! standing in for the non-local term ([`NonLocal::preconditioner_diagonal`]: a
//! Winkler foundation for the stroma). No dense matrix is formed; each product
//! is O(N log N), each preconditioning O(N).
//!
//! The certificate is the same as for the sparse Newton (docs/model.md, "Certified
//! minimum"): force, Newton step and noise step within their tolerances and the
//! Hessian positive definite, which conjugate gradients test as they go (a
//! direction of non-positive curvature ends them) and inverse iteration confirms
//! with the lowest eigenvalue.

use super::linalg::{Factor, Hessian, Pattern};
use super::{
    Certificate, HessianLayout, NonLocal, Objective, Observer, Outcome, Point, Settings,
    checkpoint, conclude,
};
use crate::error::{Error, Result};
use crate::numeric::dot;

/// H v in the reduced variables: the envelope matrix (the sparse part) plus the
/// non-local term.
struct Operator<'a> {
    nl: &'a dyn NonLocal,
    pat: &'a Pattern,
    h: &'a Hessian,
    x: &'a [f64],
}

impl Operator<'_> {
    fn apply(&self, v: &[f64]) -> Vec<f64> {
        let mut out = self.h.matvec(v);
        let mut extra = vec![0.0; v.len()];
        self.nl.apply(self.x, &self.pat.expand(v), &mut extra);
        for (o, e) in out.iter_mut().zip(self.pat.reduce(&extra)) {
            *o += e;
        }
        out
    }
}

/// A direction of non-positive curvature met by conjugate gradients.
struct NegativeCurvature {
    /// d.A d / d.d
    curvature: f64,
    /// The direction d.
    direction: Vec<f64>,
}

/// Solves A p = b by conjugate gradients preconditioned with `m` (a factorisation
/// of an approximation of A), to a residual of `rtol` |b| in the preconditioned
/// norm; Err at a direction d with d.A d <= 0 (A not positive definite).
fn pcg(
    op: &Operator,
    m: &Factor,
    b: &[f64],
    rtol: f64,
) -> std::result::Result<Vec<f64>, NegativeCurvature> {
    let n = b.len();
    let mut x = vec![0.0; n];
    let mut r = b.to_vec();
    let mut z = r.clone();
    m.solve(&mut z);
    let mut d = z.clone();
    let mut rz = dot(&r, &z);
    let target = rtol * rtol * rz.abs();
    for _ in 0..(2 * n).clamp(50, 2000) {
        if rz.abs() <= target || rz == 0.0 {
            break;
        }
        let ad = op.apply(&d);
        let curv = dot(&d, &ad);
        if curv.is_nan() || curv <= 0.0 {
            return Err(NegativeCurvature {
                curvature: curv / dot(&d, &d).max(1e-300),
                direction: d,
            });
        }
        let alpha = rz / curv;
        for k in 0..n {
            x[k] += alpha * d[k];
            r[k] -= alpha * ad[k];
        }
        z.copy_from_slice(&r);
        m.solve(&mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for k in 0..n {
            d[k] = z[k] + beta * d[k];
        }
    }
    Ok(x)
}

/// The sparse part's factorisation with the non-local term's stand-in diagonal,
/// or shifted up by decades until it exists (a preconditioner need not be the
/// matrix).
fn preconditioner(h: &Hessian, nl: &dyn NonLocal, pat: &Pattern) -> Result<Factor> {
    for level in 0.. {
        let Some(d) = nl.preconditioner_diagonal(level) else {
            break;
        };
        let d: Vec<(usize, f64)> = pat
            .reduce(&d)
            .into_iter()
            .enumerate()
            .filter(|&(_, v)| v != 0.0)
            .collect();
        if let Some(f) = h.plus_diagonal(&d).factor(0.0) {
            return Ok(f);
        }
    }
    if let Some(f) = h.factor(0.0) {
        return Ok(f);
    }
    // past the Gershgorin bound the shifted matrix is diagonally dominant
    let scale = h.gershgorin();
    let mut shift = 1e-10 * scale;
    while shift <= 10.0 * scale {
        if let Some(f) = h.factor(shift) {
            return Ok(f);
        }
        shift *= 10.0;
    }
    Err(Error::Singular(
        "no shift makes the sparse Hessian factor".into(),
    ))
}

const RTOL: f64 = 1e-12;

/// H^-1 b in the reduced variables of `cache` at x, by PCG; None where the Hessian
/// shows a direction of non-positive curvature (it is not positive definite).
pub(crate) fn solve(
    f: &dyn Objective,
    nl: &dyn NonLocal,
    cache: &HessianLayout,
    x: &[f64],
    b: &[f64],
) -> Result<Option<Vec<f64>>> {
    let pat = cache.pattern();
    let h = cache.matrix(f, x);
    let m = preconditioner(&h, nl, pat)?;
    let op = Operator { nl, pat, h: &h, x };
    Ok(pcg(&op, &m, b, RTOL).ok())
}

/// The certificate of x with a non-local Hessian term.
pub(crate) fn certify(
    f: &dyn Objective,
    nl: &dyn NonLocal,
    x: &[f64],
    g: &[f64],
    cache: &HessianLayout,
    s: &Settings,
) -> Result<Certificate> {
    let pat = cache.pattern();
    let h = cache.matrix(f, x);
    let m = preconditioner(&h, nl, pat)?;
    let op = Operator { nl, pat, h: &h, x };
    let max_force = f.max_force(g);
    let noise = f.gradient_noise(x, g);
    let noise_force = noise.as_ref().map_or(0.0, |d| f.max_force(d));
    let gr = pat.reduce(g);
    let not_pd = |curv: f64| Certificate::not_positive_definite(max_force, curv, noise_force);
    let minus: Vec<f64> = gr.iter().map(|v| -v).collect();
    let step = match pcg(&op, &m, &minus, RTOL) {
        Ok(p) => p,
        Err(nc) => return Ok(not_pd(nc.curvature)),
    };
    // the lowest eigenvalue by inverse iteration (each solve by PCG)
    let mut v: Vec<f64> = (0..gr.len())
        .map(|i| {
            if pat.is_free(i) {
                (i as f64 * 0.7548).sin() + 0.2
            } else {
                0.0
            }
        })
        .collect();
    let mut lambda = f64::INFINITY;
    for _ in 0..30 {
        let nv = dot(&v, &v).sqrt();
        v.iter_mut().for_each(|a| *a /= nv);
        let w = match pcg(&op, &m, &v, 1e-10) {
            Ok(w) => w,
            Err(nc) => return Ok(not_pd(nc.curvature)),
        };
        // the Rayleigh quotient of the new iterate, by the exact product: an upper
        // bound on the lowest eigenvalue whatever the accuracy of the solve
        let next = dot(&w, &op.apply(&w)) / dot(&w, &w);
        let done = (next - lambda).abs() <= 1e-8 * next.abs();
        lambda = next;
        v = w;
        if done {
            break;
        }
    }
    let pinned_free = |v: &[f64]| v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let decrement = -0.5 * dot(&gr, &step);
    let step = pat.expand(&step);
    let newton_step = pinned_free(&step);
    let noise = match noise {
        Some(d) => match pcg(&op, &m, &pat.reduce(&d), 1e-8) {
            Ok(w) => pat.expand(&w),
            Err(nc) => return Ok(not_pd(nc.curvature)),
        },
        None => Vec::new(),
    };
    let noise_step = pinned_free(&noise);
    let positive_definite = lambda > 0.0;
    Ok(Certificate {
        max_force,
        newton_step,
        min_eigenvalue: lambda,
        lowest_eigenvalues: vec![lambda],
        positive_definite,
        noise_force,
        noise_step,
        decrement,
        certified: positive_definite
            && max_force <= s.tol
            && newton_step <= s.step_tol
            && noise_step <= s.step_tol,
        step,
        noise,
    })
}

/// Newton with PCG steps and a backtracking line search on the energy.
pub(crate) fn minimize(
    name: &'static str,
    f: &dyn Objective,
    nl: &dyn NonLocal,
    x0: Vec<f64>,
    s: &Settings,
    obs: &mut dyn Observer,
) -> Result<Outcome> {
    let cache = HessianLayout::new(f, &x0)?;
    let pat = cache.pattern();
    let mut x = x0;
    let mut g = vec![0.0; f.dim()];
    let mut e = f.gradient(&x, &mut g);
    let mut stalled = 0usize;
    for it in 0.. {
        let mf = checkpoint(name, f, s, obs, Point::at(it, &x, e, &g))?;
        let h = cache.matrix(f, &x);
        let m = preconditioner(&h, nl, pat)?;
        let op = Operator {
            nl,
            pat,
            h: &h,
            x: &x,
        };
        let gr = pat.reduce(&g);
        let minus: Vec<f64> = gr.iter().map(|v| -v).collect();
        // off a minimum's basin the Hessian may be indefinite: then along the
        // direction of negative curvature CG met (downhill, its largest component
        // 0.05, a tenth of a cell in sqrt(A0): the line search shortens it), which
        // leaves a saddle where steepest descent would creep along it
        let (p, newton) = match pcg(&op, &m, &minus, RTOL) {
            Ok(p) => (p, true),
            Err(nc) => {
                let mut d = nc.direction;
                let slope = dot(&gr, &d);
                let len = d.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-300);
                let scale = 0.05 / len * if slope > 0.0 { -1.0 } else { 1.0 };
                d.iter_mut().for_each(|v| *v *= scale);
                (d, false)
            }
        };
        let full = pat.expand(&p);
        let len = full.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        if newton && (mf <= s.tol && len <= s.step_tol || stalled >= 3) {
            let c = certify(f, nl, &x, &g, &cache, s)?;
            return conclude(name, x, e, it, c, s);
        }
        // backtracking from the full step, the energy allowed its round-off
        let noise = f.value_noise(&x);
        let mut alpha = 1.0;
        let mut next = None;
        for _ in 0..40 {
            let step: Vec<f64> = full.iter().map(|v| alpha * v).collect();
            let mut t = f.retract(&x, &step);
            pat.enforce(&x, &mut t);
            let mut gt = vec![0.0; t.len()];
            let et = f.gradient(&t, &mut gt);
            if et.is_finite() && et <= e + noise && f.admissible(&t) {
                next = Some((t, gt, et));
                break;
            }
            alpha *= 0.5;
        }
        match next {
            Some((t, gt, et)) => {
                stalled = if e - et <= noise { stalled + 1 } else { 0 };
                x = t;
                g = gt;
                e = et;
            }
            None => {
                stalled += 1;
                if stalled > 5 {
                    let c = certify(f, nl, &x, &g, &cache, s)?;
                    return conclude(name, x, e, it, c, s);
                }
            }
        }
    }
    unreachable!("checkpoint ends the loop at max_iter")
}
