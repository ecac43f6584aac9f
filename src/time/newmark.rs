//! Newmark's equations in the total (residual) form, in the order a step uses them
//! (docs/method.md section 3): the coefficients of the rule, the effective stiffness
//! K0bar, the effective load Rbar, the step that solves for the increment (the free
//! increment and the contact solve of `contact_solve.rs`), and the update of a and v
//! from it.

use super::contact_solve::{ContactSolver, Solved, StepInput};
use super::generalized_alpha::GeneralizedAlpha;
use super::operators::Pass;
use super::products::Products;
use super::scheme::Carried;
use super::State;
use crate::error::Result;
use crate::fem::assembly::{combine, SparseMatrix};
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

    /// Newmark's update of one entry (docs/method.md section 3): (v_k, a_k) from du,
    /// v_k-1 and a_k-1, a_k = du/(beta dt^2) - v_k-1/(beta dt) - (1/(2 beta) - 1) a_k-1,
    /// v_k = v_k-1 + dt ((1 - gamma) a_k-1 + gamma a_k). Linear in (du, v, a): it
    /// updates M v and M a from M du as well ([`super::products::Products::update`]).
    pub fn advance(&self, du: f64, v: f64, a: f64) -> (f64, f64) {
        let a_new = self.mass * du - self.velocity * v - self.acceleration * a;
        (v + self.velocity_increment(a, a_new), a_new)
    }

    /// v_k - v_k-1 = dt ((1 - gamma) a_k-1 + gamma a_k) (docs/method.md section 3);
    /// of M v and C v too, from M a and C a.
    pub fn velocity_increment(&self, a_old: f64, a_new: f64) -> f64 {
        let (dt, gamma) = (self.dt, self.newmark.gamma);
        dt * ((1.0 - gamma) * a_old + gamma * a_new)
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
/// step passes the vector of the step before). M's and C's terms are those of the
/// kept M v, M a, C v and C a (with a lumped M, M's diagonal times v and a): one
/// O(n) loop, no product, no allocation.
pub(super) fn residual(
    c: &Coefficients,
    products: &Products,
    (load, v, a): (&[f64], &[f64], &[f64]),
    mut rbar: Vec<f64>,
) -> Vec<f64> {
    let (c_v, c_a) = (c.velocity, c.acceleration);
    let kept = products.now();
    rbar.clear();
    match products.lumped_mass() {
        Some(m) => rbar.extend(
            (load.iter().zip(&kept.ku).zip(m).zip(v.iter().zip(a)))
                .map(|(((p, k), m), (v, a))| p - k + m * (c_v * v + c_a * a)),
        ),
        None => rbar.extend(
            (load.iter().zip(&kept.ku).zip(kept.mv.iter().zip(&kept.ma)))
                .map(|((p, k), (mv, ma))| p - k + (c_v * mv + c_a * ma)),
        ),
    }
    if products.damped() {
        let (c_cv, c_ca) = c.viscous;
        (rbar.iter_mut().zip(kept.cv.iter().zip(&kept.ca)))
            .for_each(|(r, (cv, ca))| *r += c_cv * cv + c_ca * ca);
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
    let rbar = residual(c, products, motion, rbar);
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

/// The update after the contact solve (docs/method.md section 3): a_k and v_k by
/// [`Coefficients::advance`], u_k = u_k-1 + du, in one pass.
pub(super) fn update(c: &Coefficients, state: &mut State, du: &[f64]) {
    let State { u, v, a, .. } = state;
    for (((u, v), a), d) in u.iter_mut().zip(v.iter_mut()).zip(a.iter_mut()).zip(du) {
        (*v, *a) = c.advance(*d, *v, *a);
        *u += d;
    }
}
