//! Checks `[[rigid_bodies]]` and `gravity` and adds them to the model, and the
//! contact points of a rigid body named in a contact table's `nodes`
//! (docs/scene-format.md, "Rigid bodies").

use super::{num, Builder};
use crate::contact::rigid::{BodyOutline, ContactPoint};
use crate::contact::{Contact, Counterpart};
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

    /// A rigid body with more contact rows of B against rigid surfaces (two per
    /// frictional contact, one per frictionless one) than free dofs has dependent
    /// rows: their rows involve only those dofs. The step's LCP is then solved in the
    /// reaction form by Lemke (docs/method.md section 5.13), which the other LCP
    /// solvers cannot do: `lcp.solver` naming one of them is refused here.
    pub(super) fn rigid_rows(&self, raw: &SceneFile) -> Result<()> {
        let Some(solver) = raw.lcp.solver.as_deref().filter(|&s| s != "lemke") else {
            return Ok(());
        };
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
                return Err(self.err(
                    "lcp.solver",
                    format!("\"{solver}\""),
                    &format!(
                        "cannot solve dependent contact rows: rigid body '{}' has {rows} contact rows against rigid surfaces (2 per frictional point, 1 per frictionless one) on {} free dofs, which only Lemke solves, in the reaction form (docs/method.md section 5.13): remove lcp.solver or set it to \"lemke\"",
                        body.name,
                        3 - held
                    ),
                ));
            }
        }
        Ok(())
    }

    /// `[[body_contacts]]`: each body's contact points against the other's outline
    /// (docs/method.md section 5.13, body-to-body contact), named
    /// `<name>.<body>.<point>`; the gap at t = 0 must not be negative.
    pub(super) fn body_contacts(&mut self, raw: &SceneFile) -> Result<()> {
        for (i, bc) in raw.body_contacts.iter().enumerate() {
            let f = format!("body_contacts[{i}]");
            self.contact_table(format!("{f}.name"), &bc.name)?;
            if bc.bodies.len() != 2 {
                return Err(self.err(
                    format!("{f}.bodies"),
                    format!("{:?}", bc.bodies),
                    "must name two rigid bodies",
                ));
            }
            let mut pair = Vec::new();
            for (k, name) in bc.bodies.iter().enumerate() {
                let Some(&b) = self.rigid.get(name) else {
                    return Err(self.err(
                        format!("{f}.bodies[{k}]"),
                        format!("\"{name}\""),
                        "no rigid body of that name",
                    ));
                };
                pair.push(b);
            }
            if pair[0] == pair[1] {
                return Err(self.err(
                    format!("{f}.bodies[1]"),
                    format!("\"{}\"", bc.bodies[1]),
                    "pairs the body with itself: name two different bodies",
                ));
            }
            let friction = self.non_negative(format!("{f}.friction"), bc.friction)?;
            let bodies = &self.model.rigid_bodies;
            let both_discs = (pair.iter()).all(|&b| matches!(bodies[b].shape, Shape::Disc { .. }));
            // each body's points against the other; two discs touch at one point
            let sides: &[(usize, usize)] = if both_discs {
                &[(1, 0)]
            } else {
                &[(1, 0), (0, 1)]
            };
            let plan: Vec<(usize, String, usize, String, BodyOutline)> = (sides.iter())
                .map(|&(k2, k1)| {
                    let (slave, master) = (&bodies[pair[k2]], &bodies[pair[k1]]);
                    let outline = match &master.shape {
                        Shape::Polygon(v) => BodyOutline::Polygon(
                            v.iter().map(|&r| rotate(r, master.angle)).collect(),
                        ),
                        Shape::Disc { radius } => BodyOutline::Disc { radius: *radius },
                    };
                    let names = (slave.name.clone(), master.name.clone());
                    (k2, names.0, master.node, names.1, outline)
                })
                .collect();
            for (k2, slave_name, master_node, master_name, outline) in plan {
                let (node, points) = self
                    .rigid_points(&slave_name)
                    .expect("a rigid body has contact points");
                for (suffix, point) in points {
                    let contact_name = format!("{}.{slave_name}.{suffix}", bc.name);
                    let field = format!("{f}.bodies[{k2}]");
                    self.contact_made(field.clone(), &format!("\"{slave_name}\""), &contact_name)?;
                    let position = self.model.nodes[node].position;
                    let frame = outline.frame_at(
                        master_node,
                        self.model.nodes[master_node].position,
                        0.0,
                        point.pairing_position(position, 0.0),
                    );
                    let gap = point.complete(frame, 0.0).gap;
                    if gap < -1e-12 * (1.0 + gap.abs()) {
                        return Err(self.err(
                            field,
                            format!("\"{slave_name}\""),
                            &format!(
                                "starts with its point {suffix} {:.6e} inside '{master_name}': the bodies overlap at t = 0",
                                -gap
                            ),
                        ));
                    }
                    let law = self.allowed_law(node, friction);
                    self.model.contacts.push(Contact {
                        name: contact_name,
                        node,
                        point,
                        counterpart: Counterpart::Body {
                            node: master_node,
                            outline: outline.clone(),
                        },
                        law,
                    });
                }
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
