//! The scale study (`pqcontact-verification scale`) on the shipped punch at two
//! meshes: what it counts is checked exactly, what it times only for consistency
//! (timings belong to `cargo bench` and to the study's own output, not to tests).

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
        assert!((p.ratio - p.step_s / p.solve_s).abs() < 1e-12 * p.ratio);
    }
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
