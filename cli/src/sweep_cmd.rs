//! The `sweep` and `merge` subcommands.

use super::args::count;
use anyhow::Result;
use epiflex::sweep::{self, Plan, RunOptions};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;

#[derive(clap::Args)]
pub struct SweepArgs {
    /// The sweep's TOML: task, [params], [sweep], [zip], [options] (docs/sweep-format.md).
    config: PathBuf,
    /// The CSV written, one row per point [default: the config's name with .csv, here].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads [default: one per core]. The numbers do not depend on it.
    #[arg(long, value_parser = count::<1>)]
    threads: Option<usize>,
    /// Run the I-th of N deterministic slices of the points (points with index % N = I - 1).
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Go on with an existing --out: skip the points already in it.
    #[arg(long)]
    resume: bool,
}

#[derive(clap::Args)]
pub struct PlotArgs {
    /// A sweep's CSV.
    file: PathBuf,
    /// Column on the x axis (an input, or a numeric output).
    #[arg(long)]
    x: String,
    /// Column on the y axis.
    #[arg(long)]
    y: String,
    /// Column that colours or groups the points: a category (regime, phase, status
    /// of a boundary) or a value with a colour bar.
    #[arg(long)]
    color: Option<String>,
    /// line (by x, one line per --color value), scatter, or phase (a shaded phase
    /// diagram over two inputs).
    #[arg(long, value_enum, default_value = "scatter")]
    kind: KindArg,
    /// Logarithmic x axis.
    #[arg(long)]
    log_x: bool,
    /// Logarithmic y axis.
    #[arg(long)]
    log_y: bool,
    /// Theory boundaries to draw: delta-c (sqrt(2 (1 + 4B)), axes delta and
    /// bm_rigidity), delta-i (the inversion of tau, axes delta and stroma_modulus).
    #[arg(long, value_enum, value_delimiter = ',')]
    theory: Vec<BoundaryArg>,
    /// Title [default: y vs x].
    #[arg(long)]
    title: Option<String>,
    /// The picture: FILE.svg and FILE.png are both written [default: the CSV's name with .png].
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum KindArg {
    Line,
    Scatter,
    Phase,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum BoundaryArg {
    DeltaC,
    DeltaI,
}

#[derive(clap::Args)]
pub struct MergeArgs {
    /// Shard CSVs of one sweep.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The merged CSV, sorted by point.
    #[arg(short, long)]
    out: PathBuf,
}

/// A bar with rate and ETA on a terminal; otherwise a line per 5 %.
struct Progress {
    bar: Option<ProgressBar>,
    last: Mutex<usize>,
}

impl Progress {
    fn new() -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(0);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} points [{elapsed} < {eta}, {per_sec}]",
                )
                .expect("template"),
            );
            bar
        });
        Progress {
            bar,
            last: Mutex::new(0),
        }
    }

    fn tick(&self, done: usize, total: usize) {
        match &self.bar {
            // the run's own count (the shard's points, those done before included)
            Some(b) => {
                b.set_length(total as u64);
                b.set_position(done as u64);
            }
            None => {
                let pct = 100 * done / total.max(1);
                let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
                if pct / 5 > *last / 5 || done == total {
                    *last = pct;
                    eprintln!("sweep: {done}/{total} points ({pct} %)");
                }
            }
        }
    }
}

pub fn sweep(a: SweepArgs) -> Result<()> {
    let c = Plan::from_file(&a.config).map_err(|e| {
        // a panel file (figures/panels/*.toml) is not a sweep: say what runs it
        let panel = std::fs::read_to_string(&a.config).is_ok_and(|t| t.contains("[[series]]"));
        match e {
            epiflex::Error::Config {
                location,
                key,
                message,
            } if panel => epiflex::Error::Config {
                location,
                key,
                message: format!(
                    "{message} (this is a panel file: `epiflex reproduce --figures DIR` runs the \
                     panels of DIR/panels/, their sweeps are DIR/*.toml)"
                ),
            },
            e => e,
        }
    })?;
    let shard = a.shard.as_deref().map(sweep::parse_shard).transpose()?;
    let out = a.out.clone().unwrap_or_else(|| {
        let stem = a.config.file_stem().unwrap_or_default().to_string_lossy();
        match shard {
            Some((i, n)) => PathBuf::from(format!("{stem}.{i}-of-{n}.csv")),
            None => PathBuf::from(format!("{stem}.csv")),
        }
    });
    let o = RunOptions {
        out: out.clone(),
        threads: a.threads,
        shard,
        resume: a.resume,
    };
    let progress = Progress::new();
    let s = sweep::run(&c, &o, &|done, total| progress.tick(done, total))?;
    if let Some(b) = &progress.bar {
        b.finish_and_clear();
    }
    println!(
        "wrote {} ({} points: {} run now, {} already there; {} failed) in {:.2} s",
        out.display(),
        s.points,
        s.ran,
        s.skipped,
        s.failed,
        s.seconds
    );
    for f in &s.fits {
        println!(
            "fit ({}) {} vs {}{}: slope {:.6}{} (intercept {:.6}, {} points)",
            f.kind,
            f.y,
            f.x,
            f.by.as_ref()
                .map(|b| format!(" at {b}"))
                .unwrap_or_default(),
            f.slope,
            f.slope_error
                .map(|e| format!(" +- {e:.2e}"))
                .unwrap_or_default(),
            f.intercept,
            f.points
        );
    }
    Ok(())
}

pub fn merge(a: MergeArgs) -> Result<()> {
    let n = sweep::merge(&a.inputs, &a.out)?;
    println!("wrote {} ({n} points)", a.out.display());
    Ok(())
}

pub fn plot(a: PlotArgs) -> Result<()> {
    use epiflex::sweep::plot::{Boundary, Kind, PlotSpec, chart};
    let (header, rows) = sweep::read_csv(&a.file)?;
    let spec = PlotSpec {
        x: a.x,
        y: a.y,
        color: a.color,
        kind: match a.kind {
            KindArg::Line => Kind::Line,
            KindArg::Scatter => Kind::Scatter,
            KindArg::Phase => Kind::Phase,
        },
        log_x: a.log_x,
        log_y: a.log_y,
        theory: a
            .theory
            .iter()
            .map(|t| match t {
                BoundaryArg::DeltaC => Boundary::DeltaC,
                BoundaryArg::DeltaI => Boundary::DeltaI,
            })
            .collect(),
        title: a.title,
    };
    let ch = chart(&header, &rows, &spec)?;
    let out = a.out.unwrap_or_else(|| a.file.with_extension("png"));
    super::print_written(&epiflex::plot::save(&out, &ch)?);
    Ok(())
}
