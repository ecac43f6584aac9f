//! The `pqcontact` binary: exit codes, one-line errors, output files.

use crate::repo_path;
use std::path::PathBuf;
use std::process::Command;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pqcontact-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn pqcontact(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pqcontact"))
        .args(args)
        .output()
        .expect("binary runs")
}

#[test]
fn run_writes_history_and_summary() {
    let out = temp_dir("run");
    let scene = repo_path("scenes/bar_impact.toml");
    let o = pqcontact(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "complete");
    assert_eq!(summary["scene"], "bar_impact");
    assert_eq!(summary["dofs"], 82);
    assert_eq!(summary["steps"], 80);
    for key in ["wall_time_s", "dt"] {
        assert!(summary[key].is_number(), "{key}");
    }
    // the parts of the steps' time are inside the run's wall time
    let parts = &summary["wall_time_parts"];
    let part_sum: f64 = ["free_increment_s", "lcp_s", "recovery_s"]
        .iter()
        .map(|k| parts[k].as_f64().expect(k))
        .sum();
    assert!(part_sum > 0.0 && part_sum < summary["wall_time_s"].as_f64().unwrap());
    let c = &summary["contacts"][0];
    assert_eq!(c["name"], "interface");
    assert!(c["closed_intervals"].is_array() && c["switches"].is_number());
    assert!(c["max_penetration"].as_f64().unwrap() <= 1e-12);
    assert!(summary["energy"]["initial"].is_number() && summary["energy"]["final"].is_number());
    assert_eq!(summary["lcp"]["solves"], 80);
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = history.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,interface.normal_force,interface.gap,interface.state,bar1.end.u,bar2.start.u,kinetic_energy,strain_energy,total_energy,external_work,dissipated_energy,contact_work"
    );
    assert_eq!(lines.count(), 81, "initial state plus 80 steps");
    assert!(!out.join("history.csv.part").exists());
}

#[test]
fn bad_scene_exits_non_zero_with_one_line() {
    let dir = temp_dir("bad");
    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(repo_path("scenes/bar_impact.toml")).unwrap();
    std::fs::write(
        &bad,
        text.replace("youngs_modulus = 100.0", "youngs_modulus = -1.0"),
    )
    .unwrap();
    let out = dir.join("out");
    let o = pqcontact(&["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: ")
            && err.contains("bad.toml")
            && err.contains("youngs_modulus = -1"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    assert!(
        !out.exists(),
        "nothing is written for a scene that does not load"
    );
}

/// Consistent mass with gamma = 0.6 and beta = 1/4 is only conditionally stable
/// (beta < (gamma + 1/2)^2 / 4) and blows up at the paper's dt: the run stops with
/// the step and time, keeps what it wrote as history.incomplete.csv, and the summary
/// says "failed".
#[test]
fn blow_up_is_reported_and_output_marked_incomplete() {
    let dir = temp_dir("blowup");
    let scene = dir.join("unstable.toml");
    let text = std::fs::read_to_string(repo_path("scenes/bar_impact.toml")).unwrap();
    std::fs::write(
        &scene,
        text.replace("gamma = 0.5", "gamma = 0.6")
            .replace("t_end = 0.4", "t_end = 100.0"),
    )
    .unwrap();
    let out = dir.join("out");
    let o = pqcontact(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("step ") && err.contains("t = ") && err.contains("try: "),
        "{err}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "failed");
    assert!(summary["error"].as_str().unwrap().contains("not finite"));
    assert!(out.join("history.incomplete.csv").exists());
    assert!(!out.join("history.csv").exists());
}

/// `--allow-large` lifts the size limits: a scene of 10^9 steps is refused without
/// it (one line naming time.dt and the limit) and loads with it (`modes` only
/// builds the model, it does not step).
#[test]
fn allow_large_lifts_the_size_limits() {
    let scene = repo_path("tests/bad_inputs/scene/time_too_many_steps.toml");
    let scene = scene.to_str().unwrap();
    let o = pqcontact(&["modes", scene, "--count", "1"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("time.dt = 4e-10") && err.contains("more than the limit 1e8"),
        "{err}"
    );
    let o = pqcontact(&["--allow-large", "modes", scene, "--count", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.starts_with("1 "), "one mode: {out}");
}

/// A FIFO is refused at once (reading it would block until a writer comes), as a
/// scene and as an LCP file.
#[cfg(unix)]
#[test]
fn fifo_is_refused_without_blocking() {
    let dir = temp_dir("fifo");
    let fifo = dir.join("problem.dat");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    for args in [
        vec!["lcp", "solve", fifo.to_str().unwrap()],
        vec!["modes", fifo.to_str().unwrap()],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_pqcontact"))
            .args(&args)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let start = std::time::Instant::now();
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break status;
            }
            if start.elapsed() > std::time::Duration::from_secs(10) {
                child.kill().unwrap();
                panic!("{args:?} blocked on the FIFO");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        let mut err = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
        assert_eq!(status.code(), Some(1), "{err}");
        assert!(err.contains("is not a regular file (a FIFO)"), "{err}");
    }
}
