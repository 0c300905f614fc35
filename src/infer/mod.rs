//! Parameters from an image's observables (`epiflex infer`): weighted least
//! squares of the linear model's predictions (forward.rs), or of the relaxed
//! shape measured as an image is (nonlinear.rs), against the
//! measurements of `epiflex measure` (or any subset given by hand), with the
//! standard errors and correlations from the Jacobian at the estimate, the rank
//! of the Jacobian and, in words, the combinations the data do not determine,
//! and the paper's closed-form estimates beside the fitted ones.
//!
//! ```toml
//! [measured]                    # value and standard deviation, lengths in sqrt(A0)
//! wavelength = { value = 12.3, sigma = 0.3 }
//! thickness  = { value = 2.0,  sigma = 0.05 }
//! tau        = { value = -0.04, sigma = 0.005 }
//! [fit]                         # the parameters estimated, with bounds
//! delta = [-3.0, 3.0]
//! gamma = [1.0, 9.0]
//! [fixed]                       # the rest (the CLI's defaults otherwise)
//! bm_rigidity = 0.0
//! [options]
//! model = "linear"
//! ```

pub(crate) mod forward;
pub(crate) mod nonlinear;
mod observables;
pub mod pictures;
pub mod ring;
mod start;

pub use observables::{Observable, Values};

use crate::diagnostics::error_at;
use crate::error::{Error, Result};
use crate::params::Params;
use forward::{Prediction, jacobian, predict};

/// Which model predicts the observables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The flat state's instability (forward.rs).
    Linear,
    /// The relaxed shape measured as an image (nonlinear.rs).
    Nonlinear,
}

/// One evaluation of the model.
#[derive(Debug, Clone)]
struct Eval {
    values: Values,
    regime: String,
    linear: Option<Prediction>,
    shape: Option<crate::tissue::Tissue>,
    ring: Option<RingEval>,
}

/// One evaluation of a ring's model: its parameters and the relaxed ring (the
/// nonlinear model's) or the threshold (the linear model's, boxed: it is large).
#[derive(Debug, Clone)]
struct RingEval {
    params: crate::params::RingParams,
    shape: Option<crate::ring::Ring>,
    threshold: Option<Box<crate::stability::ring::RingThreshold>>,
}
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use toml::Spanned;

/// A measured value.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Measured {
    pub value: f64,
    pub sigma: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Measurements {
    wavelength: Option<Measured>,
    q: Option<Measured>,
    thickness: Option<Measured>,
    tau: Option<Measured>,
    amplitude: Option<Measured>,
    eps_c: Option<Measured>,
    length: Option<Measured>,
    /// A ring's mean basal radius.
    basal_radius: Option<Measured>,
    /// A ring's critical lumen pressure.
    pressure_c: Option<Measured>,
    /// A ring's number of folds n (an integer, no sigma).
    folds: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    measured: Spanned<Measurements>,
    fit: Spanned<BTreeMap<String, [f64; 2]>>,
    #[serde(default)]
    fixed: BTreeMap<String, f64>,
    #[serde(default)]
    options: Options,
    /// What `measure` writes about the image, kept as it is.
    #[serde(default)]
    image: Option<toml::Table>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Options {
    model: Option<String>,
    stroma_model: Option<String>,
    /// "strip" (the default) or "ring" (`measure --out` of closed contours writes it).
    geometry: Option<String>,
    /// A ring's apical side: "inside" (the default) or "outside".
    apical: Option<String>,
    /// A ring's control: "pressure" (the default without an environment) or "strain".
    control: Option<String>,
    /// A ring's environment: "winkler" (the default) or "elastic".
    environment_model: Option<String>,
}

/// The parameters `infer` can estimate: the real parameters but the cell area,
/// which sets the unit of length (sqrt(A0)) the measurements are in.
fn estimable() -> impl Iterator<Item = &'static str> {
    crate::params::REAL_PARAMETERS
        .iter()
        .copied()
        .filter(|&p| p != "cell_area")
}

/// The width w of a flat cell of thickness h at the cells' stress-free area:
/// H = a/w - 1/(2 kappa_A w^2) (the model document's flat state) solved for w, the larger
/// root. Independent of Gamma: the measured thickness gives the cell width.
fn width_of_thickness(p: &Params, h: f64) -> f64 {
    let (a, k) = (p.cell_area, p.area_modulus);
    let disc = (a * a - 2.0 * h / k).max(0.0);
    (a + disc.sqrt()) / (2.0 * h)
}

/// The arc length of one wavelength of y = a cos(2 pi x / lambda): lambda times
/// the mean of sqrt(1 + (k a sin t)^2) over a period (a complete elliptic
/// integral), by the trapezoid rule, exact to round-off for this smooth periodic
/// integrand with 256 points up to k a ~ 10 (the first-order lambda (1 + (k a)^2 / 4)
/// is 3 % long at k a = 1.1, the basal surface at 20 eps_c).
fn sinusoid_arc(lambda: f64, a: f64) -> f64 {
    let ka = 2.0 * std::f64::consts::PI * a / lambda;
    let n = 256;
    let mean = (0..n)
        .map(|i| {
            let t = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            (1.0 + (ka * t.sin()).powi(2)).sqrt()
        })
        .sum::<f64>()
        / n as f64;
    lambda * mean
}

/// The nonlinear model's box and strain start for the parameters in `base`:
/// the cells of one wavelength of the sheet's contour (or `n`), and the strain.
/// Cells barely shorten, so N w* is about the contour length of one wavelength,
/// that of the sinusoid |Y| cos(2 pi x / lambda) (|Y| is the amplitude of the
/// basal height's fundamental: half its peak-to-peak), and the strain about
/// 1 - lambda / (N w*); near threshold the weakly nonlinear law
/// |Y|^2 = c (eps - eps_c) is the better start. The strain stays where fixed.
fn nonlinear_start(
    base: &mut Params,
    data: &[(Observable, f64, f64)],
    n: Option<usize>,
    fix_strain: bool,
) -> Result<()> {
    let value = |k: Observable| data.iter().find(|d| d.0 == k).map(|d| d.1);
    let (Some(wl), Some(amp)) = (value(Observable::Wavelength), value(Observable::Amplitude))
    else {
        return Err(Error::NotApplicable(
            "the nonlinear model needs the wavelength and the amplitude".into(),
        ));
    };
    base.n_cells = n.unwrap_or_else(|| {
        ((sinusoid_arc(wl, amp) / base.stress_free_width()).round() as usize).max(3)
    });
    if !fix_strain {
        let geometric = 1.0 - wl / (base.n_cells as f64 * base.stress_free_width());
        let t = crate::stability::threshold(base, 1, None)?;
        let c = crate::stability::weakly_nonlinear(base, &t)?.amplitude_slope;
        let e = t.eps_c.abs().max(1e-4);
        let weak = if c > 0.0 {
            t.eps_c + amp * amp / c
        } else {
            t.eps_c + e
        };
        base.strain = if (weak - t.eps_c).abs() < 3.0 * e {
            weak
        } else {
            geometric.max(t.eps_c + e)
        };
    }
    Ok(())
}

/// A fit's end: the fitted values, the parameters, the model's evaluation
/// there, chi^2 and the iterations.
#[derive(Debug, Clone)]
struct Fitted {
    x: Vec<f64>,
    params: Params,
    eval: Eval,
    chi2: f64,
    iterations: usize,
}

/// A checked inference problem.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The fixed parameters and the starting point of the fitted ones.
    pub base: Params,
    /// (name, lower, upper).
    pub fit: Vec<(&'static str, f64, f64)>,
    /// (observable, value, sigma).
    pub data: Vec<(Observable, f64, f64)>,
    /// The measured tissue length (sets the wavelength where the model buckles).
    pub length: Option<f64>,
    pub kind: Kind,
    /// The contours the measurements came from and sqrt(A0) in their units
    /// (`measure`'s `[image]` source and unit_length), for the pictures.
    pub image: Option<(String, f64)>,
    /// Measurements the model does not use, with the reason.
    pub unused: Vec<String>,
    /// A ring's problem (none: a strip's); its cells are `base`.
    pub ring: Option<ring::RingSetup>,
}

/// The parameter called `name`, as the list holds it.
fn known(name: &str) -> Option<&'static str> {
    estimable().find(|&p| p == name)
}

impl Problem {
    /// Parses and checks a measurements file (`source` names it in messages).
    pub fn parse(text: &str, source: &str) -> Result<Problem> {
        let err = |offset: usize, key: &str, msg: String| error_at(source, text, offset, key, msg);
        let f: File = toml::from_str(text).map_err(|e| {
            let m = e.message();
            match crate::diagnostics::toml_error(&e, source, text) {
                Error::Config { location, key, message } if m.starts_with("missing field `fit`") => Error::Config {
                    location,
                    key,
                    message: format!(
                        "{message}: add [fit] with the parameters to estimate and their bounds, e.g. delta = [-3.0, 3.0]"
                    ),
                },
                other => other,
            }
        })?;
        let kind = match f.options.model.as_deref() {
            None | Some("linear") => Kind::Linear,
            Some("nonlinear") => Kind::Nonlinear,
            Some(other) => {
                return Err(err(
                    0,
                    "model",
                    format!("model = {other}: expected linear or nonlinear"),
                ));
            }
        };
        let image_geometry = f
            .image
            .as_ref()
            .and_then(|t| t.get("geometry")?.as_str().map(str::to_string));
        match f.options.geometry.as_deref().or(image_geometry.as_deref()) {
            None | Some("strip") => {}
            Some("ring") => return ring::parse(&f, text, source, kind),
            Some(other) => {
                return Err(err(
                    0,
                    "geometry",
                    format!("geometry = {other}: expected strip or ring"),
                ));
            }
        }
        let m = f.measured.get_ref();
        if let Some(name) = [
            ("basal_radius", m.basal_radius.is_some()),
            ("pressure_c", m.pressure_c.is_some()),
            ("folds", m.folds.is_some()),
        ]
        .iter()
        .find_map(|&(k, given)| given.then_some(k))
        {
            return Err(err(
                f.measured.span().start,
                name,
                format!("{name} is a ring's observable: add geometry = \"ring\" to [options]"),
            ));
        }
        let mut base = Params::new(20);
        for (k, v) in &f.fixed {
            let name = known(k).ok_or_else(|| {
                err(
                    0,
                    k,
                    format!("{k} is not a parameter: expected one of {}", names()),
                )
            })?;
            base.set_real(name, *v)?;
        }
        base.stroma = crate::params::Stroma::from_parts(
            f.options.stroma_model.as_deref().unwrap_or("winkler"),
            None,
            None,
        )?;
        let mut fit = fit_section(
            &f,
            &err,
            &known,
            "a parameter",
            &names(),
            (
                "strain",
                "the strain is not fitted by hand: the nonlinear model fits it to the amplitude (or fix it)",
            ),
        )?;
        // start at the default where it is inside the bounds, else in their middle
        for &(name, lo, hi) in &fit {
            let current = base.real(name).unwrap_or(f64::NAN);
            if !(current > lo && current < hi) {
                base.set_real(name, 0.5 * (lo + hi))?;
            }
        }
        let m = f.measured.get_ref();
        let at = f.measured.span().start;
        let mut data = Vec::new();
        let mut push =
            |k: Observable, v: &Option<Measured>| measured_value(&err, at, k, v, &mut data);
        if m.q.is_some() && m.wavelength.is_some() {
            return Err(err(at, "q", "give wavelength or q, not both".into()));
        }
        let from_q = m.q.map(|q| Measured {
            value: 2.0 * std::f64::consts::PI / q.value,
            sigma: 2.0 * std::f64::consts::PI * q.sigma / (q.value * q.value),
        });
        push(Observable::Wavelength, &m.wavelength.or(from_q))?;
        push(Observable::EpsC, &m.eps_c)?;
        push(Observable::Tau, &m.tau)?;
        push(Observable::Thickness, &m.thickness)?;
        push(Observable::Amplitude, &m.amplitude)?;
        let has = |k: Observable| data.iter().any(|d| d.0 == k);
        let mut unused = Vec::new();
        match kind {
            // the linear model has no amplitude: a measurements file of `measure`
            // has one, which it leaves aside (and says so)
            Kind::Linear if has(Observable::Amplitude) => {
                data.retain(|d| d.0 != Observable::Amplitude);
                unused.push(
                    "amplitude: an observable of the relaxed shape (model = \"nonlinear\"), not of the linear model"
                        .to_string(),
                );
            }
            Kind::Nonlinear if has(Observable::EpsC) => {
                return Err(err(
                    at,
                    "eps_c",
                    "eps_c is an observable of the flat state's instability (model = \"linear\"), not of a relaxed shape"
                        .into(),
                ));
            }
            Kind::Nonlinear if !has(Observable::Wavelength) || !has(Observable::Amplitude) => {
                return Err(err(
                    at,
                    "measured",
                    "the nonlinear model needs the wavelength (it sets the box of cells) and the amplitude (it sets the strain)"
                        .into(),
                ));
            }
            _ => {}
        }
        if data.is_empty() {
            return Err(err(at, "measured", "no measurement".into()));
        }
        base.validate()?;
        if kind == Kind::Nonlinear {
            let fix_strain = f.fixed.contains_key("strain");
            // a start for Gamma from the thickness (H = Gamma w of the flat cell):
            // the box below depends on it, and Gamma is what a tissue varies most
            if let (Some(h), Some(&(_, lo, hi))) = (
                data.iter()
                    .find(|d| d.0 == Observable::Thickness)
                    .map(|d| d.1),
                fit.iter().find(|p| p.0 == "gamma"),
            ) {
                base.gamma = (h / width_of_thickness(&base, h)).clamp(lo, hi);
            }
            nonlinear_start(&mut base, &data, None, fix_strain)?;
            if !fix_strain {
                fit.push(("strain", -0.9, 0.9));
            }
        }
        let image = image_of(&f);
        Ok(Problem {
            base,
            fit,
            data,
            length: m.length.map(|l| l.value),
            kind,
            image,
            unused,
            ring: None,
        })
    }

    /// Reads a measurements file.
    pub fn from_file(path: &std::path::Path) -> Result<Problem> {
        let text = crate::files::read_to_string(path)?;
        Problem::parse(&text, &path.display().to_string())
    }
}

/// The `[fit]` section checked: each parameter one `known` gives (`what` it
/// must be, one of `names`), its bounds finite and ordered, not also fixed,
/// and not `control.0`, which `control.1` says why.
fn fit_section(
    f: &File,
    err: &dyn Fn(usize, &str, String) -> Error,
    known: &dyn Fn(&str) -> Option<&'static str>,
    what: &str,
    names: &str,
    control: (&str, &str),
) -> Result<Vec<(&'static str, f64, f64)>> {
    let at = f.fit.span().start;
    let mut fit = Vec::new();
    for (k, &[lo, hi]) in f.fit.get_ref() {
        let name = known(k)
            .ok_or_else(|| err(at, k, format!("{k} is not {what}: expected one of {names}")))?;
        if lo >= hi || !lo.is_finite() || !hi.is_finite() {
            return Err(err(
                at,
                k,
                format!("bounds [{lo}, {hi}]: expected lower < upper"),
            ));
        }
        if f.fixed.contains_key(k) {
            return Err(err(at, k, format!("{k} is both fitted and fixed")));
        }
        if name == control.0 {
            return Err(err(at, k, control.1.to_string()));
        }
        fit.push((name, lo, hi));
    }
    if fit.is_empty() {
        return Err(err(at, "fit", "no parameter to fit".into()));
    }
    Ok(fit)
}

/// A measured value `v` of `k` checked (a positive, finite sigma) and added to `data`.
fn measured_value(
    err: &dyn Fn(usize, &str, String) -> Error,
    at: usize,
    k: Observable,
    v: &Option<Measured>,
    data: &mut Vec<(Observable, f64, f64)>,
) -> Result<()> {
    if let Some(x) = v {
        let name = k.name();
        if !(x.sigma > 0.0 && x.sigma.is_finite() && x.value.is_finite()) {
            return Err(err(
                at,
                name,
                format!("{name}: sigma = {} must be positive and finite", x.sigma),
            ));
        }
        data.push((k, x.value, x.sigma));
    }
    Ok(())
}

/// The contours the measurements came from and sqrt(A0) in their units.
fn image_of(f: &File) -> Option<(String, f64)> {
    f.image.as_ref().and_then(|t| {
        Some((
            t.get("source")?.as_str()?.to_string(),
            t.get("unit_length")?.as_float()?,
        ))
    })
}

fn names() -> String {
    estimable().collect::<Vec<_>>().join(", ")
}

/// An estimate.
#[derive(Debug, Clone, Serialize)]
pub struct Estimate {
    pub value: f64,
    /// None where the data do not determine the parameter.
    pub std_error: Option<f64>,
    /// The estimate sits at a bound of the fit.
    pub at_bound: bool,
}

/// A residual: (prediction - measurement) / sigma.
#[derive(Debug, Clone, Serialize)]
pub struct Residual {
    pub measured: f64,
    pub predicted: f64,
    pub normalized: f64,
}

/// What `infer` reports.
#[derive(Debug, Clone, Serialize)]
pub struct Inference {
    pub estimates: BTreeMap<String, Estimate>,
    /// The correlation matrix in the order of `parameters`; None where a parameter
    /// is not determined.
    pub correlation: Vec<Vec<Option<f64>>>,
    /// The parameters in the order of the rows and columns of `correlation`.
    pub parameters: Vec<String>,
    pub residuals: BTreeMap<String, Residual>,
    pub chi2: f64,
    pub rank: usize,
    pub not_identified: Vec<String>,
    pub closed_form: BTreeMap<String, serde_json::Value>,
    pub model: &'static str,
    pub regime: String,
    pub iterations: usize,
    /// How the standard errors were found.
    pub errors_from: &'static str,
    /// Measurements left aside, with the reason.
    pub unused: Vec<String>,
    /// The cells' parameters at the estimate.
    pub params: Params,
    /// A ring's parameters at the estimate (its cells are `params`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ring: Option<crate::params::RingParams>,
    /// A ring's folds: the image's, and the mode the model's circle loses
    /// first at the estimate (linear) or the relaxed ring's folds (nonlinear).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub folds: Option<Folds>,
}

/// A ring's number of folds, measured and predicted.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
pub struct Folds {
    /// The image's (none where the measurements have none).
    pub measured: Option<usize>,
    /// The model's at the estimate.
    pub predicted: usize,
}

impl Problem {
    /// The cells' parameters at the fitted values `x`, and a ring's.
    fn params_at(&self, x: &[f64]) -> (Params, Option<crate::params::RingParams>) {
        let mut p = self.base;
        let mut ring = self.ring_params();
        for (k, (name, _, _)) in self.fit.iter().enumerate() {
            // the names were checked when the problem was parsed
            match &mut ring {
                Some(r) => ring::set(r, name, x[k]).ok(),
                None => p.set_real(name, x[k]).ok(),
            };
        }
        (ring.map_or(p, |r| r.cells), ring)
    }

    /// A ring's parameters at the start (its cells the base); none for a strip.
    fn ring_params(&self) -> Option<crate::params::RingParams> {
        self.ring.map(|s| crate::params::RingParams {
            cells: self.base,
            ..s.params
        })
    }

    /// The fitted parameters' values at the start.
    fn start(&self) -> Vec<f64> {
        self.fit
            .iter()
            .map(|&(name, _, _)| match &self.ring_params() {
                Some(r) => ring::get(r, name),
                None => self.base.real(name),
            })
            .map(|v| v.unwrap_or(f64::NAN))
            .collect()
    }

    /// The parameters of an evaluation in a few words.
    fn describe(&self, p: &Params, e: &Eval) -> String {
        match &e.ring {
            Some(re) => ring::describe(&re.params),
            None => forward::describe(p),
        }
    }

    /// Whether the fitted `name` is the nonlinear model's nuisance control (the
    /// strip's strain, a ring's strain or lumen pressure), fixed by the amplitude.
    pub fn is_nuisance(&self, name: &str) -> bool {
        match &self.ring {
            Some(s) => self.kind == Kind::Nonlinear && name == ring::control_parameter(s.control),
            None => name == "strain",
        }
    }

    /// Sets the start of the parameter `name` (the ring's or the cells').
    pub fn set_start(&mut self, name: &str, v: f64) -> Result<()> {
        match &mut self.ring {
            Some(s) if ring::RING_PARAMETERS.contains(&name) => ring::set(&mut s.params, name, v),
            _ => self.base.set_real(name, v),
        }
    }

    /// This problem started at the estimate `r`.
    pub fn started_at(&self, r: &Inference) -> Problem {
        let mut pb = self.clone();
        pb.base = r.params;
        if let (Some(s), Some(rp)) = (&mut pb.ring, r.ring) {
            s.params = rp;
        }
        pb
    }

    fn residuals(&self, e: &Eval) -> DVector<f64> {
        DVector::from_iterator(
            self.data.len(),
            self.data.iter().map(|&(k, v, s)| (e.values[k] - v) / s),
        )
    }

    /// The model's observables at the fitted values `x`.
    fn evaluate(&self, x: &[f64]) -> Result<(Params, Eval)> {
        let (p, r) = self.params_at(x);
        let e = match (r, &self.ring) {
            (Some(r), Some(s)) => self.evaluate_ring(&r, s)?,
            _ => self.evaluate_strip(&p)?,
        };
        Ok((p, e))
    }

    fn evaluate_ring(&self, r: &crate::params::RingParams, s: &ring::RingSetup) -> Result<Eval> {
        let (values, regime, shape, threshold) = match self.kind {
            Kind::Linear => {
                let (t, v) = ring::threshold(r, s)?;
                let regime = format!("ring: the circle's threshold in mode n = {}", t.mode);
                (v, regime, None, Some(Box::new(t)))
            }
            Kind::Nonlinear => {
                let folds = s.folds.unwrap_or(2);
                let shape = ring::relaxed(r, folds)?;
                let v = ring::observe(&shape)?.1;
                (
                    v,
                    format!("ring: relaxed, {folds} folds"),
                    Some(shape),
                    None,
                )
            }
        };
        Ok(Eval {
            values,
            regime,
            linear: None,
            shape: None,
            ring: Some(RingEval {
                params: *r,
                shape,
                threshold,
            }),
        })
    }

    fn evaluate_strip(&self, p: &Params) -> Result<Eval> {
        match self.kind {
            Kind::Linear => {
                let pr = predict(p, self.length)?;
                Ok(Eval {
                    values: pr.values,
                    regime: format!("{:?}", pr.regime).to_lowercase(),
                    linear: Some(pr),
                    shape: None,
                    ring: None,
                })
            }
            Kind::Nonlinear => {
                let t = nonlinear::relaxed(p)?;
                Ok(Eval {
                    values: nonlinear::observe(&t)?,
                    regime: "relaxed shape".into(),
                    linear: None,
                    shape: Some(t),
                    ring: None,
                })
            }
        }
    }

    fn weighted_jacobian(&self, p: &Params, e: &Eval, x: &[f64]) -> Result<DMatrix<f64>> {
        let steps: Vec<(&str, f64, f64)> = self
            .fit
            .iter()
            .zip(x)
            .map(|(&(name, lo, hi), &v)| {
                // the nuisance controls by a relative step
                let h = if name == "strain" || name == "lumen_pressure" {
                    1e-3 * v.abs().max(1e-5)
                } else {
                    1e-5 * (hi - lo)
                };
                // central differences inside the bounds (a parameter at its bound is
                // differenced a step inside)
                (name, v.clamp(lo + h, hi - h), h)
            })
            .collect();
        let d: Vec<Values> = match (&e.linear, &e.shape, &e.ring) {
            (Some(pr), _, _) => jacobian(p, pr, self.length, &steps)?,
            (_, Some(t), _) => nonlinear::jacobian(p, t, &steps)?,
            (_, _, Some(re)) => match (&re.shape, &self.ring) {
                (Some(shape), _) => ring::nonlinear_jacobian(&re.params, shape, &steps)?,
                (None, Some(s)) => ring::linear_jacobian(&re.params, s, &steps)?,
                (None, None) => {
                    return Err(Error::NotApplicable(
                        "a ring's evaluation without its setup".into(),
                    ));
                }
            },
            (None, None, None) => {
                return Err(Error::NotApplicable(
                    "an evaluation without a prediction or a shape".into(),
                ));
            }
        };
        Ok(DMatrix::from_fn(self.data.len(), self.fit.len(), |r, c| {
            let (k, _, s) = self.data[r];
            d[c][k] / s
        }))
    }

    /// Levenberg-Marquardt within the bounds, from the problem's start, and the
    /// report. The nonlinear model's box (its cells per wavelength, an integer)
    /// is a parameter too: from the start's box, the neighbouring boxes are fitted
    /// in turn, each from the best estimate so far, for as long as chi^2 falls
    /// (at most 6 cells either way); the best fit is the result. The box chosen
    /// at the start's Gamma is right only near it: held fixed, the fit at
    /// Gamma = 6 or 8 cannot produce the measured wavelength (550 sigma off).
    pub fn solve(&self) -> Result<Inference> {
        let first = self.minimise();
        // a ring's N is counted in the image: no box to fit
        if self.kind != Kind::Nonlinear || self.ring.is_some() {
            return self.report(&first?);
        }
        let fix_strain = !self.fit.iter().any(|f| f.0 == "strain");
        let n0 = self.base.n_cells;
        let in_box = |n: usize, from: &Params| -> Result<(Problem, Fitted)> {
            let mut pb = self.clone();
            pb.base = Params {
                n_cells: n,
                ..*from
            };
            nonlinear_start(&mut pb.base, &self.data, Some(n), fix_strain)?;
            let r = pb.minimise()?;
            Ok((pb, r))
        };
        let mut start = self.base;
        let mut first_err = None;
        let mut best = match first {
            Ok(r) => {
                start = r.params;
                Some((self.clone(), r))
            }
            Err(e) => {
                first_err = Some(e);
                None
            }
        };
        for dir in [-1i64, 1] {
            let mut from = best.as_ref().map_or(start, |b| b.1.params);
            for k in 1..=6i64 {
                let n = n0 as i64 + dir * k;
                if n < 3 {
                    break;
                }
                match in_box(n as usize, &from) {
                    Ok((pb, r)) if best.as_ref().is_none_or(|b| r.chi2 < b.1.chi2) => {
                        from = r.params;
                        best = Some((pb, r));
                    }
                    _ => break,
                }
            }
        }
        match (best, first_err) {
            (Some((pb, fit)), _) => pb.report(&fit),
            (None, Some(e)) => Err(e),
            (None, None) => Err(Error::Fit("no box gave a fit".into())),
        }
    }

    /// The least chi^2 with the parameters in `fit` free (the rest as in `base`).
    pub fn solve_chi2(&self) -> Result<f64> {
        if self.fit.is_empty() {
            return Ok(self.residuals(&self.evaluate(&[])?.1).norm_squared());
        }
        Ok(self.minimise()?.chi2)
    }

    /// Levenberg-Marquardt within the bounds from `x`; a trial point where the
    /// model has no chi^2 is rejected as one that raises it.
    fn minimise_from(&self, mut x: Vec<f64>) -> Result<Fitted> {
        let n = self.fit.len();
        let clamp = |x: &mut Vec<f64>| {
            for (v, &(_, lo, hi)) in x.iter_mut().zip(&self.fit) {
                *v = v.clamp(lo, hi);
            }
        };
        let eval = |x: &[f64]| -> Result<(Params, Eval, f64)> {
            let (p, e) = self.evaluate(x)?;
            let chi2 = self.residuals(&e).norm_squared();
            Ok((p, e, chi2))
        };
        let (mut p, mut pr, mut chi2) = eval(&x)?;
        let mut lambda = 1e-3;
        let mut iterations = 0;
        let mut converged = false;
        for it in 0..100 {
            iterations = it + 1;
            crate::cancel::check()?;
            let j = self.weighted_jacobian(&p, &pr, &x)?;
            let r = self.residuals(&pr);
            let mut jtj = j.transpose() * &j;
            let mut g = j.transpose() * &r;
            // a parameter at a bound that chi^2 pushes outward stays there (projected step)
            for (i, &(_, lo, hi)) in self.fit.iter().enumerate() {
                let at_lo = x[i] <= lo + 1e-12 * (hi - lo) && g[i] > 0.0;
                let at_hi = x[i] >= hi - 1e-12 * (hi - lo) && g[i] < 0.0;
                if at_lo || at_hi {
                    g[i] = 0.0;
                    for k in 0..n {
                        jtj[(i, k)] = 0.0;
                        jtj[(k, i)] = 0.0;
                    }
                    jtj[(i, i)] = 1.0;
                }
            }
            let mut improved = false;
            for _ in 0..30 {
                let mut a = jtj.clone();
                for i in 0..n {
                    a[(i, i)] += lambda * jtj[(i, i)].max(1e-12);
                }
                let Some(step) = a.svd(true, true).solve(&(-&g), 1e-14).ok() else {
                    lambda *= 10.0;
                    continue;
                };
                let mut next: Vec<f64> = x.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
                clamp(&mut next);
                match eval(&next) {
                    Ok((np, npr, nchi)) if nchi <= chi2 => {
                        let small = next
                            .iter()
                            .zip(&x)
                            .zip(&self.fit)
                            .all(|((a, b), &(_, lo, hi))| (a - b).abs() <= 1e-9 * (hi - lo));
                        let flat = chi2 - nchi <= 1e-10 * chi2 + 1e-14;
                        (x, p, pr, chi2) = (next, np, npr, nchi);
                        lambda = (lambda * 0.3).max(1e-12);
                        improved = true;
                        converged = small || flat;
                        break;
                    }
                    _ => lambda *= 10.0,
                }
            }
            if !improved {
                // no step lowers chi^2: a minimum within the bounds (or a stall, below)
                converged = g.norm() <= 1e-6 * (1.0 + chi2.sqrt()) || lambda > 1e10;
                break;
            }
            if converged {
                break;
            }
        }
        if !converged {
            return Err(Error::Fit(format!(
                "the fit did not converge in {iterations} iterations (chi^2 = {chi2:.4e} at {})",
                self.describe(&p, &pr)
            )));
        }
        Ok(Fitted {
            x,
            params: p,
            eval: pr,
            chi2,
            iterations,
        })
    }

    fn report(&self, fit: &Fitted) -> Result<Inference> {
        let Fitted {
            x,
            params: p,
            eval: pr,
            chi2,
            iterations,
        } = fit;
        let (chi2, iterations) = (*chi2, *iterations);
        let r = self.residuals(pr);
        if let Some(w) = (0..r.len()).find(|&i| r[i].abs() > 5.0) {
            let (k, v, s) = self.data[w];
            return Err(Error::Fit(format!(
                "the model cannot produce the measured {} = {v} +- {s}: at its best fit within the bounds ({}) \
                 it predicts {:.6e}, {:.1} sigma away",
                k.name(),
                self.describe(p, pr),
                pr.values[k],
                r[w]
            )));
        }
        let j = self.weighted_jacobian(p, pr, x)?;
        let n = self.fit.len();
        let svd = j.clone().svd(true, true);
        let smax = svd.singular_values.iter().fold(0.0f64, |m, &s| m.max(s));
        let tol = 1e-6 * smax.max(1e-300);
        let rank = svd.singular_values.iter().filter(|&&s| s > tol).count();
        // covariance from the pseudo-inverse of J^T J on the determined subspace
        let v_t = svd.v_t.as_ref().expect("computed with v");
        let mut cov = DMatrix::<f64>::zeros(n, n);
        let mut null: Vec<DVector<f64>> = Vec::new();
        for (i, &s) in svd.singular_values.iter().enumerate() {
            let v = v_t.row(i).transpose();
            if s > tol {
                cov += &v * v.transpose() / (s * s);
            } else {
                null.push(v);
            }
        }
        // with fewer data than parameters the SVD has fewer singular values
        if svd.singular_values.len() < n {
            let full = j.transpose() * &j;
            let e = full.symmetric_eigen();
            for (i, &l) in e.eigenvalues.iter().enumerate() {
                if l.abs() <= tol * tol
                    && !null
                        .iter()
                        .any(|v| v.dot(&e.eigenvectors.column(i)).abs() > 0.9)
                {
                    null.push(e.eigenvectors.column(i).into_owned());
                }
            }
        }
        let undetermined = |i: usize| null.iter().any(|v| v[i].abs() > 1e-3);
        let mut estimates = BTreeMap::new();
        for (i, &(name, lo, hi)) in self.fit.iter().enumerate() {
            estimates.insert(
                name.to_string(),
                Estimate {
                    value: x[i],
                    std_error: (!undetermined(i)).then(|| cov[(i, i)].sqrt()),
                    at_bound: (x[i] - lo).abs() <= 1e-9 * (hi - lo)
                        || (x[i] - hi).abs() <= 1e-9 * (hi - lo),
                },
            );
        }
        let correlation = (0..n)
            .map(|a| {
                (0..n)
                    .map(|b| {
                        (!undetermined(a) && !undetermined(b))
                            .then(|| cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt())
                    })
                    .collect()
            })
            .collect();
        let residuals = self
            .data
            .iter()
            .zip(r.iter())
            .map(|(&(k, v, _), &z)| {
                (
                    k.name().to_string(),
                    Residual {
                        measured: v,
                        predicted: pr.values[k],
                        normalized: z,
                    },
                )
            })
            .collect();
        let not_identified = null.iter().map(|v| self.combination(v, x)).collect();
        // (a linear ring's first mode is a threshold of its own: found once)
        let folds = self.folds_at(pr)?;
        Ok(Inference {
            estimates,
            correlation,
            parameters: self.fit.iter().map(|f| f.0.to_string()).collect(),
            residuals,
            chi2,
            rank,
            not_identified,
            // the inverted forms of the parameters fitted only
            closed_form: self
                .closed_forms(pr)
                .into_iter()
                .filter(|(k, _)| self.fit.iter().any(|f| f.0 == k))
                .collect(),
            model: match self.kind {
                Kind::Linear => "linear",
                Kind::Nonlinear => "nonlinear",
            },
            regime: match folds {
                Some(Folds {
                    measured: Some(m),
                    predicted,
                }) if m != predicted && self.kind == Kind::Linear => format!(
                    "{}; but its first mode at the estimate is n = {predicted}, not the image's {m}",
                    pr.regime
                ),
                _ => pr.regime.clone(),
            },
            iterations,
            errors_from: "the Jacobian at the estimate (linearised; the combinations not identified have none)",
            unused: self.unused.clone(),
            params: *p,
            ring: pr.ring.as_ref().map(|re| re.params),
            folds,
        })
    }

    /// A ring's folds at the evaluation `e`: the circle's first mode (linear),
    /// the relaxed ring's (nonlinear); none for a strip.
    fn folds_at(&self, e: &Eval) -> Result<Option<Folds>> {
        let (Some(re), Some(s)) = (&e.ring, &self.ring) else {
            return Ok(None);
        };
        let predicted = match &re.shape {
            Some(shape) => ring::observe(shape)?.0.folds,
            None => match s.folds {
                Some(_) => crate::stability::ring::ring_threshold(&re.params, s.control)?.mode,
                None => re.threshold.as_ref().map_or(0, |t| t.mode),
            },
        };
        Ok(Some(Folds {
            measured: s.folds,
            predicted,
        }))
    }

    /// A direction the data do not see, in words: as ratios of the parameters'
    /// changes, and as a ratio or a product of the parameters where it is one
    /// (equal changes of their logarithms).
    fn combination(&self, v: &DVector<f64>, x: &[f64]) -> String {
        let big: Vec<(f64, f64, &str)> = v
            .iter()
            .zip(x)
            .zip(&self.fit)
            .map(|((&a, &b), f)| (a, b, f.0))
            .filter(|(a, _, _)| a.abs() > 0.05 * v.amax())
            .collect();
        let lead = big
            .iter()
            .fold(0.0f64, |m, t| if t.0.abs() > m.abs() { t.0 } else { m });
        let ratios = big
            .iter()
            .map(|(a, _, n)| format!("d{n} {:+.3}", a / lead))
            .collect::<Vec<_>>()
            .join(" : ");
        // the same direction in logarithms, d ln p = dp / p
        let logs: Vec<f64> = big
            .iter()
            .map(|(a, b, _)| if *b != 0.0 { a / b } else { f64::NAN })
            .collect();
        let tail = match (big.as_slice(), logs.as_slice()) {
            ([_], _) => String::new(),
            ([(_, _, p), (_, _, q)], [a, b]) if (a - b).abs() < 0.05 * a.abs().max(b.abs()) => {
                format!(": only {q}/{p} is determined")
            }
            ([(_, _, p), (_, _, q)], [a, b]) if (a + b).abs() < 0.05 * a.abs().max(b.abs()) => {
                format!(": only {p}*{q} is determined")
            }
            _ => ": one combination of them is determined, not each".into(),
        };
        match big.as_slice() {
            [(_, _, p)] => format!("{p} is not determined (the data do not depend on it here)"),
            _ => format!("the data do not change along {ratios}{tail}"),
        }
    }

    /// The paper's closed forms inverted where their observables were measured.
    fn closed_forms(&self, e: &Eval) -> BTreeMap<String, serde_json::Value> {
        let regime = match &e.linear {
            Some(pr) => pr.regime,
            // a relaxed shape: the regime its flat state has
            None => match predict(&self.base, self.length) {
                Ok(pr) => pr.regime,
                Err(_) => return BTreeMap::new(),
            },
        };
        use serde_json::json;
        let get = |k: Observable| self.data.iter().find(|d| d.0 == k).map(|d| d.1);
        let mut out = BTreeMap::new();
        let pi = std::f64::consts::PI;
        if let Some(h) = get(Observable::Thickness) {
            out.insert(
                "gamma".into(),
                json!({"value": h * h / self.base.cell_area, "form": "h = sqrt(Gamma a) (incompressible flat cells)"}),
            );
        }
        if let (Some(l), Some(tau), crate::stability::Regime::Buckling) = (
            get(Observable::Wavelength).or(self.length),
            get(Observable::Tau),
            regime,
        ) {
            out.insert(
                "bm_rigidity".into(),
                json!({"value": tau * l.powi(4) / (4.0 * pi.powi(4)), "form": "tau^[B] = 4 pi^4 B / L^4 (K = Delta = 0)"}),
            );
            out.insert(
                "delta".into(),
                json!({"value": -tau * l * l / (pi * pi), "form": "tau = -pi^2 Delta / L^2 (leading order, K = B = 0)"}),
            );
        }
        if let (Some(l), crate::stability::Regime::Wrinkling) =
            (get(Observable::Wavelength), regime)
        {
            let q = 2.0 * pi / l;
            out.insert(
                "stroma_modulus".into(),
                json!({"value": q.powi(3) / 2.0, "form": "q0^[K] = (2K)^(1/3) (Delta = B = 0, small K)"}),
            );
        }
        out
    }
}

#[cfg(test)]
mod tests;
