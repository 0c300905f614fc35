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

/// The model of a ring's elastic environment (docs/model.md, "A ring's environment").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EnvironmentModel {
    /// A Winkler foundation on the circle: (k/2) (r - R_s)^2 per unit basal
    /// length, k = `environment_stiffness`, centred at the origin.
    #[default]
    Winkler,
    /// An elastic continuum outside the basal circle (apical inside: a gel around
    /// a cyst) or inside it (apical outside: a core), its surface free of shear:
    /// the strip's half-space carried to the disc. `environment_stiffness` is then
    /// its modulus K = E / (2 (1 - nu^2)), as the strip's half-space's; mode n
    /// feels Michell's stiffness ([`crate::theory::disc::disc_stiffness`]).
    Elastic,
}

impl EnvironmentModel {
    /// "winkler" or "elastic".
    pub fn name(&self) -> &'static str {
        match self {
            EnvironmentModel::Winkler => "winkler",
            EnvironmentModel::Elastic => "elastic",
        }
    }

    /// The model named `s`, with the Poisson ratio `poisson` (elastic only:
    /// 0 <= nu < 1/2, 0.45 when not given), validated.
    ///
    /// ```
    /// use epiflex::params::EnvironmentModel;
    /// assert_eq!(EnvironmentModel::parse("elastic").unwrap(), EnvironmentModel::Elastic);
    /// assert!(EnvironmentModel::parse("half-space").is_err());
    /// ```
    pub fn parse(s: &str) -> Result<EnvironmentModel> {
        match s {
            "winkler" => Ok(EnvironmentModel::Winkler),
            "elastic" => Ok(EnvironmentModel::Elastic),
            other => Err(Error::InvalidParameter {
                name: "environment_model",
                value: other.into(),
                range: "winkler or elastic (an elastic continuum outside or inside the                         basal circle: the strip's half-space on a ring)"
                    .into(),
            }),
        }
    }

    fn is_winkler(&self) -> bool {
        *self == EnvironmentModel::Winkler
    }
}

/// The Poisson ratio of an elastic environment when none is given.
pub const DEFAULT_ENVIRONMENT_POISSON: f64 = 0.45;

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
    /// length, R_s = (1 - strain) R_b* its rest radius; 0 for none. With
    /// `environment_model` elastic, the continuum's modulus K (the strip's
    /// half-space K = E / (2 (1 - nu^2)), Gamma_l / A0).
    #[serde(default)]
    pub environment_stiffness: f64,
    /// Winkler springs (the default) or an elastic continuum.
    #[serde(default, skip_serializing_if = "EnvironmentModel::is_winkler")]
    pub environment_model: EnvironmentModel,
    /// The elastic environment's Poisson ratio nu (elastic only; 0.45 when not given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub environment_poisson: Option<f64>,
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
            environment_model: EnvironmentModel::Winkler,
            environment_poisson: None,
            lumen_area: None,
        }
    }

    /// The elastic environment's Poisson ratio (the default when not given).
    pub fn poisson(&self) -> f64 {
        self.environment_poisson
            .unwrap_or(DEFAULT_ENVIRONMENT_POISSON)
    }

    /// Whether an elastic continuum surrounds the ring (or fills its core).
    pub fn elastic_environment(&self) -> bool {
        self.environment_stiffness > 0.0 && self.environment_model == EnvironmentModel::Elastic
    }

    /// Whether the environment holds the ring's translations: Winkler springs,
    /// centred at the origin, do; an elastic continuum, centred at the basal
    /// vertices' mean (its n = 1 stiffness is 0), does not.
    pub fn held(&self) -> bool {
        self.environment_stiffness > 0.0 && self.environment_model == EnvironmentModel::Winkler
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
            environment_model: EnvironmentModel::Winkler,
            environment_poisson: None,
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
        if p.has_bulk() {
            // the cells' reference rectangles are the strip's: a ring's wedges
            // would carry a prestress (docs/model.md, "Bulk elasticity")
            return Err(bad(
                "young_modulus",
                p.young_modulus.to_string(),
                "young_modulus = 0 for a ring (bulk elasticity is a term of the strip only)".into(),
            ));
        }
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
        if self.environment_model == EnvironmentModel::Elastic && k == 0.0 {
            return Err(bad(
                "environment_model",
                "elastic".into(),
                "winkler without an environment (elastic needs environment_stiffness K > 0)".into(),
            ));
        }
        if let Some(nu) = self.environment_poisson {
            if self.environment_model != EnvironmentModel::Elastic {
                return Err(bad(
                    "environment_poisson",
                    nu.to_string(),
                    "none unless environment_model is elastic".into(),
                ));
            }
            // nu = 1/2 is left out: a core's breathing stiffness 2 mu / (R (1 - 2 nu))
            // diverges there
            if !(nu.is_finite() && (0.0..0.5).contains(&nu)) {
                return Err(bad(
                    "environment_poisson",
                    nu.to_string(),
                    "0 <= environment_poisson < 0.5".into(),
                ));
            }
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
