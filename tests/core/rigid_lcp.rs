//! Rigid bodies with dependent contact rows, solved in the reaction form
//! (docs/method.md section 5.13), and body-to-body contact: a box on two corners,
//! the tilting box, an oblique impact of two discs, a stack of boxes; against the
//! closed-form answers (the formulas of verification/src/exact/rigid.rs).

use crate::repo_path;
use pqcontact::scene::Scene;

const G: f64 = 9.81;

/// The scene `name` of scenes/rigid/ with each `(from, to)` edit made.
fn edited(name: &str, edits: &[(&str, &str)]) -> Scene {
    let mut t = std::fs::read_to_string(repo_path(&format!("scenes/rigid/{name}.toml"))).unwrap();
    for (from, to) in edits {
        assert!(t.contains(from), "test edit `{from}` not found");
        t = t.replacen(from, to, 1);
    }
    Scene::from_toml(&t, &format!("{name}.toml"), name).unwrap()
}

fn column(run: &pqcontact::Run, name: &str) -> Vec<f64> {
    run.history
        .numbers(name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .to_vec()
}

/// The box of box_slide.toml released at rest: four contact rows on three dofs
/// (equal tangent rows). Statics: the two normal forces add up to m g and the
/// tangential ones to 0 at every step after t = 0, to 1e-10 (the step's equilibrium is solved to round-off
/// of m g = 9.81; 1e-10 leaves room for the LCP's pivoting), zero penetration
/// (gaps >= -1e-14, round-off of positions of order 0.1) and zero velocity (below
/// 1e-12: the constraint is exact on displacements, the velocity is its
/// difference quotient), at every step over 1 s.
#[test]
fn box_on_two_corners_rests() {
    let scene = edited(
        "box_slide",
        &[("velocity = [2.0, 0.0]", "velocity = [0.0, 0.0]")],
    );
    let run = pqcontact::run(&scene);
    assert_eq!(run.summary.status, "complete", "{:?}", run.summary.error);
    let t = column(&run, "t");
    let n0 = column(&run, "floor.box.v0.normal_force");
    let n1 = column(&run, "floor.box.v1.normal_force");
    let t0 = column(&run, "floor.box.v0.tangential_force");
    let t1 = column(&run, "floor.box.v1.tangential_force");
    let (g0, g1) = (
        column(&run, "floor.box.v0.gap"),
        column(&run, "floor.box.v1.gap"),
    );
    let (vx, vy, om) = (
        column(&run, "box.vx"),
        column(&run, "box.vy"),
        column(&run, "box.omega"),
    );
    for k in 0..t.len() {
        // history's t = 0 row records no contact forces (the resting forces at
        // t = 0 enter the first step only)
        assert!(
            k == 0 || (n0[k] + n1[k] + G).abs() < 1e-10,
            "t {}: {} {}",
            t[k],
            n0[k],
            n1[k]
        );
        assert!(
            k == 0 || (t0[k] + t1[k]).abs() < 1e-10,
            "t {}: {} {}",
            t[k],
            t0[k],
            t1[k]
        );
        assert!(
            g0[k] >= -1e-14 && g1[k] >= -1e-14,
            "t {}: {} {}",
            t[k],
            g0[k],
            g1[k]
        );
        let v = vx[k].abs().max(vy[k].abs()).max(om[k].abs());
        assert!(v < 1e-12, "t {}: velocity {v:e}", t[k]);
    }
}

/// Stop time and distance: the first step after which x no longer changes
/// (round-off of x: 1e-13).
fn stop(run: &pqcontact::Run) -> (f64, f64) {
    let (t, x) = (column(run, "t"), column(run, "box.x"));
    let k = (1..x.len())
        .find(|&k| (x[k] - x[k - 1]).abs() < 1e-13)
        .expect("the box stops");
    (t[k - 1], x[k - 1])
}

/// The box of box_slide.toml, v0 = 2, mu = 0.3, on two corners: it stops at
/// v0 / (mu g) after v0^2 / (2 mu g), within 1% (the stop falls within a step,
/// 0.15% of t_stop at dt = 1e-3, the distance within the step's arc), and does not
/// tip: both corners stay closed (gaps within 1e-12 of 0 at every step: zero
/// penetration on the displacement level, no lift-off), the angle stays below 1e-12.
#[test]
fn box_slides_to_rest_on_two_corners() {
    let (v0, mu) = (2.0, 0.3);
    let (t_exact, d_exact) = (v0 / (mu * G), v0 * v0 / (2.0 * mu * G));
    let run = pqcontact::run(&edited("box_slide", &[]));
    assert_eq!(run.summary.status, "complete", "{:?}", run.summary.error);
    let (t, d) = stop(&run);
    let (et, ed) = ((t - t_exact).abs() / t_exact, (d - d_exact).abs() / d_exact);
    assert!(et < 0.01 && ed < 0.01, "t {t} ({et:e}) d {d} ({ed:e})");
    for gap in ["floor.box.v0.gap", "floor.box.v1.gap"] {
        let worst = column(&run, gap).iter().fold(0.0f64, |m, g| m.max(g.abs()));
        assert!(worst < 1e-12, "{gap} {worst:e}");
    }
    let angle = column(&run, "box.angle")
        .iter()
        .fold(0.0f64, |m, a| m.max(a.abs()));
    assert!(angle < 1e-12, "angle {angle:e}");
}

/// The tilting box (w / H = 0.5, load m g tan(theta) with tan(theta) = 0.25 t):
/// the box first moves at tan(theta) = min(mu, w / H). Checked: no motion at all
/// before that time (|x|, |angle| < 1e-12), and after it the predicted kind of
/// motion within 0.1 s (tan(theta) 0.025 past the threshold: the excess moment or
/// force grows from zero, so the motion starts slowly). mu = 0.6 > w / H tips:
/// angle below -1e-6 (clockwise about the right corner), the left corner open, the
/// right one closed (1e-8: the steps' linearisation of the rotation,
/// dphi^2 |r| / 2 summed, is 3e-8 at most; measured 4e-10) and moved by less than
/// 3e-8 m, the same bound (a slide moves both corners alike, by the centroid's
/// 2.7e-4 m; measured 1.5e-9: the box tips without rocking, the left corner open
/// from t = 2.001 s on). mu = 0.4 < w / H slides: x beyond 1e-6, the angle
/// below 1e-12 and both corners closed (gaps below 1e-12).
#[test]
fn tilting_box_tips_or_slides_by_mu_against_w_over_h() {
    for mu in [0.6, 0.4] {
        let scene = edited(
            "tilting_box",
            &[("friction = 0.6", &format!("friction = {mu}"))],
        );
        let run = pqcontact::run(&scene);
        assert_eq!(run.summary.status, "complete", "{:?}", run.summary.error);
        let threshold = f64::min(mu, 0.5) / 0.25;
        let t = column(&run, "t");
        let (x, angle) = (column(&run, "box.x"), column(&run, "box.angle"));
        let g0 = column(&run, "floor.box.v0.gap");
        let g1 = column(&run, "floor.box.v1.gap");
        for k in (0..t.len()).filter(|&k| t[k] < threshold) {
            assert!(
                x[k].abs() < 1e-12 && angle[k].abs() < 1e-12,
                "mu {mu}: moved at t {} before {threshold}: x {:e} angle {:e}",
                t[k],
                x[k],
                angle[k]
            );
        }
        let k = (0..t.len())
            .find(|&k| t[k] >= threshold + 0.1)
            .expect("the run passes the threshold");
        // the first step after the one that reaches the threshold
        let threshold_step = (0..t.len()).find(|&k| t[k] > threshold + 1e-9).unwrap();
        if mu > 0.5 {
            assert!(
                angle[k] < -1e-6,
                "mu {mu}: angle {} at t {}",
                angle[k],
                t[k]
            );
            assert!(g0[k] > 1e-6 && g1[k].abs() < 1e-8, "{} {}", g0[k], g1[k]);
            // the right corner (0.1, -0.2) turned by the angle
            let corner = x[k] + 0.1 * angle[k].cos() + 0.2 * angle[k].sin();
            assert!(
                (corner - 0.1).abs() < 3e-8,
                "the pivot slipped: {corner}, centroid {}",
                x[k]
            );
            assert!(
                g0[threshold_step..k].iter().all(|&g| g > 0.0),
                "the box rocked"
            );
        } else {
            assert!(
                x[k].abs() > 1e-6 && angle[k].abs() < 1e-12,
                "mu {mu}: x {} angle {} at t {}",
                x[k],
                angle[k],
                t[k]
            );
            assert!(
                g0[k].abs() < 1e-12 && g1[k].abs() < 1e-12,
                "{} {}",
                g0[k],
                g1[k]
            );
        }
    }
}

/// Two frictionless discs (R = 0.1, m1 = 1, m2 = 2) touching at t = 0 with their
/// line of centres at 30 deg, disc 1 moving at (1, 0.5) and disc 2 at rest, by
/// Moreau-Jean with e = 0.7 and no gravity: one impulse along the line of centres
/// n. Exact: momentum kept, the relative normal velocity reversed times e, the
/// tangential velocities unchanged, angular velocities zero (the normal passes
/// through both centres). To 1e-10: the impulse is the solution of a 1 x 1 LCP
/// exact to round-off, and the discs move freely after it.
#[test]
fn oblique_disc_impact_by_newtons_law() {
    let a = 30f64.to_radians();
    let n = [a.cos(), a.sin()];
    let text = format!(
        r#"
dimension = 2
[time]
method = "moreau_jean"
restitution = 0.7
dt = 0.001
t_end = 0.05
[contact_method]
remedy = "none"
[[rigid_bodies]]
name = "one"
shape = {{ kind = "disc", radius = 0.1 }}
mass = 1.0
position = [0.0, 0.0]
velocity = [1.0, 0.5]
[[rigid_bodies]]
name = "two"
shape = {{ kind = "disc", radius = 0.1 }}
mass = 2.0
position = [{:?}, {:?}]
[[body_contacts]]
name = "discs"
bodies = ["one", "two"]
[output]
probes = ["one", "two"]
"#,
        0.2 * n[0],
        0.2 * n[1]
    );
    let scene = Scene::from_toml(&text, "discs.toml", "discs").unwrap();
    let run = pqcontact::run(&scene);
    assert_eq!(run.summary.status, "complete", "{:?}", run.summary.error);
    let (m1, m2, e) = (1.0, 2.0, 0.7);
    let v1 = [1.0, 0.5];
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    // normal components after: u1 = (p + m2 e (v2 - v1)) / (m1 + m2) with v2 = 0
    let (v1n, v2n) = (dot(v1, n), 0.0);
    let p = m1 * v1n + m2 * v2n;
    let u1n = (p + m2 * e * (v2n - v1n)) / (m1 + m2);
    let u2n = (p + m1 * e * (v1n - v2n)) / (m1 + m2);
    let tangent = [n[1], -n[0]];
    let v1t = dot(v1, tangent);
    let exact1 = [u1n * n[0] + v1t * tangent[0], u1n * n[1] + v1t * tangent[1]];
    let exact2 = [u2n * n[0], u2n * n[1]];
    let last = column(&run, "t").len() - 1;
    for (body, exact) in [("one", exact1), ("two", exact2)] {
        let v = [
            column(&run, &format!("{body}.vx"))[last],
            column(&run, &format!("{body}.vy"))[last],
        ];
        let omega = column(&run, &format!("{body}.omega"))[last];
        assert!(
            (v[0] - exact[0]).abs() < 1e-10 && (v[1] - exact[1]).abs() < 1e-10,
            "{body}: {v:?} exact {exact:?}"
        );
        assert!(omega.abs() < 1e-10, "{body}: omega {omega}");
    }
}

/// The stack of stack.toml (4 boxes at rest): over 1 s, every box keeps its
/// position within 1e-12 (the displacement-level constraint is exact and the stack
/// starts in equilibrium; 1e-12 is round-off on positions of order 0.1 summed over
/// 1000 steps). In the first step the floor carries the whole weight and each
/// interface the weight above it, to 1e-10 relative (statics, round-off). Later the
/// velocities carry round-off that contact-stabilised Newmark's velocity update
/// (2 / dt times the displacement's round-off) lets grow, alternating, to
/// 5.7e-10 m/s at 1 s (measured; asserted below 5e-9), and the forces then carry
/// its M dv / dt: asserted to 3e-7 relative over the run (measured 4.6e-8).
#[test]
fn stack_of_boxes_stays_at_rest() {
    let run = pqcontact::run(&edited("stack", &[]));
    assert_eq!(run.summary.status, "complete", "{:?}", run.summary.error);
    let widths = [0.40, 0.36, 0.32, 0.28];
    let weights: Vec<f64> = widths.iter().map(|w| 1000.0 * w * 0.1 * G).collect();
    for i in 0..4 {
        let y0 = 0.05 + 0.1 * i as f64;
        for (c, start) in [("x", 0.0), ("y", y0), ("angle", 0.0)] {
            let drift = (column(&run, &format!("box{i}.{c}")).iter())
                .fold(0.0f64, |m, v| m.max((v - start).abs()));
            assert!(drift < 1e-12, "box{i}.{c} drifts by {drift:e}");
        }
        for c in ["vx", "vy", "omega"] {
            let v =
                (column(&run, &format!("box{i}.{c}")).iter()).fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(v < 5e-9, "box{i}.{c} {v:e}");
        }
    }
    let steps = column(&run, "t").len();
    let force = |names: &[String], k: usize| -> f64 {
        (names.iter())
            .map(|name| column(&run, &format!("{name}.normal_force"))[k])
            .sum()
    };
    // the floor, then every vertex of box i against box i - 1 and of box i - 1
    // against box i, each with the weight it carries
    let mut interfaces = vec![(
        vec!["floor.box0.v0".to_string(), "floor.box0.v1".to_string()],
        weights.iter().sum::<f64>(),
    )];
    for i in 1..4 {
        let names = (0..4)
            .flat_map(|k| {
                [
                    format!("on{i}.box{i}.v{k}"),
                    format!("on{i}.box{}.v{k}", i - 1),
                ]
            })
            .collect();
        interfaces.push((names, weights[i..].iter().sum()));
    }
    for (names, carried) in &interfaces {
        for k in 1..steps {
            let tol = if k == 1 { 1e-10 } else { 3e-7 };
            let f = force(names, k);
            assert!(
                (f + carried).abs() < tol * carried,
                "step {k}: {names:?} carry {f}, the weight above is {carried}"
            );
        }
    }
}

/// Every shipped rigid scene run twice: with the reaction-form LCP of dependent rows
/// restricted to the contacts that may carry force and warm-started (the default),
/// and over every candidate contact from no basis
/// (`LcpSettings::reaction_over_all`, docs/method.md 5.13). Both solve the same LCP,
/// and where the motion is unique (the strains s, hence the steps) they give the
/// same bodies' positions, angles and velocities at every step, to
/// [`SAME_MOTION`] relative to each column's largest value (at least 1): the two
/// LCPs are pivoted in different orders, so they differ by round-off, which the
/// steps carry on. Scenes without dependent rows (and Moreau-Jean's, whose active set
/// is already its closed contacts) never take the reaction form: their runs are
/// identical.
#[test]
fn restricted_reaction_form_follows_the_full_one() {
    let scenes = [
        "bounce",
        "box_slide",
        "incline",
        "mass_on_bar",
        "slide_to_rest",
        "stack",
        "tilting_box",
        "two_discs",
    ];
    for name in scenes {
        let scene = edited(name, &[]);
        let mut full = scene.clone();
        full.settings.lcp.reaction_over_all = true;
        let (restricted, full) = (pqcontact::run(&scene), pqcontact::run(&full));
        for run in [&restricted, &full] {
            assert_eq!(
                run.summary.status, "complete",
                "{name}: {:?}",
                run.summary.error
            );
        }
        let mut worst = (0.0f64, String::new(), 0);
        for body in &scene.model.rigid_bodies {
            for c in body.columns() {
                let (a, b) = (column(&restricted, &c), column(&full, &c));
                assert_eq!(a.len(), b.len());
                let scale = a.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                    let d = (x - y).abs() / scale;
                    if d > worst.0 {
                        worst = (d, c.clone(), k);
                    }
                }
            }
        }
        eprintln!(
            "{name}: largest relative difference {:e} ({} at row {})",
            worst.0, worst.1, worst.2
        );
        assert!(
            worst.0 <= SAME_MOTION,
            "{name}: the restricted run departs from the full one by {:e} ({} at row {})",
            worst.0,
            worst.1,
            worst.2
        );
    }
}

/// The tolerance of [`restricted_reaction_form_follows_the_full_one`].
const SAME_MOTION: f64 = 1e-10;

/// [`crate::scene_errors::rejected`] on stack.toml.
fn rejected(from: &str, to: &str) -> String {
    crate::scene_errors::rejected("rigid/stack", from, to)
}

#[test]
fn bad_body_contacts_are_one_line_errors() {
    let pair = r#"bodies = ["box0", "box1"]"#;
    let msg = rejected(pair, r#"bodies = ["box0", "crate"]"#);
    assert!(
        msg.contains(r#"body_contacts[0].bodies[1] = "crate""#) && msg.contains("no rigid body"),
        "{msg}"
    );
    let msg = rejected(pair, r#"bodies = ["box0", "box0"]"#);
    assert!(
        msg.contains(r#"body_contacts[0].bodies[1] = "box0""#) && msg.contains("itself"),
        "{msg}"
    );
    let msg = rejected(pair, r#"bodies = ["box0"]"#);
    assert!(
        msg.contains("body_contacts[0].bodies") && msg.contains("two"),
        "{msg}"
    );
    let msg = rejected(
        &format!("{pair}\nfriction = 0.5"),
        &format!("{pair}\nfriction = -0.1"),
    );
    assert!(msg.contains("body_contacts[0].friction = -0.1"), "{msg}");
    let msg = rejected("position = [0.0, 0.15]", "position = [0.0, 0.14]");
    assert!(
        msg.contains("rigid_bodies[1].position = [0.0, 0.14]") && msg.contains("overlap"),
        "{msg}"
    );
    // only Lemke solves dependent rows
    let msg = crate::scene_errors::rejected(
        "rigid/box_slide",
        "[output]",
        "[lcp]\nsolver = \"enumeration\"\n\n[output]",
    );
    assert!(
        msg.contains(r#"lcp.solver = "enumeration""#) && msg.contains("'box'"),
        "{msg}"
    );
}

/// Disc to edge: a disc (m = 2) resting on the top edge of a fixed box, friction
/// 0.5, by contact-stabilised Newmark. In the first step the rim carries m g to the
/// round-off of the step's equilibrium (below; measured 1.1e-10); the disc does not
/// move (gap within 1e-14 of 0; measured 3e-17), and the box's vertices, far from
/// the disc, carry nothing. As in the stack, velocity round-off grows (measured
/// 2.8e-11 m/s over 0.5 s, asserted below 1e-9) and the force carries its M dv / dt
/// (measured 5.6e-9 relative, asserted 3e-7).
#[test]
fn disc_rests_on_a_box_edge() {
    let text = r#"
dimension = 2
gravity = [0.0, -9.81]
[time]
dt = 0.001
t_end = 0.5
[contact_method]
remedy = "contact_stabilized"
[[rigid_bodies]]
name = "base"
shape = { kind = "box", width = 1.0, height = 0.2 }
mass = 10.0
position = [0.0, 0.1]
[[rigid_bodies]]
name = "ball"
shape = { kind = "disc", radius = 0.1 }
mass = 2.0
position = [0.15, 0.3]
[[supports]]
node = "base"
components = ["x", "y", "rz"]
[[body_contacts]]
name = "on"
bodies = ["base", "ball"]
friction = 0.5
[output]
probes = ["ball"]
"#;
    let run = pqcontact::run(&Scene::from_toml(text, "disc.toml", "disc").unwrap());
    assert_eq!(run.summary.status, "complete", "{:?}", run.summary.error);
    // the force comes out of K0bar du with K0bar = 4 m / dt^2 on the disc's dofs:
    // round-off eps |x| of its position (|x| <= 0.34) times that, four times over
    let tol = 4.0 * (4.0 * 2.0 / 1e-6) * f64::EPSILON * 0.34;
    let n = column(&run, "on.ball.rim.normal_force");
    let gap = column(&run, "on.ball.rim.gap");
    for k in 1..n.len() {
        let tol = if k == 1 { tol } else { 3e-7 * 2.0 * G };
        assert!((n[k] + 2.0 * G).abs() < tol, "step {k}: {} ({tol:e})", n[k]);
        assert!(gap[k].abs() < 1e-14, "step {k}: gap {}", gap[k]);
        for v in 0..4 {
            let f = column(&run, &format!("on.base.v{v}.normal_force"))[k];
            assert_eq!(f, 0.0, "base.v{v} at step {k}");
        }
    }
    for c in ["vx", "vy", "omega"] {
        let v = (column(&run, &format!("ball.{c}")).iter()).fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(v < 1e-9, "ball.{c} {v:e}");
    }
}

/// Moreau-Jean with dependent rows: the box of box_slide.toml dropped flat from
/// 1 cm onto its two corners (four rows on three dofs), e = 0, mu = 0.3, no initial
/// velocity. It lands without bouncing and rests: from 0.1 s on (the landing is
/// at sqrt(2 h / g) = 0.045 s) the velocities are zero to 1e-12 (Moreau-Jean's
/// velocity-level law holds a resting body at zero velocity; round-off of the
/// impulses) and the normal impulses over h add up to m g to 1e-10; the gaps stay
/// above -h v_impact, v_impact = sqrt(2 g 0.01) (the velocity-level law closes a
/// contact once its predicted gap g + h U_n / 2 is closed, so it can pass the
/// surface by up to a step's travel at the impact speed; measured 1.5e-4 of 4.4e-4).
#[test]
fn box_dropped_on_two_corners_rests_under_moreau_jean() {
    let scene = edited(
        "box_slide",
        &[
            ("velocity = [2.0, 0.0]", "velocity = [0.0, 0.0]"),
            ("position = [0.0, 0.05]", "position = [0.0, 0.06]"),
            (
                "[contact_method]\nremedy = \"contact_stabilized\"",
                "method = \"moreau_jean\"\nrestitution = 0.0\n\n[contact_method]\nremedy = \"none\"",
            ),
        ],
    );
    let run = pqcontact::run(&scene);
    assert_eq!(run.summary.status, "complete", "{:?}", run.summary.error);
    let t = column(&run, "t");
    let n0 = column(&run, "floor.box.v0.normal_force");
    let n1 = column(&run, "floor.box.v1.normal_force");
    let (g0, g1) = (
        column(&run, "floor.box.v0.gap"),
        column(&run, "floor.box.v1.gap"),
    );
    let (vx, vy, om) = (
        column(&run, "box.vx"),
        column(&run, "box.vy"),
        column(&run, "box.omega"),
    );
    let depth = 0.001 * (2.0 * G * 0.01f64).sqrt();
    for k in 0..t.len() {
        assert!(
            g0[k] > -depth && g1[k] > -depth,
            "t {}: {} {}",
            t[k],
            g0[k],
            g1[k]
        );
        if t[k] >= 0.1 {
            let v = vx[k].abs().max(vy[k].abs()).max(om[k].abs());
            assert!(v < 1e-12, "t {}: velocity {v:e}", t[k]);
            assert!(
                (n0[k] + n1[k] + G).abs() < 1e-10,
                "t {}: {} {}",
                t[k],
                n0[k],
                n1[k]
            );
        }
    }
}
