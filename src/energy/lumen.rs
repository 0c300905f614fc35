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

/// The Hessian of [`lumen_energy`]'s share of edges i and i+1, variables
/// (x_i, y_i, x_{i+1}, y_{i+1}) of the lumen's surface: d2A/dx_i dy_{i+1} = 1/2
/// and d2A/dy_i dx_{i+1} = -1/2. The same at every point and every pair.
pub fn lumen_pair_hessian(pressure: f64, orientation: f64) -> nalgebra::Matrix4<f64> {
    let h = -pressure * orientation * 0.5;
    let mut m = nalgebra::Matrix4::zeros();
    m[(0, 3)] = h;
    m[(3, 0)] = h;
    m[(1, 2)] = -h;
    m[(2, 1)] = -h;
    m
}
