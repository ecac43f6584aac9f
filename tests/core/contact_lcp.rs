//! The contact LCP solved on the contacts that carry force (src/contact/step_lcp.rs,
//! docs/method.md section 4) and the warm start from a basis (src/lcp/basis.rs)
//! against cold Lemke on the full LCP.

use crate::lcp::{enumerate_solutions, inf_dist, inf_norm};
use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, MatRef};
use pqcontact::contact::step_lcp::{ContactLcp, ContactSolution};
use pqcontact::contact::Law;
use pqcontact::lcp::{
    complementarity_residual, solve_by_exchanges, solve_on_basis, CoveringVector, LcpStatus, Lemke,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed, TestCaseError, TestRunner};
use std::cell::Cell;

/// The full PQP LCP of contacts of the laws `laws`: A, G block diagonal (law blocks of
/// src/contact/mod.rs), M = A W^-1 G^T, q = -A W^-1 s_free, and the covering vector
/// (1 + mu, 1 + mu, 1) per frictional contact, 1 per frictionless one.
struct FullLcp {
    a: Mat<f64>,
    g: Mat<f64>,
    m: Mat<f64>,
    q: Vec<f64>,
    w_inv: Mat<f64>,
    lemke: Lemke,
    /// A fresh cache of restricted operators per problem.
    cache: std::cell::RefCell<pqcontact::contact::step_lcp::RestrictedCache>,
}

fn full_lcp(w: MatRef<'_, f64>, s_free: &[f64], laws: &[Law]) -> FullLcp {
    let nr = s_free.len();
    let nm: usize = laws.iter().map(|l| l.multipliers()).sum();
    let (mut a, mut g) = (Mat::zeros(nm, nr), Mat::zeros(nm, nr));
    let mut d = Vec::new();
    let (mut i, mut j) = (0, 0);
    for law in laws {
        if let Law::Coulomb { mu } = *law {
            for (k, (ak, gk)) in [([1.0, mu], [1.0, 0.0]), ([-1.0, mu], [-1.0, 0.0])]
                .into_iter()
                .enumerate()
            {
                a[(i + k, j)] = ak[0];
                a[(i + k, j + 1)] = ak[1];
                g[(i + k, j)] = gk[0];
            }
            a[(i + 2, j + 1)] = 1.0;
            g[(i + 2, j + 1)] = 1.0;
            d.extend([1.0 + mu, 1.0 + mu, 1.0]);
            (i, j) = (i + 3, j + 2);
        } else {
            a[(i, j)] = 1.0;
            g[(i, j)] = 1.0;
            d.push(1.0);
            (i, j) = (i + 1, j + 1);
        }
    }
    let w_inv = w.to_owned().llt(faer::Side::Lower).unwrap().inverse();
    let m = &a * &w_inv * g.transpose();
    let qv = -(&a * &w_inv * Mat::from_fn(nr, 1, |r, _| s_free[r]));
    FullLcp {
        q: (0..nm).map(|r| qv[(r, 0)]).collect(),
        a,
        g,
        m,
        w_inv,
        lemke: Lemke {
            covering: CoveringVector::Custom(d),
            ..Lemke::default()
        },
        cache: Default::default(),
    }
}

/// p = W^-1 (s_free - G^T lambda) and G^T lambda (slip, opening per contact).
fn forces(lcp: &FullLcp, s_free: &[f64], lambda: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let gl = lcp.g.transpose() * Mat::from_fn(lambda.len(), 1, |i, _| lambda[i]);
    let rhs = Mat::from_fn(s_free.len(), 1, |i, _| s_free[i] - gl[(i, 0)]);
    let p = &lcp.w_inv * rhs;
    (
        (0..s_free.len()).map(|i| p[(i, 0)]).collect(),
        (0..s_free.len()).map(|i| gl[(i, 0)]).collect(),
    )
}

/// The returned lambda solves the full LCP (residual <= 1e-9, Lemke's acceptance
/// level) and the returned p is W^-1 (s_free - G^T lambda) (to 1e-10 relative).
fn assert_solves_full(
    lcp: &FullLcp,
    s_free: &[f64],
    sol: &ContactSolution,
) -> Result<(), TestCaseError> {
    let w: Vec<f64> = (0..lcp.q.len())
        .map(|i| {
            lcp.q[i]
                + (0..lcp.q.len())
                    .map(|j| lcp.m[(i, j)] * sol.lambda[j])
                    .sum::<f64>()
        })
        .collect();
    let residual = complementarity_residual(lcp.m.as_ref(), &lcp.q, &sol.lambda, &w);
    prop_assert!(residual <= 1e-9, "full residual {residual:.3e}");
    let (p, _) = forces(lcp, s_free, &sol.lambda);
    prop_assert!(
        inf_dist(&p, &sol.p) <= 1e-10 * inf_norm(&p).max(1.0),
        "p {:?} vs W^-1 (s - G^T lambda) {:?}",
        sol.p,
        p
    );
    Ok(())
}

/// `lcp`'s solution ([`ContactLcp::solve`]) into a new [`ContactSolution`], a failed
/// solve the test's failure.
fn solution_of(
    lcp: &ContactLcp<'_>,
    s_free: &[f64],
    guess: &[bool],
    basis: &[bool],
) -> Result<ContactSolution, TestCaseError> {
    let mut sol = ContactSolution::default();
    (lcp.solve(s_free, guess, basis, &mut sol))
        .map_err(|f| TestCaseError::fail(format!("{:?}", f.status)))?;
    Ok(sol)
}

fn contact_lcp<'a>(lcp: &'a FullLcp, w: MatRef<'a, f64>, laws: &'a [Law]) -> ContactLcp<'a> {
    ContactLcp {
        w,
        a: lcp.a.as_ref(),
        g: lcp.g.as_ref(),
        laws,
        generation: 1,
        lemke: &lcp.lemke,
        cache: &lcp.cache,
    }
}

/// SPD W = L L^T + 0.2 I from the entries `l` (k x k).
fn delassus(l: &[f64], k: usize) -> Mat<f64> {
    Mat::from_fn(k, k, |i, j| {
        (0..k).map(|c| l[i * k + c] * l[j * k + c]).sum::<f64>() + if i == j { 0.2 } else { 0.0 }
    })
}

fn config(cases: u32, regressions: &'static str) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5EED_0002),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(regressions))),
        ..Config::default()
    }
}

/// Mixed frictional and frictionless contacts (1 to 4), mu in [0, 0.5], random SPD
/// W, free strains of either sign (about half the contacts start open, so the first
/// set solved for is usually a strict subset), a random initial guess and a random
/// warm-start basis. Where
/// enumeration of all complementary bases shows p unique, the solution must give that
/// p and G^T lambda within 1e-8 (the tolerance of the Lemke proptests), as cold
/// Lemke on the full LCP does; every solution must solve the full LCP. Draws with
/// non-unique p or no solution are rejected (at most 2%), and both contacts left out
/// of the LCP (p = 0) and closed ones must occur in the accepted draws.
#[test]
fn proptest_restricted_lcp_matches_cold_lemke() {
    let strategy = prop::collection::vec(any::<bool>(), 1..=4).prop_flat_map(|fric| {
        let k: usize = fric.iter().map(|&f| 1 + usize::from(f)).sum();
        (
            Just(fric.clone()),
            prop::collection::vec(-1.0..1.0f64, k * k),
            prop::collection::vec(-1.0..1.0f64, k),
            prop::collection::vec(any::<bool>(), fric.len()),
            prop::collection::vec(any::<bool>(), 3 * fric.len()),
            prop_oneof![1 => Just(0.0), 3 => 0.0..0.5f64],
        )
    });
    let cases = 384;
    let (open, closed) = (Cell::new(0u32), Cell::new(0u32));
    let mut cfg = config(
        cases,
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/core/proptest-regressions/contact_lcp.txt"
        ),
    );
    cfg.max_global_rejects = cases / 50;
    let mut runner = TestRunner::new(cfg);
    let result = runner.run(&strategy, |(fric, l, s_free, guess, basis, mu)| {
        let laws: Vec<Law> = (fric.iter())
            .map(|&f| {
                if f {
                    Law::Coulomb { mu }
                } else {
                    Law::Frictionless
                }
            })
            .collect();
        let w = delassus(&l, s_free.len());
        let lcp = full_lcp(w.as_ref(), &s_free, &laws);
        let sols = enumerate_solutions(lcp.m.as_ref(), &lcp.q);
        if sols.is_empty() {
            return Err(TestCaseError::reject("no complementary basic solution"));
        }
        let (p0, gl0) = forces(&lcp, &s_free, &sols[0].0);
        let tol = 1e-8 * inf_norm(&p0).max(1.0);
        if sols
            .iter()
            .any(|(z, _)| inf_dist(&forces(&lcp, &s_free, z).0, &p0) > tol)
        {
            return Err(TestCaseError::reject("contact force not unique"));
        }
        let basis = &basis[..lcp.q.len()];
        let sol = solution_of(
            &contact_lcp(&lcp, w.as_ref(), &laws),
            &s_free,
            &guess,
            basis,
        )?;
        assert_solves_full(&lcp, &s_free, &sol)?;
        let (p, gl) = forces(&lcp, &s_free, &sol.lambda);
        prop_assert!(inf_dist(&p, &p0) <= tol, "p {:?} vs {:?}", p, p0);
        let gl_tol = 1e-8 * inf_norm(&gl0).max(1.0);
        prop_assert!(
            inf_dist(&gl, &gl0) <= gl_tol,
            "G^T lambda {gl:?} vs {gl0:?}"
        );
        let cold = lcp.lemke.solve(lcp.m.as_ref(), &lcp.q);
        prop_assert_eq!(cold.status, LcpStatus::Solved);
        prop_assert!(inf_dist(&forces(&lcp, &s_free, &cold.z).0, &p) <= tol);
        let mut row = 0;
        for law in &laws {
            let n = law.n_rows();
            let counter = if sol.p[row..row + n].iter().all(|&x| x == 0.0) {
                &open
            } else {
                &closed
            };
            counter.set(counter.get() + 1);
            row += n;
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(
        open.get() > 0 && closed.get() > 0,
        "open {}, closed {}",
        open.get(),
        closed.get()
    );
}

/// Frictionless contacts only (M = W^-1 is SPD, so the solution is unique): 1 to 24
/// contacts with random SPD W, free strains of either sign, a random guess and a
/// random warm-start basis. The solution must solve the full LCP and equal cold
/// Lemke's lambda within 1e-9 of its scale.
#[test]
fn proptest_restricted_lcp_frictionless_equals_cold_lemke() {
    let strategy = (1usize..=24).prop_flat_map(|k| {
        (
            prop::collection::vec(-1.0..1.0f64, k * k),
            prop::collection::vec(-1.0..1.0f64, k),
            prop::collection::vec(any::<bool>(), k),
            prop::collection::vec(any::<bool>(), k),
        )
    });
    let mut runner = TestRunner::new(config(
        128,
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/core/proptest-regressions/contact_lcp_frictionless.txt"
        ),
    ));
    let result = runner.run(&strategy, |(l, s_free, guess, basis)| {
        let laws = vec![Law::Frictionless; s_free.len()];
        let w = delassus(&l, s_free.len());
        let lcp = full_lcp(w.as_ref(), &s_free, &laws);
        let sol = solution_of(
            &contact_lcp(&lcp, w.as_ref(), &laws),
            &s_free,
            &guess,
            &basis,
        )?;
        assert_solves_full(&lcp, &s_free, &sol)?;
        let cold = lcp.lemke.solve(lcp.m.as_ref(), &lcp.q);
        prop_assert_eq!(cold.status, LcpStatus::Solved);
        let tol = 1e-9 * inf_norm(&cold.z).max(1.0);
        prop_assert!(
            inf_dist(&sol.lambda, &cold.z) <= tol,
            "{:?} vs {:?}",
            sol.lambda,
            cold.z
        );
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// The warm start [`solve_on_basis`] on P-matrix LCPs (M = L L^T + 0.2 I + S - S^T,
/// positive definite, so the solution is unique), n from 1 to 12, random q. With the
/// basis of cold Lemke's solution (z_j > 0) it must return that solution (within
/// 1e-10 of its scale); with a random basis it must either decline or return the
/// same solution (a valid one, residual <= 1e-9). Both outcomes must occur.
#[test]
fn proptest_solve_on_basis_matches_cold_lemke() {
    let strategy = (1usize..=12).prop_flat_map(|n| {
        (
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec(-1.0..1.0f64, n),
            prop::collection::vec(any::<bool>(), n),
        )
    });
    let (accepted, declined) = (Cell::new(0u32), Cell::new(0u32));
    let mut runner = TestRunner::new(config(
        256,
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/core/proptest-regressions/solve_on_basis.txt"
        ),
    ));
    let result = runner.run(&strategy, |(l, skew, q, random)| {
        let n = q.len();
        let spd = delassus(&l, n);
        let m = Mat::from_fn(n, n, |i, j| spd[(i, j)] + skew[i * n + j] - skew[j * n + i]);
        let cold = Lemke::default().solve(m.as_ref(), &q);
        prop_assert_eq!(cold.status, LcpStatus::Solved);
        let tol = |z: &[f64]| 1e-10 * inf_norm(z).max(1.0);
        let own: Vec<bool> = cold.z.iter().map(|&z| z > 0.0).collect();
        let warm = solve_on_basis(m.as_ref(), &q, &own);
        prop_assert!(warm.is_some(), "the solution's own basis is declined");
        let warm = warm.unwrap();
        prop_assert!(inf_dist(&warm.z, &cold.z) <= tol(&cold.z));
        prop_assert!(inf_dist(&warm.w, &cold.w) <= tol(&cold.w));
        match solve_on_basis(m.as_ref(), &q, &random) {
            Some(s) => {
                prop_assert!(s.residual <= 1e-9);
                prop_assert!(inf_dist(&s.z, &cold.z) <= 1e-9 * inf_norm(&cold.z).max(1.0));
                accepted.set(accepted.get() + 1);
            }
            None => declined.set(declined.get() + 1),
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(
        accepted.get() > 0 && declined.get() > 0,
        "random bases: {} accepted, {} declined",
        accepted.get(),
        declined.get()
    );
}

/// Block principal pivoting [`solve_by_exchanges`] on the P-matrix LCPs of
/// [`proptest_solve_on_basis_matches_cold_lemke`] (unique solution), from a random
/// basis and from the solution's own basis with one variable exchanged (a contact
/// closing, or a stick/slip change, in the time step). With one basis it must agree
/// with [`solve_on_basis`]; any solution it returns must be cold Lemke's (within
/// 1e-9 of its scale, the acceptance residual); from the one-off bases, where
/// [`solve_on_basis`] declines, the exchanges must find the solution in some draws,
/// and from random bases they must both succeed and decline in some. The LU kept
/// from a solve ([`pqcontact::lcp::BasisFactor`]) is that of the solution's basis:
/// solving 2q from that basis with it must give 2z to 1e-12 of its scale.
#[test]
fn proptest_solve_by_exchanges_matches_cold_lemke() {
    let strategy = (1usize..=12).prop_flat_map(|n| {
        (
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec(-1.0..1.0f64, n),
            prop::collection::vec(any::<bool>(), n),
            0..n,
        )
    });
    let (rescued, random_solved, random_declined) =
        (Cell::new(0u32), Cell::new(0u32), Cell::new(0u32));
    let mut runner = TestRunner::new(config(
        256,
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/core/proptest-regressions/solve_by_exchanges.txt"
        ),
    ));
    let result = runner.run(&strategy, |(l, skew, q, random, flip)| {
        let n = q.len();
        let spd = delassus(&l, n);
        let m = Mat::from_fn(n, n, |i, j| spd[(i, j)] + skew[i * n + j] - skew[j * n + i]);
        let cold = Lemke::default().solve(m.as_ref(), &q);
        prop_assert_eq!(cold.status, LcpStatus::Solved);
        let matches = |s: &pqcontact::lcp::LcpSolution| {
            s.residual <= 1e-9 && inf_dist(&s.z, &cold.z) <= 1e-9 * inf_norm(&cold.z).max(1.0)
        };
        let one = solve_by_exchanges(m.as_ref(), &q, &random, 1, &mut None);
        let plain = solve_on_basis(m.as_ref(), &q, &random);
        prop_assert_eq!(one.as_ref().map(|s| s.z.clone()), plain.map(|s| s.z));
        match solve_by_exchanges(m.as_ref(), &q, &random, 4, &mut None) {
            Some(s) => {
                prop_assert!(matches(&s), "a random start gave another solution");
                random_solved.set(random_solved.get() + 1);
            }
            None => random_declined.set(random_declined.get() + 1),
        }
        let mut off: Vec<bool> = cold.z.iter().map(|&z| z > 0.0).collect();
        off[flip] = !off[flip];
        if solve_on_basis(m.as_ref(), &q, &off).is_none() {
            let mut factor = None;
            if let Some(s) = solve_by_exchanges(m.as_ref(), &q, &off, 4, &mut factor) {
                prop_assert!(matches(&s), "a one-off start gave another solution");
                rescued.set(rescued.get() + 1);
                let own: Vec<bool> = s.z.iter().map(|&z| z > 0.0).collect();
                let q2: Vec<f64> = q.iter().map(|x| 2.0 * x).collect();
                let again = solve_by_exchanges(m.as_ref(), &q2, &own, 1, &mut factor);
                let again = again.expect("the solution's basis solves 2q");
                let doubled: Vec<f64> = s.z.iter().map(|z| 2.0 * z).collect();
                prop_assert!(inf_dist(&again.z, &doubled) <= 1e-12 * inf_norm(&doubled).max(1.0));
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(
        rescued.get() > 0 && random_solved.get() > 0 && random_declined.get() > 0,
        "one-off bases rescued {}, random bases solved {}, declined {}",
        rescued.get(),
        random_solved.get(),
        random_declined.get()
    );
}

/// The residual the exchanges return is [`complementarity_residual`] of the z and w
/// they return, bit for bit, though they form M z from the basic point's products
/// (src/lcp/basis.rs: `accept`) or from J's columns alone: the P-matrix LCPs of
/// [`proptest_solve_on_basis_matches_cold_lemke`] (n up to 12, entries of q zero in
/// about a fifth, so that degenerate variables round to either sign), eight right-hand
/// sides solved in turn on one carried factor, each from the basis of the one before
/// with a variable exchanged (bordered inverses: J out of increasing order).
#[test]
fn proptest_exchanges_residual_is_the_formulas() {
    let entry = || prop_oneof![1 => Just(0.0), 4 => -1.0..1.0f64];
    let strategy = (1usize..=12).prop_flat_map(move |n| {
        (
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec((prop::collection::vec(entry(), n), 0..n), 8),
        )
    });
    let solved = Cell::new(0u32);
    let mut runner = TestRunner::new(config(
        128,
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/core/proptest-regressions/exchanges_residual.txt"
        ),
    ));
    let result = runner.run(&strategy, |(l, skew, steps)| {
        let n = l.len().isqrt();
        let spd = delassus(&l, n);
        let m = Mat::from_fn(n, n, |i, j| spd[(i, j)] + skew[i * n + j] - skew[j * n + i]);
        let (mut factor, mut basis) = (None, vec![false; n]);
        for (q, flip) in steps {
            basis[flip] = !basis[flip];
            let Some(s) = solve_by_exchanges(m.as_ref(), &q, &basis, 16, &mut factor) else {
                continue;
            };
            let formula = complementarity_residual(m.as_ref(), &q, &s.z, &s.w);
            prop_assert_eq!(s.residual.to_bits(), formula.to_bits());
            solved.set(solved.get() + 1);
            basis = s.z.iter().map(|&z| z > 0.0).collect();
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(solved.get() > 0, "nothing solved");
}

/// One cache carried across the solves of a run, whose contact sets change from
/// solve to solve (W_CC^-1 bordered and reduced, src/linalg/principal.rs), gives
/// the solutions of a fresh cache: 3 to 16 frictionless contacts (unique solution)
/// on one random SPD W, 16 solves each with random free strains and guesses. The
/// multipliers must agree within 1e-10 of their scale and both must solve the full
/// LCP; the set of contacts carrying force must change in some solves.
#[test]
fn proptest_carried_cache_equals_fresh_cache() {
    let strategy = (3usize..=16).prop_flat_map(|k| {
        (
            prop::collection::vec(-1.0..1.0f64, k * k),
            prop::collection::vec(
                (
                    prop::collection::vec(-1.0..1.0f64, k),
                    prop::collection::vec(any::<bool>(), k),
                ),
                16,
            ),
        )
    });
    let changed = Cell::new(0u32);
    let mut runner = TestRunner::new(config(
        64,
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/core/proptest-regressions/contact_lcp_carried.txt"
        ),
    ));
    let result = runner.run(&strategy, |(l, solves)| {
        let k = solves[0].0.len();
        let laws = vec![Law::Frictionless; k];
        let w = delassus(&l, k);
        let carried = std::cell::RefCell::default();
        let mut basis = vec![false; k];
        let mut last_set: Option<Vec<bool>> = None;
        // the carried solve's solution vectors are reused from solve to solve too
        let mut sol = ContactSolution::default();
        for (s_free, guess) in solves {
            let lcp = full_lcp(w.as_ref(), &s_free, &laws);
            let on_carried = ContactLcp {
                cache: &carried,
                ..contact_lcp(&lcp, w.as_ref(), &laws)
            };
            (on_carried.solve(&s_free, &guess, &basis, &mut sol))
                .map_err(|f| TestCaseError::fail(format!("{:?}", f.status)))?;
            let fresh = solution_of(
                &contact_lcp(&lcp, w.as_ref(), &laws),
                &s_free,
                &guess,
                &basis,
            )?;
            assert_solves_full(&lcp, &s_free, &sol)?;
            assert_solves_full(&lcp, &s_free, &fresh)?;
            let tol = 1e-10 * inf_norm(&fresh.lambda).max(1.0);
            prop_assert!(
                inf_dist(&sol.lambda, &fresh.lambda) <= tol,
                "{:?} vs {:?}",
                sol.lambda,
                fresh.lambda
            );
            let set: Vec<bool> = sol.p.iter().map(|&p| p != 0.0).collect();
            if last_set.as_ref().is_some_and(|s| *s != set) {
                changed.set(changed.get() + 1);
            }
            last_set = Some(set);
            basis = sol.lambda.iter().map(|&x| x > 0.0).collect();
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(changed.get() > 0, "the contact set never changed");
}

/// The inverse of the basis block carried from basis to basis by bordering
/// (src/lcp/basis.rs) against a fresh one, and Judice and Pires' safeguard, on the
/// P-matrix LCPs of [`proptest_solve_on_basis_matches_cold_lemke`] (unique
/// solution, n up to 12): a first right-hand side q is solved from a random basis,
/// and a second q2 (the next time step) from the first solution's basis with one to
/// three variables exchanged, once with the factor the first solve left (so its
/// bases are reached by bordered updates of the first inverse) and once afresh.
/// With 64 bases the exchanges must reach cold Lemke's solution of both (on a
/// P-matrix the safeguard makes them finite; 64 covers every draw, at most n + 2^n
/// would be needed in the worst case), within 1e-9 of its scale (the acceptance
/// residual), and the carried and the fresh factor must give the same z to 1e-10
/// of its scale (one refinement step makes each as accurate as a solve with M_JJ).
#[test]
fn proptest_carried_basis_factor_equals_fresh() {
    let strategy = (2usize..=12).prop_flat_map(|n| {
        (
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec(-1.0..1.0f64, n * n),
            prop::collection::vec(-1.0..1.0f64, n),
            prop::collection::vec(-1.0..1.0f64, n),
            prop::collection::vec(any::<bool>(), n),
            prop::collection::vec(0..n, 1..=3),
        )
    });
    let mut runner = TestRunner::new(config(
        256,
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/core/proptest-regressions/basis_factor_carried.txt"
        ),
    ));
    let result = runner.run(&strategy, |(l, skew, q, q2, random, flips)| {
        let n = q.len();
        let spd = delassus(&l, n);
        let m = Mat::from_fn(n, n, |i, j| spd[(i, j)] + skew[i * n + j] - skew[j * n + i]);
        let matches = |s: &pqcontact::lcp::LcpSolution, q: &[f64]| {
            let cold = Lemke::default().solve(m.as_ref(), q);
            cold.status == LcpStatus::Solved
                && s.residual <= 1e-9
                && inf_dist(&s.z, &cold.z) <= 1e-9 * inf_norm(&cold.z).max(1.0)
        };
        let mut factor = None;
        let first = solve_by_exchanges(m.as_ref(), &q, &random, 64, &mut factor);
        prop_assert!(
            first.as_ref().is_some_and(|s| matches(s, &q)),
            "q not solved"
        );
        let mut start: Vec<bool> = first.unwrap().z.iter().map(|&z| z > 0.0).collect();
        for i in flips {
            start[i] = !start[i];
        }
        let carried = solve_by_exchanges(m.as_ref(), &q2, &start, 64, &mut factor);
        let fresh = solve_by_exchanges(m.as_ref(), &q2, &start, 64, &mut None);
        let (Some(carried), Some(fresh)) = (carried, fresh) else {
            return Err(TestCaseError::fail("q2 not solved in 64 bases"));
        };
        prop_assert!(matches(&fresh, &q2), "q2: another solution");
        let tol = 1e-10 * inf_norm(&fresh.z).max(1.0);
        prop_assert!(
            inf_dist(&carried.z, &fresh.z) <= tol,
            "carried {:?} vs fresh {:?}",
            carried.z,
            fresh.z
        );
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}
