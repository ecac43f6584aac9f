//! Static condensation (docs/method.md section 4) checked against the full system.

use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;
use pqcontact::contact::condense::Condensation;
use proptest::prelude::*;

/// A chain of `n` dofs with springs `k[i]` between neighbours and masses `m[i]`
/// scaled into a positive definite K0 = m/h^2 + K, plus a tail of prescribed dofs.
fn chain(k: &[f64], m: &[f64], n_prescribed: usize) -> (SparseColMat<usize, f64>, usize) {
    let n = m.len();
    let mut t = Vec::new();
    for (i, &mi) in m.iter().enumerate() {
        t.push(Triplet::new(i, i, mi * 400.0));
    }
    for (i, &ki) in k.iter().enumerate().take(n - 1) {
        for (a, b, s) in [
            (i, i, ki),
            (i + 1, i + 1, ki),
            (i, i + 1, -ki),
            (i + 1, i, -ki),
        ] {
            t.push(Triplet::new(a, b, s));
        }
    }
    (
        SparseColMat::try_new_from_triplets(n, n, &t).unwrap(),
        n - n_prescribed,
    )
}

fn dense(a: &SparseColMat<usize, f64>) -> Mat<f64> {
    a.to_dense()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// For random SPD chains, random contact rows and random multipliers, the
    /// recovered increment satisfies the full system to round-off:
    /// K0_ff du_f = Rbar_f - K0_fp du_p - B_f^T p, and the contact "strain" equals
    /// G^T lambda exactly in the penalty-free limit: B du + delta_hat = G^T lambda
    /// (checked to 1e-10 relative to the scale of the data).
    #[test]
    fn recovery_solves_the_full_system(
        k in proptest::collection::vec(0.5f64..5.0, 8),
        m in proptest::collection::vec(0.1f64..2.0, 8),
        rbar in proptest::collection::vec(-1.0f64..1.0, 8),
        lambda in proptest::collection::vec(0.0f64..0.1, 1),
        gap in 0.0f64..0.1,
        du_p in -0.1f64..0.1,
        pair in (0usize..3, 3usize..6),
    ) {
        let (k0, nf) = chain(&k, &m, 1);
        let (i, j) = pair;
        // one normal row between dofs i and j, plus a row touching the prescribed dof
        let rows = vec![vec![(i, -1.0), (j, 1.0)], vec![(6, -1.0), (7, 1.0)]];
        let a = Mat::from_fn(2, 2, |r, c| if r == c { 1.0 } else { 0.0 });
        let candidates: Vec<usize> = rows.iter().flatten().map(|r| r.0).collect();
        let cond = Condensation::new(k0.clone(), nf, &candidates).unwrap();
        let op = cond.operator(rows.clone(), a.clone(), a).unwrap();
        let mut du = vec![0.0; 8];
        du[7] = du_p;
        let free = cond.forward(&rbar, &mut du);
        let delta_hat = [gap, 0.0];
        let s_free = op.contact_strain(&du, &delta_hat);
        let lam = [lambda[0], 0.0];
        let p = op.recover(&cond, free, &s_free, &lam, &mut du);
        let kd = dense(&k0);
        for r in 0..nf {
            let lhs: f64 = (0..8).map(|c| kd[(r, c)] * du[c]).sum();
            let bt_p: f64 = rows.iter().zip(&p).map(|(row, pk)| {
                row.iter().filter(|(d, _)| *d == r).map(|(_, c)| c * pk).sum::<f64>()
            }).sum();
            prop_assert!((lhs - (rbar[r] - bt_p)).abs() < 1e-10, "row {r}");
        }
        let s = op.contact_strain(&du, &delta_hat);
        for (sk, lk) in s.iter().zip(lam) {
            prop_assert!((sk - lk).abs() < 1e-10, "{s:?} vs {lam:?}");
        }
    }
}

/// M = A W^-1 G^T for one frictionless row between two single-dof bodies of
/// stiffness ka, kb: W = 1/ka + 1/kb, M = ka kb / (ka + kb) (docs/method.md section 4).
#[test]
fn lcp_matrix_of_two_bodies() {
    let (ka, kb) = (3.0, 5.0);
    let k0 = SparseColMat::try_new_from_triplets(
        2,
        2,
        &[Triplet::new(0, 0, ka), Triplet::new(1, 1, kb)],
    )
    .unwrap();
    let one = Mat::from_fn(1, 1, |_, _| 1.0);
    let cond = Condensation::new(k0, 2, &[0, 1]).unwrap();
    let op = cond
        .operator(vec![vec![(0, -1.0), (1, 1.0)]], one.clone(), one)
        .unwrap();
    let m = op.lcp_matrix()[(0, 0)];
    assert!((m - ka * kb / (ka + kb)).abs() < 1e-14, "{m}");
}

/// Two identical rows make W singular: reported, not a panic.
#[test]
fn dependent_rows_are_an_error() {
    let k0 = SparseColMat::try_new_from_triplets(
        2,
        2,
        &[Triplet::new(0, 0, 1.0), Triplet::new(1, 1, 1.0)],
    )
    .unwrap();
    let row = vec![(0, -1.0), (1, 1.0)];
    let eye = Mat::from_fn(2, 2, |r, c| if r == c { 1.0 } else { 0.0 });
    let cond = Condensation::new(k0, 2, &[0, 1]).unwrap();
    assert!(cond
        .operator(vec![row.clone(), row], eye.clone(), eye)
        .is_err());
}

/// A plate-like SPD matrix on an m x m grid of nodes with two dofs each: a mass
/// term and springs to the eight neighbours coupling both components (the block
/// [[s, s/3], [s/3, s]] per pair), the sparsity of a Q4 mesh's K0bar.
fn plate(m: usize) -> SparseColMat<usize, f64> {
    let id = |i: usize, j: usize, c: usize| 2 * (i * m + j) + c;
    let mut t = Vec::new();
    let mut e = 0usize;
    for i in 0..m {
        for j in 0..m {
            t.extend((0..2).map(|c| Triplet::new(id(i, j, c), id(i, j, c), 0.5)));
            for (di, dj) in [(0, 1), (1, -1), (1, 0), (1, 1)] {
                let (a, b) = (i as isize + di, j as isize + dj);
                if a < 0 || b < 0 || a >= m as isize || b >= m as isize {
                    continue;
                }
                let (a, b) = (a as usize, b as usize);
                let s = 1.0 + ((e * 7919) % 13) as f64 / 13.0;
                e += 1;
                for (c, d) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    let v = if c == d { s } else { s / 3.0 };
                    let (p, q) = (id(i, j, c), id(a, b, d));
                    let (pt, qt) = (id(i, j, d), id(a, b, c));
                    t.extend([
                        Triplet::new(p, pt, v),
                        Triplet::new(q, qt, v),
                        Triplet::new(p, q, -v),
                        Triplet::new(q, p, -v),
                    ]);
                }
            }
        }
    }
    let n = 2 * m * m;
    SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
}

/// The split solve (docs/method.md section 4; src/linalg/factor.rs) on a small (simplicial)
/// and a large (supernodal) factor, against faer's own sparse Cholesky solve:
/// - forward + back solves K x = r to 1e-12 relative residual;
/// - the forward half alone gives x on the candidate dofs (Y^T z) to 1e-12;
/// - S = Y^T Y equals E_c^T K^-1 E_c to 1e-12;
/// - Y is sparse (the elimination-tree ancestors only): under 30% of n x n_c on
///   the 60 x 60 grid.
#[test]
fn split_solve_matches_the_sparse_cholesky_solve() {
    use faer::linalg::solvers::Solve;
    use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
    for m in [4usize, 60] {
        let k = plate(m);
        let n = k.nrows();
        let r: Vec<f64> = (0..n)
            .map(|i| ((i * 31) % 17) as f64 / 17.0 - 0.4)
            .collect();
        // the top row of nodes, both components
        let candidates: Vec<usize> = (2 * (m - 1) * m..n).collect();
        let cond = Condensation::new(k.clone(), n, &candidates).unwrap();
        assert_eq!(cond.factor().is_supernodal(), m == 60, "m = {m}");
        let symbolic = SymbolicLlt::try_new(k.symbolic(), faer::Side::Lower).unwrap();
        let reference =
            Llt::try_new_with_symbolic(symbolic, k.as_ref(), faer::Side::Lower).unwrap();
        let x = reference.solve(Mat::from_fn(n, 1, |i, _| r[i]));
        let scale = (0..n).map(|i| x[(i, 0)].abs()).fold(0.0, f64::max);
        let mut du = vec![0.0; n];
        let free = cond.forward(&r, &mut du);
        for &c in &candidates {
            assert!(
                (du[c] - x[(c, 0)]).abs() < 1e-12 * scale,
                "m = {m}, dof {c}"
            );
        }
        cond.back(free, &mut du);
        let kdu = &k * Mat::from_fn(n, 1, |i, _| du[i]);
        let residual = (0..n)
            .map(|i| (kdu[(i, 0)] - r[i]).abs())
            .fold(0.0, f64::max);
        assert!(residual < 1e-12, "m = {m}: residual {residual:e}");
        let nc = candidates.len();
        let e = Mat::from_fn(n, nc, |i, k| f64::from(u8::from(i == candidates[k])));
        let s_exact = e.transpose() * reference.solve(&e);
        let eye = Mat::from_fn(nc, nc, |i, j| f64::from(u8::from(i == j)));
        let rows: Vec<Vec<(usize, f64)>> = candidates.iter().map(|&c| vec![(c, 1.0)]).collect();
        let w = cond.operator(rows, eye.clone(), eye).unwrap();
        let err = (w.delassus() - &s_exact).norm_max() / s_exact.norm_max();
        assert!(err < 1e-12, "m = {m}: S error {err:e}");
        if m == 60 {
            let fill = cond.contact_columns_nnz() as f64 / (n * nc) as f64;
            assert!(fill < 0.3, "Y fill {fill}");
        }
    }
}

/// The substitutions of one column, the time step's (written out for a simplicial
/// factor, src/linalg/factor.rs), agree to the bit with faer's of two columns on the
/// friction punch's K0bar (210 dofs, a simplicial factor): the same operations in
/// the same order, so no result of a run changes with them.
#[test]
fn one_column_substitutions_match_faers_to_the_bit() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/punch_friction.toml");
    let scene = pqcontact::Scene::load(path.as_ref()).unwrap();
    let sim = scene.simulation().unwrap();
    let factor = sim.condensation().factor();
    assert!(!factor.is_supernodal());
    let n = factor.n();
    let x: Vec<f64> = (0..n)
        .map(|i| ((i * 7919) % 1000) as f64 / 250.0 - 2.0)
        .collect();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (mut one, mut two) = (x.clone(), [&x[..], &x[..]].concat());
    for back in [false, true] {
        let substitute = |v: &mut [f64], k: usize| {
            let m = faer::MatMut::from_column_major_slice_mut(v, n, k);
            if back {
                factor.back(m)
            } else {
                factor.forward(m)
            }
        };
        substitute(&mut one, 1);
        substitute(&mut two, 2);
        assert_eq!(bits(&one), bits(&two[..n]), "back: {back}");
        assert_eq!(bits(&one), bits(&two[n..]), "back: {back}");
    }
    assert_ne!(bits(&one), bits(&x));
}
