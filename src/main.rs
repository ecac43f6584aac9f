//! The `pqcontact` command line.

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use pqcontact::scene::Scene;
use signal_hook::consts::{SIGINT, SIGTERM};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicUsize;
use std::sync::Arc;
use std::time::{Duration, Instant};

#[derive(Parser)]
#[command(
    version,
    about = "Dynamic contact with Coulomb friction by the PQP method"
)]
struct Cli {
    /// Lift the size limits on scenes (dofs, elements, steps, history values) and on
    /// input files (docs/scene-format.md, "Size limits").
    #[arg(long, global = true)]
    allow_large: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene and write history.csv and summary.json.
    Run {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Output folder [default: results/<scene name made safe>/]. It receives the
        /// run's files only if the run completes; a failed or interrupted run writes
        /// <out>.failed/ or <out>.interrupted/ and leaves <out> as it was.
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Write every per-step LCP into this folder (step_<n>.dat in Siconos' format and
        /// step_<n>.json).
        #[arg(long)]
        export_lcp: Option<PathBuf>,
    },
    /// Natural frequencies of a scene's model with every contact open:
    /// K phi = omega^2 M phi on the free dofs, lowest first.
    Modes {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Number of modes.
        #[arg(long, default_value_t = 10)]
        count: usize,
        /// Print a JSON list of {index, frequency_hz}.
        #[arg(long)]
        json: bool,
        /// Write the mass-normalised mode shapes to this CSV file (node, dof, mode_1, ...).
        #[arg(long)]
        shapes: Option<PathBuf>,
    },
    /// Linear complementarity problems.
    Lcp {
        #[command(subcommand)]
        command: LcpCommand,
    },
}

#[derive(Subcommand)]
enum LcpCommand {
    /// Solve an LCP (Siconos text or JSON) or a 2-D friction problem (Siconos FC2D, GFC2D).
    ///
    /// Exit codes: 0 solved; 1 bad input or an I/O error; 2 a usage error; 3 ray
    /// termination; 4 the pivot, sweep or iteration limit (max_pivots); 5 numerical
    /// failure. The report is printed whatever the status.
    Solve {
        /// Problem file.
        file: PathBuf,
        /// Solver: lemke, pgs, qp, lemke-howson, enumeration, robust [default: robust].
        #[arg(long)]
        solver: Option<pqcontact::lcp::LcpMethod>,
        /// File format.
        #[arg(long, value_enum, default_value = "auto")]
        format: pqcontact::lcp::cli::ProblemFormat,
        /// Print JSON (status, z, w, iterations, residual, ...).
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.allow_large {
        pqcontact::io::limits::allow_large();
    }
    let result = match cli.command {
        Command::Run {
            scene,
            out,
            quiet,
            export_lcp,
        } => run(&scene, out, quiet, export_lcp),
        Command::Modes {
            scene,
            count,
            json,
            shapes,
        } => modes(&scene, count, json, shapes.as_deref()),
        Command::Lcp {
            command:
                LcpCommand::Solve {
                    file,
                    solver,
                    format,
                    json,
                },
        } => match pqcontact::lcp::cli::solve_file(&file, format, solver, json) {
            Ok(outcome) => return lcp_outcome(&file, &outcome),
            Err(e) => Err(e),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", pqcontact::error::printable(&e.to_string()));
            match e {
                // 128 + the signal, as a shell reports a process the signal ended
                pqcontact::error::Error::Interrupted { signal, .. } => {
                    ExitCode::from(128 + signal as u8)
                }
                _ => ExitCode::FAILURE,
            }
        }
    }
}

/// Prints the report of `lcp solve` and exits with the code of its status.
fn lcp_outcome(file: &std::path::Path, outcome: &pqcontact::lcp::cli::Outcome) -> ExitCode {
    print!("{}", outcome.report);
    if !outcome.report.ends_with('\n') {
        println!();
    }
    let code = pqcontact::lcp::cli::exit_code(outcome.status);
    if code != 0 {
        let status = serde_json::to_value(outcome.status).expect("serialises");
        eprintln!(
            "error: {}: not solved: the solver ended with status {} (exit code {code})",
            pqcontact::error::printable(&file.display().to_string()),
            status.as_str().unwrap_or_default()
        );
    }
    ExitCode::from(code)
}

fn modes(
    path: &std::path::Path,
    count: usize,
    json: bool,
    shapes: Option<&std::path::Path>,
) -> pqcontact::error::Result<()> {
    let scene = Scene::load(path)?;
    let model = &scene.model;
    let modes = pqcontact::analysis::modal::model_modes(model, count)?;
    let freqs = modes.frequencies_hz();
    if json {
        let list: Vec<_> = freqs
            .iter()
            .enumerate()
            .map(|(i, f)| serde_json::json!({ "index": i + 1, "frequency_hz": f }))
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&list).expect("serialises")
        );
    } else {
        for (i, f) in freqs.iter().enumerate() {
            println!("{} {f:.6}", i + 1);
        }
    }
    if let Some(file) = shapes {
        pqcontact::analysis::modal::write_shapes(model, &modes, file)?;
    }
    Ok(())
}

fn run(
    path: &std::path::Path,
    out: Option<PathBuf>,
    quiet: bool,
    export_lcp: Option<PathBuf>,
) -> pqcontact::error::Result<()> {
    let mut scene = Scene::load(path)?;
    if let Some(dir) = &export_lcp {
        std::fs::create_dir_all(dir).map_err(|e| pqcontact::error::Error::io(dir, e))?;
    }
    scene.settings.lcp.export = export_lcp;
    let out = out.unwrap_or_else(|| pqcontact::io::run_folder::default_out_dir(&scene.name));
    let stop = Arc::new(AtomicUsize::new(0));
    for signal in [SIGINT, SIGTERM] {
        // the run stops between two steps with the signal's number in `stop`
        signal_hook::flag::register_usize(signal, Arc::clone(&stop), signal as usize)
            .map_err(|e| pqcontact::error::Error::io("signal handler", e))?;
    }
    let bar =
        ProgressBar::with_draw_target(Some(scene.steps() as u64), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] step {pos}/{len} ({eta} left)")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let start = Instant::now();
    let mut shown = false;
    let result = pqcontact::run::run_to_dir(
        &scene,
        &out,
        |step, _| {
            if !quiet && !shown && start.elapsed() > Duration::from_secs(1) {
                bar.set_draw_target(ProgressDrawTarget::stderr());
                shown = true;
            }
            bar.set_position(step as u64);
        },
        &stop,
    );
    bar.finish_and_clear();
    let run = result?;
    let summary = &run.summary;
    if let Some(w) = &summary.warning {
        eprintln!("warning: {w}");
    }
    let checks = &summary.invariants;
    for w in &checks.warnings {
        eprintln!("warning: {w}");
    }
    if checks.warning_count > checks.warnings.len() {
        eprintln!(
            "warning: {} more invariant warnings (summary.json: invariants)",
            checks.warning_count - checks.warnings.len()
        );
    }
    if let Some(e) = run.error {
        if !quiet {
            eprintln!(
                "{}: {} of {} steps; wrote {} ({} is left as it was)",
                summary.scene,
                summary.steps_completed,
                summary.steps,
                run.dir.display(),
                out.display()
            );
        }
        return Err(e);
    }
    if !quiet {
        eprintln!(
            "{}: {} steps, {} dofs, {:.3} s; wrote {}",
            summary.scene,
            summary.steps,
            summary.dofs,
            summary.wall_time_s,
            run.dir.display()
        );
    }
    Ok(())
}
