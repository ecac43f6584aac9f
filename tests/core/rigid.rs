//! Rigid bodies (issue 14, docs/method.md section 5.13) against the closed-form
//! answers of the rigid problems (the same formulas as
//! verification/src/exact/rigid.rs), from the shipped scenes in scenes/rigid/.

use crate::repo_path;
use pqcontact::scene::Scene;

const G: f64 = 9.81;

fn text(name: &str) -> String {
    std::fs::read_to_string(repo_path(&format!("scenes/rigid/{name}.toml"))).unwrap()
}

/// The scene `name` of scenes/rigid/ with each `(from, to)` edit made (each `from`
/// must be in the text).
fn edited(name: &str, edits: &[(&str, &str)]) -> Scene {
    let mut t = text(name);
    for (from, to) in edits {
        assert!(t.contains(from), "test edit `{from}` not found");
        t = t.replacen(from, to, 1);
    }
    Scene::from_toml(&t, &format!("{name}.toml"), name).unwrap()
}

fn column(run: &pqcontact::Run, name: &str) -> Vec<f64> {
    run.history.numbers(name).unwrap().to_vec()
}

/// Stop time and distance of the sliding block: the first step after which x no
/// longer changes (round-off of x: 1e-13).
fn stop(run: &pqcontact::Run) -> (f64, f64) {
    let (t, x) = (column(run, "t"), column(run, "block.x"));
    let k = (1..x.len())
        .find(|&k| (x[k] - x[k - 1]).abs() < 1e-13)
        .unwrap();
    (t[k - 1], x[k - 1])
}

/// v0 = 2, mu = 0.3: stops at v0 / (mu g) after v0^2 / (2 mu g). Contact-stabilised
/// Newmark decelerates at exactly mu g while it slips (the force is mu m g every
/// step) and sticks in the step where the slip would reverse: the time is within a
/// step (0.15% of t_stop at dt = 1e-3), the distance within the step's arc
/// (v dt / 2 at v <= mu g dt); asked within 1%, and the errors must not grow as dt
/// shrinks 4x.
#[test]
fn block_slides_to_rest() {
    let (v0, mu) = (2.0, 0.3);
    let (t_exact, d_exact) = (v0 / (mu * G), v0 * v0 / (2.0 * mu * G));
    let mut errors = Vec::new();
    for dt in ["0.001", "0.00025"] {
        let scene = edited("slide_to_rest", &[("dt = 0.001", &format!("dt = {dt}"))]);
        let run = pqcontact::run(&scene);
        assert_eq!(run.summary.status, "complete");
        let (t, d) = stop(&run);
        let (et, ed) = ((t - t_exact).abs() / t_exact, (d - d_exact).abs() / d_exact);
        assert!(et < 0.01 && ed < 0.01, "dt = {dt}: t {t} d {d}");
        errors.push((et, ed));
    }
    assert!(
        errors[1].0 <= errors[0].0 && errors[1].1 <= errors[0].1,
        "{errors:?}"
    );
}

/// The incline of mu = 0.5 (threshold atan 0.5 = 26.565 deg) swept at 0.125 deg
/// either side: below it the block does not creep (|v| < 1e-12 over 2 s), above it
/// it slides at g (sin - mu cos) within 1%.
#[test]
fn incline_sticks_below_the_threshold_and_slides_above() {
    let threshold = 0.5f64.atan();
    for offset in [-0.125f64, 0.125] {
        let angle = threshold + offset.to_radians();
        let (s, c) = angle.sin_cos();
        let y = 2.0 * angle.tan();
        let scene = edited(
            "incline",
            &[
                (
                    "position = [0.04383711467890774, 0.08987940462991670]",
                    &format!("position = [{:?}, {:?}]", 0.1 * s, 0.1 * c),
                ),
                (
                    "points = [[-2.0, 0.9754651771317229], [2.0, -0.9754651771317229]]",
                    &format!("points = [[-2.0, {y:?}], [2.0, {:?}]]", -y),
                ),
                ("every = 10", "every = 1"),
            ],
        );
        let run = pqcontact::run(&scene);
        let (t, vx, vy) = (
            column(&run, "t"),
            column(&run, "block.vx"),
            column(&run, "block.vy"),
        );
        if offset < 0.0 {
            let v = vx.iter().chain(&vy).fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(v < 1e-12, "creep {v:e}");
        } else {
            let a_exact = G * (s - 0.5 * c);
            let n = t.len() - 1;
            let a = vx[n].hypot(vy[n]) / t[n];
            assert!(
                (a - a_exact).abs() < 0.01 * a_exact,
                "a {a} exact {a_exact}"
            );
        }
    }
}

/// A disc launched sliding at v0 without spin on a floor with mu = 0.2: friction
/// slows it at mu g and spins it up at 2 mu g / R until it rolls, at
/// t* = v0 / (3 mu g), with v = 2 v0 / 3 = -omega R after (the rim's tangent row
/// carries R on the rotation dof). v within 1% of v0 (the spin-up ends within a
/// step; Newmark's velocities alternate by a part in 1e3 about the rolling speed
/// after it), and rolling without slip on the displacement level, where the PQP
/// constraint holds: dx = -R dphi in every step after t* to 1e-12.
#[test]
fn sliding_disc_starts_rolling() {
    let scene = edited(
        "slide_to_rest",
        &[
            (
                "[[supports]]\nnode = \"block\"\ncomponents = [\"rz\"]\n",
                "",
            ),
            ("friction = 0.3", "friction = 0.2"),
        ],
    );
    let run = pqcontact::run(&scene);
    let (t, x, phi) = (
        column(&run, "t"),
        column(&run, "block.x"),
        column(&run, "block.angle"),
    );
    let n = t.len() - 1;
    let v = column(&run, "block.vx")[n];
    let (v0, r, mu) = (2.0, 0.1, 0.2);
    assert!((v - 2.0 * v0 / 3.0).abs() < 0.01 * v0, "v {v}");
    let rolling = v0 / (3.0 * mu * G) + 0.01;
    for k in (1..=n).filter(|&k| t[k - 1] > rolling) {
        let slip = (x[k] - x[k - 1]) + r * (phi[k] - phi[k - 1]);
        assert!(slip.abs() < 1e-12, "t = {}: slip {slip:e}", t[k]);
    }
}

/// Moreau-Jean with Newton's law, e = 0.8: each apex is e^2 of the previous within
/// 1% (from the history at every step, the apex within a step's drop g dt^2).
#[test]
fn disc_bounces_with_apex_ratios_e_squared() {
    let scene = edited("bounce", &[("every = 10", "every = 1")]);
    let run = pqcontact::run(&scene);
    let y = column(&run, "disc.y");
    let apex: Vec<f64> = (1..y.len() - 1)
        .filter(|&i| y[i] > y[i - 1] && y[i] >= y[i + 1])
        .map(|i| y[i] - 0.1)
        .collect();
    assert!(apex.len() >= 4, "{apex:?}");
    let mut previous = 1.0;
    for h in &apex[..4] {
        let ratio = h / previous;
        assert!((ratio - 0.64).abs() < 0.01 * 0.64, "apex ratio {ratio}");
        previous = *h;
    }
}

/// m1 = 1 at 2 against m2 = 3 at -1, e = 0.6: after the impact
/// u1 = (p + m2 e (v2 - v1)) / (m1 + m2) and u2 = (p + m1 e (v1 - v2)) / (m1 + m2),
/// to 1e-10 (Moreau-Jean's impulse solves Newton's law in one step).
#[test]
fn two_discs_collide_by_newtons_law() {
    let run = pqcontact::run(&edited("two_discs", &[]));
    let n = column(&run, "t").len() - 1;
    let (m1, m2, v1, v2, e) = (1.0, 3.0, 2.0, -1.0, 0.6);
    let p = m1 * v1 + m2 * v2;
    let u1 = (p + m2 * e * (v2 - v1)) / (m1 + m2);
    let u2 = (p + m1 * e * (v1 - v2)) / (m1 + m2);
    let (a, b) = (column(&run, "left.vx")[n], column(&run, "right.vx")[n]);
    assert!((a - u1).abs() < 1e-10 && (b - u2).abs() < 1e-10, "{a} {b}");
}

/// A box tipped by 30 deg, frictionless, resting on one corner: it falls onto its
/// face. Each vertex pairs with the floor in the current configuration, so the
/// second corner closes when the box lands and no vertex penetrates by more than the
/// step's linearisation of the rotation (dphi^2 r / 2 per step).
#[test]
fn tipped_box_lands_on_its_face() {
    let scene = Scene::from_toml(
        r#"
dimension = 2
gravity = [0.0, -9.81]
[time]
dt = 0.0005
t_end = 1.5
method = "moreau_jean"
[contact_method]
remedy = "none"
[[rigid_bodies]]
name = "box"
shape = { kind = "box", width = 0.4, height = 0.2 }
density = 100.0
angle = 0.5235987755982988
position = [0.12320508075688773, 0.18660254037844387]
[[rigid_surfaces]]
name = "floor"
points = [[-1.0, 0.0], [1.0, 0.0]]
[[rigid_contacts]]
name = "floor"
surface = "floor"
nodes = ["box.v0", "box.v1"]
"#,
        "box.toml",
        "box",
    )
    .unwrap();
    let run = pqcontact::run(&scene);
    assert_eq!(run.summary.status, "complete");
    let n = column(&run, "t").len() - 1;
    let angle = column(&run, "box.angle")[n];
    assert!(angle.abs() < 1e-3, "lands flat: angle {angle}");
    let y = column(&run, "box.y")[n];
    assert!((y - 0.1).abs() < 1e-3, "centroid at h / 2: {y}");
    for gap in ["floor.box.v0.gap", "floor.box.v1.gap"] {
        let min = column(&run, gap).into_iter().fold(0.0f64, f64::min);
        assert!(min > -1e-3, "{gap} {min}");
    }
}

/// [`crate::scene_errors::rejected`] on the scene `name` of scenes/rigid/.
fn rejected(name: &str, from: &str, to: &str) -> String {
    crate::scene_errors::rejected(&format!("rigid/{name}"), from, to)
}

#[test]
fn bad_rigid_bodies_are_one_line_errors() {
    let msg = rejected("slide_to_rest", "mass = 1.0", "mass = 0.0");
    assert!(msg.contains("rigid_bodies[0].mass = 0"), "{msg}");
    let msg = rejected("bounce", "density = 1000.0", "density = -2.0");
    assert!(msg.contains("rigid_bodies[0].density = -2"), "{msg}");
    let msg = rejected("slide_to_rest", "radius = 0.1", "radius = 0.0");
    assert!(msg.contains("rigid_bodies[0].shape.radius = 0"), "{msg}");
    let shape = r#"shape = { kind = "disc", radius = 0.1 }"#;
    let msg = rejected(
        "slide_to_rest",
        shape,
        r#"shape = { kind = "polygon", vertices = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]] }"#,
    );
    assert!(
        msg.contains("rigid_bodies[0].shape.vertices") && msg.contains("degenerate"),
        "{msg}"
    );
    let msg = rejected(
        "slide_to_rest",
        shape,
        r#"shape = { kind = "polygon", vertices = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [1.0, 2.0]] }"#,
    );
    assert!(
        msg.contains("rigid_bodies[0].shape.vertices[2] = [1.0, 0.5]")
            && msg.contains("non-convex"),
        "{msg}"
    );
    let msg = rejected(
        "two_discs",
        "position = [0.5, 0.0]",
        "position = [0.15, 0.0]",
    );
    assert!(
        msg.contains("rigid_bodies[1].position = [0.15, 0.0]") && msg.contains("overlap"),
        "{msg}"
    );
    let msg = rejected(
        "slide_to_rest",
        "position = [0.0, 0.1]",
        "position = [0.0, 0.05]",
    );
    assert!(
        msg.contains("rigid_contacts[0].nodes[0]") && msg.contains("inside the surface"),
        "{msg}"
    );
}

/// The contact interval of the rigid mass on the bar: the first and last steps with a
/// force on either corner.
fn contact_interval(run: &pqcontact::Run) -> (f64, f64) {
    let t = column(run, "t");
    let f0 = column(run, "impact.mass.v0.normal_force");
    let f1 = column(run, "impact.mass.v1.normal_force");
    let on: Vec<f64> = (0..t.len())
        .filter(|&k| f0[k] != 0.0 || f1[k] != 0.0)
        .map(|k| t[k])
        .collect();
    (on[0], *on.last().unwrap())
}

/// A rigid box (M = 0.5) striking a fixed-end FE bar (rho A L = 1, c = 1, Z = 1) at
/// v0: by characteristics the force is Z V(t) on the first round trip T = 2 L / c and
/// Z (V(t) + 2 V(t - T)) after it, V = v0 exp(-t / tau) then
/// v0 exp(-t / tau) (1 - (2 / tau) exp(T / tau) (t - T)), tau = M / Z, so contact ends at
/// t = T + tau (1 + exp(-T / tau) / 2) = 2.50458. With the FE bar (Q4, consistent
/// mass, dt = h) the last step with a force is 2.52 at 100 elements and 2.50 at 200
/// (measured): asked within 2 dt, and the rebound speed (V at the end, from the same
/// closed form; measured 0.14% and 0.04% off) within 1%. (Lumped mass disperses
/// the reflected front more: 2.47 and 2.48, 3.5 and 4.9 dt early.)
#[test]
fn rigid_mass_strikes_an_elastic_bar() {
    let (tau, big_t, v0) = (0.5f64, 2.0f64, 0.01);
    let end = big_t + tau * (1.0 + (-big_t / tau).exp() / 2.0);
    let v_end = v0 * (-end / tau).exp() * (1.0 - (2.0 / tau) * (big_t / tau).exp() * (end - big_t));
    for (n, dt) in [(100, 0.01), (200, 0.005)] {
        let scene = edited(
            "mass_on_bar",
            &[
                ("ny = 100", &format!("ny = {n}")),
                ("dt = 0.01", &format!("dt = {dt:?}")),
            ],
        );
        let run = pqcontact::run(&scene);
        assert_eq!(run.summary.status, "complete");
        let (first, last) = contact_interval(&run);
        assert!(first <= 1.1 * dt, "contact from the first step: {first}");
        assert!(
            (last - end).abs() <= 2.0 * dt,
            "{n} elements: ends {last}, exact {end}"
        );
        let k = column(&run, "t").len() - 1;
        let v = -column(&run, "mass.vy")[k];
        assert!(
            (v - v_end).abs() < 0.01 * v_end.abs(),
            "rebound {v} exact {v_end}"
        );
    }
}

/// The VTK output draws each rigid body as one polygon (VTK type 7) of its outline:
/// two discs, 32 rim points each, beside their two reference nodes.
#[test]
fn rigid_bodies_are_vtk_polygons() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("rigid_vtk");
    let _ = std::fs::remove_dir_all(&dir);
    let mut t = text("two_discs");
    t.push_str("\n[output]\nvtk_every = 250\n");
    let scene = Scene::from_toml(&t, "two_discs.toml", "two_discs").unwrap();
    let stop = std::sync::atomic::AtomicUsize::new(0);
    pqcontact::run_to_dir(&scene, &dir, |_, _| {}, &stop).unwrap();
    let vtu = std::fs::read_to_string(dir.join("vtk/step_000500.vtu")).unwrap();
    assert!(
        vtu.contains("NumberOfPoints=\"66\" NumberOfCells=\"2\""),
        "{vtu}"
    );
    let types = vtu
        .split("Name=\"types\" format=\"ascii\">")
        .nth(1)
        .unwrap();
    let types: Vec<&str> = types
        .split("</DataArray>")
        .next()
        .unwrap()
        .split_whitespace()
        .collect();
    assert_eq!(types, ["7", "7"]);
}
