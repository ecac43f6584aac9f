//! The paper's H structure (Fig. 5, Figs. 6-7): contacts per half cycle of the base
//! excitation in the steady regime, no penetration, and the energy balance.

use crate::shipped;
use pqcontact::io::output::Summary;
use pqcontact::run::simulate;
use pqcontact::scene::Scene;

fn run(scene: &Scene) -> Summary {
    let (summary, err) = simulate(scene, |_, _| Ok(()));
    assert!(err.is_none(), "{err:?}");
    summary
}

/// Closing times after `t0` of each contact.
fn closings(s: &Summary, t0: f64) -> Vec<Vec<f64>> {
    s.contacts
        .iter()
        .map(|c| {
            c.closed_intervals
                .iter()
                .map(|i| i.0)
                .filter(|&t| t > t0)
                .collect()
        })
        .collect()
}

/// Checks shared by both runs: no penetration beyond round-off (the contact is
/// penalty-free); the energy balance closes to round-off with the contact work
/// included (1e-9 relative), and the contact work (the contact-stabilised scheme's
/// impact dissipation) stays below 1% of the base work (measured 0.59% at 4 Hz,
/// 0.47% at 3 Hz, dt = 2e-5), so base work = kinetic + strain + viscous
/// dissipation to 1%, the bound.
fn check_common(s: &Summary) {
    for c in &s.contacts {
        assert!(
            c.max_penetration <= 1e-12,
            "{}: {}",
            c.name,
            c.max_penetration
        );
    }
    let e = &s.energy;
    assert!(e.balance_error.abs() < 1e-9, "{e:?}");
    assert!(e.external_work > 0.0);
    assert!(e.contact_work.abs() < 0.01 * e.external_work, "{e:?}");
    let viscous_closure =
        (e.final_value - e.initial + e.dissipated - e.external_work) / e.external_work;
    assert!(viscous_closure.abs() < 0.01, "{viscous_closure}");
}

/// 4 Hz: one contact per half cycle (paper, Fig. 6). In the steady regime (t > 1.5 s)
/// each side closes once per excitation period (spacing 0.25 s within 5%), and the two
/// sides alternate.
#[test]
fn four_hertz_one_contact_per_half_cycle() {
    let s = run(&shipped("h_structure_4hz"));
    check_common(&s);
    let c = closings(&s, 1.5);
    for side in &c {
        assert!(side.len() >= 5, "{side:?}");
        for w in side.windows(2) {
            assert!(((w[1] - w[0]) - 0.25).abs() < 0.05 * 0.25, "{side:?}");
        }
    }
    let mut all: Vec<(f64, usize)> = c
        .iter()
        .enumerate()
        .flat_map(|(k, v)| v.iter().map(move |&t| (t, k)))
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(
        all.windows(2).all(|w| w[0].1 != w[1].1),
        "sides alternate: {all:?}"
    );
}

/// 3 Hz: two contacts per half cycle (paper, Fig. 7). In the steady regime each
/// side's closings come in pairs: the spacing alternates between short (under 0.3 of
/// the 1/3 s period) and long (over 0.6 of it).
#[test]
fn three_hertz_two_contacts_per_half_cycle() {
    let s = run(&shipped("h_structure_3hz"));
    check_common(&s);
    let period = 1.0 / 3.0;
    for side in closings(&s, 1.5) {
        assert!(side.len() >= 6, "{side:?}");
        let gaps: Vec<f64> = side.windows(2).map(|w| (w[1] - w[0]) / period).collect();
        let short = |g: f64| g < 0.3;
        assert!(gaps.iter().all(|&g| short(g) || g > 0.6), "{gaps:?}");
        assert!(
            gaps.windows(2).all(|w| short(w[0]) != short(w[1])),
            "pairs: {gaps:?}"
        );
    }
}
