//! Divergence detection, the same for every time-stepping method: the run loop
//! ([`crate::run::simulate`]) checks the initial state and every step with one
//! [`Guard`], and a diverged run ends as `"status": "failed"` with the step, the
//! time, the quantity and the method's advice
//! ([`crate::time::stepper::Stepper::divergence_hint`]).
//!
//! Two tests (docs/scene-format.md, "Divergence"):
//! - every value of u, v, a, the contact forces, the energies and the work is finite;
//! - the total energy E = kinetic + strain stays at most [`ENERGY_BOUND`] times the
//!   energy the run was given, E_in = E_0 + max |W_ext| + max |W_drive| (maxima over
//!   the steps so far), once E_in > 0, W_drive the work of the prescribed motions: of
//!   the reactions at prescribed dofs and of the contact forces along the moving rigid
//!   surfaces' displacement. Wherever the balance E - E_0 = W_ext + W_drive - D -
//!   (impact and friction losses) holds, E <= E_in; the schemes close it to
//!   round-off or within a factor below 2 (plain Newmark's chatter), so a run past
//!   the bound gained energy that nothing put in. The contact work on the bodies is
//!   not counted: in a blow-up it swings with the energy itself (penalty springs
//!   store and return it), while W_drive grows only with the forces, like sqrt(E).

use crate::contact::closest::Placed;
use crate::error::{Error, Result};
use crate::fem::assembly::row_dot;
use crate::fem::model::{component_name, Model};
use crate::time::{State, StepReport};

/// How many times the energy input E_in the total energy may reach.
pub const ENERGY_BOUND: f64 = 1e6;

/// The energy input of a run so far (see the module doc).
#[derive(Debug, Clone)]
pub struct Guard {
    initial_energy: f64,
    /// max |W_ext| so far.
    external: f64,
    /// W_drive: sum du_p (r_p,k + r_p,k-1)/2 over the prescribed dofs p, with the
    /// reaction r = M a + C v + K u - P, plus -sum (p_k + p_k-1)/2 . (tau, m) dd over
    /// the contacts with a rigid surface moved by dd; and its largest magnitude.
    drive: f64,
    drive_max: f64,
    /// (u_p, r_p) of the prescribed dofs at the previous check.
    previous: Vec<(f64, f64)>,
    /// The time and (p_t, p_n) per contact at the previous check.
    previous_forces: (f64, Vec<(f64, f64)>),
    /// P at the check's time, with prescribed dofs, the rigid surfaces' increments
    /// since the previous check and their placements at the check's time (the
    /// vectors of the last check: a check allocates nothing).
    load: Vec<f64>,
    motions: Vec<[f64; 2]>,
    placed: Vec<Placed>,
}

impl Guard {
    /// A guard whose initial energy is that of `report`, the run's step 0.
    pub fn new(model: &Model, state: &State, report: &StepReport) -> Self {
        let mut load = Vec::new();
        Self {
            initial_energy: report.kinetic_energy + report.strain_energy,
            external: 0.0,
            drive: 0.0,
            drive_max: 0.0,
            previous: prescribed_reactions(model, state, &mut load).collect(),
            previous_forces: (report.t, forces(report).collect()),
            load,
            motions: Vec::new(),
            placed: Vec::new(),
        }
    }

    /// Checks `report` and the `state` it reports (the initial state at step 0):
    /// every value finite and E <= [`ENERGY_BOUND`] E_in. The error's advice is
    /// `hint()` after a step and a check of the scene's values at step 0.
    pub fn check(
        &mut self,
        model: &Model,
        state: &State,
        report: &StepReport,
        hint: impl FnOnce() -> String,
    ) -> Result<()> {
        self.add_work(model, state, report);
        let Some(what) = non_finite(model, state, report).or_else(|| self.excess(report)) else {
            return Ok(());
        };
        Err(Error::Numerical {
            step: report.step,
            time: report.t,
            what,
            hint: if report.step == 0 {
                "check the initial velocities, masses, stiffnesses and loads for extreme values"
                    .into()
            } else {
                hint()
            },
        })
    }

    /// Folds the step's work into the maxima of E_in, and keeps the step's reactions
    /// and forces (in place of the previous check's) for the next.
    fn add_work(&mut self, model: &Model, state: &State, report: &StepReport) {
        let reactions = prescribed_reactions(model, state, &mut self.load);
        self.drive += (reactions.zip(&mut self.previous))
            .map(|((u, r), previous)| {
                let (u0, r0) = std::mem::replace(previous, (u, r));
                (u - u0) * 0.5 * (r + r0)
            })
            .sum::<f64>();
        let (t0, before) = &mut self.previous_forces;
        let surfaces = model.contacts.surfaces();
        surfaces.motions_into(*t0, report.t, &mut self.motions);
        if self.motions.iter().any(|&dd| dd != [0.0; 2]) {
            surfaces.place_into(report.t, &mut self.placed);
        }
        for ((c, (pt, pn)), previous) in (model.contacts.iter().zip(forces(report))).zip(before) {
            let (pt0, pn0) = std::mem::replace(previous, (pt, pn));
            let dd = c.motion_in(&self.motions);
            if dd == [0.0; 2] {
                continue;
            }
            let f = c.frame_in(surfaces, &self.placed, &model.nodes, &model.dofs, &state.u);
            let along = |v: [f64; 2]| v[0] * dd[0] + v[1] * dd[1];
            self.drive -=
                0.5 * ((pn + pn0) * along(f.motion_normal) + (pt + pt0) * along(f.tangent));
        }
        *t0 = report.t;
        self.drive_max = self.drive_max.max(self.drive.abs());
        self.external = self.external.max(report.work.external.abs());
    }

    /// The message when E exceeds [`ENERGY_BOUND`] E_in. Nothing while E_in = 0: a
    /// run from rest has been given no energy until a load or a prescribed motion has
    /// done work, and central differences book a load's work one step after the
    /// velocity it gives (at rest, du = 0 in the first step while v already grows),
    /// so the bound has no scale yet; the finiteness test still applies.
    fn excess(&self, report: &StepReport) -> Option<String> {
        let input = self.initial_energy + self.external + self.drive_max;
        if input == 0.0 {
            return None;
        }
        let e = report.kinetic_energy + report.strain_energy;
        let name = if report.kinetic_energy >= report.strain_energy {
            "kinetic"
        } else {
            "strain"
        };
        let largest = report.kinetic_energy.max(report.strain_energy);
        (e > ENERGY_BOUND * input).then(|| {
            format!(
                "the run diverged: {name} energy {largest:.3e} (total {e:.3e}) exceeds {ENERGY_BOUND:.0e} x (initial energy {:.3e} + external work {:.3e} + work of prescribed motions {:.3e})",
                self.initial_energy, self.external, self.drive_max,
            )
        })
    }
}

/// (p_t, p_n) per contact of `report`.
fn forces(report: &StepReport) -> impl Iterator<Item = (f64, f64)> + '_ {
    (report.contacts.iter()).map(|c| (c.tangential_force, c.normal_force))
}

/// (u_p, r_p) for each prescribed dof p: r = M a + C v + K u - P on its row, with P
/// at the state's time formed in `load` (if there are prescribed dofs).
fn prescribed_reactions<'a>(
    model: &'a Model,
    state: &'a State,
    load: &'a mut Vec<f64>,
) -> impl Iterator<Item = (f64, f64)> + 'a {
    if !model.prescribed.is_empty() {
        model.load_vector_into(state.t, load);
    }
    let load = &*load;
    model.prescribed.iter().map(move |&(p, _)| {
        let r = row_dot(model.mass.as_ref(), p, &state.a)
            + row_dot(model.damping.as_ref(), p, &state.v)
            + row_dot(model.stiffness.as_ref(), p, &state.u)
            - load[p];
        (state.u[p], r)
    })
}

/// The first value of the state or the report that is not finite, described; the
/// description's scan only when [`all_finite`] says there is one.
fn non_finite(model: &Model, state: &State, report: &StepReport) -> Option<String> {
    if all_finite(state, report) {
        return None;
    }
    describe_non_finite(model, state, report)
}

/// Whether every value of the state and the report is finite, from the report's
/// scalars and one scan of a. Every stepper reports its energies as sums over every
/// entry of u and v with that entry a factor of a term (v^T M v / 2 and
/// u^T K u / 2 as quadratic forms, or dots with kept products M v and K u, or
/// m_i v_i^2 with a lumped M), and a term with a factor inf or NaN is inf or NaN
/// whatever the other factor (0 inf = NaN), as is any sum with such a term: so the
/// energies are finite only if u and v are, and a non-finite u or v makes one of
/// them non-finite. Only a, which no reported quantity holds, is scanned, by chunks of
/// [`FINITE_CHUNK`] entries.
fn all_finite(state: &State, report: &StepReport) -> bool {
    let w = report.work;
    let scalars = [
        report.kinetic_energy,
        report.strain_energy,
        w.external,
        w.dissipated,
        w.contact,
    ];
    scalars.iter().all(|x| x.is_finite())
        && (report.contacts.iter()).all(|r| {
            r.normal_force.is_finite() && r.tangential_force.is_finite() && r.gap.is_finite()
        })
        && (state.a.chunks(FINITE_CHUNK)).all(|c| c.iter().fold(true, |all, x| all & x.is_finite()))
}

/// Entries of a scanned per early exit of [`all_finite`]: the scan within a chunk has
/// no branch, so it vectorises.
const FINITE_CHUNK: usize = 64;

/// The first value of the state or the report that is not finite, described.
fn describe_non_finite(model: &Model, state: &State, report: &StepReport) -> Option<String> {
    for (what, values) in [
        ("displacement", &state.u),
        ("velocity", &state.v),
        ("acceleration", &state.a),
    ] {
        if let Some((d, x)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Some(format!("the {what} is {x} at {}", dof_name(model, d)));
        }
    }
    for (c, r) in model.contacts.iter().zip(&report.contacts) {
        for (what, x) in [
            ("normal force", r.normal_force),
            ("tangential force", r.tangential_force),
            ("gap", r.gap),
        ] {
            if !x.is_finite() {
                return Some(format!("the {what} of contact \"{}\" is {x}", c.name));
            }
        }
    }
    let w = report.work;
    [
        ("kinetic energy", report.kinetic_energy),
        ("strain energy", report.strain_energy),
        ("external work", w.external),
        ("dissipated energy", w.dissipated),
        ("contact work", w.contact),
    ]
    .into_iter()
    .find(|(_, x)| !x.is_finite())
    .map(|(what, x)| format!("the {what} is {x}"))
}

/// "node \"bar1.end\" x" for dof `d`.
fn dof_name(model: &Model, d: usize) -> String {
    (0..model.nodes.len())
        .find_map(|n| {
            let slot = model
                .dofs
                .all_node_dofs(n)
                .iter()
                .position(|&x| x == Some(d))?;
            Some(format!(
                "node \"{}\" {}",
                model.nodes[n].name,
                component_name(slot)
            ))
        })
        .unwrap_or_else(|| format!("dof {d}"))
}
