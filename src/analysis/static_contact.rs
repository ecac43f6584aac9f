//! Linear static solution with frictionless contact: the quasi-static limit of the
//! PQP step (docs/method.md section 4 with K0bar -> K and the increment taken from
//! u = 0), used to check contact against static exact solutions such as the wedge
//! of docs/method.md section 7.

use crate::contact::condense::{Condensation, CondenseError};
use crate::contact::Frame;
use crate::error::{Error, Result};
use crate::fem::model::Model;
use crate::lcp::{LcpStatus, Lemke};

/// One contact of a static solution.
#[derive(Debug, Clone)]
pub struct StaticContact {
    /// p_n, negative in compression (docs/method.md section 1): the force on the
    /// contact node is -n p_n.
    pub normal_force: f64,
    /// Frame in the undeformed configuration with the counterpart at time t (its
    /// normal is the direction of the contact force).
    pub frame: Frame,
    /// Gap in the deformed configuration; zero where the contact is closed.
    pub gap: f64,
}

/// A static frictionless contact solution.
#[derive(Debug, Clone)]
pub struct StaticSolution {
    /// Displacements on the numbered dofs.
    pub u: Vec<f64>,
    /// One entry per model contact, in model order.
    pub contacts: Vec<StaticContact>,
    /// Relative complementarity residual of the LCP.
    pub residual: f64,
}

/// The factored stiffness condensed onto the contact dofs, for static contact
/// solves of one model at any number of times.
pub struct StaticContactSolver<'a> {
    model: &'a Model,
    condensation: Condensation,
}

impl<'a> StaticContactSolver<'a> {
    /// Factors K_ff and condenses it onto every translational dof of every contact
    /// node. Frictional contacts are refused: the Coulomb law is incremental.
    pub fn new(model: &'a Model) -> Result<Self> {
        if let Some(c) = model.contacts.iter().find(|c| c.is_frictional()) {
            return Err(Error::Model(format!(
                "contact {}: friction = {}: the static contact solve is frictionless (the Coulomb law is incremental: use the time-stepping solver)",
                c.name,
                c.law.friction()
            )));
        }
        let candidates = model.contacts.candidate_dofs(&model.dofs);
        let condensation = Condensation::new(
            model.stiffness.columns().clone(),
            model.n_free(),
            &candidates,
        )
        .map_err(condense_error)?;
        Ok(Self {
            model,
            condensation,
        })
    }

    /// Static equilibrium at time `t` with frictionless unilateral contacts:
    ///
    /// K u = P(t) - B^T p, s = B u + delta_0 >= 0, p <= 0, s^T p = 0,
    ///
    /// with B and delta_0 the contact rows and gaps in the undeformed configuration
    /// (counterparts at their position at `t`). Condensing K onto the contact dofs,
    /// W = B K_ff^-1 B^T, gives the LCP of docs/method.md section 4 with A = G = I:
    /// lambda = s >= 0, M = W^-1, q = -W^-1 s_free, s_free = B u_free + delta_0 with
    /// u_free the solution without contact; then p = W^-1 (s_free - lambda) and
    /// u = u_free - K_ff^-1 B^T p. The gap is linearised at u = 0, which is exact for
    /// a node that stays on one straight segment of a rigid surface.
    pub fn solve(&self, t: f64, lemke: &Lemke) -> Result<StaticSolution> {
        let model = self.model;
        let zero = vec![0.0; model.n_dofs()];
        // frictionless: one (normal) row per contact, A = G = I
        let (rows, frames) = (model.contacts).rows_at(&model.nodes, &model.dofs, &zero, t);
        let (a, g) = model.contacts.all_law_matrices();
        let operator = self
            .condensation
            .operator(rows, a, g)
            .map_err(condense_error)?;
        let n = model.contacts.len();
        let mut u = vec![0.0; model.n_dofs()];
        for (d, f) in &model.prescribed {
            u[*d] = f.value(t);
        }
        let free = self.condensation.forward(&model.load_vector(t), &mut u);
        if n == 0 {
            self.condensation.back(free, &mut u);
            return Ok(StaticSolution {
                u,
                contacts: Vec::new(),
                residual: 0.0,
            });
        }
        let delta_0: Vec<f64> = frames.iter().map(|f| f.gap).collect();
        let s_free = operator.contact_strain(&u, &delta_0);
        let sol = lemke.solve(
            operator.lcp_matrix().as_ref(),
            &operator.lcp_vector(&s_free),
        );
        if sol.status != LcpStatus::Solved {
            return Err(Error::Model(format!(
                "t = {t}: the static contact LCP was not solved ({:?} after {} pivots, residual {:.3e})",
                sol.status, sol.pivots, sol.residual
            )));
        }
        let p = operator.recover(&self.condensation, free, &s_free, &sol.z, &mut u);
        let contacts = frames
            .into_iter()
            .zip((model.contacts).frames(&model.nodes, &model.dofs, &u, t))
            .zip(p)
            .map(|((frame, deformed), normal_force)| StaticContact {
                normal_force,
                gap: deformed.gap,
                frame,
            })
            .collect();
        Ok(StaticSolution {
            u,
            contacts,
            residual: sol.residual,
        })
    }
}

fn condense_error(e: CondenseError) -> Error {
    match e {
        CondenseError::NotPositiveDefinite => Error::Model(
            "the stiffness matrix is singular on the free dofs: the model has a rigid-body motion (add supports)".into(),
        ),
        CondenseError::DependentContactRows => Error::Model(
            "the contact constraints are linearly dependent (B must have full row rank)".into(),
        ),
    }
}
