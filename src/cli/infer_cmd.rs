//! The `infer` subcommand: parameters from measured observables.

use anyhow::Result;
use epiflex::infer::{Inference, Problem};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct InferArgs {
    /// The measurements file (`epiflex measure --out`, or by hand): [measured]
    /// value and sigma of any of wavelength (or q), thickness, tau, eps_c, length;
    /// [fit] the parameters estimated with their bounds (gamma, delta,
    /// bm_rigidity, stroma_modulus, area_modulus); [fixed] the others;
    /// [options] model = "linear" or "nonlinear" (needs the amplitude), stroma_model.
    measurements: PathBuf,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

fn print(r: &Inference) {
    println!(
        "model {}, regime {} ({} iterations, chi^2 = {:.4e})",
        r.model, r.regime, r.iterations, r.chi2
    );
    println!("estimates (standard errors from {}):", r.errors_from);
    for (name, e) in &r.estimates {
        let se = e
            .std_error
            .map_or("not determined".to_string(), |s| format!("+- {s:.3e}"));
        let bound = if e.at_bound { " (at its bound)" } else { "" };
        let closed = r
            .closed_form
            .get(name)
            .map(|c| {
                format!(
                    "; closed form {:.6e} from {}",
                    c["value"].as_f64().unwrap_or(f64::NAN),
                    c["form"].as_str().unwrap_or("")
                )
            })
            .unwrap_or_default();
        println!("  {name:<15} {:>14.6e} {se}{bound}{closed}", e.value);
    }
    println!("residuals (predicted - measured) / sigma:");
    for (name, x) in &r.residuals {
        println!(
            "  {name:<15} measured {:.6e}, predicted {:.6e}: {:+.2}",
            x.measured, x.predicted, x.normalized
        );
    }
    println!("rank of the Jacobian: {} of {}", r.rank, r.estimates.len());
    for s in &r.not_identified {
        println!("  {s}");
    }
}

pub fn run(a: InferArgs) -> Result<()> {
    let problem = Problem::from_file(&a.measurements)?;
    let r = problem.solve()?;
    if a.json {
        super::print_json(&serde_json::to_value(&r)?);
    } else {
        print(&r);
    }
    Ok(())
}
