//! Tests of the LCP module: Lemke's method, the residual and the Siconos reader
//! (docs/method.md sections 2, 4 and 8; docs/verification.md section 6).

use faer::{Mat, MatRef};
use pqcontact::lcp::siconos::{read_lcp, SiconosError};
use pqcontact::lcp::{complementarity_residual, CoveringVector, LcpSolution, LcpStatus, Lemke};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed, TestCaseError, TestRunner};
use std::cell::Cell;
use std::path::{Path, PathBuf};

const SICONOS_LCP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/references/siconos/lcp");

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// Dense matrix from rows.
fn mat(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn solve(m: MatRef<'_, f64>, q: &[f64]) -> LcpSolution {
    Lemke::default().solve(m, q)
}

pub(crate) fn inf_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0_f64, |acc, (x, y)| acc.max((x - y).abs()))
}

pub(crate) fn inf_norm(a: &[f64]) -> f64 {
    a.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()))
}

/// Solves the square system `a x = b` by Gaussian elimination with partial pivoting; `None`
/// if a pivot is below `1e-10` times the largest entry of `a` (numerically singular).
fn gauss_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    let scale = a.iter().flatten().fold(0.0_f64, |acc, x| acc.max(x.abs()));
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))?;
        if a[p][k].abs() <= 1e-10 * scale {
            return None;
        }
        a.swap(k, p);
        b.swap(k, p);
        for i in k + 1..n {
            let f = a[i][k] / a[k][k];
            let (upper, lower) = a.split_at_mut(i);
            for (x, y) in lower[0][k..].iter_mut().zip(&upper[k][k..]) {
                *x -= f * y;
            }
            b[i] -= f * b[k];
        }
    }
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| a[k][j] * b[j]).sum();
        b[k] = (b[k] - s) / a[k][k];
    }
    Some(b)
}

/// Brute force: every complementary basic solution of LCP(M, q). For each of the 2^n index sets
/// S (z_S basic, w_N basic), solves `M_SS z_S = -q_S` (skipping numerically singular M_SS),
/// sets `w_N = M_NS z_S + q_N`, `w_S = 0`, and keeps (z, w) if its residual is <= 1e-9.
pub(crate) fn enumerate_solutions(m: MatRef<'_, f64>, q: &[f64]) -> Vec<(Vec<f64>, Vec<f64>)> {
    let n = q.len();
    assert!(n <= 16, "brute-force enumeration is for small n");
    let mut out = Vec::new();
    for mask in 0u32..(1 << n) {
        let s: Vec<usize> = (0..n).filter(|&i| mask >> i & 1 == 1).collect();
        let a = s
            .iter()
            .map(|&i| s.iter().map(|&j| m[(i, j)]).collect())
            .collect();
        let b = s.iter().map(|&i| -q[i]).collect();
        let Some(zs) = gauss_solve(a, b) else {
            continue;
        };
        let mut z = vec![0.0; n];
        for (&i, &v) in s.iter().zip(&zs) {
            z[i] = v;
        }
        let w: Vec<f64> = (0..n)
            .map(|i| {
                if mask >> i & 1 == 1 {
                    0.0
                } else {
                    q[i] + (0..n).map(|j| m[(i, j)] * z[j]).sum::<f64>()
                }
            })
            .collect();
        if complementarity_residual(m, q, &z, &w) <= 1e-9 {
            out.push((z, w));
        }
    }
    out
}

/// Infeasibility certificate: a row i with `q_i < 0` and `M_ij <= 0` for all j has
/// `w_i = (M z)_i + q_i < 0` for every z >= 0, so the LCP has no feasible point at all.
fn infeasible_row(m: MatRef<'_, f64>, q: &[f64]) -> Option<usize> {
    (0..q.len()).find(|&i| q[i] < 0.0 && (0..q.len()).all(|j| m[(i, j)] <= 0.0))
}

/// Inverse of a small dense matrix, column by column.
fn inverse(a: MatRef<'_, f64>) -> Mat<f64> {
    let n = a.nrows();
    let rows: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| a[(i, j)]).collect())
        .collect();
    let cols: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            let e = (0..n).map(|i| if i == j { 1.0 } else { 0.0 }).collect();
            gauss_solve(rows.clone(), e).expect("matrix is invertible")
        })
        .collect();
    Mat::from_fn(n, n, |i, j| cols[j][i])
}

/// The PQP friction LCP of docs/method.md section 4 for `nc` contacts:
/// `M = A W^-1 G^T`, `q = -A W^-1 r` with A = blockdiag([[1, mu], [-1, mu], [0, 1]]) and
/// G = blockdiag([[1, 0], [-1, 0], [0, 1]]); `r = B du_free + delta` (2 nc values).
/// Returns (M, q, W^-1, G).
fn friction_lcp(
    w: MatRef<'_, f64>,
    r: &[f64],
    mu: f64,
) -> (Mat<f64>, Vec<f64>, Mat<f64>, Mat<f64>) {
    let nc = r.len() / 2;
    let mut a = Mat::<f64>::zeros(3 * nc, 2 * nc);
    let mut g = Mat::<f64>::zeros(3 * nc, 2 * nc);
    for c in 0..nc {
        let (i, j) = (3 * c, 2 * c);
        a[(i, j)] = 1.0;
        a[(i, j + 1)] = mu;
        a[(i + 1, j)] = -1.0;
        a[(i + 1, j + 1)] = mu;
        a[(i + 2, j + 1)] = 1.0;
        g[(i, j)] = 1.0;
        g[(i + 1, j)] = -1.0;
        g[(i + 2, j + 1)] = 1.0;
    }
    let w_inv = inverse(w);
    let aw = &a * &w_inv;
    let m = &aw * g.transpose();
    let rv = Mat::from_fn(2 * nc, 1, |i, _| r[i]);
    let qv = &aw * &rv;
    let q = (0..3 * nc).map(|i| -qv[(i, 0)]).collect();
    (m, q, w_inv, g)
}

/// Contact forces `p = W^-1 (r - G^T lambda)` and plastic increments `G^T lambda`
/// (slip `lambda1 - lambda2` and opening `lambda3` per contact), docs/method.md section 4.
fn recover(
    w_inv: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    r: &[f64],
    lambda: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let gl: Vec<f64> = (0..r.len())
        .map(|i| (0..lambda.len()).map(|k| g[(k, i)] * lambda[k]).sum())
        .collect();
    let p = (0..r.len())
        .map(|i| (0..r.len()).map(|j| w_inv[(i, j)] * (r[j] - gl[j])).sum())
        .collect();
    (p, gl)
}

/// Proptest configuration: fixed seed, failures persisted in `regressions` (a file under
/// tests/core/proptest-regressions, one per property; commit it).
fn proptest_config(cases: u32, regressions: &'static str) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5EED_0001),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(regressions))),
        ..Config::default()
    }
}

macro_rules! regressions {
    ($name:literal) => {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/core/proptest-regressions/",
            $name
        )
    };
}

// ---------------------------------------------------------------------------------------------
// 1. One-dimensional closed form
// ---------------------------------------------------------------------------------------------

/// M = [m], q: for m > 0 the solution is z = max(0, -q/m); for m <= 0 and q < 0 there is none.
#[test]
fn one_dimensional_closed_form() {
    for m in [0.25, 1.0, 3.0, 1e6] {
        for q in [-7.0, -1.0, -1e-3, 0.0, 2.0] {
            let s = solve(mat(&[&[m]]).as_ref(), &[q]);
            let z = (-q / m).max(0.0);
            assert_eq!(s.status, LcpStatus::Solved, "m = {m}, q = {q}");
            assert!(
                (s.z[0] - z).abs() <= 1e-15 * z.max(1.0),
                "m = {m}, q = {q}: {:?}",
                s.z
            );
            assert!((s.w[0] - (m * z + q)).abs() <= 1e-15 * q.abs().max(1.0));
            assert_eq!(s.pivots, if q < 0.0 { 2 } else { 0 });
        }
    }
    for m in [0.0, -2.0] {
        let s = solve(mat(&[&[m]]).as_ref(), &[-1.0]);
        assert_eq!(s.status, LcpStatus::RayTermination, "m = {m}");
    }
    assert_eq!(
        solve(mat(&[&[-2.0]]).as_ref(), &[1.0]).status,
        LcpStatus::Solved
    );
}

// ---------------------------------------------------------------------------------------------
// 2. Friction hand checks of docs/method.md section 4
// ---------------------------------------------------------------------------------------------

/// Point mass m = 1 resting on a rigid floor (n = +y from floor into the mass, tau = +x), one
/// Newmark step with beta = 1/4, dt = 0.1 from rest (u = v = a = 0, gap delta = 0), load P.
/// With K0 = m/(beta dt^2) = 400 and B = I: W = I/K0, du_free = P/K0, r = B du_free + delta,
/// M = A W^-1 G^T = K0 A G^T, q = -A W^-1 r = -A P, p = W^-1 (r - G^T lambda) = P - K0 G^T lambda,
/// du = du_free - K0^-1 p and a_k = du/(beta dt^2) = (P - p)/m.
struct FloorStep {
    sol: LcpSolution,
    p: Vec<f64>,
    accel: Vec<f64>,
    du: Vec<f64>,
}

fn floor_step(load: [f64; 2], mu: f64) -> FloorStep {
    let (mass, beta, dt) = (1.0, 0.25, 0.1);
    let k0 = mass / (beta * dt * dt);
    let w = mat(&[&[1.0 / k0, 0.0], &[0.0, 1.0 / k0]]);
    let r: Vec<f64> = load.iter().map(|f| f / k0).collect();
    let (m, q, w_inv, g) = friction_lcp(w.as_ref(), &r, mu);
    let sol = solve(m.as_ref(), &q);
    let (p, _) = recover(w_inv.as_ref(), g.as_ref(), &r, &sol.z);
    let du: Vec<f64> = (0..2).map(|i| r[i] - p[i] / k0).collect();
    let accel = du.iter().map(|d| d / (beta * dt * dt)).collect();
    FloorStep { sol, p, accel, du }
}

#[test]
fn friction_table_point_mass_on_rigid_floor() {
    let (mu, weight, tol) = (0.3, 10.0, 1e-12);
    let close = |a: &[f64], b: &[f64]| inf_dist(a, b) <= tol * inf_norm(b).max(1.0);

    // F = 2 < mu m g = 3: stick, p = (2, -10), no motion.
    let s = floor_step([2.0, -weight], mu);
    assert_eq!(s.sol.status, LcpStatus::Solved);
    assert!(close(&s.p, &[2.0, -10.0]), "p = {:?}", s.p);
    assert!(close(&s.sol.z, &[0.0, 0.0, 0.0]), "lambda = {:?}", s.sol.z);
    assert!(close(&s.accel, &[0.0, 0.0]));
    assert!(
        close(&s.sol.w, &[1.0, 5.0, 10.0]),
        "nu = -A p = {:?}",
        s.sol.w
    );

    // F = 5: slip in +tau, lambda1 = slip = du_x > 0, p_tau = mu |p_n| = 3, a_x = 2.
    let s = floor_step([5.0, -weight], mu);
    assert_eq!(s.sol.status, LcpStatus::Solved);
    assert!(close(&s.p, &[3.0, -10.0]), "p = {:?}", s.p);
    assert!(
        s.sol.z[0] > 0.0 && s.sol.z[1] == 0.0 && s.sol.z[2] == 0.0,
        "{:?}",
        s.sol.z
    );
    assert!((s.sol.z[0] - s.du[0]).abs() <= tol && (s.du[0] - 0.005).abs() <= tol);
    assert!(close(&s.accel, &[2.0, 0.0]), "a = {:?}", s.accel);

    // F = -5: slip in -tau, lambda2 > 0, p_tau = -3, a_x = -2.
    let s = floor_step([-5.0, -weight], mu);
    assert_eq!(s.sol.status, LcpStatus::Solved);
    assert!(close(&s.p, &[-3.0, -10.0]), "p = {:?}", s.p);
    assert!(
        s.sol.z[1] > 0.0 && s.sol.z[0] == 0.0 && s.sol.z[2] == 0.0,
        "{:?}",
        s.sol.z
    );
    assert!((s.sol.z[1] + s.du[0]).abs() <= tol);
    assert!(close(&s.accel, &[-2.0, 0.0]), "a = {:?}", s.accel);

    // Upward load 15 against the weight 10 (net +5) and a sideways push 1: lift-off, p = 0,
    // lambda3 = gap g_k = du_y = 5/400, lambda1 - lambda2 = du_x = 1/400, a = P/m.
    let s = floor_step([1.0, 15.0 - weight], mu);
    assert_eq!(s.sol.status, LcpStatus::Solved);
    assert!(close(&s.p, &[0.0, 0.0]), "p = {:?}", s.p);
    assert!((s.sol.z[2] - s.du[1]).abs() <= tol && (s.du[1] - 0.0125).abs() <= tol);
    assert!(
        (s.sol.z[0] - s.sol.z[1] - 0.0025).abs() <= tol,
        "{:?}",
        s.sol.z
    );
    assert!(close(&s.accel, &[1.0, 5.0]), "a = {:?}", s.accel);
}

// ---------------------------------------------------------------------------------------------
// 3. Kostreva's cycling examples (docs/verification.md section 6)
// ---------------------------------------------------------------------------------------------

#[test]
fn kostreva_cycling_examples() {
    let m = mat(&[&[1.0, 2.0, 0.0], &[0.0, 1.0, 2.0], &[2.0, 0.0, 1.0]]);
    let s = solve(m.as_ref(), &[-1.0; 3]);
    assert_eq!(s.status, LcpStatus::Solved);
    assert!(inf_dist(&s.z, &[1.0 / 3.0; 3]) <= 1e-12, "z = {:?}", s.z);
    assert!(inf_norm(&s.w) <= 1e-12 && s.residual <= 1e-12);

    // Row 3 is (-1, -2, 0) with q_3 = -1: w_3 < 0 for every z >= 0, so no solution exists.
    let m = mat(&[&[1.0, -1.0, 3.0], &[2.0, -1.0, 3.0], &[-1.0, -2.0, 0.0]]);
    let q = [-1.0; 3];
    assert_eq!(infeasible_row(m.as_ref(), &q), Some(2));
    let s = solve(m.as_ref(), &q);
    assert_eq!(s.status, LcpStatus::RayTermination);
    assert!(
        s.pivots < 20,
        "ray termination, not cycling: {} pivots",
        s.pivots
    );
}

// ---------------------------------------------------------------------------------------------
// 4. The Siconos LCP collection
// ---------------------------------------------------------------------------------------------

/// Outcome of default Lemke (covering vector of ones) on each file: (file, status, pivots).
///
/// * lcp_CPS_3 is a bimatrix game `M = [[0, A], [B^T, 0]]` with A, B > 0 and q = -1. It has
///   solutions (Nash equilibria; enumeration finds them) but Lemke ends on a ray at its first
///   step for every covering vector d > 0: z0 enters, some w_r leaves, and the entering z_r has
///   column -M_r, which is nonzero only in the other player's rows, where it increases w, and
///   zero in row r, where z0 sits; so nothing blocks. This is why Siconos marks it as an
///   expected failure. Lemke-Howson, not Lemke, is the method for it.
/// * lcp_Pang_isolated_sol_perturbed has no solution: row 1 of M is (0, -1, -1) and
///   q_1 = -1e-4, so w_1 < 0 for all z >= 0 (`infeasible_row`), also confirmed by enumeration.
/// * lcp_exp_murty2 is Murty's exponential example: 2^6 = 64 pivots.
/// * lcp_tobenna (n = 40, highly degenerate) needs the cancellation snapping of the tableau:
///   without it the lexicographic test compares rounding noise and cycles.
const SICONOS_EXPECTED: &[(&str, LcpStatus, usize)] = &[
    ("lcp_CPS_1.dat", LcpStatus::Solved, 2),
    ("lcp_CPS_2.dat", LcpStatus::Solved, 5),
    ("lcp_CPS_3.dat", LcpStatus::RayTermination, 1),
    ("lcp_CPS_4.dat", LcpStatus::Solved, 5),
    ("lcp_CPS_4bis.dat", LcpStatus::Solved, 5),
    ("lcp_CPS_5.dat", LcpStatus::Solved, 2),
    ("lcp_Pang_isolated_sol.dat", LcpStatus::Solved, 3),
    (
        "lcp_Pang_isolated_sol_perturbed.dat",
        LcpStatus::RayTermination,
        4,
    ),
    ("lcp_deudeu.dat", LcpStatus::Solved, 3),
    ("lcp_deudeu_block.dat", LcpStatus::Solved, 3),
    ("lcp_enum_fails.dat", LcpStatus::Solved, 8),
    ("lcp_exp_murty.dat", LcpStatus::Solved, 2),
    ("lcp_exp_murty2.dat", LcpStatus::Solved, 64),
    ("lcp_inf_sol_perturbed.dat", LcpStatus::Solved, 5),
    ("lcp_mmc.dat", LcpStatus::Solved, 23),
    ("lcp_ortiz.dat", LcpStatus::Solved, 3),
    ("lcp_ortiz_block.dat", LcpStatus::Solved, 3),
    ("lcp_tobenna.dat", LcpStatus::Solved, 127),
    ("lcp_trivial.dat", LcpStatus::Solved, 10),
    ("lcp_trivial_block.dat", LcpStatus::Solved, 10),
];

fn siconos_file(name: &str) -> PathBuf {
    Path::new(SICONOS_LCP).join(name)
}

#[test]
fn siconos_collection() {
    let mut on_disk: Vec<String> = std::fs::read_dir(SICONOS_LCP)
        .expect("Siconos LCP data directory")
        .map(|e| {
            e.expect("directory entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|f| f.ends_with(".dat"))
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = SICONOS_EXPECTED.iter().map(|e| e.0.to_string()).collect();
    listed.sort();
    assert_eq!(
        on_disk, listed,
        "every Siconos LCP file has an expected outcome"
    );

    for &(name, status, pivots) in SICONOS_EXPECTED {
        let (m, q) = read_lcp(&siconos_file(name)).unwrap_or_else(|e| panic!("{e}"));
        let s = solve(m.as_ref(), &q);
        eprintln!(
            "{name:38} n = {:2}  {:?}  pivots = {:3}  residual = {:.1e}",
            q.len(),
            s.status,
            s.pivots,
            s.residual
        );
        assert_eq!((s.status, s.pivots), (status, pivots), "{name}");
        if status == LcpStatus::Solved {
            assert!(s.residual < 1e-10, "{name}: residual {:.3e}", s.residual);
        }
        if q.len() <= 12 {
            let solutions = enumerate_solutions(m.as_ref(), &q);
            if solutions.is_empty() {
                assert_ne!(s.status, LcpStatus::Solved, "{name} has no solution");
            }
            // Only these two are unsolved by Lemke: one has no solution, one is the game.
            match name {
                "lcp_Pang_isolated_sol_perturbed.dat" => {
                    assert!(solutions.is_empty());
                    assert_eq!(infeasible_row(m.as_ref(), &q), Some(0));
                }
                "lcp_CPS_3.dat" => assert!(!solutions.is_empty()),
                _ => assert!(
                    !solutions.is_empty(),
                    "{name}: enumeration finds a solution"
                ),
            }
        }
    }
}

/// No covering vector rescues the bimatrix game lcp_CPS_3 (see `SICONOS_EXPECTED`).
#[test]
fn siconos_cps3_defeats_every_covering_vector() {
    let (m, q) = read_lcp(&siconos_file("lcp_CPS_3.dat")).expect("lcp_CPS_3.dat");
    let coverings = [
        CoveringVector::RowScaled,
        CoveringVector::Custom(vec![1.0, 2.0, 3.0, 4.0]),
        CoveringVector::Custom(vec![4.0, 3.0, 2.0, 1.0]),
        CoveringVector::Custom(vec![1.0, 1.0, 1.0, 1e-3]),
    ];
    for covering in coverings {
        let s = Lemke {
            covering: covering.clone(),
            ..Lemke::default()
        }
        .solve(m.as_ref(), &q);
        assert_eq!(
            (s.status, s.pivots),
            (LcpStatus::RayTermination, 1),
            "{covering:?}"
        );
    }
    // Solutions exist. By hand, with A = [[10, 20], [30, 15]] in both off-diagonal blocks: the
    // mixed equilibrium z = (1/90, 2/45, 1/90, 2/45) (w = 0) and the pure one
    // z = (0, 1/15, 0, 1/15) (w = (1/3, 0, 1/3, 0)). Enumeration finds both.
    let sols = enumerate_solutions(m.as_ref(), &q);
    for expected in [
        [1.0 / 90.0, 2.0 / 45.0, 1.0 / 90.0, 2.0 / 45.0],
        [0.0, 1.0 / 15.0, 0.0, 1.0 / 15.0],
    ] {
        assert!(
            sols.iter().any(|(z, _)| inf_dist(z, &expected) <= 1e-14),
            "{expected:?} not among {sols:?}"
        );
    }
}

/// Murty's example: exponential for the ones covering vector, 2 pivots with `RowScaled`.
#[test]
fn siconos_murty_pivot_counts() {
    let (m, q) = read_lcp(&siconos_file("lcp_exp_murty2.dat")).expect("lcp_exp_murty2.dat");
    // Column-major: upper triangular, 1 on the diagonal, 2 above.
    for i in 0..6 {
        for j in 0..6 {
            let expected = match i.cmp(&j) {
                std::cmp::Ordering::Equal => 1.0,
                std::cmp::Ordering::Less => 2.0,
                std::cmp::Ordering::Greater => 0.0,
            };
            assert_eq!(m[(i, j)], expected, "M[{i},{j}]");
        }
    }
    let s = solve(m.as_ref(), &q);
    assert_eq!((s.status, s.pivots), (LcpStatus::Solved, 1 << 6));
    let sols = enumerate_solutions(m.as_ref(), &q);
    assert_eq!(sols.len(), 1, "P-matrix: unique solution");
    assert!(inf_dist(&s.z, &sols[0].0) <= 1e-12);

    let scaled = Lemke {
        covering: CoveringVector::RowScaled,
        ..Lemke::default()
    }
    .solve(m.as_ref(), &q);
    assert_eq!((scaled.status, scaled.pivots), (LcpStatus::Solved, 2));
    assert!(inf_dist(&scaled.z, &sols[0].0) <= 1e-12);

    let capped = Lemke {
        max_pivots: std::num::NonZeroUsize::new(10),
        ..Lemke::default()
    }
    .solve(m.as_ref(), &q);
    assert_eq!((capped.status, capped.pivots), (LcpStatus::MaxPivots, 10));
}

/// The `_block` files (storage type 1) hold the same problems as their dense twins.
#[test]
fn siconos_block_storage_matches_dense() {
    for base in ["lcp_deudeu", "lcp_ortiz", "lcp_trivial"] {
        let (md, qd) = read_lcp(&siconos_file(&format!("{base}.dat"))).expect("dense file");
        let (mb, qb) = read_lcp(&siconos_file(&format!("{base}_block.dat"))).expect("block file");
        assert_eq!(qd, qb, "{base}");
        assert_eq!((md.nrows(), md.ncols()), (mb.nrows(), mb.ncols()));
        for j in 0..md.ncols() {
            for i in 0..md.nrows() {
                assert_eq!(md[(i, j)], mb[(i, j)], "{base} M[{i},{j}]");
            }
        }
    }
    // Dense storage is column-major: lcp_ortiz's first column is the first line (3, -1, 0, 0).
    let (m, _) = read_lcp(&siconos_file("lcp_ortiz.dat")).expect("lcp_ortiz.dat");
    assert_eq!(
        [m[(0, 0)], m[(1, 0)], m[(0, 1)], m[(3, 0)]],
        [3.0, -1.0, 1.0, 0.0]
    );
}

/// Malformed files give errors naming the file and the problem, never panics.
#[test]
fn siconos_reader_errors() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("lcp_reader_errors");
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let cases: &[(&str, &str, &str)] = &[
        (
            "truncated.dat",
            "2\n0\n2\n2\n2 2\n1 0\n0",
            "unexpected end of file",
        ),
        (
            "bad_number.dat",
            "2\n0\n2\n2\n2 2\n1 0\n0 x1\n-1 -1\n",
            "line 7",
        ),
        ("non_finite.dat", "1\n0\n1\n1\n1 1\nnan\n-1\n", "finite"),
        (
            "storage2.dat",
            "2\n2\n2\n2\n2\nCSparse banner\n3-by-3, nzmax: 1 nnz: 1\n",
            "CSparse header",
        ),
        ("not_square.dat", "2\n0\n2\n3\n", "2x3"),
        ("bad_header.dat", "2\n0\n2\n2\n2 3\n", "dense header"),
        ("negative.dat", "-2\n", "non-negative integer"),
        (
            "huge.dat",
            "9999\n0\n9999\n9999\n9999 9999\n1\n",
            "too short",
        ),
        (
            "bad_block.dat",
            "2\n1\n2\n2\n1\n1\n1\n2\n3\n",
            "block column size",
        ),
    ];
    for &(file, content, expected) in cases {
        let path = dir.join(file);
        std::fs::write(&path, content).expect("write test file");
        let err = read_lcp(&path).expect_err(file);
        let msg = err.to_string();
        assert!(
            msg.contains(file) && msg.contains(expected),
            "{file}: {msg}"
        );
    }
    let missing = dir.join("missing.dat");
    assert!(matches!(read_lcp(&missing), Err(SiconosError::Io { .. })));
}

// ---------------------------------------------------------------------------------------------
// 5. Property tests against brute-force enumeration
// ---------------------------------------------------------------------------------------------

/// Random P-matrices (symmetric positive definite `L L^T + diag(delta)`, or strictly
/// row-diagonally-dominant non-symmetric) and random q, n <= 6: the LCP has a unique solution;
/// Lemke must find it and agree with enumeration within 1e-8.
#[test]
fn proptest_p_matrices_match_enumeration() {
    let strategy = (1usize..=6).prop_flat_map(|n| {
        (
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec(0.05..1.0f64, n),
            prop::collection::vec(-2.0..2.0f64, n),
            any::<bool>(),
        )
    });
    let mut runner = TestRunner::new(proptest_config(384, regressions!("lcp_p_matrices.txt")));
    let result = runner.run(&strategy, |(l, delta, q, symmetric)| {
        let n = q.len();
        let m = Mat::from_fn(n, n, |i, j| {
            if symmetric {
                let s: f64 = (0..n).map(|k| l[i * n + k] * l[j * n + k]).sum();
                s + if i == j { delta[i] } else { 0.0 }
            } else if i == j {
                (0..n)
                    .filter(|&k| k != i)
                    .map(|k| l[i * n + k].abs())
                    .sum::<f64>()
                    + delta[i]
            } else {
                l[i * n + j]
            }
        });
        let s = solve(m.as_ref(), &q);
        prop_assert_eq!(s.status, LcpStatus::Solved);
        prop_assert!(s.residual < 1e-10, "residual {:.3e}", s.residual);
        let sols = enumerate_solutions(m.as_ref(), &q);
        prop_assert!(!sols.is_empty());
        let tol = 1e-8 * inf_norm(&sols[0].0).max(1.0);
        for (z, _) in &sols {
            prop_assert!(inf_dist(z, &sols[0].0) <= tol, "P-matrix solutions differ");
        }
        prop_assert!(
            inf_dist(&s.z, &sols[0].0) <= tol,
            "z {:?} vs {:?}",
            s.z,
            sols[0].0
        );
        prop_assert!(inf_dist(&s.w, &sols[0].1) <= 1e-8 * inf_norm(&q).max(1.0));
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// The PQP friction LCP (docs/method.md section 4) with 1..=3 contacts, random SPD W, random r,
/// mu in [0, 0.5]; a quarter of the entries of r and of the mu values are exactly 0, which makes
/// ratio ties (degenerate pivots) common. It is degenerate (columns 1 and 2 of each contact are opposite), so lambda is
/// not unique, but p = W^-1 (r - G^T lambda) and G^T lambda = (lambda1 - lambda2, lambda3) are
/// (checked over all enumerated solutions). Lemke must solve every draw that enumeration
/// solves and agree on p and G^T lambda within 1e-8. Draws without an enumerated solution
/// would be rejected and counted (at most 2% allowed); draws with non-unique p likewise.
#[test]
fn proptest_friction_lcp_matches_enumeration() {
    let strategy = (1usize..=3).prop_flat_map(|nc| {
        (
            prop::collection::vec(-1.0..1.0f64, 4 * nc * nc),
            prop::collection::vec(prop_oneof![1 => Just(0.0), 3 => -1.0..1.0f64], 2 * nc),
            prop_oneof![1 => Just(0.0), 3 => 0.0..0.5f64],
        )
    });
    let cases = 384;
    let no_solution = Cell::new(0u32);
    let not_unique = Cell::new(0u32);
    let mut config = proptest_config(cases, regressions!("lcp_friction.txt"));
    config.max_global_rejects = cases / 50;
    let mut runner = TestRunner::new(config);
    let result = runner.run(&strategy, |(l, r, mu)| {
        let k = r.len();
        let w = Mat::from_fn(k, k, |i, j| {
            let s: f64 = (0..k).map(|c| l[i * k + c] * l[j * k + c]).sum();
            s + if i == j { 0.2 } else { 0.0 }
        });
        let (m, q, w_inv, g) = friction_lcp(w.as_ref(), &r, mu);
        let sols = enumerate_solutions(m.as_ref(), &q);
        if sols.is_empty() {
            no_solution.set(no_solution.get() + 1);
            return Err(TestCaseError::reject("no complementary basic solution"));
        }
        let (p0, gl0) = recover(w_inv.as_ref(), g.as_ref(), &r, &sols[0].0);
        let tol = 1e-8 * inf_norm(&p0).max(1.0);
        if sols.iter().any(|(z, _)| {
            let (p, _) = recover(w_inv.as_ref(), g.as_ref(), &r, z);
            inf_dist(&p, &p0) > tol
        }) {
            not_unique.set(not_unique.get() + 1);
            return Err(TestCaseError::reject("contact force not unique"));
        }
        let s = solve(m.as_ref(), &q);
        prop_assert_eq!(s.status, LcpStatus::Solved, "pivots {}", s.pivots);
        prop_assert!(s.residual < 1e-9, "residual {:.3e}", s.residual);
        let (p, gl) = recover(w_inv.as_ref(), g.as_ref(), &r, &s.z);
        prop_assert!(inf_dist(&p, &p0) <= tol, "p {:?} vs {:?}", p, p0);
        prop_assert!(
            inf_dist(&gl, &gl0) <= 1e-8 * inf_norm(&gl0).max(1.0),
            "G^T lambda {:?} vs {:?}",
            gl,
            gl0
        );
        Ok(())
    });
    eprintln!(
        "friction proptest: {cases} cases, {} without solution, {} with non-unique p",
        no_solution.get(),
        not_unique.get()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// Regression found by `proptest_friction_lcp_matches_enumeration` (seed in
/// tests/core/proptest-regressions/lcp_friction.txt): contact 1 has r = 0, so its rows of q are
/// 0 and the path is degenerate. Lemke with d = ones reaches z0 = 0 while z0 is still basic and
/// then meets a secondary ray; the point there (z0 dropped) is a solution and must be reported
/// as Solved, not RayTermination.
#[test]
fn friction_ray_at_zero_artificial_is_a_solution() {
    #[rustfmt::skip]
    let l = [
        0.7111354030122887, 0.05834597492776842, 0.0, -0.1309966433941645, 0.0, 0.0,
        -0.5657604560719313, 0.0, 0.0, 0.8618026852712972, 0.15695874253231928, -0.6435427220363035,
        0.0, -0.2113034033013371, 0.28161780605550524, 0.0, -0.22710094445488702, -0.0843379810764462,
        0.9730137878909872, -0.03571861188408236, -0.2928000242696646, 0.7483218194666093, 0.0, 0.7182725664613976,
        -0.26564972786293123, -0.6816162094686253, 0.019082566335298326, -0.602757934540955, 0.05022806465093418, 0.8145228344643376,
        0.8132797481298162, -0.8308415650823276, 0.7256566884863371, -0.39437373224852845, -0.19604682181724048, 0.0,
    ];
    let r = [
        0.0,
        0.0,
        0.3696861856235253,
        0.0020057396938887857,
        0.1730807608255771,
        0.4397682870684578,
    ];
    let mu = 0.012680598704415773;
    let w = Mat::from_fn(6, 6, |i, j| {
        (0..6).map(|c| l[i * 6 + c] * l[j * 6 + c]).sum::<f64>() + if i == j { 0.2 } else { 0.0 }
    });
    let (m, q, w_inv, g) = friction_lcp(w.as_ref(), &r, mu);
    let s = solve(m.as_ref(), &q);
    assert_eq!((s.status, s.pivots), (LcpStatus::Solved, 9));
    assert!(s.residual < 1e-15, "residual {:.3e}", s.residual);
    // Contact 1 has r = 0 and contacts 2, 3 are open: p = 0, slips and openings equal r.
    let (p, gl) = recover(w_inv.as_ref(), g.as_ref(), &r, &s.z);
    assert!(inf_norm(&p) <= 1e-14, "p = {p:?}");
    assert!(inf_dist(&gl, &r) <= 1e-14, "G^T lambda = {gl:?}");
    let sols = enumerate_solutions(m.as_ref(), &q);
    assert!(!sols.is_empty());
    for (z, _) in &sols {
        let (pe, _) = recover(w_inv.as_ref(), g.as_ref(), &r, z);
        assert!(inf_dist(&pe, &p) <= 1e-12);
    }
}

/// Covering vector `d = (1 + mu, 1 + mu, 1)` per contact for the PQP friction LCP.
fn friction_covering(nc: usize, mu: f64) -> CoveringVector {
    CoveringVector::Custom(
        (0..3 * nc)
            .map(|i| if i % 3 == 2 { 1.0 } else { 1.0 + mu })
            .collect(),
    )
}

/// Large friction coefficients, mu in [1, 3]. Per contact, rows satisfy
/// `M_1 + M_2 = 2 mu M_3` and `q_1 + q_2 = 2 mu q_3` (A_1 + A_2 = 2 mu A_3), so along Lemke's path
/// `w_1 + w_2 - 2 mu w_3 = (d_1 + d_2 - 2 mu d_3) z0`. With d = ones and mu > 1 the factor is
/// negative: while lambda_1 is basic (w_1 = 0), w_2 can reach 0 with w_3 > 0, then lambda_2
/// enters, and its column is minus lambda_1's, so `B^-1 c = -e` has no positive entry: a
/// secondary ray although solutions exist. With `d = (1 + mu, 1 + mu, 1)` the factor is
/// 2 > 0 and this cannot happen. Asserted: the structured covering solves every draw and its p
/// is the p of one of the enumerated solutions (p need not be unique for mu > 1); the ones
/// covering fails on some draws that do have solutions.
#[test]
fn proptest_friction_large_mu_structured_covering() {
    let strategy = (1usize..=3).prop_flat_map(|nc| {
        (
            prop::collection::vec(-1.0..1.0f64, 4 * nc * nc),
            prop::collection::vec(-1.0..1.0f64, 2 * nc),
            1.0..3.0f64,
        )
    });
    let cases = 256;
    let ones_failed = Cell::new(0u32);
    let mut runner = TestRunner::new(proptest_config(
        cases,
        regressions!("lcp_friction_large_mu.txt"),
    ));
    let result = runner.run(&strategy, |(l, r, mu)| {
        let k = r.len();
        let w = Mat::from_fn(k, k, |i, j| {
            let s: f64 = (0..k).map(|c| l[i * k + c] * l[j * k + c]).sum();
            s + if i == j { 0.2 } else { 0.0 }
        });
        let (m, q, w_inv, g) = friction_lcp(w.as_ref(), &r, mu);
        let sols = enumerate_solutions(m.as_ref(), &q);
        prop_assert!(!sols.is_empty(), "enumeration finds a solution");
        let s = Lemke {
            covering: friction_covering(k / 2, mu),
            ..Lemke::default()
        }
        .solve(m.as_ref(), &q);
        prop_assert_eq!(s.status, LcpStatus::Solved, "pivots {}", s.pivots);
        prop_assert!(s.residual < 1e-9, "residual {:.3e}", s.residual);
        let (p, _) = recover(w_inv.as_ref(), g.as_ref(), &r, &s.z);
        let matches_one = sols.iter().any(|(z, _)| {
            let (pe, _) = recover(w_inv.as_ref(), g.as_ref(), &r, z);
            inf_dist(&p, &pe) <= 1e-8 * inf_norm(&pe).max(1.0)
        });
        prop_assert!(matches_one, "Lemke's p {:?} is not an enumerated p", p);
        if solve(m.as_ref(), &q).status != LcpStatus::Solved {
            ones_failed.set(ones_failed.get() + 1);
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    eprintln!(
        "large-mu friction proptest: {cases} cases, ones covering failed on {}",
        ones_failed.get()
    );
    assert!(
        ones_failed.get() > 0,
        "the ones covering is expected to fail for some mu > 1"
    );
}

/// A larger problem (n = 200, diagonally dominant) is solved quickly and accurately.
#[test]
fn lemke_medium_size() {
    let n = 200;
    let mut state = 12345u64;
    let mut rand = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let off: Vec<f64> = (0..n * n).map(|_| rand()).collect();
    let m = Mat::from_fn(n, n, |i, j| {
        if i == j {
            (0..n).map(|k| off[i * n + k].abs()).sum::<f64>() + 1.0
        } else {
            off[i * n + j]
        }
    });
    let q: Vec<f64> = (0..n).map(|_| 10.0 * rand()).collect();
    let s = solve(m.as_ref(), &q);
    assert_eq!(s.status, LcpStatus::Solved);
    assert!(s.residual < 1e-12, "residual {:.3e}", s.residual);
    assert!(s.pivots <= 2 * n + 1, "{} pivots", s.pivots);
}

// ---------------------------------------------------------------------------------------------
// Lemke input handling
// ---------------------------------------------------------------------------------------------

#[test]
fn lemke_input_handling() {
    let m = mat(&[&[2.0, 1.0], &[1.0, 2.0]]);
    // q >= 0: z = 0, no pivots.
    let s = solve(m.as_ref(), &[0.0, 3.0]);
    assert_eq!(
        (s.status, s.pivots, s.z.clone(), s.w.clone()),
        (LcpStatus::Solved, 0, vec![0.0; 2], vec![0.0, 3.0])
    );
    // Invalid covering vectors and non-finite data are rejected without pivoting.
    for covering in [
        CoveringVector::Custom(vec![1.0, 0.0]),
        CoveringVector::Custom(vec![1.0, -1.0]),
        CoveringVector::Custom(vec![1.0]),
        CoveringVector::Custom(vec![1.0, f64::NAN]),
    ] {
        let s = Lemke {
            covering,
            ..Lemke::default()
        }
        .solve(m.as_ref(), &[-1.0, -1.0]);
        assert_eq!((s.status, s.pivots), (LcpStatus::NumericalFailure, 0));
    }
    let s = solve(m.as_ref(), &[-1.0, f64::NAN]);
    assert_eq!((s.status, s.pivots), (LcpStatus::NumericalFailure, 0));
    let s = solve(
        mat(&[&[2.0, f64::INFINITY], &[1.0, 2.0]]).as_ref(),
        &[-1.0, -1.0],
    );
    assert_eq!(s.status, LcpStatus::NumericalFailure);
    // A valid custom covering vector finds the unique solution of lcp_deudeu, z = (4/3, 7/3).
    let s = Lemke {
        covering: CoveringVector::Custom(vec![3.0, 0.5]),
        ..Lemke::default()
    }
    .solve(m.as_ref(), &[-5.0, -6.0]);
    assert_eq!(s.status, LcpStatus::Solved);
    assert!(
        inf_dist(&s.z, &[4.0 / 3.0, 7.0 / 3.0]) <= 1e-14,
        "{:?}",
        s.z
    );
    // Empty problem.
    let s = solve(Mat::<f64>::zeros(0, 0).as_ref(), &[]);
    assert_eq!(
        (s.status, s.pivots, s.residual),
        (LcpStatus::Solved, 0, 0.0)
    );
}

// ---------------------------------------------------------------------------------------------
// 6. Residual function
// ---------------------------------------------------------------------------------------------

#[test]
fn residual_function() {
    let m = mat(&[&[2.0, 1.0], &[1.0, 2.0]]);
    let q = [-5.0, -6.0];
    // Exact solution of lcp_deudeu: z = (4/3, 7/3), w = 0. |q| = 6 and |M|_inf |z| = 3 * 7/3 = 7.
    let z = [4.0 / 3.0, 7.0 / 3.0];
    assert!(complementarity_residual(m.as_ref(), &q, &z, &[0.0, 0.0]) <= 1e-15);
    // Equation error only: q = (1, 1) has solution z = 0, w = q; w = (1.5, 1) is off by 0.5 and
    // the scale is max(1, |q|, 0) = 1.
    let r = complementarity_residual(m.as_ref(), &[1.0, 1.0], &[0.0, 0.0], &[1.5, 1.0]);
    assert!((r - 0.5).abs() <= 1e-15, "{r}");
    // z = 0, w = q: infeasible w, scale |q| = 6 -> 6/6.
    let r = complementarity_residual(m.as_ref(), &q, &[0.0, 0.0], &q);
    assert!((r - 1.0).abs() <= 1e-15, "{r}");
    // Negative z with a consistent w: z = (-1, 0), w = Mz + q = (-7, -7) -> 7 / max(6, 3*1).
    let r = complementarity_residual(m.as_ref(), &q, &[-1.0, 0.0], &[-7.0, -7.0]);
    assert!((r - 7.0 / 6.0).abs() <= 1e-15, "{r}");
    // Complementarity violation only: M = I, q = 0, z = w = (0.5, 0): 0.25 / max(1, 0, 0.5).
    let id = mat(&[&[1.0, 0.0], &[0.0, 1.0]]);
    let r = complementarity_residual(id.as_ref(), &[0.0, 0.0], &[0.5, 0.0], &[0.5, 0.0]);
    assert!((r - 0.25).abs() <= 1e-15, "{r}");
    // Scale floor of 1 for tiny data: M = 1e-6 I, q = (-1e-6, 0), z = 0, w = q -> 1e-6.
    let small = mat(&[&[1e-6, 0.0], &[0.0, 1e-6]]);
    let r = complementarity_residual(small.as_ref(), &[-1e-6, 0.0], &[0.0, 0.0], &[-1e-6, 0.0]);
    assert!((r - 1e-6).abs() <= 1e-20, "{r}");
    // Non-finite input.
    assert_eq!(
        complementarity_residual(m.as_ref(), &q, &[f64::NAN, 0.0], &[0.0, 0.0]),
        f64::INFINITY
    );
    let bad = mat(&[&[f64::NAN, 0.0], &[0.0, 1.0]]);
    assert_eq!(
        complementarity_residual(bad.as_ref(), &q, &z, &[0.0, 0.0]),
        f64::INFINITY
    );
}
