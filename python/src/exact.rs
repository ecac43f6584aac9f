//! The exact solution of the two-bar impact (docs/method.md section 6), from the
//! verification crate: `BarImpactExact`, evaluated on numpy arrays of times.

use numpy::{PyArray1, PyReadonlyArray1};
use pqcontact_verification::exact::bar_impact::{Bar, BarImpact, ExactSolution};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The exact solution of two elastic bars colliding (method of characteristics):
/// bar 1 on [-L1, 0] hits bar 2 on [0, L2], free far ends, touching and stress-free
/// at t = 0. `left` and `right` are dicts with `length`, `youngs_modulus`, `density`
/// and `velocity` (left's greater than right's); `area` is the common cross-section.
/// Raises ValueError naming a bad field. Functions of t take a 1-D float array and
/// give NaN outside [0, t_end].
#[pyclass(module = "pqcontact._native", frozen)]
pub struct BarImpactExact {
    solution: ExactSolution,
}

fn bar(side: &str, d: &Bound<'_, PyDict>) -> PyResult<Bar> {
    let get = |key: &str| -> PyResult<f64> {
        d.get_item(key)?
            .ok_or_else(|| PyValueError::new_err(format!("{side}.{key}: missing")))?
            .extract()
    };
    Ok(Bar {
        length: get("length")?,
        youngs_modulus: get("youngs_modulus")?,
        density: get("density")?,
        velocity: get("velocity")?,
    })
}

/// `f` on each time of `t`.
fn map<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'py, f64>,
    f: impl Fn(f64) -> f64,
) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, t.as_array().iter().map(|&t| f(t)).collect())
}

#[pymethods]
impl BarImpactExact {
    #[new]
    #[pyo3(signature = (left, right, area, t_end))]
    fn new(
        py: Python<'_>,
        left: &Bound<'_, PyDict>,
        right: &Bound<'_, PyDict>,
        area: f64,
        t_end: f64,
    ) -> PyResult<Self> {
        let problem = BarImpact {
            area,
            left: bar("left", left)?,
            right: bar("right", right)?,
        };
        let solution = py
            .detach(|| problem.solve(t_end))
            .map_err(PyValueError::new_err)?;
        Ok(Self { solution })
    }

    /// End time of the solution.
    #[getter]
    fn t_end(&self) -> f64 {
        self.solution.t_end()
    }

    /// `[(t_close, t_open), ...]` of every contact; t_open is None if still closed
    /// at t_end.
    fn contact_intervals(&self) -> Vec<(f64, Option<f64>)> {
        self.solution.contact_intervals().to_vec()
    }

    /// Times at which the interface velocity, stress or contact status may jump.
    fn breakpoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.solution.interface_breakpoints())
    }

    /// Normal force A sigma(0, t), compression negative, at the times `t`.
    fn contact_force<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> Bound<'py, PyArray1<f64>> {
        map(py, t, |t| self.solution.contact_force(t))
    }

    /// `(u1(0-, t), u2(0+, t))`: the two interface displacements at the times `t`.
    fn interface_displacement<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let s = &self.solution;
        (
            map(py, t.clone(), |t| s.interface_displacement(t).0),
            map(py, t, |t| s.interface_displacement(t).1),
        )
    }

    /// `(v1(0-, t), v2(0+, t))`: the two interface velocities at the times `t`.
    fn interface_velocity<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let s = &self.solution;
        (
            map(py, t.clone(), |t| s.interface_velocity(t).0),
            map(py, t, |t| s.interface_velocity(t).1),
        )
    }

    /// Displacement of the material point x of bar 1 (x in [-L1, 0]) or 2
    /// (x in [0, L2]) at the times `t`.
    fn displacement<'py>(
        &self,
        py: Python<'py>,
        bar: usize,
        x: f64,
        t: PyReadonlyArray1<'py, f64>,
    ) -> Bound<'py, PyArray1<f64>> {
        map(py, t, |t| self.solution.displacement(bar, x, t))
    }

    /// `(E_kinetic, E_strain)` of both bars together at the times `t`.
    fn energy<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let s = &self.solution;
        (
            map(py, t.clone(), |t| s.kinetic_and_strain_energy(t).0),
            map(py, t, |t| s.kinetic_and_strain_energy(t).1),
        )
    }

    /// Momentum / mass of each bar at t_end (the rigid-body velocities after the
    /// final release).
    fn rigid_velocities(&self) -> (f64, f64) {
        self.solution.rigid_velocities()
    }
}
