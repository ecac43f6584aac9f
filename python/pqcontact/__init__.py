"""pqcontact: dynamic contact with Coulomb friction by the parametric quadratic
programming (PQP) method, from Python.

Load or build a scene (the TOML format of docs/scene-format.md, as a file or a
dict), run it, and get the summary as a dict and the history as numpy arrays::

    import pqcontact
    run = pqcontact.run(pqcontact.load_scene("scenes/bar_impact.toml"))
    print(run.summary["contacts"][0]["closed_intervals"])   # [[0.0, 0.205]]
    run.history["interface.normal_force"]                   # float64 array

Errors raise ``SceneError`` (a ValueError: bad scene, with the CLI's one-line
message naming the file, the field and the value) or ``NumericalError`` (an
ArithmeticError: the step, the time and what to try). Runs release the GIL, so
``sweep`` runs scene variants on threads, or on a Dask cluster given a Client.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Optional, Union

import numpy as np

from ._native import (
    LCP_SOLVERS,
    BarImpactExact,
    NumericalError,
    Scene,
    SceneError,
    lcp_solve,
    load_scene,
    modes,
    read_lcp,
)
from ._native import run as _run
from .sweep import SweepPoint, sweep, variants

__all__ = [
    "LCP_SOLVERS",
    "BarImpactExact",
    "NumericalError",
    "Run",
    "Scene",
    "SceneError",
    "SweepPoint",
    "as_scene",
    "lcp_solve",
    "load_scene",
    "modes",
    "read_lcp",
    "run",
    "sweep",
    "variants",
]

SceneLike = Union[Scene, dict, str, os.PathLike]


@dataclass(frozen=True)
class Run:
    """A completed run.

    ``summary``: summary.json's content (status, steps, contacts' closed intervals,
    energy, LCP statistics, invariants, ...). ``history``: history.csv's columns by
    name (``Scene.history_columns``), one entry per written step: float64 arrays
    (``contacts.open``/``stick``/``slip`` are counts held as exact floats) and, for
    ``<contact>.state``, arrays of str: "open", "closed" (frictionless), "stick" or
    "slip". ``dir``: the folder written when ``out`` was given, else None.
    """

    summary: dict
    history: Dict[str, np.ndarray]
    dir: Optional[Path] = None


def as_scene(scene: SceneLike) -> Scene:
    """``scene`` itself, a dict through ``Scene.from_dict``, or a path through
    ``load_scene``."""
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, dict):
        return Scene.from_dict(scene)
    if isinstance(scene, (str, os.PathLike)):
        return load_scene(scene)
    raise TypeError(f"a scene is a Scene, a dict or a path, not a {type(scene).__name__}")


def run(
    scene: SceneLike,
    out: Union[str, os.PathLike, None] = None,
    export_lcp: Union[str, os.PathLike, None] = None,
) -> Run:
    """Runs ``scene`` to its end time with the GIL released.

    Nothing is written unless asked: with ``out``, the run's files go there as with
    ``pqcontact run --out OUT`` (a failed run writes ``OUT.failed/`` instead); with
    ``export_lcp``, every per-step LCP goes into that folder as with
    ``--export-lcp`` (read them back with ``read_lcp``).

    Raises ``SceneError`` for a scene whose model cannot be built and
    ``NumericalError`` when the time loop cannot continue; their ``summary`` and
    ``history`` attributes hold the steps done, ``dir`` the folder written.
    """
    summary, history, out_dir = _run(as_scene(scene), out, export_lcp)
    return Run(summary, history, None if out_dir is None else Path(out_dir))
