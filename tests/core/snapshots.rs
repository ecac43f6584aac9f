//! insta snapshots of every shipped scene's summary.json: any change of a result
//! (contact intervals, switches, forces, energies, pivots, velocities) shows up as a
//! reviewed diff (`cargo insta review`, or INSTA_UPDATE=always).
//!
//! Numbers are rounded to 6 significant digits so the snapshots are stable across
//! platforms, and magnitudes below 1e-10 are written as 0: they are round-off
//! (penetrations of 1e-18, energy-balance errors of 1e-13) whose digits depend on
//! the floating-point details of the machine. The wall time is dropped.

use crate::repo_path;
use pqcontact::run::simulate;
use pqcontact::scene::Scene;
use serde_json::Value;

/// Rounds every number in `v` (see the module doc) and removes the wall times.
fn stable(v: &mut Value) {
    match v {
        Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().expect("finite");
            let r = if x.abs() < 1e-10 {
                0.0
            } else {
                let digits = 5 - x.abs().log10().floor() as i32;
                let scale = 10f64.powi(digits);
                (x * scale).round() / scale
            };
            *v = serde_json::json!(r);
        }
        Value::Array(a) => a.iter_mut().for_each(stable),
        Value::Object(o) => {
            o.remove("wall_time_s");
            o.remove("wall_time_parts");
            o.values_mut().for_each(stable);
        }
        _ => {}
    }
}

#[test]
fn shipped_scene_summaries() {
    // the scenes in scenes/ and scenes/rigid/, as paths below scenes/ without .toml
    let mut names: Vec<String> = ["", "rigid/"]
        .iter()
        .flat_map(|dir| {
            std::fs::read_dir(repo_path(&format!("scenes/{dir}")))
                .unwrap()
                .filter_map(move |e| {
                    let p = e.unwrap().path();
                    let stem = p.file_stem().unwrap().to_string_lossy();
                    (p.extension()? == "toml").then(|| format!("{dir}{stem}"))
                })
        })
        .collect();
    names.sort();
    assert!(names.len() >= 6, "{names:?}");
    assert!(
        names.iter().filter(|n| n.starts_with("rigid/")).count() >= 5,
        "{names:?}"
    );
    for path in names {
        let scene = Scene::load(&repo_path(&format!("scenes/{path}.toml"))).unwrap();
        let name = path.replace('/', "_");
        let (summary, err) = simulate(&scene, |_, _| Ok(()));
        assert!(err.is_none(), "{name}: {err:?}");
        let mut v = serde_json::to_value(&summary).unwrap();
        stable(&mut v);
        insta::assert_snapshot!(name, serde_json::to_string_pretty(&v).unwrap());
    }
}
