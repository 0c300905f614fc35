"""Type stubs of the Rust extension (epiflex._epiflex). The public API is the
package `epiflex`; these functions return the CLI's JSON as text."""

from os import PathLike
from typing import Callable, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
THICKNESS_LABEL: str

class ParameterError(ValueError):
    """A parameter or input out of its range; the message names it, its value and the allowed range."""

class ConvergenceError(RuntimeError):
    """A computation that found no result (no certified minimum, an inverted cell, no convergence)."""

class Params:
    """Material parameters, validated by the library (the model document's ranges).

    >>> Params(gamma=4.0, delta=0.5) == Params(delta=0.5)
    True
    """

    def __init__(
        self,
        gamma: float = 4.0,
        delta: float = 0.0,
        bm_rigidity: float = 0.0,
        stroma_modulus: float = 0.0,
        area_modulus: float = 100.0,
        cell_area: float = 1.0,
        n_cells: int = 20,
        strain_reference: str = "stress-free",
        stroma_model: str = "winkler",
        stroma_depth: Optional[float] = None,
        stroma_poisson: Optional[float] = None,
        geometry: str = "strip",
        apical: Optional[str] = None,
        lumen_pressure: Optional[float] = None,
        environment_stiffness: Optional[float] = None,
        lumen_area: Optional[float] = None,
        environment_model: Optional[str] = None,
        environment_poisson: Optional[float] = None,
        young_modulus: float = 0.0,
        poisson_ratio: float = 0.3,
    ) -> None: ...
    @property
    def geometry(self) -> str: ...
    @property
    def apical(self) -> Optional[str]: ...
    @property
    def lumen_pressure(self) -> float: ...
    @property
    def environment_stiffness(self) -> float: ...
    @property
    def environment_model(self) -> Optional[str]: ...
    @property
    def environment_poisson(self) -> Optional[float]: ...
    @property
    def lumen_area(self) -> Optional[float]: ...
    @property
    def gamma(self) -> float: ...
    @property
    def delta(self) -> float: ...
    @property
    def bm_rigidity(self) -> float: ...
    @property
    def stroma_modulus(self) -> float: ...
    @property
    def area_modulus(self) -> float: ...
    @property
    def cell_area(self) -> float: ...
    @property
    def young_modulus(self) -> float: ...
    @property
    def poisson_ratio(self) -> float: ...
    @property
    def n_cells(self) -> int: ...
    @property
    def strain_reference(self) -> str: ...
    @property
    def stroma_model(self) -> str: ...
    @property
    def stroma_depth(self) -> Optional[float]: ...
    @property
    def stroma_poisson(self) -> Optional[float]: ...
    @property
    def h(self) -> float: ...
    def to_dict(self) -> dict: ...
    def replace(self, **changes: object) -> Params: ...
    def __eq__(self, other: object) -> bool: ...

class State:
    """A tissue state: parameters, periodic box length, basal and apical vertices."""

    def __init__(
        self,
        params: Params,
        basal: npt.NDArray[np.float64],
        apical: npt.NDArray[np.float64],
        box_length: float,
    ) -> None: ...
    @staticmethod
    def load(path: Union[str, PathLike[str]], strain_reference: str = "stress-free") -> State: ...
    def save(self, path: Union[str, PathLike[str]]) -> None: ...
    def to_json(self) -> str: ...
    @property
    def basal(self) -> npt.NDArray[np.float64]: ...
    @property
    def apical(self) -> npt.NDArray[np.float64]: ...
    @property
    def thickness(self) -> npt.NDArray[np.float64]: ...
    @property
    def box_length(self) -> float: ...
    @property
    def strain(self) -> float: ...
    @property
    def n_cells(self) -> int: ...
    @property
    def params(self) -> Params: ...
    def __eq__(self, other: object) -> bool: ...

def state_from_json(text: str, strain_reference: str = "stress-free") -> State: ...
def energy_json(state: State) -> str: ...
def ring_energy_json(state: str) -> str: ...
def relax_ring_state(
    state: str,
    params: Optional[Params] = None,
    method: str = "newton",
    tol: float = 1e-10,
    step_tol: float = 1e-6,
    max_iter: Optional[int] = None,
) -> str: ...
def threshold_json(
    params: Params,
    n_cells: Optional[int] = None,
    mode: int = 1,
    all_modes: bool = False,
    method: str = "bloch",
    control: Optional[str] = None,
    threshold_only: bool = False,
) -> str: ...
def optimum_json(
    params: Params,
    n_min: Optional[int] = None,
    n_max: Optional[int] = None,
    box_cells: Optional[int] = None,
) -> str: ...
def theory_json(params: Params, length: Optional[float] = None) -> str: ...
def relax(
    params: Optional[Params] = None,
    strain: Optional[float] = None,
    n_cells: Optional[int] = None,
    from_state: Optional[State] = None,
    perturb: float = 0.05,
    harmonic: int = 1,
    noise: float = 0.0,
    seed: int = 0,
    method: str = "newton",
    tol: float = 1e-10,
    step_tol: float = 1e-6,
    max_iter: Optional[int] = None,
) -> Tuple[str, Optional[State]]: ...
def branch(
    params: Params,
    strain_max: float,
    n_cells: Optional[int] = None,
    first_step: float = 1e-3,
    max_points: int = 400,
    tol: float = 1e-10,
    step_tol: float = 1e-6,
    progress: Optional[Callable[[float, float, int], None]] = None,
) -> Tuple[str, str, List[State]]: ...
def ring_branch(
    params: Params,
    to: float,
    n_cells: Optional[int] = None,
    control: Optional[str] = None,
    points: int = 12,
    first_step: float = 1e-3,
    tol: float = 1e-10,
    step_tol: float = 1e-6,
) -> str: ...
def measure(
    apical: Optional[npt.NDArray[np.float64]] = None,
    basal: Optional[npt.NDArray[np.float64]] = None,
    path: Optional[Union[str, PathLike[str]]] = None,
    cell_area: Optional[float] = None,
    n_cells: Optional[int] = None,
    units: str = "px",
) -> Tuple[str, str]: ...
def infer_json(measurements: str, extra: str = "{}", source: str = "measurements") -> str: ...
def sweep_rows(
    config: str,
    points: Optional[Sequence[int]] = None,
    source: str = "config",
    progress: Optional[Callable[[int, int], None]] = None,
) -> Tuple[List[str], List[List[str]]]: ...
def sweep_plan(config: str, source: str = "config") -> Tuple[List[str], int]: ...
