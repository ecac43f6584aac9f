//! The problem instances of the rigid comparison, shared by both engines, and what a
//! run of one measures.

use crate::exact::rigid::{
    Bounce, FarEnd, MassOnBar, SlideToRest, TiltOutcome, TiltingBox, TwoDiscs,
};
use std::time::Instant;

/// Gravity.
pub const G: f64 = 9.81;
/// The block sliding to rest: v0 = 2 m/s, mu = 0.3 (stops at 0.680 s after 0.680 m).
pub const SLIDE: SlideToRest = SlideToRest {
    v0: 2.0,
    mu: 0.3,
    g: G,
};
/// The incline's friction (threshold atan 0.5 = 26.565 deg).
pub const INCLINE_MU: f64 = 0.5;
/// Offsets (deg) from the exact threshold swept for the stick/slip angle: its
/// resolution is 0.25 deg, and an exact engine finds the threshold itself (the
/// midpoint of -0.125 and 0.125).
pub const INCLINE_SWEEP: [f64; 10] = [
    -1.125, -0.875, -0.625, -0.375, -0.125, 0.125, 0.375, 0.625, 0.875, 1.125,
];
/// A block that moved more than this (m) in 2 s slides: 0.125 deg above the threshold
/// the exact motion is 2.1 cm.
pub const SLIDE_DISTANCE: f64 = 0.01;
/// The bouncing disc: h0 = 1 m, e = 0.8.
pub const BOUNCE: Bounce = Bounce {
    h0: 1.0,
    e: 0.8,
    g: G,
};
/// The discs: m1 = 1 at 2 m/s against m2 = 3 at -1 m/s, e = 0.6.
pub const DISCS: TwoDiscs = TwoDiscs {
    m1: 1.0,
    m2: 3.0,
    v1: 2.0,
    v2: -1.0,
    e: 0.6,
};
/// The tilting boxes: w / h = 0.5 with mu = 0.3 (slides at 16.7 deg) and mu = 0.8
/// (tips at 26.6 deg).
pub const TILTS: [TiltingBox; 2] = [
    TiltingBox {
        w: 1.0,
        h: 2.0,
        mu: 0.3,
    },
    TiltingBox {
        w: 1.0,
        h: 2.0,
        mu: 0.8,
    },
];
/// The plane's tilting rate (rad/s): slow against the box's rocking and sliding.
pub const TILT_RATE: f64 = 0.02;
/// The pivot's slip rate (m/s) that marks a box's first motion: an exact sliding box
/// reaches it 0.031 s (0.035 deg) after the threshold, its acceleration growing as
/// g (cos + mu sin) theta' t.
pub const FIRST_SLIP: f64 = 1e-4;
/// The turn rate (rad/s) that marks a box's first tipping motion.
pub const FIRST_TURN: f64 = 1e-3;
/// The bouncing has ended after the last step with |v_y| at least this fraction of
/// the first impact speed: exactly, at impact k with e^(k - 1) >= this > e^k.
pub const REST_SPEED: f64 = 1e-3;
/// Mass ratios M / (rho A L) of the rigid mass striking the bar (unit bar: L = c = 1,
/// rho A = 1, fixed far end, v0 = 1).
pub const BAR_RATIOS: [f64; 3] = [0.5, 2.0, 10.0];

/// The exact solution of the mass striking the fixed-end unit bar at mass ratio `ratio`.
pub fn mass_on_bar(ratio: f64) -> MassOnBar {
    MassOnBar::new(ratio, 1.0, 1.0, 1.0, 1.0, FarEnd::Fixed)
}

/// The exact value of each quantity a scene reports, in the order the runs give them.
pub fn exact(scene: &str) -> Vec<(String, f64)> {
    let q = |name: &str, v: f64| (name.to_string(), v);
    match scene {
        "slide to rest" => vec![
            q("stop time", SLIDE.stop_time()),
            q("stop distance", SLIDE.stop_distance()),
        ],
        "incline" => vec![
            q(
                "threshold angle (deg)",
                crate::exact::rigid::Incline::threshold(INCLINE_MU).to_degrees(),
            ),
            q("creep speed 2 deg below (m/s)", 0.0),
            q(
                "acceleration 5 deg above",
                crate::exact::rigid::Incline {
                    theta: INCLINE_MU.atan() + 5f64.to_radians(),
                    mu: INCLINE_MU,
                    g: G,
                }
                .acceleration(),
            ),
        ],
        "bounce" => vec![
            q("apex ratio h1/h0", BOUNCE.e * BOUNCE.e),
            q("apex ratio h2/h1", BOUNCE.e * BOUNCE.e),
            q("apex ratio h3/h2", BOUNCE.e * BOUNCE.e),
            q("bouncing ends", BOUNCE.impact_time(last_bounce())),
        ],
        "two discs" => {
            let (u1, u2) = DISCS.after();
            vec![
                q("velocity after, disc 1", u1),
                q("velocity after, disc 2", u2),
                q("momentum after", DISCS.m1 * DISCS.v1 + DISCS.m2 * DISCS.v2),
                q("energy lost", DISCS.energy_loss()),
            ]
        }
        s if s.starts_with("tilting box") => {
            let b = tilt_of(s);
            vec![
                q("outcome (0 slide, 1 tip)", outcome_value(b.outcome())),
                q("first motion angle (deg)", b.threshold().to_degrees()),
                q("pivot pre-slip at 0.9 threshold (m)", 0.0),
            ]
        }
        s if s.starts_with("mass on bar") => {
            let m = mass_on_bar(bar_ratio_of(s));
            vec![
                q("contact duration", m.duration()),
                q("mass velocity after", m.velocity_after()),
                q("peak force", peak_force(&m)),
                q("force history RMS error / peak", 0.0),
            ]
        }
        _ => Vec::new(),
    }
}

/// The impact at which the bouncing disc's rebound speed e^k v_impact first falls
/// below [`REST_SPEED`] v_impact.
pub fn last_bounce() -> u32 {
    (1..)
        .find(|&k| BOUNCE.e.powi(k) < REST_SPEED)
        .expect("e < 1") as u32
}

/// The `k`-th apex ratio (k = 0: h1 / h0) of the apex heights `apexes` measured in a
/// run of the bounce from `h0` (0 if the run has no apex k, NaN if it has none
/// before it).
pub fn apex_ratio(apexes: &[f64], h0: f64, k: usize) -> f64 {
    let prev = if k == 0 {
        h0
    } else {
        apexes.get(k - 1).copied().unwrap_or(f64::NAN)
    };
    apexes.get(k).copied().unwrap_or(0.0) / prev
}

/// The scene name of a tilting box.
pub fn tilt_name(b: &TiltingBox) -> String {
    format!("tilting box mu = {}", b.mu)
}

fn tilt_of(scene: &str) -> TiltingBox {
    *TILTS
        .iter()
        .find(|b| tilt_name(b) == scene)
        .expect("a tilting box scene")
}

/// The scene name of a mass on the bar.
pub fn bar_name(ratio: f64) -> String {
    format!("mass on bar M/m = {ratio}")
}

fn bar_ratio_of(scene: &str) -> f64 {
    *BAR_RATIOS
        .iter()
        .find(|r| bar_name(**r) == scene)
        .expect("a mass-on-bar scene")
}

/// The largest contact force of the exact solution (sampled at 1e5 points and at the
/// round trips' ends, where it jumps).
pub fn peak_force(m: &MassOnBar) -> f64 {
    let n = 100_000;
    (0..=n)
        .map(|i| m.force(m.duration() * i as f64 / n as f64))
        .fold(0.0, f64::max)
}

/// Slide = 0, tip = 1 (a table's number).
pub fn outcome_value(o: TiltOutcome) -> f64 {
    match o {
        TiltOutcome::Slide => 0.0,
        TiltOutcome::Tip => 1.0,
    }
}

/// The stick/slip threshold on the sweep [`INCLINE_SWEEP`] about `exact` (rad): the
/// midpoint between the steepest angle that stuck and the gentlest that slid (the
/// sweep's ends if all slid or all stuck).
pub fn sweep_threshold(exact: f64, mut slides: impl FnMut(f64) -> bool) -> f64 {
    let angles: Vec<f64> = INCLINE_SWEEP
        .iter()
        .map(|d| exact + d.to_radians())
        .collect();
    match angles.iter().position(|&a| slides(a)) {
        Some(0) => angles[0],
        Some(i) => 0.5 * (angles[i - 1] + angles[i]),
        None => angles[angles.len() - 1],
    }
}

/// The tilting box's measurement, step by step, the same for every engine: it slid if
/// its downhill bottom corner (the tipping pivot) moved 1 cm along the plane before
/// the box turned 0.02 rad, else it tipped (and slid if neither by 1.2 rad of tilt);
/// the first motion angle is the plane's when the pivot first slid at [`FIRST_SLIP`]
/// or the box first turned at [`FIRST_TURN`]; the pre-slip is the pivot's
/// displacement at 0.9 times the exact threshold.
#[derive(Debug, Clone)]
pub struct TiltWatch {
    threshold: f64,
    dt: f64,
    pivot_prev: f64,
    angle_prev: f64,
    first: f64,
    pre_slip: f64,
}

impl TiltWatch {
    /// Watches the box `b` stepped at `dt`.
    pub fn new(b: &TiltingBox, dt: f64) -> Self {
        Self {
            threshold: b.threshold(),
            dt,
            pivot_prev: 0.0,
            angle_prev: 0.0,
            first: f64::NAN,
            pre_slip: f64::NAN,
        }
    }

    /// After a step that ended at the plane's angle `theta` with the pivot displaced
    /// by `pivot` along the plane and the box turned by `angle`: the outcome, once
    /// it is decided.
    pub fn step(&mut self, theta: f64, pivot: f64, angle: f64) -> Option<TiltOutcome> {
        let slip_rate = (pivot - self.pivot_prev).abs() / self.dt;
        let turn_rate = (angle - self.angle_prev).abs() / self.dt;
        (self.pivot_prev, self.angle_prev) = (pivot, angle);
        if self.first.is_nan() && (slip_rate > FIRST_SLIP || turn_rate > FIRST_TURN) {
            self.first = theta;
        }
        if self.pre_slip.is_nan() && theta >= 0.9 * self.threshold {
            self.pre_slip = pivot.abs();
        }
        if angle.abs() > 0.02 {
            Some(TiltOutcome::Tip)
        } else if pivot.abs() > 0.01 || theta > 1.2 {
            Some(TiltOutcome::Slide)
        } else {
            None
        }
    }

    /// `m` with the outcome, the first motion angle and the pre-slip.
    pub fn measured(&self, m: Measured, outcome: TiltOutcome) -> Measured {
        m.with("outcome (0 slide, 1 tip)", outcome_value(outcome))
            .with("first motion angle (deg)", self.first.to_degrees())
            .with("pivot pre-slip at 0.9 threshold (m)", self.pre_slip)
    }
}

/// What one run measured: named values, the largest penetration and the wall time.
#[derive(Debug, Clone)]
pub struct Measured {
    pub values: Vec<(String, f64)>,
    pub penetration: f64,
    pub wall_s: f64,
}

impl Measured {
    /// Starts a record; the wall time is the time since `start`.
    pub fn new(start: Instant, penetration: f64) -> Self {
        Self {
            values: Vec::new(),
            penetration,
            wall_s: start.elapsed().as_secs_f64(),
        }
    }

    /// A record of a run that took `wall_s` seconds.
    pub fn timed(wall_s: f64, penetration: f64) -> Self {
        Self {
            values: Vec::new(),
            penetration,
            wall_s,
        }
    }

    /// Adds quantity `name`.
    pub fn with(mut self, name: &str, value: f64) -> Self {
        self.values.push((name.to_string(), value));
        self
    }

    /// The value of quantity `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values.iter().find(|v| v.0 == name).map(|v| v.1)
    }
}
