//! LCP solver robustness (issue 6, item 4; docs/method.md section 4, docs/verification.md
//! section 6): every solver of src/lcp on the per-step LCPs exported from the shipped
//! scenes and on the Siconos test collections, counted per source as solved, failed
//! (by status, and for PGS by the structural reason) or not applicable.

use crate::parallel;
use faer::{Mat, MatRef};
use pqcontact::error::{Error, Result};
use pqcontact::lcp::fc2d::{self, Fc2d, Nsgs};
use pqcontact::lcp::{siconos, LcpMethod, LcpSolver, LcpStatus, LemkeHowson, QpSolver};
use pqcontact::scene::{Scene, SceneFile};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The shipped scenes, each with the simulated time it is capped to (`None`: its whole
/// run). The H structures are capped to their first 0.1 s (5000 steps at dt = 2e-5),
/// the quasi-static wedge to its first 0.5 s (50 of 300 steps).
pub const SCENES: [(&str, Option<f64>); 8] = [
    ("bar_impact", None),
    ("bar_impact_dissimilar", None),
    ("two_blocks", None),
    ("h_structure_3hz", Some(0.1)),
    ("h_structure_4hz", Some(0.1)),
    ("punch_frictionless", None),
    ("punch_friction", None),
    ("punch_quasistatic", Some(0.5)),
];

/// Largest number of contacts of the FC2D files studied (their LCP has 4 nc unknowns).
pub const FC2D_MAX_CONTACTS: usize = 250;

/// Largest n for [`pqcontact::lcp::Enumeration`] (its default; 2^16 bases).
pub const ENUMERATION_MAX_N: usize = 16;

/// Name of the per-contact Gauss-Seidel row of the FC2D source.
pub const NSGS: &str = "nsgs (fc2d)";

/// One LCP `w = M z + q` of a source, and for FC2D files the frictional problem it
/// was converted from.
pub struct Problem {
    pub name: String,
    pub m: Mat<f64>,
    pub q: Vec<f64>,
    pub fc2d: Option<Fc2d>,
}

/// A set of LCPs studied together.
pub struct Source {
    pub name: String,
    /// How the LCPs were obtained.
    pub note: String,
    pub problems: Vec<Problem>,
}

/// How one solver did on one LCP.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    /// Status `Solved`, with the relative complementarity residual (for [`NSGS`]:
    /// [`Fc2d::residual`]) and the iterations, pivots, sweeps or bases; for an LCP
    /// converted from an FC2D file also [`Fc2d::residual`] of the reactions of z.
    Solved {
        residual: f64,
        iterations: usize,
        coulomb_residual: Option<f64>,
    },
    /// Any other status, why, and the residual of the point returned.
    Failed { reason: String, residual: f64 },
    /// The solver does not apply to this M.
    NotApplicable { reason: String },
}

/// One solve.
#[derive(Debug, Clone, Serialize)]
pub struct Record {
    pub solver: String,
    pub problem: String,
    pub n: usize,
    /// Whether M is symmetric ([`is_symmetric`]).
    pub symmetric: bool,
    #[serde(flatten)]
    pub outcome: Outcome,
    pub seconds: f64,
}

/// One solver over one source.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Tally {
    pub solver: String,
    pub solved: usize,
    /// Failures by reason.
    pub failed: BTreeMap<String, usize>,
    /// Not applicable, by reason.
    pub not_applicable: BTreeMap<String, usize>,
    /// Largest residual among the solved.
    pub max_residual: f64,
    /// Largest [`Fc2d::residual`] among the solved LCPs converted from FC2D files.
    pub max_coulomb_residual: Option<f64>,
    /// Smallest and largest residual of the points returned by the failed solves.
    pub failed_residuals: Option<[f64; 2]>,
    /// Mean iterations (pivots, sweeps, bases) among the solved.
    pub mean_iterations: f64,
    /// Wall time of all its solves.
    pub seconds: f64,
}

impl Tally {
    pub fn failures(&self) -> usize {
        self.failed.values().sum()
    }

    pub fn inapplicable(&self) -> usize {
        self.not_applicable.values().sum()
    }
}

/// The study of one source: every solve, and the tallies per solver.
#[derive(Debug, Clone, Serialize)]
pub struct SourceResult {
    pub name: String,
    pub note: String,
    pub problems: usize,
    pub max_n: usize,
    pub tallies: Vec<Tally>,
    pub records: Vec<Record>,
}

/// Whether `|M_ij - M_ji| <= tol max |M|` for all i, j, with the tolerance of
/// [`QpSolver`]'s own test.
pub fn is_symmetric(m: MatRef<'_, f64>) -> bool {
    let n = m.nrows();
    let tol = QpSolver::default().symmetry_tol * m.norm_max();
    (0..n).all(|i| (0..i).all(|j| (m[(i, j)] - m[(j, i)]).abs() <= tol))
}

/// Why `solver` does not apply to (M, q), if it does not: the QP needs symmetric M,
/// enumeration n <= [`ENUMERATION_MAX_N`], Lemke-Howson the bimatrix-game structure.
fn not_applicable(solver: &str, m: MatRef<'_, f64>, q: &[f64]) -> Option<String> {
    match solver {
        "qp" if !is_symmetric(m) => Some("M not symmetric".into()),
        "enumeration" if q.len() > ENUMERATION_MAX_N => Some(format!("n > {ENUMERATION_MAX_N}")),
        "lemke-howson" if LemkeHowson::bimatrix_split(m, q).is_none() => {
            Some("not a bimatrix game".into())
        }
        _ => None,
    }
}

/// The status, and for PGS the structural reason it cannot be expected to converge:
/// a non-positive diagonal entry (PSOR divides by M_ii) or non-symmetric M (its
/// convergence theory needs M symmetric positive semidefinite).
fn failure_reason(solver: &str, status: LcpStatus, m: MatRef<'_, f64>) -> String {
    let status = format!("{status:?}");
    if solver != "pgs" {
        return status;
    }
    if (0..m.nrows()).any(|i| m[(i, i)] <= 0.0) {
        format!("{status}: M_ii <= 0")
    } else if !is_symmetric(m) {
        format!("{status}: M not symmetric")
    } else {
        status
    }
}

/// Every solver of [`LcpMethod::NAMES`] (with its default settings) on `p`, and the
/// per-contact Gauss-Seidel ([`Nsgs`]) if `p` comes from an FC2D file.
pub fn solve_all(p: &Problem) -> Vec<Record> {
    let (m, q) = (p.m.as_ref(), p.q.as_slice());
    let mut records = Vec::new();
    for name in LcpMethod::NAMES {
        let start = Instant::now();
        let outcome = match not_applicable(name, m, q) {
            Some(reason) => Outcome::NotApplicable { reason },
            None => {
                let method: LcpMethod = name.parse().expect("a known solver name");
                let sol = method.solve(m, q);
                match sol.status {
                    LcpStatus::Solved => Outcome::Solved {
                        residual: sol.residual,
                        iterations: sol.pivots,
                        coulomb_residual: p.fc2d.as_ref().map(|f| f.residual(&f.reaction(&sol.z))),
                    },
                    status => Outcome::Failed {
                        reason: failure_reason(name, status, m),
                        residual: sol.residual,
                    },
                }
            }
        };
        records.push(record(name, p, outcome, start));
    }
    if let Some(f) = &p.fc2d {
        let start = Instant::now();
        let sol = Nsgs::default().solve(f);
        let outcome = match sol.status {
            LcpStatus::Solved => Outcome::Solved {
                residual: sol.residual,
                iterations: sol.sweeps,
                coulomb_residual: None,
            },
            status => Outcome::Failed {
                reason: format!("{status:?}"),
                residual: sol.residual,
            },
        };
        records.push(record(NSGS, p, outcome, start));
    }
    records
}

fn record(solver: &str, p: &Problem, outcome: Outcome, start: Instant) -> Record {
    Record {
        solver: solver.into(),
        problem: p.name.clone(),
        n: p.q.len(),
        symmetric: is_symmetric(p.m.as_ref()),
        outcome,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// Solves every problem of `source` with every solver and tallies the outcomes.
pub fn study(source: &Source) -> SourceResult {
    let records: Vec<Record> = source.problems.iter().flat_map(solve_all).collect();
    let mut tallies: Vec<Tally> = Vec::new();
    for r in &records {
        let t = match tallies.iter_mut().find(|t| t.solver == r.solver) {
            Some(t) => t,
            None => {
                tallies.push(Tally {
                    solver: r.solver.clone(),
                    ..Tally::default()
                });
                tallies.last_mut().expect("just pushed")
            }
        };
        t.seconds += r.seconds;
        match &r.outcome {
            Outcome::Solved {
                residual,
                iterations,
                coulomb_residual,
            } => {
                t.solved += 1;
                t.max_residual = t.max_residual.max(*residual);
                t.mean_iterations += *iterations as f64;
                if let Some(c) = coulomb_residual {
                    t.max_coulomb_residual = Some(t.max_coulomb_residual.unwrap_or(0.0).max(*c));
                }
            }
            Outcome::Failed { reason, residual } => {
                *t.failed.entry(reason.clone()).or_default() += 1;
                let [lo, hi] = t.failed_residuals.unwrap_or([f64::INFINITY, 0.0]);
                t.failed_residuals = Some([lo.min(*residual), hi.max(*residual)]);
            }
            Outcome::NotApplicable { reason } => {
                *t.not_applicable.entry(reason.clone()).or_default() += 1
            }
        }
    }
    for t in &mut tallies {
        if t.solved > 0 {
            t.mean_iterations /= t.solved as f64;
        }
    }
    SourceResult {
        name: source.name.clone(),
        note: source.note.clone(),
        problems: source.problems.len(),
        max_n: source.problems.iter().map(|p| p.q.len()).max().unwrap_or(0),
        tallies,
        records,
    }
}

/// The scene `scenes/<name>.toml` under `root`, run to `min(t_end, cap)` with every
/// per-step LCP exported into `dir/<name>`, and the LCPs read back (step order).
pub fn scene_source(root: &Path, name: &str, cap: Option<f64>, dir: &Path) -> Result<Source> {
    let file = format!("scenes/{name}.toml");
    let path = root.join(&file);
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let mut raw = SceneFile::parse(&text, &file)?;
    let t_end = cap.map_or(raw.time.t_end, |c| raw.time.t_end.min(c));
    let capped = t_end < raw.time.t_end;
    raw.time.t_end = t_end;
    raw.output.probes.clear();
    raw.output.vtk_every = None;
    let mut scene = Scene::from_raw(raw, &file, name)?;
    let out = dir.join(name);
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    scene.settings.lcp.export = Some(out.clone());
    let steps = scene.steps();
    if let (_, Some(e)) = pqcontact::run::simulate(&scene, |_, _| Ok(())) {
        return Err(e);
    }
    let mut files: Vec<((usize, usize), PathBuf)> = std::fs::read_dir(&out)
        .map_err(|e| Error::io(&out, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter_map(|p| step_key(&p).map(|k| (k, p)))
        .collect();
    files.sort();
    let problems = files
        .into_iter()
        .map(|(_, p)| {
            let (m, q) = siconos::read_lcp(&p)?;
            let name = p.file_stem().map(|s| s.to_string_lossy().into_owned());
            Ok(Problem {
                name: name.unwrap_or_default(),
                m,
                q,
                fc2d: None,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let note = format!(
        "{file}, t_end = {t_end}{} ({steps} steps): every per-step LCP, exported and read back",
        if capped { " (capped)" } else { "" }
    );
    Ok(Source {
        name: name.into(),
        note,
        problems,
    })
}

/// `(n, k)` of an exported `step_<n>.dat` (k = 1) or `step_<n>_<k>.dat`.
fn step_key(p: &Path) -> Option<(usize, usize)> {
    if p.extension()? != "dat" {
        return None;
    }
    let stem = p.file_stem()?.to_str()?.strip_prefix("step_")?;
    let mut parts = stem.split('_').map(|s| s.parse::<usize>().ok());
    let n = parts.next()??;
    let k = parts.next().unwrap_or(Some(1))?;
    Some((n, k))
}

/// Every `.dat` file of a Siconos LCP folder (name order).
pub fn siconos_lcp_source(dir: &Path) -> Result<Source> {
    let problems = dat_files(dir)?
        .into_iter()
        .map(|p| {
            let (m, q) = siconos::read_lcp(&p)?;
            Ok(Problem {
                name: file_name(&p),
                m,
                q,
                fc2d: None,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Source {
        name: "siconos_lcp".into(),
        note: format!("every file of {}", shown(dir)),
        problems,
    })
}

/// The FC2D (local) and GFC2D (global) files of `dir` with 1 to [`FC2D_MAX_CONTACTS`]
/// contacts, each converted to its LCP by [`Fc2d::to_lcp`].
pub fn siconos_fc2d_source(dir: &Path) -> Result<Source> {
    let (mut problems, mut skipped) = (Vec::new(), Vec::new());
    for p in dat_files(dir)? {
        let name = file_name(&p);
        let nc = contacts_in_header(&p)?;
        if nc == 0 || nc > FC2D_MAX_CONTACTS {
            skipped.push(format!("{name} ({nc} contacts)"));
            continue;
        }
        let f = if name.starts_with("gfc2d") {
            fc2d::read_gfc2d(&p)?
        } else {
            fc2d::read_fc2d(&p)?
        };
        let (m, q) = f.to_lcp().expect("4 nc <= 1000 is within MAX_LCP_DIM");
        problems.push(Problem {
            name,
            m,
            q,
            fc2d: Some(f),
        });
    }
    Ok(Source {
        name: "siconos_fc2d".into(),
        note: format!(
            "the files of {} with 1 to {FC2D_MAX_CONTACTS} contacts, as LCPs (n = 4 nc); not studied: {}",
            shown(dir),
            skipped.join(", ")
        ),
        problems,
    })
}

/// The number of contacts: the second number of an FC2D/GFC2D file.
fn contacts_in_header(p: &Path) -> Result<usize> {
    let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?;
    text.split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| {
            Error::Model(format!(
                "{}: no number of contacts after the dimension",
                p.display()
            ))
        })
}

fn dat_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "dat"))
        .collect();
    files.sort();
    Ok(files)
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The Siconos data folder of the repository (references/siconos/README.md).
pub fn siconos_dir(root: &Path) -> PathBuf {
    root.join(SICONOS)
}

/// [`siconos_dir`] relative to the repository root.
const SICONOS: &str = "references/siconos";

/// A folder under [`siconos_dir`] as written from the repository root.
fn shown(dir: &Path) -> String {
    let name = dir.file_name().map(|s| s.to_string_lossy().into_owned());
    format!("{SICONOS}/{}", name.unwrap_or_default())
}

/// The whole study: every shipped scene (exported into a temporary folder, removed
/// afterwards), the Siconos LCPs and the small FC2D files. The scenes run
/// concurrently, so a solver's time (the sum of its solves) is measured beside
/// other work on the other cores.
pub fn run(root: &Path) -> Result<Vec<SourceResult>> {
    let dir = std::env::temp_dir().join(format!("pqcontact-lcp-study-{}", std::process::id()));
    // the scenes concurrently (each exports into its own folder), then in order
    let scenes = parallel::try_map(&SCENES, |&(name, cap)| {
        let source = scene_source(root, name, cap, &dir);
        let _ = std::fs::remove_dir_all(dir.join(name));
        Ok(study(&source?))
    });
    let _ = std::fs::remove_dir_all(&dir);
    let mut results = scenes?;
    let siconos = siconos_dir(root);
    results.push(study(&siconos_lcp_source(&siconos.join("lcp"))?));
    results.push(study(&siconos_fc2d_source(&siconos.join("fc2d"))?));
    Ok(results)
}
