//! The time-stepping methods behind one interface, so the run loop, the output
//! files and the studies drive any of them: PQP Newmark (with its remedies or the
//! penalty law, [`crate::time::Simulation`]) and explicit central differences
//! with penalty contact ([`crate::time::explicit::CentralDifference`]), Moreau-Jean
//! velocity impulses ([`crate::time::moreau_jean::MoreauJean`]) and the nonsmooth
//! generalized-alpha scheme
//! ([`crate::time::nonsmooth_generalized_alpha::NonsmoothGeneralizedAlpha`]).

use crate::error::Result;
use crate::fem::model::Model;
use crate::io::output::CriticalSteps;
use crate::time::explicit::CentralDifference;
use crate::time::moreau_jean::MoreauJean;
use crate::time::nonsmooth_generalized_alpha::NonsmoothGeneralizedAlpha;
use crate::time::{Simulation, State, StepReport, StepTimes};

/// One time-stepping method on one model.
pub trait Stepper {
    fn model(&self) -> &Model;
    fn state(&self) -> &State;
    /// The report of the initial state (step 0).
    fn initial_report(&self) -> StepReport;
    /// Advances one step.
    fn step(&mut self) -> Result<StepReport>;
    /// Contact operators built (condensation methods); 0 for explicit methods.
    fn operator_builds(&self) -> usize;
    /// A warning for the run's summary and the console (e.g. dt above the critical
    /// step of an explicit method), for the run so far.
    fn warning(&self) -> Option<String>;
    /// An explicit method's estimated critical time steps; `None` for the implicit ones.
    fn critical_steps(&self) -> Option<CriticalSteps>;
    /// What to try when the run diverges ([`crate::time::divergence`]): the method's
    /// stability condition.
    fn divergence_hint(&self) -> String;
    /// Wall time spent so far in the parts of the steps (Newmark schemes); `None`
    /// where the method does not time them.
    fn step_times(&self) -> Option<StepTimes> {
        None
    }
    /// Whether the forces are complementary to the reported gaps (the PQP and
    /// penalty laws); Moreau-Jean's impulses are complementary to the normal
    /// velocities instead ([`crate::time::invariants::Invariants::check_contacts`]).
    fn positional_complementarity(&self) -> bool {
        true
    }
}

impl Stepper for Simulation {
    fn model(&self) -> &Model {
        Simulation::model(self)
    }
    fn state(&self) -> &State {
        Simulation::state(self)
    }
    fn initial_report(&self) -> StepReport {
        Simulation::initial_report(self)
    }
    fn step(&mut self) -> Result<StepReport> {
        Simulation::step(self)
    }
    fn operator_builds(&self) -> usize {
        Simulation::operator_builds(self)
    }
    fn warning(&self) -> Option<String> {
        None
    }
    fn critical_steps(&self) -> Option<CriticalSteps> {
        None
    }
    fn step_times(&self) -> Option<StepTimes> {
        Some(Simulation::times(self))
    }
    fn divergence_hint(&self) -> String {
        Simulation::divergence_hint(self)
    }
}

impl Stepper for CentralDifference {
    fn model(&self) -> &Model {
        CentralDifference::model(self)
    }
    fn state(&self) -> &State {
        CentralDifference::state(self)
    }
    fn initial_report(&self) -> StepReport {
        CentralDifference::initial_report(self)
    }
    fn step(&mut self) -> Result<StepReport> {
        CentralDifference::step(self)
    }
    fn operator_builds(&self) -> usize {
        0
    }
    fn warning(&self) -> Option<String> {
        let (dt, all, closed) = (
            self.dt(),
            self.critical_time_step(),
            self.closed_critical_time_step(),
        );
        if dt > closed {
            Some(format!(
                "dt = {dt:.4e} exceeds the estimated critical time step {closed:.4e} of central differences with the penalty contacts closed so far: expect a blow-up while they stay closed"
            ))
        } else if dt > all {
            Some(format!(
                "dt = {dt:.4e} exceeds the estimated critical time step {all:.4e} of central differences with every penalty contact closed (the contacts closed so far allow {closed:.4e}): expect a blow-up if more close"
            ))
        } else {
            None
        }
    }
    fn critical_steps(&self) -> Option<CriticalSteps> {
        Some(CriticalSteps {
            all_closed: self.critical_time_step(),
            closed_during_run: self.closed_critical_time_step(),
        })
    }
    fn divergence_hint(&self) -> String {
        let (dt, all, closed) = (
            self.dt(),
            self.critical_time_step(),
            self.closed_critical_time_step(),
        );
        format!(
            "take dt below the estimated critical time step of central differences, {:.4e} with the contacts closed so far ({all:.4e} with every contact closed; dt = {dt:.4e}), or a smaller penalty stiffness",
            closed.min(all)
        )
    }
}

impl Stepper for MoreauJean {
    fn model(&self) -> &Model {
        MoreauJean::model(self)
    }
    fn state(&self) -> &State {
        MoreauJean::state(self)
    }
    fn initial_report(&self) -> StepReport {
        MoreauJean::initial_report(self)
    }
    fn step(&mut self) -> Result<StepReport> {
        MoreauJean::step(self)
    }
    fn operator_builds(&self) -> usize {
        MoreauJean::operator_builds(self)
    }
    fn warning(&self) -> Option<String> {
        None
    }
    fn critical_steps(&self) -> Option<CriticalSteps> {
        None
    }
    fn divergence_hint(&self) -> String {
        "reduce dt; check masses, stiffnesses, loads and the restitution for extreme values".into()
    }
    fn positional_complementarity(&self) -> bool {
        false
    }
}

impl Stepper for NonsmoothGeneralizedAlpha {
    fn model(&self) -> &Model {
        NonsmoothGeneralizedAlpha::model(self)
    }
    fn state(&self) -> &State {
        NonsmoothGeneralizedAlpha::state(self)
    }
    fn initial_report(&self) -> StepReport {
        NonsmoothGeneralizedAlpha::initial_report(self)
    }
    fn step(&mut self) -> Result<StepReport> {
        NonsmoothGeneralizedAlpha::step(self)
    }
    fn operator_builds(&self) -> usize {
        NonsmoothGeneralizedAlpha::operator_builds(self)
    }
    fn warning(&self) -> Option<String> {
        None
    }
    fn critical_steps(&self) -> Option<CriticalSteps> {
        None
    }
    fn divergence_hint(&self) -> String {
        "reduce dt, or take rho_inf below 1 to damp the modes the impacts excite; check masses, stiffnesses and loads for extreme values".into()
    }
}
