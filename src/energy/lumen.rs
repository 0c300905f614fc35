//! The lumen's pressure term of a ring, -P A_lumen (docs/model.md, "Rings"),
//! A_lumen the shoelace area of the surface that lines the lumen. Bilinear in
//! the coordinates: its gradient is local and its Hessian constant.

use crate::geometry;
use crate::numeric::Real;

/// The pressure term -P A_lumen of the polygon of the vertices at `off` (apical
/// or basal), with `orientation` +1 when that polygon runs counter-clockwise, -1
/// clockwise, so that A_lumen > 0.
pub fn lumen_energy<D: Real>(pressure: f64, x: &[D], off: usize, orientation: f64) -> D {
    geometry::polygon_area(x, off) * (-pressure * orientation)
}

/// Adds the gradient of [`lumen_energy`] to `g` and returns the energy:
/// dA/dx_i = (y_{i+1} - y_{i-1}) / 2, dA/dy_i = (x_{i-1} - x_{i+1}) / 2.
pub fn lumen_grad(pressure: f64, x: &[f64], off: usize, orientation: f64, g: &mut [f64]) -> f64 {
    let n = x.len() / 4;
    let c = -pressure * orientation;
    for i in 0..n {
        let (p, q) = ((i + n - 1) % n, (i + 1) % n);
        g[4 * i + off] += c * 0.5 * (x[4 * q + off + 1] - x[4 * p + off + 1]);
        g[4 * i + off + 1] += c * 0.5 * (x[4 * p + off] - x[4 * q + off]);
    }
    lumen_energy(pressure, x, off, orientation)
}

/// The Hessian of [`lumen_energy`] as (row, column, value): d2A/dx_i dy_{i+1} =
/// 1/2 and d2A/dy_i dx_{i+1} = -1/2, both orders listed; the same entries at
/// every point (zeros too where P = 0, so the pattern does not depend on P).
pub fn lumen_hessian_entries(
    pressure: f64,
    n: usize,
    off: usize,
    orientation: f64,
    put: &mut impl FnMut(usize, usize, f64),
) {
    let h = -pressure * orientation * 0.5;
    for i in 0..n {
        let j = (i + 1) % n;
        let (xi, yi, xj, yj) = (4 * i + off, 4 * i + off + 1, 4 * j + off, 4 * j + off + 1);
        put(xi, yj, h);
        put(yj, xi, h);
        put(yi, xj, -h);
        put(xj, yi, -h);
    }
}
