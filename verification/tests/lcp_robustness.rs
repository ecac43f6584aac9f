//! The LCP robustness study (reports/lcp.md, issue 6 item 4): what it measured about
//! which solver fails where, asserted on the same run of the study.

use pqcontact_verification::lcp_robustness::{self, Outcome, SourceResult, Tally};
use std::path::PathBuf;
use std::sync::OnceLock;

fn results() -> &'static [SourceResult] {
    static RESULTS: OnceLock<Vec<SourceResult>> = OnceLock::new();
    RESULTS.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
        lcp_robustness::run(&root).unwrap()
    })
}

fn source(name: &str) -> &'static SourceResult {
    results().iter().find(|r| r.name == name).unwrap()
}

fn tally<'a>(r: &'a SourceResult, solver: &str) -> &'a Tally {
    r.tallies.iter().find(|t| t.solver == solver).unwrap()
}

fn failed_problems(r: &SourceResult, solver: &str) -> Vec<String> {
    r.records
        .iter()
        .filter(|x| x.solver == solver && matches!(x.outcome, Outcome::Failed { .. }))
        .map(|x| x.problem.clone())
        .collect()
}

/// Robust solves every exported per-step LCP of every shipped scene, every Siconos LCP
/// but lcp_Pang_isolated_sol_perturbed (Siconos' own tests expect Lemke to fail there,
/// and enumeration finds no complementary basis: see below) and every converted FC2D
/// LCP. Its residual is the acceptance 1e-10 by construction, so the bound asserted is
/// rounding level: its solutions are pivoting solutions, exact up to rounding (measured
/// at most 7.0e-16); 1e-12 leaves room for n up to ~1000 without admitting a wrong basis.
#[test]
fn robust_solves_everything_that_has_a_solution() {
    for r in results() {
        assert!(r.problems > 0, "{}: no LCPs", r.name);
        let t = tally(r, "robust");
        let expected: Vec<String> = if r.name == "siconos_lcp" {
            vec!["lcp_Pang_isolated_sol_perturbed.dat".into()]
        } else {
            vec![]
        };
        assert_eq!(failed_problems(r, "robust"), expected, "{}", r.name);
        assert_eq!(t.solved + t.failures(), r.problems, "{}", r.name);
        assert!(t.max_residual < 1e-12, "{}: {t:?}", r.name);
    }
}

/// The perturbed Pang LCP: Lemke and robust end on a secondary ray, and enumeration of
/// all 2^3 complementary bases accepts none (no solution with a nonsingular basis).
#[test]
fn pang_perturbed_defeats_the_pivoting_solvers() {
    let r = source("siconos_lcp");
    for solver in ["lemke", "enumeration", "robust"] {
        assert!(
            failed_problems(r, solver).contains(&"lcp_Pang_isolated_sol_perturbed.dat".into()),
            "{solver}"
        );
    }
}

/// The QP needs symmetric M: it is not applicable to any LCP of the frictional punch
/// (mu = 0.3) nor to any converted FC2D problem.
#[test]
fn qp_is_not_applicable_to_frictional_lcps() {
    for name in ["punch_friction", "siconos_fc2d"] {
        let r = source(name);
        let t = tally(r, "qp");
        assert_eq!(
            t.not_applicable.get("M not symmetric"),
            Some(&r.problems),
            "{name}"
        );
        assert!(r.records.iter().all(|x| !x.symmetric), "{name}");
    }
}

/// PGS divides by M_ii: it fails on every converted FC2D LCP, whose slip-speed rows
/// have a zero diagonal (Fc2d::to_lcp), while it solves every per-step LCP of the
/// frictional punch (non-symmetric, positive diagonal; measured 60 of 60).
#[test]
fn pgs_fails_on_the_fc2d_lcps_for_their_zero_diagonal() {
    let fc2d = source("siconos_fc2d");
    let t = tally(fc2d, "pgs");
    assert_eq!(t.solved, 0);
    assert_eq!(
        t.failed.get("NumericalFailure: M_ii <= 0"),
        Some(&fc2d.problems)
    );
    let punch = source("punch_friction");
    assert_eq!(tally(punch, "pgs").solved, punch.problems);
}

/// On the FC2D problems the per-contact Gauss-Seidel reaches its tolerance 1e-10 on
/// every file, and the reactions of Lemke's LCP solutions satisfy Coulomb's law to
/// rounding (measured 9.5e-16; bound 1e-12 as for the LCP residual).
#[test]
fn fc2d_lemke_reactions_satisfy_coulomb() {
    let r = source("siconos_fc2d");
    let nsgs = tally(r, lcp_robustness::NSGS);
    assert_eq!(nsgs.solved, r.problems);
    let lemke = tally(r, "lemke");
    assert_eq!(lemke.solved, r.problems);
    let c = lemke.max_coulomb_residual.unwrap();
    assert!(c < 1e-12, "{c}");
}
