//! Plane beam (Euler-Bernoulli) element, a scene's `[[frames]]`: two nodes, three dofs per node in global
//! axes, local dof order `[u1_x, u1_y, theta1, u2_x, u2_y, theta2]` (theta
//! counter-clockwise). Matrices are built in the element axes (axial, transverse,
//! rotation) and rotated to global axes as `T^T k T`, with `T` block-diagonal of
//! `[[c, s, 0], [-s, c, 0], [0, 0, 1]]`, where `(c, s)` is the unit vector from
//! node 1 to node 2.

use crate::fem::element::{LocalMatrix, MassKind};
use nalgebra::{Matrix3, Matrix6, Vector6};

/// Cross-section and material of a beam element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSection {
    pub youngs_modulus: f64,
    pub area: f64,
    /// Second moment of area about the bending axis.
    pub inertia: f64,
    pub density: f64,
}

/// Length and direction cosines `(L, c, s)` of the element from `p1` to `p2`.
fn axis(p1: [f64; 2], p2: [f64; 2]) -> (f64, f64, f64) {
    let (dx, dy) = (p2[0] - p1[0], p2[1] - p1[1]);
    let length = dx.hypot(dy);
    assert!(length > 0.0, "frame element of zero length");
    (length, dx / length, dy / length)
}

/// The rotation `T` from global to element axes, block-diagonal of
/// `[[c, s, 0], [-s, c, 0], [0, 0, 1]]` per node.
fn rotation(c: f64, s: f64) -> Matrix6<f64> {
    let r = Matrix3::new(
        c, s, 0.0, //
        -s, c, 0.0, //
        0.0, 0.0, 1.0,
    );
    let mut t = Matrix6::zeros();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    t.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    t
}

/// `T^T k T` for a matrix `k` in element axes.
fn to_global(k: &Matrix6<f64>, c: f64, s: f64) -> LocalMatrix {
    let t = rotation(c, s);
    (t.transpose() * k * t).into()
}

/// Stiffness `T^T k T`, with `k` in element axes `[u1, v1, theta1, u2, v2, theta2]`:
/// axial `EA/L [[1, -1], [-1, 1]]` on `(u1, u2)` and Euler-Bernoulli bending on
/// `(v1, theta1, v2, theta2)`:
/// `EI/L^3 [[12, 6L, -12, 6L], [6L, 4L^2, -6L, 2L^2], [-12, -6L, 12, -6L], [6L, 2L^2, -6L, 4L^2]]`.
pub fn beam_stiffness(section: &BeamSection, p1: [f64; 2], p2: [f64; 2]) -> LocalMatrix {
    let (l, c, s) = axis(p1, p2);
    let a = section.youngs_modulus * section.area / l;
    let ei = section.youngs_modulus * section.inertia;
    let (b1, b2, b3, b4) = (
        12.0 * ei / l.powi(3),
        6.0 * ei / l.powi(2),
        4.0 * ei / l,
        2.0 * ei / l,
    );
    #[rustfmt::skip]
    let k = Matrix6::new(
        a,   0.0, 0.0, -a,  0.0, 0.0,
        0.0, b1,  b2,  0.0, -b1, b2,
        0.0, b2,  b3,  0.0, -b2, b4,
        -a,  0.0, 0.0, a,   0.0, 0.0,
        0.0, -b1, -b2, 0.0, b1,  -b2,
        0.0, b2,  b4,  0.0, -b2, b3,
    );
    to_global(&k, c, s)
}

/// Mass matrix in global axes, with `m = rho A L`.
///
/// - [`MassKind::Consistent`]: `T^T m_e T` with axial `m/6 [[2, 1], [1, 2]]` on
///   `(u1, u2)` and Hermite bending on `(v1, theta1, v2, theta2)`:
///   `m/420 [[156, 22L, 54, -13L], [22L, 4L^2, 13L, -3L^2], [54, 13L, 156, -22L],
///   [-13L, -3L^2, -22L, 4L^2]]`.
/// - [`MassKind::Lumped`]: HRZ lumping (Hinton, Rock, Zienkiewicz 1976, Earthquake
///   Engng Struct. Dyn. 4, 245-249), the consistent diagonal scaled to keep the mass
///   `m` per direction: `diag(m/2, m/2, m L^2/78, m/2, m/2, m L^2/78)`. The
///   translational part is isotropic, so the rotation leaves it unchanged.
pub fn beam_mass(section: &BeamSection, p1: [f64; 2], p2: [f64; 2], kind: MassKind) -> LocalMatrix {
    let (l, c, s) = axis(p1, p2);
    let m = section.density * section.area * l;
    match kind {
        MassKind::Lumped => {
            let (half, rot) = (m / 2.0, m * l * l / 78.0);
            Matrix6::from_diagonal(&Vector6::new(half, half, rot, half, half, rot)).into()
        }
        MassKind::Consistent => {
            let (a1, a2) = (m / 3.0, m / 6.0);
            let q = m / 420.0;
            let (t1, t2, t3) = (156.0 * q, 54.0 * q, 22.0 * l * q);
            let (t4, r1, r2) = (13.0 * l * q, 4.0 * l * l * q, 3.0 * l * l * q);
            #[rustfmt::skip]
            let me = Matrix6::new(
                a1,  0.0, 0.0, a2,  0.0, 0.0,
                0.0, t1,  t3,  0.0, t2,  -t4,
                0.0, t3,  r1,  0.0, t4,  -r2,
                a2,  0.0, 0.0, a1,  0.0, 0.0,
                0.0, t2,  t4,  0.0, t1,  -t3,
                0.0, -t4, -r2, 0.0, -t3, r1,
            );
            to_global(&me, c, s)
        }
    }
}
