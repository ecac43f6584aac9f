//! The chatter map in small (issue 15, item 3): the two-bar family with Z1/Z2 and L1/L2 in
//! {1/2, 1, 2}, at the paper's mesh h0 and h0/4, Courant 1 and 2, every scheme of the
//! map; bands on what each scheme does, and the paper's own reading. The full map:
//! `pqcontact-verification chatter`, reports/chatter.md.

use pqcontact::scene::SceneFile;
use pqcontact_verification::chatter::{self, Cell, Grid, Map, Outcome, Scheme, Verdict};
use pqcontact_verification::methods::Method;

fn base() -> SceneFile {
    let path = format!("{}/../scenes/bar_impact.toml", env!("CARGO_MANIFEST_DIR"));
    SceneFile::parse(&std::fs::read_to_string(&path).unwrap(), &path).unwrap()
}

fn small_map() -> Map {
    let grid = Grid {
        impedance_ratios: vec![0.5, 1.0, 2.0],
        length_ratios: vec![0.5, 1.0, 2.0],
        courants: vec![1.0, 2.0],
        refinements: vec![1, 4],
        methods: Scheme::all(),
    };
    chatter::map(&base(), &grid).unwrap()
}

/// (closed intervals, release error in dt, energy error) of a run that completed.
fn ran(c: &Cell) -> Option<(usize, Option<f64>, f64)> {
    match &c.outcome {
        Outcome::Ran {
            closed_intervals,
            release_error_steps,
            energy_error,
            ..
        } => Some((*closed_intervals, *release_error_steps, *energy_error)),
        Outcome::Failed { .. } => None,
    }
}

fn cells(map: &Map, m: Scheme) -> impl Iterator<Item = &Cell> {
    map.cells.iter().filter(move |c| c.method == m)
}

fn what(c: &Cell) -> String {
    format!(
        "{} at Z1/Z2 = {}, L1/L2 = {}, Courant {}, h0/{}: {:?}",
        c.method.label(),
        c.impedance_ratio,
        c.length_ratio,
        c.courant,
        c.refinement,
        c.outcome
    )
}

#[test]
fn small_chatter_map() {
    let map = small_map();
    assert_eq!(map.cells.len(), 9 * 2 * 2 * Scheme::all().len());
    assert!(map.cells.iter().all(|c| c.exact_intervals == 1));
    let pqp = |m| Scheme::Method(m);
    let mut failures = Vec::new();
    for c in &map.cells {
        let w = what(c);
        let r = ran(c);
        let mut check = |ok: bool| {
            if !ok {
                failures.push(w.clone())
            }
        };
        match c.method {
            // Mass redistribution keeps the trapezoidal rule's energy conservation through
            // the impact (no mass at the contact nodes, no velocity jump to lose): measured
            // |energy error| <= 0.11%; band 0.5%.
            Scheme::Method(Method::PqpMassRedistribution) => {
                check(r.is_some_and(|r| r.2.abs() < 5e-3))
            }
            // Contact-stabilised Newmark loses energy at each closing and opening: measured
            // -0.05% to -1.1%; band (-2%, 0).
            Scheme::Method(Method::PqpContactStabilized) => {
                check(r.is_some_and(|r| (-0.02..0.0).contains(&r.2)))
            }
            // Plain Newmark and the trapezoidal penalty method chatter everywhere:
            // measured 7 to 191 intervals; band >= 5.
            Scheme::Method(Method::PqpPlain | Method::Penalty) => {
                check(r.is_some_and(|r| r.0 >= 5))
            }
            // gamma = 0.6 without a remedy damps but still opens spuriously: measured 2 to
            // 420 intervals, energy -1.5% to -12%; bands >= 2 intervals, energy < -1%.
            Scheme::Method(Method::PqpDissipative) => {
                check(r.is_some_and(|r| r.0 >= 2 && r.2 < -0.01))
            }
            // Central differences at Courant >= 1 with eps = 100 E A / h are far above their
            // critical step (about h / (c sqrt(1 + 2 x 100)) for the contact node): they
            // diverge (stopped by the divergence guard, or energy up by > 100x).
            Scheme::Method(Method::CentralDifference) => check(r.is_none_or(|r| r.2 > 100.0)),
            // Mass redistribution with gamma = 0.6 removes the spurious openings the remedy
            // alone leaves and pays with energy: measured one interval everywhere, energy
            // -0.98% to -11.8% (the loss grows with dt / h and with the vibration left in
            // the bars); bands: one interval, energy in (-15%, -0.5%).
            Scheme::DissipativeMassRedistribution => {
                check(r.is_some_and(|r| r.0 == 1 && (-0.15..-0.005).contains(&r.2)))
            }
            // Generalized-alpha with mass redistribution (docs/method.md section 5.14),
            // measured on this grid in the full map (reports/chatter.json): at rho_inf =
            // 0.9 the energy stays where mass redistribution's does (-0.08% to +0.10%;
            // band 0.5%) and the intervals are the same (1 to 12); at 0.5 the dissipation
            // leaves at most two spurious openings (measured 1 to 3 intervals) and always
            // loses energy (-0.12% to -3.6%); bands: <= 3 intervals, energy in (-5%, 0).
            Scheme::Method(Method::PqpGeneralizedAlpha09) => {
                check(r.is_some_and(|r| r.2.abs() < 5e-3))
            }
            Scheme::Method(Method::PqpGeneralizedAlpha05) => {
                check(r.is_some_and(|r| r.0 <= 3 && (-0.05..0.0).contains(&r.2)))
            }
            // rho_inf = 0.5 without a remedy: the energy stays within a few percent
            // (measured -4.3% to +0.20%; band (-6%, +0.5%)); its chatter is counted below.
            Scheme::PlainGeneralizedAlpha => {
                check(r.is_some_and(|r| (-0.06..0.005).contains(&r.2)))
            }
            // The nonsmooth generalized-alpha scheme (docs/method.md section 5.15): no
            // penetration at position level (measured <= 7e-18, round-off of u); at
            // rho_inf = 0.5 at most one spurious opening and never an energy gain
            // (measured 1-2 intervals, energy -0.20% to -4.3%: the nodes' inelastic jump
            // at t = 0 and the algorithmic dissipation of the ringing); at 0.9 the
            // energy stays within 1% (measured -0.94% to +0.06%) but the soft or stiff
            // short-round-trip pairs chatter (up to 18 intervals). Bands: penetration
            // < 1e-12; 0.5: <= 2 intervals, energy in (-6%, 0); 0.9: energy in
            // (-2%, +0.5%).
            Scheme::Method(
                m @ (Method::NonsmoothGeneralizedAlpha05 | Method::NonsmoothGeneralizedAlpha09),
            ) => {
                let penetration = match &c.outcome {
                    Outcome::Ran {
                        max_penetration, ..
                    } => *max_penetration,
                    Outcome::Failed { .. } => f64::INFINITY,
                };
                let band = if m == Method::NonsmoothGeneralizedAlpha05 {
                    r.is_some_and(|r| r.0 <= 2 && (-0.06..0.0).contains(&r.2))
                } else {
                    r.is_some_and(|r| (-0.02..0.005).contains(&r.2))
                };
                check(penetration < 1e-12 && band)
            }
            _ => {}
        }
    }
    assert!(
        failures.is_empty(),
        "outside the bands:\n{}",
        failures.join("\n")
    );
    // Equal bars: mass redistribution meets the acceptance at every Courant number and
    // mesh of the small map (measured: 1 interval, release 1-2 dt late, energy < 0.05%),
    // and so does generalized-alpha at rho_inf = 0.9 with it (energy <= 0.04%).
    for m in [Method::PqpMassRedistribution, Method::PqpGeneralizedAlpha09] {
        for c in cells(&map, pqp(m)).filter(|c| c.impedance_ratio == 1.0 && c.length_ratio == 1.0) {
            assert_eq!(c.verdict(), Verdict::Accepted, "{}", what(c));
        }
    }
    // Numerical dissipation alone does not remove the chatter: generalized-alpha at
    // rho_inf = 0.5 without a remedy opens spuriously in 30 of the 36 runs (measured);
    // asserted: in at least two thirds.
    let plain: Vec<_> = cells(&map, Scheme::PlainGeneralizedAlpha).collect();
    let chattering = plain
        .iter()
        .filter(|c| ran(c).is_some_and(|r| r.0 >= 2))
        .count();
    assert!(
        3 * chattering >= 2 * plain.len(),
        "plain generalized-alpha chattered in {chattering} of {} runs",
        plain.len()
    );
    // Equal bars: the nonsmooth scheme at rho_inf = 0.9 meets the acceptance at every
    // Courant number and mesh of the small map (measured: 1 interval, release 1-2 dt
    // late, energy -0.12% to -0.46%).
    for c in cells(&map, pqp(Method::NonsmoothGeneralizedAlpha09))
        .filter(|c| c.impedance_ratio == 1.0 && c.length_ratio == 1.0)
    {
        assert_eq!(c.verdict(), Verdict::Accepted, "{}", what(c));
    }
    // Mirror symmetry: with L1 = L2 the masses are equal and (Z1/Z2 = 1/2) is the mirror
    // image of (2) with time doubled (dt doubles with it, h is the same), so the discrete
    // runs are the same up to round-off: equal interval counts, release errors in steps and
    // energy errors within 1e-9 (round-off of a few hundred steps).
    for m in [
        pqp(Method::PqpMassRedistribution),
        pqp(Method::PqpContactStabilized),
        pqp(Method::MoreauJean),
        Scheme::DissipativeMassRedistribution,
    ] {
        for c in cells(&map, m).filter(|c| c.impedance_ratio == 0.5 && c.length_ratio == 1.0) {
            let twin = map.cell(m, 2.0, 1.0, c.courant, c.refinement).unwrap();
            let (a, b) = (ran(c).unwrap(), ran(twin).unwrap());
            assert_eq!(a.0, b.0, "{} / {}", what(c), what(twin));
            let (ra, rb) = (a.1.unwrap(), b.1.unwrap());
            assert!((ra - rb).abs() < 1e-9, "{} / {}", what(c), what(twin));
            assert!((a.2 - b.2).abs() < 1e-9, "{} / {}", what(c), what(twin));
        }
    }
    // The soft long striker (Z1/Z2 = 1/2, L1/L2 = 2): none of today's eight schemes (a
    // scheme added to Method::ALL later is not held to this) meets the
    // acceptance at Courant 1 on either mesh (measured: mass redistribution 8 and 12
    // intervals, contact-stabilised 9 and 10, Moreau-Jean 5 and 10; with gamma = 0.6
    // the energy).
    let mut today: Vec<Scheme> = [
        Method::PqpPlain,
        Method::PqpMassRedistribution,
        Method::PqpContactStabilized,
        Method::PqpDissipative,
        Method::Penalty,
        Method::CentralDifference,
        Method::MoreauJean,
    ]
    .into_iter()
    .map(Scheme::Method)
    .collect();
    today.push(Scheme::DissipativeMassRedistribution);
    for c in map.cells.iter().filter(|c| {
        today.contains(&c.method)
            && c.impedance_ratio == 0.5
            && c.length_ratio == 2.0
            && c.courant == 1.0
    }) {
        assert_ne!(c.verdict(), Verdict::Accepted, "{}", what(c));
    }
}

/// The paper's 0.205 and 0.275 at its discretisation: PQP with mass redistribution and
/// Newmark gamma = 0.6 gives both, with one closed interval each, with lumped and with
/// consistent mass; the project's own shipped schemes give 0.205 and 0.285 (the exact
/// 2/7 = 0.2857 on the step grid). Release times are step times: compared to 1e-9.
#[test]
fn paper_reading_reproduces_its_release_times() {
    let reading = chatter::paper_reading(&base()).unwrap();
    let find = |e1: f64, scheme: &str, mass: &str| {
        reading
            .iter()
            .find(|r| r.e1 == e1 && r.scheme == scheme && r.mass == mass)
            .unwrap_or_else(|| panic!("{e1} {scheme} {mass}"))
    };
    let at = |r: &chatter::Reading, t: f64| {
        assert!(
            r.t_open.is_some_and(|o| (o - t).abs() < 1e-9),
            "{r:?} against {t}"
        )
    };
    for mass in ["lumped", "consistent"] {
        for (e1, t) in [(100.0, 0.205), (49.0, 0.275)] {
            let r = find(e1, "PQP, mass redistribution, gamma = 0.6", mass);
            at(r, t);
            assert_eq!(r.closed_intervals, 1, "{r:?}");
        }
    }
    let shipped = find(100.0, "PQP, mass redistribution", "consistent");
    at(shipped, 0.205);
    at(
        find(49.0, "PQP, contact-stabilised Newmark", "consistent"),
        0.285,
    );
}
