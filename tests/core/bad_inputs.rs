//! The bad-input corpus, tests/bad_inputs/: scenes (one per key family of
//! docs/scene-format.md), Gmsh meshes, LCP files (Siconos text, JSON, FC2D) and
//! command lines. Each case must end in one line naming the file, the field and
//! the value, with no panic and (on the command line) a non-zero exit; the line is
//! kept as an insta snapshot, so every message is reviewed when it changes.

use pqcontact::lcp::cli::{solve_file, ProblemFormat};
use pqcontact::scene::Scene;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::process::Command;

/// `path` relative to the repository root (the tests' working directory), so the
/// messages and snapshots do not depend on where the repository is.
fn relative(path: &Path) -> &Path {
    path.strip_prefix(env!("CARGO_MANIFEST_DIR"))
        .expect("the corpus is in the repository")
}

/// The case's first line without its `# `, if it is a comment.
fn description(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    let first = text.lines().next().unwrap_or_default();
    first.strip_prefix("# ").unwrap_or_default().to_string()
}

/// Runs `read` on the case's path (relative to the repository) and checks that it
/// did not panic and that its message is one line of printable text naming the
/// file; keeps the message as the case's snapshot.
fn case(path: &Path, read: impl FnOnce(&Path) -> String) {
    let file = relative(path);
    let msg = catch_unwind(AssertUnwindSafe(|| read(file)))
        .unwrap_or_else(|_| panic!("{}: the reader panicked", path.display()));
    assert!(
        !msg.chars().any(char::is_control),
        "one line, no raw control bytes: {msg:?}"
    );
    assert!(
        msg.contains(&file.display().to_string()),
        "names the file: {msg}"
    );
    snapshot(path, &msg);
}

/// Keeps `msg` as the snapshot of the case `path`, described by its first line.
fn snapshot(path: &Path, msg: &str) {
    insta::with_settings!({ description => description(path), omit_expression => true }, {
        insta::assert_snapshot!("bad_input", msg);
    });
}

/// The first `error:` line of the binary's stderr for the arguments in `path`
/// (one line after the comment, run from the repository root), with its exit code.
fn cli_case(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let args: Vec<&str> = text
        .lines()
        .find(|l| !l.starts_with('#'))
        .expect("an argument line")
        .split_whitespace()
        .collect();
    let out = Command::new(env!("CARGO_BIN_EXE_pqcontact"))
        .args(&args)
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8(out.stderr).expect("stderr is UTF-8");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(
        !stderr.chars().any(|c| c.is_control() && c != '\n'),
        "{args:?}: raw control bytes on stderr: {stderr:?}"
    );
    let code = out.status.code().expect("exits with a code");
    assert_ne!(code, 0, "{args:?} must fail");
    // the error line, with clap's indented details (e.g. the missing argument)
    let start = stderr
        .find("error:")
        .unwrap_or_else(|| panic!("{args:?}: no error line in {stderr:?}"));
    let paragraph = stderr[start..].split("\n\n").next().unwrap_or_default();
    let line: Vec<&str> = paragraph.lines().map(str::trim).collect();
    format!("exit {code}: {}", line.join(" "))
}

#[test]
fn bad_input_corpus() {
    insta::glob!("../bad_inputs", "scene/*.toml", |path| case(path, |file| {
        Scene::load(file).expect_err("rejected").to_string()
    }));
    insta::glob!("../bad_inputs", "mesh/*.msh", |path| case(path, |file| {
        pqcontact::fem::mesh::read_gmsh(file)
            .expect_err("rejected")
            .to_string()
    }));
    insta::glob!("../bad_inputs", "lcp/*", |path| case(path, |file| {
        match solve_file(file, ProblemFormat::Auto, None, false) {
            Err(e) => e.to_string(),
            Ok(o) => panic!("read as a problem ({:?}): {}", o.status, o.report),
        }
    }));
    insta::glob!("../bad_inputs", "cli/*.args", |path| {
        let msg = catch_unwind(|| cli_case(path))
            .unwrap_or_else(|_| panic!("{}: failed", path.display()));
        snapshot(path, &msg);
    });
}

/// The corpus is as large as the issue asks: at least 80 cases, and a scene case
/// for every section of docs/scene-format.md.
#[test]
fn corpus_covers_every_section() {
    let dir = |d: &str| -> Vec<String> {
        std::fs::read_dir(crate::repo_path(&format!("tests/bad_inputs/{d}")))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !n.starts_with("data"))
            .collect()
    };
    let scenes = dir("scene");
    let total = scenes.len() + dir("mesh").len() + dir("lcp").len() + dir("cli").len();
    assert!(total >= 80, "{total} cases");
    for section in [
        "top",
        "time",
        "contact_method",
        "lcp",
        "damping",
        "materials",
        "bars",
        "frames",
        "blocks",
        "nodes",
        "point_masses",
        "springs",
        "dashpots",
        "supports",
        "loads",
        "timefn",
        "contacts",
        "rigid_surfaces",
        "rigid_contacts",
        "surface_contacts",
        "base_excitation",
        "output",
    ] {
        assert!(
            scenes.iter().any(|s| s.starts_with(&format!("{section}_"))),
            "no case for {section}"
        );
    }
}
