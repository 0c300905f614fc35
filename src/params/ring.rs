//! The parameters of a closed ring of cells around a lumen (docs/model.md,
//! "Rings"): the cells' material of [`Params`], which side faces the lumen, and
//! the lumen's pressure. Validated here, once, like the strip's.

use super::Params;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which surface of a ring faces its lumen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Apical {
    /// The apical surface lines the lumen (cysts, organoids).
    #[default]
    Inside,
    /// The basal surface lines the lumen: the tissue wraps a core.
    Outside,
}

impl Apical {
    /// "inside" or "outside".
    pub fn name(&self) -> &'static str {
        match self {
            Apical::Inside => "inside",
            Apical::Outside => "outside",
        }
    }

    /// +1 when the apical surface is inside, -1 when outside: the sign with which
    /// Delta enters the ring's closed forms (docs/model.md, "The stress-free ring").
    pub fn sign(&self) -> f64 {
        match self {
            Apical::Inside => 1.0,
            Apical::Outside => -1.0,
        }
    }

    /// The side named `s` ("inside" or "outside").
    ///
    /// ```
    /// use epiflex::params::Apical;
    /// assert_eq!(Apical::parse("outside").unwrap(), Apical::Outside);
    /// assert!(Apical::parse("up").is_err());
    /// ```
    pub fn parse(s: &str) -> Result<Apical> {
        match s {
            "inside" => Ok(Apical::Inside),
            "outside" => Ok(Apical::Outside),
            other => Err(Error::InvalidParameter {
                name: "apical",
                value: other.into(),
                range: "inside or outside".into(),
            }),
        }
    }
}

/// A ring of `cells.n_cells` cells: the strip's cell energy term by term, closed
/// on itself around a lumen at pressure `lumen_pressure` (docs/model.md, "Rings").
///
/// ```
/// use epiflex::params::{Apical, RingParams};
/// use epiflex::Params;
/// let r = RingParams::new(Params::new(20), Apical::Inside);
/// r.validate().unwrap();
/// // sin(pi/N) (Gamma + Delta) < 1: at N = 4 and Gamma = 4 no ring has an apical lumen
/// assert!(RingParams::new(Params::new(4), Apical::Inside).validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RingParams {
    /// The cells' material (tensions, area term, BM rigidity) and their number;
    /// strain and stroma must stay 0: a ring has no box and, so far, no environment.
    pub cells: Params,
    /// Which surface faces the lumen.
    pub apical: Apical,
    /// Lumen pressure P in Gamma_l / sqrt(A0): the energy gains -P A_lumen (P > 0 inflates).
    pub lumen_pressure: f64,
    /// Stiffness k of an elastic environment around the basal side (a gel, a
    /// stroma, a core), in Gamma_l / A0: (k/2) (|b_i| - R_s)^2 per unit basal
    /// length, R_s = (1 - strain) R_b* its rest radius; 0 for none.
    #[serde(default)]
    pub environment_stiffness: f64,
    /// A fixed lumen area A_L instead of a pressure: a constraint, solved exactly,
    /// whose multiplier is the pressure (docs/model.md, "A fixed lumen"); then
    /// `lumen_pressure` stays 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lumen_area: Option<f64>,
}

impl RingParams {
    /// A ring of the cells `cells` with no lumen pressure.
    pub fn new(cells: Params, apical: Apical) -> Self {
        RingParams {
            cells,
            apical,
            lumen_pressure: 0.0,
            environment_stiffness: 0.0,
            lumen_area: None,
        }
    }

    /// The same ring without lumen pressure, environment or strain: the one whose
    /// circle of least energy is the stress-free ring.
    pub fn stress_free(&self) -> RingParams {
        RingParams {
            cells: Params {
                strain: 0.0,
                ..self.cells
            },
            lumen_pressure: 0.0,
            environment_stiffness: 0.0,
            lumen_area: None,
            ..*self
        }
    }

    /// sin(pi / N).
    pub fn sin_half_angle(&self) -> f64 {
        (PI / self.cells.n_cells as f64).sin()
    }

    /// Checks the cells' ranges ([`Params::validate`]), that nothing of the strip's
    /// box or stroma is set, and that the stress-free circle has a positive inner
    /// radius: sin(pi/N) (Gamma + s Delta) < 1, s = +1 with the apical side inside
    /// and -1 outside (docs/model.md, "The stress-free ring").
    pub fn validate(&self) -> Result<()> {
        let p = &self.cells;
        p.validate()?;
        let bad = |name: &'static str, value: String, range: String| Error::InvalidParameter {
            name,
            value,
            range,
        };
        let k = self.environment_stiffness;
        if !(k.is_finite() && k >= 0.0) {
            return Err(bad(
                "environment_stiffness",
                k.to_string(),
                "a finite environment_stiffness >= 0".into(),
            ));
        }
        if p.strain != 0.0 && k == 0.0 {
            return Err(bad(
                "strain",
                p.strain.to_string(),
                "strain = 0 for a ring without an environment (its strain is that of the \
                 environment's rest radius: give environment_stiffness > 0)"
                    .into(),
            ));
        }
        if p.stroma_modulus != 0.0 {
            return Err(bad(
                "stroma_modulus",
                p.stroma_modulus.to_string(),
                "stroma_modulus = 0 for a ring (the strip's stroma is tied to its box)".into(),
            ));
        }
        if p.stroma != super::Stroma::Winkler {
            return Err(bad(
                "stroma_model",
                p.stroma.name().into(),
                "none for a ring (the strip's stromas are tied to its box)".into(),
            ));
        }
        if !self.lumen_pressure.is_finite() {
            return Err(bad(
                "lumen_pressure",
                self.lumen_pressure.to_string(),
                "a finite number".into(),
            ));
        }
        if let Some(a) = self.lumen_area {
            if !(a.is_finite() && a > 0.0) {
                return Err(bad(
                    "lumen_area",
                    a.to_string(),
                    "a finite lumen_area > 0 (any positive area has rings: their cells can \
                     thin and their surfaces fold)"
                        .into(),
                ));
            }
            if self.lumen_pressure != 0.0 {
                return Err(bad(
                    "lumen_pressure",
                    self.lumen_pressure.to_string(),
                    "lumen_pressure = 0 with a fixed lumen_area (the pressure is then the \
                     constraint's multiplier): give one of the two"
                        .into(),
                ));
            }
        }
        let s = self.sin_half_angle();
        let outer = p.gamma + self.apical.sign() * p.delta;
        if s * outer >= 1.0 {
            let which = match self.apical {
                Apical::Inside => "gamma + delta",
                Apical::Outside => "gamma - delta",
            };
            return Err(bad(
                "n_cells",
                p.n_cells.to_string(),
                format!(
                    "sin(pi / n_cells) ({which}) < 1 with apical {} (else the stress-free ring \
                     has no positive inner radius): n_cells > {:.3} for {which} = {outer}",
                    self.apical.name(),
                    PI / (1.0 / outer).asin()
                ),
            ));
        }
        Ok(())
    }
}
