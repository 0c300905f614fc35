"""epiflex: the vertex model of epithelial cross-sections, its stability and
continuum theory, from Python.

Every function mirrors an ``epiflex`` command and returns the same numbers as
its ``--json`` (the Rust core computes them; nothing of the physics is in
Python). Lengths are in units of sqrt(A0), energies in Gamma_l sqrt(A0)
(docs/model.md).

>>> import epiflex
>>> p = epiflex.Params(gamma=4.0, delta=0.5)
>>> t = epiflex.threshold(p, n_cells=20)
>>> round(t.eps_c, 6), t.phase, t.bifurcation
(0.011046, 'anti', 'supercritical')
>>> r = epiflex.relax(p, strain=1.5 * t.eps_c)
>>> r.state.basal.shape, r.summary["min_eigenvalue"] > 0  # a minimum, certified
((20, 2), True)

Errors raise :class:`ParameterError` (a ``ValueError``) naming the parameter,
its value and the allowed range, or :class:`ConvergenceError` (a
``RuntimeError``). Long calls (relax, branch, sweep, infer) release the GIL and
stop at Ctrl-C with ``KeyboardInterrupt``.
"""

from __future__ import annotations

import copy
import io
import json
import os
from typing import Any, Mapping, Optional, Sequence, Union

from ._epiflex import (
    ConvergenceError,
    ParameterError,
    Params,
    State,
    THICKNESS_LABEL,
    __version__,
)
from . import _epiflex

__all__ = [
    "Params",
    "State",
    "ParameterError",
    "ConvergenceError",
    "threshold",
    "optimum",
    "theory",
    "energy",
    "relax",
    "branch",
    "sweep",
    "measure",
    "infer",
    "ThresholdResult",
    "OptimumResult",
    "TheoryResult",
    "EnergyResult",
    "RelaxResult",
    "RingRelaxResult",
    "RingThresholdResult",
    "RingBranchResult",
    "BranchResult",
    "MeasureResult",
    "RingMeasureResult",
    "InferResult",
    "THICKNESS_LABEL",
    "__version__",
]

PathLike = Union[str, "os.PathLike[str]"]


class _Result:
    """A command's result: its JSON as attributes (``r.eps_c``), items
    (``r["eps_c"]``) and :meth:`to_dict` (exactly the CLI's ``--json``)."""

    __slots__ = ("_data",)
    _shown: Sequence[str] = ()

    def __init__(self, data: Mapping[str, Any]):
        self._data = dict(data)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self._data[name]
        except KeyError:
            raise AttributeError(
                f"{type(self).__name__} has no field {name!r}; fields: {', '.join(self._data)}"
            ) from None

    def __getitem__(self, key: str) -> Any:
        return self._data[key]

    def __dir__(self):
        return sorted(set(self._data) | set(dir(type(self))))

    def keys(self):
        return self._data.keys()

    def to_dict(self) -> dict:
        """The CLI's ``--json`` as a dict (a deep copy)."""
        return copy.deepcopy(self._data)

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other._data == self._data  # type: ignore[attr-defined]

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        shown = [k for k in self._shown if k in self._data]
        inner = ", ".join(f"{k}={self._data[k]!r}" for k in shown)
        return f"{type(self).__name__}({inner})"

    def __getstate__(self):
        return self._data

    def __setstate__(self, data):
        self._data = data


class ThresholdResult(_Result):
    """The critical strain, load, wavenumber and thickness modulation of one box
    (``epiflex threshold --json``): ``eps_c``, ``mu_c``, ``q``, ``tau``,
    ``phase`` ("in": thicker at the crests, "anti": in the grooves, "none"), ``mode``,
    ``n_cells``, ``amplitude_slope``, ``bifurcation``, ..."""

    __slots__ = ()
    _shown = ("eps_c", "mu_c", "q", "tau", "phase", "mode", "n_cells", "bifurcation")


class OptimumResult(_Result):
    """The optimal wavelength (``epiflex optimum --json``): ``regime``
    ("buckling" or "wrinkling"), ``n_opt`` (with ``n_opt_at_range_end``: the
    scan's bound, not an optimum, where buckling), ``q0``, ``eps_c``, ``tau``, the
    continuous optimum ``q0_continuous``, ..., and the scan ``scan``."""

    __slots__ = ()
    _shown = ("regime", "n_opt", "n_opt_at_range_end", "q0", "q0_continuous", "eps_c", "tau", "phase")


class TheoryResult(_Result):
    """The continuum theory's closed forms (``epiflex theory --json``)."""

    __slots__ = ()
    _shown = ("regime",)


class EnergyResult(_Result):
    """The energy of a state (``epiflex energy --json``): ``energy``, ``terms``
    (area, apical, basal, lateral, bending, stroma), ``gradient`` (basal and
    apical, per vertex), ``max_force``, ``load`` (mu = -dE/dLx), ``strain``."""

    __slots__ = ()
    _shown = ("energy", "max_force", "load", "strain")


class RelaxResult(_Result):
    """A certified relaxed state (``epiflex relax --json`` as :meth:`to_dict`):
    ``energy``, ``summary`` (that JSON as a dict), ``state`` (a :class:`State`
    with ``basal`` and ``apical`` as (N, 2) float64 arrays), and every field of
    the summary as an attribute (``amplitude``, ``tau``, ``max_force``, ...).
    Its certificate is the summary's ``max_force``, ``newton_step``,
    ``noise_step`` (within the tolerances) and ``min_eigenvalue`` (> 0): a
    relaxation without one raises :class:`ConvergenceError`."""

    __slots__ = ("state",)
    _shown = ("energy", "amplitude", "tau", "phase", "strain", "min_eigenvalue")

    def __init__(self, data: Mapping[str, Any], state: State):
        super().__init__(data)
        self.state = state

    @property
    def summary(self) -> dict:
        """The summary, as ``epiflex relax --json`` prints it."""
        return self.to_dict()

    def __getstate__(self):
        return (self._data, self.state)

    def __setstate__(self, s):
        self._data, self.state = s


class RingRelaxResult(_Result):
    """A ring at a certified minimum (``epiflex relax --geometry ring --json``):
    ``energy``, ``terms`` (the cells' terms, ``lumen``, ``environment``),
    ``radii`` (mean ``basal`` and ``apical``, ``roundness``), ``lumen_area``,
    ``lumen_pressure`` (given, or a fixed ``lumen_area``'s multiplier) and then
    ``lumen_area_residual``, ``cell_area_range``, ``certificate``,
    ``iterations``, ``params``; :attr:`state` is the ring's state file,
    :attr:`basal` and :attr:`apical` its vertices."""

    __slots__ = ("_state",)
    _shown = ("energy", "radii", "lumen_area", "iterations")

    def __init__(self, data: Mapping[str, Any], state: Mapping[str, Any]):
        super().__init__(data)
        self._state = state

    @property
    def state(self) -> dict:
        """The relaxed ring as its state file (``relax --geometry ring --out``'s
        state.json, which ``--from-state`` reads): ``geometry``, ``params``,
        ``basal`` and ``apical`` vertex lists."""
        return self._state

    @property
    def basal(self):
        """The basal vertices b_i, an (N, 2) float64 array."""
        import numpy as np

        return np.asarray(self._state["basal"], dtype=np.float64)

    @property
    def apical(self):
        """The apical vertices a_i, an (N, 2) float64 array."""
        import numpy as np

        return np.asarray(self._state["apical"], dtype=np.float64)

    def save(self, path: PathLike) -> None:
        """Writes the state file (atomically)."""
        _write_atomic(path, json.dumps(self._state, indent=2))

    def __getstate__(self):
        return (self._data, self._state)

    def __setstate__(self, s):
        self._data, self._state = s


class RingThresholdResult(_Result):
    """A ring's threshold (``epiflex threshold --geometry ring --json``):
    ``pressure_c`` or ``eps_c``, the angular ``mode`` n, ``tau``, ``phase``,
    ``radii`` of the circle there, ``params``."""

    __slots__ = ()
    _shown = ("pressure_c", "eps_c", "mode", "tau", "phase")


class RingBranchResult(_Result):
    """A ring's branch (``epiflex branch --geometry ring --json``):
    ``control``, ``critical``, ``mode``, ``amplitude_slope``, ``points`` (each
    with ``control``, ``energy``, ``amplitude``, ``mode``, ``tau``,
    ``roundness``, ``lumen_area``, ``min_eigenvalue``, ``events``),
    ``complete`` and ``stopped``, ``params``; :attr:`states` every point's
    ring as its state file dict."""

    __slots__ = ("_states",)
    _shown = ("critical", "mode", "amplitude_slope", "complete")

    def __init__(self, data: Mapping[str, Any], states: Sequence[Mapping[str, Any]]):
        super().__init__(data)
        self._states = list(states)

    @property
    def states(self) -> list:
        """Each point's ring as its state file dict (``relax --geometry ring
        --from-state`` reads one)."""
        return self._states

    def __getstate__(self):
        return (self._data, self._states)

    def __setstate__(self, s):
        self._data, self._states = s


class BranchResult(_Result):
    """The post-buckling branch (``epiflex branch --json`` as :meth:`to_dict`):
    ``table`` (branch.csv: one row per point, a pandas DataFrame when pandas is
    installed, else a dict of numpy arrays), ``states`` (the :class:`State` of
    every point), ``eps_c``, ``amplitude_slope``, ``bifurcation``, ``complete``,
    ``stop``, ``points``."""

    __slots__ = ("table", "states")
    _shown = ("eps_c", "bifurcation", "complete", "stop")

    def __init__(self, data: Mapping[str, Any], table: Any, states: list):
        super().__init__(data)
        self.table = table
        self.states = states

    def __getstate__(self):
        return (self._data, self.table, self.states)

    def __setstate__(self, s):
        self._data, self.table, self.states = s


class _Measured(_Result):
    """A measurement with its measurements file."""

    __slots__ = ("_toml",)

    def __init__(self, data: Mapping[str, Any], toml: str):
        super().__init__(data)
        self._toml = toml

    def to_toml(self) -> str:
        """The measurements file (``epiflex measure --out``), without [fit]."""
        return self._toml

    def save(self, path: PathLike) -> None:
        """Writes :meth:`to_toml` to ``path`` (atomically)."""
        _write_atomic(path, self._toml)

    def __getstate__(self):
        return (self._data, self._toml)

    def __setstate__(self, s):
        self._data, self._toml = s


class RingMeasureResult(_Measured):
    """The observables of a ring's two closed contours (``epiflex measure
    --json`` of an organoid's or a cyst's image): ``basal_radius``,
    ``apical_radius``, ``thickness``, ``fold_amplitude``, ``tau`` (each a dict of
    ``value`` and ``sigma``), ``folds`` n, ``phase``, ``centre``, ``apical``
    ("inside" or "outside"), ``lumen_area``, ``harmonics``, ...
    :meth:`to_toml` is the measurements file ``infer`` reads (geometry ring)."""

    __slots__ = ()
    _shown = ("folds", "basal_radius", "thickness", "tau", "phase")


class MeasureResult(_Measured):
    """The observables of an image's two contours (``epiflex measure --json``):
    ``wavelength``, ``thickness``, ``amplitude``, ``tau`` (each a dict of
    ``value`` and ``sigma``, lengths in sqrt(A0)), ``unit_length``, ``phase``,
    ... :meth:`to_toml` is the measurements file ``infer`` reads."""

    __slots__ = ()
    _shown = ("wavelength", "thickness", "amplitude", "tau", "phase")


class InferResult(_Result):
    """Parameters from measurements (``epiflex infer --json``): ``estimates``
    (value, std_error, at_bound per parameter), ``correlation`` (in the order of
    ``parameters``), ``residuals``, ``chi2``, ``rank``, ``not_identified``,
    ``closed_form``, ``model``, ``regime``, ``unused``; a ring's also ``ring``
    (its parameters at the estimate) and ``folds`` (measured and predicted)."""

    __slots__ = ()
    _shown = ("model", "regime", "estimates", "chi2", "rank")


def _write_atomic(path: PathLike, text: str) -> None:
    path = os.fspath(path)
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _state_from_json(text: str, strain_reference: str = "stress-free") -> State:
    """A :class:`State` from the state file's JSON text (unpickling uses it)."""
    return _epiflex.state_from_json(text, strain_reference)


def threshold(
    params: Params,
    n_cells: Optional[int] = None,
    mode: int = 1,
    all_modes: bool = False,
    method: str = "bloch",
    control: Optional[str] = None,
    threshold_only: bool = False,
) -> Union[ThresholdResult, RingThresholdResult]:
    """The critical strain and mode of one periodic box of ``n_cells`` cells
    (default ``params.n_cells``), by the exact Bloch analysis of the flat state,
    as ``epiflex threshold --json``.

    ``mode`` is the Fourier mode m (wavelength N/m cells); ``all_modes`` finds
    the first mode to go unstable instead; ``method`` is "bloch" (exact linear
    stability) or "relax" (the paper's protocol: nonlinear relaxations, slow).
    ``threshold_only`` computes the threshold alone (eps_c, mu_c, q, tau): not
    the first unstable mode over all m nor the weakly nonlinear coefficient
    (``amplitude_slope``, ``bifurcation``), a tenth of the time.

    For a ring (``Params(geometry="ring", ...)``), the threshold over every
    angular mode as ``epiflex threshold --geometry ring``: ``control`` is
    "pressure" (the lumen's, lowered) or "strain" (the environment's, raised;
    the default with an ``environment_stiffness``).

    >>> t = threshold(Params(), n_cells=40)
    >>> t.mode, t.phase, round(t.eps_c, 5)
    (1, 'none', 0.0031)
    >>> t.to_dict()["n_cells"]
    40
    >>> r = threshold(Params(geometry="ring", n_cells=40))
    >>> r.mode, round(r.pressure_c, 5)
    (2, -0.02407)
    """
    s = _epiflex.threshold_json(params, n_cells, mode, all_modes, method, control, threshold_only)
    if params.geometry == "ring":
        return RingThresholdResult(json.loads(s))
    return ThresholdResult(json.loads(s))


def optimum(
    params: Params,
    n_min: Optional[int] = None,
    n_max: Optional[int] = None,
    box_cells: Optional[int] = None,
) -> OptimumResult:
    """The optimal wavelength: eps_c(N) over a range of N (default: chosen from
    the parameters), its minimum and the regime, as ``epiflex optimum --json``.
    ``box_cells`` also gives the first unstable mode of one box that long.

    >>> o = optimum(Params(stroma_modulus=0.01))
    >>> o.regime, o.n_opt > 3
    ('wrinkling', True)
    """
    return OptimumResult(json.loads(_epiflex.optimum_json(params, n_min, n_max, box_cells)))


def theory(params: Params, length: Optional[float] = None) -> TheoryResult:
    """The continuum theory's closed forms at tissue length ``length`` (default
    N w0), as ``epiflex theory --json``.

    >>> th = theory(Params(delta=0.5))
    >>> sorted(th.keys())[:3]
    ['closed_forms', 'h', 'length']
    """
    return TheoryResult(json.loads(_epiflex.theory_json(params, length)))


def energy(state: Union[State, dict]) -> EnergyResult:
    """The energy, its terms and gradient of a state, as ``epiflex energy --json``:
    a strip's :class:`State`, or a ring's state (the dict of
    ``RingRelaxResult.state``, checked as its state file is).

    >>> r = relax(Params(), strain=0.02)
    >>> e = energy(r.state)
    >>> e.energy == r.energy, e.max_force < 1e-10
    (True, True)
    >>> ring = relax(Params(geometry="ring", n_cells=30))
    >>> abs(energy(ring.state).energy - ring.energy) < 1e-12
    True
    """
    if isinstance(state, dict):
        return EnergyResult(json.loads(_epiflex.ring_energy_json(json.dumps(state))))
    return EnergyResult(json.loads(_epiflex.energy_json(state)))


def relax(
    params: Optional[Params] = None,
    strain: Optional[float] = None,
    *,
    n_cells: Optional[int] = None,
    from_state: Optional[Union[State, dict]] = None,
    perturb: float = 0.05,
    harmonic: int = 1,
    noise: float = 0.0,
    seed: int = 0,
    method: str = "newton",
    tol: float = 1e-10,
    step_tol: float = 1e-6,
    max_iter: Optional[int] = None,
) -> Union[RelaxResult, RingRelaxResult]:
    """Relaxes a tissue to a certified energy minimum at fixed compressive
    ``strain``, as ``epiflex relax --json``: the flat state of ``params`` (N =
    ``n_cells`` or ``params.n_cells``) with an undulation of amplitude
    ``perturb`` in harmonic ``harmonic`` and seeded noise, or ``from_state`` (its
    N and box length; ``params`` given override its material). ``method`` is
    "newton" (exact Hessian), "fire" or "gd" (the paper's overdamped descent).

    Raises :class:`ConvergenceError` where there is no certified minimum (the
    message says why), :class:`ParameterError` for bad input.

    A ring (``Params(geometry="ring", apical=..., lumen_pressure=...,
    environment_stiffness=...)``) relaxes from its circle of least energy with
    the radial mode ``harmonic`` of amplitude ``perturb`` and noise, as
    ``epiflex relax --geometry ring``; ``strain`` is its environment's. The
    result is a :class:`RingRelaxResult` (its ``state`` the ring's state file);
    ``from_state`` a ring's state relaxes it again, with its own parameters or
    ``params`` (a ring of the same side), as ``relax --geometry ring --from-state``.

    >>> ring = relax(Params(geometry="ring", n_cells=40), noise=0.02)
    >>> ring.certificate["certified"], ring.radii["roundness"] < 1e-9
    (True, True)

    >>> r = relax(Params(delta=0.5), strain=0.05)
    >>> r.min_eigenvalue > 0, r.phase, r.state.apical.dtype
    (True, 'anti', dtype('float64'))
    >>> again = relax(from_state=r.state)
    >>> abs(again.energy - r.energy) < 1e-12
    True
    """
    if isinstance(from_state, dict):  # a ring's state file
        for name, v in (("strain", strain), ("n_cells", n_cells)):
            if v is not None:
                raise ParameterError(
                    f"parameter {name} = {v} is out of range: allowed none with a ring's "
                    "from_state (its vertices set N, its parameters or params= the rest)"
                )
        data = json.loads(_epiflex.relax_ring_state(
            json.dumps(from_state), params, method, tol, step_tol, max_iter,
        ))
        return RingRelaxResult(data, data.pop("_state"))
    s, state = _epiflex.relax(
        params, strain, n_cells, from_state, perturb, harmonic, noise, seed,
        method, tol, step_tol, max_iter,
    )
    if state is None:  # a ring (Params(geometry="ring")): its state file's dict
        data = json.loads(s)
        return RingRelaxResult(data, data.pop("_state"))
    return RelaxResult(json.loads(s), state)


def _table(csv_text: str):
    """A CSV's text as a DataFrame (pandas) or a dict of numpy arrays."""
    import csv

    rows = list(csv.reader(io.StringIO(csv_text)))
    return _frame(rows[0], rows[1:])


def branch(
    params: Params,
    strain_max: float,
    *,
    n_cells: Optional[int] = None,
    first_step: float = 1e-3,
    max_points: int = 400,
    tol: float = 1e-10,
    step_tol: float = 1e-6,
    progress: Any = None,
) -> BranchResult:
    """Follows the buckled branch from the threshold to ``strain_max``
    (pseudo-arclength continuation), as ``epiflex branch --json``; ``table`` is
    its branch.csv (strain, load, energy, |Y_1..3|, tau, the lowest eigenvalues,
    stability, events), ``states`` every point's state. ``progress``: a line on
    stderr (True; by default where stderr is a terminal), or a
    callable(strain, strain_max, points).

    >>> b = branch(Params(), 0.03, n_cells=16)
    >>> b.complete, list(b.table.columns[:3])
    (True, ['strain', 'load', 'energy'])
    """
    show = _progress(progress, "branch")
    bar = show if isinstance(show, _Progress) else None
    if bar is not None:

        def show(strain, end, points):
            bar.line(f"branch eps {strain:.5f} -> {end:g}, {points} points")

    try:
        s, csv_text, states = _epiflex.branch(
            params, strain_max, n_cells, first_step, max_points, tol, step_tol, show
        )
    finally:
        if bar is not None:
            bar.finish()
    return BranchResult(json.loads(s), _table(csv_text), states)


def ring_branch(
    params: Params,
    to: float,
    *,
    n_cells: Optional[int] = None,
    control: Optional[str] = None,
    points: int = 12,
    first_step: float = 1e-3,
    tol: float = 1e-10,
    step_tol: float = 1e-6,
) -> RingBranchResult:
    """Follows a ring (``Params(geometry="ring", ...)``) past its circle's
    threshold to the control's value ``to``, as ``epiflex branch --geometry
    ring --json``: ``control`` "pressure" (lowered), "strain" (raised; the
    default with an environment) or "lumen-area" (a fixed lumen area,
    lowered), ``points`` certified relaxations held mirror-symmetric.

    >>> b = ring_branch(Params(geometry="ring", n_cells=24), -0.12, points=3)
    >>> b.complete, b.mode, len(b.states)
    (True, 2, 3)
    """
    s = _epiflex.ring_branch(params, to, n_cells, control, points, first_step, tol, step_tol)
    data = json.loads(s)
    return RingBranchResult(data, data.pop("_states"))


def measure(
    contours: Any,
    *,
    n_cells: Optional[int] = None,
    cell_area: Optional[float] = None,
    units: str = "px",
) -> Union["MeasureResult", "RingMeasureResult"]:
    """The observables of an image's two contours, as ``epiflex measure
    --json``: ``contours`` is a CSV path (columns surface,x,y), a pandas
    DataFrame with those columns, or a mapping with ``"apical"`` and ``"basal"``
    (M, 2) arrays of points in order along the tissue; closed contours (each
    surface's first point repeated as its last) are a ring's, measured as a
    :class:`RingMeasureResult`. The unit of length
    sqrt(A0) comes from ``n_cells`` (cells counted) or ``cell_area``.

    >>> import numpy as np
    >>> x = np.linspace(0.0, 40.0, 400)
    >>> basal = np.c_[x, 0.3 * np.cos(2 * np.pi * x / 20)]
    >>> apical = np.c_[x, 2.0 + 0.25 * np.cos(2 * np.pi * x / 20)]
    >>> m = measure({"apical": apical, "basal": basal}, cell_area=1.0)
    >>> round(m.wavelength["value"], 6), m.phase
    (20.0, 'anti')
    """
    import numpy as np

    if isinstance(contours, (str, os.PathLike)):
        s, toml = _epiflex.measure(None, None, os.fspath(contours), cell_area, n_cells, units)
        return _measured(json.loads(s), toml)
    if hasattr(contours, "columns"):  # a DataFrame of surface, x, y

        def surface(name):
            rows = contours[contours["surface"] == name]
            return np.ascontiguousarray(rows[["x", "y"]].to_numpy(dtype=np.float64))

        apical, basal = surface("apical"), surface("basal")
    else:
        try:
            apical, basal = contours["apical"], contours["basal"]
        except (KeyError, TypeError, IndexError):
            raise ParameterError(
                "contours: give a CSV path, a DataFrame of surface,x,y, or a mapping "
                "of 'apical' and 'basal' (M, 2) arrays"
            ) from None
        apical = np.ascontiguousarray(apical, dtype=np.float64)
        basal = np.ascontiguousarray(basal, dtype=np.float64)
    s, toml = _epiflex.measure(apical, basal, None, cell_area, n_cells, units)
    return _measured(json.loads(s), toml)


def _measured(data: Mapping[str, Any], toml: str) -> Any:
    """A strip's MeasureResult, or a ring's RingMeasureResult (closed contours)."""
    if data.get("geometry") == "ring":
        return RingMeasureResult(data, toml)
    return MeasureResult(data, toml)


def infer(
    measurements: Any,
    *,
    fit: Optional[Mapping[str, Sequence[float]]] = None,
    fixed: Optional[Mapping[str, float]] = None,
    options: Optional[Mapping[str, str]] = None,
) -> InferResult:
    """Parameters from measured observables, as ``epiflex infer --json``:
    ``measurements`` is a measurements file's path or TOML text, a dict with
    its structure ([measured], [fit], [fixed], [options]), or a
    :class:`MeasureResult` (a ring's :class:`RingMeasureResult`); ``fit`` (parameter: [lower, upper]), ``fixed`` and
    ``options`` (model = "linear" or "nonlinear") add or replace its sections.

    >>> r = infer({"measured": {"thickness": {"value": 2.0, "sigma": 0.01}}},
    ...           fit={"gamma": [1.0, 9.0]}, fixed={"stroma_modulus": 0.01},
    ...           options={"model": "linear"})
    >>> r.regime, round(r.estimates["gamma"]["value"], 2)
    ('wrinkling', 3.99)
    """
    source = "measurements"
    if isinstance(measurements, _Measured):
        text = measurements.to_toml()
    elif isinstance(measurements, Mapping):
        text = _toml_text(measurements, source)
    elif _is_path(measurements):
        source = os.fspath(measurements)
        text = _read(source)
    else:
        text = str(measurements)
    extra = {k: dict(v) for k, v in (("fit", fit), ("fixed", fixed), ("options", options)) if v}
    return InferResult(json.loads(_epiflex.infer_json(text, _toml_text(extra, source), source)))


def _frame(header: Sequence[str], rows: Sequence[Sequence[str]]):
    """Rows of cells as columns: float64 where every cell is a number (empty
    cells NaN), int64 for ``point``, else object arrays; a pandas DataFrame when
    pandas is installed."""
    import numpy as np

    cols: dict = {}
    for k, name in enumerate(header):
        cells = [r[k] for r in rows]
        try:
            cols[name] = np.array(
                [float(c) if c != "" else np.nan for c in cells], dtype=np.float64
            )
        except ValueError:
            cols[name] = np.array(cells, dtype=object)
    if "point" in cols:
        cols["point"] = cols["point"].astype(np.int64)
    # a value at its search range's end is the bound, not a result (optimum's
    # n_opt in the buckling regime): NaN in the table, the flag beside it
    for name in list(cols):
        flag = cols.get(name + "_at_range_end")
        if flag is not None and cols[name].dtype == np.float64:
            at_end = np.array([str(f).lower() in ("true", "1", "1.0") for f in flag])
            cols[name] = np.where(at_end, np.nan, cols[name])
    try:
        import pandas as pd
    except ImportError:
        return cols
    return pd.DataFrame(cols)


def _is_path(x: Any) -> bool:
    """A path rather than TOML text: a PathLike, or one line without '=' (TOML's
    one-line texts are assignments or a table header)."""
    return isinstance(x, os.PathLike) or (
        isinstance(x, str) and "\n" not in x and "=" not in x and not x.lstrip().startswith("[")
    )


def _read(path: Any) -> str:
    """A file's text; a file that cannot be read is a ParameterError with the
    library's words ("cannot read PATH: ...")."""
    path = os.fspath(path)
    try:
        with open(path) as f:
            return f.read()
    except OSError as e:
        raise ParameterError(f"cannot read {path}: {e.strerror}") from None


def _toml_key(k: Any) -> str:
    """A bare key where TOML allows one, else a quoted one."""
    k = str(k)
    return k if k and all(c.isascii() and (c.isalnum() or c in "_-") for c in k) else json.dumps(k)


def _toml_value(v: Any, where: str) -> str:
    """One TOML value: a string, number, flag, list or inline table."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v != v:
            return "nan"
        if v in (float("inf"), float("-inf")):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a TOML basic string
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(x, where)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)) or hasattr(v, "tolist"):
        items = v.tolist() if hasattr(v, "tolist") else v
        return "[" + ", ".join(_toml_value(x, where) for x in items) + "]"
    raise ParameterError(f"{where}: {v!r} is not a TOML value (a dict of TOML values: no None)")


def _toml_text(d: Mapping[str, Any], where: str) -> str:
    """A dict with a TOML file's structure as TOML text, the keys in the dict's
    order (a sweep's columns follow the order of its keys): top-level values,
    then tables (a dict of values) and arrays of tables (a list of dicts)."""
    lines, tables = [], []
    for k, v in d.items():
        key = _toml_key(k)
        if isinstance(v, Mapping):
            tables.append(f"[{key}]")
            tables.extend(f"{_toml_key(a)} = {_toml_value(x, where)}" for a, x in v.items())
        elif isinstance(v, (list, tuple)) and v and all(isinstance(x, Mapping) for x in v):
            for t in v:
                tables.append(f"[[{key}]]")
                tables.extend(f"{_toml_key(a)} = {_toml_value(x, where)}" for a, x in t.items())
        else:
            lines.append(f"{key} = {_toml_value(v, where)}")
    return "\n".join(lines + tables) + "\n"


def _config_text(config: Any):
    """A path, TOML text, or a dict with the TOML's structure: (text, source)."""
    if isinstance(config, Mapping):
        return _toml_text(config, "dict"), "dict"
    if _is_path(config):
        return _read(config), os.fspath(config)
    return str(config), "config"


class _Progress:
    """A progress line on stderr, ``sweep 120/400 points [3.1 s]``, redrawn in
    place (a terminal or a notebook); ended with a newline by :meth:`finish`
    (or when the count is complete)."""

    def __init__(self, what: str):
        import time

        self.what, self.t0, self.last = what, time.perf_counter(), ""

    def line(self, text: str) -> None:
        import sys
        import time

        line = f"{text} [{time.perf_counter() - self.t0:.1f} s]"
        if line != self.last:
            sys.stderr.write("\r" + line)
            sys.stderr.flush()
            self.last = line

    def finish(self) -> None:
        import sys

        if self.last:
            sys.stderr.write("\n")
            sys.stderr.flush()
            self.last = ""

    def __call__(self, done: int, total: int) -> None:
        self.line(f"{self.what} {done}/{total} points")
        if done == total:
            self.finish()


def _progress(progress: Any, what: str):
    """None: a progress line where stderr is a terminal; True/False; or a
    callable(done, total)."""
    import sys

    if progress is None:
        progress = hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
    if progress is True:
        return _Progress(what)
    if progress is False:
        return None
    if callable(progress):
        return progress
    raise ParameterError(
        f"parameter progress = {progress!r} is out of range: allowed None, True, False "
        "or a callable(done, total)"
    )


def sweep(config: Any, points: Optional[Sequence[int]] = None, progress: Any = None):
    """Runs a sweep (as ``epiflex sweep``): ``config`` is a TOML file's path,
    TOML text, or a dict with the TOML's structure. Returns one row per point
    (the CSV's columns; failed points have ``status`` "failed" and the
    ``message``) as a pandas DataFrame when pandas is installed, else a dict of
    numpy arrays. ``points`` runs only those point indices. ``progress``: a
    progress line on stderr (True; by default where stderr is a terminal), or a
    callable(done, total) called as points finish.

    >>> df = sweep({"task": "threshold", "params": {"n_cells": 20},
    ...             "sweep": {"delta": [0.0, 0.5]}})
    >>> list(df["point"]), list(df["phase"])
    ([0, 1], ['none', 'anti'])
    """
    text, source = _config_text(config)
    show = _progress(progress, "sweep")
    try:
        header, rows = _epiflex.sweep_rows(
            text, None if points is None else list(points), source, show
        )
    finally:
        if isinstance(show, _Progress):
            show.finish()  # a newline after an interrupted line too
    return _frame(header, rows)


from . import dask  # noqa: E402  (epiflex.dask.sweep, after the helpers it uses)
from . import tyssue  # noqa: E402  (epiflex.tyssue; imports tyssue only when called)
