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

#[cfg(test)]
use super::config::params_of;
use super::config::{Config, error_at};
use crate::params::REAL_PARAMETERS;
use super::tasks::{Opts, TaskSpec, cell};
use crate::error::{Error, Result};
use crate::params::Params;
use serde_json::{Value, json};

/// The checked options of a boundary search.
#[derive(Debug, Clone)]
pub struct BoundarySpec {
    inner: Box<TaskSpec>,
    column: String,
    along: String,
    from: f64,
    to: f64,
    xtol: f64,
    /// Compare the sign of a number instead of the value.
    sign: bool,
}

impl BoundarySpec {
    pub(crate) fn new(c: &Config) -> Result<Self> {
        let o = Opts::new(
            c,
            &[
                "of", "column", "along", "from", "to", "xtol", "test", "n_min", "n_max",
            ],
        )?;
        let sign = o.string("test", "value", &["value", "sign"])? == "sign";
        let of = o.string("of", "optimum", &["threshold", "optimum", "theory"])?;
        // the inner task with its defaults (and the scan range for optimum)
        let inner = match of.as_str() {
            "threshold" => TaskSpec::Threshold(Default::default(), None),
            "theory" => TaskSpec::Theory(None),
            _ => TaskSpec::Optimum(
                crate::tasks::OptimumOptions {
                    n_min: o.opt_usize("n_min", 3)?,
                    n_max: o.opt_usize("n_max", 5)?,
                    box_cells: None,
                },
                false,
            ),
        };
        let columns = inner.columns();
        let column = o.string(
            "column",
            "regime",
            &columns.iter().map(String::as_str).collect::<Vec<_>>(),
        )?;
        let along = o.string("along", "delta", REAL_PARAMETERS)?;
        if c.input_names().contains(&along) {
            return Err(error_at(
                &c.source,
                &c.text,
                0,
                &along,
                format!("the boundary's parameter {along} may not be fixed or swept as well"),
            ));
        }
        let from = o.f64("from", 0.0, |_| true, "a number")?;
        let to = o.f64("to", 1.0, |_| true, "a number")?;
        let xtol = o.f64(
            "xtol",
            1e-4 * (to - from).abs().max(1e-300),
            |v| v > 0.0,
            "a positive number",
        )?;
        if from == to {
            return Err(error_at(
                &c.source,
                &c.text,
                0,
                "to",
                "from and to must differ".into(),
            ));
        }
        Ok(BoundarySpec {
            inner: Box::new(inner),
            column,
            along,
            from,
            to,
            xtol,
            sign,
        })
    }

    pub(crate) fn columns(&self) -> Vec<String> {
        ["boundary", "below", "above", "evaluations"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    /// The inner task's column at `x` of the searched parameter.
    fn value(&self, p: &Params, x: f64) -> Result<String> {
        let mut q = *p;
        q.set_real(&self.along, x)?;
        q.validate()?;
        let v = cell(&self.inner.run(&q)?, &self.column);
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

    /// The root: bisection between `from` and `to` until the bracket is xtol wide.
    pub(crate) fn run(&self, p: &Params) -> Result<Value> {
        let (mut a, mut b) = (self.from, self.to);
        let (va, mut vb) = (self.value(p, a)?, self.value(p, b)?);
        if va == vb {
            return Err(Error::NoRoot(format!(
                "{} is {va} at both {} = {a} and {b}: no boundary in between",
                self.column, self.along
            )));
        }
        let mut n = 2;
        while (b - a).abs() > self.xtol && n < 200 {
            let m = 0.5 * (a + b);
            let vm = self.value(p, m)?;
            n += 1;
            if vm == va {
                a = m;
            } else {
                (b, vb) = (m, vm);
            }
        }
        Ok(json!({"boundary": 0.5 * (a + b), "below": va, "above": vb, "evaluations": n}))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_search_moves_one_parameter_and_keeps_the_rest() {
        let c = Config::parse(
            "task = \"boundary\"\n[params]\nn_cells = 200\nstroma_model = \"layer\"\n\
             stroma_depth = 3.0\nstroma_modulus = 0.1\n[options]\nof = \"threshold\"\n\
             column = \"eps_c\"\ntest = \"sign\"\nfrom = 1.0\nto = 3.5\n",
            "t.toml",
        )
        .unwrap();
        let p = params_of(&c.point(0)).unwrap();
        let mut q = p;
        q.set_real("delta", 0.7).unwrap();
        assert_eq!(q, Params { delta: 0.7, ..p });
        assert!(matches!(
            q.stroma,
            crate::params::Stroma::Layer { depth: 3.0, .. }
        ));
    }
}
