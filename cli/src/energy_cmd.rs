//! The `energy` subcommand: a state file's energy, its terms and gradient.

use super::args::Reference;
use super::{print_json, to_json};
use anyhow::Result;
use epiflex::io::{is_ring_state, read_ring_state, read_state};
use epiflex::{Model, commands};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct EnergyArgs {
    /// State file (JSON: params, box_length, basal, apical; a ring's: geometry
    /// "ring", params, basal, apical).
    #[arg(long)]
    state: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Length the strain is measured from: stress-free L* = N w* (docs/model.md) or the paper's N w0.
    #[arg(long, value_enum, default_value = "stress-free")]
    strain_reference: Reference,
}

pub fn energy(a: EnergyArgs) -> Result<()> {
    if is_ring_state(&a.state)? {
        let (r, ring) = read_ring_state(&a.state)?;
        let e = commands::ring_energy(&r, &ring)?;
        if a.json {
            print_json(&to_json(&e));
            return Ok(());
        }
        let t = &e.terms;
        println!(
            "energy      {:.12}  (a ring of {} cells, apical {})",
            e.energy,
            r.cells.n_cells,
            r.apical.name()
        );
        for (name, v) in [
            ("area", t.cells.area),
            ("apical", t.cells.apical),
            ("basal", t.cells.basal),
            ("lateral", t.cells.lateral),
            ("bending", t.cells.bending),
            ("lumen", t.lumen),
            ("environment", t.environment),
        ] {
            println!("  {name:<11} {v:.12}");
        }
        println!("max force   {:.3e}", e.max_force);
        println!(
            "radii       basal {:.9}, apical {:.9}; lumen area {:.9}",
            e.radii.basal, e.radii.apical, e.lumen_area
        );
        return Ok(());
    }
    let (p, t) = read_state(&a.state, a.strain_reference.into())?;
    let v = to_json(&commands::energy(&p, &t)?);
    // the table prints the same numbers as the JSON
    let num = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let (e, mf, load) = (num("energy"), num("max_force"), num("load"));
    let terms = Model::new(&p)?.terms(&t);
    if a.json {
        print_json(&v);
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
        if p.has_bulk() {
            println!("  {:<9} {:.12}", "bulk", terms.bulk);
        }
        println!("max force   {mf:.3e}");
        println!("load mu     {load:.6e}   (-dE/dLx)");
        println!("strain      {:.6e}", p.strain);
    }
    Ok(())
}
