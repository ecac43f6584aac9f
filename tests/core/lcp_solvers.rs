//! The LCP solver interface: PGS, the Clarabel QP, Lemke-Howson, enumeration and the robust
//! default on the Siconos LCP and 2-D friction collections; LCP files in JSON and Siconos
//! text; `pqcontact lcp solve` and `run --export-lcp` (docs/method.md section 4;
//! docs/verification.md section 6).

use faer::{Mat, MatRef};
use pqcontact::lcp::fc2d::{read_fc2d, read_gfc2d, Fc2d, Nsgs};
use pqcontact::lcp::fc2d_active_set::ActiveSet;
use pqcontact::lcp::{
    complementarity_residual, json, siconos, LcpSolver, LcpStatus, Lemke, LemkeHowson, Pgs,
    QpSolver, Robust,
};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::process::Command;

const SICONOS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/references/siconos");

/// The acceptance tolerance of the issue: relative complementarity residual below 1e-10.
const ACCEPT: f64 = 1e-10;

fn siconos(sub: &str, name: &str) -> PathBuf {
    Path::new(SICONOS).join(sub).join(name)
}

/// Residual recomputed here from z alone (w = M z + q), independent of the solver's w.
fn residual_of(m: MatRef<'_, f64>, q: &[f64], z: &[f64]) -> f64 {
    let w: Vec<f64> = (0..q.len())
        .map(|i| q[i] + (0..q.len()).map(|j| m[(i, j)] * z[j]).sum::<f64>())
        .collect();
    complementarity_residual(m, q, z, &w)
}

/// A row with `q_i < 0` and `M_ij <= 0` for all j: `w_i < 0` for every z >= 0, no solution.
fn infeasible_row(m: MatRef<'_, f64>, q: &[f64]) -> Option<usize> {
    (0..q.len()).find(|&i| q[i] < 0.0 && (0..q.len()).all(|j| m[(i, j)] <= 0.0))
}

/// Every Siconos LCP: the default solver solves each file that has a solution with residual
/// <= 1e-10 (recomputed from z), and the only unsolved file carries an infeasibility
/// certificate (so "solved" is never reported without a solution).
#[test]
fn robust_solves_every_siconos_lcp_with_a_solution() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(Path::new(SICONOS).join("lcp"))
        .expect("Siconos LCP folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "dat"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 20);
    let mut unsolved = Vec::new();
    for path in &files {
        let (m, q) = siconos::read_lcp(path).expect("reads");
        let sol = Robust::default().solve(m.as_ref(), &q);
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if sol.status == LcpStatus::Solved {
            let r = residual_of(m.as_ref(), &q, &sol.z);
            assert!(
                r <= ACCEPT && sol.residual <= ACCEPT,
                "{name}: residual {r:e}"
            );
        } else {
            assert!(
                infeasible_row(m.as_ref(), &q).is_some(),
                "{name}: {:?} without a certificate",
                sol.status
            );
            unsolved.push(name);
        }
    }
    assert_eq!(unsolved, ["lcp_Pang_isolated_sol_perturbed.dat"]);
}

/// lcp_CPS_3 (a bimatrix game): Lemke ends on a ray with either covering vector, as in
/// Siconos; Lemke-Howson solves it, and the robust default reaches it as its third stage.
#[test]
fn cps3_needs_lemke_howson() {
    let (m, q) = siconos::read_lcp(&siconos("lcp", "lcp_CPS_3.dat")).expect("reads");
    assert_eq!(
        Lemke::default().solve(m.as_ref(), &q).status,
        LcpStatus::RayTermination
    );
    assert!(LemkeHowson::bimatrix_split(m.as_ref(), &q).is_some());
    let lh = LemkeHowson::default().solve(m.as_ref(), &q);
    assert_eq!(lh.status, LcpStatus::Solved);
    assert!(residual_of(m.as_ref(), &q, &lh.z) <= ACCEPT);
    let (sol, stages) = Robust::default().solve_traced(m.as_ref(), &q);
    assert_eq!(sol.status, LcpStatus::Solved);
    let methods: Vec<_> = stages.iter().map(|a| a.method).collect();
    assert_eq!(methods, ["lemke", "lemke-row-scaled", "lemke-howson"]);
}

/// One contact, W = I, mu = 1/2. q = (-1, 2): sliding, r = (1, -1/2), u = (0, 3/2).
/// q = (-1, 1/5): sticking, r = (1, -1/5), u = 0. Both from Coulomb's law by hand; the LCP
/// (Lemke) and the block Gauss-Seidel reproduce them to round-off.
#[test]
fn fc2d_single_contact_by_hand() {
    let w = [(0, 0, 1.0), (1, 1, 1.0)];
    for (q, r_exact, u_exact) in [
        ([-1.0, 2.0], [1.0, -0.5], [0.0, 1.5]),
        ([-1.0, 0.2], [1.0, -0.2], [0.0, 0.0]),
    ] {
        let p = Fc2d::new(&w, q.to_vec(), vec![0.5]);
        let (m, lq) = p.to_lcp().expect("small");
        let sol = Lemke::default().solve(m.as_ref(), &lq);
        assert_eq!(sol.status, LcpStatus::Solved);
        let nsgs = Nsgs::default().solve(&p);
        assert_eq!(nsgs.status, LcpStatus::Solved);
        for r in [p.reaction(&sol.z), nsgs.r] {
            let u = p.velocity(&r);
            for k in 0..2 {
                assert!((r[k] - r_exact[k]).abs() <= 1e-14, "r = {r:?}");
                assert!((u[k] - u_exact[k]).abs() <= 1e-14, "u = {u:?}");
            }
            assert!(p.residual(&r) <= 1e-15);
        }
    }
}

/// The FC2D and GFC2D files up to 230 contacts: the robust LCP solve (Lemke) of the converted
/// problem has LCP and friction residuals <= 1e-10, and so do the block Gauss-Seidel and the
/// active-set solver.
/// (FrictionContactProblem00237/00727 and granular 00667 take 8-43 s in a release build:
/// `fc2d_large_files`, ignored by default.)
#[test]
fn fc2d_files_solved_by_lemke_and_nsgs() {
    let files = [
        "FC2D_SliderCrankLagrangian00000.dat",
        "FC2D_SliderCrankLagrangian00001.dat",
        "FrictionContactProblem00031.dat",
        "FrictionContactProblem00071.dat",
        "FrictionContactProblem00374.dat",
        "FrictionContactProblem00394.dat",
        "gfc2d_granularflowonwall_00000_00117.dat",
        "gfc2d_granularflowonwall_00069_00350.dat",
        "gfc2d_granularflowonwall_00230_00206.dat",
    ];
    for name in files {
        check_fc2d(name);
    }
}

/// The larger FC2D files, the same checks; the two granular files beyond the dense LCP
/// limit (2020 and 7002 contacts), where Gauss-Seidel stalls above 1e-10, by the active-set
/// solver alone, directly and as the default of `pqcontact lcp solve`.
#[test]
#[ignore = "35-46 s in a release build"]
fn fc2d_large_files() {
    for name in [
        "FrictionContactProblem00237.dat",
        "FrictionContactProblem00727.dat",
        "fc2d_granularflowonwall_00667_00000.dat",
    ] {
        check_fc2d(name);
    }
    for name in [
        "fc2d_granularflowonwall_02020_00213.dat",
        "fc2d_granularflowonwall_07002_00801.dat",
    ] {
        let p = read_fc2d(&siconos("fc2d", name)).expect("reads");
        assert!(p.to_lcp().is_none(), "{name} is beyond the dense LCP");
        let sol = ActiveSet::default().solve(&p);
        assert_eq!(sol.status, LcpStatus::Solved, "{name}");
        let fc = p.residual(&sol.r);
        assert!(fc <= ACCEPT, "{name}: friction residual {fc:e}");
        let path = siconos("fc2d", name);
        let v = solve_json(&["lcp", "solve", path.to_str().unwrap(), "--json"]);
        assert_eq!(v["status"], "solved", "{name}");
        assert_eq!(v["solver"], "active-set", "{name}");
        assert!(v["fc2d_residual"].as_f64().unwrap() <= ACCEPT, "{name}");
    }
}

fn check_fc2d(name: &str) {
    let path = siconos("fc2d", name);
    let p = if name.starts_with("gfc2d") {
        read_gfc2d(&path)
    } else {
        read_fc2d(&path)
    }
    .expect("reads");
    let (m, q) = p.to_lcp().expect("within the dense limit");
    let sol = Robust::default().solve(m.as_ref(), &q);
    assert_eq!(sol.status, LcpStatus::Solved, "{name}");
    assert!(residual_of(m.as_ref(), &q, &sol.z) <= ACCEPT, "{name}");
    let fc = p.residual(&p.reaction(&sol.z));
    assert!(fc <= ACCEPT, "{name}: friction residual {fc:e}");
    let nsgs = Nsgs::default().solve(&p);
    assert_eq!(nsgs.status, LcpStatus::Solved, "{name}");
    assert!(nsgs.residual <= ACCEPT, "{name}");
    let active = ActiveSet::default().solve(&p);
    assert_eq!(active.status, LcpStatus::Solved, "{name}");
    assert!(p.residual(&active.r) <= ACCEPT, "{name}");
}

/// Random FC2D problems with nc <= 4 contacts, W = L L^T + delta I (|L_ij| <= 1/2,
/// delta in [1/2, 1], so W is SPD with condition number <= 1 + 8 / 4 / (1/2) = 5) and
/// mu <= 0.3 (small friction: the solution is unique): the active-set iterations alone
/// (no Gauss-Seidel warm start or restart) satisfy Coulomb's law to 1e-10 and give Lemke's
/// u within 1e-8 U (the residual bound 1e-10 times cond(W) <= 5, with margin), U the
/// velocity scale of [`Fc2d::residual`].
#[test]
fn proptest_active_set_matches_lemke() {
    let strategy = (1usize..=4).prop_flat_map(|nc| {
        (
            prop::collection::vec(-0.5f64..0.5, 4 * nc * nc),
            prop::collection::vec(-1.0f64..1.0, 2 * nc),
            prop::collection::vec(0.0f64..0.3, nc),
            0.5f64..1.0,
        )
    });
    let mut runner = proptest::test_runner::TestRunner::new(proptest::test_runner::Config {
        cases: 200,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(6),
        ..Default::default()
    });
    let newton_only = ActiveSet {
        warm_sweeps: 0,
        restart_sweeps: 0,
        ..ActiveSet::default()
    };
    runner
        .run(&strategy, |(l, q, mu, delta)| {
            let n = q.len();
            let mut entries = Vec::new();
            for i in 0..n {
                for j in 0..n {
                    let v = (0..n).map(|k| l[i * n + k] * l[j * n + k]).sum::<f64>()
                        + if i == j { delta } else { 0.0 };
                    entries.push((i, j, v));
                }
            }
            let p = Fc2d::new(&entries, q.clone(), mu);
            let sol = newton_only.solve(&p);
            prop_assert_eq!(sol.status, LcpStatus::Solved);
            prop_assert!(p.residual(&sol.r) <= ACCEPT);
            let (m, lq) = p.to_lcp().expect("small");
            let lemke = Lemke::default().solve(m.as_ref(), &lq);
            prop_assert_eq!(lemke.status, LcpStatus::Solved);
            let u_lemke = p.velocity(&p.reaction(&lemke.z));
            let w_norm = (0..n)
                .map(|i| {
                    entries[i * n..(i + 1) * n]
                        .iter()
                        .map(|e| e.2.abs())
                        .sum::<f64>()
                })
                .fold(0.0, f64::max);
            let r_norm = sol.r.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
            let u_scale = q.iter().fold(w_norm * r_norm, |a, x| a.max(x.abs()));
            for (a, b) in sol.u.iter().zip(&u_lemke) {
                prop_assert!(
                    (a - b).abs() <= 1e-8 * u_scale,
                    "{:?} vs {:?}",
                    sol.u,
                    u_lemke
                );
            }
            Ok(())
        })
        .expect("the active set agrees with Lemke");
}

/// Random symmetric positive definite M = L L^T + delta I (n <= 8) and q: the LCP has a unique
/// solution. PGS (omega 1 and 1.5) and the Clarabel QP solve it and agree with Lemke within
/// 1e-7 relative (PGS stops at residual 1e-12; the solution's sensitivity to the residual is
/// bounded by cond(M) <= 1 + 8 * 4 / 0.1 ~ 300).
#[test]
fn proptest_pgs_and_qp_match_lemke_on_spd() {
    let strategy = (1usize..=8).prop_flat_map(|n| {
        (
            prop::collection::vec(-1.0f64..1.0, n * n),
            prop::collection::vec(-1.0f64..1.0, n),
            0.1f64..1.0,
        )
    });
    let mut runner = proptest::test_runner::TestRunner::new(proptest::test_runner::Config {
        cases: 200,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(6),
        ..Default::default()
    });
    runner
        .run(&strategy, |(l, q, delta)| {
            let n = q.len();
            let m = Mat::from_fn(n, n, |i, j| {
                (0..n).map(|k| l[i * n + k] * l[j * n + k]).sum::<f64>()
                    + if i == j { delta } else { 0.0 }
            });
            let lemke = Lemke::default().solve(m.as_ref(), &q);
            prop_assert_eq!(lemke.status, LcpStatus::Solved);
            let scale = lemke.z.iter().fold(1.0_f64, |a, x| a.max(x.abs()));
            let solvers: [(&str, &dyn LcpSolver); 3] = [
                ("pgs", &Pgs::default()),
                (
                    "sor",
                    &Pgs {
                        omega: 1.5,
                        ..Pgs::default()
                    },
                ),
                ("qp", &QpSolver::default()),
            ];
            for (name, s) in solvers {
                let sol = s.solve(m.as_ref(), &q);
                prop_assert_eq!(sol.status, LcpStatus::Solved, "{}", name);
                prop_assert!(residual_of(m.as_ref(), &q, &sol.z) <= ACCEPT);
                for (a, b) in sol.z.iter().zip(&lemke.z) {
                    prop_assert!(
                        (a - b).abs() <= 1e-7 * scale,
                        "{}: {:?} vs {:?}",
                        name,
                        sol.z,
                        lemke.z
                    );
                }
            }
            Ok(())
        })
        .expect("PGS and QP agree with Lemke");
}

/// Non-convergence and misuse are reported, never "solved": PGS on a zero diagonal, PGS at
/// its sweep limit, the QP on a non-symmetric M, Lemke-Howson off its structure.
#[test]
fn solvers_report_failures() {
    let m = Mat::from_fn(2, 2, |i, j| if i == j { 0.0 } else { 1.0 });
    let q = [-1.0, -1.0];
    assert_eq!(
        Pgs::default().solve(m.as_ref(), &q).status,
        LcpStatus::NumericalFailure
    );
    let spd = Mat::from_fn(2, 2, |i, j| if i == j { 1.0 } else { 0.9 });
    let capped = Pgs {
        max_sweeps: 2,
        ..Pgs::default()
    }
    .solve(spd.as_ref(), &[-1.0, -1.0]);
    assert_eq!(capped.status, LcpStatus::MaxPivots);
    assert_eq!(capped.pivots, 2);
    let skew = Mat::from_fn(2, 2, |i, j| [[2.0, 1.0], [0.0, 2.0]][i][j]);
    assert_eq!(
        QpSolver::default().solve(skew.as_ref(), &q).status,
        LcpStatus::NumericalFailure
    );
    assert_eq!(
        LemkeHowson::default().solve(skew.as_ref(), &q).status,
        LcpStatus::NumericalFailure
    );
}

/// Writing then reading an LCP gives back exactly the same numbers, in both formats.
#[test]
fn lcp_files_round_trip_exactly() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("lcp_round_trip");
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let n = 5;
    let m = Mat::from_fn(n, n, |i, j| {
        ((i * 7 + j * 3) as f64).sin() / 3.0 + 1e-17 * j as f64
    });
    let q: Vec<f64> = (0..n).map(|i| (i as f64 * 0.1).exp() - 1.3).collect();
    siconos::write_lcp(&dir.join("a.dat"), m.as_ref(), &q).expect("writes");
    json::write_lcp(&dir.join("a.json"), m.as_ref(), &q).expect("writes");
    for (m2, q2) in [
        siconos::read_lcp(&dir.join("a.dat")).expect("reads"),
        json::read_lcp(&dir.join("a.json")).expect("reads"),
    ] {
        assert_eq!(q2, q);
        assert!((0..n).all(|i| (0..n).all(|j| m2[(i, j)].to_bits() == m[(i, j)].to_bits())));
    }
    std::fs::write(
        dir.join("bad.json"),
        r#"{"n": 2, "M": [[1, 0]], "q": [1, 2]}"#,
    )
    .unwrap();
    let err = json::read_lcp(&dir.join("bad.json"))
        .expect_err("M has one row")
        .to_string();
    assert!(
        err.contains("bad.json") && err.contains("M has 1 rows"),
        "{err}"
    );
}

fn pqcontact(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pqcontact"))
        .args(args)
        .output()
        .expect("binary runs")
}

/// The JSON report of `pqcontact ARGS`, checking that the exit code is the one
/// docs/lcp-format.md gives for its status (0 solved, 3 ray termination, 4 max
/// pivots, 5 numerical failure).
fn solve_json(args: &[&str]) -> serde_json::Value {
    let o = pqcontact(args);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON report");
    let expected = match v["status"].as_str().unwrap() {
        "solved" => 0,
        "ray_termination" => 3,
        "max_pivots" => 4,
        "numerical_failure" => 5,
        other => panic!("status {other}"),
    };
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(expected), "{}: {err}", v["status"]);
    if expected != 0 {
        assert!(
            err.contains("not solved") && err.lines().count() == 1,
            "{err}"
        );
    }
    v
}

/// `pqcontact lcp solve`: the default solves CPS_3, `--solver lemke` reports the ray
/// (exit code 3), the perturbed Pang file is not solved (a non-zero exit code), an FC2D
/// file reports both residuals, and a bad solver name is a one-line error.
#[test]
fn cli_lcp_solve() {
    let cps3 = siconos("lcp", "lcp_CPS_3.dat");
    let cps3 = cps3.to_str().unwrap();
    let v = solve_json(&["lcp", "solve", cps3, "--json"]);
    assert_eq!(v["status"], "solved");
    assert!(v["residual"].as_f64().unwrap() <= ACCEPT);
    assert_eq!(v["z"].as_array().unwrap().len(), 4);
    assert!(v["iterations"].as_u64().unwrap() >= 1);
    let v = solve_json(&["lcp", "solve", cps3, "--solver", "lemke", "--json"]);
    assert_eq!(v["status"], "ray_termination");
    let pang = siconos("lcp", "lcp_Pang_isolated_sol_perturbed.dat");
    let v = solve_json(&["lcp", "solve", pang.to_str().unwrap(), "--json"]);
    assert_ne!(v["status"], "solved");
    let fc = siconos("fc2d", "FrictionContactProblem00394.dat");
    for solver in ["robust", "pgs"] {
        let v = solve_json(&[
            "lcp",
            "solve",
            fc.to_str().unwrap(),
            "--solver",
            solver,
            "--json",
        ]);
        assert_eq!(v["status"], "solved", "{solver}");
        assert_eq!(v["contacts"], 6);
        assert!(v["fc2d_residual"].as_f64().unwrap() <= ACCEPT, "{solver}");
    }
    let o = pqcontact(&["lcp", "solve", cps3, "--solver", "simplex"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown LCP solver 'simplex'"));
}

/// `run --export-lcp`: one step_<n>.dat and .json per contact solve; the two files hold the
/// same LCP bit for bit, and re-solving them with the run's solver (Lemke, covering vector of
/// ones for the frictionless bar impact) gives the run's solution z (recorded in the JSON
/// file) bit for bit and reproduces the summary's largest pivot count and largest residual
/// exactly.
#[test]
fn cli_export_lcp_round_trips() {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("export_lcp");
    let _ = std::fs::remove_dir_all(&root);
    let (out, lcps) = (root.join("out"), root.join("lcps"));
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/bar_impact.toml");
    let o = pqcontact(&[
        "run",
        scene,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--export-lcp",
        lcps.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let solves = summary["lcp"]["solves"].as_u64().unwrap() as usize;
    let mut dats: Vec<PathBuf> = std::fs::read_dir(&lcps)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "dat"))
        .collect();
    dats.sort();
    assert_eq!(dats.len(), solves);
    let (mut pivots_max, mut residual_max) = (0, 0.0_f64);
    for dat in &dats {
        let (m, q) = siconos::read_lcp(dat).expect("reads");
        let (mj, qj, zj) =
            json::read_lcp_with_solution(&dat.with_extension("json")).expect("reads");
        assert_eq!(q, qj);
        assert!(m == mj, "{}", dat.display());
        let sol = Lemke::default().solve(m.as_ref(), &q);
        assert_eq!(sol.status, LcpStatus::Solved);
        assert_eq!(Some(sol.z.clone()), zj, "{}", dat.display());
        pivots_max = pivots_max.max(sol.pivots);
        residual_max = residual_max.max(sol.residual);
    }
    assert_eq!(
        pivots_max as u64,
        summary["lcp"]["pivots_max"].as_u64().unwrap()
    );
    assert_eq!(
        residual_max,
        summary["lcp"]["max_complementarity_residual"]
            .as_f64()
            .unwrap()
    );
}

/// `[lcp] solver`: an unknown name is an error naming the key and the value; `"qp"` (the
/// bar impact is frictionless, so M is symmetric positive semidefinite) and `"robust"` give the
/// contact forces of Lemke within 1e-9 of the largest force (the QP is polished to an exact
/// complementary point, so the difference is round-off of the LU solves).
#[test]
fn scene_chooses_the_lcp_solver() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/bar_impact.toml"
    ))
    .expect("shipped scene");
    let with = |solver: &str| format!("{text}\n[lcp]\nsolver = \"{solver}\"\n");
    let err = pqcontact::scene::Scene::from_toml(&with("simplex"), "bad.toml", "bad")
        .expect_err("unknown solver")
        .to_string();
    assert!(
        err.contains("lcp.solver") && err.contains("simplex"),
        "{err}"
    );
    let forces = |solver: &str| -> Vec<f64> {
        let scene =
            pqcontact::scene::Scene::from_toml(&with(solver), "t.toml", "t").expect("valid");
        let mut sim = scene.simulation().expect("builds");
        (0..scene.steps())
            .map(|_| sim.step().expect("steps").contacts[0].normal_force)
            .collect()
    };
    let lemke = forces("lemke");
    let fmax = lemke.iter().fold(0.0_f64, |a, f| a.max(f.abs()));
    assert!(fmax > 0.0);
    for solver in ["qp", "robust"] {
        let other = forces(solver);
        let diff = lemke
            .iter()
            .zip(&other)
            .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
        assert!(diff <= 1e-9 * fmax, "{solver}: {diff:e} of {fmax:e}");
    }
}
