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
//!
//! Either can also number a given set of unknowns last (`analyse` with `last`,
//! [`crate::linalg::factor::Factor::with_last`]), the others ordered on the graph
//! they span alone (a simpler form of CHOLMOD's constrained CAMD): with the
//! candidate contact dofs last, the condensation's columns Y = L^-1 P E_c live in
//! the last n_c rows (nnz(Y) = n_c (n_c + 1)/2), at the cost of more fill in L. On
//! the punch the trade does not pay: nnz(L) + nnz(Y), the per-step read volume, is
//! 2-4 % larger with the contact dofs last at every mesh from 10 x 10 to 224 x 224;
//! a step takes 4-5 % more instructions at 10 x 10 and 40 x 40 and 2.5 % fewer at
//! 100 x 100 and 224 x 224 (callgrind), but its fastest wall-clock step is 1.08x
//! the plain one at 224 x 224, where the larger L streams from memory
//! (docs/method.md 4.7). So the condensation keeps the plain ordering
//! (`pqcontact-verification ordering --contact-last` shows both).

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
/// ordering that is ([`Ordering::Amd`] or [`Ordering::NestedDissection`]); with
/// `last` (original indices, ascending, without repeats) numbered after every
/// other unknown, the others ordered by it on their own graph.
pub(crate) fn analyse(
    a: SymbolicSparseColMatRef<'_, usize>,
    ordering: Ordering,
    last: &[usize],
) -> Result<(SymbolicCholesky<usize>, Ordering), FaerError> {
    analyse_with(a, ordering, last, Default::default)
}

/// The entries of L for the lower triangle of `a` in the ordering `ordering`,
/// counted column by column: without the explicit zeros of faer's supernodal
/// layout (the upper halves of the diagonal blocks, the merged supernodes), the
/// count other codes report as nnz(L). [`crate::linalg::factor::Factor::nnz`] is
/// what a solve reads.
pub fn column_entries(
    a: SymbolicSparseColMatRef<'_, usize>,
    ordering: Ordering,
    last: &[usize],
) -> Result<usize, FaerError> {
    let simplicial = || CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
        ..Default::default()
    };
    Ok(analyse_with(a, ordering, last, simplicial)?.0.len_val())
}

fn analyse_with<'p>(
    a: SymbolicSparseColMatRef<'_, usize>,
    ordering: Ordering,
    last: &[usize],
    params: impl Fn() -> CholeskySymbolicParams<'p>,
) -> Result<(SymbolicCholesky<usize>, Ordering), FaerError> {
    let custom = |(fwd, inv): Permutation, ordering| {
        let perm = PermRef::new_checked(&fwd, &inv, a.nrows());
        factorize_symbolic_cholesky(a, Side::Lower, SymmetricOrdering::Custom(perm), params())
            .map(|s| (s, ordering))
    };
    let graph = || Graph::of(a);
    let amd = || {
        if last.is_empty() {
            factorize_symbolic_cholesky(a, Side::Lower, SymmetricOrdering::Amd, params())
                .map(|s| (s, Ordering::Amd))
        } else {
            let (perm, used) = trailing(&graph(), last, Ordering::Amd)?;
            custom(perm, used)
        }
    };
    let nd = || {
        let g = graph();
        if last.is_empty() {
            let perm = nested_dissection(&g)?;
            Some(custom(
                postordered(&g, perm.0, perm.1, a.nrows()),
                Ordering::NestedDissection,
            ))
        } else {
            Some(
                trailing(&g, last, Ordering::NestedDissection)
                    .and_then(|(p, used)| custom(p, used)),
            )
        }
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

/// The permutation (fwd, inv) that numbers `last` after every other unknown, the
/// others ordered by `method` ([`Ordering::Amd`] or [`Ordering::NestedDissection`],
/// AMD where METIS cannot order them) on the graph they span alone: its fill among
/// them is theirs, since a path through lower-numbered unknowns never passes
/// through `last`. Both parts are postordered apart. With the ordering used.
fn trailing(
    graph: &Graph,
    last: &[usize],
    method: Ordering,
) -> Result<(Permutation, Ordering), FaerError> {
    let n = graph.n();
    let mut is_last = vec![false; n];
    last.iter().for_each(|&i| is_last[i] = true);
    let lead: Vec<usize> = (0..n).filter(|&i| !is_last[i]).collect();
    let sub = graph.induced(&lead, &is_last);
    let by_nd = match method {
        Ordering::NestedDissection => nested_dissection(&sub),
        _ => None,
    };
    let ((sub_fwd, _), used) = match by_nd {
        Some(p) => (p, Ordering::NestedDissection),
        None => (amd_order(&sub)?, Ordering::Amd),
    };
    let fwd: Vec<usize> = (sub_fwd.iter().map(|&k| lead[k]))
        .chain((0..n).filter(|&i| is_last[i]))
        .collect();
    let mut inv = vec![0; n];
    fwd.iter()
        .enumerate()
        .for_each(|(new, &old)| inv[old] = new);
    Ok((postordered(graph, fwd, inv, lead.len()), used))
}

/// A permutation as (fwd, inv): fwd[new] = old, inv[old] = new.
type Permutation = (Vec<usize>, Vec<usize>);

/// faer's AMD permutation of `graph`.
fn amd_order(graph: &Graph) -> Result<Permutation, FaerError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::sparse::linalg::amd;
    let n = graph.n();
    let (mut fwd, mut inv) = (vec![0; n], vec![0; n]);
    if n == 0 {
        return Ok((fwd, inv));
    }
    let pattern =
        SymbolicSparseColMatRef::new_unsorted_checked(n, n, &graph.xadj, None, &graph.adjncy);
    let scratch = amd::order_maybe_unsorted_scratch::<usize>(n, graph.adjncy.len());
    let mut buf = MemBuffer::try_new(scratch).map_err(|_| FaerError::OutOfMemory)?;
    amd::order_maybe_unsorted(
        &mut fwd,
        &mut inv,
        pattern,
        Default::default(),
        MemStack::new(&mut buf),
    )?;
    Ok((fwd, inv))
}

/// The adjacency of a symmetric pattern without self-loops: the neighbours of v are
/// `adjncy[xadj[v]..xadj[v + 1]]` (METIS's layout).
struct Graph {
    xadj: Vec<usize>,
    adjncy: Vec<usize>,
}

impl Graph {
    /// Both directions of each entry of the lower triangle of `a`.
    fn of(a: SymbolicSparseColMatRef<'_, usize>) -> Self {
        let n = a.nrows();
        let (col_ptr, row_idx) = (a.col_ptr(), a.row_idx());
        let lower =
            |j: usize| (row_idx[col_ptr[j]..col_ptr[j + 1]].iter()).filter(move |&&i| i > j);
        let mut degree = vec![0usize; n];
        for j in 0..n {
            for &i in lower(j) {
                degree[i] += 1;
                degree[j] += 1;
            }
        }
        let xadj = Self::offsets(&degree);
        let mut next = xadj[..n].to_vec();
        let mut adjncy = vec![0; xadj[n]];
        for j in 0..n {
            for &i in lower(j) {
                adjncy[next[i]] = j;
                next[i] += 1;
                adjncy[next[j]] = i;
                next[j] += 1;
            }
        }
        Self { xadj, adjncy }
    }

    /// The graph the nodes `keep` span, node `keep[k]` numbered k; `dropped` marks
    /// every node not in `keep`.
    fn induced(&self, keep: &[usize], dropped: &[bool]) -> Self {
        let mut new = vec![usize::MAX; self.n()];
        keep.iter().enumerate().for_each(|(k, &v)| new[v] = k);
        let kept = |v: usize| self.neighbours(v).iter().filter(|&&w| !dropped[w]);
        let degree: Vec<usize> = keep.iter().map(|&v| kept(v).count()).collect();
        let xadj = Self::offsets(&degree);
        let adjncy = keep
            .iter()
            .flat_map(|&v| kept(v).map(|&w| new[w]))
            .collect();
        Self { xadj, adjncy }
    }

    fn offsets(degree: &[usize]) -> Vec<usize> {
        std::iter::once(0)
            .chain(degree.iter().scan(0, |sum, d| {
                *sum += d;
                Some(*sum)
            }))
            .collect()
    }

    fn n(&self) -> usize {
        self.xadj.len() - 1
    }

    fn neighbours(&self, v: usize) -> &[usize] {
        &self.adjncy[self.xadj[v]..self.xadj[v + 1]]
    }
}

/// METIS holds process-wide state during a call: GKlib swaps the SIGABRT and SIGTERM
/// handlers for its own and puts back what `signal` returned, which is not the
/// handler a `sigaction` installed (the binary's stop on SIGTERM, signal-hook) and,
/// with two calls at once, not even the handler that was there. So calls go one at
/// a time, and the handlers are saved and restored whole around each.
static METIS: Mutex<()> = Mutex::new(());

/// METIS's nested-dissection permutation of `graph` as (fwd, inv): fwd[new] = old,
/// inv[old] = new; `None` where METIS cannot order it.
fn nested_dissection(graph: &Graph) -> Option<(Vec<usize>, Vec<usize>)> {
    use metis_sys::idx_t;
    let n = graph.n();
    let edges = graph.adjncy.len();
    if n == 0 || edges == 0 || n > idx_t::MAX as usize || edges > idx_t::MAX as usize {
        return None;
    }
    let mut xadj: Vec<idx_t> = graph.xadj.iter().map(|&x| x as idx_t).collect();
    let mut adjncy: Vec<idx_t> = graph.adjncy.iter().map(|&x| x as idx_t).collect();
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
    Some((fwd, inv))
}

/// The permutation (fwd, inv) of `graph` renumbered in a postorder of its
/// elimination tree, the first `lead` positions and the others apart (each a
/// postorder of the forest its part spans; the nodes after `lead` hold every
/// ancestor of theirs, so both parts keep their places): the same fill, but every
/// subtree numbered contiguously, so that faer's supernodes (runs of consecutive
/// columns, each the parent of the one before) span a separator's chain of columns
/// (METIS numbers a separator after its two halves, not its subtrees in postorder;
/// faer's AMD postorders its own). Without it nested dissection stored fewer
/// entries of L at 100 x 100 than with it but took 1.19x AMD's instructions per
/// solve, in smaller supernodes (benches/comparing-revisions.md).
fn postordered(
    graph: &Graph,
    fwd: Vec<usize>,
    inv: Vec<usize>,
    lead: usize,
) -> (Vec<usize>, Vec<usize>) {
    const NONE: usize = usize::MAX;
    let n = fwd.len();
    // the elimination tree in the new numbering (Liu's algorithm, path compression)
    let (mut parent, mut ancestor) = (vec![NONE; n], vec![NONE; n]);
    for (k, &old) in fwd.iter().enumerate() {
        for &neighbour in graph.neighbours(old) {
            let mut r = inv[neighbour];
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
    // the forest of each part: a leading node whose parent trails is a root
    let same_part = |j: usize, p: usize| (j < lead) == (p < lead);
    let up = |j: usize| match parent[j] {
        p if p != NONE && same_part(j, p) => p,
        _ => NONE,
    };
    // children in increasing order, as linked lists (first child, next sibling)
    let (mut head, mut sibling) = (vec![NONE; n], vec![NONE; n]);
    for j in (0..n).rev() {
        if up(j) != NONE {
            sibling[j] = head[up(j)];
            head[up(j)] = j;
        }
    }
    // depth first from each root in increasing order, a node after its children
    let mut order = Vec::with_capacity(n);
    let mut stack = Vec::new();
    for root in (0..n).filter(|&j| up(j) == NONE) {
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
