//! The invariants checked in every run (src/time/invariants.rs): complementarity of the
//! reported contact records and the validity of the mesh.

use crate::repo_path;
use pqcontact::contact::{ContactRecord, ContactState};
use pqcontact::run::simulate;
use pqcontact::scene::Scene;
use pqcontact::time::invariants::Invariants;
use pqcontact::time::{StepReport, Work};

fn record(normal_force: f64, tangential_force: f64, gap: f64) -> ContactRecord {
    ContactRecord {
        normal_force,
        tangential_force,
        gap,
        slip: 0.0,
        state: ContactState::Stick,
    }
}

/// Records that break complementarity are counted and the largest of each kind is
/// kept with its step, time and contact; records within the tolerances are not.
#[test]
fn complementarity_violations_are_reported() {
    let scene = Scene::load(&repo_path("scenes/punch_friction.toml")).unwrap();
    let model = &scene.model;
    let mut checks = Invariants::new(model);
    // the length scale is 10: the open-gap tolerance 1e-7
    assert_eq!(checks.gap_tolerance, 1e-7);
    // six frictional contacts (the node on the symmetry axis is frictionless)
    let k: Vec<usize> = (0..model.contacts.len())
        .filter(|&i| model.contacts[i].is_frictional())
        .take(6)
        .collect();
    assert_eq!(k.len(), 6);
    let mu = model.contacts[k[0]].law.friction();
    let mut contacts = vec![record(0.0, 0.0, 1.0); model.contacts.len()];
    contacts[k[0]] = record(-100.0, 0.5 * mu * 100.0, 0.0); // closed, inside the cone
    contacts[k[1]] = record(-50.0, 0.0, 0.25); // force on an open gap
    contacts[k[2]] = record(3.0, 0.0, 0.0); // tension
    contacts[k[3]] = record(-10.0, 2.0 * mu * 10.0, 0.0); // outside the cone
    contacts[k[4]] = record(-1e-9, 0.0, 0.5); // round-off force on an open gap
    contacts[k[5]] = record(-20.0, 0.0, 5e-8); // within the gap tolerance
    let report = StepReport {
        step: 7,
        t: 3.5e-3,
        contacts,
        lcp: None,
        kinetic_energy: 0.0,
        strain_energy: 0.0,
        work: Work::default(),
    };
    checks.check_contacts(&model.contacts, &report, true);
    assert_eq!(
        (checks.open_gap_forces, checks.tensions, checks.outside_cone),
        (1, 1, 1)
    );
    let open = checks.max_open_gap_force.as_ref().unwrap();
    assert_eq!((open.value, open.step, open.gap), (50.0, 7, 0.25));
    assert_eq!(open.contact, model.contacts[k[1]].name);
    assert_eq!(checks.max_tension.as_ref().unwrap().value, 3.0);
    let cone = checks.max_cone_excess.as_ref().unwrap();
    assert!((cone.value - mu * 10.0).abs() <= 1e-12);
    assert_eq!(checks.warning_count, 3);
    assert!(checks.warnings[0].starts_with("step 7, t = 3.5e-3: contact "));
    assert!(checks.warnings[0].contains("open gap 2.5e-1"));
    // without positional complementarity (Moreau-Jean) the open gap is not checked
    let mut velocity = Invariants::new(model);
    velocity.check_contacts(&model.contacts, &report, false);
    assert_eq!((velocity.open_gap_forces, velocity.tensions), (0, 1));
    // and the summary of a run carries the invariants
    let v = serde_json::to_value(&checks).unwrap();
    assert_eq!(v["open_gap_forces"], 1);
    assert_eq!(v["max_open_gap_force"]["t"], 3.5e-3);
}

/// The 40 x 40 penalty punch (references/scenes/punch_penalty_40.toml): the elements
/// next to the apex invert (from step 15), the summary counts them and the first
/// warning names the element, the step and the time. Complementarity holds while the
/// mesh is valid; after that, top nodes of inverted elements swing under the apex by
/// about their distance to it in one step (node 1641: x from 0.08 to -0.11 and y by
/// 0.26 at t = 0.0255), and the frame kept for the step (docs/method.md section 1) no
/// longer predicts the gap: forces of up to 961 on open gaps of up to 0.22 (3
/// steps), which the summary reports. Asserted: the largest comes after the first
/// inversion, at a node of an inverted element.
#[test]
fn punch_40_inverts_elements_and_reports_complementarity() {
    let scene = Scene::load(&repo_path("references/scenes/punch_penalty_40.toml")).unwrap();
    let (summary, err) = simulate(&scene, |_, _| Ok(()));
    assert!(err.is_none(), "{err:?}");
    let checks = &summary.invariants;
    assert_eq!((checks.tensions, checks.outside_cone), (0, 0));
    let first_inverted: usize = checks.warnings[0]
        .strip_prefix("step ")
        .and_then(|w| w.split(',').next())
        .and_then(|n| n.parse().ok())
        .expect("the first warning names a step");
    if let Some(open) = &checks.max_open_gap_force {
        assert!(open.step > first_inverted, "{open:?}");
        let node = open.contact.strip_prefix("punch.").unwrap();
        assert!(
            checks.warnings.iter().any(|w| w.contains("is inverted")
                && [",", ")"]
                    .iter()
                    .any(|end| w.contains(&format!("{node}{end}")))),
            "{open:?} at no inverted element"
        );
    }
    assert!(checks.inverted_elements > 0);
    assert!(checks.min_jacobian_ratio < 0.0);
    let first = &checks.warnings[0];
    assert!(
        first.starts_with("step ")
            && first.contains(", t = ")
            && first.contains(": element ")
            && first.contains("is inverted")
            && first.contains("small-strain model has left its range"),
        "{first}"
    );
    // the shipped 10 x 10 punch inverts nothing
    let small = Scene::load(&repo_path("scenes/punch_frictionless.toml")).unwrap();
    let (summary, _) = simulate(&small, |_, _| Ok(()));
    assert_eq!(summary.invariants.inverted_elements, 0);
    assert!(summary.invariants.min_jacobian_ratio > 0.0);
    assert_eq!(summary.invariants.warning_count, 0);
}
