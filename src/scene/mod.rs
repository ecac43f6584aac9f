//! Scene files (TOML): the model, time stepping and outputs of one run.
//! Unknown keys are rejected; every value is checked, and an error names the file,
//! the field and the value. The format is documented in docs/scene-format.md.

mod build;
pub mod rigid;

pub use crate::time::settings::{ChatterRemedy, TimeMethod};

use crate::error::{Error, Result};
use crate::fem::element::MassKind;
use crate::fem::model::Model;
use crate::fem::time_function::TimeFunction;
use crate::time::{Newmark, Settings};
use build::Builder;
use serde::Deserialize;
use std::path::Path;

/// The scene file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Defaults to the file stem.
    pub name: Option<String>,
    #[serde(default)]
    pub description: String,
    /// 1: axial models (one dof per node, bars); 2: plane models (frames).
    #[serde(default = "one")]
    pub dimension: usize,
    pub time: TimeSection,
    #[serde(default)]
    pub contact_method: ContactMethodSection,
    #[serde(default)]
    pub lcp: LcpSection,
    #[serde(default)]
    pub damping: DampingSection,
    #[serde(default)]
    pub materials: Vec<MaterialSection>,
    #[serde(default)]
    pub bars: Vec<BarSection>,
    #[serde(default)]
    pub frames: Vec<FrameSectionFile>,
    #[serde(default)]
    pub blocks: Vec<BlockSection>,
    #[serde(default)]
    pub nodes: Vec<NodeSection>,
    #[serde(default)]
    pub point_masses: Vec<PointMassSection>,
    #[serde(default)]
    pub springs: Vec<LinkSection>,
    #[serde(default)]
    pub dashpots: Vec<LinkSection>,
    #[serde(default)]
    pub supports: Vec<SupportSection>,
    #[serde(default)]
    pub loads: Vec<LoadSection>,
    #[serde(default)]
    pub contacts: Vec<ContactSection>,
    #[serde(default)]
    pub rigid_surfaces: Vec<RigidSurfaceSection>,
    #[serde(default)]
    pub rigid_contacts: Vec<RigidContactSection>,
    #[serde(default)]
    pub surface_contacts: Vec<SurfaceContactSection>,
    pub base_excitation: Option<BaseExcitationSection>,
    #[serde(default)]
    pub rigid_bodies: Vec<rigid::RigidBodySection>,
    #[serde(default)]
    pub body_contacts: Vec<rigid::BodyContactSection>,
    /// Gravity (g_x, g_y), a load on every mass.
    pub gravity: Option<[f64; 2]>,
    #[serde(default)]
    pub output: OutputSection,
}

impl SceneFile {
    /// Parses scene text without checking values; `file` is used in messages.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| Error::SceneSyntax {
            file: file.into(),
            message: syntax_message(text, &e),
        })
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    pub dt: f64,
    pub t_end: f64,
    #[serde(default)]
    pub method: TimeMethod,
    /// Moreau-Jean's theta (1/2 to 1); absent: 1/2. Only with `method = "moreau_jean"`.
    pub theta: Option<f64>,
    /// Moreau-Jean's Newton restitution coefficient e (0 to 1); absent: 0. Only with
    /// `method = "moreau_jean"`.
    pub restitution: Option<f64>,
    /// Generalized-alpha's spectral radius at infinite frequency (0 to 1); absent
    /// (and no alphas): 1. Only with `method = "generalized_alpha"`.
    pub rho_inf: Option<f64>,
    /// Generalized-alpha's weights, both or neither, instead of `rho_inf`.
    pub alpha_m: Option<f64>,
    pub alpha_f: Option<f64>,
    #[serde(default = "default_beta")]
    pub beta: f64,
    #[serde(default = "default_gamma")]
    pub gamma: f64,
}

fn default_beta() -> f64 {
    Newmark::average_acceleration().beta
}

fn default_gamma() -> f64 {
    Newmark::average_acceleration().gamma
}

/// How a closed contact is enforced (`[contact_method] law`; validated into
/// [`crate::time::ContactModel`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactLaw {
    /// The penalty-free PQP constraint (docs/method.md section 4).
    #[default]
    Pqp,
    /// Penalty springs of stiffness `penalty` per contact row (docs/penalty.md).
    Penalty,
}

#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ContactMethodSection {
    #[serde(default)]
    pub remedy: ChatterRemedy,
    #[serde(default)]
    pub law: ContactLaw,
    /// Penalty stiffness eps (force per unit length) with `law = "penalty"`.
    pub penalty: Option<f64>,
}

impl ContactMethodSection {
    /// Sets the law and its stiffness together: `Some(eps)` is penalty contact of
    /// stiffness eps, `None` the PQP law.
    pub fn set_penalty(&mut self, eps: Option<f64>) {
        self.law = if eps.is_some() {
            ContactLaw::Penalty
        } else {
            ContactLaw::Pqp
        };
        self.penalty = eps;
    }
}

#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LcpSection {
    /// Lemke's pivot limit; 0 or absent: the solver's default
    /// ([`crate::time::LcpSettings::max_pivots`]).
    #[serde(default)]
    pub max_pivots: usize,
    /// Solver name ([`crate::lcp::LcpMethod::NAMES`]); absent: `"lemke"`
    /// ([`crate::time::LcpSettings::solver`]).
    #[serde(default)]
    pub solver: Option<String>,
}

#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct DampingSection {
    #[serde(default)]
    pub rayleigh_alpha: f64,
    #[serde(default)]
    pub rayleigh_beta: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    pub name: String,
    pub youngs_modulus: f64,
    pub density: f64,
    /// Poisson's ratio (needed by blocks).
    pub poisson: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BarSection {
    pub name: String,
    /// x of the bar's first node.
    #[serde(default)]
    pub start: f64,
    pub length: f64,
    pub area: f64,
    pub material: String,
    pub elements: usize,
    #[serde(default)]
    pub velocity: f64,
    #[serde(default)]
    pub mass: MassKind,
}

/// A plane continuum body (dimension = 2): a structured rectangle of `nx` x `ny`
/// quadrilaterals, or a Gmsh mesh (`mesh`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockSection {
    pub name: String,
    /// Lower-left corner of the rectangle.
    pub origin: Option<[f64; 2]>,
    pub size: Option<[f64; 2]>,
    pub nx: Option<usize>,
    pub ny: Option<usize>,
    /// Geometric grading of the rectangle.
    pub grading: Option<GradingSection>,
    /// A Gmsh MSH 4.1 file, relative to the scene file, instead of a rectangle.
    pub mesh: Option<String>,
    pub material: String,
    #[serde(default)]
    pub kind: PlaneKindSection,
    #[serde(default = "unit_thickness")]
    pub thickness: f64,
    #[serde(default)]
    pub mass: MassKind,
    /// Initial velocity [v_x, v_y] of every node.
    #[serde(default)]
    pub velocity: [f64; 2],
}

fn unit_thickness() -> f64 {
    1.0
}

/// Plane strain or plane stress.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PlaneKindSection {
    #[default]
    PlaneStrain,
    PlaneStress,
}

/// Element size ratios away from the fine sides (see [`crate::fem::mesh::Grading`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GradingSection {
    #[serde(default = "unit_thickness")]
    pub ratio_x: f64,
    #[serde(default = "unit_thickness")]
    pub ratio_y: f64,
    /// "left" (default) or "right".
    #[serde(default = "left")]
    pub fine_x: String,
    /// "top" (default) or "bottom".
    #[serde(default = "top")]
    pub fine_y: String,
}

fn left() -> String {
    "left".into()
}

fn top() -> String {
    "top".into()
}

/// A straight plane frame (Euler-Bernoulli beam) from `start` to `end`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameSectionFile {
    pub name: String,
    pub start: [f64; 2],
    pub end: [f64; 2],
    pub elements: usize,
    pub material: String,
    pub area: f64,
    /// Second moment of area I.
    pub inertia: f64,
    #[serde(default)]
    pub mass: MassKind,
    /// Element damping c^e = stiffness_damping k^e.
    #[serde(default)]
    pub stiffness_damping: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSection {
    pub name: String,
    pub x: f64,
    #[serde(default)]
    pub y: f64,
    /// A number (x) or a list with one entry per direction.
    #[serde(default)]
    pub velocity: Vector,
}

/// A scalar (the x component) or a list of components.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum Vector {
    Scalar(f64),
    Components(Vec<f64>),
}

impl Default for Vector {
    fn default() -> Self {
        Self::Scalar(0.0)
    }
}

/// A rigid polyline (dimension = 2) with prescribed translation. The bodies it
/// touches lie on the left of its direction of travel.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidSurfaceSection {
    pub name: String,
    pub points: Vec<[f64; 2]>,
    /// Displacement d_x(t); absent: 0.
    pub displacement_x: Option<TimeFunction>,
    /// Displacement d_y(t); absent: 0.
    pub displacement_y: Option<TimeFunction>,
}

/// Node-to-rigid-surface contacts: one per listed node, named `<name>.<node>`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidContactSection {
    pub name: String,
    pub surface: String,
    pub nodes: Vec<String>,
    #[serde(default)]
    pub friction: f64,
    /// The direction the contacts act along (see [`crate::contact::ContactNormal`]).
    #[serde(default)]
    pub normal: ContactNormalSection,
}

/// `normal` of a `[[rigid_contacts]]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContactNormalSection {
    /// The rigid face's normal, the gap from the current position.
    #[default]
    Surface,
    /// The body's outward normal at the node, from the listed edge sets, the gap
    /// from the undeformed position (small-slope linearisation).
    Body,
}

/// Node-to-segment contacts against a deformable body's surface (an edge set of a
/// block): one per listed node, named `<name>.<node>`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceContactSection {
    pub name: String,
    /// Body 1's surface: an edge set `<block>.<set>`.
    pub surface: String,
    /// Body 2's contact nodes: node names or node sets.
    pub nodes: Vec<String>,
    #[serde(default)]
    pub friction: f64,
}

/// Support acceleration a_g(t) along `direction`, applied in relative coordinates.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseExcitationSection {
    /// Unit direction, one component per direction.
    pub direction: Vec<f64>,
    pub acceleration: TimeFunction,
    /// If given, `acceleration` is in units of g and is multiplied by this value
    /// (for instance 386.089 in/s^2 or 9.80665 m/s^2).
    pub g: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMassSection {
    pub node: String,
    pub mass: f64,
}

/// A spring (`stiffness`) or dashpot (`damping`) from `node1` to `node2`, or to the
/// ground when `node2` is absent, acting along `direction` (default: from node1 to
/// node2; in 1-D, +x).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSection {
    pub node1: String,
    pub node2: Option<String>,
    pub stiffness: Option<f64>,
    pub damping: Option<f64>,
    pub direction: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportSection {
    pub node: String,
    /// Dofs held: "x", "y", "rz"; absent: all of the node's dofs.
    pub components: Option<Vec<String>>,
    /// Prescribed displacement of the listed components; absent: fixed.
    pub displacement: Option<TimeFunction>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSection {
    pub node: String,
    /// "x" (default), "y" or "rz" (a moment).
    #[serde(default = "x_component")]
    pub component: String,
    pub force: TimeFunction,
}

fn x_component() -> String {
    "x".into()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSection {
    pub name: String,
    pub node1: String,
    pub node2: String,
    /// Unit normal from body 1 into body 2, one component per direction.
    pub normal: Vec<f64>,
    /// Initial gap; absent: n . (X2 - X1).
    pub gap: Option<f64>,
    #[serde(default)]
    pub friction: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Nodes whose displacement goes into history.csv.
    #[serde(default)]
    pub probes: Vec<String>,
    /// Write history.csv.
    #[serde(default = "yes")]
    pub history: bool,
    /// Write every n-th step to history.csv (the summary uses every step).
    #[serde(default = "one")]
    pub every: usize,
    /// Write history.svg, the probe displacements against time.
    #[serde(default = "yes")]
    pub plot: bool,
    /// Write VTK files (vtk/step_*.vtu and history.pvd) every n-th step; absent: none.
    pub vtk_every: Option<usize>,
}

fn yes() -> bool {
    true
}

fn one() -> usize {
    1
}

impl Default for OutputSection {
    fn default() -> Self {
        Self {
            probes: Vec::new(),
            history: true,
            every: 1,
            plot: true,
            vtk_every: None,
        }
    }
}

/// A loaded, checked scene: the model plus run settings.
#[derive(Debug, Clone)]
pub struct Scene {
    pub name: String,
    pub description: String,
    pub model: Model,
    pub dt: f64,
    pub t_end: f64,
    /// The time-stepping method with its parameters and the per-step LCP.
    pub settings: Settings,
    /// `(name, node)` of each probe.
    pub probes: Vec<(String, usize)>,
    pub write_history: bool,
    pub(crate) output_every: usize,
    pub write_plot: bool,
    /// VTK output every n-th step.
    pub vtk_every: Option<usize>,
    /// The bars and frames, as bodies whose momentum the summary reports.
    pub bodies: Vec<Body>,
}

/// A named group of consecutive nodes (one bar or frame).
#[derive(Debug, Clone)]
pub struct Body {
    pub name: String,
    pub nodes: std::ops::Range<usize>,
}

impl Scene {
    /// Number of steps to reach t_end (the last step may end past it by < dt/1e6).
    pub fn steps(&self) -> usize {
        (self.t_end / self.dt - 1e-6).ceil().max(0.0) as usize
    }

    /// Whether step `step` is a row of the history: every `output.every`-th step and
    /// the last (`history.csv` and [`crate::run()`] keep the same rows).
    pub(crate) fn history_step(&self, step: usize) -> bool {
        step.is_multiple_of(self.output_every) || step == self.steps()
    }

    /// The scene's time-stepping method at t = 0 ([`Settings::stepper`]).
    pub fn stepper(&self) -> Result<Box<dyn crate::time::stepper::Stepper>> {
        self.settings.stepper(self.model.clone(), self.dt)
    }

    /// The Newmark simulation of this scene at t = 0 (K0bar factored, contacts
    /// condensed); an error for the other methods ([`Settings::simulation`]).
    pub fn simulation(&self) -> Result<crate::time::Simulation> {
        self.settings.simulation(self.model.clone(), self.dt)
    }

    /// Reads and checks a scene file (a regular file within
    /// [`crate::io::limits::Limits::scene_bytes`]).
    pub fn load(path: &Path) -> Result<Self> {
        let file = path.display().to_string();
        let limit = crate::io::limits::Limits::current().scene_bytes;
        let bytes =
            crate::io::limits::read_file(path, "scene", limit).map_err(|e| Error::io(path, e))?;
        let text = String::from_utf8(bytes).map_err(|e| {
            Error::io(
                path,
                std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!(
                        "not UTF-8 text (byte {}): a scene is a TOML file",
                        e.utf8_error().valid_up_to()
                    ),
                ),
            )
        })?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".into());
        Self::from_toml(&text, &file, &stem)
    }

    /// Parses scene text; `file` is used in messages, `default_name` when `name` is absent.
    pub fn from_toml(text: &str, file: &str, default_name: &str) -> Result<Self> {
        Self::from_raw(SceneFile::parse(text, file)?, file, default_name)
    }

    /// Checks a parsed (possibly edited) scene file and builds the model.
    pub fn from_raw(raw: SceneFile, file: &str, default_name: &str) -> Result<Self> {
        Builder::new(file).build(raw, default_name)
    }
}

/// One-line message with line and column for a TOML or schema error.
fn syntax_message(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().replace('\n', " ");
    match e.span() {
        // a missing top-level table: the span is the start of the file, no line to show
        Some(span) if span.start == 0 && msg.starts_with("missing field") => {
            crate::error::printable(&msg).into_owned()
        }
        Some(span) => {
            let mut start = span.start.min(text.len());
            while !text.is_char_boundary(start) {
                start -= 1;
            }
            let before = &text[..start];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            let src = text.lines().nth(line - 1).unwrap_or("").trim();
            let src: String = src.chars().take(120).collect();
            let msg = format!("line {line}, column {col}: {msg} (in `{src}`)");
            crate::error::printable(&msg).into_owned()
        }
        None => crate::error::printable(&msg).into_owned(),
    }
}
