//! Newton's method with the exact Hessian, a Levenberg shift where the Hessian
//! is not positive definite (near and past a buckling threshold), and a
//! backtracking Armijo line search that rejects inadmissible states.

use super::{Check, Minimizer, Objective, Observer, Outcome, Settings, checkpoint};
use crate::error::{Error, Result};
use nalgebra::DMatrix;
use nalgebra_sparse::factorization::{CscCholesky, CscSymbolicCholesky};
use nalgebra_sparse::pattern::SparsityPattern;
use nalgebra_sparse::{CooMatrix, CscMatrix};
use std::cell::RefCell;

/// Newton-type minimiser (the robust choice near a threshold).
#[derive(Debug, Clone, Copy)]
pub struct Newton {
    /// Armijo sufficient-decrease constant.
    pub c1: f64,
    /// Largest change of any variable in one step.
    pub max_step: f64,
}

impl Default for Newton {
    fn default() -> Self {
        Newton {
            c1: 1e-4,
            max_step: 0.2,
        }
    }
}

/// The Hessian with pinned rows/columns replaced by the identity, with every
/// diagonal entry present so a shift can be added in place.
struct Reduced {
    base: CscMatrix<f64>,
    diag: Vec<usize>,
    scale: f64,
}

impl Reduced {
    fn new(h: &CscMatrix<f64>, pinned: &[usize]) -> Self {
        let n = h.nrows();
        let mut is_pinned = vec![false; n];
        for &p in pinned {
            is_pinned[p] = true;
        }
        let mut coo = CooMatrix::new(n, n);
        for (r, c, v) in h.triplet_iter() {
            if !is_pinned[r] && !is_pinned[c] {
                coo.push(r, c, *v);
            }
        }
        for (i, &p) in is_pinned.iter().enumerate() {
            coo.push(i, i, if p { 1.0 } else { 0.0 });
        }
        let base = CscMatrix::from(&coo);
        let mut diag = vec![0; n];
        let mut scale = 0.0f64;
        for c in 0..n {
            let col = base.col(c);
            let k = col
                .row_indices()
                .iter()
                .position(|&r| r == c)
                .expect("diagonal present");
            diag[c] = base.col_offsets()[c] + k;
            scale = scale.max(col.values()[k].abs());
        }
        Reduced { base, diag, scale }
    }

    fn factor(&self, shift: f64, symbolic: &CscSymbolicCholesky) -> Option<CscCholesky<f64>> {
        let mut vals = self.base.values().to_vec();
        if shift != 0.0 {
            for &d in &self.diag {
                vals[d] += shift;
            }
        }
        CscCholesky::factor_numerical(symbolic.clone(), &vals).ok()
    }
}

/// The symbolic factorisation of the last pattern seen: nalgebra-sparse's symbolic
/// step costs O(n) per column (it resets a mark array of length n), so it is done
/// once per pattern, not once per iteration and shift.
#[derive(Default)]
struct SymbolicCache(RefCell<Option<(SparsityPattern, CscSymbolicCholesky)>>);

impl SymbolicCache {
    fn get(&self, p: &SparsityPattern) -> CscSymbolicCholesky {
        let mut c = self.0.borrow_mut();
        match &*c {
            Some((q, s)) if q == p => s.clone(),
            _ => {
                let s = CscSymbolicCholesky::factor(p.clone());
                *c = Some((p.clone(), s.clone()));
                s
            }
        }
    }
}

impl Minimizer for Newton {
    fn name(&self) -> &'static str {
        "newton"
    }

    fn minimize(
        &self,
        f: &dyn Objective,
        x0: Vec<f64>,
        s: &Settings,
        obs: &mut dyn Observer,
    ) -> Result<Outcome> {
        let n = f.dim();
        let pinned = f.pinned();
        let mut x = x0;
        let mut g = vec![0.0; n];
        let mut e = f.gradient(&x, &mut g);
        let mut shift = 0.0;
        let mut trial = vec![0.0; n];
        let mut gt = vec![0.0; n];
        let cache = SymbolicCache::default();
        for it in 0..=s.max_iter {
            let mf = match checkpoint(self.name(), f, s, obs, it, e, &g)? {
                Check::Converged(mf) => {
                    return Ok(Outcome {
                        x,
                        energy: e,
                        max_force: mf,
                        iterations: it,
                    });
                }
                Check::Continue(mf) => mf,
            };
            let red = Reduced::new(&f.hessian(&x), &pinned);
            let symbolic = cache.get(red.base.pattern());
            let floor = 1e-10 * red.scale.max(1e-300);
            let mut rhs = DMatrix::from_iterator(n, 1, g.iter().map(|v| -v));
            for &p in &pinned {
                rhs[p] = 0.0;
            }
            // Levenberg: the smallest shift (from the last one, tenfold up) that factorises.
            let chol = loop {
                if let Some(c) = red.factor(shift, &symbolic) {
                    break c;
                }
                shift = if shift == 0.0 { floor } else { shift * 10.0 };
                if shift > 1e6 * red.scale.max(1.0) {
                    return Err(Error::Numerical(format!(
                        "newton: Hessian could not be made positive definite at iteration {it}"
                    )));
                }
            };
            let mut p = chol.solve(&rhs);
            let big = p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if big > self.max_step {
                p *= self.max_step / big;
            }
            let slope: f64 = p.iter().zip(&g).map(|(a, b)| a * b).sum();
            // Energies differ by round-off near convergence; a step that keeps the
            // energy within it and lowers the force is accepted too.
            let slack = 64.0 * f64::EPSILON * (e.abs() + 1.0);
            let mut alpha = 1.0;
            let accepted = loop {
                for k in 0..n {
                    trial[k] = x[k] + alpha * p[k];
                }
                if f.admissible(&trial) {
                    let et = f.gradient(&trial, &mut gt);
                    if et.is_finite()
                        && (et <= e + self.c1 * alpha * slope
                            || (et <= e + slack && f.max_force(&gt) < mf))
                    {
                        e = et;
                        break true;
                    }
                }
                alpha *= 0.5;
                if alpha < 1e-10 {
                    break false;
                }
            };
            if accepted {
                std::mem::swap(&mut x, &mut trial);
                std::mem::swap(&mut g, &mut gt);
                if alpha == 1.0 {
                    shift = if shift > floor { shift / 10.0 } else { 0.0 };
                }
            } else {
                shift = (shift * 100.0).max(floor * 100.0);
            }
        }
        unreachable!("the loop returns at it == max_iter")
    }
}
