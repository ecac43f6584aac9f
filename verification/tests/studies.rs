//! The observed orders of the report's convergence studies and penalty sweeps
//! (reports/, issue 5 items 4-5): the same plans as `pqcontact-verification report`,
//! asserted within bands (a separate, slower test binary).

use pqcontact::scene::SceneFile;
use pqcontact_verification::convergence::Refinement;
use pqcontact_verification::penalty_limit::PenaltySweep;
use pqcontact_verification::{h_structure, punch};

fn scene(name: &str) -> (SceneFile, String) {
    let path = format!("{}/../scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let raw = SceneFile::parse(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
    (raw, path)
}

/// Fitted (max, RMS) orders of quantity `q` lie in `band`.
fn orders_in(study: &Refinement, q: usize, band: std::ops::RangeInclusive<f64>) {
    let c = &study.quantities[q];
    for (norm, p) in [("max", c.fitted_max), ("RMS", c.fitted_rms)] {
        assert!(
            band.contains(&p),
            "{} in {}: {norm} order {p} not in {band:?}",
            c.name,
            study.parameter
        );
    }
}

/// The penalty run tends to PQP as 1/eps: fitted rate within `tol` of 1, and the
/// error falls monotonically over the fitted stiffnesses (at least three).
fn rate_one(sweep: &PenaltySweep, tol: f64) {
    assert!(
        (sweep.fitted_rate - 1.0).abs() <= tol,
        "rate {}",
        sweep.fitted_rate
    );
    let fitted = sweep
        .points
        .iter()
        .filter(|p| sweep.fitted_eps.contains(&p.eps));
    let errors: Vec<f64> = fitted.map(|p| p.error).collect();
    assert!(errors.len() >= 3, "{:?}", sweep.fitted_eps);
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
}

/// H structure, 4 Hz, t in [0, 0.5] s. In dt: the trapezoidal rule is second order
/// between impacts; the mass history measured 2.25-2.27 (band [1.8, 2.7]). The
/// contact impulse history is first order (an impact starts on the step grid, so its
/// onset moves by O(dt)): measured 1.00 (band [0.9, 1.1]). Every level hits four
/// times (eight switches): the levels resolve the same impacts. In h: Hermite beams,
/// measured 2.92-3.00 for both quantities (band [2.5, 3.5]).
#[test]
fn h_structure_orders() {
    let (raw, file) = scene("h_structure_4hz");
    let (_, dt) = h_structure::dt_study(&raw, &file).unwrap();
    orders_in(&dt, 0, 1.8..=2.7);
    orders_in(&dt, 1, 0.9..=1.1);
    assert!(dt.switches.iter().all(|&s| s == 8), "{:?}", dt.switches);
    let h = h_structure::h_study(&raw, &file).unwrap();
    orders_in(&h, 0, 2.5..=3.5);
    orders_in(&h, 1, 2.5..=3.5);
}

/// The H structure's penalty sweep against plain-Newmark PQP (which chatters): over
/// the non-chattering stiffnesses 1e2-1e4 the rate measured 0.966, pulled below 1
/// by eps = 1e2, which is below k1 = 175.8 (the series-spring error k1/(k1 + eps) is
/// not yet ~ k1/eps): band 1 +- 0.06.
#[test]
fn h_structure_penalty_limit() {
    let (raw, file) = scene("h_structure_4hz");
    rate_one(&h_structure::penalty_sweep(&raw, &file).unwrap(), 0.06);
}

/// Punch, both cases. In dt (10 x 10 mesh): second order, measured 1.51-2.17
/// (the frictional strain energy lowest: stick-slip transitions); band [1.3, 2.5].
/// In h (5 to 80 elements a side, dt = 5e-4): the force jumps as each surface node
/// enters contact, measured 0.72-1.05: band [0.6, 1.3]. The penalty limit at
/// the scene's dt and remedy: rate 1.000 over eps = 1e7-1e10 (band 1 +- 0.01).
#[test]
fn punch_orders_and_penalty_limit() {
    for name in ["punch_frictionless", "punch_friction"] {
        let (raw, file) = scene(name);
        let dt = punch::dt_study(&raw, &file).unwrap();
        orders_in(&dt, 0, 1.3..=2.5);
        orders_in(&dt, 1, 1.3..=2.5);
        let h = punch::h_study(&raw, &file).unwrap();
        orders_in(&h, 0, 0.6..=1.3);
        orders_in(&h, 1, 0.6..=1.3);
        rate_one(&punch::penalty_sweep(&raw, &file).unwrap(), 0.01);
    }
}
