//! Newmark time stepping in the total (residual) form with penalty-free PQP contact
//! (docs/method.md sections 3 and 4). A step of [`Simulation::step`] reads like the
//! method:
//!
//! 1. Newmark's coefficients and the effective stiffness K0bar, once (`newmark.rs`,
//!    factored and condensed in `operators.rs`);
//! 2. the effective load Rbar in total form (`newmark.rs`);
//! 3. the free increment and the contact solve: LCP, forces, recovery
//!    (`contact_solve.rs`);
//! 4. the Newmark update of a and v (`newmark.rs`), then the work terms (`work.rs`).
//!
//! Generalized-alpha (`generalized_alpha.rs`) has its own K0bar and Rbar (the balance
//! at the alpha-weighted instants) and the same contact solve and update. The
//! contact-stabilised scheme (`stabilized.rs`) replaces 2-4 by its predictor and
//! trapezoidal step; the initial state is in `initial.rs`, and the contact helpers
//! (rows of B, law blocks, covering vector) in `contact_rows.rs`. The operators the
//! solves read (`operators.rs`) are kept apart from what they change: the warm start
//! of the LCP and the diagnostics.
//!
//! The other time-stepping methods sit beside it: central differences
//! (`explicit.rs`) and Moreau-Jean (`moreau_jean.rs`), all behind the one
//! [`Stepper`] interface (`stepper.rs`), with the divergence guard and the per-step
//! invariants that every method shares (`divergence.rs`, `invariants.rs`).

mod contact_rows;
mod contact_solve;
pub mod divergence;
pub mod explicit;
mod generalized_alpha;
mod initial;
pub mod invariants;
pub mod moreau_jean;
mod newmark;
mod operators;
mod report;
mod scheme;
mod simulation;
mod stabilized;
mod state;
pub mod stepper;
mod work;

pub(crate) use contact_rows::{combine, lcp_failure};
pub use generalized_alpha::GeneralizedAlpha;
pub use newmark::Newmark;
pub use report::{ContactRecord, LcpRecord, StepReport, StepTimes};
pub use scheme::Scheme;
pub use simulation::Simulation;
pub use state::State;
pub use stepper::Stepper;
pub use work::Work;
