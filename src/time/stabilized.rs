//! The contact-stabilised Newmark scheme (docs/method.md section 5.7; Deuflhard,
//! Krause, Ertel 2008): the predictor u + dt v projected M-orthogonally onto the
//! linearised admissible set, then the trapezoidal step from the projection, without
//! the previous contact force. Its contact solves are those of
//! [`super::contact_solve`], the predictor's with M in place of K0bar.

use super::contact_solve::{ContactSolver, Solved, StepInput};
use super::newmark::Coefficients;
use super::operators::Pass;
use super::products::Products;
use super::scheme::Carried;
use super::State;
use crate::contact::ContactRecord;
use crate::error::Result;
use crate::fem::assembly::mul_add;
use crate::fem::model::Model;

/// One contact-stabilised step: the predictor projected onto the admissible set with
/// M in place of K0bar, then the trapezoidal step from it, each with its free
/// increment and contact solve.
pub(super) fn step(
    c: &Coefficients,
    products: &Products,
    solver: &mut ContactSolver,
    state: &mut State,
    input: &StepInput<'_>,
    du: &mut [f64],
) -> Result<Solved> {
    let (model, dt) = (input.model, c.dt);
    let (rbar, mut d_pred) = predictor(products, &state.v, dt);
    let free = solver.free_increment(Pass::Predictor, &rbar, &mut d_pred);
    solver.solve(Pass::Predictor, input, free, &mut d_pred)?;
    let rbar = residual(
        model,
        input.load,
        input.previous_load,
        &products.now().ku,
        &d_pred,
        dt,
    );
    let free = solver.free_increment(Pass::Step, &rbar, du);
    let (mut records, lcp) = solver.solve(Pass::Step, input, free, du)?;
    halve_forces(&mut records);
    update(state, du, &d_pred, dt);
    Ok(Solved {
        records,
        lcp,
        carried: Carried::PredictorVelocity(d_pred.iter().map(|d| d / dt).collect()),
    })
}

/// The predictor's problem argmin |w - (u + dt v)|_M: its right-hand side M (dt v)
/// (from the kept M v, or M's diagonal; docs/method.md section 4.7) and the start
/// dt v of its increment (the prescribed dofs are predicted by dt v too, so they end
/// trapezoidal).
fn predictor(products: &Products, v: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    let d_pred: Vec<f64> = v.iter().map(|v| dt * v).collect();
    let rbar = match products.lumped_mass() {
        Some(m) => m.iter().zip(v).map(|(m, v)| m * (dt * v)).collect(),
        None => products.now().mv.iter().map(|mv| dt * mv).collect(),
    };
    (rbar, d_pred)
}

/// The trapezoidal step from the projected predictor `d_pred`:
/// (4M/dt^2 + 2C/dt + K) du = P_k+1 + P_k - 2 K u + 4/dt^2 M d_pred - B^T p; returns
/// its right-hand side without the contact term.
fn residual(
    model: &Model,
    load: &[f64],
    previous_load: &[f64],
    ku: &[f64],
    d_pred: &[f64],
    dt: f64,
) -> Vec<f64> {
    let mut rbar: Vec<f64> = load.iter().zip(previous_load).map(|(a, b)| a + b).collect();
    rbar.iter_mut().zip(ku).for_each(|(r, k)| *r -= 2.0 * k);
    mul_add(&model.mass, d_pred, 4.0 / (dt * dt), &mut rbar);
    rbar
}

/// The multiplier stands for p_k + p_k+1 of the trapezoidal rule: the mean contact
/// force over the step is half of it.
fn halve_forces(records: &mut [ContactRecord]) {
    for r in records {
        r.normal_force *= 0.5;
        r.tangential_force *= 0.5;
    }
}

/// v from the corrected displacement, v_k+1 = v_k + (2/dt)(du - d_pred), a from the
/// trapezoidal rule, u_k+1 = u_k + du.
fn update(state: &mut State, du: &[f64], d_pred: &[f64], dt: f64) {
    let State { u, v, a, .. } = state;
    for (((u, v), a), (d, d_pred)) in
        (u.iter_mut().zip(v.iter_mut()).zip(a.iter_mut())).zip(du.iter().zip(d_pred))
    {
        let v_new = *v + 2.0 / dt * (d - d_pred);
        *a = 2.0 * (v_new - *v) / dt - *a;
        *v = v_new;
        *u += d;
    }
}
