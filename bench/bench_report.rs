//! Reads criterion's estimates (target/criterion/**/new/estimates.json) and prints
//! the tables docs/benchmarks.md reports, with ratios; runs the Newton iteration grid
//! (N x multiples of eps_c) once (iterations, certificate) and times the `epiflex` process against
//! `epiflex --version`, interleaved.
//!
//!     bash scripts/bench.sh

use epiflex::Params;
use epiflex::continuation::relax_from_flat;
use epiflex::minimize::Settings;
use epiflex::stability::threshold;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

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

fn energy_tables() {
    println!("\n| benchmark | mean | per cell |\n|---|---|---|");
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
}

fn linalg_tables() {
    println!(
        "\n| one Newton iteration | N = 1e3 | N = 1e4 | N = 1e5 | per cell 1e5 / 1e3 |\n|---|---|---|---|---|"
    );
    for part in ["symbolic", "hessian", "factor", "solve", "all"] {
        let t: Vec<Option<f64>> = [1000, 10000, 100000]
            .iter()
            .map(|n| mean_ns(&format!("iteration/{part}/{n}")))
            .collect();
        let cells: Vec<String> = t
            .iter()
            .zip([1e3, 1e4, 1e5])
            .map(|(x, n)| {
                x.map_or("-".into(), |x| {
                    format!("{} ({} a cell)", fmt(x), fmt(x / n))
                })
            })
            .collect();
        let ratio = match (t[0], t[2]) {
            (Some(a), Some(b)) => format!("{:.2}", (b / 1e5) / (a / 1e3)),
            _ => "-".into(),
        };
        println!(
            "| {part} | {} | {} | {} | {ratio} |",
            cells[0], cells[1], cells[2]
        );
    }
    println!(
        "\n| Cholesky, numerical (N) | envelope (epiflex) | faer | nalgebra-sparse |\n|---|---|---|---|"
    );
    for n in [20, 100, 1000, 10000, 100000] {
        let e = mean_ns(&format!("cholesky/envelope/{n}"));
        let row: Vec<String> = ["envelope", "faer", "nalgebra_sparse"]
            .iter()
            .map(|b| match (mean_ns(&format!("cholesky/{b}/{n}")), e) {
                (Some(t), Some(e)) if *b != "envelope" => format!("{} ({:.1} x)", fmt(t), t / e),
                (Some(t), _) => fmt(t),
                _ => "-".into(),
            })
            .collect();
        println!("| {n} | {} | {} | {} |", row[0], row[1], row[2]);
    }
}

fn relax_tables() {
    println!("\n| relaxation, N = 20 at 1.005 eps_c | mean | ratio |\n|---|---|---|");
    let newton = mean_ns("relax_n20_0.5pct_above/newton_tol1e-10");
    for id in [
        "relax_n20_0.5pct_above/newton_tol1e-10",
        "relax_n20_0.5pct_above/fire_tol1e-10",
    ] {
        if let (Some(t), Some(nt)) = (mean_ns(id), newton) {
            println!("| {id} | {} | {:.1} x newton |", fmt(t), t / nt);
        }
    }
    println!(
        "\n| criterion, bare tissue (N, eps / eps_c) | 1.01 | 1.05 | 2 | 10 |\n|---|---|---|---|---|"
    );
    for n in [20, 100, 400, 1000] {
        let row: Vec<String> = ["1.01", "1.05", "2", "10"]
            .iter()
            .map(|f| mean_ns(&format!("grid/n{n}_x{f}")).map_or("-".into(), fmt))
            .collect();
        println!("| N = {n} | {} |", row.join(" | "));
    }
    let bloch = mean_ns("stability/threshold_bloch_n40");
    println!("\n| stability | mean | ratio |\n|---|---|---|");
    for id in [
        "stability/threshold_bloch_n40",
        "stability/threshold_relax_protocol_n40",
        "stability/optimum_bracket_100_n",
        "stability/optimum_scan_100_n",
    ] {
        if let (Some(t), Some(b)) = (mean_ns(id), bloch) {
            println!("| {id} | {} | {:.0} x bloch threshold |", fmt(t), t / b);
        }
    }
}

/// The Newton grid (N x multiples of eps_c): iterations (over the continuation), certificate and time of
/// one run each.
fn grid() {
    println!(
        "\n| case | N | iterations at 1.01 / 1.05 / 2 / 10 eps_c | continuation steps | all certified | time of the four |\n|---|---|---|---|---|---|"
    );
    let cases = [
        ("bare", 0.0, 0.0, 0.0, None),
        ("Delta = 0.5", 0.5, 0.0, 0.0, None),
        ("Delta = 1.6 (wrinkling N)", 1.6, 0.0, 0.0, Some(23)),
        ("B = 0.1", 0.0, 0.1, 0.0, None),
        ("K = 0.01 (N_opt)", 0.0, 0.0, 0.01, Some(47)),
    ];
    let mut worst = 0;
    for (name, delta, b, k, fixed) in cases {
        let sizes: Vec<usize> = match fixed {
            Some(n) => vec![n],
            None => vec![20, 100, 400, 1000],
        };
        for n in sizes {
            let base = Params {
                delta,
                bm_rigidity: b,
                stroma_modulus: k,
                ..Params::new(n)
            };
            let ec = threshold(&base, 1, None).unwrap().eps_c;
            let (mut its, mut steps, mut ok) = (Vec::new(), Vec::new(), true);
            let t0 = Instant::now();
            for f in [1.01, 1.05, 2.0, 10.0] {
                let p = base.with_strain(ec + (f - 1.0) * ec.abs());
                match relax_from_flat(&p, &Settings::default()) {
                    Ok(r) => {
                        worst = worst.max(r.iterations);
                        its.push(r.iterations.to_string());
                        steps.push(r.continuation.len().to_string());
                        // a result is certified (an uncertified relaxation is an error)
                        ok &= r.min_eigenvalue > 0.0;
                    }
                    Err(e) => {
                        its.push(format!("error: {e}"));
                        ok = false;
                    }
                }
            }
            println!(
                "| {name} | {n} | {} | {} | {} | {} |",
                its.join(" / "),
                steps.join(" / "),
                if ok { "yes" } else { "no" },
                fmt(t0.elapsed().as_nanos() as f64)
            );
        }
    }
    println!("\nmost iterations: {worst}");
}

/// Median wall time of a command over `reps` runs, interleaved with the others.
fn processes() {
    let exe = Path::new("target/release/epiflex");
    if !exe.exists() {
        println!("\n(target/release/epiflex not built: no process timing)");
        return;
    }
    let base = Params::new(20);
    let strain = (1.005 * threshold(&base, 1, None).unwrap().eps_c).to_string();
    let runs: [(&str, Vec<&str>); 2] = [
        ("epiflex --version", vec!["--version"]),
        (
            "epiflex relax --n-cells 20 --strain (1.005 eps_c)",
            vec!["relax", "--n-cells", "20", "--strain", &strain],
        ),
    ];
    let reps = 200;
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); runs.len()];
    for _ in 0..reps {
        for (k, (_, args)) in runs.iter().enumerate() {
            let t0 = Instant::now();
            let out = Command::new(exe).args(args).output().expect("run epiflex");
            times[k].push(t0.elapsed().as_secs_f64() * 1e3);
            assert!(out.status.success());
        }
    }
    println!("\n| process (median of {reps}, interleaved) | wall time | ratio |\n|---|---|---|");
    let med: Vec<f64> = times
        .iter_mut()
        .map(|t| {
            t.sort_by(f64::total_cmp);
            t[t.len() / 2]
        })
        .collect();
    for (k, (name, _)) in runs.iter().enumerate() {
        println!("| {name} | {:.2} ms | {:.2} |", med[k], med[k] / med[0]);
    }
}

/// The three minimisers on the reference problem, one run each: iterations, time,
/// and whether the exit is certified (gradient descent takes tens of seconds, too
/// long for criterion's ten samples).
fn methods() {
    use epiflex::continuation::relax;
    use epiflex::minimize::{Method, Silent};
    use epiflex::relax::START_AMPLITUDE;
    use epiflex::{Model, Tissue};
    println!(
        "\n| one run, N = 20 at 1.005 eps_c | tol | iterations | time | certified |\n|---|---|---|---|---|"
    );
    let base = Params::new(20);
    let p = base.with_strain(1.005 * threshold(&base, 1, None).unwrap().eps_c);
    let model = Model::new(&p).unwrap();
    let start = Tissue::flat(&p).unwrap().with_mode(START_AMPLITUDE);
    for (method, tol, step_tol) in [
        (Method::Newton, 1e-10, 1e-6),
        (Method::Fire, 1e-10, 1e-3),
        (Method::Gd, 1e-6, 1e-3),
    ] {
        let s = Settings {
            tol,
            step_tol,
            max_iter: method.default_max_iter(),
        };
        let t0 = Instant::now();
        let r = relax(&model, &start, method, &s, &mut Silent);
        let dt = t0.elapsed().as_secs_f64() * 1e9;
        let (its, cert) = match &r {
            Ok(r) => (r.iterations.to_string(), "yes".to_string()),
            Err(epiflex::Error::NotCertified {
                iterations, reason, ..
            }) => (iterations.to_string(), format!("no: {reason}")),
            Err(e) => ("-".into(), format!("error: {e}")),
        };
        println!(
            "| {} | {tol:e} | {its} | {} | {cert} |",
            method.as_str(),
            fmt(dt)
        );
    }
}

/// The branch's cost per point (criterion mean over the points of one branch).
fn branch_table() {
    use epiflex::branch::{BranchSettings, branch};
    println!(
        "\n| branch to 10 eps_c | points | mean | per point | per point and cell |\n|---|---|---|---|---|"
    );
    for n in [20usize, 100, 400] {
        let p = Params::new(n);
        let ec = threshold(&p, 1, None).unwrap().eps_c;
        let pts = branch(&p, &BranchSettings::new(10.0 * ec), &mut |_| {})
            .unwrap()
            .points
            .len();
        if let Some(t) = mean_ns(&format!("branch/n{n}_to_10x")) {
            let per = t / pts as f64;
            println!(
                "| N = {n} | {pts} | {} | {} | {} |",
                fmt(t),
                fmt(per),
                fmt(per / n as f64)
            );
        }
    }
}

/// Certified relaxations of periodic wrinkles on a half-space, side by side.
fn half_space_table() {
    println!("\n| half-space, 1.002 eps_c | mean | ratio |\n|---|---|---|");
    let base = mean_ns("half_space/relax_470_cells_10_wrinkles");
    for (cells, m) in [(470, 10), (987, 21), (2350, 50)] {
        if let (Some(t), Some(b)) = (
            mean_ns(&format!("half_space/relax_{cells}_cells_{m}_wrinkles")),
            base,
        ) {
            println!(
                "| {cells} cells, {m} wrinkles | {} | {:.1} x |",
                fmt(t),
                t / b
            );
        }
    }
}

/// Sweep throughput (criterion's elements per second).
fn sweep_table() {
    println!("\n| sweep, 2 cores | points | mean | points per second |\n|---|---|---|---|");
    for (id, n) in [
        ("sweep/threshold_n40", 200),
        ("sweep/optimum_k_positive", 200),
        ("sweep/relax_n40", 40),
    ] {
        if let Some(t) = mean_ns(id) {
            println!("| {id} | {n} | {} | {:.0} |", fmt(t), n as f64 / (t * 1e-9));
        }
    }
}

fn main() {
    energy_tables();
    sweep_table();
    branch_table();
    half_space_table();
    linalg_tables();
    relax_tables();
    methods();
    grid();
    processes();
}
