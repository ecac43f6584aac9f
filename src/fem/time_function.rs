//! Time functions for nodal loads and prescribed motion: the value f(t) and its
//! first two derivatives, so prescribed dofs can start with consistent v and a.

use serde::Deserialize;

/// A scalar function of time. In scene files it is a table with a `kind` key.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeFunction {
    /// f(t) = value.
    Constant { value: f64 },
    /// f(t) = value + rate t.
    Linear {
        #[serde(default)]
        value: f64,
        rate: f64,
    },
    /// f(t) = amplitude sin(2 pi frequency t + phase), frequency in Hz, phase in radians.
    Sine {
        amplitude: f64,
        frequency: f64,
        #[serde(default)]
        phase: f64,
    },
    /// Piecewise linear through (`t[i]`, `value[i]`), constant outside the table.
    Table { t: Vec<f64>, value: Vec<f64> },
}

impl TimeFunction {
    /// f(t).
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Self::Constant { value } => *value,
            Self::Linear { value, rate } => value + rate * t,
            Self::Sine {
                amplitude,
                frequency,
                phase,
            } => amplitude * (2.0 * std::f64::consts::PI * frequency * t + phase).sin(),
            Self::Table { t: ts, value } => {
                let (i, s) = table_segment(ts, t);
                match s {
                    Some(s) => value[i] + s * (value[i + 1] - value[i]),
                    None => value[i],
                }
            }
        }
    }

    /// f'(t) (right derivative at table breakpoints).
    pub fn derivative(&self, t: f64) -> f64 {
        match self {
            Self::Constant { .. } => 0.0,
            Self::Linear { rate, .. } => *rate,
            Self::Sine {
                amplitude,
                frequency,
                phase,
            } => {
                let w = 2.0 * std::f64::consts::PI * frequency;
                amplitude * w * (w * t + phase).cos()
            }
            Self::Table { t: ts, value } => match table_segment(ts, t) {
                (i, Some(_)) => (value[i + 1] - value[i]) / (ts[i + 1] - ts[i]),
                (_, None) => 0.0,
            },
        }
    }

    /// f''(t) (zero inside table segments).
    pub(crate) fn second_derivative(&self, t: f64) -> f64 {
        match self {
            Self::Sine {
                amplitude,
                frequency,
                phase,
            } => {
                let w = 2.0 * std::f64::consts::PI * frequency;
                -amplitude * w * w * (w * t + phase).sin()
            }
            _ => 0.0,
        }
    }

    /// The displacement whose acceleration this function is: the double integral
    /// from t = 0 with zero initial displacement and velocity, except for `sine`,
    /// whose base motion is taken harmonic, -f(t) / (2 pi frequency)^2 (a shaker's
    /// motion, with no drift).
    pub(crate) fn displacement_from_acceleration(&self, t: f64) -> f64 {
        match self {
            Self::Sine { frequency, .. } => {
                let w = 2.0 * std::f64::consts::PI * frequency;
                -self.value(t) / (w * w)
            }
            _ => {
                // exact for piecewise-linear accelerations: segments between 0, the
                // table breakpoints and t
                let mut cuts = vec![0.0];
                if let Self::Table { t: ts, .. } = self {
                    cuts.extend(ts.iter().copied().filter(|&x| x > 0.0 && x < t));
                }
                cuts.push(t);
                let (mut u, mut v) = (0.0, 0.0);
                for w in cuts.windows(2) {
                    let h = w[1] - w[0];
                    let a0 = self.value(w[0]);
                    let k = if h > 0.0 {
                        (self.value(w[1]) - a0) / h
                    } else {
                        0.0
                    };
                    u += v * h + a0 * h * h / 2.0 + k * h * h * h / 6.0;
                    v += a0 * h + k * h * h / 2.0;
                }
                u
            }
        }
    }

    /// The function times `factor`.
    pub fn scaled(&self, factor: f64) -> Self {
        match self {
            Self::Constant { value } => Self::Constant {
                value: value * factor,
            },
            Self::Linear { value, rate } => Self::Linear {
                value: value * factor,
                rate: rate * factor,
            },
            Self::Sine {
                amplitude,
                frequency,
                phase,
            } => Self::Sine {
                amplitude: amplitude * factor,
                frequency: *frequency,
                phase: *phase,
            },
            Self::Table { t, value } => Self::Table {
                t: t.clone(),
                value: value.iter().map(|v| v * factor).collect(),
            },
        }
    }

    /// Checks the parameters; returns the bad field (`frequency`, `value[2]`), its
    /// value and why. Every number must be finite.
    pub fn validate(&self) -> Result<(), (String, String, String)> {
        let bad = |field: String, value: String, reason: &str| Err((field, value, reason.into()));
        let numbers: Vec<(String, f64)> = match self {
            Self::Constant { value } => vec![("value".into(), *value)],
            Self::Linear { value, rate } => vec![("value".into(), *value), ("rate".into(), *rate)],
            Self::Sine {
                amplitude,
                frequency,
                phase,
            } => vec![
                ("amplitude".into(), *amplitude),
                ("frequency".into(), *frequency),
                ("phase".into(), *phase),
            ],
            Self::Table { t, value } => {
                let entries = |name: &str, v: &[f64]| -> Vec<(String, f64)> {
                    v.iter()
                        .enumerate()
                        .map(|(i, x)| (format!("{name}[{i}]"), *x))
                        .collect()
                };
                [entries("t", t), entries("value", value)].concat()
            }
        };
        if let Some((field, v)) = numbers.into_iter().find(|(_, v)| !v.is_finite()) {
            return bad(field, v.to_string(), "must be finite");
        }
        match self {
            Self::Sine { frequency, .. } if *frequency <= 0.0 => bad(
                "frequency".into(),
                frequency.to_string(),
                "must be positive",
            ),
            Self::Table { t, value } if t.len() != value.len() || t.is_empty() => bad(
                "value".into(),
                format!("{} values", value.len()),
                &format!(
                    "{} times: need as many values as times, at least one",
                    t.len()
                ),
            ),
            Self::Table { t, .. } => match t.windows(2).position(|w| w[1] <= w[0]) {
                Some(i) => bad(
                    format!("t[{}]", i + 1),
                    t[i + 1].to_string(),
                    &format!(
                        "not after t[{i}] = {}: times must be strictly increasing",
                        t[i]
                    ),
                ),
                None => Ok(()),
            },
            _ => Ok(()),
        }
    }
}

/// Index of the table segment holding `t` and the fraction along it; `None` outside.
fn table_segment(ts: &[f64], t: f64) -> (usize, Option<f64>) {
    if t <= ts[0] {
        return (0, None);
    }
    let last = ts.len() - 1;
    if t >= ts[last] {
        return (last, None);
    }
    let i = ts.partition_point(|&x| x <= t) - 1;
    (i, Some((t - ts[i]) / (ts[i + 1] - ts[i])))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolates_and_clamps() {
        let f = TimeFunction::Table {
            t: vec![0.0, 1.0, 3.0],
            value: vec![0.0, 2.0, 0.0],
        };
        assert_eq!(f.value(-1.0), 0.0);
        assert_eq!(f.value(0.5), 1.0);
        assert_eq!(f.value(2.0), 1.0);
        assert_eq!(f.value(9.0), 0.0);
        assert_eq!(f.derivative(0.5), 2.0);
        assert_eq!(f.derivative(2.0), -1.0);
    }

    #[test]
    fn displacement_integrates_acceleration_twice() {
        let f = TimeFunction::Linear {
            value: 2.0,
            rate: 6.0,
        };
        assert!(
            (f.displacement_from_acceleration(1.5) - (1.5f64.powi(2) + 1.5f64.powi(3))).abs()
                < 1e-14
        );
        let table = TimeFunction::Table {
            t: vec![0.0, 1.0, 2.0],
            value: vec![0.0, 6.0, 6.0],
        };
        // a = 6t on [0,1]: u(1) = 1, v(1) = 3; then a = 6: u(2) = 1 + 3 + 3 = 7
        assert!((table.displacement_from_acceleration(2.0) - 7.0).abs() < 1e-14);
        let sine = TimeFunction::Sine {
            amplitude: 4.0,
            frequency: 0.5,
            phase: 0.0,
        };
        let w = std::f64::consts::PI;
        assert!(
            (sine.displacement_from_acceleration(0.3) + 4.0 * (w * 0.3).sin() / (w * w)).abs()
                < 1e-15
        );
    }

    #[test]
    fn sine_derivatives_match_finite_differences() {
        let f = TimeFunction::Sine {
            amplitude: 2.0,
            frequency: 3.0,
            phase: 0.4,
        };
        let (t, h) = (0.123, 1e-5);
        let d1 = (f.value(t + h) - f.value(t - h)) / (2.0 * h);
        let d2 = (f.value(t + h) - 2.0 * f.value(t) + f.value(t - h)) / (h * h);
        assert!((f.derivative(t) - d1).abs() < 1e-6 * d1.abs());
        assert!((f.second_derivative(t) - d2).abs() < 1e-4 * d2.abs());
    }
}
