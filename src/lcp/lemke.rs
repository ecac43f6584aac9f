//! Lemke's complementary pivoting method with a lexicographic minimum-ratio test
//! (docs/method.md section 4.5: the friction LCP is non-symmetric and degenerate, so
//! complementary pivoting with lexicographic tie-breaking; section 8: degenerate Lemke).
//!
//! The augmented system is `I w - M z - d z0 = q` with the artificial variable `z0` and the
//! covering vector `d > 0`. The tableau is kept in revised form: the explicit inverse `B^-1` of
//! the basis matrix (n x n, row-major) and the basic values `B^-1 q`. Each pivot costs O(n^2)
//! (one matrix-vector product for the entering column and one rank-one update) and allocates
//! nothing. Rows of `[B^-1 q | B^-1]` stay lexicographically positive, which in exact
//! arithmetic rules out cycling on degenerate problems such as the PQP friction LCP (columns 1
//! and 2 of each contact are opposite, so M is singular) and Kostreva's examples
//! (docs/verification.md section 6). In floating point this needs entries that are zero in exact
//! arithmetic to be exactly zero: see `SNAP_TOL`.

use super::{complementarity_residual, solution_from_z, LcpSolution, LcpStatus};
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};
use std::num::NonZeroUsize;

/// Marks a nonbasic variable in `Tableau::row_of`.
const NONBASIC: usize = usize::MAX;
/// Two ratios of the lexicographic test are tied when they differ by at most `TIE_TOL` times the
/// largest ratio magnitude among the remaining candidates.
const TIE_TOL: f64 = 1e-12;
/// An entry `a_i = sum_k Binv_ik c_k` of the entering column counts as nonzero only if it
/// exceeds `CANCEL_TOL * sum_k |Binv_ik c_k|` (guards against pivoting on cancellation noise).
const CANCEL_TOL: f64 = 1e3 * f64::EPSILON;
/// A tableau entry (basic value or entry of `B^-1`) updated as `x - f y` is set to exactly 0
/// when `|x - f y| <= SNAP_TOL * (|x| + |f y|)`, i.e. when the result is pure cancellation.
/// Without this, entries that are zero in exact arithmetic carry rounding noise of either sign,
/// the lexicographic test compares noise, and the method can cycle (lcp_tobenna.dat does, for
/// more than 10^6 pivots, with covering vector of ones).
const SNAP_TOL: f64 = 16.0 * f64::EPSILON;

/// Covering vector `d > 0` multiplying the artificial variable `z0` in `w = M z + q + d z0`.
#[derive(Debug, Clone, PartialEq)]
pub enum CoveringVector {
    /// `d = (1, ..., 1)`: textbook Lemke.
    Ones,
    /// `d_i = max_j |M_ij|`, or `|q_i|` if row i of M is zero, or 1 if both are zero. Scaling
    /// row i of (M, q) by `s_i > 0` scales `d_i` by `s_i` too, so the pivot sequence does not
    /// depend on how the rows (the yield functions, in the PQP method) are scaled.
    RowScaled,
    /// User supplied. It must have n entries, all finite and > 0; otherwise
    /// [`Lemke::solve`] returns [`LcpStatus::NumericalFailure`] without pivoting.
    ///
    /// For the PQP friction LCP (rows `f_1, f_2, f_3` per contact, docs/method.md sections 2
    /// and 4) use `d = (1 + mu, 1 + mu, 1)` per contact. Because `A_1 + A_2 = 2 mu A_3`, every
    /// point of the augmented system has `w_1 + w_2 - 2 mu w_3 = (d_1 + d_2 - 2 mu d_3) z0`; with ones and
    /// `mu > 1` the factor is negative, `w_2` can leave while `lambda_1` is basic, and
    /// `lambda_2` (column opposite to `lambda_1`) then enters on a ray. With `(1 + mu, 1 + mu,
    /// 1)` the factor is 2 and this cannot happen (tests: all random draws with mu up to 3 are
    /// solved, while ones fails on most draws with mu > 1).
    Custom(Vec<f64>),
}

impl CoveringVector {
    /// The covering vector for the LCP (M, q), or `None` if it is not a valid one.
    fn vector(&self, m: MatRef<'_, f64>, q: &[f64]) -> Option<Vec<f64>> {
        let n = q.len();
        let d = match self {
            CoveringVector::Ones => vec![1.0; n],
            CoveringVector::RowScaled => (0..n)
                .map(|i| {
                    let row_max = (0..n).fold(0.0_f64, |acc, j| acc.max(m[(i, j)].abs()));
                    if row_max > 0.0 {
                        row_max
                    } else if q[i] != 0.0 {
                        q[i].abs()
                    } else {
                        1.0
                    }
                })
                .collect(),
            CoveringVector::Custom(d) => d.clone(),
        };
        (d.len() == n && d.iter().all(|&x| x.is_finite() && x > 0.0)).then_some(d)
    }

    /// The covering vector of the principal sub-problem on the variables `idx`: a
    /// custom vector keeps its entries at `idx` (an index out of range gives an empty,
    /// hence invalid, vector); the others are defined from the sub-problem itself.
    pub fn restricted(&self, idx: &[usize]) -> Self {
        match self {
            CoveringVector::Custom(d) => CoveringVector::Custom(
                idx.iter()
                    .map(|&i| d.get(i).copied())
                    .collect::<Option<Vec<f64>>>()
                    .unwrap_or_default(),
            ),
            other => other.clone(),
        }
    }
}

/// Lemke's method for `w = M z + q, z >= 0, w >= 0, z^T w = 0` (docs/method.md section 4).
#[derive(Debug, Clone, PartialEq)]
pub struct Lemke {
    /// Covering vector of the artificial variable.
    pub covering: CoveringVector,
    /// Maximum number of pivots (the initial pivot of `z0` included); `None`: `50 n + 100`.
    pub max_pivots: Option<NonZeroUsize>,
    /// Relative pivot tolerance: an entry `a_i` of the entering column is a pivot candidate only
    /// if `a_i > pivot_tol * max_k |a_k|` and `a_i > 1e3 eps sum_k |Binv_ik c_k|` (not
    /// cancellation noise). Must be positive: 0 admits rounding noise as pivots.
    pub pivot_tol: f64,
}

impl Default for Lemke {
    /// Covering vector of ones, automatic pivot limit, `pivot_tol = 1e-11`.
    fn default() -> Self {
        Lemke {
            covering: CoveringVector::Ones,
            max_pivots: None,
            pivot_tol: 1e-11,
        }
    }
}

impl Lemke {
    /// The point reached when `z0` leaves (or at a secondary ray, with `z0` dropped) is
    /// reported [`LcpStatus::Solved`] only if its [`complementarity_residual`] is at most this.
    pub const ACCEPT_RESIDUAL: f64 = 1e-9;

    /// Solves the LCP (M, q) by complementary pivoting.
    ///
    /// * If `q >= 0`, returns z = 0, w = q with 0 pivots.
    /// * Otherwise `z0` enters, `w_r` with the lexicographically most negative `(q_r, e_r)/d_r`
    ///   leaves, and the complement of each leaving variable enters next. The leaving row is
    ///   the lexicographic minimum of `(Binv q, Binv)_i / a_i` over the eligible `a_i > 0`,
    ///   except that `z0` leaves whenever it ties on the first component.
    /// * When `z0` leaves the basis is complementary. The basic values are recomputed by an LU
    ///   solve with the final basis matrix and the more accurate of the two value sets is kept;
    ///   `z` and `w` are exactly complementary (nonbasic entries are 0), and `residual` measures
    ///   the equation error `w - M z - q` and any negative entries. The result is
    ///   [`LcpStatus::Solved`] if `residual <= ACCEPT_RESIDUAL`, else
    ///   [`LcpStatus::NumericalFailure`].
    /// * If the entering column has no eligible pivot (secondary ray), the basic point with `z0`
    ///   dropped is still complementary; it is a solution exactly when `z0 = 0` there, which
    ///   happens on degenerate problems (e.g. a PQP contact with r = 0). So it goes through the
    ///   same residual acceptance and is reported [`LcpStatus::Solved`] if it passes, and
    ///   [`LcpStatus::RayTermination`] otherwise.
    /// * On [`LcpStatus::RayTermination`], [`LcpStatus::MaxPivots`] or a non-finite pivot
    ///   ([`LcpStatus::NumericalFailure`]), `z` holds the basic values of the last basis (`z0`
    ///   dropped) and `w = M z + q`.
    /// * Non-finite M or q and invalid covering vectors give [`LcpStatus::NumericalFailure`]
    ///   with z = 0 and 0 pivots.
    ///
    /// # Panics
    /// If M is not n x n with n = `q.len()`.
    pub fn solve(&self, m: MatRef<'_, f64>, q: &[f64]) -> LcpSolution {
        let n = q.len();
        assert!(
            m.nrows() == n && m.ncols() == n,
            "Lemke::solve: M is {}x{} but q has length {}",
            m.nrows(),
            m.ncols(),
            n
        );
        let finite_input = q.iter().all(|x| x.is_finite())
            && (0..n).all(|j| (0..n).all(|i| m[(i, j)].is_finite()));
        if !finite_input {
            return solution_from_z(m, q, vec![0.0; n], LcpStatus::NumericalFailure, 0);
        }
        if q.iter().all(|&qi| qi >= 0.0) {
            return solution_from_z(m, q, vec![0.0; n], LcpStatus::Solved, 0);
        }
        let Some(d) = self.covering.vector(m, q) else {
            return solution_from_z(m, q, vec![0.0; n], LcpStatus::NumericalFailure, 0);
        };
        let max_pivots = self.max_pivots.map_or(50 * n + 100, NonZeroUsize::get);
        let z0 = 2 * n;
        let mut t = Tableau::new(q);

        // Initial pivot: z0 enters with column -d; every row is a candidate and the leaving row
        // is the lexicographic minimum of (q_i, e_i) / d_i.
        t.load_column(z0, m, &d);
        t.cands.clear();
        t.cands.extend(0..n);
        let r = t.lex_select(-1.0);
        let mut leaving = t.pivot(r, z0);
        let mut pivots = 1;
        let status = loop {
            if !t.qbar.iter().all(|x| x.is_finite()) {
                break LcpStatus::NumericalFailure;
            }
            if leaving == z0 {
                break LcpStatus::Solved;
            }
            if pivots >= max_pivots {
                break LcpStatus::MaxPivots;
            }
            let entering = if leaving < n {
                leaving + n
            } else {
                leaving - n
            };
            t.load_column(entering, m, &d);
            let Some(r) = t.ratio_test(self.pivot_tol) else {
                break LcpStatus::RayTermination;
            };
            leaving = t.pivot(r, entering);
            pivots += 1;
        };

        if !matches!(status, LcpStatus::Solved | LcpStatus::RayTermination) {
            let (z, _) = t.split(&t.qbar);
            return solution_from_z(m, q, z, status, pivots);
        }
        // Complementary basis (z0 left), or a secondary ray: the basic point with z0 dropped is
        // complementary in both cases, and at a ray it solves the LCP iff z0 = 0 there (this
        // happens on degenerate problems). Keep the more accurate of the tableau values and
        // values recomputed by LU, and accept it by its residual.
        let (z, w) = t.split(&t.qbar);
        let tableau_residual = complementarity_residual(m, q, &z, &w);
        let (z_lu, w_lu) = t.split(&t.lu_values(m, q, &d));
        let lu_residual = complementarity_residual(m, q, &z_lu, &w_lu);
        let (z, w, residual) = if lu_residual < tableau_residual {
            (z_lu, w_lu, lu_residual)
        } else {
            (z, w, tableau_residual)
        };
        if residual <= Self::ACCEPT_RESIDUAL {
            LcpSolution {
                z,
                w,
                status: LcpStatus::Solved,
                pivots,
                residual,
            }
        } else if status == LcpStatus::RayTermination {
            let (z, _) = t.split(&t.qbar);
            solution_from_z(m, q, z, status, pivots)
        } else {
            LcpSolution {
                z,
                w,
                status: LcpStatus::NumericalFailure,
                pivots,
                residual,
            }
        }
    }
}

/// Keeps the candidates whose `ratio` is within the tie tolerance of the smallest one. NaN
/// ratios are dropped; the set is left unchanged if no ratio is finite, so it never empties.
fn keep_lex_min(cands: &mut Vec<usize>, ratio: impl Fn(usize) -> f64) {
    let (mut lo, mut big) = (f64::INFINITY, 0.0_f64);
    for &i in cands.iter() {
        let r = ratio(i);
        if r < lo {
            lo = r;
        }
        if r.abs() > big {
            big = r.abs();
        }
    }
    if !lo.is_finite() {
        return;
    }
    let cut = lo + TIE_TOL * big;
    cands.retain(|&i| ratio(i) <= cut);
}

/// Revised Lemke tableau. Variables are numbered `w_j = j`, `z_j = n + j`, `z0 = 2n`.
struct Tableau {
    n: usize,
    /// Inverse of the basis matrix, row-major.
    binv: Vec<f64>,
    /// Values of the basic variables, `Binv q`.
    qbar: Vec<f64>,
    /// Basic variable of each row.
    basis: Vec<usize>,
    /// Row of each variable, or `NONBASIC`.
    row_of: Vec<usize>,
    /// Entering column `Binv c`.
    col: Vec<f64>,
    /// `sum_k |Binv_ik c_k|`, the cancellation scale of `col`.
    col_abs: Vec<f64>,
    /// Original column `c` of the entering variable (scratch).
    src: Vec<f64>,
    /// Copy of the pivot row of `binv` (scratch).
    pivot_row: Vec<f64>,
    /// Candidate rows of the ratio test (scratch).
    cands: Vec<usize>,
}

impl Tableau {
    /// Initial basis w = q (B = I).
    fn new(q: &[f64]) -> Self {
        let n = q.len();
        let mut binv = vec![0.0; n * n];
        for i in 0..n {
            binv[i * n + i] = 1.0;
        }
        let mut row_of = vec![NONBASIC; 2 * n + 1];
        for (i, r) in row_of.iter_mut().take(n).enumerate() {
            *r = i;
        }
        Tableau {
            n,
            binv,
            qbar: q.to_vec(),
            basis: (0..n).collect(),
            row_of,
            col: vec![0.0; n],
            col_abs: vec![0.0; n],
            src: vec![0.0; n],
            pivot_row: vec![0.0; n],
            cands: Vec::with_capacity(n),
        }
    }

    /// Sets `col = Binv c` for variable `var`, whose column in `[I, -M, -d]` is `c`.
    fn load_column(&mut self, var: usize, m: MatRef<'_, f64>, d: &[f64]) {
        let n = self.n;
        if var < n {
            for i in 0..n {
                self.col[i] = self.binv[i * n + var];
                self.col_abs[i] = self.col[i].abs();
            }
            return;
        }
        if var < 2 * n {
            for (k, s) in self.src.iter_mut().enumerate() {
                *s = -m[(k, var - n)];
            }
        } else {
            for (s, dk) in self.src.iter_mut().zip(d) {
                *s = -dk;
            }
        }
        for i in 0..n {
            let row = &self.binv[i * n..(i + 1) * n];
            let (mut sum, mut abs) = (0.0, 0.0);
            for (b, s) in row.iter().zip(&self.src) {
                let p = b * s;
                sum += p;
                abs += p.abs();
            }
            self.col[i] = sum;
            self.col_abs[i] = abs;
        }
    }

    /// Lexicographic minimum-ratio test on `col`; `None` means ray termination.
    fn ratio_test(&mut self, pivot_tol: f64) -> Option<usize> {
        let amax = self.col.iter().fold(0.0_f64, |acc, a| acc.max(a.abs()));
        let thresh = pivot_tol * amax;
        self.cands.clear();
        for i in 0..self.n {
            let a = self.col[i];
            if a > thresh && a > CANCEL_TOL * self.col_abs[i] {
                self.cands.push(i);
            }
        }
        if self.cands.is_empty() {
            None
        } else {
            Some(self.lex_select(1.0))
        }
    }

    /// Among `cands`, the row minimising `(qbar_i, binv_i) / (sign col_i)` lexicographically;
    /// the row of `z0` wins any tie on the first component.
    fn lex_select(&mut self, sign: f64) -> usize {
        let n = self.n;
        let z0_row = self.row_of[2 * n];
        keep_lex_min(&mut self.cands, |i| self.qbar[i] / (sign * self.col[i]));
        if self.cands.contains(&z0_row) {
            return z0_row;
        }
        for k in 0..n {
            if self.cands.len() == 1 {
                break;
            }
            keep_lex_min(&mut self.cands, |i| {
                self.binv[i * n + k] / (sign * self.col[i])
            });
        }
        self.cands[0]
    }

    /// Pivots `entering` into row `r` (using the loaded `col`); returns the leaving variable.
    fn pivot(&mut self, r: usize, entering: usize) -> usize {
        let n = self.n;
        let piv = self.col[r];
        let qr = self.qbar[r] / piv;
        self.qbar[r] = qr;
        for x in &mut self.binv[r * n..(r + 1) * n] {
            *x /= piv;
        }
        self.pivot_row
            .copy_from_slice(&self.binv[r * n..(r + 1) * n]);
        for i in 0..n {
            let f = self.col[i];
            if i == r || f == 0.0 {
                continue;
            }
            let (old, upd) = (self.qbar[i], f * qr);
            let new = old - upd;
            self.qbar[i] = if new.abs() <= SNAP_TOL * (old.abs() + upd.abs()) {
                0.0
            } else {
                new
            };
            for (x, p) in self.binv[i * n..(i + 1) * n]
                .iter_mut()
                .zip(&self.pivot_row)
            {
                let upd = f * p;
                let new = *x - upd;
                *x = if new.abs() <= SNAP_TOL * (x.abs() + upd.abs()) {
                    0.0
                } else {
                    new
                };
            }
        }
        let leaving = self.basis[r];
        self.basis[r] = entering;
        self.row_of[entering] = r;
        self.row_of[leaving] = NONBASIC;
        leaving
    }

    /// Basic values recomputed from scratch: solves `B x = q` by LU with partial pivoting,
    /// where B has column `e_j` for basic `w_j`, `-M_j` for basic `z_j` and `-d` for `z0`.
    fn lu_values(&self, m: MatRef<'_, f64>, q: &[f64], d: &[f64]) -> Vec<f64> {
        let n = self.n;
        let b = Mat::from_fn(n, n, |i, r| match self.basis[r] {
            v if v < n => f64::from(u8::from(i == v)),
            v if v < 2 * n => -m[(i, v - n)],
            _ => -d[i],
        });
        let rhs = Mat::from_fn(n, 1, |i, _| q[i]);
        let x = b.partial_piv_lu().solve(&rhs);
        (0..n).map(|r| x[(r, 0)]).collect()
    }

    /// Splits per-row basic values into (z, w), with 0 for nonbasic variables (z0 dropped).
    fn split(&self, values: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = self.n;
        let mut z = vec![0.0; n];
        let mut w = vec![0.0; n];
        for (&v, &x) in self.basis.iter().zip(values) {
            if v < n {
                w[v] = x;
            } else if v < 2 * n {
                z[v - n] = x;
            }
        }
        (z, w)
    }
}
