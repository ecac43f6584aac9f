//! Bad scene input gets one clear line naming the file, the field and the value.

use crate::repo_path;
use pqcontact::scene::Scene;

/// Loads the shipped scene `scene` with `from` replaced by `to` (the text must
/// contain `from`) and returns the error line, checking it is one line naming the
/// file.
pub(crate) fn rejected(scene: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(repo_path(&format!("scenes/{scene}.toml"))).unwrap();
    assert!(text.contains(from), "test edit `{from}` not found");
    let err = Scene::from_toml(&text.replacen(from, to, 1), "bad.toml", "bad")
        .expect_err("the edited scene must be rejected");
    let msg = err.to_string();
    assert!(!msg.contains('\n'), "one line: {msg}");
    assert!(msg.contains("bad.toml: "), "names the file: {msg}");
    msg
}

/// [`rejected`] on the bar scene.
fn error_for(from: &str, to: &str) -> String {
    rejected("bar_impact", from, to)
}

/// [`rejected`] on the H-structure scene.
fn h_error_for(from: &str, to: &str) -> String {
    rejected("h_structure_4hz", from, to)
}

#[test]
fn negative_modulus() {
    let msg = error_for("youngs_modulus = 100.0", "youngs_modulus = -100.0");
    assert!(msg.contains("materials[0].youngs_modulus = -100"), "{msg}");
}

#[test]
fn zero_density() {
    let msg = error_for("density = 0.01", "density = 0.0");
    assert!(msg.contains("materials[0].density = 0"), "{msg}");
}

#[test]
fn non_positive_time_step() {
    for dt in ["0.0", "-0.005"] {
        let msg = error_for("\ndt = 0.005", &format!("\ndt = {dt}"));
        assert!(msg.contains("time.dt = "), "{msg}");
        assert!(
            msg.contains(dt.trim_end_matches(".0").trim_end_matches('0')),
            "{msg}"
        );
    }
}

#[test]
fn unknown_key() {
    let msg = error_for("t_end = 0.4", "t_end = 0.4\nt_stop = 1.0");
    assert!(msg.contains("unknown field `t_stop`"), "{msg}");
    assert!(msg.contains("t_stop = 1.0"), "shows the line: {msg}");
}

#[test]
fn contact_naming_missing_node() {
    let msg = error_for(r#"node2 = "bar2.start""#, r#"node2 = "bar3.start""#);
    assert!(msg.contains(r#"contacts[0].node2 = "bar3.start""#), "{msg}");
}

#[test]
fn malformed_toml() {
    let msg = error_for("\ndt = 0.005", "\ndt = = 0.005");
    assert!(msg.contains("line "), "{msg}");
}

#[test]
fn wrong_type() {
    let msg = error_for("elements = 40", "elements = \"forty\"");
    assert!(msg.contains("elements = \"forty\""), "{msg}");
}

#[test]
fn bar_node_index_out_of_range() {
    let msg = error_for(r#"node1 = "bar1.end""#, r#"node1 = "bar1.41""#);
    assert!(msg.contains(r#"contacts[0].node1 = "bar1.41""#), "{msg}");
}

#[test]
fn negative_gap_and_overlap() {
    let msg = error_for("normal = [1.0]", "normal = [1.0]\ngap = -0.1");
    assert!(msg.contains("contacts[0].gap = -0.1"), "{msg}");
    let msg = error_for("start = 0.0", "start = -0.5");
    assert!(msg.contains("initial gap would be negative"), "{msg}");
}

#[test]
fn friction_in_one_dimension() {
    let msg = error_for("normal = [1.0]", "normal = [1.0]\nfriction = 0.3");
    assert!(msg.contains("contacts[0].friction = 0.3"), "{msg}");
}

#[test]
fn missing_file_names_the_path() {
    let err = Scene::load(&repo_path("scenes/no_such_scene.toml")).unwrap_err();
    assert!(err.to_string().contains("no_such_scene.toml"), "{err}");
}

#[test]
fn spring_between_a_node_and_itself() {
    let msg = h_error_for(
        "node1 = \"left.mid\"\nnode2 = \"mass\"",
        "node1 = \"mass\"\nnode2 = \"mass\"",
    );
    assert!(msg.contains("springs[0].node2 = \"mass\""), "{msg}");
}

#[test]
fn node_without_mass_or_stiffness() {
    let msg = h_error_for(
        "[[point_masses]]",
        "[[nodes]]\nname = \"loose\"\nx = 5.0\n\n[[point_masses]]",
    );
    assert!(
        msg.contains("node 'loose' dof x has neither mass nor stiffness"),
        "{msg}"
    );
}

#[test]
fn negative_contact_gap() {
    let msg = h_error_for(
        "normal = [1.0, 0.0]   # gap",
        "gap = -0.02\nnormal = [1.0, 0.0]   # gap",
    );
    assert!(msg.contains("contacts[0].gap = -0.02"), "{msg}");
}

#[test]
fn non_positive_excitation_frequency() {
    let msg = h_error_for("frequency = 4.0", "frequency = 0.0");
    assert!(
        msg.contains("base_excitation.acceleration.frequency"),
        "{msg}"
    );
    let msg = h_error_for("frequency = 4.0", "frequency = -4.0");
    assert!(msg.contains("-4"), "{msg}");
}

#[test]
fn frames_need_two_dimensions() {
    let msg = h_error_for("dimension = 2", "dimension = 1");
    assert!(msg.contains("frames"), "{msg}");
}

/// [`rejected`] on the punch scene.
fn punch_error_for(from: &str, to: &str) -> String {
    rejected("punch_frictionless", from, to)
}

#[test]
fn rigid_surface_with_one_point() {
    let msg = punch_error_for(
        "points = [[10.0, 15.0], [0.0, 10.0], [-10.0, 15.0]]",
        "points = [[10.0, 15.0]]",
    );
    assert!(
        msg.contains("rigid_surfaces[0].points = 1 point(s)"),
        "{msg}"
    );
}

#[test]
fn incompressible_plane_strain() {
    let msg = punch_error_for("poisson = 0.3", "poisson = 0.5");
    assert!(msg.contains("poisson") && msg.contains("0.5"), "{msg}");
}

#[test]
fn missing_mesh_file_and_not_gmsh_4() {
    let block = "origin = [0.0, 0.0]\nsize = [10.0, 10.0]\nnx = 10\nny = 10";
    let msg = punch_error_for(block, "mesh = \"no_such.msh\"");
    assert!(
        msg.contains("blocks[0].mesh = \"no_such.msh\"") && msg.contains("no_such.msh"),
        "{msg}"
    );
    let v22 = repo_path("tests/data/version22.msh");
    let msg = punch_error_for(block, &format!("mesh = \"{}\"", v22.display()));
    assert!(msg.contains("2.2"), "{msg}");
}

#[test]
fn clockwise_mesh_element() {
    let cw = repo_path("tests/data/clockwise.msh");
    let block = "origin = [0.0, 0.0]\nsize = [10.0, 10.0]\nnx = 10\nny = 10";
    let msg = punch_error_for(block, &format!("mesh = \"{}\"", cw.display()));
    assert!(msg.contains("signed area"), "{msg}");
}

#[test]
fn contact_node_inside_the_punch() {
    let msg = punch_error_for("[[10.0, 15.0], [0.0, 10.0]", "[[10.0, 15.0], [0.0, 9.0]");
    assert!(msg.contains("inside the surface"), "{msg}");
}

/// Penalty contact (docs/penalty.md): the stiffness is required, positive, only
/// used with the penalty law, and not combined with the contact-stabilised scheme.
#[test]
fn penalty_settings() {
    let remedy = "remedy = \"mass_redistribution\"";
    let msg = error_for(remedy, "remedy = \"none\"\nlaw = \"penalty\"");
    assert!(msg.contains("contact_method.penalty = (missing)"), "{msg}");
    let msg = error_for(
        remedy,
        "remedy = \"none\"\nlaw = \"penalty\"\npenalty = -1.0",
    );
    assert!(msg.contains("contact_method.penalty = -1"), "{msg}");
    let msg = error_for(remedy, "remedy = \"none\"\npenalty = 100.0");
    assert!(msg.contains("contact_method.penalty = 100"), "{msg}");
    assert!(msg.contains("law = \"penalty\""), "{msg}");
    let msg = rejected(
        "bar_impact_dissimilar",
        "remedy = \"contact_stabilized\"",
        "remedy = \"contact_stabilized\"\nlaw = \"penalty\"\npenalty = 100.0",
    );
    assert!(
        msg.contains("contact_method.remedy = contact_stabilized"),
        "{msg}"
    );
    let msg = error_for(remedy, "law = \"springs\"");
    assert!(msg.contains("springs"), "{msg}");
}

/// [`rejected`] on the two-block scene.
fn blocks_error_for(from: &str, to: &str) -> String {
    rejected("two_blocks", from, to)
}

#[test]
fn surface_contact_errors() {
    let msg = blocks_error_for(r#"surface = "lower.top""#, r#"surface = "lower.roof""#);
    assert!(
        msg.contains(r#"surface_contacts[0].surface = "lower.roof""#)
            && msg.contains("no edge set"),
        "{msg}"
    );
    let msg = blocks_error_for(r#"surface = "lower.top""#, r#"surface = "lower.5""#);
    assert!(
        msg.contains(r#"surface_contacts[0].surface = "lower.5""#) && msg.contains("has 1 node(s)"),
        "{msg}"
    );
    let msg = blocks_error_for(
        r#"nodes = ["upper.bottom"]"#,
        r#"nodes = ["upper.bottom", "lower.121"]"#,
    );
    assert!(
        msg.contains(r#"surface_contacts[0].nodes[1] = "lower.121""#)
            && msg.contains("node of the surface 'lower.top' itself"),
        "{msg}"
    );
    let msg = blocks_error_for("origin = [0.0, 0.0]", "origin = [0.0, -0.5]");
    assert!(
        msg.contains(r#"surface_contacts[0].nodes[0] = "upper.0""#)
            && msg.contains("starts 5.000000e-1 inside the surface 'lower.top'"),
        "{msg}"
    );
    let msg = blocks_error_for("velocity = [0.0, -0.1]", "velocity = [0.0, nan]");
    assert!(msg.contains("blocks[1].velocity = NaN"), "{msg}");
}

/// Central differences need penalty contact and no chatter remedy.
#[test]
fn central_difference_settings() {
    let explicit = "t_end = 0.4\nmethod = \"central_difference\"";
    let msg = error_for("t_end = 0.4", explicit);
    assert!(msg.contains("time.method = central_difference"), "{msg}");
    assert!(msg.contains("law = \"penalty\""), "{msg}");
    let text = std::fs::read_to_string(repo_path("scenes/bar_impact.toml"))
        .unwrap()
        .replacen("t_end = 0.4", explicit, 1)
        .replacen(
            "remedy = \"mass_redistribution\"",
            "remedy = \"mass_redistribution\"\nlaw = \"penalty\"\npenalty = 400.0",
            1,
        );
    let msg = Scene::from_toml(&text, "bad.toml", "bad")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("bad.toml: contact_method.remedy = mass_redistribution"),
        "{msg}"
    );
}

/// Moreau-Jean: theta in [1/2, 1], restitution in [0, 1], no penalty law.
#[test]
fn moreau_jean_settings() {
    let mj = "t_end = 0.4\nmethod = \"moreau_jean\"";
    let msg = error_for("t_end = 0.4", &format!("{mj}\ntheta = 0.3"));
    assert!(msg.contains("time.theta = 0.3"), "{msg}");
    let msg = error_for("t_end = 0.4", &format!("{mj}\nrestitution = 1.5"));
    assert!(msg.contains("time.restitution = 1.5"), "{msg}");
    let text = std::fs::read_to_string(repo_path("scenes/bar_impact.toml"))
        .unwrap()
        .replacen("t_end = 0.4", mj, 1)
        .replacen(
            "remedy = \"mass_redistribution\"",
            "remedy = \"none\"\nlaw = \"penalty\"\npenalty = 400.0",
            1,
        );
    let msg = Scene::from_toml(&text, "bad.toml", "bad")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("bad.toml: contact_method.law = penalty"),
        "{msg}"
    );
    // the per-step solver is Newmark's: Moreau-Jean uses Lemke, not a silently
    // ignored choice
    let robust = text.replacen("law = \"penalty\"\npenalty = 400.0", "", 1)
        + "\n[lcp]\nsolver = \"robust\"\n";
    let msg = Scene::from_toml(&robust, "bad.toml", "bad")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("bad.toml: lcp.solver = \"robust\": chooses the LCP solver of Newmark"),
        "{msg}"
    );
}

/// What the new checks must still accept: dt = t_end (one step), and theta and
/// restitution under Moreau-Jean (each is an error under Newmark:
/// tests/bad_inputs/scene/time_theta_under_newmark.toml).
#[test]
fn boundary_cases_still_load() {
    let text = std::fs::read_to_string(repo_path("scenes/bar_impact.toml")).unwrap();
    let one_step = text.replacen("\ndt = 0.005", "\ndt = 0.4", 1);
    let scene = Scene::from_toml(&one_step, "one.toml", "one").expect("dt = t_end loads");
    assert_eq!(scene.steps(), 1);
    let mj = text
        .replacen(
            "t_end = 0.4",
            "t_end = 0.4\nmethod = \"moreau_jean\"\ntheta = 0.7\nrestitution = 0.5",
            1,
        )
        .replacen("remedy = \"mass_redistribution\"", "remedy = \"none\"", 1);
    let scene = Scene::from_toml(&mj, "mj.toml", "mj").expect("Moreau-Jean takes theta");
    assert_eq!(
        scene.settings.method,
        pqcontact::time::Method::MoreauJean {
            theta: 0.7,
            restitution: 0.5,
            remedy: pqcontact::scene::ChatterRemedy::None,
        }
    );
}

/// The typed settings of the scene keys: the bar scene states only defaults (beta
/// 1/4, gamma 1/2, mass redistribution, the PQP law, no `[lcp]`), so it parses to
/// `Settings::default()`; the keys of the other methods and of `[lcp]` arrive in
/// their variant's fields, `max_pivots = 0` as the automatic limit.
#[test]
fn scene_keys_parse_to_the_typed_settings() {
    use pqcontact::lcp::LcpMethod;
    use pqcontact::time::{ChatterRemedy, ContactModel, Method, Settings};
    use std::num::NonZeroUsize;
    let text = std::fs::read_to_string(repo_path("scenes/bar_impact.toml")).unwrap();
    let load = |text: &str| {
        Scene::from_toml(text, "s.toml", "s")
            .expect("loads")
            .settings
    };
    assert_eq!(load(&text), Settings::default());
    let h = crate::shipped("h_structure_4hz").settings.method;
    assert!(
        matches!(
            h,
            Method::Newmark {
                remedy: ChatterRemedy::ContactStabilized,
                contact: ContactModel::Pqp,
                ..
            }
        ),
        "{h:?}"
    );
    let penalty = text.replacen(
        "remedy = \"mass_redistribution\"",
        "remedy = \"none\"\nlaw = \"penalty\"\npenalty = 400.0",
        1,
    );
    let explicit = penalty.replacen(
        "t_end = 0.4",
        "t_end = 0.4\nmethod = \"central_difference\"",
        1,
    );
    assert_eq!(
        load(&explicit).method,
        Method::CentralDifference {
            penalty: Some(400.0)
        }
    );
    let pivots = |n: usize| {
        load(&format!(
            "{text}\n[lcp]\nmax_pivots = {n}\nsolver = \"robust\"\n"
        ))
        .lcp
    };
    assert_eq!(pivots(0).max_pivots, None);
    let lcp = pivots(7);
    assert_eq!(lcp.max_pivots, NonZeroUsize::new(7));
    match lcp.method() {
        LcpMethod::Robust(r) => assert_eq!(r.lemke.max_pivots, NonZeroUsize::new(7)),
        other => panic!("robust expected, got {other:?}"),
    }
}

/// [`error_for`] with generalized-alpha's keys after `gamma = 0.5` in [time].
fn alpha_error_for(keys: &str) -> String {
    error_for("gamma = 0.5", &format!("gamma = 0.5\n{keys}"))
}

#[test]
fn generalized_alpha_parameters() {
    let ga = "method = \"generalized_alpha\"\n";
    let msg = alpha_error_for(&format!("{ga}rho_inf = 1.5"));
    assert!(
        msg.contains("time.rho_inf = 1.5") && msg.contains("[0, 1]"),
        "{msg}"
    );
    let msg = alpha_error_for(&format!("{ga}rho_inf = 0.5\nalpha_m = 0.0\nalpha_f = 0.2"));
    assert!(
        msg.contains("time.rho_inf = 0.5") && msg.contains("not both"),
        "{msg}"
    );
    let msg = alpha_error_for(&format!("{ga}alpha_m = 0.1"));
    assert!(
        msg.contains("time.alpha_m = 0.1") && msg.contains("alpha_f"),
        "{msg}"
    );
    let msg = alpha_error_for(&format!("{ga}alpha_m = 0.4\nalpha_f = 0.2"));
    assert!(
        msg.contains("time.alpha_m = 0.4") && msg.contains("alpha_f = 0.2"),
        "{msg}"
    );
    let msg = alpha_error_for("rho_inf = 0.5");
    assert!(
        msg.contains("time.rho_inf = 0.5") && msg.contains("generalized"),
        "{msg}"
    );
    let msg = error_for("beta = 0.25", &format!("beta = 0.3\n{ga}"));
    assert!(
        msg.contains("time.beta = 0.3") && msg.contains("derived"),
        "{msg}"
    );
    let text = crate::bar_impact_with(&[
        ("gamma = 0.5", "gamma = 0.5\nmethod = \"generalized_alpha\""),
        (
            "remedy = \"mass_redistribution\"",
            "remedy = \"contact_stabilized\"",
        ),
    ]);
    let msg = Scene::from_toml(&text, "bad.toml", "bad")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("bad.toml: ") && msg.contains("contact_method.remedy = contact_stabilized"),
        "{msg}"
    );
    assert!(!msg.contains('\n'), "{msg}");
}
