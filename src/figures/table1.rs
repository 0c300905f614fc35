//! Table 1: scaling exponents measured by log-log fits on the vertex model,
//! beside the paper's exponents for epithelia and those of solid plates.

use super::panels::par_map;
use super::plot::{COLORS, Plot};
use super::{Builder, Check, Options, PanelOutput};
use crate::error::Result;
use crate::params::Params;
use crate::stability::{optimum, threshold};
use std::fmt::Write as _;

/// One row: the quantity, what it is varied against, the regime, the measured
/// exponent and the reference exponents (the paper's claim and the plates').
struct Row {
    quantity: &'static str,
    against: &'static str,
    regime: &'static str,
    measured: f64,
    paper: f64,
    paper_text: &'static str,
    plate: &'static str,
    supported_plate: &'static str,
}

/// Slope of log y against log x (least squares).
fn loglog_slope(pts: &[(f64, f64)]) -> f64 {
    let lp: Vec<(f64, f64)> = pts.iter().map(|(x, y)| (x.ln(), y.abs().ln())).collect();
    let n = lp.len() as f64;
    let (mx, my) = (
        lp.iter().map(|p| p.0).sum::<f64>() / n,
        lp.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = lp.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = lp.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// (q0, mu_c, eps_c) of the optimum (wrinkling).
fn opt3(p: &Params) -> Result<(f64, f64, f64)> {
    let o = optimum(p, None)?;
    Ok((
        o.q0_continuous.unwrap_or(f64::NAN),
        p.with_strain(o.eps_c).flat_load(),
        o.eps_c,
    ))
}

pub fn table1(o: Options) -> Result<PanelOutput> {
    let hs: Vec<usize> = if o.quick {
        vec![16, 22, 30]
    } else {
        vec![16, 18, 20, 22, 25, 28, 30]
    };
    // buckling, K = B = Delta = 0: vs h at L = 10 (N = 10 h), vs L at h = 2
    let buck_h = par_map(&hs, |&n| {
        let h = n as f64 / 10.0;
        let t = threshold(
            &Params {
                gamma: h * h,
                ..Params::new(n)
            },
            1,
            None,
        )?;
        Ok((h, t.mu_c, t.eps_c))
    })?;
    let ls: Vec<usize> = if o.quick {
        vec![20, 40, 80]
    } else {
        vec![20, 30, 40, 60, 80, 120]
    };
    let buck_l = par_map(&ls, |&n| {
        let t = threshold(&Params::new(n), 1, None)?;
        Ok((n as f64 / 2.0, t.mu_c, t.eps_c))
    })?;
    // stroma, Delta = B = 0: vs K at Gamma = 4, vs h at K = 0.01
    let ks: Vec<f64> = if o.quick {
        vec![1e-4, 1e-3, 1e-2]
    } else {
        vec![1e-4, 3e-4, 1e-3, 3e-3, 1e-2]
    };
    let st_k = par_map(&ks, |&k| {
        let (q, mu, e) = opt3(&Params {
            stroma_modulus: k,
            ..Params::new(20)
        })?;
        Ok((k, q, mu, e))
    })?;
    let st_h = par_map(&hs, |&n| {
        let h = n as f64 / 10.0;
        let (q, mu, e) = opt3(&Params {
            gamma: h * h,
            stroma_modulus: 0.01,
            ..Params::new(20)
        })?;
        Ok((h, q, mu, e))
    })?;
    // wrinkling by Delta (K = B = 0) against Delta - Delta_c of the model itself
    let dc = super::panels::delta_c_model(0.0)?;
    let dd: Vec<f64> = if o.quick {
        vec![0.05, 0.1, 0.2]
    } else {
        vec![0.03, 0.05, 0.08, 0.12, 0.2]
    };
    let wr = par_map(&dd, |&x| {
        let (q, mu, e) = opt3(&Params {
            delta: dc + x,
            ..Params::new(20)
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
            measured: loglog_slope(&col4(&st_k, 1)),
            paper: 1.0 / 3.0,
            paper_text: "1/3",
            plate: "- (q = 2 pi/L)",
            supported_plate: "1/3",
        },
        Row {
            quantity: "wavenumber q0",
            against: "h",
            regime: "K = 0.01",
            measured: loglog_slope(&col4(&st_h, 1)),
            paper: 0.0,
            paper_text: "0",
            plate: "- (q = 2 pi/L)",
            supported_plate: "-1",
        },
        Row {
            quantity: "wavenumber q0",
            against: "Delta - Delta_c",
            regime: "K = 0; wrinkling",
            measured: loglog_slope(&col4(&wr, 1)),
            paper: 0.5,
            paper_text: "1/2",
            plate: "-",
            supported_plate: "-",
        },
        Row {
            quantity: "critical force mu_c",
            against: "h",
            regime: "K = 0; buckling (L = 10)",
            measured: loglog_slope(&col(&buck_h, 1)),
            paper: 0.0,
            paper_text: "0",
            plate: "3",
            supported_plate: "-",
        },
        Row {
            quantity: "critical force mu_c",
            against: "L",
            regime: "K = 0; buckling (h = 2)",
            measured: loglog_slope(&col(&buck_l, 1)),
            paper: -2.0,
            paper_text: "-2",
            plate: "-2",
            supported_plate: "-",
        },
        Row {
            quantity: "critical force |mu_c|",
            against: "Delta - Delta_c",
            regime: "K = 0; wrinkling",
            measured: loglog_slope(&col4(&wr, 2)),
            paper: 2.0,
            paper_text: "2",
            plate: "-",
            supported_plate: "-",
        },
        Row {
            quantity: "critical force mu_c",
            against: "K",
            regime: "K > 0",
            measured: loglog_slope(&col4(&st_k, 2)),
            paper: 2.0 / 3.0,
            paper_text: "2/3",
            plate: "-",
            supported_plate: "2/3",
        },
        Row {
            quantity: "critical force mu_c",
            against: "h",
            regime: "K = 0.01",
            measured: loglog_slope(&col4(&st_h, 2)),
            paper: 0.0,
            paper_text: "0",
            plate: "-",
            supported_plate: "1",
        },
        Row {
            quantity: "critical strain eps_c",
            against: "h",
            regime: "K = 0; buckling (L = 10)",
            measured: loglog_slope(&col(&buck_h, 2)),
            paper: -2.0,
            paper_text: "-2",
            plate: "2",
            supported_plate: "-",
        },
        Row {
            quantity: "critical strain eps_c",
            against: "L",
            regime: "K = 0; buckling (h = 2)",
            measured: loglog_slope(&col(&buck_l, 2)),
            paper: -2.0,
            paper_text: "-2",
            plate: "-2",
            supported_plate: "-",
        },
        Row {
            quantity: "critical strain |eps_c|",
            against: "Delta - Delta_c",
            regime: "K = 0; wrinkling",
            measured: loglog_slope(&col4(&wr, 3)),
            paper: 2.0,
            paper_text: "2",
            plate: "-",
            supported_plate: "-",
        },
        Row {
            quantity: "critical strain eps_c",
            against: "K",
            regime: "K > 0",
            measured: loglog_slope(&col4(&st_k, 3)),
            paper: 2.0 / 3.0,
            paper_text: "2/3",
            plate: "-",
            supported_plate: "2/3",
        },
        Row {
            quantity: "critical strain eps_c",
            against: "h",
            regime: "K = 0.01",
            measured: loglog_slope(&col4(&st_h, 3)),
            paper: -2.0,
            paper_text: "-2",
            plate: "-",
            supported_plate: "0",
        },
    ];
    let mut plot = Plot::new(
        "Table 1: scaling exponents, vertex model vs theory",
        "exponent claimed by the paper (epithelia)",
        "exponent fitted on the vertex model",
    );
    plot.notes
        .push((-1.9, 2.2, format!("Delta_c of the model: {dc:.4}")));
    let mut b = Builder::new("table1", plot);
    let pts: Vec<(f64, f64, Params)> = rows
        .iter()
        .map(|r| (r.paper, r.measured, Params::new(20)))
        .collect();
    b.model("fitted exponents", &pts, COLORS[1]);
    b.theory("y = x", vec![(-2.3, -2.3), (3.1, 3.1)], COLORS[0], false);
    let mut out = b.finish();
    out.csv = String::from(
        "quantity,against,regime,measured_exponent,paper_exponent,solid_plate,supported_solid_plate\n",
    );
    for r in &rows {
        let _ = writeln!(
            out.csv,
            "{},{},{},{:.4},{},{},{}",
            r.quantity, r.against, r.regime, r.measured, r.paper_text, r.plate, r.supported_plate
        );
        out.checks.push(Check {
            what: format!("{} ~ ({})^x", r.quantity, r.against),
            regime: r.regime.into(),
            deviation: (r.measured - r.paper).abs(),
            tolerance: 0.08,
            points: 0,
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
        let c: Vec<&str> = line.split(',').collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            c[0], c[1], c[2], c[3], c[4], c[5], c[6]
        );
    }
    s
}
