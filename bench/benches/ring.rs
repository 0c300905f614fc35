//! Rings beside strips of the same N (docs/benchmarks.md, "Rings"): the
//! threshold over every mode by the Bloch blocks, and a certified Newton
//! relaxation from a noisy start.

use criterion::{Criterion, criterion_group, criterion_main};
use epiflex::energy::RingModel;
use epiflex::minimize::{Method, Settings, Silent};
use epiflex::params::{Apical, RingParams};
use epiflex::relax::{relax_directly, ring::relax_ring};
use epiflex::ring::Ring;
use epiflex::stability::first_unstable_mode;
use epiflex::stability::ring::{RingControl, ring_threshold};
use epiflex::{Model, Params, Tissue};
use std::hint::black_box;
use std::time::Duration;

fn thresholds(c: &mut Criterion) {
    let mut g = c.benchmark_group("ring_vs_strip_threshold");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for n in [30usize, 300] {
        let p = Params::new(n);
        let r = RingParams::new(p, Apical::Inside);
        g.bench_function(format!("ring_pressure/{n}"), |b| {
            b.iter(|| ring_threshold(black_box(&r), RingControl::Pressure).unwrap())
        });
        g.bench_function(format!("strip_all_modes/{n}"), |b| {
            b.iter(|| first_unstable_mode(black_box(&p)).unwrap())
        });
    }
    g.finish();
}

fn relaxations(c: &mut Criterion) {
    let mut g = c.benchmark_group("ring_vs_strip_relax");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let s = Settings::default();
    for n in [30usize, 300, 3000] {
        let p = Params::new(n);
        let r = RingParams::new(p, Apical::Inside);
        let ring_model = RingModel::new(&r).unwrap();
        let ring = Ring::stress_free(&r).unwrap().with_noise(0.03, 1);
        g.bench_function(format!("ring/{n}"), |b| {
            b.iter(|| {
                relax_ring(
                    &ring_model,
                    black_box(&ring),
                    Method::Newton,
                    &s,
                    &mut Silent,
                )
                .unwrap()
            })
        });
        // the strip at zero strain from the same noise: a stable flat minimum
        let model = Model::new(&p).unwrap();
        let strip = Tissue::flat(&p).unwrap().with_noise(0.03, 1);
        g.bench_function(format!("strip/{n}"), |b| {
            b.iter(|| {
                relax_directly(&model, black_box(&strip), Method::Newton, &s, &mut Silent).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, thresholds, relaxations);
criterion_main!(benches);
