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
use faer::sparse::SparseColMatRef;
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
    /// The workspace of the last supernodal substitution and its number of
    /// right-hand sides: a time step's two substitutions of one column reuse it
    /// instead of sizing and allocating one each.
    scratch: Spare<(usize, MemBuffer)>,
}

/// Sparse columns of `nrows` rows in the factor's ordering: column k holds
/// `rows[ptr[k]..ptr[k + 1]]` and `values[ptr[k]..ptr[k + 1]]`, every row below
/// `nrows` (built only by [`Factor::unit_forward_columns`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct SparseColumns {
    nrows: usize,
    ptr: Vec<usize>,
    rows: Vec<usize>,
    values: Vec<f64>,
}

impl SparseColumns {
    /// Column k's dot product with `x` (of `nrows` entries), summed in the column's
    /// order: the free increment's du_c = Y_c^T z (docs/method.md section 4.7).
    ///
    /// # Panics
    /// If x is not of length `nrows`.
    pub fn dot(&self, k: usize, x: &[f64]) -> f64 {
        assert_eq!(x.len(), self.nrows);
        let (rows, values) = self.col(k);
        (rows.iter().zip(values))
            .map(|(&i, &v)| {
                debug_assert!(i < x.len());
                // SAFETY: every row is below nrows = x.len() (the type's invariant)
                v * unsafe { *x.get_unchecked(i) }
            })
            .sum()
    }

    /// Every column's dot product with `x` (of `nrows` entries), passed to `out` with
    /// the column's index: the free increment's du_c = Y_c^T z (docs/method.md
    /// section 4.7). Each is summed in its column's order from the neutral element of
    /// `Iterator::sum`, so bit for bit [`Self::dot`]; but four columns side by side,
    /// since one column's sum is a chain of dependent additions (4 cycles each) and
    /// four independent chains overlap.
    ///
    /// # Panics
    /// If x is not of length `nrows`.
    pub fn dots(&self, x: &[f64], mut out: impl FnMut(usize, f64)) {
        const LANES: usize = 4;
        assert_eq!(x.len(), self.nrows);
        let term = |i: usize, v: f64| {
            debug_assert!(i < x.len());
            // SAFETY: every row is below nrows = x.len() (the type's invariant)
            v * unsafe { *x.get_unchecked(i) }
        };
        let neutral: f64 = std::iter::empty::<f64>().sum();
        let n = self.ncols();
        let mut k = 0;
        while k + LANES <= n {
            let cols: [(&[usize], &[f64]); LANES] = std::array::from_fn(|c| self.col(k + c));
            let common = cols.iter().map(|(rows, _)| rows.len()).min().unwrap_or(0);
            let heads = cols.map(|(rows, values)| (&rows[..common], &values[..common]));
            let mut acc = [neutral; LANES];
            for e in 0..common {
                for (a, (rows, values)) in acc.iter_mut().zip(&heads) {
                    *a += term(rows[e], values[e]);
                }
            }
            for (c, ((rows, values), a)) in cols.iter().zip(acc).enumerate() {
                let tail = rows[common..].iter().zip(&values[common..]);
                out(k + c, tail.fold(a, |a, (&i, &v)| a + term(i, v)));
            }
            k += LANES;
        }
        for k in k..n {
            out(k, self.dot(k, x));
        }
    }

    /// x -= column k times `a`: the recovery's z -= Y y (docs/method.md section 4.7).
    ///
    /// # Panics
    /// If x is not of length `nrows`.
    pub fn subtract(&self, k: usize, a: f64, x: &mut [f64]) {
        assert_eq!(x.len(), self.nrows);
        let (rows, values) = self.col(k);
        for (&i, &v) in rows.iter().zip(values) {
            debug_assert!(i < x.len());
            // SAFETY: every row is below nrows = x.len() (the type's invariant)
            unsafe { *x.get_unchecked_mut(i) -= v * a };
        }
    }

    /// Column k as (rows, values).
    pub fn col(&self, k: usize) -> (&[usize], &[f64]) {
        let range = self.ptr[k]..self.ptr[k + 1];
        (&self.rows[range.clone()], &self.values[range])
    }

    pub fn ncols(&self) -> usize {
        self.ptr.len() - 1
    }

    /// Stored entries.
    pub fn nnz(&self) -> usize {
        self.rows.len()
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
        Ok(Self {
            symbolic,
            ordering,
            last,
            values,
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
                match one_column(z) {
                    Ok(x) => simplicial_forward(l, x),
                    Err(z) => {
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
                match one_column(z) {
                    Ok(x) => simplicial_back(l, x),
                    Err(z) => sparse_triangular::solve_lower_triangular_transpose_in_place(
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
    pub(crate) fn unit_forward_columns(&self, dofs: &[usize]) -> SparseColumns {
        const BLOCK: usize = 32;
        let n = self.n();
        let mut out = SparseColumns {
            nrows: n,
            ptr: vec![0],
            ..Default::default()
        };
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
                for (i, &v) in column(x.col(k))
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| **v != 0.0)
                {
                    out.rows.push(i);
                    out.values.push(v);
                }
                out.ptr.push(out.rows.len());
            }
        }
        out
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
