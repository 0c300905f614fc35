//! The `theory` subcommand: closed forms, or mu(q) in its three forms.

use super::args::{TheoryMaterial, Usage, count, finite};
use super::print_json;
use anyhow::Result;
use epiflex::theory::{MuForm, RATIONAL_MAX_TRUNCATION, Theory};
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
    let v = epiflex::commands::theory(&p, a.length)
        .map(|r| super::to_json(&r))
        .map_err(|e| match e {
            epiflex::Error::InvalidParameter { value, .. } => {
                Usage::new(format!("--length = {value} must be a positive number")).into()
            }
            e => anyhow::Error::from(e),
        })?;
    if a.json {
        print_json(&v);
        return Ok(());
    }
    let num = |v: &serde_json::Value| {
        v.as_f64()
            .map(|x| format!("{x:.6e}"))
            .unwrap_or_else(|| "undefined".into())
    };
    let pred = &v["prediction"];
    println!(
        "tissue length L = {}, h = {:.6}",
        v["length"].as_f64().unwrap_or(f64::NAN),
        th.h()
    );
    println!(
        "prediction: {} with {} thickness modulation (tau = {:.4e})",
        pred["instability"].as_str().unwrap_or("-"),
        match pred["phase"].as_str() {
            Some("in") => "in-phase",
            Some("anti") => "anti-phase",
            _ => "no",
        },
        pred["tau"].as_f64().unwrap_or(f64::NAN)
    );
    println!(
        "{:<24} {:>14}  {:<4} regime / equation",
        "quantity", "value", "ok?"
    );
    for f in v["closed_forms"].as_array().into_iter().flatten() {
        println!(
            "{:<24} {:>14}  {:<4} {} / {}",
            f["name"].as_str().unwrap_or("-"),
            num(&f["value"]),
            if f["applicable"] == true { "yes" } else { "no" },
            f["regime"].as_str().unwrap_or("-"),
            f["equation"].as_str().unwrap_or("-")
        );
    }
    for (name, m) in v["mu_forms"].as_object().into_iter().flatten() {
        println!(
            "mu form {name:<10} q0 = {}   mu(2 pi/L) = {}",
            num(&m["q0"]),
            num(&m["mu_at_2pi_over_L"])
        );
    }
    Ok(())
}
