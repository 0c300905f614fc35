//! Each closed form against its own definition, the three forms of mu(q)
//! against each other and the paper's slips (the theory against the discrete
//! model: stability/tests.rs).

use super::*;

fn th(gamma: f64, delta: f64, b: f64, k: f64) -> Theory {
    Theory {
        gamma,
        delta,
        b,
        k,
        a: 1.0,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn numerical_q0_tends_to_2k_cube_root_with_the_next_order_shrinking() {
    let mut errs = Vec::new();
    for k in [1e-2, 1e-3, 1e-4, 1e-5] {
        let t = th(4.0, 0.0, 0.0, k);
        let q = t.q0(MuForm::Series).unwrap().unwrap();
        errs.push(rel(q, t.q0_k()));
    }
    // q0^3 = 2K (1 - (Gamma^2 - 2) q0^2 / (8 Gamma) + ...): the relative correction is
    // O(q0^2) = O(K^(2/3)), so it falls by 10^(2/3) = 4.64 per decade of K
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        assert!((4.0..5.2).contains(&ratio), "{errs:?}");
    }
    assert!(errs[3] < 3e-3);
}

#[test]
fn the_three_forms_agree_at_small_q_and_part_at_large_q() {
    for t in [
        th(4.0, 0.0, 0.0, 0.0),
        th(3.5, 0.0, 0.0, 0.0),
        th(4.0, 0.5, 0.1, 0.0),
        th(5.0, -0.8, 0.3, 0.0),
    ] {
        let q = 0.01;
        let s = t.mu(MuForm::Series, q).unwrap();
        let r = t.mu(MuForm::Rational, q).unwrap();
        let p = t.mu(MuForm::Polynomial, q).unwrap();
        assert!(rel(r, s) < 1e-4 && rel(p, s) < 1e-4, "{t:?}: {s} {r} {p}");
        let q = 0.6;
        let s = t.mu(MuForm::Series, q).unwrap();
        let p = t.mu(MuForm::Polynomial, q).unwrap();
        assert!(
            rel(p, s) > 0.01,
            "{t:?}: series and exact root should part at q = 0.6"
        );
    }
    // with a stroma, at its own wavenumber q ~ (2K)^(1/3) and small K
    let t = th(4.0, 0.0, 0.0, 1e-5);
    let q = t.q0_k();
    let s = t.mu(MuForm::Series, q).unwrap();
    for form in [MuForm::Rational, MuForm::Polynomial] {
        assert!(rel(t.mu(form, q).unwrap(), s) < 0.01, "{form:?}");
    }
    // the polynomial's other root is the unphysical mu ~ -Gamma
    let [c0, c1, c2] = t.polynomial(0.05);
    let prod = c0 / c2;
    let phys = t.mu(MuForm::Polynomial, 0.05).unwrap();
    assert!(rel(prod / phys, -4.0) < 0.01);
    let _ = c1;
}

#[test]
fn critical_strain_is_critical_force_over_2h2() {
    let t = th(3.5, 0.0, 0.0, 1e-3);
    let h2 = t.h().powi(2);
    assert!(rel(t.eps_c_k(), t.mu_c_k() / (2.0 * h2)) < 1e-14);
    assert!(rel(t.eps_0(7.0), t.mu_0(7.0) / (2.0 * h2)) < 1e-14);
    // mu_c^[K] is the series' leading terms K/q + q^2/4 at q0^[K]
    let q = t.q0_k();
    assert!(rel(t.k / q + q * q / 4.0, t.mu_c_k()) < 1e-12);
}

#[test]
fn wrinkling_starts_where_the_q2_coefficient_changes_sign() {
    for b in [0.0, 0.2] {
        let dc = delta_c(b);
        assert!(
            th(4.0, dc - 1e-3, b, 0.0)
                .q0(MuForm::Series)
                .unwrap()
                .is_none()
        );
        assert!(
            th(4.0, dc + 1e-3, b, 0.0)
                .q0(MuForm::Series)
                .unwrap()
                .unwrap()
                > 0.0
        );
        // the q^2 coefficient (second derivative at q -> 0 over 2) vanishes at Delta_c
        let t = th(4.0, dc, b, 0.0);
        let q = 1e-4;
        assert!((t.mu_series::<f64>(q) / (q * q)).abs() < 1e-6);
    }
}

#[test]
fn exact_forms_reduce_to_the_asymptotic_ones() {
    // q0^[K] exact cubic: a root of 4 Gamma q^3 + K (Gamma^2 - 2) q^2 - 8 Gamma K = 0
    for k in [1e-4, 1e-2, 0.3] {
        let t = th(4.0, 0.0, 0.0, k);
        let q = t.q0_k_exact();
        let g = t.gamma;
        let r = 4.0 * g * q.powi(3) + k * (g * g - 2.0) * q * q - 8.0 * g * k;
        assert!(r.abs() < 1e-12 * 8.0 * g * k.max(1e-3), "K = {k}: {r}");
    }
    assert!(
        rel(
            th(4.0, 0.0, 0.0, 1e-6).q0_k_exact(),
            th(4.0, 0.0, 0.0, 1e-6).q0_k()
        ) < 1e-3
    );
    // q0^[Delta,B]: the SI's exact form, the series' minimiser and the first-order
    // form meet at Delta_c; the main text's first-order form only at B = 0
    for b in [0.0, 0.1, 0.3] {
        let dc = delta_c(b);
        let t = th(4.0, dc + 1e-6, b, 0.0);
        let num = t.q0(MuForm::Series).unwrap().unwrap();
        assert!(rel(t.q0_delta_b_exact(), num) < 1e-3, "B = {b}");
        assert!(rel(t.q0_delta_b_first_order(), num) < 1e-3, "B = {b}");
        if b == 0.0 {
            assert!(rel(t.q0_delta_b(), num) < 1e-3);
        } else {
            assert!(
                rel(t.q0_delta_b(), num) > 0.05,
                "B = {b}: the main text's form should be off"
            );
        }
    }
    // the area variant reduces to the main forms at a = 1
    let t = th(4.0, 1.7, 0.05, 0.0);
    assert!(rel(t.delta_c_area(), t.delta_c()) < 1e-14);
}

#[test]
fn slips_of_the_paper_are_corrected() {
    // L_K: y_{i+1} = y + y'/h + y''/(2 h^2), so the discrete (K_bar/2)(y_i^2 + y_{i+1}^2)/2
    // must equal the density with "2 h^2 y" (the text's "2 h y" would not).
    let t = th(3.0, 0.0, 0.0, 0.0);
    let h = t.h();
    for (y, dy, ddy) in [(0.1, 0.02, -0.3), (-0.4, 0.7, 0.1), (1.0, 0.0, 0.0)] {
        let yn = y + dy / h + ddy / (2.0 * h * h);
        let discrete = 0.25 * 2.0 * (y * y + yn * yn);
        assert!((t.stroma_density(2.0, y, dy, ddy) - discrete).abs() < 1e-14);
        let slip = 2.0 * ((ddy + 2.0 * h * dy + 2.0 * h * y).powi(2) + 4.0 * h.powi(4) * y * y)
            / (16.0 * h.powi(4));
        if y != 0.0 {
            assert!((slip - discrete).abs() > 1e-3);
        }
    }
    // tau_wrink: the main text's h^2 - 2/h^2 and the SI's Gamma - 2/Gamma agree (Gamma = h^2)
    let t = th(4.0, 1.7, 0.1, 0.0);
    let si = -t.delta * (8.0 * t.b + 2.0).sqrt() * (t.delta - (2.0 + 8.0 * t.b).sqrt())
        / (t.gamma - 2.0 / t.gamma);
    assert!((t.tau_wrink() - si).abs() < 1e-14);
}

#[test]
fn rational_and_polynomial_forms_need_unit_area() {
    let t = Theory {
        a: 2.0,
        ..th(4.0, 0.0, 0.0, 0.0)
    };
    assert!(t.mu(MuForm::Series, 0.1).is_ok());
    assert!(t.mu(MuForm::Rational, 0.1).is_err());
    assert!(t.mu(MuForm::Polynomial, 0.1).is_err());
}
