//! State files (JSON) and atomic output.
//!
//! `{"params": {"gamma", "delta", "bm_rigidity", "stroma_modulus", "area_modulus",
//! "cell_area" (optional, 1), "n_cells"}, "box_length", "basal": [[x, y], ...],
//! "apical": [[x, y], ...]}` — read and written by the same code.

use crate::error::{Error, Result};
use crate::params::{Params, StrainReference, Stroma};
use crate::tissue::Tissue;
use serde::{Deserialize, Serialize};
use std::path::Path;

fn default_cell_area() -> f64 {
    1.0
}

/// The parameter block of a state file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateParams {
    /// Gamma
    pub gamma: f64,
    /// Delta
    pub delta: f64,
    /// B
    pub bm_rigidity: f64,
    /// K
    pub stroma_modulus: f64,
    /// kappa_A
    pub area_modulus: f64,
    /// a (default 1)
    #[serde(default = "default_cell_area")]
    pub cell_area: f64,
    /// N
    pub n_cells: i64,
    /// The stroma's model (absent: Winkler), e.g. {"model": "half-space"}.
    #[serde(default, skip_serializing_if = "is_winkler")]
    pub stroma: Stroma,
}

fn is_winkler(s: &Stroma) -> bool {
    *s == Stroma::Winkler
}

/// A state file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateFile {
    /// Parameters.
    pub params: StateParams,
    /// Periodic box length Lx.
    pub box_length: f64,
    /// Basal vertices b_i.
    pub basal: Vec<[f64; 2]>,
    /// Apical vertices a_i.
    pub apical: Vec<[f64; 2]>,
}

impl StateParams {
    /// The material of `p` (its N; the strain is the box's).
    pub fn of(p: &Params) -> Self {
        StateParams {
            gamma: p.gamma,
            delta: p.delta,
            bm_rigidity: p.bm_rigidity,
            stroma_modulus: p.stroma_modulus,
            area_modulus: p.area_modulus,
            cell_area: p.cell_area,
            n_cells: p.n_cells as i64,
            stroma: p.stroma,
        }
    }
}

impl StateFile {
    /// The state file of a tissue with its parameters.
    pub fn new(p: &Params, t: &Tissue) -> Self {
        let n = t.n_cells() as isize;
        StateFile {
            params: StateParams::of(p),
            box_length: t.box_length,
            basal: (0..n).map(|i| t.basal(i)).collect(),
            apical: (0..n).map(|i| t.apical(i)).collect(),
        }
    }

    /// Validates the file and returns its parameters (strain from the box length,
    /// measured from `reference`) and tissue.
    pub fn into_state(
        self,
        reference: StrainReference,
    ) -> std::result::Result<(Params, Tissue), String> {
        let sp = &self.params;
        if sp.n_cells < 3 {
            return Err(format!(
                "params.n_cells = {} must be an integer >= 3",
                sp.n_cells
            ));
        }
        let n = sp.n_cells as usize;
        for (name, arr) in [("basal", &self.basal), ("apical", &self.apical)] {
            if arr.len() != n {
                return Err(format!(
                    "\"{name}\" has {} vertices but params.n_cells = {n}",
                    arr.len()
                ));
            }
            if let Some(i) = arr
                .iter()
                .position(|v| !(v[0].is_finite() && v[1].is_finite()))
            {
                return Err(format!("\"{name}\"[{i}] is not a pair of finite numbers"));
            }
        }
        if !(self.box_length.is_finite() && self.box_length > 0.0) {
            return Err(format!(
                "box_length = {} must be a positive finite number",
                self.box_length
            ));
        }
        let mut p = Params {
            gamma: sp.gamma,
            delta: sp.delta,
            bm_rigidity: sp.bm_rigidity,
            stroma_modulus: sp.stroma_modulus,
            area_modulus: sp.area_modulus,
            cell_area: sp.cell_area,
            n_cells: n,
            strain: 0.0,
            reference,
            stroma: sp.stroma,
        };
        p.validate().map_err(|e| format!("params: {e}"))?;
        p.strain = p.strain_of_box(self.box_length);
        p.validate()
            .map_err(|e| format!("box_length = {}: {e}", self.box_length))?;
        let mut dofs = Vec::with_capacity(4 * n);
        for (b, a) in self.basal.iter().zip(&self.apical) {
            dofs.extend_from_slice(&[b[0], b[1], a[0], a[1]]);
        }
        Ok((
            p,
            Tissue {
                dofs,
                box_length: self.box_length,
            },
        ))
    }
}

/// Reads and validates a state file.
pub fn read_state(path: &Path, reference: StrainReference) -> Result<(Params, Tissue)> {
    let text = crate::files::read_to_string(path)?;
    let invalid = |message: String| Error::InvalidState {
        location: Some(path.to_path_buf()),
        message,
    };
    let file: StateFile = serde_json::from_str(&text).map_err(|e| invalid(e.to_string()))?;
    file.checked(reference, Some(path))
}

impl StateFile {
    /// [`StateFile::into_state`] and the tissue's own checks (no crossed or
    /// inverted cells): what a state read from `location` (a file, or None for
    /// one given in memory) must pass.
    pub fn checked(
        self,
        reference: StrainReference,
        location: Option<&Path>,
    ) -> Result<(Params, Tissue)> {
        let invalid = |message: String| Error::InvalidState {
            location: location.map(Path::to_path_buf),
            message,
        };
        let (p, t) = self.into_state(reference).map_err(invalid)?;
        crate::energy::Model::new(&p)?
            .check_state(&t)
            .map_err(|e| match e {
                Error::InvalidState { message, .. } => invalid(message),
                other => other,
            })?;
        Ok((p, t))
    }
}

/// Writes a state file atomically.
pub fn write_state(path: &Path, p: &Params, t: &Tissue) -> Result<()> {
    let text = serde_json::to_string_pretty(&StateFile::new(p, t)).expect("state serialises");
    crate::files::write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_round_trips_exactly() {
        let p = Params {
            delta: 0.3,
            strain: 0.01,
            bm_rigidity: 0.1,
            ..Params::new(6)
        };
        let t = Tissue::flat(&p).unwrap().with_noise(0.01, 4);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.json");
        write_state(&path, &p, &t).unwrap();
        let (q, u) = read_state(&path, StrainReference::StressFree).unwrap();
        assert_eq!(u, t);
        assert!((q.strain - p.strain).abs() < 1e-14);
        assert_eq!(q.delta, p.delta);
    }

    #[test]
    fn malformed_files_say_what_is_wrong() {
        let p = Params::new(4);
        let t = Tissue::flat(&p).unwrap();
        let good = serde_json::to_value(StateFile::new(&p, &t)).unwrap();
        let cases: Vec<(serde_json::Value, &str)> = vec![
            (
                {
                    let mut v = good.clone();
                    v["params"].as_object_mut().unwrap().remove("gamma");
                    v
                },
                "gamma",
            ),
            (
                {
                    let mut v = good.clone();
                    v["basal"].as_array_mut().unwrap().pop();
                    v
                },
                "basal",
            ),
            (
                {
                    let mut v = good.clone();
                    v["params"]["n_cells"] = 2.into();
                    v
                },
                "n_cells",
            ),
            (
                {
                    let mut v = good.clone();
                    v["params"]["delta"] = 9.0.into();
                    v
                },
                "delta",
            ),
            (
                {
                    let mut v = good.clone();
                    v["box_length"] = (-1.0).into();
                    v
                },
                "box_length",
            ),
        ];
        let dir = tempfile::tempdir().unwrap();
        for (i, (v, what)) in cases.into_iter().enumerate() {
            let path = dir.path().join(format!("{i}.json"));
            std::fs::write(&path, v.to_string()).unwrap();
            let err = read_state(&path, StrainReference::StressFree).unwrap_err();
            assert!(err.is_bad_input());
            assert!(err.to_string().contains(what), "{what}: {err}");
        }
        let path = dir.path().join("nan.json");
        std::fs::write(&path, good.to_string().replacen("0.0", "NaN", 1)).unwrap();
        assert!(read_state(&path, StrainReference::StressFree).is_err());
    }
}
