//! `epiflex reproduce --quick`: every panel's files exist and parse, the report's
//! deviations are within the tolerances it states, and the output does not
//! depend on the thread count.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

const PANELS: [&str; 19] = [
    "1d",
    "2a",
    "2b",
    "2c",
    "2d",
    "2e",
    "2f",
    "3b",
    "3c",
    "4a",
    "4b",
    "4c",
    "4d",
    "4e",
    "4f",
    "table1",
    "branch_amplitude",
    "branch_load",
    "bifurcation",
];

fn run(out: &Path, threads: &str) {
    let o = Command::new(env!("CARGO_BIN_EXE_epiflex"))
        .args([
            "reproduce",
            "--quick",
            "--threads",
            threads,
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn check_png(path: &Path) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert!(
        info.width >= 600 && info.height >= 200,
        "{}",
        path.display()
    );
}

fn check_svg(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

#[test]
fn quick_reproduce_writes_every_panel_and_a_consistent_report() {
    let out = super::quick_reproduce();
    for id in PANELS {
        let csv = std::fs::read_to_string(out.join(format!("{id}.csv"))).unwrap();
        let mut lines = csv.lines();
        let header = lines.next().unwrap();
        let cols = header.split(',').count();
        let rows: Vec<&str> = lines.collect();
        assert!(rows.len() >= 3, "{id}: {} rows", rows.len());
        for r in &rows {
            assert_eq!(r.split(',').count(), cols, "{id}: {r}");
            assert!(!r.contains("NaN") && !r.contains("inf"), "{id}: {r}");
        }
        if id != "table1" {
            assert!(
                rows.iter().any(|r| r.contains(",model,")),
                "{id}: no model points"
            );
            assert!(
                // 3c shows shapes, bifurcation a quantity no closed form gives
                rows.iter().any(|r| r.contains(",theory,")) || id == "3c" || id == "bifurcation",
                "{id}: no theory curve"
            );
        }
        check_png(&out.join(format!("{id}.png")));
        check_svg(&out.join(format!("{id}.svg")));
    }
    for shapes in ["1d_shapes", "3c_shapes"] {
        check_png(&out.join(format!("{shapes}.png")));
        check_svg(&out.join(format!("{shapes}.svg")));
    }
    assert!(out.join("table1.md").exists());
    // the report: every panel present (the strict per-row checks are in tests/figures.rs)
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for id in PANELS {
        assert!(md.contains(&format!("## {id} ")), "report lacks {id}");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("data:image/png;base64,") && !html.contains("src=\"http"));
    assert!(html.matches("<img").count() >= 18);
}

#[test]
fn output_is_the_same_for_any_thread_count() {
    // one thread against the shared run's two
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    run(&a, "1");
    let (fa, fb) = (files(&a), files(super::quick_reproduce()));
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    for (name, bytes) in &fa {
        assert!(bytes == &fb[name], "{name} differs between 1 and 2 threads");
    }
}

#[test]
fn resume_keeps_finished_panels_and_recomputes_missing_ones() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run_with = |extra: &[&str]| {
        let mut args = vec![
            "reproduce",
            "--quick",
            "--only",
            "2a,4a",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = Command::new(env!("CARGO_BIN_EXE_epiflex"))
            .args(&args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run_with(&[]);
    let marker = "# kept by --resume\n";
    let csv = out.join("2a.csv");
    let mut text = std::fs::read_to_string(&csv).unwrap();
    text.push_str(marker);
    std::fs::write(&csv, &text).unwrap();
    std::fs::remove_file(out.join("4a.png")).unwrap();
    run_with(&["--resume"]);
    assert!(
        std::fs::read_to_string(&csv).unwrap().ends_with(marker),
        "2a was recomputed"
    );
    assert!(
        out.join("4a.png").exists(),
        "4a lost a file and must be recomputed"
    );
    assert!(
        std::fs::read_to_string(out.join("report.md"))
            .unwrap()
            .contains("## 4a ")
    );
    // a later run of other panels keeps these in the one report
    let o = Command::new(env!("CARGO_BIN_EXE_epiflex"))
        .args([
            "reproduce",
            "--quick",
            "--only",
            "4c",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for id in ["2a", "4a", "4c"] {
        assert!(md.contains(&format!("## {id} ")), "report lost {id}");
    }
    run_with(&[]);
    assert!(
        !std::fs::read_to_string(&csv).unwrap().contains(marker),
        "without --resume everything is recomputed"
    );
}

#[test]
fn only_selects_each_panel_once_and_must_name_one() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = |only: &str| {
        Command::new(env!("CARGO_BIN_EXE_epiflex"))
            .args([
                "reproduce",
                "--quick",
                "--only",
                only,
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap()
    };
    for bad in ["", ",", " , "] {
        let o = run(bad);
        assert_eq!(o.status.code(), Some(2), "--only {bad:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--only"));
    }
    let o = run("2a,2a");
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    // 2a has 5 comparisons: counted once
    assert!(
        text.contains("wrote 1 panel ") && text.contains("5 of 5 comparisons"),
        "{text}"
    );
}

#[test]
fn known_disagreements_and_progress_read_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_epiflex"))
        .args([
            "reproduce",
            "--quick",
            "--only",
            "1d,2b",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let stdout = String::from_utf8_lossy(&o.stdout);
    let line = stdout.lines().find(|l| l.contains("1d:")).expect("1d line");
    assert!(
        line.contains("known disagreement with the paper") && line.contains("#note-1d"),
        "{line}"
    );
    assert!(!stdout.contains("EXCEEDS"), "{stdout}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("id=\"note-1d\""));
    // stderr is not a terminal here: one line per finished panel
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        stderr.lines().filter(|l| l.contains("] panel ")).count(),
        2,
        "{stderr}"
    );
}

/// Copies the repository's `figures/` into `to`.
fn copy_figures(to: &Path) {
    let from = crate::repo().join("figures");
    std::fs::create_dir_all(to.join("panels")).unwrap();
    for sub in ["", "panels"] {
        for f in std::fs::read_dir(from.join(sub)).unwrap() {
            let f = f.unwrap().path();
            if f.is_file() {
                std::fs::copy(&f, to.join(sub).join(f.file_name().unwrap())).unwrap();
            }
        }
    }
}

#[test]
fn a_user_changes_a_panel_in_its_files_and_reproduce_draws_it() {
    let dir = tempfile::tempdir().unwrap();
    let figs = dir.path().join("figures");
    copy_figures(&figs);
    // another grid for Fig 4A's sweep, another title, a comparison at B <= 0.5 only
    let sweep = std::fs::read_to_string(figs.join("4a.toml")).unwrap();
    let sweep = sweep.replace("linspace = [0.0, 1.0, 11]", "linspace = [0.0, 0.5, 6]");
    assert!(
        sweep.contains("[0.0, 0.5, 6]"),
        "the shipped 4a grid changed: {sweep}"
    );
    std::fs::write(figs.join("4a.toml"), sweep).unwrap();
    let panel = std::fs::read_to_string(figs.join("panels/4a.toml")).unwrap();
    let panel = panel.replace("title = \"Fig 4A:", "title = \"My 4A:");
    std::fs::write(figs.join("panels/4a.toml"), &panel).unwrap();
    let out = dir.path().join("out");
    let run = |figs: &Path| {
        Command::new(env!("CARGO_BIN_EXE_epiflex"))
            .args(["reproduce", "--only", "4a", "--figures"])
            .arg(figs)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    let o = run(&figs);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("4a.csv")).unwrap();
    let model: Vec<&str> = csv.lines().filter(|l| l.contains(",model,")).collect();
    assert_eq!(model.len(), 6, "{csv}");
    assert!(
        model
            .iter()
            .all(|l| l.split(',').nth(6).unwrap().parse::<f64>().unwrap() <= 0.5)
    );
    let svg = std::fs::read_to_string(out.join("4a.svg")).unwrap();
    assert!(svg.contains("My 4A:"));
    // a broken panel file is a config error naming the file, line and key (exit 2)
    std::fs::write(
        figs.join("panels/4a.toml"),
        panel.replace("theory = \"tau_b\"", "theory = \"tau_x\""),
    )
    .unwrap();
    let o = run(&figs);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("panels/4a.toml:") && err.contains("key 'theory'") && err.contains("tau_x"),
        "{err}"
    );
    // a panel file is not a sweep, and the error says what runs it
    let o = Command::new(env!("CARGO_BIN_EXE_epiflex"))
        .arg("sweep")
        .arg(figs.join("panels/2c.toml"))
        .arg("--out")
        .arg(dir.path().join("x.csv"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("this is a panel file"));
    // a folder that is not laid out as figures/ is refused
    let o = run(&dir.path().join("nowhere"));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("figures"));
}

#[test]
fn a_long_box_seed_that_is_not_certified_is_left_out_and_named() {
    // eight wavelengths of the bed's panel: the fold seeded at Delta = 14 slides
    // at a cost below round-off and is not certified; the panel draws the others
    let dir = tempfile::tempdir().unwrap();
    let figs = dir.path().join("figures");
    copy_figures(&figs);
    let panel = std::fs::read_to_string(figs.join("panels/long_bed.toml")).unwrap();
    let changed = panel.replace("wavelengths = 10", "wavelengths = 8");
    assert_ne!(changed, panel, "the shipped long_bed panel changed");
    std::fs::write(figs.join("panels/long_bed.toml"), changed).unwrap();
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_epiflex"))
        .args(["reproduce", "--only", "long_bed", "--figures"])
        .arg(&figs)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("Left out: the seeds of Delta = 14 (their relaxations not certified)"),
        "{report}"
    );
    let csv = std::fs::read_to_string(out.join("long_bed.csv")).unwrap();
    let folds = csv.lines().filter(|l| l.starts_with("seeded fold")).count();
    assert_eq!(folds, 4, "{csv}");
}

#[test]
fn reproduce_help_names_every_panel() {
    let o = Command::new(env!("CARGO_BIN_EXE_epiflex"))
        .args(["reproduce", "--help"])
        .output()
        .unwrap();
    assert!(o.status.success());
    // clap wraps the help text: compare with the line breaks and indents out
    let help: String = String::from_utf8_lossy(&o.stdout)
        .split_whitespace()
        .collect();
    for id in epiflex::figures::PANELS {
        assert!(
            help.contains(&format!("{id},"))
                || help.contains(&format!("{id};"))
                || help.contains(&format!("{id}and")),
            "{id} not in --help"
        );
    }
}

#[test]
fn a_tau_zero_within_its_error_is_drawn_and_written_as_no_phase() {
    // B = 0 in 4a and 4c: tau is round-off (1e-14), neither phase
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_epiflex"))
        .args(["reproduce", "--quick", "--only", "4a,4c", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for id in ["4a", "4c"] {
        let csv = std::fs::read_to_string(out.join(format!("{id}.csv"))).unwrap();
        let at_zero: Vec<&str> = csv
            .lines()
            .filter(|l| l.contains(",model,0.000000000000e0,"))
            .collect();
        assert_eq!(at_zero.len(), 1, "{id}: {at_zero:?}");
        assert!(
            at_zero[0].starts_with("vertex model: tau = 0 within its error (no phase),model,0.000000000000e0,0.000000000000e0,"),
            "{id}: {}",
            at_zero[0]
        );
        let svg = std::fs::read_to_string(out.join(format!("{id}.svg"))).unwrap();
        // the no-phase grey (render::NO_PHASE) marks it, and the legend names it
        assert!(svg.contains("tau = 0 within its error (no phase)"), "{id}");
        assert!(
            svg.contains("rgb(185,185,185)") || svg.contains("#b9b9b9"),
            "{id}"
        );
    }
}
