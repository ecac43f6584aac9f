//! The finite-element model: nodes and dof numbering, meshes, the element matrices
//! (plane Q4 and T3, the plane beam), sparse assembly, the time functions of loads
//! and prescribed motion, and the model builder that assembles M, C and K
//! (docs/method.md section 3).

pub mod assembly;
pub mod beam;
pub mod continuum;
pub mod dofs;
pub mod element;
pub mod mesh;
pub mod model;
pub mod rigid;
pub mod time_function;
