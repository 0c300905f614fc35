//! The sweep's TOML: task, fixed parameters, the grid (outer product of the
//! `[sweep]` axes, then the `[zip]` columns as one axis), the task's options
//! (as given: [`super::Plan`] reads them as the task's) and the fits. Every
//! error names the file, line, column and key.

use super::task::Task;
use crate::diagnostics::{Location, error_at, location, toml_error};
use crate::error::{Error, Result};
use crate::params::{PARAMETERS, Params, REAL_PARAMETERS, StrainReference, Stroma};
use std::collections::BTreeMap;
use std::path::Path;
use toml::{Spanned, Value};

/// The largest grid a config may describe.
pub const MAX_POINTS: usize = 1_000_000_000;

/// The largest grid whose fixed parameters are checked against every point
/// before it runs ([`Config::parse`]).
pub const CHECKED_POINTS: usize = 100_000;

type Table = BTreeMap<Spanned<String>, Spanned<Value>>;

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    task: Spanned<String>,
    #[serde(default)]
    params: Table,
    #[serde(default)]
    sweep: Table,
    #[serde(default)]
    zip: Table,
    #[serde(default)]
    options: Table,
    #[serde(default)]
    fit: Vec<RawFit>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFit {
    x: Spanned<String>,
    y: Spanned<String>,
    #[serde(default)]
    kind: Option<Spanned<String>>,
    #[serde(default)]
    by: Option<Spanned<String>>,
}

/// A fit after the sweep (`[[fit]]`): y against x over the points with status ok,
/// a straight line (`linear`) or a power law (`loglog`: the slope of log |y|
/// against log x is the exponent), one per value of the input `by` if given.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FitSpec {
    /// The column on the x axis.
    pub x: String,
    /// The column on the y axis.
    pub y: String,
    /// A power law (the slope of log |y| against log x), else a line.
    pub loglog: bool,
    /// The input whose values group the points, one fit each.
    pub by: Option<String>,
    /// Where x and y are written (their columns are checked against the task's
    /// by [`super::Plan`]).
    #[serde(skip)]
    pub at: (Location, Location),
}

/// One value of a parameter or option (a number, an integer, a string or a flag).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum Scalar {
    Int(i64),
    Float(f64),
    Str(String),
    Bool(bool),
}

impl Scalar {
    /// As it is written in a CSV cell (floats in their shortest exact form).
    pub fn cell(&self) -> String {
        match self {
            Scalar::Int(v) => v.to_string(),
            Scalar::Float(v) => v.to_string(),
            Scalar::Str(s) => s.clone(),
            Scalar::Bool(b) => b.to_string(),
        }
    }

    pub fn as_f64(&self) -> Option<f64> {
        match *self {
            Scalar::Int(v) => Some(v as f64),
            Scalar::Float(v) => Some(v),
            _ => None,
        }
    }

    /// An integer, or a float with an integer value.
    pub fn as_int(&self) -> Option<i64> {
        match *self {
            Scalar::Int(v) => Some(v),
            Scalar::Float(v) if v.fract() == 0.0 && v.abs() < 9e15 => Some(v as i64),
            _ => None,
        }
    }
}

/// One axis of the grid: a single swept name, or the zipped names varied together.
#[derive(Debug, Clone, PartialEq)]
pub struct GridAxis {
    pub names: Vec<String>,
    /// `values[k]` holds one value per name.
    pub values: Vec<Vec<Scalar>>,
}

impl GridAxis {
    /// Keeps every `every`-th value and the last.
    fn thin(&mut self, every: usize) {
        let every = every.max(1);
        let last = self.values.last().cloned();
        let mut v: Vec<Vec<Scalar>> = self.values.iter().step_by(every).cloned().collect();
        if !(self.values.len() - 1).is_multiple_of(every) {
            v.extend(last);
        }
        self.values = v;
    }
}

/// A parsed sweep configuration, its names and values checked (the task's
/// options are the plan's to check: [`super::Plan`]).
#[derive(Debug, Clone)]
pub struct Config {
    /// Where it came from (for messages).
    pub source: String,
    /// The file's text, kept for the sidecar.
    pub text: String,
    /// The task run at each point.
    pub task: Task,
    /// Fixed parameters, in the file's order.
    pub fixed: Vec<(String, Scalar)>,
    /// The grid's axes, the first the slowest.
    pub axes: Vec<GridAxis>,
    /// The task's options, in the file's order (checked by the task).
    pub options: Vec<(String, Scalar, Location)>,
    /// Fits after the sweep.
    pub fits: Vec<FitSpec>,
}

fn scalar(v: &Value) -> Option<Scalar> {
    match v {
        Value::Integer(i) => Some(Scalar::Int(*i)),
        Value::Float(f) => Some(Scalar::Float(*f)),
        Value::String(s) => Some(Scalar::Str(s.clone())),
        Value::Boolean(b) => Some(Scalar::Bool(*b)),
        _ => None,
    }
}

/// An axis's values: an array, or { linspace = [a, b, n] } / { logspace = [a, b, n] }.
fn axis_values(v: &Value) -> std::result::Result<Vec<Scalar>, String> {
    match v {
        Value::Array(a) if !a.is_empty() => a
            .iter()
            .map(|x| scalar(x).ok_or_else(|| format!("{x} is not a number, string or flag")))
            .collect(),
        Value::Array(_) => Err("an empty list of values".into()),
        Value::Table(t) if t.len() == 1 => {
            let (kind, spec) = t.iter().next().expect("one entry");
            let nums: Option<Vec<f64>> = spec
                .as_array()
                .map(|a| a.iter().filter_map(|x| scalar(x)?.as_f64()).collect());
            let (a, b, n) = match nums.as_deref() {
                Some(&[a, b, n]) if n >= 1.0 && n.fract() == 0.0 && n <= 1e7 => (a, b, n as usize),
                _ => return Err(format!("{kind} takes [start, stop, count >= 1]")),
            };
            let t = |k: usize| {
                if n == 1 {
                    0.0
                } else {
                    k as f64 / (n - 1) as f64
                }
            };
            match kind.as_str() {
                "linspace" => Ok((0..n)
                    .map(|k| {
                        if k == n - 1 && n > 1 {
                            b
                        } else {
                            a + (b - a) * t(k)
                        }
                    })
                    .map(Scalar::Float)
                    .collect()),
                // decades by powers of ten, the ends exactly as written
                "logspace" if a > 0.0 && b > 0.0 => Ok((0..n)
                    .map(|k| match k {
                        0 => a,
                        _ if k == n - 1 => b,
                        _ => 10f64.powf(a.log10() + (b.log10() - a.log10()) * t(k)),
                    })
                    .map(Scalar::Float)
                    .collect()),
                "logspace" => Err("logspace takes positive start and stop".into()),
                other => Err(format!("'{other}': expected linspace or logspace")),
            }
        }
        _ => Err(
            "expected a list of values, { linspace = [a, b, n] } or { logspace = [a, b, n] }"
                .into(),
        ),
    }
}

/// Entries of a table in the file's order.
fn ordered(t: &Table) -> Vec<(&Spanned<String>, &Spanned<Value>)> {
    let mut v: Vec<_> = t.iter().collect();
    v.sort_by_key(|(k, _)| k.span().start);
    v
}

impl Config {
    /// Reads and parses a config file.
    pub fn from_file(path: &Path) -> Result<Config> {
        let text = crate::files::read_to_string(path)?;
        Config::parse(&text, &path.display().to_string())
    }

    /// Parses the text of a config; `source` names it in messages. Its names
    /// and values are checked here, its task's options by [`super::Plan::new`].
    ///
    /// ```
    /// let c = epiflex::sweep::Config::parse(
    ///     "task = \"threshold\"\n[sweep]\ndelta = [0.0, 1.0]\nn_cells = [20, 30]\n", "inline").unwrap();
    /// assert_eq!(c.len(), 4);
    /// let e = epiflex::sweep::Config::parse("task = \"threshold\"\n[sweep]\ndelat = [0.0]\n", "inline");
    /// assert!(e.unwrap_err().to_string().contains("inline:3:1"));
    /// ```
    pub fn parse(text: &str, source: &str) -> Result<Config> {
        let raw: Raw = toml::from_str(text).map_err(|e| toml_error(&e, source, text))?;
        let err = |s: &Spanned<String>, msg: String| {
            error_at(source, text, s.span().start, s.get_ref(), msg)
        };
        let name = raw.task.get_ref();
        let task = Task::from_name(name).ok_or_else(|| {
            error_at(
                source,
                text,
                raw.task.span().start,
                "task",
                format!("'{name}' is not a task: expected one of {}", Task::names()),
            )
        })?;
        let not_param = |k: &Spanned<String>| {
            err(
                k,
                format!(
                    "'{}' is not a parameter: expected one of {}",
                    k.get_ref(),
                    PARAMETERS.join(", ")
                ),
            )
        };
        let mut seen: Vec<String> = Vec::new();
        let mut once = |k: &Spanned<String>| -> Result<()> {
            if !PARAMETERS.contains(&k.get_ref().as_str()) {
                return Err(not_param(k));
            }
            if seen.contains(k.get_ref()) {
                return Err(err(
                    k,
                    "given twice (fixed, swept or zipped: one of them)".into(),
                ));
            }
            seen.push(k.get_ref().clone());
            Ok(())
        };
        let one = |k: &Spanned<String>, v: &Spanned<Value>, msg: &str| {
            scalar(v.get_ref())
                .ok_or_else(|| error_at(source, text, v.span().start, k.get_ref(), msg.into()))
        };
        let mut fixed = Vec::new();
        let mut fixed_at = Vec::new();
        for (k, v) in ordered(&raw.params) {
            once(k)?;
            let s = one(k, v, "expected one value (a list belongs in [sweep])")?;
            fixed.push((k.get_ref().clone(), s));
            fixed_at.push((k.get_ref().clone(), v.span().start));
        }
        let mut axes = Vec::new();
        for (k, v) in ordered(&raw.sweep) {
            once(k)?;
            let values = axis_values(v.get_ref())
                .map_err(|m| error_at(source, text, v.span().start, k.get_ref(), m))?;
            axes.push(GridAxis {
                names: vec![k.get_ref().clone()],
                values: values.into_iter().map(|s| vec![s]).collect(),
            });
        }
        let mut zip = GridAxis {
            names: Vec::new(),
            values: Vec::new(),
        };
        for (k, v) in ordered(&raw.zip) {
            once(k)?;
            let values = axis_values(v.get_ref())
                .map_err(|m| error_at(source, text, v.span().start, k.get_ref(), m))?;
            if !zip.names.is_empty() && values.len() != zip.values.len() {
                return Err(err(
                    k,
                    format!(
                        "{} values, but {} has {}: zipped columns have equal lengths",
                        values.len(),
                        zip.names[0],
                        zip.values.len()
                    ),
                ));
            }
            if zip.names.is_empty() {
                zip.values = values.into_iter().map(|s| vec![s]).collect();
            } else {
                for (row, s) in zip.values.iter_mut().zip(values) {
                    row.push(s);
                }
            }
            zip.names.push(k.get_ref().clone());
        }
        if !zip.names.is_empty() {
            axes.push(zip);
        }
        // the grid's size, checked (the product of the axes must not overflow)
        let mut size: usize = 1;
        for a in &axes {
            size = size.checked_mul(a.values.len()).filter(|&n| n <= MAX_POINTS).ok_or_else(|| {
                error_at(
                    source,
                    text,
                    0,
                    "sweep",
                    format!("the grid has more than {MAX_POINTS} points: split it into several sweeps"),
                )
            })?;
        }
        let mut options = Vec::new();
        for (k, v) in ordered(&raw.options) {
            let s = one(k, v, "expected one value")?;
            options.push((k.get_ref().clone(), s, location(text, k.span().start)));
        }
        let c = Config {
            source: source.into(),
            text: text.into(),
            task,
            fixed,
            axes,
            options,
            fits: Vec::new(),
        };
        let mut fits = Vec::new();
        for f in &raw.fit {
            let loglog = match &f.kind {
                None => true,
                Some(k) if k.get_ref() == "loglog" => true,
                Some(k) if k.get_ref() == "linear" => false,
                Some(k) => {
                    return Err(error_at(
                        source,
                        text,
                        k.span().start,
                        "kind",
                        format!("'{}': expected loglog or linear", k.get_ref()),
                    ));
                }
            };
            let by = match &f.by {
                Some(b) if c.input_names().contains(b.get_ref()) => Some(b.get_ref().clone()),
                Some(b) => {
                    return Err(error_at(
                        source,
                        text,
                        b.span().start,
                        "by",
                        format!("'{}' is not an input of this sweep", b.get_ref()),
                    ));
                }
                None => None,
            };
            fits.push(FitSpec {
                x: f.x.get_ref().clone(),
                y: f.y.get_ref().clone(),
                loglog,
                by,
                at: (
                    location(text, f.x.span().start),
                    location(text, f.y.span().start),
                ),
            });
        }
        let c = Config { fits, ..c };
        c.fixed_parameters_valid_somewhere(&fixed_at)?;
        Ok(c)
    }

    /// A fixed parameter out of range at every point of the grid makes every
    /// point fail: a config error at its key, before any point runs. The grid
    /// is scanned until a point's parameters validate (the first, in a sound
    /// sweep); grids over [`CHECKED_POINTS`] points are not scanned, their points
    /// failing one by one as a swept value out of range does.
    fn fixed_parameters_valid_somewhere(&self, fixed_at: &[(String, usize)]) -> Result<()> {
        if self.fixed.is_empty() || self.len() > CHECKED_POINTS {
            return Ok(());
        }
        let mut first = None;
        for i in 0..self.len() {
            match params_of(&self.point(i)) {
                Ok(_) => return Ok(()),
                Err(e) => {
                    first.get_or_insert(e);
                }
            }
        }
        match first {
            Some(Error::InvalidParameter { name, value, range }) => {
                match fixed_at.iter().find(|(k, _)| k == name) {
                    Some((k, at)) => Err(error_at(
                        &self.source,
                        &self.text,
                        *at,
                        k,
                        format!(
                            "{k} = {value} is out of range at every point of the sweep: allowed {range}"
                        ),
                    )),
                    None => Ok(()),
                }
            }
            _ => Ok(()),
        }
    }

    /// The grid with only every `every`-th value of its first axis, and its last
    /// (a quick run of a figure).
    pub fn thinned(&self, every: usize) -> Config {
        let mut c = self.clone();
        if let Some(a) = c.axes.first_mut() {
            a.thin(every);
        }
        c
    }

    /// The grid with every `every`-th value of each axis (and each axis's last).
    pub fn thinned_all(&self, every: usize) -> Config {
        let mut c = self.clone();
        c.axes.iter_mut().for_each(|a| a.thin(every));
        c
    }

    /// The config with option `name` set to `value` (a panel's quick variant).
    pub fn with_option(&self, name: &str, value: Scalar) -> Config {
        let mut c = self.clone();
        match c.options.iter_mut().find(|(k, _, _)| k == name) {
            Some(o) => o.1 = value,
            None => c
                .options
                .push((name.into(), value, Location { line: 0, column: 0 })),
        }
        c
    }

    /// The grid with only the values of its first axis that `keep` accepts.
    pub fn retain_first(&self, keep: impl Fn(&Scalar) -> bool) -> Config {
        let mut c = self.clone();
        if let Some(a) = c.axes.first_mut() {
            a.values.retain(|v| keep(&v[0]));
        }
        c
    }

    /// Number of points of the grid.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Whether the grid is empty (never: every axis has a value).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The names of the inputs (fixed, then swept), the CSV's input columns.
    pub fn input_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.fixed.iter().map(|(k, _)| k.clone()).collect();
        for a in &self.axes {
            v.extend(a.names.iter().cloned());
        }
        v
    }

    /// The inputs of point `index` of the canonical enumeration (mixed radix,
    /// the first axis slowest), in the order of [`Config::input_names`].
    pub fn point(&self, index: usize) -> Vec<(String, Scalar)> {
        let mut v = self.fixed.clone();
        let mut rest = index;
        let mut digits = vec![0; self.axes.len()];
        for (d, a) in digits.iter_mut().zip(&self.axes).rev() {
            *d = rest % a.values.len();
            rest /= a.values.len();
        }
        for (a, &d) in self.axes.iter().zip(&digits) {
            for (name, s) in a.names.iter().zip(&a.values[d]) {
                v.push((name.clone(), s.clone()));
            }
        }
        v
    }
}

/// The parameters of one point: the CLI's defaults (N = 20), the inputs set and
/// the result validated.
pub fn params_of(inputs: &[(String, Scalar)]) -> Result<Params> {
    let mut p = Params::new(20);
    let (mut model, mut depth, mut poisson) = (None, None, None);
    let bad = |name: &str, s: &Scalar, range: &str| Error::InvalidParameter {
        name: PARAMETERS
            .iter()
            .find(|&&n| n == name)
            .copied()
            .unwrap_or("parameter"),
        value: s.cell(),
        range: range.into(),
    };
    for (name, s) in inputs {
        let num = || s.as_f64().ok_or_else(|| bad(name, s, "a number"));
        match name.as_str() {
            n if REAL_PARAMETERS.contains(&n) => p.set_real(n, num()?)?,
            "n_cells" => {
                let n = s.as_int().filter(|&n| n >= 3).ok_or_else(|| {
                    bad(
                        name,
                        s,
                        &format!("integer 3 <= n_cells <= {}", crate::params::MAX_CELLS),
                    )
                })?;
                p.n_cells = usize::try_from(n).unwrap_or(usize::MAX);
            }
            "strain_reference" => {
                p.reference = match s {
                    Scalar::Str(v) if v == "stress-free" => StrainReference::StressFree,
                    Scalar::Str(v) if v == "paper" => StrainReference::Paper,
                    _ => return Err(bad(name, s, "stress-free or paper")),
                }
            }
            "stroma_model" => match s {
                Scalar::Str(v) => model = Some(v.clone()),
                _ => return Err(bad(name, s, "winkler, half-space, layer, bed or fluid")),
            },
            "stroma_depth" => depth = Some(num()?),
            "stroma_poisson" => poisson = Some(num()?),
            _ => return Err(bad(name, s, "a parameter name")),
        }
    }
    p.stroma = Stroma::from_parts(model.as_deref().unwrap_or("winkler"), depth, poisson)?;
    p.validate()?;
    Ok(p)
}
