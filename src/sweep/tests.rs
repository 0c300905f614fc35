//! The config's grid and its errors, the columns against the commands' JSON, and
//! a Fig 2C-style phase boundary.

use super::*;

fn parse(text: &str) -> Result<Plan> {
    Plan::parse(text, "test.toml")
}

fn err(text: &str) -> String {
    parse(text).unwrap_err().to_string()
}

#[test]
fn the_grid_is_the_outer_product_with_zip_as_one_axis_the_first_axis_slowest() {
    let c = parse(
        "task = \"threshold\"\n[params]\ngamma = 4.0\n[sweep]\ndelta = [0.0, 0.5]\n\
         bm_rigidity = { linspace = [0.0, 1.0, 3] }\n[zip]\nn_cells = [20, 30]\nstroma_modulus = [0.0, 0.1]\n",
    )
    .unwrap();
    assert_eq!(c.len(), 2 * 3 * 2);
    assert_eq!(
        c.config().input_names(),
        ["gamma", "delta", "bm_rigidity", "n_cells", "stroma_modulus"]
    );
    let cells =
        |i: usize| -> Vec<String> { c.config().point(i).iter().map(|(_, s)| s.cell()).collect() };
    assert_eq!(cells(0), ["4", "0", "0", "20", "0"]);
    assert_eq!(cells(1), ["4", "0", "0", "30", "0.1"]);
    assert_eq!(cells(2), ["4", "0", "0.5", "20", "0"]);
    assert_eq!(cells(11), ["4", "0.5", "1", "30", "0.1"]);
    // every point once
    let all: std::collections::BTreeSet<Vec<String>> = (0..c.len()).map(cells).collect();
    assert_eq!(all.len(), c.len());
}

#[test]
fn logspace_and_linspace_keep_their_ends_exactly() {
    let c = parse("task = \"theory\"\n[sweep]\nstroma_modulus = { logspace = [1e-3, 1e-1, 3] }\ndelta = { linspace = [0.1, 0.3, 3] }\n").unwrap();
    let k: Vec<f64> = c.config().axes[0]
        .values
        .iter()
        .map(|v| v[0].as_f64().unwrap())
        .collect();
    assert_eq!(k[0], 1e-3);
    assert_eq!(k[2], 1e-1);
    assert!((k[1] - 1e-2).abs() < 1e-17);
    let d: Vec<f64> = c.config().axes[1]
        .values
        .iter()
        .map(|v| v[0].as_f64().unwrap())
        .collect();
    assert_eq!((d[0], d[2]), (0.1, 0.3));
}

#[test]
fn each_config_error_names_the_line_and_the_key() {
    let cases: &[(&str, &str, &str)] = &[
        // (config, location, key)
        (
            "task = \"threshold\"\n[sweep]\ndelat = [0.0]\n",
            "test.toml:3:1",
            "delat",
        ),
        (
            "task = \"threshold\"\n[params]\ngamma = 4.0\nfoo = 1\n",
            "test.toml:4:1",
            "foo",
        ),
        (
            "task = \"threshold\"\n[sweeps]\ndelta = [0.0]\n",
            "test.toml:2:2",
            "sweeps",
        ),
        ("task = \"thresh\"\n", "test.toml:1:8", "task"),
        (
            "task = \"threshold\"\n[options]\nmod = 2\n",
            "test.toml:3:1",
            "mod",
        ),
        (
            "task = \"threshold\"\n[options]\nmode = 0\n",
            "test.toml:3:1",
            "mode",
        ),
        (
            "task = \"relax\"\n[options]\nmethod = \"bfgs\"\n",
            "test.toml:3:1",
            "method",
        ),
        (
            "task = \"branch\"\n[options]\nspan = 2.0\nstrain_max = 0.1\n",
            "test.toml:4:1",
            "strain_max",
        ),
        (
            "task = \"branch\"\n[options]\nspan = -2.0\n",
            "test.toml:3:1",
            "span",
        ),
        (
            "task = \"threshold\"\n[options]\nmin_cells = 6\n",
            "test.toml:3:1",
            "min_cells",
        ),
        (
            "task = \"threshold\"\n[sweep]\ndelta = []\n",
            "test.toml:3:9",
            "delta",
        ),
        (
            "task = \"threshold\"\n[sweep]\ndelta = { linspace = [0, 1] }\n",
            "test.toml:3:9",
            "delta",
        ),
        (
            "task = \"threshold\"\n[zip]\ndelta = [0, 1]\ngamma = [4]\n",
            "test.toml:4:1",
            "gamma",
        ),
        (
            "task = \"threshold\"\n[params]\ndelta = 1\n[sweep]\ndelta = [0, 1]\n",
            "test.toml:5:1",
            "delta",
        ),
        (
            "task = \"threshold\"\n[params]\ndelta = [1, 2]\n",
            "test.toml:3:9",
            "delta",
        ),
        ("task = \"threshold\"\n[params\n", "test.toml:2:8", ""),
        // a fixed parameter out of range at every point: before any point runs
        (
            "task = \"threshold\"\n[params]\ngamma = -4.0\n[sweep]\ndelta = [0.1, 0.2]\n",
            "test.toml:3:9",
            "gamma",
        ),
        (
            "task = \"threshold\"\n[params]\ndelta = 5.0\n[sweep]\ngamma = [2.0, 4.0]\n",
            "test.toml:3:9",
            "delta",
        ),
    ];
    for (text, at, key) in cases {
        let e = err(text);
        assert!(e.starts_with(at), "{text:?}: {e}");
        if !key.is_empty() {
            assert!(e.contains(&format!("'{key}'")), "{text:?}: {e}");
        }
    }
    // a grid too large to enumerate
    let e = err(
        "task = \"theory\"\n[sweep]\ndelta = { linspace = [0, 1, 100000] }\ngamma = { linspace = [2, 3, 100000] }\n",
    );
    assert!(e.contains("more than 1000000000 points"), "{e}");
    // the message says what is allowed
    assert!(err("task = \"threshold\"\n[sweep]\ndelat = [0.0]\n").contains("bm_rigidity"));
    assert!(err("task = \"relax\"\n[options]\nmethod = \"bfgs\"\n").contains("newton"));
}

#[test]
fn the_columns_hold_every_output_of_the_commands_json() {
    let p = crate::params::Params::new(20);
    let inputs: Vec<String> = crate::params::PARAMETERS
        .iter()
        .map(|s| s.to_string())
        .collect();
    for (task, options) in [
        ("threshold", ""),
        ("threshold", "[options]\nall_modes = true\n"),
        ("optimum", "[options]\nbox_cells = 60\n"),
        ("relax", ""),
        ("theory", ""),
        ("branch", "[options]\nstrain_max = 0.05\nmax_points = 5\n"),
    ] {
        let c = parse(&format!("task = \"{task}\"\n{options}")).unwrap();
        let spec = c.task();
        let v = spec.run(&p.with_strain(0.05)).unwrap();
        let cols = spec.columns();
        for leaf in leaves(&v) {
            assert!(
                cols.contains(&leaf) || inputs.contains(&leaf),
                "{task}: output {leaf} has no column"
            );
        }
        for col in &cols {
            assert!(!inputs.contains(col), "{task}: {col} is an input too");
        }
    }
}

#[test]
fn a_fixed_value_valid_at_some_points_leaves_the_others_to_fail_one_by_one() {
    // delta = 5 is out of range where gamma = 4 (|delta| < gamma), in range at 6
    let c = parse("task = \"threshold\"\n[params]\ndelta = 5.0\n[sweep]\ngamma = [4.0, 6.0]\n")
        .unwrap();
    let spec = c.task();
    let cols = spec.columns();
    let bad = compute(c.config(), spec, &cols, 0);
    assert_eq!(bad[bad.len() - 2], "failed");
    let e = err("task = \"threshold\"\n[params]\ngamma = -4.0\n[sweep]\ndelta = [0.1, 0.2]\n");
    assert!(
        e.contains("gamma = -4 is out of range at every point") && e.contains("gamma > 0"),
        "{e}"
    );
}

#[test]
fn a_threshold_sweep_can_ask_for_the_threshold_only() {
    let full = parse("task = \"threshold\"\n[sweep]\ndelta = [0.3]\n").unwrap();
    let bare =
        parse("task = \"threshold\"\n[options]\nthreshold_only = true\n[sweep]\ndelta = [0.3]\n")
            .unwrap();
    let (fs, bs) = (full.task(), bare.task());
    let (fc, bc) = (fs.columns(), bs.columns());
    let (f, b) = (
        compute(full.config(), fs, &fc, 0),
        compute(bare.config(), bs, &bc, 0),
    );
    let cell = |cols: &[String], row: &[String], name: &str| {
        // the point, its one input, then the columns
        row[cols.iter().position(|c| c == name).unwrap() + 2].clone()
    };
    assert_eq!(cell(&fc, &f, "eps_c"), cell(&bc, &b, "eps_c"));
    assert!(!cell(&fc, &f, "amplitude_slope").is_empty());
    assert!(cell(&bc, &b, "amplitude_slope").is_empty(), "{b:?}");
}

#[test]
fn a_failed_point_is_recorded_and_the_others_run() {
    let c = parse("task = \"threshold\"\n[sweep]\ndelta = [0.0, 5.0]\n").unwrap();
    let spec = c.task();
    let cols = spec.columns();
    let ok = compute(c.config(), spec, &cols, 0);
    let bad = compute(c.config(), spec, &cols, 1);
    assert_eq!(ok[ok.len() - 2], "ok");
    assert_eq!(bad[bad.len() - 2], "failed");
    assert!(bad[bad.len() - 1].contains("delta = 5"), "{:?}", bad.last());
}

#[test]
fn shards_partition_the_points() {
    let c = parse("task = \"theory\"\n[sweep]\ndelta = { linspace = [0, 1, 10] }\n").unwrap();
    let mut seen = vec![0; c.len()];
    for i in 1..=3 {
        for p in (0..c.len()).filter(|p| p % 3 == i - 1) {
            seen[p] += 1;
        }
    }
    assert!(seen.iter().all(|&s| s == 1));
    assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
    for bad in ["0/3", "4/3", "1", "a/b"] {
        assert!(parse_shard(bad).is_err(), "{bad}");
    }
}

#[test]
fn a_fig_2c_sweep_puts_the_boundary_within_one_grid_step_of_theory() {
    // the sign of eps_c (N = 200) over a (Delta, B) grid, step 0.05 in Delta: for
    // each B the grid's boundary, midway between the last buckling and the first
    // wrinkling Delta, lies within one step of Delta_c = sqrt(2 (1 + 4B))
    let c = parse(
        "task = \"threshold\"\n[params]\nn_cells = 200\n[sweep]\nbm_rigidity = [0.0, 0.2, 0.5]\n\
         delta = { linspace = [1.0, 3.0, 41] }\n",
    )
    .unwrap();
    let spec = c.task();
    let cols = spec.columns();
    let step = 0.05;
    for (k, bm) in [0.0f64, 0.2, 0.5].iter().enumerate() {
        let row = |j: usize| -> (f64, f64) {
            let r = compute(c.config(), spec, &cols, k * 41 + j);
            (r[3].parse().unwrap(), r[4].parse().unwrap())
        };
        let j = (0..41).find(|&j| row(j).1 < 0.0).unwrap();
        assert!(j > 0 && (j..41).all(|i| row(i).1 < 0.0), "one sign change");
        let grid = 0.5 * (row(j - 1).0 + row(j).0);
        let theory = (2.0 * (1.0 + 4.0 * bm)).sqrt();
        assert!(
            (grid - theory).abs() <= step,
            "B = {bm}: the grid's boundary {grid} vs {theory}"
        );
    }
}

#[test]
fn fits_are_least_squares_lines_per_group_and_their_errors_name_the_key() {
    let c = parse(
        "task = \"theory\"\n[sweep]\ndelta = [0.0]\n[[fit]]\nx = \"delta\"\ny = \"h\"\nkind = \"linear\"\n",
    )
    .unwrap();
    assert_eq!(c.config().fits.len(), 1);
    assert!(!c.config().fits[0].loglog);
    // y = 3 x^2 on a log-log axis: slope 2 (and the group of b = 1 on its own)
    let header: Vec<String> = ["point", "x", "b", "y", "status", "message"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut rows = Rows::new();
    for (i, x) in [1.0f64, 2.0, 4.0, 8.0].iter().enumerate() {
        for b in [0, 1] {
            let y = (3 + b) as f64 * x * x;
            let k = 2 * i + b;
            rows.insert(
                k,
                vec![
                    k.to_string(),
                    x.to_string(),
                    b.to_string(),
                    y.to_string(),
                    "ok".into(),
                    String::new(),
                ],
            );
        }
    }
    rows.insert(
        99,
        vec![
            "99".into(),
            "3".into(),
            "0".into(),
            String::new(),
            "failed".into(),
            "x".into(),
        ],
    );
    let spec = FitSpec {
        x: "x".into(),
        y: "y".into(),
        loglog: true,
        by: Some("b".into()),
        at: Default::default(),
    };
    let f = fits(&header, &rows, &[spec]);
    assert_eq!(f.len(), 2);
    for g in &f {
        assert!((g.slope - 2.0).abs() < 1e-12 && g.points == 4, "{g:?}");
    }
    assert!((f[1].intercept - 4f64.ln()).abs() < 1e-12);
    for (text, at, key) in [
        ("[[fit]]\nx = \"delt\"\ny = \"h\"\n", "test.toml:6:5", "x"),
        (
            "[[fit]]\nx = \"delta\"\ny = \"h\"\nkind = \"cubic\"\n",
            "test.toml:8:8",
            "kind",
        ),
        (
            "[[fit]]\nx = \"delta\"\ny = \"h\"\nby = \"gamma\"\n",
            "test.toml:8:6",
            "by",
        ),
        ("[[fit]]\nx = \"delta\"\nz = \"h\"\n", "test.toml:7:1", "z"),
    ] {
        let e = err(&format!(
            "task = \"theory\"\n[sweep]\ndelta = [0.0]\n\n{text}"
        ));
        assert!(e.starts_with(at), "{text}: {e}");
        assert!(e.contains(&format!("'{key}'")), "{text}: {e}");
    }
}

#[test]
fn the_inversion_task_finds_where_tau_changes_sign_and_approaches_delta_i() {
    let c = parse(
        "task = \"inversion\"\n[params]\ngamma = 4.0\n[sweep]\nstroma_modulus = [0.001, 0.01]\n",
    )
    .unwrap();
    let mut dev = Vec::new();
    for e in evaluate(&c) {
        let (p, v) = e.result.unwrap();
        let (di, q0) = (v["delta_i"].as_f64().unwrap(), v["q0"].as_f64().unwrap());
        // tau at the wavenumber q0 of Delta = 0: in phase below delta_i, anti-phase above
        let tau = |d: f64| {
            crate::stability::at_wavenumber(&crate::params::Params { delta: d, ..p }, q0)
                .unwrap()
                .tau
                .unwrap()
        };
        assert!(tau(di - 1e-6) > 0.0 && tau(di + 1e-6) < 0.0, "{v}");
        let theory = crate::theory::Theory::new(&p).delta_i();
        dev.push((di / theory - 1.0).abs());
    }
    // the closed form's small-K expansion: closer at the smaller K
    assert!(dev[0] < dev[1] && dev[0] < 0.1, "{dev:?}");
    let e = err("task = \"inversion\"\n[options]\nfrom = 0.5\nto = 0.1\n");
    assert!(e.contains("test.toml:4:") && e.contains("'to'"), "{e}");
}

#[test]
fn delta_above_threshold_sweeps_the_distance_from_the_models_own_delta_c() {
    let c = parse(
        "task = \"optimum\"\n[params]\narea_modulus = 10000.0\n[sweep]\ndelta = [0.05, 0.1]\n\
         stroma_modulus = [0.0, 0.01]\n[options]\ndelta_above_threshold = true\n",
    )
    .unwrap();
    let h = c.header();
    assert!(h.contains(&"delta_c".to_string()) && h.contains(&"delta_used".to_string()));
    let all = evaluate(&c);
    for e in &all {
        let off = e
            .inputs
            .iter()
            .find(|(k, _)| k == "delta")
            .unwrap()
            .1
            .as_f64()
            .unwrap();
        let k = e
            .inputs
            .iter()
            .find(|(k, _)| k == "stroma_modulus")
            .unwrap()
            .1
            .as_f64()
            .unwrap();
        match &e.result {
            Ok((_, v)) => {
                let (dc, used) = (
                    v["delta_c"].as_f64().unwrap(),
                    v["delta_used"].as_f64().unwrap(),
                );
                // nearly incompressible cells: Delta_c = sqrt 2 up to O(q^2) and O(1/kappa_A)
                assert!((dc - 2f64.sqrt()).abs() < 2e-3, "{dc}");
                assert_eq!(used, dc + off);
                assert_eq!(v["regime"], "wrinkling");
                // eps_c of the box of 200 cells changes sign at delta_c
                let eps = |d: f64| {
                    crate::stability::threshold(
                        &crate::params::Params {
                            delta: d,
                            n_cells: 200,
                            ..params_of(&e.inputs).unwrap()
                        },
                        1,
                        None,
                    )
                    .unwrap()
                    .eps_c
                };
                assert!(eps(dc - 1e-6) > 0.0 && eps(dc + 1e-6) < 0.0);
            }
            // on a stroma every Delta wrinkles: no threshold to measure from
            Err(err) => {
                assert!(k > 0.0);
                assert!(err.to_string().contains("stroma_modulus"), "{err}");
            }
        }
    }
    assert_eq!(all.iter().filter(|e| e.result.is_ok()).count(), 2);
}

#[test]
fn a_cancelled_token_stops_a_relaxation_and_a_sweep_and_leaves_others_alone() {
    let p = crate::params::Params::new(20).with_strain(0.05);
    let model = crate::energy::Model::new(&p).unwrap();
    let start = crate::tissue::Tissue::flat(&p)
        .unwrap()
        .with_harmonic(0.05, 1);
    let relax = || {
        crate::continuation::relax(
            &model,
            &start,
            crate::minimize::Method::Gd,
            &Default::default(),
            &mut crate::minimize::Silent,
        )
    };
    let t = crate::cancel::Token::new();
    t.cancel();
    assert!(matches!(
        t.scope(relax),
        Err(crate::error::Error::Cancelled)
    ));
    let k = crate::params::Params {
        stroma_modulus: 0.01,
        ..crate::params::Params::new(20)
    };
    assert!(matches!(
        t.scope(|| crate::stability::optimum(&k, None)),
        Err(crate::error::Error::Cancelled)
    ));
    // a token on another thread, not cancelled, does not stop this one
    let other = crate::cancel::Token::new();
    let n = other.scope(|| {
        let c = crate::sweep::Plan::parse(
            "task = \"threshold\"\n[sweep]\ndelta = [0.0, 0.5, 1.0]\n",
            "t.toml",
        )
        .unwrap();
        crate::sweep::rows(&c, None, None).map(|(_, r)| r.len())
    });
    assert_eq!(n.unwrap(), 3);
    let c = crate::sweep::Plan::parse(
        "task = \"threshold\"\n[sweep]\ndelta = [0.0, 0.5, 1.0]\n",
        "t.toml",
    )
    .unwrap();
    assert!(matches!(
        t.scope(|| crate::sweep::rows(&c, None, None)),
        Err(crate::error::Error::Cancelled)
    ));
    assert!(crate::cancel::current().is_none());
}

#[test]
fn a_ring_threshold_sweep_runs_rings_of_the_point_s_cells_and_names_its_options() {
    let c = parse(
        "task = \"ring_threshold\"\n[sweep]\nn_cells = [320]\n[options]\n\
         environment_stiffness = 0.01\nstrip_limit = true\n",
    )
    .unwrap();
    // the strain is the control where there is an environment
    let row = c.task().run(&crate::params::Params::new(320)).unwrap();
    let (eps, strip) = (
        row["eps_c"].as_f64().unwrap(),
        row["strip_eps_c"].as_f64().unwrap(),
    );
    assert!((row["strip_excess"].as_f64().unwrap() - (eps / strip - 1.0)).abs() < 1e-12);
    assert!(
        row["mode"]
            .as_u64()
            .unwrap()
            .abs_diff(row["strip_mode"].as_u64().unwrap())
            <= 1
    );
    for col in ["pressure_c", "radii.basal", "strip_excess"] {
        assert!(c.columns().iter().any(|k| k == col), "{col}");
    }
    assert!(!c.columns().iter().any(|k| k.starts_with("params")));
    // an elastic continuum beside the strip on the half-space of its K
    let gel = parse(
        "task = \"ring_threshold\"\n[sweep]\ndelta = [0.0]\n[options]\nenvironment_stiffness = 0.05\n\
         environment_model = \"elastic\"\nenvironment_poisson = 0.3\nstrip_limit = true\n",
    )
    .unwrap();
    let row = gel.task().run(&crate::params::Params::new(640)).unwrap();
    assert!(
        row["mode"]
            .as_u64()
            .unwrap()
            .abs_diff(row["strip_mode"].as_u64().unwrap())
            <= 1
    );
    assert!(row["strip_excess"].as_f64().unwrap() > 0.0);
    let pressure = parse("task = \"ring_threshold\"\n[sweep]\ndelta = [0.0, 0.5]\n").unwrap();
    let row = pressure
        .task()
        .run(&crate::params::Params::new(40))
        .unwrap();
    assert!(row["pressure_c"].as_f64().unwrap() < 0.0 && row["eps_c"].is_null());
    for (text, what) in [
        (
            "[options]\ncontrol = \"strain\"\n",
            "environment_stiffness > 0",
        ),
        ("[options]\napical = \"up\"\n", "apical"),
        ("[options]\nmode = 2\n", "mode"),
        (
            "[options]\nenvironment_stiffness = 0.5\nenvironment_poisson = 0.3\n",
            "only with environment_model",
        ),
        (
            "[options]\nenvironment_model = \"elastic\"\n",
            "environment_stiffness K > 0",
        ),
    ] {
        let e = err(&format!(
            "task = \"ring_threshold\"\n[sweep]\ndelta = [0.0]\n{text}"
        ));
        assert!(e.contains(what), "{text}: {e}");
    }
}

#[test]
fn bulk_elasticity_sweeps_like_any_real_parameter_and_stiffens_the_strip() {
    let c = parse(
        "task = \"threshold\"\n[params]\nn_cells = 40\npoisson_ratio = 0.25\n[sweep]\n\
         young_modulus = [0.0, 1.0, 10.0, 100.0]\n",
    )
    .unwrap();
    let spec = c.task();
    let cols = spec.columns();
    // after the point and its inputs (n_cells, poisson_ratio, young_modulus)
    let at = 1 + c.config().point(0).len() + cols.iter().position(|k| k == "eps_c").unwrap();
    let eps: Vec<f64> = (0..4)
        .map(|i| compute(c.config(), spec, &cols, i)[at].parse().unwrap())
        .collect();
    assert!(eps.windows(2).all(|w| w[1] > w[0]), "{eps:?}");
    // a fixed Poisson ratio out of its range fails the config, not each point
    let bad = parse(
        "task = \"threshold\"\n[params]\npoisson_ratio = 0.6\n[sweep]\nyoung_modulus = [1.0, 2.0]\n",
    );
    assert!(bad.is_err_and(|e| e.to_string().contains("poisson_ratio")));
}
