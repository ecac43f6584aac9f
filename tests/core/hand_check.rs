//! The hand checks of docs/method.md section 4 (1-D special case).

use crate::scene;

/// Two one-element bars, E = A = L = rho = 1 (nodal masses 1/2), v0 = 1 on bar 1,
/// zero gap, dt = 0.1, beta = 1/4, plain Newmark. docs/method.md section 4 works the
/// first step by hand: Kbar = [[201, -1], [-1, 201]] per bar, M = 100.497512,
/// q = 10.0497512, p_n = -10.0497512, du1 = {0.0997512, 0.05},
/// du2 = {0.05, 0.0002488}, g = 0. The printed values are rounded to 7 decimals, so
/// they are compared to 6e-8 (force to 6e-7); the gap is zero to round-off.
#[test]
fn first_step_of_two_one_element_bars() {
    let s = scene(
        r#"
        [time]
        dt = 0.1
        t_end = 0.1
        [contact_method]
        remedy = "none"
        [[materials]]
        name = "unit"
        youngs_modulus = 1.0
        density = 1.0
        [[bars]]
        name = "a"
        start = -1.0
        length = 1.0
        area = 1.0
        material = "unit"
        elements = 1
        velocity = 1.0
        [[bars]]
        name = "b"
        length = 1.0
        area = 1.0
        material = "unit"
        elements = 1
        [[contacts]]
        name = "c"
        node1 = "a.end"
        node2 = "b.start"
        normal = [1.0]
        "#,
    );
    let mut sim = s.simulation().unwrap();
    let r = sim.step().unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 6e-8;
    let p = r.contacts[0].normal_force;
    assert!((p + 10.0497512).abs() < 6e-7, "p_n = {p}");
    let u = &sim.state().u;
    for (got, want) in u.iter().zip([0.0997512, 0.05, 0.05, 0.0002488]) {
        assert!(close(*got, want), "du = {u:?}");
    }
    assert!(r.contacts[0].gap.abs() < 1e-15, "gap {}", r.contacts[0].gap);
    assert_eq!(r.contacts[0].state.as_str(), "closed");
}

/// The 1-D closed form: an open contact (gap larger than the approach in one step)
/// gets no force and lambda = the new gap.
#[test]
fn open_contact_carries_no_force() {
    let s = scene(
        r#"
        [time]
        dt = 0.1
        t_end = 0.5
        [[materials]]
        name = "unit"
        youngs_modulus = 1.0
        density = 1.0
        [[bars]]
        name = "a"
        start = -1.0
        length = 1.0
        area = 1.0
        material = "unit"
        elements = 2
        velocity = 1.0
        [[bars]]
        name = "b"
        start = 1.0
        length = 1.0
        area = 1.0
        material = "unit"
        elements = 2
        [[contacts]]
        name = "c"
        node1 = "a.end"
        node2 = "b.start"
        normal = [1.0]
        "#,
    );
    let mut sim = s.simulation().unwrap();
    // free flight of a rigid bar at v = 1: gap 1 - t
    for k in 1..=5 {
        let r = sim.step().unwrap();
        let c = r.contacts[0];
        assert!(c.normal_force.abs() < 1e-12, "force {}", c.normal_force);
        assert!(
            (c.gap - (1.0 - 0.1 * k as f64)).abs() < 1e-14,
            "step {k}: gap {}",
            c.gap
        );
        assert_eq!(c.state.as_str(), "open");
    }
}
