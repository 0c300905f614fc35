//! Basement-membrane bending: B/2 rho_i^-2 (lb_{i-1} + lb_i)/2 at basal vertex i,
//! with rho_i^-2 = 8 (1 + cos theta_i) / |b_{i+1} - b_{i-1}|^2 (MODEL.md, "Energy";
//! SI, "Basement membrane").

use super::Scalar;

/// 1 + cos theta for u = b_i - b_{i-1}, v = b_{i+1} - b_i, with cos theta = -u.v/(|u||v|).
///
/// Near a straight line (u.v > 0) the naive 1 - u.v/(|u||v|) cancels
/// catastrophically; (u x v)^2 / (|u||v| (|u||v| + u.v)) is the same number
/// computed stably, exact in its derivatives too.
#[inline]
fn one_plus_cos<D: Scalar>(u: [D; 2], v: [D; 2]) -> (D, D, D) {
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

/// Squared curvature rho^-2 at the middle vertex c of (p, c, n).
pub fn curvature_sq(p: [f64; 2], c: [f64; 2], n: [f64; 2]) -> f64 {
    let u = [c[0] - p[0], c[1] - p[1]];
    let v = [n[0] - c[0], n[1] - c[1]];
    let (opc, _, _) = one_plus_cos(u, v);
    let d2 = (n[0] - p[0]).powi(2) + (n[1] - p[1]).powi(2);
    8.0 * opc / d2
}

/// Bending energy at vertex c of the basal chain (p, c, n) = (b_{i-1}, b_i, b_{i+1}).
#[inline]
pub fn bending_energy<D: Scalar>(bm: f64, p: [D; 2], c: [D; 2], n: [D; 2]) -> D {
    let u = [c[0] - p[0], c[1] - p[1]];
    let v = [n[0] - c[0], n[1] - c[1]];
    let (opc, lu, lv) = one_plus_cos(u, v);
    let (dx, dy) = (n[0] - p[0], n[1] - p[1]);
    // B/2 * 8 C/d^2 * (lu + lv)/2 = 2 B C (lu + lv) / d^2
    opc * (lu + lv) / (dx * dx + dy * dy) * (2.0 * bm)
}

/// Bending energy and its gradient with respect to (p, c, n).
#[inline]
pub fn bending_grad(bm: f64, p: [f64; 2], c: [f64; 2], n: [f64; 2]) -> (f64, [[f64; 2]; 3]) {
    let u = [c[0] - p[0], c[1] - p[1]];
    let v = [n[0] - c[0], n[1] - c[1]];
    let d = [n[0] - p[0], n[1] - p[1]];
    let (opc, lu, lv) = one_plus_cos(u, v);
    let uv = u[0] * v[0] + u[1] * v[1];
    let d2 = d[0] * d[0] + d[1] * d[1];
    let s = lu + lv;
    let e = 2.0 * bm * opc * s / d2;
    // dC/du = -(v - (u.v/|u|^2) u)/(|u||v|), dC/dv likewise; dS/du = u/|u|; d(d^2)/du = 2d.
    let inv_p = 1.0 / (lu * lv);
    let (ru, rv) = (uv / (lu * lu), uv / (lv * lv));
    let k = 2.0 * bm / d2;
    let kd = 2.0 * e / d2;
    let mut gu = [0.0; 2];
    let mut gv = [0.0; 2];
    for a in 0..2 {
        let dcu = -(v[a] - ru * u[a]) * inv_p;
        let dcv = -(u[a] - rv * v[a]) * inv_p;
        gu[a] = k * (s * dcu + opc * u[a] / lu) - kd * d[a];
        gv[a] = k * (s * dcv + opc * v[a] / lv) - kd * d[a];
    }
    (
        e,
        [
            [-gu[0], -gu[1]],
            [gu[0] - gv[0], gu[1] - gv[1]],
            [gv[0], gv[1]],
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_has_no_curvature_and_circle_has_one_over_r_squared() {
        assert_eq!(curvature_sq([0.0, 0.0], [1.0, 0.0], [2.0, 0.0]), 0.0);
        // Three points on a circle of radius R: the circle through the edge midpoints
        // (the SI's construction) has radius R cos(phi/2) for the chord angle phi.
        let r = 3.0;
        let phi: f64 = 0.1;
        let pt = |t: f64| [r * t.sin(), r * t.cos()];
        let k2 = curvature_sq(pt(-phi), pt(0.0), pt(phi));
        let rho = r * (phi / 2.0).cos();
        assert!((k2 * rho * rho - 1.0).abs() < 1e-3, "{}", k2 * rho * rho);
    }

    #[test]
    fn stable_and_naive_forms_agree_away_from_straight() {
        let u: [f64; 2] = [1.0, 0.3];
        let v = [0.8, -0.4];
        let (c, lu, lv) = one_plus_cos(u, v);
        let naive = 1.0 - (u[0] * v[0] + u[1] * v[1]) / (lu * lv);
        assert!((c - naive).abs() < 1e-15);
    }
}
