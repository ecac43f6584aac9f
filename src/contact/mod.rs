//! Contact elements, node-to-node, node-to-rigid-surface and node-to-segment on a
//! deformable body's surface: frames and gaps,
//! kinematics B^e, the contact law with its A and G blocks, and the per-step state
//! (docs/method.md sections 1, 2, 4 and 5). The set of a model's contacts, with
//! their offsets in B and in lambda, is [`crate::contact::set::ContactSet`].

pub mod closest;
pub mod condense;
pub mod reaction;
pub mod rigid;
pub mod set;
pub mod step_lcp;

pub use set::{ContactRecord, ContactSet};

use crate::contact::closest::{Closest, Neighbours, Placed, Polyline, Segments};
use crate::contact::rigid::{rotation_coefficient, BodyOutline, ContactPoint};
use crate::fem::dofs::{DofMap, Node};
use crate::fem::time_function::TimeFunction;
use serde::Serialize;

/// A sparse row of B over the numbered dofs: `(dof, coefficient)`.
pub(crate) type SparseRow = Vec<(usize, f64)>;

/// A unilateral contact of a node (body 2) against body 1: another node, a rigid
/// surface or a deformable body's surface. The normal points from body 1 into
/// body 2 (docs/method.md section 1).
#[derive(Debug, Clone)]
pub struct Contact {
    pub name: String,
    /// Body 2: the contact node (a rigid body's reference node for a rigid point).
    pub node: usize,
    /// Which point of body 2 touches: the node, or a rigid body's vertex or rim
    /// ([`crate::contact::rigid`]).
    pub point: ContactPoint,
    /// Body 1.
    pub counterpart: Counterpart,
    /// Signorini's condition alone, or with Coulomb's friction law.
    pub law: Law,
}

/// The contact law (docs/method.md section 2): Signorini's condition alone, or
/// with Coulomb's friction law of coefficient mu > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// One row of B (normal) and one multiplier, lambda_3 (the new gap).
    Frictionless,
    /// Two rows of B (tangent, normal) and three multipliers: lambda_1 and
    /// lambda_2, the slip in each direction, and lambda_3.
    Coulomb { mu: f64 },
}

impl Law {
    /// The law of a friction coefficient `mu` >= 0 as a scene gives it (the one
    /// reading of a number as a law): Coulomb's for mu > 0, 0 frictionless.
    pub(crate) fn with_friction(mu: f64) -> Self {
        if mu > 0.0 {
            Self::Coulomb { mu }
        } else {
            Self::Frictionless
        }
    }

    /// mu, 0 without friction.
    pub fn friction(self) -> f64 {
        match self {
            Self::Frictionless => 0.0,
            Self::Coulomb { mu } => mu,
        }
    }

    pub fn is_frictional(self) -> bool {
        matches!(self, Self::Coulomb { .. })
    }

    /// Rows of B^e: 2 (tangent, normal) with friction, else 1.
    pub fn n_rows(self) -> usize {
        if self.is_frictional() {
            2
        } else {
            1
        }
    }

    /// LCP unknowns: 3 (lambda_1, lambda_2, lambda_3) with friction, else 1.
    pub fn multipliers(self) -> usize {
        if self.is_frictional() {
            3
        } else {
            1
        }
    }

    /// The blocks of A and G (docs/method.md section 2) as dense rows over the
    /// contact's [`Self::n_rows`] columns: with friction
    /// A = [[1, mu], [-1, mu], [0, 1]], G = [[1, 0], [-1, 0], [0, 1]]; without,
    /// A = G = (1).
    pub fn blocks(self) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        match self {
            Self::Coulomb { mu } => (
                vec![vec![1.0, mu], vec![-1.0, mu], vec![0.0, 1.0]],
                vec![vec![1.0, 0.0], vec![-1.0, 0.0], vec![0.0, 1.0]],
            ),
            Self::Frictionless => (vec![vec![1.0]], vec![vec![1.0]]),
        }
    }

    /// Lemke's covering vector on the contact's multipliers: (1 + mu, 1 + mu, 1)
    /// with friction, 1 without. With ones, Lemke can end on a ray for mu > 1
    /// although a solution exists, since w1 + w2 - 2 mu w3 = (d1 + d2 - 2 mu d3) z0
    /// along the path (see [`crate::lcp::CoveringVector::Custom`]).
    pub fn covering(self) -> Vec<f64> {
        match self {
            Self::Coulomb { mu } => vec![1.0 + mu, 1.0 + mu, 1.0],
            Self::Frictionless => vec![1.0],
        }
    }

    /// State from the multipliers: open when lambda_3 (the new gap) exceeds
    /// `gap_tol`, else slip when |lambda_1 - lambda_2| (the slip) exceeds `gap_tol`.
    pub fn state(self, lambda: &[f64], gap_tol: f64) -> ContactState {
        let opening = *lambda.last().expect("at least one multiplier");
        if opening > gap_tol {
            ContactState::Open
        } else if !self.is_frictional() {
            ContactState::Closed
        } else if (lambda[0] - lambda[1]).abs() > gap_tol {
            ContactState::Slip
        } else {
            ContactState::Stick
        }
    }

    /// The slip lambda_1 - lambda_2 of the contact's multipliers, 0 without friction.
    pub fn slip(self, lambda: &[f64]) -> f64 {
        if self.is_frictional() {
            lambda[0] - lambda[1]
        } else {
            0.0
        }
    }
}

/// What a contact node touches.
#[derive(Debug, Clone)]
pub enum Counterpart {
    /// Another node, along a fixed unit normal (one component per translational
    /// dof), with the gap at u = 0: delta_0 = n . (X2 - X1), or as given.
    Node {
        node: usize,
        normal: Vec<f64>,
        initial_gap: f64,
    },
    /// A rigid surface of [`Surfaces::rigid`] (docs/method.md section 5), with the
    /// direction the contact acts along.
    Surface {
        surface: usize,
        normal: ContactNormal,
    },
    /// A deformable body's surface of [`Surfaces::deformable`] (node-to-segment,
    /// docs/method.md sections 1 and 5).
    Deformable(usize),
    /// Another rigid body, of reference node `node` (docs/method.md section 5.13,
    /// body-to-body contact): its outline at its current position and angle.
    Body { node: usize, outline: BodyOutline },
}

/// The surfaces contacts refer to by index: body 1 of the node-to-surface contacts.
#[derive(Debug, Clone, Default)]
pub struct Surfaces {
    pub rigid: Vec<RigidSurface>,
    /// Body 1's surfaces of node-to-segment contacts.
    pub deformable: Vec<DeformableSurface>,
}

impl Surfaces {
    /// Every rigid surface placed at d(t), one [`Placed`] per surface of
    /// [`Self::rigid`] in order, into `placed` (its previous placements overwritten:
    /// no allocation once they fit). Every contact of a surface is paired at the
    /// same t (docs/method.md section 5.1), so each surface's segments, normals and
    /// vertex pseudo-normals are computed once for all its contacts.
    pub(crate) fn place_into(&self, t: f64, placed: &mut Vec<Placed>) {
        placed.resize_with(self.rigid.len(), Placed::default);
        for (surface, placed) in self.rigid.iter().zip(placed) {
            surface.place(t, placed);
        }
    }

    /// Every rigid surface's displacement increment d(t1) - d(t0)
    /// ([`RigidSurface::motion`]), one per surface of [`Self::rigid`] in order, into
    /// `motions` (its previous entries dropped).
    pub(crate) fn motions_into(&self, t0: f64, t1: f64, motions: &mut Vec<[f64; 2]>) {
        motions.clear();
        motions.extend(self.rigid.iter().map(|s| s.motion(t0, t1)));
    }
}

/// The direction of a node-to-rigid-surface contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactNormal {
    /// The rigid face's normal n_s at the point nearest to the node's current
    /// position, the gap the distance to that face (docs/method.md section 5).
    Surface,
    /// The small-slope (Signorini) linearisation of the half-space solutions such
    /// as the wedge formula (docs/method.md section 7): n = -e, fixed, e the
    /// deformable body's outward unit normal at the node, and the gap the distance
    /// along e from the node's undeformed position X to the face nearest to X,
    /// minus e . u. It assumes small slopes: the face is a graph over the body's
    /// tangent line (n_s . n > 0) and the node stays next to X (no sliding along
    /// the face), and a frictionless force along n has no shear traction on the
    /// body's surface.
    Body([f64; 2]),
}

/// A rigid polyline with prescribed translation d(t). The body lies on the left of
/// its direction of travel: a segment from a to b has the outward normal
/// n = (-(b - a)_y, (b - a)_x) / |b - a| and tangent tau = (b - a) / |b - a|.
#[derive(Debug, Clone)]
pub struct RigidSurface {
    pub name: String,
    points: Vec<[f64; 2]>,
    /// d_x(t), d_y(t); absent components stay 0.
    displacement: [Option<TimeFunction>; 2],
}

impl RigidSurface {
    /// The surface through `points` (a segment from each point to the next) moving
    /// by the translation d(t) of `displacement` (x and y; absent components stay 0).
    pub fn new(
        name: impl Into<String>,
        points: Vec<[f64; 2]>,
        displacement: [Option<TimeFunction>; 2],
    ) -> Self {
        Self {
            name: name.into(),
            points,
            displacement,
        }
    }

    /// The points at t = 0.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// The surface's displacement d(t).
    pub fn offset(&self, t: f64) -> [f64; 2] {
        [0, 1].map(|c| self.displacement[c].as_ref().map_or(0.0, |f| f.value(t)))
    }

    /// The surface's displacement increment d(t1) - d(t0) over (t0, t1).
    pub fn motion(&self, t0: f64, t1: f64) -> [f64; 2] {
        let (a, b) = (self.offset(t0), self.offset(t1));
        [b[0] - a[0], b[1] - a[1]]
    }

    /// Frame of the closest feature (a segment's interior or a vertex,
    /// [`crate::contact::closest`]) to the point `x`, the surface at time `t` (no
    /// body-1 nodes: the surface's motion is prescribed). The surface is placed
    /// for this one point: the frames of a set's contacts pair against surfaces
    /// placed once ([`crate::contact::ContactSet::frames`]).
    pub fn frame_at(&self, x: [f64; 2], t: f64) -> Frame {
        surface_frame(&self.placed(t), x)
    }

    /// Body-normal frame ([`ContactNormal::Body`]) of a node at the undeformed
    /// position `x0` with displacement `u`, outward body normal `e`, the surface at
    /// time `t`: n = -e, tau = (n_y, -n_x), and with g_s = n_s . (x0 - a) the
    /// distance of x0 from the line of the face that the line through x0 along e
    /// crosses (`face_along`), the gap along e
    /// delta = g_s / (n_s . n) + n . u. A translation dd of the surface changes it by
    /// -(n_s / (n_s . n)) . dd (docs/method.md sections 5 and 7). The surface is
    /// placed for this one point, as in [`Self::frame_at`].
    pub fn body_frame_at(&self, x0: [f64; 2], u: [f64; 2], e: [f64; 2], t: f64) -> Frame {
        body_frame(&self.placed(t), x0, u, e)
    }

    /// The surface placed at d(t) into `placed` (its previous placement
    /// overwritten, [`Placed::place`]).
    pub(crate) fn place(&self, t: f64, placed: &mut Placed) {
        placed.place(&self.polyline(self.offset(t)));
    }

    /// The surface placed at d(t).
    fn placed(&self, t: f64) -> Placed {
        let mut placed = Placed::default();
        self.place(t, &mut placed);
        placed
    }

    /// The surface displaced by `offset` as a [`Polyline`]: segment i from point i
    /// to point i + 1; closed (the last segment's end shared with the first's start)
    /// when the first and last points coincide, else with two free ends.
    fn polyline(&self, offset: [f64; 2]) -> Polyline<impl Segments + '_, impl Neighbours> {
        let points = &self.points;
        let len = points.len() - 1;
        let closed = points[0] == points[len];
        let shifted = move |p: [f64; 2]| [p[0] + offset[0], p[1] + offset[1]];
        Polyline {
            len,
            segment: move |i: usize| [shifted(points[i]), shifted(points[i + 1])],
            neighbour: move |i: usize, end: usize| match (end, i) {
                (0, 0) => closed.then_some(len - 1),
                (0, _) => Some(i - 1),
                (_, i) if i + 1 == len => closed.then_some(0),
                (_, _) => Some(i + 1),
            },
        }
    }
}

/// The frame of the closest feature of the `placed` rigid surface to the point `x`
/// ([`RigidSurface::frame_at`]).
fn surface_frame(placed: &Placed, x: [f64; 2]) -> Frame {
    let near = placed.closest(x);
    frame_of(
        &near.expect("a surface has at least one segment"),
        Vec::new(),
    )
}

/// The body-normal frame ([`RigidSurface::body_frame_at`]) against the `placed`
/// rigid surface of a node at the undeformed position `x0` with displacement `u`,
/// outward body normal `e`.
fn body_frame(placed: &Placed, x0: [f64; 2], u: [f64; 2], e: [f64; 2]) -> Frame {
    let n = [-e[0], -e[1]];
    let (normal, line_gap) = face_along(placed, x0, n);
    let cos = normal[0] * n[0] + normal[1] * n[1];
    Frame {
        normal: n,
        tangent: [n[1], -n[0]],
        gap: line_gap / cos + n[0] * u[0] + n[1] * u[1],
        motion_normal: [normal[0] / cos, normal[1] / cos],
        master: Vec::new(),
        arm: [0.0; 2],
        master_arm: None,
    }
}

/// The face of the `placed` surface met along n from `x0`: the segment whose ends lie
/// on both sides of the line through x0 along n, the nearest along n if several (the
/// first of equally near ones: at a shared vertex both faces give the same
/// distance), else (x0 beyond the surface's ends) the segment of the closest feature.
/// Returns its normal n_s and n_s . (x0 - a). The face, not the nearest vertex: the
/// body-normal gap is the distance along n, exact for a surface that is a graph over
/// the body's tangent line (docs/method.md section 7).
fn face_along(placed: &Placed, x0: [f64; 2], n: [f64; 2]) -> ([f64; 2], f64) {
    let face = |i: usize| {
        let a = placed.ends(i)[0];
        let normal = placed.normal(i);
        (
            normal,
            normal[0] * (x0[0] - a[0]) + normal[1] * (x0[1] - a[1]),
        )
    };
    let across = |p: [f64; 2]| n[1] * (p[0] - x0[0]) - n[0] * (p[1] - x0[1]);
    let mut best: Option<(f64, usize)> = None;
    for i in 0..placed.len() {
        let [a, b] = placed.ends(i);
        let (sa, sb) = (across(a), across(b));
        if sa.min(sb) <= 0.0 && sa.max(sb) >= 0.0 {
            let (normal, gap) = face(i);
            let along = (gap / (normal[0] * n[0] + normal[1] * n[1])).abs();
            if best.is_none_or(|(d, _)| along < d) {
                best = Some((along, i));
            }
        }
    }
    let index = best.map_or_else(
        || {
            placed
                .closest(x0)
                .expect("a surface has at least one segment")
                .index
        },
        |(_, i)| i,
    );
    face(index)
}

/// A deformable body's surface (body 1): segments between its nodes, each from a
/// to b with body 2 on the left, as for [`RigidSurface`] (clockwise round body 1).
#[derive(Debug, Clone)]
pub struct DeformableSurface {
    pub name: String,
    segments: Vec<[usize; 2]>,
    /// Per segment, the segments sharing its start and its end node (`None` at a
    /// free end of the surface).
    neighbours: Vec<[Option<usize>; 2]>,
}

impl DeformableSurface {
    /// The surface of `segments`, each `[a, b]` with body 2 on its left; a segment
    /// whose b is another's a continues the surface there (a shared vertex).
    pub fn new(name: impl Into<String>, segments: Vec<[usize; 2]>) -> Self {
        let neighbours = segments
            .iter()
            .map(|&[a, b]| {
                [
                    segments.iter().position(|s| s[1] == a),
                    segments.iter().position(|s| s[0] == b),
                ]
            })
            .collect();
        Self {
            name: name.into(),
            segments,
            neighbours,
        }
    }

    /// The segments `[a, b]` in order.
    pub fn segments(&self) -> &[[usize; 2]] {
        &self.segments
    }

    /// The surface's nodes, each once.
    pub fn nodes(&self) -> Vec<usize> {
        let mut nodes: Vec<usize> = self.segments.iter().flatten().copied().collect();
        nodes.sort_unstable();
        nodes.dedup();
        nodes
    }

    /// Frame of the closest feature (a segment's interior or a shared vertex,
    /// [`crate::contact::closest`]) to the point `x`, the nodes at `position(node)`
    /// (x = X + u): n, tau and the gap, and body 1's shape functions
    /// N^(1) = {(a, 1 - xi), (b, xi)} at the closest point (a vertex: its node with
    /// weight 1) (docs/method.md sections 1 and 5).
    pub fn frame_at(&self, x: [f64; 2], position: impl Fn(usize) -> [f64; 2]) -> Frame {
        let polyline = Polyline {
            len: self.segments.len(),
            segment: |i: usize| self.segments[i].map(&position),
            neighbour: |i: usize, end: usize| self.neighbours[i][end],
        };
        let near = polyline
            .closest(x)
            .expect("a surface has at least one segment");
        let [a, b] = self.segments[near.index];
        frame_of(&near, vec![(a, 1.0 - near.xi), (b, near.xi)])
    }
}

/// The frame of a closest feature: n, tau = (n_y, -n_x), the gap, the motion normal
/// n, and body 1's shape functions `master` (docs/method.md section 1).
fn frame_of(near: &Closest, master: Vec<(usize, f64)>) -> Frame {
    let [nx, ny] = near.normal;
    Frame {
        normal: [nx, ny],
        tangent: [ny, -nx],
        gap: near.gap,
        motion_normal: [nx, ny],
        master,
        arm: [0.0; 2],
        master_arm: None,
    }
}

/// A contact's local frame and gap in one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// n, with a zero second component in a 1-D (axial) model.
    pub normal: [f64; 2],
    /// tau = (n_y, -n_x) (docs/method.md section 1); zero in a 1-D model.
    pub tangent: [f64; 2],
    /// Positive when open.
    pub gap: f64,
    /// m such that a translation dd of a rigid counterpart changes the gap by
    /// -m . dd: the normal n, except for [`ContactNormal::Body`] frames.
    pub motion_normal: [f64; 2],
    /// Body 1's deformable nodes and shape functions N^(1) at the contact point,
    /// `(node, weight)`: the node of a pair (weight 1), a segment's ends (1 - xi, xi),
    /// none for a rigid surface (docs/method.md section 1).
    pub master: Vec<(usize, f64)>,
    /// Body 2's lever arm r' from its rigid body's reference node to the contact
    /// point, in the current configuration; zero for a node
    /// ([`crate::contact::rigid`]).
    pub arm: [f64; 2],
    /// Body 1's lever arm when body 1 is a rigid body (its node is `master`'s one
    /// entry): from its reference node to its point of contact
    /// ([`crate::contact::rigid::BodyOutline`]).
    pub master_arm: Option<[f64; 2]>,
}

/// Whether two sets of frames give rows of B that agree to `2 tol` in every
/// coefficient: n, tau and body 1's shape functions within `tol` each (a
/// coefficient is a component of n or tau times a shape function in [0, 1]), the
/// same nodes. A shortcut past [`rows_agree`] that builds no rows.
pub fn frames_agree(a: &[Frame], b: &[Frame], tol: f64) -> bool {
    let close =
        |x: &[f64; 2], y: &[f64; 2]| (x[0] - y[0]).abs() <= tol && (x[1] - y[1]).abs() <= tol;
    a.len() == b.len()
        && a.iter().zip(b).all(|(fa, fb)| {
            close(&fa.normal, &fb.normal)
                && close(&fa.tangent, &fb.tangent)
                && close(&fa.arm, &fb.arm)
                && fa.master_arm.is_some() == fb.master_arm.is_some()
                && (fa.master_arm.zip(fb.master_arm)).is_none_or(|(x, y)| close(&x, &y))
                && fa.master.len() == fb.master.len()
                && (fa.master.iter().zip(&fb.master))
                    .all(|(&(na, wa), &(nb, wb))| na == nb && (wa - wb).abs() <= tol)
        })
}

/// Whether two sets of rows of B agree to `tol` in every coefficient (an entry
/// absent from one row counts as 0): frames that differ only by round-off (a
/// segment tilted by 1e-17) need no new contact operator.
pub fn rows_agree(a: &[SparseRow], b: &[SparseRow], tol: f64) -> bool {
    let coefficient = |row: &SparseRow, dof: usize| -> f64 {
        row.iter()
            .filter(|&&(d, _)| d == dof)
            .map(|&(_, c)| c)
            .sum()
    };
    a.len() == b.len()
        && a.iter().zip(b).all(|(ra, rb)| {
            (ra.iter().chain(rb))
                .all(|&(dof, _)| (coefficient(ra, dof) - coefficient(rb, dof)).abs() <= tol)
        })
}

/// The contact's rows of B (docs/method.md section 1): `Delta s = B^e Delta u`.
#[derive(Debug, Clone)]
pub struct ContactRows {
    /// Tangential row tau . (u2 - u1), present only for Coulomb contacts.
    pub tangent: Option<SparseRow>,
    /// Normal row n . (u2 - u1).
    pub normal: SparseRow,
}

impl ContactRows {
    /// Rows in LCP order: tangent (if any) first, then normal, as in p = {p_tau, p_n}.
    pub fn iter(&self) -> impl Iterator<Item = &SparseRow> {
        self.tangent.iter().chain(std::iter::once(&self.normal))
    }
}

/// Contact state after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactState {
    /// Positive gap, no force.
    Open,
    /// Closed, frictionless (no tangential law).
    Closed,
    /// Closed, no slip increment.
    Stick,
    /// Closed, slipping with |p_tau| = mu |p_n|.
    Slip,
}

impl ContactState {
    pub fn is_closed(self) -> bool {
        self != Self::Open
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Open => "open",
            Self::Closed => "closed",
            Self::Stick => "stick",
            Self::Slip => "slip",
        }
    }
}

impl Contact {
    /// Whether the contact carries the Coulomb law (three multipliers) or only
    /// Signorini's (one, lambda_3).
    pub fn is_frictional(&self) -> bool {
        self.law.is_frictional()
    }

    /// The nodes the contact may involve: body 2's, then body 1's (a node, or every
    /// node of its deformable surface in `surfaces`, since the pairing changes from
    /// step to step).
    pub fn nodes(&self, surfaces: &[DeformableSurface]) -> Vec<usize> {
        let mut nodes = vec![self.node];
        match &self.counterpart {
            Counterpart::Node { node, .. } => nodes.push(*node),
            Counterpart::Surface { .. } => {}
            Counterpart::Deformable(s) => nodes.extend(surfaces[*s].nodes()),
            Counterpart::Body { node, .. } => nodes.push(*node),
        }
        nodes
    }

    /// Frame and gap in the configuration `u` (over `dofs`, the nodes at their
    /// reference positions `nodes`) at a time t, the rigid surfaces of `surfaces`
    /// placed at d(t) in `placed` ([`Surfaces::place_into`]): node pairs
    /// delta = delta_0 + n . (u2 - u1); surfaces the nearest segment's frame and
    /// delta = n . (x - a), x = X + u, with a rigid segment displaced by d(t) and a
    /// deformable one in its current configuration X + u, so that
    /// delta = n . (x_2 - x_1(xi)) (docs/method.md sections 1 and 5). x_2 is a rigid
    /// body's vertex or rim point for such a contact ([`ContactPoint`]).
    pub(crate) fn frame_in(
        &self,
        surfaces: &Surfaces,
        placed: &[Placed],
        nodes: &[Node],
        dofs: &DofMap,
        u: &[f64],
    ) -> Frame {
        let disp = |node: usize, c: usize| dofs.dof(node, c).map_or(0.0, |i| u[i]);
        let current = |node: usize| {
            let p = nodes[node].position;
            [p[0] + disp(node, 0), p[1] + disp(node, 1)]
        };
        let phi = if self.point.is_rigid() {
            disp(self.node, dofs.dim())
        } else {
            0.0
        };
        let body2 = self.point.pairing_position(current(self.node), phi);
        let frame = match &self.counterpart {
            Counterpart::Node {
                node,
                normal,
                initial_gap,
            } => {
                let gap = initial_gap
                    + normal
                        .iter()
                        .enumerate()
                        .map(|(c, n)| n * (disp(self.node, c) - disp(*node, c)))
                        .sum::<f64>();
                let (normal, tangent) = match *normal.as_slice() {
                    [nx, ny] => ([nx, ny], [ny, -nx]),
                    [n] => ([n, 0.0], [0.0; 2]),
                    _ => unreachable!("the scene builder checks one or two components"),
                };
                Frame {
                    normal,
                    tangent,
                    gap,
                    motion_normal: normal,
                    master: vec![(*node, 1.0)],
                    arm: [0.0; 2],
                    master_arm: None,
                }
            }
            Counterpart::Surface {
                surface,
                normal: ContactNormal::Surface,
            } => surface_frame(&placed[*surface], body2),
            Counterpart::Surface {
                surface,
                normal: ContactNormal::Body(e),
            } => {
                let u = [disp(self.node, 0), disp(self.node, 1)];
                let x0 = nodes[self.node].position;
                body_frame(&placed[*surface], x0, u, *e)
            }
            Counterpart::Deformable(s) => surfaces.deformable[*s].frame_at(body2, current),
            Counterpart::Body { node, outline } => {
                outline.frame_at(*node, current(*node), disp(*node, dofs.dim()), body2)
            }
        };
        self.point.complete(frame, phi)
    }

    /// The counterpart's prescribed displacement increment over a step, from each
    /// rigid surface's increment d(t1) - d(t0) in `motions` (one per surface,
    /// [`Surfaces::motions_into`]): its surface's for a rigid surface, zero for
    /// deformable counterparts (their motion is in B).
    pub(crate) fn motion_in(&self, motions: &[[f64; 2]]) -> [f64; 2] {
        match &self.counterpart {
            Counterpart::Node { .. } | Counterpart::Deformable(_) | Counterpart::Body { .. } => {
                [0.0; 2]
            }
            Counterpart::Surface { surface, .. } => motions[*surface],
        }
    }

    /// delta_hat = {-tau . dd, delta - m . dd} for the counterpart's prescribed
    /// increment dd (docs/method.md section 5; m = n except for body-normal frames,
    /// [`Frame::motion_normal`]), the tangent entry only with friction.
    pub fn delta_hat(&self, frame: &Frame, motion: [f64; 2]) -> impl Iterator<Item = f64> {
        let along = |v: &[f64; 2]| v[0] * motion[0] + v[1] * motion[1];
        let normal = frame.gap - along(&frame.motion_normal);
        let tangent = self.is_frictional().then(|| -along(&frame.tangent));
        tangent.into_iter().chain([normal])
    }

    /// B^e = R^e [-N^(1) N^(2)] in `frame` (docs/method.md section 1): with body 1's
    /// shape functions `frame.master`, the row along d is
    /// d . (u_2 - sum_a N_a u_a), e.g. n . (u_s - (1 - xi) u_a - xi u_b) for a
    /// segment; fixed dofs, zero shape functions and rigid counterparts drop out. A
    /// rigid body's point adds d . (e_z x r') on the body's rotation dof
    /// ([`crate::contact::rigid`]).
    pub fn rows(&self, dofs: &DofMap, frame: &Frame) -> ContactRows {
        let row = |dir: &[f64; 2]| -> SparseRow {
            let mut r = SparseRow::with_capacity(2 * (frame.master.len() + 1));
            for (c, &d) in dir.iter().enumerate() {
                if d == 0.0 {
                    continue;
                }
                for &(node, weight) in &frame.master {
                    if let (Some(i), true) = (dofs.dof(node, c), weight != 0.0) {
                        r.push((i, -d * weight));
                    }
                }
                if let Some(i) = dofs.dof(self.node, c) {
                    r.push((i, d));
                }
            }
            if self.point.is_rigid() {
                let coefficient = rotation_coefficient(*dir, frame.arm);
                if let (Some(i), true) = (dofs.dof(self.node, dofs.dim()), coefficient != 0.0) {
                    r.push((i, coefficient));
                }
            }
            if let (Some(arm), Some(&(node, _))) = (frame.master_arm, frame.master.first()) {
                let coefficient = -rotation_coefficient(*dir, arm);
                if let (Some(i), true) = (dofs.dof(node, dofs.dim()), coefficient != 0.0) {
                    r.push((i, coefficient));
                }
            }
            r
        };
        let tangent = self.is_frictional().then(|| row(&frame.tangent));
        ContactRows {
            tangent,
            normal: row(&frame.normal),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::collection::vec;
    use proptest::prelude::*;

    /// The bits of a frame's n, tau, m and gap.
    fn bits(f: &Frame) -> [[u64; 2]; 4] {
        [f.normal, f.tangent, f.motion_normal, [f.gap, 0.0]].map(|v| v.map(f64::to_bits))
    }

    /// A rigid surface through `points` (closed back to the first point when
    /// `closed`) moving at the constant velocity `rate`.
    fn surface((points, closed, rate): &(Vec<(f64, f64)>, bool, (f64, f64))) -> RigidSurface {
        let mut points: Vec<[f64; 2]> = points.iter().map(|&(x, y)| [x, y]).collect();
        if *closed {
            points.push(points[0]);
        }
        let displacement =
            [rate.0, rate.1].map(|rate| Some(TimeFunction::Linear { value: 0.0, rate }));
        RigidSurface::new("s", points, displacement)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

        /// The placements [`Surfaces::place_into`] keeps from one call to the next (a
        /// run's frames, step after step) pair bitwise as a surface placed afresh
        /// ([`RigidSurface::frame_at`], [`RigidSurface::body_frame_at`]): over times
        /// that repeat and change in any order, and sets of surfaces whose segment
        /// counts differ from call to call in the same kept placement (a stale or
        /// partly overwritten placement pairs against another time's or another
        /// surface's segments and fails).
        #[test]
        fn kept_placements_pair_as_fresh_ones(
            shapes in vec((vec((-5.0f64..5.0, -5.0f64..5.0), 2..8), any::<bool>(), (-3.0f64..3.0, -3.0f64..3.0)), 1..4),
            calls in vec((0usize..3, 0usize..4), 1..8),
            xs in vec(((-8.0f64..8.0, -8.0f64..8.0), -3.2f64..3.2), 6),
        ) {
            let all: Vec<RigidSurface> = shapes.iter().map(surface).collect();
            let mut placed = Vec::new();
            for (k, first) in calls {
                let t = [0.0, 0.37, 1.1][k];
                let surfaces = Surfaces {
                    rigid: all[first.min(all.len() - 1)..].to_vec(),
                    deformable: Vec::new(),
                };
                surfaces.place_into(t, &mut placed);
                prop_assert_eq!(placed.len(), surfaces.rigid.len());
                for (rigid, placed) in surfaces.rigid.iter().zip(&placed) {
                    for &((x, y), angle) in &xs {
                        let (f, g) = (surface_frame(placed, [x, y]), rigid.frame_at([x, y], t));
                        prop_assert_eq!(bits(&f), bits(&g), "t {}, x {:?}", t, (x, y));
                        let (e, u) = ([angle.cos(), angle.sin()], [0.1 * y, -0.1 * x]);
                        let f = body_frame(placed, [x, y], u, e);
                        let g = rigid.body_frame_at([x, y], u, e, t);
                        prop_assert_eq!(bits(&f), bits(&g), "t {}, x {:?}, e {:?}", t, (x, y), e);
                    }
                }
            }
        }
    }
}
