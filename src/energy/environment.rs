//! A ring's elastic environment (docs/model.md, "Rings"): a Winkler
//! foundation on the circle, (k/2) (r - R_s)^2 per unit basal length (by the
//! trapezoid rule on each basal edge), the
//! strip's stroma term carried to the circle with a stiffness of its own
//! (the strip's K q1 is tied to its box). Centred at the origin: it holds the
//! ring's translations.

use crate::geometry;
use crate::numeric::Real;

/// (k/4) [(|b0| - R_s)^2 + (|b1| - R_s)^2] |b1 - b0|: the environment's term of
/// basal edge i, the trapezoid rule of (k/2) (r - R_s)^2 along the edge (the
/// same at both ends, so that the ring's mirror images have the same energy).
pub fn environment_energy<D: Real>(k: f64, rest: f64, b0: [D; 2], b1: [D; 2]) -> D {
    let gap = |b: [D; 2]| (b[0] * b[0] + b[1] * b[1]).sqrt() - rest;
    let (d0, d1) = (gap(b0), gap(b1));
    (d0 * d0 + d1 * d1) * (0.25 * k) * geometry::length(b0, b1)
}

/// [`environment_energy`] and its gradient with respect to b0 and b1.
pub fn environment_grad(k: f64, rest: f64, b0: [f64; 2], b1: [f64; 2]) -> (f64, [[f64; 2]; 2]) {
    let (r0, r1) = (b0[0].hypot(b0[1]), b1[0].hypot(b1[1]));
    let (d0, d1) = (r0 - rest, r1 - rest);
    let v = [b1[0] - b0[0], b1[1] - b0[1]];
    let l = v[0].hypot(v[1]);
    let inv_l = geometry::inverse_length(l);
    let inv = |r: f64| if r > 0.0 { 1.0 / r } else { 0.0 };
    let quarter = 0.25 * k * (d0 * d0 + d1 * d1);
    // d e / d r_j times 1 / r_j
    let (dr0, dr1) = (0.5 * k * d0 * l * inv(r0), 0.5 * k * d1 * l * inv(r1));
    let g0 = [
        dr0 * b0[0] - quarter * v[0] * inv_l,
        dr0 * b0[1] - quarter * v[1] * inv_l,
    ];
    let g1 = [
        dr1 * b1[0] + quarter * v[0] * inv_l,
        dr1 * b1[1] + quarter * v[1] * inv_l,
    ];
    (quarter * l, [g0, g1])
}
