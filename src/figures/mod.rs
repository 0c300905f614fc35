//! Reproduction of the paper's figure panels and Table 1 (MODEL.md, "The figures").
//!
//! Every panel is computed from the discrete model (exact Bloch stability for
//! thresholds, wavenumbers and tau; Newton relaxations for shapes) and drawn
//! against the continuum theory's curves. No theory value enters a model series.

mod panels;
pub mod plot;
mod report;
mod table1;

pub use report::write_reports;

use crate::error::{Error, Result};
use crate::io::write_atomic;
use crate::params::Params;
use crate::render::{self, Figure, draw_tissue};
use crate::tissue::Tissue;
use plot::Plot;
use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Run options.
#[derive(Debug, Clone, Copy, Default)]
pub struct Options {
    /// Coarser grids, same panels (for tests).
    pub quick: bool,
    /// Reuse panels an earlier run of the same version and mode finished in the same folder.
    pub resume: bool,
}

/// One model-versus-theory comparison of a panel.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Check {
    /// What is compared.
    pub what: String,
    /// The theory's regime of validity the comparison stays in.
    pub regime: String,
    /// Largest relative deviation |model - theory| / max(|theory|, floor) over the points.
    pub deviation: f64,
    /// Stated tolerance.
    pub tolerance: f64,
    /// Points compared.
    pub points: usize,
    /// Set when the comparison tests a claim of the paper that the discrete model
    /// contradicts: the reason, stated in the report beside the exceedance.
    pub known_disagreement: Option<String>,
}

impl Check {
    /// Whether the deviation is within the tolerance.
    pub fn passed(&self) -> bool {
        self.deviation <= self.tolerance
    }
}

/// A relaxed (or mode) shape drawn beside a panel.
pub struct Drawing {
    /// Caption.
    pub title: String,
    /// The tissue.
    pub tissue: Tissue,
}

/// Everything one panel produces.
pub struct PanelOutput {
    /// Panel id ("1d", "2a", ...).
    pub id: &'static str,
    /// The plot.
    pub plot: Plot,
    /// CSV rows (with header) of every model point and theory curve.
    pub csv: String,
    /// Comparisons.
    pub checks: Vec<Check>,
    /// Tissue drawings, composed into `<id>_shapes.svg/png`.
    pub drawings: Vec<Drawing>,
}

/// CSV header shared by all panels.
pub const CSV_HEADER: &str =
    "series,source,x,y,gamma,delta,bm_rigidity,stroma_modulus,cell_area,n_cells";

/// Collects a panel's series, CSV and checks.
pub(crate) struct Builder {
    out: PanelOutput,
}

impl Builder {
    pub(crate) fn new(id: &'static str, plot: Plot) -> Self {
        Builder {
            out: PanelOutput {
                id,
                plot,
                csv: format!("{CSV_HEADER}\n"),
                checks: Vec::new(),
                drawings: Vec::new(),
            },
        }
    }

    /// Model points with the parameters they were computed at.
    pub(crate) fn model(&mut self, label: &str, pts: &[(f64, f64, Params)], color: RGBColor) {
        let name = csv_field(label);
        for (x, y, p) in pts {
            let _ = writeln!(
                self.out.csv,
                "{name},model,{x:.12e},{y:.12e},{},{},{},{},{},{}",
                p.gamma, p.delta, p.bm_rigidity, p.stroma_modulus, p.cell_area, p.n_cells
            );
        }
        let xy = pts.iter().map(|(x, y, _)| (*x, *y)).collect();
        self.out
            .plot
            .series
            .push(plot::Series::points(label, xy, color));
    }

    /// A theory curve (dashed for secondary forms).
    pub(crate) fn theory(
        &mut self,
        label: &str,
        pts: Vec<(f64, f64)>,
        color: RGBColor,
        dashed: bool,
    ) {
        let name = csv_field(label);
        for (x, y) in &pts {
            let _ = writeln!(self.out.csv, "{name},theory,{x:.12e},{y:.12e},,,,,,");
        }
        self.out.plot.series.push(if dashed {
            plot::Series::dashed(label, pts, color)
        } else {
            plot::Series::line(label, pts, color)
        });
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
            tolerance,
            points: pairs.len(),
            known_disagreement: None,
        });
    }

    /// Marks the last check as a known disagreement with the paper, with the reason.
    pub(crate) fn known_disagreement(&mut self, reason: &str) {
        if let Some(c) = self.out.checks.last_mut() {
            c.known_disagreement = Some(reason.into());
        }
    }

    pub(crate) fn note(&mut self, x: f64, y: f64, text: &str) {
        self.out.plot.notes.push((x, y, text.into()));
    }

    pub(crate) fn drawing(&mut self, title: String, tissue: Tissue) {
        self.out.drawings.push(Drawing { title, tissue });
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

/// The panels, in the paper's order.
pub const PANELS: [&str; 16] = [
    "1d", "2a", "2b", "2c", "2d", "2e", "2f", "3b", "3c", "4a", "4b", "4c", "4d", "4e", "4f",
    "table1",
];

/// Computes one panel.
pub fn compute(id: &str, o: Options) -> Result<PanelOutput> {
    match id {
        "1d" => panels::fig1d(o),
        "2a" => panels::fig2a(o),
        "2b" => panels::fig2b(o),
        "2c" => panels::fig2c(o),
        "2d" => panels::fig2d(o),
        "2e" => panels::fig2e(o),
        "2f" => panels::fig2f(o),
        "3b" => panels::fig3b(o),
        "3c" => panels::fig3c(o),
        "4a" => panels::fig4a(o),
        "4b" => panels::fig4b(o),
        "4c" => panels::fig4c(o),
        "4d" => panels::fig4d(o),
        "4e" => panels::fig4e(o),
        "4f" => panels::fig4f(o),
        "table1" => table1::table1(o),
        _ => Err(Error::InvalidParameter {
            name: "only",
            value: id.into(),
            range: format!("a comma-separated list of {}", PANELS.join(",")),
        }),
    }
}

/// Shapes stacked vertically, cells coloured by the phase of each shape.
struct Shapes<'a>(&'a [Drawing]);

impl Figure for Shapes<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let heights: Vec<u32> = self
            .0
            .iter()
            .map(|d| render::tissue_size(&d.tissue).1)
            .collect();
        let mut area = root.clone();
        for (d, h) in self.0.iter().zip(heights) {
            let (top, rest) = area.split_vertically(h);
            let colors = [render::phase_color(d.tissue.mode_shape().phase)];
            draw_tissue(&top, &d.tissue, &colors, &d.title)?;
            area = rest;
        }
        Ok(())
    }
}

/// What a run wrote for one panel.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PanelRecord {
    /// Panel id.
    pub id: String,
    /// Caption.
    pub title: String,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Comparisons.
    pub checks: Vec<Check>,
    /// Extra Markdown (Table 1).
    pub markdown: Option<String>,
}

/// Writes one panel's CSV, plot and drawings into `dir`.
pub fn write_panel(dir: &Path, p: &PanelOutput) -> Result<PanelRecord> {
    let stem = dir.join(p.id);
    let mut files = Vec::new();
    let csv = stem.with_extension("csv");
    write_atomic(&csv, p.csv.as_bytes())?;
    files.push(csv);
    files.extend(render::save_both(&stem, plot::SIZE, &p.plot)?);
    if !p.drawings.is_empty() {
        let h: u32 = p
            .drawings
            .iter()
            .map(|d| render::tissue_size(&d.tissue).1)
            .sum();
        files.extend(render::save_both(
            &dir.join(format!("{}_shapes", p.id)),
            (1200, h),
            &Shapes(&p.drawings),
        )?);
    }
    let markdown = if p.id == "table1" {
        let md = table1::markdown(p);
        let path = dir.join("table1.md");
        write_atomic(&path, md.as_bytes())?;
        files.push(path);
        Some(md)
    } else {
        None
    };
    Ok(PanelRecord {
        id: p.id.to_string(),
        title: p.plot.title.clone(),
        files,
        checks: p.checks.clone(),
        markdown,
    })
}

/// Where finished panels are recorded, for `--resume`.
fn record_path(dir: &Path, id: &str, o: Options) -> PathBuf {
    let mode = if o.quick { "quick" } else { "full" };
    dir.join(".epiflex-done")
        .join(format!("{id}-{mode}-v{}.json", env!("CARGO_PKG_VERSION")))
}

/// A panel finished earlier whose files are all still there.
fn finished(dir: &Path, id: &str, o: Options) -> Option<PanelRecord> {
    let text = std::fs::read_to_string(record_path(dir, id, o)).ok()?;
    let r: PanelRecord = serde_json::from_str(&text).ok()?;
    r.files.iter().all(|f| f.exists()).then_some(r)
}

/// Computes and writes one panel, and records it as finished.
fn run_panel(dir: &Path, id: &str, o: Options) -> Result<PanelRecord> {
    if o.resume
        && let Some(r) = finished(dir, id, o)
    {
        return Ok(r);
    }
    let r = compute(id, o).and_then(|p| write_panel(dir, &p))?;
    let json = serde_json::to_string_pretty(&r).expect("record serialises");
    write_atomic(&record_path(dir, id, o), json.as_bytes())?;
    Ok(r)
}

/// Computes and writes the panels `ids` in parallel (deterministic output for any
/// thread count), calling `progress` as each finishes; then the reports. Each
/// finished panel is recorded, so an interrupted run resumes with `resume`.
pub fn reproduce(
    dir: &Path,
    ids: &[&str],
    o: Options,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Vec<PanelRecord>> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        action: "write",
        path: dir.to_path_buf(),
        source,
    })?;
    let records: Vec<Result<PanelRecord>> = ids
        .par_iter()
        .map(|id| {
            let r = run_panel(dir, id, o);
            progress(id);
            r
        })
        .collect();
    let records = records.into_iter().collect::<Result<Vec<_>>>()?;
    write_reports(dir, &records, o)?;
    Ok(records)
}
