//! The `relax` subcommand.

use super::args::{Material, MethodArg, RingFlags, Usage, count, finite};
use super::{out_dir, print_json, progress, to_json};
use anyhow::Result;
use epiflex::files::write_atomic;
use epiflex::io::{read_ring_state, read_state, write_ring_state, write_state};
use epiflex::minimize::{Method, Settings};
use epiflex::render::ring::{RestCircle, RingPicture};
use epiflex::render::{Coloring, TissuePicture};
use epiflex::{Model, Params, commands, plot};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct RelaxArgs {
    #[command(flatten)]
    material: Material,
    #[command(flatten)]
    ring: RingFlags,
    /// N, cells in the periodic box (= cells per wavelength) or in the ring, integer >= 3 [default: 20]
    #[arg(long, allow_negative_numbers = true, conflicts_with = "from_state")]
    n_cells: Option<i64>,
    /// eps, compressive strain from the reference length, -1 < eps < 1 [default: 0]
    #[arg(long, allow_negative_numbers = true, conflicts_with = "from_state")]
    strain: Option<f64>,
    /// Amplitude of the fundamental-mode undulation of the flat start (sqrt(A0)): the
    /// midline moves by A cos(2 pi i / N), the lateral edges turn to stay normal to it.
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true, value_parser = finite, conflicts_with = "from_state")]
    perturb: f64,
    /// Number of wavelengths m of the start's undulation A cos(2 pi m i / N): m > 1
    /// for a long box on a half-space or layer stroma (every mode physical there).
    /// On a ring: the angular mode n of the start's radial displacement (0 <= n <= N/2).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = count::<0>, conflicts_with = "from_state")]
    harmonic: usize,
    /// Amplitude of seeded uniform noise added to every coordinate of the flat start.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = finite, conflicts_with = "from_state")]
    noise: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = count::<0>, conflicts_with = "from_state")]
    seed: usize,
    /// Minimiser: newton (exact Hessian), fire, or gd (the paper's overdamped descent).
    #[arg(long, value_enum, default_value = "newton")]
    method: MethodArg,
    /// Largest per-vertex force of a minimum.
    #[arg(long, default_value = "1e-10", allow_negative_numbers = true)]
    pub(crate) tol: f64,
    /// Largest component of the Newton step -H^-1 g of a minimum, in sqrt(A0): the
    /// distance to the minimum, which a small force does not bound near a threshold.
    #[arg(long, default_value = "1e-6", allow_negative_numbers = true)]
    pub(crate) step_tol: f64,
    /// Iteration budget of each solve [default: newton 200, fire 2e6, gd 2e7; ten
    /// times that for a ring at a fixed --lumen-area].
    #[arg(long, allow_negative_numbers = true, value_parser = count::<1>)]
    max_iter: Option<usize>,
    /// Start from this state file: its N and box length (a ring's: its N, lumen and
    /// environment); material flags given override its material, a ring's flags its ring's.
    #[arg(long)]
    from_state: Option<PathBuf>,
    /// Write the relaxed state (state.json), a summary (summary.json) and a picture
    /// (tissue.svg/png; a ring's ring.svg/png) here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// The start of `relax` from the flags (the minimiser's settings are checked apart).
fn start_options(a: &RelaxArgs) -> commands::RelaxOptions {
    commands::RelaxOptions {
        perturb: a.perturb,
        harmonic: a.harmonic,
        noise: a.noise,
        seed: a.seed as u64,
        ..Default::default()
    }
}

pub fn relax(a: RelaxArgs) -> Result<()> {
    if let Some(dir) = &a.out {
        out_dir("--out", dir)?;
    }
    if a.ring.geometry == super::args::GeometryArg::Ring {
        return relax_ring(a);
    }
    a.ring.resolve(Params::new(20))?; // a ring's flags without --geometry ring
    let (params, start) = match &a.from_state {
        Some(path) => {
            let (p, t) = read_state(path, a.material.reference())?;
            (a.material.resolve(None, None, Some(p))?, t)
        }
        None => {
            let p = a.material.resolve(a.n_cells, a.strain, None)?;
            let t = commands::relax_start(&p, &start_options(&a))?;
            (p, t)
        }
    };
    for (name, v) in [("--tol", a.tol), ("--step-tol", a.step_tol)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(
                Usage::new(format!("{name} = {v} is out of range: a positive number")).into(),
            );
        }
    }
    let method: Method = a.method.into();
    let settings = Settings {
        tol: a.tol,
        step_tol: a.step_tol,
        max_iter: a.max_iter.unwrap_or(method.default_max_iter()),
    };
    let model = Model::new(&params)?;
    let mut obs = progress::Spinner::new(method.as_str());
    let r = epiflex::continuation::relax(&model, &start, method, &settings, &mut obs);

    obs.finish();
    let r = r?;
    let summary = || to_json(&r);
    let (m, shape) = (r.dominant_mode.m, r.dominant_mode);
    let mut written = Vec::new();
    if let Some(dir) = &a.out {
        let state = dir.join("state.json");
        write_state(&state, &params, &r.tissue)?;
        let sum = dir.join("summary.json");
        write_atomic(&sum, serde_json::to_string_pretty(&summary())?.as_bytes())?;
        let title = format!(
            "Gamma = {}, Delta = {}, B = {}, K = {}{}, N = {}, eps = {:.4}",
            params.gamma,
            params.delta,
            params.bm_rigidity,
            params.stroma_modulus,
            params.bulk_words(),
            params.n_cells,
            r.strain
        );
        let pic = TissuePicture {
            tissue: r.tissue.clone(),
            title,
            stroma: params.stroma_modulus > 0.0,
            coloring: Coloring::Phase,
        };
        written.extend([state, sum]);
        written.extend(plot::save(&dir.join("tissue"), &pic)?);
    }
    if a.json {
        print_json(&summary());
    } else {
        println!("method       {}", method.as_str());
        println!("iterations   {}", r.iterations);
        println!("max force    {:.3e}", r.max_force);
        println!(
            "certified    yes: Newton step {:.3e}, lowest eigenvalue {:.3e} (sliding of the buckle: {:.1e}, pinned)",
            r.newton_step, r.min_eigenvalue, r.sliding_stiffness
        );
        if let Some(m) = &r.soft_mode {
            println!("             {}", m.describe());
        }
        if r.continuation.len() > 1 {
            let s: Vec<String> = r.continuation.iter().map(|e| format!("{e:.4}")).collect();
            println!(
                "continuation {} solves at strains {}",
                s.len(),
                s.join(", ")
            );
        }
        if !r.triangular_cells.is_empty() {
            println!("triangular   cells {:?}", r.triangular_cells);
        }
        if !r.collapsed_edges.is_empty() {
            let e: Vec<String> = r.collapsed_edges.iter().map(|e| e.to_string()).collect();
            println!(
                "collapsed    {} (vertices merged, held by the edge's tension)",
                e.join(", ")
            );
        }
        println!("energy       {:.12}  (+- {:.1e})", r.energy, r.energy_error);
        println!("flat energy  {:.12}", r.flat_energy);
        println!(
            "amplitude    {:.6e}  (+- {:.1e})",
            r.amplitude, r.amplitude_error
        );
        match r.tau {
            Some(t) => println!("tau          {t:.6e}  (phase {})", r.phase.as_str()),
            None => println!("tau          -  (flat)"),
        }
        if m != 1 && shape.amplitude > r.amplitude {
            println!(
                "dominant     m = {m}: |Y_{m}| = {:.6e}, tau_{m} = {}  (the m = 1 values above are the model document's)",
                shape.amplitude,
                shape.tau.map_or("-".into(), |t| format!(
                    "{t:.6e} (phase {})",
                    shape.phase.as_str()
                ))
            );
        }
        println!("load mu      {:.6e}", r.load);
        super::print_written(&written);
    }
    Ok(())
}

/// `relax --geometry ring`: from the circle of least energy with the start's
/// mode and noise to a certified minimum.
fn relax_ring(a: RelaxArgs) -> Result<()> {
    let (ring, start) = match &a.from_state {
        Some(path) => {
            let (r, start) = read_ring_state(path)?;
            (
                a.ring
                    .over(r, a.material.resolve(None, None, Some(r.cells))?)?,
                Some(start),
            )
        }
        None => {
            let cells = a.material.resolve(a.n_cells, a.strain, None)?;
            let ring = a
                .ring
                .resolve(cells)?
                .ok_or_else(|| anyhow::anyhow!("--geometry ring resolved to a strip"))?;
            (ring, None)
        }
    };
    let method: Method = a.method.into();
    let options = commands::RelaxOptions {
        method,
        settings: Settings {
            tol: a.tol,
            step_tol: a.step_tol,
            max_iter: a.max_iter.unwrap_or(commands::ring_max_iter(&ring, method)),
        },
        ..start_options(&a)
    };
    let mut obs = progress::Spinner::new(method.as_str());
    let r = match &start {
        Some(s) => commands::relax_ring_from(&ring, s, &options, &mut obs),
        None => commands::relax_ring(&ring, &options, &mut obs),
    };
    obs.finish();
    let r = r?;
    let mut written = Vec::new();
    if let Some(dir) = &a.out {
        let state = dir.join("state.json");
        write_ring_state(&state, &ring, &r.ring)?;
        let sum = dir.join("summary.json");
        write_atomic(&sum, serde_json::to_string_pretty(&to_json(&r))?.as_bytes())?;
        let c = &ring.cells;
        let lumen = match ring.lumen_area {
            Some(a) => format!("A_L = {a}"),
            None => format!("P = {}", ring.lumen_pressure),
        };
        let pic = RingPicture {
            ring: r.ring.clone(),
            title: format!(
                "ring of N = {}, apical {}: Gamma = {}, Delta = {}, B = {}, {lumen}, k = {}, eps = {}",
                c.n_cells,
                ring.apical.name(),
                c.gamma,
                c.delta,
                c.bm_rigidity,
                ring.environment_stiffness,
                c.strain
            ),
            environment: RestCircle::of(&ring, &r.ring)?,
        };
        written.extend([state, sum]);
        written.extend(plot::save(&dir.join("ring"), &pic)?);
    }
    if a.json {
        print_json(&to_json(&r));
        return Ok(());
    }
    let c = &r.certificate;
    println!(
        "geometry     ring of {} cells, apical {}",
        ring.cells.n_cells,
        ring.apical.name()
    );
    println!("method       {}", method.as_str());
    println!("iterations   {}", r.iterations);
    println!("max force    {:.3e}", c.max_force);
    let held = if r.mirror {
        "the three rigid motions pinned, held mirror-symmetric about vertex 0 as the seeded \
         mode is; --noise lets it go"
    } else {
        "the three rigid motions pinned"
    };
    println!(
        "certified    yes: Newton step {:.3e}, lowest eigenvalue {:.3e} ({held})",
        c.newton_step, c.min_eigenvalue
    );
    if let Some(m) = &c.soft_mode {
        println!("             {}", m.describe());
    }
    println!("energy       {:.12}", r.energy);
    println!(
        "radii        basal {:.9}, apical {:.9} (largest deviation from a circle {:.1e})",
        r.radii.basal, r.radii.apical, r.radii.roundness
    );
    match r.lumen_area_residual {
        Some(d) => println!(
            "lumen area   {:.9} held (residual {d:.1e}); its pressure, the multiplier, {:.9e}",
            r.lumen_area, r.lumen_pressure
        ),
        None => println!(
            "lumen area   {:.9} at pressure {}",
            r.lumen_area, r.lumen_pressure
        ),
    }
    println!(
        "cell areas   {:.9} to {:.9}",
        r.cell_area_range[0], r.cell_area_range[1]
    );
    super::print_written(&written);
    Ok(())
}
