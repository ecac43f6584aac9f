//! Moreau-Jean velocity-impulse time stepping (src/time/moreau_jean.rs): the bar impact
//! against the exact solution, Coulomb sliding to rest, and Newton's impact law.

use crate::{block_on_floor, floor_contact, repo_path, scene};
use pqcontact::contact::ContactState;
use pqcontact::run::simulate;
use pqcontact::scene::Scene;

/// `scenes/bar_impact.toml` run by Moreau-Jean (theta = 1/2, e = 0, no remedy).
fn bars(mass: &str) -> Scene {
    let text = std::fs::read_to_string(repo_path("scenes/bar_impact.toml"))
        .unwrap()
        .replace("t_end = 0.4", "t_end = 0.4\nmethod = \"moreau_jean\"")
        .replace("remedy = \"mass_redistribution\"", "remedy = \"none\"")
        .replace("mass = \"consistent\"", &format!("mass = \"{mass}\""));
    Scene::from_toml(&text, "mj", "mj").unwrap()
}

/// Identical bars, paper discretisation: one closed interval that ends within two
/// steps of the exact 0.2 (measured 0.21), velocities exchanged within 3% of v0
/// (measured 2.4% consistent, 2.7% lumped), no energy gain (the inelastic impact law
/// dissipates: measured -1.3%), the energy balance closed to 1e-12, and the
/// velocity-level scheme's penetration at most h v0 / 2 = 2.5e-4 (the drift of the
/// first step, when the bars meet at full speed).
#[test]
fn bar_impact_against_the_exact_solution() {
    for mass in ["consistent", "lumped"] {
        let s = bars(mass);
        let (summary, err) = simulate(&s, |_, _| Ok(()));
        assert!(err.is_none(), "{err:?}");
        let c = &summary.contacts[0];
        assert_eq!(
            c.closed_intervals.len(),
            1,
            "{mass}: {:?}",
            c.closed_intervals
        );
        let t_open = c.closed_intervals[0].1.unwrap();
        assert!(
            (t_open - 0.2).abs() <= 2.0 * s.dt + 1e-12,
            "{mass}: {t_open}"
        );
        let (v1, v2) = (summary.bodies[0].velocity, summary.bodies[1].velocity);
        assert!(
            v1.abs() < 0.003 && (v2 - 0.1).abs() < 0.003,
            "{mass}: {v1} {v2}"
        );
        let e = &summary.energy;
        assert!(e.final_value <= e.initial * (1.0 + 1e-12), "{mass}: {e:?}");
        assert!(e.balance_error.abs() < 1e-12, "{mass}: {e:?}");
        assert!(
            c.max_penetration <= 0.5 * s.dt * 0.1 * (1.0 + 1e-9),
            "{mass}: {}",
            c.max_penetration
        );
    }
}

/// A point mass on a floor (weight 10, mu = 0.3) pushed off at v0 = 2 slides with
/// deceleration mu g = 3 and stops at t = v0/(mu g) = 2/3 after v0^2/(2 mu g) = 2/3
/// (docs/verification.md section 4). Moreau-Jean's impulses are exact for constant
/// forces, so the stop is found within one step (h = 0.01), the distance within
/// h v0, and the block then sticks with p_t = 0.
#[test]
fn sliding_block_stops_where_coulomb_says() {
    let s = scene(
        &[
            r#"
        dimension = 2
        [time]
        dt = 0.01
        t_end = 1.0
        method = "moreau_jean"
        [contact_method]
        remedy = "none"
        "#,
            &block_on_floor(0.0, 2.0, 0.0, -10.0, 0.3),
        ]
        .concat(),
    );
    let mut stop = None;
    let mut last = None;
    let (_, err) = simulate(&s, |sim, r| {
        if stop.is_none() && sim.state().v[0].abs() < 1e-12 && r.step > 0 {
            stop = Some((r.t, sim.state().u[0]));
        }
        last = Some(r.contacts[0]);
        Ok(())
    });
    assert!(err.is_none(), "{err:?}");
    let (t, x) = stop.expect("the block stops");
    assert!((t - 2.0 / 3.0).abs() <= 0.01 + 1e-12, "stop at {t}");
    assert!((x - 2.0 / 3.0).abs() <= 0.02, "distance {x}");
    let c = last.unwrap();
    assert_eq!(c.state, ContactState::Stick);
    assert!(c.tangential_force.abs() < 1e-9, "{}", c.tangential_force);
    assert!((c.normal_force + 10.0).abs() < 1e-9, "{}", c.normal_force);
}

/// A mass dropped onto the floor rebounds by Newton's law: U+ = -e U- at the impact
/// step to round-off (e = 0.5), from the impact speed sqrt(2 g H) = 2 (H = 0.2, g =
/// 10; within 1% for where in the step it lands).
#[test]
fn newton_restitution_at_impact() {
    let s = scene(
        &[
            r#"
        dimension = 2
        [time]
        dt = 0.001
        t_end = 0.5
        method = "moreau_jean"
        restitution = 0.5
        [contact_method]
        remedy = "none"
        [[nodes]]
        name = "ball"
        x = 0.0
        y = 0.2
        [[point_masses]]
        node = "ball"
        mass = 1.0
        [[loads]]
        node = "ball"
        component = "y"
        force = { kind = "constant", value = -10.0 }
        "#,
            &floor_contact("ball", 0.0),
        ]
        .concat(),
    );
    let mut vy = Vec::new();
    let (_, err) = simulate(&s, |sim, _| {
        vy.push(sim.state().v[1]);
        Ok(())
    });
    assert!(err.is_none(), "{err:?}");
    let k = vy
        .windows(2)
        .position(|w| w[0] < 0.0 && w[1] > 0.0)
        .expect("a bounce")
        + 1;
    let (before, after) = (vy[k - 1], vy[k]);
    assert!((before + 2.0).abs() < 0.02, "impact speed {before}");
    // one step of gravity (h g = 0.01) separates U- (step start) and U+ (step end)
    eprintln!("before {before} after {after}");
    assert!((after + 0.5 * before).abs() < 0.011, "{after} vs {before}");
}
