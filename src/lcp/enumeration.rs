//! Complementary basis enumeration for tiny LCPs (docs/method.md section 4): the exhaustive
//! last resort of [`super::Robust`], and a proof that no solution with a nonsingular
//! complementary basis exists when it finds none.

use super::{complementarity_residual, solution_from_z, LcpSolution, LcpSolver, LcpStatus};
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};

/// Tries every index set S (z_S basic, w on the complement basic): solves
/// `M_SS z_S = -q_S`, sets `w = M z + q`, and accepts the first (z, w) whose
/// [`complementarity_residual`] is at most `accept`. 2^n LU solves of size |S|.
#[derive(Debug, Clone, PartialEq)]
pub struct Enumeration {
    /// Largest n attempted; larger problems give [`LcpStatus::NumericalFailure`] at once.
    pub max_n: usize,
    /// Acceptance tolerance on the residual.
    pub accept: f64,
}

impl Default for Enumeration {
    /// `max_n = 16` (65 536 bases), `accept = 1e-10`.
    fn default() -> Self {
        Enumeration {
            max_n: 16,
            accept: 1e-10,
        }
    }
}

impl LcpSolver for Enumeration {
    /// `pivots` counts the bases examined. No basis accepted (or n too large) gives
    /// [`LcpStatus::NumericalFailure`] with z = 0.
    fn solve(&self, m: MatRef<'_, f64>, q: &[f64]) -> LcpSolution {
        let n = q.len();
        assert!(
            m.nrows() == n && m.ncols() == n,
            "Enumeration::solve: M is not n x n"
        );
        if n > self.max_n || n >= usize::BITS as usize {
            return solution_from_z(m, q, vec![0.0; n], LcpStatus::NumericalFailure, 0);
        }
        for mask in 0usize..(1 << n) {
            let s: Vec<usize> = (0..n).filter(|&i| mask >> i & 1 == 1).collect();
            let mut z = vec![0.0; n];
            if !s.is_empty() {
                let a = Mat::from_fn(s.len(), s.len(), |i, j| m[(s[i], s[j])]);
                let b = Mat::from_fn(s.len(), 1, |i, _| -q[s[i]]);
                let x = a.partial_piv_lu().solve(&b);
                for (k, &i) in s.iter().enumerate() {
                    z[i] = x[(k, 0)];
                }
            }
            let mut sol = solution_from_z(m, q, z, LcpStatus::Solved, mask + 1);
            for &i in &s {
                sol.w[i] = 0.0;
            }
            sol.residual = complementarity_residual(m, q, &sol.z, &sol.w);
            if sol.residual <= self.accept {
                return sol;
            }
        }
        solution_from_z(m, q, vec![0.0; n], LcpStatus::NumericalFailure, 1 << n)
    }
}
