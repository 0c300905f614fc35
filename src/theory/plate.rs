//! The continuum limit with bulk elasticity (docs/model.md, "Bulk elasticity:
//! the continuum limit"): the tissue is a plate whose bending rigidity and
//! stretching modulus are the sums of the epithelium's (the paper's series) and
//! the solid's, and the classic plate's closed forms in the limit where the
//! solid dominates.
//!
//! - Bending: D = c2 + E h^3 / (12 (1 - nu^2)), c2 = 1/4 + B - Delta^2 h^4 / (8 Gamma^2)
//!   the q^2 coefficient of the paper's series (eq. critical_mu). A bent cell
//!   keeps its area to first order, so the area term adds nothing: the solid
//!   bends with its own plane-strain modulus E / (1 - nu^2).
//! - Stretching: Y = 2 h^2 + E_a h, E_a = C11' - C12'^2 / C11' the modulus of
//!   uniaxial stress of the solid with the area term's volumetric stiffness
//!   (Lame lambda' = lambda + 2 kappa_A a) added: a stretched cell changes its area.
//!
//! The free strip then buckles at eps_c = D q^2 / Y (q = 2 pi / L), which tends to
//! the plate's pi^2 h^2 / (3 L^2) when E >> Gamma_l / h (tensions negligible)
//! and E >> kappa_A a (the area term negligible against the solid).
//!
//! ```
//! use epiflex::{Params, theory::plate::Plate};
//! let p = Params { young_modulus: 1e5, ..Params::new(200) };
//! let plate = Plate::new(&p);
//! let l = 200.0 * p.stress_free_width();
//! assert!((plate.eps_c(l) / plate.eps_c_plate(l) - 1.0).abs() < 5e-3);
//! ```

use crate::params::{Params, plane_strain_moduli};
use serde::Serialize;
use std::f64::consts::PI;

/// The continuum constants of cells with bulk elasticity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Plate {
    /// The cell height h = H* of the stress-free state.
    pub h: f64,
    /// The solid's bending rigidity E h^3 / (12 (1 - nu^2)).
    pub plate_rigidity: f64,
    /// The epithelium's own, c2 of the paper's series (B included).
    pub epithelium_rigidity: f64,
    /// The solid's uniaxial-stress modulus with the area term, times h.
    pub plate_stretching: f64,
    /// The epithelium's own stretching modulus 2 h^2.
    pub epithelium_stretching: f64,
    /// A local foundation's stiffness per unit length (K q1 for the Winkler
    /// stroma, K for the bed and the fluid; 0 for none or a non-local stroma).
    pub foundation: f64,
}

impl Plate {
    /// The constants of validated parameters.
    pub fn new(p: &Params) -> Self {
        let h = p.stress_free_height();
        let (e, nu) = (p.young_modulus, p.poisson_ratio);
        let (c11, c12, c66) = plane_strain_moduli(e, nu);
        // the area term: kappa_A (A - a)^2 = (lambda_a / 2) (tr e)^2 a, lambda_a = 2 kappa_A a
        let lambda_area = 2.0 * p.area_modulus * p.cell_area;
        let (c11a, c12a) = (c11 + lambda_area, c12 + lambda_area);
        debug_assert!((c11 - c12 - 2.0 * c66).abs() <= 1e-9 * c11.max(1.0));
        let th = super::Theory::new(p);
        let hh = th.h() * th.h();
        Plate {
            h,
            plate_rigidity: e * h.powi(3) / (12.0 * (1.0 - nu * nu)),
            epithelium_rigidity: th.bending_coefficient(),
            plate_stretching: (c11a - c12a * c12a / c11a) * h,
            epithelium_stretching: 2.0 * hh,
            foundation: match p.stroma {
                crate::params::Stroma::Winkler | crate::params::Stroma::Bed => p.winkler_k_bar(),
                crate::params::Stroma::Fluid => p.fluid_k(),
                _ => 0.0,
            },
        }
    }

    /// D, the sum of both bending rigidities.
    pub fn rigidity(&self) -> f64 {
        self.plate_rigidity + self.epithelium_rigidity
    }

    /// Y, the sum of both stretching moduli.
    pub fn stretching(&self) -> f64 {
        self.plate_stretching + self.epithelium_stretching
    }

    /// The free strip's critical strain at wavelength `l`: D q^2 / Y, q = 2 pi / l.
    pub fn eps_c(&self, l: f64) -> f64 {
        let q = 2.0 * PI / l;
        self.rigidity() * q * q / self.stretching()
    }

    /// The classic plate's pi^2 h^2 / (3 L^2) (Euler, plane strain, periodic: the
    /// limit of [`Plate::eps_c`] for E much larger than the tensions and the
    /// area term).
    pub fn eps_c_plate(&self, l: f64) -> f64 {
        PI * PI * self.h * self.h / (3.0 * l * l)
    }

    /// A plate on a local foundation of stiffness K_s: q0 = (K_s / D)^(1/4), the
    /// minimum of mu(q) = D q^2 + K_s / q^2 (None without a foundation).
    pub fn q0_foundation(&self) -> Option<f64> {
        (self.foundation > 0.0).then(|| (self.foundation / self.rigidity()).powf(0.25))
    }

    /// Its critical load mu_c = 2 sqrt(K_s D).
    pub fn mu_c_foundation(&self) -> Option<f64> {
        (self.foundation > 0.0).then(|| 2.0 * (self.foundation * self.rigidity()).sqrt())
    }

    /// The closed forms of cells with bulk elasticity, as the `theory` command
    /// lists them (`l` the tissue length).
    pub fn closed_forms(&self, l: f64, p: &Params) -> Vec<super::ClosedForm> {
        let bulk = p.has_bulk();
        // "the solid dominates": both tensions' and area term's shares below 1 %
        let plate_limit = bulk
            && self.epithelium_rigidity.abs() < 0.01 * self.plate_rigidity
            && self.epithelium_stretching < 0.01 * self.plate_stretching
            && 2.0 * p.area_modulus * p.cell_area < 0.01 * p.young_modulus;
        let free = p.stroma_modulus == 0.0;
        let form =
            |name, value: Option<f64>, applicable: bool, regime, equation| super::ClosedForm {
                name,
                applicable: applicable && value.is_some_and(f64::is_finite),
                value: value.filter(|v| v.is_finite()),
                regime,
                equation,
            };
        vec![
            form(
                "D_plate",
                Some(self.plate_rigidity),
                bulk,
                "E > 0",
                "plate: E h^3 / (12 (1 - nu^2))",
            ),
            form(
                "D_total",
                Some(self.rigidity()),
                bulk,
                "E > 0 (epithelium + plate)",
                "docs/model.md, \"Bulk elasticity: the continuum limit\"",
            ),
            form(
                "Y_total",
                Some(self.stretching()),
                bulk,
                "E > 0 (epithelium + plate)",
                "docs/model.md, \"Bulk elasticity: the continuum limit\"",
            ),
            form(
                "eps_c_bulk",
                Some(self.eps_c(l)),
                bulk && free,
                "E > 0, K = 0 (free strip)",
                "docs/model.md, \"Bulk elasticity: the continuum limit\"",
            ),
            form(
                "eps_c_plate",
                Some(self.eps_c_plate(l)),
                plate_limit && free,
                "K = 0, E >> Gamma_l / h and E >> kappa_A a (thin plate)",
                "plate: pi^2 h^2 / (3 L^2)",
            ),
            form(
                "q0_plate_K",
                self.q0_foundation(),
                bulk && !free,
                "E > 0, local stroma (winkler, bed, fluid)",
                "plate on a foundation: (K_s / D)^(1/4)",
            ),
            form(
                "mu_c_plate_K",
                self.mu_c_foundation(),
                bulk && !free,
                "E > 0, local stroma (winkler, bed, fluid)",
                "plate on a foundation: 2 sqrt(K_s D)",
            ),
        ]
    }
}
