//! Table 1: scaling exponents measured by log-log fits on the vertex model,
//! beside the paper's exponents for epithelia and those of solid plates. The
//! rows are declared in `figures/panels/table1.toml` (each a sweep of
//! `figures/table1_*.toml`, the columns fitted and the reference exponents).

use super::configs::Options;
use super::output::{Builder, Check, PanelOutput};
use super::points::{Point, points, value};
use super::spec::{PanelSpec, TableSpec};
use crate::error::{Error, Result};
use crate::params::Params;
use crate::plot::{Chart, Mark, PALETTE as COLORS, Scale, Style};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// One row: the quantity, what it is varied against, the regime, the measured
/// exponent and the reference exponents (the paper's claim and the plates').
struct Row<'a> {
    quantity: &'a str,
    against: &'a str,
    regime: &'a str,
    /// The (x, y) points the exponent is fitted to.
    data: Vec<(f64, f64)>,
    paper: f64,
    paper_text: &'a str,
    plate: &'a str,
    supported_plate: &'a str,
}

/// Slope of log |y| against log x (least squares).
fn loglog_slope(pts: &[(f64, f64)]) -> f64 {
    let lp: Vec<(f64, f64)> = pts.iter().map(|(x, y)| (x.ln(), y.abs().ln())).collect();
    crate::numeric::line_fit(&lp).0
}

impl Row<'_> {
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

/// An exponent as the table writes it: "1/3", "-2", "0.5".
fn exponent(text: &str) -> Option<f64> {
    match text.split_once('/') {
        Some((a, b)) => Some(a.trim().parse::<f64>().ok()? / b.trim().parse::<f64>().ok()?),
        None => text.trim().parse().ok(),
    }
}

/// The rows of the table at the parameters `at` (e.g. the area modulus), from
/// the sweeps' points.
fn fitted_rows<'a>(
    t: &'a TableSpec,
    sweeps: &BTreeMap<String, Vec<Point>>,
    at: &BTreeMap<String, f64>,
) -> Result<Vec<Row<'a>>> {
    t.row
        .iter()
        .map(|r| {
            let data = sweeps[r.sweep.get_ref()]
                .iter()
                .filter(|p| at.iter().all(|(k, v)| p.input(k) == Some(*v)))
                .map(|p| {
                    (
                        value(&r.x, &p.value, &p.inputs, &p.params),
                        value(&r.y, &p.value, &p.inputs, &p.params),
                    )
                })
                .collect();
            Ok(Row {
                quantity: &r.quantity,
                against: &r.against,
                regime: &r.regime,
                data,
                paper: exponent(&r.paper).ok_or_else(|| Error::InvalidParameter {
                    name: "paper",
                    value: r.paper.clone(),
                    range: "an exponent of Table 1, e.g. 1/3 or -2".into(),
                })?,
                paper_text: &r.paper,
                plate: &r.plate,
                supported_plate: &r.supported_plate,
            })
        })
        .collect()
}

/// Table 1 from its declaration. Always on the full grids, also with `--quick`: the
/// curvature of a fit (its error model) needs more than three points, and the
/// whole table takes 0.2 s.
pub(crate) fn run(id: &'static str, spec: &PanelSpec, o: &Options) -> Result<PanelOutput> {
    let t = spec.table.as_ref().expect("a table");
    let mut sweeps: BTreeMap<String, Vec<Point>> = BTreeMap::new();
    for r in &t.row {
        let name = r.sweep.get_ref();
        if !sweeps.contains_key(name) {
            let plan = crate::sweep::Plan::new(o.source.sweep(name)?)?;
            sweeps.insert(name.clone(), points(&plan)?);
        }
    }
    let rows = fitted_rows(t, &sweeps, &t.fit_at)?;
    // the same fits with nearly incompressible cells: the compliance's share of each exponent
    let stiff = fitted_rows(t, &sweeps, &t.compliance_at)?;
    // the model's own Delta_c where a sweep measured from it
    let dc = sweeps
        .values()
        .flatten()
        .filter(|p| t.fit_at.iter().all(|(k, v)| p.input(k) == Some(*v)))
        .find_map(|p| p.num("delta_c"));
    let title = match dc {
        Some(dc) => spec.title.replace("{delta_c}", &format!("{dc:.4}")),
        None => spec.title.clone(),
    };
    let mut plot = Chart::new(title, &spec.x.label, &spec.y.label);
    // one row per exponent, top to bottom in the table's order
    let names: Vec<String> = rows
        .iter()
        .rev()
        .map(|r| format!("{} ~ ({})^x, {}", r.quantity, r.against, r.regime))
        .collect();
    plot.y.scale = Scale::Category(names);
    plot.size = (1000.0, 640.0);
    let mut b = Builder::new(id, plot);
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
            trend: Some(super::output::Trend {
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
