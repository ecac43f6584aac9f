"""Parameter sweeps: scene variants from a base scene dict and a grid, run in
parallel on local threads (runs release the GIL) or, with the same call, on a Dask
cluster when a ``dask.distributed.Client`` is given.

A parameter is a dotted path into the scene dict, with ``[i]`` for arrays of
tables: ``"time.dt"``, ``"bars[0].elements"``, ``"contacts[0].friction"``.
"""

from __future__ import annotations

import copy
import itertools
import os
import re
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

Grid = Union[Mapping[str, Sequence[Any]], Iterable[Mapping[str, Any]]]

_STEP = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def _steps(path: str) -> List[Union[str, int]]:
    """``"bars[0].elements"`` -> ``["bars", 0, "elements"]``."""
    steps: List[Union[str, int]] = []
    pos = 0
    for m in _STEP.finditer(path):
        gap = path[pos : m.start()]
        if gap not in ("", "."):
            raise ValueError(f"parameter {path!r}: cannot read {gap!r}")
        steps.append(m.group(1) if m.group(1) is not None else int(m.group(2)))
        pos = m.end()
    if not steps or path[pos:] != "":
        raise ValueError(f"parameter {path!r}: expected keys and [index] separated by dots")
    return steps


def set_path(scene: dict, path: str, value: Any) -> None:
    """Sets ``scene[path] = value`` in place; the tables on the way must exist
    (a typo is an error, not a new key), except the last key."""
    steps = _steps(path)
    node: Any = scene
    for i, step in enumerate(steps[:-1]):
        try:
            node = node[step]
        except (KeyError, IndexError, TypeError):
            where = path if i == 0 else f"{path} (at {step!r})"
            raise ValueError(f"parameter {where}: the base scene has no such table") from None
    last = steps[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise ValueError(f"parameter {path}: the base scene has no such entry")
    elif not isinstance(node, dict):
        raise ValueError(f"parameter {path}: {last!r} is not in a table")
    node[last] = value


def variants(base: dict, grid: Grid) -> List[Tuple[Dict[str, Any], dict]]:
    """``[(params, scene_dict), ...]``: one deep copy of ``base`` per grid point with
    the parameters set. ``grid`` is a mapping ``{path: [values]}`` (the cartesian
    product, the first path varying slowest) or a sequence of ``{path: value}``
    points (for parameters that move together, e.g. elements and dt at a fixed
    Courant number)."""
    if isinstance(grid, Mapping):
        keys = list(grid)
        points: List[Dict[str, Any]] = [
            dict(zip(keys, values)) for values in itertools.product(*(grid[k] for k in keys))
        ]
    else:
        points = [dict(p) for p in grid]
    out = []
    for params in points:
        scene = copy.deepcopy(base)
        for path, value in params.items():
            set_path(scene, path, value)
        out.append((params, scene))
    return out


@dataclass(frozen=True)
class SweepPoint:
    """One variant's outcome: its parameters, ``value`` (``reduce(run)``, or the
    ``Run`` itself without ``reduce``; None if it failed) and, for a variant that
    failed with ``SceneError`` or ``NumericalError``, the exception's class name in
    ``error_type`` and its one-line message in ``error``."""

    params: Dict[str, Any]
    value: Any = None
    error: Optional[str] = None
    error_type: Optional[str] = None


def run_variant(
    params: Dict[str, Any], scene: dict, reduce: Optional[Callable[[Any], Any]] = None
) -> SweepPoint:
    """Runs one variant (on whichever thread or Dask worker calls it)."""
    from . import NumericalError, SceneError, run

    try:
        result = run(scene)
    except (SceneError, NumericalError) as e:
        return SweepPoint(params, None, str(e), type(e).__name__)
    return SweepPoint(params, result if reduce is None else reduce(result))


def sweep(
    base: dict,
    grid: Grid,
    reduce: Optional[Callable[[Any], Any]] = None,
    *,
    client: Any = None,
    workers: Optional[int] = None,
) -> List[SweepPoint]:
    """Runs every variant of ``base`` over ``grid`` (see ``variants``) and returns
    their ``SweepPoint`` in grid order.

    ``reduce(run)`` turns each ``Run`` into what is kept (on the worker, so that a
    cluster sends back only that); it must be picklable for Dask (a module-level
    function, or a lambda, which Dask pickles by value). Without ``client`` the
    variants run on ``workers`` threads (default: the machine's cores); with a
    ``dask.distributed.Client`` they are submitted to its cluster, one task per
    variant, and gathered. Bad parameter paths raise ValueError before anything
    runs; a variant's SceneError or NumericalError is kept in its SweepPoint.
    """
    todo = variants(base, grid)
    if client is not None:
        futures = [
            client.submit(run_variant, params, scene, reduce, pure=False) for params, scene in todo
        ]
        return client.gather(futures)
    threads = workers or os.cpu_count() or 1
    with ThreadPoolExecutor(max_workers=threads) as pool:
        return list(pool.map(lambda v: run_variant(v[0], v[1], reduce), todo))
