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
//! other pages print beside their errors (work-precision charts, refinement tables,
//! the rigid page's engines) are each run's own time on one thread while other runs
//! use the other cores.
//!
//! A report's runs share one pool: [`map_longest_first`] starts the long runs of a
//! sweep first (the chatter map's cells, the work-precision runs, the rigid
//! comparison's), so that the end of a report is many short runs on every core
//! rather than one long run on one; `PQCONTACT_PROFILE=N` ([`profile`]) lists the
//! longest.
//!
//! The pool has `RAYON_NUM_THREADS` threads (default: one per logical CPU), or the
//! verification CLI's `--threads N`.

use crate::profile;
use pqcontact::error::{Error, Result};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use std::sync::Mutex;

/// `f` of every item, in item order, the items run concurrently; the first error in
/// item order if any fails (every item is run: the outcome does not depend on which
/// thread finished first).
#[track_caller]
pub fn try_map<T, U, F>(items: &[T], f: F) -> Result<Vec<U>>
where
    T: Sync,
    U: Send,
    F: Fn(&T) -> Result<U> + Sync + Send,
{
    map(items, f).into_iter().collect()
}

/// `f` of every item, in item order, the items run concurrently (each a task of
/// [`profile`], named by the caller's line and the item's index).
#[track_caller]
pub fn map<T, U, F>(items: &[T], f: F) -> Vec<U>
where
    T: Sync,
    U: Send,
    F: Fn(&T) -> U + Sync + Send,
{
    let site = std::panic::Location::caller();
    items
        .par_iter()
        .enumerate()
        .map(|(i, item)| profile::timed(|| format!("{site} #{i}"), || f(item)))
        .collect()
}

/// [`map`] with the items started in decreasing `cost` (an estimate of each item's
/// run time; ties in item order) and handed out one at a time to whichever thread
/// is free: the longest runs start first and the shortest fill the end, so no
/// thread waits on one long run while the other has finished (list scheduling,
/// longest first). The results are in item order, as [`map`]'s; `label` names an
/// item for [`profile`].
pub fn map_longest_first<T, U, F>(
    items: &[T],
    cost: impl Fn(&T) -> f64,
    label: impl Fn(&T) -> String + Sync,
    f: F,
) -> Vec<U>
where
    T: Sync,
    U: Send,
    F: Fn(&T) -> U + Sync + Send,
{
    let mut order: Vec<usize> = (0..items.len()).collect();
    let costs: Vec<f64> = items.iter().map(cost).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(a.cmp(&b)));
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<U>>> = items.iter().map(|_| Mutex::new(None)).collect();
    // one worker per thread, each taking the next longest item until none is left
    (0..rayon::current_num_threads())
        .into_par_iter()
        .for_each(|_| loop {
            let k = next.fetch_add(1, AtomicOrdering::Relaxed);
            let Some(&i) = order.get(k) else {
                break;
            };
            let out = profile::timed(|| label(&items[i]), || f(&items[i]));
            *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(out);
        });
    slots
        .into_iter()
        .map(|s| {
            s.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .expect("every item is run")
        })
        .collect()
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
