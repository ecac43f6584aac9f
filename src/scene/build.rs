//! Checks a parsed scene file and builds the model: every value is validated and an
//! error names the file, the field path and the value.

use super::{
    BlockSection, Body, ChatterRemedy, ContactLaw, ContactMethodSection, ContactNormalSection,
    LinkSection, MaterialSection, PlaneKindSection, Scene, SceneFile, SupportSection, TimeMethod,
    Vector,
};
use crate::contact::{Contact, ContactNormal, Counterpart, DeformableSurface, RigidSurface};
use crate::continuum::{PlaneKind, PlaneMaterial};
use crate::error::{Error, Result};
use crate::frame::FrameSection;
use crate::integrator::Newmark;
use crate::lcp::{LcpMethod, Lemke};
use crate::mesh::{read_gmsh, rectangle, Grading, Mesh, XSide, YSide};
use crate::model::{
    component_name, Bar, BaseExcitation, FrameElement, Link, ModelBuilder, NodalLoad, PlaneElement,
};
use crate::timefn::TimeFunction;
use std::collections::HashMap;

/// At most this many steps: a larger count is almost surely a typo in dt or t_end.
const MAX_STEPS: f64 = 1e8;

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
        }
    }

    fn err(&self, field: impl Into<String>, value: impl ToString, reason: &str) -> Error {
        Error::Scene {
            file: self.file.into(),
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    fn positive(&self, field: impl Into<String>, v: f64) -> Result<f64> {
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, v, "must be positive and finite"))
        }
    }

    fn non_negative(&self, field: impl Into<String>, v: f64) -> Result<f64> {
        if v >= 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, v, "must be zero or positive, and finite"))
        }
    }

    fn finite(&self, field: impl Into<String>, v: f64) -> Result<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, v, "must be finite"))
        }
    }

    fn time_function(&self, field: &str, f: &TimeFunction) -> Result<()> {
        f.validate()
            .map_err(|(sub, why)| self.err(format!("{field}.{sub}"), why, "invalid time function"))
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

    fn new_name(&self, field: String, name: &str) -> Result<()> {
        if name.is_empty() || name.contains('.') || self.names.contains_key(name) {
            return Err(self.err(
                field,
                format!("\"{name}\""),
                "names must be unique, non-empty and contain no '.'",
            ));
        }
        Ok(())
    }

    pub(super) fn build(mut self, raw: SceneFile, default_name: &str) -> Result<Scene> {
        let (newmark, dt, t_end) = self.time(&raw)?;
        self.dim = match raw.dimension {
            d @ (1 | 2) => d,
            d => return Err(self.err("dimension", d, "must be 1 (axial) or 2 (plane)")),
        };
        self.model.dim = self.dim;
        self.model.rotations = !raw.frames.is_empty();
        if raw.bars.is_empty()
            && raw.frames.is_empty()
            && raw.nodes.is_empty()
            && raw.blocks.is_empty()
        {
            return Err(self.err(
                "blocks",
                "[]",
                "the scene has no bars, frames, blocks or nodes",
            ));
        }
        self.model.mass_redistribution =
            raw.contact_method.remedy == ChatterRemedy::MassRedistribution;
        let materials = self.materials(&raw.materials)?;
        self.bars(&raw, &materials)?;
        self.frames(&raw, &materials)?;
        self.blocks(&raw, &materials)?;
        self.nodes(&raw)?;
        self.point_masses(&raw)?;
        self.links(&raw.springs, "springs", "stiffness")?;
        self.links(&raw.dashpots, "dashpots", "damping")?;
        self.supports(&raw.supports)?;
        self.loads(&raw)?;
        self.contacts(&raw)?;
        self.rigid_contacts(&raw)?;
        self.surface_contacts(&raw)?;
        self.base_excitation(&raw)?;
        let d = &raw.damping;
        self.model.rayleigh = (
            self.non_negative("damping.rayleigh_alpha", d.rayleigh_alpha)?,
            self.non_negative("damping.rayleigh_beta", d.rayleigh_beta)?,
        );
        let mut probes = Vec::new();
        for (i, p) in raw.output.probes.iter().enumerate() {
            probes.push((p.clone(), self.node(format!("output.probes[{i}]"), p)?));
        }
        if raw.output.every == 0 {
            return Err(self.err("output.every", 0, "must be at least 1"));
        }
        if raw.output.vtk_every == Some(0) {
            return Err(self.err("output.vtk_every", 0, "must be at least 1"));
        }
        let penalty = self.penalty(&raw.contact_method)?;
        if raw.time.method == TimeMethod::CentralDifference {
            let any_contacts = !raw.contacts.is_empty()
                || !raw.rigid_contacts.is_empty()
                || !raw.surface_contacts.is_empty();
            if penalty.is_none() && any_contacts {
                return Err(self.err(
                    "time.method",
                    "central_difference",
                    "explicit central differences need penalty contact: set [contact_method] law = \"penalty\" and penalty",
                ));
            }
            let remedy = match raw.contact_method.remedy {
                ChatterRemedy::None => None,
                ChatterRemedy::MassRedistribution => Some("mass_redistribution"),
                ChatterRemedy::ContactStabilized => Some("contact_stabilized"),
            };
            if let Some(remedy) = remedy {
                return Err(self.err(
                    "contact_method.remedy",
                    remedy,
                    "central differences take no chatter remedy (they need mass at every node): use remedy = \"none\"",
                ));
            }
        }
        if raw.time.method == TimeMethod::MoreauJean {
            if !(0.5..=1.0).contains(&raw.time.theta) {
                return Err(self.err("time.theta", raw.time.theta, "must be in [0.5, 1]"));
            }
            if !(0.0..=1.0).contains(&raw.time.restitution) {
                return Err(self.err(
                    "time.restitution",
                    raw.time.restitution,
                    "must be in [0, 1]",
                ));
            }
            if penalty.is_some() {
                return Err(self.err(
                    "contact_method.law",
                    "penalty",
                    "Moreau-Jean enforces the contact at velocity level without penalty: use law = \"pqp\"",
                ));
            }
            if raw.contact_method.remedy == ChatterRemedy::ContactStabilized {
                return Err(self.err(
                    "contact_method.remedy",
                    "contact_stabilized",
                    "Moreau-Jean is its own scheme: use remedy = \"none\"",
                ));
            }
        }
        let mut lemke = Lemke::default();
        if raw.lcp.max_pivots > 0 {
            lemke.max_pivots = raw.lcp.max_pivots;
        }
        let lcp_solver = match &raw.lcp.solver {
            None => LcpMethod::default(),
            Some(name) => name
                .parse::<LcpMethod>()
                .map_err(|reason| self.err("lcp.solver", format!("\"{name}\""), &reason))?,
        }
        .with_lemke(lemke.clone());
        let file = self.file;
        let model = self.model.build().map_err(|e| match e {
            Error::Model(m) => Error::Model(format!("{file}: {m}")),
            other => other,
        })?;
        Ok(Scene {
            name: raw.name.unwrap_or_else(|| default_name.into()),
            description: raw.description,
            model,
            newmark,
            dt,
            t_end,
            remedy: raw.contact_method.remedy,
            method: raw.time.method,
            theta: raw.time.theta,
            restitution: raw.time.restitution,
            penalty,
            lemke,
            lcp_solver,
            lcp_export: None,
            probes,
            write_history: raw.output.history,
            output_every: raw.output.every,
            write_plot: raw.output.plot,
            vtk_every: raw.output.vtk_every,
            bodies: self.bodies,
        })
    }

    /// The penalty stiffness of `law = "penalty"` (docs/penalty.md), `None` for PQP.
    fn penalty(&self, m: &ContactMethodSection) -> Result<Option<f64>> {
        match (m.law, m.penalty) {
            (ContactLaw::Pqp, None) => Ok(None),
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
            (ContactLaw::Penalty, Some(eps)) => {
                Ok(Some(self.positive("contact_method.penalty", eps)?))
            }
        }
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
        if t_end / dt > MAX_STEPS {
            return Err(self.err(
                "time.dt",
                dt,
                &format!(
                    "t_end / dt = {:.3e} steps: more than {MAX_STEPS:e}",
                    t_end / dt
                ),
            ));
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
            self.positive(format!("{f}.youngs_modulus"), m.youngs_modulus)?;
            self.positive(format!("{f}.density"), m.density)?;
            if out.insert(m.name.clone(), m).is_some() {
                return Err(self.err(format!("{f}.name"), &m.name, "duplicate material name"));
            }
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
            let section = FrameSection {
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
            let first = self.body_nodes(&fr.name, fr.start, fr.end, fr.elements);
            for k in 0..fr.elements {
                self.model.frames.push(FrameElement {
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
                    format!("materials[\"{}\"].{field}", b.material)
                };
                self.err(field, why, "invalid plane material")
            })?;
            let mesh = self.block_mesh(&f, b)?;
            self.new_name(format!("{f}.name"), &b.name)?;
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
            return read_gmsh(&dir.join(file))
                .map_err(|e| self.err(format!("{f}.mesh"), format!("\"{file}\""), &e.to_string()));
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
        rectangle(
            b.origin.ok_or_else(|| missing("origin"))?,
            b.size.ok_or_else(|| missing("size"))?,
            b.nx.ok_or_else(|| missing("nx"))?,
            b.ny.ok_or_else(|| missing("ny"))?,
            grading,
        )
        .map_err(|e| self.err(f, b.name.clone(), &e.to_string()))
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
                    None => self.model.fixed.push((nd, c)),
                    Some(func) => self.model.prescribed.push(NodalLoad {
                        node: nd,
                        component: c,
                        function: func.clone(),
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
                node: nd,
                component,
                function: l.force.clone(),
            });
        }
        Ok(())
    }

    fn contacts(&mut self, raw: &SceneFile) -> Result<()> {
        let mut contact_names = HashMap::new();
        for (i, c) in raw.contacts.iter().enumerate() {
            let f = format!("contacts[{i}]");
            if contact_names.insert(c.name.clone(), i).is_some() {
                return Err(self.err(format!("{f}.name"), &c.name, "duplicate contact name"));
            }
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
            if self.dim == 1 && c.friction != 0.0 {
                return Err(self.err(
                    format!("{f}.friction"),
                    c.friction,
                    "friction needs a tangential direction: must be 0 in an axial (1-D) scene",
                ));
            }
            let friction = self.non_negative(format!("{f}.friction"), c.friction)?;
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
                counterpart: Counterpart::Node {
                    node: n1,
                    normal,
                    initial_gap: gap,
                },
                friction,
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
            for (k, w) in rs.points.windows(2).enumerate() {
                for c in w[0].iter().chain(&w[1]) {
                    self.finite(format!("{f}.points[{k}]"), *c)?;
                }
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
            if surfaces.insert(rs.name.clone(), i).is_some() {
                return Err(self.err(format!("{f}.name"), &rs.name, "duplicate surface name"));
            }
            self.model.rigid_surfaces.push(RigidSurface {
                name: rs.name.clone(),
                points: rs.points.clone(),
                displacement: [rs.displacement_x.clone(), rs.displacement_y.clone()],
            });
        }
        for (i, rc) in raw.rigid_contacts.iter().enumerate() {
            let f = format!("rigid_contacts[{i}]");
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
                match rc.normal {
                    ContactNormalSection::Surface => nodes.extend(
                        self.nodes_of(field, name)?
                            .into_iter()
                            .map(|n| (k, n, ContactNormal::Surface)),
                    ),
                    ContactNormalSection::Body => {
                        for (n, e) in self.outward_normals(&field, name)? {
                            self.facing(&format!("{f}.normal"), surface, n, e)?;
                            nodes.push((k, n, ContactNormal::Body(e)));
                        }
                    }
                }
            }
            for (k, node, normal) in nodes {
                let name = self.model.nodes[node].name.clone();
                let friction = self.allowed_friction(node, friction);
                let contact = Contact {
                    name: format!("{}.{name}", rc.name),
                    node,
                    counterpart: Counterpart::Surface { surface, normal },
                    friction,
                };
                let position = self.model.nodes[node].position;
                let rigid = &self.model.rigid_surfaces[surface];
                let gap = match normal {
                    ContactNormal::Surface => rigid.frame_at(position, 0.0),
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
        for (k, w) in rigid.points.windows(2).enumerate() {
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

    /// The friction coefficient a contact node may carry: a node held in a direction
    /// (a symmetry plane) keeps only the normal row, frictionless, since B must keep
    /// full row rank (docs/method.md section 5).
    fn allowed_friction(&self, node: usize, friction: f64) -> f64 {
        let held = (0..self.dim).any(|c| {
            self.model.fixed.contains(&(node, c))
                || self
                    .model
                    .prescribed
                    .iter()
                    .any(|p| p.node == node && p.component == c)
        });
        if held {
            0.0
        } else {
            friction
        }
    }

    /// Node-to-segment contacts against deformable surfaces (docs/method.md sections 1
    /// and 5): the surface is a block's edge set, reversed so that body 2 lies on the
    /// left of each segment as for rigid surfaces.
    fn surface_contacts(&mut self, raw: &SceneFile) -> Result<()> {
        for (i, sc) in raw.surface_contacts.iter().enumerate() {
            let f = format!("surface_contacts[{i}]");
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
                nodes.extend(self.nodes_of(field, name)?.into_iter().map(|n| (k, n)));
            }
            let index = self.model.deformable_surfaces.len();
            for (k, node) in nodes {
                let name = self.model.nodes[node].name.clone();
                if master.contains(&node) {
                    return Err(self.err(
                        format!("{f}.nodes[{k}]"),
                        format!("\"{name}\""),
                        &format!("is a node of the surface '{}' itself", sc.surface),
                    ));
                }
                let position = |n: usize| self.model.nodes[n].position;
                let gap = surface.frame_at(position(node), position).gap;
                if gap < -1e-12 * (1.0 + gap.abs()) {
                    return Err(self.err(
                        format!("{f}.nodes[{k}]"),
                        format!("\"{name}\""),
                        &format!("starts {:.6e} inside the surface '{}'", -gap, sc.surface),
                    ));
                }
                self.model.contacts.push(Contact {
                    name: format!("{}.{name}", sc.name),
                    node,
                    counterpart: Counterpart::Deformable(index),
                    friction: self.allowed_friction(node, friction),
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
