"""The axial bar scenes (dimension = 1) as a penalty Newmark model: node numbering,
initial velocities, node-pair contacts and probes as src/scene/build.rs builds them,
with the element matrices assembled by a reference tool (scikit-fem or DOLFINx).

Nodes are numbered bar by bar, <bar>.0 at `start` .. <bar>.<elements> at
`start + length`; `<bar>.start` is <bar>.0 and `<bar>.end` is <bar>.<elements>.
Every dof is free (the bar scenes have no supports).
"""

import numpy as np

import pqscene
from contact_frames import NodePair
from penalty_newmark import PenaltyNewmark


def build(scene, assemble):
    """(model, u0, v0, names): `assemble(x, E, A, rho, mass)` returns one bar's dense
    (K, M) on its nodes x (in order) for mass "consistent" or "lumped"."""
    assert scene.get("dimension", 1) == 1
    names, blocks, v0 = {}, [], []
    first = 0
    for bar in scene["bars"]:
        x = pqscene.bar_points(bar)
        mat = pqscene.material(scene, bar["material"])
        k, m = assemble(np.array(x), mat["youngs_modulus"], bar["area"], mat["density"],
                        bar.get("mass", "lumped"))
        blocks.append((k, m))
        n = bar["elements"]
        for i in range(n + 1):
            names[f"{bar['name']}.{i}"] = (first + i, x[i])
        names[f"{bar['name']}.start"] = names[f"{bar['name']}.0"]
        names[f"{bar['name']}.end"] = names[f"{bar['name']}.{n}"]
        v0 += [bar.get("velocity", 0.0)] * (n + 1)
        first += n + 1
    ndof = first
    K, M = np.zeros((ndof, ndof)), np.zeros((ndof, ndof))
    o = 0
    for k, m in blocks:
        s = slice(o, o + len(k))
        K[s, s], M[s, s] = k, m
        o += len(k)
    contacts = []
    for c in scene.get("contacts", []):
        (d1, x1), (d2, x2) = names[c["node1"]], names[c["node2"]]
        (normal,) = c["normal"]
        gap = c.get("gap", max(0.0, normal * (x2 - x1)))
        assert c.get("friction", 0.0) == 0.0
        contacts.append(NodePair(c["name"], [d1], [d2], [normal], gap, ndof))
    dt, _, beta, gamma = pqscene.newmark(scene)
    assert "damping" not in scene
    model = PenaltyNewmark(M, np.zeros_like(M), K, contacts, pqscene.penalty(scene), dt,
                           beta, gamma)
    return model, np.zeros(ndof), np.array(v0, dtype=float), names


def bar_masses(scene, model, names):
    """Per bar: (first dof, node count, mass from the rigid mode r^T M r)."""
    out = {}
    for bar in scene["bars"]:
        d0 = names[f"{bar['name']}.start"][0]
        n = bar["elements"] + 1
        r = np.zeros(len(model.mass))
        r[d0:d0 + n] = 1.0
        out[bar["name"]] = (d0, n, float(r @ model.mass @ r))
    return out


def history(scene, model, hist, names):
    """Per step t, the probes' u and v, each contact's p_n, s_n and gap, the bodies'
    momenta and the energy, as lists (the golden's "history")."""
    h = {"t": [s.t for s in hist]}
    for p in scene["output"]["probes"]:
        d = names[p][0]
        h[f"{p}.u"] = [float(s.u[d]) for s in hist]
        h[f"{p}.v"] = [float(s.v[d]) for s in hist]
    for i, c in enumerate(model.contacts):
        h[f"{c.name}.normal_force"] = [float(s.p_n[i]) for s in hist]
        h[f"{c.name}.gap"] = [float(s.gap[i]) for s in hist]
        h[f"{c.name}.state"] = [s.states[i].kind for s in hist]
    for name, (d0, n, _) in bar_masses(scene, model, names).items():
        r = np.zeros(len(model.mass))
        r[d0:d0 + n] = 1.0
        h[f"{name}.momentum"] = [float(r @ model.mass @ s.v) for s in hist]
    h["energy"] = [float(model.energy(s.u, s.v)) for s in hist]
    return h


def check(scene, model, hist, names):
    """Sanity checks every bar reference asserts; returns the measured values."""
    m = bar_masses(scene, model, names)
    total0 = sum(mass * bar.get("velocity", 0.0)
                 for (_, _, mass), bar in zip(m.values(), scene["bars"]))
    r = np.ones(len(model.mass))
    drift = max(abs(r @ model.mass @ s.v - total0) for s in hist) / abs(total0)
    # internal and contact forces are equal and opposite, the bars float: Newmark keeps
    # the total momentum to round-off
    assert drift <= 1e-12, drift
    # penalty: the contact force is eps times the penetration, p_n = eps min(0, s_n)
    for s in hist[1:]:
        assert np.allclose(s.p_n, model.eps * np.minimum(0.0, s.s_n), rtol=1e-12, atol=0)
    # node pairs are linear: the gap from u_k+1 is the linearised one
    gap_err = max(np.abs(s.gap - s.s_n).max() for s in hist)
    assert gap_err <= 1e-13 * scene["bars"][0]["length"], gap_err
    out = {"momentum_drift_relative": float(drift),
           "energy_identity_error": float(model.energy_error)}
    if len({b["material"] for b in scene["bars"]}) == 1:
        # identical bars exchange their velocities (docs/method.md section 6): bar 2 ends
        # with all the momentum; penalty and dispersion leave a few percent in bar 1
        # (measured 1.4% at eps = EA/h, 2.4% at 100 EA/h); 95% catches coupling or sign
        # errors, which would leave about half or more in bar 1
        d0, n, _ = m[scene["bars"][1]["name"]]
        share = float(model.mass[d0:d0 + n].sum(axis=0) @ hist[-1].v) / total0
        assert share > 0.95, share
        out["final_momentum_share_bar2"] = share
    return out
