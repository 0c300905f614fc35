//! `epiflex sweep` and `merge` as a user runs them: a run killed with SIGKILL and
//! resumed, shards merged, thread counts, and errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_epiflex"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run epiflex")
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// 60 thresholds by the paper's relaxation protocol (tens of ms each).
const SLOW: &str = "task = \"threshold\"\n[params]\nn_cells = 30\n[sweep]\n\
    delta = { linspace = [0.0, 1.0, 6] }\nbm_rigidity = { linspace = [0.0, 0.9, 10] }\n\
    [options]\nmethod = \"relax\"\n";

fn config(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("grid.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn data_lines(p: &Path) -> usize {
    std::fs::read_to_string(p)
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

#[test]
fn a_sweep_killed_part_way_and_resumed_equals_an_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path(), SLOW);
    let full = dir.path().join("full.csv");
    ok(&run(&[
        "sweep",
        s(&cfg),
        "--out",
        s(&full),
        "--threads",
        "2",
    ]));
    assert_eq!(data_lines(&full), 60);

    let cut = dir.path().join("cut.csv");
    let mut child = bin()
        .args(["sweep", s(&cfg), "--out", s(&cut), "--threads", "2"])
        .stderr(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while data_lines(&cut) < 8 && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let kept = data_lines(&cut);
    assert!(
        (8..60).contains(&kept),
        "killed part-way: {kept} rows of 60"
    );
    let o = run(&["sweep", s(&cfg), "--out", s(&cut), "--resume"]);
    ok(&o);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("already there"), "{said}");
    // same rows, sorted by point, none twice, none lost
    assert_eq!(
        std::fs::read_to_string(&cut).unwrap(),
        std::fs::read_to_string(&full).unwrap()
    );
    // resuming a complete file runs nothing and changes nothing
    ok(&run(&["sweep", s(&cfg), "--out", s(&cut), "--resume"]));
    assert_eq!(
        std::fs::read_to_string(&cut).unwrap(),
        std::fs::read_to_string(&full).unwrap()
    );
}

const FAST: &str = "task = \"optimum\"\n[params]\ngamma = 4.0\n[sweep]\n\
    delta = [0.0, 0.5, 1.0, 5.0]\nstroma_modulus = { logspace = [1e-3, 1e-1, 4] }\n\
    bm_rigidity = [0.0, 0.1]\n";

#[test]
fn shards_merged_equal_the_unsharded_run_whatever_the_threads() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path(), FAST);
    let one = dir.path().join("one.csv");
    let two = dir.path().join("two.csv");
    ok(&run(&[
        "sweep",
        s(&cfg),
        "--out",
        s(&one),
        "--threads",
        "1",
    ]));
    ok(&run(&[
        "sweep",
        s(&cfg),
        "--out",
        s(&two),
        "--threads",
        "2",
    ]));
    let whole = std::fs::read_to_string(&one).unwrap();
    assert_eq!(whole, std::fs::read_to_string(&two).unwrap());
    assert_eq!(data_lines(&one), 32);
    // Delta = 5 > Gamma: recorded as failed, with the parameter's message
    assert_eq!(whole.matches(",failed,").count(), 8);
    assert!(whole.contains("parameter delta = 5 is out of range"));

    let mut shards = Vec::new();
    for i in 1..=3 {
        let f = dir.path().join(format!("shard{i}.csv"));
        let shard = format!("{i}/3");
        ok(&run(&["sweep", s(&cfg), "--out", s(&f), "--shard", &shard]));
        shards.push(f);
    }
    let merged = dir.path().join("merged.csv");
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(|p| s(p)));
    args.extend(["-o", s(&merged)]);
    ok(&run(&args));
    assert_eq!(std::fs::read_to_string(&merged).unwrap(), whole);
    // the sidecar
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(one.with_extension("json")).unwrap())
            .unwrap();
    assert_eq!(side["config"], FAST);
    assert!(side["wall_seconds"].as_f64().unwrap() > 0.0);
    assert!(side["epiflex_version"].is_string());
}

#[test]
fn bad_configs_and_files_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(
        dir.path(),
        "task = \"optimum\"\n[sweep]\nbm_rigdity = [0.0]\n",
    );
    let o = run(&["sweep", s(&cfg), "--out", s(&dir.path().join("x.csv"))]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("grid.toml:3:1") && e.contains("'bm_rigdity'"),
        "{e}"
    );

    // an existing output without --resume, and a resume into another sweep's file
    let cfg = config(dir.path(), FAST);
    let out = dir.path().join("y.csv");
    ok(&run(&[
        "sweep",
        s(&cfg),
        "--out",
        s(&out),
        "--shard",
        "1/8",
    ]));
    let o = run(&["sweep", s(&cfg), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    let other = config(dir.path(), "task = \"theory\"\n[sweep]\ndelta = [0.0]\n");
    let o = run(&["sweep", s(&other), "--out", s(&out), "--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different sweep"));

    // merging files of different sweeps, or a file that is not a sweep's
    let t = dir.path().join("t.csv");
    ok(&run(&["sweep", s(&other), "--out", s(&t)]));
    let o = run(&["merge", s(&out), s(&t), "-o", s(&dir.path().join("m.csv"))]);
    assert_eq!(o.status.code(), Some(2));
    let junk = dir.path().join("junk.csv");
    std::fs::write(&junk, "a,b\n1,2\n").unwrap();
    let o = run(&["merge", s(&junk), "-o", s(&dir.path().join("m.csv"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a sweep CSV"));
    let o = run(&[
        "sweep",
        s(&cfg),
        "--out",
        s(&out),
        "--resume",
        "--shard",
        "9/8",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard"));
}

#[test]
fn plot_draws_a_phase_diagram_lines_and_points_and_refuses_what_it_cannot_draw() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(
        dir.path(),
        "task = \"optimum\"\n[sweep]\nbm_rigidity = [0.0, 0.25, 0.5]\ndelta = { linspace = [0.0, 3.0, 7] }\n",
    );
    let csv = dir.path().join("g.csv");
    ok(&run(&["sweep", s(&cfg), "--out", s(&csv)]));
    let stem = dir.path().join("phase");
    let png = stem.with_extension("png");
    ok(&run(&[
        "plot",
        s(&csv),
        "--x",
        "delta",
        "--y",
        "bm_rigidity",
        "--color",
        "regime",
        "--kind",
        "phase",
        "--theory",
        "delta-c",
        "--out",
        s(&png),
    ]));
    let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
    roxmltree::Document::parse(&svg).unwrap();
    assert_eq!(
        svg.matches("class=\"region\"").count(),
        21,
        "one cell per point"
    );
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    for args in [
        [
            "--x",
            "delta",
            "--y",
            "n_opt",
            "--color",
            "bm_rigidity",
            "--kind",
            "line",
        ],
        [
            "--x", "delta", "--y", "q0", "--color", "tau", "--kind", "scatter",
        ],
    ] {
        let out = dir.path().join("p.png");
        let mut a = vec!["plot", s(&csv), "--out", s(&out)];
        a.extend(args);
        ok(&run(&a));
    }
    // an unknown column names the columns; a category on an axis; a theory off its axes
    for (args, says) in [
        (vec!["--x", "delt", "--y", "q0"], "a column of the file"),
        (vec!["--x", "delta", "--y", "regime"], "numeric column"),
        (
            vec!["--x", "delta", "--y", "q0", "--theory", "delta-c"],
            "axes delta and bm_rigidity",
        ),
    ] {
        let mut a = vec!["plot", s(&csv)];
        a.extend(args);
        let o = run(&a);
        assert_eq!(o.status.code(), Some(2));
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(says),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn a_panel_s_model_points_are_its_shipped_sweep() {
    // Fig 2E's model points (reproduce) and `epiflex sweep figures/2e.toml`: the
    // same grid through the same engine, the same numbers (to the panel CSV's
    // 13 digits)
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    ok(&run(&["reproduce", "--only", "2e", "--out", s(&out)]));
    let csv = dir.path().join("2e.csv");
    let cfg = crate::repo().join("figures/2e.toml");
    ok(&run(&["sweep", s(&cfg), "--out", s(&csv)]));
    let panel = std::fs::read_to_string(out.join("2e.csv")).unwrap();
    let model: Vec<(f64, f64)> = panel
        .lines()
        .filter(|l| l.starts_with("vertex model,model,"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[2].parse().unwrap(), f[3].parse().unwrap())
        })
        .collect();
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let h = r.headers().unwrap().clone();
    let (ik, iq) = (
        h.iter().position(|c| c == "stroma_modulus").unwrap(),
        h.iter().position(|c| c == "q0_continuous").unwrap(),
    );
    let rows: Vec<(f64, f64)> = r
        .records()
        .map(|x| {
            let x = x.unwrap();
            (x[ik].parse().unwrap(), x[iq].parse().unwrap())
        })
        .collect();
    assert_eq!(model.len(), 7);
    assert_eq!(rows.len(), 7);
    for ((k, q), (k2, q2)) in model.iter().zip(&rows) {
        assert!(
            (k / k2 - 1.0).abs() < 1e-12 && (q / q2 - 1.0).abs() < 1e-12,
            "{k} {q} vs {k2} {q2}"
        );
    }
}

#[test]
fn table_1_s_exponents_are_the_fits_of_its_shipped_sweeps() {
    // q0 ~ K^x on a stroma: the fit `epiflex sweep figures/table1_stroma_k.toml`
    // prints equals the exponent Table 1 reports, and both approach 1/3
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    ok(&run(&["reproduce", "--only", "table1", "--out", s(&out)]));
    let table = std::fs::read_to_string(out.join("table1.csv")).unwrap();
    let row = table
        .lines()
        .find(|l| l.starts_with("wavenumber q0,K,"))
        .unwrap();
    let exponent: f64 = row.split(',').nth(3).unwrap().parse().unwrap();
    let cfg = crate::repo().join("figures/table1_stroma_k.toml");
    let csv = dir.path().join("k.csv");
    let o = run(&["sweep", s(&cfg), "--out", s(&csv)]);
    ok(&o);
    let said = String::from_utf8_lossy(&o.stdout);
    let line = said
        .lines()
        .find(|l| l.contains("q0_continuous vs stroma_modulus at 100:"))
        .unwrap();
    let slope: f64 = line
        .split("slope ")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (slope - exponent).abs() < 5e-5,
        "{slope} vs {exponent} (4 digits)"
    );
    assert!((slope - 1.0 / 3.0).abs() < 0.01, "{slope}");
}
