//! Newmark time stepping in the total (residual) form with penalty-free PQP contact
//! (docs/method.md sections 3 and 4).

use crate::assembly::{diagonal_block, half_quadratic_form, mul_add, TripletAssembler};
use crate::condense::{Condensation, CondenseError, ContactOperator, FreeIncrement};
use crate::contact::{
    frames_agree, rows_agree, Contact, ContactRows, ContactState, Frame, SparseRow,
};
use crate::contact_lcp::{Block, ContactLcp, RestrictedCache};
use crate::error::{Error, Result};
use crate::factor::Factor;
use crate::lcp::{CoveringVector, LcpMethod, LcpSolver, LcpStatus, Lemke, Robust};
use crate::model::Model;
use faer::Mat;
use serde::Deserialize;
use std::cell::{Cell, RefCell};
use std::time::{Duration, Instant};

/// Newmark parameters (docs/method.md section 3).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Newmark {
    pub beta: f64,
    pub gamma: f64,
}

impl Newmark {
    /// Average acceleration (trapezoidal rule): beta = 1/4, gamma = 1/2.
    pub const fn average_acceleration() -> Self {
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

/// How contact enters the time step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Scheme {
    /// Newmark with the contact force at t_k in the equation of motion
    /// (docs/method.md sections 3-4).
    #[default]
    Newmark,
    /// Contact-stabilised Newmark (Deuflhard, Krause, Ertel 2008): an M-orthogonal
    /// projection of the predictor u + dt v onto the admissible set, then the
    /// trapezoidal step from it without the previous contact force; v from the
    /// corrected displacement. Dissipative at impacts, never gains energy.
    /// Needs beta = 1/4, gamma = 1/2 and mass at every free dof.
    ContactStabilized,
    /// Newmark with penalty contact of `stiffness` per contact row instead of the hard
    /// constraint (docs/penalty.md): the LCP with W + I/stiffness in place of W, the
    /// tangential force carried from step to step. Converges to [`Scheme::Newmark`]
    /// as the stiffness grows.
    Penalty { stiffness: f64 },
}

impl Scheme {
    /// 1/eps for penalty contact, 0 for the hard constraint.
    fn compliance(self) -> f64 {
        match self {
            Self::Penalty { stiffness } => 1.0 / stiffness,
            Self::Newmark | Self::ContactStabilized => 0.0,
        }
    }
}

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
}

/// One contact after a step.
#[derive(Debug, Clone, Copy)]
pub struct ContactRecord {
    /// p_n, negative in compression (docs/method.md section 1).
    pub normal_force: f64,
    /// p_tau (zero for frictionless contacts).
    pub tangential_force: f64,
    /// Gap n . (x2 - x1) from the updated displacements; negative is penetration.
    pub gap: f64,
    /// Slip increment lambda_1 - lambda_2 over the step.
    pub slip: f64,
    pub state: ContactState,
}

/// Diagnostics of one step's LCP.
#[derive(Debug, Clone, Copy)]
pub struct LcpRecord {
    pub pivots: usize,
    pub residual: f64,
}

/// What a step produced.
#[derive(Debug, Clone)]
pub struct StepReport {
    pub step: usize,
    pub t: f64,
    pub contacts: Vec<ContactRecord>,
    /// `None` when the model has no contacts (no LCP is solved).
    pub lcp: Option<LcpRecord>,
    pub kinetic_energy: f64,
    pub strain_energy: f64,
    pub work: Work,
}

impl StepReport {
    /// The report of `state` after `step`, with the kinetic and strain energies
    /// v^T M v / 2 and u^T K u / 2 evaluated from the model's matrices.
    pub fn measure(
        model: &Model,
        state: &State,
        step: usize,
        contacts: Vec<ContactRecord>,
        lcp: Option<LcpRecord>,
        work: Work,
    ) -> Self {
        Self {
            step,
            t: state.t,
            contacts,
            lcp,
            kinetic_energy: half_quadratic_form(model.mass.as_ref(), &state.v),
            strain_energy: half_quadratic_form(model.stiffness.as_ref(), &state.u),
            work,
        }
    }
}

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
}

/// Wall time spent so far in the parts of [`Simulation::step`].
#[derive(Debug, Clone, Copy, Default)]
pub struct StepTimes {
    /// The free increments: one forward/back substitution with the factor of K0bar
    /// per solve (two per step for the contact-stabilised scheme).
    pub free_increment: Duration,
    /// Forming and solving the contact LCPs ([`ContactLcp::solve`]).
    pub lcp: Duration,
    /// The correction z -= Y B_c^T p of the free increment for the contact forces
    /// ([`ContactOperator::apply_forces`]).
    pub recovery: Duration,
}

/// The time loop's state: model, integrator, cached condensation, current state.
#[derive(Clone)]
pub struct Simulation {
    model: Model,
    newmark: Newmark,
    dt: f64,
    /// The per-step LCP solver (Lemke with the friction covering vector by default).
    lcp: LcpMethod,
    /// Folder receiving every per-step LCP (`--export-lcp`), and the (step, count) of the
    /// last LCP written.
    lcp_export: Option<(std::path::PathBuf, std::cell::Cell<(usize, usize)>)>,
    condensation: Condensation,
    operator: ContactOperator,
    /// The predictor's condensation on M and its operator (contact-stabilised
    /// scheme only).
    predictor: Option<(Condensation, ContactOperator)>,
    state: State,
    step: usize,
    gap_tol: f64,
    work: Work,
    /// Contact forces p (one per contact row) of the previous step.
    previous_forces: Vec<f64>,
    /// External load P at the previous step.
    previous_load: Vec<f64>,
    /// The law blocks A and G, kept to rebuild operators when frames change.
    law: (Mat<f64>, Mat<f64>),
    /// How many contact operators were built (1 while the rows never change).
    operator_builds: usize,
    /// 1/eps of penalty contact; 0 for the hard constraint.
    compliance: f64,
    /// A cell so that the parts borrowing the condensation can add to it.
    times: Cell<StepTimes>,
    /// lambda_j > 0 in the last contact LCP solved: its complementary basis, tried
    /// first in the next one (one for both LCPs of the contact-stabilised scheme).
    lcp_basis: RefCell<Vec<bool>>,
    /// The restricted LCP operators of the last contact sets (cleared with W).
    lcp_cache: RefCell<RestrictedCache>,
    /// K u of the current state (the residual's and the strain energy's product).
    ku: Vec<f64>,
    /// M's diagonal when M is diagonal (lumped): M x and x^T M x are then O(n)
    /// loops, and when also C = 0 the Newmark step's K du is read off its solved
    /// system ([`Self::stiffness_increment`]).
    lumped_mass: Option<Vec<f64>>,
    /// The contact frames in the current configuration (u at t), evaluated once per
    /// step: for the gaps it reports and the rows of the next step.
    frames: Vec<Frame>,
    /// The frames the contact operator was built from.
    operator_frames: Vec<Frame>,
}

/// Every this many steps K u is recomputed from u rather than updated by K du, which
/// bounds the round-off the updates accumulate.
const KU_REFRESH: usize = 64;

impl Simulation {
    /// Builds K0bar = M/(beta dt^2) + gamma C/(beta dt) + K, factors it, condenses
    /// onto the contact rows and computes consistent initial accelerations.
    pub fn new(
        model: Model,
        newmark: Newmark,
        scheme: Scheme,
        dt: f64,
        lemke: Lemke,
    ) -> Result<Self> {
        let Newmark { beta, gamma } = newmark;
        if let Scheme::Penalty { stiffness } = scheme {
            if !(stiffness.is_finite() && stiffness > 0.0) {
                return Err(Error::Model(format!(
                    "the penalty stiffness must be positive and finite (got {stiffness})"
                )));
            }
        }
        let compliance = scheme.compliance();
        if scheme == Scheme::ContactStabilized && newmark != Newmark::average_acceleration() {
            return Err(Error::Model(format!(
                "the contact-stabilised Newmark scheme is defined for beta = 1/4, gamma = 1/2 (got {beta}, {gamma})"
            )));
        }
        let mut state = initial_state(&model)?;
        let rows = contact_rows(&model, &state.u, 0.0).0;
        let (mut a_blocks, mut g_blocks) = (Vec::new(), Vec::new());
        for c in &model.contacts {
            let (a, g) = c.law_blocks();
            a_blocks.push(a);
            g_blocks.push(g);
        }
        let (a, g) = (
            block_diagonal(&a_blocks, rows.len()),
            block_diagonal(&g_blocks, rows.len()),
        );
        let candidates = model.contact_candidate_dofs();
        let condense = |k0, what: &str| -> Result<(Condensation, ContactOperator)> {
            let map = |e| {
                match e {
                CondenseError::NotPositiveDefinite => Error::Model(format!(
                    "{what} is not positive definite: check for negative masses or stiffnesses, or massless parts"
                )),
                CondenseError::DependentContactRows => Error::Model(
                    "the contact constraints are linearly dependent (B must have full row rank): two contacts on the same dofs, or a contact between fixed or prescribed dofs only".into(),
                ),
            }
            };
            let c = Condensation::new(k0, model.n_free(), &candidates).map_err(map)?;
            let op = c
                .penalty_operator(rows.clone(), a.clone(), g.clone(), compliance)
                .map_err(map)?;
            Ok((c, op))
        };
        let k0 = combine(
            &[
                (&model.mass, 1.0 / (beta * dt * dt)),
                (&model.damping, gamma / (beta * dt)),
                (&model.stiffness, 1.0),
            ],
            model.n_dofs(),
        );
        let (condensation, operator) = condense(
            k0,
            "the effective stiffness M/(beta dt^2) + gamma C/(beta dt) + K",
        )?;
        let predictor = match scheme {
            Scheme::Newmark | Scheme::Penalty { .. } => None,
            Scheme::ContactStabilized => Some(condense(
                model.mass.clone(),
                "the mass matrix (the contact-stabilised scheme needs mass at every free dof)",
            )?),
        };
        let previous_load = model.load_vector(0.0);
        let gap_tol = 1e-12 * model.length_scale();
        let previous_forces = match scheme {
            Scheme::Newmark => {
                resting_contact_forces(&model, &mut state, &candidates, &lemke, gap_tol)?
            }
            // the contact-stabilised scheme does not carry the previous force; a
            // penalty spring at zero gap carries none
            Scheme::ContactStabilized | Scheme::Penalty { .. } => vec![0.0; rows.len()],
        };
        let lemke = with_friction_covering(lemke, &model);
        let n_multipliers = a.nrows();
        let mut ku = vec![0.0; model.n_dofs()];
        mul_add(model.stiffness.as_ref(), &state.u, 1.0, &mut ku);
        let lumped_mass = diagonal_block(model.mass.as_ref(), model.n_dofs());
        let frames = frames_of(&model, &state.u, 0.0);
        Ok(Self {
            model,
            newmark,
            dt,
            lcp: LcpMethod::Lemke(lemke),
            lcp_export: None,
            condensation,
            operator,
            predictor,
            previous_forces,
            law: (a, g),
            operator_builds: 1,
            compliance,
            times: Cell::default(),
            lcp_basis: RefCell::new(vec![false; n_multipliers]),
            lcp_cache: RefCell::default(),
            previous_load,
            state,
            step: 0,
            gap_tol,
            work: Work::default(),
            ku,
            lumped_mass,
            operator_frames: frames.clone(),
            frames,
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    /// The contact operator of the current contact rows.
    pub fn operator(&self) -> &ContactOperator {
        &self.operator
    }

    /// The factored K0bar and its condensation on the contact dofs.
    pub fn condensation(&self) -> &Condensation {
        &self.condensation
    }

    /// How many contact operators (W and its factor) were built: one at the start,
    /// plus one at every step whose contact rows (pairing or frames) changed beyond
    /// round-off.
    pub fn operator_builds(&self) -> usize {
        self.operator_builds
    }

    /// What to try when the run diverges: a smaller dt and, for parameters that
    /// make Newmark only conditionally stable (beta < gamma/2, docs/method.md
    /// section 3), the unconditionally stable range.
    pub fn divergence_hint(&self) -> String {
        let Newmark { beta, gamma } = self.newmark;
        let penalty = if self.compliance > 0.0 {
            ", or a smaller penalty stiffness"
        } else {
            ""
        };
        if beta < 0.5 * gamma {
            format!(
                "reduce dt, or take gamma >= 1/2 and beta >= gamma/2 = {:.4} (unconditionally stable; beta = (gamma + 1/2)^2/4 = {:.4} damps the highest modes most): beta = {beta}, gamma = {gamma} is stable only for small dt{penalty}",
                0.5 * gamma,
                (gamma + 0.5).powi(2) / 4.0
            )
        } else {
            format!("reduce dt; check masses, stiffnesses and loads for extreme values{penalty}")
        }
    }

    /// Solves the per-step LCPs with `method` instead of Lemke; Lemke (alone or as the
    /// first stage of [`Robust`]) gets the friction covering vector.
    pub fn with_lcp_solver(mut self, method: LcpMethod) -> Self {
        self.lcp = match method {
            LcpMethod::Lemke(l) => LcpMethod::Lemke(with_friction_covering(l, &self.model)),
            LcpMethod::Robust(r) => LcpMethod::Robust(Robust {
                lemke: with_friction_covering(r.lemke.clone(), &self.model),
                ..r
            }),
            other => other,
        };
        self
    }

    /// Writes every per-step LCP (M, q) into `dir` as `step_<n>.dat` (Siconos) and
    /// `step_<n>.json` (docs/lcp-format.md); a second LCP in the same step (the
    /// contact-stabilised corrector) is `step_<n>_2`.
    pub fn with_lcp_export(mut self, dir: std::path::PathBuf) -> Self {
        self.lcp_export = Some((dir, std::cell::Cell::new((usize::MAX, 0))));
        self
    }

    /// The export of [`Simulation::with_lcp_export`], if enabled: (M, q), and in the
    /// JSON file the solution `z` when the solve succeeded.
    fn export_lcp(
        &self,
        m: faer::MatRef<'_, f64>,
        q: &[f64],
        z: Option<&[f64]>,
        step: usize,
    ) -> Result<()> {
        let Some((dir, last)) = &self.lcp_export else {
            return Ok(());
        };
        let (last_step, count) = last.get();
        let count = if last_step == step { count + 1 } else { 1 };
        last.set((step, count));
        let stem = if count == 1 {
            format!("step_{step}")
        } else {
            format!("step_{step}_{count}")
        };
        let dat = dir.join(format!("{stem}.dat"));
        crate::lcp::siconos::write_lcp(&dat, m, q).map_err(|e| Error::io(&dat, e))?;
        let json = dir.join(format!("{stem}.json"));
        crate::lcp::json::write_lcp_with_solution(&json, m, q, z).map_err(|e| Error::io(&json, e))
    }

    /// Wall time spent in the parts of the steps so far.
    pub fn times(&self) -> StepTimes {
        self.times.get()
    }

    /// Adds the time since `start` to one part of [`StepTimes`].
    fn clock(&self, start: Instant, part: fn(&mut StepTimes) -> &mut Duration) {
        let mut times = self.times.get();
        *part(&mut times) += start.elapsed();
        self.times.set(times);
    }

    /// Rebuilds the contact operators if the rows of the current frames differ from
    /// the operator's beyond round-off (1e-12 in a coefficient: n, tau and shape
    /// functions are O(1)); frames within 5e-13 of the operator's give such rows
    /// without building them ([`frames_agree`]).
    fn update_operators(&mut self, step: usize, t: f64) -> Result<()> {
        if frames_agree(&self.frames, &self.operator_frames, 5e-13) {
            return Ok(());
        }
        let rows = rows_of(&self.model, &self.frames);
        if rows_agree(&rows, self.operator.rows(), 1e-12) {
            return Ok(());
        }
        let fail = |_| {
            Error::Numerical {
            step,
            time: t,
            what: "the contact constraints became linearly dependent (B lost full row rank)".into(),
            hint: "check for two contact nodes on the same dofs, or a node touching two surfaces at a corner".into(),
        }
        };
        let (a, g) = &self.law;
        self.operator = self
            .condensation
            .penalty_operator(rows.clone(), a.clone(), g.clone(), self.compliance)
            .map_err(fail)?;
        if let Some((c, op)) = &mut self.predictor {
            *op = c.operator(rows, a.clone(), g.clone()).map_err(fail)?;
        }
        self.operator_builds += 1;
        self.operator_frames = self.frames.clone();
        self.lcp_cache.borrow_mut().clear();
        Ok(())
    }

    /// The report of the initial state (step 0): contacts closed when their gap is
    /// within round-off of zero, no forces.
    pub fn initial_report(&self) -> StepReport {
        let mut row = 0;
        let contacts = self
            .model
            .contacts
            .iter()
            .zip(&self.frames)
            .map(|(c, f)| {
                let p = &self.previous_forces[row..row + c.n_rows()];
                row += c.n_rows();
                let (tangential_force, normal_force) = match p {
                    [t, n] => (*t, *n),
                    [n] => (0.0, *n),
                    _ => unreachable!("one or two rows per contact"),
                };
                let gap = f.gap;
                let state = if gap > self.gap_tol {
                    ContactState::Open
                } else if c.is_frictional() {
                    ContactState::Stick
                } else {
                    ContactState::Closed
                };
                ContactRecord {
                    normal_force,
                    tangential_force,
                    gap,
                    slip: 0.0,
                    state,
                }
            })
            .collect();
        self.report(contacts, None)
    }

    /// Advances one step: Rbar in total form (docs/method.md section 3), the free
    /// increment, the LCP w = M z + q, recovery, then the Newmark update.
    pub fn step(&mut self) -> Result<StepReport> {
        let Newmark { beta, gamma } = self.newmark;
        let dt = self.dt;
        let step = self.step + 1;
        let t = step as f64 * dt;
        let n = self.model.n_dofs();
        // v_k, kept for the work of damping and of the stabilised scheme's jump
        let stabilized = self.predictor.is_some();
        let v_old = (stabilized || !self.model.is_undamped()).then(|| self.state.v.clone());
        self.update_operators(step, t)?;
        let mut delta_hat: Vec<f64> = self
            .model
            .contacts
            .iter()
            .zip(&self.frames)
            .flat_map(|(c, f)| c.delta_hat(f, c.counterpart_motion(&self.model, t - dt, t)))
            .collect();
        self.carry_tangential_penalty(&mut delta_hat);
        let load = self.model.load_vector(t);
        let mut du = self.prescribed_increment(t);
        // the projected predictor's velocity d_pred/dt (contact-stabilised scheme)
        let mut v_start = Vec::new();
        // the Newmark step's right-hand side, for K du ([`Self::update_stiffness_product`])
        let mut newmark_rbar = None;
        let (mut records, lcp) = match &self.predictor {
            None => {
                let State { v, a, .. } = &self.state;
                let (c_u, c_v, c_a) = (1.0 / (beta * dt * dt), 1.0 / (beta * dt), 0.5 / beta - 1.0);
                let inertia = |i: usize| c_v * v[i] + c_a * a[i];
                // Rbar = P - K u + M (v/(beta dt) + (1/(2 beta) - 1) a) [+ C (...)]
                let mut rbar: Vec<f64> = match &self.lumped_mass {
                    Some(m) => (load.iter().zip(&self.ku).zip(m).zip(v.iter().zip(a)))
                        .map(|(((p, k), m), (v, a))| p - k + m * (c_v * v + c_a * a))
                        .collect(),
                    None => {
                        let mut rbar: Vec<f64> = (0..n).map(|i| load[i] - self.ku[i]).collect();
                        let inertia: Vec<f64> = (0..n).map(inertia).collect();
                        mul_add(self.model.mass.as_ref(), &inertia, 1.0, &mut rbar);
                        rbar
                    }
                };
                if !self.model.is_undamped() {
                    let viscous: Vec<f64> = (0..n)
                        .map(|i| {
                            (gamma / beta - 1.0) * v[i] + dt * (0.5 * gamma / beta - 1.0) * a[i]
                        })
                        .collect();
                    mul_add(self.model.damping.as_ref(), &viscous, 1.0, &mut rbar);
                }
                let start = Instant::now();
                let free = self.condensation.forward(&rbar, &mut du);
                self.clock(start, |t| &mut t.free_increment);
                let out = self.solve_contacts(
                    &self.condensation,
                    &self.operator,
                    free,
                    &delta_hat,
                    &mut du,
                    step,
                    t,
                )?;
                newmark_rbar = Some(rbar);
                let State { v, a, .. } = &mut self.state;
                for ((v, a), d) in v.iter_mut().zip(a.iter_mut()).zip(&du) {
                    let a_new = c_u * d - c_v * *v - c_a * *a;
                    *v += dt * ((1.0 - gamma) * *a + gamma * a_new);
                    *a = a_new;
                }
                out
            }
            Some((predictor, predictor_op)) => {
                // predictor: argmin |w - (u + dt v)|_M over the linearised admissible set
                // (prescribed dofs predicted by dt v too, so they end trapezoidal)
                let mut d_pred: Vec<f64> = self.state.v.iter().map(|v| dt * v).collect();
                let mut rbar = vec![0.0; n];
                mul_add(self.model.mass.as_ref(), &self.state.v, dt, &mut rbar);
                let start = Instant::now();
                let free = predictor.forward(&rbar, &mut d_pred);
                self.clock(start, |t| &mut t.free_increment);
                self.solve_contacts(
                    predictor,
                    predictor_op,
                    free,
                    &delta_hat,
                    &mut d_pred,
                    step,
                    t,
                )?;
                // trapezoidal step from the predictor:
                // (4M/dt^2 + 2C/dt + K) du = P_k+1 + P_k - 2 K u + 4/dt^2 M d_pred - B^T p
                let mut rbar: Vec<f64> = load
                    .iter()
                    .zip(&self.previous_load)
                    .map(|(a, b)| a + b)
                    .collect();
                rbar.iter_mut()
                    .zip(&self.ku)
                    .for_each(|(r, k)| *r -= 2.0 * k);
                mul_add(
                    self.model.mass.as_ref(),
                    &d_pred,
                    4.0 / (dt * dt),
                    &mut rbar,
                );
                let start = Instant::now();
                let free = self.condensation.forward(&rbar, &mut du);
                self.clock(start, |t| &mut t.free_increment);
                let (mut records, lcp) = self.solve_contacts(
                    &self.condensation,
                    &self.operator,
                    free,
                    &delta_hat,
                    &mut du,
                    step,
                    t,
                )?;
                // the multiplier stands for p_k + p_k+1 of the trapezoidal rule: the
                // mean contact force over the step is half of it
                for r in &mut records {
                    r.normal_force *= 0.5;
                    r.tangential_force *= 0.5;
                }
                v_start = d_pred.iter().map(|d| d / dt).collect();
                let State { v, a, .. } = &mut self.state;
                for i in 0..n {
                    let v_new = v[i] + 2.0 / dt * (du[i] - d_pred[i]);
                    a[i] = 2.0 * (v_new - v[i]) / dt - a[i];
                    v[i] = v_new;
                }
                (records, lcp)
            }
        };
        self.account_work(&du, v_old.as_deref(), &v_start, &load, &records);
        self.previous_load = load;
        for (u, d) in self.state.u.iter_mut().zip(&du) {
            *u += d;
        }
        self.update_stiffness_product(newmark_rbar.as_deref(), &du, &records, step);
        self.state.t = t;
        self.step = step;
        self.frames = frames_of(&self.model, &self.state.u, t);
        for (rec, f) in records.iter_mut().zip(&self.frames) {
            rec.gap = f.gap;
        }
        Ok(self.report(records, lcp))
    }

    /// K u of the updated state. With M diagonal and C = 0, a Newmark step's K du
    /// needs no O(nnz K) product (docs/method.md section 4): the solved system
    /// K0bar du = rbar - B^T p holds on the free rows with K0bar = M/(beta dt^2) + K,
    /// so (K du)_f = rbar_f - (B^T p)_f - M_ff du_f/(beta dt^2); a prescribed row is
    /// K's column times du (K is symmetric). Otherwise (`rbar` is `None` for the
    /// contact-stabilised step), and every [`KU_REFRESH`] steps, K u is formed from u.
    fn update_stiffness_product(
        &mut self,
        rbar: Option<&[f64]>,
        du: &[f64],
        records: &[ContactRecord],
        step: usize,
    ) {
        let k = self.model.stiffness.as_ref();
        let (Some(m), Some(rbar), true, false) = (
            &self.lumped_mass,
            rbar,
            self.model.is_undamped(),
            step.is_multiple_of(KU_REFRESH),
        ) else {
            self.ku.fill(0.0);
            mul_add(k, &self.state.u, 1.0, &mut self.ku);
            return;
        };
        let Newmark { beta, .. } = self.newmark;
        let c_m = 1.0 / (beta * self.dt * self.dt);
        let nf = self.model.n_free();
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
        let forces = row_forces(&self.model.contacts, records);
        for (row, p) in self.operator.rows().iter().zip(forces) {
            for &(d, b) in row.iter().filter(|&&(d, _)| d < nf) {
                self.ku[d] -= b * p;
            }
        }
    }

    /// Penalty contact carries the tangential force: its trial value p_t,k + eps s_t
    /// enters as the shift p_t,k / eps of the tangent entry of delta_hat
    /// (docs/penalty.md). Nothing for the hard constraint.
    fn carry_tangential_penalty(&self, delta_hat: &mut [f64]) {
        if self.compliance == 0.0 {
            return;
        }
        let mut r = 0;
        for c in &self.model.contacts {
            if c.is_frictional() {
                delta_hat[r] += self.compliance * self.previous_forces[r];
            }
            r += c.n_rows();
        }
    }

    /// Adds this step's external work, dissipation and contact work (see [`Work`]).
    ///
    /// Newmark: dissipation du^T C (v_k + v_k+1)/2, contact work
    /// -(B du)^T (p_k + p_k+1)/2. Contact-stabilised scheme, from its momentum balance
    /// (2/dt) M (v_k+1 - v_k) = P_k + P_k+1 - K (u_k + u_k+1) - (2/dt) C du - B^T 2p with
    /// du = (dt/2)(v_k + v_k+1) + dt (v* - v_k): dissipation du^T C du / dt and contact
    /// work -(B du)^T p - (v* - v_k)^T M (v_k+1 - v_k), where v* = d_pred/dt is the
    /// projected predictor's velocity (`v_start`). Both close the energy balance
    /// exactly for beta = 1/4, gamma = 1/2. `v_old` (v_k) is needed with damping or
    /// the stabilised scheme only.
    fn account_work(
        &mut self,
        du: &[f64],
        v_old: Option<&[f64]>,
        v_start: &[f64],
        load: &[f64],
        records: &[ContactRecord],
    ) {
        let dt = self.dt;
        let stabilized = self.predictor.is_some();
        let nf = self.model.n_free();
        self.work.external += (du[..nf]
            .iter()
            .zip(&load[..nf])
            .zip(&self.previous_load[..nf]))
        .map(|((d, p), q)| d * 0.5 * (p + q))
        .sum::<f64>();
        if !self.model.is_undamped() {
            let v_mid: Vec<f64> = if stabilized {
                du.iter().map(|d| d / dt).collect()
            } else {
                v_old
                    .expect("v_k is kept with damping")
                    .iter()
                    .zip(&self.state.v)
                    .map(|(a, b)| 0.5 * (a + b))
                    .collect()
            };
            let mut cv = vec![0.0; du.len()];
            mul_add(self.model.damping.as_ref(), &v_mid, 1.0, &mut cv);
            self.work.dissipated += dot(du, &cv);
        }
        if records.is_empty() {
            return;
        }
        // (B du)^T p_mean row by row; p_k replaces p_k-1 in `previous_forces`
        let mut contact_work = 0.0;
        let forces = row_forces(&self.model.contacts, records);
        for ((row, p), previous) in
            (self.operator.rows().iter().zip(forces)).zip(self.previous_forces.iter_mut())
        {
            let bdu: f64 = row.iter().map(|&(i, b)| b * du[i]).sum();
            let mean = if stabilized { p } else { 0.5 * (p + *previous) };
            contact_work += bdu * mean;
            *previous = p;
        }
        self.work.contact -= contact_work;
        if stabilized {
            let v_old = v_old.expect("v_k is kept for the stabilised scheme");
            let jump: Vec<f64> = v_start.iter().zip(v_old).map(|(a, b)| a - b).collect();
            let dv: Vec<f64> = self.state.v.iter().zip(v_old).map(|(a, b)| a - b).collect();
            let mut m_dv = vec![0.0; dv.len()];
            mul_add(self.model.mass.as_ref(), &dv, 1.0, &mut m_dv);
            self.work.contact -= dot(&jump, &m_dv);
        }
    }

    /// Increment vector with the prescribed dofs' increments to time `t`, zeros elsewhere.
    fn prescribed_increment(&self, t: f64) -> Vec<f64> {
        let mut du = vec![0.0; self.model.n_dofs()];
        for (d, f) in &self.model.prescribed {
            du[*d] = f.value(t) - self.state.u[*d];
        }
        du
    }

    /// Corrects the free increment `du` for contact (docs/method.md section 4 steps 2-4):
    /// s = B du + delta_hat (delta_hat = {-tau . dd, delta_k-1 - n . dd} per contact,
    /// dd the counterpart's prescribed increment), the LCP on the contacts that carry
    /// force ([`ContactLcp::solve`], starting from those that carried force in the
    /// previous step), then p and du = du_free - X B_c^T p: the free increment
    /// `free` of `du` is known on the contact dofs only until its back substitution
    /// here, after the correction for p ([`ContactOperator::apply_forces`]). Returns
    /// the contact records (gap not yet filled).
    #[allow(clippy::too_many_arguments)]
    fn solve_contacts(
        &self,
        condensation: &Condensation,
        operator: &ContactOperator,
        mut free: FreeIncrement,
        delta_hat: &[f64],
        du: &mut [f64],
        step: usize,
        t: f64,
    ) -> Result<(Vec<ContactRecord>, Option<LcpRecord>)> {
        let back = |free, du: &mut [f64]| {
            let start = Instant::now();
            condensation.back(free, du);
            self.clock(start, |t| &mut t.free_increment);
        };
        if operator.n_rows() == 0 {
            back(free, du);
            return Ok((Vec::new(), None));
        }
        let start = Instant::now();
        let s_free = operator.contact_strain(du, delta_hat);
        let contacts = &self.model.contacts;
        let (p, lambda, pivots, residual) = match (&self.lcp, &self.lcp_export) {
            // the fast path: Lemke on the contacts that carry force, warm-started
            (LcpMethod::Lemke(lemke), None) => {
                let blocks: Vec<Block> = contacts
                    .iter()
                    .map(|c| Block {
                        frictional: c.is_frictional(),
                    })
                    .collect();
                // the contacts that carried force in the previous step
                let mut row = 0;
                let guess: Vec<bool> = contacts
                    .iter()
                    .map(|c| {
                        let p = &self.previous_forces[row..row + c.n_rows()];
                        row += c.n_rows();
                        p.iter().any(|&x| x != 0.0)
                    })
                    .collect();
                let (w, (a, g)) = (operator.delassus(), operator.law());
                let mut basis = self.lcp_basis.borrow_mut();
                let lcp = ContactLcp {
                    w,
                    a,
                    g,
                    blocks: &blocks,
                    lemke,
                    cache: &self.lcp_cache,
                };
                let sol = lcp
                    .solve(&s_free, &guess, &basis)
                    .map_err(|f| lcp_failure(step, t, f.status, f.pivots, f.residual))?;
                for (b, l) in basis.iter_mut().zip(&sol.lambda) {
                    *b = *l > 0.0;
                }
                (sol.p, sol.lambda, sol.pivots, sol.residual)
            }
            // any other solver, or an export: the full LCP
            _ => {
                let m = operator.lcp_matrix();
                let q = operator.lcp_vector(&s_free);
                let sol = self.lcp.solve(m.as_ref(), &q);
                let solved = sol.status == LcpStatus::Solved;
                self.export_lcp(m.as_ref(), &q, solved.then_some(&sol.z[..]), step)?;
                if !solved {
                    return Err(lcp_failure(step, t, sol.status, sol.pivots, sol.residual));
                }
                (
                    operator.forces(&s_free, &sol.z),
                    sol.z,
                    sol.pivots,
                    sol.residual,
                )
            }
        };
        self.clock(start, |t| &mut t.lcp);
        let start = Instant::now();
        operator.apply_forces(condensation, &p, &mut free);
        self.clock(start, |t| &mut t.recovery);
        back(free, du);
        let mut records = Vec::with_capacity(contacts.len());
        let (mut zi, mut pi) = (0, 0);
        for c in contacts {
            let lambda = &lambda[zi..zi + c.multipliers()];
            let (tangential_force, normal_force) = if c.is_frictional() {
                (p[pi], p[pi + 1])
            } else {
                (0.0, p[pi])
            };
            records.push(ContactRecord {
                normal_force,
                tangential_force,
                gap: 0.0,
                slip: if c.is_frictional() {
                    lambda[0] - lambda[1]
                } else {
                    0.0
                },
                state: c.state(lambda, self.gap_tol),
            });
            zi += c.multipliers();
            pi += c.n_rows();
        }
        Ok((records, Some(LcpRecord { pivots, residual })))
    }

    fn report(&self, contacts: Vec<ContactRecord>, lcp: Option<LcpRecord>) -> StepReport {
        StepReport {
            step: self.step,
            t: self.state.t,
            contacts,
            lcp,
            kinetic_energy: match &self.lumped_mass {
                Some(m) => {
                    0.5 * (m.iter().zip(&self.state.v))
                        .map(|(m, v)| m * v * v)
                        .sum::<f64>()
                }
                None => half_quadratic_form(self.model.mass.as_ref(), &self.state.v),
            },
            strain_energy: 0.5 * dot(&self.ku, &self.state.u),
            work: self.work,
        }
    }
}

/// Initial state: u = 0 (or the prescribed values), v = v0, and a0 from
/// M a0 = P(0) - C v0 - K u0 on the dofs that carry mass (a0 = 0 on massless ones).
fn initial_state(model: &Model) -> Result<State> {
    let nf = model.n_free();
    let State { u, v, mut a, .. } = State::start(model);
    let mut r = model.load_vector(0.0);
    mul_add(model.damping.as_ref(), &v, -1.0, &mut r);
    mul_add(model.stiffness.as_ref(), &u, -1.0, &mut r);
    mul_add(model.mass.as_ref(), &a, -1.0, &mut r);

    // restrict M to the free dofs that carry mass
    let mut with_mass = vec![None; nf];
    let mut count = 0;
    for (j, col) in column_entries(&model.mass) {
        if j < nf && col.iter().any(|&(i, v)| i == j && v > 0.0) {
            with_mass[j] = Some(count);
            count += 1;
        }
    }
    if count > 0 {
        let mut m = TripletAssembler::default();
        for (j, col) in column_entries(&model.mass) {
            for (i, val) in col {
                if let (Some(Some(ri)), Some(Some(cj))) = (with_mass.get(i), with_mass.get(j)) {
                    m.add(*ri, *cj, val);
                }
            }
        }
        let rows: Vec<usize> = (0..nf).filter(|&i| with_mass[i].is_some()).collect();
        let mut acc: Vec<f64> = rows.iter().map(|&i| r[i]).collect();
        let mm = m.build(count);
        let factor = Factor::new(mm.as_ref()).map_err(|_| mass_not_spd())?;
        factor.solve_in_place(&mut acc);
        for (k, &i) in rows.iter().enumerate() {
            a[i] = acc[k];
        }
    }
    Ok(State { t: 0.0, u, v, a })
}

/// Contact forces at t = 0 for the contacts resting at rest (zero gap, zero relative
/// velocity), and the accelerations they imply: the acceleration-level LCP on M,
/// w = M_lcp z + q with s = B a_free (docs/method.md section 4 with K0bar -> M and
/// delta_hat = 0), so a0 = a_free - M^-1 B^T p0. Newmark averages p_k with p_k-1,
/// so starting a resting contact from p0 = 0 makes its force alternate between 0 and
/// twice its value. Returns p0 per contact row (zeros where a contact is open,
/// moving, or the mass matrix is singular on the free dofs).
fn resting_contact_forces(
    model: &Model,
    state: &mut State,
    candidates: &[usize],
    lemke: &Lemke,
    gap_tol: f64,
) -> Result<Vec<f64>> {
    let (rows, frames) = contact_rows(model, &state.u, 0.0);
    let mut p0 = vec![0.0; rows.len()];
    let v_scale = state.v.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let rate = |row: &SparseRow| row.iter().map(|&(d, c)| c * state.v[d]).sum::<f64>();
    let (mut resting, mut sub_rows, mut a_blocks, mut g_blocks, mut contacts) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut r0 = 0;
    for (c, f) in model.contacts.iter().zip(&frames) {
        let mine = &rows[r0..r0 + c.n_rows()];
        if f.gap <= gap_tol && mine.iter().all(|r| rate(r).abs() <= 1e-12 * v_scale) {
            resting.extend(r0..r0 + c.n_rows());
            sub_rows.extend(mine.iter().cloned());
            let (a, g) = c.law_blocks();
            a_blocks.push(a);
            g_blocks.push(g);
            contacts.push(c);
        }
        r0 += c.n_rows();
    }
    if resting.is_empty() {
        return Ok(p0);
    }
    let Ok(cond) = Condensation::new(model.mass.clone(), model.n_free(), candidates) else {
        return Ok(p0); // massless dofs: no inertia to be consistent with
    };
    let n = sub_rows.len();
    let op = cond
        .operator(
            sub_rows,
            block_diagonal(&a_blocks, n),
            block_diagonal(&g_blocks, n),
        )
        .map_err(|_| Error::Model("the resting contacts at t = 0 are linearly dependent".into()))?;
    let s = op.contact_strain(&state.a, &vec![0.0; n]);
    let lemke = covering_for(lemke.clone(), contacts.iter().copied());
    let sol = lemke.solve(op.lcp_matrix().as_ref(), &op.lcp_vector(&s));
    if sol.status != LcpStatus::Solved {
        return Err(lcp_failure(0, 0.0, sol.status, sol.pivots, sol.residual));
    }
    // a_free came from `initial_state`: the correction -M^-1 B^T p is the back
    // substitution of -Y B_c^T p alone
    let p = op.forces(&s, &sol.z);
    let mut correction = cond.zero_increment();
    op.apply_forces(&cond, &p, &mut correction);
    let mut da = vec![0.0; state.a.len()];
    cond.back(correction, &mut da);
    (state.a.iter_mut().zip(&da).take(model.n_free())).for_each(|(a, d)| *a += d);
    for (k, &r) in resting.iter().enumerate() {
        p0[r] = p[k];
    }
    Ok(p0)
}

fn mass_not_spd() -> Error {
    Error::Model("the mass matrix is not positive definite on the dofs that carry mass".into())
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The force p of each row of B in the order of the rows (tangent, then normal, per
/// contact), from the contacts' records of a step.
fn row_forces<'a>(
    contacts: &'a [Contact],
    records: &'a [ContactRecord],
) -> impl Iterator<Item = f64> + 'a {
    contacts.iter().zip(records).flat_map(|(c, r)| {
        let tangent = c.is_frictional().then_some(r.tangential_force);
        tangent.into_iter().chain([r.normal_force])
    })
}

/// Rows of B for every contact in the configuration `u` at time `t`, and the frames.
pub(crate) fn contact_rows(model: &Model, u: &[f64], t: f64) -> (Vec<SparseRow>, Vec<Frame>) {
    let frames = frames_of(model, u, t);
    (rows_of(model, &frames), frames)
}

/// The frame of every contact in the configuration `u` at time `t`.
fn frames_of(model: &Model, u: &[f64], t: f64) -> Vec<Frame> {
    model
        .contacts
        .iter()
        .map(|c| c.frame(model, u, t))
        .collect()
}

/// Rows of B for every contact in its frame (docs/method.md section 1).
fn rows_of(model: &Model, frames: &[Frame]) -> Vec<SparseRow> {
    let mut rows = Vec::with_capacity(2 * frames.len());
    for (c, f) in model.contacts.iter().zip(frames) {
        let ContactRows { tangent, normal } = c.rows(&model.dofs, f);
        rows.extend(tangent);
        rows.push(normal);
    }
    rows
}

/// Sum of scaled sparse matrices of size `n`.
pub(crate) fn combine(
    terms: &[(&crate::assembly::SparseMatrix, f64)],
    n: usize,
) -> crate::assembly::SparseMatrix {
    let mut out = TripletAssembler::default();
    for (matrix, coef) in terms {
        for (j, col) in column_entries(matrix) {
            for (i, v) in col {
                out.add(i, j, coef * v);
            }
        }
    }
    out.build(n)
}

/// Columns of a compressed-column matrix as `(col, [(row, value)])`.
fn column_entries(
    a: &crate::assembly::SparseMatrix,
) -> impl Iterator<Item = (usize, Vec<(usize, f64)>)> + '_ {
    let s = a.symbolic();
    (0..a.ncols()).map(move |j| {
        let range = s.col_ptr()[j]..s.col_ptr()[j + 1];
        (j, range.map(|k| (s.row_idx()[k], a.val()[k])).collect())
    })
}

/// Block-diagonal matrix from per-contact dense blocks (rows x its own columns).
pub(crate) fn block_diagonal(blocks: &[Vec<Vec<f64>>], ncols: usize) -> Mat<f64> {
    let nrows = blocks.iter().map(Vec::len).sum();
    let mut out = Mat::zeros(nrows, ncols);
    let (mut r0, mut c0) = (0, 0);
    for b in blocks {
        for (i, row) in b.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                out[(r0 + i, c0 + j)] = v;
            }
        }
        r0 += b.len();
        c0 += b[0].len();
    }
    out
}

/// Replaces the all-ones covering vector by d = (1 + mu, 1 + mu, 1) per frictional
/// contact (1 per frictionless one): with ones, Lemke can end on a ray for mu > 1
/// although a solution exists, since w1 + w2 - 2 mu w3 = (d1 + d2 - 2 mu d3) z0
/// along the path (see [`CoveringVector::Custom`]).
fn with_friction_covering(lemke: Lemke, model: &Model) -> Lemke {
    covering_for(lemke, model.contacts.iter())
}

/// [`with_friction_covering`] for the LCP of `contacts` only.
pub(crate) fn covering_for<'a>(
    mut lemke: Lemke,
    contacts: impl Iterator<Item = &'a Contact> + Clone,
) -> Lemke {
    if lemke.covering == CoveringVector::Ones && contacts.clone().any(|c| c.is_frictional()) {
        let d = contacts
            .flat_map(|c| {
                let mu = c.friction;
                if c.is_frictional() {
                    vec![1.0 + mu, 1.0 + mu, 1.0]
                } else {
                    vec![1.0]
                }
            })
            .collect();
        lemke.covering = CoveringVector::Custom(d);
    }
    lemke
}

/// A failed contact LCP as a numerical error with advice.
pub(crate) fn lcp_failure(
    step: usize,
    time: f64,
    status: LcpStatus,
    pivots: usize,
    residual: f64,
) -> Error {
    let (what, hint) = match status {
        LcpStatus::RayTermination => (
            format!("the contact LCP has no solution that Lemke can find (ray termination after {pivots} pivots)"),
            "reduce dt, or the friction coefficient (existence is guaranteed only for small mu)",
        ),
        LcpStatus::MaxPivots => (
            format!("the contact LCP hit the pivot limit ({pivots} pivots)"),
            "raise lcp.max_pivots, or check for nearly parallel contact constraints",
        ),
        _ => (
            format!("the contact LCP failed numerically (residual {residual:.3e} after {pivots} pivots)"),
            "reduce dt; check for extreme ratios of stiffness or mass at the contact nodes",
        ),
    };
    Error::Numerical {
        step,
        time,
        what,
        hint: hint.into(),
    }
}
