//! The penalty limit (docs/penalty.md; docs/method.md section 4): the penalty law adds
//! the compliance 1/eps to W, so as eps grows the penalty run tends to the PQP run of
//! the same scene, dt and remedy, with an error of order 1/eps once both make the
//! same open/close decisions.

use crate::fit;
use crate::observe::{observe, Observation, ProbeFactory};
use pqcontact::error::Result;
use pqcontact::scene::SceneFile;
use serde::Serialize;

/// One penalty stiffness of a sweep.
#[derive(Debug, Clone, Serialize)]
pub struct PenaltyPoint {
    pub eps: f64,
    /// max over quantities and samples of |q_eps - q_PQP| / max |q_PQP|.
    pub error: f64,
    /// The same closed-contact count as the PQP run at every step.
    pub same_decisions: bool,
    pub switches: usize,
    pub max_penetration: f64,
    pub wall_time_s: f64,
}

/// A sweep over eps with its fitted rate.
#[derive(Debug, Clone, Serialize)]
pub struct PenaltySweep {
    pub dt: f64,
    pub pqp_switches: usize,
    pub pqp_wall_time_s: f64,
    pub points: Vec<PenaltyPoint>,
    /// Least-squares slope of ln(error) against ln(1/eps) over `asymptotic`'s
    /// points: 1 for a 1/eps limit.
    pub fitted_rate: f64,
    /// The stiffnesses of the fit, smallest first.
    pub fitted_eps: Vec<f64>,
}

/// Largest relative difference of `a` from `reference` over all quantities.
pub fn relative_difference(a: &Observation, reference: &Observation) -> f64 {
    a.histories
        .iter()
        .zip(&reference.histories)
        .map(|(h, r)| fit::max_difference(h, r) / fit::max_abs(r))
        .fold(0.0, f64::max)
}

/// Runs `raw` with PQP and with the penalty law at each eps of `stiffnesses`, at
/// the scene's dt and remedy (which must be "none" or "mass_redistribution").
pub fn sweep(
    raw: &SceneFile,
    file: &str,
    sample: f64,
    stiffnesses: &[f64],
    probe: &ProbeFactory,
) -> Result<PenaltySweep> {
    let mut pqp = raw.clone();
    pqp.contact_method.set_penalty(None);
    let reference = observe(&pqp, file, sample, probe)?;
    let mut points = Vec::new();
    for &eps in stiffnesses {
        let mut r = raw.clone();
        r.contact_method.set_penalty(Some(eps));
        let o = observe(&r, file, sample, probe)?;
        points.push(PenaltyPoint {
            eps,
            error: relative_difference(&o, &reference),
            same_decisions: o.decisions == reference.decisions,
            switches: o.switches,
            max_penetration: o.max_penetration,
            wall_time_s: o.wall_time_s,
        });
    }
    let fitted = asymptotic(&points);
    let fitted_rate = if fitted.len() >= 2 {
        let pts: Vec<(f64, f64)> = fitted.iter().map(|p| (1.0 / p.eps, p.error)).collect();
        fit::log_slope(&pts)
    } else {
        f64::NAN
    };
    let fitted_eps = fitted.iter().map(|p| p.eps).collect();
    Ok(PenaltySweep {
        dt: raw.time.dt,
        pqp_switches: reference.switches,
        pqp_wall_time_s: reference.wall_time_s,
        points,
        fitted_rate,
        fitted_eps,
    })
}

/// The points of the fit: the largest four stiffnesses with an error above round-off
/// (1e-11) among those that make the PQP run's decisions at every step, or, when the
/// PQP run chatters and fewer than three do, among those that do not chatter (the
/// fewest switches of the sweep).
fn asymptotic(points: &[PenaltyPoint]) -> Vec<&PenaltyPoint> {
    let above = |p: &&PenaltyPoint| p.error > 1e-11;
    let mut chosen: Vec<&PenaltyPoint> = points
        .iter()
        .filter(|p| p.same_decisions)
        .filter(above)
        .collect();
    if chosen.len() < 3 {
        let fewest = points.iter().map(|p| p.switches).min().unwrap_or(0);
        chosen = points
            .iter()
            .filter(|p| p.switches == fewest)
            .filter(above)
            .collect();
    }
    let skip = chosen.len().saturating_sub(4);
    chosen.split_off(skip)
}
