//! Modal analysis of scenes (all contacts open): frames alone against analytic
//! beam frequencies, and the H structure against the paper's Table 2.

use crate::scene;
use pqcontact::analysis::modal::model_modes;
use pqcontact::scene::Scene;

/// A single frame of `elements` elements along y, L = 3.95, the H structure's
/// section; `supports` lists the supported end nodes.
fn beam(elements: usize, supports: &[&str]) -> Scene {
    let mut text = format!(
        r#"
        dimension = 2
        [time]
        dt = 1e-4
        t_end = 1e-4
        [[materials]]
        name = "steel"
        youngs_modulus = 1.03e7
        density = 7.34e-4
        [[frames]]
        name = "b"
        start = [0.0, 0.0]
        end = [0.0, 3.95]
        elements = {elements}
        material = "steel"
        area = 0.015
        inertia = 1.125e-6
        mass = "consistent"
        "#
    );
    for s in supports {
        text += &format!("[[supports]]\nnode = \"{s}\"\n");
    }
    scene(&text)
}

/// omega_i = (beta_i L)^2 sqrt(EI / (rho A L^4)) in Hz.
fn analytic(beta_l: &[f64]) -> Vec<f64> {
    let (ei, rho_a, l) = (1.03e7 * 1.125e-6, 7.34e-4 * 0.015, 3.95f64);
    beta_l
        .iter()
        .map(|b| b * b * (ei / (rho_a * l.powi(4))).sqrt() / (2.0 * std::f64::consts::PI))
        .collect()
}

/// The first five bending frequencies with 20 consistent-mass elements are within
/// 0.1% of the analytic values (the axial modes of this slender beam lie higher);
/// cubic Hermite elements converge from above, so each error is positive.
#[test]
fn clamped_clamped_and_cantilever_frequencies() {
    let cases = [
        (
            vec!["b.start", "b.end"],
            [4.730041, 7.853205, 10.995608, 14.137165, 17.278760],
        ),
        (
            vec!["b.start"],
            [1.875104, 4.694091, 7.854757, 10.995541, 14.137168],
        ),
    ];
    for (supports, beta_l) in cases {
        let modes = model_modes(&beam(20, &supports).model, 5).unwrap();
        for (f, exact) in modes.frequencies_hz().iter().zip(analytic(&beta_l)) {
            let err = (f - exact) / exact;
            assert!((-1e-6..1e-3).contains(&err), "{supports:?}: {f} vs {exact}");
        }
    }
}

/// Table 2 of the paper: analytical 6.9996, 240.2 (x2), 629.7 (x2) Hz; the paper's
/// finite-element codes give mode 1 = 6.8247 to 6.8289 Hz. With the chosen
/// configuration (clamped-clamped beams, L = 3.95 in, springs at midspan:
/// scenes/h_structure_4hz.toml):
/// - mode 1 is the mass on the two soft springs, each in series with its beam's
///   midspan stiffness k_b = 192 EI / L^3: f = sqrt(2 k_eff / m) / 2 pi with
///   k_eff = k0 k_b / (k0 + k_b) = 6.831 Hz; asserted to 0.1% (the beams' mass makes
///   the small difference), and within 0.1% of NDAFEP's 6.8289. The "analytical"
///   6.9996 is the rigid-beam value sqrt(2 k0 / m) / 2 pi = 6.9953 (2.4% higher),
///   which no flexible-beam model reaches;
/// - the beam pairs are within 3% of Table 2 (they cannot both be matched: see the
///   scene file);
/// - frequencies converge under refinement: 20 to 40 elements changes them < 1e-4.
#[test]
fn h_structure_matches_table_2() {
    let text = std::fs::read_to_string(crate::repo_path("scenes/h_structure_4hz.toml")).unwrap();
    let at = |elements: usize| {
        let t = text.replace("elements = 20", &format!("elements = {elements}"));
        let s = Scene::from_toml(&t, "h", "h").unwrap();
        model_modes(&s.model, 5).unwrap().frequencies_hz()
    };
    let f20 = at(20);
    let (k0, m, ei, l) = (1.758, 1.82e-3, 1.03e7 * 1.125e-6, 3.95f64);
    let kb = 192.0 * ei / l.powi(3);
    let k_eff = k0 * kb / (k0 + kb);
    let series = (2.0 * k_eff / m).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(
        (f20[0] - series).abs() < 1e-3 * series,
        "{f20:?} vs {series}"
    );
    assert!((f20[0] - 6.8289).abs() < 1e-3 * 6.8289, "{f20:?}");
    for (f, t) in f20.iter().skip(1).zip([240.2, 240.2, 629.7, 629.7]) {
        assert!((f - t).abs() < 0.03 * t, "{f20:?}");
    }
    let f40 = at(40);
    for (a, b) in f20.iter().zip(&f40) {
        assert!((a - b).abs() < 1e-4 * b, "{f20:?} vs {f40:?}");
    }
}

/// A count above the model's finite modes is refused with the largest count that
/// works, and that count does work: the bar scene has 82 dofs, of which mass
/// redistribution leaves 80 with mass (the two contact nodes carry none), so
/// `--count 1000` suggests 80 and 80 modes come back. A count of 0 is refused too.
#[test]
fn count_errors_suggest_a_count_that_works() {
    let scene = crate::shipped("bar_impact");
    let msg = model_modes(&scene.model, 1000).unwrap_err().to_string();
    assert_eq!(
        msg,
        "modes --count 1000: the model has only 80 finite modes (free dofs with mass): use --count 80 or fewer"
    );
    let modes = model_modes(&scene.model, 80).expect("the suggested count works");
    assert_eq!(modes.frequencies_hz().len(), 80);
    assert!(modes.frequencies_hz().iter().all(|f| f.is_finite()));
    let msg = model_modes(&scene.model, 0).unwrap_err().to_string();
    assert_eq!(msg, "modes --count 0: must be at least 1");
}
