//! The rigid-body comparison page (issue 14): the table of [`crate::rigid`], one
//! error-against-wall-time chart per scene with every engine setting as a point, the
//! stack study, and what the measurements say about each engine.

use super::charts::{log_log, LogSeries};
use super::{Context, Page};
use crate::rigid::{self, Comparison, Row, StackPoint};
use pqcontact::error::Result;
use serde_json::json;

pub fn page(ctx: &Context) -> Result<Page> {
    let c = rigid::full()?;
    let mut md = header(&c)?;
    md += "## What pqcontact rigid and FE get\n\n";
    for line in pqcontact_verdict(&c)? {
        md += &format!("- {line}\n");
    }
    md += "\n## What rapier gets right and wrong\n\n";
    for line in verdict(&c) {
        md += &format!("- {line}\n");
    }
    md += "\n## What the measurements say, scene by scene\n\n";
    for line in findings(&c)? {
        md += &format!("- {line}\n");
    }
    md += "\n## Every scene, quantity and level\n\n";
    md += &rigid::markdown(&Comparison {
        stack: Vec::new(),
        pqcontact_stack: Vec::new(),
        ..c.clone()
    });
    md += "## Error against wall time\n\nOne point per engine and setting level (errors of exactly 0 cannot be drawn on a log scale and are left out; the table has them).\n\n";
    for scene in scenes(&c.rows) {
        let file = format!("rigid_{}.svg", slug(&scene));
        log_log(
            &ctx.figure(&file),
            &scene,
            "wall time (s)",
            "error",
            &series(&c.rows, &scene),
        )?;
        md += &format!("![{scene}]({file})\n\n");
    }
    md += &stack_section(&c)?;
    md += &rigid::markdown(&Comparison {
        rows: Vec::new(),
        ..c.clone()
    });
    stack_charts(ctx, &c)?;
    md += "![cost per step](rigid_stack_cost.svg)\n\n![drift](rigid_stack_drift.svg)\n\n";
    let headline = headline(&c);
    Ok(Page {
        markdown: md,
        summary: json!({
            "rapier_version": c.rapier_version,
            "rows": c.rows,
            "stack": c.stack,
            "pqcontact_stack": c.pqcontact_stack,
        }),
        headline,
    })
}

fn slug(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

fn scenes(rows: &[Row]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        if !out.contains(&r.scene) {
            out.push(r.scene.clone());
        }
    }
    out
}

/// One series per engine and quantity of `scene`: (wall time, error) per level.
fn series(rows: &[Row], scene: &str) -> Vec<LogSeries> {
    let mut out = Vec::new();
    let quantities: Vec<String> = rows
        .iter()
        .filter(|r| r.scene == scene && r.level == 0)
        .map(|r| r.quantity.clone())
        .collect();
    for q in &quantities {
        let of = |r: &&Row| r.scene == scene && &r.quantity == q;
        let pq: Vec<(f64, f64)> = rows
            .iter()
            .filter(of)
            .filter_map(|r| Some((r.pqcontact_wall_s?, r.pqcontact_error?)))
            .collect();
        let fe: Vec<(f64, f64)> = rows
            .iter()
            .filter(of)
            .filter_map(|r| Some((r.pqcontact_fe_wall_s?, r.pqcontact_fe_error?)))
            .collect();
        let rp: Vec<(f64, f64)> = rows
            .iter()
            .filter(of)
            .filter_map(|r| Some((r.rapier_wall_s?, r.rapier_error?)))
            .collect();
        for (engine, points) in [
            ("pqcontact rigid", pq),
            ("pqcontact FE", fe),
            ("rapier", rp),
        ] {
            if !points.is_empty() {
                out.push(LogSeries {
                    name: format!("{engine}: {q}"),
                    points,
                    slope: None,
                });
            }
        }
    }
    out
}

/// The stack's cost per step and |drift| against N, one series per engine and level.
fn stack_charts(ctx: &Context, c: &Comparison) -> Result<()> {
    let mut keys: Vec<(&str, String)> = Vec::new();
    let pq: Vec<StackPoint> = c.pqcontact_stack.iter().flatten().cloned().collect();
    for (engine, points) in [("pqcontact", &pq), ("rapier", &c.stack)] {
        for p in points.iter() {
            if !keys.contains(&(engine, p.setting.clone())) {
                keys.push((engine, p.setting.clone()));
            }
        }
    }
    let of = |f: &dyn Fn(&StackPoint) -> f64| -> Vec<LogSeries> {
        (keys.iter())
            .map(|(engine, s)| {
                let points = if *engine == "rapier" { &c.stack } else { &pq };
                LogSeries {
                    name: format!("{engine} {s}"),
                    points: (points.iter())
                        .filter(|p| &p.setting == s)
                        .map(|p| (p.boxes as f64, f(p)))
                        .filter(|&(_, y)| y > 0.0)
                        .collect(),
                    slope: None,
                }
            })
            .collect()
    };
    log_log(
        &ctx.figure("rigid_stack_cost.svg"),
        "stack: wall time per step",
        "boxes",
        "s per step",
        &of(&|p| p.step_s),
    )?;
    log_log(
        &ctx.figure("rigid_stack_drift.svg"),
        "stack: |top box drift| after 10 s (zero drift is not drawn)",
        "boxes",
        "m",
        &of(&|p| p.drift.abs()),
    )
}

/// The least-squares slope of log(cost per step) against log(N) over the points of
/// setting `setting` with N >= `from`, and their N range.
fn cost_slope(points: &[StackPoint], setting: &str, from: usize) -> Option<(f64, usize, usize)> {
    let xy: Vec<(f64, f64)> = (points.iter())
        .filter(|p| p.setting == setting && p.boxes >= from && p.step_s > 0.0)
        .map(|p| ((p.boxes as f64).ln(), p.step_s.ln()))
        .collect();
    if xy.len() < 2 {
        return None;
    }
    let n = xy.len() as f64;
    let (mx, my) = (
        xy.iter().map(|p| p.0).sum::<f64>() / n,
        xy.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let range = (points.iter()).filter(|p| p.setting == setting && p.boxes >= from);
    let lo = range.clone().map(|p| p.boxes).min()?;
    let hi = range.map(|p| p.boxes).max()?;
    Some((sxy / sxx, lo, hi))
}

/// The stack section's text: the two stacks, the scheme pqcontact runs and why, and
/// what the measurements say.
fn stack_section(c: &Comparison) -> Result<String> {
    let widths = rigid::pqcontact_rigid::stack_widths(*rigid::STACK_SIZES.last().expect("sizes"));
    let mut md = format!(
        "## A stack of boxes at rest\n\nrapier: N unit boxes (friction 0.5) stacked on the ground, touching, at rest, held {t} s at level 0 and level 2. pqcontact rigid: N boxes 0.1 m high (density 1000, friction 0.5) from scenes/rigid/stack.toml, 0.4 m wide at the bottom and narrowing by min(0.04, 0.2 / N) m per box (the top box of 50 is {top:.3} m wide), so that no corner rests on a corner (docs/method.md 5.13: a corner meeting a corner takes the bisector as its normal), held {t} s at the shipped step 4x coarser (level 0, dt = 4e-3) for N up to {max} and, for N up to {fine}, 4x finer (level 2, dt = 2.5e-4: 40 000 steps). Larger stacks are not run in pqcontact: the cost per step grows as N^2 to N^3 (the fit below), and the stack of 50 at level 0 takes 0.055 s a step (its first 100 steps, release build, quiet machine, 2026-12-18), about 140 s for its 10 s (docs/method.md 5.13: the contact-stabilised predictor's LCP of round-off free strains still falls back to Lemke; its one whole run, 568 s for the 10 s on a loaded machine before the block principal pivoting of docs/method.md 4.8 was safeguarded, gave the top box's drift 8.9e-16 m, jitter 2.6e-11 m/s and penetration 2.8e-15 m). Drift is the top box's height change after {t} s, jitter its RMS speed over the last second, as in rapier's runs.\n\n\
*The scheme for a resting stack.* pqcontact runs the shipped one, PQP Newmark with the contact-stabilised remedy (docs/method.md 5.13, 4.9): its contact conditions hold on displacements, so every closed corner keeps its gap at zero to round-off and the stack neither sinks nor creeps; Moreau-Jean holds them on velocities and lets a resting contact's gap drift by the round-off of h v, and PQP Newmark without a remedy chatters on lasting contact. Each box on the one below has two closed corners with friction, four contact rows on the three relative dofs, so every step is solved in the reaction form (section 5.13), restricted to the contacts that may carry force and warm-started from the previous step's basis; of the 2 + 8 (N - 1) candidate vertex contacts only the 2 N closed corners enter it.\n\n",
        t = rigid::STACK_TIME,
        top = widths.last().expect("boxes"),
        fine = rigid::PQCONTACT_FINE_STACK,
        max = rigid::PQCONTACT_STACK_MAX,
    );
    for line in stack_findings(c) {
        md += &format!("- {line}\n");
    }
    md += "\n";
    Ok(md)
}

/// Sentences on the stacks from the measurements: drift, jitter and penetration at
/// the largest N, and the cost per step against N with its fitted slope.
fn stack_findings(c: &Comparison) -> Vec<String> {
    let mut out = Vec::new();
    let n = *rigid::STACK_SIZES.last().expect("stack sizes");
    let largest = |points: &[StackPoint], s: &str| {
        (points.iter())
            .filter(|p| p.setting == s)
            .max_by_key(|p| p.boxes)
            .cloned()
    };
    let mut settings: Vec<String> = Vec::new();
    let pq: Vec<StackPoint> = c.pqcontact_stack.iter().flatten().cloned().collect();
    for p in &pq {
        if !settings.contains(&p.setting) {
            settings.push(p.setting.clone());
        }
    }
    for s in &settings {
        let Some(p) = largest(&pq, s) else {
            continue;
        };
        let slope = cost_slope(&pq, s, 5).map_or("-".into(), |(k, lo, hi)| {
            format!("{k:.2} (N = {lo} to {hi})")
        });
        out.push(format!(
            "pqcontact rigid, {s}: the stack of {} keeps its top box within {:.1e} m of its height (lateral {:.1e} m) after {} s, jitter {:.1e} m/s, penetration {:.1e} m; {:.2e} s per step ({:.2} s in all); the cost per step grows as N^k with k = {slope} (least squares in log-log).",
            p.boxes, p.drift.abs(), p.lateral.abs(), rigid::STACK_TIME, p.jitter, p.penetration, p.step_s, p.wall_s,
        ));
    }
    for s in [
        rigid::rapier_runs::SETTINGS[0].name,
        rigid::rapier_runs::SETTINGS[2].name,
    ] {
        if let Some(p) = largest(&c.stack, s).filter(|p| p.boxes == n) {
            let slope = cost_slope(&c.stack, s, 5).map_or("-".into(), |(k, lo, hi)| {
                format!("{k:.2} (N = {lo} to {hi})")
            });
            out.push(format!(
                "rapier, {s}: the stack of {n}'s top box sinks {:.3} m (lateral {:.1e} m), jitter {:.1e} m/s, penetration {:.2e} m; {:.2e} s per step ({:.2} s in all), cost per step as N^k with k = {slope}.",
                -p.drift, p.lateral.abs(), p.jitter, p.penetration, p.step_s, p.wall_s,
            ));
        }
    }
    out
}

fn row<'a>(c: &'a Comparison, scene: &str, quantity: &str, level: usize) -> Option<&'a Row> {
    c.rows
        .iter()
        .find(|r| r.scene == scene && r.quantity == quantity && r.level == level)
}

/// A relative error in percent (in scientific notation below 0.01%).
fn pct(x: Option<f64>) -> String {
    x.map_or("-".into(), |e| {
        if e != 0.0 && e.abs() < 1e-4 {
            format!("{:.1e}%", 100.0 * e)
        } else {
            format!("{:.2}%", 100.0 * e)
        }
    })
}

fn num(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| {
        if v != 0.0 && v.abs() < 1e-2 {
            format!("{v:.2e}")
        } else {
            format!("{v:.4}")
        }
    })
}

/// `f` of the row (`scene`, `quantity`) at levels 0, 1 and 2, formatted by `fmt` and
/// joined as "a, b, c".
fn at_levels(
    c: &Comparison,
    scene: &str,
    quantity: &str,
    f: &dyn Fn(&Row) -> Option<f64>,
    fmt: fn(Option<f64>) -> String,
) -> String {
    (0..3)
        .map(|l| fmt(row(c, scene, quantity, l).and_then(f)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The largest error of engine `f` over the quantities of `scene` starting with
/// `quantity`, at `level`.
fn worst_of(
    c: &Comparison,
    scene: &str,
    quantity: &str,
    level: usize,
    f: &dyn Fn(&Row) -> Option<f64>,
) -> Option<f64> {
    c.rows
        .iter()
        .filter(|r| r.scene == scene && r.quantity.starts_with(quantity) && r.level == level)
        .filter_map(f)
        .reduce(f64::max)
}

fn sci(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.1e}"))
}

/// Whether the errors `e` at levels 0, 1, 2 fall with each level, or what they do
/// (equal to round-off, 1e-6 relative, counts as not growing).
fn trend(e: [Option<f64>; 3]) -> &'static str {
    let grows = |a: f64, b: f64| b > a * (1.0 + 1e-6);
    match e {
        [Some(a), Some(b), Some(c)] if a > b && b > c => "falling with dt",
        [Some(a), Some(b), Some(c)] if !grows(a, b) && !grows(b, c) && c < a => {
            "not growing as dt falls, smaller at level 2"
        }
        [Some(_), Some(_), Some(_)] => "NOT falling monotonically with dt",
        _ => "not measured at every level",
    }
}

/// Sentences built from the measured rows, per scene, the three engines at levels 0,
/// 1 and 2.
fn findings(c: &Comparison) -> Result<Vec<String>> {
    let mut out = Vec::new();
    let rap = |r: &Row| r.rapier_error;
    let pq = |r: &Row| r.pqcontact_error;
    let fe = |r: &Row| r.pqcontact_fe_error;
    let l3 = |s: &str, q: &str, f: &dyn Fn(&Row) -> Option<f64>| at_levels(c, s, q, f, pct);
    let n3 = |s: &str, q: &str, f: &dyn Fn(&Row) -> Option<f64>| at_levels(c, s, q, f, num);
    let s = "slide to rest";
    out.push(format!(
        "Block sliding to rest (levels 0, 1, 2): stop distance off by {} (pqcontact rigid), {} (pqcontact FE), {} (rapier); stop time off by {} (rigid), {} (FE), {} (rapier).",
        l3(s, "stop distance", &pq),
        l3(s, "stop distance", &fe),
        l3(s, "stop distance", &rap),
        l3(s, "stop time", &pq),
        l3(s, "stop time", &fe),
        l3(s, "stop time", &rap),
    ));
    let s = "incline";
    let exact = num(row(c, s, "threshold angle (deg)", 0).and_then(|r| r.exact));
    out.push(format!(
        "Incline (exact threshold {exact} deg): pqcontact rigid finds {} deg, creeping at {} m/s 2 deg below it; pqcontact FE {} deg, {} m/s (its block's elastic vibration after the weight ramp: its contacts stick); rapier {} deg, {} m/s. The acceleration 5 deg above is off by {} (rigid), {} (FE), {} (rapier).",
        n3(s, "threshold angle (deg)", &|r| r.pqcontact),
        n3(s, "creep speed 2 deg below (m/s)", &|r| r.pqcontact),
        n3(s, "threshold angle (deg)", &|r| r.pqcontact_fe),
        n3(s, "creep speed 2 deg below (m/s)", &|r| r.pqcontact_fe),
        n3(s, "threshold angle (deg)", &|r| r.rapier),
        n3(s, "creep speed 2 deg below (m/s)", &|r| r.rapier),
        l3(s, "acceleration 5 deg above", &pq),
        l3(s, "acceleration 5 deg above", &fe),
        l3(s, "acceleration 5 deg above", &rap),
    ));
    let s = "bounce";
    let apex = |l: usize, f: &dyn Fn(&Row) -> Option<f64>| pct(worst_of(c, s, "apex", l, f));
    out.push(format!(
        "Bouncing disc (e = 0.8, exact apex ratio e^2 = 0.64): the largest error of the first three apex ratios is {}, {}, {} in pqcontact rigid (Moreau-Jean) and {}, {}, {} in rapier; the end of the bouncing is off by {} and {}; the largest penetration is {} and {} m.",
        apex(0, &pq),
        apex(1, &pq),
        apex(2, &pq),
        apex(0, &rap),
        apex(1, &rap),
        apex(2, &rap),
        l3(s, "bouncing ends", &pq),
        l3(s, "bouncing ends", &rap),
        n3(s, "max penetration", &|r| r.pqcontact),
        n3(s, "max penetration", &|r| r.rapier),
    ));
    let s = "two discs";
    let v = |l: usize, f: &dyn Fn(&Row) -> Option<f64>| sci(worst_of(c, s, "velocity", l, f));
    out.push(format!(
        "Two discs (e = 0.6): the post-impact velocities are off by at most {}, {}, {} (relative) in pqcontact rigid (Moreau-Jean) and {}, {}, {} in rapier; momentum by {} and {}, the energy lost by {} and {}.",
        v(0, &pq),
        v(1, &pq),
        v(2, &pq),
        v(0, &rap),
        v(1, &rap),
        v(2, &rap),
        at_levels(c, s, "momentum after", &pq, sci),
        at_levels(c, s, "momentum after", &rap, sci),
        at_levels(c, s, "energy lost", &pq, sci),
        at_levels(c, s, "energy lost", &rap, sci),
    ));
    for b in &rigid::problems::TILTS {
        let s = rigid::problems::tilt_name(b);
        let x = num(row(c, &s, "first motion angle (deg)", 0).and_then(|r| r.exact));
        let xo = num(row(c, &s, "outcome (0 slide, 1 tip)", 0).and_then(|r| r.exact));
        out.push(format!(
            "Tilting box, w/H = 0.5, mu = {}: exact outcome {xo} (0 slide, 1 tip) at {x} deg; pqcontact rigid gives {} at {} deg, its pivot pre-slipping {} m at 0.9 of the threshold; pqcontact FE gives {} at {} deg, pre-slipping {} m; rapier gives {} at {} deg, pre-slipping {} m.",
            b.mu,
            n3(&s, "outcome (0 slide, 1 tip)", &|r| r.pqcontact),
            n3(&s, "first motion angle (deg)", &|r| r.pqcontact),
            n3(&s, "pivot pre-slip at 0.9 threshold (m)", &|r| r.pqcontact),
            n3(&s, "outcome (0 slide, 1 tip)", &|r| r.pqcontact_fe),
            n3(&s, "first motion angle (deg)", &|r| r.pqcontact_fe),
            n3(&s, "pivot pre-slip at 0.9 threshold (m)", &|r| r.pqcontact_fe),
            n3(&s, "outcome (0 slide, 1 tip)", &|r| r.rapier),
            n3(&s, "first motion angle (deg)", &|r| r.rapier),
            n3(&s, "pivot pre-slip at 0.9 threshold (m)", &|r| r.rapier),
        ));
    }
    let elements = rigid::pqcontact_rigid::bar_levels()?;
    for &ratio in &rigid::problems::BAR_RATIOS {
        let s = rigid::problems::bar_name(ratio);
        let x = row(c, &s, "contact duration", 0).and_then(|r| r.exact);
        let steps: Vec<String> = (0..3)
            .map(|l| {
                let d = row(c, &s, "contact duration", l).and_then(|r| r.pqcontact);
                let dt = 1.0 / elements[l] as f64;
                d.zip(x)
                    .map_or("-".into(), |(d, x)| format!("{:+.1}", (d - x) / dt))
            })
            .collect();
        let rms =
            |l: usize| row(c, &s, "force history RMS error / peak", l).and_then(|r| r.pqcontact);
        out.push(format!(
            "Rigid box striking the fixed-end FE bar, M/m = {ratio} ({} elements, dt = h): exact contact duration {}; pqcontact rigid's is {} ({} steps of dt off), the mass's velocity after off by {}, the force history's RMS error {} of the peak ({}). rapier has no elastic bar.",
            elements.map(|n| n.to_string()).join(", "),
            num(x),
            n3(&s, "contact duration", &|r| r.pqcontact),
            steps.join(", "),
            l3(&s, "mass velocity after", &pq),
            n3(&s, "force history RMS error / peak", &|r| r.pqcontact),
            trend([rms(0), rms(1), rms(2)]),
        ));
    }
    Ok(out)
}

/// The largest rapier error of `quantity` (over the scenes whose name starts with
/// `scene`) at `level`.
fn worst(c: &Comparison, scene: &str, quantity: &str, level: usize) -> Option<f64> {
    c.rows
        .iter()
        .filter(|r| {
            r.scene.starts_with(scene) && r.quantity.starts_with(quantity) && r.level == level
        })
        .filter_map(|r| r.rapier_error)
        .reduce(f64::max)
}

/// What rapier gets right and wrong at default (level 0) and tuned (level 2)
/// settings, and the cost, in sentences built from the measurements.
fn verdict(c: &Comparison) -> Vec<String> {
    let w = |s: &str, q: &str, l: usize| worst(c, s, q, l);
    let discs = |l: usize| {
        ["velocity", "momentum", "energy"]
            .iter()
            .filter_map(|q| w("two discs", q, l))
            .reduce(f64::max)
    };
    let outcomes_right = |l: usize| w("tilting box", "outcome", l) == Some(0.0);
    let mut out = vec![
        format!(
            "Right at every setting: the two-disc impact (velocities, momentum and energy loss to {} relative at default, {} at level 2: a single impact's Newton restitution is exact to round-off); the incline's stick threshold (error {} deg at default) with no creep below it ({} m/s); the tip/slide outcome of the tilting box ({}), its first motion within {} (default) and {} (level 2) of the exact angle.",
            sci(discs(0)),
            sci(discs(2)),
            sci(row(c, "incline", "threshold angle (deg)", 0).and_then(|r| r.rapier.zip(r.exact)).map(|(a, b)| (a - b).abs())),
            sci(w("incline", "creep", 0)),
            if outcomes_right(0) && outcomes_right(2) { "right at both levels" } else { "WRONG at some level: see the table" },
            pct(w("tilting box", "first motion", 0)),
            pct(w("tilting box", "first motion", 2)),
        ),
        format!(
            "Converging with dt: sliding to rest (stop distance error {} at default, {} at level 1, {} at level 2) and the acceleration on the slope ({}, {}, {}).",
            pct(w("slide to rest", "stop distance", 0)),
            pct(w("slide to rest", "stop distance", 1)),
            pct(w("slide to rest", "stop distance", 2)),
            pct(w("incline", "acceleration", 0)),
            pct(w("incline", "acceleration", 1)),
            pct(w("incline", "acceleration", 2)),
        ),
        format!(
            "Wrong at default, better tuned: restitution. The apex ratios fall short of e^2 by up to {} at default ({} at level 2), the disc loses more energy per bounce than Newton's law allows, and its bouncing ends {} early ({} at level 2); it sinks {} m into the ground at the first impact ({} m at level 2).",
            pct(w("bounce", "apex", 0)),
            pct(w("bounce", "apex", 2)),
            pct(w("bounce", "bouncing ends", 0)),
            pct(w("bounce", "bouncing ends", 2)),
            sci(w("bounce", "max penetration", 0)),
            sci(w("bounce", "max penetration", 2)),
        ),
        format!(
            "Wrong at every setting, by design: contacts are soft constraints (by default 30 Hz between bodies and 60 Hz against fixed ones, damping ratio 10: a property of the contact, not of dt or substeps). A resting block sinks {} m, a box on a tilting plane creeps {} m along it at 0.9 of its threshold before it slides or tips, and tuning barely changes this ({} m and {} m at level 2).",
            sci(w("slide to rest", "max penetration", 0)),
            sci(w("tilting box", "pivot pre-slip", 0)),
            sci(w("slide to rest", "max penetration", 2)),
            sci(w("tilting box", "pivot pre-slip", 2)),
        ),
    ];
    let n = *rigid::STACK_SIZES.last().expect("stack sizes");
    let at = |s: &str| c.stack.iter().find(|p| p.boxes == n && p.setting == s);
    if let (Some(a), Some(b)) = (
        at(rigid::rapier_runs::SETTINGS[0].name),
        at(rigid::rapier_runs::SETTINGS[2].name),
    ) {
        out.push(format!(
            "The stack of {n}: the top box sinks {:.3} m at default and {:.3} m at level 2 (the soft contacts compress under the weight above them, up to {:.2e} m each), while staying upright (lateral drift {:.1e} m) and quiet (jitter {:.1e} m/s).",
            -a.drift, -b.drift, a.penetration.max(b.penetration), a.lateral.abs().max(b.lateral.abs()), a.jitter.max(b.jitter)
        ));
        out.push(format!(
            "Cost: {:.1e} s per step for {n} boxes at default and {:.1e} s at level 2, so 10 s of the stack take {:.2} s and {:.2} s; all the single-body scenes together take {} s at default and {} s at level 2.",
            a.step_s, b.step_s, a.wall_s, b.wall_s,
            format_args!("{:.3}", level_wall(c, 0, &[], &|r| r.rapier_wall_s)),
            format_args!("{:.3}", level_wall(c, 2, &[], &|r| r.rapier_wall_s))
        ));
    }
    out
}

/// An engine's (`f`: its wall time in a row) wall time over every scene at `level`,
/// the scenes `only` names or all with `only` empty.
fn level_wall(c: &Comparison, level: usize, only: &[&str], f: &dyn Fn(&Row) -> Option<f64>) -> f64 {
    c.rows
        .iter()
        .filter(|r| r.level == level && r.quantity == "max penetration")
        .filter(|r| only.is_empty() || only.contains(&r.scene.as_str()))
        .filter_map(f)
        .sum()
}

/// The page's opening: what each engine runs, at which levels, and how each
/// quantity is measured.
fn header(c: &Comparison) -> Result<String> {
    use rigid::pqcontact_rigid::{bar_levels, level_dts};
    let dts = |name: &str| -> Result<String> {
        Ok(level_dts(name)?.map(|d| format!("{d:e}")).join(", "))
    };
    Ok(format!(
        "Three engines against the exact solutions of verification/src/exact/rigid.rs.\n\n\
**pqcontact rigid**: pqcontact's rigid bodies (docs/method.md 5.13) under the scene's `gravity`, each problem built from its shipped scene in scenes/rigid/ (`pqcontact run scenes/rigid/<name>.toml` reruns it) with only what a level changes edited: the time step, the end time and the history at every step; for the incline also the plane's slope and the block's position on it, for the bar the elements and the mass. Each problem runs with the scheme section 5.13 recommends, the shipped one: PQP Newmark with the contact-stabilised remedy for lasting contact (slide and incline; the block is a disc whose rotation is held: one contact point, a block that cannot tip), Moreau-Jean with Newton's impact law for the rigid impacts (bounce, e = 0.8; two discs, e = 0.6), and for the rigid box striking the elastic bar (a plane-strain Q4 column with consistent mass, nu = 0 on lateral rollers: the 1-D bar, dt = h) PQP Newmark with mass redistribution on the bar's contact nodes. Its levels are the shipped time step 4x coarser (0), as shipped (1) and 4x finer (2): dt = {} for the slide, the incline and the two discs, {} for the bounce; {} bar elements. The bar is struck at v0 = 0.01 (1% strain) and its forces and velocities are given per unit impact speed (the problem is linear in v0).\n\n\
**pqcontact FE**: where it fits (the slide, the incline and the tilting box), the stiff elastic FE body in the rigid one's place: a plane-strain Q4 block of one element (E = 1e6, mass 1; 1 x 0.5 for the slide and the incline, w x H = 1 x 2 for the tilting box), its weight as nodal loads, on level rigid ground with Coulomb friction at its two bottom nodes, PQP Newmark with mass redistribution, at dt = {:?} (levels 0-2). On the incline and the tilting plane the weight is turned (the plane stays level, as in rapier) and ramped in over 0.1 s (with the weight applied at once the elastic block vibrates, its contact force swinging about the weight, and on the incline it slipped 0.125 deg below the threshold at dt = 2.5e-3 and 6.25e-4); the rigid body's and rapier's weight acts at once. The FE box tips if it turned 0.02 rad ((u_y uphill - u_y pivot) / w) before its downhill bottom node slid 1 cm, as rapier's is judged.\n\n\
**rapier**: rapier2d-f64 {} at its default integration parameters (level 0: dt = 1/60, `num_solver_iterations` = 4, which rapier 0.36 runs as 4 substeps) and tuned ones (level 1: dt = 1/240, 8 substeps; level 2: dt = 1/960, 16 substeps), sleeping off.\n\n\
The tilting box in pqcontact rigid is scenes/rigid/tilting_box.toml (contact-stabilised PQP Newmark) with the box, the friction and the load edited: w x H = 1 x 2, mass 1, the weight m g and a horizontal push m g tan(0.02 t) on level ground (the tilted plane's resultant in its frame, larger by 1 / cos(theta), which moves neither threshold), at the shipped dt = 1e-3 4x coarser, as shipped and 4x finer. Its two corners give four dependent contact rows, solved in the reaction form (section 5.13).\n\n\
Measurement. Errors are relative, absolute where the exact value is 0 (creep, penetration, the tip/slide outcome coded 0 slide, 1 tip). The sliding block's stop is, in pqcontact rigid, the end of the last step that moved it (after it the position stays put to 1e-13 m; contact-stabilised Newmark leaves an alternating velocity), in pqcontact FE and rapier the first step with v_x <= 1e-3 v0 (the FE block's distance at that step: after it the elastic block rattles on its massless contact nodes and walks by millimetres as round-off decides; rapier's at the end, 1.5 stop times). The incline's threshold is found on a 0.25 deg sweep centred on atan(mu) (an exact engine finds it exactly); a block slides if it moved more than 1 cm in 2 s; the creep is the mean speed over the last of 3 s, 2 deg below the threshold; the acceleration 5 deg above it is 2 d / t^2 from the distance d in t = 1 s (FE: corrected for its ramp). An apex is a step higher than the one before and not lower than the one after. The bouncing ends after the last step with |v_y| >= 1e-3 of the first impact speed (exactly: at the impact whose rebound falls below it). The mass on the bar's contact duration is the last step that carries force (above 1e-12 of the exact peak: a smaller one is round-off), its force history error the RMS over the steps of the exact contact, relative to the exact peak. The tilting plane is a turned gravity vector at 0.02 rad/s (quasi-static); a box's first motion is when its downhill corner slides at 1e-4 m/s or it turns at 1e-3 rad/s (an exact box is 0.035 deg late by that rule when it slides, 0.14 deg when it tips: past the threshold it turns as phi' = r (cosh(w s) - 1), r the tilt rate, w^2 = m g |r_p| / I_p about the pivot). Wall times are one run each (release build, shared machine), the stepper's build included.\n\n",
        dts("slide_to_rest")?,
        dts("bounce")?,
        bar_levels()?.map(|n| n.to_string()).join(", "),
        rigid::BLOCK_DTS,
        c.rapier_version,
    ))
}

/// What pqcontact rigid and FE get, from the measured rows, against the issue's
/// acceptance figures.
fn pqcontact_verdict(c: &Comparison) -> Result<Vec<String>> {
    let pq = |r: &Row| r.pqcontact_error;
    let fe = |r: &Row| r.pqcontact_fe_error;
    let w = |s: &str, q: &str, l: usize, f: &dyn Fn(&Row) -> Option<f64>| worst_of(c, s, q, l, f);
    let three =
        |s: &str, q: &str, f: &dyn Fn(&Row) -> Option<f64>| [0, 1, 2].map(|l| w(s, q, l, f));
    let worst3 = |e: [Option<f64>; 3]| e.into_iter().flatten().reduce(f64::max);
    let stop_d = three("slide to rest", "stop distance", &pq);
    let stop_t = three("slide to rest", "stop time", &pq);
    let apex = three("bounce", "apex", &pq);
    let discs = three("two discs", "velocity", &pq);
    let th = three("incline", "threshold", &pq);
    let creep = three("incline", "creep", &pq);
    let rigid_scenes = ["slide to rest", "incline", "bounce", "two discs"];
    let wall = |l: usize, f: &dyn Fn(&Row) -> Option<f64>| level_wall(c, l, &rigid_scenes, f);
    let fe_scenes = [
        "slide to rest",
        "incline",
        "tilting box mu = 0.3",
        "tilting box mu = 0.8",
    ];
    let fe_wall = |l: usize, f: &dyn Fn(&Row) -> Option<f64>| level_wall(c, l, &fe_scenes, f);
    let rp_wall = |r: &Row| r.rapier_wall_s;
    let elements = rigid::pqcontact_rigid::bar_levels()?;
    let (mut within, mut runs, mut misses) = (0, 0, Vec::new());
    let mut rms = Vec::new();
    for &ratio in &rigid::problems::BAR_RATIOS {
        let s = rigid::problems::bar_name(ratio);
        for (l, n) in elements.iter().enumerate() {
            let Some(r) = row(c, &s, "contact duration", l) else {
                continue;
            };
            if let (Some(d), Some(x)) = (r.pqcontact, r.exact) {
                let steps = (d - x) * *n as f64;
                runs += 1;
                if steps.abs() <= 2.0 + 1e-9 {
                    within += 1;
                } else {
                    misses.push(format!("M/m = {ratio} at {n} elements, {steps:+.1} dt"));
                }
            }
        }
        let e = [0, 1, 2]
            .map(|l| row(c, &s, "force history RMS error / peak", l).and_then(|r| r.pqcontact));
        rms.push(format!(
            "{} for M/m = {ratio} ({})",
            e.map(num).join(", "),
            trend(e)
        ));
    }
    let missed = if misses.is_empty() {
        String::new()
    } else {
        format!(
            "; not within 2 dt: {} (there the bar's dispersed front, reflected from the fixed end, swings the force through zero before the release)",
            misses.join(", ")
        )
    };
    Ok(vec![
        format!(
            "Sliding to rest (issue: within 1% and converging in dt): the rigid block's stop distance is off by {} at levels 0, 1, 2 ({}), its stop time by {} ({}); it sticks in the step where the slip would reverse, so the time is within a step and the distance within that step's arc. The stiff FE block's stop distance is off by {} (pqcontact FE's levels: dt = 1e-2, 2.5e-3, 6.25e-4).",
            stop_d.map(pct).join(", "),
            trend(stop_d),
            stop_t.map(pct).join(", "),
            trend(stop_t),
            three("slide to rest", "stop distance", &fe).map(pct).join(", "),
        ),
        format!(
            "Incline (issue: the threshold exact to the sweep's resolution, no creep below it): the rigid block's threshold error is {} deg at levels 0, 1, 2 (the sweep's resolution is 0.25 deg: an error of 0 is the exact threshold found), its creep 2 deg below {} m/s (the tests also ask |v| < 1e-12 at every step, 0.125 deg and 2 deg below), its acceleration 5 deg above off by {}. The FE block finds the same threshold ({} deg) but moves at {} m/s below it: its elastic vibration, not slip.",
            th.map(|e| e.map_or("-".into(), |e| format!("{e:.1e}"))).join(", "),
            creep.map(sci).join(", "),
            three("incline", "acceleration", &pq).map(pct).join(", "),
            three("incline", "threshold", &fe).map(sci).join(", "),
            three("incline", "creep", &fe).map(sci).join(", "),
        ),
        format!(
            "Impacts (issue: apex ratios within 1% of e^2 with Moreau-Jean, two-disc velocities to 1e-10): Moreau-Jean's apex ratios are off by at most {} at levels 0, 1, 2 (worst {}), the bouncing's end by {}; the two discs' post-impact velocities by at most {} (relative): Newton's law is solved exactly in the step of the impact, at any dt. Its impulses act on velocities, so a body closing within a step overshoots the contact: the disc penetrates {} m, the discs {} m ({}).",
            apex.map(pct).join(", "),
            pct(worst3(apex)),
            three("bounce", "bouncing ends", &pq).map(pct).join(", "),
            discs.map(sci).join(", "),
            three("bounce", "max penetration", &|r| r.pqcontact).map(sci).join(", "),
            three("two discs", "max penetration", &|r| r.pqcontact).map(sci).join(", "),
            trend(three("bounce", "max penetration", &|r| r.pqcontact)),
        ),
        format!(
            "Rigid box striking the FE bar (issue: contact duration within 2 dt, the force history converging): the duration is within 2 dt in {within} of {runs} runs ({} elements, dt = h){missed}. The force history's RMS error relative to the exact peak is {}.",
            elements.map(|n| n.to_string()).join(", "),
            rms.join("; "),
        ),
        format!(
            "Tilting box (the tip/slide outcome by mu against w/H, on both sides): pqcontact rigid's outcome is right in {} of {} runs, its first motion {} deg from the exact angle at worst; the stiff FE block's outcome is right in {} of {} runs, its first motion {} deg off at worst (an exact box is 0.035 deg late sliding and 0.14 deg late tipping by the first-motion rule).",
            c.rows.iter().filter(|r| r.quantity.starts_with("outcome") && r.pqcontact_error == Some(0.0)).count(),
            c.rows.iter().filter(|r| r.quantity.starts_with("outcome") && r.pqcontact.is_some()).count(),
            num(c.rows.iter().filter(|r| r.quantity.starts_with("first motion")).filter_map(|r| Some((r.pqcontact? - r.exact?).abs())).reduce(f64::max)),
            c.rows.iter().filter(|r| r.quantity.starts_with("outcome") && r.pqcontact_fe_error == Some(0.0)).count(),
            c.rows.iter().filter(|r| r.quantity.starts_with("outcome") && r.pqcontact_fe.is_some()).count(),
            num(c.rows.iter().filter(|r| r.quantity.starts_with("first motion")).filter_map(|r| Some((r.pqcontact_fe? - r.exact?).abs())).reduce(f64::max)),
        ),
        format!(
            "Side by side with rapier at level 0: the bounce's apex ratios within {} of e^2 in pqcontact rigid ({:.3} s) against rapier's {} at default ({:.3} s); the sliding block's stop distance within {} ({:.3} s) against {} ({:.3} s); the resting block's penetration {} m against {} m, and the incline's creep {} m/s against {} m/s.",
            pct(w("bounce", "apex", 0, &pq)),
            row(c, "bounce", "max penetration", 0).and_then(|r| r.pqcontact_wall_s).unwrap_or(f64::NAN),
            pct(w("bounce", "apex", 0, &|r| r.rapier_error)),
            row(c, "bounce", "max penetration", 0).and_then(|r| r.rapier_wall_s).unwrap_or(f64::NAN),
            pct(w("slide to rest", "stop distance", 0, &pq)),
            row(c, "slide to rest", "max penetration", 0).and_then(|r| r.pqcontact_wall_s).unwrap_or(f64::NAN),
            pct(w("slide to rest", "stop distance", 0, &|r| r.rapier_error)),
            row(c, "slide to rest", "max penetration", 0).and_then(|r| r.rapier_wall_s).unwrap_or(f64::NAN),
            sci(w("slide to rest", "max penetration", 0, &|r| r.pqcontact)),
            sci(w("slide to rest", "max penetration", 0, &|r| r.rapier)),
            sci(w("incline", "creep", 0, &|r| r.pqcontact)),
            sci(w("incline", "creep", 0, &|r| r.rapier)),
        ),
        format!(
            "Cost: pqcontact rigid takes {:.3} s, {:.3} s and {:.3} s for the slide, incline, bounce and two discs at levels 0, 1, 2 (rapier {:.3} s, {:.3} s, {:.3} s); the FE block's slide, incline and tilting boxes take {:.3} s, {:.3} s, {:.3} s (rapier {:.3} s, {:.3} s, {:.3} s).",
            wall(0, &|r| r.pqcontact_wall_s),
            wall(1, &|r| r.pqcontact_wall_s),
            wall(2, &|r| r.pqcontact_wall_s),
            wall(0, &rp_wall),
            wall(1, &rp_wall),
            wall(2, &rp_wall),
            fe_wall(0, &|r| r.pqcontact_fe_wall_s),
            fe_wall(1, &|r| r.pqcontact_fe_wall_s),
            fe_wall(2, &|r| r.pqcontact_fe_wall_s),
            fe_wall(0, &rp_wall),
            fe_wall(1, &rp_wall),
            fe_wall(2, &rp_wall),
        ),
    ])
}

fn headline(c: &Comparison) -> Vec<String> {
    let r = |s: &str, q: &str, l: usize| pct(row(c, s, q, l).and_then(|r| r.rapier_error));
    let p = |s: &str, q: &str, l: usize| pct(worst_of(c, s, q, l, &|r| r.pqcontact_error));
    vec![
        format!(
            "pqcontact rigid: stop distance error {} (level 0) / {} (level 2); apex ratios within {} / {} of e^2 (Moreau-Jean); two-disc velocities to {}",
            p("slide to rest", "stop distance", 0),
            p("slide to rest", "stop distance", 2),
            p("bounce", "apex", 0),
            p("bounce", "apex", 2),
            sci(worst_of(c, "two discs", "velocity", 0, &|r| r.pqcontact_error)),
        ),
        format!(
            "pqcontact FE (stiff Q4 block): stop distance error {} at dt = 1e-2, {} at 6.25e-4",
            pct(row(c, "slide to rest", "stop distance", 0).and_then(|r| r.pqcontact_fe_error)),
            pct(row(c, "slide to rest", "stop distance", 2).and_then(|r| r.pqcontact_fe_error))
        ),
        format!(
            "rapier {}: stop distance error {} (default) / {} (dt/16, 16 substeps); first apex ratio error {} / {}",
            c.rapier_version,
            r("slide to rest", "stop distance", 0),
            r("slide to rest", "stop distance", 2),
            r("bounce", "apex ratio h1/h0", 0),
            r("bounce", "apex ratio h1/h0", 2)
        ),
    ]
}
