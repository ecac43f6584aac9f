//! Node-to-rigid-surface contact with Coulomb friction through the whole time loop:
//! the friction table of docs/method.md section 4 and a block sliding to rest
//! (docs/verification.md section 4), with the contact-stabilised scheme.

use crate::{block_on_floor, scene};
use pqcontact::contact::ContactState;
use pqcontact::time::Simulation;

/// A unit point mass resting on a rigid floor, weight 10 (load -10 in y), mu = 0.3,
/// horizontal load `fx`, initial velocity `v0`, dt = 0.01, contact-stabilised.
fn block(fx: f64, v0: f64) -> Simulation {
    block_with(fx, -10.0, v0, "contact_stabilized")
}

/// The unit point mass on the floor (mu = 0.3) with loads `fx`, `fy`, initial
/// velocity `v0` along x, dt = 0.01 and the given chatter remedy.
fn block_with(fx: f64, fy: f64, v0: f64, remedy: &str) -> Simulation {
    let s = scene(
        &(format!(
            r#"
        dimension = 2
        [time]
        dt = 0.01
        t_end = 1.0
        [contact_method]
        remedy = "{remedy}"
        "#
        ) + &block_on_floor(0.0, v0, fx, fy, 0.3)),
    );
    s.simulation().unwrap()
}

/// The friction table: F = 2 sticks with p = (2, -10); F = 5 slips with p_tau = 3
/// and a_x = 2, so u_x = t^2 exactly (constant acceleration is integrated exactly);
/// F = -5 slips the other way with p_tau = -3. Forces to 1e-12, displacements to
/// 1e-12, no penetration; with the contact-stabilised scheme and with plain Newmark,
/// whose initial accelerations include the resting contact's force (without them its
/// force would alternate between 0 and twice the weight).
#[test]
fn friction_table() {
    for remedy in ["contact_stabilized", "none"] {
        for (fx, state, pt) in [
            (2.0, ContactState::Stick, 2.0),
            (5.0, ContactState::Slip, 3.0),
            (-5.0, ContactState::Slip, -3.0),
        ] {
            friction_case(remedy, fx, state, pt);
        }
    }
}

/// One row of the friction table for 50 steps.
fn friction_case(remedy: &str, fx: f64, state: ContactState, pt: f64) {
    let mut sim = block_with(fx, -10.0, 0.0, remedy);
    for k in 1..=50 {
        let r = sim.step().unwrap();
        let c = r.contacts[0];
        assert_eq!(c.state, state, "{remedy}: F = {fx}, step {k}");
        assert!(
            (c.normal_force + 10.0).abs() < 1e-12,
            "{remedy}: F = {fx}: {c:?}"
        );
        assert!(
            (c.tangential_force - pt).abs() < 1e-12,
            "{remedy}: F = {fx}: {c:?}"
        );
        assert!(c.gap.abs() < 1e-14, "{c:?}");
        let t = r.t;
        let ux = sim.state().u[0];
        let exact = (fx - pt) / 2.0 * t * t;
        assert!(
            (ux - exact).abs() < 1e-12,
            "{remedy}: F = {fx}, t = {t}: {ux} vs {exact}"
        );
    }
}

/// An upward load larger than the weight lifts the block off: the contact opens
/// and carries no force.
#[test]
fn lift_off() {
    let mut sim = block_with(0.0, 10.0, 0.0, "contact_stabilized");
    for _ in 0..10 {
        let c = sim.step().unwrap().contacts[0];
        assert_eq!(c.state, ContactState::Open);
        assert_eq!((c.normal_force, c.tangential_force), (0.0, 0.0));
        assert!(c.gap > 0.0);
    }
    // u_y = a t^2 / 2 with a = 10
    assert!((sim.state().u[1] - 0.5 * 10.0 * 0.01).abs() < 1e-12);
}

/// A block launched at v0 = 1 decelerates at mu g = 3 and stops after
/// v0^2 / (2 mu g) = 1/6 at t = 1/3 (docs/verification.md section 4); at dt = 0.01 the
/// stopping step falls inside a step, so the rest position is within
/// (dt v_stop)/2 = 5e-5 of 1/6, and the block then sticks.
#[test]
fn sliding_block_stops_at_v0_squared_over_two_mu_g() {
    let mut sim = block(0.0, 1.0);
    let mut states = Vec::new();
    for _ in 0..100 {
        states.push(sim.step().unwrap().contacts[0].state);
    }
    let stop = states
        .iter()
        .position(|&s| s == ContactState::Stick)
        .unwrap();
    assert_eq!(stop + 1, 34, "first sticking step (t = 0.34)");
    assert!(states[..stop].iter().all(|&s| s == ContactState::Slip));
    assert!(states[stop..].iter().all(|&s| s == ContactState::Stick));
    let ux = sim.state().u[0];
    assert!((ux - 1.0 / 6.0).abs() < 5e-5, "{ux}");
}
