//! Deformable-deformable contact, node-to-segment (docs/method.md sections 1 and 5):
//! two stacked plane-strain blocks, statically compressed and colliding.

use crate::{scene, shipped};
use pqcontact::fem::model::Model;
use pqcontact::run::{simulate, Totals};
use pqcontact::scene::ChatterRemedy;
use pqcontact::time::{Simulation, StepReport};

/// E, nu of the static scenes; the constrained (uniaxial-strain) modulus
/// E (1 - nu) / ((1 + nu)(1 - 2 nu)).
const E: f64 = 1000.0;
const NU: f64 = 0.3;
const WIDTH: f64 = 2.0;
/// Height of each block: the stack is 2 H high, its bottom at y = -H.
const H: f64 = 1.0;
/// The top's prescribed downward displacement.
const PUSH: f64 = 0.01;

fn constrained_modulus() -> f64 {
    E * (1.0 - NU) / ((1.0 + NU) * (1.0 - 2.0 * NU))
}

/// Two stacked blocks (lower `nx_lower` x 3, upper `nx_upper` x 3 Q4) on rollers: the
/// bottom held in y, the lateral sides in x, the top pushed down by PUSH at the first
/// of two steps of dt = 1e6 and held at the second: M / (beta dt^2) is 1e-15 of K,
/// so the steps are static to round-off. The second step starts from the deformed
/// configuration, so it re-pairs and corrects the first step's linearisation error
/// (second order in the increment). Body 1 is the lower block's top, body 2 the
/// upper block's bottom nodes. Returns the simulation and the second step's report.
fn stack(nx_lower: usize, nx_upper: usize) -> (Simulation, StepReport) {
    let s = scene(&format!(
        r#"
        dimension = 2
        [time]
        dt = 1e6
        t_end = 3e6
        [contact_method]
        remedy = "none"
        [[materials]]
        name = "m"
        youngs_modulus = {E}
        poisson = {NU}
        density = 0.01
        [[blocks]]
        name = "lower"
        origin = [0.0, -{H}]
        size = [{WIDTH}, {H}]
        nx = {nx_lower}
        ny = 3
        material = "m"
        [[blocks]]
        name = "upper"
        origin = [0.0, 0.0]
        size = [{WIDTH}, {H}]
        nx = {nx_upper}
        ny = 3
        material = "m"
        [[supports]]
        node = "lower.bottom"
        components = ["y"]
        [[supports]]
        node = "upper.top"
        components = ["y"]
        displacement = {{ kind = "table", t = [0.0, 1e6], value = [0.0, -{PUSH}] }}
        [[supports]]
        node = "lower.left"
        components = ["x"]
        [[supports]]
        node = "lower.right"
        components = ["x"]
        [[supports]]
        node = "upper.left"
        components = ["x"]
        [[supports]]
        node = "upper.right"
        components = ["x"]
        [[surface_contacts]]
        name = "interface"
        surface = "lower.top"
        nodes = ["upper.bottom"]
        "#
    ));
    let mut sim = s.simulation().unwrap();
    sim.step().unwrap();
    sim.step().unwrap();
    let report = sim.step().unwrap();
    (sim, report)
}

/// Displacement of `node` in direction `c` (0 where fixed).
fn displacement(model: &Model, u: &[f64], node: usize, c: usize) -> f64 {
    model.dofs.dof(node, c).map_or(0.0, |d| u[d])
}

/// Matching meshes: the uniform uniaxial strain eps_yy = -PUSH / (2 H) is exact for
/// Q4 elements, so every node has u_x = 0 and u_y = -PUSH (y + H) / (2 H), and the
/// interface carries sigma_yy = M eps_yy: nodal forces p_n = sigma_yy h (h/2 at the
/// ends), total M PUSH WIDTH / (2 H). All to 1e-10 relative (round-off; measured
/// 5e-16 in u), gaps closed to 1e-12 H. Each slave node sits on a master node, so the
/// frames never change beyond round-off: one contact operator.
#[test]
fn stacked_blocks_compress_uniformly() {
    let (sim, report) = stack(3, 3);
    assert_eq!(sim.operator_builds(), 1);
    let model = sim.model();
    let u = &sim.state().u;
    for (node, n) in model.nodes.iter().enumerate() {
        let exact = -PUSH * (n.position[1] + H) / (2.0 * H);
        let (ux, uy) = (
            displacement(model, u, node, 0),
            displacement(model, u, node, 1),
        );
        assert!(ux.abs() <= 1e-10 * PUSH, "{} u_x {ux}", n.name);
        assert!(
            (uy - exact).abs() <= 1e-10 * PUSH,
            "{} u_y {uy} vs {exact}",
            n.name
        );
    }
    let sigma = -constrained_modulus() * PUSH / (2.0 * H);
    let h = WIDTH / 3.0;
    assert_eq!(report.contacts.len(), 4);
    for (c, rec) in model.contacts.iter().zip(&report.contacts) {
        let x = model.nodes[c.node].position[0];
        let share = if x == 0.0 || x == WIDTH { 0.5 } else { 1.0 };
        let exact = sigma * h * share;
        assert!(
            (rec.normal_force - exact).abs() <= 1e-10 * exact.abs(),
            "{}: {} vs {exact}",
            c.name,
            rec.normal_force
        );
        assert!(rec.gap.abs() <= 1e-12 * H, "{}: gap {}", c.name, rec.gap);
        assert!(rec.state.is_closed());
    }
    let total = -Totals::of(&report).normal;
    let exact = -sigma * WIDTH;
    assert!((total - exact).abs() <= 1e-10 * exact, "{total} vs {exact}");
}

/// Non-matching interface meshes (nx = 4 below, 5 above, and the reverse): one-pass
/// node-to-segment contact does not pass the patch test, so the state is not exactly
/// uniform, but the total interface force stays within 0.5% of the exact
/// (matching-mesh) M PUSH WIDTH / (2 H) (measured -0.11% and -0.28%: slightly
/// softer, since master nodes are not constrained), every slave node is closed in
/// compression, and none penetrates beyond 1e-12 H (measured 2e-15) once the two
/// held steps have re-paired the nodes with the deformed (tilted) segments: the
/// push step alone leaves its linearisation error, -4e-8 H. The pairing changes
/// each step (three operators).
#[test]
fn non_matching_meshes_carry_the_same_force() {
    let exact = constrained_modulus() * PUSH * WIDTH / (2.0 * H);
    for (lower, upper) in [(4, 5), (5, 4)] {
        let (sim, report) = stack(lower, upper);
        assert_eq!(report.contacts.len(), upper + 1);
        let total = -Totals::of(&report).normal;
        assert!(
            (total - exact).abs() <= 5e-3 * exact,
            "{lower} vs {upper}: {total} vs {exact}"
        );
        for (c, rec) in sim.model().contacts.iter().zip(&report.contacts) {
            assert!(
                rec.state.is_closed() && rec.normal_force < 0.0,
                "{}",
                c.name
            );
            assert!(rec.gap >= -1e-12 * H, "{}: gap {}", c.name, rec.gap);
        }
        assert_eq!(sim.operator_builds(), 3);
    }
}

/// The pairing follows the current configuration. The lower block's top (nx = 2)
/// becomes the segments 0 -> 0.5 -> 1 (the edge set reversed: body 2 on the left),
/// so n = (0, 1) and tau = (1, 0). A node at x = 0.3 pairs with the first segment at
/// xi = 0.6, shape functions 0.4 and 0.6 on lower.3 and lower.4; moved by u_x = 0.4
/// it pairs with the second at xi = 0.4 (0.6 on lower.4, 0.4 on lower.5). Checks the
/// rows n . (u_s - (1 - xi) u_a - xi u_b) and tau . (...) coefficient by coefficient
/// (to 1e-15) and that every surface node is a candidate.
#[test]
fn pairing_and_rows_follow_the_configuration() {
    let s = scene(
        r#"
        dimension = 2
        [time]
        dt = 0.01
        t_end = 0.01
        [[materials]]
        name = "m"
        youngs_modulus = 1.0
        poisson = 0.0
        density = 1.0
        [[blocks]]
        name = "lower"
        origin = [0.0, -1.0]
        size = [1.0, 1.0]
        nx = 2
        ny = 1
        material = "m"
        [[nodes]]
        name = "p"
        x = 0.3
        y = 0.1
        [[point_masses]]
        node = "p"
        mass = 1.0
        [[surface_contacts]]
        name = "c"
        surface = "lower.top"
        nodes = ["p"]
        friction = 0.5
        "#,
    );
    let model = &s.model;
    let contact = &model.contacts[0];
    let p = model.node_index("p").unwrap();
    let top: Vec<usize> = (3..6).collect(); // lower.3, .4, .5 at x = 0, 0.5, 1
    assert_eq!(
        contact.nodes(&model.contacts.surfaces().deformable),
        [p, 3, 4, 5]
    );
    let dof = |n: usize, c: usize| model.dofs.dof(n, c).unwrap();
    let coefficient = |row: &[(usize, f64)], d: usize| -> f64 {
        row.iter().filter(|e| e.0 == d).map(|e| e.1).sum()
    };
    for (shift, weights) in [(0.0, [0.4, 0.6, 0.0]), (0.4, [0.0, 0.6, 0.4])] {
        let mut u = vec![0.0; model.n_dofs()];
        u[dof(p, 0)] = shift;
        let frame = (model.contacts).frame(contact, &model.nodes, &model.dofs, &u, 0.0);
        assert_eq!(frame.normal, [0.0, 1.0]);
        assert_eq!(frame.tangent, [1.0, 0.0]);
        assert!((frame.gap - 0.1).abs() < 1e-15);
        let rows = contact.rows(&model.dofs, &frame);
        let (tangent, normal) = (rows.tangent.unwrap(), rows.normal);
        assert!((coefficient(&normal, dof(p, 1)) - 1.0).abs() < 1e-15);
        assert!((coefficient(&tangent, dof(p, 0)) - 1.0).abs() < 1e-15);
        for (&node, w) in top.iter().zip(weights) {
            let (n, t) = (
                coefficient(&normal, dof(node, 1)),
                coefficient(&tangent, dof(node, 0)),
            );
            assert!(
                (n + w).abs() < 1e-15 && (t + w).abs() < 1e-15,
                "shift {shift}: {n} {t}"
            );
        }
    }
}

/// y velocity (momentum / mass) of the nodes `range` of a body.
fn mean_vy(sim: &dyn pqcontact::time::stepper::Stepper, range: std::ops::Range<usize>) -> f64 {
    let model = sim.model();
    let n = model.n_dofs();
    let (mut mv, mut m1) = (vec![0.0; n], vec![0.0; n]);
    pqcontact::fem::assembly::mul_add(&model.mass, &sim.state().v, 1.0, &mut mv);
    pqcontact::fem::assembly::mul_add(&model.mass, &vec![1.0; n], 1.0, &mut m1);
    let dofs: Vec<usize> = range.filter_map(|nd| model.dofs.dof(nd, 1)).collect();
    dofs.iter().map(|&d| mv[d]).sum::<f64>() / dofs.iter().map(|&d| m1[d]).sum::<f64>()
}

/// The shipped two-block impact: uniaxial strain with c = 100 and L = 10, the 1-D
/// two-bar impact of docs/method.md section 6 (exact release at 2L/c = 0.2, velocities
/// exchanged). Tolerances as for the bars (bar_impact.rs): every interface contact
/// has one closed interval from t = 0, its t_open within one dt of 0.2, no
/// penetration beyond 1e-12; final block velocities within 2% of v0 (upper at rest,
/// lower at -v0; measured -0.0020 and -0.0980, the bars' values); mean kinetic
/// energy after release within 2% of the initial 5e-4 (measured 0.980), final
/// energy within 1e-3; momentum conserved to 1e-14. With lateral rollers the Q4
/// model is the 40-element bar model row by row, so the total interface force
/// equals the bar scene's at every step to 1e-10 relative to its peak (round-off).
/// The interface frames never change: one contact operator.
#[test]
fn blocks_impact_like_two_bars() {
    let scene = shipped("two_blocks");
    assert_eq!(
        scene.settings.method.remedy(),
        ChatterRemedy::MassRedistribution
    );
    let dt = scene.dt;
    let v0 = 0.1;
    let (lower, upper) = (scene.bodies[0].nodes.clone(), scene.bodies[1].nodes.clone());
    let (mut forces, mut ke, mut vy) = (Vec::new(), (0.0, 0), (0.0, 0.0, 0.0));
    let (s, err) = simulate(&scene, |sim, r| {
        forces.push(Totals::of(r).normal);
        if r.t > 0.3 {
            ke.0 += r.kinetic_energy;
            ke.1 += 1;
        }
        let (l, u) = (mean_vy(sim, lower.clone()), mean_vy(sim, upper.clone()));
        vy = (l, u, sim.operator_builds() as f64);
        Ok(())
    });
    assert!(err.is_none(), "{err:?}");
    assert_eq!(s.contacts.len(), 3);
    for c in &s.contacts {
        assert_eq!(
            c.closed_intervals.len(),
            1,
            "{}: {:?}",
            c.name,
            c.closed_intervals
        );
        let (t_close, t_open) = c.closed_intervals[0];
        assert_eq!(t_close, 0.0);
        let t_open = t_open.expect("the blocks separate");
        assert!((t_open - 0.2).abs() <= dt * (1.0 + 1e-9), "t_open {t_open}");
        assert!(c.max_penetration <= 1e-12, "{}", c.max_penetration);
    }
    let (v_lower, v_upper, builds) = vy;
    assert!((v_upper - 0.0).abs() <= 0.02 * v0, "upper {v_upper}");
    assert!((v_lower + v0).abs() <= 0.02 * v0, "lower {v_lower}");
    assert_eq!(builds, 1.0);
    let e0 = 0.5 * 0.1 * v0 * v0;
    assert!(
        (s.energy.initial - e0).abs() < 1e-15,
        "{}",
        s.energy.initial
    );
    let ke_after = ke.0 / ke.1 as f64;
    assert!(
        (ke_after - e0).abs() <= 0.02 * e0,
        "KE after release {ke_after}"
    );
    assert!((s.energy.final_value - e0).abs() <= 1e-3 * e0);
    let mass = 0.1;
    assert!((mass * (v_lower + v_upper) + mass * v0).abs() < 1e-14);

    let mut bar = Vec::new();
    let (_, err) = simulate(&shipped("bar_impact"), |_, r| {
        bar.push(Totals::of(r).normal);
        Ok(())
    });
    assert!(err.is_none(), "{err:?}");
    let peak = bar.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    assert_eq!(forces.len(), bar.len());
    for (k, (a, b)) in forces.iter().zip(&bar).enumerate() {
        assert!((a - b).abs() <= 1e-10 * peak, "step {k}: {a} vs {b}");
    }
}

/// The operator-rebuild shortcut [`frames_agree`] is sound: frames of the shipped
/// two-block scene (node-to-segment, shape functions 1 - xi, xi) perturbed by up to
/// 4.9e-13 in n, tau and the shape functions (inside the tolerance 5e-13 with room
/// for the rounding of x + e) agree, and their rows of B agree to the rebuild
/// tolerance 1e-12 ([`rows_agree`]); a perturbation of 1e-9 is seen.
#[test]
fn agreeing_frames_give_agreeing_rows() {
    use pqcontact::contact::{frames_agree, rows_agree};
    use proptest::prelude::*;
    let scene = shipped("two_blocks");
    let model = &scene.model;
    let u = vec![0.0; model.n_dofs()];
    let frames = (model.contacts).frames(&model.nodes, &model.dofs, &u, 0.0);
    let rows = |frames: &[pqcontact::contact::Frame]| -> Vec<Vec<(usize, f64)>> {
        (model.contacts.iter().zip(frames))
            .flat_map(|(c, f)| c.rows(&model.dofs, f).iter().cloned().collect::<Vec<_>>())
            .collect()
    };
    assert!(
        frames.iter().any(|f| f.master.len() == 2),
        "node-to-segment frames"
    );
    let mut runner = proptest::test_runner::TestRunner::default();
    let eps = proptest::collection::vec(-4.9e-13..4.9e-13f64, 8);
    runner
        .run(&(eps, 0..frames.len()), |(e, k)| {
            let mut near = frames.clone();
            for f in &mut near {
                f.normal = [f.normal[0] + e[0], f.normal[1] + e[1]];
                f.tangent = [f.tangent[0] + e[2], f.tangent[1] + e[3]];
                for (i, m) in f.master.iter_mut().enumerate() {
                    m.1 += e[4 + i];
                }
            }
            prop_assert!(frames_agree(&frames, &near, 5e-13));
            prop_assert!(rows_agree(&rows(&frames), &rows(&near), 1e-12));
            let mut far = frames.clone();
            far[k].normal[1] += 1e-9;
            prop_assert!(!frames_agree(&frames, &far, 5e-13));
            Ok(())
        })
        .unwrap();
}
