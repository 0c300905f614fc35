//! Basement-membrane bending: B/2 rho_i^-2 (lb_{i-1} + lb_i)/2 at basal vertex i,
//! with rho_i^-2 = 8 (1 + cos theta_i) / |b_{i+1} - b_{i-1}|^2 (docs/model.md, "Energy";
//! SI, "Basement membrane").

use crate::geometry::one_plus_cos;
use crate::numeric::Real;

/// Bending energy at vertex c of the basal chain (p, c, n) = (b_{i-1}, b_i, b_{i+1}).
#[inline]
pub fn bending_energy<D: Real>(bm: f64, p: [D; 2], c: [D; 2], n: [D; 2]) -> D {
    let u = [c[0] - p[0], c[1] - p[1]];
    let v = [n[0] - c[0], n[1] - c[1]];
    let (opc, lu, lv) = one_plus_cos(u, v);
    let (dx, dy) = (n[0] - p[0], n[1] - p[1]);
    // B/2 * 8 C/d^2 * (lu + lv)/2 = 2 B C (lu + lv) / d^2
    opc * (lu + lv) / (dx * dx + dy * dy) * (2.0 * bm)
}

/// Bending energy and its gradient with respect to (p, c, n) (the tests' view
/// of [`bending_grad_edges`], which the fast path calls).
#[cfg(test)]
pub fn bending_grad(bm: f64, p: [f64; 2], c: [f64; 2], n: [f64; 2]) -> (f64, [[f64; 2]; 3]) {
    let u = [c[0] - p[0], c[1] - p[1]];
    let v = [n[0] - c[0], n[1] - c[1]];
    let lu = (u[0] * u[0] + u[1] * u[1]).sqrt();
    let lv = (v[0] * v[0] + v[1] * v[1]).sqrt();
    let (e, gu, gv) = bending_grad_edges(bm, u, [lu, 1.0 / lu], v, [lv, 1.0 / lv]);
    (
        e,
        [
            [-gu[0], -gu[1]],
            [gu[0] - gv[0], gu[1] - gv[1]],
            [gv[0], gv[1]],
        ],
    )
}

/// Bending energy and its gradient with respect to the edge vectors
/// u = b_i - b_{i-1} and v = b_{i+1} - b_i, given their lengths and inverse
/// lengths as [l, 1/l] (the fast path reuses the basal edges it already has).
#[inline]
pub fn bending_grad_edges(
    bm: f64,
    u: [f64; 2],
    lu: [f64; 2],
    v: [f64; 2],
    lv: [f64; 2],
) -> (f64, [f64; 2], [f64; 2]) {
    let ([lu, inv_lu], [lv, inv_lv]) = (lu, lv);
    let d = [u[0] + v[0], u[1] + v[1]];
    let uv = u[0] * v[0] + u[1] * v[1];
    let pr = lu * lv;
    let inv_p = inv_lu * inv_lv;
    let d2 = d[0] * d[0] + d[1] * d[1];
    let (opc, inv_d2) = if uv > 0.0 {
        let x = u[0] * v[1] - u[1] * v[0];
        // one division for both 1/(p + u.v) and 1/d^2
        let r = 1.0 / ((pr + uv) * d2);
        (x * x * inv_p * r * d2, r * (pr + uv))
    } else {
        (1.0 - uv * inv_p, 1.0 / d2)
    };
    let s = lu + lv;
    let k = 2.0 * bm * inv_d2;
    let e = k * opc * s;
    // dC/du = -(v - (u.v/|u|^2) u)/(|u||v|), dC/dv likewise; dS/du = u/|u|; d(d^2)/du = 2d.
    let (ru, rv) = (uv * inv_lu * inv_lu, uv * inv_lv * inv_lv);
    let kd = 2.0 * e * inv_d2;
    let (cu, cv) = (k * opc * inv_lu, k * opc * inv_lv);
    let ks = k * s * inv_p;
    let mut gu = [0.0; 2];
    let mut gv = [0.0; 2];
    for a in 0..2 {
        gu[a] = -ks * (v[a] - ru * u[a]) + cu * u[a] - kd * d[a];
        gv[a] = -ks * (u[a] - rv * v[a]) + cv * v[a] - kd * d[a];
    }
    (e, gu, gv)
}
