//! Exact solutions of the rigid-body comparison problems (issue 14, item 2): a block
//! sliding to rest, a block on an incline, a disc bouncing with restitution, two discs
//! colliding, a box on a slowly tilting plane, and a rigid mass striking an elastic bar
//! (solved by characteristics, docs/method.md section 6's wave picture with a rigid
//! striker in place of the second bar).

/// A block sliding on a horizontal plane with Coulomb friction mu from speed `v0`:
/// the deceleration is mu g, so it stops at `v0 / (mu g)` after `v0^2 / (2 mu g)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlideToRest {
    pub v0: f64,
    pub mu: f64,
    pub g: f64,
}

impl SlideToRest {
    /// The time to rest v0 / (mu g).
    pub fn stop_time(&self) -> f64 {
        self.v0 / (self.mu * self.g)
    }

    /// The sliding distance v0^2 / (2 mu g).
    pub fn stop_distance(&self) -> f64 {
        self.v0 * self.v0 / (2.0 * self.mu * self.g)
    }

    /// The position along the plane at time `t` (at rest after the stop time).
    pub fn position(&self, t: f64) -> f64 {
        let t = t.clamp(0.0, self.stop_time());
        self.v0 * t - 0.5 * self.mu * self.g * t * t
    }
}

/// A block released at rest on a plane inclined at `theta` (rad), friction mu.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Incline {
    pub theta: f64,
    pub mu: f64,
    pub g: f64,
}

impl Incline {
    /// The steepest angle at which the block sticks: tan(theta*) = mu.
    pub fn threshold(mu: f64) -> f64 {
        mu.atan()
    }

    /// Whether the block sticks: tan(theta) <= mu (the friction cone holds the
    /// weight's tangential part).
    pub fn sticks(&self) -> bool {
        self.theta.tan() <= self.mu
    }

    /// The acceleration down the slope: 0 when it sticks, else
    /// g (sin theta - mu cos theta).
    pub fn acceleration(&self) -> f64 {
        if self.sticks() {
            0.0
        } else {
            self.g * (self.theta.sin() - self.mu * self.theta.cos())
        }
    }
}

/// A disc (or any body) dropped from rest at height `h0` above its first contact,
/// bouncing with Newton's restitution `e` < 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounce {
    pub h0: f64,
    pub e: f64,
    pub g: f64,
}

impl Bounce {
    /// The apex height after the k-th impact, e^(2k) h0.
    pub fn apex(&self, k: u32) -> f64 {
        self.h0 * self.e.powi(2 * k as i32)
    }

    /// The time of the k-th impact (k >= 1): the fall t0 = sqrt(2 h0 / g), then
    /// flights of 2 e^j t0 for j = 1 .. k-1.
    pub fn impact_time(&self, k: u32) -> f64 {
        let t0 = (2.0 * self.h0 / self.g).sqrt();
        let e = self.e;
        let flights: f64 = (1..k).map(|j| 2.0 * t0 * e.powi(j as i32)).sum();
        t0 + flights
    }

    /// When the bouncing ends (infinitely many impacts in finite time):
    /// sqrt(2 h0 / g) (1 + e) / (1 - e).
    pub fn rest_time(&self) -> f64 {
        (2.0 * self.h0 / self.g).sqrt() * (1.0 + self.e) / (1.0 - self.e)
    }
}

/// Two discs in a head-on (central) collision along the line of centres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoDiscs {
    pub m1: f64,
    pub m2: f64,
    pub v1: f64,
    pub v2: f64,
    pub e: f64,
}

impl TwoDiscs {
    /// The velocities after impact: momentum conserved and the relative normal
    /// velocity reversed and scaled by e (Newton's law).
    pub fn after(&self) -> (f64, f64) {
        let (m1, m2, v1, v2, e) = (self.m1, self.m2, self.v1, self.v2, self.e);
        let p = m1 * v1 + m2 * v2;
        let u1 = (p + m2 * e * (v2 - v1)) / (m1 + m2);
        let u2 = (p + m1 * e * (v1 - v2)) / (m1 + m2);
        (u1, u2)
    }

    /// The kinetic energy lost, (1 - e^2) m1 m2 (v1 - v2)^2 / (2 (m1 + m2)).
    pub fn energy_loss(&self) -> f64 {
        let dv = self.v1 - self.v2;
        (1.0 - self.e * self.e) * self.m1 * self.m2 * dv * dv / (2.0 * (self.m1 + self.m2))
    }
}

/// What a box of width `w` and height `h` on a plane tilted slowly from level does first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TiltOutcome {
    Slide,
    Tip,
}

/// A box (uniform, width `w`, height `h`) on a plane tilted quasi-statically from
/// level, friction mu: it slides when tan(theta) reaches mu, tips when the weight's line
/// leaves the base, tan(theta) = w / h; whichever comes first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltingBox {
    pub w: f64,
    pub h: f64,
    pub mu: f64,
}

impl TiltingBox {
    /// Slide if mu < w / h, tip otherwise (a tie tips and slides at once; called tip).
    pub fn outcome(&self) -> TiltOutcome {
        if self.mu < self.w / self.h {
            TiltOutcome::Slide
        } else {
            TiltOutcome::Tip
        }
    }

    /// The angle at which the box first moves: atan(min(mu, w / h)).
    pub fn threshold(&self) -> f64 {
        self.mu.min(self.w / self.h).atan()
    }
}

/// The bar's far end in [`MassOnBar`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FarEnd {
    /// Free: the velocity wave comes back with its sign (stress with the opposite).
    Free,
    /// Fixed: the velocity wave comes back with the opposite sign (stress doubled).
    Fixed,
}

impl FarEnd {
    fn reflection(self) -> f64 {
        match self {
            FarEnd::Free => 1.0,
            FarEnd::Fixed => -1.0,
        }
    }
}

/// A rigid mass `mass` at speed `v0` striking the end x = 0 of an elastic bar at rest
/// (impedance Z = rho A c = EA / c, wave round trip `round_trip` = 2 L / c), solved by
/// characteristics. At x = 0 the bar's velocity is f + g (f the wave leaving, g the
/// wave coming back) and the compressive force F = Z (f - g); the mass moves with the
/// bar's end, M V' = -F, while F > 0. The wave that left at t comes back at
/// t + 2L/c as r f (r = +1 free end, -1 fixed end). With the local time s of each round
/// trip and sigma = s Z / M, every wave is e^(-sigma) times a polynomial in sigma, so
/// the solution is exact in closed form, interval by interval.
#[derive(Debug, Clone, PartialEq)]
pub struct MassOnBar {
    pub mass: f64,
    pub v0: f64,
    pub impedance: f64,
    pub round_trip: f64,
    pub far_end: FarEnd,
    /// Per round trip k: (q_k, p_{k-1}) with V = v0 e^(-sigma) q_k and
    /// g = v0 e^(-sigma) r p_{k-1}; polynomial coefficients in sigma.
    intervals: Vec<Interval>,
    duration: f64,
}

/// One round trip of [`MassOnBar`]: (q_k, p_{k-1}), polynomial coefficients in sigma.
type Interval = (Vec<f64>, Vec<f64>);

/// The value of the polynomial `c` (coefficients of 1, x, x^2, ...) at `x`.
fn poly(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &a| acc * x + a)
}

/// The antiderivative of `c` vanishing at 0.
fn integral(c: &[f64]) -> Vec<f64> {
    std::iter::once(0.0)
        .chain(c.iter().enumerate().map(|(k, &a)| a / (k as f64 + 1.0)))
        .collect()
}

impl MassOnBar {
    /// Solves the impact to separation. `bar_mass` = rho A L and `wave_speed` c give
    /// Z = bar_mass c / L and 2 L / c; at most `max_round_trips` (a heavy mass needs
    /// about (pi / 2) sqrt(M / bar_mass) round trips against a fixed end).
    pub fn new(
        mass: f64,
        v0: f64,
        bar_mass: f64,
        length: f64,
        wave_speed: f64,
        far_end: FarEnd,
    ) -> Self {
        let impedance = bar_mass * wave_speed / length;
        let round_trip = 2.0 * length / wave_speed;
        let a = round_trip * impedance / mass;
        let r = far_end.reflection();
        let mut intervals = Vec::new();
        let mut p_prev: Vec<f64> = vec![0.0];
        let mut v_start = 1.0;
        let duration = loop {
            // q' = 2 r p_{k-1}, q(0) = V at the start of this round trip
            let mut q = integral(&p_prev.iter().map(|c| 2.0 * r * c).collect::<Vec<_>>());
            q[0] = v_start;
            let force = |x: f64| poly(&q, x) - 2.0 * r * poly(&p_prev, x);
            let k = intervals.len();
            if let Some(sigma) = first_root(&force, a) {
                intervals.push((q, p_prev));
                break (k as f64 + sigma / a) * round_trip;
            }
            v_start = (-a).exp() * poly(&q, a);
            // the wave leaving in this round trip: f = V - g
            let p_next: Vec<f64> = (0..q.len().max(p_prev.len()))
                .map(|i| q.get(i).unwrap_or(&0.0) - r * p_prev.get(i).unwrap_or(&0.0))
                .collect();
            intervals.push((q, p_prev));
            p_prev = p_next;
            assert!(intervals.len() < 10_000, "mass on bar: no separation");
        };
        Self {
            mass,
            v0,
            impedance,
            round_trip,
            far_end,
            intervals,
            duration,
        }
    }

    fn local(&self, t: f64) -> Option<(&Interval, f64)> {
        if !(0.0..=self.duration).contains(&t) {
            return None;
        }
        let k = ((t / self.round_trip).floor() as usize).min(self.intervals.len() - 1);
        let s = t - k as f64 * self.round_trip;
        Some((&self.intervals[k], s * self.impedance / self.mass))
    }

    /// The contact force at time `t` (0 outside the contact).
    pub fn force(&self, t: f64) -> f64 {
        let r = self.far_end.reflection();
        match self.local(t) {
            Some(((q, p), x)) => {
                let f = self.impedance * self.v0 * (-x).exp() * (poly(q, x) - 2.0 * r * poly(p, x));
                f.max(0.0)
            }
            None => 0.0,
        }
    }

    /// The mass's velocity at `t` (constant after the separation).
    pub fn mass_velocity(&self, t: f64) -> f64 {
        match self.local(t.min(self.duration)) {
            Some(((q, _), x)) => self.v0 * (-x).exp() * poly(q, x),
            None => self.v0,
        }
    }

    /// The contact duration.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The mass's velocity after separation.
    pub fn velocity_after(&self) -> f64 {
        self.mass_velocity(self.duration)
    }

    /// The bar's momentum after separation for a free far end, M (v0 - V) (a fixed end
    /// takes momentum through its support, so there it is not defined).
    pub fn bar_momentum_after(&self) -> Option<f64> {
        (self.far_end == FarEnd::Free).then(|| self.mass * (self.v0 - self.velocity_after()))
    }

    /// The energy left in the bar, M (v0^2 - V^2) / 2 (the impact is elastic).
    pub fn bar_energy_after(&self) -> f64 {
        let v = self.velocity_after();
        0.5 * self.mass * (self.v0 * self.v0 - v * v)
    }
}

/// The first x in [0, a] where `h(x) <= 0`, to round-off, or None.
fn first_root(h: &dyn Fn(f64) -> f64, a: f64) -> Option<f64> {
    if h(0.0) <= 0.0 {
        return Some(0.0);
    }
    const SAMPLES: usize = 4096;
    let mut lo = 0.0;
    for i in 1..=SAMPLES {
        let x = a * i as f64 / SAMPLES as f64;
        if h(x) <= 0.0 {
            let mut hi = x;
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if h(mid) <= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
                if hi - lo <= 1e-15 * a {
                    break;
                }
            }
            return Some(hi);
        }
        lo = x;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slide_hand_values() {
        let s = SlideToRest {
            v0: 2.0,
            mu: 0.5,
            g: 10.0,
        };
        assert!((s.stop_time() - 0.4).abs() < 1e-15);
        assert!((s.stop_distance() - 0.4).abs() < 1e-15);
        assert!((s.position(1.0) - 0.4).abs() < 1e-15);
        // work-energy: mu m g d = m v0^2 / 2
        assert!((s.mu * s.g * s.stop_distance() - 0.5 * s.v0 * s.v0).abs() < 1e-14);
    }

    #[test]
    fn incline_threshold_and_acceleration() {
        let mu = 0.3;
        let th = Incline::threshold(mu);
        let g = 9.81;
        assert!(Incline {
            theta: th * (1.0 - 1e-9),
            mu,
            g
        }
        .sticks());
        assert!(!Incline {
            theta: th * (1.0 + 1e-9),
            mu,
            g
        }
        .sticks());
        // frictionless: a = g sin theta; at the threshold the acceleration is 0
        let a = Incline {
            theta: 0.5,
            mu: 0.0,
            g,
        }
        .acceleration();
        assert!((a - g * 0.5f64.sin()).abs() < 1e-14);
        let a = Incline {
            theta: th * (1.0 + 1e-12),
            mu,
            g,
        }
        .acceleration();
        assert!(a.abs() < 1e-9);
    }

    #[test]
    fn bounce_times_sum_to_rest_time() {
        let b = Bounce {
            h0: 1.0,
            e: 0.8,
            g: 9.81,
        };
        assert!((b.apex(2) / b.apex(1) - 0.64).abs() < 1e-14);
        // the impact times converge to the closed-form rest time
        let t = b.impact_time(400);
        assert!((t - b.rest_time()).abs() < 1e-9 * b.rest_time());
        // e = 0: one impact, rest at the first contact
        let b0 = Bounce { e: 0.0, ..b };
        assert!((b0.rest_time() - (2.0f64 / 9.81).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn two_discs_momentum_energy_and_limits() {
        let c = TwoDiscs {
            m1: 1.0,
            m2: 3.0,
            v1: 2.0,
            v2: -1.0,
            e: 0.6,
        };
        let (u1, u2) = c.after();
        let p0 = c.m1 * c.v1 + c.m2 * c.v2;
        assert!((c.m1 * u1 + c.m2 * u2 - p0).abs() < 1e-14);
        assert!(((u2 - u1) - c.e * (c.v1 - c.v2)).abs() < 1e-14);
        let ke = |a: f64, b: f64| 0.5 * c.m1 * a * a + 0.5 * c.m2 * b * b;
        assert!((ke(c.v1, c.v2) - ke(u1, u2) - c.energy_loss()).abs() < 1e-13);
        // equal masses, e = 1: the velocities are exchanged
        let x = TwoDiscs {
            m1: 1.0,
            m2: 1.0,
            v1: 1.0,
            v2: 0.0,
            e: 1.0,
        }
        .after();
        assert_eq!(x, (0.0, 1.0));
    }

    #[test]
    fn tilting_box_outcome() {
        let b = TiltingBox {
            w: 1.0,
            h: 2.0,
            mu: 0.3,
        };
        assert_eq!(b.outcome(), TiltOutcome::Slide);
        assert!((b.threshold() - 0.3f64.atan()).abs() < 1e-15);
        let b = TiltingBox { mu: 0.8, ..b };
        assert_eq!(b.outcome(), TiltOutcome::Tip);
        assert!((b.threshold() - 0.5f64.atan()).abs() < 1e-15);
    }

    /// The contact force by fine RK4 on the delay equation M V' = -Z (V - 2 g(t)),
    /// g(t) = r (V - g)(t - T), history stored on a grid: an independent solution.
    fn delay_ode(m: &MassOnBar, steps_per_trip: usize) -> (Vec<f64>, f64, f64) {
        let h = m.round_trip / steps_per_trip as f64;
        let r = m.far_end.reflection();
        let mut f_hist: Vec<f64> = Vec::new(); // the outgoing wave at each grid time
        let mut v = m.v0;
        let mut forces = Vec::new();
        let mut t = 0.0;
        let g_at = |hist: &[f64], k: usize| {
            if k >= steps_per_trip {
                r * hist[k - steps_per_trip]
            } else {
                0.0
            }
        };
        let mut k = 0;
        loop {
            let g0 = g_at(&f_hist, k);
            let force = m.impedance * (v - 2.0 * g0);
            if force <= 0.0 && k > 0 {
                return (forces, t, v);
            }
            forces.push(force);
            f_hist.push(v - g0);
            let g1 = g_at(&f_hist, k + 1);
            let gm = 0.5 * (g0 + g1); // g is smooth within a round trip
            let rate = |v: f64, g: f64| -m.impedance * (v - 2.0 * g) / m.mass;
            let k1 = rate(v, g0);
            let k2 = rate(v + 0.5 * h * k1, gm);
            let k3 = rate(v + 0.5 * h * k2, gm);
            let k4 = rate(v + h * k3, g1);
            v += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            t += h;
            k += 1;
        }
    }

    #[test]
    fn mass_on_free_bar_separates_after_one_round_trip() {
        // a free bar always unloads when the tensile reflection comes back
        for ratio in [0.2, 1.0, 5.0] {
            let m = MassOnBar::new(ratio, 1.0, 1.0, 1.0, 1.0, FarEnd::Free);
            assert!((m.duration() - 2.0).abs() < 1e-12, "{ratio}");
            let v = (-2.0 / ratio).exp();
            assert!((m.velocity_after() - v).abs() < 1e-12, "{ratio}");
            // impulse of the contact force = the bar's momentum
            let n = 20000;
            let dt = m.duration() / n as f64;
            let impulse: f64 = (0..n).map(|i| m.force((i as f64 + 0.5) * dt) * dt).sum();
            let p = m.bar_momentum_after().unwrap();
            assert!((impulse - p).abs() < 1e-6 * p, "{ratio}: {impulse} vs {p}");
        }
    }

    #[test]
    fn mass_on_fixed_bar_matches_the_delay_equation() {
        for ratio in [0.1, 1.0, 4.0, 20.0] {
            let m = MassOnBar::new(ratio, 1.0, 1.0, 1.0, 1.0, FarEnd::Fixed);
            let n = 4000;
            let (forces, t_end, v_end) = delay_ode(&m, n);
            let h = m.round_trip / n as f64;
            // duration to the grid, velocity to the RK4 step's accuracy
            assert!(
                (t_end - m.duration()).abs() <= 1.01 * h,
                "{ratio}: {t_end} vs {}",
                m.duration()
            );
            assert!((v_end - m.velocity_after()).abs() < 2e-3, "{ratio}");
            let fmax = forces.iter().cloned().fold(0.0, f64::max);
            for (i, f) in forces.iter().enumerate().step_by(97) {
                let t = i as f64 * h;
                // away from the force's jumps at multiples of 2L/c
                let s = (t / m.round_trip).fract();
                if s > 0.01 && s < 0.99 {
                    // the RK4 step that ends at a jump of g sees g linear across it:
                    // an O(h Z / M) error in V (3.4e-3 of the peak measured at
                    // M / m = 0.1), so 1e-2 of the peak
                    let d = (f - m.force(t)).abs();
                    assert!(
                        d < 1e-2 * fmax,
                        "{ratio} at t = {t}: {f} vs {} ({d})",
                        m.force(t)
                    );
                }
            }
            // elastic: the bar keeps M (v0^2 - V^2) / 2 >= 0 and the mass rebounds
            assert!(m.velocity_after() < 0.0 && m.bar_energy_after() >= 0.0);
        }
    }

    #[test]
    fn heavy_mass_on_fixed_bar_is_a_spring_mass() {
        // M >> rho A L: the bar acts as the spring EA / L, contact lasts pi sqrt(M L / EA),
        // and the mass rebounds with -v0
        let ratio = 400.0;
        let m = MassOnBar::new(ratio, 1.0, 1.0, 1.0, 1.0, FarEnd::Fixed);
        let t_spring = std::f64::consts::PI * ratio.sqrt();
        assert!(
            (m.duration() - t_spring).abs() < 0.03 * t_spring,
            "{}",
            m.duration()
        );
        assert!((m.velocity_after() + 1.0).abs() < 0.05);
    }
}
