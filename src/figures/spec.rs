//! A panel declared as data (`figures/panels/ID.toml`): its chart, its series
//! (model points from a shipped sweep, theory curves from a named closed form),
//! its comparisons with their error models or tolerances, its regions, notes and
//! drawings. [`super::engine`] runs it.
//!
//! ```toml
//! title = "Fig 4A: thickness modulation vs B"
//! x = { label = "B" }
//! y = { label = "tau" }
//! phase_regions = true
//!
//! [[series]]
//! label = "vertex model"
//! sweep = "4a"                # figures/4a.toml
//! x = "bm_rigidity"           # an input or an output column
//! y = "tau"                   # an output column (a list: the first not null)
//!
//! [[series]]
//! label = "theory tau^[B]"
//! form = "tau_b"              # a closed form (figures/forms.rs)
//! vary = "bm_rigidity"        # the parameter the curve's x sets
//! range = [0.0, 1.0]
//! length = 20.0               # L of the forms that take it
//!
//! [[compare]]
//! what = "tau vs tau^[B]"
//! regime = "K = Delta = 0, buckling, L = 20"
//! series = "vertex model"
//! theory = "tau_b"
//! path = "longer"             # the error model's path (tolerance from it)
//! neglected = "buckling"
//! ```

use super::configs::Source;
use super::{forms, notes};
use crate::error::{Error, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

/// A panel.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PanelSpec {
    pub title: String,
    pub x: AxisSpec,
    pub y: AxisSpec,
    /// Shade tau > 0 and tau < 0.
    #[serde(default)]
    pub phase_regions: bool,
    #[serde(default)]
    pub series: Vec<SeriesSpec>,
    #[serde(default)]
    pub compare: Vec<CompareSpec>,
    #[serde(default)]
    pub region: Vec<RegionSpec>,
    #[serde(default)]
    pub note: Vec<NoteSpec>,
    #[serde(default)]
    pub drawing: Vec<DrawingSpec>,
    /// The drawings' tau as a series on a category axis (Fig 3C).
    #[serde(default)]
    pub shapes: Option<ShapesSpec>,
    /// Computed explanations under the panel, by name (figures/notes.rs).
    #[serde(default)]
    pub explain: Vec<Spanned<String>>,
    /// A table of fitted exponents instead of series (Table 1).
    pub table: Option<TableSpec>,
    /// Series of the branches of a `branch` sweep, one per point.
    #[serde(default)]
    pub branches: Vec<BranchesSpec>,
    /// A ring's branch from its threshold, with its shapes.
    #[serde(default)]
    pub ring_branch: Vec<RingBranchSpec>,
    /// A long box far past threshold: periodic wrinkles against a localised fold.
    #[serde(default)]
    pub long_box: Vec<LongBoxSpec>,
    /// Table 1's exponents across the elastocapillary crossover.
    #[serde(default)]
    pub crossover: Vec<CrossoverSpec>,
    /// The phase inversion Delta_i across the elastocapillary crossover.
    #[serde(default)]
    pub inversion: Vec<InversionSpec>,
    /// Computed checks by name (figures/notes.rs).
    #[serde(default)]
    pub checks: Vec<Spanned<String>>,
    /// Explanations under the panel, as they are.
    #[serde(default)]
    pub text: Vec<String>,
}

/// The branches of a `branch` sweep: their amplitude or their load against
/// (eps - eps_c) / |eps_c|, with the check at each branch's start.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BranchesSpec {
    pub sweep: Spanned<String>,
    /// amplitude | load
    pub show: String,
    /// The sweep's options in quick runs.
    #[serde(default)]
    pub quick_options: BTreeMap<String, f64>,
    pub tolerance: f64,
    pub regime: String,
    pub error_model: String,
}

/// A ring's branch (`branch --geometry ring`): |Y_n| against the control's
/// distance past the threshold, its shapes, and the check that |Y_n|^2 starts
/// linearly from zero there (a continuous, supercritical onset).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RingBranchSpec {
    pub label: String,
    /// The cells' parameters (the CLI's defaults, N = 20, otherwise).
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
    /// "inside" (default) or "outside".
    #[serde(default)]
    pub apical: Option<String>,
    #[serde(default)]
    pub environment_stiffness: f64,
    /// "pressure" | "strain"
    pub control: String,
    /// The end at c_c + span |c_c| past the threshold.
    pub span: f64,
    #[serde(default = "ten")]
    pub points: usize,
    /// Shapes drawn, evenly spaced along the branch.
    #[serde(default = "three")]
    pub shapes: usize,
    pub tolerance: f64,
    pub regime: String,
    pub error_model: String,
}

fn ten() -> usize {
    10
}

/// A long box of `wavelengths` periodic wrinkles of `cells` each on a local
/// foundation, against the fold of Diamant & Witten seeded at each excess
/// length of `deltas`: the load (`show = "load"`) or the envelope
/// (`"amplitude"`) against the strain, the states drawn, and the check of the
/// folds' load against P_c - K Delta^2 / 16.
/// Table 1's exponents fitted on the model at several bulk moduli
/// (figures/crossover.rs), from the epithelium's column to the plate's.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CrossoverSpec {
    /// The cells' parameters (the CLI's defaults otherwise).
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
    /// Which rows: those fitted against any of "L", "h", "K".
    pub against: Vec<String>,
    /// The bulk moduli E, increasing (the x axis is E h / Gamma_l = h / xi).
    pub young_moduli: Vec<f64>,
    /// At the smallest E, against the epithelium's exponents.
    pub tolerance_epithelium: f64,
    /// At the largest E, against the plate's.
    pub tolerance_plate: f64,
    pub regime: String,
    pub error_model: String,
}

/// Where the optimum's tau changes sign in Delta, at several bulk moduli
/// (figures/crossover.rs).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InversionSpec {
    /// The cells' parameters (the CLI's defaults otherwise; K > 0).
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
    /// The bulk moduli E, increasing.
    pub young_moduli: Vec<f64>,
    /// Where Delta_i is looked for.
    pub delta_range: [f64; 2],
    /// Delta_i at the smallest E against the paper's.
    pub tolerance: f64,
    pub regime: String,
    pub error_model: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LongBoxSpec {
    /// The cells' parameters (the CLI's defaults otherwise; N is set here).
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
    /// "fluid" or "bed".
    pub stroma: String,
    /// Cells of one wavelength of the periodic state.
    pub cells: usize,
    /// Wavelengths in the box.
    pub wavelengths: usize,
    /// Excess lengths of the seeded folds, in sqrt(A0).
    pub deltas: Vec<f64>,
    /// load | amplitude
    pub show: String,
    pub tolerance: f64,
    pub regime: String,
    pub error_model: String,
}

/// Exponents fitted to sweeps: one row each, fitted at `fit_at` and again at
/// `compliance_at` (the shift between them is the area compliance's share).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TableSpec {
    pub fit_at: BTreeMap<String, f64>,
    pub compliance_at: BTreeMap<String, f64>,
    pub row: Vec<RowSpec>,
}

/// A row: log |y| against log x of a sweep's points, beside the exponents of the
/// paper and of solid plates.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RowSpec {
    pub quantity: String,
    pub against: String,
    pub regime: String,
    pub sweep: Spanned<String>,
    pub x: Column,
    pub y: Column,
    /// The paper's exponent ("1/3", "-2").
    pub paper: String,
    pub plate: String,
    pub supported_plate: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AxisSpec {
    pub label: String,
    #[serde(default)]
    pub log: bool,
}

/// A column of a sweep's output, or an input, as a plotted value.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub(crate) enum Column {
    /// The first of these columns that is not null.
    Names(Vec<String>),
    Name(String),
    /// times * column^power.
    Scaled {
        column: String,
        #[serde(default = "one")]
        times: f64,
        #[serde(default = "one")]
        power: f64,
    },
    /// A closed form at the point's parameters.
    Form {
        form: String,
    },
}

fn one() -> f64 {
    1.0
}

fn three() -> usize {
    3
}

/// One series: model points when `sweep` is given, a theory curve when `form` is.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SeriesSpec {
    pub label: String,
    /// Palette index.
    #[serde(default)]
    pub color: usize,
    /// Kept out of the legend (a second branch of a curve).
    #[serde(default = "yes")]
    pub legend: bool,
    // model points
    pub sweep: Option<Spanned<String>>,
    pub x: Option<Column>,
    pub y: Option<Column>,
    /// Only the points whose inputs have these values.
    #[serde(default)]
    pub select: BTreeMap<String, f64>,
    /// y divided by the same quantity at the point with these parameters.
    #[serde(default)]
    pub relative_to: BTreeMap<String, f64>,
    /// The value where the column is null (tau of a flat mode).
    pub missing: Option<f64>,
    /// The grid's N as the points' box, not the optimum's N_opt.
    #[serde(default)]
    pub grid_box: bool,
    /// Points that fail are left out (the panel shows where its quantity exists).
    #[serde(default)]
    pub skip_failed: bool,
    /// Quick runs: every n-th value of the first axis (and the last)...
    #[serde(default = "three")]
    pub quick_every: usize,
    /// ... or of every axis ...
    #[serde(default)]
    pub quick_all: bool,
    /// ... or these values of the first axis.
    pub quick_values: Option<Vec<f64>>,
    // theory curves
    pub form: Option<Spanned<String>>,
    /// The parameter set by the curve's x (none: the form does not depend on x).
    pub vary: Option<Vary>,
    pub range: Option<[f64; 2]>,
    #[serde(default = "fifty")]
    pub samples: usize,
    /// Log-spaced samples.
    #[serde(default)]
    pub log: bool,
    /// The curve's parameters (the CLI's defaults, N = 20, otherwise).
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
    /// L of the forms that take one (else the parameters' own).
    pub length: Option<f64>,
    /// y multiplied by times * x^power.
    pub scale: Option<[f64; 2]>,
    #[serde(default)]
    pub dashed: bool,
    /// The line y = x over the model points (a scatter of model vs theory).
    #[serde(default)]
    pub diagonal: bool,
    /// |y|, for model points and curves alike.
    #[serde(default)]
    pub abs: bool,
}

fn yes() -> bool {
    true
}

fn fifty() -> usize {
    50
}

/// The parameter a curve's x sets: `name` = x^power.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub(crate) enum Vary {
    Name(String),
    Power {
        param: String,
        #[serde(default = "one")]
        power: f64,
    },
}

/// A comparison of a model series with a closed form.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CompareSpec {
    pub what: String,
    pub regime: String,
    /// The label of a model series.
    pub series: Spanned<String>,
    /// A closed form, at each point's parameters.
    pub theory: Spanned<String>,
    /// Which coordinate of the series is the model's value.
    #[serde(default = "y_axis")]
    pub value: String,
    /// Only the points with x (|x| when `abs_x`) in this range.
    pub x_range: Option<[f64; 2]>,
    #[serde(default)]
    pub abs_x: bool,
    /// Compare |model| with |theory|.
    #[serde(default)]
    pub abs: bool,
    /// Floor of the relative deviation, relative to the largest |theory|.
    #[serde(default)]
    pub floor: f64,
    /// The error model: a path toward the theory's regime ...
    pub path: Option<Spanned<String>>,
    pub order: Option<f64>,
    #[serde(default)]
    pub neglected: String,
    /// ... or a stated tolerance with its reason.
    pub tolerance: Option<f64>,
    /// The theory at the CLI's defaults with these values instead of the point's.
    pub theory_at: Option<BTreeMap<String, f64>>,
    pub length: Option<f64>,
    pub error_model: Option<String>,
    pub known_disagreement: Option<String>,
}

fn y_axis() -> String {
    "y".into()
}

/// A shaded side of a model series, or of a level y.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RegionSpec {
    pub label: String,
    /// left | right | above | below of the series; y_below | y_above of the level y
    pub side: String,
    pub series: Option<Spanned<String>>,
    pub y: Option<f64>,
    /// in_phase | anti_phase
    pub color: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NoteSpec {
    pub x: f64,
    pub y: f64,
    pub text: String,
}

/// A relaxed shape above its threshold eps_c: at `over` x eps_c, or at
/// eps_c + above * max(|eps_c|, floor).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DrawingSpec {
    /// Named in the title; without one the title lists the parameters.
    pub label: Option<String>,
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
    pub over: Option<f64>,
    pub above: Option<f64>,
    #[serde(default = "floor_default")]
    pub floor: f64,
    /// In the box of N_opt where the theory predicts wrinkles.
    #[serde(default)]
    pub wrinkle_box: bool,
    /// Drawn in quick runs too.
    #[serde(default = "yes")]
    pub quick: bool,
}

fn floor_default() -> f64 {
    0.003
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ShapesSpec {
    pub label: String,
    #[serde(default)]
    pub color: usize,
}

/// A config error at a span of the panel's file.
fn at(source: &str, text: &str, offset: usize, key: &str, msg: String) -> Error {
    crate::diagnostics::error_at(source, text, offset, key, msg)
}

impl PanelSpec {
    /// The declared panel `id` of `src` (its id as the built-in list holds it),
    /// parsed and checked; None for an id that is not a panel.
    pub(crate) fn load(src: &Source, id: &str) -> Option<(&'static str, Result<PanelSpec>)> {
        let (id, file) = src.panel_text(id)?;
        Some((
            id,
            file.and_then(|(text, name)| PanelSpec::parse(&text, &name, src)),
        ))
    }

    /// Parses and checks a panel config (`source` names it in messages), its
    /// sweeps those of `src`.
    pub(crate) fn parse(text: &str, source: &str, src: &Source) -> Result<PanelSpec> {
        let spec: PanelSpec =
            toml::from_str(text).map_err(|e| crate::diagnostics::toml_error(&e, source, text))?;
        spec.check(text, source, src)?;
        Ok(spec)
    }

    fn check(&self, text: &str, source: &str, src: &Source) -> Result<()> {
        let err = |s: &Spanned<String>, key: &str, msg: String| {
            at(source, text, s.span().start, key, msg)
        };
        // a shipped sweep, and the columns read from it
        let sweep_columns =
            |sw: &Spanned<String>, cols: [(&str, Option<&Column>); 2]| -> Result<()> {
                let c = src.sweep(sw.get_ref()).map_err(|_| {
                    err(
                        sw,
                        "sweep",
                        format!(
                            "no shipped sweep {}: expected one of {}",
                            sw.get_ref(),
                            super::configs::shipped().join(", ")
                        ),
                    )
                })?;
                let columns = crate::sweep::Plan::new(c)?.header();
                for (key, col) in cols {
                    let Some(col) = col else { continue };
                    for name in col.names() {
                        if !columns.iter().any(|c| c == name) {
                            return Err(err(
                                sw,
                                key,
                                format!("{name} is not a column of sweep {}", sw.get_ref()),
                            ));
                        }
                    }
                    if let Column::Form { form } = col {
                        forms::form(form)
                            .ok_or_else(|| err(sw, "form", format!("no closed form {form}")))?;
                    }
                }
                Ok(())
            };
        let mut labels = Vec::new();
        for s in &self.series {
            match (&s.sweep, &s.form, s.diagonal) {
                (Some(sw), None, false) => {
                    sweep_columns(sw, [("x", s.x.as_ref()), ("y", s.y.as_ref())])?;
                    if s.x.is_none() || s.y.is_none() {
                        return Err(err(sw, "x/y", format!("series {}: give x and y", s.label)));
                    }
                    labels.push(s.label.clone());
                }
                (None, Some(f), false) => {
                    if forms::form(f.get_ref()).is_none() {
                        return Err(err(
                            f,
                            "form",
                            format!(
                                "no closed form {}: expected one of {}",
                                f.get_ref(),
                                forms::form_names()
                            ),
                        ));
                    }
                    if s.range.is_none() {
                        return Err(err(f, "range", format!("curve {}: give range", s.label)));
                    }
                }
                (None, None, true) => {}
                _ => {
                    return Err(at(
                        source,
                        text,
                        0,
                        "series",
                        format!(
                            "series {}: give one of sweep (model points), form (a curve) or diagonal",
                            s.label
                        ),
                    ));
                }
            }
        }
        let known = |s: &Spanned<String>, key: &str| {
            if labels.contains(s.get_ref()) {
                Ok(())
            } else {
                Err(err(
                    s,
                    key,
                    format!("no model series labelled {}", s.get_ref()),
                ))
            }
        };
        for c in &self.compare {
            known(&c.series, "series")?;
            if forms::form(c.theory.get_ref()).is_none() {
                return Err(err(
                    &c.theory,
                    "theory",
                    format!(
                        "no closed form {}: expected one of {}",
                        c.theory.get_ref(),
                        forms::form_names()
                    ),
                ));
            }
            match (&c.path, c.tolerance) {
                (Some(p), None) if forms::path(p.get_ref(), "", None).is_some() => {}
                (Some(p), None) => {
                    return Err(err(
                        p,
                        "path",
                        format!(
                            "no path {}: expected one of {}",
                            p.get_ref(),
                            forms::PATHS.join(", ")
                        ),
                    ));
                }
                (None, Some(_)) => {}
                _ => {
                    return Err(err(
                        &c.series,
                        "path",
                        format!(
                            "comparison {}: give path (an error model) or tolerance, one of them",
                            c.what
                        ),
                    ));
                }
            }
            if c.value != "x" && c.value != "y" {
                return Err(err(
                    &c.series,
                    "value",
                    format!("value = {}: expected x or y", c.value),
                ));
            }
        }
        for r in &self.region {
            let ok = match (&r.series, r.y) {
                (Some(s), None) => {
                    known(s, "series")?;
                    ["left", "right", "above", "below"].contains(&r.side.as_str())
                }
                (None, Some(_)) => ["y_below", "y_above"].contains(&r.side.as_str()),
                _ => false,
            };
            if !ok || !["in_phase", "anti_phase"].contains(&r.color.as_str()) {
                return Err(at(
                    source,
                    text,
                    0,
                    "region",
                    format!(
                        "region {}: side left, right, above or below with a series, or y_below or \
                         y_above with a level y; color in_phase or anti_phase",
                        r.label
                    ),
                ));
            }
        }
        for b in &self.branches {
            sweep_columns(&b.sweep, [("x", None), ("y", None)])?;
            if b.show != "amplitude" && b.show != "load" {
                return Err(err(
                    &b.sweep,
                    "show",
                    format!("show = {}: expected amplitude or load", b.show),
                ));
            }
        }
        // names of computations in figures/notes.rs
        for (items, key, what, names) in [
            (&self.explain, "explain", "explanation", notes::names()),
            (&self.checks, "checks", "check", notes::check_names()),
        ] {
            for e in items {
                let known = match key {
                    "explain" => notes::note(e.get_ref()).is_some(),
                    _ => notes::check(e.get_ref()).is_some(),
                };
                if !known {
                    return Err(err(
                        e,
                        key,
                        format!("no {what} {}: expected one of {names}", e.get_ref()),
                    ));
                }
            }
        }
        if let Some(t) = &self.table {
            for r in &t.row {
                sweep_columns(&r.sweep, [("x", Some(&r.x)), ("y", Some(&r.y))])?;
                let num = |t: &str| match t.split_once('/') {
                    Some((a, b)) => {
                        a.trim().parse::<f64>().is_ok() && b.trim().parse::<f64>().is_ok()
                    }
                    None => t.trim().parse::<f64>().is_ok(),
                };
                if !num(&r.paper) {
                    return Err(err(
                        &r.sweep,
                        "paper",
                        format!("paper = {}: an exponent, e.g. 1/3 or -2", r.paper),
                    ));
                }
            }
        }
        for d in &self.drawing {
            if d.over.is_some() == d.above.is_some() {
                return Err(at(
                    source,
                    text,
                    0,
                    "drawing",
                    "a drawing takes over or above, one of them".into(),
                ));
            }
        }
        Ok(())
    }
}

impl Column {
    /// The sweep columns it reads.
    pub(crate) fn names(&self) -> Vec<&str> {
        match self {
            Column::Names(v) => v.iter().map(String::as_str).collect(),
            Column::Name(n) => vec![n.as_str()],
            Column::Scaled { column, .. } => vec![column.as_str()],
            Column::Form { .. } => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"title = "t"
x = { label = "B" }
y = { label = "tau" }

[[series]]
label = "model"
sweep = "4a"
x = "bm_rigidity"
y = "tau"

[[compare]]
what = "tau vs tau^[B]"
regime = "r"
series = "model"
theory = "tau_b"
path = "longer"
"#;

    fn error(text: &str) -> String {
        PanelSpec::parse(text, "p.toml", &Source::BuiltIn)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn every_built_in_panel_parses_and_checks() {
        for id in crate::figures::PANELS {
            let (_, spec) = PanelSpec::load(&Source::BuiltIn, id).expect("a panel");
            spec.unwrap_or_else(|e| panic!("{id}: {e}"));
        }
        assert!(PanelSpec::load(&Source::BuiltIn, "9z").is_none());
    }

    #[test]
    fn a_good_panel_parses() {
        let s = PanelSpec::parse(GOOD, "p.toml", &Source::BuiltIn).unwrap();
        assert_eq!(s.series.len(), 1);
        assert_eq!(s.compare[0].theory.get_ref(), "tau_b");
    }

    #[test]
    fn each_error_names_the_line_and_the_key() {
        let cases = [
            // (replace, with, line, key, words the message has)
            (
                "y = \"tau\"",
                "y = \"tau\"\ncolour = 2",
                10,
                "colour",
                "unknown field",
            ),
            (
                "theory = \"tau_b\"",
                "theory = \"tau_bb\"",
                15,
                "theory",
                "no closed form tau_bb",
            ),
            (
                "series = \"model\"",
                "series = \"modl\"",
                14,
                "series",
                "no model series labelled modl",
            ),
            (
                "sweep = \"4a\"",
                "sweep = \"4z\"",
                7,
                "sweep",
                "no shipped sweep 4z",
            ),
            (
                "y = \"tau\"",
                "y = \"tau_c\"",
                7,
                "y",
                "tau_c is not a column of sweep 4a",
            ),
            (
                "path = \"longer\"",
                "path = \"long\"",
                16,
                "path",
                "no path long",
            ),
            (
                "path = \"longer\"",
                "floor = 0.1",
                14,
                "path",
                "give path (an error model) or tolerance",
            ),
            ("title = \"t\"", "title = 3", 1, "title", "invalid type"),
            (
                "y = { label = \"tau\" }",
                "y = { label = \"tau\", log = 1 }",
                3,
                "y",
                "invalid type",
            ),
        ];
        for (from, to, line, key, words) in cases {
            assert!(GOOD.contains(from));
            let e = error(&GOOD.replacen(from, to, 1));
            assert!(e.contains(&format!("p.toml:{line}:")), "{e}");
            assert!(e.contains(&format!("key '{key}'")), "{e}");
            assert!(e.contains(words), "{e}");
        }
    }
}
