"""Contact frames, rows of B and delta_hat as src/contact.rs computes them
(docs/method.md sections 1 and 5), over the free dofs of a reference model."""

import math

import numpy as np

from penalty_newmark import Linearisation


class NodePair:
    """Node-to-node contact along a fixed unit normal n from body 1 into body 2:
    gap delta = delta_0 + n . (u2 - u1); B_n = n on node 2, -n on node 1."""

    def __init__(self, name, dofs1, dofs2, normal, initial_gap, ndof):
        self.name, self.friction = name, 0.0
        self.row = np.zeros(ndof)
        for d1, d2, nc in zip(dofs1, dofs2, normal):
            if d1 is not None:
                self.row[d1] -= nc
            if d2 is not None:
                self.row[d2] += nc
        self.initial_gap = initial_gap

    def gap(self, u, t):
        return self.initial_gap + self.row @ u

    def linearise(self, u, t0, t1):
        # node pairs have no prescribed counterpart motion: delta_hat = delta_k
        return Linearisation(self.row.copy(), self.gap(u, t0))


class RigidSurface:
    """A rigid polyline translated by d(t); the body lies on its left."""

    def __init__(self, points, offset):
        self.points, self.offset = points, offset

    def frame(self, x, t):
        """(normal, tangent, gap) of the nearest segment to x with the surface at d(t):
        the first segment wins ties (src/contact.rs RigidSurface::closest)."""
        off = self.offset(t)
        best = None
        for p, q in zip(self.points[:-1], self.points[1:]):
            a = [p[0] + off[0], p[1] + off[1]]
            d = [q[0] - p[0], q[1] - p[1]]
            len2 = d[0] * d[0] + d[1] * d[1]
            r = [x[0] - a[0], x[1] - a[1]]
            s = min(max((r[0] * d[0] + r[1] * d[1]) / len2, 0.0), 1.0)
            dist = math.hypot(r[0] - s * d[0], r[1] - s * d[1])
            if best is None or dist < best[0]:
                ln = math.sqrt(len2)
                tangent = [d[0] / ln, d[1] / ln]
                normal = [-tangent[1], tangent[0]]
                best = (dist, normal, tangent, normal[0] * r[0] + normal[1] * r[1])
        return best[1:]


class NodeToSurface:
    """A block node (body 2) against a rigid surface (body 1): B^e = R^e on the
    node's free dofs, delta_hat = {-tau . dd, delta_k - n . dd}, dd = d(t1) - d(t0).
    `dofs` are the node's free-dof indices (None where held); a held node is
    frictionless (normal row only, src/scene/build.rs)."""

    def __init__(self, name, position, dofs, surface, friction, ndof):
        self.name, self.position, self.dofs, self.surface = name, position, dofs, surface
        self.friction = 0.0 if None in dofs else friction
        self.ndof = ndof

    def _x(self, u):
        return [self.position[c] + (u[d] if d is not None else 0.0)
                for c, d in enumerate(self.dofs)]

    def gap(self, u, t):
        return self.surface.frame(self._x(u), t)[2]

    def _row(self, direction):
        row = np.zeros(self.ndof)
        for d, c in zip(self.dofs, direction):
            if d is not None:
                row[d] = c
        return row

    def linearise(self, u, t0, t1):
        n, tau, gap = self.surface.frame(self._x(u), t0)
        a, b = self.surface.offset(t0), self.surface.offset(t1)
        dd = [b[0] - a[0], b[1] - a[1]]
        dh_n = gap - (n[0] * dd[0] + n[1] * dd[1])
        if self.friction == 0.0:
            return Linearisation(self._row(n), dh_n)
        return Linearisation(self._row(n), dh_n, self._row(tau),
                             -(tau[0] * dd[0] + tau[1] * dd[1]))
