//! Reproduction of the paper's figure panels and Table 1 (docs/model.md, "The
//! figures").
//!
//! Every panel is computed from the discrete model (exact Bloch stability for
//! thresholds, wavenumbers and tau; Newton relaxations for shapes) and drawn
//! against the continuum theory's curves. No theory value enters a model series.
//!
//! The files, low to high: configs.rs (where the configs come from), output.rs
//! (what a panel produces), justify.rs and forms.rs (error models, closed
//! forms), notes.rs (named explanations and checks), spec.rs (a panel
//! declared as data), points.rs (its sweeps' points and values), beyond.rs and
//! table1.rs (the branch panels and Table 1), engine.rs (a declared panel
//! run), report.rs (the report of a run); this file runs and writes panels.

mod beyond;
mod configs;
mod crossover;
mod engine;
mod forms;
mod justify;
mod long_box;
mod notes;
mod output;
mod points;
mod report;
mod ring_branch;
mod spec;
mod table1;

pub use configs::{Options, Source, shipped};
pub use output::{Check, PanelOutput, PanelRecord, Trend};
pub use report::{md_row_cells, write_reports};

use crate::error::{Error, Result};
use crate::files::write_atomic;
use crate::plot;
use crate::render::Stack;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// The panels, in the paper's order, then those beyond the paper: the ids of
/// the declared panels (`figures/panels/*.toml`), in their built-in order.
pub const PANELS: [&str; configs::PANEL_SPECS.len()] = {
    let mut ids = [""; configs::PANEL_SPECS.len()];
    let mut i = 0;
    while i < ids.len() {
        ids[i] = configs::PANEL_SPECS[i].0;
        i += 1;
    }
    ids
};

/// Computes one panel.
pub fn compute(id: &str, o: &Options) -> Result<PanelOutput> {
    if let Some((id, spec)) = spec::PanelSpec::load(&o.source, id) {
        return engine::run(id, &spec?, o);
    }
    Err(Error::InvalidParameter {
        name: "only",
        value: id.into(),
        range: format!("a comma-separated list of {}", PANELS.join(",")),
    })
}

fn mode_name(o: &Options) -> &'static str {
    if o.quick { "quick" } else { "full" }
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Writes one panel's CSV, plot and drawings into `dir`.
pub fn write_panel(dir: &Path, p: &PanelOutput, o: &Options) -> Result<PanelRecord> {
    let stem = dir.join(p.id);
    let mut files = Vec::new();
    let csv = stem.with_extension("csv");
    write_atomic(&csv, p.csv.as_bytes())?;
    files.push(csv);
    files.extend(plot::save(&stem, &p.plot)?);
    if !p.drawings.is_empty() {
        files.extend(plot::save(
            &dir.join(format!("{}_shapes", p.id)),
            &Stack(p.drawings.clone()),
        )?);
    }
    if !p.ring_drawings.is_empty() {
        files.extend(plot::save(
            &dir.join(format!("{}_shapes", p.id)),
            &crate::render::ring::RingGrid(p.ring_drawings.clone()),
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
        files: files.iter().map(|f| file_name(f)).collect(),
        checks: p.checks.clone(),
        markdown,
        notes: p.notes.clone(),
        mode: mode_name(o).into(),
        version: env!("CARGO_PKG_VERSION").into(),
    })
}

/// Where a finished panel is recorded (for `--resume` and for the report).
fn record_path(dir: &Path, id: &str) -> PathBuf {
    dir.join(".epiflex-done").join(format!("{id}.json"))
}

/// The record of a panel written into `dir` by this version, if all its files are still there.
fn recorded(dir: &Path, id: &str) -> Option<PanelRecord> {
    let text = std::fs::read_to_string(record_path(dir, id)).ok()?;
    let r: PanelRecord = serde_json::from_str(&text).ok()?;
    (r.version == env!("CARGO_PKG_VERSION") && r.files.iter().all(|f| dir.join(f).exists()))
        .then_some(r)
}

/// Computes and writes one panel, and records it as finished.
fn run_panel(dir: &Path, id: &str, o: &Options) -> Result<PanelRecord> {
    if o.resume
        && let Some(r) = recorded(dir, id).filter(|r| r.mode == mode_name(o))
    {
        return Ok(r);
    }
    let r = compute(id, o).and_then(|p| write_panel(dir, &p, o))?;
    let json = serde_json::to_string_pretty(&r).expect("record serialises");
    write_atomic(&record_path(dir, id), json.as_bytes())?;
    Ok(r)
}

/// What [`reproduce`] did.
pub struct Run {
    /// The panels computed (or kept by resume) in this run, in the order asked.
    pub ran: Vec<PanelRecord>,
    /// Every panel the report now covers: those of this run and those an earlier
    /// run left in the folder, in the paper's order.
    pub report: Vec<PanelRecord>,
}

/// Computes and writes the panels `ids` in parallel (deterministic output for any
/// thread count), calling `progress` as each finishes; then one report of every
/// panel present in the folder. Each finished panel is recorded, so an
/// interrupted run resumes with `resume`, and a run of a few panels updates
/// only those in the report.
pub fn reproduce(
    dir: &Path,
    ids: &[&str],
    o: &Options,
    progress: &(dyn Fn(&str, bool) + Sync),
) -> Result<Run> {
    std::fs::create_dir_all(dir).map_err(|cause| Error::write(dir, cause))?;
    let records: Vec<Result<PanelRecord>> = ids
        .par_iter()
        .map(|id| {
            let r = run_panel(dir, id, o);
            progress(id, r.is_ok());
            r
        })
        .collect();
    let ran = records.into_iter().collect::<Result<Vec<_>>>()?;
    let report: Vec<PanelRecord> = PANELS.iter().filter_map(|id| recorded(dir, id)).collect();
    write_reports(dir, &report)?;
    Ok(Run { ran, report })
}
