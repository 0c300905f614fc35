//! The `boundary` task: where an output of another task changes value along one
//! parameter (Fig 2C's buckling/wrinkling line is the root in Delta of a change
//! of `regime`, per B), by bisection to a tolerance.
//!
//! ```toml
//! task = "boundary"
//! [sweep]
//! bm_rigidity = [0.0, 0.5]
//! [options]
//! of = "optimum"        # threshold | optimum | theory
//! column = "regime"     # an output column of that task
//! test = "value"        # or "sign": where a number changes sign
//! along = "delta"       # the parameter searched
//! from = 0.0
//! to = 3.0
//! xtol = 1e-3
//! ```

use crate::error::{Error, Result};
use crate::params::Params;
use crate::schema::Columns;
use serde::Serialize;

/// A boundary search's checked options (the inner task apart: its column's
/// value is given to [`BoundarySearch::run`]).
#[derive(Debug, Clone)]
pub struct BoundarySearch {
    /// The inner task's column compared.
    pub column: String,
    /// The real parameter searched along.
    pub along: String,
    /// Where the search starts.
    pub from: f64,
    /// Where it ends.
    pub to: f64,
    /// The bracket's width at which it stops.
    pub xtol: f64,
    /// Compare the sign of a number instead of the value.
    pub sign: bool,
}

/// Where the column changes: the bracket's midpoint, the values on either side.
#[derive(Debug, Clone, Serialize, Columns)]
pub struct BoundaryResult {
    /// The parameter's value at the change.
    pub boundary: f64,
    /// The column's value toward `from`.
    pub below: String,
    /// The column's value toward `to`.
    pub above: String,
    /// The inner task's runs.
    pub evaluations: usize,
}

impl BoundarySearch {
    /// The inner task's column (by `column_at`) at `x` of the searched parameter.
    fn value(
        &self,
        p: &Params,
        x: f64,
        column_at: &impl Fn(&Params) -> Result<String>,
    ) -> Result<String> {
        let mut q = *p;
        q.set_real(&self.along, x)?;
        q.validate()?;
        let v = column_at(&q)?;
        if !self.sign {
            return Ok(v);
        }
        match v.parse::<f64>() {
            Ok(x) if x > 0.0 => Ok("positive".into()),
            Ok(x) if x < 0.0 => Ok("negative".into()),
            Ok(_) => Ok("zero".into()),
            Err(_) => Err(Error::NoRoot(format!(
                "{} = '{v}' at {} = {x} is not a number (test = \"sign\")",
                self.column, self.along
            ))),
        }
    }

    /// The root: bisection between `from` and `to` until the bracket is xtol
    /// wide, the inner task's column at parameters `q` being `column_at(q)`.
    pub fn run(
        &self,
        p: &Params,
        column_at: impl Fn(&Params) -> Result<String>,
    ) -> Result<BoundaryResult> {
        let (mut a, mut b) = (self.from, self.to);
        let (va, mut vb) = (self.value(p, a, &column_at)?, self.value(p, b, &column_at)?);
        if va == vb {
            return Err(Error::NoRoot(format!(
                "{} is {va} at both {} = {a} and {b}: no boundary in between",
                self.column, self.along
            )));
        }
        let mut n = 2;
        while (b - a).abs() > self.xtol && n < 200 {
            let m = 0.5 * (a + b);
            let vm = self.value(p, m, &column_at)?;
            n += 1;
            if vm == va {
                a = m;
            } else {
                (b, vb) = (m, vm);
            }
        }
        Ok(BoundaryResult {
            boundary: 0.5 * (a + b),
            below: va,
            above: vb,
            evaluations: n,
        })
    }
}
