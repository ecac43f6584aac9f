//! Run outputs: `history.csv` (one row per written step) and `summary.json`.
//! A run writes `history.csv.part` and renames it on success; a failed or
//! interrupted run leaves `history.incomplete.csv` (whole lines only: the run stops
//! between steps) and a summary with `"status": "failed"` or `"interrupted"`.

use crate::contact::ContactState;
use crate::error::{Error, Result};
use crate::time::invariants::Invariants;
use crate::time::{ChatterRemedy, StepReport, TimeMethod};
use serde::Serialize;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Per-contact event tracking for the summary.
#[derive(Debug, Clone, Serialize)]
pub struct ContactSummary {
    pub name: String,
    /// `[t_close, t_open]`: first step time closed, first step time open again
    /// (`null` if still closed at the end).
    pub closed_intervals: Vec<(f64, Option<f64>)>,
    /// Number of open/closed changes after t = 0.
    pub switches: usize,
    /// Largest penetration max(0, -gap) over all steps.
    pub max_penetration: f64,
    /// Largest compressive force -p_n over all steps.
    pub(crate) max_compression: f64,
    #[serde(skip)]
    closed: Option<bool>,
}

impl ContactSummary {
    pub fn new(name: &str) -> Self {
        Self {
            name: name.into(),
            closed_intervals: Vec::new(),
            switches: 0,
            max_penetration: 0.0,
            max_compression: 0.0,
            closed: None,
        }
    }

    /// Records the contact's state at time `t`.
    pub fn record(&mut self, t: f64, state: ContactState, gap: f64, normal_force: f64) {
        let closed = state.is_closed();
        match (self.closed, closed) {
            (Some(a), b) if a == b => {}
            (prev, true) => {
                self.closed_intervals.push((t, None));
                self.switches += usize::from(prev.is_some());
            }
            (prev, false) => {
                if let Some(last) = self.closed_intervals.last_mut() {
                    last.1 = Some(t);
                }
                self.switches += usize::from(prev.is_some());
            }
        }
        self.closed = Some(closed);
        self.max_penetration = self.max_penetration.max(-gap);
        self.max_compression = self.max_compression.max(-normal_force);
    }
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct LcpSummary {
    pub solves: usize,
    /// Contact operators (W and its factor) built: 1, plus one per step whose contact
    /// rows (pairing or frames) changed beyond round-off.
    pub operator_builds: usize,
    pub pivots_max: usize,
    pub max_complementarity_residual: f64,
}

/// Mean velocity (momentum / mass) of a body at the end of the run.
#[derive(Debug, Clone, Serialize)]
pub struct BodySummary {
    pub name: String,
    pub mass: f64,
    pub velocity: f64,
}

/// Central differences' estimated critical time steps (src/time/explicit.rs).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct CriticalSteps {
    /// With every penalty contact closed at the initial frames.
    pub all_closed: f64,
    /// The smallest over the run of the step with the contacts closed at the time.
    pub closed_during_run: f64,
}

/// Contents of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scene: String,
    /// "running", "complete" or "failed".
    pub status: String,
    pub error: Option<String>,
    pub dofs: usize,
    pub steps: usize,
    pub steps_completed: usize,
    pub dt: f64,
    pub t_end: f64,
    /// Newmark's beta and gamma (generalized-alpha's derived ones); absent for the
    /// other methods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    /// The time-stepping method ([`crate::time::Method::kind`]).
    pub method: TimeMethod,
    /// The chatter remedy (`none` for central differences).
    pub remedy: ChatterRemedy,
    /// Penalty stiffness of penalty contact (docs/penalty.md); absent for PQP.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub penalty: Option<f64>,
    /// A warning of the method (e.g. dt above an explicit method's critical step).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
    /// Central differences' estimated critical time steps; absent for the others.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_time_step: Option<CriticalSteps>,
    pub wall_time_s: f64,
    /// Where the steps' wall time went (Newmark schemes): the forward and back
    /// substitutions, the contact LCPs, the correction for the contact forces.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall_time_parts: Option<WallTimeParts>,
    pub contacts: Vec<ContactSummary>,
    pub energy: EnergySummaryJson,
    pub lcp: LcpSummary,
    pub bodies: Vec<BodySummary>,
    /// Complementarity and mesh validity checked after every step
    /// ([`crate::time::invariants`]).
    pub invariants: Invariants,
}

/// The parts of [`crate::time::StepTimes`] in seconds, summed over the run.
#[derive(Debug, Clone, Default, Serialize)]
pub struct WallTimeParts {
    pub free_increment_s: f64,
    pub lcp_s: f64,
    pub recovery_s: f64,
}

impl From<crate::time::StepTimes> for WallTimeParts {
    fn from(t: crate::time::StepTimes) -> Self {
        Self {
            free_increment_s: t.free_increment.as_secs_f64(),
            lcp_s: t.lcp.as_secs_f64(),
            recovery_s: t.recovery.as_secs_f64(),
        }
    }
}

/// Energy as written (`final` is a Rust keyword): kinetic + strain energy, and the
/// work terms of [`crate::time::Work`] at the end.
#[derive(Debug, Clone, Default, Serialize)]
pub struct EnergySummaryJson {
    pub initial: f64,
    #[serde(rename = "final")]
    pub final_value: f64,
    pub max: f64,
    pub external_work: f64,
    pub dissipated: f64,
    pub contact_work: f64,
    /// Generalized-alpha's algorithmic dissipation ([`crate::time::Work::algorithmic`]);
    /// absent for the other methods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub algorithmic_dissipation: Option<f64>,
    /// The nonsmooth generalized-alpha scheme's impact dissipation
    /// ([`crate::time::Work::impact`]); absent for the other methods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impact_dissipation: Option<f64>,
    /// (final - initial) - (external - dissipated + contact - algorithmic - impact),
    /// divided by max(initial, max, |external|, dissipated).
    pub balance_error: f64,
}

impl Summary {
    /// Folds one step into the contact, energy and LCP summaries.
    pub fn record(&mut self, r: &StepReport) {
        for (s, c) in self.contacts.iter_mut().zip(&r.contacts) {
            s.record(r.t, c.state, c.gap, c.normal_force);
        }
        let e = r.kinetic_energy + r.strain_energy;
        if r.step == 0 {
            self.energy.initial = e;
            self.energy.max = e;
        }
        self.energy.final_value = e;
        self.energy.max = self.energy.max.max(e);
        let w = r.work;
        self.energy.external_work = w.external;
        self.energy.dissipated = w.dissipated;
        self.energy.contact_work = w.contact;
        if let Some(d) = &mut self.energy.algorithmic_dissipation {
            *d = w.algorithmic;
        }
        if let Some(d) = &mut self.energy.impact_dissipation {
            *d = w.impact;
        }
        let scale = self
            .energy
            .initial
            .max(self.energy.max)
            .max(w.external.abs())
            .max(w.dissipated)
            .max(f64::MIN_POSITIVE);
        self.energy.balance_error = ((e - self.energy.initial) - w.balance()) / scale;
        if let Some(l) = r.lcp {
            self.lcp.solves += 1;
            self.lcp.pivots_max = self.lcp.pivots_max.max(l.pivots);
            self.lcp.max_complementarity_residual =
                self.lcp.max_complementarity_residual.max(l.residual);
        }
        self.steps_completed = r.step;
    }

    /// Writes the summary as pretty JSON.
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).expect("summary serialises");
        std::fs::write(path, text + "\n").map_err(|e| Error::io(path, e))
    }
}

/// Streams `history.csv` rows; see the module doc for the file life cycle.
pub(crate) struct HistoryWriter {
    part: PathBuf,
    dir: PathBuf,
    out: csv::Writer<BufWriter<File>>,
}

impl HistoryWriter {
    /// Opens `dir/history.csv.part` (`dir` is a run's fresh folder,
    /// [`crate::io::run_folder`]) and writes the header.
    pub fn create(dir: &Path, header: &[String]) -> Result<Self> {
        let part = dir.join("history.csv.part");
        let file = File::create(&part).map_err(|e| Error::io(&part, e))?;
        let mut out = csv::Writer::from_writer(BufWriter::new(file));
        out.write_record(header).map_err(|e| csv_err(&part, e))?;
        Ok(Self {
            part,
            dir: dir.into(),
            out,
        })
    }

    pub fn row(&mut self, fields: &[crate::io::history::Value]) -> Result<()> {
        self.out
            .write_record(fields.iter().map(|v| v.to_csv()))
            .map_err(|e| csv_err(&self.part, e))
    }

    /// Flushes and renames to `history.csv` (complete) or `history.incomplete.csv`.
    pub fn finish(mut self, complete: bool) -> Result<PathBuf> {
        self.out.flush().map_err(|e| Error::io(&self.part, e))?;
        let name = if complete {
            "history.csv"
        } else {
            "history.incomplete.csv"
        };
        let target = self.dir.join(name);
        std::fs::rename(&self.part, &target).map_err(|e| Error::io(&target, e))?;
        Ok(target)
    }
}

fn csv_err(path: &Path, e: csv::Error) -> Error {
    Error::io(path, std::io::Error::other(e.to_string()))
}

/// Writes a float so that it round-trips (shortest representation).
pub(crate) fn fmt_f64(x: f64) -> String {
    format!("{x:e}")
}
