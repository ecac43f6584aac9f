//! The methods comparison (reports/methods.md, issue 6): the explicit method's
//! measured stability limit against its estimate, and robust qualitative facts of
//! the maps.

use pqcontact::scene::SceneFile;
use pqcontact_verification::methods::{self, Method, Setting, BARS, H_STRUCTURE, PUNCH};
use pqcontact_verification::stability::{self, Outcome};

fn scene(setting: &Setting) -> (SceneFile, String) {
    let path = format!(
        "{}/../scenes/{}.toml",
        env!("CARGO_MANIFEST_DIR"),
        setting.scene
    );
    let raw = SceneFile::parse(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
    (raw, path)
}

fn switches(o: &Outcome) -> usize {
    match o {
        Outcome::Stable { switches, .. } => *switches,
        other => panic!("not stable: {other:?}"),
    }
}

/// The explicit method's measured stability limit (seeded runs, bisection to 0.2%,
/// blow-up at 10 and 1000 E_ref) on every example and penalty factor of the study:
/// where it is sharp (both thresholds within 1%: a growing mode decides) it agrees
/// with the estimate for the contacts closed during the run within the acceptance's
/// 10% (measured -2.0% to +2.2%; the bisection's 0.2% and the growth needed to pass
/// 10 E_ref from the seed within the span leave far less). It is sharp exactly where
/// the critical mode lasts: contact-free (factor 1e-9), the H structure at every
/// factor (no bumper closes in the span), the punch held closed at factor 1; and not
/// where penalty contacts chatter (the bars from factor 1, the punch from 1e2).
#[test]
fn explicit_limit_agrees_with_the_estimate_where_it_is_sharp() {
    for setting in [BARS, H_STRUCTURE, PUNCH] {
        let (raw, file) = scene(&setting);
        for factor in stability::LIMIT_FACTORS {
            let l = stability::explicit_limit(&raw, &file, &setting, factor).unwrap();
            let lasting = factor < 1e-3
                || setting.scene == H_STRUCTURE.scene
                || (setting.scene == PUNCH.scene && factor < 1e2);
            assert_eq!(l.sharp, lasting, "{} factor {factor}: {l:?}", setting.scene);
            if l.sharp {
                assert!(
                    l.difference.abs() < 0.1,
                    "{} factor {factor}: {l:?}",
                    setting.scene
                );
            }
        }
    }
}

/// The bars at the paper's dt (Courant 2): mass redistribution closes once where
/// plain Newmark chatters (measured 1 and 13 switches); both contact-stabilised and
/// Moreau-Jean close once too.
#[test]
fn remedies_remove_the_bars_chatter() {
    let (raw, file) = scene(&BARS);
    let e_ref = stability::reference_energy(&raw, &file, &BARS).unwrap();
    let at = |m: Method| stability::run(&m.apply(&raw, 0.0), &file, &BARS, raw.time.dt, e_ref);
    let plain = switches(&at(Method::PqpPlain));
    assert!(plain > 2, "plain Newmark: {plain} switches");
    for m in [
        Method::PqpMassRedistribution,
        Method::PqpContactStabilized,
        Method::MoreauJean,
    ] {
        assert_eq!(switches(&at(m)), 1, "{m:?}");
    }
}

/// The implicit methods are stable at Courant 10 on the bars and the H structure
/// (penalty factor 100 for the penalty law); central differences blow up there.
#[test]
fn implicit_methods_are_stable_at_courant_10() {
    for setting in [BARS, H_STRUCTURE] {
        let (raw, file) = scene(&setting);
        let e_ref = stability::reference_energy(&raw, &file, &setting).unwrap();
        let dt = 10.0 * methods::courant_step(&raw, &file, &setting).unwrap();
        for m in Method::ALL {
            let r = m.apply(&raw, 100.0 * setting.stiffness);
            let o = stability::run(&r, &file, &setting, dt, e_ref);
            assert_eq!(
                o.is_stable(),
                !m.is_explicit(),
                "{} {m:?}: {o:?}",
                setting.scene
            );
        }
    }
}
