//! What a physicist wants from a relaxed shape: the certified state, its energy
//! and load, the observables (amplitude, tau, phase) with their error bounds,
//! the certificate's numbers, and the triangular cells it has.

use crate::edges::Edge;
use crate::energy::Model;
use crate::minimize::pcg::cg_iterations;
use crate::minimize::{Certificate, Method};
use crate::modes::Phase;
use crate::params::Params;
use crate::schema::Columns;
use crate::tissue::Tissue;
use serde::Serialize;

/// A certified minimum at fixed box, with the error bounds of its observables.
#[derive(Debug, Clone)]
pub(crate) struct Solution {
    pub(crate) tissue: Tissue,
    pub(crate) energy: f64,
    pub(crate) flat_energy: f64,
    pub(crate) cert: Certificate,
    pub(crate) iterations: usize,
    pub(crate) amplitude_error: f64,
    pub(crate) energy_error: f64,
    pub(crate) collapsed: Vec<Edge>,
}

/// A certified relaxation and the observables of its shape: `relax --json`,
/// field by field.
#[derive(Debug, Clone, Serialize, Columns)]
pub struct Relaxed {
    /// The relaxed tissue.
    #[serde(skip)]
    pub tissue: Tissue,
    /// Its energy.
    pub energy: f64,
    /// Energy of the flat state in the same box.
    pub flat_energy: f64,
    /// Buckling amplitude |Y| of the fundamental mode m = 1.
    pub amplitude: f64,
    /// Bound on the error of `amplitude`: its change under the Newton step plus
    /// three times its change under the round-off displacement.
    pub amplitude_error: f64,
    /// Bound on the error of `energy`: the Newton decrement plus the energy's round-off.
    pub energy_error: f64,
    /// Thickness modulation tau = Lambda / Y of m = 1 (null when flat).
    pub tau: Option<f64>,
    /// sign(tau): "in", "anti" or "none".
    pub phase: Phase,
    /// Largest per-vertex force (below tol).
    pub max_force: f64,
    /// Largest component of the Newton step at the minimum (below step_tol).
    pub newton_step: f64,
    /// Largest component of the displacement the round-off of the forces causes
    /// (H^-1 applied to a sample of it; below step_tol).
    pub noise_step: f64,
    /// Lowest eigenvalue of the Hessian with translations and the buckle's sliding removed.
    pub min_eigenvalue: f64,
    /// The few lowest eigenvalues, ascending.
    pub lowest_eigenvalues: Vec<f64>,
    /// Stiffness of the buckle sliding along the chain (Rayleigh quotient of the
    /// tangential shift): near zero, which is why it is pinned.
    pub sliding_stiffness: f64,
    /// The near-symmetry the state is certified modulo (docs/model.md,
    /// "Certified minimum"), where there is one.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[columns(skip)]
    pub soft_mode: Option<crate::minimize::SoftMode>,
    /// Iterations used (summed over the continuation).
    pub iterations: usize,
    /// Conjugate-gradient iterations of the non-local Newton's solves, summed
    /// (0 for a local stroma, whose Newton factors its Hessian): the cost of
    /// the linear algebra (docs/benchmarks.md).
    pub cg_iterations: usize,
    /// Strains of the continuation, the last the target (one entry when relaxed directly).
    pub continuation: Vec<f64>,
    /// Cells with an edge shorter than 1e-3 of the cell width (triangular cells: valid).
    pub triangular_cells: Vec<usize>,
    /// Edges of zero length at the minimum: their vertices merged (a triangular
    /// cell's vanished edge), each held closed by its tension.
    pub collapsed_edges: Vec<Edge>,
    /// Method used.
    pub method: Method,
    /// In-plane load mu = -dE/dLx of the relaxed state.
    pub load: f64,
    /// The harmonic of the largest basal undulation (m = 1 for a buckle; more
    /// for wrinkles in a long box), its amplitude and tau.
    pub dominant_mode: DominantMode,
    /// Strain of the box (a sweep's input: no column).
    #[columns(skip)]
    pub strain: f64,
    /// The parameters of the relaxation (a sweep's inputs: no columns).
    #[columns(skip)]
    pub params: Params,
}

/// The harmonic m of a shape's largest basal undulation, with its observables.
#[derive(Debug, Clone, Copy, Serialize, Columns)]
pub struct DominantMode {
    /// The harmonic (wavelengths in the box).
    pub m: usize,
    /// |Y_m| of the basal height.
    pub amplitude: f64,
    /// tau_m = Lambda_m / Y_m (null when flat).
    pub tau: Option<f64>,
    /// sign(tau_m).
    pub phase: Phase,
}

/// The summary of a certified solution at strain `target`, reached through the
/// strains `continuation` (the target alone where relaxed directly), its CG
/// iterations those of this thread since `cg_from` ([`cg_iterations`]).
pub(crate) fn summarize(
    model: &Model,
    sol: Solution,
    method: Method,
    (target, continuation): (f64, Vec<f64>),
    cg_from: usize,
) -> Relaxed {
    let Solution {
        tissue,
        energy,
        flat_energy,
        cert,
        iterations,
        amplitude_error,
        energy_error,
        collapsed,
    } = sol;
    let shape = tissue.mode_shape();
    let m = tissue.dominant_harmonic();
    let dominant = tissue.mode_shape_of(m);
    let mut r = Relaxed {
        energy,
        flat_energy,
        amplitude: shape.amplitude,
        tau: shape.tau,
        phase: shape.phase,
        max_force: cert.max_force,
        newton_step: cert.newton_step,
        noise_step: cert.noise_step,
        amplitude_error,
        energy_error,
        min_eigenvalue: cert.min_eigenvalue,
        lowest_eigenvalues: cert.lowest_eigenvalues.clone(),
        sliding_stiffness: sliding_stiffness(model, &tissue),
        soft_mode: cert.soft_mode,
        iterations,
        cg_iterations: 0,
        method,
        load: model.load(&tissue),
        strain: target,
        continuation,
        triangular_cells: crate::contact::triangular_cells(&tissue, 1e-3),
        collapsed_edges: collapsed,
        dominant_mode: DominantMode {
            m,
            amplitude: dominant.amplitude,
            tau: dominant.tau,
            phase: dominant.phase,
        },
        params: *model.params(),
        tissue,
    };
    r.cg_iterations = cg_iterations() - cg_from;
    r
}

/// Rayleigh quotient of the tangential shift of every vertex along its surface:
/// the stiffness of the buckle sliding along the chain.
pub fn sliding_stiffness(model: &Model, t: &Tissue) -> f64 {
    let s = sliding_vector(t);
    // the whole Hessian: on a non-local stroma its block is most of the slide's cost
    let hs = model.hessian_vector(&t.dofs, t.box_length, &s);
    let ss: f64 = s.iter().map(|v| v * v).sum();
    if ss <= 1e-300 {
        return 0.0;
    }
    crate::numeric::dot(&s, &hs) / ss
}

/// The tangential shift of every vertex along its surface (central differences
/// of its neighbours), the mean x shift taken out: the buckle's slide along the
/// chain relative to the cells, by dof.
pub fn sliding_vector(t: &Tissue) -> Vec<f64> {
    let n = t.n_cells() as isize;
    let mut s = vec![0.0; 4 * n as usize];
    for i in 0..n {
        let k = 4 * i as usize;
        let (bp, bn) = (t.basal(i - 1), t.basal(i + 1));
        let (ap, an) = (t.apical(i - 1), t.apical(i + 1));
        s[k] = 0.5 * (bn[0] - bp[0]);
        s[k + 1] = 0.5 * (bn[1] - bp[1]);
        s[k + 2] = 0.5 * (an[0] - ap[0]);
        s[k + 3] = 0.5 * (an[1] - ap[1]);
    }
    // the shift of a flat tissue is the x translation: take out the mean x shift
    let mean = s.iter().step_by(2).sum::<f64>() / (2 * n) as f64;
    for k in (0..s.len()).step_by(2) {
        s[k] -= mean;
    }
    s
}
