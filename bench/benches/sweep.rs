//! Sweep throughput (points per second, all cores): `epiflex::sweep::run` over
//! grids of `threshold` (N = 40), `optimum` with K > 0, and `relax` at N = 40,
//! the CSV written to a temporary file as a user's sweep writes it.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use epiflex::sweep::{Plan, RunOptions, run};

fn grid(task: &str, params: &str, sweep: &str, options: &str) -> Plan {
    let text =
        format!("task = \"{task}\"\n[params]\n{params}\n[sweep]\n{sweep}\n[options]\n{options}\n");
    Plan::parse(&text, "bench").unwrap()
}

fn throughput(c: &mut Criterion) {
    let cases = [
        (
            "threshold_n40",
            grid(
                "threshold",
                "n_cells = 40",
                "delta = { linspace = [0.0, 1.0, 20] }\nbm_rigidity = { linspace = [0.0, 0.5, 10] }",
                "",
            ),
        ),
        (
            "optimum_k_positive",
            grid(
                "optimum",
                "gamma = 4.0",
                "stroma_modulus = { logspace = [1e-3, 1e-1, 20] }\nbm_rigidity = { linspace = [0.0, 0.5, 10] }",
                "",
            ),
        ),
        (
            "relax_n40",
            grid(
                "relax",
                "n_cells = 40",
                "strain = { linspace = [0.01, 0.05, 10] }\ndelta = { linspace = [0.0, 1.0, 4] }",
                "",
            ),
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    for (name, cfg) in &cases {
        g.throughput(Throughput::Elements(cfg.len() as u64));
        let out = dir.path().join(format!("{name}.csv"));
        g.bench_function(*name, |b| {
            b.iter(|| {
                let _ = std::fs::remove_file(&out);
                let s = run(cfg, &RunOptions::new(&out), &|_, _| {}).unwrap();
                assert_eq!(s.failed, 0);
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = throughput
}
criterion_main!(benches);
