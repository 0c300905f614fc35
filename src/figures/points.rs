//! A panel's model points: every point of a sweep's plan evaluated (its
//! parameters, the task's JSON, the inputs), and the value of a column of the
//! panel's declaration at a point (an input, an output, a scaled one, or a
//! closed form at the point's parameters).

use super::forms;
use super::spec::Column;
use crate::error::Result;
use crate::params::Params;
use crate::sweep::{Evaluated, Plan, Scalar, evaluate};
use serde_json::Value;

/// A point of a panel's sweep: its parameters (at N_opt for an optimum), the
/// task's JSON and the inputs.
pub(crate) struct Point {
    pub params: Params,
    pub value: Value,
    pub inputs: Vec<(String, Scalar)>,
}

impl Point {
    /// A number of the task's output (None where it is null).
    pub fn num(&self, key: &str) -> Option<f64> {
        self.value.get(key).and_then(Value::as_f64)
    }

    /// An input's value.
    pub fn input(&self, name: &str) -> Option<f64> {
        self.inputs
            .iter()
            .find(|(k, _)| k == name)
            .and_then(|(_, s)| s.as_f64())
    }
}

/// Every point of `plan` by the sweep engine; the first failure is the panel's error.
pub(crate) fn points(plan: &Plan) -> Result<Vec<Point>> {
    evaluate(plan).into_iter().map(point).collect()
}

/// The points of `plan` that succeed (a panel that shows only where its quantity exists).
pub(crate) fn points_ok(plan: &Plan) -> Vec<Point> {
    evaluate(plan)
        .into_iter()
        .filter_map(|e| point(e).ok())
        .collect()
}

/// A point of the engine's output, at N_opt where the task found one.
fn point(e: Evaluated) -> Result<Point> {
    let (mut params, value) = e.result?;
    if let Some(n) = value.get("n_opt").and_then(Value::as_u64) {
        params.n_cells = n as usize;
    }
    // a Delta swept as an offset above the model's threshold: the Delta used
    if let (Some(_), Some(d)) = (
        value.get("delta_c"),
        value.get("delta_used").and_then(Value::as_f64),
    ) {
        params.delta = d;
    }
    Ok(Point {
        params,
        value,
        inputs: e.inputs,
    })
}

/// A column's value: an input, else an output (the first not null of a list);
/// NaN where there is none.
pub(crate) fn value(c: &Column, out: &Value, inputs: &[(String, Scalar)], p: &Params) -> f64 {
    let get = |name: &str| {
        inputs
            .iter()
            .find(|(k, _)| k == name)
            .and_then(|(_, s)| s.as_f64())
            .or_else(|| out.get(name).and_then(Value::as_f64))
    };
    match c {
        Column::Name(n) => get(n),
        Column::Names(v) => v.iter().find_map(|n| get(n)),
        Column::Scaled {
            column,
            times,
            power,
        } => get(column).map(|x| times * x.powf(*power)),
        Column::Form { form } => forms::form(form).map(|f| f(p, p.theory_length())),
    }
    .unwrap_or(f64::NAN)
}
