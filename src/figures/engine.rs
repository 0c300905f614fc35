//! Runs a declared panel ([`PanelSpec`]): the sweeps of its model series by the
//! sweep engine, its curves from the closed forms, its comparisons through the
//! error models of [`super::justify`], its drawings by Newton relaxation.

use super::configs::Options;
use super::forms;
use super::justify::Comparison;
use super::output::{Builder, PanelOutput, Points, curve, par_map};
use super::points::{Point, points, points_ok, value};
use super::spec::{Column, CompareSpec, DrawingSpec, PanelSpec, SeriesSpec, Vary};
use crate::commands::OptimumOptions;
use crate::error::{Error, Result};
use crate::params::Params;
use crate::plot::{Chart, PALETTE, Scale};
use crate::render;
use crate::sweep::{Plan, Scalar, TaskSpec};
use serde_json::Value;
use std::collections::BTreeMap;

/// The value of a model series at any parameters: the sweep's task run there
/// (without the extras the comparison does not read), its column, divided by the
/// same at the reference parameters where the series is relative.
struct Quantity<'a> {
    task: TaskSpec,
    column: &'a Column,
    relative_to: &'a BTreeMap<String, f64>,
    missing: Option<f64>,
    abs: bool,
}

impl Quantity<'_> {
    fn json(&self, p: &Params) -> Result<Value> {
        fn json(x: &impl serde::Serialize) -> Result<Value> {
            Ok(serde_json::to_value(x).expect("a result serialises to JSON"))
        }
        match &self.task {
            TaskSpec::Threshold {
                options: o,
                at_optimum: None,
            } if !o.all_modes && !o.by_relaxation => {
                json(&crate::stability::threshold(p, o.mode, None)?)
            }
            TaskSpec::Optimum {
                options: o,
                delta_above_threshold,
            } => {
                let o = OptimumOptions {
                    box_cells: None,
                    ..*o
                };
                if *delta_above_threshold {
                    json(&crate::sweep::above_threshold(p, &o)?)
                } else {
                    json(&crate::commands::optimum(p, &o)?)
                }
            }
            task => task.run(p),
        }
    }

    /// The column at `p` from the task's output `out` and the inputs.
    fn of(&self, out: &Value, inputs: &[(String, Scalar)], p: &Params) -> f64 {
        let v = value(self.column, out, inputs, p);
        match self.missing {
            Some(m) if v.is_nan() => m,
            _ => v,
        }
    }

    /// The value at a point whose task output is `out`: relative (to the
    /// reference in the box of the point's inputs, where the task chose another),
    /// absolute as asked.
    fn at(&self, out: &Value, inputs: &[(String, Scalar)], p: &Params) -> Result<f64> {
        let v = self.of(out, inputs, p);
        let v = if self.relative_to.is_empty() {
            v
        } else {
            let mut r = with(p, self.relative_to)?;
            if !inputs.is_empty() {
                r.n_cells = crate::sweep::params_of(inputs)?.n_cells;
            }
            v / self.of(&self.json(&r)?, &[], p)
        };
        Ok(if self.abs { v.abs() } else { v })
    }

    fn eval(&self, p: &Params) -> Result<f64> {
        self.at(&self.json(p)?, &[], p)
    }
}

/// `p` with these parameters set (n_cells rounded).
fn with(p: &Params, set: &BTreeMap<String, f64>) -> Result<Params> {
    let mut q = *p;
    for (k, v) in set {
        match k.as_str() {
            "n_cells" => q.n_cells = v.round().max(0.0) as usize,
            other => q.set_real(other, *v).map_err(|_| Error::InvalidParameter {
                name: "parameter",
                value: other.to_string(),
                range: format!(
                    "n_cells or one of {} (a panel's parameters)",
                    crate::params::REAL_PARAMETERS.join(", ")
                ),
            })?,
        }
    }
    q.validate()?;
    Ok(q)
}

/// The panel's sweep for a series: the whole grid, or its quick thinning.
fn grid(s: &SeriesSpec, name: &str, o: &Options) -> Result<Plan> {
    let c = o.source.sweep(name)?;
    Plan::new(match (o.quick, &s.quick_values, s.quick_all) {
        (false, _, _) => c,
        (true, Some(keep), _) => c.retain_first(|v| v.as_f64().is_some_and(|x| keep.contains(&x))),
        (true, None, true) => c.thinned_all(s.quick_every),
        (true, None, false) => c.thinned(s.quick_every),
    })
}

/// A built model series: its points and how its y is valued.
struct ModelSeries<'a> {
    label: &'a str,
    spec: &'a SeriesSpec,
    task: TaskSpec,
    pts: Points,
}

/// Runs a declared panel.
pub(crate) fn run(id: &'static str, spec: &PanelSpec, o: &Options) -> Result<PanelOutput> {
    if spec.table.is_some() {
        return super::table1::run(id, spec, o);
    }
    let mut plot = Chart::new(&spec.title, &spec.x.label, &spec.y.label);
    if spec.x.log {
        plot.x.scale = Scale::Log;
    }
    if spec.y.log {
        plot.y.scale = Scale::Log;
    }
    let mut b = Builder::new(id, plot);
    if spec.phase_regions {
        b.phase_regions();
    }
    // the sweeps, each run once however many series read it
    let mut sweeps: BTreeMap<String, (TaskSpec, Vec<Point>)> = BTreeMap::new();
    let mut models: Vec<ModelSeries> = Vec::new();
    for s in &spec.series {
        let color = PALETTE[s.color % PALETTE.len()];
        if let Some(name) = &s.sweep {
            let key = format!(
                "{}|{}|{:?}|{}",
                name.get_ref(),
                s.quick_every,
                s.quick_values,
                s.quick_all
            );
            if !sweeps.contains_key(&key) {
                let plan = grid(s, name.get_ref(), o)?;
                let pts = if s.skip_failed {
                    points_ok(&plan)
                } else {
                    points(&plan)?
                };
                let task = plan.task().clone();
                sweeps.insert(key.clone(), (task, pts));
            }
            let (task, all) = &sweeps[&key];
            let pts = model_points(s, task, all)?;
            // on a tau axis a point whose tau is zero within its error has no
            // phase: drawn (and written) apart, in the colour of no phase
            let (none, phased): (Points, Points) = pts.iter().cloned().partition(|p| {
                spec.phase_regions
                    && crate::modes::Phase::of(Some(p.1)) == crate::modes::Phase::None
            });
            let series = b.model(&s.label, &phased, color);
            if !s.legend {
                series.label = None;
            }
            if !none.is_empty() {
                let label = format!("{}: tau = 0 within its error (no phase)", s.label);
                b.model(&label, &none, render::NO_PHASE);
            }
            models.push(ModelSeries {
                label: &s.label,
                spec: s,
                task: task.clone(),
                pts,
            });
        } else if s.diagonal {
            let lim = models
                .iter()
                .flat_map(|m| &m.pts)
                .fold(0.0f64, |m, p| m.max(p.0.abs()).max(p.1.abs()))
                * 1.05;
            b.theory(&s.label, vec![(-lim, -lim), (lim, lim)], color, s.dashed);
        } else {
            let series = b.theory(&s.label, theory_curve(s)?, color, s.dashed);
            if !s.legend {
                series.label = None;
            }
        }
    }
    for br in &spec.branches {
        super::beyond::draw(&mut b, br, o)?;
    }
    for (k, rb) in spec.ring_branch.iter().enumerate() {
        super::ring_branch::draw(&mut b, rb, k, with(&Params::new(20), &rb.params)?)?;
    }
    for lb in &spec.long_box {
        super::long_box::draw(&mut b, lb, with(&Params::new(20), &lb.params)?)?;
    }
    for c in &spec.crossover {
        super::crossover::draw(&mut b, c, with(&Params::new(20), &c.params)?)?;
    }
    for c in &spec.inversion {
        super::crossover::draw_inversion(&mut b, c, with(&Params::new(20), &c.params)?)?;
    }
    let find = |label: &str| models.iter().find(|m| m.label == label).expect("checked");
    for c in &spec.compare {
        compare(&mut b, c, find(c.series.get_ref()))?;
    }
    for c in &spec.checks {
        let f = super::notes::check(c.get_ref()).expect("checked");
        b.push_check(f()?);
    }
    for r in &spec.region {
        let color = if r.color == "in_phase" {
            render::IN_PHASE
        } else {
            render::ANTI_PHASE
        };
        let polygon = match (&r.series, r.y) {
            (Some(s), _) => {
                let edge: Vec<(f64, f64)> =
                    find(s.get_ref()).pts.iter().map(|p| (p.0, p.1)).collect();
                side(&edge, &r.side)
            }
            (None, Some(y)) => {
                let (inf, far) = (
                    f64::INFINITY,
                    if r.side == "y_below" {
                        f64::NEG_INFINITY
                    } else {
                        f64::INFINITY
                    },
                );
                vec![(-inf, y), (inf, y), (inf, far), (-inf, far)]
            }
            (None, None) => unreachable!("checked"),
        };
        b.region(&r.label, polygon, color);
    }
    for n in &spec.note {
        b.note(n.x, n.y, &n.text);
    }
    let drawings: Vec<&DrawingSpec> = spec
        .drawing
        .iter()
        .filter(|d| !o.quick || d.quick)
        .collect();
    let drawn = par_map(&drawings, |d| drawing(d))?;
    let mut shapes = Vec::new();
    for (i, (title, tissue, p)) in drawn.into_iter().enumerate() {
        let m = tissue.mode_shape();
        shapes.push((i, p, m));
        b.drawing(title, tissue, &p);
    }
    if let Some(sh) = &spec.shapes {
        let pts: Points = shapes
            .iter()
            .map(|(i, p, m)| (*i as f64, m.tau.unwrap_or(0.0), *p))
            .collect();
        let series = b.model(&sh.label, &pts, PALETTE[sh.color % PALETTE.len()]);
        series.point_colors = shapes
            .iter()
            .map(|s| render::phase_color(s.2.phase))
            .collect();
        series.point_labels = shapes
            .iter()
            .map(|s| format!("{:+.2e}", s.2.tau.unwrap_or(0.0)))
            .collect();
        b.set_x_categories(shapes.iter().map(|s| shape_name(&s.1)).collect());
    }
    for t in &spec.text {
        b.explain(t);
    }
    let built: Vec<(&str, &Points)> = models.iter().map(|m| (m.label, &m.pts)).collect();
    for e in &spec.explain {
        let f = super::notes::note(e.get_ref()).expect("checked");
        b.explain(&f(&built)?);
    }
    Ok(b.finish())
}

/// The model points of a series from its sweep's points.
fn model_points(s: &SeriesSpec, task: &TaskSpec, all: &[Point]) -> Result<Points> {
    let (x, y) = (
        s.x.as_ref().expect("checked"),
        s.y.as_ref().expect("checked"),
    );
    let q = quantity(s, task, y, s.abs);
    let chosen: Vec<&Point> = all
        .iter()
        .filter(|p| s.select.iter().all(|(k, v)| p.input(k) == Some(*v)))
        .collect();
    par_map(&chosen, |p| {
        let mut params = p.params;
        if s.grid_box {
            params.n_cells = p.input("n_cells").map_or(params.n_cells, |n| n as usize);
        }
        let v = q.at(&p.value, &p.inputs, &params)?;
        Ok((value(x, &p.value, &p.inputs, &params), v, params))
    })
}

/// How a series values `column` at any parameters.
fn quantity<'a>(s: &'a SeriesSpec, task: &TaskSpec, column: &'a Column, abs: bool) -> Quantity<'a> {
    Quantity {
        task: task.clone(),
        column,
        relative_to: &s.relative_to,
        missing: s.missing,
        abs,
    }
}

/// A theory curve of a closed form over its range.
fn theory_curve(s: &SeriesSpec) -> Result<Vec<(f64, f64)>> {
    let f = forms::form(s.form.as_ref().expect("checked").get_ref()).expect("checked");
    let base = with(&Params::new(20), &s.params)?;
    let [a, b] = s.range.expect("checked");
    let [times, power] = s.scale.unwrap_or([1.0, 0.0]);
    let vary = s.vary.as_ref().map(|v| match v {
        Vary::Name(n) => (n.as_str(), 1.0),
        Vary::Power { param, power } => (param.as_str(), *power),
    });
    if let Some((name, _)) = vary {
        // the name checked once here: the curve's samples set it without failing
        base.real(name).ok_or_else(|| Error::InvalidParameter {
            name: "vary",
            value: name.to_string(),
            range: format!("one of {}", crate::params::REAL_PARAMETERS.join(", ")),
        })?;
    }
    Ok(curve(a, b, s.samples, s.log, |x| {
        let mut p = base;
        if let Some((name, pw)) = vary {
            p.set_real(name, x.powf(pw)).ok();
        }
        let y = f(&p, s.length.unwrap_or_else(|| p.theory_length())) * times * x.powf(power);
        if s.abs { y.abs() } else { y }
    }))
}

/// The polygon on one side of a model series' edge (the plane's far corners closing it).
fn side(edge: &[(f64, f64)], side: &str) -> Vec<(f64, f64)> {
    let inf = f64::INFINITY;
    let (first, last) = (edge[0], edge[edge.len() - 1]);
    type Corners = Vec<(f64, f64)>;
    let (start, end): (Corners, Corners) = match side {
        "right" => (
            vec![(first.0, -inf)],
            vec![(last.0, inf), (inf, inf), (inf, -inf)],
        ),
        "left" => (
            vec![(-inf, -inf), (first.0, -inf)],
            vec![(last.0, inf), (-inf, inf)],
        ),
        "above" => (
            vec![(-inf, first.1)],
            vec![(inf, last.1), (inf, inf), (-inf, inf)],
        ),
        _ => (
            vec![(-inf, first.1)],
            vec![(inf, last.1), (inf, -inf), (-inf, -inf)],
        ),
    };
    let mut v = start;
    v.extend(edge);
    v.extend(end);
    v
}

/// One comparison: the series' points in the range, model against the form.
fn compare(b: &mut Builder, c: &CompareSpec, m: &ModelSeries) -> Result<()> {
    let f = forms::form(c.theory.get_ref()).expect("checked");
    let pts: Points = m
        .pts
        .iter()
        .filter(|p| {
            let x = if c.abs_x { p.0.abs() } else { p.0 };
            c.x_range.is_none_or(|[lo, hi]| x >= lo && x <= hi)
        })
        .copied()
        .collect();
    let fixed = match &c.theory_at {
        Some(set) => Some(with(&Params::new(20), set)?),
        None => None,
    };
    let theory = |p: &Params| {
        let p = fixed.as_ref().unwrap_or(p);
        let t = f(p, c.length.unwrap_or_else(|| p.theory_length()));
        if c.abs { t.abs() } else { t }
    };
    let on_x = c.value == "x";
    let column = if on_x {
        m.spec.x.as_ref()
    } else {
        m.spec.y.as_ref()
    }
    .expect("checked");
    let panel: Vec<(f64, f64)> = pts
        .iter()
        .map(|(x, y, p)| {
            let v = if on_x { *x } else { *y };
            (if c.abs { v.abs() } else { v }, theory(p))
        })
        .collect();
    match (&c.path, c.tolerance) {
        (Some(path), _) => {
            let q = quantity(m.spec, &m.task, column, c.abs || m.spec.abs);
            let model = |p: &Params| q.eval(p);
            let cmp = Comparison {
                what: &c.what,
                regime: &c.regime,
                points: pts.iter().map(|p| p.2).collect(),
                model: &model,
                theory: &theory,
                floor: c.floor,
            };
            let path = forms::path(path.get_ref(), forms::neglected(&c.neglected), c.order)
                .expect("checked");
            b.compare(&cmp, &panel, &path)?;
        }
        (None, Some(tol)) => b.check(&c.what, &c.regime, &panel, c.floor, tol),
        (None, None) => unreachable!("checked"),
    }
    if let Some(text) = &c.error_model {
        b.error_model(text);
    }
    if let Some(text) = &c.known_disagreement {
        b.known_disagreement(text);
    }
    Ok(())
}

/// A relaxed shape of a drawing: its title, the tissue and its parameters.
fn drawing(d: &DrawingSpec) -> Result<(String, crate::tissue::Tissue, Params)> {
    let mut p = with(&Params::new(20), &d.params)?;
    if d.wrinkle_box && crate::theory::theory_wrinkles(&p) {
        p.n_cells = crate::stability::optimum(&p, None)?.n_opt;
    }
    let e = crate::stability::threshold(&p, 1, None)?.eps_c;
    let eps = match (d.over, d.above) {
        (Some(f), _) => f * e,
        (None, Some(a)) => e + a * e.abs().max(d.floor),
        _ => unreachable!("checked"),
    };
    let s = relaxed_shape(&p, eps)?;
    let title = match &d.label {
        Some(label) => format!(
            "{label}: relaxed at eps = {eps:.4} ({} x its eps_c = {e:.4})",
            d.over.unwrap_or(1.0)
        ),
        None => {
            let m = s.mode_shape();
            format!(
                "Delta = {}, B = {}, K = {}, N = {}, relaxed at eps = {:.4}: tau = {:.3e} ({})",
                p.delta,
                p.bm_rigidity,
                p.stroma_modulus,
                p.n_cells,
                eps,
                m.tau.unwrap_or(0.0),
                render::phase_label(m.phase)
            )
        }
    };
    Ok((title, s, p))
}

/// A short name of a shape's mechanisms, for a category axis.
fn shape_name(p: &Params) -> String {
    let mut parts = Vec::new();
    if p.bm_rigidity != 0.0 {
        parts.push(format!("B = {}", p.bm_rigidity));
    }
    if p.stroma_modulus != 0.0 {
        parts.push(format!("K = {}", p.stroma_modulus));
    }
    if p.delta != 0.0 {
        parts.push(format!("Delta = {}", p.delta));
    }
    if parts.is_empty() {
        parts.push("B = K = Delta = 0".into());
    }
    parts.join(", ")
}

/// The relaxed shape of `p` at strain `eps` (Newton from a fundamental-mode start).
fn relaxed_shape(p: &Params, eps: f64) -> Result<crate::tissue::Tissue> {
    let q = p.with_strain(eps);
    Ok(crate::continuation::relax_from_flat(&q, &crate::minimize::Settings::default())?.tissue)
}
