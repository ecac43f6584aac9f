//! Refinement in dt or in h against a Richardson-extrapolated finest level, for the
//! examples without an exact solution (docs/verification.md sections 2-3).

use crate::fit;
use crate::observe::{observe, Observation, ProbeFactory};
use crate::parallel;
use pqcontact::error::Result;
use pqcontact::scene::SceneFile;
use serde::Serialize;

/// Errors of one quantity at every level but the finest (which builds the reference).
#[derive(Debug, Clone, Serialize)]
pub struct QuantityConvergence {
    pub name: String,
    /// p from the three finest levels ([`fit::three_level_order`]), used for the
    /// extrapolation.
    pub richardson_order: f64,
    /// max_k |q(t_k) - q_R(t_k)| / max |q_R|.
    pub max_error: Vec<f64>,
    /// RMS_k (q(t_k) - q_R(t_k)) / max |q_R|.
    pub rms_error: Vec<f64>,
    /// |q(t_end) - q_R(t_end)| / |q_R(t_end)|.
    pub end_error: Vec<f64>,
    pub fitted_max: f64,
    pub fitted_rms: f64,
    pub fitted_end: f64,
}

/// A refinement study: levels refined by a constant ratio, coarsest first.
#[derive(Debug, Clone, Serialize)]
pub struct Refinement {
    /// "dt" or "h".
    pub parameter: String,
    pub values: Vec<f64>,
    pub wall_time_s: Vec<f64>,
    pub switches: Vec<usize>,
    pub quantities: Vec<QuantityConvergence>,
    /// The extrapolated histories q_R, one per quantity.
    #[serde(skip)]
    pub reference: Vec<Vec<f64>>,
}

/// Builds the study from `levels` = (parameter value, observation), coarsest first,
/// at least four levels refined by a constant ratio. The reference is the Richardson
/// extrapolation of the two finest levels with the three-level order of the three
/// finest (clamped to [0.5, 4] so that a stalled difference cannot blow it up).
pub fn against_richardson(
    parameter: &str,
    names: &[&str],
    levels: &[(f64, Observation)],
) -> Refinement {
    let n = levels.len();
    assert!(n >= 4, "a Richardson study needs four levels");
    let ratio = levels[n - 2].0 / levels[n - 1].0;
    let mut references = Vec::new();
    let quantities = names
        .iter()
        .enumerate()
        .map(|(q, name)| {
            let h = |i: usize| levels[i].1.histories[q].as_slice();
            let p = fit::three_level_order([h(n - 3), h(n - 2), h(n - 1)], ratio).clamp(0.5, 4.0);
            let reference = fit::richardson(h(n - 2), h(n - 1), ratio, p);
            let scale = fit::max_abs(&reference);
            let end = *reference.last().expect("samples");
            references.push(reference);
            let (mut max_error, mut rms_error, mut end_error) = (vec![], vec![], vec![]);
            for i in 0..n - 1 {
                max_error.push(fit::max_difference(h(i), &references[q]) / scale);
                rms_error.push(fit::rms_difference(h(i), &references[q]) / scale);
                end_error.push((h(i).last().expect("samples") - end).abs() / end.abs());
            }
            let fitted = |e: &[f64]| {
                let pts: Vec<(f64, f64)> = e.iter().zip(levels).map(|(&e, l)| (l.0, e)).collect();
                fit::log_slope(&pts)
            };
            QuantityConvergence {
                name: name.to_string(),
                richardson_order: p,
                fitted_max: fitted(&max_error),
                fitted_rms: fitted(&rms_error),
                fitted_end: fitted(&end_error),
                max_error,
                rms_error,
                end_error,
            }
        })
        .collect();
    Refinement {
        parameter: parameter.into(),
        values: levels.iter().map(|l| l.0).collect(),
        wall_time_s: levels.iter().map(|l| l.1.wall_time_s).collect(),
        switches: levels.iter().map(|l| l.1.switches).collect(),
        quantities,
        reference: references,
    }
}

/// Observes `variant(raw, value)` for each refinement `value`, coarsest first (the
/// levels run concurrently: [`parallel::try_map`]).
pub fn run_levels(
    raw: &SceneFile,
    file: &str,
    sample: f64,
    values: &[f64],
    variant: impl Fn(&SceneFile, f64) -> SceneFile + Sync + Send,
    probe: &ProbeFactory,
) -> Result<Vec<(f64, Observation)>> {
    parallel::try_map(values, |&v| {
        Ok((v, observe(&variant(raw, v), file, sample, probe)?))
    })
}
