//! The engine's kind for the elastocapillary crossover (a panel beyond the
//! paper, declared with `[[crossover]]`; docs/model.md, "Bulk elasticity: the
//! continuum limit"): Table 1's exponents fitted on the vertex model at
//! several bulk moduli E, from the epithelium's column (E h << Gamma_l) to the
//! classic plate's (E h >> Gamma_l), both columns drawn as lines.

use super::output::{Builder, Check, par_map};
use super::spec::{CrossoverSpec, InversionSpec};
use crate::error::{Error, Result};
use crate::params::Params;
use crate::plot::PALETTE as COLORS;
use crate::stability::{AtWavenumber, minimum_wavenumber, threshold};
use crate::theory::plate::Plate;

/// One exponent of Table 1: what is fitted against what, and both columns.
struct Row {
    label: &'static str,
    /// "L", "h" or "K": the sweep it is fitted on.
    against: &'static str,
    /// Which value of a sweep's point: 0 mu_c, 1 eps_c, 2 q0.
    value: usize,
    epithelium: f64,
    plate: f64,
}

const ROWS: [Row; 7] = [
    Row {
        label: "mu_c vs L (buckling)",
        against: "L",
        value: 0,
        epithelium: -2.0,
        plate: -2.0,
    },
    Row {
        label: "eps_c vs L (buckling)",
        against: "L",
        value: 1,
        epithelium: -2.0,
        plate: -2.0,
    },
    Row {
        label: "mu_c vs h (buckling)",
        against: "h",
        value: 0,
        epithelium: 0.0,
        plate: 3.0,
    },
    Row {
        label: "eps_c vs h (buckling)",
        against: "h",
        value: 1,
        epithelium: -2.0,
        plate: 2.0,
    },
    Row {
        label: "q0 vs K (stroma)",
        against: "K",
        value: 2,
        epithelium: 1.0 / 3.0,
        plate: 1.0 / 3.0,
    },
    Row {
        label: "mu_c vs K (stroma)",
        against: "K",
        value: 0,
        epithelium: 2.0 / 3.0,
        plate: 2.0 / 3.0,
    },
    Row {
        label: "eps_c vs K (stroma)",
        against: "K",
        value: 1,
        epithelium: 2.0 / 3.0,
        plate: 2.0 / 3.0,
    },
];

/// The sweep `against` at bulk modulus `young`: (x, [mu_c, eps_c, q0]) per point.
fn sweep(p: &Params, young: f64, against: &str) -> Result<Vec<(f64, [f64; 3])>> {
    let cells = Params {
        young_modulus: young,
        ..*p
    };
    match against {
        // the free strip's mode 1 in boxes of L = N w0
        "L" => [40usize, 60, 80, 120]
            .iter()
            .map(|&n| {
                let q = Params {
                    n_cells: n,
                    ..cells
                };
                let t = threshold(&q, 1, None)?;
                Ok((q.theory_length(), [t.mu_c, t.eps_c, t.q]))
            })
            .collect(),
        // h = sqrt(Gamma) at L = N w0 = 40: h / L <= 0.075, the thick plate's
        // correction below 1.5 %
        "h" => [
            (2.56, 64usize),
            (3.24, 72),
            (4.0, 80),
            (4.84, 88),
            (6.25, 100),
        ]
        .iter()
        .map(|&(gamma, n)| {
            let q = Params {
                gamma,
                n_cells: n,
                ..cells
            };
            let t = threshold(&q, 1, None)?;
            Ok((gamma.sqrt(), [t.mu_c, t.eps_c, t.q]))
        })
        .collect(),
        // the paper's stroma at the continuous optimum, bracketed by the
        // continuum's q0 = (K / (2 D))^(1/3) (mu = D q^2 + K / q)
        "K" => [1e-4, 3e-4, 1e-3, 3e-3, 1e-2]
            .iter()
            .map(|&k| {
                let q = Params {
                    stroma_modulus: k,
                    ..cells
                };
                let a = optimum_near(&q, (k / (2.0 * Plate::new(&q).rigidity())).cbrt())?;
                Ok((k, [a.mu_c, a.eps_c, a.q]))
            })
            .collect(),
        other => Err(Error::InvalidParameter {
            name: "against",
            value: other.into(),
            range: "L, h or K".into(),
        }),
    }
}

/// Least-squares slope of log |y| against log x.
fn slope(pts: &[(f64, f64)]) -> f64 {
    let lp: Vec<(f64, f64)> = pts.iter().map(|(x, y)| (x.ln(), y.abs().ln())).collect();
    crate::numeric::line_fit(&lp).0
}

/// Draws the exponents of the rows fitted `against` (any of "L", "h", "K") at
/// each E of `spec`, with the cells `p`.
pub(crate) fn draw(b: &mut Builder, spec: &CrossoverSpec, p: Params) -> Result<()> {
    let rows: Vec<&Row> = ROWS
        .iter()
        .filter(|r| spec.against.iter().any(|a| a == r.against))
        .collect();
    if rows.is_empty() || spec.young_moduli.len() < 2 {
        return Err(Error::InvalidParameter {
            name: "crossover",
            value: format!(
                "against {:?}, {} moduli",
                spec.against,
                spec.young_moduli.len()
            ),
            range: "against some of L, h, K and at least two young_moduli".into(),
        });
    }
    let h = p.stress_free_height();
    // every (E, sweep) once, in parallel; the exponents per row
    let kinds: Vec<&str> = ["L", "h", "K"]
        .into_iter()
        .filter(|k| rows.iter().any(|r| r.against == *k))
        .collect();
    let jobs: Vec<(f64, &str)> = spec
        .young_moduli
        .iter()
        .flat_map(|&e| kinds.iter().map(move |&k| (e, k)))
        .collect();
    let done = par_map(&jobs, |&(e, k)| sweep(&p, e, k))?;
    let at = |e: f64, k: &str| -> &Vec<(f64, [f64; 3])> {
        let i = jobs
            .iter()
            .position(|&(je, jk)| je == e && jk == k)
            .expect("computed");
        &done[i]
    };
    let (x_lo, x_hi) = (
        spec.young_moduli[0] * h,
        spec.young_moduli[spec.young_moduli.len() - 1] * h,
    );
    let mut worst = [0.0f64; 2];
    for (i, r) in rows.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let pts: Vec<(f64, f64, Params)> = spec
            .young_moduli
            .iter()
            .map(|&e| {
                let s: Vec<(f64, f64)> = at(e, r.against)
                    .iter()
                    .map(|(x, v)| (*x, v[r.value]))
                    .collect();
                let cells = Params {
                    young_modulus: e,
                    ..p
                };
                (e * h, slope(&s), cells)
            })
            .collect();
        let first = pts[0].1;
        let last = pts[pts.len() - 1].1;
        worst[0] = worst[0].max((first - r.epithelium).abs() / r.epithelium.abs().max(1.0));
        worst[1] = worst[1].max((last - r.plate).abs() / r.plate.abs().max(1.0));
        b.model(r.label, &pts, color);
        if r.epithelium == r.plate {
            b.theory(
                &format!("{}: epithelium and plate, {}", r.label, fraction(r.plate)),
                vec![(x_lo, r.plate), (x_hi, r.plate)],
                color,
                true,
            );
        } else {
            b.theory(
                &format!("{}: epithelium, {}", r.label, fraction(r.epithelium)),
                vec![(x_lo, r.epithelium), (x_hi, r.epithelium)],
                color,
                false,
            );
            b.theory(
                &format!("{}: plate, {}", r.label, fraction(r.plate)),
                vec![(x_lo, r.plate), (x_hi, r.plate)],
                color,
                true,
            );
        }
    }
    for (end, (deviation, (tol, column))) in worst
        .iter()
        .zip([
            (spec.tolerance_epithelium, "the epithelium's (the paper's)"),
            (spec.tolerance_plate, "the classic plate's"),
        ])
        .enumerate()
    {
        let e = if end == 0 { x_lo } else { x_hi };
        b.push_check(Check {
            what: format!(
                "the fitted exponents at E h = {e:.3e} against {column} column of Table 1 \
                 (|difference| / max(|exponent|, 1))"
            ),
            regime: spec.regime.clone(),
            deviation: *deviation,
            tolerance: Some(tol),
            points: rows.len(),
            error_model: spec.error_model.clone(),
            trend: None,
            known_disagreement: None,
        });
    }
    Ok(())
}

/// An exponent as Table 1 writes it.
fn fraction(v: f64) -> String {
    for d in [1.0, 2.0, 3.0] {
        let n = v * d;
        if (n - n.round()).abs() < 1e-9 {
            return if d == 1.0 {
                format!("{}", n.round())
            } else {
                format!("{}/{d}", n.round())
            };
        }
    }
    format!("{v}")
}

/// The continuous optimum of `p` on the paper's stroma within a factor 3 of
/// the estimate `q0` (below the chain's largest wavenumber).
fn optimum_near(p: &Params, q0: f64) -> Result<AtWavenumber> {
    let hi = (3.0 * q0).min(0.9 * std::f64::consts::PI / p.w0());
    minimum_wavenumber(p, q0 / 3.0, hi)
}

/// tau of the continuous optimum of `p`, bracketed by the theory's q0 (the
/// plate's rigidity counted as the BM's: defined at any Delta).
fn optimum_tau(p: &Params) -> Result<f64> {
    let q0 = crate::theory::q0_estimate(p)
        .ok_or_else(|| Error::NotApplicable(format!("no wrinkling wavenumber at {p:?}")))?;
    let a = optimum_near(p, q0)?;
    a.tau
        .ok_or_else(|| Error::NotApplicable(format!("no tau at q0 = {:.4e}", a.q)))
}

/// The phase inversion across the crossover: at each E the Delta_i where the
/// optimum's tau changes sign (in phase below, anti-phase above), with the
/// paper's Delta_i^[B,K] of cells without bulk elasticity.
pub(crate) fn draw_inversion(b: &mut Builder, spec: &InversionSpec, p: Params) -> Result<()> {
    let h = p.stress_free_height();
    let (lo, hi) = (spec.delta_range[0], spec.delta_range[1]);
    let found = par_map(&spec.young_moduli, |&e| -> Result<Option<f64>> {
        let at = |d: f64| {
            optimum_tau(&Params {
                young_modulus: e,
                delta: d,
                ..p
            })
        };
        let (ta, tb) = (at(lo)?, at(hi)?);
        if ta.signum() == tb.signum() {
            return Ok(None);
        }
        let root = crate::numeric::brent(|d| at(d).unwrap_or(f64::NAN), lo, hi, 1e-10, 200)?;
        Ok(Some(root))
    })?;
    let pts: Vec<(f64, f64, Params)> = spec
        .young_moduli
        .iter()
        .zip(&found)
        .filter_map(|(&e, d)| {
            d.map(|d| {
                (
                    e * h,
                    d,
                    Params {
                        young_modulus: e,
                        delta: d,
                        ..p
                    },
                )
            })
        })
        .collect();
    let missing: Vec<String> = spec
        .young_moduli
        .iter()
        .zip(&found)
        .filter(|(_, d)| d.is_none())
        .map(|(e, _)| format!("{e}"))
        .collect();
    if pts.len() < 2 {
        return Err(Error::NotApplicable(format!(
            "tau changes sign in Delta = [{lo}, {hi}] at fewer than two moduli: widen delta_range"
        )));
    }
    if !missing.is_empty() {
        b.explain(&format!(
            "Left out: E = {} (tau keeps one sign for Delta in [{lo}, {hi}]).",
            missing.join(", ")
        ));
    }
    let (x_lo, x_hi) = (pts[0].0, pts[pts.len() - 1].0);
    let top = hi;
    let mut anti: Vec<(f64, f64)> = pts.iter().map(|q| (q.0, q.1)).collect();
    anti.extend([(x_hi, top), (x_lo, top)]);
    let mut inphase: Vec<(f64, f64)> = pts.iter().map(|q| (q.0, q.1)).collect();
    let bottom = pts.iter().map(|q| q.1).fold(f64::INFINITY, f64::min) / 2.0;
    inphase.extend([(x_hi, bottom), (x_lo, bottom)]);
    b.region("anti-phase (tau < 0)", anti, crate::render::ANTI_PHASE);
    b.region("in phase (tau > 0)", inphase, crate::render::IN_PHASE);
    b.model("model: Delta_i, where tau changes sign", &pts, COLORS[0]);
    let th = crate::theory::Theory::new(&p);
    let paper = th.delta_i();
    b.theory(
        &format!("the paper's Delta_i^[B,K] = {paper:.4} (E = 0)"),
        vec![(x_lo, paper), (x_hi, paper)],
        COLORS[1],
        true,
    );
    // the local exponent at the stiff end
    let n = pts.len();
    let stiff = slope(&[(pts[n - 2].0, pts[n - 2].1), (pts[n - 1].0, pts[n - 1].1)]);
    b.explain(&format!(
        "Delta_i rises from {:.4} at E h = {:.1e} to {:.4} at E h = {:.1e} (local slope {:.2} \
         on the log-log axes there): anti-phase survives bulk elasticity, at Delta above Delta_i(E).",
        pts[0].1, x_lo, pts[n - 1].1, x_hi, stiff
    ));
    b.push_check(Check {
        what: "Delta_i at the smallest E against the paper's Delta_i^[B,K]".into(),
        regime: spec.regime.clone(),
        deviation: (pts[0].1 / paper - 1.0).abs(),
        tolerance: Some(spec.tolerance),
        points: 1,
        error_model: spec.error_model.clone(),
        trend: None,
        known_disagreement: None,
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every row's exponent at the crossover's two ends, against its column.
    #[test]
    fn the_exponents_move_from_the_epithelium_s_column_to_the_plate_s() {
        let p = Params::new(20);
        for (young, plate) in [(1e-4, false), (1e5, true)] {
            for r in &ROWS {
                let pts: Vec<(f64, f64)> = sweep(&p, young, r.against)
                    .unwrap()
                    .iter()
                    .map(|(x, v)| (*x, v[r.value]))
                    .collect();
                let want = if plate { r.plate } else { r.epithelium };
                let got = slope(&pts);
                assert!(
                    (got - want).abs() < 0.03 * want.abs().max(1.0),
                    "E = {young}: {}: {got} vs {want}",
                    r.label
                );
            }
        }
    }

    #[test]
    fn exponents_are_written_as_table_1_writes_them() {
        assert_eq!(fraction(-2.0), "-2");
        assert_eq!(fraction(2.0 / 3.0), "2/3");
        assert_eq!(fraction(0.5), "1/2");
    }
}
