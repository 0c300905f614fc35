//! Table 1: scaling exponents measured by log-log fits on the vertex model,
//! beside the paper's exponents for epithelia and those of solid plates.

use super::configs::{self, Point, points};
use super::par_map;
use super::{Builder, Check, Options, PanelOutput};
use crate::error::Result;
use crate::params::Params;
use crate::plot::{Chart, Mark, PALETTE as COLORS, Scale, Style};
use crate::stability::optimum;
use std::fmt::Write as _;

/// One row: the quantity, what it is varied against, the regime, the measured
/// exponent and the reference exponents (the paper's claim and the plates').
struct Row {
    quantity: &'static str,
    against: &'static str,
    regime: &'static str,
    /// The (x, y) points the exponent is fitted to.
    data: Vec<(f64, f64)>,
    paper: f64,
    paper_text: &'static str,
    plate: &'static str,
    supported_plate: &'static str,
}

/// Slope of log |y| against log x (least squares).
fn loglog_slope(pts: &[(f64, f64)]) -> f64 {
    let lp: Vec<(f64, f64)> = pts.iter().map(|(x, y)| (x.ln(), y.abs().ln())).collect();
    crate::numeric::line_fit(&lp).0
}

impl Row {
    fn measured(&self) -> f64 {
        loglog_slope(&self.data)
    }

    /// Local slopes between neighbouring points, ordered toward the regime (small x,
    /// except for the tissue length L, whose regime is large L).
    fn local_slopes(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.data.windows(2).map(loglog_slope).collect();
        if self.against != "L" {
            v.reverse();
        }
        v
    }
}

/// (q0, mu_c, eps_c) of the optimum (wrinkling): at the continuous optimum, or at
/// N_opt where there is none.
fn opt3(p: &Params) -> Result<(f64, f64, f64)> {
    let o = optimum(p, None)?;
    let e = o.eps_c_continuous.unwrap_or(o.eps_c);
    Ok((
        o.q0_continuous.unwrap_or(f64::NAN),
        p.with_strain(e).flat_load(),
        e,
    ))
}

/// The table's sweeps, shipped as `figures/table1_*.toml` (with their [[fit]]s),
/// for both area moduli.
pub(crate) struct Sweeps {
    buck_h: Vec<Point>,
    buck_l: Vec<Point>,
    st_k: Vec<Point>,
    st_h: Vec<Point>,
}

impl Sweeps {
    pub(crate) fn run() -> Result<Self> {
        let get = |name: &str| points(&configs::config(name)?);
        Ok(Sweeps {
            buck_h: get("table1_buck_h")?,
            buck_l: get("table1_buck_l")?,
            st_k: get("table1_stroma_k")?,
            st_h: get("table1_stroma_h")?,
        })
    }
}

/// (x(p), mu_c, eps_c) of the threshold points at area modulus `ka`.
fn buckling(pts: &[Point], ka: f64, x: impl Fn(&Point) -> f64) -> Vec<(f64, f64, f64)> {
    pts.iter()
        .filter(|p| p.input("area_modulus") == Some(ka))
        .map(|p| {
            let n = |k: &str| p.num(k).unwrap_or(f64::NAN);
            (x(p), n("mu_c"), n("eps_c"))
        })
        .collect()
}

/// (x(p), q0, mu_c, eps_c) of the optimum points at area modulus `ka`, at the
/// continuous optimum.
fn wrinkled(pts: &[Point], ka: f64, x: impl Fn(&Point) -> f64) -> Vec<(f64, f64, f64, f64)> {
    pts.iter()
        .filter(|p| p.input("area_modulus") == Some(ka))
        .map(|p| {
            let n = |k: &str| p.num(k).unwrap_or(f64::NAN);
            (
                x(p),
                n("q0_continuous"),
                n("mu_c_continuous"),
                n("eps_c_continuous"),
            )
        })
        .collect()
}

/// The rows of Table 1 with cells of area modulus `ka`, and the model's Delta_c.
fn table_rows(ka: f64, sw: &Sweeps) -> Result<(Vec<Row>, f64)> {
    let h = |p: &Point| p.input("gamma").unwrap_or(f64::NAN).sqrt();
    // buckling, K = B = Delta = 0: vs h at L = 10 (N = 10 h), vs L = N w0 at h = 2
    let buck_h = buckling(&sw.buck_h, ka, h);
    let buck_l = buckling(&sw.buck_l, ka, |p| {
        p.input("n_cells").unwrap_or(f64::NAN) / 2.0
    });
    // stroma, Delta = B = 0: vs K at Gamma = 4, vs h at K = 0.01
    let st_k = wrinkled(&sw.st_k, ka, |p| {
        p.input("stroma_modulus").unwrap_or(f64::NAN)
    });
    let st_h = wrinkled(&sw.st_h, ka, h);
    // wrinkling by Delta (K = B = 0) against Delta - Delta_c of the model itself
    let dc = delta_c_of(&Params {
        area_modulus: ka,
        ..Params::new(200)
    })?;
    let dd: Vec<f64> = vec![0.03, 0.05, 0.08, 0.12, 0.2];
    let wr = par_map(&dd, |&x| {
        let (q, mu, e) = opt3(&Params {
            delta: dc + x,
            ..Params {
                area_modulus: ka,
                ..Params::new(20)
            }
        })?;
        Ok((x, q, mu, e))
    })?;
    let col = |v: &[(f64, f64, f64)], k: usize| -> Vec<(f64, f64)> {
        v.iter()
            .map(|r| (r.0, if k == 1 { r.1 } else { r.2 }))
            .collect()
    };
    let col4 = |v: &[(f64, f64, f64, f64)], k: usize| -> Vec<(f64, f64)> {
        v.iter().map(|r| (r.0, [r.1, r.2, r.3][k - 1])).collect()
    };
    let rows = vec![
        Row {
            quantity: "wavenumber q0",
            against: "K",
            regime: "K > 0 (Delta = B = 0)",
            data: (col4(&st_k, 1)).to_vec(),
            paper: 1.0 / 3.0,
            paper_text: "1/3",
            plate: "- (q = 2 pi/L)",
            supported_plate: "1/3",
        },
        Row {
            quantity: "wavenumber q0",
            against: "h",
            regime: "K = 0.01",
            data: (col4(&st_h, 1)).to_vec(),
            paper: 0.0,
            paper_text: "0",
            plate: "- (q = 2 pi/L)",
            supported_plate: "-1",
        },
        Row {
            quantity: "wavenumber q0",
            against: "Delta - Delta_c",
            regime: "K = 0; wrinkling",
            data: (col4(&wr, 1)).to_vec(),
            paper: 0.5,
            paper_text: "1/2",
            plate: "-",
            supported_plate: "-",
        },
        Row {
            quantity: "critical force mu_c",
            against: "h",
            regime: "K = 0; buckling (L = 10)",
            data: (col(&buck_h, 1)).to_vec(),
            paper: 0.0,
            paper_text: "0",
            plate: "3",
            supported_plate: "-",
        },
        Row {
            quantity: "critical force mu_c",
            against: "L",
            regime: "K = 0; buckling (h = 2)",
            data: (col(&buck_l, 1)).to_vec(),
            paper: -2.0,
            paper_text: "-2",
            plate: "-2",
            supported_plate: "-",
        },
        Row {
            quantity: "critical force |mu_c|",
            against: "Delta - Delta_c",
            regime: "K = 0; wrinkling",
            data: (col4(&wr, 2)).to_vec(),
            paper: 2.0,
            paper_text: "2",
            plate: "-",
            supported_plate: "-",
        },
        Row {
            quantity: "critical force mu_c",
            against: "K",
            regime: "K > 0",
            data: (col4(&st_k, 2)).to_vec(),
            paper: 2.0 / 3.0,
            paper_text: "2/3",
            plate: "-",
            supported_plate: "2/3",
        },
        Row {
            quantity: "critical force mu_c",
            against: "h",
            regime: "K = 0.01",
            data: (col4(&st_h, 2)).to_vec(),
            paper: 0.0,
            paper_text: "0",
            plate: "-",
            supported_plate: "1",
        },
        Row {
            quantity: "critical strain eps_c",
            against: "h",
            regime: "K = 0; buckling (L = 10)",
            data: (col(&buck_h, 2)).to_vec(),
            paper: -2.0,
            paper_text: "-2",
            plate: "2",
            supported_plate: "-",
        },
        Row {
            quantity: "critical strain eps_c",
            against: "L",
            regime: "K = 0; buckling (h = 2)",
            data: (col(&buck_l, 2)).to_vec(),
            paper: -2.0,
            paper_text: "-2",
            plate: "-2",
            supported_plate: "-",
        },
        Row {
            quantity: "critical strain |eps_c|",
            against: "Delta - Delta_c",
            regime: "K = 0; wrinkling",
            data: (col4(&wr, 3)).to_vec(),
            paper: 2.0,
            paper_text: "2",
            plate: "-",
            supported_plate: "-",
        },
        Row {
            quantity: "critical strain eps_c",
            against: "K",
            regime: "K > 0",
            data: (col4(&st_k, 3)).to_vec(),
            paper: 2.0 / 3.0,
            paper_text: "2/3",
            plate: "-",
            supported_plate: "2/3",
        },
        Row {
            quantity: "critical strain eps_c",
            against: "h",
            regime: "K = 0.01",
            data: (col4(&st_h, 3)).to_vec(),
            paper: -2.0,
            paper_text: "-2",
            plate: "-",
            supported_plate: "0",
        },
    ];
    Ok((rows, dc))
}

/// Delta > 0 where eps_c of the box of `p` changes sign (bisection to 1e-9).
fn delta_c_of(p: &Params) -> Result<f64> {
    let f = |d: f64| -> Result<f64> {
        Ok(crate::stability::threshold(&Params { delta: d, ..*p }, 1, None)?.eps_c)
    };
    let dc = crate::theory::delta_c(p.bm_rigidity);
    let (mut lo, mut hi) = (dc - 0.3, (dc + 0.3).min(0.999 * p.gamma));
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if f(mid)? > 0.0 { lo = mid } else { hi = mid }
    }
    Ok(0.5 * (lo + hi))
}

/// Table 1. Always on the full grids, also with `--quick`: the curvature of a fit (its
/// error model) needs more than three points, and the whole table takes 0.2 s.
pub fn table1(_o: Options) -> Result<PanelOutput> {
    let sw = Sweeps::run()?;
    let (rows, dc) = table_rows(100.0, &sw)?;
    // the same fits with nearly incompressible cells: the compliance's share of each exponent
    let (stiff, _) = table_rows(1e4, &sw)?;
    let mut plot = Chart::new(
        format!("Table 1: scaling exponents, vertex model vs the paper (model Delta_c = {dc:.4})"),
        "exponent x",
        "",
    );
    // one row per exponent, top to bottom in the table's order
    let names: Vec<String> = rows
        .iter()
        .rev()
        .map(|r| format!("{} ~ ({})^x, {}", r.quantity, r.against, r.regime))
        .collect();
    plot.y.scale = Scale::Category(names);
    plot.size = (1000.0, 640.0);
    let mut b = Builder::new("table1", plot);
    let at = |k: usize| (rows.len() - 1 - k) as f64;
    let fit: Vec<(f64, f64, Params)> = rows
        .iter()
        .enumerate()
        .map(|(k, r)| (r.measured(), at(k), Params::new(20)))
        .collect();
    let paper: Vec<(f64, f64, Params)> = rows
        .iter()
        .enumerate()
        .map(|(k, r)| (r.paper, at(k), Params::new(20)))
        .collect();
    let plate: Vec<(f64, f64, Params)> = rows
        .iter()
        .enumerate()
        .filter_map(|(k, r)| Some((r.plate.parse::<f64>().ok()?, at(k), Params::new(20))))
        .collect();
    b.model("paper, epithelia", &paper, COLORS[0]).style = Style::Points(Mark::Ring);
    b.model("solid plate", &plate, COLORS[2]).style = Style::Points(Mark::Square);
    b.model("vertex model (log-log fit)", &fit, COLORS[1]).style = Style::Points(Mark::Circle);
    let mut out = b.finish();
    out.csv = String::from(
        "quantity,against,regime,measured_exponent,paper_exponent,solid_plate,supported_solid_plate\n",
    );
    for (k, r) in rows.iter().enumerate() {
        let measured = r.measured();
        let _ = writeln!(
            out.csv,
            "{},{},{},{:.4},{},{},{}",
            r.quantity, r.against, r.regime, measured, r.paper_text, r.plate, r.supported_plate
        );
        let local = r.local_slopes();
        let spread = local
            .iter()
            .map(|s| (s - measured).abs())
            .fold(0.0f64, f64::max);
        let compliance = (measured - stiff[k].measured()).abs();
        let tolerance = super::justify::round_up(1.5 * (spread + compliance) + 0.005);
        out.checks.push(Check {
            what: format!("{} ~ ({})^x", r.quantity, r.against),
            regime: r.regime.into(),
            deviation: (measured - r.paper).abs(),
            tolerance: Some(tolerance),
            points: r.data.len(),
            error_model: format!(
                "A power law fitted over a finite range picks up the next order of the expansion, which bends \
                 the log-log curve: the local slopes between neighbouring points span {:.4} .. {:.4}, at most \
                 {spread:.4} from the fitted {measured:.4}; the area compliance shifts the exponent by {compliance:.4} \
                 (the same fit at kappa_A = 1e4). If the paper's exponent is the asymptotic one of incompressible \
                 cells, the fit lies within their sum of it; the tolerance is 1.5 x the sum plus 0.005.",
                local.iter().copied().fold(f64::INFINITY, f64::min),
                local.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ),
            trend: Some(super::Trend {
                parameter: "local slope k (toward the regime)".into(),
                expected: format!("local slopes approaching the paper's {}", r.paper_text),
                points: local
                    .iter()
                    .enumerate()
                    .map(|(k, s)| ((k + 1) as f64, (s - r.paper).abs()))
                    .collect(),
            }),
            known_disagreement: None,
        });
    }
    Ok(out)
}

/// Table 1 as Markdown (from the panel's CSV).
pub fn markdown(p: &PanelOutput) -> String {
    let mut s = String::from(
        "| quantity | against | regime | vertex model (fit) | paper, epithelia | solid plate | supported solid plate |\n|---|---|---|---|---|---|---|\n",
    );
    for line in p.csv.lines().skip(1) {
        let c: Vec<String> = line.split(',').map(super::report::md_cell).collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            c[0], c[1], c[2], c[3], c[4], c[5], c[6]
        );
    }
    s
}
