//! Plane geometry of the cell chain (docs/model.md, "Geometry"): edge lengths,
//! the shoelace area of a quadrilateral cell, the basement membrane's
//! curvature at a vertex, orientation and the distance from a point to a
//! segment. Written once, generic over the number type where the energy needs
//! its derivatives ([`Real`]: `f64` or num-dual's duals); tissue, energy and
//! contact all measure with these.

use crate::numeric::Real;

/// A point of the plane.
pub type Point = [f64; 2];

/// Edges shorter than this (in units of sqrt(A0)) are collapsed: the two vertices
/// of a triangular cell's vanished edge, merged by the relaxation. The length is
/// not differentiable there; its gradient is taken as zero, the subgradient that
/// the merged vertices see (their forces from the edge cancel).
pub const MIN_EDGE: f64 = 1e-10;

/// Edge length |q - p|, generic over the number type (exact derivatives with
/// duals); zero, with the zero subgradient, for a collapsed edge (l <=
/// [`MIN_EDGE`]: sqrt has no derivative at 0).
#[inline]
pub fn length<D: Real>(p: [D; 2], q: [D; 2]) -> D {
    let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
    let l2 = dx * dx + dy * dy;
    if l2.re() <= MIN_EDGE * MIN_EDGE {
        return D::from(0.0);
    }
    l2.sqrt()
}

/// 1 / l, or 0 for a collapsed edge (l <= [`MIN_EDGE`]).
#[inline(always)]
pub fn inverse_length(l: f64) -> f64 {
    if l > MIN_EDGE { 1.0 / l } else { 0.0 }
}

/// Shoelace area of the cell (b_i, b_{i+1}, a_{i+1}, a_i), positive counter-clockwise.
#[inline]
pub fn cell_area<D: Real>(b0: [D; 2], b1: [D; 2], a1: [D; 2], a0: [D; 2]) -> D {
    // 2A = (r0 - r2) x (r1 - r3) for a quadrilateral r0..r3 (the diagonals' cross product).
    let d02 = [b0[0] - a1[0], b0[1] - a1[1]];
    let d13 = [b1[0] - a0[0], b1[1] - a0[1]];
    (d02[0] * d13[1] - d02[1] * d13[0]) * 0.5
}

/// Shoelace area of the closed polygon through one vertex of each lateral edge
/// (the coordinates at `off`, `off + 1` of every four dofs: basal or apical),
/// positive counter-clockwise: 1/2 sum_i (x_i y_{i+1} - x_{i+1} y_i).
pub fn polygon_area<D: Real>(x: &[D], off: usize) -> D {
    let n = x.len() / 4;
    let mut twice = D::from(0.0);
    for i in 0..n {
        let j = if i + 1 == n { 0 } else { i + 1 };
        twice += x[4 * i + off] * x[4 * j + off + 1] - x[4 * j + off] * x[4 * i + off + 1];
    }
    twice * 0.5
}

/// 1 + cos theta for u = b_i - b_{i-1}, v = b_{i+1} - b_i, with cos theta =
/// -u.v/(|u||v|), and |u|, |v|.
///
/// Near a straight line (u.v > 0) the naive 1 - u.v/(|u||v|) cancels
/// catastrophically; (u x v)^2 / (|u||v| (|u||v| + u.v)) is the same number
/// computed stably, exact in its derivatives too.
#[inline]
pub fn one_plus_cos<D: Real>(u: [D; 2], v: [D; 2]) -> (D, D, D) {
    let lu = (u[0] * u[0] + u[1] * u[1]).sqrt();
    let lv = (v[0] * v[0] + v[1] * v[1]).sqrt();
    let uv = u[0] * v[0] + u[1] * v[1];
    let p = lu * lv;
    let c = if uv.re() > 0.0 {
        let x = u[0] * v[1] - u[1] * v[0];
        x * x / (p * (p + uv))
    } else {
        -(uv / p) + 1.0
    };
    (c, lu, lv)
}

/// Squared curvature rho^-2 = 8 (1 + cos theta) / |n - p|^2 of the basal chain
/// at its middle vertex c of (p, c, n) (docs/model.md, "Energy": the circle
/// through the edges' midpoints).
pub fn curvature_sq(p: Point, c: Point, n: Point) -> f64 {
    let u = [c[0] - p[0], c[1] - p[1]];
    let v = [n[0] - c[0], n[1] - c[1]];
    let (opc, _, _) = one_plus_cos(u, v);
    let d2 = (n[0] - p[0]).powi(2) + (n[1] - p[1]).powi(2);
    8.0 * opc / d2
}

/// Twice the signed area of the triangle (p, q, r): positive when r lies to the
/// left of the line from p to q; |q - p| times r's distance from that line.
#[inline]
pub fn orient(p: Point, q: Point, r: Point) -> f64 {
    (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
}

/// Squared distance from the point p to the segment from a to b.
pub fn point_segment_distance_sq(p: Point, (a, b): (Point, Point)) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let c = [a[0] + t * d[0] - p[0], a[1] + t * d[1] - p[1]];
    c[0] * c[0] + c[1] * c[1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_length_example() {
        assert_eq!(length([0.0, 0.0], [3.0, 4.0]), 5.0);
    }

    #[test]
    fn the_cell_area_example() {
        let a: f64 = cell_area([0.0, 0.0], [0.5, 0.0], [0.5, 2.0], [0.0, 2.0]);
        assert!((a - 1.0).abs() < 1e-15);
    }

    #[test]
    fn the_curvature_sq_example() {
        assert_eq!(curvature_sq([0.0, 0.0], [1.0, 0.0], [2.0, 0.0]), 0.0);
    }

    #[test]
    fn a_rectangle_s_area_is_width_times_height_and_clockwise_is_negative() {
        let a: f64 = cell_area([0.0, 0.0], [0.5, 0.0], [0.5, 2.0], [0.0, 2.0]);
        assert!((a - 1.0).abs() < 1e-15);
        let b: f64 = cell_area([0.0, 0.0], [-0.5, 0.0], [-0.5, 2.0], [0.0, 2.0]);
        assert!((b + 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_straight_line_has_no_curvature_and_a_circle_one_over_r_squared() {
        assert_eq!(curvature_sq([0.0, 0.0], [1.0, 0.0], [2.0, 0.0]), 0.0);
        // three points on a circle of radius R: the circle through the edge
        // midpoints (the SI's construction) has radius R cos(phi/2)
        let r = 3.0;
        let phi: f64 = 0.1;
        let pt = |t: f64| [r * t.sin(), r * t.cos()];
        let k2 = curvature_sq(pt(-phi), pt(0.0), pt(phi));
        let rho = r * (phi / 2.0).cos();
        assert!((k2 * rho * rho - 1.0).abs() < 1e-3, "{}", k2 * rho * rho);
    }

    #[test]
    fn the_stable_and_the_naive_cosine_agree_away_from_straight() {
        let u: [f64; 2] = [1.0, 0.3];
        let v = [0.8, -0.4];
        let (c, lu, lv) = one_plus_cos(u, v);
        let naive = 1.0 - (u[0] * v[0] + u[1] * v[1]) / (lu * lv);
        assert!((c - naive).abs() < 1e-15);
    }

    #[test]
    fn orientation_and_distance_of_a_point() {
        assert_eq!(orient([0.0, 0.0], [1.0, 0.0], [0.5, 2.0]), 2.0);
        assert!(orient([0.0, 0.0], [1.0, 0.0], [0.5, -1.0]) < 0.0);
        let s = ([0.0, 0.0], [2.0, 0.0]);
        assert_eq!(point_segment_distance_sq([1.0, 3.0], s), 9.0);
        assert_eq!(point_segment_distance_sq([5.0, 0.0], s), 9.0);
        assert_eq!(
            point_segment_distance_sq([1.0, 1.0], ([1.0, 0.0], [1.0, 0.0])),
            1.0
        );
    }
}
