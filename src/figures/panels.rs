//! The figure panels. Model points: discrete model only (Bloch thresholds and
//! optima, Newton relaxations); curves: the continuum theory.

use super::configs::{self, Point, grid, points, series};
use super::justify::{
    Comparison, Path, closer, longer, longer24, smaller, softer, weaker_b, weaker_delta,
};
use super::{Builder, Options, PanelOutput, curve};
use crate::error::Result;
use crate::minimize::Settings;
use crate::params::Params;
use crate::plot::{Chart, PALETTE as COLORS, Scale};
use crate::relax::relax_from_flat;
use crate::render;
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

/// Gamma = 4 defaults for N cells.
fn base(n: usize) -> Params {
    Params::new(n)
}

/// The relaxed shape of `p` at strain `eps` (Newton from a fundamental-mode start).
pub(crate) fn relaxed_shape(p: &Params, eps: f64) -> Result<Tissue> {
    let q = p.with_strain(eps);
    Ok(relax_from_flat(&q, &Settings::default())?.tissue)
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

const L10: f64 = 10.0;
/// Tissue length of the buckling panels of Figs 2A, 4A, 4C and 4F: q = 2 pi / L = 0.31.
const L20: f64 = 20.0;

/// Fig 1D: critical buckling force vs thickness h at fixed length, h varied by the
/// aspect ratio (Gamma) and by the cell area (a), against mu_0 = pi^2/L^2 and Euler's h^3.
pub fn fig1d(o: Options) -> Result<PanelOutput> {
    let mut plot = Chart::new(
        "Fig 1D: critical buckling force vs thickness (L = 10)",
        "h / sqrt(A0)",
        "mu_c / (Gamma_l)",
    );
    plot.x.scale = Scale::Log;
    plot.y.scale = Scale::Log;
    let mut b = Builder::new("1d", plot);
    // the three ways of varying h (figures/1d_*.toml): by the aspect ratio
    // (Gamma = h^2, N = L h), by the cell area at fixed L (N = 40 / h) and by the
    // cell area at N = 20
    let mu = |name: &str, every: usize, h: fn(&Point) -> f64| -> Result<Vec<(f64, f64, Params)>> {
        Ok(points(&grid(name, o.quick, every)?)?
            .iter()
            .map(|p| (h(p), p.num("mu_c").unwrap_or(f64::NAN), p.params))
            .collect())
    };
    let by_gamma = mu("1d_gamma", 3, |p| {
        p.input("n_cells").unwrap_or(f64::NAN) / L10
    })?;
    let by_area = mu("1d_area", 2, |p| {
        40.0 / p.input("n_cells").unwrap_or(f64::NAN)
    })?;
    let by_area_n = mu("1d_area_n20", 2, |p| {
        (4.0 * p.input("cell_area").unwrap_or(f64::NAN)).sqrt()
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
    let mu_c = |p: &Params| Ok(thr(p)?.mu_c);
    let mu_0 = |p: &Params| Theory::new(p).mu_0(p.theory_length() / p.cell_area.sqrt());
    let scale_free = |p: &Params| Theory::new(p).mu_0(p.theory_length()) * p.cell_area;
    let finite_strain = "the flat state's finite strain (its load is mu = Gamma [(1 - eps)^-2 - 1] = 2 h^2 eps \
        (1 + 3 eps/2 + ...), so mu_c exceeds the linear theory by 3 eps_c / 2, up to 3.3 % here) and the discrete \
        model's O(q^2) corrections; the area compliance does not enter mu_c";
    let cmp = |b: &mut Builder,
               what: &str,
               regime: &str,
               pts: &[(f64, f64, Params)],
               th: &(dyn Fn(&Params) -> f64 + Sync)| {
        let c = Comparison {
            what,
            regime,
            points: pts.iter().map(|p| p.2).collect(),
            model: &mu_c,
            theory: th,
            floor: 0.0,
        };
        let panel = model_vs(pts, th);
        b.compare(&c, &panel, &longer(finite_strain))
    };
    cmp(
        &mut b,
        "aspect-ratio route: mu_c vs mu_0 = pi^2/L^2",
        "K = B = Delta = 0, buckling, L = 10",
        &by_gamma,
        &mu_0,
    )?;
    cmp(
        &mut b,
        "area route at fixed N = 20: mu_c vs pi^2/(N w0(a = 1))^2",
        "K = B = Delta = 0, buckling, N = 20",
        &by_area_n,
        &mu_0,
    )?;
    cmp(
        &mut b,
        "area route at fixed L: mu_c vs pi^2 a / L^2 (scale invariance)",
        "K = B = Delta = 0, buckling, L = 10",
        &by_area,
        &scale_free,
    )?;
    let pairs: Vec<(f64, f64)> = by_area.iter().map(|(_, m, _)| (*m, mu0)).collect();
    b.check(
        "area route at fixed L: mu_c vs the SI's mu_0,a = q^2/4 = pi^2/L^2 (claimed independent of h)",
        "K = B = Delta = 0, buckling, L = 10 (the SI's claim; see the note)",
        &pairs,
        0.0,
        0.05,
    );
    b.error_model(
        "The SI claims mu_c = q^2/4 independent of h when h changes through the cell area at fixed L. The \
         tolerance is that of the aspect-ratio route (finite strain and O(q^2), a few per cent): the claim holds \
         or it does not.",
    );
    b.known_disagreement(
        "With surface tensions only, the energy is scale-free: multiplying every length by s multiplies the \
         energy by s (the area term follows when kappa_A scales as s^-3; at kappa_A = 100 its share is below 1 %). \
         Lengths are in units of sqrt(A0), and a cell of area a = s^2 is the unit cell scaled by s, so a tissue of \
         length L made of cells of area a is the unit-area tissue of length L / sqrt(a): its critical force is \
         mu_c(L, a) = mu_c(L / sqrt(a), 1) = pi^2 a / L^2, which grows as h^2 at fixed L (h = 2 sqrt(a) at \
         Gamma = 4). The model gives exactly this (the green series follows pi^2 a / L^2 within the finite-strain \
         deviation of the other routes), not the SI's mu_0,a = q^2/4 independent of h. The SI's statement holds \
         with q in units of 1/sqrt(a A0), i.e. at fixed cell number N, which the N = 20 series (purple) confirms.",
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
            format!(
                "{label}: relaxed at eps = {:.4} (1.3 x its eps_c = {e:.4})",
                1.3 * e
            ),
            relaxed_shape(p, 1.3 * e)?,
            *p,
        ))
    })?;
    for (t, s, p) in drawn {
        b.drawing(t, s, &p);
    }
    Ok(b.finish())
}

/// One mechanism of a thickness sweep (Figs 2A, 4F).
struct HCase {
    label: &'static str,
    /// Its sweep over h, `figures/{config}.toml`.
    config: &'static str,
    delta: f64,
    b: f64,
    k: f64,
    /// Wrinkling: measured at the optimal wavenumber; else buckling at L = 20.
    wrinkling: bool,
    regime: &'static str,
    /// The error model: the path toward the theory's regime.
    path: Path,
}

/// (eps_c, tau) of p: of its box, or at the continuous optimal wavenumber when `wrinkling`.
fn thr_at(p: &Params, wrinkling: bool) -> Result<(f64, Option<f64>)> {
    if wrinkling {
        let o = opt(p)?;
        match (o.eps_c_continuous, o.q0_continuous) {
            (Some(e), Some(_)) => Ok((e, o.tau_continuous)),
            _ => Ok((o.eps_c, o.tau)),
        }
    } else {
        let t = thr(p)?;
        Ok((t.eps_c, t.tau))
    }
}

/// Model points against h = sqrt(Gamma) (N = 20 h, L = 20, or the optimal wavenumber when wrinkling)
/// for each case, the theory curve `theory(case index, Theory, L)` and a comparison each.
fn thickness_sweep(
    b: &mut Builder,
    o: Options,
    cases: &[HCase],
    value: fn((f64, Option<f64>)) -> Option<f64>,
    theory: fn(usize, &Theory, f64) -> f64,
    color_offset: usize,
) -> Result<()> {
    for (k, c) in cases.iter().enumerate() {
        // the case's sweep (figures/h_*.toml): N = 20 h zipped with Gamma = h^2
        let pts: Vec<(f64, f64, Params)> = points(&grid(c.config, o.quick, 3)?)?
            .into_iter()
            .map(|pt| {
                let n = pt.input("n_cells").unwrap_or(f64::NAN);
                let t = if c.wrinkling {
                    match (pt.num("eps_c_continuous"), pt.num("q0_continuous")) {
                        (Some(e), Some(_)) => (e, pt.num("tau_continuous")),
                        _ => (pt.num("eps_c").unwrap_or(f64::NAN), pt.num("tau")),
                    }
                } else {
                    (pt.num("eps_c").unwrap_or(f64::NAN), pt.num("tau"))
                };
                // the box of the grid's N (not N_opt): the buckling comparisons' box
                let p = Params {
                    n_cells: n as usize,
                    ..pt.params
                };
                (n / L20, value(t).unwrap_or(f64::NAN).abs(), p)
            })
            .collect();
        let th_h = |h: f64| {
            theory(
                k,
                &Theory {
                    gamma: h * h,
                    delta: c.delta,
                    b: c.b,
                    k: c.k,
                    a: 1.0,
                },
                L20,
            )
            .abs()
        };
        let color = COLORS[k + color_offset];
        b.model(&format!("model {}", c.label), &pts, color);
        b.theory(
            &format!("theory {}", c.label),
            curve(1.55, 3.05, 60, true, th_h),
            color,
            // alternate solid and dashed, so that coinciding curves stay visible
            k % 2 == 1,
        );
        let wr = c.wrinkling;
        let model = move |p: &Params| Ok(value(thr_at(p, wr)?).unwrap_or(f64::NAN).abs());
        let th = move |p: &Params| theory(k, &Theory::new(p), p.theory_length()).abs();
        let cmp = Comparison {
            what: c.label,
            regime: c.regime,
            points: pts.iter().map(|p| p.2).collect(),
            model: &model,
            theory: &th,
            floor: 0.0,
        };
        b.compare(&cmp, &model_vs(&pts, &th), &c.path)?;
    }
    Ok(())
}

/// (model value, theory value) of each point.
fn model_vs(
    pts: &[(f64, f64, Params)],
    theory: &(dyn Fn(&Params) -> f64 + Sync),
) -> Vec<(f64, f64)> {
    pts.iter().map(|(_, y, p)| (*y, theory(p))).collect()
}

/// What a buckling comparison at finite L neglects.
const BUCKLING: &str = "the next order of the small-q expansion, relative O(q^2) (q = 2 pi/L = 0.31 at L = 20), \
    and the area compliance, relative O(h / kappa_A) (the theory's cells are incompressible)";
/// What tau_buck (with its L^-4 term) neglects at finite L.
const BUCKLING4: &str = "the next orders of the small-q expansion (the SI's form includes a q^2 correction; what \
    it misses is O(q^2), the rest O(q^4), large where q h approaches 1) and the area compliance O(h / kappa_A)";
/// What a stroma comparison at finite K neglects.
const STROMA: &str = "the next order of the small-K expansion, relative O(K^(2/3)), and the area compliance O(1/kappa_A)";
/// What a first-order wrinkling form neglects.
const WRINKLING: &str = "the next order in |Delta| - Delta_c (the form is first order) and the shift of Delta_c by the \
    area compliance, O(1/kappa_A) against |Delta| - Delta_c";

/// Fig 2A: eps_c vs h in each limit.
pub fn fig2a(o: Options) -> Result<PanelOutput> {
    let mut plot = Chart::new(
        "Fig 2A: critical strain vs thickness in each limit (L = 20 when buckling)",
        "h / sqrt(A0)",
        "|eps_c|",
    );
    plot.x.scale = Scale::Log;
    plot.y.scale = Scale::Log;
    let mut b = Builder::new("2a", plot);
    let buck = "buckling, L = 20";
    let case = |label, config, delta, bm, k, wrinkling, regime, path| HCase {
        label,
        config,
        delta,
        b: bm,
        k,
        wrinkling,
        regime,
        path,
    };
    let cases = [
        case(
            "eps_0 (K = B = Delta = 0)",
            "h_buckling",
            0.0,
            0.0,
            0.0,
            false,
            buck,
            longer(BUCKLING),
        ),
        case(
            "eps^[B] (B = 0.1)",
            "h_bm",
            0.0,
            0.1,
            0.0,
            false,
            buck,
            longer(BUCKLING),
        ),
        case(
            "eps^[K] (K = 0.01)",
            "h_stroma_001",
            0.0,
            0.0,
            0.01,
            true,
            "Delta = B = 0, small K; wrinkling at the optimal wavenumber",
            softer(STROMA),
        ),
        case(
            "eps_buck^[Delta] (Delta = 0.5)",
            "h_delta_05",
            0.5,
            0.0,
            0.0,
            false,
            buck,
            longer(BUCKLING),
        ),
        case(
            "|eps_wrink^[Delta]| (Delta = 1.6)",
            "h_delta_16",
            1.6,
            0.0,
            0.0,
            true,
            "K = B = 0, |Delta| - sqrt 2 = 0.19 (first order); wrinkling at the optimal wavenumber",
            closer(WRINKLING),
        ),
    ];
    let theory = |k: usize, t: &Theory, l: f64| match k {
        0 => t.eps_0(l),
        1 => t.eps_c_b(l),
        2 => t.eps_c_k(),
        3 => t.eps_buck(l),
        _ => t.eps_wrink(),
    };
    thickness_sweep(&mut b, o, &cases, |t| Some(t.0), theory, 0)?;
    Ok(b.finish())
}

/// Fig 2B: eps_c/eps_0 vs B and vs Delta (Gamma = 3.5).
pub fn fig2b(o: Options) -> Result<PanelOutput> {
    let plot = Chart::new(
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
    let ratio = |t: &Point| t.num("eps_c").map(|e| e / e0);
    let pb = series(&points(&grid("2b_bm", o.quick, 3)?)?, "bm_rigidity", ratio);
    let pd = series(&points(&grid("2b_delta", o.quick, 3)?)?, "delta", ratio);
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
    // the ratio to the B = Delta = 0 threshold of the same box, recomputed along the path
    let ratio_model = |p: &Params| {
        let e0 = thr(&Params {
            bm_rigidity: 0.0,
            delta: 0.0,
            ..*p
        })?
        .eps_c;
        Ok(thr(p)?.eps_c / e0)
    };
    let th_b = |p: &Params| 1.0 + 4.0 * p.bm_rigidity;
    let th_d = |p: &Params| 1.0 - p.delta * p.delta / 2.0;
    for (what, regime, pts, th, floor) in [
        (
            "eps_c/eps_0 vs 1 + 4B",
            "K = Delta = 0, buckling, N = 80",
            &pb,
            &th_b as &(dyn Fn(&Params) -> f64 + Sync),
            0.0,
        ),
        (
            "eps_c/eps_0 vs 1 - Delta^2/2",
            "K = B = 0, |Delta| < sqrt 2, N = 80 (q = 0.15)",
            &pd,
            &th_d,
            0.1,
        ),
    ] {
        let c = Comparison {
            what,
            regime,
            points: pts.iter().map(|p| p.2).collect(),
            model: &ratio_model,
            theory: th,
            floor,
        };
        let panel: Vec<(f64, f64)> = pts.iter().map(|(_, y, p)| (*y, th(p))).collect();
        b.compare(&c, &panel, &longer(BUCKLING))?;
    }
    Ok(b.finish())
}

/// Delta > 0 where eps_c of the box of `p` changes sign (bisection to 1e-9).
pub(crate) fn delta_c_of(p: &Params) -> Result<f64> {
    let f = |d: f64| -> Result<f64> { Ok(thr(&Params { delta: d, ..*p })?.eps_c) };
    let dc = crate::theory::delta_c(p.bm_rigidity);
    let (mut lo, mut hi) = (dc - 0.3, (dc + 0.3).min(0.999 * p.gamma));
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if f(mid)? > 0.0 { lo = mid } else { hi = mid }
    }
    Ok(0.5 * (lo + hi))
}

/// Fig 2C: phase diagram B(Delta), buckling vs wrinkling.
pub fn fig2c(o: Options) -> Result<PanelOutput> {
    let plot = Chart::new(
        "Fig 2C: buckling / wrinkling phase diagram (K = 0, Gamma = 4)",
        "Delta",
        "B",
    );
    let mut b = Builder::new("2c", plot);
    // the boundary task of figures/2c.toml: the Delta of eps_c's sign change, per B
    let pts: Vec<(f64, f64, Params)> = points(&grid("2c", o.quick, 3)?)?
        .iter()
        .map(|p| {
            let d = p.num("boundary").unwrap_or(f64::NAN);
            (d, p.params.bm_rigidity, p.params)
        })
        .collect();
    // shade the model's regions: wrinkling right of its boundary, buckling left
    let edge: Vec<(f64, f64)> = pts.iter().map(|(d, bm, _)| (*d, *bm)).collect();
    let (first, last) = (edge[0], edge[edge.len() - 1]);
    let inf = f64::INFINITY;
    let mut wr = vec![(first.0, -inf)];
    wr.extend(&edge);
    wr.extend([(last.0, inf), (inf, inf), (inf, -inf)]);
    let mut bk = vec![(-inf, -inf), (first.0, -inf)];
    bk.extend(&edge);
    bk.extend([(last.0, inf), (-inf, inf)]);
    b.region("buckling (model)", bk, crate::render::IN_PHASE);
    b.region("wrinkling (model)", wr, crate::render::ANTI_PHASE);
    b.model("model: sign change of eps_c (N = 200)", &pts, COLORS[0]);
    b.theory(
        "theory Delta_c = sqrt(2 (1 + 4B))",
        curve(2f64.sqrt(), 2.45, 60, false, |d| (d * d / 2.0 - 1.0) / 4.0),
        COLORS[1],
        false,
    );
    let model = |p: &Params| delta_c_of(p);
    let th = |p: &Params| crate::theory::delta_c(p.bm_rigidity);
    let c = Comparison {
        what: "Delta_c vs sqrt(2 (1 + 4B))",
        regime: "K = 0, N = 200 (q = 0.06)",
        points: pts.iter().map(|p| p.2).collect(),
        model: &model,
        theory: &th,
        floor: 0.0,
    };
    let panel: Vec<(f64, f64)> = pts.iter().map(|(d, _, p)| (*d, th(p))).collect();
    b.compare(&c, &panel, &longer(BUCKLING))?;
    Ok(b.finish())
}

/// Fig 2D: q0 vs Delta (B = K = 0, Gamma = 4).
pub fn fig2d(o: Options) -> Result<PanelOutput> {
    let plot = Chart::new(
        "Fig 2D: wrinkling wavenumber vs Delta (B = K = 0, Gamma = 4)",
        "Delta",
        "q0 sqrt(A0)",
    );
    let mut b = Builder::new("2d", plot);
    let all = points(&grid("2d", o.quick, 3)?)?;
    let (soft, hard): (Vec<Point>, Vec<Point>) = all
        .into_iter()
        .partition(|p| p.input("area_modulus") == Some(100.0));
    let q0 = |p: &Point| p.num("q0_continuous");
    let pts = series(&soft, "delta", q0);
    let inc = series(&hard, "delta", q0);
    let th = |d: f64| Theory {
        gamma: 4.0,
        delta: d,
        b: 0.0,
        k: 0.0,
        a: 1.0,
    };
    b.model(
        "vertex model, kappa_A = 100 (minimum of eps_c(q))",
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
    b.theory(
        "minimum of the series (SI eq. mu_delta_b)",
        curve(1.4143, 2.25, 60, false, |d| {
            th(d).q0(MuForm::Series).ok().flatten().unwrap_or(f64::NAN)
        }),
        COLORS[5],
        true,
    );
    let q0_model = |p: &Params| Ok(opt(p)?.q0_continuous.unwrap_or(f64::NAN));
    let first = |p: &Params| Theory::new(p).q0_delta_b();
    let printed = |p: &Params| Theory::new(p).q0_delta_b_exact();
    let poly = |p: &Params| {
        Theory::new(p)
            .q0(MuForm::Polynomial)
            .ok()
            .flatten()
            .unwrap_or(f64::NAN)
    };
    let near = |v: &[(f64, f64, Params)]| -> Vec<(f64, f64, Params)> {
        v.iter().filter(|(d, _, _)| *d <= 1.65).cloned().collect()
    };
    let discrete = "the discreteness of the chain: the continuum theory expands neighbour positions to second \
        order in the cell width w = 1/h (y_{i+1} = y + w y' + w^2 y''/2), which leaves a relative error \
        O((q0 w)^3) ~ (|Delta| - Delta_c)^(3/2), since q0^2 ~ |Delta| - Delta_c; and the area compliance O(1/kappa_A)";
    for (what, regime, pts, th, path) in [
        (
            "q0 vs q0^[Delta] near Delta_c, incompressible cells",
            "K = B = 0, Delta - sqrt 2 <= 0.24, kappa_A = 1e4 (the theory's cells are incompressible)",
            near(&inc),
            &first as &(dyn Fn(&Params) -> f64 + Sync),
            closer(WRINKLING),
        ),
        (
            "q0 vs q0^[Delta] near Delta_c, kappa_A = 100",
            "K = B = 0, Delta - sqrt 2 <= 0.24; area compliance shifts Delta_c by O(1/kappa_A)",
            near(&pts),
            &first,
            closer(WRINKLING),
        ),
        (
            "q0 vs the minimum of the exact root of polinom",
            "K = B = 0, all Delta of the panel, kappa_A = 1e4",
            inc.clone(),
            &poly,
            Path {
                order: 1.5,
                ..closer(discrete)
            },
        ),
        (
            "q0 vs the SI's printed q0_D_B",
            "K = B = 0, all Delta of the panel, kappa_A = 1e4 (a first-order form, see the note)",
            inc.clone(),
            &printed,
            closer(WRINKLING),
        ),
    ] {
        let c = Comparison {
            what,
            regime,
            points: pts.iter().map(|p| p.2).collect(),
            model: &q0_model,
            theory: th,
            floor: 0.0,
        };
        b.compare(&c, &model_vs(&pts, th), &path)?;
    }
    let at = |d: f64, f: &dyn Fn(&Params) -> f64| {
        f(&Params {
            delta: d,
            ..base(20)
        })
    };
    let series = |p: &Params| {
        Theory::new(p)
            .q0(MuForm::Series)
            .ok()
            .flatten()
            .unwrap_or(f64::NAN)
    };
    let model22 = inc
        .iter()
        .find(|p| (p.0 - 2.2).abs() < 1e-9)
        .map(|p| format!("{:.3}", p.1))
        .unwrap_or_else(|| "(not computed in --quick)".into());
    b.explain(&format!(
        "Why the SI's \"exact\" q0_D_B falls below the model away from Delta_c. The printed form \
         2 h sqrt(Delta^2 - 2 - 8B) / sqrt(64 B^2 + 8B (2 h^2 Delta - Delta^2 + 6) + (h^4 - 8) Delta^2 + 12) is the \
         minimiser of c2 q^2 + c4' q^4 with c2 = (8B - Delta^2 + 2)/8 as in SI eq. mu_delta_b but \
         c4' = ((h^4 - 8) Delta^2 + 12)/(64 h^2) at B = 0, whereas the series has c4 = (h^4 - Delta^2)/(32 h^2); \
         the two agree only at Delta^2 = 2, so the printed form is right to first order in |Delta| - Delta_c and \
         no further. Neither is the minimum of the series itself. At Gamma = 4, Delta = 2.2: printed {:.3}, \
         minimum of the series {:.3}, first-order form {:.3}, minimum of the exact root of SI eq. polinom {:.3}, \
         model (kappa_A = 1e4) {model22}. The exact polynomial root is the theory that follows the model; the \
         comparisons above measure how each closed form departs from it.",
        at(2.2, &printed),
        at(2.2, &series),
        at(2.2, &first),
        at(2.2, &poly),
    ));
    Ok(b.finish())
}

/// Fig 2E: q0 vs K (Delta = B = 0, Gamma = 4).
pub fn fig2e(o: Options) -> Result<PanelOutput> {
    let mut plot = Chart::new(
        "Fig 2E: wrinkling wavenumber vs stroma modulus (Delta = B = 0, Gamma = 4)",
        "K",
        "q0 sqrt(A0)",
    );
    plot.x.scale = Scale::Log;
    plot.y.scale = Scale::Log;
    let mut b = Builder::new("2e", plot);
    let pts = series(&points(&grid("2e", o.quick, 3)?)?, "stroma_modulus", |p| {
        p.num("q0_continuous")
    });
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
    let small: Vec<(f64, f64, Params)> = pts.iter().filter(|p| p.0 <= 0.011).cloned().collect();
    let model = |p: &Params| Ok(opt(p)?.q0_continuous.unwrap_or(f64::NAN));
    let theory = |p: &Params| Theory::new(p).q0_k();
    let c = Comparison::at(
        "q0 vs (2K)^(1/3)",
        "Delta = B = 0, K <= 0.01",
        &model,
        &theory,
    );
    b.compare_at(&c, &small, &softer(STROMA))?;
    Ok(b.finish())
}

/// Fig 2F: q0^[K,Delta,B]/q0^[K] vs B and vs Delta (Gamma = 3.5, K = 0.1).
pub fn fig2f(o: Options) -> Result<PanelOutput> {
    let plot = Chart::new(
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
    let ratio = |p: &Point| p.num("q0_continuous").map(|q| q / q0);
    let qb = series(&points(&grid("2f_bm", o.quick, 3)?)?, "bm_rigidity", ratio);
    let qd = series(&points(&grid("2f_delta", o.quick, 2)?)?, "delta", ratio);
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
    // the ratio to the B = Delta = 0 optimum at the same K, recomputed along the path
    let ratio_model = |p: &Params| {
        let q = opt(p)?.q0_continuous.unwrap_or(f64::NAN);
        let q00 = opt(&Params {
            bm_rigidity: 0.0,
            delta: 0.0,
            ..*p
        })?
        .q0_continuous
        .unwrap_or(f64::NAN);
        Ok(q / q00)
    };
    let th = |p: &Params| 1.0 + (p.delta * p.delta - 8.0 * p.bm_rigidity) / 6.0;
    for (what, regime, pts, path) in [
        (
            "q0 ratio vs 1 - 8B/6",
            "K = 0.1 (q0 = 0.58, not small), first order in B <= 0.15",
            &qb,
            weaker_b("the O(B^2) terms of the expansion in B (the form is first order in B)"),
        ),
        (
            "q0 ratio vs 1 + Delta^2/6",
            "K = 0.1, small Delta (the Delta-odd term enters at the next order)",
            &qd,
            weaker_delta(
                "the Delta-odd term of the next order in K (relative O(Delta) at fixed K; absent from the form)",
                1.0,
            ),
        ),
    ] {
        let c = Comparison {
            what,
            regime,
            points: pts.iter().map(|p| p.2).collect(),
            model: &ratio_model,
            theory: &th,
            floor: 0.0,
        };
        b.compare(&c, &model_vs(pts, &th), &path)?;
    }
    Ok(b.finish())
}

/// Delta where tau of the critical mode at wavenumber q changes sign (bisection).
fn delta_i_at(p: &Params, q: f64) -> Result<f64> {
    let f = |d: f64| -> Result<f64> {
        Ok(
            crate::stability::at_wavenumber(&Params { delta: d, ..*p }, q)?
                .tau
                .unwrap_or(0.0),
        )
    };
    let (mut lo, mut hi) = (-0.2, 0.6);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if f(mid)? > 0.0 { lo = mid } else { hi = mid }
    }
    Ok(0.5 * (lo + hi))
}

/// The phase inversion Delta_i at the continuous optimal wavenumber of Delta = 0.
fn delta_i_model(p: &Params) -> Result<f64> {
    let q0 = opt(&Params { delta: 0.0, ..*p })?
        .q0_continuous
        .ok_or_else(|| crate::Error::Numerical("no optimal wavenumber (buckling)".into()))?;
    delta_i_at(p, q0)
}

/// Fig 3B: phase diagram Delta(B, K): in-phase below the surface Delta_i, anti-phase above.
pub fn fig3b(o: Options) -> Result<PanelOutput> {
    let mut plot = Chart::new(
        "Fig 3B: phase inversion Delta_i(B, K), Gamma = 4",
        "K",
        "Delta_i",
    );
    plot.x.scale = Scale::Log;
    let mut b = Builder::new("3b", plot);
    let ks = pick(&[0.003, 0.01, 0.02, 0.05, 0.1], o.quick, 2);
    let mut inversion_b0 = None;
    for (j, bm) in [0.0, 0.1, 0.2].iter().enumerate() {
        let pts = par_map(&ks, |&k| {
            let p = Params {
                stroma_modulus: k,
                bm_rigidity: *bm,
                ..base(20)
            };
            Ok((k, delta_i_model(&p)?, p))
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
        if *bm == 0.0 {
            inversion_b0 = Some(pts.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>());
        }
        b.model(&format!("model, B = {bm}"), &pts, COLORS[j]);
        b.theory(
            &format!("theory Delta_i, B = {bm}"),
            curve(0.0025, 0.12, 50, true, th),
            COLORS[j],
            false,
        );
        let model = |p: &Params| delta_i_model(p);
        let theory = |p: &Params| Theory::new(p).delta_i();
        let what = format!("Delta_i vs 2^(-1/3) K^(2/3)/(1 - 4B/3), B = {bm}");
        let c = Comparison::at(
            &what,
            "small K, B; at the optimal wavenumber",
            &model,
            &theory,
        );
        b.compare_at(&c, &pts, &softer(STROMA))?;
    }
    if let Some(edge) = &inversion_b0 {
        // the B = 0 model surface splits the plane: anti-phase above, in phase below
        let inf = f64::INFINITY;
        let (first, last) = (edge[0], edge[edge.len() - 1]);
        let mut above = vec![(-inf, first.1)];
        above.extend(edge);
        above.extend([(inf, last.1), (inf, inf), (-inf, inf)]);
        let mut below = vec![(-inf, first.1)];
        below.extend(edge);
        below.extend([(inf, last.1), (inf, -inf), (-inf, -inf)]);
        b.region(
            "anti-phase (above Delta_i, B = 0)",
            above,
            crate::render::ANTI_PHASE,
        );
        b.region(
            "in phase (below Delta_i, B = 0)",
            below,
            crate::render::IN_PHASE,
        );
    }
    // the B-dependence of Delta_i at small K, model against the closed form
    let small = Params {
        stroma_modulus: 1e-3,
        ..base(20)
    };
    let d0 = delta_i_model(&small)?;
    let ratio = |bm: f64| -> Result<f64> {
        Ok(delta_i_model(&Params {
            bm_rigidity: bm,
            ..small
        })? / d0)
    };
    let (r1, r01) = (ratio(0.1)?, ratio(0.01)?);
    b.explain(&format!(
        "Delta_i for B > 0: the closed form's B-dependence 1/(1 - 4B/3) is not the model's, and the \
         deviation does not shrink as K -> 0 (see the error models). At K = 1e-3 the model gives \
         Delta_i(B)/Delta_i(0) = {r1:.3} at B = 0.1 (closed form {:.3}) and {r01:.4} at B = 0.01, a first-order \
         slope d ln Delta_i / dB = {:.2} against the closed form's 4/3. So the B-correction of tau^[K,Delta,B] \
         (main text eq. modulation_k_delta_b), from which Delta_i^[B,K] follows, is not borne out by the discrete \
         model; at B = 0 the form holds and converges as K^(2/3).",
        1.0 / (1.0 - 4.0 * 0.1 / 3.0),
        (r01 - 1.0) / 0.01
    ));
    Ok(b.finish())
}

/// Fig 3C: optimal relaxed shapes, cells coloured by phase.
pub fn fig3c(o: Options) -> Result<PanelOutput> {
    let plot = Chart::new(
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
    let mut names = Vec::new();
    let mut colors = Vec::new();
    let mut labels = Vec::new();
    for (i, (p, eps, s)) in shapes.into_iter().enumerate() {
        let m = s.mode_shape();
        let tau = m.tau.unwrap_or(0.0);
        let title = format!(
            "Delta = {}, B = {}, K = {}, N = {}, relaxed at eps = {:.4}: tau = {:.3e} ({})",
            p.delta,
            p.bm_rigidity,
            p.stroma_modulus,
            p.n_cells,
            eps,
            tau,
            render::phase_label(m.phase)
        );
        names.push(shape_name(&p));
        colors.push(render::phase_color(m.phase));
        labels.push(format!("{tau:+.2e}"));
        pts.push((i as f64, tau, p));
        b.drawing(title, s, &p);
    }
    b.phase_regions();
    let series = b.model("relaxed shape (colour: its phase)", &pts, COLORS[0]);
    series.point_colors = colors;
    series.point_labels = labels;
    b.set_x_categories(names);
    Ok(b.finish())
}

/// A short name of a shape's mechanisms, for a category axis.
fn shape_name(p: &Params) -> String {
    let mut parts = Vec::new();
    if p.bm_rigidity != 0.0 {
        parts.push(format!("B = {}", p.bm_rigidity));
    }
    if p.stroma_modulus != 0.0 {
        parts.push(format!("K = {}", p.stroma_modulus));
    }
    if p.delta != 0.0 {
        parts.push(format!("Delta = {}", p.delta));
    }
    if parts.is_empty() {
        parts.push("B = K = Delta = 0".into());
    }
    parts.join(", ")
}

/// Fig 4A: tau vs B (K = Delta = 0, N = 20, L = 10).
pub fn fig4a(o: Options) -> Result<PanelOutput> {
    let plot = Chart::new(
        "Fig 4A: thickness modulation vs B (K = Delta = 0, Gamma = 4, L = 20)",
        "B",
        "tau",
    );
    let mut b = Builder::new("4a", plot);
    b.phase_regions();
    let pts = series(&points(&grid("4a", o.quick, 3)?)?, "bm_rigidity", |p| {
        Some(p.num("tau").unwrap_or(0.0))
    });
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
    let tau = |p: &Params| Ok(thr(p)?.tau.unwrap_or(0.0));
    let tau_b = |p: &Params| Theory::new(p).tau_b(p.theory_length());
    let with_b: Vec<(f64, f64, Params)> = pts.iter().filter(|p| p.0 > 0.0).cloned().collect();
    let c = Comparison::at(
        "tau vs tau^[B]",
        "K = Delta = 0, buckling, L = 20",
        &tau,
        &tau_b,
    );
    b.compare_at(&c, &with_b, &longer(BUCKLING))?;
    Ok(b.finish())
}

/// Fig 4B: tau vs K (Delta = B = 0), at the optimal wavelength.
pub fn fig4b(o: Options) -> Result<PanelOutput> {
    let mut plot = Chart::new(
        "Fig 4B: thickness modulation vs K (Delta = B = 0, Gamma = 4)",
        "K",
        "tau",
    );
    plot.x.scale = Scale::Log;
    plot.y.scale = Scale::Log;
    let mut b = Builder::new("4b", plot);
    b.phase_regions();
    // the grid of Fig 2E
    let pts = series(&points(&grid("2e", o.quick, 3)?)?, "stroma_modulus", |p| {
        p.num("tau_continuous")
    });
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
    b.model("vertex model at the optimal q (in phase)", &pts, COLORS[2]);
    b.theory(
        "theory tau^[K] = 2^(-5/3) K^(4/3)",
        curve(8e-5, 0.12, 60, true, th),
        COLORS[0],
        false,
    );
    let small: Vec<(f64, f64, Params)> = pts.iter().filter(|p| p.0 <= 0.011).cloned().collect();
    let tau = |p: &Params| Ok(opt(p)?.tau_continuous.unwrap_or(f64::NAN));
    let tau_k = |p: &Params| Theory::new(p).tau_k();
    let c = Comparison::at("tau vs tau^[K]", "Delta = B = 0, K <= 0.01", &tau, &tau_k);
    b.compare_at(&c, &small, &softer(STROMA))?;
    Ok(b.finish())
}

/// Fig 4C: tau vs Delta in the buckling regime (K = B = 0, L = 10).
pub fn fig4c(o: Options) -> Result<PanelOutput> {
    let plot = Chart::new(
        "Fig 4C: thickness modulation vs Delta, buckling (K = B = 0, L = 20)",
        "Delta",
        "tau",
    );
    let mut b = Builder::new("4c", plot);
    b.phase_regions();
    let pts = series(&points(&grid("4c", o.quick, 3)?)?, "delta", |p| {
        Some(p.num("tau").unwrap_or(0.0))
    });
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
    let tau = |p: &Params| Ok(thr(p)?.tau.unwrap_or(0.0));
    let tau_buck = |p: &Params| Theory::new(p).tau_buck(p.theory_length());
    let c = Comparison::at(
        "tau vs tau_buck^[Delta]",
        "K = B = 0, |Delta| < sqrt 2, L = 20",
        &tau,
        &tau_buck,
    )
    .floor(0.1);
    b.compare_at(&c, &pts, &longer24(BUCKLING4))?;
    Ok(b.finish())
}

/// Fig 4D: tau vs Delta in the wrinkling regime (K = B = 0), at the optimal wavelength.
pub fn fig4d(o: Options) -> Result<PanelOutput> {
    let plot = Chart::new(
        "Fig 4D: thickness modulation vs Delta, wrinkling (K = B = 0)",
        "Delta",
        "tau",
    );
    let mut b = Builder::new("4d", plot);
    b.phase_regions();
    // quick: a third of |Delta| on both sides (symmetric, as tau is odd in Delta)
    let half = pick(&[1.45, 1.5, 1.55, 1.6, 1.7, 1.8, 2.0], o.quick, 3);
    let keep = |s: &crate::sweep::Scalar| s.as_f64().is_some_and(|d| half.contains(&d.abs()));
    let pts = series(
        &points(&configs::config("4d")?.retain_first(keep))?,
        "delta",
        |p| p.num("tau_continuous"),
    );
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
    b.model("vertex model at the optimal q", &pts, COLORS[1]);
    b.theory(
        "theory tau_wrink^[Delta] (first order)",
        curve(1.4143, 2.05, 40, false, th),
        COLORS[0],
        false,
    );
    // the Delta < 0 branch of the same curve: no second legend entry
    b.theory(
        "theory tau_wrink^[Delta] (Delta < 0)",
        curve(-2.05, -1.4143, 40, false, th),
        COLORS[0],
        false,
    )
    .label = None;
    let near: Vec<(f64, f64, Params)> = pts.iter().filter(|p| p.0.abs() <= 1.55).cloned().collect();
    let tau = |p: &Params| Ok(opt(p)?.tau_continuous.unwrap_or(f64::NAN));
    let tau_w = |p: &Params| Theory::new(p).tau_wrink();
    let c = Comparison::at(
        "tau vs tau_wrink^[Delta] near Delta_c",
        "K = B = 0, |Delta| - sqrt 2 <= 0.14 (first order)",
        &tau,
        &tau_w,
    );
    b.compare_at(&c, &near, &closer(WRINKLING))?;
    Ok(b.finish())
}

/// Fig 4E: analytic tau^[K,Delta,B] against the vertex model (B = 0, 0 < K < 0.1, -0.1 < Delta < 0.3).
pub fn fig4e(o: Options) -> Result<PanelOutput> {
    let plot = Chart::new(
        "Fig 4E: analytic vs vertex-model tau (B = 0, Gamma = 4)",
        "tau (vertex model at the optimal q)",
        "tau^[K,Delta,B] (theory)",
    );
    let mut b = Builder::new("4e", plot);
    let c = configs::config("4e")?;
    let c = if o.quick { c.thinned_all(2) } else { c };
    let pts: Vec<(f64, f64, Params)> = points(&c)?
        .iter()
        .map(|p| {
            let th = Theory::new(&p.params).tau_k_delta_b();
            (p.num("tau_continuous").unwrap_or(f64::NAN), th, p.params)
        })
        .collect();
    let lim = pts
        .iter()
        .fold(0.0f64, |m, p| m.max(p.0.abs()).max(p.1.abs()))
        * 1.05;
    b.model("grid K x Delta", &pts, COLORS[1]);
    b.theory("y = x", vec![(-lim, -lim), (lim, lim)], COLORS[0], false);
    let tau = |p: &Params| Ok(opt(p)?.tau_continuous.unwrap_or(f64::NAN));
    let tau_kdb = |p: &Params| Theory::new(p).tau_k_delta_b();
    let c = Comparison {
        what: "tau vs tau^[K,Delta,B]",
        regime: "B = 0, 0.01 <= K <= 0.1, -0.1 <= Delta <= 0.3 (small K, Delta)",
        points: pts.iter().map(|p| p.2).collect(),
        model: &tau,
        theory: &tau_kdb,
        floor: 0.1,
    };
    let panel: Vec<(f64, f64)> = pts.iter().map(|(m, t, _)| (*m, *t)).collect();
    b.compare(&c, &panel, &smaller(STROMA))?;
    Ok(b.finish())
}

/// Fig 4F: |tau| vs h for B = 0.1, K = 0.1, Delta = 0.6 (buckling) and Delta = 1.6 (wrinkling).
pub fn fig4f(o: Options) -> Result<PanelOutput> {
    let mut plot = Chart::new(
        "Fig 4F: |tau| vs thickness for each mechanism (L = 20 when buckling)",
        "h / sqrt(A0)",
        "|tau|",
    );
    plot.y.scale = Scale::Log;
    let mut b = Builder::new("4f", plot);
    let wr =
        "one mechanism alone, at the optimal q; K = 0.1 and Delta - sqrt 2 = 0.19 are not small";
    let bk = "one mechanism alone; L = 20, q h up to 0.94 at h = 3";
    let case = |label, config, delta, bm, k, wrinkling, regime, path| HCase {
        label,
        config,
        delta,
        b: bm,
        k,
        wrinkling,
        regime,
        path,
    };
    let cases = [
        case(
            "tau^[B] (B = 0.1)",
            "h_bm",
            0.0,
            0.1,
            0.0,
            false,
            bk,
            longer(BUCKLING),
        ),
        case(
            "tau^[K] (K = 0.1)",
            "h_stroma_01",
            0.0,
            0.0,
            0.1,
            true,
            wr,
            softer(STROMA),
        ),
        case(
            "tau_buck^[Delta] (Delta = 0.6)",
            "h_delta_06",
            0.6,
            0.0,
            0.0,
            false,
            bk,
            longer24(BUCKLING4),
        ),
        case(
            "tau_wrink^[Delta] (Delta = 1.6)",
            "h_delta_16",
            1.6,
            0.0,
            0.0,
            true,
            wr,
            closer(WRINKLING),
        ),
    ];
    let theory = |k: usize, t: &Theory, l: f64| match k {
        0 => t.tau_b(l),
        1 => t.tau_k(),
        2 => t.tau_buck(l),
        _ => t.tau_wrink(),
    };
    thickness_sweep(&mut b, o, &cases, |t| t.1, theory, 1)?;
    Ok(b.finish())
}
