//! The rigid-body comparison (issue 14, items 2-3): the problems of
//! [`crate::exact::rigid`] run on pqcontact's rigid bodies from the shipped scenes
//! ([`pqcontact_rigid`]), where it fits on a stiff elastic FE block
//! ([`pqcontact_fe`]), and in rapier at its default and tuned integration parameters
//! ([`rapier_runs`]); and a stack of boxes at rest in rapier. Each row is one
//! quantity of one scene at one setting level, with each engine's value, error and
//! wall time.

pub mod pqcontact_fe;
pub mod pqcontact_rigid;
pub mod problems;
pub mod rapier_runs;

use pqcontact::error::Result;
use problems::{Measured, BAR_RATIOS, BOUNCE, DISCS, G, INCLINE_MU, SLIDE, TILTS};
use rapier_runs::SETTINGS;
use serde::{Deserialize, Serialize};

/// pqcontact FE's time steps for the block scenes, one per setting level.
pub const BLOCK_DTS: [f64; 3] = [1e-2, 2.5e-3, 6.25e-4];
/// Stack heights, held 10 s at rapier's first and last settings.
pub const STACK_SIZES: [usize; 6] = [1, 2, 5, 10, 20, 50];
pub const STACK_TIME: f64 = 10.0;
/// The largest stack pqcontact rigid runs at level 2 (dt = 2.5e-4, 40 000 steps
/// for 10 s): its cost per step grows about as N^2 ([`PQCONTACT_STACK_MAX`]), so the
/// larger stacks run at level 0 only, within the page's time budget.
pub const PQCONTACT_FINE_STACK: usize = 5;
/// The largest stack pqcontact rigid runs at all: its cost per step grows as
/// N^2.1 from N = 5 to 20, and the stack of 50 takes 0.055 s a step at level 0
/// (release build, quiet machine; docs/method.md 5.13: the contact-stabilised
/// predictor's LCP, of round-off free strains, still falls back to Lemke about one
/// time in four), about 140 s for its 10 s, several times the page's budget.
pub const PQCONTACT_STACK_MAX: usize = 20;

/// One quantity of one scene at one setting level. `pqcontact` is pqcontact with
/// rigid bodies, `pqcontact_fe` pqcontact with a stiff elastic FE body in their place
/// (absent from data recorded before it, hence the defaults).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Row {
    pub scene: String,
    pub quantity: String,
    /// The level: 0 default, 1, 2 tuned.
    pub level: usize,
    pub rapier_setting: Option<String>,
    pub pqcontact_setting: Option<String>,
    pub exact: Option<f64>,
    pub pqcontact: Option<f64>,
    pub rapier: Option<f64>,
    /// |value - exact| / |exact|, or |value - exact| where the exact value is 0.
    pub pqcontact_error: Option<f64>,
    pub rapier_error: Option<f64>,
    pub pqcontact_wall_s: Option<f64>,
    pub rapier_wall_s: Option<f64>,
    /// Why a column is empty.
    pub pqcontact_note: Option<String>,
    pub rapier_note: Option<String>,
    /// What pqcontact's column models: "rigid body".
    #[serde(default)]
    pub pqcontact_model: Option<String>,
    /// What the FE column models: the elastic body and its stiffness.
    #[serde(default)]
    pub pqcontact_fe_model: Option<String>,
    #[serde(default)]
    pub pqcontact_fe_setting: Option<String>,
    #[serde(default)]
    pub pqcontact_fe: Option<f64>,
    #[serde(default)]
    pub pqcontact_fe_error: Option<f64>,
    #[serde(default)]
    pub pqcontact_fe_wall_s: Option<f64>,
    #[serde(default)]
    pub pqcontact_fe_note: Option<String>,
}

/// The error of `value` against `exact`: relative, or absolute where exact is 0.
pub fn error(value: f64, exact: f64) -> f64 {
    if exact == 0.0 {
        (value - exact).abs()
    } else {
        ((value - exact) / exact).abs()
    }
}

/// One stack run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StackPoint {
    pub boxes: usize,
    pub setting: String,
    /// Height change of the top box (m; negative: sunk).
    pub drift: f64,
    /// Its x at the end (m).
    pub lateral: f64,
    /// Its RMS speed over the last second (m/s).
    pub jitter: f64,
    pub penetration: f64,
    pub wall_s: f64,
    pub step_s: f64,
}

/// The whole comparison.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Comparison {
    pub rapier_version: String,
    pub rows: Vec<Row>,
    /// rapier's stack runs.
    pub stack: Vec<StackPoint>,
    /// pqcontact rigid's stack runs at the same sizes and levels, one per entry of
    /// `stack` in its order, `None` where not run ([`PQCONTACT_FINE_STACK`]; empty in
    /// data recorded without pqcontact).
    #[serde(default)]
    pub pqcontact_stack: Vec<Option<StackPoint>>,
}

/// One engine's run of a scene at a level: what it measured and its setting, or why
/// there is none.
enum Column {
    Ran(Measured, String),
    Absent(String),
}

impl Column {
    fn value(&self, q: &str) -> Option<f64> {
        match self {
            Self::Ran(m, _) if q == "max penetration" => Some(m.penetration),
            Self::Ran(m, _) => m.get(q),
            Self::Absent(_) => None,
        }
    }

    fn wall(&self) -> Option<f64> {
        match self {
            Self::Ran(m, _) => Some(m.wall_s),
            Self::Absent(_) => None,
        }
    }

    fn setting(&self) -> Option<String> {
        match self {
            Self::Ran(_, s) => Some(s.clone()),
            Self::Absent(_) => None,
        }
    }

    fn note(&self) -> Option<String> {
        match self {
            Self::Ran(..) => None,
            Self::Absent(n) => Some(n.clone()),
        }
    }
}

/// What the FE column models.
pub const FE_MODEL: &str = "plane-strain Q4 block (one element), E = 1e6, mass 1";

/// The three engines' runs of `scene` at `level`, one row per quantity.
fn rows_of(scene: &str, level: usize, rigid: Column, fe: Column, rapier: Column) -> Vec<Row> {
    let mut exact = problems::exact(scene);
    exact.push(("max penetration".into(), 0.0));
    exact
        .into_iter()
        .map(|(q, x)| {
            let (p, f, r) = (rigid.value(&q), fe.value(&q), rapier.value(&q));
            Row {
                scene: scene.to_string(),
                quantity: q,
                level,
                rapier_setting: rapier.setting(),
                pqcontact_setting: rigid.setting(),
                exact: Some(x),
                pqcontact: p,
                rapier: r,
                pqcontact_error: p.map(|p| error(p, x)),
                rapier_error: r.map(|r| error(r, x)),
                pqcontact_wall_s: rigid.wall(),
                rapier_wall_s: rapier.wall(),
                pqcontact_note: rigid.note(),
                rapier_note: rapier.note(),
                pqcontact_model: Some("rigid body".into()),
                pqcontact_fe_model: fe.setting().map(|_| FE_MODEL.into()),
                pqcontact_fe_setting: fe.setting(),
                pqcontact_fe: f,
                pqcontact_fe_error: f.map(|f| error(f, x)),
                pqcontact_fe_wall_s: fe.wall(),
                pqcontact_fe_note: fe.note(),
            }
        })
        .collect()
}

fn rapier_label(level: usize) -> String {
    let s = &SETTINGS[level];
    format!("{}: dt = {:.3e}, {} substeps", s.name, s.dt, s.substeps)
}

/// The page's comparison: every scene at levels 0-2 with both engines, the stack at
/// [`STACK_SIZES`] at levels 0 and 2.
pub fn full() -> Result<Comparison> {
    compare(&Plan {
        levels: vec![0, 1, 2],
        stack_sizes: STACK_SIZES.to_vec(),
        stack_levels: vec![0, 2],
        pqcontact: true,
    })
}

/// Where rapier's measured behaviour is kept (relative to the repository root).
pub const GOLDEN: &str = "references/golden/rapier_rigid.json";

/// What the golden data hold: rapier only, levels 0 and 1, stacks of 1 and 5 at
/// level 0 (small enough for a debug-build test).
pub fn golden_plan() -> Plan {
    Plan {
        levels: vec![0, 1],
        stack_sizes: vec![1, 5],
        stack_levels: vec![0],
        pqcontact: false,
    }
}

/// The golden data: [`golden_plan`]'s run without its wall times (they are not
/// behaviour).
pub fn golden_data() -> Result<Comparison> {
    let mut c = compare(&golden_plan())?;
    for r in &mut c.rows {
        r.rapier_wall_s = None;
    }
    for p in &mut c.stack {
        p.wall_s = 0.0;
        p.step_s = 0.0;
    }
    Ok(c)
}

/// What [`compare`] runs.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Setting levels (0 default, 1, 2 tuned) of the scenes.
    pub levels: Vec<usize>,
    pub stack_sizes: Vec<usize>,
    /// Setting levels of the stack runs.
    pub stack_levels: Vec<usize>,
    /// Run pqcontact's column too.
    pub pqcontact: bool,
}

/// The scenes of the comparison, in the table's order.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Problem {
    Slide,
    Incline,
    Bounce,
    TwoDiscs,
    /// A tilting box of [`TILTS`].
    Tilt(usize),
    /// A mass on the bar of [`BAR_RATIOS`].
    Bar(usize),
}

impl Problem {
    fn all() -> Vec<Problem> {
        let mut all = vec![Self::Slide, Self::Incline, Self::Bounce, Self::TwoDiscs];
        all.extend((0..TILTS.len()).map(Self::Tilt));
        all.extend((0..BAR_RATIOS.len()).map(Self::Bar));
        all
    }

    fn name(self) -> String {
        match self {
            Self::Slide => "slide to rest".into(),
            Self::Incline => "incline".into(),
            Self::Bounce => "bounce".into(),
            Self::TwoDiscs => "two discs".into(),
            Self::Tilt(k) => problems::tilt_name(&TILTS[k]),
            Self::Bar(k) => problems::bar_name(BAR_RATIOS[k]),
        }
    }

    /// The shipped scene of pqcontact's rigid run.
    fn shipped(self) -> &'static str {
        match self {
            Self::Slide => "slide_to_rest",
            Self::Incline => "incline",
            Self::Bounce => "bounce",
            Self::TwoDiscs => "two_discs",
            Self::Tilt(_) => "tilting_box",
            Self::Bar(_) => "mass_on_bar",
        }
    }

    /// Why pqcontact FE does not run it, if it does not.
    fn no_fe(self) -> Option<&'static str> {
        match self {
            Self::Bounce | Self::TwoDiscs => Some("not run (a rigid impact)"),
            Self::Bar(_) => Some("(the bar is FE)"),
            _ => None,
        }
    }
}

/// One run of [`compare`]: an engine on a scene at a level, or a stack.
#[derive(Debug, Clone, Copy)]
enum Job {
    Rigid(Problem, usize),
    Fe(Problem, usize),
    Rapier(Problem, usize),
    /// rapier's stack of `n` at a level.
    RapierStack(usize, usize),
    /// pqcontact rigid's stack of `n` at a level.
    RigidStack(usize, usize),
}

/// What a [`Job`] measured.
enum Done {
    Column(Result<Column>),
    Stack(StackPoint),
    RigidStack(Result<StackPoint>),
}

impl Job {
    fn run(self) -> Done {
        use pqcontact_rigid as pr;
        match self {
            Self::Rigid(p, l) => Done::Column((|| {
                let m = match p {
                    Problem::Slide => pr::slide(l),
                    Problem::Incline => pr::incline(l),
                    Problem::Bounce => pr::bounce(l),
                    Problem::TwoDiscs => pr::two_discs(l),
                    Problem::Tilt(k) => pr::tilting_box(&TILTS[k], l),
                    Problem::Bar(k) => pr::mass_on_bar(BAR_RATIOS[k], l),
                }?;
                Ok(Column::Ran(m, pr::setting(p.shipped(), l)?))
            })()),
            Self::Fe(p, l) => Done::Column((|| {
                let dt = BLOCK_DTS[l];
                let m = match p {
                    Problem::Slide => pqcontact_fe::slide(dt),
                    Problem::Incline => pqcontact_fe::incline(dt),
                    Problem::Tilt(k) => pqcontact_fe::tilting_box(&TILTS[k], dt),
                    _ => unreachable!("pqcontact FE runs the block scenes only"),
                }?;
                Ok(Column::Ran(
                    m,
                    format!("Q4 block, PQP Newmark, mass_redistribution, dt = {dt:e}"),
                ))
            })()),
            Self::Rapier(p, l) => {
                let s = &SETTINGS[l];
                let m = match p {
                    Problem::Slide => rapier_runs::slide(&SLIDE, s),
                    Problem::Incline => rapier_runs::incline(INCLINE_MU, G, s),
                    Problem::Bounce => rapier_runs::bounce(&BOUNCE, s),
                    Problem::TwoDiscs => rapier_runs::two_discs(&DISCS, s),
                    Problem::Tilt(k) => rapier_runs::tilting_box(&TILTS[k], G, s),
                    Problem::Bar(_) => unreachable!("rapier has no elastic bar"),
                };
                Done::Column(Ok(Column::Ran(m, rapier_label(l))))
            }
            Self::RapierStack(n, l) => Done::Stack(rapier_runs::stack(n, STACK_TIME, &SETTINGS[l])),
            Self::RigidStack(n, l) => {
                Done::RigidStack(pr::stack(n, STACK_TIME, l).map(|r| r.point))
            }
        }
    }

    /// A rough cost for scheduling only (the longest first): steps of the run, times
    /// the bodies cubed for pqcontact's stacks (an upper bound of its cost per step,
    /// which grows as N^2.1 to N^2.8, [`PQCONTACT_STACK_MAX`]).
    fn cost(self) -> f64 {
        let steps = |dt: f64| STACK_TIME / dt;
        match self {
            // scenes/rigid/stack.toml's shipped step
            Self::RigidStack(n, l) => {
                steps(pqcontact_rigid::level_dt(1e-3, l)) * (n as f64).powi(3)
            }
            Self::RapierStack(n, l) => {
                let s = &SETTINGS[l];
                steps(s.dt) * (s.substeps * n) as f64
            }
            Self::Rigid(_, l) | Self::Fe(_, l) | Self::Rapier(_, l) => 4f64.powi(l as i32),
        }
    }

    fn label(self) -> String {
        match self {
            Self::Rigid(p, l) => format!("rigid: pqcontact rigid, {}, level {l}", p.name()),
            Self::Fe(p, l) => format!("rigid: pqcontact FE, {}, level {l}", p.name()),
            Self::Rapier(p, l) => format!("rigid: rapier, {}, level {l}", p.name()),
            Self::RapierStack(n, l) => format!("rigid: rapier, stack of {n}, level {l}"),
            Self::RigidStack(n, l) => format!("rigid: pqcontact rigid, stack of {n}, level {l}"),
        }
    }
}

/// Runs the plan's scenes and stacks: every engine's run concurrently, the longest
/// first ([`crate::parallel::map_longest_first`]), collected in the plan's order.
pub fn compare(plan: &Plan) -> Result<Comparison> {
    let rigid_stack =
        |n: usize, l: usize| n <= PQCONTACT_STACK_MAX && (l == 0 || n <= PQCONTACT_FINE_STACK);
    let mut jobs = Vec::new();
    for &l in &plan.levels {
        for p in Problem::all() {
            if plan.pqcontact {
                jobs.push(Job::Rigid(p, l));
                if p.no_fe().is_none() {
                    jobs.push(Job::Fe(p, l));
                }
            }
            if !matches!(p, Problem::Bar(_)) {
                jobs.push(Job::Rapier(p, l));
            }
        }
    }
    for &n in &plan.stack_sizes {
        for &l in &plan.stack_levels {
            jobs.push(Job::RapierStack(n, l));
            if plan.pqcontact && rigid_stack(n, l) {
                jobs.push(Job::RigidStack(n, l));
            }
        }
    }
    let mut done =
        crate::parallel::map_longest_first(&jobs, |j| j.cost(), |j| j.label(), |j| j.run())
            .into_iter();
    // the results in job order, taken back in the same order
    let mut column = || match done.next() {
        Some(Done::Column(c)) => c,
        _ => unreachable!("a column's job"),
    };
    let mut rows = Vec::new();
    for &l in &plan.levels {
        for p in Problem::all() {
            let absent = |why: &str| Column::Absent(why.into());
            let rigid = match plan.pqcontact {
                true => column()?,
                false => absent("not run"),
            };
            let fe = match p.no_fe() {
                Some(why) => absent(why),
                None if plan.pqcontact => column()?,
                None => absent("not run"),
            };
            let rapier = match p {
                Problem::Bar(_) => absent("rapier has no elastic bar (rigid bodies only)"),
                _ => column()?,
            };
            rows.extend(rows_of(&p.name(), l, rigid, fe, rapier));
        }
    }
    let (mut stack, mut pqcontact_stack) = (Vec::new(), Vec::new());
    for &n in &plan.stack_sizes {
        for &l in &plan.stack_levels {
            match done.next() {
                Some(Done::Stack(s)) => stack.push(s),
                _ => unreachable!("rapier's stack job"),
            }
            if plan.pqcontact {
                pqcontact_stack.push(if rigid_stack(n, l) {
                    match done.next() {
                        Some(Done::RigidStack(s)) => Some(s?),
                        _ => unreachable!("pqcontact's stack job"),
                    }
                } else {
                    None
                });
            }
        }
    }
    Ok(Comparison {
        rapier_version: rapier_runs::VERSION.into(),
        rows,
        stack,
        pqcontact_stack,
    })
}

fn cell(x: Option<f64>, note: &Option<String>) -> String {
    match (x, note) {
        (Some(v), _) => format!("{v:.4e}"),
        (None, Some(n)) => n.clone(),
        (None, None) => "-".into(),
    }
}

/// The comparison as Markdown tables: the scenes, then the stack.
pub fn markdown(c: &Comparison) -> String {
    let header = [
        "scene",
        "quantity",
        "level",
        "exact",
        "pqcontact rigid",
        "error",
        "wall (s)",
        "pqcontact FE",
        "error",
        "wall (s)",
        "rapier",
        "error",
        "wall (s)",
    ];
    let rows: Vec<Vec<String>> = c
        .rows
        .iter()
        .map(|r| {
            vec![
                r.scene.clone(),
                r.quantity.clone(),
                r.level.to_string(),
                cell(r.exact, &None),
                cell(r.pqcontact, &r.pqcontact_note),
                cell(r.pqcontact_error, &None),
                cell(r.pqcontact_wall_s, &None),
                cell(r.pqcontact_fe, &r.pqcontact_fe_note),
                cell(r.pqcontact_fe_error, &None),
                cell(r.pqcontact_fe_wall_s, &None),
                cell(r.rapier, &r.rapier_note),
                cell(r.rapier_error, &None),
                cell(r.rapier_wall_s, &None),
            ]
        })
        .collect();
    let mut md = if rows.is_empty() {
        String::new()
    } else {
        crate::report::table(&header, &rows)
    };
    if !c.stack.is_empty() {
        let e = |x: Option<f64>| x.map_or("not run".into(), |x| format!("{x:.3e}"));
        let rows: Vec<Vec<String>> = (c.stack.iter().enumerate())
            .map(|(i, r)| {
                let p = c.pqcontact_stack.get(i).and_then(Option::as_ref);
                let mut row = vec![
                    r.boxes.to_string(),
                    r.setting.clone(),
                    p.map_or("not run".into(), |p| p.setting.clone()),
                ];
                for (_, _, f, _) in STACK_QUANTITIES {
                    row.extend([e(p.map(f)), e(Some(f(r)))]);
                }
                row
            })
            .collect();
        let mut header: Vec<String> = ["boxes", "rapier setting", "pqcontact setting"]
            .map(String::from)
            .into();
        for (name, unit, _, _) in STACK_QUANTITIES {
            header.extend([format!("{name} ({unit}) pqcontact"), "rapier".into()]);
        }
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        md += &crate::report::table(&header, &rows);
    }
    md
}

/// A stack quantity: its name, its unit, how a run gives it, its exact value.
type StackQuantity = (
    &'static str,
    &'static str,
    fn(&StackPoint) -> f64,
    Option<f64>,
);

/// The quantities of a stack run, in the order of the stack table's columns and of
/// the JSON objects.
const STACK_QUANTITIES: [StackQuantity; 5] = [
    ("top drift", "m", |p| p.drift, Some(0.0)),
    ("top lateral", "m", |p| p.lateral, Some(0.0)),
    ("jitter", "m/s", |p| p.jitter, Some(0.0)),
    ("max penetration", "m", |p| p.penetration, Some(0.0)),
    ("wall per step", "s", |p| p.step_s, None),
];

/// The rows and the stack as one JSON list of objects (the stack's rows have
/// quantity top drift, top lateral, jitter, max penetration and wall per step, with
/// pqcontact rigid's value beside rapier's where it was run).
pub fn json_list(c: &Comparison) -> serde_json::Value {
    let mut list: Vec<serde_json::Value> = c
        .rows
        .iter()
        .map(|r| {
            let mut v = serde_json::to_value(r).expect("serialises");
            v["rapier_version"] = c.rapier_version.clone().into();
            v
        })
        .collect();
    for (i, r) in c.stack.iter().enumerate() {
        let pq = c.pqcontact_stack.get(i).and_then(Option::as_ref);
        for (q, _, f, exact) in STACK_QUANTITIES {
            let (x, y) = (f(r), pq.map(f));
            list.push(serde_json::json!({
                "scene": format!("stack of {}", r.boxes),
                "quantity": q,
                "rapier_setting": r.setting,
                "pqcontact_setting": pq.map(|p| p.setting.clone()),
                "exact": exact,
                "pqcontact": y,
                "rapier": x,
                "pqcontact_error": y.zip(exact).map(|(y, e)| error(y, e)),
                "rapier_error": exact.map(|e| error(x, e)),
                "pqcontact_wall_s": pq.map(|p| p.wall_s),
                "rapier_wall_s": r.wall_s,
                "pqcontact_note": if pq.is_some() { None } else { Some("not run") },
                "rapier_version": c.rapier_version,
            }));
        }
    }
    serde_json::Value::Array(list)
}
