//! Cells with bulk elasticity against the plate's closed forms and the
//! continuum limit with both contributions (docs/model.md, "Bulk elasticity:
//! the continuum limit"): the discrete model's Bloch thresholds, no fit.

use super::*;
use crate::params::Stroma;
use crate::theory::plate::Plate;

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// The free strip of n cells with bulk modulus e: its mode-1 threshold.
fn strip(n: usize, e: f64) -> (Params, f64) {
    let p = Params {
        young_modulus: e,
        ..Params::new(n)
    };
    let t = threshold(&p, 1, None).unwrap();
    (p, t.eps_c)
}

/// The plate's pi^2 h^2 / (3 L^2), h and L of the stress-free strip.
fn euler(p: &Params) -> f64 {
    let (h, l) = (p.stress_free_height(), p.reference_length());
    PI * PI * h * h / (3.0 * l * l)
}

#[test]
fn a_stiff_free_strip_buckles_at_the_plate_s_strain_its_error_falling_as_h_over_l_squared() {
    // h / L = 4 / N (w* h = 0.995 cells of height 4 w*)
    let (p, e) = strip(200, 1e5);
    assert!(rel(e, euler(&p)) < 0.01, "{e} vs {}", euler(&p));
    assert_eq!(first_unstable_mode(&p).unwrap().mode, 1);
    // the tensions' and the area term's shares fall as 1 / E: Richardson's
    // extrapolation to E = infinity leaves the thick plate's own correction,
    // O((h / L)^2) (Timoshenko's shear and the transverse stresses)
    let mut dev = Vec::new();
    for n in [50, 100, 200] {
        let (p, e1) = strip(n, 5e4);
        let (_, e2) = strip(n, 1e5);
        let inf = 2.0 * e2 - e1;
        dev.push(1.0 - inf / euler(&p));
    }
    for w in dev.windows(2) {
        let ratio = w[0] / w[1];
        assert!((3.4..4.6).contains(&ratio), "deviations {dev:?}");
    }
    assert!(dev.iter().all(|d| *d > 0.0), "{dev:?}");
}

#[test]
fn the_deviation_from_the_plate_falls_as_the_elastocapillary_length() {
    // xi / h = Gamma_l / (E h): the epithelium's share of D and Y, and the area
    // term's of Y, are first order in it
    let n = 200;
    let (_, e1) = strip(n, 5e4);
    let (_, e2) = strip(n, 1e5);
    let inf = 2.0 * e2 - e1;
    // E d(E) constant: d falls as xi / h (from 1e-4 to 2.5e-5 here)
    let scaled: Vec<f64> = [5e3, 1e4, 2e4]
        .iter()
        .map(|&e| e * (inf - strip(n, e).1) / inf)
        .collect();
    let (lo, hi) = scaled
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(lo > 0.0 && hi / lo < 1.05, "E d(E) / eps_c: {scaled:?}");
}

#[test]
fn the_continuum_with_both_contributions_holds_across_the_crossover() {
    // nearly incompressible cells (kappa_A = 1e4: the series' own error is 2e-4)
    // from xi / h = 25 (the epithelium) to 2.5e-4 (the plate)
    for e in [0.0, 0.02, 0.2, 2.0, 20.0, 200.0, 2000.0] {
        let p = Params {
            young_modulus: e,
            area_modulus: 1e4,
            ..Params::new(400)
        };
        let got = threshold(&p, 1, None).unwrap().eps_c;
        let want = Plate::new(&p).eps_c(p.reference_length());
        assert!(rel(got, want) < 2e-3, "E = {e}: {got} vs {want}");
    }
    // the area term stiffens stretching, not bending: with it far stiffer than
    // the solid (2 kappa_A a / E = 10) the stiff limit tends to pi^2 h^2 / (3 L^2)
    // / (2 (1 - nu)), not to the plate's (within 4 % at this ratio)
    let p = Params {
        young_modulus: 2000.0,
        area_modulus: 1e4,
        ..Params::new(400)
    };
    let got = threshold(&p, 1, None).unwrap().eps_c;
    let nu = p.poisson_ratio;
    assert!(rel(got, euler(&p) / (2.0 * (1.0 - nu))) < 0.05, "{got}");
    assert!(rel(got, euler(&p)) > 0.2);
}

/// The wavenumber of the infinite chain's minimum eps_c(q) in the model's frame
/// (per unit length of the compressed flat state) and its load.
fn optimal(p: &Params, lo: f64, hi: f64) -> (f64, f64) {
    let a = minimum_wavenumber(p, lo, hi).unwrap();
    let w = p.with_strain(a.eps_c).flat_width();
    (a.q * p.w0() / w, a.mu_c)
}

#[test]
fn a_plate_on_an_elastic_bed_wrinkles_at_its_closed_forms_and_the_bm_adds_to_d() {
    for (e, b, k) in [(1e4, 0.0, 1e-2), (1e4, 0.0, 1e-1), (1.0, 1.0, 1e-4)] {
        let p = Params {
            young_modulus: e,
            bm_rigidity: b,
            stroma: Stroma::Bed,
            stroma_modulus: k,
            ..Params::new(100)
        };
        let plate = Plate::new(&p);
        let (q0, mu) = (
            plate.q0_foundation().unwrap(),
            plate.mu_c_foundation().unwrap(),
        );
        let (q, mu_c) = optimal(&p, 0.2 * q0, 5.0 * q0);
        // the corrections are O((q0 h)^2): the thick plate's and the paper's
        // higher orders
        let tol = 0.005f64.max(0.5 * (q0 * plate.h).powi(2));
        assert!(
            rel(q, q0) < tol,
            "E = {e}, B = {b}, K = {k}: q0 {q} vs {q0}"
        );
        assert!(
            rel(mu_c, mu) < tol,
            "E = {e}, B = {b}, K = {k}: mu_c {mu_c} vs {mu}"
        );
        if b > 0.0 {
            // without B's share of D the forms miss by more
            let bare = 2.0 * (k * (plate.rigidity() - b)).sqrt();
            assert!(
                rel(mu_c, bare) > 3.0 * rel(mu_c, mu),
                "{mu_c}: {bare} vs {mu}"
            );
        }
    }
}

#[test]
fn the_flat_state_of_stiff_cells_stays_resolved_and_too_stiff_ones_are_refused() {
    let limit = crate::params::MAX_BULK_RATIO;
    let p = Params::new(40);
    let e_max = limit / p.stress_free_height();
    let ok = Params {
        young_modulus: 0.9 * e_max,
        ..p
    };
    let t = threshold(&ok, 1, None).unwrap();
    assert!(t.eps_c > 0.0 && t.eps_c.is_finite());
    let too = Params {
        young_modulus: 1.1 * e_max,
        ..p
    };
    match too.validate() {
        Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "young_modulus"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_plate_on_the_paper_s_winkler_stroma_buckles_into_the_box_mode_nearest_its_q0() {
    // K_s = K_bar = K q1, the box's spring: a stiff strip (E = 1e4) of 2000 cells,
    // K chosen so that q0 = (K_bar / D)^(1/4) is ten times the box's q1
    let base = Params {
        young_modulus: 1e4,
        ..Params::new(2000)
    };
    let d = Plate::new(&base).rigidity();
    let q0 = 10.0 * base.q1();
    let p = Params {
        stroma_modulus: d * q0.powi(4) / base.q1(),
        ..base
    };
    let plate = Plate::new(&p);
    assert!(rel(plate.foundation, p.stroma_modulus * p.q1()) < 1e-12);
    assert!(rel(plate.q0_foundation().unwrap(), q0) < 1e-12);
    let t = first_unstable_mode(&p).unwrap();
    // the model's frame: q_m = 2 pi m / Lx at the threshold's box
    let lx = p.with_strain(t.eps_c).box_length();
    let q_model = 2.0 * PI * t.mode as f64 / lx;
    let spacing = 2.0 * PI / lx;
    assert!(
        (q_model - q0).abs() <= spacing,
        "mode {} (q {q_model}) vs q0 {q0}",
        t.mode
    );
    // the box's modes sit off q0 by up to half a spacing: mu(q) is flat there
    let mu = plate.mu_c_foundation().unwrap();
    assert!(
        rel(t.mu_c, mu) < 0.01,
        "mu_c {} vs 2 sqrt(K_s D) = {mu}",
        t.mu_c
    );
}
