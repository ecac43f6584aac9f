#!/usr/bin/env python3
"""Independent reference: the rigid punch with penalty contact in scikit-fem.

Scenes: references/scenes/punch_penalty.toml (frictionless, 10 x 10),
punch_penalty_friction.toml (mu = 0.3) and punch_penalty_40.toml (frictionless,
40 x 40); writes golden/<scene name>_skfem.json each (the scenes named on the
command line, or all).

Model (as src/scene/build.rs builds the scene): the block's (nx + 1) x (ny + 1) nodes
in pqcontact's order (node (i, j) at index j (nx + 1) + i, dofs x, y per node), Q4 plane strain
(skfem ElementQuad1, 2 x 2 Gauss), mass lumped by row sums of the consistent mass
(src/fem/continuum.rs: m_aa = rho t sum_g N_a det J, the same numbers), the bottom fixed,
x held on x = 0. Contact candidates: body.top in src/fem/mesh.rs order (x = 10 down to 0); each
step a node is paired with the closest feature of the punch at d(t_k), a face's
interior or the apex (normal from the apex to the node; the bisector at the apex and
inside it where the two faces are tied), frame and gap from u_k
(contact_frames.py closest_feature, the rule of src/contact/closest.rs); the node on x = 0 (held in x) keeps
its normal row only and is frictionless. Penalty law and Newmark: docs/penalty.md
(penalty_newmark.py, active-set iterations on the full system).

Checks asserted: the lumped mass equals rho t A/4 per node and element and sums to the
block's mass (1e-13); the trapezoidal energy identity per step (1e-9); equilibrium of
every step with the law evaluated at the converged increment (penalty_newmark);
the Coulomb law |p_t| <= mu |p_n| with equality on slip (1e-12); and the contact force
that the punch transmits equals the change of the block's momentum plus the support
reactions' impulse (trapezoidal rule: exact, 1e-10).
"""

import sys
from importlib.metadata import version
from pathlib import Path

import numpy as np
import skfem
from skfem import Basis, BilinearForm, ElementQuad1, ElementVector, MeshQuad, asm
from skfem.helpers import dot
from skfem.models.elasticity import lame_parameters, linear_elasticity

import golden_io
import pqscene
from contact_frames import NodeToSurface, RigidSurface
from penalty_newmark import PenaltyNewmark

HERE = Path(__file__).resolve().parent
SCENES = ["punch_penalty", "punch_penalty_friction", "punch_penalty_40"]


def block_matrices(block, mat):
    """(points, K, M lumped) on all 2 n dofs in pqcontact's order (2 i, 2 i + 1)."""
    assert block.get("kind", "plane_strain") == "plane_strain"
    assert block.get("mass", "lumped") == "lumped"
    t = block.get("thickness", 1.0)
    points = np.array(pqscene.rectangle_points(block))
    nx, ny = block["nx"], block["ny"]
    xs, ys = points[:nx + 1, 0], points[::nx + 1, 1]
    mesh = MeshQuad.init_tensor(xs, ys)
    basis = Basis(mesh, ElementVector(ElementQuad1()), intorder=2)
    lam, mu = lame_parameters(mat["youngs_modulus"], mat["poisson"])
    rho = mat["density"]

    @BilinearForm
    def mass(u, v, w):
        return rho * t * dot(u, v)

    K = (asm(linear_elasticity(lam, mu), basis) * t).toarray()
    Mc = asm(mass, basis).toarray()
    # skfem node -> pqcontact node by coordinates
    sk = mesh.p.T
    to_pq = np.array([int(np.argmin(np.abs(points - p).sum(axis=1))) for p in sk])
    assert np.abs(points[to_pq] - sk).max() == 0.0 and len(set(to_pq)) == len(points)
    perm = np.empty(2 * len(points), dtype=int)  # pqcontact dof -> skfem dof
    perm[2 * to_pq] = basis.nodal_dofs[0]
    perm[2 * to_pq + 1] = basis.nodal_dofs[1]
    K = K[np.ix_(perm, perm)]
    M = np.diag(Mc[np.ix_(perm, perm)].sum(axis=1))
    # lumped Q4 on a rectangle: rho t A/4 at each of the element's nodes
    lumped = np.zeros(len(points))
    for j in range(ny):
        for i in range(nx):
            area = (xs[i + 1] - xs[i]) * (ys[j + 1] - ys[j])
            for n in (j * (nx + 1) + i, j * (nx + 1) + i + 1,
                      (j + 1) * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i):
                lumped[n] += rho * t * area / 4.0
    assert np.abs(np.diag(M)[0::2] - lumped).max() <= 1e-13 * lumped.max()
    assert np.abs(np.diag(M)[1::2] - lumped).max() <= 1e-13 * lumped.max()
    total = rho * t * (xs[-1] - xs[0]) * (ys[-1] - ys[0])
    assert abs(lumped.sum() - total) <= 1e-13 * total
    return points, K, M, (lam, mu)


def build(scene):
    """(model, free dof indices, points, names, fixed dofs) of the punch scene."""
    (block,) = scene["blocks"]
    bname = block["name"]
    mat = pqscene.material(scene, block["material"])
    points, K, M, lame = block_matrices(block, mat)
    sets = pqscene.rectangle_sets(block)
    fixed = set()
    for sup in scene["supports"]:
        comps = sup.get("components", ["x", "y"])
        assert "displacement" not in sup
        for n in sets[sup["node"].split(".", 1)[1]]:
            fixed |= {2 * n + "xy".index(c) for c in comps}
    free = np.array([d for d in range(2 * len(points)) if d not in fixed])
    where = {int(d): i for i, d in enumerate(free)}
    (rs,) = scene["rigid_surfaces"]

    def offset(t):
        return [pqscene.time_function(rs.get("displacement_x"), t),
                pqscene.time_function(rs.get("displacement_y"), t)]

    surface = RigidSurface(rs["points"], offset)
    (rc,) = scene["rigid_contacts"]
    assert rc["surface"] == rs["name"] and rc["nodes"] == [f"{bname}.top"]
    contacts = [NodeToSurface(f"{rc['name']}.{bname}.{n}", points[n],
                              [where.get(2 * n), where.get(2 * n + 1)], surface,
                              rc.get("friction", 0.0), len(free))
                for n in sets["top"]]
    dt, _, beta, gamma = pqscene.newmark(scene)
    Kf, Mf = K[np.ix_(free, free)], M[np.ix_(free, free)]
    model = PenaltyNewmark(Mf, np.zeros_like(Mf), Kf, contacts, pqscene.penalty(scene), dt,
                           beta, gamma)
    return model, free, points, K, M, sets["top"], lame


def check(model, hist, free, K, M):
    """The friction law and the momentum balance of the whole block."""
    for s in hist[1:]:
        for c, pt, pn, st in zip(model.contacts, s.p_t, s.p_n, s.states):
            bound = c.friction * abs(pn)
            assert abs(pt) <= bound * (1 + 1e-12) + 1e-300, (s.t, c.name, pt, pn)
            if st.kind == "slip":
                assert abs(abs(pt) - bound) <= 1e-12 * bound
    # trapezoidal rule: M (v_k+1 - v_k) = dt/2 (f_k + f_k+1) on all dofs, where
    # f = -K u - B^T p + R (R: support reactions, on fixed dofs). Summed over the x
    # and y dofs of the free nodes: sum M dv = dt/2 sum (-K u + f_c) on free dofs.
    n = len(M)
    err = 0.0
    fc_prev = np.zeros(n)
    for s0, s1 in zip(hist[:-1], hist[1:]):
        u0, u1, v0, v1 = (np.zeros(n) for _ in range(4))
        u0[free], u1[free], v0[free], v1[free] = s0.u, s1.u, s0.v, s1.v
        fc = np.zeros(n)
        lins = [c.linearise(s0.u, s0.t, s1.t) for c in model.contacts]
        fc[free] = model.contact_force(lins, s1.p_t, s1.p_n)
        for comp in (0, 1):
            r = np.zeros(n)
            r[free[free % 2 == comp]] = 1.0
            lhs = r @ M @ (v1 - v0)
            rhs = 0.5 * model.dt * r @ (-K @ (u0 + u1) + fc_prev + fc)
            scale = 0.5 * model.dt * (np.abs(fc).sum() + np.abs(K @ u1).sum()) + 1e-300
            err = max(err, abs(lhs - rhs) / scale)
        fc_prev = fc
    assert err <= 1e-10, err
    return {"energy_identity_error": float(model.energy_error),
            "momentum_balance_error": float(err)}


def main():
    for name in sys.argv[1:] or SCENES:
        scene = pqscene.load(HERE / "scenes" / f"{name}.toml")
        model, free, points, K, M, top, lame = build(scene)
        dt, steps, beta, gamma = pqscene.newmark(scene)
        n = len(free)
        hist = model.run(np.zeros(n), np.zeros(n), steps)
        checks = check(model, hist, free, K, M)
        (probe,) = scene["output"]["probes"]
        pn = int(probe.split(".")[1])
        where = {int(d): i for i, d in enumerate(free)}
        h = {"t": [s.t for s in hist]}
        for c, comp in ((0, "ux"), (1, "uy")):
            d = where.get(2 * pn + c)
            h[f"{probe}.{comp}"] = [float(s.u[d]) if d is not None else 0.0 for s in hist]
        h["contacts.normal_force"] = [float(s.p_n.sum()) for s in hist]
        h["contacts.tangential_force"] = [float(s.p_t.sum()) for s in hist]
        h["kinetic_energy"] = [float(0.5 * s.v @ model.mass @ s.v) for s in hist]
        h["strain_energy"] = [float(0.5 * s.u @ model.stiffness @ s.u) for s in hist]
        contacts = [{"name": c.name, "node": int(nd), "position": golden_io.floats(c.position),
                     "friction": c.friction,
                     "normal_force": [float(s.p_n[i]) for s in hist],
                     "tangential_force": [float(s.p_t[i]) for s in hist],
                     "gap": [float(s.gap[i]) for s in hist],
                     "state": [s.states[i].kind for s in hist]}
                    for i, (c, nd) in enumerate(zip(model.contacts, top))]
        params = {
            "scene": scene["file"],
            "scene_values": {k: v for k, v in scene.items() if k != "file"},
            "discretisation": "MeshQuad.init_tensor of pqcontact's node coordinates, "
                              "ElementVector(ElementQuad1()) 2x2 Gauss, plane strain, "
                              "mass: row sums of the consistent mass",
            "lame": {"lambda": lame[0], "mu": lame[1]},
            "dt": dt, "steps": steps, "beta": beta, "gamma": gamma,
            "penalty": model.eps,
            "free_dofs": n,
            "frames": "closest feature of the punch at d(t_k) from u_k: a face's interior "
                      "(its normal) or the apex (normal from the apex to the node, sign "
                      "by the faces' pseudo-normal), the first of exactly equal ones "
                      "(contact_frames.closest_feature, src/contact/closest.rs); "
                      "delta_hat = {-tau . dd, delta_k - n . dd}",
            "initial_state": "u0 = v0 = 0, a0 = 0",
            "solver": "active-set iterations on (K0bar + B^T D B) du = Rbar - B^T c "
                      "(penalty_newmark.py)",
        }
        out = golden_io.header("scikit-fem", version("scikit-fem"), params)
        out["checks"] = checks
        out["history"] = h
        out["contacts"] = contacts
        path = golden_io.write(f"{name}_skfem", out)
        closed = [sum(st.kind != "open" for st in s.states) for s in hist]
        print(f"wrote {path}: skfem {skfem.__version__}, {steps} steps; final total p_n "
              f"{h['contacts.normal_force'][-1]:.6g}, p_t {h['contacts.tangential_force'][-1]:.6g}, "
              f"apex node uy {h[probe + '.uy'][-1]:.6g}, closed contacts at the end "
              f"{closed[-1]}, max active-set iterations {max(s.iterations for s in hist)}, "
              f"slip states at the end {sum(st.kind == 'slip' for st in hist[-1].states)}; "
              f"checks {checks}")


if __name__ == "__main__":
    main()
