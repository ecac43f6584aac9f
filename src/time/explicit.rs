//! Explicit central differences (Newmark beta = 0, gamma = 1/2) with penalty contact:
//! the explicit method the PQP solver is compared with (docs/penalty.md for the
//! contact law, evaluated at the new configuration instead of solved for).
//!
//! With a diagonal (lumped) mass M, one step is
//!   u_k+1 = u_k + dt v_k + dt^2/2 a_k,   v* = v_k + dt/2 a_k,
//!   M a_k+1 = P_k+1 - K u_k+1 - C v* - B^T p(u_k+1),   v_k+1 = v* + dt/2 a_k+1,
//! stable for dt <= (2/omega) (sqrt(1 + xi^2) - xi) over the modes (omega, xi) of
//! M^-1 (K + eps B^T B) ([`sdof_critical_step`]): with every contact closed at the
//! initial frames ([`CentralDifference::critical_time_step`]) or with the contacts
//! closed during the run ([`CentralDifference::closed_critical_time_step`]).

use crate::contact::{ContactRecord, ContactState, Law, SparseRow};
use crate::error::{Error, Result};
use crate::fem::assembly::{diagonal_block, half_quadratic_form, mul_add};
use crate::fem::model::Model;
use crate::linalg::lanczos::{ritz_pairs, Symmetric};
use crate::time::{State, StepReport, Work};
use std::collections::HashMap;

/// Lanczos steps of the stability estimate.
const LANCZOS_STEPS: usize = 80;

/// The explicit time loop.
#[derive(Clone)]
pub struct CentralDifference {
    model: Model,
    dt: f64,
    /// Penalty stiffness per contact row; `None` in a model without contacts.
    penalty: Option<f64>,
    /// 1 / M_ii on the free dofs.
    inv_mass: Vec<f64>,
    state: State,
    step: usize,
    /// Contact forces p per contact row at the current state (tangent row first).
    forces: Vec<f64>,
    /// The rows of B at the current state, one per entry of `forces`.
    rows: Vec<SparseRow>,
    records: Vec<ContactRecord>,
    previous_load: Vec<f64>,
    work: Work,
    critical_dt: f64,
    /// The smallest critical step over the closed sets met so far.
    closed_critical_dt: f64,
    /// Which contacts are closed (gap <= 0) at the current state.
    closed: Vec<bool>,
    /// The critical step per closed set met (cheap to revisit under chatter).
    closed_steps: HashMap<Vec<bool>, f64>,
    /// C = 0 (then a closed set's limit is at least that of any superset).
    undamped: bool,
}

impl CentralDifference {
    /// The penalty stiffness, given whenever there are contacts ([`Self::new`]).
    fn eps(&self) -> f64 {
        self.penalty
            .expect("central differences with contacts have a penalty stiffness")
    }

    /// Checks the mass is diagonal and positive on the free dofs, estimates the
    /// critical time step and computes a_0 = M^-1 (P_0 - C v_0 - K u_0 - B^T p(u_0)).
    /// `penalty` is the penalty stiffness per contact row, required with contacts.
    pub fn new(model: Model, dt: f64, penalty: Option<f64>) -> Result<Self> {
        match penalty {
            Some(eps) if !(eps.is_finite() && eps > 0.0) => {
                return Err(Error::Model(format!(
                    "central differences need penalty contact with a positive stiffness (got {eps})"
                )))
            }
            None if !model.contacts.is_empty() => {
                return Err(Error::Model(
                    "central differences need penalty contact: give the penalty stiffness".into(),
                ))
            }
            _ => {}
        }
        let inv_mass = diagonal_inverse(&model)?;
        let state = State::start(&model);
        let mut sim = Self {
            critical_dt: 0.0,
            closed_critical_dt: f64::INFINITY,
            closed: Vec::new(),
            closed_steps: HashMap::new(),
            undamped: model.is_undamped(),
            previous_load: model.load_vector(0.0),
            forces: vec![0.0; model.contacts.n_rows()],
            rows: Vec::new(),
            records: Vec::new(),
            model,
            dt,
            penalty,
            inv_mass,
            state,
            step: 0,
            work: Work::default(),
        };
        let u0 = sim.state.u.clone();
        let (records, forces, rows) = sim.contact_forces(&u0, &u0, 0.0, 0.0);
        (sim.forces, sim.records, sim.rows) = (forces, records, rows);
        sim.critical_dt = sim.damped_critical_step(&sim.rows);
        let (records, rows) = (sim.records.clone(), sim.rows.clone());
        sim.track_closed_set(&records, &rows);
        let v0 = sim.state.v.clone();
        sim.state.a = sim.acceleration(&u0, &v0, 0.0, &sim.forces, &sim.rows, &sim.state.a);
        Ok(sim)
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    /// (2 / omega_max) (sqrt(1 + xi^2) - xi): the estimated stability limit of the
    /// step, with the penalty springs of every contact active (xi = 0 undamped).
    pub fn critical_time_step(&self) -> f64 {
        self.critical_dt
    }

    /// The smallest estimated stability limit over the run so far with the penalty
    /// springs of the contacts closed (gap <= 0) only, recomputed at the frames of
    /// the step where the closed set first appears: the limit of the modes that
    /// exist during the run. At least [`Self::critical_time_step`] up to frame changes.
    pub fn closed_critical_time_step(&self) -> f64 {
        self.closed_critical_dt
    }

    /// The report of the initial state.
    pub(crate) fn initial_report(&self) -> StepReport {
        self.report(self.records.clone())
    }

    /// Advances one step (see the module doc).
    pub fn step(&mut self) -> Result<StepReport> {
        let dt = self.dt;
        let step = self.step + 1;
        let t = step as f64 * dt;
        let nf = self.model.n_free();
        let u_old = self.state.u.clone();
        let mut u = u_old.clone();
        let mut v_star = self.state.v.clone();
        for i in 0..nf {
            u[i] += dt * self.state.v[i] + 0.5 * dt * dt * self.state.a[i];
            v_star[i] += 0.5 * dt * self.state.a[i];
        }
        for (d, f) in &self.model.prescribed {
            u[*d] = f.value(t);
            v_star[*d] = f.derivative(t);
        }
        let (records, forces, rows) = self.contact_forces(&u, &u_old, t, t - dt);
        let a = self.acceleration(&u, &v_star, t, &forces, &rows, &self.state.a);
        let mut v = v_star.clone();
        for i in 0..nf {
            v[i] += 0.5 * dt * a[i];
        }
        for (d, f) in &self.model.prescribed {
            v[*d] = f.derivative(t);
        }
        self.account_work(&u, &u_old, &v_star, t, &forces);
        self.track_closed_set(&records, &rows);
        self.state = State { t, u, v, a };
        self.forces = forces;
        self.rows = rows;
        self.records = records.clone();
        self.step = step;
        Ok(self.report(records))
    }

    /// M^-1 (P(t) - K u - C v - B^T p) on the free dofs, B's `rows` at (u, t);
    /// `a_prev` elsewhere.
    fn acceleration(
        &self,
        u: &[f64],
        v: &[f64],
        t: f64,
        p: &[f64],
        rows: &[SparseRow],
        a_prev: &[f64],
    ) -> Vec<f64> {
        let mut r = self.model.load_vector(t);
        mul_add(&self.model.stiffness, u, -1.0, &mut r);
        mul_add(&self.model.damping, v, -1.0, &mut r);
        for (row, pr) in rows.iter().zip(p) {
            for &(d, c) in row {
                r[d] -= c * pr;
            }
        }
        let mut a = a_prev.to_vec();
        for (i, m) in self.inv_mass.iter().enumerate() {
            a[i] = r[i] * m;
        }
        for (d, f) in &self.model.prescribed {
            a[*d] = f.second_derivative(t);
        }
        a
    }

    /// Penalty forces at the new configuration (docs/penalty.md): p_n = eps min(0,
    /// gap(u)); with friction the trial p_t = p_t,k + eps s_t (s_t the step's
    /// relative tangential displacement) returned to mu |p_n|. Returns the records,
    /// p per contact row and the rows of B at (u, t).
    fn contact_forces(
        &self,
        u: &[f64],
        u_old: &[f64],
        t: f64,
        t_old: f64,
    ) -> (Vec<ContactRecord>, Vec<f64>, Vec<SparseRow>) {
        let du: Vec<f64> = u.iter().zip(u_old).map(|(a, b)| a - b).collect();
        let contacts = &self.model.contacts;
        let mut records = Vec::new();
        let mut forces = Vec::new();
        let mut all_rows = Vec::new();
        let frames = contacts.frames(&self.model.nodes, &self.model.dofs, u, t);
        let mut motions = Vec::new();
        contacts.surfaces().motions_into(t_old, t, &mut motions);
        for ((c, slot), frame) in contacts.iter().zip(contacts.slots()).zip(frames) {
            let rows = c.rows(&self.model.dofs, &frame);
            let normal = self.eps() * frame.gap.min(0.0);
            let mut record = ContactRecord {
                normal_force: normal,
                tangential_force: 0.0,
                gap: frame.gap,
                slip: 0.0,
                state: if frame.gap > 0.0 {
                    ContactState::Open
                } else {
                    ContactState::Closed
                },
            };
            if let (Some(tangent), Law::Coulomb { mu }) = (&rows.tangent, c.law) {
                let motion = c.motion_in(&motions);
                let dd: f64 = frame.tangent.iter().zip(motion).map(|(a, b)| a * b).sum();
                let s: f64 = tangent.iter().map(|&(d, k)| k * du[d]).sum::<f64>() - dd;
                let previous = if normal < 0.0 {
                    self.forces[slot.rows.start]
                } else {
                    0.0
                };
                let trial = previous + self.eps() * s;
                let bound = mu * normal.abs();
                let pt = trial.clamp(-bound, bound);
                record.tangential_force = pt;
                record.slip = (trial - pt) / self.eps();
                if normal < 0.0 {
                    record.state = if trial.abs() > bound {
                        ContactState::Slip
                    } else {
                        ContactState::Stick
                    };
                }
                forces.push(pt);
            }
            forces.push(normal);
            records.push(record);
            all_rows.extend(rows.iter().cloned());
        }
        (records, forces, all_rows)
    }

    /// External work by the trapezoidal rule, dissipation du^T C v*, contact work
    /// -(B du)^T (p_k + p_k+1)/2 (approximate: central differences keep no exact
    /// discrete energy).
    fn account_work(&mut self, u: &[f64], u_old: &[f64], v_star: &[f64], t: f64, p: &[f64]) {
        let nf = self.model.n_free();
        let du: Vec<f64> = u.iter().zip(u_old).map(|(a, b)| a - b).collect();
        let load = self.model.load_vector(t);
        self.work.external += (0..nf)
            .map(|i| du[i] * 0.5 * (load[i] + self.previous_load[i]))
            .sum::<f64>();
        let mut cv = vec![0.0; du.len()];
        mul_add(&self.model.damping, v_star, 1.0, &mut cv);
        self.work.dissipated += du.iter().zip(&cv).map(|(a, b)| a * b).sum::<f64>();
        // self.rows: B at (u_old, t - dt), the state the step started from
        for ((row, p1), p0) in self.rows.iter().zip(p).zip(&self.forces) {
            let bdu: f64 = row.iter().map(|&(d, c)| c * du[d]).sum();
            self.work.contact -= bdu * 0.5 * (p0 + p1);
        }
        self.previous_load = load;
    }

    /// Folds the closed set of `records` (B's `rows` at the same state) into
    /// [`Self::closed_critical_time_step`], estimating each new closed set once
    /// (without damping, only those not contained in a set already estimated).
    fn track_closed_set(&mut self, records: &[ContactRecord], rows: &[SparseRow]) {
        let closed: Vec<bool> = records.iter().map(|r| r.gap <= 0.0).collect();
        if closed == self.closed {
            return;
        }
        let covered = |known: &Vec<bool>| known.iter().zip(&closed).all(|(&k, &c)| k || !c);
        let dt = match self.closed_steps.get(&closed) {
            Some(&dt) => dt,
            // Undamped, a subset of an estimated set cannot lower the minimum: the
            // springs eps B_S^T B_S only raise the eigenvalues (at the frames then).
            None if self.undamped && self.closed_steps.keys().any(covered) => {
                self.closed_critical_dt
            }
            None => {
                let which: Vec<usize> = (0..closed.len()).filter(|&k| closed[k]).collect();
                let dt = self.damped_critical_step(&self.model.contacts.select_rows(rows, &which));
                self.closed_steps.insert(closed.clone(), dt);
                dt
            }
        };
        self.closed_critical_dt = self.closed_critical_dt.min(dt);
        self.closed = closed;
    }

    fn report(&self, contacts: Vec<ContactRecord>) -> StepReport {
        StepReport::measure(
            &self.model,
            &self.state,
            self.step,
            contacts,
            None,
            self.work,
        )
    }

    /// The smallest [`sdof_critical_step`] over the Lanczos Ritz pairs (omega^2, x)
    /// of [`Self::modes`] with the penalty `rows`, xi = x^T M^-1/2 C M^-1/2 x /
    /// (2 omega) (exact for modal damping, the Ritz vector's Rayleigh quotient
    /// otherwise). Undamped, the highest mode gives it: 2/omega_max.
    /// Stiffness-proportional damping makes xi grow with omega, so a heavily damped
    /// structural mode can limit the step below a stiffer, lightly damped penalty mode.
    fn damped_critical_step(&self, rows: &[SparseRow]) -> f64 {
        let nf = self.model.n_free();
        let mut xs = vec![0.0; self.model.n_dofs()];
        self.modes(rows)
            .into_iter()
            .filter(|(lambda, _)| *lambda > 0.0)
            .map(|(lambda, x)| {
                let omega = lambda.sqrt();
                for i in 0..nf {
                    xs[i] = x[i] * self.inv_mass[i].sqrt();
                }
                let xi = half_quadratic_form(self.model.damping.as_ref(), &xs) / omega;
                sdof_critical_step(omega, xi)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Ritz pairs (omega^2, unit x) of M^-1/2 (K + eps B^T B) M^-1/2 on the free dofs,
    /// B the penalty `rows`, by Lanczos with full reorthogonalisation (at most
    /// [`LANCZOS_STEPS`] steps; the extreme eigenvalues converge first) from a fixed
    /// alternating start vector.
    fn modes(&self, rows: &[SparseRow]) -> Vec<(f64, Vec<f64>)> {
        let nf = self.model.n_free();
        let scale: Vec<f64> = self.inv_mass.iter().map(|m| m.sqrt()).collect();
        let apply = |x: &[f64]| -> Vec<f64> {
            let mut xs = vec![0.0; self.model.n_dofs()];
            for i in 0..nf {
                xs[i] = x[i] * scale[i];
            }
            let mut y = vec![0.0; self.model.n_dofs()];
            mul_add(&self.model.stiffness, &xs, 1.0, &mut y);
            for row in rows {
                let b: f64 = row.iter().map(|&(d, c)| c * xs[d]).sum();
                for &(d, c) in row {
                    y[d] += self.eps() * c * b;
                }
            }
            (0..nf).map(|i| y[i] * scale[i]).collect()
        };
        let start: Vec<f64> = (0..nf)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 } * (1.0 + (i % 7) as f64 / 7.0))
            .collect();
        ritz_pairs(&mut Symmetric(apply), &start, LANCZOS_STEPS)
    }
}

/// The exact stability limit of one mode u'' + 2 xi omega u' + omega^2 u = 0 under
/// this scheme: (2/omega) (sqrt(1 + xi^2) - xi) (Belytschko and Hughes 1983). The
/// damping sees v*, the half-step velocity w_n = v_n + dt/2 a_n, so with (u_n, dt w_n)
/// one step is the matrix [[1, 1], [-W^2, 1 - 2 xi W - W^2]], W = omega dt, of trace
/// 2 - 2 xi W - W^2 and determinant 1 - 2 xi W. Its spectral radius is at most 1 iff
/// |det| <= 1 and |trace| <= 1 + det, i.e. W^2 + 4 xi W <= 4 (then xi W < 1, the
/// determinant condition holds too): W <= 2 (sqrt(1 + xi^2) - xi).
pub fn sdof_critical_step(omega: f64, xi: f64) -> f64 {
    2.0 / omega * ((1.0 + xi * xi).sqrt() - xi)
}

/// 1 / M_ii on the free dofs, or an error if M is not diagonal with positive entries
/// there.
fn diagonal_inverse(model: &Model) -> Result<Vec<f64>> {
    let nf = model.n_free();
    let diagonal = diagonal_block(model.mass.as_ref(), nf).ok_or_else(|| {
        Error::Model(
            "central differences need a diagonal (lumped) mass matrix: use mass = \"lumped\" on every element".into(),
        )
    })?;
    let mut inv = Vec::with_capacity(nf);
    for (j, m) in diagonal.into_iter().enumerate() {
        let inv_j = 1.0 / m;
        if !(inv_j.is_finite() && inv_j > 0.0) {
            let (node, c) = model.dof_owner(j);
            return Err(Error::Model(format!(
                "central differences need mass at every free dof; node {} ({}) has none (point masses, or remedy = \"none\" instead of mass_redistribution)",
                model.nodes[node].name,
                crate::fem::model::component_name(c)
            )));
        }
        inv.push(inv_j);
    }
    Ok(inv)
}
