//! Work-precision on equal terms (reports/methods.md, issue 15 item 4) on coarse grids:
//! the common reference's estimated error lies below every error charted against it,
//! and on the bars, against the exact solution, the errors converge at the expected
//! order when h and dt are refined together.

use pqcontact::scene::SceneFile;
use pqcontact_verification::methods::Method;
use pqcontact_verification::work_precision::{self, Case, Grid, Refinement, Resolution, Study};

const FACTOR: f64 = 100.0;

fn study(case: Case, grid: Grid) -> Study {
    let setting = case.setting();
    let path = format!(
        "{}/../scenes/{}.toml",
        env!("CARGO_MANIFEST_DIR"),
        setting.scene
    );
    let raw = SceneFile::parse(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
    let ex =
        work_precision::Example::new(case, raw, &path, grid, FACTOR * setting.stiffness).unwrap();
    work_precision::study(&ex, &Method::ALL).unwrap()
}

fn res(elements: usize, dt: f64) -> Resolution {
    Resolution { elements, dt }
}

/// Every series ran (or says why not), and the reference's estimated error is
/// below the smallest error charted: the reference resolves what the charts show.
fn reference_below_every_error(s: &Study) {
    let smallest = s.smallest_error();
    let est = s.reference.estimated_error;
    assert!(
        est < smallest,
        "{:?}: reference error {est:e} not below the smallest charted {smallest:e}",
        s.case
    );
    for series in &s.series {
        assert!(
            !series.runs.is_empty() || series.not_run.is_some(),
            "{series:?}"
        );
    }
}

/// The bars at Courant 2 (40, 80, 160 elements): against the exact solution the
/// interface displacement converges like h^(2/3) (its velocity jumps at impact and
/// release; docs/verification.md section 1, fitted orders 0.66-0.77 from 80 to 640
/// elements in tests/convergence.rs). The report's run measured, 40 to 320
/// elements, 0.65-0.84 for the trapezoidal PQP schemes, penalty and Moreau-Jean and
/// 0.53 for gamma = 0.6 (first order in dt between the kinks): band [0.45, 0.95],
/// each level below the last. The explicit method is left out: its dt is set by its
/// critical step, not by h, and its penalty contact chatters (97 to 631 switches),
/// so its error is not monotone (measured 3.2e-3, 8.0e-3, 2.7e-3).
#[test]
fn bars_converge_at_the_expected_order() {
    let paper = res(40, 5e-3);
    let s = study(
        Case::Bars,
        Grid {
            paper,
            fixed_h: vec![paper, res(40, 2.5e-3)],
            together: paper.halvings(3),
            reference: [paper; 3],
        },
    );
    assert_eq!(s.reference.estimated_error, 0.0);
    reference_below_every_error(&s);
    for m in Method::ALL.into_iter().filter(|m| !m.is_explicit()) {
        let together = s.of(m, Refinement::Together).unwrap();
        assert_eq!(together.runs.len(), 3, "{m:?}: {:?}", together.not_run);
        for w in together.runs.windows(2) {
            assert!(w[1].error < w[0].error, "{m:?}: {together:?}");
        }
        let p = together.fitted_order().unwrap();
        assert!((0.45..=0.95).contains(&p), "{m:?}: order {p}");
    }
}

/// The H structure, coarse: reference contact-stabilised Newmark at 40 elements
/// per beam, dt 1.25e-5 (levels 10 / 5e-5, 20 / 2.5e-5, 40 / 1.25e-5); charted
/// 5 and 10 elements. The report's grid measured 2.0e-8 against a smallest
/// charted 1.6e-7 (order 2.89 in h and dt together).
#[test]
fn h_structure_reference_resolves_the_charts() {
    let s = study(
        Case::HStructure,
        Grid {
            paper: res(10, 5e-5),
            fixed_h: vec![res(10, 1e-4), res(10, 5e-5)],
            together: res(5, 1e-4).halvings(2),
            reference: res(10, 5e-5).halvings(3).try_into().unwrap(),
        },
    );
    reference_below_every_error(&s);
}

/// The punch, coarse: reference mass redistribution at 40 x 40, dt 1.25e-4 (levels
/// 10, 20, 40); charted 5 and 10 elements a side. The report's grid (reference
/// 80 x 80) measured 3.0e-3 against a smallest charted 6.9e-3: the force converges
/// at first order in h (order 1.13), so the margin is about the refinement ratio 2.
#[test]
fn punch_reference_resolves_the_charts() {
    let s = study(
        Case::Punch,
        Grid {
            paper: res(10, 5e-4),
            fixed_h: vec![res(10, 1e-3), res(10, 5e-4)],
            together: res(5, 1e-3).halvings(2),
            reference: res(10, 5e-4).halvings(3).try_into().unwrap(),
        },
    );
    reference_below_every_error(&s);
}
