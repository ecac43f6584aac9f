//! The fill-reducing orderings of the sparse Cholesky factor (src/linalg/ordering.rs):
//! nested dissection solves as AMD does, to round-off, on random SPD matrices of
//! the FE graph's shape, and [`Ordering::Fewest`] keeps the smaller factor.

use pqcontact::fem::assembly::{SparseMatrix, TripletAssembler};
use pqcontact::linalg::factor::{Factor, Ordering};
use pqcontact::linalg::ordering::FEWEST_ND_FROM;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed, TestRunner};

/// A matrix of the graph of `nx x ny` bilinear quadrilaterals with two dofs per
/// node (the punch's), the bottom row of nodes held (their dofs numbered out):
/// each element adds G^T G for a random 8 x 8 G (entries from `next`, in
/// [-1, 1]) and each dof a random diagonal in [0.05, 1.05], so the matrix is SPD
/// with a condition number of a few thousand at most.
pub(crate) fn fe_matrix(nx: usize, ny: usize, mut next: impl FnMut() -> f64) -> SparseMatrix {
    let node = |i: usize, j: usize| j * (nx + 1) + i;
    // dofs of the nodes above the bottom row, numbered row by row
    let dof = |n: usize, c: usize| (n > nx).then(|| 2 * (n - (nx + 1)) + c);
    let n_dofs = 2 * (nx + 1) * ny;
    let mut t = TripletAssembler::default();
    for j in 0..ny {
        for i in 0..nx {
            let nodes = [
                node(i, j),
                node(i + 1, j),
                node(i + 1, j + 1),
                node(i, j + 1),
            ];
            let dofs: Vec<Option<usize>> = (nodes.iter())
                .flat_map(|&n| [dof(n, 0), dof(n, 1)])
                .collect();
            let g: Vec<f64> = (0..64).map(|_| next()).collect();
            for (a, da) in dofs.iter().enumerate() {
                for (b, db) in dofs.iter().enumerate() {
                    if let (Some(da), Some(db)) = (da, db) {
                        let v: f64 = (0..8).map(|k| g[k * 8 + a] * g[k * 8 + b]).sum();
                        t.add(*da, *db, v);
                    }
                }
            }
        }
    }
    for d in 0..n_dofs {
        t.add(d, d, 0.55 + 0.5 * next());
    }
    t.build(n_dofs)
}

/// A xorshift stream of values in [-1, 1].
pub(crate) fn stream(mut seed: u64) -> impl FnMut() -> f64 {
    seed |= 1;
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// 24 cases from the fixed `seed`, failures kept in this file's regressions.
fn runner(seed: u64) -> TestRunner {
    TestRunner::new(Config {
        cases: 24,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/core/proptest-regressions/ordering.txt"
        )))),
        ..Config::default()
    })
}

/// On random SPD matrices of the FE graph (4 to 45 elements a side, up to 4 140
/// dofs, across [`FEWEST_ND_FROM`]) and a random right-hand side, the solve with
/// nested dissection equals the one with AMD to 1e-10 of its largest entry (the
/// two differ by the order of the eliminations only: round-off of eps cond(A),
/// cond(A) of a few thousand); the factor with nested dissection says so, and
/// [`Ordering::Fewest`] stores min(nnz) of the two from FEWEST_ND_FROM dofs on and
/// AMD's below.
#[test]
fn proptest_nested_dissection_solves_as_amd() {
    let strategy = (4usize..=45, 4usize..=45, any::<u64>());
    let mut runner = runner(0x5EED_0D18);
    let result = runner.run(&strategy, |(nx, ny, seed)| {
        let mut next = stream(seed);
        let a = fe_matrix(nx, ny, &mut next);
        let n = a.nrows();
        let b: Vec<f64> = (0..n).map(|_| next()).collect();
        let amd = Factor::with_ordering(a.as_ref(), Ordering::Amd).expect("SPD");
        let nd = Factor::with_ordering(a.as_ref(), Ordering::NestedDissection).expect("SPD");
        prop_assert_eq!(amd.ordering(), Ordering::Amd);
        prop_assert_eq!(nd.ordering(), Ordering::NestedDissection);
        let (mut x_amd, mut x_nd) = (b.clone(), b.clone());
        amd.solve_in_place(&mut x_amd);
        nd.solve_in_place(&mut x_nd);
        let scale = x_amd.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let diff = (x_amd.iter().zip(&x_nd)).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        prop_assert!(
            diff <= 1e-10 * scale,
            "{nx} x {ny}: {diff:.3e} of {scale:.3e}"
        );
        let fewest = Factor::new(a.as_ref()).expect("SPD");
        if n < FEWEST_ND_FROM {
            prop_assert_eq!(fewest.ordering(), Ordering::Amd);
        } else {
            prop_assert_eq!(fewest.nnz(), amd.nnz().min(nd.nnz()), "{} x {}", nx, ny);
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// A matrix without off-diagonal entries (a lumped mass) has no graph to dissect:
/// nested dissection falls back to AMD and solves exactly.
#[test]
fn a_diagonal_matrix_falls_back_to_amd() {
    let mut t = TripletAssembler::default();
    (0..5).for_each(|i| t.add(i, i, (i + 1) as f64));
    let a = t.build(5);
    let f = Factor::with_ordering(a.as_ref(), Ordering::NestedDissection).expect("SPD");
    assert_eq!(f.ordering(), Ordering::Amd);
    let mut x = vec![1.0; 5];
    f.solve_in_place(&mut x);
    for (i, x) in x.iter().enumerate() {
        assert!((x - 1.0 / (i + 1) as f64).abs() <= 1e-15, "{i}: {x}");
    }
}

/// With candidate dofs numbered last ([`Factor::with_last`]), on random SPD matrices
/// of the FE graph (3 to 30 elements a side) with the top row of nodes and a random
/// tenth of the other dofs as candidates, by AMD and by nested dissection:
/// - the candidates take the last n_c positions and the factor says so;
/// - every column L^-1 P e_i of a candidate i is exactly zero above row n - n_c
///   (its nonzeros are the elimination-tree ancestors of pos(i), all of them
///   candidates), so nnz(Y) <= n_c (n_c + 1)/2;
/// - the solve equals the plain AMD one to 1e-10 of its largest entry (the two
///   differ by the order of the eliminations only: round-off of eps cond(A), cond(A)
///   of a few thousand, as in [`proptest_nested_dissection_solves_as_amd`]).
#[test]
fn proptest_candidates_last_are_last() {
    let strategy = (3usize..=30, 3usize..=30, any::<u64>());
    let mut runner = runner(0x1A57_0D18);
    let result = runner.run(&strategy, |(nx, ny, seed)| {
        let mut next = stream(seed);
        let a = fe_matrix(nx, ny, &mut next);
        let n = a.nrows();
        let top = n - 2 * (nx + 1);
        let last: Vec<usize> = (0..n).filter(|&d| d >= top || next() > 0.8).collect();
        let nc = last.len();
        let b: Vec<f64> = (0..n).map(|_| next()).collect();
        let amd = Factor::with_ordering(a.as_ref(), Ordering::Amd).expect("SPD");
        let mut x_amd = b.clone();
        amd.solve_in_place(&mut x_amd);
        let scale = x_amd.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for ordering in [Ordering::Amd, Ordering::NestedDissection] {
            let f = Factor::with_last(a.as_ref(), ordering, &last).expect("SPD");
            prop_assert_eq!(f.ordering(), ordering);
            prop_assert_eq!(f.last(), nc);
            let mut positions: Vec<usize> = last.iter().map(|&i| f.position(i)).collect();
            positions.sort_unstable();
            prop_assert_eq!(positions, (n - nc..n).collect::<Vec<_>>());
            for &i in &last {
                let mut e = vec![0.0; n];
                e[f.position(i)] = 1.0;
                f.forward(faer::MatMut::from_column_major_slice_mut(&mut e, n, 1));
                let above = e[..n - nc].iter().position(|&v| v != 0.0);
                prop_assert_eq!(above, None, "{} x {}, {:?}: dof {}", nx, ny, ordering, i);
            }
            prop_assert!(f.unit_forward_nnz(&last) <= nc * (nc + 1) / 2);
            let mut x = b.clone();
            f.solve_in_place(&mut x);
            let diff = (x_amd.iter().zip(&x)).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
            prop_assert!(
                diff <= 1e-10 * scale,
                "{nx} x {ny}, {ordering:?}: {diff:.3e} of {scale:.3e}"
            );
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// Without trailing dofs [`Factor::with_last`] is [`Factor::with_ordering`]: the same
/// permutation, so the same factor (faer's AMD, METIS's ND postordered).
#[test]
fn no_trailing_dofs_is_the_plain_ordering() {
    let a = fe_matrix(12, 9, stream(7));
    for ordering in [Ordering::Amd, Ordering::NestedDissection] {
        let plain = Factor::with_ordering(a.as_ref(), ordering).expect("SPD");
        let trailing = Factor::with_last(a.as_ref(), ordering, &[]).expect("SPD");
        assert_eq!(trailing.last(), 0);
        for i in 0..a.nrows() {
            assert_eq!(plain.position(i), trailing.position(i), "{ordering:?}: {i}");
        }
    }
}

/// All dofs trailing, or a diagonal matrix with trailing dofs (no graph for METIS):
/// the orderings still factor and solve exactly.
#[test]
fn degenerate_trailing_sets_factor() {
    let mut t = TripletAssembler::default();
    (0..5).for_each(|i| t.add(i, i, (i + 1) as f64));
    let a = t.build(5);
    for last in [vec![1, 3], (0..5).collect()] {
        let f = Factor::with_last(a.as_ref(), Ordering::NestedDissection, &last).expect("SPD");
        assert_eq!(f.ordering(), Ordering::Amd, "{last:?}");
        assert!(last.iter().all(|&i| f.position(i) >= 5 - last.len()));
        let mut x = vec![1.0; 5];
        f.solve_in_place(&mut x);
        for (i, x) in x.iter().enumerate() {
            assert!((x - 1.0 / (i + 1) as f64).abs() <= 1e-15, "{i}: {x}");
        }
    }
}
