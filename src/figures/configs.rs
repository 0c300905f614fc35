//! The panels' sweeps, shipped as `figures/*.toml` (the same files `epiflex
//! sweep` runs, so a user changes a panel's grid there) and built into the
//! binary so that `reproduce` runs from anywhere.

use crate::error::{Error, Result};
use crate::params::Params;
use crate::sweep::{Config, Scalar, evaluate};
use serde_json::Value;

/// A folder laid out as `figures/` whose files replace the built-in ones
/// (`reproduce --figures DIR`), set once per process.
static FOLDER: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();

/// Reads the panels' configs from `dir` (laid out as the repository's
/// `figures/`: sweeps in it, panels in `dir/panels/`) instead of the built-in
/// copies, for the rest of the process.
pub fn read_from(dir: &std::path::Path) -> Result<()> {
    if !dir.join("panels").is_dir() {
        return Err(Error::InvalidParameter {
            name: "figures",
            value: dir.display().to_string(),
            range: "a folder laid out as the repository's figures/ (sweeps, and panels/)".into(),
        });
    }
    let dir = dir.to_path_buf();
    match FOLDER.get_or_init(|| dir.clone()) {
        d if *d == dir => Ok(()),
        d => Err(Error::InvalidParameter {
            name: "figures",
            value: dir.display().to_string(),
            range: format!("{} (read already)", d.display()),
        }),
    }
}

/// (name, text) of files built into the binary, each `DIR/name.toml`: the
/// name written once (`include_str!` needs a literal path).
macro_rules! built_in {
    ($dir:literal: $($name:literal),* $(,)?) => {
        &[$(($name, include_str!(concat!("../../figures/", $dir, $name, ".toml")))),*]
    };
}

/// The shipped sweeps, `figures/{name}.toml`.
const SWEEPS: &[(&str, &str)] = built_in!("":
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
    "3b",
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
    "table1_wrinkling",
);

/// The panels declared as data, `figures/panels/{id}.toml` (run by
/// [`super::engine`]), by id, in the paper's order and then those beyond it (the
/// order of [`super::PANELS`] and of the report).
pub(crate) const PANEL_SPECS: &[(&str, &str)] = built_in!("panels/":
    "1d",
    "2a",
    "2b",
    "2c",
    "2d",
    "2e",
    "2f",
    "3b",
    "3c",
    "4a",
    "4b",
    "4c",
    "4d",
    "4e",
    "4f",
    "table1",
    "branch_amplitude",
    "branch_load",
    "bifurcation",
);

/// The names of the shipped sweeps.
pub fn shipped() -> Vec<&'static str> {
    SWEEPS.iter().map(|s| s.0).collect()
}

/// The shipped config `figures/{name}.toml` (or the one in the folder of [`read_from`]).
pub(crate) fn config(name: &str) -> Result<Config> {
    if let Some(dir) = FOLDER.get() {
        return Config::from_file(&dir.join(format!("{name}.toml")));
    }
    let text = SWEEPS
        .iter()
        .find(|s| s.0 == name)
        .ok_or_else(|| Error::InvalidParameter {
            name: "sweep",
            value: name.to_string(),
            range: format!("a shipped sweep: {}", shipped().join(", ")),
        })?
        .1;
    Config::parse(text, &format!("figures/{name}.toml"))
}

/// The declared panel `id` (its id as the built-in list holds it), parsed and
/// checked; from the folder of [`read_from`] where one is set.
pub(crate) fn panel(id: &str) -> Option<(&'static str, Result<super::spec::PanelSpec>)> {
    let &(id, text) = PANEL_SPECS.iter().find(|p| p.0 == id)?;
    let spec = match FOLDER.get() {
        Some(dir) => {
            let path = dir.join("panels").join(format!("{id}.toml"));
            std::fs::read_to_string(&path)
                .map_err(|cause| Error::Read { path: path.clone(),
                    cause,
                })
                .and_then(|text| super::spec::PanelSpec::parse(&text, &path.display().to_string()))
        }
        None => super::spec::PanelSpec::parse(text, &format!("figures/panels/{id}.toml")),
    };
    Some((id, spec))
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_config_parses_and_every_file_is_shipped() {
        for name in shipped() {
            let c = config(name).unwrap();
            assert!(!c.is_empty(), "{name}");
        }
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("figures");
        for f in std::fs::read_dir(dir).unwrap() {
            let f = f.unwrap().path();
            if f.is_dir() {
                continue;
            }
            let stem = f.file_stem().unwrap().to_string_lossy().to_string();
            assert!(
                shipped().contains(&stem.as_str()),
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
    fn every_panel_config_checks_and_is_built_in() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("figures/panels");
        let mut files = 0;
        for f in std::fs::read_dir(dir).unwrap() {
            let f = f.unwrap().path();
            let id = f.file_stem().unwrap().to_string_lossy().to_string();
            let built = PANEL_SPECS.iter().find(|p| p.0 == id);
            assert_eq!(
                built.map(|p| p.1),
                Some(std::fs::read_to_string(&f).unwrap().as_str()),
                "{id}"
            );
            panel(&id).unwrap().1.unwrap();
            files += 1;
        }
        assert_eq!(files, PANEL_SPECS.len());
    }

    #[test]
    fn quick_grids_keep_every_third_value_and_the_last() {
        let c = config("4a").unwrap().thinned(3);
        let b: Vec<f64> = c.axes[0]
            .values
            .iter()
            .map(|v| v[0].as_f64().unwrap())
            .collect();
        assert_eq!(b, [0.0, 0.3, 0.6, 0.9, 1.0]);
    }
}
