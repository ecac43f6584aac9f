//! The LCP robustness page (issue 6, item 4): per source, every solver's counts of
//! solved / failed / not applicable, its largest residual, mean iterations and time,
//! and which solver fails where and why, written from the counts.

use super::{sci, table, Context, Page};
use crate::lcp_robustness::{self, Outcome, SourceResult, Tally};
use pqcontact::error::Result;
use serde_json::json;

pub fn page(ctx: &Context) -> Result<Page> {
    let results = lcp_robustness::run(&ctx.root)?;
    let mut md = String::from(
        "Every LCP solver of src/lcp (default settings) on the per-step LCPs `w = M z + q` exported by `Simulation::with_lcp_export` from every shipped scene, and on the Siconos test collections (references/siconos; FC2D files converted to LCPs by `Fc2d::to_lcp`, n = 4 nc). Solved: status `Solved` (each solver checks its own residual: 1e-10 for lemke, qp, enumeration and robust, 1e-12 for pgs); the residual is the relative complementarity residual of src/lcp/mod.rs, for `nsgs (fc2d)` the Coulomb residual of src/lcp/fc2d.rs (tolerance 1e-10). Not applicable: qp on non-symmetric M (relative tolerance 1e-12), enumeration for n > 16, lemke-howson without the bimatrix-game structure. Iterations: pivots (lemke, lemke-howson, robust: total over its stages), sweeps (pgs, nsgs), interior-point iterations (qp), bases examined (enumeration).\n\n",
    );
    let mut headline = Vec::new();
    md += "## Which solver fails where, and why\n\n";
    for line in findings(&results) {
        md += &format!("- {line}\n");
    }
    md += "\n";
    for r in &results {
        md += &format!(
            "## {}\n\n{}. {} LCPs, n up to {}.\n\n",
            r.name, r.note, r.problems, r.max_n
        );
        md += &tally_table(&r.tallies);
        if r.name.starts_with("siconos") {
            md += &per_problem_table(r);
        }
    }
    let robust_fail: usize = results
        .iter()
        .filter_map(|r| r.tallies.iter().find(|t| t.solver == "robust"))
        .map(Tally::failures)
        .sum();
    let total: usize = results.iter().map(|r| r.problems).sum();
    headline.push(format!(
        "{total} LCPs from {} sources; robust fails on {robust_fail}",
        results.len()
    ));
    headline.extend(findings(&results).into_iter().take(3));
    let summary = json!(results
        .iter()
        .map(|r| (r.name.clone(), json!({ "note": r.note, "problems": r.problems, "max_n": r.max_n, "tallies": r.tallies })))
        .collect::<serde_json::Map<_, _>>());
    Ok(Page {
        markdown: md,
        summary,
        headline,
    })
}

fn tally_table(tallies: &[Tally]) -> String {
    let rows: Vec<Vec<String>> = tallies
        .iter()
        .map(|t| {
            vec![
                t.solver.clone(),
                t.solved.to_string(),
                counts(t.failures(), &t.failed),
                counts(t.inapplicable(), &t.not_applicable),
                if t.solved > 0 {
                    sci(t.max_residual)
                } else {
                    "-".into()
                },
                if t.solved > 0 {
                    format!("{:.1}", t.mean_iterations)
                } else {
                    "-".into()
                },
                t.failed_residuals
                    .map_or("-".into(), |[lo, hi]| format!("{} .. {}", sci(lo), sci(hi))),
                format!("{:.3}", t.seconds),
            ]
        })
        .collect();
    table(
        &[
            "solver",
            "solved",
            "failed (why)",
            "not applicable (why)",
            "max residual (solved)",
            "mean iterations (solved)",
            "residual (failed)",
            "time [s]",
        ],
        &rows,
    ) + &coulomb_line(tallies)
}

/// For FC2D sources: the largest Coulomb residual of the reactions of the LCP solutions.
fn coulomb_line(tallies: &[Tally]) -> String {
    let parts: Vec<String> = tallies
        .iter()
        .filter_map(|t| {
            t.max_coulomb_residual
                .map(|c| format!("{} {}", t.solver, sci(c)))
        })
        .collect();
    if parts.is_empty() {
        return String::new();
    }
    format!(
        "Largest Coulomb residual (src/lcp/fc2d.rs) of the reactions r = (z_n, z_t+ - z_t-) of the solved LCPs: {}.\n\n",
        parts.join(", ")
    )
}

fn counts(total: usize, by: &std::collections::BTreeMap<String, usize>) -> String {
    if total == 0 {
        return "0".into();
    }
    let why: Vec<String> = by.iter().map(|(k, v)| format!("{v} {k}")).collect();
    format!("{total} ({})", why.join(", "))
}

/// One row per problem, one column per solver: the residual if solved, else the reason.
fn per_problem_table(r: &SourceResult) -> String {
    let solvers: Vec<&str> = r.tallies.iter().map(|t| t.solver.as_str()).collect();
    let mut header = vec!["problem", "n"];
    header.extend(&solvers);
    let mut problems: Vec<&str> = Vec::new();
    for rec in &r.records {
        if !problems.contains(&rec.problem.as_str()) {
            problems.push(&rec.problem);
        }
    }
    let rows: Vec<Vec<String>> = problems
        .iter()
        .map(|p| {
            let recs: Vec<_> = r.records.iter().filter(|x| x.problem == *p).collect();
            let mut row = vec![p.to_string(), recs[0].n.to_string()];
            for s in &solvers {
                row.push(
                    match recs.iter().find(|x| x.solver == *s).map(|x| &x.outcome) {
                        Some(Outcome::Solved { residual, .. }) => sci(*residual),
                        Some(Outcome::Failed { reason, residual }) => {
                            format!("**{reason}** ({})", sci(*residual))
                        }
                        Some(Outcome::NotApplicable { .. }) => "n/a".into(),
                        None => "-".into(),
                    },
                );
            }
            row
        })
        .collect();
    table(&header, &rows)
}

/// The "which solver fails where, and why" lines, from the tallies: per solver, the
/// sources where it failed with the failure reasons and the residual range of the
/// points it returned, or that it never failed; and how it did on non-symmetric M.
fn findings(results: &[SourceResult]) -> Vec<String> {
    let mut solvers: Vec<&str> = Vec::new();
    for r in results {
        for t in &r.tallies {
            if !solvers.contains(&t.solver.as_str()) {
                solvers.push(&t.solver);
            }
        }
    }
    solvers
        .iter()
        .map(|s| {
            let mut fails = Vec::new();
            let (mut solved, mut applicable) = (0, 0);
            for r in results {
                let Some(t) = r.tallies.iter().find(|t| t.solver == *s) else {
                    continue;
                };
                solved += t.solved;
                applicable += t.solved + t.failures();
                if let Some([lo, hi]) = t.failed_residuals {
                    fails.push(format!(
                        "{} {}, residual of the points returned {} .. {}",
                        r.name,
                        counts(t.failures(), &t.failed),
                        sci(lo),
                        sci(hi)
                    ));
                }
            }
            let (mut ns_solved, mut ns_run) = (0, 0);
            for rec in results.iter().flat_map(|r| &r.records) {
                if rec.solver == *s && !rec.symmetric {
                    match rec.outcome {
                        Outcome::Solved { .. } => (ns_solved, ns_run) = (ns_solved + 1, ns_run + 1),
                        Outcome::Failed { .. } => ns_run += 1,
                        Outcome::NotApplicable { .. } => {}
                    }
                }
            }
            let mut line = if fails.is_empty() {
                format!("**{s}** solves all {applicable} LCPs it applies to")
            } else {
                format!(
                    "**{s}** solves {solved} of the {applicable} LCPs it applies to; it fails on {}",
                    fails.join("; ")
                )
            };
            if ns_run > 0 {
                line += &format!(" (non-symmetric M: {ns_solved} of {ns_run} solved)");
            }
            line + "."
        })
        .collect()
}
