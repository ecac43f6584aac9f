//! The stiff elastic FE body beside pqcontact's rigid one (issue 14 item 3: "where it
//! fits, pqcontact with a stiff elastic FE body"): a plane-strain Q4 block (E = 1e6,
//! 1 x 0.5, mass 1) on a rigid surface with friction, for the slide and the incline.
//! Its weight is four nodal loads of m g / 4 (the lumped mass of one Q4 element is
//! m / 4 per node, so these are its weight), and the incline turns them (the plane
//! stays level, as in the rapier runs). The contact nodes carry no mass
//! (`mass_redistribution`, the default), so these loads go straight into the contact
//! and the other nodes carry the block's mass: the weight is the same resultant.
//! (Scene-level gravity, the load M r_g, has the same resultant; the nodal loads are
//! kept because the incline ramps them in, see [`RAMP`], and a scene's gravity is
//! constant.)

use super::problems::{self, Measured, G, INCLINE_MU, SLIDE};
use crate::exact::rigid::{Incline, TiltOutcome, TiltingBox};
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
    block_text([1.0, 0.5], dt, t_end, v0, mu, &fx, &fy)
}

/// A `size` block of mass [`MASS`] (one Q4 element, E = 1e6) on level rigid ground
/// with friction `mu`, moving at `v0`, the time functions `fx` and `fy` on each of
/// its four nodes.
fn block_text(size: [f64; 2], dt: f64, t_end: f64, v0: f64, mu: f64, fx: &str, fy: &str) -> String {
    let density = MASS / (size[0] * size[1]);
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
density = {density:e}
[[blocks]]
name = "block"
origin = [0.0, 0.0]
size = [{:e}, {:e}]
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
"#,
        size[0], size[1]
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
/// v_x <= 1e-3 v0) and distance (mean x displacement at that step), run to 1.5 stop
/// times (the penetration over all of it).
///
/// The distance is taken at the stop, not at the end: after the stop the elastic
/// block rattles on its two massless contact nodes (its unresolved vibration, which
/// the trapezoidal rule does not damp, swings v_y by 0.1 m/s at dt = 2.5e-3), and
/// walks by millimetres in a direction round-off decides. Measured at dt = 2.5e-3
/// over 61 runs with v0 moved by -30..30 ulp: the distance error at the end spread
/// over 5.1e-5..5.4e-3 (1.1e-2 in one run of another summation order), at the stop
/// over 1.8290e-3..1.8364e-3.
pub fn slide(dt: f64) -> Result<Measured> {
    let text = block_scene(dt, 1.5 * SLIDE.stop_time(), SLIDE.v0, SLIDE.mu, 0.0, false);
    let (mut stop, mut pen, mut x) = (f64::NAN, 0.0f64, f64::NAN);
    let wall = run(&text, |v, u, r| {
        pen = pen.max(penetration(r));
        if stop.is_nan() && r.step > 0 && mean(v) <= 1e-3 * SLIDE.v0 {
            stop = r.t;
            x = mean(u);
        }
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

/// The time between the samples of the tilting weight's table (s): the plane turns
/// 0.002 rad in it, and the linear interpolation's error in sin and cos is below
/// (0.002)^2 / 8 = 5e-7 of the weight.
const TILT_SAMPLE: f64 = 0.1;

/// The weight of the tilting plane's block on one of four nodes, component `c` (0 x,
/// 1 y) as a table: ramped in over [`RAMP`] (as on the incline), its direction
/// turning at [`problems::TILT_RATE`] from t = 0, to `t_end`.
fn tilting_weight(c: usize, t_end: f64) -> String {
    let n = (t_end / TILT_SAMPLE).ceil() as usize;
    let (mut ts, mut vs) = (Vec::new(), Vec::new());
    for k in 0..=n {
        let t = k as f64 * TILT_SAMPLE;
        let theta = problems::TILT_RATE * t;
        let dir = if c == 0 { theta.sin() } else { -theta.cos() };
        ts.push(format!("{t:e}"));
        vs.push(format!("{:e}", (t / RAMP).min(1.0) * MASS * G * dir / 4.0));
    }
    format!(
        "{{ kind = \"table\", t = [{}], value = [{}] }}",
        ts.join(", "),
        vs.join(", ")
    )
}

/// The box of `b` (w x h, mass 1, one Q4 element, E = 1e6) on level ground with its
/// weight turning at [`problems::TILT_RATE`], measured as rapier's by
/// [`problems::TiltWatch`]: the downhill (+x) bottom node is the pivot, and the box
/// turns by (u_y uphill - u_y pivot) / w. The run stops at the outcome.
pub fn tilting_box(b: &TiltingBox, dt: f64) -> Result<Measured> {
    let t_end = 1.2 / problems::TILT_RATE;
    let text = block_text(
        [b.w, b.h],
        dt,
        t_end,
        0.0,
        b.mu,
        &tilting_weight(0, t_end),
        &tilting_weight(1, t_end),
    );
    let raw = SceneFile::parse(&text, "rigid.toml")?;
    let scene = Scene::from_raw(raw, "rigid.toml", "rigid")?;
    let (uphill, pivot) = (scene.probes[0].1, scene.probes[1].1);
    let start = Instant::now();
    let mut sim = scene.stepper()?;
    let mut pen = 0.0f64;
    let mut watch = problems::TiltWatch::new(b, dt);
    let mut outcome = TiltOutcome::Slide;
    for _ in 0..scene.steps() {
        let r = sim.step()?;
        let u = |node: usize, c: usize| {
            sim.model()
                .dofs
                .dof(node, c)
                .map_or(0.0, |d| sim.state().u[d])
        };
        pen = pen.max(penetration(&r));
        let angle = (u(uphill, 1) - u(pivot, 1)) / b.w;
        if let Some(o) = watch.step(problems::TILT_RATE * r.t, u(pivot, 0), angle) {
            outcome = o;
            break;
        }
    }
    Ok(watch.measured(Measured::timed(start.elapsed().as_secs_f64(), pen), outcome))
}
