//! The paper's rigid triangular punch (Fig. 8, Figs. 9-10): a rigid wedge with
//! friction pushed into a plane-strain Q4 block, half model.

use crate::shipped;
use pqcontact::contact::Law;
use pqcontact::run::{simulate, Totals};
use pqcontact::scene::Scene;

/// (t, total normal force -sum p_n, totals) at every step.
fn run(scene: &Scene) -> (pqcontact::io::output::Summary, Vec<(f64, f64, Totals)>) {
    let mut out = Vec::new();
    let (summary, err) = simulate(scene, |_, r| {
        let t = Totals::of(r);
        out.push((r.t, -t.normal, t));
        Ok(())
    });
    assert!(err.is_none(), "{err:?}");
    (summary, out)
}

/// Least-squares line through (t, F) for t >= t0: (slope, R^2).
fn fit(points: &[(f64, f64, Totals)], t0: f64) -> (f64, f64) {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.0 >= t0)
        .map(|p| (p.0, p.1))
        .collect();
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q.0).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    );
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let syy: f64 = p.iter().map(|q| (q.1 - my).powi(2)).sum();
    (sxy / sxx, sxy * sxy / (sxx * syy))
}

/// No node penetrates the punch beyond round-off (1e-12 cm; measured 2e-15), the
/// total normal force grows about linearly in time (R^2 > 0.99 of a line over
/// t >= 0.005 s; measured 0.998 and 0.997), friction lowers it slightly (measured
/// 2139.6 against 2195.9 at t = 0.03: between 0% and 10% lower), frictionless
/// contacts never stick or slip, and with mu = 0.3 both stick and slip occur.
#[test]
fn punch_force_grows_linearly_and_friction_lowers_it() {
    let (s0, f0) = run(&shipped("punch_frictionless"));
    let (s1, f1) = run(&shipped("punch_friction"));
    for s in [&s0, &s1] {
        for c in &s.contacts {
            assert!(
                c.max_penetration <= 1e-12,
                "{}: {}",
                c.name,
                c.max_penetration
            );
        }
        assert!(s.lcp.max_complementarity_residual < 1e-10);
    }
    for f in [&f0, &f1] {
        let (slope, r2) = fit(f, 0.005);
        assert!(slope > 0.0 && r2 > 0.99, "slope {slope}, R^2 {r2}");
    }
    let (end0, end1) = (f0.last().unwrap().1, f1.last().unwrap().1);
    assert!(end1 < end0 && end1 > 0.9 * end0, "{end1} vs {end0}");
    assert!(f0.iter().all(|p| p.2.slip == 0));
    assert!(f1.iter().any(|p| p.2.slip > 0) && f1.iter().any(|p| p.2.stick > 1));
    // the contact zone widens as the punch goes in
    assert!(f0.last().unwrap().2.open < f0[1].2.open);
}

/// The node on the symmetry plane is held in x, so it keeps only its normal row
/// (B keeps full row rank) and is frictionless; every other top node is a
/// frictional contact. The apex node stays closed throughout.
#[test]
fn symmetry_node_is_frictionless() {
    let scene = shipped("punch_friction");
    let axis = scene.model.node_index("body.110").unwrap();
    for c in &scene.model.contacts {
        let expected = if c.node == axis {
            Law::Frictionless
        } else {
            Law::Coulomb { mu: 0.3 }
        };
        assert_eq!(c.law, expected, "{}", c.name);
    }
    let (s, _) = run(&scene);
    let axis_contact = s
        .contacts
        .iter()
        .find(|c| c.name == "punch.body.110")
        .unwrap();
    // closed from t = 0 (the apex touches it) to the end
    assert_eq!(axis_contact.closed_intervals, vec![(0.0, None)]);
}

/// Fig. 9: `deformed.svg` has one panel per third of the run (t = 0.01, 0.02, 0.03),
/// each with the 100 elements drawn twice (undeformed and deformed), the two punch
/// faces, and the 11 contact nodes as markers; the deformed apex node sits on the
/// punch: at the end its displacement is the punch's, -V t = -3, to 1e-12.
#[test]
fn deformed_shapes_figure() {
    let dir = std::env::temp_dir().join(format!("pqcontact-fig9-{}", std::process::id()));
    let scene = shipped("punch_friction");
    pqcontact::run::run_to_dir(&scene, &dir, |_, _| (), &Default::default()).unwrap();
    let svg = std::fs::read_to_string(dir.join("deformed.svg")).unwrap();
    for t in ["t = 0.0100", "t = 0.0200", "t = 0.0300"] {
        assert!(svg.contains(t), "{t}");
    }
    assert_eq!(svg.matches("<polyline").count(), 3 * (2 * 100 + 2));
    assert_eq!(svg.matches("<circle").count(), 3 * 11);
    let _ = std::fs::remove_dir_all(&dir);
    let mut sim = scene.simulation().unwrap();
    for _ in 0..scene.steps() {
        sim.step().unwrap();
    }
    let apex = scene.model.node_index("body.110").unwrap();
    let uy = sim.state().u[scene.model.dofs.dof(apex, 1).unwrap()];
    assert!((uy + 3.0).abs() < 1e-12, "apex u_y {uy}");
}

/// With a lumped mass and no damping the step updates K u by the K du of its solved
/// system (src/time/products.rs `Products::update`) instead of a product with K: over
/// 63 updated steps the strain energy it reports stays u^T K u / 2 from the state
/// to 1e-12 relative (round-off of the solves: about 1e-15 a step), and so at the
/// 64th step, which recomputes K u.
#[test]
fn updated_stiffness_product_matches_direct() {
    let scene = shipped("punch_friction");
    let mut sim = scene.simulation().unwrap();
    for step in 1..=64 {
        let report = sim.step().unwrap();
        let u = &sim.state().u;
        let direct =
            pqcontact::fem::assembly::half_quadratic_form(scene.model.stiffness.as_ref(), u);
        let rel = (report.strain_energy - direct).abs() / direct;
        assert!(
            rel < 1e-12,
            "step {step}: {} vs {direct} ({rel:e})",
            report.strain_energy
        );
    }
}
