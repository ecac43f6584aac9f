//! Stability of the compared methods (issue 6, item 4): runs over a window at a
//! given dt (and penalty) classified as blown up, failed or stable with their chatter
//! (open/close switches) and penetration; maps over Courant number x penalty factor;
//! the largest stable dt; and the measured stability limit of the explicit method.

use crate::methods::{self, Method, Setting};
use pqcontact::error::{Error, Result};
use pqcontact::run::simulate;
use pqcontact::scene::{Scene, SceneFile};
use serde::Serialize;

/// Courant numbers of the maps (dt over [`methods::courant_step`]): 3 per decade.
pub const COURANTS: [f64; 7] = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0];

/// Penalty factors of the maps (eps = factor k_ref): 1 to 1e8, one per decade.
pub const FACTORS: [f64; 9] = [1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8];

/// The blow-up threshold: energy above this many times the reference energy.
pub const BLOW_UP: f64 = 10.0;

/// What one stability run did.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    /// Kinetic + strain energy stayed at most [`BLOW_UP`] E_ref over the window.
    Stable {
        switches: usize,
        max_penetration: f64,
        max_energy: f64,
    },
    /// The energy passed [`BLOW_UP`] E_ref (or the state became non-finite) at `t`.
    BlowUp { t: f64 },
    /// The method refused the scene or a step failed for another reason.
    Failed { reason: String },
    /// More than the setting's `max_steps` steps: not run.
    NotRun { steps: usize },
}

impl Outcome {
    pub fn is_stable(&self) -> bool {
        matches!(self, Outcome::Stable { .. })
    }
}

/// Runs `raw` at `dt` over the setting's window; blow-up when the energy passes
/// `BLOW_UP * e_ref` (the run stops there).
pub fn run(raw: &SceneFile, file: &str, setting: &Setting, dt: f64, e_ref: f64) -> Outcome {
    run_span(raw, file, setting.window, setting.max_steps, dt, e_ref)
}

/// [`run`] over [0, `span`], not run beyond `max_steps` steps.
pub fn run_span(
    raw: &SceneFile,
    file: &str,
    span: f64,
    max_steps: usize,
    dt: f64,
    e_ref: f64,
) -> Outcome {
    let steps = (span / dt).ceil() as usize;
    if steps > max_steps {
        return Outcome::NotRun { steps };
    }
    let mut r = raw.clone();
    r.time.dt = dt;
    r.time.t_end = span;
    r.output.probes.clear();
    r.output.vtk_every = None;
    let scene = match Scene::from_raw(r, file, "stability") {
        Ok(s) => s,
        Err(e) => {
            return Outcome::Failed {
                reason: e.to_string(),
            }
        }
    };
    let (mut blown, mut max_energy) = (None, 0.0f64);
    let (summary, error) = simulate(&scene, |_, rep| {
        let e = rep.kinetic_energy + rep.strain_energy;
        max_energy = max_energy.max(e);
        // a NaN energy is a blow-up too
        if e.is_nan() || e > BLOW_UP * e_ref {
            blown = Some(rep.t);
            return Err(Error::Model("blow-up".into()));
        }
        Ok(())
    });
    match (blown, error) {
        (Some(t), _) => Outcome::BlowUp { t },
        (None, Some(Error::Numerical { time, .. })) => Outcome::BlowUp { t: time },
        (None, Some(e)) => Outcome::Failed {
            reason: e.to_string(),
        },
        (None, None) => Outcome::Stable {
            switches: summary.contacts.iter().map(|c| c.switches).sum(),
            max_penetration: summary
                .contacts
                .iter()
                .fold(0.0, |m, c| m.max(c.max_penetration)),
            max_energy,
        },
    }
}

/// The reference energy E_ref: the largest kinetic + strain energy over the window
/// of the shipped scene's own method at a quarter of its dt (the examples start at
/// rest or are driven, so the initial energy alone is no scale).
pub fn reference_energy(raw: &SceneFile, file: &str, setting: &Setting) -> Result<f64> {
    match run(raw, file, setting, raw.time.dt / 4.0, f64::INFINITY) {
        Outcome::Stable { max_energy, .. } => Ok(max_energy),
        other => Err(Error::Model(format!(
            "{file}: the reference run for the energy scale did not complete: {other:?}"
        ))),
    }
}

/// One method's map: `cells[f][c]` at penalty factor [`FACTORS`]`[f]` (one row for
/// the methods without penalty) and Courant number [`COURANTS`]`[c]`.
#[derive(Debug, Clone, Serialize)]
pub struct Map {
    pub method: Method,
    pub factors: Vec<f64>,
    pub cells: Vec<Vec<Outcome>>,
}

/// The map of `method` on `raw` (the Courant scale `courant_step`).
pub fn map(
    raw: &SceneFile,
    file: &str,
    setting: &Setting,
    method: Method,
    courant_step: f64,
    e_ref: f64,
) -> Map {
    let factors: Vec<f64> = if method.uses_penalty() {
        FACTORS.to_vec()
    } else {
        vec![f64::NAN]
    };
    let cells = factors
        .iter()
        .map(|&f| {
            let r = method.apply(raw, f * setting.stiffness);
            COURANTS
                .iter()
                .map(|&c| run(&r, file, setting, c * courant_step, e_ref))
                .collect()
        })
        .collect();
    Map {
        method,
        factors,
        cells,
    }
}

/// The largest Courant number of a map row such that it and every smaller one that
/// was run are stable; `None` when the smallest run is not.
pub fn largest_stable(row: &[Outcome]) -> Option<f64> {
    let mut best = None;
    for (o, &c) in row.iter().zip(&COURANTS) {
        match o {
            Outcome::NotRun { .. } => continue,
            o if o.is_stable() => best = Some(c),
            _ => break,
        }
    }
    best
}

/// Steps of the explicit limit's runs: the span is the window or this many
/// estimated critical steps, whichever is shorter.
pub const LIMIT_STEPS: usize = 4000;

/// The explicit method's stability limit at penalty factor `factor`: the estimate,
/// and the largest stable dt measured by bisection between 0.5 and 8 times it (12
/// halvings: 0.2% of the estimate) over the span (see [`LIMIT_STEPS`]), the blow-up
/// threshold relative to E_ref of a run at a quarter of the estimate over the span.
#[derive(Debug, Clone, Serialize)]
pub struct ExplicitLimit {
    pub factor: f64,
    pub span: f64,
    pub estimated: f64,
    pub measured: f64,
    /// measured / estimated - 1.
    pub difference: f64,
}

pub fn explicit_limit(
    raw: &SceneFile,
    file: &str,
    setting: &Setting,
    factor: f64,
) -> Result<ExplicitLimit> {
    let eps = factor * setting.stiffness;
    let estimated = methods::critical_time_step(raw, file, eps)?;
    let r = Method::CentralDifference.apply(raw, eps);
    let span = setting.window.min(LIMIT_STEPS as f64 * estimated);
    let fine = run_span(&r, file, span, usize::MAX, 0.25 * estimated, f64::INFINITY);
    let Outcome::Stable { max_energy, .. } = fine else {
        return Err(Error::Model(format!(
            "{file}: central differences at a quarter of the critical step: {fine:?}"
        )));
    };
    let (mut lo, mut hi) = (0.5 * estimated, 8.0 * estimated);
    for _ in 0..12 {
        let mid = 0.5 * (lo + hi);
        if run_span(&r, file, span, usize::MAX, mid, max_energy).is_stable() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(ExplicitLimit {
        factor,
        span,
        estimated,
        measured: lo,
        difference: lo / estimated - 1.0,
    })
}
