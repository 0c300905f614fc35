//! The vertex-model energy (docs/model.md, "Energy"; paper, Materials and Methods):
//!
//! e = sum_i [ kA (A_i - a)^2 + (Gamma+Delta)/2 la_i + (Gamma-Delta)/2 lb_i + l_i
//!           + B/2 rho_i^-2 (lb_{i-1} + lb_i)/2 + K_bar/2 yb_i^2 lb_i + W_i ]
//!
//! with W_i the cell's bulk elastic energy when E > 0 ([`bulk`]).
//!
//! Each term lives in its own module, written once generic over the number
//! type ([`crate::numeric::Real`]): with `f64` it is the energy, with num-dual's dual numbers
//! it gives exact gradients and Hessians. [`Model::energy_gradient`] is the
//! hand-written analytic gradient, the fast path, tested against both.

pub(crate) mod area;
pub(crate) mod bending;
pub mod bulk;
pub(crate) mod disc;
pub(crate) mod environment;
mod hessian;
pub(crate) mod lumen;
mod ring;
pub(crate) mod stroma;
pub(crate) mod tension;

pub use disc::Disc;
pub(crate) use hessian::{dof_index, gather_into};
pub use ring::{RingModel, RingTerms};

use crate::error::Result;
use crate::geometry::{self, inverse_length};
use crate::numeric::Real;
use crate::params::Params;
use crate::tissue::Tissue;
use num_dual::Dual64;
use serde::Serialize;

/// The coefficients of the energy, derived once from validated [`Params`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// Apical tension (Gamma + Delta)/2.
    pub apical: f64,
    /// Basal tension (Gamma - Delta)/2.
    pub basal: f64,
    /// Area modulus kappa_A.
    pub area_modulus: f64,
    /// Preferred area a.
    pub cell_area: f64,
    /// BM bending rigidity B.
    pub bm_rigidity: f64,
    /// Stroma stiffness K_bar = K q1 (the elastic bed's K), per unit arc length.
    pub k_bar: f64,
    /// The fluid's K, per unit projected length (0 for the other stromas).
    pub k_fluid: f64,
    /// The cells' bulk element (None for E = 0).
    pub bulk: Option<bulk::CellStiffness>,
}

/// Energy per term, summed over the tissue.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Terms {
    /// kA (A_i - a)^2
    pub area: f64,
    /// (Gamma + Delta)/2 la_i
    pub apical: f64,
    /// (Gamma - Delta)/2 lb_i
    pub basal: f64,
    /// l_i
    pub lateral: f64,
    /// B/2 rho_i^-2 (lb_{i-1} + lb_i)/2
    pub bending: f64,
    /// K_bar/2 yb_i^2 lb_i
    pub stroma: f64,
    /// The cells' bulk elastic energy (0 for E = 0).
    pub bulk: f64,
}

impl Terms {
    /// Sum of all terms.
    pub fn total(&self) -> f64 {
        self.area + self.apical + self.basal + self.lateral + self.bending + self.stroma + self.bulk
    }
}

/// The discrete vertex model for one parameter set: energy, gradient, Hessian, load.
///
/// ```
/// use epiflex::{Model, Params, Tissue};
/// let p = Params::new(10);
/// let model = Model::new(&p).unwrap();
/// let t = Tissue::stress_free(&p).unwrap();
/// let mut g = vec![0.0; t.dofs.len()];
/// let e = model.energy_gradient(&t.dofs, t.box_length, &mut g);
/// assert!((e - model.energy(&t)).abs() < 1e-12);
/// assert!(g.iter().all(|x| x.abs() < 1e-10)); // the stress-free state is in equilibrium
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    params: Params,
    coef: Coefficients,
    /// The non-local stroma (half-space, layer); None for the Winkler one.
    spectral: Option<std::sync::Arc<stroma::Spectral>>,
}

/// The unwrapped stencil of site i: b_{i-1}, b_i, a_i, b_{i+1}, a_{i+1}.
#[derive(Clone, Copy)]
struct Site<D> {
    bp: [D; 2],
    b: [D; 2],
    a: [D; 2],
    bn: [D; 2],
    an: [D; 2],
}

/// How stored x coordinates map to positions. The energy depends only on
/// differences, so a neighbour j = i +- 1 of site i sits at x_j +- `step`, plus
/// +- `wrap` across the periodic seam.
///
/// - absolute positions (state files): step 0, wrap Lx;
/// - displacements u_k = x_k - k w from the lattice k w (the minimisers' variables):
///   step w = Lx/N, wrap 0. Displacements stay small, so their round-off does
///   not grow with the box (absolute coordinates floor the force at about
///   4 kA Lx eps: 4e-10 at N = 1e4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coordinates<D> {
    /// Shift of each neighbour.
    pub step: D,
    /// Extra shift across the seam.
    pub wrap: D,
}

impl<D: Real> Coordinates<D> {
    /// Absolute positions in a box of length `lx`.
    pub fn absolute(lx: D) -> Self {
        Coordinates {
            step: D::from(0.0),
            wrap: lx,
        }
    }
}

impl Coordinates<f64> {
    /// A closed chain, a ring: vertex N is vertex 0, no neighbour shifted.
    pub fn closed() -> Self {
        Coordinates {
            step: 0.0,
            wrap: 0.0,
        }
    }

    /// Displacements from the lattice of spacing lx / n.
    pub fn lattice(lx: f64, n: usize) -> Self {
        Coordinates {
            step: lx / n as f64,
            wrap: 0.0,
        }
    }

    /// Displacements u of absolute positions x (x components only).
    pub fn to_lattice(lx: f64, x: &[f64]) -> Vec<f64> {
        let w = lx / (x.len() / 4) as f64;
        x.iter()
            .enumerate()
            .map(|(k, v)| {
                if k % 2 == 0 {
                    v - (k / 4) as f64 * w
                } else {
                    *v
                }
            })
            .collect()
    }

    /// Absolute positions of displacements u.
    pub fn from_lattice(lx: f64, u: &[f64]) -> Vec<f64> {
        let w = lx / (u.len() / 4) as f64;
        u.iter()
            .enumerate()
            .map(|(k, v)| {
                if k % 2 == 0 {
                    v + (k / 4) as f64 * w
                } else {
                    *v
                }
            })
            .collect()
    }
}

/// Reads the stencil of site i from a flat dof slice, with the frame's shifts.
#[inline]
fn site<D: Real>(x: &[D], fr: Coordinates<D>, i: usize) -> Site<D> {
    let n = x.len() / 4;
    let ip = if i == 0 { n - 1 } else { i - 1 };
    let inx = if i + 1 == n { 0 } else { i + 1 };
    let sp = if i == 0 { -fr.step - fr.wrap } else { -fr.step };
    let sn = if i + 1 == n {
        fr.step + fr.wrap
    } else {
        fr.step
    };
    Site {
        bp: [x[4 * ip] + sp, x[4 * ip + 1]],
        b: [x[4 * i], x[4 * i + 1]],
        a: [x[4 * i + 2], x[4 * i + 3]],
        bn: [x[4 * inx] + sn, x[4 * inx + 1]],
        an: [x[4 * inx + 2] + sn, x[4 * inx + 3]],
    }
}

/// One site's share of the energy and of the gradient of b_{i-1} (x, y), edge i and
/// edge i+1 (bx, by, ax, ay each), and its basal edge for the next site.
struct SiteGrad {
    e: f64,
    gp: [f64; 2],
    gi: [f64; 4],
    gn: [f64; 4],
    next: ([f64; 2], [f64; 2]),
}

impl Coefficients {
    /// Coefficients of the energy for validated parameters.
    pub fn new(p: &Params) -> Self {
        Coefficients {
            apical: 0.5 * (p.gamma + p.delta),
            basal: 0.5 * (p.gamma - p.delta),
            area_modulus: p.area_modulus,
            cell_area: p.cell_area,
            bm_rigidity: p.bm_rigidity,
            k_bar: p.winkler_k_bar(),
            k_fluid: p.fluid_k(),
            bulk: bulk::CellStiffness::of(p),
        }
    }

    /// The seven terms of site i, generic: cell i's area, apical, basal and
    /// stroma terms, lateral edge i, BM bending at basal vertex i and cell i's
    /// bulk elasticity.
    #[inline]
    fn site_terms<D: Real>(&self, s: &Site<D>) -> [D; 7] {
        let area = area::area_energy(
            self.area_modulus,
            self.cell_area,
            geometry::cell_area(s.b, s.bn, s.an, s.a),
        );
        let apical = tension::tension_energy(self.apical, s.a, s.an);
        let basal = tension::tension_energy(self.basal, s.b, s.bn);
        let lateral = geometry::length(s.b, s.a);
        let bending = if self.bm_rigidity != 0.0 {
            bending::bending_energy(self.bm_rigidity, s.bp, s.b, s.bn)
        } else {
            D::from(0.0)
        };
        let mut stroma = if self.k_bar != 0.0 {
            stroma::stroma_energy(self.k_bar, s.b, s.bn)
        } else {
            D::from(0.0)
        };
        if self.k_fluid != 0.0 {
            stroma += stroma::fluid_energy(self.k_fluid, s.b, s.bn);
        }
        let bulk = match &self.bulk {
            Some(k) => k.energy([s.b, s.bn, s.an, s.a]),
            None => D::from(0.0),
        };
        [area, apical, basal, lateral, bending, stroma, bulk]
    }

    /// Total energy of a dof vector, generic over the number type.
    pub fn total<D: Real>(&self, x: &[D], lx: D) -> D {
        self.total_in(x, Coordinates::absolute(lx))
    }

    /// Total energy of stored coordinates in a frame.
    pub fn total_in<D: Real>(&self, x: &[D], fr: Coordinates<D>) -> D {
        let mut e = D::from(0.0);
        for i in 0..x.len() / 4 {
            for t in self.site_terms(&site(x, fr, i)) {
                e += t;
            }
        }
        e
    }
}

impl Model {
    /// Validates the parameters and derives the energy coefficients.
    pub fn new(p: &Params) -> Result<Self> {
        p.validate()?;
        Ok(Model {
            params: *p,
            coef: Coefficients::new(p),
            spectral: p
                .spectral_stroma()
                .map(|k| std::sync::Arc::new(stroma::Spectral::new(k))),
        })
    }

    /// The validated parameters it was made from (fixed: a model at other
    /// parameters is another [`Model::new`]).
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The energy's coefficients, derived from the parameters.
    pub fn coefficients(&self) -> &Coefficients {
        &self.coef
    }

    /// The non-local stroma term (half-space, layer with K > 0); None for the
    /// Winkler stroma, a local term of the cells.
    pub(crate) fn spectral(&self) -> Option<&stroma::Spectral> {
        self.spectral.as_deref()
    }

    /// Checks that a tissue belongs to this model (same N, finite coordinates).
    pub fn check(&self, t: &Tissue) -> Result<()> {
        t.check()?;
        if t.n_cells() != self.params.n_cells {
            return Err(crate::error::Error::state(format!(
                "tissue has {} cells but the parameters say n_cells = {}",
                t.n_cells(),
                self.params.n_cells
            )));
        }
        Ok(())
    }

    /// Checks that a tissue is a valid state of this model: the right N, finite
    /// coordinates, no inverted cell and no self-contact
    /// ([`Model::geometry_problem`]), a finite energy and force. The error says
    /// what is wrong and where. Coincident vertices (a triangular cell's vanished
    /// edge) are valid, but where the BM bends.
    pub fn check_state(&self, t: &Tissue) -> Result<()> {
        self.check(t)?;
        if let Some(problem) = self.geometry_problem(t) {
            return Err(crate::error::Error::state(problem));
        }
        let mut g = vec![0.0; t.dofs.len()];
        let e = self.energy_gradient(&t.dofs, t.box_length, &mut g);
        if !e.is_finite() || g.iter().any(|v| !v.is_finite()) {
            let (k, v) = t.dofs.iter().enumerate().fold((0, 0.0f64), |b, (k, &v)| {
                if v.abs() > b.1.abs() { (k, v) } else { b }
            });
            let what = ["x of basal", "y of basal", "x of apical", "y of apical"][k % 4];
            return Err(crate::error::Error::state(format!(
                "the energy or force is not finite; the largest coordinate is {what} vertex {} = {v:e}",
                k / 4
            )));
        }
        Ok(())
    }

    /// What makes `t` an invalid shape for this model
    /// ([`crate::contact::geometry_problem`], and a vanished basal edge where the
    /// BM bends: its curvature is undefined).
    pub fn geometry_problem(&self, t: &Tissue) -> Option<String> {
        if let Some(p) = crate::contact::geometry_problem(t) {
            return Some(p);
        }
        if self.coef.bm_rigidity != 0.0 {
            let w = t.box_length / t.n_cells() as f64;
            if let Some(i) = t.basal_lengths().iter().position(|&l| l <= 1e-9 * w) {
                return Some(format!(
                    "basal edge {i} has vanished (length {:.1e}): the BM's bending energy (B > 0) is \
                     undefined at a basal vertex pair",
                    t.basal_lengths()[i]
                ));
            }
        }
        None
    }

    /// Total energy.
    pub fn energy(&self, t: &Tissue) -> f64 {
        self.coef.total(&t.dofs, t.box_length) + self.spectral_energy(&t.dofs, t.box_length)
    }

    /// The non-local stroma's energy of stored coordinates (0 without one).
    pub fn spectral_energy(&self, x: &[f64], lx: f64) -> f64 {
        match &self.spectral {
            Some(s) => {
                let yb: Vec<f64> = x.chunks_exact(4).map(|c| c[1]).collect();
                s.energy_gradient(lx, &yb, None)
            }
            None => 0.0,
        }
    }

    /// Energy per term.
    pub fn terms(&self, t: &Tissue) -> Terms {
        let mut terms = self.local_terms_in(&t.dofs, Coordinates::absolute(t.box_length));
        terms.stroma += self.spectral_energy(&t.dofs, t.box_length);
        terms
    }

    /// The local terms of stored coordinates in a frame (the non-local stroma left out).
    pub fn local_terms_in(&self, x: &[f64], fr: Coordinates<f64>) -> Terms {
        let mut s = [0.0; 7];
        for i in 0..x.len() / 4 {
            for (acc, v) in s.iter_mut().zip(self.coef.site_terms(&site(x, fr, i))) {
                *acc += v;
            }
        }
        Terms {
            area: s[0],
            apical: s[1],
            basal: s[2],
            lateral: s[3],
            bending: s[4],
            stroma: s[5],
            bulk: s[6],
        }
    }

    /// Energy and its analytic gradient (the fast path); `g` must have the length of `x`.
    ///
    /// One pass over the sites; each basal edge is measured once and reused by
    /// the tension, stroma and both bending terms that share it. Interior sites
    /// read and write fixed 12-dof windows (one bounds check, no image shifts):
    /// per-element bounds checks and wrap branches cost twice the arithmetic.
    pub fn energy_gradient(&self, x: &[f64], lx: f64, g: &mut [f64]) -> f64 {
        self.energy_gradient_in(x, Coordinates::absolute(lx), g)
    }

    /// [`Model::energy_gradient`] of stored coordinates in a frame.
    pub fn energy_gradient_in(&self, x: &[f64], fr: Coordinates<f64>, g: &mut [f64]) -> f64 {
        self.energy_delta_gradient_in(x, fr, g, 0.0)
    }

    /// The energy relative to `per_site` a site, sum_i (e_i - per_site), and its
    /// gradient. With `per_site` the flat state's energy a site, this is E - E_flat
    /// computed as a sum of small per-site differences, compensated (Neumaier), so
    /// that energy differences far below the round-off of E itself stay resolved.
    pub fn energy_delta_gradient_in(
        &self,
        x: &[f64],
        fr: Coordinates<f64>,
        g: &mut [f64],
        per_site: f64,
    ) -> f64 {
        assert_eq!(x.len(), g.len());
        let mut sum = Neumaier::default();
        let n = x.len() / 4;
        g.fill(0.0);
        // basal edge i-1 for i = 0: b_0 - (b_{N-1} - (Lx, 0))
        let s0 = site(x, fr, 0);
        let u0 = [s0.b[0] - s0.bp[0], s0.b[1] - s0.bp[1]];
        let l0 = (u0[0] * u0[0] + u0[1] * u0[1]).sqrt();
        let mut prev = (u0, [l0, inverse_length(l0)]);
        let add = |g: &mut [f64], i: usize, r: &SiteGrad| {
            let ip = if i == 0 { n - 1 } else { i - 1 };
            let inx = if i + 1 == n { 0 } else { i + 1 };
            g[4 * ip] += r.gp[0];
            g[4 * ip + 1] += r.gp[1];
            for k in 0..4 {
                g[4 * i + k] += r.gi[k];
                g[4 * inx + k] += r.gn[k];
            }
        };
        // site 0, the interior sites (no image shifts, one bounds check each), site N-1
        let r = self.site_grad(&s0, prev);
        sum.add(r.e - per_site);
        prev = r.next;
        add(g, 0, &r);
        for i in 1..n - 1 {
            let w: &[f64; 12] = x[4 * (i - 1)..4 * (i + 2)].try_into().expect("12 dofs");
            let d = fr.step;
            let s = Site {
                bp: [w[0] - d, w[1]],
                b: [w[4], w[5]],
                a: [w[6], w[7]],
                bn: [w[8] + d, w[9]],
                an: [w[10] + d, w[11]],
            };
            let r = self.site_grad(&s, prev);
            sum.add(r.e - per_site);
            prev = r.next;
            let d: &mut [f64; 12] = (&mut g[4 * (i - 1)..4 * (i + 2)])
                .try_into()
                .expect("12 dofs");
            d[0] += r.gp[0];
            d[1] += r.gp[1];
            for k in 0..4 {
                d[4 + k] += r.gi[k];
                d[8 + k] += r.gn[k];
            }
        }
        let r = self.site_grad(&site(x, fr, n - 1), prev);
        sum.add(r.e - per_site);
        add(g, n - 1, &r);
        if let Some(sp) = &self.spectral {
            // the flat state's basal heights are 0: E_s is already a difference
            let yb: Vec<f64> = x.chunks_exact(4).map(|c| c[1]).collect();
            let mut gy = vec![0.0; n];
            let lx = fr.step * n as f64 + fr.wrap;
            sum.add(sp.energy_gradient(lx, &yb, Some(&mut gy)));
            for (j, v) in gy.iter().enumerate() {
                g[4 * j + 1] += v;
            }
        }
        sum.value()
    }

    /// Energy and gradient contributions of one site; `prev` is basal edge i-1
    /// (vector, [length, 1/length]), reused from the previous site.
    #[inline(always)]
    fn site_grad(&self, s: &Site<f64>, prev: ([f64; 2], [f64; 2])) -> SiteGrad {
        let c = &self.coef;
        let (u_prev, l_prev) = prev;
        let (area, da) = area::cell_area_grad(s.b, s.bn, s.an, s.a);
        let dev = area - c.cell_area;
        let mut e = c.area_modulus * dev * dev;
        let f = 2.0 * c.area_modulus * dev;
        // apical, basal and lateral edges side by side: their square roots and
        // inverses compile to packed instructions
        let va = [s.an[0] - s.a[0], s.an[1] - s.a[1]];
        let v = [s.bn[0] - s.b[0], s.bn[1] - s.b[1]];
        let vl = [s.a[0] - s.b[0], s.a[1] - s.b[1]];
        let sq = [
            va[0] * va[0] + va[1] * va[1],
            v[0] * v[0] + v[1] * v[1],
            vl[0] * vl[0] + vl[1] * vl[1],
            1.0,
        ];
        let len = sq.map(f64::sqrt);
        let inv = len.map(inverse_length);
        let (la, lb, ll, inv_lb) = (len[0], len[1], len[2], inv[1]);
        let ua = [va[0] * inv[0], va[1] * inv[0]];
        let ub = [v[0] * inv_lb, v[1] * inv_lb];
        let ul = [vl[0] * inv[2], vl[1] * inv[2]];
        e += c.apical * la + c.basal * lb + ll;
        let mut gb = [0.0; 2]; // extra gradient on b_i from the stroma
        let mut tb = c.basal; // coefficient of the basal edge's unit vector
        if c.k_bar != 0.0 {
            let y = s.b[1];
            let half = 0.5 * c.k_bar * y * y;
            e += half * lb;
            tb += half;
            gb[1] += c.k_bar * y * lb;
        }
        // the fluid: K/2 y^2 (x_{i+1} - x_i), v = b_{i+1} - b_i unwrapped
        let mut gf = 0.0; // its gradient on x_{i+1} (minus that on x_i)
        if c.k_fluid != 0.0 {
            let y = s.b[1];
            let half = 0.5 * c.k_fluid * y * y;
            e += half * v[0];
            gf = half;
            gb[0] -= half;
            gb[1] += c.k_fluid * y * v[0];
        }
        let mut gi = [0.0; 4];
        let mut gn = [0.0; 4];
        for k in 0..2 {
            gi[k] = f * da[0][k] - tb * ub[k] - ul[k] + gb[k];
            gn[k] = f * da[1][k] + tb * ub[k];
            gn[2 + k] = f * da[2][k] + c.apical * ua[k];
            gi[2 + k] = f * da[3][k] - c.apical * ua[k] + ul[k];
        }
        gn[0] += gf;
        if let Some(k) = &c.bulk {
            let (eb, gb) = k.energy_gradient(&[s.b, s.bn, s.an, s.a]);
            e += eb;
            for q in 0..2 {
                gi[q] += gb[0][q];
                gn[q] += gb[1][q];
                gn[2 + q] += gb[2][q];
                gi[2 + q] += gb[3][q];
            }
        }
        let mut gp = [0.0; 2];
        if c.bm_rigidity != 0.0 {
            let (eb, gu, gv) =
                bending::bending_grad_edges(c.bm_rigidity, u_prev, l_prev, v, [lb, inv_lb]);
            e += eb;
            for k in 0..2 {
                gp[k] = -gu[k];
                gi[k] += gu[k] - gv[k];
                gn[k] += gv[k];
            }
        }
        SiteGrad {
            e,
            gp,
            gi,
            gn,
            next: (v, [lb, inv_lb]),
        }
    }

    /// In-plane load mu = -dE/dLx under an affine stretch of the box (x -> x (1+s),
    /// Lx -> Lx (1+s)); at equilibrium this is the total derivative (docs/model.md, "Stress-free reference and strain").
    pub fn load(&self, t: &Tissue) -> f64 {
        let s = Dual64::from(0.0).derivative();
        let scale = s + 1.0;
        let x: Vec<Dual64> = t
            .dofs
            .iter()
            .enumerate()
            .map(|(k, &v)| {
                if k % 2 == 0 {
                    scale * v
                } else {
                    Dual64::from(v)
                }
            })
            .collect();
        let e = self.coef.total(&x, scale * t.box_length);
        // the non-local stroma is proportional to Lx at fixed heights: dE_s/dLx = E_s / Lx
        -e.eps / t.box_length - self.spectral_energy(&t.dofs, t.box_length) / t.box_length
    }

    /// The flat state with the area term relaxed in the same box as `t`.
    pub fn flat_like(&self, t: &Tissue) -> Tissue {
        Tissue::flat_in_box(&self.params, t.box_length)
    }
}

/// Neumaier's compensated sum (Kahan's, also exact when a term exceeds the sum).
#[derive(Debug, Default, Clone, Copy)]
pub struct Neumaier {
    sum: f64,
    comp: f64,
}

impl Neumaier {
    /// Adds a term.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        self.comp += if self.sum.abs() >= x.abs() {
            (self.sum - t) + x
        } else {
            (x - t) + self.sum
        };
        self.sum = t;
    }

    /// The sum.
    pub fn value(&self) -> f64 {
        self.sum + self.comp
    }
}

/// Largest per-vertex force |F_v| = |(g_x, g_y)| over all vertices of a gradient.
pub fn max_force(g: &[f64]) -> f64 {
    g.chunks_exact(2)
        .map(|v| v[0].hypot(v[1]))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests;
