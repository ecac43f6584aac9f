"""Reads pqcontact scene files (docs/scene-format.md) for the reference scripts.

Only what the reference models use is interpreted: the time stepping, materials,
bars, frames, blocks (structured rectangles), rigid surfaces with linear or constant
motion, and the penalty contact method of docs/penalty.md. Node positions follow
pqcontact's own arithmetic (src/scene/build.rs body_nodes, src/fem/mesh.rs rectangle),
so that the reference meshes are the same to the last bit.
"""

import math
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def load(path):
    """The scene as a dict, with its path (relative to the repository) under "file"."""
    path = Path(path).resolve()
    with open(path, "rb") as fh:
        scene = tomllib.load(fh)
    scene["file"] = str(path.relative_to(REPO))
    return scene


def newmark(scene):
    """(dt, steps, beta, gamma); steps = ceil(t_end/dt - 1e-6) as in src/scene/mod.rs."""
    time = scene["time"]
    dt, t_end = time["dt"], time["t_end"]
    steps = max(0, math.ceil(t_end / dt - 1e-6))
    return dt, steps, time.get("beta", 0.25), time.get("gamma", 0.5)


def penalty(scene):
    """The penalty stiffness eps of a `law = "penalty"` scene with `remedy = "none"`."""
    method = scene["contact_method"]
    assert method.get("law") == "penalty", f"{scene['file']}: contact_method.law must be penalty"
    assert method.get("remedy") == "none", f"{scene['file']}: contact_method.remedy must be none"
    eps = method["penalty"]
    assert eps > 0, f"{scene['file']}: contact_method.penalty = {eps} must be positive"
    return float(eps)


def material(scene, name):
    """The [[materials]] entry called `name`."""
    (mat,) = [m for m in scene["materials"] if m["name"] == name]
    return mat


def segment_points(p0, p1, elements):
    """Node positions p0 + (k/n)(p1 - p0), k = 0..n (build.rs body_nodes)."""
    return [[p0[c] + (k / elements) * (p1[c] - p0[c]) for c in range(2)]
            for k in range(elements + 1)]


def bar_points(bar):
    """x of the nodes <bar>.0 .. <bar>.<elements>: from start to start + length."""
    start = bar.get("start", 0.0)
    pts = segment_points([start, 0.0], [start + bar["length"], 0.0], bar["elements"])
    return [p[0] for p in pts]


def rectangle_points(block):
    """Nodes of a uniform structured block, node (i, j) at index j (nx + 1) + i
    (src/fem/mesh.rs rectangle with grading ratio 1: start + length k/n)."""
    assert "mesh" not in block and "grading" not in block, "only uniform rectangles"
    (x0, y0), (lx, ly) = block["origin"], block["size"]
    nx, ny = block["nx"], block["ny"]
    xs = [x0 + lx * i / nx for i in range(nx + 1)]
    ys = [y0 + ly * j / ny for j in range(ny + 1)]
    return [[x, y] for y in ys for x in xs]


def rectangle_sets(block):
    """The node sets bottom, right, top, left of a rectangle, in src/fem/mesh.rs's order."""
    nx, ny = block["nx"], block["ny"]

    def node(i, j):
        return j * (nx + 1) + i

    return {
        "bottom": [node(i, 0) for i in range(nx + 1)],
        "right": [node(nx, j) for j in range(ny + 1)],
        "top": [node(i, ny) for i in reversed(range(nx + 1))],
        "left": [node(0, j) for j in reversed(range(ny + 1))],
    }


def time_function(f, t):
    """f(t) for the `constant` and `linear` kinds (src/fem/time_function.rs)."""
    if f is None:
        return 0.0
    if f["kind"] == "constant":
        return f["value"]
    if f["kind"] == "linear":
        return f.get("value", 0.0) + f["rate"] * t
    raise ValueError(f"time function kind {f['kind']!r} is not used by the references")
