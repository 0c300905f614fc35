//! Error models of the comparisons: each states which terms the theory neglects
//! at the panel's parameters and a path toward the regime where they vanish.
//! The model is recomputed along the path; the deviation must shrink with the
//! stated order, and the tolerance at the panel is 1.5 times the deviation the
//! error model extrapolates back from the first step of the path.

use super::output::{Builder, Check, Trend, par_map};
use crate::error::Result;
use crate::params::Params;

/// A path toward a theory's regime: parameters as a function of a scale s, with
/// s = 1 the panel and s -> 0 the regime; the error model says the deviation
/// goes as s^order.
pub(crate) struct Path {
    /// What s does, in words (e.g. "L -> L / s with kappa_A -> kappa_A / s^2").
    pub what: &'static str,
    /// The neglected terms, in words.
    pub neglected: String,
    /// Steps of s after 1 (toward the regime).
    pub steps: &'static [f64],
    /// Expected order: deviation ~ s^order.
    pub order: f64,
    /// A second term of higher order, deviation ~ a s^order + b s^order2, when the
    /// panel sits where both matter (fitted through the two steps).
    pub order2: Option<f64>,
    /// Parameters at scale s.
    pub map: fn(&Params, f64) -> Params,
}

/// Longer tissue (q -> s q) with proportionally stiffer cells (1/kappa_A -> s^2 /
/// kappa_A): the q^2 and the O(1/kappa_A) corrections shrink together as s^2.
pub(crate) fn longer(neglected: &str) -> Path {
    Path {
        what: "L -> L / s (N -> N / s) with kappa_A -> kappa_A / s^2",
        neglected: neglected.into(),
        steps: &[0.5, 0.25],
        order: 2.0,
        order2: None,
        map: |p, s| Params {
            n_cells: ((p.n_cells as f64) / s).round() as usize,
            area_modulus: p.area_modulus / (s * s),
            ..*p
        },
    }
}

/// Like [`longer`], for forms that include the q^2 correction (tau_buck with its
/// L^-4 term): the deviation is a residual O(q^2) (the compliance, and what the
/// correction misses) plus O(q^4), both fitted through the two steps.
pub(crate) fn longer24(neglected: &str) -> Path {
    Path {
        order2: Some(4.0),
        ..longer(neglected)
    }
}

/// Weaker basement membrane (B -> s B) for forms first order in B: they neglect O(B^2),
/// relative O(B).
pub(crate) fn weaker_b(neglected: &str) -> Path {
    Path {
        what: "B -> s B",
        neglected: neglected.into(),
        steps: &[0.5, 0.25],
        order: 2.0,
        order2: None,
        map: |p, s| Params {
            bm_rigidity: p.bm_rigidity * s,
            ..*p
        },
    }
}

/// Smaller differential tension (Delta -> s Delta).
pub(crate) fn weaker_delta(neglected: &str, order: f64) -> Path {
    Path {
        what: "Delta -> s Delta",
        neglected: neglected.into(),
        steps: &[0.5, 0.25],
        order,
        order2: None,
        map: |p, s| Params {
            delta: p.delta * s,
            ..*p
        },
    }
}

/// Softer stroma (K -> s K) with stiffer cells (kappa_A -> kappa_A s^(-2/3)): the
/// next order of the small-K expansion, relative O(K^(2/3)), and the area
/// compliance shrink together.
pub(crate) fn softer(neglected: &str) -> Path {
    Path {
        what: "K -> s K with kappa_A -> kappa_A s^(-2/3)",
        neglected: neglected.into(),
        steps: &[0.1, 0.01],
        order: 2.0 / 3.0,
        order2: None,
        map: |p, s| Params {
            stroma_modulus: p.stroma_modulus * s,
            area_modulus: p.area_modulus * s.powf(-2.0 / 3.0),
            ..*p
        },
    }
}

/// Softer stroma with the differential tension scaled like the inversion point
/// Delta_i ~ K^(2/3) (K -> s K, Delta -> s^(2/3) Delta, kappa_A -> kappa_A s^(-2/3)): the
/// expansion in small K and Delta at fixed Delta / Delta_i.
pub(crate) fn smaller(neglected: &str) -> Path {
    Path {
        what: "K -> s K, Delta -> s^(2/3) Delta with kappa_A -> kappa_A s^(-2/3)",
        map: |p, s| Params {
            delta: p.delta * s.powf(2.0 / 3.0),
            ..(softer("").map)(p, s)
        },
        ..softer(neglected)
    }
}

/// Closer to the wrinkling threshold (|Delta| - Delta_c -> s (|Delta| - Delta_c)) with
/// stiffer cells (kappa_A -> kappa_A / s^2): a first-order form neglects O(|Delta| - Delta_c)
/// relative, and the compliance shift of Delta_c, O(1/kappa_A), relative to
/// |Delta| - Delta_c, shrinks the same way.
pub(crate) fn closer(neglected: &str) -> Path {
    Path {
        what: "|Delta| - Delta_c -> s (|Delta| - Delta_c) with kappa_A -> kappa_A / s^2",
        neglected: neglected.into(),
        steps: &[0.5, 0.25],
        order: 1.0,
        order2: None,
        map: |p, s| {
            let dc = crate::theory::delta_c(p.bm_rigidity);
            let x = p.delta.abs() - dc;
            Params {
                delta: p.delta.signum() * (dc + s * x),
                area_modulus: p.area_modulus / (s * s),
                ..*p
            }
        },
    }
}

/// Largest relative deviation |m - t| / max(|t|, floor max|t|) of (model, theory) pairs.
pub(crate) fn max_dev(pairs: &[(f64, f64)], floor: f64) -> f64 {
    let scale = pairs.iter().fold(0.0f64, |m, p| m.max(p.1.abs()));
    pairs
        .iter()
        .map(|(m, t)| (m - t).abs() / t.abs().max(floor * scale).max(1e-300))
        .fold(0.0, f64::max)
}

/// Rounds up to two significant digits (exactly as printed).
pub(crate) fn round_up(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 {
        return x;
    }
    let e = x.log10().floor() as i32 - 1;
    let m = (x / 10f64.powi(e) - 1e-9).ceil();
    let decimals = (-e).max(0) as usize;
    format!("{:.decimals$}", m * 10f64.powi(e))
        .parse()
        .unwrap_or(x)
}

/// One comparison of a panel: its points' parameters, how the model and the
/// theory value a point, and the floor of the relative deviation.
pub(crate) struct Comparison<'a> {
    /// What is compared.
    pub what: &'a str,
    /// The regime it stays in.
    pub regime: &'a str,
    /// Parameters of each compared point.
    pub points: Vec<Params>,
    /// The model's value at a point.
    pub model: &'a (dyn Fn(&Params) -> Result<f64> + Sync),
    /// The theory's value at a point.
    pub theory: &'a (dyn Fn(&Params) -> f64 + Sync),
    /// Floor of the deviation, relative to the largest |theory| (for quantities through zero).
    pub floor: f64,
}

impl Builder {
    /// Compares model and theory at the panel's points with the tolerance from
    /// the error model of `path`: the deviation is recomputed at each step of the
    /// path, the error model's s^order law extrapolates the first step back to
    /// the panel, and the tolerance is 1.5 times that. `panel` holds the
    /// (model, theory) pairs already computed at the panel's points.
    pub(crate) fn compare(
        &mut self,
        c: &Comparison,
        panel: &[(f64, f64)],
        path: &Path,
    ) -> Result<()> {
        let deviation = max_dev(panel, c.floor);
        // the path follows the panel's worst point (where the neglected terms are largest;
        // at the smallest parameters the numerical noise of the model would dominate)
        let scale = panel.iter().fold(0.0f64, |m, p| m.max(p.1.abs()));
        let dev_of = |(m, t): (f64, f64), scale: f64| {
            (m - t).abs() / t.abs().max(c.floor * scale).max(1e-300)
        };
        let worst = (0..panel.len())
            .max_by(|&a, &b| dev_of(panel[a], scale).total_cmp(&dev_of(panel[b], scale)))
            .unwrap_or(0);
        let steps: Vec<f64> = path.steps.to_vec();
        let devs = par_map(&steps, |&s| {
            let pts: Vec<Params> = c.points.iter().map(|p| (path.map)(p, s)).collect();
            let scale = pts.iter().fold(0.0f64, |m, p| m.max((c.theory)(p).abs()));
            let q = &pts[worst];
            Ok((s, dev_of(((c.model)(q)?, (c.theory)(q)), scale)))
        })?;
        let d0 = dev_of(panel[worst], scale);
        let (s1, d1) = devs[0];
        let predicted = match (path.order2, devs.get(1)) {
            (Some(b), Some(&(s2, d2))) => {
                // d = u s^a + v s^b through both steps, evaluated at s = 1
                let a = path.order;
                let det = s1.powf(a) * s2.powf(b) - s1.powf(b) * s2.powf(a);
                let u = (d1 * s2.powf(b) - d2 * s1.powf(b)) / det;
                let v = (d2 * s1.powf(a) - d1 * s2.powf(a)) / det;
                if u + v > 0.0 { u + v } else { d1 / s1.powf(a) }
            }
            _ => d1 / s1.powf(path.order),
        };
        // the error model holds only if the deviation shrinks toward the regime
        let shrinks = d1 <= d0 * s1.powf(0.5 * path.order);
        let tolerance = shrinks.then(|| round_up(1.5 * predicted).max(1e-6));
        let mut points = vec![(1.0, d0)];
        points.extend(&devs);
        let verdict = if shrinks {
            match path.order2 {
                Some(b) => format!(
                    "with a second term ~ s^{b:.0}, the two steps fitted to u s^{:.0} + v s^{b:.0} predict \
                     {predicted:.3e} at the panel. Tolerance: 1.5 x that.",
                    path.order
                ),
                None => format!(
                    "the step s = {s1} ({d1:.3e}) predicts {predicted:.3e} at the panel. Tolerance: 1.5 x that."
                ),
            }
        } else {
            format!(
                "but it does not shrink ({d0:.3e} at s = 1, {d1:.3e} at s = {s1}): the closed form fails here, \
                 no tolerance can be justified."
            )
        };
        self.push_check(Check {
            what: c.what.into(),
            regime: c.regime.into(),
            deviation,
            tolerance,
            points: panel.len(),
            error_model: format!(
                "The theory neglects {}. Path toward the regime, at the panel's worst point: s = 1 is the panel, \
                 {}; the error model expects the deviation ~ s^{:.2}; {verdict}",
                path.neglected, path.what, path.order
            ),
            trend: Some(Trend {
                parameter: "s".into(),
                expected: format!("~ s^{:.2}", path.order),
                points,
            }),
            known_disagreement: None,
        });
        Ok(())
    }
}
