//! A ring's elastic environment (docs/model.md, "Rings"): a Winkler
//! foundation on the circle, (k/2) (|b_i| - R_s)^2 per unit basal length, the
//! strip's stroma term carried to the circle with a stiffness of its own
//! (the strip's K q1 is tied to its box). Centred at the origin: it holds the
//! ring's translations.

use crate::geometry;
use crate::numeric::Real;

/// (k/2) (|b0| - R_s)^2 |b1 - b0|: the environment's term of basal edge i.
pub fn environment_energy<D: Real>(k: f64, rest: f64, b0: [D; 2], b1: [D; 2]) -> D {
    let r = (b0[0] * b0[0] + b0[1] * b0[1]).sqrt();
    let d = r - rest;
    d * d * (0.5 * k) * geometry::length(b0, b1)
}

/// [`environment_energy`] and its gradient with respect to b0 and b1.
pub fn environment_grad(k: f64, rest: f64, b0: [f64; 2], b1: [f64; 2]) -> (f64, [[f64; 2]; 2]) {
    let r = b0[0].hypot(b0[1]);
    let d = r - rest;
    let v = [b1[0] - b0[0], b1[1] - b0[1]];
    let l = v[0].hypot(v[1]);
    let inv_l = geometry::inverse_length(l);
    let inv_r = if r > 0.0 { 1.0 / r } else { 0.0 };
    let half = 0.5 * k * d * d;
    let dr = k * d * l * inv_r; // d e / d r times 1/r
    let g0 = [
        dr * b0[0] - half * v[0] * inv_l,
        dr * b0[1] - half * v[1] * inv_l,
    ];
    let g1 = [half * v[0] * inv_l, half * v[1] * inv_l];
    (half * l, [g0, g1])
}
