//! Size limits on inputs, checked before anything is allocated, so that a typo
//! (`nx = 100000`) or a hostile file (`/dev/zero`) ends in one clear line instead of
//! an allocator abort or a machine out of memory (docs/scene-format.md, "Size
//! limits"). `pqcontact --allow-large` lifts them for the whole process
//! ([`allow_large`]); a file that is not a regular file (a directory, FIFO or
//! device) is refused whatever the setting.

use std::io::Read;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// The limits in force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Degrees of freedom of a scene's model (the 10^6-dof scale study takes 3.6 GB).
    pub dofs: f64,
    /// Elements (bars, frame elements, plane cells) of a scene's model.
    pub elements: f64,
    /// Time steps of a run (t_end / dt).
    pub steps: f64,
    /// Steps times history columns: the values written to history.csv and kept for
    /// its plots.
    pub history_values: f64,
    /// Bytes of a scene file.
    pub scene_bytes: u64,
    /// Bytes of a Gmsh mesh file.
    pub mesh_bytes: u64,
    /// Bytes of an LCP or friction problem file (Siconos text, JSON).
    pub problem_bytes: u64,
}

const MIB: u64 = 1 << 20;

impl Limits {
    /// The defaults: every shipped scene, test and study stays far inside them.
    pub const DEFAULT: Self = Self {
        dofs: 5e6,
        elements: 5e6,
        steps: 1e8,
        history_values: 2e8,
        scene_bytes: 16 * MIB,
        mesh_bytes: 1024 * MIB,
        problem_bytes: 1024 * MIB,
    };

    /// No limit (`--allow-large`).
    pub const NONE: Self = Self {
        dofs: f64::INFINITY,
        elements: f64::INFINITY,
        steps: f64::INFINITY,
        history_values: f64::INFINITY,
        scene_bytes: u64::MAX,
        mesh_bytes: u64::MAX,
        problem_bytes: u64::MAX,
    };

    /// The limits in force in this process: [`Limits::DEFAULT`], or [`Limits::NONE`]
    /// after [`allow_large`].
    pub fn current() -> Self {
        if ALLOW_LARGE.load(Ordering::Relaxed) {
            Self::NONE
        } else {
            Self::DEFAULT
        }
    }
}

static ALLOW_LARGE: AtomicBool = AtomicBool::new(false);

/// Lifts every size limit for the rest of the process (`pqcontact --allow-large`).
pub fn allow_large() {
    ALLOW_LARGE.store(true, Ordering::Relaxed);
}

/// What to tell a user whose input is over a limit.
pub(crate) const HINT: &str = "pass --allow-large to go past it";

/// `count` (of `what`) against `limit`: the reason of the error when it is over.
pub fn over(what: &str, count: f64, limit: f64) -> Option<String> {
    (count > limit).then(|| format!("{count:.4e} {what}: more than the limit {limit:e}; {HINT}"))
}

/// Reads the file at `path`, a `kind` ("scene", "mesh", "LCP") of at most `limit`
/// bytes; a directory, FIFO or device is refused before anything is read, and a
/// file over the limit before it is read (or, if it grows, as soon as it passes
/// the limit).
pub(crate) fn read_file(path: &Path, kind: &str, limit: u64) -> std::io::Result<Vec<u8>> {
    let meta = std::fs::metadata(path)?;
    let refuse = |msg: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, msg);
    if !meta.is_file() {
        return Err(refuse(format!(
            "is not a regular file ({}): a {kind} file is read from a regular file",
            file_type(&meta)
        )));
    }
    let too_large = |size: u64| {
        refuse(format!(
            "{size} bytes: larger than the limit of {} MiB for a {kind} file; {HINT}",
            limit / MIB
        ))
    };
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)?
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// A word for what a non-regular file is.
fn file_type(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a directory"
    } else {
        "not a file"
    }
}
