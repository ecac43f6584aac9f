//! The H structure (paper Fig. 5-7, Table 2): what its studies observe and how a
//! scene is refined. Without an exact dynamic answer, refinement is measured against
//! a Richardson-extrapolated finest level (docs/verification.md section 2).

use crate::convergence::{against_richardson, run_levels, Refinement};
use crate::observe::{Observation, Probe};
use crate::penalty_limit::{self, PenaltySweep};
use pqcontact::error::Result;
use pqcontact::scene::{ChatterRemedy, Scene, SceneFile};

/// Quantities of the studies: the mass's displacement (in) and the left bumper's
/// contact impulse int_0^t -p_n dt (lb s, trapezoidal rule over the steps).
pub const QUANTITIES: [&str; 2] = ["mass displacement u_x", "left contact impulse"];

/// The studies' window: the first two impacts on each side (t = 0.05, 0.17, 0.30,
/// 0.43 s at 4 Hz) in 0.5 s.
pub const WINDOW: f64 = 0.5;

/// Sampling interval of the histories (a multiple of every studied dt).
pub const SAMPLE: f64 = 1e-3;

/// Time steps of the dt study (the scene's is 2e-5) and beam elements of the h study.
pub const DTS: [f64; 5] = [1e-4, 5e-5, 2.5e-5, 1.25e-5, 6.25e-6];
pub const ELEMENTS: [usize; 5] = [4, 8, 16, 32, 64];
/// The h study's time step.
pub const H_STUDY_DT: f64 = 2.5e-5;
/// Penalty stiffnesses of the sweep (lb/in).
pub const PENALTIES: [f64; 9] = [1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];

/// A probe recording [`QUANTITIES`].
pub fn probe(scene: &Scene) -> Probe {
    let mass = scene
        .probes
        .iter()
        .find(|p| p.0 == "mass")
        .map(|p| p.1)
        .expect("the H structure scene probes node 'mass'");
    let dt = scene.dt;
    let (mut impulse, mut last) = (0.0, 0.0);
    Box::new(move |sim, r| {
        let p = -r.contacts[0].normal_force;
        if r.step > 0 {
            impulse += 0.5 * (p + last) * dt;
        }
        last = p;
        let u = sim
            .model()
            .dofs
            .dof(mass, 0)
            .map_or(0.0, |d| sim.state().u[d]);
        vec![u, impulse]
    })
}

/// The scene cut to `t_end`, with time step `dt`, no files written.
pub fn with_dt(raw: &SceneFile, t_end: f64, dt: f64) -> SceneFile {
    let mut r = raw.clone();
    r.time.t_end = t_end;
    r.time.dt = dt;
    r.output.probes = vec!["mass".into(), "tip_left".into(), "tip_right".into()];
    r
}

/// The scene with `elements` per beam (even: the springs stay at midspan).
pub fn with_elements(raw: &SceneFile, elements: usize) -> SceneFile {
    let mut r = raw.clone();
    for f in &mut r.frames {
        f.elements = elements;
    }
    r
}

/// Refinement in dt (levels [`DTS`], t in [0, [`WINDOW`]]) against the Richardson
/// reference, with the levels' observations.
pub fn dt_study(raw: &SceneFile, file: &str) -> Result<(Vec<(f64, Observation)>, Refinement)> {
    let levels = run_levels(
        raw,
        file,
        SAMPLE,
        &DTS,
        |r, dt| with_dt(r, WINDOW, dt),
        &probe,
    )?;
    let study = against_richardson("dt", &QUANTITIES, &levels);
    Ok((levels, study))
}

/// Refinement in h ([`ELEMENTS`] per beam, dt = [`H_STUDY_DT`]), h = L / elements.
pub fn h_study(raw: &SceneFile, file: &str) -> Result<Refinement> {
    let base = with_dt(raw, WINDOW, H_STUDY_DT);
    let values: Vec<f64> = ELEMENTS.iter().map(|&n| n as f64).collect();
    let levels = run_levels(
        &base,
        file,
        SAMPLE,
        &values,
        |r, n| with_elements(r, n as usize),
        &probe,
    )?;
    let length = raw.frames[0].end[1] - raw.frames[0].start[1];
    let levels: Vec<_> = levels.into_iter().map(|(n, o)| (length / n, o)).collect();
    Ok(against_richardson("h", &QUANTITIES, &levels))
}

/// The penalty sweep over [`PENALTIES`] at the scene's dt, plain Newmark for both
/// laws, t in [0, [`WINDOW`]].
pub fn penalty_sweep(raw: &SceneFile, file: &str) -> Result<PenaltySweep> {
    let mut plain = with_dt(raw, WINDOW, raw.time.dt);
    plain.contact_method.remedy = ChatterRemedy::None;
    penalty_limit::sweep(&plain, file, SAMPLE, &PENALTIES, &probe)
}
