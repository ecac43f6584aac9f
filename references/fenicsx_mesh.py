"""DOLFINx helpers shared by the FEniCSx reference scripts: dense matrices of forms
and the map from DOLFINx's dof order to pqcontact's node order (by coordinates)."""

import dolfinx_solver  # noqa: F401  (loads libmpi before dolfinx; docs/verification.md section 5)
import numpy as np
from mpi4py import MPI  # noqa: F401

import dolfinx.fem


def dense(form):
    """The assembled bilinear form as a dense numpy array (serial, no BCs)."""
    return dolfinx.fem.assemble_matrix(dolfinx.fem.form(form)).to_scipy().toarray()


def node_map(V, points):
    """For each point (pqcontact's node order) the index of the DOLFINx dof (scalar P1
    space, or the block index of a vector space) at that point; asserts a bijection."""
    x = V.tabulate_dof_coordinates()[:, :len(points[0])]
    pts = np.asarray(points, dtype=float)
    idx = np.array([int(np.argmin(np.abs(x - p).sum(axis=1))) for p in pts])
    assert np.abs(x[idx] - pts).max() <= 1e-12 * (1.0 + np.abs(pts).max())
    assert len(set(idx.tolist())) == len(pts) == len(x)
    return idx
