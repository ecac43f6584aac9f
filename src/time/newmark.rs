//! Newmark's equations in the total (residual) form, in the order a step uses them
//! (docs/method.md section 3): the coefficients of the rule, the effective stiffness
//! K0bar, the effective load Rbar, the step that solves for the increment (the free
//! increment and the contact solve of `contact_solve.rs`), and the update of a and v
//! from it.

use super::contact_solve::{ContactSolver, Solved, StepInput};
use super::generalized_alpha::GeneralizedAlpha;
use super::operators::Pass;
use super::scheme::Carried;
use super::{LcpRecord, State, StepReport, Work};
use crate::contact::{ContactRecord, SparseRow};
use crate::error::Result;
use crate::fem::assembly::{combine, diagonal_block, half_quadratic_form, mul_add, SparseMatrix};
use crate::fem::model::Model;
use serde::Deserialize;

/// Newmark parameters (docs/method.md section 3).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Newmark {
    pub beta: f64,
    pub gamma: f64,
}

impl Newmark {
    /// Average acceleration (trapezoidal rule): beta = 1/4, gamma = 1/2.
    pub(crate) const fn average_acceleration() -> Self {
        Self {
            beta: 0.25,
            gamma: 0.5,
        }
    }
}

impl Default for Newmark {
    fn default() -> Self {
        Self::average_acceleration()
    }
}

/// The coefficients of Newmark's rule solved for a_k (docs/method.md section 3):
/// a_k = mass du - velocity v_k-1 - acceleration a_k-1, and the damping terms of K0bar
/// and Rbar.
#[derive(Debug, Clone, Copy)]
pub(super) struct Coefficients {
    pub newmark: Newmark,
    pub dt: f64,
    /// 1/(beta dt^2), of M in K0bar and of du in a_k.
    pub mass: f64,
    /// 1/(beta dt), of v_k-1.
    pub velocity: f64,
    /// 1/(2 beta) - 1, of a_k-1.
    pub acceleration: f64,
    /// gamma/(beta dt), of C in K0bar.
    pub damping: f64,
    /// gamma/beta - 1 and dt (gamma/(2 beta) - 1), of v_k-1 and a_k-1 in C's term of
    /// Rbar.
    pub viscous: (f64, f64),
    /// The generalized-alpha weights (docs/method.md section 5.14); `None`: Newmark's
    /// balance at t_k.
    pub alpha: Option<GeneralizedAlpha>,
}

impl Coefficients {
    pub fn new(newmark: Newmark, dt: f64) -> Self {
        let Newmark { beta, gamma } = newmark;
        Self {
            newmark,
            dt,
            mass: 1.0 / (beta * dt * dt),
            velocity: 1.0 / (beta * dt),
            acceleration: 0.5 / beta - 1.0,
            damping: gamma / (beta * dt),
            viscous: (gamma / beta - 1.0, dt * (0.5 * gamma / beta - 1.0)),
            alpha: None,
        }
    }

    /// The coefficients of the generalized-alpha method: Newmark's for its beta and
    /// gamma, with its weights.
    pub fn generalized_alpha(alpha: GeneralizedAlpha, dt: f64) -> Self {
        Self {
            alpha: Some(alpha),
            ..Self::new(alpha.newmark(), dt)
        }
    }

    /// The coefficient of M in K0bar: 1/(beta dt^2), times (1 - alpha_m)/(1 - alpha_f)
    /// for generalized-alpha.
    pub fn effective_mass(&self) -> f64 {
        self.alpha
            .map_or(self.mass, |a| a.inertia_ratio() * self.mass)
    }
}

/// K0bar = M/(beta dt^2) + gamma C/(beta dt) + K (docs/method.md section 3).
pub(super) fn effective_stiffness(model: &Model, c: &Coefficients) -> SparseMatrix {
    combine(
        &[
            (&model.mass, c.mass),
            (&model.damping, c.damping),
            (&model.stiffness, 1.0),
        ],
        model.n_dofs(),
    )
}

/// The effective load of the step in total form (docs/method.md section 3),
/// Rbar = P_k - K u_k-1 + M (v_k-1/(beta dt) + (1/(2 beta) - 1) a_k-1) +
/// C ((gamma/beta - 1) v_k-1 + dt (gamma/(2 beta) - 1) a_k-1), with K u_k-1 kept in
/// `products` (section 4.7), written into `rbar` (its previous entries dropped: a
/// step passes the vector of the step before). With M diagonal and C = 0 it
/// allocates nothing; M's and C's products take a vector each.
pub(super) fn residual(
    c: &Coefficients,
    model: &Model,
    products: &Products,
    (load, v, a): (&[f64], &[f64], &[f64]),
    mut rbar: Vec<f64>,
) -> Vec<f64> {
    let n = model.n_dofs();
    let (c_v, c_a) = (c.velocity, c.acceleration);
    let ku = &products.ku;
    rbar.clear();
    match &products.lumped_mass {
        Some(m) => rbar.extend(
            (load.iter().zip(ku).zip(m).zip(v.iter().zip(a)))
                .map(|(((p, k), m), (v, a))| p - k + m * (c_v * v + c_a * a)),
        ),
        None => {
            rbar.extend((0..n).map(|i| load[i] - ku[i]));
            let inertia: Vec<f64> = (0..n).map(|i| c_v * v[i] + c_a * a[i]).collect();
            mul_add(model.mass.as_ref(), &inertia, 1.0, &mut rbar);
        }
    }
    if !model.is_undamped() {
        let (c_cv, c_ca) = c.viscous;
        let viscous: Vec<f64> = (0..n).map(|i| c_cv * v[i] + c_ca * a[i]).collect();
        mul_add(model.damping.as_ref(), &viscous, 1.0, &mut rbar);
    }
    rbar
}

/// One Newmark step (docs/method.md sections 3 and 4.6): Rbar (formed in the vector
/// `rbar`, which the step carries back), the free increment, the contact solve, the
/// update.
pub(super) fn step(
    c: &Coefficients,
    products: &Products,
    solver: &mut ContactSolver,
    state: &mut State,
    input: &StepInput<'_>,
    (du, rbar): (&mut [f64], Vec<f64>),
) -> Result<Solved> {
    let motion = (input.load, &state.v[..], &state.a[..]);
    let rbar = residual(c, input.model, products, motion, rbar);
    advance(c, solver, state, input, du, rbar)
}

/// The rest of a step from its Rbar (Newmark's or generalized-alpha's): the free
/// increment, the contact solve, the update (docs/method.md section 4.6).
pub(super) fn advance(
    c: &Coefficients,
    solver: &mut ContactSolver,
    state: &mut State,
    input: &StepInput<'_>,
    du: &mut [f64],
    rbar: Vec<f64>,
) -> Result<Solved> {
    let free = solver.free_increment(Pass::Step, &rbar, du);
    let (records, lcp) = solver.solve(Pass::Step, input, free, du)?;
    update(c, state, du);
    Ok(Solved {
        records,
        lcp,
        carried: Carried::Rbar(rbar),
    })
}

/// The update after the contact solve (docs/method.md section 3):
/// a_k = du/(beta dt^2) - v_k-1/(beta dt) - (1/(2 beta) - 1) a_k-1,
/// v_k = v_k-1 + dt ((1 - gamma) a_k-1 + gamma a_k), u_k = u_k-1 + du.
pub(super) fn update(c: &Coefficients, state: &mut State, du: &[f64]) {
    let (dt, gamma) = (c.dt, c.newmark.gamma);
    let State { u, v, a, .. } = state;
    for ((v, a), d) in v.iter_mut().zip(a.iter_mut()).zip(du) {
        let a_new = c.mass * d - c.velocity * *v - c.acceleration * *a;
        *v += dt * ((1.0 - gamma) * *a + gamma * a_new);
        *a = a_new;
    }
    for (u, d) in u.iter_mut().zip(du) {
        *u += d;
    }
}

/// Every this many steps K u is recomputed from u rather than updated by K du, which
/// bounds the round-off the updates accumulate.
const KU_REFRESH: usize = 64;

/// The products a step keeps rather than forms: K u of the current state (the
/// residual's and the strain energy's) and M's diagonal when M is diagonal (lumped),
/// with which M x and x^T M x are O(n) loops (docs/method.md section 4.7).
#[derive(Debug, Clone)]
pub(super) struct Products {
    pub(crate) ku: Vec<f64>,
    pub(crate) lumped_mass: Option<Vec<f64>>,
}

impl Products {
    pub fn new(model: &Model, u: &[f64]) -> Self {
        let mut ku = vec![0.0; model.n_dofs()];
        mul_add(model.stiffness.as_ref(), u, 1.0, &mut ku);
        Self {
            ku,
            lumped_mass: diagonal_block(model.mass.as_ref(), model.n_dofs()),
        }
    }

    /// v^T M v / 2.
    pub fn kinetic_energy(&self, model: &Model, v: &[f64]) -> f64 {
        match &self.lumped_mass {
            Some(m) => 0.5 * (m.iter().zip(v)).map(|(m, v)| m * v * v).sum::<f64>(),
            None => half_quadratic_form(model.mass.as_ref(), v),
        }
    }

    /// u^T K u / 2 of the state whose K u is kept.
    pub fn strain_energy(&self, u: &[f64]) -> f64 {
        0.5 * super::work::dot(&self.ku, u)
    }

    /// The report of step `step` ending in `state`, its energies from these products
    /// ([`StepReport::measure`] without the two O(nnz) quadratic forms).
    pub fn report(
        &self,
        model: &Model,
        state: &State,
        step: usize,
        contacts: Vec<ContactRecord>,
        lcp: Option<LcpRecord>,
        work: Work,
    ) -> StepReport {
        StepReport {
            step,
            t: state.t,
            contacts,
            lcp,
            kinetic_energy: self.kinetic_energy(model, &state.v),
            strain_energy: self.strain_energy(&state.u),
            work,
        }
    }

    /// K u of the updated state `u`. With M diagonal and C = 0, a Newmark step's K du
    /// needs no O(nnz K) product (docs/method.md section 4.7): the solved system
    /// K0bar du = rbar - B^T p holds on the free rows with K0bar = c_M M + K
    /// (c_M = [`Coefficients::effective_mass`], 1/(beta dt^2) for Newmark), so
    /// (K du)_f = rbar_f - (B^T p)_f - c_M M_ff du_f; a prescribed row is
    /// K's column times du (K is symmetric). Otherwise (`rbar` is `None` for the
    /// contact-stabilised step), and every [`KU_REFRESH`] steps, K u is formed from u.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        model: &Model,
        c: &Coefficients,
        step: usize,
        rbar: Option<&[f64]>,
        u: &[f64],
        du: &[f64],
        contact: (&[SparseRow], &[ContactRecord]),
    ) {
        let k = model.stiffness.as_ref();
        let (Some(m), Some(rbar), true, false) = (
            &self.lumped_mass,
            rbar,
            model.is_undamped(),
            step.is_multiple_of(KU_REFRESH),
        ) else {
            self.ku.fill(0.0);
            mul_add(k, u, 1.0, &mut self.ku);
            return;
        };
        let c_m = c.effective_mass();
        let nf = model.n_free();
        let (col_ptr, row_idx, val) = (k.symbolic().col_ptr(), k.symbolic().row_idx(), k.val());
        let (free, prescribed) = self.ku.split_at_mut(nf);
        for (((ku, r), m), d) in free.iter_mut().zip(rbar).zip(m).zip(du) {
            *ku += r - c_m * m * d;
        }
        for (i, ku) in (nf..).zip(prescribed) {
            let range = col_ptr[i]..col_ptr[i + 1];
            *ku += (row_idx[range.clone()].iter().zip(&val[range]))
                .map(|(&j, &v)| v * du[j])
                .sum::<f64>();
        }
        let (rows, records) = contact;
        let forces = model.contacts.row_forces(records);
        for (row, p) in rows.iter().zip(forces) {
            for &(d, b) in row.iter().filter(|&&(d, _)| d < nf) {
                self.ku[d] -= b * p;
            }
        }
    }
}
