//! The comparison problems run in rapier (`rapier2d-f64`), each at the [`Setting`]s
//! given, measured against [`crate::exact::rigid`]. The plane is a fixed cuboid
//! whose top is y = 0; a slope or a slowly tilting plane is a turned gravity vector
//! (the same problem in the plane's frame: quasi-static, so no inertial terms).
//! Sleeping is off so that a body at rest is measured, not frozen.

use super::problems::{self, Measured};
use crate::exact::rigid::{Bounce, Incline, SlideToRest, TiltingBox, TwoDiscs};
use rapier2d_f64::prelude::*;
use std::time::Instant;

/// rapier's version (of the dependency this crate is built against).
pub const VERSION: &str = "0.36.1";

/// One set of integration parameters.
#[derive(Debug, Clone, Copy)]
pub struct Setting {
    pub name: &'static str,
    pub dt: f64,
    /// `num_solver_iterations`: in rapier 0.36 the number of substeps of a step (each
    /// with its own PGS iteration and stabilisation pass).
    pub substeps: usize,
}

/// rapier's defaults (dt = 1/60, 4 substeps), then dt / 4 with 8 substeps, then
/// dt / 16 with 16.
pub const SETTINGS: [Setting; 3] = [
    Setting {
        name: "default",
        dt: 1.0 / 60.0,
        substeps: 4,
    },
    Setting {
        name: "dt/4, 8 substeps",
        dt: 1.0 / 240.0,
        substeps: 8,
    },
    Setting {
        name: "dt/16, 16 substeps",
        dt: 1.0 / 960.0,
        substeps: 16,
    },
];

fn world(s: &Setting, gravity: Vector) -> PhysicsWorld {
    let mut w = PhysicsWorld {
        gravity,
        ..PhysicsWorld::default()
    };
    w.integration_parameters.dt = s.dt;
    w.integration_parameters.num_solver_iterations = s.substeps;
    w
}

/// The ground: a fixed cuboid with top y = 0, friction `mu`, restitution `e`.
fn ground(w: &mut PhysicsWorld, mu: f64, e: f64) {
    w.insert(
        RigidBodyBuilder::fixed().translation(Vector::new(0.0, -1.0)),
        ColliderBuilder::cuboid(1000.0, 1.0)
            .friction(mu)
            .restitution(e),
    );
}

fn dynamic(x: f64, y: f64, vx: f64, vy: f64) -> RigidBodyBuilder {
    RigidBodyBuilder::dynamic()
        .translation(Vector::new(x, y))
        .linvel(Vector::new(vx, vy))
        .can_sleep(false)
}

/// The lowest point of a box of half sizes (hx, hy) at `body`'s pose: below 0 it
/// penetrates the ground.
fn box_bottom(body: &RigidBody, hx: f64, hy: f64) -> f64 {
    let a = body.rotation().angle();
    body.translation().y - hx * a.sin().abs() - hy * a.cos().abs()
}

/// A block of 1 x 0.5 sliding from v0 to rest: stop time (first step with
/// v_x <= 1e-3 v0) and distance.
pub fn slide(p: &SlideToRest, s: &Setting) -> Measured {
    let (hx, hy) = (0.5, 0.25);
    let start = Instant::now();
    let mut w = world(s, Vector::new(0.0, -p.g));
    ground(&mut w, p.mu, 0.0);
    let (b, _) = w.insert(
        dynamic(0.0, hy, p.v0, 0.0),
        ColliderBuilder::cuboid(hx, hy).friction(p.mu),
    );
    let t_end = 1.5 * p.stop_time();
    let mut stop = f64::NAN;
    let mut pen = 0.0f64;
    let steps = (t_end / s.dt).ceil() as usize;
    for k in 1..=steps {
        w.step();
        let body = &w.bodies[b];
        pen = pen.max(-box_bottom(body, hx, hy));
        if stop.is_nan() && body.linvel().x <= 1e-3 * p.v0 {
            stop = k as f64 * s.dt;
        }
    }
    let distance = w.bodies[b].translation().x;
    Measured::new(start, pen)
        .with("stop time", stop)
        .with("stop distance", distance)
}

/// The incline at `theta`: the block released at rest for `t` seconds; returns its
/// displacement down the slope and its mean speed over the last second.
fn incline_run(theta: f64, mu: f64, g: f64, t: f64, s: &Setting) -> (f64, f64, f64) {
    let (hx, hy) = (0.5, 0.25);
    let mut w = world(s, Vector::new(g * theta.sin(), -g * theta.cos()));
    ground(&mut w, mu, 0.0);
    let (b, _) = w.insert(
        dynamic(0.0, hy, 0.0, 0.0),
        ColliderBuilder::cuboid(hx, hy).friction(mu),
    );
    let steps = (t / s.dt).ceil() as usize;
    let mut pen = 0.0f64;
    let mut x_late = 0.0;
    for k in 1..=steps {
        w.step();
        pen = pen.max(-box_bottom(&w.bodies[b], hx, hy));
        if (k as f64) * s.dt <= t - 1.0 {
            x_late = w.bodies[b].translation().x;
        }
    }
    let x = w.bodies[b].translation().x;
    (x, (x - x_late).abs(), pen)
}

/// The incline: the stick/slip threshold found on a sweep of [`problems::INCLINE_SWEEP`]
/// degrees about atan(mu) (slides: moved more than 1 cm in 2 s), the creep speed 2
/// degrees below it, and the acceleration 5 degrees above it.
pub fn incline(mu: f64, g: f64, s: &Setting) -> Measured {
    let start = Instant::now();
    let exact = Incline::threshold(mu);
    let mut pen = 0.0f64;
    let threshold = problems::sweep_threshold(exact, |theta| {
        let (x, _, p) = incline_run(theta, mu, g, 2.0, s);
        pen = pen.max(p);
        x > problems::SLIDE_DISTANCE
    });
    let (_, creep, p1) = incline_run(exact - 2f64.to_radians(), mu, g, 3.0, s);
    let steep = exact + 5f64.to_radians();
    let (x, _, p2) = incline_run(steep, mu, g, 1.0, s);
    Measured::new(start, pen.max(p1).max(p2))
        .with("threshold angle (deg)", threshold.to_degrees())
        .with("creep speed 2 deg below (m/s)", creep)
        .with("acceleration 5 deg above", 2.0 * x)
}

/// A disc of radius 0.1 dropped from h0 (its bottom's height): the first three apex
/// ratios and the time the bouncing ends (after the last step with
/// |v_y| >= [`problems::REST_SPEED`] v_impact).
pub fn bounce(p: &Bounce, s: &Setting) -> Measured {
    let r = 0.1;
    let start = Instant::now();
    let mut w = world(s, Vector::new(0.0, -p.g));
    ground(&mut w, 0.0, p.e);
    let (b, _) = w.insert(
        dynamic(0.0, p.h0 + r, 0.0, 0.0),
        ColliderBuilder::ball(r).restitution(p.e).friction(0.0),
    );
    let t_end = 1.5 * p.rest_time();
    let steps = (t_end / s.dt).ceil() as usize;
    let v_impact = (2.0 * p.g * p.h0).sqrt();
    let mut apexes = Vec::new();
    let mut pen = 0.0f64;
    let mut vy_prev = 0.0;
    let mut rest = 0.0;
    for k in 1..=steps {
        w.step();
        let body = &w.bodies[b];
        let y = body.translation().y - r;
        let vy = body.linvel().y;
        pen = pen.max(-y);
        if vy_prev > 0.0 && vy <= 0.0 {
            apexes.push(y);
        }
        if vy.abs() >= problems::REST_SPEED * v_impact {
            rest = k as f64 * s.dt;
        }
        vy_prev = vy;
    }
    let ratio = |k: usize| problems::apex_ratio(&apexes, p.h0, k);
    Measured::new(start, pen)
        .with("apex ratio h1/h0", ratio(0))
        .with("apex ratio h2/h1", ratio(1))
        .with("apex ratio h3/h2", ratio(2))
        .with("bouncing ends", rest)
}

/// Two discs of radius 0.5 (densities chosen for `m1`, `m2`), no gravity, head on:
/// the velocities after, and the momentum and energy errors relative to the exact.
pub fn two_discs(p: &TwoDiscs, s: &Setting) -> Measured {
    let r = 0.5;
    let area = std::f64::consts::PI * r * r;
    let start = Instant::now();
    let mut w = world(s, Vector::ZERO);
    let (a, _) = w.insert(
        dynamic(-1.0, 0.0, p.v1, 0.0),
        ColliderBuilder::ball(r)
            .density(p.m1 / area)
            .restitution(p.e)
            .friction(0.0),
    );
    let (b, _) = w.insert(
        dynamic(1.0, 0.0, p.v2, 0.0),
        ColliderBuilder::ball(r)
            .density(p.m2 / area)
            .restitution(p.e)
            .friction(0.0),
    );
    // closing from a 1.0 gap at v1 - v2, then as long again after the impact
    let t_end = 2.0 / (p.v1 - p.v2) + 0.5;
    let steps = (t_end / s.dt).ceil() as usize;
    let mut pen = 0.0f64;
    for _ in 0..steps {
        w.step();
        let d = (w.bodies[b].translation() - w.bodies[a].translation()).length();
        pen = pen.max(2.0 * r - d);
    }
    let (u1, u2) = (w.bodies[a].linvel().x, w.bodies[b].linvel().x);
    let (m1, m2) = (w.bodies[a].mass(), w.bodies[b].mass());
    let ke0 = 0.5 * (p.m1 * p.v1 * p.v1 + p.m2 * p.v2 * p.v2);
    let ke = 0.5 * (m1 * u1 * u1 + m2 * u2 * u2);
    Measured::new(start, pen)
        .with("velocity after, disc 1", u1)
        .with("velocity after, disc 2", u2)
        .with("momentum after", m1 * u1 + m2 * u2)
        .with("energy lost", ke0 - ke)
}

/// The box (w x h) on a plane tilted at [`problems::TILT_RATE`] from level (the
/// downhill side is +x), measured by [`problems::TiltWatch`] (rates: rapier's soft
/// contacts let the pivot creep and the box lean in proportion to the tilt, well
/// below its rates, long before the threshold).
pub fn tilting_box(p: &TiltingBox, g: f64, s: &Setting) -> Measured {
    let (hx, hy) = (0.5 * p.w, 0.5 * p.h);
    let start = Instant::now();
    let mut w = world(s, Vector::new(0.0, -g));
    ground(&mut w, p.mu, 0.0);
    let (b, _) = w.insert(
        dynamic(0.0, hy, 0.0, 0.0),
        ColliderBuilder::cuboid(hx, hy).friction(p.mu),
    );
    let mut pen = 0.0f64;
    let mut k = 0usize;
    let mut watch = problems::TiltWatch::new(p, s.dt);
    let outcome = loop {
        k += 1;
        let theta = problems::TILT_RATE * k as f64 * s.dt;
        w.gravity = Vector::new(g * theta.sin(), -g * theta.cos());
        w.step();
        let body = &w.bodies[b];
        pen = pen.max(-box_bottom(body, hx, hy));
        let angle = body.rotation().angle();
        let pivot = body.translation().x + hx * angle.cos() + hy * angle.sin() - hx;
        if let Some(outcome) = watch.step(theta, pivot, angle) {
            break outcome;
        }
    };
    watch.measured(Measured::new(start, pen), outcome)
}

/// A stack of `n` unit boxes resting on the ground for `t_end` seconds: the drift of
/// the top box (its height's change), its jitter (RMS speed over the last second), the
/// largest penetration between neighbours or into the ground, and the wall time.
pub fn stack(n: usize, t_end: f64, s: &Setting) -> super::StackPoint {
    let start = Instant::now();
    let mut w = world(s, Vector::new(0.0, -9.81));
    ground(&mut w, 0.5, 0.0);
    let handles: Vec<_> = (0..n)
        .map(|i| {
            w.insert(
                dynamic(0.0, 0.5 + i as f64, 0.0, 0.0),
                ColliderBuilder::cuboid(0.5, 0.5).friction(0.5),
            )
            .0
        })
        .collect();
    let steps = (t_end / s.dt).ceil() as usize;
    let last = (1.0 / s.dt).ceil() as usize;
    let mut sq = 0.0;
    let mut pen = 0.0f64;
    for k in 1..=steps {
        w.step();
        if k + last > steps {
            let v = w.bodies[handles[n - 1]].linvel();
            sq += v.length_squared();
        }
        let mut below = 0.0;
        for (i, h) in handles.iter().enumerate() {
            let bottom = box_bottom(&w.bodies[*h], 0.5, 0.5);
            if i == 0 {
                pen = pen.max(-bottom);
            } else {
                pen = pen.max(below - bottom);
            }
            below = 2.0 * w.bodies[*h].translation().y - bottom;
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let top = &w.bodies[handles[n - 1]];
    super::StackPoint {
        boxes: n,
        setting: s.name.to_string(),
        drift: top.translation().y - (n as f64 - 0.5),
        lateral: top.translation().x,
        jitter: (sq / last as f64).sqrt(),
        penetration: pen,
        wall_s: wall,
        step_s: wall / steps as f64,
    }
}
