//! The methods page (issue 6, items 1, 4, 5): per paper example, every compared
//! method's work-precision chart, stability maps over Courant number x penalty
//! factor, the explicit method's measured stability limit against its estimate, and
//! the one table at the paper's discretisation.

use super::sections::{self, Method as WpMethod};
use super::{sci, table, Context, Page};
use crate::methods::{self, Method, Setting};
use crate::stability::{self, Outcome, COURANTS, FACTORS, LIMIT_FACTORS};
use crate::{parallel, work_precision};
use pqcontact::error::Result;
use pqcontact::scene::SceneFile;
use serde_json::{json, Value};

/// Penalty factor of the work-precision runs and of the one table (eps = 100 k_ref).
pub const TABLE_FACTOR: f64 = 100.0;

/// One paper example of the page.
struct Example {
    title: &'static str,
    setting: Setting,
    raw: SceneFile,
    file: String,
    study: work_precision::Example,
}

pub fn page(ctx: &Context) -> Result<Page> {
    let mut md = String::from(
        "Every method on the same model of each paper example (src/time/stepper.rs). Methods: PQP (Lemke LCP each step) with plain trapezoidal Newmark, with mass redistribution, with contact-stabilised Newmark and with numerical dissipation (gamma = 0.6, beta = (gamma + 1/2)^2/4); the implicit trapezoidal rule with penalty springs; explicit central differences with penalty springs (lumped mass, no remedy: they need a diagonal mass with mass at every node); Moreau-Jean velocity impulses (theta = 1/2, e = 0). Penalty stiffness eps = factor x k_ref per example. Courant number: dt over the contact-free, undamped explicit limit of the lumped model (2/omega_max; for the bars h/c, so it is c dt/h). Blow-up: kinetic + strain energy above 10 E_ref, E_ref the largest energy over the window of the shipped scene's own method at a quarter of its dt.\n\n",
    );
    md += WORK_PRECISION_INTRO;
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

/// Why the work-precision errors are measured against one converged reference.
const WORK_PRECISION_INTRO: &str = "## Work-precision: what the errors are measured against\n\nEach example has one reference for every method: the exact solution for the bars (docs/method.md section 6), and for the H structure and the punch the finest of three levels of one method with h and dt halved together (src/work_precision.rs), its error estimated from those levels: the relative RMS difference d of its two finest levels and Richardson's d / (2^p - 1) with the order p observed from the three, the larger of the two taken (d bounds the error of a monotone sequence of order 1 or more; Richardson's is the larger below order 1). The errors are the RMS over the compared quantities at fixed output times (not at the steps, so every dt is compared at the same instants), divided by the largest |reference|. Each chart is drawn twice: at the paper's mesh with dt refined, where every error floors at that mesh's space error plus its method's model difference, and with h and dt refined together (the Courant number kept), where every method with the exact contact law converges to the reference.\n\nThe earlier charts measured every method, at the same h, against the Richardson-extrapolated dt limit of one PQP method at that h (on the punch mass redistribution, on the H structure contact-stabilised Newmark). That limit is the semi-discrete solution of that method's model, and the methods do not share one: mass redistribution moves the contact nodes' mass to their neighbours (a different mass matrix, section 8), penalty replaces the unilateral law by a spring (section 4 is its eps -> infinity limit), the contact-stabilised scheme and Moreau-Jean keep the contact nodes' mass. Refining dt converges each method to its own model, so its distance from another model's dt limit stays at the difference of the two models however small dt gets. Each computed example below tabulates that old distance beside the error against the common reference, and the h-and-dt charts separate the two readings. Where a plateau was a model difference, the method converges against the common reference as h and dt are refined together (on the punch, contact-stabilised Newmark and Moreau-Jean, whose dt plateaus at the paper's mesh are the space error of their model on that mesh). Where it was not, it stays: plain Newmark, gamma = 0.6 and the penalty methods chatter in the contact force (tens of switches), a real error of the force history against any reference, which falls only slowly with h; on the H structure the plain and penalty plateaus are the chatter and the penalty law's 1/eps error at factor 100.\n\n";

fn examples(ctx: &Context) -> Result<Vec<Example>> {
    let titles = [
        "Two-bar impact (identical bars)",
        "H structure, 4 Hz",
        "Rigid punch, mu = 0.3",
    ];
    work_precision::Case::ALL
        .iter()
        .zip(titles)
        .map(|(&case, title)| {
            let setting = case.setting();
            let (raw, file) = ctx.scene(&format!("scenes/{}.toml", setting.scene))?;
            let eps = TABLE_FACTOR * setting.stiffness;
            let study =
                work_precision::Example::new(case, raw.clone(), &file, case.report_grid(), eps)?;
            Ok(Example {
                title,
                setting,
                raw,
                file,
                study,
            })
        })
        .collect()
}

/// The work-precision sections of one example: the reference, then one chart and
/// table per refinement.
fn work_precision_sections(
    ctx: &Context,
    ex: &Example,
    study: &work_precision::Study,
) -> Result<(String, Value)> {
    let case = ex.study.case;
    let r = &study.reference;
    let mut md = format!(
        "### Work-precision (penalty factor {TABLE_FACTOR}; central differences at the largest level dt / 2^j below 0.9 of their estimated critical step at each mesh)\n\nCompared: {}, at the output times t_k = k x {}; error: RMS over them of the run minus the reference, / max |reference|.\n\n",
        case.quantity(),
        case.sample()
    );
    let reference_is = match (r.last_difference, r.observed_order, r.richardson_estimate) {
        (Some(d), Some(p), Some(rich)) => {
            let levels: Vec<String> = r
                .levels
                .iter()
                .map(|l| format!("{} el. / dt {}", l.elements, sci(l.dt)))
                .collect();
            md += &format!(
                "**Reference: {}**, h and dt refined together ({}; {:.1} s). Its estimated error: **{}** (difference of its two finest levels {}, observed order {:.2}, Richardson estimate {}); smallest error charted below: {}.\n\n",
                r.is,
                levels.join(", "),
                r.wall_time_s,
                sci(r.estimated_error),
                sci(d),
                p,
                sci(rich),
                sci(study.smallest_error())
            );
            if let Some(m0) = case.reference_method() {
                let rows: Vec<Vec<String>> = Method::ALL
                    .iter()
                    .filter_map(|&m| {
                        let d = study.model_difference(m)?;
                        let run = study
                            .of(m, work_precision::Refinement::FixedH)?
                            .runs
                            .last()?;
                        Some(vec![
                            m.label().into(),
                            sci(run.resolution.dt),
                            sci(d),
                            sci(run.error),
                        ])
                    })
                    .collect();
                md += &format!(
                    "What the earlier charts measured, at the paper's mesh ({} elements) and each method's finest dt: the distance from {} at its finest dt (a model difference plus both runs' dt errors), against the error from the common reference:\n\n{}",
                    ex.study.grid.paper.elements,
                    m0.label(),
                    table(&["method", "dt", "distance from the same-h reference method", "error against the common reference"], &rows)
                );
            }
            format!("{} (est. error {})", r.is, sci(r.estimated_error))
        }
        _ => {
            md += &format!(
                "**Reference: {}** (error 0); smallest error charted below: {}.\n\n",
                r.is,
                sci(study.smallest_error())
            );
            "the exact solution".to_string()
        }
    };
    let mut data = json!({ "reference": r, "series": study.series });
    for refinement in work_precision::Refinement::ALL {
        let mut notes = Vec::new();
        let methods: Vec<WpMethod> = Method::ALL
            .iter()
            .filter_map(|&m| {
                let s = study.of(m, refinement)?;
                if let Some(why) = &s.not_run {
                    notes.push(format!("- {}: {why}", m.label()));
                }
                (!s.runs.is_empty()).then(|| WpMethod {
                    name: m.label().into(),
                    runs: s
                        .runs
                        .iter()
                        .map(|run| {
                            (
                                format!(
                                    "{} el., dt {}, {} sw.",
                                    run.resolution.elements,
                                    sci(run.resolution.dt),
                                    run.switches
                                ),
                                run.wall_time_s,
                                run.error,
                            )
                        })
                        .collect(),
                })
            })
            .collect();
        let tag = match refinement {
            work_precision::Refinement::FixedH => "fixed_h",
            work_precision::Refinement::Together => "h_and_dt",
        };
        let stem = format!("methods_{}_work_precision_{tag}", ex.setting.scene);
        let what = format!("{}, {}", ex.title, refinement.label());
        let error = format!("relative RMS error against {reference_is}");
        let s = sections::work_precision(ctx, &stem, &what, &error, &methods)?;
        let orders: Vec<String> = Method::ALL
            .iter()
            .filter_map(|&m| {
                let o = study.of(m, refinement)?.fitted_order()?;
                Some(format!("{} {o:.2}", m.label()))
            })
            .collect();
        md += &format!(
            "#### {}\n\n{}Fitted orders of the error in {}: {}.\n\n",
            refinement.label(),
            s.markdown,
            match refinement {
                work_precision::Refinement::FixedH => "dt",
                work_precision::Refinement::Together => "h (dt with it)",
            },
            orders.join("; ")
        );
        for n in notes {
            md += &n;
            md += "\n";
        }
        md += "\n";
        data[tag] = s.summary;
    }
    Ok((md, data))
}

fn example(ctx: &Context, ex: &Example) -> Result<(String, Value, Vec<String>)> {
    let s = &ex.setting;
    let eps = TABLE_FACTOR * s.stiffness;
    // the three studies are independent: concurrently (their runs too), the work
    // precision's reference first among them as the longest chain; errors in the
    // serial order (the scales, the study, the limits)
    let (study, (scaled_maps, limits)) = rayon::join(
        || work_precision::study(&ex.study, &Method::ALL),
        || {
            rayon::join(
                || -> Result<_> {
                    let courant = methods::courant_step(&ex.raw, &ex.file, s)?;
                    let e_ref = stability::reference_energy(&ex.raw, &ex.file, s)?;
                    let maps = parallel::map(&Method::ALL, |&m| {
                        stability::map(&ex.raw, &ex.file, s, m, courant, e_ref)
                    });
                    Ok((courant, e_ref, maps))
                },
                || {
                    parallel::try_map(&LIMIT_FACTORS, |&f| {
                        stability::explicit_limit(&ex.raw, &ex.file, s, f)
                    })
                },
            )
        },
    );
    let (courant, e_ref, maps) = scaled_maps?;
    let (study, limits) = (study?, limits?);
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

    let (wp_md, wp_data) = work_precision_sections(ctx, ex, &study)?;
    md += &wp_md;

    // stability maps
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
    let paper = ex.study.grid.paper;
    for (m, map) in Method::ALL.iter().zip(&maps) {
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
        let series = study
            .of(*m, work_precision::Refinement::FixedH)
            .expect("every method has a series");
        // the paper's discretisation; for the explicit method its first level
        let at_paper = series
            .runs
            .iter()
            .find(|r| r.resolution == paper)
            .or_else(|| series.runs.first().filter(|_| m.is_explicit()));
        match at_paper {
            Some(r) => {
                rows.push(vec![
                    m.label().into(),
                    sci(r.resolution.dt),
                    sci(r.error),
                    format!("{:.3}", r.wall_time_s),
                    r.switches.to_string(),
                    sci(r.max_penetration),
                    stable.clone(),
                ]);
                one.push(json!({"method": m, "dt": r.resolution.dt, "error": r.error, "wall_time_s": r.wall_time_s, "switches": r.switches, "max_penetration": r.max_penetration, "largest_stable": stable}));
            }
            None => {
                let why = series
                    .not_run
                    .clone()
                    .unwrap_or_else(|| "not run at the paper's discretisation".into());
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
        "### The table: every method at the paper's discretisation\n\nThe paper's mesh and dt (central differences: the largest work-precision dt below their critical step); penalty factor {TABLE_FACTOR}; error against the common reference, as in the work-precision charts; switches and penetration over the run; largest stable dt from the map (penalty factor {TABLE_FACTOR}) or, for central differences, measured by bisection.\n\n{}",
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
        "work_precision": wp_data,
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
