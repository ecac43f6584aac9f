//! The sparse columns of the condensation, Y = L^-1 P E_c, stored by runs of
//! consecutive rows in groups of four columns (`SparseColumns`, src/linalg/factor.rs;
//! docs/method.md section 4.7): `dots` and `subtract` perform, bit for bit, the
//! per-entry computations of a plain sparse column (each column's products summed in
//! ascending row from the neutral element of `Iterator::sum`; x_i -= v y_k column by
//! column in ascending k, each in ascending row), on random columns and on the
//! columns of random SPD factors, simplicial and supernodal.

use crate::ordering::{fe_matrix, stream};
use pqcontact::linalg::factor::{Factor, SparseColumns};
use proptest::prelude::*;

/// The nonzero entries of a dense column, ascending: what a plain sparse column of
/// row indices and values stores.
fn nonzeros(column: &[f64]) -> Vec<(usize, f64)> {
    (column.iter().copied().enumerate())
        .filter(|&(_, v)| v != 0.0)
        .collect()
}

/// The per-entry dot product of a plain sparse column with x, in its order.
fn dot_per_entry(column: &[(usize, f64)], x: &[f64]) -> f64 {
    column.iter().map(|&(i, v)| v * x[i]).sum()
}

/// x -= Y y per entry: column after column in ascending k (those with y_k != 0),
/// each in ascending row.
fn subtract_per_entry(columns: &[Vec<(usize, f64)>], y: &[f64], x: &mut [f64]) {
    for (column, &a) in columns.iter().zip(y).filter(|(_, &a)| a != 0.0) {
        for &(i, v) in column {
            x[i] -= v * a;
        }
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Checks `y` against the plain sparse columns `plain` (its entries, `nnz`, `dot`,
/// `dots` and `subtract`) for the vectors `x` and `coefficients`, to the bit.
fn check(
    y: &SparseColumns,
    plain: &[Vec<(usize, f64)>],
    x: &[f64],
    coefficients: &[f64],
) -> Result<(), TestCaseError> {
    prop_assert_eq!(y.ncols(), plain.len());
    prop_assert_eq!(y.nrows(), x.len());
    prop_assert_eq!(y.nnz(), plain.iter().map(Vec::len).sum::<usize>());
    let mut seen = Vec::new();
    y.dots(x, |k, v| seen.push((k, v.to_bits())));
    let expected: Vec<(usize, u64)> = (plain.iter().enumerate())
        .map(|(k, column)| (k, dot_per_entry(column, x).to_bits()))
        .collect();
    prop_assert_eq!(seen, expected);
    for (k, column) in plain.iter().enumerate() {
        let entries: Vec<(usize, u64)> = y.entries(k).map(|(i, v)| (i, v.to_bits())).collect();
        let stored: Vec<(usize, u64)> = column.iter().map(|&(i, v)| (i, v.to_bits())).collect();
        prop_assert_eq!(entries, stored, "column {}", k);
        prop_assert_eq!(y.dot(k, x).to_bits(), dot_per_entry(column, x).to_bits());
    }
    let (mut got, mut expected) = (x.to_vec(), x.to_vec());
    y.subtract(coefficients, &mut got);
    subtract_per_entry(plain, coefficients, &mut expected);
    prop_assert_eq!(bits(&got), bits(&expected));
    Ok(())
}

/// A value of x or of a coefficient: mostly of either sign and of varied magnitude,
/// sometimes +0 or -0 (their products are signed zeros, which a changed order or an
/// added term would show).
fn entry() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -1e3f64..1e3,
        1 => Just(0.0),
        1 => Just(-0.0),
    ]
}

/// One dense column of `n` rows: empty, full, a run ending at the last row, or
/// random runs (zeros of either sign between them), with values of either sign.
fn column(n: usize) -> impl Strategy<Value = Vec<f64>> {
    let values = proptest::collection::vec(
        prop_oneof![4 => -2.0f64..2.0, 1 => Just(0.0), 1 => Just(-0.0)],
        n,
    );
    (0usize..4, values, 0..n.max(1)).prop_map(move |(kind, mut v, from)| {
        match kind {
            0 => v.fill(0.0),
            1 => v.iter_mut().filter(|x| **x == 0.0).for_each(|x| *x = 0.5),
            2 => {
                v[..from].fill(0.0);
                v[from..]
                    .iter_mut()
                    .filter(|x| **x == 0.0)
                    .for_each(|x| *x = -0.25);
            }
            _ => {}
        }
        v
    })
}

/// Random columns: 1 to 40 rows, 0 to 11 columns (groups of four, a last group of
/// one to three), and x and y of `entry`.
fn columns() -> impl Strategy<Value = (Vec<Vec<f64>>, Vec<f64>, Vec<f64>)> {
    (1usize..=40, 0usize..=11).prop_flat_map(|(n, nc)| {
        (
            proptest::collection::vec(column(n), nc),
            proptest::collection::vec(entry(), n),
            proptest::collection::vec(entry(), nc),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// On random columns (empty ones, full ones, runs ending at the last row, single
    /// entries, signed zeros among the values, in x and in y), `SparseColumns` keeps
    /// the nonzeros exactly (exact zeros of either sign left out, `nnz` their count)
    /// and `dot`, `dots` and `subtract` give the per-entry results to the bit.
    #[test]
    fn runs_compute_as_per_entry_columns((dense, x, y) in columns()) {
        let n = x.len();
        let sparse = SparseColumns::from_dense(n, dense.iter().map(Vec::as_slice));
        let plain: Vec<Vec<(usize, f64)>> = dense.iter().map(|c| nonzeros(c)).collect();
        check(&sparse, &plain, &x, &y)?;
    }
}

/// The columns L^-1 P e_i of `factor` for `dofs`, dense, by one forward substitution
/// each (faer's or the one-column one of src/linalg/factor.rs).
fn dense_columns(factor: &Factor, dofs: &[usize]) -> Vec<Vec<f64>> {
    let n = factor.n();
    dofs.iter()
        .map(|&d| {
            let mut e = vec![0.0; n];
            e[factor.position(d)] = 1.0;
            factor.forward(faer::MatMut::from_column_major_slice_mut(&mut e, n, 1));
            e
        })
        .collect()
}

/// `unit_forward_columns` of the FE matrix of nx x ny elements (ordering.rs's
/// `fe_matrix`, from `seed`) for its top row of dofs and a random fifth of the others:
/// the same rows as the dense forward substitutions, values equal to 1e-12 of the
/// column's largest (the supernodal one skips zero blocks: the same operations on the
/// nonzero ones, up to faer's blocking), and `dots` and `subtract` per entry to the bit.
fn check_factor(nx: usize, ny: usize, seed: u64, supernodal: bool) -> Result<(), TestCaseError> {
    let mut next = stream(seed);
    let a = fe_matrix(nx, ny, &mut next);
    let n = a.nrows();
    let factor = Factor::new(a.as_ref()).expect("SPD");
    prop_assert_eq!(factor.is_supernodal(), supernodal, "{} x {}", nx, ny);
    let top = n - 2 * (nx + 1);
    let dofs: Vec<usize> = (0..n).filter(|&d| d >= top || next() > 0.6).collect();
    let y = factor.unit_forward_columns(&dofs);
    let plain: Vec<Vec<(usize, f64)>> = (0..dofs.len()).map(|k| y.entries(k).collect()).collect();
    for (k, dense) in dense_columns(&factor, &dofs).iter().enumerate() {
        let scale = dense.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let rows: Vec<usize> = nonzeros(dense).iter().map(|e| e.0).collect();
        prop_assert_eq!(
            plain[k].iter().map(|e| e.0).collect::<Vec<_>>(),
            rows,
            "column {}",
            k
        );
        for &(i, v) in &plain[k] {
            prop_assert!(
                (v - dense[i]).abs() <= 1e-12 * scale,
                "column {}, row {}",
                k,
                i
            );
        }
        // every column reaches the root of the elimination tree, the last row
        prop_assert_eq!(plain[k].last().map(|e| e.0), Some(n - 1));
    }
    let x: Vec<f64> = (0..n).map(|_| next()).collect();
    let coefficients: Vec<f64> = (0..dofs.len())
        .map(|_| if next() > 0.0 { next() } else { 0.0 })
        .collect();
    check(&y, &plain, &x, &coefficients)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Simplicial factors: 3 to 12 elements a side (up to 312 dofs).
    #[test]
    fn simplicial_columns_compute_as_per_entry_columns(
        nx in 3usize..=12, ny in 3usize..=12, seed in any::<u64>(),
    ) {
        check_factor(nx, ny, seed, false)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4, ..ProptestConfig::default() })]

    /// Supernodal factors: 60 to 64 elements a side (about 8 000 dofs).
    #[test]
    fn supernodal_columns_compute_as_per_entry_columns(
        nx in 60usize..=64, ny in 60usize..=64, seed in any::<u64>(),
    ) {
        check_factor(nx, ny, seed, true)?;
    }
}
