#!/usr/bin/env python3
"""Times one peer engine on one pqcontact scene and prints the measurement as JSON.

    peer_bench.py ENGINE SCENE [--n N] [--penalty EPS] [--repeats R] [--budget S]

Called by `cargo run --release -p pqcontact-verification -- performance` once per
engine, scene and mesh (one process each, so that the peak memory is the engine's);
runnable by hand the same way. Engines (every one solves the penalty model of
docs/penalty.md at stiffness EPS, on the mesh, mass, remedy and Newmark of the scene,
peer_model.py):

  skfem-spsolve             scikit-fem assembly; active-set iterations on the full
                            system with a fresh scipy spsolve (SuperLU) of
                            K0bar + B^T D B per iteration (the straightforward user)
  skfem-cholmod-woodbury    scikit-fem assembly; K0bar factored once by CHOLMOD
                            (scikit-sparse); per iteration one CHOLMOD solve and a
                            Woodbury correction of rank = the active contact dofs
  dolfinx-mumps             DOLFINx assembly; per iteration a fresh PETSc KSP with
                            MUMPS LU of K0bar + B^T D B (the straightforward user)
  dolfinx-cholesky-woodbury DOLFINx assembly; K0bar factored once (PETSc Cholesky,
                            MUMPS); per iteration one solve and the Woodbury correction
  condensed-cholmod         pqcontact's own algorithm on CHOLMOD: K0bar factored once,
                            X = K0bar^-1 E_c and W = E_c^T X on the contact dofs; per
                            step one solve for the free increment, the contact law by
                            active-set iterations on the small condensed system
                            (docs/method.md section 4 with W -> W + 1/eps), and the
                            recovery du = du_free + X g (no second solve)

SCENE: a punch scene (one block; refined to N x N elements) or an axial bar scene.
The step time is the minimum over R runs of the run's mean step; a run stops when the
budget S (seconds of stepping, over all runs) is spent, so that a slow engine on a
large mesh times its first steps only ("steps_timed" < "steps"). Set-up: assembly,
factorisation and condensation, after an untimed warm-up build on a 2 x 2 mesh (the
imports, DOLFINx's just-in-time form compilation). Memory: the process's peak RSS,
and its value before the set-up (the interpreter, the libraries, the warm-up). Threads: the caller sets
OMP_NUM_THREADS=1 and the like; the history (total normal and tangential force,
strain energy per step) lets the caller compare every engine to pqcontact.
"""

import argparse
import json
import os
import platform
import resource
import sys
import time
from importlib.metadata import version

import numpy as np
import scipy
import scipy.linalg
import scipy.sparse as sp

import peer_model
import pqscene
from penalty_newmark import ContactState, add_contact_terms, law, same_states

ENGINES = {
    "skfem-spsolve": ("skfem", "straightforward"),
    "skfem-cholmod-woodbury": ("skfem", "strong"),
    "dolfinx-mumps": ("dolfinx", "straightforward"),
    "dolfinx-cholesky-woodbury": ("dolfinx", "strong"),
    "condensed-cholmod": ("skfem", "condensed"),
}
MAX_ITERATIONS = 100


def peak_rss_mb():
    """The process's RSS high-water mark: VmHWM of /proc/self/status (per address
    space, so it starts afresh at exec; ru_maxrss would keep the RSS of the process
    that forked this one)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


class FreshFactorisation:
    """(K0bar + E^T D E) du = rhs with a new factorisation per call. K0bar is stored
    with explicit zeros where D can enter, so each call only adds D's entries."""

    def __init__(self, model, backend):
        self.model, self.backend = model, backend
        cd = model.contact_dofs
        pairs = sorted({(a, b) for s in model.supports
                        for a in s for b in s})
        self.local = np.array(pairs, dtype=int).reshape(-1, 2)
        rows, cols = cd[self.local[:, 0]], cd[self.local[:, 1]]
        k0 = model.k0.tocoo()
        pattern = sp.coo_matrix((np.concatenate([k0.data, np.zeros(len(rows))]),
                                 (np.concatenate([k0.row, rows]),
                                  np.concatenate([k0.col, cols]))), shape=k0.shape).tocsr()
        pattern.sort_indices()
        self.k0 = pattern
        self.slots = np.array([pattern.indptr[r] + np.searchsorted(
            pattern.indices[pattern.indptr[r]:pattern.indptr[r + 1]], c)
            for r, c in zip(rows, cols)], dtype=int)
        assert np.array_equal(pattern.indices[self.slots], cols)
        if backend == "petsc":
            from petsc4py import PETSc
            self.PETSc = PETSc
            n = pattern.shape[0]
            self.b, self.x = PETSc.Vec().createSeq(n), PETSc.Vec().createSeq(n)

    def solve(self, d, rbar, r):
        data = self.k0.data.copy()
        data[self.slots] += d[self.local[:, 0], self.local[:, 1]]
        rhs = rbar.copy()
        rhs[self.model.contact_dofs] += r
        if self.backend == "scipy":
            a = sp.csr_matrix((data, self.k0.indices, self.k0.indptr), shape=self.k0.shape)
            return scipy.sparse.linalg.spsolve(a.tocsc(), rhs)
        PETSc = self.PETSc
        a = PETSc.Mat().createAIJ(self.k0.shape, csr=(self.k0.indptr, self.k0.indices, data),
                                  comm=PETSc.COMM_SELF)
        ksp = PETSc.KSP().create(PETSc.COMM_SELF)
        ksp.setOperators(a)
        ksp.setType("preonly")
        pc = ksp.getPC()
        pc.setType("lu")
        pc.setFactorSolverType("mumps")
        self.b.array[:] = rhs
        ksp.solve(self.b, self.x)
        out = self.x.array.copy()
        ksp.destroy()
        a.destroy()
        return out


class ReusedFactor:
    """K0bar factored once (CHOLMOD or PETSc/MUMPS Cholesky), with X = K0bar^-1 E_c and
    W = E_c^T X for the low-rank corrections."""

    def __init__(self, model, backend):
        self.model, self.backend = model, backend
        n, cd = model.n, model.contact_dofs
        if backend == "cholmod":
            from sksparse.cholmod import cholesky
            self.factor = cholesky(model.k0)
            e = np.zeros((n, len(cd)))
            e[cd, np.arange(len(cd))] = 1.0
            self.x = np.asfortranarray(self.factor(e))
        else:
            from petsc4py import PETSc
            k0 = model.k0.tocsr()
            self.a = PETSc.Mat().createAIJ(k0.shape, csr=(k0.indptr, k0.indices, k0.data),
                                           comm=PETSc.COMM_SELF)
            self.a.setOption(PETSc.Mat.Option.SPD, True)
            self.ksp = PETSc.KSP().create(PETSc.COMM_SELF)
            self.ksp.setOperators(self.a)
            self.ksp.setType("preonly")
            pc = self.ksp.getPC()
            pc.setType("cholesky")
            pc.setFactorSolverType("mumps")
            self.ksp.setUp()
            self.b, self.xv = PETSc.Vec().createSeq(n), PETSc.Vec().createSeq(n)
            rhs = PETSc.Mat().createDense((n, len(cd)), comm=PETSc.COMM_SELF)
            rhs.setUp()
            arr = rhs.getDenseArray()
            arr[:] = 0.0
            arr[cd, np.arange(len(cd))] = 1.0
            rhs.assemble()
            sol = PETSc.Mat().createDense((n, len(cd)), comm=PETSc.COMM_SELF)
            sol.setUp()
            pc.getFactorMatrix().matSolve(rhs, sol)
            self.x = np.asfortranarray(sol.getDenseArray().copy())
            rhs.destroy()
            sol.destroy()
        self.w = self.x[cd]

    def solve_k0(self, rhs):
        if self.backend == "cholmod":
            return self.factor(rhs)
        self.b.array[:] = rhs
        self.ksp.solve(self.b, self.xv)
        return self.xv.array.copy()

    def correction(self, d, y_c):
        """(active local dofs S, z): (K0bar + E^T D E)^-1 = K0bar^-1 - X_S z-map, with
        z = (I + D_SS W_SS)^-1 D_SS y_S (Woodbury; D need not be symmetric)."""
        s = np.flatnonzero(np.abs(d).sum(axis=0) + np.abs(d).sum(axis=1))
        if len(s) == 0:
            return s, np.zeros(0)
        dss = d[np.ix_(s, s)]
        z = scipy.linalg.solve(np.eye(len(s)) + dss @ self.w[np.ix_(s, s)], dss @ y_c[s])
        return s, z

    def solve(self, d, rbar, r):
        """The full system by one solve and the Woodbury correction."""
        rhs = rbar.copy()
        rhs[self.model.contact_dofs] += r
        y = self.solve_k0(rhs)
        s, z = self.correction(d, y[self.model.contact_dofs])
        if len(s):
            y -= self.x[:, s] @ z
        return y


def next_states(old, new):
    """The next guess of the active set: the law's states at the last increment,
    except that a contact whose slip direction reverses is tried as stick (the plain
    fixed point cycles slip+ <-> slip- on the massless contact nodes of the
    mass-redistributed punch; a converged set satisfies the law either way)."""
    return [ContactState("stick") if o.kind == "slip" and n.kind == "slip"
            and o.sign != n.sign else n for o, n in zip(old, new)]


def laws_of(model, lins, p_t_prev, du_c):
    return [law(lin, c.friction, model.eps, ptk, du_c)
            for c, lin, ptk in zip(model.contacts, lins, p_t_prev)]


def active_set_step(model, solver, lins, rbar, states, p_t_prev):
    """Active-set iterations on the full system, each a solve by `solver`."""
    nc = len(model.contact_dofs)
    for it in range(1, MAX_ITERATIONS + 1):
        d, r = np.zeros((nc, nc)), np.zeros(nc)
        add_contact_terms(d, r, model.contacts, lins, states, p_t_prev, model.eps,
                          model.supports)
        du = solver.solve(d, rbar, r)
        laws = laws_of(model, lins, p_t_prev, du[model.contact_dofs])
        new = [s for s, _, _ in laws]
        if same_states(new, states):
            return du, laws, it
        states = next_states(states, new)
    raise RuntimeError(f"the active set did not settle in {MAX_ITERATIONS} iterations")


def condensed_step(model, solver, lins, rbar, states, p_t_prev):
    """One solve for the free increment; the law on the contact dofs by active-set
    iterations on du_c = y_c - W_S z; the recovery du = du_free + X g."""
    nc = len(model.contact_dofs)
    du_free = solver.solve_k0(rbar)
    free_c = du_free[model.contact_dofs]
    for it in range(1, MAX_ITERATIONS + 1):
        d, r = np.zeros((nc, nc)), np.zeros(nc)
        add_contact_terms(d, r, model.contacts, lins, states, p_t_prev, model.eps,
                          model.supports)
        y_c = free_c + solver.w @ r
        s, z = solver.correction(d, y_c)
        du_c = y_c - solver.w[:, s] @ z if len(s) else y_c
        laws = laws_of(model, lins, p_t_prev, du_c)
        new = [st for st, _, _ in laws]
        if same_states(new, states):
            g = r.copy()
            g[s] -= z
            nz = np.flatnonzero(g)
            return du_free + solver.x[:, nz] @ g[nz], laws, it
        states = next_states(states, new)
    raise RuntimeError(f"the active set did not settle in {MAX_ITERATIONS} iterations")


def contact_force(model, lins, laws):
    """f_c = -B^T p on the free dofs (docs/method.md section 1)."""
    fc = np.zeros(len(model.contact_dofs))
    for lin, (_, pt, pn) in zip(lins, laws):
        fc -= pn * lin.b_n
        if lin.b_t is not None:
            fc -= pt * lin.b_t
    return fc


def run(model, solver, step, deadline, check):
    """One whole run (or up to `deadline`): per step its wall time and the history;
    with `check`, each step's equilibrium with the law at the converged increment
    (outside the timed part). Returns (times, history, iterations, max residual)."""
    u, v = model.u0.copy(), model.v0.copy()
    a = np.zeros(model.n)  # u0 = 0, no load: M a0 = 0 (src/integrator.rs initial_state)
    assert not u.any()
    cd = model.contact_dofs
    states = [ContactState() for _ in model.contacts]
    p_t = np.zeros(len(model.contacts))
    times, iterations, residual = [], [], 0.0
    hist = {"normal_force": [], "tangential_force": [], "strain_energy": []}
    for k in range(model.steps):
        t1 = (k + 1) * model.dt
        start = time.perf_counter()
        lins = [c.linearise(u[cd], t1 - model.dt, t1) for c in model.contacts]
        rbar = model.rbar(u, v, a)
        du, laws, it = step(model, solver, lins, rbar, states, p_t)
        u1, v1, a1 = model.update(u, v, a, du)
        times.append(time.perf_counter() - start)
        if check:
            fc = np.zeros(model.n)
            fc[cd] = contact_force(model, lins, laws)
            res = model.k0 @ du - rbar - fc
            scale = np.abs(rbar).max() + np.abs(fc).max() + np.abs(model.k0 @ du).max()
            residual = max(residual, float(np.abs(res).max() / scale))
        states = [s for s, _, _ in laws]
        p_t = np.array([pt for _, pt, _ in laws])
        u, v, a = u1, v1, a1
        iterations.append(it)
        hist["normal_force"].append(float(sum(pn for _, _, pn in laws)))
        hist["tangential_force"].append(float(p_t.sum()))
        hist["strain_energy"].append(float(0.5 * u @ (model.stiffness @ u)))
        if time.perf_counter() > deadline:
            break
    return times, hist, iterations, residual


def build(engine, scene, n, eps):
    tool, variant = ENGINES[engine]
    if "blocks" in scene:
        assemble = peer_model.skfem_q4 if tool == "skfem" else peer_model.dolfinx_q4
        model = peer_model.punch(scene, n, eps, assemble)
    else:
        if tool == "skfem":
            from skfem_bar_penalty import assemble
        else:
            from dolfinx_bar_penalty import assemble
        model = peer_model.bars(scene, eps, assemble)
    backend = {("skfem", "straightforward"): "scipy", ("dolfinx", "straightforward"): "petsc",
               ("skfem", "strong"): "cholmod", ("skfem", "condensed"): "cholmod",
               ("dolfinx", "strong"): "petsc"}[(tool, variant)]
    if variant == "straightforward":
        return model, FreshFactorisation(model, backend), active_set_step
    solver = ReusedFactor(model, backend)
    return model, solver, condensed_step if variant == "condensed" else active_set_step


def versions(tool):
    out = {"python": platform.python_version(), "numpy": np.__version__,
           "scipy": scipy.__version__}
    if tool == "skfem":
        out["scikit-fem"] = version("scikit-fem")
        out["scikit-sparse"] = version("scikit-sparse")
    else:
        from petsc4py import PETSc
        out["dolfinx"] = version("dolfinx-solver-real")
        out["petsc"] = ".".join(map(str, PETSc.Sys.getVersion()))
        out["petsc4py"] = version("petsc4py") if _has("petsc4py") else "bundled"
    return out


def _has(dist):
    try:
        version(dist)
        return True
    except Exception:
        return False


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("engine", choices=sorted(ENGINES))
    ap.add_argument("scene")
    ap.add_argument("--n", type=int, default=None, help="elements per side of the block")
    ap.add_argument("--penalty", type=float, default=1e5)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--budget", type=float, default=60.0,
                    help="seconds of stepping over all runs")
    args = ap.parse_args()
    if args.penalty <= 0 or args.repeats < 1 or args.budget <= 0:
        sys.exit(f"peer_bench.py: --penalty {args.penalty}, --repeats {args.repeats} and "
                 f"--budget {args.budget} must be positive")
    tool, variant = ENGINES[args.engine]
    if tool == "dolfinx":
        import fenicsx_mesh  # noqa: F401  (loads libmpi before PETSc)
        from petsc4py import PETSc  # noqa: F401
    else:
        import skfem  # noqa: F401
        import sksparse.cholmod  # noqa: F401
    scene = pqscene.load(args.scene)
    if "blocks" in scene and args.n is None:
        sys.exit(f"{scene['file']}: a punch scene needs --n")
    # untimed warm-up on a tiny model: DOLFINx compiles its forms just in time (cached
    # on disk after the first ever run) and the imports of the assembly load here
    build(args.engine, scene, 2 if args.n else None, args.penalty)
    baseline = peak_rss_mb()
    start = time.perf_counter()
    model, solver, step = build(args.engine, scene, args.n, args.penalty)
    setup = time.perf_counter() - start
    begin = time.perf_counter()
    deadline = begin + args.budget
    best, first = None, None
    runs = 0
    while runs < args.repeats and (runs == 0 or time.perf_counter() < deadline):
        times, hist, iterations, residual = run(model, solver, step, deadline, runs == 0)
        runs += 1
        if first is None:
            first = (hist, iterations, residual, len(times))
        if len(times) < first[3]:
            break  # a partial later run is not comparable
        mean = sum(times) / len(times)
        best = mean if best is None else min(best, mean)
    hist, iterations, residual, steps_timed = first
    # the penalty law is solved exactly at the converged active set: equilibrium to
    # round-off (measured up to 1e-13; the Woodbury corrections keep it)
    assert residual <= 1e-9, residual
    out = {
        "engine": args.engine, "tool": tool, "variant": variant,
        "versions": versions(tool),
        "scene": scene["file"], "n": args.n, "penalty": args.penalty,
        "dofs": model.n, "contact_dofs": int(len(model.contact_dofs)),
        "steps": model.steps, "steps_timed": steps_timed, "runs": runs,
        "setup_s": setup, "step_s": best,
        "iterations_per_step": float(np.mean(iterations)),
        "equilibrium_residual": residual,
        "rss_before_setup_mb": baseline, "peak_rss_mb": peak_rss_mb(),
        "threads": {k: os.environ.get(k) for k in
                    ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")},
        "model": model.description,
        "history": hist,
    }
    json.dump(out, sys.stdout)
    print()


if __name__ == "__main__":
    main()
