//! State files (JSON) and atomic output.
//!
//! A strip's: `{"params": {"gamma", "delta", "bm_rigidity", "stroma_modulus",
//! "area_modulus", "cell_area" (optional, 1), "n_cells"}, "box_length", "basal":
//! [[x, y], ...], "apical": [[x, y], ...]}`; a ring's ([`RingStateFile`]):
//! `{"geometry": "ring", "params": {..., "apical", "lumen_pressure", ...},
//! "basal", "apical"}` — each read and written by the same code.

use crate::error::{Error, Result};
use crate::params::{Apical, Params, RingParams, StrainReference, Stroma};
use crate::ring::Ring;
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
    /// The cells' bulk Young's modulus E (absent: 0, no bulk elasticity).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub young_modulus: f64,
    /// The cells' bulk Poisson ratio (absent: 0.3).
    #[serde(
        default = "default_poisson_ratio",
        skip_serializing_if = "is_default_poisson"
    )]
    pub poisson_ratio: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn default_poisson_ratio() -> f64 {
    crate::params::DEFAULT_POISSON_RATIO
}

fn is_default_poisson(v: &f64) -> bool {
    *v == crate::params::DEFAULT_POISSON_RATIO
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
            young_modulus: p.young_modulus,
            poisson_ratio: p.poisson_ratio,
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
        check_vertices(n, &self.basal, &self.apical)?;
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
            young_modulus: sp.young_modulus,
            poisson_ratio: sp.poisson_ratio,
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

/// Whether a state file's JSON is a ring's (`"geometry": "ring"`).
fn is_ring(v: &serde_json::Value) -> bool {
    v.get("geometry").and_then(|g| g.as_str()) == Some("ring")
}

/// A state file's text, whether it is a ring's, and the error of one at `path`.
fn read_json(path: &Path) -> Result<(String, bool, impl Fn(String) -> Error)> {
    let text = crate::files::read_to_string(path)?;
    let at = path.to_path_buf();
    let invalid = move |message: String| Error::InvalidState {
        location: Some(at.clone()),
        message,
    };
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| invalid(e.to_string()))?;
    Ok((text, is_ring(&v), invalid))
}

/// Reads and validates a strip's state file.
pub fn read_state(path: &Path, reference: StrainReference) -> Result<(Params, Tissue)> {
    let (text, ring, invalid) = read_json(path)?;
    if ring {
        return Err(invalid(
            "a ring's state (\"geometry\": \"ring\"), where a strip's is read: a ring's is \
             relaxed by relax --geometry ring --from-state"
                .into(),
        ));
    }
    // from the text, not the value: serde's errors then name the line and column
    let file: StateFile = serde_json::from_str(&text).map_err(|e| invalid(e.to_string()))?;
    file.checked(reference, Some(path))
}

/// `"geometry": "ring"`, the tag of a ring's state file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RingTag {
    /// A ring.
    Ring,
}

/// The parameter block of a ring's state file: the cells' material, the lumen
/// and the environment (docs/model.md, "Rings").
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RingStateParams {
    /// Gamma
    pub gamma: f64,
    /// Delta
    pub delta: f64,
    /// B
    pub bm_rigidity: f64,
    /// kappa_A
    pub area_modulus: f64,
    /// a (default 1)
    #[serde(default = "default_cell_area")]
    pub cell_area: f64,
    /// N
    pub n_cells: i64,
    /// Which surface lines the lumen.
    pub apical: Apical,
    /// P (default 0).
    #[serde(default)]
    pub lumen_pressure: f64,
    /// A fixed lumen area instead of a pressure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lumen_area: Option<f64>,
    /// k or K (default 0: no environment).
    #[serde(default)]
    pub environment_stiffness: f64,
    /// winkler (default) or elastic.
    #[serde(default, skip_serializing_if = "is_winkler_environment")]
    pub environment_model: crate::params::EnvironmentModel,
    /// The elastic environment's Poisson ratio.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub environment_poisson: Option<f64>,
    /// The environment's strain 1 - R_s / R_b* (default 0).
    #[serde(default)]
    pub strain: f64,
}

fn is_winkler_environment(m: &crate::params::EnvironmentModel) -> bool {
    *m == crate::params::EnvironmentModel::Winkler
}

/// A ring's state file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RingStateFile {
    /// "ring".
    pub geometry: RingTag,
    /// Parameters.
    pub params: RingStateParams,
    /// Basal vertices b_i, in the ring's order.
    pub basal: Vec<[f64; 2]>,
    /// Apical vertices a_i.
    pub apical: Vec<[f64; 2]>,
}

impl RingStateFile {
    /// The state file of a ring with its parameters.
    pub fn new(r: &RingParams, ring: &Ring) -> Self {
        let c = &r.cells;
        RingStateFile {
            geometry: RingTag::Ring,
            params: RingStateParams {
                gamma: c.gamma,
                delta: c.delta,
                bm_rigidity: c.bm_rigidity,
                area_modulus: c.area_modulus,
                cell_area: c.cell_area,
                n_cells: c.n_cells as i64,
                apical: r.apical,
                lumen_pressure: r.lumen_pressure,
                lumen_area: r.lumen_area,
                environment_stiffness: r.environment_stiffness,
                environment_model: r.environment_model,
                environment_poisson: r.environment_poisson,
                strain: c.strain,
            },
            basal: (0..ring.n_cells()).map(|i| ring.basal(i)).collect(),
            apical: (0..ring.n_cells()).map(|i| ring.apical_vertex(i)).collect(),
        }
    }

    /// Validates the file: its parameters ([`RingParams::validate`]) and its
    /// ring ([`crate::energy::RingModel::check_state`]).
    pub fn checked(self, location: Option<&Path>) -> Result<(RingParams, Ring)> {
        let invalid = |message: String| Error::InvalidState {
            location: location.map(Path::to_path_buf),
            message,
        };
        let sp = &self.params;
        if sp.n_cells < 3 {
            return Err(invalid(format!(
                "params.n_cells = {} must be an integer >= 3",
                sp.n_cells
            )));
        }
        let n = sp.n_cells as usize;
        check_vertices(n, &self.basal, &self.apical).map_err(&invalid)?;
        let r = RingParams {
            cells: Params {
                gamma: sp.gamma,
                delta: sp.delta,
                bm_rigidity: sp.bm_rigidity,
                area_modulus: sp.area_modulus,
                cell_area: sp.cell_area,
                strain: sp.strain,
                ..Params::new(n)
            },
            apical: sp.apical,
            lumen_pressure: sp.lumen_pressure,
            lumen_area: sp.lumen_area,
            environment_stiffness: sp.environment_stiffness,
            environment_model: sp.environment_model,
            environment_poisson: sp.environment_poisson,
        };
        r.validate().map_err(|e| invalid(format!("params: {e}")))?;
        let mut dofs = Vec::with_capacity(4 * n);
        for (b, a) in self.basal.iter().zip(&self.apical) {
            dofs.extend_from_slice(&[b[0], b[1], a[0], a[1]]);
        }
        let ring = Ring {
            dofs,
            apical: r.apical,
        };
        crate::energy::RingModel::new(&r)?
            .check_state(&ring)
            .map_err(|e| match e {
                Error::InvalidState { message, .. } => invalid(message),
                other => other,
            })?;
        Ok((r, ring))
    }
}

/// Both surfaces have N finite vertices.
fn check_vertices(
    n: usize,
    basal: &[[f64; 2]],
    apical: &[[f64; 2]],
) -> std::result::Result<(), String> {
    for (name, arr) in [("basal", basal), ("apical", apical)] {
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
    Ok(())
}

/// Whether the state file at `path` is a ring's (`"geometry": "ring"`); an
/// error where it cannot be read or is not JSON.
pub fn is_ring_state(path: &Path) -> Result<bool> {
    Ok(read_json(path)?.1)
}

/// Reads and validates a ring's state file.
pub fn read_ring_state(path: &Path) -> Result<(RingParams, Ring)> {
    let (text, ring, invalid) = read_json(path)?;
    if !ring {
        return Err(invalid(
            "not a ring's state (no \"geometry\": \"ring\"): a strip's takes no --geometry ring"
                .into(),
        ));
    }
    let file: RingStateFile = serde_json::from_str(&text).map_err(|e| invalid(e.to_string()))?;
    file.checked(Some(path))
}

/// Writes a ring's state file atomically.
pub fn write_ring_state(path: &Path, r: &RingParams, ring: &Ring) -> Result<()> {
    let text =
        serde_json::to_string_pretty(&RingStateFile::new(r, ring)).expect("state serialises");
    crate::files::write_atomic(path, text.as_bytes())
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

    fn ring_file() -> (RingParams, Ring) {
        let r = RingParams {
            lumen_pressure: 0.02,
            ..RingParams::new(
                Params {
                    delta: 0.3,
                    ..Params::new(24)
                },
                Apical::Inside,
            )
        };
        (r, Ring::stress_free(&r).unwrap().with_mode(0.05, 2))
    }

    #[test]
    fn ring_states_round_trip_exactly_and_are_not_strips() {
        let (r, ring) = ring_file();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ring.json");
        write_ring_state(&path, &r, &ring).unwrap();
        let (q, back) = read_ring_state(&path).unwrap();
        assert_eq!((q, back), (r, ring));
        let err = read_state(&path, StrainReference::StressFree).unwrap_err();
        assert!(
            err.is_bad_input() && err.to_string().contains("a ring's state"),
            "{err}"
        );
        let strip = dir.path().join("strip.json");
        let p = Params::new(6);
        write_state(&strip, &p, &Tissue::flat(&p).unwrap()).unwrap();
        let err = read_ring_state(&strip).unwrap_err();
        assert!(err.to_string().contains("not a ring's state"), "{err}");
    }

    #[test]
    fn broken_ring_states_say_what_is_wrong() {
        let (r, ring) = ring_file();
        let good = serde_json::to_value(RingStateFile::new(&r, &ring)).unwrap();
        let n = ring.n_cells();
        let edit = |f: &dyn Fn(&mut serde_json::Value)| {
            let mut v = good.clone();
            f(&mut v);
            v
        };
        let point = |v: &serde_json::Value, s: &str, i: usize| -> [f64; 2] {
            [v[s][i][0].as_f64().unwrap(), v[s][i][1].as_f64().unwrap()]
        };
        let cases: Vec<(serde_json::Value, &str)> = vec![
            (edit(&|v| v["params"]["n_cells"] = 2.into()), "n_cells"),
            (
                edit(&|v| {
                    v["apical"].as_array_mut().unwrap().pop();
                }),
                "apical",
            ),
            (
                edit(&|v| v["params"]["apical"] = "up".into()),
                "`inside` or `outside`",
            ),
            (
                edit(&|v| v["params"]["lumen_area"] = (-1.0).into()),
                "lumen_area",
            ),
            (edit(&|v| v["params"]["strain"] = 0.1.into()), "strain"),
            // the surfaces swapped: every cell inverted
            (
                edit(&|v| {
                    let (b, a) = (v["basal"].clone(), v["apical"].clone());
                    v["basal"] = a;
                    v["apical"] = b;
                }),
                "inverted",
            ),
            // the other side's orientation
            (
                edit(&|v| v["params"]["apical"] = "outside".into()),
                "does not close once",
            ),
            // a basal vertex pulled across the lumen: edges cross
            (
                edit(&|v| {
                    let a = point(v, "apical", n / 2);
                    v["basal"][0] = serde_json::json!([0.9 * a[0], 0.9 * a[1]]);
                }),
                "",
            ),
        ];
        let dir = tempfile::tempdir().unwrap();
        for (i, (v, what)) in cases.into_iter().enumerate() {
            let path = dir.path().join(format!("{i}.json"));
            std::fs::write(&path, v.to_string()).unwrap();
            let err = read_ring_state(&path).unwrap_err();
            assert!(err.is_bad_input(), "{i}: {err}");
            assert!(err.to_string().contains(what), "{i} {what}: {err}");
        }
        // a ring that winds twice round its lumen: every cell upright, the basal
        // surface turning twice
        let twice = Ring::circle(
            crate::theory::ring::RingRadii {
                basal: 3.0,
                apical: 2.0,
            },
            24,
            Apical::Inside,
        );
        let mut dofs = twice.dofs.clone();
        for i in 0..24 {
            let t = 4.0 * std::f64::consts::PI * i as f64 / 24.0;
            let (s, c) = t.sin_cos();
            dofs[4 * i..4 * i + 4].copy_from_slice(&[3.0 * c, 3.0 * s, 2.0 * c, 2.0 * s]);
        }
        let wound = Ring {
            dofs,
            apical: Apical::Inside,
        };
        assert!(wound.areas().iter().all(|&a| a > 0.0));
        let err = wound.check().unwrap_err();
        assert!(err.to_string().contains("turning number is 2"), "{err}");
    }
}
