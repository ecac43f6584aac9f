//! The state the time step advances.

use crate::fem::model::Model;

/// Displacement, velocity and acceleration on the numbered dofs at time `t`.
#[derive(Debug, Clone)]
pub struct State {
    pub t: f64,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
}

impl State {
    /// The state at t = 0 before any equation is solved: u = 0, v = v0, a = 0, and on
    /// the prescribed dofs their functions' value and derivatives at 0.
    pub fn start(model: &Model) -> Self {
        let n = model.n_dofs();
        let mut state = Self {
            t: 0.0,
            u: vec![0.0; n],
            v: model.v0.clone(),
            a: vec![0.0; n],
        };
        for (d, f) in &model.prescribed {
            state.u[*d] = f.value(0.0);
            state.v[*d] = f.derivative(0.0);
            state.a[*d] = f.second_derivative(0.0);
        }
        state
    }

    /// The increment to time `t`: the prescribed dofs' increments f(t) - u, zeros
    /// elsewhere (docs/method.md section 3, prescribed dofs).
    pub(super) fn prescribed_increment(&self, model: &Model, t: f64) -> Vec<f64> {
        let mut du = vec![0.0; model.n_dofs()];
        self.prescribed_increment_into(model, t, &mut du);
        du
    }

    /// [`Self::prescribed_increment`] on the prescribed dofs (`n_free..n_dofs`) of
    /// `du`, sized to n_dofs; its free entries are left as they are, for a step's
    /// free increment writes them before any is read (`Condensation::forward`).
    pub(super) fn prescribed_increment_into(&self, model: &Model, t: f64, du: &mut Vec<f64>) {
        du.resize(model.n_dofs(), 0.0);
        du[model.n_free()..].fill(0.0);
        for (d, f) in &model.prescribed {
            debug_assert!(
                *d >= model.n_free(),
                "a prescribed dof is numbered after the free ones"
            );
            du[*d] = f.value(t) - self.u[*d];
        }
    }
}
