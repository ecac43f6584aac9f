"""Newmark time stepping with penalty contact, the model of docs/penalty.md.

The same equations as pqcontact, solved differently: pqcontact condenses onto the
contact dofs and solves an LCP by Lemke; this module iterates on the active set of
the full (free-dof) system until the contact states no longer change.

One step t_k -> t_k+1 (docs/method.md section 3, total form):

    (K0bar + B^T D B) du = Rbar - B^T c,   K0bar = M/(beta dt^2) + gamma C/(beta dt) + K,
    Rbar = P_k+1 - K u_k + M [v_k/(beta dt) + (1/(2 beta) - 1) a_k]
           + C [(gamma/beta - 1) v_k + dt (gamma/(2 beta) - 1) a_k],

where p = D B du + c is the penalty law linearised in the current states:

    s = B du + delta_hat (rows and delta_hat from u_k at t_k);
    open (s_n >= 0): p = 0;
    closed: p_n = eps s_n; with friction mu > 0 the trial p_t* = p_t,k + eps s_t,
    stick if |p_t*| <= mu |p_n| (p_t = p_t*), else slip p_t = mu |p_n| sign(p_t*).

Then a_k+1 = du/(beta dt^2) - v_k/(beta dt) - (1/(2 beta) - 1) a_k and
v_k+1 = v_k + dt [(1 - gamma) a_k + gamma a_k+1].

The model works on the free dofs only (supports fixed at zero), with dense matrices:
the reference models have at most a few hundred dofs.
"""

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Linearisation:
    """One contact's rows of B (over the free dofs) and delta_hat in one step."""

    b_n: np.ndarray
    dh_n: float
    b_t: np.ndarray | None = None  # with friction only
    dh_t: float = 0.0


@dataclass
class ContactState:
    """'open', 'closed' (frictionless), 'stick' or 'slip' with the slip sign."""

    kind: str = "open"
    sign: float = 0.0


@dataclass
class StepResult:
    t: float
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    p_n: np.ndarray
    p_t: np.ndarray
    s_n: np.ndarray  # linearised gap at t_k+1
    gap: np.ndarray  # gap from u_k+1 at t_k+1 (the nearest segment again)
    states: list
    iterations: int


def law(lin, friction, eps, p_t_prev, du):
    """(state, p_t, p_n) of one contact from the increment du (docs/penalty.md)."""
    s_n = lin.b_n @ du + lin.dh_n
    if s_n >= 0.0:
        return ContactState("open"), 0.0, 0.0
    p_n = eps * s_n
    if friction == 0.0:
        return ContactState("closed"), 0.0, p_n
    trial = p_t_prev + eps * (lin.b_t @ du + lin.dh_t)
    if abs(trial) <= friction * abs(p_n):
        return ContactState("stick"), trial, p_n
    sign = 1.0 if trial > 0.0 else -1.0
    return ContactState("slip", sign), friction * abs(p_n) * sign, p_n


def add_contact_terms(lhs, rhs, contacts, lins, states, p_t_prev, eps, supports=None):
    """Adds the penalty law linearised in `states` to the step's system, in place:
    B^T p = D du + c, lhs += D, rhs -= c, so that lhs du = rhs is
    (K0bar + D) du = Rbar - c. lhs and rhs are over the space of the rows `lins`: the
    free dofs, or a subset such as the contact dofs (then lhs starts as zeros).
    `supports` (optional, one index array per contact) are the entries its rows can
    be nonzero on: the outer products are then formed on those entries only."""
    whole = (slice(None), slice(None))
    for i, (con, lin, st, ptk) in enumerate(zip(contacts, lins, states, p_t_prev)):
        if st.kind == "open":
            continue
        s = slice(None) if supports is None else supports[i]
        ix = whole if supports is None else np.ix_(s, s)
        b_n = lin.b_n[s]
        # normal: p_n = eps (b_n du + dh_n)
        lhs[ix] += eps * np.outer(b_n, b_n)
        rhs[s] -= eps * lin.dh_n * b_n
        if st.kind == "stick":  # p_t = p_t,k + eps (b_t du + dh_t)
            b_t = lin.b_t[s]
            lhs[ix] += eps * np.outer(b_t, b_t)
            rhs[s] -= (ptk + eps * lin.dh_t) * b_t
        elif st.kind == "slip":  # p_t = mu |p_n| sign = -mu sign p_n
            b_t = lin.b_t[s]
            f = -con.friction * st.sign * eps
            lhs[ix] += f * np.outer(b_t, b_n)
            rhs[s] -= f * lin.dh_n * b_t


def same_states(a, b):
    return all(x.kind == y.kind and x.sign == y.sign for x, y in zip(a, b))


@dataclass
class PenaltyNewmark:
    """M, C, K on the free dofs; `contacts` are objects with `friction`,
    `linearise(u, t0, t1) -> Linearisation` and `gap(u, t) -> float`."""

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    contacts: list
    eps: float
    dt: float
    beta: float = 0.25
    gamma: float = 0.5
    max_iterations: int = 100
    k0: np.ndarray = field(init=False)

    def __post_init__(self):
        b, g, dt = self.beta, self.gamma, self.dt
        self.k0 = self.mass / (b * dt * dt) + g * self.damping / (b * dt) + self.stiffness

    def initial_acceleration(self, u0, v0, load0):
        """a0 from M a0 = P(0) - C v0 - K u0 (src/integrator.rs initial_state; every
        free dof of the reference models carries mass)."""
        return np.linalg.solve(self.mass, load0 - self.damping @ v0 - self.stiffness @ u0)

    def rbar(self, u, v, a, load):
        b, g, dt = self.beta, self.gamma, self.dt
        return (load - self.stiffness @ u
                + self.mass @ (v / (b * dt) + (0.5 / b - 1.0) * a)
                + self.damping @ ((g / b - 1.0) * v + dt * (0.5 * g / b - 1.0) * a))

    def step(self, k, u, v, a, p_t_prev, states, load):
        """Step k -> k + 1 from (u, v, a) at t_k; `p_t_prev` are the tangential forces
        at t_k and `states` the initial guess of the active set."""
        dt, eps = self.dt, self.eps
        t1 = (k + 1) * dt
        t0 = t1 - dt  # as src/integrator.rs: t - dt
        lins = [c.linearise(u, t0, t1) for c in self.contacts]
        rbar = self.rbar(u, v, a, load)
        states = list(states)
        for it in range(1, self.max_iterations + 1):
            lhs = self.k0.copy()
            rhs = rbar.copy()
            add_contact_terms(lhs, rhs, self.contacts, lins, states, p_t_prev, eps)
            du = np.linalg.solve(lhs, rhs)
            laws = [law(lin, c.friction, eps, ptk, du)
                    for c, lin, ptk in zip(self.contacts, lins, p_t_prev)]
            new_states = [s for s, _, _ in laws]
            if same_states(new_states, states):
                break
            states = new_states
        else:
            raise RuntimeError(f"step {k + 1}: the active set did not settle in "
                               f"{self.max_iterations} iterations")
        p_t = np.array([pt for _, pt, _ in laws])
        p_n = np.array([pn for _, _, pn in laws])
        # equilibrium with the law evaluated at the converged du (not the linearised one)
        fc = self.contact_force(lins, p_t, p_n)
        resid = self.k0 @ du - rbar - fc
        scale = np.abs(rbar).max() + np.abs(fc).max() + np.abs(self.k0 @ du).max()
        assert np.abs(resid).max() <= 1e-11 * scale, (k + 1, np.abs(resid).max(), scale)
        b, g = self.beta, self.gamma
        a1 = du / (b * dt * dt) - v / (b * dt) - (0.5 / b - 1.0) * a
        v1 = v + dt * ((1.0 - g) * a + g * a1)
        s_n = np.array([lin.b_n @ du + lin.dh_n for lin in lins])
        u1 = u + du
        gap = np.array([c.gap(u1, t1) for c in self.contacts])
        return StepResult(t1, u1, v1, a1, p_n, p_t, s_n, gap, states, it), fc

    @staticmethod
    def contact_force(lins, p_t, p_n):
        """Nodal contact forces f_c = -B^T p (docs/method.md section 1)."""
        fc = np.zeros_like(lins[0].b_n) if lins else 0.0
        for lin, pt, pn in zip(lins, p_t, p_n):
            fc = fc - pn * lin.b_n
            if lin.b_t is not None:
                fc = fc - pt * lin.b_t
        return fc

    def run(self, u0, v0, steps, load=None):
        """The history: a list of StepResult, the first the initial state (no contact
        force). Checks the trapezoidal energy identity step by step when beta = 1/4,
        gamma = 1/2 and C = 0: dE = du . (f_c,k + f_c,k+1)/2 + du . (P_k + P_k+1)/2."""
        n = len(u0)
        load = load or (lambda t: np.zeros(n))
        nc = len(self.contacts)
        a0 = self.initial_acceleration(u0, v0, load(0.0))
        zeros = np.zeros(nc)
        gap0 = np.array([c.gap(u0, 0.0) for c in self.contacts])
        hist = [StepResult(0.0, u0.copy(), v0.copy(), a0, zeros, zeros, gap0, gap0,
                           [ContactState() for _ in range(nc)], 0)]
        fc_prev = np.zeros(n)
        trapezoidal = (self.beta, self.gamma) == (0.25, 0.5) and not self.damping.any()
        self.energy_error = 0.0
        for k in range(steps):
            s = hist[-1]
            res, fc = self.step(k, s.u, s.v, s.a, s.p_t, s.states, load((k + 1) * self.dt))
            if trapezoidal:
                du = res.u - s.u
                de = self.energy(res.u, res.v) - self.energy(s.u, s.v)
                work = du @ (0.5 * (fc_prev + fc)) + du @ (0.5 * (load(s.t) + load(res.t)))
                scale = max(self.energy(res.u, res.v), abs(work), 1e-300)
                self.energy_error = max(self.energy_error, abs(de - work) / scale)
            fc_prev = fc
            hist.append(res)
        if trapezoidal:
            assert self.energy_error <= 1e-9, self.energy_error
        return hist

    def energy(self, u, v):
        """Kinetic + strain energy 1/2 v^T M v + 1/2 u^T K u."""
        return 0.5 * v @ self.mass @ v + 0.5 * u @ self.stiffness @ u
