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
        };
        let f = ContactPoint::Disc { radius: 0.2 }.complete(frame, 0.3);
        assert!((f.gap - 0.3).abs() < 1e-15);
        assert_eq!(rotation_coefficient(f.normal, f.arm), 0.0);
        // Rolling without slip: the rim point's tangential velocity v + omega R ... with
        // tau = (n_y, -n_x) = (1, 0): a counter-clockwise omega moves the bottom point
        // in +x, by R per radian.
        assert!((rotation_coefficient(f.tangent, f.arm) - 0.2).abs() < 1e-15);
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
