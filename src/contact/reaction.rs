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
//! penetrate, and repeats; C only grows. Each LCP of C first tries the
//! complementary basis its previous step ended on ([`ReactionWarm`], with M_JJ^-1
//! of it kept while C and W do not change) by exchanges that let no column
//! dependent on the basis' enter ([`solve_by_dependent_exchanges`]: the two
//! corners of a box on a face have equal tangent rows), and runs Lemke only if
//! they give no solution.
//!
//! The strains s, hence the motion, are what the problem determines; where rows are
//! dependent the reactions are not unique (only B^T p is), and Lemke returns the
//! complementary basic solution its pivoting reaches first (see docs/method.md
//! section 5.13).

use crate::contact::step_lcp::{lay_out, ContactSolution, Slot};
use crate::contact::Law;
use crate::lcp::fc2d::Fc2d;
use crate::lcp::{
    solve_by_dependent_exchanges, BasisFactor, CoveringVector, LcpSolution, LcpStatus, Lemke,
};
use faer::MatRef;

/// Bases tried by [`solve_by_dependent_exchanges`] before Lemke (as for the boxed LCP,
/// section 4.8): a contact closing or a stick/slip change is one exchange from the
/// previous basis, and on a resting stack the previous basis itself is the solution.
const EXCHANGE_BASES: usize = 32;

/// The FC2D basis (r_n, r_t+, r_t-, slip) of a contact that joins C: closed and
/// sticking with no tangential reaction.
const JOINING: [bool; 4] = [true, false, false, false];

/// What the previous step left for the warm start of [`ReactionLcp::solve`].
#[derive(Clone, Copy)]
pub struct Previous<'a> {
    /// p of the previous step, per row.
    pub forces: &'a [f64],
    /// Whether each contact slipped (lambda_1 or lambda_2 basic in the boxed LCP's
    /// basis): read only when the previous step took the boxed LCP.
    pub slip: &'a [bool],
    /// The step being solved: the warm start is used only if it ended the step
    /// before this one.
    pub this_step: usize,
    /// The generation of the operators W belongs to: M_JJ^-1 is kept only for the
    /// same W.
    pub generation: usize,
}

/// The warm start of the reaction form on one W (one pass of a scheme), carried
/// from step to step: the complementary basis of the FC2D LCP its last solve ended
/// on, and M_JJ^-1 of the last basis the exchanges tried, with the M it belongs to.
#[derive(Clone, Default)]
pub struct ReactionWarm {
    /// The step of the last solve.
    step: Option<usize>,
    /// Its basis, per contact (r_n, r_t+, r_t-, slip basic); all false off its C.
    basis: Vec<[bool; 4]>,
    /// M_JJ^-1 ([`BasisFactor`]) and the LCP whose M it inverts a block of.
    factor: Option<(LcpKey, BasisFactor)>,
}

/// What makes the M of two FC2D LCPs of [`ReactionLcp::solve_on`] the same: the
/// contacts of C in order, W (its operators' generation) and W's scale.
#[derive(Clone, PartialEq)]
struct LcpKey {
    contacts: Vec<usize>,
    generation: usize,
    w_scale: u64,
}

/// The warm start lent to one [`ReactionLcp::solve_on`]: the basis to start the
/// exchanges from (4 flags per contact of C), the factor carried and W's
/// generation.
struct Carried<'a> {
    basis: &'a [bool],
    factor: &'a mut Option<(LcpKey, BasisFactor)>,
    generation: usize,
}

/// The FC2D basis of a contact that carried the forces `forces` (p per row) in a
/// previous step solved by the boxed LCP: r_n basic where it carried a normal force,
/// r_t+ or r_t- by the sign of its tangential reaction, the slip magnitude where it
/// slipped (`slip`, per contact).
fn previous_basis(s: &Slot, forces: &[f64], slip: &[bool]) -> [bool; 4] {
    let r_t = s.tangent().map_or(0.0, |t| -forces[t]);
    [
        -forces[s.normal()] > 0.0,
        r_t > 0.0,
        r_t < 0.0,
        slip[s.contact],
    ]
}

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
        let (r, sol, _) = self.solve_on(&all, s_free, None)?;
        Ok(self.solution(&slots, &all, s_free, &r, sol.pivots, sol.residual))
    }

    /// Solves the LCP on the contacts that may carry force (see the module
    /// documentation): C starts from the contacts with a nonzero force in
    /// `previous.forces` (p of the previous step, per row) and those whose free normal
    /// strain is negative. The exchanges start from the FC2D LCP's own final basis of
    /// the previous step, carried in `warm` with M_JJ^-1 of that basis (kept where C
    /// and W are unchanged): a contact that carried force keeps its four flags, one
    /// that joins C enters with r_n alone basic. If `warm` holds no basis of the
    /// previous step (that step took the boxed LCP), the basis is rebuilt from the
    /// previous forces (`previous_basis`). If Lemke fails on C, the LCP over every
    /// contact is solved instead ([`Self::solve_all`]); its failure is the error.
    pub fn solve(
        &self,
        s_free: &[f64],
        previous: Previous<'_>,
        warm: &mut ReactionWarm,
    ) -> Result<ContactSolution, LcpSolution> {
        let slots = self.slots();
        let carried_before = |s: &Slot| (previous.forces[s.rows.clone()].iter()).any(|&p| p != 0.0);
        let mut in_c: Vec<bool> = (slots.iter())
            .map(|s| carried_before(s) || s_free[s.normal()] < 0.0)
            .collect();
        let carried_on = warm.step.is_some_and(|k| k + 1 == previous.this_step)
            && warm.basis.len() == slots.len();
        let mut basis: Vec<[bool; 4]> = (slots.iter())
            .map(|s| match carried_before(s) {
                false => JOINING,
                true if carried_on => warm.basis[s.contact],
                true => previous_basis(s, previous.forces, previous.slip),
            })
            .collect();
        let mut pivots = 0;
        loop {
            let c: Vec<&Slot> = slots.iter().filter(|s| in_c[s.contact]).collect();
            let start: Vec<bool> = c.iter().flat_map(|s| basis[s.contact]).collect();
            let carried = Carried {
                basis: &start,
                factor: &mut warm.factor,
                generation: previous.generation,
            };
            let Ok((r, sol, end)) = self.solve_on(&c, s_free, Some(carried)) else {
                *warm = ReactionWarm::default();
                let mut all = self.solve_all(s_free)?;
                all.pivots += pivots;
                return Ok(all);
            };
            for (s, flags) in c.iter().zip(end.chunks_exact(4)) {
                basis[s.contact].copy_from_slice(flags);
            }
            pivots += sol.pivots;
            let strain = |row: usize| s_free[row] + self.w_times(row, &c, &r);
            let penetrating: Vec<usize> = (slots.iter())
                .filter(|s| !in_c[s.contact] && strain(s.normal()) < 0.0)
                .map(|s| s.contact)
                .collect();
            if penetrating.is_empty() {
                for (b, s) in basis.iter_mut().zip(&slots) {
                    if !in_c[s.contact] {
                        *b = [false; 4];
                    }
                }
                (warm.step, warm.basis) = (Some(previous.this_step), basis);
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
    /// normal of the k-th, 2k + 1 its tangent), solved by exchanges from the basis of
    /// `carried` (4 per contact) if given and else, or if they fail, by Lemke with
    /// the covering vector of ones: the reactions r (FC2D order), the LCP solution
    /// and its complementary basis (z_j basic; after Lemke, z_j > 0).
    fn solve_on(
        &self,
        c: &[&Slot],
        s_free: &[f64],
        carried: Option<Carried<'_>>,
    ) -> Result<(Vec<f64>, LcpSolution, Vec<bool>), LcpSolution> {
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
        let warm = carried.and_then(|carried| {
            let key = LcpKey {
                contacts: c.iter().map(|s| s.contact).collect(),
                generation: carried.generation,
                w_scale: w_scale.to_bits(),
            };
            let mut factor = match carried.factor.take() {
                Some((k, f)) if k == key => Some(f),
                _ => None,
            };
            let opposite = Fc2d::opposite_pairs(c.len());
            let sol = solve_by_dependent_exchanges(
                m.as_ref(),
                &q,
                carried.basis,
                EXCHANGE_BASES,
                &mut factor,
                &opposite,
            );
            let factor = factor.expect("the exchanges leave the last basis' factor");
            let basis = factor.basis().to_vec();
            *carried.factor = Some((key, factor));
            sol.map(|sol| (sol, basis))
        });
        let (sol, basis) = warm.unwrap_or_else(|| {
            let lemke = Lemke {
                covering: CoveringVector::Ones,
                ..self.lemke.clone()
            };
            let sol = lemke.solve(m.as_ref(), &q);
            let basis: Vec<bool> = sol.z.iter().map(|&z| z > 0.0).collect();
            (sol, basis)
        });
        if sol.status != LcpStatus::Solved {
            return Err(sol);
        }
        let r = problem.reaction(&sol.z);
        let r = r.iter().map(|r| r * s_scale / w_scale).collect();
        Ok((r, sol, basis))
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

    /// The same two equal contacts solved restricted and warm-started over three
    /// steps: the first from no previous force (both join C with r_n basic, whose
    /// normal columns are equal), the others from the basis carried. Every solve
    /// ends by exchanges (0 Lemke pivots): the dependent second normal does not
    /// enter, so the first contact carries the weight and the push alone; the
    /// totals are (2, 10) to round-off as in `equal_rows_share_the_weight`.
    #[test]
    fn equal_rows_hold_by_exchanges() {
        let w = Mat::from_fn(4, 4, |i, j| if i % 2 == j % 2 { 1.0 } else { 0.0 });
        let s_free = [2.0, -10.0, 2.0, -10.0];
        let laws = [Law::Coulomb { mu: 0.3 }; 2];
        let lemke = Lemke::default();
        let lcp = ReactionLcp {
            w: w.as_ref(),
            laws: &laws,
            lemke: &lemke,
        };
        let (mut forces, mut warm) = (vec![0.0; 4], ReactionWarm::default());
        for step in 1..=3 {
            let previous = Previous {
                forces: &forces,
                slip: &[false; 2],
                this_step: step,
                generation: 1,
            };
            let sol = lcp.solve(&s_free, previous, &mut warm).unwrap();
            assert_eq!(sol.pivots, 0, "step {step}: Lemke ran");
            let (pt, pn) = (sol.p[0] + sol.p[2], sol.p[1] + sol.p[3]);
            assert!(
                (pt - 2.0).abs() < 1e-12 && (pn + 10.0).abs() < 1e-12,
                "step {step}: {:?}",
                sol.p
            );
            assert!(sol.lambda.iter().all(|&l| l.abs() < 1e-12));
            forces = sol.p;
        }
    }
}
