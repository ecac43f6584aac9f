//! The inverse H = W_SS^-1 of a principal block of a symmetric positive definite W,
//! kept while the index set S grows and shrinks (docs/method.md section 4.8: the
//! operator of the contacts that carry force). A fresh inverse costs O(k^3) for
//! |S| = k; the updates cost O(k^2 r) for r indices joining or leaving:
//!
//! - join (the inverse form of the bordered Cholesky factor): with b = W_SN,
//!   u = H b and the Schur complement Z = W_NN - b^T u = D D^T (D its Cholesky
//!   factor, the bordered factor's new diagonal block),
//!   H' = [[H + u Z^-1 u^T, -u Z^-1], [-Z^-1 u^T, Z^-1]];
//! - leave (S = K + R): H' = W_KK^-1 = H_KK - H_KR H_RR^-1 H_RK.
//!
//! Each update adds a rounding error of the order of eps cond(W_SS) to H; after as
//! many updated indices as S holds, H is computed afresh, which costs no more than
//! those updates did and keeps the drift at a few such errors
//! (tests/core/principal_inverse.rs checks 1e-12 against a fresh inverse).

use crate::linalg::dense::gather;
use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, MatRef, Side};

/// H = W_SS^-1 for the indices S of a W, in the order of S.
#[derive(Clone, Debug)]
pub struct PrincipalInverse {
    index: Vec<usize>,
    h: Mat<f64>,
    /// Indices joined or left since H was last computed afresh.
    updated: usize,
}

impl PrincipalInverse {
    /// H = W_SS^-1 afresh for S = `index` (`None` if W_SS is not positive definite).
    pub fn new(w: MatRef<'_, f64>, index: &[usize]) -> Option<Self> {
        Some(Self {
            index: index.to_vec(),
            h: fresh(w, index)?,
            updated: 0,
        })
    }

    /// S, in the order of H's rows.
    pub fn index(&self) -> &[usize] {
        &self.index
    }

    /// H = W_SS^-1.
    pub fn inverse(&self) -> MatRef<'_, f64> {
        self.h.as_ref()
    }

    /// How many indices joined or left since H was last computed afresh (0 right
    /// after a fresh inverse).
    pub fn updated(&self) -> usize {
        self.updated
    }

    /// Moves S to `index` (any order; H follows it): the indices not in it leave,
    /// then the new ones join (module documentation), or H is computed afresh when
    /// the indices kept are fewer than those that join, or when the indices updated
    /// since the last fresh inverse reach |S|, or when an update's pivot block is
    /// not positive definite (the updates' round-off, on a W_SS near singular: the
    /// rigid box on two corners). `None` (and `self` unchanged) if W_SS is not
    /// positive definite. W must be the matrix of the previous calls.
    pub fn move_to(&mut self, w: MatRef<'_, f64>, index: &[usize]) -> Option<()> {
        if self.index == index {
            return Some(());
        }
        if self.update(w, index).is_none() {
            *self = Self::new(w, index)?;
        }
        Some(())
    }

    /// [`Self::move_to`] by the updates; `None` (and `self` unchanged) if a pivot
    /// block is not positive definite.
    fn update(&mut self, w: MatRef<'_, f64>, index: &[usize]) -> Option<()> {
        let mut old_position = vec![usize::MAX; w.nrows()];
        for (p, &i) in self.index.iter().enumerate() {
            old_position[i] = p;
        }
        let kept: Vec<usize> = (index.iter())
            .map(|&i| old_position[i])
            .filter(|&p| p != usize::MAX)
            .collect();
        let joining = index.len() - kept.len();
        let leaving = self.index.len() - kept.len();
        let updated = self.updated + joining + leaving;
        if kept.len() < joining || updated >= index.len() {
            *self = Self::new(w, index)?;
            return Some(());
        }
        // leave: H_KK - H_KR H_RR^-1 H_RK over the kept positions (in `index` order)
        let mut is_kept = vec![false; self.index.len()];
        kept.iter().for_each(|&p| is_kept[p] = true);
        let left: Vec<usize> = (0..self.index.len()).filter(|&p| !is_kept[p]).collect();
        let in_order = |p: &[usize]| p.iter().enumerate().all(|(a, &b)| a == b);
        let h_kk = if left.is_empty() && in_order(&kept) {
            self.h.clone()
        } else if left.is_empty() {
            gather(self.h.as_ref(), &kept, &kept)
        } else {
            let h_rr = gather(self.h.as_ref(), &left, &left);
            let h_rk = gather(self.h.as_ref(), &left, &kept);
            let t = h_rr.llt(Side::Lower).ok()?.solve(h_rk.as_ref());
            let mut h_kk = gather(self.h.as_ref(), &kept, &kept);
            h_kk -= h_rk.transpose() * t;
            h_kk
        };
        // join: the new indices after the kept ones, then into the order of `index`
        let kept_index: Vec<usize> = kept.iter().map(|&p| self.index[p]).collect();
        let new: Vec<usize> = (index.iter())
            .copied()
            .filter(|&i| old_position[i] == usize::MAX)
            .collect();
        let h = if new.is_empty() {
            h_kk
        } else {
            let b = gather(w, &kept_index, &new);
            let u = &h_kk * &b;
            let mut schur = gather(w, &new, &new);
            schur -= b.transpose() * &u;
            let z_inv = schur.llt(Side::Lower).ok()?.inverse();
            let v = &u * &z_inv;
            let mut h_oo = h_kk;
            h_oo += &v * u.transpose();
            bordered(h_oo, v, z_inv)
        };
        // the order kept ++ new to the order of `index`
        let mut position = vec![usize::MAX; w.nrows()];
        for (p, &i) in kept_index.iter().chain(&new).enumerate() {
            position[i] = p;
        }
        let to: Vec<usize> = index.iter().map(|&i| position[i]).collect();
        self.h = if in_order(&to) {
            h
        } else {
            gather(h.as_ref(), &to, &to)
        };
        self.index = index.to_vec();
        self.updated = updated;
        Some(())
    }
}

/// W_SS^-1 from W_SS's Cholesky factor (`None` if W_SS is not positive definite).
fn fresh(w: MatRef<'_, f64>, index: &[usize]) -> Option<Mat<f64>> {
    if index.is_empty() {
        return Some(Mat::zeros(0, 0));
    }
    Some(gather(w, index, index).llt(Side::Lower).ok()?.inverse())
}

/// The bordered inverse [[H_oo, -V], [-V^T, Z^-1]] (module documentation: join,
/// H_oo = H + u Z^-1 u^T, V = u Z^-1), written column by column.
fn bordered(h_oo: Mat<f64>, v: Mat<f64>, z_inv: Mat<f64>) -> Mat<f64> {
    let (n_kept, n_new) = (h_oo.nrows(), z_inv.nrows());
    let mut h = Mat::zeros(n_kept + n_new, n_kept + n_new);
    for j in 0..n_kept + n_new {
        let (top, bottom) = h.col_as_slice_mut(j).split_at_mut(n_kept);
        if j < n_kept {
            top.copy_from_slice(h_oo.col_as_slice(j));
            for (x, b) in bottom.iter_mut().enumerate() {
                *b = -v[(j, x)];
            }
        } else {
            for (t, &x) in top.iter_mut().zip(v.col_as_slice(j - n_kept)) {
                *t = -x;
            }
            bottom.copy_from_slice(z_inv.col_as_slice(j - n_kept));
        }
    }
    h
}
