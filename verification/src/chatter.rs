//! The chatter map (issue 15, item 3): every compared method ([`Method::ALL`]) on the
//! two-bar family [`BarImpact::paper_family`] (impedance ratio x length ratio), at several
//! Courant numbers and meshes, against the exact solution by characteristics
//! (docs/method.md section 6): the number of closed intervals against the exact number,
//! the release-time error in steps, the energy error and the post-impact velocity errors.
//!
//! The map's entries are [`Scheme::all`]: every method of [`Method::ALL`] (methods.rs), so a
//! new time integrator (generalized-alpha) enters as one more variant there with its
//! [`Method::apply`], plus mass redistribution combined with Newmark's dissipation and
//! generalized-alpha without a remedy.
//! [`paper_reading`] runs the paper's two bar cases at its own discretisation over the
//! methods, the lumped and consistent mass and a sweep of Newmark's gamma.

use crate::exact::bar_impact::{BarImpact, ExactSolution, PAPER_BAR};
use crate::methods::Method;
use pqcontact::error::{Error, Result};
use pqcontact::fem::element::MassKind;
use pqcontact::run::simulate;
use pqcontact::scene::{ChatterRemedy, MaterialSection, Scene, SceneFile, TimeMethod};
use serde::Serialize;

/// The paper's element size (40 elements on L = 10).
pub const PAPER_H: f64 = 0.25;
/// The paper's time step (Courant number 2 on its mesh).
pub const PAPER_DT: f64 = 0.005;
/// Penalty stiffness of the penalty methods: this factor times E_max A / h of the run's mesh
/// (the methods page's table factor, on the run's own contact stiffness scale).
pub const PENALTY_FACTOR: f64 = 100.0;
/// Each run covers `[0, RUN_SPAN x exact release]`: the impact, the release and the
/// separation that follows (the rigid-body velocities are final after release).
pub const RUN_SPAN: f64 = 1.25;

/// The acceptance for one run: the exact number of closed intervals, the release
/// within [`RELEASE_STEPS`] steps of the exact one, the energy error below
/// [`ENERGY_TOLERANCE`], at Courant numbers up to [`ACCEPTANCE_COURANT`].
pub const RELEASE_STEPS: f64 = 3.0;
pub const ENERGY_TOLERANCE: f64 = 0.01;
pub const ACCEPTANCE_COURANT: f64 = 2.0;

/// One entry of the map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// A method of the comparison, as [`Method::apply`] sets it.
    Method(Method),
    /// PQP with mass redistribution and Newmark gamma = [`crate::methods::DISSIPATIVE_GAMMA`],
    /// beta = (gamma + 1/2)^2 / 4: the remedy and the numerical dissipation together.
    DissipativeMassRedistribution,
    /// PQP with generalized-alpha at rho_inf = 0.5 and no remedy: what its
    /// high-frequency dissipation does alone.
    PlainGeneralizedAlpha,
}

impl Scheme {
    /// [`Method::ALL`], then the combination.
    pub fn all() -> Vec<Scheme> {
        let mut all: Vec<Scheme> = Method::ALL.into_iter().map(Scheme::Method).collect();
        all.push(Scheme::DissipativeMassRedistribution);
        all.push(Scheme::PlainGeneralizedAlpha);
        all
    }

    pub fn label(self) -> &'static str {
        match self {
            Scheme::Method(m) => m.label(),
            Scheme::DissipativeMassRedistribution => "PQP, mass redistribution, gamma = 0.6",
            Scheme::PlainGeneralizedAlpha => "PQP, generalized-alpha rho = 0.5, plain",
        }
    }

    /// A short name for files.
    pub fn slug(self) -> String {
        match self {
            Scheme::Method(m) => {
                let v = serde_json::to_value(m).expect("serialises");
                v.as_str().unwrap_or("method").to_string()
            }
            Scheme::DissipativeMassRedistribution => "pqp_dissipative_mass_redistribution".into(),
            Scheme::PlainGeneralizedAlpha => "pqp_generalized_alpha_0_5_plain".into(),
        }
    }

    /// `raw` set to this scheme (penalty stiffness `eps` where the method takes one).
    pub fn apply(self, raw: &SceneFile, eps: f64) -> SceneFile {
        match self {
            Scheme::Method(m) => m.apply(raw, eps),
            Scheme::DissipativeMassRedistribution => {
                let mut r = Method::PqpDissipative.apply(raw, eps);
                r.contact_method.remedy = ChatterRemedy::MassRedistribution;
                r
            }
            Scheme::PlainGeneralizedAlpha => {
                let mut r = Method::PqpGeneralizedAlpha05.apply(raw, eps);
                r.contact_method.remedy = ChatterRemedy::None;
                r
            }
        }
    }
}

/// The parameters swept by the map.
#[derive(Debug, Clone, Serialize)]
pub struct Grid {
    /// Z1/Z2 (= c1/c2 in the family).
    pub impedance_ratios: Vec<f64>,
    /// L1/L2.
    pub length_ratios: Vec<f64>,
    /// c_max dt / h.
    pub courants: Vec<f64>,
    /// h = [`PAPER_H`] / refinement, the same in both bars.
    pub refinements: Vec<usize>,
    pub methods: Vec<Scheme>,
}

impl Grid {
    /// The study's grid: ratios 1/4, 1/2, 1, 2, 4; Courant 0.5, 1, 2, 4; h = h0, h0/4 and
    /// h0/16 (h0/16 at Courant 2 only: [`Grid::runs`]).
    pub fn full() -> Self {
        let ratios = vec![0.25, 0.5, 1.0, 2.0, 4.0];
        Grid {
            impedance_ratios: ratios.clone(),
            length_ratios: ratios,
            courants: vec![0.5, 1.0, 2.0, 4.0],
            refinements: vec![1, 4, 16],
            methods: Scheme::all(),
        }
    }

    /// Whether the cell is run: the finest mesh only at Courant 2, the paper's and the
    /// acceptance's largest (each finer Courant number there costs as much as the whole
    /// h0/4 level).
    pub fn runs(&self, courant: f64, refinement: usize) -> bool {
        refinement < 16 || courant == 2.0
    }
}

/// The exact figures of one pair of the family.
#[derive(Debug, Clone, Serialize)]
pub struct Exact {
    pub closed_intervals: usize,
    /// The end of the last contact: the gap opens.
    pub release: f64,
    /// The end of the last nonzero contact force: `release` except where the bars touch
    /// with zero force before the gap opens (Z1 = Z2, L1 != L2: from the short bar's
    /// round trip to the long bar's), where a numerical opening anywhere in
    /// `[force_end, release]` is as right as the exact one.
    pub force_end: f64,
    /// Post-impact (rigid-body) velocities of bar 1 and bar 2.
    pub velocities: [f64; 2],
    /// Initial kinetic energy (conserved).
    pub energy: f64,
}

/// What one run measured.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    Ran {
        closed_intervals: usize,
        /// Distance of the last t_open from the exact `[force_end, release]`, over dt
        /// (negative: early); `None`: still closed at the end.
        release_error_steps: Option<f64>,
        /// (E_end - E_0) / E_0, kinetic + strain energy.
        energy_error: f64,
        /// (v_i - v_i exact) / v0 of the bars' mean velocities at the end.
        velocity_errors: [f64; 2],
        max_penetration: f64,
        steps: usize,
    },
    /// The scene was refused or the run failed (e.g. diverged): the reason.
    Failed { reason: String },
}

/// One cell of the map.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    pub method: Scheme,
    pub impedance_ratio: f64,
    pub length_ratio: f64,
    pub courant: f64,
    pub refinement: usize,
    pub dt: f64,
    pub exact_intervals: usize,
    pub outcome: Outcome,
}

/// How a cell compares with the acceptance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Exact number of intervals, release within 3 steps, energy within 1%.
    Accepted,
    /// Exact number of intervals, release or energy outside.
    Inaccurate,
    /// One spurious opening (one interval too many).
    Chatter,
    /// Two or more spurious openings, or none released.
    HeavyChatter,
    /// Refused or failed.
    Failed,
}

impl Cell {
    pub fn verdict(&self) -> Verdict {
        match &self.outcome {
            Outcome::Failed { .. } => Verdict::Failed,
            Outcome::Ran {
                closed_intervals,
                release_error_steps,
                energy_error,
                ..
            } => {
                if *closed_intervals == self.exact_intervals {
                    let released = release_error_steps.is_some_and(|e| e.abs() <= RELEASE_STEPS);
                    if released && energy_error.abs() < ENERGY_TOLERANCE {
                        Verdict::Accepted
                    } else {
                        Verdict::Inaccurate
                    }
                } else if *closed_intervals == self.exact_intervals + 1
                    && release_error_steps.is_some()
                {
                    Verdict::Chatter
                } else {
                    Verdict::HeavyChatter
                }
            }
        }
    }
}

/// The whole map and its cost.
#[derive(Debug, Clone, Serialize)]
pub struct Map {
    pub grid: Grid,
    pub exact: Vec<PairExact>,
    pub cells: Vec<Cell>,
    pub wall_time_s: f64,
}

impl Map {
    pub fn cell(
        &self,
        m: Scheme,
        z: f64,
        l: f64,
        courant: f64,
        refinement: usize,
    ) -> Option<&Cell> {
        self.cells.iter().find(|c| {
            c.method == m
                && c.impedance_ratio == z
                && c.length_ratio == l
                && c.courant == courant
                && c.refinement == refinement
        })
    }
}

/// The family's pair `(z, l)` on a scene: `base` (a two-bar scene, e.g.
/// scenes/bar_impact.toml, whose other settings are kept) with the materials and lengths
/// of [`BarImpact::paper_family`], `h` = [`PAPER_H`] / `refinement` in both bars, `dt` =
/// `courant` h / c_max and `t_end` = [`RUN_SPAN`] x `release`.
pub fn pair_scene(
    base: &SceneFile,
    problem: &BarImpact,
    refinement: usize,
    courant: f64,
    release: f64,
) -> Result<SceneFile> {
    let [b1, b2] = base.bars.as_slice() else {
        return Err(Error::Model(
            "the chatter map needs a scene with two bars".into(),
        ));
    };
    let h = PAPER_H / refinement as f64;
    let mut raw = base.clone();
    let material = |name: &str, bar: &crate::exact::bar_impact::Bar| MaterialSection {
        name: name.into(),
        youngs_modulus: bar.youngs_modulus,
        density: bar.density,
        poisson: None,
    };
    raw.materials = vec![
        material("striker", &problem.left),
        material("target", &problem.right),
    ];
    let elements = |length: f64| (length / h).round().max(1.0) as usize;
    raw.bars = vec![b1.clone(), b2.clone()];
    for (bar, (spec, name)) in raw
        .bars
        .iter_mut()
        .zip([(&problem.left, "striker"), (&problem.right, "target")])
    {
        bar.material = name.into();
        bar.length = spec.length;
        bar.elements = elements(spec.length);
        bar.velocity = spec.velocity;
        bar.area = problem.area;
    }
    raw.bars[0].start = -problem.left.length;
    raw.bars[1].start = 0.0;
    let c_max = [problem.left, problem.right]
        .iter()
        .map(|b| (b.youngs_modulus / b.density).sqrt())
        .fold(0.0, f64::max);
    raw.time.dt = courant * h / c_max;
    raw.time.t_end = RUN_SPAN * release;
    raw.output.probes.clear();
    Ok(raw)
}

/// The exact figures of `problem` over `[0, t_end]`.
pub fn exact_figures(problem: &BarImpact, t_end: f64) -> Result<(ExactSolution, Exact)> {
    let s = problem.solve(t_end).map_err(Error::Model)?;
    let release = s
        .contact_intervals()
        .last()
        .and_then(|i| i.1)
        .unwrap_or(f64::NAN);
    let (v1, v2) = s.rigid_velocities();
    let exact = Exact {
        closed_intervals: s.contact_intervals().len(),
        release,
        force_end: force_end(&s, release),
        velocities: [v1, v2],
        energy: problem.initial_energy(),
    };
    Ok((s, exact))
}

/// The end of the last phase before `release` with a nonzero contact force (a force below
/// 1e-12 of the largest is zero: the recursion's rounding).
fn force_end(s: &ExactSolution, release: f64) -> f64 {
    let mut bp = s.interface_breakpoints();
    bp.push(release);
    let force = |w: &[f64]| s.contact_force(0.5 * (w[0] + w[1])).abs();
    let peak = bp.windows(2).map(force).fold(0.0, f64::max);
    bp.windows(2)
        .filter(|w| w[0] < release && force(w) > 1e-12 * peak)
        .map(|w| w[1].min(release))
        .fold(0.0, f64::max)
}

/// The release of `problem`: the end of its last contact (the exact solution is run to
/// three round trips of the longer bar, beyond any release of the family).
fn release_of(problem: &BarImpact) -> Result<f64> {
    let [t1, t2] = problem.round_trips();
    let (_, e) = exact_figures(problem, 3.0 * t1.max(t2))?;
    if e.release.is_finite() {
        Ok(e.release)
    } else {
        Err(Error::Model(format!(
            "chatter: the exact contact of {problem:?} does not end within three round trips"
        )))
    }
}

/// Runs `raw` (one method applied) and compares with `exact`.
pub fn measure(raw: &SceneFile, exact: &Exact) -> Outcome {
    let scene = match Scene::from_raw(raw.clone(), "chatter", "chatter") {
        Ok(s) => s,
        Err(e) => {
            return Outcome::Failed {
                reason: e.to_string(),
            }
        }
    };
    let (summary, error) = simulate(&scene, |_, _| Ok(()));
    if let Some(e) = error {
        return Outcome::Failed {
            reason: e.to_string(),
        };
    }
    let c = &summary.contacts[0];
    let v0 = raw.bars[0].velocity - raw.bars[1].velocity;
    let release_error_steps = c.closed_intervals.last().and_then(|i| i.1).map(|t| {
        let early = (t - exact.force_end).min(0.0);
        let late = (t - exact.release).max(0.0);
        (early + late) / raw.time.dt
    });
    Outcome::Ran {
        closed_intervals: c.closed_intervals.len(),
        release_error_steps,
        energy_error: (summary.energy.final_value - summary.energy.initial)
            / summary.energy.initial,
        velocity_errors: [0, 1].map(|k| (summary.bodies[k].velocity - exact.velocities[k]) / v0),
        max_penetration: c.max_penetration,
        steps: summary.steps_completed,
    }
}

/// Penalty stiffness of the penalty methods on `raw`: [`PENALTY_FACTOR`] E_max A / h.
pub fn penalty(raw: &SceneFile) -> f64 {
    let e_max = raw
        .materials
        .iter()
        .map(|m| m.youngs_modulus)
        .fold(0.0, f64::max);
    let b = &raw.bars[0];
    PENALTY_FACTOR * e_max * b.area * b.elements as f64 / b.length
}

/// Runs the map of `grid` on the two-bar scene `base`: the pairs' exact figures, then
/// every cell, the cells run concurrently longest first
/// ([`crate::parallel::map_longest_first`], cost estimated by `cell_cost`) and
/// collected in grid order (pair, mesh, Courant number, method).
pub fn map(base: &SceneFile, grid: &Grid) -> Result<Map> {
    let start = std::time::Instant::now();
    let pairs: Vec<(f64, f64)> = grid
        .impedance_ratios
        .iter()
        .flat_map(|&z| grid.length_ratios.iter().map(move |&l| (z, l)))
        .collect();
    let exact = crate::parallel::try_map(&pairs, |&(z, l)| pair_exact(z, l))?;
    let mut jobs = Vec::new();
    for (k, ((z, l), (release, e))) in pairs.iter().zip(&exact).enumerate() {
        let problem = BarImpact::paper_family(*z, *l);
        for &refinement in &grid.refinements {
            for &courant in &grid.courants {
                if !grid.runs(courant, refinement) {
                    continue;
                }
                let raw = pair_scene(base, &problem, refinement, courant, *release)?;
                let eps = penalty(&raw);
                for &m in &grid.methods {
                    jobs.push(Job {
                        pair: k,
                        method: m,
                        courant,
                        refinement,
                        raw: m.apply(&raw, eps),
                        exact_intervals: e.closed_intervals,
                    });
                }
            }
        }
    }
    let outcomes = crate::parallel::map_longest_first(
        &jobs,
        |j| cell_cost(&j.raw),
        |j| {
            let (z, l) = pairs[j.pair];
            format!(
                "chatter Z1/Z2 = {z}, L1/L2 = {l}, h0/{}, Courant {}, {}",
                j.refinement,
                j.courant,
                j.method.label()
            )
        },
        |j| measure(&j.raw, &exact[j.pair].1),
    );
    let cells = jobs
        .iter()
        .zip(outcomes)
        .map(|(j, outcome)| {
            let (impedance_ratio, length_ratio) = pairs[j.pair];
            Cell {
                method: j.method,
                impedance_ratio,
                length_ratio,
                courant: j.courant,
                refinement: j.refinement,
                dt: j.raw.time.dt,
                exact_intervals: j.exact_intervals,
                outcome,
            }
        })
        .collect();
    let exact = pairs
        .into_iter()
        .zip(exact)
        .map(|(p, (_, e))| (p, e))
        .collect();
    Ok(Map {
        grid: grid.clone(),
        exact,
        cells,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// A (Z1/Z2, L1/L2) pair and its exact figures.
pub type PairExact = ((f64, f64), Exact);

/// One run of the map: a cell's scene with its method applied.
struct Job {
    /// Index of the (Z1/Z2, L1/L2) pair.
    pair: usize,
    method: Scheme,
    courant: f64,
    refinement: usize,
    raw: SceneFile,
    exact_intervals: usize,
}

/// The release and the exact figures of the family's pair (`z`, `l`) over its run
/// span.
fn pair_exact(z: f64, l: f64) -> Result<(f64, Exact)> {
    let problem = BarImpact::paper_family(z, l);
    let release = release_of(&problem)?;
    let (_, e) = exact_figures(&problem, RUN_SPAN * release)?;
    Ok((release, e))
}

/// A cell's cost for scheduling only: elements x steps of its scene (the step of every
/// method is about linear in the elements on the two bars).
fn cell_cost(raw: &SceneFile) -> f64 {
    let elements: usize = raw.bars.iter().map(|b| b.elements).sum();
    elements as f64 * (raw.time.t_end / raw.time.dt)
}

/// A region of the (Z1/Z2, L1/L2) plane: each ratio below, at or above 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Region {
    /// -1: Z1 < Z2 (soft striker), 0: equal, 1: stiff striker.
    pub impedance: i8,
    /// -1: short striker, 0: equal lengths, 1: long striker.
    pub length: i8,
}

impl Region {
    pub const ALL: [Region; 9] = {
        let mut all = [Region {
            impedance: 0,
            length: 0,
        }; 9];
        let mut k = 0;
        while k < 9 {
            all[k] = Region {
                impedance: (k / 3) as i8 - 1,
                length: (k % 3) as i8 - 1,
            };
            k += 1;
        }
        all
    };

    pub fn of(z: f64, l: f64) -> Region {
        let side = |r: f64| {
            if r < 1.0 {
                -1
            } else if r > 1.0 {
                1
            } else {
                0
            }
        };
        Region {
            impedance: side(z),
            length: side(l),
        }
    }

    pub fn label(self) -> String {
        let z = ["Z1 < Z2", "Z1 = Z2", "Z1 > Z2"][(self.impedance + 1) as usize];
        let l = ["L1 < L2", "L1 = L2", "L1 > L2"][(self.length + 1) as usize];
        format!("{z}, {l}")
    }
}

/// One method over one region's cells at Courant <= [`ACCEPTANCE_COURANT`], every mesh.
#[derive(Debug, Clone, Serialize)]
pub struct RegionScore {
    pub method: Scheme,
    pub cells: usize,
    pub accepted: usize,
    /// Cells with more closed intervals than the exact solution (or not released).
    pub chattering: usize,
    pub failed: usize,
    /// Worst figures over the cells that ran.
    pub max_intervals: usize,
    pub max_release_error_steps: f64,
    pub max_energy_error: f64,
    pub max_velocity_error: f64,
}

/// Scores of every method on `region`, best first: most accepted cells, then fewest
/// chattering, then the smallest worst energy error.
pub fn region_scores(map: &Map, region: Region) -> Vec<RegionScore> {
    let mut scores: Vec<RegionScore> = map
        .grid
        .methods
        .iter()
        .map(|&m| {
            let cells: Vec<&Cell> = map
                .cells
                .iter()
                .filter(|c| {
                    c.method == m
                        && c.courant <= ACCEPTANCE_COURANT
                        && Region::of(c.impedance_ratio, c.length_ratio) == region
                })
                .collect();
            let count = |v: &[Verdict]| cells.iter().filter(|c| v.contains(&c.verdict())).count();
            let mut s = RegionScore {
                method: m,
                cells: cells.len(),
                accepted: count(&[Verdict::Accepted]),
                chattering: count(&[Verdict::Chatter, Verdict::HeavyChatter]),
                failed: count(&[Verdict::Failed]),
                max_intervals: 0,
                max_release_error_steps: 0.0,
                max_energy_error: 0.0,
                max_velocity_error: 0.0,
            };
            for c in cells {
                if let Outcome::Ran {
                    closed_intervals,
                    release_error_steps,
                    energy_error,
                    velocity_errors,
                    ..
                } = &c.outcome
                {
                    s.max_intervals = s.max_intervals.max(*closed_intervals);
                    s.max_release_error_steps = s
                        .max_release_error_steps
                        .max(release_error_steps.map_or(f64::INFINITY, f64::abs));
                    s.max_energy_error = s.max_energy_error.max(energy_error.abs());
                    s.max_velocity_error = velocity_errors
                        .iter()
                        .fold(s.max_velocity_error, |a, v| a.max(v.abs()));
                }
            }
            s
        })
        .collect();
    scores.sort_by(|a, b| {
        b.accepted
            .cmp(&a.accepted)
            .then(a.failed.cmp(&b.failed))
            .then(a.chattering.cmp(&b.chattering))
            .then(a.max_energy_error.total_cmp(&b.max_energy_error))
    });
    scores
}

/// One run of the paper's reading.
#[derive(Debug, Clone, Serialize)]
pub struct Reading {
    /// The paper's case: 100 (identical bars) or 49 (E1 = 49).
    pub e1: f64,
    pub scheme: String,
    pub mass: String,
    pub closed_intervals: usize,
    /// Last t_open; `None` if the contact never opened or the run failed.
    pub t_open: Option<f64>,
    pub energy_error: f64,
}

/// Newmark gammas of the paper's reading besides 1/2 and [`crate::methods::DISSIPATIVE_GAMMA`],
/// which the schemes of the map already run (beta = (gamma + 1/2)^2 / 4).
pub const READING_GAMMAS: [f64; 3] = [0.55, 0.65, 0.7];

/// The paper's two cases (E1 = 100 and 49) at its discretisation (40 elements per bar,
/// dt = 0.005) with every scheme of the map, lumped and consistent mass, and PQP with the
/// plain and the mass-redistribution remedies over [`READING_GAMMAS`]; `base` is
/// scenes/bar_impact.toml. Which of them reproduce the paper's 0.205 and 0.275 is read off
/// the `t_open`s.
pub fn paper_reading(base: &SceneFile) -> Result<Vec<Reading>> {
    let mut out = Vec::new();
    for e1 in [100.0, 49.0] {
        let problem = BarImpact::paper_family((e1 / PAPER_BAR.youngs_modulus).sqrt(), 1.0);
        let mut raw = pair_scene(base, &problem, 1, 2.0, 0.4 / RUN_SPAN)?;
        raw.time.dt = PAPER_DT;
        raw.time.t_end = 0.4;
        let eps = penalty(&raw);
        let mut variants: Vec<(String, SceneFile)> = Vec::new();
        for m in Scheme::all() {
            variants.push((m.label().to_string(), m.apply(&raw, eps)));
        }
        for remedy in [ChatterRemedy::None, ChatterRemedy::MassRedistribution] {
            for gamma in READING_GAMMAS {
                let mut r = raw.clone();
                r.time.method = TimeMethod::Newmark;
                r.time.rho_inf = None;
                r.contact_method.set_penalty(None);
                r.contact_method.remedy = remedy;
                r.time.gamma = gamma;
                r.time.beta = (gamma + 0.5).powi(2) / 4.0;
                let name = match remedy {
                    ChatterRemedy::None => "plain",
                    _ => "mass redistribution",
                };
                variants.push((format!("PQP, {name}, Newmark gamma = {gamma}"), r));
            }
        }
        for (scheme, r) in variants {
            for mass in [MassKind::Consistent, MassKind::Lumped] {
                let mut r = r.clone();
                if r.time.method == TimeMethod::CentralDifference && mass != MassKind::Lumped {
                    continue;
                }
                r.bars.iter_mut().for_each(|b| b.mass = mass);
                let scene = Scene::from_raw(r, "paper reading", "paper reading")?;
                let (summary, error) = simulate(&scene, |_, _| Ok(()));
                let c = &summary.contacts[0];
                out.push(Reading {
                    e1,
                    scheme: scheme.clone(),
                    mass: format!("{mass:?}").to_lowercase(),
                    closed_intervals: c.closed_intervals.len(),
                    t_open: c
                        .closed_intervals
                        .last()
                        .and_then(|i| i.1)
                        .filter(|_| error.is_none()),
                    energy_error: (summary.energy.final_value - summary.energy.initial)
                        / summary.energy.initial,
                });
            }
        }
    }
    Ok(out)
}
