//! Relaxation of a tissue: the vertex model as an [`Objective`] for the
//! minimisers, certified minima (MODEL.md, "Certified minimum"), continuation in
//! strain toward large compression, and the summary a physicist wants from a
//! relaxed shape.

use crate::energy::{Frame, Model, max_force};
use crate::error::{Error, Result};
use crate::minimize::{Certificate, Method, Objective, Observer, Settings};
use crate::tissue::{Phase, Tissue};
use serde::Serialize;
use std::cell::RefCell;
use std::f64::consts::PI;

/// The energy of a tissue in a fixed box as a function of its displacements
/// from the lattice k Lx/N ([`Frame::lattice`]): small numbers whose round-off
/// does not grow with the box, so forces converge to 1e-10 at any N. Its value
/// is E - E_flat summed per site with compensation.
///
/// Zero modes are removed for Newton: the x translation (x of b_j0 pinned), the
/// y translation when K = 0 (y of b_j0 pinned), and the near-zero sliding of the
/// buckle along the chain (y of b_j0+1 tied to y of b_j0-1: the buckle stays
/// mirror-symmetric about vertex j0, the crest of the start). The sliding mode's
/// energy varies by less than the round-off of the energy at N >~ 100, so the
/// buckle's position along the chain is not determined; every observable
/// (energy, amplitude, tau) is the same wherever it sits.
pub struct TissueObjective<'a> {
    model: &'a Model,
    box_length: f64,
    frame: Frame<f64>,
    n: usize,
    per_site: f64,
    crest: usize,
    /// Whether the buckle's sliding is removed by the tie at the crest.
    tie: bool,
    /// Why the last inadmissible state was refused (contact, inversion).
    rejection: RefCell<Option<String>>,
}

impl<'a> TissueObjective<'a> {
    /// The objective for tissues of `model` in a box of length `box_length`, with
    /// the buckle's phase pinned at vertex 0.
    pub fn new(model: &'a Model, box_length: f64) -> Self {
        let n = model.params.n_cells;
        let flat = Tissue::flat_in_box(&model.params, box_length);
        let per_site = model.energy(&flat) / n as f64;
        TissueObjective {
            model,
            box_length,
            frame: Frame::lattice(box_length, n),
            n,
            per_site,
            crest: 0,
            tie: true,
            rejection: RefCell::new(None),
        }
    }

    /// The same, with the buckle's phase pinned at the crest of `t` (its m = 1 basal
    /// undulation's maximum).
    pub fn pinned_at(model: &'a Model, t: &Tissue) -> Self {
        let mut f = Self::new(model, t.box_length);
        f.crest = crest(t);
        f
    }

    /// The same without the tie: for minima that are not mirror-symmetric about a vertex.
    pub fn untied(mut self) -> Self {
        self.tie = false;
        self
    }

    /// The variables of `t` with the tied pair made mirror-symmetric (both basal
    /// heights at their mean), the tie's constraint of a symmetric buckle.
    pub fn symmetric_variables(&self, t: &Tissue) -> Vec<f64> {
        let mut u = self.variables(t);
        if let [(a, b)] = self.ties()[..] {
            let m = 0.5 * (u[a] + u[b]);
            u[a] = m;
            u[b] = m;
        }
        u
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

    /// Energy of the flat state in this box.
    pub fn flat_energy(&self) -> f64 {
        self.per_site * self.n as f64
    }

    /// Why the last refused state was refused, if one was.
    pub fn last_rejection(&self) -> Option<String> {
        self.rejection.borrow().clone()
    }
}

/// The vertex nearest the crest of a tissue's m = 1 basal undulation.
pub fn crest(t: &Tissue) -> usize {
    let n = t.n_cells();
    let y = t.mode_shape().y1;
    if y[0].hypot(y[1]) <= 0.0 {
        return 0;
    }
    // yb_j ~ |Y| cos(2 pi j / N + phi): largest at j = -phi N / (2 pi)
    let phi = y[1].atan2(y[0]);
    ((-phi * n as f64 / (2.0 * PI)).round() as i64).rem_euclid(n as i64) as usize
}

impl Objective for TissueObjective<'_> {
    fn dim(&self) -> usize {
        4 * self.n
    }
    fn gradient(&self, u: &[f64], g: &mut [f64]) -> f64 {
        crate::minimize::linalg::PROF[3].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.model
            .energy_delta_gradient_in(u, self.frame, g, self.per_site)
    }
    fn hessian_entries(&self, u: &[f64], put: &mut dyn FnMut(usize, usize, f64)) {
        self.model.hessian_entries_in(u, self.frame, put)
    }
    fn hessian_values(&self, u: &[f64], out: &mut Vec<f64>) {
        self.model.hessian_values_in(u, self.frame, out)
    }
    /// x of b_j0 always (x translation); y of b_j0 too when K = 0 (y translation).
    fn pinned(&self) -> Vec<usize> {
        let j = 4 * self.crest;
        if self.model.coef.k_bar == 0.0 {
            vec![j, j + 1]
        } else {
            vec![j]
        }
    }
    fn ties(&self) -> Vec<(usize, usize)> {
        let n = self.n;
        let (up, down) = ((self.crest + 1) % n, (self.crest + n - 1) % n);
        if !self.tie || up == down {
            return Vec::new();
        }
        vec![(4 * up + 1, 4 * down + 1)]
    }
    /// Each lateral edge moves as a rigid rod that may change length: its midpoint
    /// by the step's mean, its direction by a finite rotation through the angle of the
    /// step's perpendicular part, its length by the step's parallel part. A
    /// linearised rotation (x + p) stretches every tilted edge by theta^2/2, which
    /// the area term punishes: bending steps then stay small. To first order in p
    /// both updates agree.
    fn retract(&self, x: &[f64], p: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        for (c, d) in y.chunks_exact_mut(4).zip(p.chunks_exact(4)) {
            let e = [c[2] - c[0], c[3] - c[1]];
            let l2 = e[0] * e[0] + e[1] * e[1];
            let de = [d[2] - d[0], d[3] - d[1]];
            let along = (de[0] * e[0] + de[1] * e[1]) / l2;
            let across = (de[1] * e[0] - de[0] * e[1]) / l2;
            let (sn, cs) = across.sin_cos();
            let k = 1.0 + along;
            let ne = [k * (cs * e[0] - sn * e[1]), k * (sn * e[0] + cs * e[1])];
            let m = [
                0.5 * (c[0] + c[2] + d[0] + d[2]),
                0.5 * (c[1] + c[3] + d[1] + d[3]),
            ];
            c[0] = m[0] - 0.5 * ne[0];
            c[1] = m[1] - 0.5 * ne[1];
            c[2] = m[0] + 0.5 * ne[0];
            c[3] = m[1] + 0.5 * ne[1];
        }
        y
    }
    fn admissible(&self, x: &[f64]) -> bool {
        crate::minimize::linalg::PROF[2].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let t = self.tissue(x);
        match t.geometry_problem() {
            None => true,
            Some(why) => {
                *self.rejection.borrow_mut() = Some(why);
                false
            }
        }
    }
    fn max_force(&self, g: &[f64]) -> f64 {
        max_force(g)
    }
    fn value_noise(&self, _x: &[f64]) -> f64 {
        // each site's energy carries a round-off of a few eps |e_site|; the
        // compensated sum of their differences adds them at random
        4.0 * f64::EPSILON * (self.per_site.abs() + 1.0) * (self.n as f64).sqrt()
    }
}

/// A certified relaxation and the observables of its shape.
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
    /// Largest component of the Newton step at the minimum (below step_tol).
    pub newton_step: f64,
    /// Lowest eigenvalue of the Hessian with translations and the buckle's sliding removed.
    pub min_eigenvalue: f64,
    /// The few lowest eigenvalues, ascending.
    pub lowest_eigenvalues: Vec<f64>,
    /// Stiffness of the buckle sliding along the chain (Rayleigh quotient of the
    /// tangential shift): near zero, which is why it is pinned.
    pub sliding_stiffness: f64,
    /// Iterations used (summed over the continuation).
    pub iterations: usize,
    /// Always true: an uncertified relaxation is an error.
    pub converged: bool,
    /// Always true (the certificate's three tests passed).
    pub certified: bool,
    /// Method used.
    pub method: Method,
    /// In-plane load mu = -dE/dLx of the relaxed state.
    pub load: f64,
    /// Strain of the box.
    pub strain: f64,
    /// Strains of the continuation, the last the target (one entry when relaxed directly).
    pub continuation: Vec<f64>,
    /// Cells with an edge shorter than 1e-3 of the cell width (triangular cells: valid).
    pub triangular_cells: Vec<usize>,
}

/// The start of a relaxation: the tissue rescaled affinely in x into the box of `p`.
fn rescaled(t: &Tissue, lx: f64) -> Tissue {
    let mut s = t.clone();
    let f = lx / t.box_length;
    for k in (0..s.dofs.len()).step_by(2) {
        s.dofs[k] *= f;
    }
    s.box_length = lx;
    s
}

/// The deviation of `t` from the flat state of `from` (in lattice displacements),
/// added to the flat state of `to` in a box of length `lx`.
fn moved_to(from: &Model, t: &Tissue, to: &Model, lx: f64) -> Tissue {
    let flat_from = from.flat_like(t);
    let u = Frame::to_lattice(t.box_length, &t.dofs);
    let u0 = Frame::to_lattice(t.box_length, &flat_from.dofs);
    let flat_to = Tissue::flat_in_box(&to.params, lx);
    let v0 = Frame::to_lattice(lx, &flat_to.dofs);
    let v: Vec<f64> = v0
        .iter()
        .zip(u.iter().zip(&u0))
        .map(|(a, (b, c))| a + b - c)
        .collect();
    Tissue {
        dofs: Frame::from_lattice(lx, &v),
        box_length: lx,
    }
}

/// One minimisation at fixed box; its certified outcome as a tissue.
fn solve(
    model: &Model,
    start: &Tissue,
    method: Method,
    settings: &Settings,
    obs: &mut dyn Observer,
) -> Result<(Tissue, f64, Certificate, usize, f64)> {
    let m = method.minimizer();
    let tied = TissueObjective::pinned_at(model, start);
    let with_cause = |e: Error, f: &TissueObjective| match (e, f.last_rejection()) {
        (
            Error::NotCertified {
                method,
                iterations,
                max_force,
                newton_step,
                min_eigenvalue,
                reason,
            },
            Some(why),
        ) => Error::NotCertified {
            method,
            iterations,
            max_force,
            newton_step,
            min_eigenvalue,
            reason: format!("{reason}; the last step refused was refused for {why}"),
        },
        (e, _) => e,
    };
    let (f, out) = match m.minimize(&tied, tied.symmetric_variables(start), settings, obs) {
        Ok(out) => (tied, out),
        // the minimum may not be mirror-symmetric about the crest: free the tie
        Err(Error::NotCertified { .. } | Error::NotConverged { .. }) => {
            let free = TissueObjective::pinned_at(model, start).untied();
            let out = m
                .minimize(&free, free.variables(start), settings, obs)
                .map_err(|e| with_cause(e, &free))?;
            (free, out)
        }
        Err(e) => return Err(with_cause(e, &tied)),
    };
    let tissue = f.tissue(&out.x);
    if let Some(problem) = tissue.geometry_problem() {
        return Err(Error::InvalidGeometry {
            method: m.name(),
            problem,
        });
    }
    let energy = f.flat_energy() + out.energy;
    Ok((
        tissue,
        energy,
        out.certificate,
        out.iterations,
        f.flat_energy(),
    ))
}

/// Rayleigh quotient of the tangential shift of every vertex along its surface:
/// the stiffness of the buckle sliding along the chain.
pub fn sliding_stiffness(model: &Model, t: &Tissue) -> f64 {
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
    let mut hs = vec![0.0; s.len()];
    model.hessian_entries_in(&t.dofs, Frame::absolute(t.box_length), |r, c, v| {
        hs[r] += v * s[c]
    });
    let ss: f64 = s.iter().map(|v| v * v).sum();
    if ss <= 1e-300 {
        return 0.0;
    }
    s.iter().zip(&hs).map(|(a, b)| a * b).sum::<f64>() / ss
}

/// Relaxes `start` at fixed box length to a certified minimum with `method`.
///
/// Newton goes straight for the minimum; when it cannot (the start is far from
/// the minimum's basin: large compression), the relaxation continues in strain,
/// a sequence of certified Newton solves from below the target up to it, each
/// started from the previous minimum rescaled into the next box. Steps halve on
/// failure. The strains taken are reported.
///
/// ```
/// use epiflex::{Model, Params, Tissue, relax::relax, minimize::{Method, Settings, Silent}};
/// let p = Params { strain: 0.05, ..Params::new(12) }; // eps_c = 0.034 for N = 12
/// let model = Model::new(&p).unwrap();
/// let start = Tissue::flat(&p).unwrap().with_mode(0.05);
/// let r = relax(&model, &start, Method::Newton, &Settings::default(), &mut Silent).unwrap();
/// assert!(r.certified && r.energy < r.flat_energy); // buckled: above the threshold of N = 12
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
    let target = model.params.strain_of_box(start.box_length);
    let eps_c = first_threshold(model);
    // far past the threshold from a small start: the minimum lies outside Newton's
    // basin (the buckle must grow from the start's amplitude to about (L/pi)
    // sqrt(eps - eps_c), the inextensible estimate); go there by continuation
    let far = eps_c > 0.0
        && target > 4.0 * eps_c
        && start.mode_shape().amplitude < 0.5 * start.box_length / PI * (target - eps_c).sqrt();
    let direct = if method == Method::Newton && far {
        Err(Error::Numerical("far from the minimum".into()))
    } else {
        solve(model, start, method, settings, obs)
    };
    let (tissue, energy, cert, iterations, flat_energy, continuation) = match direct {
        Ok((t, e, c, it, fe)) => (t, e, c, it, fe, vec![target]),
        Err(e) if method == Method::Newton && recoverable(&e) => {
            continuation(model, start, target, eps_c, settings, obs).map_err(|c| match c {
                // say what the direct attempt met as well
                Error::NotCertified { .. } | Error::NotConverged { .. } => Error::Numerical(format!(
                    "no certified minimum at strain {target:.6}: directly, {e}; by continuation in strain, {c}"
                )),
                other => other,
            })?
        }
        Err(e) => return Err(e),
    };
    let shape = tissue.mode_shape();
    Ok(Relaxed {
        energy,
        flat_energy,
        amplitude: shape.amplitude,
        tau: shape.tau,
        phase: shape.phase,
        max_force: cert.max_force,
        newton_step: cert.newton_step,
        min_eigenvalue: cert.min_eigenvalue,
        lowest_eigenvalues: cert.lowest_eigenvalues.clone(),
        sliding_stiffness: sliding_stiffness(model, &tissue),
        iterations,
        converged: true,
        certified: true,
        method,
        load: model.load(&tissue),
        strain: target,
        continuation,
        triangular_cells: crate::contact::triangular_cells(&tissue, 1e-3),
        tissue,
    })
}

/// Failures that a continuation in strain may cure.
fn recoverable(e: &Error) -> bool {
    matches!(
        e,
        Error::NotConverged { .. } | Error::NotCertified { .. } | Error::Numerical(_)
    )
}

type Solved = (Tissue, f64, Certificate, usize, f64, Vec<f64>);

/// The minimum at strain `at + d` predicted from the minimum `t` at `at`: the
/// tangent of the branch, du/d eps = -H^-1 dg/d eps (in the lattice
/// displacements u; dg/d eps at fixed u by central differences), times d.
pub fn predict(model: &Model, t: &Tissue, at: f64, d: f64) -> Option<Tissue> {
    let p = model.params;
    let n = p.n_cells;
    let f = TissueObjective::pinned_at(model, t);
    let u = f.variables(t);
    let h = 1e-6;
    let grad = |eps: f64| {
        let mut g = vec![0.0; u.len()];
        let lx = p.with_strain(eps).box_length();
        model.energy_delta_gradient_in(&u, Frame::lattice(lx, n), &mut g, 0.0);
        g
    };
    let (gp, gm) = (grad(at + h), grad(at - h));
    let dg: Vec<f64> = gp
        .iter()
        .zip(&gm)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect();
    let cache = crate::minimize::HessianCache::new(&f, &u).ok()?;
    let vals = cache.values(&f, &u);
    let fac = cache.cholesky().factor(cache.pattern(), &vals, 0.0)?;
    let mut v: Vec<f64> = cache.pattern().reduce(&dg).iter().map(|x| -x).collect();
    fac.solve(&mut v);
    let v = cache.pattern().expand(&v);
    let next: Vec<f64> = u.iter().zip(&v).map(|(a, b)| a + d * b).collect();
    let lx = p.with_strain(at + d).box_length();
    let tissue = Tissue {
        dofs: Frame::from_lattice(lx, &next),
        box_length: lx,
    };
    tissue.geometry_problem().is_none().then_some(tissue)
}

/// The Newton decrement g.H^-1 g / 2 of a tissue (the energy a Newton step expects
/// to gain), None where the Hessian is not positive definite.
fn decrement(model: &Model, t: &Tissue) -> Option<f64> {
    let f = TissueObjective::pinned_at(model, t);
    let u = f.variables(t);
    let mut g = vec![0.0; u.len()];
    f.gradient(&u, &mut g);
    let cache = crate::minimize::HessianCache::new(&f, &u).ok()?;
    let vals = cache.values(&f, &u);
    let fac = cache.cholesky().factor(cache.pattern(), &vals, 0.0)?;
    let gr = cache.pattern().reduce(&g);
    let mut s = gr.clone();
    fac.solve(&mut s);
    Some(0.5 * gr.iter().zip(&s).map(|(a, b)| a * b).sum::<f64>())
}

/// Critical strain of the box's fundamental mode (0 where it has none).
fn first_threshold(model: &Model) -> f64 {
    *model.fundamental_threshold.get_or_init(|| {
        crate::stability::threshold(&model.params.with_strain(0.0), 1, None)
            .map(|t| t.eps_c)
            .unwrap_or(0.0)
    })
}

/// Continuation in strain up to `target`: from 3 eps_c (or a tenth of the target
/// when the box has no positive threshold), each step growing eps - eps_c by a
/// factor of 1.75 (up to 2.5 where steps converge fast, down to 1 + 1e-4 where
/// they fail), each solve started from the last minimum moved along the branch's
/// tangent.
fn continuation(
    model: &Model,
    start: &Tissue,
    target: f64,
    eps_c: f64,
    settings: &Settings,
    obs: &mut dyn Observer,
) -> Result<Solved> {
    let p = model.params;
    let first = if eps_c > 0.0 && 3.0 * eps_c < target {
        3.0 * eps_c
    } else {
        0.1 * target
    };
    let mut at = first;
    let mut state = start.clone();
    // each step grows eps - eps_c by at most this factor (the predictor's error
    // grows as the fourth power of the step)
    let mut ratio = 1.75f64;
    let base = eps_c.max(0.0);
    let mut strains: Vec<f64> = Vec::new();
    let mut iterations = 0;
    // energy of the buckle at the last minimum, E - E_flat
    let mut gain = 0.0f64;
    loop {
        let q = p.with_strain(at);
        let m = Model::new(&q)?;
        // from the last minimum along the branch's tangent; first, the start's
        // deviation from its flat state added to the flat state of this box
        let trial = match strains.last() {
            Some(&from) => {
                let mf = Model::new(&p.with_strain(from))?;
                // shorten the step until the prediction is good: its Newton decrement
                // (the energy Newton expects to gain) within ten times the buckle's
                // energy; the prediction's error grows as the step^4
                let budget = 10.0 * gain.abs().max(1e-300);
                let mut guess = None;
                for _ in 0..6 {
                    let Some(t) = predict(&mf, &state, from, at - from) else {
                        break;
                    };
                    let qm = Model::new(&p.with_strain(at))?;
                    let dec = decrement(&qm, &t).unwrap_or(f64::INFINITY);
                    if dec <= budget || at - from <= 1e-3 * (from - base).abs() {
                        guess = Some(t);
                        break;
                    }
                    let shrink = (budget / dec).powf(0.25).clamp(0.3, 0.9);
                    at = from + shrink * (at - from);
                    guess = Some(t);
                }
                let q = p.with_strain(at);
                guess
                    .filter(|t| (t.box_length - q.box_length()).abs() <= 1e-12 * q.box_length())
                    .or_else(|| predict(&mf, &state, from, at - from))
                    .unwrap_or_else(|| rescaled(&state, q.box_length()))
            }
            None => moved_to(model, start, &m, q.box_length()),
        };
        let q = p.with_strain(at);
        let m = Model::new(&q)?;
        match solve(&m, &trial, Method::Newton, settings, obs) {
            Ok((t, e, c, it, fe)) => {
                gain = e - fe;
                iterations += it;
                strains.push(at);
                if at >= target {
                    return Ok((t, e, c, iterations, fe, strains));
                }
                state = t;
                if it <= 5 {
                    ratio = (ratio * 1.15).min(2.0);
                }
                at = (base + (at - base) * ratio).min(target);
            }
            Err(e) if recoverable(&e) && strains.len() < 200 => {
                ratio = ratio.sqrt();
                let from = strains.last().copied();
                if ratio < 1.0 + 1e-4 {
                    return Err(Error::NotCertifiedAt {
                        strain: at,
                        after: from,
                        source: Box::new(e),
                    });
                }
                at = from
                    .map_or(base + (first - base) / ratio, |s| base + (s - base) * ratio)
                    .min(target);
            }
            Err(e) => {
                return Err(Error::NotCertifiedAt {
                    strain: at,
                    after: strains.last().copied(),
                    source: Box::new(e),
                });
            }
        }
    }
}

#[cfg(test)]
mod tests;
