//! The `threshold`, `optimum`, `mode` and `theory` subcommands.

use super::args::{ParamArgs, Usage};
use super::print_json;
use anyhow::Result;
use epiflex::io::{write_atomic, write_state};
use epiflex::render::{self, TissueFigure};
use epiflex::stability::{self, Threshold};
use epiflex::theory::{MuForm, Theory};
use epiflex::{Params, Phase};
use plotters::style::RGBColor;
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ThresholdArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Fourier mode m (wavelength N/m cells).
    #[arg(long, default_value_t = 1, conflicts_with = "all_modes")]
    mode: usize,
    /// Report the first mode to go unstable over all m = 1..N/2.
    #[arg(long)]
    all_modes: bool,
    /// bloch (exact linear stability) or relax (the paper's protocol: nonlinear relaxations).
    #[arg(long, value_enum, default_value = "bloch")]
    method: ThresholdMethod,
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
    params: ParamArgs,
    /// Smallest N of the scan [default: from the theory's wavelength, or 3].
    #[arg(long)]
    n_min: Option<usize>,
    /// Largest N of the scan [default: from the theory's wavelength, or 120].
    #[arg(long)]
    n_max: Option<usize>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
pub struct ModeArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Fourier mode m.
    #[arg(long, default_value_t = 1)]
    mode: usize,
    /// Largest vertex displacement of the drawn mode, in units of the tissue length L.
    #[arg(long, default_value_t = 0.04, allow_negative_numbers = true)]
    amplitude: f64,
    /// Folder for mode.svg, mode.png, mode.json and state.json.
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::Args)]
pub struct TheoryArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Tissue length L for the length-dependent forms [default: N w0].
    #[arg(long, conflicts_with = "n_cells", allow_negative_numbers = true)]
    length: Option<f64>,
    /// Print mu(q) in the three forms as CSV instead.
    #[arg(long)]
    mu_curve: bool,
    /// Smallest q of the curve.
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    q_min: f64,
    /// Largest q of the curve.
    #[arg(long, default_value_t = 1.5, allow_negative_numbers = true)]
    q_max: f64,
    /// Points of the curve.
    #[arg(long, default_value_t = 200)]
    points: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

fn no_strain(a: &ParamArgs, cmd: &str) -> Result<()> {
    if a.strain.is_some() {
        return Err(Usage::new(format!(
            "--strain is not an input of `{cmd}`: it computes the critical strain"
        ))
        .into());
    }
    Ok(())
}

fn threshold_json(t: &Threshold) -> serde_json::Value {
    json!({
        "eps_c": t.eps_c, "mu_c": t.mu_c, "mu_c_from_strain": t.mu_c_from_strain, "q": t.q,
        "tau": t.tau, "tau_imag": t.tau_imag, "phase": t.phase, "mode": t.mode,
        "n_cells": t.n_cells, "method": t.method,
    })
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
    no_strain(&a.params, "threshold")?;
    let p = a.params.resolve(None)?;
    let t = match a.method {
        ThresholdMethod::Bloch if a.all_modes => stability::first_unstable_mode(&p)?,
        ThresholdMethod::Bloch => stability::threshold(&p, a.mode, None)?,
        ThresholdMethod::Relax => {
            if a.all_modes || a.mode != 1 {
                return Err(
                    Usage::new("--method relax finds the fundamental mode only (m = 1)").into(),
                );
            }
            stability::threshold_by_relaxation(&p, None)?
        }
    };
    let mut v = threshold_json(&t);
    if p.stroma_modulus > 0.0 && (a.all_modes || a.mode != 1) {
        v["note"] = json!("K > 0: K_bar = K q1 is tuned to m = 1; other modes are not physical");
    }
    let first =
        if p.stroma_modulus == 0.0 && !a.all_modes && matches!(a.method, ThresholdMethod::Bloch) {
            Some(stability::first_unstable_mode(&p)?)
        } else {
            None
        };
    if let Some(f) = &first {
        v["first_unstable_mode"] = json!({"mode": f.mode, "eps_c": f.eps_c, "q": f.q});
    }
    if a.json {
        print_json(&v);
    } else {
        print_threshold(&t);
        if let Some(f) = &first {
            println!(
                "first unstable mode over all m: m = {} at eps_c = {:.9e}",
                f.mode, f.eps_c
            );
        }
    }
    Ok(())
}

pub fn optimum(a: OptimumArgs) -> Result<()> {
    no_strain(&a.params, "optimum")?;
    if a.params.n_cells.is_some() {
        return Err(
            Usage::new("--n-cells is not an input of `optimum`: use --n-min and --n-max").into(),
        );
    }
    let p = a.params.resolve(None)?;
    let range = match (a.n_min, a.n_max) {
        (None, None) => None,
        (lo, hi) => {
            let (dlo, dhi) = stability::default_range(&p);
            Some((lo.unwrap_or(dlo), hi.unwrap_or(dhi)))
        }
    };
    let o = stability::optimum(&p, range)?;
    if a.json {
        print_json(&json!({
            "regime": o.regime, "n_opt": o.n_opt, "q0": o.q0, "q0_continuous": o.q0_continuous,
            "eps_c": o.eps_c, "tau": o.tau, "phase": o.phase, "scan": o.scan,
        }));
    } else {
        println!("regime         {:?}", o.regime);
        println!(
            "N_opt          {}   (scanned {}..{})",
            o.n_opt,
            o.scan[0].0,
            o.scan.last().unwrap().0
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

/// Light (thin) to dark (thick) by the cell's mean lateral length.
fn thickness_colors(t: &epiflex::Tissue) -> Vec<RGBColor> {
    let l = t.lateral_lengths();
    let n = l.len();
    let d: Vec<f64> = (0..n).map(|i| 0.5 * (l[i] + l[(i + 1) % n])).collect();
    let (lo, hi) = d
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let span = (hi - lo).max(1e-300);
    let (c0, c1) = ([255.0, 236.0, 170.0], [170.0, 40.0, 30.0]);
    d.iter()
        .map(|&x| {
            let s = if hi - lo > 1e-12 {
                (x - lo) / span
            } else {
                0.5
            };
            let c = |k: usize| (c0[k] + s * (c1[k] - c0[k])) as u8;
            RGBColor(c(0), c(1), c(2))
        })
        .collect()
}

pub fn mode(a: ModeArgs) -> Result<()> {
    no_strain(&a.params, "mode")?;
    if !(a.amplitude.is_finite() && a.amplitude > 0.0) {
        return Err(Usage::new(format!(
            "--amplitude = {} must be a positive number",
            a.amplitude
        ))
        .into());
    }
    let p = a.params.resolve(None)?;
    let t = stability::threshold(&p, a.mode, None)?;
    let shape = stability::mode_state(&p, &t, a.amplitude * p.theory_length())?;
    std::fs::create_dir_all(&a.out)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", a.out.display()))?;
    write_state(&a.out.join("state.json"), &p.with_strain(t.eps_c), &shape)?;
    write_atomic(
        &a.out.join("mode.json"),
        serde_json::to_string_pretty(&threshold_json(&t))?.as_bytes(),
    )?;
    let colors = thickness_colors(&shape);
    let title = format!(
        "critical mode m = {} of N = {}: eps_c = {:.3e}, tau = {} ({}); colour: cell thickness, light thin - dark thick",
        t.mode,
        t.n_cells,
        t.eps_c,
        t.tau.map(|v| format!("{v:.2e}")).unwrap_or("-".into()),
        t.phase.as_str()
    );
    let fig = TissueFigure {
        tissue: &shape,
        colors: &colors,
        title: &title,
    };
    let files = render::save_both(&a.out.join("mode"), render::tissue_size(&shape), &fig)?;
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

pub fn theory(a: TheoryArgs) -> Result<()> {
    let p = a.params.resolve(None)?;
    let th = Theory::new(&p);
    if a.mu_curve {
        if !(a.q_min > 0.0 && a.q_max > a.q_min && a.q_max.is_finite() && a.points >= 2) {
            return Err(Usage::new(format!(
                "--q-min = {}, --q-max = {}, --points = {}: need 0 < q_min < q_max and points >= 2",
                a.q_min, a.q_max, a.points
            ))
            .into());
        }
        println!("q,mu_series,mu_rational,mu_polynomial");
        for i in 0..a.points {
            let q = a.q_min + (a.q_max - a.q_min) * i as f64 / (a.points - 1) as f64;
            let cell = |f: MuForm| th.mu(f, q).map(|v| format!("{v:.12e}")).unwrap_or_default();
            println!(
                "{q:.8},{},{},{}",
                cell(MuForm::Series),
                cell(MuForm::Rational),
                cell(MuForm::Polynomial)
            );
        }
        return Ok(());
    }
    let l = match a.length {
        Some(l) if l.is_finite() && l > 0.0 => l,
        Some(l) => {
            return Err(Usage::new(format!("--length = {l} must be a positive number")).into());
        }
        None => p.theory_length(),
    };
    let forms = th.closed_forms(l);
    let pred = th.predict(l);
    let q1 = 2.0 * std::f64::consts::PI / l;
    let mut numeric = serde_json::Map::new();
    for (name, f) in [
        ("series", MuForm::Series),
        ("rational", MuForm::Rational),
        ("polynomial", MuForm::Polynomial),
    ] {
        let q0 = th.q0(f).ok().flatten();
        let mu = th.mu(f, q1).ok();
        numeric.insert(
            name.into(),
            json!({"q0": q0, "mu_at_2pi_over_L": mu, "eps_at_2pi_over_L": mu.map(|m| m / (2.0 * th.h().powi(2)))}),
        );
    }
    if a.json {
        print_json(&json!({
            "length": l, "h": th.h(), "prediction": pred, "closed_forms": forms, "mu_forms": numeric,
            "params": params_json(&p),
        }));
    } else {
        println!("tissue length L = {l}, h = {:.6}", th.h());
        println!(
            "prediction: {} with {} thickness modulation (tau = {:.4e})",
            pred.instability,
            match pred.phase {
                Phase::In => "in-phase",
                Phase::Anti => "anti-phase",
                Phase::None => "no",
            },
            pred.tau
        );
        println!(
            "{:<24} {:>14}  {:<4} regime / equation",
            "quantity", "value", "ok?"
        );
        for f in &forms {
            println!(
                "{:<24} {:>14}  {:<4} {} / {}",
                f.name,
                f.value
                    .map(|v| format!("{v:.6e}"))
                    .unwrap_or_else(|| "undefined".into()),
                if f.applicable { "yes" } else { "no" },
                f.regime,
                f.equation
            );
        }
        for (name, v) in &numeric {
            println!(
                "mu form {name:<10} q0 = {}   mu(2 pi/L) = {}",
                v["q0"], v["mu_at_2pi_over_L"]
            );
        }
    }
    Ok(())
}

fn params_json(p: &Params) -> serde_json::Value {
    serde_json::to_value(p).unwrap_or_default()
}
