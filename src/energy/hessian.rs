//! The exact Hessian on the energy's small local stencils.
//!
//! Each site i contributes three local pieces: cell i (area, apical, basal and
//! stroma terms; 8 dofs), lateral edge i (4 dofs) and BM bending at basal
//! vertex i (6 dofs). The same pieces serve the sparse Hessian (Newton), the
//! dense one (small problems: the nonlinear infer's implicit derivatives, the
//! tests) and the Bloch blocks of the stability analysis.
//!
//! Two ways to the pieces' derivatives: the hand-written second derivatives
//! ([`Model::for_site`], [`Model::for_each_local_hessian`]), the fast path every
//! caller uses; and num-dual's hyper-dual numbers on the one generic energy
//! ([`Coefficients::piece_energy`]), exact by construction, kept as the tests'
//! reference for the hand-written ones (`*_by_duals`, test builds only).

use super::{Coefficients, Coordinates, Model, area, bending, stroma, tension};
use crate::geometry;
use crate::numeric::Real;
use crate::tissue::{AX, AY, BX, BY};
use nalgebra::{DMatrix, SVector};
#[cfg(test)]
use num_dual::{Dual2SVec64, hessian};

/// Which local piece of the energy a [`LocalHessian`] belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TermKind {
    /// Area, apical, basal and stroma terms of cell i.
    Cell,
    /// Lateral edge i.
    Lateral,
    /// BM bending at basal vertex i.
    Bending,
    /// Cell i's bulk elasticity (E > 0).
    Bulk,
}

/// One local piece of the energy with its exact gradient and Hessian.
pub struct LocalHessian<'a> {
    /// Site i the piece belongs to.
    pub site: usize,
    /// Which piece.
    pub kind: TermKind,
    /// Its variables as (lateral-edge offset from i, component BX/BY/AX/AY).
    pub vars: &'a [(isize, usize)],
    /// Value of the piece.
    pub value: f64,
    /// Gradient, one entry per variable.
    pub grad: &'a [f64],
    /// Hessian, row-major, vars.len() squared entries.
    pub hess: &'a [f64],
}

const CELL_VARS: [(isize, usize); 8] = [
    (0, BX),
    (0, BY),
    (0, AX),
    (0, AY),
    (1, BX),
    (1, BY),
    (1, AX),
    (1, AY),
];
const LATERAL_VARS: [(isize, usize); 4] = [(0, BX), (0, BY), (0, AX), (0, AY)];
const BENDING_VARS: [(isize, usize); 6] = [(-1, BX), (-1, BY), (0, BX), (0, BY), (1, BX), (1, BY)];
/// The cell's vertices in the bulk element's order: b_i, b_{i+1}, a_{i+1}, a_i.
const BULK_VARS: [(isize, usize); 8] = [
    (0, BX),
    (0, BY),
    (1, BX),
    (1, BY),
    (1, AX),
    (1, AY),
    (0, AX),
    (0, AY),
];

/// Unwrapped values of `vars` around site i.
fn gather<const M: usize>(
    x: &[f64],
    fr: Coordinates<f64>,
    i: usize,
    vars: &[(isize, usize); M],
) -> SVector<f64, M> {
    let mut v = SVector::<f64, M>::zeros();
    gather_into(x, fr, i, vars, v.as_mut_slice());
    v
}

/// Unwrapped values of `vars` (a piece's variables, [`Coefficients::pieces`])
/// around site i of stored coordinates in a frame, written into `out`.
pub fn gather_into(
    x: &[f64],
    fr: Coordinates<f64>,
    i: usize,
    vars: &[(isize, usize)],
    out: &mut [f64],
) {
    let n = (x.len() / 4) as isize;
    for (o, &(off, comp)) in out.iter_mut().zip(vars) {
        let j = i as isize + off;
        let shift = if comp == BX || comp == AX {
            off as f64 * fr.step + j.div_euclid(n) as f64 * fr.wrap
        } else {
            0.0
        };
        *o = x[4 * j.rem_euclid(n) as usize + comp] + shift;
    }
}

/// The index in stored coordinates of a piece variable (offset, component) of site i.
pub fn dof_index(n: usize, i: usize, (off, comp): (isize, usize)) -> usize {
    4 * (i as isize + off).rem_euclid(n as isize) as usize + comp
}

#[cfg(test)]
type D2<const M: usize> = Dual2SVec64<M>;

impl Coefficients {
    #[cfg(test)]
    fn cell_piece<const M: usize>(&self, v: &SVector<D2<M>, M>) -> D2<M> {
        self.piece_energy(TermKind::Cell, v.as_slice())
    }

    /// One local piece's energy, generic over the number type; `v` holds the
    /// piece's variables ([`Coefficients::pieces`]) unwrapped around its site.
    pub fn piece_energy<D: Real>(&self, kind: TermKind, v: &[D]) -> D {
        match kind {
            TermKind::Cell => {
                let (b, a, bn, an) = ([v[0], v[1]], [v[2], v[3]], [v[4], v[5]], [v[6], v[7]]);
                let mut e = area::area_energy(
                    self.area_modulus,
                    self.cell_area,
                    geometry::cell_area(b, bn, an, a),
                ) + tension::tension_energy(self.apical, a, an)
                    + tension::tension_energy(self.basal, b, bn);
                if self.k_bar != 0.0 {
                    e += stroma::stroma_energy(self.k_bar, b, bn);
                }
                if self.k_fluid != 0.0 {
                    e += stroma::fluid_energy(self.k_fluid, b, bn);
                }
                e
            }
            TermKind::Lateral => geometry::length([v[0], v[1]], [v[2], v[3]]),
            TermKind::Bending => {
                bending::bending_energy(self.bm_rigidity, [v[0], v[1]], [v[2], v[3]], [v[4], v[5]])
            }
            TermKind::Bulk => match &self.bulk {
                Some(k) => k.energy(std::array::from_fn(|q| [v[2 * q], v[2 * q + 1]])),
                None => D::from(0.0),
            },
        }
    }

    /// The local pieces every site carries, with their variables as (lateral-edge
    /// offset, component): the energy is the sum over sites of these pieces.
    pub fn pieces(&self) -> Vec<(TermKind, &'static [(isize, usize)])> {
        let mut v: Vec<(TermKind, &'static [(isize, usize)])> = vec![
            (TermKind::Cell, &CELL_VARS),
            (TermKind::Lateral, &LATERAL_VARS),
        ];
        if self.bm_rigidity != 0.0 {
            v.push((TermKind::Bending, &BENDING_VARS));
        }
        if self.bulk.is_some() {
            v.push((TermKind::Bulk, &BULK_VARS));
        }
        v
    }
}

#[cfg(test)]
fn emit<const M: usize, F: FnMut(&LocalHessian)>(
    site: usize,
    kind: TermKind,
    vars: &[(isize, usize); M],
    (value, grad, hess): (f64, SVector<f64, M>, nalgebra::SMatrix<f64, M, M>),
    f: &mut F,
) {
    // nalgebra is column-major; the Hessian is symmetric, so its column-major
    // storage is also its row-major one.
    f(&LocalHessian {
        site,
        kind,
        vars,
        value,
        grad: grad.as_slice(),
        hess: hess.as_slice(),
    });
}

impl Model {
    /// Calls `f` with every local piece of the energy, its gradient and Hessian
    /// by num-dual (the tests' reference for [`Model::for_each_local_hessian`]).
    #[cfg(test)]
    pub(crate) fn for_each_local_hessian_by_duals<F: FnMut(&LocalHessian)>(
        &self,
        x: &[f64],
        lx: f64,
        mut f: F,
    ) {
        for i in 0..x.len() / 4 {
            self.for_site_by_duals(x, Coordinates::absolute(lx), i, &mut f);
        }
    }

    /// The local pieces of site i by num-dual (the tests' reference for
    /// [`Model::for_site`]).
    #[cfg(test)]
    pub(crate) fn for_site_by_duals<F: FnMut(&LocalHessian)>(
        &self,
        x: &[f64],
        fr: Coordinates<f64>,
        i: usize,
        f: &mut F,
    ) {
        let c = &self.coef;
        let cell = hessian(
            |v: SVector<D2<8>, 8>| c.cell_piece(&v),
            &gather(x, fr, i, &CELL_VARS),
        );
        emit(i, TermKind::Cell, &CELL_VARS, cell, f);
        let lat = hessian(
            |v: SVector<D2<4>, 4>| c.piece_energy(TermKind::Lateral, v.as_slice()),
            &gather(x, fr, i, &LATERAL_VARS),
        );
        emit(i, TermKind::Lateral, &LATERAL_VARS, lat, f);
        if c.bm_rigidity != 0.0 {
            let bend = hessian(
                |v: SVector<D2<6>, 6>| c.piece_energy(TermKind::Bending, v.as_slice()),
                &gather(x, fr, i, &BENDING_VARS),
            );
            emit(i, TermKind::Bending, &BENDING_VARS, bend, f);
        }
        if c.bulk.is_some() {
            let bulk = hessian(
                |v: SVector<D2<8>, 8>| c.piece_energy(TermKind::Bulk, v.as_slice()),
                &gather(x, fr, i, &BULK_VARS),
            );
            emit(i, TermKind::Bulk, &BULK_VARS, bulk, f);
        }
    }

    /// Calls `f` with every local piece of the energy, its exact gradient and
    /// Hessian, by the hand-written second derivatives (checked against the dual
    /// numbers in the tests).
    pub fn for_each_local_hessian<F: FnMut(&LocalHessian)>(
        &self,
        x: &[f64],
        fr: Coordinates<f64>,
        mut f: F,
    ) {
        for i in 0..x.len() / 4 {
            self.for_site(x, fr, i, &mut f);
        }
    }

    /// The local pieces of site i only (O(1) work: the Bloch blocks need one
    /// site), by the hand-written second derivatives.
    pub fn for_site<F: FnMut(&LocalHessian)>(
        &self,
        x: &[f64],
        fr: Coordinates<f64>,
        i: usize,
        f: &mut F,
    ) {
        let c = &self.coef;
        let v = gather(x, fr, i, &CELL_VARS);
        let (value, grad, hess) = analytic::cell(c, v.as_slice());
        f(&LocalHessian {
            site: i,
            kind: TermKind::Cell,
            vars: &CELL_VARS,
            value,
            grad: &grad,
            hess: hess.as_flattened(),
        });
        let v = gather(x, fr, i, &LATERAL_VARS);
        let (value, grad, hess) = analytic::lateral(v.as_slice());
        f(&LocalHessian {
            site: i,
            kind: TermKind::Lateral,
            vars: &LATERAL_VARS,
            value,
            grad: &grad,
            hess: hess.as_flattened(),
        });
        if c.bm_rigidity != 0.0 {
            let v = gather(x, fr, i, &BENDING_VARS);
            let (value, grad, hess) = analytic::bending(c.bm_rigidity, v.as_slice());
            f(&LocalHessian {
                site: i,
                kind: TermKind::Bending,
                vars: &BENDING_VARS,
                value,
                grad: &grad,
                hess: hess.as_flattened(),
            });
        }
        if let Some(k) = &c.bulk {
            let v = gather(x, fr, i, &BULK_VARS);
            let xs = std::array::from_fn(|q| [v[2 * q], v[2 * q + 1]]);
            let (value, grad, hess) = k.energy_gradient_hessian(&xs);
            f(&LocalHessian {
                site: i,
                kind: TermKind::Bulk,
                vars: &BULK_VARS,
                value,
                grad: &grad,
                hess: hess.as_flattened(),
            });
        }
    }

    /// Every contribution (row, column, value) of the exact Hessian of stored
    /// coordinates in a frame, both (r, c) and (c, r) off the diagonal, in an order
    /// fixed by N (zeros included: the pattern must not depend on the values).
    pub fn hessian_entries_in(
        &self,
        x: &[f64],
        fr: Coordinates<f64>,
        mut put: impl FnMut(usize, usize, f64),
    ) {
        let n = x.len() / 4;
        self.for_each_local_hessian(x, fr, |lh| {
            let m = lh.vars.len();
            for r in 0..m {
                let gr = dof_index(n, lh.site, lh.vars[r]);
                // zeros too: the sparsity pattern must not depend on the values, so
                // Newton can reuse one symbolic factorisation
                for c in 0..m {
                    put(gr, dof_index(n, lh.site, lh.vars[c]), lh.hess[r * m + c]);
                }
            }
        });
    }

    /// The (row, column) of every contribution of [`Model::hessian_entries_in`], in
    /// its order, for a chain of n cells: the sparsity pattern without computing a
    /// Hessian.
    pub fn hessian_structure(&self, n: usize, mut put: impl FnMut(usize, usize)) {
        let dof = |i: usize, v: (isize, usize)| dof_index(n, i, v);
        // the pieces every site carries, in for_site's order
        let pieces = self.coef.pieces();
        for i in 0..n {
            for (_, vars) in &pieces {
                for &r in *vars {
                    for &c in *vars {
                        put(dof(i, r), dof(i, c));
                    }
                }
            }
        }
    }

    /// H v, the exact Hessian (the non-local stroma's block included, by its FFT
    /// product) times `v`, at stored coordinates `x` in a box `lx`: O(N log N).
    pub fn hessian_vector(&self, x: &[f64], lx: f64, v: &[f64]) -> Vec<f64> {
        let mut hv = vec![0.0; v.len()];
        self.hessian_entries_in(x, Coordinates::absolute(lx), |r, c, h| hv[r] += h * v[c]);
        if let Some(sp) = &self.spectral {
            let vy: Vec<f64> = v.chunks_exact(4).map(|c| c[1]).collect();
            let mut oy = vec![0.0; vy.len()];
            sp.apply(lx, &vy, &mut oy);
            for (j, o) in oy.iter().enumerate() {
                hv[4 * j + 1] += o;
            }
        }
        hv
    }

    /// Exact Hessian as a dense matrix, O(N^2) memory: for small problems (the
    /// nonlinear infer's implicit derivatives, tests). It holds every term the
    /// energy has, the non-local stroma's circulant block on the basal heights
    /// included (the sparse [`Model::hessian_entries_in`] leaves that block to an
    /// FFT product).
    pub fn hessian_dense(&self, x: &[f64], lx: f64) -> DMatrix<f64> {
        let n = x.len();
        let mut h = DMatrix::zeros(n, n);
        self.hessian_entries_in(x, Coordinates::absolute(lx), |r, c, v| h[(r, c)] += v);
        if let Some(sp) = &self.spectral {
            // the gradient is linear in the basal heights: the block's first column
            // is the response to a unit height at cell 0, the rest its shifts
            let cells = n / 4;
            let mut unit = vec![0.0; cells];
            unit[0] = 1.0;
            let mut column = vec![0.0; cells];
            sp.apply(lx, &unit, &mut column);
            for j in 0..cells {
                for k in 0..cells {
                    h[(4 * j + 1, 4 * k + 1)] += column[(j + cells - k) % cells];
                }
            }
        }
        h
    }
}

/// Hand-written local Hessians of the cell and lateral pieces.
mod analytic {
    use super::super::{Coefficients, area};

    /// Adds the Hessian of coef |q - p| (p, q at var offsets ip, iq) and returns (l, u).
    fn length<const M: usize>(
        h: &mut [[f64; M]; M],
        v: &[f64],
        ip: usize,
        iq: usize,
        coef: f64,
    ) -> (f64, [f64; 2]) {
        let d = [v[iq] - v[ip], v[iq + 1] - v[ip + 1]];
        let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let inv = crate::geometry::inverse_length(l);
        let u = [d[0] * inv, d[1] * inv];
        if inv == 0.0 {
            // a collapsed edge: its merged vertices move together, where the
            // four blocks below cancel exactly
            return (l, u);
        }
        for a in 0..2 {
            for b in 0..2 {
                // d^2 |d| = (I - u u^T) / l
                let k = coef * ((a == b) as u8 as f64 - u[a] * u[b]) / l;
                h[ip + a][ip + b] += k;
                h[iq + a][iq + b] += k;
                h[ip + a][iq + b] -= k;
                h[iq + a][ip + b] -= k;
            }
        }
        (l, u)
    }

    /// Cell piece (area, apical, basal, stroma) over vars b, a, bn, an (x, y each).
    pub(super) fn cell(c: &Coefficients, v: &[f64]) -> (f64, [f64; 8], [[f64; 8]; 8]) {
        const B: usize = 0;
        const A: usize = 2;
        const BN: usize = 4;
        const AN: usize = 6;
        let pt = |k: usize| [v[k], v[k + 1]];
        let mut h = [[0.0; 8]; 8];
        let mut g = [0.0; 8];
        // area: 2 kA (grad A grad A^T + (A - a) d2A)
        let (ar, da) = area::cell_area_grad(pt(B), pt(BN), pt(AN), pt(A));
        let dev = ar - c.cell_area;
        let mut e = c.area_modulus * dev * dev;
        let mut ga = [0.0; 8];
        for (k, &o) in [B, BN, AN, A].iter().enumerate() {
            ga[o] = da[k][0];
            ga[o + 1] = da[k][1];
        }
        let f = 2.0 * c.area_modulus;
        for r in 0..8 {
            g[r] += f * dev * ga[r];
            for s in 0..8 {
                h[r][s] += f * ga[r] * ga[s];
            }
        }
        // 2A = (b - an) x (bn - a): the constant second derivatives
        for (r, s, val) in [
            (B, BN + 1, 0.5),
            (B, A + 1, -0.5),
            (AN, BN + 1, -0.5),
            (AN, A + 1, 0.5),
            (B + 1, BN, -0.5),
            (B + 1, A, 0.5),
            (AN + 1, BN, 0.5),
            (AN + 1, A, -0.5),
        ] {
            h[r][s] += f * dev * val;
            h[s][r] += f * dev * val;
        }
        // tensions
        let (la, ua) = length(&mut h, v, A, AN, c.apical);
        let (lb, ub) = length(&mut h, v, B, BN, c.basal);
        e += c.apical * la + c.basal * lb;
        for k in 0..2 {
            g[AN + k] += c.apical * ua[k];
            g[A + k] -= c.apical * ua[k];
            g[BN + k] += c.basal * ub[k];
            g[B + k] -= c.basal * ub[k];
        }
        // stroma K_bar/2 y^2 lb with y = b_y
        if c.k_bar != 0.0 {
            let y = v[B + 1];
            let fy = 0.5 * c.k_bar * y * y;
            length(&mut h, v, B, BN, fy);
            e += fy * lb;
            let dfy = c.k_bar * y;
            for k in 0..2 {
                g[BN + k] += fy * ub[k];
                g[B + k] -= fy * ub[k];
                for (z, sign) in [(B + k, -1.0), (BN + k, 1.0)] {
                    h[B + 1][z] += dfy * sign * ub[k];
                    h[z][B + 1] += dfy * sign * ub[k];
                }
            }
            g[B + 1] += dfy * lb;
            h[B + 1][B + 1] += c.k_bar * lb;
        }
        // the fluid K/2 y^2 (x_n - x) with y = b_y
        if c.k_fluid != 0.0 {
            let (y, dx) = (v[B + 1], v[BN] - v[B]);
            let (half, dy) = (0.5 * c.k_fluid * y * y, c.k_fluid * y);
            e += half * dx;
            g[BN] += half;
            g[B] -= half;
            g[B + 1] += dy * dx;
            h[B + 1][B + 1] += c.k_fluid * dx;
            for (z, sign) in [(BN, 1.0), (B, -1.0)] {
                h[B + 1][z] += sign * dy;
                h[z][B + 1] += sign * dy;
            }
        }
        (e, g, h)
    }

    /// Bending piece over vars p, c, n = b_{i-1}, b_i, b_{i+1} (SI, "Basement
    /// membrane"): E = 2 B C S W with C = 1 + cos theta = 1 - u.v/(|u||v|), S =
    /// |u| + |v|, W = 1/|u + v|^2, u = c - p, v = n - c. The product rule over the
    /// three factors in (u, v), then the chain rule to (p, c, n). The cosine's
    /// gradient is written with the sine of the angle (s n_u / |u|, s = u^ x v^),
    /// free of the cancellation of v^ - cos u^ near a straight line.
    pub(super) fn bending(bm: f64, v: &[f64]) -> (f64, [f64; 6], [[f64; 6]; 6]) {
        type M2 = [[f64; 2]; 2];
        let u = [v[2] - v[0], v[3] - v[1]];
        let w = [v[4] - v[2], v[5] - v[3]];
        let (lu, lv) = (u[0].hypot(u[1]), w[0].hypot(w[1]));
        let (uh, vh) = ([u[0] / lu, u[1] / lu], [w[0] / lv, w[1] / lv]);
        let cs = uh[0] * vh[0] + uh[1] * vh[1];
        let sn = uh[0] * vh[1] - uh[1] * vh[0];
        // C = 1 - cos, stably: sin^2 / (1 + cos) when the chain is nearly straight
        let cc = if cs > 0.0 {
            sn * sn / (1.0 + cs)
        } else {
            1.0 - cs
        };
        let d = [u[0] + w[0], u[1] + w[1]];
        let ww = 1.0 / (d[0] * d[0] + d[1] * d[1]);
        let ss = lu + lv;
        let k = 2.0 * bm;
        let e = k * cc * ss * ww;
        // gradients in z = (u, v), 4 components
        let nu = [-uh[1], uh[0]];
        let nv = [-vh[1], vh[0]];
        let gc = [
            sn * nu[0] / lu,
            sn * nu[1] / lu,
            -sn * nv[0] / lv,
            -sn * nv[1] / lv,
        ];
        let g_cc = gc.map(|x| -x);
        let g_s = [uh[0], uh[1], vh[0], vh[1]];
        let g_w = [
            -2.0 * ww * ww * d[0],
            -2.0 * ww * ww * d[1],
            -2.0 * ww * ww * d[0],
            -2.0 * ww * ww * d[1],
        ];
        // Hessians in z
        let outer = |a: [f64; 2], b: [f64; 2]| -> M2 {
            [[a[0] * b[0], a[0] * b[1]], [a[1] * b[0], a[1] * b[1]]]
        };
        let proj = |h: [f64; 2]| -> M2 {
            [
                [1.0 - h[0] * h[0], -h[0] * h[1]],
                [-h[1] * h[0], 1.0 - h[1] * h[1]],
            ]
        };
        let (pu, pv) = (proj(uh), proj(vh));
        let (gu, gv) = ([gc[0], gc[1]], [gc[2], gc[3]]);
        let mut hc = [[0.0; 4]; 4];
        for a in 0..2 {
            for b in 0..2 {
                hc[a][b] =
                    -(outer(uh, gu)[a][b] + outer(gu, uh)[a][b]) / lu - cs * pu[a][b] / (lu * lu);
                hc[2 + a][2 + b] =
                    -(outer(vh, gv)[a][b] + outer(gv, vh)[a][b]) / lv - cs * pv[a][b] / (lv * lv);
                // d(grad_u cos)/dv
                let m = pv[a][b] / (lu * lv) - uh[a] * gv[b] / lu;
                hc[a][2 + b] = m;
                hc[2 + b][a] = m;
            }
        }
        let mut h4 = [[0.0; 4]; 4];
        for r in 0..4 {
            for c in 0..4 {
                let (ru, cu) = (r / 2, c / 2);
                let hs = if ru == cu {
                    let (p, l) = if ru == 0 { (pu, lu) } else { (pv, lv) };
                    p[r % 2][c % 2] / l
                } else {
                    0.0
                };
                let hw = 8.0 * ww * ww * ww * d[r % 2] * d[c % 2]
                    - if r % 2 == c % 2 { 2.0 * ww * ww } else { 0.0 };
                h4[r][c] = k
                    * (-ss * ww * hc[r][c]
                        + cc * ww * hs
                        + cc * ss * hw
                        + ww * (g_cc[r] * g_s[c] + g_s[r] * g_cc[c])
                        + ss * (g_cc[r] * g_w[c] + g_w[r] * g_cc[c])
                        + cc * (g_s[r] * g_w[c] + g_w[r] * g_s[c]));
            }
        }
        let gz: [f64; 4] =
            std::array::from_fn(|r| k * (g_cc[r] * ss * ww + cc * g_s[r] * ww + cc * ss * g_w[r]));
        // (p, c, n) from (u, v) = (c - p, n - c): J = [[-I, I, 0], [0, -I, I]]
        let jac = |var: usize, z: usize| -> f64 {
            // var: 0..6 over (p, c, n) components; z: 0..4 over (u, v)
            let (vb, vc) = (var / 2, var % 2);
            let (zb, zc) = (z / 2, z % 2);
            if vc != zc {
                return 0.0;
            }
            match (vb, zb) {
                (0, 0) => -1.0,
                (1, 0) => 1.0,
                (1, 1) => -1.0,
                (2, 1) => 1.0,
                _ => 0.0,
            }
        };
        let mut g = [0.0; 6];
        let mut h = [[0.0; 6]; 6];
        for a in 0..6 {
            for z in 0..4 {
                g[a] += jac(a, z) * gz[z];
            }
            for b in 0..6 {
                let mut x = 0.0;
                for z in 0..4 {
                    let ja = jac(a, z);
                    if ja == 0.0 {
                        continue;
                    }
                    for y in 0..4 {
                        x += ja * h4[z][y] * jac(b, y);
                    }
                }
                h[a][b] = x;
            }
        }
        (e, g, h)
    }

    /// Lateral piece |a - b| over vars b, a.
    pub(super) fn lateral(v: &[f64]) -> (f64, [f64; 4], [[f64; 4]; 4]) {
        let mut h = [[0.0; 4]; 4];
        let (l, u) = length(&mut h, v, 0, 2, 1.0);
        (l, [-u[0], -u[1], u[0], u[1]], h)
    }
}
