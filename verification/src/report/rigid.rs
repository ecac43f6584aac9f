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
    let mut md = format!(
        "rapier2d-f64 {} against the exact solutions of verification/src/exact/rigid.rs, at rapier's default integration parameters (level 0: dt = 1/60, `num_solver_iterations` = 4, which rapier 0.36 runs as 4 substeps) and tuned ones (level 1: dt = 1/240, 8 substeps; level 2: dt = 1/960, 16 substeps), sleeping off. pqcontact runs, where it can model a problem today, on deformable bodies: a plane-strain Q4 block (E = 1e6, mass 1, its weight as nodal loads: the scene format has no gravity) on a rigid surface with Coulomb friction at dt = {:?} (levels 0-2), and the rigid mass as a point mass striking a fixed-end FE bar ({:?} elements, dt = h). Rigid bodies in pqcontact are issue 14 item 1: its column says so where they are needed. Errors are relative, absolute where the exact value is 0 (creep, penetration, the tip/slide outcome coded 0 slide, 1 tip). The incline's threshold is found on a 0.25 deg sweep centred on atan(mu) (an exact engine finds it exactly); a block slides if it moved more than 1 cm in 2 s. The tilting plane is a turned gravity vector at 0.02 rad/s (quasi-static); a box's first motion is when its downhill corner slides at 1e-4 m/s or it turns at 1e-3 rad/s (an exact sliding box is 0.035 deg late by that rule). The bouncing ends after the last step with |v_y| >= 1e-3 of the first impact speed (exactly: at the impact whose rebound falls below it). pqcontact's incline ramps the weight in over 0.1 s (with the weight applied at once the elastic block vibrates, its contact force swinging about the weight, and it slipped 0.125 deg below the threshold at dt = 2.5e-3 and 6.25e-4); rapier's is applied at once. Wall times are one run each (release build, shared machine).\n\n",
        c.rapier_version,
        rigid::BLOCK_DTS,
        rigid::BAR_ELEMENTS
    );
    md += "## What rapier gets right and wrong\n\n";
    for line in verdict(&c) {
        md += &format!("- {line}\n");
    }
    md += "\n## What the measurements say, scene by scene\n\n";
    for line in findings(&c) {
        md += &format!("- {line}\n");
    }
    md += "\n## Every scene, quantity and level\n\n";
    md += &rigid::markdown(&Comparison {
        stack: Vec::new(),
        ..c.clone()
    });
    md += "## Error against wall time\n\nOne point per setting level (errors of exactly 0 cannot be drawn on a log scale and are left out; the table has them).\n\n";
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
    md += &format!(
        "## A stack of boxes at rest\n\nN unit boxes (friction 0.5) stacked on the ground, touching, at rest, held {} s in rapier at level 0 and level 2; drift is the top box's height change, jitter its RMS speed over the last second. pqcontact: {}.\n\n",
        rigid::STACK_TIME,
        rigid::NEEDS_RIGID
    );
    md += &rigid::markdown(&Comparison {
        rows: Vec::new(),
        ..c.clone()
    });
    stack_charts(ctx, &c.stack)?;
    md += "![cost per step](rigid_stack_cost.svg)\n\n![drift](rigid_stack_drift.svg)\n\n";
    let headline = headline(&c);
    Ok(Page {
        markdown: md,
        summary: json!({ "rapier_version": c.rapier_version, "rows": c.rows, "stack": c.stack }),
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
        let rp: Vec<(f64, f64)> = rows
            .iter()
            .filter(of)
            .filter_map(|r| Some((r.rapier_wall_s?, r.rapier_error?)))
            .collect();
        for (engine, points) in [("pqcontact", pq), ("rapier", rp)] {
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

fn stack_charts(ctx: &Context, stack: &[StackPoint]) -> Result<()> {
    let mut settings: Vec<String> = Vec::new();
    for p in stack {
        if !settings.contains(&p.setting) {
            settings.push(p.setting.clone());
        }
    }
    let of = |f: &dyn Fn(&StackPoint) -> f64| -> Vec<LogSeries> {
        settings
            .iter()
            .map(|s| LogSeries {
                name: format!("rapier {s}"),
                points: stack
                    .iter()
                    .filter(|p| &p.setting == s)
                    .map(|p| (p.boxes as f64, f(p)))
                    .collect(),
                slope: None,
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
        "stack: |top box drift| after 10 s",
        "boxes",
        "m",
        &of(&|p| p.drift.abs()),
    )
}

fn row<'a>(c: &'a Comparison, scene: &str, quantity: &str, level: usize) -> Option<&'a Row> {
    c.rows
        .iter()
        .find(|r| r.scene == scene && r.quantity == quantity && r.level == level)
}

fn pct(x: Option<f64>) -> String {
    x.map_or("-".into(), |e| format!("{:.2}%", 100.0 * e))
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

/// Sentences built from the measured rows, per scene: rapier at level 0 and 2, and
/// pqcontact where it ran.
fn findings(c: &Comparison) -> Vec<String> {
    let mut out = Vec::new();
    let both = |scene: &str, q: &str, f: &dyn Fn(&Row) -> Option<f64>| -> (String, String) {
        (
            num(row(c, scene, q, 0).and_then(f)),
            num(row(c, scene, q, 2).and_then(f)),
        )
    };
    let e = |scene: &str, q: &str, f: &dyn Fn(&Row) -> Option<f64>| -> (String, String) {
        (
            pct(row(c, scene, q, 0).and_then(f)),
            pct(row(c, scene, q, 2).and_then(f)),
        )
    };
    let rap = |r: &Row| r.rapier_error;
    let pq = |r: &Row| r.pqcontact_error;
    let (a, b) = e("slide to rest", "stop distance", &rap);
    let (pa, pb) = e("slide to rest", "stop distance", &pq);
    out.push(format!("Block sliding to rest: rapier's stop distance is off by {a} at default settings and {b} at level 2; pqcontact's (stiff Q4 block) by {pa} at dt = 1e-2 and {pb} at dt = 6.25e-4."));
    let (a, b) = both("incline", "threshold angle (deg)", &|r| r.rapier);
    let (pa, pb) = both("incline", "threshold angle (deg)", &|r| r.pqcontact);
    let (ca, cb) = both("incline", "creep speed 2 deg below (m/s)", &|r| r.rapier);
    let (qa, qb) = both("incline", "creep speed 2 deg below (m/s)", &|r| r.pqcontact);
    let exact = num(row(c, "incline", "threshold angle (deg)", 0).and_then(|r| r.exact));
    out.push(format!("Incline (exact threshold {exact} deg): rapier finds {a} deg (default) and {b} deg (level 2), creeping at {ca} and {cb} m/s 2 deg below it; pqcontact finds {pa} and {pb} deg, with a mean speed over the last second of {qa} and {qb} m/s (its block's elastic vibration, not creep: its contacts stick)."));
    let (a, b) = both("bounce", "apex ratio h1/h0", &|r| r.rapier);
    let (a3, b3) = both("bounce", "apex ratio h3/h2", &|r| r.rapier);
    let (ta, tb) = e("bounce", "bouncing ends", &rap);
    out.push(format!("Bouncing disc (e = 0.8, exact apex ratio 0.64): rapier's first apex ratio is {a} at default and {b} at level 2, the third {a3} and {b3}; the end of the bouncing is off by {ta} and {tb}. pqcontact: {}.", rigid::NEEDS_RIGID));
    let (a, b) = e("two discs", "velocity after, disc 1", &rap);
    let (ma, mb) = e("two discs", "momentum after", &rap);
    let (ea, eb) = e("two discs", "energy lost", &rap);
    out.push(format!("Two discs (e = 0.6): rapier's post-impact velocity of disc 1 is off by {a} (default) and {b} (level 2), momentum by {ma} and {mb}, the energy lost by {ea} and {eb}."));
    for b in &rigid::problems::TILTS {
        let s = rigid::problems::tilt_name(b);
        let (oa, ob) = both(&s, "outcome (0 slide, 1 tip)", &|r| r.rapier);
        let (aa, ab) = both(&s, "first motion angle (deg)", &|r| r.rapier);
        let x = num(row(c, &s, "first motion angle (deg)", 0).and_then(|r| r.exact));
        let xo = num(row(c, &s, "outcome (0 slide, 1 tip)", 0).and_then(|r| r.exact));
        out.push(format!("Tilting box, w/H = 0.5, mu = {}: exact outcome {xo} (0 slide, 1 tip) at {x} deg; rapier gives {oa} at {aa} deg (default) and {ob} at {ab} deg (level 2).", b.mu));
    }
    for &ratio in &rigid::problems::BAR_RATIOS {
        let s = rigid::problems::bar_name(ratio);
        let (da, db) = both(&s, "contact duration", &|r| r.pqcontact);
        let (va, vb) = e(&s, "mass velocity after", &pq);
        let (fa, fb) = both(&s, "force history RMS error / peak", &|r| r.pqcontact);
        let x = num(row(c, &s, "contact duration", 0).and_then(|r| r.exact));
        out.push(format!("Rigid mass on a fixed-end bar, M/m = {ratio}: exact contact duration {x}; pqcontact gives {da} ({} elements) and {db} ({} elements), the mass's velocity after off by {va} and {vb}, the force history's RMS error {fa} and {fb} of the peak. rapier has no elastic bar.", rigid::BAR_ELEMENTS[0], rigid::BAR_ELEMENTS[2]));
    }
    let cost = |s: &str, n: usize| {
        c.stack
            .iter()
            .find(|p| p.boxes == n && p.setting == s)
            .map(|p| (p.step_s, p.drift, p.jitter))
    };
    let n = *rigid::STACK_SIZES.last().expect("stack sizes");
    for s in [
        rigid::rapier_runs::SETTINGS[0].name,
        rigid::rapier_runs::SETTINGS[2].name,
    ] {
        if let Some((step, drift, jitter)) = cost(s, n) {
            out.push(format!("Stack of {n} boxes, rapier {s}: {step:.2e} s per step, top box drift {drift:.2e} m and jitter {jitter:.2e} m/s after {} s.", rigid::STACK_TIME));
        }
    }
    out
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
    let sci = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.1e}"));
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
            format_args!("{:.3}", level_wall(c, 0)), format_args!("{:.3}", level_wall(c, 2))
        ));
    }
    out
}

/// rapier's wall time over every scene at `level`.
fn level_wall(c: &Comparison, level: usize) -> f64 {
    c.rows
        .iter()
        .filter(|r| r.level == level && r.quantity == "max penetration")
        .filter_map(|r| r.rapier_wall_s)
        .sum()
}

fn headline(c: &Comparison) -> Vec<String> {
    let r = |s: &str, q: &str, l: usize| pct(row(c, s, q, l).and_then(|r| r.rapier_error));
    vec![
        format!(
            "rapier {}: stop distance error {} (default) / {} (dt/16, 16 substeps); first apex ratio error {} / {}",
            c.rapier_version,
            r("slide to rest", "stop distance", 0),
            r("slide to rest", "stop distance", 2),
            r("bounce", "apex ratio h1/h0", 0),
            r("bounce", "apex ratio h1/h0", 2)
        ),
        format!(
            "pqcontact (stiff Q4 block): stop distance error {} at dt = 1e-2, {} at 6.25e-4",
            pct(row(c, "slide to rest", "stop distance", 0).and_then(|r| r.pqcontact_error)),
            pct(row(c, "slide to rest", "stop distance", 2).and_then(|r| r.pqcontact_error))
        ),
    ]
}
