//! The linear algebra of one Newton iteration against N, and the Cholesky
//! factorisation of the reduced Hessian by three codes side by side.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use epiflex::minimize::{HessianLayout, Objective};
use epiflex::relax::TissueObjective;
use epiflex::{Model, Params, Tissue};
use faer::Side;
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use nalgebra_sparse::{CscMatrix, factorization::CscCholesky};
use std::hint::black_box;
use std::time::Duration;

/// A tissue of N cells with every term on, stretched (its Hessian positive
/// definite, as at a minimum) and undulated (no symmetry to exploit); the default
/// relax objective (translations pinned, the buckle's sliding tied).
fn problem(n: usize) -> (Model, Tissue) {
    let p = Params {
        delta: 0.3,
        bm_rigidity: 0.1,
        stroma_modulus: 0.05,
        strain: -0.01,
        ..Params::new(n)
    };
    let model = Model::new(&p).unwrap();
    let t = Tissue::flat(&p).unwrap().with_mode(0.05);
    (model, t)
}

/// Hessian assembly, numerical factorisation and one solve: one Newton iteration's
/// linear algebra (the gradient is benches/energy.rs).
fn iteration(c: &mut Criterion) {
    let mut g = c.benchmark_group("iteration");
    g.sample_size(10).warm_up_time(Duration::from_millis(500));
    for n in [1000usize, 10_000, 100_000] {
        let (model, t) = problem(n);
        let f = TissueObjective::pinned_at(&model, &t);
        let u = f.variables(&t);
        let cache = HessianLayout::new(&f, &u).unwrap();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("symbolic", n), &n, |b, _| {
            b.iter(|| HessianLayout::new(&f, black_box(&u)).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("hessian", n), &n, |b, _| {
            b.iter(|| cache.matrix(&f, black_box(&u)))
        });
        let h = cache.matrix(&f, &u);
        g.bench_with_input(BenchmarkId::new("factor", n), &n, |b, _| {
            b.iter(|| h.factor(black_box(0.0)).unwrap())
        });
        let fac = h.factor(0.0).unwrap();
        let mut rhs: Vec<f64> = (0..4 * n).map(|i| (i as f64).sin()).collect();
        g.bench_with_input(BenchmarkId::new("solve", n), &n, |b, _| {
            b.iter(|| fac.solve(black_box(&mut rhs)))
        });
        g.bench_with_input(BenchmarkId::new("all", n), &n, |b, _| {
            b.iter(|| {
                let h = cache.matrix(&f, black_box(&u));
                let fac = h.factor(0.0).unwrap();
                fac.solve(&mut rhs);
            })
        });
    }
    g.finish();
}

/// The reduced Hessian in compressed columns: its lower triangle, and the full
/// symmetric matrix (nalgebra-sparse wants both halves).
fn csc(n: usize) -> (usize, Vec<usize>, Vec<usize>, Vec<f64>, CscMatrix<f64>) {
    let (model, t) = problem(n);
    let f = TissueObjective::pinned_at(&model, &t);
    let u = f.variables(&t);
    let cache = HessianLayout::new(&f, &u).unwrap();
    let pattern = cache.pattern();
    let mut contributions = Vec::new();
    f.hessian_blocks(&u, &mut |b| contributions.extend_from_slice(b));
    let values = pattern.assemble(&contributions);
    let (cp, ri) = pattern.csc_lower();
    let dim = pattern.dim();
    let mut coo = nalgebra_sparse::CooMatrix::new(dim, dim);
    for col in 0..dim {
        for k in cp[col]..cp[col + 1] {
            coo.push(ri[k], col, values[k]);
            if ri[k] != col {
                coo.push(col, ri[k], values[k]);
            }
        }
    }
    (dim, cp.to_vec(), ri.to_vec(), values, CscMatrix::from(&coo))
}

/// Numerical Cholesky factorisation of the same matrix (symbolic analysis done
/// once, outside the loop): epiflex's envelope code, faer (simplicial or
/// supernodal as it chooses, AMD ordering), nalgebra-sparse (its refactor).
fn backends(c: &mut Criterion) {
    let mut g = c.benchmark_group("cholesky");
    g.sample_size(10).warm_up_time(Duration::from_millis(500));
    faer::set_global_parallelism(faer::Par::Seq);
    for n in [20usize, 100, 1000, 10_000, 100_000] {
        let (model, t) = problem(n);
        let f = TissueObjective::pinned_at(&model, &t);
        let u = f.variables(&t);
        let cache = HessianLayout::new(&f, &u).unwrap();
        let h = cache.matrix(&f, &u);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("envelope", n), &n, |b, _| {
            b.iter(|| h.factor(black_box(0.0)).unwrap())
        });
        let (dim, cp, ri, values, full) = csc(n);
        let sym = SymbolicSparseColMatRef::new_checked(dim, dim, &cp, None, &ri);
        let symbolic = SymbolicLlt::try_new(sym, Side::Lower).unwrap();
        g.bench_with_input(BenchmarkId::new("faer", n), &n, |b, _| {
            b.iter(|| {
                let m = SparseColMatRef::new(sym, black_box(&values));
                Llt::try_new_with_symbolic(symbolic.clone(), m, Side::Lower).unwrap()
            })
        });
        // check the three agree on a solve before timing nalgebra
        let fac = Llt::try_new_with_symbolic(
            symbolic.clone(),
            SparseColMatRef::new(sym, &values),
            Side::Lower,
        )
        .unwrap();
        let mut x1: Vec<f64> = (0..dim).map(|i| (i as f64 * 0.3).cos()).collect();
        let mut x2 = x1.clone();
        fac.solve_in_place_with_conj(
            faer::Conj::No,
            faer::MatMut::from_column_major_slice_mut(&mut x1, dim, 1),
        );
        h.factor(0.0).unwrap().solve(&mut x2);
        let err = x1
            .iter()
            .zip(&x2)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let scale = x1.iter().map(|a| a.abs()).fold(0.0, f64::max);
        assert!(
            err <= 1e-8 * scale,
            "faer and envelope differ by {err} at N = {n}"
        );
        let mut chol = CscCholesky::factor(&full).unwrap();
        g.bench_with_input(BenchmarkId::new("nalgebra_sparse", n), &n, |b, _| {
            b.iter(|| chol.refactor(black_box(full.values())).unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // plots would need system fonts; the numbers land in target/criterion/*/new/estimates.json
    config = Criterion::default().without_plots();
    targets = iteration, backends
}
criterion_main!(benches);
