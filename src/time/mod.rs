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
//! trapezoidal step; the initial state is in `initial.rs`, and what a step reports
//! (its contact records, LCP diagnostics and energies, or the error of a failed LCP)
//! in `report.rs`. The operators the solves read (`operators.rs`) are kept apart
//! from what they change: the warm start of the LCP and the diagnostics.
//!
//! Every method addresses its contacts through the model's
//! [`crate::contact::ContactSet`] (`model.contacts`): the frames, the rows of B, the
//! law matrices A and G, delta_hat, Lemke's covering vector, and the records
//! unpacked from an LCP solution, for every contact or for an active subset; no
//! stepper walks the per-contact offsets itself.
//!
//! The run configuration, the method with its parameters and the LCP settings, is
//! [`Settings`] (`settings.rs`); it builds the stepper.
//!
//! The other time-stepping methods sit beside it: central differences
//! (`explicit.rs`), Moreau-Jean (`moreau_jean.rs`) and the nonsmooth
//! generalized-alpha scheme (`nonsmooth_generalized_alpha.rs`), all behind the one
//! [`Stepper`] interface (`stepper.rs`), with the divergence guard and the per-step
//! invariants that every method shares (`divergence.rs`, `invariants.rs`).

mod contact_solve;
pub mod divergence;
pub mod explicit;
mod generalized_alpha;
mod initial;
pub mod invariants;
pub mod moreau_jean;
mod newmark;
pub mod nonsmooth_generalized_alpha;
mod operators;
mod products;
mod report;
mod scheme;
pub(crate) mod settings;
mod simulation;
mod stabilized;
mod state;
pub mod stepper;
mod work;

pub use generalized_alpha::GeneralizedAlpha;
pub use newmark::Newmark;
pub(crate) use report::lcp_failure;
pub use report::{LcpRecord, StepReport, StepTimes};
pub use scheme::Scheme;
pub use settings::{ChatterRemedy, ContactModel, LcpSettings, Method, Settings, TimeMethod};
pub use simulation::Simulation;
pub use state::State;
pub use stepper::Stepper;
pub use work::Work;
