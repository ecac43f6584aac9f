//! Contact points of rigid bodies (docs/method.md sections 1 and 5.13): body 2 of a
//! contact may be a rigid body's vertex or its disc's rim instead of a node. The
//! point sits at x = x_c + u + R(phi) r0 on the body's reference node (x_c its
//! reference position, u its translation, phi its rotation dof, r0 the offset at
//! t = 0), so a change (du, dphi) of the body's dofs moves it by
//! du + dphi e_z x r' with the lever arm r' = R(phi) r0 in the current
//! configuration. The row of B along a direction d is then
//! d . du + (d . e_z x r') dphi = d . [1, 0, -r'_y; 0, 1, r'_x] (du, dphi): the
//! node's row plus one rotation coefficient. A disc touches with its rim point
//! x_c - R n, the lever arm -R n: no rotation in the normal row, R in the tangent
//! row (tau = (n_y, -n_x)). Frames and arms are re-evaluated in the current
//! configuration every step, as the pairing is, so large rotations are exact up to
//! the step's linearisation.

use crate::contact::closest::Polyline;
use crate::contact::Frame;
use crate::fem::rigid::rotate;

/// Which point of body 2 a contact holds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ContactPoint {
    /// The contact node itself (a deformable body's node or a point mass).
    #[default]
    Node,
    /// A rigid body's vertex at the offset r0 from its reference node at t = 0 (the
    /// body's initial angle included).
    Vertex([f64; 2]),
    /// The rim of a disc of this radius about the reference node.
    Disc { radius: f64 },
}

impl ContactPoint {
    /// Whether the point moves with a rotation dof (a rigid body's point).
    pub(crate) fn is_rigid(self) -> bool {
        self != Self::Node
    }

    /// The point to pair with the counterpart: for a vertex x_c + u + R(phi) r0, else
    /// the node's (the disc's centre) current position `centre`.
    pub fn pairing_position(self, centre: [f64; 2], phi: f64) -> [f64; 2] {
        match self {
            Self::Vertex(r0) => {
                let r = rotate(r0, phi);
                [centre[0] + r[0], centre[1] + r[1]]
            }
            Self::Node | Self::Disc { .. } => centre,
        }
    }

    /// `frame`, paired from [`Self::pairing_position`], completed with the lever arm
    /// r' (zero for a node): R(phi) r0 for a vertex; for a disc -R n, and the gap of
    /// its centre less R.
    pub fn complete(self, mut frame: Frame, phi: f64) -> Frame {
        match self {
            Self::Node => {}
            Self::Vertex(r0) => frame.arm = rotate(r0, phi),
            Self::Disc { radius } => {
                frame.gap -= radius;
                frame.arm = [-radius * frame.normal[0], -radius * frame.normal[1]];
            }
        }
        frame
    }
}

/// Body 1 of a body-to-body contact: a rigid body's outline about its reference
/// node (docs/method.md section 5.13, body-to-body contact).
#[derive(Debug, Clone, PartialEq)]
pub enum BodyOutline {
    /// A convex polygon's vertices, counter-clockwise, as offsets from the node at
    /// t = 0 (the body's initial angle included).
    Polygon(Vec<[f64; 2]>),
    /// A disc of this radius about the node.
    Disc { radius: f64 },
}

impl BodyOutline {
    /// The frame of the point `x2` of body 2 against this outline, its body's node
    /// `node` at `centre` turned by `phi` (the current configuration): the closest
    /// feature of the polygon (its edges clockwise, so that the outward normal is
    /// the left one, as for a rigid surface; [`crate::contact::closest`]) or the
    /// disc's rim along the line of centres; `master` = the node with weight 1 and
    /// the master arm from `centre` to the point x2 - gap n of the outline.
    pub fn frame_at(&self, node: usize, centre: [f64; 2], phi: f64, x2: [f64; 2]) -> Frame {
        let (normal, gap) = match self {
            Self::Polygon(r0) => {
                let n = r0.len();
                // clockwise: vertex k of the walk is vertex n - 1 - k of the outline
                let vertex = |k: usize| {
                    let r = rotate(r0[n - 1 - k % n], phi);
                    [centre[0] + r[0], centre[1] + r[1]]
                };
                let polyline = Polyline {
                    len: n,
                    segment: |i: usize| [vertex(i), vertex(i + 1)],
                    neighbour: |i: usize, end: usize| {
                        Some(if end == 0 {
                            (i + n - 1) % n
                        } else {
                            (i + 1) % n
                        })
                    },
                };
                let near = polyline.closest(x2).expect("a polygon has edges");
                (near.normal, near.gap)
            }
            Self::Disc { radius } => {
                let d = [x2[0] - centre[0], x2[1] - centre[1]];
                let len = d[0].hypot(d[1]);
                ([d[0] / len, d[1] / len], len - radius)
            }
        };
        let on_outline = [x2[0] - gap * normal[0], x2[1] - gap * normal[1]];
        Frame {
            normal,
            tangent: [normal[1], -normal[0]],
            gap,
            motion_normal: normal,
            master: vec![(node, 1.0)],
            arm: [0.0; 2],
            master_arm: Some([on_outline[0] - centre[0], on_outline[1] - centre[1]]),
        }
    }
}

/// The rotation coefficient d . (e_z x r') = -d_x r'_y + d_y r'_x of a point at the
/// lever arm `arm` along the direction `d`.
pub(crate) fn rotation_coefficient(d: [f64; 2], arm: [f64; 2]) -> f64 {
    -d[0] * arm[1] + d[1] * arm[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disc_rolls_with_its_radius_in_the_tangent_row() {
        let frame = Frame {
            normal: [0.0, 1.0],
            tangent: [1.0, 0.0],
            gap: 0.5,
            motion_normal: [0.0, 1.0],
            master: Vec::new(),
            arm: [0.0; 2],
            master_arm: None,
        };
        let f = ContactPoint::Disc { radius: 0.2 }.complete(frame, 0.3);
        assert!((f.gap - 0.3).abs() < 1e-15);
        assert_eq!(rotation_coefficient(f.normal, f.arm), 0.0);
        // Rolling without slip: the rim point's tangential velocity v + omega R ... with
        // tau = (n_y, -n_x) = (1, 0): a counter-clockwise omega moves the bottom point
        // in +x, by R per radian.
        assert!((rotation_coefficient(f.tangent, f.arm) - 0.2).abs() < 1e-15);
    }

    /// A point 0.5 above a unit square's top edge (the square turned by 90 deg: the
    /// same outline), and 0.5 right of a disc of radius 1: the outward normal, the
    /// gap and the arm to the point of the outline.
    #[test]
    fn outlines_pair_the_nearest_feature() {
        let square = BodyOutline::Polygon(vec![[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]);
        let f = square.frame_at(3, [1.0, 1.0], std::f64::consts::FRAC_PI_2, [1.2, 2.0]);
        assert!(f.normal[0].abs() < 1e-14 && (f.normal[1] - 1.0).abs() < 1e-14);
        assert!((f.gap - 0.5).abs() < 1e-14);
        let arm = f.master_arm.unwrap();
        assert!((arm[0] - 0.2).abs() < 1e-14 && (arm[1] - 0.5).abs() < 1e-14);
        assert_eq!(f.master, vec![(3, 1.0)]);
        let disc = BodyOutline::Disc { radius: 1.0 };
        let f = disc.frame_at(0, [0.0, 0.0], 0.7, [1.5, 0.0]);
        assert!((f.gap - 0.5).abs() < 1e-15 && f.normal == [1.0, 0.0]);
        assert_eq!(f.master_arm, Some([1.0, 0.0]));
    }

    #[test]
    fn vertex_arm_turns_with_the_body() {
        let p = ContactPoint::Vertex([1.0, 0.0]);
        let x = p.pairing_position([2.0, 3.0], std::f64::consts::FRAC_PI_2);
        assert!((x[0] - 2.0).abs() < 1e-15 && (x[1] - 4.0).abs() < 1e-15);
        // Moving the arm (0, 1) by dphi: -dphi in x.
        assert_eq!(rotation_coefficient([1.0, 0.0], [0.0, 1.0]), -1.0);
    }
}
