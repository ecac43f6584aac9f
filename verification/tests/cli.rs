//! The verification binary's argument checks: a combination that cannot be honoured
//! is refused with the two flags named and a non-zero exit, before any work.

use std::process::Command;

/// `ordering --solves` times nothing, so `--cholmod` (a timed comparison) with it
/// was once skipped without a word; clap now refuses the pair (exit code 2).
#[test]
fn cholmod_with_untimed_solves_is_refused() {
    let out = Command::new(env!("CARGO_BIN_EXE_pqcontact-verification"))
        .args(["ordering", "--n", "10", "--cholmod", "--solves", "3"])
        .output()
        .expect("the verification binary runs");
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--cholmod") && err.contains("--solves"),
        "{err}"
    );
    assert!(out.stdout.is_empty(), "nothing is measured: {out:?}");
}
