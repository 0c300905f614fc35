//! Energy minimisers behind one small trait, in the spirit of argmin's
//! CostFunction / Gradient split: an [`Objective`] knows its cost, gradient and
//! Hessian; a [`Minimizer`] knows only how to walk downhill; an [`Observer`]
//! sees every iteration (progress bars, logs) without living in the solver loop.
//!
//! One stopping rule for all: the largest per-vertex force below `tol`.

mod fire;
mod gd;
mod newton;

pub use fire::Fire;
pub use gd::GradientDescent;
pub use newton::Newton;

use crate::error::{Error, Result};
use nalgebra_sparse::CscMatrix;
use serde::{Deserialize, Serialize};

/// A smooth function to minimise.
pub trait Objective {
    /// Number of variables.
    fn dim(&self) -> usize;
    /// Value and gradient (written into `g`); the value is returned.
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> f64;
    /// Exact Hessian, sparse.
    fn hessian(&self, x: &[f64]) -> CscMatrix<f64>;
    /// Variables pinned by Newton-type methods to remove exact zero modes.
    fn pinned(&self) -> Vec<usize> {
        Vec::new()
    }
    /// Whether x is an admissible state (e.g. no inverted cell); line searches reject others.
    fn admissible(&self, _x: &[f64]) -> bool {
        true
    }
    /// Convergence measure: the largest per-vertex force of a gradient.
    fn max_force(&self, g: &[f64]) -> f64 {
        g.iter().fold(0.0, |m, v| m.max(v.abs()))
    }
}

/// Stopping rule shared by all minimisers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Stop when the largest per-vertex force is below this.
    pub tol: f64,
    /// Give up (as a failure) after this many iterations.
    pub max_iter: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            tol: 1e-10,
            max_iter: 10_000,
        }
    }
}

/// What one iteration looks like to an observer.
#[derive(Debug, Clone, Copy)]
pub struct Iterate {
    /// Iteration number, from 0.
    pub iteration: usize,
    /// Energy at the current point.
    pub energy: f64,
    /// Largest per-vertex force at the current point.
    pub max_force: f64,
}

/// Sees every iteration of a minimiser.
pub trait Observer {
    /// Called once per iteration with the current point's energy and force.
    fn observe(&mut self, _it: &Iterate) {}
}

/// An observer that does nothing.
pub struct Silent;
impl Observer for Silent {}

/// A converged minimisation.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Minimiser.
    pub x: Vec<f64>,
    /// Energy at the minimiser.
    pub energy: f64,
    /// Largest per-vertex force there (below tol).
    pub max_force: f64,
    /// Iterations used.
    pub iterations: usize,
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Newton with exact Hessian, Levenberg shift and backtracking line search.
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
            Method::Newton => 500,
            Method::Fire => 2_000_000,
            Method::Gd => 20_000_000,
        }
    }
}

/// What a minimiser should do after looking at the current point.
pub(crate) enum Check {
    /// The force criterion is met (the max force is carried).
    Converged(f64),
    /// Keep iterating (the max force is carried).
    Continue(f64),
}

/// The shared per-iteration bookkeeping: finiteness, observer, stopping rule, budget.
pub(crate) fn checkpoint(
    name: &'static str,
    f: &dyn Objective,
    s: &Settings,
    obs: &mut dyn Observer,
    it: usize,
    e: f64,
    g: &[f64],
) -> Result<Check> {
    if !e.is_finite() || g.iter().any(|v| !v.is_finite()) {
        return Err(Error::NonFinite {
            what: if e.is_finite() { "force" } else { "energy" },
            context: format!("{name}, iteration {it}"),
        });
    }
    let mf = f.max_force(g);
    obs.observe(&Iterate {
        iteration: it,
        energy: e,
        max_force: mf,
    });
    if mf < s.tol {
        return Ok(Check::Converged(mf));
    }
    if it == s.max_iter {
        return Err(Error::NotConverged {
            method: name,
            iterations: it,
            max_force: mf,
            tol: s.tol,
            energy: e,
        });
    }
    Ok(Check::Continue(mf))
}

/// Gershgorin bound on the largest Hessian eigenvalue: sets stable explicit step sizes.
pub(crate) fn stiffness_bound(h: &CscMatrix<f64>) -> f64 {
    let mut rows = vec![0.0f64; h.nrows()];
    for (r, _, v) in h.triplet_iter() {
        rows[r] += v.abs();
    }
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
        fn hessian(&self, x: &[f64]) -> CscMatrix<f64> {
            let mut coo = nalgebra_sparse::CooMatrix::new(2, 2);
            coo.push(0, 0, 2.0 + 12.0 * (x[0] - 1.0).powi(2));
            coo.push(1, 1, 20.0);
            CscMatrix::from(&coo)
        }
    }

    #[test]
    fn every_method_finds_the_bowl_minimum() {
        for m in [Method::Newton, Method::Fire, Method::Gd] {
            let s = Settings {
                tol: 1e-10,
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
