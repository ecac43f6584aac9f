//! pqcontact-verification: the paper's examples against exact solutions, with
//! convergence studies (verification.md).

pub mod bars;
pub mod exact;
pub mod wedge;
