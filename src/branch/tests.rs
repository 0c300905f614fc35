//! The branch against the weakly nonlinear slope and certified relaxations.

use super::*;
use crate::minimize::Settings;
use crate::relax::relax_from_flat;

#[test]
fn near_threshold_the_branch_has_the_weakly_nonlinear_slope() {
    for p in [
        Params::new(20),
        Params {
            delta: 0.5,
            bm_rigidity: 0.1,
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
        let q: Vec<(f64, f64)> = b.points[..2]
            .iter()
            .map(|x| (x.strain - th.eps_c, x.amplitudes[0].powi(2)))
            .collect();
        let (s1, s2) = (q[0].1 / q[0].0, q[1].1 / q[1].0);
        let c = s1 - (s2 - s1) * q[0].0 / (q[1].0 - q[0].0);
        let dev = (c / b.weakly.amplitude_slope - 1.0).abs();
        assert!(
            dev < 5e-3,
            "branch slope {c} vs c = {}",
            b.weakly.amplitude_slope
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
    assert!(
        b.stop.contains("apical edge 3 and apical edge 16"),
        "{}",
        b.stop
    );
}
