//! Explicit central differences with penalty contact (src/time/explicit.rs): the
//! estimated critical time step against the measured stability limit, and second
//! order convergence to the implicit penalty solution.

use crate::{block_on_floor, repo_path, scene};
use pqcontact::scene::Scene;
use pqcontact::time::explicit::{sdof_critical_step, CentralDifference};
use pqcontact::time::{ContactModel, Method, TimeMethod};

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
fn stable(
    model: &pqcontact::fem::model::Model,
    dt: f64,
    eps: f64,
    steps: usize,
    bound: f64,
) -> bool {
    let mut sim = CentralDifference::new(model.clone(), dt, Some(eps)).unwrap();
    (0..steps).all(|_| {
        sim.step()
            .is_ok_and(|r| r.kinetic_energy + r.strain_energy <= 10.0 * bound)
    })
}

/// The measured stability limit: bisection on dt between 0.5 and 2 times the
/// estimate, 2000 steps per trial (a growth factor per step of 1.0012 already
/// reaches 10x: the measured limit is sharp to about 1e-4).
fn measured_limit(model: &pqcontact::fem::model::Model, eps: f64, bound: f64) -> f64 {
    let est = CentralDifference::new(model.clone(), 1.0, Some(eps))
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
    let est = CentralDifference::new(s.model.clone(), 1e-3, Some(1e-9))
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
        "#,
            &block_on_floor(0.0, 0.0, 0.0, -10.0, 0.0),
        ]
        .concat(),
    );
    let est = CentralDifference::new(s.model.clone(), 1e-3, Some(1e4))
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
    let Method::Newmark { contact, .. } = &mut reference.settings.method else {
        panic!("the implicit reference is a Newmark scene")
    };
    *contact = ContactModel::Penalty { stiffness: eps };
    reference.dt = 7.8125e-7;
    let mut sim = reference.simulation().unwrap();
    for _ in 0..reference.steps() {
        sim.step().unwrap();
    }
    let u_ref = sim.state().u.clone();
    let errors: Vec<f64> = [1.25e-4, 6.25e-5, 3.125e-5]
        .iter()
        .map(|&dt| {
            let mut cd = CentralDifference::new(s.model.clone(), dt, Some(eps)).unwrap();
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
    let err = CentralDifference::new(consistent.model.clone(), 1e-3, Some(400.0))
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
        assert_eq!(summary.method, TimeMethod::CentralDifference);
        // Newmark's beta and gamma are not this method's: summary.json leaves them out
        let json = serde_json::to_value(&summary).unwrap();
        assert_eq!(
            (json["method"].as_str(), json["remedy"].as_str()),
            (Some("central_difference"), Some("none"))
        );
        assert!(
            json.get("beta").is_none() && json.get("gamma").is_none(),
            "{json}"
        );
        assert_eq!(json["penalty"].as_f64(), Some(400.0));
        assert_eq!(
            summary.warning.is_some(),
            warned,
            "dt = {dt}: {:?}",
            summary.warning
        );
    }
}

/// Spectral radius of one step of the scheme on u'' + 2 xi omega u' + omega^2 u = 0
/// (src/time/explicit.rs, [`sdof_critical_step`]): on (u_n, dt w_n), w_n the half-step
/// velocity v* that the damping sees, [[1, 1], [-W^2, 1 - 2 xi W - W^2]], W = omega dt,
/// its eigenvalues computed by faer.
fn sdof_spectral_radius(omega: f64, xi: f64, dt: f64) -> f64 {
    let w = omega * dt;
    let a = faer::mat![[1.0, 1.0], [-w * w, 1.0 - 2.0 * xi * w - w * w]];
    a.eigenvalues()
        .unwrap()
        .iter()
        .map(|z| z.re.hypot(z.im))
        .fold(0.0, f64::max)
}

/// The one-mode limit (2/omega)(sqrt(1 + xi^2) - xi) is where the amplification
/// matrix's spectral radius passes 1, from undamped to the H structure's xi = 19:
/// at most 1 + 1e-12 (round-off of a unit-modulus pair) at 0.999 of it, above 1 + 1e-4
/// at 1.001 of it (by the closed-form roots of trace and determinant: 1.094 undamped,
/// 1.019, 1.0028, 1.0020 for xi = 0.1, 1, 19).
#[test]
fn sdof_critical_step_is_where_the_spectral_radius_passes_one() {
    let omega = 3.0;
    for xi in [0.0, 0.1, 1.0, 19.0] {
        let dt = sdof_critical_step(omega, xi);
        let below = sdof_spectral_radius(omega, xi, 0.999 * dt);
        let above = sdof_spectral_radius(omega, xi, 1.001 * dt);
        assert!(below <= 1.0 + 1e-12, "xi {xi}: {below}");
        assert!(above > 1.0 + 1e-4, "xi {xi}: {above}");
    }
}

/// Whether 20000 steps of size `dt` stay bounded: the largest energy over the second
/// 10000 at most twice that over the first (a stable, possibly decaying motion
/// repeats or shrinks; an unstable one grows by its radius^10000).
fn bounded(model: &pqcontact::fem::model::Model, dt: f64) -> bool {
    let mut sim = CentralDifference::new(model.clone(), dt, Some(1.0)).unwrap();
    let mut max = [0.0f64; 2];
    for k in 0..20_000 {
        match sim.step() {
            // the run loop's divergence guard is not here: an overflow is unbounded
            Ok(r) if (r.kinetic_energy + r.strain_energy).is_finite() => {
                max[k / 10_000] = max[k / 10_000].max(r.kinetic_energy + r.strain_energy)
            }
            _ => return false,
        }
    }
    max[1] <= 2.0 * max[0]
}

/// A point mass (m = 1) on a spring (k = 4) and a dashpot (c = 4 xi): omega = 2, so
/// the estimate is the one-mode limit (to 1e-9; a one-dof Lanczos is exact), and a
/// long run of the stepper from v0 = 1 stays bounded at 0.99 of it and not at 1.01
/// for xi = 0, 0.5, 5.
#[test]
fn sdof_run_is_stable_up_to_the_one_mode_limit() {
    for xi in [0.0, 0.5, 5.0] {
        let s = scene(&format!(
            r#"
            dimension = 1
            [time]
            dt = 0.01
            t_end = 1.0
            [contact_method]
            remedy = "none"
            [[nodes]]
            name = "m"
            x = 0.0
            velocity = 1.0
            [[point_masses]]
            node = "m"
            mass = 1.0
            [[springs]]
            node1 = "m"
            stiffness = 4.0
            {}
            "#,
            if xi > 0.0 {
                format!("[[dashpots]]\nnode1 = \"m\"\ndamping = {}", 4.0 * xi)
            } else {
                String::new()
            }
        ));
        let limit = sdof_critical_step(2.0, xi);
        let est = CentralDifference::new(s.model.clone(), 1e-3, Some(1.0))
            .unwrap()
            .critical_time_step();
        assert!(
            (est / limit - 1.0).abs() < 1e-9,
            "xi {xi}: {est} vs {limit}"
        );
        assert!(bounded(&s.model, 0.99 * limit), "xi {xi}");
        assert!(!bounded(&s.model, 1.01 * limit), "xi {xi}");
    }
}

/// A unit mass dropped from 0.05 under its weight 10 onto a penalty floor (eps =
/// 1e4): with every contact closed the estimate is 2 sqrt(m/eps) = 0.02 from the
/// start; with the contacts closed during the run it has no mode (no estimate,
/// infinite) until the mass lands at t = 0.1, then the same 0.02 (to 1e-9).
#[test]
fn closed_during_run_estimate_follows_the_closed_contacts() {
    for (t_end, landed) in [("0.05", false), ("0.3", true)] {
        let s = scene(
            &(format!(
                r#"
            dimension = 2
            [time]
            dt = 0.001
            t_end = {t_end}
            method = "central_difference"
            [contact_method]
            remedy = "none"
            law = "penalty"
            penalty = 1e4
            "#
            ) + &block_on_floor(0.05, 0.0, 0.0, -10.0, 0.0)),
        );
        let (summary, err) = pqcontact::run::simulate(&s, |_, _| Ok(()));
        assert!(err.is_none(), "{err:?}");
        let c = summary
            .critical_time_step
            .expect("central differences report it");
        assert!((c.all_closed - 0.02).abs() < 1e-9 * 0.02, "{c:?}");
        if landed {
            assert!((c.closed_during_run - 0.02).abs() < 1e-9 * 0.02, "{c:?}");
        } else {
            assert!(c.closed_during_run.is_infinite(), "{c:?}");
        }
    }
}
