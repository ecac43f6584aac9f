//! Reader for the Siconos LCP test files (references/siconos/README.md, used by
//! docs/verification.md section 6).
//!
//! Format (whitespace separated): `n`, storage type, `size0`, `size1`, the matrix, then the `n`
//! values of q; anything after q is a comment.
//! * Storage 0 (dense): `size0 size1` again, then `size0 * size1` values in **column-major**
//!   order.
//! * Storage 1 (sparse block, Siconos `SBM_new_from_file`): `nbblocks`; if nonzero,
//!   `blocknumber0 blocknumber1`, the cumulative row block sizes, the cumulative column block
//!   sizes, `filled1 filled2`, `index1` (filled1 = blocknumber0 + 1 row pointers), `index2`
//!   (filled2 = nbblocks block-column indices), then for each block in row order its number
//!   followed by its values in column-major order.
//! * Storage 2 (sparse, CSparse): an origin flag, then the matrix as printed by CSparse's
//!   `cs_print` in triplet or compressed-column form (see `read_csparse`).
//!
//! The same matrix layout (Siconos' NumericsMatrix) is used by the 2-D friction files
//! ([`super::fc2d`]), which is why the matrix reader is shared.

use faer::{Mat, MatRef};
use std::fmt;
use std::path::{Path, PathBuf};

/// Largest dense dimension accepted (10 000^2 doubles are 800 MB).
const MAX_DIM: usize = 10_000;
/// Largest dimension of a sparse (CSparse) matrix.
pub(crate) const MAX_SPARSE_DIM: usize = 1_000_000;

/// Error reading a Siconos LCP file.
#[derive(Debug)]
pub enum SiconosError {
    /// The file could not be read.
    Io {
        /// File being read.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The content is malformed.
    Format {
        /// File being read.
        path: PathBuf,
        /// 1-based line of the offending token; `None` if the file ended early.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// The content is well formed but inconsistent (sizes that do not match, say).
    Content {
        /// File being read.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The content is well formed but not supported (storage type 2, non-square or too large).
    Unsupported {
        /// File being read.
        path: PathBuf,
        /// What is not supported.
        message: String,
    },
}

impl fmt::Display for SiconosError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SiconosError::Io { path, source } => {
                write!(f, "{}: cannot read: {source}", path.display())
            }
            SiconosError::Format {
                path,
                line: Some(line),
                message,
            } => write!(f, "{}: line {line}: {message}", path.display()),
            SiconosError::Format {
                path,
                line: None,
                message,
            } => write!(f, "{}: unexpected end of file: {message}", path.display()),
            SiconosError::Content { path, message } => write!(f, "{}: {message}", path.display()),
            SiconosError::Unsupported { path, message } => {
                write!(f, "{}: unsupported: {message}", path.display())
            }
        }
    }
}

impl std::error::Error for SiconosError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SiconosError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// Reads a Siconos LCP `.dat` file and returns (M, q) for `w = M z + q`.
///
/// Dense (type 0), sparse-block (type 1) and CSparse (type 2) storage are supported; all give
/// the same dense M (the `lcp_*_block.dat` twins of the dense files). Never panics on bad
/// input: every malformed, truncated, non-finite or inconsistent field is a [`SiconosError`]
/// naming the file, the line and the field.
pub fn read_lcp(path: &Path) -> Result<(Mat<f64>, Vec<f64>), SiconosError> {
    let text = read_text(path)?;
    let mut tok = Tokens::new(path, &text);
    let n = tok.usize("problem size n")?;
    if n > MAX_DIM {
        return Err(tok.unsupported(format!("n = {n} exceeds the limit {MAX_DIM}")));
    }
    let m = read_numerics_matrix(&mut tok, "M", Some((n, n)))?;
    let q = tok.vector(n, "q")?;
    Ok((m.to_dense(), q))
}

/// Writes (M, q) in Siconos' LCP text format with dense storage: n, `0`, n, n, `n\tn`, the
/// entries of M column by column, then q. Numbers are written in Rust's shortest round-trip
/// form, so [`read_lcp`] gives back exactly the same M and q.
pub fn write_lcp(path: &Path, m: MatRef<'_, f64>, q: &[f64]) -> std::io::Result<()> {
    use std::fmt::Write as _;
    let n = q.len();
    let mut s = format!("{n}\n0\n{n}\n{n}\n{n}\t{n}\n");
    for j in 0..n {
        for i in 0..n {
            let _ = write!(s, "{:e} ", m[(i, j)]);
        }
        s.push('\n');
    }
    for v in q {
        let _ = write!(s, "{v:e} ");
    }
    s.push('\n');
    std::fs::write(path, s)
}

/// The bytes of a problem file: a regular file within
/// [`crate::io::limits::Limits::problem_bytes`].
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, SiconosError> {
    let limit = crate::io::limits::Limits::current().problem_bytes;
    crate::io::limits::read_file(path, "problem", limit).map_err(|source| SiconosError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The file's text ([`read_bytes`]); comments after the numbers may hold anything, the
/// numeric part is ASCII.
pub(crate) fn read_text(path: &Path) -> Result<String, SiconosError> {
    Ok(String::from_utf8_lossy(&read_bytes(path)?).into_owned())
}

/// A matrix as stored in a Siconos file: dense, or sparse entries `(row, col, value)`.
#[derive(Debug, Clone)]
pub enum NumericsMatrix {
    /// Storage types 0 and 1.
    Dense(Mat<f64>),
    /// Storage type 2 (CSparse), kept sparse: the granular-flow friction problems have
    /// up to 14 004 rows, too many for a dense matrix.
    Sparse {
        /// Number of rows.
        nrows: usize,
        /// Number of columns.
        ncols: usize,
        /// `(row, col, value)`; repeated positions add up (CSparse triplet convention).
        entries: Vec<(usize, usize, f64)>,
    },
}

impl NumericsMatrix {
    /// Number of rows.
    pub fn nrows(&self) -> usize {
        match self {
            NumericsMatrix::Dense(m) => m.nrows(),
            NumericsMatrix::Sparse { nrows, .. } => *nrows,
        }
    }

    /// Number of columns.
    pub fn ncols(&self) -> usize {
        match self {
            NumericsMatrix::Dense(m) => m.ncols(),
            NumericsMatrix::Sparse { ncols, .. } => *ncols,
        }
    }

    /// Every nonzero as `(row, col, value)`.
    pub fn entries(&self) -> Vec<(usize, usize, f64)> {
        match self {
            NumericsMatrix::Dense(m) => (0..m.ncols())
                .flat_map(|j| (0..m.nrows()).map(move |i| (i, j, m[(i, j)])))
                .filter(|e| e.2 != 0.0)
                .collect(),
            NumericsMatrix::Sparse { entries, .. } => entries.clone(),
        }
    }

    /// The dense matrix.
    pub fn to_dense(&self) -> Mat<f64> {
        match self {
            NumericsMatrix::Dense(m) => m.clone(),
            NumericsMatrix::Sparse {
                nrows,
                ncols,
                entries,
            } => {
                let mut m = Mat::zeros(*nrows, *ncols);
                for &(i, j, v) in entries {
                    m[(i, j)] += v;
                }
                m
            }
        }
    }
}

/// A NumericsMatrix (Siconos `NM_new_from_file`): storage type, rows, columns, then the data
/// of that storage (see the module doc). With `shape = Some((rows, cols))` any other size is
/// an error before the data is read.
pub(crate) fn read_numerics_matrix(
    tok: &mut Tokens<'_>,
    name: &str,
    shape: Option<(usize, usize)>,
) -> Result<NumericsMatrix, SiconosError> {
    let storage = tok.usize(&format!("{name}: storage type"))?;
    let size0 = tok.usize(&format!("{name}: number of rows"))?;
    let size1 = tok.usize(&format!("{name}: number of columns"))?;
    if let Some((rows, cols)) = shape {
        if (size0, size1) != (rows, cols) {
            return Err(
                tok.unsupported(format!("{name} is {size0}x{size1}, expected {rows}x{cols}"))
            );
        }
    }
    if size0 > MAX_SPARSE_DIM || size1 > MAX_SPARSE_DIM {
        return Err(tok.unsupported(format!(
            "{name} is {size0}x{size1}, beyond the limit {MAX_SPARSE_DIM}"
        )));
    }
    match storage {
        0 | 1 if size0 > MAX_DIM || size1 > MAX_DIM => Err(tok.unsupported(format!(
            "{name}: a dense {size0}x{size1} matrix exceeds the limit {MAX_DIM}"
        ))),
        0 => read_dense(tok, size0, size1).map(NumericsMatrix::Dense),
        1 if size0 == size1 => read_sparse_block(tok, size0).map(NumericsMatrix::Dense),
        1 => Err(tok.unsupported(format!(
            "{name}: non-square ({size0}x{size1}) sparse-block matrix"
        ))),
        2 => read_csparse(tok, size0, size1, name),
        other => Err(tok.format_error(format!("{name}: unknown storage type {other}"))),
    }
}

/// CSparse storage as printed by `cs_print`: an origin flag, the banner line, then either
/// `triplet: R-by-C, nzmax: N nnz: K` and K lines `i j : v`, or `R-by-C, nzmax: N nnz: K, ...`
/// and per column `col j : locations a to b` followed by `b - a + 1` lines `i : v`.
fn read_csparse(
    tok: &mut Tokens<'_>,
    nrows: usize,
    ncols: usize,
    name: &str,
) -> Result<NumericsMatrix, SiconosError> {
    tok.usize(&format!("{name}: sparse origin flag"))?;
    tok.expect("CSparse")?;
    tok.skip_line();
    let first = tok.next(&format!("{name}: CSparse header"))?;
    let triplet = first == "triplet:";
    let dims = if triplet {
        tok.next(&format!("{name}: CSparse dimensions"))?
    } else {
        first
    };
    let expected = format!("{nrows}-by-{ncols},");
    if dims != expected {
        return Err(tok.format_error(format!(
            "{name}: CSparse header says '{}', expected '{expected}'",
            shown(dims)
        )));
    }
    tok.expect("nzmax:")?;
    tok.usize(&format!("{name}: nzmax"))?;
    tok.expect("nnz:")?;
    let nnz_token = tok.next(&format!("{name}: nnz"))?;
    let nnz: usize = nnz_token.trim_end_matches(',').parse().map_err(|_| {
        tok.format_error(format!(
            "{name}: expected nnz, found '{}'",
            shown(nnz_token)
        ))
    })?;
    if !triplet {
        tok.skip_line();
    }
    // each entry takes at least 4 bytes of text: no reservation beyond what the file holds
    let mut entries = Vec::with_capacity(nnz.min(tok.text_len() / 4));
    let index = |tok: &mut Tokens<'_>, what: &str, limit: usize| -> Result<usize, SiconosError> {
        let v = tok.usize(what)?;
        if v >= limit {
            return Err(tok.format_error(format!("{what} = {v} is out of range (< {limit})")));
        }
        Ok(v)
    };
    if triplet {
        for k in 0..nnz {
            let i = index(tok, &format!("{name}: row of entry {k}"), nrows)?;
            let j = index(tok, &format!("{name}: column of entry {k}"), ncols)?;
            tok.expect(":")?;
            entries.push((i, j, tok.f64(&format!("{name}({i},{j})"))?));
        }
    } else {
        let mut next = 0_i64;
        for j in 0..ncols {
            tok.expect("col")?;
            let col = tok.usize(&format!("{name}: column number"))?;
            if col != j {
                return Err(tok.format_error(format!("{name}: column {col}, expected {j}")));
            }
            tok.expect(":")?;
            tok.expect("locations")?;
            let a = tok.i64(&format!("{name}: first location of column {j}"))?;
            tok.expect("to")?;
            let b = tok.i64(&format!("{name}: last location of column {j}"))?;
            if a != next || b < a - 1 || b >= nnz as i64 {
                return Err(tok.format_error(format!(
                    "{name}: column {j} has locations {a} to {b}, expected to start at {next} within nnz = {nnz}"
                )));
            }
            next = b + 1;
            for _ in a..=b {
                let i = index(tok, &format!("{name}: row in column {j}"), nrows)?;
                tok.expect(":")?;
                entries.push((i, j, tok.f64(&format!("{name}({i},{j})"))?));
            }
        }
        if next != nnz as i64 {
            return Err(tok.format_error(format!(
                "{name}: the columns hold {next} entries but nnz = {nnz}"
            )));
        }
    }
    Ok(NumericsMatrix::Sparse {
        nrows,
        ncols,
        entries,
    })
}

/// Dense storage: `rows cols`, then the values in column-major order.
fn read_dense(tok: &mut Tokens<'_>, nrows: usize, ncols: usize) -> Result<Mat<f64>, SiconosError> {
    let rows = tok.usize("dense matrix rows")?;
    let cols = tok.usize("dense matrix columns")?;
    if rows != nrows || cols != ncols {
        return Err(tok.format_error(format!(
            "dense header says {rows}x{cols}, expected {nrows}x{ncols}"
        )));
    }
    // Each value needs at least two bytes: refuse to allocate for a file that cannot hold M.
    if nrows.saturating_mul(ncols).saturating_mul(2) > tok.text_len() {
        return Err(tok.format_error(format!(
            "file is too short to hold a {nrows}x{ncols} dense matrix"
        )));
    }
    let mut m = Mat::zeros(nrows, ncols);
    for j in 0..ncols {
        for i in 0..nrows {
            m[(i, j)] = tok.f64(&format!("M[{i},{j}] (column-major)"))?;
        }
    }
    Ok(m)
}

/// Sparse-block storage in Siconos' `SBM_new_from_file` layout (see the module doc).
fn read_sparse_block(tok: &mut Tokens<'_>, n: usize) -> Result<Mat<f64>, SiconosError> {
    let mut m = Mat::zeros(n, n);
    let nbblocks = tok.usize("number of blocks")?;
    if nbblocks == 0 {
        return Ok(m);
    }
    let row_blocks = tok.usize("number of block rows")?;
    let col_blocks = tok.usize("number of block columns")?;
    let row_ends = read_block_sizes(tok, row_blocks, n, "row")?;
    let col_ends = read_block_sizes(tok, col_blocks, n, "column")?;
    let filled1 = tok.usize("filled1")?;
    let filled2 = tok.usize("filled2")?;
    if filled1 != row_blocks + 1 || filled2 != nbblocks {
        return Err(tok.format_error(format!(
            "filled1 = {filled1}, filled2 = {filled2}, expected {} and {nbblocks}",
            row_blocks + 1
        )));
    }
    let mut index1 = Vec::with_capacity(filled1);
    for k in 0..filled1 {
        let v = tok.usize("index1 entry")?;
        let prev = index1.last().copied().unwrap_or(0);
        if (k == 0 && v != 0) || v < prev || v > nbblocks || (k + 1 == filled1 && v != nbblocks) {
            return Err(tok.format_error(format!(
                "index1[{k}] = {v} is not a valid block row pointer"
            )));
        }
        index1.push(v);
    }
    let mut index2 = Vec::with_capacity(filled2);
    for k in 0..filled2 {
        let v = tok.usize("index2 entry")?;
        if v >= col_blocks {
            return Err(tok.format_error(format!(
                "index2[{k}] = {v}, but there are {col_blocks} block columns"
            )));
        }
        index2.push(v);
    }
    for brow in 0..row_blocks {
        let r0 = if brow == 0 { 0 } else { row_ends[brow - 1] };
        let nrows = row_ends[brow] - r0;
        for block in index1[brow]..index1[brow + 1] {
            let bcol = index2[block];
            if block > index1[brow] && bcol <= index2[block - 1] {
                return Err(tok.format_error(format!(
                    "block {block}: block columns of block row {brow} are not increasing"
                )));
            }
            let c0 = if bcol == 0 { 0 } else { col_ends[bcol - 1] };
            let ncols = col_ends[bcol] - c0;
            let number = tok.usize("block number")?;
            if number != block {
                return Err(tok.format_error(format!("block number {number}, expected {block}")));
            }
            for jj in 0..ncols {
                for ii in 0..nrows {
                    m[(r0 + ii, c0 + jj)] = tok.f64(&format!("block {block} value ({ii},{jj})"))?;
                }
            }
        }
    }
    Ok(m)
}

/// Cumulative block sizes: strictly increasing, the last equal to `n`.
fn read_block_sizes(
    tok: &mut Tokens<'_>,
    count: usize,
    n: usize,
    what: &str,
) -> Result<Vec<usize>, SiconosError> {
    if count == 0 || count > n {
        return Err(tok.format_error(format!("{count} block {what}s for a {n}x{n} matrix")));
    }
    let mut ends: Vec<usize> = Vec::with_capacity(count);
    for k in 0..count {
        let v = tok.usize(&format!("cumulative block {what} size"))?;
        let prev = ends.last().copied().unwrap_or(0);
        if v <= prev || v > n || (k + 1 == count && v != n) {
            return Err(tok.format_error(format!(
                "cumulative block {what} size {v} is invalid (previous {prev}, total {n})"
            )));
        }
        ends.push(v);
    }
    Ok(ends)
}

/// A token as quoted in a message: control characters escaped, at most 40 characters
/// (a binary file can hold a "token" of megabytes).
pub(crate) fn shown(token: &str) -> String {
    let mut out: String = crate::error::printable(token).chars().take(40).collect();
    if out.len() < crate::error::printable(token).len() {
        out.push_str("...");
    }
    out
}

/// Whitespace tokenizer that remembers line numbers for error messages.
pub(crate) struct Tokens<'a> {
    path: &'a Path,
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    current: std::str::SplitWhitespace<'a>,
    line: usize,
    /// Length of the whole text in bytes.
    text_len: usize,
}

impl<'a> Tokens<'a> {
    pub(crate) fn new(path: &'a Path, text: &'a str) -> Self {
        Tokens {
            path,
            lines: text.lines().enumerate(),
            current: "".split_whitespace(),
            line: 0,
            text_len: text.len(),
        }
    }

    /// Length of the whole text in bytes (an upper bound on what is left to read).
    fn text_len(&self) -> usize {
        self.text_len
    }

    /// Drops the rest of the current line.
    fn skip_line(&mut self) {
        self.current = "".split_whitespace();
    }

    /// The next token, which must be `word`.
    fn expect(&mut self, word: &str) -> Result<(), SiconosError> {
        let t = self.next(&format!("'{word}'"))?;
        if t == word {
            Ok(())
        } else {
            Err(self.format_error(format!("expected '{word}', found '{}'", shown(t))))
        }
    }

    /// `n` finite numbers named `name[i]`.
    pub(crate) fn vector(&mut self, n: usize, name: &str) -> Result<Vec<f64>, SiconosError> {
        (0..n).map(|i| self.f64(&format!("{name}[{i}]"))).collect()
    }

    fn i64(&mut self, what: &str) -> Result<i64, SiconosError> {
        let t = self.next(what)?;
        t.parse::<i64>().map_err(|_| {
            self.format_error(format!(
                "expected {what} (an integer), found '{}'",
                shown(t)
            ))
        })
    }

    fn next(&mut self, what: &str) -> Result<&'a str, SiconosError> {
        loop {
            if let Some(t) = self.current.next() {
                return Ok(t);
            }
            match self.lines.next() {
                Some((i, l)) => {
                    self.line = i + 1;
                    self.current = l.split_whitespace();
                }
                None => {
                    return Err(SiconosError::Format {
                        path: self.path.to_path_buf(),
                        line: None,
                        message: format!("expected {what}"),
                    })
                }
            }
        }
    }

    pub(crate) fn usize(&mut self, what: &str) -> Result<usize, SiconosError> {
        let t = self.next(what)?;
        t.parse::<usize>().map_err(|_| {
            self.format_error(format!(
                "expected {what} (a non-negative integer), found '{}'",
                shown(t)
            ))
        })
    }

    pub(crate) fn f64(&mut self, what: &str) -> Result<f64, SiconosError> {
        let t = self.next(what)?;
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.format_error(format!(
                "expected {what} (a finite number), found '{}'",
                shown(t)
            ))),
        }
    }

    pub(crate) fn format_error(&self, message: String) -> SiconosError {
        SiconosError::Format {
            path: self.path.to_path_buf(),
            line: Some(self.line),
            message,
        }
    }

    pub(crate) fn unsupported(&self, message: String) -> SiconosError {
        SiconosError::Unsupported {
            path: self.path.to_path_buf(),
            message,
        }
    }
}
