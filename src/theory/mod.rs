//! The continuum theory of the paper: mu(q) three ways, the optimal wavenumber,
//! and every closed form of the model document's table, each with its regime of validity.
//!
//! Which form each result uses:
//! - [`MuForm::Series`]: the small-q series of the main text (eq. critical_mu); for
//!   a != 1 the SI's mu^a ("Variation of thickness through ... area"), which
//!   reduces to it at a = 1. The closed forms all derive from it.
//! - [`MuForm::Rational`]: mu = alpha/beta, the SI's truncation of eq. polinom to
//!   first order in mu, i.e. mu = -c0/c1 of that polynomial. The SI's printed
//!   alpha and beta do not reproduce -c0/c1 (nor the series) except at
//!   Gamma = 4, Delta = B = K = 0 — e.g. Gamma = 3.5, q = 0.05, Delta = B = K = 0:
//!   printed alpha/beta = 6.689e-4, -c0/c1 = 6.2533e-4, series 6.2568e-4 — so
//!   the rational form is computed from the polynomial itself (a slip of the
//!   printed text, corrected here).
//! - [`MuForm::Polynomial`]: the exact physical root of eq. polinom (quadratic in mu).
//!
//! Rational and polynomial forms exist for a = 1 only (the SI gives no
//! polynomial for a != 1); they are an error otherwise.

use crate::error::{Error, Result};
use crate::numeric::brent;
use crate::params::Params;
use num_dual::Dual64;

use crate::schema::Columns;
use serde::Serialize;
use std::f64::consts::PI;

use crate::numeric::Real;

/// Which expression of mu(q) to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MuForm {
    /// Small-q series (main text eq. critical_mu; SI mu^a for a != 1).
    Series,
    /// SI alpha/beta = -c0/c1 of eq. polinom.
    Rational,
    /// Physical root of the full quadratic eq. polinom.
    Polynomial,
}

/// Material constants the theory needs (h = sqrt(Gamma a)).
#[derive(Debug, Clone, Copy)]
pub struct Theory {
    /// Gamma
    pub gamma: f64,
    /// Delta
    pub delta: f64,
    /// B
    pub b: f64,
    /// K
    pub k: f64,
    /// a
    pub a: f64,
}

impl Theory {
    /// The theory's constants from validated parameters.
    pub fn new(p: &Params) -> Self {
        Theory {
            gamma: p.gamma,
            delta: p.delta,
            b: p.bm_rigidity,
            k: p.stroma_modulus,
            a: p.cell_area,
        }
    }

    /// Cell height H = sqrt(Gamma a) (h of the main text at a = 1).
    pub fn h(&self) -> f64 {
        (self.gamma * self.a).sqrt()
    }

    /// c2 = B - Delta^2 H^4 / (8 Gamma^2) + 1/4, the series' q^2 coefficient:
    /// the epithelium's bending rigidity.
    pub fn bending_coefficient(&self) -> f64 {
        let (d, hh) = (self.delta, self.h() * self.h());
        let h4 = hh * hh;
        self.b - d * d * h4 / (8.0 * (self.gamma * self.gamma)) + 0.25
    }

    /// Small-q series of mu(q), generic (main text eq. critical_mu; SI mu^a).
    pub fn mu_series<D: Real>(&self, q: D) -> D {
        let (g, d, b, k) = (self.gamma, self.delta, self.b, self.k);
        let hh = self.h() * self.h(); // H^2
        let h4 = hh * hh;
        let g2 = g * g;
        let c1 = hh * k * (h4 + 2.0 * d * hh - 2.0) / (8.0 * g2);
        let c2 = self.bending_coefficient();
        let c3 = h4 * k * (g2 + h4 + 10.0) / (32.0 * g2 * g2);
        let c4 = (4.0 * b * g2 * hh * (h4 + 2.0 * d * hh - 2.0) + hh * h4 * (g2 - d * d))
            / (32.0 * g2 * g2);
        q.recip() * k + q * c1 + q * q * c2 + q.powi(3) * c3 + q.powi(4) * c4
    }

    /// Coefficients (c0, c1, c2) of SI eq. polinom, c0 + c1 mu + c2 mu^2 = 0 (a = 1).
    pub fn polynomial<D: Real>(&self, q: D) -> [D; 3] {
        let (g, d, b, k) = (self.gamma, self.delta, self.b, self.k);
        let p = |n: i32| q.powi(n);
        let g_ = |n: i32| g.powi(n);
        // zeroth order in mu (transcribed term by term from the SI)
        let c0 = p(15) * (3.0 * k * g_(2))
            + p(14) * (6.0 * g_(4) + 12.0 * g_(2) - 4.0 * g_(2) * d * d + 24.0 * g_(4) * b)
            + p(13) * (16.0 * k * g_(3) + 16.0 * k * g)
            + p(12)
                * (40.0 * g_(5) - 16.0 * g_(3) - 32.0 * g_(3) * d * d
                    + 128.0 * g_(5) * b
                    + 128.0 * g_(3) * b)
            + p(11) * (72.0 * k * g_(4) - 64.0 * k * g_(2) + 64.0 * k * g_(3) * d)
            + p(10)
                * (96.0 * g_(6) + 128.0 * g_(4) - 96.0 * g_(4) * d * d + 384.0 * g_(6) * b
                    - 512.0 * g_(4) * b
                    + 512.0 * g_(5) * d * b)
            + p(9) * (256.0 * k * g_(5) + 512.0 * k * g_(3))
            + p(8)
                * (256.0 * g_(7) + 512.0 * g_(5) - 512.0 * g_(5) * d * d
                    + 1024.0 * g_(7) * b
                    + 3072.0 * g_(5) * b)
            + p(7) * (640.0 * k * g_(6) - 1024.0 * k * g_(4) + 1024.0 * k * g_(5) * d)
            + p(6)
                * (512.0 * g_(8) - 512.0 * g_(6) * d * d + 2048.0 * g_(8) * b - 4096.0 * g_(6) * b
                    + 4096.0 * g_(7) * d * b)
            + p(5) * (1024.0 * k * g_(7) + 5120.0 * k * g_(5))
            + p(4) * (4096.0 * g_(7) - 2048.0 * g_(7) * d * d + 16384.0 * g_(7) * b)
            + p(3) * (2048.0 * k * g_(8) - 4096.0 * k * g_(6) + 4096.0 * k * g_(7) * d)
            + q * (16384.0 * k * g_(7));
        // first order in mu
        let c1 = p(15) * (-k * g)
            + p(14) * (-2.0 * g_(3) + 8.0 * g - 8.0 * g_(3) * b)
            + p(13) * (8.0 * k * g_(2) + 16.0 * k)
            + p(12) * (8.0 * g_(4) + 32.0 * g_(2) + 64.0 * g_(4) * b + 128.0 * g_(2) * b)
            + p(11) * (-56.0 * k * g_(3) - 64.0 * k * g)
            + p(10) * (-32.0 * g_(5) - 256.0 * g_(3) - 384.0 * g_(5) * b - 512.0 * g_(3) * b)
            + p(9) * (128.0 * k * g_(4) + 512.0 * k * g_(2))
            + p(8) * (-256.0 * g_(6) + 2048.0 * g_(4) + 512.0 * g_(6) * b + 3072.0 * g_(4) * b)
            + p(7) * (-640.0 * k * g_(5) - 1024.0 * k * g_(3))
            + p(6) * (-5120.0 * g_(5) - 2048.0 * g_(7) * b - 4096.0 * g_(5) * b)
            + p(5) * (512.0 * k * g_(6) + 5120.0 * k * g_(4))
            + p(4) * (-2048.0 * g_(8) + 12288.0 * g_(6) + 16384.0 * g_(6) * b)
            + p(3) * (-2048.0 * k * g_(7) - 4096.0 * k * g_(5))
            + p(2) * (-16384.0 * g_(7))
            + q * (16384.0 * k * g_(6));
        // second order in mu
        let c2 = p(14) * (-4.0) + p(12) * (48.0 * g) - p(10) * (384.0 * g_(2))
            + p(8) * (1536.0 * g_(3))
            - p(6) * (5120.0 * g_(4))
            + p(4) * (8192.0 * g_(5))
            - p(2) * (16384.0 * g_(6));
        [c0, c1, c2]
    }

    fn require_unit_area(&self, form: MuForm) -> Result<()> {
        if (self.a - 1.0).abs() > 1e-12 {
            return Err(Error::InvalidParameter {
                name: "cell_area",
                value: self.a.to_string(),
                range: format!(
                    "cell_area = 1 for the {form:?} form of mu(q) (the SI gives it for a = 1 only)"
                ),
            });
        }
        Ok(())
    }

    /// mu(q) in the chosen form, generic over the number type.
    pub fn mu<D: Real>(&self, form: MuForm, q: D) -> Result<D> {
        match form {
            MuForm::Series => Ok(self.mu_series(q)),
            MuForm::Rational => {
                self.require_unit_area(form)?;
                let [c0, c1, _] = self.polynomial(q);
                Ok(-c0 / c1)
            }
            MuForm::Polynomial => {
                self.require_unit_area(form)?;
                let [c0, c1, c2] = self.polynomial(q);
                // c2 < 0 for small q; the physical root is the one that tends to the
                // series (the other tends to -Gamma).
                let disc = c1 * c1 - c0 * c2 * 4.0;
                if disc.re() < 0.0 {
                    return Err(Error::NoRoot(format!(
                        "polinom has no real root at q = {}",
                        q.re()
                    )));
                }
                let s = disc.sqrt();
                let r1 = (-c1 + s) / (c2 * 2.0);
                let r2 = (-c1 - s) / (c2 * 2.0);
                Ok(if r1.re() > r2.re() { r1 } else { r2 })
            }
        }
    }

    /// Size of the term the rational form drops, relative to the one it keeps:
    /// |c2 mu| / |c1| at mu = -c0/c1 (SI eq. polinom is c0 + c1 mu + c2 mu^2 = 0,
    /// and the rational form neglects c2 mu^2 against c1 mu).
    ///
    /// With a stroma, c1 = 16384 Gamma^6 q (K - Gamma q) + O(q^3) changes sign at
    /// q ~ K/Gamma: the rational form has a pole there, and below it (where
    /// mu ~ K/q is not small against Gamma) the dropped term is as large as the
    /// kept one, so mu_rational is meaningless (e.g. K = 0.01, q = 0.001: -6.67
    /// against 10.0 from the series and the polynomial).
    pub fn rational_truncation(&self, q: f64) -> Result<f64> {
        self.require_unit_area(MuForm::Rational)?;
        let [c0, c1, c2] = self.polynomial(q);
        let mu = -c0 / c1;
        Ok((c2 * mu / c1).abs())
    }

    /// mu(q) in the rational form where its truncation is valid
    /// ([`Theory::rational_truncation`] <= [`RATIONAL_MAX_TRUNCATION`]), else None.
    pub fn mu_rational_checked(&self, q: f64) -> Result<Option<f64>> {
        let mu = self.mu(MuForm::Rational, q)?;
        Ok(
            (self.rational_truncation(q)? <= RATIONAL_MAX_TRUNCATION && mu.is_finite())
                .then_some(mu),
        )
    }

    /// Optimal wavenumber: the minimiser of mu(q) over q > 0 in the chosen form, or
    /// None when mu is smallest as q -> 0 (buckling: the tissue length sets q).
    pub fn q0(&self, form: MuForm) -> Result<Option<f64>> {
        let f = |q: f64| self.mu(form, q);
        // log grid for the global minimum, then Brent on dmu/dq between its neighbours
        let qs: Vec<f64> = (0..=240)
            .map(|i| 10f64.powf(-4.0 + 4.5 * i as f64 / 240.0))
            .collect();
        let mut vals = Vec::with_capacity(qs.len());
        for &q in &qs {
            // the rational form only where its truncation holds
            vals.push(match form {
                MuForm::Rational => self.mu_rational_checked(q)?.unwrap_or(f64::NAN),
                _ => f(q)?,
            });
        }
        // The lowest interior local minimum. With a stroma mu > 0 near its minimum,
        // and the rational form has a pole near q = K/Gamma with negative values
        // below it, which is no minimum: there only positive values count.
        let ok = |i: usize| vals[i].is_finite() && (self.k == 0.0 || vals[i] > 0.0);
        let k = (1..qs.len() - 1)
            .filter(|&i| {
                ok(i - 1) && ok(i) && ok(i + 1) && vals[i] <= vals[i - 1] && vals[i] <= vals[i + 1]
            })
            .min_by(|&a, &b| vals[a].total_cmp(&vals[b]));
        let Some(k) = k else {
            if (0..qs.len()).all(ok) && vals.windows(2).all(|w| w[1] >= w[0]) {
                return Ok(None); // increasing from q -> 0: buckling
            }
            if (0..qs.len()).all(ok) && vals.windows(2).all(|w| w[1] <= w[0]) {
                return Err(Error::NoRoot(format!(
                    "mu(q) keeps decreasing up to q = {} ({form:?} form): no optimum in its range",
                    qs[qs.len() - 1]
                )));
            }
            return Err(Error::NoRoot(format!(
                "mu(q) has no minimum on q in [1e-4, 30] ({form:?} form)"
            )));
        };
        let dmu = |q: f64| {
            self.mu(form, Dual64::from(q).derivative())
                .map(|d| d.eps)
                .unwrap_or(f64::NAN)
        };
        brent(dmu, qs[k - 1], qs[k + 1], 1e-14, 200).map(Some)
    }

    // ---- closed forms (docs/model.md table; equations named as in the paper) ----

    /// mu_0 = pi^2 / L^2 (K = B = Delta = 0, buckling).
    pub fn mu_0(&self, l: f64) -> f64 {
        PI * PI / (l * l)
    }

    /// eps_0 = pi^2 / (2 h^2 L^2) (eq. crit_strain).
    pub fn eps_0(&self, l: f64) -> f64 {
        PI * PI / (2.0 * self.h().powi(2) * l * l)
    }

    /// eps_c^\[B\] = eps_0 (1 + 4B) (K = Delta = 0).
    pub fn eps_c_b(&self, l: f64) -> f64 {
        self.eps_0(l) * (1.0 + 4.0 * self.b)
    }

    /// eps_buck^\[Delta,B\] = eps_0 (1 - Delta^2/2 + 4B) (K = 0, |Delta| < Delta_c^\[B\]).
    pub fn eps_buck(&self, l: f64) -> f64 {
        self.eps_0(l) * (1.0 - self.delta * self.delta / 2.0 + 4.0 * self.b)
    }

    /// Delta_c^\[B\] = sqrt(2 (1 + 4B)) (eq. optimal_vector_delta_b).
    pub fn delta_c(&self) -> f64 {
        delta_c(self.b)
    }

    /// eps_wrink^\[Delta,B\] = -(1 + 4B)(|Delta| - Delta_c)^2 / (2 (h^4 - 2)).
    pub fn eps_wrink(&self) -> f64 {
        let x = self.delta.abs() - self.delta_c();
        -(1.0 + 4.0 * self.b) * x * x / (2.0 * (self.h().powi(4) - 2.0))
    }

    /// eps_wrink to first order in |Delta| - Delta_c, corrected for B > 0: the minimum
    /// -c2^2 / (4 c4) of the series mu = c2 q^2 + c4 q^4 over 2 h^2,
    /// eps = -Delta_c^2 (|Delta| - Delta_c)^2 / (4 (h^4 (1 + 4B) + 8 B h^2 Delta_c - 16 B - 2)).
    ///
    /// Equal to the paper's [`Theory::eps_wrink`] at B = 0. For B > 0 the printed form
    /// overestimates |eps_c| (1.8 times at B = 0.1, 3.6 times at B = 0.3, measured on
    /// the discrete model), this one follows the model within 5 %.
    pub fn eps_wrink_first_order(&self) -> f64 {
        let (b, h2, dc) = (self.b, self.h().powi(2), self.delta_c());
        let x = self.wrinkling_excess();
        let den = h2 * h2 * (1.0 + 4.0 * b) + 8.0 * b * h2 * dc - 16.0 * b - 2.0;
        -dc * dc * x * x / (4.0 * den)
    }

    /// q0^\[Delta,B\] = 2^(5/4) (|Delta| - Delta_c)^(1/2) / sqrt(h^2 - 2/h^2) (eq. optimal_wave_vector_db),
    /// as printed: right to first order at B = 0 only (see [`Theory::q0_delta_b_first_order`]).
    /// NaN (undefined) outside the wrinkling regime |Delta| > Delta_c.
    pub fn q0_delta_b(&self) -> f64 {
        let h2 = self.h().powi(2);
        2f64.powf(1.25) * self.wrinkling_excess().sqrt() / (h2 - 2.0 / h2).sqrt()
    }

    /// |Delta| - Delta_c^\[B\] in the wrinkling regime, NaN outside it.
    fn wrinkling_excess(&self) -> f64 {
        let x = self.delta.abs() - self.delta_c();
        if x > 0.0 { x } else { f64::NAN }
    }

    /// q0^\[Delta,B\] to first order in |Delta| - Delta_c, corrected for B > 0:
    /// q0^2 = 4 h^2 Delta_c (|Delta| - Delta_c) / (h^4 (1 + 4B) + 8 B h^2 Delta_c - 16 B - 2).
    ///
    /// The expansion of both the series' minimiser and the SI's exact q0_D_B. The
    /// main text's form (see [`Theory::q0_delta_b`]) equals it at B = 0 only: at
    /// B = 0.1, h = 2 its q0^2 slope is 1.62 against the true 1.11.
    pub fn q0_delta_b_first_order(&self) -> f64 {
        let (b, h2, dc) = (self.b, self.h().powi(2), self.delta_c());
        let den = h2 * h2 * (1.0 + 4.0 * b) + 8.0 * b * h2 * dc - 16.0 * b - 2.0;
        (4.0 * h2 * dc * self.wrinkling_excess() / den).sqrt()
    }

    /// q0^\[Delta,B\], the SI's exact form (SI eq. q0_D_B).
    pub fn q0_delta_b_exact(&self) -> f64 {
        let (d, b, h) = (self.delta, self.b, self.h());
        let num = -8.0 * b + d * d - 2.0;
        if num <= 0.0 {
            return f64::NAN; // buckling: no wrinkling wavenumber
        }
        let den = 64.0 * b * b
            + 8.0 * b * (2.0 * h * h * d - d * d + 6.0)
            + (h.powi(4) - 8.0) * d * d
            + 12.0;
        2.0 * h * num.sqrt() / den.sqrt()
    }

    /// eps_c^\[K\] = 3 2^(-7/3) h^-2 K^(2/3) (Delta = B = 0).
    pub fn eps_c_k(&self) -> f64 {
        3.0 * 2f64.powf(-7.0 / 3.0) * self.k.powf(2.0 / 3.0) / self.h().powi(2)
    }

    /// mu_c^\[K\] = 3 2^(-4/3) K^(2/3).
    pub fn mu_c_k(&self) -> f64 {
        3.0 * 2f64.powf(-4.0 / 3.0) * self.k.powf(2.0 / 3.0)
    }

    /// q0^\[K\] = (2K)^(1/3) (SI eq. q_K).
    pub fn q0_k(&self) -> f64 {
        (2.0 * self.k).cbrt()
    }

    /// q0^\[K\], the SI's exact root: the positive root of 4 Gamma q^3 + K (Gamma^2 - 2) q^2 - 8 Gamma K = 0,
    /// q0 = [eta + (Gamma^2-2)^2 K^2 / eta - (Gamma^2-2) K] / (12 Gamma).
    pub fn q0_k_exact(&self) -> f64 {
        let (g, k) = (self.gamma, self.k);
        let c = g * g - 2.0;
        let inner = 864.0 * g.powi(6) * k * k - g.powi(3) * c.powi(3) * k.powi(4);
        let eta = (-(c.powi(3)) * k.powi(3)
            + 24.0 * 6f64.sqrt() * inner.max(0.0).sqrt()
            + 1728.0 * g.powi(3) * k)
            .cbrt();
        (eta + c * c * k * k / eta - c * k) / (12.0 * g)
    }

    /// q0^\[K,Delta,B\] = q0^\[K\] (1 + (Delta^2 - 8B)/6) (eq. optimal_wave_vector_k_delta_b).
    pub fn q0_k_delta_b(&self) -> f64 {
        self.q0_k() * (1.0 + (self.delta * self.delta - 8.0 * self.b) / 6.0)
    }

    /// tau^\[B\] = 4 pi^4 B / L^4 (eq. tauB).
    pub fn tau_b(&self, l: f64) -> f64 {
        4.0 * PI.powi(4) * self.b / l.powi(4)
    }

    /// tau^\[K\] = 2^(-5/3) K^(4/3) (eq. tauK).
    pub fn tau_k(&self) -> f64 {
        2f64.powf(-5.0 / 3.0) * self.k.powf(4.0 / 3.0)
    }

    /// tau_buck^\[Delta,B\] with the SI's L^-4 correction (SI eq. tau_D_B_buck; eq. tauD at B = 0
    /// to leading order).
    pub fn tau_buck(&self, l: f64) -> f64 {
        let (d, b, g) = (self.delta, self.b, self.gamma);
        let sg = g.sqrt();
        -d * PI * PI / (l * l)
            + (8.0 * PI.powi(4) * b * (g.powf(1.5) + d)
                + PI.powi(4) * d * (g.powf(2.5) - 4.0 * sg - d * d + 2.0))
                / (2.0 * g.powf(1.5) * l.powi(4))
    }

    /// tau_wrink^\[Delta,B\] = -Delta sqrt(2 + 8B) (|Delta| - sqrt(2 + 8B)) / (h^2 - 2/h^2)
    /// (eq. tauDw; the SI writes Gamma - 2/Gamma, the same since Gamma = h^2).
    pub fn tau_wrink(&self) -> f64 {
        let dc = self.delta_c();
        let h2 = self.h().powi(2);
        -self.delta * dc * (self.delta.abs() - dc) / (h2 - 2.0 / h2)
    }

    /// tau^\[K,Delta,B\] = tau^\[K\] (1 - 4B/3 - 2^(1/3) Delta K^(-2/3) (1 - 4B/3)^2) (eq. modulation_k_delta_b).
    pub fn tau_k_delta_b(&self) -> f64 {
        let r = 1.0 - 4.0 * self.b / 3.0;
        self.tau_k() * (r - 2f64.cbrt() * self.delta * self.k.powf(-2.0 / 3.0) * r * r)
    }

    /// Delta_i^\[B,K\] = 2^(-1/3) K^(2/3) / (1 - 4B/3), where the phase inverts.
    pub fn delta_i(&self) -> f64 {
        2f64.powf(-1.0 / 3.0) * self.k.powf(2.0 / 3.0) / (1.0 - 4.0 * self.b / 3.0)
    }

    /// SI area variant: Delta_c,a^\[B\] = sqrt(2 (1 + 4B) Gamma^2) / H^2.
    pub fn delta_c_area(&self) -> f64 {
        (2.0 * (1.0 + 4.0 * self.b) * self.gamma * self.gamma).sqrt() / self.h().powi(2)
    }

    /// SI area variant: q0,a^\[Delta,B\] (exact form of the SI).
    pub fn q0_delta_b_area(&self) -> f64 {
        let (d, b, g, hh) = (self.delta, self.b, self.gamma, self.h().powi(2));
        let num = 2.0 * d * d * hh * hh - 4.0 * (4.0 * b + 1.0) * g * g;
        let den =
            4.0 * b * hh * (hh * hh + 2.0 * d * hh - 2.0) + hh.powi(3) * (1.0 - d * d / (g * g));
        if num <= 0.0 {
            return f64::NAN; // buckling: no wrinkling wavenumber
        }
        (num / den).sqrt()
    }

    /// Stroma Lagrangian density L_K = K_bar [(y'' + 2h y' + 2h^2 y)^2 + 4h^4 y^2] / (16 h^4),
    /// with the paper's slip "2 h y" corrected to "2 h^2 y" (it comes from
    /// y_{i+1} = y + y'/h + y''/(2 h^2)).
    pub fn stroma_density(&self, k_bar: f64, y: f64, dy: f64, ddy: f64) -> f64 {
        let h = self.h();
        let s = ddy + 2.0 * h * dy + 2.0 * h * h * y;
        k_bar * (s * s + 4.0 * h.powi(4) * y * y) / (16.0 * h.powi(4))
    }
}

/// One closed form of the paper, with its regime and whether it applies here.
#[derive(Debug, Clone, Serialize)]
pub struct ClosedForm {
    /// Machine name.
    pub name: &'static str,
    /// Value (computed even outside its regime); None where the form is undefined
    /// for these parameters (e.g. K^(-2/3) at K = 0).
    pub value: Option<f64>,
    /// Whether the parameters lie inside the form's regime of validity.
    pub applicable: bool,
    /// The regime, in words.
    pub regime: &'static str,
    /// Where it comes from in the paper.
    pub equation: &'static str,
}

/// Instability and phase predicted by the theory.
#[derive(Debug, Clone, Copy, Serialize, Columns)]
pub struct Prediction {
    /// "buckling" (q0 = 2 pi / L) or "wrinkling" (q0 > 0).
    pub instability: &'static str,
    /// Predicted phase of the thickness modulation.
    pub phase: crate::modes::Phase,
    /// The tau the phase is read from.
    pub tau: f64,
}

/// Largest relative size of the dropped c2 mu^2 term at which the rational form of
/// mu(q) is reported (5 %).
pub const RATIONAL_MAX_TRUNCATION: f64 = 0.05;

/// "Small" for the perturbative forms in Delta and B (q0^\[K,Delta,B\], tau^\[K,Delta,B\]).
pub const SMALL_DELTA: f64 = 0.5;
/// See [`SMALL_DELTA`].
pub const SMALL_B: f64 = 0.25;
/// "Small" K for the asymptotic stroma forms ((2K)^(1/3) <= 0.6).
pub const SMALL_K: f64 = 0.1;

impl Theory {
    /// Buckling or wrinkling, and the phase, for a tissue of length `l`.
    pub fn predict(&self, l: f64) -> Prediction {
        let wrinkles = self.k > 0.0 || self.delta.abs() > self.delta_c();
        let tau = if self.k > 0.0 {
            self.tau_k_delta_b()
        } else if wrinkles {
            self.tau_wrink()
        } else {
            self.tau_buck(l)
        };
        Prediction {
            instability: if wrinkles { "wrinkling" } else { "buckling" },
            phase: crate::modes::Phase::of(Some(tau)),
            tau,
        }
    }

    /// Every closed form of the model document's table for a tissue of length `l`, flagged.
    pub fn closed_forms(&self, l: f64) -> Vec<ClosedForm> {
        let (d, b, k) = (self.delta, self.b, self.k);
        let zero = |x: f64| x == 0.0;
        let buck = zero(k) && d.abs() < self.delta_c();
        let wrink = zero(k) && d.abs() > self.delta_c();
        let small_k = k > 0.0 && k <= SMALL_K;
        let small_db = d.abs() <= SMALL_DELTA && b <= SMALL_B;
        // the stroma's forms describe its effect: at K = 0 they are undefined, not 0
        let stroma_forms = [
            "eps_c_K",
            "mu_c_K",
            "q0_K",
            "q0_K_exact",
            "q0_K_delta_B",
            "tau_K",
            "tau_K_delta_B",
            "delta_i_B_K",
        ];
        let f = |name: &'static str, value: f64, applicable, regime, equation| {
            let defined = value.is_finite() && !(k == 0.0 && stroma_forms.contains(&name));
            ClosedForm {
                name,
                value: defined.then_some(value),
                applicable: applicable && defined,
                regime,
                equation,
            }
        };
        vec![
            f(
                "mu_0",
                self.mu_0(l),
                zero(k) && zero(b) && zero(d),
                "K = B = Delta = 0 (buckling)",
                "SI: mu_0 = pi^2/L^2",
            ),
            f(
                "eps_0",
                self.eps_0(l),
                zero(k) && zero(b) && zero(d),
                "K = B = Delta = 0 (buckling)",
                "main text eq. crit_strain",
            ),
            f(
                "eps_c_B",
                self.eps_c_b(l),
                zero(k) && zero(d),
                "K = Delta = 0 (buckling)",
                "SI: eps_c^[B] = eps_0 (1 + 4B)",
            ),
            f(
                "eps_buck_delta_B",
                self.eps_buck(l),
                buck,
                "K = 0, |Delta| < Delta_c^[B]",
                "main text: eps_c,buck^[Delta,B]",
            ),
            f(
                "delta_c_B",
                self.delta_c(),
                zero(k),
                "K = 0 (buckling -> wrinkling)",
                "main text eq. optimal_vector_delta_b",
            ),
            f(
                "eps_wrink_delta_B",
                self.eps_wrink(),
                wrink,
                "K = 0, |Delta| > Delta_c^[B] (first order in |Delta| - Delta_c)",
                "main text: eps_c,wrink^[Delta,B]",
            ),
            f(
                "q0_delta_B",
                self.q0_delta_b(),
                wrink && zero(b),
                "K = B = 0, |Delta| > Delta_c (first order; the printed B > 0 extension is not the expansion)",
                "main text eq. optimal_wave_vector_db",
            ),
            f(
                "q0_delta_B_first_order",
                self.q0_delta_b_first_order(),
                wrink,
                "K = 0, |Delta| > Delta_c^[B] (first order, corrected for B > 0)",
                "expansion of SI eq. q0_D_B",
            ),
            f(
                "q0_delta_B_exact",
                self.q0_delta_b_exact(),
                wrink,
                "K = 0, |Delta| > Delta_c^[B]",
                "SI eq. q0_D_B",
            ),
            f(
                "eps_c_K",
                self.eps_c_k(),
                small_k && zero(d) && zero(b),
                "Delta = B = 0, small K",
                "main text: eps_c^[K]",
            ),
            f(
                "mu_c_K",
                self.mu_c_k(),
                small_k && zero(d) && zero(b),
                "Delta = B = 0, small K",
                "main text: mu_c^[K]",
            ),
            f(
                "q0_K",
                self.q0_k(),
                small_k && zero(d) && zero(b),
                "Delta = B = 0, small K",
                "SI eq. q_K",
            ),
            f(
                "q0_K_exact",
                self.q0_k_exact(),
                k > 0.0 && zero(d) && zero(b),
                "Delta = B = 0, K > 0 (root of the truncated series)",
                "SI: q0^[K] with eta^[K]",
            ),
            f(
                "q0_K_delta_B",
                self.q0_k_delta_b(),
                small_k && small_db,
                "small K, Delta, B",
                "main text eq. optimal_wave_vector_k_delta_b",
            ),
            f(
                "tau_B",
                self.tau_b(l),
                zero(k) && zero(d) && b > 0.0,
                "K = Delta = 0, B > 0 (buckling)",
                "main text eq. tauB",
            ),
            f(
                "tau_K",
                self.tau_k(),
                small_k && zero(d) && zero(b),
                "Delta = B = 0, small K",
                "main text eq. tauK",
            ),
            f(
                "tau_buck_delta_B",
                self.tau_buck(l),
                buck,
                "K = 0, |Delta| < Delta_c^[B] (buckling)",
                "SI eq. tau_D_B_buck (main text eq. tauD at B = 0)",
            ),
            f(
                "tau_wrink_delta_B",
                self.tau_wrink(),
                wrink,
                "K = 0, |Delta| > Delta_c^[B] (wrinkling)",
                "main text eq. tauDw; SI tau_wrink^[Delta,B]",
            ),
            f(
                "tau_K_delta_B",
                self.tau_k_delta_b(),
                small_k && small_db,
                "small K, Delta, B",
                "main text eq. modulation_k_delta_b",
            ),
            f(
                "delta_i_B_K",
                self.delta_i(),
                small_k && b <= SMALL_B,
                "K > 0, small B (phase inversion)",
                "main text: Delta_i^[B,K]",
            ),
            f(
                "delta_c_B_area",
                self.delta_c_area(),
                zero(k),
                "K = 0, thickness varied through a (SI)",
                "SI: Delta_c,a^[B]",
            ),
            f(
                "q0_delta_B_area",
                self.q0_delta_b_area(),
                zero(k) && d.abs() > self.delta_c_area(),
                "K = 0, |Delta| > Delta_c,a^[B] (SI area variant)",
                "SI: q0,a^[Delta,B]",
            ),
        ]
    }
}

/// Delta_c^\[B\] = sqrt(2 (1 + 4B)), the buckling-to-wrinkling threshold (it depends on B only).
pub fn delta_c(b: f64) -> f64 {
    (2.0 * (1.0 + 4.0 * b)).sqrt()
}

/// Buckling or wrinkling in the theory (with bulk elasticity, the plate's
/// rigidity added to B's: an estimate, docs/model.md, "Bulk elasticity: the
/// continuum limit").
pub fn theory_wrinkles(p: &Params) -> bool {
    let t = estimating(p);
    t.k > 0.0 || t.delta.abs() > t.delta_c()
}

/// The theory of `p`, the plate's bending rigidity counted as the BM's.
fn estimating(p: &Params) -> Theory {
    let mut t = Theory::new(p);
    if p.has_bulk() {
        t.b += plate::Plate::new(p).plate_rigidity;
    }
    t
}

/// The theory's estimate of the optimal wavenumber (None for buckling).
pub fn q0_estimate(p: &Params) -> Option<f64> {
    if !theory_wrinkles(p) {
        return None;
    }
    estimating(p).q0(MuForm::Series).ok().flatten()
}

/// The theory's estimate of eps_c for mode m of N cells: mu_series(q_m) / (2 h^2),
/// used to start the exact threshold search.
pub fn eps_c_estimate(p: &Params, m: usize) -> f64 {
    let t = Theory::new(p);
    let q = 2.0 * PI * m as f64 / p.theory_length();
    let e = if p.has_bulk() {
        let plate = plate::Plate::new(p);
        (t.mu_series(q) + plate.plate_rigidity * q * q) / plate.stretching()
    } else {
        t.mu_series(q) / (2.0 * t.h().powi(2))
    };
    if e.is_finite() {
        e.clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

pub mod disc;
pub mod plate;
pub mod ring;
#[cfg(test)]
mod tests;
