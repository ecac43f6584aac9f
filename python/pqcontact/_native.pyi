"""Type stubs of the Rust extension (src/*.rs); the docstrings are the functions'."""

import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, os.PathLike]
_Times = npt.NDArray[np.float64]

LCP_SOLVERS: List[str]
"""Names `lcp_solve(..., solver=...)` and the scene key `lcp.solver` accept."""

class SceneError(ValueError):
    """A scene that cannot be run: the CLI's message naming the file, the field and the value."""

    summary: Dict[str, Any]
    history: Dict[str, np.ndarray]
    dir: Optional[Path]

class NumericalError(ArithmeticError):
    """The time loop could not continue: the CLI's message with the step, the time and what to try.

    ``summary``, ``history`` and ``dir`` hold the steps done (set by ``run``)."""

    summary: Dict[str, Any]
    history: Dict[str, np.ndarray]
    dir: Optional[Path]

class Scene:
    """A loaded, checked scene (docs/scene-format.md); immutable, picklable."""

    @staticmethod
    def from_toml(text: str, file: str = "<string>", name: str = "scene") -> "Scene": ...
    @staticmethod
    def from_dict(scene: Dict[str, Any], file: str = "<dict>", name: str = "scene") -> "Scene":
        """The TOML format as a dict: tables are dicts, arrays of tables lists of dicts,
        values str, bool, int or float (numpy scalars too); a key whose value is None
        is left out. Raises SceneError (the CLI's message with ``file``) or TypeError."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def dt(self) -> float: ...
    @property
    def t_end(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def dofs(self) -> int: ...
    @property
    def history_columns(self) -> List[str]: ...
    @property
    def toml(self) -> str: ...

def load_scene(path: _Path) -> Scene: ...
def run(
    scene: Scene, out: Optional[_Path] = None, export_lcp: Optional[_Path] = None
) -> Tuple[Dict[str, Any], Dict[str, np.ndarray], Optional[Path]]: ...
def modes(scene: Scene, count: int = 10) -> Dict[str, np.ndarray]:
    """``frequencies_hz`` and ``omega_squared`` (count,), ``shapes`` (dofs, count)."""
def lcp_solve(
    m: npt.NDArray[np.float64], q: npt.NDArray[np.float64], solver: str = "robust"
) -> Dict[str, Any]:
    """``status``, ``solver``, ``z``, ``w`` (arrays), ``pivots``, ``residual``."""
def read_lcp(path: _Path) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

class BarImpactExact:
    """Exact two-bar impact (docs/method.md section 6); time arguments are 1-D float arrays."""

    def __init__(
        self, left: Dict[str, float], right: Dict[str, float], area: float, t_end: float
    ) -> None: ...
    @property
    def t_end(self) -> float: ...
    def contact_intervals(self) -> List[Tuple[float, Optional[float]]]: ...
    def breakpoints(self) -> _Times: ...
    def contact_force(self, t: _Times) -> _Times: ...
    def interface_displacement(self, t: _Times) -> Tuple[_Times, _Times]: ...
    def interface_velocity(self, t: _Times) -> Tuple[_Times, _Times]: ...
    def displacement(self, bar: int, x: float, t: _Times) -> _Times: ...
    def energy(self, t: _Times) -> Tuple[_Times, _Times]: ...
    def rigid_velocities(self) -> Tuple[float, float]: ...
