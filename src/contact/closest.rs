//! The closest feature of a polyline to a point: a segment's interior or a vertex,
//! the pairing of node-to-surface contacts (docs/method.md section 1).
//!
//! The gap is the signed distance to the polyline and the normal its gradient:
//!
//! - closest to the interior of a segment a -> b: the segment's left normal
//!   n = (-(b - a)_y, (b - a)_x) / |b - a| and the gap n . (x - a);
//! - closest to a vertex v shared by two segments: n = s (x - v) / |x - v| and the gap
//!   s |x - v|, the sign s = +1 when (x - v) . (n_1 + n_2) >= 0 (outside, the side the
//!   segments' normals point to) and -1 otherwise, n_1, n_2 the two segments' normals.
//!   The sum n_1 + n_2 decides the side correctly for every point whose closest
//!   point is v (the vertex pseudo-normal), so a node outside the body is never paired
//!   as penetrating. At a convex vertex (the apex of a wedge) an outside node can be
//!   closest to the vertex; inside a concave vertex a penetrating node can. A node
//!   within [`SNAP`] times the segment's length of v is at v, whichever feature is
//!   nearest (the medial axis through v, where the nearest face flips, is then not
//!   decided by round-off): n = (n_1 + n_2) / |n_1 + n_2| (the bisector) and gap 0;
//! - a penetrating point inside a convex vertex v (a -> v -> c turns towards the
//!   penetrating side, (v - a) x (c - v) < 0) whose two faces are tied (distances
//!   within [`SNAP`] times the shorter segment's length, the on-vertex tolerance, so
//!   round-off in the two distances cannot split the tie) is at v too: the bisector
//!   normal and the gap minus that distance. Along the bisector the normal is then
//!   the same on both sides of gap 0, and neither round-off nor segment order picks a
//!   face. The bisector lies in the generalised gradient of the signed distance there
//!   (every combination of n_1 and n_2) and is the member mirroring leaves unchanged.
//!   Concave vertices, and a strictly nearest face, are unaffected;
//! - a free end of the polyline (an end vertex that no other segment shares) is
//!   extended by its segment's line: beyond it the gap is the distance to that line,
//!   and the nearest point stays at the end (xi = 0 or 1).
//!
//! Other ties: the strictly nearest candidate wins, the first one (in segment order)
//! of exactly equal ones. A vertex's distance is computed from the vertex itself, so its
//! two segments give bitwise the same value and the vertex is one feature; different
//! features at equal distance have the same gap (the signed distance), and differ
//! only in the normal.

/// A node closer than this times a segment's length to one of its shared vertices is
/// at the vertex: 1e-12, a thousand times the round-off of coordinates of the order
/// of the segments' lengths, far below any physical gap.
pub const SNAP: f64 = 1e-12;

/// A polyline as the pairing sees it: `segment(i)` the ends `[a, b]` of segment i in
/// the current configuration, `neighbour(i, end)` the segment sharing its start
/// (`end = 0`) or its end (`end = 1`) vertex, `None` at a free end.
pub struct Polyline<S, N> {
    pub len: usize,
    pub segment: S,
    pub neighbour: N,
}

/// The segments of a [`Polyline`]: segment i's ends `[a, b]`.
pub(crate) trait Segments: Fn(usize) -> [[f64; 2]; 2] {}
impl<F: Fn(usize) -> [[f64; 2]; 2]> Segments for F {}

/// The neighbours of a [`Polyline`]'s segments: `(i, end)` to the segment sharing
/// segment i's start (`end = 0`) or end (`end = 1`) vertex.
pub(crate) trait Neighbours: Fn(usize, usize) -> Option<usize> {}
impl<F: Fn(usize, usize) -> Option<usize>> Neighbours for F {}

/// The feature of a polyline closest to a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    /// The segment (for a vertex: the first segment, in order, that has it).
    pub index: usize,
    /// Local coordinate of the closest point on that segment, 0 at a, 1 at b.
    pub xi: f64,
    pub normal: [f64; 2],
    /// Signed distance, positive outside (on the normals' side).
    pub gap: f64,
    /// Whether the closest point is a vertex shared by two segments.
    pub vertex: bool,
}

impl<S, N> Polyline<S, N>
where
    S: Fn(usize) -> [[f64; 2]; 2],
    N: Fn(usize, usize) -> Option<usize>,
{
    /// The closest feature to `x` (see the module doc); `None` without segments.
    pub fn closest(&self, x: [f64; 2]) -> Option<Closest> {
        let mut best: Option<(f64, Closest)> = None;
        for index in 0..self.len {
            let (dist, near) = match self.candidate(x, index) {
                Candidate::AtVertex(at) => return Some(at),
                Candidate::Near(dist, near) => (dist, near),
            };
            if best.as_ref().is_none_or(|(b, _)| dist < *b) {
                best = Some((dist, near));
            }
        }
        let (dist, near) = best?;
        Some(self.convex_tie(x, dist, near).unwrap_or(near))
    }

    /// Segment `index`'s candidate for the closest feature to `x`: at one of its
    /// shared vertices (within [`SNAP`] of it), else its distance and its feature.
    fn candidate(&self, x: [f64; 2], index: usize) -> Candidate {
        let [a, b] = (self.segment)(index);
        let d = sub(b, a);
        let r = sub(x, a);
        let len2 = dot(d, d);
        let t = dot(r, d) / len2;
        let snap = SNAP * len2.sqrt();
        // the distances to the shared vertices (each computed once: `hypot` is the
        // costliest operation of the pairing)
        let linked = |end: usize| (self.neighbour)(index, end).is_some();
        let to_a = linked(0).then(|| norm(r));
        if to_a.is_some_and(|dist| dist <= snap) {
            return Candidate::AtVertex(self.at_vertex(x, index, 0, 0.0));
        }
        let to_b = linked(1).then(|| norm(sub(x, b)));
        if to_b.is_some_and(|dist| dist <= snap) {
            return Candidate::AtVertex(self.at_vertex(x, index, 1, 0.0));
        }
        if let (true, Some(dist)) = (t <= 0.0, to_a) {
            Candidate::Near(dist, self.at_vertex(x, index, 0, dist))
        } else if let (true, Some(dist)) = (t >= 1.0, to_b) {
            Candidate::Near(dist, self.at_vertex(x, index, 1, dist))
        } else {
            let normal = left_normal(d);
            let gap = dot(normal, r);
            let near = Closest {
                index,
                xi: t.clamp(0.0, 1.0),
                normal,
                gap,
                vertex: false,
            };
            Candidate::Near(gap.abs(), near)
        }
    }

    /// The convex-vertex tie (module doc): `near`, the nearest candidate at `dist`, a
    /// penetrating face tied with a penetrating face of a neighbour that meets it at a
    /// convex vertex (distances within [`SNAP`] times the shorter segment's length)
    /// gives that vertex's bisector normal with `near`'s gap; `None` otherwise.
    fn convex_tie(&self, x: [f64; 2], dist: f64, near: Closest) -> Option<Closest> {
        if near.vertex || near.gap >= 0.0 {
            return None;
        }
        for end in 0..2 {
            let Some(other) = (self.neighbour)(near.index, end) else {
                continue;
            };
            let Candidate::Near(other_dist, other_near) = self.candidate(x, other) else {
                continue;
            };
            let (first, second) = if end == 1 {
                (near.index, other)
            } else {
                (other, near.index)
            };
            let [a, v] = (self.segment)(first);
            let [_, c] = (self.segment)(second);
            let (d1, d2) = (sub(v, a), sub(c, v));
            let convex = d1[0] * d2[1] - d1[1] * d2[0] < 0.0;
            let tol = SNAP * norm(d1).min(norm(d2));
            if !other_near.vertex
                && other_near.gap < 0.0
                && convex
                && (other_dist - dist).abs() <= tol
            {
                let index = near.index.min(other);
                let end = if index == first { 1 } else { 0 };
                return Some(self.bisector(index, end, near.gap));
            }
        }
        None
    }

    /// The vertex at `end` (0: a, 1: b) of segment `index`, shared with a neighbour,
    /// at distance `dist` from `x` (0: at the vertex): n = s (x - v) / |x - v|, gap
    /// s |x - v|, s the side of the pseudo-normal n_1 + n_2.
    fn at_vertex(&self, x: [f64; 2], index: usize, end: usize, dist: f64) -> Closest {
        if dist == 0.0 {
            return self.bisector(index, end, 0.0);
        }
        let ends = (self.segment)(index);
        let r = sub(x, ends[end]);
        let pseudo = self.pseudo_normal(index, end);
        let s = if dot(r, pseudo) >= 0.0 { 1.0 } else { -1.0 };
        Closest {
            index,
            xi: end as f64,
            normal: [s * r[0] / dist, s * r[1] / dist],
            gap: s * dist,
            vertex: true,
        }
    }

    /// The vertex at `end` of segment `index` with its bisector normal
    /// (n_1 + n_2) / |n_1 + n_2| and the gap `gap`.
    fn bisector(&self, index: usize, end: usize, gap: f64) -> Closest {
        let pseudo = self.pseudo_normal(index, end);
        let len = norm(pseudo);
        Closest {
            index,
            xi: end as f64,
            normal: [pseudo[0] / len, pseudo[1] / len],
            gap,
            vertex: true,
        }
    }

    /// The pseudo-normal n_1 + n_2 of the vertex at `end` of segment `index`: the sum
    /// of the unit normals of that segment and the neighbour sharing the vertex.
    fn pseudo_normal(&self, index: usize, end: usize) -> [f64; 2] {
        let [a, b] = (self.segment)(index);
        let other = (self.neighbour)(index, end).expect("a shared vertex");
        let [p, q] = (self.segment)(other);
        let [n1, n2] = [left_normal(sub(b, a)), left_normal(sub(q, p))];
        [n1[0] + n2[0], n1[1] + n2[1]]
    }
}

/// One segment's candidate for the closest feature.
enum Candidate {
    /// Within [`SNAP`] of a shared vertex: the vertex, whichever feature is nearest.
    AtVertex(Closest),
    /// The segment's nearest feature and its distance.
    Near(f64, Closest),
}

/// The unit left normal (-d_y, d_x) / |d| of a segment direction d.
fn left_normal(d: [f64; 2]) -> [f64; 2] {
    let len = norm(d);
    [-d[1] / len, d[0] / len]
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn norm(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}
