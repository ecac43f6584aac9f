//! The step's contact LCP in the reaction form (docs/method.md section 5.13, "Dependent
//! rows"), for a Delassus operator W = B K0bar^-1 B^T that is only positive
//! semidefinite: rows of B that are linearly dependent (a rigid box on two corners with
//! friction has two equal tangent rows) make the boxed LCP of section 4, which inverts
//! W, undefined, while the contact problem itself still has solutions.
//!
//! The unknowns are the reactions r = -p (r_n >= 0 in compression) and the final
//! strains s = s_free + W r (s_n the new gap, s_t the slip of the step). Per contact,
//! Signorini 0 <= r_n _|_ s_n >= 0 and Coulomb's law |r_t| <= mu r_n, r_t = -mu r_n
//! sign(s_t) while slipping: the 2-D frictional contact problem of Siconos (FC2D) with
//! u = s, W in its normal-then-tangent order and q = s_free. [`Fc2d::to_lcp`] turns it
//! into the LCP of four unknowns per contact (r_n, r_t+, r_t-, the slip magnitude) and
//! Lemke solves it; W is never factored. A frictionless contact has no tangent row:
//! its tangent entries of W and q are zero and mu = 0, so the LCP keeps r_t+ = r_t- = 0.
//!
//! The strains s, hence the motion, are what the problem determines; where rows are
//! dependent the reactions are not unique (only B^T p is), and Lemke returns the
//! complementary basic solution its pivoting reaches first (see docs/method.md
//! section 5.13).

use crate::contact::step_lcp::{lay_out, ContactSolution};
use crate::contact::Law;
use crate::lcp::fc2d::Fc2d;
use crate::lcp::{CoveringVector, LcpSolution, LcpStatus, Lemke};
use faer::MatRef;

/// Solves the contact LCP of the contacts with laws `laws` (in the order of W's rows:
/// tangent then normal per frictional contact) in the reaction form: p = -r per row
/// of B, and lambda = {max(s_t, 0), max(-s_t, 0), s_n} (frictionless: s_n) from the
/// final strains s = s_free - W p, the multipliers of the boxed LCP of section 4 at
/// the same solution. A failed Lemke solve is returned as the error.
pub fn solve_reaction(
    w: MatRef<'_, f64>,
    s_free: &[f64],
    laws: &[Law],
    lemke: &Lemke,
) -> Result<ContactSolution, LcpSolution> {
    let slots: Vec<_> =
        lay_out((laws.iter().enumerate()).map(|(c, l)| (c, l.n_rows(), l.multipliers()))).collect();
    let n_rows = slots.last().map_or(0, |s| s.rows.end);
    let n_mult = slots.last().map_or(0, |s| s.multipliers.end);
    // row of B -> entry of the FC2D problem: 2c normal, 2c + 1 tangent
    let mut fc = vec![0; n_rows];
    for s in &slots {
        fc[s.normal()] = 2 * s.contact;
        if let Some(t) = s.tangent() {
            fc[t] = 2 * s.contact + 1;
        }
    }
    let mut entries = Vec::with_capacity(n_rows * n_rows);
    for i in 0..n_rows {
        for j in 0..n_rows {
            if w[(i, j)] != 0.0 {
                entries.push((fc[i], fc[j], w[(i, j)]));
            }
        }
    }
    let mut q = vec![0.0; 2 * laws.len()];
    for (i, &s) in s_free.iter().enumerate() {
        q[fc[i]] = s;
    }
    let problem = Fc2d::new(&entries, q, laws.iter().map(|l| l.friction()).collect());
    let Some((m, q)) = problem.to_lcp() else {
        return Err(LcpSolution::not_attempted());
    };
    // the PQP covering vector (1 + mu, 1 + mu, 1) is for the boxed LCP's rows
    let lemke = Lemke {
        covering: CoveringVector::Ones,
        ..lemke.clone()
    };
    let sol = lemke.solve(m.as_ref(), &q);
    if sol.status != LcpStatus::Solved {
        return Err(sol);
    }
    let r = problem.reaction(&sol.z);
    let p: Vec<f64> = (0..n_rows).map(|i| -r[fc[i]]).collect();
    let strain = |i: usize| s_free[i] - (0..n_rows).map(|j| w[(i, j)] * p[j]).sum::<f64>();
    let mut lambda = vec![0.0; n_mult];
    for s in &slots {
        let l = &mut lambda[s.multipliers.clone()];
        if let Some(t) = s.tangent() {
            let slip = strain(t);
            l[0] = slip.max(0.0);
            l[1] = (-slip).max(0.0);
        }
        l[l.len() - 1] = strain(s.normal()).max(0.0);
    }
    Ok(ContactSolution {
        lambda,
        p,
        pivots: sol.pivots,
        residual: sol.residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// A unit mass on a rigid floor held by two identical frictional contacts (equal
    /// rows: W is rank 2 on 4 rows), weight 10 in s_free's normal entries, a
    /// horizontal push of 2 (sticks, mu = 0.3): the total reaction is (2, 10) to
    /// round-off, each contact within its cone, and no strain is left.
    #[test]
    fn equal_rows_share_the_weight() {
        // rows: t1, n1, t2, n2 with W = [[1, 0, 1, 0], [0, 1, 0, 1], ...]
        let w = Mat::from_fn(4, 4, |i, j| if i % 2 == j % 2 { 1.0 } else { 0.0 });
        let s_free = [2.0, -10.0, 2.0, -10.0];
        let laws = [Law::Coulomb { mu: 0.3 }; 2];
        let sol = solve_reaction(w.as_ref(), &s_free, &laws, &Lemke::default()).unwrap();
        let (pt, pn) = (sol.p[0] + sol.p[2], sol.p[1] + sol.p[3]);
        assert!(
            (pt - 2.0).abs() < 1e-12 && (pn + 10.0).abs() < 1e-12,
            "{:?}",
            sol.p
        );
        for c in 0..2 {
            assert!(sol.p[2 * c].abs() <= -0.3 * sol.p[2 * c + 1] + 1e-12);
        }
        assert!(
            sol.lambda.iter().all(|&l| l.abs() < 1e-12),
            "{:?}",
            sol.lambda
        );
    }
}
