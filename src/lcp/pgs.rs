//! Projected Gauss-Seidel with successive over-relaxation (PSOR) for the LCP
//! (docs/method.md section 4; Cryer 1971): an iterative alternative to Lemke's method for
//! symmetric positive (semi)definite M, e.g. the PQP LCP with mu = 0.

use super::{
    complementarity_residual, solution_from_z as finish, w_of, LcpSolution, LcpSolver, LcpStatus,
};
use faer::MatRef;

/// PSOR sweeps `z_i <- max(0, z_i - omega (q_i + (M z)_i) / M_ii)`, i = 1..n in order, from
/// z = 0. Converges for symmetric positive semidefinite M with `M_ii > 0` and `0 < omega < 2`
/// when the LCP is solvable; it may not converge otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct Pgs {
    /// Relaxation factor omega in (0, 2); 1 is plain projected Gauss-Seidel.
    pub omega: f64,
    /// Stop when [`complementarity_residual`] is at most this.
    pub tolerance: f64,
    /// Sweep limit; reaching it gives [`LcpStatus::MaxPivots`] (the iteration limit).
    pub max_sweeps: usize,
}

impl Default for Pgs {
    /// `omega = 1`, `tolerance = 1e-12`, `max_sweeps = 100 000`.
    fn default() -> Self {
        Pgs {
            omega: 1.0,
            tolerance: 1e-12,
            max_sweeps: 100_000,
        }
    }
}

impl LcpSolver for Pgs {
    /// `pivots` counts sweeps. A non-positive diagonal entry, omega outside (0, 2) or a
    /// non-finite iterate gives [`LcpStatus::NumericalFailure`] (z = 0 for the first two).
    fn solve(&self, m: MatRef<'_, f64>, q: &[f64]) -> LcpSolution {
        let n = q.len();
        assert!(
            m.nrows() == n && m.ncols() == n,
            "Pgs::solve: M is not n x n"
        );
        let mut z = vec![0.0; n];
        let diagonal_ok = (0..n).all(|i| m[(i, i)] > 0.0 && m[(i, i)].is_finite());
        if !(diagonal_ok && self.omega > 0.0 && self.omega < 2.0) {
            return finish(m, q, z, LcpStatus::NumericalFailure, 0);
        }
        for sweep in 1..=self.max_sweeps {
            for i in 0..n {
                let wi = q[i] + (0..n).map(|j| m[(i, j)] * z[j]).sum::<f64>();
                z[i] = (z[i] - self.omega * wi / m[(i, i)]).max(0.0);
            }
            let w = w_of(m, q, &z);
            let residual = complementarity_residual(m, q, &z, &w);
            if !residual.is_finite() {
                return finish(m, q, z, LcpStatus::NumericalFailure, sweep);
            }
            if residual <= self.tolerance {
                return LcpSolution {
                    z,
                    w,
                    status: LcpStatus::Solved,
                    pivots: sweep,
                    residual,
                };
            }
        }
        finish(m, q, z, LcpStatus::MaxPivots, self.max_sweeps)
    }
}
