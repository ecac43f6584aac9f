//! The sparse Cholesky factor A = P^T L L^T P (P the fill-reducing permutation)
//! with its two triangular substitutions apart: the one place where faer's sparse
//! Cholesky is called and its failures mapped ([`FactorError`]), for K0bar_ff, Mhat,
//! K_ff in statics, the mass at t = 0 and K - sigma M in the modal analysis.
//!
//! The time step needs the free increment only on the contact dofs before the LCP,
//! and the whole of it only after: so it runs the forward substitution z = L^-1 P r,
//! reads the contact dofs off z with the sparse columns Y = L^-1 P E_c, corrects
//! z -= Y y for the contact forces, and finishes with one back substitution
//! (docs/method.md section 4, "Algorithm per step", steps 1 and 4 in one solve).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::sparse::linalg::cholesky::supernodal::{SupernodalLltRef, SymbolicSupernodalCholesky};
use faer::sparse::linalg::cholesky::{SymbolicCholesky, SymbolicCholeskyRaw};
use faer::sparse::linalg::triangular_solve as sparse_triangular;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{get_global_parallelism, Accum, ColMut, ColRef, Conj, Mat, MatMut, Par, Side};
use std::sync::Arc;

use crate::linalg::spare::Spare;

pub use crate::linalg::ordering::Ordering;

/// A = P^T L L^T P, factored once.
#[derive(Clone)]
pub struct Factor {
    symbolic: Arc<SymbolicCholesky<usize>>,
    /// The ordering of `symbolic`: [`Ordering::Amd`] or [`Ordering::NestedDissection`].
    ordering: Ordering,
    /// The unknowns numbered last, after the others ([`Self::with_last`]); 0 for a
    /// plain fill-reducing ordering.
    last: usize,
    /// The values of L, in the layout of `symbolic`.
    values: Vec<f64>,
    /// How a simplicial L's one-column substitutions run, from its pattern.
    kernel: Kernel,
    /// The workspace of the last supernodal substitution and its number of
    /// right-hand sides: a time step's two substitutions of one column reuse it
    /// instead of sizing and allocating one each.
    scratch: Spare<(usize, MemBuffer)>,
}

/// Sparse columns of `nrows` rows in the factor's ordering, stored by runs of
/// consecutive rows instead of a row index per entry (8 bytes an entry, not 16): the
/// condensation's Y = L^-1 P E_c (docs/method.md section 4.7).
///
/// Column k of Y is nonzero on the elimination-tree path from the position of dof k
/// to the root only, and those rows come in runs (a supernode's columns are
/// consecutive, and so are the chains of AMD's elimination tree): on the friction
/// punch 3.0, 4.7 and 5.3 runs a column, of 18, 45 and 108 entries on average, at
/// 10 x 10, 40 x 40 and 100 x 100. Neighbouring contact dofs join each other's paths
/// after a few rows, and from there their columns have entries on the same rows. So
/// the columns are kept in groups of four (`LANES`; columns 4g..4g + 4 in group g,
/// fewer in the last), each group's rows cut into segments at every start and end of
/// a run of one of its columns: on a segment some of the group's columns (its lanes)
/// have entries on every row and the others none, and its values are stored row by
/// row, the lanes side by side, so that `dots` reads x once for all of them and the
/// values as one stream. On the punch 59, 84 and 93 % of the entries are on segments
/// of all four lanes.
///
/// The invariant every reader relies on: group g's segments are
/// `segments[first_segment[g]..first_segment[g + 1]]`, ascending and disjoint in
/// row, each of at least one row and ending at or before `nrows`, with 1 to 4 lanes,
/// ascending and below the group's width, and its values `values[value..value +
/// active * len]`; together they hold each entry of the group's columns once, and
/// none is an exact zero (zeros are not stored, so [`Self::nnz`] is the structural
/// count). Only [`Self::from_dense`] and [`Factor::unit_forward_columns`] build the
/// type, through `ColumnsBuilder`, which establishes the invariant.
#[derive(Clone, Debug)]
pub struct SparseColumns {
    nrows: usize,
    ncols: usize,
    first_segment: Vec<usize>,
    segments: Vec<Segment>,
    values: Vec<f64>,
}

/// The columns `dots` sums side by side: one column's sum is a chain of dependent
/// additions (4 cycles each), and four independent chains overlap.
const LANES: usize = 4;

/// Rows `row..row + len` of a group of columns on which `active` of them,
/// `lanes[..active]` (their places in the group, ascending), have entries on every
/// row and the others none; entry e of lane `lanes[j]` is `values[value + e * active
/// + j]`.
#[derive(Clone, Copy, Debug)]
struct Segment {
    row: usize,
    len: usize,
    active: usize,
    lanes: [usize; LANES],
    value: usize,
}

impl Segment {
    fn rows(&self) -> std::ops::Range<usize> {
        self.row..self.row + self.len
    }

    /// Where lane `lane` is among the active ones, if it is.
    fn place(&self, lane: usize) -> Option<usize> {
        self.lanes[..self.active].iter().position(|&l| l == lane)
    }
}

impl SparseColumns {
    /// The nonzero entries of dense `columns` of `nrows` rows each, one after the
    /// other (exact zeros, of either sign, are left out; NaN is kept).
    ///
    /// # Panics
    /// If a column is not of length `nrows`.
    pub fn from_dense<'a>(nrows: usize, columns: impl IntoIterator<Item = &'a [f64]>) -> Self {
        let mut builder = ColumnsBuilder::new(nrows);
        for column in columns {
            builder.push_dense(column);
        }
        builder.finish()
    }

    /// Column k's dot product with `x` (of `nrows` entries), summed in ascending row
    /// from the neutral element of `Iterator::sum`: the free increment's du_c = Y_c^T z
    /// (docs/method.md section 4.7).
    ///
    /// # Panics
    /// If x is not of length `nrows`.
    pub fn dot(&self, k: usize, x: &[f64]) -> f64 {
        assert_eq!(x.len(), self.nrows);
        let neutral: f64 = std::iter::empty::<f64>().sum();
        self.entries(k).fold(neutral, |a, (i, v)| a + v * x[i])
    }

    /// Every column's dot product with `x` (of `nrows` entries), passed to `out` with
    /// the column's index: the free increment's du_c = Y_c^T z (docs/method.md
    /// section 4.7). Each is summed in ascending row from the neutral element of
    /// `Iterator::sum`, so bit for bit [`Self::dot`]; but a group's four columns side
    /// by side, segment by segment (`Segment`): each entry of x read once for
    /// the lanes there, their values contiguous, and x and the values read as slices
    /// (bounds checked per segment, not per entry).
    ///
    /// # Panics
    /// If x is not of length `nrows`.
    // not inlined: one call a step, and profiles show it apart from the substitution
    #[inline(never)]
    pub fn dots(&self, x: &[f64], out: impl FnMut(usize, f64)) {
        self.dots_before(self.ncols, x, out);
    }

    /// [`Self::dots`] of the columns 0..end only (the groups that hold them are
    /// summed whole; `out` sees only columns below `end`): the lower triangle of
    /// S = Y^T Y.
    ///
    /// # Panics
    /// If x is not of length `nrows`.
    pub(crate) fn dots_before(&self, end: usize, x: &[f64], mut out: impl FnMut(usize, f64)) {
        assert_eq!(x.len(), self.nrows);
        let neutral: f64 = std::iter::empty::<f64>().sum();
        let end = end.min(self.ncols);
        let groups = self.first_segment.windows(2).take(end.div_ceil(LANES));
        for (g, bounds) in groups.enumerate() {
            let mut acc = [neutral; LANES];
            for segment in &self.segments[bounds[0]..bounds[1]] {
                match segment.active {
                    4 => add_segment::<4>(&mut acc, segment, x, &self.values),
                    3 => add_segment::<3>(&mut acc, segment, x, &self.values),
                    2 => add_segment::<2>(&mut acc, segment, x, &self.values),
                    _ => add_segment::<1>(&mut acc, segment, x, &self.values),
                }
            }
            let first = g * LANES;
            for (k, a) in (first..end.min(first + LANES)).zip(acc) {
                out(k, a);
            }
        }
    }

    /// x -= Y y (x of `nrows` entries, y of `ncols`): the recovery's z -= Y y
    /// (docs/method.md section 4.7), from the columns with y_k != 0 only, x_i - v y_k
    /// column after column in ascending k, each in ascending row. Each x_i so sees
    /// the same subtractions in the same order as with one column at a time; but a
    /// group's columns segment by segment, each segment's rows and values found once.
    ///
    /// # Panics
    /// If x is not of length `nrows` or y not of length `ncols`.
    pub fn subtract(&self, y: &[f64], x: &mut [f64]) {
        assert_eq!(x.len(), self.nrows);
        assert_eq!(y.len(), self.ncols);
        for (group, bounds) in y.chunks(LANES).zip(self.first_segment.windows(2)) {
            if group.iter().all(|&a| a == 0.0) {
                continue;
            }
            for segment in &self.segments[bounds[0]..bounds[1]] {
                match segment.active {
                    4 => subtract_segment::<4>(segment, group, x, &self.values),
                    3 => subtract_segment::<3>(segment, group, x, &self.values),
                    2 => subtract_segment::<2>(segment, group, x, &self.values),
                    _ => subtract_segment::<1>(segment, group, x, &self.values),
                }
            }
        }
    }

    /// Column k's entries (row, value), in ascending row.
    pub fn entries(&self, k: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.pieces(k).flat_map(move |(segment, j)| {
            let values = &self.values[segment.value..][..segment.active * segment.len];
            (segment.rows()).zip(values.iter().skip(j).step_by(segment.active).copied())
        })
    }

    /// The segments with entries of column k, and its place among their lanes.
    fn pieces(&self, k: usize) -> impl Iterator<Item = (&Segment, usize)> + '_ {
        assert!(k < self.ncols, "column {k} of {}", self.ncols);
        let (g, lane) = (k / LANES, k % LANES);
        (self.segments[self.first_segment[g]..self.first_segment[g + 1]].iter())
            .filter_map(move |segment| Some((segment, segment.place(lane)?)))
    }

    pub fn nrows(&self) -> usize {
        self.nrows
    }

    pub fn ncols(&self) -> usize {
        self.ncols
    }

    /// Stored entries: the nonzeros (no zero is stored).
    pub fn nnz(&self) -> usize {
        self.values.len()
    }
}

/// acc[lane] += v x_i over the segment's rows, ascending, for its `N` lanes
/// (N = `segment.active`): the lanes' sums are independent chains, so they overlap.
fn add_segment<const N: usize>(
    acc: &mut [f64; LANES],
    segment: &Segment,
    x: &[f64],
    values: &[f64],
) {
    debug_assert_eq!(segment.active, N);
    // in bounds by the invariant of SparseColumns: the segment's rows end at or
    // before nrows = x.len(), its values at or before values.len()
    let x = &x[segment.rows()];
    let (rows, _) = values[segment.value..][..N * x.len()].as_chunks::<N>();
    let mut a: [f64; N] = std::array::from_fn(|j| acc[segment.lanes[j]]);
    for (&xi, v) in x.iter().zip(rows) {
        for j in 0..N {
            a[j] += v[j] * xi;
        }
    }
    for (j, a) in a.into_iter().enumerate() {
        acc[segment.lanes[j]] = a;
    }
}

/// x_i -= v a over the segment's rows, ascending, for each of its `N` lanes in turn
/// (N = `segment.active`) whose a = `y[lane]` (y over the segment's group) is not
/// zero.
fn subtract_segment<const N: usize>(segment: &Segment, y: &[f64], x: &mut [f64], values: &[f64]) {
    debug_assert_eq!(segment.active, N);
    // in bounds by the invariant of SparseColumns, as in `add_segment`; a lane is
    // below the group's width, y.len()
    let x = &mut x[segment.rows()];
    let (rows, _) = values[segment.value..][..N * x.len()].as_chunks::<N>();
    for j in 0..N {
        let a = y[segment.lanes[j]];
        if a == 0.0 {
            continue;
        }
        for (xi, v) in x.iter_mut().zip(rows) {
            *xi -= v[j] * a;
        }
    }
}

/// [`SparseColumns`] column by column: each group's segments are formed once its
/// four columns are in.
struct ColumnsBuilder {
    out: SparseColumns,
    /// The columns of the group being filled.
    group: Vec<DenseRuns>,
}

/// A column's runs (first row, rows), ascending and apart, and their values.
struct DenseRuns {
    runs: Vec<(usize, usize)>,
    values: Vec<f64>,
}

impl ColumnsBuilder {
    fn new(nrows: usize) -> Self {
        Self {
            out: SparseColumns {
                nrows,
                ncols: 0,
                first_segment: vec![0],
                segments: Vec::new(),
                values: Vec::new(),
            },
            group: Vec::with_capacity(LANES),
        }
    }

    /// Appends the nonzero entries of `column` as one more column.
    ///
    /// # Panics
    /// If the column is not of length `nrows`.
    fn push_dense(&mut self, column: &[f64]) {
        assert_eq!(column.len(), self.out.nrows);
        let (mut runs, mut values) = (Vec::new(), Vec::new());
        let mut i = 0;
        while i < column.len() {
            if column[i] == 0.0 {
                i += 1;
                continue;
            }
            let row = i;
            while i < column.len() && column[i] != 0.0 {
                i += 1;
            }
            runs.push((row, i - row));
            values.extend_from_slice(&column[row..i]);
        }
        self.group.push(DenseRuns { runs, values });
        self.out.ncols += 1;
        if self.group.len() == LANES {
            self.close_group();
        }
    }

    /// The segments of the group's columns: their rows cut at every start and end of
    /// a run of one of them, each piece with the columns that have entries there.
    fn close_group(&mut self) {
        let mut cuts: Vec<usize> = (self.group.iter())
            .flat_map(|column| column.runs.iter().flat_map(|&(row, len)| [row, row + len]))
            .collect();
        cuts.sort_unstable();
        cuts.dedup();
        // per lane: its next run, and where that run's values start
        let mut next = [(0, 0); LANES];
        for piece in cuts.windows(2) {
            let (lo, hi) = (piece[0], piece[1]);
            let mut segment = Segment {
                row: lo,
                len: hi - lo,
                active: 0,
                lanes: [0; LANES],
                value: self.out.values.len(),
            };
            let mut starts = [0; LANES];
            for (lane, column) in self.group.iter().enumerate() {
                let (r, v) = &mut next[lane];
                let Some(&(row, len)) = column.runs.get(*r) else {
                    continue;
                };
                if row <= lo && hi <= row + len {
                    segment.lanes[segment.active] = lane;
                    starts[segment.active] = *v + (lo - row);
                    segment.active += 1;
                }
                if hi == row + len {
                    (*r, *v) = (*r + 1, *v + len);
                }
            }
            if segment.active == 0 {
                continue;
            }
            for e in 0..segment.len {
                for (j, &lane) in segment.lanes[..segment.active].iter().enumerate() {
                    self.out.values.push(self.group[lane].values[starts[j] + e]);
                }
            }
            self.out.segments.push(segment);
        }
        self.out.first_segment.push(self.out.segments.len());
        self.group.clear();
    }

    fn finish(mut self) -> SparseColumns {
        if !self.group.is_empty() {
            self.close_group();
        }
        self.out
    }
}

/// How [`Factor::forward`] and [`Factor::back`] substitute one column on a
/// simplicial L: decided once from its pattern ([`Kernel::of`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kernel {
    /// Any pattern: [`simplicial_forward`], [`simplicial_back`].
    General,
    /// At most one entry below the diagonal in each column (a forest of chains: the
    /// factor of a 1-D bar): [`chain_forward`], [`chain_back`].
    Chains,
    /// Chains whose columns 0..s and s..n (`Pair(s)`) are independent, no column
    /// below s with its entry on a row at or after s: two sets of trees of the
    /// elimination forest, as the two bars of a contact, whose dependent operations
    /// overlap when substituted together ([`pair_forward`], [`pair_back`]).
    Pair(usize),
}

impl Kernel {
    /// The kernel of a simplicial L of pattern `l` (each column's diagonal first):
    /// for a factor of chains, [`Kernel::Pair`] at its most balanced split (the
    /// first of them), [`Kernel::Chains`] if it has none (one tree, or trees whose
    /// columns interleave). However unbalanced, a split does not cost more than
    /// [`chain_forward`]: the longer group's rest runs the same loop.
    fn of(l: SymbolicSparseColMatRef<'_, usize>) -> Self {
        let n = l.ncols();
        if !l.col_ptr().windows(2).all(|w| w[1] - w[0] <= 2) {
            return Kernel::General;
        }
        // s = j + 1 splits iff no column up to j has its entry below row j
        let mut reach = 0;
        let mut best = 0;
        for j in 0..n {
            let rows = l.row_idx_of_col_raw(j);
            reach = reach.max(rows.last().copied().unwrap_or(j));
            let s = j + 1;
            if reach <= j && s.min(n - s) > best.min(n - best) {
                best = s;
            }
        }
        if best > 0 {
            Kernel::Pair(best)
        } else {
            Kernel::Chains
        }
    }
}

/// Why a matrix was not factored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FactorError {
    /// The symbolic analysis ran out of memory or of index range.
    #[error("the matrix is too large to factor")]
    TooLarge,
    /// A pivot was not positive: the matrix is not numerically positive definite.
    #[error("the matrix is not numerically positive definite")]
    NotPositiveDefinite,
}

impl Factor {
    /// Factors the symmetric positive definite `a` from its lower triangle, in the
    /// ordering of fewer entries in L ([`Ordering::Fewest`]).
    pub fn new(a: SparseColMatRef<'_, usize, f64>) -> Result<Self, FactorError> {
        Self::with_ordering(a, Ordering::default())
    }

    /// Factors `a` (as [`Self::new`]) in the fill-reducing ordering `ordering`.
    pub fn with_ordering(
        a: SparseColMatRef<'_, usize, f64>,
        ordering: Ordering,
    ) -> Result<Self, FactorError> {
        Self::with_last(a, ordering, &[])
    }

    /// Factors `a` with the unknowns `last` (original indices, ascending, without
    /// repeats) numbered after all others, which `ordering` orders on the graph they
    /// span: every column L^-1 P e_i of an i in `last` is then zero above row
    /// n - last.len() (the condensation's Y, `unit_forward_columns`).
    ///
    /// # Panics
    /// If an index of `last` is not below n.
    pub fn with_last(
        a: SparseColMatRef<'_, usize, f64>,
        ordering: Ordering,
        last: &[usize],
    ) -> Result<Self, FactorError> {
        debug_assert!(
            last.windows(2).all(|w| w[0] < w[1]),
            "ascending, no repeats"
        );
        let (symbolic, ordering) = crate::linalg::ordering::analyse(a.symbolic(), ordering, last)
            .map_err(|_| FactorError::TooLarge)?;
        Self::numeric(Arc::new(symbolic), (ordering, last.len()), a)
    }

    /// Factors `a`, of the same pattern as the matrix this factor came from, reusing
    /// its symbolic analysis (ordering and elimination tree).
    pub(crate) fn refactor(&self, a: SparseColMatRef<'_, usize, f64>) -> Result<Self, FactorError> {
        Self::numeric(self.symbolic.clone(), (self.ordering, self.last), a)
    }

    /// The numeric factorisation of `a` on the analysis `symbolic`.
    fn numeric(
        symbolic: Arc<SymbolicCholesky<usize>>,
        (ordering, last): (Ordering, usize),
        a: SparseColMatRef<'_, usize, f64>,
    ) -> Result<Self, FactorError> {
        let mut values = vec![0.0; symbolic.len_val()];
        let par = get_global_parallelism();
        let scratch = symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default());
        symbolic
            .factorize_numeric_llt(
                &mut values,
                a,
                Side::Lower,
                Default::default(),
                par,
                MemStack::new(&mut MemBuffer::new(scratch)),
                Default::default(),
            )
            .map_err(|_| FactorError::NotPositiveDefinite)?;
        let kernel = match symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => Kernel::of(s.factor()),
            SymbolicCholeskyRaw::Supernodal(_) => Kernel::General,
        };
        Ok(Self {
            symbolic,
            ordering,
            last,
            values,
            kernel,
            scratch: Spare::default(),
        })
    }

    /// The fill-reducing ordering this factor uses ([`Ordering::Amd`] or
    /// [`Ordering::NestedDissection`]).
    pub fn ordering(&self) -> Ordering {
        self.ordering
    }

    /// How many unknowns are numbered last ([`Self::with_last`]); 0 for a plain
    /// fill-reducing ordering.
    pub fn last(&self) -> usize {
        self.last
    }

    pub fn n(&self) -> usize {
        self.symbolic.nrows()
    }

    /// Whether faer chose its supernodal (blocked) layout rather than the simplicial
    /// one (it does for larger, denser factors).
    pub fn is_supernodal(&self) -> bool {
        matches!(self.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_))
    }

    /// Stored entries of L.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// Position of the original index `i` in the factor's ordering (P e_i = e_pos).
    pub fn position(&self, i: usize) -> usize {
        match self.symbolic.perm() {
            Some(perm) => perm.arrays().1[i],
            None => i,
        }
    }

    /// z = P r (z_i = r_fwd(i)).
    ///
    /// # Panics
    /// If r or z is not of length n.
    pub(crate) fn permute(&self, r: &[f64], z: &mut [f64]) {
        match self.symbolic.perm() {
            Some(perm) => gather_by(perm.arrays().0, r, z),
            None => z.copy_from_slice(r),
        }
    }

    /// r = P^T z.
    ///
    /// # Panics
    /// If r or z is not of length n.
    pub(crate) fn unpermute(&self, z: &[f64], r: &mut [f64]) {
        match self.symbolic.perm() {
            Some(perm) => gather_by(perm.arrays().1, z, r),
            None => r.copy_from_slice(z),
        }
    }

    /// z <- L^-1 z, in the factor's ordering. Sequential: a substitution with a few
    /// right-hand sides is bound by reading L, and waking threads for each
    /// supernode between two steps' work costs more than it gains.
    pub fn forward(&self, z: MatMut<'_, f64>) {
        let par = Par::Seq;
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                let l = SparseColMatRef::new(s.factor(), &self.values);
                match (one_column(z), self.kernel) {
                    (Ok(x), Kernel::Pair(s)) => pair_forward(l, x, s),
                    (Ok(x), Kernel::Chains) => chain_forward(l, x),
                    (Ok(x), Kernel::General) => simplicial_forward(l, x),
                    (Err(z), _) => {
                        sparse_triangular::solve_lower_triangular_in_place(l, Conj::No, z, par)
                    }
                }
            }
            SymbolicCholeskyRaw::Supernodal(s) => {
                let l = supernodal_ref(s, &self.values);
                let ncols = z.ncols();
                let mut buf = self.workspace(s, ncols, par);
                l.l_solve_with_conj(Conj::No, z, par, MemStack::new(&mut buf));
                self.scratch.put((ncols, buf));
            }
        }
    }

    /// z <- L^-T z, in the factor's ordering (sequential, as [`Self::forward`]).
    pub fn back(&self, z: MatMut<'_, f64>) {
        let par = Par::Seq;
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                let l = SparseColMatRef::new(s.factor(), &self.values);
                match (one_column(z), self.kernel) {
                    (Ok(x), Kernel::Pair(s)) => pair_back(l, x, s),
                    (Ok(x), Kernel::Chains) => chain_back(l, x),
                    (Ok(x), Kernel::General) => simplicial_back(l, x),
                    (Err(z), _) => sparse_triangular::solve_lower_triangular_transpose_in_place(
                        l,
                        Conj::No,
                        z,
                        par,
                    ),
                }
            }
            SymbolicCholeskyRaw::Supernodal(s) => {
                let l = supernodal_ref(s, &self.values);
                let ncols = z.ncols();
                let mut buf = self.workspace(s, ncols, par);
                l.l_transpose_solve_with_conj(Conj::No, z, par, MemStack::new(&mut buf));
                self.scratch.put((ncols, buf));
            }
        }
    }

    /// The workspace of a supernodal substitution with `ncols` right-hand sides: the
    /// kept one if it was made for as many, else a new one.
    fn workspace(
        &self,
        s: &SymbolicSupernodalCholesky<usize>,
        ncols: usize,
        par: Par,
    ) -> MemBuffer {
        match self.scratch.take() {
            Some((n, buf)) if n == ncols => buf,
            _ => MemBuffer::new(s.solve_in_place_scratch::<f64>(ncols, par)),
        }
    }

    /// x <- A^-1 x (one forward and one back substitution).
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let n = x.len();
        self.solve_columns_in_place(MatMut::from_column_major_slice_mut(x, n, 1));
    }

    /// X <- A^-1 X for every (contiguous) column of X.
    pub(crate) fn solve_columns_in_place(&self, mut x: MatMut<'_, f64>) {
        let (n, k) = (x.nrows(), x.ncols());
        let mut z = Mat::<f64>::zeros(n, k);
        for j in 0..k {
            self.permute(column(x.rb().col(j)), column_mut(z.col_mut(j)));
        }
        self.forward(z.as_mut());
        self.back(z.as_mut());
        for j in 0..k {
            self.unpermute(column(z.col(j)), column_mut(x.rb_mut().col_mut(j)));
        }
    }

    /// The columns L^-1 P e_i for the original indices `dofs`, sparse: each is
    /// nonzero on the ancestors of pos(i) in the elimination tree only, so the
    /// forward substitutions skip the supernodes where a block of columns is still
    /// zero, and exact zeros are not stored.
    pub fn unit_forward_columns(&self, dofs: &[usize]) -> SparseColumns {
        const BLOCK: usize = 32;
        let n = self.n();
        let mut out = ColumnsBuilder::new(n);
        for block in dofs.chunks(BLOCK) {
            let mut x = Mat::<f64>::zeros(n, block.len());
            for (k, &d) in block.iter().enumerate() {
                x[(self.position(d), k)] = 1.0;
            }
            match self.symbolic.raw() {
                SymbolicCholeskyRaw::Simplicial(_) => self.forward(x.as_mut()),
                SymbolicCholeskyRaw::Supernodal(s) => self.forward_from_zero(s, x.as_mut()),
            }
            for k in 0..block.len() {
                out.push_dense(column(x.col(k)));
            }
        }
        out.finish()
    }

    /// Stored entries of the columns L^-1 P e_i for the original indices `dofs` (as
    /// `unit_forward_columns` keeps them: the condensation's nnz(Y)).
    pub fn unit_forward_nnz(&self, dofs: &[usize]) -> usize {
        self.unit_forward_columns(dofs).nnz()
    }

    /// x <- L^-1 x supernode by supernode, skipping those whose block of x is zero
    /// (they add nothing below them).
    fn forward_from_zero(&self, s: &SymbolicSupernodalCholesky<usize>, mut x: MatMut<'_, f64>) {
        let l = supernodal_ref(s, &self.values);
        let k = x.ncols();
        for sn in 0..s.n_supernodes() {
            let node = l.supernode(sn);
            let ls = node.val();
            let size = ls.ncols();
            let start = node.start();
            let top = x.rb().subrows(start, size);
            if (0..k).all(|j| top.col(j).iter().all(|&v| v == 0.0)) {
                continue;
            }
            let (l_top, l_bot) = ls.split_at_row(size);
            let mut x_top = x.rb_mut().subrows_mut(start, size);
            solve_lower_triangular_in_place(l_top, x_top.rb_mut(), Par::Seq);
            let mut tmp = Mat::<f64>::zeros(node.pattern().len(), k);
            matmul(
                tmp.as_mut(),
                Accum::Replace,
                l_bot,
                x_top.rb(),
                1.0,
                Par::Seq,
            );
            for j in 0..k {
                for (idx, &i) in node.pattern().iter().enumerate() {
                    x[(i, j)] -= tmp[(idx, j)];
                }
            }
        }
    }
}

/// out_k = x_index(k) for one of a permutation's two index arrays (each a
/// permutation of 0..n, faer's invariant of `Perm`): a time step applies P and P^T
/// to vectors of n entries, so the indices are checked by one length test, not one
/// test per entry.
fn gather_by(index: &[usize], x: &[f64], out: &mut [f64]) {
    assert!(x.len() == index.len() && out.len() == index.len());
    for (o, &i) in out.iter_mut().zip(index) {
        debug_assert!(i < x.len());
        // SAFETY: i < index.len() = x.len(), since `index` permutes 0..index.len()
        *o = unsafe { *x.get_unchecked(i) };
    }
}

/// `z` as a slice if it is one contiguous column (a time step's substitutions).
fn one_column(z: MatMut<'_, f64>) -> Result<&mut [f64], MatMut<'_, f64>> {
    if z.ncols() == 1 && (z.row_stride() == 1 || z.nrows() <= 1) {
        Ok(column_mut(z.col_mut(0)))
    } else {
        Err(z)
    }
}

/// x <- L^-1 x for a simplicial L, each column's diagonal entry first: faer's
/// `solve_lower_triangular_in_place` for one column, in its order of operations (the
/// same results to the bit), without its generic per-entry index handling (at 210
/// dofs it took 11 instructions per entry of L).
fn simplicial_forward(l: SparseColMatRef<'_, usize, f64>, x: &mut [f64]) {
    assert_eq!(x.len(), l.nrows());
    for j in 0..x.len() {
        let (rows, values) = (l.symbolic().row_idx_of_col_raw(j), l.val_of_col(j));
        let xj = x[j] * (1.0 / values[0]);
        x[j] = xj;
        for (&i, &lij) in rows[1..].iter().zip(&values[1..]) {
            // SAFETY: a row index of a column of L is below L's nrows (faer's
            // invariant of the symbolic factor), which is x.len() (asserted above)
            unsafe { *x.get_unchecked_mut(i) -= lij * xj };
        }
    }
}

/// x <- L^-T x for a simplicial L: faer's `solve_lower_triangular_transpose_in_place`
/// for one column, in its order of operations (each column's dot product summed
/// from its last entry up), as [`simplicial_forward`].
fn simplicial_back(l: SparseColMatRef<'_, usize, f64>, x: &mut [f64]) {
    assert_eq!(x.len(), l.nrows());
    for j in (0..x.len()).rev() {
        let (rows, values) = (l.symbolic().row_idx_of_col_raw(j), l.val_of_col(j));
        let mut acc = 0.0;
        for (&i, &lij) in rows[1..].iter().zip(&values[1..]).rev() {
            // SAFETY: as in `simplicial_forward`, i < L's nrows = x.len()
            acc += lij * unsafe { x.get_unchecked(i) };
        }
        x[j] = (x[j] - acc) * (1.0 / values[0]);
    }
}

/// [`simplicial_forward`] for an L with at most one entry below the diagonal in
/// each column (a forest of chains: the factor of a 1-D bar), the same operations
/// in the same order: [`chain_forward_column`] for every column, ascending.
fn chain_forward(l: SparseColMatRef<'_, usize, f64>, x: &mut [f64]) {
    assert_eq!(x.len(), l.nrows());
    let mut next = None;
    for j in 0..x.len() {
        chain_forward_column(l, x, j, &mut next);
    }
}

/// [`chain_forward`] for an L whose columns 0..s and s..n are independent
/// ([`Kernel::Pair`]): the two groups' columns in turn, one of each, then the rest
/// of the longer one, each group in ascending order with its own carried x.
///
/// Bit for bit [`chain_forward`]: column j reads x_j and writes x_j and x_p (p its
/// entry's row, its parent), and j and p are in one group. So within a group every
/// x entry receives the same operations in the same order as in 0..n (x_i -= L_ij
/// x_j for its children j ascending, then x_i * (1 / L_ii)), and no column of the
/// other group touches it: how the two groups' columns alternate changes no
/// result. A group's next column after j is j + 1 while it has one, and a column
/// whose entry is on row j + 1 has j + 1 in its group (below s if j is), so the
/// carry of [`chain_forward_column`] holds per group.
fn pair_forward(l: SparseColMatRef<'_, usize, f64>, x: &mut [f64], s: usize) {
    let n = x.len();
    assert!(n == l.nrows() && s <= n);
    let both = s.min(n - s);
    let (mut next_a, mut next_b) = (None, None);
    for k in 0..both {
        chain_forward_column(l, x, k, &mut next_a);
        chain_forward_column(l, x, s + k, &mut next_b);
    }
    for j in both..s {
        chain_forward_column(l, x, j, &mut next_a);
    }
    for j in s + both..n {
        chain_forward_column(l, x, j, &mut next_b);
    }
}

/// Column j of [`simplicial_forward`] on an L of chains, `next` the update of x_j
/// that column j - 1 kept in a register, if it did. When column j's entry is on row
/// j + 1 (its parent in the elimination tree is the next column), that update of
/// x_(j+1) is kept in `next` for column j + 1, which reads it next (no other column
/// writes x_(j+1) in between), instead of stored and loaded again: the store and
/// load were a third of each column's chain of dependent operations.
#[inline(always)]
fn chain_forward_column(
    l: SparseColMatRef<'_, usize, f64>,
    x: &mut [f64],
    j: usize,
    next: &mut Option<f64>,
) {
    let (rows, values) = (l.symbolic().row_idx_of_col_raw(j), l.val_of_col(j));
    debug_assert!(rows.len() <= 2, "one entry below the diagonal at most");
    let xj = next.take().unwrap_or(x[j]) * (1.0 / values[0]);
    x[j] = xj;
    if let (Some(&i), Some(&lij)) = (rows.get(1), values.get(1)) {
        if i == j + 1 {
            *next = Some(x[i] - lij * xj);
        } else {
            x[i] -= lij * xj;
        }
    }
}

/// [`simplicial_back`] for an L of chains (as [`chain_forward`]):
/// [`chain_back_column`] for every column, descending.
fn chain_back(l: SparseColMatRef<'_, usize, f64>, x: &mut [f64]) {
    assert_eq!(x.len(), l.nrows());
    let mut solved = 0.0;
    for j in (0..x.len()).rev() {
        chain_back_column(l, x, j, &mut solved);
    }
}

/// [`chain_back`] for an L whose columns 0..s and s..n are independent
/// ([`Kernel::Pair`]): the two groups' columns in turn, one of each, then the rest
/// of the longer one, each group in descending order with its own last solved x.
/// Bit for bit [`chain_back`], as [`pair_forward`] is [`chain_forward`]: column j
/// reads x_p of its parent p, in its group and solved before it there, and writes
/// x_j alone.
fn pair_back(l: SparseColMatRef<'_, usize, f64>, x: &mut [f64], s: usize) {
    let n = x.len();
    assert!(n == l.nrows() && s <= n);
    let both = s.min(n - s);
    let (mut solved_a, mut solved_b) = (0.0, 0.0);
    for k in 1..=both {
        chain_back_column(l, x, s - k, &mut solved_a);
        chain_back_column(l, x, n - k, &mut solved_b);
    }
    for j in (0..s - both).rev() {
        chain_back_column(l, x, j, &mut solved_a);
    }
    for j in (s..n - both).rev() {
        chain_back_column(l, x, j, &mut solved_b);
    }
}

/// Column j of [`simplicial_back`] on an L of chains, `solved` the x_(j+1) just
/// solved: it is read from this register rather than loaded after its store when
/// it is column j's entry below the diagonal; x_j is left in it.
#[inline(always)]
fn chain_back_column(
    l: SparseColMatRef<'_, usize, f64>,
    x: &mut [f64],
    j: usize,
    solved: &mut f64,
) {
    let (rows, values) = (l.symbolic().row_idx_of_col_raw(j), l.val_of_col(j));
    debug_assert!(rows.len() <= 2, "one entry below the diagonal at most");
    let mut acc = 0.0;
    if let (Some(&i), Some(&lij)) = (rows.get(1), values.get(1)) {
        acc += lij * if i == j + 1 { *solved } else { x[i] };
    }
    *solved = (x[j] - acc) * (1.0 / values[0]);
    x[j] = *solved;
}

fn column(c: ColRef<'_, f64>) -> &[f64] {
    c.try_as_col_major().expect("contiguous column").as_slice()
}

fn column_mut(c: ColMut<'_, f64>) -> &mut [f64] {
    c.try_as_col_major_mut()
        .expect("contiguous column")
        .as_slice_mut()
}

fn supernodal_ref<'a>(
    s: &'a SymbolicSupernodalCholesky<usize>,
    values: &'a [f64],
) -> SupernodalLltRef<'a, usize, f64> {
    SupernodalLltRef::new(s, values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};
    use proptest::prelude::*;

    /// A lower triangular L of size n, each column's diagonal first, with the
    /// entries `below[j]` (offset of the row below j + 1, value) in column j.
    fn lower(diagonal: &[f64], below: &[Vec<(usize, f64)>]) -> SparseColMat<usize, f64> {
        let n = diagonal.len();
        let mut t = Vec::new();
        for j in 0..n {
            t.push(Triplet::new(j, j, diagonal[j]));
            for &(offset, v) in &below[j] {
                if j + 1 + offset < n {
                    t.push(Triplet::new(j + 1 + offset, j, v));
                }
            }
        }
        SparseColMat::try_new_from_triplets(n, n, &t).expect("indices in range")
    }

    /// Signed zeros, ordinary values, tiny normal ones and subnormals.
    fn value() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(0.0),
            Just(-0.0),
            -4.0..4.0f64,
            -1e-300..1e-300f64,
            -4e-310..4e-310f64
        ]
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// One of the one-column substitutions, in place.
    type Substitution<'a> = &'a dyn Fn(SparseColMatRef<'_, usize, f64>, &mut [f64]);

    /// faer's substitutions, and then ours with `forward` and `back`, on `x`: the
    /// two results to the bit, forward and then back.
    fn against_faer(
        l: SparseColMatRef<'_, usize, f64>,
        x: &[f64],
        (forward, back): (Substitution<'_>, Substitution<'_>),
    ) -> [(Vec<u64>, Vec<u64>); 2] {
        let mut faers = Mat::from_fn(x.len(), 1, |i, _| x[i]);
        let mut ours = x.to_vec();
        sparse_triangular::solve_lower_triangular_in_place(l, Conj::No, faers.as_mut(), Par::Seq);
        forward(l, &mut ours);
        let after_forward = (bits(&ours), bits(column(faers.col(0))));
        sparse_triangular::solve_lower_triangular_transpose_in_place(
            l,
            Conj::No,
            faers.as_mut(),
            Par::Seq,
        );
        back(l, &mut ours);
        [after_forward, (bits(&ours), bits(column(faers.col(0))))]
    }

    /// Entries below the diagonal of chains for a forest of `sizes.len()` groups of
    /// consecutive columns (`sizes` of them each): in each column at most one, on
    /// the next row mostly, sometimes further down (the parent not the next column)
    /// or none, and always within the column's group (so the groups' trees are
    /// apart).
    fn forest(sizes: &[usize]) -> impl Strategy<Value = Vec<Vec<(usize, f64)>>> {
        let ends: Vec<usize> = (sizes.iter())
            .scan(0, |end, &size| {
                *end += size;
                Some(std::iter::repeat_n(*end, size))
            })
            .flatten()
            .collect();
        let entry = (prop_oneof![4 => Just(0usize), 1 => 1usize..6], value());
        let n = ends.len();
        proptest::collection::vec(proptest::option::weighted(0.9, entry), n).prop_map(
            move |below| {
                (below.into_iter().enumerate())
                    .map(|(j, e)| e.filter(|&(offset, _)| j + 1 + offset < ends[j]))
                    .map(|e| e.into_iter().collect())
                    .collect()
            },
        )
    }

    /// The splits of L's columns into independent 0..s and s..n (0 < s < n), by
    /// their definition: no column below s with an entry on a row at or after s.
    fn splits(l: SparseColMatRef<'_, usize, f64>) -> Vec<usize> {
        let n = l.ncols();
        (1..n)
            .filter(|&s| (0..s).all(|j| l.symbolic().row_idx_of_col_raw(j).iter().all(|&i| i < s)))
            .collect()
    }

    fn diagonal(n: usize) -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(prop_oneof![0.5..4.0f64, -4.0..-0.5f64], n)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2048, ..ProptestConfig::default() })]

        /// The one-column substitutions give faer's results to the bit (no
        /// tolerance: they must do its operations in its order) on lower triangles
        /// with up to three entries below the diagonal per column, on the next row
        /// or further, and right-hand sides with signed zeros and subnormals.
        #[test]
        fn simplicial_substitutions_match_faer(
            (d, below, x) in (1usize..40).prop_flat_map(|n| (
                diagonal(n),
                proptest::collection::vec(proptest::collection::vec((0usize..6, value()), 0..4), n),
                proptest::collection::vec(value(), n),
            ))
        ) {
            let l = lower(&d, &below);
            for (ours, faers) in against_faer(l.as_ref(), &x, (&simplicial_forward, &simplicial_back)) {
                prop_assert_eq!(ours, faers);
            }
        }

        /// [`chain_forward`] and [`chain_back`] give faer's results to the bit on
        /// chains: at most one entry below the diagonal per column, mostly on the
        /// next row (the carried register) and sometimes further down or none.
        #[test]
        fn chain_substitutions_match_faer(
            (d, below, x) in (1usize..60).prop_flat_map(|n| (
                diagonal(n),
                proptest::collection::vec(proptest::option::weighted(0.8, (prop_oneof![4 => Just(0usize), 1 => 1usize..6], value())), n),
                proptest::collection::vec(value(), n),
            ))
        ) {
            let below: Vec<Vec<_>> = below.into_iter().map(|e| e.into_iter().collect()).collect();
            let l = lower(&d, &below);
            prop_assert!(l.symbolic().col_ptr().windows(2).all(|w| w[1] - w[0] <= 2));
            let splits = splits(l.as_ref());
            match Kernel::of(l.symbolic()) {
                Kernel::Chains => prop_assert!(splits.is_empty()),
                Kernel::Pair(s) => prop_assert!(splits.contains(&s)),
                Kernel::General => prop_assert!(false, "chains taken for a general L"),
            }
            for (ours, faers) in against_faer(l.as_ref(), &x, (&chain_forward, &chain_back)) {
                prop_assert_eq!(ours, faers);
            }
        }

        /// [`pair_forward`] and [`pair_back`] give faer's results to the bit on
        /// forests of chains in two to four groups of consecutive columns, of 1 to
        /// 49 columns each (balanced and not), at every split of the columns into
        /// two independent sets; and [`Kernel::of`] picks a split, the most
        /// balanced one.
        #[test]
        fn pair_substitutions_match_faer(
            (d, below, x) in proptest::collection::vec(1usize..50, 2..5).prop_flat_map(|sizes| {
                let n = sizes.iter().sum();
                (diagonal(n), forest(&sizes), proptest::collection::vec(value(), n))
            })
        ) {
            let l = lower(&d, &below);
            let n = x.len();
            let splits = splits(l.as_ref());
            prop_assert!(!splits.is_empty(), "the groups' bounds split");
            let balance = |s: usize| s.min(n - s);
            let best = splits.iter().map(|&s| balance(s)).max();
            match Kernel::of(l.symbolic()) {
                Kernel::Pair(s) => {
                    prop_assert!(splits.contains(&s));
                    prop_assert_eq!(Some(balance(s)), best);
                }
                other => prop_assert!(false, "{other:?} for a forest with splits {splits:?}"),
            }
            for &s in &splits {
                let forward = |l: SparseColMatRef<'_, usize, f64>, x: &mut [f64]| pair_forward(l, x, s);
                let back = |l: SparseColMatRef<'_, usize, f64>, x: &mut [f64]| pair_back(l, x, s);
                for (ours, faers) in against_faer(l.as_ref(), &x, (&forward, &back)) {
                    prop_assert_eq!(ours, faers, "split at {}", s);
                }
            }
        }

        /// The factor of two bars apart (two tridiagonal blocks, of 2 to 199 dofs
        /// each) is substituted by the pair of chains, split at the bars, and its
        /// one-column `forward` and `back` give faer's results on its L to the bit.
        #[test]
        fn two_bars_are_substituted_as_a_pair(
            (sizes, x) in (2usize..200, 2usize..200)
                .prop_flat_map(|(a, b)| (Just((a, b)), proptest::collection::vec(value(), a + b)))
        ) {
            let n = sizes.0 + sizes.1;
            let mut t = Vec::new();
            for (first, size) in [(0, sizes.0), (sizes.0, sizes.1)] {
                for i in first..first + size {
                    t.push(Triplet::new(i, i, 2.5));
                    if i + 1 < first + size {
                        t.push(Triplet::new(i + 1, i, -1.0));
                    }
                }
            }
            let a = SparseColMat::try_new_from_triplets(n, n, &t).expect("indices in range");
            let f = Factor::new(a.as_ref()).expect("positive definite");
            let SymbolicCholeskyRaw::Simplicial(symbolic) = f.symbolic.raw() else {
                panic!("a factor of chains is simplicial");
            };
            let Kernel::Pair(s) = f.kernel else {
                panic!("{:?} for two bars", f.kernel);
            };
            prop_assert_eq!(s.min(n - s), sizes.0.min(sizes.1));
            let l = SparseColMatRef::new(symbolic.factor(), &f.values);
            let forward = |_: SparseColMatRef<'_, usize, f64>, x: &mut [f64]| {
                f.forward(MatMut::from_column_major_slice_mut(x, n, 1))
            };
            let back = |_: SparseColMatRef<'_, usize, f64>, x: &mut [f64]| {
                f.back(MatMut::from_column_major_slice_mut(x, n, 1))
            };
            for (ours, faers) in against_faer(l, &x, (&forward, &back)) {
                prop_assert_eq!(ours, faers);
            }
        }
    }
}
