//! Relaxation of a tissue: the vertex model as an [`Objective`] for the
//! minimisers, certified minima (MODEL.md, "Certified minimum"), continuation in
//! strain toward large compression, and the summary a physicist wants from a
//! relaxed shape.

use crate::contact::Edge;
use crate::energy::{Frame, Model, max_force};
use crate::error::{Error, Result};
use crate::minimize::{Certificate, Method, Objective, Observer, Settings};
use crate::params::Params;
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
    /// Edges of zero length (triangular cells): their two vertices are tied.
    collapsed: Vec<Edge>,
    /// Edges reopened after a collapse: never collapsed again.
    released: Vec<Edge>,
    /// Why the last inadmissible state was refused (contact, inversion).
    rejection: RefCell<Option<String>>,
    /// The edge whose collapse interrupted the minimisation, and the point it did so at.
    collapsing: RefCell<Option<(Edge, Vec<f64>)>>,
}

/// Edges shorter than this fraction of the mean cell width are collapsed by the
/// relaxation (their vertices merged): the minimum has the edge at zero length.
pub(crate) const COLLAPSE: f64 = 1e-6;

/// The first dof of each vertex of an edge (basal i: 4 i, apical i: 4 i + 2), the
/// second end's last (its slave in a collapse).
fn edge_dofs(e: Edge, n: usize) -> (usize, usize) {
    match e {
        Edge::Apical(i) => (4 * i + 2, 4 * ((i + 1) % n) + 2),
        Edge::Basal(i) => (4 * i, 4 * ((i + 1) % n)),
        Edge::Lateral(i) => (4 * i, 4 * i + 2),
    }
}

/// Every edge of a chain of n cells with its length.
pub(crate) fn edges_with_lengths(t: &Tissue) -> impl Iterator<Item = (Edge, f64)> {
    let (la, lb, ll) = (t.apical_lengths(), t.basal_lengths(), t.lateral_lengths());
    (0..t.n_cells()).flat_map(move |i| {
        [
            (Edge::Apical(i), la[i]),
            (Edge::Basal(i), lb[i]),
            (Edge::Lateral(i), ll[i]),
        ]
    })
}

/// The vertices (k = dof / 2) joined to vertex v by the edges `collapsed`.
fn joined_to(collapsed: &[Edge], n: usize, v: usize) -> Vec<usize> {
    let ends: Vec<(usize, usize)> = collapsed
        .iter()
        .map(|&e| {
            let (a, b) = edge_dofs(e, n);
            (a / 2, b / 2)
        })
        .collect();
    let mut side = vec![v];
    let mut grew = true;
    while grew {
        grew = false;
        for &(a, b) in &ends {
            for (p, q) in [(a, b), (b, a)] {
                if side.contains(&p) && !side.contains(&q) {
                    side.push(q);
                    grew = true;
                }
            }
        }
    }
    side
}

/// Lattice displacements u (see [`Frame::lattice`], step = Lx / N) with the two
/// ends of edge e brought together at their midpoint, each with the vertices
/// already merged with it (`collapsed`) moving alongside. x_j = u_j + j step, so
/// the second end of an apical or basal edge (one lattice step on, across the
/// seam too) meets the first at u - step. Done on u, not on coordinates, so that
/// the merged vertices coincide to the last bit whatever the box.
fn merge_in(u: &mut [f64], e: Edge, collapsed: &[Edge], step: f64) {
    let n = u.len() / 4;
    let (v1, v2) = edge_dofs(e, n);
    let lag = if matches!(e, Edge::Lateral(_)) {
        0.0
    } else {
        step
    };
    let half = [0.5 * (u[v2] + lag - u[v1]), 0.5 * (u[v2 + 1] - u[v1 + 1])];
    for (v, sign) in [(v1, 1.0), (v2, -1.0)] {
        for k in joined_to(collapsed, n, v / 2) {
            u[2 * k] += sign * half[0];
            u[2 * k + 1] += sign * half[1];
        }
    }
}

/// A collapsed edge to reopen: the merged vertices on its two sides (vertex
/// k = dof / 2) and the direction the second side moves in.
struct Reopen {
    edge: Edge,
    dir: [f64; 2],
    side: Vec<usize>,
    rest: Vec<usize>,
}

impl Reopen {
    /// Lattice displacements with the two sides moved apart by `len` along `dir`.
    fn apply(&self, u: &mut [f64], len: f64) {
        for (vs, sign) in [(&self.side, 0.5), (&self.rest, -0.5)] {
            for &v in vs {
                u[2 * v] += sign * len * self.dir[0];
                u[2 * v + 1] += sign * len * self.dir[1];
            }
        }
    }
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
            collapsed: Vec::new(),
            released: Vec::new(),
            rejection: RefCell::new(None),
            collapsing: RefCell::new(None),
        }
    }

    /// The same with edges held at zero length (their vertices tied: `t` must have
    /// them merged) and edges never to be collapsed.
    pub fn with_collapsed(mut self, collapsed: &[Edge], released: &[Edge]) -> Self {
        self.collapsed = collapsed.to_vec();
        self.released = released.to_vec();
        self
    }

    /// The tie that removes the buckle's sliding: y of b_j0+1 follows y of b_j0-1.
    /// None when either vertex is merged by a collapse (the tie would pull the
    /// merged pair apart).
    fn sliding_tie(&self) -> Option<(usize, usize)> {
        let n = self.n;
        let (up, down) = ((self.crest + 1) % n, (self.crest + n - 1) % n);
        let merged = |d: usize| {
            self.collapsed.iter().any(|&e| {
                let (v1, v2) = edge_dofs(e, n);
                d - 1 == v1 || d - 1 == v2
            })
        };
        let (a, b) = (4 * up + 1, 4 * down + 1);
        (self.tie && up != down && !merged(a) && !merged(b)).then_some((a, b))
    }

    /// Tension coefficient of an edge (its energy per length at x): what holds a
    /// collapsed edge closed.
    fn edge_tension(&self, e: Edge, x: &[f64]) -> f64 {
        let c = &self.model.coef;
        match e {
            Edge::Apical(_) => c.apical,
            Edge::Lateral(_) => 1.0,
            Edge::Basal(i) => {
                let y = x[4 * i + 1];
                c.basal + 0.5 * c.k_bar * y * y
            }
        }
    }

    /// The collapsed edge that wants to open at x, with the direction it opens in.
    /// Opening edge e moves the merged vertices on its second end's side (those
    /// still joined to it through the other collapsed edges) by d against the rest:
    /// the energy changes by T |d| + G.d, G the summed force on that side (the
    /// whole group's is zero at equilibrium), so e stays closed while |G| <= T.
    /// The worst violator, with d along -G.
    fn reopening(&self, x: &[f64]) -> Option<Reopen> {
        let mut g = vec![0.0; x.len()];
        self.gradient(x, &mut g);
        // the vertices joined to v through the collapsed edges other than edge k
        let group = |k: usize, v: usize| {
            let others: Vec<Edge> = (self.collapsed.iter().enumerate())
                .filter(|&(j, _)| j != k)
                .map(|(_, &e)| e)
                .collect();
            joined_to(&others, self.n, v)
        };
        let mut worst: Option<(f64, Reopen)> = None;
        for (k, &e) in self.collapsed.iter().enumerate() {
            let (v1, v2) = edge_dofs(e, self.n);
            let side = group(k, v2 / 2);
            let f = side
                .iter()
                .fold([0.0, 0.0], |s, &v| [s[0] + g[2 * v], s[1] + g[2 * v + 1]]);
            let nf = f[0].hypot(f[1]);
            let t = self.edge_tension(e, x);
            let excess = nf / t.max(1e-300);
            if nf > t * (1.0 + 1e-6) + 1e-12 && worst.as_ref().is_none_or(|w| excess > w.0) {
                let rest = group(k, v1 / 2);
                worst = Some((
                    excess,
                    Reopen {
                        edge: e,
                        dir: [-f[0] / nf, -f[1] / nf],
                        side,
                        rest,
                    },
                ));
            }
        }
        worst.map(|(_, r)| r)
    }

    /// The edge whose collapse interrupted the last minimisation, and the point.
    fn take_collapsing(&self) -> Option<(Edge, Vec<f64>)> {
        self.collapsing.borrow_mut().take()
    }

    /// The same, with the buckle's phase pinned at the crest of `t` (its m = 1 basal
    /// undulation's maximum).
    pub fn pinned_at(model: &'a Model, t: &Tissue) -> Self {
        let mut f = Self::new(model, t.box_length);
        f.crest = crest(t);
        f
    }

    /// The objective of a minimum `t` of `model`: pinned at its crest, with the
    /// edges it has lost (zero length) collapsed.
    pub fn at_minimum(model: &'a Model, t: &Tissue) -> Self {
        let step = t.box_length / t.n_cells() as f64;
        let lost: Vec<Edge> = edges_with_lengths(t)
            .filter(|&(_, l)| l <= 1e-9 * step)
            .map(|(e, _)| e)
            .collect();
        Self::pinned_at(model, t).with_collapsed(&lost, &[])
    }

    /// The same with the buckle's phase pinned at vertex `crest`.
    pub fn with_crest(mut self, crest: usize) -> Self {
        self.crest = crest % self.n;
        self
    }

    /// The same without the tie: for minima that are not mirror-symmetric about a vertex.
    pub fn untied(mut self) -> Self {
        self.tie = false;
        self
    }

    /// The variables of `t` with the tied pair made mirror-symmetric (both basal
    /// heights at their mean), the tie's constraint of a symmetric buckle.
    pub fn symmetric_variables(&self, t: &Tissue) -> Vec<f64> {
        self.symmetrized(self.variables(t))
    }

    /// Variables u with the tied pair made mirror-symmetric.
    fn symmetrized(&self, mut u: Vec<f64>) -> Vec<f64> {
        if let Some((a, b)) = self.sliding_tie() {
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

/// The vertex nearest a crest of a tissue's dominant basal undulation (the m = 1
/// mode unless another harmonic is larger: a wrinkled state of many wavelengths).
pub fn crest(t: &Tissue) -> usize {
    let n = t.n_cells();
    let h = crate::tissue::harmonics(&t.basal_heights());
    let amp = |m: usize| (h[m][0].hypot(h[m][1]), h[m]);
    let (mut m, (mut a, mut y)) = (1, amp(1));
    // a harmonic must clearly dominate the fundamental to move the crest off it
    for k in 2..=n / 2 {
        let (ak, yk) = amp(k);
        if ak > 2.0 * a {
            (m, a, y) = (k, ak, yk);
        }
    }
    if a <= 0.0 {
        return 0;
    }
    // yb_j ~ |Y| cos(2 pi m j / N + phi): largest at j = -phi N / (2 pi m)
    let phi = y[1].atan2(y[0]);
    ((-phi * n as f64 / (2.0 * PI * m as f64)).round() as i64).rem_euclid(n as i64) as usize
}

impl Objective for TissueObjective<'_> {
    fn dim(&self) -> usize {
        4 * self.n
    }
    fn gradient(&self, u: &[f64], g: &mut [f64]) -> f64 {
        self.model
            .energy_delta_gradient_in(u, self.frame, g, self.per_site)
    }
    fn hessian_entries(&self, u: &[f64], put: &mut dyn FnMut(usize, usize, f64)) {
        self.model.hessian_entries_in(u, self.frame, put)
    }
    fn hessian_pattern(&self, _u: &[f64], put: &mut dyn FnMut(usize, usize)) {
        self.model.hessian_structure(self.n, put)
    }
    fn hessian_blocks(&self, u: &[f64], block: &mut dyn FnMut(&[f64])) {
        self.model
            .for_each_local_hessian_fast(u, self.frame, |lh| block(lh.hess))
    }
    fn nonlocal(&self) -> Option<&dyn crate::minimize::NonLocal> {
        self.model
            .spectral
            .as_ref()
            .map(|_| self as &dyn crate::minimize::NonLocal)
    }
    /// x of b_j0 always (x translation); y of b_j0 too when the stroma does not
    /// hold the tissue's height (K = 0, or a half-space: y translation).
    fn pinned(&self) -> Vec<usize> {
        let j = 4 * self.crest;
        // on a half-space the uniform height is held in the Hessian operator
        // instead (NonLocal::apply): a pin at one vertex leaves the shift of all
        // the others nearly free in a long box (an eigenvalue ~1e-13 at N = 1e3)
        if self.y_free() && self.model.spectral.is_none() {
            vec![j, j + 1]
        } else {
            vec![j]
        }
    }
    /// The sliding tie, and both coordinates of each collapsed edge's vertices.
    fn ties(&self) -> Vec<(usize, usize)> {
        let mut t: Vec<(usize, usize)> = self.sliding_tie().into_iter().collect();
        for &e in &self.collapsed {
            let (v1, v2) = edge_dofs(e, self.n);
            t.extend([(v2, v1), (v2 + 1, v1 + 1)]);
        }
        t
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
        let t = self.tissue(x);
        match self.model.geometry_problem(&t) {
            None => true,
            Some(why) => {
                *self.rejection.borrow_mut() = Some(why);
                false
            }
        }
    }
    /// The largest force on a vertex; merged vertices (a collapsed edge's) as one.
    fn max_force(&self, g: &[f64]) -> f64 {
        if self.collapsed.is_empty() {
            return max_force(g);
        }
        // vertex k = dof / 2; each merged group's force summed onto its representative
        let mut rep: Vec<usize> = (0..2 * self.n).collect();
        fn find(rep: &mut [usize], mut v: usize) -> usize {
            while rep[v] != v {
                rep[v] = rep[rep[v]];
                v = rep[v];
            }
            v
        }
        for &e in &self.collapsed {
            let (v1, v2) = edge_dofs(e, self.n);
            let (r1, r2) = (find(&mut rep, v1 / 2), find(&mut rep, v2 / 2));
            rep[r1.max(r2)] = r1.min(r2);
        }
        let mut h = vec![0.0; g.len()];
        for v in 0..2 * self.n {
            let r = find(&mut rep, v);
            h[2 * r] += g[2 * v];
            h[2 * r + 1] += g[2 * v + 1];
        }
        max_force(&h)
    }
    /// Stops at an accepted point where an edge not yet collapsed (nor reopened)
    /// is shorter than `COLLAPSE` of a cell width: the minimum lies at its
    /// collapse, a kink of the energy Newton cannot converge to.
    fn interrupt(&self, x: &[f64]) -> Option<String> {
        let t = self.tissue(x);
        let w = self.box_length / self.n as f64;
        let (e, l) = edges_with_lengths(&t)
            .filter(|(e, _)| !self.collapsed.contains(e) && !self.released.contains(e))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        if l >= COLLAPSE * w {
            return None;
        }
        *self.collapsing.borrow_mut() = Some((e, x.to_vec()));
        Some(format!("{e} collapses (length {l:.1e}): a triangular cell"))
    }
    fn value_noise(&self, _x: &[f64]) -> f64 {
        // each site's energy carries a round-off of a few eps |e_site|; the
        // compensated sum of their differences adds them at random
        4.0 * f64::EPSILON * (self.per_site.abs() + 1.0) * (self.n as f64).sqrt()
    }
    /// The gradient of the tissue translated by 0.37 of a cell along x (and as
    /// much in y when K = 0), both exact symmetries, minus the gradient itself:
    /// the same forces, rounded differently.
    fn gradient_noise(&self, x: &[f64], g: &[f64]) -> Option<Vec<f64>> {
        let t = 0.37 * self.box_length / self.n as f64;
        let ty = if self.y_free() { t } else { 0.0 };
        let moved: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(k, v)| v + if k % 2 == 0 { t } else { ty })
            .collect();
        let mut g2 = vec![0.0; x.len()];
        self.model
            .energy_delta_gradient_in(&moved, self.frame, &mut g2, self.per_site);
        Some(g2.iter().zip(g).map(|(a, b)| a - b).collect())
    }
}

impl crate::minimize::NonLocal for TissueObjective<'_> {
    fn apply(&self, _x: &[f64], v: &[f64], out: &mut [f64]) {
        if let Some(sp) = &self.model.spectral {
            let vy: Vec<f64> = v.chunks_exact(4).map(|c| c[1]).collect();
            let mut oy = vec![0.0; self.n];
            sp.apply(self.box_length, &vy, &mut oy);
            if self.y_free() {
                // the uniform mode, an exact symmetry, given mode 1's stiffness: the
                // Hessian becomes definite without pinning a vertex; the gradient has
                // no uniform part, so the steps never move the mean height
                let n = self.n as f64;
                let k0 = sp.mode_stiffness(1) * self.box_length / (n * n) * vy.iter().sum::<f64>();
                oy.iter_mut().for_each(|o| *o += k0);
            }
            for (j, o) in oy.iter().enumerate() {
                out[4 * j + 1] += o;
            }
        }
    }

    /// The stiffness of mode 2^level on each basal height: a Winkler foundation
    /// as stiff as the stroma at that wavelength.
    fn preconditioner_diagonal(&self, level: usize) -> Option<Vec<f64>> {
        let sp = self.model.spectral.as_ref()?;
        let m = 1usize.checked_shl(level as u32)?;
        if m > self.n / 2 {
            return None;
        }
        let n = self.n as f64;
        let k = sp.mode_stiffness(m) * self.box_length / n;
        let mut d = vec![0.0; 4 * self.n];
        for j in 0..self.n {
            d[4 * j + 1] = k;
        }
        Some(d)
    }
}

impl TissueObjective<'_> {
    /// Whether a uniform shift in y costs nothing (no stroma, or a half-space).
    fn y_free(&self) -> bool {
        self.model.coef.k_bar == 0.0
            && !matches!(self.model.params.stroma, crate::params::Stroma::Layer { .. }
                if self.model.params.stroma_modulus > 0.0)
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
    /// Largest component of the displacement the round-off of the forces causes
    /// (H^-1 applied to a sample of it; below step_tol).
    pub noise_step: f64,
    /// Bound on the error of `amplitude`: its change under the Newton step plus
    /// three times its change under the round-off displacement.
    pub amplitude_error: f64,
    /// Bound on the error of `energy`: the Newton decrement plus the energy's round-off.
    pub energy_error: f64,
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
    /// Always true (the certificate's tests passed).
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
    /// Edges of zero length at the minimum: their vertices merged (a triangular
    /// cell's vanished edge), each held closed by its tension.
    pub collapsed_edges: Vec<Edge>,
}

/// The start of a relaxation: the tissue rescaled affinely in x into the box of `p`.
pub(crate) fn rescaled(t: &Tissue, lx: f64) -> Tissue {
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

/// How one minimisation from a point ended.
enum Attempt<'a> {
    /// At a minimum of the objective (certified, or limited by round-off).
    Done(Box<(TissueObjective<'a>, crate::minimize::Outcome)>),
    /// At a point where an edge collapses (variables u of the same frame).
    Collapse(Edge, Vec<f64>),
}

/// One minimisation from lattice displacements u with edges held collapsed: with
/// the buckle's sliding tied first, then without the tie.
fn attempt<'a>(
    model: &'a Model,
    lx: f64,
    u: &[f64],
    (collapsed, released): (&[Edge], &[Edge]),
    method: Method,
    settings: &Settings,
    obs: &mut dyn Observer,
) -> Result<Attempt<'a>> {
    let m = method.minimizer();
    let frame_tissue = TissueObjective::new(model, lx).tissue(u);
    let tied = TissueObjective::pinned_at(model, &frame_tissue).with_collapsed(collapsed, released);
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
            reason: format!("{reason}; the next step would have ended in {why}"),
        },
        (e, _) => e,
    };
    let collapse = |f: &TissueObjective| {
        f.take_collapsing()
            .map(|(e, x)| Attempt::Collapse(e, x))
            .ok_or_else(|| Error::Numerical("interrupted without a collapse".into()))
    };
    match m.minimize(&tied, tied.symmetrized(u.to_vec()), settings, obs) {
        Ok(out) => Ok(Attempt::Done(Box::new((tied, out)))),
        Err(Error::Interrupted { .. }) => collapse(&tied),
        // the minimum may not be mirror-symmetric about the crest: free the tie
        Err(Error::NotCertified { .. } | Error::NotConverged { .. }) => {
            let free = TissueObjective::pinned_at(model, &frame_tissue)
                .untied()
                .with_collapsed(collapsed, released);
            match m.minimize(&free, u.to_vec(), settings, obs) {
                Ok(out) => Ok(Attempt::Done(Box::new((free, out)))),
                Err(Error::Interrupted { .. }) => collapse(&free),
                Err(e) => Err(with_cause(e, &free)),
            }
        }
        Err(e) => Err(with_cause(e, &tied)),
    }
}

/// A certified minimum at fixed box, with the error bounds of its observables.
struct Solution {
    tissue: Tissue,
    energy: f64,
    flat_energy: f64,
    cert: Certificate,
    iterations: usize,
    amplitude_error: f64,
    energy_error: f64,
    collapsed: Vec<Edge>,
}

/// One relaxation at fixed box to a certified minimum. Where an edge shrinks to
/// zero (a triangular cell), its vertices are merged and the minimisation goes on
/// without it; a merged edge whose vertices pull apart harder than its tension
/// holds them is reopened. A point where double precision cannot resolve the soft
/// mode is an [`Error::Unresolved`].
fn solve(
    model: &Model,
    start: &Tissue,
    method: Method,
    settings: &Settings,
    obs: &mut dyn Observer,
) -> Result<Solution> {
    let n = model.params.n_cells;
    let lx = start.box_length;
    let step = lx / n as f64;
    let base = TissueObjective::new(model, lx);
    let mut u = base.variables(start);
    // edges the start has already lost (a continuation past a collapse)
    let mut collapsed: Vec<Edge> = edges_with_lengths(start)
        .filter(|&(_, l)| l <= 1e-9 * step)
        .map(|(e, _)| e)
        .collect();
    for k in 0..collapsed.len() {
        merge_in(&mut u, collapsed[k], &collapsed[..k], step);
    }
    let mut released: Vec<Edge> = Vec::new();
    let mut iterations = 0;
    for _ in 0..3 * n + 4 {
        match attempt(
            model,
            lx,
            &u,
            (&collapsed, &released),
            method,
            settings,
            obs,
        )? {
            Attempt::Collapse(e, at) => {
                u = at;
                merge_in(&mut u, e, &collapsed, step);
                collapsed.push(e);
            }
            Attempt::Done(done) => {
                let (f, out) = *done;
                iterations += out.iterations;
                if let Some(r) = f.reopening(&out.x) {
                    u = out.x;
                    r.apply(&mut u, 1e-4 * step);
                    collapsed.retain(|&c| c != r.edge);
                    released.push(r.edge);
                    continue;
                }
                return finish(model, &f, out, iterations, collapsed, method, settings);
            }
        }
    }
    Err(Error::Numerical(format!(
        "edges kept collapsing and reopening ({} collapsed, {} reopened)",
        collapsed.len(),
        released.len()
    )))
}

/// The solution of a minimisation that ended at x: its geometry checked, its
/// observables' error bounds, and an error where it is not certified.
fn finish(
    model: &Model,
    f: &TissueObjective,
    out: crate::minimize::Outcome,
    iterations: usize,
    collapsed: Vec<Edge>,
    method: Method,
    settings: &Settings,
) -> Result<Solution> {
    let tissue = f.tissue(&out.x);
    if let Some(problem) = model.geometry_problem(&tissue) {
        return Err(Error::InvalidGeometry {
            method: method.as_str(),
            problem,
        });
    }
    let c = out.certificate;
    // the observables' errors: their change under the Newton step and under the
    // displacement the forces' round-off causes (a sample; three of them as a bound)
    let amplitude = tissue.mode_shape().amplitude;
    let moved = |d: &[f64]| -> f64 {
        if d.is_empty() {
            return 0.0;
        }
        let x: Vec<f64> = out.x.iter().zip(d).map(|(a, b)| a + b).collect();
        (f.tissue(&x).mode_shape().amplitude - amplitude).abs()
    };
    let amplitude_error = moved(&c.step) + 3.0 * moved(&c.noise);
    let energy_error = c.decrement.abs() + f.value_noise(&out.x);
    if !c.certified {
        return Err(Error::Unresolved {
            method: method.as_str(),
            strain: model.params.strain_of_box(tissue.box_length),
            reason: c.failure(settings).unwrap_or_default(),
            min_eigenvalue: c.min_eigenvalue,
            sliding_stiffness: sliding_stiffness(model, &tissue),
            amplitude,
            amplitude_error,
        });
    }
    Ok(Solution {
        energy: f.flat_energy() + out.energy,
        flat_energy: f.flat_energy(),
        tissue,
        cert: c,
        iterations,
        amplitude_error,
        energy_error,
        collapsed,
    })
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

/// The usual start's amplitude: the flat state with the fundamental mode at 0.05 w0.
pub const START_AMPLITUDE: f64 = 0.05;

/// Newton from the usual start (the flat state of `params` with the fundamental
/// mode at [`START_AMPLITUDE`]), with continuation far past the threshold.
///
/// ```
/// use epiflex::{Params, relax::relax_from_flat, minimize::Settings};
/// let r = relax_from_flat(&Params::new(12).with_strain(0.05), &Settings::default()).unwrap();
/// assert!(r.certified && r.amplitude > 0.1);
/// ```
pub fn relax_from_flat(params: &Params, settings: &Settings) -> Result<Relaxed> {
    let model = Model::new(params)?;
    let start = Tissue::flat(params)?.with_mode(START_AMPLITUDE);
    relax(
        &model,
        &start,
        Method::Newton,
        settings,
        &mut crate::minimize::Silent,
    )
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
    // the strain as given where the start is in the parameters' box (the box's
    // round trip would turn 0.3 into 0.30000000000000004)
    let lx = model.params.box_length();
    let target = if (start.box_length - lx).abs() <= 1e-14 * lx {
        model.params.strain
    } else {
        model.params.strain_of_box(start.box_length)
    };
    // far past the threshold from a small start: the minimum lies outside Newton's
    // basin (the buckle must grow from the start's amplitude to about (L/pi)
    // sqrt(eps - eps_c), the inextensible estimate); go there by continuation. The
    // exact threshold (a Bloch root, ~0.2 ms) only where the theory's estimate
    // leaves the question open.
    let estimate = crate::theory::eps_c_estimate(&model.params, 1);
    let eps_c = if target > 2.0 * estimate.abs() {
        first_threshold(model)
    } else {
        f64::NAN
    };
    let far = eps_c > 0.0
        && target > 4.0 * eps_c
        && start.mode_shape().amplitude < 0.5 * start.box_length / PI * (target - eps_c).sqrt();
    let direct = if method == Method::Newton && far {
        Err(Error::Numerical("far from the minimum".into()))
    } else {
        solve(model, start, method, settings, obs)
    };
    let (sol, continuation) = match direct {
        Ok(sol) => (sol, vec![target]),
        Err(e) if method == Method::Newton && recoverable(&e) => {
            let eps_c = if eps_c.is_nan() {
                first_threshold(model)
            } else {
                eps_c
            };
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
    Ok(summarized(model, sol, method, target, continuation))
}

/// A certified relaxation from `start` at the strain of `model` (Newton) by one
/// solve, without the continuation in strain that [`relax`] falls back to: for
/// callers that follow a branch themselves or start near the minimum (e.g. a
/// wrinkled start of many wavelengths, which the fundamental-mode continuation
/// of [`relax`] knows nothing of).
pub fn relax_directly(model: &Model, start: &Tissue, settings: &Settings) -> Result<Relaxed> {
    let target = model.params.strain;
    let sol = solve(
        model,
        start,
        Method::Newton,
        settings,
        &mut crate::minimize::Silent,
    )?;
    Ok(summarized(model, sol, Method::Newton, target, vec![target]))
}

fn summarized(
    model: &Model,
    sol: Solution,
    method: Method,
    target: f64,
    continuation: Vec<f64>,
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
    Relaxed {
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
        iterations,
        converged: true,
        certified: true,
        method,
        load: model.load(&tissue),
        strain: target,
        continuation,
        triangular_cells: crate::contact::triangular_cells(&tissue, 1e-3),
        collapsed_edges: collapsed,
        tissue,
    }
}

/// Failures that a continuation in strain may cure.
fn recoverable(e: &Error) -> bool {
    matches!(
        e,
        Error::NotConverged { .. } | Error::NotCertified { .. } | Error::Numerical(_)
    )
}

/// A certified minimum and the strains of the continuation that reached it.
type Solved = (Solution, Vec<f64>);

/// The minimum at strain `at + d` predicted from the minimum `t` at `at`: the
/// tangent of the branch, du/d eps = -H^-1 dg/d eps (in the lattice
/// displacements u; dg/d eps at fixed u by central differences), times d.
pub fn predict(model: &Model, t: &Tissue, at: f64, d: f64) -> Option<Tissue> {
    let p = model.params;
    let n = p.n_cells;
    let f = TissueObjective::at_minimum(model, t);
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
    let fac = cache.matrix(&f, &u).factor(0.0)?;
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
    let f = TissueObjective::at_minimum(model, t);
    let u = f.variables(t);
    let mut g = vec![0.0; u.len()];
    f.gradient(&u, &mut g);
    let cache = crate::minimize::HessianCache::new(&f, &u).ok()?;
    let fac = cache.matrix(&f, &u).factor(0.0)?;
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

/// The continuation's base (the steps grow eps - base) and first strain: base is
/// the threshold where the target is past it, else 0 (steps grown from a base
/// above the first strain would run away from the target, to strains below -1).
fn continuation_start(eps_c: f64, target: f64) -> (f64, f64) {
    let base = if eps_c > 0.0 && eps_c < target {
        eps_c
    } else {
        0.0
    };
    let first = if eps_c > 0.0 && 3.0 * eps_c < target {
        3.0 * eps_c
    } else {
        base + 0.1 * (target - base)
    };
    (base, first)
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
    let (base, first) = continuation_start(eps_c, target);
    let mut at = first;
    let mut state = start.clone();
    // each step grows eps - eps_c by at most this factor (the predictor's error
    // grows as the fourth power of the step)
    let mut ratio = 1.75f64;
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
            Ok(mut sol) => {
                gain = sol.energy - sol.flat_energy;
                let it = sol.iterations;
                iterations += it;
                strains.push(at);
                if at >= target {
                    sol.iterations = iterations;
                    return Ok((sol, strains));
                }
                state = sol.tissue;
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
                        cause: Box::new(e),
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
                    cause: Box::new(e),
                });
            }
        }
    }
}

#[cfg(test)]
mod tests;
