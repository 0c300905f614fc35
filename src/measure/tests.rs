//! `measure` on synthetic contours: the noiseless observables are the generating
//! ones, the stated uncertainties cover the noiseless values in noisy replicates,
//! the unit of length follows the cells counted, and too short an image is refused.

use super::*;

/// A tissue of thickness t0 (1 + m cos(q x)) along the basal normal, basal surface
/// A cos(q x), over `waves` wavelengths, with Gaussian noise of size `noise` on y.
fn synthetic(q: f64, amp: f64, t0: f64, m: f64, waves: f64, noise: f64, seed: u64) -> Contours {
    synthetic2(q, amp, t0, m, waves, noise, noise, seed)
}

/// [`synthetic`] with noise `nb` on the basal and `na` on the apical surface.
#[allow(clippy::too_many_arguments)]
fn synthetic2(
    q: f64,
    amp: f64,
    t0: f64,
    m: f64,
    waves: f64,
    nb: f64,
    na: f64,
    seed: u64,
) -> Contours {
    let mut gauss = crate::measure::normal_draws(seed);
    let n = (waves * 60.0) as usize;
    let span = waves * 2.0 * PI / q;
    let (mut basal, mut apical) = (Vec::new(), Vec::new());
    for i in 0..n {
        let x = 0.3 + span * i as f64 / (n - 1) as f64;
        let (y, dy) = (amp * (q * x).cos(), -amp * q * (q * x).sin());
        let norm = (1.0 + dy * dy).sqrt();
        let t = t0 * (1.0 + m * (q * x).cos());
        basal.push((x, y + nb * gauss()));
        apical.push((x - t * dy / norm, y + t / norm + na * gauss()));
    }
    Contours::new(apical, basal).unwrap()
}

#[test]
fn noiseless_contours_give_the_generating_observables() {
    let q = 2.0 * PI / 8.0;
    for (m, phase) in [(0.05, "in"), (-0.05, "anti")] {
        let c = synthetic(q, 0.4, 2.0, m, 3.0, 0.0, 0);
        let r = measure(&c, Unit::CellArea(1.0)).unwrap();
        assert!((r.wavelength.value - 8.0).abs() < 1e-6, "{r:?}");
        assert!((r.amplitude.value - 0.4).abs() < 1e-3, "{r:?}");
        // thickness t0 (1 + m cos): Lambda = t0 m, Y = A, tau = t0 m / A
        assert!((r.thickness.value - 2.0).abs() < 0.02, "{r:?}");
        assert!(
            (r.tau.value - 2.0 * m / 0.4).abs() < 0.03 * (2.0 * m / 0.4).abs(),
            "{r:?}"
        );
        assert_eq!(r.phase, phase);
        assert!(r.tau_imag.abs() < 1e-2 * r.tau.value.abs());
        assert!((r.wavelengths - 3.0).abs() < 1e-6);
    }
}

#[test]
fn a_tau_not_resolved_at_two_standard_errors_has_no_phase() {
    // no thickness modulation, noisy surfaces: tau is noise about 0 (it was
    // called "in" or "anti" by its sign)
    let q = 2.0 * PI / 8.0;
    let mut none = 0;
    for seed in 1..=20 {
        let c = synthetic(q, 0.4, 2.0, 0.0, 3.0, 0.02, seed);
        let r = measure(&c, Unit::CellArea(1.0)).unwrap();
        if r.tau.value.abs() <= 2.0 * r.tau.sigma {
            assert_eq!(r.phase, "none", "{r:?}");
            none += 1;
        } else {
            assert_eq!(r.phase, if r.tau.value > 0.0 { "in" } else { "anti" });
        }
    }
    assert!(none >= 15, "{none} of 20 unresolved");
}

#[test]
fn stated_uncertainties_cover_the_noiseless_values() {
    let q = 2.0 * PI / 9.0;
    let c = synthetic(q, 0.5, 2.0, -0.08, 2.5, 0.0, 0);
    let truth = measure(&c, Unit::CellArea(1.0)).unwrap();
    // noise on both surfaces, on the basal only, on the apical only
    for (nb, na) in [(0.02, 0.02), (0.02, 0.0), (0.0, 0.02)] {
        let mut inside = [0usize; 4];
        let n = 100usize;
        for seed in 1..=n as u64 {
            let c = synthetic2(q, 0.5, 2.0, -0.08, 2.5, nb, na, seed);
            let r = measure(&c, Unit::CellArea(1.0)).unwrap();
            let pairs = [
                (r.wavelength, truth.wavelength),
                (r.thickness, truth.thickness),
                (r.amplitude, truth.amplitude),
                (r.tau, truth.tau),
            ];
            for (k, (v, t)) in pairs.iter().enumerate() {
                if (v.value - t.value).abs() <= 2.0 * v.sigma {
                    inside[k] += 1;
                }
            }
        }
        eprintln!("coverage {nb} {na}: {inside:?}");
        // two standard errors hold 95 % of normal errors: at least 88 of 100
        // (3 binomial sigma below), and not all 100 everywhere (sigma not inflated)
        for (k, name) in ["wavelength", "thickness", "amplitude", "tau"]
            .iter()
            .enumerate()
        {
            assert!(
                inside[k] >= 88,
                "noise {nb} / {na}, {name}: {} of {n} within 2 sigma",
                inside[k]
            );
        }
        assert!(inside.iter().sum::<usize>() < 4 * n, "{inside:?}");
    }
}

#[test]
fn the_unit_of_length_follows_the_cells_counted_and_short_images_are_refused() {
    let q = 2.0 * PI / 8.0;
    // in microns: sqrt(A0) = 6.5 um
    let c = synthetic(q / 6.5, 0.4 * 6.5, 2.0 * 6.5, 0.0, 2.0, 0.0, 0);
    let area = area_between(&c);
    let n = (area / (6.5f64 * 6.5)).round() as usize;
    let r = measure(&c, Unit::Cells(n)).unwrap();
    assert!((r.unit_length - (area / n as f64).sqrt()).abs() < 1e-12);
    let r2 = measure(&c, Unit::CellArea(6.5 * 6.5)).unwrap();
    assert!((r2.wavelength.value - 8.0).abs() < 1e-6 && (r2.thickness.value - 2.0).abs() < 0.02);
    let short = synthetic(q, 0.4, 2.0, 0.0, 0.6, 0.0, 0);
    let e = measure(&short, Unit::CellArea(1.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("fewer than one wavelength"), "{e}");
    let e = measure(&c, Unit::CellArea(-1.0)).unwrap_err().to_string();
    assert!(e.contains("cell_area"), "{e}");
    // the measurements file says where it came from and has the four observables
    let t = r2.to_toml("c.csv", "um");
    for key in [
        "wavelength = {",
        "thickness = {",
        "amplitude = {",
        "tau = {",
        "[image]",
    ] {
        assert!(t.contains(key), "{t}");
    }
}
