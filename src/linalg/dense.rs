//! Plain loops over the small dense matrices of the contact LCP (W_CC^-1, M_JJ^-1):
//! products into kept vectors, so that a steady step allocates none (a faer product
//! allocates its result each call), and the blocks of the bordering formulas.

use faer::{Mat, MatRef};

/// y = h x in plain loops over h's columns, into `y` (its previous entries dropped).
pub(crate) fn times_into(h: MatRef<'_, f64>, x: &[f64], y: &mut Vec<f64>) {
    y.clear();
    y.resize(h.nrows(), 0.0);
    for (j, &xj) in x.iter().enumerate() {
        for (yi, hij) in y.iter_mut().zip(column(h, j)) {
            *yi += hij * xj;
        }
    }
}

/// Column j of a matrix whose columns are contiguous (a [`faer::Mat`] or a view of
/// one).
///
/// # Panics
/// If column j is not contiguous.
pub(crate) fn column(x: MatRef<'_, f64>, j: usize) -> &[f64] {
    (x.col(j).try_as_col_major())
        .expect("contiguous column")
        .as_slice()
}

/// The block X_IJ for the rows `rows` and columns `cols`, column by column (a copy:
/// the same matrix, laid out as [`Mat::from_fn`] lays it out, as entry by entry).
pub(crate) fn gather(x: MatRef<'_, f64>, rows: &[usize], cols: &[usize]) -> Mat<f64> {
    let mut out = Mat::zeros(rows.len(), cols.len());
    for (j, &c) in cols.iter().enumerate() {
        let x_c = x.col(c);
        for (o, &r) in out.col_as_slice_mut(j).iter_mut().zip(rows) {
            *o = x_c[r];
        }
    }
    out
}
