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

/// A square matrix of the model (M, C or K): its compressed columns, which it
/// dereferences to, and the form its product [`mul_add`] takes, decided once when the
/// matrix is built: three dense diagonals when every entry has |i - j| <= 1 (the 1-D
/// bars, one or several), the compressed columns otherwise.
#[derive(Debug, Clone)]
pub struct ModelMatrix {
    columns: SparseMatrix,
    tridiagonal: Option<Tridiagonal>,
}

impl ModelMatrix {
    /// The matrix `columns` and its product form.
    pub fn new(columns: SparseMatrix) -> Self {
        let tridiagonal = Tridiagonal::of(columns.as_ref());
        ModelMatrix {
            columns,
            tridiagonal,
        }
    }

    /// The compressed columns.
    pub fn columns(&self) -> &SparseMatrix {
        &self.columns
    }

    /// Whether [`mul_add`] runs by three dense diagonals (else by the compressed
    /// columns).
    pub fn is_tridiagonal(&self) -> bool {
        self.tridiagonal.is_some()
    }
}

impl From<SparseMatrix> for ModelMatrix {
    fn from(columns: SparseMatrix) -> Self {
        ModelMatrix::new(columns)
    }
}

impl std::ops::Deref for ModelMatrix {
    type Target = SparseMatrix;

    fn deref(&self) -> &SparseMatrix {
        &self.columns
    }
}

/// `y += alpha * A x`: the scatter over A's compressed columns (column after column in
/// increasing j, those with x_j != 0, y_i += a_ij (alpha x_j) in the column's stored
/// order) or, for a [`ModelMatrix::is_tridiagonal`] matrix, the same floating-point
/// operations on each y_i in the same order, row by row over the three diagonals:
/// the same result to the bit.
pub fn mul_add(a: &ModelMatrix, x: &[f64], alpha: f64, y: &mut [f64]) {
    match &a.tridiagonal {
        Some(t) => t.mul_add(x, alpha, y),
        None => mul_add_columns(a.columns.as_ref(), x, alpha, y),
    }
}

/// `y += alpha * A x` for a compressed-column matrix: column after column in
/// increasing j, those with x_j != 0, y_i += a_ij (alpha x_j) in the column's stored
/// order.
fn mul_add_columns(a: SparseColMatRef<'_, usize, f64>, x: &[f64], alpha: f64, y: &mut [f64]) {
    assert_eq!(x.len(), a.ncols(), "x has one entry per column");
    assert_eq!(y.len(), a.nrows(), "y has one entry per row");
    let sym = a.symbolic();
    let (row_idx, val) = (sym.row_idx(), a.val());
    for (j, &xj) in x.iter().enumerate() {
        if xj == 0.0 {
            continue;
        }
        let s = alpha * xj;
        // SAFETY: faer's invariants of a `SparseColMatRef` (its type-level
        // documentation, checked by its safe constructors): `col_ptr` has ncols + 1
        // entries, non-decreasing, so that `col_range(j)` lies in `row_idx` for every
        // j < ncols (and j < x.len() == ncols); `val` has `row_idx`'s length (asserted
        // by `SparseColMatRef::new`); the row indices of a column's range are below
        // nrows == y.len().
        unsafe {
            for k in sym.col_range_unchecked(j) {
                *y.get_unchecked_mut(*row_idx.get_unchecked(k)) += *val.get_unchecked(k) * s;
            }
        }
    }
}

/// The three diagonals of a square matrix whose entries all have |i - j| <= 1, by
/// rows: row i's entries in increasing column are a_i,i-1 (`lower[i]`), a_ii (`main[i]`)
/// and a_i,i+1 (`upper[i]`). An entry absent from the compressed columns (the coupling
/// of two bars, a massless node's mass) is absent here too: its mask is clear and its
/// term skipped, as the scatter skips it (adding a 0.0 would turn y_i = -0 into +0, or
/// add 0 * inf = NaN).
#[derive(Debug, Clone)]
struct Tridiagonal {
    lower: Diagonal,
    main: Diagonal,
    upper: Diagonal,
}

/// One diagonal by rows: the values (0.0 where absent) and a mask per row, all ones
/// where the entry is stored, zero where absent.
#[derive(Debug, Clone)]
struct Diagonal {
    value: Vec<f64>,
    present: Vec<u64>,
}

impl Diagonal {
    fn absent(n: usize) -> Self {
        Diagonal {
            value: vec![0.0; n],
            present: vec![0; n],
        }
    }

    /// The values and masks of rows 1 to m.
    fn rows(&self, m: usize) -> (&[f64], &[u64]) {
        (&self.value[1..][..m], &self.present[1..][..m])
    }
}

impl Tridiagonal {
    /// The diagonals of `a` if it is square, has an entry, every entry has
    /// |i - j| <= 1 and none is stored twice; else `None`.
    fn of(a: SparseColMatRef<'_, usize, f64>) -> Option<Self> {
        let n = a.ncols();
        if a.nrows() != n || a.val().is_empty() {
            return None;
        }
        let mut t = Tridiagonal {
            lower: Diagonal::absent(n),
            main: Diagonal::absent(n),
            upper: Diagonal::absent(n),
        };
        for j in 0..n {
            for (&i, &v) in a
                .symbolic()
                .row_idx_of_col_raw(j)
                .iter()
                .zip(a.val_of_col(j))
            {
                let diagonal = match (i + 1).checked_sub(j)? {
                    0 => &mut t.upper,
                    1 => &mut t.main,
                    2 => &mut t.lower,
                    _ => return None,
                };
                if diagonal.present[i] != 0 {
                    return None;
                }
                diagonal.value[i] = v;
                diagonal.present[i] = u64::MAX;
            }
        }
        Some(t)
    }

    /// `y += alpha * A x` row by row: y_i receives its terms a_ij (alpha x_j) in
    /// increasing j, those of stored entries with x_j != 0, the same floating-point
    /// operations in the same order as [`mul_add_columns`]'s scatter on y_i (which
    /// reaches row i from columns i - 1, i and i + 1 in that order). The interior rows
    /// run without branches so that the loop vectorises.
    fn mul_add(&self, x: &[f64], alpha: f64, y: &mut [f64]) {
        let n = self.main.value.len();
        assert_eq!(x.len(), n, "x has one entry per column");
        assert_eq!(y.len(), n, "y has one entry per row");
        let term = |d: &Diagonal, i: usize, yi: f64, xj: f64| {
            masked_term(yi, d.value[i], d.present[i], xj, alpha)
        };
        if n == 1 {
            y[0] = term(&self.main, 0, y[0], x[0]);
            return;
        }
        let last = n - 1;
        y[0] = term(&self.upper, 0, term(&self.main, 0, y[0], x[0]), x[1]);
        // rows 1..last, every slice of length m so that the loop has no bounds check
        let m = last - 1;
        let (lower, main, upper) = (self.lower.rows(m), self.main.rows(m), self.upper.rows(m));
        let (before, at, after) = (&x[..m], &x[1..][..m], &x[2..][..m]);
        let interior = Interior {
            rows: &mut y[1..][..m],
            diagonals: [lower, main, upper],
            x: [before, at, after],
            alpha,
        };
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (detected just above), the one requirement of
            // `interior_avx`'s target feature
            unsafe { interior_avx(interior) };
        } else {
            interior.run();
        }
        #[cfg(not(target_arch = "x86_64"))]
        interior.run();
        y[last] = term(
            &self.main,
            last,
            term(&self.lower, last, y[last], x[last - 1]),
            x[last],
        );
    }
}

/// The interior rows 1..n-1 of [`Tridiagonal::mul_add`], every slice cut to their
/// number (so that the loop has no bounds check): the three diagonals' values and masks of
/// those rows, and x at the columns before, at and after each.
struct Interior<'a> {
    rows: &'a mut [f64],
    diagonals: [(&'a [f64], &'a [u64]); 3],
    x: [&'a [f64]; 3],
    alpha: f64,
}

impl Interior<'_> {
    /// Each row's three terms in increasing column, by [`masked_term`].
    #[inline(always)]
    fn run(self) {
        let m = self.rows.len();
        let [lower, main, upper] = self.diagonals.map(|(v, p)| (&v[..m], &p[..m]));
        let [before, at, after] = self.x.map(|x| &x[..m]);
        let alpha = self.alpha;
        for (r, y) in self.rows.iter_mut().enumerate() {
            let yi = masked_term(*y, lower.0[r], lower.1[r], before[r], alpha);
            let yi = masked_term(yi, main.0[r], main.1[r], at[r], alpha);
            *y = masked_term(yi, upper.0[r], upper.1[r], after[r], alpha);
        }
    }
}

/// [`Interior::run`] compiled for AVX (four lanes where SSE2 has two): the same
/// operations, each rounded on its own (Rust fuses no multiply and add, and AVX
/// without FMA has no fused instruction), so the same results to the bit; only a NaN
/// result's sign may differ, which Rust leaves unspecified (the compiler swaps an
/// addition's operands, and x86 returns the first operand's NaN when both are NaN).
///
/// # Safety
/// The CPU must support AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn interior_avx(interior: Interior<'_>) {
    interior.run();
}

/// y + v (alpha x) where `present` is all ones and x != 0, else y (to the bit): the
/// scatter's y_i += a_ij (alpha x_j) or its skip, by a select rather than a branch.
#[inline(always)]
fn masked_term(y: f64, v: f64, present: u64, x: f64, alpha: f64) -> f64 {
    let keep = present & u64::from(x != 0.0).wrapping_neg();
    let sum = y + v * (alpha * x);
    f64::from_bits((sum.to_bits() & keep) | (y.to_bits() & !keep))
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
