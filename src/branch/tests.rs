//! The branch against the weakly nonlinear slope and certified relaxations.

use super::*;
use crate::continuation::relax_from_flat;
use crate::minimize::Settings;

#[test]
fn near_threshold_the_branch_has_the_weakly_nonlinear_slope() {
    for p in [
        Params::new(20),
        Params {
            delta: 0.5,
            bm_rigidity: 0.1,
            ..Params::new(24)
        },
        // cells with bulk elasticity: the element's third and fourth derivatives
        // enter the slope through the dual numbers
        Params {
            delta: 0.5,
            young_modulus: 5.0,
            ..Params::new(24)
        },
    ] {
        let th = threshold(&p, 1, None).unwrap();
        let s = BranchSettings {
            first_step: 2e-4,
            ..BranchSettings::new(th.eps_c * 1.2)
        };
        let b = branch(&p, &s, &mut |_| {}).unwrap();
        assert!(b.complete, "{}", b.stop);
        // |Y|^2 = c d + c2 d^2 from the first two points, extrapolated to d = 0
        let c = b.start_slope();
        let dev = (c / b.start.amplitude_slope - 1.0).abs();
        assert!(
            dev < 5e-3,
            "branch slope {c} vs c = {}",
            b.start.amplitude_slope
        );
    }
}

#[test]
fn points_along_the_branch_are_the_certified_minima() {
    let p = Params::new(20);
    let b = branch(&p, &BranchSettings::new(0.2), &mut |_| {}).unwrap();
    assert!(b.complete, "{}", b.stop);
    assert!(b.points.len() >= 10, "{} points", b.points.len());
    assert!(b.points.windows(2).all(|w| w[1].strain > w[0].strain));
    for q in b.points.iter().step_by(b.points.len() / 4) {
        assert_eq!(q.negative_eigenvalues, 0);
        let r = relax_from_flat(&p.with_strain(q.strain), &Settings::default()).unwrap();
        assert!(
            (r.amplitude - q.amplitudes[0]).abs() < 1e-6 * r.amplitude,
            "strain {}: relax {} vs branch {}",
            q.strain,
            r.amplitude,
            q.amplitudes[0]
        );
        assert!((r.load - q.load).abs() < 1e-6 * r.load.abs());
        // one harmonic dominates; the second grows as the amplitude squared
        assert!(q.amplitudes[1] < q.amplitudes[0]);
    }
}

#[test]
fn a_strain_max_below_threshold_is_refused_by_name() {
    let e = branch(&Params::new(20), &BranchSettings::new(0.001), &mut |_| {}).unwrap_err();
    assert!(e.to_string().contains("strain_max"), "{e}");
}

#[test]
fn past_the_first_triangular_cell_the_branch_goes_on_by_certified_relaxations() {
    // the PRL's wrinkled tissue (Gamma = 3.6, Delta = 1.76, one wavelength of q0)
    let p = Params {
        gamma: 3.6,
        delta: 1.76,
        ..Params::new(15)
    };
    let b = branch(&p, &BranchSettings::new(0.4), &mut |_| {}).unwrap();
    assert!(b.complete, "{}", b.stop);
    let has = |q: &BranchPoint, what: &str| q.events.iter().any(|e| e.contains(what));
    assert!(b.points.iter().any(|q| has(q, "first triangular cell")));
    let switch = b
        .points
        .iter()
        .position(|q| has(q, "certified relaxations at each strain"))
        .expect("relaxations take over where an edge collapses");
    assert!(b.points[switch..].iter().all(|q| q.corrector == "relax"));
    assert!(b.points.last().unwrap().triangular_cells > 0);
    // the branch's end is relax's minimum at 0.4
    let r = relax_from_flat(&p.with_strain(0.4), &Settings::default()).unwrap();
    let end = b.points.last().unwrap();
    assert!((r.amplitude - end.amplitudes[0]).abs() < 1e-6 * r.amplitude);
    assert!((r.energy - end.energy).abs() < 1e-9 * r.energy.abs());
}

#[test]
fn a_fold_into_contact_ends_the_branch_where_relax_finds_it() {
    let b = branch(&Params::new(20), &BranchSettings::new(0.7), &mut |_| {}).unwrap();
    assert!(!b.complete);
    assert!(
        b.stop.starts_with("self-contact past strain 5.85"),
        "{}",
        b.stop
    );
    // two apical edges of the fold's neck, 13 or 14 apart (which two depends on
    // the phase the pattern takes along the periodic box, any translate being the
    // same fold, and which pair the last trial step closes first)
    let edges: Vec<usize> = b
        .stop
        .split("apical edge ")
        .skip(1)
        .filter_map(|s| s.split(|c: char| !c.is_ascii_digit()).next()?.parse().ok())
        .collect();
    assert!(
        edges.len() >= 2 && [13, 14].contains(&edges[1].abs_diff(edges[0])),
        "{}",
        b.stop
    );
}

/// Least-squares slope and intercept of y against x.
fn line_fit(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    (sxy / sxx, my - sxy / sxx * mx)
}

#[test]
fn bent_tissue_thickness_follows_krajnc_ziherl_to_first_order() {
    // Krajnc & Ziherl, PRE 92, 052713 (2015), Eq. (6): l = l0 - (alpha - beta)/4 dpsi/ds,
    // alpha - beta = Delta. Their dpsi/ds is minus our mid-line curvature (positive
    // in a groove, where Delta > 0 thickens the tissue: anti-phase). Stiff cells;
    // the deviation shrinks as the wavelength grows against the cell (N up).
    let delta = 0.3;
    let mut last = f64::INFINITY;
    for n in [40usize, 80, 160] {
        let p = Params {
            delta,
            area_modulus: 1e4,
            ..Params::new(n)
        };
        let b = branch(&p, &BranchSettings::new(0.3), &mut |_| {}).unwrap();
        let t = &b.points.last().unwrap().tissue;
        let (slope, l0) = line_fit(&t.midline_curvature(), &t.normal_thickness());
        let dev = (slope / (delta / 4.0) - 1.0).abs();
        assert!(dev < 0.05, "N = {n}: dl/dkappa = {slope} vs Delta/4");
        assert!(
            dev < 0.6 * last,
            "N = {n}: {dev} does not shrink from {last}"
        );
        assert!((l0 / p.h() - 1.0).abs() < 5e-3);
        last = dev;
    }
    assert!(last < 5e-3, "N = 160: {last}");
}

#[test]
fn at_equal_tensions_the_leading_thickness_correction_is_the_cells_width() {
    // Delta = 0: Krajnc & Ziherl's continuum (cells of vanishing width) has no
    // curvature term below (dpsi/ds)^4 / (128 l0^3) (their Eq. C3). The discrete
    // cells of width w add l0 w^2 kappa^2 / 8, which dominates at any resolvable w
    // and vanishes as w -> 0 at fixed l0 = h (Gamma up, a down, Gamma a = 4).
    for (gamma, n, tol) in [(4.0, 40usize, 0.02), (16.0, 160, 0.005)] {
        let a = 4.0 / gamma;
        let p = Params {
            gamma,
            cell_area: a,
            area_modulus: 1e4 / (a * a),
            ..Params::new(n)
        };
        let b = branch(&p, &BranchSettings::new(0.1), &mut |_| {}).unwrap();
        let t = &b.points.last().unwrap().tissue;
        let k2: Vec<f64> = t.midline_curvature().iter().map(|k| k * k).collect();
        let (c2, l0) = line_fit(&k2, &t.normal_thickness());
        let w = p.w0();
        let want = l0 * w * w / 8.0;
        assert!(
            (c2 / want - 1.0).abs() < tol,
            "Gamma {gamma}: c2 = {c2} vs {want}"
        );
    }
}

#[test]
fn on_a_half_space_the_branch_goes_by_conjugate_gradients_and_meets_relax() {
    let p = Params {
        stroma_modulus: 0.01,
        stroma: crate::params::Stroma::HalfSpace,
        ..Params::new(47)
    };
    let th = threshold(&p, 1, None).unwrap();
    let s = BranchSettings {
        first_step: 2e-4,
        ..BranchSettings::new(3.0 * th.eps_c)
    };
    let b = branch(&p, &s, &mut |_| {}).unwrap();
    assert!(b.complete, "{}", b.stop);
    assert!(b.points.iter().all(|q| q.negative_eigenvalues == 0));
    let c = b.start_slope();
    assert!((c / b.start.amplitude_slope - 1.0).abs() < 5e-3);
    // the load falls as the wrinkles grow (d mu / d eps ~ -0.12): stable at fixed
    // box length, but a negative tangent stiffness, so in a long box the periodic
    // wrinkles lose stability to a slow modulation of the strain (docs/benchmarks.md)
    assert!(
        b.points.windows(2).all(|w| w[1].load < w[0].load),
        "the load falls along the branch"
    );
    let end = b.points.last().unwrap();
    let r = relax_from_flat(&p.with_strain(end.strain), &Settings::default()).unwrap();
    assert!((r.amplitude - end.amplitudes[0]).abs() < 1e-6 * r.amplitude);
}
