//! What the contact solve of a step reads and does not change: K0bar's factor and its
//! condensation on the contact dofs, the contact operator W of the current rows of B
//! (docs/method.md sections 4.2 and 4.7), the predictor's on M (section 5.7), the
//! law matrices and the LCP solver. Apart from it, what the solves leave for the next
//! step: the warm start (section 4.8).

use super::generalized_alpha;
use super::newmark::{effective_stiffness, Coefficients};
use super::Scheme;
use crate::contact::condense::{Condensation, CondenseError, ContactOperator};
use crate::contact::step_lcp::RestrictedCache;
use crate::contact::{frames_agree, rows_agree, Frame, Law};
use crate::error::{Error, Result};
use crate::fem::model::Model;
use crate::lcp::LcpMethod;
use faer::Mat;
use std::cell::RefCell;

/// The operators of a step.
#[derive(Clone)]
pub(super) struct Operators {
    /// K0bar factored and condensed on the candidate contact dofs.
    pub condensation: Condensation,
    /// W = B K0bar^-1 B^T (+ I/eps for penalty contact) of the current rows.
    pub operator: ContactOperator,
    /// The predictor's condensation on M and its operator (contact-stabilised
    /// scheme only).
    pub predictor: Option<(Condensation, ContactOperator)>,
    /// The law blocks A and G, kept to rebuild operators when frames change.
    pub law: (Mat<f64>, Mat<f64>),
    /// Every contact's law, in the order of the rows of B (for the LCP's layout).
    pub laws: Vec<Law>,
    /// 1/eps of penalty contact; 0 for the hard constraint.
    pub compliance: f64,
    /// The per-step LCP solver (Lemke with the friction covering vector by default).
    pub lcp: LcpMethod,
    /// The frames the contact operators were built from.
    pub frames: Vec<Frame>,
    /// How many contact operators were built (1 while the rows never change): the
    /// generation that keys the caches built from them.
    pub generation: usize,
}

/// Which condensation and operator a contact solve uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Pass {
    /// K0bar's: the Newmark step, or the stabilised scheme's corrector.
    Step,
    /// M's: the stabilised scheme's predictor.
    Predictor,
}

impl Operators {
    /// Factors K0bar (and M for the contact-stabilised scheme) and condenses onto the
    /// rows of B in the configuration `u` at t = 0 (docs/method.md sections 3, 4.2
    /// and 4.7).
    pub fn new(
        model: &Model,
        c: &Coefficients,
        scheme: Scheme,
        u: &[f64],
        lcp: LcpMethod,
    ) -> Result<Self> {
        let compliance = scheme.compliance();
        let contacts = &model.contacts;
        let (rows, frames) = contacts.rows_at(&model.nodes, &model.dofs, u, 0.0);
        let (a, g) = contacts.all_law_matrices();
        let candidates = contacts.candidate_dofs(&model.dofs);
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
            let op = hard_or_penalty(&c, rows.clone(), (&a, &g), compliance).map_err(map)?;
            Ok((c, op))
        };
        let k0 = match c.alpha {
            None => effective_stiffness(model, c),
            Some(alpha) => generalized_alpha::effective_stiffness(model, c, alpha),
        };
        let (condensation, operator) = condense(
            k0,
            "the effective stiffness M/(beta dt^2) + gamma C/(beta dt) + K",
        )?;
        let predictor = match scheme {
            Scheme::Newmark | Scheme::Penalty { .. } => None,
            Scheme::ContactStabilized => Some(condense(
                model.mass.columns().clone(),
                "the mass matrix (the contact-stabilised scheme needs mass at every free dof)",
            )?),
        };
        Ok(Self {
            condensation,
            operator,
            predictor,
            law: (a, g),
            laws: contacts.laws(),
            compliance,
            lcp,
            frames,
            generation: 1,
        })
    }

    /// The condensation and operator of `pass`.
    pub fn of(&self, pass: Pass) -> (&Condensation, &ContactOperator) {
        match (pass, &self.predictor) {
            (Pass::Step, _) => (&self.condensation, &self.operator),
            (Pass::Predictor, Some((c, op))) => (c, op),
            (Pass::Predictor, None) => unreachable!("a predictor pass needs the stabilised scheme"),
        }
    }

    /// Rebuilds the contact operators if the rows of `frames` differ from the
    /// operator's beyond round-off (1e-12 in a coefficient: n, tau and shape
    /// functions are O(1)); frames within 5e-13 of the operator's give such rows
    /// without building them ([`frames_agree`]). Only W is rebuilt, not the factor
    /// (docs/method.md section 4.7, changing frames).
    pub fn follow(&mut self, model: &Model, frames: &[Frame], step: usize, t: f64) -> Result<()> {
        if frames_agree(frames, &self.frames, 5e-13) {
            return Ok(());
        }
        let rows = model.contacts.rows(&model.dofs, frames);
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
        let law = (&self.law.0, &self.law.1);
        self.operator = hard_or_penalty(&self.condensation, rows.clone(), law, self.compliance)
            .map_err(fail)?;
        if let Some((c, op)) = &mut self.predictor {
            *op = hard_or_penalty(c, rows, law, 0.0).map_err(fail)?;
        }
        self.generation += 1;
        self.frames = frames.to_vec();
        Ok(())
    }
}

/// The contact operator of `rows` on `c` with the law blocks `(a, g)`: for the hard
/// constraint (zero `compliance`) of any rank, dependent rows being solved in the
/// reaction form (docs/method.md section 5.13); for penalty contact W + compliance I,
/// which is definite whenever the compliance is positive.
fn hard_or_penalty(
    c: &Condensation,
    rows: Vec<crate::contact::SparseRow>,
    (a, g): (&Mat<f64>, &Mat<f64>),
    compliance: f64,
) -> std::result::Result<ContactOperator, CondenseError> {
    if compliance == 0.0 {
        Ok(c.any_rank_operator(rows, a.clone(), g.clone()))
    } else {
        c.penalty_operator(rows, a.clone(), g.clone(), compliance)
    }
}

/// What the contact solves leave for the next one (docs/method.md section 4.8).
#[derive(Clone, Default)]
pub(super) struct WarmStart {
    /// lambda_j > 0 in the last contact LCP solved: its complementary basis, tried
    /// first in the next one (one for both LCPs of the contact-stabilised scheme).
    basis: Vec<bool>,
    /// The restricted LCP operators of the last contact set of each pass's W (each
    /// keyed by the generation of the operators it was built from), in the
    /// `RefCell` a [`crate::contact::step_lcp::ContactLcp`] borrows them through.
    caches: [RefCell<RestrictedCache>; 2],
}

impl WarmStart {
    pub fn new(n_multipliers: usize) -> Self {
        Self {
            basis: vec![false; n_multipliers],
            caches: Default::default(),
        }
    }

    /// The basis and the cache of the restricted operators of `pass`'s W.
    pub(crate) fn for_pass(&mut self, pass: Pass) -> (&mut [bool], &RefCell<RestrictedCache>) {
        let cache = match pass {
            Pass::Step => &self.caches[0],
            Pass::Predictor => &self.caches[1],
        };
        (&mut self.basis, cache)
    }
}
