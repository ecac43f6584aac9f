//! The methods page (issue 6, items 1, 4, 5): per paper example, every compared
//! method's work-precision chart, stability maps over Courant number x penalty
//! factor, the explicit method's measured stability limit against its estimate, and
//! the one table at the paper's discretisation.

use super::sections::{self, Method as WpMethod};
use super::{sci, table, Context, Page};
use crate::methods::{self, Method, Setting, BARS, H_STRUCTURE, PUNCH};
use crate::observe::observe;
use crate::stability::{self, Outcome, COURANTS, FACTORS, LIMIT_FACTORS};
use crate::{bars, fit, h_structure, parallel, punch};
use pqcontact::error::Result;
use pqcontact::scene::SceneFile;
use serde_json::{json, Value};

/// Penalty factor of the work-precision runs and of the one table (eps = 100 k_ref).
pub const TABLE_FACTOR: f64 = 100.0;

/// Work-precision runs that would take more steps are not run (reported).
const WP_MAX_STEPS: usize = 200_000;

/// One run of the work-precision study.
#[derive(Clone)]
struct Run {
    resolution: String,
    dt: f64,
    wall: f64,
    error: f64,
    switches: usize,
    penetration: f64,
}

/// Runs a scene file (already set to a method) at work-precision level `k`; the
/// explicit method's critical step, if it is the one run; `None`: too many steps.
type Measure<'a> = Box<dyn Fn(&SceneFile, usize, Option<f64>) -> Result<Option<Run>> + Sync + 'a>;

/// How an example measures the error of one method run at a resolution level.
struct Example<'a> {
    title: &'static str,
    setting: Setting,
    raw: SceneFile,
    file: String,
    error_is: &'static str,
    /// Implicit levels (finest last) and the index of the paper's.
    levels: usize,
    paper: usize,
    /// Runs `raw` (already set to a method) at level `k`, or at the explicit
    /// method's level `k` below its critical step `critical`.
    measure: Measure<'a>,
}

pub fn page(ctx: &Context) -> Result<Page> {
    let mut md = String::from(
        "Every method on the same model of each paper example (src/time/stepper.rs). Methods: PQP (Lemke LCP each step) with plain trapezoidal Newmark, with mass redistribution, with contact-stabilised Newmark and with numerical dissipation (gamma = 0.6, beta = (gamma + 1/2)^2/4); the implicit trapezoidal rule with penalty springs; explicit central differences with penalty springs (lumped mass, no remedy: they need a diagonal mass with mass at every node); Moreau-Jean velocity impulses (theta = 1/2, e = 0). Penalty stiffness eps = factor x k_ref per example. Courant number: dt over the contact-free, undamped explicit limit of the lumped model (2/omega_max; for the bars h/c, so it is c dt/h). Blow-up: kinetic + strain energy above 10 E_ref, E_ref the largest energy over the window of the shipped scene's own method at a quarter of its dt.\n\n",
    );
    md += &format!(
        "## Central differences: how the stability limit is measured\n\nEstimates (src/time/explicit.rs): the smallest (2/omega)(sqrt(1 + xi^2) - xi) over the Lanczos modes of M^-1 (K + eps B^T B), the exact limit of one mode (omega, xi) under this scheme (damping on the half-step velocity v*; tests/core/explicit.rs checks it against the amplification matrix's spectral radius and a long run), with every contact closed at the initial frames (`all closed`) or with the contacts closed during a run at a quarter of that estimate, the smallest over the closed sets met (`closed in run`, summary.json `critical_time_step.closed_during_run`). Measured: the largest dt stable over the span, by bisection between 0.5 and 8 times the closed-in-run estimate (12 halvings: 0.2%); span {LIMIT_STEPS} all-closed estimated steps, the rigid punch held after the window; every run seeded with a velocity of energy 1e-12 E_ref in every free dof, so every mode is present; blow-up at 10 E_ref (`measured`) and at 1000 E_ref, E_ref the largest energy of the unseeded run at a quarter of the estimate. Sharp: the two agree within 1%, as they do when an exponentially growing mode decides (it passes both thresholds a few steps apart). Difference: measured / closed-in-run - 1. Longest closed: the longest closed interval of a contact in the run at the measured limit, in steps.\n\nWhere the measured limit is sharp it is the closed-in-run estimate within the 10% of the acceptance (tests: verification/tests/methods.rs): contact-free (factor 1e-9); the punch at factor 1, whose contacts the hold keeps closed for thousands of steps (the all-closed estimate also counts the top nodes that never close: the punch covers x < 6 of the 10 at the window's end); and the H structure at every factor, where no bumper closes in the span and the limit is the damped axial beam mode (xi about 19), which the horizontal base excitation leaves exactly at rest, so that only the seed shows it: unseeded, the runs stayed bounded up to 4.5 times the estimate. At factor 1e8 the all-closed estimate is the bumper's penalty mode, which does not exist in the span. Where it is not sharp, no contact stays closed: the undamped penalty oscillation after a closing is larger than the static penetration (their ratio grows like sqrt(factor)), so the contacts chatter, closed 1 to 9 steps at a time, and the energy drifts with the switching instead of growing in a mode. The blow-up dt then depends on the threshold (the two measured columns) and on the span, and is no stability limit: it lies above or below the estimate. Below it (the punch at factors 1e2 and 1e4) the energy grows by the switching itself, a contact closing or opening inside a step, which no linear limit bounds: with chattering penalty contacts the estimate is necessary, not sufficient; take a smaller dt or an implicit method.\n\n",
        LIMIT_STEPS = stability::LIMIT_STEPS
    );
    let mut summary = json!({});
    let mut headline = Vec::new();
    // the examples concurrently (and the runs inside each), then in order
    let examples = examples(ctx)?;
    let sections = parallel::try_map(&examples, |ex| example(ctx, ex))?;
    for (ex, (section, data, lines)) in examples.iter().zip(sections) {
        md += &section;
        summary[ex.setting.scene] = data;
        headline.extend(lines);
    }
    Ok(Page {
        markdown: md,
        summary,
        headline,
    })
}

fn examples(ctx: &Context) -> Result<Vec<Example<'static>>> {
    let (bar_raw, bar_file) = ctx.scene(&format!("scenes/{}.toml", BARS.scene))?;
    let exact = bars::exact_solution(&bar_raw)?;
    let (n0, dt0) = (bar_raw.bars[0].elements, bar_raw.time.dt);
    let bar_file2 = bar_file.clone();
    let bars_ex = Example {
        title: "Two-bar impact (identical bars)",
        setting: BARS,
        raw: bar_raw,
        file: bar_file,
        error_is: "interface displacement L2 error / max |u| against the exact solution",
        levels: 3,
        paper: 0,
        measure: Box::new(move |r, k, critical| {
            let n = n0 << k;
            let dt = match critical {
                None => dt0 * n0 as f64 / n as f64,
                Some(_) => {
                    let mut fine = r.clone();
                    fine.bars.iter_mut().for_each(|b| b.elements = n);
                    let eps = r.contact_method.penalty.unwrap_or(1.0);
                    let below = 0.9 * methods::critical_time_step(&fine, &bar_file2, eps)?;
                    // a whole number of steps to t_end, where the exact solution ends
                    r.time.t_end / (r.time.t_end / below).ceil()
                }
            };
            let run = bars::run(r, &exact, n, dt)?;
            Ok(Some(Run {
                resolution: format!("{n} el., dt {dt:.3e}"),
                dt,
                wall: run.wall_time_s,
                error: run.interface_l2_error,
                switches: run.switches,
                penetration: run.max_penetration,
            }))
        }),
    };

    let (h_raw, h_file) = ctx.scene(&format!("scenes/{}.toml", H_STRUCTURE.scene))?;
    let (_, h_study) = h_structure::dt_study(&h_raw, &h_file)?;
    let h_ref = h_study.reference[0].clone();
    let h_file2 = h_file.clone();
    let h_ex = Example {
        title: "H structure, 4 Hz",
        setting: H_STRUCTURE,
        raw: h_raw,
        file: h_file,
        error_is: "RMS of the mass displacement minus the Richardson reference of the PQP contact-stabilised dt study (t in [0, 0.5] s), / max |reference|",
        levels: 3,
        paper: 2,
        measure: Box::new(move |r, k, critical| {
            let dt = level_dt(&[1e-4, 5e-5, 2e-5], k, critical);
            let r = h_structure::with_dt(r, h_structure::WINDOW, dt);
            observed(&r, &h_file2, h_structure::SAMPLE, dt, &h_structure::probe, &h_ref, 0)
        }),
    };

    let (p_raw, p_file) = ctx.scene(&format!("scenes/{}.toml", PUNCH.scene))?;
    let p_study = punch::dt_study(&p_raw, &p_file)?;
    let p_ref = p_study.reference[0].clone();
    let p_file2 = p_file.clone();
    let p_ex = Example {
        title: "Rigid punch, mu = 0.3",
        setting: PUNCH,
        raw: p_raw,
        file: p_file,
        error_is: "RMS of the total normal contact force minus the Richardson reference of the PQP mass-redistribution dt study, / max |reference|",
        levels: 3,
        paper: 1,
        measure: Box::new(move |r, k, critical| {
            let dt = level_dt(&[1e-3, 5e-4, 2.5e-4], k, critical);
            let r = punch::with_dt(r, dt);
            observed(&r, &p_file2, punch::SAMPLE, dt, &punch::probe, &p_ref, 0)
        }),
    };
    Ok(vec![bars_ex, h_ex, p_ex])
}

/// Level `k`'s dt: `dts[k]` for the implicit methods; for the explicit one the
/// largest dts[0] / 2^j below 0.9 times its critical step, halved k more times (so
/// it still divides the sampling interval).
fn level_dt(dts: &[f64], k: usize, critical: Option<f64>) -> f64 {
    match critical {
        None => dts[k],
        Some(c) => {
            let mut dt = dts[0];
            while dt > 0.9 * c {
                dt *= 0.5;
            }
            dt / f64::powi(2.0, k as i32)
        }
    }
}

/// An observed run's RMS error of quantity `q` against `reference`; `None` when it
/// would take more than [`WP_MAX_STEPS`] steps.
fn observed(
    r: &SceneFile,
    file: &str,
    sample: f64,
    dt: f64,
    probe: &crate::observe::ProbeFactory,
    reference: &[f64],
    q: usize,
) -> Result<Option<Run>> {
    if r.time.t_end / dt > WP_MAX_STEPS as f64 {
        return Ok(None);
    }
    let o = observe(r, file, sample, probe)?;
    Ok(Some(Run {
        resolution: format!("dt {dt:.3e}"),
        dt,
        wall: o.wall_time_s,
        error: fit::rms_difference(&o.histories[q], reference) / fit::max_abs(reference),
        switches: o.switches,
        penetration: o.max_penetration,
    }))
}

/// A method's outcome over the work-precision levels: runs, or why not.
enum Levels {
    Runs(Vec<Run>),
    NotRun(String),
}

fn example(ctx: &Context, ex: &Example) -> Result<(String, Value, Vec<String>)> {
    let s = &ex.setting;
    let eps = TABLE_FACTOR * s.stiffness;
    let courant = methods::courant_step(&ex.raw, &ex.file, s)?;
    let e_ref = stability::reference_energy(&ex.raw, &ex.file, s)?;
    let critical = methods::critical_time_step(&ex.raw, &ex.file, eps)?;
    let mut md = format!(
        "## {} (`{}`)\n\nk_ref = {} ({}); Courant scale {} (the paper's dt {} is Courant {:.3}); E_ref = {}; stability window t in [0, {}], runs over {} steps not run.\n\n",
        ex.title,
        ex.file,
        s.stiffness,
        s.stiffness_is,
        sci(courant),
        ex.raw.time.dt,
        ex.raw.time.dt / courant,
        sci(e_ref),
        s.window,
        s.max_steps
    );

    // work-precision: the methods concurrently, each one's levels in turn (a level
    // that cannot run ends its method's series)
    let levels = parallel::map(&Method::ALL, |&m| {
        let r = m.apply(&ex.raw, eps);
        let crit = m.is_explicit().then_some(critical);
        let mut runs = Vec::new();
        let mut why = None;
        for k in 0..ex.levels {
            match (ex.measure)(&r, k, crit) {
                Ok(Some(run)) => runs.push(run),
                Ok(None) => {
                    why = Some(format!(
                        "not run: dt below the critical step {} takes over {WP_MAX_STEPS} steps",
                        sci(critical)
                    ));
                    break;
                }
                Err(e) => {
                    why = Some(format!("cannot run: {e}"));
                    break;
                }
            }
        }
        match (why, runs.is_empty()) {
            (Some(w), true) => Levels::NotRun(w),
            _ => Levels::Runs(runs),
        }
    });
    let wp: Vec<WpMethod> = Method::ALL
        .iter()
        .zip(&levels)
        .filter_map(|(m, l)| match l {
            Levels::Runs(runs) => Some(WpMethod {
                name: m.label().into(),
                runs: runs
                    .iter()
                    .map(|r| (r.resolution.clone(), r.wall, r.error))
                    .collect(),
            }),
            Levels::NotRun(_) => None,
        })
        .collect();
    let stem = format!("methods_{}_work_precision", s.scene);
    let s_wp = sections::work_precision(ctx, &stem, ex.title, ex.error_is, &wp)?;
    md += &format!(
        "### Work-precision (penalty factor {TABLE_FACTOR}; central differences at 0.9 of their estimated critical step {} and halvings)\n\n{}",
        sci(critical),
        s_wp.markdown
    );

    // stability maps
    let maps = parallel::map(&Method::ALL, |&m| {
        stability::map(&ex.raw, &ex.file, s, m, courant, e_ref)
    });
    md += &format!(
        "### Stability maps\n\nCells: `B t` blow-up at t; `s/p` stable with s open/close switches and max penetration p; `-` not run (over {} steps); `F` the method failed (reason below). Columns: Courant number (dt = C x {}).\n\n",
        s.max_steps,
        sci(courant)
    );
    let mut failures = Vec::new();
    let mut header = vec!["method".to_string(), "factor".to_string()];
    header.extend(COURANTS.iter().map(|c| format!("C = {c}")));
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut rows = Vec::new();
    for map in &maps {
        for (f, row) in map.factors.iter().zip(&map.cells) {
            let mut cells = vec![
                map.method.label().to_string(),
                if f.is_nan() {
                    "".into()
                } else {
                    format!("{f:.0e}")
                },
            ];
            for o in row {
                cells.push(cell(o, &mut failures, map.method));
            }
            rows.push(cells);
        }
    }
    md += &table(&header, &rows);
    failures.dedup();
    for f in &failures {
        md += &format!("- F: {f}\n");
    }
    md += "\n";

    // the explicit limit
    let mut limit_rows = Vec::new();
    let limits = parallel::try_map(&LIMIT_FACTORS, |&f| {
        stability::explicit_limit(&ex.raw, &ex.file, s, f)
    })?;
    for (f, l) in LIMIT_FACTORS.iter().zip(&limits) {
        limit_rows.push(vec![
            format!("{f:.0e}"),
            sci(l.estimated),
            sci(l.estimated_closed),
            sci(l.measured),
            sci(l.measured_far),
            if l.sharp { "yes" } else { "no" }.into(),
            format!("{:+.1}%", 100.0 * l.difference),
            l.longest_closed.to_string(),
            sci(l.span),
        ]);
    }
    md += &format!(
        "### Central differences: measured stability limit against the estimate\n\nHow it is measured and read: [Central differences: how the stability limit is measured](#central-differences-how-the-stability-limit-is-measured), at the top of the page.\n\n{}",
        table(&["penalty factor", "estimated, all closed", "estimated, closed in run", "measured", "measured at 1000 E_ref", "sharp", "difference", "longest closed", "span"], &limit_rows)
    );

    // the one table
    let table_limit = &limits[2];
    let mut rows = Vec::new();
    let mut one = Vec::new();
    for ((m, l), map) in Method::ALL.iter().zip(&levels).zip(&maps) {
        let row_at = if m.uses_penalty() {
            FACTORS.iter().position(|&f| f == TABLE_FACTOR).unwrap_or(0)
        } else {
            0
        };
        let stable = match (
            m.is_explicit(),
            stability::largest_stable(&map.cells[row_at]),
        ) {
            (true, _) => format!(
                "{} measured (estimate {})",
                sci(table_limit.measured),
                sci(table_limit.estimated)
            ),
            (false, Some(c)) if c == COURANTS[COURANTS.len() - 1] => {
                format!(">= {} (C >= {c}: the whole map)", sci(c * courant))
            }
            (false, Some(c)) => format!("{} (C = {c})", sci(c * courant)),
            (false, None) => "unstable at the smallest dt run".into(),
        };
        match l {
            Levels::Runs(runs) => {
                let r = if m.is_explicit() {
                    &runs[0]
                } else {
                    &runs[ex.paper.min(runs.len() - 1)]
                };
                rows.push(vec![
                    m.label().into(),
                    sci(r.dt),
                    sci(r.error),
                    format!("{:.3}", r.wall),
                    r.switches.to_string(),
                    sci(r.penetration),
                    stable.clone(),
                ]);
                one.push(json!({"method": m, "dt": r.dt, "error": r.error, "wall_time_s": r.wall, "switches": r.switches, "max_penetration": r.penetration, "largest_stable": stable}));
            }
            Levels::NotRun(why) => {
                rows.push(vec![
                    m.label().into(),
                    "".into(),
                    why.clone(),
                    "".into(),
                    "".into(),
                    "".into(),
                    stable.clone(),
                ]);
                one.push(json!({"method": m, "not_run": why, "largest_stable": stable}));
            }
        }
        if let Some(shipped) = m.as_shipped(&ex.raw, eps) {
            let why = match pqcontact::scene::Scene::from_raw(shipped, &ex.file, "check") {
                Ok(sc) => match sc.stepper() {
                    Ok(_) => "runs".to_string(),
                    Err(e) => format!("cannot run: {e}"),
                },
                Err(e) => format!("cannot run: {e}"),
            };
            rows.push(vec![
                format!("{} with the scene's own mass and remedy", m.label()),
                "".into(),
                why.clone(),
                "".into(),
                "".into(),
                "".into(),
                "".into(),
            ]);
            one.push(json!({"method": "central_difference_as_shipped", "check": why}));
        }
    }
    md += &format!(
        "### The table: every method at the paper's discretisation\n\nThe paper's mesh and dt (central differences: the largest work-precision dt below their critical step); penalty factor {TABLE_FACTOR}; error as in the work-precision chart; switches and penetration over the run; largest stable dt from the map (penalty factor {TABLE_FACTOR}) or, for central differences, measured by bisection.\n\n{}",
        table(
            &["method", "dt", "error", "wall s", "switches (chatter)", "max penetration", "largest stable dt"],
            &rows
        )
    );
    let headline = vec![format!(
        "{}: central differences' stability limit measured {} against the estimate {} ({:+.1}%) without contact stiffening",
        ex.title,
        sci(limits[0].measured),
        sci(limits[0].estimated_closed),
        100.0 * limits[0].difference
    )];
    let data = json!({
        "courant_step": courant,
        "reference_energy": e_ref,
        "setting": s,
        "work_precision": s_wp.summary,
        "maps": maps,
        "explicit_limits": limits,
        "table": one,
    });
    Ok((md, data, headline))
}

/// A map cell's text; failures are collected with their reason.
fn cell(o: &Outcome, failures: &mut Vec<String>, m: Method) -> String {
    match o {
        Outcome::Stable {
            switches,
            max_penetration,
            ..
        } => format!("{switches}/{max_penetration:.1e}"),
        Outcome::BlowUp { t } => format!("B {t:.2e}"),
        Outcome::NotRun { .. } => "-".into(),
        Outcome::Failed { reason } => {
            failures.push(format!("{}: {reason}", m.label()));
            "F".into()
        }
    }
}
