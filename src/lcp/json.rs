//! The LCP in JSON (docs/lcp-format.md): `{"n": n, "M": [[row 0], ..., [row n-1]], "q": [...]}`
//! for `w = M z + q`, M row by row, and optionally `"z"`: the solution the writer found
//! (`--export-lcp` records the run's). Numbers are written in shortest round-trip form, so
//! a written problem reads back bit for bit.

use super::siconos::SiconosError;
use faer::{Mat, MatRef};
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LcpJson {
    n: usize,
    #[serde(rename = "M")]
    m: Vec<Vec<f64>>,
    q: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    z: Option<Vec<f64>>,
}

/// Writes (M, q) as JSON.
pub fn write_lcp(path: &Path, m: MatRef<'_, f64>, q: &[f64]) -> std::io::Result<()> {
    write_lcp_with_solution(path, m, q, None)
}

/// Writes (M, q) and, if given, the solution z found for it.
pub(crate) fn write_lcp_with_solution(
    path: &Path,
    m: MatRef<'_, f64>,
    q: &[f64],
    z: Option<&[f64]>,
) -> std::io::Result<()> {
    let n = q.len();
    let doc = LcpJson {
        n,
        m: (0..n)
            .map(|i| (0..n).map(|j| m[(i, j)]).collect())
            .collect(),
        q: q.to_vec(),
        z: z.map(<[f64]>::to_vec),
    };
    std::fs::write(
        path,
        serde_json::to_string(&doc).expect("numbers serialise"),
    )
}

/// Reads (M, q) from JSON; a wrong shape or a non-number names the field.
pub fn read_lcp(path: &Path) -> Result<(Mat<f64>, Vec<f64>), SiconosError> {
    read_lcp_with_solution(path).map(|(m, q, _)| (m, q))
}

/// An LCP read from JSON: M, q and the recorded solution z, if any.
pub(crate) type LcpWithSolution = (Mat<f64>, Vec<f64>, Option<Vec<f64>>);

/// Reads (M, q) and the recorded solution z, if the file has one.
pub fn read_lcp_with_solution(path: &Path) -> Result<LcpWithSolution, SiconosError> {
    let bytes = super::siconos::read_bytes(path)?;
    let doc: LcpJson = serde_json::from_slice(&bytes).map_err(|e| SiconosError::Format {
        path: path.to_path_buf(),
        line: Some(e.line()),
        message: crate::error::printable(&format!("not an LCP in JSON (n, M, q): {e}"))
            .into_owned(),
    })?;
    let format = |_: Option<usize>, message| SiconosError::Content {
        path: path.to_path_buf(),
        message,
    };
    let n = doc.n;
    if doc.q.len() != n {
        return Err(format(
            None,
            format!("q has {} entries, n = {n}", doc.q.len()),
        ));
    }
    if doc.m.len() != n {
        return Err(format(None, format!("M has {} rows, n = {n}", doc.m.len())));
    }
    if let Some((i, row)) = doc.m.iter().enumerate().find(|(_, r)| r.len() != n) {
        return Err(format(
            None,
            format!("M[{i}] has {} entries, n = {n}", row.len()),
        ));
    }
    if let Some(z) = doc.z.as_ref().filter(|z| z.len() != n) {
        return Err(format(None, format!("z has {} entries, n = {n}", z.len())));
    }
    Ok((Mat::from_fn(n, n, |i, j| doc.m[i][j]), doc.q, doc.z))
}
