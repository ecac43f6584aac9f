//! Penalty contact (docs/penalty.md): hand-checked steps, the tangential force carried
//! to static equilibrium, and the limit eps -> infinity, which is the PQP solution
//! (docs/method.md section 4: the penalty adds the compliance 1/eps to W).

use crate::{block_on_floor, scene, shipped};
use pqcontact::contact::ContactState;
use pqcontact::scene::ChatterRemedy;
use pqcontact::scene::Scene;
use pqcontact::time::{ContactModel, Method, Simulation};

/// A unit point mass on a rigid floor (mu = 0.3), weight 10, horizontal load `fx`,
/// penalty `eps`, plain Newmark, dt = 0.01, Rayleigh damping C = `alpha` M.
fn block(fx: f64, eps: f64, alpha: f64) -> Simulation {
    scene(
        &(format!(
            r#"
        dimension = 2
        [time]
        dt = 0.01
        t_end = 1.0
        [contact_method]
        remedy = "none"
        law = "penalty"
        penalty = {eps}
        [damping]
        rayleigh_alpha = {alpha}
        "#
        ) + &block_on_floor(0.0, 0.0, fx, -10.0, 0.3)),
    )
    .simulation()
    .unwrap()
}

/// First step from rest, by hand: a0 = (fx, -10) (no force at zero gap), K0bar =
/// m/(beta dt^2) = 4e4, Rbar = P + M (1/(2 beta) - 1) a0 = 2 (fx, -10). Normal:
/// du_y = Rbar_y/(K0bar + eps) = -4e-4, p_n = eps du_y = -4. Tangent, fx = 2: trial
/// p_t = eps * 4/(5e4) = 0.8 <= mu |p_n| = 1.2, stick; fx = 5: trial 2 > 1.2, slip
/// with p_t = 1.2 and du_x = (10 - 1.2)/4e4. To 1e-12 (a few roundings).
#[test]
fn first_step_by_hand() {
    for (fx, state, pt, dux) in [
        (2.0, ContactState::Stick, 0.8, 8e-5),
        (5.0, ContactState::Slip, 1.2, 2.2e-4),
    ] {
        let mut sim = block(fx, 1e4, 0.0);
        let c = sim.step().unwrap().contacts[0];
        assert_eq!(c.state, state, "fx = {fx}");
        assert!(
            (c.normal_force + 4.0).abs() < 1e-12,
            "p_n {}",
            c.normal_force
        );
        assert!(
            (c.tangential_force - pt).abs() < 1e-12,
            "p_t {}",
            c.tangential_force
        );
        let u = &sim.state().u;
        assert!((u[0] - dux).abs() < 1e-16, "u_x {}", u[0]);
        assert!((u[1] + 4e-4).abs() < 1e-16, "u_y {}", u[1]);
    }
}

/// Damped to rest, a stuck block holds p_t = fx = 2 < mu N = 3 with the elastic
/// tangential displacement u_x = fx/eps: only a tangential force carried from step to
/// step can do that (one built from the step's increment alone decays to 0).
/// Slipping (fx = 5 > 3), p_t = mu N and the block reaches the terminal velocity
/// (fx - mu N)/(alpha m). Tolerances: the transients decay as exp(-alpha t / 2) =
/// exp(-50) by t = 10 s, far below the 1e-9 asserted.
#[test]
fn tangential_force_carried_to_equilibrium() {
    let (eps, alpha) = (1e4, 10.0);
    let mut sim = block(2.0, eps, alpha);
    let mut last = None;
    for _ in 0..1000 {
        last = Some(sim.step().unwrap().contacts[0]);
    }
    let c = last.unwrap();
    assert_eq!(c.state, ContactState::Stick);
    assert!(
        (c.tangential_force - 2.0).abs() < 1e-9,
        "p_t {}",
        c.tangential_force
    );
    assert!(
        (c.normal_force + 10.0).abs() < 1e-9,
        "p_n {}",
        c.normal_force
    );
    let u = &sim.state().u;
    assert!((u[0] - 2.0 / eps).abs() < 1e-12, "u_x {}", u[0]);
    assert!((u[1] + 10.0 / eps).abs() < 1e-12, "u_y {}", u[1]);

    let mut sim = block(5.0, eps, alpha);
    let mut last = None;
    for _ in 0..1000 {
        last = Some(sim.step().unwrap().contacts[0]);
    }
    let c = last.unwrap();
    assert_eq!(c.state, ContactState::Slip);
    assert!(
        (c.tangential_force - 3.0).abs() < 1e-9,
        "p_t {}",
        c.tangential_force
    );
    let v = sim.state().v[0];
    assert!((v - 2.0 / alpha).abs() < 1e-9, "v_x {v}");
}

/// `scene` with the penalty law of stiffness `eps` and plain Newmark.
fn with_penalty(name: &str, eps: Option<f64>) -> Scene {
    let mut s = shipped(name);
    let Method::Newmark {
        remedy, contact, ..
    } = &mut s.settings.method
    else {
        panic!("{name} is a Newmark scene")
    };
    *remedy = ChatterRemedy::None;
    *contact = eps.map_or(ContactModel::Pqp, |stiffness| ContactModel::Penalty {
        stiffness,
    });
    s
}

/// Interface displacement histories of a scene run to the end.
fn history(s: &Scene, probes: &[usize]) -> Vec<Vec<f64>> {
    let mut sim = s.simulation().unwrap();
    (0..s.steps())
        .map(|_| {
            sim.step().unwrap();
            probes.iter().map(|&d| sim.state().u[d]).collect()
        })
        .collect()
}

/// The penalty limit: the largest displacement difference from the PQP run (same
/// scene, plain Newmark) over the whole history falls as 1/eps, by a factor 10 per
/// decade within 5%, from the first decade where the penalty run makes the same
/// open/close decisions as PQP: eps = 1e4 for the identical bars, 1e8 for E1 = 49
/// (below that its chatter differs), 1e5 for the punch with and without friction.
/// Measured factors 9.99-10.00.
#[test]
fn penalty_converges_to_pqp_as_one_over_eps() {
    for (name, from) in [
        ("bar_impact", 4),
        ("bar_impact_dissimilar", 8),
        ("punch_frictionless", 5),
        ("punch_friction", 5),
    ] {
        let hard = with_penalty(name, None);
        assert!(matches!(
            hard.settings.method,
            Method::Newmark {
                remedy: ChatterRemedy::None,
                contact: ContactModel::Pqp,
                ..
            }
        ));
        let n = hard.model.n_dofs();
        let every: Vec<usize> = (0..n).collect();
        let reference = history(&hard, &every);
        let errors: Vec<f64> = (from..=9)
            .map(|k| {
                let pen = history(&with_penalty(name, Some(10f64.powi(k))), &every);
                pen.iter()
                    .flatten()
                    .zip(reference.iter().flatten())
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            })
            .collect();
        for (k, w) in errors.windows(2).enumerate() {
            let factor = w[0] / w[1];
            assert!(
                (9.5..=10.5).contains(&factor),
                "{name}: error {:.3e} at eps 1e{} -> {:.3e}, factor {factor}",
                w[0],
                from as usize + k,
                w[1]
            );
        }
    }
}
