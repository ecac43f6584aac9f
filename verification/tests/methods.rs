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

/// Where the critical mode exists through the whole run, the bisection measures the
/// estimate: the contact-free limit of the bars (measured +0.2%) and of the punch
/// (the punch penetrating freely: +7.1%, the limit blurred by the 0.03 s window of
/// about 11 steps at the limit), and the bars with penalty factor 1, whose penalty
/// mode is close to the mesh's (+2.7% with the bisection from [0.5, 8] x the estimate; +8.4% from [0.5, 2]: stability is not monotone in dt once contacts switch). Band: the acceptance's 10%. (With larger
/// factors the contact opens before its mode can grow: measured 25-50% above.)
#[test]
fn explicit_limit_agrees_with_the_estimate() {
    for (setting, factor) in [(BARS, 1e-9), (BARS, 1.0), (PUNCH, 1e-9)] {
        let (raw, file) = scene(&setting);
        let l = stability::explicit_limit(&raw, &file, &setting, factor).unwrap();
        assert!(
            l.difference.abs() < 0.1,
            "{} factor {factor}: {l:?}",
            setting.scene
        );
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
