//! CLI integration tests: outputs, exit codes and error messages.

use std::path::Path;
use std::process::{Command, Output};

fn epiflex(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_epiflex"))
        .args(args)
        .output()
        .expect("run epiflex")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "failed: {}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("stdout is JSON")
}

/// Checks a PNG decodes and an SVG is well-formed XML.
pub fn check_pictures(stem: &Path) {
    let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
    roxmltree::Document::parse(&svg).expect("SVG is well-formed XML");
    let file = std::fs::File::open(stem.with_extension("png")).unwrap();
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert!(info.width > 100 && info.height > 100);
}

#[test]
fn relax_prints_the_summary_and_writes_state_and_pictures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = epiflex(&[
        "relax",
        "--n-cells",
        "16",
        "--strain",
        "0.02",
        "--delta",
        "0.4",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    let v = json(&o);
    for key in [
        "energy",
        "flat_energy",
        "amplitude",
        "tau",
        "phase",
        "max_force",
        "iterations",
        "method",
        "newton_step",
        "noise_step",
        "min_eigenvalue",
        "lowest_eigenvalues",
        "sliding_stiffness",
        "amplitude_error",
        "energy_error",
        "continuation",
        "triangular_cells",
        "collapsed_edges",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    // the certificate: force and Newton step within the tolerances, a minimum
    assert!(v["max_force"].as_f64().unwrap() <= 1e-10);
    assert!(v["newton_step"].as_f64().unwrap() <= 1e-6);
    assert!(v["min_eigenvalue"].as_f64().unwrap() > 0.0);
    assert!(v["min_eigenvalue"].as_f64().unwrap() > 0.0);
    assert!(v["amplitude_error"].as_f64().unwrap() < 1e-6);
    assert_eq!(v["method"], "newton");
    assert_eq!(v["phase"], "anti");
    assert!(v["max_force"].as_f64().unwrap() < 1e-10);
    assert!(v["energy"].as_f64().unwrap() < v["flat_energy"].as_f64().unwrap());
    check_pictures(&out.join("tissue"));

    // the written state relaxes nowhere and its energy matches
    let state = out.join("state.json");
    let e = json(&epiflex(&[
        "energy",
        "--state",
        state.to_str().unwrap(),
        "--json",
    ]));
    assert!((e["energy"].as_f64().unwrap() - v["energy"].as_f64().unwrap()).abs() < 1e-10);
    let basal = e["gradient"]["basal"].as_array().unwrap();
    assert_eq!(basal.len(), 16);
    for key in ["area", "apical", "basal", "lateral", "bending", "stroma"] {
        assert!(e["terms"][key].is_number(), "{key}");
    }
    let again = json(&epiflex(&[
        "relax",
        "--from-state",
        state.to_str().unwrap(),
        "--json",
    ]));
    assert!(again["iterations"].as_u64().unwrap() <= 1);
}

#[test]
fn each_invalid_parameter_exits_2_and_names_it() {
    let cases: &[(&[&str], &str)] = &[
        (&["--gamma", "0"], "gamma"),
        (&["--gamma", "-2"], "gamma"),
        (&["--delta", "4"], "delta"),
        (&["--gamma", "2", "--delta", "-2.5"], "delta"),
        (&["--bm-rigidity", "-0.1"], "bm_rigidity"),
        (&["--stroma-modulus", "-1"], "stroma_modulus"),
        (&["--area-modulus", "0"], "area_modulus"),
        (&["--cell-area", "-1"], "cell_area"),
        (&["--n-cells", "2"], "n_cells"),
        (&["--strain", "1"], "strain"),
        (&["--strain", "-1.5"], "strain"),
        (&["--gamma", "nan"], "gamma"),
        (&["--young-modulus", "-1"], "young_modulus"),
        (&["--young-modulus", "1e7"], "young_modulus"),
        (
            &["--young-modulus", "1", "--poisson-ratio", "0.5"],
            "poisson_ratio",
        ),
        (
            &["--young-modulus", "1", "--poisson-ratio", "-1"],
            "poisson_ratio",
        ),
        (
            &["--young-modulus", "1", "--geometry", "ring"],
            "young_modulus",
        ),
    ];
    for (args, name) in cases {
        let mut all = vec!["relax"];
        all.extend_from_slice(args);
        let o = epiflex(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let msg = stderr(&o);
        assert!(
            msg.contains(name) && msg.contains("range"),
            "{args:?}: {msg}"
        );
        assert!(!msg.contains("panicked"), "{msg}");
        assert!(o.stdout.is_empty());
    }
    let o = epiflex(&["relax", "--tol", "-1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--tol"));
}

#[test]
fn each_malformed_state_file_exits_2_with_a_reason() {
    let dir = tempfile::tempdir().unwrap();
    let good = r#"{"params": {"gamma": 4, "delta": 0, "bm_rigidity": 0, "stroma_modulus": 0,
        "area_modulus": 100, "n_cells": 3}, "box_length": 1.5,
        "basal": [[0, 0], [0.5, 0], [1, 0]], "apical": [[0, 2], [0.5, 2], [1, 2]]}"#;
    let path = dir.path().join("good.json");
    std::fs::write(&path, good).unwrap();
    assert!(
        epiflex(&["energy", "--state", path.to_str().unwrap()])
            .status
            .success()
    );
    let cases = [
        (good.replace("\"gamma\": 4, ", ""), "gamma"),
        (
            good.replace("[[0, 0], [0.5, 0], [1, 0]]", "[[0, 0], [0.5, 0]]"),
            "basal",
        ),
        (good.replace("\"n_cells\": 3", "\"n_cells\": 2"), "n_cells"),
        (good.replace("[1, 2]]", "[1, 1e999]]"), "line"),
        (
            good.replace("\"box_length\": 1.5", "\"box_length\": 0"),
            "box_length",
        ),
        (good.replace("\"delta\": 0", "\"delta\": 7"), "delta"),
        (good.replace("[0.5, 2]", "[0.5]"), "line"),
        ("{not json".to_string(), "line"),
    ];
    for (i, (text, what)) in cases.iter().enumerate() {
        let p = dir.path().join(format!("bad{i}.json"));
        std::fs::write(&p, text).unwrap();
        let o = epiflex(&["energy", "--state", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "case {i}: {}", stderr(&o));
        let msg = stderr(&o);
        assert!(msg.contains(what) && msg.contains("bad"), "case {i}: {msg}");
    }
    let o = epiflex(&["energy", "--state", "/nonexistent/state.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/state.json"));
}

#[test]
fn a_relaxation_that_does_not_converge_exits_1_and_says_so() {
    let o = epiflex(&[
        "relax",
        "--n-cells",
        "12",
        "--strain",
        "0.05",
        "--method",
        "gd",
        "--max-iter",
        "10",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let msg = stderr(&o);
    assert!(
        msg.contains("did not converge") && msg.contains("gd"),
        "{msg}"
    );
    assert!(o.stdout.is_empty());
}

#[test]
fn relaxations_that_are_no_result_exit_1_and_say_why() {
    // a step tolerance below the forces' round-off: the soft mode is unresolved
    let o = epiflex(&[
        "relax",
        "--n-cells",
        "20",
        "--strain",
        "0.013",
        "--step-tol",
        "1e-17",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let msg = stderr(&o);
    assert!(
        msg.contains("not certified") && msg.contains("double precision") && msg.contains("+-"),
        "{msg}"
    );
    assert!(o.stdout.is_empty());
    // a fold into self-contact: which edges, at what strain of the continuation
    let o = epiflex(&["relax", "--n-cells", "20", "--strain", "0.6"]);
    assert_eq!(o.status.code(), Some(1));
    let msg = stderr(&o);
    assert!(
        msg.contains("self-contact")
            && msg.contains("apical edge")
            && msg.contains("at strain 0.58"),
        "{msg}"
    );
    // a Bloch threshold below the eigenvalues' round-off
    let o = epiflex(&["threshold", "--n-cells", "10000"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not resolved"), "{}", stderr(&o));
}

#[test]
fn large_compression_relaxes_by_continuation_and_reports_its_steps() {
    let v = json(&epiflex(&[
        "relax",
        "--n-cells",
        "20",
        "--strain",
        "0.3",
        "--json",
    ]));
    assert!(v["min_eigenvalue"].as_f64().unwrap() > 0.0);
    let steps = v["continuation"].as_array().unwrap();
    assert!(steps.len() > 2);
    assert_eq!(steps.last().unwrap().as_f64().unwrap(), 0.3);
    let o = epiflex(&["relax", "--n-cells", "20", "--strain", "0.3"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("continuation") && text.contains("certified    yes"),
        "{text}"
    );
    // a triangular cell is reported with its merged vertices
    let v = json(&epiflex(&[
        "relax",
        "--n-cells",
        "15",
        "--gamma",
        "3.6",
        "--delta",
        "1.76",
        "--strain",
        "0.2",
        "--json",
    ]));
    assert!(!v["collapsed_edges"].as_array().unwrap().is_empty(), "{v}");
    assert!(!v["triangular_cells"].as_array().unwrap().is_empty());
}

#[test]
fn relax_s_default_tolerances_are_the_library_s() {
    // clap shows the defaults as written ("1e-10", not 0.0000000001): the
    // strings of the flags must stay equal to the library's constants
    let help = String::from_utf8_lossy(&epiflex(&["relax", "--help"]).stdout).into_owned();
    let default_of = |flag: &str| -> f64 {
        let at = help
            .find(flag)
            .unwrap_or_else(|| panic!("{flag} in relax --help"));
        let rest = &help[at..];
        let d = rest.find("[default: ").expect("a default") + "[default: ".len();
        rest[d..d + rest[d..].find(']').expect("]")]
            .parse()
            .expect("a number")
    };
    assert_eq!(default_of("--tol "), epiflex::minimize::DEFAULT_TOL);
    assert_eq!(
        default_of("--step-tol "),
        epiflex::minimize::DEFAULT_STEP_TOL
    );
}

#[test]
fn every_subcommand_has_help() {
    for sub in [
        &["--help"][..],
        &["relax", "--help"],
        &["energy", "--help"],
        &["branch", "--help"],
        &["measure", "--help"],
        &["infer", "--help"],
    ] {
        let o = epiflex(sub);
        assert!(o.status.success());
        assert!(String::from_utf8_lossy(&o.stdout).contains("Usage"));
    }
}

#[test]
fn threshold_optimum_mode_and_theory_print_their_fields() {
    let v = json(&epiflex(&[
        "threshold",
        "--n-cells",
        "30",
        "--delta",
        "0.4",
        "--json",
    ]));
    for key in [
        "eps_c",
        "mu_c",
        "mu_c_from_strain",
        "q",
        "tau",
        "tau_imag",
        "phase",
        "mode",
        "method",
        "amplitude_slope",
        "bifurcation",
    ] {
        assert!(v.get(key).is_some(), "threshold lacks {key}");
    }
    assert_eq!(v["phase"], "anti");
    assert_eq!(v["bifurcation"], "supercritical");
    assert!(v["amplitude_slope"].as_f64().unwrap() > 0.0);
    assert_eq!(v["first_unstable_mode"]["mode"], 1);
    let r = json(&epiflex(&[
        "threshold",
        "--n-cells",
        "30",
        "--delta",
        "0.4",
        "--method",
        "relax",
        "--json",
    ]));
    let (a, b) = (v["eps_c"].as_f64().unwrap(), r["eps_c"].as_f64().unwrap());
    assert!((a / b - 1.0).abs() < 0.02, "bloch {a} vs relax {b}");
    // the threshold alone: the same root, the first mode and the slope left out
    let bare = json(&epiflex(&[
        "threshold",
        "--n-cells",
        "30",
        "--delta",
        "0.4",
        "--threshold-only",
        "--json",
    ]));
    assert_eq!(bare["eps_c"], v["eps_c"]);
    assert_eq!(bare["tau"], v["tau"]);
    for key in ["amplitude_slope", "bifurcation", "first_unstable_mode"] {
        assert!(bare.get(key).is_none(), "--threshold-only printed {key}");
    }
    let out = epiflex(&["threshold", "--n-cells", "30", "--threshold-only"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("eps_c") && !text.contains("d|Y|^2"), "{text}");

    let o = json(&epiflex(&["optimum", "--delta", "1.6", "--json"]));
    for key in [
        "regime",
        "n_opt",
        "q0",
        "q0_continuous",
        "eps_c",
        "tau",
        "phase",
        "scan",
    ] {
        assert!(o.get(key).is_some(), "optimum lacks {key}");
    }
    assert_eq!(o["regime"], "wrinkling");
    let o = json(&epiflex(&[
        "optimum", "--n-min", "10", "--n-max", "40", "--json",
    ]));
    assert_eq!(o["regime"], "buckling");
    assert_eq!(o["n_opt"], 40);
    // bracketing evaluates a few N of the range, which the output states
    assert_eq!(o["range"], serde_json::json!([10, 40]));
    assert_eq!(o["search"], "bracket");
    let scan = o["scan"].as_array().unwrap();
    assert!(scan.len() < 31 && scan.last().unwrap()[0] == 40);

    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mode");
    let m = epiflex(&[
        "mode",
        "--n-cells",
        "24",
        "--bm-rigidity",
        "0.2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(m.status.success(), "{}", stderr(&m));
    check_pictures(&out.join("mode"));
    assert!(out.join("mode.json").exists() && out.join("state.json").exists());

    let t = json(&epiflex(&["theory", "--stroma-modulus", "0.01", "--json"]));
    assert_eq!(t["prediction"]["instability"], "wrinkling");
    let forms = t["closed_forms"].as_array().unwrap();
    assert!(forms.len() >= 20);
    let q0k = forms.iter().find(|f| f["name"] == "q0_K").unwrap();
    assert_eq!(q0k["applicable"], true);
    assert!((q0k["value"].as_f64().unwrap() - 0.02f64.cbrt()).abs() < 1e-12);
    let c = epiflex(&[
        "theory",
        "--mu-curve",
        "--q-min",
        "0.1",
        "--q-max",
        "1",
        "--points",
        "10",
    ]);
    let text = String::from_utf8(c.stdout).unwrap();
    assert_eq!(text.lines().count(), 11);
    assert!(text.starts_with("q,mu_series,mu_rational,mu_polynomial"));
}

#[test]
fn stability_commands_reject_bad_input() {
    for (args, what) in [
        (&["threshold", "--strain", "0.1"][..], "--strain"),
        // the range of the mode itself (it had been reported as the relaxation
        // protocol's "fundamental mode only", which this substring once matched)
        (
            &["threshold", "--n-cells", "10", "--mode", "10"],
            "mode = 10 is out of range",
        ),
        (
            &["threshold", "--mode", "2", "--method", "relax"],
            "fundamental mode only",
        ),
        (&["optimum", "--n-cells", "10"], "--n-cells"),
        (&["optimum", "--n-min", "30", "--n-max", "20"], "n_range"),
        (&["theory", "--mu-curve", "--q-min", "-1"], "q_min"),
        (&["reproduce", "--only", "9z"], "9z"),
        (&["reproduce", "--threads", "0"], "threads"),
    ] {
        let o = epiflex(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(what), "{args:?}: {}", stderr(&o));
    }
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn energy_rejects_states_that_relax_rejects_and_says_where() {
    let dir = tempfile::tempdir().unwrap();
    let head = r#"{"params": {"gamma": 4, "delta": 0, "bm_rigidity": 0, "stroma_modulus": 0,
        "area_modulus": 100, "n_cells": 3}, "box_length": 1.5,"#;
    let cases = [
        // apical and basal swapped: every cell inverted
        (
            r#""basal": [[0, 2], [0.5, 2], [1, 2]], "apical": [[0, 0], [0.5, 0], [1, 0]]}"#,
            "swapped",
        ),
        // a cell flattened to a segment (its apical vertices on its basal ones): zero
        // area; a vertex pair alone (a triangular cell) would be a valid shape
        (
            r#""basal": [[0, 0], [0.5, 0], [1, 0]], "apical": [[0, 0], [0.5, 0], [1, 2]]}"#,
            "inverted",
        ),
        // a coordinate of 1e300
        (
            r#""basal": [[0, 0], [0.5, 0], [1, 0]], "apical": [[0, 2], [0.5, 1e300], [1, 2]]}"#,
            "vertex",
        ),
        // one cell turned inside out: its lateral edges cross, its apical edge
        // folds back over the next ones
        (
            r#""basal": [[0, 0], [0.5, 0], [1, 0]], "apical": [[0, 2], [1.2, 2], [1, 2]]}"#,
            "touch or cross",
        ),
    ];
    for (i, (body, what)) in cases.iter().enumerate() {
        let path = write(dir.path(), &format!("s{i}.json"), &format!("{head}{body}"));
        for cmd in [
            &["energy", "--state", &path][..],
            &["relax", "--from-state", &path],
        ] {
            let o = epiflex(cmd);
            assert_eq!(o.status.code(), Some(2), "case {i} {cmd:?}: {}", stderr(&o));
            let msg = stderr(&o);
            assert!(msg.contains(what), "case {i}: {msg}");
            assert!(
                !msg.contains("NaN") && !msg.contains("inf "),
                "case {i}: {msg}"
            );
            assert!(o.stdout.is_empty(), "case {i}");
        }
    }
}

#[test]
fn error_messages_say_what_is_wrong_once() {
    let o = epiflex(&["energy", "--state", "/nonexistent/state.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o).matches("No such file").count(),
        1,
        "{}",
        stderr(&o)
    );
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "a_file", "x");
    for cmd in [
        &["relax", "--out", &file][..],
        &["mode", "--out", &file],
        &["reproduce", "--out", &file, "--only", "2a"],
    ] {
        let o = epiflex(cmd);
        assert_eq!(o.status.code(), Some(2), "{cmd:?}");
        let msg = stderr(&o);
        assert!(
            msg.contains("not a directory") && !msg.contains("File exists"),
            "{msg}"
        );
    }
    for cmd in [
        &["reproduce", "--threads", "-1"][..],
        &["threshold", "--mode", "-1"],
        &["theory", "--mu-curve", "--points", "-3"],
        &["relax", "--max-iter", "-5"],
    ] {
        let o = epiflex(cmd);
        assert_eq!(o.status.code(), Some(2), "{cmd:?}");
        let msg = stderr(&o);
        assert!(
            msg.contains("out of range") && !msg.contains("unexpected argument"),
            "{msg}"
        );
    }
    let out = dir.path().join("run");
    let o = epiflex(&[
        "relax",
        "--n-cells",
        "8",
        "--out",
        &format!("{}/", out.display()),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        !text.contains("//") && text.contains("state.json"),
        "{text}"
    );
}

#[test]
fn help_matches_what_each_command_accepts() {
    let help = |args: &[&str]| String::from_utf8(epiflex(args).stdout).unwrap();
    assert!(!help(&["reproduce", "--help"]).contains("tens of seconds"));
    for cmd in ["threshold", "optimum", "mode", "theory"] {
        assert!(
            !help(&[cmd, "--help"]).contains("--strain <"),
            "{cmd} lists --strain"
        );
    }
    assert!(!help(&["theory", "--help"]).contains("--area-modulus"));
    for args in [
        &["theory", "--strain", "0.9"][..],
        &["theory", "--q-min", "-1"],
        &["theory", "--area-modulus", "50"],
        &["relax", "--from-state", "x.json", "--perturb", "0.1"],
        &["threshold", "--strain", "0.1"],
    ] {
        assert_eq!(epiflex(args).status.code(), Some(2), "{args:?}");
    }
    // the one-line description is the same with no arguments and with --help
    let none = epiflex(&[]);
    let bare = String::from_utf8_lossy(&none.stderr)
        .lines()
        .next()
        .unwrap()
        .to_string();
    let long = help(&["--help"]).lines().next().unwrap().to_string();
    assert_eq!(bare.trim_end_matches('.'), long.trim_end_matches('.'));
}

#[test]
fn theory_prints_undefined_json_and_marks_the_rational_form() {
    let t = json(&epiflex(&["theory", "--delta", "0.3", "--json"]));
    for name in [
        "q0_delta_B",
        "q0_delta_B_exact",
        "q0_delta_B_area",
        "q0_delta_B_first_order",
    ] {
        let f = t["closed_forms"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["name"] == name)
            .unwrap();
        assert!(f["value"].is_null(), "{name}: {f}");
    }
    let text = String::from_utf8(epiflex(&["theory", "--delta", "0.3"]).stdout).unwrap();
    for l in text
        .lines()
        .filter(|l| l.starts_with("q0_") || l.contains("_K "))
    {
        assert!(!l.contains("0.000000e0"), "{l}");
    }
    assert!(
        text.lines()
            .any(|l| l.starts_with("q0_delta_B ") && l.contains("undefined"))
    );
    let v = json(&epiflex(&[
        "theory",
        "--mu-curve",
        "--json",
        "--stroma-modulus",
        "0.01",
        "--q-min",
        "0.001",
        "--q-max",
        "0.1",
        "--points",
        "3",
    ]));
    let rows = v["curve"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    // q = 0.001: below the rational form's pole the truncation fails: null, not -6.67
    assert!(rows[0]["mu_rational"].is_null(), "{}", rows[0]);
    assert!((rows[0]["mu_series"].as_f64().unwrap() - 10.0).abs() < 0.1);
    assert!(rows[0]["rational_truncation"].as_f64().unwrap() > 0.05);
    // q = 0.1: valid, and off the exact root by about the truncation it reports
    let (r, p) = (
        rows[2]["mu_rational"].as_f64().unwrap(),
        rows[2]["mu_polynomial"].as_f64().unwrap(),
    );
    let trunc = rows[2]["rational_truncation"].as_f64().unwrap();
    assert!(
        trunc <= 0.05 && (r / p - 1.0).abs() < 1.5 * trunc,
        "{r} vs {p}, truncation {trunc}"
    );
    let csv =
        String::from_utf8(epiflex(&["theory", "--mu-curve", "--points", "2"]).stdout).unwrap();
    assert!(csv.starts_with("q,mu_series,mu_rational,mu_polynomial,rational_truncation"));
}

#[test]
fn mode_pictures_show_the_thickness_tau_describes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let o = epiflex(&[
        "mode",
        "--n-cells",
        "40",
        "--delta",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, t) = epiflex::io::read_state(
        &out.join("state.json"),
        epiflex::StrainReference::StressFree,
    )
    .unwrap();
    // anti-phase: the thickest cell sits in the groove (lowest basal surface), the thinnest on the crest
    let th = t.cell_thickness();
    let yb: Vec<f64> = (0..40)
        .map(|i| 0.5 * (t.dofs[4 * i + 1] + t.dofs[4 * ((i + 1) % 40) + 1]))
        .collect();
    let arg = |v: &[f64], max: bool| {
        (0..v.len())
            .max_by(|&a, &b| {
                if max {
                    v[a].total_cmp(&v[b])
                } else {
                    v[b].total_cmp(&v[a])
                }
            })
            .unwrap()
    };
    let (thick, thin) = (arg(&th, true), arg(&th, false));
    let (groove, crest) = (arg(&yb, false), arg(&yb, true));
    let near = |a: usize, b: usize| {
        (a as i64 - b as i64)
            .rem_euclid(40)
            .min((b as i64 - a as i64).rem_euclid(40))
            <= 1
    };
    assert!(
        near(thick, groove) && near(thin, crest),
        "thick {thick} groove {groove}, thin {thin} crest {crest}"
    );
    check_pictures(&out.join("mode"));
    let svg = std::fs::read_to_string(out.join("mode.svg")).unwrap();
    assert!(!svg.contains("class=\"stroma\""));
    let o = epiflex(&[
        "mode",
        "--n-cells",
        "40",
        "--delta",
        "0.5",
        "--amplitude",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("largest admissible amplitude"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_stroma_is_drawn_when_and_only_when_k_is_positive() {
    let dir = tempfile::tempdir().unwrap();
    for (k, want) in [("0", 0), ("0.05", 1)] {
        let out = dir.path().join(format!("k{k}"));
        let o = epiflex(&[
            "relax",
            "--n-cells",
            "12",
            "--strain",
            "0.05",
            "--stroma-modulus",
            k,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let svg = std::fs::read_to_string(out.join("tissue.svg")).unwrap();
        assert_eq!(svg.matches("class=\"stroma\"").count(), want, "K = {k}");
        check_pictures(&out.join("tissue"));
    }
}

#[test]
fn branch_writes_its_table_and_pictures_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b");
    let o = epiflex(&[
        "branch",
        "--n-cells",
        "16",
        "--strain-max",
        "0.1",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    let v = json(&o);
    assert_eq!(v["complete"], true);
    assert_eq!(v["bifurcation"], "supercritical");
    let pts = v["points"].as_array().unwrap();
    assert!(pts.len() > 5);
    let last = pts.last().unwrap();
    assert_eq!(last["strain"].as_f64().unwrap(), 0.1);
    for key in [
        "load",
        "energy",
        "energy_gain",
        "amplitudes",
        "tau",
        "phase",
        "lowest_eigenvalues",
        "negative_eigenvalues",
        "triangular_cells",
        "events",
    ] {
        assert!(last.get(key).is_some(), "a branch point lacks {key}");
    }
    let csv = std::fs::read_to_string(out.join("branch.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "strain");
    assert_eq!(lines.count(), pts.len());
    for stem in ["amplitude", "load", "shapes"] {
        check_pictures(&out.join(stem));
    }
    for (args, name) in [
        (&["branch", "--strain-max", "0.001"][..], "strain_max"),
        (
            &["branch", "--strain-max", "0.1", "--first-step", "0.9"],
            "first_step",
        ),
        (&["branch", "--strain-max", "0.1", "--tol", "-1"], "--tol"),
        (
            &["branch", "--strain-max", "0.1", "--n-cells", "2"],
            "n_cells",
        ),
    ] {
        let o = epiflex(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(name), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn the_stroma_model_flags_are_checked_and_the_long_box_finds_the_optimum() {
    for (args, name) in [
        (&["threshold", "--stroma-depth", "2"][..], "stroma_depth"),
        (&["threshold", "--stroma-model", "layer"], "stroma_depth"),
        (
            &[
                "threshold",
                "--stroma-model",
                "layer",
                "--stroma-depth",
                "-1",
            ],
            "stroma_depth",
        ),
        (
            &[
                "threshold",
                "--stroma-model",
                "layer",
                "--stroma-depth",
                "2",
                "--stroma-poisson",
                "0.5",
            ],
            "stroma_poisson",
        ),
    ] {
        let o = epiflex(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(name), "{args:?}: {}", stderr(&o));
    }
    let v = json(&epiflex(&[
        "optimum",
        "--stroma-modulus",
        "0.01",
        "--stroma-model",
        "half-space",
        "--box-cells",
        "141",
        "--json",
    ]));
    assert_eq!(v["n_opt"], 47);
    assert_eq!(v["long_box"]["mode"], 3);
    let (a, b) = (
        v["eps_c"].as_f64().unwrap(),
        v["long_box"]["eps_c"].as_f64().unwrap(),
    );
    assert!((a / b - 1.0).abs() < 1e-10, "{a} vs {b}");
}

#[test]
fn relax_starts_from_several_wavelengths_and_reports_the_dominant_one() {
    let v = json(&epiflex(&[
        "relax",
        "--n-cells",
        "235",
        "--stroma-modulus",
        "0.01",
        "--stroma-model",
        "half-space",
        "--strain",
        "0.0081566",
        "--harmonic",
        "5",
        "--perturb",
        "0.25",
        "--json",
    ]));
    assert!(v["min_eigenvalue"].as_f64().unwrap() > 0.0);
    assert_eq!(v["dominant_mode"]["m"], 5);
    assert!(v["dominant_mode"]["amplitude"].as_f64().unwrap() > 0.2);
    assert_eq!(v["dominant_mode"]["phase"], "in");
    let o = epiflex(&["relax", "--harmonic", "50"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("harmonic = 50"), "{}", stderr(&o));
}

/// Contours of a wrinkled tissue in microns (sqrt(A0) = 6.5 um, wavelength 8,
/// thickness 2, anti-phase), `waves` wavelengths.
fn contours_csv(waves: f64) -> String {
    let q = 2.0 * std::f64::consts::PI / 52.0;
    let n = (waves * 100.0) as usize;
    let mut s = String::from("surface,x,y\n");
    for i in 0..n {
        let x = i as f64 * 52.0 * waves / n as f64;
        let (y, dy) = (2.6 * (q * x).cos(), -2.6 * q * (q * x).sin());
        let norm = (1.0 + dy * dy).sqrt();
        let t = 13.0 * (1.0 - 0.05 * (q * x).cos());
        s += &format!(
            "basal,{x},{y}\napical,{},{}\n",
            x - t * dy / norm,
            y + t / norm
        );
    }
    s
}

#[test]
fn measure_finds_the_observables_writes_them_for_infer_and_refuses_bad_contours() {
    let dir = tempfile::tempdir().unwrap();
    let good = write(dir.path(), "c.csv", &contours_csv(2.0));
    let out = dir.path().join("m.toml");
    let o = epiflex(&[
        "measure",
        &good,
        "--cell-area",
        "42.25",
        "--units",
        "um",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let m: toml::Table = std::fs::read_to_string(&out).unwrap().parse().unwrap();
    let value = |k: &str| m["measured"][k]["value"].as_float().unwrap();
    assert!((value("wavelength") - 8.0).abs() < 1e-6);
    assert!((value("thickness") - 2.0).abs() < 0.01);
    // 2.6 um cos = 0.4 sqrt(A0) cos: |Y| = 0.4, as relax would report it
    assert!((value("amplitude") - 0.4).abs() < 1e-3);
    assert!(value("tau") < 0.0 && m["image"]["phase"].as_str() == Some("anti"));
    assert!(m["measured"]["tau"]["sigma"].as_float().unwrap() > 0.0);
    let j = json(&epiflex(&["measure", &good, "--n-cells", "13", "--json"]));
    assert!(
        (j["wavelength"]["value"].as_f64().unwrap() * j["unit_length"].as_f64().unwrap() - 52.0)
            .abs()
            < 1e-4
    );
    // each kind of bad contour, exit 2 with the file and the reason
    let text = contours_csv(2.0);
    let lines: Vec<&str> = text.lines().collect();
    let basal_only: String = lines
        .iter()
        .filter(|l| !l.starts_with("apical"))
        .map(|l| format!("{l}\n"))
        .collect();
    let mut swapped = lines.clone();
    swapped.swap(41, 101); // two basal points far apart: out of order
    let crossing = text.replace(
        &lines[120].to_string(),
        &format!("apical,{},-30", lines[120].split(',').nth(1).unwrap()),
    );
    let cases = [
        (lines[..20].join("\n"), "points; at least"),
        (basal_only, "no apical surface"),
        (swapped.join("\n"), "basal"),
        (crossing, "the surfaces cross"),
        (contours_csv(0.6), "fewer than one wavelength"),
        ("x,y\n1,2\n".into(), "header"),
        ("surface,x,y\nbasal,1,abc\n".into(), "line 2"),
    ];
    for (k, (text, words)) in cases.iter().enumerate() {
        let f = write(dir.path(), &format!("bad{k}.csv"), text);
        let o = epiflex(&["measure", &f, "--cell-area", "42.25"]);
        assert_eq!(o.status.code(), Some(2), "case {k}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(words) && stderr(&o).contains(&f),
            "case {k}: {}",
            stderr(&o)
        );
    }
    let o = epiflex(&["measure", &good]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--n-cells") && stderr(&o).contains("--cell-area"));
}

#[test]
fn infer_fits_the_linear_model_and_refuses_what_it_cannot_do() {
    let dir = tempfile::tempdir().unwrap();
    // the linear model's own observables at Gamma = 4.5, Delta = 1.7 (rounded)
    let good = "[measured]\nwavelength = { value = 9.81, sigma = 0.1 }\nthickness = { value = 2.105, sigma = 0.02 }\n\
                tau = { value = -0.133, sigma = 0.005 }\n[fit]\ndelta = [1.45, 2.5]\ngamma = [2.0, 8.0]\n";
    let f = write(dir.path(), "m.toml", good);
    let j = json(&epiflex(&["infer", &f, "--json"]));
    let est = |k: &str| j["estimates"][k]["value"].as_f64().unwrap();
    let se = |k: &str| j["estimates"][k]["std_error"].as_f64().unwrap();
    assert!((est("gamma") - 4.5).abs() < 2.0 * se("gamma"), "{j}");
    assert!((est("delta") - 1.7).abs() < 2.0 * se("delta"), "{j}");
    assert_eq!(j["rank"], 2);
    assert_eq!(j["model"], "linear");
    assert!(j["correlation"][0][1].as_f64().unwrap().abs() < 1.0);
    assert_eq!(j["parameters"], serde_json::json!(["delta", "gamma"]));
    assert!(j["closed_form"]["gamma"]["value"].as_f64().is_some());
    let text = String::from_utf8(epiflex(&["infer", &f]).stdout).unwrap();
    assert!(text.contains("rank of the Jacobian: 2 of 2"), "{text}");
    // a wavelength the model cannot make within the bounds: exit 1, said so
    let f = write(dir.path(), "far.toml", &good.replace("9.81", "5.6"));
    let o = epiflex(&["infer", &f]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("cannot produce the measured wavelength"),
        "{}",
        stderr(&o)
    );
    // bad files: exit 2 naming the key
    for (text, key) in [
        (
            good.replace("gamma = [2.0, 8.0]", "gama = [2.0, 8.0]"),
            "gama",
        ),
        // the nonlinear model needs the amplitude (it fixes the strain)
        (
            format!("{good}[options]\nmodel = \"nonlinear\"\n"),
            "measured",
        ),
        (format!("{good}[options]\nmodel = \"quadratic\"\n"), "model"),
    ] {
        let f = write(dir.path(), "bad.toml", &text);
        let o = epiflex(&["infer", &f]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(&format!("'{key}'")), "{}", stderr(&o));
    }
}

#[test]
fn a_relaxed_tissue_imaged_in_microns_is_measured_and_inferred_back() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    // Gamma = 4, Delta = 0.5 at three times its threshold, N = 20
    let ec = json(&epiflex(&["threshold", "--delta", "0.5", "--json"]))["eps_c"]
        .as_f64()
        .unwrap();
    let o = epiflex(&[
        "relax",
        "--delta",
        "0.5",
        "--strain",
        &(3.0 * ec).to_string(),
        "--out",
        &d("run"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // its surfaces over two periods in microns (sqrt(A0) = 6.5 um), as an image's contours
    let st: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("run/state.json")).unwrap())
            .unwrap();
    let l = st["box_length"].as_f64().unwrap();
    let mut csv = String::from("surface,x,y\n");
    for name in ["apical", "basal"] {
        let pts = st[name].as_array().unwrap();
        for k in 0..=2 {
            for (i, p) in pts.iter().enumerate() {
                if k == 2 && i > 0 {
                    break;
                }
                let (x, y) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
                csv += &format!("{name},{},{}\n", 6.5 * (x + k as f64 * l), 6.5 * y);
            }
        }
    }
    let img = write(dir.path(), "img.csv", &csv);
    let o = epiflex(&[
        "measure",
        &img,
        "--n-cells",
        "40",
        "--units",
        "um",
        "--out",
        &d("m.toml"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut m = std::fs::read_to_string(dir.path().join("m.toml")).unwrap();
    // the noiseless image's sigmas are the harmonic fits' residuals; a measured image
    // has more: 1e-3 relative on each observable
    for key in ["wavelength", "thickness", "amplitude", "tau"] {
        let t: toml::Table = m.parse().unwrap();
        let v = t["measured"][key]["value"].as_float().unwrap();
        let line = m
            .lines()
            .find(|x| x.starts_with(&format!("{key} =")))
            .unwrap()
            .to_string();
        m = m.replace(
            &line,
            &format!("{key} = {{ value = {v:e}, sigma = {:e} }}", 1e-3 * v.abs()),
        );
    }
    m += "[fit]\ngamma = [2.5, 6.0]\ndelta = [0.0, 1.2]\n[options]\nmodel = \"nonlinear\"\n";
    let mf = write(dir.path(), "m.toml", &m);
    let j = json(&epiflex(&["infer", &mf, "--json", "--out", &d("pics")]));
    for (k, v) in [("gamma", 4.0), ("delta", 0.5), ("strain", 3.0 * ec)] {
        let e = &j["estimates"][k];
        let (x, s) = (
            e["value"].as_f64().unwrap(),
            e["std_error"].as_f64().unwrap(),
        );
        assert!((x - v).abs() <= 2.0 * s, "{k}: {x} +- {s}, truth {v}: {j}");
    }
    assert_eq!(j["model"], "nonlinear");
    for stem in ["shape", "residuals", "confidence"] {
        check_pictures(&dir.path().join("pics").join(stem));
    }
}

#[test]
fn a_ring_s_relaxation_writes_a_state_that_starts_the_next_one() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ring");
    let o = epiflex(&[
        "relax",
        "--geometry",
        "ring",
        "--n-cells",
        "24",
        "--delta",
        "0.3",
        "--lumen-pressure",
        "0.05",
        "--noise",
        "0.02",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    let first = json(&o);
    check_pictures(&out.join("ring"));
    let svg = std::fs::read_to_string(out.join("ring.svg")).unwrap();
    assert_eq!(svg.matches("class=\"cell\"").count(), 24);
    let state = out.join("state.json");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&state).unwrap()).unwrap();
    assert_eq!(s["geometry"], "ring");
    let state = state.to_str().unwrap();
    // the relaxed state is its own minimum: back in a few steps, the same energy
    let again = json(&epiflex(&[
        "relax",
        "--geometry",
        "ring",
        "--from-state",
        state,
        "--json",
    ]));
    let e = |v: &serde_json::Value| v["energy"].as_f64().unwrap();
    assert!((e(&again) - e(&first)).abs() < 1e-10 * e(&first).abs());
    assert!(again["iterations"].as_u64().unwrap() <= 2);
    // held at its own area, the multiplier is the pressure it had
    let area = first["lumen_area"].as_f64().unwrap().to_string();
    let held = json(&epiflex(&[
        "relax",
        "--geometry",
        "ring",
        "--from-state",
        state,
        "--lumen-area",
        &area,
        "--json",
    ]));
    assert!(
        (held["lumen_pressure"].as_f64().unwrap() - 0.05).abs() < 1e-7,
        "{held}"
    );
    // what a ring's state cannot be told
    for (args, what) in [
        (
            vec!["relax", "--from-state", state],
            "relax --geometry ring --from-state",
        ),
        (
            vec![
                "relax",
                "--geometry",
                "ring",
                "--from-state",
                state,
                "--apical",
                "outside",
            ],
            "inside out",
        ),
    ] {
        let o = epiflex(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(what), "{args:?}: {}", stderr(&o));
    }
    // energy reads a ring's state: the relaxed ring has no force, the same energy
    let e = json(&epiflex(&["energy", "--state", state, "--json"]));
    assert_eq!(e["geometry"], "ring");
    assert!((e["energy"].as_f64().unwrap() - first["energy"].as_f64().unwrap()).abs() < 1e-12);
    assert!(e["max_force"].as_f64().unwrap() < 1e-9);
    // a broken ring: a basal vertex pulled across the lumen
    let mut broken = s.clone();
    broken["basal"][0] = broken["apical"][12].clone();
    let bad = write(dir.path(), "broken.json", &broken.to_string());
    for cmd in [
        vec!["relax", "--geometry", "ring", "--from-state", &bad],
        vec!["energy", "--state", &bad],
    ] {
        let o = epiflex(&cmd);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains("broken.json"), "{}", stderr(&o));
    }
    // an elastic environment's flags, named where they do not fit
    for (args, what) in [
        (
            vec!["--environment-model", "elastic"],
            "add --geometry ring",
        ),
        (
            vec!["--geometry", "ring", "--environment-model", "elastic"],
            "environment_stiffness K > 0",
        ),
        (
            vec![
                "--geometry",
                "ring",
                "--environment-stiffness",
                "1",
                "--environment-poisson",
                "0.3",
            ],
            "unless environment_model is elastic",
        ),
        (
            vec![
                "--geometry",
                "ring",
                "--environment-stiffness",
                "1",
                "--environment-model",
                "elastic",
                "--environment-poisson",
                "0.5",
            ],
            "0 <= environment_poisson < 0.5",
        ),
    ] {
        let o = epiflex(&[&["relax"][..], &args].concat());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(what), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn measure_reads_closed_contours_as_a_ring_s() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/ring-contours.csv");
    let m = json(&epiflex(&[
        "measure",
        example,
        "--n-cells",
        "160",
        "--json",
    ]));
    assert_eq!(m["geometry"], "ring");
    assert_eq!(m["folds"], 6);
    assert!(m["tau"]["sigma"].as_f64().unwrap() > 0.0);
    // the basal surface left open while the apical closes
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(example).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let last_basal = lines.iter().rposition(|l| l.starts_with("basal")).unwrap();
    lines.remove(last_basal);
    let bad = write(dir.path(), "open.csv", &lines.join("\n"));
    let o = epiflex(&["measure", &bad, "--n-cells", "160"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("open.csv") && stderr(&o).contains("does not close"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_organoid_image_is_measured_and_inferred_back() {
    // examples/organoid-contours.csv: a relaxed ring at Gamma = 4, Delta = 0.3
    // in microns with noise (scripts/organoid-example.py)
    let example = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/organoid-contours.csv"
    );
    let dir = tempfile::tempdir().unwrap();
    let toml_path = dir.path().join("m.toml");
    let t = toml_path.to_str().unwrap();
    let o = epiflex(&[
        "measure",
        example,
        "--n-cells",
        "48",
        "--units",
        "um",
        "--out",
        t,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&toml_path).unwrap();
    let m: toml::Table = text.parse().unwrap();
    assert_eq!(m["measured"]["folds"].as_integer(), Some(3));
    assert_eq!(m["image"]["geometry"].as_str(), Some("ring"));
    assert_eq!(m["image"]["n_cells"].as_integer(), Some(48));
    let full = format!(
        "{text}\n[fit]\ngamma = [2.0, 8.0]\ndelta = [-1.5, 1.5]\n\
         [fixed]\nbm_rigidity = 0.2\nenvironment_stiffness = 0.5\nenvironment_poisson = 0.3\n\
         [options]\nmodel = \"nonlinear\"\nenvironment_model = \"elastic\"\n"
    );
    let f = write(dir.path(), "fit.toml", &full);
    let r = json(&epiflex(&["infer", &f, "--json"]));
    for (name, truth) in [("gamma", 4.0), ("delta", 0.3)] {
        let e = &r["estimates"][name];
        let (v, se) = (
            e["value"].as_f64().unwrap(),
            e["std_error"].as_f64().unwrap(),
        );
        assert!((v - truth).abs() < 3.0 * se, "{name}: {v} +- {se}");
    }
    assert_eq!(r["folds"]["predicted"], 3);
    assert_eq!(r["ring"]["environment_model"], "elastic");
    // the linear model cannot make the folded ring's thickness: it says so, exit 1
    let linear = write(
        dir.path(),
        "linear.toml",
        &full.replace("model = \"nonlinear\"", "model = \"linear\""),
    );
    let o = epiflex(&["infer", &linear]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("cannot produce the measured"),
        "{}",
        stderr(&o)
    );
    // a ring's file with a strip's observable: exit 2, named
    let bad = write(
        dir.path(),
        "bad.toml",
        &full.replace("folds = 3", "wavelength = { value = 9.0, sigma = 0.1 }"),
    );
    let o = epiflex(&["infer", &bad]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("a strip's observable"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_ring_s_branch_grows_from_its_threshold_and_draws_its_shapes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b");
    let b = json(&epiflex(&[
        "branch",
        "--geometry",
        "ring",
        "--n-cells",
        "24",
        "--to",
        "-0.12",
        "--points",
        "3",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(b["mode"], 2);
    assert_eq!(b["complete"], true);
    let pts = b["points"].as_array().unwrap();
    let amp = |i: usize| pts[i]["amplitude"].as_f64().unwrap();
    assert!(pts.len() == 3 && amp(0) < amp(1) && amp(1) < amp(2));
    assert!(b["amplitude_slope"].as_f64().unwrap() > 0.0);
    check_pictures(&out.join("shapes"));
    for (args, what) in [
        (
            vec![
                "branch",
                "--geometry",
                "ring",
                "--n-cells",
                "24",
                "--to",
                "0.0",
            ],
            "past the threshold",
        ),
        (
            vec!["branch", "--n-cells", "24", "--to", "-0.12"],
            "ring's flags",
        ),
        (
            vec![
                "branch",
                "--geometry",
                "ring",
                "--n-cells",
                "24",
                "--strain-max",
                "0.1",
            ],
            "--to",
        ),
    ] {
        let o = epiflex(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(what), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_long_tissue_s_bad_start_exits_2_naming_the_option() {
    for (args, what) in [
        (
            &["relax", "--n-cells", "100", "--harmonic", "60"][..],
            "harmonic = 60",
        ),
        (
            &[
                "relax",
                "--n-cells",
                "100",
                "--noise",
                "2",
                "--perturb",
                "0",
            ][..],
            "noise = 2",
        ),
        (
            &[
                "relax",
                "--stroma-model",
                "fluid",
                "--stroma-poisson",
                "0.3",
            ][..],
            "stroma_poisson = 0.3",
        ),
        (
            &["relax", "--stroma-model", "bed", "--stroma-depth", "2"][..],
            "stroma_depth = 2",
        ),
    ] {
        let o = epiflex(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(what), "{args:?}: {}", stderr(&o));
    }
    // the local foundations are taken by name
    let o = epiflex(&[
        "relax",
        "--n-cells",
        "200",
        "--stroma-model",
        "fluid",
        "--stroma-modulus",
        "0.01",
        "--noise",
        "0.01",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// `sideband` of one wavelength of 29 cells on the fluid (K = 0.01).
const SIDEBAND_FLUID29: [&str; 7] = [
    "sideband",
    "--n-cells",
    "29",
    "--stroma-model",
    "fluid",
    "--stroma-modulus",
    "0.01",
];

#[test]
fn sideband_tabulates_the_secondary_bifurcation_and_refuses_bad_boxes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sb");
    let mut args = SIDEBAND_FLUID29.to_vec();
    args.extend_from_slice(&[
        "--boxes",
        "2,16",
        "--rtol",
        "1e-2",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    let o = epiflex(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let boxes = v["boxes"].as_array().unwrap();
    assert!(boxes[0]["strain"].is_null(), "{v}");
    let ratio = boxes[1]["ratio"].as_f64().unwrap();
    assert!(ratio > 1.1 && ratio < 1.2, "{v}");
    assert_eq!(boxes[1]["crossing_mode"].as_u64(), Some(17), "{v}");
    let csv = std::fs::read_to_string(out.join("sideband.csv")).unwrap();
    assert!(
        csv.starts_with("m,n_cells,strain,") && csv.lines().count() == 3,
        "{csv}"
    );
    check_pictures(&out.join("sideband"));
    // the paper's Winkler (a stroma of the box) and a box of one wavelength
    for (extra, what) in [
        (
            &["--stroma-model", "winkler", "--stroma-modulus", "0.01"][..],
            "stroma_model",
        ),
        (
            &[
                "--stroma-model",
                "fluid",
                "--stroma-modulus",
                "0.01",
                "--boxes",
                "1,4",
            ][..],
            "boxes = 1",
        ),
        (
            &[
                "--stroma-model",
                "fluid",
                "--stroma-modulus",
                "0.01",
                "--up-to",
                "0.5",
            ][..],
            "up_to = 0.5",
        ),
    ] {
        let mut a = vec!["sideband", "--n-cells", "29"];
        a.extend_from_slice(extra);
        let o = epiflex(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(what), "{a:?}: {}", stderr(&o));
    }
}

#[test]
fn sideband_follows_the_bifurcated_branch_and_says_where_it_stops() {
    let mut base = SIDEBAND_FLUID29.to_vec();
    base.extend_from_slice(&["--boxes", "16", "--follow", "16", "--points", "3"]);
    let mut a = base.to_vec();
    a.extend_from_slice(&["--up-to", "1.2", "--json"]);
    let v = json(&epiflex(&a));
    let pts = v["branch"]["points"].as_array().unwrap();
    assert!(v["branch"]["stop"].is_null() && pts.len() == 3, "{v}");
    let spread =
        |k: usize| pts[k]["crest_max"].as_f64().unwrap() - pts[k]["crest_min"].as_f64().unwrap();
    assert!(spread(0) > 0.01 && spread(2) > spread(0), "{v}");
    // a box that stays stable has no branch to switch to: exit 1, said so
    let mut b = base.to_vec();
    b[8] = "8";
    b[10] = "8";
    let o = epiflex(&b);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("stay stable"), "{}", stderr(&o));
    // a box not among --boxes: exit 2
    let mut c = base.to_vec();
    c[10] = "9";
    let o = epiflex(&c);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// The executable is position-dependent on x86-64 Linux (cli/build.rs): no
/// relocation of its 188 KB of pointers at every start (docs/benchmarks.md,
/// "Processes").
#[cfg(all(target_os = "linux", target_arch = "x86_64", target_env = "gnu"))]
#[test]
fn the_binary_is_linked_position_dependent() {
    let elf = std::fs::read(env!("CARGO_BIN_EXE_epiflex")).unwrap();
    assert_eq!(&elf[..4], b"\x7fELF");
    // e_type at offset 16: 2 an executable at a fixed address, 3 position-independent
    assert_eq!(u16::from_le_bytes([elf[16], elf[17]]), 2);
}

#[test]
fn cells_with_bulk_elasticity_relax_write_their_modulus_and_read_it_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bulk");
    let (young, strain) = ("10", "0.04");
    let r = json(&epiflex(&[
        "relax",
        "--n-cells",
        "40",
        "--young-modulus",
        young,
        "--poisson-ratio",
        "0.25",
        "--strain",
        strain,
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]));
    assert!(r["amplitude"].as_f64().unwrap() > 0.1, "{r}");
    let state: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("state.json")).unwrap()).unwrap();
    assert_eq!(state["params"]["young_modulus"], 10.0);
    assert_eq!(state["params"]["poisson_ratio"], 0.25);
    // the state's energy, read back with its modulus, is the relaxation's, and
    // the bulk term is part of it
    let e = json(&epiflex(&[
        "energy",
        "--state",
        out.join("state.json").to_str().unwrap(),
        "--json",
    ]));
    let (a, b) = (e["energy"].as_f64().unwrap(), r["energy"].as_f64().unwrap());
    assert!((a - b).abs() < 1e-9 * b.abs(), "{a} vs {b}");
    assert!(e["terms"]["bulk"].as_f64().unwrap() > 0.0, "{e}");
    let title = std::fs::read_to_string(out.join("tissue.svg")).unwrap();
    assert!(title.contains("E = 10, nu = 0.25"));
}
