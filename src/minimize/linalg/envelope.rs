//! Envelope (skyline) Cholesky factorisation in a bandwidth-reducing ordering.
//!
//! Written by hand because the Hessians here are thin rings: a periodic chain of
//! cells couples each vertex to its neighbours only. In the natural or a reverse
//! Cuthill–McKee ordering every row of L is one contiguous run of columns (its
//! envelope, which Cholesky does not fill outside), so the factorisation is dot
//! products over contiguous slices: O(n w^2) for half-bandwidth w, linear in N,
//! with no per-column symbolic work. General sparse codes (faer's simplicial and
//! supernodal LLT, nalgebra-sparse's CscCholesky) pay for a generality this
//! structure does not need: docs/benchmarks.md has the three side by side.

use crate::numeric::dot;
use std::sync::{Arc, Mutex};

/// The ordering and the envelope of one sparsity pattern (lower triangle, CSC).
#[derive(Debug)]
pub(super) struct Envelope {
    n: usize,
    /// Position k of the ordering -> variable.
    perm: Vec<usize>,
    /// First column (position) of row k's envelope.
    first: Vec<usize>,
    /// Where row k's envelope begins in the storage; its diagonal is last.
    start: Vec<usize>,
    /// Storage index of each slot of the pattern's values.
    place: Vec<usize>,
    /// Storage buffers of dropped matrices and factors, for reuse: at N = 1e5 a
    /// buffer is 34 MB, which the allocator maps afresh each time (and the kernel
    /// zeroes, page by page) unless it is kept.
    pool: Mutex<Vec<Vec<f64>>>,
}

/// The multiply-adds of the factorisation in an envelope (first column of each
/// row): entry (k, j) takes a dot product over the columns both rows' envelopes
/// share, j - max(f_k, f_j).
fn cost(first: &[usize]) -> usize {
    let mut flops = 0usize;
    for (k, &fk) in first.iter().enumerate() {
        for j in fk..k {
            flops += j - fk.max(first[j]) + 1;
        }
        flops += k - fk + 1;
    }
    flops
}

/// A symmetric adjacency in compressed rows, without the diagonal.
struct Graph {
    ptr: Vec<usize>,
    idx: Vec<usize>,
}

impl Graph {
    fn of_lower(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> Graph {
        let mut deg = vec![0usize; n];
        for c in 0..n {
            for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
                if r != c {
                    deg[r] += 1;
                    deg[c] += 1;
                }
            }
        }
        let mut ptr = vec![0usize; n + 1];
        for v in 0..n {
            ptr[v + 1] = ptr[v] + deg[v];
        }
        let mut fill = ptr.clone();
        let mut idx = vec![0usize; ptr[n]];
        for c in 0..n {
            for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
                if r != c {
                    idx[fill[r]] = c;
                    fill[r] += 1;
                    idx[fill[c]] = r;
                    fill[c] += 1;
                }
            }
        }
        Graph { ptr, idx }
    }

    fn nb(&self, v: usize) -> &[usize] {
        &self.idx[self.ptr[v]..self.ptr[v + 1]]
    }

    fn degree(&self, v: usize) -> usize {
        self.ptr[v + 1] - self.ptr[v]
    }
}

/// First column of each row in the ordering `perm` (position -> variable).
fn envelope_of(g: &Graph, perm: &[usize]) -> Vec<usize> {
    let mut pos = vec![0usize; perm.len()];
    for (k, &v) in perm.iter().enumerate() {
        pos[v] = k;
    }
    perm.iter()
        .enumerate()
        .map(|(k, &v)| g.nb(v).iter().map(|&u| pos[u]).fold(k, usize::min))
        .collect()
}

/// Breadth-first levels from `root` within unmarked nodes, marking them with
/// `mark`: (order, number of levels); the last level ends the order at `last`.
fn bfs(g: &Graph, root: usize, seen: &mut [u32], mark: u32) -> (Vec<usize>, usize, usize) {
    let mut order = vec![root];
    seen[root] = mark;
    let (mut lo, mut depth) = (0usize, 1usize);
    let mut nb = Vec::new();
    loop {
        let hi = order.len();
        for q in lo..hi {
            nb.clear();
            nb.extend(g.nb(order[q]).iter().copied().filter(|&u| seen[u] != mark));
            // Cuthill–McKee: neighbours by increasing degree (then index, for determinism)
            nb.sort_unstable_by_key(|&u| (g.degree(u), u));
            for &u in &nb {
                if seen[u] != mark {
                    seen[u] = mark;
                    order.push(u);
                }
            }
        }
        if order.len() == hi {
            return (order, depth, lo);
        }
        lo = hi;
        depth += 1;
    }
}

/// Reverse Cuthill–McKee, each component from a pseudo-peripheral node (George & Liu).
fn reverse_cuthill_mckee(g: &Graph, n: usize) -> Vec<usize> {
    // seen[v]: 0 unvisited, 1 placed, larger: visited by a trial search
    let mut seen = vec![0u32; n];
    let mut mark = 1u32;
    let mut order = Vec::with_capacity(n);
    for s in 0..n {
        if seen[s] == 1 {
            continue;
        }
        let mut root = s;
        let mut depth = 0usize;
        for _ in 0..4 {
            mark += 1;
            // a trial search must not enter placed nodes: they keep mark 1
            let mut trial = seen
                .iter()
                .map(|&m| if m == 1 { mark } else { 0 })
                .collect::<Vec<_>>();
            let (ord, d, last) = bfs(g, root, &mut trial, mark);
            if d <= depth {
                break;
            }
            depth = d;
            root = *ord[last..]
                .iter()
                .min_by_key(|&&u| (g.degree(u), u))
                .unwrap();
        }
        let (ord, _, _) = bfs(g, root, &mut seen, 1);
        order.extend_from_slice(&ord);
    }
    order.reverse();
    order
}

impl Envelope {
    /// The envelope of the pattern (CSC lower triangle: col_ptr, row_idx) in the
    /// cheaper of the natural and the reverse Cuthill–McKee orderings.
    pub(super) fn new(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> Envelope {
        let g = Graph::of_lower(n, col_ptr, row_idx);
        let natural: Vec<usize> = (0..n).collect();
        let rcm = reverse_cuthill_mckee(&g, n);
        let (fa, fb) = (envelope_of(&g, &natural), envelope_of(&g, &rcm));
        // counting the cost takes the envelope's size times its width: where
        // one envelope is over twice the other's (auxiliary variables numbered
        // after all of an objective's own, far from the sites they couple to:
        // 42 % of a relaxation's time) the smaller is taken uncounted
        let size = |f: &[usize]| f.iter().enumerate().map(|(k, &f)| k - f).sum::<usize>();
        let (sa, sb) = (size(&fa), size(&fb));
        let rcm_cheaper = if sa > 2 * sb {
            true
        } else if sb > 2 * sa {
            false
        } else {
            cost(&fb) < cost(&fa)
        };
        let (perm, first) = if rcm_cheaper {
            (rcm, fb)
        } else {
            (natural, fa)
        };
        let mut pos = vec![0usize; n];
        for (k, &v) in perm.iter().enumerate() {
            pos[v] = k;
        }
        let mut start = Vec::with_capacity(n + 1);
        let mut len = 0usize;
        for (k, &f) in first.iter().enumerate() {
            start.push(len);
            len += k - f + 1;
        }
        start.push(len);
        let at = |a: usize, b: usize| {
            let (r, c) = (pos[a].max(pos[b]), pos[a].min(pos[b]));
            start[r] + c - first[r]
        };
        let mut place = Vec::with_capacity(row_idx.len());
        for c in 0..n {
            for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
                place.push(at(r, c));
            }
        }
        Envelope {
            n,
            perm,
            first,
            start,
            place,
            pool: Mutex::new(Vec::new()),
        }
    }

    /// Storage length of L.
    pub(super) fn len(&self) -> usize {
        self.start[self.n]
    }

    /// Envelope position of slot s of the pattern.
    pub(super) fn place(&self, s: usize) -> usize {
        self.place[s]
    }

    /// A storage buffer holding a copy of `src` (zeros when None).
    pub(super) fn buffer(&self, src: Option<&[f64]>) -> Vec<f64> {
        let mut v = self
            .pool
            .lock()
            .map(|mut p| p.pop())
            .ok()
            .flatten()
            .unwrap_or_default();
        v.clear();
        match src {
            Some(s) => v.extend_from_slice(s),
            None => v.resize(self.len(), 0.0),
        }
        v
    }

    /// Returns a storage buffer for reuse (a few are kept).
    fn recycle(&self, v: Vec<f64>) {
        if v.capacity() >= self.len()
            && let Ok(mut p) = self.pool.lock()
            && p.len() < 6
        {
            p.push(v);
        }
    }
}

/// A symmetric matrix stored as the lower triangle of its envelope, in the
/// envelope's ordering: the reduced Hessian (see [`super::SymbolicCholesky::assemble`]).
#[derive(Debug, Clone)]
pub struct Hessian {
    pub(super) env: Arc<Envelope>,
    pub(super) a: Vec<f64>,
}

impl Drop for Hessian {
    fn drop(&mut self) {
        self.env.recycle(std::mem::take(&mut self.a));
    }
}

impl Hessian {
    /// L L^T = A + shift I, or None when that matrix is not positive definite.
    pub fn factor(&self, shift: f64) -> Option<EnvelopeFactor> {
        EnvelopeFactor::new::<false>(&self.env, &self.a, shift)
    }

    /// L S L^T = A with S = diag(+-1), for a symmetric matrix that need not be
    /// positive definite (no pivoting: None when a pivot is below 1e-13 of its
    /// diagonal entry). By Sylvester's law the negative entries of S count the
    /// negative eigenvalues ([`EnvelopeFactor::negative_pivots`]).
    pub fn factor_signed(&self) -> Option<EnvelopeFactor> {
        EnvelopeFactor::new::<true>(&self.env, &self.a, 0.0)
    }

    /// A + diag(d) for the (variable, value) entries of `d`: the matrix a
    /// preconditioner factors when a non-local term is added to A by its product.
    pub fn plus_diagonal(&self, d: &[(usize, f64)]) -> Hessian {
        let e = &*self.env;
        let mut pos = vec![0usize; e.n];
        for (k, &v) in e.perm.iter().enumerate() {
            pos[v] = k;
        }
        let mut a = e.buffer(Some(&self.a));
        for &(v, val) in d {
            let k = pos[v];
            a[e.start[k] + k - e.first[k]] += val;
        }
        Hessian {
            env: self.env.clone(),
            a,
        }
    }

    /// y = A x (x and y indexed by variable).
    pub fn matvec(&self, x: &[f64]) -> Vec<f64> {
        let e = &*self.env;
        let xp: Vec<f64> = e.perm.iter().map(|&v| x[v]).collect();
        let mut yp = vec![0.0; e.n];
        for k in 0..e.n {
            let (fk, sk) = (e.first[k], e.start[k]);
            let row = &self.a[sk..sk + k - fk + 1];
            let (off, d) = row.split_at(k - fk);
            yp[k] += dot(off, &xp[fk..k]) + d[0] * xp[k];
            let xk = xp[k];
            for (y, &v) in yp[fk..k].iter_mut().zip(off) {
                *y += v * xk;
            }
        }
        let mut y = vec![0.0; e.n];
        for (k, &v) in e.perm.iter().enumerate() {
            y[v] = yp[k];
        }
        y
    }

    /// Largest absolute row sum (a bound on the largest eigenvalue).
    pub fn gershgorin(&self) -> f64 {
        let e = &*self.env;
        let mut rows = vec![0.0f64; e.n];
        for k in 0..e.n {
            let (fk, sk) = (e.first[k], e.start[k]);
            let row = &self.a[sk..sk + k - fk + 1];
            for (j, &v) in (fk..=k).zip(row) {
                rows[k] += v.abs();
                if j != k {
                    rows[j] += v.abs();
                }
            }
        }
        rows.into_iter().fold(0.0, f64::max).max(1e-300)
    }
}

/// Below this, a factor's entry or a solve's component is set to zero. Inside an
/// envelope many entries are structurally present but decay geometrically (the
/// coupling of a ring's two strands, or of its seam rows, dies away along the
/// chain); left alone they reach the subnormal range, where every operation on
/// them costs ~100 cycles and a factorisation at N = 1e4 ran 8 times slower.
const FLUSH: f64 = 1e-200;

#[inline(always)]
fn flushed(v: f64) -> f64 {
    if v.abs() < FLUSH { 0.0 } else { v }
}

/// Sum of products weighted by signs.
#[inline]
fn dot_signed(a: &[f64], b: &[f64], s: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(s)
        .fold(0.0, |acc, ((x, y), w)| acc + x * y * w)
}

/// A numeric factorisation L L^T of a shifted matrix (or L S L^T of an
/// indefinite one) in the envelope's ordering.
#[derive(Debug, Clone)]
pub struct EnvelopeFactor {
    env: Arc<Envelope>,
    l: Vec<f64>,
    /// 1 / L_kk.
    inv: Vec<f64>,
    /// S of a signed factorisation (empty for L L^T).
    sign: Vec<f64>,
}

impl Drop for EnvelopeFactor {
    fn drop(&mut self) {
        self.env.recycle(std::mem::take(&mut self.l));
    }
}

impl EnvelopeFactor {
    /// L L^T = A + shift I in place of the envelope values of A, or None when a
    /// pivot is not positive (the matrix is not positive definite). SIGNED: L S L^T
    /// = A + shift I with S = sign of each pivot; None at a pivot below 1e-13 of
    /// its diagonal entry.
    pub(super) fn new<const SIGNED: bool>(
        env: &Arc<Envelope>,
        a: &[f64],
        shift: f64,
    ) -> Option<Self> {
        let e = &**env;
        // L is written over a copy of A made 256 rows ahead of the elimination
        // (while they are in cache: one pass over the storage, not two)
        let mut l = e.buffer(Some(&[]));
        l.reserve(e.len());
        let mut inv = vec![0.0; e.n];
        let mut sign = if SIGNED { vec![1.0; e.n] } else { Vec::new() };
        let mut copied = 0;
        for k in 0..e.n {
            if k == copied {
                copied = (k + 256).min(e.n);
                l.extend_from_slice(&a[e.start[k]..e.start[copied]]);
                for r in k..copied {
                    l[e.start[r + 1] - 1] += shift;
                }
            }
            let (fk, sk) = (e.first[k], e.start[k]);
            let (done, row) = l.split_at_mut(sk);
            let row = &mut row[..k - fk + 1];
            for j in fk..k {
                let (fj, sj) = (e.first[j], e.start[j]);
                let lo = fk.max(fj);
                let rj = &done[sj + lo - fj..sj + j - fj];
                let s = if SIGNED {
                    (row[j - fk] - dot_signed(&row[lo - fk..j - fk], rj, &sign[lo..j])) * sign[j]
                } else {
                    row[j - fk] - dot(&row[lo - fk..j - fk], rj)
                };
                row[j - fk] = flushed(s * inv[j]);
            }
            let (off, d) = row.split_at_mut(k - fk);
            let a_kk = d[0];
            let d = if SIGNED {
                a_kk - dot_signed(off, off, &sign[fk..k])
            } else {
                a_kk - dot(off, off)
            };
            let ok = if SIGNED {
                d.abs() > 1e-13 * a_kk.abs() && d.is_finite()
            } else {
                d > 0.0 && d.is_finite()
            };
            if !ok {
                e.recycle(l);
                return None;
            }
            if SIGNED && d < 0.0 {
                sign[k] = -1.0;
            }
            let r = d.abs().sqrt();
            row[k - fk] = r;
            inv[k] = 1.0 / r;
        }
        Some(EnvelopeFactor {
            env: env.clone(),
            l,
            inv,
            sign,
        })
    }

    /// Negative pivots of a signed factorisation: the number of negative
    /// eigenvalues (0 for L L^T).
    pub fn negative_pivots(&self) -> usize {
        self.sign.iter().filter(|&&s| s < 0.0).count()
    }

    /// The number of variables.
    pub fn dim(&self) -> usize {
        self.env.n
    }

    /// Solves L L^T x = b in place (b indexed by variable).
    pub fn solve(&self, b: &mut [f64]) {
        let e = &*self.env;
        let mut y: Vec<f64> = e.perm.iter().map(|&v| b[v]).collect();
        // L y = b, row by row
        for k in 0..e.n {
            let (fk, sk) = (e.first[k], e.start[k]);
            let row = &self.l[sk..sk + k - fk + 1];
            y[k] = flushed((y[k] - dot(&row[..k - fk], &y[fk..k])) * self.inv[k]);
        }
        // S y
        for (v, s) in y.iter_mut().zip(&self.sign) {
            *v *= s;
        }
        // L^T x = y, by columns of L^T (rows of L) from the last
        for k in (0..e.n).rev() {
            let (fk, sk) = (e.first[k], e.start[k]);
            let row = &self.l[sk..sk + k - fk + 1];
            let xk = flushed(y[k] * self.inv[k]);
            y[k] = xk;
            if xk != 0.0 {
                for (yj, &lkj) in y[fk..k].iter_mut().zip(&row[..k - fk]) {
                    *yj -= lkj * xk;
                }
            }
        }
        for (k, &v) in e.perm.iter().enumerate() {
            b[v] = y[k];
        }
    }
}
