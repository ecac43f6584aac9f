#!/usr/bin/env python3
"""Independent reference: the penalty bar impact in DOLFINx (interval mesh, P1).

The same scenes as skfem_bar_penalty.py (references/scenes/bar_penalty*.toml); writes
golden/<scene name>_dolfinx.json each. Each bar is a DOLFINx interval mesh of its
elements whose vertices are set to pqcontact's node positions; stiffness E A u' v' and
consistent mass rho A u v assembled by DOLFINx (P1, default quadrature: exact);
penalty contact and Newmark as docs/penalty.md (penalty_newmark.py).

Checks asserted: DOLFINx's matrices equal the closed-form element matrices (1e-12),
and the checks of bar_model.check (momentum, energy identity, penalty law,
velocity exchange of identical bars).
"""

from importlib.metadata import version
from pathlib import Path

import fenicsx_mesh  # noqa: F401  (first: loads libmpi)
import numpy as np
import ufl
from mpi4py import MPI

import bar_model
import dolfinx
import dolfinx.fem
import dolfinx.mesh
import golden_io
import pqscene

HERE = Path(__file__).resolve().parent
SCENES = ["bar_penalty", "bar_penalty_stiff", "bar_penalty_dissimilar"]
MESHES = []  # keep the meshes alive while their forms are used


def assemble(x, E, A, rho, mass):
    """One bar's (K, M) on its nodes x, in the order of x."""
    mesh = dolfinx.mesh.create_interval(MPI.COMM_SELF, len(x) - 1, [x[0], x[-1]])
    MESHES.append(mesh)
    gx = mesh.geometry.x
    order = np.argsort(gx[:, 0])
    assert np.abs(gx[order, 0] - x).max() <= 1e-12 * np.abs(x).max()
    gx[order, 0] = x  # pqcontact's positions, to the last bit
    V = dolfinx.fem.functionspace(mesh, ("Lagrange", 1))
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    K = fenicsx_mesh.dense(E * A * u.dx(0) * v.dx(0) * ufl.dx)
    M = fenicsx_mesh.dense(rho * A * u * v * ufl.dx)
    idx = fenicsx_mesh.node_map(V, [[xi] for xi in x])
    K, M = K[np.ix_(idx, idx)], M[np.ix_(idx, idx)]
    if mass == "lumped":
        M = np.diag(M.sum(axis=1))
    Kc, Mc = np.zeros_like(K), np.zeros_like(M)
    for e, h in enumerate(np.diff(x)):
        s = slice(e, e + 2)
        Kc[s, s] += E * A / h * np.array([[1.0, -1.0], [-1.0, 1.0]])
        me = rho * A * h / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
        Mc[s, s] += me if mass == "consistent" else np.diag(me.sum(axis=1))
    assert np.abs(K - Kc).max() <= 1e-12 * np.abs(Kc).max()
    assert np.abs(M - Mc).max() <= 1e-12 * np.abs(Mc).max()
    return K, M


def main():
    for name in SCENES:
        scene = pqscene.load(HERE / "scenes" / f"{name}.toml")
        model, u0, v0, names = bar_model.build(scene, assemble)
        dt, steps, beta, gamma = pqscene.newmark(scene)
        hist = model.run(u0, v0, steps)
        checks = bar_model.check(scene, model, hist, names)
        masses = bar_model.bar_masses(scene, model, names)
        params = {
            "scene": scene["file"],
            "scene_values": {k: v for k, v in scene.items() if k != "file"},
            "discretisation": "per bar dolfinx.mesh.create_interval (vertices set to "
                              "pqcontact's node positions), Lagrange P1, consistent mass "
                              "rho A u v, stiffness E A u' v' (default quadrature)",
            "dt": dt, "steps": steps, "beta": beta, "gamma": gamma,
            "penalty": model.eps,
            "initial_state": "u0 = 0, v0 per bar, a0 from M a0 = -K u0 - C v0 = 0",
            "solver": "active-set iterations on (K0bar + B^T D B) du = Rbar - B^T c "
                      "(penalty_newmark.py)",
            "bar_masses": {k: m for k, (_, _, m) in masses.items()},
        }
        out = golden_io.header("DOLFINx", version("dolfinx-solver-real"), params)
        out["checks"] = checks
        out["history"] = bar_model.history(scene, model, hist, names)
        path = golden_io.write(f"{name}_dolfinx", out)
        print(f"wrote {path}: dolfinx {dolfinx.__version__}, {steps} steps, checks {checks}")


if __name__ == "__main__":
    main()
