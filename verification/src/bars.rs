//! The two-bar impact against its exact solution (docs/method.md section 6): one run
//! at a chosen mesh and time step, and refinement studies at a fixed Courant number.

use crate::exact::bar_impact::{Bar, BarImpact, ExactSolution};
use crate::parallel;
use pqcontact::error::{Error, Result};
use pqcontact::fem::element::MassKind;
use pqcontact::run::simulate;
use pqcontact::scene::{ChatterRemedy, Scene, SceneFile};
use serde::Serialize;

/// Errors of one bar run against the exact solution.
#[derive(Debug, Clone, Serialize)]
pub struct BarRun {
    pub elements: usize,
    pub dt: f64,
    /// c_max dt / h of the stiffer bar.
    pub courant: f64,
    pub closed_intervals: usize,
    pub switches: usize,
    /// Last t_open (first step time at which the contact is open again).
    pub t_open: f64,
    /// Exact release time.
    pub t_release: f64,
    /// |t_open - t_release|.
    pub release_error: f64,
    /// Interface displacement error over the steps, sampled at step times:
    /// max_k |u_h(t_k) - u(t_k)| and sqrt(mean_k (u_h - u)^2), for both contact nodes,
    /// relative to max |u|.
    pub interface_max_error: f64,
    pub interface_l2_error: f64,
    /// max over both bars |v_h - v| / v0 of the mean (rigid-body) velocities at t_end.
    pub velocity_error: f64,
    /// Mean kinetic energy over the steps after (t_release + t_end)/2, divided by the
    /// initial energy, and the same mean of the exact kinetic energy (1 for identical
    /// bars: no vibration is left after release).
    pub kinetic_after_release: f64,
    pub kinetic_after_release_exact: f64,
    /// (E_final - E_initial) / E_initial of kinetic + strain energy.
    pub energy_change: f64,
    pub max_penetration: f64,
    pub wall_time_s: f64,
}

/// The exact problem described by a two-bar scene file.
pub fn exact_problem(raw: &SceneFile) -> Result<BarImpact> {
    let [b1, b2] = raw.bars.as_slice() else {
        return Err(Error::Model(
            "a bar-impact study needs exactly two bars".into(),
        ));
    };
    if b1.area != b2.area {
        return Err(Error::Model(
            "the exact solution needs bars of equal area".into(),
        ));
    }
    let bar = |b: &pqcontact::scene::BarSection| -> Result<Bar> {
        let m = raw
            .materials
            .iter()
            .find(|m| m.name == b.material)
            .ok_or_else(|| Error::Model(format!("no material '{}'", b.material)))?;
        Ok(Bar {
            length: b.length,
            youngs_modulus: m.youngs_modulus,
            density: m.density,
            velocity: b.velocity,
        })
    };
    Ok(BarImpact {
        area: b1.area,
        left: bar(b1)?,
        right: bar(b2)?,
    })
}

/// Runs `raw` with `elements` per bar and time step `dt`, and compares with `exact`.
pub fn run(raw: &SceneFile, exact: &ExactSolution, elements: usize, dt: f64) -> Result<BarRun> {
    let mut raw = raw.clone();
    for b in &mut raw.bars {
        b.elements = elements;
    }
    raw.time.dt = dt;
    raw.output.probes = vec!["bar1.end".into(), "bar2.start".into()];
    let name = raw.name.clone().unwrap_or_else(|| "bars".into());
    let scene = Scene::from_raw(raw.clone(), &name, &name)?;
    let probes: Vec<usize> = scene.probes.iter().map(|p| p.1).collect();
    let t_release = exact
        .contact_intervals()
        .last()
        .and_then(|i| i.1)
        .unwrap_or(f64::NAN);
    let late = 0.5 * (t_release + scene.t_end);
    let (mut max_err, mut sq_err, mut max_u, mut samples) = (0.0f64, 0.0, 0.0f64, 0usize);
    let (mut ke_sum, mut ke_exact, mut ke_count) = (0.0, 0.0, 0usize);
    let (summary, error) = simulate(&scene, |sim, r| {
        if r.t > late {
            ke_sum += r.kinetic_energy;
            ke_exact += exact.kinetic_and_strain_energy(r.t).0;
            ke_count += 1;
        }
        let (ua, ub) = exact.interface_displacement(r.t);
        let dofs = &sim.model().dofs;
        for (&node, exact_u) in probes.iter().zip([ua, ub]) {
            let u = dofs.dof(node, 0).map_or(0.0, |d| sim.state().u[d]);
            let e = u - exact_u;
            max_err = max_err.max(e.abs());
            sq_err += e * e;
            max_u = max_u.max(exact_u.abs());
            samples += 1;
        }
        Ok(())
    });
    if let Some(e) = error {
        return Err(e);
    }
    let c = &summary.contacts[0];
    let t_open = c
        .closed_intervals
        .last()
        .and_then(|i| i.1)
        .unwrap_or(f64::NAN);
    let (r1, r2) = exact.rigid_velocities();
    let v0 = (raw.bars[0].velocity - raw.bars[1].velocity).abs();
    let velocity_error = (summary.bodies[0].velocity - r1)
        .abs()
        .max((summary.bodies[1].velocity - r2).abs())
        / v0;
    let wave_speed = raw
        .materials
        .iter()
        .map(|m| (m.youngs_modulus / m.density).sqrt())
        .fold(0.0, f64::max);
    let h = raw.bars[0].length / elements as f64;
    Ok(BarRun {
        elements,
        dt,
        courant: wave_speed * dt / h,
        closed_intervals: c.closed_intervals.len(),
        switches: c.switches,
        t_open,
        t_release,
        release_error: (t_open - t_release).abs(),
        interface_max_error: max_err / max_u,
        interface_l2_error: (sq_err / samples as f64).sqrt() / max_u,
        velocity_error,
        kinetic_after_release: ke_sum / ke_count as f64 / summary.energy.initial,
        kinetic_after_release_exact: ke_exact / ke_count as f64 / summary.energy.initial,
        energy_change: (summary.energy.final_value - summary.energy.initial)
            / summary.energy.initial,
        max_penetration: c.max_penetration,
        wall_time_s: summary.wall_time_s,
    })
}

/// The exact solution of a two-bar scene, to its end time.
pub fn exact_solution(raw: &SceneFile) -> Result<ExactSolution> {
    exact_problem(raw)?
        .solve(raw.time.t_end)
        .map_err(Error::Model)
}

/// Every chatter remedy with lumped and consistent mass at the scene's own
/// discretisation: `(remedy, mass, run)`.
pub fn scheme_comparison(raw: &SceneFile) -> Result<Vec<(ChatterRemedy, MassKind, BarRun)>> {
    let exact = exact_solution(raw)?;
    let variants: Vec<(ChatterRemedy, MassKind)> = [
        ChatterRemedy::None,
        ChatterRemedy::MassRedistribution,
        ChatterRemedy::ContactStabilized,
    ]
    .into_iter()
    .flat_map(|remedy| [MassKind::Lumped, MassKind::Consistent].map(|mass| (remedy, mass)))
    .collect();
    parallel::try_map(&variants, |&(remedy, mass)| {
        let mut r = raw.clone();
        r.contact_method.remedy = remedy;
        for b in &mut r.bars {
            b.mass = mass;
        }
        Ok((
            remedy,
            mass,
            run(&r, &exact, raw.bars[0].elements, raw.time.dt)?,
        ))
    })
}

/// Refinement at the scene's Courant number: `levels` elements per bar, dt scaled
/// with h from the scene's (elements, dt); the levels run concurrently.
pub fn refinement(raw: &SceneFile, levels: &[usize]) -> Result<Vec<BarRun>> {
    let exact = exact_solution(raw)?;
    let (n0, dt0) = (raw.bars[0].elements, raw.time.dt);
    parallel::try_map(levels, |&n| run(raw, &exact, n, dt0 * n0 as f64 / n as f64))
}

/// Observed orders log(e_i / e_{i+1}) / log(h_i / h_{i+1}) between successive levels.
pub fn observed_orders(runs: &[BarRun], error: impl Fn(&BarRun) -> f64) -> Vec<f64> {
    runs.windows(2)
        .map(|w| {
            (error(&w[0]) / error(&w[1])).ln() / (w[1].elements as f64 / w[0].elements as f64).ln()
        })
        .collect()
}

/// Least-squares slope of log(error) against log(h) over all levels.
pub fn fitted_order(runs: &[BarRun], error: impl Fn(&BarRun) -> f64) -> f64 {
    let pts: Vec<(f64, f64)> = runs
        .iter()
        .map(|r| ((1.0 / r.elements as f64).ln(), error(r).ln()))
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// A probe recording the interface displacements u(bar1.end) and u(bar2.start)
/// (the paper's Figs. 3-4); the scene must probe those two nodes.
pub fn probe(scene: &pqcontact::scene::Scene) -> crate::observe::Probe {
    let nodes: Vec<usize> = ["bar1.end", "bar2.start"]
        .iter()
        .map(|n| {
            scene
                .probes
                .iter()
                .find(|p| p.0 == *n)
                .map(|p| p.1)
                .expect("a bar scene probes bar1.end and bar2.start")
        })
        .collect();
    Box::new(move |sim, _| {
        nodes
            .iter()
            .map(|&n| sim.model().dofs.dof(n, 0).map_or(0.0, |d| sim.state().u[d]))
            .collect()
    })
}
