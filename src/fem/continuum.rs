//! Linear isotropic plane elements: the bilinear quadrilateral Q4 (2x2 Gauss) and the
//! constant-strain triangle T3. Nodes counter-clockwise, local dof order
//! `[u1_x, u1_y, u2_x, u2_y, ...]`. Strain and stress in Voigt order `[xx, yy, xy]`
//! with engineering shear `gamma_xy = du_x/dy + du_y/dx`, so `sigma = D B u`, where
//! node `a` contributes the block `B_a = [[N_a,x, 0], [0, N_a,y], [N_a,y, N_a,x]]`.
//!
//! The element functions trust the material: call [`PlaneMaterial::validate`] first.

use crate::fem::element::{LocalMatrix, MassKind};
use nalgebra::{Matrix2, Matrix2x4, Matrix3, Matrix3x2, Matrix4x2, SMatrix, SVector};

/// Plane idealisation of the 3D body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlaneKind {
    /// `eps_zz = 0` (long prismatic body); `sigma_zz = nu (sigma_xx + sigma_yy)` is not
    /// returned by the stress functions.
    PlaneStrain,
    /// `sigma_zz = 0` (thin sheet).
    PlaneStress,
}

/// Linear isotropic material of a plane element, with its out-of-plane thickness
/// (use 1 for plane strain per unit depth).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneMaterial {
    pub youngs_modulus: f64,
    pub poisson: f64,
    pub density: f64,
    pub thickness: f64,
    pub kind: PlaneKind,
}

impl PlaneMaterial {
    /// Checks the ranges, returning the offending field and the reason: `E`, density
    /// and thickness positive and finite; `-1 < nu < 0.5` in plane strain (at 0.5 the
    /// material is incompressible and `D` infinite); `-1 < nu <= 0.5` in plane stress
    /// (the range of a stable isotropic solid; an incompressible sheet is well posed,
    /// its `D` stays finite).
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        for (field, value) in [
            ("youngs_modulus", self.youngs_modulus),
            ("density", self.density),
            ("thickness", self.thickness),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err((field, format!("{value}: must be positive and finite")));
            }
        }
        let nu = self.poisson;
        let ok = match self.kind {
            PlaneKind::PlaneStrain => nu > -1.0 && nu < 0.5,
            PlaneKind::PlaneStress => nu > -1.0 && nu <= 0.5,
        };
        if !ok {
            let range = match self.kind {
                PlaneKind::PlaneStrain => "-1 < nu < 0.5 in plane strain (0.5 is incompressible)",
                PlaneKind::PlaneStress => "-1 < nu <= 0.5 in plane stress",
            };
            return Err(("poisson", format!("{nu}: outside {range}")));
        }
        Ok(())
    }

    /// Elasticity matrix `D` (`sigma = D eps`, Voigt `[xx, yy, xy]`, engineering shear):
    /// - plane stress: `E/(1 - nu^2) [[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu)/2]]`;
    /// - plane strain: `E/((1 + nu)(1 - 2 nu)) [[1 - nu, nu, 0], [nu, 1 - nu, 0],
    ///   [0, 0, (1 - 2 nu)/2]]`.
    pub fn elasticity(&self) -> [[f64; 3]; 3] {
        let (e, nu) = (self.youngs_modulus, self.poisson);
        let (c, diag, off, shear) = match self.kind {
            PlaneKind::PlaneStress => (e / (1.0 - nu * nu), 1.0, nu, 0.5 * (1.0 - nu)),
            PlaneKind::PlaneStrain => (e / ((1.0 + nu) * (1.0 - 2.0 * nu)), 1.0 - nu, nu, 0.5 - nu),
        };
        [
            [c * diag, c * off, 0.0],
            [c * off, c * diag, 0.0],
            [0.0, 0.0, c * shear],
        ]
    }

    /// [`Self::elasticity`] as a matrix.
    fn d(&self) -> Matrix3<f64> {
        let d = self.elasticity();
        Matrix3::from_fn(|i, j| d[i][j])
    }
}

/// A plane element whose geometry cannot be used.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ElementError {
    /// The Jacobian determinant (`2 A` for T3, the smallest corner value for Q4) is
    /// not positive.
    #[error(
        "non-positive Jacobian determinant {det}: the element is clockwise, degenerate, \
         non-convex or self-intersecting"
    )]
    NonPositiveJacobian { det: f64 },
}

/// Signed area of the polygon `xy` (shoelace), positive when counter-clockwise:
/// `A = 1/2 sum_i (x_i y_{i+1} - x_{i+1} y_i)`.
pub fn signed_area(xy: &[[f64; 2]]) -> f64 {
    let n = xy.len();
    0.5 * (0..n)
        .map(|i| {
            let (p, q) = (xy[i], xy[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
}

/// The strain-displacement matrix `B = [B_1 .. B_n]` (3 x D, D = 2n) of the nodal
/// gradients `grad[a] = [N_a,x, N_a,y]`: `eps = B u`.
fn strain_matrix<const D: usize>(grad: &[[f64; 2]]) -> SMatrix<f64, 3, D> {
    let mut b = SMatrix::<f64, 3, D>::zeros();
    for (a, &[gx, gy]) in grad.iter().enumerate() {
        let block = Matrix3x2::new(
            gx, 0.0, //
            0.0, gy, //
            gy, gx,
        );
        b.fixed_view_mut::<3, 2>(0, 2 * a).copy_from(&block);
    }
    b
}

/// `sigma = D B u` for nodal gradients `grad` and nodal displacements `u`.
fn stress<const D: usize>(d: &Matrix3<f64>, grad: &[[f64; 2]], u: &[f64; D]) -> [f64; 3] {
    (d * strain_matrix::<D>(grad) * SVector::from(*u)).into()
}

/// Adds the scalar nodal mass `v` at `(a, b)` in both directions.
fn add_nodal(m: &mut LocalMatrix, a: usize, b: usize, v: f64) {
    for i in 0..2 {
        m.values[(2 * a + i) * m.n + 2 * b + i] += v;
    }
}

/// Natural coordinates `(xi_a, eta_a)` of the Q4 nodes.
const Q4_NODES: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// The 2x2 Gauss points `(+-1/sqrt 3, +-1/sqrt 3)`, weights 1.
fn q4_gauss() -> [[f64; 2]; 4] {
    let g = 1.0 / 3f64.sqrt();
    Q4_NODES.map(|[s, t]| [s * g, t * g])
}

/// Q4 at `(xi, eta)`: shape functions `N_a = (1 + xi xi_a)(1 + eta eta_a)/4`, the
/// Jacobian determinant `det J` of `x(xi, eta)`, and the gradients `N_a,x`, `N_a,y`.
fn q4_point(xy: &[[f64; 2]; 4], xi: f64, eta: f64) -> ([f64; 4], f64, [[f64; 2]; 4]) {
    let n = Q4_NODES.map(|[s, t]| 0.25 * (1.0 + xi * s) * (1.0 + eta * t));
    // rows N_,xi and N_,eta
    let dn = Matrix2x4::from_fn(|r, a| {
        let [s, t] = Q4_NODES[a];
        match r {
            0 => 0.25 * s * (1.0 + eta * t),
            _ => 0.25 * t * (1.0 + xi * s),
        }
    });
    // J = [[x_xi, y_xi], [x_eta, y_eta]] = dN X
    let x = Matrix4x2::from_fn(|a, c| xy[a][c]);
    let j = dn * x;
    let det = j.determinant();
    // [N_,x; N_,y] = J^-1 [N_,xi; N_,eta]
    let adj = Matrix2::new(
        j[(1, 1)],
        -j[(0, 1)], //
        -j[(1, 0)],
        j[(0, 0)],
    );
    let g = adj * dn / det;
    (n, det, [0, 1, 2, 3].map(|a| [g[(0, a)], g[(1, a)]]))
}

/// The smallest value of det J over a T3 (`xy` 3 nodes: 2 A) or a Q4 (4 nodes): for
/// a Q4 det J is linear in `xi` and `eta`, so its corner values
/// `cross(x_{a+1} - x_a, x_{a-1} - x_a) / 4` decide; NaN if any is NaN. Nodes
/// counter-clockwise.
pub fn min_jacobian(xy: &[[f64; 2]]) -> f64 {
    let n = xy.len();
    let scale = if n == 3 { 1.0 } else { 0.25 };
    (0..n)
        .map(|a| {
            let (p, next, prev) = (xy[a], xy[(a + 1) % n], xy[(a + n - 1) % n]);
            let (u, v) = (
                [next[0] - p[0], next[1] - p[1]],
                [prev[0] - p[0], prev[1] - p[1]],
            );
            scale * (u[0] * v[1] - u[1] * v[0])
        })
        // the smallest, or NaN if any is NaN
        .fold(
            f64::INFINITY,
            |min, d| if d < min || d.is_nan() { d } else { min },
        )
}

/// Checks that `det J > 0` over the whole Q4 ([`min_jacobian`]).
fn q4_check(xy: &[[f64; 2]; 4]) -> Result<(), ElementError> {
    let det = min_jacobian(xy);
    if det > 0.0 {
        Ok(())
    } else {
        Err(ElementError::NonPositiveJacobian { det })
    }
}

/// Q4 stiffness `K = t sum_g B^T D B det J` over the 2x2 Gauss points (8 x 8).
pub fn quad4_stiffness(
    mat: &PlaneMaterial,
    xy: &[[f64; 2]; 4],
) -> Result<LocalMatrix, ElementError> {
    q4_check(xy)?;
    let d = mat.d();
    let k: SMatrix<f64, 8, 8> = q4_gauss()
        .into_iter()
        .map(|[xi, eta]| {
            let (_, det, grad) = q4_point(xy, xi, eta);
            let b = strain_matrix::<8>(&grad);
            b.transpose() * d * b * (mat.thickness * det)
        })
        .sum();
    Ok(k.into())
}

/// Q4 mass (8 x 8), the same in x and y, with nodal entries
/// - [`MassKind::Consistent`]: `m_ab = rho t sum_g N_a N_b det J` (2x2 Gauss, exact
///   for the bilinear map);
/// - [`MassKind::Lumped`]: the row sums `m_aa = rho t sum_g N_a det J`, positive.
pub fn quad4_mass(
    mat: &PlaneMaterial,
    xy: &[[f64; 2]; 4],
    kind: MassKind,
) -> Result<LocalMatrix, ElementError> {
    q4_check(xy)?;
    let mut m = LocalMatrix::zeros(8);
    for [xi, eta] in q4_gauss() {
        let (n, det, _) = q4_point(xy, xi, eta);
        let w = mat.density * mat.thickness * det;
        for a in 0..4 {
            match kind {
                MassKind::Lumped => add_nodal(&mut m, a, a, w * n[a]),
                MassKind::Consistent => {
                    for b in 0..4 {
                        add_nodal(&mut m, a, b, w * n[a] * n[b]);
                    }
                }
            }
        }
    }
    Ok(m)
}

/// Q4 stress `[sigma_xx, sigma_yy, sigma_xy] = D B u` at the centre `xi = eta = 0`
/// (plane strain: `sigma_zz` not returned).
pub fn quad4_stress(
    mat: &PlaneMaterial,
    xy: &[[f64; 2]; 4],
    u: &[f64; 8],
) -> Result<[f64; 3], ElementError> {
    q4_check(xy)?;
    let (_, _, grad) = q4_point(xy, 0.0, 0.0);
    Ok(stress(&mat.d(), &grad, u))
}

/// T3 area `A` and constant gradients `N_a,x = (y_b - y_c)/(2A)`,
/// `N_a,y = (x_c - x_b)/(2A)`, `(a, b, c)` cyclic.
fn t3_geometry(xy: &[[f64; 2]; 3]) -> Result<(f64, [[f64; 2]; 3]), ElementError> {
    let area = signed_area(xy);
    if area.is_nan() || area <= 0.0 {
        return Err(ElementError::NonPositiveJacobian { det: 2.0 * area });
    }
    let grad = [0, 1, 2].map(|a| {
        let (b, c) = (xy[(a + 1) % 3], xy[(a + 2) % 3]);
        [(b[1] - c[1]) / (2.0 * area), (c[0] - b[0]) / (2.0 * area)]
    });
    Ok((area, grad))
}

/// T3 stiffness `K = t A B^T D B` (6 x 6).
pub fn tri3_stiffness(
    mat: &PlaneMaterial,
    xy: &[[f64; 2]; 3],
) -> Result<LocalMatrix, ElementError> {
    let (area, grad) = t3_geometry(xy)?;
    let b = strain_matrix::<6>(&grad);
    let k = b.transpose() * mat.d() * b * (mat.thickness * area);
    Ok(k.into())
}

/// T3 mass (6 x 6), the same in x and y: consistent `rho t A/12 [[2, 1, 1], [1, 2, 1],
/// [1, 1, 2]]` on the nodes, lumped `rho t A/3` at each node.
pub fn tri3_mass(
    mat: &PlaneMaterial,
    xy: &[[f64; 2]; 3],
    kind: MassKind,
) -> Result<LocalMatrix, ElementError> {
    let (area, _) = t3_geometry(xy)?;
    let m0 = mat.density * mat.thickness * area;
    let mut m = LocalMatrix::zeros(6);
    for a in 0..3 {
        for b in 0..3 {
            let v = match (kind, a == b) {
                (MassKind::Lumped, true) => m0 / 3.0,
                (MassKind::Lumped, false) => 0.0,
                (MassKind::Consistent, true) => m0 / 6.0,
                (MassKind::Consistent, false) => m0 / 12.0,
            };
            add_nodal(&mut m, a, b, v);
        }
    }
    Ok(m)
}

/// T3 stress `[sigma_xx, sigma_yy, sigma_xy] = D B u`, constant over the element
/// (plane strain: `sigma_zz` not returned).
pub fn tri3_stress(
    mat: &PlaneMaterial,
    xy: &[[f64; 2]; 3],
    u: &[f64; 6],
) -> Result<[f64; 3], ElementError> {
    let (_, grad) = t3_geometry(xy)?;
    Ok(stress(&mat.d(), &grad, u))
}
