//! The rigid comparison (issue 14): rapier's behaviour against its golden data, and
//! pqcontact's deformable-body runs against the exact solutions.

use pqcontact_verification::exact::rigid::{FarEnd, MassOnBar};
use pqcontact_verification::rigid::{self, problems, Comparison};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn golden() -> Comparison {
    let path = root().join(rigid::GOLDEN);
    let text = std::fs::read_to_string(&path).expect("the golden file");
    serde_json::from_str(&text).expect("golden JSON")
}

/// rapier is deterministic here (no `parallel` feature), so a run repeats its golden
/// values to round-off; 1e-3 relative (plus 1e-9 absolute, for quantities that are 0)
/// lets libm differences through and catches a change of behaviour (a new solver
/// default, restitution or friction rule), naming the scene and quantity.
const REL: f64 = 1e-3;
const ABS: f64 = 1e-9;

fn close(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() <= REL * b.abs() + ABS,
        (None, None) => true,
        _ => false,
    }
}

#[test]
fn rapier_version_matches_the_lock_file_and_the_golden_data() {
    let lock = std::fs::read_to_string(root().join("Cargo.lock")).expect("Cargo.lock");
    let entry = lock
        .split("[[package]]")
        .find(|p| p.contains("name = \"rapier2d-f64\""))
        .expect("rapier2d-f64 in Cargo.lock");
    assert!(
        entry.contains(&format!("version = \"{}\"", rigid::rapier_runs::VERSION)),
        "rapier_runs::VERSION = {} is not the locked version:{entry}",
        rigid::rapier_runs::VERSION
    );
    assert_eq!(golden().rapier_version, rigid::rapier_runs::VERSION, "regenerate the golden data with `rigid --write-golden`");
}

#[test]
fn rapier_behaves_as_its_golden_data() {
    let g = golden();
    let fresh = rigid::compare(&rigid::golden_plan()).expect("rapier runs");
    assert_eq!(g.rows.len(), fresh.rows.len(), "rows");
    let mut changed = Vec::new();
    for (a, b) in fresh.rows.iter().zip(&g.rows) {
        assert_eq!((&a.scene, &a.quantity, a.level), (&b.scene, &b.quantity, b.level));
        if !close(a.rapier, b.rapier) {
            changed.push(format!(
                "{} / {} (level {}): rapier gives {:?}, golden {:?}",
                a.scene, a.quantity, a.level, a.rapier, b.rapier
            ));
        }
    }
    for (a, b) in fresh.stack.iter().zip(&g.stack) {
        for (q, x, y) in [
            ("drift", a.drift, b.drift),
            ("lateral", a.lateral, b.lateral),
            ("jitter", a.jitter, b.jitter),
            ("penetration", a.penetration, b.penetration),
        ] {
            if !close(Some(x), Some(y)) {
                changed.push(format!(
                    "stack of {} ({}) / {q}: rapier gives {x}, golden {y}",
                    a.boxes, a.setting
                ));
            }
        }
    }
    assert!(changed.is_empty(), "rapier's behaviour changed:\n{}", changed.join("\n"));
}

#[test]
fn exact_light_mass_on_fixed_bar_by_hand() {
    // M / m = 0.01: the mass stops within tau = M / Z = 0.01 (V = e^(-200) at 2L/c);
    // the wave e^(-sigma) comes back from the fixed end as -e^(-sigma), so with
    // sigma = s / tau, V = e^(-sigma) (-2 sigma) and F ~ 2 - 2 sigma: separation at
    // sigma = 1, t = 2 + 0.01, V = -2 / e
    let light = MassOnBar::new(0.01, 1.0, 1.0, 1.0, 1.0, FarEnd::Fixed);
    assert!((light.duration() - 2.01).abs() < 1e-12, "{}", light.duration());
    let v = -2.0 / std::f64::consts::E;
    assert!((light.velocity_after() - v).abs() < 1e-12, "{}", light.velocity_after());
    // the problem set's exact values are the ones the solutions give
    let m = problems::mass_on_bar(2.0);
    assert!(problems::exact(&problems::bar_name(2.0))[0].1 == m.duration());
}
