//! Work-precision on equal terms (issue 15, item 4): every compared method's error
//! against one converged reference per example, at the paper's mesh with dt refined
//! and with h and dt refined together.
//!
//! A reference computed at the same h by one method measures the other methods'
//! distance from that method's semi-discrete model, not their accuracy: mass
//! redistribution changes the mass matrix (docs/method.md section 8), penalty changes
//! the contact law (section 4 is its eps -> infinity limit), so those distances
//! plateau however small dt gets. Here the reference is the exact solution for the
//! bars (section 6); for the H structure and the punch it is the finest of three
//! levels of one method with h and dt refined together by 2, whose own error is
//! estimated from those levels ([`Reference`]). Every method with a consistent
//! space discretisation and the exact contact law converges to it as h, dt -> 0.

use crate::exact::bar_impact::ExactSolution;
use crate::methods::{self, Method, Setting, BARS, H_STRUCTURE, PUNCH};
use crate::observe::{observe, Observation, Probe};
use crate::{bars, fit, h_structure, parallel, punch};
use pqcontact::error::{Error, Result};
use pqcontact::scene::{Scene, SceneFile};
use serde::Serialize;

/// Runs that would take more steps are not run (reported as such).
pub const MAX_STEPS: usize = 200_000;

/// A discretisation: elements (per bar, per beam, per side of the block) and dt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Resolution {
    pub elements: usize,
    pub dt: f64,
}

impl Resolution {
    /// This resolution and `n - 1` more, each with twice the elements and half the dt.
    pub fn halvings(self, n: usize) -> Vec<Resolution> {
        (0..n)
            .map(|k| Resolution {
                elements: self.elements << k,
                dt: self.dt / f64::powi(2.0, k as i32),
            })
            .collect()
    }
}

/// How the compared runs are refined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Refinement {
    /// The paper's mesh, dt refined: the errors floor at that mesh's space error.
    FixedH,
    /// h and dt refined together by 2 (the Courant number kept).
    Together,
}

impl Refinement {
    pub const ALL: [Refinement; 2] = [Refinement::FixedH, Refinement::Together];

    pub fn label(self) -> &'static str {
        match self {
            Refinement::FixedH => "the paper's mesh, dt refined",
            Refinement::Together => "h and dt refined together",
        }
    }
}

/// The paper examples of the comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Case {
    Bars,
    HStructure,
    Punch,
}

/// The levels of one example's study.
#[derive(Debug, Clone, Serialize)]
pub struct Grid {
    /// The shipped scene's discretisation, a level of both series.
    pub paper: Resolution,
    /// Fixed-h levels (the paper's mesh), coarsest dt first.
    pub fixed_h: Vec<Resolution>,
    /// Together levels, coarsest first.
    pub together: Vec<Resolution>,
    /// The computed reference's three levels (h and dt halved from one to the next);
    /// unused for the bars.
    pub reference: [Resolution; 3],
}

impl Case {
    pub const ALL: [Case; 3] = [Case::Bars, Case::HStructure, Case::Punch];

    pub fn setting(self) -> Setting {
        match self {
            Case::Bars => BARS,
            Case::HStructure => H_STRUCTURE,
            Case::Punch => PUNCH,
        }
    }

    /// The method whose finest solution is the reference; `None`: the exact solution.
    /// The H structure: contact-stabilised Newmark, the shipped scheme (eight
    /// switches, four impacts, at every dt; second order in dt and third in h,
    /// docs/verification.md section 2). The punch: mass redistribution, the shipped
    /// scheme (no chatter; second order in dt); the mass it moves lies in the surface
    /// row, O(h) of the block's, so its limit as h -> 0 is the continuum's.
    pub fn reference_method(self) -> Option<Method> {
        match self {
            Case::Bars => None,
            Case::HStructure => Some(Method::PqpContactStabilized),
            Case::Punch => Some(Method::PqpMassRedistribution),
        }
    }

    /// The report's levels: the paper's discretisation is in both series; the
    /// reference's finest level is two halvings below the finest charted one.
    pub fn report_grid(self) -> Grid {
        match self {
            Case::Bars => {
                let paper = Resolution {
                    elements: 40,
                    dt: 5e-3,
                };
                Grid {
                    paper,
                    fixed_h: fixed(paper, &[5e-3, 2.5e-3, 1.25e-3, 6.25e-4]),
                    together: paper.halvings(4),
                    reference: paper.halvings(3).try_into().expect("three levels"),
                }
            }
            Case::HStructure => {
                let paper = Resolution {
                    elements: 20,
                    dt: 2e-5,
                };
                Grid {
                    paper,
                    fixed_h: fixed(paper, &[1e-4, 5e-5, 2e-5]),
                    together: Resolution {
                        elements: 10,
                        dt: 4e-5,
                    }
                    .halvings(3),
                    reference: Resolution {
                        elements: 40,
                        dt: 1e-5,
                    }
                    .halvings(3)
                    .try_into()
                    .expect("three levels"),
                }
            }
            Case::Punch => {
                let paper = Resolution {
                    elements: 10,
                    dt: 5e-4,
                };
                Grid {
                    paper,
                    fixed_h: fixed(paper, &[1e-3, 5e-4, 2.5e-4]),
                    together: Resolution {
                        elements: 5,
                        dt: 1e-3,
                    }
                    .halvings(3),
                    reference: Resolution {
                        elements: 20,
                        dt: 2.5e-4,
                    }
                    .halvings(3)
                    .try_into()
                    .expect("three levels"),
                }
            }
        }
    }

    /// The quantity compared, the norm and the output times, for the page.
    pub fn quantity(self) -> &'static str {
        match self {
            Case::Bars => "the interface displacements u(bar1.end) and u(bar2.start)",
            Case::HStructure => "the mass's displacement u_x (t in [0, 0.5] s)",
            Case::Punch => "the total normal contact force of the half model (t in [0, 0.03])",
        }
    }

    /// Output times: every `sample` (a multiple of every studied dt).
    pub fn sample(self) -> f64 {
        match self {
            Case::Bars => 5e-3,
            Case::HStructure => h_structure::SAMPLE,
            Case::Punch => punch::SAMPLE,
        }
    }

    fn probe(self, scene: &Scene) -> Probe {
        match self {
            Case::Bars => bars::probe(scene),
            Case::HStructure => {
                let mut p = h_structure::probe(scene);
                Box::new(move |sim, r| vec![p(sim, r)[0]])
            }
            Case::Punch => {
                let mut p = punch::probe(scene);
                Box::new(move |sim, r| vec![p(sim, r)[0]])
            }
        }
    }

    /// `raw` at resolution `res`, writing no files.
    pub fn refine(self, raw: &SceneFile, res: Resolution) -> SceneFile {
        match self {
            Case::Bars => {
                let mut r = raw.clone();
                r.bars.iter_mut().for_each(|b| b.elements = res.elements);
                r.time.dt = res.dt;
                r.output.probes = vec!["bar1.end".into(), "bar2.start".into()];
                r.output.vtk_every = None;
                r
            }
            Case::HStructure => h_structure::with_dt(
                &h_structure::with_elements(raw, res.elements),
                h_structure::WINDOW,
                res.dt,
            ),
            Case::Punch => punch::with_dt(&punch::with_mesh(raw, res.elements), res.dt),
        }
    }

    /// Element length at `elements`.
    pub fn h(self, raw: &SceneFile, elements: usize) -> f64 {
        let length = match self {
            Case::Bars => raw.bars[0].length,
            Case::HStructure => raw.frames[0].end[1] - raw.frames[0].start[1],
            Case::Punch => raw.blocks[0].size.map_or(f64::NAN, |s| s[0]),
        };
        length / elements as f64
    }
}

/// Levels at `paper`'s mesh with time steps `dts`.
fn fixed(paper: Resolution, dts: &[f64]) -> Vec<Resolution> {
    dts.iter()
        .map(|&dt| Resolution {
            elements: paper.elements,
            dt,
        })
        .collect()
}

/// What the errors are measured against, with its own estimated error.
#[derive(Debug, Clone, Serialize)]
pub struct Reference {
    /// "the exact solution" or the method and finest resolution.
    pub is: String,
    /// The computed reference's levels, coarsest first (empty for the exact one).
    pub levels: Vec<Resolution>,
    /// Relative RMS difference of the two finest levels ([`relative_rms`] against the
    /// finest), and the order observed from the three levels
    /// ([`fit::three_level_order`]).
    pub last_difference: Option<f64>,
    pub observed_order: Option<f64>,
    /// Richardson's estimate of the finest level's error, d / (2^p - 1).
    pub richardson_estimate: Option<f64>,
    /// The estimate used: the larger of the last difference and Richardson's (the
    /// difference bounds the error of a monotone sequence of order >= 1; Richardson
    /// is larger when the order is below 1); 0 for the exact solution.
    pub estimated_error: f64,
    pub wall_time_s: f64,
    /// `histories[q][k]`: compared quantity q at output time k.
    #[serde(skip)]
    pub histories: Vec<Vec<f64>>,
}

/// RMS over every compared quantity and output time of `a - reference`, divided by
/// the largest |reference|.
pub fn relative_rms(a: &[Vec<f64>], reference: &[Vec<f64>]) -> f64 {
    let (mut sq, mut n, mut scale) = (0.0, 0usize, 0.0f64);
    for (x, r) in a.iter().zip(reference) {
        sq += fit::rms_difference(x, r).powi(2) * r.len() as f64;
        n += r.len();
        scale = scale.max(fit::max_abs(r));
    }
    (sq / n.max(1) as f64).sqrt() / scale
}

/// The exact interface displacements at the output times 0, sample, ..., t_end.
fn exact_reference(exact: &ExactSolution, t_end: f64, sample: f64) -> Reference {
    let n = (t_end / sample).round() as usize;
    let (mut ua, mut ub) = (Vec::new(), Vec::new());
    for k in 0..=n {
        let (a, b) = exact.interface_displacement(k as f64 * sample);
        ua.push(a);
        ub.push(b);
    }
    Reference {
        is: "the exact solution (method of characteristics, docs/method.md section 6)".into(),
        levels: Vec::new(),
        last_difference: None,
        observed_order: None,
        richardson_estimate: None,
        estimated_error: 0.0,
        wall_time_s: 0.0,
        histories: vec![ua, ub],
    }
}

/// One example set up for the study.
pub struct Example {
    pub case: Case,
    pub raw: SceneFile,
    pub file: String,
    pub grid: Grid,
    /// Penalty stiffness of the penalty methods.
    pub eps: f64,
    exact: Option<ExactSolution>,
}

impl Example {
    pub fn new(case: Case, raw: SceneFile, file: &str, grid: Grid, eps: f64) -> Result<Self> {
        let exact = match case {
            Case::Bars => Some(bars::exact_solution(&raw)?),
            _ => None,
        };
        Ok(Example {
            case,
            raw,
            file: file.into(),
            grid,
            eps,
            exact,
        })
    }

    /// Observes `r` (already refined) at the case's output times.
    fn observe(&self, r: &SceneFile) -> Result<Observation> {
        let case = self.case;
        observe(r, &self.file, case.sample(), &move |s: &Scene| {
            case.probe(s)
        })
    }

    /// The method of the computed reference; `None`: the exact solution.
    fn reference_method(&self) -> Option<Method> {
        match (&self.exact, self.case.reference_method()) {
            (Some(_), _) => None,
            (None, Some(method)) => Some(method),
            (None, None) => unreachable!("a case without an exact solution names its method"),
        }
    }

    fn exact_reference(&self) -> Reference {
        let exact = self.exact.as_ref().expect("an exact solution");
        exact_reference(exact, self.raw.time.t_end, self.case.sample())
    }

    /// The reference from `method`'s runs at the grid's three reference levels.
    fn reference_from(&self, method: Method, levels: &[&Observation]) -> Reference {
        let [coarse, medium, fine] = [0, 1, 2].map(|i| &levels[i].histories);
        let d = relative_rms(medium, fine);
        let concat = |h: &[Vec<f64>]| h.concat();
        let p = fit::three_level_order([&concat(coarse), &concat(medium), &concat(fine)], 2.0);
        let richardson = if p > 0.0 {
            d / (2f64.powf(p) - 1.0)
        } else {
            f64::INFINITY
        };
        let finest = self.grid.reference[2];
        Reference {
            is: format!(
                "{}, {} elements, dt {:.4e}",
                method.label(),
                finest.elements,
                finest.dt
            ),
            levels: self.grid.reference.to_vec(),
            last_difference: Some(d),
            observed_order: Some(p),
            richardson_estimate: Some(richardson),
            estimated_error: d.max(richardson),
            wall_time_s: levels.iter().map(|l| l.wall_time_s).sum(),
            histories: levels[2].histories.clone(),
        }
    }

    /// The levels one method runs under `refinement`, coarsest first: each level's
    /// resolution and (explicit method) estimated critical step, the list ending with
    /// why the next level is not run, if one is not. The explicit method runs at the
    /// largest level dt / 2^j below 0.9 times its critical step at that mesh (so it
    /// still divides the output interval), at fixed h the first level's, halved once
    /// per level; a level over [`MAX_STEPS`] steps, or whose critical step cannot be
    /// estimated, ends the series, with the reason.
    fn plan(&self, method: Method, refinement: Refinement) -> Vec<Planned> {
        let levels = match refinement {
            Refinement::FixedH => &self.grid.fixed_h,
            Refinement::Together => &self.grid.together,
        };
        let mut plan = Vec::new();
        for (k, &level) in levels.iter().enumerate() {
            // the explicit method at fixed h: its first level's dt below the critical
            // step, halved k more times (the levels' own dts may all lie above it)
            let (explicit_start, halvings) = match refinement {
                Refinement::FixedH => (levels[0], k),
                Refinement::Together => (level, 0),
            };
            let mut res = level;
            let mut critical = None;
            if method.is_explicit() {
                let c = match methods::critical_time_step(
                    &self.case.refine(&self.raw, res),
                    &self.file,
                    self.eps,
                ) {
                    Ok(c) => c,
                    Err(e) => {
                        plan.push(Planned::Stop(format!("cannot run: {e}")));
                        break;
                    }
                };
                res.dt = explicit_start.dt;
                while res.dt > 0.9 * c {
                    res.dt *= 0.5;
                }
                res.dt /= f64::powi(2.0, halvings as i32);
                critical = Some(c);
            }
            if self.t_end(res) / res.dt > MAX_STEPS as f64 {
                plan.push(Planned::Stop(format!(
                    "not run from {} elements, dt {:.3e}: over {MAX_STEPS} steps",
                    level.elements, level.dt
                )));
                break;
            }
            plan.push(Planned::Run(res, critical));
        }
        plan
    }

    /// A run's cost for scheduling only: nodes (about elements^dimension) x steps.
    fn cost(&self, res: Resolution) -> f64 {
        let nodes = match self.case {
            Case::Punch => (res.elements as f64).powi(2),
            Case::Bars | Case::HStructure => res.elements as f64,
        };
        nodes * self.t_end(res) / res.dt
    }

    /// The end time of the runs at `res` (the case's window).
    fn t_end(&self, res: Resolution) -> f64 {
        self.case.refine(&self.raw, res).time.t_end
    }

    /// One method's series from its `plan` and the runs' observations (`observed`),
    /// against `reference`: a run that failed, or whose output times are not the
    /// reference's, ends it with the reason.
    fn series_from<'a>(
        &self,
        method: Method,
        refinement: Refinement,
        plan: &[Planned],
        observed: impl Fn(Resolution) -> std::result::Result<&'a Observation, &'a Error>,
        reference: &Reference,
    ) -> Series {
        let mut runs = Vec::new();
        let mut not_run = None;
        for step in plan {
            let (res, critical) = match step {
                Planned::Run(res, critical) => (*res, *critical),
                Planned::Stop(why) => {
                    not_run = Some(why.clone());
                    break;
                }
            };
            let o = observed(res).map_err(Error::to_string).and_then(|o| {
                if o.histories.first().map(Vec::len) != reference.histories.first().map(Vec::len) {
                    let e = Error::Model(format!(
                        "{}: {} output times against the reference's {}",
                        self.file,
                        o.times.len(),
                        reference.histories[0].len()
                    ));
                    return Err(e.to_string());
                }
                Ok(o)
            });
            match o {
                Ok(o) => runs.push(Run {
                    resolution: res,
                    h: self.case.h(&self.raw, res.elements),
                    critical,
                    wall_time_s: o.wall_time_s,
                    error: relative_rms(&o.histories, &reference.histories),
                    switches: o.switches,
                    max_penetration: o.max_penetration,
                    histories: o.histories.clone(),
                }),
                Err(e) => {
                    not_run = Some(format!("cannot run: {e}"));
                    break;
                }
            }
        }
        Series {
            method,
            refinement,
            runs,
            not_run,
        }
    }
}

/// A level of a series' plan ([`Example::plan`]).
#[derive(Debug, Clone)]
enum Planned {
    /// Run at this resolution; the explicit method's estimated critical step there.
    Run(Resolution, Option<f64>),
    /// The series ends here, for this reason.
    Stop(String),
}

/// One run of a series.
#[derive(Debug, Clone, Serialize)]
pub struct Run {
    pub resolution: Resolution,
    pub h: f64,
    /// The explicit method's estimated critical step at this mesh.
    pub critical: Option<f64>,
    pub wall_time_s: f64,
    /// [`relative_rms`] against the reference.
    pub error: f64,
    pub switches: usize,
    pub max_penetration: f64,
    #[serde(skip)]
    pub histories: Vec<Vec<f64>>,
}

/// One method's runs under one refinement.
#[derive(Debug, Clone, Serialize)]
pub struct Series {
    pub method: Method,
    pub refinement: Refinement,
    pub runs: Vec<Run>,
    /// Why the series stops (or never starts).
    pub not_run: Option<String>,
}

impl Series {
    /// Least-squares order of the error in h (together) or dt (fixed h).
    pub fn fitted_order(&self) -> Option<f64> {
        (self.runs.len() >= 2).then(|| {
            let pts: Vec<(f64, f64)> = self
                .runs
                .iter()
                .map(|r| match self.refinement {
                    Refinement::FixedH => (r.resolution.dt, r.error),
                    Refinement::Together => (r.h, r.error),
                })
                .collect();
            fit::log_slope(&pts)
        })
    }
}

/// An example's whole study: the reference and every method under both refinements.
#[derive(Debug, Clone, Serialize)]
pub struct Study {
    pub case: Case,
    pub reference: Reference,
    pub series: Vec<Series>,
}

impl Study {
    /// The smallest error charted (every method, both refinements).
    pub fn smallest_error(&self) -> f64 {
        self.series
            .iter()
            .flat_map(|s| s.runs.iter().map(|r| r.error))
            .fold(f64::INFINITY, f64::min)
    }

    /// The old charts' measure: the relative RMS distance of `method`'s finest-dt run
    /// at the paper's mesh from the reference method's, a model difference plus
    /// both runs' dt errors; `None` without a reference method or a run.
    pub fn model_difference(&self, method: Method) -> Option<f64> {
        let finest = |m: Method| self.of(m, Refinement::FixedH)?.runs.last();
        let reference = finest(self.case.reference_method()?)?;
        Some(relative_rms(
            &finest(method)?.histories,
            &reference.histories,
        ))
    }

    pub fn of(&self, method: Method, refinement: Refinement) -> Option<&Series> {
        self.series
            .iter()
            .find(|s| s.method == method && s.refinement == refinement)
    }
}

/// The study of `ex` for `methods`. Every run of it (the reference's levels and each
/// method's levels under both refinements) is one task of one pool, the longest
/// first ([`parallel::map_longest_first`]); a run that two series (or a series and
/// the reference) share, the same method at the same resolution, is run once. The
/// errors are computed from the runs once all are done, so the outcome is the serial
/// loop's: the reference, then each series level by level, stopping at the first
/// level not run or failed.
pub fn study(ex: &Example, methods: &[Method]) -> Result<Study> {
    let jobs: Vec<(Method, Refinement)> = methods
        .iter()
        .flat_map(|&m| Refinement::ALL.map(|r| (m, r)))
        .collect();
    let plans = parallel::map(&jobs, |&(m, r)| ex.plan(m, r));
    let reference_method = ex.reference_method();
    // the distinct runs: the reference's levels first, then the series' in order
    let mut runs: Vec<(Method, Resolution)> = Vec::new();
    let mut add = |key: (Method, Resolution)| {
        if !runs.contains(&key) {
            runs.push(key);
        }
    };
    if let Some(m) = reference_method {
        ex.grid.reference.iter().for_each(|&res| add((m, res)));
    }
    for (&(m, _), plan) in jobs.iter().zip(&plans) {
        for step in plan {
            if let Planned::Run(res, _) = step {
                add((m, *res));
            }
        }
    }
    let observed = parallel::map_longest_first(
        &runs,
        |&(_, res)| ex.cost(res),
        |&(m, res)| {
            format!(
                "work-precision {:?}: {}, {} elements, dt {:.3e}",
                ex.case,
                m.label(),
                res.elements,
                res.dt
            )
        },
        |&(m, res)| ex.observe(&ex.case.refine(&m.apply(&ex.raw, ex.eps), res)),
    );
    let mut observed = observed;
    let index = |m: Method, res: Resolution| {
        runs.iter()
            .position(|&key| key == (m, res))
            .expect("every planned run is run")
    };
    let reference = match reference_method {
        None => ex.exact_reference(),
        Some(m) => {
            let ks: Vec<usize> = ex.grid.reference.iter().map(|&res| index(m, res)).collect();
            if let Some(&k) = ks.iter().find(|&&k| observed[k].is_err()) {
                return Err(observed.swap_remove(k).expect_err("a failed run"));
            }
            let levels: Vec<&Observation> = ks
                .iter()
                .map(|&k| observed[k].as_ref().expect("checked"))
                .collect();
            ex.reference_from(m, &levels)
        }
    };
    let of = |m: Method, res: Resolution| observed[index(m, res)].as_ref();
    let series = jobs
        .iter()
        .zip(&plans)
        .map(|(&(m, r), plan)| ex.series_from(m, r, plan, |res| of(m, res), &reference))
        .collect();
    Ok(Study {
        case: ex.case,
        reference,
        series,
    })
}
