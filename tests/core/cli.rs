//! The `pqcontact` binary: exit codes, one-line errors, output files.

use crate::{bar_impact_with, repo_path};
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
/// the step and time, keeps what it wrote as history.incomplete.csv in out.failed/,
/// and the summary says "failed".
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
    // a first run that fails leaves no --out folder, only the marked one beside it
    assert!(!out.exists());
    let failed = dir.join("out.failed");
    let summary = json(&failed.join("summary.json"));
    assert_eq!(summary["status"], "failed");
    assert!(summary["error"]
        .as_str()
        .unwrap()
        .starts_with("step 29, t = 0.145: the run diverged: kinetic energy"));
    assert!(failed.join("history.incomplete.csv").exists());
    assert!(!failed.join("history.csv").exists());
}

/// The arguments of a quiet run of `scene` into `out`.
fn run_args(scene: &std::path::Path, out: &std::path::Path) -> Vec<String> {
    [
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]
    .map(String::from)
    .to_vec()
}

/// scenes/bar_impact.toml with `edits` ([`bar_impact_with`]) written to `dir/name`.
fn bars_scene(dir: &std::path::Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bar_impact_with(edits)).unwrap();
    path
}

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn names(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A diverging rerun into the folder of a complete run (issue 12): the complete
/// results stay byte for byte; the failed run's files go to `<out>.failed/` alone
/// (no vtk/ of the earlier run beside them); a later complete run replaces `<out>`
/// whole (no stale vtk/) and removes the stale `<out>.failed/`.
#[test]
fn failing_rerun_keeps_the_previous_results() {
    let dir = temp_dir("rerun-failed");
    let out = dir.join("out");
    let with_vtk = bars_scene(
        &dir,
        "vtk.toml",
        &[("[output]", "[output]\nvtk_every = 20")],
    );
    let o = pqcontact(
        &run_args(&with_vtk, &out)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("vtk").is_dir());
    let before: Vec<_> = ["summary.json", "history.csv", "history.pvd"]
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .to_vec();

    let diverging = bars_scene(
        &dir,
        "diverging.toml",
        &[
            ("beta = 0.25", "beta = 0.01"),
            ("gamma = 0.5", "gamma = 0.9"),
        ],
    );
    let o = pqcontact(
        &run_args(&diverging, &out)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert_eq!(o.status.code(), Some(1));
    let after: Vec<_> = ["summary.json", "history.csv", "history.pvd"]
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .to_vec();
    assert!(before == after, "the complete results changed");
    let failed = dir.join("out.failed");
    assert_eq!(json(&failed.join("summary.json"))["status"], "failed");
    assert_eq!(
        names(&failed),
        ["history.incomplete.csv", "history.svg", "summary.json"]
    );
    assert_eq!(
        names(&dir),
        ["diverging.toml", "out", "out.failed", "vtk.toml"]
    );

    let plain = repo_path("scenes/bar_impact.toml");
    let o = pqcontact(
        &run_args(&plain, &out)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(names(&out), ["history.csv", "history.svg", "summary.json"]);
    assert_eq!(names(&dir), ["diverging.toml", "out", "vtk.toml"]);
}

/// Runs `args` as the unprivileged user 65534 when the tests run as root (root
/// writes into read-only folders), else as the current user.
fn unprivileged(args: &[&str]) -> std::process::Output {
    let uid = Command::new("id").arg("-u").output().expect("id runs");
    let mut cmd = if String::from_utf8_lossy(&uid.stdout).trim() == "0" {
        let mut c = Command::new("setpriv");
        c.args(["--reuid=65534", "--regid=65534", "--clear-groups"])
            .arg(env!("CARGO_BIN_EXE_pqcontact"));
        c
    } else {
        Command::new(env!("CARGO_BIN_EXE_pqcontact"))
    };
    cmd.args(args).output().expect("binary runs")
}

/// A rerun whose folder cannot be written (a read-only parent): one clear line
/// naming the folder, exit 1, the earlier complete summary untouched.
#[test]
fn read_only_output_folder_is_a_clear_error() {
    let dir = temp_dir("read-only");
    let parent = dir.join("locked");
    std::fs::create_dir(&parent).unwrap();
    let out = parent.join("out");
    let scene = repo_path("scenes/bar_impact.toml");
    let args = run_args(&scene, &out);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert!(pqcontact(&args).status.success());
    let before = std::fs::read(out.join("summary.json")).unwrap();
    use std::os::unix::fs::PermissionsExt;
    for d in [&parent, &out] {
        std::fs::set_permissions(d, std::fs::Permissions::from_mode(0o555)).unwrap();
    }
    let o = unprivileged(&args);
    for d in [&parent, &out] {
        std::fs::set_permissions(d, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!(
            "error: {}: cannot create the run's working folder",
            parent.display()
        )) && err.contains("ermission denied"),
        "{err}"
    );
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    assert_eq!(names(&parent), ["out"]);
}

/// Sends `signal` to a run of a long scene once its history has lines, after a
/// complete run into the same `--out`: exit 128 + signal, `<out>` unchanged,
/// `<out>.interrupted/` with whole lines only in history.incomplete.csv (every line
/// with the header's field count, one per step done plus the initial state) and
/// `"status": "interrupted"` with steps_completed.
fn interrupted_rerun(signal: &str, code: i32) {
    let dir = temp_dir(&format!("signal-{signal}"));
    let out = dir.join("out");
    let scene = repo_path("scenes/bar_impact.toml");
    let args = run_args(&scene, &out);
    assert!(
        pqcontact(&args.iter().map(String::as_str).collect::<Vec<_>>())
            .status
            .success()
    );
    let before = std::fs::read(out.join("summary.json")).unwrap();
    let long = bars_scene(&dir, "long.toml", &[("t_end = 0.4", "t_end = 1e4")]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_pqcontact"))
        .args(run_args(&long, &out))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // wait for the working folder's history to hold some lines (a flushed buffer)
    let started = std::time::Instant::now();
    loop {
        let lines = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| {
                let p = e.unwrap().path();
                let name = p.file_name()?.to_str()?.to_owned();
                name.starts_with(".out.partial-").then_some(p)
            })
            .filter_map(|p| std::fs::read_to_string(p.join("history.csv.part")).ok())
            .map(|t| t.lines().count())
            .max()
            .unwrap_or(0);
        if lines > 3 {
            break;
        }
        assert!(started.elapsed().as_secs() < 120, "no history lines");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(code));
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    assert!(
        err.starts_with(&format!("error: interrupted by SIG{signal} after step ")),
        "{err}"
    );
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    let marked = dir.join("out.interrupted");
    let summary = json(&marked.join("summary.json"));
    assert_eq!(summary["status"], "interrupted");
    let done = summary["steps_completed"].as_u64().unwrap();
    assert!(done > 0 && done < 2_000_000, "{done}");
    let history = std::fs::read_to_string(marked.join("history.incomplete.csv")).unwrap();
    assert!(history.ends_with('\n'));
    let fields = |l: &str| l.split(',').count();
    let header = history.lines().next().unwrap();
    assert!(history.lines().all(|l| fields(l) == fields(header)));
    assert_eq!(history.lines().count() as u64, 2 + done);
    assert!(!marked.join("history.csv.part").exists());
    assert_eq!(names(&dir), ["long.toml", "out", "out.interrupted"]);
}

#[test]
fn sigint_stops_between_steps_with_exit_130() {
    interrupted_rerun("INT", 130);
}

#[test]
fn sigterm_stops_between_steps_with_exit_143() {
    interrupted_rerun("TERM", 143);
}

/// Without `--out` the folder is results/<name made safe> under the working
/// directory, for hostile names too: nothing is written outside results/ and
/// never into results/ itself.
#[test]
fn default_output_folder_stays_inside_results() {
    let dir = temp_dir("default-out");
    let work = dir.join("a").join("b");
    std::fs::create_dir_all(&work).unwrap();
    for (name, folder) in [
        ("../../x", "___.._x"),
        ("/abs/x", "_abs_x"),
        ("", "unnamed"),
        ("two\\nlines", "two_lines"),
    ] {
        let scene = bars_scene(
            &dir,
            "named.toml",
            &[("name = \"bar_impact\"", &format!("name = \"{name}\""))],
        );
        let o = Command::new(env!("CARGO_BIN_EXE_pqcontact"))
            .args(["run", scene.to_str().unwrap(), "--quiet"])
            .current_dir(&work)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let summary = json(&work.join("results").join(folder).join("summary.json"));
        assert_eq!(summary["status"], "complete", "{name}");
        assert_eq!(names(&work.join("results")), [folder], "{name}");
        std::fs::remove_dir_all(work.join("results")).unwrap();
    }
    assert_eq!(names(&dir), ["a", "named.toml"]);
    assert_eq!(names(&dir.join("a")), ["b"]);
    assert!(!std::path::Path::new("/abs").exists());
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
