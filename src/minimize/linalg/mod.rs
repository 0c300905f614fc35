//! Sparse linear algebra of the Newton-type methods: the Hessian's pattern with
//! pinned and tied variables applied, fast assembly into it, Cholesky
//! factorisation in its envelope (ordering found once per pattern) and the
//! lowest eigenvalues by Lanczos on the inverse.

mod envelope;
mod lanczos;

pub use envelope::EnvelopeFactor;
pub use lanczos::lowest_eigenvalues;

use envelope::Envelope;
use std::sync::Arc;

const DROPPED: usize = usize::MAX;

/// The lower triangle of a Hessian's sparsity pattern in reduced variables:
/// pinned variables are held fixed (identity rows), a tied variable moves with
/// its master (its rows and columns are added to the master's).
#[derive(Debug, Clone)]
pub struct Pattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// For each Hessian contribution, in the objective's order: its slot, or DROPPED.
    slots: Vec<usize>,
    /// Slot of the diagonal of each column.
    diag: Vec<usize>,
    /// Variable -> reduced variable (a tied variable maps to its master); None when pinned.
    map: Vec<Option<usize>>,
    /// Variables that are neither pinned nor tied (the reduced space).
    free: Vec<bool>,
}

impl Pattern {
    /// The pattern of the contributions `entries` (row, column) of an n x n Hessian.
    pub fn new(
        n: usize,
        entries: &[(usize, usize)],
        pinned: &[usize],
        ties: &[(usize, usize)],
    ) -> Self {
        let mut map: Vec<Option<usize>> = (0..n).map(Some).collect();
        let mut free = vec![true; n];
        for &(slave, master) in ties {
            map[slave] = Some(master);
            free[slave] = false;
        }
        for &p in pinned {
            map[p] = None;
            free[p] = false;
        }
        // a tie onto a pinned master pins the slave too
        for &(slave, master) in ties {
            if map[master].is_none() {
                map[slave] = None;
            }
        }
        // a contribution (i, j) adds to the reduced entry (m(i), m(j)); the lower triangle
        // keeps those with m(i) >= m(j) (the mirrored contribution carries the other half)
        let mapped = |(r, c): (usize, usize)| -> Option<(usize, usize)> {
            let (r, c) = (map[r]?, map[c]?);
            (r >= c).then_some((r, c))
        };
        // columns: sorted unique rows, the diagonal always present (a counting sort
        // of the contributions by column, then each column's rows sorted)
        let keyed: Vec<Option<(usize, usize)>> = entries.iter().map(|&e| mapped(e)).collect();
        let mut count = vec![1usize; n + 1];
        for &(_, c) in keyed.iter().flatten() {
            count[c] += 1;
        }
        let mut begin = vec![0usize; n + 1];
        for c in 0..n {
            begin[c + 1] = begin[c] + count[c];
        }
        // (row, contribution index or usize::MAX for the diagonal), by column
        let mut items = vec![(0usize, DROPPED); begin[n]];
        let mut fill = begin.clone();
        for c in 0..n {
            items[fill[c]] = (c, DROPPED);
            fill[c] += 1;
        }
        for (k, e) in keyed.iter().enumerate() {
            if let Some((r, c)) = *e {
                items[fill[c]] = (r, k);
                fill[c] += 1;
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(begin[n]);
        let mut slots = vec![DROPPED; entries.len()];
        let mut diag = vec![0usize; n];
        col_ptr.push(0);
        for c in 0..n {
            let seg = &mut items[begin[c]..begin[c + 1]];
            seg.sort_unstable();
            for &(r, k) in seg.iter() {
                if row_idx.len() == *col_ptr.last().unwrap() || *row_idx.last().unwrap() != r {
                    row_idx.push(r);
                }
                let slot = row_idx.len() - 1;
                if k == DROPPED {
                    diag[c] = slot;
                } else {
                    slots[k] = slot;
                }
            }
            col_ptr.push(row_idx.len());
        }
        Pattern {
            n,
            col_ptr,
            row_idx,
            slots,
            diag,
            map,
            free,
        }
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Whether variable i is free (neither pinned nor tied).
    pub fn is_free(&self, i: usize) -> bool {
        self.free[i]
    }

    /// The reduced matrix's values from the contributions' values (same order as
    /// the entries of [`Pattern::new`]).
    pub fn assemble(&self, contributions: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; self.row_idx.len()];
        for (&s, &x) in self.slots.iter().zip(contributions) {
            if s != DROPPED {
                v[s] += x;
            }
        }
        for i in 0..self.n {
            if !self.free[i] {
                v[self.diag[i]] = 1.0;
            }
        }
        v
    }

    /// The reduced gradient: pinned components zero, a tied component added to its master's.
    pub fn reduce(&self, g: &[f64]) -> Vec<f64> {
        let mut r = vec![0.0; self.n];
        for (i, &gi) in g.iter().enumerate() {
            if let Some(m) = self.map[i] {
                r[m] += gi;
            }
        }
        for i in 0..self.n {
            if !self.free[i] {
                r[i] = 0.0;
            }
        }
        r
    }

    /// A step of all variables from a step of the reduced ones.
    pub fn expand(&self, p: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|i| match self.map[i] {
                Some(m) => p[m],
                None => 0.0,
            })
            .collect()
    }

    /// Puts a point moved from `from` back on the constraints: pinned variables at
    /// their old values, each tied variable at its master plus the old offset (a
    /// nonlinear update, such as a retraction, may have moved them).
    pub fn enforce(&self, from: &[f64], to: &mut [f64]) {
        for i in 0..self.n {
            match self.map[i] {
                None => to[i] = from[i],
                Some(m) if m != i => to[i] = to[m] + (from[i] - from[m]),
                _ => {}
            }
        }
    }

    /// y = A x for the symmetric matrix of `values` (stored as its lower triangle).
    pub fn matvec(&self, values: &[f64], x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        for c in 0..self.n {
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[k];
                let v = values[k];
                y[r] += v * x[c];
                if r != c {
                    y[c] += v * x[r];
                }
            }
        }
        y
    }

    /// Largest absolute row sum (a bound on the largest eigenvalue).
    pub fn gershgorin(&self, values: &[f64]) -> f64 {
        let mut rows = vec![0.0f64; self.n];
        for c in 0..self.n {
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[k];
                rows[r] += values[k].abs();
                if r != c {
                    rows[c] += values[k].abs();
                }
            }
        }
        rows.into_iter().fold(0.0, f64::max).max(1e-300)
    }

    /// The lower triangle's structure in compressed columns: (column pointers,
    /// row indices); the values of [`Pattern::assemble`] follow it.
    pub fn csc_lower(&self) -> (&[usize], &[usize]) {
        (&self.col_ptr, &self.row_idx)
    }
}

/// Cholesky factorisations of one pattern: the ordering and envelope are found
/// once, the numeric factorisation per matrix and shift.
pub struct Cholesky {
    env: Arc<Envelope>,
}

/// A numeric factorisation L L^T of A + shift I.
pub type Factor = EnvelopeFactor;

impl Cholesky {
    /// The symbolic analysis of a pattern.
    pub fn new(p: &Pattern) -> Option<Self> {
        Some(Cholesky {
            env: Arc::new(Envelope::new(p.n, &p.col_ptr, &p.row_idx)),
        })
    }

    /// L L^T = A + shift I, or None when that matrix is not positive definite.
    pub fn factor(&self, _p: &Pattern, values: &[f64], shift: f64) -> Option<Factor> {
        PROF[0].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        EnvelopeFactor::new(&self.env, values, shift)
    }

    /// Storage of the factor L (entries of its envelope).
    pub fn factor_len(&self) -> usize {
        self.env.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A periodic chain of springs with a ground spring on each node, as a Hessian.
    fn chain(n: usize) -> (Vec<(usize, usize)>, Vec<f64>) {
        let mut e = Vec::new();
        let mut v = Vec::new();
        for i in 0..n {
            let j = (i + 1) % n;
            for (a, b, x) in [
                (i, i, 1.0),
                (j, j, 1.0),
                (i, j, -1.0),
                (j, i, -1.0),
                (i, i, 0.1),
            ] {
                e.push((a, b));
                v.push(x);
            }
        }
        (e, v)
    }

    #[test]
    fn factor_solve_and_eigenvalues_match_the_dense_matrix() {
        let n = 12;
        let (e, v) = chain(n);
        let p = Pattern::new(n, &e, &[], &[]);
        let vals = p.assemble(&v);
        let mut dense = nalgebra::DMatrix::<f64>::zeros(n, n);
        for (&(r, c), &x) in e.iter().zip(&v) {
            dense[(r, c)] += x;
        }
        let chol = Cholesky::new(&p).unwrap();
        let f = chol.factor(&p, &vals, 0.0).unwrap();
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut x = b.clone();
        f.solve(&mut x);
        let ax = &dense * nalgebra::DVector::from_vec(x.clone());
        for i in 0..n {
            assert!((ax[i] - b[i]).abs() < 1e-12);
        }
        assert_eq!(p.matvec(&vals, &x).len(), n);
        let mv = p.matvec(&vals, &b);
        let want = &dense * nalgebra::DVector::from_vec(b.clone());
        for i in 0..n {
            assert!((mv[i] - want[i]).abs() < 1e-14);
        }
        let mut ev: Vec<f64> = dense.symmetric_eigenvalues().iter().copied().collect();
        ev.sort_by(f64::total_cmp);
        let low = lowest_eigenvalues(&p, &f, 3);
        for k in 0..3 {
            assert!((low[k] - ev[k]).abs() < 1e-10, "{low:?} vs {ev:?}");
        }
        // a negative shift past the lowest eigenvalue is refused
        assert!(chol.factor(&p, &vals, -0.2).is_none());
    }

    #[test]
    fn pins_and_ties_reduce_the_problem() {
        let n = 6;
        let (e, v) = chain(n);
        // pin 0, tie 3 to 2: the reduced system couples the pair as one variable
        let p = Pattern::new(n, &e, &[0], &[(3, 2)]);
        let vals = p.assemble(&v);
        let chol = Cholesky::new(&p).unwrap();
        let f = chol.factor(&p, &vals, 0.0).unwrap();
        let g = vec![1.0; n];
        let mut r = p.reduce(&g);
        assert_eq!(r[0], 0.0);
        assert_eq!(r[3], 0.0);
        assert_eq!(r[2], 2.0);
        f.solve(&mut r);
        let step = p.expand(&r);
        assert_eq!(step[0], 0.0);
        assert_eq!(step[2], step[3]);
    }
}

#[allow(missing_docs)]
pub static PROF: [std::sync::atomic::AtomicUsize; 4] =
    [const { std::sync::atomic::AtomicUsize::new(0) }; 4];
