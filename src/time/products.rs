//! The products of the state a step keeps rather than forms (docs/method.md section
//! 4.7): K u and, with a consistent mass, M v and M a (with damping C v and C a too).
//! A step updates them from the one sparse product M du (and C du with damping) and
//! the solved system, which gives K du on the free rows without a product with K
//! ([`Products::update`]); every [`REFRESH`] steps, and after a step that changes
//! the state otherwise, they are formed from the state, which bounds the round-off
//! the updates accumulate. With them Rbar (`newmark::residual`,
//! `generalized_alpha::residual`), the energies and the work terms are O(n) loops.
//! A diagonal (lumped) M keeps its diagonal instead of M v and M a.

use super::newmark::Coefficients;
use super::{LcpRecord, State, StepReport, Work};
use crate::contact::{ContactRecord, SparseRow};
use crate::fem::assembly::{diagonal_block, mul_add, row_dot, ModelMatrix};
use crate::fem::model::Model;

/// Every this many steps the kept products are formed from the state rather than
/// updated, which bounds the round-off the updates accumulate.
pub(super) const REFRESH: usize = 64;

/// The products of one state.
#[derive(Debug, Clone, Default)]
pub(super) struct Kept {
    /// K u.
    pub ku: Vec<f64>,
    /// M v and M a; empty with a lumped M (M a also under the contact-stabilised
    /// scheme, which does not read it: [`Products::update`]).
    pub mv: Vec<f64>,
    pub ma: Vec<f64>,
    /// C v and C a; empty when C = 0 or under the contact-stabilised scheme.
    pub cv: Vec<f64>,
    pub ca: Vec<f64>,
}

/// What a step solved, from which its K du follows on the free rows:
/// K0bar du = rbar - B^T p there (docs/method.md sections 3 and 4.7).
pub(super) struct Solved<'a> {
    pub rbar: &'a [f64],
    /// The rows of B and the force per row of the solved system.
    pub rows: &'a [SparseRow],
    pub forces: &'a [f64],
}

/// The products of the current state and of the state before the last step (the
/// step's work terms difference them), and M's diagonal when M is diagonal.
#[derive(Debug, Clone)]
pub(super) struct Products {
    now: Kept,
    before: Kept,
    lumped_mass: Option<Vec<f64>>,
    damped: bool,
    /// M du, K du and C du of the last update (their previous values are never
    /// read).
    m_du: Vec<f64>,
    k_du: Vec<f64>,
    c_du: Vec<f64>,
}

impl Products {
    /// The products of `state`, formed.
    pub fn new(model: &Model, state: &State) -> Self {
        let mut products = Self {
            now: Kept::default(),
            before: Kept::default(),
            lumped_mass: diagonal_block(model.mass.as_ref(), model.n_dofs()),
            damped: !model.is_undamped(),
            m_du: Vec::new(),
            k_du: Vec::new(),
            c_du: Vec::new(),
        };
        products.form(model, state);
        products.before = products.now.clone();
        products
    }

    /// The products of the current state.
    pub fn now(&self) -> &Kept {
        &self.now
    }

    /// The products of the state before the last step.
    pub fn before(&self) -> &Kept {
        &self.before
    }

    /// M's diagonal if M is diagonal (lumped).
    pub fn lumped_mass(&self) -> Option<&[f64]> {
        self.lumped_mass.as_deref()
    }

    /// Whether C != 0 (C v and C a are kept).
    pub fn damped(&self) -> bool {
        self.damped
    }

    /// Forms the products of `state` afresh (a step that changed the state
    /// otherwise than by Newmark's update of `solved`).
    pub fn form(&mut self, model: &Model, state: &State) {
        self.form_read_by_stabilized(model, state);
        let Kept { ma, cv, ca, .. } = &mut self.now;
        if self.lumped_mass.is_none() {
            product(&model.mass, &state.a, ma);
        }
        if self.damped {
            product(&model.damping, &state.v, cv);
            product(&model.damping, &state.a, ca);
        }
    }

    /// K u and M v of `state`, formed: what the contact-stabilised step reads (its
    /// predictor's M v, its contact work and the energies; its damping work forms
    /// C du itself). M a, C v and C a are left empty.
    fn form_read_by_stabilized(&mut self, model: &Model, state: &State) {
        let Kept { ku, mv, ma, cv, ca } = &mut self.now;
        product(&model.stiffness, &state.u, ku);
        if self.lumped_mass.is_none() {
            product(&model.mass, &state.v, mv);
        }
        ma.clear();
        cv.clear();
        ca.clear();
    }

    /// v^T M v / 2 and u^T K u / 2 of the current state, in one pass: each sum
    /// keeps its own order (that of `Iterator::sum`, from -0.0), the two chains of
    /// additions side by side.
    pub fn energies(&self, state: &State) -> (f64, f64) {
        let (mut kinetic, mut strain) = (-0.0, -0.0);
        let strained = self.now.ku.iter().zip(&state.u);
        match &self.lumped_mass {
            Some(m) => {
                for ((m, v), (ku, u)) in m.iter().zip(&state.v).zip(strained) {
                    kinetic += m * v * v;
                    strain += ku * u;
                }
            }
            None => {
                for ((mv, v), (ku, u)) in self.now.mv.iter().zip(&state.v).zip(strained) {
                    kinetic += mv * v;
                    strain += ku * u;
                }
            }
        }
        (0.5 * kinetic, 0.5 * strain)
    }

    /// The report of step `step` ending in `state`, its energies from these products
    /// ([`StepReport::measure`] without the two O(nnz) quadratic forms).
    pub fn report(
        &self,
        state: &State,
        step: usize,
        contacts: Vec<ContactRecord>,
        lcp: Option<LcpRecord>,
        work: Work,
    ) -> StepReport {
        let (kinetic_energy, strain_energy) = self.energies(state);
        StepReport {
            step,
            t: state.t,
            contacts,
            lcp,
            kinetic_energy,
            strain_energy,
            work,
        }
    }

    /// The products of `state`, reached from the state of the current ones by
    /// Newmark's update with the increment `du` (docs/method.md section 4.7): the
    /// current ones become [`Self::before`]. One sparse product per step (and C du
    /// with damping), the other increment from the solved system `solved`
    /// ([`lumped_increment`], [`consistent_increments`]); M v, M a, C v and C a
    /// then follow Newmark's update itself ([`Coefficients::advance`]), which is
    /// linear in (du, v, a). Formed from `state` after the update every [`REFRESH`]
    /// steps (the step's increments stay those of the update), and instead of it when
    /// `solved` is `None` (the contact-stabilised step, whose update is not
    /// Newmark's: K u and M v only, what that step reads).
    pub fn update(
        &mut self,
        model: &Model,
        c: &Coefficients,
        step: usize,
        solved: Option<&Solved<'_>>,
        state: &State,
        du: &[f64],
    ) {
        std::mem::swap(&mut self.now, &mut self.before);
        let Some(solved) = solved else {
            self.form_read_by_stabilized(model, state);
            return;
        };
        if self.damped {
            product(&model.damping, du, &mut self.c_du);
            let (cv, ca) = (&mut self.now.cv, &mut self.now.ca);
            advance(c, &self.c_du, (&self.before.cv, &self.before.ca), (cv, ca));
        }
        let c_du = self.damped.then_some(&self.c_du[..]);
        let (now, before) = (&mut self.now, &self.before);
        let k_du = &mut self.k_du;
        match &self.lumped_mass {
            Some(m) if c_du.is_none() => lumped_increment(model, c, solved, (du, m), k_du),
            Some(_) => product(&model.stiffness, du, k_du),
            None => {
                let m_du = &mut self.m_du;
                consistent_increments(model, c, solved, (du, c_du), (m_du, k_du));
                let (mv, ma) = (&mut now.mv, &mut now.ma);
                advance(c, m_du, (&before.mv, &before.ma), (mv, ma));
            }
        }
        let ku = overwrite(&mut now.ku, before.ku.len().min(self.k_du.len()));
        for (k, (before, d)) in ku.iter_mut().zip(before.ku.iter().zip(&self.k_du)) {
            *k = before + d;
        }
        if step.is_multiple_of(REFRESH) {
            self.form(model, state);
        }
    }

    /// K du of the last update: the increment of K u without the refresh's
    /// correction, for the step's work terms.
    pub fn stiffness_increment(&self) -> &[f64] {
        &self.k_du
    }
}

/// K du with a lumped M and C = 0, from the solved system (docs/method.md section
/// 4.7): K0bar du = rbar - B^T p holds on the free rows with K0bar = c_M M + K
/// (c_M = [`Coefficients::effective_mass`]), so
/// (K du)_f = rbar_f - c_M M_ff du_f - (B^T p)_f, M du an O(n) loop; a prescribed row
/// is K's row times du. (With damping the step forms C du and K du instead: a
/// second product either way, and K du from the system loses digits when
/// omega dt is small, c_M M du dominating rbar.)
fn lumped_increment(
    model: &Model,
    c: &Coefficients,
    solved: &Solved<'_>,
    (du, m): (&[f64], &[f64]),
    k_du: &mut Vec<f64>,
) {
    let c_m = c.effective_mass();
    let nf = model.n_free();
    let free = overwrite(k_du, nf);
    let known = solved.rbar[..nf].iter().zip(&m[..nf]).zip(&du[..nf]);
    for (k, ((r, m), d)) in free.iter_mut().zip(known) {
        *k = r - c_m * m * d;
    }
    subtract_contact_forces(solved, nf, k_du);
    k_du.extend((nf..du.len()).map(|i| row_dot(model.stiffness.as_ref(), i, du)));
}

/// x_f -= (B^T p)_f of the solved system.
fn subtract_contact_forces(solved: &Solved<'_>, nf: usize, x: &mut [f64]) {
    for (row, p) in solved.rows.iter().zip(solved.forces) {
        for &(d, b) in row.iter().filter(|&&(d, _)| d < nf) {
            x[d] -= b * p;
        }
    }
}

/// K du and M du with a consistent M (docs/method.md section 4.7): K du by one
/// sparse product, and M du from the solved system K0bar du = rbar - B^T p on the
/// free rows (K0bar = c_M M + c_C C + K, c_M = [`Coefficients::effective_mass`],
/// c_C = gamma/(beta dt)),
/// (M du)_f = (rbar_f - (K du)_f - c_C (C du)_f - (B^T p)_f)/c_M; a prescribed row
/// is M's row times du. K du is the product rather than M du because K u is a sum
/// of increments whose round-off would act as a load (a net force on a free body)
/// until the next refresh, while M du enters M v and M a through Newmark's update,
/// which keeps its round-off bounded. `c_du` is C du when C != 0.
fn consistent_increments(
    model: &Model,
    c: &Coefficients,
    solved: &Solved<'_>,
    (du, c_du): (&[f64], Option<&[f64]>),
    (m_du, k_du): (&mut Vec<f64>, &mut Vec<f64>),
) {
    let (c_m, c_c) = (c.effective_mass(), c.damping);
    let nf = model.n_free();
    product(&model.stiffness, du, k_du);
    let free = overwrite(m_du, nf);
    let known = solved.rbar[..nf].iter().zip(&k_du[..nf]);
    match c_du {
        None => {
            for (m, (r, k)) in free.iter_mut().zip(known) {
                *m = r - k;
            }
        }
        Some(c_du) => {
            for ((m, (r, k)), cd) in free.iter_mut().zip(known).zip(&c_du[..nf]) {
                *m = r - k - c_c * cd;
            }
        }
    }
    subtract_contact_forces(solved, nf, m_du);
    m_du.iter_mut().for_each(|x| *x /= c_m);
    m_du.extend((nf..du.len()).map(|i| row_dot(model.mass.as_ref(), i, du)));
}

/// y = A x, into `y` (its previous entries dropped).
fn product(a: &ModelMatrix, x: &[f64], y: &mut Vec<f64>) {
    y.clear();
    y.resize(x.len(), 0.0);
    mul_add(a, x, 1.0, y);
}

/// X v_k and X a_k from X du, X v_k-1 and X a_k-1 by Newmark's update
/// (docs/method.md section 3), X = M or C: the rule is linear in (du, v, a), so the
/// products follow it as the vectors do.
fn advance(
    c: &Coefficients,
    x_du: &[f64],
    (xv0, xa0): (&[f64], &[f64]),
    (xv, xa): (&mut Vec<f64>, &mut Vec<f64>),
) {
    let n = x_du.len().min(xv0.len()).min(xa0.len());
    let (xv, xa) = (overwrite(xv, n), overwrite(xa, n));
    let old = x_du.iter().zip(xv0).zip(xa0);
    for ((v, a), ((d, v0), a0)) in xv.iter_mut().zip(xa.iter_mut()).zip(old) {
        (*v, *a) = c.advance(*d, *v0, *a0);
    }
}

/// `x` sized to `n` for every entry to be written: the kept length of the last
/// step needs no pass of stores (and a pushed entry no length update, so the
/// loops that write it vectorise).
fn overwrite(x: &mut Vec<f64>, n: usize) -> &mut [f64] {
    x.resize(n, 0.0);
    x
}
