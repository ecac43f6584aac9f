#!/usr/bin/env python3
"""Independent reference: the 10 x 10 Q4 plane-strain block of skfem_q4_block.py in
DOLFINx, static and modal; writes golden/q4_block_dolfinx.json in the same layout as
golden/q4_block_skfem.json.

Problem (the same data as skfem_q4_block.py): block [0, 10]^2, 10 x 10 quadrilaterals
(dolfinx.mesh.create_rectangle, CellType.quadrilateral), vector Lagrange Q1, plane
strain, E = 1000, nu = 0.3, thickness 1, density 0.01; bottom (y = 0) fixed, x = 0
held in x; uniform downward traction 1 on y = 10, assembled by DOLFINx on the tagged
top facets. Static K u = f and the 6 lowest natural frequencies (consistent mass,
scipy.linalg.eigh on the dense free-free blocks). Quadrature degree 2 (2 x 2 Gauss;
exact on affine squares, checked against the default degree).

Output in pqcontact's node order (node (i, j) at (i, j) has index j 11 + i), mapped
from DOLFINx's dofs by coordinates.

Checks asserted: the load equals the consistent nodal forces (-1 on interior top nodes,
-0.5 on the corners, 1e-14); the reactions balance the load (1e-10); K and M are
symmetric and M carries the block's mass (1e-13); degree-2 and default quadrature give
the same matrices (1e-12); the modes are M-orthonormal (1e-10).
"""

from importlib.metadata import version

import fenicsx_mesh  # noqa: F401  (first: loads libmpi)
import numpy as np
import scipy.linalg
import ufl
from mpi4py import MPI

import dolfinx
import dolfinx.fem
import dolfinx.mesh
import golden_io

L, N = 10.0, 10
E, NU, THICKNESS, RHO, TRACTION = 1000.0, 0.3, 1.0, 0.01, 1.0
N_MODES = 6
LAM = E * NU / ((1.0 + NU) * (1.0 - 2.0 * NU))
MU = E / (2.0 * (1.0 + NU))
NN = (N + 1) ** 2
NDOF = 2 * NN


def main():
    mesh = dolfinx.mesh.create_rectangle(MPI.COMM_SELF, [[0.0, 0.0], [L, L]], [N, N],
                                         dolfinx.mesh.CellType.quadrilateral)
    V = dolfinx.fem.functionspace(mesh, ("Lagrange", 1, (2,)))
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)

    def sigma(w):
        eps = ufl.sym(ufl.grad(w))
        return 2.0 * MU * eps + LAM * ufl.tr(eps) * ufl.Identity(2)

    def matrices(metadata):
        dx = ufl.dx(metadata=metadata)
        K = fenicsx_mesh.dense(THICKNESS * ufl.inner(sigma(u), ufl.sym(ufl.grad(v))) * dx)
        M = fenicsx_mesh.dense(RHO * THICKNESS * ufl.inner(u, v) * dx)
        return K, M

    K, M = matrices({"quadrature_degree": 2})
    K4, M4 = matrices({})
    assert np.abs(K - K4).max() <= 1e-12 * np.abs(K).max()
    assert np.abs(M - M4).max() <= 1e-12 * np.abs(M).max()

    # dofs in pqcontact's order: node j 11 + i at (i, j), interleaved x, y
    points = [[float(i), float(j)] for j in range(N + 1) for i in range(N + 1)]
    blocks = fenicsx_mesh.node_map(V, points)
    perm = np.empty(NDOF, dtype=int)
    perm[0::2], perm[1::2] = 2 * blocks, 2 * blocks + 1
    K, M = K[np.ix_(perm, perm)], M[np.ix_(perm, perm)]
    assert np.abs(K - K.T).max() <= 1e-13 * np.abs(K).max()
    assert np.abs(M - M.T).max() <= 1e-13 * np.abs(M).max()
    total = RHO * L * L * THICKNESS
    assert abs(M.sum() - 2 * total) <= 1e-13 * total

    # traction on the tagged top facets
    fdim = mesh.topology.dim - 1
    top = dolfinx.mesh.locate_entities_boundary(mesh, fdim, lambda x: np.isclose(x[1], L))
    tags = dolfinx.mesh.meshtags(mesh, fdim, top, np.full(len(top), 1, dtype=np.int32))
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=tags)
    form = dolfinx.fem.form(-TRACTION * THICKNESS * v[1] * ds(1))
    f = dolfinx.fem.assemble_vector(form).array[perm]
    fn = np.zeros(NDOF)
    for i in range(N + 1):
        fn[2 * (N * (N + 1) + i) + 1] = -0.5 if i in (0, N) else -1.0
    assert np.abs(f - fn).max() <= 1e-14, np.abs(f - fn).max()

    fixed = sorted({2 * i for i in range(N + 1)} | {2 * i + 1 for i in range(N + 1)}
                   | {2 * j * (N + 1) for j in range(N + 1)})
    free = np.setdiff1d(np.arange(NDOF), fixed)
    Kff, Mff = K[np.ix_(free, free)], M[np.ix_(free, free)]
    disp = np.zeros(NDOF)
    disp[free] = scipy.linalg.solve(Kff, f[free], assume_a="pos")
    reaction = K @ disp - f
    assert np.abs(reaction[free]).max() <= 1e-10
    ry, rx = reaction[1::2].sum(), reaction[0::2].sum()
    assert abs(ry - TRACTION * L) <= 1e-10 and abs(rx) <= 1e-10, (ry, rx)

    evals, evecs = scipy.linalg.eigh(Kff, Mff, subset_by_index=[0, N_MODES - 1])
    assert np.all(evals > 0)
    assert np.abs(evecs.T @ Mff @ evecs - np.eye(N_MODES)).max() < 1e-10
    freq = np.sqrt(evals) / (2.0 * np.pi)

    out = golden_io.header("DOLFINx", version("dolfinx-solver-real"), {
        "domain": [[0.0, L], [0.0, L]],
        "nx": N,
        "ny": N,
        "mesh": "dolfinx.mesh.create_rectangle([[0, 0], [10, 10]], [10, 10], "
                "CellType.quadrilateral)",
        "element": "Lagrange degree 1, shape (2,) (bilinear Q4)",
        "quadrature": "degree 2 (2x2 Gauss); the default degree gives the same matrices",
        "analysis": "plane strain, linear elastic, small strain",
        "E": E,
        "nu": NU,
        "lambda": LAM,
        "mu": MU,
        "thickness": THICKNESS,
        "supports": "nodes with y = 0: ux = uy = 0; nodes with x = 0: ux = 0",
        "load": "uniform downward traction 1 per unit length on y = 10, assembled on the "
                "tagged top facets (= fy -1 on interior top nodes, -0.5 on the corners)",
        "traction": TRACTION,
        "total_load_y": -TRACTION * L,
        "density": RHO,
        "mass": "consistent",
        "n_modes": N_MODES,
        "eigensolver": "scipy.linalg.eigh(K_ff, M_ff) on dense free-free blocks",
        "node_order": "node (i, j) at (x, y) = (i, j) has index j * 11 + i",
    })
    out["nodes"] = points
    out["displacement"] = [[float(disp[2 * n]), float(disp[2 * n + 1])] for n in range(NN)]
    out["frequencies_hz"] = golden_io.floats(freq)
    path = golden_io.write("q4_block_dolfinx", out)
    print(f"wrote {path}: dolfinx {dolfinx.__version__}; top-right corner u = "
          f"{out['displacement'][-1]}; frequencies (Hz) {freq.tolist()}")


if __name__ == "__main__":
    main()
