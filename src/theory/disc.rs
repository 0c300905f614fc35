//! The elastic environment of a ring (docs/model.md, "A ring's environment"):
//! the stiffness of a plane-strain continuum outside (or inside) a circle of
//! radius R against the radial displacement u_r = U cos(n theta) of its
//! boundary, the boundary free of shear. Derived from Michell's solution of
//! the Airy stress function, phi = (A r^-n + B r^(2-n)) cos(n theta) outside
//! and (A r^n + B r^(n+2)) cos(n theta) inside (Barber, Elasticity, ch. 8),
//! with sigma_rt(R) = 0 and u_r(R) = U; the stiffness is the normal traction
//! per displacement, k_n = -+sigma_rr(R) / U.

use crate::params::Apical;

/// Which side of the basal circle the continuum fills.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// r > R: a gel around a cyst or organoid (apical inside).
    Exterior,
    /// r < R: a core inside the tissue (apical outside).
    Interior,
}

impl Side {
    /// The continuum's side of a ring's basal circle: outside when the apical
    /// side lines the lumen, inside (a core) when it faces out.
    pub fn of(apical: Apical) -> Side {
        match apical {
            Apical::Inside => Side::Exterior,
            Apical::Outside => Side::Interior,
        }
    }
}

/// k_n, the normal stiffness (pressure per displacement) of angular mode n of
/// a continuum of plane-strain modulus `modulus` K = E / (2 (1 - nu^2)) (the
/// strip's half-space K, docs/model.md, "Half-space stroma") and Poisson
/// ratio `poisson`, bounded by a circle of radius `radius`. With mu = K (1 - nu):
///
///   n >= 2:  k_n = 2 mu (n^2 - 1) / (R [(2n + 1) - 2 (n + 1) nu])   outside,
///            k_n = 2 mu (n^2 - 1) / (R [(2n - 1) - 2 (n - 1) nu])   inside;
///   n = 1:   0 (a translation: free inside, and outside the compliance of an
///            infinite plane diverges logarithmically);
///   n = 0:   2 mu / R outside, 2 mu / (R (1 - 2 nu)) inside.
///
/// For n >> 1 both tend to K n / R = K q, the half-space's K |q|.
///
/// ```
/// use epiflex::theory::disc::{Side, disc_stiffness};
/// let (k, nu, r) = (2.0, 0.3, 5.0);
/// // the half-space's K q for short waves, from both sides
/// for side in [Side::Exterior, Side::Interior] {
///     let kn = disc_stiffness(2000, r, k, nu, side);
///     assert!((kn / (k * 2000.0 / r) - 1.0).abs() < 1e-3);
/// }
/// assert_eq!(disc_stiffness(1, r, k, nu, Side::Exterior), 0.0);
/// ```
pub fn disc_stiffness(n: usize, radius: f64, modulus: f64, poisson: f64, side: Side) -> f64 {
    let mu = modulus * (1.0 - poisson);
    let nf = n as f64;
    match (n, side) {
        (0, Side::Exterior) => 2.0 * mu / radius,
        (0, Side::Interior) => 2.0 * mu / (radius * (1.0 - 2.0 * poisson)),
        (1, _) => 0.0,
        (_, Side::Exterior) => {
            2.0 * mu * (nf * nf - 1.0) / (radius * ((2.0 * nf + 1.0) - 2.0 * (nf + 1.0) * poisson))
        }
        (_, Side::Interior) => {
            2.0 * mu * (nf * nf - 1.0) / (radius * ((2.0 * nf - 1.0) - 2.0 * (nf - 1.0) * poisson))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The elastic energy of the exterior r in (R, R_out) with u_r(R) = U cos(n theta)
    /// and shear-free boundary, by a finite-difference solution of Navier's
    /// equations in (r, theta) mode n: an independent check of the closed form
    /// (the displacement field u_r = f(r) cos, u_t = g(r) sin, solved on a radial
    /// grid; the outer boundary clamped far away).
    fn energy_by_navier(n: usize, r0: f64, r1: f64, k: f64, nu: f64, exterior: bool) -> f64 {
        // plane strain: lambda, mu from K = E / (2 (1 - nu^2))
        let mu = k * (1.0 - nu);
        let lambda = 2.0 * mu * nu / (1.0 - 2.0 * nu);
        // a geometric radial grid (h / r constant): the near field and the decay
        // resolved alike with a few hundred nodes
        let m = 400;
        let (a, b) = if exterior { (r0, r1) } else { (1e-3 * r0, r0) };
        let node = |i: usize| a * (b / a).powf(i as f64 / m as f64);
        let nf = n as f64;
        // unknowns f_i, g_i at nodes i = 0..=m; energy density in mode n integrated
        // over theta (pi for cos^2, sin^2), by the midpoint rule on each interval
        // W = 1/2 [lambda tr^2 + 2 mu (e_rr^2 + e_tt^2 + 2 e_rt^2)]
        // e_rr = f', e_tt = (f + n g) / r, e_rt = (g' - g / r - n f / r) / 2
        // (the cos/sin parts as written); minimised with f fixed to 1 at r0 (and
        // to 0 at the far side when exterior, g free except far clamp).
        let dim = 2 * (m + 1);
        let mut hm = nalgebra::DMatrix::<f64>::zeros(dim, dim);
        for i in 0..m {
            let (ri, rj) = (node(i), node(i + 1));
            let (r, h) = (0.5 * (ri + rj), rj - ri);
            // linear forms of the strains in (f_i, g_i, f_{i+1}, g_{i+1})
            let err = [-1.0 / h, 0.0, 1.0 / h, 0.0];
            let ett = [0.5 / r, 0.5 * nf / r, 0.5 / r, 0.5 * nf / r];
            let ert = [
                -0.25 * nf / r,
                0.5 * (-1.0 / h - 0.5 / r),
                -0.25 * nf / r,
                0.5 * (1.0 / h - 0.5 / r),
            ];
            let idx = [2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3];
            let w = PI * r * h;
            for p in 0..4 {
                for q in 0..4 {
                    let tr = (err[p] + ett[p]) * (err[q] + ett[q]);
                    let v = lambda * tr
                        + 2.0 * mu * (err[p] * err[q] + ett[p] * ett[q] + 2.0 * ert[p] * ert[q]);
                    hm[(idx[p], idx[q])] += w * v;
                }
            }
        }
        // boundary: f = 1 at r0; far side clamped (exterior) or near the centre
        // (interior: the regular solution vanishes there as r^(n-1), n >= 2)
        let (near, far) = if exterior { (0, m) } else { (m, 0) };
        let mut fixed = vec![(2 * near, 1.0), (2 * far, 0.0), (2 * far + 1, 0.0)];
        fixed.sort_by_key(|p| p.0);
        let free: Vec<usize> = (0..dim)
            .filter(|i| fixed.iter().all(|p| p.0 != *i))
            .collect();
        let mut rhs = nalgebra::DVector::<f64>::zeros(free.len());
        let mut red = nalgebra::DMatrix::<f64>::zeros(free.len(), free.len());
        for (p, &i) in free.iter().enumerate() {
            for (q, &j) in free.iter().enumerate() {
                red[(p, q)] = hm[(i, j)];
            }
            rhs[p] = -fixed.iter().map(|&(j, v)| hm[(i, j)] * v).sum::<f64>();
        }
        let sol = red.cholesky().unwrap().solve(&rhs);
        let mut x = nalgebra::DVector::<f64>::zeros(dim);
        for (p, &i) in free.iter().enumerate() {
            x[i] = sol[p];
        }
        for &(j, v) in &fixed {
            x[j] = v;
        }
        0.5 * (x.transpose() * &hm * &x)[(0, 0)]
    }

    #[test]
    fn the_closed_form_is_the_energy_of_navier_s_equations() {
        // energy = (1/2) k_n U^2 pi R for U = 1; the far clamp at 60 R costs
        // O((R / R_out)^(2n - 2)) outside, nothing inside
        let (r, k) = (3.0, 1.5);
        for nu in [0.0, 0.3, 0.45] {
            for n in [2usize, 3, 6] {
                for (side, exterior) in [(Side::Exterior, true), (Side::Interior, false)] {
                    let e = energy_by_navier(n, r, 60.0 * r, k, nu, exterior);
                    let kn = disc_stiffness(n, r, k, nu, side);
                    let fd = 2.0 * e / (PI * r);
                    assert!(
                        (fd / kn - 1.0).abs() < 2e-3,
                        "n {n} nu {nu} {side:?}: {fd} vs {kn}"
                    );
                }
            }
        }
    }

    #[test]
    fn breathing_is_shear_outside_and_compression_inside() {
        // n = 0 outside: u_r = U R / r is pure shear (mu); inside: uniform dilation
        // (lambda + mu); both finite where the closed form for n >= 2 is not
        let (r, k, nu) = (2.0, 1.0, 0.25);
        let mu = k * (1.0 - nu);
        let lambda = 2.0 * mu * nu / (1.0 - 2.0 * nu);
        assert!((disc_stiffness(0, r, k, nu, Side::Exterior) - 2.0 * mu / r).abs() < 1e-15);
        let inside = disc_stiffness(0, r, k, nu, Side::Interior);
        assert!((inside - 2.0 * (lambda + mu) / r).abs() < 1e-14);
    }
}
