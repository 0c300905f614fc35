//! The panels' configs: the sweeps shipped as `figures/*.toml` (the same files
//! `epiflex sweep` runs, so a user changes a panel's grid there) and the panels
//! declared as `figures/panels/*.toml`, built into the binary so that
//! `reproduce` runs from anywhere, or read from a folder laid out the same way
//! ([`Source`]).

use crate::error::{Error, Result};
use crate::sweep::Config;
use std::path::{Path, PathBuf};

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
    "ring_pressure",
    "ring_strip",
    "table1_buck_h",
    "table1_buck_l",
    "table1_stroma_k",
    "table1_stroma_h",
    "table1_wrinkling",
);

/// The panels declared as data, `figures/panels/{id}.toml` (run by
/// the panel engine), by id, in the paper's order and then those beyond it (the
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
    "ring_pressure",
    "ring_mode",
    "ring_strip",
    "ring_branch",
    "long_load",
    "long_amplitude",
    "long_bed",
    "crossover_h",
    "crossover_kl",
    "crossover_tau",
);

/// The names of the shipped sweeps.
pub fn shipped() -> Vec<&'static str> {
    SWEEPS.iter().map(|s| s.0).collect()
}

/// How a run of `reproduce` goes.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Coarser grids, same panels (for tests).
    pub quick: bool,
    /// Reuse panels an earlier run of the same version and mode finished in the same folder.
    pub resume: bool,
    /// Where the panels' configs are read from.
    pub source: Source,
}

/// Where a run reads the panels' configs from: the copies built into the
/// binary, or a folder laid out as the repository's `figures/` (the sweeps in
/// it, the panels in `panels/`), whose files replace them (`reproduce
/// --figures DIR`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum Source {
    /// The copies built into the binary.
    #[default]
    BuiltIn,
    /// A folder laid out as `figures/`.
    Folder(PathBuf),
}

impl Source {
    /// The folder `dir`, checked to hold `panels/`.
    ///
    /// ```
    /// use epiflex::figures::Source;
    /// assert!(Source::folder("figures".as_ref()).is_ok());
    /// assert!(Source::folder("src".as_ref()).is_err());
    /// ```
    pub fn folder(dir: &Path) -> Result<Source> {
        if !dir.join("panels").is_dir() {
            return Err(Error::InvalidParameter {
                name: "figures",
                value: dir.display().to_string(),
                range: "a folder laid out as the repository's figures/ (sweeps, and panels/)"
                    .into(),
            });
        }
        Ok(Source::Folder(dir.to_path_buf()))
    }

    /// The sweep `figures/{name}.toml`, parsed.
    pub fn sweep(&self, name: &str) -> Result<Config> {
        if let Source::Folder(dir) = self {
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

    /// The declared panel `id` (its id as the built-in list holds it): its text
    /// and its name in messages; None for an id that is not a panel.
    pub(crate) fn panel_text(&self, id: &str) -> Option<(&'static str, Result<(String, String)>)> {
        let &(id, text) = PANEL_SPECS.iter().find(|p| p.0 == id)?;
        let file = match self {
            Source::Folder(dir) => {
                let path = dir.join("panels").join(format!("{id}.toml"));
                crate::files::read_to_string(&path).map(|t| (t, path.display().to_string()))
            }
            Source::BuiltIn => Ok((text.to_string(), format!("figures/panels/{id}.toml"))),
        };
        Some((id, file))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_config_parses_and_every_file_is_shipped() {
        let config = |name: &str| Source::BuiltIn.sweep(name);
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
            Source::BuiltIn.panel_text(&id).unwrap().1.unwrap();
            files += 1;
        }
        assert_eq!(files, PANEL_SPECS.len());
    }

    #[test]
    fn quick_grids_keep_every_third_value_and_the_last() {
        let c = Source::BuiltIn.sweep("4a").unwrap().thinned(3);
        let b: Vec<f64> = c.axes[0]
            .values
            .iter()
            .map(|v| v[0].as_f64().unwrap())
            .collect();
        assert_eq!(b, [0.0, 0.3, 0.6, 0.9, 1.0]);
    }
}
