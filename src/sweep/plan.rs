//! A sweep ready to run: its config, its task with the options checked, its
//! CSV columns and its fits' columns checked. Everything a config can get
//! wrong is found here, before any point runs.

use super::config::Config;
use super::options::task_spec;
use super::task::TaskSpec;
use crate::diagnostics::error_at_location;
use crate::error::Result;
use std::path::Path;

/// A checked sweep: a config and its task.
///
/// ```
/// use epiflex::sweep::Plan;
/// let p = Plan::parse("task = \"threshold\"\n[sweep]\ndelta = [0.0, 0.5]\n", "inline").unwrap();
/// assert_eq!(p.len(), 2);
/// assert_eq!(&p.header()[..3], ["point", "delta", "eps_c"]);
/// let e = Plan::parse("task = \"relax\"\n[options]\nmethod = \"bfgs\"\n", "inline").unwrap_err();
/// assert!(e.to_string().starts_with("inline:3:1: key 'method'"), "{e}");
/// ```
#[derive(Debug, Clone)]
pub struct Plan {
    config: Config,
    task: TaskSpec,
}

impl Plan {
    /// The plan of a parsed config: its task's options and its fits' columns checked.
    pub fn new(config: Config) -> Result<Plan> {
        let task = task_spec(&config)?;
        let plan = Plan { config, task };
        let columns = plan.header();
        for f in &plan.config.fits {
            for (name, at, what) in [(&f.x, f.at.0, "x"), (&f.y, f.at.1, "y")] {
                if !columns[1..columns.len() - 2].contains(name) {
                    return Err(error_at_location(
                        &plan.config.source,
                        at,
                        what,
                        format!(
                            "'{name}' is not a column of this sweep: expected one of {}",
                            columns[1..columns.len() - 2].join(", ")
                        ),
                    ));
                }
            }
        }
        Ok(plan)
    }

    /// Parses and checks the text of a config; `source` names it in messages.
    pub fn parse(text: &str, source: &str) -> Result<Plan> {
        Plan::new(Config::parse(text, source)?)
    }

    /// Reads and checks a config file.
    pub fn from_file(path: &Path) -> Result<Plan> {
        Plan::new(Config::from_file(path)?)
    }

    /// The config.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The task with its options.
    pub fn task(&self) -> &TaskSpec {
        &self.task
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.config.len()
    }

    /// Whether the grid is empty (never: every axis has a value).
    pub fn is_empty(&self) -> bool {
        self.config.is_empty()
    }

    /// The task's output columns.
    pub fn columns(&self) -> Vec<String> {
        self.task.columns()
    }

    /// The CSV header: point, inputs, outputs, status, message.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["point".to_string()];
        h.extend(self.config.input_names());
        h.extend(self.task.columns());
        h.push("status".into());
        h.push("message".into());
        h
    }
}
