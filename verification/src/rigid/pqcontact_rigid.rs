//! The comparison problems on pqcontact's rigid bodies (docs/method.md section 5.13),
//! each built from its shipped scene in scenes/rigid/ with only what a run changes
//! edited: the time step of the level, the end time, the history at every step; the
//! incline's slope (the plane's points and the block's position on it), the bar's
//! elements and the striking mass. Every run is `pqcontact run` on the shipped file
//! with those edits. The schemes are the shipped ones, the ones section 5.13
//! recommends: PQP Newmark with the contact-stabilised remedy for lasting contact
//! (slide, incline), Moreau-Jean with Newton's law for rigid impacts (bounce, two
//! discs), and for the rigid mass striking the elastic bar PQP Newmark with mass
//! redistribution on the bar's contact nodes (section 5.6; it leaves the rigid body's
//! node unchanged).

use super::problems::{self, Measured, BOUNCE, DISCS, G};
use super::StackPoint;
use crate::exact::rigid::{Incline, TiltOutcome, TiltingBox};
use pqcontact::error::{Error, Result};
use pqcontact::scene::Scene;
use pqcontact::time::stepper::Stepper;
use pqcontact::time::StepReport;
use std::time::Instant;

/// The shipped scenes the runs start from, by name in scenes/rigid/.
const SHIPPED: [(&str, &str); 7] = [
    (
        "slide_to_rest",
        include_str!("../../../scenes/rigid/slide_to_rest.toml"),
    ),
    (
        "incline",
        include_str!("../../../scenes/rigid/incline.toml"),
    ),
    ("bounce", include_str!("../../../scenes/rigid/bounce.toml")),
    (
        "two_discs",
        include_str!("../../../scenes/rigid/two_discs.toml"),
    ),
    (
        "mass_on_bar",
        include_str!("../../../scenes/rigid/mass_on_bar.toml"),
    ),
    (
        "tilting_box",
        include_str!("../../../scenes/rigid/tilting_box.toml"),
    ),
    ("stack", include_str!("../../../scenes/rigid/stack.toml")),
];

/// The time step of `level` for a scene shipped at `dt`: 4x coarser at level 0, the
/// shipped step at level 1, 4x finer at level 2.
pub fn level_dt(dt: f64, level: usize) -> f64 {
    dt * 4f64.powi(1 - level as i32)
}

/// A shipped scene's document, edited before it is built.
#[derive(Debug, Clone)]
pub struct Shipped {
    name: &'static str,
    /// The document's root table.
    doc: toml::Value,
}

/// Sets the value at `keys` under `v` (tables on the way created, array entries
/// must exist); false if the path does not lead there.
fn set_in(v: &mut toml::Value, keys: &[&str], value: toml::Value) -> bool {
    let Some((k, rest)) = keys.split_first() else {
        *v = value;
        return true;
    };
    let child = match (k.parse::<usize>(), v) {
        (Ok(i), toml::Value::Array(a)) => a.get_mut(i),
        (Err(_), toml::Value::Table(t)) => Some(
            t.entry(k.to_string())
                .or_insert_with(|| toml::Value::Table(Default::default())),
        ),
        _ => None,
    };
    child.is_some_and(|c| set_in(c, rest, value))
}

impl Shipped {
    /// scenes/rigid/`name`.toml.
    pub fn load(name: &str) -> Result<Self> {
        let (name, text) = SHIPPED
            .into_iter()
            .find(|s| s.0 == name)
            .ok_or_else(|| Error::Model(format!("no shipped rigid scene '{name}'")))?;
        let doc = text
            .parse::<toml::Table>()
            .map_err(|e| Error::SceneSyntax {
                file: Self::file_of(name),
                message: format!("{e}"),
            })?;
        Ok(Self {
            name,
            doc: toml::Value::Table(doc),
        })
    }

    fn file_of(name: &str) -> String {
        format!("scenes/rigid/{name}.toml")
    }

    /// The scene's file in the repository.
    pub fn file(&self) -> String {
        Self::file_of(self.name)
    }

    fn missing(&self, path: &str) -> Error {
        Error::Model(format!("{} has no {path}", self.file()))
    }

    /// The value at `path`: keys and array indices joined by dots (`time.dt`,
    /// `rigid_bodies.0.position.1`).
    pub fn get(&self, path: &str) -> Result<&toml::Value> {
        path.split('.')
            .try_fold(&self.doc, |v, k| match k.parse::<usize>() {
                Ok(i) => v.get(i),
                Err(_) => v.get(k),
            })
            .ok_or_else(|| self.missing(path))
    }

    /// The number at `path` (an integer or a float).
    pub fn number(&self, path: &str) -> Result<f64> {
        let v = self.get(path)?;
        v.as_float()
            .or_else(|| v.as_integer().map(|i| i as f64))
            .ok_or_else(|| Error::Model(format!("{} {path} is not a number", self.file())))
    }

    /// Sets `path` (as in [`Self::get`]; missing tables on the way are created, array
    /// entries must exist) to `value`.
    pub fn set(&mut self, path: &str, value: impl Into<toml::Value>) -> Result<&mut Self> {
        let keys: Vec<&str> = path.split('.').collect();
        if set_in(&mut self.doc, &keys, value.into()) {
            Ok(self)
        } else {
            Err(self.missing(path))
        }
    }

    /// The scene of the edited document.
    pub fn scene(&self) -> Result<Scene> {
        let text = toml::to_string(&self.doc).map_err(|e| Error::SceneSyntax {
            file: self.file(),
            message: format!("{e}"),
        })?;
        Scene::from_toml(&text, &self.file(), self.name)
    }

    /// Sets the time step of `level` (from the shipped one, [`level_dt`]) and the
    /// history at every step; returns the step.
    fn at_level(&mut self, level: usize) -> Result<f64> {
        let dt = level_dt(self.number("time.dt")?, level);
        self.set("time.dt", dt)?.set("output.every", 1i64)?;
        Ok(dt)
    }
}

/// A completed run's history in memory and its wall time.
struct Ran {
    history: pqcontact::History,
    wall_s: f64,
}

impl Ran {
    /// Runs the edited scene `s` to its end (an error if it failed).
    fn of(s: &Shipped) -> Result<Self> {
        let scene = s.scene()?;
        let start = Instant::now();
        let run = pqcontact::run(&scene);
        let wall_s = start.elapsed().as_secs_f64();
        match run.error {
            Some(e) => Err(e),
            None => Ok(Self {
                history: run.history,
                wall_s,
            }),
        }
    }

    fn column(&self, name: &str) -> Result<&[f64]> {
        self.history
            .numbers(name)
            .ok_or_else(|| Error::Model(format!("history has no column {name}")))
    }

    /// The last value of column `name`.
    fn last(&self, name: &str) -> Result<f64> {
        let c = self.column(name)?;
        c.last()
            .copied()
            .ok_or_else(|| Error::Model(format!("history column {name} is empty")))
    }

    /// The largest penetration, minus the most negative gap of any contact at any
    /// step (0 if none penetrated).
    fn penetration(&self) -> f64 {
        self.history
            .names()
            .iter()
            .filter(|n| n.ends_with(".gap"))
            .filter_map(|n| self.history.numbers(n))
            .flatten()
            .fold(0.0, |m: f64, g| m.max(-g))
    }

    fn measured(&self) -> Measured {
        Measured::timed(self.wall_s, self.penetration())
    }
}

/// What a level's run of a scene used, for the table: the scene file, the scheme
/// and the time step.
pub fn setting(scene: &str, level: usize) -> Result<String> {
    let s = Shipped::load(scene)?;
    let scheme = match s.get("time.method").ok().and_then(|m| m.as_str()) {
        Some("moreau_jean") => format!(
            "Moreau-Jean, e = {}",
            s.number("time.restitution").unwrap_or(0.0)
        ),
        _ => format!(
            "PQP Newmark, {}",
            s.get("contact_method.remedy")
                .ok()
                .and_then(|r| r.as_str())
                .unwrap_or("mass_redistribution")
        ),
    };
    if scene == "mass_on_bar" {
        let n = bar_elements(&s, level)?;
        return Ok(format!("{}, {scheme}, {n} elements, dt = h", s.file()));
    }
    let dt = level_dt(s.number("time.dt")?, level);
    Ok(format!("{}, {scheme}, dt = {dt:e}", s.file()))
}

/// The block sliding to rest (scenes/rigid/slide_to_rest.toml) at `level`: the stop
/// time is the end of the last step that moved it (after it, its position stays put
/// to round-off, 1e-13 m: contact-stabilised Newmark sticks it in the step where the
/// slip would reverse, docs/method.md 5.13), the distance its position then.
pub fn slide(level: usize) -> Result<Measured> {
    let mut s = Shipped::load("slide_to_rest")?;
    s.at_level(level)?;
    let run = Ran::of(&s)?;
    let (t, x) = (run.column("t")?, run.column("block.x")?);
    let (stop, distance) = (1..x.len())
        .find(|&k| (x[k] - x[k - 1]).abs() < 1e-13)
        .map_or((f64::NAN, f64::NAN), |k| (t[k - 1], x[k - 1] - x[0]));
    Ok(run
        .measured()
        .with("stop time", stop)
        .with("stop distance", distance))
}

/// One run of the block released at rest on the plane at `theta` (rad) below level
/// for `t_end` seconds.
#[derive(Debug, Clone, Copy)]
pub struct InclineRun {
    /// Distance moved along the plane.
    pub distance: f64,
    /// Mean speed over the last second (the creep measure of every engine).
    pub late_speed: f64,
    /// The largest |v| of any step.
    pub peak_speed: f64,
    pub penetration: f64,
    pub wall_s: f64,
}

/// scenes/rigid/incline.toml with the plane through the origin sloping down at
/// `theta` (its points' x kept, y = -x tan theta) and the disc's centre on its
/// normal at the radius, run for `t_end` at `level`.
pub fn incline_run(theta: f64, t_end: f64, level: usize) -> Result<InclineRun> {
    let mut s = Shipped::load("incline")?;
    s.at_level(level)?;
    let r = s.number("rigid_bodies.0.shape.radius")?;
    let (sin, cos) = theta.sin_cos();
    let points: Vec<toml::Value> = (0..2)
        .map(|i| {
            let x = s.number(&format!("rigid_surfaces.0.points.{i}.0"))?;
            Ok(toml::Value::from(vec![x, -x * theta.tan()]))
        })
        .collect::<Result<_>>()?;
    s.set("rigid_surfaces.0.points", points)?
        .set("rigid_bodies.0.position", vec![r * sin, r * cos])?
        .set("time.t_end", t_end)?;
    let run = Ran::of(&s)?;
    let (t, x, y) = (
        run.column("t")?,
        run.column("block.x")?,
        run.column("block.y")?,
    );
    let along = |k: usize| (x[k] - x[0]).hypot(y[k] - y[0]);
    let n = t.len() - 1;
    let late = (0..=n).rfind(|&k| t[k] <= t_end - 1.0 + 1e-9).unwrap_or(0);
    let (vx, vy) = (run.column("block.vx")?, run.column("block.vy")?);
    let peak_speed = vx
        .iter()
        .zip(vy)
        .map(|(a, b)| a.hypot(*b))
        .fold(0.0, f64::max);
    Ok(InclineRun {
        distance: along(n),
        late_speed: (along(n) - along(late)).abs() / (t[n] - t[late]),
        peak_speed,
        penetration: run.penetration(),
        wall_s: run.wall_s,
    })
}

/// The incline as for the other engines: the threshold on the sweep
/// [`problems::INCLINE_SWEEP`] (slides: moved more than [`problems::SLIDE_DISTANCE`]
/// in 2 s), the creep 2 deg below it, the acceleration 5 deg above it from the
/// distance in 1 s (gravity acts at once on a rigid body: no ramp).
pub fn incline(level: usize) -> Result<Measured> {
    let mu = Shipped::load("incline")?.number("rigid_contacts.0.friction")?;
    let exact = Incline::threshold(mu);
    let (mut pen, mut wall) = (0.0f64, 0.0);
    let mut failure = None;
    let threshold =
        problems::sweep_threshold(exact, |theta| match incline_run(theta, 2.0, level) {
            Ok(r) => {
                pen = pen.max(r.penetration);
                wall += r.wall_s;
                r.distance > problems::SLIDE_DISTANCE
            }
            Err(e) => {
                failure.get_or_insert(e);
                false
            }
        });
    if let Some(e) = failure {
        return Err(e);
    }
    let below = incline_run(exact - 2f64.to_radians(), 3.0, level)?;
    let above = incline_run(exact + 5f64.to_radians(), 1.0, level)?;
    Ok(Measured::timed(
        wall + below.wall_s + above.wall_s,
        pen.max(below.penetration).max(above.penetration),
    )
    .with("threshold angle (deg)", threshold.to_degrees())
    .with("creep speed 2 deg below (m/s)", below.late_speed)
    .with("acceleration 5 deg above", 2.0 * above.distance))
}

/// The disc bouncing (scenes/rigid/bounce.toml, Moreau-Jean with Newton's law) at
/// `level` for 1.5 times the exact bouncing time: the first three apex ratios (an
/// apex is a step whose height is above the previous one's and not below the
/// next's) and the time the bouncing ends (after the last step with
/// |v_y| >= [`problems::REST_SPEED`] times the first impact speed), as measured in
/// rapier.
pub fn bounce(level: usize) -> Result<Measured> {
    let mut s = Shipped::load("bounce")?;
    s.at_level(level)?;
    s.set("time.t_end", 1.5 * BOUNCE.rest_time())?;
    let r = s.number("rigid_bodies.0.shape.radius")?;
    let run = Ran::of(&s)?;
    let (t, y, vy) = (
        run.column("t")?,
        run.column("disc.y")?,
        run.column("disc.vy")?,
    );
    let apexes: Vec<f64> = (1..y.len() - 1)
        .filter(|&i| y[i] > y[i - 1] && y[i] >= y[i + 1])
        .map(|i| y[i] - r)
        .collect();
    let v_impact = (2.0 * BOUNCE.g * BOUNCE.h0).sqrt();
    let rest = (0..t.len())
        .rfind(|&k| vy[k].abs() >= problems::REST_SPEED * v_impact)
        .map_or(0.0, |k| t[k]);
    let ratio = |k: usize| problems::apex_ratio(&apexes, BOUNCE.h0, k);
    Ok(run
        .measured()
        .with("apex ratio h1/h0", ratio(0))
        .with("apex ratio h2/h1", ratio(1))
        .with("apex ratio h3/h2", ratio(2))
        .with("bouncing ends", rest))
}

/// The two discs (scenes/rigid/two_discs.toml, Moreau-Jean with Newton's law) at
/// `level`: the velocities at the end, the momentum then and the kinetic energy lost.
pub fn two_discs(level: usize) -> Result<Measured> {
    let mut s = Shipped::load("two_discs")?;
    s.at_level(level)?;
    let (m1, m2) = (
        s.number("rigid_bodies.0.mass")?,
        s.number("rigid_bodies.1.mass")?,
    );
    let run = Ran::of(&s)?;
    let (u1, u2) = (run.last("left.vx")?, run.last("right.vx")?);
    let ke0 = 0.5 * (m1 * DISCS.v1 * DISCS.v1 + m2 * DISCS.v2 * DISCS.v2);
    let ke = 0.5 * (m1 * u1 * u1 + m2 * u2 * u2);
    Ok(run
        .measured()
        .with("velocity after, disc 1", u1)
        .with("velocity after, disc 2", u2)
        .with("momentum after", m1 * u1 + m2 * u2)
        .with("energy lost", ke0 - ke))
}

/// The bar's elements at `level`: the shipped count halved at level 0, doubled at
/// level 2.
fn bar_elements(s: &Shipped, level: usize) -> Result<usize> {
    let n = s.number("blocks.0.ny")?;
    Ok((n * 2f64.powi(level as i32 - 1)).round() as usize)
}

/// The bar's elements at each level (from scenes/rigid/mass_on_bar.toml).
pub fn bar_levels() -> Result<[usize; 3]> {
    let s = Shipped::load("mass_on_bar")?;
    Ok([
        bar_elements(&s, 0)?,
        bar_elements(&s, 1)?,
        bar_elements(&s, 2)?,
    ])
}

/// A contact force below this share of the exact peak is round-off, not contact
/// (the bar's duration, [`mass_on_bar`]). At M/m = 2 and 100 elements the step after
/// the release carried 1.4e-18 per unit speed on one node (6e-19 of the peak) in
/// 3 of 21 runs with v0 moved by -10..10 ulp and none in the other 18: counted as
/// force, it moved the end by a step whichever way round-off fell. At M/m = 0.5
/// and 100 elements forces of 3e-18..1e-17 per unit speed after the release at
/// 2.49 moved its end to 2.52 (+1.5 dt instead of -1.5 dt). The smallest force of
/// a real contact step is 4e-4 of the peak (M/m = 2, 50 elements).
const ROUND_OFF_FORCE: f64 = 1e-12;

/// The rigid box striking the elastic Q4 bar (scenes/rigid/mass_on_bar.toml: unit
/// bar, rho A L = 1, c = 1, fixed far end, impact at v0 = 0.01) with mass `ratio`
/// rho A L, the bar in the level's `elements` (dt = h, Courant 1) until 0.5 after
/// the exact separation. The problem is linear in v0, so forces and velocities are
/// reported per unit impact speed, against [`problems::mass_on_bar`] (v0 = 1): the
/// contact duration (the last step that carries force above `ROUND_OFF_FORCE`, 1e-12
/// of the exact peak: near the release the FE bar's dispersed force crosses zero,
/// and a one-step opening there is not the end of the impact), the mass's velocity
/// toward the bar after, the peak force, and the force history's RMS error over the exact contact
/// relative to the exact peak.
pub fn mass_on_bar(ratio: f64, level: usize) -> Result<Measured> {
    let mut s = Shipped::load("mass_on_bar")?;
    let elements = bar_elements(&s, level)?;
    let exact = problems::mass_on_bar(ratio);
    let bar_mass = s.number("materials.0.density")?
        * s.number("blocks.0.size.0")?
        * s.number("blocks.0.size.1")?;
    let v0 = -s.number("rigid_bodies.0.velocity.1")?;
    s.set("rigid_bodies.0.mass", ratio * bar_mass)?
        .set("blocks.0.ny", elements as i64)?
        .set("time.dt", 1.0 / elements as f64)?
        .set("time.t_end", exact.duration() + 0.5)?
        .set("output.every", 1i64)?;
    let run = Ran::of(&s)?;
    let t = run.column("t")?;
    let (f0, f1) = (
        run.column("impact.mass.v0.normal_force")?,
        run.column("impact.mass.v1.normal_force")?,
    );
    let peak_exact = problems::peak_force(&exact);
    let (mut duration, mut peak) = (f64::NAN, 0.0f64);
    let (mut sq, mut n) = (0.0, 0usize);
    for ((&t, &a), &b) in t.iter().zip(f0).zip(f1).skip(1) {
        // p_n is negative in compression
        let force = -(a + b) / v0;
        if force > ROUND_OFF_FORCE * peak_exact {
            duration = t;
            peak = peak.max(force);
        }
        if t <= exact.duration() {
            sq += (force - exact.force(t)).powi(2);
            n += 1;
        }
    }
    Ok(run
        .measured()
        .with("contact duration", duration)
        .with("mass velocity after", -run.last("mass.vy")? / v0)
        .with("peak force", peak)
        .with(
            "force history RMS error / peak",
            (sq / n.max(1) as f64).sqrt() / peak_exact,
        ))
}

/// The time steps of the three levels of the shipped scene `name`.
pub fn level_dts(name: &str) -> Result<[f64; 3]> {
    let dt = Shipped::load(name)?.number("time.dt")?;
    Ok([0, 1, 2].map(|l| level_dt(dt, l)))
}

/// The centroid position, angle and velocities of rigid body `body` (its index in
/// the model) in `sim`'s state, as the history reports them.
fn body_values(sim: &dyn Stepper, body: usize) -> [f64; 6] {
    let (model, state) = (sim.model(), sim.state());
    let b = &model.rigid_bodies[body];
    let slot = |x: &[f64], c: usize| model.dofs.dof(b.node, c).map_or(0.0, |d| x[d]);
    let (u, v) = (
        [0, 1, 2].map(|c| slot(&state.u, c)),
        [0, 1, 2].map(|c| slot(&state.v, c)),
    );
    b.values(model.nodes[b.node].position, u, v)
}

/// The largest penetration of a step, minus its most negative gap (0 if none).
fn penetration(r: &StepReport) -> f64 {
    r.contacts.iter().map(|c| -c.gap).fold(0.0, f64::max)
}

/// The load of the tilting plane (scenes/rigid/tilting_box.toml): the horizontal push
/// m g tan(theta) on level ground with theta = [`problems::TILT_RATE`] t, sampled
/// every 0.1 s to `t_end` as a table. With the weight m g it is the resultant of the
/// plane tilted at theta in the plane's frame, larger by 1 / cos(theta), which moves
/// neither threshold (tan(theta) = mu or w / H).
fn tilting_push(mass: f64, t_end: f64) -> toml::Value {
    let n = (t_end / 0.1).ceil() as usize;
    let t: Vec<f64> = (0..=n).map(|k| k as f64 * 0.1).collect();
    let f = t.iter().map(|t| mass * G * (problems::TILT_RATE * t).tan());
    let mut table = toml::Table::new();
    table.insert("kind".into(), "table".into());
    table.insert("t".into(), t.to_vec().into());
    table.insert("value".into(), f.collect::<Vec<_>>().into());
    toml::Value::Table(table)
}

/// The box `b` (w x H, mass 1) on the tilting plane, from scenes/rigid/tilting_box.toml
/// (contact-stabilised PQP Newmark, the reaction-form LCP of its two corners,
/// docs/method.md 5.13) at `level`'s time step, under `tilting_push`, measured as
/// rapier's by [`problems::TiltWatch`]: the pivot is the downhill (+x) lower corner,
/// its displacement x_c + (w cos a + H sin a) / 2 - w / 2 for the centroid x_c and
/// the angle a. The run stops at the outcome (or at theta = 1.2 rad, a slide).
pub fn tilting_box(b: &TiltingBox, level: usize) -> Result<Measured> {
    let mut s = Shipped::load("tilting_box")?;
    let dt = s.at_level(level)?;
    let t_end = 1.2 / problems::TILT_RATE;
    let mass = s.number("rigid_bodies.0.mass")?;
    s.set("time.t_end", t_end)?
        .set("rigid_bodies.0.shape.width", b.w)?
        .set("rigid_bodies.0.shape.height", b.h)?
        .set("rigid_bodies.0.position.1", 0.5 * b.h)?
        .set("rigid_contacts.0.friction", b.mu)?
        .set("loads.0.force", tilting_push(mass, t_end))?;
    let scene = s.scene()?;
    let start = Instant::now();
    let mut sim = scene.stepper()?;
    let (mut pen, mut watch) = (0.0f64, problems::TiltWatch::new(b, dt));
    let mut outcome = TiltOutcome::Slide;
    for _ in 0..scene.steps() {
        let r = sim.step()?;
        pen = pen.max(penetration(&r));
        let [x, _, a, ..] = body_values(sim.as_ref(), 0);
        let pivot = x + 0.5 * (b.w * a.cos() + b.h * a.sin()) - 0.5 * b.w;
        if let Some(o) = watch.step(problems::TILT_RATE * r.t, pivot, a) {
            outcome = o;
            break;
        }
    }
    Ok(watch.measured(Measured::timed(start.elapsed().as_secs_f64(), pen), outcome))
}

/// The widths of the stack of `n` boxes: 0.4 m at the bottom, narrowing by
/// min(0.04, 0.2 / n) per box (the shipped stack's 0.04 for n <= 5, the top box at
/// least 0.2 m wide), so that no corner meets a corner (docs/method.md 5.13).
pub fn stack_widths(n: usize) -> Vec<f64> {
    let step = f64::min(0.04, 0.2 / n as f64);
    (0..n).map(|i| 0.4 - step * i as f64).collect()
}

/// The stack of scenes/rigid/stack.toml made `n` boxes high ([`stack_widths`], each
/// 0.1 m high, density 1000, friction 0.5, every box on the one below by
/// `[[body_contacts]]`), at time step `dt` to `t_end`.
pub fn stack_scene(n: usize, dt: f64, t_end: f64) -> Result<Scene> {
    let mut s = Shipped::load("stack")?;
    let body = s.get("rigid_bodies.0")?.clone();
    let contact = s.get("body_contacts.0")?.clone();
    let name = |i: usize| format!("box{i}");
    let mut bodies = Vec::with_capacity(n);
    for (i, w) in stack_widths(n).into_iter().enumerate() {
        let mut b = body.clone();
        set_in(&mut b, &["name"], name(i).into());
        set_in(&mut b, &["shape", "width"], w.into());
        set_in(&mut b, &["position", "1"], (0.05 + 0.1 * i as f64).into());
        bodies.push(b);
    }
    let contacts: Vec<toml::Value> = (1..n)
        .map(|i| {
            let mut c = contact.clone();
            set_in(&mut c, &["name"], format!("on{i}").into());
            set_in(&mut c, &["bodies"], vec![name(i - 1), name(i)].into());
            c
        })
        .collect();
    s.set("time.dt", dt)?
        .set("time.t_end", t_end)?
        .set("rigid_bodies", bodies)?
        .set("body_contacts", contacts)?
        .set("output.probes", Vec::<String>::new())?;
    s.scene()
}

/// A stack run: the measures of [`StackPoint`] (as rapier's stack defines them) and
/// the largest error of the floor's total normal reaction against the weight N m g,
/// relative to it, over the steps after the first.
#[derive(Debug, Clone)]
pub struct StackRun {
    pub point: StackPoint,
    pub floor_load_error: f64,
}

/// The stack of `n` boxes ([`stack_scene`]) at `level`'s time step (from the shipped
/// 1e-3, [`level_dt`]) held `t_end` seconds: the top box's height change and its x
/// at the end, its RMS speed over the last second, the largest penetration, the wall
/// time (stepping only) and per step.
pub fn stack(n: usize, t_end: f64, level: usize) -> Result<StackRun> {
    let dt = level_dt(Shipped::load("stack")?.number("time.dt")?, level);
    let scene = stack_scene(n, dt, t_end)?;
    let weight: f64 = (stack_widths(n).iter()).map(|w| 1000.0 * w * 0.1 * G).sum();
    let floor: Vec<usize> = (scene.model.contacts.iter().enumerate())
        .filter(|(_, c)| c.name.starts_with("floor."))
        .map(|(k, _)| k)
        .collect();
    let mut sim = scene.stepper()?;
    let [_, y0, ..] = body_values(sim.as_ref(), n - 1);
    let steps = scene.steps();
    let last = (1.0 / dt).ceil() as usize;
    let (mut sq, mut pen, mut floor_load_error) = (0.0, 0.0f64, 0.0f64);
    let start = Instant::now();
    for k in 1..=steps {
        let r = sim.step()?;
        pen = pen.max(penetration(&r));
        let carried: f64 = floor.iter().map(|&k| -r.contacts[k].normal_force).sum();
        floor_load_error = floor_load_error.max((carried - weight).abs() / weight);
        if k + last > steps {
            let [_, _, _, vx, vy, _] = body_values(sim.as_ref(), n - 1);
            sq += vx * vx + vy * vy;
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    let [x, y, ..] = body_values(sim.as_ref(), n - 1);
    Ok(StackRun {
        point: StackPoint {
            boxes: n,
            setting: setting("stack", level)?,
            drift: y - y0,
            lateral: x,
            jitter: (sq / last.min(steps) as f64).sqrt(),
            penetration: pen,
            wall_s,
            step_s: wall_s / steps as f64,
        },
        floor_load_error,
    })
}
