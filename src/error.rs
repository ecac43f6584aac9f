//! Errors. Bad input names the file, the field and the value; a numerical failure
//! names the step, the time and what to try. Every message is one line.

use std::path::PathBuf;

/// Everything that can stop a command.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene value is out of range or inconsistent.
    #[error("{file}: {field} = {value}: {reason}")]
    Scene {
        file: String,
        field: String,
        value: String,
        reason: String,
    },
    /// The scene file is not valid TOML or does not match the scene format.
    #[error("{file}: {message}")]
    SceneSyntax { file: String, message: String },
    /// The assembled model is unusable (for instance a free dof with no mass and no stiffness).
    #[error("model: {0}")]
    Model(String),
    /// The time loop could not continue.
    #[error("step {step}, t = {time}: {what}; try: {hint}")]
    Numerical {
        step: usize,
        time: f64,
        what: String,
        hint: String,
    },
    /// The run was stopped by a signal between two steps.
    #[error("interrupted by {} after step {step}, t = {time}", signal_name(*signal))]
    Interrupted {
        signal: usize,
        step: usize,
        time: f64,
    },
    /// An LCP or friction problem file is malformed or unsupported.
    #[error("{0}")]
    Problem(#[from] crate::lcp::siconos::SiconosError),
    /// A command-line argument is out of range for the input it applies to.
    #[error("{argument} {value}: {reason}")]
    Argument {
        argument: String,
        value: String,
        reason: String,
    },
    /// A chart could not be drawn or written.
    #[error("{}: {message}", file.display())]
    Plot { file: PathBuf, message: String },
    /// A VTK file was not written (the message names the file).
    #[error("{0}")]
    Vtk(#[from] crate::io::vtk::VtkError),
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}

/// "SIGINT", "SIGTERM" or "signal N".
fn signal_name(signal: usize) -> String {
    match signal {
        2 => "SIGINT".into(),
        15 => "SIGTERM".into(),
        n => format!("signal {n}"),
    }
}

/// `text` with every control character (newline, NUL, ESC, ...) written as an
/// escape (`\n`, `\0`, `\u{1b}`), so that a message that quotes input stays one
/// line and never sends raw bytes to a terminal.
pub fn printable(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(char::is_control) {
        return text.into();
    }
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect::<String>()
        .into()
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
