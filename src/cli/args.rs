//! Raw parameter flags and their resolution into one validated [`Params`].

use epiflex::minimize::Method;
use epiflex::{Params, StrainReference};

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
    /// L* = N w*, the relaxed flat tissue (MODEL.md).
    StressFree,
    /// The paper's literal L0 = N w0 = N sqrt(a/Gamma).
    Paper,
}

/// Minimisation method.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum MethodArg {
    /// Newton with exact Hessian and line search.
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

/// The model's parameter flags (defaults of MODEL.md).
#[derive(clap::Args, Debug, Clone)]
pub struct ParamArgs {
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
    /// kappa_A, cell-area modulus, > 0 [default: 100]
    #[arg(long, allow_negative_numbers = true)]
    pub area_modulus: Option<f64>,
    /// a, preferred cell area, > 0 [default: 1]
    #[arg(long, allow_negative_numbers = true)]
    pub cell_area: Option<f64>,
    /// N, cells in the periodic box (= cells per wavelength), integer >= 3 [default: 20]
    #[arg(long, allow_negative_numbers = true)]
    pub n_cells: Option<i64>,
    /// eps, compressive strain from the stress-free length, -1 < eps < 1 [default: 0]
    #[arg(long, allow_negative_numbers = true)]
    pub strain: Option<f64>,
    /// Length the strain is measured from: stress-free L* = N w* (MODEL.md) or the paper's N w0.
    #[arg(long, value_enum, default_value = "stress-free")]
    pub strain_reference: Reference,
}

impl ParamArgs {
    pub fn reference(&self) -> StrainReference {
        self.strain_reference.into()
    }

    /// The one place where flags become validated parameters: flags given override
    /// `base` (or the defaults), and every range is checked.
    pub fn resolve(&self, base: Option<Params>) -> epiflex::Result<Params> {
        let mut p = base.unwrap_or_else(|| Params::new(20));
        p.reference = self.reference();
        if let Some(n) = self.n_cells {
            if n < 3 {
                return Err(epiflex::Error::InvalidParameter {
                    name: "n_cells",
                    value: n.to_string(),
                    range: "integer n_cells >= 3".into(),
                });
            }
            p.n_cells = usize::try_from(n).unwrap_or(usize::MAX);
        }
        let set = |dst: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *dst = v;
            }
        };
        set(&mut p.gamma, self.gamma);
        set(&mut p.delta, self.delta);
        set(&mut p.bm_rigidity, self.bm_rigidity);
        set(&mut p.stroma_modulus, self.stroma_modulus);
        set(&mut p.area_modulus, self.area_modulus);
        set(&mut p.cell_area, self.cell_area);
        set(&mut p.strain, self.strain);
        p.validate()?;
        Ok(p)
    }
}
