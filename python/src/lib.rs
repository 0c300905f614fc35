//! The Python extension `epiflex._epiflex`: the library's commands with numpy
//! arrays in and out. Each function here is the CLI command's computation
//! (`epiflex::tasks`, the same code as `--json`) returning the JSON as text;
//! the Python package (`python/src/epiflex/__init__.py`) wraps the text in small
//! result objects. No physics here.

use epiflex::cancel::Token;
use epiflex::io::{StateFile, StateParams};
use epiflex::minimize::{Method, Settings};
use epiflex::params::{Apical, EnvironmentModel, RingParams};
use epiflex::{StrainReference, Stroma, Tissue};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::sync::mpsc;
use std::time::Duration;

pyo3::create_exception!(
    epiflex,
    ParameterError,
    PyValueError,
    "A parameter or input out of its range; the message names it, its value and the allowed range."
);
pyo3::create_exception!(
    epiflex,
    ConvergenceError,
    PyRuntimeError,
    "A computation that found no result (no certified minimum, an inverted cell, no convergence), with the reason."
);

/// The library's error as the Python exception of its class.
fn err(e: epiflex::Error) -> PyErr {
    match e {
        epiflex::Error::Cancelled => PyKeyboardInterrupt::new_err("cancelled"),
        e if e.is_bad_input() => ParameterError::new_err(e.to_string()),
        e => ConvergenceError::new_err(e.to_string()),
    }
}

fn bad(name: &'static str, value: impl ToString, range: impl Into<String>) -> PyErr {
    err(epiflex::Error::InvalidParameter {
        name,
        value: value.to_string(),
        range: range.into(),
    })
}

/// Runs a long computation without the GIL on a worker thread under a
/// cancellation token, while this thread checks Python's signals every 50 ms:
/// Ctrl-C cancels the token, the computation stops at its next check, and the
/// KeyboardInterrupt is raised. (Signals are only seen from the main thread;
/// elsewhere the computation runs to its end, as Python's own calls do.)
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    f: impl FnOnce() -> epiflex::Result<T> + Send + 'static,
) -> PyResult<T> {
    interruptible_with(py, f, |_| Ok(()))
}

/// A job for a worker thread.
type Job = Box<dyn FnOnce() + Send + 'static>;

/// The idle worker threads, each the sender of its job queue. Starting a thread
/// with its 8 MB stack for every call cost 170 us, more than half of a small
/// relaxation's call (docs/benchmarks.md, "A Python call over the same call in
/// Rust"); a worker is started only when none is idle (calls from several
/// Python threads at once each get one) and kept for the next call.
static IDLE: std::sync::Mutex<Vec<mpsc::Sender<Job>>> = std::sync::Mutex::new(Vec::new());

/// An idle worker, or a new one (the stack of the CLI's main thread: deep
/// recursion is not expected, but the default 2 MB of a spawned thread is less
/// than the CLI has). A job that panics leaves its worker alive.
fn worker() -> PyResult<mpsc::Sender<Job>> {
    if let Some(w) = IDLE.lock().unwrap_or_else(|e| e.into_inner()).pop() {
        return Ok(w);
    }
    let (tx, rx) = mpsc::channel::<Job>();
    std::thread::Builder::new()
        .name("epiflex-worker".into())
        .stack_size(8 << 20)
        .spawn(move || {
            for job in rx {
                let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(job));
            }
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start a thread: {e}")))?;
    Ok(tx)
}

/// [`interruptible`], calling `tick` with the GIL at every check (a progress
/// display); an exception from `tick` stops the computation as Ctrl-C does.
fn interruptible_with<T: Send + 'static>(
    py: Python<'_>,
    f: impl FnOnce() -> epiflex::Result<T> + Send + 'static,
    mut tick: impl FnMut(Python<'_>) -> PyResult<()> + Send,
) -> PyResult<T> {
    py.detach(|| {
        let token = Token::new();
        let (tx, rx) = mpsc::channel();
        let t = token.clone();
        let job: Job = Box::new(move || {
            let _ = tx.send(t.scope(f));
        });
        let w = worker()?;
        w.send(job)
            .map_err(|_| PyRuntimeError::new_err("the computation's thread ended"))?;
        // back to the idle list once this call has its result
        let _back = ReturnOnDrop(Some(w));
        wait(&rx, &token, &mut tick)
    })
}

/// A worker's sender that returns to the idle list when the call is done.
struct ReturnOnDrop(Option<mpsc::Sender<Job>>);

impl Drop for ReturnOnDrop {
    fn drop(&mut self) {
        if let Some(w) = self.0.take() {
            IDLE.lock().unwrap_or_else(|e| e.into_inner()).push(w);
        }
    }
}

/// The job's result, checking Python's signals (and `tick`) every 50 ms.
fn wait<T>(
    rx: &mpsc::Receiver<epiflex::Result<T>>,
    token: &Token,
    tick: &mut impl FnMut(Python<'_>) -> PyResult<()>,
) -> PyResult<T> {
    loop {
        match rx.recv_timeout(Duration::from_millis(50)) {
            Ok(r) => return r.map_err(err),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = Python::attach(|py| {
                    py.check_signals()?;
                    tick(py)
                }) {
                    token.cancel();
                    let _ = rx.recv();
                    return Err(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err("the computation's thread panicked"));
            }
        }
    }
}

/// A JSON value as text (the Python side turns it into dicts).
/// A result's JSON text (its keys sorted, as the CLI's `--json`).
fn text(x: &impl serde::Serialize) -> String {
    serde_json::to_value(x)
        .expect("a result serialises to JSON")
        .to_string()
}

/// Material parameters, validated by the library (the model document's ranges): gamma > 0,
/// abs(delta) < gamma, bm_rigidity >= 0, stroma_modulus >= 0, area_modulus > 0,
/// cell_area > 0, n_cells >= 3; strain_reference "stress-free" (L* = N w*) or
/// "paper" (N w0); stroma_model "winkler", "half-space", "layer" (with
/// stroma_depth > 0 and stroma_poisson, 0 <= nu < 0.5, default 0.45), "bed" or
/// "fluid" (local springs of fixed stiffness, docs/model.md, "Local foundations");
/// geometry "strip" or "ring" (a closed ring around a lumen, docs/model.md,
/// "Rings"), with apical "inside" or "outside", lumen_pressure or a fixed
/// lumen_area > 0, and environment_stiffness >= 0 with environment_model
/// "winkler" (springs) or "elastic" (a continuum, its Poisson ratio
/// environment_poisson, default 0.45) (a ring's only).
///
/// >>> p = Params(delta=0.5, n_cells=30)
/// >>> p.delta, p.n_cells, p == Params(gamma=4.0, delta=0.5, n_cells=30)
/// (0.5, 30, True)
/// >>> Params(delta=5.0)
/// Traceback (most recent call last):
/// ...
/// epiflex.ParameterError: parameter delta = 5 is out of range: allowed |delta| < gamma = 4 (both tensions positive)
#[pyclass(eq, frozen, module = "epiflex")]
#[derive(Clone, PartialEq)]
struct Params {
    inner: epiflex::Params,
    /// A ring's own parameters; None for the strip.
    ring: Option<RingExtra>,
}

/// What a ring adds to the cells' parameters (docs/model.md, "Rings").
#[derive(Clone, Copy, PartialEq)]
struct RingExtra {
    apical: Apical,
    lumen_pressure: f64,
    environment_stiffness: f64,
    environment_model: EnvironmentModel,
    environment_poisson: Option<f64>,
    lumen_area: Option<f64>,
}

fn reference_name(r: StrainReference) -> &'static str {
    match r {
        StrainReference::StressFree => "stress-free",
        StrainReference::Paper => "paper",
    }
}

/// A count from Python (an int of any sign) as usize, >= `min`: a negative count
/// named as a parameter error, not an OverflowError.
fn count(name: &'static str, v: i64, min: i64) -> PyResult<usize> {
    if v < min {
        return Err(bad(name, v, format!("an integer >= {min}")));
    }
    Ok(v as usize)
}

fn counts(name: &'static str, v: Option<i64>, min: i64) -> PyResult<Option<usize>> {
    v.map(|v| count(name, v, min)).transpose()
}

/// N checked as the CLI checks --n-cells (a negative count named, not an overflow).
fn cells_of(n: i64) -> PyResult<usize> {
    let max = epiflex::params::MAX_CELLS;
    if n < 3 || n as u64 > max as u64 {
        return Err(bad("n_cells", n, format!("integer 3 <= n_cells <= {max}")));
    }
    Ok(n as usize)
}

/// The strain reference named as the CLI's --strain-reference.
fn reference_of(name: &str) -> PyResult<StrainReference> {
    match name {
        "stress-free" => Ok(StrainReference::StressFree),
        "paper" => Ok(StrainReference::Paper),
        other => Err(bad("strain_reference", other, "stress-free or paper")),
    }
}

#[pymethods]
impl Params {
    #[new]
    #[pyo3(signature = (gamma=4.0, delta=0.0, bm_rigidity=0.0, stroma_modulus=0.0, area_modulus=100.0, cell_area=1.0, n_cells=20, strain_reference="stress-free", stroma_model="winkler", stroma_depth=None, stroma_poisson=None, geometry="strip", apical=None, lumen_pressure=None, environment_stiffness=None, lumen_area=None, environment_model=None, environment_poisson=None, young_modulus=0.0, poisson_ratio=0.3))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        gamma: f64,
        delta: f64,
        bm_rigidity: f64,
        stroma_modulus: f64,
        area_modulus: f64,
        cell_area: f64,
        n_cells: i64,
        strain_reference: &str,
        stroma_model: &str,
        stroma_depth: Option<f64>,
        stroma_poisson: Option<f64>,
        geometry: &str,
        apical: Option<&str>,
        lumen_pressure: Option<f64>,
        environment_stiffness: Option<f64>,
        lumen_area: Option<f64>,
        environment_model: Option<&str>,
        environment_poisson: Option<f64>,
        young_modulus: f64,
        poisson_ratio: f64,
    ) -> PyResult<Self> {
        let n_cells = cells_of(n_cells)?;
        let reference = reference_of(strain_reference)?;
        let inner = epiflex::Params {
            gamma,
            delta,
            bm_rigidity,
            stroma_modulus,
            area_modulus,
            cell_area,
            reference,
            stroma: Stroma::from_parts(stroma_model, stroma_depth, stroma_poisson).map_err(err)?,
            young_modulus,
            poisson_ratio,
            ..epiflex::Params::new(n_cells)
        };
        inner.validate().map_err(err)?;
        let ring = match geometry {
            "strip" => {
                for (given, name) in [
                    (apical.is_some(), "apical"),
                    (lumen_pressure.is_some(), "lumen_pressure"),
                    (environment_stiffness.is_some(), "environment_stiffness"),
                    (lumen_area.is_some(), "lumen_area"),
                    (environment_model.is_some(), "environment_model"),
                    (environment_poisson.is_some(), "environment_poisson"),
                ] {
                    if given {
                        return Err(bad(name, "given", "only with geometry=\"ring\""));
                    }
                }
                None
            }
            "ring" => {
                let extra = RingExtra {
                    apical: Apical::parse(apical.unwrap_or("inside")).map_err(err)?,
                    lumen_pressure: lumen_pressure.unwrap_or(0.0),
                    environment_stiffness: environment_stiffness.unwrap_or(0.0),
                    environment_model: EnvironmentModel::parse(
                        environment_model.unwrap_or("winkler"),
                    )
                    .map_err(err)?,
                    environment_poisson,
                    lumen_area,
                };
                extra.of(inner, 0.0).validate().map_err(err)?;
                Some(extra)
            }
            other => return Err(bad("geometry", other, "strip or ring")),
        };
        Ok(Params { inner, ring })
    }

    fn __repr__(&self) -> String {
        let p = &self.inner;
        let mut s = format!(
            "Params(gamma={:?}, delta={:?}, bm_rigidity={:?}, stroma_modulus={:?}, area_modulus={:?}, cell_area={:?}, n_cells={}, strain_reference={:?}, stroma_model={:?}",
            p.gamma,
            p.delta,
            p.bm_rigidity,
            p.stroma_modulus,
            p.area_modulus,
            p.cell_area,
            p.n_cells,
            reference_name(p.reference),
            p.stroma.name()
        );
        if let Stroma::Layer { depth, poisson } = p.stroma {
            s += &format!(", stroma_depth={depth:?}, stroma_poisson={poisson:?}");
        }
        if p.has_bulk() {
            s += &format!(
                ", young_modulus={:?}, poisson_ratio={:?}",
                p.young_modulus, p.poisson_ratio
            );
        }
        if let Some(r) = &self.ring {
            s += &format!(
                ", geometry='ring', apical={:?}, lumen_pressure={:?}, environment_stiffness={:?}",
                r.apical.name(),
                r.lumen_pressure,
                r.environment_stiffness
            );
            if let Some(a) = r.lumen_area {
                s += &format!(", lumen_area={a:?}");
            }
            if r.environment_model != EnvironmentModel::Winkler {
                s += &format!(", environment_model={:?}", r.environment_model.name());
            }
            if let Some(nu) = r.environment_poisson {
                s += &format!(", environment_poisson={nu:?}");
            }
        }
        s + ")"
    }

    /// The constructor's keyword arguments as a dict (`Params(**p.to_dict()) == p`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let p = &self.inner;
        let d = pyo3::types::PyDict::new(py);
        d.set_item("gamma", p.gamma)?;
        d.set_item("delta", p.delta)?;
        d.set_item("bm_rigidity", p.bm_rigidity)?;
        d.set_item("stroma_modulus", p.stroma_modulus)?;
        d.set_item("area_modulus", p.area_modulus)?;
        d.set_item("cell_area", p.cell_area)?;
        d.set_item("n_cells", p.n_cells)?;
        d.set_item("strain_reference", reference_name(p.reference))?;
        d.set_item("stroma_model", p.stroma.name())?;
        if let Stroma::Layer { depth, poisson } = p.stroma {
            d.set_item("stroma_depth", depth)?;
            d.set_item("stroma_poisson", poisson)?;
        }
        d.set_item("young_modulus", p.young_modulus)?;
        d.set_item("poisson_ratio", p.poisson_ratio)?;
        if let Some(r) = &self.ring {
            d.set_item("geometry", "ring")?;
            d.set_item("apical", r.apical.name())?;
            d.set_item("lumen_pressure", r.lumen_pressure)?;
            d.set_item("environment_stiffness", r.environment_stiffness)?;
            if let Some(a) = r.lumen_area {
                d.set_item("lumen_area", a)?;
            }
            if r.environment_model != EnvironmentModel::Winkler {
                d.set_item("environment_model", r.environment_model.name())?;
            }
            if let Some(nu) = r.environment_poisson {
                d.set_item("environment_poisson", nu)?;
            }
        }
        Ok(d)
    }

    /// A copy with the fields given changed, validated again (as
    /// `dataclasses.replace`): `p.replace(delta=0.8)`.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(
        slf: &Bound<'py, Self>,
        changes: Option<&Bound<'py, pyo3::types::PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let d = slf.get().to_dict(slf.py())?;
        if let Some(c) = changes {
            d.update(c.as_mapping())?;
        }
        slf.get_type().call((), Some(&d))
    }

    /// For pickling (Dask sends Params to workers): the constructor with
    /// [`Params::to_dict`]'s keywords, as `functools.partial(Params, **d)()`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, ())> {
        let py = slf.py();
        let kw = slf.get().to_dict(py)?;
        let partial = py
            .import("functools")?
            .getattr("partial")?
            .call((slf.get_type(),), Some(&kw))?;
        Ok((partial, ()))
    }

    /// "strip" or "ring".
    #[getter]
    fn geometry(&self) -> &'static str {
        if self.ring.is_some() { "ring" } else { "strip" }
    }
    /// A ring's lumen side, "inside" or "outside"; None for the strip.
    #[getter]
    fn apical(&self) -> Option<&'static str> {
        self.ring.map(|r| r.apical.name())
    }
    /// A ring's lumen pressure (0 for the strip).
    #[getter]
    fn lumen_pressure(&self) -> f64 {
        self.ring.map_or(0.0, |r| r.lumen_pressure)
    }
    /// A ring's environment stiffness (0 for the strip).
    #[getter]
    fn environment_stiffness(&self) -> f64 {
        self.ring.map_or(0.0, |r| r.environment_stiffness)
    }
    /// A ring's environment model, "winkler" or "elastic" (None for the strip).
    #[getter]
    fn environment_model(&self) -> Option<&'static str> {
        self.ring.map(|r| r.environment_model.name())
    }
    /// A ring's elastic environment's Poisson ratio (None unless given).
    #[getter]
    fn environment_poisson(&self) -> Option<f64> {
        self.ring.and_then(|r| r.environment_poisson)
    }
    /// A ring's fixed lumen area (None at a given pressure, and for the strip).
    #[getter]
    fn lumen_area(&self) -> Option<f64> {
        self.ring.and_then(|r| r.lumen_area)
    }
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.gamma
    }
    #[getter]
    fn delta(&self) -> f64 {
        self.inner.delta
    }
    #[getter]
    fn bm_rigidity(&self) -> f64 {
        self.inner.bm_rigidity
    }
    #[getter]
    fn stroma_modulus(&self) -> f64 {
        self.inner.stroma_modulus
    }
    #[getter]
    fn area_modulus(&self) -> f64 {
        self.inner.area_modulus
    }
    #[getter]
    fn cell_area(&self) -> f64 {
        self.inner.cell_area
    }
    /// The cells' bulk Young's modulus E (0: no bulk elasticity).
    #[getter]
    fn young_modulus(&self) -> f64 {
        self.inner.young_modulus
    }
    /// The cells' bulk Poisson ratio.
    #[getter]
    fn poisson_ratio(&self) -> f64 {
        self.inner.poisson_ratio
    }
    #[getter]
    fn n_cells(&self) -> usize {
        self.inner.n_cells
    }
    #[getter]
    fn strain_reference(&self) -> &'static str {
        reference_name(self.inner.reference)
    }
    #[getter]
    fn stroma_model(&self) -> &'static str {
        self.inner.stroma.name()
    }
    #[getter]
    fn stroma_depth(&self) -> Option<f64> {
        match self.inner.stroma {
            Stroma::Layer { depth, .. } => Some(depth),
            _ => None,
        }
    }
    #[getter]
    fn stroma_poisson(&self) -> Option<f64> {
        match self.inner.stroma {
            Stroma::Layer { poisson, .. } => Some(poisson),
            _ => None,
        }
    }
    /// h = sqrt(Gamma a), the height of the flat incompressible cell (the paper's h).
    #[getter]
    fn h(&self) -> f64 {
        self.inner.h()
    }
}

impl Params {
    fn of(p: &epiflex::Params) -> Params {
        Params {
            inner: epiflex::Params { strain: 0.0, ..*p },
            ring: None,
        }
    }

    /// The ring's validated parameters with N cells and the environment's strain.
    fn ring_of(&self, n_cells: Option<i64>, strain: f64) -> PyResult<Option<RingParams>> {
        let Some(extra) = self.ring else {
            return Ok(None);
        };
        let r = extra.of(self.with_cells(n_cells)?, strain);
        r.validate().map_err(err)?;
        Ok(Some(r))
    }

    /// The strip's parameters: an error for a ring, which only `relax` and
    /// `threshold` take so far.
    fn strip(&self) -> PyResult<epiflex::Params> {
        if self.ring.is_some() {
            return Err(bad(
                "geometry",
                "ring",
                "strip here: only relax and threshold take a ring so far",
            ));
        }
        Ok(self.inner)
    }

    /// The parameters with N replaced where given.
    fn with_cells(&self, n_cells: Option<i64>) -> PyResult<epiflex::Params> {
        let mut p = self.inner;
        if let Some(n) = n_cells {
            p.n_cells = cells_of(n)?;
        }
        Ok(p)
    }
}

impl RingExtra {
    fn of(&self, cells: epiflex::Params, strain: f64) -> RingParams {
        RingParams {
            cells: epiflex::Params { strain, ..cells },
            apical: self.apical,
            lumen_pressure: self.lumen_pressure,
            environment_stiffness: self.environment_stiffness,
            environment_model: self.environment_model,
            environment_poisson: self.environment_poisson,
            lumen_area: self.lumen_area,
        }
    }
}

/// A tissue state: its parameters, the periodic box length and the basal and
/// apical vertices ((N, 2) float64 arrays), checked as a state file is; the
/// strain follows from the box. `relax` returns one; `energy` and
/// `relax(from_state=...)` take one back; `load` and `save` read and write
/// state files (`relax --out`'s state.json).
///
/// >>> s = relax(Params(), 0.02).state
/// >>> s.basal.shape, round(s.strain, 12)
/// ((20, 2), 0.02)
/// >>> State(s.params, s.basal, s.apical, s.box_length) == s
/// True
#[pyclass(frozen, module = "epiflex")]
#[derive(Clone)]
struct State {
    params: epiflex::Params,
    tissue: Tissue,
}

fn rows_of(a: &PyReadonlyArray2<'_, f64>, what: &'static str) -> PyResult<Vec<[f64; 2]>> {
    let a = a.as_array();
    if a.ncols() != 2 {
        return Err(bad(
            what,
            format!("an array of shape {:?}", a.shape()),
            "an (N, 2) array of x, y",
        ));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

fn array<'py>(py: Python<'py>, pts: Vec<[f64; 2]>) -> Bound<'py, PyArray2<f64>> {
    let n = pts.len();
    let flat: Vec<f64> = pts.into_iter().flatten().collect();
    Array2::from_shape_vec((n, 2), flat)
        .expect("n rows of 2")
        .into_pyarray(py)
}

#[pymethods]
impl State {
    /// A state from its vertices, checked as a state file is (N vertices on each
    /// surface, finite, a positive box, no crossed or inverted cells); the strain
    /// follows from the box length.
    #[new]
    fn new(
        params: &Params,
        basal: PyReadonlyArray2<'_, f64>,
        apical: PyReadonlyArray2<'_, f64>,
        box_length: f64,
    ) -> PyResult<Self> {
        let p = &params.strip()?;
        let (basal, apical) = (rows_of(&basal, "basal")?, rows_of(&apical, "apical")?);
        let file = StateFile {
            params: StateParams {
                n_cells: basal.len() as i64,
                ..StateParams::of(p)
            },
            box_length,
            basal,
            apical,
        };
        let (params, tissue) = file.checked(p.reference, None).map_err(err)?;
        Ok(State { params, tissue })
    }

    /// Reads a state file (`relax --out`'s state.json).
    #[staticmethod]
    #[pyo3(signature = (path, strain_reference="stress-free"))]
    fn load(path: std::path::PathBuf, strain_reference: &str) -> PyResult<Self> {
        let r = reference_of(strain_reference)?;
        let (params, tissue) = epiflex::io::read_state(&path, r).map_err(err)?;
        Ok(State { params, tissue })
    }

    /// Writes the state file (atomically), which `epiflex energy --state` reads.
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        epiflex::io::write_state(&path, &self.params, &self.tissue).map_err(err)
    }

    /// The state file's JSON as text.
    fn to_json(&self) -> String {
        serde_json::to_string(&StateFile::new(&self.params, &self.tissue))
            .expect("a state serialises")
    }

    /// Basal vertices b_i, an (N, 2) float64 array (a copy).
    #[getter]
    fn basal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let n = self.tissue.n_cells() as isize;
        array(py, (0..n).map(|i| self.tissue.basal(i)).collect())
    }
    /// Apical vertices a_i, an (N, 2) float64 array (a copy).
    #[getter]
    fn apical<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let n = self.tissue.n_cells() as isize;
        array(py, (0..n).map(|i| self.tissue.apical(i)).collect())
    }
    /// Each cell's thickness normal to the tissue's mid-line (the mean of its two
    /// lateral edges'), an (N,) float64 array: what `relax --svg` and `mode`
    /// colour the cells by, under the colour bar's label `THICKNESS_LABEL`.
    #[getter]
    fn thickness<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_vec(py, self.tissue.cell_thickness())
    }
    /// The periodic box length Lx.
    #[getter]
    fn box_length(&self) -> f64 {
        self.tissue.box_length
    }
    /// The compressive strain of the box (from the parameters' reference length).
    #[getter]
    fn strain(&self) -> f64 {
        self.params.strain
    }
    #[getter]
    fn n_cells(&self) -> usize {
        self.params.n_cells
    }
    /// The material parameters (N from the state).
    #[getter]
    fn params(&self) -> Params {
        Params::of(&self.params)
    }
    fn __repr__(&self) -> String {
        format!(
            "State(n_cells={}, box_length={:?}, strain={:?})",
            self.params.n_cells, self.tissue.box_length, self.params.strain
        )
    }
    /// The same material and vertices in the same box (the strain follows from
    /// the box, so it is not compared: a state file rounds it in its last digit).
    fn __eq__(&self, other: &State) -> bool {
        let material = |p: &epiflex::Params| epiflex::Params { strain: 0.0, ..*p };
        material(&self.params) == material(&other.params) && self.tissue == other.tissue
    }
    /// For pickling: the state file's JSON.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (String, &'static str))> {
        let py = slf.py();
        let from_json = py.import("epiflex")?.getattr("_state_from_json")?;
        let s = slf.get();
        Ok((from_json, (s.to_json(), reference_name(s.params.reference))))
    }
}

/// A state from the state file's JSON text.
#[pyfunction]
#[pyo3(signature = (text, strain_reference="stress-free"))]
fn state_from_json(text: &str, strain_reference: &str) -> PyResult<State> {
    let r = reference_of(strain_reference)?;
    let file: StateFile = serde_json::from_str(text).map_err(|e| {
        err(epiflex::Error::InvalidState {
            location: None,
            message: e.to_string(),
        })
    })?;
    let (params, tissue) = file.checked(r, None).map_err(err)?;
    Ok(State { params, tissue })
}

/// `epiflex energy --state ... --json` of a state, as text.
#[pyfunction]
fn energy_json(state: &State) -> PyResult<String> {
    epiflex::commands::energy(&state.params, &state.tissue)
        .map(|r| text(&r))
        .map_err(err)
}

/// A ring's state file (its JSON text, as `RingRelaxResult.state` holds it)
/// checked as `relax --geometry ring --from-state` checks one.
fn ring_state_of(text: &str) -> PyResult<(RingParams, epiflex::ring::Ring)> {
    let file: epiflex::io::RingStateFile = serde_json::from_str(text).map_err(|e| {
        err(epiflex::Error::InvalidState {
            location: None,
            message: format!("a ring's state: {e}"),
        })
    })?;
    file.checked(None).map_err(err)
}

/// `epiflex energy --state ring.json --json` of a ring's state (its JSON text).
#[pyfunction]
fn ring_energy_json(state: &str) -> PyResult<String> {
    let (r, ring) = ring_state_of(state)?;
    epiflex::commands::ring_energy(&r, &ring)
        .map(|e| text(&e))
        .map_err(err)
}

/// `epiflex relax --geometry ring --from-state ... --json` (as text, the
/// relaxed ring's state under "_state"): the ring `state` (JSON text) relaxed
/// with its own parameters, or with `params` (a ring of the same N and side).
#[pyfunction]
#[pyo3(signature = (state, params=None, method="newton", tol=1e-10, step_tol=1e-6, max_iter=None))]
fn relax_ring_state(
    py: Python<'_>,
    state: &str,
    params: Option<&Params>,
    method: &str,
    tol: f64,
    step_tol: f64,
    max_iter: Option<i64>,
) -> PyResult<String> {
    let (own, start) = ring_state_of(state)?;
    let r = match params {
        None => own,
        Some(p) => {
            let Some(r) = p.ring_of(Some(own.cells.n_cells as i64), own.cells.strain)? else {
                return Err(bad(
                    "params",
                    "a strip's",
                    "a ring's (geometry=\"ring\") for a ring's state",
                ));
            };
            if r.apical != own.apical {
                return Err(bad(
                    "apical",
                    r.apical.name(),
                    format!(
                        "the state's side, {} (its cells would turn inside out)",
                        own.apical.name()
                    ),
                ));
            }
            r
        }
    };
    let method = method_of(method)?;
    let o = epiflex::commands::RelaxOptions {
        method,
        settings: Settings {
            tol: positive("tol", tol)?,
            step_tol: positive("step_tol", step_tol)?,
            max_iter: counts("max_iter", max_iter, 1)?
                .unwrap_or(epiflex::commands::ring_max_iter(&r, method)),
        },
        ..epiflex::commands::RelaxOptions::default()
    };
    let done = interruptible(py, move || {
        epiflex::commands::relax_ring_from(&r, &start, &o, &mut epiflex::minimize::Silent)
    })?;
    let mut v = serde_json::to_value(&done).expect("a result serialises to JSON");
    v["_state"] = serde_json::to_value(epiflex::io::RingStateFile::new(&r, &done.ring))
        .expect("a state serialises");
    Ok(v.to_string())
}

/// `epiflex threshold --json`, as text.
#[pyfunction]
#[pyo3(signature = (params, n_cells=None, mode=1, all_modes=false, method="bloch", control=None, threshold_only=false))]
#[allow(clippy::too_many_arguments)]
fn threshold_json(
    py: Python<'_>,
    params: &Params,
    n_cells: Option<i64>,
    mode: i64,
    all_modes: bool,
    method: &str,
    control: Option<&str>,
    threshold_only: bool,
) -> PyResult<String> {
    if let Some(r) = params.ring_of(n_cells, 0.0)? {
        if mode != 1 || all_modes || method != "bloch" {
            return Err(bad(
                "mode",
                mode,
                "a ring's threshold is over every angular mode: no mode, all_modes or method",
            ));
        }
        use epiflex::stability::ring::ring_threshold;
        let control = control_of(control, &r)?;
        return py
            .detach(move || ring_threshold(&r, control).map(|t| text(&t)))
            .map_err(err);
    }
    if let Some(c) = control {
        return Err(bad("control", c, "only for a ring (geometry=\"ring\")"));
    }
    let p = params.with_cells(n_cells)?;
    let by_relaxation = match method {
        "bloch" => false,
        "relax" => true,
        other => return Err(bad("method", other, "bloch or relax")),
    };
    if mode < 1 {
        return Err(bad("mode", mode, "integer 1 <= mode <= n_cells / 2"));
    }
    let o = epiflex::commands::ThresholdOptions {
        mode: mode as usize,
        all_modes,
        by_relaxation,
        threshold_only,
    };
    let run = move || epiflex::commands::threshold(&p, &o).map(|r| text(&r));
    if by_relaxation {
        interruptible(py, run)
    } else {
        py.detach(run).map_err(err)
    }
}

/// `epiflex optimum --json`, as text.
#[pyfunction]
#[pyo3(signature = (params, n_min=None, n_max=None, box_cells=None))]
fn optimum_json(
    py: Python<'_>,
    params: &Params,
    n_min: Option<i64>,
    n_max: Option<i64>,
    box_cells: Option<i64>,
) -> PyResult<String> {
    let p = params.strip()?;
    let o = epiflex::commands::OptimumOptions {
        n_min: counts("n_min", n_min, 0)?,
        n_max: counts("n_max", n_max, 0)?,
        box_cells: counts("box_cells", box_cells, 0)?,
    };
    interruptible(py, move || {
        epiflex::commands::optimum(&p, &o).map(|r| text(&r))
    })
}

/// `epiflex theory --json`, as text.
#[pyfunction]
#[pyo3(signature = (params, length=None))]
fn theory_json(py: Python<'_>, params: &Params, length: Option<f64>) -> PyResult<String> {
    let p = params.strip()?;
    py.detach(|| epiflex::commands::theory(&p, length).map(|r| text(&r)))
        .map_err(err)
}

fn method_of(name: &str) -> PyResult<Method> {
    match name {
        "newton" => Ok(Method::Newton),
        "fire" => Ok(Method::Fire),
        "gd" => Ok(Method::Gd),
        other => Err(bad("method", other, "newton, fire or gd")),
    }
}

fn positive(name: &'static str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(bad(name, v, "a positive number"))
    }
}

/// `epiflex relax --json` (as text) and the relaxed state.
#[pyfunction]
#[pyo3(signature = (params=None, strain=None, n_cells=None, from_state=None, perturb=0.05, harmonic=1, noise=0.0, seed=0, method="newton", tol=1e-10, step_tol=1e-6, max_iter=None))]
#[allow(clippy::too_many_arguments)]
fn relax(
    py: Python<'_>,
    params: Option<&Params>,
    strain: Option<f64>,
    n_cells: Option<i64>,
    from_state: Option<&State>,
    perturb: f64,
    harmonic: i64,
    noise: f64,
    seed: i64,
    method: &str,
    tol: f64,
    step_tol: f64,
    max_iter: Option<i64>,
) -> PyResult<(String, Option<State>)> {
    let method = method_of(method)?;
    let settings = Settings {
        tol: positive("tol", tol)?,
        step_tol: positive("step_tol", step_tol)?,
        max_iter: counts("max_iter", max_iter, 1)?.unwrap_or(method.default_max_iter()),
    };
    for (name, v) in [
        ("strain", strain),
        ("perturb", Some(perturb)),
        ("noise", Some(noise)),
    ] {
        if let Some(v) = v.filter(|v| !v.is_finite()) {
            return Err(bad(name, v, "a finite number"));
        }
    }
    let ring = params
        .map(|p| p.ring_of(n_cells, strain.unwrap_or(0.0)))
        .transpose()?
        .flatten();
    let settings = match (&ring, max_iter) {
        (Some(r), None) => Settings {
            max_iter: epiflex::commands::ring_max_iter(r, method),
            ..settings
        },
        _ => settings,
    };
    let o = epiflex::commands::RelaxOptions {
        perturb,
        harmonic: count("harmonic", harmonic, 0)?,
        noise,
        seed: count("seed", seed, 0)? as u64,
        method,
        settings,
    };
    if let Some(r) = ring {
        if from_state.is_some() {
            return Err(bad(
                "from_state",
                "given",
                "a ring's state (a dict, RingRelaxResult.state) for a ring, not a strip's State",
            ));
        }
        let done = interruptible(py, move || {
            epiflex::commands::relax_ring(&r, &o, &mut epiflex::minimize::Silent)
        })?;
        // the relaxed ring as its state file's JSON under "_state" (Python takes
        // it off: the rest is the CLI's --json)
        let mut v = serde_json::to_value(&done).expect("a result serialises to JSON");
        v["_state"] = serde_json::to_value(epiflex::io::RingStateFile::new(&r, &done.ring))
            .expect("a state serialises");
        return Ok((v.to_string(), None));
    }
    let (p, start) = match from_state {
        Some(s) => {
            if strain.is_some() || n_cells.is_some() {
                return Err(bad(
                    if strain.is_some() {
                        "strain"
                    } else {
                        "n_cells"
                    },
                    strain.map_or_else(|| format!("{n_cells:?}"), |e| e.to_string()),
                    "not with from_state (its box length sets the strain, its vertices N)",
                ));
            }
            // the material given overrides the state's (its N and box stay)
            let mut p = match params {
                Some(m) => epiflex::Params {
                    n_cells: s.params.n_cells,
                    ..m.strip()?
                },
                None => s.params,
            };
            p.strain = p.strain_of_box(s.tissue.box_length);
            p.validate().map_err(err)?;
            (p, s.tissue.clone())
        }
        None => {
            let base = params.map_or_else(|| epiflex::Params::new(20), |m| m.inner);
            let p = epiflex::Params {
                strain: strain.unwrap_or(0.0),
                ..Params {
                    inner: base,
                    ring: None,
                }
                .with_cells(n_cells)?
            };
            p.validate().map_err(err)?;
            (p, epiflex::commands::relax_start(&p, &o).map_err(err)?)
        }
    };
    let r = interruptible(py, move || {
        let model = epiflex::Model::new(&p)?;
        epiflex::continuation::relax(
            &model,
            &start,
            method,
            &settings,
            &mut epiflex::minimize::Silent,
        )
    })?;
    let json = text(&r);
    Ok((
        json,
        Some(State {
            params: p,
            tissue: r.tissue,
        }),
    ))
}

/// `epiflex branch --json` (as text), its table (branch.csv's text) and the
/// state of every point. `progress`, if given, is called as progress(strain,
/// strain_max, points) as points are accepted (every 50 ms at most) and at the end.
/// A ring's control by name, or the default: the strain with an environment,
/// else the pressure.
fn control_of(
    control: Option<&str>,
    r: &RingParams,
) -> PyResult<epiflex::stability::ring::RingControl> {
    use epiflex::stability::ring::RingControl;
    match control {
        Some(c) => RingControl::parse(c).map_err(err),
        None if r.environment_stiffness > 0.0 => Ok(RingControl::Strain),
        None => Ok(RingControl::Pressure),
    }
}

/// `epiflex branch --geometry ring --json` (as text), each point's ring as its
/// state file under "_states" (Python takes them off).
#[pyfunction]
#[pyo3(signature = (params, to, n_cells=None, control=None, points=12, first_step=1e-3, tol=1e-10, step_tol=1e-6))]
#[allow(clippy::too_many_arguments)]
fn ring_branch(
    py: Python<'_>,
    params: &Params,
    to: f64,
    n_cells: Option<i64>,
    control: Option<&str>,
    points: i64,
    first_step: f64,
    tol: f64,
    step_tol: f64,
) -> PyResult<String> {
    let Some(r) = params.ring_of(n_cells, 0.0)? else {
        return Err(bad(
            "geometry",
            "strip",
            "ring here: ring_branch follows a ring (a strip's branch is branch)",
        ));
    };
    let control = control_of(control, &r)?;
    let s = epiflex::branch::ring::RingBranchSettings {
        end: to,
        points: count("points", points, 2)?,
        first_step,
        settings: Settings {
            tol: positive("tol", tol)?,
            step_tol: positive("step_tol", step_tol)?,
            max_iter: epiflex::commands::ring_branch_max_iter(
                &r,
                control,
                epiflex::minimize::Method::Newton,
            ),
        },
    };
    let b = interruptible(py, move || {
        epiflex::branch::ring::ring_branch(&r, control, &s, &mut |_| {})
    })?;
    let mut v = serde_json::to_value(&b).expect("a result serialises to JSON");
    v["_states"] = b
        .points
        .iter()
        .map(|q| {
            serde_json::to_value(epiflex::io::RingStateFile::new(
                &control.set(&b.params, q.control),
                &q.ring,
            ))
        })
        .collect::<Result<Vec<_>, _>>()
        .expect("a state serialises")
        .into();
    Ok(v.to_string())
}

#[pyfunction]
#[pyo3(signature = (params, strain_max, n_cells=None, first_step=1e-3, max_points=400, tol=1e-10, step_tol=1e-6, progress=None))]
#[allow(clippy::too_many_arguments)]
fn branch(
    py: Python<'_>,
    params: &Params,
    strain_max: f64,
    n_cells: Option<i64>,
    first_step: f64,
    max_points: i64,
    tol: f64,
    step_tol: f64,
    progress: Option<Py<PyAny>>,
) -> PyResult<(String, String, Vec<State>)> {
    params.strip()?;
    let p = params.with_cells(n_cells)?;
    let max_points = count("max_points", max_points, 3)?;
    let s = epiflex::branch::BranchSettings {
        first_step,
        max_points,
        tol: positive("tol", tol)?,
        step_tol: positive("step_tol", step_tol)?,
        ..epiflex::branch::BranchSettings::new(strain_max)
    };
    // the last point's strain (as bits) and the points so far, for `progress`
    use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering::Relaxed};
    let (strain, points) = (
        std::sync::Arc::new(AtomicU64::new(f64::NAN.to_bits())),
        std::sync::Arc::new(AtomicUsize::new(0)),
    );
    let (strain_w, points_w) = (strain.clone(), points.clone());
    let mut shown = 0;
    let mut show = |py: Python<'_>| -> PyResult<()> {
        let k = points.load(Relaxed);
        if let Some(f) = &progress
            && k != shown
        {
            shown = k;
            f.call1(py, (f64::from_bits(strain.load(Relaxed)), strain_max, k))?;
        }
        Ok(())
    };
    let b = interruptible_with(
        py,
        move || {
            epiflex::branch::branch(&p, &s, &mut |q| {
                strain_w.store(q.strain.to_bits(), Relaxed);
                points_w.fetch_add(1, Relaxed);
            })
        },
        &mut show,
    )?;
    show(py)?;
    let states = b
        .points
        .iter()
        .map(|q| State {
            params: epiflex::Params {
                strain: q.strain,
                ..p
            },
            tissue: q.tissue.clone(),
        })
        .collect();
    Ok((text(&b), b.to_csv(), states))
}

/// `epiflex measure --json` (as text) and the measurements file (`--out`) of
/// two contours given as (M, 2) arrays, or of a contours CSV.
#[pyfunction]
#[pyo3(signature = (apical=None, basal=None, path=None, cell_area=None, n_cells=None, units="px"))]
fn measure(
    py: Python<'_>,
    apical: Option<PyReadonlyArray2<'_, f64>>,
    basal: Option<PyReadonlyArray2<'_, f64>>,
    path: Option<std::path::PathBuf>,
    cell_area: Option<f64>,
    n_cells: Option<i64>,
    units: &str,
) -> PyResult<(String, String)> {
    let unit = match (cell_area, counts("n_cells", n_cells, 1)?) {
        (Some(x), None) => epiflex::measure::Unit::CellArea(x),
        (None, Some(n)) => epiflex::measure::Unit::Cells(n),
        _ => {
            return Err(ParameterError::new_err(
                "give the unit of length: n_cells (cells counted in the image) or cell_area \
                 (in the image's units squared), one of them",
            ));
        }
    };
    use epiflex::measure::any::AnyContours;
    let (contours, source) = match (path, apical, basal) {
        (Some(path), None, None) => (
            AnyContours::from_file(&path).map_err(err)?,
            path.display().to_string(),
        ),
        (None, Some(a), Some(b)) => {
            let pts = |v: Vec<[f64; 2]>| v.into_iter().map(|[x, y]| (x, y)).collect::<Vec<_>>();
            let (a, b) = (pts(rows_of(&a, "apical")?), pts(rows_of(&b, "basal")?));
            let closed =
                epiflex::measure::ring::is_closed(&a) || epiflex::measure::ring::is_closed(&b);
            let c = if closed {
                AnyContours::Closed(epiflex::measure::ring::ClosedContours::new(a, b).map_err(err)?)
            } else {
                AnyContours::Open(epiflex::measure::Contours::new(a, b).map_err(err)?)
            };
            (c, "arrays".to_string())
        }
        _ => {
            return Err(ParameterError::new_err(
                "contours: give a CSV path, or apical and basal arrays",
            ));
        }
    };
    let contours = match contours {
        AnyContours::Open(c) => c,
        AnyContours::Closed(c) => {
            let m = py
                .detach(|| epiflex::measure::ring::measure_ring(&c, unit))
                .map_err(err)?;
            let json = serde_json::to_string(&m).expect("a measurement serialises");
            return Ok((json, m.to_toml(&source, units)));
        }
    };
    let m = py
        .detach(|| epiflex::measure::measure(&contours, unit))
        .map_err(err)?;
    let json = serde_json::to_string(&m).expect("a measurement serialises");
    Ok((json, m.to_toml(&source, units)))
}

/// TOML text as a table.
fn table_of(text: &str, source: &str) -> PyResult<toml::Table> {
    text.parse::<toml::Table>().map_err(|e| {
        // the library's own message (file:line and key) for a broken file
        match epiflex::infer::Problem::parse(text, source) {
            Err(le) => err(le),
            Ok(_) => ParameterError::new_err(format!("{source}: {e}")),
        }
    })
}

/// `epiflex infer --json` of a measurements file (TOML text), its sections
/// replaced by those of `extra` (TOML text), as text.
#[pyfunction]
#[pyo3(signature = (measurements, extra="{}", source="measurements"))]
fn infer_json(py: Python<'_>, measurements: &str, extra: &str, source: &str) -> PyResult<String> {
    let mut file = table_of(measurements, source)?;
    for (k, v) in table_of(extra, source)? {
        file.insert(k, v);
    }
    let text =
        toml::to_string(&file).map_err(|e| ParameterError::new_err(format!("{source}: {e}")))?;
    let problem = epiflex::infer::Problem::parse(&text, source).map_err(err)?;
    interruptible(py, move || {
        let r = problem.solve()?;
        Ok(serde_json::to_string(&r).expect("an inference serialises"))
    })
}

/// A sweep config's TOML text (Python writes a dict's as TOML, in its order) as a checked plan.
fn config_of(config: &str, source: &str) -> PyResult<epiflex::sweep::Plan> {
    epiflex::sweep::Plan::parse(config, source).map_err(err)
}

/// A sweep's rows: (header, rows of cells) of the points given (all where
/// None), in that order, exactly as `epiflex sweep` writes them. `progress`,
/// if given, is called as progress(done, total) while the points run (every
/// 50 ms when the count changed) and once at the end.
#[pyfunction]
#[pyo3(signature = (config, points=None, source="config", progress=None))]
fn sweep_rows(
    py: Python<'_>,
    config: &str,
    points: Option<Vec<i64>>,
    source: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Vec<String>, Vec<Vec<String>>)> {
    let c = config_of(config, source)?;
    let points = points
        .map(|v| {
            v.into_iter()
                .map(|i| count("points", i, 0))
                .collect::<PyResult<Vec<_>>>()
        })
        .transpose()?;
    let total = points.as_ref().map_or(c.len(), Vec::len);
    let done = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let done_w = done.clone();
    let mut shown = usize::MAX;
    let mut show = |py: Python<'_>| -> PyResult<()> {
        let d = done.load(std::sync::atomic::Ordering::Relaxed);
        if let Some(f) = &progress
            && d != shown
        {
            shown = d;
            f.call1(py, (d, total))?;
        }
        Ok(())
    };
    let rows = interruptible_with(
        py,
        move || epiflex::sweep::rows(&c, points.as_deref(), Some(&done_w)),
        &mut show,
    )?;
    show(py)?;
    Ok(rows)
}

/// A sweep config's CSV header and number of points (the config checked once).
#[pyfunction]
#[pyo3(signature = (config, source="config"))]
fn sweep_plan(config: &str, source: &str) -> PyResult<(Vec<String>, usize)> {
    let c = config_of(config, source)?;
    Ok((c.header(), c.len()))
}

#[pymodule]
fn _epiflex(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ParameterError", m.py().get_type::<ParameterError>())?;
    m.add("ConvergenceError", m.py().get_type::<ConvergenceError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("THICKNESS_LABEL", epiflex::render::THICKNESS_LABEL)?;
    m.add_class::<Params>()?;
    m.add_class::<State>()?;
    m.add_function(wrap_pyfunction!(state_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(energy_json, m)?)?;
    m.add_function(wrap_pyfunction!(ring_energy_json, m)?)?;
    m.add_function(wrap_pyfunction!(relax_ring_state, m)?)?;
    m.add_function(wrap_pyfunction!(threshold_json, m)?)?;
    m.add_function(wrap_pyfunction!(optimum_json, m)?)?;
    m.add_function(wrap_pyfunction!(theory_json, m)?)?;
    m.add_function(wrap_pyfunction!(relax, m)?)?;
    m.add_function(wrap_pyfunction!(branch, m)?)?;
    m.add_function(wrap_pyfunction!(ring_branch, m)?)?;
    m.add_function(wrap_pyfunction!(measure, m)?)?;
    m.add_function(wrap_pyfunction!(infer_json, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_rows, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_plan, m)?)?;
    Ok(())
}
