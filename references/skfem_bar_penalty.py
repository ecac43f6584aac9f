#!/usr/bin/env python3
"""Independent reference: the penalty bar impact in scikit-fem (MeshLine, ElementLineP1).

Scenes (parameters have one source): references/scenes/bar_penalty.toml (eps = EA/h),
bar_penalty_stiff.toml (eps = 100 EA/h) and bar_penalty_dissimilar.toml (E1 = 49,
eps = 4e4). Writes golden/<scene name>_skfem.json each.

Model: each bar a MeshLine of its nodes (pqcontact's positions) with ElementLineP1,
stiffness E A u' v', consistent mass rho A u v (exact with skfem's default
quadrature); penalty contact and Newmark as docs/penalty.md (penalty_newmark.py:
active-set iterations on the full system).

Checks asserted: skfem's matrices equal the closed-form element matrices EA/h [[1, -1],
[-1, 1]] and rho A h/6 [[2, 1], [1, 2]] (1e-12); total momentum constant (1e-12);
the trapezoidal energy identity dE = du . (f_c,k + f_c,k+1)/2 per step (1e-9);
p_n = eps min(0, s_n); identical bars: bar 2 ends with over 95% of the momentum (the
exact solution: all of it); and a second formulation of the same step, the one
pqcontact uses (condensed on the contact: p = min(0, s_free)/(W + 1/eps),
W = B K0bar^-1 B^T), gives the same history (relative 1e-10: round-off, amplified by the cancellation in
eps (u2 - u1) and by the contact nodes' stiff penalty oscillation).
"""

from importlib.metadata import version
from pathlib import Path

import numpy as np
import skfem
from skfem import Basis, BilinearForm, ElementLineP1, MeshLine, asm

import bar_model
import golden_io
import pqscene

HERE = Path(__file__).resolve().parent
SCENES = ["bar_penalty", "bar_penalty_stiff", "bar_penalty_dissimilar"]


def assemble(x, E, A, rho, mass):
    """One bar's (K, M) on its nodes x, in the order of x."""
    mesh = MeshLine(x)
    assert np.array_equal(mesh.p[0], x), "MeshLine kept the node order"
    basis = Basis(mesh, ElementLineP1())

    @BilinearForm
    def stiffness(u, v, w):
        return E * A * u.grad[0] * v.grad[0]

    @BilinearForm
    def consistent(u, v, w):
        return rho * A * u * v

    K = asm(stiffness, basis).toarray()
    M = asm(consistent, basis).toarray()
    if mass == "lumped":
        M = np.diag(M.sum(axis=1))
    # closed-form element matrices
    Kc, Mc = np.zeros_like(K), np.zeros_like(M)
    for e, h in enumerate(np.diff(x)):
        s = slice(e, e + 2)
        Kc[s, s] += E * A / h * np.array([[1.0, -1.0], [-1.0, 1.0]])
        me = rho * A * h / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
        Mc[s, s] += me if mass == "consistent" else np.diag(me.sum(axis=1))
    assert np.abs(K - Kc).max() <= 1e-12 * np.abs(Kc).max()
    assert np.abs(M - Mc).max() <= 1e-12 * np.abs(Mc).max()
    return K, M


def condensed_run(model, u0, v0, steps):
    """The same steps by condensation on the single contact (docs/method.md section 4
    with W -> W + 1/eps): du = du_free - X p, p = min(0, s_free)/(W + 1/eps)."""
    (c,) = model.contacts
    b = c.row
    X = np.linalg.solve(model.k0, b)
    W = b @ X
    u, v = u0.copy(), v0.copy()
    a = model.initial_acceleration(u0, v0, np.zeros_like(u0))
    out = [(u.copy(), v.copy(), 0.0)]
    beta, gamma, dt = model.beta, model.gamma, model.dt
    for _ in range(steps):
        du = np.linalg.solve(model.k0, model.rbar(u, v, a, np.zeros_like(u)))
        s_free = b @ du + c.gap(u, 0.0)
        p = min(0.0, s_free) / (W + 1.0 / model.eps)
        du -= X * p
        a1 = du / (beta * dt * dt) - v / (beta * dt) - (0.5 / beta - 1.0) * a
        v = v + dt * ((1.0 - gamma) * a + gamma * a1)
        u, a = u + du, a1
        out.append((u.copy(), v.copy(), p))
    return out


def relative(a, b):
    """max |a - b| / max |b| over a history."""
    a, b = np.asarray(a), np.asarray(b)
    return float(np.abs(a - b).max() / np.abs(b).max())


def main():
    for name in SCENES:
        scene = pqscene.load(HERE / "scenes" / f"{name}.toml")
        model, u0, v0, names = bar_model.build(scene, assemble)
        dt, steps, beta, gamma = pqscene.newmark(scene)
        hist = model.run(u0, v0, steps)
        checks = bar_model.check(scene, model, hist, names)
        other = condensed_run(model, u0, v0, steps)
        cross_uv = max(relative([s.u for s in hist], [o[0] for o in other]),
                       relative([s.v for s in hist], [o[1] for o in other]))
        cross_p = relative([s.p_n[0] for s in hist], [o[2] for o in other])
        # round-off only, but amplified: p_n = eps (u2 - u1 + gap) by the cancellation
        # (eps |u| / max |p_n| up to 6e3), and v of the contact nodes, whose penalty
        # oscillation is far beyond the step (omega dt of order 10), at every state
        # switch; measured up to 1.2e-11 (dissimilar bars, 29 switches)
        assert cross_uv <= 1e-10 and cross_p <= 1e-10, (cross_uv, cross_p)
        checks["condensed_formulation_max_relative_difference"] = {"u_v": cross_uv,
                                                                   "p_n": cross_p}
        h = bar_model.history(scene, model, hist, names)
        masses = bar_model.bar_masses(scene, model, names)
        params = {
            "scene": scene["file"],
            "scene_values": {k: v for k, v in scene.items() if k != "file"},
            "discretisation": "per bar MeshLine(node x) + ElementLineP1, consistent mass "
                              "rho A u v, stiffness E A u' v' (skfem default quadrature)",
            "dt": dt, "steps": steps, "beta": beta, "gamma": gamma,
            "penalty": model.eps,
            "initial_state": "u0 = 0, v0 per bar, a0 from M a0 = -K u0 - C v0 = 0",
            "solver": "active-set iterations on (K0bar + B^T D B) du = Rbar - B^T c "
                      "(penalty_newmark.py)",
            "bar_masses": {k: m for k, (_, _, m) in masses.items()},
        }
        out = golden_io.header("scikit-fem", version("scikit-fem"), params)
        out["checks"] = checks
        out["history"] = h
        path = golden_io.write(f"{name}_skfem", out)
        p = np.array(h["interface.normal_force"])
        closed = [t for t, s in zip(h["t"], h["interface.state"]) if s != "open"]
        print(f"wrote {path}: skfem {skfem.__version__}, {steps} steps, "
              f"min p_n {p.min():.6g}, closed steps {len(closed)} "
              f"({closed[0] if closed else None} .. {closed[-1] if closed else None}), "
              f"final momenta {[round(h[f'{b}.momentum'][-1], 12) for b in ('bar1', 'bar2')]}, "
              f"checks {checks}")


if __name__ == "__main__":
    main()
