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
//!   decided by round-off): n = (n_1 + n_2) / |n_1 + n_2| and gap 0;
//! - a free end of the polyline (an end vertex that no other segment shares) is
//!   extended by its segment's line: beyond it the gap is the distance to that line,
//!   and the nearest point stays at the end (xi = 0 or 1).
//!
//! Ties: the strictly nearest candidate wins, the first one (in segment order) of
//! exactly equal ones. A vertex's distance is computed from the vertex itself, so its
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
            let [a, b] = (self.segment)(index);
            let d = sub(b, a);
            let r = sub(x, a);
            let len2 = dot(d, d);
            let t = dot(r, d) / len2;
            let snap = SNAP * len2.sqrt();
            let linked = |end: usize| (self.neighbour)(index, end).is_some();
            if linked(0) && norm(r) <= snap {
                return Some(self.at_vertex(x, index, 0, 0.0));
            }
            if linked(1) && norm(sub(x, b)) <= snap {
                return Some(self.at_vertex(x, index, 1, 0.0));
            }
            let (dist, near) = if t <= 0.0 && linked(0) {
                let dist = norm(r);
                (dist, self.at_vertex(x, index, 0, dist))
            } else if t >= 1.0 && linked(1) {
                let dist = norm(sub(x, b));
                (dist, self.at_vertex(x, index, 1, dist))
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
                (gap.abs(), near)
            };
            if best.as_ref().is_none_or(|(b, _)| dist < *b) {
                best = Some((dist, near));
            }
        }
        best.map(|(_, near)| near)
    }

    /// The vertex at `end` (0: a, 1: b) of segment `index`, shared with a neighbour,
    /// at distance `dist` from `x` (0: at the vertex): n = s (x - v) / |x - v|, gap
    /// s |x - v|, s the side of the pseudo-normal n_1 + n_2.
    fn at_vertex(&self, x: [f64; 2], index: usize, end: usize, dist: f64) -> Closest {
        let ends = (self.segment)(index);
        let other = (self.neighbour)(index, end).expect("a shared vertex");
        let [p, q] = (self.segment)(other);
        let [n1, n2] = [left_normal(sub(ends[1], ends[0])), left_normal(sub(q, p))];
        let pseudo = [n1[0] + n2[0], n1[1] + n2[1]];
        let r = sub(x, ends[end]);
        let (normal, gap) = if dist == 0.0 {
            let len = norm(pseudo);
            ([pseudo[0] / len, pseudo[1] / len], 0.0)
        } else {
            let s = if dot(r, pseudo) >= 0.0 { 1.0 } else { -1.0 };
            ([s * r[0] / dist, s * r[1] / dist], s * dist)
        };
        Closest {
            index,
            xi: end as f64,
            normal,
            gap,
            vertex: true,
        }
    }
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
