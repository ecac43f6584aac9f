//! Global sparse assembly from local matrices (local/global split), and the few
//! sparse kernels the time loop needs (products, quadratic forms, blocks, sums).

use crate::fem::element::LocalMatrix;
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};

/// Sparse matrix type used throughout: compressed columns, `usize` indices.
pub type SparseMatrix = SparseColMat<usize, f64>;

/// Collects `(row, col, value)` entries; duplicates are summed on [`Self::build`].
#[derive(Debug, Clone, Default)]
pub struct TripletAssembler {
    entries: Vec<Triplet<usize, usize, f64>>,
}

impl TripletAssembler {
    /// Adds `local` at the global dofs `dofs` (one per local row); `None` entries
    /// are fixed dofs and are skipped.
    pub(crate) fn add_local(&mut self, dofs: &[Option<usize>], local: &LocalMatrix) {
        assert_eq!(dofs.len(), local.n, "one global dof per local row");
        for (i, gi) in dofs.iter().enumerate() {
            let Some(gi) = *gi else { continue };
            for (j, gj) in dofs.iter().enumerate() {
                let Some(gj) = *gj else { continue };
                let v = local.get(i, j);
                if v != 0.0 {
                    self.entries.push(Triplet::new(gi, gj, v));
                }
            }
        }
    }

    /// Adds one entry.
    pub fn add(&mut self, row: usize, col: usize, value: f64) {
        if value != 0.0 {
            self.entries.push(Triplet::new(row, col, value));
        }
    }

    /// The entries collected so far (duplicates not yet summed).
    pub fn entries(&self) -> &[Triplet<usize, usize, f64>] {
        &self.entries
    }

    /// Assembles an `n x n` sparse matrix.
    pub fn build(&self, n: usize) -> SparseMatrix {
        SparseColMat::try_new_from_triplets(n, n, &self.entries)
            .expect("assembled indices are in range")
    }
}

/// `y += alpha * A x` for a compressed-column matrix.
pub fn mul_add(a: SparseColMatRef<'_, usize, f64>, x: &[f64], alpha: f64, y: &mut [f64]) {
    let sym = a.symbolic();
    let (col_ptr, row_idx, val) = (sym.col_ptr(), sym.row_idx(), a.val());
    debug_assert!(sym.col_nnz().is_none(), "matrices are built compact");
    for (j, &xj) in x.iter().enumerate() {
        if xj == 0.0 {
            continue;
        }
        let s = alpha * xj;
        let range = col_ptr[j]..col_ptr[j + 1];
        for (&i, &v) in row_idx[range.clone()].iter().zip(&val[range]) {
            y[i] += v * s;
        }
    }
}

/// Row `i` of the symmetric `a` (its column `i`) times `x`.
pub(crate) fn row_dot(a: SparseColMatRef<'_, usize, f64>, i: usize, x: &[f64]) -> f64 {
    let range = a.symbolic().col_ptr()[i]..a.symbolic().col_ptr()[i + 1];
    (a.symbolic().row_idx()[range.clone()]
        .iter()
        .zip(&a.val()[range]))
    .map(|(&j, &v)| v * x[j])
    .sum()
}

/// The diagonal of the leading `n` x `n` block of `a` if that block has no nonzero
/// off-diagonal entry (a lumped mass), else `None`.
pub(crate) fn diagonal_block(a: SparseColMatRef<'_, usize, f64>, n: usize) -> Option<Vec<f64>> {
    let sym = a.symbolic();
    let (col_ptr, row_idx, val) = (sym.col_ptr(), sym.row_idx(), a.val());
    let mut d = vec![0.0; n];
    for (j, dj) in d.iter_mut().enumerate() {
        for k in col_ptr[j]..col_ptr[j + 1] {
            let i = row_idx[k];
            if i == j {
                *dj += val[k];
            } else if i < n && val[k] != 0.0 {
                return None;
            }
        }
    }
    Some(d)
}

/// Quadratic form `x^T A x / 2` (kinetic or strain energy).
pub fn half_quadratic_form(a: SparseColMatRef<'_, usize, f64>, x: &[f64]) -> f64 {
    let sym = a.symbolic();
    let (col_ptr, row_idx, val) = (sym.col_ptr(), sym.row_idx(), a.val());
    let column = |j: usize| -> f64 {
        let range = col_ptr[j]..col_ptr[j + 1];
        (row_idx[range.clone()].iter().zip(&val[range]))
            .map(|(&i, &v)| v * x[i])
            .sum()
    };
    0.5 * (x.iter().enumerate())
        .filter(|&(_, &xj)| xj != 0.0)
        .map(|(j, &xj)| xj * column(j))
        .sum::<f64>()
}

/// The free-free block `A[..n, ..n]` of a square sparse matrix.
pub(crate) fn free_block(a: &SparseMatrix, n: usize) -> SparseMatrix {
    let s = a.symbolic();
    let mut t = Vec::new();
    for j in 0..n {
        for k in s.col_ptr()[j]..s.col_ptr()[j + 1] {
            let i = s.row_idx()[k];
            if i < n {
                t.push(Triplet::new(i, j, a.val()[k]));
            }
        }
    }
    SparseColMat::try_new_from_triplets(n, n, &t).expect("indices in range")
}

/// Sum of scaled sparse matrices of size `n`: sum of coef * A over `terms`.
pub(crate) fn combine(terms: &[(&SparseMatrix, f64)], n: usize) -> SparseMatrix {
    let mut out = TripletAssembler::default();
    for (matrix, coef) in terms {
        for (j, col) in column_entries(matrix) {
            for (i, v) in col {
                out.add(i, j, coef * v);
            }
        }
    }
    out.build(n)
}

/// Columns of a compressed-column matrix as `(col, [(row, value)])`.
pub(crate) fn column_entries(
    a: &SparseMatrix,
) -> impl Iterator<Item = (usize, Vec<(usize, f64)>)> + '_ {
    let s = a.symbolic();
    (0..a.ncols()).map(move |j| {
        let range = s.col_ptr()[j]..s.col_ptr()[j + 1];
        (j, range.map(|k| (s.row_idx()[k], a.val()[k])).collect())
    })
}
