//! The run configuration: the time-stepping method with its own parameters and the
//! per-step LCP, checked once (a scene's `[time]`, `[contact_method]` and `[lcp]`,
//! docs/scene-format.md) and read by the steppers. Every field states its default;
//! [`Settings::default`] is the default scene's run.

use super::explicit::CentralDifference;
use super::moreau_jean::MoreauJean;
use super::nonsmooth_generalized_alpha::NonsmoothGeneralizedAlpha;
use super::{GeneralizedAlpha, Newmark, Scheme, Simulation, Stepper};
use crate::error::{Error, Result};
use crate::fem::model::Model;
use crate::lcp::{LcpMethod, Lemke};
use serde::{Deserialize, Serialize};
use std::num::NonZeroUsize;
use std::path::PathBuf;

/// How a run steps in time and solves its contact LCPs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Settings {
    /// The time-stepping method; default: Newmark with average acceleration, mass
    /// redistribution and the PQP law ([`Method::default`]).
    pub method: Method,
    /// The per-step LCP; default: Lemke with its automatic pivot limit, no export
    /// ([`LcpSettings::default`]).
    pub lcp: LcpSettings,
}

/// A time-stepping method with its parameters (`[time] method`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Implicit Newmark (docs/method.md section 3) in the total form, with the PQP
    /// contact LCP or penalty contact (src/time/simulation.rs).
    Newmark {
        /// `time.beta`, `time.gamma`; default average acceleration (1/4, 1/2).
        newmark: Newmark,
        /// `contact_method.remedy`; default [`ChatterRemedy::MassRedistribution`].
        /// [`ChatterRemedy::ContactStabilized`] takes the PQP law only.
        remedy: ChatterRemedy,
        /// `contact_method.law` and `.penalty`; default [`ContactModel::Pqp`].
        contact: ContactModel,
    },
    /// Generalized-alpha (Chung and Hulbert 1993; docs/method.md section 5.14) with
    /// Newmark's PQP contact solve or penalty contact (src/time/generalized_alpha.rs).
    GeneralizedAlpha {
        /// `time.rho_inf` (default 1: the trapezoidal rule), or `time.alpha_m` and
        /// `time.alpha_f`; beta and gamma are derived from them.
        alpha: GeneralizedAlpha,
        /// `contact_method.remedy`: [`ChatterRemedy::None`] or
        /// [`ChatterRemedy::MassRedistribution`] (the default).
        remedy: ChatterRemedy,
        /// `contact_method.law` and `.penalty`; default [`ContactModel::Pqp`].
        contact: ContactModel,
    },
    /// Explicit central differences with penalty contact (src/time/explicit.rs); no
    /// chatter remedy (it needs mass at every node).
    CentralDifference {
        /// `contact_method.penalty`: the penalty stiffness per contact row; required
        /// with contacts, `None` in a model without any.
        penalty: Option<f64>,
    },
    /// The nonsmooth generalized-alpha scheme (Chen, Acary, Virlez, Bruls 2013; Bruls,
    /// Acary, Cardona 2014; docs/method.md section 5.15): generalized-alpha for the
    /// smooth motion, a position correction and velocity jumps with Newton's impact
    /// law (src/time/nonsmooth_generalized_alpha.rs). The PQP law, no chatter remedy
    /// (its corrections act through M^-1: mass at every free dof).
    NonsmoothGeneralizedAlpha {
        /// `time.rho_inf` (default 1), or `time.alpha_m` and `time.alpha_f`, as for
        /// [`Method::GeneralizedAlpha`].
        alpha: GeneralizedAlpha,
        /// `time.restitution`, Newton's coefficient e in [0, 1]; default 0.
        restitution: f64,
    },
    /// Moreau-Jean velocity-impulse time stepping on the PQP law
    /// (src/time/moreau_jean.rs).
    MoreauJean {
        /// `time.theta`, in [1/2, 1]; default 1/2.
        theta: f64,
        /// `time.restitution`, Newton's coefficient e in [0, 1]; default 0.
        restitution: f64,
        /// `contact_method.remedy`: [`ChatterRemedy::None`] or
        /// [`ChatterRemedy::MassRedistribution`] (the default); it is its own scheme.
        remedy: ChatterRemedy,
    },
}

impl Default for Method {
    /// Newmark with average acceleration, mass redistribution and the PQP law.
    fn default() -> Self {
        Method::Newmark {
            newmark: Newmark::average_acceleration(),
            remedy: ChatterRemedy::default(),
            contact: ContactModel::default(),
        }
    }
}

/// The name of a time-stepping method: the values of `[time] method` and of
/// summary.json's `method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TimeMethod {
    /// [`Method::Newmark`].
    #[default]
    Newmark,
    /// [`Method::GeneralizedAlpha`].
    GeneralizedAlpha,
    /// [`Method::CentralDifference`].
    CentralDifference,
    /// [`Method::MoreauJean`].
    MoreauJean,
    /// [`Method::NonsmoothGeneralizedAlpha`].
    NonsmoothGeneralizedAlpha,
}

impl TimeMethod {
    /// Whether the method reports generalized-alpha's algorithmic dissipation
    /// ([`crate::time::Work::algorithmic`]).
    pub fn has_algorithmic_dissipation(self) -> bool {
        matches!(
            self,
            TimeMethod::GeneralizedAlpha | TimeMethod::NonsmoothGeneralizedAlpha
        )
    }
}

/// Remedy for contact chatter (docs/method.md section 8): the values of
/// `[contact_method] remedy` and of summary.json's `remedy`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ChatterRemedy {
    /// Plain Newmark with the hard constraint (chatters; kept for comparison).
    None,
    /// Zero mass at contact nodes, moved to their neighbours (Khenous, Laborde, Renard
    /// 2008); the model's mass matrix carries it
    /// ([`crate::fem::model::ModelBuilder::mass_redistribution`]).
    #[default]
    MassRedistribution,
    /// Contact-stabilised Newmark (Deuflhard, Krause, Ertel 2008); see
    /// [`Scheme::ContactStabilized`].
    ContactStabilized,
}

/// How Newmark enforces a closed contact (`[contact_method] law`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ContactModel {
    /// The penalty-free PQP constraint (docs/method.md section 4).
    #[default]
    Pqp,
    /// Penalty springs of `stiffness` (force per unit length) per contact row
    /// (docs/penalty.md).
    Penalty { stiffness: f64 },
}

impl Method {
    /// The method's name.
    pub fn kind(&self) -> TimeMethod {
        match self {
            Method::Newmark { .. } => TimeMethod::Newmark,
            Method::GeneralizedAlpha { .. } => TimeMethod::GeneralizedAlpha,
            Method::CentralDifference { .. } => TimeMethod::CentralDifference,
            Method::MoreauJean { .. } => TimeMethod::MoreauJean,
            Method::NonsmoothGeneralizedAlpha { .. } => TimeMethod::NonsmoothGeneralizedAlpha,
        }
    }

    /// The chatter remedy; central differences and the nonsmooth generalized-alpha
    /// scheme take none.
    pub fn remedy(&self) -> ChatterRemedy {
        match *self {
            Method::Newmark { remedy, .. }
            | Method::GeneralizedAlpha { remedy, .. }
            | Method::MoreauJean { remedy, .. } => remedy,
            Method::CentralDifference { .. } | Method::NonsmoothGeneralizedAlpha { .. } => {
                ChatterRemedy::None
            }
        }
    }

    /// The penalty stiffness of penalty contact; `None` for the PQP law.
    pub fn penalty(&self) -> Option<f64> {
        match *self {
            Method::Newmark {
                contact: ContactModel::Penalty { stiffness },
                ..
            }
            | Method::GeneralizedAlpha {
                contact: ContactModel::Penalty { stiffness },
                ..
            } => Some(stiffness),
            Method::CentralDifference { penalty } => penalty,
            Method::Newmark { .. }
            | Method::GeneralizedAlpha { .. }
            | Method::MoreauJean { .. }
            | Method::NonsmoothGeneralizedAlpha { .. } => None,
        }
    }

    /// Newmark's beta and gamma (generalized-alpha's derived ones); `None` for the
    /// other methods.
    pub fn newmark(&self) -> Option<Newmark> {
        match *self {
            Method::Newmark { newmark, .. } => Some(newmark),
            Method::GeneralizedAlpha { alpha, .. }
            | Method::NonsmoothGeneralizedAlpha { alpha, .. } => Some(alpha.newmark()),
            Method::CentralDifference { .. } | Method::MoreauJean { .. } => None,
        }
    }
}

/// The scheme of the Newmark step for a remedy and a contact law; the
/// contact-stabilised scheme is defined for the PQP law only.
pub(crate) fn newmark_scheme(remedy: ChatterRemedy, contact: ContactModel) -> Result<Scheme> {
    match (remedy, contact) {
        (ChatterRemedy::ContactStabilized, ContactModel::Pqp) => Ok(Scheme::ContactStabilized),
        (ChatterRemedy::ContactStabilized, ContactModel::Penalty { .. }) => Err(Error::Model(
            "the contact-stabilised scheme is defined for the PQP law only".into(),
        )),
        (_, ContactModel::Pqp) => Ok(Scheme::Newmark),
        (_, ContactModel::Penalty { stiffness }) => Ok(Scheme::Penalty { stiffness }),
    }
}

/// The contact LCP of every step (`[lcp]`, and `pqcontact run --export-lcp`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LcpSettings {
    /// `lcp.solver`: the solver, with its default settings; default
    /// [`LcpMethod::Lemke`]. Its Lemke stage (alone or in `"robust"`) is
    /// [`LcpSettings::lemke`]. Moreau-Jean, the nonsmooth generalized-alpha scheme and
    /// the static solves use Lemke.
    pub solver: LcpMethod,
    /// `lcp.max_pivots`: Lemke's pivot limit; default `None`, 50 n + 100 for n
    /// unknowns (`max_pivots = 0` in a scene).
    pub max_pivots: Option<NonZeroUsize>,
    /// `--export-lcp`: a folder for every per-step LCP of the Newmark schemes
    /// ([`Simulation`], which then solves each LCP in full); default `None`.
    pub export: Option<PathBuf>,
    /// Solve the reaction-form LCP of dependent rows (docs/method.md section 5.13)
    /// over every candidate contact, cold, instead of on the contacts that may carry
    /// force with the warm start: the reference the restricted solve is checked
    /// against (no scene key); default false.
    pub reaction_over_all: bool,
}

impl LcpSettings {
    /// Lemke with the pivot limit.
    pub fn lemke(&self) -> Lemke {
        Lemke {
            max_pivots: self.max_pivots,
            ..Lemke::default()
        }
    }

    /// The per-step solver with [`LcpSettings::lemke`] as its Lemke stage.
    pub fn method(&self) -> LcpMethod {
        self.solver.clone().with_lemke(self.lemke())
    }
}

impl Settings {
    /// The method's stepper on `model` with step `dt`, at t = 0.
    pub fn stepper(&self, model: Model, dt: f64) -> Result<Box<dyn Stepper>> {
        Ok(match self.method {
            Method::Newmark { .. } | Method::GeneralizedAlpha { .. } => {
                Box::new(self.simulation(model, dt)?)
            }
            Method::CentralDifference { penalty } => {
                Box::new(CentralDifference::new(model, dt, penalty)?)
            }
            Method::MoreauJean {
                theta, restitution, ..
            } => Box::new(MoreauJean::new(
                model,
                dt,
                theta,
                restitution,
                self.lcp.lemke(),
            )?),
            Method::NonsmoothGeneralizedAlpha { alpha, restitution } => Box::new(
                NonsmoothGeneralizedAlpha::new(model, alpha, restitution, dt, self.lcp.lemke())?,
            ),
        })
    }

    /// The Newmark simulation of [`Method::Newmark`] or [`Method::GeneralizedAlpha`] on
    /// `model` with step `dt`, at t = 0; an error for the other methods.
    pub fn simulation(&self, model: Model, dt: f64) -> Result<Simulation> {
        match self.method {
            Method::Newmark {
                newmark,
                remedy,
                contact,
            } => {
                let scheme = newmark_scheme(remedy, contact)?;
                Simulation::new(model, newmark, scheme, dt, &self.lcp)
            }
            Method::GeneralizedAlpha {
                alpha,
                remedy,
                contact,
            } => {
                let scheme = newmark_scheme(remedy, contact)?;
                Simulation::generalized_alpha(model, alpha, scheme, dt, &self.lcp)
            }
            Method::CentralDifference { .. }
            | Method::MoreauJean { .. }
            | Method::NonsmoothGeneralizedAlpha { .. } => {
                Err(Error::Model(format!(
                    "a Newmark simulation needs method = \"newmark\" or \"generalized_alpha\" (got {:?})",
                    self.method.kind()
                )))
            }
        }
    }
}
