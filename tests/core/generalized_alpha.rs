//! Generalized-alpha (Chung and Hulbert 1993) with PQP contact (docs/method.md section
//! 5.14): its order, its spectral radius at infinite frequency, rho_inf = 1 against the
//! trapezoidal rule, the energy balance with the algorithmic dissipation, and the bar
//! impact.

use crate::{bar_impact_with, oscillator_scene, scene, shipped, SINE_LOAD};
use pqcontact::scene::Scene;
use pqcontact::time::{GeneralizedAlpha, Method, Simulation, State, StepReport};

/// The spectral radii the tests sweep: the whole range and values worth using.
const RHOS: [f64; 5] = [0.0, 0.3, 0.5, 0.9, 1.0];

/// m u'' + k u = F sin(Omega t) with m = 2, k = 50 (omega = 5), F = 10, Omega = pi,
/// u0 = 0, v0 = 1, run with generalized-alpha at `rho_inf`.
fn forced_oscillator(rho_inf: f64, dt: f64, t_end: f64) -> Simulation {
    let time = format!(
        "dt = {dt}\nt_end = {t_end}\nmethod = \"generalized_alpha\"\nrho_inf = {rho_inf:?}"
    );
    oscillator_scene(&time, SINE_LOAD).simulation().unwrap()
}

/// The exact solution (u, v) of [`forced_oscillator`] at t.
pub(crate) fn forced_exact(t: f64) -> (f64, f64) {
    let (m, k, f, big, v0) = (2.0f64, 50.0f64, 10.0f64, std::f64::consts::PI, 1.0f64);
    let omega = (k / m).sqrt();
    let amp = f / (k - m * big * big);
    let b = (v0 - amp * big) / omega;
    (
        amp * (big * t).sin() + b * (omega * t).sin(),
        amp * big * (big * t).cos() + b * omega * (omega * t).cos(),
    )
}

/// Least-squares slope of log(error) against log(dt).
pub(crate) fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (xs, ys): (Vec<f64>, Vec<f64>) = points.iter().map(|&(h, e)| (h.ln(), e.ln())).unzip();
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// Second order for every rho_inf on a smooth problem: the error in (u, v/omega) at
/// t = 2 (1.6 periods of the free motion, with a sine load that tests the alpha_f
/// weighting of P) over dt = 0.02 to 0.0025 (three halvings; omega dt <= 0.1, in the
/// asymptotic range). The fitted slope is within 0.1 of 2 (an O(dt) error anywhere,
/// e.g. P weighted at t_n+1 instead of t_(n+1-alpha_f), would give 1).
#[test]
fn second_order_for_every_rho_inf() {
    let t_end = 2.0;
    for rho in RHOS {
        let points: Vec<(f64, f64)> = [0.02, 0.01, 0.005, 0.0025]
            .iter()
            .map(|&dt| {
                let mut sim = forced_oscillator(rho, dt, t_end);
                let steps = (t_end / dt).round() as usize;
                for _ in 0..steps {
                    sim.step().unwrap();
                }
                let s = sim.state();
                let (u, v) = forced_exact(s.t);
                let err = ((s.u[0] - u).powi(2) + ((s.v[0] - v) / 5.0).powi(2)).sqrt();
                (dt, err)
            })
            .collect();
        let p = slope(&points);
        assert!(
            (p - 2.0).abs() < 0.1,
            "rho_inf = {rho}: slope {p}, {points:?}"
        );
    }
}

/// The amplification matrix at omega dt = infinity, column by column from the scheme's
/// own step: a 1-dof spring without mass (the limit m/(k dt^2) -> 0 of the scaled
/// step), dt = 1, started from each unit state (u, dt v, dt^2 a). Chung and Hulbert's
/// parameters make all three eigenvalues -rho_inf (the spurious root of u and the
/// double root of the (v, a) block), so the characteristic polynomial is
/// (lambda + rho)^3: its coefficients (trace, sum of the principal 2x2 minors,
/// determinant) are asserted to 1e-12, the u row's root -alpha_f/(1 - alpha_f) and
/// the (v, a) block's trace/2 to 1e-12 (round-off of O(1) entries). The spectral
/// radius is then rho_inf: from the u row's root to 1e-12; the block's double root is
/// asserted by its discriminant below 1e-12 (a double root's modulus is conditioned
/// like the square root of the discriminant's round-off, so this is the form a 1e-10
/// claim can be checked in).
#[test]
fn spectral_radius_at_infinite_frequency_is_rho_inf() {
    for rho in RHOS {
        let sim = scene(&format!(
            r#"
            [time]
            dt = 1.0
            t_end = 10.0
            method = "generalized_alpha"
            rho_inf = {rho:?}
            [[nodes]]
            name = "n"
            x = 0.0
            [[springs]]
            node1 = "n"
            stiffness = 1.0
            "#
        ))
        .simulation()
        .unwrap();
        let mut a = [[0.0f64; 3]; 3];
        for (j, column) in (0..3).map(|j| (j, unit(j))) {
            let mut s = sim.clone().with_state(State {
                t: 0.0,
                u: vec![column[0]],
                v: vec![column[1]],
                a: vec![column[2]],
            });
            s.step().unwrap();
            let st = s.state();
            for (i, x) in [st.u[0], st.v[0], st.a[0]].into_iter().enumerate() {
                a[i][j] = x;
            }
        }
        let trace = a[0][0] + a[1][1] + a[2][2];
        let minors = a[0][0] * a[1][1] - a[0][1] * a[1][0] + a[0][0] * a[2][2] - a[0][2] * a[2][0]
            + a[1][1] * a[2][2]
            - a[1][2] * a[2][1];
        let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
        let tol = 1e-12;
        assert!((trace + 3.0 * rho).abs() < tol, "rho {rho}: trace {trace}");
        assert!(
            (minors - 3.0 * rho * rho).abs() < tol,
            "rho {rho}: {minors}"
        );
        assert!((det + rho.powi(3)).abs() < tol, "rho {rho}: det {det}");
        // u's row: u_n+1 = a00 u_n (the spring alone), so a00 is a root
        assert!(a[0][1].abs() < tol && a[0][2].abs() < tol, "{a:?}");
        assert!((a[0][0].abs() - rho).abs() < tol, "rho {rho}: {}", a[0][0]);
        let half_trace = 0.5 * (a[1][1] + a[2][2]);
        let disc = half_trace.powi(2) - (a[1][1] * a[2][2] - a[1][2] * a[2][1]);
        assert!((half_trace + rho).abs() < tol, "rho {rho}: {half_trace}");
        assert!(disc.abs() < tol, "rho {rho}: discriminant {disc}");
    }
}

fn unit(j: usize) -> [f64; 3] {
    let mut e = [0.0; 3];
    e[j] = 1.0;
    e
}

/// Every step's reports of `scene`.
fn reports(scene: &Scene) -> (Vec<StepReport>, Vec<Vec<f64>>) {
    let mut sim = scene.simulation().unwrap();
    let (mut reports, mut states) = (Vec::new(), Vec::new());
    for _ in 0..scene.steps() {
        reports.push(sim.step().unwrap());
        let s = sim.state();
        states.push([&s.u[..], &s.v[..]].concat());
    }
    (reports, states)
}

/// rho_inf = 1 (alpha_m = alpha_f = 1/2, beta = 1/4, gamma = 1/2) is the trapezoidal
/// rule on the shipped bar impact (mass redistribution): the contact force enters the
/// balance at t_(n+1/2) like every other force, (p_n + p_n+1)/2, and that balance is
/// the mean of Newmark's at t_n and t_n+1, so the two agree whenever the previous
/// state is in equilibrium (it is: Newmark's total form keeps it to round-off, and the
/// initial state is consistent). Every step's contact force, u and v agree to 1e-10 of
/// their largest values (measured 1.7e-12 for the state: the alpha form carries the
/// equilibrium residual of t_n, round-off that random-walks over the 80 steps), the
/// contact states exactly.
#[test]
fn rho_one_is_the_trapezoidal_rule_on_the_bar_impact() {
    let newmark = shipped("bar_impact");
    let alpha = scene(&bar_impact_with(&[(
        "gamma = 0.5",
        "gamma = 0.5\nmethod = \"generalized_alpha\"\nrho_inf = 1.0",
    )]));
    let Method::GeneralizedAlpha { alpha: weights, .. } = alpha.settings.method else {
        panic!("not generalized-alpha: {:?}", alpha.settings.method);
    };
    assert_eq!(weights.alpha_f, 0.5);
    let (rn, sn) = reports(&newmark);
    let (ra, sa) = reports(&alpha);
    let p_max = rn
        .iter()
        .map(|r| r.contacts[0].normal_force.abs())
        .fold(0.0, f64::max);
    let x_max = sn.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    for (k, (n, a)) in rn.iter().zip(&ra).enumerate() {
        let (cn, ca) = (n.contacts[0], a.contacts[0]);
        assert_eq!(cn.state, ca.state, "step {k}");
        let dp = (cn.normal_force - ca.normal_force).abs();
        assert!(dp < 1e-10 * p_max, "step {k}: force differs by {dp}");
        let dx = (sn[k].iter().zip(&sa[k])).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(dx < 1e-10 * x_max, "step {k}: state differs by {dx}");
        assert!(a.work.algorithmic.abs() < 1e-14 * n.kinetic_energy.max(1e-300));
    }
}

/// The energy balance closes with the algorithmic dissipation as its own term:
/// kinetic + strain - initial = external - viscous + contact - algorithmic at every
/// step to 1e-12 of the initial energy (round-off of the sums), on the bar impact
/// (contact closing and releasing, mass redistribution) and on a damped, sine-loaded
/// oscillator (the viscous and load terms of the dissipation). The dissipation is
/// positive at rho_inf < 1 and grows as rho_inf falls.
#[test]
fn energy_balance_closes_with_the_algorithmic_dissipation() {
    let mut dissipated = Vec::new();
    for rho in [0.9, 0.5, 0.0] {
        let bars = scene(&bar_impact_with(&[(
            "gamma = 0.5",
            &format!("gamma = 0.5\nmethod = \"generalized_alpha\"\nrho_inf = {rho:?}"),
        )]));
        let (reports, _) = reports(&bars);
        let e0 = 0.5 * 0.01 * 10.0 * 0.1f64.powi(2);
        for r in &reports {
            let w = r.work;
            let gap = r.kinetic_energy + r.strain_energy
                - e0
                - (w.external - w.dissipated + w.contact - w.algorithmic);
            assert!(gap.abs() < 1e-12 * e0, "rho {rho} step {}: {gap}", r.step);
        }
        let last = reports.last().unwrap().work.algorithmic;
        assert!(last > 0.0, "rho {rho}: {last}");
        dissipated.push(last);

        let time =
            format!("dt = 0.01\nt_end = 3.0\nmethod = \"generalized_alpha\"\nrho_inf = {rho:?}");
        let damping = "[damping]\nrayleigh_alpha = 0.3\nrayleigh_beta = 0.01\n";
        let mut sim = oscillator_scene(&time, &format!("{damping}{SINE_LOAD}"))
            .simulation()
            .unwrap();
        for _ in 0..300 {
            let r = sim.step().unwrap();
            let w = r.work;
            let gap = r.kinetic_energy + r.strain_energy
                - 1.0
                - (w.external - w.dissipated + w.contact - w.algorithmic);
            assert!(
                gap.abs() < 1e-12,
                "oscillator rho {rho} step {}: {gap}",
                r.step
            );
        }
    }
    assert!(dissipated.windows(2).all(|w| w[0] < w[1]), "{dissipated:?}");
}

/// The bar impact (identical bars, exact release 2L/c = 0.2) with mass redistribution
/// at rho_inf = 0.9 and 0.5: one closed interval, released within 2 steps of 0.2, no
/// penetration beyond round-off. The energy at the end (exact: the initial) is where
/// the two differ: the impact leaves the mesh's high modes ringing at Courant 2 and the
/// dissipation removes them, measured -0.064% at 0.9 and -2.3% at 0.5; bands
/// (-1%, 0) and (-5%, -1%).
#[test]
fn bar_impact_releases_near_2l_over_c() {
    for (rho, band) in [(0.9, -0.01..0.0), (0.5, -0.05..-0.01)] {
        let bars = scene(&bar_impact_with(&[(
            "gamma = 0.5",
            &format!("gamma = 0.5\nmethod = \"generalized_alpha\"\nrho_inf = {rho:?}"),
        )]));
        let run = pqcontact::run(&bars);
        let c = &run.summary.contacts[0];
        assert_eq!(
            c.closed_intervals.len(),
            1,
            "rho {rho}: {:?}",
            c.closed_intervals
        );
        let release = c.closed_intervals[0].1.expect("released");
        assert!(
            (release - 0.2).abs() <= 2.0 * bars.dt + 1e-12,
            "rho {rho}: {release}"
        );
        assert!(
            c.max_penetration < 1e-12,
            "rho {rho}: {}",
            c.max_penetration
        );
        let e = &run.summary.energy;
        let rel = (e.final_value - e.initial) / e.initial;
        assert!(band.contains(&rel), "rho {rho}: energy error {rel}");
        assert!(e.algorithmic_dissipation.is_some_and(|d| d > 0.0));
    }
}

/// Explicit weights give the same method as the spectral radius they correspond to.
#[test]
fn explicit_alphas_match_rho_inf() {
    let from_rho = GeneralizedAlpha::from_spectral_radius(0.5).unwrap();
    let from_alphas = GeneralizedAlpha::from_alphas(0.0, 1.0 / 3.0).unwrap();
    for (x, y) in [
        (from_rho.alpha_m, from_alphas.alpha_m),
        (from_rho.alpha_f, from_alphas.alpha_f),
        (from_rho.beta, from_alphas.beta),
        (from_rho.gamma, from_alphas.gamma),
    ] {
        assert!((x - y).abs() < 1e-15, "{from_rho:?} vs {from_alphas:?}");
    }
    assert!(GeneralizedAlpha::from_spectral_radius(1.5).is_err());
    assert!(GeneralizedAlpha::from_alphas(0.4, 0.2).is_err());
}

/// Penalty contact (docs/method.md section 5.8) under generalized-alpha, rho_inf = 0.9,
/// on the bar impact with mass redistribution: the energy balance still closes to
/// 1e-12 of the initial energy (the penalty spring's energy is the contact work), and
/// at eps = 1e6 (2500 EA/h) the contact force follows the PQP run's to 1% of its peak
/// (the penalty error is O(1/eps), docs/penalty.md).
#[test]
fn penalty_contact_under_generalized_alpha() {
    let edits = |law: &str| {
        scene(&bar_impact_with(&[
            (
                "gamma = 0.5",
                "gamma = 0.5\nmethod = \"generalized_alpha\"\nrho_inf = 0.9",
            ),
            (
                "remedy = \"mass_redistribution\"",
                &format!("remedy = \"mass_redistribution\"\n{law}"),
            ),
        ]))
    };
    let (penalty, _) = reports(&edits("law = \"penalty\"\npenalty = 1e6"));
    let (pqp, _) = reports(&edits(""));
    let e0 = 0.5 * 0.01 * 10.0 * 0.1f64.powi(2);
    let peak = pqp
        .iter()
        .map(|r| r.contacts[0].normal_force.abs())
        .fold(0.0, f64::max);
    for (a, b) in penalty.iter().zip(&pqp) {
        let w = a.work;
        let gap = a.kinetic_energy + a.strain_energy
            - e0
            - (w.external - w.dissipated + w.contact - w.algorithmic);
        assert!(gap.abs() < 1e-12 * e0, "step {}: {gap}", a.step);
        let df = (a.contacts[0].normal_force - b.contacts[0].normal_force).abs();
        assert!(df < 0.01 * peak, "step {}: {df} of {peak}", a.step);
    }
}
