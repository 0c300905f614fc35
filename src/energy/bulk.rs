//! Bulk elasticity of one cell (issue 24, in progress: the element, not yet a
//! term of [`super::Model`]): a plane-strain solid of Young's modulus E and
//! Poisson ratio nu whose stress-free shape is the cell's rectangle of the
//! stress-free flat state, w* by h*, so that the stress-free flat state stays
//! stress-free (docs/model.md, "Bulk elasticity: the element").
//!
//! One cell is one element through the tissue's thickness, and the tissue
//! bends: a bilinear quadrilateral with full integration locks in bending (its
//! straight edges cannot curve, so a bent cell shears; its energy at the
//! bending of a square cell is several times the beam's). The element here is
//! Wilson's incompatible-modes quadrilateral (Q6: the bilinear field plus
//! (1 - xi^2) and (1 - eta^2) in each component, their four amplitudes
//! condensed out of the stiffness), which is exact for the pure bending of a
//! rectangle; tested against the beam's energy below.
//!
//! The tissue's cells rotate by O(1) angles where it wrinkles, while their
//! strains stay small: the element is corotational. The best-fit rotation R of
//! the cell's four vertices about their centroid onto the reference rectangle
//! (2D Procrustes: cos and sin from the sums of the vertices' dot and cross
//! products with the reference) is taken out, and the linear element acts on
//! the remaining displacements, E = u^T K u / 2 with u_k = R^T (x_k - c) - X_k.
//! The energy is then exactly invariant under rigid motions, zero at the
//! reference, and the linear Q6 for small rotations. Written once, generic
//! over the dual numbers (their gradient and Hessian are exact).

use crate::numeric::Real;

/// The reference rectangle's vertices about its centre, in the cell's order
/// (b_i, b_{i+1}, a_{i+1}, a_i: basal below, apical above).
fn reference(width: f64, height: f64) -> [[f64; 2]; 4] {
    let (w, h) = (0.5 * width, 0.5 * height);
    [[-w, -h], [w, -h], [w, h], [-w, h]]
}

/// The condensed plane-strain stiffness of one cell's reference rectangle,
/// per unit depth, and its vertices about the centre.
#[derive(Debug, Clone, PartialEq)]
pub struct CellStiffness {
    /// 8 x 8, the dofs (x, y) of the four vertices in the cell's order.
    k: [[f64; 8]; 8],
    reference: [[f64; 2]; 4],
}

/// The plane-strain elasticity matrix (stresses xx, yy, xy from strains xx, yy,
/// engineering shear xy).
fn elasticity(young: f64, poisson: f64) -> [[f64; 3]; 3] {
    let c = young / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
    [
        [c * (1.0 - poisson), c * poisson, 0.0],
        [c * poisson, c * (1.0 - poisson), 0.0],
        [0.0, 0.0, c * (1.0 - 2.0 * poisson) / 2.0],
    ]
}

/// The strain-displacement rows (xx, yy, xy) at (xi, eta) of the rectangle:
/// columns the 8 vertex dofs, then (with `incompatible`) the 4 amplitudes of
/// (1 - xi^2) and (1 - eta^2) in x, then in y.
fn strain_rows(width: f64, height: f64, xi: f64, eta: f64) -> [[f64; 12]; 3] {
    let (sx, sy) = (2.0 / width, 2.0 / height);
    let nodes = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
    let mut b = [[0.0; 12]; 3];
    for (i, n) in nodes.iter().enumerate() {
        let dx = 0.25 * n[0] * (1.0 + eta * n[1]) * sx;
        let dy = 0.25 * n[1] * (1.0 + xi * n[0]) * sy;
        b[0][2 * i] = dx;
        b[1][2 * i + 1] = dy;
        b[2][2 * i] = dy;
        b[2][2 * i + 1] = dx;
    }
    let (p1x, p2y) = (-2.0 * xi * sx, -2.0 * eta * sy);
    // x component: (1 - xi^2) a0 + (1 - eta^2) a1; y: (1 - xi^2) a2 + (1 - eta^2) a3
    b[0][8] = p1x;
    b[2][9] = p2y;
    b[1][11] = p2y;
    b[2][10] = p1x;
    b
}

/// sum over the 2 x 2 Gauss points of B^T D B det J, the 12 x 12 stiffness of
/// the vertex dofs and the incompatible amplitudes.
fn integrated(young: f64, poisson: f64, width: f64, height: f64) -> [[f64; 12]; 12] {
    let d = elasticity(young, poisson);
    let g = 1.0 / 3f64.sqrt();
    let det = 0.25 * width * height;
    let mut k = [[0.0; 12]; 12];
    for xi in [-g, g] {
        for eta in [-g, g] {
            let b = strain_rows(width, height, xi, eta);
            for r in 0..12 {
                for c in 0..12 {
                    let mut s = 0.0;
                    for i in 0..3 {
                        for j in 0..3 {
                            s += b[i][r] * d[i][j] * b[j][c];
                        }
                    }
                    k[r][c] += s * det;
                }
            }
        }
    }
    k
}

impl CellStiffness {
    /// The incompatible-modes element of a `width` by `height` rectangle,
    /// Young's modulus `young` and Poisson ratio `poisson` (-1 < nu < 0.5; the
    /// caller validates), its four amplitudes condensed: K = K_uu - K_ua K_aa^-1 K_au.
    pub fn new(young: f64, poisson: f64, width: f64, height: f64) -> Self {
        let full = integrated(young, poisson, width, height);
        let kaa = nalgebra::Matrix4::from_fn(|r, c| full[8 + r][8 + c]);
        let kua = nalgebra::SMatrix::<f64, 8, 4>::from_fn(|r, c| full[r][8 + c]);
        let inv = kaa
            .try_inverse()
            .expect("the incompatible modes' stiffness of a rectangle is definite");
        let cond = kua * inv * kua.transpose();
        let mut k = [[0.0; 8]; 8];
        for (r, row) in k.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = full[r][c] - cond[(r, c)];
            }
        }
        CellStiffness {
            k,
            reference: reference(width, height),
        }
    }

    /// The bilinear element with full integration (no incompatible modes): the
    /// one that locks, for the test that shows the difference.
    #[cfg(test)]
    fn locking(young: f64, poisson: f64, width: f64, height: f64) -> Self {
        let full = integrated(young, poisson, width, height);
        let mut k = [[0.0; 8]; 8];
        for (r, row) in k.iter_mut().enumerate() {
            row.copy_from_slice(&full[r][..8]);
        }
        CellStiffness {
            k,
            reference: reference(width, height),
        }
    }

    /// The cell's elastic energy (per unit depth) at vertices `x` in the cell's
    /// order (b_i, b_{i+1}, a_{i+1}, a_i), corotational: zero at any rigid
    /// motion of the reference rectangle.
    pub fn energy<D: Real>(&self, x: [[D; 2]; 4]) -> D {
        let zero = D::from(0.0);
        let quarter = 0.25;
        let c = [
            (x[0][0] + x[1][0] + x[2][0] + x[3][0]) * quarter,
            (x[0][1] + x[1][1] + x[2][1] + x[3][1]) * quarter,
        ];
        let d: [[D; 2]; 4] = std::array::from_fn(|k| [x[k][0] - c[0], x[k][1] - c[1]]);
        // the rotation that best maps the reference onto d: cos, sin from the
        // sums of dot and cross products (positive dot sum: rotations under pi/2)
        let (mut dot, mut cross) = (zero, zero);
        for (r, dk) in self.reference.iter().zip(&d) {
            dot += dk[0] * r[0] + dk[1] * r[1];
            cross += dk[1] * r[0] - dk[0] * r[1];
        }
        let norm = (dot * dot + cross * cross).sqrt();
        let (cos, sin) = (dot / norm, cross / norm);
        // u_k = R^T d_k - X_k
        let mut u = [zero; 8];
        for k in 0..4 {
            u[2 * k] = d[k][0] * cos + d[k][1] * sin - self.reference[k][0];
            u[2 * k + 1] = d[k][1] * cos - d[k][0] * sin - self.reference[k][1];
        }
        let mut e = zero;
        for r in 0..8 {
            let mut row = zero;
            for c in 0..8 {
                row += u[c] * self.k[r][c];
            }
            e += u[r] * row;
        }
        e * 0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;
    use num_dual::{Dual2SVec64, hessian};
    use proptest::prelude::*;

    const W: f64 = 0.5;
    const H: f64 = 2.0;

    /// The reference rectangle with the cell's lower-left vertex at `at`, its
    /// points displaced by `u(x, y)` (x, y about the centre), rotated by `angle`.
    fn deformed(
        s: &CellStiffness,
        u: impl Fn(f64, f64) -> [f64; 2],
        angle: f64,
        at: [f64; 2],
    ) -> [[f64; 2]; 4] {
        let (sn, cs) = angle.sin_cos();
        std::array::from_fn(|k| {
            let [x, y] = s.reference[k];
            let d = u(x, y);
            let (px, py) = (x + d[0], y + d[1]);
            [at[0] + cs * px - sn * py, at[1] + sn * px + cs * py]
        })
    }

    #[test]
    fn a_rigid_motion_of_the_reference_costs_nothing() {
        let s = CellStiffness::new(10.0, 0.3, W, H);
        for angle in [0.0, 0.3, -1.2, 1.5] {
            let x = deformed(&s, |_, _| [0.0, 0.0], angle, [3.0, -7.0]);
            assert!(s.energy(x).abs() < 1e-24, "{angle}: {}", s.energy(x));
        }
    }

    #[test]
    fn a_uniform_strain_has_the_plane_strain_energy_rotated_or_not() {
        // sigma_yy = 0: e_yy = -nu / (1 - nu) e_xx, energy E e^2 / (2 (1 - nu^2)) per area
        let (e, nu, strain) = (10.0, 0.3, 1e-4);
        let s = CellStiffness::new(e, nu, W, H);
        let want = e * strain * strain / (2.0 * (1.0 - nu * nu)) * W * H;
        for angle in [0.0, 0.8] {
            let x = deformed(
                &s,
                |x, y| [strain * x, -nu / (1.0 - nu) * strain * y],
                angle,
                [0.0, 0.0],
            );
            let got = s.energy(x);
            assert!((got / want - 1.0).abs() < 1e-6, "{angle}: {got} vs {want}");
        }
    }

    #[test]
    fn pure_bending_has_the_plate_s_energy_and_the_bilinear_element_locks() {
        // u_x = kappa x y, u_y = -kappa x^2 / 2 - nu / (1 - nu) kappa y^2 / 2: the
        // plate's energy D kappa^2 W / 2, D = E H^3 / (12 (1 - nu^2))
        let (e, nu, kappa) = (10.0, 0.3, 1e-4);
        for (w, h) in [(W, H), (1.0, 1.0), (2.0, 0.5)] {
            let s = CellStiffness::new(e, nu, w, h);
            let bend = |x: f64, y: f64| {
                [
                    kappa * x * y,
                    -0.5 * kappa * x * x - 0.5 * nu / (1.0 - nu) * kappa * y * y,
                ]
            };
            let want = e * h.powi(3) / (12.0 * (1.0 - nu * nu)) * kappa * kappa * w / 2.0;
            let got = s.energy(deformed(&s, bend, 0.4, [1.0, 2.0]));
            assert!(
                (got / want - 1.0).abs() < 1e-9,
                "{w} x {h}: {got} vs {want}"
            );
            // the bilinear element: its straight edges shear, more the wider the
            // cell (1.25, 1.57 and 6.8 times the plate's energy at these shapes)
            let q4 = CellStiffness::locking(e, nu, w, h);
            let locked = q4.energy(deformed(&q4, bend, 0.4, [1.0, 2.0]));
            assert!(locked / want > 1.1, "{w} x {h}: {}", locked / want);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]

        /// The dual numbers' gradient and Hessian against central differences of
        /// the energy, on random shapes near the reference and rotated.
        #[test]
        fn derivatives_match_central_differences(
            angle in -1.2..1.2f64, d in proptest::collection::vec(-0.1..0.1f64, 8),
            nu in -0.5..0.45f64,
        ) {
            let s = CellStiffness::new(7.0, nu, W, H);
            let x0 = deformed(&s, |_, _| [0.0, 0.0], angle, [0.2, 0.4]);
            let flat: Vec<f64> = (0..8).map(|k| x0[k / 2][k % 2] + d[k]).collect();
            let v = SVector::<f64, 8>::from_column_slice(&flat);
            let (_, g, h) = hessian(|y: SVector<Dual2SVec64<8>, 8>| {
                s.energy(std::array::from_fn(|k| [y[2 * k], y[2 * k + 1]]))
            }, &v);
            let e = |y: &[f64]| s.energy(std::array::from_fn(|k| [y[2 * k], y[2 * k + 1]]));
            let step = 1e-5;
            for i in 0..8 {
                let (mut p, mut m) = (flat.clone(), flat.clone());
                p[i] += step;
                m[i] -= step;
                let fd = (e(&p) - e(&m)) / (2.0 * step);
                prop_assert!((fd - g[i]).abs() <= 1e-6 * (1.0 + g[i].abs()), "g[{i}]: {fd} vs {}", g[i]);
                for j in 0..8 {
                    let gd = |y: &[f64]| {
                        let w = SVector::<f64, 8>::from_column_slice(y);
                        hessian(|z: SVector<Dual2SVec64<8>, 8>| {
                            s.energy(std::array::from_fn(|k| [z[2 * k], z[2 * k + 1]]))
                        }, &w).1[j]
                    };
                    let fdh = (gd(&p) - gd(&m)) / (2.0 * step);
                    prop_assert!((fdh - h[(j, i)]).abs() <= 1e-5 * (1.0 + h[(j, i)].abs()), "H[{j}, {i}]: {fdh} vs {}", h[(j, i)]);
                }
            }
        }
    }
}
