//! Newmark in total form (docs/method.md section 3) on problems with exact discrete
//! solutions.

use crate::{oscillator_scene, scene};
use pqcontact::time::Simulation;

fn oscillator(dt: f64, t_end: f64, extra: &str) -> Simulation {
    oscillator_scene(&format!("dt = {dt}\nt_end = {t_end}"), extra)
        .simulation()
        .unwrap()
}

/// Trapezoidal rule on m u'' + k u = 0, u0 = 0, v0: the discrete solution is exactly
/// u_k = R sin(k theta), theta = 2 atan(omega dt / 2), R = u_1 / sin(theta) with
/// u_1 = v0 dt / (1 + (omega dt)^2 / 4). Over 10^4 steps it matches to 1e-10
/// (round-off growth), and the energy m v^2/2 + k u^2/2 is conserved to 1e-11
/// (round-off of about 1e-15 per step, accumulated over 10^4 steps).
#[test]
fn trapezoidal_oscillator_is_exact_discrete_rotation() {
    let (m, k, v0, dt) = (2.0f64, 50.0f64, 1.0f64, 0.07);
    let omega = (k / m).sqrt();
    let theta = 2.0 * (omega * dt / 2.0).atan();
    let u1 = v0 * dt / (1.0 + (omega * dt).powi(2) / 4.0);
    let r = u1 / theta.sin();
    let mut sim = oscillator(dt, 1e4 * dt, "");
    let e0 = 0.5 * m * v0 * v0;
    for step in 1..=10_000 {
        let rep = sim.step().unwrap();
        let u = sim.state().u[0];
        let exact = r * (step as f64 * theta).sin();
        assert!((u - exact).abs() < 1e-10, "step {step}: {u} vs {exact}");
        let e = rep.kinetic_energy + rep.strain_energy;
        assert!((e - e0).abs() < 1e-11 * e0, "step {step}: energy {e}");
    }
}

/// A constant load F on the oscillator: the trapezoidal rule conserves the shifted
/// energy m v^2/2 + k u^2/2 - F u exactly for a linear system, so over 10^4 steps it
/// stays at its initial value to 1e-11 relative (round-off only): the total
/// (residual) form does not drift.
#[test]
fn constant_load_conserves_shifted_energy() {
    let mut sim = oscillator(
        0.05,
        500.0,
        r#"
        [[loads]]
        node = "m"
        force = { kind = "constant", value = 10.0 }
        "#,
    );
    let f = 10.0;
    let e0 = 0.5 * 2.0 * 1.0;
    for step in 1..=10_000 {
        let r = sim.step().unwrap();
        let e = r.kinetic_energy + r.strain_energy - f * sim.state().u[0];
        assert!((e - e0).abs() < 1e-11 * e0, "step {step}: {e}");
    }
}

/// A massless node between a prescribed dof and the ground is quasi-static:
/// u = k1/(k1 + k2) u_p at every step, exactly.
#[test]
fn prescribed_motion_drives_massless_node_statically() {
    let s = scene(
        r#"
        [time]
        dt = 0.01
        t_end = 1.0
        [contact_method]
        remedy = "none"
        [[nodes]]
        name = "drive"
        x = 0.0
        [[nodes]]
        name = "mid"
        x = 1.0
        [[springs]]
        node1 = "drive"
        node2 = "mid"
        stiffness = 3.0
        [[springs]]
        node1 = "mid"
        stiffness = 1.0
        [[supports]]
        node = "drive"
        displacement = { kind = "sine", amplitude = 0.2, frequency = 2.0 }
        "#,
    );
    let mut sim = s.simulation().unwrap();
    let mid = sim.model().dofs.dof(1, 0).unwrap();
    let drive = sim.model().dofs.dof(0, 0).unwrap();
    for _ in 0..100 {
        sim.step().unwrap();
        let u = &sim.state().u;
        let t = sim.state().t;
        let up = 0.2 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
        assert!((u[drive] - up).abs() < 1e-15);
        assert!(
            (u[mid] - 0.75 * up).abs() < 1e-14,
            "t {t}: {} vs {}",
            u[mid],
            0.75 * up
        );
    }
}

/// Without contact the contact-stabilised scheme is the trapezoidal rule: the same
/// exact discrete rotation as above, to 1e-10 over 2000 steps.
#[test]
fn contact_stabilized_without_contact_is_trapezoidal() {
    let (m, k, v0, dt) = (2.0f64, 50.0f64, 1.0f64, 0.07);
    let theta = 2.0 * ((k / m).sqrt() * dt / 2.0).atan();
    let r = v0 * dt / (1.0 + (k / m) * dt * dt / 4.0) / theta.sin();
    let mut sim = oscillator(
        dt,
        2000.0 * dt,
        "[contact_method]\nremedy = \"contact_stabilized\"",
    );
    for step in 1..=2000 {
        sim.step().unwrap();
        let exact = r * (step as f64 * theta).sin();
        assert!((sim.state().u[0] - exact).abs() < 1e-10, "step {step}");
    }
}

/// The kept products (M v, M a, C v, C a and K u updated from one product per step,
/// refreshed every 64 steps; docs/method.md section 4.7) against the same run with
/// every product formed from the state before each step (`Simulation::with_state`,
/// which forms them, on a copy of the run's own state): the shipped consistent-mass
/// bar impact over 200 steps (three refreshes), plain Newmark (chatter: contacts
/// closing and opening) and mass redistribution, undamped and Rayleigh-damped. The
/// contact states agree at every step, and u, v, a, the contact force and the
/// energies to 1e-10 of their largest magnitude over the run: the two differ by
/// round-off of about 1e-16 per step, which Newmark's neutral stability carries
/// without growth beyond a few hundred times that over 200 steps. (`with_state`
/// restarts without the previous contact force, which plain Newmark's step reads
/// only for the LCP's warm start and the contact work, not compared.)
#[test]
fn kept_products_match_products_formed_every_step() {
    let damping = "[damping]\nrayleigh_alpha = 0.5\nrayleigh_beta = 1e-3\n\n[[materials]]";
    for remedy in ["none", "mass_redistribution"] {
        for damped in [false, true] {
            let mut edits = vec![
                ("t_end = 0.4", "t_end = 1.0"),
                ("remedy = \"mass_redistribution\"", ""),
            ];
            let remedy_line = format!("remedy = \"{remedy}\"");
            edits[1].1 = &remedy_line;
            if damped {
                edits.push(("[[materials]]", damping));
            }
            let s = scene(&crate::bar_impact_with(&edits));
            let mut kept = s.simulation().unwrap();
            let mut formed = kept.clone();
            let (mut largest, mut worst) = ([0.0f64; 6], [0.0f64; 6]);
            for _ in 0..s.steps() {
                let a = kept.step().unwrap();
                formed = formed.clone().with_state(formed.state().clone());
                let b = formed.step().unwrap();
                assert_eq!(a.contacts[0].state, b.contacts[0].state, "step {}", a.step);
                let (x, y) = (kept.state(), formed.state());
                let pairs = [
                    (x.u.iter()
                        .zip(&y.u)
                        .map(|(p, q)| (*p, *q))
                        .collect::<Vec<_>>()),
                    x.v.iter().zip(&y.v).map(|(p, q)| (*p, *q)).collect(),
                    x.a.iter().zip(&y.a).map(|(p, q)| (*p, *q)).collect(),
                    vec![(a.contacts[0].normal_force, b.contacts[0].normal_force)],
                    vec![(a.kinetic_energy, b.kinetic_energy)],
                    vec![(a.strain_energy, b.strain_energy)],
                ];
                for (k, pairs) in pairs.iter().enumerate() {
                    for (p, q) in pairs {
                        largest[k] = largest[k].max(p.abs()).max(q.abs());
                        worst[k] = worst[k].max((p - q).abs());
                    }
                }
            }
            for k in 0..6 {
                assert!(
                    worst[k] <= 1e-10 * largest[k],
                    "{remedy}, damped {damped}: quantity {k} (u, v, a, p, kinetic, strain) differs by {} of {}",
                    worst[k],
                    largest[k]
                );
            }
        }
    }
}
