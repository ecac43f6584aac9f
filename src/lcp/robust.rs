//! The default LCP solver: Lemke's method first, then fallbacks (docs/method.md section 4),
//! each result accepted only by its own complementarity residual.

use super::{CoveringVector, Enumeration, LcpSolution, LcpSolver, LcpStatus, Lemke, LemkeHowson};
use faer::MatRef;

/// Stages, in order, stopping at the first whose residual is at most `accept`:
/// 1. `lemke` (covering vector of ones by default);
/// 2. Lemke with the row-scaled covering vector ([`CoveringVector::RowScaled`]);
/// 3. [`LemkeHowson`], if (M, q) has the bimatrix-game structure;
/// 4. [`Enumeration`] of the complementary bases, if n <= `enumeration_max_n`.
///
/// If no stage is accepted the result of stage 1 is returned, with
/// [`LcpStatus::NumericalFailure`] in place of `Solved` if its residual exceeds `accept`.
/// `pivots` is the total over the stages run.
#[derive(Debug, Clone, PartialEq)]
pub struct Robust {
    /// The first stage.
    pub lemke: Lemke,
    /// Acceptance tolerance on the residual of every stage.
    pub accept: f64,
    /// Largest n for the enumeration stage.
    pub enumeration_max_n: usize,
}

impl Default for Robust {
    /// Default Lemke first, `accept = 1e-10`, enumeration up to n = 16.
    fn default() -> Self {
        Robust {
            lemke: Lemke::default(),
            accept: 1e-10,
            enumeration_max_n: 16,
        }
    }
}

/// One stage of a [`Robust`] solve.
#[derive(Debug, Clone)]
pub struct Attempt {
    /// The stage's method.
    pub method: &'static str,
    /// How it ended (before the robust acceptance test).
    pub status: LcpStatus,
    /// Its pivots (or bases, for enumeration).
    pub pivots: usize,
    /// Its residual.
    pub residual: f64,
}

impl Robust {
    /// [`LcpSolver::solve`] together with the stages run.
    pub fn solve_traced(&self, m: MatRef<'_, f64>, q: &[f64]) -> (LcpSolution, Vec<Attempt>) {
        let n = q.len();
        let row_scaled = Lemke {
            covering: CoveringVector::RowScaled,
            ..self.lemke.clone()
        };
        let lemke_howson = LemkeHowson {
            accept: self.accept,
            ..LemkeHowson::default()
        };
        let enumeration = Enumeration {
            max_n: self.enumeration_max_n,
            accept: self.accept,
        };
        let mut stages: Vec<(&'static str, &dyn LcpSolver)> =
            vec![("lemke", &self.lemke), ("lemke-row-scaled", &row_scaled)];
        if LemkeHowson::bimatrix_split(m, q).is_some() {
            stages.push(("lemke-howson", &lemke_howson));
        }
        if n <= self.enumeration_max_n {
            stages.push(("enumeration", &enumeration));
        }
        let mut attempts = Vec::new();
        let mut first = None;
        let mut total = 0;
        for (method, solver) in stages {
            let sol = solver.solve(m, q);
            total += sol.pivots;
            attempts.push(Attempt {
                method,
                status: sol.status,
                pivots: sol.pivots,
                residual: sol.residual,
            });
            if sol.status == LcpStatus::Solved && sol.residual <= self.accept {
                return (
                    LcpSolution {
                        pivots: total,
                        ..sol
                    },
                    attempts,
                );
            }
            first.get_or_insert(sol);
        }
        let mut sol = first.expect("at least one stage runs");
        if sol.status == LcpStatus::Solved {
            sol.status = LcpStatus::NumericalFailure;
        }
        sol.pivots = total;
        (sol, attempts)
    }
}

impl LcpSolver for Robust {
    fn solve(&self, m: MatRef<'_, f64>, q: &[f64]) -> LcpSolution {
        self.solve_traced(m, q).0
    }
}
