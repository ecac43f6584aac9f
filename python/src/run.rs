//! `run` and `modes`: a scene's time loop and its natural frequencies, with the GIL
//! released while they compute.

use crate::errors::to_py;
use crate::scene::Scene;
use numpy::{PyArray1, PyArray2};
use pqcontact::{Column, Error, History};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;

/// History columns by name: numbers, or contact states as history.csv writes them.
type Columns = Vec<(String, Col)>;

enum Col {
    Numbers(Vec<f64>),
    States(Vec<String>),
}

/// The library's in-memory [`History`] as columns (a run that stopped before its
/// first row has names but no columns: empty ones).
fn columns(history: &History) -> Columns {
    history
        .names()
        .iter()
        .map(|name| {
            let col = match history.column(name) {
                Some(Column::Numbers(v)) => Col::Numbers(v.clone()),
                Some(Column::States(v)) => {
                    Col::States(v.iter().map(|s| s.as_str().to_string()).collect())
                }
                None if name.ends_with(".state") => Col::States(Vec::new()),
                None => Col::Numbers(Vec::new()),
            };
            (name.clone(), col)
        })
        .collect()
}

/// What a run returns: the summary (summary.json's content), the history, the
/// folder written (with `out`) and the error that stopped the run.
struct Outcome {
    summary: pqcontact::Summary,
    history: Columns,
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
    scene.settings.lcp.export = export_lcp;
    let outcome = py
        .detach(|| match &out {
            Some(dir) => run_to_dir(&scene, dir),
            None => Ok(run_in_memory(&scene)),
        })
        .map_err(to_py)?;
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

/// A run in memory ([`pqcontact::run`]): no file is written.
fn run_in_memory(scene: &pqcontact::Scene) -> Outcome {
    let run = pqcontact::run(scene);
    Outcome {
        summary: run.summary,
        history: columns(&run.history),
        dir: None,
        error: run.error,
    }
}

/// A run writing its files into `out` ([`pqcontact::run_to_dir`], as `pqcontact run
/// --out`); the history is read back from the history.csv it wrote (empty if the
/// scene writes none). A run that did not complete keeps its rows in
/// history.incomplete.csv.
fn run_to_dir(scene: &pqcontact::Scene, out: &Path) -> Result<Outcome, Error> {
    let stop = AtomicUsize::new(0);
    let run = pqcontact::run_to_dir(scene, out, |_, _| {}, &stop)?;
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
        dir: Some(run.dir),
        error: run.error,
    })
}

/// history.csv's columns: `<contact>.state` as text, every other column as f64
/// (the file holds each float in its shortest round-trip form, so parsing recovers
/// the computed value exactly).
fn read_history(path: &Path) -> Result<Columns, Error> {
    let bad = |what: String| Error::io(path, std::io::Error::other(what));
    let mut reader = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
    let mut columns: Columns = reader
        .headers()
        .map_err(|e| bad(e.to_string()))?
        .iter()
        .map(|name| {
            let col = if name.ends_with(".state") {
                Col::States(Vec::new())
            } else {
                Col::Numbers(Vec::new())
            };
            (name.to_string(), col)
        })
        .collect();
    for record in reader.records() {
        let record = record.map_err(|e| bad(e.to_string()))?;
        for ((name, col), field) in columns.iter_mut().zip(record.iter()) {
            match col {
                Col::States(v) => v.push(field.to_string()),
                Col::Numbers(v) => v.push(
                    field
                        .parse()
                        .map_err(|_| bad(format!("{name} = {field}: not a number")))?,
                ),
            }
        }
    }
    Ok(columns)
}

/// summary.json's content as a dict (through JSON, so the floats are the file's).
fn summary_dict<'py>(py: Python<'py>, summary: &pqcontact::Summary) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(summary).expect("a summary serialises");
    py.import("json")?.call_method1("loads", (text,))
}

/// The history as `{name: numpy array}`: float64, or str for the state columns.
fn history_dict<'py>(py: Python<'py>, columns: &Columns) -> PyResult<Bound<'py, PyDict>> {
    let numpy = py.import("numpy")?;
    let dict = PyDict::new(py);
    for (name, col) in columns {
        match col {
            Col::Numbers(v) => dict.set_item(name, PyArray1::from_slice(py, v))?,
            Col::States(v) => {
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
        .detach(|| pqcontact::analysis::modal::model_modes(&scene.inner.model, count))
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
