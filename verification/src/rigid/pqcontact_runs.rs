//! The comparison problems that today's pqcontact can model, run on deformable
//! bodies: a stiff plane-strain Q4 block (E = 1e6, 1 x 0.5, mass 1) on a rigid
//! surface with friction for the slide and the incline, and the rigid mass striking the
//! elastic bar as a point mass in node-to-node contact with a fixed-end FE bar. The
//! scene format has no gravity: the block's weight is four nodal loads of m g / 4
//! (the lumped mass of one Q4 element is m / 4 per node, so these are its weight), and
//! the incline turns them (the plane stays level, as in the rapier runs). The contact
//! nodes carry no mass (`mass_redistribution`, the default), so these loads go
//! straight into the contact and the other nodes carry the block's mass: the weight
//! is the same resultant. Problems with rotating or colliding bodies need rigid
//! bodies in pqcontact (issue 14 item 1).

use super::problems::{self, Measured, G, INCLINE_MU, SLIDE};
use crate::exact::rigid::Incline;
use pqcontact::error::Result;
use pqcontact::run::simulate;
use pqcontact::scene::{Scene, SceneFile};
use pqcontact::time::stepper::Stepper;
use pqcontact::time::StepReport;
use std::time::Instant;

/// The block's mass (density 2, 1 x 0.5, unit thickness).
const MASS: f64 = 1.0;

/// The incline's weight grows linearly from 0 over this time (s), long against the
/// block's elastic wave transits (0.5 m at c = sqrt(E / rho) = 707 m/s: 0.7 ms), so
/// that it starts from rest with little vibration (with the weight applied at once
/// the block vibrates, its contact force swinging about the weight, and it slipped
/// 0.125 deg below the threshold at dt = 2.5e-3 and 6.25e-4).
pub const RAMP: f64 = 0.1;

/// The distance a block covers from rest by `t` >= `RAMP` under an acceleration
/// ramped linearly to `a` over [`RAMP`], divided by a: t_r^2 / 6 + t_r (t - t_r) / 2
/// + (t - t_r)^2 / 2.
fn ramped_distance_per_acceleration(t: f64) -> f64 {
    let s = t - RAMP;
    RAMP * RAMP / 6.0 + RAMP * s / 2.0 + s * s / 2.0
}

/// A time function: `value` at once, or ramped from 0 over [`RAMP`].
fn force(value: f64, ramp: bool) -> String {
    if ramp {
        format!("{{ kind = \"table\", t = [0.0, {RAMP:e}], value = [0.0, {value:e}] }}")
    } else {
        format!("{{ kind = \"constant\", value = {value:e} }}")
    }
}

/// The block scene: level rigid ground, the block resting on it at `v0`, with its
/// weight tilted by `theta` (x component m g sin theta), ramped or not.
fn block_scene(dt: f64, t_end: f64, v0: f64, mu: f64, theta: f64, ramp: bool) -> String {
    let fx = force(MASS * G * theta.sin() / 4.0, ramp);
    let fy = force(-MASS * G * theta.cos() / 4.0, ramp);
    let loads: String = (0..4)
        .map(|i| {
            format!(
                "[[loads]]\nnode = \"block.{i}\"\ncomponent = \"x\"\nforce = {fx}\n\
                 [[loads]]\nnode = \"block.{i}\"\ncomponent = \"y\"\nforce = {fy}\n"
            )
        })
        .collect();
    format!(
        r#"name = "rigid_block"
dimension = 2
[time]
dt = {dt:e}
t_end = {t_end:e}
[[materials]]
name = "stiff"
youngs_modulus = 1.0e6
poisson = 0.3
density = 2.0
[[blocks]]
name = "block"
origin = [0.0, 0.0]
size = [1.0, 0.5]
nx = 1
ny = 1
material = "stiff"
velocity = [{v0:e}, 0.0]
[[rigid_surfaces]]
name = "ground"
points = [[-100.0, 0.0], [100.0, 0.0]]
[[rigid_contacts]]
name = "floor"
surface = "ground"
nodes = ["block.bottom"]
friction = {mu:e}
{loads}
[output]
probes = ["block.0", "block.1", "block.2", "block.3"]
history = false
plot = false
"#
    )
}

/// Runs `text` calling `probe(velocities, displacements, report)` after every step
/// with the probes' x velocities and x displacements.
fn run(text: &str, mut probe: impl FnMut(&[f64], &[f64], &StepReport)) -> Result<f64> {
    let raw = SceneFile::parse(text, "rigid.toml")?;
    let scene = Scene::from_raw(raw, "rigid.toml", "rigid")?;
    let nodes: Vec<usize> = scene.probes.iter().map(|p| p.1).collect();
    let start = Instant::now();
    let (_, error) = simulate(&scene, |sim: &dyn Stepper, r: &StepReport| {
        let dofs: Vec<usize> = nodes
            .iter()
            .map(|&n| sim.model().dofs.dof(n, 0).expect("a free x dof"))
            .collect();
        let v: Vec<f64> = dofs.iter().map(|&d| sim.state().v[d]).collect();
        let u: Vec<f64> = dofs.iter().map(|&d| sim.state().u[d]).collect();
        probe(&v, &u, r);
        Ok(())
    });
    match error {
        Some(e) => Err(e),
        None => Ok(start.elapsed().as_secs_f64()),
    }
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// The largest penetration (minus the most negative gap) of a step.
fn penetration(r: &StepReport) -> f64 {
    r.contacts.iter().map(|c| -c.gap).fold(0.0, f64::max)
}

/// The block sliding to rest at time step `dt`: stop time (first step with mean
/// v_x <= 1e-3 v0) and distance (mean x displacement at 1.5 stop times).
pub fn slide(dt: f64) -> Result<Measured> {
    let text = block_scene(dt, 1.5 * SLIDE.stop_time(), SLIDE.v0, SLIDE.mu, 0.0, false);
    let (mut stop, mut pen, mut x) = (f64::NAN, 0.0f64, 0.0);
    let wall = run(&text, |v, u, r| {
        pen = pen.max(penetration(r));
        if stop.is_nan() && r.step > 0 && mean(v) <= 1e-3 * SLIDE.v0 {
            stop = r.t;
        }
        x = mean(u);
    })?;
    Ok(Measured::timed(wall, pen)
        .with("stop time", stop)
        .with("stop distance", x))
}

/// The block released at rest on the incline `theta` for `t`: displacement down the
/// slope, mean speed over the last second, penetration, wall time.
fn incline_run(theta: f64, t: f64, dt: f64) -> Result<(f64, f64, f64, f64)> {
    let text = block_scene(dt, t, 0.0, INCLINE_MU, theta, true);
    let (mut pen, mut x, mut x_late) = (0.0f64, 0.0, 0.0);
    let wall = run(&text, |_, u, r| {
        pen = pen.max(penetration(r));
        x = mean(u);
        if r.t <= t - 1.0 + 1e-9 {
            x_late = x;
        }
    })?;
    Ok((x, (x - x_late).abs(), pen, wall))
}

/// The incline, measured as in [`super::rapier_runs::incline`], the weight ramped
/// over [`RAMP`] (the acceleration from the distance by
/// `ramped_distance_per_acceleration`).
pub fn incline(dt: f64) -> Result<Measured> {
    let exact = Incline::threshold(INCLINE_MU);
    let (mut pen, mut wall) = (0.0f64, 0.0);
    let mut failure = None;
    let threshold = problems::sweep_threshold(exact, |theta| match incline_run(theta, 2.0, dt) {
        Ok((x, _, p, w)) => {
            pen = pen.max(p);
            wall += w;
            x > problems::SLIDE_DISTANCE
        }
        Err(e) => {
            failure.get_or_insert(e);
            false
        }
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let (_, creep, p1, w1) = incline_run(exact - 2f64.to_radians(), 3.0, dt)?;
    let (x, _, p2, w2) = incline_run(exact + 5f64.to_radians(), 1.0, dt)?;
    let acceleration = x / ramped_distance_per_acceleration(1.0);
    Ok(Measured::timed(wall + w1 + w2, pen.max(p1).max(p2))
        .with("threshold angle (deg)", threshold.to_degrees())
        .with("creep speed 2 deg below (m/s)", creep)
        .with("acceleration 5 deg above", acceleration))
}

/// The rigid mass (a point mass `ratio` at v0 = 1) striking the unit fixed-end bar
/// (E = rho = A = L = 1) of `elements` elements (consistent mass), dt = h (Courant 1):
/// contact duration (the first open step), the mass's velocity after, the peak
/// force, and the force history's RMS error over the exact contact relative to the
/// exact peak.
pub fn mass_on_bar(ratio: f64, elements: usize) -> Result<Measured> {
    let exact = problems::mass_on_bar(ratio);
    let dt = 1.0 / elements as f64;
    let t_end = exact.duration() + 0.5;
    let text = format!(
        r#"name = "rigid_mass_on_bar"
[time]
dt = {dt:e}
t_end = {t_end:e}
[[materials]]
name = "bar"
youngs_modulus = 1.0
density = 1.0
[[bars]]
name = "bar"
start = 0.0
length = 1.0
area = 1.0
material = "bar"
elements = {elements}
mass = "consistent"
[[nodes]]
name = "striker"
x = 0.0
velocity = 1.0
[[point_masses]]
node = "striker"
mass = {ratio:e}
[[supports]]
node = "bar.end"
[[contacts]]
name = "impact"
node1 = "striker"
node2 = "bar.start"
normal = [1.0]
[output]
probes = ["striker"]
history = false
plot = false
"#
    );
    // the duration is the last step that carries force: near the release the FE
    // bar's dispersed force crosses zero at round-off level, and a one-step opening
    // there (measured at t = 4.64 of 4.69 for M/m = 2, 100 elements, on one build
    // and not on another) is not the end of the impact
    let (mut duration, mut v_after, mut peak, mut pen) = (f64::NAN, 0.0, 0.0f64, 0.0f64);
    let (mut sq, mut n) = (0.0, 0usize);
    let peak_exact = problems::peak_force(&exact);
    let wall = run(&text, |v, _, r| {
        let force = r.contacts.first().map_or(0.0, |c| -c.normal_force);
        pen = pen.max(penetration(r));
        if r.step > 0 && force > 0.0 {
            duration = r.t;
            peak = peak.max(force);
        }
        if r.step > 0 && r.t <= exact.duration() {
            sq += (force - exact.force(r.t)).powi(2);
            n += 1;
        }
        v_after = v[0];
    })?;
    Ok(Measured::timed(wall, pen)
        .with("contact duration", duration)
        .with("mass velocity after", v_after)
        .with("peak force", peak)
        .with(
            "force history RMS error / peak",
            (sq / n.max(1) as f64).sqrt() / peak_exact,
        ))
}
