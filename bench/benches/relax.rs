//! Relaxation and stability: the reference problems of docs/benchmarks.md, methods side by side.

use criterion::{Criterion, criterion_group, criterion_main};
use epiflex::continuation::{relax, threshold_by_relaxation};
use epiflex::minimize::{Method, Settings, Silent};
use epiflex::stability::{optimum, optimum_scan, threshold};
use epiflex::{Model, Params, Tissue};
use std::hint::black_box;

/// N = 20, Gamma = 4, 0.5 % above the exact threshold, from a 0.05 fundamental-mode start.
fn reference_problem() -> (Model, Tissue) {
    let base = Params::new(20);
    let eps_c = threshold(&base, 1, None).unwrap().eps_c;
    let p = base.with_strain(1.005 * eps_c);
    let model = Model::new(&p).unwrap();
    let start = Tissue::flat(&p).unwrap().with_mode(0.05);
    (model, start)
}

fn relax_methods(c: &mut Criterion) {
    let (model, start) = reference_problem();
    let mut g = c.benchmark_group("relax_n20_0.5pct_above");
    g.sample_size(10);
    for (name, method, tol) in [
        ("newton_tol1e-10", Method::Newton, 1e-10),
        ("fire_tol1e-10", Method::Fire, 1e-10),
        // gradient descent (the paper's) takes tens of seconds a run here: it is
        // timed once, beside these, by examples/bench_report.rs
    ] {
        let s = Settings {
            tol,
            step_tol: if method == Method::Newton { 1e-6 } else { 1e-3 },
            max_iter: method.default_max_iter(),
        };
        g.bench_function(name, |b| {
            b.iter(|| relax(&model, black_box(&start), method, &s, &mut Silent).unwrap())
        });
    }
    g.finish();
}

/// The Newton iteration grid, bare tissue: N x (multiple of eps_c), Newton from
/// the default start (docs/benchmarks.md has the whole grid's iterations, from
/// `cargo run --release -p epiflex-bench --bin bench_report`).
fn grid(c: &mut Criterion) {
    let mut g = c.benchmark_group("grid");
    g.sample_size(10)
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2));
    for n in [20usize, 100, 400, 1000] {
        let base = Params::new(n);
        let eps_c = threshold(&base, 1, None).unwrap().eps_c;
        for f in [1.01, 1.05, 2.0, 10.0] {
            let p = base.with_strain(f * eps_c);
            let model = Model::new(&p).unwrap();
            let start = Tissue::flat(&p).unwrap().with_mode(0.05);
            let s = Settings::default();
            g.bench_function(format!("n{n}_x{f}"), |b| {
                b.iter(|| {
                    relax(&model, black_box(&start), Method::Newton, &s, &mut Silent).unwrap()
                })
            });
        }
    }
    g.finish();
}

fn stability(c: &mut Criterion) {
    let mut g = c.benchmark_group("stability");
    g.sample_size(20);
    let p = Params::new(40);
    g.bench_function("threshold_bloch_n40", |b| {
        b.iter(|| threshold(black_box(&p), 1, None).unwrap())
    });
    // the `threshold` command's computation and JSON text: what one Python call
    // `epiflex.threshold` runs in Rust (scripts/bench-python.sh times it beside)
    g.bench_function("threshold_task_json_n40", |b| {
        let o = epiflex::commands::ThresholdOptions::default();
        b.iter(|| {
            serde_json::to_value(epiflex::commands::threshold(black_box(&p), &o).unwrap())
                .unwrap()
                .to_string()
        })
    });
    g.bench_function("threshold_relax_protocol_n40", |b| {
        b.iter(|| threshold_by_relaxation(black_box(&p), None).unwrap())
    });
    let k = Params {
        stroma_modulus: 0.05,
        ..Params::new(20)
    };
    // N_opt over 100 N: by bracketing (the default) and by the full scan
    g.bench_function("optimum_bracket_100_n", |b| {
        b.iter(|| optimum(black_box(&k), Some((10, 109))).unwrap())
    });
    g.bench_function("optimum_scan_100_n", |b| {
        b.iter(|| optimum_scan(black_box(&k), Some((10, 109))).unwrap())
    });
    g.finish();
}

/// The post-buckling branch from the threshold to 10 eps_c (cost per point: the
/// mean over the number of points, printed).
fn branches(c: &mut Criterion) {
    use epiflex::branch::{BranchSettings, branch};
    let mut g = c.benchmark_group("branch");
    g.sample_size(10);
    for n in [20usize, 100, 400] {
        let p = Params::new(n);
        let ec = threshold(&p, 1, None).unwrap().eps_c;
        let s = BranchSettings::new(10.0 * ec);
        let points = branch(&p, &s, &mut |_| {}).unwrap().points.len();
        println!("branch/n{n}: {points} points");
        g.bench_function(format!("n{n}_to_10x"), |b| {
            b.iter(|| branch(black_box(&p), &s, &mut |_| {}).unwrap())
        });
    }
    g.finish();
}

/// Periodic wrinkles on a half-space (K = 0.01) at 1.002 eps_c of N_opt = 47,
/// relaxed to a certified minimum by Newton-CG, boxes of 10, 21 and 50
/// wrinkles (the long boxes of docs/benchmarks.md are minutes:
/// scripts/halfspace.sh). EPIFLEX_PRECONDITIONER=sparse: the same with the
/// sparse factor's Winkler stand-in instead of the stroma's layers.
fn half_space(c: &mut Criterion) {
    use epiflex::params::Stroma;
    use epiflex::relax::relax_directly;
    let mut g = c.benchmark_group("half_space");
    g.sample_size(10);
    let one = Params {
        stroma_modulus: 0.01,
        stroma: Stroma::HalfSpace,
        ..Params::new(47)
    };
    let ec = threshold(&one, 1, None).unwrap().eps_c;
    for m in [10usize, 21, 50] {
        let p = Params {
            n_cells: 47 * m,
            ..one
        }
        .with_strain(1.002 * ec);
        let model = Model::new(&p).unwrap();
        let start = Tissue::flat(&p).unwrap().with_harmonic(0.25, m);
        let run = |model: &Model| {
            relax_directly(
                model,
                &start,
                Method::Newton,
                &Settings::default(),
                &mut Silent,
            )
            .unwrap()
        };
        // a result is certified (an uncertified relaxation is an error)
        assert!(run(&model).min_eigenvalue > 0.0);
        g.bench_function(format!("relax_{}_cells_{m}_wrinkles", 47 * m), |b| {
            b.iter(|| run(black_box(&model)))
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // plots would need system fonts; the numbers land in target/criterion/*/new/estimates.json
    config = Criterion::default().without_plots();
    targets = relax_methods, grid, stability, branches, half_space
}
criterion_main!(benches);
