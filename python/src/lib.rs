//! `pqcontact._native`: the Rust side of the Python package `pqcontact`. Each
//! function wraps one entry point of the library and releases the GIL while it
//! computes; the Python layer (`pqcontact/__init__.py`) adds the sweep API.

use pyo3::prelude::*;

mod errors;
mod exact;
mod lcp;
mod run;
mod scene;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SceneError", py.get_type::<errors::SceneError>())?;
    m.add("NumericalError", py.get_type::<errors::NumericalError>())?;
    m.add_class::<scene::Scene>()?;
    m.add_function(wrap_pyfunction!(scene::load_scene, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::modes, m)?)?;
    m.add_function(wrap_pyfunction!(lcp::lcp_solve, m)?)?;
    m.add_function(wrap_pyfunction!(lcp::read_lcp, m)?)?;
    m.add_class::<exact::BarImpactExact>()?;
    m.add("LCP_SOLVERS", pqcontact::lcp::LcpMethod::NAMES.to_vec())?;
    Ok(())
}
