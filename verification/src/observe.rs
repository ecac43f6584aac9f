//! One run of a scene, observed on a common output grid, so that runs at different
//! time steps and meshes can be compared sample by sample.

use pqcontact::contact::ContactState;
use pqcontact::error::{Error, Result};
use pqcontact::run::simulate;
use pqcontact::scene::{Scene, SceneFile};
use pqcontact::time::stepper::Stepper;
use pqcontact::time::StepReport;
use serde::Serialize;

/// Sampled histories of a run's quantities.
#[derive(Debug, Clone, Serialize)]
pub struct Observation {
    /// Sample times: multiples of the sampling interval up to t_end.
    pub times: Vec<f64>,
    /// `histories[q][k]`: quantity q at `times[k]`.
    pub histories: Vec<Vec<f64>>,
    /// Closed contacts after each step: the run's open/close decisions.
    #[serde(skip)]
    pub decisions: Vec<u32>,
    pub switches: usize,
    pub max_penetration: f64,
    pub wall_time_s: f64,
}

impl Observation {
    /// `values` (one per sample) against the sample times: a chart's curve.
    pub fn against_time(&self, values: &[f64]) -> Vec<(f64, f64)> {
        self.times
            .iter()
            .copied()
            .zip(values.iter().copied())
            .collect()
    }
}

/// What a study records at each step: one value per quantity.
pub type Probe = Box<dyn FnMut(&dyn Stepper, &StepReport) -> Vec<f64>>;

/// Builds a fresh [`Probe`] for a scene (probes may keep running sums); shared by
/// the concurrent runs of a sweep, each with its own probe.
pub type ProbeFactory = dyn Fn(&Scene) -> Probe + Sync;

/// Runs `raw` (as file `file`) and samples the probe `make(scene)` at every multiple
/// of `sample` (which must be a multiple of the scene's dt to within 1e-6 dt).
pub fn observe(
    raw: &SceneFile,
    file: &str,
    sample: f64,
    make: &ProbeFactory,
) -> Result<Observation> {
    let name = raw.name.clone().unwrap_or_else(|| "study".into());
    let scene = Scene::from_raw(raw.clone(), file, &name)?;
    let mut probe = make(&scene);
    let ratio = sample / scene.dt;
    if (ratio - ratio.round()).abs() > 1e-6 || ratio.round() < 1.0 {
        return Err(Error::Model(format!(
            "{file}: sampling interval {sample} is not a multiple of dt = {}",
            scene.dt
        )));
    }
    let every = ratio.round() as usize;
    let mut obs = Observation {
        times: Vec::new(),
        histories: Vec::new(),
        decisions: Vec::new(),
        switches: 0,
        max_penetration: 0.0,
        wall_time_s: 0.0,
    };
    let (summary, error) = simulate(&scene, |sim, r| {
        let values = probe(sim, r);
        if r.step % every == 0 {
            if obs.histories.is_empty() {
                obs.histories = vec![Vec::new(); values.len()];
            }
            obs.times.push(r.t);
            for (h, v) in obs.histories.iter_mut().zip(values) {
                h.push(v);
            }
        }
        let closed = r.contacts.iter().filter(|c| c.state != ContactState::Open);
        obs.decisions.push(closed.count() as u32);
        Ok(())
    });
    if let Some(e) = error {
        return Err(e);
    }
    obs.switches = summary.contacts.iter().map(|c| c.switches).sum();
    obs.max_penetration = summary
        .contacts
        .iter()
        .fold(0.0, |m, c| m.max(c.max_penetration));
    obs.wall_time_s = summary.wall_time_s;
    Ok(obs)
}
