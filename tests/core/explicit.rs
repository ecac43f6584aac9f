//! Explicit central differences with penalty contact (src/explicit.rs): the
//! estimated critical time step against the measured stability limit, and second
//! order convergence to the implicit penalty solution.

use crate::{floor_contact, repo_path, scene};
use pqcontact::explicit::CentralDifference;
use pqcontact::scene::Scene;

/// A shipped bar scene with lumped mass and no chatter remedy.
fn lumped_bars(name: &str) -> Scene {
    let text = std::fs::read_to_string(repo_path(&format!("scenes/{name}.toml")))
        .unwrap()
        .replace("mass = \"consistent\"", "mass = \"lumped\"")
        .replace("remedy = \"mass_redistribution\"", "remedy = \"none\"")
        .replace("remedy = \"contact_stabilized\"", "remedy = \"none\"");
    Scene::from_toml(&text, name, name).unwrap()
}

/// Whether `steps` steps of size `dt` stay bounded: energy below 10 times the
/// largest energy of the exact motion `bound` (and finite).
fn stable(model: &pqcontact::model::Model, dt: f64, eps: f64, steps: usize, bound: f64) -> bool {
    let mut sim = CentralDifference::new(model.clone(), dt, eps).unwrap();
    (0..steps).all(|_| {
        sim.step()
            .is_ok_and(|r| r.kinetic_energy + r.strain_energy <= 10.0 * bound)
    })
}

/// The measured stability limit: bisection on dt between 0.5 and 2 times the
/// estimate, 2000 steps per trial (a growth factor per step of 1.0012 already
/// reaches 10x: the measured limit is sharp to about 1e-4).
fn measured_limit(model: &pqcontact::model::Model, eps: f64, bound: f64) -> f64 {
    let est = CentralDifference::new(model.clone(), 1.0, eps)
        .unwrap()
        .critical_time_step();
    let (mut lo, mut hi) = (0.5 * est, 2.0 * est);
    for _ in 0..20 {
        let mid = 0.5 * (lo + hi);
        if stable(model, mid, eps, 2000, bound) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Two lumped bars (h = 0.25, c = 100) with a negligible penalty: omega_max = 2c/h
/// exactly, so the estimate is h/c = 2.5e-3 (to 1e-9 relative) and the measured
/// limit agrees with it within 1% (measured 0.07% above, from the 10x criterion).
#[test]
fn critical_step_of_the_bars() {
    let s = lumped_bars("bar_impact");
    let est = CentralDifference::new(s.model.clone(), 1e-3, 1e-9)
        .unwrap()
        .critical_time_step();
    assert!((est - 2.5e-3).abs() < 1e-9 * 2.5e-3, "{est}");
    let e0 = 0.5 * 0.1 * 0.1 * 0.1; // m v0^2 / 2 of bar 1 (mass 0.1)
    let measured = measured_limit(&s.model, 1e-9, e0);
    assert!((measured / est - 1.0).abs() < 0.01, "{measured} vs {est}");
}

/// A unit mass resting on a penalty floor (eps = 1e4) under its weight 10: the
/// contact stays closed, omega^2 = eps/m, so the estimate is 2 sqrt(m/eps) = 0.02
/// (to 1e-9) and the measured limit agrees within 1%.
#[test]
fn critical_step_of_a_resting_contact() {
    let s = scene(
        &[
            r#"
        dimension = 2
        [time]
        dt = 0.001
        t_end = 1.0
        [contact_method]
        remedy = "none"
        law = "penalty"
        penalty = 1e4
        [[nodes]]
        name = "block"
        x = 0.0
        y = 0.0
        [[point_masses]]
        node = "block"
        mass = 1.0
        [[loads]]
        node = "block"
        component = "y"
        force = { kind = "constant", value = -10.0 }
        "#,
            &floor_contact("block", 0.0),
        ]
        .concat(),
    );
    let est = CentralDifference::new(s.model.clone(), 1e-3, 1e4)
        .unwrap()
        .critical_time_step();
    assert!((est - 0.02).abs() < 1e-9 * 0.02, "{est}");
    // exact motion: gap -(mg/eps)(1 - cos wt), energy at most the work 2 (mg)^2/eps
    let measured = measured_limit(&s.model, 1e4, 2.0 * 100.0 / 1e4);
    assert!((measured / est - 1.0).abs() < 0.01, "{measured} vs {est}");
}

/// Central differences and the implicit trapezoidal rule solve the same penalty
/// model (two lumped bars, eps = EA/h = 400), so as dt falls the explicit state at
/// t = 0.4 converges to the implicit one at a 40 times finer step, at second order:
/// observed orders over dt = 1.25e-4 .. 3.125e-5 in [1.8, 2.2] (measured 1.97 and
/// 1.98; 1.82 from 2.5e-4, where the contact kink is still felt).
#[test]
fn converges_at_second_order_to_the_implicit_penalty_solution() {
    let s = lumped_bars("bar_impact");
    let eps = 400.0;
    let mut reference = s.clone();
    reference.penalty = Some(eps);
    reference.dt = 7.8125e-7;
    let mut sim = reference.simulation().unwrap();
    for _ in 0..reference.steps() {
        sim.step().unwrap();
    }
    let u_ref = sim.state().u.clone();
    let errors: Vec<f64> = [1.25e-4, 6.25e-5, 3.125e-5]
        .iter()
        .map(|&dt| {
            let mut cd = CentralDifference::new(s.model.clone(), dt, eps).unwrap();
            for _ in 0..(0.4f64 / dt).round() as usize {
                cd.step().unwrap();
            }
            cd.state()
                .u
                .iter()
                .zip(&u_ref)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        })
        .collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((1.8..=2.2).contains(&order), "{errors:?}: order {order}");
    }
}

/// A consistent mass is refused (central differences need a diagonal one), and a
/// scene run above the estimated critical step carries a warning in its summary.
#[test]
fn needs_lumped_mass_and_warns_above_the_critical_step() {
    let consistent = crate::shipped("bar_impact");
    let err = CentralDifference::new(consistent.model.clone(), 1e-3, 400.0)
        .err()
        .expect("consistent mass is refused");
    assert!(err.to_string().contains("diagonal (lumped) mass"), "{err}");
    let text = std::fs::read_to_string(repo_path("scenes/bar_impact.toml"))
        .unwrap()
        .replace("mass = \"consistent\"", "mass = \"lumped\"")
        .replace(
            "remedy = \"mass_redistribution\"",
            "remedy = \"none\"\nlaw = \"penalty\"\npenalty = 400.0",
        )
        .replace(
            "t_end = 0.4",
            "t_end = 0.02\nmethod = \"central_difference\"",
        );
    for (dt, warned) in [("0.001", false), ("0.0021", true)] {
        let s = Scene::from_toml(
            &text.replace("dt = 0.005", &format!("dt = {dt}")),
            "cd",
            "cd",
        )
        .unwrap();
        let (summary, err) = pqcontact::run::simulate(&s, |_, _| Ok(()));
        assert!(err.is_none(), "{err:?}");
        assert_eq!(summary.method, "central_difference");
        assert_eq!(
            summary.warning.is_some(),
            warned,
            "dt = {dt}: {:?}",
            summary.warning
        );
    }
}
