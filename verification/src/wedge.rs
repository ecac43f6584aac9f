//! The quasi-static frictionless wedge (docs/method.md section 7, docs/verification.md
//! section 3): static contact solves of a half-model punch scene at several depths,
//! the load P and contact half-width a against P = E* a tan(theta), and the depth
//! below the deformed surface at the datums b against the half-plane's.

use crate::exact::wedge::Wedge;
use pqcontact::analysis::static_contact::StaticContactSolver;
use pqcontact::error::{Error, Result};
use pqcontact::scene::{ContactNormalSection, PlaneKindSection, Scene, SceneFile};
use serde::Serialize;

/// One depth of a wedge study.
#[derive(Debug, Clone, Serialize)]
pub struct WedgePoint {
    pub t: f64,
    /// Indentation depth delta: the apex below the undeformed surface.
    pub depth: f64,
    /// Load of the full wedge: twice the half model's vertical contact force.
    pub load: f64,
    /// Outermost closed and first open contact node (x from the apex, undeformed).
    pub last_closed: f64,
    pub first_open: f64,
    /// Half-width from the gaps of the first two open nodes ([`edge_from_gaps`]).
    pub half_width: f64,
    /// Length of the element across the edge, first_open - last_closed.
    pub edge_element: f64,
    /// E* a tan(theta) with a = `half_width`.
    pub exact_load: f64,
    /// load / exact_load.
    pub ratio: f64,
    /// The same ratio with a = first_open and a = last_closed (bounds on a).
    pub ratio_bounds: [f64; 2],
    pub closed: usize,
    /// LCP complementarity residual.
    pub residual: f64,
    /// Closed nodes: (x, nodal vertical force / tributary length, p(x) exact).
    pub pressure: Vec<[f64; 3]>,
    /// For each datum b of [`DATUMS`] within the contact surface: (b, depth below
    /// the deformed surface at x = b, [`Wedge::datum_depth`] with a = `half_width`).
    pub datum: Vec<[f64; 3]>,
}

/// Distances b from the axis of the depth datums of docs/verification.md section 3.
pub const DATUMS: [f64; 2] = [10.0, 20.0];

/// The wedge problem of a punch scene: E* of its one block and the face slope next
/// to the apex (the lowest point) of its one rigid surface.
pub fn problem(raw: &SceneFile) -> Result<Wedge> {
    let bad = |m: &str| Error::Model(format!("a wedge study needs {m}"));
    let [block] = raw.blocks.as_slice() else {
        return Err(bad("exactly one block"));
    };
    let m = raw
        .materials
        .iter()
        .find(|m| m.name == block.material)
        .ok_or_else(|| bad("the block's material"))?;
    let nu = m
        .poisson
        .ok_or_else(|| bad("the block material's poisson"))?;
    let e_star = match block.kind {
        PlaneKindSection::PlaneStrain => m.youngs_modulus / (1.0 - nu * nu),
        PlaneKindSection::PlaneStress => m.youngs_modulus,
    };
    let [surface] = raw.rigid_surfaces.as_slice() else {
        return Err(bad("exactly one rigid surface"));
    };
    let apex = (0..surface.points.len())
        .min_by(|&i, &j| surface.points[i][1].total_cmp(&surface.points[j][1]))
        .ok_or_else(|| bad("a rigid surface with points"))?;
    let a = surface.points[apex];
    let b = [apex.wrapping_sub(1), apex + 1]
        .into_iter()
        .filter_map(|k| surface.points.get(k))
        .find(|p| p[0] > a[0])
        .ok_or_else(|| bad("a face to the right of the apex"))?;
    Ok(Wedge {
        e_star,
        tan_theta: (b[1] - a[1]) / (b[0] - a[0]),
    })
}

/// The scene with its punch faces at the slope `tan_theta`: the surface's points
/// scaled vertically about the apex, and its displacement d(t), by
/// tan_theta / tan_theta_0. In the small-slope theory the contact half-width at each
/// time is then unchanged and the load scales with the slope, so the ratio
/// P / (E* a tan(theta)) isolates the finite-slope effect.
pub fn with_slope(raw: &SceneFile, tan_theta: f64) -> Result<SceneFile> {
    if !(tan_theta.is_finite() && tan_theta > 0.0) {
        return Err(Error::Model(format!(
            "tan(theta) = {tan_theta}: must be positive and finite"
        )));
    }
    let factor = tan_theta / problem(raw)?.tan_theta;
    let mut out = raw.clone();
    let surface = &mut out.rigid_surfaces[0];
    let apex_y = surface
        .points
        .iter()
        .map(|p| p[1])
        .fold(f64::INFINITY, f64::min);
    for p in &mut surface.points {
        p[1] = apex_y + factor * (p[1] - apex_y);
    }
    for d in [&mut surface.displacement_x, &mut surface.displacement_y] {
        *d = d.as_ref().map(|f| f.scaled(factor));
    }
    Ok(out)
}

/// The scene with every rigid contact acting along `normal`: the punch face's
/// normal (the scene's default) or the body's, the small-slope (Signorini)
/// kinematics the formula P = E* a tan(theta) solves ([`ContactNormal`]).
///
/// [`ContactNormal`]: pqcontact::contact::ContactNormal
pub fn with_normal(raw: &SceneFile, normal: ContactNormalSection) -> SceneFile {
    let mut out = raw.clone();
    for c in &mut out.rigid_contacts {
        c.normal = normal;
    }
    out
}

/// Contact half-width from the gaps g1 < g2 of the first two open nodes x1 < x2.
/// Near a smooth contact edge the gap grows as (x - a)^(3/2) (the leading term of
/// [`Wedge::gap`], and of any frictionless contact with a bounded pressure at its
/// edge), so (x1 - a) = rho (x2 - a) with rho = (g1/g2)^(2/3):
/// a = (x1 - rho x2)/(1 - rho). Its error is the next term of the expansion, O(h^2/a)
/// for nodes h apart: on the exact profile it is below 1e-3 a for h <= 0.05 a
/// (tested below). It uses no amplitude, so it does not assume the load.
pub fn edge_from_gaps(x1: f64, g1: f64, x2: f64, g2: f64) -> f64 {
    let rho = (g1 / g2).powf(2.0 / 3.0);
    (x1 - rho * x2) / (1.0 - rho)
}

/// Static solves of the scene at each time of `times` ([`StaticContactSolver::solve`]):
/// load, half-width and pressure against the wedge solution. The scene is a half
/// model: the symmetry plane is the apex's x, every contact node lies on the
/// undeformed surface (the highest node y of the contact nodes) at x >= apex x.
pub fn study(raw: &SceneFile, file: &str, times: &[f64]) -> Result<Vec<WedgePoint>> {
    let wedge = problem(raw)?;
    let scene = Scene::from_raw(raw.clone(), file, "wedge")?;
    let model = &scene.model;
    let [surface] = model.contacts.surfaces().rigid.as_slice() else {
        unreachable!("problem() checked one surface")
    };
    let apex = surface
        .points()
        .iter()
        .copied()
        .min_by(|p, q| p[1].total_cmp(&q[1]))
        .expect("problem() checked points");
    // contacts in order of x from the apex, with their tributary lengths
    let mut order: Vec<(f64, usize)> = model
        .contacts
        .iter()
        .enumerate()
        .map(|(k, c)| (model.nodes[c.node].position[0] - apex[0], k))
        .collect();
    order.sort_by(|p, q| p.0.total_cmp(&q.0));
    let xs: Vec<f64> = order.iter().map(|o| o.0).collect();
    if xs.len() < 3 || xs[0].abs() > 1e-12 * model.length_scale() {
        return Err(Error::Model(format!(
            "{file}: a wedge study needs a half model with a contact node under the apex and at least three contact nodes"
        )));
    }
    let tributary: Vec<f64> = (0..xs.len())
        .map(|i| {
            let left = if i == 0 { 0.0 } else { xs[i] - xs[i - 1] };
            let right = xs.get(i + 1).map_or(0.0, |x| x - xs[i]);
            0.5 * (left + right)
        })
        .collect();
    let top = model
        .contacts
        .iter()
        .map(|c| model.nodes[c.node].position[1])
        .fold(f64::NEG_INFINITY, f64::max);
    let gap_tol = 1e-12 * model.length_scale();
    let solver = StaticContactSolver::new(model)?;
    let mut points = Vec::new();
    for &t in times {
        let sol = solver.solve(t, &scene.settings.lcp.lemke())?;
        let depth = top - (apex[1] + surface.offset(t)[1]);
        // vertical force on the punch: the node gets -n p_n, the punch n p_n
        let vertical: Vec<f64> = order
            .iter()
            .map(|&(_, k)| {
                let c = &sol.contacts[k];
                c.frame.normal[1] * c.normal_force
            })
            .collect();
        let gaps: Vec<f64> = order.iter().map(|&(_, k)| sol.contacts[k].gap).collect();
        let closed = gaps.iter().take_while(|&&g| g <= gap_tol).count();
        if closed == 0 || closed + 2 > xs.len() || gaps[closed..].iter().any(|&g| g <= gap_tol) {
            return Err(Error::Model(format!(
                "{file}: t = {t}: the contact zone is not one interval from the apex with two open nodes after it ({closed} closed of {})",
                xs.len()
            )));
        }
        let a = edge_from_gaps(xs[closed], gaps[closed], xs[closed + 1], gaps[closed + 1]);
        let load = 2.0 * vertical.iter().sum::<f64>();
        // u_y of the contact nodes, linearly interpolated at each datum x = b
        let u_y: Vec<f64> = order
            .iter()
            .map(|&(_, k)| {
                let node = model.contacts[k].node;
                model.dofs.dof(node, 1).map_or(0.0, |d| sol.u[d])
            })
            .collect();
        let datum = DATUMS
            .iter()
            .filter_map(|&b| {
                let i = xs.windows(2).position(|w| w[0] <= b && b <= w[1])?;
                let f = (b - xs[i]) / (xs[i + 1] - xs[i]);
                let u_b = (1.0 - f) * u_y[i] + f * u_y[i + 1];
                Some([b, depth + u_b, wedge.datum_depth(a, b)])
            })
            .collect();
        let pressure = (0..closed)
            .map(|i| [xs[i], vertical[i] / tributary[i], wedge.pressure(a, xs[i])])
            .collect();
        points.push(WedgePoint {
            t,
            depth,
            load,
            last_closed: xs[closed - 1],
            first_open: xs[closed],
            half_width: a,
            edge_element: xs[closed] - xs[closed - 1],
            exact_load: wedge.load(a),
            ratio: load / wedge.load(a),
            ratio_bounds: [
                load / wedge.load(xs[closed]),
                load / wedge.load(xs[closed - 1]),
            ],
            closed,
            residual: sol.residual,
            pressure,
            datum,
        });
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On the exact gap profile, two nodes h = 0.05 a apart anywhere past the edge
    /// give a to 1e-3 a (the O(h^2/a) bias of the 3/2-power law).
    #[test]
    fn edge_estimate_is_unbiased_to_second_order() {
        let wedge = Wedge {
            e_star: 1.0,
            tan_theta: 0.5,
        };
        let (a, h) = (1.7, 0.05 * 1.7);
        for f in [0.01, 0.3, 0.6, 0.99] {
            let (x1, x2) = (a + f * h, a + (1.0 + f) * h);
            let est = edge_from_gaps(x1, wedge.gap(a, x1), x2, wedge.gap(a, x2));
            assert!((est - a).abs() < 1e-3 * a, "{f}: {est}");
        }
    }
}
