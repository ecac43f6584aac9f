"""Writes a golden file: JSON with the tool, its version, numpy/scipy/python versions,
the date and the parameters (docs/penalty.md, "What a golden file holds")."""

import datetime
import json
import platform
import re
from pathlib import Path

import numpy as np
import scipy

GOLDEN = Path(__file__).resolve().parent / "golden"


def header(tool, tool_version, parameters):
    return {
        "tool": tool,
        "version": tool_version,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "python": platform.python_version(),
        "date": datetime.date.today().isoformat(),
        "parameters": parameters,
    }


def write(name, content):
    """Writes golden/<name>.json, indented, each innermost list of numbers on one line;
    floats are written with repr (full precision). Returns the path."""
    path = GOLDEN / f"{name}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    text = re.sub(r"\[\s*([-+0-9.eE,\s]+?)\s*\]",
                  lambda m: "[" + ", ".join(t.strip() for t in m.group(1).split(",")) + "]",
                  json.dumps(content, indent=1))
    assert json.loads(text) == content
    path.write_text(text + "\n")
    return path


def floats(xs):
    """A list of Python floats (JSON-ready) from an array."""
    return [float(x) for x in np.asarray(xs, dtype=float).ravel()]
