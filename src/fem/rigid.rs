//! Rigid bodies in the plane (docs/method.md section 5.13): one reference node at the
//! body's centroid with three dofs, the translation (x, y) and the rotation theta,
//! the exact mass block diag(m, m, I) and no stiffness. The equations of motion of
//! a plane rigid body are linear in (x, y, theta), so Newmark and Moreau-Jean step
//! it like any other dof; only the contact geometry (the contact points at
//! x_c + u + R(theta) r) is nonlinear, and it is re-evaluated every step
//! ([`crate::contact::rigid`]).

use std::f64::consts::PI;

/// A rigid body's outline in body coordinates, about its centroid.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A convex polygon, counter-clockwise, its centroid at the origin. Its contact
    /// points are its vertices.
    Polygon(Vec<[f64; 2]>),
    /// A disc of this radius about the origin. It touches with the point of its rim
    /// nearest to the counterpart.
    Disc { radius: f64 },
}

/// Why an outline cannot be a rigid body's.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeError {
    /// Fewer than three vertices, a repeated vertex, three collinear vertices or no
    /// area: vertex `at` (or the whole polygon for `None`).
    Degenerate(Option<usize>),
    /// The polygon turns the other way at vertex `at`.
    NonConvex(usize),
}

/// Area and centroid of the polygon `v` (either orientation; the area is signed,
/// positive counter-clockwise).
pub(crate) fn polygon_area_centroid(v: &[[f64; 2]]) -> (f64, [f64; 2]) {
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for (p, q) in edges(v) {
        let cross = p[0] * q[1] - q[0] * p[1];
        a += cross;
        cx += (p[0] + q[0]) * cross;
        cy += (p[1] + q[1]) * cross;
    }
    (a / 2.0, [cx / (3.0 * a), cy / (3.0 * a)])
}

/// The polar second moment of area of the counter-clockwise polygon `v` about the
/// origin: J = (1/12) sum (x_i y_i+1 - x_i+1 y_i)
/// (x_i^2 + x_i x_i+1 + x_i+1^2 + y_i^2 + y_i y_i+1 + y_i+1^2).
pub(crate) fn polygon_polar_moment(v: &[[f64; 2]]) -> f64 {
    edges(v)
        .map(|(p, q)| {
            let cross = p[0] * q[1] - q[0] * p[1];
            cross
                * (p[0] * p[0]
                    + p[0] * q[0]
                    + q[0] * q[0]
                    + p[1] * p[1]
                    + p[1] * q[1]
                    + q[1] * q[1])
        })
        .sum::<f64>()
        / 12.0
}

fn edges(v: &[[f64; 2]]) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    (0..v.len()).map(move |i| (v[i], v[(i + 1) % v.len()]))
}

impl Shape {
    /// A width x height box about its centre.
    pub fn rectangle(width: f64, height: f64) -> Self {
        let (w, h) = (width / 2.0, height / 2.0);
        Self::Polygon(vec![[-w, -h], [w, -h], [w, h], [-w, h]])
    }

    /// The convex polygon of `vertices` (either orientation, in any frame), moved so
    /// that its centroid is the origin and ordered counter-clockwise from the first
    /// vertex given; also returns the
    /// centroid in the given frame. Rejects fewer than three vertices, repeated or
    /// collinear ones, and a polygon that is not convex.
    pub fn polygon(vertices: &[[f64; 2]]) -> Result<(Self, [f64; 2]), ShapeError> {
        let n = vertices.len();
        if n < 3 {
            return Err(ShapeError::Degenerate(None));
        }
        let (area, centroid) = polygon_area_centroid(vertices);
        let scale = vertices
            .iter()
            .map(|p| p[0].abs().max(p[1].abs()))
            .fold(0.0, f64::max);
        // NaN areas (non-finite vertices) are degenerate too
        if area.is_nan() || area.abs() <= 1e-12 * scale * scale {
            return Err(ShapeError::Degenerate(None));
        }
        let sign = area.signum();
        for i in 0..n {
            let (a, b, c) = (
                vertices[(i + n - 1) % n],
                vertices[i],
                vertices[(i + 1) % n],
            );
            let turn = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
            if turn.abs() <= 1e-12 * scale * scale {
                return Err(ShapeError::Degenerate(Some(i)));
            }
            if turn * sign < 0.0 {
                return Err(ShapeError::NonConvex(i));
            }
        }
        let mut local: Vec<[f64; 2]> = vertices
            .iter()
            .map(|p| [p[0] - centroid[0], p[1] - centroid[1]])
            .collect();
        if sign < 0.0 {
            // counter-clockwise, the first vertex first
            local.reverse();
            local.rotate_right(1);
        }
        Ok((Self::Polygon(local), centroid))
    }

    /// The area.
    pub fn area(&self) -> f64 {
        match self {
            Self::Polygon(v) => polygon_area_centroid(v).0,
            Self::Disc { radius } => PI * radius * radius,
        }
    }

    /// The rotational inertia about the centroid of a uniform body of mass `mass`:
    /// m J / A (a disc: m R^2 / 2).
    pub fn inertia(&self, mass: f64) -> f64 {
        match self {
            Self::Polygon(v) => mass * polygon_polar_moment(v) / self.area(),
            Self::Disc { radius } => mass * radius * radius / 2.0,
        }
    }

    /// The outline in the configuration (centroid `centre`, angle `angle`): the
    /// polygon's vertices, or `segments` points round the disc's rim.
    pub fn outline(&self, centre: [f64; 2], angle: f64, segments: usize) -> Vec<[f64; 2]> {
        let place = |r: [f64; 2]| {
            let q = rotate(r, angle);
            [centre[0] + q[0], centre[1] + q[1]]
        };
        match self {
            Self::Polygon(v) => v.iter().map(|&r| place(r)).collect(),
            Self::Disc { radius } => (0..segments)
                .map(|k| {
                    let a = 2.0 * PI * k as f64 / segments as f64;
                    place([radius * a.cos(), radius * a.sin()])
                })
                .collect(),
        }
    }
}

/// R(theta) r.
pub(crate) fn rotate(r: [f64; 2], theta: f64) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    [c * r[0] - s * r[1], s * r[0] + c * r[1]]
}

/// A rigid body of the model: its reference node (at the centroid, three dof
/// slots), shape, mass, inertia about the centroid, and its angle at t = 0 (the
/// rotation dof is the angle's change from it).
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    pub name: String,
    pub node: usize,
    pub shape: Shape,
    pub mass: f64,
    pub inertia: f64,
    pub angle: f64,
    /// Initial angular velocity (the rotation dof's v0).
    pub(crate) angular_velocity: f64,
}

impl RigidBody {
    /// The body's mass block diag(m, m, I) on its three dof slots (docs/method.md
    /// section 5.13).
    pub(crate) fn mass_block(&self) -> [f64; 3] {
        [self.mass, self.mass, self.inertia]
    }

    /// History columns of the body: centroid position, angle, their velocities.
    pub fn columns(&self) -> [String; 6] {
        ["x", "y", "angle", "vx", "vy", "omega"].map(|c| format!("{}.{c}", self.name))
    }

    /// The values of [`Self::columns`] from the reference node's position `x0` and
    /// its displacements `u` and velocities `v` on the three slots.
    pub fn values(&self, x0: [f64; 2], u: [f64; 3], v: [f64; 3]) -> [f64; 6] {
        [
            x0[0] + u[0],
            x0[1] + u[1],
            self.angle + u[2],
            v[0],
            v[1],
            v[2],
        ]
    }
}

/// Points round the rim of a disc in outputs.
pub(crate) const DISC_SEGMENTS: usize = 32;

/// The outline of `body` for the VTK output: per point its position at t = 0, its
/// displacement and its velocity v + omega e_z x r' in the state (`u`, `v`) of
/// `model`.
pub(crate) fn outline_motion(
    body: &RigidBody,
    model: &crate::fem::model::Model,
    u: &[f64],
    v: &[f64],
) -> Vec<([f64; 2], [f64; 2], [f64; 2])> {
    let slot = |x: &[f64], c: usize| model.dofs.dof(body.node, c).map_or(0.0, |d| x[d]);
    let x0 = model.nodes[body.node].position;
    let (ux, uy, phi) = (slot(u, 0), slot(u, 1), slot(u, 2));
    let (vx, vy, omega) = (slot(v, 0), slot(v, 1), slot(v, 2));
    let start = body.shape.outline(x0, body.angle, DISC_SEGMENTS);
    let now = body
        .shape
        .outline([x0[0] + ux, x0[1] + uy], body.angle + phi, DISC_SEGMENTS);
    start
        .into_iter()
        .zip(now)
        .map(|(p0, p)| {
            let arm = [p[0] - x0[0] - ux, p[1] - x0[1] - uy];
            (
                p0,
                [p[0] - p0[0], p[1] - p0[1]],
                [vx - omega * arm[1], vy + omega * arm[0]],
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_has_the_textbook_inertia() {
        let s = Shape::rectangle(2.0, 0.5);
        assert!((s.area() - 1.0).abs() < 1e-15);
        // m (w^2 + h^2) / 12
        assert!((s.inertia(3.0) - 3.0 * (4.0 + 0.25) / 12.0).abs() < 1e-14);
    }

    #[test]
    fn triangle_centroid_and_inertia() {
        // Right triangle with legs 3 and 3, clockwise: reoriented.
        let (s, c) = Shape::polygon(&[[0.0, 0.0], [0.0, 3.0], [3.0, 0.0]]).unwrap();
        assert!((c[0] - 1.0).abs() < 1e-15 && (c[1] - 1.0).abs() < 1e-15);
        assert!((s.area() - 4.5).abs() < 1e-14);
        // Right isosceles triangle, legs a: I_c = m a^2 / 9.
        assert!((s.inertia(2.0) - 2.0 * 9.0 / 9.0).abs() < 1e-13);
    }

    #[test]
    fn bad_polygons_are_named() {
        let collinear = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]];
        assert_eq!(
            Shape::polygon(&collinear).unwrap_err(),
            ShapeError::Degenerate(Some(1))
        );
        let dart = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [1.0, 2.0]];
        assert_eq!(Shape::polygon(&dart).unwrap_err(), ShapeError::NonConvex(2));
        assert_eq!(
            Shape::polygon(&[[0.0, 0.0], [1.0, 0.0]]).unwrap_err(),
            ShapeError::Degenerate(None)
        );
    }
}
