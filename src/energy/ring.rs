//! The energy of a ring (docs/model.md, "Rings"): the strip's cell terms on a
//! closed chain ([`Coordinates::closed`]) and the lumen's pressure term.

use super::disc::Disc;
use super::{Coordinates, Model, Terms, dof_index, environment, lumen};
use crate::error::{Error, Result};
use crate::params::RingParams;
use crate::ring::{Ring, lumen_surface};
use crate::theory::ring::rest_radius;
use crate::tissue::{BX, BY};
use nalgebra::SVector;
use num_dual::{Dual2SVec64, hessian};
use serde::Serialize;

/// The energy of a ring per term.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RingTerms {
    /// The cells' terms, as on the strip (no stroma: 0).
    #[serde(flatten)]
    pub cells: Terms,
    /// -P A_lumen.
    pub lumen: f64,
    /// The environment's: Winkler's (k/4) [(|b_i| - R_s)^2 + (|b_{i+1}| - R_s)^2] lb_i,
    /// or the elastic continuum's (L / 2N^2) sum_n k_n |rhat_n|^2.
    pub environment: f64,
}

impl RingTerms {
    /// Sum of all terms.
    pub fn total(&self) -> f64 {
        self.cells.total() + self.lumen + self.environment
    }
}

/// The vertex model of a ring for one parameter set: energy, gradient, Hessian.
///
/// ```
/// use epiflex::energy::RingModel;
/// use epiflex::params::{Apical, RingParams};
/// use epiflex::ring::Ring;
/// use epiflex::Params;
/// let r = RingParams::new(Params::new(20), Apical::Inside);
/// let model = RingModel::new(&r).unwrap();
/// let ring = Ring::stress_free(&r).unwrap();
/// let mut g = vec![0.0; ring.dofs.len()];
/// let e = model.energy_gradient(&ring.dofs, &mut g);
/// assert!((e - model.energy(&ring)).abs() < 1e-12);
/// assert!(g.iter().all(|v| v.abs() < 1e-9)); // the circle of least energy is in equilibrium
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RingModel {
    cells: Model,
    ring: RingParams,
    /// The environment's rest radius R_s (0 without one).
    rest: f64,
    /// The elastic environment, non-local (none for Winkler springs).
    disc: Option<Disc>,
}

impl RingModel {
    /// Validates the ring's parameters ([`RingParams::validate`]).
    pub fn new(r: &RingParams) -> Result<Self> {
        r.validate()?;
        let rest = rest_radius(r)?;
        Ok(RingModel {
            cells: Model::new(&r.cells)?,
            ring: *r,
            rest,
            disc: r.elastic_environment().then(|| Disc::new(r, rest)),
        })
    }

    /// The elastic environment, a non-local term (none with Winkler springs or
    /// without an environment): its Hessian is left out of
    /// [`RingModel::hessian_entries`] and applied by [`Disc::apply`].
    pub fn disc(&self) -> Option<&Disc> {
        self.disc.as_ref()
    }

    /// The parameters.
    pub fn params(&self) -> &RingParams {
        &self.ring
    }

    /// The environment's rest radius R_s = (1 - strain) R_b* (0 without one).
    pub fn rest_radius(&self) -> f64 {
        self.rest
    }

    /// The cells' model (the strip's terms).
    pub fn cells(&self) -> &Model {
        &self.cells
    }

    fn inner(&self) -> (usize, f64) {
        (lumen_surface(self.ring.apical), self.ring.apical.sign())
    }

    /// Checks that `r` is a state of this model: [`Ring::check`] (upright cells,
    /// a basal surface that closes once, a lumen), its N and orientation, no
    /// self-contact, no vanished basal edge where the BM bends, a finite energy.
    pub fn check_state(&self, r: &Ring) -> Result<()> {
        r.check()?;
        let p = &self.ring;
        if r.n_cells() != p.cells.n_cells || r.apical != p.apical {
            return Err(Error::state(format!(
                "the ring has {} cells with apical {}, the parameters {} with apical {}",
                r.n_cells(),
                r.apical.name(),
                p.cells.n_cells,
                p.apical.name()
            )));
        }
        if let Some(c) = crate::contact::ring_contacts(&r.dofs, 1).first() {
            return Err(Error::state(format!("self-contact: {c}")));
        }
        if p.cells.bm_rigidity != 0.0 {
            let lengths = self
                .each_basal_edge(&r.dofs)
                .map(|(_, a, b)| (b[0] - a[0]).hypot(b[1] - a[1]));
            if let Some((i, l)) = lengths.enumerate().find(|&(_, l)| l <= 1e-9) {
                return Err(Error::state(format!(
                    "basal edge {i} has vanished (length {l:.1e}): the BM's bending energy (B > 0) \
                     is undefined there"
                )));
            }
        }
        let mut g = vec![0.0; r.dofs.len()];
        let e = self.energy_gradient(&r.dofs, &mut g);
        if !e.is_finite() || g.iter().any(|v| !v.is_finite()) {
            return Err(Error::state(
                "the energy or force is not finite".to_string(),
            ));
        }
        Ok(())
    }

    /// Total energy of a ring.
    pub fn energy(&self, r: &Ring) -> f64 {
        self.terms(r).total()
    }

    /// Energy per term.
    pub fn terms(&self, r: &Ring) -> RingTerms {
        let (off, orientation) = self.inner();
        RingTerms {
            cells: self.cells.local_terms_in(&r.dofs, Coordinates::closed()),
            lumen: lumen::lumen_energy(self.ring.lumen_pressure, &r.dofs, off, orientation),
            environment: match &self.disc {
                Some(d) => d.energy_gradient(&r.dofs, None),
                None => self
                    .each_basal_edge(&r.dofs)
                    .map(|(_, b0, b1)| {
                        environment::environment_energy(
                            self.ring.environment_stiffness,
                            self.rest,
                            b0,
                            b1,
                        )
                    })
                    .sum(),
            },
        }
    }

    /// Energy and its analytic gradient (written into `g`, the length of `x`).
    pub fn energy_gradient(&self, x: &[f64], g: &mut [f64]) -> f64 {
        let (off, orientation) = self.inner();
        let mut e = self.cells.energy_gradient_in(x, Coordinates::closed(), g);
        e += lumen::lumen_grad(self.ring.lumen_pressure, x, off, orientation, g);
        let k = self.ring.environment_stiffness;
        if let Some(d) = &self.disc {
            e += d.energy_gradient(x, Some(g));
        } else if k != 0.0 {
            let n = x.len() / 4;
            for (i, b0, b1) in self.each_basal_edge(x) {
                let (ei, [g0, g1]) = environment::environment_grad(k, self.rest, b0, b1);
                let j = (i + 1) % n;
                e += ei;
                for c in 0..2 {
                    g[4 * i + c] += g0[c];
                    g[4 * j + c] += g1[c];
                }
            }
        }
        e
    }

    /// Each basal edge (i, b_i, b_{i+1}).
    fn each_basal_edge<'a>(
        &self,
        x: &'a [f64],
    ) -> impl Iterator<Item = (usize, [f64; 2], [f64; 2])> + 'a {
        let n = x.len() / 4;
        (0..n).map(move |i| {
            let j = (i + 1) % n;
            (i, [x[4 * i], x[4 * i + 1]], [x[4 * j], x[4 * j + 1]])
        })
    }

    /// The environment's local Hessian of basal edge (b0, b1), variables
    /// (b0x, b0y, b1x, b1y), by dual numbers (exact); zero without Winkler springs.
    fn environment_hessian(&self, b0: [f64; 2], b1: [f64; 2]) -> nalgebra::SMatrix<f64, 4, 4> {
        let k = self.ring.environment_stiffness;
        if k == 0.0 || self.disc.is_some() {
            return nalgebra::SMatrix::zeros();
        }
        let rest = self.rest;
        hessian(
            |v: SVector<Dual2SVec64<4>, 4>| {
                environment::environment_energy(k, rest, [v[0], v[1]], [v[2], v[3]])
            },
            &SVector::from([b0[0], b0[1], b1[0], b1[1]]),
        )
        .2
    }

    /// The ring's own local pieces of site i beyond the cells' ([`Model::for_site`]):
    /// the lumen's pair of edges i and i+1 and the environment's basal edge i,
    /// each as its variables (lateral-edge offset from i, component) and its
    /// 4x4 Hessian; zeros too where P = 0 or k = 0, so the pattern does not
    /// depend on the values. The sparse Hessian and the Bloch blocks both read them.
    pub fn for_site_ring_pieces(
        &self,
        x: &[f64],
        i: usize,
        f: &mut impl FnMut(&[(isize, usize); 4], &nalgebra::Matrix4<f64>),
    ) {
        let (off, orientation) = self.inner();
        let pair = [(0, off), (0, off + 1), (1, off), (1, off + 1)];
        f(
            &pair,
            &lumen::lumen_pair_hessian(self.ring.lumen_pressure, orientation),
        );
        let n = x.len() / 4;
        let j = (i + 1) % n;
        let (b0, b1) = ([x[4 * i], x[4 * i + 1]], [x[4 * j], x[4 * j + 1]]);
        let basal = [(0, BX), (0, BY), (1, BX), (1, BY)];
        f(&basal, &self.environment_hessian(b0, b1));
    }

    /// The lumen's area at x.
    pub fn lumen_area_of(&self, x: &[f64]) -> f64 {
        let (off, orientation) = self.inner();
        // -P A with P = -1 is +A
        lumen::lumen_energy(-1.0, x, off, orientation)
    }

    /// Adds the gradient of -P A_lumen at the pressure `pressure` (a fixed lumen
    /// area's multiplier, docs/model.md, "A fixed lumen") to `g`.
    pub fn add_lumen_gradient(&self, x: &[f64], pressure: f64, g: &mut [f64]) {
        let (off, orientation) = self.inner();
        lumen::lumen_grad(pressure, x, off, orientation, g);
    }

    /// The Hessian entries of -P A_lumen alone at the pressure `pressure` (the
    /// constraint's multiplier), in an order fixed by N; they do not depend on x.
    pub fn lumen_hessian_entries(
        &self,
        n: usize,
        pressure: f64,
        mut put: impl FnMut(usize, usize, f64),
    ) {
        let (off, orientation) = self.inner();
        let pair = [(0, off), (0, off + 1), (1, off), (1, off + 1)];
        let h = lumen::lumen_pair_hessian(pressure, orientation);
        for i in 0..n {
            for (r, &vr) in pair.iter().enumerate() {
                for (c, &vc) in pair.iter().enumerate() {
                    put(dof_index(n, i, vr), dof_index(n, i, vc), h[(r, c)]);
                }
            }
        }
    }

    /// Every contribution (row, column, value) of the exact Hessian, both orders
    /// off the diagonal, in an order fixed by N; without the elastic
    /// environment's dense part ([`RingModel::disc`]).
    pub fn hessian_entries(&self, x: &[f64], mut put: impl FnMut(usize, usize, f64)) {
        self.cells
            .hessian_entries_in(x, Coordinates::closed(), &mut put);
        let n = x.len() / 4;
        for i in 0..n {
            self.for_site_ring_pieces(x, i, &mut |vars, h| {
                for (r, &vr) in vars.iter().enumerate() {
                    for (c, &vc) in vars.iter().enumerate() {
                        put(dof_index(n, i, vr), dof_index(n, i, vc), h[(r, c)]);
                    }
                }
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Apical, Params};
    use proptest::prelude::*;

    /// A ring's parameters inside the valid range: sin(pi/N) (Gamma + sigma Delta) < 1.
    fn ring_strategy() -> impl Strategy<Value = RingParams> {
        (
            16usize..40,
            1.0..4.0f64,
            -1.0..1.0f64,
            0.0..1.0f64,
            -0.5..0.5f64,
            prop::bool::ANY,
            0.0..0.5f64,
            -0.05..0.05f64,
            prop::bool::ANY,
        )
            .prop_map(|(n, gamma, delta, b, pressure, inside, k, eps, elastic)| {
                RingParams {
                    cells: Params {
                        gamma,
                        delta,
                        bm_rigidity: b,
                        strain: if k > 0.1 { eps } else { 0.0 },
                        ..Params::new(n)
                    },
                    apical: if inside {
                        Apical::Inside
                    } else {
                        Apical::Outside
                    },
                    lumen_pressure: pressure,
                    // an environment in most cases, none in a fifth
                    environment_stiffness: if k > 0.1 { k } else { 0.0 },
                    lumen_area: None,
                    // Winkler springs or, in half the cases, an elastic continuum
                    environment_model: if elastic && k > 0.1 {
                        crate::params::EnvironmentModel::Elastic
                    } else {
                        crate::params::EnvironmentModel::Winkler
                    },
                    environment_poisson: (elastic && k > 0.1).then_some(0.1 + 0.7 * k),
                }
            })
    }

    fn random_ring(r: &RingParams, seed: u64) -> Ring {
        // the incompressible closed form: a circle at every pressure
        let circle = crate::theory::ring::incompressible_radii(r);
        Ring::circle(circle, r.cells.n_cells, r.apical)
            .with_mode(0.1, 2)
            .with_noise(0.05, seed)
    }

    fn energy_of(model: &RingModel, x: &[f64]) -> f64 {
        model.energy(&Ring {
            dofs: x.to_vec(),
            apical: model.params().apical,
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]

        #[test]
        fn the_gradient_is_the_energy_s_central_differences(r in ring_strategy(), seed in 0u64..1000) {
            let model = RingModel::new(&r).unwrap();
            let ring = random_ring(&r, seed);
            let mut g = vec![0.0; ring.dofs.len()];
            let e = model.energy_gradient(&ring.dofs, &mut g);
            prop_assert!((e - model.energy(&ring)).abs() <= 1e-11 * e.abs().max(1.0));
            let h = 1e-6;
            for k in 0..ring.dofs.len() {
                let (mut p, mut m) = (ring.dofs.clone(), ring.dofs.clone());
                p[k] += h;
                m[k] -= h;
                let fd = (energy_of(&model, &p) - energy_of(&model, &m)) / (2.0 * h);
                // central differences: O(h^2) truncation, O(eps E / h) round-off
                prop_assert!((fd - g[k]).abs() <= 1e-6 * (1.0 + g[k].abs()), "dof {k}: {fd} vs {}", g[k]);
            }
        }

        #[test]
        fn the_hessian_is_the_gradient_s_central_differences(r in ring_strategy(), seed in 0u64..1000) {
            let model = RingModel::new(&r).unwrap();
            let ring = random_ring(&r, seed);
            let n = ring.dofs.len();
            let mut hess = vec![0.0; n * n];
            model.hessian_entries(&ring.dofs, |i, j, v| hess[i * n + j] += v);
            if let Some(d) = model.disc() {
                d.dense_entries(&ring.dofs, |i, j, v| hess[i * n + j] += v);
            }
            let h = 1e-6;
            for k in 0..n {
                let (mut p, mut m) = (ring.dofs.clone(), ring.dofs.clone());
                p[k] += h;
                m[k] -= h;
                let (mut gp, mut gm) = (vec![0.0; n], vec![0.0; n]);
                model.energy_gradient(&p, &mut gp);
                model.energy_gradient(&m, &mut gm);
                for i in 0..n {
                    let fd = (gp[i] - gm[i]) / (2.0 * h);
                    let v = hess[i * n + k];
                    prop_assert!((fd - v).abs() <= 1e-5 * (1.0 + v.abs()), "({i}, {k}): {fd} vs {v}");
                }
            }
        }
    }

    #[test]
    fn rigid_motions_cost_nothing_and_pressure_pays_for_the_lumen() {
        let r = RingParams {
            lumen_pressure: 0.3,
            ..RingParams::new(Params::new(20), Apical::Outside)
        };
        let model = RingModel::new(&r).unwrap();
        let ring = random_ring(&r, 7);
        let e = model.energy(&ring);
        let (s, c) = 0.7f64.sin_cos();
        let moved: Vec<f64> = ring
            .dofs
            .chunks_exact(2)
            .flat_map(|p| [c * p[0] - s * p[1] + 3.0, s * p[0] + c * p[1] - 1.0])
            .collect();
        assert!((energy_of(&model, &moved) - e).abs() < 1e-11 * e.abs());
        let t = model.terms(&ring);
        assert!((t.lumen + 0.3 * ring.lumen_area()).abs() < 1e-12);
        assert_eq!(t.cells.stroma, 0.0);
    }
}
