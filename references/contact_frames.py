"""Contact frames, rows of B and delta_hat as src/contact/mod.rs computes them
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


SNAP = 1e-12  # src/contact/closest.rs SNAP


def _left_normal(d):
    ln = math.hypot(d[0], d[1])
    return [-d[1] / ln, d[0] / ln]


def closest_feature(x, segments, neighbour):
    """(normal, gap) of the feature of a polyline closest to x, the rule of
    src/contact/closest.rs (docs/method.md section 1), operation for operation:

    - the interior of segment a -> b: its left normal n, gap n . (x - a);
    - a vertex v shared with a neighbouring segment: n = s (x - v) / |x - v|,
      gap s |x - v|, s = +1 if (x - v) . (n_1 + n_2) >= 0 else -1 (the pseudo-normal of
      the two segments' normals); n = (n_1 + n_2) / |n_1 + n_2|, gap 0 within
      SNAP |b - a| of v (whichever feature is nearest);
    - a free end (no neighbour): the end segment's line continues beyond it;
    - a penetrating point whose nearest face and a neighbouring face meeting it at a
      convex vertex are tied (penetrating face candidates, distances within SNAP times
      the shorter segment's length): n = (n_1 + n_2) / |n_1 + n_2|, the gap the nearest
      face's.

    Otherwise the strictly nearest candidate wins, the first in segment order of equal
    ones. `segments[i]` is [a, b]; `neighbour(i, end)` the segment sharing its start
    (end 0) or end (end 1) vertex, or None."""
    def bisector(i, end, gap):
        p, q = segments[neighbour(i, end)]
        a, b = segments[i]
        n1 = _left_normal([b[0] - a[0], b[1] - a[1]])
        n2 = _left_normal([q[0] - p[0], q[1] - p[1]])
        pseudo = [n1[0] + n2[0], n1[1] + n2[1]]
        ln = math.hypot(pseudo[0], pseudo[1])
        return [pseudo[0] / ln, pseudo[1] / ln], gap

    def at_vertex(i, end, dist):
        if dist == 0.0:
            return bisector(i, end, 0.0)
        a, b = segments[i]
        v = segments[i][end]
        rv = [x[0] - v[0], x[1] - v[1]]
        p, q = segments[neighbour(i, end)]
        n1 = _left_normal([b[0] - a[0], b[1] - a[1]])
        n2 = _left_normal([q[0] - p[0], q[1] - p[1]])
        pseudo = [n1[0] + n2[0], n1[1] + n2[1]]
        s = 1.0 if rv[0] * pseudo[0] + rv[1] * pseudo[1] >= 0.0 else -1.0
        return [s * rv[0] / dist, s * rv[1] / dist], s * dist

    def candidate(i):
        """("at", (normal, gap)) on a shared vertex, else (dist, normal, gap, vertex)."""
        a, b = segments[i]
        d = [b[0] - a[0], b[1] - a[1]]
        r = [x[0] - a[0], x[1] - a[1]]
        len2 = d[0] * d[0] + d[1] * d[1]
        t = (r[0] * d[0] + r[1] * d[1]) / len2
        snap = SNAP * math.sqrt(len2)
        for end, v in ((0, a), (1, b)):
            if neighbour(i, end) is not None and math.hypot(x[0] - v[0], x[1] - v[1]) <= snap:
                return "at", at_vertex(i, end, 0.0)
        end = 0 if t <= 0.0 else 1 if t >= 1.0 else None
        if end is not None and neighbour(i, end) is not None:
            v = (a, b)[end]
            dist = math.hypot(x[0] - v[0], x[1] - v[1])
            return (dist, *at_vertex(i, end, dist), True)
        n = _left_normal(d)
        gap = n[0] * r[0] + n[1] * r[1]
        return abs(gap), n, gap, False

    best, best_i = None, None
    for i in range(len(segments)):
        c = candidate(i)
        if c[0] == "at":
            return c[1]
        if best is None or c[0] < best[0]:
            best, best_i = c, i
    dist, n, gap, vertex = best
    if not vertex and gap < 0.0:
        for end in (0, 1):
            j = neighbour(best_i, end)
            if j is None:
                continue
            dj, _, gj, vj = candidate(j)
            first, second = (best_i, j) if end == 1 else (j, best_i)
            a, v = segments[first]
            _, c = segments[second]
            d1, d2 = [v[0] - a[0], v[1] - a[1]], [c[0] - v[0], c[1] - v[1]]
            convex = d1[0] * d2[1] - d1[1] * d2[0] < 0.0
            tol = SNAP * min(math.hypot(*d1), math.hypot(*d2))
            if not vj and gj < 0.0 and convex and abs(dj - dist) <= tol:
                i = min(best_i, j)
                return bisector(i, 1 if i == first else 0, gap)
    return n, gap


class RigidSurface:
    """A rigid polyline translated by d(t); the body lies on its left."""

    def __init__(self, points, offset):
        self.points, self.offset = points, offset

    def frame(self, x, t):
        """(normal, tangent, gap) of the closest feature to x with the surface at d(t)
        (closest_feature, as src/contact/mod.rs RigidSurface::closest): segment i from
        point i to i + 1, closed when the first and last points coincide."""
        off = self.offset(t)
        pts = [[p[0] + off[0], p[1] + off[1]] for p in self.points]
        segments = list(zip(pts[:-1], pts[1:]))
        last, closed = len(segments) - 1, self.points[0] == self.points[-1]

        def neighbour(i, end):
            if end == 0:
                return i - 1 if i > 0 else (last if closed else None)
            return i + 1 if i < last else (0 if closed else None)

        normal, gap = closest_feature(x, segments, neighbour)
        return normal, [normal[1], -normal[0]], gap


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
