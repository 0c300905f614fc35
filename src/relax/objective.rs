//! The vertex model as an [`Objective`] of the minimisers: the energy of a
//! tissue in a fixed box over its displacements from the lattice, the zero
//! modes it pins or ties, the finite-rotation step of its lateral edges, what
//! it refuses (contact, inversion) and the round-off of its forces.

use super::collapse::{Collapsed, Reopen, lost};
use crate::edges::Edge;
use crate::energy::{Coordinates, Model};
use crate::minimize::{NonLocal, Objective};
use crate::tissue::Tissue;
use std::cell::RefCell;
use std::f64::consts::PI;

/// The energy of a tissue in a fixed box as a function of its displacements
/// from the lattice k Lx/N ([`Coordinates::lattice`]): small numbers whose round-off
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
    pub(super) model: &'a Model,
    pub(super) box_length: f64,
    pub(super) frame: Coordinates<f64>,
    pub(super) n: usize,
    pub(super) per_site: f64,
    pub(super) crest: usize,
    /// Whether the buckle's sliding is removed by the tie at the crest.
    pub(super) tie: bool,
    /// Edges of zero length (triangular cells): their two vertices are tied.
    collapsed: Collapsed,
    /// Why the last inadmissible state was refused (contact, inversion).
    rejection: RefCell<Option<String>>,
}

impl<'a> TissueObjective<'a> {
    /// The objective for tissues of `model` in a box of length `box_length`, with
    /// the buckle's phase pinned at vertex 0.
    pub fn new(model: &'a Model, box_length: f64) -> Self {
        let n = model.params().n_cells;
        let flat = Tissue::flat_in_box(model.params(), box_length);
        let per_site = model.energy(&flat) / n as f64;
        TissueObjective {
            model,
            box_length,
            frame: Coordinates::lattice(box_length, n),
            n,
            per_site,
            crest: 0,
            tie: true,
            collapsed: Collapsed::none(n),
            rejection: RefCell::new(None),
        }
    }

    /// The same with edges held at zero length (their vertices tied: `t` must have
    /// them merged) and edges never to be collapsed.
    pub fn with_collapsed(mut self, collapsed: &[Edge], released: &[Edge]) -> Self {
        self.collapsed = Collapsed::with(self.n, collapsed, released);
        self
    }

    /// The collapsed edge that wants to open at the minimum x, with the
    /// direction it opens in (the vertices' forces against its tension).
    pub(super) fn reopening(&self, x: &[f64]) -> Option<Reopen> {
        let mut g = vec![0.0; x.len()];
        self.gradient(x, &mut g);
        self.collapsed.reopening(x, &g, self.model.coefficients())
    }

    /// The edge whose collapse interrupted the last minimisation, and the point.
    pub(super) fn take_collapsing(&self) -> Option<(Edge, Vec<f64>)> {
        self.collapsed.take_collapsing()
    }

    /// The tie that removes the buckle's sliding: y of b_j0+1 follows y of b_j0-1.
    /// None when either vertex is merged by a collapse (the tie would pull the
    /// merged pair apart).
    fn sliding_tie(&self) -> Option<(usize, usize)> {
        let n = self.n;
        let (up, down) = ((self.crest + 1) % n, (self.crest + n - 1) % n);
        let merged = |d: usize| self.collapsed.merges(d - 1);
        let (a, b) = (4 * up + 1, 4 * down + 1);
        (self.tie && up != down && !merged(a) && !merged(b)).then_some((a, b))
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
        Self::pinned_at(model, t).with_collapsed(&lost(t), &[])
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
    pub(super) fn symmetrized(&self, mut u: Vec<f64>) -> Vec<f64> {
        if let Some((a, b)) = self.sliding_tie() {
            let m = 0.5 * (u[a] + u[b]);
            u[a] = m;
            u[b] = m;
        }
        u
    }

    /// The objective's variables for a tissue (displacements from the lattice).
    pub fn variables(&self, t: &Tissue) -> Vec<f64> {
        Coordinates::to_lattice(self.box_length, &t.dofs)
    }

    /// The tissue of the objective's variables.
    pub fn tissue(&self, u: &[f64]) -> Tissue {
        Tissue {
            dofs: Coordinates::from_lattice(self.box_length, u),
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
    let h = crate::modes::harmonics(&t.basal_heights());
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
            .for_each_local_hessian(u, self.frame, |lh| block(lh.hess))
    }
    fn nonlocal(&self) -> Option<&dyn NonLocal> {
        self.model.spectral().map(|_| self as &dyn NonLocal)
    }
    /// x of b_j0 always (x translation); y of b_j0 too when the stroma does not
    /// hold the tissue's height (K = 0, or a half-space: y translation).
    fn pinned(&self) -> Vec<usize> {
        let j = 4 * self.crest;
        // on a half-space the uniform height is held in the Hessian operator
        // instead (NonLocal::apply): a pin at one vertex leaves the shift of all
        // the others nearly free in a long box (an eigenvalue ~1e-13 at N = 1e3)
        if self.y_free() && self.model.spectral().is_none() {
            vec![j, j + 1]
        } else {
            vec![j]
        }
    }
    /// The sliding tie, and both coordinates of each collapsed edge's vertices.
    fn ties(&self) -> Vec<(usize, usize)> {
        let mut t: Vec<(usize, usize)> = self.sliding_tie().into_iter().collect();
        t.extend(self.collapsed.ties());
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
        self.collapsed.max_force(g)
    }
    /// Stops at an accepted point where an edge not yet collapsed (nor reopened)
    /// is shorter than `COLLAPSE` (collapse.rs) of a cell width: the minimum lies at its
    /// collapse, a kink of the energy Newton cannot converge to.
    fn interrupt(&self, x: &[f64]) -> Option<String> {
        self.collapsed.at(&self.tissue(x), x)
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

impl NonLocal for TissueObjective<'_> {
    fn apply(&self, _x: &[f64], v: &[f64], out: &mut [f64]) {
        if let Some(sp) = self.model.spectral() {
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

    /// The cells: the chain is periodic and the stroma's kernel translation-invariant.
    fn sites(&self) -> Option<usize> {
        self.model.spectral().map(|_| self.n)
    }

    /// The stiffness of mode 2^level on each basal height: a Winkler foundation
    /// as stiff as the stroma at that wavelength.
    fn preconditioner_diagonal(&self, level: usize) -> Option<Vec<f64>> {
        let sp = self.model.spectral()?;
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
        self.model.coefficients().k_bar == 0.0
            && self.model.coefficients().k_fluid == 0.0
            && !matches!(self.model.params().stroma, crate::params::Stroma::Layer { .. }
                if self.model.params().stroma_modulus > 0.0)
    }
}
