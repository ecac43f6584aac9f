//! `Scene`: a loaded, checked scene (docs/scene-format.md), from a file, TOML text or
//! a dict of the same shape. It keeps its TOML text so that it pickles (Dask ships
//! scenes to workers as that text).

use crate::errors::to_py;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString, PyTuple};
use std::path::PathBuf;

/// A scene ready to run. Build it with `load_scene(path)`, `Scene.from_dict(d)` or
/// `Scene.from_toml(text)`; it is immutable (edit the dict and build a new one).
#[pyclass(module = "pqcontact._native", frozen)]
pub struct Scene {
    pub inner: pqcontact::Scene,
    /// The TOML text, the file name used in messages and the default name.
    source: (String, String, String),
}

impl Scene {
    fn parse(text: String, file: String, default_name: String) -> PyResult<Self> {
        let inner = pqcontact::Scene::from_toml(&text, &file, &default_name).map_err(to_py)?;
        Ok(Self {
            inner,
            source: (text, file, default_name),
        })
    }
}

#[pymethods]
impl Scene {
    /// Scene from TOML text; `file` names it in error messages, `name` is the
    /// scene's name when the text has no `name` key.
    #[staticmethod]
    #[pyo3(signature = (text, file = "<string>".to_string(), name = "scene".to_string()))]
    fn from_toml(text: String, file: String, name: String) -> PyResult<Self> {
        Self::parse(text, file, name)
    }

    /// Scene from a dict shaped like the TOML file (tables are dicts, arrays of
    /// tables lists of dicts). `file` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (scene, file = "<dict>".to_string(), name = "scene".to_string()))]
    fn from_dict(scene: &Bound<'_, PyDict>, file: String, name: String) -> PyResult<Self> {
        let table = match to_toml(scene.as_any(), "")? {
            toml::Value::Table(t) => t,
            _ => unreachable!("a dict becomes a table"),
        };
        let text =
            toml::to_string(&table).map_err(|e| PyTypeError::new_err(format!("{file}: {e}")))?;
        Self::parse(text, file, name)
    }

    /// The scene's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }

    /// Time step.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }

    /// End time.
    #[getter]
    fn t_end(&self) -> f64 {
        self.inner.t_end
    }

    /// Number of time steps.
    #[getter]
    fn steps(&self) -> usize {
        self.inner.steps()
    }

    /// Number of dofs of the model.
    #[getter]
    fn dofs(&self) -> usize {
        self.inner.model.n_dofs()
    }

    /// The columns history.csv (and `run(...).history`) has, in order.
    #[getter]
    fn history_columns(&self) -> Vec<String> {
        pqcontact::run::history_header(&self.inner)
    }

    /// The scene's TOML text (for a dict: the TOML it was converted to).
    #[getter]
    fn toml(&self) -> &str {
        &self.source.0
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene({:?}, {} dofs, {} steps of {})",
            self.inner.name,
            self.inner.model.n_dofs(),
            self.inner.steps(),
            self.inner.dt
        )
    }

    /// Pickles as its TOML text.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (String, String, String))> {
        let from_toml = slf.get_type().getattr("from_toml")?;
        Ok((from_toml, slf.get().source.clone()))
    }
}

/// Reads and checks a scene file (TOML, docs/scene-format.md). Raises `SceneError`
/// with the CLI's message for a bad scene, `OSError` for a file that cannot be read.
#[pyfunction]
pub fn load_scene(path: PathBuf) -> PyResult<Scene> {
    let inner = pqcontact::Scene::load(&path).map_err(to_py)?;
    // the text again, for pickling (load has just read it: it is UTF-8 and small)
    let text = std::fs::read_to_string(&path).map_err(|e| to_py(pqcontact::Error::io(&path, e)))?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    Ok(Scene {
        inner,
        source: (text, path.display().to_string(), stem),
    })
}

/// A Python value as TOML: dicts (string keys), lists and tuples, str, bool, int,
/// float (and numpy scalars). `at` is the key path, for the message.
fn to_toml(value: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    let place = if at.is_empty() { "the scene" } else { at };
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "{place}: a key {} is not a string",
                    k.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            })?;
            let path = if at.is_empty() {
                key.clone()
            } else {
                format!("{at}.{key}")
            };
            if v.is_none() {
                continue;
            }
            table.insert(key, to_toml(&v, &path)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value
            .try_iter()?
            .enumerate()
            .map(|(i, v)| to_toml(&v?, &format!("{place}[{i}]")))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    // ints, and numpy scalars (np.int64 has __index__, np.float32 __float__)
    if let Ok(i) = value.extract::<i64>() {
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(x) = value.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    let kind = value
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default();
    Err(PyTypeError::new_err(format!(
        "{place}: a {kind} has no TOML form (use dict, list, str, bool, int or float)"
    )))
}
