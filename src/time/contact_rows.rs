//! The contact helpers of the time step, gathered in one place: the rows of B and the
//! frames of every contact (docs/method.md section 1), the block-diagonal law
//! matrices A and G (section 4.1), the friction covering vector of Lemke (section
//! 4.5), the error of a failed contact LCP, and the sparse sums the steppers build
//! their effective matrices from.

use crate::contact::{Contact, ContactRows, Frame, SparseRow};
use crate::error::Error;
use crate::fem::assembly::TripletAssembler;
use crate::fem::model::Model;
use crate::lcp::{CoveringVector, LcpStatus, Lemke};
use faer::Mat;

use crate::contact::ContactRecord;

/// The force p of each row of B in the order of the rows (tangent, then normal, per
/// contact), from the contacts' records of a step.
pub(crate) fn row_forces<'a>(
    contacts: &'a [Contact],
    records: &'a [ContactRecord],
) -> impl Iterator<Item = f64> + 'a {
    contacts.iter().zip(records).flat_map(|(c, r)| {
        let tangent = c.is_frictional().then_some(r.tangential_force);
        tangent.into_iter().chain([r.normal_force])
    })
}

/// Rows of B for every contact in the configuration `u` at time `t`, and the frames.
pub(crate) fn contact_rows(model: &Model, u: &[f64], t: f64) -> (Vec<SparseRow>, Vec<Frame>) {
    let frames = frames_of(model, u, t);
    (rows_of(model, &frames), frames)
}

/// The frame of every contact in the configuration `u` at time `t`.
pub(crate) fn frames_of(model: &Model, u: &[f64], t: f64) -> Vec<Frame> {
    model
        .contacts
        .iter()
        .map(|c| c.frame(model, u, t))
        .collect()
}

/// Rows of B for every contact in its frame (docs/method.md section 1).
pub(crate) fn rows_of(model: &Model, frames: &[Frame]) -> Vec<SparseRow> {
    let mut rows = Vec::with_capacity(2 * frames.len());
    for (c, f) in model.contacts.iter().zip(frames) {
        let ContactRows { tangent, normal } = c.rows(&model.dofs, f);
        rows.extend(tangent);
        rows.push(normal);
    }
    rows
}

/// Sum of scaled sparse matrices of size `n`.
pub(crate) fn combine(
    terms: &[(&crate::fem::assembly::SparseMatrix, f64)],
    n: usize,
) -> crate::fem::assembly::SparseMatrix {
    let mut out = TripletAssembler::default();
    for (matrix, coef) in terms {
        for (j, col) in column_entries(matrix) {
            for (i, v) in col {
                out.add(i, j, coef * v);
            }
        }
    }
    out.build(n)
}

/// Columns of a compressed-column matrix as `(col, [(row, value)])`.
pub(crate) fn column_entries(
    a: &crate::fem::assembly::SparseMatrix,
) -> impl Iterator<Item = (usize, Vec<(usize, f64)>)> + '_ {
    let s = a.symbolic();
    (0..a.ncols()).map(move |j| {
        let range = s.col_ptr()[j]..s.col_ptr()[j + 1];
        (j, range.map(|k| (s.row_idx()[k], a.val()[k])).collect())
    })
}

/// Block-diagonal matrix from per-contact dense blocks (rows x its own columns).
pub(crate) fn block_diagonal(blocks: &[Vec<Vec<f64>>], ncols: usize) -> Mat<f64> {
    let nrows = blocks.iter().map(Vec::len).sum();
    let mut out = Mat::zeros(nrows, ncols);
    let (mut r0, mut c0) = (0, 0);
    for b in blocks {
        for (i, row) in b.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                out[(r0 + i, c0 + j)] = v;
            }
        }
        r0 += b.len();
        c0 += b[0].len();
    }
    out
}

/// Replaces the all-ones covering vector by d = (1 + mu, 1 + mu, 1) per frictional
/// contact (1 per frictionless one): with ones, Lemke can end on a ray for mu > 1
/// although a solution exists, since w1 + w2 - 2 mu w3 = (d1 + d2 - 2 mu d3) z0
/// along the path (see [`CoveringVector::Custom`]).
pub(crate) fn with_friction_covering(lemke: Lemke, model: &Model) -> Lemke {
    covering_for(lemke, model.contacts.iter())
}

/// [`with_friction_covering`] for the LCP of `contacts` only.
pub(crate) fn covering_for<'a>(
    mut lemke: Lemke,
    contacts: impl Iterator<Item = &'a Contact> + Clone,
) -> Lemke {
    if lemke.covering == CoveringVector::Ones && contacts.clone().any(|c| c.is_frictional()) {
        let d = contacts
            .flat_map(|c| {
                let mu = c.friction;
                if c.is_frictional() {
                    vec![1.0 + mu, 1.0 + mu, 1.0]
                } else {
                    vec![1.0]
                }
            })
            .collect();
        lemke.covering = CoveringVector::Custom(d);
    }
    lemke
}

/// A failed contact LCP as a numerical error with advice.
pub(crate) fn lcp_failure(
    step: usize,
    time: f64,
    status: LcpStatus,
    pivots: usize,
    residual: f64,
) -> Error {
    let (what, hint) = match status {
        LcpStatus::RayTermination => (
            format!("the contact LCP has no solution that Lemke can find (ray termination after {pivots} pivots)"),
            "reduce dt, or the friction coefficient (existence is guaranteed only for small mu)",
        ),
        LcpStatus::MaxPivots => (
            format!("the contact LCP hit the pivot limit ({pivots} pivots)"),
            "raise lcp.max_pivots, or check for nearly parallel contact constraints",
        ),
        _ => (
            format!("the contact LCP failed numerically (residual {residual:.3e} after {pivots} pivots)"),
            "reduce dt; check for extreme ratios of stiffness or mass at the contact nodes",
        ),
    };
    Error::Numerical {
        step,
        time,
        what,
        hint: hint.into(),
    }
}
