//! The performance page: pqcontact against scikit-fem and DOLFINx
//! ([`crate::performance`]): step-time ratios per mesh, set-up, memory, accuracy,
//! cost against dofs (log-log, fitted slopes) and work-precision charts, from
//! reports/performance.json.

use super::charts::{log_log, LogSeries};
use super::{sci, table, Context, Page};
use crate::fit;
use crate::performance::{self, Benchmark, Case, Config, ENGINES, INSTALL};
use pqcontact::error::Result;
use serde_json::json;

/// The command that measures everything and rewrites the JSON and this page.
pub const MEASURE: &str = "cargo run --release -p pqcontact-verification -- performance";
/// The command that rebuilds this page from reports/performance.json alone.
pub const FROM_JSON: &str =
    "cargo run --release -p pqcontact-verification -- performance --from-json";

/// The page. `measure` (the page named on the command line, `report performance`)
/// measures when the peers are installed; otherwise, and always in a plain `report`
/// (a measurement takes about half an hour), the page is rebuilt from the committed
/// JSON with a note saying how to measure.
pub fn page(ctx: &Context, measure: bool) -> Result<Page> {
    let json_path = ctx.out.join("performance.json");
    let installed = performance::peers_installed(&ctx.root);
    if measure && installed {
        let bench = performance::measure(&ctx.root, &Config::default(), MEASURE)?;
        performance::write(&json_path, &bench)?;
        return build(ctx, &bench, None);
    }
    let note = if installed {
        format!("This page shows the committed measurement (reports/performance.json). To measure again (about 30 min): `{MEASURE}`.")
    } else {
        format!("The peers are not installed on this machine, so this page shows the committed measurement. To measure here: `{INSTALL}`, then `{MEASURE}`.")
    };
    match performance::read(&json_path) {
        Ok(bench) => build(ctx, &bench, Some(&note)),
        Err(_) => Ok(Page {
            markdown: format!("{note}\n"),
            summary: json!({ "installed": installed }),
            headline: vec![format!("no measurement: `{MEASURE}`")],
        }),
    }
}

fn ms(s: f64) -> String {
    if s < 1e-3 {
        format!("{:.1} us", s * 1e6)
    } else if s < 1.0 {
        format!("{:.2} ms", s * 1e3)
    } else {
        format!("{s:.2} s")
    }
}

fn mesh(case: &Case) -> String {
    let dofs = case.get("pqcontact-pqp").map_or(0, |m| m.dofs);
    match case.n {
        Some(n) => format!("{n} x {n} ({dofs})"),
        None => format!("bars ({dofs})"),
    }
}

/// One table over the cases of a scene: a cell per engine.
fn engine_table(cases: &[&Case], cell: impl Fn(&performance::Measurement) -> String) -> String {
    let mut header = vec!["mesh (free dofs)"];
    header.extend(ENGINES.iter().map(|e| e.0));
    let rows: Vec<Vec<String>> = cases
        .iter()
        .map(|c| {
            let mut row = vec![mesh(c)];
            row.extend(ENGINES.iter().map(|e| c.get(e.0).map_or("-".into(), &cell)));
            row
        })
        .collect();
    table(&header, &rows)
}

/// The page of a measurement; `note` (peers missing) goes first.
pub fn build(ctx: &Context, bench: &Benchmark, note: Option<&str>) -> Result<Page> {
    let mut md = String::new();
    if let Some(n) = note {
        md += &format!("> {n}\n\n");
    }
    for n in &bench.notes {
        md += &format!("> Note: {n}\n\n");
    }
    md += &format!(
        "Measured on {} ({} logical cores, {}; load average at the start and the end: {}) on {}, in {:.0} s, by `{}`; rebuild this page from the data: `{FROM_JSON}`. Raw data: [performance.json](performance.json).\n\n",
        bench.machine.cpu, bench.machine.cores, bench.machine.os, bench.machine.load_average.join(" / "), bench.date, bench.total_s, bench.command
    );
    md += &format!(
        "Every engine runs single-threaded (the peers with OMP_NUM_THREADS=1 and the like; pqcontact is sequential) on the same scene, mesh, mass, chatter remedy and Newmark step. The peers solve the penalty model of docs/penalty.md at eps = {:.0e}, as does pqcontact's own penalty run; pqcontact PQP solves the hard contact. Step time: the minimum over {} whole runs of the run's mean step; a run stops when {} s of stepping are spent, so a slow engine on a large mesh times its first steps only (marked *, with the steps timed). Set-up: assembly, factorisation and condensation. Memory: the peak RSS of the engine's process, and its increase over the RSS before the set-up (the interpreter and the libraries; pqcontact runs in the harness process, whose high-water mark is reset before each set-up, once the heap earlier runs freed is handed back to the system with malloc_trim, so that the figure is the run's own). The machine is shared and noisy (+-30%); the ratios compare engines within one run.\n\n",
        bench.config.penalty, bench.config.repeats, bench.config.budget_s
    );
    md += "Engines:\n\n";
    for (e, _, _, what) in ENGINES {
        md += &format!("- `{e}`: {what}\n");
    }
    md += "\nVersions:\n\n";
    let mut versions = std::collections::BTreeMap::new();
    for m in bench.cases.iter().flat_map(|c| &c.measurements) {
        for (k, v) in &m.versions {
            versions.entry(k.clone()).or_insert_with(|| v.clone());
        }
    }
    for (k, v) in &versions {
        md += &format!("- {k} {v}\n");
    }
    md += "\n";
    let missing: Vec<String> = bench
        .cases
        .iter()
        .flat_map(|c| {
            c.missing
                .iter()
                .map(move |(e, why)| format!("- {} n = {:?}, `{e}`: {why}", c.scene, c.n))
        })
        .collect();
    if !missing.is_empty() {
        md += &format!("Engines that did not run:\n\n{}\n\n", missing.join("\n"));
    }
    let mut summary = json!({});
    let mut headline = Vec::new();
    let scenes: Vec<String> = bench.cases.iter().fold(Vec::new(), |mut v, c| {
        if !v.contains(&c.scene) {
            v.push(c.scene.clone());
        }
        v
    });
    for scene in &scenes {
        let cases: Vec<&Case> = bench.cases.iter().filter(|c| &c.scene == scene).collect();
        let stem = scene
            .trim_start_matches("scenes/")
            .trim_end_matches(".toml");
        md += &format!("## {scene}\n\n");
        md +=
            "Step time, and in parentheses the ratio to pqcontact PQP's step at the same mesh:\n\n";
        md += &engine_table(&cases, |m| {
            let partial = if m.steps_timed < m.steps {
                format!("* ({} of {} steps)", m.steps_timed, m.steps)
            } else {
                String::new()
            };
            format!("{}{partial} ({:.2}x)", ms(m.step_s), m.ratio_to_pqp)
        });
        md += "Set-up time:\n\n";
        md += &engine_table(&cases, |m| ms(m.setup_s));
        md += "Peak RSS, MB (increase over the RSS before the set-up):\n\n";
        md += &engine_table(&cases, |m| {
            format!(
                "{:.0} (+{:.0})",
                m.peak_rss_mb,
                m.peak_rss_mb - m.rss_before_setup_mb
            )
        });
        md += "Accuracy: max over the total normal force, the total tangential force and the strain energy of max_k |q_k - q_ref,k| / max_k |q_ref,k|, against pqcontact PQP at the same mesh / against pqcontact's penalty run (the same model as the peers):\n\n";
        md += &engine_table(&cases, |m| {
            format!("{} / {}", sci(m.error_vs_pqp), sci(m.error_vs_penalty))
        });
        if cases.len() > 1 {
            let series = |value: &dyn Fn(&performance::Measurement) -> (f64, f64), slope: bool| {
                ENGINES
                    .iter()
                    .filter_map(|(e, ..)| {
                        let points: Vec<(f64, f64)> = cases
                            .iter()
                            .filter_map(|c| c.get(e))
                            .map(value)
                            .filter(|p| p.0 > 0.0 && p.1 > 0.0)
                            .collect();
                        (!points.is_empty()).then(|| LogSeries {
                            name: e.to_string(),
                            slope: (slope && points.len() > 1).then(|| fit::log_slope(&points)),
                            points,
                        })
                    })
                    .collect::<Vec<_>>()
            };
            let cost = series(&|m| (m.dofs as f64, m.step_s), true);
            let file = format!("performance_{stem}_cost.svg");
            log_log(
                &ctx.figure(&file),
                &format!("{stem}: time per step against free dofs"),
                "free dofs",
                "s per step",
                &cost,
            )?;
            md += &format!("![cost against dofs]({file})\n\n");
            md += "Fitted slopes of the step time against the free dofs (log-log, all meshes): ";
            md += &cost
                .iter()
                .map(|s| format!("{} {:.2}", s.name, s.slope.unwrap_or(f64::NAN)))
                .collect::<Vec<_>>()
                .join(", ");
            md += ".\n\n";
            let finest = cases.iter().filter_map(|c| c.n).max().unwrap_or(0);
            let wp: Vec<LogSeries> = series(
                &|m| {
                    if m.steps_timed < m.steps
                        || m.engine == "pqcontact-pqp" && m.error_vs_finest == 0.0
                    {
                        (0.0, 0.0)
                    } else {
                        (m.step_s * m.steps as f64, m.error_vs_finest)
                    }
                },
                false,
            );
            let file = format!("performance_{stem}_work_precision.svg");
            log_log(
                &ctx.figure(&file),
                &format!("{stem}: work-precision against PQP at {finest} x {finest}"),
                "run time (s)",
                "relative difference",
                &wp,
            )?;
            md += &format!("![work-precision]({file})\n\nWork-precision: the whole run's stepping time against the difference from pqcontact PQP at the finest mesh ({finest} x {finest}), one point per mesh (that mesh itself and partially timed runs left out).\n\n");
            summary[stem] = json!({
                "slopes": cost.iter().map(|s| (s.name.clone(), s.slope)).collect::<std::collections::BTreeMap<_, _>>(),
            });
        }
        for c in &cases {
            let Some(pqp) = c.get("pqcontact-pqp") else {
                continue;
            };
            let strongest = c
                .measurements
                .iter()
                .filter(|m| m.tool != "pqcontact" && m.variant != "condensed")
                .min_by(|a, b| a.step_s.total_cmp(&b.step_s));
            if let (Some(s), Some(n)) = (
                strongest,
                c.n.filter(|&n| n == cases.iter().filter_map(|c| c.n).max().unwrap_or(0)),
            ) {
                headline.push(format!(
                    "{stem} {n} x {n}: pqcontact PQP {} per step; fastest peer `{}` {:.2}x; condensed on CHOLMOD {}",
                    ms(pqp.step_s),
                    s.engine,
                    s.ratio_to_pqp,
                    c.get("condensed-cholmod").map_or("-".into(), |m| format!("{:.2}x", m.ratio_to_pqp))
                ));
            }
        }
    }
    summary["date"] = json!(bench.date);
    summary["machine"] = json!(bench.machine);
    summary["cases"] = json!(bench.cases.len());
    Ok(Page {
        markdown: md,
        summary,
        headline,
    })
}
