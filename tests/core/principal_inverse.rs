//! The inverse of a principal block kept under changes of its index set
//! (src/linalg/principal.rs): the operator W_CC^-1 of the contacts that carry force,
//! bordered when contacts join and reduced when they leave (docs/method.md section
//! 4.8), against a fresh inverse.

use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, MatRef, Side};
use pqcontact::linalg::principal::PrincipalInverse;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed, TestRunner};
use std::cell::Cell;

/// W_SS^-1 by a fresh Cholesky factorisation, in the order of S.
fn fresh_inverse(w: MatRef<'_, f64>, s: &[usize]) -> Mat<f64> {
    let w_ss = Mat::from_fn(s.len(), s.len(), |i, j| w[(s[i], s[j])]);
    w_ss.llt(Side::Lower).expect("SPD").inverse()
}

/// max |x - y| / max |y|.
fn relative_error(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> f64 {
    let (mut diff, mut scale) = (0.0_f64, 0.0_f64);
    for j in 0..y.ncols() {
        for i in 0..y.nrows() {
            diff = diff.max((x[(i, j)] - y[(i, j)]).abs());
            scale = scale.max(y[(i, j)].abs());
        }
    }
    diff / scale
}

/// Random SPD W of size n from 40 random join/leave moves: each toggles one to
/// four indices (a contact of one or two rows joining or leaving, or several in
/// one pass of the contact LCP) or, one move in eight, jumps to a random set; the
/// new set is ordered ascending (as the contact LCP orders its rows) or shuffled.
/// After every move H must equal a fresh W_SS^-1 in the same order to 1e-12 of
/// its largest entry. W = L L^T + 0.2 I with L's entries in [-1, 1] has condition
/// numbers up to a few hundred at n = 40, where a fresh inverse itself is good to
/// about 1e-13. Updates (not only refreshes) must occur in every draw, and the
/// update path must both grow and shrink sets.
#[test]
fn proptest_updated_inverse_equals_fresh_inverse() {
    let strategy = (4usize..=40).prop_flat_map(|n| {
        (
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec((0..n, 1usize..=4, any::<bool>(), 0u8..8), 40),
            any::<u64>(),
        )
    });
    let (grown, shrunk) = (Cell::new(0u32), Cell::new(0u32));
    let mut runner = TestRunner::new(Config {
        cases: 96,
        rng_seed: RngSeed::Fixed(0x5EED_0018),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/core/proptest-regressions/principal_inverse.txt"
        )))),
        ..Config::default()
    });
    let result = runner.run(&strategy, |(l, moves, mut seed)| {
        let n = (l.len() as f64).sqrt() as usize;
        let w = Mat::from_fn(n, n, |i, j| {
            (0..n).map(|c| l[i * n + c] * l[j * n + c]).sum::<f64>()
                + if i == j { 0.2 } else { 0.0 }
        });
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut member = vec![false; n];
        member[..n / 2].fill(true);
        let start: Vec<usize> = (0..n).filter(|&i| member[i]).collect();
        let mut h = PrincipalInverse::new(w.as_ref(), &start).expect("SPD");
        let mut updates = 0;
        for (first, count, shuffled, jump) in moves {
            if jump == 0 {
                member.iter_mut().for_each(|m| *m = next() % 2 == 0);
            } else {
                for i in (first..first + count).map(|i| i % n) {
                    member[i] = !member[i];
                }
            }
            let mut s: Vec<usize> = (0..n).filter(|&i| member[i]).collect();
            if shuffled {
                for i in (1..s.len()).rev() {
                    s.swap(i, (next() % (i as u64 + 1)) as usize);
                }
            }
            let before = h.index().len();
            h.move_to(w.as_ref(), &s).expect("SPD");
            prop_assert_eq!(h.index(), &s[..]);
            if h.updated() > 0 {
                updates += 1;
                let counter = if s.len() > before { &grown } else { &shrunk };
                counter.set(counter.get() + 1);
            }
            if s.is_empty() {
                continue;
            }
            let error = relative_error(h.inverse(), fresh_inverse(w.as_ref(), &s).as_ref());
            prop_assert!(error <= 1e-12, "n {n}, |S| {}: error {error:.3e}", s.len());
        }
        prop_assert!(updates > 0, "every move refreshed");
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(
        grown.get() > 0 && shrunk.get() > 0,
        "updates that grew {}, shrank {}",
        grown.get(),
        shrunk.get()
    );
}

/// A join that makes W_SS indefinite is refused and leaves H as it was: W =
/// diag(1, 2, -1) with S = {0, 1} joined by 2.
#[test]
fn a_join_that_is_not_positive_definite_is_refused() {
    let w = Mat::from_fn(3, 3, |i, j| match (i, j) {
        (0, 0) => 1.0,
        (1, 1) => 2.0,
        (2, 2) => -1.0,
        _ => 0.0,
    });
    let mut h = PrincipalInverse::new(w.as_ref(), &[0, 1]).expect("SPD block");
    assert!(h.move_to(w.as_ref(), &[0, 1, 2]).is_none());
    assert_eq!(h.index(), &[0, 1]);
    assert!((h.inverse()[(1, 1)] - 0.5).abs() <= 1e-15);
    assert!(PrincipalInverse::new(w.as_ref(), &[2]).is_none());
}
