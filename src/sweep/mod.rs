//! Sweeps: a task ([`TaskSpec`]) at every point of a grid of parameters (a TOML
//! config, [`Config`], checked into a [`Plan`]), one CSV row per point, in
//! parallel, resumable, in deterministic shards for a cluster, and shards
//! merged back.
//!
//! The files, low to high: task.rs (the tasks, their results' columns and
//! runs), boundary.rs and cells.rs beneath it, config.rs (the TOML), options.rs
//! (a task's options read from it), plan.rs (both checked), plot.rs (a sweep's
//! CSV drawn).
//!
//! A row: `point` (the index in the canonical enumeration of the grid, the first
//! axis slowest), every input, every output of the task's `--json` (nested
//! objects as dotted names, lists as JSON), `status` (ok / failed) and `message`.
//! Rows are appended and flushed as they finish; when all points of the run are
//! done the file is rewritten sorted by `point` (temp file + rename), so that
//! the file does not depend on the thread count. A sidecar `NAME.json` holds
//! the config, the version and the wall time.
//!
//! ```no_run
//! use epiflex::sweep::{Plan, RunOptions, run};
//! let plan = Plan::from_file("figures/2c.toml".as_ref()).unwrap();
//! let s = run(&plan, &RunOptions::new("2c.csv"), &|_, _| {}).unwrap();
//! println!("{} points, {} failed", s.ran, s.failed);
//! ```

mod boundary;
mod cells;
mod config;
mod options;
mod plan;
pub mod plot;
mod task;
#[cfg(test)]
mod tests;

pub use boundary::{BoundaryResult, BoundarySearch};
pub use cells::{cell, leaves};
pub use config::{Config, FitSpec, GridAxis, Scalar, params_of};
pub use plan::Plan;
pub use task::{AboveThreshold, Inversion, Task, TaskSpec, ThresholdRow};
pub(crate) use task::{above_threshold, inversion};

use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Rows of a sweep CSV by point.
pub type Rows = BTreeMap<usize, Vec<String>>;

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The CSV written (appended to with `resume`).
    pub out: PathBuf,
    /// Worker threads (None: rayon's default, one per core).
    pub threads: Option<usize>,
    /// Run only the I-th of N slices (1-based): the points with index % N == I - 1.
    pub shard: Option<(usize, usize)>,
    /// Skip the points already in `out`.
    pub resume: bool,
}

impl RunOptions {
    pub fn new(out: impl Into<PathBuf>) -> Self {
        RunOptions {
            out: out.into(),
            threads: None,
            shard: None,
            resume: false,
        }
    }
}

/// What a run did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Points of this run (the shard's).
    pub points: usize,
    /// Points found done in the file (resume).
    pub skipped: usize,
    /// Points computed now.
    pub ran: usize,
    /// Of those, failed.
    pub failed: usize,
    pub seconds: f64,
    /// The config's fits over the file's rows.
    pub fits: Vec<Fit>,
}

/// Parses "I/N" (1 <= I <= N).
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || Error::InvalidParameter {
        name: "shard",
        value: s.into(),
        range: "I/N with integers 1 <= I <= N".into(),
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n) = (
        i.trim().parse::<usize>().map_err(|_| bad())?,
        n.trim().parse::<usize>().map_err(|_| bad())?,
    );
    if i == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

/// One finished row as CSV text (with its newline), for the file `out`.
fn row_text(fields: &[String], out: &Path) -> Result<Vec<u8>> {
    // into memory: the writer's only failures are its sink's (none here), so
    // an error is reported as the file's
    let fail = |e: csv::Error| Error::write(out, std::io::Error::other(e.to_string()));
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    w.write_record(fields).map_err(fail)?;
    w.into_inner()
        .map_err(|e| Error::write(out, std::io::Error::other(e.to_string())))
}

/// The row of point `index`: the task run, or its failure recorded.
fn compute(c: &Config, spec: &TaskSpec, columns: &[String], index: usize) -> Vec<String> {
    let inputs = c.point(index);
    let mut row = vec![index.to_string()];
    row.extend(inputs.iter().map(|(_, s)| s.cell()));
    let result = params_of(&inputs).and_then(|p| spec.run(&p));
    match result {
        Ok(v) => {
            row.extend(columns.iter().map(|k| cell(&v, k)));
            row.push("ok".into());
            row.push(String::new());
        }
        Err(e) => {
            row.extend(columns.iter().map(|_| String::new()));
            row.push("failed".into());
            row.push(e.to_string());
        }
    }
    row
}

/// The CSV rows (as cells) of the points `which` of `c` (all where None), in
/// parallel, in the order given: what a sweep writes, for callers that keep
/// the rows in memory (Python, a Dask worker's chunk). `done` (if any) counts
/// the points finished, for a progress display on another thread.
pub fn rows(
    plan: &Plan,
    which: Option<&[usize]>,
    done: Option<&std::sync::atomic::AtomicUsize>,
) -> Result<(Vec<String>, Vec<Vec<String>>)> {
    use rayon::prelude::*;
    let (c, spec) = (plan.config(), plan.task());
    let head = plan.header();
    let columns = plan.columns();
    let all: Vec<usize> = match which {
        Some(w) => {
            if let Some(&bad) = w.iter().find(|&&i| i >= c.len()) {
                return Err(Error::InvalidParameter {
                    name: "points",
                    value: bad.to_string(),
                    range: format!("0 <= point < {}", c.len()),
                });
            }
            w.to_vec()
        }
        None => (0..c.len()).collect(),
    };
    // the caller's cancellation reaches the workers; a point cancelled midway
    // would be recorded as failed, so the rows are dropped then
    let token = crate::cancel::current();
    let rows = all
        .par_iter()
        .map(|&i| {
            crate::cancel::scoped(&token, || {
                crate::cancel::check()?;
                let row = compute(c, spec, &columns, i);
                if let Some(d) = done {
                    d.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                }
                Ok(row)
            })
        })
        .collect::<Result<_>>()?;
    crate::cancel::check()?;
    Ok((head, rows))
}

/// One evaluated point of [`evaluate`].
#[derive(Debug)]
pub struct Evaluated {
    pub point: usize,
    pub inputs: Vec<(String, Scalar)>,
    /// The point's parameters and the task's JSON there.
    pub result: Result<(crate::params::Params, serde_json::Value)>,
}

/// Every point of a plan in memory, in parallel, in the order of the points
/// (what `reproduce` draws; [`run`] writes the same to a CSV).
pub fn evaluate(plan: &Plan) -> Vec<Evaluated> {
    use rayon::prelude::*;
    let (c, spec) = (plan.config(), plan.task());
    (0..c.len())
        .into_par_iter()
        .map(|point| {
            let inputs = c.point(point);
            let result = params_of(&inputs).and_then(|p| Ok((p, spec.run(&p)?)));
            Evaluated {
                point,
                inputs,
                result,
            }
        })
        .collect()
}

/// Reads a sweep CSV: its header and rows by point (the last, partial line of a
/// killed run dropped; a repeated point is an error naming it).
pub fn read_csv(path: &Path) -> Result<(Vec<String>, Rows)> {
    let text = crate::files::read_to_string(path)?;
    // a line without its newline is a row the kill interrupted
    let complete = match text.rfind('\n') {
        Some(i) => &text[..=i],
        None => "",
    };
    let bad = |msg: String| Error::BadFile {
        path: path.into(),
        message: msg,
    };
    let mut r = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(complete.as_bytes());
    let header: Vec<String> = r
        .headers()
        .map_err(|e| bad(format!("not a sweep CSV: {e}")))?
        .iter()
        .map(String::from)
        .collect();
    if header.first().map(String::as_str) != Some("point") {
        return Err(bad(
            "not a sweep CSV: the first column is not 'point'".into()
        ));
    }
    let mut rows = BTreeMap::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| bad(format!("malformed row: {e}")))?;
        let fields: Vec<String> = rec.iter().map(String::from).collect();
        let point: usize = fields[0]
            .parse()
            .map_err(|_| bad(format!("point '{}' is not an index", fields[0])))?;
        if let Some(old) = rows.insert(point, fields.clone())
            && old != fields
        {
            return Err(bad(format!(
                "point {point} appears twice with different values"
            )));
        }
    }
    Ok((header, rows))
}

/// Writes header and rows sorted by point, atomically.
fn write_sorted(path: &Path, header: &[String], rows: &BTreeMap<usize, Vec<String>>) -> Result<()> {
    let mut out = row_text(header, path)?;
    for r in rows.values() {
        out.extend(row_text(r, path)?);
    }
    crate::files::write_atomic(path, &out)
}

/// Runs the sweep; `progress(done, total)` after each point.
pub fn run(
    plan: &Plan,
    o: &RunOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Summary> {
    let started = Instant::now();
    let (c, spec) = (plan.config(), plan.task());
    let columns = plan.columns();
    let head = plan.header();
    let (i, n) = o.shard.unwrap_or((1, 1));
    let mine: Vec<usize> = (0..c.len()).filter(|p| p % n == i - 1).collect();
    let io = |cause| Error::write(o.out.clone(), cause);
    let mut done = BTreeMap::new();
    if o.out.exists() {
        if !o.resume {
            return Err(Error::InvalidParameter {
                name: "out",
                value: o.out.display().to_string(),
                range: "a file that does not exist yet (or --resume to go on with it)".into(),
            });
        }
        let (h, rows) = read_csv(&o.out)?;
        if h != head {
            return Err(Error::BadFile {
                path: o.out.clone(),
                message: "its columns are not this config's: a different sweep".into(),
            });
        }
        done = rows;
    }
    // the header of a new file; an old one rewritten without the partial last line
    // of a killed run, so that rows are appended after whole lines
    write_sorted(&o.out, &head, &done)?;
    let todo: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|p| !done.contains_key(p))
        .collect();
    let skipped = mine.len() - todo.len();
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&o.out)
        .map_err(io)?;
    let sink = Mutex::new((file, skipped, 0usize, None::<Error>));
    let total = mine.len();
    let work = || {
        use rayon::prelude::*;
        todo.par_iter().for_each(|&p| {
            let row = compute(c, spec, &columns, p);
            let failed = row[row.len() - 2] == "failed";
            let text = row_text(&row, &o.out);
            let mut g = sink.lock().unwrap_or_else(|e| e.into_inner());
            let (file, count, fails, err) = &mut *g;
            if err.is_some() {
                return;
            }
            let written =
                text.and_then(|t| file.write_all(&t).and_then(|_| file.flush()).map_err(io));
            match written {
                Ok(()) => {
                    *count += 1;
                    *fails += failed as usize;
                    progress(*count, total);
                }
                Err(e) => *err = Some(e),
            }
        })
    };
    match o.threads {
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| Error::ThreadPool(e.to_string()))?
            .install(work),
        None => work(),
    }
    let (_, _, failed, err) = sink.into_inner().unwrap_or_else(|e| e.into_inner());
    if let Some(e) = err {
        return Err(e);
    }
    // every point of the run is in the file: sort it
    let (_, rows) = read_csv(&o.out)?;
    write_sorted(&o.out, &head, &rows)?;
    let summary = Summary {
        points: total,
        skipped,
        ran: todo.len(),
        failed,
        seconds: started.elapsed().as_secs_f64(),
        fits: fits(&head, &rows, &c.fits),
    };
    let side = serde_json::json!({
        "config": c.text, "config_source": c.source, "epiflex_version": env!("CARGO_PKG_VERSION"),
        "shard": o.shard.map(|(i, n)| format!("{i}/{n}")), "summary": summary,
        "wall_seconds": summary.seconds,
    });
    crate::files::write_atomic(
        &o.out.with_extension("json"),
        serde_json::to_string_pretty(&side)
            .expect("json")
            .as_bytes(),
    )?;
    Ok(summary)
}

/// The result of a [`FitSpec`] over a sweep's rows.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Fit {
    pub x: String,
    pub y: String,
    /// "loglog" (slope = exponent) or "linear".
    pub kind: &'static str,
    /// The value of the `by` input of this fit, if any.
    pub by: Option<String>,
    pub slope: f64,
    pub intercept: f64,
    /// Standard error of the slope from the residuals (None with two points).
    pub slope_error: Option<f64>,
    pub points: usize,
}

/// Least-squares fits of `specs` over the rows with status ok (points where x or
/// y is empty, or not positive on a log axis, left out); a fit with fewer than
/// two points is absent.
pub fn fits(header: &[String], rows: &Rows, specs: &[FitSpec]) -> Vec<Fit> {
    let col = |n: &str| header.iter().position(|h| h == n);
    let status = header.len() - 2;
    let mut out = Vec::new();
    for f in specs {
        let (Some(ix), Some(iy)) = (col(&f.x), col(&f.y)) else {
            continue;
        };
        let ib = f.by.as_deref().and_then(col);
        let mut groups: Vec<plot::Group> = Vec::new();
        for r in rows.values().filter(|r| r[status] == "ok") {
            let (Ok(x), Ok(y)) = (r[ix].parse::<f64>(), r[iy].parse::<f64>()) else {
                continue;
            };
            let (x, y) = if f.loglog {
                if x <= 0.0 || y == 0.0 {
                    continue;
                }
                (x.ln(), y.abs().ln())
            } else {
                (x, y)
            };
            let key = ib.map(|i| r[i].clone());
            match groups.iter_mut().find(|g| g.0 == key) {
                Some(g) => g.1.push((x, y)),
                None => groups.push((key, vec![(x, y)])),
            }
        }
        for (by, pts) in groups {
            if pts.len() < 2 {
                continue;
            }
            let (slope, intercept, slope_error) = crate::numeric::line_fit(&pts);
            out.push(Fit {
                x: f.x.clone(),
                y: f.y.clone(),
                kind: if f.loglog { "loglog" } else { "linear" },
                by,
                slope,
                intercept,
                slope_error,
                points: pts.len(),
            });
        }
    }
    out
}

/// Joins shard files (equal headers) into `out`, sorted by point; a point in two
/// files with different values is an error.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<usize> {
    let mut header: Option<(Vec<String>, &PathBuf)> = None;
    let mut all = BTreeMap::new();
    for f in inputs {
        let (h, rows) = read_csv(f)?;
        match &header {
            None => header = Some((h, f)),
            Some((h0, f0)) if *h0 != h => {
                return Err(Error::BadFile {
                    path: f.clone(),
                    message: format!("its columns differ from those of {}", f0.display()),
                });
            }
            _ => {}
        }
        for (p, r) in rows {
            if let Some(old) = all.insert(p, r.clone())
                && old != r
            {
                return Err(Error::BadFile {
                    path: f.clone(),
                    message: format!("point {p} is also in another file, with different values"),
                });
            }
        }
    }
    let Some((h, _)) = header else {
        return Err(Error::InvalidParameter {
            name: "inputs",
            value: "none".into(),
            range: "one or more sweep CSV files".into(),
        });
    };
    write_sorted(out, &h, &all)?;
    Ok(all.len())
}
