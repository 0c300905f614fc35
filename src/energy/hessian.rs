//! Exact Hessian from num-dual on the energy's small local stencils.
//!
//! Each site i contributes three local pieces: cell i (area, apical, basal and
//! stroma terms; 8 dofs), lateral edge i (4 dofs) and BM bending at basal
//! vertex i (6 dofs). The same pieces serve the sparse Hessian (Newton), the
//! dense one (tests) and the Bloch blocks of the stability analysis.

use super::{Coefficients, Model, area, bending, stroma, tension};
use crate::tissue::{AX, AY, BX, BY};
use nalgebra::{DMatrix, SVector};
use nalgebra_sparse::{CooMatrix, CscMatrix};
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

/// Unwrapped values of `vars` around site i.
fn gather<const M: usize>(
    x: &[f64],
    lx: f64,
    i: usize,
    vars: &[(isize, usize); M],
) -> SVector<f64, M> {
    let n = (x.len() / 4) as isize;
    SVector::from_fn(|k, _| {
        let (off, comp) = vars[k];
        let j = i as isize + off;
        let shift = if comp == BX || comp == AX {
            j.div_euclid(n) as f64 * lx
        } else {
            0.0
        };
        x[4 * j.rem_euclid(n) as usize + comp] + shift
    })
}

type D2<const M: usize> = Dual2SVec64<M>;

impl Coefficients {
    fn cell_piece<const M: usize>(&self, v: &SVector<D2<M>, M>) -> D2<M> {
        let b = [v[0], v[1]];
        let a = [v[2], v[3]];
        let bn = [v[4], v[5]];
        let an = [v[6], v[7]];
        let mut e = area::area_energy(
            self.area_modulus,
            self.cell_area,
            area::cell_area(b, bn, an, a),
        ) + tension::length(a, an) * self.apical
            + tension::length(b, bn) * self.basal;
        if self.k_bar != 0.0 {
            e += stroma::stroma_energy(self.k_bar, b, bn);
        }
        e
    }
}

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
    /// Calls `f` with every local piece of the energy, its exact gradient and Hessian.
    pub fn for_each_local_hessian<F: FnMut(&LocalHessian)>(&self, x: &[f64], lx: f64, mut f: F) {
        for i in 0..x.len() / 4 {
            self.for_site(x, lx, i, &mut f);
        }
    }

    /// The local pieces of site i only (O(1) work: the Bloch blocks need one site).
    pub fn for_site<F: FnMut(&LocalHessian)>(&self, x: &[f64], lx: f64, i: usize, f: &mut F) {
        let c = self.coef;
        let cell = hessian(
            |v: SVector<D2<8>, 8>| c.cell_piece(&v),
            &gather(x, lx, i, &CELL_VARS),
        );
        emit(i, TermKind::Cell, &CELL_VARS, cell, f);
        let lat = hessian(
            |v: SVector<D2<4>, 4>| tension::length([v[0], v[1]], [v[2], v[3]]),
            &gather(x, lx, i, &LATERAL_VARS),
        );
        emit(i, TermKind::Lateral, &LATERAL_VARS, lat, f);
        if c.bm_rigidity != 0.0 {
            let bend = hessian(
                |v: SVector<D2<6>, 6>| {
                    bending::bending_energy(c.bm_rigidity, [v[0], v[1]], [v[2], v[3]], [v[4], v[5]])
                },
                &gather(x, lx, i, &BENDING_VARS),
            );
            emit(i, TermKind::Bending, &BENDING_VARS, bend, f);
        }
    }

    fn scatter(&self, x: &[f64], lx: f64, mut put: impl FnMut(usize, usize, f64)) {
        let n = (x.len() / 4) as isize;
        let dof = |i: usize, (off, comp): (isize, usize)| {
            4 * (i as isize + off).rem_euclid(n) as usize + comp
        };
        self.for_each_local_hessian(x, lx, |lh| {
            let m = lh.vars.len();
            for r in 0..m {
                let gr = dof(lh.site, lh.vars[r]);
                for c in 0..m {
                    let v = lh.hess[r * m + c];
                    if v != 0.0 {
                        put(gr, dof(lh.site, lh.vars[c]), v);
                    }
                }
            }
        });
    }

    /// Exact Hessian as a sparse matrix (duplicates summed), O(N) work and memory.
    pub fn hessian_sparse(&self, x: &[f64], lx: f64) -> CscMatrix<f64> {
        let n = x.len();
        let mut coo = CooMatrix::new(n, n);
        self.scatter(x, lx, |r, c, v| coo.push(r, c, v));
        CscMatrix::from(&coo)
    }

    /// Exact Hessian as a dense matrix (for tests and small N only).
    pub fn hessian_dense(&self, x: &[f64], lx: f64) -> DMatrix<f64> {
        let n = x.len();
        let mut h = DMatrix::zeros(n, n);
        self.scatter(x, lx, |r, c, v| h[(r, c)] += v);
        h
    }
}
