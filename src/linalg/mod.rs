//! Sparse linear algebra: every sparse Cholesky ([`factor`]), one Lanczos
//! (`lanczos`, crate-private) and the shift-invert eigensolver built on both ([`shift_invert`]).

pub mod factor;
pub(crate) mod lanczos;
pub mod shift_invert;
