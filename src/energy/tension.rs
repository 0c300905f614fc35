//! Surface tensions: (Gamma + Delta)/2 la_i + (Gamma - Delta)/2 lb_i + l_i
//! (docs/model.md, "Energy"; paper, Materials and Methods): each a coefficient
//! times [`crate::geometry::length`].

use crate::geometry::length;
use crate::numeric::Real;

/// The tension energy of an edge from p to q: `tension` times its length
/// (Gamma_a for apical edges, Gamma_b for basal, 1 for lateral).
#[inline]
pub fn tension_energy<D: Real>(tension: f64, p: [D; 2], q: [D; 2]) -> D {
    length(p, q) * tension
}

/// Edge length and its gradient with respect to q (the gradient with respect
/// to p is minus it): the tests' view of the tension term's gradient, which
/// the fast path has inline.
#[cfg(test)]
pub fn length_grad(p: [f64; 2], q: [f64; 2]) -> (f64, [f64; 2]) {
    let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
    let l = (dx * dx + dy * dy).sqrt();
    let inv = crate::geometry::inverse_length(l);
    (l, [dx * inv, dy * inv])
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;
    use num_dual::{Dual2SVec64, hessian};

    #[test]
    fn gradient_matches_dual_numbers() {
        let (p, q) = ([0.3, -0.2], [1.1, 0.5]);
        let (l, g) = length_grad(p, q);
        let x = SVector::from([p[0], p[1], q[0], q[1]]);
        let (e, dg, h) = hessian(
            |v: SVector<Dual2SVec64<4>, 4>| crate::geometry::length([v[0], v[1]], [v[2], v[3]]),
            &x,
        );
        assert!((e - l).abs() < 1e-15);
        assert!((dg[2] - g[0]).abs() < 1e-15 && (dg[3] - g[1]).abs() < 1e-15);
        // Hessian of |d| wrt q is (I - n n^T)/|d|.
        assert!((h[(2, 2)] - (1.0 - g[0] * g[0]) / l).abs() < 1e-14);
        assert!((h[(2, 3)] + g[0] * g[1] / l).abs() < 1e-14);
    }
}
