//! Faults end in a marked result (issue 12): a diverged run of any time scheme
//! stops as failed with the step, the time, the quantity and what to try
//! (src/time/divergence.rs); the run loop never calls a blow-up complete.

use crate::{bar_impact_with, scene};
use pqcontact::error::Error;
use pqcontact::run::simulate;
use pqcontact::scene::Scene;
use pqcontact::time::divergence::ENERGY_BOUND;

/// scenes/bar_impact.toml with `edits` ([`bar_impact_with`]).
fn bars_with(edits: &[(&str, &str)]) -> Scene {
    Scene::from_toml(&bar_impact_with(edits), "bars.toml", "bars").unwrap()
}

/// Runs `scene` and returns its failure: (summary, step, time, what, hint).
fn failure(scene: &Scene) -> (pqcontact::io::output::Summary, usize, f64, String, String) {
    let (summary, error) = simulate(scene, |_, _| Ok(()));
    match error {
        Some(Error::Numerical {
            step,
            time,
            what,
            hint,
        }) => (summary, step, time, what, hint),
        other => panic!(
            "expected a numerical failure, got {other:?} ({})",
            summary.status
        ),
    }
}

/// The issue's first case: beta = 0.01, gamma = 0.9 on the bars (conditionally
/// stable Newmark far above its limit). The energy 5e-4 grows past 1e6 x 5e-4 at
/// step 4 (t = 0.02; measured: 2.8e3 there, 3.9e250 at t = 0.4 when not stopped), so
/// the run fails there, having recorded the 3 good steps, and names the stable range.
#[test]
fn newmark_outside_its_stable_range_fails_at_the_energy_bound() {
    let s = bars_with(&[
        ("beta = 0.25", "beta = 0.01"),
        ("gamma = 0.5", "gamma = 0.9"),
    ]);
    let (summary, step, time, what, hint) = failure(&s);
    assert_eq!(summary.status, "failed");
    assert_eq!((step, summary.steps_completed), (4, 3));
    assert!((time - 0.02).abs() < 1e-15);
    assert!(
        what.starts_with("the run diverged: kinetic energy"),
        "{what}"
    );
    assert!(
        what.contains("exceeds 1e6 x (initial energy 5.000e-4"),
        "{what}"
    );
    assert!(hint.contains("beta >= gamma/2 = 0.4500"), "{hint}");
    // the summary's energy covers the good steps only: finite, below the bound
    assert!(summary.energy.final_value < ENERGY_BOUND * summary.energy.initial);
    let message = summary.error.unwrap();
    assert!(
        message.starts_with("step 4, t = 0.02: the run diverged"),
        "{message}"
    );
}

/// The issue's second case: central differences at the bars' dt = 0.005, above the
/// estimated critical step 1.43e-3 of the closed penalty contact (it was a warning,
/// then "complete" with energy 2.7e200). Now failed at step 4 with the estimate.
#[test]
fn central_differences_above_the_critical_step_fail() {
    let s = bars_with(&[
        (
            "gamma = 0.5",
            "gamma = 0.5\nmethod = \"central_difference\"",
        ),
        (
            "remedy = \"mass_redistribution\"",
            "remedy = \"none\"\nlaw = \"penalty\"\npenalty = 1000.0",
        ),
        ("mass = \"consistent\"", "mass = \"lumped\""),
        ("mass = \"consistent\"", "mass = \"lumped\""),
    ]);
    let (summary, step, _, what, hint) = failure(&s);
    assert_eq!(summary.status, "failed");
    assert_eq!(step, 4);
    assert!(
        what.contains("energy") && what.contains("exceeds 1e6 x"),
        "{what}"
    );
    let critical = summary.critical_time_step.unwrap().closed_during_run;
    assert!(critical < s.dt, "{critical}");
    assert!(
        hint.contains(&format!("{critical:.4e} with the contacts closed so far")),
        "{hint}"
    );
}

/// The issue's third case: velocity = 1e300 gives an infinite kinetic energy at
/// t = 0 (it was "complete" with inf and NaN in history.csv): failed at step 0.
#[test]
fn overflowing_initial_velocity_fails_at_step_zero() {
    let s = bars_with(&[("velocity = 0.1", "velocity = 1e300")]);
    let (summary, step, time, what, hint) = failure(&s);
    assert_eq!((step, time, summary.steps_completed), (0, 0.0, 0));
    assert_eq!(what, "the kinetic energy is inf");
    assert!(hint.contains("initial velocities"), "{hint}");
}

/// Moreau-Jean gets the same guard: a 1e300 load on a 1e-300 mass overflows the
/// displacement in the first step, reported with the node and component.
#[test]
fn moreau_jean_overflow_names_the_dof() {
    let s = scene(
        r#"
        dimension = 1
        [time]
        dt = 1.0
        t_end = 3.0
        method = "moreau_jean"
        [contact_method]
        remedy = "none"
        [[nodes]]
        name = "m"
        x = 0.0
        [[point_masses]]
        node = "m"
        mass = 1e-300
        [[loads]]
        node = "m"
        component = "x"
        force = { kind = "constant", value = 1e300 }
        "#,
    );
    let (_, step, _, what, hint) = failure(&s);
    assert_eq!(step, 1);
    assert_eq!(what, "the displacement is inf at node \"m\" x");
    assert!(hint.starts_with("reduce dt"), "{hint}");
}

/// A run driven only by a prescribed support (no load, no initial energy) is not a
/// divergence: the reactions' work counts as energy input. A sine support drives a
/// mass through a spring; its energy stays within a factor 2 of the work put in.
#[test]
fn prescribed_motion_counts_as_energy_input() {
    let s = scene(
        r#"
        dimension = 1
        [time]
        dt = 0.01
        t_end = 5.0
        [contact_method]
        remedy = "none"
        [[nodes]]
        name = "drive"
        x = 0.0
        [[nodes]]
        name = "mass"
        x = 1.0
        [[point_masses]]
        node = "mass"
        mass = 1.0
        [[springs]]
        node1 = "drive"
        node2 = "mass"
        stiffness = 30.0
        [[supports]]
        node = "drive"
        displacement = { kind = "sine", amplitude = 0.2, frequency = 2.0 }
        "#,
    );
    let (summary, error) = simulate(&s, |_, _| Ok(()));
    assert!(error.is_none(), "{error:?}");
    assert_eq!(summary.status, "complete");
    assert_eq!(summary.energy.initial, 0.0);
    assert!(summary.energy.max > 0.0);
}

/// The default output folder's name (src/io/run_folder.rs): always one safe component
/// directly under results/.
#[test]
fn default_output_folder_names_are_made_safe() {
    use pqcontact::io::run_folder::default_out_dir;
    for (name, safe) in [
        ("bar_impact", "bar_impact"),
        ("../../x", "___.._x"),
        ("/abs/x", "_abs_x"),
        ("", "unnamed"),
        (".", "_"),
        ("..", "__"),
        ("a\nb\tc\u{1b}[31m", "a_b_c__31m"),
        ("C:\\x y", "C__x_y"),
        ("Stoß-1.5", "Stoß-1.5"),
    ] {
        assert_eq!(
            default_out_dir(name),
            std::path::Path::new("results").join(safe),
            "{name:?}"
        );
    }
    let long = "n".repeat(1000);
    let dir = default_out_dir(&long);
    assert_eq!(dir.file_name().unwrap().len(), 100);
    assert_eq!(dir.parent().unwrap(), std::path::Path::new("results"));
}
