//! Where a run's files go (README, "Guarantees"; docs/scene-format.md, "Outputs"):
//! the run writes into a fresh hidden folder beside `--out` (same parent, so that
//! renames are atomic), and at the end that folder is put in place whole:
//! - complete: as `<out>`, the previous `<out>` moved aside first and removed only
//!   once the new one is in place;
//! - failed or interrupted: as `<out>.failed` or `<out>.interrupted` (an earlier one
//!   of that name replaced the same way), `<out>` untouched.
//!
//! Either way the stale `<out>.failed` and `<out>.interrupted` of earlier runs are
//! removed, so the folders beside `<out>` always describe the latest run and no
//! folder mixes the files of two runs.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The longest folder name [`default_out_dir`] makes (a name of at most 255 bytes
/// leaves room for the hidden working folder's prefix and suffix).
const MAX_NAME: usize = 100;

/// `results/<name made safe>`, the output folder when `--out` is not given: every
/// character other than a letter, a digit, `-`, `_` or `.` becomes `_`, so are the
/// leading dots, the name is cut to `MAX_NAME` (100) characters, and an empty name is
/// `unnamed`. The folder is always a direct child of `results/`, never `results/`
/// itself nor outside it.
pub fn default_out_dir(name: &str) -> PathBuf {
    let mut safe: String = name
        .chars()
        .take(MAX_NAME)
        .map(|c| {
            if c.is_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let dots = safe.len() - safe.trim_start_matches('.').len();
    safe.replace_range(..dots, &"_".repeat(dots));
    if safe.is_empty() {
        safe = "unnamed".into();
    }
    PathBuf::from("results").join(safe)
}

/// How a run ended, naming the folder its files are put in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Ending {
    Complete,
    Failed,
    Interrupted,
}

impl Ending {
    /// The ending of a run that stopped with `error` (`None`: complete).
    pub fn of(error: Option<&Error>) -> Self {
        match error {
            None => Self::Complete,
            Some(Error::Interrupted { .. }) => Self::Interrupted,
            Some(_) => Self::Failed,
        }
    }

    /// summary.json's `status`.
    pub fn status(self) -> &'static str {
        match self {
            Self::Complete => "complete",
            Self::Failed => "failed",
            Self::Interrupted => "interrupted",
        }
    }

    /// The folder suffix: "" (complete), ".failed", ".interrupted".
    fn suffix(self) -> &'static str {
        match self {
            Self::Complete => "",
            Self::Failed => ".failed",
            Self::Interrupted => ".interrupted",
        }
    }
}

/// A run's working folder beside its destination.
#[derive(Debug)]
pub(crate) struct RunFolder {
    out: PathBuf,
    work: PathBuf,
}

impl RunFolder {
    /// Creates the fresh working folder `.<name>.partial-<pid>-<n>` beside `out`
    /// (creating `out`'s parent if needed). Fails, touching nothing, if `out` exists
    /// and is not a folder or its parent is not writable.
    pub fn create(out: &Path) -> Result<Self> {
        let name = out
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| !n.is_empty())
            .ok_or_else(|| {
                Error::io(
                    out,
                    std::io::Error::other(
                        "the output folder needs a UTF-8 name that is not . or ..",
                    ),
                )
            })?;
        if out.exists() && !out.is_dir() {
            return Err(Error::io(
                out,
                std::io::Error::other("exists and is not a folder; choose another --out"),
            ));
        }
        let parent = parent_of(out);
        std::fs::create_dir_all(&parent).map_err(|e| Error::io(&parent, e))?;
        let work = fresh_sibling(&parent, &format!(".{name}.partial"), |p| {
            std::fs::create_dir(p)
        })
        .map_err(|e| {
            let why = format!(
                "cannot create the run's working folder for {} here: {e}",
                out.display()
            );
            Error::io(&parent, std::io::Error::new(e.kind(), why))
        })?;
        Ok(Self {
            out: out.into(),
            work,
        })
    }

    /// The working folder the run writes into.
    pub fn path(&self) -> &Path {
        &self.work
    }

    /// Where a run that ends as `ending` is put: `<out>` plus the ending's suffix.
    pub fn destination(out: &Path, ending: Ending) -> PathBuf {
        let mut name = out.file_name().unwrap_or_default().to_os_string();
        name.push(ending.suffix());
        out.with_file_name(name)
    }

    /// Puts the working folder in place for `ending` (see the module doc) and
    /// returns where it is.
    pub fn finish(self, ending: Ending) -> Result<PathBuf> {
        let target = Self::destination(&self.out, ending);
        replace(&self.work, &target)?;
        for stale in [Ending::Failed, Ending::Interrupted] {
            let old = Self::destination(&self.out, stale);
            if stale != ending && old.is_dir() {
                std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, e))?;
            }
        }
        Ok(target)
    }
}

/// `out`'s parent folder ("." for a bare name).
fn parent_of(out: &Path) -> PathBuf {
    match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.into(),
        _ => PathBuf::from("."),
    }
}

/// Calls `make` on `<parent>/<stem>-<pid>-<n>` for n = 0, 1, ... until one does not
/// exist yet; returns that path.
fn fresh_sibling(
    parent: &Path,
    stem: &str,
    make: impl Fn(&Path) -> std::io::Result<()>,
) -> std::io::Result<PathBuf> {
    let pid = std::process::id();
    for n in 0.. {
        let p = parent.join(format!("{stem}-{pid}-{n}"));
        match make(&p) {
            Ok(()) => return Ok(p),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    unreachable!("some n is free")
}

/// Renames `from` to `to`; an existing `to` is first renamed aside and removed once
/// `from` is in place (put back if that rename fails).
fn replace(from: &Path, to: &Path) -> Result<()> {
    if !to.exists() {
        return std::fs::rename(from, to).map_err(|e| Error::io(to, e));
    }
    let name = to.file_name().unwrap_or_default().to_string_lossy();
    let aside = fresh_sibling(&parent_of(to), &format!(".{name}.old"), |p| {
        if p.exists() {
            Err(std::io::ErrorKind::AlreadyExists.into())
        } else {
            Ok(())
        }
    })
    .map_err(|e| Error::io(to, e))?;
    std::fs::rename(to, &aside).map_err(|e| Error::io(to, e))?;
    if let Err(e) = std::fs::rename(from, to) {
        let _ = std::fs::rename(&aside, to);
        return Err(Error::io(to, e));
    }
    std::fs::remove_dir_all(&aside).map_err(|e| Error::io(&aside, e))
}
