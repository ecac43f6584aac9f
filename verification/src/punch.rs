//! The rigid triangular punch (paper Figs. 8-10, Table 3): what its studies observe
//! and how a scene is refined (against a Richardson-extrapolated finest level:
//! there is no exact dynamic answer, docs/verification.md section 3).

use crate::convergence::{against_richardson, run_levels, Refinement};
use crate::observe::Probe;
use crate::penalty_limit::{self, PenaltySweep};
use pqcontact::error::Result;
use pqcontact::run::Totals;
use pqcontact::scene::{Scene, SceneFile};

/// Quantities of the studies: the total normal contact force of the half model
/// (compression positive, the paper's Fig. 10) and the strain energy.
pub const QUANTITIES: [&str; 2] = ["total normal contact force", "strain energy"];

/// Sampling interval of the histories (a multiple of every studied dt).
pub const SAMPLE: f64 = 1e-3;

/// Time steps of the dt study (the scene's is 5e-4) and meshes (n x n) of the h study.
pub const DTS: [f64; 5] = [1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5];
pub const MESHES: [usize; 5] = [5, 10, 20, 40, 80];
/// Penalty stiffnesses of the sweep.
pub const PENALTIES: [f64; 9] = [1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];

/// A probe recording [`QUANTITIES`].
pub fn probe(_: &Scene) -> Probe {
    Box::new(|_, r| vec![-Totals::of(r).normal, r.strain_energy])
}

/// The scene with time step `dt`.
pub fn with_dt(raw: &SceneFile, dt: f64) -> SceneFile {
    let mut r = raw.clone();
    r.time.dt = dt;
    r.output.probes.clear();
    r.output.vtk_every = None;
    r
}

/// The block meshed with `n` x `n` elements.
pub fn with_mesh(raw: &SceneFile, n: usize) -> SceneFile {
    let mut r = with_dt(raw, raw.time.dt);
    for b in &mut r.blocks {
        b.nx = Some(n);
        b.ny = Some(n);
    }
    r
}

/// Refinement in dt ([`DTS`], the scene's mesh) against the Richardson reference.
pub fn dt_study(raw: &SceneFile, file: &str) -> Result<Refinement> {
    let levels = run_levels(raw, file, SAMPLE, &DTS, with_dt, &probe)?;
    Ok(against_richardson("dt", &QUANTITIES, &levels))
}

/// Refinement in h ([`MESHES`], the scene's dt), h = 10 / n.
pub fn h_study(raw: &SceneFile, file: &str) -> Result<Refinement> {
    let values: Vec<f64> = MESHES.iter().map(|&n| n as f64).collect();
    let levels = run_levels(
        raw,
        file,
        SAMPLE,
        &values,
        |r, n| with_mesh(r, n as usize),
        &probe,
    )?;
    let levels: Vec<_> = levels.into_iter().map(|(n, o)| (10.0 / n, o)).collect();
    Ok(against_richardson("h", &QUANTITIES, &levels))
}

/// The penalty sweep over [`PENALTIES`] at the scene's dt and remedy.
pub fn penalty_sweep(raw: &SceneFile, file: &str) -> Result<PenaltySweep> {
    penalty_limit::sweep(&with_dt(raw, raw.time.dt), file, SAMPLE, &PENALTIES, &probe)
}
