//! Node-to-rigid-surface contact with `normal = "body"` (src/contact/mod.rs,
//! ContactNormal::Body): the small-slope kinematics of docs/method.md section 7,
//! against the default face-normal kinematics of section 5.

use crate::{plate_block, scene};
use pqcontact::analysis::static_contact::StaticContactSolver;
use pqcontact::contact::{Contact, ContactNormal, Counterpart, Law, RigidSurface};
use pqcontact::fem::time_function::TimeFunction;
use pqcontact::scene::Scene;

/// Slope of the plate of [`block`].
const SLOPE: f64 = 0.5;

/// A 2 x 1 plane-strain block (E = 1000, nu = 0.3, top at y = 1, bottom held in
/// y, left in x) under a rigid plate y = 1.02 + SLOPE x moving down at 0.01 per
/// second, its contacts on the nodes `nodes` with `normal`.
fn block(nodes: &str, normal: &str) -> String {
    plate_block(
        1.02 + 3.0 * SLOPE,
        1.02 - SLOPE,
        &format!("nodes = [{nodes}]\nnormal = \"{normal}\""),
    )
}

/// At t = 1 the plate is 0.01 + SLOPE x above each top node: with the body's
/// normal the static gap is that vertical distance, with the face's normal the
/// distance to the face, cos(theta) times it (cos = 1/sqrt(1 + SLOPE^2)); both to
/// round-off (1e-12), every contact open and unloaded. The body-normal frame is
/// n = (0, -1) on every node, the top's outward normal reversed.
#[test]
fn gaps_are_vertical_distances_to_the_plate() {
    let cos = 1.0 / SLOPE.hypot(1.0);
    for (normal, factor) in [("body", 1.0), ("surface", cos)] {
        let s = scene(&block(r#""b.top""#, normal));
        let sol = StaticContactSolver::new(&s.model)
            .unwrap()
            .solve(1.0, &s.settings.lcp.lemke())
            .unwrap();
        for (c, r) in s.model.contacts.iter().zip(&sol.contacts) {
            let x = s.model.nodes[c.node].position[0];
            let expected = factor * (0.01 + SLOPE * x);
            assert!(
                (r.gap - expected).abs() < 1e-12,
                "{normal} {}: {}",
                c.name,
                r.gap
            );
            assert!(r.normal_force.abs() < 1e-12, "{}", r.normal_force);
            if normal == "body" {
                assert!(r.frame.normal[0].abs() < 1e-15 && r.frame.normal[1] == -1.0);
            }
        }
    }
}

/// The gap update of a step, delta_hat = delta - m . dd (Contact::delta_hat), is
/// exact for a translated face: with the face y = 1 + SLOPE x moved by
/// dd = (0.3, -0.2) the vertical gap above x0 = 0.5 changes by -SLOPE dd_x + dd_y,
/// from 0.25 + 0.1 to 0.25 + 0.1 - 0.35 (u_y = -0.1 at the node), which the frame of
/// the displaced surface gives too (to 1e-15).
#[test]
fn body_normal_gap_update_follows_the_translated_face() {
    let plate = |dx: f64, dy: f64| {
        RigidSurface::new(
            "plate",
            vec![[3.0, 1.0 + 3.0 * SLOPE], [-1.0, 1.0 - SLOPE]],
            [dx, dy].map(|rate| Some(TimeFunction::Linear { value: 0.0, rate })),
        )
    };
    let contact = Contact {
        name: "c".into(),
        node: 0,
        point: Default::default(),
        counterpart: Counterpart::Surface {
            surface: 0,
            normal: ContactNormal::Body([0.0, 1.0]),
        },
        law: Law::Frictionless,
    };
    let (x0, u, e) = ([0.5, 1.0], [0.0, -0.1], [0.0, 1.0]);
    let start = plate(0.3, -0.2).body_frame_at(x0, u, e, 0.0);
    assert!((start.gap - 0.35).abs() < 1e-15, "{}", start.gap);
    let updated = contact
        .delta_hat(&start, [0.3, -0.2])
        .next()
        .expect("one row");
    let end = plate(0.3, -0.2).body_frame_at(x0, u, e, 1.0).gap;
    assert!(
        (updated - (0.35 - SLOPE * 0.3 - 0.2)).abs() < 1e-15,
        "{updated}"
    );
    assert!((updated - end).abs() < 1e-15, "{updated} vs {end}");
}

/// `normal = "body"` takes the outward normal from edge sets: a single node is
/// refused, naming the field and the node.
#[test]
fn body_normal_needs_an_edge_set() {
    let err = Scene::from_toml(&block(r#""b.top", "b.3""#, "body"), "bad.toml", "bad")
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("bad.toml: rigid_contacts[0].nodes[1] = \"b.3\"")
            && err.contains("is not an edge set"),
        "{err}"
    );
}

/// A face that turns away from the body (here a second segment going back up
/// over the block, from (-1, 0.52) to (0.5, 3)) cannot be reached along the body's
/// normal: refused, naming the segment and n_s . n = -1.5 / |(1.5, 2.48)|.
#[test]
fn body_normal_needs_faces_over_the_body() {
    let good = block(r#""b.top""#, "body");
    let text = good.replace(
        "points = [[3.0, 2.52], [-1.0, 0.52]]",
        "points = [[3.0, 2.52], [-1.0, 0.52], [0.5, 3.0]]",
    );
    assert_ne!(text, good, "test edit not applied");
    let err = Scene::from_toml(&text, "bad.toml", "bad")
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("rigid_contacts[0].normal = \"body\"")
            && err.contains("segment 1 of the surface 'plate'")
            && err.contains("n_s . n = -0.5175"),
        "{err}"
    );
}
