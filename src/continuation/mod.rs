//! Relaxations that need more than one solve, above the stability analysis they
//! start from: the relaxation of a start far from its minimum by continuation
//! in strain from the fundamental mode's threshold ([`Relaxer`], [`relax`],
//! strain.rs), and the paper's protocol for the threshold itself, by nonlinear
//! relaxations ([`threshold_by_relaxation`], protocol.rs). The one-box solve is
//! [`crate::relax`]; the exact threshold [`crate::stability`].

mod protocol;
mod strain;
#[cfg(test)]
mod tests;

pub use protocol::threshold_by_relaxation;
pub(crate) use strain::moved_to;
pub use strain::predict;

use crate::energy::Model;
use crate::error::{Error, Result};
use crate::minimize::{Method, Observer, Settings, Silent};
use crate::params::Params;
use crate::relax::{Relaxed, START_AMPLITUDE, solve, strain_of, summarize};
use crate::tissue::Tissue;
use std::cell::OnceCell;
use std::f64::consts::PI;

/// Relaxations of one model's tissues to certified minima: Newton straight for
/// the minimum where the start lies in its basin, else by continuation in strain
/// from the fundamental mode's threshold, which it computes at most once (it
/// does not depend on the strain or the start).
///
/// ```
/// use epiflex::{Model, Params, Tissue, continuation::Relaxer};
/// use epiflex::minimize::{Method, Settings, Silent};
/// let p = Params::new(12).with_strain(0.3); // nine times eps_c = 0.034 of N = 12
/// let model = Model::new(&p).unwrap();
/// let relaxer = Relaxer::new(&model);
/// let start = Tissue::flat(&p).unwrap().with_mode(0.05);
/// let r = relaxer.relax(&start, Method::Newton, &Settings::default(), &mut Silent).unwrap();
/// assert!(r.continuation.len() > 1 && r.continuation.last() == Some(&0.3));
/// ```
pub struct Relaxer<'a> {
    model: &'a Model,
    threshold: OnceCell<f64>,
}

impl<'a> Relaxer<'a> {
    /// The relaxations of `model`.
    pub fn new(model: &'a Model) -> Self {
        Relaxer {
            model,
            threshold: OnceCell::new(),
        }
    }

    /// Critical strain of the box's fundamental mode (0 where it has none).
    fn threshold(&self) -> f64 {
        *self.threshold.get_or_init(|| {
            crate::stability::threshold(&self.model.params().with_strain(0.0), 1, None)
                .map(|t| t.eps_c)
                .unwrap_or(0.0)
        })
    }

    /// Relaxes `start` at its box to a certified minimum with `method`.
    ///
    /// Newton goes straight for the minimum; where it cannot (the start is far
    /// from the minimum's basin: large compression), the relaxation continues in
    /// strain, a sequence of certified Newton solves from below the target up to
    /// it, each started from the previous minimum moved along the branch's
    /// tangent (strain.rs). The strains taken are reported
    /// ([`Relaxed::continuation`]).
    pub fn relax(
        &self,
        start: &Tissue,
        method: Method,
        settings: &Settings,
        obs: &mut dyn Observer,
    ) -> Result<Relaxed> {
        let model = self.model;
        model.check_state(start).map_err(|e| match e {
            Error::InvalidState { message, .. } => {
                Error::state(format!("the starting state is not valid: {message}"))
            }
            other => other,
        })?;
        let target = strain_of(model, start);
        let cg = crate::minimize::pcg::cg_iterations();
        // far past the threshold from a small start: the minimum lies outside
        // Newton's basin (the buckle must grow from the start's amplitude to about
        // (L/pi) sqrt(eps - eps_c), the inextensible estimate); go there by
        // continuation. The exact threshold (a Bloch root, ~0.2 ms) only where the
        // theory's estimate leaves the question open.
        let estimate = crate::theory::eps_c_estimate(model.params(), 1);
        let eps_c = (target > 2.0 * estimate.abs()).then(|| self.threshold());
        let far = eps_c.is_some_and(|e| {
            e > 0.0
                && target > 4.0 * e
                && start.mode_shape().amplitude < 0.5 * start.box_length / PI * (target - e).sqrt()
        });
        let direct =
            (method != Method::Newton || !far).then(|| solve(model, start, method, settings, obs));
        let (sol, strains) = match direct {
            Some(Ok(sol)) => (sol, vec![target]),
            Some(Err(e)) if method != Method::Newton || !strain::recoverable(&e) => {
                return Err(e);
            }
            tried => {
                let eps_c = eps_c.unwrap_or_else(|| self.threshold());
                strain::continue_to(model, start, target, eps_c, settings, obs).map_err(
                    |e| match (e, tried) {
                        (
                            Error::ContinuationStopped {
                                strain,
                                after,
                                cause,
                                ..
                            },
                            Some(Err(d)),
                        ) => Error::ContinuationStopped {
                            strain,
                            after,
                            cause,
                            direct: Some(d.to_string()),
                        },
                        (e, _) => e,
                    },
                )?
            }
        };
        Ok(summarize(model, sol, method, (target, strains), cg))
    }
}

/// Relaxes `start` at its box to a certified minimum with `method`, continuing
/// in strain where the start is too far from the minimum
/// ([`Relaxer::relax`] of a new [`Relaxer`]).
///
/// ```
/// use epiflex::{Model, Params, Tissue, continuation::relax, minimize::{Method, Settings, Silent}};
/// let p = Params { strain: 0.05, ..Params::new(12) }; // eps_c = 0.034 for N = 12
/// let model = Model::new(&p).unwrap();
/// let start = Tissue::flat(&p).unwrap().with_mode(0.05);
/// let r = relax(&model, &start, Method::Newton, &Settings::default(), &mut Silent).unwrap();
/// assert!(r.energy < r.flat_energy); // buckled: above the threshold of N = 12
/// ```
pub fn relax(
    model: &Model,
    start: &Tissue,
    method: Method,
    settings: &Settings,
    obs: &mut dyn Observer,
) -> Result<Relaxed> {
    Relaxer::new(model).relax(start, method, settings, obs)
}

/// Newton from the usual start (the flat state of `params` with the fundamental
/// mode at [`START_AMPLITUDE`]), with continuation far past the threshold.
///
/// ```
/// use epiflex::{Params, continuation::relax_from_flat, minimize::Settings};
/// let r = relax_from_flat(&Params::new(12).with_strain(0.05), &Settings::default()).unwrap();
/// assert!(r.amplitude > 0.1 && r.max_force <= 1e-10);
/// ```
pub fn relax_from_flat(params: &Params, settings: &Settings) -> Result<Relaxed> {
    let model = Model::new(params)?;
    let start = Tissue::flat(params)?.with_mode(START_AMPLITUDE);
    relax(&model, &start, Method::Newton, settings, &mut Silent)
}
