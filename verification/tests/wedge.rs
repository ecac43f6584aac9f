//! The quasi-static frictionless wedge against P = E* a tan(theta) (pqp-method.md
//! section 7, verification.md section 3): static contact solves of
//! scenes/punch_quasistatic.toml (half model of a 100 x 100 block, 120 x 120 Q4
//! graded by 1.04 towards the apex, smallest element 0.0365) at t = 1, 2, 3, where
//! a = 0.5 to 2 (domain / a >= 50), and a slow dynamic punch against the static
//! solve. About 9 s in the test profile.

use pqcontact::run::simulate;
use pqcontact::scene::{Scene, SceneFile};
use pqcontact::static_contact::StaticContactSolver;
use pqcontact_verification::wedge::{self, WedgePoint};

const TIMES: [f64; 3] = [1.0, 2.0, 3.0];

fn shipped() -> (SceneFile, String) {
    let path = format!(
        "{}/../scenes/punch_quasistatic.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let raw = SceneFile::parse(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
    (raw, path)
}

fn study(tan_theta: f64) -> Vec<WedgePoint> {
    let (raw, path) = shipped();
    let raw = wedge::with_slope(&raw, tan_theta).unwrap();
    let points = wedge::study(&raw, &path, &TIMES).unwrap();
    for p in &points {
        println!(
            "tan(theta) {tan_theta}: t {} depth {:.4} P {:.4} a {:.4} ({:.4}..{:.4}) E* a tan(theta) {:.4} ratio {:.4}",
            p.t, p.depth, p.load, p.half_width, p.last_closed, p.first_open, p.exact_load, p.ratio
        );
        // the edge estimate is a sub-element position of the edge: past the last
        // closed node or, when that node carries little force, at most half an
        // element behind it (measured 0.23 of an element at most)
        assert!(
            p.half_width < p.first_open && p.half_width > p.last_closed - 0.5 * p.edge_element,
            "{p:?}"
        );
        assert!(p.residual < 1e-12);
    }
    points
}

/// Small slope, where the half-plane theory holds (tan(theta) = 0.05): the load
/// matches E* a tan(theta) within 1% at every depth (measured 0.9998 to 1.0011; the
/// issue's acceptance is 5%). The contact pressure follows the arccosh profile
/// within 3% between x = 0.1 a and 0.9 a (the nodal force over the tributary
/// length is a smeared sample of a profile with a log singularity at the apex and
/// a square-root edge, hence the margin; measured within 0.81%).
#[test]
fn small_slope_load_matches_the_wedge_formula() {
    for p in study(0.05) {
        assert!(
            (p.ratio - 1.0).abs() < 0.01,
            "t = {}: ratio {}",
            p.t,
            p.ratio
        );
        for [x, fe, exact] in &p.pressure {
            if (0.1..=0.9).contains(&(x / p.half_width)) {
                assert!((fe / exact - 1.0).abs() < 0.03, "x = {x}: {fe} vs {exact}");
            }
        }
    }
}

/// Finite slopes: with the contact force normal to the face (a horizontal traction
/// q = p tan(theta)) and the gap measured along that normal, the small-slope
/// solution changes only at second order in tan(theta) (exact/wedge.rs). The
/// deficit 1 - ratio, averaged over the depths, must be below 0.5% at 0.05 and
/// grow between 4.5 and 8 times from 0.2 to 0.5 (6.25 for a pure tan^2 law, 2.5
/// for a linear one; measured 0.013 and 0.075, factor 5.9). At the shipped
/// tan(theta) = 0.5 the ratio is 0.92 to 0.93, outside the 5% of the small-slope
/// formula for that reason.
#[test]
fn finite_slope_deficit_is_second_order() {
    let deficit = |s: f64| {
        let points = study(s);
        1.0 - points.iter().map(|p| p.ratio).sum::<f64>() / points.len() as f64
    };
    let (d0, d1, d2) = (deficit(0.05), deficit(0.2), deficit(0.5));
    println!("deficits: {d0:.5} {d1:.5} {d2:.5}, factor {:.3}", d2 / d1);
    assert!(d0.abs() < 0.005, "{d0}");
    assert!(d1 > 0.0 && (4.5..8.0).contains(&(d2 / d1)), "{d1} {d2}");
}

/// The static solve is the slow-punch limit of the time-stepping solver: the scene
/// run as a punch at V = 1 cm/s (V/c_s = 0.005, dt = 0.01, on a coarser 40 x 40
/// mesh graded by 1.15 to keep it short) has the total normal force of the static
/// solve at t = 0.5, 1, 1.5, 2 within 3% (measured within 1.3%: the start-up
/// transient's elastic waves, undamped, oscillate about it).
#[test]
fn slow_punch_follows_the_static_solution() {
    let (mut raw, path) = shipped();
    let block = &mut raw.blocks[0];
    (block.nx, block.ny) = (Some(40), Some(40));
    let grading = block.grading.as_mut().unwrap();
    (grading.ratio_x, grading.ratio_y) = (1.15, 1.15);
    raw.time.t_end = 2.0;
    let scene = Scene::from_raw(raw, &path, "slow").unwrap();
    let solver = StaticContactSolver::new(&scene.model).unwrap();
    let mut checked = 0;
    let (_, err) = simulate(&scene, |_, r| {
        if r.step > 0 && r.step % 50 == 0 {
            let dynamic: f64 = r.contacts.iter().map(|c| c.normal_force).sum();
            let sol = solver.solve(r.t, &scene.lemke)?;
            let fixed: f64 = sol.contacts.iter().map(|c| c.normal_force).sum();
            println!("t {:.2}: dynamic {dynamic:.4}, static {fixed:.4}", r.t);
            assert!((dynamic / fixed - 1.0).abs() < 0.03, "t = {}", r.t);
            checked += 1;
        }
        Ok(())
    });
    assert!(err.is_none(), "{err:?}");
    assert_eq!(checked, 4);
}
