//! Energy minimisers behind one small trait, in the spirit of argmin's
//! CostFunction / Gradient split: an [`Objective`] knows its cost, gradient and
//! Hessian; a [`Minimizer`] knows only how to walk downhill; an [`Observer`]
//! sees every iteration (progress bars, logs) without living in the solver loop.
//!
//! A minimiser stops at a *certified* minimum (docs/model.md, "Certified minimum"):
//! the largest per-vertex force is <= `tol`, every component of the Newton step
//! -H^-1 g is <= `step_tol` (the distance to the minimum, which a small force
//! alone does not bound near a threshold), and the Hessian with the pinned and
//! tied variables removed is positive definite (its Cholesky factorisation
//! without shift succeeds). Anything else is an error that says which test failed.

mod fire;
mod gd;
pub mod linalg;
mod newton;
pub(crate) mod pcg;

pub use fire::Fire;
pub use gd::GradientDescent;
pub use newton::Newton;

use crate::error::{Error, Result};
use crate::schema::Columns;
use linalg::{Hessian, Pattern, SymbolicCholesky};
use serde::{Deserialize, Serialize};

/// A smooth function to minimise.
pub trait Objective {
    /// Number of variables.
    fn dim(&self) -> usize;
    /// Value and gradient (written into `g`); the value is returned. It may carry
    /// any constant offset (the tissue's is relative to its flat state).
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> f64;
    /// The exact Hessian as contributions `put(row, col, value)`, summed where they
    /// repeat, every off-diagonal one listed as (r, c) and (c, r), in an order that
    /// depends only on the dimension (so one sparsity analysis serves every call).
    fn hessian_entries(&self, x: &[f64], put: &mut dyn FnMut(usize, usize, f64));
    /// The (row, column) of [`Objective::hessian_entries`] in its order (the same at
    /// every x); by default from the entries themselves.
    fn hessian_pattern(&self, x: &[f64], put: &mut dyn FnMut(usize, usize)) {
        self.hessian_entries(x, &mut |r, c, _| put(r, c));
    }
    /// The values of [`Objective::hessian_entries`] in its order, given to `block`
    /// in runs (a tissue: one local piece at a time, so no list of all of them is
    /// kept); by default in one run.
    fn hessian_blocks(&self, x: &[f64], block: &mut dyn FnMut(&[f64])) {
        let mut out = Vec::new();
        self.hessian_entries(x, &mut |_, _, v| out.push(v));
        block(&out);
    }
    /// Variables held fixed by Newton-type methods to remove exact zero modes.
    fn pinned(&self) -> Vec<usize> {
        Vec::new()
    }
    /// Pairs (slave, master): the slave moves with its master, which removes a
    /// near-zero mode (the buckle sliding along the chain) without changing the
    /// minimum when the minimum is symmetric about the pair.
    fn ties(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    /// The point a step p from x leads to: x + p, or a geometrically exact update
    /// that agrees with it to first order (finite rotations instead of linearised ones).
    fn retract(&self, x: &[f64], p: &[f64]) -> Vec<f64> {
        x.iter().zip(p).map(|(a, b)| a + b).collect()
    }
    /// Whether x is an admissible state (e.g. no inverted cell); steps to others are rejected.
    fn admissible(&self, _x: &[f64]) -> bool {
        true
    }
    /// Convergence measure: the largest per-vertex force of a gradient.
    fn max_force(&self, g: &[f64]) -> f64 {
        g.iter().fold(0.0, |m, v| m.max(v.abs()))
    }
    /// Round-off of the value at x: differences below it are not resolved.
    fn value_noise(&self, _x: &[f64]) -> f64 {
        0.0
    }
    /// Asks the minimiser to stop at the accepted point x, with the reason: the
    /// problem changes there (the tissue: an edge collapses, and the relaxation
    /// continues with its vertices merged). Checked once per iteration.
    fn interrupt(&self, _x: &[f64]) -> Option<String> {
        None
    }
    /// A sample of the round-off in the gradient at x: the gradient of the same
    /// point computed a second way (the tissue: translated along the chain, which
    /// leaves the energy unchanged) minus the first; None when there is none.
    fn gradient_noise(&self, _x: &[f64], _g: &[f64]) -> Option<Vec<f64>> {
        None
    }
    /// A dense part of the Hessian that [`Objective::hessian_blocks`] leaves out (a
    /// non-local term), as an operator. Newton then solves with preconditioned
    /// conjugate gradients, the sparse part's factorisation the preconditioner
    /// (without the dense part's diagonal: its mean would stiffen the soft long
    /// waves, where the dense part is weak, and CG would need thousands of steps).
    fn nonlocal(&self) -> Option<&dyn NonLocal> {
        None
    }
}

/// A dense Hessian term as an operator: out += A v.
pub trait NonLocal {
    /// Adds A v to `out` at the point x (all variables).
    fn apply(&self, x: &[f64], v: &[f64], out: &mut [f64]);

    /// A diagonal (all variables) standing in for the term in the sparse
    /// preconditioner, the `level`-th of a rising ladder (the preconditioner takes
    /// the first that makes the sparse part definite); None past the last.
    fn preconditioner_diagonal(&self, _level: usize) -> Option<Vec<f64>> {
        None
    }

    /// The number of sites n when this term is invariant under the shift of
    /// every variable by dim / n places and acts on one variable of each site
    /// (a stroma under a periodic chain of cells): conjugate gradients are then
    /// preconditioned by the sparse part factored together with auxiliary
    /// layers that hold this term at every wavelength ([`linalg::KernelLayers`]).
    /// None (the default): by the sparse part's factor with
    /// [`NonLocal::preconditioner_diagonal`].
    fn sites(&self) -> Option<usize> {
        None
    }
}

/// Stopping rule shared by all minimisers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Largest per-vertex force of a minimum.
    pub tol: f64,
    /// Largest component of the Newton step -H^-1 g of a minimum (a length).
    pub step_tol: f64,
    /// Give up (as a failure) after this many iterations.
    pub max_iter: usize,
}

/// Default force tolerance.
pub const DEFAULT_TOL: f64 = 1e-10;
/// Default step tolerance, in units of sqrt(A0): a millionth of a cell's size.
pub const DEFAULT_STEP_TOL: f64 = 1e-6;

impl Default for Settings {
    fn default() -> Self {
        Settings {
            tol: DEFAULT_TOL,
            step_tol: DEFAULT_STEP_TOL,
            max_iter: 10_000,
        }
    }
}

/// What one iteration looks like to an observer.
#[derive(Debug, Clone, Copy)]
pub struct Iterate<'a> {
    /// Iteration number, from 0.
    pub iteration: usize,
    /// Energy at the current point.
    pub energy: f64,
    /// Largest per-vertex force at the current point.
    pub max_force: f64,
    /// The current point.
    pub x: &'a [f64],
}

/// Sees every iteration of a minimiser.
pub trait Observer {
    /// Called once per iteration with the current point's energy and force.
    fn observe(&mut self, _it: &Iterate) {}
}

/// An observer that does nothing.
pub struct Silent;
impl Observer for Silent {}

/// The evidence that a point is a minimum.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Certificate {
    /// Largest per-vertex force.
    pub max_force: f64,
    /// Largest component of the Newton step -H^-1 g (infinite when H is not positive definite).
    pub newton_step: f64,
    /// Lowest eigenvalue of the Hessian with the pinned and tied variables removed
    /// (when not positive definite: minus the smallest shift that makes it so, a bound).
    pub min_eigenvalue: f64,
    /// The few lowest eigenvalues, ascending (empty when not positive definite).
    pub lowest_eigenvalues: Vec<f64>,
    /// Whether that Hessian is positive definite (a Cholesky factorisation without shift succeeded).
    pub positive_definite: bool,
    /// Round-off of the forces: largest component of a sample of the gradient's
    /// round-off ([`Objective::gradient_noise`]; 0 when the objective has none).
    pub noise_force: f64,
    /// Largest component of H^-1 applied to that sample: how far the round-off of
    /// the forces alone moves the minimum (along the softest modes most).
    pub noise_step: f64,
    /// Newton decrement g.H^-1 g / 2: the energy the Newton step would still gain.
    pub decrement: f64,
    /// All the tests passed: force, Newton step and noise step within their
    /// tolerances, Hessian positive definite; or all of them modulo a
    /// near-symmetry (`soft_mode`).
    pub certified: bool,
    /// The near-symmetry the state is certified modulo, where the force, the
    /// Newton or the noise step exceeds its tolerance along at most three soft
    /// modes only and the energy's change over that uncertainty is below its
    /// round-off.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub soft_mode: Option<SoftMode>,
    /// The Newton step -H^-1 g, all variables (empty when H is not positive definite).
    #[serde(skip)]
    pub step: Vec<f64>,
    /// H^-1 applied to the gradient's round-off sample, all variables (empty when none).
    #[serde(skip)]
    pub noise: Vec<f64>,
    /// The Newton step with its components along the soft modes taken out, all
    /// variables (empty unless soft modes were looked for): where moving along
    /// them changes the forces in the stiff modes (the geometric nonlinearity),
    /// this step polishes those without moving the state along the soft ones.
    #[serde(skip)]
    pub stiff_step: Vec<f64>,
}

impl SoftMode {
    /// The certificate's words for it.
    ///
    /// ```
    /// let m = epiflex::minimize::SoftMode {
    ///     stiffness: 3e-13, modes: 1, shape_uncertainty: 2e-5, energy_change: 1e-20,
    ///     energy_round_off: 1e-12,
    /// };
    /// assert!(m.describe().starts_with("modulo a near-symmetry: a soft mode"));
    /// ```
    pub fn describe(&self) -> String {
        let which = if self.modes == 1 {
            format!("a soft mode of stiffness {:.2e}", self.stiffness)
        } else {
            format!(
                "{} soft modes of stiffness up to {:.2e}",
                self.modes, self.stiffness
            )
        };
        format!(
            "modulo a near-symmetry: {which}, along which the shape is \
             uncertain by {:.1e} and the energy changes by {:.1e}, below its round-off {:.1e}",
            self.shape_uncertainty, self.energy_change, self.energy_round_off
        )
    }
}

impl Certificate {
    /// The certificate of a point whose Hessian is not positive definite, with a
    /// bound (or estimate) of its lowest eigenvalue.
    pub(crate) fn not_positive_definite(
        max_force: f64,
        min_eigenvalue: f64,
        noise_force: f64,
    ) -> Self {
        Certificate {
            max_force,
            newton_step: f64::INFINITY,
            min_eigenvalue,
            lowest_eigenvalues: Vec::new(),
            positive_definite: false,
            noise_force,
            noise_step: f64::INFINITY,
            decrement: f64::INFINITY,
            certified: false,
            soft_mode: None,
            step: Vec::new(),
            noise: Vec::new(),
            stiff_step: Vec::new(),
        }
    }

    /// Certifies a positive definite point modulo its softest modes (docs/model.md,
    /// "Certified minimum"): where the force (`gradient`), the Newton and the
    /// noise steps (`step`, `noise`; all reduced variables) are within tol and
    /// step_tol once their components along the first j unit modes of `pairs`
    /// (reduced, ascending, positive eigenvalues) are taken out, and the energy's
    /// change over the uncertainty along them, the sum of |g_i| d_i +
    /// lambda_i d_i^2 / 2 (d_i = |a_i| + 3 |b_i|; g_i, a_i, b_i the components of
    /// the gradient and the two steps), is below the energy's round-off
    /// `energy_noise`; `force` is the objective's largest force of a gradient of
    /// all variables. The fewest such modes are taken.
    pub(crate) fn modulo_soft_modes(
        &mut self,
        p: &linalg::Pattern,
        (gradient, step, noise): (&[f64], &[f64], &[f64]),
        pairs: &[(f64, Vec<f64>)],
        (force, energy_noise): (MaxForce, f64),
        s: &Settings,
    ) {
        if self.certified || !self.positive_definite {
            return;
        }
        let largest = |w: &[f64]| p.expand(w).iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut force_rest = gradient.to_vec();
        let mut step_rest = step.to_vec();
        let mut noise_rest = noise.to_vec();
        let (mut energy_change, mut shape_uncertainty) = (0.0, 0.0);
        for (j, (lambda, v)) in pairs.iter().enumerate() {
            if *lambda <= 0.0 || !lambda.is_finite() {
                return;
            }
            // the components along v, taken out of the rests
            let along = |w: &mut Vec<f64>| -> f64 {
                if w.is_empty() {
                    return 0.0;
                }
                let a = crate::numeric::dot(w, v);
                w.iter_mut().zip(v).for_each(|(x, y)| *x -= a * y);
                a
            };
            let (a, b) = (along(&mut step_rest), along(&mut noise_rest));
            let slope = along(&mut force_rest);
            let delta = a.abs() + 3.0 * b.abs();
            energy_change += slope.abs() * delta + 0.5 * lambda * delta * delta;
            shape_uncertainty += delta * largest(v);
            // (a NaN change is no near-symmetry)
            if energy_change.is_nan() || energy_change > energy_noise {
                return;
            }
            self.stiff_step = p.expand(&step_rest);
            let rest = |w: &[f64]| if w.is_empty() { 0.0 } else { largest(w) };
            if force(&p.expand(&force_rest)) <= s.tol
                && rest(&step_rest) <= s.step_tol
                && rest(&noise_rest) <= s.step_tol
            {
                self.soft_mode = Some(SoftMode {
                    stiffness: *lambda,
                    modes: j + 1,
                    shape_uncertainty,
                    energy_change,
                    energy_round_off: energy_noise,
                });
                self.certified = true;
                return;
            }
        }
    }
}

/// A near-symmetry of a certified state (docs/model.md, "Certified minimum"): a
/// mode so soft that double precision cannot place the state along it, whose
/// energy over that uncertainty changes by less than the energy's round-off
/// (a pattern sliding along a long tissue, a ring's pattern turning).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct SoftMode {
    /// Its stiffness: the lowest eigenvalue of the Hessian, pinned and tied (of
    /// several soft modes, the stiffest's).
    pub stiffness: f64,
    /// How many soft modes the state is certified modulo (usually one).
    pub modes: usize,
    /// The largest vertex displacement over the state's uncertainty along it
    /// (its Newton step's component plus three times its round-off step's; summed
    /// over the modes).
    pub shape_uncertainty: f64,
    /// The energy's change over that uncertainty, the sum over the modes of
    /// |g_i| d_i + lambda_i d_i^2 / 2 (g_i the force along mode i, d_i its
    /// uncertainty).
    pub energy_change: f64,
    /// The energy's round-off at the state, which that change is below.
    pub energy_round_off: f64,
}

impl Certificate {
    /// Why a point is not a certified minimum, in words; None when it is.
    pub fn failure(&self, s: &Settings) -> Option<String> {
        if self.certified && self.soft_mode.is_some() {
            return None;
        }
        if !self.positive_definite {
            return Some(format!(
                "the Hessian is not positive definite (lowest eigenvalue <= {:.3e}): a saddle, not a minimum",
                self.min_eigenvalue
            ));
        }
        if self.noise_step > s.step_tol {
            return Some(format!(
                "double precision cannot resolve the soft mode: the round-off of the forces \
                 ({:.1e}) alone moves the state by {:.2e} > step tol {:.1e} (lowest eigenvalue {:.3e})",
                self.noise_force, self.noise_step, s.step_tol, self.min_eigenvalue
            ));
        }
        if self.max_force > s.tol {
            if self.max_force <= 4.0 * self.noise_force {
                return Some(format!(
                    "max force {:.3e} > tol {:.1e}, within the round-off of the forces ({:.1e}): \
                     tol is below what double precision resolves here",
                    self.max_force, s.tol, self.noise_force
                ));
            }
            return Some(format!(
                "max force {:.3e} > tol {:.1e}",
                self.max_force, s.tol
            ));
        }
        if self.newton_step > s.step_tol {
            return Some(format!(
                "the Newton step {:.3e} > step tol {:.1e}: still that far from the minimum along a soft mode \
                 (lowest eigenvalue {:.3e})",
                self.newton_step, s.step_tol, self.min_eigenvalue
            ));
        }
        None
    }

    /// Whether the point is as close to a minimum as double precision can tell: the
    /// Hessian is positive definite and what fails is below the round-off (the
    /// gradient's noise moves the state by more than the step tolerance, or the
    /// force cannot go below tol). Such a point is the best there is, not a result.
    pub fn round_off_limited(&self, s: &Settings) -> bool {
        self.positive_definite
            && !self.certified
            && (self.noise_step > s.step_tol
                || (self.max_force > s.tol && self.max_force <= 4.0 * self.noise_force))
    }
}

/// A minimisation's end: a certified minimum, or (`certificate.certified` false)
/// a point where double precision can go no further
/// ([`Certificate::round_off_limited`]); every other failure is an error.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Minimiser.
    pub x: Vec<f64>,
    /// Value at the minimiser.
    pub energy: f64,
    /// Largest per-vertex force there (below tol).
    pub max_force: f64,
    /// Iterations used.
    pub iterations: usize,
    /// The evidence.
    pub certificate: Certificate,
}

/// Where an objective's Hessian lives: its sparsity pattern (with the pinned
/// and tied variables) and the symbolic factorisation of it, found once and
/// reused at every point (no values are kept: [`HessianLayout::matrix`]
/// assembles them at a point).
pub struct HessianLayout {
    pattern: Pattern,
    chol: SymbolicCholesky,
}

impl HessianLayout {
    /// The pattern of f's Hessian at x, with f's pinned and tied variables.
    pub fn new(f: &dyn Objective, x: &[f64]) -> Result<Self> {
        let pattern = Pattern::from_structure(
            f.dim(),
            &|put: &mut dyn FnMut(usize, usize)| f.hessian_pattern(x, put),
            &f.pinned(),
            &f.ties(),
        );
        let chol = SymbolicCholesky::new(&pattern).ok_or_else(|| {
            Error::Singular("the symbolic SymbolicCholesky factorisation failed".into())
        })?;
        Ok(HessianLayout { pattern, chol })
    }

    /// The pattern.
    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    /// The symbolic factorisation of the pattern.
    pub fn cholesky(&self) -> &SymbolicCholesky {
        &self.chol
    }

    /// The reduced Hessian at x.
    pub fn matrix(&self, f: &dyn Objective, x: &[f64]) -> Hessian {
        self.chol.assemble(|block| f.hessian_blocks(x, block))
    }
}

/// The certificate of x with gradient g (docs/model.md, "Certified minimum").
pub fn certify(
    f: &dyn Objective,
    x: &[f64],
    g: &[f64],
    cache: &HessianLayout,
    s: &Settings,
) -> Certificate {
    let p = cache.pattern();
    let h = cache.matrix(f, x);
    let max_force = f.max_force(g);
    let noise = f.gradient_noise(x, g);
    let noise_force = noise.as_ref().map_or(0.0, |d| f.max_force(d));
    match h.factor(0.0) {
        Some(fac) => {
            let gr = p.reduce(g);
            let mut step_r: Vec<f64> = gr.iter().map(|v| -v).collect();
            fac.solve(&mut step_r);
            let decrement = -0.5 * crate::numeric::dot(&gr, &step_r);
            let step = p.expand(&step_r);
            let newton_step = step.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let noise_r = match noise {
                Some(d) => {
                    let mut w = p.reduce(&d);
                    fac.solve(&mut w);
                    w
                }
                None => Vec::new(),
            };
            let noise = if noise_r.is_empty() {
                Vec::new()
            } else {
                p.expand(&noise_r)
            };
            let noise_step = noise.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let lowest = linalg::lowest_eigenvalues(p, &fac, 3);
            let min_eigenvalue = lowest.first().copied().unwrap_or(f64::INFINITY);
            let certified =
                max_force <= s.tol && newton_step <= s.step_tol && noise_step <= s.step_tol;
            let mut c = Certificate {
                max_force,
                newton_step,
                min_eigenvalue,
                lowest_eigenvalues: lowest,
                positive_definite: true,
                noise_force,
                noise_step,
                decrement,
                certified,
                soft_mode: None,
                step,
                noise,
                stiff_step: Vec::new(),
            };
            if !certified {
                let pairs = factored_pairs(p, &h, &fac, 3, 0.0);
                c.modulo_soft_modes(
                    p,
                    (&gr, &step_r, &noise_r),
                    &pairs,
                    (&|g| f.max_force(g), f.value_noise(x)),
                    s,
                );
            }
            c
        }
        None => {
            // how far from positive definite: the smallest shift (by decades) that factors
            let scale = h.gershgorin();
            let mut shift = 1e-14 * scale;
            while shift < scale && h.factor(shift).is_none() {
                shift *= 10.0;
            }
            Certificate::not_positive_definite(max_force, -shift, noise_force)
        }
    }
}

/// A minimisation method.
pub trait Minimizer {
    /// Short name ("newton", "fire", "gd").
    fn name(&self) -> &'static str;
    /// Minimise from `x0`; non-convergence and non-finite values are errors.
    fn minimize(
        &self,
        f: &dyn Objective,
        x0: Vec<f64>,
        s: &Settings,
        obs: &mut dyn Observer,
    ) -> Result<Outcome>;
}

/// The available methods, as the CLI names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, Columns)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Trust-region Newton with the exact Hessian.
    #[default]
    Newton,
    /// FIRE (Bitzek et al. 2006).
    Fire,
    /// Plain overdamped gradient descent, the paper's reference.
    Gd,
}

impl Method {
    /// The minimiser with its default settings.
    pub fn minimizer(&self) -> Box<dyn Minimizer> {
        match self {
            Method::Newton => Box::new(Newton::default()),
            Method::Fire => Box::new(Fire::default()),
            Method::Gd => Box::new(GradientDescent::default()),
        }
    }

    /// "newton", "fire" or "gd".
    pub fn as_str(&self) -> &'static str {
        match self {
            Method::Newton => "newton",
            Method::Fire => "fire",
            Method::Gd => "gd",
        }
    }

    /// A default iteration budget suited to the method's convergence rate.
    pub fn default_max_iter(&self) -> usize {
        match self {
            Method::Newton => 200,
            Method::Fire => 2_000_000,
            Method::Gd => 20_000_000,
        }
    }
}

/// A minimiser's current point: iteration, variables, value, gradient.
pub(crate) struct Point<'a> {
    pub it: usize,
    pub x: &'a [f64],
    pub e: f64,
    pub g: &'a [f64],
}

impl<'a> Point<'a> {
    pub fn at(it: usize, x: &'a [f64], e: f64, g: &'a [f64]) -> Self {
        Self { it, x, e, g }
    }
}

/// The shared per-iteration bookkeeping: finiteness, observer, budget, the
/// objective's interruption. Returns the max force.
pub(crate) fn checkpoint(
    name: &'static str,
    f: &dyn Objective,
    s: &Settings,
    obs: &mut dyn Observer,
    at: Point,
) -> Result<f64> {
    let Point { it, x, e, g } = at;
    if !e.is_finite() || g.iter().any(|v| !v.is_finite()) {
        return Err(Error::NonFinite {
            what: if e.is_finite() { "force" } else { "energy" },
            context: format!("{name}, iteration {it}"),
        });
    }
    crate::cancel::check()?;
    let mf = f.max_force(g);
    obs.observe(&Iterate {
        iteration: it,
        energy: e,
        max_force: mf,
        x,
    });
    if let Some(reason) = f.interrupt(x) {
        return Err(Error::Interrupted {
            method: name,
            iterations: it,
            reason,
        });
    }
    if it >= s.max_iter {
        return Err(Error::NotConverged {
            method: name,
            iterations: it,
            max_force: mf,
            tol: s.tol,
            energy: e,
        });
    }
    Ok(mf)
}

/// The certificate of x with gradient g, the non-local Hessian's where the
/// objective has one.
pub(crate) fn certificate_of(
    f: &dyn Objective,
    x: &[f64],
    g: &[f64],
    s: &Settings,
) -> Result<Certificate> {
    let cache = HessianLayout::new(f, x)?;
    match f.nonlocal() {
        Some(nl) => pcg::certify(f, nl, x, g, &cache, s),
        None => Ok(certify(f, x, g, &cache, s)),
    }
}

/// The k lowest eigenpairs of the Hessian of `f` at x (ascending; unit vectors in
/// the reduced variables), by block inverse iteration on H + shift I, with the
/// shift taken back out of the values: None where H + shift I is not positive
/// definite (H has an eigenvalue below -shift). A small shift lets a caller see
/// past a zero mode whose sign is round-off (a pattern's slide).
pub fn lowest_modes(
    f: &dyn Objective,
    x: &[f64],
    k: usize,
    shift: f64,
) -> Result<Option<linalg::Pairs>> {
    let cache = HessianLayout::new(f, x)?;
    if let Some(nl) = f.nonlocal() {
        return pcg::lowest_modes(f, nl, x, &cache, k, shift);
    }
    let p = cache.pattern();
    let h = cache.matrix(f, x);
    Ok(h.factor(shift)
        .map(|fac| factored_pairs(p, &h, &fac, k, shift)))
}

/// The k lowest eigenpairs of the sparse Hessian `h`, given the factorisation
/// `fac` of h + shift I (the shift taken back out of the values), by block
/// inverse iteration to the products' round-off (1e-14 of the Gershgorin bound).
fn factored_pairs(
    p: &Pattern,
    h: &Hessian,
    fac: &linalg::Factor,
    k: usize,
    shift: f64,
) -> linalg::Pairs {
    let mut solve = |v: &[f64]| {
        let mut w = v.to_vec();
        fac.solve(&mut w);
        Some(w)
    };
    let mut apply = |v: &[f64]| {
        let mut w = h.matvec(v);
        w.iter_mut().zip(v).for_each(|(a, b)| *a += shift * b);
        w
    };
    // (a factor's solve never fails)
    linalg::lowest_pairs(
        p.free(),
        (k, 1),
        (50, 1e-14 * h.gershgorin()),
        &[],
        &mut solve,
        &mut apply,
    )
    .unwrap_or_default()
    .into_iter()
    .map(|(l, v)| (l - shift, v))
    .collect()
}

/// For the first-order methods: at a point whose force is below tol, one Hessian
/// decides. A certified point is the outcome; otherwise the error says why.
pub(crate) fn finish_first_order(
    name: &'static str,
    f: &dyn Objective,
    x: Vec<f64>,
    e: f64,
    g: &[f64],
    it: usize,
    s: &Settings,
) -> Result<Outcome> {
    let c = certificate_of(f, &x, g, s)?;
    conclude(name, x, e, it, c, s)
}

/// Where a point's certificate fails only because the forces in its stiff modes
/// exceed tol (moving along its soft modes stirs them), the point one step
/// [`Certificate::stiff_step`] away, with its energy and gradient, if that lowers
/// the force without raising the energy beyond its round-off.
pub(crate) fn polish(
    f: &dyn Objective,
    p: &Pattern,
    x: &[f64],
    (e, g): (f64, &[f64]),
    c: &Certificate,
) -> Option<(Vec<f64>, f64, Vec<f64>)> {
    if c.certified || c.stiff_step.is_empty() || !c.positive_definite {
        return None;
    }
    let mut t = f.retract(x, &c.stiff_step);
    p.enforce(x, &mut t);
    let mut gt = vec![0.0; t.len()];
    let et = f.gradient(&t, &mut gt);
    (et.is_finite()
        && f.admissible(&t)
        && et <= e + f.value_noise(x)
        && f.max_force(&gt) < f.max_force(g))
    .then_some((t, et, gt))
}

/// The largest force of a gradient of all variables.
pub(crate) type MaxForce<'a> = &'a dyn Fn(&[f64]) -> f64;

/// The certificate of a point x with gradient g.
pub(crate) type CertifyAt<'a> = &'a mut dyn FnMut(&[f64], &[f64]) -> Result<Certificate>;

/// The certificate of x (energy e, gradient g) by `certify`, after up to three
/// [`polish`] steps where they help: the point, energy, gradient and certificate.
pub(crate) fn certify_polished(
    f: &dyn Objective,
    p: &Pattern,
    (mut x, mut e, mut g): (Vec<f64>, f64, Vec<f64>),
    certify: CertifyAt,
) -> Result<(Vec<f64>, f64, Vec<f64>, Certificate)> {
    let mut c = certify(&x, &g)?;
    for _ in 0..3 {
        let Some((t, et, gt)) = polish(f, p, &x, (e, &g), &c) else {
            break;
        };
        (x, e, g) = (t, et, gt);
        c = certify(&x, &g)?;
    }
    Ok((x, e, g, c))
}

/// The end of a minimisation at x: the outcome when x is certified or as good as
/// double precision allows (the caller reports which), else the error saying why not.
pub(crate) fn conclude(
    name: &'static str,
    x: Vec<f64>,
    e: f64,
    it: usize,
    c: Certificate,
    s: &Settings,
) -> Result<Outcome> {
    match c.failure(s) {
        Some(reason) if !c.round_off_limited(s) => Err(not_certified(name, it, &c, reason)),
        _ => Ok(Outcome {
            x,
            energy: e,
            max_force: c.max_force,
            iterations: it,
            certificate: c,
        }),
    }
}

/// The error of an uncertified exit.
pub(crate) fn not_certified(
    name: &'static str,
    it: usize,
    c: &Certificate,
    reason: String,
) -> Error {
    Error::NotCertified {
        method: name,
        iterations: it,
        max_force: c.max_force,
        newton_step: c.newton_step,
        min_eigenvalue: c.min_eigenvalue,
        reason,
    }
}

/// The ratio of actual to predicted decrease that a trust region judges a trial
/// x -> t by (energies e, et; gradients g, gt; model decrease `pred`). Where both
/// decreases are below the energy's round-off `noise`, the actual one is the
/// trapezoid -(g + gt).(t - x)/2 of the gradients, which are resolved there: exact
/// for a quadratic, so a step down a direction of negative curvature too small to
/// show in the energy (a pattern's slide off the crest of a lattice barrier) is
/// still taken for what it is.
pub(crate) fn decrease_ratio(
    (e, et): (f64, f64),
    (g, gt): (&[f64], &[f64]),
    (x, t): (&[f64], &[f64]),
    pred: f64,
    noise: f64,
) -> f64 {
    if pred.abs() <= noise && (e - et).abs() <= 4.0 * noise {
        let trapezoid: f64 = g
            .iter()
            .zip(gt)
            .zip(x.iter().zip(t))
            .map(|((a, b), (xa, ta))| -0.5 * (a + b) * (ta - xa))
            .sum();
        if pred > 0.0 { trapezoid / pred } else { -1.0 }
    } else {
        (e - et) / pred.max(1e-300)
    }
}

/// Gershgorin bound on the largest Hessian eigenvalue: sets stable explicit step sizes.
pub(crate) fn stiffness_bound(f: &dyn Objective, x: &[f64]) -> f64 {
    let mut rows = vec![0.0f64; f.dim()];
    f.hessian_entries(x, &mut |r, _, v| rows[r] += v.abs());
    rows.into_iter().fold(0.0, f64::max).max(1e-12)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An anisotropic quadratic bowl with a quartic term: a minimiser smoke test.
    struct Bowl;
    impl Objective for Bowl {
        fn dim(&self) -> usize {
            2
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) -> f64 {
            g[0] = 2.0 * (x[0] - 1.0) + 4.0 * (x[0] - 1.0).powi(3);
            g[1] = 20.0 * (x[1] + 0.5);
            (x[0] - 1.0).powi(2) + (x[0] - 1.0).powi(4) + 10.0 * (x[1] + 0.5).powi(2)
        }
        fn hessian_entries(&self, x: &[f64], put: &mut dyn FnMut(usize, usize, f64)) {
            put(0, 0, 2.0 + 12.0 * (x[0] - 1.0).powi(2));
            put(1, 1, 20.0);
        }
    }

    #[test]
    fn every_method_finds_the_bowl_minimum() {
        for m in [Method::Newton, Method::Fire, Method::Gd] {
            let s = Settings {
                tol: 1e-10,
                step_tol: 1e-9,
                max_iter: m.default_max_iter(),
            };
            let out = m
                .minimizer()
                .minimize(&Bowl, vec![3.0, 2.0], &s, &mut Silent)
                .unwrap();
            assert!(
                (out.x[0] - 1.0).abs() < 1e-9 && (out.x[1] + 0.5).abs() < 1e-9,
                "{m:?}"
            );
            assert!(out.max_force < 1e-10);
        }
    }

    #[test]
    fn running_out_of_iterations_is_an_error() {
        let s = Settings {
            tol: 1e-14,
            step_tol: 1e-12,
            max_iter: 3,
        };
        let err = Method::Gd
            .minimizer()
            .minimize(&Bowl, vec![3.0, 2.0], &s, &mut Silent);
        assert!(matches!(
            err,
            Err(Error::NotConverged { iterations: 3, .. })
        ));
    }
}
