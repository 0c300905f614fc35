//! One-box relaxations against the physics: symmetry of tau, the supercritical
//! pitchfork, agreement of the three minimisers, long boxes, the certificate
//! of the first-order methods, the half-space stroma.

use super::*;
use crate::minimize::Silent;
use crate::modes::Phase;
use crate::params::Params;

/// The certificate's numbers within the settings' tolerances (what a relaxation
/// returned as a result promises).
pub(crate) fn assert_certified(r: &Relaxed, s: &Settings) {
    assert!(
        r.max_force <= s.tol,
        "max force {:e} > tol {:e}",
        r.max_force,
        s.tol
    );
    assert!(
        r.newton_step <= s.step_tol,
        "Newton step {:e}",
        r.newton_step
    );
    assert!(r.noise_step <= s.step_tol, "noise step {:e}", r.noise_step);
    assert!(
        r.min_eigenvalue > 0.0,
        "lowest eigenvalue {:e}",
        r.min_eigenvalue
    );
}

/// eps_0 = pi^2 / (2 h^2 L^2) with L = N w0 (docs/model.md), the scale of the threshold.
fn eps0(p: &Params) -> f64 {
    let l = p.theory_length();
    std::f64::consts::PI.powi(2) / (2.0 * p.h().powi(2) * l * l)
}

fn relaxed(p: &Params, method: Method, tol: f64) -> Relaxed {
    let model = Model::new(p).unwrap();
    let start = Tissue::flat(p).unwrap().with_mode(0.05);
    // the first-order methods stop at tol 1e-7, where the distance to the minimum
    // along the soft mode is about 1e-4
    let step_tol = if method == Method::Newton { 1e-6 } else { 1e-3 };
    let s = Settings {
        tol,
        step_tol,
        max_iter: method.default_max_iter(),
    };
    relax_directly(&model, &start, method, &s, &mut Silent).unwrap()
}

#[test]
fn symmetric_tissue_has_no_thickness_modulation_and_delta_makes_it_anti_phase() {
    let base = Params::new(16);
    let p = base.with_strain(1.3 * eps0(&base));
    let r = relaxed(&p, Method::Newton, 1e-11);
    assert!(r.amplitude > 0.05, "buckled: amplitude {}", r.amplitude);
    let tau = r.tau.unwrap();
    assert!(
        tau.abs() < 1e-9,
        "tau = {tau} should vanish by apico-basal symmetry"
    );
    assert_eq!(r.phase, Phase::None);

    let pd = Params { delta: 0.5, ..p };
    let rd = relaxed(&pd, Method::Newton, 1e-11);
    let tau = rd.tau.unwrap();
    assert!(tau < -1e-4, "Delta > 0 must give anti-phase, tau = {tau}");
    assert_eq!(rd.phase, Phase::Anti);
}

#[test]
fn amplitude_squared_grows_linearly_above_threshold() {
    let base = Params::new(20);
    let e0 = eps0(&base);
    let eps: Vec<f64> = (0..5).map(|k| e0 * (1.04 + 0.03 * k as f64)).collect();
    let mut amp2 = Vec::new();
    for &e in &eps {
        let p = base.with_strain(e);
        let r = relaxed(&p, Method::Newton, 1e-11);
        assert!(
            r.energy < r.flat_energy,
            "buckled state below the flat one at eps = {e}"
        );
        amp2.push(r.amplitude * r.amplitude);
    }
    // least-squares line amp^2 = s (eps - eps_c)
    let n = eps.len() as f64;
    let (mx, my) = (eps.iter().sum::<f64>() / n, amp2.iter().sum::<f64>() / n);
    let sxy: f64 = eps
        .iter()
        .zip(&amp2)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum();
    let sxx: f64 = eps.iter().map(|x| (x - mx).powi(2)).sum();
    let slope = sxy / sxx;
    let eps_c = mx - my / slope;
    let resid = eps
        .iter()
        .zip(&amp2)
        .map(|(x, y)| (y - slope * (x - eps_c)).abs())
        .fold(0.0, f64::max);
    let span = amp2.last().unwrap() - amp2[0];
    assert!(
        resid < 0.01 * span,
        "amp^2 not linear: residual {resid} of span {span}"
    );
    // the extrapolated threshold is the discrete model's, within a few % of eps_0 at N = 20
    assert!(
        (eps_c / e0 - 1.0).abs() < 0.05,
        "eps_c = {eps_c}, eps_0 = {e0}"
    );
    assert!(eps_c < eps[0]);
}

#[test]
fn newton_fire_and_gradient_descent_agree() {
    let base = Params {
        delta: 0.3,
        bm_rigidity: 0.05,
        stroma_modulus: 0.01,
        ..Params::new(12)
    };
    let p = base.with_strain(1.5 * eps0(&base) + 0.005);
    let rn = relaxed(&p, Method::Newton, 1e-10);
    let rf = relaxed(&p, Method::Fire, 1e-7);
    let rg = relaxed(&p, Method::Gd, 1e-7);
    assert!(rn.amplitude > 0.05);
    for r in [&rf, &rg] {
        let rel = (r.energy - rn.energy).abs() / rn.energy.abs();
        assert!(
            rel < 1e-9,
            "{:?}: {} vs newton {} (rel {rel:e})",
            r.method,
            r.energy,
            rn.energy
        );
        assert!((r.amplitude - rn.amplitude).abs() < 1e-4);
    }
    assert!(rn.iterations < rf.iterations && rf.iterations < rg.iterations);
}

#[test]
fn below_threshold_the_flat_state_is_recovered() {
    let base = Params::new(12);
    let p = base.with_strain(0.5 * eps0(&base));
    let r = relaxed(&p, Method::Newton, 1e-11);
    assert!(r.amplitude < 1e-8, "amplitude {}", r.amplitude);
    assert!((r.energy - r.flat_energy).abs() < 1e-10 * r.energy.abs());
    assert_eq!(r.tau, None);
}

#[test]
fn long_boxes_converge_to_tight_forces() {
    // Absolute coordinates near x = 2500 carry round-off of 5e-13 and would floor the
    // force at about 4 kA Lx eps = 2e-10; the minimisers work on lattice displacements.
    let p = Params {
        strain: -0.01,
        ..Params::new(5000)
    };
    let model = Model::new(&p).unwrap();
    let start = Tissue::flat(&p).unwrap().with_noise(1e-3, 7);
    let s = Settings {
        tol: 1e-11,
        max_iter: 50,
        ..Settings::default()
    };
    let r = relax_directly(&model, &start, Method::Newton, &s, &mut Silent).unwrap();
    assert!(r.max_force < 1e-11);
    assert!((r.energy - r.flat_energy).abs() < 1e-9 * r.energy);
}

#[test]
fn a_long_tissue_relaxes_from_noise_to_its_flat_state_on_every_stroma() {
    // N = 1000 from noise 0.01 at strain 0.0008, a tenth of the threshold: the
    // half-space's Newton (conjugate gradients, non-local) met a direction of
    // negative curvature at every step and stepped along it alone, and after 200
    // steps its force was still 2.3; with truncated CG in a trust region it
    // certifies the flat state in about 20 steps, as the sparse Newton does on
    // the local stromas
    use crate::params::Stroma;
    for stroma in [
        Stroma::Winkler,
        Stroma::HalfSpace,
        Stroma::Layer {
            depth: 5.0,
            poisson: 0.45,
        },
        Stroma::Bed,
        Stroma::Fluid,
    ] {
        let p = Params {
            stroma_modulus: 0.01,
            stroma,
            strain: 0.0008,
            ..Params::new(1000)
        };
        let model = Model::new(&p).unwrap();
        let start = Tissue::flat(&p).unwrap().with_noise(0.01, 1);
        let s = Settings::default();
        let r = relax_directly(&model, &start, Method::Newton, &s, &mut Silent)
            .unwrap_or_else(|e| panic!("{stroma:?}: {e}"));
        assert_certified(&r, &s);
        assert!(r.iterations < 60, "{stroma:?}: {} iterations", r.iterations);
        assert!(r.amplitude < 1e-10, "{stroma:?}: amplitude {}", r.amplitude);
        assert!((r.energy - r.flat_energy).abs() < 1e-10 * r.energy.abs());
    }
}

#[test]
fn a_long_tissue_past_threshold_is_certified_modulo_its_near_symmetry() {
    // N = 1000 on a half-space at 1.2 eps_c of the optimal 47 cells, from noise:
    // the wrinkled state slides along the box at a stiffness (6e-13) below what
    // double precision resolves; it is a result modulo that mode, which the
    // certificate names with the shape's uncertainty along it and an energy
    // change below the energy's round-off
    use crate::params::Stroma;
    let p = Params {
        stroma_modulus: 0.01,
        stroma: Stroma::HalfSpace,
        strain: 0.0081566,
        ..Params::new(1000)
    };
    let model = Model::new(&p).unwrap();
    let s = Settings::default();
    let start = Tissue::flat(&p).unwrap().with_noise(0.01, 1);
    let r = relax_directly(&model, &start, Method::Newton, &s, &mut Silent).unwrap();
    let m = r.soft_mode.expect("a near-symmetry");
    assert!(m.stiffness > 0.0 && m.stiffness < 1e-10, "{m:?}");
    assert!(m.energy_change <= m.energy_round_off && m.shape_uncertainty > s.step_tol);
    assert!(r.max_force <= s.tol && r.min_eigenvalue > 0.0);
    assert!(r.energy < r.flat_energy - 1e-3 && r.dominant_mode.m == 21);
    // the flat state there is a saddle: its certificate refuses it (a
    // relaxation from it leaves along the negative curvature, which CG with the
    // layered preconditioner finds, for the wrinkled state)
    use crate::minimize::Objective;
    let flat = Tissue::flat(&p).unwrap();
    let f = TissueObjective::new(&model, flat.box_length);
    let x = f.variables(&flat);
    let mut g = vec![0.0; x.len()];
    f.gradient(&x, &mut g);
    let c = crate::minimize::certificate_of(&f, &x, &g, &s).unwrap();
    assert!(
        !c.certified && !c.positive_definite && c.min_eigenvalue < 0.0,
        "{c:?}"
    );
    let r = relax_directly(&model, &flat, Method::Newton, &s, &mut Silent).unwrap();
    assert!(r.energy < r.flat_energy - 1e-3 && r.min_eigenvalue > 0.0);
}

#[test]
fn past_threshold_the_bed_and_the_fluid_hold_different_wrinkles() {
    // N = 400 from noise at strain 0.0226, 1.5 eps_c of both (eps_c = 0.015078 at
    // K = 0.01, whatever the box: stability's tests): a certified wrinkled state
    // on each, their energies apart (the two differ at fourth order)
    use crate::params::Stroma;
    let s = Settings::default();
    let mut energies = Vec::new();
    for stroma in [Stroma::Bed, Stroma::Fluid] {
        let p = Params {
            stroma_modulus: 0.01,
            stroma,
            strain: 0.0226,
            ..Params::new(400)
        };
        let model = Model::new(&p).unwrap();
        let start = Tissue::flat(&p).unwrap().with_noise(0.01, 3);
        let r = relax_directly(&model, &start, Method::Newton, &s, &mut Silent)
            .unwrap_or_else(|e| panic!("{stroma:?}: {e}"));
        assert!(r.min_eigenvalue > 0.0 && r.max_force <= s.tol);
        assert!(
            r.energy < r.flat_energy && r.dominant_mode.amplitude > 0.05,
            "{stroma:?}: {r:?}"
        );
        energies.push(r.energy);
    }
    assert!(
        (energies[0] - energies[1]).abs() > 1e-9 * energies[0],
        "{energies:?}"
    );
}

#[test]
fn the_layered_preconditioner_holds_the_stroma_at_every_wavelength() {
    // 2000 flat cells on a half-space below threshold, the right-hand side the
    // forces of a noisy state: one Newton solve by CG takes a handful of
    // iterations with the stroma's layers in the factor, at least five times as
    // many with the Winkler stand-in, which misses the stroma at every
    // wavelength but one. A layer's kernel is nearly constant up to its depth's
    // wavenumber: the stand-in holds it, and it has no layers
    use crate::minimize::Objective;
    use crate::minimize::pcg::iterations_side_by_side;
    use crate::params::Stroma;
    for stroma in [
        Stroma::HalfSpace,
        Stroma::Layer {
            depth: 5.0,
            poisson: 0.45,
        },
    ] {
        let p = Params {
            stroma_modulus: 0.01,
            stroma,
            strain: 0.003,
            ..Params::new(2000)
        };
        let model = Model::new(&p).unwrap();
        let flat = Tissue::flat(&p).unwrap();
        let f = TissueObjective::new(&model, flat.box_length);
        let x = f.variables(&flat);
        let noisy = f.variables(&flat.with_noise(0.01, 2));
        let mut g = vec![0.0; x.len()];
        f.gradient(&noisy, &mut g);
        let nl = f.nonlocal().expect("a non-local stroma");
        let side_by_side = iterations_side_by_side(&f, nl, &x, &g);
        if !matches!(stroma, Stroma::HalfSpace) {
            assert!(side_by_side.is_none(), "{stroma:?}: {side_by_side:?}");
            continue;
        }
        let (with, without) = side_by_side.expect("layers, and a definite Hessian");
        assert!(with <= 10 && 5 * with <= without, "{with} vs {without}");
    }
}

#[test]
fn wrinkles_on_a_half_space_cost_few_cg_iterations() {
    // 10 periodic wrinkles of the optimal 47 cells at 1.002 eps_c: certified in
    // 18 Newton steps and under 300 CG iterations with the layered
    // preconditioner (1361 with the Winkler stand-in: docs/benchmarks.md)
    // (eps_c = 0.0067972 of N = 47 at K = 0.01: stability's tests)
    use crate::params::Stroma;
    let p = Params {
        stroma_modulus: 0.01,
        stroma: Stroma::HalfSpace,
        ..Params::new(470)
    }
    .with_strain(1.002 * 0.0067972);
    let model = Model::new(&p).unwrap();
    let start = Tissue::flat(&p).unwrap().with_harmonic(0.25, 10);
    let s = Settings::default();
    let r = relax_directly(&model, &start, Method::Newton, &s, &mut Silent).unwrap();
    assert_certified(&r, &s);
    assert!(
        r.cg_iterations > 0 && r.cg_iterations < 300,
        "{} CG iterations",
        r.cg_iterations
    );
    assert_eq!(r.dominant_mode.m, 10);
}

#[test]
fn the_sliding_stiffness_is_the_whole_hessian_s_rayleigh_quotient() {
    // on a half-space most of the slide's cost is the stroma's block, which the
    // quotient left out (it read -7.6e-4 here, the whole Hessian's +4.2e-3)
    let base = Params {
        delta: 0.5,
        stroma: crate::params::Stroma::HalfSpace,
        stroma_modulus: 0.05,
        ..Params::new(24)
    };
    // three times its eps_c, 0.019166 (`epiflex threshold`)
    let p = base.with_strain(0.0575);
    let r = relaxed(&p, Method::Newton, 1e-10);
    let model = Model::new(&p).unwrap();
    let s = sliding_vector(&r.tissue);
    let h = model.hessian_dense(&r.tissue.dofs, r.tissue.box_length);
    let v = nalgebra::DVector::from_column_slice(&s);
    let want = v.dot(&(&h * &v)) / v.dot(&v);
    assert!(want > 0.0);
    assert!(
        (r.sliding_stiffness - want).abs() <= 1e-9 * want.abs(),
        "{} vs {want}",
        r.sliding_stiffness
    );
}

#[test]
fn stiff_cells_on_a_stroma_relax_from_noise_to_a_certified_wrinkle_far_past_threshold() {
    // 400 cells of bulk modulus E = 10 on an elastic bed (six wavelengths), at
    // three times the continuum's threshold 2 sqrt(K D) / Y, from seeded noise
    let base = Params {
        young_modulus: 10.0,
        delta: 0.5,
        stroma_modulus: 0.01,
        stroma: crate::params::Stroma::Bed,
        ..Params::new(400)
    };
    let plate = crate::theory::plate::Plate::new(&base);
    let eps_c = plate.mu_c_foundation().unwrap() / plate.stretching();
    let p = base.with_strain(3.0 * eps_c);
    let model = Model::new(&p).unwrap();
    let start = Tissue::flat(&p).unwrap().with_noise(0.01, 7);
    let r = relax_directly(
        &model,
        &start,
        Method::Newton,
        &Settings::default(),
        &mut Silent,
    )
    .unwrap();
    assert!(r.min_eigenvalue > 0.0, "{}", r.min_eigenvalue);
    // wrinkled at the continuum's wavelength, q0 = (K / D)^(1/4): m = q0 Lx / (2 pi)
    let m = plate.q0_foundation().unwrap() * p.box_length() / (2.0 * std::f64::consts::PI);
    let d = &r.dominant_mode;
    assert!((d.m as f64 - m).abs() <= 1.0, "m = {} vs {m}", d.m);
    assert!(d.amplitude > 0.5, "wrinkled: |Y_m| {}", d.amplitude);
    assert!(r.energy < r.flat_energy);
    // Delta = 0.5 above the crossover's Delta_i at E h = 20: anti-phase
    assert_eq!(d.phase, Phase::Anti);
    // the bulk term is in the energy the relaxation minimised
    assert!(model.terms(&r.tissue).bulk > 0.0);
}
