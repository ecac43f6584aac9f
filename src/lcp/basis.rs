//! The LCP solution of a given complementary basis (docs/method.md section 4): the
//! warm start of the contact LCP from the previous step's basis, and block principal
//! pivoting from it when the contact set or the stick/slip pattern changed.

use super::{complementarity_residual, LcpSolution, LcpStatus};
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{Mat, MatRef};

/// The LU factor of M_JJ for one basis J, kept for the next right-hand side on the
/// same M and basis (a step whose contact set and stick/slip pattern did not change:
/// O(|J|^2) work instead of O(|J|^3)).
#[derive(Clone)]
pub struct BasisFactor {
    basic: Vec<bool>,
    lu: PartialPivLu<f64>,
}

/// Solves w = M z + q on the complementary basis with z_J basic for J = {j :
/// `basic[j]`} and w basic elsewhere: M_JJ z_J = -q_J, z = 0 off J, w = M z + q off
/// J and w_J = 0. Returns the solution (0 pivots) if z >= 0 and w >= 0 exactly and
/// both its [`complementarity_residual`] and the error of M_JJ z_J = -q_J relative
/// to max(1, |q|_inf) are at most [`super::Lemke::ACCEPT_RESIDUAL`], else `None`
/// (the basis is not that of a solution for this q). The second test rejects
/// numerically singular M_JJ (as when lambda_1 and lambda_2 of one contact are
/// both basic, whose columns are opposite): their huge z would pass the first,
/// whose scale grows with |z|.
///
/// # Panics
/// If M is not n x n with n = `q.len()` = `basic.len()`.
pub fn solve_on_basis(m: MatRef<'_, f64>, q: &[f64], basic: &[bool]) -> Option<LcpSolution> {
    let (z, w) = basic_point(m, q, basic, &mut None);
    accept(m, q, basic, z, w)
}

/// Block principal pivoting from the basis `basic` (Judice and Pires 1994): solves on
/// the basis ([`solve_on_basis`]); while some basic z_j < 0 or nonbasic w_i < 0,
/// exchanges all of them at once (z_j leaves, z_i enters) and solves again, on at
/// most `bases` bases in all. Returns the first accepted solution, or `None` (no
/// basis tried was that of a solution, or one with the right signs was rejected as
/// numerically singular). The exchanges can cycle on matrices that are not P, so
/// the caller falls back to Lemke on `None`. `factor` holds the LU of the last basis
/// factored on this M (reused when a basis tried is that one; replaced otherwise).
///
/// # Panics
/// If M is not n x n with n = `q.len()` = `basic.len()`.
pub fn solve_by_exchanges(
    m: MatRef<'_, f64>,
    q: &[f64],
    basic: &[bool],
    bases: usize,
    factor: &mut Option<BasisFactor>,
) -> Option<LcpSolution> {
    let mut basic = basic.to_vec();
    for _ in 0..bases {
        let (z, w) = basic_point(m, q, &basic, factor);
        // every variable of wrong sign is exchanged at once (z and w are this basis's)
        let mut exchanged = false;
        for (i, b) in basic.iter_mut().enumerate() {
            if (*b && z[i] < 0.0) || (!*b && w[i] < 0.0) {
                *b = !*b;
                exchanged = true;
            }
        }
        if !exchanged {
            return accept(m, q, &basic, z, w);
        }
    }
    None
}

/// The basic point of the complementary basis: z_J = -M_JJ^-1 q_J, z = 0 off J,
/// w = M z + q off J and w_J = 0; M_JJ's LU from `factor` if it is that of this
/// basis, else computed and left in `factor`.
fn basic_point(
    m: MatRef<'_, f64>,
    q: &[f64],
    basic: &[bool],
    factor: &mut Option<BasisFactor>,
) -> (Vec<f64>, Vec<f64>) {
    let n = q.len();
    assert!(m.nrows() == n && m.ncols() == n && basic.len() == n);
    let j: Vec<usize> = (0..n).filter(|&i| basic[i]).collect();
    let mut z = vec![0.0; n];
    if !j.is_empty() {
        if factor.as_ref().is_none_or(|f| f.basic != basic) {
            let m_jj = Mat::from_fn(j.len(), j.len(), |a, b| m[(j[a], j[b])]);
            *factor = Some(BasisFactor {
                basic: basic.to_vec(),
                lu: m_jj.partial_piv_lu(),
            });
        }
        let lu = &factor.as_ref().expect("just factored").lu;
        let mut z_j = Mat::from_fn(j.len(), 1, |a, _| -q[j[a]]);
        lu.solve_in_place(z_j.as_mut());
        for (a, &i) in j.iter().enumerate() {
            z[i] = z_j[(a, 0)];
        }
    }
    let w: Vec<f64> = (0..n)
        .map(|i| {
            if basic[i] {
                0.0
            } else {
                q[i] + j.iter().map(|&k| m[(i, k)] * z[k]).sum::<f64>()
            }
        })
        .collect();
    (z, w)
}

/// The basic point (z, w) as a solution if z >= 0, w >= 0 and both its
/// [`complementarity_residual`] and the error of M_JJ z_J = -q_J relative to
/// max(1, |q|_inf) are at most [`super::Lemke::ACCEPT_RESIDUAL`].
fn accept(
    m: MatRef<'_, f64>,
    q: &[f64],
    basic: &[bool],
    z: Vec<f64>,
    w: Vec<f64>,
) -> Option<LcpSolution> {
    if !z.iter().chain(&w).all(|&x| x >= 0.0) {
        return None;
    }
    let j: Vec<usize> = (0..q.len()).filter(|&i| basic[i]).collect();
    let q_scale = q.iter().fold(1.0_f64, |acc, x| acc.max(x.abs()));
    let equation = j
        .iter()
        .map(|&i| (q[i] + j.iter().map(|&k| m[(i, k)] * z[k]).sum::<f64>()).abs())
        .fold(0.0_f64, f64::max);
    let residual = complementarity_residual(m, q, &z, &w);
    let accept = super::Lemke::ACCEPT_RESIDUAL;
    (residual <= accept && equation <= accept * q_scale).then_some(LcpSolution {
        z,
        w,
        status: LcpStatus::Solved,
        pivots: 0,
        residual,
    })
}
