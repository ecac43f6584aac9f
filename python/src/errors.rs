//! The library's errors as Python exceptions carrying the CLI's one-line message
//! (what `pqcontact` prints after `error: `).

use pqcontact::error::printable;
use pqcontact::Error;
use pyo3::exceptions::{PyArithmeticError, PyKeyboardInterrupt, PyOSError, PyValueError};
use pyo3::{create_exception, PyErr};

create_exception!(
    pqcontact,
    SceneError,
    PyValueError,
    "A scene that cannot be run: bad TOML, a value out of range (the message names the file, the field and the value), or an unusable model."
);
create_exception!(
    pqcontact,
    NumericalError,
    PyArithmeticError,
    "The time loop could not continue: the message names the step, the time and what to try."
);

/// The exception for `e`, with the CLI's message.
pub fn to_py(e: Error) -> PyErr {
    let message = printable(&e.to_string()).into_owned();
    match e {
        Error::Scene { .. } | Error::SceneSyntax { .. } | Error::Model(_) => {
            SceneError::new_err(message)
        }
        Error::Numerical { .. } => NumericalError::new_err(message),
        Error::Interrupted { .. } => PyKeyboardInterrupt::new_err(message),
        Error::Problem(_) | Error::Argument { .. } => PyValueError::new_err(message),
        Error::Plot { .. } | Error::Vtk(_) | Error::Io { .. } => PyOSError::new_err(message),
    }
}
