//! The `threshold`, `optimum` and `mode` subcommands.

use super::args::{ControlArg, Material, RingFlags, Usage, count, finite};
use super::{out_dir, print_json, print_written, to_json};
use anyhow::Result;
use epiflex::commands;
use epiflex::files::write_atomic;
use epiflex::io::write_state;
use epiflex::plot;
use epiflex::render::{Coloring, TissuePicture, phase_label};
use epiflex::stability::{self, Threshold};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ThresholdArgs {
    #[command(flatten)]
    material: Material,
    #[command(flatten)]
    ring: RingFlags,
    /// N, cells in the periodic box or in the ring, integer >= 3 [default: 20]
    #[arg(long, allow_negative_numbers = true)]
    n_cells: Option<i64>,
    /// Fourier mode m, 1 <= m < N (wavelength N/m cells).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = count::<1>, conflicts_with = "all_modes")]
    mode: usize,
    /// Report the first mode to go unstable over all m = 1..N/2.
    #[arg(long)]
    all_modes: bool,
    /// bloch (exact linear stability) or relax (the paper's protocol: nonlinear relaxations).
    #[arg(long, value_enum, default_value = "bloch")]
    method: ThresholdMethod,
    /// Only the threshold (eps_c, mu_c, q, tau): not the first unstable mode
    /// over all m nor the weakly nonlinear coefficient, a tenth of the time.
    #[arg(long, conflicts_with = "all_modes")]
    threshold_only: bool,
    /// A ring's control: pressure (the lumen's, lowered) or strain (the
    /// environment's, raised) [default: strain with --environment-stiffness, else pressure].
    #[arg(long, value_enum)]
    control: Option<ControlArg>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ThresholdMethod {
    Bloch,
    Relax,
}

#[derive(clap::Args)]
pub struct OptimumArgs {
    #[command(flatten)]
    material: Material,
    /// Smallest N of the scan, >= 3 [default: from the theory's wavelength, or 3].
    #[arg(long, allow_negative_numbers = true, value_parser = count::<3>)]
    n_min: Option<usize>,
    /// Largest N of the scan, >= n_min + 2 [default: from the theory's wavelength, or 120].
    #[arg(long, allow_negative_numbers = true, value_parser = count::<5>)]
    n_max: Option<usize>,
    /// Also find the optimal wavelength the second way: the first unstable mode m of
    /// one box of this many cells (wavelength N/m cells; physical with a half-space or
    /// layer stroma, or K = 0).
    #[arg(long, allow_negative_numbers = true, value_parser = count::<3>)]
    box_cells: Option<usize>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
pub struct ModeArgs {
    #[command(flatten)]
    material: Material,
    /// N, cells in the periodic box, integer >= 3 [default: 20]
    #[arg(long, allow_negative_numbers = true)]
    n_cells: Option<i64>,
    /// Fourier mode m, 1 <= m < N.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = count::<1>)]
    mode: usize,
    /// Largest vertex displacement of the drawn mode, in units of the tissue length L
    /// (refused where it would invert a cell).
    #[arg(long, default_value_t = 0.04, allow_negative_numbers = true, value_parser = finite)]
    amplitude: f64,
    /// Folder for mode.svg, mode.png, mode.json and state.json.
    #[arg(long)]
    out: PathBuf,
}

fn print_threshold(t: &Threshold) {
    println!(
        "mode m        {} of N = {} ({})",
        t.mode, t.n_cells, t.method
    );
    println!("eps_c         {:.9e}", t.eps_c);
    println!(
        "mu_c          {:.9e}   (2 h^2 eps_c = {:.9e})",
        t.mu_c, t.mu_c_from_strain
    );
    println!("q             {:.6}", t.q);
    match t.tau {
        Some(v) => println!("tau           {v:.6e}   (phase {})", t.phase.as_str()),
        None => println!("tau           -"),
    }
}

pub fn threshold(a: ThresholdArgs) -> Result<()> {
    let p = a.material.resolve(a.n_cells, None, None)?;
    if let Some(ring) = a.ring.resolve(p)? {
        return ring_threshold(&a, &ring);
    }
    if a.control.is_some() {
        return Err(Usage::new("--control is a ring's flag: add --geometry ring").into());
    }
    let o = commands::ThresholdOptions {
        mode: a.mode,
        all_modes: a.all_modes,
        by_relaxation: matches!(a.method, ThresholdMethod::Relax),
        threshold_only: a.threshold_only,
    };
    let r = commands::threshold(&p, &o).map_err(|e| match e {
        epiflex::Error::InvalidParameter { name: "mode", .. } if o.by_relaxation => {
            Usage::new("--method relax finds the fundamental mode only (m = 1)").into()
        }
        epiflex::Error::InvalidParameter {
            name: "threshold_only",
            ..
        } => Usage::new("--threshold-only is the Bloch root of one mode: not with --method relax")
            .into(),
        e => anyhow::Error::from(e),
    })?;
    if a.json {
        print_json(&to_json(&r));
    } else {
        print_threshold(&r.threshold);
        if let (Some(c), Some(b)) = (r.amplitude_slope, r.bifurcation) {
            println!("d|Y|^2/d eps  {c:.6e}   ({} bifurcation)", b.as_str());
        }
        if let Some(f) = &r.first_unstable_mode {
            println!(
                "first unstable mode over all m: m = {} at eps_c = {:.9e}",
                f.mode, f.eps_c
            );
        }
    }
    Ok(())
}

pub fn optimum(a: OptimumArgs) -> Result<()> {
    let p = a.material.resolve(None, None, None)?;
    let o = commands::OptimumOptions {
        n_min: a.n_min,
        n_max: a.n_max,
        box_cells: a.box_cells,
    };
    let r = commands::optimum(&p, &o)?;
    let (o, long) = (&r.optimum, &r.long_box);
    if a.json {
        print_json(&to_json(&r));
    } else {
        if let Some(l) = &long {
            println!(
                "long box       {} cells: first unstable mode m = {} (wavelength {:.2} cells) at eps_c = {:.9e}",
                l.box_cells, l.mode, l.wavelength_cells, l.eps_c
            );
        }
        println!("regime         {:?}", o.regime);
        println!(
            "N_opt          {}{}   (range {}..{}, {} N evaluated by {})",
            o.n_opt,
            if o.n_opt_at_range_end {
                " (the range's end, not an optimum)"
            } else {
                ""
            },
            o.range.0,
            o.range.1,
            o.scan.len(),
            match o.search {
                stability::Search::Bracket => "bracketing",
                stability::Search::Scan => "a full scan",
            }
        );
        println!("q0             {:.6}", o.q0);
        match o.q0_continuous {
            Some(q) => println!("q0 (fit)       {q:.6}"),
            None => println!(
                "q0 (fit)       -  (minimum at the end of the range: the box length sets q)"
            ),
        }
        println!("eps_c          {:.9e}", o.eps_c);
        match o.tau {
            Some(t) => println!("tau            {t:.6e}   (phase {})", o.phase.as_str()),
            None => println!("tau            -"),
        }
    }
    Ok(())
}

pub fn mode(a: ModeArgs) -> Result<()> {
    out_dir("--out", &a.out)?;
    if a.amplitude <= 0.0 {
        return Err(Usage::new(format!(
            "--amplitude = {} must be a positive number",
            a.amplitude
        ))
        .into());
    }
    let p = a.material.resolve(a.n_cells, None, None)?;
    let t = stability::threshold(&p, a.mode, None)?;
    let l = p.theory_length();
    let max = stability::max_mode_amplitude(&p, &t, a.amplitude * l)?;
    if max < a.amplitude * l {
        return Err(Usage::new(format!(
            "--amplitude = {} inverts a cell of the drawn mode: the largest admissible amplitude is {:.4} (in units of L)",
            a.amplitude,
            max / l
        ))
        .into());
    }
    let shape = stability::mode_state(&p, &t, a.amplitude * l)?;
    let state = a.out.join("state.json");
    write_state(&state, &p.with_strain(t.eps_c), &shape)?;
    let json_path = a.out.join("mode.json");
    write_atomic(
        &json_path,
        serde_json::to_string_pretty(&to_json(&t))?.as_bytes(),
    )?;
    let title = format!(
        "critical mode m = {} of N = {}: eps_c = {:.3e}, tau = {} ({})",
        t.mode,
        t.n_cells,
        t.eps_c,
        t.tau.map(|v| format!("{v:.2e}")).unwrap_or("-".into()),
        phase_label(t.phase)
    );
    let pic = TissuePicture {
        tissue: shape,
        title,
        stroma: p.stroma_modulus > 0.0,
        coloring: Coloring::Thickness,
    };
    let mut files = vec![state, json_path];
    files.extend(plot::save(&a.out.join("mode"), &pic)?);
    print_written(&files);
    Ok(())
}

/// `threshold --geometry ring`: the deflation threshold over every angular mode.
fn ring_threshold(a: &ThresholdArgs, ring: &epiflex::params::RingParams) -> Result<()> {
    if a.mode != 1 || a.all_modes || matches!(a.method, ThresholdMethod::Relax) {
        return Err(Usage::new(
            "a ring's threshold is over every angular mode n, by the Bloch blocks: no --mode, --all-modes or --method relax",
        )
        .into());
    }
    use epiflex::stability::ring::ring_threshold;
    let control = ControlArg::resolve(a.control, ring);
    let t = ring_threshold(ring, control)?;
    if a.json {
        print_json(&to_json(&t));
    } else {
        println!(
            "ring         {} cells, apical {}, from lumen pressure {}, strain {}",
            ring.cells.n_cells,
            ring.apical.name(),
            ring.lumen_pressure,
            ring.cells.strain
        );
        if let Some(p) = t.pressure_c {
            println!("pressure_c   {p:.9e}");
        }
        if let Some(e) = t.eps_c {
            println!("eps_c        {e:.9e}");
        }
        if let Some(a) = t.lumen_area_c {
            println!("lumen_area_c {a:.9e}  (the same threshold at a fixed lumen area)");
        }
        println!("mode         n = {}", t.mode);
        match t.tau {
            Some(tau) => println!("tau          {tau:.6e}  (phase {})", t.phase.as_str()),
            None => println!("tau          -"),
        }
        println!(
            "radii        basal {:.9}, apical {:.9} at the threshold",
            t.radii.basal, t.radii.apical
        );
        if let (Some(c), Some(b)) = (t.amplitude_slope, t.bifurcation) {
            println!(
                "d|Y_n|^2/d|c - c_c|  {c:.6e}   ({} bifurcation)",
                b.as_str()
            );
        }
    }
    Ok(())
}
