//! The scale study (`pqcontact-verification scale`) on the shipped punch at three
//! meshes: what it counts is checked exactly, what it times only for consistency
//! (timings belong to `cargo bench` and to the study's own output, not to tests);
//! the pairing of its blocks on made-up times, exactly.

use pqcontact::scene::SceneFile;
use pqcontact_verification::scale;

fn shipped() -> (SceneFile, String) {
    let path = format!(
        "{}/../scenes/punch_friction.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).expect("shipped scene");
    (SceneFile::parse(&text, &path).expect("parses"), path)
}

/// At 10 x 10 and 20 x 20 Q4 with the bottom fixed and the symmetry plane held in
/// x: 2 (n + 1) n - n dofs; the top's n + 1 nodes are the candidates, less the
/// symmetry node's x (2 n + 1 contact dofs). Y = L^-1 P E_c is sparse (under half
/// of n_dofs x n_c), the parts of a step add up to less than the step, and every
/// time is positive and finite.
#[test]
fn counts_and_consistent_times() {
    let (raw, file) = shipped();
    for n in [10usize, 20] {
        let p = scale::measure(&raw, &file, n, 3).expect("runs");
        assert_eq!(p.dofs, 2 * (n + 1) * n - n, "n = {n}");
        assert_eq!(p.contact_dofs, 2 * n + 1, "n = {n}");
        assert!(p.contact_columns_nnz * 2 < p.dofs * p.contact_dofs, "{p:?}");
        assert_eq!(p.steps, 60);
        for t in [p.setup_s, p.solve_s, p.step_s, p.late_step_s] {
            assert!(t.is_finite() && t > 0.0, "{p:?}");
        }
        let parts = p.free_increment_s + p.lcp_s + p.recovery_s;
        assert!(parts > 0.0 && parts < p.step_s, "{p:?}");
        for (ratio, [lo, hi]) in [(p.ratio, p.ratio_range), (p.late_ratio, p.late_ratio_range)] {
            assert!(
                lo > 0.0 && lo <= ratio && ratio <= hi && hi.is_finite(),
                "{p:?}"
            );
        }
    }
}

/// The punch at 4 x 4 (without its probe, a node of the 10 x 10 mesh) sets up in
/// milliseconds, so it is run in blocks of at least one run until 0.5 s of
/// stepping and at least MIN_BLOCKS blocks: the pooled mean step over all the
/// 60-step runs makes at least STEPPING (to round-off in the sum of the runs'
/// seconds), and each median ratio lies in its blocks' range.
#[test]
fn cheap_mesh_runs_in_blocks() {
    let (mut raw, file) = shipped();
    raw.output.probes.clear();
    let p = scale::measure(&raw, &file, 4, 1).expect("runs");
    assert!(p.blocks >= scale::MIN_BLOCKS && p.runs >= p.blocks, "{p:?}");
    let stepped = p.step_s * (p.runs * p.steps) as f64;
    assert!(
        stepped >= scale::STEPPING.as_secs_f64() * (1.0 - 1e-12),
        "{p:?}"
    );
    let [lo, hi] = p.ratio_range;
    assert!(lo <= p.ratio && p.ratio <= hi, "{p:?}");
    let [lo, hi] = p.late_ratio_range;
    assert!(lo <= p.late_ratio && p.late_ratio <= hi, "{p:?}");
}

/// The pairing on made-up solve batches (in us: 1.0 1.05 | 1.1 1.3 1.5 | 2.0 2.2 2.4 |
/// 1.8 2.6) around three blocks whose steps are 1.3 times (their runs' last 5 of 10
/// steps 1.4 times) the median of the two batches beside them, pooled: 1.1, 2.0 and
/// 2.2 us (the upper middle of six at the second), which differ from the medians of
/// the batches before the first two blocks alone (1.05, 1.3), of those after each
/// block alone (1.3, 2.2, 2.6) and of all ten solves (1.8 us, the point's solve_s).
/// The second block has two runs, so its sums are twice one run's. Every block
/// ratio is 1.3 (1.4) to round-off (1e-12 relative: a few divisions of nanosecond
/// counts and inexact microseconds) only if each block's mean step is over all its
/// runs and set against its own two batches pooled.
#[test]
fn each_block_against_its_own_batches() {
    use scale::{median, paired, range, BlockTimes};
    use std::time::Duration;
    let block = |runs: u64, step_ns: u64| BlockTimes {
        runs: runs as usize,
        total: Duration::from_nanos(runs * 10 * step_ns),
        late: Duration::from_nanos(runs * 5 * (step_ns + step_ns / 13)),
        ..BlockTimes::default()
    };
    let batches = [
        vec![1.0e-6, 1.05e-6],
        vec![1.1e-6, 1.3e-6, 1.5e-6],
        vec![2.0e-6, 2.2e-6, 2.4e-6],
        vec![1.8e-6, 2.6e-6],
    ];
    let blocks = [block(1, 1430), block(2, 2600), block(1, 2860)];
    let pair = paired(&batches, &blocks, 10, 5);
    assert_eq!(pair.solve_s, 1.8e-6);
    for (got, want) in [(&pair.ratios, 1.3), (&pair.late_ratios, 1.4)] {
        assert_eq!(got.len(), 3);
        for (k, r) in got.iter().enumerate() {
            assert!((r - want).abs() < 1e-12 * want, "block {k}: {got:?}");
        }
        assert!((median(got) - want).abs() < 1e-12 * want, "{got:?}");
        let [lo, hi] = range(got);
        assert!(lo <= median(got) && median(got) <= hi, "{got:?}");
    }
    // the upper middle of an even count, and the extremes
    assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 3.0);
    assert_eq!(range(&[4.0, 1.0, 3.0, 2.0]), [1.0, 4.0]);
}

/// A scene with two blocks is refused by name, not refined silently.
#[test]
fn two_blocks_are_refused() {
    let path = format!("{}/../scenes/two_blocks.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("shipped scene");
    let raw = SceneFile::parse(&text, &path).expect("parses");
    let err = scale::measure(&raw, &path, 4, 1).expect_err("two blocks");
    assert!(err.to_string().contains("exactly one block"), "{err}");
}

/// The ordering study with the contact dofs last (`ordering --contact-last`) at
/// 10 x 10: the plain orderings and the trailing ones factor the same matrix
/// (|K0bar_ff^-1 1| agrees to 1e-12 relative: the orders of elimination differ, a
/// condition number of at most 1e4 at 210 dofs), the trailing ones confine Y to the
/// dense triangle of the last 21 rows (n_c (n_c + 1)/2 = 231 entries: the top of a
/// connected block couples every candidate to every other through the interior)
/// for more entries of L, and the condensation keeps the plain AMD factor (below
/// FEWEST_ND_FROM dofs) with the contact dofs not last.
#[test]
fn contact_dofs_last_confine_y() {
    use pqcontact::linalg::factor::Ordering;
    use pqcontact_verification::ordering;
    let (raw, file) = shipped();
    let orderings = [Ordering::Amd, Ordering::NestedDissection];
    let points = ordering::compare(&raw, &file, 10, &orderings, true, 1, Some(1)).expect("runs");
    assert_eq!(points.len(), 4);
    let norm = points[0].solution_norm;
    for pair in points.chunks(2) {
        let (plain, last) = (&pair[0], &pair[1]);
        assert!(!plain.contact_last && last.contact_last, "{pair:?}");
        assert_eq!(last.contact_dofs, 21);
        assert_eq!(last.contact_columns_nnz, 21 * 22 / 2, "{last:?}");
        assert!(
            plain.contact_columns_nnz > last.contact_columns_nnz,
            "{pair:?}"
        );
        assert!(last.factor_nnz > plain.factor_nnz, "{pair:?}");
        for p in pair {
            assert!((p.solution_norm - norm).abs() < 1e-12 * norm, "{p:?}");
        }
    }
    let kept: Vec<&str> = (points.iter().filter(|p| p.chosen))
        .map(|p| p.ordering.as_str())
        .collect();
    assert_eq!(kept, ["amd"]);
}
