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
//! [`ReactionLcp::solve`] solves it on the contacts that may carry force only, as
//! section 4.8 does for the boxed LCP: if the contacts outside a set C carry no
//! reaction (r_E = 0), the rows C of s = s_free + W r are the FC2D problem of C alone
//! with W_CC, and the rows E then give s_E = s_free_E + W_EC r_C. A contact of E with
//! r = 0 satisfies its own conditions whatever its slip s_t (r_t+ = r_t- = 0 and the
//! slip magnitude |s_t| make its four pairs complementary) exactly when s_n >= 0. So
//! the solve starts from the contacts that carried force in the previous step and
//! those whose free normal strain is negative, adds the contacts of E that would
//! penetrate, and repeats; C only grows. Each LCP of C first tries the previous
//! step's complementary basis by exchanges ([`solve_by_exchanges`]) and runs Lemke
//! only if they give no solution.
//!
//! The strains s, hence the motion, are what the problem determines; where rows are
//! dependent the reactions are not unique (only B^T p is), and Lemke returns the
//! complementary basic solution its pivoting reaches first (see docs/method.md
//! section 5.13).

use crate::contact::step_lcp::{lay_out, ContactSolution, Slot};
use crate::contact::Law;
use crate::lcp::fc2d::Fc2d;
use crate::lcp::{solve_by_exchanges, CoveringVector, LcpSolution, LcpStatus, Lemke};
use faer::MatRef;

/// Bases tried by [`solve_by_exchanges`] before Lemke (as for the boxed LCP, section
/// 4.8): a contact closing or a stick/slip change is one exchange from the previous
/// basis.
const EXCHANGE_BASES: usize = 4;

/// The reaction-form LCP of one step, over the contacts of `laws` (in the order of
/// W's rows: tangent then normal per frictional contact).
#[derive(Clone, Copy)]
pub struct ReactionLcp<'a> {
    /// W over all contact rows.
    pub w: MatRef<'a, f64>,
    pub laws: &'a [Law],
    /// Its covering vector is replaced by ones (the PQP covering vector (1 + mu, 1 +
    /// mu, 1) is for the boxed LCP's rows).
    pub lemke: &'a Lemke,
}

impl ReactionLcp<'_> {
    fn slots(&self) -> Vec<Slot> {
        let shapes = (self.laws.iter().enumerate()).map(|(c, l)| (c, l.n_rows(), l.multipliers()));
        lay_out(shapes).collect()
    }

    /// Solves the LCP over every contact, by Lemke from no basis: p = -r per row of B,
    /// lambda = {max(s_t, 0), max(-s_t, 0), s_n} (frictionless: s_n) from the final
    /// strains s = s_free - W p, the multipliers of the boxed LCP of section 4 at the
    /// same solution. A failed Lemke solve is returned as the error.
    pub fn solve_all(&self, s_free: &[f64]) -> Result<ContactSolution, LcpSolution> {
        let slots = self.slots();
        let all: Vec<&Slot> = slots.iter().collect();
        let (r, sol) = self.solve_on(&all, s_free, None)?;
        Ok(self.solution(&slots, &all, s_free, &r, sol.pivots, sol.residual))
    }

    /// Solves the LCP on the contacts that may carry force (see the module
    /// documentation): C starts from the contacts with a nonzero force in
    /// `previous_forces` (p of the previous step, per row) and those whose free normal
    /// strain is negative. The previous step's basis starts the exchanges: r_n basic
    /// where the contact carried force, r_t+ or r_t- by the sign of its previous
    /// reaction, the slip magnitude where it slipped (`previous_slip`, per contact);
    /// a contact that joins C enters with r_n alone basic. If Lemke fails on C, the LCP
    /// over every contact is solved instead ([`Self::solve_all`]); its failure is the
    /// error.
    pub fn solve(
        &self,
        s_free: &[f64],
        previous_forces: &[f64],
        previous_slip: &[bool],
    ) -> Result<ContactSolution, LcpSolution> {
        let slots = self.slots();
        let carried_before = |s: &Slot| previous_forces[s.rows.clone()].iter().any(|&p| p != 0.0);
        let mut in_c: Vec<bool> = (slots.iter())
            .map(|s| carried_before(s) || s_free[s.normal()] < 0.0)
            .collect();
        // the FC2D basis (r_n, r_t+, r_t-, slip) of a contact
        let previous_basis = |s: &Slot| -> [bool; 4] {
            if !carried_before(s) {
                return [true, false, false, false];
            }
            let r_t = s.tangent().map_or(0.0, |t| -previous_forces[t]);
            [
                -previous_forces[s.normal()] > 0.0,
                r_t > 0.0,
                r_t < 0.0,
                previous_slip[s.contact],
            ]
        };
        let mut pivots = 0;
        loop {
            let c: Vec<&Slot> = slots.iter().filter(|s| in_c[s.contact]).collect();
            let basis: Vec<bool> = c.iter().flat_map(|s| previous_basis(s)).collect();
            let Ok((r, sol)) = self.solve_on(&c, s_free, Some(&basis)) else {
                let mut all = self.solve_all(s_free)?;
                all.pivots += pivots;
                return Ok(all);
            };
            pivots += sol.pivots;
            let strain = |row: usize| s_free[row] + self.w_times(row, &c, &r);
            let penetrating: Vec<usize> = (slots.iter())
                .filter(|s| !in_c[s.contact] && strain(s.normal()) < 0.0)
                .map(|s| s.contact)
                .collect();
            if penetrating.is_empty() {
                return Ok(self.solution(&slots, &c, s_free, &r, pivots, sol.residual));
            }
            for k in penetrating {
                in_c[k] = true;
            }
        }
    }

    /// (W r_C)_row: row `row` of W times the reactions `r` of the contacts `c` (FC2D
    /// order: normal, tangent per contact).
    fn w_times(&self, row: usize, c: &[&Slot], r: &[f64]) -> f64 {
        (c.iter().enumerate())
            .map(|(k, s)| {
                let normal = self.w[(row, s.normal())] * r[2 * k];
                normal + s.tangent().map_or(0.0, |t| self.w[(row, t)] * r[2 * k + 1])
            })
            .sum()
    }

    /// The FC2D problem of the contacts `c` alone (W_CC, s_free_C; entry 2k the
    /// normal of the k-th, 2k + 1 its tangent), solved by exchanges from `basis` (4
    /// per contact) if given and else, or if they fail, by Lemke with the covering
    /// vector of ones: the reactions r (FC2D order) and the LCP solution.
    fn solve_on(
        &self,
        c: &[&Slot],
        s_free: &[f64],
        basis: Option<&[bool]>,
    ) -> Result<(Vec<f64>, LcpSolution), LcpSolution> {
        // row of B -> entry of the FC2D problem
        let mut entry_of: Vec<(usize, usize)> = Vec::with_capacity(2 * c.len());
        for (k, s) in c.iter().enumerate() {
            entry_of.push((s.normal(), 2 * k));
            if let Some(t) = s.tangent() {
                entry_of.push((t, 2 * k + 1));
            }
        }
        // scaled to O(1): W by its largest diagonal entry, s by the largest free
        // strain (see `ReactionLcp::scales`)
        let (w_scale, s_scale) = self.scales(&entry_of, s_free);
        let mut entries = Vec::with_capacity(entry_of.len() * entry_of.len());
        for &(i, a) in &entry_of {
            for &(j, b) in &entry_of {
                if self.w[(i, j)] != 0.0 {
                    entries.push((a, b, self.w[(i, j)] / w_scale));
                }
            }
        }
        let mut q = vec![0.0; 2 * c.len()];
        for &(i, a) in &entry_of {
            q[a] = s_free[i] / s_scale;
        }
        let mu = c.iter().map(|s| self.laws[s.contact].friction()).collect();
        let problem = Fc2d::new(&entries, q, mu);
        let Some((m, q)) = problem.to_lcp() else {
            return Err(LcpSolution::not_attempted());
        };
        let warm =
            basis.and_then(|b| solve_by_exchanges(m.as_ref(), &q, b, EXCHANGE_BASES, &mut None));
        let sol = warm.unwrap_or_else(|| {
            let lemke = Lemke {
                covering: CoveringVector::Ones,
                ..self.lemke.clone()
            };
            lemke.solve(m.as_ref(), &q)
        });
        if sol.status != LcpStatus::Solved {
            return Err(sol);
        }
        let r = problem.reaction(&sol.z);
        Ok((r.iter().map(|r| r * s_scale / w_scale).collect(), sol))
    }

    /// The scales of the FC2D problem of the rows `entry_of` (row of B, entry): W's
    /// largest diagonal entry there and the largest |s_free| there (1 where these
    /// are 0). s = s_free + W r is solved as s / s_scale = s_free / s_scale + (W /
    /// w_scale) r~ with r~ = r w_scale / s_scale, a positive multiple of r, so
    /// Signorini and Coulomb's cone hold alike. W is of order dt^2 / m and s_free
    /// of order g dt^2, while the LCP's friction entries are 1 and mu: unscaled,
    /// Lemke's absolute acceptance of 1e-9 ([`Lemke::ACCEPT_RESIDUAL`]) would take
    /// strains wrong by 1e-4 of their size, and its pivots mix scales 1e6 apart
    /// (measured on scenes/rigid/tilting_box.toml at the onset of the tip: forces
    /// 1.6e-10 off from one LCP to another of the same step, enough for the rocking
    /// corners to close in other steps).
    fn scales(&self, entry_of: &[(usize, usize)], s_free: &[f64]) -> (f64, f64) {
        let or_one = |x: f64| if x > 0.0 { x } else { 1.0 };
        let w = entry_of
            .iter()
            .map(|&(i, _)| self.w[(i, i)])
            .fold(0.0, f64::max);
        let s = entry_of
            .iter()
            .map(|&(i, _)| s_free[i].abs())
            .fold(0.0, f64::max);
        (or_one(w), or_one(s))
    }

    /// The solution over every contact from the reactions `r` of the contacts `c`
    /// (zero elsewhere): p = -r, and lambda from the final strains.
    fn solution(
        &self,
        slots: &[Slot],
        c: &[&Slot],
        s_free: &[f64],
        r: &[f64],
        pivots: usize,
        residual: f64,
    ) -> ContactSolution {
        let n_rows = slots.last().map_or(0, |s| s.rows.end);
        let n_mult = slots.last().map_or(0, |s| s.multipliers.end);
        let mut p = vec![0.0; n_rows];
        for (k, s) in c.iter().enumerate() {
            p[s.normal()] = -r[2 * k];
            if let Some(t) = s.tangent() {
                p[t] = -r[2 * k + 1];
            }
        }
        let strain = |row: usize| s_free[row] + self.w_times(row, c, r);
        let mut lambda = vec![0.0; n_mult];
        for s in slots {
            let l = &mut lambda[s.multipliers.clone()];
            if let Some(t) = s.tangent() {
                let slip = strain(t);
                l[0] = slip.max(0.0);
                l[1] = (-slip).max(0.0);
            }
            l[l.len() - 1] = strain(s.normal()).max(0.0);
        }
        ContactSolution {
            lambda,
            p,
            pivots,
            residual,
        }
    }
}

/// The reaction-form LCP over every contact ([`ReactionLcp::solve_all`]).
pub fn solve_reaction(
    w: MatRef<'_, f64>,
    s_free: &[f64],
    laws: &[Law],
    lemke: &Lemke,
) -> Result<ContactSolution, LcpSolution> {
    ReactionLcp { w, laws, lemke }.solve_all(s_free)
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
