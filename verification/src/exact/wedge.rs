//! A rigid 2-D wedge pressed into an elastic half-plane, frictionless, small slopes
//! (pqp-method.md section 7; Johnson-type solution). The wedge faces make the angle
//! theta with the undeformed surface; the contact is |x| < a.
//!
//! **Finite slopes.** The solver puts the frictionless force along the face normal,
//! so the surface also carries q = p tan(theta) sgn(x) outwards, and measures the gap
//! along that normal, so in contact w = delta - tan(theta) (|x| + u_x sgn(x)) (w the
//! downward displacement). With the half-plane surface relations (Johnson eq. 2.25,
//! c1 = (1 - 2 nu)(1 + nu)/E) u_x' = -c1 p - (2/(pi E*)) H[q] and
//! w' = -(2/(pi E*)) H[p] + c1 q, H the finite Hilbert transform over the contact,
//! the c1 terms cancel and the contact condition becomes
//! (2/(pi E*)) H[p] = tan(theta) sgn(x) [1 - (2/(pi E*)) H[q]]. Since H[q] is
//! O(tan(theta)) times H[p], the load at a given a departs from E* a tan(theta) at
//! second order in tan(theta), independently of nu.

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
}
