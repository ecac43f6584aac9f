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
//!
//! The search reads a polyline's data in one configuration through `Geometry`:
//! computed where it is read ([`Polyline`]: a deformable surface or a rigid body's
//! outline, in the configuration each pairing gives), or once for every point paired
//! in that configuration (`Placed`: a rigid surface at time t, since every contact of
//! the surface is paired at the same t in a step, docs/method.md section 5.1). Both
//! compute each value by the same operations, so the pairing is bitwise the same. A
//! vertex's distance, the one `hypot` left per point and segment, is taken only where
//! it can decide: within [`SNAP`], or when r . r does not show it certainly farther
//! than the nearest feature so far (`beyond`).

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
        closest(self, x)
    }
}

/// A segment in the current configuration: its ends a and b, d = b - a and d . d.
#[derive(Debug, Clone, Copy)]
struct Segment {
    a: [f64; 2],
    b: [f64; 2],
    d: [f64; 2],
    length2: f64,
}

impl Segment {
    fn new(a: [f64; 2], b: [f64; 2]) -> Self {
        let d = sub(b, a);
        Self {
            a,
            b,
            d,
            length2: dot(d, d),
        }
    }
}

/// What the pairing reads of a polyline in one configuration (module doc).
trait Geometry {
    /// The number of segments.
    fn len(&self) -> usize;
    fn segment(&self, i: usize) -> Segment;
    /// The segment sharing segment i's start (`end = 0`) or end (`end = 1`) vertex.
    fn neighbour(&self, i: usize, end: usize) -> Option<usize>;
    /// Segment i's unit left normal ([`left_normal`]), `segment` its [`Segment`].
    fn normal(&self, i: usize, segment: &Segment) -> [f64; 2];
    /// Segment i's length |d|.
    fn length(&self, i: usize) -> f64;
    /// The pseudo-normal n_1 + n_2 of the vertex at `end` of segment i
    /// ([`pseudo_normal`]).
    fn pseudo_normal(&self, i: usize, end: usize) -> [f64; 2];
    /// The bisector (n_1 + n_2) / |n_1 + n_2| of the vertex at `end` of segment i.
    fn bisector(&self, i: usize, end: usize) -> [f64; 2];
}

impl<S, N> Geometry for Polyline<S, N>
where
    S: Fn(usize) -> [[f64; 2]; 2],
    N: Fn(usize, usize) -> Option<usize>,
{
    fn len(&self) -> usize {
        self.len
    }

    fn segment(&self, i: usize) -> Segment {
        let [a, b] = (self.segment)(i);
        Segment::new(a, b)
    }

    fn neighbour(&self, i: usize, end: usize) -> Option<usize> {
        (self.neighbour)(i, end)
    }

    fn normal(&self, _: usize, segment: &Segment) -> [f64; 2] {
        left_normal(segment.d)
    }

    fn length(&self, i: usize) -> f64 {
        norm(self.segment(i).d)
    }

    fn pseudo_normal(&self, i: usize, end: usize) -> [f64; 2] {
        let other = (self.neighbour)(i, end).expect("a shared vertex");
        let [n1, n2] = [i, other].map(|s| left_normal(self.segment(s).d));
        pseudo_normal(n1, n2)
    }

    fn bisector(&self, i: usize, end: usize) -> [f64; 2] {
        unit(self.pseudo_normal(i, end))
    }
}

/// A polyline's [`Geometry`] in one configuration computed once, for every point
/// paired in it: each segment's ends, d, d . d, its length and unit normal, and at its
/// shared vertices the pseudo-normal and the bisector (module doc; docs/method.md
/// sections 1 and 5.1). [`Self::place`] overwrites it for a new configuration.
#[derive(Debug, Clone, Default)]
pub(crate) struct Placed {
    segments: Vec<PlacedSegment>,
}

#[derive(Debug, Clone, Copy)]
struct PlacedSegment {
    segment: Segment,
    length: f64,
    normal: [f64; 2],
    neighbours: [Option<usize>; 2],
    /// Per end, the vertex's pseudo-normal and bisector (zero at a free end).
    pseudo_normals: [[f64; 2]; 2],
    bisectors: [[f64; 2]; 2],
}

impl Placed {
    /// Computes the data of `polyline` in its configuration, in place of the previous
    /// configuration's (no allocation once the segments fit): the values
    /// [`Polyline`]'s [`Geometry`] computes where it reads them, by the same
    /// operations.
    pub(crate) fn place<S, N>(&mut self, polyline: &Polyline<S, N>)
    where
        S: Fn(usize) -> [[f64; 2]; 2],
        N: Fn(usize, usize) -> Option<usize>,
    {
        self.segments.clear();
        self.segments.extend((0..polyline.len).map(|i| {
            let segment = polyline.segment(i);
            let length = norm(segment.d);
            PlacedSegment {
                segment,
                length,
                normal: left_normal_of(segment.d, length),
                neighbours: [0, 1].map(|end| (polyline.neighbour)(i, end)),
                pseudo_normals: [[0.0; 2]; 2],
                bisectors: [[0.0; 2]; 2],
            }
        }));
        for i in 0..self.segments.len() {
            for end in 0..2 {
                if let Some(other) = self.segments[i].neighbours[end] {
                    let n1 = self.segments[i].normal;
                    let pseudo = pseudo_normal(n1, self.segments[other].normal);
                    let at = &mut self.segments[i];
                    at.pseudo_normals[end] = pseudo;
                    at.bisectors[end] = unit(pseudo);
                }
            }
        }
    }

    /// The closest feature to `x` (see the module doc); `None` without segments.
    pub(crate) fn closest(&self, x: [f64; 2]) -> Option<Closest> {
        closest(self, x)
    }

    /// The number of segments.
    pub(crate) fn len(&self) -> usize {
        self.segments.len()
    }

    /// Segment i's ends `[a, b]`.
    pub(crate) fn ends(&self, i: usize) -> [[f64; 2]; 2] {
        let s = &self.segments[i].segment;
        [s.a, s.b]
    }

    /// Segment i's unit left normal.
    pub(crate) fn normal(&self, i: usize) -> [f64; 2] {
        self.segments[i].normal
    }
}

impl Geometry for Placed {
    fn len(&self) -> usize {
        self.segments.len()
    }

    fn segment(&self, i: usize) -> Segment {
        self.segments[i].segment
    }

    fn neighbour(&self, i: usize, end: usize) -> Option<usize> {
        self.segments[i].neighbours[end]
    }

    fn normal(&self, i: usize, _: &Segment) -> [f64; 2] {
        self.segments[i].normal
    }

    fn length(&self, i: usize) -> f64 {
        self.segments[i].length
    }

    fn pseudo_normal(&self, i: usize, end: usize) -> [f64; 2] {
        self.segments[i].pseudo_normals[end]
    }

    fn bisector(&self, i: usize, end: usize) -> [f64; 2] {
        self.segments[i].bisectors[end]
    }
}

/// The closest feature of `polyline` to `x` (see the module doc); `None` without
/// segments.
fn closest(polyline: &impl Geometry, x: [f64; 2]) -> Option<Closest> {
    let mut best: Option<(f64, Closest)> = None;
    for index in 0..polyline.len() {
        let bound = best.map_or(f64::INFINITY, |(dist, _)| dist);
        let (dist, near) = match candidate(polyline, x, index, bound) {
            Candidate::AtVertex(at) => return Some(at),
            Candidate::Near(dist, near) => (dist, near),
            Candidate::Farther => continue,
        };
        if best.is_none_or(|(b, _)| dist < b) {
            best = Some((dist, near));
        }
    }
    let (dist, near) = best?;
    Some(convex_tie(polyline, x, dist, near).unwrap_or(near))
}

/// Segment `index`'s candidate for the closest feature to `x`: at one of its shared
/// vertices (within [`SNAP`] of it), else its distance and its feature, or
/// [`Candidate::Farther`] when that feature is a vertex certainly farther than
/// `bound` (which then needs no distance; a negative `bound` needs no vertex).
#[inline(always)]
fn candidate(polyline: &impl Geometry, x: [f64; 2], index: usize, bound: f64) -> Candidate {
    let segment = polyline.segment(index);
    let r = sub(x, segment.a);
    let t = dot(r, segment.d) / segment.length2;
    let snap = SNAP * segment.length2.sqrt();
    let shared = [0, 1].map(|end| polyline.neighbour(index, end).is_some());
    let to = [r, sub(x, segment.b)];
    for end in 0..2 {
        if shared[end] && within(to[end], snap) {
            return Candidate::AtVertex(at_vertex(polyline, index, end, to[end], 0.0));
        }
    }
    let end = if t <= 0.0 && shared[0] {
        Some(0)
    } else if t >= 1.0 && shared[1] {
        Some(1)
    } else {
        None
    };
    match end {
        Some(end) if beyond(to[end], bound) => Candidate::Farther,
        Some(end) => {
            let dist = norm(to[end]);
            Candidate::Near(dist, at_vertex(polyline, index, end, to[end], dist))
        }
        None => {
            let normal = polyline.normal(index, &segment);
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
}

/// The convex-vertex tie (module doc): `near`, the nearest candidate at `dist`, a
/// penetrating face tied with a penetrating face of a neighbour that meets it at a
/// convex vertex (distances within [`SNAP`] times the shorter segment's length)
/// gives that vertex's bisector normal with `near`'s gap; `None` otherwise.
fn convex_tie(polyline: &impl Geometry, x: [f64; 2], dist: f64, near: Closest) -> Option<Closest> {
    if near.vertex || near.gap >= 0.0 {
        return None;
    }
    for end in 0..2 {
        let Some(other) = polyline.neighbour(near.index, end) else {
            continue;
        };
        // the neighbour's face, if that is its candidate (a vertex is no tie)
        let Candidate::Near(other_dist, other_near) =
            candidate(polyline, x, other, f64::NEG_INFINITY)
        else {
            continue;
        };
        let (first, second) = if end == 1 {
            (near.index, other)
        } else {
            (other, near.index)
        };
        // a -> v -> c, d1 = v - a and d2 = c - v
        let (d1, d2) = (polyline.segment(first).d, polyline.segment(second).d);
        let convex = d1[0] * d2[1] - d1[1] * d2[0] < 0.0;
        let tol = SNAP * polyline.length(first).min(polyline.length(second));
        if !other_near.vertex && other_near.gap < 0.0 && convex && (other_dist - dist).abs() <= tol
        {
            let index = near.index.min(other);
            let end = if index == first { 1 } else { 0 };
            return Some(bisector(polyline, index, end, near.gap));
        }
    }
    None
}

/// The vertex at `end` (0: a, 1: b) of segment `index`, shared with a neighbour,
/// `r` = x - v from it at distance `dist` = |r| (0: at the vertex):
/// n = s (x - v) / |x - v|, gap s |x - v|, s the side of the pseudo-normal n_1 + n_2.
fn at_vertex(
    polyline: &impl Geometry,
    index: usize,
    end: usize,
    r: [f64; 2],
    dist: f64,
) -> Closest {
    if dist == 0.0 {
        return bisector(polyline, index, end, 0.0);
    }
    let pseudo = polyline.pseudo_normal(index, end);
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
fn bisector(polyline: &impl Geometry, index: usize, end: usize, gap: f64) -> Closest {
    Closest {
        index,
        xi: end as f64,
        normal: polyline.bisector(index, end),
        gap,
        vertex: true,
    }
}

/// One segment's candidate for the closest feature.
enum Candidate {
    /// Within [`SNAP`] of a shared vertex: the vertex, whichever feature is nearest.
    AtVertex(Closest),
    /// The segment's nearest feature and its distance.
    Near(f64, Closest),
    /// The segment's nearest feature is a vertex farther than the bound asked for.
    Farther,
}

/// Whether |r| <= `limit`, the `hypot` taken only if r . r leaves it open
/// ([`beyond`]).
fn within(r: [f64; 2], limit: f64) -> bool {
    !beyond(r, limit) && norm(r) <= limit
}

/// Whether |r| > `limit` certainly, so that `hypot(r) <= limit` is false, decided
/// from r . r alone where it can be: a negative limit, or r . r > (1 + 1e-6) limit^2
/// with limit^2 a normal number. Then |r|^2 > (1 + 1e-6)(1 - 4 eps) limit^2 (r . r's
/// round-off is within 3 eps, its underflow below 1e-15 of limit^2), so
/// |r| > (1 + 4e-7) limit, and `hypot`'s error (below an ulp) cannot bring it to
/// limit. Otherwise false (undecided: the caller takes the `hypot`).
fn beyond(r: [f64; 2], limit: f64) -> bool {
    let limit2 = limit * limit;
    limit < 0.0 || (limit2 >= f64::MIN_POSITIVE && dot(r, r) > (1.0 + 1e-6) * limit2)
}

/// The pseudo-normal n_1 + n_2 of a vertex from its two segments' unit normals.
fn pseudo_normal(n1: [f64; 2], n2: [f64; 2]) -> [f64; 2] {
    [n1[0] + n2[0], n1[1] + n2[1]]
}

/// The unit left normal (-d_y, d_x) / |d| of a segment direction d.
fn left_normal(d: [f64; 2]) -> [f64; 2] {
    left_normal_of(d, norm(d))
}

/// [`left_normal`] of d with its length `length` = |d|.
fn left_normal_of(d: [f64; 2], length: f64) -> [f64; 2] {
    [-d[1] / length, d[0] / length]
}

/// v / |v|.
fn unit(v: [f64; 2]) -> [f64; 2] {
    let len = norm(v);
    [v[0] / len, v[1] / len]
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 4096, ..ProptestConfig::default() })]

        /// [`beyond`] decides only what `hypot` would: whenever it holds,
        /// hypot(r) > limit, for r of every magnitude (subnormal to overflowing
        /// r . r) and limits within a few ulps of |r|, where r . r's round-off alone
        /// would mislead, as well as far from it.
        #[test]
        fn beyond_only_where_hypot_exceeds_the_limit(
            m in (-1.0f64..1.0, -1.0f64..1.0),
            e in -1074i32..540,
            ulps in -8i64..=8,
            scale in 0.5f64..2.0,
        ) {
            let r = [m.0 * 2f64.powi(e), m.1 * 2f64.powi(e)];
            let h = norm(r);
            let near = f64::from_bits(h.to_bits().wrapping_add_signed(ulps));
            for limit in [near, h * scale, h * (1.0 + 1e-6), h * (1.0 + 2e-6)] {
                if beyond(r, limit) {
                    prop_assert!(h > limit, "r {:?}: |r| {} <= limit {}", r, h, limit);
                }
            }
        }
    }

    /// And it decides the clear cases without the `hypot`: a point twice the limit
    /// away, at every magnitude whose square is a normal number, and any point for
    /// a negative limit; it leaves open |r| = limit and a limit whose square is
    /// subnormal.
    #[test]
    fn beyond_decides_clear_cases() {
        for e in [-500, -20, 0, 20, 500] {
            let s = 2f64.powi(e);
            assert!(beyond([3.0 * s, 4.0 * s], 2.5 * s), "scale 2^{e}");
            assert!(!beyond([3.0 * s, 4.0 * s], 5.0 * s), "scale 2^{e}");
        }
        assert!(beyond([0.0, 0.0], -1.0));
        assert!(!beyond([1e-200, 0.0], 1e-300));
    }
}
