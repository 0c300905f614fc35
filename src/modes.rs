//! Fourier observables of a periodic shape (docs/model.md, "Modes and linear
//! stability"): the complex amplitude of a mode of a sequence over the vertex
//! index, every harmonic at once by FFT, and the thickness modulation
//! tau = Lambda / Y with its phase. The same definitions serve the Bloch
//! eigenvectors, relaxed shapes, branches and images.

use crate::schema::Columns;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Phase of the thickness modulation relative to the basal undulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Columns)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// tau > 0: thicker where the basal surface is highest.
    In,
    /// tau < 0: thicker in the grooves.
    Anti,
    /// No measurable modulation (flat tissue, or |tau| at round-off).
    None,
}

impl Phase {
    /// Phase from a thickness modulation; |tau| <= `PHASE_TOL` counts as none.
    pub fn of(tau: Option<f64>) -> Phase {
        match tau {
            Some(t) if t > PHASE_TOL => Phase::In,
            Some(t) if t < -PHASE_TOL => Phase::Anti,
            _ => Phase::None,
        }
    }

    /// tau as reported: zero where it is zero within its error (|tau| <=
    /// [`PHASE_TOL`], the phase "none"), so that round-off is never printed as
    /// a value.
    ///
    /// ```
    /// use epiflex::modes::Phase;
    /// assert_eq!(Phase::reported(-1.1e-14), 0.0);
    /// assert_eq!(Phase::reported(2.4e-4), 2.4e-4);
    /// ```
    pub fn reported(tau: f64) -> f64 {
        if tau.abs() <= PHASE_TOL { 0.0 } else { tau }
    }

    /// The phase of a measured tau of standard error `sigma`: none where the
    /// sign is not resolved at two standard errors (an image's tau of 0.001 +-
    /// 0.01 is neither thicker at the crests nor in the grooves).
    ///
    /// ```
    /// use epiflex::modes::Phase;
    /// assert_eq!(Phase::of_measured(-0.04, 0.005), Phase::Anti);
    /// assert_eq!(Phase::of_measured(0.001, 0.01), Phase::None);
    /// ```
    pub fn of_measured(tau: f64, sigma: f64) -> Phase {
        if tau.abs() <= 2.0 * sigma.abs() {
            Phase::None
        } else {
            Phase::of(Some(tau))
        }
    }

    /// "in", "anti" or "none".
    pub fn as_str(&self) -> &'static str {
        match self {
            Phase::In => "in",
            Phase::Anti => "anti",
            Phase::None => "none",
        }
    }
}

/// |tau| below this is reported as phase "none": round-off of l_j / y_j
/// amplitudes sits around 1e-12 for amplitudes down to 1e-4.
pub const PHASE_TOL: f64 = 1e-9;

/// Amplitudes below this (in sqrt(A0)) count as a flat tissue: no tau.
pub const FLAT_AMPLITUDE: f64 = 1e-9;

/// m = 1 Fourier observables of a shape (docs/model.md, "Modes and linear stability").
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModeShape {
    /// Buckling amplitude |Y| of the basal height.
    pub amplitude: f64,
    /// Complex m = 1 amplitude Y of yb_j, as (re, im).
    pub y1: [f64; 2],
    /// Complex m = 1 amplitude Lambda of l_j, as (re, im).
    pub lambda1: [f64; 2],
    /// tau = Re(Lambda / Y); None for a flat tissue.
    pub tau: Option<f64>,
    /// Im(Lambda / Y), a numerical check (0 for a clean mode).
    pub tau_imag: Option<f64>,
    /// sign(tau).
    pub phase: Phase,
}

/// Complex amplitude of the m = 1 Fourier mode of a periodic sequence:
/// f_j = Re(c e^{2 pi i j / N}) + other modes gives c = (2/N) sum_j f_j e^{-2 pi i j / N}.
pub fn fourier_m1(values: &[f64]) -> [f64; 2] {
    fourier_m(values, 1)
}

/// The complex amplitudes of every Fourier mode m = 0..=N/2 of a periodic
/// sequence, normalised as [`fourier_m`], by one FFT (where many modes are
/// wanted: N single sums would cost O(N^2)).
pub fn harmonics(values: &[f64]) -> Vec<[f64; 2]> {
    use epiflex_fft::{Complex64, Plan};
    let n = values.len();
    let mut z: Vec<Complex64> = values.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    Plan::forward(n).process(&mut z);
    let f = 2.0 / n as f64;
    z[..=n / 2].iter().map(|c| [f * c.re, f * c.im]).collect()
}

/// The mode m in `from..=N/2` of the largest amplitude of a periodic sequence.
pub fn dominant_mode(values: &[f64], from: usize) -> usize {
    let h = harmonics(values);
    (from..h.len())
        .max_by(|&a, &b| h[a][0].hypot(h[a][1]).total_cmp(&h[b][0].hypot(h[b][1])))
        .unwrap_or(from)
}

/// Complex amplitude of Fourier mode m, normalised as [`fourier_m1`] (the
/// amplitude of f_j = A cos(2 pi m j / N) is A, for 0 < m < N/2).
pub fn fourier_m(values: &[f64], m: usize) -> [f64; 2] {
    let n = values.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (j, v) in values.iter().enumerate() {
        let (s, c) = (2.0 * PI * ((m * j) % values.len()) as f64 / n).sin_cos();
        re += v * c;
        im -= v * s;
    }
    [2.0 * re / n, 2.0 * im / n]
}

impl ModeShape {
    /// tau = Lambda / Y from the complex m = 1 amplitudes of l_j and yb_j.
    pub fn from_amplitudes(y1: [f64; 2], lambda1: [f64; 2]) -> Self {
        let amplitude = y1[0].hypot(y1[1]);
        let (tau, tau_imag) = if amplitude > FLAT_AMPLITUDE {
            let d = y1[0] * y1[0] + y1[1] * y1[1];
            let re = Phase::reported((lambda1[0] * y1[0] + lambda1[1] * y1[1]) / d);
            let im = (lambda1[1] * y1[0] - lambda1[0] * y1[1]) / d;
            (Some(re), Some(im))
        } else {
            (None, None)
        };
        ModeShape {
            amplitude,
            y1,
            lambda1,
            tau,
            tau_imag,
            phase: Phase::of(tau),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tau_at_round_off_is_reported_as_zero_with_no_phase() {
        // Gamma = 4 alone: the critical mode's tau is -1.1e-14, printed before as a value
        let m = ModeShape::from_amplitudes([0.3, 0.0], [-3.3e-15, 1e-16]);
        assert_eq!((m.tau, m.phase), (Some(0.0), Phase::None));
        let m = ModeShape::from_amplitudes([0.3, 0.0], [7.2e-5, 0.0]);
        assert_eq!(m.phase, Phase::In);
        assert!((m.tau.unwrap() - 2.4e-4).abs() < 1e-15);
    }

    #[test]
    fn fourier_recovers_a_cosine_with_phase() {
        let n = 16;
        let v: Vec<f64> = (0..n)
            .map(|j| 0.3 * (2.0 * PI * j as f64 / n as f64 + 0.7).cos() + 0.1)
            .collect();
        let c = fourier_m1(&v);
        assert!((c[0].hypot(c[1]) - 0.3).abs() < 1e-14);
        assert!((c[1].atan2(c[0]) - 0.7).abs() < 1e-13);
    }

    #[test]
    fn tau_sign_follows_the_phase() {
        let s = ModeShape::from_amplitudes([0.1, 0.0], [-0.02, 0.0]);
        assert_eq!(s.phase, Phase::Anti);
        assert!((s.tau.unwrap() + 0.2).abs() < 1e-15);
        let flat = ModeShape::from_amplitudes([0.0, 0.0], [0.0, 0.0]);
        assert_eq!(flat.tau, None);
        assert_eq!(flat.phase, Phase::None);
    }

    #[test]
    fn the_fft_harmonics_are_the_single_sums() {
        let v: Vec<f64> = (0..12)
            .map(|j| (0.7 * j as f64).sin() + 0.1 * j as f64)
            .collect();
        for (m, c) in harmonics(&v).iter().enumerate() {
            let d = fourier_m(&v, m);
            assert!(
                (c[0] - d[0]).abs() < 1e-13 && (c[1] - d[1]).abs() < 1e-13,
                "mode {m}"
            );
        }
        assert_eq!(dominant_mode(&v, 1), 1);
    }
}
