//! Stability of the compared methods (issue 6, item 4): runs over a window at a
//! given dt (and penalty) classified as blown up, failed or stable with their chatter
//! (open/close switches) and penetration; maps over Courant number x penalty factor;
//! the largest stable dt; and the measured stability limit of the explicit method.

use crate::methods::{self, Method, Setting};
use crate::parallel;
use pqcontact::error::{Error, Result};
use pqcontact::fem::assembly::half_quadratic_form;
use pqcontact::fem::time_function::TimeFunction;
use pqcontact::io::output::Summary;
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
    match scene_over(raw, file, span, dt) {
        Ok(scene) => run_scene(&scene, e_ref).0,
        Err(o) => o,
    }
}

/// `raw` over [0, `span`] at `dt`, without probes or VTK output.
fn scene_over(
    raw: &SceneFile,
    file: &str,
    span: f64,
    dt: f64,
) -> std::result::Result<Scene, Outcome> {
    let mut r = raw.clone();
    r.time.dt = dt;
    r.time.t_end = span;
    r.output.probes.clear();
    r.output.vtk_every = None;
    Scene::from_raw(r, file, "stability").map_err(|e| Outcome::Failed {
        reason: e.to_string(),
    })
}

/// Runs `scene`; blow-up when the energy passes `BLOW_UP * e_ref`. Also returns the
/// run's summary.
fn run_scene(scene: &Scene, e_ref: f64) -> (Outcome, Summary) {
    let (mut blown, mut max_energy) = (None, 0.0f64);
    let (summary, error) = simulate(scene, |_, rep| {
        let e = rep.kinetic_energy + rep.strain_energy;
        max_energy = max_energy.max(e);
        // a NaN energy is a blow-up too
        if e.is_nan() || e > BLOW_UP * e_ref {
            blown = Some(rep.t);
            return Err(Error::Model("blow-up".into()));
        }
        Ok(())
    });
    let outcome = match (blown, error) {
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
    };
    (outcome, summary)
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

/// The map of `method` on `raw` (the Courant scale `courant_step`); the cells run
/// concurrently.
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
    let rows: Vec<SceneFile> = factors
        .iter()
        .map(|&f| method.apply(raw, f * setting.stiffness))
        .collect();
    // every cell is an independent run: all of them concurrently, then into rows
    let indices: Vec<(usize, usize)> = (0..rows.len())
        .flat_map(|f| (0..COURANTS.len()).map(move |c| (f, c)))
        .collect();
    let mut outcomes = parallel::map(&indices, |&(f, c)| {
        run(&rows[f], file, setting, COURANTS[c] * courant_step, e_ref)
    })
    .into_iter();
    let cells = rows
        .iter()
        .map(|_| outcomes.by_ref().take(COURANTS.len()).collect())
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

/// Steps of the explicit limit's runs: the span is this many estimated critical
/// steps (with every contact closed).
pub const LIMIT_STEPS: usize = 4000;

/// Energy of the explicit limit's seed perturbation, relative to the largest energy
/// of the unseeded run at a quarter of the estimate: 1e-12 (amplitudes 1e-6), so a
/// mode must grow its energy 1e13 times to pass the blow-up threshold.
pub const SEED: f64 = 1e-12;

/// Penalty factors of the explicit limit (1e-9: contact-free).
pub const LIMIT_FACTORS: [f64; 6] = [1e-9, 1.0, 1e2, 1e4, 1e6, 1e8];

/// The second blow-up threshold of the explicit limit, relative to [`BLOW_UP`]: 100,
/// i.e. 1000 E_ref.
pub const FAR: f64 = 100.0;

/// A measured limit is sharp when the two thresholds give it within 1%: an
/// exponentially growing mode passes 10 and 1000 E_ref a few steps apart, so the
/// two bisections (0.2% resolution each) agree; energy drift from contact chatter
/// passes them at different dt.
pub const SHARP: f64 = 0.01;

/// The explicit method's stability limit at penalty factor `factor` (see
/// [`explicit_limit`]).
#[derive(Debug, Clone, Serialize)]
pub struct ExplicitLimit {
    pub factor: f64,
    pub span: f64,
    /// The estimate with every contact closed at the initial frames.
    pub estimated: f64,
    /// The estimate with the contacts closed during the run at a quarter of
    /// `estimated` (the smallest over the closed sets met).
    pub estimated_closed: f64,
    pub measured: f64,
    /// The same with the blow-up at [`FAR`] x [`BLOW_UP`] E_ref.
    pub measured_far: f64,
    /// Whether `measured` and `measured_far` agree within [`SHARP`]: a stability
    /// limit, not an energy drift.
    pub sharp: bool,
    /// measured / estimated_closed - 1.
    pub difference: f64,
    /// The longest closed interval of a contact in the run at the measured limit,
    /// in steps: how long a penalty mode had to grow.
    pub longest_closed: usize,
}

/// The explicit method's measured stability limit against its estimates: the
/// largest dt whose run over the span stays below the blow-up threshold, by
/// bisection between 0.5 and 8 times `estimated_closed` (12 halvings: 0.2% of it),
/// with the blow-up at [`BLOW_UP`] and at [`FAR`] x [`BLOW_UP`] E_ref ([`SHARP`];
/// the two bisections step together, one run serving both while they test the same
/// dt, their own runs concurrently once they part).
/// Every run starts from the scene's initial state plus a seed velocity of energy
/// [`SEED`] E_ref in every free dof (a fixed pattern), so every mode, including one
/// the loading leaves exactly at rest (the H structure's axial beam modes), is
/// present and grows if unstable; E_ref the largest energy of the unseeded run at a
/// quarter of `estimated`. The span is [`LIMIT_STEPS`] x `estimated`; when it is
/// longer than the setting's window, the prescribed motions of the rigid surfaces
/// are held at their values at the window's end (a hold phase, so the punch's
/// contacts stay closed).
pub fn explicit_limit(
    raw: &SceneFile,
    file: &str,
    setting: &Setting,
    factor: f64,
) -> Result<ExplicitLimit> {
    let eps = factor * setting.stiffness;
    let estimated = methods::critical_time_step(raw, file, eps)?;
    let mut r = Method::CentralDifference.apply(raw, eps);
    hold_after(&mut r, setting.window);
    let span = LIMIT_STEPS as f64 * estimated;
    let refuse = |o: Outcome| Error::Model(format!("{file}: central differences: {o:?}"));
    let fine = scene_over(&r, file, span, 0.25 * estimated).map_err(refuse)?;
    let (outcome, summary) = run_scene(&fine, f64::INFINITY);
    let (Outcome::Stable { max_energy, .. }, Some(critical)) =
        (&outcome, summary.critical_time_step)
    else {
        return Err(refuse(outcome));
    };
    let (e_ref, estimated_closed) = (*max_energy, critical.closed_during_run);
    // one seeded run at `dt` to the far threshold: its max energy when it stayed
    // below that (None: blown up or failed) and its longest closed interval; the
    // trajectory does not depend on the threshold, which only stops it, so the run
    // is stable at the near threshold exactly when this max energy is at most
    // BLOW_UP E_ref, and is then the same run
    let run_far = |dt: f64| -> Option<(f64, usize)> {
        let mut scene = scene_over(&r, file, span, dt).ok()?;
        seed(&mut scene, SEED * e_ref);
        match run_scene(&scene, FAR * e_ref) {
            (Outcome::Stable { max_energy, .. }, s) => {
                Some((max_energy, longest_closed_steps(&s, dt)))
            }
            _ => None,
        }
    };
    // the two bisections (the largest stable dt with the blow-up at BLOW_UP E_ref
    // and at FAR x BLOW_UP E_ref) side by side: while they test the same dt, one run
    // serves both; where they part, each runs its own (concurrently)
    let start = [0.5 * estimated_closed, 8.0 * estimated_closed];
    let (mut near, mut far) = (start, start);
    let mut longest_closed = 0;
    for _ in 0..12 {
        let (mid_near, mid_far) = (0.5 * (near[0] + near[1]), 0.5 * (far[0] + far[1]));
        let (at_near, at_far) = if mid_near == mid_far {
            let run = run_far(mid_near);
            (run, run)
        } else {
            rayon::join(|| run_far(mid_near), || run_far(mid_far))
        };
        match at_near {
            Some((max_energy, longest)) if max_energy <= BLOW_UP * e_ref => {
                near[0] = mid_near;
                longest_closed = longest;
            }
            _ => near[1] = mid_near,
        }
        match at_far {
            Some(_) => far[0] = mid_far,
            None => far[1] = mid_far,
        }
    }
    let (measured, measured_far) = (near[0], far[0]);
    Ok(ExplicitLimit {
        factor,
        span,
        estimated,
        estimated_closed,
        measured,
        measured_far,
        sharp: (measured_far / measured - 1.0).abs() <= SHARP,
        difference: measured / estimated_closed - 1.0,
        longest_closed,
    })
}

/// Every rigid surface's prescribed displacement held at its value at `t_hold`
/// (linear from its value at 0 to there).
fn hold_after(r: &mut SceneFile, t_hold: f64) {
    for s in &mut r.rigid_surfaces {
        for g in [&mut s.displacement_x, &mut s.displacement_y]
            .into_iter()
            .flatten()
        {
            *g = TimeFunction::Table {
                t: vec![0.0, t_hold],
                value: vec![g.value(0.0), g.value(t_hold)],
            };
        }
    }
}

/// Adds to the initial velocity of every free dof i the seed c s_i, s_i = frac(0.618
/// i) - 1/2 (a fixed pattern with a component in every mode), c such that its kinetic
/// energy is `energy`.
fn seed(scene: &mut Scene, energy: f64) {
    let model = &mut scene.model;
    let nf = model.n_free();
    let mut s = vec![0.0; model.n_dofs()];
    for (i, si) in s.iter_mut().enumerate().take(nf) {
        *si = (0.618_034 * i as f64).fract() - 0.5;
    }
    let c = (energy / half_quadratic_form(model.mass.as_ref(), &s)).sqrt();
    for (v, si) in model.v0.iter_mut().zip(&s) {
        *v += c * si;
    }
}

/// The longest closed interval of any contact of a run at `dt`, in steps.
fn longest_closed_steps(summary: &Summary, dt: f64) -> usize {
    let end = summary.steps_completed as f64 * dt;
    summary
        .contacts
        .iter()
        .flat_map(|c| &c.closed_intervals)
        .map(|&(t0, t1)| ((t1.unwrap_or(end) - t0) / dt).round() as usize)
        .max()
        .unwrap_or(0)
}
