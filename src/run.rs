//! Runs a scene: the time loop, the summary, and (optionally) the files of
//! [`crate::io::output`].

use crate::contact::ContactState;
use crate::error::{Error, Result};
use crate::io::history::{History, Value};
use crate::io::output::{ContactSummary, HistoryWriter, Summary};
use crate::io::run_folder::{Ending, RunFolder};
use crate::scene::Scene;
use crate::time::divergence::Guard;
use crate::time::invariants::Invariants;
use crate::time::stepper::Stepper;
use crate::time::{StepReport, TimeMethod};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Runs `scene` to its end time, calling `on_step` after the initial state and after
/// every step. Returns the summary (status "complete" or "failed") and the error
/// that stopped the run, if any; on failure the summary covers the steps done.
pub fn simulate(
    scene: &Scene,
    mut on_step: impl FnMut(&dyn Stepper, &StepReport) -> Result<()>,
) -> (Summary, Option<crate::error::Error>) {
    let start = Instant::now();
    let mut summary = empty_summary(scene);
    let result = (|| -> Result<()> {
        let mut sim = scene.stepper()?;
        summary.warning = sim.warning();
        summary.critical_time_step = sim.critical_steps();
        let report = sim.initial_report();
        let mut guard = Guard::new(sim.model(), sim.state(), &report);
        guard.check(sim.model(), sim.state(), &report, String::new)?;
        summary.record(&report);
        check_invariants(scene, sim.as_ref(), &mut summary, &report);
        on_step(sim.as_ref(), &report)?;
        for _ in 0..scene.steps() {
            let report = sim.step();
            // the critical steps and the warning cover the closed sets met so far
            summary.critical_time_step = sim.critical_steps();
            summary.warning = sim.warning();
            summary.wall_time_parts = sim.step_times().map(Into::into);
            let report = report?;
            guard.check(sim.model(), sim.state(), &report, || sim.divergence_hint())?;
            summary.record(&report);
            check_invariants(scene, sim.as_ref(), &mut summary, &report);
            on_step(sim.as_ref(), &report)?;
        }
        summary.bodies = body_velocities(scene, sim.as_ref());
        summary.lcp.operator_builds = sim.operator_builds();
        Ok(())
    })();
    summary.wall_time_s = start.elapsed().as_secs_f64();
    let error = result.err();
    summary.status = Ending::of(error.as_ref()).status().into();
    summary.error = error.as_ref().map(|e| e.to_string());
    (summary, error)
}

/// A run's results in memory ([`run`]).
#[derive(Debug)]
pub struct Run {
    /// What `summary.json` would hold; `status` says whether the run completed.
    pub summary: Summary,
    /// The rows `history.csv` would hold (every `output.every`-th step and the last),
    /// kept whether or not the scene writes the file.
    pub history: History,
    /// What stopped the run, if it did not complete (the summary and history then
    /// cover the steps done).
    pub error: Option<Error>,
}

/// Runs `scene` to its end time in memory, writing no file.
pub fn run(scene: &Scene) -> Run {
    let mut history = History::new(history_header(scene));
    let (summary, error) = simulate(scene, |sim, report| {
        if scene.history_step(report.step) {
            history.push(&history_row(scene, sim, report));
        }
        Ok(())
    });
    Run {
        summary,
        history,
        error,
    }
}

/// The invariants of the step just reported (complementarity, mesh validity).
fn check_invariants(scene: &Scene, sim: &dyn Stepper, summary: &mut Summary, r: &StepReport) {
    let checks = &mut summary.invariants;
    checks.check_contacts(&scene.model.contacts, r, sim.positional_complementarity());
    checks.check_mesh(sim.model(), &sim.state().u, r.step, r.t);
}

/// A run's files and how it ended.
pub struct RunOutput {
    pub summary: Summary,
    /// Where the files are: `--out` if complete, else the marked folder beside it
    /// ([`crate::io::run_folder`]).
    pub dir: PathBuf,
    /// What stopped the run, if it did not complete.
    pub error: Option<Error>,
}

/// Runs `scene` and puts its files (`history.csv` if enabled, `summary.json`, the
/// plots and VTK files) in `out` or, if the run fails or is interrupted, in the
/// marked folder beside it ([`crate::io::run_folder`]). `progress(step, steps)` is
/// called after each step; a nonzero `stop` (a signal number) stops the run between
/// two steps. An `Err` is an output folder that cannot be written.
pub fn run_to_dir(
    scene: &Scene,
    out: &Path,
    progress: impl FnMut(usize, usize),
    stop: &AtomicUsize,
) -> Result<RunOutput> {
    let folder = RunFolder::create(out)?;
    let (summary, error) = match write_run(scene, folder.path(), progress, stop) {
        Ok(done) => done,
        Err(e) => {
            // a file could not be written: what was written is a failed run's
            let _ = folder.finish(Ending::Failed);
            return Err(e);
        }
    };
    let dir = folder.finish(Ending::of(error.as_ref()))?;
    Ok(RunOutput {
        summary,
        dir,
        error,
    })
}

/// Runs `scene` writing its files into the fresh folder `dir`.
fn write_run(
    scene: &Scene,
    dir: &Path,
    mut progress: impl FnMut(usize, usize),
    stop: &AtomicUsize,
) -> Result<(Summary, Option<Error>)> {
    let summary_path = dir.join("summary.json");
    let mut pending = empty_summary(scene);
    pending.status = "running".into();
    pending.write(&summary_path)?;

    let mut history = if scene.write_history {
        Some(HistoryWriter::create(dir, &history_header(scene))?)
    } else {
        None
    };
    let steps = scene.steps();
    let mut vtk = scene
        .vtk_every
        .map(|every| crate::io::run_vtk::VtkSeries::new(dir, every))
        .transpose()?;
    #[cfg(feature = "plots")]
    let mut charts = crate::io::run_charts::RunCharts::new(scene, steps);
    let (summary, error) = simulate(scene, |sim, report| {
        if let Some(h) = history.as_mut() {
            if scene.history_step(report.step) {
                h.row(&history_row(scene, sim, report))?;
            }
        }
        #[cfg(feature = "plots")]
        charts.record(scene, sim, report);
        if let Some(v) = vtk.as_mut() {
            v.record(sim, report)?;
        }
        progress(report.step, steps);
        match stop.load(Ordering::Relaxed) {
            0 => Ok(()),
            signal => Err(Error::Interrupted {
                signal,
                step: report.step,
                time: report.t,
            }),
        }
    });
    if let Some(h) = history {
        h.finish(error.is_none())?;
    }
    #[cfg(feature = "plots")]
    charts.write(dir, scene, error.is_none())?;
    if let Some(v) = vtk {
        v.finish()?;
    }
    summary.write(&summary_path)?;
    Ok((summary, error))
}

/// Sums over all contacts of one step: forces, and how many are open, closed
/// without slip (stick, or closed frictionless) and slipping.
pub struct Totals {
    pub normal: f64,
    pub tangential: f64,
    pub open: usize,
    pub stick: usize,
    pub slip: usize,
}

impl Totals {
    pub fn of(r: &StepReport) -> Self {
        let count = |f: fn(ContactState) -> bool| r.contacts.iter().filter(|c| f(c.state)).count();
        Self {
            normal: r.contacts.iter().map(|c| c.normal_force).sum(),
            tangential: r.contacts.iter().map(|c| c.tangential_force).sum(),
            open: count(|s| s == ContactState::Open),
            stick: count(|s| matches!(s, ContactState::Stick | ContactState::Closed)),
            slip: count(|s| s == ContactState::Slip),
        }
    }
}

/// Column names of `history.csv`.
pub fn history_header(scene: &Scene) -> Vec<String> {
    let mut h = vec!["t".to_string()];
    for c in &scene.model.contacts {
        h.push(format!("{}.normal_force", c.name));
        if c.is_frictional() {
            h.push(format!("{}.tangential_force", c.name));
        }
        h.push(format!("{}.gap", c.name));
        h.push(format!("{}.state", c.name));
    }
    if scene.model.contacts.len() > 1 {
        h.extend(
            [
                "contacts.normal_force",
                "contacts.tangential_force",
                "contacts.open",
                "contacts.stick",
                "contacts.slip",
            ]
            .map(String::from),
        );
    }
    let base = scene.model.base_excitation.is_some();
    if base {
        h.push("base.u".into());
    }
    let comps = probe_components(scene);
    for (name, _) in &scene.probes {
        for c in comps {
            h.push(format!("{name}.{c}"));
        }
        if base {
            for c in comps {
                h.push(format!("{name}.{c}_abs"));
            }
        }
    }
    for body in &scene.model.rigid_bodies {
        h.extend(body.columns());
    }
    h.extend(
        [
            "kinetic_energy",
            "strain_energy",
            "total_energy",
            "external_work",
            "dissipated_energy",
            "contact_work",
        ]
        .map(String::from),
    );
    let kind = scene.settings.method.kind();
    if kind.has_algorithmic_dissipation() {
        h.push("algorithmic_dissipation".into());
    }
    if kind == TimeMethod::NonsmoothGeneralizedAlpha {
        h.push("impact_dissipation".into());
    }
    h
}

/// Displacement columns per probe: `u` in axial scenes, `ux`, `uy` in plane ones.
fn probe_components(scene: &Scene) -> &'static [&'static str] {
    if scene.model.dim == 1 {
        &["u"]
    } else {
        &["ux", "uy"]
    }
}

/// Base displacement along the excitation direction at time `t` (0 without one).
pub(crate) fn base_displacement(scene: &Scene, t: f64) -> f64 {
    scene.model.base_excitation.as_ref().map_or(0.0, |(b, _)| {
        b.acceleration.displacement_from_acceleration(t)
    })
}

fn history_row(scene: &Scene, sim: &dyn Stepper, r: &StepReport) -> Vec<Value> {
    use Value::{Count, Number, State};
    let mut row = vec![Number(r.t)];
    for (c, rec) in scene.model.contacts.iter().zip(&r.contacts) {
        row.push(Number(rec.normal_force));
        if c.is_frictional() {
            row.push(Number(rec.tangential_force));
        }
        row.push(Number(rec.gap));
        row.push(State(rec.state));
    }
    if scene.model.contacts.len() > 1 {
        let t = Totals::of(r);
        row.extend([Number(t.normal), Number(t.tangential)]);
        row.extend([t.open, t.stick, t.slip].map(Count));
    }
    let base = scene.model.base_excitation.as_ref();
    let ug = base_displacement(scene, r.t);
    if base.is_some() {
        row.push(Number(ug));
    }
    let dofs = &sim.model().dofs;
    let dim = scene.model.dim;
    for &(_, node) in &scene.probes {
        let u: Vec<f64> = (0..dim)
            .map(|c| dofs.dof(node, c).map_or(0.0, |d| sim.state().u[d]))
            .collect();
        row.extend(u.iter().map(|&x| Number(x)));
        if let Some((b, _)) = base {
            row.extend((0..dim).map(|c| Number(u[c] + ug * b.direction[c])));
        }
    }
    for body in &scene.model.rigid_bodies {
        let state = sim.state();
        let slot = |x: &[f64], c: usize| dofs.dof(body.node, c).map_or(0.0, |d| x[d]);
        let (u, v) = (
            [0, 1, 2].map(|c| slot(&state.u, c)),
            [0, 1, 2].map(|c| slot(&state.v, c)),
        );
        let x0 = sim.model().nodes[body.node].position;
        row.extend(body.values(x0, u, v).map(Number));
    }
    let (k, s, w) = (r.kinetic_energy, r.strain_energy, r.work);
    row.extend([k, s, k + s, w.external, w.dissipated, w.contact].map(Number));
    let kind = scene.settings.method.kind();
    if kind.has_algorithmic_dissipation() {
        row.push(Number(w.algorithmic));
    }
    if kind == TimeMethod::NonsmoothGeneralizedAlpha {
        row.push(Number(w.impact));
    }
    row
}

fn empty_summary(scene: &Scene) -> Summary {
    let method = &scene.settings.method;
    Summary {
        scene: scene.name.clone(),
        status: "running".into(),
        error: None,
        dofs: scene.model.n_dofs(),
        steps: scene.steps(),
        steps_completed: 0,
        dt: scene.dt,
        t_end: scene.t_end,
        beta: method.newmark().map(|n| n.beta),
        gamma: method.newmark().map(|n| n.gamma),
        method: method.kind(),
        warning: None,
        critical_time_step: None,
        remedy: method.remedy(),
        penalty: method.penalty(),
        wall_time_s: 0.0,
        wall_time_parts: None,
        contacts: scene
            .model
            .contacts
            .iter()
            .map(|c| ContactSummary::new(&c.name))
            .collect(),
        energy: crate::io::output::EnergySummaryJson {
            algorithmic_dissipation: method.kind().has_algorithmic_dissipation().then_some(0.0),
            impact_dissipation: (method.kind() == TimeMethod::NonsmoothGeneralizedAlpha)
                .then_some(0.0),
            ..Default::default()
        },
        lcp: Default::default(),
        bodies: Vec::new(),
        invariants: Invariants::new(&scene.model),
    }
}

/// Momentum / mass of each body: 1^T M v / 1^T M 1 over its dofs.
fn body_velocities(scene: &Scene, sim: &dyn Stepper) -> Vec<crate::io::output::BodySummary> {
    let model = sim.model();
    let n = model.n_dofs();
    let mut mv = vec![0.0; n];
    let mut m1 = vec![0.0; n];
    crate::fem::assembly::mul_add(&model.mass, &sim.state().v, 1.0, &mut mv);
    crate::fem::assembly::mul_add(&model.mass, &vec![1.0; n], 1.0, &mut m1);
    scene
        .bodies
        .iter()
        .map(|b| {
            let dofs: Vec<usize> = b
                .nodes
                .clone()
                .filter_map(|nd| model.dofs.dof(nd, 0))
                .collect();
            let mass: f64 = dofs.iter().map(|&d| m1[d]).sum();
            let momentum: f64 = dofs.iter().map(|&d| mv[d]).sum();
            crate::io::output::BodySummary {
                name: b.name.clone(),
                mass,
                velocity: momentum / mass,
            }
        })
        .collect()
}
