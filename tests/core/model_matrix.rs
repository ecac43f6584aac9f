//! `mul_add` on a `ModelMatrix` (src/fem/assembly.rs): by three dense diagonals when
//! every entry has |i - j| <= 1, by the compressed columns otherwise, it gives to the
//! bit what the plain scatter over the compressed columns gives (column after column in
//! increasing j, those with x_j != 0, y_i += a_ij (alpha x_j) in each column's order),
//! on random tridiagonal, block-tridiagonal and general sparse matrices, with explicit
//! zeros and infinities among the entries, signed zeros, subnormals, infinities and
//! NaN in x and y starting with -0 entries: a skipped term or one added in another
//! order shows as a different signed zero, a NaN where there was none, or a last bit
//! (a NaN's own bits are not compared: [`bits`]).

use crate::ordering::{fe_matrix, stream};
use crate::shipped;
use faer::sparse::{SparseColMat, Triplet};
use pqcontact::fem::assembly::{mul_add, ModelMatrix, SparseMatrix};
use proptest::prelude::*;

/// The plain scatter over the compressed columns: the reference.
fn scatter(a: &SparseMatrix, x: &[f64], alpha: f64, y: &mut [f64]) {
    let sym = a.symbolic();
    let (col_ptr, row_idx, val) = (sym.col_ptr(), sym.row_idx(), a.val());
    for (j, &xj) in x.iter().enumerate() {
        if xj == 0.0 {
            continue;
        }
        let s = alpha * xj;
        for k in col_ptr[j]..col_ptr[j + 1] {
            y[row_idx[k]] += val[k] * s;
        }
    }
}

/// The bits of each entry, every NaN as the one canonical NaN: Rust leaves a NaN
/// result's sign and payload unspecified (x86 returns the first operand's NaN when
/// both are NaN, and the compiler may swap an addition's operands: the AVX build of
/// the row kernel gave 0x7ff8... where the scatter gave 0xfff8...), so a NaN is
/// compared as a NaN; every other value, signed zeros included, to the bit.
fn bits(v: &[f64]) -> Vec<u64> {
    v.iter()
        .map(|x| if x.is_nan() { f64::NAN } else { *x }.to_bits())
        .collect()
}

/// `mul_add` against `scatter` on `a` (of the form `tridiagonal`) for `x`, `alpha`
/// and the starting `y`, to the bit.
fn check(
    a: SparseMatrix,
    tridiagonal: bool,
    x: &[f64],
    alpha: f64,
    y: &[f64],
) -> Result<(), TestCaseError> {
    let mut expected = y.to_vec();
    scatter(&a, x, alpha, &mut expected);
    let a = ModelMatrix::new(a);
    prop_assert_eq!(a.is_tridiagonal(), tridiagonal);
    let mut got = y.to_vec();
    mul_add(&a, x, alpha, &mut got);
    prop_assert_eq!(bits(&got), bits(&expected));
    Ok(())
}

/// A matrix entry: of either sign and varied magnitude, sometimes an explicit +0 or -0
/// (stored, so its term is added: y_i = -0 becomes +0) or an infinity (0 inf = NaN
/// were a term of x_j = 0 not skipped).
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -1e3f64..1e3,
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::INFINITY),
    ]
}

/// An entry of x or of the starting y: mostly finite of either sign, sometimes +0, -0,
/// a subnormal, an infinity or NaN.
fn entry() -> impl Strategy<Value = f64> {
    prop_oneof![
        10 => -1e3f64..1e3,
        3 => Just(0.0),
        3 => Just(-0.0),
        1 => Just(5e-324),
        1 => Just(-2.5e-310),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(f64::NAN),
    ]
}

/// alpha: 1, -1, a step's scaling, or a zero of either sign.
fn alpha() -> impl Strategy<Value = f64> {
    prop_oneof![Just(1.0), Just(-1.0), -1e4f64..1e4, Just(0.0), Just(-0.0)]
}

/// x and a starting y of `n` entries, y mostly -0.
fn vectors(n: usize) -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    let start = prop_oneof![3 => Just(-0.0), 1 => entry()];
    (
        proptest::collection::vec(entry(), n),
        proptest::collection::vec(start, n),
    )
}

/// The `n x n` matrix of `entries` (summed where repeated).
fn matrix(n: usize, entries: &[(usize, usize, f64)]) -> SparseMatrix {
    let t: Vec<_> = entries
        .iter()
        .map(|&(i, j, v)| Triplet::new(i, j, v))
        .collect();
    SparseColMat::try_new_from_triplets(n, n, &t).expect("indices in range")
}

/// A random tridiagonal `n x n` matrix: each of the 3n - 2 positions stored with a
/// `value` or absent, at least one stored.
fn tridiagonal(n: usize) -> impl Strategy<Value = Vec<(usize, usize, f64)>> {
    let positions: Vec<(usize, usize)> = (0..n)
        .flat_map(|j| (j.saturating_sub(1)..(j + 2).min(n)).map(move |i| (i, j)))
        .collect();
    let slots = positions.len();
    (
        proptest::collection::vec(proptest::option::weighted(0.8, value()), slots),
        0..slots,
    )
        .prop_map(move |(values, always)| {
            (positions.iter().zip(&values).enumerate())
                .filter_map(|(k, (&(i, j), v))| match v {
                    Some(v) => Some((i, j, *v)),
                    None => (k == always).then_some((i, j, 1.5)),
                })
                .collect()
        })
}

/// A block-tridiagonal matrix of blocks of 1 to 8 rows: every position of a block's
/// three diagonals stored, none between blocks (the coupling of two bars of one
/// model), the main diagonal of a block's row absent with probability 1/8 (a
/// massless node).
fn blocks() -> impl Strategy<Value = (usize, Vec<(usize, usize, f64)>)> {
    proptest::collection::vec(1usize..=8, 1..=5).prop_flat_map(|sizes| {
        let n: usize = sizes.iter().sum();
        let mut starts = vec![0];
        starts.extend(sizes.iter().scan(0, |s, &k| {
            *s += k;
            Some(*s)
        }));
        let same_block = move |i: usize, j: usize| {
            starts.iter().filter(|&&s| s <= i).count() == starts.iter().filter(|&&s| s <= j).count()
        };
        (
            proptest::collection::vec(value(), 3 * n),
            proptest::collection::vec(0u8..8, n),
        )
            .prop_map(move |(values, kept)| {
                let mut entries = Vec::new();
                for i in 0..n {
                    if i > 0 && same_block(i, i - 1) {
                        entries.push((i, i - 1, values[3 * i]));
                    }
                    if kept[i] != 0 || i == 0 {
                        entries.push((i, i, values[3 * i + 1]));
                    }
                    if i + 1 < n && same_block(i, i + 1) {
                        entries.push((i, i + 1, values[3 * i + 2]));
                    }
                }
                (n, entries)
            })
    })
}

/// A general sparse `n x n` matrix: random entries, repeated positions summed, and one
/// two or more from the diagonal so that the compressed columns are kept.
fn general(n: usize) -> impl Strategy<Value = Vec<(usize, usize, f64)>> {
    let entry = (0..n, 0..n, value());
    (proptest::collection::vec(entry, 0..=3 * n), 0..n - 2).prop_map(move |(mut e, k)| {
        e.push((k + 2, k, -2.0));
        e
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Tridiagonal matrices of 1 to 24 rows, any pattern of stored positions.
    #[test]
    fn tridiagonal_matches_the_scatter(
        (n, entries, (x, y), alpha) in (1usize..=24).prop_flat_map(|n| {
            (Just(n), tridiagonal(n), vectors(n), alpha())
        }),
    ) {
        check(matrix(n, &entries), true, &x, alpha, &y)?;
    }

    /// Block-tridiagonal matrices: no coupling between blocks, some diagonal entries
    /// absent.
    #[test]
    fn block_tridiagonal_matches_the_scatter(
        ((n, entries), (x, y), alpha) in blocks().prop_flat_map(|(n, e)| {
            (Just((n, e)), vectors(n), alpha())
        }),
    ) {
        check(matrix(n, &entries), true, &x, alpha, &y)?;
    }

    /// General sparse matrices of 3 to 30 rows, by the compressed columns.
    #[test]
    fn general_matches_the_scatter(
        (n, entries, (x, y), alpha) in (3usize..=30).prop_flat_map(|n| {
            (Just(n), general(n), vectors(n), alpha())
        }),
    ) {
        check(matrix(n, &entries), false, &x, alpha, &y)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// FE matrices of 2-D meshes (ordering.rs's `fe_matrix`, 2 to 8 elements a side),
    /// by the compressed columns.
    #[test]
    fn fe_matrices_match_the_scatter(
        nx in 2usize..=8, ny in 2usize..=8, seed in any::<u64>(),
        (x, y) in vectors(2 * 9 * 8), alpha in alpha(),
    ) {
        let a = fe_matrix(nx, ny, stream(seed));
        let n = a.nrows();
        check(a, false, &x[..n], alpha, &y[..n])?;
    }
}

/// The shipped 1-D scenes' M and K take the three diagonals (two bars: coupling
/// absent), the 2-D punch's K the compressed columns.
#[test]
fn shipped_forms() {
    for name in ["bar_impact", "bar_impact_dissimilar"] {
        let model = shipped(name).model;
        assert!(model.mass.is_tridiagonal(), "{name}: M");
        assert!(model.stiffness.is_tridiagonal(), "{name}: K");
    }
    let punch = shipped("punch_friction").model;
    assert!(!punch.stiffness.is_tridiagonal());
}
