//! `pqcontact-verification`: convergence studies of the paper's examples.

use clap::{Parser, Subcommand};
use pqcontact::linalg::factor::Ordering;
use pqcontact::scene::{ContactNormalSection, SceneFile};
use pqcontact_verification::{
    bars, chatter, ordering, parallel, performance, report, scale, wedge,
};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "Verification studies for pqcontact")]
struct Cli {
    /// Threads of the concurrent runs of the sweeps and report pages [default:
    /// RAYON_NUM_THREADS, else one per CPU]; the results are the same for any
    /// number. `scale` and `performance` time one run at a time whatever this is.
    #[arg(long, global = true)]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Two-bar impact against the exact solution, refining the mesh at the scene's
    /// Courant number.
    Bars {
        /// Bar scenes to study [default: scenes/bar_impact.toml and scenes/bar_impact_dissimilar.toml].
        scenes: Vec<PathBuf>,
        /// Elements per bar at each level.
        #[arg(long, value_delimiter = ',', default_value = "40,80,160,320,640")]
        levels: Vec<usize>,
        /// Print JSON instead of Markdown.
        #[arg(long)]
        json: bool,
    },
    /// Every chatter remedy, lumped and consistent mass, at each bar scene's own
    /// discretisation, against the exact solution.
    Schemes {
        /// Bar scenes [default: the two shipped bar scenes].
        scenes: Vec<PathBuf>,
    },
    /// The chatter map: every method on the two-bar family (Z1/Z2 and L1/L2 from 1/4 to
    /// 4) at Courant 0.5 to 4 and h down to 1/16 of the paper's, against the exact
    /// solution; the region table and the paper's reading (reports/chatter.md draws it).
    Chatter {
        /// Print JSON (every cell) instead of Markdown.
        #[arg(long)]
        json: bool,
    },
    /// Writes the verification reports: index.md, one page per example with SVG
    /// figures, and summary.json.
    Report {
        /// Pages to rebuild (bars, h_structure, punch, methods, lcp, performance)
        /// [default: all; `report performance` measures when the peers are
        /// installed (about 30 min), a plain `report` rebuilds that page from its JSON].
        cases: Vec<String>,
        /// Output folder [default: reports/ at the repository root].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Peer benchmarks: pqcontact (PQP and penalty) against scikit-fem and DOLFINx
    /// (references/peer_bench.py) on the bars and both punches, in one run; writes
    /// reports/performance.json and reports/performance.md.
    Performance {
        /// Elements along each side of the punch block, one case each.
        #[arg(long, value_delimiter = ',', default_value = "10,40,100,224")]
        n: Vec<usize>,
        /// Penalty stiffness of the peers and of pqcontact's penalty run.
        #[arg(long, default_value_t = 1e5)]
        penalty: f64,
        /// Whole runs per engine and mesh (the minimum mean step is kept).
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// Seconds of stepping per engine and mesh, over its runs.
        #[arg(long, default_value_t = 60.0)]
        budget: f64,
        /// Rebuild the page from reports/performance.json without measuring.
        #[arg(long)]
        from_json: bool,
        /// Output folder [default: reports/ at the repository root].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Quasi-static frictionless wedge: static contact solves at several times of a
    /// punch scene with normal = "surface" and "body", the load against
    /// P = E* a tan(theta) and the depth below the datums b = 10, 20 against the
    /// half-plane's (docs/method.md section 7).
    Wedge {
        /// Punch scene [default: scenes/punch_quasistatic.toml].
        scene: Option<PathBuf>,
        /// Times of the solves (the scene's punch displacement gives the depths).
        #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
        times: Vec<f64>,
        /// Face slopes to study instead of the scene's ([`wedge::with_slope`]: the
        /// punch geometry and displacement scaled so that a(t) stays about the same).
        #[arg(long, value_delimiter = ',')]
        tan_theta: Vec<f64>,
        /// Also print the contact pressure against the exact profile.
        #[arg(long)]
        pressure: bool,
        /// Print JSON instead of Markdown.
        #[arg(long)]
        json: bool,
    },
    /// Cost per step at scale: a punch scene at n x n elements, its mean step over a
    /// whole run (and over the last 10 steps) against one cache-hot forward/back
    /// substitution with the factor of K0bar, and the step's parts. Wall-clock times
    /// in blocks, each block's runs between two batches of solves and its ratio taken
    /// against them (the median and range over the blocks); 707 gives 10^6 dofs
    /// (about 4 GB, a minute or two).
    Scale {
        /// Punch scene with one block [default: scenes/punch_friction.toml].
        scene: Option<PathBuf>,
        /// Elements along each side of the block, one study each.
        #[arg(long, value_delimiter = ',', default_value = "10,40,100,224")]
        n: Vec<usize>,
        /// Solves timed per batch at least (and 5 ms of them; the one solve is the
        /// median).
        #[arg(long, default_value_t = 5)]
        repeats: usize,
        /// Print JSON instead of Markdown.
        #[arg(long)]
        json: bool,
    },
    /// The fill-reducing ordering of K0bar_ff on a punch scene at n x n elements:
    /// AMD against nested dissection (entries of L and of the condensation's Y,
    /// factorisation, median solve), optionally each with the contact dofs last,
    /// and which one the condensation keeps.
    Ordering {
        /// Punch scene with one block [default: scenes/punch_friction.toml].
        scene: Option<PathBuf>,
        /// Elements along each side of the block.
        #[arg(long, value_delimiter = ',', default_value = "10,20,40,100,224")]
        n: Vec<usize>,
        /// Solves timed per ordering at least (and 50 ms of them; the median).
        #[arg(long, default_value_t = 5)]
        repeats: usize,
        /// Run exactly this many solves per ordering and time none (for a profiler).
        #[arg(long)]
        solves: Option<usize>,
        /// Only this ordering [default: both].
        #[arg(long, value_enum)]
        only: Option<FillOrdering>,
        /// Also each ordering with the candidate contact dofs numbered last (the
        /// condensation's Y = L^-1 P E_c in the last n_c rows, more fill in L).
        #[arg(long)]
        contact_last: bool,
        /// Also factor the same matrix with CHOLMOD, its default ordering and its
        /// best (references/cholmod_solve.py; needs the scikit-fem venv of
        /// references/regenerate.sh, skipped with the reason otherwise); with
        /// --json the output is then {"pqcontact": [...], "cholmod": [...]}.
        /// Not with --solves, which times nothing.
        #[arg(long, conflicts_with = "solves")]
        cholmod: bool,
        /// Print JSON instead of Markdown.
        #[arg(long)]
        json: bool,
    },
    /// Rigid-body problems with exact answers in pqcontact with rigid bodies (the
    /// shipped scenes/rigid/ at three time steps), with a stiff FE body where it fits,
    /// and in rapier (default and tuned settings); and a stack of boxes at rest in
    /// rapier (issue 14).
    Rigid {
        /// Print a JSON list of rows instead of Markdown.
        #[arg(long)]
        json: bool,
        /// Instead, rewrite rapier's golden data (references/golden/rapier_rigid.json).
        #[arg(long)]
        write_golden: bool,
    },
}

/// A fill-reducing ordering on the command line.
#[derive(Clone, Copy, clap::ValueEnum)]
enum FillOrdering {
    Amd,
    NestedDissection,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> pqcontact::error::Result<()> {
    parallel::set_threads(cli.threads)?;
    match cli.command {
        Command::Bars {
            scenes,
            levels,
            json,
        } => refinement(&or_shipped(scenes), &levels, json),
        Command::Schemes { scenes } => schemes(&or_shipped(scenes)),
        Command::Chatter { json } => chatter_study(json),
        Command::Report { cases, out } => {
            let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
            report::write(&out.unwrap_or_else(|| root.join("reports")), &root, &cases)
        }
        Command::Performance {
            n,
            penalty,
            repeats,
            budget,
            from_json,
            out,
        } => {
            let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
            let out = out.unwrap_or_else(|| root.join("reports"));
            let config = performance::Config {
                meshes: n,
                penalty,
                repeats,
                budget_s: budget,
            };
            peer_benchmarks(&root, &out, &config, from_json)
        }
        Command::Wedge {
            scene,
            times,
            tan_theta,
            pressure,
            json,
        } => wedge(scene, &times, &tan_theta, pressure, json),
        Command::Scale {
            scene,
            n,
            repeats,
            json,
        } => scale_study(scene, &n, repeats, json),
        Command::Ordering {
            scene,
            n,
            repeats,
            solves,
            only,
            contact_last,
            cholmod,
            json,
        } => {
            let orderings = match only {
                None => vec![Ordering::Amd, Ordering::NestedDissection],
                Some(FillOrdering::Amd) => vec![Ordering::Amd],
                Some(FillOrdering::NestedDissection) => vec![Ordering::NestedDissection],
            };
            let study = OrderingStudy {
                orderings,
                contact_last,
                repeats,
                solves,
                cholmod,
            };
            ordering_study(scene, &n, &study, json)
        }
        Command::Rigid { json, write_golden } => {
            use pqcontact_verification::rigid;
            if write_golden {
                let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                    .join("..")
                    .join(rigid::GOLDEN);
                let c = rigid::golden_data()?;
                let text = serde_json::to_string_pretty(&c).expect("serialises");
                return std::fs::write(&path, text + "\n")
                    .map_err(|e| pqcontact::error::Error::io(&path, e));
            }
            let c = rigid::full()?;
            if json {
                print_json(&rigid::json_list(&c));
            } else {
                print!("{}", rigid::markdown(&c));
            }
            Ok(())
        }
    }
}

fn peer_benchmarks(
    root: &std::path::Path,
    out: &std::path::Path,
    config: &performance::Config,
    from_json: bool,
) -> pqcontact::error::Result<()> {
    let bad = |what: &str| {
        Err(pqcontact::error::Error::Model(format!(
            "performance: {what}"
        )))
    };
    if config.meshes.contains(&0) {
        return bad("--n: every mesh needs at least 1 element per side");
    }
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !positive(config.penalty) || config.repeats == 0 || !positive(config.budget_s) {
        return bad("--penalty, --repeats and --budget must be positive and finite");
    }
    std::fs::create_dir_all(out).map_err(|e| pqcontact::error::Error::io(out, e))?;
    let json = out.join("performance.json");
    if !from_json {
        let args: Vec<String> = std::env::args().skip(1).collect();
        let command = format!(
            "cargo run --release -p pqcontact-verification -- {}",
            args.join(" ")
        );
        let bench = performance::measure(root, config, &command)?;
        performance::write(&json, &bench)?;
    }
    let bench = performance::read(&json)?;
    let ctx = report::Context {
        out: out.to_path_buf(),
        root: root.to_path_buf(),
    };
    let page = report::performance::build(&ctx, &bench, None)?;
    let (_, title) = report::EXAMPLES[5];
    let md = format!(
        "# {title}\n\n{}\n---\nBuilt by `{}`.\n",
        page.markdown,
        report::performance::FROM_JSON
    );
    let path = out.join("performance.md");
    std::fs::write(&path, md).map_err(|e| pqcontact::error::Error::io(&path, e))?;
    for line in page.headline {
        println!("{line}");
    }
    Ok(())
}

fn scale_study(
    scene: Option<PathBuf>,
    sizes: &[usize],
    repeats: usize,
    json: bool,
) -> pqcontact::error::Result<()> {
    let (file, raw) = load_or(scene, "punch_friction")?;
    if !json {
        println!("## {file}: cost per step at scale (wall clock; in blocks of whole runs between two batches of solves, each block against the solves beside it; meshes set up in under 1 s: 20 ms of runs a block, until 0.5 s of stepping and 5 blocks; the ratios are the blocks' median and range)\n");
        println!("| n x n | dofs | contact dofs | ordering | nnz(L) | nnz(Y) | setup | one solve | blocks | runs | mean step | step / solve | blocks' range | last 10 steps | / solve | blocks' range | free increment | LCP | recovery |");
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    }
    let mut points = Vec::new();
    for &n in sizes {
        let p = scale::measure(&raw, &file, n, repeats)?;
        if !json {
            let ms = |s: f64| {
                if s < 1e-3 {
                    format!("{:.2} us", s * 1e6)
                } else {
                    format!("{:.3} ms", s * 1e3)
                }
            };
            let [lo, hi] = p.ratio_range;
            let [late_lo, late_hi] = p.late_ratio_range;
            println!(
                "| {n} x {n} | {} | {} | {} | {} | {} | {:.2} s | {} | {} | {} | {} | {:.2} | {lo:.2}-{hi:.2} | {} | {:.2} | {late_lo:.2}-{late_hi:.2} | {} | {} | {} |",
                p.dofs, p.contact_dofs, p.ordering, p.factor_nnz, p.contact_columns_nnz, p.setup_s,
                ms(p.solve_s), p.blocks, p.runs, ms(p.step_s), p.ratio, ms(p.late_step_s), p.late_ratio,
                ms(p.free_increment_s), ms(p.lcp_s), ms(p.recovery_s)
            );
        }
        points.push(p);
    }
    if json {
        print_json(&points);
    }
    Ok(())
}

/// What `ordering` compares: pqcontact's orderings, how their solves are timed, and
/// whether CHOLMOD factors the same matrix too.
struct OrderingStudy {
    orderings: Vec<Ordering>,
    contact_last: bool,
    repeats: usize,
    solves: Option<usize>,
    cholmod: bool,
}

fn ordering_study(
    scene: Option<PathBuf>,
    sizes: &[usize],
    study: &OrderingStudy,
    json: bool,
) -> pqcontact::error::Result<()> {
    let (file, raw) = load_or(scene, "punch_friction")?;
    // the CHOLMOD script runs in references/: an absolute path
    let absolute =
        std::fs::canonicalize(&file).map_err(|e| pqcontact::error::Error::io(&file, e))?;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    if !json {
        println!("## {file}: fill-reducing ordering of K0bar_ff (wall clock)\n");
        println!("| n x n | free dofs | contact dofs | ordering | nnz(L) stored | nnz(L) by column | nnz(Y) | nnz(L) + nnz(Y) | supernodal | analysis + factorisation | one solve | kept |");
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    }
    let (mut points, mut cholmods) = (Vec::new(), Vec::new());
    for &n in sizes {
        let ours = ordering::compare(
            &raw,
            &file,
            n,
            &study.orderings,
            study.contact_last,
            study.repeats,
            study.solves,
        )?;
        for p in &ours {
            if !json {
                println!(
                    "| {n} x {n} | {} | {} | {} | {} | {} | {} | {} | {} | {:.3} s | {:.1} us | {} |",
                    p.free_dofs,
                    p.contact_dofs,
                    p.ordering,
                    p.factor_nnz,
                    p.column_nnz,
                    p.contact_columns_nnz,
                    p.factor_nnz + p.contact_columns_nnz,
                    p.supernodal,
                    p.factor_s,
                    p.solve_s * 1e6,
                    if p.chosen { "yes" } else { "" }
                );
            }
        }
        if study.cholmod {
            for o in ordering::CHOLMOD_ORDERINGS {
                let Some(c) = ordering::cholmod(
                    &root,
                    &absolute.display().to_string(),
                    n,
                    o,
                    study.repeats,
                    ours[0].solution_norm,
                )?
                else {
                    break;
                };
                if !json {
                    println!(
                        "| {n} x {n} | {} | | CHOLMOD {} (scikit-sparse {}) | | {} | | | | {:.3} s | {:.1} us | |",
                        c.free_dofs,
                        c.ordering,
                        c.versions.get("scikit-sparse").map_or("?", String::as_str),
                        c.column_nnz,
                        c.factor_s,
                        c.solve_s * 1e6,
                    );
                }
                cholmods.push(c);
            }
        }
        points.extend(ours);
    }
    if json && study.cholmod {
        print_json(&serde_json::json!({ "pqcontact": points, "cholmod": cholmods }));
    } else if json {
        print_json(&points);
    }
    Ok(())
}

fn chatter_study(json: bool) -> pqcontact::error::Result<()> {
    let (_, base) = load_or(None, "bar_impact")?;
    let map = chatter::map(&base, &chatter::Grid::full())?;
    let reading = chatter::paper_reading(&base)?;
    if json {
        let all = serde_json::json!({ "map": map, "paper_reading": reading });
        print_json(&all);
    } else {
        println!("{}", report::chatter::markdown(&map, &reading));
    }
    Ok(())
}

fn or_shipped(scenes: Vec<PathBuf>) -> Vec<PathBuf> {
    if scenes.is_empty() {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
        vec![
            root.join("scenes/bar_impact.toml"),
            root.join("scenes/bar_impact_dissimilar.toml"),
        ]
    } else {
        scenes
    }
}

fn wedge(
    scene: Option<PathBuf>,
    times: &[f64],
    slopes: &[f64],
    pressure: bool,
    json: bool,
) -> pqcontact::error::Result<()> {
    let (file, raw) = load_or(scene, "punch_quasistatic")?;
    let variants = if slopes.is_empty() {
        vec![raw]
    } else {
        slopes
            .iter()
            .map(|&s| wedge::with_slope(&raw, s))
            .collect::<pqcontact::error::Result<_>>()?
    };
    let mut all = Vec::new();
    let mut summary = Vec::new();
    for (raw, normal) in variants
        .iter()
        .flat_map(|r| [ContactNormalSection::Surface, ContactNormalSection::Body].map(|n| (r, n)))
    {
        let raw = &wedge::with_normal(raw, normal);
        let w = wedge::problem(raw)?;
        let points = wedge::study(raw, &file, times)?;
        let label = format!("{normal:?}").to_lowercase();
        summary.extend(
            points
                .iter()
                .map(|p| (w.tan_theta, p.t, label.clone(), p.ratio)),
        );
        if json {
            all.push(serde_json::json!({ "tan_theta": w.tan_theta, "normal": label, "e_star": w.e_star, "points": points }));
            continue;
        }
        println!(
            "## {file} (E* = {:.3}, tan(theta) = {}, normal = \"{label}\")\n",
            w.e_star, w.tan_theta
        );
        println!("| t | depth | P | a | last closed | first open | E* a tan(theta) | ratio | ratio (a = first open, last closed) | LCP residual |");
        println!("|---|---|---|---|---|---|---|---|---|---|");
        for p in &points {
            println!(
                "| {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4}, {:.4} | {:.1e} |",
                p.t, p.depth, p.load, p.half_width, p.last_closed, p.first_open, p.exact_load,
                p.ratio, p.ratio_bounds[0], p.ratio_bounds[1], p.residual
            );
        }
        println!();
        println!(
            "| t | b | depth below the surface at x = b | exact (half-plane, this a) | ratio |"
        );
        println!("|---|---|---|---|---|");
        for p in &points {
            for [b, fe, exact] in &p.datum {
                println!(
                    "| {} | {b} | {fe:.4} | {exact:.4} | {:.4} |",
                    p.t,
                    fe / exact
                );
            }
        }
        println!();
        if pressure {
            for p in &points {
                println!("### pressure at t = {} (a = {:.4})\n", p.t, p.half_width);
                println!("| x | x/a | p (nodal force / tributary length) | p exact |");
                println!("|---|---|---|---|");
                for [x, fe, exact] in &p.pressure {
                    println!(
                        "| {x:.4} | {:.4} | {fe:.3} | {exact:.3} |",
                        x / p.half_width
                    );
                }
                println!();
            }
        }
    }
    if json {
        print_json(&all);
        return Ok(());
    }
    println!("## P / (E* a tan(theta)), face normal against body normal\n");
    println!("| tan(theta) | t | normal = \"surface\" | normal = \"body\" |");
    println!("|---|---|---|---|");
    for (s, t, label, face) in summary.iter().filter(|r| r.2 == "surface") {
        let body = summary
            .iter()
            .find(|r| r.0 == *s && r.1 == *t && r.2 != *label)
            .map_or(f64::NAN, |r| r.3);
        println!("| {s} | {t} | {face:.4} | {body:.4} |");
    }
    Ok(())
}

/// The scene file `scene`, or the shipped scenes/`shipped`.toml: its name and contents.
fn load_or(scene: Option<PathBuf>, shipped: &str) -> pqcontact::error::Result<(String, SceneFile)> {
    let path = scene.unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenes/{shipped}.toml"))
    });
    Ok((path.display().to_string(), load(&path)?))
}

fn load(path: &std::path::Path) -> pqcontact::error::Result<SceneFile> {
    let text = std::fs::read_to_string(path).map_err(|e| pqcontact::error::Error::io(path, e))?;
    SceneFile::parse(&text, &path.display().to_string())
}

fn schemes(scenes: &[PathBuf]) -> pqcontact::error::Result<()> {
    for path in scenes {
        let raw = load(path)?;
        println!(
            "## {} ({} elements per bar, dt = {})\n",
            path.display(),
            raw.bars[0].elements,
            raw.time.dt
        );
        println!("| remedy | mass | intervals | switches | last t_open | exact | velocity error / v0 | KE after release / E0 (exact) | energy change | max penetration |");
        println!("|---|---|---|---|---|---|---|---|---|---|");
        for (remedy, mass, r) in bars::scheme_comparison(&raw)? {
            println!(
                "| {remedy:?} | {mass:?} | {} | {} | {:.4} | {:.6} | {:.4} | {:.4} ({:.4}) | {:+.2e} | {:.1e} |",
                r.closed_intervals, r.switches, r.t_open, r.t_release, r.velocity_error,
                r.kinetic_after_release, r.kinetic_after_release_exact, r.energy_change, r.max_penetration
            );
        }
        println!();
    }
    Ok(())
}

fn refinement(scenes: &[PathBuf], levels: &[usize], json: bool) -> pqcontact::error::Result<()> {
    let mut all = Vec::new();
    for path in scenes {
        let raw = load(path)?;
        let runs = bars::refinement(&raw, levels)?;
        if json {
            all.push(serde_json::json!({ "scene": path.display().to_string(), "runs": runs }));
            continue;
        }
        println!("## {}\n", path.display());
        println!("| elements | dt | Courant | intervals | t_open | exact | release error | interface max | interface L2 | velocity error | wall s |");
        println!("|---|---|---|---|---|---|---|---|---|---|---|");
        for r in &runs {
            println!(
                "| {} | {:.4e} | {:.2} | {} | {:.6} | {:.6} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.4} |",
                r.elements, r.dt, r.courant, r.closed_intervals, r.t_open, r.t_release,
                r.release_error, r.interface_max_error, r.interface_l2_error, r.velocity_error, r.wall_time_s
            );
        }
        let fmt = |v: Vec<f64>| {
            v.iter()
                .map(|x| format!("{x:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!(
            "\nobserved orders (successive levels): release {}; interface L2 {}",
            fmt(bars::observed_orders(&runs, |r| r.release_error)),
            fmt(bars::observed_orders(&runs, |r| r.interface_l2_error)),
        );
        println!(
            "fitted orders: release {:.2}, interface L2 {:.2}, interface max {:.2}, velocity {:.2}\n",
            bars::fitted_order(&runs, |r| r.release_error.max(1e-300)),
            bars::fitted_order(&runs, |r| r.interface_l2_error),
            bars::fitted_order(&runs, |r| r.interface_max_error),
            bars::fitted_order(&runs, |r| r.velocity_error),
        );
    }
    if json {
        print_json(&all);
    }
    Ok(())
}

/// Prints `value` as pretty JSON (the `--json` output of every study).
fn print_json(value: &impl serde::Serialize) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).expect("serialises")
    );
}
