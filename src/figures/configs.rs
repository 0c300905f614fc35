//! The panels' sweeps, shipped as `figures/*.toml` (the same files `epiflex
//! sweep` runs, so a user changes a panel's grid there) and built into the
//! binary so that `reproduce` runs from anywhere.

use crate::error::{Error, Result};
use crate::params::Params;
use crate::sweep::{Config, Scalar, evaluate};
use serde_json::Value;

/// The shipped config `figures/{name}.toml`.
pub(crate) fn config(name: &str) -> Result<Config> {
    let text = match name {
        "1d_gamma" => include_str!("../../figures/1d_gamma.toml"),
        "1d_area" => include_str!("../../figures/1d_area.toml"),
        "1d_area_n20" => include_str!("../../figures/1d_area_n20.toml"),
        "2b_bm" => include_str!("../../figures/2b_bm.toml"),
        "2b_delta" => include_str!("../../figures/2b_delta.toml"),
        "2c" => include_str!("../../figures/2c.toml"),
        "2d" => include_str!("../../figures/2d.toml"),
        "2e" => include_str!("../../figures/2e.toml"),
        "2f_bm" => include_str!("../../figures/2f_bm.toml"),
        "2f_delta" => include_str!("../../figures/2f_delta.toml"),
        "4a" => include_str!("../../figures/4a.toml"),
        "4c" => include_str!("../../figures/4c.toml"),
        "4d" => include_str!("../../figures/4d.toml"),
        "4e" => include_str!("../../figures/4e.toml"),
        "bifurcation_g225" => include_str!("../../figures/bifurcation_g225.toml"),
        "bifurcation_g4" => include_str!("../../figures/bifurcation_g4.toml"),
        "branch_limits" => include_str!("../../figures/branch_limits.toml"),
        "h_buckling" => include_str!("../../figures/h_buckling.toml"),
        "h_bm" => include_str!("../../figures/h_bm.toml"),
        "h_stroma_001" => include_str!("../../figures/h_stroma_001.toml"),
        "h_stroma_01" => include_str!("../../figures/h_stroma_01.toml"),
        "h_delta_05" => include_str!("../../figures/h_delta_05.toml"),
        "h_delta_06" => include_str!("../../figures/h_delta_06.toml"),
        "h_delta_16" => include_str!("../../figures/h_delta_16.toml"),
        "table1_buck_h" => include_str!("../../figures/table1_buck_h.toml"),
        "table1_buck_l" => include_str!("../../figures/table1_buck_l.toml"),
        "table1_stroma_k" => include_str!("../../figures/table1_stroma_k.toml"),
        "table1_stroma_h" => include_str!("../../figures/table1_stroma_h.toml"),
        other => return Err(Error::Numerical(format!("no shipped config {other}"))),
    };
    Config::parse(text, &format!("figures/{name}.toml"))
}

/// The names of the shipped configs.
pub const SHIPPED: &[&str] = &[
    "1d_gamma",
    "1d_area",
    "1d_area_n20",
    "2b_bm",
    "2b_delta",
    "2c",
    "2d",
    "2e",
    "2f_bm",
    "2f_delta",
    "4a",
    "4c",
    "4d",
    "4e",
    "bifurcation_g225",
    "bifurcation_g4",
    "branch_limits",
    "h_buckling",
    "h_bm",
    "h_stroma_001",
    "h_stroma_01",
    "h_delta_05",
    "h_delta_06",
    "h_delta_16",
    "table1_buck_h",
    "table1_buck_l",
    "table1_stroma_k",
    "table1_stroma_h",
];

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

/// Every point of `c` by the sweep engine; the first failure is the panel's error.
pub(crate) fn points(c: &Config) -> Result<Vec<Point>> {
    evaluate(c)?.into_iter().map(point).collect()
}

/// The points of `c` that succeed (a panel that shows only where its quantity exists).
pub(crate) fn points_ok(c: &Config) -> Result<Vec<Point>> {
    Ok(evaluate(c)?
        .into_iter()
        .filter_map(|e| point(e).ok())
        .collect())
}

/// A point of the engine's output, at N_opt where the task found one.
fn point(e: crate::sweep::Evaluated) -> Result<Point> {
    let (mut params, value) = e.result?;
    if let Some(n) = value.get("n_opt").and_then(Value::as_u64) {
        params.n_cells = n as usize;
    }
    Ok(Point {
        params,
        value,
        inputs: e.inputs,
    })
}

/// (x, y, params) of the points, x an input, y from the output (NaN where None).
pub(crate) fn series(
    pts: &[Point],
    x: &str,
    y: impl Fn(&Point) -> Option<f64>,
) -> Vec<(f64, f64, Params)> {
    pts.iter()
        .map(|p| {
            (
                p.input(x).unwrap_or(f64::NAN),
                y(p).unwrap_or(f64::NAN),
                p.params,
            )
        })
        .collect()
}

/// The panel's grid: the whole config, or in quick mode every `every`-th value
/// of its first axis (and the last).
pub(crate) fn grid(name: &str, quick: bool, every: usize) -> Result<Config> {
    let c = config(name)?;
    Ok(if quick { c.thinned(every) } else { c })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_config_parses_and_every_file_is_shipped() {
        for name in SHIPPED {
            let c = config(name).unwrap();
            assert!(!c.is_empty(), "{name}");
        }
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("figures");
        for f in std::fs::read_dir(dir).unwrap() {
            let f = f.unwrap().path();
            let stem = f.file_stem().unwrap().to_string_lossy().to_string();
            assert!(
                SHIPPED.contains(&stem.as_str()),
                "{} is not built in",
                f.display()
            );
            // the file a user runs is the one reproduce runs
            assert_eq!(
                Config::from_file(&f).unwrap().text,
                config(&stem).unwrap().text
            );
        }
    }

    #[test]
    fn quick_grids_keep_every_third_value_and_the_last() {
        let c = grid("4a", true, 3).unwrap();
        let b: Vec<f64> = c.axes[0]
            .values
            .iter()
            .map(|v| v[0].as_f64().unwrap())
            .collect();
        assert_eq!(b, [0.0, 0.3, 0.6, 0.9, 1.0]);
    }
}
