//! What a step reports: the contact records, the LCP's diagnostics, the energies and
//! the work terms, and the wall time of the step's parts; and what a step that
//! failed in its contact LCP reports (`lcp_failure`).

use super::{State, Work};
use crate::contact::ContactRecord;
use crate::error::Error;
use crate::fem::assembly::half_quadratic_form;
use crate::fem::model::Model;
use crate::lcp::LcpStatus;
use std::time::{Duration, Instant};

/// Diagnostics of one step's LCP.
#[derive(Debug, Clone, Copy)]
pub struct LcpRecord {
    pub pivots: usize,
    pub residual: f64,
}

/// What a step produced.
#[derive(Debug, Clone)]
pub struct StepReport {
    pub step: usize,
    pub t: f64,
    pub contacts: Vec<ContactRecord>,
    /// `None` when the model has no contacts (no LCP is solved).
    pub lcp: Option<LcpRecord>,
    pub kinetic_energy: f64,
    pub strain_energy: f64,
    pub work: Work,
}

impl StepReport {
    /// The report of `state` after `step`, with the kinetic and strain energies
    /// v^T M v / 2 and u^T K u / 2 evaluated from the model's matrices.
    pub fn measure(
        model: &Model,
        state: &State,
        step: usize,
        contacts: Vec<ContactRecord>,
        lcp: Option<LcpRecord>,
        work: Work,
    ) -> Self {
        Self {
            step,
            t: state.t,
            contacts,
            lcp,
            kinetic_energy: half_quadratic_form(model.mass.as_ref(), &state.v),
            strain_energy: half_quadratic_form(model.stiffness.as_ref(), &state.u),
            work,
        }
    }
}

/// Wall time spent so far in the parts of [`super::Simulation::step`].
#[derive(Debug, Clone, Copy, Default)]
pub struct StepTimes {
    /// The free increments: one forward/back substitution with the factor of K0bar
    /// per solve (two per step for the contact-stabilised scheme).
    pub free_increment: Duration,
    /// Forming and solving the contact LCPs ([`crate::contact::step_lcp::ContactLcp::solve`]).
    pub lcp: Duration,
    /// The correction z -= Y B_c^T p of the free increment for the contact forces
    /// ([`crate::contact::condense::ContactOperator::apply_forces`]).
    pub recovery: Duration,
}

impl StepTimes {
    /// Runs `f`, adding its wall time to the part `part`.
    pub(super) fn timed<R>(
        &mut self,
        part: fn(&mut Self) -> &mut Duration,
        f: impl FnOnce() -> R,
    ) -> R {
        let start = Instant::now();
        let out = f();
        *part(self) += start.elapsed();
        out
    }
}

/// A failed contact LCP as a numerical error with advice.
pub(crate) fn lcp_failure(
    step: usize,
    time: f64,
    status: LcpStatus,
    pivots: usize,
    residual: f64,
) -> Error {
    let (what, hint) = match status {
        LcpStatus::RayTermination => (
            format!("the contact LCP has no solution that Lemke can find (ray termination after {pivots} pivots)"),
            "reduce dt, or the friction coefficient (existence is guaranteed only for small mu)",
        ),
        LcpStatus::MaxPivots => (
            format!("the contact LCP hit the pivot limit ({pivots} pivots)"),
            "raise lcp.max_pivots, or check for nearly parallel contact constraints",
        ),
        _ => (
            format!("the contact LCP failed numerically (residual {residual:.3e} after {pivots} pivots)"),
            "reduce dt; check for extreme ratios of stiffness or mass at the contact nodes",
        ),
    };
    Error::Numerical {
        step,
        time,
        what,
        hint: hint.into(),
    }
}
