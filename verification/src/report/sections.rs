//! Page sections shared by the examples: the penalty limit, a refinement study and a
//! work-precision chart, each as Markdown with its figure and its numbers.

use super::charts::{log_log, LogSeries};
use super::{sci, table, Context};
use crate::convergence::Refinement;
use crate::penalty_limit::PenaltySweep;
use pqcontact::error::Result;
use serde_json::{json, Value};

/// Markdown and the numbers of one section.
pub struct Section {
    pub markdown: String,
    pub summary: Value,
}

/// The penalty sweep: error against 1/eps with the fitted rate (`stem`.svg).
pub fn penalty(ctx: &Context, stem: &str, what: &str, sweep: &PenaltySweep) -> Result<Section> {
    let rows: Vec<Vec<String>> = sweep
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let factor = match i {
                0 => "".into(),
                _ => format!("{:.2}", sweep.points[i - 1].error / p.error),
            };
            vec![
                format!("{:.0e}", p.eps),
                sci(p.error),
                factor,
                if p.same_decisions { "yes" } else { "no" }.into(),
                p.switches.to_string(),
                sci(p.max_penetration),
                format!("{:.3}", p.wall_time_s),
            ]
        })
        .collect();
    let file = format!("{stem}.svg");
    log_log(
        &ctx.figure(&file),
        &format!("{what}: penalty -> PQP"),
        "1/eps",
        "max relative difference from PQP",
        &[LogSeries {
            name: "penalty".into(),
            points: sweep
                .points
                .iter()
                .map(|p| (1.0 / p.eps, p.error))
                .collect(),
            slope: Some(sweep.fitted_rate),
        }],
    )?;
    let markdown = format!(
        "{}Fitted rate (error ~ eps^-r) over eps = {:.0e} to {:.0e}: **r = {:.3}** (PQP run: {} switches, {:.3} s).\n\n![{what} penalty limit]({file})\n\n",
        table(
            &["eps", "max rel. difference", "factor per decade", "PQP decisions", "switches", "max penetration", "wall s"],
            &rows
        ),
        sweep.fitted_eps.first().copied().unwrap_or(f64::NAN),
        sweep.fitted_eps.last().copied().unwrap_or(f64::NAN),
        sweep.fitted_rate,
        sweep.pqp_switches,
        sweep.pqp_wall_time_s
    );
    Ok(Section {
        markdown,
        summary: serde_json::to_value(sweep).expect("serialises"),
    })
}

/// A refinement study: per quantity the errors against the Richardson reference and
/// the fitted orders (`stem`.svg).
pub fn refinement(ctx: &Context, stem: &str, what: &str, study: &Refinement) -> Result<Section> {
    let mut md = String::new();
    let mut series = Vec::new();
    for q in &study.quantities {
        let rows: Vec<Vec<String>> = (0..q.max_error.len())
            .map(|i| {
                vec![
                    sci(study.values[i]),
                    sci(q.max_error[i]),
                    sci(q.rms_error[i]),
                    sci(q.end_error[i]),
                    study.switches[i].to_string(),
                    format!("{:.3}", study.wall_time_s[i]),
                ]
            })
            .collect();
        md += &format!(
            "**{}** (reference: Richardson extrapolation of the two finest levels, {} = {} and {}, with the three-level order p = {:.2}):\n\n",
            q.name,
            study.parameter,
            sci(study.values[study.values.len() - 2]),
            sci(study.values[study.values.len() - 1]),
            q.richardson_order
        );
        md += &table(
            &[
                &study.parameter,
                "max error",
                "RMS error",
                "error at t_end",
                "switches",
                "wall s",
            ],
            &rows,
        );
        md += &format!(
            "Fitted orders: max **{:.2}**, RMS **{:.2}**, t_end **{:.2}**.\n\n",
            q.fitted_max, q.fitted_rms, q.fitted_end
        );
        for (norm, e, p) in [
            ("max", &q.max_error, q.fitted_max),
            ("RMS", &q.rms_error, q.fitted_rms),
        ] {
            series.push(LogSeries {
                name: format!("{} {norm}", q.name),
                points: study
                    .values
                    .iter()
                    .zip(e.iter())
                    .map(|(&x, &y)| (x, y))
                    .collect(),
                slope: Some(p),
            });
        }
    }
    let file = format!("{stem}.svg");
    log_log(
        &ctx.figure(&file),
        &format!("{what}: convergence in {}", study.parameter),
        &study.parameter,
        "relative error",
        &series,
    )?;
    md += &format!("![{what} convergence in {}]({file})\n\n", study.parameter);
    Ok(Section {
        markdown: md,
        summary: serde_json::to_value(study).expect("serialises"),
    })
}

/// One method of a work-precision chart: (resolution label, wall time, error) per run.
pub struct Method {
    pub name: String,
    pub runs: Vec<(String, f64, f64)>,
}

/// Error against wall time for each method and resolution (`stem`.svg).
pub fn work_precision(
    ctx: &Context,
    stem: &str,
    what: &str,
    error: &str,
    methods: &[Method],
) -> Result<Section> {
    let rows: Vec<Vec<String>> = methods
        .iter()
        .flat_map(|m| {
            m.runs
                .iter()
                .map(|(res, w, e)| vec![m.name.clone(), res.clone(), format!("{w:.4}"), sci(*e)])
        })
        .collect();
    let file = format!("{stem}.svg");
    let series: Vec<LogSeries> = methods
        .iter()
        .map(|m| LogSeries {
            name: m.name.clone(),
            points: m.runs.iter().map(|r| (r.1, r.2)).collect(),
            slope: None,
        })
        .collect();
    log_log(
        &ctx.figure(&file),
        &format!("{what}: work-precision"),
        "wall time (s)",
        error,
        &series,
    )?;
    let summary = json!(methods
        .iter()
        .map(|m| json!({ "method": m.name, "runs": m.runs.iter().map(|r| json!({"resolution": r.0, "wall_time_s": r.1, "error": r.2})).collect::<Vec<_>>() }))
        .collect::<Vec<_>>());
    Ok(Section {
        markdown: format!(
            "Error: {error}.\n\n{}![{what} work-precision]({file})\n\n",
            table(&["method", "resolution", "wall s", "error"], &rows)
        ),
        summary,
    })
}
