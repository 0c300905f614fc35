//! The computations a panel names: explanations under a panel that quote
//! numbers computed for them (a panel config's `explain`), and checks that are
//! computations of their own (its `checks`). Everything else a panel says is in
//! its config.

use super::output::{Check, Points};
use crate::branch::{BranchSettings, branch};
use crate::error::Result;
use crate::params::Params;
use crate::stability::threshold;
use crate::theory::{MuForm, Theory};

/// An explanation from the panel's model series (label, points).
type Note = fn(&[(&str, &Points)]) -> Result<String>;

const NOTES: &[(&str, Note)] = &[
    ("printed_q0_delta_b", printed_q0_delta_b),
    ("delta_i_b_dependence", delta_i_b_dependence),
];

/// The explanation called `name`.
pub(crate) fn note(name: &str) -> Option<Note> {
    NOTES.iter().find(|n| n.0 == name).map(|n| n.1)
}

/// Their names.
pub(crate) fn names() -> String {
    NOTES.iter().map(|n| n.0).collect::<Vec<_>>().join(", ")
}

/// A check that is a computation of its own (not a series against a form).
type CheckFn = fn() -> Result<Check>;

const CHECKS: &[(&str, CheckFn)] = &[
    ("subcritical_fold", subcritical_fold),
    ("ring_strip_rate", ring_strip_rate),
];

/// The check called `name`.
pub(crate) fn check(name: &str) -> Option<CheckFn> {
    CHECKS.iter().find(|n| n.0 == name).map(|n| n.1)
}

/// Their names.
pub(crate) fn check_names() -> String {
    CHECKS.iter().map(|n| n.0).collect::<Vec<_>>().join(", ")
}

/// Fig 2D: why the SI's printed q0_D_B departs from the model away from Delta_c.
fn printed_q0_delta_b(series: &[(&str, &Points)]) -> Result<String> {
    let t = Theory::new(&Params {
        delta: 2.2,
        ..Params::new(20)
    });
    let q0 = |f: MuForm| t.q0(f).ok().flatten().unwrap_or(f64::NAN);
    let model22 = series
        .iter()
        .find(|s| s.0.contains("1e4"))
        .and_then(|s| s.1.iter().find(|p| (p.0 - 2.2).abs() < 1e-9))
        .map(|p| format!("{:.3}", p.1))
        .unwrap_or_else(|| "(not computed in --quick)".into());
    Ok(format!(
        "Why the SI's \"exact\" q0_D_B falls below the model away from Delta_c. The printed form \
         2 h sqrt(Delta^2 - 2 - 8B) / sqrt(64 B^2 + 8B (2 h^2 Delta - Delta^2 + 6) + (h^4 - 8) Delta^2 + 12) is the \
         minimiser of c2 q^2 + c4' q^4 with c2 = (8B - Delta^2 + 2)/8 as in SI eq. mu_delta_b but \
         c4' = ((h^4 - 8) Delta^2 + 12)/(64 h^2) at B = 0, whereas the series has c4 = (h^4 - Delta^2)/(32 h^2); \
         the two agree only at Delta^2 = 2, so the printed form is right to first order in |Delta| - Delta_c and \
         no further. Neither is the minimum of the series itself. At Gamma = 4, Delta = 2.2: printed {:.3}, \
         minimum of the series {:.3}, first-order form {:.3}, minimum of the exact root of SI eq. polinom {:.3}, \
         model (kappa_A = 1e4) {model22}. The exact polynomial root is the theory that follows the model; the \
         comparisons above measure how each closed form departs from it.",
        t.q0_delta_b_exact(),
        q0(MuForm::Series),
        t.q0_delta_b(),
        q0(MuForm::Polynomial),
    ))
}

/// Fig 3B: the B-dependence of Delta_i at small K, model against the closed form.
fn delta_i_b_dependence(_: &[(&str, &Points)]) -> Result<String> {
    let small = Params {
        stroma_modulus: 1e-3,
        ..Params::new(20)
    };
    let delta_i = |bm: f64| -> Result<f64> {
        Ok(crate::sweep::inversion(
            &Params {
                bm_rigidity: bm,
                ..small
            },
            -0.2,
            0.6,
            1e-12,
        )?
        .delta_i)
    };
    let d0 = delta_i(0.0)?;
    let (r1, r01) = (delta_i(0.1)? / d0, delta_i(0.01)? / d0);
    Ok(format!(
        "Delta_i for B > 0: the closed form's B-dependence 1/(1 - 4B/3) is not the model's, and the \
         deviation does not shrink as K -> 0 (see the error models). At K = 1e-3 the model gives \
         Delta_i(B)/Delta_i(0) = {r1:.3} at B = 0.1 (closed form {:.3}) and {r01:.4} at B = 0.01, a first-order \
         slope d ln Delta_i / dB = {:.2} against the closed form's 4/3. So the B-correction of tau^[K,Delta,B] \
         (main text eq. modulation_k_delta_b), from which Delta_i^[B,K] follows, is not borne out by the discrete \
         model; at B = 0 the form holds and converges as K^(2/3).",
        1.0 / (1.0 - 4.0 * 0.1 / 3.0),
        (r01 - 1.0) / 0.01
    ))
}

/// One subcritical case followed by the branch: it must leave eps_c backwards
/// and fold forward at a turning point below eps_c (the `bifurcation` panel).
fn subcritical_fold() -> Result<Check> {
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
    Ok(Check {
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
    })
}

/// The ring-to-strip limit's rate (the `ring_strip` panel): the excess of a
/// confined ring's eps_c over the strip's on the same foundation, fitted as
/// N^-p over N = 320, 640, 1280; 1/R^2 predicts p = 2.
fn ring_strip_rate() -> Result<Check> {
    use crate::params::{Apical, RingParams};
    use crate::stability::ring::{RingControl, ring_threshold};
    let k = 0.01;
    let ns = [320usize, 640, 1280];
    let mut excess = Vec::new();
    for &n in &ns {
        let r = RingParams {
            environment_stiffness: k,
            ..RingParams::new(Params::new(n), Apical::Inside)
        };
        let ring = ring_threshold(&r, RingControl::Strain)?;
        let mut strip = Params::new(n);
        strip.stroma_modulus = k / strip.q1();
        let s = crate::stability::first_unstable_mode(&strip)?;
        excess.push(ring.eps_c.unwrap_or(f64::NAN) / s.eps_c - 1.0);
    }
    // least squares of ln(excess) on ln N
    let (x, y): (Vec<f64>, Vec<f64>) = ns
        .iter()
        .zip(&excess)
        .map(|(&n, &e)| ((n as f64).ln(), e.ln()))
        .unzip();
    let (mx, my) = (x.iter().sum::<f64>() / 3.0, y.iter().sum::<f64>() / 3.0);
    let slope = x
        .iter()
        .zip(&y)
        .map(|(a, b)| (a - mx) * (b - my))
        .sum::<f64>()
        / x.iter().map(|a| (a - mx) * (a - mx)).sum::<f64>();
    Ok(Check {
        what: "rate p of eps_c(ring) / eps_c(strip) - 1 ~ N^-p vs 1/R^2 (p = 2), Delta = 0".into(),
        regime: "k = 0.01, N = 320, 640, 1280".into(),
        deviation: (-slope / 2.0 - 1.0).abs(),
        tolerance: Some(0.1),
        points: ns.len(),
        error_model: format!(
            "the next order, O(1/R^3) against 1/R^2, shifts the fitted p by O(1/R) ~ 1/N \
             (R = 50 at N = 320): within 10 %. Fitted p = {:.3} from the excesses {:.3e}, {:.3e}, {:.3e}",
            -slope, excess[0], excess[1], excess[2]
        ),
        trend: None,
        known_disagreement: None,
    })
}
