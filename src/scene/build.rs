//! Checks a parsed scene file and builds the model: every value is validated and an
//! error names the file, the field path and the value.

use super::{
    BlockSection, Body, ChatterRemedy, ContactLaw, ContactMethodSection, ContactNormalSection,
    LinkSection, MaterialSection, PlaneKindSection, Scene, SceneFile, SupportSection, TimeMethod,
    Vector,
};
mod rigid;

use crate::contact::rigid::ContactPoint;
use crate::contact::{Contact, ContactNormal, Counterpart, DeformableSurface, Law, RigidSurface};
use crate::error::{Error, Result};
use crate::fem::beam::BeamSection;
use crate::fem::continuum::{PlaneKind, PlaneMaterial};
use crate::fem::mesh::{read_gmsh, rectangle, Grading, Mesh, XSide, YSide};
use crate::fem::model::{
    component_name, Bar, BaseExcitation, BeamElement, Link, ModelBuilder, NodalLoad, NodeDof,
    PlaneElement, PrescribedDisplacement,
};
use crate::fem::time_function::TimeFunction;
use crate::io::limits::Limits;
use crate::lcp::LcpMethod;
use crate::time::{ContactModel, GeneralizedAlpha, LcpSettings, Method, Newmark, Settings};
use std::collections::HashMap;
use std::num::NonZeroUsize;

pub(super) struct Builder<'a> {
    file: &'a str,
    dim: usize,
    model: ModelBuilder,
    /// Node names, including the aliases `<body>.start`, `.end`, `.mid`.
    names: HashMap<String, usize>,
    /// Named node sets `<block>.<set>` of continuum blocks.
    sets: HashMap<String, Vec<usize>>,
    /// Named edge sets `<block>.<set>` of continuum blocks, counter-clockwise round
    /// the block.
    edge_sets: HashMap<String, Vec<[usize; 2]>>,
    bodies: Vec<Body>,
    /// Where each body or stand-alone node name was given (`bars[0].name`).
    body_names: HashMap<String, String>,
    /// Where each name of a contact table (`[[contacts]]`, `[[rigid_contacts]]`,
    /// `[[surface_contacts]]`) was given.
    contact_tables: HashMap<String, String>,
    /// Where each contact name (as written in history.csv) comes from.
    contact_names: HashMap<String, String>,
    /// Rigid body names and their index in the model's rigid bodies.
    rigid: HashMap<String, usize>,
    limits: Limits,
}

impl<'a> Builder<'a> {
    pub(super) fn new(file: &'a str) -> Self {
        Self {
            file,
            dim: 1,
            model: ModelBuilder::default(),
            names: HashMap::new(),
            sets: HashMap::new(),
            edge_sets: HashMap::new(),
            bodies: Vec::new(),
            body_names: HashMap::new(),
            contact_tables: HashMap::new(),
            contact_names: HashMap::new(),
            rigid: HashMap::new(),
            limits: Limits::current(),
        }
    }

    fn err(&self, field: impl Into<String>, value: impl ToString, reason: &str) -> Error {
        let printable = |s: &str| crate::error::printable(s).into_owned();
        Error::Scene {
            file: self.file.into(),
            field: printable(&field.into()),
            value: printable(&value.to_string()),
            reason: printable(reason),
        }
    }

    /// A positive, finite and normal number (a subnormal one, below 2.2e-308, loses
    /// its precision and makes the matrices singular).
    fn positive(&self, field: impl Into<String>, v: f64) -> Result<f64> {
        if v >= f64::MIN_POSITIVE && v.is_finite() {
            Ok(v)
        } else if v > 0.0 && v.is_finite() {
            Err(self.err(
                field,
                num(v),
                "is subnormal (below 2.2e-308): too small to compute with, choose other units",
            ))
        } else {
            Err(self.err(field, num(v), "must be positive and finite"))
        }
    }

    /// `count` of `what` (elements, dofs) once `field` is added, within `limit`.
    fn within(
        &self,
        field: impl Into<String>,
        value: impl ToString,
        what: &str,
        count: f64,
        limit: f64,
    ) -> Result<()> {
        match crate::io::limits::over(&format!("{what} in the scene"), count, limit) {
            Some(reason) => Err(self.err(field, value, &reason)),
            None => Ok(()),
        }
    }

    /// Checks that a body adding `nodes` nodes and `elements` elements keeps the
    /// model within the size limits; `field` and `value` name what sets its size.
    fn body_size(
        &self,
        field: String,
        value: impl ToString,
        nodes: f64,
        elements: f64,
    ) -> Result<()> {
        let slots = (self.dim + usize::from(self.model.rotations)) as f64;
        let value = value.to_string();
        let elements = self.model_elements() as f64 + elements;
        self.within(&field, &value, "elements", elements, self.limits.elements)?;
        let dofs = (self.model.nodes.len() as f64 + nodes) * slots;
        self.within(field, value, "dofs", dofs, self.limits.dofs)
    }

    /// Elements of the model so far.
    fn model_elements(&self) -> usize {
        self.model.bars.len() + self.model.beams.len() + self.model.plane_elements.len()
    }

    fn non_negative(&self, field: impl Into<String>, v: f64) -> Result<f64> {
        if v >= 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, num(v), "must be zero or positive, and finite"))
        }
    }

    fn finite(&self, field: impl Into<String>, v: f64) -> Result<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, num(v), "must be finite"))
        }
    }

    fn time_function(&self, field: &str, f: &TimeFunction) -> Result<()> {
        f.validate()
            .map_err(|(sub, value, why)| self.err(format!("{field}.{sub}"), value, &why))
    }

    /// A unit vector with one component per direction.
    fn unit_vector(&self, field: &str, v: &[f64]) -> Result<Vec<f64>> {
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if v.len() != self.dim || v.iter().any(|x| !x.is_finite()) || (norm - 1.0).abs() > 1e-9 {
            return Err(self.err(
                field,
                format!("{v:?}"),
                &format!("must be a unit vector with {} component(s)", self.dim),
            ));
        }
        Ok(v.to_vec())
    }

    /// A node name or a block's node set name.
    fn nodes_of(&self, field: String, name: &str) -> Result<Vec<usize>> {
        match self.sets.get(name) {
            Some(set) => Ok(set.clone()),
            None => self.node(field, name).map(|n| vec![n]),
        }
    }

    /// An entry of a contact's `nodes`: a node or a non-empty node set.
    fn node_list_entry(&self, field: String, name: &str) -> Result<Vec<usize>> {
        let nodes = self.nodes_of(field.clone(), name)?;
        if nodes.is_empty() {
            return Err(self.err(field, format!("\"{name}\""), "is an empty node set"));
        }
        Ok(nodes)
    }

    fn node(&self, field: String, name: &str) -> Result<usize> {
        self.names.get(name).copied().ok_or_else(|| {
            self.err(
                field,
                format!("\"{name}\""),
                "no such node (body nodes are <body>.start, <body>.end, <body>.mid and <body>.<i>, i = 0..elements)",
            )
        })
    }

    /// A dof slot name: "x", "y" (2-D) or "rz" (frame models).
    fn component(&self, field: String, name: &str) -> Result<usize> {
        let slots = self.dim + usize::from(self.model.rotations);
        (0..slots)
            .find(|&c| component_name(c) == name)
            .ok_or_else(|| {
                let valid: Vec<_> = (0..slots).map(component_name).collect();
                self.err(
                    field,
                    format!("\"{name}\""),
                    &format!("must be one of {valid:?}"),
                )
            })
    }

    /// A name that goes into messages and history.csv: non-empty, no control
    /// characters.
    fn name(&self, field: &str, name: &str) -> Result<()> {
        if name.is_empty() {
            return Err(self.err(field, "\"\"", "a name must not be empty"));
        }
        if name.chars().any(char::is_control) {
            return Err(self.err(
                field,
                format!("{name:?}"),
                "a name must not contain control characters (it is written into history.csv)",
            ));
        }
        Ok(())
    }

    /// A new body or stand-alone node name (bars, frames, blocks and nodes share
    /// one namespace): valid, with no '.', given once.
    fn new_name(&mut self, field: String, name: &str) -> Result<()> {
        self.name(&field, name)?;
        if name.contains('.') {
            return Err(self.err(
                field,
                format!("\"{name}\""),
                "a body or node name must not contain '.' (it names the body's nodes <name>.<i>)",
            ));
        }
        let kinds = "names of bars, frames, blocks and nodes";
        self.unique(&self.body_names, &field, name, kinds)?;
        self.body_names.insert(name.into(), field);
        Ok(())
    }

    /// An error naming both places if `name`, given at `field`, is in `places`
    /// (where each name was given); `kinds` says what must be unique.
    fn unique(
        &self,
        places: &HashMap<String, String>,
        field: &str,
        name: &str,
        kinds: &str,
    ) -> Result<()> {
        match places.get(name) {
            Some(first) => Err(self.err(
                field,
                format!("\"{name}\""),
                &format!("duplicates {first} ({kinds} must be unique)"),
            )),
            None => Ok(()),
        }
    }

    /// The name of a contact table (`contacts[0].name`): valid, not the reserved
    /// "contacts" of history.csv's totals, and unique over every contact table.
    fn contact_table(&mut self, field: String, name: &str) -> Result<()> {
        self.name(&field, name)?;
        if name == "contacts" {
            return Err(self.err(
                field,
                format!("\"{name}\""),
                "is reserved for the totals over all contacts in history.csv",
            ));
        }
        let kinds = "names of contacts, rigid_contacts and surface_contacts";
        self.unique(&self.contact_tables, &field, name, kinds)?;
        self.contact_tables.insert(name.into(), field);
        Ok(())
    }

    /// A contact made from `field` (a node list entry) under the history.csv name
    /// `name`, which no other entry may make.
    fn contact_made(&mut self, field: String, value: &str, name: &str) -> Result<()> {
        if let Some(first) = self.contact_names.get(name) {
            return Err(self.err(
                &field,
                value,
                &format!("gives the contact \"{name}\" a second time (first from {first}): a node is listed twice"),
            ));
        }
        self.contact_names.insert(name.into(), field);
        Ok(())
    }

    pub(super) fn build(mut self, raw: SceneFile, default_name: &str) -> Result<Scene> {
        let (newmark, dt, t_end) = self.time(&raw)?;
        self.dim = match raw.dimension {
            d @ (1 | 2) => d,
            d => return Err(self.err("dimension", d, "must be 1 (axial) or 2 (plane)")),
        };
        self.model.dim = self.dim;
        self.model.rotations = !raw.frames.is_empty() || !raw.rigid_bodies.is_empty();
        if raw.bars.is_empty()
            && raw.frames.is_empty()
            && raw.nodes.is_empty()
            && raw.blocks.is_empty()
            && raw.rigid_bodies.is_empty()
        {
            return Err(self.err(
                "blocks",
                "[]",
                "the scene has no bars, frames, blocks, nodes or rigid bodies",
            ));
        }
        self.model.mass_redistribution =
            raw.contact_method.remedy == ChatterRemedy::MassRedistribution;
        let materials = self.materials(&raw.materials)?;
        self.bars(&raw, &materials)?;
        self.frames(&raw, &materials)?;
        self.blocks(&raw, &materials)?;
        self.nodes(&raw)?;
        self.rigid_bodies(&raw)?;
        self.point_masses(&raw)?;
        self.links(&raw.springs, "springs", "stiffness")?;
        self.links(&raw.dashpots, "dashpots", "damping")?;
        self.supports(&raw.supports)?;
        self.loads(&raw)?;
        self.contacts(&raw)?;
        self.rigid_contacts(&raw)?;
        self.body_contacts(&raw)?;
        self.surface_contacts(&raw)?;
        self.rigid_rows(&raw)?;
        self.base_excitation(&raw)?;
        let d = &raw.damping;
        self.model.rayleigh = (
            self.non_negative("damping.rayleigh_alpha", d.rayleigh_alpha)?,
            self.non_negative("damping.rayleigh_beta", d.rayleigh_beta)?,
        );
        let mut probes: Vec<(String, usize)> = Vec::new();
        for (i, p) in raw.output.probes.iter().enumerate() {
            let field = format!("output.probes[{i}]");
            if let Some(first) = raw.output.probes[..i].iter().position(|q| q == p) {
                return Err(self.err(
                    field,
                    format!("\"{p}\""),
                    &format!("duplicates output.probes[{first}]"),
                ));
            }
            probes.push((p.clone(), self.node(field, p)?));
        }
        if raw.output.every == 0 {
            return Err(self.err("output.every", 0, "must be at least 1"));
        }
        if raw.output.vtk_every == Some(0) {
            return Err(self.err("output.vtk_every", 0, "must be at least 1"));
        }
        let settings = self.settings(&raw, newmark)?;
        let file = self.file;
        let model = self.model.build().map_err(|e| match e {
            Error::Model(m) => Error::Model(format!("{file}: {m}")),
            other => other,
        })?;
        let scene = Scene {
            name: raw.name.unwrap_or_else(|| default_name.into()),
            description: raw.description,
            model,
            dt,
            t_end,
            settings,
            probes,
            write_history: raw.output.history,
            output_every: raw.output.every,
            write_plot: raw.output.plot,
            vtk_every: raw.output.vtk_every,
            bodies: self.bodies,
        };
        history_size(file, self.limits.history_values, &scene)?;
        Ok(scene)
    }

    /// The run settings of `[time]`, `[contact_method]` and `[lcp]`, every
    /// combination checked once (docs/scene-format.md).
    fn settings(&self, raw: &SceneFile, newmark: Newmark) -> Result<Settings> {
        let remedy = raw.contact_method.remedy;
        let contact = self.contact_model(&raw.contact_method)?;
        let penalty = match contact {
            ContactModel::Penalty { stiffness } => Some(stiffness),
            ContactModel::Pqp => None,
        };
        let method = match raw.time.method {
            TimeMethod::Newmark => Method::Newmark {
                newmark,
                remedy,
                contact,
            },
            TimeMethod::GeneralizedAlpha => Method::GeneralizedAlpha {
                alpha: self.generalized_alpha(raw)?,
                remedy,
                contact,
            },
            TimeMethod::CentralDifference => self.central_difference(raw, penalty)?,
            TimeMethod::MoreauJean => self.moreau_jean(raw, penalty)?,
            TimeMethod::NonsmoothGeneralizedAlpha => {
                self.nonsmooth_generalized_alpha(raw, penalty)?
            }
        };
        if !raw.time.method.has_algorithmic_dissipation() {
            let t = &raw.time;
            for (key, v) in [
                ("rho_inf", t.rho_inf),
                ("alpha_m", t.alpha_m),
                ("alpha_f", t.alpha_f),
            ] {
                if let Some(v) = v {
                    return Err(self.err(
                        format!("time.{key}"),
                        v,
                        "belongs to generalized-alpha (method = \"generalized_alpha\" or \"nonsmooth_generalized_alpha\")",
                    ));
                }
            }
        }
        let impulses = matches!(
            raw.time.method,
            TimeMethod::MoreauJean | TimeMethod::NonsmoothGeneralizedAlpha
        );
        if let (Some(v), false) = (raw.time.restitution, impulses) {
            return Err(self.err(
                "time.restitution",
                v,
                "belongs to the impulse methods (method = \"moreau_jean\" or \"nonsmooth_generalized_alpha\")",
            ));
        }
        if raw.time.method != TimeMethod::MoreauJean {
            for (key, v) in [("theta", raw.time.theta)] {
                if let Some(v) = v {
                    return Err(self.err(
                        format!("time.{key}"),
                        v,
                        "belongs to Moreau-Jean (method = \"moreau_jean\"); Newmark takes beta and gamma",
                    ));
                }
            }
        }
        let solver = match &raw.lcp.solver {
            None => LcpMethod::default(),
            Some(name) => name
                .parse::<LcpMethod>()
                .map_err(|reason| self.err("lcp.solver", format!("\"{name}\""), &reason))?,
        };
        let explicit_or_impulses = matches!(
            raw.time.method,
            TimeMethod::CentralDifference
                | TimeMethod::MoreauJean
                | TimeMethod::NonsmoothGeneralizedAlpha
        );
        if let (Some(name), true) = (&raw.lcp.solver, explicit_or_impulses) {
            return Err(self.err(
                "lcp.solver",
                format!("\"{name}\""),
                "chooses the LCP solver of Newmark (method = \"newmark\" or \"generalized_alpha\"): Moreau-Jean and the nonsmooth generalized-alpha scheme solve their LCPs with Lemke (lcp.max_pivots applies), central differences solve none",
            ));
        }
        self.symmetric_solver(raw, &solver)?;
        let lcp = LcpSettings {
            solver,
            max_pivots: NonZeroUsize::new(raw.lcp.max_pivots),
            export: None,
            reaction_over_all: false,
        };
        Ok(Settings { method, lcp })
    }

    /// `method = "central_difference"`: penalty contact when there are contacts, no
    /// chatter remedy.
    fn central_difference(&self, raw: &SceneFile, penalty: Option<f64>) -> Result<Method> {
        let any_contacts = !raw.contacts.is_empty()
            || !raw.rigid_contacts.is_empty()
            || !raw.body_contacts.is_empty()
            || !raw.surface_contacts.is_empty();
        if penalty.is_none() && any_contacts {
            return Err(self.err(
                "time.method",
                "central_difference",
                "explicit central differences need penalty contact: set [contact_method] law = \"penalty\" and penalty",
            ));
        }
        if let Some(remedy) = remedy_name(raw.contact_method.remedy) {
            return Err(self.err(
                "contact_method.remedy",
                remedy,
                "central differences take no chatter remedy (they need mass at every node): use remedy = \"none\"",
            ));
        }
        Ok(Method::CentralDifference { penalty })
    }

    /// `method = "moreau_jean"`: theta (default 1/2) and restitution (default 0) in
    /// range, the PQP law, no contact-stabilised scheme.
    fn moreau_jean(&self, raw: &SceneFile, penalty: Option<f64>) -> Result<Method> {
        let theta = raw.time.theta.unwrap_or(0.5);
        let restitution = raw.time.restitution.unwrap_or(0.0);
        if !(0.5..=1.0).contains(&theta) {
            return Err(self.err("time.theta", theta, "must be in [0.5, 1]"));
        }
        if !(0.0..=1.0).contains(&restitution) {
            return Err(self.err("time.restitution", restitution, "must be in [0, 1]"));
        }
        if penalty.is_some() {
            return Err(self.err(
                "contact_method.law",
                "penalty",
                "Moreau-Jean enforces the contact at velocity level without penalty: use law = \"pqp\"",
            ));
        }
        let remedy = raw.contact_method.remedy;
        if remedy == ChatterRemedy::ContactStabilized {
            return Err(self.err(
                "contact_method.remedy",
                "contact_stabilized",
                "Moreau-Jean is its own scheme: use remedy = \"none\"",
            ));
        }
        Ok(Method::MoreauJean {
            theta,
            restitution,
            remedy,
        })
    }

    /// `method = "nonsmooth_generalized_alpha"` (docs/method.md section 5.15): the
    /// generalized-alpha weights as for `"generalized_alpha"`, restitution (default 0)
    /// in [0, 1], the PQP law and remedy = "none" only (its position correction and
    /// velocity jump act through M^-1, which mass redistribution makes singular; the
    /// contact-stabilised scheme is another scheme).
    fn nonsmooth_generalized_alpha(&self, raw: &SceneFile, penalty: Option<f64>) -> Result<Method> {
        if penalty.is_some() {
            return Err(self.err(
                "contact_method.law",
                "penalty",
                "the nonsmooth generalized-alpha scheme enforces the contact at position and velocity level without penalty: use law = \"pqp\"",
            ));
        }
        if let Some(remedy) = remedy_name(raw.contact_method.remedy) {
            return Err(self.err(
                "contact_method.remedy",
                remedy,
                "the nonsmooth generalized-alpha scheme is its own remedy and needs mass at every node (its corrections act through M^-1): use remedy = \"none\"",
            ));
        }
        let restitution = raw.time.restitution.unwrap_or(0.0);
        if !(0.0..=1.0).contains(&restitution) {
            return Err(self.err("time.restitution", restitution, "must be in [0, 1]"));
        }
        Ok(Method::NonsmoothGeneralizedAlpha {
            alpha: self.generalized_alpha(raw)?,
            restitution,
        })
    }

    /// `lcp.solver = "pgs"` or `"qp"` need a symmetric M: frictionless contacts
    /// (docs/method.md section 2: friction makes M non-symmetric).
    fn symmetric_solver(&self, raw: &SceneFile, solver: &LcpMethod) -> Result<()> {
        if !matches!(solver, LcpMethod::Pgs(_) | LcpMethod::Qp(_))
            || !self.model.contacts.iter().any(|c| c.is_frictional())
        {
            return Ok(());
        }
        let frictional = raw
            .contacts
            .iter()
            .map(|c| c.friction)
            .enumerate()
            .map(|(i, f)| (format!("contacts[{i}]"), f))
            .chain(
                raw.rigid_contacts
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (format!("rigid_contacts[{i}]"), c.friction)),
            )
            .chain(
                raw.body_contacts
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (format!("body_contacts[{i}]"), c.friction)),
            )
            .chain(
                raw.surface_contacts
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (format!("surface_contacts[{i}]"), c.friction)),
            )
            .find(|(_, f)| Law::with_friction(*f).is_frictional())
            .map(|(table, f)| format!("{table}.friction = {f}"))
            .unwrap_or_default();
        Err(self.err(
            "lcp.solver",
            format!("\"{}\"", solver.name()),
            &format!(
                "solves symmetric LCPs only, i.e. frictionless contacts, and {frictional} makes M non-symmetric: use \"lemke\" or \"robust\""
            ),
        ))
    }

    /// The contact law: PQP, or `law = "penalty"` with its stiffness (docs/penalty.md).
    fn contact_model(&self, m: &ContactMethodSection) -> Result<ContactModel> {
        match (m.law, m.penalty) {
            (ContactLaw::Pqp, None) => Ok(ContactModel::Pqp),
            (ContactLaw::Pqp, Some(eps)) => Err(self.err(
                "contact_method.penalty",
                eps,
                "is only used with law = \"penalty\" (the PQP law is penalty-free)",
            )),
            (ContactLaw::Penalty, None) => Err(self.err(
                "contact_method.penalty",
                "(missing)",
                "law = \"penalty\" needs the penalty stiffness (force per unit length)",
            )),
            (ContactLaw::Penalty, Some(_)) if m.remedy == ChatterRemedy::ContactStabilized => {
                Err(self.err(
                    "contact_method.remedy",
                    "contact_stabilized",
                    "the contact-stabilised scheme is defined for the PQP law only; use \"none\" or \"mass_redistribution\" with penalty contact",
                ))
            }
            (ContactLaw::Penalty, Some(eps)) => Ok(ContactModel::Penalty {
                stiffness: self.positive("contact_method.penalty", eps)?,
            }),
        }
    }

    /// The generalized-alpha parameters of `method = "generalized_alpha"`
    /// (docs/method.md section 5.14): from `rho_inf` (absent: 1) or from both
    /// `alpha_m` and `alpha_f`, beta and gamma derived (the keys stay at their
    /// defaults); `None` for the other methods, which take none of these keys.
    fn generalized_alpha(&self, raw: &SceneFile) -> Result<GeneralizedAlpha> {
        let t = &raw.time;
        let alpha = match (t.rho_inf, t.alpha_m, t.alpha_f) {
            (Some(rho), None, None) => GeneralizedAlpha::from_spectral_radius(rho)
                .map_err(|_| self.err("time.rho_inf", rho, "must be in [0, 1]"))?,
            (None, Some(am), Some(af)) => GeneralizedAlpha::from_alphas(am, af).map_err(|_| {
                self.err(
                    "time.alpha_m",
                    am,
                    &format!("with time.alpha_f = {af}: needs alpha_m <= alpha_f <= 1/2 (unconditional stability)"),
                )
            })?,
            (None, None, None) => GeneralizedAlpha::from_spectral_radius(1.0)?,
            (Some(rho), _, _) => {
                return Err(self.err(
                    "time.rho_inf",
                    rho,
                    "give either rho_inf or both alpha_m and alpha_f, not both",
                ))
            }
            (None, Some(_), None) | (None, None, Some(_)) => {
                let (given, missing) = if t.alpha_m.is_some() {
                    ("alpha_m", "alpha_f")
                } else {
                    ("alpha_f", "alpha_m")
                };
                return Err(self.err(
                    format!("time.{given}"),
                    t.alpha_m.or(t.alpha_f).unwrap_or_default(),
                    &format!("needs time.{missing} too (or give rho_inf alone)"),
                ));
            }
        };
        let default = Newmark::average_acceleration();
        for (key, v, d) in [
            ("beta", t.beta, default.beta),
            ("gamma", t.gamma, default.gamma),
        ] {
            if v != d {
                return Err(self.err(
                    format!("time.{key}"),
                    v,
                    "is derived by generalized-alpha from rho_inf (or alpha_m, alpha_f): leave it out",
                ));
            }
        }
        if raw.contact_method.remedy == ChatterRemedy::ContactStabilized {
            return Err(self.err(
                "contact_method.remedy",
                "contact_stabilized",
                "is defined for the trapezoidal rule only, not for generalized-alpha: use \"mass_redistribution\" or \"none\"",
            ));
        }
        Ok(alpha)
    }

    fn time(&self, raw: &SceneFile) -> Result<(Newmark, f64, f64)> {
        let dt = self.positive("time.dt", raw.time.dt)?;
        let t_end = self.positive("time.t_end", raw.time.t_end)?;
        let beta = self.positive("time.beta", raw.time.beta)?;
        let gamma = raw.time.gamma;
        if !(gamma >= 0.5 && gamma.is_finite()) {
            return Err(self.err(
                "time.gamma",
                gamma,
                "must be >= 1/2 (smaller values are unstable)",
            ));
        }
        if beta > 0.5 {
            return Err(self.err("time.beta", beta, "must be <= 1/2"));
        }
        if dt > t_end {
            return Err(self.err(
                "time.dt",
                num(dt),
                &format!(
                    "is larger than time.t_end = {t_end}: the run would take one step, past t_end"
                ),
            ));
        }
        if let Some(reason) =
            crate::io::limits::over("steps (t_end / dt)", t_end / dt, self.limits.steps)
        {
            return Err(self.err("time.dt", num(dt), &reason));
        }
        Ok((Newmark { beta, gamma }, dt, t_end))
    }

    fn materials<'m>(
        &self,
        list: &'m [MaterialSection],
    ) -> Result<HashMap<String, &'m MaterialSection>> {
        let mut out = HashMap::new();
        for (i, m) in list.iter().enumerate() {
            let f = format!("materials[{i}]");
            self.name(&format!("{f}.name"), &m.name)?;
            if let Some(first) = list[..i].iter().position(|o| o.name == m.name) {
                return Err(self.err(
                    format!("{f}.name"),
                    format!("\"{}\"", m.name),
                    &format!("duplicates materials[{first}].name"),
                ));
            }
            self.positive(format!("{f}.youngs_modulus"), m.youngs_modulus)?;
            self.positive(format!("{f}.density"), m.density)?;
            if let Some(nu) = m.poisson {
                self.finite(format!("{f}.poisson"), nu)?;
            }
            out.insert(m.name.clone(), m);
        }
        Ok(out)
    }

    fn material<'m>(
        &self,
        field: String,
        materials: &HashMap<String, &'m MaterialSection>,
        name: &str,
    ) -> Result<&'m MaterialSection> {
        materials
            .get(name)
            .copied()
            .ok_or_else(|| self.err(field, format!("\"{name}\""), "no material of that name"))
    }

    /// Adds `elements + 1` nodes on the segment p0..p1 named `<body>.<i>` with the
    /// aliases `.start`, `.end` and (even counts) `.mid`; returns the first index.
    fn body_nodes(&mut self, name: &str, p0: [f64; 2], p1: [f64; 2], elements: usize) -> usize {
        let first = self.model.nodes.len();
        for k in 0..=elements {
            let s = k as f64 / elements as f64;
            let p = [p0[0] + s * (p1[0] - p0[0]), p0[1] + s * (p1[1] - p0[1])];
            let node = self.model.add_node(format!("{name}.{k}"), p);
            self.names.insert(format!("{name}.{k}"), node);
        }
        self.names.insert(format!("{name}.start"), first);
        self.names.insert(format!("{name}.end"), first + elements);
        if elements.is_multiple_of(2) {
            self.names
                .insert(format!("{name}.mid"), first + elements / 2);
        }
        self.bodies.push(Body {
            name: name.into(),
            nodes: first..first + elements + 1,
        });
        first
    }

    fn bars(
        &mut self,
        raw: &SceneFile,
        materials: &HashMap<String, &MaterialSection>,
    ) -> Result<()> {
        if !raw.bars.is_empty() && self.dim != 1 {
            return Err(self.err(
                "bars",
                format!("{} bars", raw.bars.len()),
                "bars are axial (1-D) elements: use frames in a dimension = 2 scene",
            ));
        }
        for (i, bar) in raw.bars.iter().enumerate() {
            let f = format!("bars[{i}]");
            let length = self.positive(format!("{f}.length"), bar.length)?;
            let area = self.positive(format!("{f}.area"), bar.area)?;
            let start = self.finite(format!("{f}.start"), bar.start)?;
            let velocity = self.finite(format!("{f}.velocity"), bar.velocity)?;
            if bar.elements == 0 {
                return Err(self.err(format!("{f}.elements"), 0, "must be at least 1"));
            }
            let mat = self.material(format!("{f}.material"), materials, &bar.material)?;
            self.new_name(format!("{f}.name"), &bar.name)?;
            let n = bar.elements as f64;
            self.body_size(format!("{f}.elements"), bar.elements, n + 1.0, n)?;
            let first =
                self.body_nodes(&bar.name, [start, 0.0], [start + length, 0.0], bar.elements);
            for k in 0..=bar.elements {
                self.model.initial_velocity[first + k] = velocity;
            }
            for k in 0..bar.elements {
                self.model.bars.push(Bar {
                    nodes: [first + k, first + k + 1],
                    area,
                    youngs_modulus: mat.youngs_modulus,
                    density: mat.density,
                    mass: bar.mass,
                });
            }
        }
        Ok(())
    }

    fn frames(
        &mut self,
        raw: &SceneFile,
        materials: &HashMap<String, &MaterialSection>,
    ) -> Result<()> {
        if !raw.frames.is_empty() && self.dim != 2 {
            return Err(self.err(
                "frames",
                format!("{} frames", raw.frames.len()),
                "frames are plane elements: set dimension = 2",
            ));
        }
        for (i, fr) in raw.frames.iter().enumerate() {
            let f = format!("frames[{i}]");
            for (key, p) in [("start", fr.start), ("end", fr.end)] {
                for c in p {
                    self.finite(format!("{f}.{key}"), c)?;
                }
            }
            let length = (fr.end[0] - fr.start[0]).hypot(fr.end[1] - fr.start[1]);
            if length.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(self.err(
                    format!("{f}.end"),
                    format!("{:?}", fr.end),
                    "must differ from start",
                ));
            }
            if fr.elements == 0 {
                return Err(self.err(format!("{f}.elements"), 0, "must be at least 1"));
            }
            let section = BeamSection {
                youngs_modulus: self
                    .material(format!("{f}.material"), materials, &fr.material)?
                    .youngs_modulus,
                density: materials[&fr.material].density,
                area: self.positive(format!("{f}.area"), fr.area)?,
                inertia: self.positive(format!("{f}.inertia"), fr.inertia)?,
            };
            let stiffness_damping =
                self.non_negative(format!("{f}.stiffness_damping"), fr.stiffness_damping)?;
            self.new_name(format!("{f}.name"), &fr.name)?;
            let n = fr.elements as f64;
            self.body_size(format!("{f}.elements"), fr.elements, n + 1.0, n)?;
            let first = self.body_nodes(&fr.name, fr.start, fr.end, fr.elements);
            for k in 0..fr.elements {
                self.model.beams.push(BeamElement {
                    nodes: [first + k, first + k + 1],
                    section,
                    mass: fr.mass,
                    stiffness_damping,
                });
            }
        }
        Ok(())
    }

    fn blocks(
        &mut self,
        raw: &SceneFile,
        materials: &HashMap<String, &MaterialSection>,
    ) -> Result<()> {
        if !raw.blocks.is_empty() && self.dim != 2 {
            return Err(self.err(
                "blocks",
                format!("{} blocks", raw.blocks.len()),
                "blocks are plane continua: set dimension = 2",
            ));
        }
        for (i, b) in raw.blocks.iter().enumerate() {
            let f = format!("blocks[{i}]");
            let m = self.material(format!("{f}.material"), materials, &b.material)?;
            let poisson = m.poisson.ok_or_else(|| {
                self.err(
                    format!("{f}.material"),
                    format!("\"{}\"", b.material),
                    "the material needs `poisson` for a continuum block",
                )
            })?;
            let material = PlaneMaterial {
                youngs_modulus: m.youngs_modulus,
                poisson,
                density: m.density,
                thickness: b.thickness,
                kind: match b.kind {
                    PlaneKindSection::PlaneStrain => PlaneKind::PlaneStrain,
                    PlaneKindSection::PlaneStress => PlaneKind::PlaneStress,
                },
            };
            material.validate().map_err(|(field, why)| {
                let field = if field == "thickness" {
                    format!("{f}.thickness")
                } else {
                    let i = raw.materials.iter().position(|m| m.name == b.material);
                    format!("materials[{}].{field}", i.unwrap_or_default())
                };
                let (value, reason) = why.split_once(": ").unwrap_or((&why, "invalid"));
                self.err(field, value, reason)
            })?;
            self.new_name(format!("{f}.name"), &b.name)?;
            let mesh = self.block_mesh(&f, b)?;
            self.node_set_names(&f, b, &mesh)?;
            let first = self.model.nodes.len();
            for (k, p) in mesh.nodes.iter().enumerate() {
                let node = self.model.add_node(format!("{}.{k}", b.name), *p);
                self.names.insert(format!("{}.{k}", b.name), node);
            }
            for (set, nodes) in &mesh.node_sets {
                self.sets.insert(
                    format!("{}.{set}", b.name),
                    nodes.iter().map(|n| n + first).collect(),
                );
            }
            for (set, edges) in &mesh.edge_sets {
                self.edge_sets.insert(
                    format!("{}.{set}", b.name),
                    edges.iter().map(|e| e.map(|n| n + first)).collect(),
                );
            }
            for c in 0..2 {
                let v = self.finite(format!("{f}.velocity"), b.velocity[c])?;
                for node in first..first + mesh.nodes.len() {
                    self.model.initial_velocity[node * 2 + c] = v;
                }
            }
            for (_, cell) in &mesh.cells {
                self.model.plane_elements.push(PlaneElement {
                    nodes: cell.iter().map(|n| n + first).collect(),
                    material,
                    mass: b.mass,
                });
            }
            self.bodies.push(Body {
                name: b.name.clone(),
                nodes: first..first + mesh.nodes.len(),
            });
        }
        Ok(())
    }

    /// Checks that no node set of the block's mesh (a Gmsh physical group) takes
    /// the name of one of its nodes, `<block>.<i>`.
    fn node_set_names(&self, f: &str, b: &BlockSection, mesh: &Mesh) -> Result<()> {
        let clash = mesh
            .node_sets
            .keys()
            .find(|set| set.parse::<usize>().is_ok_and(|i| i < mesh.nodes.len()));
        match clash {
            Some(set) => Err(self.err(
                format!("{f}.mesh"),
                format!("\"{}\"", b.mesh.as_deref().unwrap_or_default()),
                &format!(
                    "the physical group \"{set}\" gives the node set \"{}.{set}\", which is also the name of node {set}: rename the group",
                    b.name
                ),
            )),
            None => Ok(()),
        }
    }

    /// The block's mesh: a Gmsh file (relative to the scene file) or a rectangle.
    fn block_mesh(&self, f: &str, b: &BlockSection) -> Result<Mesh> {
        if let Some(file) = &b.mesh {
            if b.origin.is_some() || b.size.is_some() || b.nx.is_some() || b.ny.is_some() {
                return Err(self.err(
                    format!("{f}.mesh"),
                    format!("\"{file}\""),
                    "give either `mesh` or origin/size/nx/ny, not both",
                ));
            }
            let dir = std::path::Path::new(self.file)
                .parent()
                .unwrap_or(std::path::Path::new(""));
            let mesh = read_gmsh(&dir.join(file)).map_err(|e| {
                self.err(format!("{f}.mesh"), format!("\"{file}\""), &e.to_string())
            })?;
            let (nodes, cells) = (mesh.nodes.len() as f64, mesh.cells.len() as f64);
            self.body_size(format!("{f}.mesh"), format!("\"{file}\""), nodes, cells)?;
            return Ok(mesh);
        }
        let missing = |key: &str| {
            self.err(
                format!("{f}.{key}"),
                "missing",
                "a rectangle block needs origin, size, nx and ny (or a mesh file)",
            )
        };
        let grading = match &b.grading {
            None => Grading::uniform(),
            Some(g) => Grading {
                ratio_x: g.ratio_x,
                ratio_y: g.ratio_y,
                fine_x: match g.fine_x.as_str() {
                    "left" => XSide::Left,
                    "right" => XSide::Right,
                    other => {
                        return Err(self.err(
                            format!("{f}.grading.fine_x"),
                            format!("\"{other}\""),
                            "must be \"left\" or \"right\"",
                        ))
                    }
                },
                fine_y: match g.fine_y.as_str() {
                    "bottom" => YSide::Bottom,
                    "top" => YSide::Top,
                    other => {
                        return Err(self.err(
                            format!("{f}.grading.fine_y"),
                            format!("\"{other}\""),
                            "must be \"bottom\" or \"top\"",
                        ))
                    }
                },
            },
        };
        let (origin, size) = (
            b.origin.ok_or_else(|| missing("origin"))?,
            b.size.ok_or_else(|| missing("size"))?,
        );
        let (nx, ny) = (
            b.nx.ok_or_else(|| missing("nx"))?,
            b.ny.ok_or_else(|| missing("ny"))?,
        );
        let (fx, fy) = (nx as f64, ny as f64);
        self.body_size(
            format!("{f}.nx x ny"),
            format!("{nx} x {ny}"),
            (fx + 1.0) * (fy + 1.0),
            fx * fy,
        )?;
        rectangle(origin, size, nx, ny, grading).map_err(|e| match e {
            crate::fem::mesh::MeshError::Argument {
                field,
                value,
                reason,
            } => {
                let key = match field {
                    "origin x" => "origin[0]",
                    "origin y" => "origin[1]",
                    "size x" => "size[0]",
                    "size y" => "size[1]",
                    "ratio_x" => "grading.ratio_x",
                    "ratio_y" => "grading.ratio_y",
                    other => other,
                };
                self.err(format!("{f}.{key}"), value, &reason)
            }
            other => self.err(f, b.name.clone(), &other.to_string()),
        })
    }

    fn nodes(&mut self, raw: &SceneFile) -> Result<()> {
        for (i, n) in raw.nodes.iter().enumerate() {
            let f = format!("nodes[{i}]");
            let x = self.finite(format!("{f}.x"), n.x)?;
            let y = self.finite(format!("{f}.y"), n.y)?;
            if self.dim == 1 && y != 0.0 {
                return Err(self.err(format!("{f}.y"), y, "must be 0 in an axial (1-D) scene"));
            }
            let velocity = match &n.velocity {
                Vector::Scalar(v) => {
                    let mut out = vec![0.0; self.dim];
                    out[0] = *v;
                    out
                }
                Vector::Components(v) if v.len() == self.dim => v.clone(),
                Vector::Components(v) => {
                    return Err(self.err(
                        format!("{f}.velocity"),
                        format!("{v:?}"),
                        &format!("needs {} component(s)", self.dim),
                    ))
                }
            };
            for &v in &velocity {
                self.finite(format!("{f}.velocity"), v)?;
            }
            self.new_name(format!("{f}.name"), &n.name)?;
            let node = self.model.add_node(n.name.clone(), [x, y]);
            let dim = self.dim;
            self.model.initial_velocity[node * dim..(node + 1) * dim].copy_from_slice(&velocity);
            self.names.insert(n.name.clone(), node);
        }
        Ok(())
    }

    fn point_masses(&mut self, raw: &SceneFile) -> Result<()> {
        for (i, pm) in raw.point_masses.iter().enumerate() {
            let f = format!("point_masses[{i}]");
            let nd = self.node(format!("{f}.node"), &pm.node)?;
            let mass = self.positive(format!("{f}.mass"), pm.mass)?;
            self.model.point_masses.push((nd, mass));
        }
        Ok(())
    }

    /// Springs (`key = "stiffness"`) or dashpots (`key = "damping"`).
    fn links(&mut self, links: &[LinkSection], kind: &str, key: &str) -> Result<()> {
        for (i, l) in links.iter().enumerate() {
            let f = format!("{kind}[{i}]");
            let (value, other) = if key == "stiffness" {
                (l.stiffness, l.damping.map(|_| "damping"))
            } else {
                (l.damping, l.stiffness.map(|_| "stiffness"))
            };
            if let Some(other) = other {
                return Err(self.err(
                    format!("{f}.{other}"),
                    "given",
                    &format!("a {} entry takes `{key}` only", &kind[..kind.len() - 1]),
                ));
            }
            let value =
                value.ok_or_else(|| self.err(format!("{f}.{key}"), "missing", "required"))?;
            let value = self.positive(format!("{f}.{key}"), value)?;
            let n1 = self.node(format!("{f}.node1"), &l.node1)?;
            let n2 = l
                .node2
                .as_ref()
                .map(|n| self.node(format!("{f}.node2"), n))
                .transpose()?;
            if n2 == Some(n1) {
                return Err(self.err(
                    format!("{f}.node2"),
                    format!("\"{}\"", l.node1),
                    "a link needs two different nodes",
                ));
            }
            let direction = match (&l.direction, n2) {
                (Some(d), _) => self.unit_vector(&format!("{f}.direction"), d)?,
                (None, _) if self.dim == 1 => vec![1.0],
                (None, Some(n2)) => {
                    let (a, b) = (self.model.nodes[n1].position, self.model.nodes[n2].position);
                    let d = [b[0] - a[0], b[1] - a[1]];
                    let len = d[0].hypot(d[1]);
                    if len == 0.0 {
                        return Err(self.err(
                            format!("{f}.direction"),
                            "missing",
                            "the nodes coincide: give the direction",
                        ));
                    }
                    vec![d[0] / len, d[1] / len]
                }
                (None, None) => {
                    return Err(self.err(
                        format!("{f}.direction"),
                        "missing",
                        "a link to the ground needs a direction in 2-D",
                    ))
                }
            };
            let link = Link {
                node1: n1,
                node2: n2,
                value,
                direction,
            };
            if key == "stiffness" {
                self.model.springs.push(link);
            } else {
                self.model.dashpots.push(link);
            }
        }
        Ok(())
    }

    fn supports(&mut self, supports: &[SupportSection]) -> Result<()> {
        let mut held = HashMap::new();
        let slots = self.dim + usize::from(self.model.rotations);
        for (i, s) in supports.iter().enumerate() {
            let f = format!("supports[{i}]");
            let targets = self.nodes_of(format!("{f}.node"), &s.node)?;
            let components: Vec<usize> = match &s.components {
                None => (0..slots).collect(),
                Some(list) => list
                    .iter()
                    .enumerate()
                    .map(|(k, c)| self.component(format!("{f}.components[{k}]"), c))
                    .collect::<Result<_>>()?,
            };
            if let Some(func) = &s.displacement {
                self.time_function(&format!("{f}.displacement"), func)?;
            }
            for (nd, c) in targets
                .iter()
                .flat_map(|&nd| components.iter().map(move |&c| (nd, c)))
            {
                let fixed = s.displacement.is_none();
                if let Some(&(_, was_fixed)) = held.get(&(nd, c)) {
                    if fixed && was_fixed {
                        continue; // node sets that share a corner, both fixed
                    }
                }
                if held.insert((nd, c), (i, fixed)).is_some() {
                    return Err(self.err(
                        format!("{f}.node"),
                        format!("\"{}\"", s.node),
                        &format!("dof {} is supported twice", component_name(c)),
                    ));
                }
                match &s.displacement {
                    None => self.model.fixed.push(NodeDof {
                        node: nd,
                        component: c,
                    }),
                    Some(func) => self.model.prescribed.push(PrescribedDisplacement {
                        dof: NodeDof {
                            node: nd,
                            component: c,
                        },
                        displacement: func.clone(),
                    }),
                }
            }
        }
        Ok(())
    }

    fn loads(&mut self, raw: &SceneFile) -> Result<()> {
        for (i, l) in raw.loads.iter().enumerate() {
            let f = format!("loads[{i}]");
            let nd = self.node(format!("{f}.node"), &l.node)?;
            let component = self.component(format!("{f}.component"), &l.component)?;
            self.time_function(&format!("{f}.force"), &l.force)?;
            self.model.loads.push(NodalLoad {
                dof: NodeDof {
                    node: nd,
                    component,
                },
                function: l.force.clone(),
            });
        }
        Ok(())
    }

    fn contacts(&mut self, raw: &SceneFile) -> Result<()> {
        for (i, c) in raw.contacts.iter().enumerate() {
            let f = format!("contacts[{i}]");
            self.contact_table(format!("{f}.name"), &c.name)?;
            self.contact_made(format!("{f}.name"), &format!("\"{}\"", c.name), &c.name)?;
            let n1 = self.node(format!("{f}.node1"), &c.node1)?;
            let n2 = self.node(format!("{f}.node2"), &c.node2)?;
            if n1 == n2 {
                return Err(self.err(
                    format!("{f}.node2"),
                    format!("\"{}\"", c.node2),
                    "a contact needs two different nodes",
                ));
            }
            let normal = self.unit_vector(&format!("{f}.normal"), &c.normal)?;
            let friction = self.non_negative(format!("{f}.friction"), c.friction)?;
            if self.dim == 1 && friction != 0.0 {
                return Err(self.err(
                    format!("{f}.friction"),
                    friction,
                    "friction needs a tangential direction: must be 0 in an axial (1-D) scene",
                ));
            }
            let (p1, p2) = (self.model.nodes[n1].position, self.model.nodes[n2].position);
            let geometric: f64 = (0..self.dim).map(|k| normal[k] * (p2[k] - p1[k])).sum();
            let gap = match c.gap {
                Some(g) => self.non_negative(format!("{f}.gap"), g)?,
                None if geometric >= -1e-12 * (1.0 + geometric.abs()) => geometric.max(0.0),
                None => {
                    return Err(self.err(
                        format!("{f}.normal"),
                        format!("{:?}", c.normal),
                        &format!(
                            "the nodes overlap by {:.6e} along this normal: the initial gap would be negative",
                            -geometric
                        ),
                    ))
                }
            };
            self.model.contacts.push(Contact {
                name: c.name.clone(),
                node: n2,
                point: ContactPoint::Node,
                counterpart: Counterpart::Node {
                    node: n1,
                    normal,
                    initial_gap: gap,
                },
                law: Law::with_friction(friction),
            });
        }
        Ok(())
    }

    fn rigid_contacts(&mut self, raw: &SceneFile) -> Result<()> {
        if self.dim != 2 && !(raw.rigid_surfaces.is_empty() && raw.rigid_contacts.is_empty()) {
            return Err(self.err(
                "rigid_surfaces",
                format!("{} surfaces", raw.rigid_surfaces.len()),
                "rigid surfaces are plane: set dimension = 2",
            ));
        }
        let mut surfaces = HashMap::new();
        for (i, rs) in raw.rigid_surfaces.iter().enumerate() {
            let f = format!("rigid_surfaces[{i}]");
            if rs.points.len() < 2 {
                return Err(self.err(
                    format!("{f}.points"),
                    format!("{} point(s)", rs.points.len()),
                    "a rigid surface needs at least two points",
                ));
            }
            self.name(&format!("{f}.name"), &rs.name)?;
            if let Some(first) = raw.rigid_surfaces[..i]
                .iter()
                .position(|o| o.name == rs.name)
            {
                return Err(self.err(
                    format!("{f}.name"),
                    format!("\"{}\"", rs.name),
                    &format!("duplicates rigid_surfaces[{first}].name"),
                ));
            }
            for (k, p) in rs.points.iter().enumerate() {
                if p.iter().any(|c| !c.is_finite()) {
                    return Err(self.err(
                        format!("{f}.points[{k}]"),
                        format!("{p:?}"),
                        "must be finite",
                    ));
                }
            }
            for (k, w) in rs.points.windows(2).enumerate() {
                if w[0] == w[1] {
                    return Err(self.err(
                        format!("{f}.points[{}]", k + 1),
                        format!("{:?}", w[1]),
                        "repeats the previous point: segments need a length",
                    ));
                }
            }
            for (key, d) in [
                ("displacement_x", &rs.displacement_x),
                ("displacement_y", &rs.displacement_y),
            ] {
                if let Some(func) = d {
                    self.time_function(&format!("{f}.{key}"), func)?;
                }
            }
            surfaces.insert(rs.name.clone(), i);
            self.model.rigid_surfaces.push(RigidSurface::new(
                rs.name.clone(),
                rs.points.clone(),
                [rs.displacement_x.clone(), rs.displacement_y.clone()],
            ));
        }
        for (i, rc) in raw.rigid_contacts.iter().enumerate() {
            let f = format!("rigid_contacts[{i}]");
            self.contact_table(format!("{f}.name"), &rc.name)?;
            if rc.nodes.is_empty() {
                return Err(self.err(
                    format!("{f}.nodes"),
                    "[]",
                    "lists no node: a contact needs at least one",
                ));
            }
            let surface = *surfaces.get(&rc.surface).ok_or_else(|| {
                self.err(
                    format!("{f}.surface"),
                    format!("\"{}\"", rc.surface),
                    "no rigid surface of that name",
                )
            })?;
            let friction = self.non_negative(format!("{f}.friction"), rc.friction)?;
            let mut nodes = Vec::new();
            for (k, name) in rc.nodes.iter().enumerate() {
                let field = format!("{f}.nodes[{k}]");
                if let Some((node, points)) = self.rigid_points(name) {
                    if rc.normal != ContactNormalSection::Surface {
                        return Err(self.err(
                            format!("{f}.normal"),
                            "\"body\"",
                            &format!("'{name}' is a rigid body: its contacts take the surface normal (normal = \"surface\")"),
                        ));
                    }
                    nodes.extend(
                        (points.into_iter())
                            .map(|(p, point)| (k, node, ContactNormal::Surface, point, Some(p))),
                    );
                    continue;
                }
                match rc.normal {
                    ContactNormalSection::Surface => nodes.extend(
                        self.node_list_entry(field, name)?
                            .into_iter()
                            .map(|n| (k, n, ContactNormal::Surface, ContactPoint::Node, None)),
                    ),
                    ContactNormalSection::Body => {
                        for (n, e) in self.outward_normals(&field, name)? {
                            self.facing(&format!("{f}.normal"), surface, n, e)?;
                            nodes.push((k, n, ContactNormal::Body(e), ContactPoint::Node, None));
                        }
                    }
                }
            }
            for (k, node, normal, point, suffix) in nodes {
                let name = match suffix {
                    Some(p) => format!("{}.{p}", self.model.nodes[node].name),
                    None => self.model.nodes[node].name.clone(),
                };
                let contact_name = format!("{}.{name}", rc.name);
                self.contact_made(
                    format!("{f}.nodes[{k}]"),
                    &format!("\"{}\"", rc.nodes[k]),
                    &contact_name,
                )?;
                let contact = Contact {
                    name: contact_name,
                    node,
                    point,
                    counterpart: Counterpart::Surface { surface, normal },
                    law: self.allowed_law(node, friction),
                };
                let position = self.model.nodes[node].position;
                let rigid = &self.model.rigid_surfaces[surface];
                let gap = match normal {
                    ContactNormal::Surface => point.complete(
                        rigid.frame_at(point.pairing_position(position, 0.0), 0.0),
                        0.0,
                    ),
                    ContactNormal::Body(e) => rigid.body_frame_at(position, [0.0; 2], e, 0.0),
                }
                .gap;
                if gap < -1e-12 * (1.0 + gap.abs()) {
                    return Err(self.err(
                        format!("{f}.nodes[{k}]"),
                        format!("\"{name}\""),
                        &format!("starts {:.6e} inside the surface '{}'", -gap, rc.surface),
                    ));
                }
                self.model.contacts.push(contact);
            }
        }
        Ok(())
    }

    /// The body's outward unit normal at each node of the edge set `name`, for
    /// body-normal contacts ([`ContactNormal::Body`]): the normalised sum of the
    /// outward normals ((b - a)_y, -(b - a)_x) / |b - a| of the node's edges [a, b]
    /// in the set (edge sets run with the body on their left).
    fn outward_normals(&self, field: &str, name: &str) -> Result<Vec<(usize, [f64; 2])>> {
        let edges = match self.edge_sets.get(name) {
            Some(edges) if !edges.is_empty() => edges,
            _ => {
                return Err(self.err(
                    field,
                    format!("\"{name}\""),
                    "is not an edge set: normal = \"body\" takes the body's outward normal from the edges of the listed sets (<block>.top, .bottom, .left, .right or a Gmsh line group)",
                ))
            }
        };
        let mut sums: Vec<(usize, [f64; 2])> = Vec::new();
        for &[a, b] in edges {
            let (pa, pb) = (self.model.nodes[a].position, self.model.nodes[b].position);
            let d = [pb[0] - pa[0], pb[1] - pa[1]];
            let len = d[0].hypot(d[1]);
            for node in [a, b] {
                let i = match sums.iter().position(|(n, _)| *n == node) {
                    Some(i) => i,
                    None => {
                        sums.push((node, [0.0; 2]));
                        sums.len() - 1
                    }
                };
                sums[i].1[0] += d[1] / len;
                sums[i].1[1] -= d[0] / len;
            }
        }
        sums.into_iter()
            .map(|(node, [x, y])| {
                let norm = x.hypot(y);
                if norm < 1e-9 {
                    return Err(self.err(
                        field,
                        format!("\"{name}\""),
                        &format!(
                            "its edges at node '{}' are folded back on each other: no outward normal",
                            self.model.nodes[node].name
                        ),
                    ));
                }
                Ok((node, [x / norm, y / norm]))
            })
            .collect()
    }

    /// Checks that every segment of the rigid surface faces a body-normal contact
    /// node, n_s . n > 0 with n = -e, as its gap g_s / (n_s . n) needs
    /// ([`RigidSurface::body_frame_at`]).
    fn facing(&self, field: &str, surface: usize, node: usize, e: [f64; 2]) -> Result<()> {
        let rigid = &self.model.rigid_surfaces[surface];
        for (k, w) in rigid.points().windows(2).enumerate() {
            let d = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
            // n_s = (-d_y, d_x) / |d|, n = -e
            let cos = (d[1] * e[0] - d[0] * e[1]) / d[0].hypot(d[1]);
            if cos <= 0.0 {
                return Err(self.err(
                    field,
                    "\"body\"",
                    &format!(
                        "segment {k} of the surface '{}' does not face node '{}' (n_s . n = {cos:.6}, body normal {e:?}): the small-slope linearisation needs every face to be a graph over the body's surface",
                        rigid.name, self.model.nodes[node].name
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Whether `dof` is held: fixed or with a prescribed displacement.
    fn held(&self, dof: NodeDof) -> bool {
        self.model.fixed.contains(&dof) || self.model.prescribed.iter().any(|p| p.dof == dof)
    }

    /// The law a contact node of friction coefficient `friction` may carry: a node
    /// held in a direction (a symmetry plane) keeps only the normal row,
    /// frictionless, since B must keep full row rank (docs/method.md section 5).
    fn allowed_law(&self, node: usize, friction: f64) -> Law {
        let held = (0..self.dim).any(|component| self.held(NodeDof { node, component }));
        if held {
            Law::Frictionless
        } else {
            Law::with_friction(friction)
        }
    }

    /// Node-to-segment contacts against deformable surfaces (docs/method.md sections 1
    /// and 5): the surface is a block's edge set, reversed so that body 2 lies on the
    /// left of each segment as for rigid surfaces.
    fn surface_contacts(&mut self, raw: &SceneFile) -> Result<()> {
        for (i, sc) in raw.surface_contacts.iter().enumerate() {
            let f = format!("surface_contacts[{i}]");
            self.contact_table(format!("{f}.name"), &sc.name)?;
            if sc.nodes.is_empty() {
                return Err(self.err(
                    format!("{f}.nodes"),
                    "[]",
                    "lists no node: a contact needs at least one",
                ));
            }
            let bad = |reason: &str| {
                self.err(
                    format!("{f}.surface"),
                    format!("\"{}\"", sc.surface),
                    reason,
                )
            };
            let edges = match self.edge_sets.get(&sc.surface) {
                Some(edges) if !edges.is_empty() => edges,
                _ => {
                    let count = match (self.sets.get(&sc.surface), self.names.get(&sc.surface)) {
                        (Some(set), _) => set.len(),
                        (None, Some(_)) => 1,
                        (None, None) => return Err(bad(
                            "no edge set of that name (a block's side <block>.bottom, .right, .top, .left, or a Gmsh line group)",
                        )),
                    };
                    return Err(bad(&format!(
                        "has {count} node(s) and no segment: a surface needs an edge set of at least two nodes"
                    )));
                }
            };
            let surface = DeformableSurface::new(
                sc.surface.clone(),
                edges.iter().rev().map(|&[a, b]| [b, a]).collect(),
            );
            let master = surface.nodes();
            let friction = self.non_negative(format!("{f}.friction"), sc.friction)?;
            let mut nodes = Vec::new();
            for (k, name) in sc.nodes.iter().enumerate() {
                let field = format!("{f}.nodes[{k}]");
                if let Some((node, points)) = self.rigid_points(name) {
                    nodes.extend(
                        points
                            .into_iter()
                            .map(|(p, point)| (k, node, point, Some(p))),
                    );
                    continue;
                }
                nodes.extend(
                    self.node_list_entry(field, name)?
                        .into_iter()
                        .map(|n| (k, n, ContactPoint::Node, None)),
                );
            }
            let index = self.model.deformable_surfaces.len();
            for (k, node, point, suffix) in nodes {
                let name = match suffix {
                    Some(p) => format!("{}.{p}", self.model.nodes[node].name),
                    None => self.model.nodes[node].name.clone(),
                };
                if master.contains(&node) {
                    return Err(self.err(
                        format!("{f}.nodes[{k}]"),
                        format!("\"{name}\""),
                        &format!("is a node of the surface '{}' itself", sc.surface),
                    ));
                }
                let position = |n: usize| self.model.nodes[n].position;
                let x = point.pairing_position(position(node), 0.0);
                let gap = point.complete(surface.frame_at(x, position), 0.0).gap;
                if gap < -1e-12 * (1.0 + gap.abs()) {
                    return Err(self.err(
                        format!("{f}.nodes[{k}]"),
                        format!("\"{name}\""),
                        &format!("starts {:.6e} inside the surface '{}'", -gap, sc.surface),
                    ));
                }
                let contact_name = format!("{}.{name}", sc.name);
                self.contact_made(
                    format!("{f}.nodes[{k}]"),
                    &format!("\"{}\"", sc.nodes[k]),
                    &contact_name,
                )?;
                self.model.contacts.push(Contact {
                    name: contact_name,
                    node,
                    point,
                    counterpart: Counterpart::Deformable(index),
                    law: self.allowed_law(node, friction),
                });
            }
            self.model.deformable_surfaces.push(surface);
        }
        Ok(())
    }

    fn base_excitation(&mut self, raw: &SceneFile) -> Result<()> {
        let Some(b) = &raw.base_excitation else {
            return Ok(());
        };
        let direction = self.unit_vector("base_excitation.direction", &b.direction)?;
        self.time_function("base_excitation.acceleration", &b.acceleration)?;
        let scale = match b.g {
            Some(g) => self.positive("base_excitation.g", g)?,
            None => 1.0,
        };
        self.model.base_excitation = Some(BaseExcitation {
            direction,
            acceleration: b.acceleration.scaled(scale),
        });
        Ok(())
    }
}

/// Steps times history columns within [`Limits::history_values`] when the history
/// or its plots are written (the plots keep every step).
fn history_size(file: &str, limit: f64, scene: &Scene) -> Result<()> {
    if !(scene.write_history || scene.write_plot) {
        return Ok(());
    }
    let columns = crate::run::history_header(scene).len();
    let values = scene.steps() as f64 * columns as f64;
    let reason = crate::io::limits::over(
        &format!(
            "history values ({} steps x {columns} columns)",
            scene.steps()
        ),
        values,
        limit,
    );
    match reason {
        Some(reason) => Err(Error::Scene {
            file: file.into(),
            field: "time.dt".into(),
            value: num(scene.dt),
            reason: format!("{reason} (or set output.history = false and output.plot = false)"),
        }),
        None => Ok(()),
    }
}

/// A number as shown in a message: as written when short, else in exponent form
/// (`1e-310`, not three hundred zeros).
fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// The scene value of a chatter remedy other than "none", for the methods that take
/// none; `None` for [`ChatterRemedy::None`].
fn remedy_name(remedy: ChatterRemedy) -> Option<&'static str> {
    match remedy {
        ChatterRemedy::None => None,
        ChatterRemedy::MassRedistribution => Some("mass_redistribution"),
        ChatterRemedy::ContactStabilized => Some("contact_stabilized"),
    }
}
