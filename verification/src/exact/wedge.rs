//! A rigid 2-D wedge pressed into an elastic half-plane, frictionless, small slopes
//! (docs/method.md section 7; Johnson-type solution). The wedge faces make the angle
//! theta with the undeformed surface; the contact is |x| < a.
//!
//! **Finite slopes.** The solver puts the frictionless force along the face normal,
//! so the surface also carries q = p tan(theta) sgn(x) outwards, and measures the gap
//! along that normal, so in contact w = delta - tan(theta) (|x| + u_x sgn(x)) (w the
//! downward displacement). With the half-plane surface relations (Johnson eq. 2.25,
//! c1 = (1 - 2 nu)(1 + nu)/E) u_x' = -c1 p - (2/(pi E*)) H(q) and
//! w' = -(2/(pi E*)) H(p) + c1 q, H the finite Hilbert transform over the contact,
//! the c1 terms cancel and the contact condition becomes
//! (2/(pi E*)) H(p) = tan(theta) sgn(x) [1 - (2/(pi E*)) H(q)]. Since H(q) is
//! O(tan(theta)) times H(p), the load at a given a departs from E* a tan(theta) at
//! second order in tan(theta), independently of nu. The formula's own kinematics,
//! force and gap along the body's normal with the gap linearised at the undeformed
//! abscissa, w = delta - tan(theta) |x|, and no shear traction, is the contact
//! option `normal = "body"` (src/contact/mod.rs, ContactNormal::Body).

/// The wedge problem: plane-strain modulus E* = E/(1 - nu^2) (E for plane stress)
/// and the face slope tan(theta).
#[derive(Debug, Clone, Copy)]
pub struct Wedge {
    pub e_star: f64,
    pub tan_theta: f64,
}

impl Wedge {
    /// Contact pressure p(x) = (E* tan(theta)/pi) arccosh(a/|x|) for |x| < a, else 0.
    pub fn pressure(&self, a: f64, x: f64) -> f64 {
        let x = x.abs();
        if x >= a {
            return 0.0;
        }
        self.e_star * self.tan_theta / std::f64::consts::PI * (a / x).acosh()
    }

    /// Load per unit thickness P = E* a tan(theta), the integral of p(x) over |x| < a.
    pub fn load(&self, a: f64) -> f64 {
        self.e_star * a * self.tan_theta
    }

    /// Gap between the face and the deformed surface outside the contact, |x| > a:
    /// g(x) = (2 tan(theta)/pi) [|x| arccos(a/|x|) - a arccosh(|x|/a)], the integral of
    /// its slope (2 tan(theta)/pi) arccos(a/|x|) from the edge (the slope of the wedge
    /// minus that of the surface, (2 tan(theta)/pi) arcsin(a/|x|)). Near the edge
    /// g = (4 tan(theta)/(3 pi)) sqrt(2/a) (|x| - a)^(3/2) + O((|x| - a)^(5/2)).
    pub fn gap(&self, a: f64, x: f64) -> f64 {
        let x = x.abs();
        if x <= a {
            return 0.0;
        }
        2.0 * self.tan_theta / std::f64::consts::PI * (x * (a / x).acos() - a * (x / a).acosh())
    }

    /// Depth of the apex below the deformed surface at |x| = b > a, the depth datum
    /// of docs/method.md section 7: with the half-plane surface displacement
    /// w(x) = -(2/(pi E*)) int p(s) ln|x - s| ds + C,
    /// delta_b = w(0) - w(b) = (2/(pi E*)) int_0^a p(s) ln((b^2 - s^2)/s^2) ds
    /// = (2 tan(theta)/pi^2) int_0^inf v ln((b^2 - s^2)/s^2) a sech(v) tanh(v) dv,
    /// s = a sech(v) (so arccosh(a/s) = v), by the midpoint rule on v < 60 (the
    /// integrand is O(v^2) at 0 and O(v^2 e^-v) at infinity). For b >> a it tends
    /// to (2P/(pi E*)) [1 + ln(2b/a)].
    pub fn datum_depth(&self, a: f64, b: f64) -> f64 {
        let (n, v_max) = (60_000, 60.0);
        let h = v_max / n as f64;
        let integral: f64 = (0..n)
            .map(|k| {
                let v = (k as f64 + 0.5) * h;
                let s = a / v.cosh();
                v * ((b * b - s * s) / (s * s)).ln() * s * v.tanh() * h
            })
            .sum();
        2.0 * self.tan_theta / (std::f64::consts::PI * std::f64::consts::PI) * integral
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WEDGE: Wedge = Wedge {
        e_star: 1098.901,
        tan_theta: 0.5,
    };

    /// The midpoint rule on p (log-singular at 0, integrable) recovers P to 1e-4
    /// with 10^5 panels (its error is O(h log h)).
    #[test]
    fn pressure_integrates_to_the_load() {
        let (a, n) = (2.0, 100_000);
        let h = 2.0 * a / n as f64;
        let total: f64 = (0..n)
            .map(|k| WEDGE.pressure(a, -a + (k as f64 + 0.5) * h) * h)
            .sum();
        assert!((total / WEDGE.load(a) - 1.0).abs() < 1e-4, "{total}");
    }

    /// g is continuous at the edge, its slope tends to tan(theta) far away, and the
    /// 3/2-power edge term is its limit: g / term -> 1 as x -> a (to 1e-4 at
    /// x - a = 1e-4 a).
    #[test]
    fn gap_has_the_edge_and_far_field_limits() {
        let a = 2.0;
        assert_eq!(WEDGE.gap(a, a), 0.0);
        let far = (WEDGE.gap(a, 2e4) - WEDGE.gap(a, 1e4)) / 1e4;
        assert!((far / WEDGE.tan_theta - 1.0).abs() < 1e-3, "{far}");
        let d = 1e-4 * a;
        let term =
            4.0 * WEDGE.tan_theta / (3.0 * std::f64::consts::PI) * (2.0 / a).sqrt() * d.powf(1.5);
        assert!((WEDGE.gap(a, a + d) / term - 1.0).abs() < 1e-4);
    }

    /// Far from the contact the datum depth tends to the log form
    /// (2P/(pi E*)) [1 + ln(2b/a)], to O((a/b)^2) (1e-4 at b = 100 a).
    #[test]
    fn datum_depth_has_the_log_far_field() {
        let a = 2.0;
        let b = 100.0 * a;
        let log = 2.0 * WEDGE.load(a) / (std::f64::consts::PI * WEDGE.e_star)
            * (1.0 + (2.0 * b / a).ln());
        let exact = WEDGE.datum_depth(a, b);
        assert!((exact / log - 1.0).abs() < 1e-4, "{exact} vs {log}");
    }

    /// docs/verification.md section 3's sink-in numbers at depth 3, tan(theta) = 0.5:
    /// P = 1878.8 for the datum b = 10 and 1372.9 for b = 20, i.e. a = P/(E* tan)
    /// = 3.4194 and 2.4986; the exact datum depth at those a is 3 to the 5 digits
    /// of the loads (2e-4).
    #[test]
    fn documented_sink_in_loads_are_at_depth_three() {
        for (load, b) in [(1878.8, 10.0), (1372.9, 20.0)] {
            let a = load / (WEDGE.e_star * WEDGE.tan_theta);
            let depth = WEDGE.datum_depth(a, b);
            println!("b = {b}: a = {a:.4}, datum depth {depth:.5}");
            assert!((depth / 3.0 - 1.0).abs() < 2e-4, "b = {b}: {depth}");
        }
    }
}
