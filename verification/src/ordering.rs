//! The fill-reducing ordering of K0bar_ff on the punch at n x n elements
//! (`pqcontact-verification ordering`): for AMD and for nested dissection, the
//! entries of L, the analysis and factorisation time and the median forward and back
//! substitution, and which of the two [`Factor::new`] keeps.
//!
//! With `--contact-last`, each ordering also with the candidate contact dofs
//! numbered last ([`Factor::with_last`]): the condensation's columns
//! Y = L^-1 P E_c then live in the last n_c rows (nnz(Y) = n_c (n_c + 1)/2), but
//! L fills more. Each row gives nnz(Y) for its factor and the per-step read volume
//! nnz(L) + nnz(Y) (a time step reads L twice, 8 bytes an entry, and Y once in the
//! gathers, 16 bytes an entry with its row index, and again in part in the
//! recovery). On the punch the trade is even to a few per cent either way, so the
//! condensation keeps the plain ordering ([`Factor::new`]; docs/method.md 4.7).
//!
//! Times are wall clock, one factorisation and the median of at least `repeats`
//! solves (and of 50 ms of them) per ordering; `--solves` instead runs exactly that
//! many solves per ordering and times nothing else, for a profiler
//! (benches/comparing-revisions.md counts their instructions with callgrind).
//!
//! With `--cholmod`, [`cholmod`] factors the same matrix with CHOLMOD
//! (references/cholmod_solve.py in the scikit-fem venv, the peer benchmark's
//! assembly) and times its solve by the same rule: issue 18 asks that pqcontact's
//! substitution be at least as fast as CHOLMOD's on the same matrix. That it is the
//! same matrix is checked, not assumed: both solve K0bar_ff x = (1, ..., 1), and
//! |x|_2, which no numbering of the dofs changes, must agree to 1e-10.

use crate::performance::{peer_python, run_script};
use crate::scale::{median, refined, timed_solves};
use pqcontact::error::{Error, Result};
use pqcontact::linalg::factor::{Factor, Ordering};
use pqcontact::linalg::ordering::column_entries;
use pqcontact::scene::{Scene, SceneFile};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::{Duration, Instant};

/// One ordering of one mesh.
#[derive(Debug, Clone, Serialize)]
pub struct OrderingPoint {
    /// Elements along each side.
    pub n: usize,
    /// Rows of K0bar_ff.
    pub free_dofs: usize,
    /// "amd" or "nested dissection", with ", contact dofs last" for
    /// [`Factor::with_last`].
    pub ordering: String,
    /// Whether the candidate contact dofs are numbered last.
    pub contact_last: bool,
    /// The candidate contact dofs (the condensation's columns of Y).
    pub contact_dofs: usize,
    /// Stored entries of L (with the supernodes' dense blocks), and its entries
    /// counted column by column ([`pqcontact::linalg::ordering::column_entries`]).
    pub factor_nnz: usize,
    pub column_nnz: usize,
    /// Stored entries of Y = L^-1 P E_c for the candidate contact dofs c.
    pub contact_columns_nnz: usize,
    pub supernodal: bool,
    /// Symbolic analysis (with the ordering) and numeric factorisation.
    pub factor_s: f64,
    /// The median forward and back substitution (0 when `solves` was given).
    pub solve_s: f64,
    /// Whether the condensation keeps this ordering for this matrix ([`Factor::new`]).
    pub chosen: bool,
    /// |x|_2 for K0bar_ff x = (1, ..., 1).
    pub solution_norm: f64,
}

/// CHOLMOD's factor of the same matrix (references/cholmod_solve.py).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CholmodPoint {
    pub free_dofs: usize,
    /// The ordering asked of CHOLMOD: "default" or "best".
    pub ordering: String,
    /// Entries of L counted column by column.
    pub column_nnz: usize,
    pub factor_s: f64,
    /// The median solve, by the rule of [`compare`].
    pub solve_s: f64,
    /// |x|_2 for K0bar_ff x = (1, ..., 1).
    pub solution_norm: f64,
    pub versions: std::collections::BTreeMap<String, String>,
}

/// The CHOLMOD orderings compared: its default, and the least fill of the orderings
/// it has.
pub const CHOLMOD_ORDERINGS: [&str; 2] = ["default", "best"];

/// CHOLMOD on the scene `file` (a path) refined to n x n, with `ordering`; `Ok(None)`
/// with the reason printed if the scikit-fem venv is not installed. An error if its
/// matrix is not pqcontact's: |x|_2 must agree with `solution_norm` to 1e-10.
pub fn cholmod(
    root: &Path,
    file: &str,
    n: usize,
    ordering: &str,
    repeats: usize,
    solution_norm: f64,
) -> Result<Option<CholmodPoint>> {
    let python = match peer_python(root, "skfem") {
        Ok(p) => p,
        Err(why) => {
            eprintln!("ordering: CHOLMOD skipped: {why}");
            return Ok(None);
        }
    };
    let args = [
        file.to_string(),
        "--n".into(),
        n.to_string(),
        "--ordering".into(),
        ordering.into(),
        "--repeats".into(),
        repeats.to_string(),
    ];
    let p: CholmodPoint = run_script(root, &python, "cholmod_solve.py", &args)?;
    let gap = (p.solution_norm - solution_norm).abs() / solution_norm;
    if gap.is_nan() || gap > 1e-10 {
        return Err(Error::Model(format!(
            "{file} at {n} x {n}: CHOLMOD's |K0bar^-1 1| = {} but pqcontact's is {solution_norm} \
             (relative {gap:.1e}): not the same matrix",
            p.solution_norm
        )));
    }
    Ok(Some(p))
}

/// The name an ordering is printed with.
pub fn name(ordering: Ordering) -> &'static str {
    match ordering {
        Ordering::Amd => "amd",
        Ordering::NestedDissection => "nested dissection",
        Ordering::Fewest => "fewest",
    }
}

/// Factors the punch's K0bar_ff at n x n with each of `orderings`, and with
/// `contact_last` each also with the candidate contact dofs last; with `solves`,
/// runs exactly that many solves with each instead of timing them.
pub fn compare(
    raw: &SceneFile,
    file: &str,
    n: usize,
    orderings: &[Ordering],
    contact_last: bool,
    repeats: usize,
    solves: Option<usize>,
) -> Result<Vec<OrderingPoint>> {
    let scene = Scene::from_raw(refined(raw, n)?, file, "ordering")?;
    let sim = scene.simulation()?;
    let a = sim.condensation().k0_ff();
    let candidates = sim.condensation().candidate_dofs();
    let kept = sim.condensation().factor();
    let chosen = (kept.ordering(), kept.last() > 0);
    let placements: &[bool] = if contact_last {
        &[false, true]
    } else {
        &[false]
    };
    let mut points = Vec::new();
    for &ordering in orderings {
        for &last in placements {
            let trailing = if last { candidates } else { &[] };
            let start = Instant::now();
            let factor = Factor::with_last(a.as_ref(), ordering, trailing)
                .map_err(|e| Error::Model(format!("{file} at {n} x {n}: K0bar_ff: {e}")))?;
            let factor_s = start.elapsed().as_secs_f64();
            let rhs = vec![1.0; factor.n()];
            let mut x = rhs.clone();
            factor.solve_in_place(&mut x);
            let solution_norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            let solve_s = match solves {
                Some(count) => {
                    for _ in 0..count {
                        let mut x = rhs.clone();
                        factor.solve_in_place(&mut x);
                        std::hint::black_box(&x);
                    }
                    0.0
                }
                None => median(&timed_solves(&factor, repeats, Duration::from_millis(50))),
            };
            let suffix = if last { ", contact dofs last" } else { "" };
            points.push(OrderingPoint {
                n,
                free_dofs: factor.n(),
                ordering: format!("{}{suffix}", name(factor.ordering())),
                contact_last: last,
                contact_dofs: candidates.len(),
                factor_nnz: factor.nnz(),
                column_nnz: column_entries(a.symbolic(), ordering, trailing)
                    .map_err(|e| Error::Model(format!("{file} at {n} x {n}: K0bar_ff: {e}")))?,
                contact_columns_nnz: factor.unit_forward_nnz(candidates),
                supernodal: factor.is_supernodal(),
                factor_s,
                solve_s,
                chosen: (factor.ordering(), last) == chosen,
                solution_norm,
            });
        }
    }
    Ok(points)
}
