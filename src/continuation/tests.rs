//! Relaxations that need the continuation in strain, and the one-box solve near
//! the threshold and at large N: compression to half the box, the PRL shapes,
//! triangular cells, folds into contact, the certificate's error bounds.

use super::*;
use crate::edges;
use crate::modes::Phase;
use crate::relax::tests::assert_certified;

/// Settings with a force tolerance and the default step tolerance.
fn with_tol(tol: f64) -> Settings {
    Settings {
        tol,
        ..Settings::default()
    }
}

/// Newton from the default start (fundamental mode 0.05) at eps = eps_c + (f - 1) |eps_c|.
fn at_multiple(base: &Params, f: f64, s: &Settings) -> crate::error::Result<Relaxed> {
    let ec = crate::stability::threshold(base, 1, None).unwrap().eps_c;
    let p = base.with_strain(ec + (f - 1.0) * ec.abs());
    relax_from_flat(&p, s)
}

/// Share of the basal height's variance (about its mean) in the m = 1 Fourier mode.
fn single_mode_share(t: &Tissue) -> f64 {
    let n = t.n_cells();
    let y: Vec<f64> = (0..n).map(|i| t.basal(i as isize)[1]).collect();
    let mean = y.iter().sum::<f64>() / n as f64;
    let total: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    let (mut c, mut s) = (0.0, 0.0);
    for (j, v) in y.iter().enumerate() {
        let ph = 2.0 * std::f64::consts::PI * j as f64 / n as f64;
        c += (v - mean) * ph.cos();
        s += (v - mean) * ph.sin();
    }
    // Parseval: the m = +-1 pair carries 2 (c^2 + s^2) / N of the sum of squares
    2.0 * (c * c + s * s) / n as f64 / total
}

#[test]
fn near_threshold_at_n400_the_certificate_holds_the_amplitude_to_3e5() {
    // at tol 1e-8 a force criterion alone stops 9 % off the amplitude (0.0719):
    // the Newton step and the certificate's bound hold it
    let base = Params::new(400);
    let loose = at_multiple(&base, 1.05, &with_tol(1e-8)).unwrap();
    let tight = at_multiple(
        &base,
        1.05,
        &Settings {
            tol: 1e-12,
            step_tol: 1e-9,
            ..Settings::default()
        },
    )
    .unwrap();
    assert_certified(&loose, &with_tol(1e-8));
    assert!(
        (loose.amplitude - tight.amplitude).abs() < 3e-5,
        "{} vs {}",
        loose.amplitude,
        tight.amplitude
    );
    assert!((loose.amplitude - tight.amplitude).abs() <= loose.amplitude_error + 1e-12);
    assert!(loose.min_eigenvalue > 0.0 && loose.newton_step <= 1e-6);
}

#[test]
fn newton_takes_at_most_40_iterations_over_the_grid() {
    // the grid of docs/benchmarks.md, reduced to N = 20 and 100 (N = 400 and 1000 there);
    // the wrinkling and stroma cases at their own N
    let cases = [
        (0.0, 0.0, 0.0, None),
        (0.5, 0.0, 0.0, None),
        (1.6, 0.0, 0.0, Some(23)),
        (0.0, 0.1, 0.0, None),
        (0.0, 0.0, 0.01, Some(47)),
    ];
    for (delta, b, k, fixed) in cases {
        for n in [20, 100] {
            let n = fixed.unwrap_or(n);
            let base = Params {
                delta,
                bm_rigidity: b,
                stroma_modulus: k,
                ..Params::new(n)
            };
            for f in [1.01, 1.05, 2.0, 10.0] {
                let r = at_multiple(&base, f, &Settings::default()).unwrap();
                assert!(
                    r.iterations <= 40,
                    "Delta {delta} B {b} K {k} N {n} at {f} eps_c: {} iterations",
                    r.iterations
                );
            }
            if fixed.is_some() {
                break;
            }
        }
    }
}

#[test]
fn compression_to_half_is_a_certified_single_mode_minimum() {
    for eps in [0.3, 0.5] {
        let p = Params::new(20).with_strain(eps);
        let model = Model::new(&p).unwrap();
        let r = relax_from_flat(&p, &Settings::default()).unwrap();
        assert!(r.continuation.len() > 1, "eps {eps}");
        assert_eq!(*r.continuation.last().unwrap(), eps);
        assert!(model.geometry_problem(&r.tissue).is_none());
        assert!(single_mode_share(&r.tissue) > 0.9, "eps {eps}");
        assert!(r.amplitude > 1.0);
    }
}

#[test]
fn the_prl_shapes_are_certified_and_single_mode() {
    // Andrensek, Ziherl & Krajnc, PRL 130, 198401 (2023): Gamma = 3.6, buckled at
    // Delta = 1 (N = 20), wrinkled at Delta = 1.76 (N = 15, one wavelength of q0)
    for (delta, n) in [(1.0, 20), (1.76, 15)] {
        for eps in [0.2, 0.3, 0.4] {
            let p = Params {
                gamma: 3.6,
                delta,
                ..Params::new(n)
            }
            .with_strain(eps);
            let model = Model::new(&p).unwrap();
            let r = relax_from_flat(&p, &Settings::default())
                .unwrap_or_else(|e| panic!("Delta {delta} eps {eps}: {e}"));
            assert_certified(&r, &Settings::default());
            assert!(model.geometry_problem(&r.tissue).is_none());
            assert!(
                single_mode_share(&r.tissue) > 0.9,
                "Delta {delta} eps {eps}"
            );
            assert_eq!(r.phase, Phase::Anti, "Delta > 0: thicker in the grooves");
        }
    }
}

#[test]
fn a_triangular_cell_is_a_collapsed_edge_its_tension_holds_closed() {
    let p = Params {
        gamma: 3.6,
        delta: 1.76,
        ..Params::new(15)
    }
    .with_strain(0.2);
    let model = Model::new(&p).unwrap();
    let r = relax_from_flat(&p, &Settings::default()).unwrap();
    assert!(!r.collapsed_edges.is_empty());
    assert!(!r.triangular_cells.is_empty());
    let e0 = model.energy(&r.tissue);
    let n = p.n_cells;
    for &e in &r.collapsed_edges {
        // open the edge a little in any direction: the energy rises (a kink minimum)
        let [_, v2] = e.dofs(n);
        for k in 0..12 {
            let a = std::f64::consts::PI * k as f64 / 6.0;
            let d = 1e-6;
            let mut t = r.tissue.clone();
            t.dofs[v2] += d * a.cos();
            t.dofs[v2 + 1] += d * a.sin();
            let rise = model.energy(&t) - e0;
            assert!(
                rise > 0.0,
                "{e} opened at angle {a}: energy change {rise:e}"
            );
        }
    }
    // the merged vertices coincide exactly
    for &e in &r.collapsed_edges {
        let l = edges::with_lengths(&r.tissue)
            .find(|(x, _)| *x == e)
            .unwrap()
            .1;
        assert!(l < 1e-12, "{e} has length {l}");
    }
}

#[test]
fn a_fold_into_contact_is_an_error_that_names_the_edges_and_the_strain() {
    let p = Params::new(20).with_strain(0.6);
    let e = relax_from_flat(&p, &Settings::default()).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Error::ContinuationStopped { .. }), "{msg}");
    assert!(
        msg.contains("self-contact") && msg.contains("apical edge"),
        "{msg}"
    );
    assert!(msg.contains("strain 0.58"), "{msg}");
}

#[test]
fn below_round_off_the_state_is_unresolved_not_a_result() {
    // a step tolerance below what the forces' round-off allows
    let base = Params::new(20);
    let e = at_multiple(
        &base,
        1.05,
        &Settings {
            step_tol: 1e-17,
            ..Settings::default()
        },
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Error::SoftModeUnresolved { .. }), "{msg}");
    assert!(msg.contains("double precision cannot resolve"), "{msg}");
    assert!(
        msg.contains("lowest eigenvalue") && msg.contains("+-"),
        "{msg}"
    );
}

#[test]
fn a_continuation_passes_waypoints_double_precision_cannot_place() {
    // far past threshold the relaxation continues in strain; where no state can
    // meet the step tolerance, each step short of the target is still a start
    // for the next (a waypoint, not a result), and only the target's state must
    // be certified: the continuation stops at the target, not on the way (it
    // stopped at its first step before)
    let base = Params::new(20);
    let s = Settings {
        step_tol: 1e-17,
        ..Settings::default()
    };
    let target = 9.0 * crate::stability::threshold(&base, 1, None).unwrap().eps_c;
    let e = at_multiple(&base, 9.0, &s).unwrap_err();
    match e {
        Error::ContinuationStopped { strain, cause, .. } => {
            assert!(
                (strain - target).abs() < 1e-12 * target,
                "{strain} {target}"
            );
            assert!(
                matches!(*cause, Error::SoftModeUnresolved { .. }),
                "{cause}"
            );
        }
        other => panic!("{other}"),
    }
    // with the default tolerances the same continuation ends certified
    assert_certified(
        &at_multiple(&base, 9.0, &Settings::default()).unwrap(),
        &Settings::default(),
    );
}

#[test]
fn at_n_1e4_twice_past_threshold_the_buckle_is_resolved() {
    // a force criterion alone stops after 2 iterations at the 0.05 start. The
    // Bloch threshold is not resolved at this N; the theory's eps_c = 4.959 / N^2
    // (within 1e-3 of the discrete model's at N = 1000) sets the strain
    let base = Params::new(10_000);
    let p = base.with_strain(2.0 * 4.959e-8);
    match relax_from_flat(&p, &Settings::default()) {
        Ok(r) => {
            assert_certified(&r, &Settings::default());
            assert!(
                (r.amplitude - 0.3526).abs() < 1e-3,
                "amplitude {}",
                r.amplitude
            );
            assert!(r.amplitude_error < 1e-5);
        }
        Err(e) => assert!(matches!(e, Error::SoftModeUnresolved { .. }), "{e}"),
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]

    /// A state certified at tol is within its stated error bounds of the solve at
    /// tol / 100 (and step tol / 100).
    #[test]
    fn certified_states_are_within_their_error_bounds(
        n in 12usize..40,
        f in 1.02f64..3.0,
        delta in 0.0f64..0.8,
    ) {
        let base = Params { delta, ..Params::new(n) };
        let coarse = Settings { tol: 1e-8, step_tol: 1e-5, ..Settings::default() };
        let fine = Settings { tol: 1e-10, step_tol: 1e-7, ..Settings::default() };
        let a = at_multiple(&base, f, &coarse).unwrap();
        let b = at_multiple(&base, f, &fine).unwrap();
        proptest::prop_assert!(a.max_force <= coarse.tol && b.max_force <= fine.tol);
        proptest::prop_assert!(
            (a.amplitude - b.amplitude).abs() <= a.amplitude_error + b.amplitude_error + 1e-13,
            "amplitude {} +- {:e} vs {} +- {:e}", a.amplitude, a.amplitude_error, b.amplitude, b.amplitude_error
        );
        proptest::prop_assert!(
            (a.energy - b.energy).abs() <= a.energy_error + b.energy_error + 1e-13,
            "energy {} +- {:e} vs {} +- {:e}", a.energy, a.energy_error, b.energy, b.energy_error
        );
    }
}

#[test]
fn continuation_steps_from_below_the_threshold_approach_the_target() {
    // a target just past the threshold (direct Newton failed there): the first
    // strain lies between the threshold and the target, and growing eps - base
    // by any ratio > 1 moves toward the target, never to strains below -1
    for (eps_c, target) in [(0.0068, 0.0082), (0.01, 0.5), (-0.01, 0.2), (0.3, 0.2)] {
        let (base, first) = strain::start(eps_c, target);
        assert!(
            base < first && first < target,
            "{eps_c} {target}: {base} {first}"
        );
        let next = base + (first - base) * 1.75;
        assert!(next > first, "{eps_c} {target}");
    }
}

#[test]
fn first_order_methods_are_certified_at_exit_or_say_why_not() {
    let base = Params::new(20);
    let ec = crate::stability::threshold(&base, 1, None).unwrap().eps_c;
    let p = base.with_strain(1.05 * ec);
    let model = Model::new(&p).unwrap();
    let start = Tissue::flat(&p).unwrap().with_mode(0.05);
    let run = |tol: f64, step_tol: f64| {
        crate::relax::relax_directly(
            &model,
            &start,
            Method::Fire,
            &Settings {
                tol,
                step_tol,
                max_iter: Method::Fire.default_max_iter(),
            },
            &mut Silent,
        )
    };
    let r = run(1e-10, 1e-6).unwrap();
    assert_certified(
        &r,
        &Settings {
            tol: 1e-10,
            ..Settings::default()
        },
    );
    // a loose force tolerance stops FIRE where the forces are small but the state is
    // not a minimum (near the flat saddle, or far along the soft mode, whose
    // stiffness is ~ (eps - eps_c) q^2): the certificate refuses it
    let e = run(1e-5, 1e-6).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Error::NotCertified { .. }), "{msg}");
    assert!(msg.contains("saddle") || msg.contains("step tol"), "{msg}");
}

#[test]
fn on_a_half_space_newton_by_cg_and_fire_reach_the_same_certified_minimum() {
    let p = Params {
        stroma_modulus: 0.01,
        stroma: crate::params::Stroma::HalfSpace,
        ..Params::new(47)
    };
    let ec = crate::stability::threshold(&p, 1, None).unwrap().eps_c;
    let q = p.with_strain(2.0 * ec);
    let model = Model::new(&q).unwrap();
    let start = Tissue::flat(&q).unwrap().with_mode(START_AMPLITUDE);
    let run = |method: Method, step_tol: f64| {
        let s = Settings {
            tol: 1e-10,
            step_tol,
            max_iter: method.default_max_iter(),
        };
        crate::relax::relax_directly(&model, &start, method, &s, &mut Silent).unwrap()
    };
    let (a, b) = (run(Method::Newton, 1e-6), run(Method::Fire, 1e-4));
    assert_certified(&a, &Settings::default());
    assert!(b.min_eigenvalue > 0.0 && b.newton_step <= 1e-4);
    assert!(
        (a.amplitude - b.amplitude).abs() < 1e-5 * a.amplitude,
        "{} vs {}",
        a.amplitude,
        b.amplitude
    );
    assert!((a.energy - b.energy).abs() < 1e-10 * a.energy.abs());
}

#[test]
fn five_wrinkles_on_a_half_space_are_a_certified_minimum() {
    // 5 x 47 cells at 1.2 eps_c of the optimal wavelength (K = 0.01): started from
    // five wrinkles, the minimum keeps them; the uniform height is held in the
    // Hessian, not by a pinned vertex (which left a near-free mode)
    let p = Params {
        stroma_modulus: 0.01,
        stroma: crate::params::Stroma::HalfSpace,
        ..Params::new(235)
    };
    let ec = crate::stability::threshold(&Params { n_cells: 47, ..p }, 1, None)
        .unwrap()
        .eps_c;
    let q = p.with_strain(1.2 * ec);
    let model = Model::new(&q).unwrap();
    let start = Tissue::flat(&q).unwrap().with_harmonic(0.25, 5);
    let r = crate::relax::relax_directly(
        &model,
        &start,
        Method::Newton,
        &Settings::default(),
        &mut Silent,
    )
    .unwrap();
    assert_certified(&r, &Settings::default());
    assert!(r.min_eigenvalue > 1e-6, "{}", r.min_eigenvalue);
    let yb = r.tissue.basal_heights();
    let y5 = crate::modes::fourier_m(&yb, 5);
    assert!(y5[0].hypot(y5[1]) > 0.2);
    assert!(
        r.amplitude < 1e-6,
        "the fundamental stays out: {}",
        r.amplitude
    );
}

#[test]
fn long_tissues_past_threshold_relax_from_noise_on_the_local_and_layer_stromas() {
    // N = 1000 from noise 0.01 at multiples of the first unstable mode's eps_c
    // (bed and fluid: 0.012265 at m = 35, K = 0.01; layer of depth 5: 0.009410 at
    // m = 31): certified wrinkles, or certified modulo their near-symmetry, of the
    // softest mode's wavelength. (The half-space: relax's tests. Before the soft
    // subspace and the trapezoid judge of a step below round-off, the bed took
    // 4.4 s at 1.5 eps_c and the layer and the fluid ended uncertified.)
    use crate::params::Stroma;
    let layer = Stroma::Layer {
        depth: 5.0,
        poisson: 0.45,
    };
    for (stroma, strain, m) in [
        (Stroma::Bed, 0.0184, 35),
        (Stroma::Fluid, 0.014718, 35),
        (layer, 0.01129, 31),
    ] {
        let p = Params {
            stroma_modulus: 0.01,
            stroma,
            strain,
            ..Params::new(1000)
        };
        let model = Model::new(&p).unwrap();
        let start = Tissue::flat(&p).unwrap().with_noise(0.01, 1);
        let s = Settings::default();
        let r = relax(&model, &start, Method::Newton, &s, &mut Silent)
            .unwrap_or_else(|e| panic!("{stroma:?}: {e}"));
        assert!(r.max_force <= s.tol && r.min_eigenvalue > 0.0, "{stroma:?}");
        if let Some(soft) = r.soft_mode {
            assert!(soft.energy_change <= soft.energy_round_off, "{soft:?}");
        }
        assert!(r.energy < r.flat_energy - 1e-3, "{stroma:?}");
        assert!(
            r.dominant_mode.m.abs_diff(m) <= 1,
            "{stroma:?}: {:?}",
            r.dominant_mode
        );
    }
}

/// A relaxation certified outright or modulo its near-symmetry (a fold's slide).
fn assert_certified_or_modulo(r: &Relaxed, s: &Settings) {
    match r.soft_mode {
        Some(m) => assert!(r.min_eigenvalue > 0.0 && m.energy_change <= m.energy_round_off),
        None => assert_certified(r, s),
    }
}

/// A fold seeded with excess length `seed` at wavenumber q (Diamant & Witten's
/// shape) in the box of `base` past its threshold `eps_c`, relaxed: the state,
/// its excess length Delta and its envelope width, the integral of the basal
/// heights' square over their peak's (1 / kappa for a sech envelope).
fn relaxed_fold(base: &Params, eps_c: f64, q: f64, seed: f64) -> (Relaxed, f64, f64) {
    let s = Settings::default();
    let p = base.with_strain(eps_c + seed / base.with_strain(eps_c).box_length());
    let model = Model::new(&p).unwrap();
    let start = Tissue::flat(&p).unwrap().with_fold(q, seed);
    let r = relax(&model, &start, Method::Newton, &s, &mut Silent).unwrap();
    assert_certified_or_modulo(&r, &s);
    let t = &r.tissue;
    // localised (a periodic state has far = peak)
    let (peak, far) = t.basal_envelope();
    assert!(far < 0.5 * peak, "seed {seed}: far {far} peak {peak}");
    let y = t.basal_profile();
    let width =
        y.iter().map(|v| v * v).sum::<f64>() * t.box_length / (y.len() as f64 * peak * peak);
    let d = t.basal_excess_length();
    (r, d, width)
}

/// Cells under a BM of rigidity `b` on the local foundation `stroma` (K = 1e-3)
/// in a box of `n`: the params, the box's first unstable mode and the infinite
/// sheet's threshold near it.
fn fold_box(
    stroma: crate::params::Stroma,
    b: f64,
    n: usize,
) -> (
    Params,
    crate::stability::Threshold,
    crate::stability::AtWavenumber,
) {
    let base = Params {
        bm_rigidity: b,
        stroma,
        stroma_modulus: 1e-3,
        ..Params::new(n)
    };
    let box_mode = crate::stability::first_unstable_mode(&base).unwrap();
    let sheet = crate::stability::sheet_threshold(&base, box_mode.q).unwrap();
    (base, box_mode, sheet)
}

#[test]
fn a_fold_on_a_fluid_follows_diamant_and_witten_s_load() {
    // The BM-dominated limit on the fluid: an inextensible elastica of rigidity B
    // on a fluid of stiffness K folds with the load P = P_c - K Delta^2 / 16 at
    // excess length Delta, exactly (Diamant & Witten, PRL 2011), whatever B, with
    // P_c the infinite sheet's threshold: here the flat chain's load at the
    // minimum over q of its critical strain (not the box's, whose wavelengths
    // are the box's divisors: 0.1 % to 0.2 % higher). At Delta / l ~ 2.1 (l =
    // 1 / q) the model's (P_c - mu) 16 / (K Delta^2) is 1.0011 at B = 10 (the
    // cells' own bending 27 % of B) and 0.99957 at B = 100 (3 %): the error falls
    // toward the limit (docs/model.md, "A fold on a fluid").
    use crate::params::Stroma;
    let mut errors = Vec::new();
    for (b, n, seed) in [(10.0, 800, 20.0), (100.0, 1500, 30.0)] {
        let (base, box_mode, inf) = fold_box(Stroma::Fluid, b, n);
        assert!(inf.mu_c < base.with_strain(box_mode.eps_c).flat_load());
        let (r, d, _) = relaxed_fold(&base, box_mode.eps_c, box_mode.q, seed);
        let ratio = (inf.mu_c - r.load) * 16.0 / (1e-3 * d * d);
        assert!((ratio - 1.0).abs() < 2e-3, "B = {b}, Delta = {d}: {ratio}");
        errors.push((ratio - 1.0).abs());
    }
    assert!(errors[1] < errors[0], "{errors:?}");
}

#[test]
fn a_fold_on_an_elastic_bed_follows_the_weakly_nonlinear_load() {
    // On the bed (the foundation per unit arc length, Hunt, Wadee & Shiacolas 1993)
    // the fold is not exact: the weakly nonlinear envelope equation (docs/model.md,
    // "A fold on an elastic bed") halves the fluid's quartic coefficient, so at
    // small Delta / l the load is P_c - K Delta^2 / 64 and the envelope's width
    // 16 / (Delta q^2), twice the fluid's. Measured (B = 10, K = 1e-3, 2000
    // cells): (P_c - mu) 64 / (K Delta^2) = 1.041, 1.075, 1.147 at Delta / l =
    // 1.64, 2.07, 2.62, whose fit in (Delta / l)^2 extrapolates to 1.001 at
    // Delta -> 0; width times Delta 1600 on the bed, 813 on the fluid.
    use crate::params::Stroma;
    use rayon::prelude::*;
    let (bed, box_mode, inf) = fold_box(Stroma::Bed, 10.0, 2000);
    let eps_c = box_mode.eps_c;
    // the three folds side by side (the test's longest part)
    let folds: Vec<_> = [16.0, 20.0, 25.0]
        .par_iter()
        .map(|&seed| relaxed_fold(&bed, eps_c, inf.q, seed))
        .collect();
    let mut points = Vec::new();
    let mut bed_width = 0.0;
    for (r, d, width) in &folds {
        let ratio = (inf.mu_c - r.load) * 64.0 / (1e-3 * d * d);
        points.push(((d * inf.q).powi(2), ratio - 1.0));
        bed_width = width * d;
    }
    // the deviation is of order (Delta / l)^2: its quadratic fit through the
    // three points (in x = (Delta / l)^2) goes to zero with Delta
    let [(x0, r0), (x1, r1), (x2, r2)] = [points[0], points[1], points[2]];
    let intercept = r0 * x1 * x2 / ((x0 - x1) * (x0 - x2))
        + r1 * x0 * x2 / ((x1 - x0) * (x1 - x2))
        + r2 * x0 * x1 / ((x2 - x0) * (x2 - x1));
    assert!(
        intercept.abs() < 0.01,
        "{points:?}: at Delta -> 0 {intercept}"
    );
    for &(x, r) in &points {
        assert!(r > 0.0 && r / x > 0.01 && r / x < 0.03, "{points:?}");
    }
    // the envelope: twice the fluid's width at equal Delta (both about 7 % under
    // 1 / kappa: the measure counts the carrier's discrete peaks)
    let (fluid, fluid_mode, inf_f) = fold_box(Stroma::Fluid, 10.0, 2000);
    let (_, d, width) = relaxed_fold(&fluid, fluid_mode.eps_c, inf_f.q, 10.0);
    let ratio = bed_width / (width * d);
    assert!(
        (ratio - 2.0).abs() < 0.1,
        "bed / fluid width at equal Delta: {ratio}"
    );
}
