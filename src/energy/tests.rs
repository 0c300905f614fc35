//! Property tests of the energy: analytic gradients against central finite
//! differences and dual numbers, the Hessian against finite differences of the
//! gradient, and the flat-state identities of docs/model.md.

use super::*;
use crate::params::Params;
use proptest::prelude::*;

/// A random tissue: noisy flat state, shifted so vertices cross the periodic boundary.
fn random_state(p: &Params, noise: f64, seed: u64, shift: f64) -> Tissue {
    let mut t = Tissue::flat(p)
        .unwrap()
        .with_mode(0.1)
        .with_noise(noise, seed);
    for k in (0..t.dofs.len()).step_by(2) {
        t.dofs[k] += shift;
    }
    t
}

fn params_strategy() -> impl Strategy<Value = Params> {
    use crate::params::Stroma;
    (
        3usize..12,
        2.0..6.0f64,
        -1.5..1.5f64,
        0.0..1.0f64,
        0.0..1.0f64,
        0.5..2.0f64,
        -0.1..0.1f64,
        prop_oneof![
            Just(Stroma::Winkler),
            Just(Stroma::Bed),
            Just(Stroma::Fluid)
        ],
        // bulk elasticity: off in a third of the cases
        (prop_oneof![Just(0.0), 0.1..30.0f64], -0.8..0.49f64),
    )
        .prop_map(|(n, gamma, delta, b, k, a, eps, stroma, (e, nu))| Params {
            gamma,
            delta,
            bm_rigidity: b,
            stroma_modulus: k,
            stroma,
            cell_area: a,
            strain: eps,
            young_modulus: e,
            poisson_ratio: nu,
            ..Params::new(n)
        })
}

fn central_difference(f: impl Fn(&[f64]) -> f64, x: &[f64], k: usize, h: f64) -> f64 {
    let mut xp = x.to_vec();
    let mut xm = x.to_vec();
    xp[k] += h;
    xm[k] -= h;
    (f(&xp) - f(&xm)) / (2.0 * h)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn total_gradient_matches_central_differences(p in params_strategy(), seed in 0u64..1000, shift in -0.7..0.7f64) {
        let model = Model::new(&p).unwrap();
        let t = random_state(&p, 0.08, seed, shift);
        let mut g = vec![0.0; t.dofs.len()];
        let e = model.energy_gradient(&t.dofs, t.box_length, &mut g);
        prop_assert!((e - model.energy(&t)).abs() <= 1e-12 * e.abs().max(1.0));
        let f = |x: &[f64]| model.coef.total(x, t.box_length);
        for k in 0..t.dofs.len() {
            let fd = central_difference(f, &t.dofs, k, 1e-6);
            prop_assert!((fd - g[k]).abs() <= 1e-6 * (1.0 + g[k].abs()), "dof {k}: fd {fd} vs {}", g[k]);
        }
    }

    #[test]
    fn gradient_matches_dual_numbers_and_hessian_matches_gradient_differences(
        p in params_strategy(), seed in 0u64..1000, shift in -0.7..0.7f64
    ) {
        let model = Model::new(&p).unwrap();
        let t = random_state(&p, 0.08, seed, shift);
        let n = t.dofs.len();
        let mut g = vec![0.0; n];
        model.energy_gradient(&t.dofs, t.box_length, &mut g);
        // gradient assembled from the exact (dual-number) local pieces
        let mut gd = vec![0.0; n];
        let nc = (n / 4) as isize;
        model.for_each_local_hessian_by_duals(&t.dofs, t.box_length, |lh| {
            for (k, &(off, comp)) in lh.vars.iter().enumerate() {
                gd[4 * (lh.site as isize + off).rem_euclid(nc) as usize + comp] += lh.grad[k];
            }
        });
        for k in 0..n {
            prop_assert!((gd[k] - g[k]).abs() <= 1e-10 * (1.0 + g[k].abs()), "dof {k}");
        }
        let h = model.hessian_dense(&t.dofs, t.box_length);
        // differences of the gradient at two steps, extrapolated (Richardson, error
        // O(h^4)); what the two steps disagree by bounds the differences' own error,
        // large where a random state is nearly degenerate (H ~ 1e5 at an almost
        // collapsed edge) and ~1e-9 elsewhere, while a wrong Hessian entry stays off
        let fd_at = |k: usize, step: f64| -> Vec<f64> {
            let mut xp = t.dofs.clone();
            let mut xm = t.dofs.clone();
            xp[k] += step;
            xm[k] -= step;
            let (mut gp, mut gm) = (vec![0.0; n], vec![0.0; n]);
            model.energy_gradient(&xp, t.box_length, &mut gp);
            model.energy_gradient(&xm, t.box_length, &mut gm);
            gp.iter().zip(&gm).map(|(a, b)| (a - b) / (2.0 * step)).collect()
        };
        for k in 0..n {
            let (f1, f2) = (fd_at(k, 2e-5), fd_at(k, 1e-5));
            for r in 0..n {
                let fd = (4.0 * f2[r] - f1[r]) / 3.0;
                let tol = 1e-6 * (1.0 + h[(r, k)].abs()) + (f1[r] - f2[r]).abs();
                prop_assert!((fd - h[(r, k)]).abs() <= tol, "H[{r},{k}] = {} vs fd {fd} (+- {tol:.1e})", h[(r, k)]);
                prop_assert!((h[(r, k)] - h[(k, r)]).abs() <= 1e-12 * (1.0 + h[(r, k)].abs()));
            }
        }
    }

    #[test]
    fn hand_written_local_hessians_equal_the_dual_number_ones(
        p in params_strategy(), seed in 0u64..1000, shift in -0.7..0.7f64
    ) {
        let model = Model::new(&p).unwrap();
        let t = random_state(&p, 0.08, seed, shift);
        let mut dual = Vec::new();
        model.for_each_local_hessian_by_duals(&t.dofs, t.box_length, |lh| dual.push((lh.value, lh.grad.to_vec(), lh.hess.to_vec())));
        let mut fast = Vec::new();
        model.for_each_local_hessian(&t.dofs, Coordinates::absolute(t.box_length), |lh| fast.push((lh.value, lh.grad.to_vec(), lh.hess.to_vec())));
        prop_assert_eq!(dual.len(), fast.len());
        for ((v1, g1, h1), (v2, g2, h2)) in dual.iter().zip(&fast) {
            prop_assert!((v1 - v2).abs() <= 1e-12 * (1.0 + v1.abs()));
            for (a, b) in g1.iter().zip(g2).chain(h1.iter().zip(h2)) {
                prop_assert!((a - b).abs() <= 1e-10 * (1.0 + a.abs()), "{} vs {}", a, b);
            }
        }
    }

    #[test]
    fn term_gradients_match_central_differences(
        r in proptest::collection::vec(-1.0..1.0f64, 8), b in 0.0..2.0f64, kb in 0.0..2.0f64
    ) {
        // Points of a plausible basal chain / cell: base layout plus random displacement.
        let base = [0.0, 0.0, 0.5, 0.1, 1.0, -0.1, 0.4, 2.0];
        let x: Vec<f64> = base.iter().zip(&r).map(|(a, d)| a + 0.2 * d).collect();
        let pt = |x: &[f64], k: usize| [x[2 * k], x[2 * k + 1]];
        let h = 1e-6;
        let check = |f: &dyn Fn(&[f64]) -> f64, grad: &[[f64; 2]], pts: &[usize]| -> std::result::Result<(), TestCaseError> {
            for (gi, &k) in pts.iter().enumerate() {
                for c in 0..2 {
                    let fd = central_difference(f, &x, 2 * k + c, h);
                    prop_assert!((fd - grad[gi][c]).abs() <= 1e-6 * (1.0 + fd.abs()), "point {k} comp {c}: {fd} vs {}", grad[gi][c]);
                }
            }
            Ok(())
        };
        // tension
        let (_, u) = tension::length_grad(pt(&x, 0), pt(&x, 1));
        check(&|y: &[f64]| crate::geometry::length(pt(y, 0), pt(y, 1)), &[[-u[0], -u[1]], u], &[0, 1])?;
        // area (b0, b1, a1, a0) = points 0, 1, 3... use 0,1,3,2 order as a cell
        let (_, ga) = area::cell_area_grad(pt(&x, 0), pt(&x, 2), pt(&x, 3), pt(&x, 1));
        check(&|y: &[f64]| crate::geometry::cell_area(pt(y, 0), pt(y, 2), pt(y, 3), pt(y, 1)), &ga, &[0, 2, 3, 1])?;
        // stroma
        let (_, gs) = stroma::stroma_grad(kb, pt(&x, 0), pt(&x, 1));
        check(&|y: &[f64]| stroma::stroma_energy(kb, pt(y, 0), pt(y, 1)), &gs, &[0, 1])?;
        let (_, gf) = stroma::fluid_grad(kb, pt(&x, 0), pt(&x, 1));
        check(&|y: &[f64]| stroma::fluid_energy(kb, pt(y, 0), pt(y, 1)), &gf, &[0, 1])?;
        // bending on the chain (0, 1, 2)
        let (_, gb) = bending::bending_grad(b, pt(&x, 0), pt(&x, 1), pt(&x, 2));
        check(&|y: &[f64]| bending::bending_energy(b, pt(y, 0), pt(y, 1), pt(y, 2)), &gb, &[0, 1, 2])?;
    }
}

#[test]
fn flat_energy_per_cell_tends_to_gamma_over_h_plus_h() {
    let mut last = f64::INFINITY;
    for ka in [1e2, 1e3, 1e4, 1e5] {
        let p = Params {
            area_modulus: ka,
            ..Params::new(10)
        };
        let model = Model::new(&p).unwrap();
        let t = Tissue::stress_free(&p).unwrap();
        let per_cell = model.energy(&t) / 10.0;
        let exact = p.gamma / p.h() + p.h();
        let err = exact - per_cell;
        // The area term's compliance lowers the energy by Gamma/(4 kA a) to
        // leading order (w* = w0 - 1/(4 kA a)).
        let leading = p.gamma / (4.0 * ka * p.cell_area);
        assert!(
            err > 0.0 && (err / leading - 1.0).abs() < 0.05,
            "kA = {ka}: {per_cell} vs {exact}"
        );
        assert!(err < last / 5.0);
        last = err;
    }
}

#[test]
fn stress_free_state_has_zero_force_and_zero_load() {
    for (gamma, delta, b, k, e) in [
        (4.0, 0.0, 0.0, 0.0, 0.0),
        (3.5, 0.7, 0.3, 0.2, 0.0),
        (6.0, -1.0, 1.0, 1.0, 0.0),
        (4.0, 0.5, 0.3, 0.2, 50.0),
    ] {
        let p = Params {
            gamma,
            delta,
            bm_rigidity: b,
            stroma_modulus: k,
            young_modulus: e,
            ..Params::new(9)
        };
        let model = Model::new(&p).unwrap();
        let t = Tissue::stress_free(&p).unwrap();
        let mut g = vec![0.0; t.dofs.len()];
        model.energy_gradient(&t.dofs, t.box_length, &mut g);
        assert!(max_force(&g) < 1e-12, "force {}", max_force(&g));
        assert!(model.load(&t).abs() < 1e-12, "load {}", model.load(&t));
    }
}

#[test]
fn flat_load_matches_the_analytic_derivative() {
    // E_flat(Lx) = N [kA (wH - a)^2 + Gamma w + H] with H relaxed: mu = H/w - Gamma;
    // with bulk elasticity the closed forms of docs/model.md, "Bulk elasticity:
    // the flat state"
    for (eps, young, nu) in [
        (-0.02, 0.0, 0.3),
        (0.003, 0.0, 0.3),
        (0.05, 0.0, 0.3),
        (0.003, 5.0, 0.3),
        (0.04, 200.0, -0.4),
        (-0.03, 40.0, 0.45),
    ] {
        let p = Params {
            strain: eps,
            delta: 0.4,
            young_modulus: young,
            poisson_ratio: nu,
            ..Params::new(15)
        };
        let model = Model::new(&p).unwrap();
        let t = Tissue::flat(&p).unwrap();
        let w = p.flat_width();
        let expected = p.flat_load();
        if young == 0.0 {
            assert_eq!(expected, p.flat_height(w) / w - p.gamma);
        }
        assert!(
            (model.load(&t) - expected).abs() < 1e-11 * (1.0 + young),
            "{young}: {} vs {expected}",
            model.load(&t)
        );
        // the flat state's height is relaxed: no force on any vertex
        let mut g = vec![0.0; t.dofs.len()];
        model.energy_gradient(&t.dofs, t.box_length, &mut g);
        assert!(
            max_force(&g) < 1e-11 * (1.0 + young),
            "{young}: force {}",
            max_force(&g)
        );
        // and by a central difference of the flat energy in the box length
        let e = |lx: f64| model.energy(&Tissue::flat_in_box(&p, lx));
        let h = 1e-6;
        let fd = -(e(t.box_length + h) - e(t.box_length - h)) / (2.0 * h);
        assert!(
            (fd - expected).abs() < 1e-6 * (1.0 + young),
            "{young}: {fd} vs {expected}"
        );
        // mu = 2 h^2 eps to leading order without bulk elasticity
        if eps > 0.0 && eps < 0.01 && young == 0.0 {
            assert!((expected / (2.0 * p.gamma * eps) - 1.0).abs() < 0.05);
        }
    }
}

#[test]
fn energy_is_invariant_under_x_shift_and_relabelling() {
    let p = Params {
        delta: 0.5,
        bm_rigidity: 0.2,
        stroma_modulus: 0.3,
        ..Params::new(8)
    };
    let model = Model::new(&p).unwrap();
    let t = random_state(&p, 0.05, 11, 0.0);
    let e0 = model.energy(&t);
    let mut s = t.clone();
    for k in (0..s.dofs.len()).step_by(2) {
        s.dofs[k] += 0.37;
    }
    assert!((model.energy(&s) - e0).abs() < 1e-12 * e0.abs());
    for k in 1..8 {
        assert!((model.energy(&t.relabelled(k)) - e0).abs() < 1e-12 * e0.abs());
    }
}

#[test]
fn terms_sum_to_the_energy() {
    let p = Params {
        delta: -0.5,
        bm_rigidity: 0.2,
        stroma_modulus: 0.3,
        ..Params::new(8)
    };
    let model = Model::new(&p).unwrap();
    let t = random_state(&p, 0.05, 2, 0.1);
    let terms = model.terms(&t);
    assert!((terms.total() - model.energy(&t)).abs() < 1e-12);
    assert!(terms.bending > 0.0 && terms.stroma > 0.0);
}

#[test]
fn the_hand_written_bending_hessian_holds_on_a_straight_chain() {
    // the flat state: every angle zero, where 1 + cos theta needs its stable form
    let p = Params {
        bm_rigidity: 0.5,
        strain: 0.02,
        ..Params::new(8)
    };
    let model = Model::new(&p).unwrap();
    let t = Tissue::flat(&p).unwrap();
    let mut dual = Vec::new();
    model.for_each_local_hessian_by_duals(&t.dofs, t.box_length, |lh| dual.push(lh.hess.to_vec()));
    let mut fast = Vec::new();
    model.for_each_local_hessian(&t.dofs, Coordinates::absolute(t.box_length), |lh| {
        fast.push(lh.hess.to_vec())
    });
    for (a, b) in dual.iter().flatten().zip(fast.iter().flatten()) {
        assert!((a - b).abs() <= 1e-10 * (1.0 + a.abs()), "{a} vs {b}");
    }
}

#[test]
fn the_hessian_structure_lists_the_entries_in_their_order() {
    for (b, e) in [(0.0, 0.0), (0.3, 0.0), (0.3, 10.0)] {
        let p = Params {
            bm_rigidity: b,
            young_modulus: e,
            ..Params::new(7)
        };
        let model = Model::new(&p).unwrap();
        let t = random_state(&p, 0.05, 3, 0.0);
        let mut with_values = Vec::new();
        model.hessian_entries_in(&t.dofs, Coordinates::absolute(t.box_length), |r, c, _| {
            with_values.push((r, c))
        });
        let mut structure = Vec::new();
        model.hessian_structure(7, |r, c| structure.push((r, c)));
        assert_eq!(with_values, structure);
    }
}

#[test]
fn a_collapsed_edge_has_finite_forces_and_a_zero_subgradient() {
    // apical vertices 2 and 3 merged: a triangular cell
    let p = Params {
        strain: 0.1,
        ..Params::new(6)
    };
    let model = Model::new(&p).unwrap();
    let mut t = Tissue::flat(&p).unwrap();
    let mid = 0.5 * (t.dofs[4 * 2 + 2] + t.dofs[4 * 3 + 2]);
    t.dofs[4 * 2 + 2] = mid;
    t.dofs[4 * 3 + 2] = mid;
    let mut g = vec![0.0; t.dofs.len()];
    let e = model.energy_gradient(&t.dofs, t.box_length, &mut g);
    assert!(e.is_finite() && g.iter().all(|v| v.is_finite()));
    assert!(model.load(&t).is_finite());
    let h = model.hessian_dense(&t.dofs, t.box_length);
    assert!(h.iter().all(|v| v.is_finite()));
    // the edge's own tension adds nothing to the merged pair's net force: moving both
    // vertices together sees only the other terms, as the finite difference says
    let shift = |d: f64| {
        let mut s = t.clone();
        s.dofs[4 * 2 + 3] += d;
        s.dofs[4 * 3 + 3] += d;
        model.energy(&s)
    };
    let fd = (shift(1e-6) - shift(-1e-6)) / 2e-6;
    assert!((fd - (g[4 * 2 + 3] + g[4 * 3 + 3])).abs() < 1e-6, "{fd}");
}

fn nonlocal_stromas() -> [crate::params::Stroma; 3] {
    use crate::params::Stroma;
    [
        Stroma::HalfSpace,
        Stroma::Layer {
            depth: 2.0,
            poisson: 0.3,
        },
        Stroma::Layer {
            depth: 0.3,
            poisson: 0.45,
        },
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// The non-local stroma by FFT: its energy equals the O(N^2) sum, its gradient
    /// central differences of the whole energy, and its load dE/dLx.
    #[test]
    fn nonlocal_stroma_gradient_matches_central_differences(
        n in 3usize..14, k in 0.01..1.0f64, seed in 0u64..1000, which in 0usize..3,
    ) {
        let p = Params { stroma_modulus: k, stroma: nonlocal_stromas()[which], strain: 0.02, ..Params::new(n) };
        let model = Model::new(&p).unwrap();
        let sp = model.spectral.clone().expect("non-local");
        let t = random_state(&p, 0.08, seed, 0.3);
        let yb: Vec<f64> = t.dofs.chunks_exact(4).map(|c| c[1]).collect();
        let fast = sp.energy_gradient(t.box_length, &yb, None);
        let slow = sp.energy_generic(t.box_length, &yb);
        prop_assert!((fast - slow).abs() <= 1e-12 * slow.abs().max(1e-12));
        let mut g = vec![0.0; t.dofs.len()];
        let e = model.energy_gradient(&t.dofs, t.box_length, &mut g);
        prop_assert!((e - model.energy(&t)).abs() <= 1e-12 * e.abs().max(1.0));
        let f = |x: &[f64]| model.energy(&Tissue { dofs: x.to_vec(), box_length: t.box_length });
        for kk in 0..t.dofs.len() {
            let fd = central_difference(f, &t.dofs, kk, 1e-6);
            prop_assert!((fd - g[kk]).abs() <= 1e-6 * (1.0 + g[kk].abs()), "dof {kk}: fd {fd} vs {}", g[kk]);
        }
        // the dense Hessian holds the stroma's block: central differences of the
        // gradient along each basal height (the block alone is linear: exact to round-off)
        let hd = model.hessian_dense(&t.dofs, t.box_length);
        let gradient = |x: &[f64]| { let mut g = vec![0.0; x.len()]; model.energy_gradient(x, t.box_length, &mut g); g };
        for j in 0..n {
            let kk = 4 * j + 1;
            let (mut xp, mut xm) = (t.dofs.clone(), t.dofs.clone());
            xp[kk] += 1e-6;
            xm[kk] -= 1e-6;
            let (gp, gm) = (gradient(&xp), gradient(&xm));
            for r in 0..t.dofs.len() {
                let fd = (gp[r] - gm[r]) / 2e-6;
                prop_assert!((fd - hd[(r, kk)]).abs() <= 1e-5 * (1.0 + fd.abs()), "H[{r}, {kk}]: fd {fd} vs {}", hd[(r, kk)]);
            }
        }
        // the load: -dE/dLx under the affine stretch
        let stretched = |s: f64| {
            let mut u = t.clone();
            for kk in (0..u.dofs.len()).step_by(2) {
                u.dofs[kk] *= 1.0 + s;
            }
            u.box_length *= 1.0 + s;
            model.energy(&u)
        };
        let h = 1e-6;
        let fd = -(stretched(h) - stretched(-h)) / (2.0 * h * t.box_length);
        prop_assert!((fd - model.load(&t)).abs() <= 1e-6 * (1.0 + fd.abs()), "load {} vs fd {fd}", model.load(&t));
    }
}
