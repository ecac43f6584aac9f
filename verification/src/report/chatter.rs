//! The chatter map page (issue 15, item 3): where each method chatters on the two-bar
//! family, the method to pick per region, and the paper's own reading (study:
//! crate::chatter).

use super::charts::{cell_maps, CellPanel};
use super::{table, Context, Page};
use crate::chatter::{
    self, Cell, Map, Outcome, Reading, Region, Scheme, Verdict, ACCEPTANCE_COURANT,
    ENERGY_TOLERANCE, PAPER_H, PENALTY_FACTOR, RELEASE_STEPS, RUN_SPAN,
};
use plotters::style::RGBColor;
use pqcontact::error::Result;
use serde_json::json;

/// Colour and meaning of each verdict on the maps.
fn colour(v: Verdict) -> RGBColor {
    match v {
        Verdict::Accepted => RGBColor(60, 170, 80),
        Verdict::Inaccurate => RGBColor(235, 205, 70),
        Verdict::Chatter => RGBColor(245, 140, 50),
        Verdict::HeavyChatter => RGBColor(205, 45, 45),
        Verdict::Failed => RGBColor(160, 160, 160),
    }
}

const KEY: [(Verdict, &str); 5] = [
    (Verdict::Accepted, "accepted"),
    (
        Verdict::Inaccurate,
        "1 interval, release > 3 dt or energy > 1%",
    ),
    (Verdict::Chatter, "1 spurious opening"),
    (Verdict::HeavyChatter, "2+ spurious openings"),
    (Verdict::Failed, "failed / diverged"),
];

/// File name of a method's map.
fn slug(m: Scheme) -> String {
    format!("chatter_{}.svg", m.slug())
}

fn ratio(r: f64) -> String {
    if r < 1.0 {
        format!("1/{}", (1.0 / r).round())
    } else {
        format!("{r}")
    }
}

/// Writes one SVG per method: panels for each mesh (rows) and Courant number (columns),
/// cells over (Z1/Z2, L1/L2) coloured by verdict with the number of closed intervals.
fn charts(ctx: &Context, map: &Map) -> Result<()> {
    let g = &map.grid;
    let key: Vec<(RGBColor, &str)> = KEY.iter().map(|(v, s)| (colour(*v), *s)).collect();
    for &m in &g.methods {
        let panels: Vec<Vec<CellPanel>> = g
            .refinements
            .iter()
            .map(|&f| {
                g.courants
                    .iter()
                    .map(|&c| CellPanel {
                        title: format!("h0/{f}, Courant {c}"),
                        columns: g.impedance_ratios.iter().map(|&z| ratio(z)).collect(),
                        rows: g.length_ratios.iter().map(|&l| ratio(l)).collect(),
                        cells: g
                            .length_ratios
                            .iter()
                            .map(|&l| {
                                g.impedance_ratios
                                    .iter()
                                    .map(|&z| match map.cell(m, z, l, c, f) {
                                        Some(cell) => (colour(cell.verdict()), intervals(cell)),
                                        None => (RGBColor(255, 255, 255), String::new()),
                                    })
                                    .collect()
                            })
                            .collect(),
                    })
                    .collect()
            })
            .collect();
        cell_maps(
            &ctx.figure(&slug(m)),
            &format!("{}: closed intervals (exact 1)", m.label()),
            "Z1/Z2",
            "L1/L2",
            &panels,
            &key,
        )?;
    }
    Ok(())
}

fn intervals(c: &Cell) -> String {
    match &c.outcome {
        Outcome::Ran {
            closed_intervals, ..
        } => closed_intervals.to_string(),
        Outcome::Failed { .. } => "F".into(),
    }
}

fn pct(x: f64) -> String {
    format!("{:+.2}%", 100.0 * x)
}

fn steps(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.1}")
    } else {
        "no release".into()
    }
}

/// The page's Markdown without the figures (also what `chatter` prints).
pub fn markdown(map: &Map, reading: &[Reading]) -> String {
    let g = &map.grid;
    let runs = map.cells.len();
    let mut md = format!(
        "Every method of the comparison on the two-bar family of the paper's second case: bar 2 the paper's (L2 = 10, E2 = 100, rho = 0.01, at rest), bar 1 striking at v0 = 0.1 with the same density, L1 = (L1/L2) L2 and E1 = (Z1/Z2)^2 E2 (so Z1/Z2 = c1/c2; E1 = 49 is Z1/Z2 = 0.7). Exact answers by characteristics (verification/src/exact/bar_impact.rs): one closed interval for every pair, ending at the short bar's round trip if it is the softer one, else at the long bar's. Both bars have the same element size h = h0/f (h0 = {PAPER_H}, the paper's), consistent mass (central differences: lumped), dt = Courant x h / c_max. Runs cover [0, {RUN_SPAN} x release]. Penalty methods: eps = {PENALTY_FACTOR} E_max A / h. Grid: Z1/Z2 and L1/L2 in {{{}}}, Courant {{{}}}, f in {{{}}} (f = 16 at Courant 2 only); {runs} runs in {:.0} s (release build, the runs in parallel on the shared 2-core machine).\n\n",
        g.impedance_ratios.iter().map(|&r| ratio(r)).collect::<Vec<_>>().join(", "),
        g.courants.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(", "),
        g.refinements.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(", "),
        map.wall_time_s,
    );
    md += &format!("Acceptance (issue 15): the exact number of closed intervals, the release within {RELEASE_STEPS} dt of the exact one, and |energy error| below {}% (kinetic + strain at the end against the initial; every phase of this problem is smooth except the impact and the release), at Courant <= {ACCEPTANCE_COURANT}. Release error: the distance of the last opening from the exact release over dt, positive when late; where the exact bars touch with zero force before the gap opens (Z1 = Z2, L1 != L2: from the short bar's round trip to the long bar's) an opening anywhere in that window counts as exact. Velocity errors: the bars' mean velocities at the end against the exact post-impact ones, over v0.\n\n", 100.0 * ENERGY_TOLERANCE);

    md += "A check of the whole chain: with L1 = L2 the bars have equal masses, and the pair Z1/Z2 = z is the mirror image of 1/z with time scaled by the wave-speed ratio (dt scales with it, h is the same), so the PQP and Moreau-Jean rows of (z, 1) and (1/z, 1) agree to round-off.\n\n## Per method, over the whole grid\n\n";
    let mut rows = Vec::new();
    for &m in &g.methods {
        for (label, low) in [("<= 2", true), ("4", false)] {
            let cells: Vec<&Cell> = map
                .cells
                .iter()
                .filter(|c| c.method == m && (c.courant <= ACCEPTANCE_COURANT) == low)
                .collect();
            let n = |v: Verdict| cells.iter().filter(|c| c.verdict() == v).count();
            rows.push(vec![
                m.label().to_string(),
                label.to_string(),
                cells.len().to_string(),
                n(Verdict::Accepted).to_string(),
                n(Verdict::Inaccurate).to_string(),
                n(Verdict::Chatter).to_string(),
                n(Verdict::HeavyChatter).to_string(),
                n(Verdict::Failed).to_string(),
            ]);
        }
    }
    md += &table(
        &[
            "method",
            "Courant",
            "runs",
            "accepted",
            "1 interval, inaccurate",
            "1 spurious opening",
            "2+ spurious",
            "failed",
        ],
        &rows,
    );

    md += "## Which method to pick, per region (Courant <= 2, every mesh)\n\n";
    md += "Ranked by accepted runs, then fewest failures, fewest chattering runs, smallest worst energy error. Worst figures are over the region's runs that completed.\n\n";
    let mut rows = Vec::new();
    let mut unmet = Vec::new();
    for region in Region::ALL {
        let scores = chatter::region_scores(map, region);
        let (best, next) = (&scores[0], scores.get(1));
        if best.accepted < best.cells {
            unmet.push(format!(
                "{} ({}: {} of {})",
                region.label(),
                best.method.label(),
                best.accepted,
                best.cells
            ));
        }
        rows.push(vec![
            region.label(),
            best.method.label().to_string(),
            format!("{} / {}", best.accepted, best.cells),
            best.chattering.to_string(),
            best.max_intervals.to_string(),
            steps(best.max_release_error_steps),
            format!("{:.2}%", 100.0 * best.max_energy_error),
            format!("{:.2}%", 100.0 * best.max_velocity_error),
            next.map_or(String::new(), |s| {
                format!("{} ({} / {})", s.method.label(), s.accepted, s.cells)
            }),
        ]);
    }
    md += &table(
        &[
            "region",
            "pick",
            "accepted",
            "chattering runs",
            "max intervals",
            "max |release error| / dt",
            "max |energy error|",
            "max velocity error / v0",
            "runner-up (accepted)",
        ],
        &rows,
    );
    if unmet.is_empty() {
        md += "Every region has a method that meets the acceptance on all its runs.\n\n";
    } else {
        md += &format!(
            "**Where no existing scheme meets the acceptance** (best method, accepted runs): {}.\n\n",
            unmet.join("; ")
        );
    }

    md += "## The paper's mesh at Courant 2 (h0, dt = 2 h0 / c_max)\n\nPer pair and method: closed intervals / release error in dt / energy error.\n\n";
    let mut header = vec!["Z1/Z2".to_string(), "L1/L2".to_string()];
    header.extend(g.methods.iter().map(|m| m.label().to_string()));
    let mut rows = Vec::new();
    for &z in &g.impedance_ratios {
        for &l in &g.length_ratios {
            let mut row = vec![ratio(z), ratio(l)];
            for &m in &g.methods {
                row.push(match map.cell(m, z, l, 2.0, 1).map(|c| &c.outcome) {
                    Some(Outcome::Ran {
                        closed_intervals,
                        release_error_steps,
                        energy_error,
                        ..
                    }) => format!(
                        "{closed_intervals} / {} / {}",
                        release_error_steps.map_or("-".into(), |e| format!("{e:+.1}")),
                        pct(*energy_error)
                    ),
                    Some(Outcome::Failed { .. }) => "failed".into(),
                    None => "-".into(),
                });
            }
            rows.push(row);
        }
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    md += &table(&header, &rows);

    md += "## Refinement: accepted runs per mesh (Courant <= 2)\n\n";
    let mut header = vec!["method".to_string()];
    header.extend(g.refinements.iter().map(|f| format!("h0/{f}")));
    let rows: Vec<Vec<String>> = g
        .methods
        .iter()
        .map(|&m| {
            let mut row = vec![m.label().to_string()];
            for &f in &g.refinements {
                let cells: Vec<&Cell> = map
                    .cells
                    .iter()
                    .filter(|c| {
                        c.method == m && c.refinement == f && c.courant <= ACCEPTANCE_COURANT
                    })
                    .collect();
                let ok = cells
                    .iter()
                    .filter(|c| c.verdict() == Verdict::Accepted)
                    .count();
                let one = cells
                    .iter()
                    .filter(|c| matches!(c.verdict(), Verdict::Accepted | Verdict::Inaccurate))
                    .count();
                row.push(format!("{ok} / {} (1 interval: {one})", cells.len()));
            }
            row
        })
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    md += &table(&header, &rows);

    md += &paper_reading(reading);
    md
}

/// The paper's reading: which runs reproduce 0.205 (identical bars) and 0.275 (E1 = 49).
fn paper_reading(reading: &[Reading]) -> String {
    let mut md = String::from("## The paper's own reading: which scheme gives 0.205 and 0.275\n\nThe paper's two cases at its discretisation (40 elements per bar, dt = 0.005, Courant 2), last opening of the contact (exact: 0.2 and 2/7 = 0.285714). PQP Newmark with gamma > 1/2 takes beta = (gamma + 1/2)^2 / 4.\n\n");
    let mut rows = Vec::new();
    let mut schemes: Vec<(&str, &str)> = Vec::new();
    for r in reading {
        if !schemes.contains(&(r.scheme.as_str(), r.mass.as_str())) {
            schemes.push((r.scheme.as_str(), r.mass.as_str()));
        }
    }
    let find = |e1: f64, s: &str, m: &str| {
        reading
            .iter()
            .find(|r| r.e1 == e1 && r.scheme == s && r.mass == m)
    };
    let show = |r: Option<&Reading>| {
        r.map_or("-".into(), |r| {
            format!(
                "{} / {} / {}",
                r.closed_intervals,
                r.t_open.map_or("-".into(), |t| format!("{t:.3}")),
                pct(r.energy_error)
            )
        })
    };
    let hits = |e1: f64, target: f64| -> Vec<String> {
        reading
            .iter()
            .filter(|r| r.e1 == e1 && r.t_open.is_some_and(|t| (t - target).abs() < 1e-9))
            .map(|r| {
                format!(
                    "{} ({} mass, {} interval(s))",
                    r.scheme, r.mass, r.closed_intervals
                )
            })
            .collect()
    };
    for (s, m) in &schemes {
        rows.push(vec![
            s.to_string(),
            m.to_string(),
            show(find(100.0, s, m)),
            show(find(49.0, s, m)),
        ]);
    }
    md += &table(
        &[
            "scheme",
            "mass",
            "identical: intervals / last opening / energy",
            "E1 = 49: intervals / last opening / energy",
        ],
        &rows,
    );
    let both: Vec<String> = schemes
        .iter()
        .filter(|(s, m)| {
            let at = |e1, t: f64| {
                find(e1, s, m).is_some_and(|r| {
                    r.closed_intervals == 1 && r.t_open.is_some_and(|o| (o - t).abs() < 1e-9)
                })
            };
            at(100.0, 0.205) && at(49.0, 0.275)
        })
        .map(|(s, m)| format!("{s} ({m} mass)"))
        .collect();
    let list = |v: Vec<String>| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join("; ")
        }
    };
    md += &format!(
        "0.205 (identical bars): {}.\n\n0.275 (E1 = 49): {}.\n\nBoth figures at once, each with one closed interval: {}.\n\n",
        list(hits(100.0, 0.205)),
        list(hits(49.0, 0.275)),
        list(both)
    );
    md
}

/// Builds the page: runs the full map and the paper's reading, draws one map per method.
pub fn page(ctx: &Context) -> Result<Page> {
    let (base, _) = ctx.scene("scenes/bar_impact.toml")?;
    let map = chatter::map(&base, &chatter::Grid::full())?;
    let reading = chatter::paper_reading(&base)?;
    charts(ctx, &map)?;
    let mut md = markdown(&map, &reading);
    md += "## Maps\n\nPer method: rows h0, h0/4, h0/16, columns Courant 0.5, 1, 2, 4; in each panel Z1/Z2 along x, L1/L2 along y; the number is the closed intervals (exact: 1), F a failed run (for central differences: diverged above their critical step); blank: not run.\n\n";
    for &m in &map.grid.methods {
        md += &format!("### {}\n\n![{}]({})\n\n", m.label(), m.label(), slug(m));
    }
    let accepted = |m: Scheme| {
        map.cells
            .iter()
            .filter(|c| c.method == m && c.courant <= ACCEPTANCE_COURANT)
            .fold((0, 0), |(a, n), c| {
                (a + usize::from(c.verdict() == Verdict::Accepted), n + 1)
            })
    };
    let headline: Vec<String> = map
        .grid
        .methods
        .iter()
        .map(|&m| {
            let (a, n) = accepted(m);
            format!(
                "{}: {a} of {n} runs at Courant <= 2 meet the acceptance",
                m.label()
            )
        })
        .collect();
    // Every cell goes to chatter.json (1800 runs); summary.json keeps the tables' numbers.
    let data = ctx.out.join("chatter.json");
    let all = json!({ "map": map, "paper_reading": reading });
    let text = serde_json::to_string_pretty(&all).expect("serialises");
    std::fs::write(&data, text).map_err(|e| pqcontact::error::Error::io(&data, e))?;
    md += "Every run's figures: [chatter.json](chatter.json) (the output of `pqcontact-verification chatter --json`).\n\n";
    let regions: Vec<_> = Region::ALL
        .iter()
        .map(|&r| json!({ "region": r.label(), "scores": chatter::region_scores(&map, r) }))
        .collect();
    Ok(Page {
        markdown: md,
        summary: json!({
            "grid": map.grid,
            "runs": map.cells.len(),
            "wall_time_s": map.wall_time_s,
            "regions": regions,
            "paper_reading": reading,
            "cells": "chatter.json",
        }),
        headline,
    })
}
