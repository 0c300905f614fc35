//! The engine's kind for branches (panels beyond the paper, declared in
//! `figures/panels/branch_*.toml`): one series per point of a `branch` sweep,
//! its amplitude with the weakly nonlinear sqrt(c (eps - eps_c)) or its load with
//! the flat state's, and a check at each branch's start.

use super::configs::Options;
use super::output::{Builder, Check, curve};
use super::points::points;
use super::spec::BranchesSpec;
use crate::error::Result;
use crate::params::Params;
use crate::plot::PALETTE as COLORS;
use crate::sweep::Plan;

/// A branch as the sweep's `branch` task gives it: its case, parameters, threshold
/// (eps_c, mu_c), weakly nonlinear slope and points (strain, load, |Y_1|).
struct Traced {
    name: String,
    p: Params,
    eps_c: f64,
    mu_c: f64,
    slope: f64,
    points: Vec<(f64, f64, f64)>,
}

impl Traced {
    /// d|Y|^2/d eps at eps_c+ from the first two points ([`Branch::start_slope`]).
    fn start_slope(&self) -> f64 {
        crate::branch::start_slope(
            self.eps_c,
            [
                (self.points[0].0, self.points[0].2),
                (self.points[1].0, self.points[1].2),
            ],
        )
    }
}

/// The name of a limit from its parameters.
fn limit_name(p: &Params) -> String {
    let n = p.n_cells;
    if p.bm_rigidity > 0.0 {
        format!("BM, B = {} (N = {n})", p.bm_rigidity)
    } else if p.stroma_modulus > 0.0 {
        format!("stroma, K = {} (N_opt = {n})", p.stroma_modulus)
    } else if p.delta.abs() < crate::theory::delta_c(0.0) {
        format!("Delta buckling, Delta = {} (N = {n})", p.delta)
    } else {
        format!("Delta wrinkling, Delta = {} (N = {n})", p.delta)
    }
}

/// The branches of a `branch` sweep (quick runs with the spec's quick options).
fn branches(spec: &BranchesSpec, o: &Options) -> Result<Vec<Traced>> {
    let mut c = o.source.sweep(spec.sweep.get_ref())?;
    if o.quick {
        for (k, v) in &spec.quick_options {
            c = c.with_option(k, crate::sweep::Scalar::Float(*v));
        }
    }
    points(&Plan::new(c)?)?
        .into_iter()
        .map(|pt| {
            let num = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
            let points = pt.value["points"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|q| (num(&q["strain"]), num(&q["load"]), num(&q["amplitudes"][0])))
                .collect();
            Ok(Traced {
                name: limit_name(&pt.params),
                p: pt.params,
                eps_c: pt.num("eps_c").unwrap_or(f64::NAN),
                mu_c: pt.num("mu_c").unwrap_or(f64::NAN),
                slope: pt.num("amplitude_slope").unwrap_or(f64::NAN),
                points,
            })
        })
        .collect()
}

/// Draws the branches of `spec` against (eps - eps_c) / |eps_c|: their amplitude
/// |Y_1| with the weakly nonlinear sqrt(c (eps - eps_c)) (`show = "amplitude"`),
/// or their load mu / mu_c with the flat state's (`show = "load"`), each with
/// its check at the branch's start.
pub(crate) fn draw(b: &mut Builder, spec: &BranchesSpec, o: &Options) -> Result<()> {
    let amplitude = spec.show == "amplitude";
    for (k, br) in branches(spec, o)?.iter().enumerate() {
        let (name, p, ec, mc) = (&br.name, &br.p, br.eps_c, br.mu_c);
        let pts: Vec<(f64, f64, Params)> = br
            .points
            .iter()
            .map(|&(strain, load, y1)| {
                let y = if amplitude { y1 } else { load / mc };
                ((strain - ec) / ec.abs(), y, p.with_strain(strain))
            })
            .collect();
        b.model(name, &pts, COLORS[k % COLORS.len()]);
        let hi = pts.last().map_or(1.0, |q| q.0);
        let (what, deviation, points) = if amplitude {
            let c = br.slope;
            b.theory(
                &format!("weakly nonlinear, c = {c:.4}"),
                curve(1e-4, hi, 40, true, |x| (c * x * ec.abs()).sqrt()),
                COLORS[k % COLORS.len()],
                true,
            );
            (
                format!(
                    "d|Y|^2/d eps at eps_c+ along the branch vs the weakly nonlinear c, {name}"
                ),
                (br.start_slope() / c - 1.0).abs(),
                2,
            )
        } else {
            // the flat state's load (closed form of docs/model.md, "Stress-free reference and strain"), drawn while it
            // stays within a third of mu_c (beyond, it would hide the branches)
            let flat: Vec<(f64, f64)> = curve(1e-3, hi, 60, true, |x| {
                p.with_strain(ec + x * ec.abs()).flat_load() / mc
            })
            .into_iter()
            .take_while(|q| (q.1 - 1.0).abs() < 0.3)
            .collect();
            b.theory(
                &format!("flat state, {name}"),
                flat,
                COLORS[k % COLORS.len()],
                true,
            )
            .label = (k == 0).then(|| "flat state (dashed, in each case's colour)".to_string());
            (
                format!("load at the branch's start vs mu_c of the Bloch threshold, {name}"),
                (br.points[0].1 / mc - 1.0).abs(),
                1,
            )
        };
        b.push_check(Check {
            what,
            regime: spec.regime.clone(),
            deviation,
            tolerance: Some(spec.tolerance),
            points,
            error_model: spec.error_model.clone(),
            trend: None,
            known_disagreement: None,
        });
    }
    Ok(())
}
