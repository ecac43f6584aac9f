//! Moreau-Jean time stepping (Jean 1999; Acary and Brogliato 2008, ch. 10): the
//! velocity-impulse method of the non-smooth dynamics codes, with the same
//! condensation and LCP as the PQP solver, for comparison.
//!
//! With the theta-method on the smooth forces, one step is
//!   Mhat (v_free - v_k) = h [theta P_k+1 + (1 - theta) P_k] - h C v_k - h K (u_k + h theta v_k),
//!   Mhat = M + h theta C + h^2 theta^2 K,
//!   v_k+1 = v_free - Mhat^-1 B^T p,   u_k+1 = u_k + h [theta v_k+1 + (1 - theta) v_k],
//! where p are the contact impulses over the step of the contacts whose predicted gap
//! g_k + (h/2) U_n,k is closed. Their relative velocities U = B v_k+1 + w (w from the
//! counterpart's motion) obey Newton's impact law with restitution e and Coulomb's law
//! at velocity level: the LCP of docs/method.md section 4 with W = B Mhat^-1 B^T and
//! s_free = B v_free + w + {0, e U_n,k} in place of the displacement increments.

use crate::contact::condense::{Condensation, ContactOperator};
use crate::contact::reaction::solve_reaction;
use crate::contact::step_lcp::ContactSolution;
use crate::contact::{ContactRecord, ContactState, Law, SparseRow};
use crate::error::{Error, Result};
use crate::fem::assembly::{combine, mul_add};
use crate::fem::model::Model;
use crate::lcp::{LcpSolution, LcpStatus, Lemke};
use crate::time::{lcp_failure, LcpRecord, State, StepReport, Work};

/// The Moreau-Jean time loop.
#[derive(Clone)]
pub struct MoreauJean {
    model: Model,
    h: f64,
    theta: f64,
    restitution: f64,
    lemke: Lemke,
    condensation: Condensation,
    /// The operator of the current active set, with the contacts it covers.
    operator: Option<(Vec<usize>, Vec<SparseRow>, ContactOperator)>,
    operator_builds: usize,
    state: State,
    step: usize,
    previous_load: Vec<f64>,
    work: Work,
    gap_tol: f64,
}

impl MoreauJean {
    /// Factors Mhat once and condenses it onto every contact dof.
    pub fn new(model: Model, h: f64, theta: f64, restitution: f64, lemke: Lemke) -> Result<Self> {
        if !(0.5..=1.0).contains(&theta) {
            return Err(Error::Model(format!(
                "Moreau-Jean needs 1/2 <= theta <= 1 (got {theta})"
            )));
        }
        if !(0.0..=1.0).contains(&restitution) {
            return Err(Error::Model(format!(
                "the restitution coefficient must be in [0, 1] (got {restitution})"
            )));
        }
        let mhat = combine(
            &[
                (&model.mass, 1.0),
                (&model.damping, h * theta),
                (&model.stiffness, h * h * theta * theta),
            ],
            model.n_dofs(),
        );
        let candidates = model.contacts.candidate_dofs(&model.dofs);
        let condensation = Condensation::new(mhat, model.n_free(), &candidates).map_err(|_| {
            Error::Model(
                "M + h theta C + h^2 theta^2 K is not positive definite: Moreau-Jean needs mass at every free dof (remedy = \"none\")".into(),
            )
        })?;
        let state = State::start(&model);
        Ok(Self {
            gap_tol: 1e-12 * model.length_scale(),
            previous_load: model.load_vector(0.0),
            model,
            h,
            theta,
            restitution,
            lemke,
            condensation,
            operator: None,
            operator_builds: 0,
            state,
            step: 0,
            work: Work::default(),
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    /// Contact operators built: one per change of the active set or its rows.
    pub fn operator_builds(&self) -> usize {
        self.operator_builds
    }

    pub(crate) fn initial_report(&self) -> StepReport {
        let model = &self.model;
        let frames = (model.contacts).frames(&model.nodes, &model.dofs, &self.state.u, 0.0);
        let contacts = frames
            .iter()
            .map(|f| ContactRecord {
                normal_force: 0.0,
                tangential_force: 0.0,
                gap: f.gap,
                slip: 0.0,
                state: if f.gap > self.gap_tol {
                    ContactState::Open
                } else {
                    ContactState::Closed
                },
            })
            .collect();
        self.report(contacts, None)
    }

    /// Advances one step (see the module doc).
    pub fn step(&mut self) -> Result<StepReport> {
        let (h, theta) = (self.h, self.theta);
        let step = self.step + 1;
        let t = step as f64 * h;
        let n = self.model.n_dofs();
        let nf = self.model.n_free();
        let State { u, v, .. } = &self.state;
        let load = self.model.load_vector(t);
        // smooth part: Mhat dv = h [theta P_k+1 + (1 - theta) P_k] - h C v - h K (u + h theta v)
        let mut r: Vec<f64> = load
            .iter()
            .zip(&self.previous_load)
            .map(|(a, b)| h * (theta * a + (1.0 - theta) * b))
            .collect();
        mul_add(&self.model.damping, v, -h, &mut r);
        let u_mid: Vec<f64> = u.iter().zip(v).map(|(a, b)| a + h * theta * b).collect();
        mul_add(&self.model.stiffness, &u_mid, -h, &mut r);
        let mut dv = vec![0.0; n];
        for (d, f) in &self.model.prescribed {
            dv[*d] = f.derivative(t) - v[*d];
        }
        let mut free = Some(self.condensation.forward(&r, &mut dv));

        // active set: predicted gap g_k + (h/2) U_n,k closed
        let model = &self.model;
        let (rows, frames) = (model.contacts).rows_at(&model.nodes, &model.dofs, u, t - h);
        let delta_hat = model.contacts.delta_hat(&frames, t - h, t);
        let mut active = Vec::new();
        let mut w = Vec::new();
        for (slot, f) in model.contacts.slots().iter().zip(&frames) {
            // delta_hat minus the gap is -n . dd (and -tau . dd): over h, the
            // counterpart's relative velocity
            let mut wk: Vec<f64> = (slot.rows.clone())
                .map(|r| {
                    if r == slot.normal() {
                        (delta_hat[r] - f.gap) / h
                    } else {
                        delta_hat[r] / h
                    }
                })
                .collect();
            let un_old = dot_row(&rows[slot.normal()], v) + wk[wk.len() - 1];
            if f.gap + 0.5 * h * un_old <= self.gap_tol {
                active.push(slot.contact);
                let last = wk.len() - 1;
                wk[last] += self.restitution * un_old.min(0.0);
                w.extend(wk);
            }
        }
        let active_rows = model.contacts.select_rows(&rows, &active);
        let mut v_new: Vec<f64> = v.iter().zip(&dv).map(|(a, b)| a + b).collect();
        let mut impulses = vec![None; self.model.contacts.len()];
        let mut lcp = None;
        if !active.is_empty() {
            self.update_operator(&active, active_rows);
            let (_, _, op) = self.operator.as_ref().expect("built");
            let s_free = op.contact_strain(&v_new, &w);
            let contacts = &self.model.contacts;
            let failed = |f: LcpSolution| lcp_failure(step, t, f.status, f.pivots, f.residual);
            let sol = if op.is_dependent() {
                let laws: Vec<Law> = active.iter().map(|&k| contacts.law(k)).collect();
                solve_reaction(op.delassus(), &s_free, &laws, &self.lemke).map_err(failed)?
            } else {
                let q = op.lcp_vector(&s_free);
                let lemke = contacts.with_covering(self.lemke.clone(), &active);
                let sol = lemke.solve(op.lcp_matrix().as_ref(), &q);
                if sol.status != LcpStatus::Solved {
                    return Err(failed(sol));
                }
                ContactSolution {
                    p: op.forces(&s_free, &sol.z),
                    lambda: sol.z,
                    pivots: sol.pivots,
                    residual: sol.residual,
                }
            };
            let mut inc = free.take().expect("one recovery");
            op.apply_forces(&self.condensation, &sol.p, &mut inc);
            self.condensation.back(inc, &mut dv);
            let records = contacts.records(&active, &sol.p, &sol.lambda, 1e-12);
            for (&k, record) in active.iter().zip(records) {
                impulses[k] = Some(record);
            }
            lcp = Some(LcpRecord {
                pivots: sol.pivots,
                residual: sol.residual,
            });
        }
        if let Some(inc) = free {
            self.condensation.back(inc, &mut dv);
        }
        (v_new.iter_mut().zip(&self.state.v).zip(&dv)).for_each(|((n, a), b)| *n = a + b);
        for (d, f) in &self.model.prescribed {
            v_new[*d] = f.derivative(t);
        }
        let mut u_new = self.state.u.clone();
        for i in 0..nf {
            u_new[i] += h * (theta * v_new[i] + (1.0 - theta) * self.state.v[i]);
        }
        for (d, f) in &self.model.prescribed {
            u_new[*d] = f.value(t);
        }
        let du: Vec<f64> = u_new
            .iter()
            .zip(&self.state.u)
            .map(|(a, b)| a - b)
            .collect();
        let records = self.records(&impulses, &rows, &du, &u_new, t);
        self.work.external += (0..nf)
            .map(|i| du[i] * 0.5 * (load[i] + self.previous_load[i]))
            .sum::<f64>();
        let v_mid: Vec<f64> = v_new
            .iter()
            .zip(&self.state.v)
            .map(|(a, b)| theta * a + (1.0 - theta) * b)
            .collect();
        let mut cv = vec![0.0; n];
        mul_add(&self.model.damping, &v_mid, 1.0, &mut cv);
        self.work.dissipated += du.iter().zip(&cv).map(|(a, b)| a * b).sum::<f64>();
        let a: Vec<f64> = v_new
            .iter()
            .zip(&self.state.v)
            .map(|(a, b)| (a - b) / h)
            .collect();
        self.previous_load = load;
        self.state = State {
            t,
            u: u_new,
            v: v_new,
            a,
        };
        self.step = step;
        Ok(self.report(records, lcp))
    }

    /// Builds the operator of the active contacts unless they and their rows are
    /// those of the current one.
    fn update_operator(&mut self, active: &[usize], rows: Vec<SparseRow>) {
        if let Some((a, r, _)) = &self.operator {
            if a == active && *r == rows {
                return;
            }
        }
        let (a, g) = self.model.contacts.law_matrices(active);
        // dependent rows are solved in the reaction form (docs/method.md section 5.13)
        let op = self.condensation.any_rank_operator(rows.clone(), a, g);
        self.operator = Some((active.to_vec(), rows, op));
        self.operator_builds += 1;
    }

    /// Per-contact records: the mean force p/h over the step, the gap at u_k+1, and the
    /// state from the multipliers (open: separating, or not active); `impulses` holds
    /// the LCP's record (impulses p, slip over h) of each active contact.
    fn records(
        &mut self,
        impulses: &[Option<ContactRecord>],
        rows: &[SparseRow],
        du: &[f64],
        u_new: &[f64],
        t: f64,
    ) -> Vec<ContactRecord> {
        let model = &self.model;
        let frames = model.contacts.frames(&model.nodes, &model.dofs, u_new, t);
        let mut out = Vec::new();
        for ((slot, imp), f) in (self.model.contacts.slots().iter().zip(impulses)).zip(frames) {
            let mut rec = ContactRecord {
                normal_force: 0.0,
                tangential_force: 0.0,
                gap: f.gap,
                slip: 0.0,
                state: ContactState::Open,
            };
            if let Some(lcp) = imp {
                rec.normal_force = lcp.normal_force / self.h;
                rec.tangential_force = lcp.tangential_force / self.h;
                rec.slip = lcp.slip * self.h;
                rec.state = lcp.state;
                let tangent = slot.tangent().map(|_| lcp.tangential_force);
                let p = tangent.into_iter().chain([lcp.normal_force]);
                for (row, pr) in rows[slot.rows.clone()].iter().zip(p) {
                    self.work.contact -= dot_row(row, du) * pr / self.h;
                }
            }
            out.push(rec);
        }
        out
    }

    fn report(&self, contacts: Vec<ContactRecord>, lcp: Option<LcpRecord>) -> StepReport {
        StepReport::measure(
            &self.model,
            &self.state,
            self.step,
            contacts,
            lcp,
            self.work,
        )
    }
}

fn dot_row(row: &SparseRow, x: &[f64]) -> f64 {
    row.iter().map(|&(d, c)| c * x[d]).sum()
}
