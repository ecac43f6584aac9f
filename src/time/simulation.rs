//! The PQP Newmark time loop (docs/method.md sections 3 and 4.6): set up once, then
//! one step after the other.

use super::contact_solve::{
    ContactSolver, Diagnostics, LcpExport, SolveBuffers, Solved, StepInput,
};
use super::generalized_alpha::{self, GeneralizedAlpha, StepStates};
use super::initial::{initial_state, resting_contact_forces};
use super::newmark::{self, Coefficients, Newmark};
use super::operators::{Operators, WarmStart};
use super::products::{self, Products};
use super::scheme::Carried;
use super::work::{StepMotion, Velocities};
use super::{stabilized, LcpRecord, LcpSettings, Scheme, State, StepReport};
use super::{StepTimes, Work};
use crate::contact::closest::Placed;
use crate::contact::condense::{Condensation, ContactOperator};
use crate::contact::{ContactRecord, Frame};
use crate::error::{Error, Result};
use crate::fem::model::Model;
use crate::lcp::{LcpMethod, Robust};

/// The time loop's state: model, integrator, cached condensation, current state.
#[derive(Clone)]
pub struct Simulation {
    model: Model,
    coefficients: Coefficients,
    scheme: Scheme,
    solver: ContactSolver,
    state: State,
    step: usize,
    gap_tol: f64,
    work: Work,
    /// Contact forces p (one per contact row) of the previous step.
    previous_forces: Vec<f64>,
    /// External load P at the previous step.
    previous_load: Vec<f64>,
    products: Products,
    /// The contact frames in the current configuration (u at t), evaluated once per
    /// step: for the gaps it reports and the rows of the next step.
    frames: Vec<Frame>,
    /// The vectors of the last step (P_k, delta_hat, du, Rbar, p_k), in which the next
    /// one writes its own: a step allocates none of them.
    buffers: StepBuffers,
}

/// The vectors a step fills (their previous values are never read).
#[derive(Clone, Default)]
struct StepBuffers {
    load: Vec<f64>,
    delta_hat: Vec<f64>,
    du: Vec<f64>,
    rbar: Vec<f64>,
    /// p_k per row of B.
    forces: Vec<f64>,
    /// The rigid surfaces placed at t_k for the frames
    /// ([`crate::contact::ContactSet::frames_into`]).
    placed: Vec<Placed>,
    /// The rigid surfaces' increments d(t_k) - d(t_k-1) for delta_hat
    /// ([`crate::contact::ContactSet::delta_hat_into`]).
    motions: Vec<[f64; 2]>,
}

impl Simulation {
    /// Newmark's coefficients, the initial state (docs/method.md section 3), K0bar
    /// factored and condensed onto the contact rows (sections 3, 4.2, 4.7), and the
    /// forces of the contacts resting at t = 0. The per-step LCPs are solved by
    /// `lcp`'s solver, Lemke (alone or as the first stage of [`Robust`]) with the
    /// friction covering vector, and exported if `lcp.export` is set
    /// ([`LcpSettings::export`]).
    pub fn new(
        model: Model,
        newmark: Newmark,
        scheme: Scheme,
        dt: f64,
        lcp: &LcpSettings,
    ) -> Result<Self> {
        scheme.check(newmark)?;
        Self::with_coefficients(model, Coefficients::new(newmark, dt), scheme, lcp)
    }

    /// The generalized-alpha method (docs/method.md section 5.14) with the PQP or the
    /// penalty law; mass redistribution is a choice of the model's mass matrix and
    /// composes. The contact-stabilised scheme is refused: its corrector is the
    /// trapezoidal step with the previous contact force dropped, which the
    /// alpha-weighted balance (p_n weighted by alpha_f) does not reduce to.
    pub fn generalized_alpha(
        model: Model,
        alpha: GeneralizedAlpha,
        scheme: Scheme,
        dt: f64,
        lcp: &LcpSettings,
    ) -> Result<Self> {
        if scheme == Scheme::ContactStabilized {
            return Err(Error::Model(
                "the contact-stabilised scheme is defined for the trapezoidal rule only, not for generalized-alpha: use the remedy \"mass_redistribution\" or \"none\"".into(),
            ));
        }
        scheme.check(alpha.newmark())?;
        let coefficients = Coefficients::generalized_alpha(alpha, dt);
        Self::with_coefficients(model, coefficients, scheme, lcp)
    }

    fn with_coefficients(
        model: Model,
        coefficients: Coefficients,
        scheme: Scheme,
        lcp: &LcpSettings,
    ) -> Result<Self> {
        let mut state = initial_state(&model)?;
        let method = covered(lcp.method(), &model);
        let ops = Operators::new(&model, &coefficients, scheme, &state.u, method)?;
        let lemke = lcp.lemke();
        let gap_tol = 1e-12 * model.length_scale();
        let previous_forces = match scheme {
            Scheme::Newmark => resting_contact_forces(
                &model,
                &mut state,
                &model.contacts.candidate_dofs(&model.dofs),
                &lemke,
                gap_tol,
            )?,
            // the contact-stabilised scheme does not carry the previous force; a
            // penalty spring at zero gap carries none
            Scheme::ContactStabilized | Scheme::Penalty { .. } => {
                vec![0.0; ops.operator.n_rows()]
            }
        };
        let warm = WarmStart::new(ops.law.0.nrows());
        Ok(Self {
            previous_load: model.load_vector(0.0),
            products: Products::new(&model, &state),
            frames: ops.frames.clone(),
            solver: ContactSolver {
                ops,
                warm,
                reaction_over_all: lcp.reaction_over_all,
                diag: Diagnostics {
                    export: lcp.export.clone().map(LcpExport::new),
                    ..Diagnostics::default()
                },
                buffers: SolveBuffers::default(),
            },
            buffers: StepBuffers::default(),
            coefficients,
            scheme,
            previous_forces,
            state,
            step: 0,
            gap_tol,
            work: Work::default(),
            model,
        })
    }

    /// Advances one step (docs/method.md section 4.6): the contact operators of the
    /// current frames, delta_hat and the load P_k, the scheme's step, then the work
    /// terms, K u and the frames at t_k.
    pub fn step(&mut self) -> Result<StepReport> {
        let step = self.step + 1;
        let t = step as f64 * self.coefficients.dt;
        let stabilized = self.scheme == Scheme::ContactStabilized;
        let alpha = self.coefficients.alpha;
        // v_k, kept for the stabilised scheme's jump and generalized-alpha's
        // dissipation (which needs a_k too)
        let v_old = (stabilized || alpha.is_some()).then(|| self.state.v.clone());
        let a_old = alpha.map(|_| self.state.a.clone());
        self.solver.ops.follow(&self.model, &self.frames, step, t)?;
        self.delta_hat(t);
        let StepBuffers {
            load,
            delta_hat,
            du,
            rbar,
            ..
        } = &mut self.buffers;
        // an unloaded model's P is zero at every t: the step's two load vectors,
        // written only here and at the start (swapped after each step), stay zero
        if load.len() != self.model.n_dofs() || !self.model.is_unloaded() {
            self.model.load_vector_into(t, load);
        }
        let mut du = std::mem::take(du);
        self.state
            .prescribed_increment_into(&self.model, t, &mut du);
        let input = StepInput {
            model: &self.model,
            delta_hat,
            load,
            previous_load: &self.previous_load,
            previous_forces: &self.previous_forces,
            gap_tol: self.gap_tol,
            step,
            t,
        };
        let (c, products, solver) = (&self.coefficients, &self.products, &mut self.solver);
        let state = &mut self.state;
        let solved = match (self.scheme, alpha) {
            (Scheme::ContactStabilized, _) => {
                stabilized::step(c, products, solver, state, &input, &mut du)?
            }
            (_, Some(alpha)) => {
                generalized_alpha::step(c, alpha, products, solver, state, &input, &mut du)?
            }
            (Scheme::Newmark | Scheme::Penalty { .. }, None) => {
                let rbar = std::mem::take(rbar);
                newmark::step(c, products, solver, state, &input, (&mut du, rbar))?
            }
        };
        let mut forces = std::mem::take(&mut self.buffers.forces);
        (self.model.contacts).row_forces_into(&solved.records, &mut forces);
        let rows = self.solver.ops.operator.rows();
        let system = match &solved.carried {
            Carried::Rbar(rbar) => Some(products::Solved {
                rbar,
                rows,
                forces: &forces,
            }),
            Carried::PredictorVelocity(_) => None,
        };
        let (model, c) = (&self.model, &self.coefficients);
        (self.products).update(model, c, step, system.as_ref(), &self.state, &du);
        if let (Some(alpha), Some(v_old), Some(a_old)) = (alpha, &v_old, &a_old) {
            let states = StepStates {
                du: &du,
                v: (v_old, &self.state.v),
                a: (a_old, &self.state.a),
                load: (&self.previous_load, &self.buffers.load),
                forces: (&self.previous_forces, &forces),
            };
            self.work.algorithmic += generalized_alpha::algorithmic_dissipation(
                model,
                c,
                alpha,
                rows,
                &states,
                &self.products,
            );
        }
        self.account_work(&du, v_old.as_deref(), &solved, &forces);
        std::mem::swap(&mut self.previous_load, &mut self.buffers.load);
        let Solved {
            records,
            lcp,
            carried,
        } = solved;
        if let Carried::Rbar(rbar) = carried {
            self.buffers.rbar = rbar;
        }
        self.buffers.du = du;
        self.buffers.forces = forces;
        Ok(self.finish(step, t, records, lcp))
    }

    /// The state at t_k and its frames, which give the reported gaps of the step's
    /// contact `records`.
    fn finish(
        &mut self,
        step: usize,
        t: f64,
        mut records: Vec<ContactRecord>,
        lcp: Option<LcpRecord>,
    ) -> StepReport {
        self.state.t = t;
        self.step = step;
        let (model, u) = (&self.model, &self.state.u);
        let (frames, placed) = (&mut self.frames, &mut self.buffers.placed);
        (model.contacts).frames_into(&model.nodes, &model.dofs, u, t, frames, placed);
        for (rec, f) in records.iter_mut().zip(&self.frames) {
            rec.gap = f.gap;
        }
        self.report(records, lcp)
    }

    /// delta_hat of every contact in the frames at t_k-1 with its counterpart's
    /// prescribed motion to `t` (docs/method.md sections 1 and 5.1), into the step's
    /// vector. Penalty contact carries the tangential force: its trial value
    /// p_t,k + eps s_t enters as the shift p_t,k / eps of the tangent entry
    /// (docs/penalty.md).
    fn delta_hat(&mut self, t: f64) {
        let (model, dt) = (&self.model, self.coefficients.dt);
        let StepBuffers {
            delta_hat, motions, ..
        } = &mut self.buffers;
        (model.contacts).delta_hat_into(&self.frames, t - dt, t, motions, delta_hat);
        if let Scheme::Penalty { .. } = self.scheme {
            let compliance = self.solver.ops.compliance;
            for r in model.contacts.slots().iter().filter_map(|s| s.tangent()) {
                delta_hat[r] += compliance * self.previous_forces[r];
            }
        }
    }

    /// Adds the step's work terms ([`Work::add_step`]) under the step's load P_k,
    /// then keeps its `forces` (per row of B) as p_k-1 of the next step.
    fn account_work(&mut self, du: &[f64], v_old: Option<&[f64]>, solved: &Solved, forces: &[f64]) {
        let velocities = match &solved.carried {
            Carried::Rbar(_) => Velocities::Newmark,
            Carried::PredictorVelocity(v_start) => Velocities::Stabilized {
                v_old: v_old.expect("v_k is kept for the stabilised scheme"),
                v_start,
            },
        };
        let motion = StepMotion {
            du,
            velocities,
            v_new: &self.state.v,
            load: &self.buffers.load,
            previous_load: &self.previous_load,
        };
        let rows = self.solver.ops.operator.rows();
        (self.work).add_step(
            &self.model,
            self.coefficients.dt,
            &motion,
            (rows, forces, &self.previous_forces),
            &self.products,
        );
        for (previous, p) in self.previous_forces.iter_mut().zip(forces) {
            *previous = *p;
        }
    }

    /// Continues from `state` (u, v, a at its t, on a step of this run's dt) instead
    /// of the current one, as if the previous step had carried no contact force and
    /// the load at t: K u and the frames are evaluated from it. For checks of a
    /// scheme's amplification matrix, and restarts of contact-free runs.
    pub fn with_state(mut self, state: State) -> Self {
        self.step = (state.t / self.coefficients.dt).round() as usize;
        self.previous_load = self.model.load_vector(state.t);
        self.previous_forces.fill(0.0);
        self.products = Products::new(&self.model, &state);
        self.frames =
            (self.model.contacts).frames(&self.model.nodes, &self.model.dofs, &state.u, state.t);
        self.state = state;
        self
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    /// The contact operator of the current contact rows.
    pub fn operator(&self) -> &ContactOperator {
        &self.solver.ops.operator
    }

    /// The factored K0bar and its condensation on the contact dofs.
    pub fn condensation(&self) -> &Condensation {
        &self.solver.ops.condensation
    }

    /// How many contact operators (W and its factor) were built: one at the start,
    /// plus one at every step whose contact rows (pairing or frames) changed beyond
    /// round-off.
    pub fn operator_builds(&self) -> usize {
        self.solver.ops.generation
    }

    /// Wall time spent in the parts of the steps so far.
    pub fn times(&self) -> StepTimes {
        self.solver.diag.times
    }

    /// What to try when the run diverges: a smaller dt and, for parameters that
    /// make Newmark only conditionally stable (beta < gamma/2, docs/method.md
    /// section 3), the unconditionally stable range.
    pub fn divergence_hint(&self) -> String {
        let Newmark { beta, gamma } = self.coefficients.newmark;
        let penalty = match self.scheme {
            Scheme::Penalty { .. } => ", or a smaller penalty stiffness",
            Scheme::Newmark | Scheme::ContactStabilized => "",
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

    /// The report of the initial state (step 0): contacts closed when their gap is
    /// within round-off of zero, no forces.
    pub(crate) fn initial_report(&self) -> StepReport {
        let set = &self.model.contacts;
        let contacts = set.resting_records(&self.frames, &self.previous_forces, self.gap_tol);
        self.report(contacts, None)
    }

    fn report(&self, contacts: Vec<ContactRecord>, lcp: Option<LcpRecord>) -> StepReport {
        let state = &self.state;
        (self.products).report(state, self.step, contacts, lcp, self.work)
    }
}

/// `method` with the friction covering vector in its Lemke stage (Lemke alone or the
/// first stage of [`Robust`]; docs/method.md section 4.5).
fn covered(method: LcpMethod, model: &Model) -> LcpMethod {
    match method {
        LcpMethod::Lemke(l) => LcpMethod::Lemke(model.contacts.with_all_covering(l)),
        LcpMethod::Robust(r) => LcpMethod::Robust(Robust {
            lemke: model.contacts.with_all_covering(r.lemke.clone()),
            ..r
        }),
        other => other,
    }
}
