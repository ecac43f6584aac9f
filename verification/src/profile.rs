//! Per-run wall times of a report or sweep, for finding what dominates it:
//! `PQCONTACT_PROFILE=N` (N > 0) records every task of [`crate::parallel`] (named by
//! its call site and item index, or by the label a study gives it) and
//! [`print()`] lists the N longest and the total per call site on stderr.
//!
//! Off (the variable unset, empty or 0), [`timed`] only calls its closure: no clock
//! is read and nothing is stored. Nested tasks are recorded each with its own wall
//! time, so an outer task's time includes its inner ones'.

use std::sync::{Mutex, OnceLock};
use std::time::Instant;

/// One recorded task: its label and wall time.
struct Record {
    label: String,
    seconds: f64,
}

static RECORDS: Mutex<Vec<Record>> = Mutex::new(Vec::new());

/// How many of the longest tasks [`print`] lists; `None`: profiling off.
fn top() -> Option<usize> {
    static TOP: OnceLock<Option<usize>> = OnceLock::new();
    *TOP.get_or_init(|| {
        std::env::var("PQCONTACT_PROFILE")
            .ok()
            .and_then(|v| v.trim().parse::<usize>().ok())
            .filter(|&n| n > 0)
    })
}

/// Whether tasks are being recorded.
pub fn enabled() -> bool {
    top().is_some()
}

/// `f()`, its wall time recorded under `label()` when profiling is on.
pub fn timed<R>(label: impl FnOnce() -> String, f: impl FnOnce() -> R) -> R {
    if !enabled() {
        return f();
    }
    let start = Instant::now();
    let out = f();
    let seconds = start.elapsed().as_secs_f64();
    let label = label();
    RECORDS
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push(Record { label, seconds });
    out
}

/// Prints the longest recorded tasks and the total per label group (the label up to
/// its first ` #`: the call site) to stderr, when profiling is on.
pub fn print() {
    let Some(n) = top() else {
        return;
    };
    let records = RECORDS.lock().unwrap_or_else(|e| e.into_inner());
    let mut order: Vec<&Record> = records.iter().collect();
    order.sort_by(|a, b| b.seconds.total_cmp(&a.seconds));
    eprintln!(
        "profile: the {} longest of {} tasks",
        n.min(order.len()),
        order.len()
    );
    for r in order.iter().take(n) {
        eprintln!("profile: {:9.3} s  {}", r.seconds, r.label);
    }
    let mut groups: Vec<(&str, f64, usize)> = Vec::new();
    for r in records.iter() {
        let site = r.label.split(" #").next().unwrap_or(&r.label);
        match groups.iter_mut().find(|g| g.0 == site) {
            Some(g) => {
                g.1 += r.seconds;
                g.2 += 1;
            }
            None => groups.push((site, r.seconds, 1)),
        }
    }
    groups.sort_by(|a, b| b.1.total_cmp(&a.1));
    eprintln!("profile: total per call site (nested tasks counted in their callers too)");
    for (site, seconds, count) in groups {
        eprintln!("profile: {seconds:9.3} s  {count:5} tasks  {site}");
    }
}
