//! Integration tests of the core crate (one binary, one module per subject).

mod api;
mod bad_inputs;
mod bar_impact;
mod body_normal;
mod cli;
mod condense;
mod contact_lcp;
mod contact_set;
mod continuum;
mod explicit;
mod faults;
mod frame;
mod friction;
mod fuzz_readers;
mod generalized_alpha;
mod golden;
mod h_structure;
mod hand_check;
mod invariants;
mod lcp;
mod lcp_solvers;
mod mesh;
mod modal;
mod model_matrix;
mod modes;
mod moreau_jean;
mod newmark;
mod nonsmooth_generalized_alpha;
mod ordering;
mod pairing;
mod penalty;
mod principal_inverse;
mod punch;
mod rigid;
mod rigid_lcp;
mod scene_errors;
mod snapshots;
mod sparse_columns;
mod static_contact;
mod two_blocks;
mod vtk;

use pqcontact::scene::Scene;
use std::path::PathBuf;

/// Path of a file under the repository root.
pub fn repo_path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Loads a shipped scene.
pub fn shipped(name: &str) -> Scene {
    Scene::load(&repo_path(&format!("scenes/{name}.toml"))).expect("shipped scene loads")
}

/// A rigid floor along y = 0 (x from -100 to 100) and a contact of `node` with it,
/// with Coulomb coefficient `friction`: the scene sections shared by the point-mass
/// tests.
pub fn floor_contact(node: &str, friction: f64) -> String {
    format!(
        r#"
        [[rigid_surfaces]]
        name = "floor"
        points = [[-100.0, 0.0], [100.0, 0.0]]
        [[rigid_contacts]]
        name = "floor"
        surface = "floor"
        nodes = ["{node}"]
        friction = {friction}
        "#
    )
}

/// A unit point mass "block" at (0, `y`) with initial velocity (`vx`, 0) under the
/// constant loads `fy` (and `fx`, written only when nonzero), on the rigid floor of
/// [`floor_contact`] with Coulomb coefficient `friction`: the body of the
/// point-mass tests (they add the time, method and contact-law sections).
pub fn block_on_floor(y: f64, vx: f64, fx: f64, fy: f64, friction: f64) -> String {
    let x_load = if fx == 0.0 {
        String::new()
    } else {
        format!(
            "[[loads]]\nnode = \"block\"\ncomponent = \"x\"\nforce = {{ kind = \"constant\", value = {fx:?} }}\n"
        )
    };
    format!(
        r#"
        [[nodes]]
        name = "block"
        x = 0.0
        y = {y:?}
        velocity = [{vx:?}, 0.0]
        [[point_masses]]
        node = "block"
        mass = 1.0
        [[loads]]
        node = "block"
        component = "y"
        force = {{ kind = "constant", value = {fy:?} }}
{x_load}"#
    ) + &floor_contact("block", friction)
}

/// The text of scenes/bar_impact.toml with each (from, to) replacement applied
/// once (each must occur).
pub fn bar_impact_with(edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(repo_path("scenes/bar_impact.toml")).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    text
}

/// Parses scene text (named "test.toml" in messages).
pub fn scene(text: &str) -> Scene {
    Scene::from_toml(text, "test.toml", "test").expect("test scene is valid")
}

/// The one-dof oscillator of the time-scheme tests: a mass of 2 on a spring of 50 to
/// ground (omega = 5), from u = 0 at v = 1. `time` holds the `[time]` keys, `tables`
/// any further tables (loads, damping, contact_method).
pub fn oscillator_scene(time: &str, tables: &str) -> Scene {
    scene(&format!(
        "[time]\n{time}\n{tables}\n\
         [[nodes]]\nname = \"m\"\nx = 0.0\nvelocity = 1.0\n\
         [[point_masses]]\nnode = \"m\"\nmass = 2.0\n\
         [[springs]]\nnode1 = \"m\"\nstiffness = 50.0\n"
    ))
}

/// The oscillator's forcing in the second-order tests: 10 sin(pi t).
pub const SINE_LOAD: &str =
    "[[loads]]\nnode = \"m\"\nforce = { kind = \"sine\", amplitude = 10.0, frequency = 0.5 }\n";

/// A 2 x 1 plane-strain block (E = 1000, nu = 0.3, 4 x 2 Q4) on rollers (bottom held
/// in y, left in x) under a rigid plate through (3, `y_right`) and (-1, `y_left`)
/// moving down at 0.01 per second, dt = 0.1 to t = 1, with one rigid contact entry
/// `plate` whose remaining keys (nodes, friction, normal) are `contact_keys`.
pub fn plate_block(y_right: f64, y_left: f64, contact_keys: &str) -> String {
    format!(
        r#"
dimension = 2
[time]
dt = 0.1
t_end = 1.0
[[materials]]
name = "m"
youngs_modulus = 1000.0
poisson = 0.3
density = 1.0
[[blocks]]
name = "b"
origin = [0.0, 0.0]
size = [2.0, 1.0]
nx = 4
ny = 2
material = "m"
[[supports]]
node = "b.bottom"
components = ["y"]
[[supports]]
node = "b.left"
components = ["x"]
[[rigid_surfaces]]
name = "plate"
points = [[3.0, {y_right}], [-1.0, {y_left}]]
displacement_y = {{ kind = "linear", rate = -0.01 }}
[[rigid_contacts]]
name = "plate"
surface = "plate"
{contact_keys}
"#
    )
}
