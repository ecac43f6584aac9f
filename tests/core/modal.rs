//! Lowest modes of K phi = omega^2 M phi: shift-invert Lanczos against closed forms
//! (lumped bar chains), static condensation of massless dofs, and the dense solver.

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;
use pqcontact::linalg::shift_invert::{
    lowest_modes, lowest_modes_dense, ModalError, ModalSettings, Modes,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::f64::consts::PI;
use std::time::Instant;

type Sparse = SparseColMat<usize, f64>;

fn sparse(n: usize, t: &[(usize, usize, f64)]) -> Sparse {
    let t: Vec<_> = t.iter().map(|&(i, j, v)| Triplet::new(i, j, v)).collect();
    SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
}

/// Adds the spring `k` between dofs `a` and `b` (`None`: the ground).
fn spring(t: &mut Vec<(usize, usize, f64)>, a: Option<usize>, b: Option<usize>, k: f64) {
    for (i, j, s) in [(a, a, 1.0), (b, b, 1.0), (a, b, -1.0), (b, a, -1.0)] {
        if let (Some(i), Some(j)) = (i, j) {
            t.push((i, j, s * k));
        }
    }
}

/// A bar of `elements` two-node elements (stiffness k = EA/h, lumped mass m = rho A h
/// split half to each node); `fixed`: node 0 is clamped and dof i is node i + 1.
fn chain(elements: usize, fixed: bool, k: f64, m: f64) -> (Sparse, Sparse) {
    let dof = |node: usize| match fixed {
        true => node.checked_sub(1),
        false => Some(node),
    };
    let n = if fixed { elements } else { elements + 1 };
    let (mut kt, mut mt) = (Vec::new(), Vec::new());
    for e in 0..elements {
        spring(&mut kt, dof(e), dof(e + 1), k);
        for d in [dof(e), dof(e + 1)].into_iter().flatten() {
            mt.push((d, d, 0.5 * m));
        }
    }
    (sparse(n, &kt), sparse(n, &mt))
}

/// Steel bar, 2 m long, 1 cm^2: (k, m) per element for `elements` elements.
fn steel(elements: usize) -> (f64, f64) {
    let (e, a, l, rho) = (210e9, 1e-4, 2.0, 7850.0);
    let h = l / elements as f64;
    (e * a / h, rho * a * h)
}

/// Fixed-free lumped chain with half end mass: u_i = sin(i kappa) satisfies the
/// interior rows for omega = 2 sqrt(k/m) sin(kappa/2), and the free end
/// (m/2) omega^2 u_n = k (u_n - u_(n-1)) gives cos(n kappa) = 0, so
/// omega_j = 2 sqrt(k/m) sin((2j - 1) pi / (4n)), j = 1..n. (The often quoted
/// sin((2j - 1) pi / (2(2n + 1))) is the chain whose end mass is a full m.)
fn fixed_free_omega(j: usize, n: usize, k: f64, m: f64) -> f64 {
    2.0 * (k / m).sqrt() * ((2 * j - 1) as f64 * PI / (4.0 * n as f64)).sin()
}

/// Free-free lumped chain (half masses at both ends): u_i = cos(i kappa),
/// sin(n kappa) = 0, omega_j = 2 sqrt(k/m) sin(j pi / (2n)), j = 0..n.
fn free_free_omega(j: usize, n: usize, k: f64, m: f64) -> f64 {
    2.0 * (k / m).sqrt() * (j as f64 * PI / (2.0 * n as f64)).sin()
}

fn sparse_only(count: usize) -> ModalSettings {
    ModalSettings {
        count,
        dense_threshold: 0,
        ..ModalSettings::default()
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// max |Phi^T M Phi - I|.
fn orthonormality_error(modes: &Modes, m: &Sparse) -> f64 {
    let phi = &modes.shapes;
    let g = phi.transpose() * (m * phi);
    let mut worst = 0.0f64;
    for i in 0..g.nrows() {
        for j in 0..g.ncols() {
            let target = if i == j { 1.0 } else { 0.0 };
            worst = worst.max((g[(i, j)] - target).abs());
        }
    }
    worst
}

#[test]
fn fixed_free_chain_matches_the_closed_form() {
    let n = 1000;
    let (ke, me) = steel(n);
    let (k, m) = chain(n, true, ke, me);
    let modes = lowest_modes(k.as_ref(), m.as_ref(), &ModalSettings::default()).unwrap();
    assert!(modes.iterations > 0, "n = 1000 goes to Lanczos");
    assert_eq!(modes.omega_squared.len(), 10);
    let hz = modes.frequencies_hz();
    for j in 1..=6 {
        let exact = fixed_free_omega(j, n, ke, me);
        let err = rel(modes.omega_squared[j - 1].sqrt(), exact);
        assert!(err < 1e-9, "mode {j}: relative error {err:.2e}");
        assert!(rel(hz[j - 1], exact / (2.0 * PI)) < 1e-9);
        // shape: sin(i kappa) at dof i - 1, M-normalised, positive largest entry
        let kappa = (2 * j - 1) as f64 * PI / (2.0 * n as f64);
        let shape: Vec<f64> = (1..=n).map(|i| (i as f64 * kappa).sin()).collect();
        let norm = (0..n)
            .map(|i| shape[i] * shape[i] * if i + 1 == n { 0.5 * me } else { me })
            .sum::<f64>()
            .sqrt();
        // sign convention: the first entry of at least half the largest magnitude is positive
        let big = shape.iter().fold(0.0f64, |b, v| b.max(v.abs()));
        let first = shape.iter().find(|v| v.abs() >= 0.5 * big).unwrap();
        let s = first.signum() / norm;
        let phi = modes.shapes.col(j - 1);
        let worst = (0..n)
            .map(|i| (phi[i] - s * shape[i]).abs())
            .fold(0.0, f64::max);
        let peak = phi.iter().fold(0.0f64, |b, v| b.max(v.abs()));
        assert!(
            worst < 1e-7 * peak,
            "mode {j}: shape error {:.2e}",
            worst / peak
        );
    }
    assert!(orthonormality_error(&modes, &m) < 1e-10);
    // the explicit residual is bounded by rounding of K phi: eps ||K|| / omega_1^2 ~ 3e-10
    assert!(
        modes.residuals.iter().all(|&r| r < 1e-8),
        "{:?}",
        modes.residuals
    );
}

#[test]
fn closed_forms_agree_with_the_dense_solver() {
    // every mode of a short chain, so the closed forms themselves are checked
    let n = 150;
    let (k, m) = chain(n, true, 3.0, 2.0);
    let all = ModalSettings {
        count: n,
        ..ModalSettings::default()
    };
    let dense = lowest_modes_dense(k.as_ref(), m.as_ref(), &all).unwrap();
    for j in 1..=n {
        let err = rel(
            dense.omega_squared[j - 1].sqrt(),
            fixed_free_omega(j, n, 3.0, 2.0),
        );
        assert!(err < 1e-10, "fixed-free mode {j}: {err:.2e}");
    }
    let (k, m) = chain(n, false, 3.0, 2.0);
    let all = ModalSettings {
        count: n + 1,
        ..ModalSettings::default()
    };
    let dense = lowest_modes_dense(k.as_ref(), m.as_ref(), &all).unwrap();
    assert!(dense.omega_squared[0].abs() < 1e-12 * 3.0 / 2.0);
    for j in 1..=n {
        let err = rel(
            dense.omega_squared[j].sqrt(),
            free_free_omega(j, n, 3.0, 2.0),
        );
        assert!(err < 1e-10, "free-free mode {j}: {err:.2e}");
    }
}

#[test]
fn free_free_chain_has_one_rigid_body_mode() {
    let n = 1000;
    let (ke, me) = steel(n);
    let (k, m) = chain(n, false, ke, me);
    let modes = lowest_modes(k.as_ref(), m.as_ref(), &sparse_only(6)).unwrap();
    assert!(modes.shift < 0.0);
    let scale = 4.0 * ke / me; // ||K||_1 / ||M||_1 within a factor 2
    assert!(
        modes.omega_squared[0].abs() < 1e-8 * scale,
        "rigid omega^2 = {:e}",
        modes.omega_squared[0]
    );
    // rigid shape: uniform, 1 / sqrt(total mass)
    let uniform = 1.0 / (n as f64 * me).sqrt();
    let worst = modes
        .shapes
        .col(0)
        .iter()
        .map(|v| (v - uniform).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-8 * uniform,
        "rigid shape error {:.2e}",
        worst / uniform
    );
    for j in 1..6 {
        let err = rel(modes.omega_squared[j].sqrt(), free_free_omega(j, n, ke, me));
        assert!(err < 1e-9, "mode {j}: {err:.2e}");
    }
    assert!(orthonormality_error(&modes, &m) < 1e-10);
}

/// Fixed spring chain of 2 `cells` dofs, springs k_i; odd dofs (even index) are
/// massless, the others carry masses m_i.
fn half_massless_chain(cells: usize) -> (Sparse, Sparse, Vec<usize>, Vec<usize>) {
    let n = 2 * cells;
    let (mut kt, mut mt) = (Vec::new(), Vec::new());
    for i in 0..n {
        let k = 1.0 + 0.5 * ((i as f64) * 0.7).sin();
        spring(&mut kt, i.checked_sub(1), Some(i), k);
        if i % 2 == 1 {
            mt.push((i, i, 1.0 + 0.3 * ((i as f64) * 1.3).cos()));
        }
    }
    let massive = (0..n).filter(|i| i % 2 == 1).collect();
    let massless = (0..n).filter(|i| i % 2 == 0).collect();
    (sparse(n, &kt), sparse(n, &mt), massive, massless)
}

/// Dense `a[rows, cols]`.
fn block(a: &Mat<f64>, rows: &[usize], cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), cols.len(), |i, j| a[(rows[i], cols[j])])
}

fn to_sparse(a: &Mat<f64>) -> Sparse {
    let mut t = Vec::new();
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if a[(i, j)] != 0.0 {
                t.push((i, j, a[(i, j)]));
            }
        }
    }
    sparse(a.nrows(), &t)
}

#[test]
fn massless_dofs_match_static_condensation() {
    let cells = 300;
    let (k, m, c, o) = half_massless_chain(cells);
    let (kd, md) = (k.to_dense(), m.to_dense());
    // K* = K_cc - K_co K_oo^-1 K_oc on the massive dofs
    let koo = block(&kd, &o, &o);
    let koc = block(&kd, &o, &c);
    let x = koo.llt(faer::Side::Lower).unwrap().solve(&koc);
    let kc = block(&kd, &c, &c) - block(&kd, &c, &o) * &x;
    let kc = Mat::from_fn(cells, cells, |i, j| 0.5 * (kc[(i, j)] + kc[(j, i)]));
    let mc = block(&md, &c, &c);
    let count = 8;
    let settings = ModalSettings {
        count,
        ..ModalSettings::default()
    };
    let condensed =
        lowest_modes_dense(to_sparse(&kc).as_ref(), to_sparse(&mc).as_ref(), &settings).unwrap();
    let modes = lowest_modes(k.as_ref(), m.as_ref(), &sparse_only(count)).unwrap();
    for j in 0..count {
        let err = rel(modes.omega_squared[j], condensed.omega_squared[j]);
        assert!(err < 1e-9, "mode {j}: {err:.2e}");
        // same shape on the massive dofs; the massless ones follow statically:
        // K_oo phi_o + K_oc phi_c = 0
        let phi = modes.shapes.col(j);
        let worst = (0..cells)
            .map(|i| (phi[c[i]] - condensed.shapes[(i, j)]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-8, "mode {j}: shape error {worst:.2e}");
        let po = Mat::from_fn(o.len(), 1, |i, _| phi[o[i]]);
        let pc = Mat::from_fn(c.len(), 1, |i, _| phi[c[i]]);
        let static_residual = (&koo * &po + &koc * &pc).norm_max();
        assert!(static_residual < 1e-10 * (&koc * &pc).norm_max());
    }
    assert!(orthonormality_error(&modes, &m) < 1e-10);
    // the dense solver on the uncondensed problem, and its count of finite modes
    let (k, m, _, _) = half_massless_chain(40);
    let dense = lowest_modes_dense(k.as_ref(), m.as_ref(), &sparse_only(40)).unwrap();
    let lanczos = lowest_modes(k.as_ref(), m.as_ref(), &sparse_only(6)).unwrap();
    for j in 0..6 {
        assert!(rel(lanczos.omega_squared[j], dense.omega_squared[j]) < 1e-9);
    }
    for solve in [lowest_modes_dense, lowest_modes] {
        let err = solve(k.as_ref(), m.as_ref(), &sparse_only(41)).unwrap_err();
        assert!(
            matches!(
                err,
                ModalError::TooFewDofs {
                    dofs: 40,
                    requested: 41
                }
            ),
            "{err:?}"
        );
    }
}

/// `times` unconnected copies of `a` (block diagonal).
fn copies(a: &Sparse, times: usize) -> Sparse {
    let n = a.nrows();
    let mut t = Vec::new();
    for c in 0..times {
        for j in 0..n {
            for (&i, &v) in a.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
                t.push((i + c * n, j + c * n, v));
            }
        }
    }
    sparse(times * n, &t)
}

#[test]
fn repeated_frequencies_of_twin_chains_are_all_found() {
    // two identical, unconnected fixed-free chains: every frequency is double
    let n = 400;
    let (k1, m1) = chain(n, true, 1.0, 1.0);
    let (k, m) = (copies(&k1, 2), copies(&m1, 2));
    let modes = lowest_modes(k.as_ref(), m.as_ref(), &sparse_only(10)).unwrap();
    for j in 0..10 {
        let exact = fixed_free_omega(j / 2 + 1, n, 1.0, 1.0);
        let err = rel(modes.omega_squared[j].sqrt(), exact);
        assert!(err < 1e-9, "mode {j}: {err:.2e}");
    }
    assert!(orthonormality_error(&modes, &m) < 1e-10);
}

#[test]
fn four_free_bodies_give_four_rigid_body_modes() {
    let n = 100;
    let (k1, m1) = chain(n, false, 2.0, 0.5);
    let (k, m) = (copies(&k1, 4), copies(&m1, 4));
    let modes = lowest_modes(k.as_ref(), m.as_ref(), &sparse_only(12)).unwrap();
    let scale = 4.0 * 2.0 / 0.5;
    for j in 0..4 {
        assert!(
            modes.omega_squared[j].abs() < 1e-8 * scale,
            "{:e}",
            modes.omega_squared[j]
        );
        // K phi = 0: constant on each body
        let phi = modes.shapes.col(j);
        let peak = phi.iter().fold(0.0f64, |b, v| b.max(v.abs()));
        for body in 0..4 {
            let first = phi[body * (n + 1)];
            let spread = (0..=n)
                .map(|i| (phi[body * (n + 1) + i] - first).abs())
                .fold(0.0, f64::max);
            assert!(spread < 1e-8 * peak, "mode {j}, body {body}: {spread:e}");
        }
    }
    for j in 4..12 {
        let exact = free_free_omega(j / 4, n, 2.0, 0.5);
        let err = rel(modes.omega_squared[j].sqrt(), exact);
        assert!(err < 1e-9, "mode {j}: {err:.2e}");
    }
    assert!(orthonormality_error(&modes, &m) < 1e-10);
}

#[test]
fn large_chain_is_fast() {
    let n = 20_000;
    let (ke, me) = steel(n);
    let (k, m) = chain(n, true, ke, me);
    let start = Instant::now();
    let modes = lowest_modes(k.as_ref(), m.as_ref(), &ModalSettings::default()).unwrap();
    let elapsed = start.elapsed();
    eprintln!(
        "modal: n = {n}, 10 modes in {elapsed:.2?}, {} solves",
        modes.iterations
    );
    assert!(elapsed.as_secs_f64() < 5.0, "took {elapsed:?}");
    for j in 1..=10 {
        let err = rel(
            modes.omega_squared[j - 1].sqrt(),
            fixed_free_omega(j, n, ke, me),
        );
        assert!(err < 1e-9, "mode {j}: {err:.2e}");
    }
}

#[test]
fn a_given_shift_is_used() {
    let n = 500;
    let (k, m) = chain(n, true, 1.0, 1.0);
    let lowest = fixed_free_omega(1, n, 1.0, 1.0).powi(2);
    for shift in [-1e-3 * lowest, 0.5 * lowest] {
        let settings = ModalSettings {
            shift: Some(shift),
            ..sparse_only(4)
        };
        let modes = lowest_modes(k.as_ref(), m.as_ref(), &settings).unwrap();
        assert_eq!(modes.shift, shift);
        for j in 1..=4 {
            let err = rel(
                modes.omega_squared[j - 1].sqrt(),
                fixed_free_omega(j, n, 1.0, 1.0),
            );
            assert!(err < 1e-9, "shift {shift:e}, mode {j}: {err:.2e}");
        }
    }
}

#[test]
fn small_problems_use_the_dense_solver() {
    let (k, m) = chain(60, false, 2.0, 1.0);
    let dense = lowest_modes(k.as_ref(), m.as_ref(), &ModalSettings::default()).unwrap();
    assert_eq!(dense.iterations, 0);
    let lanczos = lowest_modes(k.as_ref(), m.as_ref(), &sparse_only(10)).unwrap();
    assert!(lanczos.iterations > 0);
    assert!(dense.omega_squared[0].abs() < 1e-12 && lanczos.omega_squared[0].abs() < 1e-12);
    for j in 1..10 {
        assert!(rel(lanczos.omega_squared[j], dense.omega_squared[j]) < 1e-10);
        let dot: f64 = (0..61)
            .map(|i| {
                lanczos.shapes[(i, j)] * dense.shapes[(i, j)] * m.get(i, i).copied().unwrap_or(0.0)
            })
            .sum();
        assert!((dot - 1.0).abs() < 1e-9, "mode {j}: shapes differ, {dot}");
    }
}

#[test]
fn errors_are_reported_not_panics() {
    let (k, m) = chain(300, true, 1.0, 1.0);
    let err = lowest_modes(k.as_ref(), m.as_ref(), &sparse_only(301)).unwrap_err();
    assert_eq!(
        err,
        ModalError::TooFewDofs {
            dofs: 300,
            requested: 301
        }
    );
    // n = 5: the Lanczos and the dense path
    let (ks, ms) = chain(5, true, 1.0, 1.0);
    for settings in [
        sparse_only(6),
        ModalSettings {
            count: 6,
            ..ModalSettings::default()
        },
    ] {
        let err = lowest_modes(ks.as_ref(), ms.as_ref(), &settings).unwrap_err();
        assert_eq!(
            err,
            ModalError::TooFewDofs {
                dofs: 5,
                requested: 6
            }
        );
    }
    let none = lowest_modes(k.as_ref(), m.as_ref(), &sparse_only(0)).unwrap();
    assert_eq!((none.omega_squared.len(), none.shapes.ncols()), (0, 0));

    let budget = ModalSettings {
        max_iterations: 5,
        ..sparse_only(6)
    };
    let err = lowest_modes(k.as_ref(), m.as_ref(), &budget).unwrap_err();
    assert!(
        matches!(err, ModalError::NoConvergence { requested: 6, .. }),
        "{err:?}"
    );

    // a dof with neither stiffness nor mass
    let mut kt = vec![];
    spring(&mut kt, None, Some(0), 1.0);
    spring(&mut kt, Some(0), Some(1), 1.0);
    let (k, m) = (sparse(3, &kt), sparse(3, &[(0, 0, 1.0), (1, 1, 1.0)]));
    for solve in [lowest_modes_dense, lowest_modes] {
        let err = solve(k.as_ref(), m.as_ref(), &sparse_only(1)).unwrap_err();
        assert_eq!(err, ModalError::NotPositiveDefinite);
    }
    // a shift above the lowest eigenvalue
    let (k, m) = chain(300, true, 1.0, 1.0);
    let above = ModalSettings {
        shift: Some(1.0),
        ..sparse_only(2)
    };
    let err = lowest_modes(k.as_ref(), m.as_ref(), &above).unwrap_err();
    assert_eq!(err, ModalError::NotPositiveDefinite);

    for err in [
        ModalError::NotPositiveDefinite,
        ModalError::NoConvergence {
            converged: 2,
            requested: 6,
        },
        ModalError::TooFewDofs {
            dofs: 5,
            requested: 6,
        },
    ] {
        let text = err.to_string();
        assert!(!text.contains('\n') && text.contains("try:"), "{text}");
    }
}

/// A random sparse pencil: a spring chain with extra springs and ground springs
/// (none: rigid-body mode), lumped masses with some massless dofs, and a few
/// consistent mass elements; `count` at most the number of massive dofs.
fn pencil() -> impl Strategy<Value = (Sparse, Sparse, usize)> {
    (20usize..250).prop_flat_map(|n| {
        (
            prop::collection::vec(0.2f64..5.0, n - 1),
            prop::collection::vec((0..n, 0..n, 0.1f64..3.0), 0..n),
            prop::collection::vec((0..n, 0.1f64..3.0), 0..3),
            prop::collection::vec(prop_oneof![Just(0.0), 0.2f64..4.0], n),
            prop::collection::vec((0..n - 1, 0.1f64..2.0), 0..4),
            1usize..13,
        )
            .prop_map(move |(chain, extra, ground, lumped, consistent, count)| {
                let mut kt = Vec::new();
                for (i, &k) in chain.iter().enumerate() {
                    spring(&mut kt, Some(i), Some(i + 1), k);
                }
                for &(a, b, k) in extra.iter().filter(|e| e.0 != e.1) {
                    spring(&mut kt, Some(a), Some(b), k);
                }
                for &(a, k) in &ground {
                    spring(&mut kt, None, Some(a), k);
                }
                let mut mt: Vec<_> = (0..n).map(|i| (i, i, lumped[i])).collect();
                mt.push((0, 0, 1.0)); // at least one mass
                for &(a, me) in &consistent {
                    for (i, j, f) in [
                        (a, a, 2.0),
                        (a + 1, a + 1, 2.0),
                        (a, a + 1, 1.0),
                        (a + 1, a, 1.0),
                    ] {
                        mt.push((i, j, f * me / 6.0));
                    }
                }
                let (k, m) = (sparse(n, &kt), sparse(n, &mt));
                let massive = (0..n)
                    .filter(|&i| m.get(i, i).is_some_and(|&v| v > 0.0))
                    .count();
                (k, m, count.min(massive))
            })
    })
}

#[test]
fn lanczos_agrees_with_the_dense_solver_on_random_pencils() {
    let config = Config {
        cases: 32,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    runner
        .run(&pencil(), |(k, m, count)| {
            let settings = sparse_only(count);
            let dense = lowest_modes_dense(k.as_ref(), m.as_ref(), &settings).unwrap();
            let lanczos = lowest_modes(k.as_ref(), m.as_ref(), &settings).unwrap();
            let norm1 = |a: &Sparse| {
                (0..a.ncols())
                    .map(|j| a.val_of_col(j).iter().map(|v| v.abs()).sum::<f64>())
                    .fold(0.0, f64::max)
            };
            let scale = norm1(&k) / norm1(&m);
            for j in 0..count {
                let (a, b) = (lanczos.omega_squared[j], dense.omega_squared[j]);
                prop_assert!(
                    (a - b).abs() <= 1e-9 * b.abs() + 1e-12 * scale,
                    "mode {}: lanczos {:e}, dense {:e}",
                    j,
                    a,
                    b
                );
            }
            let oe = orthonormality_error(&lanczos, &m);
            prop_assert!(oe < 1e-9, "orthonormality error {:e}", oe);
            Ok(())
        })
        .unwrap();
}
