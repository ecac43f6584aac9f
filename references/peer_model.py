"""Sparse penalty models of pqcontact's timing scenes, for the peer benchmarks
(peer_bench.py): the punch refined to n x n elements and the two-bar impact, with the
stiffness assembled by scikit-fem or DOLFINx.

The model is the one of docs/penalty.md on the free dofs: K and the lumped (or
consistent) mass as src/scene/build.rs builds them, with the scene's chatter remedy
(`none`, or `mass_redistribution`: the contact nodes carry no mass, their lumped
mass shared equally by the element's other nodes, src/fem/model.rs), the penalty law at
stiffness eps, Newmark with the scene's dt, beta, gamma. Contact rows are kept over
the contact dofs only (`contact_dofs`, indices into the free dofs): the
contact_frames.py objects are built on that small space, so a step's frames cost
O(contacts), not O(dofs).
"""

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

import pqscene
from contact_frames import NodeToSurface, RigidSurface


@dataclass
class SparseModel:
    """K (CSR) and the mass (CSR) on the free dofs; u0, v0 the initial state."""

    stiffness: sp.csr_matrix
    mass: sp.csr_matrix
    contacts: list
    contact_dofs: np.ndarray
    eps: float
    dt: float
    steps: int
    beta: float
    gamma: float
    u0: np.ndarray
    v0: np.ndarray
    description: dict
    k0: sp.csc_matrix = field(init=False)
    supports: list = field(init=False)

    def __post_init__(self):
        self.supports = [np.array(contact_support(c), dtype=int) for c in self.contacts]
        b, dt = self.beta, self.dt
        self.k0 = (self.mass / (b * dt * dt) + self.stiffness).tocsc()
        self.k0.sort_indices()

    @property
    def n(self):
        return self.stiffness.shape[0]

    def rbar(self, u, v, a):
        """Rbar of docs/method.md section 3 without load or damping (the scenes have
        neither): -K u + M [v/(beta dt) + (1/(2 beta) - 1) a]."""
        b, dt = self.beta, self.dt
        return self.mass @ (v / (b * dt) + (0.5 / b - 1.0) * a) - self.stiffness @ u

    def update(self, u, v, a, du):
        """(u, v, a) at t_k+1 from the increment (Newmark)."""
        b, g, dt = self.beta, self.gamma, self.dt
        a1 = du / (b * dt * dt) - v / (b * dt) - (0.5 / b - 1.0) * a
        return u + du, v + dt * ((1.0 - g) * a + g * a1), a1


def contact_support(c):
    """The contact dofs (local indices) a contact's rows can touch, in any frame: a
    node's free dofs (NodeToSurface), the nonzeros of a node pair's fixed row."""
    if hasattr(c, "dofs"):
        return [d for d in c.dofs if d is not None]
    return [int(d) for d in np.flatnonzero(c.row)]


def scene_remedy(scene):
    remedy = scene.get("contact_method", {}).get("remedy", "none")
    if remedy not in ("none", "mass_redistribution"):
        raise SystemExit(f"{scene['file']}: contact_method.remedy = {remedy!r}: the peers "
                         "implement 'none' and 'mass_redistribution' (docs/penalty.md)")
    return remedy


def q4_lumped_mass(block, mat, massless):
    """Lumped Q4 mass per node: rho t A/4 at each node of each (rectangular) element,
    and, with `massless` nodes, an element's massless share given equally to its other
    nodes (src/fem/model.rs PlaneElement::mass). Returns (with, without) redistribution."""
    nx, ny = block["nx"], block["ny"]
    xs, ys = rectangle_axes(block)
    t = block.get("thickness", 1.0)
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    i, j = i.ravel(), j.ravel()
    corners = np.stack([j * (nx + 1) + i, j * (nx + 1) + i + 1,
                        (j + 1) * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i], axis=1)
    share = mat["density"] * t * np.diff(xs)[i] * np.diff(ys)[j] / 4.0
    nn = (nx + 1) * (ny + 1)
    plain = np.zeros(nn)
    for c in range(4):
        np.add.at(plain, corners[:, c], share)
    gone = np.isin(corners, list(massless))
    kept = 4 - gone.sum(axis=1)
    if (kept == 0).any():
        raise SystemExit("mass redistribution: an element has contact nodes only; refine")
    per_kept = share * (4 - kept) / kept
    redistributed = np.zeros(nn)
    for c in range(4):
        np.add.at(redistributed, corners[:, c], np.where(gone[:, c], 0.0, share + per_kept))
    return redistributed, plain


def rectangle_axes(block):
    """The node coordinates along x and y of a uniform block (pqscene.rectangle_points)."""
    (x0, y0), (lx, ly) = block["origin"], block["size"]
    nx, ny = block["nx"], block["ny"]
    return (np.array([x0 + lx * i / nx for i in range(nx + 1)]),
            np.array([y0 + ly * j / ny for j in range(ny + 1)]))


def node_index(block, coords):
    """pqcontact's node index j (nx + 1) + i of points on the grid (to round-off: a
    tool's dof coordinates are tabulated, its geometry is set to pqcontact's nodes)."""
    xs, ys = rectangle_axes(block)
    idx = []
    for axis, c in ((xs, coords[:, 0]), (ys, coords[:, 1])):
        k = np.rint((c - axis[0]) / (axis[-1] - axis[0]) * (len(axis) - 1)).astype(int)
        assert np.abs(axis[k] - c).max() <= 1e-12 * np.abs(axis).max(), \
            "the tool's nodes are not pqcontact's"
        idx.append(k)
    return idx[1] * len(xs) + idx[0]


def punch(scene, n, eps, assemble_q4):
    """The punch scene with its block at n x n elements. `assemble_q4(block, lam, mu,
    t)` returns (K on pqcontact's dofs 2 i, 2 i + 1 as CSR, int N_a dx per node)."""
    (block,) = scene["blocks"]
    block = dict(block, nx=n, ny=n)
    assert block.get("kind", "plane_strain") == "plane_strain"
    assert block.get("mass", "lumped") == "lumped", "the peers implement the lumped Q4 mass"
    assert "damping" not in scene and not scene.get("loads")
    mat = pqscene.material(scene, block["material"])
    E, nu = mat["youngs_modulus"], mat["poisson"]
    lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    t = block.get("thickness", 1.0)
    K, volume = assemble_q4(block, lam, mu, t)
    sets = pqscene.rectangle_sets(block)
    top = sets["top"]
    massless = set(top) if scene_remedy(scene) == "mass_redistribution" else set()
    lumped, plain = q4_lumped_mass(block, mat, massless)
    # the tool's int N_a dx times rho t is the plain lumped mass (rectangles: rho t A/4)
    assert np.abs(mat["density"] * t * volume - plain).max() <= 1e-12 * plain.max()
    fixed = set()
    for sup in scene["supports"]:
        assert "displacement" not in sup
        for nd in sets[sup["node"].split(".", 1)[1]]:
            fixed |= {2 * nd + "xy".index(c) for c in sup.get("components", ["x", "y"])}
    ndof = K.shape[0]
    free = np.array(sorted(set(range(ndof)) - fixed))
    Kf = K[free][:, free].tocsr()
    Mf = sp.diags(np.repeat(lumped, 2)[free]).tocsr()
    where = {int(d): i for i, d in enumerate(free)}
    cdofs = np.array(sorted(where[d] for nd in top for d in (2 * nd, 2 * nd + 1) if d in where))
    local = {int(d): i for i, d in enumerate(cdofs)}
    (rs,) = scene["rigid_surfaces"]

    def offset(time):
        return [pqscene.time_function(rs.get("displacement_x"), time),
                pqscene.time_function(rs.get("displacement_y"), time)]

    surface = RigidSurface(rs["points"], offset)
    (rc,) = scene["rigid_contacts"]
    points = pqscene.rectangle_points(block)
    contacts = [NodeToSurface(f"{rc['name']}.{nd}", points[nd],
                              [local.get(where.get(2 * nd)), local.get(where.get(2 * nd + 1))],
                              surface, rc.get("friction", 0.0), len(cdofs))
                for nd in top]
    dt, steps, beta, gamma = pqscene.newmark(scene)
    nf = len(free)
    return SparseModel(Kf, Mf, contacts, cdofs, eps, dt, steps, beta, gamma, np.zeros(nf),
                       np.zeros(nf), {"nx": n, "ny": n, "massless_nodes": len(massless)})


def bars(scene, eps, assemble_bar):
    """The axial bar scene (bar_model.py's numbering) as a sparse model; with mass
    redistribution the element next to a contact node is lumped with all its mass on
    its other node (src/fem/element.rs bar_mass)."""
    import bar_model

    plain = dict(scene, contact_method={"law": "penalty", "penalty": eps, "remedy": "none"})
    model, u0, v0, names = bar_model.build(plain, assemble_bar)
    M = model.mass.copy()
    massless = set()
    if scene_remedy(scene) == "mass_redistribution":
        for c in scene["contacts"]:
            massless |= {names[c["node1"]][0], names[c["node2"]][0]}
        for bar in scene["bars"]:
            mat = pqscene.material(scene, bar["material"])
            first = names[f"{bar['name']}.start"][0]
            x = pqscene.bar_points(bar)
            for e in range(bar["elements"]):
                a, b = first + e, first + e + 1
                if a not in massless and b not in massless:
                    continue
                assert not (a in massless and b in massless), "refine the bar"
                m = mat["density"] * bar["area"] * (x[e + 1] - x[e])
                kind = bar.get("mass", "lumped")
                me = (np.array([[2.0, 1.0], [1.0, 2.0]]) * m / 6.0 if kind == "consistent"
                      else np.eye(2) * m / 2.0)
                M[np.ix_([a, b], [a, b])] -= me
                M[b if a in massless else a, b if a in massless else a] += m
    rows = [c.row for c in model.contacts]
    cdofs = np.flatnonzero(np.any(np.abs(rows) > 0, axis=0))
    for c in model.contacts:
        c.row = c.row[cdofs]
    dt, steps, beta, gamma = pqscene.newmark(scene)
    return SparseModel(sp.csr_matrix(model.stiffness), sp.csr_matrix(M), model.contacts, cdofs,
                       eps, dt, steps, beta, gamma, u0, v0,
                       {"bars": len(scene["bars"]), "massless_nodes": len(massless)})


def skfem_q4(block, lam, mu, t):
    """K (scikit-fem, ElementQuad1 with 2 x 2 Gauss, plane strain) and int N_a dx,
    in pqcontact's node order."""
    from skfem import Basis, ElementQuad1, ElementVector, LinearForm, MeshQuad, asm
    from skfem.models.elasticity import linear_elasticity

    xs, ys = rectangle_axes(block)
    mesh = MeshQuad.init_tensor(xs, ys)
    basis = Basis(mesh, ElementVector(ElementQuad1()), intorder=2)
    K = asm(linear_elasticity(lam, mu), basis) * t
    to_pq = node_index(block, mesh.p.T)
    perm = np.empty(2 * len(to_pq), dtype=int)  # pqcontact dof -> skfem dof
    perm[2 * to_pq], perm[2 * to_pq + 1] = basis.nodal_dofs[0], basis.nodal_dofs[1]
    K = K.tocsr()[perm][:, perm].tocsr()

    @LinearForm
    def one(v, w):
        return v

    scalar = Basis(mesh, ElementQuad1(), intorder=2)
    volume = np.empty(len(to_pq))
    volume[to_pq] = asm(one, scalar)[scalar.nodal_dofs[0]]
    return K, volume


def dolfinx_q4(block, lam, mu, t):
    """K (DOLFINx, vector Lagrange Q1 on quadrilaterals, quadrature degree 2, plane
    strain) and int N_a dx, in pqcontact's node order; the mesh vertices are set to
    pqcontact's node positions."""
    import fenicsx_mesh  # noqa: F401  (first: loads libmpi)
    import ufl
    from mpi4py import MPI

    import dolfinx.fem
    import dolfinx.mesh

    xs, ys = rectangle_axes(block)
    mesh = dolfinx.mesh.create_rectangle(MPI.COMM_SELF, [[xs[0], ys[0]], [xs[-1], ys[-1]]],
                                         [block["nx"], block["ny"]],
                                         dolfinx.mesh.CellType.quadrilateral)
    gx = mesh.geometry.x
    at = node_index(block, gx[:, :2])
    gx[:, 0], gx[:, 1] = xs[at % len(xs)], ys[at // len(xs)]  # pqcontact's positions
    V = dolfinx.fem.functionspace(mesh, ("Lagrange", 1, (2,)))
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    strain = ufl.sym(ufl.grad(u))
    sigma = 2.0 * mu * strain + lam * ufl.tr(strain) * ufl.Identity(2)
    dx = ufl.dx(metadata={"quadrature_degree": 2})
    form = dolfinx.fem.form(t * ufl.inner(sigma, ufl.sym(ufl.grad(v))) * dx)
    K = dolfinx.fem.assemble_matrix(form).to_scipy().tocsr()
    to_pq = node_index(block, V.tabulate_dof_coordinates()[:, :2])
    perm = np.empty(2 * len(to_pq), dtype=int)
    perm[2 * to_pq], perm[2 * to_pq + 1] = 2 * np.arange(len(to_pq)), 2 * np.arange(len(to_pq)) + 1
    K = K[perm][:, perm].tocsr()
    S = dolfinx.fem.functionspace(mesh, ("Lagrange", 1))
    w = ufl.TestFunction(S)
    vol = dolfinx.fem.assemble_vector(dolfinx.fem.form(w * dx)).array
    volume = np.empty(len(to_pq))
    volume[node_index(block, S.tabulate_dof_coordinates()[:, :2])] = vol
    return K, volume
