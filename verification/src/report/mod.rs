//! `report`: one Markdown page per paper example with SVG figures, an index and
//! `summary.json` holding every number of the pages (issue 5, items 4-6).

mod bars;
pub mod charts;
pub mod chatter;
mod h_structure;
mod lcp;
mod methods;
pub mod performance;
mod punch;
mod rigid;
mod sections;

use crate::parallel;
use pqcontact::error::{Error, Result};
use pqcontact::scene::SceneFile;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The pages, in order: (name, title): the examples, the methods compared, the LCP solvers.
pub const EXAMPLES: [(&str, &str); 8] = [
    ("bars", "Two-bar impact (paper Table 1, Figs. 3-4)"),
    (
        "h_structure",
        "H structure (paper Fig. 5, Table 2, Figs. 6-7)",
    ),
    ("punch", "Rigid triangular punch (paper Figs. 8-10)"),
    (
        "methods",
        "Methods compared: work-precision, stability maps, the one table",
    ),
    (
        "lcp",
        "LCP solver robustness: exported per-step LCPs and Siconos collections",
    ),
    (
        "performance",
        "Performance against scikit-fem and DOLFINx on the same scenes",
    ),
    (
        "chatter",
        "The chatter map: every method on the two-bar family against the exact solution",
    ),
    (
        "rigid",
        "Rigid-body problems: pqcontact rigid and FE, and rapier, against exact solutions",
    ),
];

/// One report page: its Markdown, the numbers behind it, and headline lines for
/// the index.
pub struct Page {
    pub markdown: String,
    pub summary: Value,
    pub headline: Vec<String>,
}

/// Where a page writes: the report folder, and the shipped scenes.
pub struct Context {
    pub out: PathBuf,
    pub root: PathBuf,
}

impl Context {
    /// Loads `scenes/<name>.toml` (or another path under the repository root).
    pub fn scene(&self, relative: &str) -> Result<(SceneFile, String)> {
        let path = self.root.join(relative);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        Ok((SceneFile::parse(&text, relative)?, relative.to_string()))
    }

    /// Path of a figure in the report folder.
    pub fn figure(&self, name: &str) -> PathBuf {
        self.out.join(name)
    }
}

/// Builds the pages of `cases` (all examples when empty) into `out`, then rewrites
/// `index.md` and `summary.json` (keeping the entries of examples not rebuilt).
pub fn write(out: &Path, root: &Path, cases: &[String]) -> Result<()> {
    for c in cases {
        if !EXAMPLES.iter().any(|e| e.0 == c) {
            let known: Vec<&str> = EXAMPLES.iter().map(|e| e.0).collect();
            return Err(Error::Model(format!(
                "report: unknown example '{c}' (known: {})",
                known.join(", ")
            )));
        }
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let ctx = Context {
        out: out.to_path_buf(),
        root: root.to_path_buf(),
    };
    let summary_path = out.join("summary.json");
    let mut summary: Value = std::fs::read_to_string(&summary_path)
        .ok()
        .and_then(|s| serde_json::from_str(&s).ok())
        .unwrap_or_else(|| json!({}));
    let selected: Vec<(&str, &str)> = EXAMPLES
        .into_iter()
        .filter(|(name, _)| cases.is_empty() || cases.iter().any(|c| c == name))
        .collect();
    // The pages are independent: built concurrently, the longest first (their runs
    // in the same pool, crate::parallel), then written in order. The performance
    // page, which times engines against each other when it measures, is built alone,
    // after the others, so no other run shares the machine with it.
    let start = Instant::now();
    let mut built = parallel::map_longest_first(
        &selected,
        |&(name, _)| page_cost(name),
        |&(name, _)| format!("page {name}"),
        |&(name, _)| (!TIMED_PAGES.contains(&name)).then(|| build(&ctx, name, cases)),
    );
    for (slot, &(name, _)) in built.iter_mut().zip(&selected) {
        slot.get_or_insert_with(|| build(&ctx, name, cases));
    }
    let wall = start.elapsed().as_secs_f64();
    for (&(name, title), (page, seconds)) in selected.iter().zip(built.into_iter().flatten()) {
        let page = page?;
        let md = format!(
            "# {title}\n\n{}\n---\nBuilt by `cargo run --release -p pqcontact-verification -- report {name}` in {seconds:.1} s.\n",
            page.markdown
        );
        let path = out.join(format!("{name}.md"));
        std::fs::write(&path, md).map_err(|e| Error::io(&path, e))?;
        summary[name] = json!({ "title": title, "build_seconds": seconds, "headline": page.headline, "data": page.summary });
        eprintln!("report: {name} in {seconds:.1} s");
    }
    eprintln!(
        "report: {} page(s) in {wall:.1} s on {} thread(s)",
        selected.len(),
        rayon::current_num_threads()
    );
    let text = serde_json::to_string_pretty(&summary).expect("serialises");
    std::fs::write(&summary_path, text).map_err(|e| Error::io(&summary_path, e))?;
    crate::profile::print();
    write_index(out, &summary)
}

/// Pages whose wall times compare engines: built alone (see [`write`]).
const TIMED_PAGES: [&str; 1] = ["performance"];

/// A page's cost for scheduling only (the longest first): its share of the full
/// report's run time (release, 2 threads, 2026-12-18; rounded).
fn page_cost(name: &str) -> f64 {
    match name {
        "chatter" => 40.0,
        "methods" => 30.0,
        "rigid" => 15.0,
        "h_structure" => 5.0,
        "lcp" => 5.0,
        _ => 1.0,
    }
}

/// Builds page `name` (`cases`: the pages asked for), and the seconds it took.
fn build(ctx: &Context, name: &str, cases: &[String]) -> (Result<Page>, f64) {
    let start = Instant::now();
    let page = match name {
        "bars" => bars::page(ctx),
        "h_structure" => h_structure::page(ctx),
        "methods" => methods::page(ctx),
        "lcp" => lcp::page(ctx),
        "chatter" => chatter::page(ctx),
        "performance" => performance::page(ctx, !cases.is_empty()),
        "rigid" => rigid::page(ctx),
        _ => punch::page(ctx),
    };
    (page, start.elapsed().as_secs_f64())
}

fn write_index(out: &Path, summary: &Value) -> Result<()> {
    let mut md = String::from(
        "# pqcontact verification reports

The paper's examples rerun with pqcontact: the paper's figures redrawn with exact or
reference curves, convergence in dt and h with fitted orders, the penalty limit
eps -> infinity, and work-precision charts. Every number is in `summary.json`.
Rebuild: `cargo run --release -p pqcontact-verification -- report [bars|h_structure|punch|methods|lcp|performance|chatter|rigid]`.

",
    );
    let mut total = 0.0;
    for (name, title) in EXAMPLES {
        let Some(entry) = summary.get(name) else {
            continue;
        };
        let secs = entry["build_seconds"].as_f64().unwrap_or(0.0);
        total += secs;
        md += &format!("## [{title}]({name}.md)\n\n");
        for line in entry["headline"].as_array().into_iter().flatten() {
            md += &format!("- {}\n", line.as_str().unwrap_or(""));
        }
        md += &format!("- page built in {secs:.1} s\n\n");
    }
    md += &format!("All pages: {total:.1} s of study time (release build).\n");
    let path = out.join("index.md");
    std::fs::write(&path, md).map_err(|e| Error::io(&path, e))
}

/// A Markdown table.
pub fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = format!(
        "| {} |\n|{}\n",
        header.join(" | "),
        "---|".repeat(header.len())
    );
    for r in rows {
        s += &format!("| {} |\n", r.join(" | "));
    }
    s + "\n"
}

/// A number in short scientific notation.
pub fn sci(x: f64) -> String {
    format!("{x:.3e}")
}
