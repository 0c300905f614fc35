//! What a panel produces (its chart, CSV, comparisons, drawings, notes:
//! [`PanelOutput`], collected by a [`Builder`]) and what a run records of it
//! ([`PanelRecord`]); the parallel map the panels compute their points with.

use crate::error::Result;
use crate::params::Params;
use crate::plot::svg::Rgb;
use crate::plot::{self, Chart, MARKS, Series, Style};
use crate::render::{Coloring, TissuePicture};
use crate::tissue::Tissue;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// (x, y, parameters) of a model series.
pub(crate) type Points = Vec<(f64, f64, Params)>;

/// One model-versus-theory comparison of a panel.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Check {
    /// What is compared.
    pub what: String,
    /// The theory's regime of validity the comparison stays in.
    pub regime: String,
    /// Largest relative deviation |model - theory| / max(|theory|, floor) over the points.
    pub deviation: f64,
    /// Stated tolerance; None where the error model does not hold (the closed form fails).
    pub tolerance: Option<f64>,
    /// Points compared.
    pub points: usize,
    /// The error model the tolerance comes from, stated before the result: which
    /// neglected terms the deviation should be made of, and how large they are.
    #[serde(default)]
    pub error_model: String,
    /// The deviation at parameters approaching the theory's regime, showing it shrink.
    #[serde(default)]
    pub trend: Option<Trend>,
    /// Set when the comparison tests a claim of the paper that the discrete model
    /// contradicts: the reason, stated in the report beside the exceedance.
    pub known_disagreement: Option<String>,
}

/// The deviation of a comparison along a path toward the theory's regime.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Trend {
    /// The parameter varied (e.g. "L", "K", "kappa_A").
    pub parameter: String,
    /// What the error model expects (e.g. "~ L^-2").
    pub expected: String,
    /// (parameter value, deviation) pairs, toward the regime last.
    pub points: Vec<(f64, f64)>,
}

impl Trend {
    /// Least-squares slope of log(deviation) against log(parameter).
    pub fn slope(&self) -> Option<f64> {
        let lp: Vec<(f64, f64)> = self
            .points
            .iter()
            .filter(|(x, y)| *x > 0.0 && *y > 0.0)
            .map(|(x, y)| (x.ln(), y.ln()))
            .collect();
        if lp.len() < 2 {
            return None;
        }
        Some(crate::numeric::line_fit(&lp).0).filter(|s| s.is_finite())
    }
}

impl Check {
    /// Whether the deviation is within the tolerance.
    pub fn passed(&self) -> bool {
        self.tolerance.is_some_and(|t| self.deviation <= t)
    }

    /// Whether the comparison shows the closed form failing: its deviation does not
    /// shrink toward the theory's regime, so no tolerance applies.
    pub fn theory_fails(&self) -> bool {
        self.tolerance.is_none()
    }
}

/// Everything one panel produces.
pub struct PanelOutput {
    /// Panel id ("1d", "2a", ...).
    pub id: &'static str,
    /// The plot.
    pub plot: Chart,
    /// CSV rows (with header) of every model point and theory curve.
    pub csv: String,
    /// Comparisons.
    pub checks: Vec<Check>,
    /// Tissue drawings, composed into `<id>_shapes.svg/png`.
    pub drawings: Vec<TissuePicture>,
    /// Ring drawings, composed into `<id>_shapes.svg/png` as a grid.
    pub ring_drawings: Vec<crate::render::ring::RingPicture>,
    /// Explanations printed under the panel in the report.
    pub notes: Vec<String>,
}

/// CSV header shared by all panels.
pub const CSV_HEADER: &str =
    "series,source,x,y,gamma,delta,bm_rigidity,stroma_modulus,cell_area,n_cells";

/// Collects a panel's series, CSV and checks.
pub(crate) struct Builder {
    out: PanelOutput,
}

impl Builder {
    pub(crate) fn new(id: &'static str, plot: Chart) -> Self {
        Builder {
            out: PanelOutput {
                id,
                plot,
                csv: format!("{CSV_HEADER}\n"),
                checks: Vec::new(),
                drawings: Vec::new(),
                ring_drawings: Vec::new(),
                notes: Vec::new(),
            },
        }
    }

    /// Model points with the parameters they were computed at.
    pub(crate) fn model(
        &mut self,
        label: &str,
        pts: &[(f64, f64, Params)],
        color: Rgb,
    ) -> &mut Series {
        let name = csv_field(label);
        for (x, y, p) in pts {
            let _ = writeln!(
                self.out.csv,
                "{name},model,{x:.12e},{y:.12e},{},{},{},{},{},{}",
                p.gamma, p.delta, p.bm_rigidity, p.stroma_modulus, p.cell_area, p.n_cells
            );
        }
        let xy = pts.iter().map(|(x, y, _)| (*x, *y)).collect();
        let k = self
            .out
            .plot
            .series
            .iter()
            .filter(|s| matches!(s.style, Style::Points(_)))
            .count();
        let series = &mut self.out.plot.series;
        series.push(Series::new(
            label,
            xy,
            Style::Points(MARKS[k % MARKS.len()]),
            color,
        ));
        series.last_mut().expect("just pushed")
    }

    /// A theory curve (dashed for secondary forms).
    pub(crate) fn theory(
        &mut self,
        label: &str,
        pts: Vec<(f64, f64)>,
        color: Rgb,
        dashed: bool,
    ) -> &mut Series {
        let name = csv_field(label);
        for (x, y) in &pts {
            let _ = writeln!(self.out.csv, "{name},theory,{x:.12e},{y:.12e},,,,,,");
        }
        let style = if dashed { Style::Dashed } else { Style::Line };
        let series = &mut self.out.plot.series;
        series.push(Series::new(label, pts, style, color));
        series.last_mut().expect("just pushed")
    }

    /// Compares model values with theory values point by point. The floor keeps
    /// quantities that cross zero (tau vs Delta) from dividing by zero: a
    /// deviation is relative to max(|theory|, floor * max |theory|).
    pub(crate) fn check(
        &mut self,
        what: &str,
        regime: &str,
        pairs: &[(f64, f64)],
        floor: f64,
        tolerance: f64,
    ) {
        let scale = pairs.iter().fold(0.0f64, |m, p| m.max(p.1.abs()));
        let deviation = pairs
            .iter()
            .map(|(m, t)| (m - t).abs() / t.abs().max(floor * scale).max(1e-300))
            .fold(0.0, f64::max);
        self.out.checks.push(Check {
            what: what.into(),
            regime: regime.into(),
            deviation,
            tolerance: Some(tolerance),
            points: pairs.len(),
            error_model: String::new(),
            trend: None,
            known_disagreement: None,
        });
    }

    /// States the error model of the last check (why its tolerance is what it is).
    pub(crate) fn error_model(&mut self, text: &str) {
        if let Some(c) = self.out.checks.last_mut() {
            c.error_model = text.into();
        }
    }

    /// An explanation for the report, printed under the panel.
    pub(crate) fn explain(&mut self, text: &str) {
        self.out.notes.push(text.into());
    }

    pub(crate) fn push_check(&mut self, c: Check) {
        self.out.checks.push(c);
    }

    /// Marks the last check as a known disagreement with the paper, with the reason.
    pub(crate) fn known_disagreement(&mut self, reason: &str) {
        if let Some(c) = self.out.checks.last_mut() {
            c.known_disagreement = Some(reason.into());
        }
    }

    /// Shades tau > 0 (in phase, blue) and tau < 0 (anti-phase, orange) on a tau axis.
    pub(crate) fn phase_regions(&mut self) {
        use crate::render::{ANTI_PHASE, IN_PHASE};
        let r = &mut self.out.plot.regions;
        r.push(plot::Region::y_band(
            "in phase (tau > 0)",
            0.0,
            true,
            IN_PHASE,
        ));
        if self.out.plot.y.scale != plot::Scale::Log {
            r.push(plot::Region::y_band(
                "anti-phase (tau < 0)",
                0.0,
                false,
                ANTI_PHASE,
            ));
        }
    }

    /// A shaded region of the plane.
    pub(crate) fn region(&mut self, label: &str, polygon: Vec<(f64, f64)>, color: Rgb) {
        self.out.plot.regions.push(plot::Region {
            label: Some(label.into()),
            polygon,
            color,
            opacity: plot::REGION_OPACITY,
        });
    }

    /// Makes the x axis categorical with these names (points at x = 0, 1, ...).
    pub(crate) fn set_x_categories(&mut self, names: Vec<String>) {
        self.out.plot.x.scale = plot::Scale::Category(names);
    }

    pub(crate) fn note(&mut self, x: f64, y: f64, text: &str) {
        self.out.plot.notes.push((x, y, text.into()));
    }

    /// A relaxed shape of parameters `p`, cells coloured by phase, stroma drawn when K > 0.
    pub(crate) fn drawing(&mut self, title: String, tissue: Tissue, p: &Params) {
        self.out.drawings.push(TissuePicture {
            tissue,
            title,
            stroma: p.stroma_modulus > 0.0,
            coloring: Coloring::Phase,
        });
    }

    /// A ring's picture (cells coloured by thickness).
    pub(crate) fn ring_drawing(&mut self, p: crate::render::ring::RingPicture) {
        self.out.ring_drawings.push(p);
    }

    pub(crate) fn finish(self) -> PanelOutput {
        self.out
    }
}

/// A label as a CSV field: commas become semicolons, so every row splits plainly.
fn csv_field(label: &str) -> String {
    label.replace(',', ";")
}

/// A theory curve sampled on n points of [a, b] (log-spaced when `log`).
pub(crate) fn curve(
    a: f64,
    b: f64,
    n: usize,
    log: bool,
    f: impl Fn(f64) -> f64,
) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            let x = if log {
                (a.ln() + t * (b.ln() - a.ln())).exp()
            } else {
                a + t * (b - a)
            };
            (x, f(x))
        })
        .filter(|p| p.1.is_finite())
        .collect()
}

/// What a run wrote for one panel.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PanelRecord {
    /// Panel id.
    pub id: String,
    /// Caption.
    pub title: String,
    /// Files written, relative to the output folder.
    pub files: Vec<String>,
    /// Comparisons.
    pub checks: Vec<Check>,
    /// Extra Markdown (Table 1).
    pub markdown: Option<String>,
    /// Explanations printed under the panel.
    #[serde(default)]
    pub notes: Vec<String>,
    /// "quick" or "full".
    pub mode: String,
    /// epiflex version that wrote it.
    pub version: String,
}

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
