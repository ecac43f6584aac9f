//! The step's contact LCP solved on the contacts that carry force only
//! (docs/method.md section 4, boxed equation and recovery).
//!
//! With W the Delassus operator, the forces p = W^-1 (s_free - G^T lambda) vanish on
//! every open contact. If the contacts outside a set C carry no force (p_E = 0), the
//! rows C of W p = s_free - G^T lambda are the LCP of C alone, with W_CC in place of
//! W: M_C = A_C W_CC^-1 G_C^T, q_C = -A_C W_CC^-1 s_free_C, p_C = W_CC^-1 (s_free_C -
//! G_C^T lambda_C). The rows E then give the final strains s_E = s_free_E - W_EC p_C,
//! and lambda_E = {max(s_t, 0), max(-s_t, 0), s_n} (G^T lambda = s) with w_E = -A_E p_E
//! = 0 completes a solution of the full LCP exactly when every s_n >= 0 on E. So
//! [`ContactLcp::solve`] solves the LCP of C, adds the contacts of E that would penetrate, and
//! repeats; C only grows, so it ends after at most one pass per contact. Its cost is
//! that of the LCP of the contacts near the surface, not of all candidates. Each LCP
//! of C first tries the complementary basis of the previous step (z_j basic where
//! lambda_j > 0 then; a contact that carried no force enters closed and sticking, all
//! its multipliers nonbasic), exchanges the variables of wrong sign from it by block
//! principal pivoting ([`solve_by_paired_exchanges`]: lambda_1 and lambda_2 of a
//! contact, whose columns are opposite, never basic together) and runs Lemke only
//! if that gives no solution in `EXCHANGE_BASES` bases.
//!
//! The restricted operators (W_CC^-1, M_C and the inverse of the last basis block) are
//! kept in a [`RestrictedCache`] per W, keyed by the generation of W: a step with an
//! unchanged contact set costs O(l^2) dense work here, and one where contacts join
//! or leave C updates W_CC^-1 in O(k^2 r) for r rows joining or leaving (a bordered
//! inverse, [`PrincipalInverse`]) instead of refactoring it in O(k^3).

use crate::contact::Law;
use crate::lcp::{solve_by_paired_exchanges, BasisFactor, LcpSolution, LcpStatus, Lemke};
use crate::linalg::dense::{column, times_into};
use crate::linalg::principal::PrincipalInverse;
use faer::{Mat, MatRef};
use std::cell::RefCell;
use std::ops::Range;

/// The restricted operators of the last contact set solved on one W (one cache per
/// W: the contact-stabilised scheme has two), and the generation of the W they were
/// built from: a [`ContactLcp`] of another generation starts afresh.
#[derive(Clone, Default)]
pub struct RestrictedCache {
    entry: Option<Restricted>,
    scratch: Scratch,
    pass: Pass,
}

/// The vectors of [`ContactLcp::solve`]'s passes, kept like [`Scratch`]'s: the
/// slots of the contacts, those carrying force and their slots, the start basis, C's
/// rows and multipliers, lambda_C and p_C of the last restricted LCP, the final
/// strains, and the contacts found penetrating.
#[derive(Clone, Default)]
struct Pass {
    slots: Vec<Slot>,
    carrying: Vec<bool>,
    carried: Vec<Slot>,
    start: Vec<bool>,
    rows: Vec<usize>,
    mults: Vec<usize>,
    lambda_c: Vec<f64>,
    p_c: Vec<f64>,
    strain: Vec<f64>,
    penetrating: Vec<usize>,
}

/// The vectors of the last restricted LCP formed, in which the next one forms its
/// own (their previous values are never read): a step allocates none of them.
#[derive(Clone, Default)]
struct Scratch {
    /// s_free_C, W_CC^-1 s_free_C and q_C.
    s_c: Vec<f64>,
    winv_s: Vec<f64>,
    q_c: Vec<f64>,
    /// The start basis on C's multipliers, and the opposite of each multiplier.
    basis_c: Vec<bool>,
    opposite: Vec<usize>,
    /// G_C^T lambda_C and W_CC^-1 G_C^T lambda_C.
    gt_z: Vec<f64>,
    winv_gt_z: Vec<f64>,
    /// A column of W_CC^-1 G_C^T, when C changes ([`restricted_matrix`]).
    t: Vec<f64>,
}

/// W_CC^-1 (kept under changes of C, [`PrincipalInverse`]), the nonzeros of A_C and
/// G_C per multiplier, M_C = A_C W_CC^-1 G_C^T, and the inverse of M_C's block on
/// the last basis solved ([`BasisFactor`]); rows and multipliers in the order of
/// the contacts.
#[derive(Clone)]
struct Restricted {
    generation: usize,
    mults: Vec<usize>,
    w_cc_inv: PrincipalInverse,
    a_c: Vec<Nonzeros>,
    g_c: Vec<Nonzeros>,
    m_c: Mat<f64>,
    basis: Option<BasisFactor>,
}

/// The nonzeros `(row, value)` of one multiplier's row of A_C or G_C, in the order
/// of the rows: at most two, since a contact has at most two rows of B
/// ([`Law::n_rows`]) and A and G are block diagonal (kept inline: a change of C
/// makes them for every multiplier of C).
#[derive(Clone, Copy)]
struct Nonzeros {
    entries: [(usize, f64); 2],
    len: usize,
}

impl Nonzeros {
    fn iter(&self) -> std::slice::Iter<'_, (usize, f64)> {
        self.as_slice().iter()
    }

    fn as_slice(&self) -> &[(usize, f64)] {
        &self.entries[..self.len]
    }

    /// The sum of `v x[r]` over the nonzeros `(r, v)`, in their order: the terms
    /// added as `Iterator::sum` adds them (from -0.0, which leaves the first term
    /// unchanged bit for bit).
    fn dot(&self, x: &[f64]) -> f64 {
        match *self.as_slice() {
            [] => -0.0,
            [(r, v)] => v * x[r],
            [(r, v), (s, u)] => v * x[r] + u * x[s],
            _ => unreachable!("at most two nonzeros"),
        }
    }
}

/// Bases tried by [`solve_by_paired_exchanges`] before Lemke: a contact closing or
/// a stick/slip change is one exchange from the previous basis, and each basis after
/// the first costs a bordered update of M_JJ^-1, O(|J|^2) per variable exchanged
/// (src/lcp/basis.rs); the punch needs at most 13 at 224 x 224 and 707 x 707, Lemke
/// from scratch 30 to 180 pivots of O(l^2) each.
const EXCHANGE_BASES: usize = 32;

/// Where one contact sits in an LCP of a sequence of contacts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Slot {
    /// The contact's index in the set.
    pub contact: usize,
    /// Its rows of B (and entries of p, s and delta_hat): tangent first with friction.
    pub rows: Range<usize>,
    /// Its multipliers in lambda: lambda_3 last.
    pub multipliers: Range<usize>,
}

impl Slot {
    /// The normal row (the last).
    pub fn normal(&self) -> usize {
        self.rows.end - 1
    }

    /// The tangent row, with friction.
    pub fn tangent(&self) -> Option<usize> {
        (self.rows.len() == 2).then_some(self.rows.start)
    }
}

/// The slots of contacts `(index, rows, multipliers)` laid out one after the other
/// in B and in lambda: the one walk of the offsets.
pub(crate) fn lay_out<'a>(
    shapes: impl IntoIterator<Item = (usize, usize, usize)> + 'a,
) -> impl Iterator<Item = Slot> + 'a {
    shapes
        .into_iter()
        .scan((0, 0), |(row, mult), (contact, n_rows, n_multipliers)| {
            let rows = *row..*row + n_rows;
            let multipliers = *mult..*mult + n_multipliers;
            (*row, *mult) = (rows.end, multipliers.end);
            Some(Slot {
                contact,
                rows,
                multipliers,
            })
        })
}

/// A solution of the full contact LCP.
#[derive(Debug, Clone, Default)]
pub struct ContactSolution {
    /// lambda for every contact (z of the full LCP).
    pub lambda: Vec<f64>,
    /// p for every contact row, zero on the contacts left out of the LCP.
    pub p: Vec<f64>,
    /// Lemke pivots, summed over the passes.
    pub pivots: usize,
    /// Complementarity residual of the last LCP solved.
    pub residual: f64,
}

/// The contact LCP of one step: w = M z + q with M = A W^-1 G^T, q = -A W^-1 s_free.
#[derive(Clone, Copy)]
pub struct ContactLcp<'a> {
    /// W over all contact rows (its columns contiguous: a [`Mat`] or a view of one).
    pub w: MatRef<'a, f64>,
    /// The block-diagonal law matrices A and G (n_lambda x n_rows).
    pub a: MatRef<'a, f64>,
    pub g: MatRef<'a, f64>,
    /// Each contact's law: its rows of B and multipliers ([`Law::n_rows`],
    /// [`Law::multipliers`]), in the order of W's rows.
    pub laws: &'a [Law],
    /// Identifies W: the same W for the same generation (the caller counts the
    /// operators it builds); the cache is rebuilt for another.
    pub generation: usize,
    /// The solver of the full LCP (its covering vector is restricted to the
    /// multipliers solved for).
    pub lemke: &'a Lemke,
    pub cache: &'a RefCell<RestrictedCache>,
}

impl ContactLcp<'_> {
    /// Solves the LCP on the contacts that carry force, starting from the contacts
    /// marked in `guess` and those whose free normal strain is negative (see the module
    /// documentation), starting the exchanges from the basis with z_j basic where
    /// `basis[j]` (one entry per multiplier) for the contacts in `guess`, all
    /// multipliers nonbasic for the others. Writes the solution into `solution` (its
    /// vectors reused: a caller that keeps it allocates none of them); a failed Lemke
    /// solve is returned as the error.
    pub fn solve(
        &self,
        s_free: &[f64],
        guess: &[bool],
        basis: &[bool],
        solution: &mut ContactSolution,
    ) -> Result<(), LcpSolution> {
        let mut pass = std::mem::take(&mut self.cache.borrow_mut().pass);
        let out = self.solve_in(&mut pass, s_free, guess, basis, solution);
        self.cache.borrow_mut().pass = pass;
        out
    }

    /// [`Self::solve`] in the vectors `pass`.
    fn solve_in(
        &self,
        pass: &mut Pass,
        s_free: &[f64],
        guess: &[bool],
        basis: &[bool],
        solution: &mut ContactSolution,
    ) -> Result<(), LcpSolution> {
        let Pass {
            slots,
            carrying,
            carried,
            start,
            rows,
            mults,
            lambda_c,
            p_c,
            strain,
            penetrating,
        } = pass;
        slots.clear();
        slots.extend(lay_out(
            (self.laws.iter().enumerate()).map(|(c, l)| (c, l.n_rows(), l.multipliers())),
        ));
        let (r, m) = slots
            .last()
            .map_or((0, 0), |s| (s.rows.end, s.multipliers.end));
        carrying.clear();
        carrying.extend((slots.iter()).map(|s| guess[s.contact] || s_free[s.normal()] < 0.0));
        // the previous step's basis; a contact that carried no force enters closed
        // and sticking (all its multipliers nonbasic)
        start.clear();
        start.extend_from_slice(basis);
        for s in slots.iter().filter(|s| !guess[s.contact]) {
            start[s.multipliers.clone()].fill(false);
        }
        let mut pivots = 0;
        loop {
            carried.clear();
            carried.extend(slots.iter().filter(|s| carrying[s.contact]).cloned());
            rows.clear();
            mults.clear();
            for s in carried.iter() {
                rows.extend(s.rows.clone());
                mults.extend(s.multipliers.clone());
            }
            let residual = if rows.is_empty() {
                lambda_c.clear();
                p_c.clear();
                0.0
            } else {
                let (sol_pivots, residual) =
                    self.restricted_lcp(carried, (rows, mults), s_free, start, (lambda_c, p_c))?;
                pivots += sol_pivots;
                residual
            };
            // the final strains, read on the rows of the contacts left out
            final_strains_into(self.w, s_free, (rows, p_c), strain);
            penetrating.clear();
            penetrating.extend(
                (slots.iter())
                    .filter(|s| !carrying[s.contact] && strain[s.normal()] < 0.0)
                    .map(|s| s.contact),
            );
            if penetrating.is_empty() {
                let ContactSolution { lambda, p, .. } = solution;
                lambda.clear();
                lambda.resize(m, 0.0);
                p.clear();
                p.resize(r, 0.0);
                for (k, &j) in mults.iter().enumerate() {
                    lambda[j] = lambda_c[k];
                }
                for (k, &j) in rows.iter().enumerate() {
                    p[j] = p_c[k];
                }
                for s in slots.iter().filter(|s| !carrying[s.contact]) {
                    let l = &mut lambda[s.multipliers.clone()];
                    if let Some(tangent) = s.tangent() {
                        let slip = strain[tangent];
                        l[0] = slip.max(0.0);
                        l[1] = (-slip).max(0.0);
                    }
                    l[l.len() - 1] = strain[s.normal()];
                }
                (solution.pivots, solution.residual) = (pivots, residual);
                return Ok(());
            }
            for &c in penetrating.iter() {
                carrying[c] = true;
            }
        }
    }

    /// The LCP of the contacts `carried`, of rows `rows` and multipliers `mults`, with
    /// W_CC in place of W,
    /// solved by exchanges from the basis `basis` or else by Lemke: writes its solution
    /// lambda_C and p_C = W_CC^-1 (s_free_C - G_C^T lambda_C) into `lambda_c` and
    /// `p_c` and returns its pivots and residual.
    fn restricted_lcp(
        &self,
        carried: &[Slot],
        (rows, mults): (&[usize], &[usize]),
        s_free: &[f64],
        basis: &[bool],
        (lambda_c, p_c): (&mut Vec<f64>, &mut Vec<f64>),
    ) -> Result<(usize, f64), LcpSolution> {
        let lemke = self.lemke;
        let mut cache = self.cache.borrow_mut();
        let RestrictedCache { entry, scratch, .. } = &mut *cache;
        let Some(entry) = self.restricted(entry, carried, (rows, mults), &mut scratch.t) else {
            return Err(LcpSolution::not_attempted());
        };
        let Scratch {
            s_c,
            winv_s,
            q_c,
            basis_c,
            opposite,
            gt_z,
            winv_gt_z,
            ..
        } = scratch;
        let w_cc_inv = entry.w_cc_inv.inverse();
        s_c.clear();
        s_c.extend(rows.iter().map(|&r| s_free[r]));
        times_into(w_cc_inv, s_c, winv_s);
        q_c.clear();
        q_c.extend((entry.a_c.iter()).map(|row| -row.dot(winv_s)));
        basis_c.clear();
        basis_c.extend(mults.iter().map(|&j| basis[j]));
        let m_c = entry.m_c.as_ref();
        // lambda_1 and lambda_2 of a frictional contact: opposite columns of M_C
        opposite.clear();
        opposite.resize(mults.len(), usize::MAX);
        let mut first = 0;
        for s in carried {
            if s.multipliers.len() == 3 {
                (opposite[first], opposite[first + 1]) = (first + 1, first);
            }
            first += s.multipliers.len();
        }
        let exch = solve_by_paired_exchanges(
            m_c,
            q_c,
            basis_c,
            EXCHANGE_BASES,
            &mut entry.basis,
            opposite,
        );
        let sol = exch.unwrap_or_else(|| {
            let mut lemke_c = lemke.clone();
            lemke_c.covering = lemke.covering.restricted(mults);
            lemke_c.solve(m_c, q_c)
        });
        if sol.status != LcpStatus::Solved {
            return Err(sol);
        }
        // p_C = W_CC^-1 s_C - W_CC^-1 (G_C^T lambda_C)
        gt_z.clear();
        gt_z.resize(rows.len(), 0.0);
        for (row, z) in entry.g_c.iter().zip(&sol.z) {
            for &(r, v) in row.iter() {
                gt_z[r] += v * z;
            }
        }
        times_into(w_cc_inv, gt_z, winv_gt_z);
        p_c.clear();
        p_c.extend((winv_s.iter().zip(winv_gt_z.iter())).map(|(a, b)| a - b));
        lambda_c.clear();
        lambda_c.extend_from_slice(&sol.z);
        let out = (sol.pivots, sol.residual);
        // z and w kept by the basis factor for the next solution's
        if let Some(factor) = entry.basis.as_mut() {
            factor.recycle(sol);
        }
        Ok(out)
    }

    /// The restricted operators of the contacts `carried` (their rows `rows` and
    /// multipliers `mults`, in order) in `entry`,
    /// moved there from the set it holds for this W (W_CC^-1 updated,
    /// [`PrincipalInverse::move_to`]) or built afresh for another W; `None` if W_CC
    /// is not positive definite (and `entry` cleared). A_C and G_C have one or two
    /// nonzeros per row (block-diagonal law blocks), so M_C = A_C W_CC^-1 G_C^T costs
    /// O(l^2) after W_CC^-1 (`t` the scratch of [`restricted_matrix`]).
    fn restricted<'e>(
        &self,
        entry: &'e mut Option<Restricted>,
        carried: &[Slot],
        (rows, mults): (&[usize], &[usize]),
        t: &mut Vec<f64>,
    ) -> Option<&'e mut Restricted> {
        let (w, a, g) = (self.w, self.a, self.g);
        let current = (entry.as_ref()).is_some_and(|e| {
            e.generation == self.generation && e.w_cc_inv.index() == rows && e.mults == mults
        });
        if current {
            return entry.as_mut();
        }
        // the vectors of the set before are kept for this one (the basis factor's
        // with its basis forgotten)
        let (w_cc_inv, kept) = match entry.take() {
            Some(e) if e.generation == self.generation => {
                let Restricted {
                    mut w_cc_inv,
                    mults,
                    a_c,
                    g_c,
                    m_c,
                    basis,
                    ..
                } = e;
                w_cc_inv.move_to(w, rows)?;
                (w_cc_inv, Some((mults, a_c, g_c, m_c, basis)))
            }
            e => (
                PrincipalInverse::new(w, rows)?,
                e.map(|e| (e.mults, e.a_c, e.g_c, e.m_c, e.basis)),
            ),
        };
        let (mut kept_mults, mut a_c, mut g_c, mut m_c, basis) =
            kept.unwrap_or_else(|| (Vec::new(), Vec::new(), Vec::new(), Mat::zeros(0, 0), None));
        nonzeros_into(a, carried, &mut a_c);
        nonzeros_into(g, carried, &mut g_c);
        restricted_matrix(w_cc_inv.inverse(), (&a_c, &g_c), t, &mut m_c);
        kept_mults.clear();
        kept_mults.extend_from_slice(mults);
        *entry = Some(Restricted {
            generation: self.generation,
            mults: kept_mults,
            w_cc_inv,
            a_c,
            g_c,
            m_c,
            basis: basis.map(|mut f| {
                f.forget(mults.len());
                f
            }),
        });
        entry.as_mut()
    }
}

/// The final strains s = s_free - W_.C p_C of every row for p_C on C's rows `rows`,
/// into `out` (read on the rows left out, E): column by column of W_.C (W's columns
/// are contiguous), each row's sum over C's rows in their order, as row by row.
fn final_strains_into(
    w: MatRef<'_, f64>,
    s_free: &[f64],
    (rows, p_c): (&[usize], &[f64]),
    out: &mut Vec<f64>,
) {
    out.clear();
    // -0.0: the empty sum, as `Iterator::sum` starts (so -0.0 + x = x, bit for bit)
    out.resize(s_free.len(), -0.0);
    for (&j, &pj) in rows.iter().zip(p_c) {
        for (o, w_ij) in out.iter_mut().zip(column(w, j)) {
            *o += w_ij * pj;
        }
    }
    for (o, s) in out.iter_mut().zip(s_free) {
        *o = s - *o;
    }
}

/// The nonzeros of x's rows (A or G) of the multipliers of the contacts `carried`,
/// in `out`, their columns numbered in C's rows: A and G are block diagonal, so a
/// multiplier's nonzeros lie in its contact's rows.
fn nonzeros_into(x: MatRef<'_, f64>, carried: &[Slot], out: &mut Vec<Nonzeros>) {
    out.clear();
    let mut first_row = 0;
    for s in carried {
        assert!(s.rows.len() <= 2, "a contact has at most two rows of B");
        for i in s.multipliers.clone() {
            let mut row = Nonzeros {
                entries: [(0, 0.0); 2],
                len: 0,
            };
            for (c, j) in (s.rows.clone().enumerate()).filter(|&(_, j)| x[(i, j)] != 0.0) {
                row.entries[row.len] = (first_row + c, x[(i, j)]);
                row.len += 1;
            }
            out.push(row);
        }
        first_row += s.rows.len();
    }
}

/// M_C = A_C H G_C^T for H = W_CC^-1 and the nonzeros of A_C and G_C per multiplier
/// (docs/method.md section 4.8), column by column into `m_c`: t = H G_C^T e_j (in
/// `t`), then M_C e_j = A_C t. O(l k) for t and O(l^2) for M_C with one or two
/// nonzeros per row of A_C and G_C (the same sums, in the same order, as entry by
/// entry).
fn restricted_matrix(
    h: MatRef<'_, f64>,
    (a_c, g_c): (&[Nonzeros], &[Nonzeros]),
    t: &mut Vec<f64>,
    m_c: &mut Mat<f64>,
) {
    let l = a_c.len();
    t.clear();
    t.resize(h.nrows(), 0.0);
    m_c.resize_with(l, l, |_, _| 0.0);
    for (j, g_j) in g_c.iter().enumerate() {
        match *g_j.as_slice() {
            [] => t.fill(-0.0),
            [(c, u)] => {
                for (t_r, h_r) in t.iter_mut().zip(column(h, c)) {
                    *t_r = h_r * u;
                }
            }
            [(c, u), (d, v)] => {
                for ((t_r, h_r), k_r) in t.iter_mut().zip(column(h, c)).zip(column(h, d)) {
                    *t_r = h_r * u + k_r * v;
                }
            }
            _ => unreachable!("at most two nonzeros"),
        }
        let m_j = m_c.col_as_slice_mut(j);
        for (m_ij, a_i) in m_j.iter_mut().zip(a_c) {
            *m_ij = a_i.dot(t);
        }
    }
}
