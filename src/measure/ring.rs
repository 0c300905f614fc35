//! Observables of an image of a closed cross-section (an organoid, a cyst:
//! docs/model.md, "Observables of a ring"), each surface a closed contour:
//!
//! - the **centre**: the centroid of the area the basal contour encloses;
//! - the **radii**: least squares of r(theta) = c0 + sum_{k=1..K} [a_k cos(k theta)
//!   + b_k sin(k theta)] for each surface about the centre, their means c0;
//! - the **folds** n: the strongest angular harmonic k >= 2 of the basal radius
//!   (k = 1 is the centre's offset, which the centroid removes), its amplitude
//!   |Y_n| = |a_n - i b_n|;
//! - the **thickness** t(theta): the distance from each basal point to the
//!   apical surface's own fit (so that its noise does not bias the distance
//!   low), fitted the same way; its mean;
//! - **tau** = Re(Lambda_n / Y_n), Lambda_n the n-th harmonic of t: the ring's
//!   convention of `threshold --geometry ring` (tau > 0: thicker where the
//!   basal surface lies further out), its sign the phase.
//!
//! Sigmas from the fits' covariances s^2 (J^T J)^-1, s^2 = RSS / (n - p), by the
//! delta method, as for the strip.

use super::contours::MIN_POINTS;
use super::{Harmonic, Unit, Value, unit_area};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::Path;

/// The two closed surfaces of a ring, each counter-clockwise, the closing
/// point not repeated, in the image's units.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedContours {
    pub apical: Vec<(f64, f64)>,
    pub basal: Vec<(f64, f64)>,
}

fn bad(message: String) -> Error {
    Error::BadFile {
        path: Path::new("contours").to_path_buf(),
        message,
    }
}

/// Whether a surface closes on itself: its last point repeats its first
/// (within 1e-9 of its extent).
pub fn is_closed(s: &[(f64, f64)]) -> bool {
    let (Some(a), Some(b)) = (s.first(), s.last()) else {
        return false;
    };
    let extent = s.iter().fold(0.0f64, |m, p| {
        m.max((p.0 - a.0).abs()).max((p.1 - a.1).abs())
    });
    s.len() > 3 && (a.0 - b.0).hypot(a.1 - b.1) <= 1e-9 * extent.max(1e-300)
}

/// Twice the signed area of a closed polygon.
fn area2(s: &[(f64, f64)]) -> f64 {
    (0..s.len())
        .map(|i| {
            let (p, q) = (s[i], s[(i + 1) % s.len()]);
            p.0 * q.1 - q.0 * p.1
        })
        .sum()
}

/// The first pair of segments of the closed polygons `a` and `b` (a polygon
/// with itself when `same`) that meet, adjacent ones apart. Quadratic: images
/// give a few thousand points, and the strip's sweep over x does not apply to
/// a closed curve.
fn meeting(a: &[(f64, f64)], b: &[(f64, f64)], same: bool) -> Option<(usize, usize)> {
    let (n, m) = (a.len(), b.len());
    for i in 0..n {
        for j in 0..m {
            if same && (j <= i + 1 || (i == 0 && j == n - 1)) {
                continue;
            }
            if super::contours::segments_meet(a[i], a[(i + 1) % n], b[j], b[(j + 1) % m]) {
                return Some((i, j));
            }
        }
    }
    None
}

impl ClosedContours {
    /// Checks two closed surfaces (each with its first point repeated at its
    /// end): enough points, neither crossing itself nor the other, one inside
    /// the other; both are turned counter-clockwise.
    pub fn new(apical: Vec<(f64, f64)>, basal: Vec<(f64, f64)>) -> Result<ClosedContours> {
        let mut out = Vec::new();
        for (name, mut s) in [("apical", apical), ("basal", basal)] {
            if !is_closed(&s) {
                return Err(bad(format!(
                    "the {name} surface does not close (its last point must repeat its first, as \
                     the other surface's does)"
                )));
            }
            s.pop();
            if s.len() < MIN_POINTS {
                return Err(bad(format!(
                    "the {name} surface has {} points; at least {MIN_POINTS} are needed",
                    s.len()
                )));
            }
            if area2(&s) < 0.0 {
                s.reverse();
            }
            if let Some((i, j)) = meeting(&s, &s, true) {
                return Err(bad(format!(
                    "the {name} surface crosses itself (segments {i} and {j}, near ({:.4}, {:.4}))",
                    s[i].0, s[i].1
                )));
            }
            out.push(s);
        }
        let basal = out.pop().expect("two");
        let apical = out.pop().expect("two");
        if let Some((i, _)) = meeting(&apical, &basal, false) {
            return Err(bad(format!(
                "the surfaces cross (apical segment {i}, near ({:.4}, {:.4}))",
                apical[i].0, apical[i].1
            )));
        }
        Ok(ClosedContours { apical, basal })
    }

    /// Which surface lines the lumen: the one of smaller enclosed area.
    pub fn apical_inside(&self) -> bool {
        area2(&self.apical) < area2(&self.basal)
    }

    /// The area between the surfaces.
    pub fn area_between(&self) -> f64 {
        0.5 * (area2(&self.apical) - area2(&self.basal)).abs()
    }
}

/// The centroid of a closed polygon's area.
fn centroid(s: &[(f64, f64)]) -> (f64, f64) {
    let (mut cx, mut cy, mut a) = (0.0, 0.0, 0.0);
    for i in 0..s.len() {
        let (p, q) = (s[i], s[(i + 1) % s.len()]);
        let w = p.0 * q.1 - q.0 * p.1;
        a += w;
        cx += (p.0 + q.0) * w;
        cy += (p.1 + q.1) * w;
    }
    (cx / (3.0 * a), cy / (3.0 * a))
}

/// A least-squares Fourier series in theta: coefficients [c0, a1, b1, ...],
/// (J^T J)^-1 and s^2.
struct Series {
    coef: DVector<f64>,
    inv: DMatrix<f64>,
    s2: f64,
    rss: f64,
}

impl Series {
    fn fit(theta: &[f64], r: &[f64], k: usize) -> Option<Series> {
        let a = DMatrix::from_fn(theta.len(), 1 + 2 * k, |i, j| match j {
            0 => 1.0,
            _ => {
                let h = ((j - 1) / 2 + 1) as f64 * theta[i];
                if (j - 1) % 2 == 0 { h.cos() } else { h.sin() }
            }
        });
        let y = DVector::from_column_slice(r);
        let inv = (a.transpose() * &a).cholesky()?.inverse();
        let coef = &inv * (a.transpose() * &y);
        let rss = (&y - &a * &coef).norm_squared();
        let s2 = rss / (theta.len() as f64 - coef.len() as f64).max(1.0);
        Some(Series { coef, inv, s2, rss })
    }

    fn at(&self, t: f64) -> f64 {
        let k = (self.coef.len() - 1) / 2;
        self.coef[0]
            + (1..=k)
                .map(|h| {
                    let (s, c) = (h as f64 * t).sin_cos();
                    self.coef[2 * h - 1] * c + self.coef[2 * h] * s
                })
                .sum::<f64>()
    }

    /// (a_h, b_h) and their indices.
    fn harmonic(&self, h: usize) -> (f64, f64, usize) {
        (self.coef[2 * h - 1], self.coef[2 * h], 2 * h - 1)
    }

    fn var(&self, i: usize, j: usize) -> f64 {
        self.s2 * self.inv[(i, j)]
    }
}

/// Angles (unwrapped, increasing) and radii of a surface about `c`; None where
/// the radius is not a function of the angle (the angle turns back).
fn polar(s: &[(f64, f64)], c: (f64, f64)) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut theta = Vec::with_capacity(s.len());
    let mut prev = f64::NAN;
    for p in s {
        let mut t = (p.1 - c.1).atan2(p.0 - c.0);
        if prev.is_finite() {
            while t <= prev - PI {
                t += 2.0 * PI;
            }
            while t > prev + PI {
                t -= 2.0 * PI;
            }
            if t <= prev {
                return None;
            }
        }
        theta.push(t);
        prev = t;
    }
    let turned = theta[theta.len() - 1] - theta[0];
    (turned < 2.0 * PI).then(|| {
        let r = s.iter().map(|p| (p.0 - c.0).hypot(p.1 - c.1)).collect();
        (theta, r)
    })
}

/// What `measure` finds of a ring, lengths in units of sqrt(A0).
#[derive(Debug, Clone, Serialize)]
pub struct RingMeasurement {
    /// "ring".
    pub geometry: &'static str,
    /// Which surface lines the lumen ("inside": the apical).
    pub apical: &'static str,
    /// The centre in the image's units.
    pub centre: [f64; 2],
    pub basal_radius: Value,
    pub apical_radius: Value,
    pub thickness: Value,
    /// The strongest angular harmonic n >= 2 of the basal radius.
    pub folds: usize,
    /// |Y_n| of the basal radius.
    pub fold_amplitude: Value,
    /// |Y_k| for k = 1..K (k = 1: what the centroid leaves).
    pub harmonics: Vec<f64>,
    pub tau: Value,
    /// "in" (tau > 0), "anti" (tau < 0), "none" (the sign not resolved at two
    /// standard errors).
    pub phase: &'static str,
    pub tau_imag: f64,
    /// The area the inner surface encloses.
    pub lumen_area: f64,
    /// sqrt(A0) in the image's units.
    pub unit_length: f64,
    /// The cells the ring holds: the area between its surfaces over A0, rounded.
    pub n_cells: usize,
    /// Root-mean-square residuals of the basal-radius and thickness fits.
    pub rms_basal: f64,
    pub rms_thickness: f64,
    /// Points of the apical and basal surfaces.
    pub points: (usize, usize),
}

/// The observables of the ring `c` (see the module's doc), in units of sqrt(A0).
///
/// ```
/// use epiflex::measure::{Unit, ring::{ClosedContours, measure_ring}};
/// use std::f64::consts::PI;
/// // an ellipse-like ring (n = 2), thicker where it bulges out
/// let ring = |r0: f64, a: f64| -> Vec<(f64, f64)> {
///     (0..=200).map(|i| {
///         let t = 2.0 * PI * (i % 200) as f64 / 200.0;
///         let r = r0 + a * (2.0 * t).cos();
///         (r * t.cos(), r * t.sin())
///     }).collect()
/// };
/// let c = ClosedContours::new(ring(6.0, 0.2), ring(8.0, 0.5)).unwrap();
/// let m = measure_ring(&c, Unit::CellArea(1.0)).unwrap();
/// assert_eq!((m.folds, m.apical), (2, "inside"));
/// assert!((m.fold_amplitude.value - 0.5).abs() < 1e-3 && m.tau.value > 0.0);
/// ```
pub fn measure_ring(c: &ClosedContours, unit: Unit) -> Result<RingMeasurement> {
    let a0 = unit_area(unit, c.area_between())?;
    let u = a0.sqrt();
    let scale =
        |s: &[(f64, f64)]| -> Vec<(f64, f64)> { s.iter().map(|p| (p.0 / u, p.1 / u)).collect() };
    let (apical, basal) = (scale(&c.apical), scale(&c.basal));
    let centre = centroid(&basal);
    let star = |name: &str| {
        bad(format!(
            "the {name} surface is not star-shaped about the basal centroid ({:.4}, {:.4}): its \
             radius is not a function of the angle (a folded ring), which the Fourier fits need",
            centre.0 * u,
            centre.1 * u
        ))
    };
    let (tb, rb) = polar(&basal, centre).ok_or_else(|| star("basal"))?;
    let (ta, ra) = polar(&apical, centre).ok_or_else(|| star("apical"))?;
    let k = (basal.len().min(apical.len()) / 8).clamp(3, 12);
    let none = || Error::Singular("measure: the fit's normal equations".into());
    let fb = Series::fit(&tb, &rb, k).ok_or_else(none)?;
    let fa = Series::fit(&ta, &ra, k).ok_or_else(none)?;
    // the thickness at each basal point: its distance to the apical fit, sampled
    // finely (its spacing's error is second order: (ds)^2 / R)
    let fine: Vec<(f64, f64)> = (0..4096)
        .map(|i| {
            let t = 2.0 * PI * i as f64 / 4096.0;
            let r = fa.at(t);
            (centre.0 + r * t.cos(), centre.1 + r * t.sin())
        })
        .collect();
    let thickness: Vec<f64> = basal
        .iter()
        .map(|&p| {
            (0..fine.len())
                .map(|i| {
                    let (a, b) = (fine[i], fine[(i + 1) % fine.len()]);
                    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                    let s = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / (dx * dx + dy * dy))
                        .clamp(0.0, 1.0);
                    (p.0 - a.0 - s * dx).hypot(p.1 - a.1 - s * dy)
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let ft = Series::fit(&tb, &thickness, k).ok_or_else(none)?;
    let amps: Vec<f64> = (1..=k)
        .map(|h| {
            let (a, b, _) = fb.harmonic(h);
            a.hypot(b)
        })
        .collect();
    let n = (2..=k)
        .max_by(|&x, &y| amps[x - 1].total_cmp(&amps[y - 1]))
        .expect("k >= 3");
    let (a, b, i) = fb.harmonic(n);
    let (ta_n, tb_n, _) = ft.harmonic(n);
    // the thickness fit absorbs the apical fit's error in the same basis
    let var_t = |p: usize, q: usize| ft.var(p, q) + fa.var(p, q);
    let cov =
        |v: &dyn Fn(usize, usize) -> f64| [[v(i, i), v(i, i + 1)], [v(i + 1, i), v(i + 1, i + 1)]];
    let h = Harmonic::of((a, b), (ta_n, tb_n), cov(&|p, q| fb.var(p, q)), cov(&var_t));
    let (amp, amp_sigma, tau, tau_sigma) = (h.amplitude, h.amplitude_sigma, h.tau, h.tau_sigma);
    if amp <= (3.0 * amp_sigma).max(1e-9 * fb.coef[0]) {
        return Err(Error::NotApplicable(format!(
            "measure: the basal surface is a circle within its noise (strongest harmonic n = {n}: \
             |Y_n| = {amp:.3e} sqrt(A0), sigma {amp_sigma:.1e}): no folds, no tau"
        )));
    }
    let inside = c.apical_inside();
    let lumen = if inside { &apical } else { &basal };
    let value = |v: f64, s2: f64| Value {
        value: v,
        sigma: s2.sqrt(),
    };
    let m = RingMeasurement {
        geometry: "ring",
        apical: if inside { "inside" } else { "outside" },
        centre: [centre.0 * u, centre.1 * u],
        basal_radius: value(fb.coef[0], fb.var(0, 0)),
        apical_radius: value(fa.coef[0], fa.var(0, 0)),
        thickness: value(ft.coef[0], var_t(0, 0)),
        folds: n,
        fold_amplitude: Value {
            value: amp,
            sigma: amp_sigma,
        },
        harmonics: amps,
        tau: Value {
            value: tau.re,
            sigma: tau_sigma,
        },
        phase: crate::modes::Phase::of_measured(tau.re, tau_sigma).as_str(),
        tau_imag: tau.im,
        lumen_area: 0.5 * area2(lumen).abs(),
        unit_length: u,
        n_cells: (c.area_between() / a0).round() as usize,
        rms_basal: (fb.rss / tb.len() as f64).sqrt(),
        rms_thickness: (ft.rss / tb.len() as f64).sqrt(),
        points: (c.apical.len(), c.basal.len()),
    };
    let finite = [m.basal_radius, m.thickness, m.fold_amplitude, m.tau]
        .iter()
        .all(|v| v.value.is_finite() && v.sigma.is_finite());
    if !finite {
        return Err(Error::NotApplicable(
            "measure: an observable is not finite (a circular ring has no folds or tau)".into(),
        ));
    }
    Ok(m)
}

impl RingMeasurement {
    /// The measurements file `infer` reads: `[measured]` with value and sigma
    /// (and the folds), `[image]` with what else was found, the ring's N and
    /// apical side among it.
    pub fn to_toml(&self, source: &str, units: &str) -> String {
        let v = super::toml_value;
        format!(
            "# epiflex measure {} of {source}; lengths in sqrt(A0) = {:e} {units}\n\
             [measured]\nbasal_radius = {}\nthickness = {}\namplitude = {}\ntau = {}\nfolds = {}\n\n\
             [image]\ngeometry = \"ring\"\napical = {:?}\nn_cells = {}\nsource = {:?}\nunits = {:?}\n\
             unit_length = {:e}\nphase = {:?}\ntau_imag = {:e}\napical_radius = {:e}\n\
             lumen_area = {:e}\nrms_basal = {:e}\nrms_thickness = {:e}\napical_points = {}\n\
             basal_points = {}\n",
            env!("CARGO_PKG_VERSION"),
            self.unit_length,
            v(&self.basal_radius),
            v(&self.thickness),
            v(&self.fold_amplitude),
            v(&self.tau),
            self.folds,
            self.apical,
            self.n_cells,
            source,
            units,
            self.unit_length,
            self.phase,
            self.tau_imag,
            self.apical_radius.value,
            self.lumen_area,
            self.rms_basal,
            self.rms_thickness,
            self.points.0,
            self.points.1,
        )
    }
}

/// The contours of a ring's vertices in an image of `um` units per sqrt(A0),
/// with Gaussian noise of `noise` units on each coordinate (the tests' images).
#[cfg(test)]
pub(crate) fn contours_of(r: &crate::ring::Ring, um: f64, noise: f64, seed: u64) -> ClosedContours {
    let mut draw = super::normal_draws(seed);
    let n = r.n_cells();
    let mut surface = |f: &dyn Fn(usize) -> [f64; 2]| -> Vec<(f64, f64)> {
        let mut s: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let p = f(i);
                (um * p[0] + noise * draw(), um * p[1] + noise * draw())
            })
            .collect();
        s.push(s[0]);
        s
    };
    let basal = surface(&|i| r.basal(i));
    let apical = surface(&|i| r.apical_vertex(i));
    ClosedContours::new(apical, basal).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::minimize::{Method, Settings, Silent};
    use crate::params::{Apical, Params, RingParams};

    #[test]
    fn a_relaxed_ring_s_contours_give_back_its_radii_folds_and_tau() {
        // a ring held below its critical lumen area buckles into n = 2
        let r = RingParams {
            lumen_area: Some(0.85),
            ..RingParams::new(Params::new(20), Apical::Inside)
        };
        let model = crate::energy::RingModel::new(&r).unwrap();
        let start = crate::ring::Ring::with_lumen_area(&r, 0.85).with_mode(0.02, 2);
        let s = Settings {
            max_iter: 3000,
            ..Settings::default()
        };
        let done = crate::relax::ring::relax_ring(&model, &start, Method::Newton, &s, &mut Silent)
            .unwrap();
        let ring = &done.ring;
        // 20 points per surface: too few for the fits' harmonics; the ring's
        // vertices are what an image of 20 cells shows, so take them as they are
        let c = contours_of(ring, 7.5, 0.0, 1);
        let m = measure_ring(&c, Unit::Cells(20)).unwrap();
        assert_eq!((m.folds, m.apical), (2, "inside"));
        let cells: f64 = ring.areas().iter().sum::<f64>() / 20.0;
        // lengths come back in sqrt(A0) of the image's own cells
        assert!((m.unit_length / 7.5 - cells.sqrt()).abs() < 1e-9);
        let radii = ring.mean_radii();
        assert!((m.basal_radius.value * cells.sqrt() - radii.basal).abs() < 0.02 * radii.basal);
        assert!(m.tau.value.is_finite() && m.lumen_area > 0.0);
    }

    #[test]
    fn noise_is_in_the_sigmas_and_broken_rings_are_named() {
        let circle = |r0: f64, a: f64, n: usize, k: usize| -> Vec<(f64, f64)> {
            (0..=n)
                .map(|i| {
                    let t = 2.0 * PI * (i % n) as f64 / n as f64;
                    let r = r0 + a * (k as f64 * t).cos();
                    (r * t.cos(), r * t.sin())
                })
                .collect()
        };
        // three folds, thinner where the basal surface lies out (tau < 0)
        let mut draw = super::super::normal_draws(5);
        let mut noisy = |s: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
            let mut v: Vec<(f64, f64)> = s[..s.len() - 1]
                .iter()
                .map(|p| (p.0 + 0.01 * draw(), p.1 + 0.01 * draw()))
                .collect();
            v.push(v[0]);
            v
        };
        let c = ClosedContours::new(
            noisy(circle(6.0, 0.5, 400, 3)),
            noisy(circle(8.0, 0.3, 400, 3)),
        )
        .unwrap();
        let m = measure_ring(&c, Unit::CellArea(1.0)).unwrap();
        assert_eq!(m.folds, 3);
        assert_eq!(m.phase, "anti");
        // tau = (0.3 - 0.5) / 0.3 to first order in the amplitudes
        assert!((m.tau.value + 2.0 / 3.0).abs() < 0.1, "{:?}", m.tau);
        assert!(m.tau.sigma > 0.0 && m.tau.sigma < 0.05);
        assert!((m.basal_radius.value - 8.0).abs() < 4.0 * m.basal_radius.sigma + 1e-3);
        // a surface that does not close, one that crosses itself, crossing surfaces
        let mut open = circle(8.0, 0.3, 400, 3);
        open.pop();
        let e = ClosedContours::new(circle(6.0, 0.0, 400, 3), open).unwrap_err();
        assert!(e.to_string().contains("does not close"), "{e}");
        let mut eight = circle(8.0, 0.0, 400, 3);
        eight.swap(10, 200);
        let e = ClosedContours::new(circle(6.0, 0.0, 400, 3), eight).unwrap_err();
        assert!(e.to_string().contains("crosses itself"), "{e}");
        let e =
            ClosedContours::new(circle(8.0, 0.5, 400, 4), circle(8.0, 0.0, 400, 3)).unwrap_err();
        assert!(e.to_string().contains("cross"), "{e}");
        // a circle has no folds to measure
        let round =
            ClosedContours::new(circle(6.0, 0.0, 400, 3), circle(8.0, 0.0, 400, 3)).unwrap();
        assert!(measure_ring(&round, Unit::CellArea(1.0)).is_err());
    }
}
