//! The `theory` subcommand: closed forms, or mu(q) in its three forms.

use super::args::{TheoryMaterial, Usage, count, finite};
use super::print_json;
use anyhow::Result;
use epiflex::theory::{MuForm, RATIONAL_MAX_TRUNCATION, Theory};
use epiflex::{Params, Phase};
use serde_json::json;

#[derive(clap::Args)]
pub struct TheoryArgs {
    #[command(flatten)]
    material: TheoryMaterial,
    /// N, cells of the tissue (its length is L = N w0) [default: 20]
    #[arg(long, allow_negative_numbers = true, conflicts_with = "length")]
    n_cells: Option<i64>,
    /// Tissue length L for the length-dependent forms [default: N w0].
    #[arg(long, allow_negative_numbers = true, value_parser = finite)]
    length: Option<f64>,
    /// Print mu(q) as series, rational (where its truncation holds) and exact polynomial root, instead.
    #[arg(long)]
    mu_curve: bool,
    /// Smallest q of the curve, > 0.
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true, value_parser = finite, requires = "mu_curve")]
    q_min: f64,
    /// Largest q of the curve, > q_min.
    #[arg(long, default_value_t = 1.5, allow_negative_numbers = true, value_parser = finite, requires = "mu_curve")]
    q_max: f64,
    /// Points of the curve, >= 2.
    #[arg(long, default_value_t = 200, allow_negative_numbers = true, value_parser = count::<2>, requires = "mu_curve")]
    points: usize,
    /// Print JSON instead of a table (or CSV for --mu-curve).
    #[arg(long)]
    json: bool,
}

fn mu_curve(th: &Theory, a: &TheoryArgs) -> Result<()> {
    if !(a.q_min > 0.0 && a.q_max > a.q_min) {
        return Err(Usage::new(format!(
            "--q-min = {}, --q-max = {}: need 0 < q_min < q_max",
            a.q_min, a.q_max
        ))
        .into());
    }
    // (q, series, rational where valid, polynomial, rational truncation)
    type Row = (f64, Option<f64>, Option<f64>, Option<f64>, Option<f64>);
    let rows: Vec<Row> = (0..a.points)
        .map(|i| {
            let q = a.q_min + (a.q_max - a.q_min) * i as f64 / (a.points - 1) as f64;
            let ok = |v: Option<f64>| v.filter(|x| x.is_finite());
            (
                q,
                ok(th.mu(MuForm::Series, q).ok()),
                th.mu_rational_checked(q).ok().flatten(),
                ok(th.mu(MuForm::Polynomial, q).ok()),
                ok(th.rational_truncation(q).ok()),
            )
        })
        .collect();
    if a.json {
        let v: Vec<serde_json::Value> = rows
            .iter()
            .map(|(q, s, r, p, t)| {
                json!({"q": q, "mu_series": s, "mu_rational": r, "mu_polynomial": p,
                       "rational_truncation": t})
            })
            .collect();
        print_json(&json!({
            "rational_valid_below_truncation": RATIONAL_MAX_TRUNCATION,
            "curve": v,
        }));
        return Ok(());
    }
    // the rational form is left empty where the term it drops exceeds 5 % of the kept one
    println!("q,mu_series,mu_rational,mu_polynomial,rational_truncation");
    let cell = |v: &Option<f64>| v.map(|x| format!("{x:.12e}")).unwrap_or_default();
    for (q, s, r, p, t) in &rows {
        println!(
            "{q:.8},{},{},{},{}",
            cell(s),
            cell(r),
            cell(p),
            t.map(|x| format!("{x:.3e}")).unwrap_or_default()
        );
    }
    Ok(())
}

pub fn theory(a: TheoryArgs) -> Result<()> {
    let p = a.material.material().resolve(a.n_cells, None, None)?;
    let th = Theory::new(&p);
    if a.mu_curve {
        return mu_curve(&th, &a);
    }
    let l = match a.length {
        Some(l) if l > 0.0 => l,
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
        let mu = match f {
            MuForm::Rational => th.mu_rational_checked(q1).ok().flatten(),
            _ => th.mu(f, q1).ok().filter(|v| v.is_finite()),
        };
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
        let show = |v: &serde_json::Value| {
            v.as_f64()
                .map(|x| format!("{x:.6e}"))
                .unwrap_or_else(|| "undefined".into())
        };
        for (name, v) in &numeric {
            println!(
                "mu form {name:<10} q0 = {}   mu(2 pi/L) = {}",
                show(&v["q0"]),
                show(&v["mu_at_2pi_over_L"])
            );
        }
    }
    Ok(())
}

fn params_json(p: &Params) -> serde_json::Value {
    json!({
        "gamma": p.gamma, "delta": p.delta, "bm_rigidity": p.bm_rigidity,
        "stroma_modulus": p.stroma_modulus, "cell_area": p.cell_area, "n_cells": p.n_cells,
    })
}
