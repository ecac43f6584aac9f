//! The LCP with symmetric positive semidefinite M as a convex QP, solved by the interior-point
//! solver Clarabel: an independent cross-check of the pivoting solvers for mu = 0, where the
//! PQP LCP matrix is symmetric (docs/method.md sections 2 and 4).
//!
//! `min 1/2 z^T M z + q^T z  subject to  z >= 0` has the KKT conditions `M z + q = w`,
//! `w >= 0`, `z >= 0`, `z^T w = 0`, i.e. exactly LCP(M, q), w being the multiplier of z >= 0.

use super::{complementarity_residual, solution_from_z, LcpSolution, LcpSolver, LcpStatus};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};

/// Clarabel on `min 1/2 z^T M z + q^T z, z >= 0`, then a polish step: with the active set
/// `S = {i : z_i > w_i}` of the interior point, `M_SS z_S = -q_S` is solved by LU and the
/// complementary point (z_S, 0) replaces the interior point if its residual is smaller.
#[derive(Debug, Clone, PartialEq)]
pub struct QpSolver {
    /// M counts as symmetric if `|M_ij - M_ji| <= symmetry_tol * max |M|`.
    pub symmetry_tol: f64,
    /// Acceptance tolerance on the final residual.
    pub accept: f64,
}

impl Default for QpSolver {
    /// `symmetry_tol = 1e-12`, `accept = 1e-10`.
    fn default() -> Self {
        QpSolver {
            symmetry_tol: 1e-12,
            accept: 1e-10,
        }
    }
}

impl LcpSolver for QpSolver {
    /// `pivots` counts interior-point iterations. Non-symmetric or non-finite M gives
    /// [`LcpStatus::NumericalFailure`] with z = 0; Clarabel's iteration limit gives
    /// [`LcpStatus::MaxPivots`]; infeasibility or any other failure (M not positive
    /// semidefinite, say) gives [`LcpStatus::NumericalFailure`].
    fn solve(&self, m: MatRef<'_, f64>, q: &[f64]) -> LcpSolution {
        let n = q.len();
        assert!(
            m.nrows() == n && m.ncols() == n,
            "QpSolver::solve: M is not n x n"
        );
        let scale = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .fold(0.0_f64, |acc, (i, j)| acc.max(m[(i, j)].abs()));
        let symmetric = scale.is_finite()
            && q.iter().all(|v| v.is_finite())
            && (0..n).all(|i| {
                (0..i).all(|j| (m[(i, j)] - m[(j, i)]).abs() <= self.symmetry_tol * scale)
            });
        if !symmetric {
            return solution_from_z(m, q, vec![0.0; n], LcpStatus::NumericalFailure, 0);
        }
        // Scaled problem M/|M|_max, q/|q|_inf: its solution is z |M|_max / |q|_inf, so
        // Clarabel's absolute tolerances act on numbers of order one.
        let q_scale = q.iter().fold(0.0_f64, |acc, v| acc.max(v.abs()));
        if q_scale == 0.0 || scale == 0.0 {
            // z = 0 is then the only candidate worth returning
            let mut sol = solution_from_z(m, q, vec![0.0; n], LcpStatus::Solved, 0);
            if sol.residual > self.accept {
                sol.status = LcpStatus::NumericalFailure;
            }
            return sol;
        }
        let q_scaled: Vec<f64> = q.iter().map(|v| v / q_scale).collect();
        // Upper triangle of the symmetrised M, column by column.
        let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
        for j in 0..n {
            for i in 0..=j {
                let v = 0.5 * (m[(i, j)] + m[(j, i)]) / scale;
                if v != 0.0 {
                    rowval.push(i);
                    nzval.push(v);
                }
            }
            colptr.push(rowval.len());
        }
        let p = CscMatrix::new(n, n, colptr, rowval, nzval);
        // -z + s = 0, s in the nonnegative cone.
        let a = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), vec![-1.0; n]);
        let b = vec![0.0; n];
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .build()
            .expect("valid Clarabel settings");
        let Ok(mut solver) =
            DefaultSolver::new(&p, &q_scaled, &a, &b, &[NonnegativeConeT(n)], settings)
        else {
            return solution_from_z(m, q, vec![0.0; n], LcpStatus::NumericalFailure, 0);
        };
        solver.solve();
        let iterations = solver.solution.iterations as usize;
        let status = match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => LcpStatus::Solved,
            SolverStatus::MaxIterations | SolverStatus::MaxTime => LcpStatus::MaxPivots,
            _ => LcpStatus::NumericalFailure,
        };
        let z: Vec<f64> = solver
            .solution
            .x
            .iter()
            .map(|v| v.max(0.0) * q_scale / scale)
            .collect();
        let interior = solution_from_z(m, q, z, status, iterations);
        if status != LcpStatus::Solved {
            return interior;
        }
        let polished = polish(m, q, &interior, iterations);
        let mut best = if polished.residual < interior.residual {
            polished
        } else {
            interior
        };
        if best.residual > self.accept {
            best.status = LcpStatus::NumericalFailure;
        }
        best
    }
}

/// The complementary point of the active set `S = {i : z_i > w_i}`: `M_SS z_S = -q_S`,
/// `z_N = 0`, `w_S = 0`, `w_N = (M z + q)_N`.
fn polish(m: MatRef<'_, f64>, q: &[f64], approx: &LcpSolution, iterations: usize) -> LcpSolution {
    let n = q.len();
    let s: Vec<usize> = (0..n).filter(|&i| approx.z[i] > approx.w[i]).collect();
    let mut z = vec![0.0; n];
    if !s.is_empty() {
        let a = Mat::from_fn(s.len(), s.len(), |i, j| m[(s[i], s[j])]);
        let b = Mat::from_fn(s.len(), 1, |i, _| -q[s[i]]);
        let x = a.partial_piv_lu().solve(&b);
        for (k, &i) in s.iter().enumerate() {
            z[i] = x[(k, 0)];
        }
    }
    let mut sol = solution_from_z(m, q, z, LcpStatus::Solved, iterations);
    for &i in &s {
        sol.w[i] = 0.0;
    }
    sol.residual = complementarity_residual(m, q, &sol.z, &sol.w);
    sol
}
