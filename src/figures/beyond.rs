//! Panels beyond the paper: the post-buckling branch in the paper's four limits
//! with the weakly nonlinear slopes at its start, and where the bifurcation is
//! sub- or supercritical.

use super::configs;
use super::{Builder, Check, Options, PanelOutput};
use crate::branch::{BranchSettings, branch};
use crate::error::Result;
use crate::params::Params;
use crate::plot::{Chart, PALETTE as COLORS, Scale};
use crate::stability::threshold;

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

/// The branches of the four limits (figures/branch_limits.toml), from eps_c to
/// eps_c + 10 |eps_c| (4 |eps_c| quick).
fn branches(o: Options) -> Result<Vec<Traced>> {
    let mut c = configs::config("branch_limits")?;
    if o.quick {
        c = c.with_option("span", crate::sweep::Scalar::Float(4.0));
    }
    configs::points(&c)?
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

/// The branch's amplitude |Y_1| against (eps - eps_c) / |eps_c| in the paper's four
/// limits, with the weakly nonlinear sqrt(c (eps - eps_c)).
pub fn branch_amplitude(o: Options) -> Result<PanelOutput> {
    let mut plot = Chart::new(
        "Beyond the paper: buckled branch, amplitude (Gamma = 4)",
        "(eps - eps_c) / |eps_c|",
        "|Y_1| / sqrt(A0)",
    );
    plot.x.scale = Scale::Log;
    plot.y.scale = Scale::Log;
    let mut b = Builder::new("branch_amplitude", plot);
    let all = branches(o)?;
    for (k, br) in all.iter().enumerate() {
        let (name, p, ec) = (&br.name, &br.p, br.eps_c);
        let pts: Vec<(f64, f64, Params)> = br
            .points
            .iter()
            .map(|&(strain, _, y1)| ((strain - ec) / ec.abs(), y1, p.with_strain(strain)))
            .collect();
        b.model(name, &pts, COLORS[k]);
        let c = br.slope;
        let hi = pts.last().map_or(1.0, |q| q.0);
        b.theory(
            &format!("weakly nonlinear, c = {c:.4}"),
            super::curve(1e-4, hi, 40, true, |x| (c * x * ec.abs()).sqrt()),
            COLORS[k],
            true,
        );
        let slope = br.start_slope();
        b.push_check(Check {
            what: format!(
                "d|Y|^2/d eps at eps_c+ along the branch vs the weakly nonlinear c, {name}"
            ),
            regime: "the branch's first two points, 1e-4 and 2e-4 of the range past eps_c".into(),
            deviation: (slope / c - 1.0).abs(),
            tolerance: Some(5e-3),
            points: 2,
            error_model: "|Y|^2 / (eps - eps_c) = c + O(eps - eps_c); the linear extrapolation \
                          of two points leaves O((eps - eps_c)^2), below 1e-6 here; the issue's \
                          tolerance is 0.5 %"
                .into(),
            trend: None,
            known_disagreement: None,
        });
    }
    b.explain(
        "Each branch is followed by pseudo-arclength continuation from the exact threshold \
         (epiflex branch). Dashed: |Y| = sqrt(c (eps - eps_c)) with c from the exact third and \
         fourth derivatives of the energy along the critical mode. All four bifurcations are \
         supercritical; the amplitude leaves the square-root law at (eps - eps_c) ~ |eps_c|.",
    );
    Ok(b.finish())
}

/// The load along the same branches, mu / mu_c against eps / eps_c.
pub fn branch_load(o: Options) -> Result<PanelOutput> {
    let mut plot = Chart::new(
        "Beyond the paper: buckled branch, load (Gamma = 4)",
        "(eps - eps_c) / |eps_c|",
        "mu / mu_c",
    );
    plot.x.scale = Scale::Log;
    let mut b = Builder::new("branch_load", plot);
    let all = branches(o)?;
    for (k, br) in all.iter().enumerate() {
        let (name, p, ec, mc) = (&br.name, &br.p, br.eps_c, br.mu_c);
        let pts: Vec<(f64, f64, Params)> = br
            .points
            .iter()
            .map(|&(strain, load, _)| ((strain - ec) / ec.abs(), load / mc, p.with_strain(strain)))
            .collect();
        b.model(name, &pts, COLORS[k]);
        // the flat state's load (closed form of MODEL.md, "Strain"), unstable past eps_c
        let hi = pts.last().map_or(1.0, |q| q.0);
        // drawn while it stays within a third of mu_c (beyond, it would hide the branches)
        let flat: Vec<(f64, f64)> = super::curve(1e-3, hi, 60, true, |x| {
            p.with_strain(ec + x * ec.abs()).flat_load() / mc
        })
        .into_iter()
        .take_while(|q| (q.1 - 1.0).abs() < 0.3)
        .collect();
        b.theory(&format!("flat state, {name}"), flat, COLORS[k], true)
            .label = (k == 0).then(|| "flat state (dashed, in each case's colour)".to_string());
        let first_load = br.points[0].1;
        b.push_check(Check {
            what: format!("load at the branch's start vs mu_c of the Bloch threshold, {name}"),
            regime: "first point, 1e-4 of the range past eps_c".into(),
            deviation: (first_load / mc - 1.0).abs(),
            tolerance: Some(1e-3),
            points: 1,
            error_model: "mu - mu_c = O(eps - eps_c) along the branch (its slope is the buckled \
                          sheet's compliance); at 1e-4 of the range it is below 1e-4"
                .into(),
            trend: None,
            known_disagreement: None,
        });
    }
    b.explain(
        "Dashed (one per case, its colour): the flat state's load, which grows as the cells are \
         compressed; the buckled tissue carries much less, since it shortens by bending. With the \
         BM or a differential tension the branch's load still rises slowly; on the Winkler stroma \
         it falls, the softening that precedes localisation of folds on a foundation.",
    );
    Ok(b.finish())
}

/// 1 / c = d eps / d|Y|^2 at the threshold over Delta, at N_opt of each case: below
/// zero the bifurcation is subcritical.
pub fn bifurcation(o: Options) -> Result<PanelOutput> {
    let mut plot = Chart::new(
        "Beyond the paper: type of the bifurcation at N_opt (B = 0)",
        "Delta",
        "1 / c = d eps / d|Y_1|^2 at eps_c",
    );
    plot.y.scale = Scale::Linear;
    let mut b = Builder::new("bifurcation", plot);
    // figures/bifurcation_g*.toml: thresholds at each point's N_opt over Delta
    let mut k = 0;
    for (cfg, gamma) in [("bifurcation_g225", "2.25"), ("bifurcation_g4", "4")] {
        let all = configs::points_ok(&configs::grid(cfg, o.quick, 3)?)?;
        for kk in [1.0, 0.1] {
            let pts: Vec<(f64, f64, Params)> = all
                .iter()
                .filter(|p| p.input("stroma_modulus") == Some(kk))
                .filter_map(|p| {
                    Some((p.input("delta")?, 1.0 / p.num("amplitude_slope")?, p.params))
                })
                .collect();
            b.model(&format!("Gamma = {gamma}, K = {kk}"), &pts, COLORS[k]);
            k += 1;
        }
    }
    // one subcritical case followed by the branch: it must leave eps_c backwards
    // and fold forward at a turning point below eps_c
    let sub = Params {
        gamma: 2.25,
        delta: 2.0,
        stroma_modulus: 1.0,
        ..Params::new(7)
    };
    let ec = threshold(&sub, 1, None)?.eps_c;
    let br = branch(&sub, &BranchSettings::new(ec + 0.2 * ec.abs()), &mut |_| {})?;
    let fold = br
        .points
        .iter()
        .filter(|q| q.events.iter().any(|e| e.starts_with("turning point")))
        .map(|q| q.strain)
        .next();
    let backwards = br.points[0].strain < ec && br.points[0].negative_eigenvalues == 1;
    b.push_check(Check {
        what: "Gamma = 2.25, Delta = 2, K = 1, N = 7 (c < 0): the branch leaves eps_c backwards, \
               unstable, and turns at a fold below eps_c"
            .into(),
        regime: "epiflex branch to 1.2 eps_c".into(),
        deviation: match fold {
            Some(f) if backwards && f < ec => 0.0,
            _ => 1.0,
        },
        tolerance: Some(0.5),
        points: br.points.len(),
        error_model: format!(
            "a yes/no test (0: as predicted). The fold found at strain {}, eps_c = {ec:.6e}",
            fold.map_or("-".into(), |f| format!("{f:.6e}"))
        ),
        trend: None,
        known_disagreement: None,
    });
    b.region(
        "subcritical (c < 0): hysteresis",
        vec![
            (f64::NEG_INFINITY, 0.0),
            (f64::INFINITY, 0.0),
            (f64::INFINITY, f64::NEG_INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        ],
        crate::render::ANTI_PHASE,
    );
    b.explain(
        "c = d|Y_1|^2/d eps at eps_c from the weakly nonlinear analysis, each point at its own \
         optimal wavelength N_opt. 1/c is plotted because c passes through infinity where the \
         effective quartic coefficient changes sign. Weakly supported tissues buckle \
         supercritically everywhere scanned; a strong stroma (K = 1) with a large differential \
         tension at small Gamma makes the bifurcation subcritical (epiflex branch then finds the \
         unstable branch folding back to a turning point below eps_c, and the stable branch \
         beyond it).",
    );
    Ok(b.finish())
}
