//! Round trips: observables synthesised from the model with known parameters,
//! noise of stated size added, the parameters inferred; the two-standard-error
//! intervals must hold the truth in at least 90 of 100 replicates.

use super::*;
use rayon::prelude::*;

const WL: Observable = Observable::Wavelength;
const EPS: Observable = Observable::EpsC;
const TAU: Observable = Observable::Tau;
const TH: Observable = Observable::Thickness;

/// A problem whose data are the model's own predictions at `truth` plus noise
/// (relative sigma `rel` on each observable given, seed `seed`).
fn synthetic(
    truth: &Params,
    fit: &[(&'static str, f64, f64)],
    obs: &[Observable],
    rel: f64,
    length: Option<f64>,
    seed: u64,
) -> Problem {
    let pr = predict(truth, length).unwrap();
    let mut gauss = crate::measure::normal_draws(seed);
    let data = obs
        .iter()
        .map(|&k| {
            let s = rel * pr.values[k].abs();
            (
                k,
                pr.values[k] + if seed == 0 { 0.0 } else { s * gauss() },
                s,
            )
        })
        .collect();
    let mut base = *truth;
    for &(name, lo, hi) in fit {
        base.set_real(name, 0.5 * (lo + hi)).unwrap();
    }
    Problem {
        base,
        fit: fit.to_vec(),
        data,
        length,
        kind: Kind::Linear,
        image: None,
        unused: Vec::new(),
        ring: None,
    }
}

/// How many of `n` replicates put each fitted parameter within 2 standard errors.
fn coverage(
    truth: &Params,
    fit: &[(&'static str, f64, f64)],
    obs: &[Observable],
    rel: f64,
    length: Option<f64>,
    n: u64,
) -> Vec<usize> {
    let hits: Vec<Vec<bool>> = (1..=n)
        .into_par_iter()
        .map(|seed| {
            let r = synthetic(truth, fit, obs, rel, length, seed)
                .solve()
                .unwrap();
            fit.iter()
                .map(|&(name, _, _)| {
                    let e = &r.estimates[name];
                    let t = truth.real(name).unwrap();
                    (e.value - t).abs() <= 2.0 * e.std_error.unwrap()
                })
                .collect()
        })
        .collect();
    let c: Vec<usize> = (0..fit.len())
        .map(|i| hits.iter().filter(|h| h[i]).count())
        .collect();
    eprintln!("coverage {fit:?}: {c:?}");
    c
}

#[test]
fn noiseless_data_give_back_the_parameters() {
    let truth = Params {
        delta: 1.7,
        gamma: 4.5,
        ..Params::new(20)
    };
    let fit = [("gamma", 2.0, 8.0), ("delta", 1.45, 2.5)];
    let r = synthetic(&truth, &fit, &[WL, TAU, TH], 0.01, None, 0)
        .solve()
        .unwrap();
    assert!((r.estimates["gamma"].value - 4.5).abs() < 1e-5, "{r:?}");
    assert!((r.estimates["delta"].value - 1.7).abs() < 1e-5, "{r:?}");
    assert_eq!(r.rank, 2);
    assert_eq!(r.regime, "wrinkling");
}

/// The problem `synthetic` makes (noiseless), started at each of the box's
/// midpoint, its corners and three points inside it: the estimates, one row per start.
fn estimates_from_starts(
    truth: &Params,
    fit: &[(&'static str, f64, f64)],
    obs: &[Observable],
    length: Option<f64>,
) -> Vec<Vec<f64>> {
    let pb = synthetic(truth, fit, obs, 0.01, length, 0);
    let k = fit.len();
    let mut starts: Vec<Vec<f64>> = vec![vec![0.5; k]];
    starts.extend((0..1usize << k).map(|c| (0..k).map(|d| ((c >> d) & 1) as f64).collect()));
    starts.extend(
        [0.13, 0.71, 0.42]
            .iter()
            .map(|&u| (0..k).map(|d| (u * (d as f64 + 1.7)).fract()).collect()),
    );
    starts
        .par_iter()
        .map(|u| {
            let mut p = pb.clone();
            for (t, &(name, lo, hi)) in u.iter().zip(fit) {
                p.set_start(name, lo + t * (hi - lo)).unwrap();
            }
            let r = p.solve().unwrap_or_else(|e| panic!("from {u:?}: {e}"));
            fit.iter().map(|&(n, _, _)| r.estimates[n].value).collect()
        })
        .collect()
}

/// A truth, the fit's bounds, the observables and the length.
type Case = (
    Params,
    Vec<(&'static str, f64, f64)>,
    Vec<Observable>,
    Option<f64>,
);

#[test]
fn fits_from_anywhere_in_a_wide_box_reach_the_same_estimate_in_each_regime() {
    // Delta-wrinkling with a BM from the wavelength and tau (the box's midpoint
    // buckles: the fit used to stop there), buckling with a BM from eps_c, tau
    // and the thickness (the length given), wrinkling on a stroma
    let cases: [Case; 3] = [
        (
            Params {
                gamma: 4.0,
                delta: 1.8,
                bm_rigidity: 0.1,
                ..Params::new(20)
            },
            vec![("delta", 1.0, 3.0), ("bm_rigidity", 0.0, 1.0)],
            vec![WL, TAU],
            None,
        ),
        (
            Params {
                gamma: 4.0,
                bm_rigidity: 0.2,
                ..Params::new(20)
            },
            vec![("gamma", 1.5, 9.0), ("bm_rigidity", 0.0, 2.0)],
            vec![EPS, TAU, TH],
            Some(
                20.0 * Params {
                    gamma: 4.0,
                    ..Params::new(20)
                }
                .stress_free_width(),
            ),
        ),
        (
            Params {
                gamma: 4.0,
                stroma_modulus: 0.02,
                ..Params::new(20)
            },
            vec![("gamma", 1.5, 9.0), ("stroma_modulus", 0.001, 1.0)],
            vec![WL, TAU, TH],
            None,
        ),
    ];
    for (truth, fit, obs, length) in &cases {
        let est = estimates_from_starts(truth, fit, obs, *length);
        for (row, u) in est.iter().enumerate() {
            for (v, &(name, _, _)) in u.iter().zip(fit.iter()) {
                let t = truth.real(name).unwrap();
                assert!(
                    (v - t).abs() <= 1e-4 * t.abs().max(0.01),
                    "{fit:?}: start {row}: {name} = {v} against the truth {t}"
                );
            }
        }
    }
}

#[test]
fn measurements_no_point_of_the_bounds_can_produce_are_said_to_be_out_of_reach() {
    // a bare tissue with a stiff BM buckles everywhere in the bounds, and the
    // data have no length to set its wavelength
    let truth = Params {
        gamma: 4.0,
        delta: 1.8,
        bm_rigidity: 0.1,
        ..Params::new(20)
    };
    let mut pb = synthetic(&truth, &[("delta", 1.0, 3.0)], &[WL, TAU], 0.01, None, 0);
    pb.base.delta = 0.0;
    pb.fit = vec![("bm_rigidity", 0.5, 1.0)];
    pb.base.bm_rigidity = 0.75;
    match pb.solve() {
        Err(e @ Error::OutOfReach(_)) => {
            let m = e.to_string();
            assert!(
                m.contains("bm_rigidity in [0.5, 1]") && m.contains("need"),
                "{m}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn wrinkling_from_delta_covers_the_truth() {
    let truth = Params {
        delta: 1.7,
        gamma: 4.5,
        ..Params::new(20)
    };
    let c = coverage(
        &truth,
        &[("gamma", 2.0, 8.0), ("delta", 1.45, 2.5)],
        &[WL, TAU, TH],
        0.01,
        None,
        100,
    );
    assert!(c.iter().all(|&k| k >= 90), "{c:?}");
}

#[test]
fn wrinkling_on_a_stroma_covers_the_truth_winkler_and_half_space() {
    for stroma in [
        crate::params::Stroma::Winkler,
        crate::params::Stroma::HalfSpace,
    ] {
        let truth = Params {
            stroma_modulus: 0.02,
            gamma: 4.0,
            stroma,
            ..Params::new(20)
        };
        let c = coverage(
            &truth,
            &[("gamma", 2.0, 8.0), ("stroma_modulus", 0.002, 0.2)],
            &[WL, TAU, TH],
            0.01,
            None,
            100,
        );
        assert!(c.iter().all(|&k| k >= 90), "{stroma:?}: {c:?}");
    }
}

#[test]
fn buckling_with_a_bm_covers_the_truth() {
    let truth = Params {
        bm_rigidity: 0.2,
        gamma: 4.0,
        ..Params::new(20)
    };
    // the tissue's length sets the wavelength: 20 cells
    let l = 20.0 * truth.stress_free_width();
    let c = coverage(
        &truth,
        &[("gamma", 2.0, 8.0), ("bm_rigidity", 0.0, 1.0)],
        &[EPS, TAU, TH],
        0.01,
        Some(l),
        100,
    );
    assert!(c.iter().all(|&k| k >= 90), "{c:?}");
}

#[test]
fn all_four_parameters_with_eps_c() {
    let truth = Params {
        gamma: 4.0,
        delta: 0.2,
        bm_rigidity: 0.05,
        stroma_modulus: 0.02,
        ..Params::new(20)
    };
    let fit = [
        ("gamma", 2.0, 8.0),
        ("delta", -0.5, 0.8),
        ("bm_rigidity", 0.0, 0.3),
        ("stroma_modulus", 0.002, 0.2),
    ];
    let c = coverage(&truth, &fit, &[WL, EPS, TAU, TH], 0.005, None, 100);
    assert!(c.iter().all(|&k| k >= 90), "{c:?}");
}

#[test]
fn what_the_data_do_not_determine_is_said() {
    // tau and the length of a buckled tissue with both B and Delta free: one
    // number for two parameters
    let truth = Params {
        bm_rigidity: 0.2,
        delta: 0.1,
        ..Params::new(20)
    };
    let l = 20.0 * truth.stress_free_width();
    let p = synthetic(
        &truth,
        &[("bm_rigidity", 0.0, 1.0), ("delta", -0.5, 0.5)],
        &[TAU],
        0.01,
        Some(l),
        0,
    );
    let r = p.solve().unwrap();
    assert_eq!(r.rank, 1, "{r:?}");
    assert_eq!(r.not_identified.len(), 1, "{r:?}");
    eprintln!("{:?} {:?}", r.not_identified, r.estimates);
}

#[test]
fn bad_files_name_the_key() {
    let good =
        "[measured]\nwavelength = { value = 10.0, sigma = 0.1 }\n[fit]\ndelta = [1.45, 2.5]\n";
    Problem::parse(good, "m.toml").unwrap();
    for (text, key) in [
        (
            good.replace("delta = [1.45, 2.5]", "delt = [1.45, 2.5]"),
            "delt",
        ),
        (good.replace("sigma = 0.1", "sigma = -0.1"), "wavelength"),
        (good.replace("[fit]\ndelta = [1.45, 2.5]\n", ""), "fit"),
        (good.replace("sigma = 0.1", "sigma = 0.1, sd = 1"), "sd"),
        (good.replace("[1.45, 2.5]", "[2.5, 1.45]"), "delta"),
        (format!("{good}[options]\nmodel = \"quadratic\"\n"), "model"),
        // the linear model leaves an amplitude aside: nothing else measured here
        (good.replace("wavelength", "amplitude"), "measured"),
    ] {
        let e = Problem::parse(&text, "m.toml").unwrap_err().to_string();
        assert!(
            e.contains("m.toml:") && e.contains(&format!("'{key}'")),
            "{e}"
        );
    }
}

#[test]
fn a_ratio_the_data_fix_is_named_as_one() {
    // the thickness of the flat state alone, with Gamma and the cell area both
    // free: h = sqrt(Gamma a) (to O(1/kappa_A)) fixes only their product
    let truth = Params {
        delta: 1.7,
        ..Params::new(20)
    };
    let mut p = synthetic(
        &truth,
        &[("gamma", 2.0, 8.0), ("delta", 1.45, 2.5)],
        &[TH],
        0.01,
        None,
        0,
    );
    p.fit = vec![("gamma", 2.0, 8.0), ("delta", 1.45, 2.5)];
    let r = p.solve().unwrap();
    assert_eq!(r.rank, 1, "{r:?}");
    assert!(
        r.not_identified[0].contains("the data do not change along"),
        "{r:?}"
    );
}

/// Contours of a relaxed model tissue in microns (sqrt(A0) = 6.5 um, two
/// wavelengths) with noise of `noise` um on every vertex, as an image's CSV.
fn image_of(t: &crate::tissue::Tissue, noise: f64, seed: u64) -> String {
    let c = nonlinear::contours(t).unwrap();
    let mut gauss = crate::measure::normal_draws(seed);
    let mut s = String::from("surface,x,y\n");
    for (name, pts) in [("apical", &c.apical), ("basal", &c.basal)] {
        for &(x, y) in pts.iter() {
            s += &format!("{name},{},{}\n", 6.5 * x, 6.5 * y + noise * gauss());
        }
    }
    s
}

/// A relaxed tissue well past threshold (Gamma = 4, Delta = 0.5, N = 20 at three
/// times eps_c): its parameters, eps_c and state.
fn well_past_threshold() -> (Params, f64, crate::tissue::Tissue) {
    past_threshold(4.0, 0.5, 20, 3.0)
}

/// The relaxed tissue of (Gamma, Delta, N) at `times` eps_c: its parameters,
/// eps_c and state.
fn past_threshold(
    gamma: f64,
    delta: f64,
    n: usize,
    times: f64,
) -> (Params, f64, crate::tissue::Tissue) {
    let base = Params {
        gamma,
        delta,
        ..Params::new(n)
    };
    let ec = crate::stability::threshold(&base, 1, None).unwrap().eps_c;
    let truth = Params {
        strain: times * ec,
        ..base
    };
    (truth, ec, nonlinear::relaxed(&truth).unwrap())
}

#[test]
fn nonlinear_round_trip_from_an_image_in_microns_and_the_linear_bias() {
    let (_, ec, t) = well_past_threshold();
    let csv = image_of(&t, 0.01, 7);
    let c = crate::measure::Contours::parse(&csv, "image.csv".as_ref()).unwrap();
    let m = crate::measure::measure(&c, crate::measure::Unit::Cells(40)).unwrap();
    let file = m.to_toml("image.csv", "um");
    let fit = "[fit]\ngamma = [2.5, 6.0]\ndelta = [0.0, 1.2]\n";
    let r = Problem::parse(
        &format!("{file}\n{fit}[options]\nmodel = \"nonlinear\"\n"),
        "m.toml",
    )
    .unwrap()
    .solve()
    .unwrap();
    eprintln!("nonlinear: {:?} residuals {:?}", r.estimates, r.residuals);
    for (name, v) in [("gamma", 4.0), ("delta", 0.5)] {
        let e = &r.estimates[name];
        assert!(
            (e.value - v).abs() <= 2.0 * e.std_error.unwrap(),
            "{name}: {e:?}"
        );
    }
    let strain = r.estimates["strain"].value;
    assert!(
        (strain / (3.0 * ec) - 1.0).abs() < 0.05,
        "strain {strain} vs {}",
        3.0 * ec
    );
    // the linear model on the same image (its amplitude dropped, the length one
    // wavelength): the mode of the flat state is not the relaxed shape
    let lin = file
        .lines()
        .filter(|l| !l.starts_with("amplitude"))
        .collect::<Vec<_>>()
        .join("\n")
        .replace(
            "[image]",
            &format!(
                "length = {{ value = {}, sigma = 0.01 }}\n[image]",
                m.wavelength.value
            ),
        );
    let l = Problem::parse(&format!("{lin}\n{fit}"), "m.toml")
        .unwrap()
        .solve()
        .unwrap();
    eprintln!("linear: {:?}", l.estimates);
    // its thickness and tau are the flat mode's: Gamma comes out many standard errors off
    let g = &l.estimates["gamma"];
    assert!(
        (g.value - 4.0).abs() > 5.0 * g.std_error.unwrap(),
        "the linear model shows no bias: {l:?}"
    );
}

#[test]
fn implicit_derivatives_of_the_relaxed_shape_agree_with_relaxations() {
    // three times eps_c, and far past threshold in a thinner tissue (Gamma = 6,
    // 15 eps_c, strain 0.12), where the thickness's nearest points had jumped
    // between minima of the distance (derivatives 1e2-1e8 off, infer rank 1)
    let (truth, ec, t) = well_past_threshold();
    let (far, _, far_t) = past_threshold(6.0, 0.5, 24, 15.0);
    for (truth, t) in [(truth, t), (far, far_t)] {
        // the implicit derivatives with the fit's steps, the check with 100 times larger
        let steps: Vec<(&str, f64, f64)> = vec![
            ("gamma", truth.gamma, 1e-5),
            ("delta", truth.delta, 1e-5),
            ("strain", truth.strain, 1e-8 * (truth.strain / ec)),
        ];
        let j = nonlinear::jacobian(&truth, &t, &steps).unwrap();
        for (k, &(name, v, h)) in steps.iter().enumerate() {
            // (the relaxations' own noise, ~1e-7 on an observable, sets the step)
            let h = 100.0 * h;
            // the check: two more certified relaxations, a central difference
            let (mut a, mut b) = (truth, truth);
            a.set_real(name, v + h).unwrap();
            b.set_real(name, v - h).unwrap();
            let oa = nonlinear::observe(&nonlinear::relaxed(&a).unwrap()).unwrap();
            let ob = nonlinear::observe(&nonlinear::relaxed(&b).unwrap()).unwrap();
            for i in nonlinear::OBSERVED {
                let fd = (oa[i] - ob[i]) / (2.0 * h);
                assert!(
                    (j[k][i] - fd).abs() <= 2e-3 * fd.abs() + 1e-4,
                    "Gamma {}, parameter {k}, {}: implicit {} vs relaxations {fd}",
                    truth.gamma,
                    i.name(),
                    j[k][i]
                );
            }
        }
    }
}
#[test]
fn implicit_derivatives_on_a_non_local_stroma_agree_with_relaxations() {
    // the implicit solve's Hessian must hold the stroma's circulant block, as the
    // gradient it differences does (without it d wavelength / dK was 14 % off on the half-space)
    for stroma in [
        crate::params::Stroma::HalfSpace,
        crate::params::Stroma::Layer {
            depth: 1.0,
            poisson: 0.3,
        },
    ] {
        let base = Params {
            delta: 0.5,
            stroma,
            stroma_modulus: 0.05,
            ..Params::new(20)
        };
        let ec = crate::stability::threshold(&base, 1, None).unwrap().eps_c;
        let truth = Params {
            strain: 3.0 * ec,
            ..base
        };
        let t = nonlinear::relaxed(&truth).unwrap();
        let steps: Vec<(&str, f64, f64)> = vec![
            ("stroma_modulus", truth.stroma_modulus, 1e-6),
            ("gamma", truth.gamma, 1e-5),
        ];
        let j = nonlinear::jacobian(&truth, &t, &steps).unwrap();
        for (k, &(name, v, h)) in steps.iter().enumerate() {
            let h = 100.0 * h;
            let (mut a, mut b) = (truth, truth);
            a.set_real(name, v + h).unwrap();
            b.set_real(name, v - h).unwrap();
            let oa = nonlinear::observe(&nonlinear::relaxed(&a).unwrap()).unwrap();
            let ob = nonlinear::observe(&nonlinear::relaxed(&b).unwrap()).unwrap();
            for i in nonlinear::OBSERVED {
                let fd = (oa[i] - ob[i]) / (2.0 * h);
                // the measured wavelength depends weakly on the wrinkle's phase
                // against the cells, a near-symmetry (eigenvalue ~1e-10 on the
                // layer; the implicit derivative with and without that mode 0.0342
                // and 0.0360 against the relaxations' 0.0348): its small derivative
                // in K is uncertain by a few per cent
                let rel = if i == WL { 5e-2 } else { 2e-3 };
                assert!(
                    (j[k][i] - fd).abs() <= rel * fd.abs() + 1e-4,
                    "{stroma:?}, {name}, {}: implicit {} vs relaxations {fd}",
                    i.name(),
                    j[k][i]
                );
            }
        }
    }
}

#[test]
fn a_buckled_tissues_wavelength_is_its_length() {
    let p = Params {
        gamma: 4.08,
        delta: 1.0,
        ..Params::new(20)
    };
    let pr = predict(&p, Some(9.67032)).unwrap();
    assert_eq!(pr.regime, crate::stability::Regime::Buckling);
    assert!((pr.values[WL] - 9.67032).abs() < 1e-12, "{:?}", pr.values);
}

#[test]
fn the_linear_model_leaves_a_measured_amplitude_aside_and_says_so() {
    let text = "[measured]\nwavelength = { value = 9.81, sigma = 0.1 }\nthickness = { value = 2.105, sigma = 0.02 }\n\
                tau = { value = -0.133, sigma = 0.005 }\namplitude = { value = 0.2, sigma = 0.01 }\n\
                [fit]\ndelta = [1.45, 2.5]\ngamma = [2.0, 8.0]\n";
    let r = Problem::parse(text, "m.toml").unwrap().solve().unwrap();
    assert_eq!(r.unused.len(), 1);
    assert!(r.unused[0].starts_with("amplitude"));
    assert!(!r.residuals.contains_key("amplitude"));
}

#[test]
fn nonlinear_round_trips_far_past_threshold_in_other_boxes_and_far_from_the_start() {
    // (Gamma, Delta, N, strain in units of |eps_c| past eps_c, Delta's bounds); the
    // fit starts at Gamma from the thickness and the box of its cells, so Gamma = 6,
    // 8 or 2.5 and 20 eps_c need the box fitted as well: with the box fixed at the
    // start's, the wavelength is 550 sigma off, and the 20 eps_c case ends at a
    // box of 17 cells for 20
    for (gamma, delta, n, past, lo, hi) in [
        (4.0, 0.5, 20, 9.0, 0.0, 1.2),
        (4.0, 1.6, 12, 2.0, 1.0, 2.5),
        (4.0, 0.0, 40, 4.0, -0.5, 0.5),
        (6.0, 0.5, 24, 2.0, 0.0, 2.0),
        (2.5, 0.5, 16, 2.0, 0.0, 2.0),
        (4.0, 0.5, 20, 19.0, 0.0, 2.0),
    ] {
        let base = Params {
            gamma,
            delta,
            ..Params::new(n)
        };
        let ec = crate::stability::threshold(&base, 1, None).unwrap().eps_c;
        let truth = Params {
            strain: ec + past * ec.abs(),
            ..base
        };
        let t = nonlinear::relaxed(&truth).unwrap();
        let c =
            crate::measure::Contours::parse(&image_of(&t, 0.01, 3), "image.csv".as_ref()).unwrap();
        let m = crate::measure::measure(&c, crate::measure::Unit::Cells(2 * n)).unwrap();
        let text = format!(
            "{}\n[fit]\ngamma = [2.0, 9.0]\ndelta = [{lo}, {hi}]\n[options]\nmodel = \"nonlinear\"\n",
            m.to_toml("image.csv", "um")
        );
        let r = Problem::parse(&text, "m.toml").unwrap().solve().unwrap();
        for (name, v) in [("gamma", gamma), ("delta", delta), ("strain", truth.strain)] {
            let e = &r.estimates[name];
            assert!(
                (e.value - v).abs() <= 2.5 * e.std_error.unwrap(),
                "Gamma {gamma}, Delta {delta}, N {n}: {name} {e:?}, truth {v}"
            );
        }
    }
}

#[test]
fn an_images_amplitude_is_the_amplitude_relax_reports() {
    // docs/model.md: the image's |Y| and the relaxed shape's are one observable (a
    // first version of measure reported half of relax's: the complex Fourier
    // coefficient of A cos, A / 2)
    for past in [3.0, 20.0] {
        let (base, ec, _) = well_past_threshold();
        let p = Params {
            strain: past * ec,
            ..base
        };
        let r = crate::continuation::relax_from_flat(&p, &Default::default()).unwrap();
        let c = crate::measure::Contours::parse(&image_of(&r.tissue, 0.0, 1), "i.csv".as_ref())
            .unwrap();
        let m = crate::measure::measure(&c, crate::measure::Unit::Cells(40)).unwrap();
        let rel = m.amplitude.value / r.amplitude - 1.0;
        eprintln!(
            "{past} eps_c: measure {} relax {} ({rel:+.2e})",
            m.amplitude.value, r.amplitude
        );
        assert!(
            rel.abs() < 0.02,
            "{past} eps_c: measure {} relax {}",
            m.amplitude.value,
            r.amplitude
        );
    }
}
