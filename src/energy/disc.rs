//! A ring's elastic environment (docs/model.md, "A ring's environment"): the
//! strip's half-space carried to the disc. The basal vertices' radial
//! displacements r_j = |b_j - c| - R_s from their mean c (the continuum is
//! translation invariant: its n = 1 stiffness is 0) enter as
//!
//!   E_e = (L / 2N^2) sum_n k_n |rhat_n|^2,   rhat_n = sum_j r_j e^{-2 pi i n j / N},
//!
//! L = 2 pi R_s the rest circumference and k_n Michell's stiffness of mode n
//! ([`disc_stiffness`]): for r(theta) = U cos(n theta) it is (1/2) k_n U^2 pi R_s,
//! the continuum's energy. The vertex index is the material coordinate, as
//! on the strip. Non-local: its Hessian is applied as an operator.

use super::stroma::Spectral;
use crate::params::RingParams;
use crate::theory::disc::{Side, disc_stiffness};
use std::f64::consts::PI;

/// The elastic environment of a ring of N cells, rest radius R_s.
#[derive(Debug, Clone, PartialEq)]
pub struct Disc {
    spectral: Spectral,
    /// L = 2 pi R_s.
    length: f64,
    rest: f64,
}

impl Disc {
    /// The environment of `r` (elastic, K = `environment_stiffness`) at rest
    /// radius `rest`.
    pub fn new(r: &RingParams, rest: f64) -> Disc {
        let n = r.cells.n_cells;
        let kernel = (0..n)
            .map(|m| {
                let mm = m.min(n - m);
                disc_stiffness(
                    mm,
                    rest,
                    r.environment_stiffness,
                    r.poisson(),
                    Side::of(r.apical),
                )
            })
            .collect();
        Disc {
            spectral: Spectral::new(kernel),
            length: 2.0 * PI * rest,
            rest,
        }
    }

    /// k_n of angular mode n.
    pub fn mode_stiffness(&self, n: usize) -> f64 {
        self.spectral.mode_stiffness(n)
    }

    /// The stiffness of mode n per basal vertex, L k_n / N: its Bloch block's
    /// radial entry (u_j = U e^{i 2 pi n j / N} costs N |U|^2 L k_n / N).
    pub fn vertex_stiffness(&self, n: usize, n_cells: usize) -> f64 {
        self.length * self.mode_stiffness(n) / n_cells as f64
    }

    /// The rest radius R_s.
    pub fn rest(&self) -> f64 {
        self.rest
    }

    /// d_j = b_j - c, |d_j| and the unit vector e_j, for each basal vertex of x.
    fn offsets(x: &[f64]) -> Vec<([f64; 2], f64)> {
        let n = x.len() / 4;
        let c = (0..n).fold([0.0, 0.0], |c, j| [c[0] + x[4 * j], c[1] + x[4 * j + 1]]);
        let c = [c[0] / n as f64, c[1] / n as f64];
        (0..n)
            .map(|j| {
                let d = [x[4 * j] - c[0], x[4 * j + 1] - c[1]];
                let rho = d[0].hypot(d[1]);
                let inv = if rho > 0.0 { 1.0 / rho } else { 0.0 };
                ([d[0] * inv, d[1] * inv], rho)
            })
            .collect()
    }

    /// Subtracts the mean of the per-vertex vectors `v` (the chain rule through
    /// c) and adds them into the basal components of `out`.
    fn add_centred(v: &[[f64; 2]], out: &mut [f64]) {
        let n = v.len() as f64;
        let m = v
            .iter()
            .fold([0.0, 0.0], |m, p| [m[0] + p[0] / n, m[1] + p[1] / n]);
        for (j, p) in v.iter().enumerate() {
            out[4 * j] += p[0] - m[0];
            out[4 * j + 1] += p[1] - m[1];
        }
    }

    /// E_e at x (all the ring's variables), its gradient added into `grad` when given.
    pub fn energy_gradient(&self, x: &[f64], grad: Option<&mut [f64]>) -> f64 {
        let off = Self::offsets(x);
        let r: Vec<f64> = off.iter().map(|(_, rho)| rho - self.rest).collect();
        let Some(g) = grad else {
            return self.spectral.energy_gradient(self.length, &r, None);
        };
        let mut gr = vec![0.0; r.len()];
        let e = self
            .spectral
            .energy_gradient(self.length, &r, Some(&mut gr));
        let v: Vec<[f64; 2]> = off
            .iter()
            .zip(&gr)
            .map(|((u, _), g)| [g * u[0], g * u[1]])
            .collect();
        Self::add_centred(&v, g);
        e
    }

    /// Adds H v to `out`, H the exact Hessian of E_e at x: with delta d_j =
    /// v_j - mean(v), delta r_j = e_j . delta d_j, and g_r = dE/dr,
    /// delta (dE/dd_j) = (C delta r)_j e_j + g_r,j (delta d_j - e_j delta r_j) / |d_j|,
    /// then centred again (C the circulant of the kernel). O(N log N).
    pub fn apply(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let off = Self::offsets(x);
        let n = off.len();
        let r: Vec<f64> = off.iter().map(|(_, rho)| rho - self.rest).collect();
        let mut gr = vec![0.0; n];
        self.spectral
            .energy_gradient(self.length, &r, Some(&mut gr));
        let mean = (0..n).fold([0.0, 0.0], |m, j| {
            [m[0] + v[4 * j] / n as f64, m[1] + v[4 * j + 1] / n as f64]
        });
        let dd: Vec<[f64; 2]> = (0..n)
            .map(|j| [v[4 * j] - mean[0], v[4 * j + 1] - mean[1]])
            .collect();
        let dr: Vec<f64> = dd
            .iter()
            .zip(&off)
            .map(|(d, (u, _))| u[0] * d[0] + u[1] * d[1])
            .collect();
        let mut cdr = vec![0.0; n];
        self.spectral.apply(self.length, &dr, &mut cdr);
        let w: Vec<[f64; 2]> = (0..n)
            .map(|j| {
                let ((u, rho), d) = (off[j], dd[j]);
                let curv = if rho > 0.0 { gr[j] / rho } else { 0.0 };
                [
                    cdr[j] * u[0] + curv * (d[0] - u[0] * dr[j]),
                    cdr[j] * u[1] + curv * (d[1] - u[1] * dr[j]),
                ]
            })
            .collect();
        Self::add_centred(&w, out);
    }

    /// r = E3[phi, phi, .] (all variables) and E4[phi^4] of the term at x, exact:
    /// along x + t phi each d_j moves by delta_j = phi_j - mean(phi) (basal), so
    /// rho_j = |d_j + t delta_j| has the derivatives, with u = e_j . delta_j and
    /// w^2 = |delta_j|^2 - u^2,
    ///
    ///   rho_1 = u,  rho_2 = w^2 / rho,  rho_3 = -3 u w^2 / rho^2,
    ///   rho_4 = 3 w^2 (4 u^2 - w^2) / rho^3,
    ///
    /// and with E = r^T M r / 2 (M the kernel's circulant, applied by FFT),
    /// E4 = 3 rho_2^T M rho_2 + 4 rho_1^T M rho_3 + r^T M rho_4, and r the
    /// gradient of E2 = rho_1^T M rho_1 + r^T M rho_2 in x (for the ring's weakly
    /// nonlinear coefficient, docs/model.md).
    pub fn third_and_fourth(&self, x: &[f64], phi: &[f64]) -> (Vec<f64>, f64) {
        let off = Self::offsets(x);
        let n = off.len();
        let mean = (0..n).fold([0.0, 0.0], |m, j| {
            [
                m[0] + phi[4 * j] / n as f64,
                m[1] + phi[4 * j + 1] / n as f64,
            ]
        });
        let delta: Vec<[f64; 2]> = (0..n)
            .map(|j| [phi[4 * j] - mean[0], phi[4 * j + 1] - mean[1]])
            .collect();
        let mut d = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut r0 = vec![0.0; n];
        for j in 0..n {
            let ((e, rho), dl) = (off[j], delta[j]);
            let u = e[0] * dl[0] + e[1] * dl[1];
            let w2 = dl[0] * dl[0] + dl[1] * dl[1] - u * u;
            r0[j] = rho - self.rest;
            d[0][j] = u;
            d[1][j] = w2 / rho;
            d[2][j] = -3.0 * u * w2 / (rho * rho);
            d[3][j] = 3.0 * w2 * (4.0 * u * u - w2) / (rho * rho * rho);
        }
        let m = |v: &[f64]| {
            let mut out = vec![0.0; n];
            self.spectral.apply(self.length, v, &mut out);
            out
        };
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let (m0, m1, m2) = (m(&r0), m(&d[0]), m(&d[1]));
        let e4 = 3.0 * dot(&d[1], &m2) + 4.0 * dot(&d[0], &m(&d[2])) + dot(&r0, &m(&d[3]));
        // grad_d of E2: 2 (M rho_1)_j grad rho_1j + (M rho_2)_j e_j + (M r)_j grad rho_2j
        let v: Vec<[f64; 2]> = (0..n)
            .map(|j| {
                let ((e, rho), dl) = (off[j], delta[j]);
                let (u, w2) = (d[0][j], d[1][j] * rho);
                let perp = [(dl[0] - e[0] * u) / rho, (dl[1] - e[1] * u) / rho];
                let grad_rho2 = [
                    -2.0 * u * perp[0] / rho - w2 * e[0] / (rho * rho),
                    -2.0 * u * perp[1] / rho - w2 * e[1] / (rho * rho),
                ];
                [0, 1].map(|c| 2.0 * m1[j] * perp[c] + m2[j] * e[c] + m0[j] * grad_rho2[c])
            })
            .collect();
        let mut r = vec![0.0; x.len()];
        Self::add_centred(&v, &mut r);
        (r, e4)
    }

    /// Every entry (row, column, value) of the term's dense Hessian at x, column
    /// by column from [`Disc::apply`]: O(N^2 log N), for dense checks at small N.
    pub fn dense_entries(&self, x: &[f64], mut put: impl FnMut(usize, usize, f64)) {
        let dim = x.len();
        let mut e = vec![0.0; dim];
        for j in 0..dim {
            e[j] = 1.0;
            let mut col = vec![0.0; dim];
            self.apply(x, &e, &mut col);
            e[j] = 0.0;
            for (i, v) in col.into_iter().enumerate() {
                put(i, j, v);
            }
        }
    }

    /// L max_n k_n / N, the stiffest mode's stiffness per vertex, on both
    /// components of every basal vertex of a ring of `n_cells` (all variables;
    /// apical entries 0): a stand-in for the term in a sparse preconditioner.
    pub fn vertex_diagonal(&self, n_cells: usize) -> Vec<f64> {
        let k = (0..n_cells)
            .map(|m| self.vertex_stiffness(m, n_cells))
            .fold(0.0, f64::max);
        (0..4 * n_cells)
            .map(|i| if i % 4 < 2 { k } else { 0.0 })
            .collect()
    }

    /// E_e on any number type by the O(N^2) sum (the tests' reference).
    #[cfg(test)]
    pub fn energy_generic<D: crate::numeric::Real>(&self, x: &[D]) -> D {
        let n = x.len() / 4;
        let (mut cx, mut cy) = (D::from(0.0), D::from(0.0));
        for j in 0..n {
            cx += x[4 * j] / n as f64;
            cy += x[4 * j + 1] / n as f64;
        }
        let r: Vec<D> = (0..n)
            .map(|j| {
                let (dx, dy) = (x[4 * j] - cx, x[4 * j + 1] - cy);
                (dx * dx + dy * dy).sqrt() - self.rest
            })
            .collect();
        self.spectral.energy_generic(D::from(self.length), &r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Apical, EnvironmentModel, Params};
    use crate::ring::Ring;
    use num_dual::{DualSVec64, gradient};

    fn params(n: usize, apical: Apical, nu: f64) -> RingParams {
        RingParams {
            environment_stiffness: 1.3,
            environment_model: EnvironmentModel::Elastic,
            environment_poisson: Some(nu),
            ..RingParams::new(Params::new(n), apical)
        }
    }

    fn noisy(r: &RingParams, seed: u64) -> Ring {
        let radii = crate::theory::ring::incompressible_radii(r);
        Ring::circle(radii, r.cells.n_cells, r.apical)
            .with_mode(0.1, 3)
            .with_noise(0.05, seed)
    }

    #[test]
    fn a_cosine_costs_the_continuum_s_energy() {
        // r = R_s + U cos(n theta_j): (1/2) k_n U^2 pi R_s (the sum of cos^2 over
        // the vertices is exact), for the exterior and the interior alike
        for apical in [Apical::Inside, Apical::Outside] {
            let r = params(40, apical, 0.3);
            let disc = Disc::new(&r, 5.0);
            for (n, u) in [(0usize, 0.2), (2, 0.1), (7, 0.05)] {
                let mut x = vec![0.0; 4 * 40];
                for j in 0..40 {
                    let t = 2.0 * PI * j as f64 / 40.0;
                    let rho = 5.0 + u * (n as f64 * t).cos();
                    x[4 * j] = rho * t.cos();
                    x[4 * j + 1] = rho * t.sin();
                }
                let e = disc.energy_gradient(&x, None);
                let share = if n == 0 { 2.0 } else { 1.0 };
                let want = 0.5 * disc.mode_stiffness(n) * u * u * PI * 5.0 * share;
                // the mean c moves off the origin only at n = 1
                assert!(
                    (e / want - 1.0).abs() < 1e-12,
                    "{apical:?} n {n}: {e} vs {want}"
                );
            }
        }
    }

    #[test]
    fn the_third_and_fourth_derivatives_are_the_gradient_s_differences() {
        // r = E3[phi, phi, .] against the second difference of the gradient along
        // phi, E4 against the difference of r . phi along phi
        for apical in [Apical::Inside, Apical::Outside] {
            let r = params(12, apical, 0.3);
            let ring = noisy(&r, 4);
            let disc = Disc::new(
                &r,
                0.9 * crate::theory::ring::incompressible_radii(&r).basal,
            );
            let x = &ring.dofs;
            let phi: Vec<f64> = (0..x.len()).map(|k| ((k as f64) * 0.913).sin()).collect();
            let (r3, e4) = disc.third_and_fourth(x, &phi);
            let at = |s: f64| -> Vec<f64> { x.iter().zip(&phi).map(|(a, b)| a + s * b).collect() };
            let grad = |s: f64| {
                let mut g = vec![0.0; x.len()];
                disc.energy_gradient(&at(s), Some(&mut g));
                g
            };
            // the second difference at two steps, extrapolated: its O(s^2) error
            // is large where the ring comes near its centre (apical outside)
            let second = |s: f64| -> Vec<f64> {
                let (gp, g0, gm) = (grad(s), grad(0.0), grad(-s));
                (0..x.len())
                    .map(|k| (gp[k] - 2.0 * g0[k] + gm[k]) / (s * s))
                    .collect()
            };
            let (fine, coarse) = (second(5e-4), second(1e-3));
            let scale = r3.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for k in 0..x.len() {
                let fd = (4.0 * fine[k] - coarse[k]) / 3.0;
                assert!(
                    (fd - r3[k]).abs() < 1e-6 * scale,
                    "{apical:?} {k}: {fd} vs {}",
                    r3[k]
                );
            }
            // E4 = d/dt (r(x + t phi) . phi): the central difference of the checked r
            let r_phi = |t: f64| {
                let (rt, _) = disc.third_and_fourth(&at(t), &phi);
                rt.iter().zip(&phi).map(|(a, b)| a * b).sum::<f64>()
            };
            let d = |h: f64| (r_phi(h) - r_phi(-h)) / (2.0 * h);
            let fd4 = (4.0 * d(5e-5) - d(1e-4)) / 3.0;
            assert!(
                (fd4 - e4).abs() < 1e-6 * e4.abs(),
                "{apical:?}: E4 {e4} vs {fd4}"
            );
        }
    }

    #[test]
    fn gradient_and_hessian_are_exact_and_translations_free() {
        for (apical, seed) in [(Apical::Inside, 3), (Apical::Outside, 11)] {
            let r = params(12, apical, 0.4);
            let ring = noisy(&r, seed);
            let disc = Disc::new(
                &r,
                0.9 * crate::theory::ring::incompressible_radii(&r).basal,
            );
            let x = &ring.dofs;
            let dim = x.len();
            let mut g = vec![0.0; dim];
            let e = disc.energy_gradient(x, Some(&mut g));
            // the gradient against the O(N^2) sum on dual numbers (exact)
            let (e2, g2) = gradient(
                |v: nalgebra::SVector<DualSVec64<48>, 48>| disc.energy_generic(v.as_slice()),
                &nalgebra::SVector::<f64, 48>::from_column_slice(x),
            );
            assert!((e - e2).abs() <= 1e-12 * e2.abs());
            for k in 0..dim {
                assert!(
                    (g[k] - g2[k]).abs() <= 1e-11 * (1.0 + g2[k].abs()),
                    "dof {k}"
                );
            }
            // the Hessian's columns against central differences of the gradient
            let h = 1e-6;
            for k in 0..dim {
                let mut v = vec![0.0; dim];
                v[k] = 1.0;
                let mut hv = vec![0.0; dim];
                disc.apply(x, &v, &mut hv);
                let (mut p, mut m) = (x.clone(), x.clone());
                p[k] += h;
                m[k] -= h;
                let (mut gp, mut gm) = (vec![0.0; dim], vec![0.0; dim]);
                disc.energy_gradient(&p, Some(&mut gp));
                disc.energy_gradient(&m, Some(&mut gm));
                for i in 0..dim {
                    let fd = (gp[i] - gm[i]) / (2.0 * h);
                    assert!(
                        (hv[i] - fd).abs() <= 1e-6 * (1.0 + fd.abs()),
                        "({i}, {k}): {} vs {fd}",
                        hv[i]
                    );
                }
            }
            let moved: Vec<f64> = x
                .chunks_exact(2)
                .flat_map(|p| [p[0] + 0.7, p[1] - 0.4])
                .collect();
            assert!((disc.energy_gradient(&moved, None) - e).abs() <= 1e-12 * e);
        }
    }
}
