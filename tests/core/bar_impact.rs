//! The paper's two-bar impact at its discretisation (40 elements per bar,
//! dt = 0.005), against the exact solution of docs/method.md section 6.

use crate::shipped;
use pqcontact::io::output::Summary;
use pqcontact::run::simulate;
use pqcontact::scene::{ChatterRemedy, Scene};

/// Runs a scene; returns the summary and the mean kinetic energy over t > 0.3
/// (after release: vibration makes the instantaneous value oscillate).
fn run(scene: &Scene) -> (Summary, f64) {
    let (mut sum, mut count) = (0.0, 0);
    let (summary, err) = simulate(scene, |_, r| {
        if r.t > 0.3 {
            sum += r.kinetic_energy;
            count += 1;
        }
        Ok(())
    });
    assert!(err.is_none(), "{err:?}");
    (summary, sum / count as f64)
}

/// Identical bars: exact release at 2L/c = 0.2 and velocities exchanged (0, 0.1).
/// Tolerances from the issue: one closed interval, t_open within one dt, final
/// velocities within 2% of v0, no penetration beyond 1e-12, mean kinetic energy after
/// release within 2% of the initial 5e-4 (measured: 0.9804); the total energy is
/// conserved by the trapezoidal rule away from the impact and release steps
/// (measured drift 2e-4), asserted to 1e-3.
#[test]
fn identical_bars_release_at_two_l_over_c() {
    let scene = shipped("bar_impact");
    let dt = scene.dt;
    let (s, ke_after) = run(&scene);
    let c = &s.contacts[0];
    assert_eq!(c.closed_intervals.len(), 1, "{:?}", c.closed_intervals);
    let (t_close, t_open) = c.closed_intervals[0];
    assert_eq!(t_close, 0.0);
    let t_open = t_open.expect("the bars separate");
    assert!((t_open - 0.2).abs() <= dt * (1.0 + 1e-9), "t_open {t_open}");
    assert_eq!(c.switches, 1);
    assert!(c.max_penetration <= 1e-12, "{}", c.max_penetration);
    let v0 = 0.1;
    assert!(
        (s.bodies[0].velocity - 0.0).abs() <= 0.02 * v0,
        "{:?}",
        s.bodies
    );
    assert!(
        (s.bodies[1].velocity - v0).abs() <= 0.02 * v0,
        "{:?}",
        s.bodies
    );
    let e0 = 0.5 * 0.1 * v0 * v0;
    assert!((s.energy.initial - e0).abs() < 1e-15);
    assert!(
        (ke_after - e0).abs() <= 0.02 * e0,
        "KE after release {ke_after}"
    );
    assert!((s.energy.final_value - e0).abs() <= 1e-3 * e0);
    // momentum: 1^T M v is conserved exactly by Newmark with equal and opposite contact forces
    let p: f64 = s.bodies.iter().map(|b| b.mass * b.velocity).sum();
    assert!((p - 0.1 * v0).abs() < 1e-14, "momentum {p}");
}

/// E1 = 49: the exact release is at 2 L1/c1 = 2/7. At the paper's discretisation the
/// weak compression on (0.2, 2/7) is lost to dispersion for a short spell; the shipped
/// scene's contact-stabilised scheme keeps it to two closed intervals (issue
/// acceptance: at most two), the last t_open within 2% of 2/7, bar velocities within
/// 2% of v0 of the exact rigid velocities 0.01142 / 0.08858 (docs/method.md section 6;
/// measured 1.2%), no penetration, and the scheme never gains energy (measured -0.5%).
#[test]
fn dissimilar_bars_release_near_two_sevenths() {
    let scene = shipped("bar_impact_dissimilar");
    assert_eq!(
        scene.settings.method.remedy(),
        ChatterRemedy::ContactStabilized
    );
    let (s, _) = run(&scene);
    let c = &s.contacts[0];
    let last = c.closed_intervals.last().unwrap().1.expect("separate");
    assert!(
        (last - 2.0 / 7.0).abs() <= 0.02 * 2.0 / 7.0,
        "last t_open {last}"
    );
    assert!(c.closed_intervals.len() <= 2, "{:?}", c.closed_intervals);
    assert!(c.max_penetration <= 1e-12);
    assert!(
        (s.bodies[0].velocity - 0.01142).abs() <= 0.02 * 0.1,
        "{:?}",
        s.bodies
    );
    assert!(
        (s.bodies[1].velocity - 0.08858).abs() <= 0.02 * 0.1,
        "{:?}",
        s.bodies
    );
    assert!(
        s.energy.max <= s.energy.initial * (1.0 + 1e-12),
        "{:?}",
        s.energy
    );
    assert!(
        s.energy.final_value >= 0.98 * s.energy.initial,
        "{:?}",
        s.energy
    );
}

/// Plain trapezoidal Newmark with lumped mass and a hard constraint chatters and
/// gains energy (docs/verification.md section 1): many switches, kinetic energy after
/// release well above the initial value (measured +46%); still no penetration.
#[test]
fn plain_newmark_chatters() {
    let text = std::fs::read_to_string(crate::repo_path("scenes/bar_impact.toml"))
        .unwrap()
        .replace(r#"mass = "consistent""#, r#"mass = "lumped""#);
    let plain = text.replace(r#"remedy = "mass_redistribution""#, r#"remedy = "none""#);
    let plain = Scene::from_toml(&plain, "plain", "plain").unwrap();
    assert_eq!(plain.settings.method.remedy(), ChatterRemedy::None);
    let (s, ke_after) = run(&plain);
    let c = &s.contacts[0];
    assert!(c.switches >= 10, "switches {}", c.switches);
    assert!(ke_after > 1.3 * s.energy.initial, "KE after {ke_after}");
    assert!(c.max_penetration <= 1e-12);
    let remedied = Scene::from_toml(&text, "remedied", "remedied").unwrap();
    let (r, _) = run(&remedied);
    assert_eq!(r.contacts[0].switches, 1);
}
