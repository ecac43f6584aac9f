//! `pqcontact lcp solve FILE`: reads an LCP (Siconos text or JSON) or a 2-D frictional
//! contact problem (FC2D, GFC2D), solves it and reports (docs/lcp-format.md).

use super::fc2d::{read_fc2d, read_gfc2d, Fc2d, Fc2dSolution, Nsgs, MAX_LCP_DIM};
use super::fc2d_active_set::ActiveSet;
use super::siconos::SiconosError;
use super::{json, siconos, LcpMethod, LcpSolver, LcpStatus, Robust};
use crate::error::{Error, Result};
use serde_json::json;
use std::path::Path;

/// The kind of problem file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum ProblemFormat {
    /// From the name: `.json` is JSON; a name containing `gfc2d` is GFC2D; one containing
    /// `fc2d` or `frictioncontact` (any case) is FC2D; anything else a Siconos LCP.
    Auto,
    /// Siconos LCP text.
    Lcp,
    /// Our JSON LCP.
    Json,
    /// Siconos FC2D (local 2-D friction).
    Fc2d,
    /// Siconos GFC2D (global 2-D friction).
    Gfc2d,
}

impl ProblemFormat {
    /// `Auto` resolved from the file name.
    fn resolve(self, path: &Path) -> Self {
        if self != ProblemFormat::Auto {
            return self;
        }
        let name = path
            .file_name()
            .map(|s| s.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        if name.ends_with(".json") {
            ProblemFormat::Json
        } else if name.contains("gfc2d") {
            ProblemFormat::Gfc2d
        } else if name.contains("fc2d") || name.contains("frictioncontact") {
            ProblemFormat::Fc2d
        } else {
            ProblemFormat::Lcp
        }
    }
}

/// What `lcp solve` found: the report to print and the status it ended with.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Text or JSON.
    pub report: String,
    pub status: LcpStatus,
}

impl Outcome {
    fn new(report: &serde_json::Value, status: LcpStatus, as_json: bool) -> Self {
        Self {
            report: render(report, as_json),
            status,
        }
    }
}

/// The exit code of `pqcontact lcp solve` for a problem that was read and solved to
/// `status` (docs/lcp-format.md): 0 solved, 3 ray termination, 4 the pivot, sweep or
/// iteration limit, 5 numerical failure. (1 is bad input or an I/O error, 2 a
/// command-line usage error.)
pub fn exit_code(status: LcpStatus) -> u8 {
    match status {
        LcpStatus::Solved => 0,
        LcpStatus::RayTermination => 3,
        LcpStatus::MaxPivots => 4,
        LcpStatus::NumericalFailure => 5,
    }
}

/// Solves the problem in `path` with `solver` (default: [`Robust`]) and returns the report:
/// text, or JSON with `status`, `solver`, `z`, `w`, `iterations`, `residual` (and for friction
/// problems `r`, `u`, `fc2d_residual`). For FC2D/GFC2D, `pgs` runs the block Gauss-Seidel
/// [`Nsgs`] on the friction problem itself (the LCP has zero diagonal entries, so plain PGS
/// does not apply); its `z` and `w` are r and u, and `residual` is the FC2D residual. The
/// default on a friction problem whose LCP exceeds [`MAX_LCP_DIM`], or whose Lemke solution
/// misses the friction tolerance, is the active-set solver [`ActiveSet`] (reported the same
/// way, `solver` `active-set`, `iterations` = sweeps + Newton iterations).
pub fn solve_file(
    path: &Path,
    format: ProblemFormat,
    solver: Option<LcpMethod>,
    as_json: bool,
) -> Result<Outcome> {
    let format = format.resolve(path);
    let fc2d = match format {
        ProblemFormat::Fc2d => Some(read_fc2d(path)?),
        ProblemFormat::Gfc2d => Some(read_gfc2d(path)?),
        _ => None,
    };
    let method = solver.unwrap_or_else(|| LcpMethod::Robust(Robust::default()));
    if let (Some(p), LcpMethod::Pgs(_)) = (&fc2d, &method) {
        let sol = Nsgs::default().solve(p);
        return Ok(Outcome::new(
            &friction_report(p, "nsgs", &sol),
            sol.status,
            as_json,
        ));
    }
    let robust = matches!(method, LcpMethod::Robust(_));
    let (m, q) = match (&fc2d, format) {
        (Some(p), _) => match p.to_lcp() {
            Some(lcp) => lcp,
            None if robust => {
                let sol = ActiveSet::default().solve(p);
                let report = friction_report(p, "active-set", &sol);
                return Ok(Outcome::new(&report, sol.status, as_json));
            }
            None => return Err(too_large(path, p)),
        },
        (None, ProblemFormat::Json) => json::read_lcp(path)?,
        (None, _) => siconos::read_lcp(path)?,
    };
    let (sol, stages) = match &method {
        LcpMethod::Robust(r) => {
            let (sol, attempts) = r.solve_traced(m.as_ref(), &q);
            let stages: Vec<_> = attempts
                .iter()
                .map(|a| json!({"method": a.method, "status": a.status, "pivots": a.pivots, "residual": a.residual}))
                .collect();
            (sol, stages)
        }
        other => (other.solve(m.as_ref(), &q), Vec::new()),
    };
    let mut report = json!({
        "problem": if fc2d.is_some() { "fc2d" } else { "lcp" },
        "n": q.len(),
        "solver": method.name(),
        "status": sol.status,
        "iterations": sol.pivots,
        "residual": sol.residual,
        "z": sol.z,
        "w": sol.w,
    });
    if !stages.is_empty() {
        report["stages"] = stages.into();
    }
    if let Some(p) = &fc2d {
        let r = p.reaction(&sol.z);
        if robust && p.residual(&r) > ActiveSet::default().tolerance {
            let active = ActiveSet::default().solve(p);
            let mut fallback = friction_report(p, "active-set", &active);
            fallback["stages"] = report["stages"].take();
            return Ok(Outcome::new(&fallback, active.status, as_json));
        }
        report["contacts"] = p.n_contacts().into();
        report["fc2d_residual"] = p.residual(&r).into();
        report["u"] = p.velocity(&r).into();
        report["r"] = r.into();
    }
    Ok(Outcome::new(&report, sol.status, as_json))
}

/// The report of a friction-problem solver that works on r directly: `z` = r, `w` = u.
fn friction_report(p: &Fc2d, solver: &str, sol: &Fc2dSolution) -> serde_json::Value {
    json!({
        "problem": "fc2d",
        "contacts": p.n_contacts(),
        "solver": solver,
        "status": sol.status,
        "iterations": sol.sweeps + sol.newton_iterations,
        "residual": sol.residual,
        "fc2d_residual": sol.residual,
        "z": sol.r, "w": sol.u, "r": sol.r, "u": sol.u,
    })
}

/// The error for a friction problem whose LCP would exceed [`MAX_LCP_DIM`].
fn too_large(path: &Path, p: &Fc2d) -> Error {
    Error::Problem(SiconosError::Unsupported {
        path: path.to_path_buf(),
        message: format!(
            "{} contacts give an LCP of size {} > {MAX_LCP_DIM}; use --solver robust (active set on the friction problem) or pgs (block Gauss-Seidel)",
            p.n_contacts(),
            4 * p.n_contacts()
        ),
    })
}

/// JSON (pretty) or `key: value` lines, vectors last.
fn render(report: &serde_json::Value, as_json: bool) -> String {
    if as_json {
        return serde_json::to_string_pretty(report).expect("serialises");
    }
    let obj = report.as_object().expect("report is an object");
    let mut out = String::new();
    let scalar_keys = [
        "problem",
        "contacts",
        "n",
        "solver",
        "status",
        "iterations",
        "residual",
        "fc2d_residual",
    ];
    for key in scalar_keys {
        if let Some(v) = obj.get(key) {
            out.push_str(&format!("{key}: {}\n", v.to_string().trim_matches('"')));
        }
    }
    if let Some(stages) = obj.get("stages").and_then(|s| s.as_array()) {
        for s in stages {
            out.push_str(&format!(
                "stage {}: {} after {} pivots, residual {}\n",
                s["method"].as_str().unwrap_or(""),
                s["status"].as_str().unwrap_or(""),
                s["pivots"],
                s["residual"]
            ));
        }
    }
    for key in ["z", "w", "r", "u"] {
        if let Some(v) = obj.get(key).and_then(|v| v.as_array()) {
            let vals: Vec<String> = v.iter().map(|x| x.to_string()).collect();
            out.push_str(&format!("{key}: {}\n", vals.join(" ")));
        }
    }
    out
}
