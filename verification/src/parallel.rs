//! Independent runs of a sweep on every core (rayon), with the serial run's results.
//!
//! Every run of a sweep (a refinement level, a stability map cell, a penalty
//! stiffness, a method at a resolution) builds its own scene and simulation and
//! shares no state with the others; pqcontact's solvers are single-threaded (faer
//! without its parallel feature), so a run computes the same bits on any thread. The
//! helpers here keep the item order and pick the error the serial loop would have
//! returned (the first in item order), so a sweep's output, and so a report page, is
//! the same on 1 thread as on many; only wall-clock figures differ.
//!
//! Timing studies do not use them: `scale` and `performance` (and the performance
//! page when it measures) run one engine at a time on an otherwise idle pool, since a
//! second run on the other core shares the memory bandwidth and the last-level cache
//! and would perturb the time per step they exist to report. The wall times that
//! other pages print beside their errors (work-precision charts, refinement tables)
//! are each run's own time on one thread while other runs use the other cores.
//!
//! The pool has `RAYON_NUM_THREADS` threads (default: one per logical CPU), or the
//! verification CLI's `--threads N`.

use pqcontact::error::{Error, Result};
use rayon::prelude::*;

/// `f` of every item, in item order, the items run concurrently; the first error in
/// item order if any fails (every item is run: the outcome does not depend on which
/// thread finished first).
pub fn try_map<T, U, F>(items: &[T], f: F) -> Result<Vec<U>>
where
    T: Sync,
    U: Send,
    F: Fn(&T) -> Result<U> + Sync + Send,
{
    let results: Vec<Result<U>> = items.par_iter().map(f).collect();
    results.into_iter().collect()
}

/// `f` of every item, in item order, the items run concurrently.
pub fn map<T, U, F>(items: &[T], f: F) -> Vec<U>
where
    T: Sync,
    U: Send,
    F: Fn(&T) -> U + Sync + Send,
{
    items.par_iter().map(f).collect()
}

/// Sets the global pool to `threads` threads (before any sweep runs); `None` keeps
/// rayon's default (`RAYON_NUM_THREADS`, else one per logical CPU).
pub fn set_threads(threads: Option<usize>) -> Result<()> {
    let Some(n) = threads else {
        return Ok(());
    };
    if n == 0 {
        return Err(Error::Model(
            "--threads: 0 threads; give at least 1 (or leave it out: one per CPU)".into(),
        ));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| Error::Model(format!("--threads {n}: {e}")))
}
