//! The Bloch analysis against the dense Hessian, and the discrete model's
//! thresholds against the paper's closed forms in their asymptotic regimes.
//!
//! Tolerances: at kappa_A = 100 the cells are compressible at O(1/kappa_A), which
//! shifts thresholds by about 0.5 % even as N -> infinity (checked to vanish at
//! kappa_A = 1e4); the continuum forms carry O(q^2) corrections, q = 2 pi/L, and
//! the wrinkling forms are expansions to first order in |Delta| - Delta_c.

use super::*;
use crate::energy::Model;
use crate::theory::{MuForm, Theory};

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

proptest::proptest! {
    /// The real form of a mirror-symmetric block (y dofs times i) has the complex
    /// block's lowest eigenvalue; a block without the symmetry takes the complex path.
    #[test]
    fn the_real_form_of_a_block_keeps_its_lowest_eigenvalue(
        delta in -1.5f64..1.5, bm in 0.0f64..0.5, k in 0.0f64..0.3,
        eps in -0.05f64..0.05, theta in 0.0f64..std::f64::consts::PI,
    ) {
        let p = Params { delta, bm_rigidity: bm, stroma_modulus: k, strain: eps, ..Params::new(20) };
        let h = FlatPieces::new(&p).unwrap().block_theta(theta);
        let want = h.symmetric_eigenvalues().min();
        let scale = h.iter().fold(0.0f64, |m, v| m.max(v.norm()));
        proptest::prop_assert!((lowest_of_block(&h) - want).abs() < 1e-12 * scale);
        // break the symmetry: a real x-y coupling (still Hermitian)
        let mut g = h;
        g[(BX, BY)] += C64::new(0.3 * scale, 0.0);
        g[(BY, BX)] += C64::new(0.3 * scale, 0.0);
        let want = g.symmetric_eigenvalues().min();
        proptest::prop_assert!((lowest_of_block(&g) - want).abs() < 1e-12 * scale);
    }
}

#[test]
fn bloch_blocks_together_hold_the_dense_spectrum() {
    for n in [6usize, 9] {
        let p = Params {
            delta: 0.4,
            bm_rigidity: 0.2,
            stroma_modulus: 0.3,
            strain: 0.01,
            ..Params::new(n)
        };
        let model = Model::new(&p).unwrap();
        let t = Tissue::flat(&p).unwrap();
        let dense = model.hessian_dense(&t.dofs, t.box_length);
        let mut want: Vec<f64> = dense.symmetric_eigenvalues().iter().copied().collect();
        let pieces = FlatPieces::new(&p).unwrap();
        let mut got: Vec<f64> = (0..n).flat_map(|m| pieces.spectrum(m)).collect();
        want.sort_by(f64::total_cmp);
        got.sort_by(f64::total_cmp);
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in want.iter().zip(&got) {
            assert!((a - b).abs() < 1e-10 * scale, "N = {n}: {a} vs {b}");
        }
    }
}

#[test]
fn eps_0_for_the_bare_tissue() {
    for n in [20usize, 40, 80] {
        let p = Params::new(n);
        let t = threshold(&p, 1, None).unwrap();
        let e0 = Theory::new(&p).eps_0(p.theory_length());
        assert!(rel(t.eps_c, e0) < 0.01, "N = {n}: {} vs {e0}", t.eps_c);
        assert!(t.tau.unwrap().abs() < 1e-12 && t.phase == Phase::None);
        // mu_c = 2 h^2 eps_c to leading order
        assert!(rel(t.mu_c, t.mu_c_from_strain) < 0.02);
    }
    // the residual offset is the area term's compliance: it vanishes as kappa_A grows
    let p = Params {
        area_modulus: 1e4,
        ..Params::new(80)
    };
    let t = threshold(&p, 1, None).unwrap();
    assert!(rel(t.eps_c, Theory::new(&p).eps_0(p.theory_length())) < 1e-3);
}

#[test]
fn bm_rigidity_raises_the_threshold_by_one_plus_4b() {
    for b in [0.1, 0.5] {
        let p = Params {
            bm_rigidity: b,
            ..Params::new(40)
        };
        let t = threshold(&p, 1, None).unwrap();
        let th = Theory::new(&p);
        let l = p.theory_length();
        assert!(rel(t.eps_c, th.eps_c_b(l)) < 0.02, "B = {b}");
        // tau^[B] = 4 pi^4 B / L^4: in phase, within 3 %
        assert_eq!(t.phase, Phase::In);
        assert!(
            rel(t.tau.unwrap(), th.tau_b(l)) < 0.03,
            "tau {:?} vs {}",
            t.tau,
            th.tau_b(l)
        );
    }
}

#[test]
fn differential_tension_lowers_the_threshold_by_one_minus_delta_squared_over_2() {
    for d in [0.3, 0.5, -0.5] {
        let p = Params {
            delta: d,
            ..Params::new(40)
        };
        let t = threshold(&p, 1, None).unwrap();
        let th = Theory::new(&p);
        let l = p.theory_length();
        assert!(rel(t.eps_c, th.eps_buck(l)) < 0.015, "Delta = {d}");
        // tau_buck = -pi^2 Delta / L^2 (+ L^-4): anti-phase for Delta > 0
        assert!(
            rel(t.tau.unwrap(), th.tau_buck(l)) < 0.02,
            "tau {:?} vs {}",
            t.tau,
            th.tau_buck(l)
        );
        assert_eq!(t.phase, if d > 0.0 { Phase::Anti } else { Phase::In });
        assert!(t.tau_imag.unwrap().abs() < 1e-10);
    }
}

/// Delta where eps_c of a long box (N = 200, q = 0.06) changes sign, by bisection.
fn zero_strain_delta(b: f64) -> f64 {
    let f = |d: f64| {
        threshold(
            &Params {
                delta: d,
                bm_rigidity: b,
                ..Params::new(200)
            },
            1,
            None,
        )
        .unwrap()
        .eps_c
    };
    let (mut lo, mut hi) = (1.0, 2.5);
    assert!(f(lo) > 0.0 && f(hi) < 0.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    lo
}

#[test]
fn wrinkling_sets_in_at_delta_c() {
    for b in [0.0, 0.1] {
        let dc = crate::theory::delta_c(b);
        let d = zero_strain_delta(b);
        // O(q^2) and O(1/kappa_A) shifts at N = 200
        assert!((d - dc).abs() < 0.02, "B = {b}: {d} vs {dc}");
    }
}

#[test]
fn wrinkling_wavenumber_and_strain_follow_the_closed_forms() {
    // At kappa_A = 100 the area compliance shifts eps_c by about 1e-5, which is
    // 20 % of eps_wrink at Delta = 1.45; at kappa_A = 1e4 it is 100 times smaller and the
    // first-order expansions in |Delta| - Delta_c improve as Delta -> Delta_c.
    let mut last = f64::INFINITY;
    for d in [1.8, 1.6, 1.5] {
        let p = Params {
            delta: d,
            area_modulus: 1e4,
            ..Params::new(20)
        };
        let o = optimum(&p, None).unwrap();
        assert_eq!(o.regime, Regime::Wrinkling);
        let th = Theory::new(&p);
        let q = o.q0_continuous.unwrap();
        assert!(
            rel(q, th.q0_delta_b()) < 0.015,
            "Delta = {d}: q0 {q} vs {}",
            th.q0_delta_b()
        );
        let err = rel(o.eps_c, th.eps_wrink());
        assert!(
            o.eps_c < 0.0 && err < 0.01,
            "Delta = {d}: eps_c {} vs {}",
            o.eps_c,
            th.eps_wrink()
        );
        assert!(err < last, "Delta = {d}: {err} after {last}");
        last = err;
        assert_eq!(o.phase, Phase::Anti);
    }
    // the paper's kappa_A = 100, away from Delta_c
    let p = Params {
        delta: 1.6,
        ..Params::new(20)
    };
    let o = optimum(&p, None).unwrap();
    let th = Theory::new(&p);
    assert!(rel(o.q0_continuous.unwrap(), th.q0_delta_b()) < 0.03);
    assert!(rel(o.eps_c, th.eps_wrink()) < 0.06);
}

#[test]
fn stroma_wavenumber_strain_and_tau_follow_the_small_k_forms() {
    let mut last = f64::INFINITY;
    for k in [1e-2, 1e-3, 1e-4] {
        let p = Params {
            stroma_modulus: k,
            ..Params::new(20)
        };
        let o = optimum(&p, None).unwrap();
        let th = Theory::new(&p);
        let q = o.q0_continuous.unwrap();
        let err = rel(q, th.q0_k()).max(rel(o.eps_c, th.eps_c_k()));
        assert!(
            err < 0.02,
            "K = {k}: q0 {q} vs {}, eps_c {} vs {}",
            th.q0_k(),
            o.eps_c,
            th.eps_c_k()
        );
        assert!(
            rel(o.tau.unwrap(), th.tau_k()) < 0.06,
            "tau {:?} vs {}",
            o.tau,
            th.tau_k()
        );
        assert_eq!(o.phase, Phase::In);
        assert!(err < last);
        last = err;
    }
    // the numerical minimum of the series sits on the SI's exact cubic root
    let th = Theory {
        gamma: 4.0,
        delta: 0.0,
        b: 0.0,
        k: 1e-3,
        a: 1.0,
    };
    assert!(rel(th.q0(MuForm::Series).unwrap().unwrap(), th.q0_k_exact()) < 0.01);
}

#[test]
fn critical_force_does_not_depend_on_thickness_at_fixed_length() {
    // L = N w0 = 10 for each (Gamma, N): h from 1.5 to 3, an Euler plate would change mu_c 8-fold
    let mut mus = Vec::new();
    for (g, n) in [(2.25, 15), (4.0, 20), (6.25, 25), (9.0, 30)] {
        let p = Params {
            gamma: g,
            ..Params::new(n)
        };
        assert!((p.theory_length() - 10.0).abs() < 1e-12);
        let t = threshold(&p, 1, None).unwrap();
        assert!(
            rel(t.mu_c, Theory::new(&p).mu_0(10.0)) < 0.04,
            "Gamma = {g}: {}",
            t.mu_c
        );
        mus.push(t.mu_c);
    }
    let (lo, hi) = mus
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &m| (a.min(m), b.max(m)));
    assert!(hi / lo < 1.03, "{mus:?}");
}

#[test]
fn first_unstable_mode_is_the_box_for_buckling_and_intrinsic_for_wrinkling() {
    let t = first_unstable_mode(&Params::new(40)).unwrap();
    assert_eq!(t.mode, 1);
    let p = Params {
        delta: 1.8,
        ..Params::new(64)
    };
    let t = first_unstable_mode(&p).unwrap();
    // optimum at about 16 cells per wavelength
    assert!((3..=5).contains(&t.mode), "mode {}", t.mode);
}

#[test]
fn threshold_is_a_root_of_the_lowest_eigenvalue() {
    let p = Params {
        delta: 0.7,
        bm_rigidity: 0.1,
        stroma_modulus: 0.05,
        ..Params::new(30)
    };
    let t = threshold(&p, 1, None).unwrap();
    assert!(lowest_eigenvalue(&p, 1, t.eps_c - 1e-6) > 0.0);
    assert!(lowest_eigenvalue(&p, 1, t.eps_c + 1e-6) < 0.0);
    assert!(lowest_eigenvalue(&p, 1, t.eps_c).abs() < 1e-12);
}

#[test]
fn a_threshold_below_the_eigenvalues_round_off_is_refused_not_reported() {
    // at N = 1e4 the soft eigenvalue (~q^4 ~ 1e-13) is below the round-off of the
    // stiff ones (~1e-14 with kA = 100): the root is noise
    let e = crate::stability::critical_strain(&Params::new(10_000), 1, 4.96e-8).unwrap_err();
    assert!(
        matches!(e, crate::error::Error::ThresholdUnresolved { .. }),
        "{e}"
    );
    assert!(e.to_string().contains("not resolved"), "{e}");
    // at N = 1000 it is resolved, and agrees with eps_c N^2 -> 4.959
    let ok = crate::stability::critical_strain(&Params::new(1000), 1, 4.96e-6).unwrap();
    assert!((ok * 1e6 / 4.959 - 1.0).abs() < 2e-3, "{ok}");
}

#[test]
fn the_half_space_threshold_of_the_fundamental_mode_is_winkler_s() {
    use crate::params::Stroma;
    for (n, k) in [(20usize, 0.05), (47, 0.01), (100, 0.1)] {
        let w = Params {
            stroma_modulus: k,
            ..Params::new(n)
        };
        let h = Params {
            stroma: Stroma::HalfSpace,
            ..w
        };
        let (a, b) = (
            threshold(&w, 1, None).unwrap().eps_c,
            threshold(&h, 1, None).unwrap().eps_c,
        );
        // equal to the root finder's tolerance (1e-13 in eps); the eigenvalues at one
        // strain to round-off
        assert!((a / b - 1.0).abs() < 1e-10, "N = {n}: {a} vs {b}");
        let (lw, lh) = (
            lowest_eigenvalue(&w, 1, 0.9 * a),
            lowest_eigenvalue(&h, 1, 0.9 * a),
        );
        // (the block's entries are O(kappa_A) = 100: 1e-14 of them)
        assert!((lw - lh).abs() < 1e-12, "N = {n}: {lw} vs {lh}");
    }
}

#[test]
fn in_a_long_box_on_a_half_space_the_first_mode_has_the_optimal_wavelength() {
    use crate::params::Stroma;
    // K = 0.01: N_opt = 47. A box of 3 x 47 cells goes unstable first in m = 3,
    // at the eps_c of 47 cells and m = 1 (docs/model.md: the Winkler stroma, tuned to
    // the box's fundamental mode, gets this wrong)
    let p = Params {
        stroma_modulus: 0.01,
        stroma: Stroma::HalfSpace,
        ..Params::new(47)
    };
    let opt = optimum(&p, None).unwrap();
    assert_eq!(opt.n_opt, 47);
    let long = first_unstable_mode(&Params { n_cells: 141, ..p }).unwrap();
    assert_eq!(long.mode, 3);
    assert!(
        (long.eps_c / opt.eps_c - 1.0).abs() < 1e-10,
        "{} vs {}",
        long.eps_c,
        opt.eps_c
    );
    let winkler = first_unstable_mode(&Params {
        n_cells: 141,
        stroma: Stroma::Winkler,
        ..p
    })
    .unwrap();
    // the Winkler spring, tuned to the long box's fundamental mode, is 3 times too
    // soft for m = 3: the long box's threshold is far from the optimum's
    assert!(
        (winkler.eps_c / opt.eps_c - 1.0).abs() > 0.2,
        "Winkler: {} vs {}",
        winkler.eps_c,
        opt.eps_c
    );
}

#[test]
fn a_layer_tends_to_the_half_space_when_deep_and_to_winkler_when_shallow() {
    use crate::params::Stroma;
    let base = Params {
        stroma_modulus: 0.05,
        ..Params::new(40)
    };
    let half = threshold(
        &Params {
            stroma: Stroma::HalfSpace,
            ..base
        },
        1,
        None,
    )
    .unwrap()
    .eps_c;
    let layer = |depth: f64| {
        let p = Params {
            stroma: Stroma::Layer {
                depth,
                poisson: 0.3,
            },
            ..base
        };
        threshold(&p, 1, None).unwrap().eps_c
    };
    // deep: q d >> 1, F = 1 + O(e^-2qd)
    let q = base.q1();
    let deep = layer(40.0 / q);
    assert!((deep / half - 1.0).abs() < 1e-12, "{deep} vs {half}");
    // shallow: a Winkler foundation of stiffness 2 K (1 - nu)^2 / ((1 - 2 nu) d), the
    // deviation falling as (q d)^2
    let mut last = f64::INFINITY;
    for qd in [0.2, 0.1, 0.05] {
        let d = qd / q;
        let kw = 2.0 * base.stroma_modulus * 0.49 / (0.4 * d);
        let w = threshold(
            &Params {
                stroma_modulus: kw / q,
                ..base
            },
            1,
            None,
        )
        .unwrap()
        .eps_c;
        let dev = (layer(d) / w - 1.0).abs();
        assert!(dev < 0.3 * last, "q d = {qd}: {dev} after {last}");
        last = dev;
    }
    assert!(last < 1e-3, "{last}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 40, ..Default::default() })]
    /// Bracketing finds the full scan's N_opt and eps_c over random parameters, or
    /// says it fell back to the scan (eps_c(N) not unimodal on its grid).
    #[test]
    fn bracketing_finds_the_scan_s_optimum(
        gamma in 1.5f64..9.0,
        dfrac in -0.8f64..0.8,
        bm in proptest::prop_oneof![proptest::strategy::Just(0.0), 0.0f64..1.0],
        k in proptest::prop_oneof![proptest::strategy::Just(0.0), 1e-3f64..0.3],
        half in proptest::bool::ANY,
    ) {
        let p = Params {
            gamma,
            delta: dfrac * gamma,
            bm_rigidity: bm,
            stroma_modulus: k,
            stroma: if half { crate::params::Stroma::HalfSpace } else { crate::params::Stroma::Winkler },
            ..Params::new(20)
        };
        let (a, b) = (optimum(&p, None).unwrap(), optimum_scan(&p, None).unwrap());
        proptest::prop_assert_eq!(a.n_opt, b.n_opt, "{:?} {:?}", p, a.search);
        proptest::prop_assert_eq!(a.eps_c, b.eps_c);
        proptest::prop_assert_eq!(a.regime, b.regime);
        proptest::prop_assert_eq!(a.q0_continuous, b.q0_continuous);
        // every evaluated point is the scan's own value
        for (n, e) in &a.scan {
            proptest::prop_assert_eq!(Some(e), b.scan.iter().find(|s| s.0 == *n).map(|s| &s.1));
        }
    }
}

#[test]
fn a_function_that_is_not_unimodal_is_detected_and_a_unimodal_one_bracketed() {
    let eval = |f: fn(f64) -> f64| {
        move |ns: &[usize]| -> Result<Vec<(usize, f64)>> {
            Ok(ns.iter().map(|&n| (n, f(n as f64))).collect())
        }
    };
    // two wells, at N = 20 and N = 80: the coarse grid over 3..100 sees both
    let two = eval(|n| ((n - 20.0) * (n - 80.0)).powi(2) + n);
    assert!(bracket_minimum(&two, 3, 100).unwrap().is_none());
    // one well at N = 37.3: found with both neighbours, few evaluations
    let one = eval(|n| (n - 37.3).powi(2));
    let pts = bracket_minimum(&one, 3, 400).unwrap().unwrap();
    let best = pts.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap().0;
    assert_eq!(best, 37);
    assert!(pts.iter().any(|p| p.0 == 36) && pts.iter().any(|p| p.0 == 38));
    assert!(pts.len() < 25, "{} evaluations", pts.len());
    // falling to the end of the range (buckling)
    let down = eval(|n| 1.0 / n);
    let pts = bracket_minimum(&down, 3, 120).unwrap().unwrap();
    assert_eq!(pts.last().unwrap().0, 120);
    assert!(!v_shaped(&[(3, 1.0), (4, 0.5), (5, 0.7), (6, 0.6)]));
    assert!(v_shaped(&[(3, 1.0), (4, 0.5), (5, 0.7), (6, 0.8)]));
}

#[test]
fn the_discrete_model_follows_the_theory_in_its_regimes_and_the_phase_predictions() {
    // buckling with Delta and B: eps_buck and tau_buck at N = 40 (L = 20, q = 0.31)
    let p = Params {
        delta: 0.3,
        bm_rigidity: 0.1,
        ..Params::new(40)
    };
    let t = Theory::new(&p);
    let l = p.theory_length();
    let d = threshold(&p, 1, None).unwrap();
    assert!(rel(d.eps_c, t.eps_buck(l)) < 0.02);
    assert!(
        rel(d.tau.unwrap(), t.tau_buck(l)) < 0.05,
        "{:?} vs {}",
        d.tau,
        t.tau_buck(l)
    );
    // wrinkling: q0 (first order in Delta - Delta_c) within 3 %
    let p = Params {
        delta: 1.6,
        ..Params::new(20)
    };
    let o = optimum(&p, None).unwrap();
    assert!(rel(o.q0_continuous.unwrap(), Theory::new(&p).q0_delta_b()) < 0.03);
    // wrinkling with B: the discrete model follows the SI's exact q0 and the corrected
    // first-order form, not the main text's B > 0 extension
    let dc = crate::theory::delta_c(0.1);
    let p = Params {
        delta: dc + 0.15,
        bm_rigidity: 0.1,
        area_modulus: 1e4,
        ..Params::new(20)
    };
    let o = optimum(&p, None).unwrap();
    let t = Theory::new(&p);
    let q = o.q0_continuous.unwrap();
    assert!(
        rel(q, t.q0_delta_b_exact()) < 0.03,
        "{q} vs {}",
        t.q0_delta_b_exact()
    );
    assert!(rel(q, t.q0_delta_b()) > 0.1);
    // the same for eps_wrink: the printed (1 + 4B) form is off for B > 0, the corrected
    // first-order form follows the model (incompressible cells, Delta - Delta_c = 0.1)
    for b in [0.0, 0.1, 0.3] {
        let dc = crate::theory::delta_c(b);
        let p = Params {
            delta: dc + 0.1,
            bm_rigidity: b,
            area_modulus: 1e4,
            ..Params::new(20)
        };
        let o = optimum(&p, None).unwrap();
        let t = Theory::new(&p);
        assert!(
            rel(o.eps_c, t.eps_wrink_first_order()) < 0.05,
            "B = {b}: {} vs {}",
            o.eps_c,
            t.eps_wrink_first_order()
        );
        if b > 0.0 {
            assert!(
                rel(o.eps_c, t.eps_wrink()) > 0.4,
                "B = {b}: the printed form should be off"
            );
        } else {
            assert!(rel(o.eps_c, t.eps_wrink()) < 0.01);
        }
    }
    // stroma with small Delta and B: q0^[K,Delta,B] within 3 %
    let p = Params {
        delta: 0.2,
        bm_rigidity: 0.05,
        stroma_modulus: 0.01,
        gamma: 3.5,
        ..Params::new(20)
    };
    let o = optimum(&p, None).unwrap();
    assert!(rel(o.q0_continuous.unwrap(), Theory::new(&p).q0_k_delta_b()) < 0.03);
    // phase predictions on both sides of the inversion Delta_i = 2^(-1/3) K^(2/3) = 0.037 (K = 0.01)
    for (delta, want) in [
        (0.0, crate::modes::Phase::In),
        (0.01, crate::modes::Phase::In),
        (0.1, crate::modes::Phase::Anti),
        (0.3, crate::modes::Phase::Anti),
    ] {
        let p = Params {
            delta,
            stroma_modulus: 0.01,
            ..Params::new(20)
        };
        let o = optimum(&p, None).unwrap();
        let pred = Theory::new(&p).predict(p.theory_length());
        assert_eq!(o.phase, want, "Delta = {delta}: discrete");
        assert_eq!(pred.phase, want, "Delta = {delta}: theory");
    }
}

/// The ring's weakly nonlinear coefficient (ring_weakly.rs), against the dense
/// Hessian, the energy along its path and certified relaxations.
mod ring_weakly {
    use crate::energy::RingModel;
    use crate::minimize::{Method, Settings, Silent};
    use crate::params::RingParams;
    use crate::params::{Apical, Params};
    use crate::ring::Ring;
    use crate::stability::Bifurcation;
    use crate::stability::ring::RingControl;
    use crate::stability::ring::ring_threshold;
    use crate::stability::ring_weakly::{ring_weakly_nonlinear, third_and_fourth};
    use crate::theory::ring::circle_radii_at;

    use crate::stability::ring::gel48;

    /// |Y_n|^2 / |c - c_c| of a certified, mirror-tied relaxation at c_c + f |c_c|
    /// past the threshold, from the circle seeded with the mode.
    fn relaxed_slope(r: &RingParams, control: RingControl, cc: f64, mode: usize, f: f64) -> f64 {
        let past = if control == RingControl::Pressure {
            -1.0
        } else {
            1.0
        };
        let d = f * cc.abs();
        let q = control.set(r, cc + past * d);
        let model = RingModel::new(&q).unwrap();
        let radii = circle_radii_at(&q, model.rest_radius()).unwrap();
        let start = Ring::circle(radii, q.cells.n_cells, q.apical)
            .with_mode(0.02 * radii.basal * f.sqrt(), mode);
        let s = Settings {
            tol: 1e-12,
            step_tol: 1e-9,
            ..Settings::default()
        };
        let done = crate::relax::ring::relax_ring_with(
            &model,
            &start,
            Method::Newton,
            &s,
            &mut Silent,
            true,
        )
        .unwrap();
        assert!(done.certificate.min_eigenvalue > 0.0);
        done.ring.harmonic(mode).0.norm_sqr() / d
    }

    #[test]
    fn the_mode_is_null_and_the_correction_solves_the_second_order_equation() {
        // against the dense Hessian of the circle at the threshold (N = 16), in
        // Winkler springs and in an elastic continuum
        let springs = RingParams {
            cells: Params {
                delta: 0.6,
                bm_rigidity: 0.1,
                ..Params::new(16)
            },
            environment_stiffness: 0.02,
            ..RingParams::new(Params::new(16), Apical::Inside)
        };
        let gel = RingParams {
            environment_stiffness: 0.1,
            environment_model: crate::params::EnvironmentModel::Elastic,
            ..springs
        };
        for r in [springs, gel] {
            let t = ring_threshold(&r, RingControl::Pressure).unwrap();
            let cc = t.pressure_c.unwrap();
            let w = ring_weakly_nonlinear(&r, RingControl::Pressure, cc, t.mode).unwrap();
            let at = RingControl::Pressure.set(&r, cc);
            let model = RingModel::new(&at).unwrap();
            let circle = Ring::circle(t.radii, 16, Apical::Inside);
            let dim = circle.dofs.len();
            let mut h = nalgebra::DMatrix::<f64>::zeros(dim, dim);
            model.hessian_entries(&circle.dofs, |i, j, v| h[(i, j)] += v);
            if let Some(d) = model.disc() {
                d.dense_entries(&circle.dofs, |i, j, v| h[(i, j)] += v);
            }
            let phi = nalgebra::DVector::from_column_slice(&w.phi);
            assert!((&h * &phi).norm() < 1e-7, "{}", (&h * &phi).norm());
            let (rr, e4) = third_and_fourth(&model, &circle, &w.phi);
            // r against the second difference of the analytic gradient along phi
            let grad = |t: f64| {
                let x: Vec<f64> = circle
                    .dofs
                    .iter()
                    .zip(&w.phi)
                    .map(|(a, b)| a + t * b)
                    .collect();
                let mut g = vec![0.0; dim];
                model.energy_gradient(&x, &mut g);
                g
            };
            let st = 1e-3;
            let (gp, g0, gm) = (grad(st), grad(0.0), grad(-st));
            let rmax = rr.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for k in 0..dim {
                let fd = (gp[k] - 2.0 * g0[k] + gm[k]) / (st * st);
                assert!(
                    (fd - rr[k]).abs() < 1e-5 * rmax,
                    "r[{k}]: {} vs {fd}",
                    rr[k]
                );
            }
            let psi = nalgebra::DVector::from_column_slice(&w.psi);
            let rv = nalgebra::DVector::from_column_slice(&rr);
            assert!(
                (&h * &psi + &rv * 0.5).norm() < 1e-8 * rv.amax(),
                "{}",
                (&h * &psi + &rv * 0.5).norm()
            );
            // E4 against differences of the energy along phi
            let e = |s: f64| {
                model.energy(&Ring {
                    dofs: circle
                        .dofs
                        .iter()
                        .zip(&w.phi)
                        .map(|(a, b)| a + s * b)
                        .collect(),
                    apical: Apical::Inside,
                })
            };
            let fd = crate::stability::weakly::fourth_difference(e, 2e-2);
            assert!(
                (fd - e4).abs() < 1e-3 * e4.abs().max(1.0),
                "E4 {e4} vs fd {fd}"
            );
        }
    }

    #[test]
    fn the_energy_along_the_second_order_path_is_the_quartic_of_either_sign() {
        // at c_c, x0 + a phi + a^2 psi has E - E0 = g a^4 / 24 + O(a^6): a check of g
        // where relaxations cannot follow (subcritical: no small buckle past c_c)
        let sub = RingParams {
            cells: Params {
                delta: 1.0,
                ..Params::new(40)
            },
            environment_stiffness: 0.1,
            ..RingParams::new(Params::new(40), Apical::Inside)
        };
        let sup = RingParams::new(Params::new(24), Apical::Inside);
        let gel = gel48();
        for (r, control, want) in [
            (sub, RingControl::Strain, Bifurcation::Subcritical),
            (sup, RingControl::Pressure, Bifurcation::Supercritical),
            (gel, RingControl::Strain, Bifurcation::Supercritical),
        ] {
            let t = ring_threshold(&r, control).unwrap();
            let cc = t.pressure_c.or(t.eps_c).unwrap();
            assert_eq!(t.bifurcation, Some(want));
            let w = ring_weakly_nonlinear(&r, control, cc, t.mode).unwrap();
            let at = control.set(&r, cc);
            let model = RingModel::new(&at).unwrap();
            let circle = Ring::circle(t.radii, r.cells.n_cells, r.apical);
            let e = |a: f64| {
                let dofs = (0..circle.dofs.len())
                    .map(|k| circle.dofs[k] + a * w.phi[k] + a * a * w.psi[k])
                    .collect();
                model.energy(&Ring {
                    dofs,
                    apical: r.apical,
                })
            };
            let e0 = e(0.0);
            // (E(a) - E0) / a^4 at two amplitudes, extrapolated in a^2
            let q = |a: f64| (e(a) - e0) / a.powi(4);
            let (a1, a2) = (0.02, 0.04);
            let fit = (4.0 * q(a1) - q(a2)) / 3.0;
            let dev = (24.0 * fit / w.quartic - 1.0).abs();
            assert!(
                dev < 1e-2,
                "{want:?}: 24 fit {} vs g {}",
                24.0 * fit,
                w.quartic
            );
        }
    }

    #[test]
    fn the_slope_agrees_with_certified_relaxations_extrapolated_to_threshold() {
        let deflated = RingParams::new(Params::new(24), Apical::Inside);
        let confined = RingParams {
            cells: Params {
                bm_rigidity: 0.2,
                delta: 0.5,
                ..Params::new(60)
            },
            environment_stiffness: 0.05,
            ..RingParams::new(Params::new(60), Apical::Inside)
        };
        let gel = gel48();
        for (name, r, control) in [
            ("deflated", deflated, RingControl::Pressure),
            ("confined", confined, RingControl::Strain),
            ("confined in a gel", gel, RingControl::Strain),
        ] {
            let t = ring_threshold(&r, control).unwrap();
            let cc = t.pressure_c.or(t.eps_c).unwrap();
            let w = ring_weakly_nonlinear(&r, control, cc, t.mode).unwrap();
            let (s1, s4) = (
                relaxed_slope(&r, control, cc, t.mode, 1e-3),
                relaxed_slope(&r, control, cc, t.mode, 4e-3),
            );
            let c = (4.0 * s1 - s4) / 3.0;
            let dev = (c / w.amplitude_slope - 1.0).abs();
            eprintln!(
                "{name}: n = {}, c = {:.6e}, relax {c:.6e} ({s1:.6e}, {s4:.6e}), dev {dev:.1e}",
                t.mode, w.amplitude_slope
            );
            assert!(dev < 1e-4, "{name}: c = {} vs relax {c}", w.amplitude_slope);
        }
    }
}

#[test]
fn the_bed_and_the_fluid_are_springs_of_their_own_stiffness_at_every_wavelength() {
    // to linear order both are springs of stiffness K: the flat state's threshold
    // is the Winkler stroma's tuned to K_bar = K, and the box does not change it
    use crate::params::Stroma;
    let k = 0.01;
    let at = |stroma: Stroma, n: usize, modulus: f64| Params {
        stroma_modulus: modulus,
        stroma,
        ..Params::new(n)
    };
    let q1 = at(Stroma::Winkler, 40, 1.0).q1();
    let eps = |p: &Params, m: usize| threshold(p, m, None).unwrap().eps_c;
    let reference = eps(&at(Stroma::Winkler, 40, k / q1), 1);
    for stroma in [Stroma::Bed, Stroma::Fluid] {
        let e = eps(&at(stroma, 40, k), 1);
        assert!(
            (e - reference).abs() < 1e-10 * reference.abs(),
            "{stroma:?}: {e} vs {reference}"
        );
        // two wrinkles in 80 cells: the same threshold as one in 40
        let two = eps(&at(stroma, 80, k), 2);
        assert!((two - e).abs() < 1e-9, "{stroma:?}: {two} vs {e}");
    }
    // the strain the relaxation test uses is 1.5 of it
    assert!((1.5 * reference - 0.0226).abs() < 2e-4, "{reference}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]

    /// The shortcut (the other modes stable at one mode's threshold) gives the
    /// root's first unstable mode over the regimes: buckling, Delta-wrinkling,
    /// with a BM, on a half-space.
    #[test]
    fn the_first_unstable_mode_knowing_one_threshold_is_the_root(
        n in 6usize..60, gamma in 1.5..8.0f64, d in -0.95..0.95f64, b in 0.0..0.5f64,
        k in 0.0..0.1f64, half_space in proptest::bool::ANY, mode in 1usize..4,
    ) {
        let p = Params {
            gamma, delta: d * gamma, bm_rigidity: b, stroma_modulus: k,
            stroma: if half_space { crate::params::Stroma::HalfSpace } else { crate::params::Stroma::Winkler },
            ..Params::new(n)
        };
        let Ok(t) = threshold(&p, mode.min(n / 2), None) else { return Ok(()) };
        let (Ok(fast), root) = (first_unstable_mode_knowing(&p, &t), first_unstable_mode(&p)) else {
            return Ok(());
        };
        let root = root.unwrap();
        proptest::prop_assert_eq!(fast.mode, root.mode);
        proptest::prop_assert!((fast.eps_c - root.eps_c).abs() <= 1e-10 * root.eps_c.abs().max(1e-6),
            "{} vs {}", fast.eps_c, root.eps_c);
    }
}
