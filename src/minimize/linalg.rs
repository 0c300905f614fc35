//! Sparse linear algebra of the Newton-type methods: the Hessian's pattern with
//! pinned and tied variables applied, fast assembly into it, sparse Cholesky
//! (faer: supernodal, AMD ordering, symbolic analysis once per pattern) and the
//! lowest eigenvalues by Lanczos on the inverse.

use faer::Side;
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};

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
        // columns: sorted unique rows, the diagonal always present
        let mut cols: Vec<Vec<usize>> = (0..n).map(|c| vec![c]).collect();
        for &e in entries {
            if let Some((r, c)) = mapped(e) {
                cols[c].push(r);
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for col in &mut cols {
            col.sort_unstable();
            col.dedup();
            row_idx.extend_from_slice(col);
            col_ptr.push(row_idx.len());
        }
        let slot = |r: usize, c: usize| -> usize {
            let rows = &row_idx[col_ptr[c]..col_ptr[c + 1]];
            col_ptr[c] + rows.binary_search(&r).expect("in the pattern")
        };
        let slots = entries
            .iter()
            .map(|&e| mapped(e).map_or(DROPPED, |(r, c)| slot(r, c)))
            .collect();
        let diag = (0..n).map(|c| slot(c, c)).collect();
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

    fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx)
    }
}

/// Sparse Cholesky factorisations of one pattern: the symbolic analysis (fill-reducing
/// ordering, elimination tree) is done once, the numeric one per matrix and shift.
pub struct Cholesky {
    symbolic: SymbolicLlt<usize>,
}

/// A numeric factorisation L L^T of A + shift I.
pub struct Factor(Llt<usize, f64>);

impl Cholesky {
    /// The symbolic factorisation of a pattern.
    pub fn new(p: &Pattern) -> Option<Self> {
        // sequential: faer's parallel kernels would make the round-off depend on the
        // thread count, and the results must not
        faer::set_global_parallelism(faer::Par::Seq);
        SymbolicLlt::try_new(p.symbolic(), Side::Lower)
            .ok()
            .map(|symbolic| Cholesky { symbolic })
    }

    /// L L^T = A + shift I, or None when that matrix is not positive definite.
    pub fn factor(&self, p: &Pattern, values: &[f64], shift: f64) -> Option<Factor> {
        let shifted;
        let vals = if shift != 0.0 {
            let mut v = values.to_vec();
            for &d in &p.diag {
                v[d] += shift;
            }
            shifted = v;
            &shifted
        } else {
            values
        };
        let mat = SparseColMatRef::new(p.symbolic(), vals);
        Llt::try_new_with_symbolic(self.symbolic.clone(), mat, Side::Lower)
            .ok()
            .map(Factor)
    }
}

impl Factor {
    /// Solves (A + shift I) x = b in place.
    pub fn solve(&self, b: &mut [f64]) {
        let n = b.len();
        self.0.solve_in_place_with_conj(
            faer::Conj::No,
            faer::MatMut::from_column_major_slice_mut(b, n, 1),
        );
    }
}

/// The k lowest eigenvalues (ascending) of the free block of the matrix whose
/// factorisation is `f` (positive definite), by Lanczos with full
/// reorthogonalisation on its inverse: m = min(4k + 20, free) solves.
pub fn lowest_eigenvalues(p: &Pattern, f: &Factor, k: usize) -> Vec<f64> {
    let free: Vec<usize> = (0..p.n).filter(|&i| p.free[i]).collect();
    let dim = free.len();
    if dim == 0 {
        return Vec::new();
    }
    let m = (4 * k + 20).min(dim);
    // a deterministic start with weight on every free variable
    let mut q: Vec<f64> = (0..p.n)
        .map(|i| {
            if p.free[i] {
                1.0 + 0.5 * ((i as f64) * 0.618_033_988_75).fract()
            } else {
                0.0
            }
        })
        .collect();
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let nq = norm(&q);
    q.iter_mut().for_each(|x| *x /= nq);
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(m);
    let (mut alpha, mut beta) = (Vec::with_capacity(m), Vec::with_capacity(m));
    for j in 0..m {
        let mut w = q.clone();
        f.solve(&mut w);
        for i in 0..p.n {
            if !p.free[i] {
                w[i] = 0.0;
            }
        }
        let a: f64 = w.iter().zip(&q).map(|(x, y)| x * y).sum();
        alpha.push(a);
        basis.push(q.clone());
        // full reorthogonalisation, twice
        for _ in 0..2 {
            for b in &basis {
                let c: f64 = w.iter().zip(b).map(|(x, y)| x * y).sum();
                w.iter_mut().zip(b).for_each(|(x, y)| *x -= c * y);
            }
        }
        let bn = norm(&w);
        if j + 1 == m || bn < 1e-14 * a.abs().max(1e-300) {
            break;
        }
        beta.push(bn);
        q = w.iter().map(|x| x / bn).collect();
    }
    // eigenvalues of the tridiagonal T are those of A^-1 (largest first)
    let n = alpha.len();
    let t = nalgebra::DMatrix::from_fn(n, n, |r, c| {
        if r == c {
            alpha[r]
        } else if r == c + 1 {
            beta[c]
        } else if c == r + 1 {
            beta[r]
        } else {
            0.0
        }
    });
    let mut mu: Vec<f64> = t.symmetric_eigenvalues().iter().copied().collect();
    mu.sort_by(|a, b| b.total_cmp(a));
    mu.into_iter()
        .filter(|&x| x > 0.0)
        .take(k)
        .map(|x| 1.0 / x)
        .collect()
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
