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
    assert_eq!(
        golden().rapier_version,
        rigid::rapier_runs::VERSION,
        "regenerate the golden data with `rigid --write-golden`"
    );
}

#[test]
fn rapier_behaves_as_its_golden_data() {
    let g = golden();
    let fresh = rigid::golden_data().expect("rapier runs");
    assert_eq!(g.rows.len(), fresh.rows.len(), "rows");
    let mut changed = Vec::new();
    for (a, b) in fresh.rows.iter().zip(&g.rows) {
        assert_eq!(
            (&a.scene, &a.quantity, a.level),
            (&b.scene, &b.quantity, b.level)
        );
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
    assert!(
        changed.is_empty(),
        "rapier's behaviour changed:\n{}",
        changed.join("\n")
    );
}

#[test]
fn exact_light_mass_on_fixed_bar_by_hand() {
    // M / m = 0.01: the mass stops within tau = M / Z = 0.01 (V = e^(-200) at 2L/c);
    // the wave e^(-sigma) comes back from the fixed end as -e^(-sigma), so with
    // sigma = s / tau, V = e^(-sigma) (-2 sigma) and F ~ 2 - 2 sigma: separation at
    // sigma = 1, t = 2 + 0.01, V = -2 / e
    let light = MassOnBar::new(0.01, 1.0, 1.0, 1.0, 1.0, FarEnd::Fixed);
    assert!(
        (light.duration() - 2.01).abs() < 1e-12,
        "{}",
        light.duration()
    );
    let v = -2.0 / std::f64::consts::E;
    assert!(
        (light.velocity_after() - v).abs() < 1e-12,
        "{}",
        light.velocity_after()
    );
    // the problem set's exact values are the ones the solutions give
    let m = problems::mass_on_bar(2.0);
    assert!(problems::exact(&problems::bar_name(2.0))[0].1 == m.duration());
}

// pqcontact's deformable-body runs against the exact solutions. The block is elastic
// (E = 1e6), so its answers carry its vibration; the tolerances are the measured
// errors (reports/rigid.md) with a margin, and the rigid-body targets where
// they apply to a stiff body too.

#[test]
fn pqcontact_block_slides_to_rest_and_converges_in_dt() {
    let exact = problems::SLIDE.stop_distance();
    let err = |dt: f64| {
        let m = rigid::pqcontact_runs::slide(dt).expect("runs");
        let d = m.get("stop distance").unwrap();
        let t = m.get("stop time").unwrap();
        // the stop is detected on the step grid
        assert!(
            (t - problems::SLIDE.stop_time()).abs() <= 1.5 * dt,
            "dt {dt}: stop time {t}"
        );
        (d - exact).abs() / exact
    };
    let (coarse, fine) = (err(1e-2), err(2.5e-3));
    // the 1% on the stop distance (measured 0.74% and 0.14%), converging
    assert!(coarse < 0.01 && fine < 0.5 * coarse, "{coarse} {fine}");
}

#[test]
fn pqcontact_block_on_the_incline_sticks_below_the_threshold() {
    let m = rigid::pqcontact_runs::incline(1e-2).expect("runs");
    let exact = problems::exact("incline");
    // to the sweep's resolution: it finds the threshold itself (the midpoint)
    let th = m.get("threshold angle (deg)").unwrap();
    assert!((th - exact[0].1).abs() < 0.125, "{th}");
    // stuck 2 deg below: only the elastic block's residual vibration moves it
    // (measured 2.7e-8 m/s after the 0.1 s weight ramp)
    let creep = m.get("creep speed 2 deg below (m/s)").unwrap();
    assert!(creep < 1e-6, "{creep}");
    // sliding 5 deg above: g (sin - mu cos) to 0.1% (measured 1.8e-5)
    let a = m.get("acceleration 5 deg above").unwrap();
    assert!(
        (a - exact[2].1).abs() < 1e-3 * exact[2].1,
        "{a} vs {}",
        exact[2].1
    );
}

#[test]
fn pqcontact_mass_on_bar_converges_to_the_characteristics_solution() {
    let ratio = 2.0;
    let exact = problems::mass_on_bar(ratio);
    let run = |n: usize| rigid::pqcontact_runs::mass_on_bar(ratio, n).expect("runs");
    let (coarse, fine) = (run(50), run(100));
    for m in [&coarse, &fine] {
        // the mass's rebound velocity from the impulse it received: 0.5% (measured
        // 0.27% and 0.05%)
        let v = m.get("mass velocity after").unwrap();
        assert!(
            (v - exact.velocity_after()).abs() < 5e-3 * exact.velocity_after().abs(),
            "{v}"
        );
    }
    // the duration within 1% at 100 elements (measured 0.61%; the FE bar's
    // dispersion lets it separate a few steps early)
    let d = fine.get("contact duration").unwrap();
    assert!(
        (d - exact.duration()).abs() < 0.01 * exact.duration(),
        "{d}"
    );
    // the force history converges (RMS error / peak: measured 0.106 -> 0.082)
    let e = |m: &problems::Measured| m.get("force history RMS error / peak").unwrap();
    assert!(e(&fine) < 0.9 * e(&coarse), "{} {}", e(&coarse), e(&fine));
}
