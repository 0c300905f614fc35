//! The `reproduce` subcommand: every figure panel and Table 1, with a report.

use super::args::{Usage, count};
use super::out_dir;
use anyhow::Result;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

#[derive(clap::Args)]
pub struct ReproduceArgs {
    /// Output folder for the CSVs, plots (SVG, PNG), report.md and report.html.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Only these panels, comma-separated: the paper's
    /// 1d,2a,2b,2c,2d,2e,2f,3b,3c,4a,4b,4c,4d,4e,4f,table1 and those beyond it
    /// branch_amplitude,branch_load,bifurcation,ring_pressure,ring_mode,ring_strip,ring_branch,long_load,long_amplitude,long_bed,crossover_h,crossover_kl,crossover_tau;
    /// the report keeps the other panels already in --out.
    #[arg(long, value_delimiter = ',')]
    only: Option<Vec<String>>,
    /// Coarser grids, same panels (about half the time of the full run, which takes about ten seconds).
    #[arg(long)]
    quick: bool,
    /// Worker threads, >= 1 [default: all cores]; the output is the same for any count.
    #[arg(long, allow_negative_numbers = true, value_parser = count::<1>)]
    threads: Option<usize>,
    /// Keep the panels an earlier (interrupted) run of this version and mode finished in --out.
    #[arg(long)]
    resume: bool,
    /// Read the panels' configs from this folder, laid out as the repository's figures/
    /// (the sweeps, and panels/*.toml), instead of the built-in copies: a changed panel.
    #[arg(long)]
    figures: Option<PathBuf>,
}

/// The panels asked for: known ids, each once, in the order given.
fn selected(only: &Option<Vec<String>>) -> Result<Vec<String>> {
    use epiflex::figures::PANELS;
    let Some(list) = only else {
        return Ok(PANELS.iter().map(|s| s.to_string()).collect());
    };
    let mut ids: Vec<String> = Vec::new();
    for raw in list {
        let id = raw.trim().to_lowercase();
        if id.is_empty() {
            continue;
        }
        if !PANELS.contains(&id.as_str()) {
            return Err(Usage::new(format!(
                "--only: unknown panel '{id}' (allowed: {})",
                PANELS.join(",")
            ))
            .into());
        }
        if !ids.contains(&id) {
            ids.push(id);
        }
    }
    if ids.is_empty() {
        return Err(Usage::new(format!(
            "--only names no panel (allowed: {})",
            PANELS.join(",")
        ))
        .into());
    }
    Ok(ids)
}

pub fn reproduce(a: ReproduceArgs) -> Result<()> {
    use epiflex::figures::{self, Options, Source};
    out_dir("--out", &a.out)?;
    let ids = selected(&a.only)?;
    let source = match &a.figures {
        Some(dir) => Source::folder(dir)?,
        None => Source::BuiltIn,
    };
    let threads = a.threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let start = Instant::now();
    // a bar on a terminal; one line per finished panel otherwise (logs, CI)
    let tty = std::io::stderr().is_terminal();
    let bar = indicatif::ProgressBar::new(ids.len() as u64);
    if tty {
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {pos}/{len} panels [{elapsed}] {msg}",
            )
            .expect("template"),
        );
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let done = Mutex::new(0usize);
    let total = ids.len();
    let id_refs: Vec<&str> = ids.iter().map(|s| s.as_str()).collect();
    let run = pool.install(|| {
        figures::reproduce(
            &a.out,
            &id_refs,
            &Options {
                quick: a.quick,
                resume: a.resume,
                source,
            },
            &|id, ok| {
                let state = if ok { "done" } else { "failed" };
                bar.inc(1);
                bar.set_message(format!("{state} {id}"));
                if !tty {
                    let mut d = done.lock().unwrap_or_else(|e| e.into_inner());
                    *d += 1;
                    eprintln!(
                        "[{}/{total}] panel {id} {state} ({:.1} s)",
                        *d,
                        start.elapsed().as_secs_f64()
                    );
                }
            },
        )
    });
    bar.finish_and_clear();
    let run = run?;
    let checks = || {
        run.report
            .iter()
            .flat_map(|r| r.checks.iter().map(move |c| (r, c)))
    };
    let total_checks = checks().count();
    let passed = checks().filter(|(_, c)| c.passed()).count();
    println!(
        "wrote {} panel{} into {} in {:.1} s; the report covers {} panels: {passed} of {total_checks} comparisons within tolerance",
        run.ran.len(),
        if run.ran.len() == 1 { "" } else { "s" },
        a.out.display(),
        start.elapsed().as_secs_f64(),
        run.report.len(),
    );
    let report = a.out.join("report.html");
    for (r, c) in checks().filter(|(_, c)| !c.passed()) {
        if c.known_disagreement.is_some() {
            println!(
                "  known disagreement with the paper, explained in {}#note-{}: {}: {}",
                report.display(),
                r.id,
                r.id,
                c.what
            );
        } else if c.theory_fails() {
            println!(
                "  a closed form fails here (documented in {}#{}): {}: {}",
                report.display(),
                r.id,
                r.id,
                c.what
            );
        } else {
            println!("  EXCEEDS TOLERANCE: {}: {}", r.id, c.what);
        }
    }
    println!("report: {}", report.display());
    Ok(())
}
