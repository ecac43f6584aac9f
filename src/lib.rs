//! pqcontact: dynamic contact with Coulomb friction by the parametric quadratic
//! programming (PQP) method. Finite elements in space, Newmark in time, and at each
//! step a linear complementarity problem on the contact dofs only, obtained by
//! static condensation in the penalty-free limit (docs: `docs/method.md`,
//! mirrored by the section references in each module).

pub mod assembly;
pub mod closest;
pub mod condense;
pub mod contact;
pub mod contact_lcp;
pub mod continuum;
pub mod divergence;
pub mod element;
pub mod error;
pub mod explicit;
pub mod factor;
pub mod frame;
pub mod invariants;
pub(crate) mod lanczos;
pub mod lcp;
pub mod limits;
pub mod mesh;
pub mod modal;
pub mod model;
pub mod modes;
pub mod moreau_jean;
pub mod output;
pub mod plot;
pub mod run;
pub mod run_folder;
pub mod scene;
pub mod shape_plot;
pub mod static_contact;
pub mod statics;
pub mod stepper;
pub mod time;
pub mod timefn;
pub mod vtk;
pub mod vtk_output;
