//! The circular ring (docs/model.md, "The stress-free ring"): N cells as
//! isosceles trapezoids between a basal circle of radius R_b and an apical one
//! of radius R_a, their vertices at the angles 2 pi i / N. In closed form where
//! the cells are incompressible, without BM and lumen pressure; by a Newton
//! iteration in (R_a, R_b) otherwise.

use crate::error::{Error, Result};
use crate::numeric::Real;
use crate::params::{Apical, RingParams};
use crate::schema::Columns;
use nalgebra::SVector;
use num_dual::{Dual2SVec64, hessian};
use serde::Serialize;
use std::f64::consts::PI;

/// The radii of a circular ring's vertices.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Columns)]
pub struct RingRadii {
    /// Radius of the basal vertices.
    pub basal: f64,
    /// Radius of the apical vertices.
    pub apical: f64,
}

impl RingRadii {
    /// The radii of a ring whose inner (lumen's) surface has the radius `inner`
    /// and outer surface `outer`, with the apical side `apical`.
    pub fn of_sides(apical: Apical, inner: f64, outer: f64) -> RingRadii {
        match apical {
            Apical::Inside => RingRadii {
                basal: outer,
                apical: inner,
            },
            Apical::Outside => RingRadii {
                basal: inner,
                apical: outer,
            },
        }
    }

    /// The radius of the surface that lines the lumen.
    pub fn inner(&self) -> f64 {
        self.basal.min(self.apical)
    }

    /// Lateral length |R_a - R_b| (the cells' thickness along the radius).
    pub fn thickness(&self) -> f64 {
        (self.apical - self.basal).abs()
    }
}

/// The stress-free circle of incompressible cells (kappa_A -> infinity), B = 0,
/// P = 0 (docs/model.md, "The stress-free ring"): with s = sin(pi/N), c = cos(pi/N)
/// and sigma = +1 (apical inside) or -1 (outside), the thickness
///
///   u = |R_a - R_b| = sqrt(Gamma a / (c (1 - sigma s Delta)))
///
/// and R_a + R_b = a / (s c u); the inner radius is positive while
/// s (Gamma + sigma Delta) < 1 ([`RingParams::validate`]). N -> infinity gives the
/// strip's stress-free height sqrt(Gamma a).
///
/// ```
/// use epiflex::params::{Apical, RingParams};
/// use epiflex::theory::ring::incompressible_radii;
/// use epiflex::Params;
/// let r = incompressible_radii(&RingParams::new(Params::new(2000), Apical::Inside));
/// assert!((r.thickness() - 2.0).abs() < 1e-5); // the strip's sqrt(Gamma)
/// assert!(r.apical < r.basal);
/// ```
pub fn incompressible_radii(r: &RingParams) -> RingRadii {
    let p = &r.cells;
    let (s, c) = (PI / p.n_cells as f64).sin_cos();
    let sigma = r.apical.sign();
    let u = (p.gamma * p.cell_area / (c * (1.0 - sigma * s * p.delta))).sqrt();
    let sum = p.cell_area / (s * c * u);
    RingRadii::of_sides(r.apical, 0.5 * (sum - u), 0.5 * (sum + u))
}

/// The rest radius R_s = (1 - strain) R_b* of a ring's environment, R_b* the
/// basal radius of its stress-free circle; 0 without an environment.
pub fn rest_radius(r: &RingParams) -> Result<f64> {
    if r.environment_stiffness == 0.0 {
        return Ok(0.0);
    }
    Ok((1.0 - r.cells.strain) * circle_radii(&r.stress_free())?.basal)
}

/// The energy of one cell of the circular ring with radii (R_a, R_b), the
/// lumen's share -P A_lumen / N and the environment's (rest radius `rest`)
/// included (docs/model.md, "The stress-free ring"):
///
///   e = kA (A - a)^2 + 2 s (Gamma_a R_a + Gamma_b R_b) + |R_a - R_b|
///       + B s / (c^2 R_b) - P s c R_in^2 + k s R_b (R_b - R_s)^2,
///   A = s c |R_a^2 - R_b^2|,
///
/// the bending term being the model's B/2 rho^-2 lb with rho = R_b c, the circle
/// through the basal edges' midpoints, and the environment's (k/2) (r - R_s)^2 lb
/// (Winkler's), or pi R_s k_0 (R_b - R_s)^2 / N for an elastic continuum (its
/// breathing mode's stiffness k_0, [`super::disc::disc_stiffness`]).
pub fn cell_energy<D: Real>(r: &RingParams, rest: f64, apical: D, basal: D) -> D {
    let p = &r.cells;
    let (s, c) = (PI / p.n_cells as f64).sin_cos();
    let sigma = r.apical.sign();
    // the orientation's sign keeps the expressions smooth: sigma (R_b - R_a) > 0
    let area = (basal * basal - apical * apical) * (sigma * s * c);
    let dev = area - p.cell_area;
    let inner = if sigma > 0.0 { apical } else { basal };
    // Winkler's (k/2) (R_b - R_s)^2 lb, or the continuum's breathing mode
    // (1/2) k_0 (R_b - R_s)^2 pi R_s per cell's share 1/N ("A ring's environment")
    let environment = if r.elastic_environment() {
        let side = super::disc::Side::of(r.apical);
        let k0 = super::disc::disc_stiffness(0, rest, r.environment_stiffness, r.poisson(), side);
        D::from(PI * rest * k0 / p.n_cells as f64)
    } else {
        basal * (r.environment_stiffness * s)
    };
    dev * dev * p.area_modulus
        + (apical * (p.gamma + p.delta) + basal * (p.gamma - p.delta)) * s
        + (basal - apical) * sigma
        + basal.recip() * (p.bm_rigidity * s / (c * c))
        - inner * inner * (r.lumen_pressure * s * c)
        + (basal - rest) * (basal - rest) * environment
}

/// Lévy's buckling pressure of the ring's circle, 3 D / R^3 (the magnitude of
/// the critical deflating pressure, docs/model.md, "Stability of the circle"),
/// with the tissue's rigidity D = B + (2 - Delta^2) / 8 and R the mid-radius of
/// the incompressible stress-free circle ([`incompressible_radii`]): the limit
/// of a thin ring whose own rigidity dominates.
///
/// ```
/// use epiflex::params::{Apical, RingParams};
/// use epiflex::theory::ring::levy_pressure;
/// use epiflex::Params;
/// let p = levy_pressure(&RingParams::new(Params::new(80), Apical::Inside));
/// assert!(p > 0.0 && p < 0.01);
/// ```
pub fn levy_pressure(r: &RingParams) -> f64 {
    let c = &r.cells;
    let d = c.bm_rigidity + (2.0 - c.delta * c.delta) / 8.0;
    let radii = incompressible_radii(r);
    let mid = 0.5 * (radii.basal + radii.apical);
    3.0 * d / mid.powi(3)
}

/// The radii of the circle whose cells have area `area` and thickness
/// `thickness` u: R_a + R_b = A / (s c u), the inner one (R_a + R_b - u) / 2.
fn radii_of<D: Real>(r: &RingParams, area: D, thickness: D) -> (D, D) {
    let (s, c) = (PI / r.cells.n_cells as f64).sin_cos();
    let sum = area / (thickness * (s * c));
    let (inner, outer) = ((sum - thickness) * 0.5, (sum + thickness) * 0.5);
    match r.apical {
        Apical::Inside => (inner, outer),
        Apical::Outside => (outer, inner),
    }
}

/// The circle of least energy among circles ([`cell_energy`] minimised by
/// Newton's method from [`incompressible_radii`]): the stress-free ring at P = 0,
/// the inflated or deflated circle otherwise. Newton runs in the cell's area A
/// and thickness u, where the area term's stiffness kappa_A stays on the
/// diagonal (in the radii it couples both, and the Hessian's determinant
/// cancels). An error when no circle is a minimum: at P > 0 the lumen's
/// -P s c R_in^2 outgrows the tensions' linear cost, and past a fold no circle
/// holds the pressure.
///
/// ```
/// use epiflex::params::{Apical, RingParams};
/// use epiflex::theory::ring::{circle_radii, incompressible_radii};
/// use epiflex::Params;
/// let r = RingParams::new(Params { area_modulus: 1e6, ..Params::new(30) }, Apical::Outside);
/// let (a, b) = (circle_radii(&r).unwrap(), incompressible_radii(&r));
/// assert!((a.basal - b.basal).abs() < 1e-4);
/// ```
pub fn circle_radii(r: &RingParams) -> Result<RingRadii> {
    r.validate()?;
    circle_radii_at(r, rest_radius(r)?)
}

/// [`circle_radii`] with the environment's rest radius already known
/// ([`rest_radius`], which solves for the stress-free circle): for a caller
/// that holds it (the ring's energy model keeps it), so it is not solved again.
pub fn circle_radii_at(r: &RingParams, rest: f64) -> Result<RingRadii> {
    let p = &r.cells;
    let start = incompressible_radii(r);
    let f = |v: SVector<Dual2SVec64<2>, 2>| {
        let (apical, basal) = radii_of(r, v[0], v[1]);
        cell_energy(r, rest, apical, basal)
    };
    let value = |v: &SVector<f64, 2>| {
        let (apical, basal) = radii_of(r, v[0], v[1]);
        (v[0] > 0.0 && v[1] > 0.0 && apical > 0.0 && basal > 0.0)
            .then(|| cell_energy(r, rest, apical, basal))
    };
    let mut v = SVector::<f64, 2>::new(p.cell_area, start.thickness());
    let positive = |h: &nalgebra::SMatrix<f64, 2, 2>| {
        h[(0, 0)] > 0.0 && h[(1, 1)] > 0.0 && h[(0, 0)] * h[(1, 1)] > h[(0, 1)] * h[(1, 0)]
    };
    let no_circle = |v: &SVector<f64, 2>, why: &str| {
        let (apical, basal) = radii_of(r, v[0], v[1]);
        Error::NoCircle(format!(
            "none is a minimum among circles at lumen pressure {}: {why} (radii apical {apical:.6e}, basal {basal:.6e})",
            r.lumen_pressure
        ))
    };
    for _ in 0..100 {
        let (e, g, h) = hessian(f, &v);
        if !positive(&h) {
            return Err(no_circle(&v, "the energy is not convex there"));
        }
        let step = h
            .lu()
            .solve(&(-g))
            .ok_or_else(|| no_circle(&v, "singular"))?;
        let mut t = 1.0;
        let mut next = v + step;
        // backtrack into circles with both radii positive, and down the energy
        // (within its round-off)
        while value(&next).is_none_or(|en| en > e + 1e-13 * e.abs()) {
            t *= 0.5;
            if t < 1e-10 {
                return Err(no_circle(&v, "no step lowers the energy"));
            }
            next = v + step * t;
        }
        v = next;
        if (step * t).component_div(&v).amax() <= 1e-12 {
            let (apical, basal) = radii_of(r, v[0], v[1]);
            return Ok(RingRadii { apical, basal });
        }
    }
    Err(no_circle(&v, "Newton did not converge in 100 steps"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn ring(n: usize, gamma: f64, delta: f64, apical: Apical) -> RingParams {
        RingParams::new(
            Params {
                gamma,
                delta,
                area_modulus: 1e8,
                ..Params::new(n)
            },
            apical,
        )
    }

    #[test]
    fn the_closed_form_is_the_minimum_among_circles_of_incompressible_cells() {
        for apical in [Apical::Inside, Apical::Outside] {
            for (n, g, d) in [
                (8, 2.0, 0.5),
                (20, 4.0, -1.0),
                (50, 3.0, 2.5),
                (6, 1.0, 0.3),
            ] {
                let r = ring(n, g, d, apical);
                let closed = incompressible_radii(&r);
                let num = circle_radii(&r).unwrap();
                // kappa_A = 1e8: the cells' area deviates by O(1/kappa_A)
                assert!((num.apical - closed.apical).abs() < 1e-6 * closed.apical.max(1.0));
                assert!((num.basal - closed.basal).abs() < 1e-6 * closed.basal.max(1.0));
                let (s, c) = (PI / n as f64).sin_cos();
                let area = s * c * (closed.basal.powi(2) - closed.apical.powi(2)).abs();
                assert!((area - 1.0).abs() < 1e-12);
                assert_eq!(closed.apical < closed.basal, apical == Apical::Inside);
            }
        }
    }

    #[test]
    fn a_large_ring_tends_to_the_strip() {
        // u = sqrt(Gamma / (c (1 - sigma s Delta))): the strip's sqrt(Gamma) + O(Delta / N)
        let mut last = f64::INFINITY;
        for n in [50, 100, 200, 400] {
            let r = ring(n, 4.0, 1.0, Apical::Inside);
            let dev = (incompressible_radii(&r).thickness() - 2.0).abs();
            assert!(dev < last);
            // sqrt(Gamma) pi Delta / (2 N), its relative error 5 pi / (4 N) + O(N^-2)
            let predicted = 2.0 * PI / (2.0 * n as f64);
            assert!(
                (dev / predicted - 1.0).abs() < 5.0 / n as f64,
                "{n}: {dev} vs {predicted}"
            );
            last = dev;
        }
    }

    #[test]
    fn pressure_inflates_and_bending_widens() {
        let base = RingParams::new(Params::new(16), Apical::Inside);
        let r0 = circle_radii(&base).unwrap();
        let up = circle_radii(&RingParams {
            lumen_pressure: 0.1,
            ..base
        })
        .unwrap();
        assert!(up.inner() > r0.inner());
        let bent = circle_radii(&RingParams {
            cells: Params {
                bm_rigidity: 5.0,
                ..base.cells
            },
            ..base
        })
        .unwrap();
        assert!(bent.basal > r0.basal);
    }
}
