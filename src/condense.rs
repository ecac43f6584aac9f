//! Static condensation onto the contact dofs (pqp-method.md section 4).
//!
//! [`Condensation`] factors K0bar once and keeps its Schur complement on the
//! candidate contact dofs c: X = K0bar_ff^-1 E_c and S = E_c^T X (E_c selects the
//! dofs). [`ContactOperator`] is built from it for one set of contact rows B (whose
//! frames may change from step to step): W = B_c S B_c^T (B_c has a few entries per
//! row, so W costs O(n_rows^2)) and its Cholesky factor, at the cost of dense work of
//! the size of the contact set only. The LCP matrix M = A W^-1 G^T of all rows is
//! formed on demand; the time step solves the LCP of the contacts that carry force
//! ([`crate::contact_lcp`]) and recovers du from the columns of X under them.

use crate::assembly::{free_block, mul_add, SparseMatrix};
use crate::contact::SparseRow;
use faer::linalg::solvers::{Llt as DenseLlt, Solve};
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::{Mat, MatMut, Side};
use std::collections::HashMap;

/// Why a condensation could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum CondenseError {
    /// K0bar (free-free block) is not positive definite.
    NotPositiveDefinite,
    /// W is singular: the rows of B are linearly dependent on the free dofs.
    DependentContactRows,
}

/// The factored effective stiffness and its Schur complement on the candidate
/// contact dofs.
#[derive(Clone)]
pub struct Condensation {
    n_free: usize,
    /// Full K0bar over all numbered dofs (its free-prescribed block moves prescribed
    /// increments to the right-hand side).
    k0: SparseMatrix,
    factor: Llt<usize, f64>,
    /// Position of each candidate free dof in `x` and `s`.
    index: HashMap<usize, usize>,
    /// X = K0bar_ff^-1 E_c (n_free x n_c).
    x: Mat<f64>,
    /// S = E_c^T K0bar_ff^-1 E_c (n_c x n_c).
    s: Mat<f64>,
}

impl Condensation {
    /// Factors the free-free block of `k0` (K0bar = c_m M + c_c C + K, or M for the
    /// contact-stabilised predictor) and condenses it onto `candidates`, the free
    /// dofs any contact row may touch.
    pub fn new(
        k0: SparseMatrix,
        n_free: usize,
        candidates: &[usize],
    ) -> Result<Self, CondenseError> {
        let k0_ff = free_block(&k0, n_free);
        let symbolic = SymbolicLlt::try_new(k0_ff.symbolic(), Side::Lower)
            .map_err(|_| CondenseError::NotPositiveDefinite)?;
        let factor = Llt::try_new_with_symbolic(symbolic, k0_ff.as_ref(), Side::Lower)
            .map_err(|_| CondenseError::NotPositiveDefinite)?;
        let mut dofs: Vec<usize> = candidates.iter().copied().filter(|&d| d < n_free).collect();
        dofs.sort_unstable();
        dofs.dedup();
        let nc = dofs.len();
        let mut x = Mat::<f64>::zeros(n_free, nc);
        for (k, &d) in dofs.iter().enumerate() {
            x[(d, k)] = 1.0;
        }
        factor.solve_in_place(x.as_mut());
        let s = Mat::from_fn(nc, nc, |i, j| 0.5 * (x[(dofs[i], j)] + x[(dofs[j], i)]));
        let index = dofs.iter().enumerate().map(|(k, &d)| (d, k)).collect();
        Ok(Self {
            n_free,
            k0,
            factor,
            index,
            x,
            s,
        })
    }

    /// Unconstrained increment on the free dofs, pqp-method.md section 4 step 1:
    /// K0bar_ff du_f = Rbar_f - K0bar_fp du_p, with `du` holding du_p on the
    /// prescribed dofs; writes du_f into `du[..n_free]`.
    pub fn free_increment(&self, rbar: &[f64], du: &mut [f64]) {
        let nf = self.n_free;
        if du.len() > nf {
            let mut rhs = rbar.to_vec();
            let mut du_p = du.to_vec();
            du_p[..nf].fill(0.0);
            mul_add(self.k0.as_ref(), &du_p, -1.0, &mut rhs);
            du[..nf].copy_from_slice(&rhs[..nf]);
        } else {
            du[..nf].copy_from_slice(&rbar[..nf]);
        }
        self.factor
            .solve_in_place(MatMut::from_column_major_slice_mut(&mut du[..nf], nf, 1));
    }

    /// The operator of the contact rows `rows` (over all numbered dofs; their free
    /// dofs must be candidates) with law blocks `a`, `g` (n_lambda x n_rows).
    pub fn operator(
        &self,
        rows: Vec<SparseRow>,
        a: Mat<f64>,
        g: Mat<f64>,
    ) -> Result<ContactOperator, CondenseError> {
        self.penalty_operator(rows, a, g, 0.0)
    }

    /// The operator of penalty contact with stiffness 1/`compliance` per row:
    /// W + compliance I in place of W (pqp-method.md section 4, p_k =
    /// (W + E^-1 I)^-1 (B du_free + delta_hat - G^T lambda); docs/penalty.md).
    /// A zero compliance is the hard (PQP) constraint.
    pub fn penalty_operator(
        &self,
        rows: Vec<SparseRow>,
        a: Mat<f64>,
        g: Mat<f64>,
        compliance: f64,
    ) -> Result<ContactOperator, CondenseError> {
        let nr = rows.len();
        // B on the candidate dofs, sparse: a contact row touches a few dofs only
        let b: Vec<Vec<(usize, f64)>> = rows
            .iter()
            .map(|row| {
                (row.iter())
                    .filter(|&&(dof, _)| dof < self.n_free)
                    .map(|&(dof, coef)| (self.index[&dof], coef))
                    .collect()
            })
            .collect();
        let w_ij = |bi: &[(usize, f64)], bj: &[(usize, f64)]| -> f64 {
            bi.iter()
                .map(|&(k, ck)| ck * bj.iter().map(|&(l, cl)| cl * self.s[(k, l)]).sum::<f64>())
                .sum()
        };
        let w = Mat::from_fn(nr, nr, |i, j| w_ij(&b[i], &b[j]));
        // symmetrise against round-off before the dense Cholesky
        // (penalty: plus the compliance on the diagonal)
        let w = Mat::from_fn(nr, nr, |i, j| {
            0.5 * (w[(i, j)] + w[(j, i)]) + if i == j { compliance } else { 0.0 }
        });
        let llt = if nr == 0 {
            None
        } else {
            let llt = w
                .llt(Side::Lower)
                .map_err(|_| CondenseError::DependentContactRows)?;
            // L_ii^2 / W_ii is the part of row i independent of rows < i (in the
            // W metric): below 1e-12 the rows are dependent to round-off.
            let l = llt.L();
            if (0..nr).any(|i| l[(i, i)] * l[(i, i)] < 1e-12 * w[(i, i)]) || !l.is_all_finite() {
                return Err(CondenseError::DependentContactRows);
            }
            Some(llt)
        };
        Ok(ContactOperator {
            rows,
            b,
            w,
            llt,
            a,
            g,
        })
    }

    /// du_f -= X y for y over the candidate dofs (the recovery's X B_c^T p), from
    /// the columns of X where y is nonzero only.
    fn subtract_x(&self, y: &[f64], du: &mut [f64]) {
        let du = &mut du[..self.n_free];
        for (k, &yk) in y.iter().enumerate().filter(|(_, &yk)| yk != 0.0) {
            let xk = self.x.col(k).try_as_col_major().expect("contiguous column");
            for (d, x) in du.iter_mut().zip(xk.as_slice()) {
                *d -= x * yk;
            }
        }
    }
}

/// W and its Cholesky factor for one set of contact rows (pqp-method.md section 4).
#[derive(Clone)]
pub struct ContactOperator {
    /// B over all numbered dofs, one row per contact row.
    rows: Vec<SparseRow>,
    /// B on the candidate dofs: (position in X, coefficient) per row.
    b: Vec<Vec<(usize, f64)>>,
    /// The Delassus operator W = B_c S B_c^T (n_rows x n_rows).
    w: Mat<f64>,
    /// W = L L^T (`None` without rows).
    llt: Option<DenseLlt<f64>>,
    /// A and G, block diagonal (n_lambda x n_rows).
    a: Mat<f64>,
    g: Mat<f64>,
}

impl ContactOperator {
    /// The LCP matrix M = A W^-1 G^T (pqp-method.md section 4, boxed equation),
    /// formed on demand (n_lambda x n_lambda).
    pub fn lcp_matrix(&self) -> Mat<f64> {
        &self.a * self.w_inv_times(self.g.transpose())
    }

    /// W^-1 y (empty without rows).
    fn w_inv_times(&self, y: faer::MatRef<'_, f64>) -> Mat<f64> {
        match &self.llt {
            Some(llt) => llt.solve(y),
            None => y.to_owned(),
        }
    }

    /// The Delassus operator W = B_c S B_c^T (pqp-method.md section 4).
    pub fn delassus(&self) -> faer::MatRef<'_, f64> {
        self.w.as_ref()
    }

    /// The law blocks (A, G), block diagonal over the contacts.
    pub fn law(&self) -> (faer::MatRef<'_, f64>, faer::MatRef<'_, f64>) {
        (self.a.as_ref(), self.g.as_ref())
    }

    pub fn n_rows(&self) -> usize {
        self.rows.len()
    }

    /// The rows of B this operator was built for.
    pub fn rows(&self) -> &[SparseRow] {
        &self.rows
    }

    /// Relative displacement of the contact rows for an increment:
    /// s = B du + delta_hat (pqp-method.md section 1, contact "strain" of eq. 9).
    pub fn contact_strain(&self, du: &[f64], delta_hat: &[f64]) -> Vec<f64> {
        self.rows
            .iter()
            .zip(delta_hat)
            .map(|(row, d)| d + row.iter().map(|&(i, c)| c * du[i]).sum::<f64>())
            .collect()
    }

    /// q = -A W^-1 s_free (pqp-method.md section 4, boxed equation).
    pub fn lcp_vector(&self, s_free: &[f64]) -> Vec<f64> {
        let q = -(&self.a * self.w_inv_times(col(s_free).as_ref()));
        (0..q.nrows()).map(|i| q[(i, 0)]).collect()
    }

    /// Contact forces p = W^-1 (s_free - G^T lambda), and the corrected increment
    /// du_f = du_f^free - X B_c^T p (pqp-method.md section 4, recovery).
    pub fn recover(
        &self,
        condensation: &Condensation,
        s_free: &[f64],
        lambda: &[f64],
        du: &mut [f64],
    ) -> Vec<f64> {
        let p = self.forces(s_free, lambda);
        self.apply_forces(condensation, &p, du);
        p
    }

    /// Contact forces p = W^-1 (s_free - G^T lambda) (pqp-method.md section 4).
    pub fn forces(&self, s_free: &[f64], lambda: &[f64]) -> Vec<f64> {
        let rhs = col(s_free) - self.g.transpose() * col(lambda);
        let p = self.w_inv_times(rhs.as_ref());
        (0..p.nrows()).map(|i| p[(i, 0)]).collect()
    }

    /// du_f -= X B_c^T p for the contact forces `p` (pqp-method.md section 4,
    /// recovery), at the cost of the columns of X under the rows with p != 0.
    pub fn apply_forces(&self, condensation: &Condensation, p: &[f64], du: &mut [f64]) {
        let mut y = vec![0.0; condensation.s.nrows()];
        for (row, &pr) in self.b.iter().zip(p).filter(|(_, &pr)| pr != 0.0) {
            for &(k, coef) in row {
                y[k] += coef * pr;
            }
        }
        condensation.subtract_x(&y, du);
    }
}

fn col(v: &[f64]) -> Mat<f64> {
    Mat::from_fn(v.len(), 1, |i, _| v[i])
}
