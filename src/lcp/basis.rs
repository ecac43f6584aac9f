//! The LCP solution of a given complementary basis (docs/method.md section 4.8): the
//! warm start of the contact LCP from the previous step's basis, and block principal
//! pivoting from it when the contact set or the stick/slip pattern changed.
//!
//! A basis J (z_J basic) costs the inverse H = M_JJ^-1 of its block. The exchanges
//! change J by a few variables at a time, so H is carried from basis to basis
//! ([`BasisFactor`]) by the bordering formulas of a non-symmetric principal block,
//! O(|J|^2 r) for r variables leaving or entering instead of O(|J|^3) afresh:
//!
//! - leave (J = K + R): M_KK^-1 = H_KK - H_KR H_RR^-1 H_RK;
//! - enter N: with u = H M_KN, v^T = M_NK H and the Schur complement
//!   S = M_NN - M_NK u, the inverse of the bordered block is
//!   [[H + u S^-1 v^T, -u S^-1], [-S^-1 v^T, S^-1]].
//!
//! Each basic point is refined once against M_JJ (z_J += H (-q_J - M_JJ z_J)), so
//! the rounding the updates add to H does not reach the solution, and H is computed
//! afresh when the variables exchanged since the last fresh H reach |J|.

use super::{residual_of, row_sum_norm_in, LcpSolution, LcpStatus};
use crate::linalg::dense::{column, gather, times_into};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, inverse};
use faer::linalg::solvers::DenseSolveCore;
use faer::perm::PermRef;
use faer::{Mat, MatRef};
use std::mem;

/// The inverse of M_JJ for one basis J, carried to the next basis tried on the same
/// M (bordered, module documentation) and kept for the next right-hand side (a step
/// whose contact set and stick/slip pattern did not change: O(|J|^2) work).
#[derive(Clone)]
pub struct BasisFactor {
    /// The basis held, one flag per variable.
    basic: Vec<bool>,
    /// J, in the order of H's rows (not sorted: entering variables are appended).
    index: Vec<usize>,
    /// H = M_JJ^-1.
    h: Mat<f64>,
    /// Variables exchanged since H was computed afresh.
    updated: usize,
    /// The position of each variable in `index` (`usize::MAX` off J), and scratch.
    position: Vec<usize>,
    rhs: Vec<f64>,
    z: Vec<f64>,
    w: Vec<f64>,
    /// |M|_inf of the M this factor belongs to (`None` until the first solution is
    /// checked; `Some(None)` if M has a non-finite entry): a step whose contact set
    /// did not change checks its solution against the same M as the step before.
    m_norm: Option<Option<f64>>,
    /// Scratch of [`Self::solve`] and [`Self::residual`]: z_J, the refinement's
    /// residual and correction, M z (and M's row sums).
    z_j: Vec<f64>,
    refine: Vec<f64>,
    dz: Vec<f64>,
    mz: Vec<f64>,
    /// M z of the last basic point, over J's columns in the order of `index` (the
    /// sums of its w off J), which [`accept`] reads where they are its own.
    mz_j: Vec<f64>,
    /// The workspace of a fresh H ([`LuInverse`]), the next basis of the exchanges,
    /// the variables leaving and entering J on the way to it ([`Self::changes`]),
    /// and z and w of the last solution returned, handed back by [`Self::recycle`]
    /// for the next one: a step whose basis is unchanged or computed afresh allocates
    /// none of them.
    lu: LuInverse,
    next: Vec<bool>,
    leaving: Vec<usize>,
    entering: Vec<usize>,
    spare_z: Vec<f64>,
    spare_w: Vec<f64>,
}

/// M_JJ^-1 by the calls of faer's `partial_piv_lu().inverse()` (the LU with partial
/// pivoting in place, its factors split as faer splits them, then the inverse from
/// them: the same operations, so the same bits), in matrices, permutations and a
/// stack kept from the inverse before.
struct LuInverse {
    lu: Mat<f64>,
    l: Mat<f64>,
    u: Mat<f64>,
    forward: Vec<usize>,
    backward: Vec<usize>,
    stack: Option<MemBuffer>,
}

impl Default for LuInverse {
    fn default() -> Self {
        LuInverse {
            lu: Mat::zeros(0, 0),
            l: Mat::zeros(0, 0),
            u: Mat::zeros(0, 0),
            forward: Vec::new(),
            backward: Vec::new(),
            stack: None,
        }
    }
}

/// A clone starts with empty buffers (they hold nothing between two inverses).
impl Clone for LuInverse {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl LuInverse {
    /// `h` = M_JJ^-1 for J = `index` (`h` resized to |J| x |J|).
    fn invert(&mut self, m: MatRef<'_, f64>, index: &[usize], h: &mut Mat<f64>) {
        let par = faer::get_global_parallelism();
        let k = index.len();
        let zero = |_, _| 0.0;
        for x in [&mut self.lu, &mut self.l, &mut self.u, &mut *h] {
            x.resize_with(k, k, zero);
        }
        for (b, &j) in index.iter().enumerate() {
            let m_j = m.col(j);
            for (x, &i) in self.lu.col_as_slice_mut(b).iter_mut().zip(index) {
                *x = m_j[i];
            }
        }
        self.forward.resize(k, 0);
        self.backward.resize(k, 0);
        let need = factor::lu_in_place_scratch::<usize, f64>(k, k, par, Default::default())
            .or(inverse::inverse_scratch::<usize, f64>(k, par));
        let stack = self.stack.get_or_insert_with(|| MemBuffer::new(need));
        if !MemStack::new(stack).can_hold(need) {
            *stack = MemBuffer::new(need);
        }
        factor::lu_in_place(
            self.lu.as_mut(),
            &mut self.forward,
            &mut self.backward,
            par,
            MemStack::new(stack),
            Default::default(),
        );
        // L unit lower and U upper, zero elsewhere (faer's split of the factors)
        for j in 0..k {
            let lu_j = self.lu.col_as_slice(j);
            let (l_j, u_j) = (self.l.col_as_slice_mut(j), self.u.col_as_slice_mut(j));
            l_j[..j].fill(0.0);
            l_j[j] = 1.0;
            l_j[j + 1..].copy_from_slice(&lu_j[j + 1..]);
            u_j[..=j].copy_from_slice(&lu_j[..=j]);
            u_j[j + 1..].fill(0.0);
            h.col_as_slice_mut(j).fill(0.0);
        }
        let perm = PermRef::new_checked(&self.forward, &self.backward, k);
        inverse::inverse(
            h.as_mut(),
            self.l.as_ref(),
            self.u.as_ref(),
            perm,
            par,
            MemStack::new(stack),
        );
    }
}

/// The exchanges of Judice and Pires' safeguard: block exchanges go on while the
/// number of infeasible variables falls, or for this many more bases; then single
/// exchanges (Murty's least-index rule, here the largest index) until it falls.
const SAFEGUARD_TRIES: usize = 3;

/// The Schur complement of a variable entering a basis, relative to the larger of
/// the two terms it is the difference of, below which its column counts as
/// dependent on the basis' ([`solve_by_dependent_exchanges`]): equal rows of W give
/// about 1e-16; the reaction form takes rows dependent to 1e-8 of W's diagonal
/// (`DEPENDENT_ROWS` of src/contact/condense.rs), whose complements are larger than
/// this and enter.
const DEPENDENT_PIVOT: f64 = 1e-10;

/// Relative rounding of a basic point's entries (of z_J = -M_JJ^-1 q_J and of w
/// = M z + q): a degenerate variable, zero in exact arithmetic, comes out as about
/// 1e-15 |q| of either sign; read as negative, it is exchanged back and forth for
/// ever (seen in the punch).
const SIGN_TOL: f64 = 1e3 * f64::EPSILON;

/// Solves w = M z + q on the complementary basis with z_J basic for J = {j :
/// `basic[j]`} and w basic elsewhere: M_JJ z_J = -q_J, z = 0 off J, w = M z + q off
/// J and w_J = 0. Returns the solution (0 pivots) if z >= 0 and w >= 0 exactly and
/// both its [`complementarity_residual`](crate::lcp::complementarity_residual) and the error of M_JJ z_J = -q_J relative
/// to max(1, |q|_inf) are at most [`super::Lemke::ACCEPT_RESIDUAL`], else `None`
/// (the basis is not that of a solution for this q). The second test rejects
/// numerically singular M_JJ (as when lambda_1 and lambda_2 of one contact are
/// both basic, whose columns are opposite): their huge z would pass the first,
/// whose scale grows with |z|.
///
/// # Panics
/// If M is not n x n with n = `q.len()` = `basic.len()`.
pub fn solve_on_basis(m: MatRef<'_, f64>, q: &[f64], basic: &[bool]) -> Option<LcpSolution> {
    let mut factor = None;
    basic_point(m, q, basic, &mut factor, Singular::Refuse);
    let f = factor.as_mut().expect("just computed");
    accept(m, q, f, q_scale(q))
}

/// Block principal pivoting from the basis `basic` (Judice and Pires 1994): solves on
/// the basis ([`solve_on_basis`]); while some basic z_j < 0 or nonbasic w_i < 0,
/// exchanges all of them at once (z_j leaves, z_i enters) as long as their number
/// falls (or `SAFEGUARD_TRIES` bases more), else only the one of largest index,
/// and solves again, on at most `bases` bases in all. On a P-matrix this ends at
/// the solution (Judice and Pires); the friction LCP's M is not one, so the caller
/// falls back to Lemke on `None` (no basis tried was that of a solution, or one
/// with the right signs was rejected as numerically singular). `factor` holds
/// M_JJ^-1 of the last basis solved on this M: the first basis starts from it
/// (bordered, module documentation), and it holds the last basis tried on return.
///
/// # Panics
/// If M is not n x n with n = `q.len()` = `basic.len()`.
pub fn solve_by_exchanges(
    m: MatRef<'_, f64>,
    q: &[f64],
    basic: &[bool],
    bases: usize,
    factor: &mut Option<BasisFactor>,
) -> Option<LcpSolution> {
    solve_by_paired_exchanges(m, q, basic, bases, factor, &[])
}

/// [`solve_by_exchanges`] on an LCP whose variables i and `opposite[i]` (for
/// `opposite[i] != usize::MAX`; symmetric) have opposite columns of M, as lambda_1
/// and lambda_2 of a frictional contact (slip in either direction, docs/method.md
/// section 2): a basis with both basic is singular, so when an exchange would make
/// both basic, the one basic before leaves (the slip reverses), or if both enter,
/// the one with the smaller w_i (the more negative) enters alone. An empty
/// `opposite` pairs nothing.
///
/// # Panics
/// If M is not n x n with n = `q.len()` = `basic.len()`, or `opposite` is neither
/// empty nor of length n.
pub fn solve_by_paired_exchanges(
    m: MatRef<'_, f64>,
    q: &[f64],
    basic: &[bool],
    bases: usize,
    factor: &mut Option<BasisFactor>,
    opposite: &[usize],
) -> Option<LcpSolution> {
    exchanges(m, q, basic, (bases, Singular::Refuse), factor, opposite)
}

/// [`solve_by_paired_exchanges`] on an LCP whose M may have linearly dependent
/// columns within a basis, as the reaction form's M of a W that is only positive
/// semidefinite (docs/method.md section 5.13: the two corners of a box on a face
/// have equal tangent rows). A variable whose column is dependent on those already
/// basic (its Schur complement against M_JJ within `DEPENDENT_PIVOT` of the
/// cancellation, see [`BasisFactor`]) does not enter: it stays at zero with w_i =
/// q_i + M_iJ z_J, which is zero where the dependent rows are consistent (a
/// degenerate variable), where making both basic would give a singular M_JJ and no
/// basic point at all. Variables enter one at a time, in increasing order, so the
/// basis holds the first of a dependent set. [`BasisFactor::basis`] is the basis
/// actually held.
///
/// # Panics
/// As [`solve_by_paired_exchanges`].
pub fn solve_by_dependent_exchanges(
    m: MatRef<'_, f64>,
    q: &[f64],
    basic: &[bool],
    bases: usize,
    factor: &mut Option<BasisFactor>,
    opposite: &[usize],
) -> Option<LcpSolution> {
    exchanges(m, q, basic, (bases, Singular::Skip), factor, opposite)
}

/// How a basis with a singular block M_JJ is treated.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Singular {
    /// Its inverse is not finite, or its basic point is rejected by [`accept`]:
    /// the exchanges end ([`solve_by_paired_exchanges`]).
    Refuse,
    /// The variables whose columns are dependent on those basic before them do not
    /// enter ([`solve_by_dependent_exchanges`]).
    Skip,
}

/// The exchanges of [`solve_by_paired_exchanges`] and
/// [`solve_by_dependent_exchanges`], on at most `bases` bases.
fn exchanges(
    m: MatRef<'_, f64>,
    q: &[f64],
    basic: &[bool],
    (bases, singular): (usize, Singular),
    factor: &mut Option<BasisFactor>,
    opposite: &[usize],
) -> Option<LcpSolution> {
    // the next basis in the factor's vector when there is one for this n
    let mut next = (factor.as_mut())
        .filter(|f| f.basic.len() == q.len())
        .map(|f| mem::take(&mut f.next))
        .unwrap_or_default();
    next.clear();
    next.extend_from_slice(basic);
    let out = exchanges_from(m, q, &mut next, (bases, singular), factor, opposite);
    if let Some(f) = factor.as_mut() {
        f.next = next;
    }
    out
}

/// [`exchanges`] from the basis `next` (the vector of the next basis tried).
fn exchanges_from(
    m: MatRef<'_, f64>,
    q: &[f64],
    next: &mut [bool],
    (bases, singular): (usize, Singular),
    factor: &mut Option<BasisFactor>,
    opposite: &[usize],
) -> Option<LcpSolution> {
    let n = q.len();
    assert!(opposite.is_empty() || opposite.len() == n);
    let scale = q_scale(q);
    let tol = SIGN_TOL * scale;
    let (mut best, mut tries) = (n + 1, SAFEGUARD_TRIES);
    for _ in 0..bases {
        basic_point(m, q, next, factor, singular);
        let f = factor.as_mut().expect("just computed");
        let wrong = |i: usize| (if f.basic[i] { f.z[i] } else { f.w[i] }) < -tol;
        let infeasible = (0..n).filter(|&i| wrong(i)).count();
        if infeasible == 0 {
            return accept(m, q, f, scale);
        }
        if infeasible < best || tries > 0 {
            if infeasible < best {
                (best, tries) = (infeasible, SAFEGUARD_TRIES);
            } else {
                tries -= 1;
            }
            next.copy_from_slice(&f.basic);
            for (i, b) in next.iter_mut().enumerate() {
                if wrong(i) {
                    *b = !*b;
                }
            }
        } else {
            // not one requested but left out as dependent (Singular::Skip; the basis
            // held is the one requested otherwise): flipping it again changes nothing
            let refused = |i: usize| next[i] && !f.basic[i];
            let i = (0..n).rev().find(|&i| wrong(i) && !refused(i))?;
            next.copy_from_slice(&f.basic);
            next[i] = !next[i];
        }
        // never both of an opposite pair basic
        for (i, &o) in opposite.iter().enumerate() {
            if o != usize::MAX && i < o && next[i] && next[o] {
                let drop = match (f.basic[i], f.basic[o]) {
                    (true, false) => i,
                    (false, true) => o,
                    _ if f.w[i] <= f.w[o] => o,
                    _ => i,
                };
                next[drop] = false;
            }
        }
    }
    None
}

impl BasisFactor {
    /// The basis whose M_JJ^-1 this holds (one flag per variable, z_j basic): the
    /// last one [`solve_by_paired_exchanges`] tried.
    pub fn basis(&self) -> &[bool] {
        &self.basic
    }

    /// An empty factor for n variables (J empty, H 0 x 0).
    fn empty(n: usize) -> Self {
        BasisFactor {
            basic: vec![false; n],
            index: Vec::new(),
            h: Mat::zeros(0, 0),
            updated: 0,
            position: vec![usize::MAX; n],
            rhs: Vec::new(),
            z: vec![0.0; n],
            w: vec![0.0; n],
            m_norm: None,
            z_j: Vec::new(),
            refine: Vec::new(),
            dz: Vec::new(),
            mz: Vec::new(),
            mz_j: Vec::new(),
            lu: LuInverse::default(),
            next: Vec::new(),
            leaving: Vec::new(),
            entering: Vec::new(),
            spare_z: Vec::new(),
            spare_w: Vec::new(),
        }
    }

    /// Forgets the basis and H, for another M of n variables, keeping the vectors:
    /// the factor is then that of the empty basis, as [`Self::empty`] makes it, and
    /// the next basis solved on it is computed afresh.
    pub(crate) fn forget(&mut self, n: usize) {
        self.basic.clear();
        self.basic.resize(n, false);
        self.index.clear();
        self.h.truncate(0, 0);
        self.updated = 0;
        self.position.clear();
        self.position.resize(n, usize::MAX);
        self.z.clear();
        self.z.resize(n, 0.0);
        self.w.clear();
        self.w.resize(n, 0.0);
        self.m_norm = None;
    }

    /// Keeps z and w of a solution returned by the exchanges on this factor, for the
    /// next one's (no allocation for them then).
    pub fn recycle(&mut self, solution: LcpSolution) {
        (self.spare_z, self.spare_w) = (solution.z, solution.w);
    }

    /// H = M_JJ^-1 afresh for J = `basic` (in increasing order).
    fn fresh(&mut self, m: MatRef<'_, f64>, basic: &[bool]) {
        self.basic.copy_from_slice(basic);
        self.index.clear();
        self.index.extend((0..basic.len()).filter(|&i| basic[i]));
        self.position.fill(usize::MAX);
        for (p, &i) in self.index.iter().enumerate() {
            self.position[i] = p;
        }
        (self.lu).invert(m, &self.index, &mut self.h);
        self.updated = 0;
    }

    /// Moves H to the basis `basic`: the variables leaving J, then those entering
    /// (module documentation), or afresh when they outnumber a third of J or the
    /// variables exchanged since the last fresh H reach |J|, or when a pivot block
    /// is not finite after inversion.
    fn move_to(&mut self, m: MatRef<'_, f64>, basic: &[bool]) {
        if self.basic == basic {
            return;
        }
        let (leaving, entering, worth) = self.changes(basic);
        let updated = worth && self.exchange(m, &leaving, &entering);
        if updated {
            self.basic.copy_from_slice(basic);
            self.updated += leaving.len() + entering.len();
        }
        (self.leaving, self.entering) = (leaving, entering);
        if !updated {
            self.fresh(m, basic);
        }
    }

    /// The variables leaving J and those entering it on the way to `basic` (in the
    /// factor's vectors, taken out: the caller puts them back), and whether H is
    /// better updated than computed afresh: not if they outnumber a third of J, or
    /// if the variables exchanged since the last fresh H would reach |J|.
    fn changes(&mut self, basic: &[bool]) -> (Vec<usize>, Vec<usize>, bool) {
        let (mut leaving, mut entering) =
            (mem::take(&mut self.leaving), mem::take(&mut self.entering));
        leaving.clear();
        leaving.extend((0..basic.len()).filter(|&i| self.basic[i] && !basic[i]));
        entering.clear();
        entering.extend((0..basic.len()).filter(|&i| !self.basic[i] && basic[i]));
        let r = leaving.len() + entering.len();
        let size = self.index.len().max(basic.iter().filter(|&&b| b).count());
        let worth = 3 * r <= size && self.updated + r < size;
        (leaving, entering, worth)
    }

    /// The bordered updates of H for `leaving` and `entering` (module documentation);
    /// false (and `self` to be recomputed) if a pivot block's inverse is not finite.
    fn exchange(&mut self, m: MatRef<'_, f64>, leaving: &[usize], entering: &[usize]) -> bool {
        if !leaving.is_empty() {
            let rp: Vec<usize> = leaving.iter().map(|&i| self.position[i]).collect();
            let kept: Vec<usize> = (self.index.iter())
                .filter(|&&i| !leaving.contains(&i))
                .copied()
                .collect();
            let kp: Vec<usize> = kept.iter().map(|&i| self.position[i]).collect();
            let h = self.h.as_ref();
            let h_rr = gather(h, &rp, &rp);
            let h_rr_inv = h_rr.partial_piv_lu().inverse();
            if !finite(h_rr_inv.as_ref()) {
                return false;
            }
            let h_rk = gather(h, &rp, &kp);
            let h_kr = gather(h, &kp, &rp);
            let t = &h_rr_inv * &h_rk;
            let mut h_kk = gather(h, &kp, &kp);
            h_kk -= &h_kr * &t;
            self.h = h_kk;
            self.index = kept;
        }
        if !entering.is_empty() {
            let k = &self.index;
            let b = gather(m, k, entering);
            let c = gather(m, entering, k);
            let u = &self.h * &b;
            let vt = &c * &self.h;
            let mut s = gather(m, entering, entering);
            s -= &c * &u;
            let s_inv = s.partial_piv_lu().inverse();
            if !finite(s_inv.as_ref()) {
                return false;
            }
            let su = &u * &s_inv;
            let sv = &s_inv * &vt;
            let (nk, nn) = (k.len(), entering.len());
            let mut h_kk = self.h.clone();
            h_kk += &su * &vt;
            self.h = Mat::from_fn(nk + nn, nk + nn, |a, b| match (a < nk, b < nk) {
                (true, true) => h_kk[(a, b)],
                (true, false) => -su[(a, b - nk)],
                (false, true) => -sv[(a - nk, b)],
                (false, false) => s_inv[(a - nk, b - nk)],
            });
            self.index.extend_from_slice(entering);
        }
        self.position.fill(usize::MAX);
        for (p, &i) in self.index.iter().enumerate() {
            self.position[i] = p;
        }
        finite(self.h.as_ref())
    }

    /// [`Self::move_to`] for [`Singular::Skip`]: the variables leaving J by the
    /// block formula, then those entering one at a time ([`Self::enter`]), or afresh
    /// ([`Self::fresh_skipping`]) by the same rules as [`Self::move_to`]. The basis
    /// held may then lack some variables of `basic`.
    fn move_skipping(&mut self, m: MatRef<'_, f64>, basic: &[bool]) {
        if self.basic == basic {
            return;
        }
        let (leaving, entering, worth) = self.changes(basic);
        let updated = worth && self.exchange(m, &leaving, &[]) && {
            for &i in &leaving {
                self.basic[i] = false;
            }
            self.updated += leaving.len();
            entering.iter().all(|&i| self.enter(m, i))
        };
        (self.leaving, self.entering) = (leaving, entering);
        if !updated {
            self.fresh_skipping(m, basic);
        }
    }

    /// H afresh for [`Singular::Skip`]: from the empty basis, the variables of
    /// `basic` entered one at a time in increasing order ([`Self::enter`]).
    fn fresh_skipping(&mut self, m: MatRef<'_, f64>, basic: &[bool]) {
        self.fresh(m, &vec![false; basic.len()]);
        for i in (0..basic.len()).filter(|&i| basic[i]) {
            // a non-finite H gives a non-finite basic point, which `accept` refuses
            self.enter(m, i);
        }
        self.updated = 0;
    }

    /// Variable i enters J unless its column is dependent on J's: with u = H M_Ji,
    /// v^T = M_iJ H and the Schur complement s = M_ii - M_iJ u, it stays out when |s|
    /// <= [`DEPENDENT_PIVOT`] max(|M_ii|, |M_iJ u|) (s is then the cancellation's
    /// rounding), else H is bordered by the one-variable case of the module
    /// documentation. False if the bordered H is not finite.
    fn enter(&mut self, m: MatRef<'_, f64>, i: usize) -> bool {
        let k = &self.index;
        let b: Vec<f64> = k.iter().map(|&j| m[(j, i)]).collect();
        let c: Vec<f64> = k.iter().map(|&j| m[(i, j)]).collect();
        let mut u = Vec::with_capacity(k.len());
        times_into(self.h.as_ref(), &b, &mut u);
        // v = H^T c, entry by entry in the order of H's rows
        let v: Vec<f64> = (0..k.len())
            .map(|col| {
                (column(self.h.as_ref(), col).iter().zip(&c))
                    .map(|(h, c)| h * c)
                    .sum()
            })
            .collect();
        let cu: f64 = c.iter().zip(&u).map(|(c, u)| c * u).sum();
        let s = m[(i, i)] - cu;
        if s.abs() <= DEPENDENT_PIVOT * m[(i, i)].abs().max(cu.abs()) {
            return true;
        }
        let nk = k.len();
        let h = &self.h;
        self.h = Mat::from_fn(nk + 1, nk + 1, |a, b| match (a < nk, b < nk) {
            (true, true) => h[(a, b)] + u[a] * v[b] / s,
            (true, false) => -u[a] / s,
            (false, true) => -v[b] / s,
            (false, false) => 1.0 / s,
        });
        self.position[i] = nk;
        self.index.push(i);
        self.basic[i] = true;
        self.updated += 1;
        finite(self.h.as_ref())
    }

    /// z_J = -H q_J refined once against M_JJ, z = 0 off J; w = M z + q off J,
    /// w_J = 0 (in the factor's vectors: no allocation). M's products are formed
    /// column by column of M_.J (M's columns are contiguous), each row's sum over J
    /// in the order of `index`, as row by row.
    fn solve(&mut self, m: MatRef<'_, f64>, q: &[f64]) {
        let Self {
            basic,
            index: j,
            h,
            rhs,
            z,
            w,
            z_j,
            refine,
            dz,
            mz_j,
            ..
        } = self;
        rhs.clear();
        rhs.extend(j.iter().map(|&i| -q[i]));
        z.fill(0.0);
        // z_J = H rhs, then z_J += H (rhs - M_JJ z_J)
        times_into(h.as_ref(), rhs, z_j);
        for (a, &i) in j.iter().enumerate() {
            z[i] = z_j[a];
        }
        // -0.0: the empty sum, as `Iterator::sum` starts (so -0.0 + x = x)
        refine.clear();
        refine.resize(j.len(), -0.0);
        for &k in j.iter() {
            let (m_k, z_k) = (column(m, k), z[k]);
            for (r, &ja) in refine.iter_mut().zip(j.iter()) {
                *r += m_k[ja] * z_k;
            }
        }
        for (r, rhs_a) in refine.iter_mut().zip(rhs.iter()) {
            *r = rhs_a - *r;
        }
        times_into(h.as_ref(), refine, dz);
        for (a, &i) in j.iter().enumerate() {
            z[i] += dz[a];
        }
        mz_j.clear();
        mz_j.resize(q.len(), -0.0);
        for &k in j.iter() {
            let (m_k, z_k) = (column(m, k), z[k]);
            for (mz_i, m_ik) in mz_j.iter_mut().zip(m_k) {
                *mz_i += m_ik * z_k;
            }
        }
        for (i, w_i) in w.iter_mut().enumerate() {
            *w_i = if basic[i] { 0.0 } else { q[i] + mz_j[i] };
        }
    }

    /// [`super::complementarity_residual`] of (z, w) with z zero off J: |M|_inf is
    /// computed once per M ([`Self::m_norm`]), and M z from the columns of J alone, in
    /// increasing order (the terms left out are products with z_j = 0, which leave
    /// the sums unchanged bit for bit), or read from the basic point's `mz_j` when z
    /// is its z (`own_z`) and J is in increasing order: those sums start from -0.0,
    /// these from 0.0, which differ only when every term is -0.0, in the sign of a
    /// zero that the residual's |w_i - (M z)_i - q_i| does not see.
    fn residual(
        &mut self,
        m: MatRef<'_, f64>,
        (q, z, w): (&[f64], &[f64], &[f64]),
        own_z: bool,
    ) -> f64 {
        let Some(m_norm) = *(self.m_norm).get_or_insert_with(|| row_sum_norm_in(m, &mut self.mz))
        else {
            return f64::INFINITY;
        };
        if own_z && self.index.is_sorted() {
            let mz_j = &self.mz_j;
            return residual_of(m_norm, q, z, w, |i| mz_j[i]);
        }
        let mz = &mut self.mz;
        mz.clear();
        mz.resize(q.len(), 0.0);
        for (k, _) in self.basic.iter().enumerate().filter(|(_, &b)| b) {
            let zk = z[k];
            for (mz_i, m_ik) in mz.iter_mut().zip(column(m, k)) {
                *mz_i += m_ik * zk;
            }
        }
        residual_of(m_norm, q, z, w, |i| mz[i])
    }
}

/// The basic point of the complementary basis `basic` in `factor` (z, w and H of
/// this basis): z_J = -M_JJ^-1 q_J, z = 0 off J, w = M z + q off J and w_J = 0;
/// H moved from the basis `factor` holds for this M, or computed afresh.
fn basic_point(
    m: MatRef<'_, f64>,
    q: &[f64],
    basic: &[bool],
    factor: &mut Option<BasisFactor>,
    singular: Singular,
) {
    let n = q.len();
    assert!(m.nrows() == n && m.ncols() == n && basic.len() == n);
    let f = match factor {
        Some(f) if f.basic.len() == n => {
            match singular {
                Singular::Refuse => f.move_to(m, basic),
                Singular::Skip => f.move_skipping(m, basic),
            }
            f
        }
        _ => {
            let f = factor.insert(BasisFactor::empty(n));
            match singular {
                Singular::Refuse => f.fresh(m, basic),
                Singular::Skip => f.fresh_skipping(m, basic),
            }
            f
        }
    };
    f.solve(m, q);
}

/// The basic point (z, w) of `f` as a solution if z >= 0, w >= 0 and both its
/// [`complementarity_residual`] and the error of M_JJ z_J = -q_J relative to
/// max(1, |q|_inf) = `q_scale` are at most [`super::Lemke::ACCEPT_RESIDUAL`]. The
/// sign test: z_j and w_i within [`SIGN_TOL`] `q_scale` below zero count as zero
/// (rounding of a degenerate variable, zero in exact arithmetic), and are returned
/// as zero. Where that leaves z_J unchanged (bit for bit), M_JJ z_J is the basic
/// point's (the same sums over J in the same order).
fn accept(m: MatRef<'_, f64>, q: &[f64], f: &mut BasisFactor, q_scale: f64) -> Option<LcpSolution> {
    let tol = SIGN_TOL * q_scale;
    if !f.z.iter().chain(&f.w).all(|&x| x >= -tol) {
        return None;
    }
    // the entries within rounding of zero are zero (degenerate variables)
    let clip = |v: &[f64], mut out: Vec<f64>| -> Vec<f64> {
        out.clear();
        out.extend(v.iter().map(|&x| x.max(0.0)));
        out
    };
    let z = clip(&f.z, mem::take(&mut f.spare_z));
    let w = clip(&f.w, mem::take(&mut f.spare_w));
    let j = &f.index;
    let own_z = j.iter().all(|&i| z[i].to_bits() == f.z[i].to_bits());
    let equation = if own_z {
        (j.iter())
            .map(|&i| (q[i] + f.mz_j[i]).abs())
            .fold(0.0_f64, f64::max)
    } else {
        (j.iter())
            .map(|&i| (q[i] + j.iter().map(|&k| m[(i, k)] * z[k]).sum::<f64>()).abs())
            .fold(0.0_f64, f64::max)
    };
    let residual = f.residual(m, (q, &z, &w), own_z);
    let accept = super::Lemke::ACCEPT_RESIDUAL;
    if residual <= accept && equation <= accept * q_scale {
        Some(LcpSolution {
            z,
            w,
            status: LcpStatus::Solved,
            pivots: 0,
            residual,
        })
    } else {
        (f.spare_z, f.spare_w) = (z, w);
        None
    }
}

/// max(1, |q|_inf): the scale of a basic point's sign test and of the error of its
/// equations ([`accept`]).
fn q_scale(q: &[f64]) -> f64 {
    q.iter().fold(1.0_f64, |acc, x| acc.max(x.abs()))
}

/// All entries finite.
fn finite(x: MatRef<'_, f64>) -> bool {
    (0..x.ncols()).all(|j| (0..x.nrows()).all(|i| x[(i, j)].is_finite()))
}

#[cfg(test)]
mod tests {
    use super::LuInverse;
    use faer::linalg::solvers::DenseSolveCore;
    use faer::Mat;

    /// [`LuInverse`] gives faer's `partial_piv_lu().inverse()` bit for bit, with its
    /// buffers reused across sizes that grow and shrink (kept matrices of another
    /// capacity, the stack of a larger inverse): dense random matrices from 1 x 1 to
    /// 48 x 48, rows scaled over six decades so that the pivoting permutes.
    #[test]
    fn lu_inverse_equals_faers_bit_for_bit() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut work = LuInverse::default();
        let mut h = Mat::zeros(0, 0);
        for k in [1, 2, 3, 7, 16, 17, 5, 48, 33, 4, 0, 12, 40, 9, 31, 2] {
            let scale: Vec<f64> = (0..k).map(|i| 10f64.powi((i % 7) as i32 - 3)).collect();
            let a = Mat::from_fn(k, k, |i, _| scale[i] * uniform());
            work.invert(a.as_ref(), &(0..k).collect::<Vec<_>>(), &mut h);
            let faer = if k == 0 {
                Mat::zeros(0, 0)
            } else {
                a.partial_piv_lu().inverse()
            };
            assert_eq!((h.nrows(), h.ncols()), (k, k));
            for j in 0..k {
                for i in 0..k {
                    assert_eq!(
                        h[(i, j)].to_bits(),
                        faer[(i, j)].to_bits(),
                        "{k}: ({i}, {j})"
                    );
                }
            }
        }
    }
}
