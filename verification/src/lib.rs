//! pqcontact-verification: the paper's examples against exact solutions, with
//! convergence studies (docs/verification.md).

pub mod bars;
pub mod chatter;
pub mod convergence;
pub mod exact;
pub mod fit;
pub mod h_structure;
pub mod lcp_robustness;
pub mod methods;
pub mod observe;
pub mod ordering;
pub mod parallel;
pub mod penalty_limit;
pub mod performance;
pub mod profile;
pub mod punch;
pub mod report;
pub mod rigid;
pub mod scale;
pub mod stability;
pub mod wedge;
pub mod work_precision;
