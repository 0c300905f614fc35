//! The `branch` subcommand: the post-buckling branch, its table and pictures.

use super::args::{ControlArg, Material, RingFlags, Usage, count};
use super::{out_dir, print_json, print_written};
use anyhow::{Result, bail};
use epiflex::branch::{Branch, BranchPoint, BranchSettings, branch};
use epiflex::files::write_atomic;
use epiflex::plot::svg::Rgb;
use epiflex::plot::{Chart, Mark, PALETTE, Series, Style};
use epiflex::render::{Coloring, Stack, TissuePicture};
use epiflex::{Params, plot};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct BranchArgs {
    #[command(flatten)]
    material: Material,
    /// N, cells in the periodic box (= cells per wavelength), integer >= 4 [default: 20]
    #[arg(long, allow_negative_numbers = true)]
    n_cells: Option<i64>,
    #[command(flatten)]
    ring: RingFlags,
    /// Strain at which the branch ends, eps_c < strain_max < 1.
    #[arg(long, allow_negative_numbers = true, required_unless_present = "to")]
    strain_max: Option<f64>,
    /// A ring's control (with --geometry ring): pressure (the lumen's, lowered)
    /// or strain (the environment's, raised) [default: strain with
    /// --environment-stiffness, else pressure].
    #[arg(long, value_enum)]
    control: Option<ControlArg>,
    /// A ring's end: the control's value past its threshold where the branch
    /// ends (a lower pressure, a higher strain; with --geometry ring).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "strain_max")]
    to: Option<f64>,
    /// A ring's points from the first to --to.
    #[arg(long, default_value_t = 12, allow_negative_numbers = true, value_parser = count::<2>)]
    points: usize,
    /// Distance of the first point from eps_c, as a fraction of strain_max - eps_c (0 < f < 0.5).
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    first_step: f64,
    /// Largest number of points.
    #[arg(long, default_value_t = 400, allow_negative_numbers = true, value_parser = count::<3>)]
    max_points: usize,
    /// Largest per-vertex force of a point.
    #[arg(long, default_value = "1e-10", allow_negative_numbers = true)]
    tol: f64,
    /// Largest component of a point's last Newton step, in sqrt(A0).
    #[arg(long, default_value = "1e-6", allow_negative_numbers = true)]
    step_tol: f64,
    /// Number of shapes in the strip picture (evenly spaced in strain).
    #[arg(long, default_value_t = 4, allow_negative_numbers = true, value_parser = count::<1>)]
    shapes: usize,
    /// Folder for branch.csv, branch.json, amplitude.svg/png, load.svg/png, shapes.svg/png.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

fn title(p: &Params) -> String {
    format!(
        "Gamma = {}, Delta = {}, B = {}, K = {}{}, N = {}",
        p.gamma,
        p.delta,
        p.bm_rigidity,
        p.stroma_modulus,
        p.bulk_words(),
        p.n_cells
    )
}

/// The points of one quantity split by stability: stable filled, unstable (a
/// negative eigenvalue of the pinned Hessian) as open rings.
fn by_stability(
    b: &Branch,
    name: &str,
    color: Rgb,
    value: impl Fn(&BranchPoint) -> f64,
) -> Vec<Series> {
    let pick = |unstable: bool| -> Vec<(f64, f64)> {
        b.points
            .iter()
            .filter(|q| (q.negative_eigenvalues > 0) == unstable)
            .map(|q| (q.strain, value(q)))
            .collect()
    };
    let mut out = vec![Series::new(
        name,
        pick(false),
        Style::Points(Mark::Circle),
        color,
    )];
    let unstable = pick(true);
    if !unstable.is_empty() {
        out.push(Series::new(
            format!("{name}, unstable"),
            unstable,
            Style::Points(Mark::Ring),
            color,
        ));
    }
    out
}

fn amplitude_chart(p: &Params, b: &Branch) -> Chart {
    let mut c = Chart::new(
        format!("Branch amplitudes, {}", title(p)),
        "strain eps",
        "|Y_m| / sqrt(A0)",
    );
    for (m, color) in [(0, PALETTE[0]), (1, PALETTE[2]), (2, PALETTE[3])] {
        c.series
            .extend(by_stability(b, &format!("|Y_{}|", m + 1), color, |q| {
                q.amplitudes[m]
            }));
    }
    // the weakly nonlinear start, |Y| = sqrt(c (eps - eps_c)), on the side of eps_c
    // where it exists (below it when subcritical), over a tenth of the range
    let (ec, slope) = (b.start.eps_c, b.start.amplitude_slope);
    let last = b.points.last().map_or(ec, |q| q.strain);
    let span = 0.1 * (last - ec).abs() * slope.signum();
    let theory: Vec<(f64, f64)> = (0..=40)
        .map(|k| {
            let e = ec + span * k as f64 / 40.0;
            (e, (slope * (e - ec)).max(0.0).sqrt())
        })
        .collect();
    c.series.push(Series::new(
        format!("weakly nonlinear, c = {slope:.4}"),
        theory,
        Style::Dashed,
        PALETTE[1],
    ));
    c
}

fn load_chart(p: &Params, b: &Branch) -> Chart {
    let mut c = Chart::new(
        format!("Branch load, {}", title(p)),
        "strain eps",
        "load mu = -dE/dLx",
    );
    c.series
        .extend(by_stability(b, "buckled branch", PALETTE[0], |q| q.load));
    let flat: Vec<(f64, f64)> = b
        .points
        .iter()
        .map(|q| (q.strain, p.with_strain(q.strain).flat_load()))
        .collect();
    c.series
        .push(Series::new("flat state", flat, Style::Dashed, PALETTE[2]));
    c
}

/// Shapes at evenly spaced strains (the nearest points), cells by thickness.
fn strip(p: &Params, b: &Branch, k: usize) -> Stack {
    let (first, last) = (b.points[0].strain, b.points[b.points.len() - 1].strain);
    let mut picked: Vec<usize> = (0..k)
        .map(|i| {
            let target = if k == 1 {
                last
            } else {
                first + (last - first) * i as f64 / (k - 1) as f64
            };
            (0..b.points.len())
                .min_by(|&x, &y| {
                    (b.points[x].strain - target)
                        .abs()
                        .total_cmp(&(b.points[y].strain - target).abs())
                })
                .expect("points")
        })
        .collect();
    picked.dedup();
    Stack(
        picked
            .into_iter()
            .map(|i| {
                let q = &b.points[i];
                TissuePicture {
                    tissue: q.tissue.clone(),
                    title: format!(
                        "eps = {:.4} ({:.2} x eps_c), |Y_1| = {:.3}{}",
                        q.strain,
                        q.strain / b.start.eps_c,
                        q.amplitudes[0],
                        if q.negative_eigenvalues > 0 {
                            ", unstable"
                        } else {
                            ""
                        }
                    ),
                    stroma: p.stroma_modulus > 0.0,
                    coloring: Coloring::Thickness,
                }
            })
            .collect(),
    )
}

fn write_outputs(dir: &Path, p: &Params, b: &Branch, shapes: usize) -> Result<Vec<PathBuf>> {
    let mut written = super::write_table_and_json(dir, "branch", &b.to_csv(), b)?;
    if !b.points.is_empty() {
        written.extend(plot::save(&dir.join("amplitude"), &amplitude_chart(p, b))?);
        written.extend(plot::save(&dir.join("load"), &load_chart(p, b))?);
        written.extend(plot::save(&dir.join("shapes"), &strip(p, b, shapes))?);
    }
    Ok(written)
}

/// A branch's JSON with the files written, printed.
fn json_with_written(b: &impl serde::Serialize, written: &[PathBuf]) {
    let mut v = super::to_json(b);
    v["written"] = json!(written);
    print_json(&v);
}

pub fn run(a: BranchArgs) -> Result<()> {
    if let Some(dir) = &a.out {
        out_dir("--out", dir)?;
    }
    if a.ring.geometry == super::args::GeometryArg::Ring {
        return ring_branch(a);
    }
    a.ring.resolve(Params::new(20))?; // a ring's flags without --geometry ring
    let strain_max = match (a.strain_max, a.to, a.control) {
        (Some(e), None, None) => e,
        _ => bail!(Usage::new(
            "--to and --control are a ring's flags: add --geometry ring (a strip's branch ends at --strain-max)"
        )),
    };
    for (name, v) in [("--tol", a.tol), ("--step-tol", a.step_tol)] {
        if !(v.is_finite() && v > 0.0) {
            bail!(Usage::new(format!(
                "{name} = {v} is out of range: a positive number"
            )));
        }
    }
    let p = a.material.resolve(a.n_cells, None, None)?;
    let s = BranchSettings {
        first_step: a.first_step,
        max_points: a.max_points,
        tol: a.tol,
        step_tol: a.step_tol,
        ..BranchSettings::new(strain_max)
    };
    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = ProgressBar::new(1000);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {msg} [{elapsed} < {eta}]").expect("template"),
        );
        bar
    });
    let mut start = None;
    let b = branch(&p, &s, &mut |q| {
        let e0 = *start.get_or_insert(q.strain);
        if let Some(bar) = &bar {
            let f = ((q.strain - e0) / (strain_max - e0)).clamp(0.0, 1.0);
            bar.set_position((1000.0 * f) as u64);
            bar.set_message(format!("eps {:.5} |Y_1| {:.4}", q.strain, q.amplitudes[0]));
        }
    });
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let b = b?;
    let written = match &a.out {
        Some(dir) => write_outputs(dir, &p, &b, a.shapes)?,
        None => Vec::new(),
    };
    if a.json {
        json_with_written(&b, &written);
    } else {
        println!(
            "threshold    eps_c = {:.9e}; d|Y|^2/d eps = {:.6e} ({})",
            b.start.eps_c,
            b.start.amplitude_slope,
            b.start.bifurcation.as_str()
        );
        println!(
            "{:>13} {:>13} {:>11} {:>11} {:>11} {:>10} {:>4} {:>4}  corrector",
            "strain", "load", "|Y_1|", "|Y_2|", "|Y_3|", "tau", "neg", "tri"
        );
        for q in &b.points {
            println!(
                "{:>13.6e} {:>13.6e} {:>11.5e} {:>11.5e} {:>11.5e} {:>10} {:>4} {:>4}  {}",
                q.strain,
                q.load,
                q.amplitudes[0],
                q.amplitudes[1],
                q.amplitudes[2],
                q.tau.map_or("-".into(), |t| format!("{t:.3e}")),
                q.negative_eigenvalues,
                q.triangular_cells,
                q.corrector
            );
            for e in &q.events {
                println!("  event: {e}");
            }
        }
        println!("stop         {}", b.stop);
        print_written(&written);
    }
    if !b.complete {
        bail!(
            "the branch stopped before strain_max = {}: {}",
            strain_max,
            b.stop
        );
    }
    Ok(())
}

/// `branch --geometry ring`: certified relaxations from the circle's threshold
/// to --to, a table, and with --out the branch's JSON and its shapes.
fn ring_branch(a: BranchArgs) -> Result<()> {
    use epiflex::branch::ring::{RingBranchSettings, ring_branch};
    use epiflex::render::ring::{RestCircle, RingGrid, RingPicture};
    let Some(end) = a.to else {
        bail!(Usage::new(
            "a ring's branch ends at --to (the control's value past its threshold), not --strain-max"
        ));
    };
    let cells = a.material.resolve(a.n_cells, None, None)?;
    let ring = a
        .ring
        .resolve(cells)?
        .ok_or_else(|| anyhow::anyhow!("--geometry ring resolved to a strip"))?;
    let control = ControlArg::resolve(a.control, &ring);
    for (name, v) in [("--tol", a.tol), ("--step-tol", a.step_tol)] {
        if !(v.is_finite() && v > 0.0) {
            bail!(Usage::new(format!(
                "{name} = {v} is out of range: a positive number"
            )));
        }
    }
    let s = RingBranchSettings {
        end,
        points: a.points,
        first_step: a.first_step,
        settings: epiflex::minimize::Settings {
            tol: a.tol,
            step_tol: a.step_tol,
            max_iter: epiflex::commands::ring_branch_max_iter(
                &ring,
                control,
                epiflex::minimize::Method::Newton,
            ),
        },
    };
    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = ProgressBar::new(a.points as u64);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} [{elapsed} < {eta}]")
                .expect("template"),
        );
        bar
    });
    let b = ring_branch(&ring, control, &s, &mut |k| {
        if let Some(bar) = &bar {
            bar.set_position(k as u64);
        }
    });
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let b = b?;
    let mut written = Vec::new();
    if let Some(dir) = &a.out {
        let path = dir.join("branch.json");
        write_atomic(
            &path,
            serde_json::to_string_pretty(&super::to_json(&b))?.as_bytes(),
        )?;
        written.push(path);
        // the shapes at a.shapes points evenly spaced along the branch
        let k = a.shapes.min(b.points.len()).max(1);
        let pictures = (0..k)
            .map(|j| {
                let i = if k == 1 {
                    b.points.len() - 1
                } else {
                    j * (b.points.len() - 1) / (k - 1)
                };
                let q = &b.points[i];
                Ok(RingPicture {
                    ring: q.ring.clone(),
                    title: format!(
                        "{} = {:.5e}: |Y_{}| = {:.4}, mode {}",
                        control.symbol(),
                        q.control,
                        b.mode,
                        q.amplitude,
                        q.mode
                    ),
                    // the rest radius moves with the strain: the point's own
                    environment: RestCircle::of(&control.set(&ring, q.control), &q.ring)?,
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        written.extend(plot::save(&dir.join("shapes"), &RingGrid(pictures))?);
    }
    if a.json {
        json_with_written(&b, &written);
    } else {
        println!(
            "threshold    {} = {:.9e}, mode n = {}; d|Y_n|^2/d|c - c_c| = {} (first points), {} (weakly nonlinear)",
            control.critical_name(),
            b.critical,
            b.mode,
            b.amplitude_slope.map_or("-".into(), |c| format!("{c:.6e}")),
            b.weakly_nonlinear_slope
                .map_or("-".into(), |c| format!("{c:.6e}"))
        );
        let held = control == epiflex::stability::ring::RingControl::LumenArea;
        println!(
            "{:>13} {:>16} {:>11} {:>5} {:>10} {:>10} {:>11}{}",
            "control",
            "energy",
            "|Y_n|",
            "mode",
            "tau",
            "roundness",
            "lowest eig",
            // a fixed area's multiplier: the lumen's pressure
            if held { "   pressure P" } else { "" }
        );
        for q in &b.points {
            println!(
                "{:>13.6e} {:>16.9} {:>11.5e} {:>5} {:>10} {:>10.3e} {:>11.3e}{}",
                q.control,
                q.energy,
                q.amplitude,
                q.mode,
                q.tau.map_or("-".into(), |t| format!("{t:.3e}")),
                q.roundness,
                q.min_eigenvalue,
                if held {
                    format!(" {:>13.6e}", q.lumen_pressure)
                } else {
                    String::new()
                }
            );
            for e in &q.events {
                println!("  event: {e}");
            }
        }
        print_written(&written);
    }
    if let Some(why) = &b.stopped {
        bail!("the branch stopped before --to = {end}: {why}");
    }
    Ok(())
}
