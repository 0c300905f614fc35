//! A translation-invariant dense kernel (a stroma's: the half-space's |q|, a
//! layer's) held in a sparse matrix by auxiliary variables: the Schur
//! complement of the layers on the kernel's variables is the kernel to a
//! stated relative error at every wavelength longer than four sites. The non-local Newton's CG is
//! preconditioned by the Cholesky factor of the sparse part together with the
//! layers ([`super::super::pcg`]): exact for the sparse part's non-uniformity
//! (a wrinkle's rotated cells, whose stiff entries no averaged or Fourier
//! approximation holds), close to exact for the kernel.
//!
//! Layer i is one variable phi_ij per site j with the energy
//! (alpha_i / 2) sum_j (y_j - phi_ij)^2 + (beta_i / 2) sum_j (phi_ij - phi_i,j+1)^2;
//! minimised over phi_i it is (1/2) sum_k w_i s_k / (s_k + p_i) |y_k|^2 with
//! s_k = 4 sin^2(pi k / n) the periodic Laplacian's eigenvalue, w_i = alpha_i and
//! p_i = alpha_i / beta_i. A constant a_0 on every y_j and layers at poles p_i
//! spaced geometrically over the Laplacian's spectrum fit any kernel that is a
//! Stieltjes function of s (|q| ~ sqrt(s), q coth(q h)); the weights are the
//! non-negative least-squares fit of the relative error (Lawson and Hanson
//! 1974), so the layers' matrix is positive semidefinite. This is the discrete
//! analogue of a graded grid of depth variables whose Dirichlet-to-Neumann map
//! is |q|; written here because no crate fits such layers.
//!
//! ```
//! use epiflex::minimize::linalg::KernelLayers;
//! // a half-space-like kernel c_k = |q_k| on 64 sites (c_0: the uniform mode's own)
//! let n = 64;
//! let c: Vec<f64> = (0..n)
//!     .map(|k| (2.0 * std::f64::consts::PI * k.min(n - k) as f64 / n as f64).max(0.1))
//!     .collect();
//! let layers = KernelLayers::fit(n, 1, 0, &c).unwrap();
//! assert!(layers.max_relative_error() < 0.02);
//! ```

use nalgebra::{DMatrix, DVector};

/// Auxiliary layers whose Schur complement on one component of every site is
/// a given circulant kernel, to [`KernelLayers::max_relative_error`].
#[derive(Debug, Clone)]
pub struct KernelLayers {
    n: usize,
    b: usize,
    comp: usize,
    a0: f64,
    /// (alpha_i, beta_i) of each layer kept (weight > 0).
    layers: Vec<(f64, f64)>,
    max_rel: f64,
}

/// Poles per decade of the Laplacian's spectrum.
/// Poles per decade of the Laplacian's spectrum before the fit drops those it
/// does not need (fewer layers: a cheaper factor; more: a closer fit. At 2350
/// half-space cells, 1 per decade keeps 8 layers to 5.9e-3 and the relaxation
/// is fastest, 0.75 s; 2.5 keep 13 to 3.3e-3, 1.47 s, with 20 % fewer CG
/// iterations; 0.5 keep 5 to 3.5e-2, and CG needs 5x as many).
const PER_DECADE: f64 = 1.0;

impl KernelLayers {
    /// The layers for the kernel acting on component `comp` of each of `n`
    /// sites of `b` variables, whose eigenvalue at mode k is `stiffness[k]`
    /// (k = 0..n; the kernel is real and symmetric, so `stiffness[k] == stiffness[n - k]`).
    /// None where it is not positive at every mode k > 0.
    pub fn fit(n: usize, b: usize, comp: usize, stiffness: &[f64]) -> Option<Self> {
        if n < 2 || comp >= b || stiffness.len() < n {
            return None;
        }
        let half = n / 2;
        // fitted up to a quarter of the modes: past them (waves of 4 cells and
        // less) the sites' own stiffness dominates any stroma's, and |q| as a
        // function of s has its square-root branch point at s = 4, which no sum
        // of poles at negative s follows
        let top = (n / 4).max(1);
        if (1..=half).any(|k| !(stiffness[k] > 0.0 && stiffness[k].is_finite())) {
            return None;
        }
        let s = |k: usize| 4.0 * (std::f64::consts::PI * k as f64 / n as f64).sin().powi(2);
        let (lo, hi) = (0.25 * s(1), 16.0);
        let count = ((hi / lo).log10() * PER_DECADE).ceil().max(1.0) as usize;
        let poles: Vec<f64> = (0..=count)
            .map(|i| lo * (hi / lo).powf(i as f64 / count as f64))
            .collect();
        // the modes fitted: all of the longest waves, then geometrically spaced
        let mut ks: Vec<usize> = (0..=top.min(64)).collect();
        let mut k = 64.0f64;
        while (k as usize) < top {
            k *= 1.05;
            ks.push((k as usize).min(top));
        }
        ks.dedup();
        // the uniform mode takes a_0: a kernel may give it a stiffness of its
        // own (the half-space: mode 1's, to remove the zero mode) that no
        // function of s continues
        ks.retain(|&k| k > 0);
        let cols = poles.len() + 1;
        let mut a = DMatrix::<f64>::zeros(ks.len(), cols);
        for (r, &k) in ks.iter().enumerate() {
            let inv = 1.0 / stiffness[k];
            a[(r, 0)] = inv;
            for (i, &p) in poles.iter().enumerate() {
                a[(r, i + 1)] = s(k) / (s(k) + p) * inv;
            }
        }
        let w = nnls(&a, &DVector::from_element(ks.len(), 1.0));
        let layers: Vec<(f64, f64)> = poles
            .iter()
            .zip(w.iter().skip(1))
            .filter(|&(_, &wi)| wi > 0.0)
            .map(|(&p, &wi)| (wi, wi / p))
            .collect();
        let mut out = KernelLayers {
            n,
            b,
            comp,
            a0: w[0],
            layers,
            max_rel: 0.0,
        };
        out.max_rel = (1..=top)
            .map(|k| (out.schur(k) / stiffness[k] - 1.0).abs())
            .fold(0.0, f64::max);
        out.max_rel.is_finite().then_some(out)
    }

    /// The largest relative error of the layers' kernel over the modes
    /// 0 < k <= n / 4 (the fit's range).
    pub fn max_relative_error(&self) -> f64 {
        self.max_rel
    }

    /// The number of layers.
    pub fn count(&self) -> usize {
        self.layers.len()
    }

    /// The layers' kernel at mode k: a_0 + sum_i w_i s_k / (s_k + p_i).
    pub fn schur(&self, k: usize) -> f64 {
        let s = 4.0
            * (std::f64::consts::PI * k as f64 / self.n as f64)
                .sin()
                .powi(2);
        self.a0
            + self
                .layers
                .iter()
                .map(|&(alpha, beta)| alpha * s / (s + alpha / beta))
                .sum::<f64>()
    }

    /// The number of variables with the layers': the sites' n b, then each
    /// layer's n.
    pub fn dim(&self) -> usize {
        self.n * (self.b + self.layers.len())
    }

    /// Layer i's variable at site j.
    fn phi(&self, i: usize, j: usize) -> usize {
        self.n * (self.b + i) + j
    }

    /// The layers' Hessian contributions (row, column), every off-diagonal one
    /// as (r, c) and (c, r), in the order of [`KernelLayers::values`].
    pub fn structure(&self, put: &mut dyn FnMut(usize, usize)) {
        let n = self.n;
        for j in 0..n {
            let y = self.b * j + self.comp;
            put(y, y);
        }
        for i in 0..self.layers.len() {
            for j in 0..n {
                let (y, p, q) = (
                    self.b * j + self.comp,
                    self.phi(i, j),
                    self.phi(i, (j + 1) % n),
                );
                put(y, y);
                put(y, p);
                put(p, y);
                put(p, p);
                put(q, q);
                put(p, q);
                put(q, p);
            }
        }
    }

    /// The values of [`KernelLayers::structure`].
    pub fn values(&self) -> Vec<f64> {
        let n = self.n;
        let mut v = vec![self.a0; n];
        for &(alpha, beta) in &self.layers {
            for _ in 0..n {
                v.extend_from_slice(&[alpha, -alpha, -alpha, alpha + beta, beta, -beta, -beta]);
            }
        }
        v
    }
}

/// The non-negative least-squares solution of A x = b (Lawson and Hanson's
/// active set; A has few columns).
fn nnls(a: &DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    let m = a.ncols();
    let mut x = DVector::<f64>::zeros(m);
    let mut passive = vec![false; m];
    let scale = a.norm() * b.norm();
    let solve = |passive: &[bool]| -> DVector<f64> {
        let idx: Vec<usize> = (0..m).filter(|&j| passive[j]).collect();
        let sub = a.select_columns(&idx);
        let z = sub
            .svd(true, true)
            .solve(b, 1e-13)
            .unwrap_or_else(|_| DVector::zeros(idx.len()));
        let mut full = DVector::<f64>::zeros(m);
        for (t, &j) in idx.iter().enumerate() {
            full[j] = z[t];
        }
        full
    };
    for _ in 0..3 * m {
        let w = a.transpose() * (b - a * &x);
        let Some(j) = (0..m)
            .filter(|&j| !passive[j] && w[j] > 1e-12 * scale)
            .max_by(|&p, &q| w[p].total_cmp(&w[q]))
        else {
            break;
        };
        passive[j] = true;
        loop {
            let z = solve(&passive);
            if (0..m).all(|i| !passive[i] || z[i] > 0.0) {
                x = z;
                break;
            }
            // step back to the first passive component that would go negative
            let step = (0..m)
                .filter(|&i| passive[i] && z[i] <= 0.0)
                .map(|i| x[i] / (x[i] - z[i]))
                .fold(1.0f64, f64::min);
            x = &x + (z - &x) * step;
            for i in 0..m {
                if passive[i] && x[i] <= 1e-15 {
                    passive[i] = false;
                    x[i] = 0.0;
                }
            }
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |q| (the half-space) on 10^4 sites and q coth(q d) (a layer) to 2 %
    /// at every mode, and the layers' Schur complement, formed by eliminating
    /// them exactly at one mode, equals the fitted kernel.
    #[test]
    fn fits_stroma_kernels_at_every_wavelength() {
        use std::f64::consts::PI;
        for n in [47usize, 1000, 10_000] {
            let q = |k: usize| 2.0 * PI * k.min(n - k) as f64 / n as f64;
            let half: Vec<f64> = (0..n).map(|k| 0.01 * q(k.max(1))).collect();
            let layer: Vec<f64> = (0..n)
                .map(|k| {
                    let q = q(k).max(1e-9);
                    0.01 * q / (q * 5.0).tanh()
                })
                .collect();
            for c in [half, layer] {
                let l = KernelLayers::fit(n, 4, 1, &c).unwrap();
                assert!(
                    l.max_relative_error() < 0.02,
                    "n {n}: {}",
                    l.max_relative_error()
                );
                // about one layer per decade of the spectrum (a cheap factor)
                assert!(l.count() <= 10, "n {n}: {} layers", l.count());
            }
        }
        // Schur complement at mode k by eliminating the layers in the energy:
        // a layer's phi_k = alpha y_k / (alpha + beta s_k)
        let n = 16;
        let c: Vec<f64> = (0..n).map(|k| 1.0 + k.min(n - k) as f64).collect();
        let l = KernelLayers::fit(n, 1, 0, &c).unwrap();
        let s = |k: usize| 4.0 * (PI * k as f64 / n as f64).sin().powi(2);
        for k in 0..n {
            let direct: f64 = l.a0
                + l.layers
                    .iter()
                    .map(|&(a, b)| {
                        let phi = a / (a + b * s(k));
                        a * (1.0 - phi).powi(2) + b * s(k) * phi * phi
                    })
                    .sum::<f64>();
            assert!(
                (direct - l.schur(k)).abs() < 1e-9 * direct.abs(),
                "{direct} {}",
                l.schur(k)
            );
        }
    }

    /// The layers' matrix applied to a periodic wave with each layer at its
    /// minimiser gives the kernel's stiffness times the wave on the sites and
    /// zero on the layers (it is their Schur complement).
    #[test]
    fn the_matrix_is_the_schur_complement() {
        use std::f64::consts::PI;
        let n = 12;
        let c: Vec<f64> = (0..n).map(|k| 0.5 + (k.min(n - k) as f64).sqrt()).collect();
        let l = KernelLayers::fit(n, 2, 1, &c).unwrap();
        let dim = l.dim();
        let mut rows = Vec::new();
        l.structure(&mut |r, c| rows.push((r, c)));
        let vals = l.values();
        let k = 3;
        let s = 4.0 * (PI * k as f64 / n as f64).sin().powi(2);
        let mut v = vec![0.0; dim];
        for j in 0..n {
            let wave = (2.0 * PI * (k * j) as f64 / n as f64).cos();
            v[2 * j + 1] = wave;
            for (i, &(a, b)) in l.layers.iter().enumerate() {
                v[l.phi(i, j)] = a / (a + b * s) * wave;
            }
        }
        let mut out = vec![0.0; dim];
        for (&(r, c), &x) in rows.iter().zip(&vals) {
            out[r] += x * v[c];
        }
        for j in 0..n {
            assert!((out[2 * j + 1] - l.schur(k) * v[2 * j + 1]).abs() < 1e-10);
            assert!(out[2 * j].abs() < 1e-14);
        }
        for o in &out[2 * n..] {
            assert!(o.abs() < 1e-10, "{o}");
        }
    }
}
