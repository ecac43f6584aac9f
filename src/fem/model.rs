//! The discrete model: nodes and their dofs, elements, loads, supports and contacts,
//! assembled into sparse M, C, K (docs/method.md section 3).

use crate::contact::set::ContactSet;
use crate::contact::{Contact, DeformableSurface, RigidSurface, Surfaces};
use crate::error::{Error, Result};
use crate::fem::assembly::{ModelMatrix, SparseMatrix, TripletAssembler};
use crate::fem::beam::{beam_mass, beam_stiffness, BeamSection};
use crate::fem::continuum::{
    quad4_mass, quad4_stiffness, tri3_mass, tri3_stiffness, ElementError, PlaneMaterial,
};
pub use crate::fem::dofs::{component_name, DofMap, Node, NodeDof};
use crate::fem::element::{axial_link, bar_mass, LocalMatrix, MassKind};
use crate::fem::rigid::RigidBody;
use crate::fem::time_function::TimeFunction;
use std::collections::HashSet;

/// A two-node bar: axial stiffness EA/L along the element, mass rho A L.
#[derive(Debug, Clone)]
pub struct Bar {
    pub nodes: [usize; 2],
    pub area: f64,
    pub youngs_modulus: f64,
    pub density: f64,
    pub mass: MassKind,
}

/// A plane beam (Euler-Bernoulli frame) element between two nodes.
#[derive(Debug, Clone)]
pub struct BeamElement {
    pub nodes: [usize; 2],
    pub section: BeamSection,
    pub mass: MassKind,
    /// Element damping c^e = stiffness_damping k^e.
    pub stiffness_damping: f64,
}

/// A plane continuum element (3-node triangle or 4-node quadrilateral, nodes
/// counter-clockwise).
#[derive(Debug, Clone)]
pub(crate) struct PlaneElement {
    pub nodes: Vec<usize>,
    pub material: PlaneMaterial,
    pub mass: MassKind,
}

impl PlaneElement {
    /// Node coordinates.
    pub fn coordinates(&self, nodes: &[Node]) -> Vec<[f64; 2]> {
        self.nodes.iter().map(|&n| nodes[n].position).collect()
    }

    /// Element stiffness (docs/method.md section 3's K^e): Q4 with 2x2 Gauss or T3.
    pub fn stiffness(&self, nodes: &[Node]) -> Result<LocalMatrix, ElementError> {
        let xy = self.coordinates(nodes);
        match xy.as_slice() {
            [a, b, c] => tri3_stiffness(&self.material, &[*a, *b, *c]),
            [a, b, c, d] => quad4_stiffness(&self.material, &[*a, *b, *c, *d]),
            _ => unreachable!("plane elements have 3 or 4 nodes"),
        }
    }

    /// Element mass; with `massless` nodes (mass redistribution) the lumped mass of
    /// those nodes is shared equally by the element's other nodes.
    pub fn mass(
        &self,
        nodes: &[Node],
        massless: &HashSet<usize>,
    ) -> Result<LocalMatrix, ElementError> {
        let xy = self.coordinates(nodes);
        let redistribute = self.nodes.iter().any(|n| massless.contains(n));
        let kind = if redistribute {
            MassKind::Lumped
        } else {
            self.mass
        };
        let mut m = match xy.as_slice() {
            [a, b, c] => tri3_mass(&self.material, &[*a, *b, *c], kind)?,
            [a, b, c, d] => quad4_mass(&self.material, &[*a, *b, *c, *d], kind)?,
            _ => unreachable!("plane elements have 3 or 4 nodes"),
        };
        if redistribute {
            let n = self.nodes.len();
            let keep: Vec<bool> = self.nodes.iter().map(|nd| !massless.contains(nd)).collect();
            let kept = keep.iter().filter(|&&k| k).count();
            let removed: f64 = (0..n)
                .filter(|&a| !keep[a])
                .map(|a| m.get(2 * a, 2 * a))
                .sum();
            for (a, &kept_node) in keep.iter().enumerate() {
                let value = if kept_node {
                    m.get(2 * a, 2 * a) + removed / kept as f64
                } else {
                    0.0
                };
                for c in 0..2 {
                    m.values[(2 * a + c) * 2 * n + 2 * a + c] = value;
                }
            }
        }
        Ok(m)
    }
}

/// Support acceleration a_g(t) along a unit direction, applied in relative
/// coordinates as the load P = -M r a_g(t) (r: the direction on every node's
/// translational dofs).
#[derive(Debug, Clone)]
pub struct BaseExcitation {
    pub direction: Vec<f64>,
    pub acceleration: TimeFunction,
}

/// A linear spring or dashpot between two nodes, or from a node to the ground
/// (`node2 = None`), acting along `direction` (unit).
#[derive(Debug, Clone)]
pub struct Link {
    pub node1: usize,
    pub node2: Option<usize>,
    pub value: f64,
    pub direction: Vec<f64>,
}

/// A force `function(t)` on one dof.
#[derive(Debug, Clone)]
pub struct NodalLoad {
    pub dof: NodeDof,
    pub function: TimeFunction,
}

/// A displacement `displacement(t)` imposed on one dof.
#[derive(Debug, Clone)]
pub struct PrescribedDisplacement {
    pub dof: NodeDof,
    pub displacement: TimeFunction,
}

/// Everything the builder needs; fill the public fields, then call [`Self::build`].
#[derive(Debug, Clone, Default)]
pub struct ModelBuilder {
    /// Translational dofs per node: 1 (axial problems) or 2 (plane).
    pub dim: usize,
    /// Whether nodes carry a rotation dof (beam models); nodes on no beam have it fixed.
    pub rotations: bool,
    pub nodes: Vec<Node>,
    pub bars: Vec<Bar>,
    pub beams: Vec<BeamElement>,
    pub(crate) plane_elements: Vec<PlaneElement>,
    pub springs: Vec<Link>,
    pub dashpots: Vec<Link>,
    /// `(node, mass)`, the same mass in every direction.
    pub point_masses: Vec<(usize, f64)>,
    /// Dofs held at zero.
    pub fixed: Vec<NodeDof>,
    /// Dofs with a prescribed displacement.
    pub prescribed: Vec<PrescribedDisplacement>,
    pub loads: Vec<NodalLoad>,
    /// Initial velocity per node and direction (`dim` entries per node).
    pub(crate) initial_velocity: Vec<f64>,
    pub contacts: Vec<Contact>,
    pub rigid_surfaces: Vec<RigidSurface>,
    /// Body 1's surfaces of node-to-segment contacts.
    pub(crate) deformable_surfaces: Vec<DeformableSurface>,
    /// Rayleigh damping C = alpha M + beta K.
    pub(crate) rayleigh: (f64, f64),
    /// Remove the mass of contact nodes (docs/method.md section 5.6).
    pub mass_redistribution: bool,
    pub base_excitation: Option<BaseExcitation>,
    /// Rigid bodies (docs/method.md section 5.13): each on its own node, which needs
    /// `rotations`.
    pub rigid_bodies: Vec<RigidBody>,
    /// Gravity (g_x, g_y): the load M r_g on every mass (docs/method.md section 5.13).
    pub gravity: Option<[f64; 2]>,
}

/// The assembled model over the numbered dofs.
#[derive(Debug, Clone)]
pub struct Model {
    pub dim: usize,
    pub nodes: Vec<Node>,
    pub dofs: DofMap,
    /// M, C and K with the form of their products ([`ModelMatrix`]).
    pub mass: ModelMatrix,
    pub damping: ModelMatrix,
    pub stiffness: ModelMatrix,
    /// Loads on numbered dofs: `(dof, function)`.
    pub loads: Vec<(usize, TimeFunction)>,
    /// Prescribed dofs (each `>= n_free`) and their displacement.
    pub prescribed: Vec<(usize, TimeFunction)>,
    /// The contacts and the surfaces they touch.
    pub contacts: ContactSet,
    /// Plane elements, kept for stresses and VTK output.
    pub(crate) plane_elements: Vec<PlaneElement>,
    /// Node pairs of the bars and frames, kept for VTK output.
    pub lines: Vec<[usize; 2]>,
    /// Initial velocity on the numbered dofs.
    pub v0: Vec<f64>,
    /// Base excitation: its acceleration and M r, the load per unit a_g.
    pub base_excitation: Option<(BaseExcitation, Vec<f64>)>,
    /// The rigid bodies, kept for outputs.
    pub rigid_bodies: Vec<RigidBody>,
    /// The gravity load M r_g (r_g: g on every node's translational dofs), constant.
    pub(crate) gravity_load: Option<Vec<f64>>,
}

impl ModelBuilder {
    /// An empty builder for `dim` translational dofs per node (1 or 2).
    pub fn new(dim: usize) -> Self {
        Self {
            dim,
            ..Self::default()
        }
    }

    /// Adds a node and returns its index.
    pub fn add_node(&mut self, name: impl Into<String>, position: [f64; 2]) -> usize {
        self.nodes.push(Node {
            name: name.into(),
            position,
        });
        self.initial_velocity
            .extend(std::iter::repeat_n(0.0, self.dim));
        self.nodes.len() - 1
    }

    /// Numbers the dofs and assembles M, C, K.
    pub fn build(self) -> Result<Model> {
        let dim = self.dim;
        if !(1..=2).contains(&dim) {
            return Err(Error::Model(format!(
                "dim = {dim}: a model has 1 (axial) or 2 (plane) translational dofs per node"
            )));
        }
        let dofs = self.number_dofs()?;
        let n = dofs.n_dofs;
        let massless = self.massless_nodes()?;

        let mut m = TripletAssembler::default();
        let mut c = TripletAssembler::default();
        let mut k = TripletAssembler::default();
        for bar in &self.bars {
            let [a, b] = bar.nodes;
            let (pa, pb) = (self.nodes[a].position, self.nodes[b].position);
            let d: Vec<f64> = (0..dim).map(|i| pb[i] - pa[i]).collect();
            let length = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            let e: Vec<f64> = d.iter().map(|x| x / length).collect();
            let gdofs: Vec<Option<usize>> = [a, b]
                .iter()
                .flat_map(|&nd| dofs.node_dofs(nd).to_vec())
                .collect();
            let massless_node = [a, b].iter().position(|nd| massless.contains(nd));
            k.add_local(
                &gdofs,
                &axial_link(bar.youngs_modulus * bar.area / length, &e),
            );
            m.add_local(
                &gdofs,
                &bar_mass(
                    bar.density * bar.area * length,
                    dim,
                    bar.mass,
                    massless_node,
                ),
            );
        }
        for f in &self.beams {
            let [a, b] = f.nodes;
            let gdofs: Vec<Option<usize>> = [a, b]
                .iter()
                .flat_map(|&nd| dofs.all_node_dofs(nd).to_vec())
                .collect();
            let (pa, pb) = (self.nodes[a].position, self.nodes[b].position);
            let ke = beam_stiffness(&f.section, pa, pb);
            k.add_local(&gdofs, &ke);
            if f.stiffness_damping > 0.0 {
                c.add_local(&gdofs, &ke.scaled(f.stiffness_damping));
            }
            m.add_local(&gdofs, &beam_mass(&f.section, pa, pb, f.mass));
        }
        for (i, e) in self.plane_elements.iter().enumerate() {
            let gdofs: Vec<Option<usize>> = e
                .nodes
                .iter()
                .flat_map(|&nd| dofs.node_dofs(nd).to_vec())
                .collect();
            let bad = |err: ElementError| {
                Error::Model(format!(
                    "plane element {i} (nodes {:?}): {err}",
                    e.nodes
                        .iter()
                        .map(|&n| &self.nodes[n].name)
                        .collect::<Vec<_>>()
                ))
            };
            k.add_local(&gdofs, &e.stiffness(&self.nodes).map_err(bad)?);
            m.add_local(&gdofs, &e.mass(&self.nodes, &massless).map_err(bad)?);
        }
        for (links, target) in [(&self.springs, &mut k), (&self.dashpots, &mut c)] {
            for link in links {
                let mut gdofs = dofs.node_dofs(link.node1).to_vec();
                match link.node2 {
                    Some(nd) => gdofs.extend_from_slice(dofs.node_dofs(nd)),
                    None => gdofs.extend(std::iter::repeat_n(None, dim)),
                }
                target.add_local(&gdofs, &axial_link(link.value, &link.direction));
            }
        }
        for &(node, mass) in &self.point_masses {
            for &d in dofs.node_dofs(node).iter().flatten() {
                m.add(d, d, mass);
            }
        }
        for body in &self.rigid_bodies {
            for (d, mass) in dofs.all_node_dofs(body.node).iter().zip(body.mass_block()) {
                if let Some(d) = d {
                    m.add(*d, *d, mass);
                }
            }
        }
        let (alpha, beta) = self.rayleigh;
        for t in m.entries() {
            c.add(t.row, t.col, alpha * t.val);
        }
        for t in k.entries() {
            c.add(t.row, t.col, beta * t.val);
        }

        let dof_of = |d: NodeDof| dofs.dof(d.node, d.component);
        let loads = self
            .loads
            .iter()
            .filter_map(|l| dof_of(l.dof).map(|d| (d, l.function.clone())))
            .collect();
        let prescribed = self
            .prescribed
            .iter()
            .map(|p| {
                (
                    dof_of(p.dof).expect("prescribed dofs are numbered"),
                    p.displacement.clone(),
                )
            })
            .collect();
        let mut v0 = vec![0.0; n];
        for (node, _) in self.nodes.iter().enumerate() {
            for (comp, d) in dofs.node_dofs(node).iter().enumerate() {
                if let Some(d) = d {
                    v0[*d] = self.initial_velocity[node * dim + comp];
                }
            }
        }
        for body in &self.rigid_bodies {
            if let Some(d) = dofs.dof(body.node, dim) {
                v0[d] = body.angular_velocity;
            }
        }
        let mass = ModelMatrix::new(m.build(n));
        let gravity_load = self.gravity.map(|g| {
            let mut r = vec![0.0; n];
            for node in 0..self.nodes.len() {
                for (comp, d) in dofs.node_dofs(node).iter().enumerate() {
                    if let Some(d) = d {
                        r[*d] = g[comp];
                    }
                }
            }
            let mut mg = vec![0.0; n];
            crate::fem::assembly::mul_add(&mass, &r, 1.0, &mut mg);
            mg
        });
        let base_excitation = self.base_excitation.map(|b| {
            let mut r = vec![0.0; n];
            for node in 0..self.nodes.len() {
                for (comp, d) in dofs.node_dofs(node).iter().enumerate() {
                    if let Some(d) = d {
                        r[*d] = b.direction[comp];
                    }
                }
            }
            let mut mr = vec![0.0; n];
            crate::fem::assembly::mul_add(&mass, &r, 1.0, &mut mr);
            (b, mr)
        });
        let model = Model {
            dim,
            mass,
            damping: ModelMatrix::new(c.build(n)),
            stiffness: ModelMatrix::new(k.build(n)),
            nodes: self.nodes,
            dofs,
            loads,
            prescribed,
            contacts: ContactSet::new(
                self.contacts,
                Surfaces {
                    rigid: self.rigid_surfaces,
                    deformable: self.deformable_surfaces,
                },
            ),
            plane_elements: self.plane_elements,
            lines: self
                .bars
                .iter()
                .map(|b| b.nodes)
                .chain(self.beams.iter().map(|f| f.nodes))
                .collect(),
            v0,
            base_excitation,
            rigid_bodies: self.rigid_bodies,
            gravity_load,
        };
        model.check_free_dofs()?;
        Ok(model)
    }

    /// Free dofs first, in node order, then prescribed ones; fixed dofs unnumbered.
    fn number_dofs(&self) -> Result<DofMap> {
        let dim = self.dim;
        let per_node = dim + usize::from(self.rotations);
        let total = self.nodes.len() * per_node;
        let mut fixed: HashSet<usize> = self
            .fixed
            .iter()
            .map(|d| d.node * per_node + d.component)
            .collect();
        if self.rotations {
            let on_frame: HashSet<usize> = (self.beams.iter().flat_map(|f| f.nodes))
                .chain(self.rigid_bodies.iter().map(|b| b.node))
                .collect();
            fixed.extend(
                (0..self.nodes.len())
                    .filter(|nd| !on_frame.contains(nd))
                    .map(|nd| nd * per_node + dim),
            );
        }
        let mut prescribed = HashSet::new();
        for NodeDof { node, component } in self.prescribed.iter().map(|p| p.dof) {
            let slot = node * per_node + component;
            if fixed.contains(&slot) || !prescribed.insert(slot) {
                return Err(Error::Model(format!(
                    "node '{}' dof {} is constrained twice",
                    self.nodes[node].name,
                    component_name(component)
                )));
            }
        }
        let mut numbers = vec![None; total];
        let mut next = 0;
        for (slot, number) in numbers.iter_mut().enumerate() {
            if !fixed.contains(&slot) && !prescribed.contains(&slot) {
                *number = Some(next);
                next += 1;
            }
        }
        let n_free = next;
        for d in self.prescribed.iter().map(|p| p.dof) {
            numbers[d.node * per_node + d.component] = Some(next);
            next += 1;
        }
        Ok(DofMap::new(dim, per_node, numbers, n_free, next))
    }

    /// Nodes whose mass is redistributed away (the contact nodes), if enabled.
    fn massless_nodes(&self) -> Result<HashSet<usize>> {
        if !self.mass_redistribution {
            return Ok(HashSet::new());
        }
        let set: HashSet<usize> = self
            .contacts
            .iter()
            .flat_map(|c| c.nodes(&self.deformable_surfaces))
            .collect();
        if let Some(bar) = self
            .bars
            .iter()
            .find(|b| set.contains(&b.nodes[0]) && set.contains(&b.nodes[1]))
        {
            return Err(Error::Model(format!(
                "mass redistribution: the element between '{}' and '{}' has contact nodes at both ends; refine the mesh",
                self.nodes[bar.nodes[0]].name, self.nodes[bar.nodes[1]].name
            )));
        }
        if let Some(e) = self
            .plane_elements
            .iter()
            .find(|e| e.nodes.iter().all(|n| set.contains(n)))
        {
            return Err(Error::Model(format!(
                "mass redistribution: every node of the element {:?} is a contact node; refine the mesh",
                e.nodes.iter().map(|&n| &self.nodes[n].name).collect::<Vec<_>>()
            )));
        }
        Ok(set)
    }
}

impl Model {
    /// C has no nonzero entry (the damping products can be skipped).
    pub(crate) fn is_undamped(&self) -> bool {
        self.damping.val().iter().all(|&c| c == 0.0)
    }

    /// No nodal load, base excitation or gravity: P(t) = 0 at every t, so a step
    /// need not form it (and its external work is zero).
    pub(crate) fn is_unloaded(&self) -> bool {
        self.loads.is_empty() && self.base_excitation.is_none() && self.gravity_load.is_none()
    }

    /// External load P(t) on the numbered dofs: nodal loads plus the base
    /// excitation's effective load -M r a_g(t) and gravity M r_g.
    pub(crate) fn load_vector(&self, t: f64) -> Vec<f64> {
        let mut p = Vec::with_capacity(self.n_dofs());
        self.load_vector_into(t, &mut p);
        p
    }

    /// [`Self::load_vector`] written into `p` (its previous entries dropped).
    pub(crate) fn load_vector_into(&self, t: f64, p: &mut Vec<f64>) {
        p.clear();
        p.resize(self.n_dofs(), 0.0);
        for (d, f) in &self.loads {
            p[*d] += f.value(t);
        }
        if let Some((base, mr)) = &self.base_excitation {
            let ag = base.acceleration.value(t);
            for (pi, m) in p.iter_mut().zip(mr) {
                *pi -= m * ag;
            }
        }
        if let Some(mg) = &self.gravity_load {
            for (pi, w) in p.iter_mut().zip(mg) {
                *pi += w;
            }
        }
    }

    pub fn n_free(&self) -> usize {
        self.dofs.n_free
    }

    /// The bars' and frames' node pairs.
    pub(crate) fn line_elements(&self) -> &[[usize; 2]] {
        &self.lines
    }

    pub fn n_dofs(&self) -> usize {
        self.dofs.n_dofs
    }

    /// A free dof with no mass and no stiffness makes K0bar singular.
    fn check_free_dofs(&self) -> Result<()> {
        let diag = |a: &SparseMatrix, i: usize| -> f64 {
            let s = a.symbolic();
            (s.col_ptr()[i]..s.col_ptr()[i + 1])
                .find(|&k| s.row_idx()[k] == i)
                .map_or(0.0, |k| a.val()[k])
        };
        for i in 0..self.n_free() {
            if diag(&self.mass, i) <= 0.0 && diag(&self.stiffness, i) <= 0.0 {
                let (node, comp) = self.dof_owner(i);
                return Err(Error::Model(format!(
                    "node '{}' dof {} has neither mass nor stiffness (add a mass, a spring or a support)",
                    self.nodes[node].name,
                    component_name(comp)
                )));
            }
        }
        Ok(())
    }

    /// The node and dof slot of a numbered dof.
    pub(crate) fn dof_owner(&self, dof: usize) -> (usize, usize) {
        self.dof_owners()[dof]
    }

    /// `(node, slot)` of every numbered dof, indexed by dof number.
    pub(crate) fn dof_owners(&self) -> Vec<(usize, usize)> {
        let mut out = vec![(0, 0); self.n_dofs()];
        for nd in 0..self.nodes.len() {
            for c in 0..self.dofs.per_node() {
                if let Some(d) = self.dofs.dof(nd, c) {
                    out[d] = (nd, c);
                }
            }
        }
        out
    }

    /// Index of the node called `name`.
    pub fn node_index(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }

    /// A length scale of the model (largest extent of the nodes and the rigid bodies'
    /// outlines at t = 0, at least 1e-300).
    pub fn length_scale(&self) -> f64 {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let outlines = self
            .rigid_bodies
            .iter()
            .flat_map(|b| (b.shape).outline(self.nodes[b.node].position, b.angle, 4));
        for position in outlines {
            for i in 0..2 {
                lo[i] = lo[i].min(position[i]);
                hi[i] = hi[i].max(position[i]);
            }
        }
        for n in &self.nodes {
            for i in 0..2 {
                lo[i] = lo[i].min(n.position[i]);
                hi[i] = hi[i].max(n.position[i]);
            }
        }
        (0..2).map(|i| hi[i] - lo[i]).fold(1e-300, f64::max)
    }
}
