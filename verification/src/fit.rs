//! Fitted convergence rates and Richardson extrapolation (docs/verification.md: observed
//! orders of the convergence studies).

/// Least-squares slope of ln(y) against ln(x): the observed order p of y ~ C x^p.
pub fn log_slope(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<(f64, f64)> = points.iter().map(|&(x, y)| (x.ln(), y.ln())).collect();
    let n = logs.len() as f64;
    let mx = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let my = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// Root mean square of a - b.
pub fn rms_difference(a: &[f64], b: &[f64]) -> f64 {
    let s: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    (s / a.len().max(1) as f64).sqrt()
}

/// Largest |a - b|.
pub fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Largest |a|.
pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Order observed from three levels refined by `ratio`:
/// p = ln(|q0 - q1| / |q1 - q2|) / ln(ratio), with |.| the RMS over the samples.
pub fn three_level_order(q: [&[f64]; 3], ratio: f64) -> f64 {
    (rms_difference(q[0], q[1]) / rms_difference(q[1], q[2])).ln() / ratio.ln()
}

/// Richardson extrapolation of the finest level: q_f + (q_f - q_m) / (ratio^p - 1).
pub fn richardson(medium: &[f64], fine: &[f64], ratio: f64, order: f64) -> Vec<f64> {
    let k = 1.0 / (ratio.powf(order) - 1.0);
    fine.iter()
        .zip(medium)
        .map(|(f, m)| f + k * (f - m))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// q(x) = 1 + 3 x^2 sampled at x = 0.4, 0.2, 0.1: the three-level order is
    /// exactly 2, the extrapolation exactly 1, the slope of 3 x^2 exactly 2.
    #[test]
    fn exact_on_a_power_law() {
        let q = |x: f64| vec![1.0 + 3.0 * x * x, 2.0 - x * x];
        let (a, b, c) = (q(0.4), q(0.2), q(0.1));
        let p = three_level_order([&a, &b, &c], 2.0);
        assert!((p - 2.0).abs() < 1e-12, "{p}");
        let r = richardson(&b, &c, 2.0, p);
        assert!((r[0] - 1.0).abs() < 1e-12 && (r[1] - 2.0).abs() < 1e-12);
        let pts: Vec<(f64, f64)> = [0.4, 0.2, 0.1].map(|x: f64| (x, 3.0 * x * x)).to_vec();
        assert!((log_slope(&pts) - 2.0).abs() < 1e-12);
    }
}
