//! The energy bookkeeping of a step (docs/method.md section 3, energy bookkeeping):
//! the external work, the viscous dissipation and the contact work, each by the
//! trapezoidal rule over the increment (generalized-alpha adds its algorithmic
//! dissipation, `generalized_alpha.rs`, and the nonsmooth generalized-alpha scheme
//! its impact dissipation, `nonsmooth_generalized_alpha.rs`).

use super::products::Products;
use crate::contact::SparseRow;
use crate::fem::assembly::mul_add;
use crate::fem::model::Model;

/// Work and dissipation summed from t = 0, each step by the trapezoidal rule over
/// the increment du (exact energy bookkeeping for beta = 1/4, gamma = 1/2: then
/// kinetic + strain energy - initial = external - dissipated + contact).
#[derive(Debug, Clone, Copy, Default)]
pub struct Work {
    /// sum du_f^T (P_k + P_k-1)/2 over the free dofs (loads and base excitation;
    /// reactions at prescribed dofs are not included).
    pub external: f64,
    /// sum du^T C (v_k + v_k-1)/2.
    pub dissipated: f64,
    /// sum -(B du)^T (p_k + p_k-1)/2: zero for persistent contact, nonzero at the
    /// steps where a contact closes or opens.
    pub contact: f64,
    /// The generalized-alpha method's algorithmic dissipation beyond these trapezoidal
    /// terms (docs/method.md section 5.14): kinetic + strain energy - initial =
    /// external - dissipated + contact - algorithmic. Zero for the other schemes.
    pub algorithmic: f64,
    /// The kinetic energy the velocity jumps of the nonsmooth generalized-alpha scheme
    /// remove (docs/method.md section 5.15): sum -(W^T M v~ + W^T M W / 2), >= 0 for
    /// frictionless contacts and e <= 1. Then kinetic + strain - initial = external -
    /// dissipated + contact - algorithmic - impact. Zero for the other schemes.
    pub impact: f64,
}

impl Work {
    /// external - dissipated + contact - algorithmic - impact: what the energy
    /// balance says kinetic + strain energy - initial should be.
    pub fn balance(&self) -> f64 {
        self.external - self.dissipated + self.contact - self.algorithmic - self.impact
    }
}

/// One step's motion and loads, as the work terms need them.
pub(super) struct StepMotion<'a> {
    pub du: &'a [f64],
    pub velocities: Velocities<'a>,
    pub(crate) v_new: &'a [f64],
    pub load: &'a [f64],
    pub(crate) previous_load: &'a [f64],
}

/// The velocities a scheme's work terms read besides the new one.
#[derive(Clone, Copy)]
pub(super) enum Velocities<'a> {
    /// Newmark: none (C v_k-1 and C v_k are kept products).
    Newmark,
    /// The contact-stabilised scheme: v_k-1 and the projected predictor's velocity
    /// v* = d_pred/dt.
    Stabilized {
        v_old: &'a [f64],
        v_start: &'a [f64],
    },
}

impl Work {
    /// Adds this step's external work, dissipation and contact work; `rows` are those
    /// of B in the step, `forces` its contact forces p_k and `previous_forces` p_k-1
    /// per row, `products` the kept products of the states before and after the step
    /// (docs/method.md section 4.7).
    ///
    /// Newmark: dissipation du^T (C v_k + C v_k+1)/2, contact work
    /// -(B du)^T (p_k + p_k+1)/2. Contact-stabilised scheme, from its momentum balance
    /// (2/dt) M (v_k+1 - v_k) = P_k + P_k+1 - K (u_k + u_k+1) - (2/dt) C du - B^T 2p with
    /// du = (dt/2)(v_k + v_k+1) + dt (v* - v_k): dissipation du^T C du / dt and contact
    /// work -(B du)^T p - (v* - v_k)^T M (v_k+1 - v_k), where v* = d_pred/dt is the
    /// projected predictor's velocity (`v_start`). Both close the energy balance
    /// exactly for beta = 1/4, gamma = 1/2.
    pub(super) fn add_step(
        &mut self,
        model: &Model,
        dt: f64,
        m: &StepMotion<'_>,
        (rows, forces, previous_forces): (&[SparseRow], &[f64], &[f64]),
        products: &Products,
    ) {
        let du = m.du;
        let nf = model.n_free();
        // with P = 0 each term is a signed zero and the sum adds +0 or -0 to the
        // total: it is skipped, the total unchanged bit for bit
        if !model.is_unloaded() {
            self.external += (du[..nf]
                .iter()
                .zip(&m.load[..nf])
                .zip(&m.previous_load[..nf]))
            .map(|((d, p), q)| d * 0.5 * (p + q))
            .sum::<f64>();
        }
        let (now, before) = (products.now(), products.before());
        if products.damped() {
            self.dissipated += match m.velocities {
                Velocities::Newmark => (du.iter().zip(now.cv.iter().zip(&before.cv)))
                    .map(|(d, (c1, c0))| d * 0.5 * (c0 + c1))
                    .sum::<f64>(),
                Velocities::Stabilized { .. } => {
                    let mut c_du = vec![0.0; du.len()];
                    mul_add(&model.damping, du, 1.0, &mut c_du);
                    dot(du, &c_du) / dt
                }
            };
        }
        // (B du)^T p_mean row by row
        let mut contact_work = 0.0;
        for ((row, p), previous) in (rows.iter().zip(forces)).zip(previous_forces) {
            let bdu: f64 = row.iter().map(|&(i, b)| b * du[i]).sum();
            let mean = match m.velocities {
                Velocities::Stabilized { .. } => *p,
                Velocities::Newmark => 0.5 * (p + previous),
            };
            contact_work += bdu * mean;
        }
        self.contact -= contact_work;
        if let Velocities::Stabilized { v_old, v_start } = m.velocities {
            // (v* - v_k)^T M (v_k+1 - v_k)
            self.contact -= match products.lumped_mass() {
                Some(mass) => (0..du.len())
                    .map(|i| (v_start[i] - v_old[i]) * (mass[i] * (m.v_new[i] - v_old[i])))
                    .sum::<f64>(),
                None => (0..du.len())
                    .map(|i| (v_start[i] - v_old[i]) * (now.mv[i] - before.mv[i]))
                    .sum::<f64>(),
            };
        }
    }
}

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
