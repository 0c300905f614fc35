//! Observables of an image of a cross-section (docs/model.md, "Observables
//! of an image"), each with an uncertainty from its fit's residuals:
//!
//! - **wavelength** lambda = 2 pi / q: least squares of the basal height
//!   yb(x) = c0 + c1 (x - xm) + sum_{k=1..3} [a_k cos(k q x) + b_k sin(k q x)]
//!   over q and the coefficients (q first from one sinusoid, which picks the
//!   fundamental; the harmonics then refine it); sigma from the Gauss-Newton
//!   covariance s^2 (J^T J)^-1 with s^2 = RSS / (n - p);
//! - **thickness**: the normal distance from each basal point to the apical
//!   surface (its own fit at that q, so that its noise does not bias the
//!   distance low), t(x), fitted the same way: its mean c0;
//! - **amplitude** |Y| = |a_1 - i b_1| of the basal fit: the m = 1 Fourier
//!   component (2/L) int yb e^(-iqx) dx, the same |Y| as `relax` and `branch`
//!   report (for yb = A cos(q x), |Y| = A: half the peak-to-peak height);
//! - **tau** = Re(Lambda / Y), Lambda the fundamental of t(x); the phase is its
//!   sign (in: thicker where the basal surface is highest);
//! - the tissue's end-to-end **length** (first to last basal point).
//!
//! Lengths are in units of sqrt(A0): A0 from `cell_area`, or the area between
//! the surfaces over the number of cells counted.
//!
//! ```
//! use epiflex::measure::{Contours, Unit, measure};
//! let (q, n) = (2.0 * std::f64::consts::PI / 10.0, 200);
//! let basal: Vec<(f64, f64)> = (0..n).map(|i| { let x = i as f64 * 0.15; (x, 0.5 * (q * x).cos()) }).collect();
//! let apical: Vec<(f64, f64)> = basal.iter().map(|&(x, y)| (x, y + 2.0)).collect();
//! let m = measure(&Contours::new(apical, basal).unwrap(), Unit::CellArea(1.0)).unwrap();
//! assert!((m.wavelength.value - 10.0).abs() < 1e-6);
//! assert!((m.amplitude.value - 0.5).abs() < 1e-6);
//! ```

pub mod any;
pub mod contours;
pub mod ring;

pub use contours::Contours;

use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::f64::consts::PI;

/// Harmonics of the fits (beyond the fundamental's).
pub const HARMONICS: usize = 3;

/// A measured value and its standard deviation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Value {
    pub value: f64,
    pub sigma: f64,
}

/// How the unit of length sqrt(A0) is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Unit {
    /// A0 given, in the image's units squared.
    CellArea(f64),
    /// The cells counted in the image: A0 = area between the surfaces / N.
    Cells(usize),
}

/// What `measure` finds, lengths in units of sqrt(A0).
#[derive(Debug, Clone, Serialize)]
pub struct Measurement {
    pub wavelength: Value,
    pub thickness: Value,
    pub amplitude: Value,
    pub tau: Value,
    /// "in" (tau > 0), "anti" (tau < 0), "none" (the sign not resolved at two
    /// standard errors).
    pub phase: &'static str,
    /// Im(Lambda / Y): small against tau where the surfaces are sinusoids in phase
    /// or anti-phase.
    pub tau_imag: f64,
    pub length: f64,
    /// Wavelengths in the image.
    pub wavelengths: f64,
    /// sqrt(A0) in the image's units.
    pub unit_length: f64,
    /// Root-mean-square residuals of the basal and thickness fits (sqrt(A0)).
    pub rms_basal: f64,
    pub rms_thickness: f64,
    pub points: (usize, usize),
}

/// A least-squares fit of y(x) = c0 + c1 (x - xm) + harmonics of q.
struct Fit {
    coef: DVector<f64>,
    /// (J^T J)^-1 of the linear coefficients.
    inv: DMatrix<f64>,
    rss: f64,
    n: usize,
}

fn design(xs: &[f64], xm: f64, q: f64, h: usize) -> DMatrix<f64> {
    DMatrix::from_fn(xs.len(), 2 + 2 * h, |i, j| {
        let x = xs[i];
        match j {
            0 => 1.0,
            1 => x - xm,
            _ => {
                let k = ((j - 2) / 2 + 1) as f64;
                if (j - 2) % 2 == 0 {
                    (k * q * x).cos()
                } else {
                    (k * q * x).sin()
                }
            }
        }
    })
}

fn fit(xs: &[f64], ys: &[f64], xm: f64, q: f64, h: usize) -> Option<Fit> {
    let a = design(xs, xm, q, h);
    let y = DVector::from_column_slice(ys);
    let ata = a.transpose() * &a;
    let inv = ata.clone().cholesky()?.inverse();
    let coef = &inv * (a.transpose() * &y);
    let r = &y - &a * &coef;
    Some(Fit {
        coef,
        inv,
        rss: r.norm_squared(),
        n: xs.len(),
    })
}

impl Fit {
    fn s2(&self) -> f64 {
        self.rss / (self.n as f64 - self.coef.len() as f64).max(1.0)
    }
}

/// The wavenumber of the basal surface: the best single sinusoid on a grid of q
/// (periods from the span down to four point spacings), refined by Brent's
/// minimisation, then with the harmonics.
fn wavenumber(xs: &[f64], ys: &[f64], xm: f64) -> Result<f64> {
    let span = xs[xs.len() - 1] - xs[0];
    let dx = span / (xs.len() - 1) as f64;
    let (qlo, qhi) = (PI / span, 2.0 * PI / (4.0 * dx));
    let rss = |q: f64, h: usize| fit(xs, ys, xm, q, h).map_or(f64::INFINITY, |f| f.rss);
    let m = 400;
    let grid: Vec<f64> = (0..=m)
        .map(|i| qlo * (qhi / qlo).powf(i as f64 / m as f64))
        .collect();
    let k = (0..grid.len())
        .min_by(|&a, &b| rss(grid[a], 1).total_cmp(&rss(grid[b], 1)))
        .expect("a grid");
    let (a, b) = (grid[k.saturating_sub(1)], grid[(k + 1).min(m)]);
    let (q1, _) = crate::numeric::minimize(|q| rss(q, 1), a, b, 1e-12 * b, 200)?;
    // the harmonics move the optimum a little; stay within the bracket of q1
    let (q, _) =
        crate::numeric::minimize(|q| rss(q, HARMONICS), 0.97 * q1, 1.03 * q1, 1e-12 * q1, 200)?;
    Ok(q)
}

/// sigma of q from the Gauss-Newton covariance of the fit with q free.
fn q_sigma(xs: &[f64], ys: &[f64], xm: f64, q: f64, f: &Fit) -> f64 {
    let h = HARMONICS;
    let base = design(xs, xm, q, h);
    let mut dq = DVector::zeros(xs.len());
    for (i, &x) in xs.iter().enumerate() {
        for k in 1..=h {
            let (a, b) = (f.coef[2 * k], f.coef[2 * k + 1]);
            let kf = k as f64;
            dq[i] += kf * x * (-a * (kf * q * x).sin() + b * (kf * q * x).cos());
        }
    }
    let last = base.ncols();
    let mut j = base.insert_column(last, 0.0);
    j.set_column(last, &dq);
    let s2 = f.rss / (ys.len() as f64 - j.ncols() as f64).max(1.0);
    match (j.transpose() * &j).cholesky() {
        Some(c) => (s2 * c.inverse()[(last, last)]).sqrt(),
        None => f64::NAN,
    }
}

/// The fitted curve y(x) of coefficients `c` and its first two derivatives.
fn curve(c: &DVector<f64>, xm: f64, q: f64, x: f64) -> (f64, f64, f64) {
    let (mut y, mut d1, mut d2) = (c[0] + c[1] * (x - xm), c[1], 0.0);
    for k in 1..=HARMONICS {
        let (a, b) = (c[2 * k], c[2 * k + 1]);
        let kq = k as f64 * q;
        let (s, co) = (kq * x).sin_cos();
        y += a * co + b * s;
        d1 += kq * (-a * s + b * co);
        d2 -= kq * kq * (a * co + b * s);
    }
    (y, d1, d2)
}

/// The distance from p to the fitted curve: its nearest point, a smooth function
/// of p and of the curve (as a derivative of the observables needs) except where
/// two points of the curve are equally near. The squared distance can have
/// several minima where the curve bends more sharply than p is far (a strongly
/// buckled surface): the nearest lies within the vertical distance d0 of p, so
/// a scan of [x - d0, x + d0] finds its basin and Newton, its steps held inside
/// the scan's spacing, its point. (A first version ran Newton from the point
/// straight above or below: at 15 eps_c and Gamma = 6 it landed on other minima
/// under perturbations of 1e-5, the thickness's derivatives 1e2-1e8 off.)
fn distance(c: &DVector<f64>, xm: f64, q: f64, p: (f64, f64)) -> f64 {
    let sq = |x: f64| {
        let y = curve(c, xm, q, x).0;
        (x - p.0).powi(2) + (y - p.1).powi(2)
    };
    let d0 = (curve(c, xm, q, p.0).0 - p.1).abs();
    const SCAN: i32 = 32;
    let dx = d0 / SCAN as f64;
    let mut x = p.0;
    let mut best = sq(x);
    for k in -SCAN..=SCAN {
        let t = p.0 + k as f64 * dx;
        let v = sq(t);
        if v < best {
            (x, best) = (t, v);
        }
    }
    let x0 = x;
    for _ in 0..50 {
        let (y, d1, d2) = curve(c, xm, q, x);
        let g = (x - p.0) + (y - p.1) * d1;
        let h = 1.0 + d1 * d1 + (y - p.1) * d2;
        let step = if h > 0.0 { g / h } else { g }.clamp(-dx, dx);
        x = (x - step).clamp(x0 - dx, x0 + dx);
        if step.abs() <= 1e-15 * (1.0 + x.abs()) {
            break;
        }
    }
    sq(x).sqrt()
}

/// The area between the surfaces over the x range both cover (trapezoids on the
/// union of their points).
fn area_between(c: &Contours) -> f64 {
    let (lo, hi) = (
        c.apical[0].0.max(c.basal[0].0),
        c.apical[c.apical.len() - 1]
            .0
            .min(c.basal[c.basal.len() - 1].0),
    );
    let mut xs: Vec<f64> = c
        .apical
        .iter()
        .chain(&c.basal)
        .map(|p| p.0)
        .filter(|&x| x >= lo && x <= hi)
        .chain([lo, hi])
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let gap = |x: f64| {
        contours::interpolate(&c.apical, x).unwrap_or(0.0)
            - contours::interpolate(&c.basal, x).unwrap_or(0.0)
    };
    xs.windows(2)
        .map(|w| 0.5 * (gap(w[0]) + gap(w[1])) * (w[1] - w[0]))
        .sum()
}

/// A surface's harmonic Y = a - i b and the thickness's Lambda = ta - i tb of
/// the same order: |Y| and tau = Lambda / Y, with sigmas by the delta method
/// (the two fits' coefficients independent, each with its 2x2 covariance).
pub(crate) struct Harmonic {
    pub amplitude: f64,
    pub amplitude_sigma: f64,
    pub tau: nalgebra::Complex<f64>,
    pub tau_sigma: f64,
}

impl Harmonic {
    pub(crate) fn of(
        (a, b): (f64, f64),
        (ta, tb): (f64, f64),
        cy: [[f64; 2]; 2],
        cl: [[f64; 2]; 2],
    ) -> Harmonic {
        let y = nalgebra::Complex::new(a, -b);
        let tau = nalgebra::Complex::new(ta, -tb) / y;
        let amp = y.norm();
        let quad = |g: [f64; 2], c: [[f64; 2]; 2]| {
            g[0] * g[0] * c[0][0] + 2.0 * g[0] * g[1] * c[0][1] + g[1] * g[1] * c[1][1]
        };
        // Re(L / Y) = (ta a + tb b) / (a^2 + b^2)
        let d = a * a + b * b;
        let re = (ta * a + tb * b) / d;
        let g_l = [a / d, b / d];
        let g_y = [(ta - 2.0 * a * re) / d, (tb - 2.0 * b * re) / d];
        Harmonic {
            amplitude: amp,
            amplitude_sigma: quad([a / amp, b / amp], cy).sqrt(),
            tau,
            tau_sigma: (quad(g_y, cy) + quad(g_l, cl)).sqrt(),
        }
    }
}

/// A0 in the image's units squared: given, or the area between the surfaces
/// `between` over the cells counted.
pub(crate) fn unit_area(unit: Unit, between: f64) -> Result<f64> {
    match unit {
        Unit::CellArea(a) if a > 0.0 && a.is_finite() => Ok(a),
        Unit::Cells(n) if n >= 1 => Ok(between / n as f64),
        Unit::CellArea(a) => Err(Error::InvalidParameter {
            name: "cell_area",
            value: a.to_string(),
            range: "a positive area, in the image's units squared".into(),
        }),
        Unit::Cells(n) => Err(Error::InvalidParameter {
            name: "n_cells",
            value: n.to_string(),
            range: ">= 1 cells counted in the image".into(),
        }),
    }
}

/// The observables of `c` (see the module's doc), in units of sqrt(A0).
pub fn measure(c: &Contours, unit: Unit) -> Result<Measurement> {
    let a0 = unit_area(unit, area_between(c))?;
    let u = a0.sqrt();
    let scale =
        |s: &[(f64, f64)]| -> Vec<(f64, f64)> { s.iter().map(|p| (p.0 / u, p.1 / u)).collect() };
    let (apical, basal) = (scale(&c.apical), scale(&c.basal));
    let xs: Vec<f64> = basal.iter().map(|p| p.0).collect();
    let ys: Vec<f64> = basal.iter().map(|p| p.1).collect();
    let xm = 0.5 * (xs[0] + xs[xs.len() - 1]);
    let span = xs[xs.len() - 1] - xs[0];
    let q = wavenumber(&xs, &ys, xm)?;
    let lambda = 2.0 * PI / q;
    if lambda > span {
        return Err(Error::BadFile {
            path: "contours".into(),
            message: format!(
                "fewer than one wavelength: the basal surface's best sinusoid has wavelength {:.4} but the surface spans {:.4} (in the image's units; at least one whole wavelength is needed)",
                lambda * u,
                span * u
            ),
        });
    }
    let none = || Error::Singular("measure: the fit's normal equations".into());
    let fb = fit(&xs, &ys, xm, q, HARMONICS).ok_or_else(none)?;
    let sq = q_sigma(&xs, &ys, xm, q, &fb);
    // thickness at the basal points that face the apical curve (not past its
    // ends), to the apical surface's own fit at q: the distance to a noisy
    // polyline would be biased low by its noise
    let (alo, ahi) = (apical[0].0, apical[apical.len() - 1].0);
    let (axs, ays): (Vec<f64>, Vec<f64>) = apical.iter().copied().unzip();
    let fa = fit(&axs, &ays, xm, q, HARMONICS).ok_or_else(none)?;
    // basal points up to half a wavelength past the apical data (the fit's
    // extrapolation there is mild); beyond, the images do not match
    let inside: Vec<(f64, f64)> = basal
        .iter()
        .copied()
        .filter(|p| p.0 >= alo - 0.5 * lambda && p.0 <= ahi + 0.5 * lambda)
        .collect();
    let tx: Vec<f64> = inside.iter().map(|p| p.0).collect();
    let ty: Vec<f64> = inside
        .iter()
        .map(|&p| distance(&fa.coef, xm, q, p))
        .collect();
    if tx.len() < contours::MIN_POINTS {
        return Err(Error::BadFile {
            path: "contours".into(),
            message: "the surfaces overlap in x over too few basal points to measure a thickness"
                .into(),
        });
    }
    let ft = fit(&tx, &ty, xm, q, HARMONICS).ok_or_else(none)?;
    // Y = a1 - i b1 of the basal fit (relax's normalisation, tissue::fourier_m1:
    // A for A cos), Lambda likewise of the thickness fit
    let (a1, b1) = (fb.coef[2], fb.coef[3]);
    let (ta1, tb1) = (ft.coef[2], ft.coef[3]);
    let var = |f: &Fit, i: usize, j: usize| f.s2() * f.inv[(i, j)];
    // the thickness fit absorbs the apical fit's error in the same basis (its
    // residuals do not show it): its covariance adds (slopes small)
    let var_t = |i: usize, j: usize| var(&ft, i, j) + var(&fa, i, j);
    let cov = |v: &dyn Fn(usize, usize) -> f64| [[v(2, 2), v(2, 3)], [v(3, 2), v(3, 3)]];
    let h = Harmonic::of(
        (a1, b1),
        (ta1, tb1),
        cov(&|i, j| var(&fb, i, j)),
        cov(&var_t),
    );
    let (amp, amp_sigma, tau, tau_sigma) = (h.amplitude, h.amplitude_sigma, h.tau, h.tau_sigma);
    let m = Measurement {
        wavelength: Value {
            value: lambda,
            sigma: lambda * sq / q,
        },
        thickness: Value {
            value: ft.coef[0],
            sigma: var_t(0, 0).sqrt(),
        },
        amplitude: Value {
            value: amp,
            sigma: amp_sigma,
        },
        tau: Value {
            value: tau.re,
            sigma: tau_sigma,
        },
        phase: crate::modes::Phase::of_measured(tau.re, tau_sigma).as_str(),
        tau_imag: tau.im,
        length: ((basal[basal.len() - 1].0 - basal[0].0).powi(2)
            + (basal[basal.len() - 1].1 - basal[0].1).powi(2))
        .sqrt(),
        wavelengths: span / lambda,
        unit_length: u,
        rms_basal: (fb.rss / fb.n as f64).sqrt(),
        rms_thickness: (ft.rss / ft.n as f64).sqrt(),
        points: (c.apical.len(), c.basal.len()),
    };
    let finite = [m.wavelength, m.thickness, m.amplitude, m.tau]
        .iter()
        .all(|v| v.value.is_finite() && v.sigma.is_finite());
    if !finite {
        return Err(Error::NotApplicable(
            "measure: an observable is not finite (a flat basal surface has no wavelength or tau)"
                .into(),
        ));
    }
    Ok(m)
}

/// A measured value as the measurements file writes it.
pub(crate) fn toml_value(x: &Value) -> String {
    format!("{{ value = {:e}, sigma = {:e} }}", x.value, x.sigma)
}

impl Measurement {
    /// The measurements file `infer` reads: `[measured]` with value and sigma,
    /// `[image]` with what else was found.
    pub fn to_toml(&self, source: &str, units: &str) -> String {
        let v = toml_value;
        format!(
            "# epiflex measure {} of {source}; lengths in sqrt(A0) = {:e} {units}\n\
             [measured]\nwavelength = {}\nthickness = {}\namplitude = {}\ntau = {}\n\n\
             [image]\nsource = {:?}\nunits = {:?}\nunit_length = {:e}\nphase = {:?}\ntau_imag = {:e}\n\
             length = {:e}\nwavelengths = {:e}\nrms_basal = {:e}\nrms_thickness = {:e}\n\
             apical_points = {}\nbasal_points = {}\n",
            env!("CARGO_PKG_VERSION"),
            self.unit_length,
            v(&self.wavelength),
            v(&self.thickness),
            v(&self.amplitude),
            v(&self.tau),
            source,
            units,
            self.unit_length,
            self.phase,
            self.tau_imag,
            self.length,
            self.wavelengths,
            self.rms_basal,
            self.rms_thickness,
            self.points.0,
            self.points.1,
        )
    }
}

/// Standard normal draws from a seeded generator (Box-Muller), the noise of the
/// tests' synthetic images.
#[cfg(test)]
pub(crate) fn normal_draws(seed: u64) -> impl FnMut() -> f64 {
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    move || {
        let (u, v): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random::<f64>());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
}

#[cfg(test)]
mod tests;
