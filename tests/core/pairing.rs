//! Pairing at vertices (src/contact/closest.rs, docs/method.md section 1): the gap of a node
//! against a rigid polyline or a deformable surface is the exact signed distance,
//! computed here independently (point-to-segment distances, and inside/outside by
//! the graph's height or by ray crossing, no normals), and a node outside the body
//! is never paired as penetrating. A rigid surface placed at a time (its segments,
//! normals and pseudo-normals computed once for every point paired against it) pairs
//! bitwise as the same polyline computed where read.

use pqcontact::contact::{DeformableSurface, Frame, RigidSurface};
use pqcontact::fem::time_function::TimeFunction;
use proptest::prelude::*;

/// Distances of points 1 to 20 from polylines of segments 1 to 10 long are computed
/// from differences and one square root each: a few ulps of 20, so 1e-12.
const TOL: f64 = 1e-12;

fn rigid(points: Vec<[f64; 2]>) -> RigidSurface {
    RigidSurface::new("s", points, [None, None])
}

fn dist_to_segment(x: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let t = (((x[0] - a[0]) * dx + (x[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    (x[0] - a[0] - t * dx).hypot(x[1] - a[1] - t * dy)
}

/// Distance to the line through a and b beyond a (the ray from a away from b), and
/// |x - a| if x projects onto the segment's side.
fn dist_to_ray(x: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    let t = (((x[0] - a[0]) * dx + (x[1] - a[1]) * dy) / (dx * dx + dy * dy)).max(0.0);
    (x[0] - a[0] - t * dx).hypot(x[1] - a[1] - t * dy)
}

/// A graph y = f(x) over decreasing x (the punch's orientation: the body, outside
/// the rigid surface, lies below), its ends continued as rays: the signed distance
/// of `x`, positive below the graph.
fn graph_signed_distance(points: &[[f64; 2]], x: [f64; 2]) -> f64 {
    let n = points.len();
    let mut d = points
        .windows(2)
        .map(|w| dist_to_segment(x, w[0], w[1]))
        .fold(f64::INFINITY, f64::min);
    d = d.min(dist_to_ray(x, points[0], points[1]));
    d = d.min(dist_to_ray(x, points[n - 1], points[n - 2]));
    // height of the graph at x[0], extrapolated linearly beyond the ends
    let k = (0..n - 1)
        .find(|&k| x[0] >= points[k + 1][0])
        .unwrap_or(n - 2);
    let (a, b) = (points[k], points[k + 1]);
    let height = a[1] + (b[1] - a[1]) * (x[0] - a[0]) / (b[0] - a[0]);
    if x[1] <= height {
        d
    } else {
        -d
    }
}

/// A closed polygon traversed clockwise (outside on the left): the signed distance,
/// positive outside, inside by counting the crossings of a ray towards +x.
fn polygon_signed_distance(points: &[[f64; 2]], x: [f64; 2]) -> f64 {
    let d = points
        .windows(2)
        .map(|w| dist_to_segment(x, w[0], w[1]))
        .fold(f64::INFINITY, f64::min);
    let crossings = points
        .windows(2)
        .filter(|w| {
            let (a, b) = (w[0], w[1]);
            (a[1] > x[1]) != (b[1] > x[1])
                && x[0] < a[0] + (x[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        })
        .count();
    if crossings % 2 == 1 {
        -d
    } else {
        d
    }
}

/// The frame's gap is the exact signed distance, the normal is a unit vector and
/// x - gap n lies on the surface (distance `on_surface` from it, as measured by the
/// exact function), and a node outside (exact distance > 0) has a gap >= 0.
fn check_frame(frame: &Frame, exact: f64, on_surface: impl Fn([f64; 2]) -> f64, x: [f64; 2]) {
    assert!(
        (frame.gap - exact).abs() <= TOL,
        "x = {x:?}: gap {} against the signed distance {exact}",
        frame.gap
    );
    if exact > 0.0 {
        assert!(frame.gap >= 0.0, "x = {x:?} outside paired as penetrating");
    }
    let [nx, ny] = frame.normal;
    assert!(
        (nx.hypot(ny) - 1.0).abs() <= 1e-14,
        "normal {:?}",
        frame.normal
    );
    let foot = [x[0] - frame.gap * nx, x[1] - frame.gap * ny];
    assert!(
        on_surface(foot).abs() <= TOL,
        "x = {x:?}: x - gap n = {foot:?} is {} off the surface",
        on_surface(foot)
    );
}

/// A graph over decreasing x: 2 to 8 segments, x steps 1 to 4, heights -5 to 5, so
/// both convex and concave vertices occur.
fn graph() -> impl Strategy<Value = Vec<[f64; 2]>> {
    proptest::collection::vec((1.0f64..4.0, -5.0f64..5.0), 3..9).prop_map(|steps| {
        let mut x = 10.0;
        steps
            .into_iter()
            .map(|(dx, y)| {
                x -= dx;
                [x, y]
            })
            .collect()
    })
}

/// A closed star-shaped polygon round the origin, clockwise: 3 to 9 vertices at
/// sorted angles, radii 2 to 6 (convex and concave vertices), the first repeated last.
fn polygon() -> impl Strategy<Value = Vec<[f64; 2]>> {
    proptest::collection::vec((0.0f64..1.0, 2.0f64..6.0), 3..10).prop_map(|v| {
        let n = v.len() as f64;
        let mut points: Vec<[f64; 2]> = v
            .iter()
            .enumerate()
            .map(|(k, &(jitter, r))| {
                let angle = -std::f64::consts::TAU * (k as f64 + 0.8 * jitter) / n;
                [r * angle.cos(), r * angle.sin()]
            })
            .collect();
        points.push(points[0]);
        points
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Open rigid polylines: the gap is the signed distance to the polyline with its
    /// ends continued as rays, everywhere round it.
    #[test]
    fn rigid_polyline_gap_is_the_signed_distance(
        points in graph(),
        xs in proptest::collection::vec((-12.0f64..12.0, -10.0f64..10.0), 32),
    ) {
        let surface = rigid(points.clone());
        for (px, py) in xs {
            let x = [px, py];
            let frame = surface.frame_at(x, 0.0);
            let exact = graph_signed_distance(&points, x);
            check_frame(&frame, exact, |p| graph_signed_distance(&points, p), x);
        }
    }

    /// Closed rigid polygons (first point = last): the same, inside by ray crossing.
    #[test]
    fn rigid_polygon_gap_is_the_signed_distance(
        points in polygon(),
        xs in proptest::collection::vec((-8.0f64..8.0, -8.0f64..8.0), 32),
    ) {
        let surface = rigid(points.clone());
        for (px, py) in xs {
            let x = [px, py];
            let frame = surface.frame_at(x, 0.0);
            let exact = polygon_signed_distance(&points, x);
            check_frame(&frame, exact, |p| polygon_signed_distance(&points, p), x);
        }
    }

    /// A deformable surface of the same graphs, its nodes at the points: the gap is
    /// the signed distance and body 1's shape functions give the closest point
    /// (x - gap n = sum N_a x_a).
    #[test]
    fn deformable_surface_gap_is_the_signed_distance(
        points in graph(),
        xs in proptest::collection::vec((-12.0f64..12.0, -10.0f64..10.0), 32),
    ) {
        let segments = (0..points.len() - 1).map(|k| [k, k + 1]).collect();
        let surface = DeformableSurface::new("s", segments);
        for (px, py) in xs {
            let x = [px, py];
            let frame = surface.frame_at(x, |n| points[n]);
            let exact = graph_signed_distance(&points, x);
            check_frame(&frame, exact, |p| graph_signed_distance(&points, p), x);
            let weights: f64 = frame.master.iter().map(|&(_, w)| w).sum();
            prop_assert!((weights - 1.0).abs() <= 1e-15);
            prop_assert!(frame.master.iter().all(|&(_, w)| (0.0..=1.0).contains(&w)));
            // a foot on the segments (not on the rays that continue the free ends)
            // is interpolated by the shape functions
            let foot = [x[0] - frame.gap * frame.normal[0], x[1] - frame.gap * frame.normal[1]];
            let on_segments = points
                .windows(2)
                .map(|w| dist_to_segment(foot, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            if on_segments <= TOL {
                let interpolated = frame.master.iter().fold([0.0, 0.0], |s, &(n, w)| {
                    [s[0] + w * points[n][0], s[1] + w * points[n][1]]
                });
                prop_assert!((foot[0] - interpolated[0]).hypot(foot[1] - interpolated[1]) <= 1e-11);
            }
        }
    }
}

/// The punch of scenes/punch_frictionless.toml (apex (0, 10), faces at
/// tan(theta) = 0.5): a node under the apex, outside the wedge, is closest to the
/// apex and has the distance to it as its gap, normal from the apex to the node,
/// whichever face is listed first (the fan below the apex between the face normals,
/// 26.6 degrees either side of the axis); nodes on the bisector above the apex
/// (inside) are penetrating by their distance to the faces; a node within
/// 1e-12 times a face's length of the apex is at it.
#[test]
fn punch_apex_pairs_with_the_vertex() {
    for points in [
        vec![[10.0, 15.0], [0.0, 10.0], [-10.0, 15.0]],
        vec![[10.0, 15.0], [0.0, 10.0], [-10.0, 15.0], [-20.0, 20.0]],
    ] {
        let punch = rigid(points);
        for (x, y) in [(0.0, 9.0), (0.2, 9.5), (-0.04, 9.9), (1e-17, 10.0 - 1e-9)] {
            let f = punch.frame_at([x, y], 0.0);
            let d = x.hypot(y - 10.0);
            assert!(
                (f.gap - d).abs() <= 1e-15 * 10.0,
                "({x}, {y}): gap {}",
                f.gap
            );
            let n = [x / d, (y - 10.0) / d];
            assert!((f.normal[0] - n[0]).abs() <= 1e-12 && (f.normal[1] - n[1]).abs() <= 1e-12);
        }
        // inside, on the bisector: distance to either face, h cos(theta)
        let f = punch.frame_at([0.0, 11.0], 0.0);
        let cos = 1.0 / 1.25f64.sqrt();
        assert!((f.gap + cos).abs() <= 1e-14, "gap {}", f.gap);
        // at the apex, or inside or outside it by round-off: gap 0, the normal along
        // the bisector (down)
        for y in [10.0, 10.0 + 1e-14, 10.0 - 1e-14] {
            let f = punch.frame_at([0.0, y], 0.0);
            assert_eq!(f.gap, 0.0);
            assert!((f.normal[0]).abs() <= 1e-15 && (f.normal[1] + 1.0).abs() <= 1e-15);
        }
    }
}

/// A concave corner (the rigid body below a V-shaped valley, traversed with the
/// outside, above, on the left): a node inside
/// the rigid body under the corner is closest to the vertex and penetrates by its
/// distance to it; outside on the bisector the gap is the distance to the faces.
#[test]
fn concave_corner_pairs_inside_with_the_vertex() {
    // outside (left of travel) is above: from the left end to the right end
    let valley = rigid(vec![[-10.0, 5.0], [0.0, 0.0], [10.0, 5.0]]);
    let f = valley.frame_at([0.1, -1.0], 0.0);
    let d = 0.1f64.hypot(1.0);
    assert!((f.gap + d).abs() <= 1e-14, "gap {}", f.gap);
    assert!((f.normal[0] + 0.1 / d).abs() <= 1e-14 && (f.normal[1] - 1.0 / d).abs() <= 1e-14);
    let f = valley.frame_at([0.0, 1.0], 0.0);
    assert!(
        (f.gap - 2.0 / 5.0f64.sqrt()).abs() <= 1e-14,
        "gap {}",
        f.gap
    );
}

/// Inside a convex vertex, on its bisector, both faces are equally near: the node is
/// paired with the vertex, normal along the bisector (n_1 + n_2)/|n_1 + n_2| and gap
/// minus its distance to the faces, on both sides of gap 0 alike (src/contact/closest.rs,
/// the convex-vertex tie). A wedge of half-angle atan(1/m) opening upward, apex at
/// (cx, cy), and its mirror image (traversed the other way, so the faces come in
/// the other order): the same normal mirrored, the same gap. A node off the bisector
/// by 1e-6 (far beyond the tie tolerance, 1e-12 of a face's length) keeps its
/// nearest face's normal. Tolerances: coordinates up to 40, so 1e-13.
#[test]
fn convex_vertex_tie_takes_the_bisector() {
    for (cx, cy, m) in [(0.0, 10.0, 2.0), (3.5, -7.25, 0.75), (-12.0, 4.0, 5.0)] {
        let wedge = vec![
            [cx + 10.0, cy + 10.0 / m],
            [cx, cy],
            [cx - 10.0, cy + 10.0 / m],
        ];
        let mirrored: Vec<[f64; 2]> = wedge
            .iter()
            .rev()
            .map(|p| [2.0 * cx - p[0], p[1]])
            .collect();
        let half = (1.0 / m).atan();
        let face = [half.sin(), -half.cos()]; // the normal of the face on the right
        for depth in [1e-9, 1e-3, 0.37, 2.0] {
            let x = [cx, cy + depth];
            let expected = -depth * half.cos();
            for points in [&wedge, &mirrored] {
                let f = rigid(points.clone()).frame_at(x, 0.0);
                assert!(
                    (f.gap - expected).abs() <= 1e-13,
                    "depth {depth}: gap {}",
                    f.gap
                );
                assert!(
                    f.normal[0].abs() <= 1e-15 && (f.normal[1] + 1.0).abs() <= 1e-15,
                    "depth {depth}: normal {:?}",
                    f.normal
                );
            }
            // off the bisector, inside the wedge (depth well above 1e-6 / m)
            for side in [1.0, -1.0].into_iter().filter(|_| depth >= 1e-3) {
                let off = [cx + side * 1e-6, cy + depth];
                let f = rigid(wedge.clone()).frame_at(off, 0.0);
                let g = rigid(mirrored.clone()).frame_at([2.0 * cx - off[0], off[1]], 0.0);
                let n = [side * face[0], face[1]];
                assert!(
                    (f.normal[0] - n[0]).abs() <= 1e-13 && (f.normal[1] - n[1]).abs() <= 1e-13,
                    "side {side}, depth {depth}: normal {:?}",
                    f.normal
                );
                assert!((g.normal[0] + f.normal[0]).abs() <= 1e-13);
                assert!(
                    (g.normal[1] - f.normal[1]).abs() <= 1e-13 && (g.gap - f.gap).abs() <= 1e-13
                );
                let exact = -(depth * half.cos() - 1e-6 * half.sin());
                assert!(
                    (f.gap - exact).abs() <= 1e-13,
                    "off the bisector: gap {}",
                    f.gap
                );
            }
        }
        // gap 0 along the bisector: the on-vertex snap gives the same normal
        let f = rigid(wedge.clone()).frame_at([cx, cy], 0.0);
        assert_eq!(f.gap, 0.0);
        assert!(f.normal[0].abs() <= 1e-15 && (f.normal[1] + 1.0).abs() <= 1e-15);
    }
}

/// The same tie on a deformable surface (one rule, src/contact/closest.rs): a node on the
/// bisector inside a convex corner is paired with the corner node alone.
#[test]
fn convex_vertex_tie_on_a_deformable_surface() {
    let points = [[10.0, 15.0], [0.0, 10.0], [-10.0, 15.0]];
    let surface = DeformableSurface::new("s", vec![[0, 1], [1, 2]]);
    let f = surface.frame_at([0.0, 10.5], |n| points[n]);
    let cos = 2.0 / 5.0f64.sqrt();
    assert!((f.gap + 0.5 * cos).abs() <= 1e-14, "gap {}", f.gap);
    assert!(f.normal[0].abs() <= 1e-15 && (f.normal[1] + 1.0).abs() <= 1e-15);
    assert!(
        f.master.iter().all(|&(n, w)| n == 1 || w == 0.0),
        "{:?}",
        f.master
    );
}

/// A concave vertex is not affected: outside a valley, on its bisector, the faces are
/// tied with positive gaps and the normal is a face's (the nearer by round-off, or
/// the first), not the bisector; inside, the vertex is nearest.
#[test]
fn concave_vertex_tie_is_unchanged() {
    let valley = rigid(vec![[-10.0, 5.0], [0.0, 0.0], [10.0, 5.0]]);
    let f = valley.frame_at([0.0, 1.0], 0.0);
    let n = [0.5 / 1.25f64.sqrt(), 1.0 / 1.25f64.sqrt()];
    assert!(
        (f.normal[0].abs() - n[0]).abs() <= 1e-15 && (f.normal[1] - n[1]).abs() <= 1e-15,
        "normal {:?}",
        f.normal
    );
    let f = valley.frame_at([0.0, -1.0], 0.0);
    assert!((f.gap + 1.0).abs() <= 1e-15 && (f.normal[1] - 1.0).abs() <= 1e-15);
}

/// Points that take every branch of the search against the polyline through
/// `points` (the first repeated last when closed): at each vertex, within 1e-13 of it
/// (inside the on-vertex tolerance, SNAP = 1e-12 times the segments' length of 1 to
/// 10), just beyond that tolerance (1e-10), and along the bisector of each interior
/// vertex on both sides (inside a convex vertex: the tie of two faces).
fn near_vertices(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let closed = points[0] == points[points.len() - 1];
    let n = points.len() - usize::from(closed);
    let left = |a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        [-dy / len, dx / len]
    };
    let mut xs = Vec::new();
    for k in 0..n {
        let v = points[k];
        for d in [0.0, 1e-13, 1e-10] {
            xs.extend([[v[0] + d, v[1]], [v[0] - 0.6 * d, v[1] + 0.8 * d]]);
        }
        let (prev, next) = match (k, closed) {
            (0, false) => continue,
            (k, false) if k + 1 == n => continue,
            (0, true) => (points[n - 1], points[1]),
            (k, _) => (points[k - 1], points[k + 1]),
        };
        let [n1, n2] = [left(prev, v), left(v, next)];
        let (sx, sy) = (n1[0] + n2[0], n1[1] + n2[1]);
        let len = sx.hypot(sy);
        for s in [-0.3, -0.01, 0.01, 0.3] {
            xs.push([v[0] + s * sx / len, v[1] + s * sy / len]);
        }
    }
    xs
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// A rigid surface moving by d(t) pairs against its placement at t (its
    /// segments, normals and vertex pseudo-normals computed once, `closest::Placed`):
    /// its frames are bitwise those of the same polyline computed where read, a
    /// deformable surface with its nodes at the displaced points p + d(t), for open
    /// polylines and closed polygons, over times that repeat and change in any order.
    /// (The placements kept from time to time by a set's frames are checked against
    /// these in src/contact/mod.rs.)
    #[test]
    fn placed_rigid_surface_pairs_bitwise_as_computed_where_read(
        shapes in (graph(), polygon()),
        rate in (-3.0f64..3.0, -3.0f64..3.0),
        times in proptest::collection::vec(0usize..3, 1..8),
        xs in proptest::collection::vec((-12.0f64..12.0, -10.0f64..10.0), 8),
    ) {
        for points in [shapes.0, shapes.1] {
            let displacement = [rate.0, rate.1].map(|rate| Some(TimeFunction::Linear { value: 0.0, rate }));
            let surface = RigidSurface::new("s", points.clone(), displacement);
            let closed = points[0] == points[points.len() - 1];
            let n = points.len() - usize::from(closed);
            let segments = (0..points.len() - 1).map(|k| [k, (k + 1) % n]).collect();
            let reference = DeformableSurface::new("reference", segments);
            for &k in &times {
                let t = [0.0, 0.37, 1.1][k];
                let d = surface.offset(t);
                let placed: Vec<[f64; 2]> = points.iter().map(|p| [p[0] + d[0], p[1] + d[1]]).collect();
                let mut at = near_vertices(&placed);
                at.extend(xs.iter().map(|&(x, y)| [x, y]));
                for x in at {
                    let (f, g) = (surface.frame_at(x, t), reference.frame_at(x, |node| placed[node]));
                    let bits = |f: &Frame| {
                        [f.normal, f.tangent, f.motion_normal, [f.gap, 0.0]].map(|v| v.map(f64::to_bits))
                    };
                    prop_assert_eq!(bits(&f), bits(&g), "t {}, x {:?}: {:?} vs {:?}", t, x, f, g);
                }
            }
        }
    }
}
