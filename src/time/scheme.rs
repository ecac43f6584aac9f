//! How contact enters the time step: the plain PQP Newmark scheme, the
//! contact-stabilised one, or penalty contact.

use super::Newmark;
use crate::error::{Error, Result};

/// How contact enters the time step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Scheme {
    /// Newmark with the contact force at t_k in the equation of motion
    /// (docs/method.md sections 3-4).
    #[default]
    Newmark,
    /// Contact-stabilised Newmark (Deuflhard, Krause, Ertel 2008): an M-orthogonal
    /// projection of the predictor u + dt v onto the admissible set, then the
    /// trapezoidal step from it without the previous contact force; v from the
    /// corrected displacement. Dissipative at impacts, never gains energy.
    /// Needs beta = 1/4, gamma = 1/2 and mass at every free dof.
    ContactStabilized,
    /// Newmark with penalty contact of `stiffness` per contact row instead of the hard
    /// constraint (docs/penalty.md): the LCP with W + I/stiffness in place of W, the
    /// tangential force carried from step to step. Converges to [`Scheme::Newmark`]
    /// as the stiffness grows.
    Penalty { stiffness: f64 },
}

impl Scheme {
    /// 1/eps for penalty contact, 0 for the hard constraint.
    pub(super) fn compliance(self) -> f64 {
        match self {
            Self::Penalty { stiffness } => 1.0 / stiffness,
            Self::Newmark | Self::ContactStabilized => 0.0,
        }
    }

    /// Whether the scheme is defined with these Newmark parameters (and, for the
    /// penalty, a positive finite stiffness).
    pub(super) fn check(self, newmark: Newmark) -> Result<()> {
        let Newmark { beta, gamma } = newmark;
        if let Self::Penalty { stiffness } = self {
            if !(stiffness.is_finite() && stiffness > 0.0) {
                return Err(Error::Model(format!(
                    "the penalty stiffness must be positive and finite (got {stiffness})"
                )));
            }
        }
        if self == Self::ContactStabilized && newmark != Newmark::average_acceleration() {
            return Err(Error::Model(format!(
                "the contact-stabilised Newmark scheme is defined for beta = 1/4, gamma = 1/2 (got {beta}, {gamma})"
            )));
        }
        Ok(())
    }
}

/// What a scheme's step carries to the bookkeeping after it, besides the contact
/// records.
pub(super) enum Carried {
    /// Newmark's Rbar, for the kept products ([`super::products::Products::update`]).
    Rbar(Vec<f64>),
    /// The contact-stabilised scheme's projected predictor velocity v* = d_pred/dt,
    /// for its work ([`super::Work::add_step`]).
    PredictorVelocity(Vec<f64>),
}
