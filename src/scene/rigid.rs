//! The scene sections of rigid bodies (`[[rigid_bodies]]` and `[[body_contacts]]`,
//! docs/scene-format.md "Rigid bodies"; docs/method.md section 5.13).

use serde::Deserialize;

/// A plane rigid body: its shape, mass and initial state. Its reference node, at
/// the centroid, takes the body's name (probes, supports, loads and contacts name
/// it); its dofs are x, y and rz.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBodySection {
    pub name: String,
    pub shape: ShapeSection,
    /// Mass per unit area (the model's thickness is 1); or give `mass`.
    pub density: Option<f64>,
    pub mass: Option<f64>,
    /// Rotational inertia about the centroid; absent: that of the uniform shape.
    pub inertia: Option<f64>,
    /// The centroid at t = 0.
    pub position: [f64; 2],
    /// The angle at t = 0 (radians, counter-clockwise).
    #[serde(default)]
    pub angle: f64,
    #[serde(default)]
    pub velocity: [f64; 2],
    #[serde(default)]
    pub(crate) angular_velocity: f64,
}

/// A rigid body's outline in body coordinates.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSection {
    /// A `width` x `height` rectangle about the centroid.
    Box {
        width: f64,
        height: f64,
    },
    Disc {
        radius: f64,
    },
    /// A convex polygon (either orientation); the centroid is computed and
    /// `position` places it.
    Polygon {
        vertices: Vec<[f64; 2]>,
    },
}

/// Contact between two rigid bodies: every contact point of each body (a polygon's
/// vertices, a disc's rim) against the other's outline, paired afresh every step;
/// two discs touch with one point. Contacts are named `<name>.<body>.v<k>` and
/// `<name>.<body>.rim` after the body whose point touches.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyContactSection {
    pub name: String,
    /// The two bodies, by name.
    pub bodies: Vec<String>,
    /// Coulomb's coefficient (0: frictionless).
    #[serde(default)]
    pub friction: f64,
}
