//! The free increment and the contact solve of a step (docs/method.md section 4.6
//! steps 1-4): Delta u_free from K0bar Delta u_free = Rbar on the contact dofs, the
//! LCP w = M z + q on the contacts that carry force, warm-started (section 4.8), then
//! the forces p_k and the recovery Delta u = Delta u_free - K0bar^-1 B^T p_k
//! completed by the back substitution (section 4.7).

use super::operators::{Operators, Pass, WarmStart};
use super::scheme::Carried;
use super::{lcp_failure, LcpRecord, StepTimes};
use crate::contact::condense::{ContactOperator, FreeIncrement};
use crate::contact::reaction::{Previous, ReactionLcp, ReactionWarm};
use crate::contact::step_lcp::{ContactLcp, ContactSolution, RestrictedCache};
use crate::contact::{ContactRecord, Law};
use crate::error::{Error, Result};
use crate::fem::model::Model;
use crate::lcp::{LcpMethod, LcpSolver, LcpStatus, Lemke};
use std::cell::RefCell;
use std::path::PathBuf;

/// What one step reads and does not change.
pub(super) struct StepInput<'a> {
    pub model: &'a Model,
    /// delta_hat = {-tau . dd, delta_k-1 - n . dd} per contact, dd the counterpart's
    /// prescribed increment (docs/method.md sections 1 and 5.1).
    pub delta_hat: &'a [f64],
    /// p_k-1 per contact row: the contacts that carried force start the LCP.
    pub previous_forces: &'a [f64],
    /// The external loads P_k and P_k-1.
    pub load: &'a [f64],
    pub(crate) previous_load: &'a [f64],
    pub gap_tol: f64,
    pub step: usize,
    pub t: f64,
}

/// What a scheme's step leaves for the bookkeeping after it.
pub(super) struct Solved {
    pub records: Vec<ContactRecord>,
    pub lcp: Option<LcpRecord>,
    pub carried: Carried,
}

/// What the contact solves record: the wall time of their parts and the export of
/// every LCP.
#[derive(Clone, Default)]
pub(super) struct Diagnostics {
    pub times: StepTimes,
    pub export: Option<LcpExport>,
}

/// The contact solves of a run: the operators, apart from the warm start, the
/// diagnostics and the workspace the solves change.
#[derive(Clone)]
pub(super) struct ContactSolver {
    pub ops: Operators,
    pub warm: WarmStart,
    /// [`crate::time::settings::LcpSettings::reaction_over_all`].
    pub reaction_over_all: bool,
    pub diag: Diagnostics,
    pub buffers: SolveBuffers,
}

/// The vectors of the last contact solve, in which the next one writes its own
/// (their previous values are never read), and the reaction form's warm start.
#[derive(Clone, Default)]
pub(super) struct SolveBuffers {
    /// s_free = B du + delta_hat per row.
    s_free: Vec<f64>,
    /// Which contacts carried force in the previous step.
    guess: Vec<bool>,
    /// The reaction form's basis and M_JJ^-1 carried from step to step, one per
    /// pass's W (docs/method.md section 5.13).
    reaction: [ReactionWarm; 2],
    /// The LCP's solution: lambda, p, pivots and residual.
    solution: ContactSolution,
}

impl ContactSolver {
    /// Step 1 (docs/method.md section 4.6): the forward half of
    /// K0bar^-1 (Rbar_f - K0bar_fp du_p) with the condensation of `pass`, which gives
    /// Delta u_free on the contact dofs only (section 4.7).
    pub fn free_increment(&mut self, pass: Pass, rbar: &[f64], du: &mut [f64]) -> FreeIncrement {
        let (condensation, _) = self.ops.of(pass);
        (self.diag.times).timed(|t| &mut t.free_increment, || condensation.forward(rbar, du))
    }

    /// Steps 2-4 (docs/method.md section 4.6): corrects the free increment `free` of
    /// `du` for contact with the operators of `pass`. s_free = B du + delta_hat, the LCP
    /// on the contacts that carry force ([`ContactLcp::solve`], starting from those
    /// that carried force in the previous step), then p and
    /// du = du_free - K0bar^-1 B^T p: `free` is known on the contact dofs only until
    /// its back substitution here, after the correction for p
    /// ([`ContactOperator::apply_forces`]). Another solver than Lemke, or an export,
    /// solves the full LCP. Returns the contact records (gap not yet filled).
    pub fn solve(
        &mut self,
        pass: Pass,
        input: &StepInput<'_>,
        mut free: FreeIncrement,
        du: &mut [f64],
    ) -> Result<(Vec<ContactRecord>, Option<LcpRecord>)> {
        let Self {
            ops,
            warm,
            reaction_over_all,
            diag,
            buffers,
        } = self;
        let (condensation, operator) = ops.of(pass);
        let times = &mut diag.times;
        if operator.n_rows() == 0 {
            times.timed(|t| &mut t.free_increment, || condensation.back(free, du));
            return Ok((Vec::new(), None));
        }
        let solved = times.timed(
            |t| &mut t.lcp,
            || {
                let SolveBuffers {
                    s_free,
                    guess,
                    reaction,
                    solution,
                } = buffers;
                let reaction = match pass {
                    Pass::Step => &mut reaction[0],
                    Pass::Predictor => &mut reaction[1],
                };
                let over_all = (*reaction_over_all, ops.generation);
                operator.contact_strain_into(du, input.delta_hat, s_free);
                match (&ops.lcp, &mut diag.export) {
                    (LcpMethod::Lemke(lemke), None) if operator.is_dependent() => {
                        let (basis, _) = warm.for_pass(pass);
                        let all = (basis, reaction, over_all);
                        reaction_lcp(operator, lemke, input, &ops.laws, all, s_free)
                            .map(|sol| *solution = sol)
                    }
                    (lcp, export) if operator.is_dependent() => {
                        Err(dependent_rows(input, lcp.name(), export.is_some()))
                    }
                    (LcpMethod::Lemke(lemke), None) => {
                        let (basis, cache) = warm.for_pass(pass);
                        let warm = (&mut *basis, cache, ops.generation);
                        // the contacts that carried force in the previous step
                        (input.model.contacts).carrying_into(input.previous_forces, guess);
                        let laws = (&ops.laws[..], &guess[..]);
                        // rows dependent to 1e-6 rather than to round-off (a box just
                        // tipped off one of its corners) can leave the boxed LCP
                        // too ill-conditioned for Lemke: the reaction form, which
                        // does not invert W, solves the same step (docs/method.md
                        // section 5.13)
                        restricted_lcp(operator, lemke, input, laws, warm, s_free, solution)
                            .or_else(|e| {
                                let all = (basis, reaction, over_all);
                                reaction_lcp(operator, lemke, input, &ops.laws, all, s_free)
                                    .map(|sol| *solution = sol)
                                    .map_err(|_| e)
                            })
                    }
                    (lcp, export) => full_lcp(operator, lcp, export.as_mut(), input, s_free)
                        .map(|sol| *solution = sol),
                }
            },
        );
        solved?;
        let ContactSolution {
            p,
            lambda,
            pivots,
            residual,
        } = &buffers.solution;
        times.timed(
            |t| &mut t.recovery,
            || operator.apply_forces(condensation, p, &mut free),
        );
        times.timed(|t| &mut t.free_increment, || condensation.back(free, du));
        let records = (input.model.contacts).all_records(p, lambda, input.gap_tol);
        let (pivots, residual) = (*pivots, *residual);
        Ok((records, Some(LcpRecord { pivots, residual })))
    }
}

/// The fast path (docs/method.md section 4.8): Lemke on the contacts that carry force,
/// warm-started from the previous basis, the restricted operators from the cache
/// (`laws`: every contact's law and whether it carried force in the previous step;
/// `warm`: the basis, the cache of this pass and the operators' generation), into
/// `solution`.
fn restricted_lcp(
    operator: &ContactOperator,
    lemke: &Lemke,
    input: &StepInput<'_>,
    (laws, guess): (&[Law], &[bool]),
    warm: (&mut [bool], &RefCell<RestrictedCache>, usize),
    s_free: &[f64],
    solution: &mut ContactSolution,
) -> Result<()> {
    let (basis, cache, generation) = warm;
    let (w, (a, g)) = (operator.delassus(), operator.law());
    let lcp = ContactLcp {
        w,
        a,
        g,
        laws,
        generation,
        lemke,
        cache,
    };
    (lcp.solve(s_free, guess, basis, solution))
        .map_err(|f| lcp_failure(input.step, input.t, f.status, f.pivots, f.residual))?;
    for (b, l) in basis.iter_mut().zip(&solution.lambda) {
        *b = *l > 0.0;
    }
    Ok(())
}

/// Dependent rows of B (docs/method.md section 5.13): the LCP in the reaction form on
/// the contacts that may carry force, warm-started from its own basis of the
/// previous step in `reaction` (or, after a boxed step, from that step's forces and
/// basis) ([`ReactionLcp::solve`]); the boxed basis is kept up to date for the steps
/// after it. `over_all`: over every contact, cold ([`ReactionLcp::solve_all`]), and
/// the operators' generation.
fn reaction_lcp(
    operator: &ContactOperator,
    lemke: &Lemke,
    input: &StepInput<'_>,
    laws: &[Law],
    (basis, reaction, (over_all, generation)): (&mut [bool], &mut ReactionWarm, (bool, usize)),
    s_free: &[f64],
) -> Result<ContactSolution> {
    let contacts = &input.model.contacts;
    // lambda_1 or lambda_2 > 0: the contact slipped
    let slipped: Vec<bool> = (contacts.slots().iter())
        .map(|s| s.multipliers.len() == 3 && basis[s.multipliers.start..][..2].contains(&true))
        .collect();
    let lcp = ReactionLcp {
        w: operator.delassus(),
        laws,
        lemke,
    };
    let sol = if over_all {
        lcp.solve_all(s_free)
    } else {
        let previous = Previous {
            forces: input.previous_forces,
            slip: &slipped,
            this_step: input.step,
            generation,
        };
        lcp.solve(s_free, previous, reaction)
    };
    let sol = sol.map_err(|f| lcp_failure(input.step, input.t, f.status, f.pivots, f.residual))?;
    for (b, l) in basis.iter_mut().zip(&sol.lambda) {
        *b = *l > 0.0;
    }
    Ok(sol)
}

/// The error of a step with dependent rows of B and another solver than Lemke, or an
/// LCP export: the boxed LCP they take does not exist (W is singular).
fn dependent_rows(input: &StepInput<'_>, solver: &str, export: bool) -> Error {
    let what = if export {
        "an LCP export".to_string()
    } else {
        format!("lcp.solver = \"{solver}\"")
    };
    Error::Numerical {
        step: input.step,
        time: input.t,
        what: format!(
            "the contact rows of B are linearly dependent (W singular), which only the reaction-form LCP with Lemke solves, not {what}"
        ),
        hint: "use lcp.solver = \"lemke\" without --export-lcp (docs/method.md section 5.13)"
            .into(),
    }
}

/// Any other solver than Lemke, or an export: the full LCP (docs/method.md section
/// 4.2), written to `export` if given.
fn full_lcp(
    operator: &ContactOperator,
    lcp: &LcpMethod,
    export: Option<&mut LcpExport>,
    input: &StepInput<'_>,
    s_free: &[f64],
) -> Result<ContactSolution> {
    let m = operator.lcp_matrix();
    let q = operator.lcp_vector(s_free);
    let sol = lcp.solve(m.as_ref(), &q);
    let solved = sol.status == LcpStatus::Solved;
    if let Some(export) = export {
        export.write(m.as_ref(), &q, solved.then_some(&sol.z[..]), input.step)?;
    }
    if !solved {
        return Err(lcp_failure(
            input.step,
            input.t,
            sol.status,
            sol.pivots,
            sol.residual,
        ));
    }
    Ok(ContactSolution {
        p: operator.forces(s_free, &sol.z),
        lambda: sol.z,
        pivots: sol.pivots,
        residual: sol.residual,
    })
}

/// The export of every per-step LCP (`--export-lcp`): the folder, and the (step,
/// count) of the last LCP written.
#[derive(Clone)]
pub(super) struct LcpExport {
    dir: PathBuf,
    last: (usize, usize),
}

impl LcpExport {
    pub fn new(dir: PathBuf) -> Self {
        Self {
            dir,
            last: (usize::MAX, 0),
        }
    }

    /// Writes (M, q) into `step_<n>.dat` (Siconos) and `step_<n>.json`
    /// (docs/lcp-format.md) with the solution `z` when the solve succeeded; a second
    /// LCP in the same step (the contact-stabilised corrector) is `step_<n>_2`.
    fn write(
        &mut self,
        m: faer::MatRef<'_, f64>,
        q: &[f64],
        z: Option<&[f64]>,
        step: usize,
    ) -> Result<()> {
        let (last_step, count) = self.last;
        let count = if last_step == step { count + 1 } else { 1 };
        self.last = (step, count);
        let stem = if count == 1 {
            format!("step_{step}")
        } else {
            format!("step_{step}_{count}")
        };
        let dat = self.dir.join(format!("{stem}.dat"));
        crate::lcp::siconos::write_lcp(&dat, m, q).map_err(|e| Error::io(&dat, e))?;
        let json = self.dir.join(format!("{stem}.json"));
        crate::lcp::json::write_lcp_with_solution(&json, m, q, z).map_err(|e| Error::io(&json, e))
    }
}
