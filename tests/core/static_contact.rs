//! Static frictionless contact (the quasi-static limit of the PQP step) against
//! hand solutions.

use crate::{plate_block, scene};
use pqcontact::analysis::static_contact::StaticContactSolver;

/// A 2 x 1 plane-strain block (E = 1000, nu = 0.3) on rollers (bottom held in y, left
/// in x) under a flat rigid surface at height `top` moving down at 0.01 per second.
fn block(top: f64, friction: f64) -> String {
    plate_block(
        top,
        top,
        &format!("nodes = [\"b.top\"]\nfriction = {friction}"),
    )
}

/// A flat frictionless plate pressed delta = 0.01 into the block gives uniaxial
/// stress in plane strain, sigma_yy = E/(1 - nu^2) delta/H, which bilinear elements
/// reproduce exactly: every top node is closed with zero gap, the total force is
/// E* W delta / H = 21.978 (to 1e-9 relative), the corner nodes carry half the
/// interior ones' force (consistent nodal forces of a uniform traction).
#[test]
fn flat_plate_gives_uniaxial_compression() {
    let s = scene(&block(1.0, 0.0));
    let solver = StaticContactSolver::new(&s.model).unwrap();
    let sol = solver.solve(1.0, &s.settings.lcp.lemke()).unwrap();
    let e_star = 1000.0 / (1.0 - 0.09);
    let exact = e_star * 2.0 * 0.01 / 1.0;
    let total: f64 = sol.contacts.iter().map(|c| -c.normal_force).sum();
    assert!((total / exact - 1.0).abs() < 1e-9, "{total} vs {exact}");
    let h = 2.0 / 4.0;
    for (c, r) in s.model.contacts.iter().zip(&sol.contacts) {
        assert!(r.gap.abs() < 1e-12, "{}: gap {}", c.name, r.gap);
        let x = s.model.nodes[c.node].position[0];
        let share = if x == 0.0 || x == 2.0 { 0.5 } else { 1.0 };
        let expected = share * exact / 2.0 * h;
        assert!(
            (-r.normal_force / expected - 1.0).abs() < 1e-9,
            "{}: {}",
            c.name,
            r.normal_force
        );
    }
    assert!(sol.residual < 1e-12);
}

/// A plate starting 0.02 above the block has not reached it at t = 1 (0.01 down):
/// every contact is open with gap 0.01, no force and no displacement beyond
/// round-off (p = W^-1 (s - lambda) with lambda = s: measured 2e-16).
#[test]
fn plate_above_the_block_leaves_it_unloaded() {
    let s = scene(&block(1.02, 0.0));
    let solver = StaticContactSolver::new(&s.model).unwrap();
    let sol = solver.solve(1.0, &s.settings.lcp.lemke()).unwrap();
    for r in &sol.contacts {
        assert!(r.normal_force.abs() < 1e-12, "{}", r.normal_force);
        assert!((r.gap - 0.01).abs() < 1e-12, "{}", r.gap);
    }
    assert!(sol.u.iter().all(|u| u.abs() < 1e-12));
}

/// The Coulomb law is incremental: a static solve of a frictional contact is
/// refused, naming the contact and its coefficient.
#[test]
fn frictional_contacts_are_refused() {
    let s = scene(&block(1.0, 0.3));
    let err = StaticContactSolver::new(&s.model)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("plate.b.") && err.contains("friction = 0.3"),
        "{err}"
    );
}
