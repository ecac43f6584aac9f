//! pqcontact: dynamic contact with Coulomb friction by the parametric quadratic
//! programming (PQP) method. Finite elements in space, Newmark in time, and at each
//! step a linear complementarity problem on the contact dofs only, obtained by
//! static condensation in the penalty-free limit (docs: `docs/method.md`,
//! mirrored by the section references in each module).
//!
//! # The API
//! The items at the crate root are the library's API: load a scene ([`Scene`]) or
//! build a model ([`ModelBuilder`]), run it in memory ([`run()`], or step by step with
//! [`Stepper`]) or into a folder ([`run_to_dir`]), and read the [`Summary`] and the
//! [`History`]. A scene's run configuration is its [`Settings`]: the time-stepping
//! [`Method`] with its own parameters and the per-step LCP. The LCP solvers are in [`lcp`]. Every error is an [`Error`] whose
//! text is the CLI's one-line message.
//!
//! ```
//! use pqcontact::Scene;
//!
//! // two equal bars; bar 1 strikes bar 2 at v0 = 0.1 (docs/method.md section 6)
//! let scene = Scene::load("scenes/bar_impact.toml".as_ref())?;
//! let run = pqcontact::run(&scene);
//! assert!(run.error.is_none(), "{:?}", run.error);
//!
//! // exact: contact from t = 0 to 2L/c = 0.2; PQP releases at the first step after it
//! let (closed, opened) = run.summary.contacts[0].closed_intervals[0];
//! assert_eq!(closed, 0.0);
//! let release = opened.expect("the bars separate");
//! assert!((release - 0.2).abs() <= scene.dt + 1e-12, "released at {release}");
//!
//! // the history holds history.csv's columns: while closed, the force is -E A v0 / (2c)
//! let t = run.history.numbers("t").unwrap();
//! let force = run.history.numbers("interface.normal_force").unwrap();
//! let mid = t.iter().position(|&ti| ti >= 0.1).unwrap();
//! assert!((force[mid] + 0.05).abs() < 1e-3 * 0.05, "p_n(0.1) = {}", force[mid]);
//! # Ok::<(), pqcontact::Error>(())
//! ```
//!
//! The modules below the root are the implementation, public for the verification
//! crate, the Python bindings and the tests: they follow the method doc closely and
//! may change between versions, where the root items keep their meaning. What none
//! of those crates uses is `pub(crate)`.
//!
//! # Features
//! - `cli` (default): the `pqcontact` binary's argument parsing and progress bar
//!   (clap, indicatif); implies `plots`.
//! - `plots` (default): SVG charts of a run (plotters). Without it a run writes its
//!   CSV, JSON and VTK files and no chart.

pub use contact::{ContactRecord, ContactState};
pub use error::{Error, Result};
pub use fem::model::{Model, ModelBuilder};
pub use io::history::{Column, History, Value};
pub use io::output::Summary;
pub use run::{run, run_to_dir, simulate, Run, RunOutput};
pub use scene::Scene;
pub use time::{Method, Newmark, Scheme, Settings, Simulation, State, StepReport, Stepper};

pub mod analysis;
pub mod contact;
pub mod error;
pub mod fem;
pub mod io;
pub mod lcp;
pub mod linalg;
pub mod run;
pub mod scene;
pub mod time;
