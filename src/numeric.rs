//! Small numerical helpers: Brent's root finder and minimiser, bisection, a
//! least-squares line, a dot product, and the number type the energy is
//! written over ([`Real`]).
//!
//! Brent is written here because the `roots` crate's version returns an
//! iterate that may lie outside its final bracket on convergence and
//! re-evaluates the function at the bracket ends every step; ours keeps the
//! bracket, evaluates once per step and reaches 1e-13 in a handful of steps.

use crate::error::{Error, Result};
use num_dual::DualNum;

/// A real number type the energy and the geometry are written over once: `f64`
/// for values, num-dual's dual numbers for exact derivatives (gradients,
/// Hessians, the weakly nonlinear analysis's higher derivatives).
pub trait Real: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Real for T {}

/// Where `f` turns from positive (toward `lo`) to not positive (toward `hi`), by
/// bisection: halving [lo, hi] until it is at most `xtol` wide or after
/// `max_steps` halvings. For functions known only by their sign near the root
/// (a root of a noisy eigenvalue, a regime's sign); returns the midpoint and the
/// halvings made.
pub fn bisect(
    mut f: impl FnMut(f64) -> Result<f64>,
    lo: f64,
    hi: f64,
    xtol: f64,
    max_steps: usize,
) -> Result<(f64, usize)> {
    let (mut lo, mut hi) = (lo, hi);
    let mut n = 0;
    while hi - lo > xtol && n < max_steps {
        let mid = 0.5 * (lo + hi);
        if f(mid)? > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        n += 1;
    }
    Ok((0.5 * (lo + hi), n))
}

/// Root of `f` in [a, b] (f(a) f(b) <= 0) to absolute tolerance `xtol` in x (Brent 1973).
pub fn brent(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    xtol: f64,
    max_iter: usize,
) -> Result<f64> {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if !(fa.is_finite() && fb.is_finite()) {
        return Err(Error::NoRoot(format!(
            "brent: f is not finite at the bracket [{a}, {b}]"
        )));
    }
    if fa * fb > 0.0 {
        return Err(Error::NoRoot(format!(
            "brent: [{a}, {b}] does not bracket a root (f = {fa:e}, {fb:e})"
        )));
    }
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..max_iter {
        if fb * fc > 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            // inverse quadratic interpolation (secant when a == c)
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
        if !fb.is_finite() {
            return Err(Error::NoRoot(format!("brent: f is not finite at {b}")));
        }
    }
    Err(Error::NoRoot(format!(
        "brent: no convergence in {max_iter} iterations"
    )))
}

/// Minimum (x, f(x)) of a unimodal `f` on [a, b] to absolute tolerance `xtol` in x
/// (Brent 1973: golden section with parabolic steps).
pub fn minimize(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    xtol: f64,
    max_iter: usize,
) -> Result<(f64, f64)> {
    const GOLD: f64 = 0.381_966_011_250_105_1;
    let (mut a, mut b) = (a.min(b), a.max(b));
    let mut x = a + GOLD * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    if !fx.is_finite() {
        return Err(Error::NoRoot(format!("minimize: f is not finite at {x}")));
    }
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..max_iter {
        let m = 0.5 * (a + b);
        let tol = 1e-10 * x.abs() + 0.25 * xtol;
        if (x - m).abs() <= 2.0 * tol - 0.5 * (b - a) {
            return Ok((x, fx));
        }
        let mut golden = true;
        if e.abs() > tol {
            // parabola through x, w, v
            let r = (x - w) * (fx - fv);
            let q0 = (x - v) * (fx - fw);
            let mut p = (x - v) * q0 - (x - w) * r;
            let mut q = 2.0 * (q0 - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < 2.0 * tol || b - u < 2.0 * tol {
                    d = tol.copysign(m - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { b - x } else { a - x };
            d = GOLD * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else {
            x + tol.copysign(d)
        };
        let fu = f(u);
        if !fu.is_finite() {
            return Err(Error::NoRoot(format!("minimize: f is not finite at {u}")));
        }
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    Err(Error::NoRoot(format!(
        "minimize: no convergence in {max_iter} iterations"
    )))
}

/// Sum of products of two slices (the shorter one's length), in order: the
/// one dot product of the crate (deterministic whatever the thread count; the
/// rows it is used on are short, where a plain loop beats split accumulators).
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Least-squares line y = a x + b through `pts`: (a, b, standard error of a from
/// the residuals, None with fewer than three points).
pub fn line_fit(pts: &[(f64, f64)]) -> (f64, f64, Option<f64>) {
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let a = sxy / sxx;
    let b = my - a * mx;
    let err = (pts.len() > 2).then(|| {
        let ss: f64 = pts.iter().map(|p| (p.1 - a * p.0 - b).powi(2)).sum();
        (ss / (n - 2.0) / sxx).sqrt()
    });
    (a, b, err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_real_example() {
        fn square<D: Real>(x: D) -> D {
            x * x
        }
        let (f, df) = num_dual::first_derivative(square, 3.0);
        assert_eq!((f, df), (9.0, 6.0));
    }

    #[test]
    fn the_bisect_example() {
        let (x, n) = bisect(|x| Ok(1.0 - x), 0.0, 4.0, 1e-9, 100).unwrap();
        assert!((x - 1.0).abs() < 1e-9 && n == 32);
    }

    #[test]
    fn the_brent_example() {
        let r = brent(|x| x * x - 2.0, 0.0, 2.0, 1e-14, 100).unwrap();
        assert!((r - 2f64.sqrt()).abs() < 1e-13);
    }

    #[test]
    fn the_minimize_example() {
        let (x, y) = minimize(|x| (x - 0.3f64).powi(2) + 1.0, 0.0, 1.0, 1e-10, 100).unwrap();
        assert!((x - 0.3).abs() < 1e-8 && (y - 1.0).abs() < 1e-15);
    }

    #[test]
    fn the_dot_example() {
        assert_eq!(dot(&[1.0, 2.0], &[3.0, 4.0, 5.0]), 11.0);
    }

    #[test]
    fn the_line_fit_example() {
        let (a, b, e) = line_fit(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]);
        assert!((a - 2.0).abs() < 1e-15 && (b - 1.0).abs() < 1e-15 && e.unwrap() < 1e-15);
    }

    #[test]
    fn brent_finds_roots_and_rejects_bad_brackets() {
        let r = brent(|x: f64| x.cos() - x, 0.0, 1.0, 1e-14, 100).unwrap();
        assert!((r.cos() - r).abs() < 1e-13);
        let r = brent(|x: f64| (x - 0.3).powi(3), -1.0, 2.0, 1e-13, 200).unwrap();
        assert!((r - 0.3).abs() < 1e-4);
        assert!(brent(|x| x * x + 1.0, -1.0, 1.0, 1e-12, 50).is_err());
    }
}
