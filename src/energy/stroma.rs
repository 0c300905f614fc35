//! Stroma: K_bar/2 (yb_i)^2 lb_i with K_bar = K q1 (MODEL.md, "Energy"; Winkler
//! foundation after Brau 2011, evaluated at the basal vertex as the spec says).

use super::Scalar;
use super::tension::{length, length_grad};

/// Stroma energy of basal edge i: K_bar/2 yb_i^2 |b_{i+1} - b_i|.
#[inline]
pub fn stroma_energy<D: Scalar>(k_bar: f64, b0: [D; 2], b1: [D; 2]) -> D {
    b0[1] * b0[1] * length(b0, b1) * (0.5 * k_bar)
}

/// Stroma energy and its gradient with respect to (b0, b1).
#[inline]
pub fn stroma_grad(k_bar: f64, b0: [f64; 2], b1: [f64; 2]) -> (f64, [[f64; 2]; 2]) {
    let (l, u) = length_grad(b0, b1);
    stroma_grad_edge(k_bar, b0[1], l, u)
}

/// Stroma energy and its gradient from the basal height y = yb_i and the basal
/// edge's length l and unit vector u (the fast path reuses the edge).
#[inline]
pub fn stroma_grad_edge(k_bar: f64, y: f64, l: f64, u: [f64; 2]) -> (f64, [[f64; 2]; 2]) {
    let c = 0.5 * k_bar * y * y;
    let g1 = [c * u[0], c * u[1]];
    let g0 = [-g1[0], -g1[1] + k_bar * y * l];
    (c * l, [g0, g1])
}
