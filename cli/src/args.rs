//! Raw flags and their resolution into one validated [`Params`]; value parsers
//! that name the allowed range.

use epiflex::minimize::Method;
use epiflex::params::{Apical, EnvironmentModel, RingParams};
use epiflex::{Params, StrainReference, Stroma};

/// A usage error of the CLI (exit code 2).
#[derive(Debug)]
pub struct Usage(String);

impl Usage {
    pub fn new(msg: impl Into<String>) -> Self {
        Usage(msg.into())
    }
}

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Usage {}

/// Length the strain is measured from.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Reference {
    /// L* = N w*, the relaxed flat tissue (docs/model.md).
    StressFree,
    /// The paper's literal L0 = N w0 = N sqrt(a/Gamma).
    Paper,
}

impl From<Reference> for StrainReference {
    fn from(r: Reference) -> Self {
        match r {
            Reference::StressFree => StrainReference::StressFree,
            Reference::Paper => StrainReference::Paper,
        }
    }
}

/// Minimisation method.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum MethodArg {
    /// Trust-region Newton with the exact Hessian; by continuation in strain far past threshold.
    Newton,
    /// FIRE (Bitzek et al. 2006).
    Fire,
    /// Overdamped gradient descent (the paper's method).
    Gd,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Newton => Method::Newton,
            MethodArg::Fire => Method::Fire,
            MethodArg::Gd => Method::Gd,
        }
    }
}

/// An integer count >= `MIN`; the message names the allowed range.
pub fn count<const MIN: usize>(s: &str) -> Result<usize, String> {
    match s.trim().parse::<i128>() {
        Ok(v) if v >= MIN as i128 && v <= usize::MAX as i128 => Ok(v as usize),
        Ok(v) => Err(format!("{v} is out of range: must be an integer >= {MIN}")),
        Err(_) => Err(format!(
            "'{s}' is not an integer (must be an integer >= {MIN})"
        )),
    }
}

/// A finite number (NaN and infinities named as such).
pub fn finite(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("{v} is not a finite number")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

/// The material flags of the continuum theory and the model alike.
#[derive(clap::Args, Debug, Clone)]
pub struct TheoryMaterial {
    /// Gamma = (Gamma_a + Gamma_b)/Gamma_l, mean apico-basal tension, > 0 [default: 4]
    #[arg(long, allow_negative_numbers = true)]
    pub gamma: Option<f64>,
    /// Delta = (Gamma_a - Gamma_b)/Gamma_l, differential tension, |Delta| < Gamma [default: 0]
    #[arg(long, allow_negative_numbers = true)]
    pub delta: Option<f64>,
    /// B, basement-membrane bending rigidity, >= 0 [default: 0]
    #[arg(long, allow_negative_numbers = true)]
    pub bm_rigidity: Option<f64>,
    /// K, stroma modulus (K_bar = K q1), >= 0 [default: 0]
    #[arg(long, allow_negative_numbers = true)]
    pub stroma_modulus: Option<f64>,
    /// a, preferred cell area, > 0 [default: 1]
    #[arg(long, allow_negative_numbers = true)]
    pub cell_area: Option<f64>,
    /// E, the cells' bulk Young's modulus in Gamma_l / sqrt(A0), >= 0 (plane strain,
    /// one element a cell; xi = 1 / E is the elastocapillary length in sqrt(A0))
    /// [default: 0, the paper's cells without bulk elasticity]
    #[arg(long, allow_negative_numbers = true)]
    pub young_modulus: Option<f64>,
    /// nu, the cells' bulk Poisson ratio, -1 < nu < 0.5 (0.5 excluded: the area
    /// term kappa_A holds the area) [default: 0.3]
    #[arg(long, allow_negative_numbers = true)]
    pub poisson_ratio: Option<f64>,
}

/// The material flags every model command takes (defaults of docs/model.md): the
/// theory's, plus the compressibility of the cells and the strain reference the
/// theory has no use for (its cells are incompressible).
#[derive(clap::Args, Debug, Clone)]
pub struct Material {
    #[command(flatten)]
    pub theory: TheoryMaterial,
    /// kappa_A, cell-area modulus, > 0 [default: 100]
    #[arg(long, allow_negative_numbers = true)]
    pub area_modulus: Option<f64>,
    /// Length the strain is measured from: stress-free L* = N w* (docs/model.md) or the paper's N w0.
    #[arg(long, value_enum, default_value = "stress-free")]
    pub strain_reference: Reference,
    /// The stroma: winkler (the paper's K_bar = K q1), half-space (K |q| per mode),
    /// layer (depth --stroma-depth on a rigid base), bed or fluid (local springs of
    /// fixed stiffness K for long boxes: per unit arc length, per unit projected
    /// length). K = E_bar sqrt(A0) / (2 Gamma_l) for a stroma of plane-strain
    /// modulus E_bar = E / (1 - nu^2).
    #[arg(long, value_enum, default_value = "winkler")]
    pub stroma_model: StromaArg,
    /// Depth d of the layer stroma, in sqrt(A0), > 0 (with --stroma-model layer).
    #[arg(long, allow_negative_numbers = true)]
    pub stroma_depth: Option<f64>,
    /// Poisson ratio of the layer stroma, 0 <= nu < 0.5 (with --stroma-model layer) [default: 0.45]
    #[arg(long, allow_negative_numbers = true)]
    pub stroma_poisson: Option<f64>,
}

/// The stroma's model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum StromaArg {
    /// The paper's Winkler foundation, K_bar = K q1 (tuned to the box's fundamental mode).
    Winkler,
    /// An elastic half-space: mode q feels K |q|.
    HalfSpace,
    /// An elastic layer of depth --stroma-depth on a rigid base.
    Layer,
    /// An elastic bed of fixed stiffness K: (K/2) y^2 per unit basal arc length.
    Bed,
    /// A heavy fluid of stiffness K: (K/2) y^2 per unit projected length dx.
    Fluid,
}

impl TheoryMaterial {
    /// As model material flags (the area modulus at its default).
    pub fn material(&self) -> Material {
        Material {
            theory: self.clone(),
            area_modulus: None,
            strain_reference: Reference::StressFree,
            stroma_model: StromaArg::Winkler,
            stroma_depth: None,
            stroma_poisson: None,
        }
    }
}

impl Material {
    pub fn reference(&self) -> StrainReference {
        self.strain_reference.into()
    }

    /// The one place where flags become validated parameters: flags given override
    /// `base` (or the defaults, N = 20), and every range is checked.
    pub fn resolve(
        &self,
        n_cells: Option<i64>,
        strain: Option<f64>,
        base: Option<Params>,
    ) -> epiflex::Result<Params> {
        let mut p = base.unwrap_or_else(|| Params::new(20));
        p.reference = self.reference();
        if let Some(n) = n_cells {
            if n < 3 {
                return Err(epiflex::Error::InvalidParameter {
                    name: "n_cells",
                    value: n.to_string(),
                    range: format!("integer 3 <= n_cells <= {}", epiflex::params::MAX_CELLS),
                });
            }
            p.n_cells = usize::try_from(n).unwrap_or(usize::MAX);
        }
        let set = |dst: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *dst = v;
            }
        };
        let t = &self.theory;
        set(&mut p.gamma, t.gamma);
        set(&mut p.delta, t.delta);
        set(&mut p.bm_rigidity, t.bm_rigidity);
        set(&mut p.stroma_modulus, t.stroma_modulus);
        set(&mut p.area_modulus, self.area_modulus);
        set(&mut p.cell_area, t.cell_area);
        set(&mut p.strain, strain);
        set(&mut p.young_modulus, t.young_modulus);
        set(&mut p.poisson_ratio, t.poisson_ratio);
        let model = match self.stroma_model {
            StromaArg::Winkler => "winkler",
            StromaArg::HalfSpace => "half-space",
            StromaArg::Layer => "layer",
            StromaArg::Bed => "bed",
            StromaArg::Fluid => "fluid",
        };
        // the default flag keeps the base's stroma (a state file's)
        let keep = self.stroma_model == StromaArg::Winkler
            && self.stroma_depth.is_none()
            && self.stroma_poisson.is_none();
        p.stroma = if keep {
            p.stroma
        } else {
            Stroma::from_parts(model, self.stroma_depth, self.stroma_poisson).map_err(
                |e| match e {
                    // in the flags' words
                    epiflex::Error::InvalidParameter { name, value, range } => {
                        epiflex::Error::InvalidParameter {
                            name,
                            value,
                            range: range
                                .replace("stroma_model", "--stroma-model")
                                .replace("stroma_depth", "--stroma-depth")
                                .replace("stroma_poisson", "--stroma-poisson"),
                        }
                    }
                    e => e,
                },
            )?
        };
        p.validate()?;
        Ok(p)
    }
}

/// The tissue's geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum GeometryArg {
    /// The paper's chain of cells in a periodic box.
    Strip,
    /// A closed ring of N cells around a lumen (docs/model.md, "Rings").
    Ring,
}

/// Which surface of a ring lines its lumen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ApicalArg {
    /// The apical surface (cysts, organoids).
    Inside,
    /// The basal surface (a tissue wrapping a core).
    Outside,
}

/// A ring environment's model.
#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum EnvironmentArg {
    /// Springs on the circle, (k/2) (r - R_s)^2 per unit length.
    Winkler,
    /// An elastic continuum outside (or inside) the basal circle.
    Elastic,
}

impl EnvironmentArg {
    fn model(self) -> EnvironmentModel {
        match self {
            EnvironmentArg::Winkler => EnvironmentModel::Winkler,
            EnvironmentArg::Elastic => EnvironmentModel::Elastic,
        }
    }
}

/// The flags of a ring: its geometry, its orientation and its lumen.
#[derive(clap::Args, Debug, Clone)]
pub struct RingFlags {
    /// strip (the paper's periodic box) or ring (closed around a lumen, docs/model.md, "Rings").
    #[arg(long, value_enum, default_value = "strip")]
    pub geometry: GeometryArg,
    /// Which surface of a ring lines the lumen [default: inside] (with --geometry ring).
    #[arg(long, value_enum)]
    pub apical: Option<ApicalArg>,
    /// P, the lumen's pressure in Gamma_l / sqrt(A0): the energy gains -P A_lumen,
    /// P > 0 inflates [default: 0] (with --geometry ring).
    #[arg(long, allow_negative_numbers = true)]
    pub lumen_pressure: Option<f64>,
    /// k, stiffness of an elastic environment around the basal side (a gel, a
    /// stroma, a core) in Gamma_l / A0: (k/2) (|b_i| - R_s)^2 per unit basal
    /// length, rest radius R_s = (1 - strain) R_b*; with --environment-model
    /// elastic the continuum's modulus K = E / (2 (1 - nu^2)) [default: 0, none]
    /// (with --geometry ring).
    #[arg(long, allow_negative_numbers = true)]
    pub environment_stiffness: Option<f64>,
    /// winkler (springs on the circle) or elastic (a continuum outside the basal
    /// circle, or inside it with --apical outside: the strip's half-space on a
    /// disc, docs/model.md, "A ring's environment") [default: winkler] (with --geometry ring).
    #[arg(long, value_enum)]
    pub environment_model: Option<EnvironmentArg>,
    /// nu, the elastic environment's Poisson ratio, 0 <= nu < 0.5 [default: 0.45]
    /// (with --environment-model elastic).
    #[arg(long, allow_negative_numbers = true)]
    pub environment_poisson: Option<f64>,
    /// A_L, a fixed lumen area in A0 instead of a pressure: a constraint solved
    /// exactly, its multiplier reported as the pressure (with --geometry ring).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "lumen_pressure")]
    pub lumen_area: Option<f64>,
}

impl RingFlags {
    /// A state's ring `r` with the cells `cells` and the ring's flags given
    /// (lumen, environment) in place of its own; its side cannot change.
    pub fn over(&self, r: RingParams, cells: Params) -> anyhow::Result<RingParams> {
        let apical = self.apical.map(|a| match a {
            ApicalArg::Inside => Apical::Inside,
            ApicalArg::Outside => Apical::Outside,
        });
        if let Some(a) = apical.filter(|&a| a != r.apical) {
            return Err(Usage::new(format!(
                "--apical {} differs from the state's ring (apical {}): its cells would turn inside out",
                a.name(),
                r.apical.name()
            ))
            .into());
        }
        let mut out = RingParams { cells, ..r };
        if let Some(p) = self.lumen_pressure {
            out.lumen_pressure = p;
            out.lumen_area = None;
        }
        if let Some(a) = self.lumen_area {
            out.lumen_area = Some(a);
            out.lumen_pressure = 0.0;
        }
        if let Some(k) = self.environment_stiffness {
            out.environment_stiffness = k;
        }
        if let Some(m) = self.environment_model {
            out.environment_model = m.model();
            if out.environment_model == EnvironmentModel::Winkler {
                out.environment_poisson = None;
            }
        }
        if let Some(nu) = self.environment_poisson {
            out.environment_poisson = Some(nu);
        }
        out.validate()?;
        Ok(out)
    }

    /// The ring's validated parameters with the cells `cells`, or None for the
    /// strip; a ring's flag without `--geometry ring` is a usage error.
    pub fn resolve(&self, cells: Params) -> anyhow::Result<Option<RingParams>> {
        if self.geometry == GeometryArg::Strip {
            for (given, name) in [
                (self.apical.is_some(), "--apical"),
                (self.lumen_pressure.is_some(), "--lumen-pressure"),
                (
                    self.environment_stiffness.is_some(),
                    "--environment-stiffness",
                ),
                (self.lumen_area.is_some(), "--lumen-area"),
                (self.environment_model.is_some(), "--environment-model"),
                (self.environment_poisson.is_some(), "--environment-poisson"),
            ] {
                if given {
                    return Err(Usage::new(format!(
                        "{name} is a ring's flag: add --geometry ring"
                    ))
                    .into());
                }
            }
            return Ok(None);
        }
        let r = RingParams {
            cells,
            apical: match self.apical.unwrap_or(ApicalArg::Inside) {
                ApicalArg::Inside => Apical::Inside,
                ApicalArg::Outside => Apical::Outside,
            },
            lumen_pressure: self.lumen_pressure.unwrap_or(0.0),
            environment_stiffness: self.environment_stiffness.unwrap_or(0.0),
            environment_model: self
                .environment_model
                .map_or(EnvironmentModel::Winkler, EnvironmentArg::model),
            environment_poisson: self.environment_poisson,
            lumen_area: self.lumen_area,
        };
        r.validate()?;
        Ok(Some(r))
    }
}

/// A ring's control: what `threshold` and `branch` move.
#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum ControlArg {
    /// The lumen's pressure, lowered (deflation).
    Pressure,
    /// The environment's strain, raised (confinement).
    Strain,
    /// A fixed lumen area, lowered (deflation held by its area; its threshold
    /// is the pressure's, lumen_area_c the area of its circle).
    LumenArea,
}

impl ControlArg {
    /// The control given, or the default: the strain with an environment, else
    /// the pressure.
    pub fn resolve(
        given: Option<ControlArg>,
        ring: &RingParams,
    ) -> epiflex::stability::ring::RingControl {
        use epiflex::stability::ring::RingControl;
        match given {
            Some(ControlArg::Pressure) => RingControl::Pressure,
            Some(ControlArg::Strain) => RingControl::Strain,
            Some(ControlArg::LumenArea) => RingControl::LumenArea,
            None if ring.environment_stiffness > 0.0 => RingControl::Strain,
            None => RingControl::Pressure,
        }
    }
}
