//! The nonsmooth generalized-alpha scheme (NSGA: Chen, Acary, Virlez and Bruls 2013;
//! position and velocity constraints enforced together at t_n+1 as in Bruls, Acary
//! and Cardona 2014) on the condensed contact LCPs (docs/method.md section 5.15).
//!
//! The motion splits into a smooth part and jumps. One step solves three problems,
//! each in its own function:
//!
//! 1. `smooth_step`: the generalized-alpha step of section 5.14, with the PQP
//!    contact force only on the contacts in lasting contact (closed at t_n and not
//!    approaching); a contact that is hit is left free in this step, so no impact
//!    enters the acceleration a_n+1.
//! 2. `position_correction`: u_n+1 = u~ + U with M U = -B_n^T nu, the gap at
//!    t_n+1 >= 0 complementary to -nu >= 0 (frictionless, normal rows): a shift of
//!    the positions that changes neither v nor a.
//! 3. `velocity_jump`: v_n+1 = v~ + W with M W = -B^T Lambda on the contacts closed
//!    at t_n+1: Newton's impact law U_n+ + e U_n- >= 0 complementary to -Lambda_n and
//!    Coulomb's law at velocity level (the LCP of Moreau-Jean, section 5.10, on M).
//!
//! The corrections act through M^-1, so the scheme needs mass at every free dof.

use super::contact_solve::StepInput;
use super::generalized_alpha::{self, GeneralizedAlpha, StepStates};
use super::initial::{initial_state, resting_contact_forces};
use super::newmark::{self, Coefficients};
use super::products::{self, Products};
use super::work::{dot, StepMotion, Velocities};
use super::{lcp_failure, LcpRecord, State, StepReport, Work};
use crate::contact::condense::{Condensation, ContactOperator};
use crate::contact::{ContactRecord, ContactState, Frame, SparseRow};
use crate::error::{Error, Result};
use crate::fem::assembly::mul_add;
use crate::fem::model::Model;
use crate::lcp::{LcpStatus, Lemke};
use faer::Mat;

/// The nonsmooth generalized-alpha time loop.
#[derive(Clone)]
pub struct NonsmoothGeneralizedAlpha {
    model: Model,
    coefficients: Coefficients,
    alpha: GeneralizedAlpha,
    restitution: f64,
    lemke: Lemke,
    /// K0bar of generalized-alpha (section 5.14), for the smooth step.
    smooth: Condensation,
    /// M, for the position correction and the velocity jump.
    impulse: Condensation,
    /// The operators of the last active sets: smooth, position, velocity.
    operators: [Option<Cached>; 3],
    operator_builds: usize,
    state: State,
    step: usize,
    previous_load: Vec<f64>,
    /// The smooth contact forces p_n per row of B.
    previous_forces: Vec<f64>,
    products: Products,
    work: Work,
    gap_tol: f64,
    /// The frames at t_n.
    frames: Vec<Frame>,
}

/// A contact operator with the contacts and rows it was built for.
#[derive(Clone)]
struct Cached {
    active: Vec<usize>,
    rows: Vec<SparseRow>,
    op: ContactOperator,
}

/// Which of the three operators.
#[derive(Clone, Copy)]
enum Pass {
    Smooth = 0,
    Position = 1,
    Velocity = 2,
}

/// What the smooth step leaves: the smooth forces p_n+1 per row, the predicted gap
/// of every contact at t_n+1, and the LCP's record.
struct Smooth {
    forces: Vec<f64>,
    slips: Vec<f64>,
    gaps: Vec<f64>,
    lcp: Option<LcpRecord>,
}

/// A velocity jump: W over all dofs, the impulses of every contact that takes part
/// (their records, per contact), and the LCP's record.
struct Jump {
    change: Vec<f64>,
    impulses: Vec<Option<ContactRecord>>,
    lcp: Option<LcpRecord>,
}

/// The solution of one of the scheme's LCPs on the contacts `active`: the
/// multipliers (forces or impulses) p per active row, lambda, and Lemke's record.
struct Solved {
    p: Vec<f64>,
    lambda: Vec<f64>,
    record: LcpRecord,
}

impl NonsmoothGeneralizedAlpha {
    /// Generalized-alpha's K0bar and M factored and condensed onto the contact dofs,
    /// the initial state with the forces of the contacts resting at t = 0 (section 3).
    pub fn new(
        model: Model,
        alpha: GeneralizedAlpha,
        restitution: f64,
        dt: f64,
        lemke: Lemke,
    ) -> Result<Self> {
        if !(0.0..=1.0).contains(&restitution) {
            return Err(Error::Model(format!(
                "the restitution coefficient must be in [0, 1] (got {restitution})"
            )));
        }
        let coefficients = Coefficients::generalized_alpha(alpha, dt);
        let candidates = model.contacts.candidate_dofs(&model.dofs);
        let k0 = generalized_alpha::effective_stiffness(&model, &coefficients, alpha);
        let smooth = Condensation::new(k0, model.n_free(), &candidates).map_err(|_| {
            Error::Model(
                "the generalized-alpha effective stiffness is not positive definite".into(),
            )
        })?;
        let impulse = Condensation::new(model.mass.columns().clone(), model.n_free(), &candidates)
            .map_err(|_| {
                Error::Model(
                    "the nonsmooth generalized-alpha scheme needs mass at every free dof (its position correction and velocity jump act through M^-1): use remedy = \"none\" and give every node mass".into(),
                )
            })?;
        let gap_tol = 1e-12 * model.length_scale();
        let mut state = initial_state(&model)?;
        let previous_forces =
            resting_contact_forces(&model, &mut state, &candidates, &lemke, gap_tol)?;
        let frames = (model.contacts).frames(&model.nodes, &model.dofs, &state.u, 0.0);
        Ok(Self {
            previous_load: model.load_vector(0.0),
            products: Products::new(&model, &state),
            model,
            coefficients,
            alpha,
            restitution,
            lemke,
            smooth,
            impulse,
            operators: [None, None, None],
            operator_builds: 0,
            state,
            step: 0,
            previous_forces,
            work: Work::default(),
            gap_tol,
            frames,
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    /// Contact operators built, over the three passes.
    pub fn operator_builds(&self) -> usize {
        self.operator_builds
    }

    /// The report of the initial state: contacts closed within round-off of zero gap.
    pub fn initial_report(&self) -> StepReport {
        let set = &self.model.contacts;
        let contacts = set.resting_records(&self.frames, &self.previous_forces, self.gap_tol);
        self.report(contacts, None)
    }

    /// Advances one step (docs/method.md section 5.15): the smooth step, the
    /// position correction, the velocity jump, then the energy terms and the frames.
    pub fn step(&mut self) -> Result<StepReport> {
        let step = self.step + 1;
        let dt = self.coefficients.dt;
        let t = step as f64 * dt;
        let model = &self.model;
        let (rows, frames) =
            (model.contacts).rows_at(&model.nodes, &model.dofs, &self.state.u, t - dt);
        let delta_hat = model.contacts.delta_hat(&frames, t - dt, t);
        let geometry = (&rows[..], &frames[..], &delta_hat[..]);
        let (mut lasting, hit) = self.closed_at_start(geometry);
        let mut impulses = vec![None; self.model.contacts.len()];
        let mut start_lcp = None;
        if !hit.is_empty() {
            // Newton's law at t_n+: contacts closed and approaching at the start (only
            // at t = 0: every step ends with the jump of the contacts it closes)
            let v = self.state.v.clone();
            let jump = self.velocity_jump(step, t, geometry, &hit, &v)?;
            self.apply_corrections(&[], &jump.change);
            impulses = jump.impulses;
            start_lcp = jump.lcp;
            lasting.extend(hit);
            lasting.sort_unstable();
        }
        let (v_old, a_old) = (self.state.v.clone(), self.state.a.clone());
        let load = self.model.load_vector(t);
        let mut du = self.state.prescribed_increment(&self.model, t);
        let smooth = self.smooth_step(step, t, (&rows, &delta_hat), &lasting, &load, &mut du)?;
        self.account_smooth(&du, (&v_old, &a_old), &load, &rows, &smooth.forces);

        // the predicted gaps close: the position correction, then the jump
        let closed: Vec<usize> = (0..self.model.contacts.len())
            .filter(|&k| smooth.gaps[k] <= self.gap_tol)
            .collect();
        let (shift, gaps) = self.position_correction(step, t, &rows, &closed, &smooth.gaps)?;
        let touching: Vec<usize> = closed
            .iter()
            .copied()
            .filter(|&k| gaps[k] <= self.gap_tol)
            .collect();
        let jump = self.velocity_jump(step, t, geometry, &touching, &v_old)?;
        self.apply_corrections(&shift, &jump.change);
        add_impulses(&mut impulses, &jump.impulses);

        self.previous_load = load;
        self.previous_forces.clone_from(&smooth.forces);
        self.state.t = t;
        self.step = step;
        let model = &self.model;
        self.frames = (model.contacts).frames(&model.nodes, &model.dofs, &self.state.u, t);
        let records = self.records(&smooth, &impulses);
        let lcp = [start_lcp, smooth.lcp, jump.lcp]
            .into_iter()
            .flatten()
            .reduce(|a, b| LcpRecord {
                pivots: a.pivots + b.pivots,
                residual: a.residual.max(b.residual),
            });
        Ok(self.report(records, lcp))
    }

    /// The contacts closed at t_n (gap within round-off), split into those in lasting
    /// contact, which keep the smooth PQP force, and those approaching, which are hit
    /// at t_n: relative normal velocity U_n = B_n v_n + w_n below -gap_tol/dt (the
    /// approach that would close less than the gap tolerance in a step; w_n the
    /// counterpart's velocity from delta_hat).
    fn closed_at_start(
        &self,
        (rows, frames, delta_hat): (&[SparseRow], &[Frame], &[f64]),
    ) -> (Vec<usize>, Vec<usize>) {
        let dt = self.coefficients.dt;
        let (mut lasting, mut hit) = (Vec::new(), Vec::new());
        for (s, f) in self.model.contacts.slots().iter().zip(frames) {
            if f.gap > self.gap_tol {
                continue;
            }
            let n = s.normal();
            let rate = dot_row(&rows[n], &self.state.v) + (delta_hat[n] - f.gap) / dt;
            if rate >= -self.gap_tol / dt {
                lasting.push(s.contact);
            } else {
                hit.push(s.contact);
            }
        }
        (lasting, hit)
    }

    /// Sub-problem 1 (docs/method.md section 5.15): the generalized-alpha step
    /// K0bar du = Rbar - B_L^T p_n+1 of section 5.14 with the PQP LCP on the lasting
    /// contacts L only, then the Newmark update of a and v. Returns the smooth
    /// forces and the predicted gap g~ = delta_n + B_n du + motion of every contact.
    fn smooth_step(
        &mut self,
        step: usize,
        t: f64,
        (rows, delta_hat): (&[SparseRow], &[f64]),
        lasting: &[usize],
        load: &[f64],
        du: &mut [f64],
    ) -> Result<Smooth> {
        let input = StepInput {
            model: &self.model,
            delta_hat,
            previous_forces: &self.previous_forces,
            load,
            previous_load: &self.previous_load,
            gap_tol: self.gap_tol,
            step,
            t,
        };
        let (c, alpha) = (&self.coefficients, self.alpha);
        let rbar = generalized_alpha::residual(c, alpha, &self.products, &input, rows, &self.state);
        let mut free = self.smooth.forward(&rbar, du);
        let set = &self.model.contacts;
        let mut forces = vec![0.0; rows.len()];
        let mut slips = vec![0.0; set.len()];
        let mut lcp = None;
        if !lasting.is_empty() {
            let sub = set.select_rows(rows, lasting);
            let s_free = strain(&sub, du, &set.select_rows(delta_hat, lasting));
            let solved = self.solve(Pass::Smooth, lasting, sub, &s_free, (step, t))?;
            let op = self.op(Pass::Smooth);
            op.apply_forces(&self.smooth, &solved.p, &mut free);
            let set = &self.model.contacts;
            scatter(set, lasting, &solved.p, &mut forces);
            let records = set.records(lasting, &solved.p, &solved.lambda, self.gap_tol);
            for (&k, r) in lasting.iter().zip(&records) {
                slips[k] = r.slip;
            }
            lcp = Some(solved.record);
        }
        self.smooth.back(free, du);
        newmark::update(&self.coefficients, &mut self.state, du);
        let solved = products::Solved {
            rbar: &rbar,
            rows,
            forces: &forces,
        };
        let (model, c) = (&self.model, &self.coefficients);
        (self.products).update(model, c, step, Some(&solved), &self.state, du);
        let set = &self.model.contacts;
        let strains = strain(rows, du, delta_hat);
        let gaps = set.slots().iter().map(|s| strains[s.normal()]).collect();
        Ok(Smooth {
            forces,
            slips,
            gaps,
            lcp,
        })
    }

    /// The smooth step's work terms (docs/method.md sections 3 and 5.14): external,
    /// viscous and trapezoidal contact work of the smooth forces, and generalized-
    /// alpha's algorithmic dissipation, so that the smooth step alone closes the
    /// balance exactly.
    fn account_smooth(
        &mut self,
        du: &[f64],
        (v_old, a_old): (&[f64], &[f64]),
        load: &[f64],
        rows: &[SparseRow],
        forces: &[f64],
    ) {
        let model = &self.model;
        let states = StepStates {
            du,
            v: (v_old, &self.state.v),
            a: (a_old, &self.state.a),
            load: (&self.previous_load, load),
            forces: (&self.previous_forces, forces),
        };
        let (c, products) = (&self.coefficients, &self.products);
        self.work.algorithmic += generalized_alpha::algorithmic_dissipation(
            model, c, self.alpha, rows, &states, products,
        );
        let motion = StepMotion {
            du,
            velocities: Velocities::Newmark,
            v_new: &self.state.v,
            load,
            previous_load: &self.previous_load,
        };
        let dt = self.coefficients.dt;
        let contact = (rows, forces, &self.previous_forces[..]);
        (self.work).add_step(model, dt, &motion, contact, products);
    }

    /// Sub-problem 2 (docs/method.md section 5.15): the position correction U = -M^-1
    /// B_n^T nu on the normal rows of the contacts `closed` (predicted gap g~ <= 0),
    /// the LCP gap = g~ + B_n U >= 0, -nu >= 0, complementary (A = G = I). Returns U
    /// over all dofs and the gap of every contact after it.
    fn position_correction(
        &mut self,
        step: usize,
        t: f64,
        rows: &[SparseRow],
        closed: &[usize],
        predicted: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        let n = self.model.n_dofs();
        let mut gaps = predicted.to_vec();
        let mut shift = vec![0.0; n];
        if closed.is_empty() {
            return Ok((shift, gaps));
        }
        let set = &self.model.contacts;
        let normal: Vec<SparseRow> = closed
            .iter()
            .map(|&k| rows[set.slot(k).normal()].clone())
            .collect();
        let g: Vec<f64> = closed.iter().map(|&k| predicted[k]).collect();
        let solved = self.solve(Pass::Position, closed, normal, &g, (step, t))?;
        self.correction(Pass::Position, &solved.p, &mut shift);
        for (&k, gap) in closed.iter().zip(&solved.lambda) {
            gaps[k] = *gap;
        }
        Ok((shift, gaps))
    }

    /// Sub-problem 3 (docs/method.md section 5.15): the velocity jump W = -M^-1 B^T
    /// Lambda on the contacts `touching` at t_n+1, the LCP of section 4 at velocity
    /// level with s_free = B v~ + w + {0, e min(U_n-, 0)}: Newton's law with the
    /// restitution e on the relative normal velocity U_n- = B_n v_n + w_n at t_n, and
    /// Coulomb's law on the tangential velocity (w: the counterpart's velocity from
    /// delta_hat over dt). Returns W, the impulses of every contact (per row of B)
    /// with their records, and the LCP's record.
    fn velocity_jump(
        &mut self,
        step: usize,
        t: f64,
        (rows, frames, delta_hat): (&[SparseRow], &[Frame], &[f64]),
        touching: &[usize],
        v_old: &[f64],
    ) -> Result<Jump> {
        let set = &self.model.contacts;
        let mut jump = vec![0.0; self.model.n_dofs()];
        let mut impulses = vec![None; set.len()];
        if touching.is_empty() {
            return Ok(Jump {
                change: jump,
                impulses,
                lcp: None,
            });
        }
        let dt = self.coefficients.dt;
        let mut w = Vec::new();
        for &k in touching {
            let s = set.slot(k);
            let n = s.normal();
            let counterpart = (delta_hat[n] - frames[k].gap) / dt;
            let approach = dot_row(&rows[n], v_old) + counterpart;
            if let Some(r) = s.tangent() {
                w.push(delta_hat[r] / dt);
            }
            w.push(counterpart + self.restitution * approach.min(0.0));
        }
        let sub = set.select_rows(rows, touching);
        let s_free = strain(&sub, &self.state.v, &w);
        let solved = self.solve(Pass::Velocity, touching, sub, &s_free, (step, t))?;
        self.correction(Pass::Velocity, &solved.p, &mut jump);
        let set = &self.model.contacts;
        let records = set.records(touching, &solved.p, &solved.lambda, self.gap_tol);
        for (&k, r) in touching.iter().zip(records) {
            impulses[k] = Some(r);
        }
        Ok(Jump {
            change: jump,
            impulses,
            lcp: Some(solved.record),
        })
    }

    /// u_n+1 = u~ + U and v_n+1 = v~ + W (a_n+1 stays the smooth one), with their
    /// energies (docs/method.md section 5.15): the position correction changes the
    /// strain energy by U^T K u~ + U^T K U / 2, booked as contact work; the jump
    /// changes the kinetic energy by W^T M v~ + W^T M W / 2, booked (negated) as the
    /// impact dissipation. The products of the state (docs/method.md section 4.7)
    /// are formed afresh for the next residual: the corrections are not Newmark's
    /// update, and K du from the smooth system would lose digits on a body with
    /// little stiffness.
    fn apply_corrections(&mut self, shift: &[f64], jump: &[f64]) {
        let model = &self.model;
        if shift.iter().any(|&x| x != 0.0) {
            self.work.contact += position_work(model, &self.state.u, shift);
            (self.state.u.iter_mut().zip(shift)).for_each(|(u, s)| *u += s);
        }
        if jump.iter().any(|&x| x != 0.0) {
            self.work.impact -= jump_energy(model, &self.state.v, jump);
            (self.state.v.iter_mut().zip(jump)).for_each(|(v, w)| *v += w);
        }
        self.products.form(model, &self.state);
    }

    /// Per-contact records at t_n+1: the normal and tangential force are the smooth
    /// force plus the impulse over dt (the mean force of the jump), the gap from the
    /// frames at u_n+1, closed where that gap is within round-off of zero.
    fn records(&self, smooth: &Smooth, impulses: &[Option<ContactRecord>]) -> Vec<ContactRecord> {
        let dt = self.coefficients.dt;
        let set = &self.model.contacts;
        (set.slots().iter().zip(&self.frames).zip(impulses))
            .map(|((s, f), imp)| {
                let p = &smooth.forces;
                let mut rec = ContactRecord {
                    normal_force: p[s.normal()],
                    tangential_force: s.tangent().map_or(0.0, |r| p[r]),
                    gap: f.gap,
                    slip: smooth.slips[s.contact],
                    state: ContactState::Open,
                };
                if let Some(i) = imp {
                    rec.normal_force += i.normal_force / dt;
                    rec.tangential_force += i.tangential_force / dt;
                    rec.slip += i.slip * dt;
                }
                let frictional = set.law(s.contact).is_frictional();
                rec.state = closed_state(frictional, f.gap, rec.slip, self.gap_tol);
                rec
            })
            .collect()
    }

    /// Solves the LCP of `pass` on the contacts `active` with rows `rows` (their
    /// operator rebuilt only when the contacts or rows change) for the free strain
    /// `s_free`: lambda, and p = W^-1 (s_free - G^T lambda). The smooth step and the
    /// jump take the contacts' laws (A, G) and Lemke's friction covering vector; the
    /// position correction is frictionless on the normal rows (A = G = I).
    fn solve(
        &mut self,
        pass: Pass,
        active: &[usize],
        rows: Vec<SparseRow>,
        s_free: &[f64],
        (step, t): (usize, f64),
    ) -> Result<Solved> {
        let set = &self.model.contacts;
        let lemke = match pass {
            Pass::Position => self.lemke.clone(),
            Pass::Smooth | Pass::Velocity => set.with_covering(self.lemke.clone(), active),
        };
        let slot = &mut self.operators[pass as usize];
        let fresh = !slot
            .as_ref()
            .is_some_and(|c| c.active == active && c.rows == rows);
        if fresh {
            let cond = match pass {
                Pass::Smooth => &self.smooth,
                Pass::Position | Pass::Velocity => &self.impulse,
            };
            let (a, g) = match pass {
                Pass::Position => (
                    Mat::identity(rows.len(), rows.len()),
                    Mat::identity(rows.len(), rows.len()),
                ),
                Pass::Smooth | Pass::Velocity => set.law_matrices(active),
            };
            let op = cond
                .operator(rows.clone(), a, g)
                .map_err(|_| Error::Numerical {
                    step,
                    time: t,
                    what: "the active contact constraints are linearly dependent".into(),
                    hint: "check for two contact nodes on the same dofs".into(),
                })?;
            *slot = Some(Cached {
                active: active.to_vec(),
                rows,
                op,
            });
            self.operator_builds += 1;
        }
        let op = self.op(pass);
        let sol = lemke.solve(op.lcp_matrix().as_ref(), &op.lcp_vector(s_free));
        if sol.status != LcpStatus::Solved {
            return Err(lcp_failure(step, t, sol.status, sol.pivots, sol.residual));
        }
        Ok(Solved {
            p: op.forces(s_free, &sol.z),
            record: LcpRecord {
                pivots: sol.pivots,
                residual: sol.residual,
            },
            lambda: sol.z,
        })
    }

    fn op(&self, pass: Pass) -> &ContactOperator {
        &self.operators[pass as usize].as_ref().expect("built").op
    }

    /// -M^-1 B^T p on the free dofs for the multipliers `p` of `pass`'s operator (the
    /// back substitution of -Y B_c^T p alone), into `out`.
    fn correction(&self, pass: Pass, p: &[f64], out: &mut [f64]) {
        let mut inc = self.impulse.zero_increment();
        self.op(pass).apply_forces(&self.impulse, p, &mut inc);
        self.impulse.back(inc, out);
    }

    fn report(&self, contacts: Vec<ContactRecord>, lcp: Option<LcpRecord>) -> StepReport {
        let state = &self.state;
        (self.products).report(state, self.step, contacts, lcp, self.work)
    }
}

/// Adds the impulses of a second jump in the step to those of the first.
fn add_impulses(total: &mut [Option<ContactRecord>], more: &[Option<ContactRecord>]) {
    for (t, m) in total.iter_mut().zip(more) {
        match (t.as_mut(), m) {
            (Some(t), Some(m)) => {
                t.normal_force += m.normal_force;
                t.tangential_force += m.tangential_force;
                t.slip += m.slip;
            }
            (None, Some(m)) => *t = Some(*m),
            (_, None) => {}
        }
    }
}

/// The strain energy change of the position correction U from u~:
/// U^T K u~ + U^T K U / 2 (docs/method.md section 5.15).
fn position_work(model: &Model, u: &[f64], shift: &[f64]) -> f64 {
    let mid: Vec<f64> = u.iter().zip(shift).map(|(u, s)| u + 0.5 * s).collect();
    let mut k_mid = vec![0.0; u.len()];
    mul_add(&model.stiffness, &mid, 1.0, &mut k_mid);
    dot(shift, &k_mid)
}

/// The kinetic energy change of the velocity jump W from v~:
/// W^T M v~ + W^T M W / 2 (docs/method.md section 5.15).
fn jump_energy(model: &Model, v: &[f64], jump: &[f64]) -> f64 {
    let mid: Vec<f64> = v.iter().zip(jump).map(|(v, w)| v + 0.5 * w).collect();
    let mut m_mid = vec![0.0; v.len()];
    mul_add(&model.mass, &mid, 1.0, &mut m_mid);
    dot(jump, &m_mid)
}

/// The state of a contact at t_n+1 from its gap and its slip over the step.
fn closed_state(frictional: bool, gap: f64, slip: f64, gap_tol: f64) -> ContactState {
    if gap > gap_tol {
        ContactState::Open
    } else if !frictional {
        ContactState::Closed
    } else if slip.abs() > gap_tol {
        ContactState::Slip
    } else {
        ContactState::Stick
    }
}

/// s = B x + shift for the rows `rows`.
fn strain(rows: &[SparseRow], x: &[f64], shift: &[f64]) -> Vec<f64> {
    rows.iter()
        .zip(shift)
        .map(|(row, s)| s + dot_row(row, x))
        .collect()
}

/// The forces `p` of the active rows of `active` into `out` (one per row of B).
fn scatter(set: &crate::contact::ContactSet, active: &[usize], p: &[f64], out: &mut [f64]) {
    let rows = active.iter().flat_map(|&k| set.slot(k).rows.clone());
    for (r, &x) in rows.zip(p) {
        out[r] = x;
    }
}

fn dot_row(row: &SparseRow, x: &[f64]) -> f64 {
    row.iter().map(|&(d, c)| c * x[d]).sum()
}
