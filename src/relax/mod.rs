//! Relaxation of a tissue: the vertex model as an [`Objective`] for the
//! minimisers, and the summary a physicist wants from a relaxed shape.

use crate::energy::{Frame, Model, max_force};
use crate::error::{Error, Result};
use crate::minimize::{Method, Objective, Observer, Settings};
use crate::tissue::{Phase, Tissue};
use nalgebra_sparse::CscMatrix;
use serde::Serialize;

/// The energy of a tissue in a fixed box as a function of its displacements
/// from the lattice k Lx/N ([`Frame::lattice`]): small numbers whose round-off
/// does not grow with the box, so forces converge to 1e-10 at any N.
pub struct TissueObjective<'a> {
    model: &'a Model,
    box_length: f64,
    frame: Frame<f64>,
    n: usize,
}

impl<'a> TissueObjective<'a> {
    /// The objective for tissues of `model` in a box of length `box_length`.
    pub fn new(model: &'a Model, box_length: f64) -> Self {
        let n = model.params.n_cells;
        TissueObjective {
            model,
            box_length,
            frame: Frame::lattice(box_length, n),
            n,
        }
    }

    /// The objective's variables for a tissue (displacements from the lattice).
    pub fn variables(&self, t: &Tissue) -> Vec<f64> {
        Frame::to_lattice(self.box_length, &t.dofs)
    }

    /// The tissue of the objective's variables.
    pub fn tissue(&self, u: &[f64]) -> Tissue {
        Tissue {
            dofs: Frame::from_lattice(self.box_length, u),
            box_length: self.box_length,
        }
    }
}

impl Objective for TissueObjective<'_> {
    fn dim(&self) -> usize {
        4 * self.n
    }
    fn gradient(&self, u: &[f64], g: &mut [f64]) -> f64 {
        self.model.energy_gradient_in(u, self.frame, g)
    }
    fn hessian(&self, u: &[f64]) -> CscMatrix<f64> {
        self.model.hessian_sparse_in(u, self.frame)
    }
    /// x of b_0 always (x translation); y of b_0 too when K = 0 (y translation).
    fn pinned(&self) -> Vec<usize> {
        if self.model.coef.k_bar == 0.0 {
            vec![0, 1]
        } else {
            vec![0]
        }
    }
    fn admissible(&self, x: &[f64]) -> bool {
        self.tissue(x).inverted_cell().is_none()
    }
    fn max_force(&self, g: &[f64]) -> f64 {
        max_force(g)
    }
}

/// A converged relaxation and the observables of its shape.
#[derive(Debug, Clone, Serialize)]
pub struct Relaxed {
    /// The relaxed tissue.
    #[serde(skip)]
    pub tissue: Tissue,
    /// Its energy.
    pub energy: f64,
    /// Energy of the flat state in the same box.
    pub flat_energy: f64,
    /// Buckling amplitude |Y|.
    pub amplitude: f64,
    /// Thickness modulation tau = Lambda / Y (null when flat).
    pub tau: Option<f64>,
    /// sign(tau): "in", "anti" or "none".
    pub phase: Phase,
    /// Largest per-vertex force (below tol).
    pub max_force: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Always true: a relaxation that did not converge is an error.
    pub converged: bool,
    /// Method used.
    pub method: Method,
    /// In-plane load mu = -dE/dLx of the relaxed state.
    pub load: f64,
    /// Strain of the box.
    pub strain: f64,
}

/// Relaxes `start` at fixed box length with `method`.
///
/// ```
/// use epiflex::{Model, Params, Tissue, relax::relax, minimize::{Method, Settings, Silent}};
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
    model.check_state(start).map_err(|e| match e {
        Error::InvalidState { message, .. } => {
            Error::state(format!("the starting state is not valid: {message}"))
        }
        other => other,
    })?;
    let f = TissueObjective::new(model, start.box_length);
    let m = method.minimizer();
    let out = m.minimize(&f, f.variables(start), settings, obs)?;
    let tissue = f.tissue(&out.x);
    if let Some((cell, area)) = tissue.inverted_cell() {
        return Err(Error::InvertedCell {
            method: m.name(),
            cell,
            area,
        });
    }
    let shape = tissue.mode_shape();
    Ok(Relaxed {
        energy: out.energy,
        flat_energy: model.energy(&model.flat_like(&tissue)),
        amplitude: shape.amplitude,
        tau: shape.tau,
        phase: shape.phase,
        max_force: out.max_force,
        iterations: out.iterations,
        converged: true,
        method,
        load: model.load(&tissue),
        strain: model.params.strain_of_box(tissue.box_length),
        tissue,
    })
}

#[cfg(test)]
mod tests;
