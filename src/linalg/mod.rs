//! Linear algebra: every sparse Cholesky ([`factor`]) and its fill-reducing
//! ordering ([`ordering`]), one Lanczos (`lanczos`,
//! crate-private), the shift-invert eigensolver built on both ([`shift_invert`]),
//! the inverse of a principal block kept while its index set changes ([`principal`]),
//! the contact LCP's small dense products (`dense`) and the workspace the shared solvers keep between their calls (`spare`).

pub(crate) mod dense;
pub mod factor;
pub(crate) mod lanczos;
pub mod ordering;
pub mod principal;
pub mod shift_invert;
pub(crate) mod spare;
