//! Invariants checked after every step of every run, reported in summary.json
//! (`invariants`) and as warnings naming the step, the time and the contact or the
//! element:
//!
//! - complementarity of the reported contact records (docs/method.md sections 1
//!   and 2): no normal force on a contact whose reported gap (from the updated
//!   displacements, in the frame the history reports) is open beyond
//!   [`Invariants::gap_tolerance`], no tension (p_n > 0), friction inside the cone
//!   (|p_tau| <= mu |p_n|); O(contacts) per step;
//! - mesh validity: a plane element whose Jacobian determinant is non-positive in the
//!   current configuration x = X + u (inverted, or folded flat) has left the range
//!   of the small-strain model; O(elements) per step, four cross products per Q4.

use crate::contact::Contact;
use crate::fem::continuum::min_jacobian;
use crate::fem::model::Model;
use crate::time::StepReport;
use serde::Serialize;

/// At most this many warnings are kept (the counts cover all of them).
const MAX_WARNINGS: usize = 20;

/// The largest violation of one kind and where it happened.
#[derive(Debug, Clone, Serialize)]
pub struct Violation {
    /// The violation's size: the force (open gap, tension) or |p_tau| - mu |p_n|.
    pub value: f64,
    pub step: usize,
    pub t: f64,
    pub contact: String,
    /// The reported gap at that step.
    pub gap: f64,
}

/// The `invariants` object of summary.json.
#[derive(Debug, Clone, Serialize)]
pub struct Invariants {
    /// A reported gap above this is open: 1e-8 times the model's length scale
    /// (bounding box). The reported gap is evaluated in the updated configuration
    /// while the step solved the gap linearised in the frame of its start; along a
    /// flat face the two agree to round-off (1e-15 of the coordinates, 1e-12 with
    /// the solver's own gap tolerance), so 1e-8 flags only a real change of the
    /// frame within the step (a node passing a vertex), never round-off.
    pub gap_tolerance: f64,
    /// A force above this is not zero: 1e-10 times the largest |p_n| of the run so
    /// far, and at least the smallest positive normal f64. Open contacts carry the
    /// round-off of the force recovery, 1e-15 of the largest force (3.6e-12 against
    /// 5.9e3 in the 40 x 40 penalty punch), and the LCP's residual is below 1e-12.
    pub(crate) force_tolerance: f64,
    /// Contact records (contact and step) with a force on an open gap.
    pub open_gap_forces: usize,
    /// Contact records with p_n > 0.
    pub tensions: usize,
    /// Contact records with |p_tau| > mu |p_n| (beyond the force tolerance).
    pub outside_cone: usize,
    /// The largest |p_n| on an open gap.
    pub max_open_gap_force: Option<Violation>,
    /// The largest p_n > 0.
    pub max_tension: Option<Violation>,
    /// The largest |p_tau| - mu |p_n|.
    pub max_cone_excess: Option<Violation>,
    /// Plane elements that inverted (det J <= 0 at a corner) at some step, each
    /// counted once.
    pub inverted_elements: usize,
    /// The smallest corner Jacobian determinant over the run divided by its value
    /// in the undeformed mesh (1 without plane elements).
    pub min_jacobian_ratio: f64,
    /// The first `MAX_WARNINGS` (20) warnings.
    pub warnings: Vec<String>,
    /// All warnings, including those not kept.
    pub warning_count: usize,
    #[serde(skip)]
    max_force: f64,
    #[serde(skip)]
    inverted: Vec<bool>,
    /// The undeformed smallest corner det J of each plane element.
    #[serde(skip)]
    reference_jacobian: Vec<f64>,
    /// The current corners of the element of the last mesh check.
    #[serde(skip)]
    corners: Vec<[f64; 2]>,
}

impl Invariants {
    pub fn new(model: &Model) -> Self {
        let reference_jacobian: Vec<f64> = model
            .plane_elements
            .iter()
            .map(|e| min_jacobian(&e.coordinates(&model.nodes)))
            .collect();
        Self {
            gap_tolerance: 1e-8 * model.length_scale(),
            force_tolerance: f64::MIN_POSITIVE,
            open_gap_forces: 0,
            tensions: 0,
            outside_cone: 0,
            max_open_gap_force: None,
            max_tension: None,
            max_cone_excess: None,
            inverted_elements: 0,
            min_jacobian_ratio: 1.0,
            warnings: Vec::new(),
            warning_count: 0,
            max_force: 0.0,
            inverted: vec![false; reference_jacobian.len()],
            reference_jacobian,
            corners: Vec::new(),
        }
    }

    fn warn(&mut self, text: String) {
        self.warning_count += 1;
        if self.warnings.len() < MAX_WARNINGS {
            self.warnings.push(text);
        }
    }

    /// Checks the complementarity of the step's contact records. With
    /// `positional = false` (Moreau-Jean: its impulses are complementary to the
    /// normal velocity at the end of the step, docs/method.md section 5) the gap
    /// check is skipped, tension and the cone are checked.
    pub fn check_contacts(&mut self, contacts: &[Contact], r: &StepReport, positional: bool) {
        self.max_force =
            (r.contacts.iter()).fold(self.max_force, |m, c| m.max(c.normal_force.abs()));
        self.force_tolerance = (1e-10 * self.max_force).max(f64::MIN_POSITIVE);
        let (gap_tol, force_tol) = (self.gap_tolerance, self.force_tolerance);
        for (c, rec) in contacts.iter().zip(&r.contacts) {
            let here = |value: f64| Violation {
                value,
                step: r.step,
                t: r.t,
                contact: c.name.clone(),
                gap: rec.gap,
            };
            let p_n = rec.normal_force;
            if positional && rec.gap > gap_tol && p_n.abs() > force_tol {
                self.open_gap_forces += 1;
                if worse(&self.max_open_gap_force, p_n.abs()) {
                    self.max_open_gap_force = Some(here(p_n.abs()));
                }
                self.warn(format!(
                    "step {}, t = {:e}: contact {}: normal force {p_n:e} on an open gap {:e} (complementarity)",
                    r.step, r.t, c.name, rec.gap
                ));
            }
            if p_n > force_tol {
                self.tensions += 1;
                if worse(&self.max_tension, p_n) {
                    self.max_tension = Some(here(p_n));
                }
                self.warn(format!(
                    "step {}, t = {:e}: contact {}: tension p_n = {p_n:e} (complementarity)",
                    r.step, r.t, c.name
                ));
            }
            let bound = c.law.friction() * p_n.abs();
            let excess = rec.tangential_force.abs() - bound;
            if excess > force_tol {
                self.outside_cone += 1;
                if worse(&self.max_cone_excess, excess) {
                    self.max_cone_excess = Some(here(excess));
                }
                self.warn(format!(
                    "step {}, t = {:e}: contact {}: |p_tau| = {:e} exceeds mu |p_n| = {:e} (outside the friction cone)",
                    r.step, r.t, c.name, rec.tangential_force.abs(), bound
                ));
            }
        }
    }

    /// Checks every plane element's corner Jacobian determinants in the
    /// configuration x = X + `u` (the model's numbered dofs) after `step` at `t`.
    pub(crate) fn check_mesh(&mut self, model: &Model, u: &[f64], step: usize, t: f64) {
        let current = |n: usize| {
            let p = model.nodes[n].position;
            let d = |c: usize| model.dofs.dof(n, c).map_or(0.0, |i| u[i]);
            [p[0] + d(0), p[1] + d(1)]
        };
        let mut xy = std::mem::take(&mut self.corners);
        for (k, e) in model.plane_elements.iter().enumerate() {
            xy.clear();
            xy.extend(e.nodes.iter().map(|&n| current(n)));
            let det = min_jacobian(&xy);
            let ratio = det / self.reference_jacobian[k];
            if ratio < self.min_jacobian_ratio || ratio.is_nan() {
                self.min_jacobian_ratio = ratio;
            }
            if (det <= 0.0 || det.is_nan()) && !self.inverted[k] {
                self.inverted[k] = true;
                self.inverted_elements += 1;
                let names: Vec<&str> = e
                    .nodes
                    .iter()
                    .map(|&n| model.nodes[n].name.as_str())
                    .collect();
                self.warn(format!(
                    "step {step}, t = {t:e}: element {k} (nodes {}) is inverted (det J = {det:.4e} at a corner): the small-strain model has left its range there",
                    names.join(", ")
                ));
            }
        }
        self.corners = xy;
    }
}

fn worse(current: &Option<Violation>, value: f64) -> bool {
    current.as_ref().is_none_or(|v| value > v.value)
}
