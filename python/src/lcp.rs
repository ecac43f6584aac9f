//! `lcp_solve` on numpy arrays (docs/method.md section 4) and `read_lcp` for the
//! problem files `pqcontact lcp solve` reads and `run(..., export_lcp=...)` writes.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pqcontact::lcp::{LcpMethod, LcpSolver};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Solves `w = M z + q, z >= 0, w >= 0, z.w = 0` with one of `LCP_SOLVERS`
/// (default "robust", as `pqcontact lcp solve`). Returns a dict: `status`
/// ("solved", "ray_termination", "max_pivots", "numerical_failure"), `solver`,
/// `z`, `w`, `pivots` and `residual` (the relative complementarity residual).
/// A status other than "solved" is returned, not raised.
#[pyfunction]
#[pyo3(signature = (m, q, solver = "robust"))]
pub fn lcp_solve<'py>(
    py: Python<'py>,
    m: PyReadonlyArray2<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    solver: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let method: LcpMethod = solver.parse().map_err(PyValueError::new_err)?;
    let (m, q) = (m.as_array(), q.as_array());
    let n = q.len();
    if m.shape() != [n, n] {
        return Err(PyValueError::new_err(format!(
            "M is {}x{} but q has {n} entries: M must be {n}x{n}",
            m.shape()[0],
            m.shape()[1]
        )));
    }
    let mat = faer::Mat::from_fn(n, n, |i, j| m[(i, j)]);
    let q: Vec<f64> = q.iter().copied().collect();
    let sol = py.detach(|| method.solve(mat.as_ref(), &q));
    let dict = PyDict::new(py);
    let status = serde_json::to_value(sol.status).expect("a status serialises");
    dict.set_item("status", status.as_str())?;
    dict.set_item("solver", method.name())?;
    dict.set_item("z", PyArray1::from_vec(py, sol.z))?;
    dict.set_item("w", PyArray1::from_vec(py, sol.w))?;
    dict.set_item("pivots", sol.pivots)?;
    dict.set_item("residual", sol.residual)?;
    Ok(dict)
}

/// `(M, q)` as numpy arrays.
type Lcp<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// Reads `(M, q)` from an LCP file: our JSON (`.json`) or Siconos text (anything
/// else), as written by `run(..., export_lcp=dir)` (`step_<n>.json`, `step_<n>.dat`)
/// and read by `pqcontact lcp solve` (docs/lcp-format.md). Raises ValueError with
/// the CLI's message for a malformed file.
#[pyfunction]
pub fn read_lcp<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Lcp<'py>> {
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let read = if is_json {
        pqcontact::lcp::json::read_lcp(&path)
    } else {
        pqcontact::lcp::siconos::read_lcp(&path)
    };
    let (m, q) = read.map_err(|e| crate::errors::to_py(e.into()))?;
    let rows: Vec<Vec<f64>> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect();
    let m = if rows.is_empty() {
        PyArray2::zeros(py, [0, 0], false)
    } else {
        PyArray2::from_vec2(py, &rows)?
    };
    Ok((m, PyArray1::from_vec(py, q)))
}
