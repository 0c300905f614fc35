//! Reads criterion's estimates (target/criterion/**/new/estimates.json) and prints
//! the benchmark table with the ratios BENCHMARKS.md reports.
//!
//!     cargo bench --bench energy --bench relax && cargo run --release --example bench_report

use std::path::Path;

fn mean_ns(id: &str) -> Option<f64> {
    let path = Path::new("target/criterion")
        .join(id)
        .join("new/estimates.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    v["mean"]["point_estimate"].as_f64()
}

fn fmt(ns: f64) -> String {
    if ns >= 1e9 {
        format!("{:.2} s", ns / 1e9)
    } else if ns >= 1e6 {
        format!("{:.2} ms", ns / 1e6)
    } else if ns >= 1e3 {
        format!("{:.2} µs", ns / 1e3)
    } else {
        format!("{ns:.0} ns")
    }
}

fn main() {
    println!("| benchmark | mean | per cell |\n|---|---|---|");
    for n in [10, 100, 1000, 10000] {
        for id in [
            format!("energy_gradient/{n}"),
            format!("newton_iteration/hessian/{n}"),
            format!("newton_iteration/relax_stretched/{n}"),
        ] {
            if let Some(t) = mean_ns(&id) {
                println!("| {id} | {} | {} |", fmt(t), fmt(t / n as f64));
            }
        }
    }
    let newton = mean_ns("relax_n20_0.5pct_above/newton_tol1e-10");
    for id in [
        "relax_n20_0.5pct_above/newton_tol1e-10",
        "relax_n20_0.5pct_above/fire_tol1e-10",
        "relax_n20_0.5pct_above/gd_tol1e-6",
    ] {
        if let (Some(t), Some(nt)) = (mean_ns(id), newton) {
            println!("| {id} | {} | {:.1} x newton |", fmt(t), t / nt);
        }
    }
    let bloch = mean_ns("stability/threshold_bloch_n40");
    for id in [
        "stability/threshold_bloch_n40",
        "stability/threshold_relax_protocol_n40",
        "stability/optimum_scan_100_n",
    ] {
        if let (Some(t), Some(b)) = (mean_ns(id), bloch) {
            println!("| {id} | {} | {:.0} x bloch threshold |", fmt(t), t / b);
        }
    }
}
