//! Model parameters, their names and their validation (docs/model.md, "Units and
//! parameters").
//!
//! Every range of the model document is enforced here and only here: a
//! [`Params`] that passed [`Params::validate`] is safe to hand to every other
//! module. The parameters' names (a config's keys, the CLI's flags with
//! underscores) are listed here once ([`PARAMETERS`]), and the real ones are
//! read and set by name ([`Params::real`], [`Params::set_real`]).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

mod ring;
pub use ring::{Apical, DEFAULT_ENVIRONMENT_POISSON, EnvironmentModel, RingParams};

/// Which length the strain is measured from (docs/model.md, "Stress-free reference and strain").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StrainReference {
    /// L* = N w*, the length of the relaxed flat tissue at finite kappa_A (the spec).
    #[default]
    StressFree,
    /// The paper's literal L0 = N w0 = N sqrt(a/Gamma) (N/h for a = 1).
    Paper,
}

/// How the stroma resists the basal surface (docs/model.md, "Energy" and "Half-space
/// stroma").
///
/// - Winkler (the paper's, the default): K_bar/2 yb_i^2 lb_i with K_bar = K q1,
///   a local spring tuned to the box's fundamental mode.
/// - HalfSpace: E_s = (K/2) Lx sum_{m != 0} |m| q1 |Y_m|^2 (Y_m the discrete Fourier
///   transform of the basal heights over the vertex index): mode m feels K |q_m|.
/// - Layer: an elastic layer of `depth` d on a rigid base, with Poisson ratio
///   `poisson`: mode m feels K |q| F(|q| d), [`layer_factor`].
///
/// Units. An elastic half-space of plane-strain modulus E_bar = E / (1 - nu^2)
/// with a shear-free surface has the normal stiffness E_bar |q| / 2 per Fourier
/// mode (pressure per displacement). The model's stiffness K |q| is in units of
/// Gamma_l / A0 (energy Gamma_l sqrt(A0) per length sqrt(A0) per displacement
/// squared, sqrt(A0)^2), so
///
///   K = E_bar sqrt(A0) / (2 Gamma_l):
///
/// E = 1 kPa, nu = 0.45, sqrt(A0) = 10 um, Gamma_l = 1 mN/m give K = 6.3.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case")]
pub enum Stroma {
    /// The paper's Winkler foundation, K_bar = K q1.
    #[default]
    Winkler,
    /// An elastic half-space: K |q| per mode.
    HalfSpace,
    /// An elastic layer of finite depth on a rigid base.
    Layer {
        /// Depth d in sqrt(A0), > 0.
        depth: f64,
        /// Poisson ratio, 0 <= nu < 1/2.
        poisson: f64,
    },
    /// An elastic bed of fixed stiffness K, independent of the box: (K/2) y^2 per
    /// unit basal arc length, the paper's term with K_bar = K (a strut on an
    /// elastic foundation, Hunt, Wadee & Shiacolas 1993).
    Bed,
    /// A heavy fluid of stiffness K: (K/2) y^2 per unit projected length dx, its
    /// gravity energy (the elastica on a fluid of Diamant & Witten 2011).
    Fluid,
}

impl Stroma {
    /// The stroma named `model` ("winkler", "half-space", "layer", "bed" or
    /// "fluid"), the layer's
    /// depth and Poisson ratio (default 0.45) given only with "layer": the one
    /// place where the CLI's flags and a sweep's keys become a stroma.
    ///
    /// ```
    /// use epiflex::Stroma;
    /// assert_eq!(Stroma::from_parts("half-space", None, None).unwrap(), Stroma::HalfSpace);
    /// assert!(Stroma::from_parts("winkler", Some(3.0), None).is_err());
    /// ```
    pub fn from_parts(model: &str, depth: Option<f64>, poisson: Option<f64>) -> Result<Stroma> {
        let bad = |name: &'static str, value: String, range: &str| Error::InvalidParameter {
            name,
            value,
            range: range.into(),
        };
        match model {
            "winkler" | "half-space" | "bed" | "fluid" if depth.is_some() || poisson.is_some() => {
                Err(bad(
                    if depth.is_some() {
                        "stroma_depth"
                    } else {
                        "stroma_poisson"
                    },
                    depth.or(poisson).map_or(String::new(), |v| v.to_string()),
                    "stroma_depth and stroma_poisson only with stroma_model layer",
                ))
            }
            "winkler" => Ok(Stroma::Winkler),
            "half-space" => Ok(Stroma::HalfSpace),
            "bed" => Ok(Stroma::Bed),
            "fluid" => Ok(Stroma::Fluid),
            "layer" => Ok(Stroma::Layer {
                depth: depth.ok_or_else(|| {
                    bad(
                        "stroma_depth",
                        "missing".into(),
                        "stroma_depth D > 0 with stroma_model layer",
                    )
                })?,
                poisson: poisson.unwrap_or(0.45),
            }),
            other => Err(bad(
                "stroma_model",
                other.into(),
                "winkler, half-space, layer, bed or fluid",
            )),
        }
    }

    /// "winkler", "half-space", "layer", "bed" or "fluid".
    pub fn name(&self) -> &'static str {
        match self {
            Stroma::Winkler => "winkler",
            Stroma::HalfSpace => "half-space",
            Stroma::Layer { .. } => "layer",
            Stroma::Bed => "bed",
            Stroma::Fluid => "fluid",
        }
    }
}

/// F(qd) of the layer kernel, K |q| F(|q| d): the normal stiffness of an elastic
/// layer of depth d (plane strain, Poisson ratio nu) bonded to a rigid base, its
/// surface free of shear,
///
///   F = [(3 - 4 nu)(cosh 2qd - 1) + 2 (qd)^2 + 8 (1 - nu)^2] / [(3 - 4 nu) sinh 2qd - 2 qd].
///
/// The form of Huang, Hong & Suo (J. Mech. Phys. Solids 53, 2101, 2005) for a
/// substrate of finite thickness with a shear-free interface; derived here from
/// the Airy stress function (u_x = w_z = 0 at the base) and checked in its limits:
/// F -> 1 for qd >> 1 (the half-space), and K |q| F -> 2 K (1 - nu)^2 / ((1 - 2 nu) d),
/// the confined modulus over the depth (a Winkler foundation), for qd << 1.
///
/// ```
/// use epiflex::params::layer_factor;
/// assert!((layer_factor(30.0, 0.3) - 1.0).abs() < 1e-12);
/// assert_eq!(layer_factor(1e300, 0.3), 1.0);
/// let (qd, nu) = (1e-3, 0.3);
/// let winkler = 2.0 * (1.0 - nu) * (1.0 - nu) / (1.0 - 2.0 * nu);
/// assert!((qd * layer_factor(qd, nu) / winkler - 1.0).abs() < 1e-5);
/// ```
pub fn layer_factor(qd: f64, nu: f64) -> f64 {
    let a = 3.0 - 4.0 * nu;
    let c = 8.0 * (1.0 - nu) * (1.0 - nu);
    if qd > 20.0 {
        // cosh and sinh overflow long before the ratio changes: F = 1 + O(e^-2qd),
        // the powers of qd folded into the exponentials (no inf * 0 at huge depth)
        let e = (-2.0 * qd).exp();
        let x2e = (2.0 * qd.ln() - 2.0 * qd).exp();
        let xe = (qd.ln() - 2.0 * qd).exp();
        return (a * (1.0 - 2.0 * e) + 4.0 * x2e + 2.0 * c * e) / (a - 4.0 * xe);
    }
    // cosh 2x - 1 = 2 sinh^2 x: no cancellation at small qd; the denominator's
    // (3 - 4 nu - 1) 2qd stays away from zero for nu < 1/2
    let sh = qd.sinh();
    (2.0 * a * sh * sh + 2.0 * qd * qd + c) / (a * (2.0 * qd).sinh() - 2.0 * qd)
}

/// All parameters of one vertex-model problem, in units of sqrt(A0) and Gamma_l sqrt(A0).
///
/// ```
/// use epiflex::Params;
/// let p = Params { delta: 0.5, ..Params::new(20) };
/// p.validate().unwrap();
/// assert!((p.h() - 2.0).abs() < 1e-15);
/// assert!(Params { delta: 5.0, ..p }.validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Gamma = (Gamma_a + Gamma_b)/Gamma_l, > 0.
    pub gamma: f64,
    /// Delta = (Gamma_a - Gamma_b)/Gamma_l, |Delta| < Gamma.
    pub delta: f64,
    /// BM bending rigidity B >= 0.
    pub bm_rigidity: f64,
    /// Stroma modulus K >= 0 (K_bar = K q1).
    pub stroma_modulus: f64,
    /// Cell-area modulus kappa_A > 0.
    pub area_modulus: f64,
    /// Preferred cell area a > 0.
    pub cell_area: f64,
    /// Cells in the periodic box, N >= 3.
    pub n_cells: usize,
    /// Compressive strain eps, -1 < eps < 1 (positive compresses).
    pub strain: f64,
    /// Length the strain is measured from.
    pub reference: StrainReference,
    /// How the stroma responds (Winkler unless chosen).
    #[serde(default)]
    pub stroma: Stroma,
    /// The cells' bulk Young's modulus E >= 0, in Gamma_l / sqrt(A0)
    /// (docs/model.md, "Bulk elasticity"); 0, the default, is the paper's model.
    #[serde(default)]
    pub young_modulus: f64,
    /// The cells' bulk Poisson ratio, -1 < nu < 1/2 (0.3 when not given; it
    /// matters only with E > 0).
    #[serde(default = "default_poisson_ratio")]
    pub poisson_ratio: f64,
}

/// What the flat state's closed forms need of the bulk element
/// ([`Params::flat_height`], [`Params::flat_load`]).
struct BulkReference {
    c11: f64,
    c12: f64,
    /// w*
    width: f64,
    /// H* = Gamma w*
    height: f64,
}

/// The bulk Poisson ratio when none is given.
pub const DEFAULT_POISSON_RATIO: f64 = 0.3;

fn default_poisson_ratio() -> f64 {
    DEFAULT_POISSON_RATIO
}

/// Largest E h / Gamma_l accepted (E the bulk modulus, h the stress-free
/// height): beyond it the surface tensions are a part in 1e6 or less of the
/// tissue's stiffness, the tissue is the classic plate (`theory` gives it),
/// and the cells' stiff modes push the soft ones toward their round-off
/// (docs/model.md, "Bulk elasticity").
pub const MAX_BULK_RATIO: f64 = 1e6;

/// The plane-strain moduli (C11, C12, C66) of an isotropic solid, stresses
/// from strains: sigma_xx = C11 e_xx + C12 e_yy, sigma_xy = 2 C66 e_xy.
///
/// ```
/// let (c11, c12, c66) = epiflex::params::plane_strain_moduli(1.0, 0.0);
/// assert_eq!((c11, c12, c66), (1.0, 0.0, 0.5));
/// ```
pub fn plane_strain_moduli(young: f64, poisson: f64) -> (f64, f64, f64) {
    let c = young / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
    (
        c * (1.0 - poisson),
        c * poisson,
        young / (2.0 * (1.0 + poisson)),
    )
}

/// The parameters by name: the real numbers of the material and the strain
/// (each a field of [`Params`] of the same name), then the others.
macro_rules! parameters {
    (real: $($r:ident),* ; other: $($o:literal),*) => {
        /// The parameters a config may fix or sweep: the CLI's flags with
        /// underscores, the real numbers first.
        pub const PARAMETERS: &[&str] = &[$(stringify!($r),)* $($o),*];
        /// The real parameters of the material and the strain (what a boundary
        /// search or an inference varies).
        pub const REAL_PARAMETERS: &[&str] = &[$(stringify!($r)),*];

        impl Params {
            fn real_field(&mut self, name: &str) -> Option<&mut f64> {
                match name {
                    $(stringify!($r) => Some(&mut self.$r),)*
                    _ => None,
                }
            }
        }
    };
}

parameters!(
    real: gamma, delta, bm_rigidity, stroma_modulus, cell_area, area_modulus, strain,
        young_modulus, poisson_ratio;
    other: "n_cells", "strain_reference", "stroma_model", "stroma_depth", "stroma_poisson"
);

/// Largest N accepted: beyond this a state would not fit comfortably in memory.
pub const MAX_CELLS: usize = 10_000_000;

impl Params {
    /// docs/model.md defaults (Gamma = 4, Delta = B = K = 0, kappa_A = 100, a = 1, eps = 0) for N cells.
    pub fn new(n_cells: usize) -> Self {
        Params {
            gamma: 4.0,
            delta: 0.0,
            bm_rigidity: 0.0,
            stroma_modulus: 0.0,
            area_modulus: 100.0,
            cell_area: 1.0,
            n_cells,
            strain: 0.0,
            reference: StrainReference::StressFree,
            stroma: Stroma::Winkler,
            young_modulus: 0.0,
            poisson_ratio: DEFAULT_POISSON_RATIO,
        }
    }

    /// Check every range of docs/model.md; the error names the parameter, its value and the range.
    pub fn validate(&self) -> Result<()> {
        fn bad(name: &'static str, value: impl ToString, range: impl Into<String>) -> Error {
            Error::InvalidParameter {
                name,
                value: value.to_string(),
                range: range.into(),
            }
        }
        let finite = |name: &'static str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(bad(name, v, "a finite number"))
            }
        };
        finite("gamma", self.gamma)?;
        finite("delta", self.delta)?;
        finite("bm_rigidity", self.bm_rigidity)?;
        finite("stroma_modulus", self.stroma_modulus)?;
        finite("area_modulus", self.area_modulus)?;
        finite("cell_area", self.cell_area)?;
        finite("strain", self.strain)?;
        finite("young_modulus", self.young_modulus)?;
        finite("poisson_ratio", self.poisson_ratio)?;
        if self.gamma <= 0.0 {
            return Err(bad("gamma", self.gamma, "gamma > 0"));
        }
        if self.delta.abs() >= self.gamma {
            return Err(bad(
                "delta",
                self.delta,
                format!("|delta| < gamma = {} (both tensions positive)", self.gamma),
            ));
        }
        if self.bm_rigidity < 0.0 {
            return Err(bad("bm_rigidity", self.bm_rigidity, "bm_rigidity >= 0"));
        }
        if self.stroma_modulus < 0.0 {
            return Err(bad(
                "stroma_modulus",
                self.stroma_modulus,
                "stroma_modulus >= 0",
            ));
        }
        if let Stroma::Layer { depth, poisson } = self.stroma {
            if !(depth.is_finite() && depth > 0.0) {
                return Err(bad(
                    "stroma_depth",
                    depth,
                    "a finite stroma_depth > 0 (in sqrt(A0))",
                ));
            }
            if !(0.0..0.5).contains(&poisson) {
                return Err(bad("stroma_poisson", poisson, "0 <= stroma_poisson < 0.5"));
            }
        }
        if self.young_modulus < 0.0 {
            return Err(bad(
                "young_modulus",
                self.young_modulus,
                "young_modulus >= 0 (in Gamma_l / sqrt(A0))",
            ));
        }
        if !(self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return Err(bad(
                "poisson_ratio",
                self.poisson_ratio,
                "-1 < poisson_ratio < 0.5 (0.5, incompressible, is the area term's: \
                 kappa_A holds the area)",
            ));
        }
        if self.area_modulus <= 0.0 {
            return Err(bad("area_modulus", self.area_modulus, "area_modulus > 0"));
        }
        if self.cell_area <= 0.0 {
            return Err(bad("cell_area", self.cell_area, "cell_area > 0"));
        }
        if self.n_cells < 3 || self.n_cells > MAX_CELLS {
            return Err(bad(
                "n_cells",
                self.n_cells,
                format!("integer 3 <= n_cells <= {MAX_CELLS}"),
            ));
        }
        if self.strain <= -1.0 || self.strain >= 1.0 {
            return Err(bad("strain", self.strain, "-1 < strain < 1"));
        }
        // The stress-free flat state must exist (cubic of docs/model.md has a root).
        let w_min = (self.cell_area / (3.0 * self.gamma)).sqrt();
        if 1.0 - 4.0 / 3.0 * self.area_modulus * self.cell_area * w_min >= 0.0 {
            return Err(bad(
                "area_modulus",
                self.area_modulus,
                format!(
                    "area_modulus > {:.6} for these gamma and cell_area (else no flat stress-free state)",
                    0.75 / (self.cell_area * w_min)
                ),
            ));
        }
        // The bulk stiffness must leave the tensions resolved (after the
        // stress-free state's existence: h needs it).
        let ratio = self.young_modulus * self.stress_free_height();
        if ratio > MAX_BULK_RATIO {
            return Err(bad(
                "young_modulus",
                self.young_modulus,
                format!(
                    "young_modulus <= {:.6e} for these parameters (E h / Gamma_l <= {MAX_BULK_RATIO:e}: \
                     in stiffer cells the tensions are below a part in 1e6 of the stiffness, the \
                     classic plate's limit, see `epiflex theory`)",
                    MAX_BULK_RATIO / self.stress_free_height()
                ),
            ));
        }
        // The flat state at this strain must have cells of positive height.
        let w = self.flat_width();
        if self.flat_height(w) <= 0.0 {
            let w_c = 1.0 / (2.0 * self.area_modulus * self.cell_area);
            let eps_max = 1.0 - w_c * self.n_cells as f64 / self.reference_length();
            return Err(bad(
                "strain",
                self.strain,
                format!("-1 < strain < {eps_max:.6} (flat cells must keep a positive height)"),
            ));
        }
        Ok(())
    }

    /// Reference height h = sqrt(Gamma a) of the incompressible flat cell.
    pub fn h(&self) -> f64 {
        (self.gamma * self.cell_area).sqrt()
    }

    /// Reference width w0 = sqrt(a / Gamma); the tissue length is L = N w0.
    pub fn w0(&self) -> f64 {
        (self.cell_area / self.gamma).sqrt()
    }

    /// Theory's tissue length L = N w0 (= N/h for a = 1).
    pub fn theory_length(&self) -> f64 {
        self.n_cells as f64 * self.w0()
    }

    /// Stress-free cell width w*: the root near w0 of 2 kA Gamma w^3 - 2 kA a w + 1 = 0.
    pub fn stress_free_width(&self) -> f64 {
        let (k, g, a) = (self.area_modulus, self.gamma, self.cell_area);
        let f = |w: f64| 2.0 * k * g * w * w * w - 2.0 * k * a * w + 1.0;
        let df = |w: f64| 6.0 * k * g * w * w - 2.0 * k * a;
        // f is convex for w > 0 and f(w0) = 1 > 0: Newton from w0 falls monotonically
        // onto the larger root (the energy minimum).
        let mut w = self.w0();
        for _ in 0..100 {
            let step = f(w) / df(w);
            w -= step;
            if step.abs() <= 1e-16 * w {
                break;
            }
        }
        w
    }

    /// Stress-free cell height H* = Gamma w*.
    pub fn stress_free_height(&self) -> f64 {
        self.gamma * self.stress_free_width()
    }

    /// Length the strain is measured from (L* = N w* by default, or the paper's N w0).
    pub fn reference_length(&self) -> f64 {
        let w = match self.reference {
            StrainReference::StressFree => self.stress_free_width(),
            StrainReference::Paper => self.w0(),
        };
        self.n_cells as f64 * w
    }

    /// Box length Lx = (1 - eps) L_ref.
    pub fn box_length(&self) -> f64 {
        (1.0 - self.strain) * self.reference_length()
    }

    /// Strain of a box of length `lx` for these parameters: eps = 1 - Lx / L_ref.
    pub fn strain_of_box(&self, lx: f64) -> f64 {
        1.0 - lx / self.reference_length()
    }

    /// Cell width of the flat state at the current strain.
    pub fn flat_width(&self) -> f64 {
        self.box_length() / self.n_cells as f64
    }

    /// Height of a flat cell of width w with its height relaxed: H = a/w - 1/(2 kA w^2)
    /// without bulk elasticity; with it, the root of the cell's energy's H
    /// derivative, linear in H (docs/model.md, "Bulk elasticity: the flat state"):
    ///
    ///   H = (2 kA a w - 1 - w* C12 e_x + w* C11) / (2 kA w^2 + C11 w* / H*),
    ///
    /// e_x = w / w* - 1, C11 and C12 the plane-strain moduli.
    pub fn flat_height(&self, w: f64) -> f64 {
        match self.bulk_reference() {
            None => self.cell_area / w - 1.0 / (2.0 * self.area_modulus * w * w),
            Some(b) => {
                let ex = w / b.width - 1.0;
                (2.0 * self.area_modulus * self.cell_area * w - 1.0 - b.width * b.c12 * ex
                    + b.width * b.c11)
                    / (2.0 * self.area_modulus * w * w + b.c11 * b.width / b.height)
            }
        }
    }

    /// The bulk element's plane-strain moduli and reference rectangle (the
    /// stress-free w* by H*, one Newton solve for both), None without bulk
    /// elasticity.
    fn bulk_reference(&self) -> Option<BulkReference> {
        if !self.has_bulk() {
            return None;
        }
        let (c11, c12, _) = plane_strain_moduli(self.young_modulus, self.poisson_ratio);
        let width = self.stress_free_width();
        Some(BulkReference {
            c11,
            c12,
            width,
            height: self.gamma * width,
        })
    }

    /// In-plane load of the flat state at the current strain, mu = -dE/dLx (the
    /// height relaxed; zero at the stress-free state): H/w - Gamma without bulk
    /// elasticity; with it (docs/model.md, "Bulk elasticity: the flat state")
    ///
    ///   mu = (H/w) (1 + w* (C12 e_x + C11 e_y)) - Gamma - H* (C11 e_x + C12 e_y),
    ///
    /// e_x = w / w* - 1, e_y = H / H* - 1.
    pub fn flat_load(&self) -> f64 {
        let w = self.flat_width();
        let h = self.flat_height(w);
        match self.bulk_reference() {
            None => h / w - self.gamma,
            Some(b) => {
                let (ex, ey) = (w / b.width - 1.0, h / b.height - 1.0);
                (h / w) * (1.0 + b.width * (b.c12 * ex + b.c11 * ey))
                    - self.gamma
                    - b.height * (b.c11 * ex + b.c12 * ey)
            }
        }
    }

    /// Whether the cells have bulk elasticity (E > 0).
    pub fn has_bulk(&self) -> bool {
        self.young_modulus != 0.0
    }

    /// ", E = .., nu = .." for a title or a message, empty without bulk elasticity.
    ///
    /// ```
    /// use epiflex::Params;
    /// assert_eq!(Params::new(10).bulk_words(), "");
    /// let p = Params { young_modulus: 20.0, ..Params::new(10) };
    /// assert_eq!(p.bulk_words(), ", E = 20, nu = 0.3");
    /// ```
    pub fn bulk_words(&self) -> String {
        if self.has_bulk() {
            format!(", E = {}, nu = {}", self.young_modulus, self.poisson_ratio)
        } else {
            String::new()
        }
    }

    /// Wavenumber of the box's fundamental mode in the theory's frame, q1 = 2 pi / (N w0).
    pub fn q1(&self) -> f64 {
        2.0 * PI / self.theory_length()
    }

    /// Winkler stiffness of the stroma for the fundamental mode, K_bar = K q1.
    pub fn k_bar(&self) -> f64 {
        self.stroma_modulus * self.q1()
    }

    /// The stroma's stiffness for a mode of wavenumber q (theory frame): K q1 for
    /// the Winkler stroma (the spring tuned to the fundamental mode, whatever q),
    /// K |q| for the half-space, K |q| F(|q| d) for the layer.
    pub fn stroma_stiffness(&self, q: f64) -> f64 {
        let k = self.stroma_modulus;
        match self.stroma {
            Stroma::Winkler => k * self.q1(),
            // local springs of fixed stiffness: to linear order both the same
            Stroma::Bed | Stroma::Fluid => k,
            Stroma::HalfSpace => k * q.abs(),
            Stroma::Layer { depth, poisson } => {
                if q == 0.0 {
                    // the uniform mode: the layer's Winkler limit
                    2.0 * k * (1.0 - poisson).powi(2) / ((1.0 - 2.0 * poisson) * depth)
                } else {
                    k * q.abs() * layer_factor(q.abs() * depth, poisson)
                }
            }
        }
    }

    /// The non-local stroma's stiffness of each Fourier mode m = 0..N of the box
    /// (q_m = m' q1, m' = min(m, N - m)), with m = 0 free for the half-space (a
    /// uniform shift costs nothing) and the layer's Winkler limit for the layer;
    /// None for the Winkler stroma (a local term) or K = 0.
    pub fn spectral_stroma(&self) -> Option<Vec<f64>> {
        self.has_nonlocal_stroma()
            .then(|| (0..self.n_cells).map(|m| self.mode_stroma(m)).collect())
    }

    /// Whether the stroma is a non-local term (half-space or layer, with K > 0).
    pub fn has_nonlocal_stroma(&self) -> bool {
        matches!(self.stroma, Stroma::HalfSpace | Stroma::Layer { .. })
            && self.stroma_modulus != 0.0
    }

    /// The non-local stroma's stiffness of the box's mode m (one entry of
    /// [`Params::spectral_stroma`], without building the others).
    pub fn mode_stroma(&self, m: usize) -> f64 {
        let n = self.n_cells;
        let mm = (m % n).min(n - m % n);
        if mm == 0 && self.stroma == Stroma::HalfSpace {
            0.0
        } else {
            self.stroma_stiffness(mm as f64 * self.q1())
        }
    }

    /// The coefficient of the energy's (K_bar/2) y^2 per unit arc length: K_bar =
    /// K q1 for the Winkler stroma, K for the elastic bed, 0 for the others.
    pub fn winkler_k_bar(&self) -> f64 {
        match self.stroma {
            Stroma::Winkler => self.k_bar(),
            Stroma::Bed => self.stroma_modulus,
            _ => 0.0,
        }
    }

    /// The coefficient of the fluid's (K/2) y^2 per unit projected length: K for
    /// the fluid stroma, 0 for the others.
    pub fn fluid_k(&self) -> f64 {
        if self.stroma == Stroma::Fluid {
            self.stroma_modulus
        } else {
            0.0
        }
    }

    /// Same parameters at another strain.
    pub fn with_strain(&self, strain: f64) -> Self {
        Params { strain, ..*self }
    }

    /// The real parameter called `name` (one of [`REAL_PARAMETERS`]); None for
    /// another name.
    ///
    /// ```
    /// use epiflex::Params;
    /// assert_eq!(Params::new(10).real("gamma"), Some(4.0));
    /// assert_eq!(Params::new(10).real("n_cells"), None);
    /// ```
    pub fn real(&self, name: &str) -> Option<f64> {
        let mut p = *self;
        p.real_field(name).map(|v| *v)
    }

    /// Sets the real parameter called `name` (not validated: call
    /// [`Params::validate`]); an error naming it when it is not one of
    /// [`REAL_PARAMETERS`].
    ///
    /// ```
    /// use epiflex::Params;
    /// let mut p = Params::new(10);
    /// p.set_real("delta", 0.5).unwrap();
    /// assert_eq!(p.delta, 0.5);
    /// assert!(p.set_real("n_cells", 3.0).is_err());
    /// ```
    pub fn set_real(&mut self, name: &str, value: f64) -> Result<()> {
        match self.real_field(name) {
            Some(v) => {
                *v = value;
                Ok(())
            }
            None => Err(Error::InvalidParameter {
                name: "parameter",
                value: name.to_string(),
                range: format!("one of {}", REAL_PARAMETERS.join(", ")),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stress_free_width_matches_model_md() {
        let p = Params::new(20);
        // docs/model.md: w* h = 0.99496 for Gamma = 4, kappa_A = 100, a = 1.
        assert!((p.stress_free_width() * p.h() - 0.99496).abs() < 1e-5);
        let w = p.stress_free_width();
        let r = 2.0 * 100.0 * 4.0 * w.powi(3) - 2.0 * 100.0 * w + 1.0;
        assert!(r.abs() < 1e-12);
    }

    #[test]
    fn each_range_is_enforced_with_a_named_error() {
        let ok = Params::new(10);
        ok.validate().unwrap();
        let cases: Vec<(Params, &str)> = vec![
            (Params { gamma: 0.0, ..ok }, "gamma"),
            (
                Params {
                    gamma: f64::NAN,
                    ..ok
                },
                "gamma",
            ),
            (Params { delta: 4.0, ..ok }, "delta"),
            (Params { delta: -4.5, ..ok }, "delta"),
            (
                Params {
                    bm_rigidity: -0.1,
                    ..ok
                },
                "bm_rigidity",
            ),
            (
                Params {
                    stroma_modulus: -1.0,
                    ..ok
                },
                "stroma_modulus",
            ),
            (
                Params {
                    area_modulus: 0.0,
                    ..ok
                },
                "area_modulus",
            ),
            (
                Params {
                    area_modulus: 0.5,
                    ..ok
                },
                "area_modulus",
            ),
            (
                Params {
                    cell_area: -1.0,
                    ..ok
                },
                "cell_area",
            ),
            (Params { n_cells: 2, ..ok }, "n_cells"),
            (Params { strain: 1.0, ..ok }, "strain"),
            (Params { strain: -1.0, ..ok }, "strain"),
            (
                Params {
                    strain: 0.999,
                    ..ok
                },
                "strain",
            ),
        ];
        for (p, name) in cases {
            match p.validate() {
                Err(Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name, "{p:?}"),
                other => panic!("{name}: expected InvalidParameter, got {other:?}"),
            }
        }
    }

    #[test]
    fn setting_a_real_parameter_by_name_keeps_the_rest() {
        let p = Params {
            stroma: Stroma::Layer {
                depth: 3.0,
                poisson: 0.45,
            },
            stroma_modulus: 0.1,
            ..Params::new(200)
        };
        for &name in REAL_PARAMETERS {
            let mut q = p;
            q.set_real(name, 0.7).unwrap();
            assert_eq!(q.real(name), Some(0.7));
            assert_eq!(q.stroma, p.stroma);
            for &other in REAL_PARAMETERS.iter().filter(|&&o| o != name) {
                assert_eq!(q.real(other), p.real(other), "{name} moved {other}");
            }
        }
        assert!(PARAMETERS.starts_with(REAL_PARAMETERS));
    }

    #[test]
    fn flat_state_at_zero_strain_is_stress_free() {
        let p = Params::new(12);
        let w = p.flat_width();
        assert!((w - p.stress_free_width()).abs() < 1e-14);
        assert!((p.flat_height(w) - p.stress_free_height()).abs() < 1e-12);
    }
}
