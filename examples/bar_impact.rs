//! Runs a scene (by default the paper's two-bar impact) through the library API and
//! prints the closed intervals, the bodies' velocities after the impact and the energy
//! drift: `cargo run --example bar_impact [scene.toml]`.

use pqcontact::{Error, Scene};
use std::process::ExitCode;

fn main() -> ExitCode {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "scenes/bar_impact.toml".into());
    match report(&path) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn report(path: &str) -> Result<(), Error> {
    let scene = Scene::load(path.as_ref())?;
    let run = pqcontact::run(&scene);
    if let Some(e) = run.error {
        return Err(e);
    }
    for c in &run.summary.contacts {
        for (closed, opened) in &c.closed_intervals {
            let opened = opened.map_or("the end".into(), |t| format!("t = {t}"));
            println!("{}: closed from t = {closed} to {opened}", c.name);
        }
    }
    for b in &run.summary.bodies {
        println!("{}: velocity after {:.6}", b.name, b.velocity);
    }
    let t = run.history.numbers("t").unwrap_or_default();
    let energy = run.history.numbers("total_energy").unwrap_or_default();
    if let (Some(first), Some(last)) = (energy.first(), energy.last()) {
        println!(
            "total energy {first:.6e} at t = 0, {last:.6e} at t = {}",
            t.last().copied().unwrap_or(0.0)
        );
    }
    Ok(())
}
