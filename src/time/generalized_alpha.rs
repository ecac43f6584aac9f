//! The generalized-alpha method (Chung and Hulbert 1993) in the total (residual) form
//! with the PQP contact solve of Newmark (docs/method.md section 5.14): the balance
//! M a_(n+1-alpha_m) + C v_(n+1-alpha_f) + K u_(n+1-alpha_f) = P_(n+1-alpha_f) -
//! B^T p_(n+1-alpha_f), x_(n+1-alpha) = (1 - alpha) x_n+1 + alpha x_n, with Newmark's
//! rule for u and v. Divided by 1 - alpha_f it is K0bar du = Rbar - B^T p_n+1: the
//! same condensed LCP as Newmark on a K0bar whose mass term is scaled by
//! (1 - alpha_m)/(1 - alpha_f), and the previous force alpha_f/(1 - alpha_f) p_n in
//! Rbar. The Newmark update of a and v (`newmark::update`) is unchanged.

use super::contact_solve::{ContactSolver, Solved, StepInput};
use super::newmark::{advance, Coefficients, Newmark};
use super::products::Products;
use super::State;
use crate::contact::SparseRow;
use crate::error::{Error, Result};
use crate::fem::assembly::{combine, SparseMatrix};
use crate::fem::model::Model;

/// The generalized-alpha parameters: the weights alpha_m (inertia) and alpha_f
/// (damping, stiffness, loads and contact) and Newmark's beta and gamma derived from
/// them for second order and maximal high-frequency dissipation (docs/method.md
/// section 5.14).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralizedAlpha {
    pub alpha_m: f64,
    pub alpha_f: f64,
    pub beta: f64,
    pub gamma: f64,
}

impl GeneralizedAlpha {
    /// Chung and Hulbert's parameters for the spectral radius `rho_inf` in [0, 1] at
    /// omega dt -> infinity: alpha_m = (2 rho - 1)/(rho + 1), alpha_f = rho/(rho + 1).
    /// rho_inf = 1 is the trapezoidal rule (no dissipation), rho_inf = 0 annihilates the
    /// highest frequencies in one step.
    pub fn from_spectral_radius(rho_inf: f64) -> Result<Self> {
        if !(0.0..=1.0).contains(&rho_inf) {
            return Err(Error::Model(format!(
                "the generalized-alpha spectral radius rho_inf must be in [0, 1] (got {rho_inf})"
            )));
        }
        Self::from_alphas(
            (2.0 * rho_inf - 1.0) / (rho_inf + 1.0),
            rho_inf / (rho_inf + 1.0),
        )
    }

    /// Explicit weights, with gamma = 1/2 - alpha_m + alpha_f (second order) and
    /// beta = (1 - alpha_m + alpha_f)^2 / 4. Unconditionally stable for
    /// alpha_m <= alpha_f <= 1/2, which is required.
    pub fn from_alphas(alpha_m: f64, alpha_f: f64) -> Result<Self> {
        if !(alpha_m.is_finite() && alpha_f.is_finite() && alpha_m <= alpha_f && alpha_f <= 0.5) {
            return Err(Error::Model(format!(
                "the generalized-alpha weights must satisfy alpha_m <= alpha_f <= 1/2 for unconditional stability (got alpha_m = {alpha_m}, alpha_f = {alpha_f})"
            )));
        }
        let gamma = 0.5 - alpha_m + alpha_f;
        Ok(Self {
            alpha_m,
            alpha_f,
            beta: 0.25 * (1.0 - alpha_m + alpha_f).powi(2),
            gamma,
        })
    }

    /// The Newmark rule the method uses for u and v.
    pub fn newmark(self) -> Newmark {
        Newmark {
            beta: self.beta,
            gamma: self.gamma,
        }
    }

    /// (1 - alpha_m)/(1 - alpha_f): the factor of M's term in K0bar.
    pub(super) fn inertia_ratio(self) -> f64 {
        (1.0 - self.alpha_m) / (1.0 - self.alpha_f)
    }

    /// alpha_f/(1 - alpha_f): the weight of the state at t_n (K u_n, C v_n, P_n, p_n)
    /// once the balance is divided by 1 - alpha_f.
    fn previous_weight(self) -> f64 {
        self.alpha_f / (1.0 - self.alpha_f)
    }
}

/// K0bar = (1 - alpha_m)/((1 - alpha_f) beta dt^2) M + gamma/(beta dt) C + K
/// (docs/method.md section 5.14).
pub(super) fn effective_stiffness(
    model: &Model,
    c: &Coefficients,
    alpha: GeneralizedAlpha,
) -> SparseMatrix {
    combine(
        &[
            (&model.mass, alpha.inertia_ratio() * c.mass),
            (&model.damping, c.damping),
            (&model.stiffness, 1.0),
        ],
        model.n_dofs(),
    )
}

/// The effective load in total form (docs/method.md section 5.14), the balance at
/// t_(n+1-alpha_f) divided by 1 - alpha_f with a_n+1, v_n+1 in terms of du:
/// Rbar = P_n+1 + s P_n - (1 + s) K u_n - s B^T p_n +
/// M (r v_n/(beta dt) + (r (1/(2 beta) - 1) - alpha_m/(1 - alpha_f)) a_n) +
/// C ((gamma/beta - 1 - s) v_n + dt (gamma/(2 beta) - 1) a_n), with
/// r = (1 - alpha_m)/(1 - alpha_f), s = alpha_f/(1 - alpha_f), the kept K u_n, M v_n,
/// M a_n, C v_n, C a_n of `products` (section 4.7) and p_n per row of `rows` in
/// `input.previous_forces`.
pub(super) fn residual(
    c: &Coefficients,
    alpha: GeneralizedAlpha,
    products: &Products,
    input: &StepInput<'_>,
    rows: &[SparseRow],
    state: &State,
) -> Vec<f64> {
    let (r, s) = (alpha.inertia_ratio(), alpha.previous_weight());
    let (v, a) = (&state.v, &state.a);
    let (c_v, c_a) = (
        r * c.velocity,
        r * c.acceleration - alpha.alpha_m / (1.0 - alpha.alpha_f),
    );
    let kept = products.now();
    let mut rbar: Vec<f64> = (input.load.iter().zip(input.previous_load).zip(&kept.ku))
        .map(|((p, p0), ku)| p + s * p0 - (1.0 + s) * ku)
        .collect();
    match products.lumped_mass() {
        Some(m) => (rbar.iter_mut().zip(m).zip(v.iter().zip(a)))
            .for_each(|((x, m), (v, a))| *x += m * (c_v * v + c_a * a)),
        None => (rbar.iter_mut().zip(kept.mv.iter().zip(&kept.ma)))
            .for_each(|(x, (mv, ma))| *x += c_v * mv + c_a * ma),
    }
    if products.damped() {
        let (c_cv, c_ca) = (c.viscous.0 - s, c.viscous.1);
        (rbar.iter_mut().zip(kept.cv.iter().zip(&kept.ca)))
            .for_each(|(x, (cv, ca))| *x += c_cv * cv + c_ca * ca);
    }
    if s != 0.0 {
        for (row, p) in rows.iter().zip(input.previous_forces) {
            for &(d, b) in row {
                rbar[d] -= s * b * p;
            }
        }
    }
    rbar
}

/// One generalized-alpha step (docs/method.md sections 4.6 and 5.14): Rbar, the free
/// increment, the contact solve for p_n+1 (no penetration at t_n+1), the Newmark
/// update.
pub(super) fn step(
    c: &Coefficients,
    alpha: GeneralizedAlpha,
    products: &Products,
    solver: &mut ContactSolver,
    state: &mut State,
    input: &StepInput<'_>,
    du: &mut [f64],
) -> Result<Solved> {
    let rows = solver.ops.operator.rows();
    let rbar = residual(c, alpha, products, input, rows, state);
    advance(c, solver, state, input, du, rbar)
}

/// One step's states at t_n and t_n+1, as the algorithmic dissipation needs them.
pub(super) struct StepStates<'a> {
    pub du: &'a [f64],
    pub v: (&'a [f64], &'a [f64]),
    /// a_n and a_n+1, read with a lumped M only (a consistent one has M a kept).
    pub a: (&'a [f64], &'a [f64]),
    pub load: (&'a [f64], &'a [f64]),
    /// p_n and p_n+1 per row of `rows`.
    pub forces: (&'a [f64], &'a [f64]),
}

/// The energy the scheme removes in one step beyond the trapezoidal work terms of
/// [`super::Work::add_step`] (docs/method.md section 5.14): from du^T times the
/// balance at t_(n+1-alpha_f),
/// D = du^T M a_(n+1-alpha_m) - v_mid^T M dv +
/// (1/2 - alpha_f) (du^T K du + du^T C dv - du_f^T dP_f + (B du)^T dp),
/// so that kinetic + strain - initial = external - viscous + contact - D exactly; zero
/// for rho_inf = 1. From the kept products of t_n and t_n+1 (`products`, updated for
/// the step; section 4.7) and the step's K du, with M dv and C dv by Newmark's rule
/// from M a and C a: one O(n) loop ([`Sums`]), no product.
pub(super) fn algorithmic_dissipation(
    model: &Model,
    c: &Coefficients,
    alpha: GeneralizedAlpha,
    rows: &[SparseRow],
    s: &StepStates<'_>,
    products: &Products,
) -> f64 {
    let nf = model.n_free();
    let du = s.du;
    let ((v0, v1), (a0, a1)) = (s.v, s.a);
    let (now, before) = (products.now(), products.before());
    let am = alpha.alpha_m;
    let n = du.len();
    let (k_du, load) = (
        &products.stiffness_increment()[..n],
        (&s.load.0[..nf], &s.load.1[..nf]),
    );
    // the inertia term du_i (M a_(n+1-alpha_m))_i - v_mid,i (M dv)_i at each dof
    let mut sums = Sums::new(load);
    match products.lumped_mass() {
        Some(m) => {
            for i in 0..n {
                let m_a = m[i] * ((1.0 - am) * a1[i] + am * a0[i]);
                let m_dv = m[i] * (v1[i] - v0[i]);
                sums.add(
                    i,
                    du[i] * m_a - 0.5 * (v0[i] + v1[i]) * m_dv,
                    du[i],
                    k_du[i],
                );
            }
        }
        None => {
            for i in 0..n {
                let m_a = (1.0 - am) * now.ma[i] + am * before.ma[i];
                let m_dv = c.velocity_increment(before.ma[i], now.ma[i]);
                sums.add(
                    i,
                    du[i] * m_a - 0.5 * (v0[i] + v1[i]) * m_dv,
                    du[i],
                    k_du[i],
                );
            }
        }
    }
    let weight = 0.5 - alpha.alpha_f;
    if weight == 0.0 {
        return sums.inertia;
    }
    let mut stiffness = sums.stiffness;
    if products.damped() {
        stiffness += (du.iter().zip(now.ca.iter().zip(&before.ca)))
            .map(|(d, (a1, a0))| d * c.velocity_increment(*a0, *a1))
            .sum::<f64>();
    }
    let (p0, p1) = s.forces;
    let contact: f64 = (rows.iter().zip(p1.iter().zip(p0.iter())))
        .map(|(row, (p1, p0))| row.iter().map(|&(i, b)| b * du[i]).sum::<f64>() * (p1 - p0))
        .sum();
    sums.inertia + weight * (stiffness - sums.load_change + contact)
}

/// The O(n) sums of [`algorithmic_dissipation`] but the viscous one, formed side by
/// side in one pass: each keeps its own order of additions (that of
/// `Iterator::sum`, from -0.0), so their chains of dependent additions overlap
/// instead of following one another.
struct Sums<'a> {
    /// sum of the inertia terms.
    inertia: f64,
    /// du^T K du.
    stiffness: f64,
    /// du_f^T (P_1 - P_0)_f.
    load_change: f64,
    /// (P_0, P_1) on the free dofs.
    load: (&'a [f64], &'a [f64]),
}

impl<'a> Sums<'a> {
    fn new(load: (&'a [f64], &'a [f64])) -> Self {
        Sums {
            inertia: -0.0,
            stiffness: -0.0,
            load_change: -0.0,
            load,
        }
    }

    /// Adds dof `i`'s terms: its inertia term, du_i (K du)_i and, if it is free,
    /// du_i (P_1 - P_0)_i.
    #[inline(always)]
    fn add(&mut self, i: usize, inertia: f64, du: f64, k_du: f64) {
        self.inertia += inertia;
        self.stiffness += du * k_du;
        if let (Some(p0), Some(p1)) = (self.load.0.get(i), self.load.1.get(i)) {
            self.load_change += du * (p1 - p0);
        }
    }
}
