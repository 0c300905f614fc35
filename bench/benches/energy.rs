//! Energy + gradient, Hessian and one Newton iteration, against N.

use criterion::measurement::Measurement;
use criterion::{
    BenchmarkGroup, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main,
};
use epiflex::minimize::{HessianLayout, Method, Settings, Silent};
use epiflex::relax::TissueObjective;
use epiflex::{Model, Params, Tissue};
use std::hint::black_box;

fn state(n: usize) -> (Model, Tissue) {
    state_with(n, 0.0)
}

/// The benchmark's state, its cells of bulk modulus `young` (0: none).
fn state_with(n: usize, young: f64) -> (Model, Tissue) {
    let p = Params {
        delta: 0.3,
        bm_rigidity: 0.1,
        stroma_modulus: 0.05,
        strain: 0.01,
        young_modulus: young,
        ..Params::new(n)
    };
    let model = Model::new(&p).unwrap();
    let t = Tissue::flat(&p)
        .unwrap()
        .with_mode(0.05)
        .with_noise(0.01, 1);
    (model, t)
}

/// The model's cells stretched by 1 % from a noisy flat start (stable: each
/// Newton iteration one gradient, one Hessian, one factorisation, one solve),
/// with the relaxation's settings.
fn stretched(model: &Model) -> (Model, Tissue, Settings) {
    let p = Params {
        strain: -0.01,
        ..*model.params()
    };
    let s = Settings {
        tol: 1e-8,
        max_iter: 50,
        ..Settings::default()
    };
    (
        Model::new(&p).unwrap(),
        Tissue::flat(&p).unwrap().with_noise(1e-3, 2),
        s,
    )
}

/// Newton's iterations from `start`.
fn relax(f: &TissueObjective, start: &Tissue, s: &Settings) -> usize {
    Method::Newton
        .minimizer()
        .minimize(f, f.variables(start), s, &mut Silent)
        .unwrap()
        .iterations
}

/// Benches, in group `g`, the exact Hessian of `t` as Newton assembles it (every
/// local piece by hand-written second derivatives, summed into the
/// factorisation's envelope) and a Newton relaxation of the model's stretched
/// state ([`stretched`]), printing its iterations.
fn hessian_and_relaxation<M: Measurement>(
    g: &mut BenchmarkGroup<M>,
    model: &Model,
    t: &Tissue,
    hessian: BenchmarkId,
    relaxation: BenchmarkId,
    label: &str,
) {
    let f = TissueObjective::pinned_at(model, t);
    let u = f.variables(t);
    let cache = HessianLayout::new(&f, &u).unwrap();
    g.bench_function(hessian, |b| b.iter(|| cache.matrix(&f, black_box(&u))));
    // positive definite: each iteration one gradient, one Hessian, one numerical
    // factorisation (the symbolic one is reused), one solve
    let (stretched, start, s) = stretched(model);
    // the noise has no mirror symmetry: no tie, the translations pinned only
    let f = TissueObjective::new(&stretched, start.box_length).untied();
    println!("{label}: {} iterations", relax(&f, &start, &s));
    g.bench_function(relaxation, |b| b.iter(|| relax(&f, &start, &s)));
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
        hessian_and_relaxation(
            &mut g,
            &model,
            &t,
            BenchmarkId::new("hessian", n),
            BenchmarkId::new("relax_stretched", n),
            &format!("newton_relax_stretched/{n}"),
        );
    }
    g.finish();
}

/// The bulk term's cost, side by side with the same problem without it (E = 10,
/// N = 1000): energy + gradient, the Hessian's assembly and a Newton relaxation.
fn bulk(c: &mut Criterion) {
    let mut g = c.benchmark_group("bulk");
    g.sample_size(30);
    let n = 1000;
    for (name, young) in [("without", 0.0), ("with", 10.0)] {
        let (model, t) = state_with(n, young);
        let mut grad = vec![0.0; t.dofs.len()];
        g.bench_function(format!("energy_gradient_{name}"), |b| {
            b.iter(|| model.energy_gradient(black_box(&t.dofs), t.box_length, &mut grad))
        });
        hessian_and_relaxation(
            &mut g,
            &model,
            &t,
            BenchmarkId::from_parameter(format!("hessian_{name}")),
            BenchmarkId::from_parameter(format!("newton_relax_stretched_{name}")),
            &format!("bulk/newton_relax_stretched_{name}"),
        );
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // plots would need system fonts; the numbers land in target/criterion/*/new/estimates.json
    config = Criterion::default().without_plots();
    targets = energy_gradient, hessian_and_newton_step, bulk
}
criterion_main!(benches);
