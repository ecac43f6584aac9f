//! Linear complementarity problems w = M z + q, z >= 0, w >= 0, z^T w = 0 (docs/method.md section 4).
//!
//! In the PQP method z = lambda (plastic multipliers), w = nu (slack of the yield functions),
//! M = A W^-1 G^T and q = -A W^-1 (B du_free + delta); docs/method.md section 2 gives the element
//! form. M is non-symmetric for mu > 0 and singular (columns 1 and 2 of each contact are
//! opposite), so the problem is solved by Lemke's method with a lexicographic ratio test
//! ([`Lemke`]); [`solve_on_basis`] checks a known complementary basis (a warm start), and
//! [`solve_by_exchanges`] moves on from it by block principal pivoting.
//! Other solvers share the [`LcpSolver`] interface: projected Gauss-Seidel
//! ([`Pgs`]), a convex QP for symmetric M ([`QpSolver`]), [`LemkeHowson`], [`Enumeration`],
//! and the default chain [`Robust`]; [`LcpMethod`] picks one by name. [`siconos`] and [`json`]
//! read and write LCP files (docs/verification.md section 6), [`fc2d`] reads 2-D frictional contact
//! problems and converts them to LCPs, [`fc2d_active_set`] solves them directly when the LCP is
//! too large for dense Lemke.

mod basis;
pub mod cli;
mod enumeration;
pub mod fc2d;
pub mod fc2d_active_set;
pub mod json;
mod lemke;
mod lemke_howson;
mod pgs;
mod qp;
mod robust;
pub mod siconos;
mod solver;

pub use basis::{
    solve_by_dependent_exchanges, solve_by_exchanges, solve_by_paired_exchanges, solve_on_basis,
    BasisFactor,
};
pub use enumeration::Enumeration;
pub use lemke::{CoveringVector, Lemke};
pub use lemke_howson::LemkeHowson;
pub use pgs::Pgs;
pub use qp::QpSolver;
pub use robust::{Attempt, Robust};
pub use solver::{LcpMethod, LcpSolver};

use faer::MatRef;

/// How an LCP solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LcpStatus {
    /// A complementary solution was found and its [`complementarity_residual`] is below the
    /// solver's acceptance tolerance.
    Solved,
    /// The entering column had no positive pivot (secondary ray) and the point reached is not a
    /// solution. For Lemke this proves nothing in general (docs/method.md section 4: report it
    /// as failure), but for copositive-plus M (e.g. mu = 0 in the PQP LCP) it proves that no
    /// solution exists.
    RayTermination,
    /// The pivot limit was reached.
    MaxPivots,
    /// Non-finite input, an invalid covering vector, a non-finite pivot, or a final solution whose
    /// residual exceeds the acceptance tolerance.
    NumericalFailure,
}

/// Result of an LCP solve.
#[derive(Debug, Clone)]
pub struct LcpSolution {
    /// Primary variables (lambda in the PQP method).
    pub z: Vec<f64>,
    /// Complementary slacks w = M z + q (nu in the PQP method). See the solver for how it is
    /// formed when the status is not [`LcpStatus::Solved`].
    pub w: Vec<f64>,
    /// How the solve ended.
    pub status: LcpStatus,
    /// Number of pivots performed (0 for the trivial exit q >= 0).
    pub pivots: usize,
    /// [`complementarity_residual`] of the returned (z, w).
    pub residual: f64,
}

impl LcpSolution {
    /// The failure of an LCP that could not be set up (no solver ran): empty z and w,
    /// [`LcpStatus::NumericalFailure`], no pivots, an infinite residual.
    pub fn not_attempted() -> Self {
        Self {
            z: Vec::new(),
            w: Vec::new(),
            status: LcpStatus::NumericalFailure,
            pivots: 0,
            residual: f64::INFINITY,
        }
    }
}

/// Relative complementarity residual of (z, w) for the LCP (M, q):
///
/// `max(|w - M z - q|_inf, |min(z, 0)|_inf, |min(w, 0)|_inf, max_i |z_i w_i|) / scale`,
/// with `scale = max(1, |q|_inf, |M|_inf |z|_inf)` and `|M|_inf` the maximum absolute row sum
/// (so `|M z|_inf <= |M|_inf |z|_inf`). It is zero exactly at a solution. Any non-finite input
/// gives `f64::INFINITY`.
///
/// # Panics
/// If M is not n x n with n = `q.len()` = `z.len()` = `w.len()`.
pub fn complementarity_residual(m: MatRef<'_, f64>, q: &[f64], z: &[f64], w: &[f64]) -> f64 {
    let n = q.len();
    assert!(
        m.nrows() == n && m.ncols() == n && z.len() == n && w.len() == n,
        "complementarity_residual: M is {}x{}, q, z, w have lengths {}, {}, {}",
        m.nrows(),
        m.ncols(),
        n,
        z.len(),
        w.len()
    );
    let Some(m_norm) = row_sum_norm(m) else {
        return f64::INFINITY;
    };
    let mz = |i: usize| -> f64 {
        let mut mz = 0.0;
        for (j, &zj) in z.iter().enumerate() {
            mz += m[(i, j)] * zj;
        }
        mz
    };
    residual_of(m_norm, q, z, w, mz)
}

/// |M|_inf, the maximum absolute row sum of M (each row summed in column order), or
/// `None` if an entry of M is not finite: the scale of [`complementarity_residual`].
pub(crate) fn row_sum_norm(m: MatRef<'_, f64>) -> Option<f64> {
    row_sum_norm_in(m, &mut Vec::new())
}

/// [`row_sum_norm`] with the row sums in `sums` (its previous entries dropped),
/// formed column by column: each row's sum in column order, as row by row.
pub(crate) fn row_sum_norm_in(m: MatRef<'_, f64>, sums: &mut Vec<f64>) -> Option<f64> {
    sums.clear();
    sums.resize(m.nrows(), 0.0);
    let mut finite = true;
    for j in 0..m.ncols() {
        for (sum, mij) in sums.iter_mut().zip(m.col(j).iter()) {
            finite &= mij.is_finite();
            *sum += mij.abs();
        }
    }
    finite.then(|| sums.iter().fold(0.0_f64, |norm, &sum| norm.max(sum)))
}

/// [`complementarity_residual`] of (z, w) from |M|_inf = `m_norm` ([`row_sum_norm`])
/// and `mz(i)`, (M z)_i summed in column order: the one formula of the residual, for
/// callers that keep |M|_inf or know where z is zero.
pub(crate) fn residual_of(
    m_norm: f64,
    q: &[f64],
    z: &[f64],
    w: &[f64],
    mz: impl Fn(usize) -> f64,
) -> f64 {
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !(finite(q) && finite(z) && finite(w)) {
        return f64::INFINITY;
    }
    let inf_norm = |v: &[f64]| v.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
    let mut err = 0.0_f64;
    for i in 0..q.len() {
        err = err
            .max((w[i] - mz(i) - q[i]).abs())
            .max((-z[i]).max(0.0))
            .max((-w[i]).max(0.0))
            .max((z[i] * w[i]).abs());
    }
    let scale = 1.0_f64.max(inf_norm(q)).max(m_norm * inf_norm(z));
    err / scale
}

/// `w = M z + q`.
pub(crate) fn w_of(m: MatRef<'_, f64>, q: &[f64], z: &[f64]) -> Vec<f64> {
    (0..q.len())
        .map(|i| {
            q[i] + z
                .iter()
                .enumerate()
                .map(|(j, zj)| m[(i, j)] * zj)
                .sum::<f64>()
        })
        .collect()
}

/// Solution record for z with `w = M z + q` and its residual.
pub(crate) fn solution_from_z(
    m: MatRef<'_, f64>,
    q: &[f64],
    z: Vec<f64>,
    status: LcpStatus,
    pivots: usize,
) -> LcpSolution {
    let w = w_of(m, q, &z);
    let residual = complementarity_residual(m, q, &z, &w);
    LcpSolution {
        z,
        w,
        status,
        pivots,
        residual,
    }
}
