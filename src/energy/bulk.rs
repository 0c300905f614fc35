//! Bulk elasticity of one cell: a plane-strain solid of Young's modulus E and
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellStiffness {
    /// 8 x 8, the dofs (x, y) of the four vertices in the cell's order.
    k: [[f64; 8]; 8],
    reference: [[f64; 2]; 4],
}

/// The plane-strain elasticity matrix (stresses xx, yy, xy from strains xx, yy,
/// engineering shear xy).
fn elasticity(young: f64, poisson: f64) -> [[f64; 3]; 3] {
    let (c11, c12, c66) = crate::params::plane_strain_moduli(young, poisson);
    [[c11, c12, 0.0], [c12, c11, 0.0], [0.0, 0.0, c66]]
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

/// One cell's rotation and element displacements ([`CellStiffness::kinematics`]).
struct Kinematics {
    cos: f64,
    sin: f64,
    norm: f64,
    v: [[f64; 2]; 4],
    u: [f64; 8],
    f: [f64; 8],
}

impl Kinematics {
    /// m = sum_k f_k . J^T v_k: the element forces' torque in the rotated frame.
    fn torque(&self) -> f64 {
        (0..4)
            .map(|k| self.f[2 * k] * self.v[k][1] - self.f[2 * k + 1] * self.v[k][0])
            .sum()
    }

    /// d theta / d x_j = J R X_j / |(dot, cross)|.
    fn angle_gradient(&self, xr: [f64; 2]) -> [f64; 2] {
        let s = [
            self.cos * xr[0] - self.sin * xr[1],
            self.sin * xr[0] + self.cos * xr[1],
        ];
        [-s[1] / self.norm, s[0] / self.norm]
    }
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

    /// The element of the cells of `p`: its stress-free rectangle w* by H*, its
    /// E and nu; None without bulk elasticity (E = 0).
    pub fn of(p: &crate::params::Params) -> Option<Self> {
        p.has_bulk().then(|| {
            CellStiffness::new(
                p.young_modulus,
                p.poisson_ratio,
                p.stress_free_width(),
                p.stress_free_height(),
            )
        })
    }

    /// K v. K is symmetric, so its rows are its columns: summed column by
    /// column, the eight entries accumulate side by side (packed instructions)
    /// rather than as eight sequential dot products.
    #[inline]
    fn times(&self, v: &[f64; 8]) -> [f64; 8] {
        let mut out = [0.0; 8];
        for (col, &vc) in self.k.iter().zip(v) {
            for (o, &kc) in out.iter_mut().zip(col) {
                *o += kc * vc;
            }
        }
        out
    }

    /// The rotation and the element's displacements of vertices `x`: (cos, sin,
    /// |(dot, cross)|, v_k = R^T (x_k - c), u = v - X, f = K u).
    #[inline]
    fn kinematics(&self, x: &[[f64; 2]; 4]) -> Kinematics {
        let c = [
            0.25 * (x[0][0] + x[1][0] + x[2][0] + x[3][0]),
            0.25 * (x[0][1] + x[1][1] + x[2][1] + x[3][1]),
        ];
        let (mut dot, mut cross) = (0.0, 0.0);
        for (r, xk) in self.reference.iter().zip(x) {
            let d = [xk[0] - c[0], xk[1] - c[1]];
            dot += d[0] * r[0] + d[1] * r[1];
            cross += d[1] * r[0] - d[0] * r[1];
        }
        let norm = (dot * dot + cross * cross).sqrt();
        let (cos, sin) = (dot / norm, cross / norm);
        let mut v = [[0.0; 2]; 4];
        let mut u = [0.0; 8];
        for k in 0..4 {
            let d = [x[k][0] - c[0], x[k][1] - c[1]];
            v[k] = [d[0] * cos + d[1] * sin, d[1] * cos - d[0] * sin];
            u[2 * k] = v[k][0] - self.reference[k][0];
            u[2 * k + 1] = v[k][1] - self.reference[k][1];
        }
        let f = self.times(&u);
        Kinematics {
            cos,
            sin,
            norm,
            v,
            u,
            f,
        }
    }

    /// The energy and its gradient, by hand (the fast path; checked against
    /// the dual numbers). With f = K u, m = sum_k f_k x v_k (z of the cross
    /// product) and t_j = J R X_j / |(dot, cross)| the rotation angle's gradient:
    /// g_j = R f_j + m t_j (the centroid drops out: sum_k f_k = 0).
    pub fn energy_gradient(&self, x: &[[f64; 2]; 4]) -> (f64, [[f64; 2]; 4]) {
        let k = self.kinematics(x);
        let e = 0.5 * (0..8).map(|r| k.u[r] * k.f[r]).sum::<f64>();
        let m = k.torque();
        let mut g = [[0.0; 2]; 4];
        for (j, gj) in g.iter_mut().enumerate() {
            let (fx, fy) = (k.f[2 * j], k.f[2 * j + 1]);
            let t = k.angle_gradient(self.reference[j]);
            *gj = [
                k.cos * fx - k.sin * fy + m * t[0],
                k.sin * fx + k.cos * fy + m * t[1],
            ];
        }
        (e, g)
    }

    /// The energy, its gradient and its Hessian by hand (8 dofs, the vertices'
    /// (x, y) in the cell's order). With Q = diag(R^T), w_k = J^T v_k, s_j =
    /// R X_j, r_j = J R f_j (J the rotation by pi/2):
    ///
    ///   H = Q^T K Q + p t^T + t p^T + alpha t t^T,
    ///   p = Q^T K w + r - (m / |.|) s,  alpha = w^T K w - sum_k f_k . v_k,
    ///
    /// from u = R^T(theta) (x - c) - X, theta's Hessian -(s t^T + t s^T) / |.|.
    pub fn energy_gradient_hessian(&self, x: &[[f64; 2]; 4]) -> (f64, [f64; 8], [[f64; 8]; 8]) {
        let k = self.kinematics(x);
        let (cs, sn) = (k.cos, k.sin);
        let e = 0.5 * (0..8).map(|r| k.u[r] * k.f[r]).sum::<f64>();
        let m = k.torque();
        let mut t = [0.0; 8];
        let mut s = [0.0; 8];
        let mut w = [0.0; 8];
        let mut r = [0.0; 8];
        let mut g = [0.0; 8];
        let mut fv = 0.0;
        for j in 0..4 {
            let xr = self.reference[j];
            let tj = k.angle_gradient(xr);
            let (fx, fy) = (k.f[2 * j], k.f[2 * j + 1]);
            let rf = [cs * fx - sn * fy, sn * fx + cs * fy];
            t[2 * j] = tj[0];
            t[2 * j + 1] = tj[1];
            s[2 * j] = cs * xr[0] - sn * xr[1];
            s[2 * j + 1] = sn * xr[0] + cs * xr[1];
            w[2 * j] = k.v[j][1];
            w[2 * j + 1] = -k.v[j][0];
            r[2 * j] = -rf[1];
            r[2 * j + 1] = rf[0];
            g[2 * j] = rf[0] + m * tj[0];
            g[2 * j + 1] = rf[1] + m * tj[1];
            fv += fx * k.v[j][0] + fy * k.v[j][1];
        }
        // K Q: column (2j + b) is sum_a K[., 2j + a] R^T[a][b]
        let rt = [[cs, sn], [-sn, cs]];
        let mut kq = [[0.0; 8]; 8];
        for (row, kr) in kq.iter_mut().zip(&self.k) {
            for j in 0..4 {
                for b in 0..2 {
                    row[2 * j + b] = kr[2 * j] * rt[0][b] + kr[2 * j + 1] * rt[1][b];
                }
            }
        }
        let kw = self.times(&w);
        let wkw: f64 = (0..8).map(|i| w[i] * kw[i]).sum();
        let alpha = wkw - fv;
        let beta = m / k.norm;
        // p = Q^T K w + r - beta s
        let mut p = [0.0; 8];
        for j in 0..4 {
            for b in 0..2 {
                let qkw = rt[0][b] * kw[2 * j] + rt[1][b] * kw[2 * j + 1];
                p[2 * j + b] = qkw + r[2 * j + b] - beta * s[2 * j + b];
            }
        }
        let mut h = [[0.0; 8]; 8];
        for i in 0..4 {
            for a in 0..2 {
                let row = 2 * i + a;
                for c in 0..8 {
                    // Q^T K Q: rows 2i + a are sum_b' R^T[b'][a] (KQ)[2i + b'][.]
                    let qkq = rt[0][a] * kq[2 * i][c] + rt[1][a] * kq[2 * i + 1][c];
                    h[row][c] = qkq + p[row] * t[c] + t[row] * p[c] + alpha * t[row] * t[c];
                }
            }
        }
        (e, g, h)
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
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The hand-written gradient and Hessian against the dual numbers', on
        /// random shapes, rotated by up to 3 radians, strained by up to 30 %.
        #[test]
        fn the_hand_written_derivatives_are_the_duals(
            angle in -3.0..3.0f64, d in proptest::collection::vec(-0.15..0.15f64, 8),
            nu in -0.9..0.49f64, w in 0.3..2.0f64, h in 0.3..3.0f64,
        ) {
            let s = CellStiffness::new(3.0, nu, w, h);
            let x0 = deformed(&s, |_, _| [0.0, 0.0], angle, [0.7, -0.4]);
            let flat: Vec<f64> = (0..8).map(|k| x0[k / 2][k % 2] + d[k]).collect();
            let x: [[f64; 2]; 4] = std::array::from_fn(|k| [flat[2 * k], flat[2 * k + 1]]);
            let v = SVector::<f64, 8>::from_column_slice(&flat);
            let (e, g, hd) = hessian(|y: SVector<Dual2SVec64<8>, 8>| {
                s.energy(std::array::from_fn(|k| [y[2 * k], y[2 * k + 1]]))
            }, &v);
            let (e1, g1) = s.energy_gradient(&x);
            let (e2, g2, h2) = s.energy_gradient_hessian(&x);
            let scale = 1.0 + hd.abs().max();
            prop_assert!((e1 - e).abs() <= 1e-12 * (1.0 + e.abs()) && (e2 - e).abs() <= 1e-12 * (1.0 + e.abs()));
            for i in 0..8 {
                prop_assert!((g1[i / 2][i % 2] - g[i]).abs() <= 1e-11 * scale, "g[{i}]: {} vs {}", g1[i / 2][i % 2], g[i]);
                prop_assert!((g2[i] - g[i]).abs() <= 1e-11 * scale);
                for j in 0..8 {
                    prop_assert!((h2[i][j] - hd[(i, j)]).abs() <= 1e-11 * scale, "H[{i}, {j}]: {} vs {}", h2[i][j], hd[(i, j)]);
                }
            }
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
