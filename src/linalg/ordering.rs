//! The fill-reducing ordering P of a sparse Cholesky factor A = P^T L L^T P: faer's
//! approximate minimum degree (AMD), METIS's nested dissection (ND), or whichever
//! of the two stores fewer entries in L ([`Ordering::Fewest`], the default).
//!
//! A forward and back substitution reads L once, so its cost (the time step's main
//! cost, docs/method.md section 4) follows the entries of L. On the punch's grids
//! nested dissection stores 1.10x fewer entries than AMD at 100 x 100 and 1.22x
//! fewer at 224 x 224 (6.8 % fewer instructions per solve at 100 x 100), is even at
//! 30 x 30 and 40 x 40 and stores more below (benches/comparing-revisions.md,
//! "Fill-reducing ordering"). The symbolic analyses cost little against the
//! numeric factorisation, so [`Ordering::Fewest`] runs both from [`FEWEST_ND_FROM`]
//! unknowns on and keeps the one with fewer stored entries (AMD on a tie): a rule
//! that holds for any mesh, not a size fitted to one. Both orderings are
//! deterministic (METIS with its fixed default seed), so a matrix is always
//! factored the same way.

use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{FaerError, SymbolicSparseColMatRef};
use faer::Side;
use std::sync::Mutex;

/// Which fill-reducing ordering a factor uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Ordering {
    /// faer's approximate minimum degree.
    Amd,
    /// METIS's multilevel nested dissection (METIS_NodeND); AMD where METIS cannot
    /// order the graph (no off-diagonal entries, or more than 2^31 of them).
    NestedDissection,
    /// Both from [`FEWEST_ND_FROM`] unknowns on, keeping the one with fewer entries
    /// in L; AMD below.
    #[default]
    Fewest,
}

/// The size from which [`Ordering::Fewest`] also tries nested dissection: below it
/// AMD stores fewer entries than ND on the punch (210 and 820 dofs) or 0.1 % more
/// (1 830), so a second analysis would only add set-up time, and the small scenes
/// of the tests keep the factor they always had.
pub const FEWEST_ND_FROM: usize = 2000;

/// The symbolic analysis of the lower triangle of `a` with its ordering, and which
/// ordering that is ([`Ordering::Amd`] or [`Ordering::NestedDissection`]).
pub(crate) fn analyse(
    a: SymbolicSparseColMatRef<'_, usize>,
    ordering: Ordering,
) -> Result<(SymbolicCholesky<usize>, Ordering), FaerError> {
    analyse_with(a, ordering, Default::default)
}

/// The entries of L for the lower triangle of `a` in the ordering `ordering`,
/// counted column by column: without the explicit zeros of faer's supernodal
/// layout (the upper halves of the diagonal blocks, the merged supernodes), the
/// count other codes report as nnz(L). [`crate::linalg::factor::Factor::nnz`] is
/// what a solve reads.
pub fn column_entries(
    a: SymbolicSparseColMatRef<'_, usize>,
    ordering: Ordering,
) -> Result<usize, FaerError> {
    let simplicial = || CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
        ..Default::default()
    };
    Ok(analyse_with(a, ordering, simplicial)?.0.len_val())
}

fn analyse_with<'p>(
    a: SymbolicSparseColMatRef<'_, usize>,
    ordering: Ordering,
    params: impl Fn() -> CholeskySymbolicParams<'p>,
) -> Result<(SymbolicCholesky<usize>, Ordering), FaerError> {
    let amd = || {
        factorize_symbolic_cholesky(a, Side::Lower, SymmetricOrdering::Amd, params())
            .map(|s| (s, Ordering::Amd))
    };
    let nd = || {
        let (fwd, inv) = nested_dissection(a)?;
        let perm = PermRef::new_checked(&fwd, &inv, a.nrows());
        Some(
            factorize_symbolic_cholesky(a, Side::Lower, SymmetricOrdering::Custom(perm), params())
                .map(|s| (s, Ordering::NestedDissection)),
        )
    };
    match ordering {
        Ordering::Amd => amd(),
        Ordering::NestedDissection => nd().unwrap_or_else(amd),
        Ordering::Fewest if a.nrows() < FEWEST_ND_FROM => amd(),
        Ordering::Fewest => {
            let by_amd = amd()?;
            match nd() {
                Some(Ok(by_nd)) if by_nd.0.len_val() < by_amd.0.len_val() => Ok(by_nd),
                _ => Ok(by_amd),
            }
        }
    }
}

/// METIS holds process-wide state during a call: GKlib swaps the SIGABRT and SIGTERM
/// handlers for its own and puts back what `signal` returned, which is not the
/// handler a `sigaction` installed (the binary's stop on SIGTERM, signal-hook) and,
/// with two calls at once, not even the handler that was there. So calls go one at
/// a time, and the handlers are saved and restored whole around each.
static METIS: Mutex<()> = Mutex::new(());

/// The nested-dissection permutation of the graph of the lower triangle of `a` as
/// (fwd, inv): fwd[new] = old, inv[old] = new; `None` where METIS cannot order it.
fn nested_dissection(a: SymbolicSparseColMatRef<'_, usize>) -> Option<(Vec<usize>, Vec<usize>)> {
    use metis_sys::idx_t;
    let n = a.nrows();
    let (col_ptr, row_idx) = (a.col_ptr(), a.row_idx());
    // the adjacency of the symmetric graph, both directions of each lower entry
    let mut degree = vec![0usize; n];
    for j in 0..n {
        for &i in &row_idx[col_ptr[j]..col_ptr[j + 1]] {
            if i > j {
                degree[i] += 1;
                degree[j] += 1;
            }
        }
    }
    let edges: usize = degree.iter().sum();
    if n == 0 || edges == 0 || n > idx_t::MAX as usize || edges > idx_t::MAX as usize {
        return None;
    }
    let mut xadj: Vec<idx_t> = Vec::with_capacity(n + 1);
    xadj.push(0);
    for &d in &degree {
        xadj.push(xadj[xadj.len() - 1] + d as idx_t);
    }
    let mut next: Vec<usize> = xadj[..n].iter().map(|&x| x as usize).collect();
    let mut adjncy: Vec<idx_t> = vec![0; edges];
    for j in 0..n {
        for &i in &row_idx[col_ptr[j]..col_ptr[j + 1]] {
            if i > j {
                adjncy[next[i]] = j as idx_t;
                next[i] += 1;
                adjncy[next[j]] = i as idx_t;
                next[j] += 1;
            }
        }
    }
    let mut options = [0 as idx_t; metis_sys::METIS_NOPTIONS as usize];
    let mut nvtxs = n as idx_t;
    let (mut perm, mut iperm) = (vec![0 as idx_t; n], vec![0 as idx_t; n]);
    let status = {
        let _one_at_a_time = METIS.lock().unwrap_or_else(|e| e.into_inner());
        let handlers = SavedHandlers::save();
        // SAFETY: the arrays have the lengths METIS_NodeND reads and writes (n + 1,
        // 2 x edges, n, n; options METIS_NOPTIONS), the graph is symmetric without
        // self-loops and the indices are in range; no weights (null).
        let status = unsafe {
            metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
            metis_sys::METIS_NodeND(
                &mut nvtxs,
                xadj.as_mut_ptr(),
                adjncy.as_mut_ptr(),
                std::ptr::null_mut(),
                options.as_mut_ptr(),
                perm.as_mut_ptr(),
                iperm.as_mut_ptr(),
            )
        };
        handlers.restore();
        status
    };
    if status != metis_sys::rstatus_et_METIS_OK {
        return None;
    }
    let fwd: Vec<usize> = perm.iter().map(|&p| p as usize).collect();
    let inv: Vec<usize> = iperm.iter().map(|&p| p as usize).collect();
    Some(postordered(&xadj, &adjncy, fwd, inv))
}

/// The permutation (fwd, inv) renumbered in a postorder of its elimination tree:
/// the same fill, but every subtree numbered contiguously, so that faer's
/// supernodes (runs of consecutive columns, each the parent of the one before)
/// span a separator's chain of columns (METIS numbers a separator after its two
/// halves, not its subtrees in postorder; faer's AMD postorders its own). Without
/// it nested dissection stored fewer entries of L at 100 x 100 than with it but
/// took 1.19x AMD's instructions per solve, in smaller supernodes
/// (benches/comparing-revisions.md).
fn postordered(
    xadj: &[metis_sys::idx_t],
    adjncy: &[metis_sys::idx_t],
    fwd: Vec<usize>,
    inv: Vec<usize>,
) -> (Vec<usize>, Vec<usize>) {
    const NONE: usize = usize::MAX;
    let n = fwd.len();
    // the elimination tree in the new numbering (Liu's algorithm, path compression)
    let (mut parent, mut ancestor) = (vec![NONE; n], vec![NONE; n]);
    for (k, &old) in fwd.iter().enumerate() {
        for &neighbour in &adjncy[xadj[old] as usize..xadj[old + 1] as usize] {
            let mut r = inv[neighbour as usize];
            if r >= k {
                continue;
            }
            while ancestor[r] != NONE && ancestor[r] != k {
                let next = ancestor[r];
                ancestor[r] = k;
                r = next;
            }
            if ancestor[r] == NONE {
                ancestor[r] = k;
                parent[r] = k;
            }
        }
    }
    // children in increasing order, as linked lists (first child, next sibling)
    let (mut head, mut sibling) = (vec![NONE; n], vec![NONE; n]);
    for j in (0..n).rev() {
        if parent[j] != NONE {
            sibling[j] = head[parent[j]];
            head[parent[j]] = j;
        }
    }
    // depth first from each root in increasing order, a node after its children
    let mut order = Vec::with_capacity(n);
    let mut stack = Vec::new();
    for root in (0..n).filter(|&j| parent[j] == NONE) {
        stack.push(root);
        while let Some(&top) = stack.last() {
            match head[top] {
                NONE => {
                    order.push(top);
                    stack.pop();
                }
                child => {
                    head[top] = sibling[child];
                    stack.push(child);
                }
            }
        }
    }
    let fwd: Vec<usize> = order.iter().map(|&k| fwd[k]).collect();
    let mut inv = inv;
    for (new, &old) in fwd.iter().enumerate() {
        inv[old] = new;
    }
    (fwd, inv)
}

/// The dispositions of SIGABRT and SIGTERM, as `sigaction` reports them.
#[cfg(unix)]
struct SavedHandlers([(libc::c_int, libc::sigaction); 2]);

#[cfg(unix)]
impl SavedHandlers {
    fn save() -> Self {
        Self([libc::SIGABRT, libc::SIGTERM].map(|signal| {
            // SAFETY: sigaction with a null new action only writes the current one
            // into the zeroed struct.
            unsafe {
                let mut old: libc::sigaction = std::mem::zeroed();
                libc::sigaction(signal, std::ptr::null(), &mut old);
                (signal, old)
            }
        }))
    }

    fn restore(&self) {
        for (signal, old) in &self.0 {
            // SAFETY: reinstalls a disposition that sigaction itself reported.
            unsafe {
                libc::sigaction(*signal, old, std::ptr::null_mut());
            }
        }
    }
}

/// Elsewhere GKlib's `signal` calls are all there is to undo.
#[cfg(not(unix))]
struct SavedHandlers;

#[cfg(not(unix))]
impl SavedHandlers {
    fn save() -> Self {
        Self
    }

    fn restore(&self) {}
}
