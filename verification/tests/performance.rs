//! The committed peer benchmark (reports/performance.json) is consistent, and a
//! peer engine runs and agrees with pqcontact's penalty model at 10 x 10 when its
//! venv is installed (skipped with the reason otherwise).

use pqcontact::scene::SceneFile;
use pqcontact_verification::performance::{
    self, run_peer, Benchmark, Config, BARS, ENGINES, PUNCHES,
};
use pqcontact_verification::scale::refined;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn committed() -> Benchmark {
    performance::read(&root().join("reports/performance.json")).expect("reports/performance.json")
}

/// Every engine at every mesh of the committed run, with its versions and the
/// machine; no engine missing.
#[test]
fn committed_benchmark_is_complete() {
    let b = committed();
    assert!(!b.machine.cpu.is_empty() && b.machine.cores >= 1);
    assert!(b.config.meshes.contains(&224), "the run reaches 224 x 224");
    let mut expected = vec![(BARS.to_string(), None)];
    for p in PUNCHES {
        expected.extend(b.config.meshes.iter().map(|&n| (p.to_string(), Some(n))));
    }
    let got: Vec<(String, Option<usize>)> =
        b.cases.iter().map(|c| (c.scene.clone(), c.n)).collect();
    assert_eq!(got, expected);
    for case in &b.cases {
        assert!(
            case.missing.is_empty(),
            "{} {:?}: {:?}",
            case.scene,
            case.n,
            case.missing
        );
        for (engine, tool, variant, _) in ENGINES {
            let m = case
                .get(engine)
                .unwrap_or_else(|| panic!("{} {:?}: no {engine}", case.scene, case.n));
            assert_eq!((m.tool.as_str(), m.variant.as_str()), (tool, variant));
            let needed: &[&str] = match tool {
                "pqcontact" => &["pqcontact"],
                "skfem" => &["python", "numpy", "scipy", "scikit-fem", "scikit-sparse"],
                _ => &["python", "numpy", "scipy", "dolfinx", "petsc"],
            };
            for k in needed {
                assert!(
                    m.versions.get(*k).is_some_and(|v| !v.is_empty()),
                    "{engine}: version of {k}"
                );
            }
            assert!(
                m.setup_s > 0.0 && m.step_s > 0.0 && m.peak_rss_mb > 0.0,
                "{engine}"
            );
            assert!(
                m.peak_rss_mb >= m.rss_before_setup_mb,
                "{engine}: peak below the start"
            );
            assert!(m.steps_timed >= 1 && m.steps_timed <= m.steps && m.runs >= 1);
            for h in [
                &m.history.normal_force,
                &m.history.tangential_force,
                &m.history.strain_energy,
            ] {
                assert_eq!(
                    h.len(),
                    m.steps_timed,
                    "{engine}: one history entry per timed step"
                );
            }
        }
        // one mesh, one model: every engine has the free dofs of pqcontact's
        let dofs = case.get("pqcontact-pqp").unwrap().dofs;
        assert!(
            case.measurements.iter().all(|m| m.dofs == dofs),
            "{}",
            case.scene
        );
    }
}

/// The ratios and errors recorded are the ones the times and histories give.
#[test]
fn committed_ratios_and_errors_recompute() {
    let b = committed();
    let mut recomputed = b.cases.clone();
    performance::compare(&mut recomputed);
    for (case, again) in b.cases.iter().zip(&recomputed) {
        let pqp = case.get("pqcontact-pqp").unwrap();
        for (m, r) in case.measurements.iter().zip(&again.measurements) {
            let ratio = m.step_s / pqp.step_s;
            assert!(
                (m.ratio_to_pqp - ratio).abs() <= 1e-12 * ratio,
                "{}",
                m.engine
            );
            for (a, b) in [
                (m.error_vs_pqp, r.error_vs_pqp),
                (m.error_vs_penalty, r.error_vs_penalty),
                (m.error_vs_finest, r.error_vs_finest),
            ] {
                assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-300), "{}", m.engine);
            }
        }
    }
}

/// The physics of the committed run: the peers solve pqcontact's penalty model,
/// so they agree with its run to round-off amplified by the stiff penalty springs
/// (measured 4e-14..1.4e-12 at 10 x 10 and 20 x 20; 1e-9 leaves a factor of 700 and
/// is far below the model's distance from PQP), and that model is O(1/eps) from PQP
/// (measured 1.3e-3 to 5.7e-3 at eps = 1e5: between 1e-4 and 5e-2).
#[test]
fn committed_peers_agree_with_the_penalty_model() {
    for case in &committed().cases {
        for m in &case.measurements {
            if m.tool == "pqcontact" && m.variant == "pqp" {
                continue;
            }
            assert!(
                m.error_vs_penalty <= 1e-9,
                "{} {:?} {}: {:e} from pqcontact's penalty run",
                case.scene,
                case.n,
                m.engine,
                m.error_vs_penalty
            );
            assert!(
                m.error_vs_pqp > 1e-4 && m.error_vs_pqp < 5e-2,
                "{} {:?} {}: {:e} from PQP",
                case.scene,
                case.n,
                m.engine,
                m.error_vs_pqp
            );
        }
    }
}

/// A smoke run of the fastest peer (the condensed algorithm on CHOLMOD) at 10 x 10,
/// against pqcontact's penalty run of the same scene, in this process.
#[test]
fn peer_runs_and_matches_the_penalty_model() {
    let root = root();
    let python = match performance::peer_python(&root, "skfem") {
        Ok(p) => p,
        Err(why) => {
            println!("SKIPPED peer_runs_and_matches_the_penalty_model: {why}");
            return;
        }
    };
    let config = Config {
        meshes: vec![10],
        repeats: 1,
        budget_s: 30.0,
        ..Config::default()
    };
    let scene = PUNCHES[1];
    let raw = load(&root, scene);
    let pen =
        performance::run_pqcontact(&refined(&raw, 10).unwrap(), scene, true, &config).unwrap();
    let peer = run_peer(
        &root,
        &python,
        "condensed-cholmod",
        scene,
        Some(10),
        &config,
    )
    .unwrap();
    assert_eq!(
        peer.steps_timed, peer.steps,
        "60 steps of 2 ms fit the budget"
    );
    assert_eq!(peer.dofs, pen.dofs);
    // the same model to round-off (measured 1e-12 at 10 x 10)
    let d = peer.history.difference(&pen.history);
    assert!(d <= 1e-8, "{d:e}");
    assert!(peer.versions.contains_key("scikit-sparse"));
}

fn load(root: &Path, relative: &str) -> SceneFile {
    SceneFile::parse(
        &std::fs::read_to_string(root.join(relative)).unwrap(),
        relative,
    )
    .unwrap()
}

/// CHOLMOD factors the same K0bar_ff as pqcontact (`ordering --cholmod`): at 10 x 10
/// both solve K0bar_ff x = 1 and |x|_2 agrees to 1e-10 (checked inside
/// [`ordering::cholmod`]; measured 1e-15), and CHOLMOD's L has the same order of
/// entries as pqcontact's (both within 20% of each other: 3 762-3 911 against 3 857).
#[test]
fn cholmod_factors_the_same_matrix() {
    use pqcontact_verification::ordering;
    let root = root();
    if let Err(why) = performance::peer_python(&root, "skfem") {
        println!("SKIPPED cholmod_factors_the_same_matrix: {why}");
        return;
    }
    let scene = PUNCHES[1];
    let raw = load(&root, scene);
    let ours = ordering::compare(
        &raw,
        scene,
        10,
        &[pqcontact::linalg::factor::Ordering::Amd],
        false,
        1,
        None,
    )
    .unwrap();
    let file = root.join(scene).canonicalize().unwrap();
    for o in ordering::CHOLMOD_ORDERINGS {
        let c = ordering::cholmod(
            &root,
            &file.display().to_string(),
            10,
            o,
            1,
            ours[0].solution_norm,
        )
        .unwrap()
        .expect("the venv is installed");
        assert_eq!(c.free_dofs, ours[0].free_dofs);
        let ratio = c.column_nnz as f64 / ours[0].column_nnz as f64;
        assert!((0.8..1.25).contains(&ratio), "{o}: {ratio}");
    }
}
