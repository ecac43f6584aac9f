//! The bars page: contact end times against the exact 0.2 and 2/7 and the paper's
//! 0.205 and 0.275, Figs. 3-4 redrawn with the exact solution, refinement at the
//! paper's Courant number, the penalty limit, the scikit-fem penalty golden and a
//! work-precision chart.

use super::sections::{self, Method};
use super::{sci, table, Context, Page};
use crate::bars;
use crate::observe::observe;
use crate::parallel;
use crate::penalty_limit;
use pqcontact::error::{Error, Result};
use pqcontact::io::chart::{line_chart, Series};
use pqcontact::scene::{ChatterRemedy, SceneFile};
use serde_json::{json, Value};

/// The two cases with the paper's contact end time (section 5 of the paper).
const CASES: [(&str, &str, f64); 2] = [
    ("bar_impact", "identical bars", 0.205),
    ("bar_impact_dissimilar", "E1 = 49", 0.275),
];

/// Elements per bar of the refinement (Courant number 2, the paper's) and of the
/// work-precision chart.
const LEVELS: [usize; 5] = [40, 80, 160, 320, 640];

/// Penalty stiffnesses of the sweep.
const PENALTIES: [f64; 9] = [1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];

pub fn page(ctx: &Context) -> Result<Page> {
    let mut md = String::new();
    let mut summary = json!({});
    let mut headline = Vec::new();
    let mut rows = Vec::new();
    // the two cases concurrently (and the runs inside each), then in order
    let cases = parallel::try_map(&CASES, |&(name, label, paper)| {
        let mut headline = Vec::new();
        let (raw, file) = ctx.scene(&format!("scenes/{name}.toml"))?;
        let exact = bars::exact_solution(&raw)?;
        let (n, dt) = (raw.bars[0].elements, raw.time.dt);
        let ours = bars::run(&raw, &exact, n, dt)?;
        let mut plain = raw.clone();
        plain.contact_method.remedy = ChatterRemedy::None;
        let plain = bars::run(&plain, &exact, n, dt)?;
        let row = vec![
            label.to_string(),
            format!("{paper}"),
            format!("{:.6}", ours.t_release),
            format!("{:.4}", ours.t_open),
            format!("{:.2}%", 100.0 * ours.release_error / ours.t_release),
            format!(
                "{:.2}%",
                100.0 * (paper - ours.t_release).abs() / ours.t_release
            ),
            format!("{:.4} ({} intervals)", plain.t_open, plain.closed_intervals),
        ];
        headline.push(format!(
            "{label}: contact ends at {:.4} (exact {:.6}, paper {paper})",
            ours.t_open, ours.t_release
        ));
        figure(ctx, name, label, &raw, &file, &exact)?;
        let runs = bars::refinement(&raw, &LEVELS)?;
        let (s_conv, orders) = refinement(ctx, name, label, &runs)?;
        headline.push(format!(
            "{label}: fitted orders in h at Courant 2: interface L2 {:.2}, max {:.2}",
            orders["interface_l2"].as_f64().unwrap_or(f64::NAN),
            orders["interface_max"].as_f64().unwrap_or(f64::NAN)
        ));
        let mut smooth = raw.clone();
        smooth.contact_method.remedy = ChatterRemedy::MassRedistribution;
        let sweep = penalty_limit::sweep(&smooth, &file, dt, &PENALTIES, &bars::probe)?;
        headline.push(format!(
            "{label}: penalty -> PQP at rate {:.3} in 1/eps",
            sweep.fitted_rate
        ));
        let s_pen = sections::penalty(ctx, &format!("{name}_penalty"), label, &sweep)?;
        let s_wp = work_precision(ctx, name, label, &raw, &exact)?;
        let md = format!(
            "## {label} (`{file}`)\n\n![Fig. redrawn]({name}_interface.svg)\n\n### Refinement at the paper's Courant number (2), against the exact solution\n\n{s_conv}### Penalty limit ({} elements, dt = {dt}, mass redistribution for both laws: no chatter)\n\nQuantities: both interface displacements at every step; error: max over both.\n\n{}### Work-precision\n\n{}",
            n, s_pen.markdown, s_wp.markdown
        );
        let data = json!({
            "paper_contact_end": paper,
            "paper_discretisation": ours,
            "plain_newmark": plain,
            "refinement": runs,
            "fitted_orders": orders,
            "penalty_limit": s_pen.summary,
            "work_precision": s_wp.summary,
        });
        Ok((row, headline, md, data))
    })?;
    for ((name, _, _), (row, lines, section, data)) in CASES.iter().zip(cases) {
        rows.push(row);
        headline.extend(lines);
        md += &section;
        summary[*name] = data;
    }
    let golden = golden(ctx)?;
    md = format!(
        "## Contact end time\n\nPaper discretisation: 40 elements per bar, dt = 0.005; ours with the scenes' remedy (mass redistribution, consistent mass). The contact end is the first step time at which the contact is open again.\n\n{}{}\n{md}",
        table(
            &["case", "paper", "exact", "ours", "our error", "paper's error", "plain Newmark (chatter)"],
            &rows
        ),
        golden.0
    );
    summary["golden"] = golden.1;
    Ok(Page {
        markdown: md,
        summary,
        headline,
    })
}

/// The paper's Fig. 3 / 4: interface displacements against time, with the exact ones.
fn figure(
    ctx: &Context,
    name: &str,
    label: &str,
    raw: &SceneFile,
    file: &str,
    exact: &crate::exact::bar_impact::ExactSolution,
) -> Result<()> {
    let o = observe(raw, file, raw.time.dt, &bars::probe)?;
    let mut series = Vec::new();
    for (q, node) in ["bar1.end", "bar2.start"].iter().enumerate() {
        series.push(Series {
            name: format!("{node} (PQP)"),
            points: o.against_time(&o.histories[q]),
        });
    }
    let fine: Vec<f64> = (0..=800)
        .map(|k| k as f64 * raw.time.t_end / 800.0)
        .collect();
    for (q, node) in ["bar1.end", "bar2.start"].iter().enumerate() {
        series.push(Series {
            name: format!("{node} exact"),
            points: fine
                .iter()
                .map(|&t| {
                    let (a, b) = exact.interface_displacement(t);
                    (t, if q == 0 { a } else { b })
                })
                .collect(),
        });
    }
    line_chart(
        &ctx.figure(&format!("{name}_interface.svg")),
        &format!(
            "{label}: interface displacements (paper Fig. {})",
            if name == "bar_impact" { 3 } else { 4 }
        ),
        "u",
        &series,
    )
}

/// The refinement table and chart; returns the Markdown and the fitted orders.
fn refinement(
    ctx: &Context,
    name: &str,
    label: &str,
    runs: &[bars::BarRun],
) -> Result<(String, Value)> {
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|r| {
            vec![
                r.elements.to_string(),
                sci(r.dt),
                r.closed_intervals.to_string(),
                format!("{:.6}", r.t_open),
                sci(r.release_error),
                sci(r.interface_l2_error),
                sci(r.interface_max_error),
                sci(r.velocity_error),
                format!("{:.4}", r.wall_time_s),
            ]
        })
        .collect();
    let floor = |e: f64| e.max(1e-300);
    let orders = json!({
        "release": bars::fitted_order(runs, |r| floor(r.release_error)),
        "interface_l2": bars::fitted_order(runs, |r| r.interface_l2_error),
        "interface_max": bars::fitted_order(runs, |r| r.interface_max_error),
        "velocity": bars::fitted_order(runs, |r| r.velocity_error),
    });
    let h = |r: &bars::BarRun| 10.0 / r.elements as f64;
    let series: Vec<super::charts::LogSeries> = [
        ("release time", "release", 0),
        ("interface L2", "interface_l2", 1),
        ("interface max", "interface_max", 2),
        ("velocity", "velocity", 3),
    ]
    .iter()
    .map(|&(label, key, k)| super::charts::LogSeries {
        name: label.into(),
        points: runs
            .iter()
            .map(|r| {
                (
                    h(r),
                    [
                        r.release_error,
                        r.interface_l2_error,
                        r.interface_max_error,
                        r.velocity_error,
                    ][k],
                )
            })
            .collect(),
        slope: orders[key].as_f64(),
    })
    .collect();
    let file = format!("{name}_refinement.svg");
    super::charts::log_log(
        &ctx.figure(&file),
        &format!("{label}: errors against the exact solution"),
        "h",
        "error",
        &series,
    )?;
    let md = format!(
        "{}Fitted orders in h (dt = h/(2c)): release time {:.2}, interface L2 **{:.2}**, interface max **{:.2}**, velocity {:.2} (the interface displacement has kinks at impact and release: a second-order scheme converges at a reduced rate there).\n\n![{label} refinement]({file})\n\n",
        table(&["elements", "dt", "intervals", "t_open", "release error", "interface L2", "interface max", "velocity error / v0", "wall s"], &rows),
        orders["release"].as_f64().unwrap_or(f64::NAN),
        orders["interface_l2"].as_f64().unwrap_or(f64::NAN),
        orders["interface_max"].as_f64().unwrap_or(f64::NAN),
        orders["velocity"].as_f64().unwrap_or(f64::NAN),
    );
    Ok((md, orders))
}

/// Interface L2 error against the exact solution and wall time: PQP with each remedy
/// and the penalty law at two stiffnesses, at the refinement levels up to 320.
fn work_precision(
    ctx: &Context,
    name: &str,
    label: &str,
    raw: &SceneFile,
    exact: &crate::exact::bar_impact::ExactSolution,
) -> Result<sections::Section> {
    let variants: Vec<(String, ChatterRemedy, Option<f64>)> = vec![
        ("PQP, no remedy".into(), ChatterRemedy::None, None),
        (
            "PQP, mass redistribution".into(),
            ChatterRemedy::MassRedistribution,
            None,
        ),
        (
            "PQP, contact-stabilised".into(),
            ChatterRemedy::ContactStabilized,
            None,
        ),
        (
            "penalty 1e4, mass redistribution".into(),
            ChatterRemedy::MassRedistribution,
            Some(1e4),
        ),
        (
            "penalty 1e6, mass redistribution".into(),
            ChatterRemedy::MassRedistribution,
            Some(1e6),
        ),
    ];
    let (n0, dt0) = (raw.bars[0].elements, raw.time.dt);
    let methods = parallel::try_map(&variants, |(m, remedy, eps)| {
        let mut r = raw.clone();
        r.contact_method.remedy = *remedy;
        r.contact_method.set_penalty(*eps);
        let runs = parallel::try_map(&LEVELS[..4], |&n| {
            let run = bars::run(&r, exact, n, dt0 * n0 as f64 / n as f64)?;
            Ok((format!("{n} el."), run.wall_time_s, run.interface_l2_error))
        })?;
        Ok(Method {
            name: m.clone(),
            runs,
        })
    })?;
    sections::work_precision(
        ctx,
        &format!("{name}_work_precision"),
        label,
        "interface displacement L2 error / max |u| against the exact solution",
        &methods,
    )
}

/// Our penalty run of references/scenes/bar_penalty.toml against its scikit-fem and
/// DOLFINx golden histories (docs/penalty.md): the independent-code reference value.
fn golden(ctx: &Context) -> Result<(String, Value)> {
    let (raw, file) = ctx.scene("references/scenes/bar_penalty.toml")?;
    let o = observe(&raw, &file, raw.time.dt, &bars::probe)?;
    let mut rows = Vec::new();
    let mut out = json!({});
    for tool in ["skfem", "dolfinx"] {
        let path = ctx
            .root
            .join(format!("references/golden/bar_penalty_{tool}.json"));
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let g: Value = serde_json::from_str(&text)
            .map_err(|e| Error::Model(format!("{}: {e}", path.display())))?;
        let mut worst = 0.0f64;
        for (q, key) in ["bar1.end.u", "bar2.start.u"].iter().enumerate() {
            let reference: Vec<f64> = g["history"][key]
                .as_array()
                .ok_or_else(|| Error::Model(format!("{}: no history '{key}'", path.display())))?
                .iter()
                .map(|v| v.as_f64().unwrap_or(f64::NAN))
                .collect();
            worst = worst.max(
                crate::fit::max_difference(&o.histories[q], &reference)
                    / crate::fit::max_abs(&reference),
            );
        }
        rows.push(vec![
            tool.to_string(),
            g["version"].as_str().unwrap_or("").to_string(),
            sci(worst),
        ]);
        out[tool] = json!(worst);
    }
    Ok((
        format!(
            "Reference code check: the penalty model (`{file}`, eps = {}, plain Newmark) against the independent codes' histories of both interface displacements (max relative difference):\n\n{}",
            raw.contact_method.penalty.unwrap_or(f64::NAN),
            table(&["code", "version", "max relative difference"], &rows)
        ),
        out,
    ))
}
