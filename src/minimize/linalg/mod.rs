//! Sparse linear algebra of the Newton-type methods: the Hessian's pattern with
//! pinned and tied variables applied, fast assembly into it, Cholesky
//! factorisation in its envelope (ordering found once per pattern) and the
//! lowest eigenvalues by Lanczos on the inverse.

mod envelope;
mod lanczos;
mod layers;
mod subspace;

pub use envelope::{EnvelopeFactor, Hessian};
pub use lanczos::lowest_eigenvalues;
pub use layers::KernelLayers;
pub use subspace::{Pairs, lowest_pairs};

use envelope::Envelope;
use std::sync::Arc;

/// A replayable list of Hessian contributions (row, column): each call lists them
/// all, in the same order, to its argument.
pub type Structure<'a> = &'a dyn Fn(&mut dyn FnMut(usize, usize));

/// The lower triangle of a Hessian's sparsity pattern in reduced variables:
/// pinned variables are held fixed (identity rows), a tied variable moves with
/// its master (its rows and columns are added to the master's).
#[derive(Debug, Clone)]
pub struct Pattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// For each Hessian contribution, in the objective's order: its slot, or
    /// u32::MAX where it is dropped (32 bits: at N = 1e5 there are 8 million).
    slots: Vec<u32>,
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
        Self::from_structure(
            n,
            &|put: &mut dyn FnMut(usize, usize)| {
                for &(r, c) in entries {
                    put(r, c)
                }
            },
            pinned,
            ties,
        )
    }

    /// The pattern of the contributions that `entries` lists (row, column) in a fixed
    /// order each time it is called: it is called twice (to count, then to place),
    /// so that no list of all contributions is built.
    pub fn from_structure(
        n: usize,
        entries: Structure,
        pinned: &[usize],
        ties: &[(usize, usize)],
    ) -> Self {
        // ties are equalities (up to a constant offset): the variables they join form
        // classes, each represented by one member, its pinned one if it has one
        // (then the whole class is held fixed), else its lowest index
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(parent: &mut [usize], mut v: usize) -> usize {
            while parent[v] != v {
                parent[v] = parent[parent[v]];
                v = parent[v];
            }
            v
        }
        let mut is_pinned = vec![false; n];
        for &p in pinned {
            is_pinned[p] = true;
        }
        for &(a, b) in ties {
            let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
            if ra != rb {
                // the pinned root, else the lower index, represents the union
                let keep_a = is_pinned[ra] || (!is_pinned[rb] && ra < rb);
                let (keep, drop) = if keep_a { (ra, rb) } else { (rb, ra) };
                parent[drop] = keep;
                is_pinned[keep] |= is_pinned[drop];
            }
        }
        let mut map: Vec<Option<usize>> = Vec::with_capacity(n);
        let mut free = vec![true; n];
        for v in 0..n {
            let r = root(&mut parent, v);
            if is_pinned[r] {
                map.push(None);
                free[v] = false;
            } else {
                map.push(Some(r));
                free[v] = r == v;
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
        let mut count = vec![1usize; n + 1];
        let mut total = 0usize;
        entries(&mut |r, c| {
            if let Some((_, c)) = mapped((r, c)) {
                count[c] += 1;
            }
            total += 1;
        });
        assert!(total < u32::MAX as usize, "too many Hessian contributions");
        let mut begin = vec![0usize; n + 1];
        for c in 0..n {
            begin[c + 1] = begin[c] + count[c];
        }
        // (row, contribution index or u32::MAX for the diagonal), by column
        let none = u32::MAX;
        let mut items = vec![(0u32, none); begin[n]];
        let mut fill = begin.clone();
        for c in 0..n {
            items[fill[c]] = (c as u32, none);
            fill[c] += 1;
        }
        let mut k = 0u32;
        entries(&mut |r, c| {
            if let Some((r, c)) = mapped((r, c)) {
                items[fill[c]] = (r as u32, k);
                fill[c] += 1;
            }
            k += 1;
        });
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(begin[n]);
        let mut slots = vec![none; total];
        let mut diag = vec![0usize; n];
        col_ptr.push(0);
        for c in 0..n {
            let seg = &mut items[begin[c]..begin[c + 1]];
            seg.sort_unstable();
            for &(r, k) in seg.iter() {
                let r = r as usize;
                if row_idx.len() == *col_ptr.last().unwrap() || *row_idx.last().unwrap() != r {
                    row_idx.push(r);
                }
                let slot = row_idx.len() - 1;
                if k == none {
                    diag[c] = slot;
                } else {
                    slots[k as usize] = slot as u32;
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

    /// Which variables are free (neither pinned nor tied), by variable.
    pub fn free(&self) -> &[bool] {
        &self.free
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
            if s != u32::MAX {
                v[s as usize] += x;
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

    /// The lower triangle's structure in compressed columns: (column pointers,
    /// row indices); the values of [`Pattern::assemble`] follow it.
    pub fn csc_lower(&self) -> (&[usize], &[usize]) {
        (&self.col_ptr, &self.row_idx)
    }
}

/// The symbolic analysis of one pattern: the ordering and envelope, found once,
/// and where each Hessian contribution goes in it.
pub struct SymbolicCholesky {
    env: Arc<Envelope>,
    /// Envelope position of each contribution (in the objective's order), or
    /// u32::MAX where it is dropped; 32 bits, since at N = 1e5 these are 8 million
    /// entries read at every assembly.
    to_env: Vec<u32>,
    /// Envelope positions of the diagonals of the variables that are not free.
    fixed: Vec<usize>,
}

/// A numeric factorisation L L^T of A + shift I.
pub type Factor = EnvelopeFactor;

impl SymbolicCholesky {
    /// The symbolic analysis of a pattern.
    pub fn new(p: &Pattern) -> Option<Self> {
        let env = Envelope::new(p.n, &p.col_ptr, &p.row_idx);
        if env.len() >= u32::MAX as usize {
            return None;
        }
        let to_env = p
            .slots
            .iter()
            .map(|&s| {
                if s == u32::MAX {
                    s
                } else {
                    env.place(s as usize) as u32
                }
            })
            .collect();
        let fixed = (0..p.n)
            .filter(|&i| !p.free[i])
            .map(|i| env.place(p.diag[i]))
            .collect();
        Some(SymbolicCholesky {
            env: Arc::new(env),
            to_env,
            fixed,
        })
    }

    /// The reduced Hessian from its contributions, block by block in the objective's
    /// order: `blocks` calls its argument with each run of values (summed straight
    /// into the envelope; no list of all contributions is kept).
    pub fn assemble(&self, blocks: impl FnOnce(&mut dyn FnMut(&[f64]))) -> Hessian {
        let mut a = self.env.buffer(None);
        let mut k = 0usize;
        let to = &self.to_env;
        blocks(&mut |vals: &[f64]| {
            for (&v, &s) in vals.iter().zip(&to[k..k + vals.len()]) {
                if s != u32::MAX {
                    a[s as usize] += v;
                }
            }
            k += vals.len();
        });
        for &d in &self.fixed {
            a[d] = 1.0;
        }
        Hessian {
            env: self.env.clone(),
            a,
        }
    }

    /// Storage of the factor L (entries of its envelope).
    pub fn factor_len(&self) -> usize {
        self.env.len()
    }
}

#[cfg(test)]
mod tests;
