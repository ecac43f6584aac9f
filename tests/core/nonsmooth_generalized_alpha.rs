//! The nonsmooth generalized-alpha scheme (docs/method.md section 5.15): second order
//! in a smooth phase, generalized-alpha itself without contact, no penetration and the
//! release on the shipped bars against the exact solution (section 6), the energy
//! balance with the impact dissipation, Newton's law and Coulomb's law in the velocity
//! jump, and the scene errors of its keys.

use crate::generalized_alpha::{forced_exact, slope};
use crate::{block_on_floor, oscillator_scene, repo_path, scene, SINE_LOAD};
use pqcontact::scene::Scene;
use pqcontact::time::{Method, StepReport, TimeMethod};

/// The text of scenes/`name`.toml run by the nonsmooth generalized-alpha scheme at
/// `rho_inf` (remedy "none": the scheme is its own remedy), with `extra` appended to
/// `[time]`.
fn shipped_nsga(name: &str, rho_inf: f64, extra: &str) -> String {
    let mut text = std::fs::read_to_string(repo_path(&format!("scenes/{name}.toml"))).unwrap();
    let time = format!(
        "gamma = 0.5\nmethod = \"nonsmooth_generalized_alpha\"\nrho_inf = {rho_inf:?}\n{extra}"
    );
    assert!(text.contains("gamma = 0.5"));
    text = text.replacen("gamma = 0.5", &time, 1);
    for remedy in ["\"mass_redistribution\"", "\"contact_stabilized\""] {
        text = text.replacen(&format!("remedy = {remedy}"), "remedy = \"none\"", 1);
    }
    text
}

/// Every step's report of `scene`, the initial one first.
fn reports(scene: &Scene) -> Vec<StepReport> {
    let mut s = scene.stepper().unwrap();
    let mut out = vec![s.initial_report()];
    for _ in 0..scene.steps() {
        out.push(s.step().unwrap());
    }
    out
}

/// kinetic + strain - initial - (external - viscous + contact - algorithmic - impact)
/// at every step, largest in magnitude.
fn balance_gap(reports: &[StepReport]) -> f64 {
    let e0 = reports[0].kinetic_energy + reports[0].strain_energy;
    reports
        .iter()
        .map(|r| r.kinetic_energy + r.strain_energy - e0 - r.work.balance())
        .fold(0.0, |m: f64, g| m.max(g.abs()))
}

/// The forced oscillator of tests/core/generalized_alpha.rs (m = 2, k = 50, F = 10,
/// Omega = pi, v0 = 1, exact solution `forced_exact`) run by `method` at `rho_inf`.
fn oscillator(method: &str, rho_inf: f64, dt: f64) -> Scene {
    let time = format!("dt = {dt}\nt_end = 2.0\nmethod = \"{method}\"\nrho_inf = {rho_inf:?}");
    oscillator_scene(
        &time,
        &format!("[contact_method]\nremedy = \"none\"\n{SINE_LOAD}"),
    )
}

/// In a smooth phase (no contact) the scheme is generalized-alpha: second order, the
/// error in (u, v/omega) at t = 2 over dt = 0.02 to 0.0025 (three halvings, omega dt
/// <= 0.1) fitted with a slope within 0.1 of 2 (a first-order term anywhere would
/// give 1), at rho_inf = 0, 0.5, 0.9 and 1; and every step equals the
/// generalized-alpha run's energies to 1e-10 of the energy (the same equations in the
/// same order: only round-off of K u, formed afresh here and updated from K du there,
/// differs; it random-walks, measured up to 1.2e-12 over 800 steps).
#[test]
fn second_order_in_a_smooth_phase() {
    for rho in [0.0, 0.5, 0.9, 1.0] {
        let points: Vec<(f64, f64)> = [0.02, 0.01, 0.005, 0.0025]
            .iter()
            .map(|&dt| {
                let ns = reports(&oscillator("nonsmooth_generalized_alpha", rho, dt));
                let ga = reports(&oscillator("generalized_alpha", rho, dt));
                for (a, b) in ns.iter().zip(&ga) {
                    let d = (a.kinetic_energy - b.kinetic_energy).abs()
                        + (a.strain_energy - b.strain_energy).abs();
                    let e = b.kinetic_energy + b.strain_energy;
                    assert!(d < 1e-10 * e, "rho {rho}, dt {dt}, step {}: {d}", a.step);
                }
                let mut s = oscillator("nonsmooth_generalized_alpha", rho, dt)
                    .stepper()
                    .unwrap();
                for _ in 0..(2.0 / dt).round() as usize {
                    s.step().unwrap();
                }
                let st = s.state();
                let (u, v) = forced_exact(st.t);
                let err = ((st.u[0] - u).powi(2) + ((st.v[0] - v) / 5.0).powi(2)).sqrt();
                (dt, err)
            })
            .collect();
        let p = slope(&points);
        assert!((p - 2.0).abs() < 0.1, "rho {rho}: slope {p}, {points:?}");
    }
}

/// No penetration at position level: the gap at every step of the shipped bars
/// (identical, and E1 = 49) is >= -1e-12 at rho_inf = 0.5 and 0.9 (the position
/// correction leaves the linearised gap, exact for a 1-D node pair, at the LCP's
/// lambda >= 0; what remains is round-off of displacements of order 1e-2); and the
/// energy balance closes at every step to 1e-12 of the initial energy (round-off of
/// the sums over 80 steps), the impact dissipation included.
#[test]
fn no_penetration_and_a_closed_balance_on_the_shipped_bars() {
    for name in ["bar_impact", "bar_impact_dissimilar"] {
        for rho in [0.5, 0.9] {
            let bars = scene(&shipped_nsga(name, rho, ""));
            let r = reports(&bars);
            for rep in &r {
                let gap = rep.contacts[0].gap;
                assert!(
                    gap >= -1e-12,
                    "{name} rho {rho} step {}: gap {gap}",
                    rep.step
                );
            }
            let e0 = r[0].kinetic_energy + r[0].strain_energy;
            let gap = balance_gap(&r);
            assert!(gap < 1e-12 * e0, "{name} rho {rho}: balance off by {gap}");
            let impact = r.last().unwrap().work.impact;
            assert!(
                impact > 0.0,
                "{name} rho {rho}: impact dissipation {impact}"
            );
        }
    }
}

/// The two-bar impact against the exact solution (docs/method.md section 6) at the
/// paper's discretisation (40 consistent elements a bar, Courant 2), e = 0. The bars
/// touch at t = 0 with the approach velocity, so the first thing the scheme does is
/// the jump of the contact nodes at t = 0+ (its impact dissipation, 1.80e-6 = 0.36%
/// of the initial energy, then stays constant); the contact is then lasting.
/// Identical bars (exact: one interval, release 2L/c = 0.2): one interval, released
/// within 2 steps of 0.2 (measured 1 step late at both rho_inf); energy error in
/// (-1%, 0) at rho_inf = 0.9 (measured -0.52%) and (-4%, -1%) at 0.5 (measured
/// -2.65%: the algorithmic dissipation of the ringing the impact leaves).
/// E1 = 49 (exact: one interval, release 2 L1/c1 = 2/7): the weak compression after
/// the relief wave of t = 0.2 is lost for three steps (measured two intervals, the
/// gap open on [0.22, 0.235] at 0.9 and [0.225, 0.24] at 0.5; mass redistribution
/// opens it twice there, section 6), so at most two intervals, and the last release
/// within 2 steps of 2/7 (measured -0.14 and -1.14 steps); energy in (-1%, 0) at 0.9
/// (measured -0.49%) and (-4%, -1%) at 0.5 (measured -2.05%).
#[test]
fn bar_impacts_against_the_exact_release() {
    let cases = [
        (
            "bar_impact",
            0.2,
            1,
            [(0.9, -0.01..0.0), (0.5, -0.04..-0.01)],
        ),
        (
            "bar_impact_dissimilar",
            2.0 / 7.0,
            2,
            [(0.9, -0.01..0.0), (0.5, -0.04..-0.01)],
        ),
    ];
    for (name, exact, intervals, bands) in cases {
        for (rho, band) in bands {
            let bars = scene(&shipped_nsga(name, rho, ""));
            let run = pqcontact::run(&bars);
            assert!(run.error.is_none(), "{:?}", run.error);
            let c = &run.summary.contacts[0];
            let n = c.closed_intervals.len();
            assert!(
                (1..=intervals).contains(&n),
                "{name} rho {rho}: {:?}",
                c.closed_intervals
            );
            let release = c.closed_intervals[n - 1].1.expect("released");
            assert!(
                (release - exact).abs() <= 2.0 * bars.dt + 1e-12,
                "{name} rho {rho}: release {release}"
            );
            let e = &run.summary.energy;
            let rel = (e.final_value - e.initial) / e.initial;
            assert!(band.contains(&rel), "{name} rho {rho}: energy error {rel}");
        }
    }
}

/// A unit point mass dropped on a rigid floor (weight 10, from y = 0.05 at rest, so
/// the impact speed is 1) with restitution e = 0.5: in the step that hits, the jump
/// sets the normal velocity to -e times the approach velocity at the start of the
/// step (Newton's law at velocity level, to round-off 1e-12), and the energy balance
/// closes with the impact dissipation at every step to 1e-12.
#[test]
fn newton_restitution_in_the_jump() {
    let text = format!(
        "dimension = 2\n[time]\ndt = 0.001\nt_end = 0.2\nmethod = \"nonsmooth_generalized_alpha\"\nrho_inf = 0.8\nrestitution = 0.5\n[contact_method]\nremedy = \"none\"\n{}",
        block_on_floor(0.05, 0.0, 0.0, -10.0, 0.0)
    );
    let s = scene(&text);
    let mut stepper = s.stepper().unwrap();
    let mut hit = None;
    let mut before = stepper.state().v[1];
    let mut reports = vec![stepper.initial_report()];
    for _ in 0..s.steps() {
        let r = stepper.step().unwrap();
        let after = stepper.state().v[1];
        if hit.is_none() && after > 0.0 && before < 0.0 {
            hit = Some((before, after));
        }
        before = after;
        reports.push(r);
    }
    let (b, a) = hit.expect("the block bounces");
    assert!((a + 0.5 * b).abs() < 1e-12, "approach {b}, rebound {a}");
    assert!(balance_gap(&reports) < 1e-12, "{}", balance_gap(&reports));
}

/// Coulomb's law in the jump and in the smooth step: the block of
/// [`newton_restitution_in_the_jump`] with a horizontal speed 1 and friction 0.3,
/// e = 0. In the step that hits, the jump changes the tangential velocity by mu
/// times the normal velocity it removes (sliding, to 1e-12; the smooth part of that
/// step changes v_y by -g dt exactly and v_x not at all, since generalized-alpha
/// integrates a constant force exactly); afterwards the block slides with the smooth
/// PQP friction force mu m g and sticks; the balance closes to 1e-12.
#[test]
fn coulomb_friction_in_the_jump_and_the_smooth_step() {
    let (dt, mu, g) = (0.001, 0.3, 10.0);
    let text = format!(
        "dimension = 2\n[time]\ndt = {dt}\nt_end = 0.6\nmethod = \"nonsmooth_generalized_alpha\"\nrho_inf = 0.8\n[contact_method]\nremedy = \"none\"\n{}",
        block_on_floor(0.05, 1.0, 0.0, -g, mu)
    );
    let s = scene(&text);
    let mut stepper = s.stepper().unwrap();
    let mut reports = vec![stepper.initial_report()];
    let mut checked = false;
    for _ in 0..s.steps() {
        let v_old = stepper.state().v.clone();
        let r = stepper.step().unwrap();
        let v = stepper.state().v.clone();
        if !checked && v[1] > -1e-9 && v_old[1] < -0.5 {
            let removed = v[1] - (v_old[1] - g * dt);
            let dvx = v[0] - v_old[0];
            assert!(
                (dvx + mu * removed).abs() < 1e-12,
                "dvx {dvx}, removed {removed}"
            );
            checked = true;
        }
        reports.push(r);
    }
    assert!(checked, "no impact step found");
    let last = reports.last().unwrap();
    assert!(
        stepper.state().v[0].abs() < 1e-12,
        "{:?}",
        stepper.state().v
    );
    assert_ne!(
        last.contacts[0].state,
        pqcontact::contact::ContactState::Open
    );
    assert!(balance_gap(&reports) < 1e-12, "{}", balance_gap(&reports));
}

/// The message of the scene `text` (valid but for the edit) when it is refused.
fn refused(text: &str) -> String {
    match Scene::from_toml(text, "test.toml", "test") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Its keys: rho_inf or alpha_m/alpha_f as for generalized-alpha, restitution in
/// [0, 1] (default 0); remedy "none" only (the default mass redistribution and the
/// contact-stabilised scheme are refused, naming the field), the PQP law only, no
/// theta, no lcp.solver; a model without mass at a node is refused by the scheme.
#[test]
fn scene_keys_and_errors() {
    let ok = scene(&shipped_nsga("bar_impact", 0.5, "restitution = 0.3"));
    let Method::NonsmoothGeneralizedAlpha { alpha, restitution } = ok.settings.method else {
        panic!("{:?}", ok.settings.method);
    };
    assert_eq!(restitution, 0.3);
    assert!((alpha.alpha_f - 1.0 / 3.0).abs() < 1e-15, "{alpha:?}");
    assert_eq!(
        ok.settings.method.kind(),
        TimeMethod::NonsmoothGeneralizedAlpha
    );
    let explicit = scene(&shipped_nsga("bar_impact", 0.5, "").replace(
        "rho_inf = 0.5",
        "alpha_m = 0.0\nalpha_f = 0.3333333333333333",
    ));
    assert!(matches!(
        explicit.settings.method,
        Method::NonsmoothGeneralizedAlpha { restitution, .. } if restitution == 0.0
    ));

    let cases: [(String, &str); 8] = [
        (
            shipped_nsga("bar_impact", 0.5, "restitution = 1.5"),
            "time.restitution = 1.5: must be in [0, 1]",
        ),
        (
            shipped_nsga("bar_impact", 1.5, ""),
            "time.rho_inf = 1.5: must be in [0, 1]",
        ),
        (
            shipped_nsga("bar_impact", 0.5, "theta = 0.7"),
            "time.theta = 0.7: belongs to Moreau-Jean",
        ),
        (
            shipped_nsga("bar_impact", 0.5, "").replace("rho_inf = 0.5", "alpha_m = 0.1"),
            "time.alpha_m = 0.1: needs time.alpha_f too",
        ),
        (
            shipped_nsga("bar_impact", 0.5, "").replace("remedy = \"none\"", "remedy = \"contact_stabilized\""),
            "contact_method.remedy = contact_stabilized: the nonsmooth generalized-alpha scheme is its own remedy",
        ),
        (
            shipped_nsga("bar_impact", 0.5, "").replace("remedy = \"none\"\n", ""),
            "contact_method.remedy = mass_redistribution: the nonsmooth generalized-alpha scheme is its own remedy and needs mass at every node",
        ),
        (
            shipped_nsga("bar_impact", 0.5, "")
                .replace("remedy = \"none\"", "remedy = \"none\"\nlaw = \"penalty\"\npenalty = 1e4"),
            "contact_method.law = penalty: the nonsmooth generalized-alpha scheme enforces the contact at position and velocity level without penalty",
        ),
        (
            shipped_nsga("bar_impact", 0.5, "") + "\n[lcp]\nsolver = \"pgs\"\n",
            "lcp.solver = \"pgs\": chooses the LCP solver of Newmark",
        ),
    ];
    for (text, expected) in &cases {
        let msg = refused(text);
        assert!(msg.contains(expected), "expected {expected:?} in {msg}");
        assert_eq!(msg.lines().count(), 1, "{msg}");
    }
    // restitution under generalized-alpha belongs to the impulse methods
    let msg = refused(
        &shipped_nsga("bar_impact", 0.5, "restitution = 0.2").replace(
            "method = \"nonsmooth_generalized_alpha\"",
            "method = \"generalized_alpha\"",
        ),
    );
    assert!(
        msg.contains("time.restitution = 0.2: belongs to the impulse methods"),
        "{msg}"
    );

    // a massless node: the corrections need M^-1
    let massless = scene(
        r#"
        [time]
        dt = 0.01
        t_end = 0.1
        method = "nonsmooth_generalized_alpha"
        [contact_method]
        remedy = "none"
        [[nodes]]
        name = "a"
        x = 0.0
        velocity = 1.0
        [[nodes]]
        name = "b"
        x = 1.0
        [[point_masses]]
        node = "a"
        mass = 1.0
        [[springs]]
        node1 = "b"
        stiffness = 10.0
        [[contacts]]
        name = "c"
        node1 = "a"
        node2 = "b"
        normal = [1.0]
        "#,
    );
    let err = massless.stepper().err().expect("refused").to_string();
    assert!(err.contains("needs mass at every free dof"), "{err}");
}
