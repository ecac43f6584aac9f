//! One interface for every LCP solver (docs/method.md section 4): [`LcpSolver`], and
//! [`LcpMethod`], the solver picked by name on the command line and in a scene's `[lcp]`.

use super::{Enumeration, LcpSolution, Lemke, LemkeHowson, Pgs, QpSolver, Robust};
use faer::MatRef;
use std::fmt;
use std::str::FromStr;

/// A method for `w = M z + q, z >= 0, w >= 0, z^T w = 0`. Implementations report
/// [`super::LcpStatus::Solved`] only after checking [`super::complementarity_residual`]
/// of the returned (z, w) themselves.
pub trait LcpSolver {
    /// Solves LCP(M, q). Panics if M is not n x n with n = `q.len()`.
    fn solve(&self, m: MatRef<'_, f64>, q: &[f64]) -> LcpSolution;
}

impl LcpSolver for Lemke {
    fn solve(&self, m: MatRef<'_, f64>, q: &[f64]) -> LcpSolution {
        Lemke::solve(self, m, q)
    }
}

/// A solver chosen by name (`pqcontact lcp solve --solver NAME`, scene key `lcp.solver`).
#[derive(Debug, Clone, PartialEq)]
pub enum LcpMethod {
    /// `"lemke"`: Lemke's method ([`Lemke`]).
    Lemke(Lemke),
    /// `"pgs"`: projected Gauss-Seidel / SOR ([`Pgs`]).
    Pgs(Pgs),
    /// `"qp"`: convex QP through Clarabel, for symmetric positive semidefinite M ([`QpSolver`]).
    Qp(QpSolver),
    /// `"lemke-howson"`: for bimatrix-game LCPs ([`LemkeHowson`]).
    LemkeHowson(LemkeHowson),
    /// `"enumeration"`: every complementary basis, for tiny n ([`Enumeration`]).
    Enumeration(Enumeration),
    /// `"robust"`: Lemke, then fallbacks ([`Robust`]).
    Robust(Robust),
}

impl LcpMethod {
    /// Every accepted name.
    pub const NAMES: [&'static str; 6] = [
        "lemke",
        "pgs",
        "qp",
        "lemke-howson",
        "enumeration",
        "robust",
    ];

    /// The name this method is selected by.
    pub fn name(&self) -> &'static str {
        match self {
            LcpMethod::Lemke(_) => "lemke",
            LcpMethod::Pgs(_) => "pgs",
            LcpMethod::Qp(_) => "qp",
            LcpMethod::LemkeHowson(_) => "lemke-howson",
            LcpMethod::Enumeration(_) => "enumeration",
            LcpMethod::Robust(_) => "robust",
        }
    }

    /// This method with `lemke` as its Lemke stage (for [`LcpMethod::Lemke`] and the first
    /// stage of [`LcpMethod::Robust`]); other methods are returned unchanged.
    pub(crate) fn with_lemke(self, lemke: Lemke) -> Self {
        match self {
            LcpMethod::Lemke(_) => LcpMethod::Lemke(lemke),
            LcpMethod::Robust(r) => LcpMethod::Robust(Robust { lemke, ..r }),
            other => other,
        }
    }
}

impl Default for LcpMethod {
    /// Lemke with its defaults (the time loop's historical solver).
    fn default() -> Self {
        LcpMethod::Lemke(Lemke::default())
    }
}

impl fmt::Display for LcpMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LcpMethod {
    type Err = String;

    /// Parses one of [`LcpMethod::NAMES`] into the method with its default settings.
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "lemke" => LcpMethod::Lemke(Lemke::default()),
            "pgs" => LcpMethod::Pgs(Pgs::default()),
            "qp" => LcpMethod::Qp(QpSolver::default()),
            "lemke-howson" => LcpMethod::LemkeHowson(LemkeHowson::default()),
            "enumeration" => LcpMethod::Enumeration(Enumeration::default()),
            "robust" => LcpMethod::Robust(Robust::default()),
            other => {
                return Err(format!(
                    "unknown LCP solver '{other}' (expected one of {})",
                    Self::NAMES.join(", ")
                ))
            }
        })
    }
}

impl LcpSolver for LcpMethod {
    fn solve(&self, m: MatRef<'_, f64>, q: &[f64]) -> LcpSolution {
        match self {
            LcpMethod::Lemke(s) => s.solve(m, q),
            LcpMethod::Pgs(s) => s.solve(m, q),
            LcpMethod::Qp(s) => s.solve(m, q),
            LcpMethod::LemkeHowson(s) => s.solve(m, q),
            LcpMethod::Enumeration(s) => s.solve(m, q),
            LcpMethod::Robust(s) => s.solve(m, q),
        }
    }
}
