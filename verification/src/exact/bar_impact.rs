//! Exact solution of the longitudinal impact of two elastic bars by the method of
//! characteristics (docs/method.md section 6, docs/verification.md sections 1 and 4).
//!
//! Bar 1 occupies `[-L1, 0]`, bar 2 `[0, L2]`, same area `A`, free far ends, stress-free and
//! touching at `t = 0` with uniform velocities `v1 > v2`. Stress `sigma` is positive in tension.
//! With `c = sqrt(E/rho)`, `Z = rho c` and the Riemann invariants `J = sigma -/+ Z v` carried along
//! `dx/dt = +/- c`, velocity and stress are piecewise constant. The only unknowns are the
//! invariants each bar emits at the interface: `S1 = sigma + Z1 v` (bar 1) and `S2 = sigma - Z2 v`
//! (bar 2). A free far end reflects `J -> -J`, so the invariant arriving at the interface is
//! `J_i(t) = -S_i(t - T_i)` with the round trip `T_i = 2 L_i / c_i` (for `t < T_i` this is the
//! initial state). At the interface:
//!
//! * contact: `v = (J2 - J1)/(Z1 + Z2)`, `sigma = (Z2 J1 + Z1 J2)/(Z1 + Z2)`;
//! * separated: `sigma = 0`, `v1 = -J1/Z1`, `v2 = J2/Z2`, `S_i = -J_i`;
//! * release when the contact stress would be tensile (`sigma > 0`); re-contact when the gap
//!   `u2(0+, t) - u1(0-, t)` (piecewise linear) returns to zero while the ends approach.
//!   A zero trial stress keeps the current status, so touching with zero force (e.g. after
//!   `T_s` when `Z1 = Z2`) counts as contact, and a compression decaying geometrically
//!   (`Z_s > Z_l`, `T_l > 2 T_s`) is not released before it turns tensile.
//!
//! The recursion is event driven: breakpoints are sums of round trips and re-contact times.
//! Breakpoints closer than `1e-10 min(T1, T2)` are merged, which absorbs rounding in coincident
//! sums; values are exact up to floating-point rounding. The computation is done in the frame
//! moving with `v2` and shifted back on output. Piecewise-constant outputs take the mean of the
//! one-sided limits at a breakpoint.
//!
//! Outcome (tests and parameter scans): with `T_s < T_l`, the single contact ends at `T_s` if
//! `Z_s < Z_l`, otherwise at `T_l` for any `T_l / T_s`. No re-contact was found for these
//! initial data; the re-contact branch is exercised by bars starting a gap apart.

/// Relative width, in units of the shorter round trip, within which breakpoints are merged.
const TIME_TOLERANCE: f64 = 1e-10;
/// A trial contact stress within this fraction of `(|Z2 J1| + |Z1 J2|)/(Z1 + Z2)` (the size of the
/// terms that cancel in it) of zero is treated as zero: the contact status is then kept.
const STRESS_TOLERANCE: f64 = 1e-13;
/// Emitted invariants changing by less than this fraction of `Z_max (v1 - v2)` are not recorded.
const SIGNAL_TOLERANCE: f64 = 1e-14;
/// Upper bound on the number of interface breakpoints, to keep memory bounded.
const MAX_BREAKPOINTS: usize = 2_000_000;

/// One elastic bar with a uniform initial velocity and no initial stress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bar {
    pub length: f64,
    pub youngs_modulus: f64,
    pub density: f64,
    pub velocity: f64,
}

/// Bar 1 (`left`, on `[-L1, 0]`) hits bar 2 (`right`, on `[0, L2]`); common cross-section `area`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarImpact {
    pub area: f64,
    pub left: Bar,
    pub right: Bar,
}

/// Piecewise-constant invariant emitted at the interface: `values[k]` on `[times[k], times[k+1])`.
/// `times[0] = -T`, so the initial invariant arrives back at the interface at `t = 0`, and the
/// first value holds for all earlier arguments (the uniform initial state).
#[derive(Debug, Clone)]
struct Signal {
    times: Vec<f64>,
    values: Vec<f64>,
    /// `integral[k]` = `int_0^{times[k]} S ds`.
    integral: Vec<f64>,
    /// `integral_sq[k]` = `int_0^{times[k]} S^2 ds`.
    integral_sq: Vec<f64>,
}

impl Signal {
    fn new(start: f64, initial: f64) -> Self {
        Self {
            times: vec![start],
            values: vec![initial],
            integral: vec![initial * start],
            integral_sq: vec![initial * initial * start],
        }
    }

    fn last(&self) -> usize {
        self.times.len() - 1
    }

    /// Appends the value taking effect at `t` unless it differs from the current one by `<= tol`.
    fn push(&mut self, t: f64, value: f64, tol: f64) {
        let k = self.last();
        if (value - self.values[k]).abs() <= tol {
            return;
        }
        let dt = t - self.times[k];
        self.integral.push(self.integral[k] + self.values[k] * dt);
        self.integral_sq
            .push(self.integral_sq[k] + self.values[k] * self.values[k] * dt);
        self.times.push(t);
        self.values.push(value);
    }

    /// Index of the piece containing `s` (right-continuous; the first piece extends to `-inf`).
    fn index(&self, s: f64) -> usize {
        self.times.partition_point(|&b| b <= s).saturating_sub(1)
    }

    fn value(&self, s: f64) -> f64 {
        self.values[self.index(s)]
    }

    /// `F(s) = int_0^s S`.
    fn antiderivative(&self, s: f64) -> f64 {
        let k = self.index(s);
        self.integral[k] + self.values[k] * (s - self.times[k])
    }

    /// `G(s) = int_0^s S^2`.
    fn antiderivative_sq(&self, s: f64) -> f64 {
        let k = self.index(s);
        self.integral_sq[k] + self.values[k] * self.values[k] * (s - self.times[k])
    }

    /// `int_0^tau S(t - xi) S(t - 2 tau + xi) dxi`, exactly, by splitting at all breakpoints.
    fn cross_integral(&self, t: f64, tau: f64) -> f64 {
        let lo = t - 2.0 * tau;
        let slice = |from: f64, to: f64| {
            let a = self.times.partition_point(|&b| b <= from);
            let e = self.times.partition_point(|&b| b < to);
            &self.times[a..e.max(a)]
        };
        let mut cuts = vec![0.0, tau];
        cuts.extend(slice(t - tau, t).iter().map(|&b| t - b));
        cuts.extend(slice(lo, lo + tau).iter().map(|&b| b - lo));
        cuts.sort_by(f64::total_cmp);
        cuts.windows(2)
            .map(|w| {
                let mid = 0.5 * (w[0] + w[1]);
                (w[1] - w[0]) * self.value(t - mid) * self.value(lo + mid)
            })
            .sum()
    }
}

/// Material constants of one bar plus the invariant it emits at the interface.
#[derive(Debug, Clone)]
struct BarField {
    bar: Bar,
    wave_speed: f64,
    impedance: f64,
    transit: f64,
    round_trip: f64,
    /// `+1` for bar 1 (interface at its right end), `-1` for bar 2.
    orientation: f64,
    emitted: Signal,
}

impl BarField {
    fn new(bar: Bar, orientation: f64, frame_velocity: f64) -> Self {
        let wave_speed = (bar.youngs_modulus / bar.density).sqrt();
        let impedance = bar.density * wave_speed;
        let transit = bar.length / wave_speed;
        let round_trip = 2.0 * transit;
        // Initial S = sigma + orientation Z v with sigma = 0.
        let initial = orientation * impedance * (bar.velocity - frame_velocity);
        Self {
            bar,
            wave_speed,
            impedance,
            transit,
            round_trip,
            orientation,
            emitted: Signal::new(-round_trip, initial),
        }
    }

    fn mass_per_area(&self) -> f64 {
        self.bar.density * self.bar.length
    }

    /// Frame momentum per unit area: `orientation (F(t) - F(t - T)) / 2`.
    fn momentum_per_area(&self, t: f64) -> f64 {
        let s = &self.emitted;
        0.5 * self.orientation * (s.antiderivative(t) - s.antiderivative(t - self.round_trip))
    }
}

/// Interface state on `[start, next start)`; velocities are in the frame moving with `v2`.
#[derive(Debug, Clone, Copy)]
struct Phase {
    start: f64,
    stress: f64,
    velocity: [f64; 2],
    displacement: f64,
    /// `u2(0+) - u1(0-)` at `start`.
    separation: f64,
}

/// Exact piecewise-constant solution on `[0, t_end]`.
#[derive(Debug, Clone)]
pub struct ExactSolution {
    area: f64,
    t_end: f64,
    frame_velocity: f64,
    bars: [BarField; 2],
    phases: Vec<Phase>,
    contact_intervals: Vec<(f64, Option<f64>)>,
    /// `int_0^t_end sigma dt` at the interface (per unit area).
    impulse: f64,
}

fn check_positive(name: &str, value: f64) -> Result<(), String> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(format!("{name} must be positive and finite (got {value})"))
    }
}

impl BarImpact {
    /// Validates the data (positive finite `L`, `E`, `rho`, `A`; finite velocities with
    /// `left.velocity > right.velocity`; finite `t_end >= 0`) and runs the characteristics
    /// recursion of docs/method.md section 6 up to `t_end`. `Err` names the offending field.
    pub fn solve(&self, t_end: f64) -> Result<ExactSolution, String> {
        check_positive("area", self.area)?;
        for (side, bar) in [("left", &self.left), ("right", &self.right)] {
            check_positive(&format!("{side}.length"), bar.length)?;
            check_positive(&format!("{side}.youngs_modulus"), bar.youngs_modulus)?;
            check_positive(&format!("{side}.density"), bar.density)?;
            if !bar.velocity.is_finite() {
                return Err(format!(
                    "{side}.velocity must be finite (got {})",
                    bar.velocity
                ));
            }
        }
        if self.left.velocity <= self.right.velocity {
            return Err(format!(
                "left.velocity ({}) must exceed right.velocity ({}) for the bars to collide",
                self.left.velocity, self.right.velocity
            ));
        }
        if !(t_end.is_finite() && t_end >= 0.0) {
            return Err(format!(
                "t_end must be finite and non-negative (got {t_end})"
            ));
        }
        self.run(t_end, 0.0)
    }

    /// The recursion of [`BarImpact::solve`] for bars initially `initial_gap >= 0` apart (the
    /// contact then closes at `initial_gap / (v1 - v2)`); inputs must already be validated.
    fn run(&self, t_end: f64, initial_gap: f64) -> Result<ExactSolution, String> {
        let frame_velocity = self.right.velocity;
        let mut bars = [
            BarField::new(self.left, 1.0, frame_velocity),
            BarField::new(self.right, -1.0, frame_velocity),
        ];
        let z = [bars[0].impedance, bars[1].impedance];
        let z_sum = z[0] + z[1];
        let closing_speed = self.left.velocity - self.right.velocity;
        let signal_tol = SIGNAL_TOLERANCE * z[0].max(z[1]) * closing_speed;
        let time_tol = TIME_TOLERANCE * bars[0].round_trip.min(bars[1].round_trip);

        let mut phases = Vec::new();
        let mut contact_intervals: Vec<(f64, Option<f64>)> = Vec::new();
        let mut contact = false;
        let mut arriving = [0usize; 2];
        let (mut t, mut displacement, mut gap, mut impulse) = (0.0_f64, 0.0, initial_gap, 0.0);
        loop {
            for (k, bar) in bars.iter().enumerate() {
                while bar
                    .emitted
                    .times
                    .get(arriving[k] + 1)
                    .is_some_and(|&b| b + bar.round_trip <= t + time_tol)
                {
                    arriving[k] += 1;
                }
            }
            let j = [
                -bars[0].emitted.values[arriving[0]],
                -bars[1].emitted.values[arriving[1]],
            ];
            let closed_stress = (z[1] * j[0] + z[0] * j[1]) / z_sum;
            let stress_tol = STRESS_TOLERANCE * (z[1] * j[0].abs() + z[0] * j[1].abs()) / z_sum;
            let closing = closed_stress < -stress_tol;
            let free_gap_rate = j[1] / z[1] + j[0] / z[0];
            if contact && closed_stress > stress_tol {
                contact = false;
                if let Some(last) = contact_intervals.last_mut() {
                    last.1 = Some(t);
                }
            } else if !contact && closing && gap <= -free_gap_rate * time_tol {
                contact = true;
                gap = 0.0;
                contact_intervals.push((t, None));
            }
            let (stress, velocity, emitted) = if contact {
                let v = (j[1] - j[0]) / z_sum;
                let out = [closed_stress + z[0] * v, closed_stress - z[1] * v];
                (closed_stress, [v, v], out)
            } else {
                (0.0, [-j[0] / z[0], j[1] / z[1]], [-j[0], -j[1]])
            };
            phases.push(Phase {
                start: t,
                stress,
                velocity,
                displacement,
                separation: gap - initial_gap,
            });
            for (bar, value) in bars.iter_mut().zip(emitted) {
                bar.emitted.push(t, value, signal_tol);
            }

            let mut next = f64::INFINITY;
            for (k, bar) in bars.iter().enumerate() {
                if let Some(&b) = bar.emitted.times.get(arriving[k] + 1) {
                    next = next.min(b + bar.round_trip);
                }
            }
            if !contact && closing {
                next = next.min(t + gap / -free_gap_rate);
            }
            if next > t_end {
                impulse += stress * (t_end - t);
                break;
            }
            if phases.len() >= MAX_BREAKPOINTS {
                return Err(format!(
                    "t_end ({t_end}) needs more than {MAX_BREAKPOINTS} interface breakpoints"
                ));
            }
            let dt = next - t;
            displacement += velocity[0] * dt;
            if !contact {
                gap += (velocity[1] - velocity[0]) * dt;
            }
            impulse += stress * dt;
            t = next;
        }
        Ok(ExactSolution {
            area: self.area,
            t_end,
            frame_velocity,
            bars,
            phases,
            contact_intervals,
            impulse,
        })
    }
}

/// Bar 2 of [`BarImpact::paper_family`]: the paper's (docs/verification.md section 1).
pub const PAPER_BAR: Bar = Bar {
    length: 10.0,
    youngs_modulus: 100.0,
    density: 0.01,
    velocity: 0.0,
};

/// Striker velocity of [`BarImpact::paper_family`] (the paper's v0).
pub const PAPER_V0: f64 = 0.1;

impl BarImpact {
    /// The two-bar family of the chatter map (issue 15, item 3), parametrised as the paper's
    /// second case: bar 2 is [`PAPER_BAR`] at rest; bar 1 (the striker, at [`PAPER_V0`]) has the
    /// same density, `L1 = length_ratio L2` and `E1 = impedance_ratio^2 E2`, so that
    /// `Z1/Z2 = c1/c2 = impedance_ratio` and the round trips are in the ratio
    /// `T1/T2 = length_ratio / impedance_ratio`. `(1, 1)` is the paper's case (a), `(0.7, 1)`
    /// its case (b) (E1 = 49). Unit area.
    pub fn paper_family(impedance_ratio: f64, length_ratio: f64) -> Self {
        BarImpact {
            area: 1.0,
            left: Bar {
                length: length_ratio * PAPER_BAR.length,
                youngs_modulus: impedance_ratio * impedance_ratio * PAPER_BAR.youngs_modulus,
                density: PAPER_BAR.density,
                velocity: PAPER_V0,
            },
            right: PAPER_BAR,
        }
    }

    /// Round trips `2 L_i / c_i` of the two bars.
    pub fn round_trips(&self) -> [f64; 2] {
        [self.left, self.right].map(|b| 2.0 * b.length / (b.youngs_modulus / b.density).sqrt())
    }

    /// Kinetic energy at `t = 0` (both bars stress-free).
    pub fn initial_energy(&self) -> f64 {
        [self.left, self.right]
            .iter()
            .map(|b| 0.5 * self.area * b.density * b.length * b.velocity * b.velocity)
            .sum()
    }
}

impl ExactSolution {
    /// Final time of the solution.
    pub fn t_end(&self) -> f64 {
        self.t_end
    }

    /// `[t_close, t_open]` of every contact; `None` if still closed at `t_end`.
    pub fn contact_intervals(&self) -> &[(f64, Option<f64>)] {
        &self.contact_intervals
    }

    /// Times at which the interface state (velocity, stress or contact status) may jump.
    pub fn interface_breakpoints(&self) -> Vec<f64> {
        self.phases.iter().map(|p| p.start).collect()
    }

    /// Clamps `t` to `[0, t_end]` if it lies within rounding of it, else `None`.
    fn time(&self, t: f64) -> Option<f64> {
        let tol = 1e-12 * self.t_end.max(f64::MIN_POSITIVE);
        (t >= -tol && t <= self.t_end + tol).then(|| t.clamp(0.0, self.t_end))
    }

    fn phase_index(&self, t: f64) -> usize {
        self.phases
            .partition_point(|p| p.start <= t)
            .saturating_sub(1)
    }

    /// Value of a phase quantity at `t`: the mean of the one-sided limits at a breakpoint.
    fn phase_value(&self, t: f64, f: impl Fn(&Phase) -> f64) -> f64 {
        let k = self.phase_index(t);
        let here = f(&self.phases[k]);
        if k > 0 && self.phases[k].start == t {
            0.5 * (here + f(&self.phases[k - 1]))
        } else {
            here
        }
    }

    /// `(u1(0-, t), u2(0+, t))`, piecewise linear in `t`; equal while in contact.
    /// `NaN` outside `[0, t_end]`.
    pub fn interface_displacement(&self, t: f64) -> (f64, f64) {
        let Some(t) = self.time(t) else {
            return (f64::NAN, f64::NAN);
        };
        let p = &self.phases[self.phase_index(t)];
        let dt = t - p.start;
        let u1 = p.displacement + p.velocity[0] * dt;
        let u2 = u1 + p.separation + (p.velocity[1] - p.velocity[0]) * dt;
        let shift = self.frame_velocity * t;
        (u1 + shift, u2 + shift)
    }

    /// `(v1(0-, t), v2(0+, t))`; at a breakpoint the mean of the one-sided limits.
    /// `NaN` outside `[0, t_end]`.
    pub fn interface_velocity(&self, t: f64) -> (f64, f64) {
        let Some(t) = self.time(t) else {
            return (f64::NAN, f64::NAN);
        };
        let v = self.frame_velocity;
        (
            self.phase_value(t, |p| p.velocity[0]) + v,
            self.phase_value(t, |p| p.velocity[1]) + v,
        )
    }

    /// Normal force `A sigma(0, t)`, compression negative (docs/method.md section 1: `p_n < 0`);
    /// zero while separated; at a breakpoint the mean of the one-sided limits.
    /// `NaN` outside `[0, t_end]`.
    pub fn contact_force(&self, t: f64) -> f64 {
        match self.time(t) {
            Some(t) => self.area * self.phase_value(t, |p| p.stress),
            None => f64::NAN,
        }
    }

    /// Momentum / mass of each bar at `t_end`: `v1 + I/(rho1 L1)`, `v2 - I/(rho2 L2)` with
    /// `I = int sigma dt`. After the final release these are the rigid-body velocities.
    pub fn rigid_velocities(&self) -> (f64, f64) {
        let [b1, b2] = &self.bars;
        (
            b1.bar.velocity + self.impulse / b1.mass_per_area(),
            b2.bar.velocity - self.impulse / b2.mass_per_area(),
        )
    }

    /// Right limits `(v1(0-, t+), v2(0+, t+))` of the interface end velocities.
    /// `NaN` outside `[0, t_end]`.
    pub fn end_velocities_after(&self, t: f64) -> (f64, f64) {
        let Some(t) = self.time(t) else {
            return (f64::NAN, f64::NAN);
        };
        let p = &self.phases[self.phase_index(t)];
        let v = self.frame_velocity;
        (p.velocity[0] + v, p.velocity[1] + v)
    }

    /// Bar `bar` (1 or 2) if `x` lies in it, within rounding; `None` otherwise.
    fn locate(&self, bar: usize, x: f64) -> Option<&BarField> {
        let field = self.bars.get(bar.checked_sub(1)?)?;
        let xi = -field.orientation * x;
        let len = field.bar.length;
        let tol = 1e-12 * len;
        (xi >= -tol && xi <= len + tol).then_some(field)
    }

    /// Displacement of the material point `x` of bar `bar` (1: `x` in `[-L1, 0]`, 2: `x` in
    /// `[0, L2]`) at `t`. With `xi = |x|/c`: `u = +/- [F(t - xi) - F(-xi) + F(t - T + xi)
    /// - F(xi - T)] / (2 Z)` (+ for bar 1), `F` the antiderivative of the emitted invariant.
    /// `NaN` for another bar index, `x` outside the bar or `t` outside `[0, t_end]`.
    pub fn displacement(&self, bar: usize, x: f64, t: f64) -> f64 {
        let (Some(field), Some(t)) = (self.locate(bar, x), self.time(t)) else {
            return f64::NAN;
        };
        let xi = (-field.orientation * x).clamp(0.0, field.bar.length) / field.wave_speed;
        let s = &field.emitted;
        let tr = field.round_trip;
        let f = s.antiderivative(t - xi) - s.antiderivative(-xi) + s.antiderivative(t - tr + xi)
            - s.antiderivative(xi - tr);
        field.orientation * f / (2.0 * field.impedance) + self.frame_velocity * t
    }

    /// Momentum `(P1, P2)` of each bar at `t`, from the field: `P = +/- A [F(t) - F(t - T)] / 2`
    /// in the frame moving with `v2`, plus `rho A L v2`. `NaN` outside `[0, t_end]`.
    pub fn momentum(&self, t: f64) -> (f64, f64) {
        let Some(t) = self.time(t) else {
            return (f64::NAN, f64::NAN);
        };
        let [p1, p2] = self.bars.each_ref().map(|b| {
            self.area * (b.momentum_per_area(t) + b.mass_per_area() * self.frame_velocity)
        });
        (p1, p2)
    }

    /// Total kinetic and strain energy of both bars at `t`, exact. Per bar, in the moving frame,
    /// `K = A (Q + 2C)/(8Z)` and `U = A (Q - 2C)/(8Z)` with `Q = int_{t-T}^t S^2` and
    /// `C = int_0^{L/c} S(t - xi) S(t - T + xi) dxi`; `K` is shifted by `v2 P' + M v2^2 / 2`.
    /// `NaN` outside `[0, t_end]`.
    pub fn kinetic_and_strain_energy(&self, t: f64) -> (f64, f64) {
        let Some(t) = self.time(t) else {
            return (f64::NAN, f64::NAN);
        };
        let v = self.frame_velocity;
        self.bars.iter().fold((0.0, 0.0), |(kin, strain), b| {
            let s = &b.emitted;
            let q = s.antiderivative_sq(t) - s.antiderivative_sq(t - b.round_trip);
            let c = s.cross_integral(t, b.transit);
            let scale = self.area / (8.0 * b.impedance);
            let shift = self.area * (v * b.momentum_per_area(t) + 0.5 * b.mass_per_area() * v * v);
            (
                kin + scale * (q + 2.0 * c) + shift,
                strain + scale * (q - 2.0 * c),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bar(length: f64, youngs_modulus: f64, density: f64, velocity: f64) -> Bar {
        Bar {
            length,
            youngs_modulus,
            density,
            velocity,
        }
    }

    fn impact(left: Bar, right: Bar) -> BarImpact {
        BarImpact {
            area: 1.0,
            left,
            right,
        }
    }

    /// Paper data (docs/verification.md section 1): L = 10, E = 100, rho = 0.01, v0 = 0.1; bar 1's E.
    fn paper(e1: f64) -> BarImpact {
        impact(bar(10.0, e1, 0.01, 0.1), bar(10.0, 100.0, 0.01, 0.0))
    }

    fn close(actual: f64, expected: f64, tol: f64, what: &str) {
        assert!(
            (actual - expected).abs() <= tol,
            "{what}: {actual} vs {expected} (tol {tol})"
        );
    }

    fn sample_times(t_end: f64, n: usize) -> impl Iterator<Item = f64> {
        // Irrational-ish offsets keep samples off the breakpoints.
        (0..=n).map(move |k| t_end * (k as f64 + 0.377_123_9) / (n as f64 + 1.0))
    }

    fn release(s: &ExactSolution) -> f64 {
        s.contact_intervals()[0].1.expect("released")
    }

    #[test]
    fn case_a_identical_bars() {
        let s = paper(100.0).solve(1.0).unwrap();
        assert_eq!(s.contact_intervals().len(), 1);
        close(s.contact_intervals()[0].0, 0.0, 0.0, "close");
        close(release(&s), 0.2, 1e-12, "release");
        for t in [0.01, 0.1, 0.19] {
            close(s.contact_force(t), -0.05, 1e-12, "force");
            let (v1, v2) = s.interface_velocity(t);
            close(v1, 0.05, 1e-12, "v1");
            close(v2, 0.05, 1e-12, "v2");
            let (u1, u2) = s.interface_displacement(t);
            close(u1, 0.05 * t, 1e-12, "u_I");
            assert_eq!(u1, u2);
        }
        let (u1, u2) = s.interface_displacement(0.2);
        close(u1, 0.01, 1e-12, "u1(0.2)");
        close(u2, 0.01, 1e-12, "u2(0.2)");
        let (e1, e2) = s.end_velocities_after(0.2);
        close(e1, 0.0, 1e-12, "end 1");
        close(e2, 0.1, 1e-12, "end 2");
        let (r1, r2) = s.rigid_velocities();
        close(r1, 0.0, 1e-12, "rigid 1");
        close(r2, 0.1, 1e-12, "rigid 2");
        // Velocities are exchanged exactly: bar 1 rests at u = 0.01, bar 2 translates.
        for t in [0.25, 0.4, 0.61, 1.0] {
            let (u1, u2) = s.interface_displacement(t);
            close(u1, 0.01, 1e-12, "u1 after");
            close(u2, 0.01 + 0.1 * (t - 0.2), 1e-12, "u2 after");
            close(s.contact_force(t), 0.0, 0.0, "force after");
            for x in [-10.0, -7.3, -0.5] {
                close(s.displacement(1, x, t), 0.01, 1e-12, "bar 1 field");
            }
            close(s.displacement(2, 10.0, t), u2, 1e-12, "bar 2 far end");
        }
        // Mean of the one-sided limits at the release breakpoint.
        close(s.contact_force(0.2), -0.025, 1e-12, "force at 0.2");
    }

    #[test]
    fn case_b_softer_striker() {
        let s = paper(49.0).solve(1.0).unwrap();
        // No re-contact up to t = 1.
        assert_eq!(s.contact_intervals().len(), 1);
        close(release(&s), 2.0 / 7.0, 1e-12, "release = 2 L1/c1");
        close(release(&s), 0.2857143, 5e-8, "printed release");
        let (z1, z2, v0) = (0.7, 1.0, 0.1);
        let v_i = z1 * v0 / (z1 + z2);
        let sigma0 = -z1 * z2 * v0 / (z1 + z2);
        let sigma1 = z1 * z2 * v0 * (z1 - z2) / ((z1 + z2) * (z1 + z2));
        for t in [0.05, 0.15] {
            close(s.interface_velocity(t).0, v_i, 1e-12, "v_I");
            close(s.interface_velocity(t).0, 0.0411765, 1e-7, "printed v_I");
            close(s.contact_force(t), sigma0, 1e-12, "sigma0");
            close(s.contact_force(t), -0.0411765, 1e-7, "printed sigma0");
        }
        for t in [0.21, 0.28] {
            close(
                s.interface_velocity(t).0,
                0.0896194,
                1e-7,
                "printed v phase 2",
            );
            close(s.contact_force(t), sigma1, 1e-12, "sigma1");
            close(s.contact_force(t), -0.0072664, 1e-7, "printed sigma1");
        }
        close(s.interface_displacement(0.2).0, 0.0082353, 1e-7, "u_I(0.2)");
        let (u1, u2) = s.interface_displacement(2.0 / 7.0);
        close(u1, 0.0159170, 1e-7, "u_I(2/7)");
        assert_eq!(u1, u2);
        for t in [0.3, 0.39] {
            let (e1, e2) = s.end_velocities_after(t);
            close(e1, -0.0176471, 1e-7, "end 1");
            close(e2, 0.0823529, 1e-7, "end 2");
        }
        // Bar 1's end keeps -0.0176471 until 2/7 + 0.2, bar 2's end 0.0823529 until 0.4.
        let bp = s.interface_breakpoints();
        for t in [0.2, 2.0 / 7.0, 0.4, 0.2 + 2.0 / 7.0] {
            assert!(bp.iter().any(|&b| (b - t).abs() < 1e-12), "breakpoint {t}");
        }
        close(
            s.end_velocities_after(0.48).0,
            -0.0176471,
            1e-7,
            "end 1 at 0.48",
        );
        assert!((s.end_velocities_after(0.49).0 + 0.0176471).abs() > 1e-3);
        assert!((s.end_velocities_after(0.41).1 - 0.0823529).abs() > 1e-3);
        let (r1, r2) = s.rigid_velocities();
        close(r1, 0.01142, 5e-6, "rigid 1");
        close(r2, 0.08858, 5e-6, "rigid 2");
        let impulse = sigma0 * 0.2 + sigma1 * (2.0 / 7.0 - 0.2);
        close(0.1 * (r1 - 0.1), impulse, 1e-12, "impulse");
        close(-impulse, 0.0088581, 1e-7, "printed impulse");
        let (u1, u2) = s.interface_displacement(0.4);
        close(u1, 0.0139001, 1e-7, "u1(0.4)");
        close(u2, 0.0253287, 1e-7, "u2(0.4)");
        close(s.displacement(1, 0.0, 0.4), u1, 1e-12, "field u1(0.4)");
        close(s.displacement(2, 0.0, 0.4), u2, 1e-12, "field u2(0.4)");
    }

    /// docs/method.md section 6, strengthened: with `T_s < T_l`, contact ends at `T_s` if
    /// `Z_s < Z_l`, otherwise at `T_l` (for any `T_l / T_s`); while `t < T_l` the stress on
    /// `[n T_s, (n+1) T_s)` is `sigma0 r^n`, `r = (Z_s - Z_l)/(Z_s + Z_l)`.
    #[test]
    fn general_release_rules() {
        // (left, right) as (L, E, rho, v).
        let sets = [
            // Z_s < Z_l, short bar on the right, then on the left.
            ((10.0, 100.0, 0.01, 0.1), (3.0, 50.0, 0.01, 0.0)),
            ((2.0, 30.0, 0.02, 0.1), (10.0, 100.0, 0.01, 0.0)),
            // Z_s > Z_l with T_l < 2 T_s: short bar on the right (case b), then on the left.
            ((10.0, 49.0, 0.01, 0.1), (10.0, 100.0, 0.01, 0.0)),
            ((8.0, 100.0, 0.01, 0.3), (10.0, 49.0, 0.01, -0.2)),
            // Z_s > Z_l with T_l > 2 T_s (several reflections in the short bar).
            ((10.0, 100.0, 0.01, 0.1), (1.3, 400.0, 0.04, 0.0)),
            ((0.7, 900.0, 0.05, 2.0), (10.0, 100.0, 0.01, 1.0)),
            // Heavy short striker on a long soft bar, non-commensurate round trips.
            ((1.0, 2.0e4, 3.0, 0.1), (25.0, 70.0, 0.013, -0.05)),
        ];
        for (a, b) in sets {
            let p = impact(bar(a.0, a.1, a.2, a.3), bar(b.0, b.1, b.2, b.3));
            let z = [(a.1 * a.2).sqrt(), (b.1 * b.2).sqrt()];
            let t = [
                2.0 * a.0 / (a.1 / a.2).sqrt(),
                2.0 * b.0 / (b.1 / b.2).sqrt(),
            ];
            let (s_, l_) = if t[0] < t[1] { (0, 1) } else { (1, 0) };
            let expected = if z[s_] < z[l_] { t[s_] } else { t[l_] };
            let s = p.solve(3.0 * t[l_]).unwrap();
            let what = format!("{a:?} {b:?}");
            assert_eq!(s.contact_intervals().len(), 1, "{what}");
            close(release(&s), expected, 1e-12 * expected, &what);
            let v0 = a.3 - b.3;
            let sigma0 = -z[0] * z[1] * v0 / (z[0] + z[1]);
            let r = (z[s_] - z[l_]) / (z[s_] + z[l_]);
            let mut n = 0;
            while (n as f64 + 1.0) * t[s_] < t[l_].min(expected) {
                let tm = (n as f64 + 0.5) * t[s_];
                let force = sigma0 * r.powi(n);
                close(s.contact_force(tm), force, 1e-12 * sigma0.abs(), &what);
                n += 1;
            }
        }
    }

    #[test]
    fn equal_impedance_touches_with_zero_force_until_the_long_round_trip() {
        // Same material, L2 = 4: the force vanishes at T_s = 0.08 (sigma1 = 0) while the ends
        // move together at v0; they separate at T_l = 0.2 when the gap would open.
        let s = impact(bar(10.0, 100.0, 0.01, 0.1), bar(4.0, 100.0, 0.01, 0.0))
            .solve(1.0)
            .unwrap();
        assert_eq!(s.contact_intervals().len(), 1);
        close(release(&s), 0.2, 1e-12, "release");
        close(s.contact_force(0.05), -0.05, 1e-12, "force");
        for t in [0.1, 0.15, 0.19] {
            close(s.contact_force(t), 0.0, 1e-15, "zero force");
            close(s.interface_velocity(t).0, 0.1, 1e-12, "v");
        }
        let (r1, r2) = s.rigid_velocities();
        close(r1, 0.1 - 0.05 * 0.08 / 0.1, 1e-12, "rigid 1");
        close(r2, 0.05 * 0.08 / 0.04, 1e-12, "rigid 2");
    }

    /// The chatter map's family at (1, 1) is the paper's case (a), value for value.
    #[test]
    fn paper_family_of_equal_bars_is_case_a() {
        assert_eq!(BarImpact::paper_family(1.0, 1.0), paper(100.0));
        let s = BarImpact::paper_family(1.0, 1.0).solve(0.4).unwrap();
        let a = paper(100.0).solve(0.4).unwrap();
        assert_eq!(s.contact_intervals(), a.contact_intervals());
        close(release(&s), 0.2, 1e-12, "release");
        for t in sample_times(0.4, 50) {
            assert_eq!(s.contact_force(t), a.contact_force(t));
            assert_eq!(s.interface_velocity(t), a.interface_velocity(t));
            assert_eq!(
                s.kinetic_and_strain_energy(t),
                a.kinetic_and_strain_energy(t)
            );
        }
        assert_eq!(s.rigid_velocities(), a.rigid_velocities());
        close(s.rigid_velocities().0, 0.0, 1e-15, "rigid 1");
        // (0.7, 1) is case (b), E1 = 49 (0.7^2 E2 to rounding).
        let b = BarImpact::paper_family(0.7, 1.0);
        close(b.left.youngs_modulus, 49.0, 1e-12, "E1");
        close(
            release(&b.solve(0.4).unwrap()),
            2.0 / 7.0,
            1e-12,
            "case b release",
        );
    }

    /// Over the chatter map's grid (Z1/Z2 and L1/L2 in 1/4..4, and the paper's 0.7): one closed
    /// interval; release at `T_s` if `Z_s < Z_l`, else `T_l` (ties: `Z1 = Z2` releases at
    /// `T_l`, equal round trips at `T`); the force on `[n T_s, (n+1) T_s)` before `T_l` is
    /// `sigma0 r^n`; the post-impact velocities conserve momentum and follow from the impulse
    /// `int sigma dt` of that force history; the energy after release equals the initial one.
    /// Tolerances: 1e-12 relative (the recursion is exact up to rounding).
    #[test]
    fn paper_family_over_the_chatter_grid() {
        let ratios = [0.25, 0.5, 0.7, 1.0, 2.0, 4.0];
        for z in ratios {
            for l in ratios {
                let p = BarImpact::paper_family(z, l);
                let what = format!("Z1/Z2 = {z}, L1/L2 = {l}");
                let [t1, t2] = p.round_trips();
                close(t1 / t2, l / z, 1e-12 * l / z, &what);
                let (ts, tl, zs, zl) = if t1 <= t2 {
                    (t1, t2, z, 1.0)
                } else {
                    (t2, t1, 1.0, z)
                };
                let expected = if zs < zl { ts } else { tl };
                let s = p.solve(1.5 * expected).unwrap();
                assert_eq!(s.contact_intervals().len(), 1, "{what}");
                close(release(&s), expected, 1e-12 * expected, &what);
                let sigma0 = -z * PAPER_V0 / (z + 1.0);
                let r = (zs - zl) / (zs + zl);
                let mut impulse = 0.0;
                let mut n = 0;
                while (n as f64) * ts < tl.min(expected) * (1.0 - 1e-12) {
                    let to = ((n + 1) as f64 * ts).min(expected);
                    let force = sigma0 * r.powi(n);
                    let mid = 0.5 * (n as f64 * ts + to);
                    close(s.contact_force(mid), force, 1e-12 * sigma0.abs(), &what);
                    impulse += force * (to - n as f64 * ts);
                    n += 1;
                }
                let (m1, m2) = (
                    p.left.density * p.left.length,
                    p.right.density * p.right.length,
                );
                let (r1, r2) = s.rigid_velocities();
                close(
                    m1 * r1 + m2 * r2,
                    m1 * PAPER_V0,
                    1e-12 * m1 * PAPER_V0,
                    &what,
                );
                if expected <= tl {
                    // the whole force history is the geometric sequence (release by T_l)
                    close(r1, PAPER_V0 + impulse / m1, 1e-12 * PAPER_V0, &what);
                }
                let e0 = p.initial_energy();
                let (k, u) = s.kinetic_and_strain_energy(1.5 * expected);
                close(k + u, e0, 1e-12 * e0, &what);
            }
        }
    }

    fn varied_cases() -> Vec<BarImpact> {
        vec![
            paper(100.0),
            paper(49.0),
            impact(bar(10.0, 100.0, 0.01, 0.1), bar(1.3, 400.0, 0.04, 0.0)),
            impact(bar(0.7, 900.0, 0.05, 2.0), bar(10.0, 100.0, 0.01, 1.0)),
            impact(bar(1.0, 2.0e4, 3.0, 0.1), bar(25.0, 70.0, 0.013, -0.05)),
            impact(bar(3.0, 7.0, 1.1, 0.4), bar(0.05, 60.0, 2.0, -0.3)),
        ]
    }

    #[test]
    fn momentum_conservation() {
        for p in varied_cases() {
            let (m1, m2) = (
                p.left.density * p.area * p.left.length,
                p.right.density * p.area * p.right.length,
            );
            let total = m1 * p.left.velocity + m2 * p.right.velocity;
            let t_end = 10.0;
            let s = p.solve(t_end).unwrap();
            let (r1, r2) = s.rigid_velocities();
            close(
                m1 * r1 + m2 * r2,
                total,
                1e-12 * total.abs(),
                "rigid momentum",
            );
            // Field momentum (independent of the impulse bookkeeping).
            for t in sample_times(t_end, 40) {
                let (p1, p2) = s.momentum(t);
                close(p1 + p2, total, 1e-12 * total.abs(), "field momentum");
            }
            assert!(s.contact_intervals().iter().all(|c| c.1.is_some()));
            let (p1, p2) = s.momentum(t_end);
            close(p1, m1 * r1, 1e-12 * total.abs(), "bar 1 after release");
            close(p2, m2 * r2, 1e-12 * total.abs(), "bar 2 after release");
        }
    }

    #[test]
    fn energy_conservation() {
        for p in varied_cases() {
            let e0 = 0.5
                * p.area
                * (p.left.density * p.left.length * p.left.velocity.powi(2)
                    + p.right.density * p.right.length * p.right.velocity.powi(2));
            let s = p.solve(5.0).unwrap();
            let (k0, u0) = s.kinetic_and_strain_energy(0.0);
            close(k0, e0, 1e-14 * e0, "initial kinetic");
            close(u0, 0.0, 1e-14 * e0, "initial strain");
            for t in sample_times(5.0, 60) {
                let (k, u) = s.kinetic_and_strain_energy(t);
                assert!(k >= 0.0 && u >= -1e-15 * e0);
                close(k + u, e0, 1e-12 * e0, "energy");
            }
        }
        // Case (a) at t = 0.1: the whole of both bars is compressed (sigma = -0.05, v = 0.05).
        let (k, u) = paper(100.0)
            .solve(1.0)
            .unwrap()
            .kinetic_and_strain_energy(0.1);
        close(k, 0.5 * 0.01 * 20.0 * 0.05 * 0.05, 1e-15, "kinetic at 0.1");
        close(u, 0.5 * 20.0 * 0.05 * 0.05 / 100.0, 1e-15, "strain at 0.1");
    }

    #[test]
    fn mirror_symmetry() {
        // x -> -x: the right bar becomes the striker with negated velocities.
        for p in varied_cases() {
            let mirrored = BarImpact {
                area: p.area,
                left: Bar {
                    velocity: -p.right.velocity,
                    ..p.right
                },
                right: Bar {
                    velocity: -p.left.velocity,
                    ..p.left
                },
            };
            let (s, m) = (p.solve(3.0).unwrap(), mirrored.solve(3.0).unwrap());
            assert_eq!(s.contact_intervals().len(), m.contact_intervals().len());
            for (a, b) in s.contact_intervals().iter().zip(m.contact_intervals()) {
                close(a.0, b.0, 1e-12, "close");
                close(a.1.unwrap(), b.1.unwrap(), 1e-12, "open");
            }
            let (r1, r2) = s.rigid_velocities();
            let (q1, q2) = m.rigid_velocities();
            close(r1, -q2, 1e-12, "rigid 1");
            close(r2, -q1, 1e-12, "rigid 2");
            for t in sample_times(3.0, 30) {
                let (u1, u2) = s.interface_displacement(t);
                let (w1, w2) = m.interface_displacement(t);
                close(u1, -w2, 1e-12, "u1");
                close(u2, -w1, 1e-12, "u2");
                close(s.contact_force(t), m.contact_force(t), 1e-12, "force");
                let x = 0.37 * p.left.length;
                close(
                    s.displacement(1, -x, t),
                    -m.displacement(2, x, t),
                    1e-12,
                    "field",
                );
                let (k, u) = s.kinetic_and_strain_energy(t);
                let (k2, u2m) = m.kinetic_and_strain_energy(t);
                close(k, k2, 1e-12, "kinetic");
                close(u, u2m, 1e-12, "strain");
            }
        }
    }

    /// docs/verification.md section 4: against a rigid wall the contact lasts 2L/c with force
    /// `-Z A v0` and the bar rebounds at `-v0`.
    #[test]
    fn rigid_wall_limit() {
        let (v0, z1, m1) = (0.1, 1.0, 0.1);
        // Same wave speed, impedance k Z1: exact rebound -v0 (k - 1)/(k + 1).
        for k in [1e2, 1e4, 1e6] {
            let s = impact(
                bar(10.0, 100.0, 0.01, v0),
                bar(10.0, 100.0 * k, 0.01 * k, 0.0),
            )
            .solve(1.0)
            .unwrap();
            close(release(&s), 0.2, 1e-12, "contact time");
            close(
                s.rigid_velocities().0,
                -v0 * (k - 1.0) / (k + 1.0),
                1e-12,
                "rebound",
            );
            close(
                s.contact_force(0.1),
                -z1 * v0 * k / (k + 1.0),
                1e-12,
                "force",
            );
        }
        // Short, stiff (c2 = 10 c1, Z2 = k Z1), heavy (M2 = 0.02 k M1) bar: 50 round trips of
        // bar 2 during the contact, which still ends exactly at 2L/c; errors ~ M1/M2.
        let mut previous = f64::INFINITY;
        for k in [1e2, 1e4, 1e6] {
            let m2 = 0.02 * k * m1;
            let s = impact(bar(10.0, 100.0, 0.01, v0), bar(2.0, 1e3 * k, 1e-3 * k, 0.0))
                .solve(1.0)
                .unwrap();
            assert_eq!(s.contact_intervals().len(), 1);
            close(release(&s), 0.2, 1e-12, "contact time");
            let rebound_error = (s.rigid_velocities().0 + v0).abs();
            assert!(
                rebound_error <= 2.5 * v0 * m1 / m2,
                "k = {k}: {rebound_error}"
            );
            assert!(rebound_error < previous);
            previous = rebound_error;
            for t in [0.05, 0.15] {
                let wall_force = -z1 * v0;
                let tol = 2.0 * z1 * v0 * (z1 / k + t * z1 / m2);
                close(s.contact_force(t), wall_force, tol, "force");
            }
        }
        assert!(previous < 1.1e-4 * v0);
    }

    #[test]
    fn field_matches_interface_and_boundary_conditions() {
        let h = 1e-5;
        for p in varied_cases() {
            let s = p.solve(4.0).unwrap();
            let (l1, l2) = (p.left.length, p.right.length);
            let (e1, e2) = (p.left.youngs_modulus, p.right.youngs_modulus);
            let (z1, z2) = ((e1 * p.left.density).sqrt(), (e2 * p.right.density).sqrt());
            let sigma0 = z1 * z2 / (z1 + z2) * (p.left.velocity - p.right.velocity);
            close(s.displacement(1, -0.3 * l1, 0.0), 0.0, 0.0, "u(x, 0)");
            for t in sample_times(4.0, 30) {
                let (u1, u2) = s.interface_displacement(t);
                close(s.displacement(1, 0.0, t), u1, 1e-12, "interface 1");
                close(s.displacement(2, 0.0, t), u2, 1e-12, "interface 2");
                assert!(u2 - u1 >= -1e-15, "no overlap");
                assert!(s.contact_force(t) <= 1e-15, "no tension");
                // Stresses by one-sided differences of the piecewise-linear field.
                let strain = |b: usize, x0: f64, x1: f64| {
                    (s.displacement(b, x1, t) - s.displacement(b, x0, t)) / (x1 - x0)
                };
                // Rounding of u over a step h L: far below 1e-5 |sigma0| here.
                let tol = 1e-5 * sigma0;
                close(e1 * strain(1, -l1, -l1 + h * l1), 0.0, tol, "free end 1");
                close(e2 * strain(2, l2 - h * l2, l2), 0.0, tol, "free end 2");
                let f = s.contact_force(t) / p.area;
                close(e1 * strain(1, -h * l1, 0.0), f, tol, "interface stress 1");
                close(e2 * strain(2, 0.0, h * l2), f, tol, "interface stress 2");
            }
        }
    }

    #[test]
    fn closing_from_an_initial_gap() {
        // The re-contact branch: case (a) with the bars 0.003 apart closes at 0.03 exactly.
        let s = paper(100.0).run(1.0, 0.003).unwrap();
        assert_eq!(s.contact_intervals().len(), 1);
        let (t_close, t_open) = s.contact_intervals()[0];
        close(t_close, 0.03, 1e-15, "close");
        close(t_open.unwrap(), 0.23, 1e-12, "open");
        let (u1, u2) = s.interface_displacement(0.23);
        close(u1, 0.003 + 0.01, 1e-12, "u1");
        close(u2, 0.01, 1e-12, "u2");
        close(s.contact_force(0.1), -0.05, 1e-12, "force");
        close(s.contact_force(0.02), 0.0, 0.0, "before contact");
    }

    #[test]
    fn invalid_inputs_name_the_field() {
        let good = paper(49.0);
        let cases: [(BarImpact, f64, &str); 8] = [
            (BarImpact { area: 0.0, ..good }, 1.0, "area"),
            (
                BarImpact {
                    left: bar(-1.0, 49.0, 0.01, 0.1),
                    ..good
                },
                1.0,
                "left.length",
            ),
            (
                BarImpact {
                    right: bar(10.0, 0.0, 0.01, 0.0),
                    ..good
                },
                1.0,
                "right.youngs_modulus",
            ),
            (
                BarImpact {
                    left: bar(10.0, 49.0, f64::NAN, 0.1),
                    ..good
                },
                1.0,
                "left.density",
            ),
            (
                BarImpact {
                    right: bar(10.0, 100.0, 0.01, f64::INFINITY),
                    ..good
                },
                1.0,
                "right.velocity",
            ),
            (
                BarImpact {
                    right: bar(10.0, 100.0, 0.01, 0.1),
                    ..good
                },
                1.0,
                "left.velocity",
            ),
            (good, -1.0, "t_end"),
            (good, f64::NAN, "t_end"),
        ];
        for (p, t_end, field) in cases {
            let err = p.solve(t_end).unwrap_err();
            assert!(err.starts_with(field), "{err}");
        }
    }

    #[test]
    fn queries_outside_the_domain_are_nan() {
        let s = paper(49.0).solve(0.5).unwrap();
        assert!(s.contact_force(0.6).is_nan());
        assert!(s.interface_displacement(-0.1).0.is_nan());
        assert!(s.displacement(3, 0.0, 0.1).is_nan());
        assert!(s.displacement(0, 0.0, 0.1).is_nan());
        assert!(s.displacement(1, 1.0, 0.1).is_nan());
        assert!(s.displacement(2, -1.0, 0.1).is_nan());
        assert!(s.kinetic_and_strain_energy(f64::NAN).0.is_nan());
        // Still closed at a t_end inside the contact.
        let short = paper(49.0).solve(0.25).unwrap();
        assert_eq!(short.contact_intervals(), &[(0.0, None)]);
        close(short.t_end(), 0.25, 0.0, "t_end");
        let zero = paper(49.0).solve(0.0).unwrap();
        close(zero.contact_force(0.0), -0.07 / 1.7, 1e-12, "t_end = 0");
    }
}
