//! Peer benchmarks (issue 18, item 1): pqcontact (PQP, and its penalty model) and the
//! peer engines of references/peer_bench.py (scikit-fem and DOLFINx, each the
//! straightforward and the strong variant, and pqcontact's condensed algorithm on
//! CHOLMOD) timed on the same scenes, meshes and machine in one run.
//!
//! pqcontact runs in this process; each peer engine runs as one Python process per
//! scene and mesh (so that its peak RSS is its own), single-threaded
//! (OMP_NUM_THREADS=1 and the like), and prints its measurement and its history.
//! Every engine's history (total normal and tangential force, strain energy per
//! step) is compared with pqcontact PQP at the same mesh (the peers solve the
//! penalty model, so they differ from PQP by O(1/eps): docs/method.md section 4),
//! with pqcontact's penalty run (the same model: round-off and the active-set
//! tolerance only), and with PQP at the finest mesh (the work-precision charts).

use crate::fit;
use crate::scale::refined;
use pqcontact::error::{Error, Result};
use pqcontact::run::Totals;
use pqcontact::scene::{Scene, SceneFile};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// pqcontact's two engines, then the peers: (engine, tool, variant, what it does).
pub const ENGINES: [(&str, &str, &str, &str); 7] = [
    (
        "pqcontact-pqp",
        "pqcontact",
        "pqp",
        "pqcontact, PQP law (Lemke on the condensed LCP)",
    ),
    (
        "pqcontact-penalty",
        "pqcontact",
        "penalty",
        "pqcontact, its penalty model (law = \"penalty\")",
    ),
    (
        "skfem-spsolve",
        "skfem",
        "straightforward",
        "scikit-fem, active set, fresh scipy spsolve per iteration",
    ),
    (
        "skfem-cholmod-woodbury",
        "skfem",
        "strong",
        "scikit-fem, CHOLMOD once + Woodbury per iteration",
    ),
    (
        "dolfinx-mumps",
        "dolfinx",
        "straightforward",
        "DOLFINx, fresh PETSc/MUMPS LU per iteration",
    ),
    (
        "dolfinx-cholesky-woodbury",
        "dolfinx",
        "strong",
        "DOLFINx, PETSc Cholesky (MUMPS) once + Woodbury",
    ),
    (
        "condensed-cholmod",
        "skfem",
        "condensed",
        "pqcontact's condensed algorithm in Python on CHOLMOD",
    ),
];

/// The scenes: the bars, and the two punches refined to n x n.
pub const BARS: &str = "scenes/bar_impact.toml";
pub const PUNCHES: [&str; 2] = [
    "scenes/punch_frictionless.toml",
    "scenes/punch_friction.toml",
];

/// What one measurement run does.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Config {
    pub meshes: Vec<usize>,
    pub penalty: f64,
    pub repeats: usize,
    /// Seconds of stepping per engine and mesh (over all its runs); a slower engine
    /// times its first steps only.
    pub budget_s: f64,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            meshes: vec![10, 40, 100, 224],
            penalty: 1e5,
            repeats: 3,
            budget_s: 60.0,
        }
    }
}

/// Per step after t = 0: the quantities compared between engines.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct History {
    pub normal_force: Vec<f64>,
    pub tangential_force: Vec<f64>,
    pub strain_energy: Vec<f64>,
}

impl History {
    fn quantities(&self) -> [&[f64]; 3] {
        [
            &self.normal_force,
            &self.tangential_force,
            &self.strain_energy,
        ]
    }

    /// max over quantities of max_k |a_k - b_k| / max_k |b_k|, over the steps both
    /// have (quantities that are zero in `reference`, the frictionless tangential
    /// force, are left out).
    pub fn difference(&self, reference: &History) -> f64 {
        self.quantities()
            .iter()
            .zip(reference.quantities())
            .filter_map(|(a, b)| {
                let m = a.len().min(b.len());
                let scale = fit::max_abs(&b[..m]);
                (scale > 0.0).then(|| fit::max_difference(&a[..m], &b[..m]) / scale)
            })
            .fold(0.0, f64::max)
    }
}

/// One engine on one scene and mesh.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Measurement {
    pub engine: String,
    pub tool: String,
    pub variant: String,
    pub dofs: usize,
    pub contact_dofs: usize,
    pub steps: usize,
    /// Fewer than `steps` when the budget ran out within the first run.
    pub steps_timed: usize,
    pub runs: usize,
    pub setup_s: f64,
    /// Minimum over the runs of the run's mean step.
    pub step_s: f64,
    /// Peak RSS of the engine's process (for pqcontact, of this process since its
    /// high-water mark was reset before the set-up), and the RSS before the set-up.
    pub peak_rss_mb: f64,
    pub rss_before_setup_mb: f64,
    #[serde(default)]
    pub iterations_per_step: Option<f64>,
    pub versions: BTreeMap<String, String>,
    pub history: History,
    /// step_s / pqcontact PQP's step_s at the same scene and mesh.
    #[serde(default)]
    pub ratio_to_pqp: f64,
    /// [`History::difference`] against pqcontact PQP at the same mesh, against
    /// pqcontact's penalty run, and against PQP at the finest mesh of the scene.
    #[serde(default)]
    pub error_vs_pqp: f64,
    #[serde(default)]
    pub error_vs_penalty: f64,
    #[serde(default)]
    pub error_vs_finest: f64,
}

/// One scene at one mesh (`n` = None for the bars).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Case {
    pub scene: String,
    pub n: Option<usize>,
    pub measurements: Vec<Measurement>,
    /// Engines that could not run: (engine, the reason).
    pub missing: Vec<(String, String)>,
}

/// The machine the run was on.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Machine {
    pub cpu: String,
    pub cores: usize,
    pub os: String,
    /// /proc/loadavg at the start and at the end of the run (other processes).
    #[serde(default)]
    pub load_average: Vec<String>,
}

/// A whole measurement: reports/performance.json.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Benchmark {
    pub date: String,
    pub machine: Machine,
    pub config: Config,
    pub command: String,
    pub total_s: f64,
    /// Known defects of this run's figures, shown at the top of the page.
    #[serde(default)]
    pub notes: Vec<String>,
    pub cases: Vec<Case>,
}

impl Case {
    pub fn get(&self, engine: &str) -> Option<&Measurement> {
        self.measurements.iter().find(|m| m.engine == engine)
    }
}

/// A peer's virtual environment, and what its Python must import.
pub struct Venv {
    pub dir: &'static str,
    pub imports: &'static str,
}

/// The venv of a peer tool (references/regenerate.sh makes both).
pub fn venv(tool: &str) -> Venv {
    match tool {
        "dolfinx" => Venv {
            dir: "references/.venv-fenicsx",
            imports: "import dolfinx_solver, dolfinx, petsc4py",
        },
        _ => Venv {
            dir: "references/.venv-skfem",
            imports: "import skfem, sksparse.cholmod",
        },
    }
}

/// How to install the peers: one command.
pub const INSTALL: &str = "apt-get install -y libsuitesparse-dev && references/install-peers.sh";

/// The Python of a peer tool when its venv exists and imports the peer's packages;
/// otherwise the reason.
pub fn peer_python(root: &Path, tool: &str) -> std::result::Result<PathBuf, String> {
    let v = venv(tool);
    let python = root.join(v.dir).join("bin/python");
    if !python.exists() {
        return Err(format!("{} is missing (install: {INSTALL})", v.dir));
    }
    let ok = Command::new(&python)
        .args(["-c", v.imports])
        .current_dir(root.join("references"))
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if ok {
        Ok(python)
    } else {
        Err(format!(
            "{} cannot `{}` (install: {INSTALL})",
            v.dir, v.imports
        ))
    }
}

/// Every peer installed: no engine would be missing.
pub fn peers_installed(root: &Path) -> bool {
    ["skfem", "dolfinx"]
        .iter()
        .all(|t| peer_python(root, t).is_ok())
}

fn single_thread(cmd: &mut Command) -> &mut Command {
    for var in [
        "OMP_NUM_THREADS",
        "OPENBLAS_NUM_THREADS",
        "MKL_NUM_THREADS",
        "VECLIB_MAXIMUM_THREADS",
        "NUMEXPR_NUM_THREADS",
    ] {
        cmd.env(var, "1");
    }
    cmd
}

/// Runs one peer engine (references/peer_bench.py) on `scene` (relative to `root`).
pub fn run_peer(
    root: &Path,
    python: &Path,
    engine: &str,
    scene: &str,
    n: Option<usize>,
    config: &Config,
) -> Result<Measurement> {
    let mut args = vec![
        engine.to_string(),
        root.join(scene).display().to_string(),
        "--penalty".into(),
        config.penalty.to_string(),
        "--repeats".into(),
        config.repeats.to_string(),
        "--budget".into(),
        config.budget_s.to_string(),
    ];
    if let Some(n) = n {
        args.extend(["--n".into(), n.to_string()]);
    }
    run_script(root, python, "peer_bench.py", &args)
        .map_err(|e| Error::Model(format!("{engine} {scene} (n = {n:?}): {e}")))
}

/// Runs `references/<script> <args>` with `python`, single-threaded, and reads the one
/// JSON object it prints; its last lines of stderr are the error if it fails.
pub fn run_script<T: serde::de::DeserializeOwned>(
    root: &Path,
    python: &Path,
    script: &str,
    args: &[String],
) -> Result<T> {
    let mut cmd = Command::new(python);
    cmd.current_dir(root.join("references"))
        .arg(script)
        .args(args);
    let out = single_thread(&mut cmd)
        .output()
        .map_err(|e| Error::io(python, e))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        let tail: Vec<&str> = stderr.lines().rev().take(3).collect();
        return Err(Error::Model(format!(
            "{script} failed: {}",
            tail.into_iter().rev().collect::<Vec<_>>().join(" / ")
        )));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(text.trim())
        .map_err(|e| Error::Model(format!("{script}: unreadable output ({e})")))
}

/// RSS figures of this process in MB from /proc/self/status ("VmHWM", "VmRSS").
fn status_mb(field: &str) -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(field))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// Resets this process's RSS high-water mark (Linux: "5" to /proc/self/clear_refs),
/// after handing the heap freed by earlier runs back to the system (glibc's
/// malloc_trim): otherwise a run reuses pages an earlier, larger run left resident, its
/// RSS does not grow, and its peak is the earlier run's.
fn reset_peak() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free heap pages to the kernel; no allocation is live
    // in a state it could disturb (it takes the allocator's own locks).
    unsafe {
        libc::malloc_trim(0);
    }
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// Runs pqcontact (PQP, or penalty at `config.penalty`) on `raw` in this process:
/// the set-up, then `config.repeats` whole runs from copies of the set-up simulation
/// (within the budget), the minimum mean step, the history of the first run.
pub fn run_pqcontact(
    raw: &SceneFile,
    file: &str,
    penalty: bool,
    config: &Config,
) -> Result<Measurement> {
    let mut raw = raw.clone();
    raw.contact_method
        .set_penalty(penalty.then_some(config.penalty));
    raw.output.plot = false;
    raw.output.vtk_every = None;
    reset_peak();
    let before = status_mb("VmRSS:");
    let start = Instant::now();
    let scene = Scene::from_raw(raw, file, "performance")?;
    let template = scene.simulation()?;
    let setup_s = start.elapsed().as_secs_f64();
    let steps = scene.steps();
    let begin = Instant::now();
    let (mut best, mut runs, mut history) = (f64::INFINITY, 0, History::default());
    while runs < config.repeats.max(1)
        && (runs == 0 || begin.elapsed().as_secs_f64() < config.budget_s)
    {
        let mut sim = template.clone();
        let mut total = 0.0;
        for _ in 0..steps {
            let start = Instant::now();
            let r = sim.step()?;
            total += start.elapsed().as_secs_f64();
            if runs == 0 {
                let t = Totals::of(&r);
                history.normal_force.push(t.normal);
                history.tangential_force.push(t.tangential);
                history.strain_energy.push(r.strain_energy);
            }
        }
        best = best.min(total / steps.max(1) as f64);
        runs += 1;
    }
    let (engine, variant) = if penalty {
        ("pqcontact-penalty", "penalty")
    } else {
        ("pqcontact-pqp", "pqp")
    };
    Ok(Measurement {
        engine: engine.into(),
        tool: "pqcontact".into(),
        variant: variant.into(),
        dofs: scene.model.n_free(),
        contact_dofs: template.condensation().contact_dofs(),
        steps,
        steps_timed: steps,
        runs,
        setup_s,
        step_s: best,
        peak_rss_mb: status_mb("VmHWM:"),
        rss_before_setup_mb: before,
        iterations_per_step: None,
        versions: BTreeMap::from([("pqcontact".into(), env!("CARGO_PKG_VERSION").into())]),
        history,
        ratio_to_pqp: 0.0,
        error_vs_pqp: 0.0,
        error_vs_penalty: 0.0,
        error_vs_finest: 0.0,
    })
}

/// Fills each measurement's ratio and errors from the case's pqcontact runs and the
/// scene's finest PQP run.
pub fn compare(cases: &mut [Case]) {
    let finest: BTreeMap<String, History> = cases
        .iter()
        .filter_map(|c| {
            Some((
                c.scene.clone(),
                c.n.unwrap_or(0),
                c.get("pqcontact-pqp")?.history.clone(),
            ))
        })
        .fold(
            BTreeMap::new(),
            |mut m: BTreeMap<String, (usize, History)>, (s, n, h)| {
                if m.get(&s).is_none_or(|(k, _)| n > *k) {
                    m.insert(s, (n, h));
                }
                m
            },
        )
        .into_iter()
        .map(|(s, (_, h))| (s, h))
        .collect();
    for case in cases.iter_mut() {
        let pqp = case.get("pqcontact-pqp").cloned();
        let pen = case.get("pqcontact-penalty").cloned();
        for m in &mut case.measurements {
            if let Some(p) = &pqp {
                m.ratio_to_pqp = m.step_s / p.step_s;
                m.error_vs_pqp = m.history.difference(&p.history);
            }
            if let Some(p) = &pen {
                m.error_vs_penalty = m.history.difference(&p.history);
            }
            if let Some(h) = finest.get(&case.scene) {
                m.error_vs_finest = m.history.difference(h);
            }
        }
    }
}

/// The machine: CPU model and logical cores from /proc/cpuinfo, the OS.
pub fn machine() -> Machine {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let cpu = info
        .lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split(':').nth(1))
        .map_or("unknown".into(), |s| s.trim().to_string());
    Machine {
        cpu,
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        os: format!("{} {}", std::env::consts::OS, std::env::consts::ARCH),
        load_average: vec![load_average()],
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map_or_else(|_| "unknown".into(), |s| s.trim().to_string())
}

/// Today's date (UTC) as YYYY-MM-DD.
pub fn today() -> String {
    let days = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() / 86_400) as i64;
    // civil from days (H. Hinnant's algorithm)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// Loads a scene under `root`.
fn load(root: &Path, relative: &str) -> Result<SceneFile> {
    let path = root.join(relative);
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    SceneFile::parse(&text, relative)
}

/// The whole measurement: every engine on the bars and on each punch at each mesh.
/// Peers whose venv is missing are listed in each case's `missing`.
pub fn measure(root: &Path, config: &Config, command: &str) -> Result<Benchmark> {
    let start = Instant::now();
    let mut machine = machine();
    let pythons: BTreeMap<&str, std::result::Result<PathBuf, String>> = ["skfem", "dolfinx"]
        .into_iter()
        .map(|t| (t, peer_python(root, t)))
        .collect();
    let mut jobs: Vec<(String, Option<usize>, SceneFile)> =
        vec![(BARS.into(), None, load(root, BARS)?)];
    for scene in PUNCHES {
        let raw = load(root, scene)?;
        for &n in &config.meshes {
            jobs.push((scene.into(), Some(n), refined(&raw, n)?));
        }
    }
    let mut cases = Vec::new();
    for (scene, n, raw) in jobs {
        let mut case = Case {
            scene: scene.clone(),
            n,
            measurements: Vec::new(),
            missing: Vec::new(),
        };
        for (engine, tool, _, _) in ENGINES {
            eprintln!("performance: {scene} n = {n:?}: {engine}");
            let result = match tool {
                "pqcontact" => run_pqcontact(&raw, &scene, engine.ends_with("penalty"), config),
                _ => match &pythons[tool] {
                    Ok(py) => run_peer(root, py, engine, &scene, n, config),
                    Err(why) => {
                        case.missing.push((engine.into(), why.clone()));
                        continue;
                    }
                },
            };
            match result {
                Ok(m) => case.measurements.push(m),
                Err(e) if tool != "pqcontact" => case.missing.push((engine.into(), e.to_string())),
                Err(e) => return Err(e),
            }
        }
        cases.push(case);
    }
    compare(&mut cases);
    machine.load_average.push(load_average());
    Ok(Benchmark {
        date: today(),
        machine,
        config: config.clone(),
        command: command.into(),
        total_s: start.elapsed().as_secs_f64(),
        notes: Vec::new(),
        cases,
    })
}

/// Reads reports/performance.json.
pub fn read(path: &Path) -> Result<Benchmark> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::Model(format!("{}: {e}", path.display())))
}

/// Writes reports/performance.json.
pub fn write(path: &Path, bench: &Benchmark) -> Result<()> {
    let text = serde_json::to_string_pretty(bench).expect("serialises");
    std::fs::write(path, text + "\n").map_err(|e| Error::io(path, e))
}
