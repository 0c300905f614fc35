//! The figure panels. Model points: discrete model only (Bloch thresholds and
//! optima, Newton relaxations); curves: the continuum theory.

use super::plot::{COLORS, Plot};
use super::{Builder, Options, PanelOutput, curve};
use crate::energy::Model;
use crate::error::Result;
use crate::minimize::{Method, Settings, Silent};
use crate::params::Params;
use crate::relax::relax;
use crate::stability::{Optimum, Threshold, optimum, threshold};
use crate::theory::{MuForm, Theory};
use crate::tissue::Tissue;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Ordered parallel map that stops at the first error.
pub(crate) fn par_map<T: Sync, R: Send>(
    xs: &[T],
    f: impl Fn(&T) -> Result<R> + Sync + Send,
) -> Result<Vec<R>> {
    xs.par_iter()
        .map(f)
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}

fn thr(p: &Params) -> Result<Threshold> {
    threshold(p, 1, None)
}

fn opt(p: &Params) -> Result<Optimum> {
    optimum(p, None)
}

/// A Bloch-threshold sweep: (x, value(threshold at params(x)), params(x)) for each x.
fn thr_sweep(
    xs: &[f64],
    params: impl Fn(f64) -> Params + Sync + Send,
    value: impl Fn(&Threshold) -> Option<f64> + Sync + Send,
) -> Result<Vec<(f64, f64, Params)>> {
    par_map(xs, |&x| {
        let p = params(x);
        Ok((x, value(&thr(&p)?).unwrap_or(f64::NAN), p))
    })
}

/// A sweep at the optimal wavelength: (x, value(optimum at params(x)), params(x) at N_opt).
fn opt_sweep(
    xs: &[f64],
    params: impl Fn(f64) -> Params + Sync + Send,
    value: impl Fn(&Optimum) -> Option<f64> + Sync + Send,
) -> Result<Vec<(f64, f64, Params)>> {
    par_map(xs, |&x| {
        let p = params(x);
        let o = opt(&p)?;
        Ok((
            x,
            value(&o).unwrap_or(f64::NAN),
            Params {
                n_cells: o.n_opt,
                ..p
            },
        ))
    })
}

/// Gamma = 4 defaults for N cells.
fn base(n: usize) -> Params {
    Params::new(n)
}

/// The relaxed shape of `p` at strain `eps` (Newton from a fundamental-mode start).
pub(crate) fn relaxed_shape(p: &Params, eps: f64) -> Result<Tissue> {
    let q = p.with_strain(eps);
    let model = Model::new(&q)?;
    let start = Tissue::flat(&q)?.with_mode(0.05);
    let s = Settings {
        tol: 1e-10,
        max_iter: 500,
    };
    Ok(relax(&model, &start, Method::Newton, &s, &mut Silent)?.tissue)
}

fn pick<T: Clone>(full: &[T], quick: bool, every: usize) -> Vec<T> {
    if quick {
        let mut v: Vec<T> = full.iter().step_by(every).cloned().collect();
        if !(full.len() - 1).is_multiple_of(every) {
            v.push(full[full.len() - 1].clone());
        }
        v
    } else {
        full.to_vec()
    }
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (a.ln() + (b.ln() - a.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

const L10: f64 = 10.0;
/// Tissue length of the buckling panels of Figs 2A, 4A, 4C and 4F: q = 2 pi / L = 0.31.
const L20: f64 = 20.0;

/// Fig 1D: critical buckling force vs thickness h at fixed length, h varied by the
/// aspect ratio (Gamma) and by the cell area (a), against mu_0 = pi^2/L^2 and Euler's h^3.
pub fn fig1d(o: Options) -> Result<PanelOutput> {
    let mut plot = Plot::new(
        "Fig 1D: critical buckling force vs thickness (L = 10)",
        "h / sqrt(A0)",
        "mu_c / (Gamma_l)",
    );
    plot.log_x = true;
    plot.log_y = true;
    let mut b = Builder::new("1d", plot);
    // aspect ratio: a = 1, h = sqrt(Gamma), N = L h
    let ns_g = pick(&[15usize, 16, 18, 20, 22, 25, 28, 30], o.quick, 3);
    let by_gamma = par_map(&ns_g, |&n| {
        let h = n as f64 / L10;
        let p = Params {
            gamma: h * h,
            ..base(n)
        };
        Ok((h, thr(&p)?.mu_c, p))
    })?;
    // area at fixed aspect ratio Gamma = 4: h = 2 sqrt(a), N = L / w0 = 40 / h
    let ns_a = pick(&[12usize, 14, 16, 20, 25, 32], o.quick, 2);
    let by_area = par_map(&ns_a, |&n| {
        let h = 40.0 / n as f64;
        let p = Params {
            cell_area: h * h / 4.0,
            ..base(n)
        };
        Ok((h, thr(&p)?.mu_c, p))
    })?;
    // area at fixed aspect ratio and fixed cell number N = 20 (L = 10 sqrt(a) varies)
    let hs_n = pick(&[1.25, 1.6, 2.0, 2.5, 3.2], o.quick, 2);
    let by_area_n = par_map(&hs_n, |&h| {
        let p = Params {
            cell_area: h * h / 4.0,
            ..base(20)
        };
        Ok((h, thr(&p)?.mu_c, p))
    })?;
    let mu0 = Theory::new(&base(20)).mu_0(L10);
    b.model(
        "vertex model, h by aspect ratio (Gamma), L = 10",
        &by_gamma,
        COLORS[1],
    );
    b.model(
        "vertex model, h by cell area (Gamma = 4), L = 10",
        &by_area,
        COLORS[3],
    );
    b.model(
        "vertex model, h by cell area (Gamma = 4), N = 20",
        &by_area_n,
        COLORS[4],
    );
    b.theory(
        "theory mu_0 = pi^2/L^2 (h^0)",
        curve(1.2, 3.6, 50, true, |_| mu0),
        COLORS[0],
        false,
    );
    b.theory(
        "Euler plate ~ h^3 (matched at h = 2)",
        curve(1.2, 3.6, 50, true, |h| mu0 * (h / 2.0).powi(3)),
        COLORS[2],
        true,
    );
    // surface tensions make the energy scale-free: lengths x s => forces unchanged, so at
    // fixed L the area route gives mu_c(L, a) = mu_c(L / sqrt(a), 1) = pi^2 a / L^2
    b.theory(
        "scale invariance pi^2 a / L^2 (area route, fixed L)",
        curve(1.2, 3.6, 50, true, |h| mu0 * h * h / 4.0),
        COLORS[3],
        true,
    );
    let pairs: Vec<(f64, f64)> = by_gamma.iter().map(|(_, m, _)| (*m, mu0)).collect();
    b.check(
        "aspect-ratio route: mu_c vs mu_0 = pi^2/L^2",
        "K = B = Delta = 0, buckling, L = 10",
        &pairs,
        0.0,
        0.05,
    );
    let pairs: Vec<(f64, f64)> = by_area_n.iter().map(|(_, m, _)| (*m, mu0)).collect();
    b.check(
        "area route at fixed N = 20: mu_c vs pi^2/(N w0(a = 1))^2",
        "K = B = Delta = 0, buckling, N = 20",
        &pairs,
        0.0,
        0.05,
    );
    let pairs: Vec<(f64, f64)> = by_area
        .iter()
        .map(|(h, m, _)| (*m, mu0 * h * h / 4.0))
        .collect();
    b.check(
        "area route at fixed L: mu_c vs pi^2 a / L^2 (scale invariance)",
        "K = B = Delta = 0, buckling, L = 10",
        &pairs,
        0.0,
        0.05,
    );
    let pairs: Vec<(f64, f64)> = by_area.iter().map(|(_, m, _)| (*m, mu0)).collect();
    b.check(
        "area route at fixed L: mu_c vs the SI's mu_0,a = q^2/4 = pi^2/L^2 (claimed independent of h)",
        "K = B = Delta = 0, buckling, L = 10 (the SI's claim; see the note in the report)",
        &pairs,
        0.0,
        0.05,
    );
    b.known_disagreement(
        "with surface tensions only the energy is scale-free (lengths x s multiply it by s), so at fixed L the \
         area route must give mu_c = pi^2 a / L^2, which the model does; the SI's mu_0,a = q^2/4 holds with q \
         in units of 1/sqrt(A) = 1/sqrt(a A0), i.e. at fixed cell number N, which the N = 20 series confirms",
    );
    // relaxed shapes, 30 % above threshold
    let shapes: Vec<(&str, Params)> = vec![
        (
            "aspect ratio Gamma = 2.25 (h = 1.5)",
            Params {
                gamma: 2.25,
                ..base(15)
            },
        ),
        ("aspect ratio Gamma = 4 (h = 2)", base(20)),
        (
            "aspect ratio Gamma = 9 (h = 3)",
            Params {
                gamma: 9.0,
                ..base(30)
            },
        ),
        (
            "cell area a = 0.64 (h = 1.6)",
            Params {
                cell_area: 0.64,
                ..base(25)
            },
        ),
        (
            "cell area a = 2.56 (h = 3.2)",
            Params {
                cell_area: 2.56,
                ..base(13)
            },
        ),
    ];
    let shapes = if o.quick {
        shapes[..2].to_vec()
    } else {
        shapes
    };
    let drawn = par_map(&shapes, |(label, p)| {
        let e = thr(p)?.eps_c;
        Ok((
            format!("{label}, eps = 1.3 eps_c = {:.4}", 1.3 * e),
            relaxed_shape(p, 1.3 * e)?,
        ))
    })?;
    for (t, s) in drawn {
        b.drawing(t, s);
    }
    Ok(b.finish())
}

/// One mechanism of a thickness sweep (Figs 2A, 4F).
struct HCase {
    label: &'static str,
    delta: f64,
    b: f64,
    k: f64,
    /// Wrinkling: measured at N_opt; else buckling at L = 20.
    wrinkling: bool,
    tol: f64,
    regime: &'static str,
}

/// Model points against h = sqrt(Gamma) (N = 20 h, L = 20, or N_opt when wrinkling)
/// for each case, the theory curve `theory(case index, Theory)` and a check each.
fn thickness_sweep(
    b: &mut Builder,
    o: Options,
    cases: &[HCase],
    value: impl Fn(&Threshold) -> Option<f64> + Sync + Send,
    theory: impl Fn(usize, &Theory) -> f64,
    color_offset: usize,
) -> Result<()> {
    let ns = pick(&[32usize, 36, 40, 44, 50, 56, 60], o.quick, 3);
    for (k, c) in cases.iter().enumerate() {
        let pts = par_map(&ns, |&n| {
            let h = n as f64 / L20;
            let p = Params {
                gamma: h * h,
                delta: c.delta,
                bm_rigidity: c.b,
                stroma_modulus: c.k,
                ..base(n)
            };
            let p = if c.wrinkling {
                Params {
                    n_cells: opt(&p)?.n_opt,
                    ..p
                }
            } else {
                p
            };
            Ok((h, value(&thr(&p)?).unwrap_or(f64::NAN).abs(), p))
        })?;
        let th = |h: f64| {
            theory(
                k,
                &Theory {
                    gamma: h * h,
                    delta: c.delta,
                    b: c.b,
                    k: c.k,
                    a: 1.0,
                },
            )
            .abs()
        };
        let color = COLORS[k + color_offset];
        b.model(&format!("model {}", c.label), &pts, color);
        b.theory(
            &format!("theory {}", c.label),
            curve(1.55, 3.05, 60, true, th),
            color,
            false,
        );
        let pairs: Vec<(f64, f64)> = pts.iter().map(|(h, v, _)| (*v, th(*h))).collect();
        b.check(c.label, c.regime, &pairs, 0.0, c.tol);
    }
    Ok(())
}

/// Fig 2A: eps_c vs h in each limit.
pub fn fig2a(o: Options) -> Result<PanelOutput> {
    let mut plot = Plot::new(
        "Fig 2A: critical strain vs thickness in each limit (L = 20 when buckling)",
        "h / sqrt(A0)",
        "|eps_c|",
    );
    plot.log_x = true;
    plot.log_y = true;
    let mut b = Builder::new("2a", plot);
    let buck = "buckling, L = 20";
    let case = |label, delta, bm, k, wrinkling, tol, regime| HCase {
        label,
        delta,
        b: bm,
        k,
        wrinkling,
        tol,
        regime,
    };
    let cases = [
        case(
            "eps_0 (K = B = Delta = 0)",
            0.0,
            0.0,
            0.0,
            false,
            0.02,
            buck,
        ),
        case("eps^[B] (B = 0.1)", 0.0, 0.1, 0.0, false, 0.03, buck),
        case(
            "eps^[K] (K = 0.01)",
            0.0,
            0.0,
            0.01,
            true,
            0.03,
            "Delta = B = 0, small K; wrinkling at N_opt",
        ),
        case(
            "eps_buck^[Delta] (Delta = 0.5)",
            0.5,
            0.0,
            0.0,
            false,
            0.03,
            buck,
        ),
        case(
            "|eps_wrink^[Delta]| (Delta = 1.6)",
            1.6,
            0.0,
            0.0,
            true,
            0.15,
            "K = B = 0, |Delta| - sqrt 2 = 0.19 (first order); wrinkling at N_opt",
        ),
    ];
    let theory = |k: usize, t: &Theory| match k {
        0 => t.eps_0(L20),
        1 => t.eps_c_b(L20),
        2 => t.eps_c_k(),
        3 => t.eps_buck(L20),
        _ => t.eps_wrink(),
    };
    thickness_sweep(&mut b, o, &cases, |t| Some(t.eps_c), theory, 0)?;
    Ok(b.finish())
}

/// Fig 2B: eps_c/eps_0 vs B and vs Delta (Gamma = 3.5).
pub fn fig2b(o: Options) -> Result<PanelOutput> {
    let plot = Plot::new(
        "Fig 2B: relative critical strain, Gamma = 3.5, N = 80 (L = 42.8)",
        "B (black), Delta (red)",
        "eps_c / eps_c(B = Delta = 0)",
    );
    let mut b = Builder::new("2b", plot);
    let p0 = Params {
        gamma: 3.5,
        ..base(80)
    };
    let e0 = thr(&p0)?.eps_c;
    let bs = pick(&linspace(0.0, 1.0, 11), o.quick, 3);
    let ds = pick(&linspace(0.0, 1.3, 14), o.quick, 3);
    let ratio = |t: &Threshold| Some(t.eps_c / e0);
    let pb = thr_sweep(
        &bs,
        |x| Params {
            bm_rigidity: x,
            ..p0
        },
        ratio,
    )?;
    let pd = thr_sweep(&ds, |x| Params { delta: x, ..p0 }, ratio)?;
    b.model("model vs B", &pb, COLORS[0]);
    b.theory(
        "theory 1 + 4B",
        curve(0.0, 1.0, 50, false, |x| 1.0 + 4.0 * x),
        COLORS[0],
        false,
    );
    b.model("model vs Delta", &pd, COLORS[1]);
    b.theory(
        "theory 1 - Delta^2/2",
        curve(0.0, 1.35, 50, false, |x| 1.0 - x * x / 2.0),
        COLORS[1],
        false,
    );
    let cb: Vec<(f64, f64)> = pb.iter().map(|(x, y, _)| (*y, 1.0 + 4.0 * x)).collect();
    let cd: Vec<(f64, f64)> = pd.iter().map(|(x, y, _)| (*y, 1.0 - x * x / 2.0)).collect();
    b.check(
        "eps_c/eps_0 vs 1 + 4B",
        "K = Delta = 0, buckling",
        &cb,
        0.0,
        0.03,
    );
    b.check(
        "eps_c/eps_0 vs 1 - Delta^2/2",
        "K = B = 0, |Delta| < sqrt 2, q = 0.15",
        &cd,
        0.1,
        0.05,
    );
    Ok(b.finish())
}

/// Delta where eps_c of a long box (N = 200) changes sign: the discrete Delta_c^[B].
pub(crate) fn delta_c_model(bm: f64) -> Result<f64> {
    let f = |d: f64| -> Result<f64> {
        Ok(thr(&Params {
            delta: d,
            bm_rigidity: bm,
            ..base(200)
        })?
        .eps_c)
    };
    let dc = crate::theory::delta_c(bm);
    let (mut lo, mut hi) = (dc - 0.3, (dc + 0.3).min(3.9));
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if f(mid)? > 0.0 { lo = mid } else { hi = mid }
    }
    Ok(0.5 * (lo + hi))
}

/// Fig 2C: phase diagram B(Delta), buckling vs wrinkling.
pub fn fig2c(o: Options) -> Result<PanelOutput> {
    let plot = Plot::new(
        "Fig 2C: buckling / wrinkling phase diagram (K = 0, Gamma = 4)",
        "Delta",
        "B",
    );
    let mut b = Builder::new("2c", plot);
    let bs = pick(&[0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5], o.quick, 3);
    let pts = par_map(&bs, |&bm| {
        Ok((
            delta_c_model(bm)?,
            bm,
            Params {
                bm_rigidity: bm,
                ..base(200)
            },
        ))
    })?;
    b.model("model: sign change of eps_c (N = 200)", &pts, COLORS[0]);
    b.theory(
        "theory Delta_c = sqrt(2 (1 + 4B))",
        curve(2f64.sqrt(), 2.45, 60, false, |d| (d * d / 2.0 - 1.0) / 4.0),
        COLORS[1],
        false,
    );
    b.note(1.45, 0.42, "buckling");
    b.note(2.0, 0.05, "wrinkling");
    let pairs: Vec<(f64, f64)> = pts
        .iter()
        .map(|(d, bm, _)| (*d, (2.0 * (1.0 + 4.0 * bm)).sqrt()))
        .collect();
    b.check(
        "Delta_c vs sqrt(2 (1 + 4B))",
        "K = 0, N = 200 (q = 0.06)",
        &pairs,
        0.0,
        0.02,
    );
    Ok(b.finish())
}

/// Fig 2D: q0 vs Delta (B = K = 0, Gamma = 4).
pub fn fig2d(o: Options) -> Result<PanelOutput> {
    let plot = Plot::new(
        "Fig 2D: wrinkling wavenumber vs Delta (B = K = 0, Gamma = 4)",
        "Delta",
        "q0 sqrt(A0)",
    );
    let mut b = Builder::new("2d", plot);
    let ds = pick(&[1.45, 1.5, 1.55, 1.6, 1.7, 1.8, 1.9, 2.0, 2.2], o.quick, 3);
    let q0 = |o: &Optimum| o.q0_continuous;
    let pts = opt_sweep(
        &ds,
        |d| Params {
            delta: d,
            ..base(20)
        },
        q0,
    )?;
    let inc = opt_sweep(
        &ds,
        |d| Params {
            delta: d,
            area_modulus: 1e4,
            ..base(20)
        },
        q0,
    )?;
    let th = |d: f64| Theory {
        gamma: 4.0,
        delta: d,
        b: 0.0,
        k: 0.0,
        a: 1.0,
    };
    b.model(
        "vertex model, kappa_A = 100 (parabola through eps_c(N))",
        &pts,
        COLORS[0],
    );
    b.model(
        "vertex model, kappa_A = 1e4 (incompressible limit)",
        &inc,
        COLORS[4],
    );
    b.theory(
        "theory q0^[Delta] (first order)",
        curve(1.4143, 2.25, 80, false, |d| th(d).q0_delta_b()),
        COLORS[1],
        false,
    );
    b.theory(
        "SI exact q0_D_B",
        curve(1.4143, 2.25, 80, false, |d| th(d).q0_delta_b_exact()),
        COLORS[2],
        true,
    );
    b.theory(
        "minimum of the exact root of polinom",
        curve(1.42, 2.25, 40, false, |d| {
            th(d)
                .q0(MuForm::Polynomial)
                .ok()
                .flatten()
                .unwrap_or(f64::NAN)
        }),
        COLORS[3],
        true,
    );
    let near = |v: &[(f64, f64, Params)]| -> Vec<(f64, f64)> {
        v.iter()
            .filter(|(d, _, _)| *d <= 1.65)
            .map(|(d, q, _)| (*q, th(*d).q0_delta_b()))
            .collect()
    };
    b.check(
        "q0 vs q0^[Delta] near Delta_c, incompressible cells",
        "K = B = 0, Delta - sqrt 2 <= 0.24, kappa_A = 1e4 (the theory's cells are incompressible)",
        &near(&inc),
        0.0,
        0.02,
    );
    b.check(
        "q0 vs q0^[Delta] near Delta_c, kappa_A = 100",
        "K = B = 0, Delta - sqrt 2 <= 0.24; area compliance shifts Delta_c by O(1/kappa_A)",
        &near(&pts),
        0.0,
        0.06,
    );
    Ok(b.finish())
}

/// Fig 2E: q0 vs K (Delta = B = 0, Gamma = 4).
pub fn fig2e(o: Options) -> Result<PanelOutput> {
    let mut plot = Plot::new(
        "Fig 2E: wrinkling wavenumber vs stroma modulus (Delta = B = 0, Gamma = 4)",
        "K",
        "q0 sqrt(A0)",
    );
    plot.log_x = true;
    plot.log_y = true;
    let mut b = Builder::new("2e", plot);
    let ks = pick(&logspace(1e-4, 0.1, 7), o.quick, 3);
    let pts = opt_sweep(
        &ks,
        |k| Params {
            stroma_modulus: k,
            ..base(20)
        },
        |o| o.q0_continuous,
    )?;
    let th = |k: f64| Theory {
        gamma: 4.0,
        delta: 0.0,
        b: 0.0,
        k,
        a: 1.0,
    };
    b.model("vertex model", &pts, COLORS[0]);
    b.theory(
        "theory q0^[K] = (2K)^(1/3)",
        curve(8e-5, 0.12, 60, true, |k| th(k).q0_k()),
        COLORS[1],
        false,
    );
    b.theory(
        "SI exact cubic root",
        curve(8e-5, 0.12, 60, true, |k| th(k).q0_k_exact()),
        COLORS[2],
        true,
    );
    let pairs: Vec<(f64, f64)> = pts
        .iter()
        .filter(|(k, _, _)| *k <= 0.011)
        .map(|(k, q, _)| (*q, th(*k).q0_k()))
        .collect();
    b.check(
        "q0 vs (2K)^(1/3)",
        "Delta = B = 0, K <= 0.01",
        &pairs,
        0.0,
        0.02,
    );
    Ok(b.finish())
}

/// Fig 2F: q0^[K,Delta,B]/q0^[K] vs B and vs Delta (Gamma = 3.5, K = 0.1).
pub fn fig2f(o: Options) -> Result<PanelOutput> {
    let plot = Plot::new(
        "Fig 2F: relative wavenumber, Gamma = 3.5, K = 0.1",
        "B (black), Delta (red)",
        "q0 / q0(B = Delta = 0)",
    );
    let mut b = Builder::new("2f", plot);
    let p0 = Params {
        gamma: 3.5,
        stroma_modulus: 0.1,
        ..base(20)
    };
    let q0 = opt(&p0)?.q0_continuous.unwrap_or(f64::NAN);
    let bs = pick(&linspace(0.0, 0.15, 7), o.quick, 3);
    let ds = pick(&linspace(-0.6, 0.6, 9), o.quick, 2);
    let ratio = |o: &Optimum| o.q0_continuous.map(|q| q / q0);
    let qb = opt_sweep(
        &bs,
        |x| Params {
            bm_rigidity: x,
            ..p0
        },
        ratio,
    )?;
    let qd = opt_sweep(&ds, |x| Params { delta: x, ..p0 }, ratio)?;
    b.model("model vs B", &qb, COLORS[0]);
    b.theory(
        "theory 1 - 8B/6",
        curve(0.0, 0.15, 30, false, |x| 1.0 - 8.0 * x / 6.0),
        COLORS[0],
        false,
    );
    b.model("model vs Delta", &qd, COLORS[1]);
    b.theory(
        "theory 1 + Delta^2/6",
        curve(-0.6, 0.6, 50, false, |x| 1.0 + x * x / 6.0),
        COLORS[1],
        false,
    );
    let cb: Vec<(f64, f64)> = qb
        .iter()
        .map(|(x, y, _)| (*y, 1.0 - 8.0 * x / 6.0))
        .collect();
    let cd: Vec<(f64, f64)> = qd.iter().map(|(x, y, _)| (*y, 1.0 + x * x / 6.0)).collect();
    b.check(
        "q0 ratio vs 1 - 8B/6",
        "K = 0.1 (q0 = 0.58, not small), first order in B <= 0.15",
        &cb,
        0.0,
        0.08,
    );
    b.check(
        "q0 ratio vs 1 + Delta^2/6",
        "K = 0.1, small Delta (the Delta-odd term enters at the next order)",
        &cd,
        0.0,
        0.03,
    );
    Ok(b.finish())
}

/// Delta where tau of the fundamental mode of N cells changes sign (bisection).
fn delta_i_model(p: &Params) -> Result<f64> {
    let f = |d: f64| -> Result<f64> { Ok(thr(&Params { delta: d, ..*p })?.tau.unwrap_or(0.0)) };
    let (mut lo, mut hi) = (-0.2, 0.6);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if f(mid)? > 0.0 { lo = mid } else { hi = mid }
    }
    Ok(0.5 * (lo + hi))
}

/// Fig 3B: phase diagram Delta(B, K): in-phase below the surface Delta_i, anti-phase above.
pub fn fig3b(o: Options) -> Result<PanelOutput> {
    let mut plot = Plot::new(
        "Fig 3B: phase inversion Delta_i(B, K), Gamma = 4",
        "K",
        "Delta_i",
    );
    plot.log_x = true;
    let mut b = Builder::new("3b", plot);
    let ks = pick(&[0.003, 0.01, 0.02, 0.05, 0.1], o.quick, 2);
    for (j, bm) in [0.0, 0.1, 0.2].iter().enumerate() {
        let pts = par_map(&ks, |&k| {
            let p = Params {
                stroma_modulus: k,
                bm_rigidity: *bm,
                ..base(20)
            };
            let n = opt(&p)?.n_opt;
            let pn = Params { n_cells: n, ..p };
            Ok((k, delta_i_model(&pn)?, pn))
        })?;
        let th = |k: f64| {
            Theory {
                gamma: 4.0,
                delta: 0.0,
                b: *bm,
                k,
                a: 1.0,
            }
            .delta_i()
        };
        b.model(&format!("model, B = {bm}"), &pts, COLORS[j]);
        b.theory(
            &format!("theory Delta_i, B = {bm}"),
            curve(0.0025, 0.12, 50, true, th),
            COLORS[j],
            false,
        );
        let pairs: Vec<(f64, f64)> = pts.iter().map(|(k, d, _)| (*d, th(*k))).collect();
        b.check(
            &format!("Delta_i vs 2^(-1/3) K^(2/3)/(1 - 4B/3), B = {bm}"),
            "small K, B; at N_opt",
            &pairs,
            0.0,
            0.15,
        );
    }
    b.note(0.004, 0.12, "anti-phase above");
    b.note(0.03, 0.005, "in phase below");
    Ok(b.finish())
}

/// Fig 3C: optimal relaxed shapes, cells coloured by phase.
pub fn fig3c(o: Options) -> Result<PanelOutput> {
    let plot = Plot::new(
        "Fig 3C: thickness modulation of the relaxed shapes (Gamma = 4)",
        "shape",
        "tau (relaxed)",
    );
    let mut b = Builder::new("3c", plot);
    let cases: Vec<(f64, f64, f64)> = vec![
        (0.0, 0.1, 0.0),
        (0.5, 0.0, 0.0),
        (0.0, 0.0, 0.05),
        (0.3, 0.0, 0.05),
        (1.6, 0.0, 0.0),
    ];
    let cases = if o.quick { cases[..3].to_vec() } else { cases };
    let shapes = par_map(&cases, |&(d, bm, k)| {
        let p = Params {
            delta: d,
            bm_rigidity: bm,
            stroma_modulus: k,
            ..base(20)
        };
        let wrinkles = crate::theory::theory_wrinkles(&p);
        let p = if wrinkles {
            Params {
                n_cells: opt(&p)?.n_opt,
                ..p
            }
        } else {
            p
        };
        let e = thr(&p)?.eps_c;
        let eps = e + 0.3 * e.abs().max(0.003);
        let s = relaxed_shape(&p, eps)?;
        Ok((p, eps, s))
    })?;
    let mut pts = Vec::new();
    for (i, (p, eps, s)) in shapes.into_iter().enumerate() {
        let m = s.mode_shape();
        let title = format!(
            "Delta = {}, B = {}, K = {}, N = {}, eps = {:.4}: tau = {:.3e} ({})",
            p.delta,
            p.bm_rigidity,
            p.stroma_modulus,
            p.n_cells,
            eps,
            m.tau.unwrap_or(0.0),
            m.phase.as_str()
        );
        pts.push((i as f64 + 1.0, m.tau.unwrap_or(0.0), p));
        b.drawing(title, s);
    }
    b.model(
        "relaxed shapes (blue: in phase, orange: anti-phase)",
        &pts,
        COLORS[0],
    );
    Ok(b.finish())
}

/// Fig 4A: tau vs B (K = Delta = 0, N = 20, L = 10).
pub fn fig4a(o: Options) -> Result<PanelOutput> {
    let plot = Plot::new(
        "Fig 4A: thickness modulation vs B (K = Delta = 0, Gamma = 4, L = 20)",
        "B",
        "tau",
    );
    let mut b = Builder::new("4a", plot);
    let bs = pick(&linspace(0.0, 1.0, 11), o.quick, 3);
    let pts = thr_sweep(
        &bs,
        |x| Params {
            bm_rigidity: x,
            ..base(40)
        },
        |t| Some(t.tau.unwrap_or(0.0)),
    )?;
    let th = |x: f64| {
        Theory {
            gamma: 4.0,
            delta: 0.0,
            b: x,
            k: 0.0,
            a: 1.0,
        }
        .tau_b(L20)
    };
    b.model("vertex model (in phase)", &pts, COLORS[2]);
    b.theory(
        "theory tau^[B] = 4 pi^4 B / L^4",
        curve(0.0, 1.0, 40, false, th),
        COLORS[0],
        false,
    );
    let pairs: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| p.0 > 0.0)
        .map(|(x, t, _)| (*t, th(*x)))
        .collect();
    b.check(
        "tau vs tau^[B]",
        "K = Delta = 0, buckling, L = 20",
        &pairs,
        0.0,
        0.05,
    );
    Ok(b.finish())
}

/// Fig 4B: tau vs K (Delta = B = 0), at the optimal wavelength.
pub fn fig4b(o: Options) -> Result<PanelOutput> {
    let mut plot = Plot::new(
        "Fig 4B: thickness modulation vs K (Delta = B = 0, Gamma = 4)",
        "K",
        "tau",
    );
    plot.log_x = true;
    plot.log_y = true;
    let mut b = Builder::new("4b", plot);
    let ks = pick(&logspace(1e-4, 0.1, 7), o.quick, 3);
    let pts = opt_sweep(
        &ks,
        |k| Params {
            stroma_modulus: k,
            ..base(20)
        },
        |o| o.tau,
    )?;
    let th = |k: f64| {
        Theory {
            gamma: 4.0,
            delta: 0.0,
            b: 0.0,
            k,
            a: 1.0,
        }
        .tau_k()
    };
    b.model("vertex model at N_opt (in phase)", &pts, COLORS[2]);
    b.theory(
        "theory tau^[K] = 2^(-5/3) K^(4/3)",
        curve(8e-5, 0.12, 60, true, th),
        COLORS[0],
        false,
    );
    let pairs: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| p.0 <= 0.011)
        .map(|(k, t, _)| (*t, th(*k)))
        .collect();
    b.check(
        "tau vs tau^[K]",
        "Delta = B = 0, K <= 0.01",
        &pairs,
        0.0,
        0.06,
    );
    Ok(b.finish())
}

/// Fig 4C: tau vs Delta in the buckling regime (K = B = 0, L = 10).
pub fn fig4c(o: Options) -> Result<PanelOutput> {
    let plot = Plot::new(
        "Fig 4C: thickness modulation vs Delta, buckling (K = B = 0, L = 20)",
        "Delta",
        "tau",
    );
    let mut b = Builder::new("4c", plot);
    let ds = pick(&linspace(-1.2, 1.2, 13), o.quick, 3);
    let pts = thr_sweep(
        &ds,
        |d| Params {
            delta: d,
            ..base(40)
        },
        |t| Some(t.tau.unwrap_or(0.0)),
    )?;
    let th = |d: f64| {
        Theory {
            gamma: 4.0,
            delta: d,
            b: 0.0,
            k: 0.0,
            a: 1.0,
        }
        .tau_buck(L20)
    };
    b.model("vertex model", &pts, COLORS[1]);
    b.theory(
        "theory tau_buck^[Delta] (SI, with the L^-4 term)",
        curve(-1.25, 1.25, 60, false, th),
        COLORS[0],
        false,
    );
    b.theory(
        "-pi^2 Delta / L^2",
        curve(-1.25, 1.25, 60, false, |d| -PI * PI * d / (L20 * L20)),
        COLORS[2],
        true,
    );
    b.note(-1.1, -0.015, "in phase (tau > 0) for Delta < 0");
    let pairs: Vec<(f64, f64)> = pts.iter().map(|(d, t, _)| (*t, th(*d))).collect();
    b.check(
        "tau vs tau_buck^[Delta]",
        "K = B = 0, |Delta| < sqrt 2, L = 20",
        &pairs,
        0.1,
        0.05,
    );
    Ok(b.finish())
}

/// Fig 4D: tau vs Delta in the wrinkling regime (K = B = 0), at the optimal wavelength.
pub fn fig4d(o: Options) -> Result<PanelOutput> {
    let plot = Plot::new(
        "Fig 4D: thickness modulation vs Delta, wrinkling (K = B = 0)",
        "Delta",
        "tau",
    );
    let mut b = Builder::new("4d", plot);
    let half = pick(&[1.45, 1.5, 1.55, 1.6, 1.7, 1.8, 2.0], o.quick, 3);
    let ds: Vec<f64> = half
        .iter()
        .map(|d| -d)
        .rev()
        .chain(half.iter().copied())
        .collect();
    let pts = opt_sweep(
        &ds,
        |d| Params {
            delta: d,
            ..base(20)
        },
        |o| o.tau,
    )?;
    let th = |d: f64| {
        Theory {
            gamma: 4.0,
            delta: d,
            b: 0.0,
            k: 0.0,
            a: 1.0,
        }
        .tau_wrink()
    };
    b.model("vertex model at N_opt", &pts, COLORS[1]);
    b.theory(
        "theory tau_wrink^[Delta] (first order)",
        curve(1.4143, 2.05, 40, false, th),
        COLORS[0],
        false,
    );
    b.theory(
        "theory tau_wrink^[Delta] (Delta < 0)",
        curve(-2.05, -1.4143, 40, false, th),
        COLORS[0],
        false,
    );
    let near: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| p.0.abs() <= 1.55)
        .map(|(d, t, _)| (*t, th(*d)))
        .collect();
    b.check(
        "tau vs tau_wrink^[Delta] near Delta_c",
        "K = B = 0, |Delta| - sqrt 2 <= 0.14 (first order)",
        &near,
        0.0,
        0.25,
    );
    Ok(b.finish())
}

/// Fig 4E: analytic tau^[K,Delta,B] against the vertex model (B = 0, 0 < K < 0.1, -0.1 < Delta < 0.3).
pub fn fig4e(o: Options) -> Result<PanelOutput> {
    let plot = Plot::new(
        "Fig 4E: analytic vs vertex-model tau (B = 0, Gamma = 4)",
        "tau (vertex model, N_opt)",
        "tau^[K,Delta,B] (theory)",
    );
    let mut b = Builder::new("4e", plot);
    let ks = pick(&[0.01, 0.03, 0.05, 0.1], o.quick, 2);
    let ds = pick(&[-0.1, 0.0, 0.1, 0.2, 0.3], o.quick, 2);
    let grid: Vec<(f64, f64)> = ks
        .iter()
        .flat_map(|&k| ds.iter().map(move |&d| (k, d)))
        .collect();
    let pts = par_map(&grid, |&(k, d)| {
        let p = Params {
            stroma_modulus: k,
            delta: d,
            ..base(20)
        };
        let o = opt(&p)?;
        let th = Theory::new(&p).tau_k_delta_b();
        Ok((
            o.tau.unwrap_or(f64::NAN),
            th,
            Params {
                n_cells: o.n_opt,
                ..p
            },
        ))
    })?;
    let lim = pts
        .iter()
        .fold(0.0f64, |m, p| m.max(p.0.abs()).max(p.1.abs()))
        * 1.05;
    b.model("grid K x Delta", &pts, COLORS[1]);
    b.theory("y = x", vec![(-lim, -lim), (lim, lim)], COLORS[0], false);
    let pairs: Vec<(f64, f64)> = pts.iter().map(|(m, t, _)| (*m, *t)).collect();
    b.check(
        "tau vs tau^[K,Delta,B]",
        "B = 0, 0.01 <= K <= 0.1, -0.1 <= Delta <= 0.3 (small K, Delta)",
        &pairs,
        0.1,
        0.5,
    );
    Ok(b.finish())
}

/// Fig 4F: |tau| vs h for B = 0.1, K = 0.1, Delta = 0.6 (buckling) and Delta = 1.6 (wrinkling).
pub fn fig4f(o: Options) -> Result<PanelOutput> {
    let mut plot = Plot::new(
        "Fig 4F: |tau| vs thickness for each mechanism (L = 20 when buckling)",
        "h / sqrt(A0)",
        "|tau|",
    );
    plot.log_y = true;
    let mut b = Builder::new("4f", plot);
    let wr = "one mechanism alone; K = 0.1 and Delta - sqrt 2 = 0.19 lie beyond the small-parameter expansions";
    let bk = "one mechanism alone; q = 0.31 but q h reaches 0.94 at h = 3: O((q h)^2) corrections";
    let case = |label, delta, bm, k, wrinkling, tol, regime| HCase {
        label,
        delta,
        b: bm,
        k,
        wrinkling,
        tol,
        regime,
    };
    let cases = [
        case("tau^[B] (B = 0.1)", 0.0, 0.1, 0.0, false, 0.1, bk),
        case("tau^[K] (K = 0.1)", 0.0, 0.0, 0.1, true, 0.3, wr),
        case(
            "tau_buck^[Delta] (Delta = 0.6)",
            0.6,
            0.0,
            0.0,
            false,
            0.1,
            bk,
        ),
        case(
            "tau_wrink^[Delta] (Delta = 1.6)",
            1.6,
            0.0,
            0.0,
            true,
            0.3,
            wr,
        ),
    ];
    let theory = |k: usize, t: &Theory| match k {
        0 => t.tau_b(L20),
        1 => t.tau_k(),
        2 => t.tau_buck(L20),
        _ => t.tau_wrink(),
    };
    thickness_sweep(&mut b, o, &cases, |t| t.tau, theory, 1)?;
    Ok(b.finish())
}
