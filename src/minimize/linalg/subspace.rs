//! The few lowest eigenpairs of a positive definite operator by block inverse
//! iteration with Rayleigh-Ritz: the soft subspace a near-symmetry certificate
//! takes out of the Newton and round-off steps. One vector (inverse iteration)
//! is not enough where two modes are soft
//! together (a pattern that slides and breathes): a vector converged only to
//! the ratio of their eigenvalues leaves a rest along the other that fails the
//! step tolerance. Written here because it needs only solves and products with
//! the operator (the sparse factor, or CG on the non-local Hessian), which no
//! eigen-solver crate takes as they are.

use crate::numeric::dot;
use nalgebra::{DMatrix, SymmetricEigen};

/// Eigenpairs (ascending values, unit vectors in the reduced variables).
pub type Pairs = Vec<(f64, Vec<f64>)>;

/// Orthonormalises the columns in place (modified Gram-Schmidt, twice); drops
/// only those that vanish exactly. A column that the first solves aligned with a
/// much softer one keeps its residual, however small: renormalised it is a fresh
/// direction, which the next iterations refine.
fn orthonormalise(vs: &mut Vec<Vec<f64>>) {
    let mut out: Vec<Vec<f64>> = Vec::with_capacity(vs.len());
    for mut v in vs.drain(..) {
        let n0 = dot(&v, &v).sqrt();
        for _ in 0..2 {
            for b in &out {
                let c = dot(&v, b);
                v.iter_mut().zip(b).for_each(|(x, y)| *x -= c * y);
            }
        }
        let n = dot(&v, &v).sqrt();
        if n > 1e-200 * n0 && n > 0.0 {
            v.iter_mut().for_each(|x| *x /= n);
            out.push(v);
        }
    }
    *vs = out;
}

/// The k lowest eigenpairs of A (positive definite on the `free` variables),
/// given x -> A^-1 x (`solve`, None where it fails) and x -> A x (`apply`): k +
/// `guard` vectors iterated (the extra ones speed the convergence of the k-th:
/// its rate is lambda_k / lambda_{k+guard+1}), Ritz
/// pairs of A on their span, until the k Ritz values change by less than 1e-8
/// of themselves or `atol` (the products' round-off, which a Ritz value at the
/// round-off level never settles below) and the subspace turns by less than
/// 1e-8 (1 - cos: an angle of 1.4e-4, which leaves a rest of 1.4e-4 of a step's
/// soft component), or after `max_iter` solves of each. The block starts from
/// the vectors of `start` (a lower k's converged pairs), the rest from fixed
/// vectors with weight everywhere. None where a solve fails.
pub fn lowest_pairs(
    free: &[bool],
    (k, guard): (usize, usize),
    (max_iter, atol): (usize, f64),
    start: &[Vec<f64>],
    solve: &mut dyn FnMut(&[f64]) -> Option<Vec<f64>>,
    apply: &mut dyn FnMut(&[f64]) -> Vec<f64>,
) -> Option<Pairs> {
    let dim = free.iter().filter(|&&f| f).count();
    let b = (k + guard).min(dim);
    if b == 0 {
        return Some(Vec::new());
    }
    let n = free.len();
    // deterministic starts with weight everywhere, independent of each other
    let mut vs: Vec<Vec<f64>> = (0..b)
        .map(|j| {
            (0..n)
                .map(|i| {
                    if free[i] {
                        ((i as f64 + 1.0) * (0.618_033_988_75 + 0.1 * j as f64)).fract() - 0.5
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    for (v, s) in vs.iter_mut().zip(start) {
        v.iter_mut()
            .zip(s)
            .zip(free)
            .for_each(|((a, &b), &f)| *a = if f { b } else { 0.0 });
    }
    orthonormalise(&mut vs);
    let mut pairs: Pairs = Vec::new();
    for _ in 0..max_iter {
        let mut ws = Vec::with_capacity(vs.len());
        for v in &vs {
            let mut w = solve(v)?;
            w.iter_mut().zip(free).for_each(|(x, &f)| {
                if !f {
                    *x = 0.0
                }
            });
            ws.push(w);
        }
        orthonormalise(&mut ws);
        // Rayleigh-Ritz on span(ws)
        let m = ws.len();
        let aw: Vec<Vec<f64>> = ws.iter().map(|w| apply(w)).collect();
        let g = DMatrix::from_fn(m, m, |r, c| {
            0.5 * (dot(&ws[r], &aw[c]) + dot(&ws[c], &aw[r]))
        });
        let eig = SymmetricEigen::new(g);
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let ritz: Vec<Vec<f64>> = order
            .iter()
            .map(|&c| {
                let mut r = vec![0.0; n];
                for (j, w) in ws.iter().enumerate() {
                    let y = eig.eigenvectors[(j, c)];
                    r.iter_mut().zip(w).for_each(|(a, b)| *a += y * b);
                }
                r
            })
            .collect();
        // how far the subspace of the k wanted turned: 1 - cos of the largest angle
        let turn = if vs.len() == ritz.len() {
            (0..k.min(m))
                .map(|i| {
                    let proj: f64 = vs.iter().map(|v| dot(v, &ritz[i]).powi(2)).sum();
                    1.0 - proj.sqrt()
                })
                .fold(0.0f64, f64::max)
        } else {
            1.0
        };
        let next: Pairs = order
            .iter()
            .zip(&ritz)
            .take(k)
            .map(|(&c, r)| (eig.eigenvalues[c], r.clone()))
            .collect();
        let settled = next.len() == pairs.len()
            && next
                .iter()
                .zip(&pairs)
                .all(|(a, b)| (a.0 - b.0).abs() <= (1e-8 * a.0.abs()).max(atol));
        pairs = next;
        vs = ritz;
        if settled && turn < 1e-8 {
            break;
        }
    }
    Some(pairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_diagonal_operator_gives_its_lowest_pairs() {
        // eigenvalues 1e-13, 2e-12 (two soft modes), then 1 and up; one variable pinned
        let d: Vec<f64> = (0..40)
            .map(|i| match i {
                7 => 1e-13,
                23 => 2e-12,
                _ => 1.0 + i as f64,
            })
            .collect();
        let mut free = vec![true; 40];
        free[3] = false;
        let mut solve = |v: &[f64]| Some(v.iter().zip(&d).map(|(a, b)| a / b).collect());
        let mut apply = |v: &[f64]| v.iter().zip(&d).map(|(a, b)| a * b).collect();
        let pairs = lowest_pairs(&free, (3, 1), (50, 0.0), &[], &mut solve, &mut apply).unwrap();
        assert!((pairs[0].0 - 1e-13).abs() < 1e-20, "{}", pairs[0].0);
        assert!((pairs[1].0 - 2e-12).abs() < 1e-19, "{}", pairs[1].0);
        assert!((pairs[2].0 - 1.0).abs() < 1e-6, "{}", pairs[2].0);
        assert!((pairs[0].1[7].abs() - 1.0).abs() < 1e-12);
        assert!((pairs[1].1[23].abs() - 1.0).abs() < 1e-12);
        assert_eq!(pairs[0].1[3], 0.0);
    }
}
