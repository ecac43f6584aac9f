//! The quasi-static frictionless wedge against P = E* a tan(theta) (docs/method.md
//! section 7, docs/verification.md section 3): static contact solves of
//! scenes/punch_quasistatic.toml (half model of a 100 x 100 block, 120 x 120 Q4
//! graded by 1.04 towards the apex, smallest element 0.0365) at t = 1, 2, 3, where
//! a = 0.5 to 2 (domain / a >= 50), with the punch face's normal (the model) and
//! the body's (the formula's small-slope kinematics), and a slow dynamic punch
//! against the static solve. About 12 to 20 s in the test profile.

use pqcontact::analysis::static_contact::StaticContactSolver;
use pqcontact::run::simulate;
use pqcontact::scene::{ContactNormalSection, Scene, SceneFile};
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
    study_of(&raw, &path, tan_theta, ContactNormalSection::Surface)
}

/// The wedge study of `raw` at the slope `tan_theta` with the contact kinematics
/// `normal`, checking the edge estimate and the LCP residual at every depth.
fn study_of(
    raw: &SceneFile,
    path: &str,
    tan_theta: f64,
    normal: ContactNormalSection,
) -> Vec<WedgePoint> {
    let raw = wedge::with_normal(&wedge::with_slope(raw, tan_theta).unwrap(), normal);
    let points = wedge::study(&raw, path, &TIMES).unwrap();
    for p in &points {
        println!(
            "{normal:?} tan(theta) {tan_theta}: t {} depth {:.4} P {:.4} a {:.4} ({:.4}..{:.4}) E* a tan(theta) {:.4} ratio {:.4}",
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
/// formula for that reason (the body-normal kinematics below removes it).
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

/// The shipped scene on the nested coarser mesh: 60 x 60 Q4 graded by
/// 1.0816 = 1.04^2, each element two of the shipped mesh's along each axis.
fn coarse() -> (SceneFile, String) {
    let (mut raw, path) = shipped();
    let block = &mut raw.blocks[0];
    (block.nx, block.ny) = (Some(60), Some(60));
    let grading = block.grading.as_mut().unwrap();
    (grading.ratio_x, grading.ratio_y) = (1.0816, 1.0816);
    (raw, path)
}

/// With the small-slope kinematics the formula assumes (`normal = "body"`: force
/// and gap along the body's normal, the gap linearised at the undeformed
/// abscissa), the shipped slope tan(theta) = 0.5 matches P = E* a tan(theta), the
/// issue's acceptance being 5%. The ratio is asserted within 2% of 1 on two meshes:
/// measured 1.0062, 1.0065, 1.0035 (60 x 60) and 1.0011, 1.0010, 0.9995
/// (120 x 120, shipped) at t = 1, 2, 3; the mesh halving changes it by at most
/// 0.0055 (and by 0.0064 more on 240 x 240, measured with the `wedge` subcommand:
/// the sub-element edge estimate, not a steady drift, dominates), so the
/// discretisation error is below 1% and 2% leaves it a factor of 2 and stays
/// inside the 5%. That problem is linear in tan(theta) (with_slope scales the
/// gaps), so the load over tan(theta) at 0.5 equals that at 0.05 to round-off
/// (asserted 1e-9, the LCP pivots being the same).
#[test]
fn body_normal_load_matches_the_wedge_formula_at_the_shipped_slope() {
    let body = ContactNormalSection::Body;
    let (raw, path) = shipped();
    let fine = study_of(&raw, &path, 0.5, body);
    let (raw_c, path_c) = coarse();
    let coarse = study_of(&raw_c, &path_c, 0.5, body);
    let small = study_of(&raw, &path, 0.05, body);
    for ((f, c), s) in fine.iter().zip(&coarse).zip(&small) {
        assert!((f.ratio - 1.0).abs() < 0.02, "t = {}: {}", f.t, f.ratio);
        assert!((c.ratio - 1.0).abs() < 0.02, "t = {}: {}", c.t, c.ratio);
        assert!((f.ratio - c.ratio).abs() < 0.01, "t = {}", f.t);
        assert!(
            (f.load / 0.5 / (s.load / 0.05) - 1.0).abs() < 1e-9,
            "t = {}",
            f.t
        );
    }
}

/// The depth datum (docs/verification.md section 3): with the body-normal kinematics
/// the depth of the apex below the deformed surface at x = b = 10 and 20 matches
/// the half-plane's (2/(pi E*)) int p ln((b^2 - s^2)/s^2) ds at the computed a
/// within 2% (measured 0.9921 to 0.9991 at t = 1, 2, 3: lowest at b = 20, where
/// the block, 100 deep on a fixed base, departs most from a half-plane), while the
/// depth below the undeformed surface, 3 at t = 3, is that of the finite block
/// (at a given load the half-plane has no finite depth): a load at a given depth
/// is only defined with its datum.
#[test]
fn depth_below_a_datum_matches_the_half_plane() {
    let (raw, path) = shipped();
    for p in study_of(&raw, &path, 0.5, ContactNormalSection::Body) {
        assert_eq!(p.datum.len(), 2, "both datums on the surface");
        for [b, fe, exact] in &p.datum {
            println!("t {}: b {b}: depth {fe:.4}, half-plane {exact:.4}", p.t);
            assert!((fe / exact - 1.0).abs() < 0.02, "t = {}, b = {b}", p.t);
            assert!(*fe < p.depth, "the surface at b has sunk in");
        }
    }
}

/// The static solve is the slow-punch limit of the time-stepping solver, with
/// either contact kinematics (the body-normal gap updated by delta - m . dd each
/// step): the scene run as a punch at V = 1 cm/s (V/c_s = 0.005, dt = 0.01, on a
/// coarser 40 x 40 mesh graded by 1.15 to keep it short) has the total normal
/// force of the static solve at t = 0.5, 1, 1.5, 2 within 3% (measured within 1.3%
/// with either: the start-up transient's elastic waves, undamped, oscillate about
/// it).
#[test]
fn slow_punch_follows_the_static_solution() {
    for normal in [ContactNormalSection::Surface, ContactNormalSection::Body] {
        let (raw, path) = shipped();
        let mut raw = wedge::with_normal(&raw, normal);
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
                let sol = solver.solve(r.t, &scene.settings.lcp.lemke())?;
                let fixed: f64 = sol.contacts.iter().map(|c| c.normal_force).sum();
                println!(
                    "{normal:?} t {:.2}: dynamic {dynamic:.4}, static {fixed:.4}, ratio {:.4}",
                    r.t,
                    dynamic / fixed
                );
                assert!((dynamic / fixed - 1.0).abs() < 0.03, "t = {}", r.t);
                checked += 1;
            }
            Ok(())
        });
        assert!(err.is_none(), "{err:?}");
        assert_eq!(checked, 4);
    }
}
