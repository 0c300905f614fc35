//! The command-line interface: parses arguments, calls the library, formats output.
//! Raw flags become a validated [`Params`] in one place ([`args::ParamArgs::resolve`]).

mod args;
mod progress;
mod stability_cmd;

use anyhow::{Context, Result};
use args::{ParamArgs, Usage};
use clap::{Parser, Subcommand};
use epiflex::io::{read_state, write_atomic, write_state};
use epiflex::minimize::{Method, Settings};
use epiflex::relax::relax;
use epiflex::{Model, StrainReference, Tissue, render};
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

/// Mechanics of epithelial cross-sections: a vertex model of cells on a basement
/// membrane and a stroma, under compression.
///
/// Lengths are in units of sqrt(A0), energies in Gamma_l sqrt(A0) (MODEL.md).
#[derive(Parser)]
#[command(name = "epiflex", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Energy, per-term breakdown and gradient of a state file.
    Energy(EnergyArgs),
    /// Relax a tissue to its energy minimum at fixed strain.
    Relax(Box<RelaxArgs>),
    /// Critical strain, load, wavenumber and thickness modulation of one box (exact Bloch analysis).
    Threshold(Box<stability_cmd::ThresholdArgs>),
    /// Optimal wavelength: eps_c(N) over a range of N, its minimum and the regime.
    Optimum(Box<stability_cmd::OptimumArgs>),
    /// Draw the critical mode shape of one box (SVG and PNG).
    Mode(Box<stability_cmd::ModeArgs>),
    /// The continuum theory: every closed form with its regime, or mu(q) as CSV.
    Theory(Box<stability_cmd::TheoryArgs>),
    /// Reproduce every figure panel and Table 1 of the paper, with a report (the main job).
    Reproduce(ReproduceArgs),
}

#[derive(clap::Args)]
struct ReproduceArgs {
    /// Output folder for the CSVs, plots (SVG, PNG), report.md and report.html.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Only these panels, comma-separated (1d,2a,2b,2c,2d,2e,2f,3b,3c,4a,4b,4c,4d,4e,4f,table1).
    #[arg(long, value_delimiter = ',')]
    only: Option<Vec<String>>,
    /// Coarser grids, same panels (seconds instead of tens of seconds).
    #[arg(long)]
    quick: bool,
    /// Worker threads [default: all cores]; the output is the same for any count.
    #[arg(long)]
    threads: Option<usize>,
    /// Keep the panels an earlier (interrupted) run of this version and mode finished in --out.
    #[arg(long)]
    resume: bool,
}

#[derive(clap::Args)]
struct EnergyArgs {
    /// State file (JSON: params, box_length, basal, apical).
    #[arg(long)]
    state: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Length the strain is measured from: stress-free L* = N w* (MODEL.md) or the paper's N w0.
    #[arg(long, value_enum, default_value = "stress-free")]
    strain_reference: args::Reference,
}

#[derive(clap::Args)]
struct RelaxArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Amplitude of the fundamental-mode undulation added to the flat start (sqrt(A0)).
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    perturb: f64,
    /// Amplitude of seeded uniform noise added to every coordinate of the start.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    noise: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Minimiser: newton (exact Hessian), fire, or gd (the paper's overdamped descent).
    #[arg(long, value_enum, default_value = "newton")]
    method: args::MethodArg,
    /// Stop when the largest per-vertex force is below this.
    #[arg(long, default_value_t = 1e-10, allow_negative_numbers = true)]
    tol: f64,
    /// Iteration budget [default: newton 500, fire 2e6, gd 2e7].
    #[arg(long)]
    max_iter: Option<usize>,
    /// Start from this state file (its params and box length; parameter flags override the material).
    #[arg(long)]
    from_state: Option<PathBuf>,
    /// Write the relaxed state (state.json), a summary (summary.json) and a picture (tissue.svg/png) here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Runs the CLI; exit code 0 on success, 2 on bad input, 1 on a failed computation.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Energy(a) => energy(a),
        Command::Relax(a) => relax_cmd(*a),
        Command::Threshold(a) => stability_cmd::threshold(*a),
        Command::Optimum(a) => stability_cmd::optimum(*a),
        Command::Mode(a) => stability_cmd::mode(*a),
        Command::Theory(a) => stability_cmd::theory(*a),
        Command::Reproduce(a) => reproduce(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            let bad_input = e.downcast_ref::<Usage>().is_some()
                || e.downcast_ref::<epiflex::Error>()
                    .is_some_and(|x| x.is_bad_input());
            ExitCode::from(if bad_input { 2 } else { 1 })
        }
    }
}

pub(crate) fn print_json(v: &serde_json::Value) {
    println!("{}", serde_json::to_string_pretty(v).expect("json"));
}

fn energy(a: EnergyArgs) -> Result<()> {
    let (p, t) = read_state(&a.state, a.strain_reference.into())?;
    let model = Model::new(&p)?;
    let mut g = vec![0.0; t.dofs.len()];
    let e = model.energy_gradient(&t.dofs, t.box_length, &mut g);
    let terms = model.terms(&t);
    let basal: Vec<[f64; 2]> = g.chunks_exact(4).map(|c| [c[0], c[1]]).collect();
    let apical: Vec<[f64; 2]> = g.chunks_exact(4).map(|c| [c[2], c[3]]).collect();
    let load = model.load(&t);
    let mf = epiflex::energy::max_force(&g);
    if a.json {
        print_json(&json!({
            "energy": e,
            "terms": terms,
            "gradient": {"basal": basal, "apical": apical},
            "max_force": mf,
            "load": load,
            "strain": p.strain,
        }));
    } else {
        println!("energy      {e:.12}");
        for (name, v) in [
            ("area", terms.area),
            ("apical", terms.apical),
            ("basal", terms.basal),
            ("lateral", terms.lateral),
            ("bending", terms.bending),
            ("stroma", terms.stroma),
        ] {
            println!("  {name:<9} {v:.12}");
        }
        println!("max force   {mf:.3e}");
        println!("load mu     {load:.6e}   (-dE/dLx)");
        println!("strain      {:.6e}", p.strain);
    }
    Ok(())
}

fn relax_cmd(a: RelaxArgs) -> Result<()> {
    let (params, start) = match &a.from_state {
        Some(path) => {
            if a.params.strain.is_some() || a.params.n_cells.is_some() {
                return Err(Usage::new(
                    "--strain and --n-cells cannot be combined with --from-state (the file fixes the box and N)",
                )
                .into());
            }
            let (p, t) = read_state(path, a.params.reference())?;
            let p = a.params.resolve(Some(p))?;
            (p, t)
        }
        None => {
            let p = a.params.resolve(None)?;
            let t = Tissue::flat(&p)?
                .with_mode(a.perturb)
                .with_noise(a.noise, a.seed);
            (p, t)
        }
    };
    for (name, v) in [("--perturb", a.perturb), ("--noise", a.noise)] {
        if !v.is_finite() {
            return Err(Usage::new(format!("{name} = {v} must be a finite number")).into());
        }
    }
    if !(a.tol.is_finite() && a.tol > 0.0) {
        return Err(Usage::new(format!("--tol = {} must be a positive number", a.tol)).into());
    }
    let method: Method = a.method.into();
    let settings = Settings {
        tol: a.tol,
        max_iter: a.max_iter.unwrap_or(method.default_max_iter()),
    };
    let model = Model::new(&params)?;
    let mut obs = progress::Spinner::new(method.as_str());
    let r = relax(&model, &start, method, &settings, &mut obs);
    obs.finish();
    let r = r?;
    let summary = json!({
        "energy": r.energy,
        "flat_energy": r.flat_energy,
        "amplitude": r.amplitude,
        "tau": r.tau,
        "phase": r.phase,
        "max_force": r.max_force,
        "iterations": r.iterations,
        "converged": r.converged,
        "method": r.method,
        "load": r.load,
        "strain": r.strain,
        "params": params,
    });
    if let Some(dir) = &a.out {
        write_state(&dir.join("state.json"), &params, &r.tissue)?;
        write_atomic(
            &dir.join("summary.json"),
            serde_json::to_string_pretty(&summary)?.as_bytes(),
        )?;
        let title = format!(
            "Gamma = {}, Delta = {}, B = {}, K = {}, N = {}, eps = {:.4}",
            params.gamma,
            params.delta,
            params.bm_rigidity,
            params.stroma_modulus,
            params.n_cells,
            r.strain
        );
        render::save_tissue(&dir.join("tissue"), &r.tissue, &title)
            .with_context(|| format!("drawing into {}", dir.display()))?;
    }
    if a.json {
        print_json(&summary);
    } else {
        println!("method       {}", method.as_str());
        println!("iterations   {}", r.iterations);
        println!("max force    {:.3e}", r.max_force);
        println!("energy       {:.12}", r.energy);
        println!("flat energy  {:.12}", r.flat_energy);
        println!("amplitude    {:.6e}", r.amplitude);
        match r.tau {
            Some(t) => println!("tau          {t:.6e}  (phase {})", r.phase.as_str()),
            None => println!("tau          -  (flat)"),
        }
        println!("load mu      {:.6e}", r.load);
        if let Some(dir) = &a.out {
            println!(
                "wrote        {}/{{state.json,summary.json,tissue.svg,tissue.png}}",
                dir.display()
            );
        }
    }
    Ok(())
}

fn reproduce(a: ReproduceArgs) -> Result<()> {
    use epiflex::figures::{self, Options, PANELS};
    let ids: Vec<String> = match &a.only {
        Some(v) => v
            .iter()
            .map(|s| s.trim().to_lowercase())
            .filter(|s| !s.is_empty())
            .collect(),
        None => PANELS.iter().map(|s| s.to_string()).collect(),
    };
    for id in &ids {
        if !PANELS.contains(&id.as_str()) {
            return Err(Usage::new(format!(
                "--only: unknown panel '{id}' (allowed: {})",
                PANELS.join(",")
            ))
            .into());
        }
    }
    let threads = match a.threads {
        Some(0) => return Err(Usage::new("--threads = 0: need at least 1").into()),
        Some(t) => t,
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let bar = indicatif::ProgressBar::new(ids.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} panels [{elapsed}] {msg}")
            .expect("template"),
    );
    let id_refs: Vec<&str> = ids.iter().map(|s| s.as_str()).collect();
    let start = std::time::Instant::now();
    let records = pool.install(|| {
        figures::reproduce(
            &a.out,
            &id_refs,
            Options {
                quick: a.quick,
                resume: a.resume,
            },
            &|id| {
                bar.inc(1);
                bar.set_message(format!("done {id}"));
            },
        )
    });
    bar.finish_and_clear();
    let records = records?;
    let total: usize = records.iter().map(|r| r.checks.len()).sum();
    let bad: Vec<String> = records
        .iter()
        .flat_map(|r| {
            r.checks
                .iter()
                .filter(|c| !c.passed())
                .map(move |c| format!("{}: {}", r.id, c.what))
        })
        .collect();
    println!(
        "wrote {} panels into {} in {:.1} s; {} of {total} comparisons within tolerance",
        records.len(),
        a.out.display(),
        start.elapsed().as_secs_f64(),
        total - bad.len()
    );
    for b in &bad {
        println!("  exceeds tolerance: {b}");
    }
    println!("report: {}", a.out.join("report.html").display());
    Ok(())
}

impl From<args::Reference> for StrainReference {
    fn from(r: args::Reference) -> Self {
        match r {
            args::Reference::StressFree => StrainReference::StressFree,
            args::Reference::Paper => StrainReference::Paper,
        }
    }
}
