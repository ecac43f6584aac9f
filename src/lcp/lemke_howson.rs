//! The Lemke-Howson method for LCPs of bimatrix games (Cottle, Pang & Stone, "The Linear
//! Complementarity Problem", section 4.4): a fallback of [`super::Robust`] for a structure on
//! which Lemke's method ends on a ray at its second pivot whatever the covering vector
//! (lcp_CPS_3.dat of the Siconos collection).

use super::{solution_from_z, LcpSolution, LcpSolver, LcpStatus};
use faer::MatRef;
use std::num::NonZeroUsize;

/// Lemke-Howson for `M = [[0, A], [B, 0]]` (after a symmetric permutation: index sets S, T with
/// `M_SS = 0`, `M_TT = 0`, `M_ST > 0`, `M_TS > 0` entrywise) and `q < 0`.
///
/// Rows are scaled by `1/|q_i|` so that q = -1 (the solution set is unchanged). With
/// `x = z_S`, `y = z_T` the LCP splits into two systems coupled only by complementarity:
/// `w_T = B x - 1` and `w_S = A y - 1`. Starting with `x_k` (k = the first index of S), each
/// step enters the complement of the variable that left, alternating between the systems,
/// with the minimum-ratio test (ties to the lowest row); it stops when a variable of pair k
/// leaves, where (x, y) is complementary. Any other input gives
/// [`LcpStatus::NumericalFailure`] with z = 0 and 0 pivots.
#[derive(Debug, Clone, PartialEq)]
pub struct LemkeHowson {
    /// Pivot limit; `None`: `50 n + 100`.
    pub max_pivots: Option<NonZeroUsize>,
    /// Acceptance tolerance on the final residual.
    pub accept: f64,
}

impl Default for LemkeHowson {
    /// Automatic pivot limit, `accept = 1e-10`.
    fn default() -> Self {
        LemkeHowson {
            max_pivots: None,
            accept: 1e-10,
        }
    }
}

impl LemkeHowson {
    /// The index sets (S, T) if (M, q) has the bimatrix structure, else `None`.
    pub fn bimatrix_split(m: MatRef<'_, f64>, q: &[f64]) -> Option<(Vec<usize>, Vec<usize>)> {
        let n = q.len();
        if n < 2 || !q.iter().all(|&v| v < 0.0) {
            return None;
        }
        let (s, t): (Vec<usize>, Vec<usize>) = (0..n).partition(|&j| m[(0, j)] == 0.0);
        let in_s: Vec<bool> = (0..n).map(|j| m[(0, j)] == 0.0).collect();
        let structured = (0..n).all(|i| {
            (0..n).all(|j| {
                let v = m[(i, j)];
                if in_s[i] == in_s[j] {
                    v == 0.0
                } else {
                    v > 0.0 && v.is_finite()
                }
            })
        });
        (structured && !t.is_empty()).then_some((s, t))
    }
}

impl LcpSolver for LemkeHowson {
    fn solve(&self, m: MatRef<'_, f64>, q: &[f64]) -> LcpSolution {
        let n = q.len();
        assert!(
            m.nrows() == n && m.ncols() == n,
            "LemkeHowson::solve: M is not n x n"
        );
        let Some((s, t)) = Self::bimatrix_split(m, q) else {
            return solution_from_z(m, q, vec![0.0; n], LcpStatus::NumericalFailure, 0);
        };
        let max_pivots = self.max_pivots.map_or(50 * n + 100, NonZeroUsize::get);
        // System X: w_T = B x - 1 (rows T, variables x then w_T); system Y: w_S = A y - 1.
        let mut sys = [System::new(&t, &s, m, q), System::new(&s, &t, m, q)];
        let (a, b) = (s.len(), t.len());
        // Variable ids: x_i = i (i < a), y_j = a + j; w_S,i = n + i, w_T,j = n + a + j.
        // In system X, local column c < a is x_c and c >= a is w_T,(c - a); in system Y,
        // c < b is y_c and c >= b is w_S,(c - b).
        let global = |side: usize, c: usize| match side {
            0 if c < a => c,
            0 => n + a + (c - a),
            _ if c < b => a + c,
            _ => n + (c - b),
        };
        let local = |v: usize| -> (usize, usize) {
            if v < a {
                (0, v)
            } else if v < n {
                (1, v - a)
            } else if v < n + a {
                (1, b + (v - n))
            } else {
                (0, a + (v - n - a))
            }
        };
        let complement = |v: usize| if v < n { v + n } else { v - n };
        let k = 0;
        let mut entering = k; // x_k
        let mut pivots = 0;
        let mut started = [false, false];
        let status = loop {
            if pivots >= max_pivots {
                break LcpStatus::MaxPivots;
            }
            let (side, c) = local(entering);
            let row = if started[side] {
                sys[side].ratio_test(c)
            } else {
                started[side] = true;
                sys[side].first_row(c)
            };
            let Some(r) = row else {
                break LcpStatus::RayTermination;
            };
            let leaving = global(side, sys[side].pivot(r, c));
            pivots += 1;
            if leaving == k || leaving == complement(k) {
                break LcpStatus::Solved;
            }
            entering = complement(leaving);
        };
        let mut z = vec![0.0; n];
        for (side, sys) in sys.iter().enumerate() {
            for (r, &c) in sys.basis.iter().enumerate() {
                let v = global(side, c);
                if v < n {
                    z[if v < a { s[v] } else { t[v - a] }] = sys.rhs[r];
                }
            }
        }
        let mut sol = solution_from_z(m, q, z, status, pivots);
        if status == LcpStatus::Solved && sol.residual > self.accept {
            sol.status = LcpStatus::NumericalFailure;
        }
        sol
    }
}

/// Dense tableau `T v = rhs` of one half of the bimatrix LCP: rows `rows`, variables
/// (z_cols, w_rows); row i reads `-sum_j (M_ij/|q_i|) z_j + w_i = -1`.
struct System {
    tab: Vec<Vec<f64>>,
    rhs: Vec<f64>,
    basis: Vec<usize>,
}

impl System {
    fn new(rows: &[usize], cols: &[usize], m: MatRef<'_, f64>, q: &[f64]) -> Self {
        let (nr, nc) = (rows.len(), cols.len());
        let tab = rows
            .iter()
            .enumerate()
            .map(|(r, &i)| {
                let mut row: Vec<f64> = cols.iter().map(|&j| -m[(i, j)] / q[i].abs()).collect();
                row.extend((0..nr).map(|k| f64::from(u8::from(k == r))));
                row
            })
            .collect();
        System {
            tab,
            rhs: vec![-1.0; nr],
            basis: (nc..nc + nr).collect(),
        }
    }

    /// First pivot of a system (all basic values -1): the row that makes every other basic
    /// value nonnegative, i.e. the maximum of `rhs_r / T_rc` over `T_rc < 0`.
    fn first_row(&self, c: usize) -> Option<usize> {
        (0..self.rhs.len())
            .filter(|&r| self.tab[r][c] < 0.0)
            .max_by(|&i, &j| {
                (self.rhs[i] / self.tab[i][c]).total_cmp(&(self.rhs[j] / self.tab[j][c]))
            })
    }

    /// Minimum-ratio test for entering column c on a feasible tableau; `None` is a ray.
    fn ratio_test(&self, c: usize) -> Option<usize> {
        let amax = self
            .tab
            .iter()
            .fold(0.0_f64, |acc, row| acc.max(row[c].abs()));
        (0..self.rhs.len())
            .filter(|&r| self.tab[r][c] > 1e-12 * amax)
            .min_by(|&i, &j| {
                (self.rhs[i] / self.tab[i][c]).total_cmp(&(self.rhs[j] / self.tab[j][c]))
            })
    }

    /// Gauss-Jordan pivot on (r, c); returns the local column of the leaving variable.
    fn pivot(&mut self, r: usize, c: usize) -> usize {
        let p = self.tab[r][c];
        for x in &mut self.tab[r] {
            *x /= p;
        }
        self.rhs[r] /= p;
        let pivot_row = self.tab[r].clone();
        for i in 0..self.rhs.len() {
            let f = self.tab[i][c];
            if i == r || f == 0.0 {
                continue;
            }
            for (x, y) in self.tab[i].iter_mut().zip(&pivot_row) {
                *x -= f * y;
            }
            self.rhs[i] -= f * self.rhs[r];
        }
        std::mem::replace(&mut self.basis[r], c)
    }
}
