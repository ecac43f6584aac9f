//! Static condensation onto the contact dofs (docs/method.md section 4).
//!
//! [`Condensation`] factors K0bar_ff = P^T L L^T P once ([`Factor`]) and keeps, for
//! the candidate contact dofs c, the sparse columns Y = L^-1 P E_c (E_c selects the
//! dofs) and the Schur complement S = E_c^T K0bar_ff^-1 E_c = Y^T Y.
//! [`ContactOperator`] is built from it for one set of contact rows B (whose frames
//! may change from step to step): W = B_c S B_c^T (B_c has a few entries per row, so
//! W costs O(n_rows^2)) and its Cholesky factor, at the cost of dense work of the
//! size of the contact set only. The LCP matrix M = A W^-1 G^T of all rows is formed
//! on demand. A time step costs one forward and one back substitution: the forward
//! one gives du^free on the contact dofs (Y^T z, [`Condensation::forward`]), the
//! contact forces correct z by Y B_c^T p ([`ContactOperator::apply_forces`]), and
//! the back one gives the whole corrected increment ([`Condensation::back`]).

use crate::contact::SparseRow;
use crate::fem::assembly::{free_block, SparseMatrix};
use crate::linalg::factor::{Factor, SparseColumns};
use crate::linalg::spare::Spare;
use faer::linalg::solvers::{Llt as DenseLlt, Solve};
use faer::{Mat, MatMut, Side};

/// The least L_ii^2 / W_ii of W's Cholesky factor for which [`Condensation::any_rank_operator`]
/// takes the rows of B as independent (docs/method.md section 5.13). Rows dependent
/// to round-off give 1e-16; rows nearly dependent give small pivots, and the boxed
/// LCP then works with W^-1 of condition number about W_ii / L_ii^2: a rigid box
/// just tipped off one of its two corners by phi (scenes/rigid/tilting_box.toml)
/// has its two tangent rows apart by w phi, and at phi = 1.1e-5 (L_ii^2 / W_ii
/// near 1e-10) the boxed LCP returned a tensile normal force and a penetration of
/// 4e-7 m (measured). Below 1e-8 the step takes the reaction form, which needs no
/// inverse of W, so W^-1 never loses more than 8 of its 16 digits.
pub const DEPENDENT_ROWS: f64 = 1e-8;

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
    factor: Factor,
    /// The candidate free dofs, ascending; column k of `y` and row k of `s` is
    /// `dofs[k]`.
    dofs: Vec<usize>,
    /// Y = L^-1 P E_c (n_free x n_c, sparse: nonzero on the elimination-tree
    /// ancestors of each contact dof only).
    y: SparseColumns,
    /// S = E_c^T K0bar_ff^-1 E_c = Y^T Y (n_c x n_c).
    s: Mat<f64>,
    /// The vector z of the last free increment, after its back substitution: the
    /// next one is formed in it.
    spare_z: Spare<Vec<f64>>,
    /// The vector B_c^T p of the last recovery ([`ContactOperator::apply_forces`]).
    spare_y: Spare<Vec<f64>>,
}

/// A free increment between its forward and its back substitution:
/// z = L^-1 P (Rbar_f - K0bar_fp du_p), in the factor's ordering.
pub struct FreeIncrement {
    z: Vec<f64>,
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
        let factor = Factor::new(k0_ff.as_ref()).map_err(|_| CondenseError::NotPositiveDefinite)?;
        let mut dofs: Vec<usize> = candidates.iter().copied().filter(|&d| d < n_free).collect();
        dofs.sort_unstable();
        dofs.dedup();
        let y = factor.unit_forward_columns(&dofs);
        let s = gram(&y, n_free);
        Ok(Self {
            n_free,
            k0,
            factor,
            dofs,
            y,
            s,
            spare_z: Spare::default(),
            spare_y: Spare::default(),
        })
    }

    /// The factor of K0bar_ff.
    pub fn factor(&self) -> &Factor {
        &self.factor
    }

    /// K0bar_ff, the matrix [`Self::factor`] factors (assembled anew from K0bar).
    pub fn k0_ff(&self) -> SparseMatrix {
        free_block(&self.k0, self.n_free)
    }

    /// The candidate contact dofs (the columns of Y).
    pub fn contact_dofs(&self) -> usize {
        self.dofs.len()
    }

    /// The candidate free dofs, ascending (column k of Y is `candidate_dofs()[k]`).
    pub fn candidate_dofs(&self) -> &[usize] {
        &self.dofs
    }

    /// Stored entries of Y = L^-1 P E_c, the per-step traffic of the contact dofs.
    pub fn contact_columns_nnz(&self) -> usize {
        self.y.nnz()
    }

    /// The first half of step 1 (docs/method.md section 4), the unconstrained
    /// increment K0bar_ff du_f = Rbar_f - K0bar_fp du_p with `du` holding du_p on the
    /// prescribed dofs: the forward substitution z = L^-1 P (Rbar_f - K0bar_fp du_p),
    /// and du^free on the candidate dofs,
    /// du_c = Y_c^T z, written into `du` (the other free entries are NaN until
    /// [`Self::back`]; the prescribed ones hold du_p).
    pub fn forward(&self, rbar: &[f64], du: &mut [f64]) -> FreeIncrement {
        let nf = self.n_free;
        // every entry of z is written by the permutation
        let mut z = self.free_vector();
        self.factor.permute(&rbar[..nf], &mut z);
        let k = self.k0.as_ref();
        let (col_ptr, row_idx, val) = (k.symbolic().col_ptr(), k.symbolic().row_idx(), k.val());
        for (j, &du_p) in du.iter().enumerate().skip(nf).filter(|(_, &d)| d != 0.0) {
            for e in col_ptr[j]..col_ptr[j + 1] {
                if row_idx[e] < nf {
                    z[self.factor.position(row_idx[e])] -= val[e] * du_p;
                }
            }
        }
        self.factor
            .forward(MatMut::from_column_major_slice_mut(&mut z, nf, 1));
        du[..nf].fill(f64::NAN);
        self.y.dots(&z, |k, v| du[self.dofs[k]] = v);
        FreeIncrement { z }
    }

    /// A vector of n_free entries for z: the kept one (of unspecified values) or a
    /// new one of zeros.
    fn free_vector(&self) -> Vec<f64> {
        let nf = self.n_free;
        self.spare_z
            .take()
            .filter(|z| z.len() == nf)
            .unwrap_or_else(|| vec![0.0; nf])
    }

    /// The free increment of a zero right-hand side and zero du_p (z = 0), for a
    /// correction alone.
    pub(crate) fn zero_increment(&self) -> FreeIncrement {
        let mut z = self.free_vector();
        z.fill(0.0);
        FreeIncrement { z }
    }

    /// The second half: the back substitution du_f = P^T L^-T z (docs/method.md
    /// section 4, recovery: with z corrected by the contact forces, du_f =
    /// du_f^free - X B^T p in one solve).
    pub fn back(&self, inc: FreeIncrement, du: &mut [f64]) {
        let nf = self.n_free;
        let mut z = inc.z;
        self.factor
            .back(MatMut::from_column_major_slice_mut(&mut z, nf, 1));
        self.factor.unpermute(&z, &mut du[..nf]);
        self.spare_z.put(z);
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
    /// W + compliance I in place of W (docs/method.md section 4, p_k =
    /// (W + E^-1 I)^-1 (B du_free + delta_hat - G^T lambda); docs/penalty.md).
    /// A zero compliance is the hard (PQP) constraint.
    pub(crate) fn penalty_operator(
        &self,
        rows: Vec<SparseRow>,
        a: Mat<f64>,
        g: Mat<f64>,
        compliance: f64,
    ) -> Result<ContactOperator, CondenseError> {
        self.build_operator(rows, a, g, compliance, false)
    }

    /// The operator of the hard constraint whatever the rank of B: if its rows are
    /// linearly dependent (W singular), W is kept unfactored and the operator
    /// [`ContactOperator::is_dependent`], for the LCP in the reaction form
    /// (docs/method.md section 5.13, `crate::contact::reaction`).
    pub fn any_rank_operator(
        &self,
        rows: Vec<SparseRow>,
        a: Mat<f64>,
        g: Mat<f64>,
    ) -> ContactOperator {
        self.build_operator(rows, a, g, 0.0, true)
            .expect("dependent rows are accepted")
    }

    /// W = B_c S B_c^T (+ compliance I) and its Cholesky factor; dependent rows are
    /// an error unless `any_rank`, which leaves W unfactored instead.
    fn build_operator(
        &self,
        rows: Vec<SparseRow>,
        a: Mat<f64>,
        g: Mat<f64>,
        compliance: f64,
        any_rank: bool,
    ) -> Result<ContactOperator, CondenseError> {
        let nr = rows.len();
        // B on the candidate dofs, sparse: a contact row touches a few dofs only
        let b: Vec<Vec<(usize, f64)>> = rows
            .iter()
            .map(|row| {
                (row.iter())
                    .filter(|&&(dof, _)| dof < self.n_free)
                    .map(|&(dof, coef)| {
                        let k = self.dofs.binary_search(&dof).expect("a candidate dof");
                        (k, coef)
                    })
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
        // L_ii^2 / W_ii is the part of row i independent of rows < i (in the W
        // metric): below 1e-12 the rows are dependent to round-off; where the
        // reaction form can take the step, below DEPENDENT_ROWS already
        let least = if any_rank { DEPENDENT_ROWS } else { 1e-12 };
        let independent = |llt: &DenseLlt<f64>| {
            let l = llt.L();
            (0..nr).all(|i| l[(i, i)] * l[(i, i)] >= least * w[(i, i)]) && l.is_all_finite()
        };
        let llt = if nr == 0 {
            None
        } else {
            match w.llt(Side::Lower) {
                Ok(llt) if independent(&llt) => Some(llt),
                _ if any_rank => None,
                _ => return Err(CondenseError::DependentContactRows),
            }
        };
        Ok(ContactOperator {
            dependent: nr > 0 && llt.is_none(),
            rows,
            b,
            w,
            llt,
            a,
            g,
        })
    }

    /// z -= Y y for y over the candidate dofs (the recovery's correction for
    /// E_c y = B_c^T p), from the columns of Y where y is nonzero only.
    fn subtract_y(&self, y: &[f64], inc: &mut FreeIncrement) {
        self.y.subtract(y, &mut inc.z);
    }
}

/// G = Y^T Y for sparse columns of length `n` (dense, symmetric): column k
/// scattered into a dense vector, G_kl for l <= k its dot product with column l
/// (`SparseColumns::dots_before`, in each column's order).
fn gram(y: &SparseColumns, n: usize) -> Mat<f64> {
    let nc = y.ncols();
    let mut g = Mat::zeros(nc, nc);
    let mut dense = vec![0.0; n];
    for k in 0..nc {
        y.entries(k).for_each(|(i, v)| dense[i] = v);
        y.dots_before(k + 1, &dense, |l, d| {
            g[(k, l)] = d;
            g[(l, k)] = d;
        });
        y.entries(k).for_each(|(i, _)| dense[i] = 0.0);
    }
    g
}

/// W and its Cholesky factor for one set of contact rows (docs/method.md section 4).
#[derive(Clone)]
pub struct ContactOperator {
    /// B over all numbered dofs, one row per contact row.
    rows: Vec<SparseRow>,
    /// B on the candidate dofs: (position in the candidates, coefficient) per row.
    b: Vec<Vec<(usize, f64)>>,
    /// The Delassus operator W = B_c S B_c^T (n_rows x n_rows).
    w: Mat<f64>,
    /// W = L L^T (`None` without rows, or with dependent rows).
    llt: Option<DenseLlt<f64>>,
    /// The rows of B are linearly dependent (W singular, not factored): the LCP is
    /// solved in the reaction form (docs/method.md section 5.13).
    dependent: bool,
    /// A and G, block diagonal (n_lambda x n_rows).
    a: Mat<f64>,
    g: Mat<f64>,
}

impl ContactOperator {
    /// The LCP matrix M = A W^-1 G^T (docs/method.md section 4, boxed equation),
    /// formed on demand (n_lambda x n_lambda).
    pub fn lcp_matrix(&self) -> Mat<f64> {
        &self.a * self.w_inv_times(self.g.transpose())
    }

    /// W^-1 y (empty without rows).
    ///
    /// # Panics
    /// If the rows are dependent: W has no inverse ([`Self::is_dependent`]).
    fn w_inv_times(&self, y: faer::MatRef<'_, f64>) -> Mat<f64> {
        assert!(!self.dependent, "W^-1 of dependent contact rows");
        match &self.llt {
            Some(llt) => llt.solve(y),
            None => y.to_owned(),
        }
    }

    /// Whether the rows of B are linearly dependent, so that W is singular and the
    /// boxed LCP of section 4 (M = A W^-1 G^T) does not exist: the step's LCP is then
    /// solved in the reaction form ([`crate::contact::reaction`]).
    pub fn is_dependent(&self) -> bool {
        self.dependent
    }

    /// The Delassus operator W = B_c S B_c^T (docs/method.md section 4).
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
    /// s = B du + delta_hat (docs/method.md section 1, contact "strain" of eq. 9).
    pub fn contact_strain(&self, du: &[f64], delta_hat: &[f64]) -> Vec<f64> {
        let mut s = Vec::with_capacity(self.rows.len());
        self.contact_strain_into(du, delta_hat, &mut s);
        s
    }

    /// [`Self::contact_strain`] written into `s` (its previous entries dropped).
    pub(crate) fn contact_strain_into(&self, du: &[f64], delta_hat: &[f64], s: &mut Vec<f64>) {
        s.clear();
        s.extend(
            (self.rows.iter().zip(delta_hat))
                .map(|(row, d)| d + row.iter().map(|&(i, c)| c * du[i]).sum::<f64>()),
        );
    }

    /// q = -A W^-1 s_free (docs/method.md section 4, boxed equation).
    pub(crate) fn lcp_vector(&self, s_free: &[f64]) -> Vec<f64> {
        let q = -(&self.a * self.w_inv_times(col(s_free).as_ref()));
        (0..q.nrows()).map(|i| q[(i, 0)]).collect()
    }

    /// Contact forces p = W^-1 (s_free - G^T lambda), and the corrected increment
    /// du_f = du_f^free - X B_c^T p (docs/method.md section 4, recovery), from the
    /// free increment `inc` of `du` ([`Condensation::forward`]), whose back
    /// substitution it completes.
    pub fn recover(
        &self,
        condensation: &Condensation,
        mut inc: FreeIncrement,
        s_free: &[f64],
        lambda: &[f64],
        du: &mut [f64],
    ) -> Vec<f64> {
        let p = self.forces(s_free, lambda);
        self.apply_forces(condensation, &p, &mut inc);
        condensation.back(inc, du);
        p
    }

    /// Contact forces p = W^-1 (s_free - G^T lambda) (docs/method.md section 4).
    pub fn forces(&self, s_free: &[f64], lambda: &[f64]) -> Vec<f64> {
        let rhs = col(s_free) - self.g.transpose() * col(lambda);
        let p = self.w_inv_times(rhs.as_ref());
        (0..p.nrows()).map(|i| p[(i, 0)]).collect()
    }

    /// The recovery's correction for the contact forces `p` before the back
    /// substitution: z -= Y B_c^T p, since du_f = K0bar_ff^-1 (Rbar_f - B_f^T p)
    /// (docs/method.md section 4, recovery); the columns of Y under the rows with
    /// p != 0 only.
    pub fn apply_forces(&self, condensation: &Condensation, p: &[f64], inc: &mut FreeIncrement) {
        let mut y = condensation.spare_y.take().unwrap_or_default();
        y.clear();
        y.resize(condensation.s.nrows(), 0.0);
        for (row, &pr) in self.b.iter().zip(p).filter(|(_, &pr)| pr != 0.0) {
            for &(k, coef) in row {
                y[k] += coef * pr;
            }
        }
        condensation.subtract_y(&y, inc);
        condensation.spare_y.put(y);
    }
}

fn col(v: &[f64]) -> Mat<f64> {
    Mat::from_fn(v.len(), 1, |i, _| v[i])
}
