use super::*;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

/// A periodic chain of springs with a ground spring on each node, as Hessian
/// contributions (both (r, c) and (c, r) off the diagonal).
fn chain(n: usize, ground: f64) -> (Vec<(usize, usize)>, Vec<f64>) {
    let mut e = Vec::new();
    let mut v = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        for (a, b, x) in [
            (i, i, 1.0),
            (j, j, 1.0),
            (i, j, -1.0),
            (j, i, -1.0),
            (i, i, ground),
        ] {
            e.push((a, b));
            v.push(x);
        }
    }
    (e, v)
}

/// The same contributions relabelled by a permutation (a chain whose natural
/// order is scrambled: only a bandwidth-reducing ordering makes it banded).
fn relabelled(e: &[(usize, usize)], perm: &[usize]) -> Vec<(usize, usize)> {
    e.iter().map(|&(a, b)| (perm[a], perm[b])).collect()
}

fn dense(n: usize, e: &[(usize, usize)], v: &[f64]) -> DMatrix<f64> {
    let mut d = DMatrix::zeros(n, n);
    for (&(r, c), &x) in e.iter().zip(v) {
        d[(r, c)] += x;
    }
    d
}

fn matrix(p: &Pattern, v: &[f64]) -> (SymbolicCholesky, Hessian) {
    let chol = SymbolicCholesky::new(p).unwrap();
    let h = chol.assemble(|block| block(v));
    (chol, h)
}

/// Solve, product and eigenvalues against the dense matrix.
fn check_against_dense(n: usize, e: &[(usize, usize)], v: &[f64]) {
    let p = Pattern::new(n, e, &[], &[]);
    let (_, h) = matrix(&p, v);
    let d = dense(n, e, v);
    let f = h.factor(0.0).unwrap();
    let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() + 0.3).collect();
    let mut x = b.clone();
    f.solve(&mut x);
    let ax = &d * DVector::from_vec(x.clone());
    for i in 0..n {
        assert!(
            (ax[i] - b[i]).abs() < 1e-11,
            "row {i}: {} vs {}",
            ax[i],
            b[i]
        );
    }
    let mv = h.matvec(&b);
    let want = &d * DVector::from_vec(b.clone());
    for i in 0..n {
        assert!((mv[i] - want[i]).abs() < 1e-13);
    }
    let mut ev: Vec<f64> = d.symmetric_eigenvalues().iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    // the lowest exactly; the others are eigenvalues, among the lowest distinct ones
    // (a degenerate one may appear once or, through round-off, twice)
    let mut distinct = ev.clone();
    distinct.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * ev[n - 1]);
    let low = lowest_eigenvalues(&p, &f, 3);
    let tol = 1e-10 * ev[n - 1];
    assert!((low[0] - ev[0]).abs() < tol, "{low:?} vs {ev:?}");
    for (k, &l) in low.iter().enumerate() {
        assert!(
            ev.iter().any(|&x| (x - l).abs() < tol),
            "{l} is no eigenvalue: {ev:?}"
        );
        assert!(
            l <= distinct[k.min(distinct.len() - 1)] + tol,
            "{low:?} vs {distinct:?}"
        );
    }
    let rowsum = (0..n)
        .map(|r| (0..n).map(|c| d[(r, c)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    assert!((h.gershgorin() - rowsum).abs() < 1e-12);
    // a shift below minus the lowest eigenvalue is refused, one above it accepted
    assert!(h.factor(-ev[0] - 1e-6).is_none());
    assert!(h.factor(-ev[0] + 1e-6).is_some());
}

#[test]
fn the_natural_order_of_a_ring_factors_and_solves() {
    let (e, v) = chain(12, 0.1);
    check_against_dense(12, &e, &v);
}

#[test]
fn a_scrambled_ring_is_reordered_into_a_narrow_envelope() {
    let n = 40;
    // i -> 7 i mod 40 scatters neighbours across the whole matrix
    let perm: Vec<usize> = (0..n).map(|i| (7 * i) % n).collect();
    let (e, v) = chain(n, 0.05);
    let e = relabelled(&e, &perm);
    check_against_dense(n, &e, &v);
    let p = Pattern::new(n, &e, &[], &[]);
    let chol = SymbolicCholesky::new(&p).unwrap();
    // the ring in a good order: a few entries a row, not the n^2 / 2 of its natural one
    assert!(chol.factor_len() < 4 * n, "{}", chol.factor_len());
}

#[test]
fn disconnected_parts_and_isolated_variables_factor() {
    // two rings of 5 and one free node with only a diagonal
    let (mut e, mut v) = chain(5, 0.2);
    let (e2, v2) = chain(5, 0.3);
    e.extend(e2.iter().map(|&(a, b)| (a + 5, b + 5)));
    v.extend(v2);
    e.push((10, 10));
    v.push(2.0);
    check_against_dense(11, &e, &v);
}

#[test]
fn a_singular_matrix_is_not_positive_definite() {
    // the ring without ground springs has the uniform zero mode
    let (e, v) = chain(8, 0.0);
    let p = Pattern::new(8, &e, &[], &[]);
    let (_, h) = matrix(&p, &v);
    assert!(h.factor(-1e-9).is_none());
    // pinning one node removes the zero mode
    let p = Pattern::new(8, &e, &[3], &[]);
    let (_, h) = matrix(&p, &v);
    assert!(h.factor(0.0).is_some());
}

#[test]
fn pins_and_ties_reduce_the_problem() {
    let n = 6;
    let (e, v) = chain(n, 0.1);
    // pin 0, tie 3 to 2: the reduced system couples the pair as one variable
    let p = Pattern::new(n, &e, &[0], &[(3, 2)]);
    let (_, h) = matrix(&p, &v);
    let f = h.factor(0.0).unwrap();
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

#[test]
fn chains_of_ties_form_one_class_and_a_pinned_member_holds_it() {
    let n = 8;
    let (e, v) = chain(n, 0.1);
    // 5 -> 4 -> 3: one class of three; 7 -> 6 with 6 pinned: both held
    let p = Pattern::new(n, &e, &[6], &[(5, 4), (4, 3), (7, 6)]);
    let step = p.expand(&p.reduce(&vec![1.0; n]));
    assert_eq!(step[3], 3.0);
    assert_eq!(step[4], 3.0);
    assert_eq!(step[5], 3.0);
    assert_eq!(step[6], 0.0);
    assert_eq!(step[7], 0.0);
    // enforce keeps each class's offsets and the pinned values
    let from: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let mut to = from.iter().map(|x| x + 0.5).collect::<Vec<_>>();
    to[4] = 100.0;
    to[7] = -1.0;
    p.enforce(&from, &mut to);
    assert_eq!(to[4] - to[3], 1.0);
    assert_eq!(to[5] - to[3], 2.0);
    assert_eq!((to[6], to[7]), (6.0, 7.0));
    let (_, h) = matrix(&p, &v);
    assert!(h.factor(0.0).is_some());
}

#[test]
fn sturm_bisection_finds_the_largest_eigenvalues_of_a_tridiagonal() {
    let alpha = [2.0, -1.0, 3.5, 0.25, 1.0, 4.0];
    let beta = [0.5, 1.5, -0.7, 0.2, 0.9];
    let t = DMatrix::from_fn(6, 6, |r, c| {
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
    let mut ev: Vec<f64> = t.symmetric_eigenvalues().iter().copied().collect();
    ev.sort_by(|a, b| b.total_cmp(a));
    let got = lanczos::largest_tridiagonal(&alpha, &beta, 4);
    for k in 0..4 {
        assert!((got[k] - ev[k]).abs() < 1e-13, "{got:?} vs {ev:?}");
    }
}

/// A random symmetric band-plus-seam matrix (a ring with next-nearest
/// neighbours): off-diagonals in (-0.5, 0.5), diagonals `diag` plus `spread`
/// times a number in (-0.5, 0.5).
fn random_ring(n: usize, seed: u64, diag: f64, spread: f64) -> (Vec<(usize, usize)>, Vec<f64>) {
    let mut e = Vec::new();
    let mut v = Vec::new();
    let mut x = seed as f64 * 0.618;
    let mut rnd = || {
        x = (x * 9.73 + 0.31).fract();
        x - 0.5
    };
    for i in 0..n {
        for d in 1..=2usize {
            let j = (i + d) % n;
            let w = rnd();
            e.extend([(i, j), (j, i)]);
            v.extend([w, w]);
        }
        e.push((i, i));
        v.push(diag + spread * rnd());
    }
    (e, v)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Random symmetric positive definite band-plus-seam matrices: the envelope
    /// factorisation solves them to round-off.
    #[test]
    fn random_ring_matrices_are_solved(n in 4usize..30, seed in 0u64..1000) {
        let (e, v) = random_ring(n, seed, 5.0, 1.0);
        check_against_dense(n, &e, &v);
    }

    /// Random symmetric indefinite ring matrices: the signed factorisation solves
    /// them and its negative pivots count the negative eigenvalues.
    #[test]
    fn signed_factorisation_solves_indefinite_matrices_and_counts_their_inertia(
        n in 4usize..30, seed in 0u64..1000, shift in -3.0f64..3.0,
    ) {
        let (e, v) = random_ring(n, seed, shift, 2.0);
        let p = Pattern::new(n, &e, &[], &[]);
        let (_, h) = matrix(&p, &v);
        let d = dense(n, &e, &v);
        let ev = d.symmetric_eigenvalues();
        // no pivoting: well-separated from singular only
        prop_assume!(ev.iter().all(|l| l.abs() > 1e-3));
        if let Some(f) = h.factor_signed() {
            let negative = ev.iter().filter(|&&l| l < 0.0).count();
            prop_assert_eq!(f.negative_pivots(), negative);
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() + 0.3).collect();
            let mut sol = b.clone();
            f.solve(&mut sol);
            let r = &d * DVector::from_vec(sol.clone()) - DVector::from_vec(b.clone());
            let scale = 1.0 + DVector::from_vec(sol).amax() * d.amax();
            prop_assert!(r.amax() < 1e-9 * scale, "residual {}", r.amax());
            if negative == 0 {
                prop_assert!(h.factor(0.0).is_some());
            }
        }
    }
}
