//! Checks `[[rigid_bodies]]` and `gravity` and adds them to the model, and the
//! contact points of a rigid body named in a contact table's `nodes`
//! (docs/scene-format.md, "Rigid bodies").

use super::{num, Builder};
use crate::contact::rigid::ContactPoint;
use crate::error::Result;
use crate::fem::model::NodeDof;
use crate::fem::rigid::{rotate, RigidBody, Shape, ShapeError};
use crate::scene::rigid::ShapeSection;
use crate::scene::SceneFile;

impl Builder<'_> {
    /// Each rigid body: its node (named after it), shape, mass and inertia, initial
    /// state; and gravity.
    pub(super) fn rigid_bodies(&mut self, raw: &SceneFile) -> Result<()> {
        if let Some(g) = raw.gravity {
            for (c, v) in g.iter().enumerate() {
                self.finite(format!("gravity[{c}]"), *v)?;
            }
            if self.dim == 1 && g[1] != 0.0 {
                return Err(self.err(
                    "gravity[1]",
                    num(g[1]),
                    "an axial (dimension = 1) model has only x: set gravity = [g, 0]",
                ));
            }
            self.model.gravity = Some(g);
        }
        if raw.rigid_bodies.is_empty() {
            return Ok(());
        }
        if self.dim != 2 {
            return Err(self.err(
                "rigid_bodies",
                format!("{} bodies", raw.rigid_bodies.len()),
                "rigid bodies are plane: set dimension = 2",
            ));
        }
        for (i, rb) in raw.rigid_bodies.iter().enumerate() {
            let f = format!("rigid_bodies[{i}]");
            self.new_name(format!("{f}.name"), &rb.name)?;
            let shape = self.shape(&f, &rb.shape)?;
            for (c, v) in rb.position.iter().enumerate() {
                self.finite(format!("{f}.position[{c}]"), *v)?;
            }
            for (c, v) in rb.velocity.iter().enumerate() {
                self.finite(format!("{f}.velocity[{c}]"), *v)?;
            }
            self.finite(format!("{f}.angle"), rb.angle)?;
            self.finite(format!("{f}.angular_velocity"), rb.angular_velocity)?;
            let mass = match (rb.density, rb.mass) {
                (Some(rho), None) => self.positive(format!("{f}.density"), rho)? * shape.area(),
                (None, Some(m)) => self.positive(format!("{f}.mass"), m)?,
                (Some(rho), Some(_)) => {
                    return Err(self.err(
                        format!("{f}.density"),
                        num(rho),
                        "give density or mass, not both",
                    ))
                }
                (None, None) => {
                    return Err(self.err(
                        format!("{f}.mass"),
                        "absent",
                        "a rigid body needs a density or a mass",
                    ))
                }
            };
            let inertia = match rb.inertia {
                Some(j) => self.positive(format!("{f}.inertia"), j)?,
                None => shape.inertia(mass),
            };
            self.body_size(format!("{f}.name"), format!("\"{}\"", rb.name), 1.0, 0.0)?;
            let node = self.model.add_node(rb.name.clone(), rb.position);
            self.names.insert(rb.name.clone(), node);
            self.model.initial_velocity[node * 2..node * 2 + 2].copy_from_slice(&rb.velocity);
            self.rigid
                .insert(rb.name.clone(), self.model.rigid_bodies.len());
            self.model.rigid_bodies.push(RigidBody {
                name: rb.name.clone(),
                node,
                shape,
                mass,
                inertia,
                angle: rb.angle,
                angular_velocity: rb.angular_velocity,
            });
        }
        self.no_overlap(raw)
    }

    /// The body's shape, checked: positive sizes, a convex polygon with area.
    fn shape(&self, f: &str, s: &ShapeSection) -> Result<Shape> {
        Ok(match s {
            ShapeSection::Box { width, height } => Shape::rectangle(
                self.positive(format!("{f}.shape.width"), *width)?,
                self.positive(format!("{f}.shape.height"), *height)?,
            ),
            ShapeSection::Disc { radius } => Shape::Disc {
                radius: self.positive(format!("{f}.shape.radius"), *radius)?,
            },
            ShapeSection::Polygon { vertices } => {
                for (k, p) in vertices.iter().enumerate() {
                    if p.iter().any(|c| !c.is_finite()) {
                        return Err(self.err(
                            format!("{f}.shape.vertices[{k}]"),
                            format!("{p:?}"),
                            "must be finite",
                        ));
                    }
                }
                match Shape::polygon(vertices) {
                    Ok((shape, _)) => shape,
                    Err(ShapeError::Degenerate(None)) => {
                        return Err(self.err(
                            format!("{f}.shape.vertices"),
                            format!("{} vertices", vertices.len()),
                            "is degenerate: a polygon needs at least three vertices and an area",
                        ))
                    }
                    Err(ShapeError::Degenerate(Some(k))) => return Err(self.err(
                        format!("{f}.shape.vertices[{k}]"),
                        format!("{:?}", vertices[k]),
                        "is degenerate: it repeats a vertex or lies on the line of its neighbours",
                    )),
                    Err(ShapeError::NonConvex(k)) => {
                        return Err(self.err(
                            format!("{f}.shape.vertices[{k}]"),
                            format!("{:?}", vertices[k]),
                            "makes the polygon non-convex: rigid bodies are convex",
                        ))
                    }
                }
            }
        })
    }

    /// Rigid bodies must not overlap at t = 0: discs by their centre distance,
    /// polygons by separating axes (their edge normals).
    fn no_overlap(&self, raw: &SceneFile) -> Result<()> {
        let bodies = &self.model.rigid_bodies;
        for (j, b) in bodies.iter().enumerate() {
            for (i, a) in bodies[..j].iter().enumerate() {
                let depth = overlap(
                    a,
                    raw.rigid_bodies[i].position,
                    b,
                    raw.rigid_bodies[j].position,
                );
                if depth > 1e-12 * (1.0 + depth.abs()) {
                    return Err(self.err(
                        format!("rigid_bodies[{j}].position"),
                        format!("{:?}", raw.rigid_bodies[j].position),
                        &format!(
                            "makes '{}' overlap rigid_bodies[{i}] ('{}') by {:.6e} at t = 0",
                            b.name, a.name, depth
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Every rigid body's contacts against rigid surfaces keep at most as many rows
    /// of B (two per frictional contact, one per frictionless one) as the body has
    /// free dofs: their rows involve only those dofs, and the PQP LCP needs
    /// W = B K0bar^-1 B^T invertible (docs/method.md sections 4.2 and 5.13).
    pub(super) fn rigid_rows(&self) -> Result<()> {
        for body in &self.model.rigid_bodies {
            let on_body = |c: &&crate::contact::Contact| {
                c.node == body.node
                    && matches!(c.counterpart, crate::contact::Counterpart::Surface { .. })
            };
            let rows: usize = (self.model.contacts.iter().filter(on_body))
                .map(|c| c.law.n_rows())
                .sum();
            let held = (0..3)
                .filter(|&c| {
                    self.held(NodeDof {
                        node: body.node,
                        component: c,
                    })
                })
                .count();
            if rows > 3 - held {
                let field = self.body_names.get(&body.name).cloned().unwrap_or_default();
                return Err(self.err(
                    field,
                    format!("\"{}\"", body.name),
                    &format!(
                        "has {rows} contact rows against rigid surfaces (2 per frictional point, 1 per frictionless one) on {} free dofs: the contact LCP needs independent rows (docs/method.md section 5.13): name fewer points (<body>.v<k>), a frictionless polygon touching with at most 3 vertices, or a disc",
                        3 - held
                    ),
                ));
            }
        }
        Ok(())
    }

    /// If `name` (an entry of a contact table's `nodes`) is a rigid body: its node
    /// and its contact points, a polygon's vertices (at the body's initial angle)
    /// or a disc's rim.
    /// `<body>.v<k>` names vertex k alone (counter-clockwise from the polygon's first
    /// vertex as given, or from a box's lower left corner).
    pub(super) fn rigid_points(&self, name: &str) -> Option<(usize, Vec<(String, ContactPoint)>)> {
        let (body_name, vertex) = match name.split_once(".v") {
            Some((b, k)) if self.rigid.contains_key(b) => (b, Some(k.parse::<usize>().ok()?)),
            _ => (name, None),
        };
        let body = &self.model.rigid_bodies[*self.rigid.get(body_name)?];
        let points = match &body.shape {
            Shape::Polygon(v) => (v.iter().enumerate())
                .filter(|&(k, _)| vertex.is_none_or(|j| j == k))
                .map(|(k, &r)| (format!("v{k}"), ContactPoint::Vertex(rotate(r, body.angle))))
                .collect(),
            Shape::Disc { radius } => {
                vec![("rim".to_string(), ContactPoint::Disc { radius: *radius })]
            }
        };
        (!points.is_empty()).then_some((body.node, points))
    }
}

/// The penetration depth of two rigid bodies at their initial positions (negative:
/// apart): discs by their centres; otherwise the least overlap over the separating
/// axes of the polygons' edge normals (a disc projects to centre +- R), plus the
/// axis from a disc's centre to the polygon's nearest vertex.
fn overlap(a: &RigidBody, pa: [f64; 2], b: &RigidBody, pb: [f64; 2]) -> f64 {
    let outline = |body: &RigidBody, p: [f64; 2]| body.shape.outline(p, body.angle, 0);
    if let (Shape::Disc { radius: ra }, Shape::Disc { radius: rb }) = (&a.shape, &b.shape) {
        return ra + rb - (pb[0] - pa[0]).hypot(pb[1] - pa[1]);
    }
    let (va, vb) = (outline(a, pa), outline(b, pb));
    let project = |body: &RigidBody, p: [f64; 2], v: &[[f64; 2]], n: [f64; 2]| match body.shape {
        Shape::Disc { radius } => {
            let c = n[0] * p[0] + n[1] * p[1];
            (c - radius, c + radius)
        }
        Shape::Polygon(_) => v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
                let c = n[0] * q[0] + n[1] * q[1];
                (lo.min(c), hi.max(c))
            }),
    };
    let mut axes: Vec<[f64; 2]> = Vec::new();
    for v in [&va, &vb] {
        for k in 0..v.len() {
            let (p, q) = (v[k], v[(k + 1) % v.len()]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let len = dx.hypot(dy);
            axes.push([dy / len, -dx / len]);
        }
    }
    for (disc, centre, other) in [(a, pa, &vb), (b, pb, &va)] {
        if matches!(disc.shape, Shape::Disc { .. }) {
            if let Some(q) = other.iter().min_by(|x, y| {
                let d = |z: &[f64; 2]| (z[0] - centre[0]).hypot(z[1] - centre[1]);
                d(x).total_cmp(&d(y))
            }) {
                let (dx, dy) = (q[0] - centre[0], q[1] - centre[1]);
                let len = dx.hypot(dy).max(1e-300);
                axes.push([dx / len, dy / len]);
            }
        }
    }
    axes.iter()
        .map(|&n| {
            let (alo, ahi) = project(a, pa, &va, n);
            let (blo, bhi) = project(b, pb, &vb, n);
            ahi.min(bhi) - alo.max(blo)
        })
        .fold(f64::INFINITY, f64::min)
}
