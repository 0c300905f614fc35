//! Area term kappa_A (A_i - a)^2 (docs/model.md, "Energy"), the area being
//! [`crate::geometry::cell_area`].

use crate::numeric::Real;

/// Area energy kappa_A (A - a)^2.
#[inline]
pub fn area_energy<D: Real>(kappa_a: f64, a: f64, area: D) -> D {
    let d = area - a;
    d * d * kappa_a
}

/// Area and its gradient with respect to (b0, b1, a1, a0), in that order.
#[inline]
pub fn cell_area_grad(
    b0: [f64; 2],
    b1: [f64; 2],
    a1: [f64; 2],
    a0: [f64; 2],
) -> (f64, [[f64; 2]; 4]) {
    let d02 = [b0[0] - a1[0], b0[1] - a1[1]];
    let d13 = [b1[0] - a0[0], b1[1] - a0[1]];
    let area = 0.5 * (d02[0] * d13[1] - d02[1] * d13[0]);
    // dA/d(d02) = (d13_y, -d13_x)/2, dA/d(d13) = (-d02_y, d02_x)/2.
    let g02 = [0.5 * d13[1], -0.5 * d13[0]];
    let g13 = [-0.5 * d02[1], 0.5 * d02[0]];
    (area, [g02, g13, [-g02[0], -g02[1]], [-g13[0], -g13[1]]])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::cell_area;

    #[test]
    fn area_gradient_matches_finite_differences() {
        let r = [[0.1, -0.1], [0.6, 0.05], [0.7, 2.1], [-0.05, 1.9]];
        let (_, g) = cell_area_grad(r[0], r[1], r[2], r[3]);
        let h = 1e-6;
        for k in 0..4 {
            for c in 0..2 {
                let mut rp = r;
                let mut rm = r;
                rp[k][c] += h;
                rm[k][c] -= h;
                let fd = (cell_area(rp[0], rp[1], rp[2], rp[3])
                    - cell_area(rm[0], rm[1], rm[2], rm[3]))
                    / (2.0 * h);
                assert!((fd - g[k][c]).abs() < 1e-9, "{k} {c}");
            }
        }
    }
}
