//! The commands' computations and their results, written once for the CLI's
//! `--json`, Python and sweeps ([`crate::sweep`]): each result is a type whose
//! serde serialisation is the command's JSON and whose [`Columns`] are a
//! sweep's CSV columns, so a sweep's row holds exactly what the command prints.
//!
//! ```
//! use epiflex::{Params, commands};
//! let r = commands::threshold(&Params::new(20), &commands::ThresholdOptions::default()).unwrap();
//! let v = serde_json::to_value(&r).unwrap();
//! assert!(v["eps_c"].as_f64().unwrap() > 0.0);
//! assert_eq!(v["bifurcation"], "supercritical");
//! ```

use crate::energy::Terms;
use crate::error::{Error, Result};
use crate::minimize::{Method, Observer, Settings};
use crate::params::{Params, RingParams, Stroma};
use crate::relax::Relaxed;
use crate::relax::ring::RelaxedRing;
use crate::ring::Ring;
use crate::schema::Columns;
use crate::stability::{self, Bifurcation, Optimum, Threshold};
use crate::theory::{ClosedForm, MuForm, Prediction, Theory};
use serde::Serialize;

/// What `threshold` computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThresholdOptions {
    /// Fourier mode m (wavelength N/m cells).
    pub mode: usize,
    /// The first mode to go unstable over all m = 1..N/2 instead.
    pub all_modes: bool,
    /// The paper's protocol (nonlinear relaxations) instead of the Bloch root.
    pub by_relaxation: bool,
    /// Only the threshold: no first unstable mode over all m, no weakly
    /// nonlinear coefficient (a caller who wants eps_c alone pays for it alone).
    pub threshold_only: bool,
}

impl Default for ThresholdOptions {
    fn default() -> Self {
        ThresholdOptions {
            mode: 1,
            all_modes: false,
            by_relaxation: false,
            threshold_only: false,
        }
    }
}

/// `threshold`'s result: the threshold of one box (its fields at the top of the
/// JSON), the first unstable mode over all m where every mode is physical, and
/// the weakly nonlinear coefficient of the reported mode.
#[derive(Debug, Clone, Serialize, Columns)]
pub struct ThresholdReport {
    /// The threshold of the mode asked for.
    #[serde(flatten)]
    pub threshold: Threshold,
    /// Where the mode asked for is not physical (the Winkler stroma off m = 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<&'static str>,
    /// The first mode to go unstable over all m (without a Winkler stroma).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_unstable_mode: Option<FirstMode>,
    /// c = d|Y|^2/d eps at eps_c+ (docs/model.md, "Weakly nonlinear
    /// coefficient"); none with [`ThresholdOptions::threshold_only`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude_slope: Option<f64>,
    /// sign(c): supercritical or subcritical.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bifurcation: Option<Bifurcation>,
}

/// The first unstable mode over all m of a box.
#[derive(Debug, Clone, Copy, Serialize, Columns)]
pub struct FirstMode {
    /// Fourier mode m.
    pub mode: usize,
    /// Its critical strain.
    pub eps_c: f64,
    /// Its wavenumber q = 2 pi m / (N w0).
    pub q: f64,
}

impl FirstMode {
    fn of(t: &Threshold) -> Self {
        FirstMode {
            mode: t.mode,
            eps_c: t.eps_c,
            q: t.q,
        }
    }
}

/// The `threshold` command.
pub fn threshold(p: &Params, o: &ThresholdOptions) -> Result<ThresholdReport> {
    if o.by_relaxation && (o.all_modes || o.mode != 1) {
        return Err(Error::InvalidParameter {
            name: "mode",
            value: o.mode.to_string(),
            range: "1 (the relaxation protocol finds the fundamental mode only)".into(),
        });
    }
    if o.threshold_only && (o.all_modes || o.by_relaxation) {
        return Err(Error::InvalidParameter {
            name: "threshold_only",
            value: "true".into(),
            range: "with the Bloch root of one mode (not with all_modes or method relax)".into(),
        });
    }
    let t = if o.by_relaxation {
        crate::continuation::threshold_by_relaxation(p, None)?
    } else if o.all_modes {
        stability::first_unstable_mode(p)?
    } else {
        stability::threshold(p, o.mode, None)?
    };
    let winkler = p.stroma == Stroma::Winkler;
    let note = (p.stroma_modulus > 0.0 && winkler && (o.all_modes || o.mode != 1))
        .then_some("K > 0: K_bar = K q1 is tuned to m = 1; other modes are not physical");
    if o.threshold_only {
        return Ok(ThresholdReport {
            threshold: t,
            note,
            first_unstable_mode: None,
            amplitude_slope: None,
            bifurcation: None,
        });
    }
    let first = if (p.stroma_modulus == 0.0 || !winkler) && !o.all_modes && !o.by_relaxation {
        Some(stability::first_unstable_mode_knowing(p, &t)?)
    } else {
        None
    };
    // the weakly nonlinear coefficient of the reported mode (docs/model.md); on the
    // exact root where the protocol's eps_c is an extrapolation
    let weakly = if o.by_relaxation {
        stability::weakly_nonlinear(p, &stability::threshold(p, 1, None)?)?
    } else {
        stability::weakly_nonlinear(p, &t)?
    };
    Ok(ThresholdReport {
        threshold: t,
        note,
        first_unstable_mode: first.as_ref().map(FirstMode::of),
        amplitude_slope: Some(weakly.amplitude_slope),
        bifurcation: Some(weakly.bifurcation),
    })
}

/// What `optimum` scans.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OptimumOptions {
    pub n_min: Option<usize>,
    pub n_max: Option<usize>,
    /// Also the first unstable mode of one box of this many cells.
    pub box_cells: Option<usize>,
}

/// `optimum`'s result: the optimal wavelength (its fields at the top of the
/// JSON), and a long box's first unstable mode where asked.
#[derive(Debug, Clone, Serialize, Columns)]
pub struct OptimumReport {
    /// The optimum over N.
    #[serde(flatten)]
    pub optimum: Optimum,
    /// The first unstable mode of a box of `box_cells` cells.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub long_box: Option<LongBox>,
}

/// The first unstable mode of a long box: how many wavelengths fit.
#[derive(Debug, Clone, Serialize, Columns)]
pub struct LongBox {
    /// Cells in the box.
    pub box_cells: usize,
    /// Its first unstable mode m.
    pub mode: usize,
    /// That mode's critical strain.
    pub eps_c: f64,
    /// Cells per wavelength, box_cells / m.
    pub wavelength_cells: f64,
    /// Why the answer is not physical, where it is not ("" where it is).
    pub note: &'static str,
}

/// The `optimum` command.
pub fn optimum(p: &Params, o: &OptimumOptions) -> Result<OptimumReport> {
    let range = match (o.n_min, o.n_max) {
        (None, None) => None,
        (lo, hi) => {
            let (dlo, dhi) = stability::default_range(p);
            Some((lo.unwrap_or(dlo), hi.unwrap_or(dhi)))
        }
    };
    let opt = stability::optimum(p, range)?;
    let long_box = match o.box_cells {
        Some(n) => {
            let t = stability::first_unstable_mode(&Params { n_cells: n, ..*p })?;
            Some(LongBox {
                box_cells: n,
                mode: t.mode,
                eps_c: t.eps_c,
                wavelength_cells: n as f64 / t.mode as f64,
                note: if p.stroma == Stroma::Winkler && p.stroma_modulus > 0.0 {
                    "Winkler stroma: K_bar = K q1 is tuned to the long box's m = 1, so its other modes are not physical; use --stroma-model half-space"
                } else {
                    ""
                },
            })
        }
        None => None,
    };
    Ok(OptimumReport {
        optimum: opt,
        long_box,
    })
}

/// The start and the minimiser of `relax` (the state from `params`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxOptions {
    pub perturb: f64,
    pub harmonic: usize,
    pub noise: f64,
    pub seed: u64,
    pub method: Method,
    pub settings: Settings,
}

impl Default for RelaxOptions {
    fn default() -> Self {
        RelaxOptions {
            perturb: crate::relax::START_AMPLITUDE,
            harmonic: 1,
            noise: 0.0,
            seed: 0,
            method: Method::Newton,
            settings: Settings::default(),
        }
    }
}

/// The flat state of `p` with the options' undulation and noise.
pub fn relax_start(p: &Params, o: &RelaxOptions) -> Result<crate::tissue::Tissue> {
    if o.harmonic < 1 || o.harmonic > p.n_cells / 2 {
        return Err(Error::InvalidParameter {
            name: "harmonic",
            value: o.harmonic.to_string(),
            range: format!("1 <= m <= n_cells / 2 = {}", p.n_cells / 2),
        });
    }
    let start = crate::tissue::Tissue::flat(p)?
        .with_harmonic(o.perturb, o.harmonic)
        .with_noise(o.noise, o.seed);
    // a noise (or an undulation) that inverts cells is the option's fault: name it
    if let Err(Error::InvalidState { message, .. }) =
        crate::energy::Model::new(p)?.check_state(&start)
    {
        let (name, value) = if o.noise > 0.0 {
            ("noise", o.noise)
        } else {
            ("perturb", o.perturb)
        };
        return Err(Error::InvalidParameter {
            name,
            value: value.to_string(),
            range: format!(
                "an amplitude that leaves every cell upright (the flat cell's width is {:.3}, its \
                 thickness {:.3}; at {name} = {value}: {message})",
                p.stress_free_width(),
                p.h()
            ),
        });
    }
    Ok(start)
}

fn check_settings(o: &RelaxOptions) -> Result<()> {
    for (name, v) in [("tol", o.settings.tol), ("step_tol", o.settings.step_tol)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::InvalidParameter {
                name,
                value: v.to_string(),
                range: "a positive number".into(),
            });
        }
    }
    Ok(())
}

/// The default iteration budget of each solve of a ring's relaxation: the
/// method's ([`Method::default_max_iter`]), ten times it at a fixed lumen area
/// (the penalty's Newton steps are by conjugate gradients, and a buckling ring
/// leaves its circle along directions of negative curvature in short steps).
pub fn ring_max_iter(r: &RingParams, method: Method) -> usize {
    budget(r.lumen_area.is_some(), method)
}

/// [`ring_max_iter`] of a ring's branch in `control`: a fixed area's budget
/// where the area is held or is the control.
pub fn ring_branch_max_iter(
    r: &RingParams,
    control: crate::stability::ring::RingControl,
    method: Method,
) -> usize {
    let held = r.lumen_area.is_some() || control == crate::stability::ring::RingControl::LumenArea;
    budget(held, method)
}

fn budget(fixed_area: bool, method: Method) -> usize {
    method.default_max_iter() * if fixed_area { 10 } else { 1 }
}

/// The circle of least energy of a ring (at a fixed lumen area: the circle of
/// that lumen, [`Ring::with_lumen_area`]) with the options' angular mode n =
/// `harmonic` (amplitude `perturb`, along the radius) and noise.
pub fn ring_start(r: &RingParams, o: &RelaxOptions) -> Result<Ring> {
    let n = r.cells.n_cells;
    if o.harmonic > n / 2 {
        return Err(Error::InvalidParameter {
            name: "harmonic",
            value: o.harmonic.to_string(),
            range: format!("0 <= n <= n_cells / 2 = {}", n / 2),
        });
    }
    let circle = match r.lumen_area {
        Some(a) => Ring::with_lumen_area(r, a),
        None => Ring::stress_free(r)?,
    };
    Ok(circle
        .with_mode(o.perturb, o.harmonic)
        .with_noise(o.noise, o.seed))
}

/// `relax --geometry ring`: the ring relaxed from [`ring_start`] to a certified
/// minimum, or the error.
pub fn relax_ring(r: &RingParams, o: &RelaxOptions, obs: &mut dyn Observer) -> Result<RelaxedRing> {
    relax_ring_from(r, &ring_start(r, o)?, o, obs)
}

/// `relax --geometry ring --from-state`: the ring `start` relaxed with the
/// parameters `r` (the options' start is not used). A start mirror-symmetric
/// about vertex 0 (the circle and its seeded mode n without noise, or a
/// state relaxed so) is held so: a buckled ring's pattern turns against its
/// cells along a mode whose stiffness is exponentially small in N / n, below
/// what a solve resolves ([`RelaxedRing::mirror`] says so; noise lets it go).
pub fn relax_ring_from(
    r: &RingParams,
    start: &Ring,
    o: &RelaxOptions,
    obs: &mut dyn Observer,
) -> Result<RelaxedRing> {
    check_settings(o)?;
    let model = crate::energy::RingModel::new(r)?;
    let mirror = start.is_mirror_symmetric(1e-12);
    crate::relax::ring::relax_ring_with(&model, start, o.method, &o.settings, obs, mirror)
}

/// The `relax` command without its pictures: a certified minimum or the error.
pub fn relax(p: &Params, o: &RelaxOptions) -> Result<Relaxed> {
    check_settings(o)?;
    let start = relax_start(p, o)?;
    let model = crate::energy::Model::new(p)?;
    crate::continuation::relax(
        &model,
        &start,
        o.method,
        &o.settings,
        &mut crate::minimize::Silent,
    )
}

/// `energy`'s result: the energy of a state, its terms, the gradient (basal and
/// apical, per vertex), the largest force, the load mu = -dE/dLx, the strain.
#[derive(Debug, Clone, Serialize)]
pub struct EnergyReport {
    /// The energy E.
    pub energy: f64,
    /// E term by term.
    pub terms: Terms,
    /// dE/dx of every vertex.
    pub gradient: Gradient,
    /// The largest per-vertex force.
    pub max_force: f64,
    /// The in-plane load mu = -dE/dLx.
    pub load: f64,
    /// The strain of the state's box.
    pub strain: f64,
}

/// The gradient of the energy per vertex, (d/dx, d/dy).
#[derive(Debug, Clone, Serialize)]
pub struct Gradient {
    /// At the basal vertices b_i.
    pub basal: Vec<[f64; 2]>,
    /// At the apical vertices a_i.
    pub apical: Vec<[f64; 2]>,
}

impl Gradient {
    /// The gradient `g` of a dof vector, `[bx, by, ax, ay]` per lateral edge.
    fn of(g: &[f64]) -> Gradient {
        Gradient {
            basal: g.chunks_exact(4).map(|c| [c[0], c[1]]).collect(),
            apical: g.chunks_exact(4).map(|c| [c[2], c[3]]).collect(),
        }
    }
}

/// The `energy` command of a state (checked first: a state that is no tissue
/// is an error).
pub fn energy(p: &Params, t: &crate::tissue::Tissue) -> Result<EnergyReport> {
    let model = crate::energy::Model::new(p)?;
    model.check_state(t)?;
    let mut g = vec![0.0; t.dofs.len()];
    let e = model.energy_gradient(&t.dofs, t.box_length, &mut g);
    Ok(EnergyReport {
        energy: e,
        terms: model.terms(t),
        gradient: Gradient::of(&g),
        max_force: crate::energy::max_force(&g),
        load: model.load(t),
        strain: p.strain,
    })
}

/// `energy`'s result for a ring's state: the energy, its terms (the cells',
/// the lumen's, the environment's), the gradient, the largest force, and the
/// ring's mean radii and lumen area.
#[derive(Debug, Clone, Serialize)]
pub struct RingEnergyReport {
    /// "ring".
    pub geometry: &'static str,
    /// The energy E.
    pub energy: f64,
    /// E term by term.
    pub terms: crate::energy::RingTerms,
    /// dE/dx of every vertex.
    pub gradient: Gradient,
    /// The largest per-vertex force.
    pub max_force: f64,
    /// Mean radii and the largest deviation from them.
    pub radii: crate::ring::MeanRadii,
    /// The lumen's area.
    pub lumen_area: f64,
}

/// The `energy` command of a ring's state (checked first, as a state file is).
pub fn ring_energy(r: &RingParams, ring: &Ring) -> Result<RingEnergyReport> {
    let model = crate::energy::RingModel::new(r)?;
    model.check_state(ring)?;
    let mut g = vec![0.0; ring.dofs.len()];
    let e = model.energy_gradient(&ring.dofs, &mut g);
    Ok(RingEnergyReport {
        geometry: "ring",
        energy: e,
        terms: model.terms(ring),
        gradient: Gradient::of(&g),
        max_force: crate::energy::max_force(&g),
        radii: ring.mean_radii(),
        lumen_area: ring.lumen_area(),
    })
}

/// `theory`'s result: the closed forms at a tissue length, the prediction,
/// and q0 and mu(2 pi / L) of each form of mu(q).
#[derive(Debug, Clone, Serialize, Columns)]
pub struct TheoryReport {
    /// The tissue length L.
    pub length: f64,
    /// h = sqrt(Gamma a).
    pub h: f64,
    /// Buckling or wrinkling, and the phase.
    pub prediction: Prediction,
    /// Every closed form with its regime.
    pub closed_forms: Vec<ClosedForm>,
    /// q0 and mu(2 pi / L) by the three forms of mu(q).
    pub mu_forms: MuForms,
    /// The parameters the theory reads (a sweep's inputs: no columns).
    #[columns(skip)]
    pub params: TheoryParams,
}

/// The three forms of mu(q) (docs/model.md, "Analytic results of the paper").
#[derive(Debug, Clone, Copy, Serialize, Columns)]
pub struct MuForms {
    /// The series of main text eq. critical_mu.
    pub series: AtLength,
    /// The untruncated rational form alpha/beta.
    pub rational: AtLength,
    /// The root of SI eq. polinom.
    pub polynomial: AtLength,
}

/// A form of mu(q): its minimum q0 (None in the buckling regime or where it has
/// none) and its value at q = 2 pi / L (None where it is undefined).
#[derive(Debug, Clone, Copy, Serialize, Columns)]
pub struct AtLength {
    /// The optimal wavenumber.
    pub q0: Option<f64>,
    /// mu(2 pi / L).
    #[serde(rename = "mu_at_2pi_over_L")]
    pub mu_at_2pi_over_l: Option<f64>,
    /// mu(2 pi / L) / (2 h^2), the strain of the leading-order relation.
    #[serde(rename = "eps_at_2pi_over_L")]
    pub eps_at_2pi_over_l: Option<f64>,
}

/// The parameters of the continuum theory (its cells are incompressible).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct TheoryParams {
    pub gamma: f64,
    pub delta: f64,
    pub bm_rigidity: f64,
    pub stroma_modulus: f64,
    pub cell_area: f64,
    pub n_cells: usize,
    /// The cells' bulk modulus (absent: 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub young_modulus: f64,
    /// The cells' bulk Poisson ratio (absent without bulk elasticity).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub poisson_ratio: Option<f64>,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The `theory` command: the closed forms at tissue length `length` (default
/// N w0), the prediction and q0 / mu(2 pi / L) of each form of mu(q).
pub fn theory(p: &Params, length: Option<f64>) -> Result<TheoryReport> {
    let th = Theory::new(p);
    let l = match length {
        Some(l) if l > 0.0 && l.is_finite() => l,
        Some(l) => {
            return Err(Error::InvalidParameter {
                name: "length",
                value: l.to_string(),
                range: "a positive number".into(),
            });
        }
        None => p.theory_length(),
    };
    let q1 = 2.0 * std::f64::consts::PI / l;
    let at = |f: MuForm| {
        let q0 = th.q0(f).ok().flatten();
        let mu = match f {
            MuForm::Rational => th.mu_rational_checked(q1).ok().flatten(),
            _ => th.mu(f, q1).ok().filter(|v| v.is_finite()),
        };
        AtLength {
            q0,
            mu_at_2pi_over_l: mu,
            eps_at_2pi_over_l: mu.map(|m| m / (2.0 * th.h().powi(2))),
        }
    };
    let mut closed_forms = th.closed_forms(l);
    if p.has_bulk() {
        // the paper's forms are those of cells without bulk elasticity
        for f in &mut closed_forms {
            f.applicable = false;
        }
        // the plate's length is the stress-free tissue's, N w*, unless given
        let lp = length.unwrap_or(p.n_cells as f64 * p.stress_free_width());
        closed_forms.extend(crate::theory::plate::Plate::new(p).closed_forms(lp, p));
    }
    Ok(TheoryReport {
        length: l,
        h: th.h(),
        prediction: th.predict(l),
        closed_forms,
        mu_forms: MuForms {
            series: at(MuForm::Series),
            rational: at(MuForm::Rational),
            polynomial: at(MuForm::Polynomial),
        },
        params: TheoryParams {
            gamma: p.gamma,
            delta: p.delta,
            bm_rigidity: p.bm_rigidity,
            stroma_modulus: p.stroma_modulus,
            cell_area: p.cell_area,
            n_cells: p.n_cells,
            young_modulus: p.young_modulus,
            poisson_ratio: p.has_bulk().then_some(p.poisson_ratio),
        },
    })
}
