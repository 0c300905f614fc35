//! Energy + gradient, Hessian and one Newton iteration, against N.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use epiflex::minimize::{Method, Settings, Silent};
use epiflex::relax::TissueObjective;
use epiflex::{Model, Params, Tissue};
use std::hint::black_box;

fn state(n: usize) -> (Model, Tissue) {
    let p = Params {
        delta: 0.3,
        bm_rigidity: 0.1,
        stroma_modulus: 0.05,
        strain: 0.01,
        ..Params::new(n)
    };
    let model = Model::new(&p).unwrap();
    let t = Tissue::flat(&p)
        .unwrap()
        .with_mode(0.05)
        .with_noise(0.01, 1);
    (model, t)
}

fn energy_gradient(c: &mut Criterion) {
    let mut g = c.benchmark_group("energy_gradient");
    for n in [10usize, 100, 1000, 10000] {
        let (model, t) = state(n);
        let mut grad = vec![0.0; t.dofs.len()];
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| model.energy_gradient(black_box(&t.dofs), t.box_length, &mut grad))
        });
    }
    g.finish();
}

fn hessian_and_newton_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("newton_iteration");
    g.sample_size(20);
    for n in [10usize, 100, 1000, 10000] {
        let (model, t) = state(n);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("hessian", n), &n, |b, _| {
            b.iter(|| model.hessian_sparse(black_box(&t.dofs), t.box_length))
        });
        // one Newton iteration: gradient, Hessian, factorisation, solve, line search
        let f = TissueObjective::new(&model, t.box_length);
        let s = Settings {
            tol: 0.0,
            max_iter: 1,
        };
        g.bench_with_input(BenchmarkId::new("step", n), &n, |b, _| {
            b.iter(|| {
                Method::Newton
                    .minimizer()
                    .minimize(&f, t.dofs.clone(), &s, &mut Silent)
                    .ok()
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // plots would need system fonts; the numbers land in target/criterion/*/new/estimates.json
    config = Criterion::default().without_plots();
    targets = energy_gradient, hessian_and_newton_step
}
criterion_main!(benches);
