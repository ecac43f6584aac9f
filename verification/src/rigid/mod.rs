//! The rigid-body comparison (issue 14, items 2-3): the problems of
//! [`crate::exact::rigid`] run in rapier at its default and tuned integration
//! parameters and, where today's pqcontact can model them, on deformable bodies
//! ([`pqcontact_runs`]); and a stack of boxes at rest in rapier. Each row is one
//! quantity of one scene at one setting level, with both engines' values, errors and
//! wall times.

pub mod pqcontact_runs;
pub mod problems;
pub mod rapier_runs;

use pqcontact::error::Result;
use problems::{Measured, BAR_RATIOS, BOUNCE, DISCS, G, INCLINE_MU, SLIDE, TILTS};
use rapier_runs::SETTINGS;
use serde::{Deserialize, Serialize};

/// What the pqcontact column says where pqcontact cannot model a problem yet.
pub const NEEDS_RIGID: &str = "needs rigid bodies (issue 14 item 1)";

/// pqcontact's time steps for the block scenes, one per setting level.
pub const BLOCK_DTS: [f64; 3] = [1e-2, 2.5e-3, 6.25e-4];
/// Elements of the bar (dt = h) per setting level.
pub const BAR_ELEMENTS: [usize; 3] = [50, 100, 200];
/// Stack heights, held 10 s at rapier's first and last settings.
pub const STACK_SIZES: [usize; 6] = [1, 2, 5, 10, 20, 50];
pub const STACK_TIME: f64 = 10.0;

/// One quantity of one scene at one setting level.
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
    pub stack: Vec<StackPoint>,
}

/// One engine's run of a scene at a level: what it measured, or why there is none.
enum Column {
    Ran(Measured, String),
    Absent(String),
}

fn rows_of(scene: &str, level: usize, pq: Column, rapier: Column) -> Vec<Row> {
    let mut exact = problems::exact(scene);
    exact.push(("max penetration".into(), 0.0));
    let value = |c: &Column, q: &str| match c {
        Column::Ran(m, _) if q == "max penetration" => Some(m.penetration),
        Column::Ran(m, _) => m.get(q),
        Column::Absent(_) => None,
    };
    let wall = |c: &Column| match c {
        Column::Ran(m, _) => Some(m.wall_s),
        Column::Absent(_) => None,
    };
    let setting = |c: &Column| match c {
        Column::Ran(_, s) => Some(s.clone()),
        Column::Absent(_) => None,
    };
    let note = |c: &Column| match c {
        Column::Ran(..) => None,
        Column::Absent(n) => Some(n.clone()),
    };
    exact
        .into_iter()
        .map(|(q, x)| {
            let p = value(&pq, &q);
            let r = value(&rapier, &q);
            Row {
                scene: scene.to_string(),
                quantity: q,
                level,
                rapier_setting: setting(&rapier),
                pqcontact_setting: setting(&pq),
                exact: Some(x),
                pqcontact: p,
                rapier: r,
                pqcontact_error: p.map(|p| error(p, x)),
                rapier_error: r.map(|r| error(r, x)),
                pqcontact_wall_s: wall(&pq),
                rapier_wall_s: wall(&rapier),
                pqcontact_note: note(&pq),
                rapier_note: note(&rapier),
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

/// Runs the plan's scenes and stacks.
pub fn compare(plan: &Plan) -> Result<Comparison> {
    let mut rows = Vec::new();
    let skip = || Column::Absent("not run".into());
    let rigid = || Column::Absent(NEEDS_RIGID.into());
    let ran = |m: Measured, level: usize| Column::Ran(m, rapier_label(level));
    for &l in &plan.levels {
        let s = &SETTINGS[l];
        let dt = BLOCK_DTS[l];
        let block = |m: Result<Measured>| -> Result<Column> {
            Ok(Column::Ran(m?, format!("Q4 block, dt = {dt:e}")))
        };
        let pq = if plan.pqcontact {
            block(pqcontact_runs::slide(dt))?
        } else {
            skip()
        };
        rows.extend(rows_of(
            "slide to rest",
            l,
            pq,
            ran(rapier_runs::slide(&SLIDE, s), l),
        ));
        let pq = if plan.pqcontact {
            block(pqcontact_runs::incline(dt))?
        } else {
            skip()
        };
        let rp = ran(rapier_runs::incline(INCLINE_MU, G, s), l);
        rows.extend(rows_of("incline", l, pq, rp));
        rows.extend(rows_of(
            "bounce",
            l,
            rigid(),
            ran(rapier_runs::bounce(&BOUNCE, s), l),
        ));
        rows.extend(rows_of(
            "two discs",
            l,
            rigid(),
            ran(rapier_runs::two_discs(&DISCS, s), l),
        ));
        for b in &TILTS {
            let rp = ran(rapier_runs::tilting_box(b, G, s), l);
            rows.extend(rows_of(&problems::tilt_name(b), l, rigid(), rp));
        }
        for &ratio in &BAR_RATIOS {
            let n = BAR_ELEMENTS[l];
            let pq = if plan.pqcontact {
                Column::Ran(
                    pqcontact_runs::mass_on_bar(ratio, n)?,
                    format!("point mass on {n}-element bar, dt = h"),
                )
            } else {
                skip()
            };
            let rp = Column::Absent("rapier has no elastic bar (rigid bodies only)".into());
            rows.extend(rows_of(&problems::bar_name(ratio), l, pq, rp));
        }
    }
    let mut stack = Vec::new();
    for &n in &plan.stack_sizes {
        for &l in &plan.stack_levels {
            stack.push(rapier_runs::stack(n, STACK_TIME, &SETTINGS[l]));
        }
    }
    Ok(Comparison {
        rapier_version: rapier_runs::VERSION.into(),
        rows,
        stack,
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
        "pqcontact",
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
                cell(r.rapier, &r.rapier_note),
                cell(r.rapier_error, &None),
                cell(r.rapier_wall_s, &None),
            ]
        })
        .collect();
    let mut md = crate::report::table(&header, &rows);
    if !c.stack.is_empty() {
        let rows: Vec<Vec<String>> = c
            .stack
            .iter()
            .map(|p| {
                vec![
                    p.boxes.to_string(),
                    p.setting.clone(),
                    format!("{:.3e}", p.drift),
                    format!("{:.3e}", p.lateral),
                    format!("{:.3e}", p.jitter),
                    format!("{:.3e}", p.penetration),
                    format!("{:.3e}", p.step_s),
                    format!("{:.3}", p.wall_s),
                ]
            })
            .collect();
        md += &crate::report::table(
            &[
                "boxes",
                "rapier setting",
                "top drift (m)",
                "top lateral (m)",
                "jitter (m/s)",
                "max penetration (m)",
                "wall per step (s)",
                "wall (s)",
            ],
            &rows,
        );
    }
    md
}

/// The rows and the stack as one JSON list of objects (the stack's rows have
/// quantity drift, lateral, jitter, penetration and step_s, rapier only).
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
    for p in &c.stack {
        for (q, x, exact) in [
            ("top drift", p.drift, Some(0.0)),
            ("top lateral", p.lateral, Some(0.0)),
            ("jitter", p.jitter, Some(0.0)),
            ("max penetration", p.penetration, Some(0.0)),
            ("wall per step", p.step_s, None),
        ] {
            list.push(serde_json::json!({
                "scene": format!("stack of {}", p.boxes),
                "quantity": q,
                "rapier_setting": p.setting,
                "exact": exact,
                "pqcontact": null,
                "rapier": x,
                "pqcontact_error": null,
                "rapier_error": exact.map(|e| error(x, e)),
                "pqcontact_wall_s": null,
                "rapier_wall_s": p.wall_s,
                "pqcontact_note": NEEDS_RIGID,
                "rapier_version": c.rapier_version,
            }));
        }
    }
    serde_json::Value::Array(list)
}
