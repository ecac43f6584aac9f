//! `run` and `modes`: a scene's time loop and its natural frequencies, with the GIL
//! released while they compute.

use crate::errors::to_py;
use crate::scene::Scene;
use numpy::{PyArray1, PyArray2};
use pqcontact::error::Error;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A history column: numbers, or contact states (`open`, `closed`, `stick`, `slip`).
enum Column {
    Numbers(Vec<f64>),
    States(Vec<String>),
}

/// What a run returns: the summary (summary.json's content), the history columns,
/// the folder written (with `out`) and the error that stopped the run.
struct Outcome {
    summary: pqcontact::output::Summary,
    history: Vec<(String, Column)>,
    dir: Option<PathBuf>,
    error: Option<Error>,
}

/// Runs `scene` (docs/scene-format.md) to its end time.
///
/// Returns `(summary, history, dir)`: summary.json's content as a dict, the history
/// as a dict of numpy arrays with history.csv's column names (see `Scene.history_columns`),
/// and the output folder (`None` without `out`). With `out`, the run's files are
/// written as by `pqcontact run --out OUT`; with `export_lcp`, every per-step LCP as
/// by `--export-lcp`. Nothing is written otherwise. A failed run raises
/// `NumericalError` (or `SceneError` for a model that cannot be built) with the CLI's
/// message; the exception's `summary` and `history` attributes hold the steps done.
#[pyfunction]
#[pyo3(signature = (scene, out = None, export_lcp = None))]
pub fn run<'py>(
    py: Python<'py>,
    scene: &Scene,
    out: Option<PathBuf>,
    export_lcp: Option<PathBuf>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>, Option<PathBuf>)> {
    let mut scene = scene.inner.clone();
    if let Some(dir) = &export_lcp {
        std::fs::create_dir_all(dir).map_err(|e| to_py(Error::io(dir, e)))?;
    }
    scene.lcp_export = export_lcp;
    let outcome = py.detach(|| match &out {
        Some(dir) => run_in(&scene, dir, true),
        None => run_in_memory(scene),
    });
    let outcome = outcome.map_err(to_py)?;
    let summary = summary_dict(py, &outcome.summary)?;
    let history = history_dict(py, &outcome.history)?;
    match outcome.error {
        None => Ok((summary, history, outcome.dir)),
        Some(e) => {
            let err = to_py(e);
            let value = err.value(py);
            value.setattr("summary", &summary)?;
            value.setattr("history", &history)?;
            value.setattr("dir", outcome.dir)?;
            Err(err)
        }
    }
}

/// A run with no files left behind: the history goes through a temporary folder.
fn run_in_memory(mut scene: pqcontact::scene::Scene) -> Result<Outcome, Error> {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    scene.write_history = true;
    scene.write_plot = false;
    scene.vtk_every = None;
    let tmp = std::env::temp_dir().join(format!(
        "pqcontact-py-{}-{}",
        std::process::id(),
        RUNS.fetch_add(1, Ordering::Relaxed)
    ));
    let result = run_in(&scene, &tmp.join("run"), false);
    let _ = std::fs::remove_dir_all(&tmp);
    result
}

/// Runs `scene` into `out`; `keep` reports the folder (else it is temporary).
fn run_in(scene: &pqcontact::scene::Scene, out: &Path, keep: bool) -> Result<Outcome, Error> {
    let stop = AtomicUsize::new(0);
    let run = pqcontact::run::run_to_dir(scene, out, |_, _| {}, &stop)?;
    // a run that did not complete keeps its rows as history.incomplete.csv
    let file = if run.error.is_none() {
        "history.csv"
    } else {
        "history.incomplete.csv"
    };
    let history = if scene.write_history {
        read_history(&run.dir.join(file))?
    } else {
        Vec::new()
    };
    Ok(Outcome {
        summary: run.summary,
        history,
        dir: keep.then_some(run.dir),
        error: run.error,
    })
}

/// history.csv's columns: `<contact>.state` as strings, every other one as f64
/// (the file holds each float in its shortest round-trip form, so parsing is exact).
fn read_history(path: &Path) -> Result<Vec<(String, Column)>, Error> {
    let bad = |e: csv::Error| Error::io(path, std::io::Error::other(e.to_string()));
    let mut reader = csv::Reader::from_path(path).map_err(bad)?;
    let mut columns: Vec<(String, Column)> = reader
        .headers()
        .map_err(bad)?
        .iter()
        .map(|name| {
            let column = if name.ends_with(".state") {
                Column::States(Vec::new())
            } else {
                Column::Numbers(Vec::new())
            };
            (name.to_string(), column)
        })
        .collect();
    for record in reader.records() {
        let record = record.map_err(bad)?;
        for ((name, column), field) in columns.iter_mut().zip(record.iter()) {
            match column {
                Column::States(v) => v.push(field.to_string()),
                Column::Numbers(v) => v.push(field.parse().map_err(|_| {
                    Error::io(
                        path,
                        std::io::Error::other(format!("{name} = {field}: not a number")),
                    )
                })?),
            }
        }
    }
    Ok(columns)
}

/// summary.json's content as a dict (through JSON, so the floats are the file's).
fn summary_dict<'py>(
    py: Python<'py>,
    summary: &pqcontact::output::Summary,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(summary).expect("a summary serialises");
    py.import("json")?.call_method1("loads", (text,))
}

/// The history as `{name: numpy array}`: float64, or str for the state columns.
fn history_dict<'py>(
    py: Python<'py>,
    columns: &[(String, Column)],
) -> PyResult<Bound<'py, PyDict>> {
    let numpy = py.import("numpy")?;
    let dict = PyDict::new(py);
    for (name, column) in columns {
        match column {
            Column::Numbers(v) => dict.set_item(name, PyArray1::from_slice(py, v))?,
            Column::States(v) => {
                let list = PyList::new(py, v)?;
                dict.set_item(name, numpy.call_method1("array", (list, "U6"))?)?
            }
        }
    }
    Ok(dict)
}

/// The `count` lowest natural frequencies of the scene's model with every contact
/// open (`pqcontact modes`): a dict with `frequencies_hz` and `omega_squared`
/// (length count), and `shapes` (dofs x count, mass-normalised).
#[pyfunction]
#[pyo3(signature = (scene, count = 10))]
pub fn modes<'py>(py: Python<'py>, scene: &Scene, count: usize) -> PyResult<Bound<'py, PyDict>> {
    let modes = py
        .detach(|| pqcontact::modes::model_modes(&scene.inner.model, count))
        .map_err(to_py)?;
    let dict = PyDict::new(py);
    dict.set_item(
        "frequencies_hz",
        PyArray1::from_vec(py, modes.frequencies_hz()),
    )?;
    dict.set_item(
        "omega_squared",
        PyArray1::from_slice(py, &modes.omega_squared),
    )?;
    let shapes = modes.shapes.as_ref();
    let rows: Vec<Vec<f64>> = (0..shapes.nrows())
        .map(|i| (0..shapes.ncols()).map(|j| shapes[(i, j)]).collect())
        .collect();
    dict.set_item("shapes", PyArray2::from_vec2(py, &rows)?)?;
    Ok(dict)
}
