#!/usr/bin/env python3
"""Agreement between the scikit-fem and DOLFINx goldens of the same model.

For every model with both golden/<name>_skfem.json and golden/<name>_dolfinx.json,
the largest relative difference of each quantity: for a history or a displacement
field max_k |a_k - b_k| / max_k |b_k| (relative to the series' largest magnitude, since
the values cross zero), for frequencies max_i |a_i - b_i| / b_i. Asserts that every one
is below 1e-10 (the two codes differ only in how they assemble the same matrices) and
that the contact states agree step by step; writes golden/agreement.json.
"""

import json

import numpy as np

import golden_io

TOL = 1e-10


def rel(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.abs(a - b).max() / np.abs(b).max())


def compare(sk, dx):
    out = {}
    if "history" in sk:
        for key, col in sk["history"].items():
            if key.endswith(".state"):
                assert col == dx["history"][key], key
            else:
                out[key] = rel(dx["history"][key], col)
    if "displacement" in sk:
        assert sk["nodes"] == dx["nodes"]
        out["displacement"] = rel(dx["displacement"], sk["displacement"])
    if "frequencies_hz" in sk:
        a, b = np.array(dx["frequencies_hz"]), np.array(sk["frequencies_hz"])
        out["frequencies_hz"] = float((np.abs(a - b) / b).max())
    return out


def main():
    result = {}
    for path in sorted(golden_io.GOLDEN.glob("*_skfem.json")):
        name = path.name[: -len("_skfem.json")]
        other = golden_io.GOLDEN / f"{name}_dolfinx.json"
        if not other.exists():
            continue
        sk, dx = json.loads(path.read_text()), json.loads(other.read_text())
        diffs = compare(sk, dx)
        worst = max(diffs.values())
        print(f"{name}: max relative difference {worst:.2e} "
              + ", ".join(f"{k} {v:.1e}" for k, v in diffs.items()))
        assert worst <= TOL, (name, diffs)
        result[name] = {"max": worst, "by_quantity": diffs,
                        "versions": {"skfem": sk["version"], "dolfinx": dx["version"]}}
    assert result, "no pairs of goldens found"
    out = golden_io.header("compare_goldens.py", "-", {
        "definition": "history or field: max |a - b| / max |b|; frequencies: "
                      "max |a_i - b_i| / b_i; b = scikit-fem, a = DOLFINx",
        "tolerance": TOL})
    out["agreement"] = result
    print(f"wrote {golden_io.write('agreement', out)}")


if __name__ == "__main__":
    main()
