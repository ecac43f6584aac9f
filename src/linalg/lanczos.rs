//! Lanczos with full (two-pass Gram-Schmidt) reorthogonalisation for an operator T
//! self-adjoint in the inner product x^T B y, B symmetric positive semi-definite:
//! the Krylov basis, its extension, thick restarts, locking and the Ritz pairs.
//! Two users: the modal analysis (crate::linalg::shift_invert: T = (K - sigma M)^-1 M, B = M, with
//! thick restarts) and the explicit solver's stability estimate (crate::time::explicit:
//! T = M^-1/2 (K + eps B^T B) M^-1/2, B = I, a fixed number of steps, [`ritz_pairs`]).

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};

/// A Lanczos vector whose B-norm drops below BREAKDOWN times its norm before
/// orthogonalisation lies in the Krylov space already (invariant subspace).
const BREAKDOWN: f64 = 1e-12;

/// T, self-adjoint in the inner product x^T B y.
pub(crate) trait Operator {
    /// y = B x.
    fn b_mul(&self, x: &[f64], y: &mut [f64]);
    /// w = T x, given bx = B x.
    fn apply(&mut self, x: &[f64], bx: &[f64], w: &mut [f64]);
}

/// A symmetric matrix given by its product, in the Euclidean inner product (B = I).
pub(crate) struct Symmetric<F>(pub(crate) F);

impl<F: FnMut(&[f64]) -> Vec<f64>> Operator for Symmetric<F> {
    fn b_mul(&self, x: &[f64], y: &mut [f64]) {
        y.copy_from_slice(x);
    }

    fn apply(&mut self, x: &[f64], _: &[f64], w: &mut [f64]) {
        w.copy_from_slice(&(self.0)(x));
    }
}

/// Ritz pairs (eigenvalue, unit vector) of the symmetric `op` of size n after
/// `steps` Lanczos steps (at most n) from `start`, eigenvalues descending: the
/// extreme eigenvalues converge first. An invariant subspace met early is left
/// for a pseudo-random direction orthogonal to it.
pub(crate) fn ritz_pairs<F: FnMut(&[f64]) -> Vec<f64>>(
    op: &mut Symmetric<F>,
    start: &[f64],
    steps: usize,
) -> Vec<(f64, Vec<f64>)> {
    let (n, steps) = (start.len(), steps.min(start.len()));
    let mut kr = Krylov::new(n, steps, XorShift(0x9e37_79b9_7f4a_7c15));
    if steps == 0 || !kr.put_vector(op, start.to_vec()) {
        return Vec::new();
    }
    kr.extend(op, steps);
    let Some(ritz) = kr.ritz() else {
        return Vec::new();
    };
    let y = kr.ritz_vectors(&ritz, kr.len);
    (0..kr.len)
        .map(|j| (ritz.theta[j], y.col_as_slice(j).to_vec()))
        .collect()
}

/// Krylov basis Q (n x (ncv + 1)), MQ = B Q and the projection H = Q^T B T Q,
/// with T Q_j = Q_j H_j + q_j b^T (b the row H[j, ..j] after a restart, beta e_j^T
/// otherwise).
pub(crate) struct Krylov {
    q: Mat<f64>,
    mq: Mat<f64>,
    h: Mat<f64>,
    /// Columns 0..len span the relation; column len is the next direction.
    pub(crate) len: usize,
    /// Coupling of column len - 1 to column len after a Lanczos step.
    beta: f64,
    pub(crate) rng: XorShift,
}

/// Eigenpairs of H, theta descending.
pub(crate) struct Ritz {
    pub(crate) theta: Vec<f64>,
    pub(crate) s: Mat<f64>,
    pub(crate) estimates: Vec<f64>,
}

pub(crate) enum Extension {
    /// The basis reached `target` columns.
    Full,
    /// The Krylov space is invariant and no new direction exists: Q spans the range of T.
    Exhausted,
}

impl Krylov {
    pub(crate) fn new(n: usize, ncv: usize, rng: XorShift) -> Self {
        Self {
            q: Mat::zeros(n, ncv + 1),
            mq: Mat::zeros(n, ncv + 1),
            h: Mat::zeros(ncv, ncv),
            len: 0,
            beta: 0.0,
            rng,
        }
    }

    /// Puts T x, orthogonalised against columns ..len and B-normalised, in column
    /// len; false if nothing is left.
    pub(crate) fn put_direction(&mut self, op: &mut impl Operator, x: &[f64]) -> bool {
        let n = self.q.nrows();
        let (mut bx, mut w) = (vec![0.0; n], vec![0.0; n]);
        op.b_mul(x, &mut bx);
        op.apply(x, &bx, &mut w);
        self.put_vector(op, w)
    }

    /// Puts w, orthogonalised against columns ..len and B-normalised, in column len;
    /// false if nothing is left.
    pub(crate) fn put_vector(&mut self, op: &impl Operator, mut w: Vec<f64>) -> bool {
        let (n, j) = (self.q.nrows(), self.len);
        let before = self.b_norm(op, &w);
        if !(before > 0.0 && before.is_finite()) {
            return false;
        }
        self.orthogonalise(j, &mut w);
        let mut z = vec![0.0; n];
        op.b_mul(&w, &mut z);
        let after = dot(&w, &z).max(0.0).sqrt();
        if after.is_nan() || after <= BREAKDOWN * before {
            return false;
        }
        for (dst, src) in [
            (self.q.col_as_slice_mut(j), &w),
            (self.mq.col_as_slice_mut(j), &z),
        ] {
            dst.iter_mut().zip(src).for_each(|(d, s)| *d = s / after);
        }
        true
    }

    pub(crate) fn random_direction(&mut self, op: &mut impl Operator) -> bool {
        let x: Vec<f64> = (0..self.q.nrows()).map(|_| self.rng.uniform()).collect();
        self.put_direction(op, &x)
    }

    fn b_norm(&self, op: &impl Operator, w: &[f64]) -> f64 {
        let mut z = vec![0.0; w.len()];
        op.b_mul(w, &mut z);
        dot(w, &z).max(0.0).sqrt()
    }

    /// w <- (I - Q_j Q_j^T B) w (see [`m_orthogonalise`]); returns the coefficients.
    fn orthogonalise(&self, j: usize, w: &mut [f64]) -> Vec<f64> {
        m_orthogonalise(self.q.subcols(0, j), self.mq.subcols(0, j), w)
    }

    /// Lanczos steps until the basis has `target` columns.
    pub(crate) fn extend(&mut self, op: &mut impl Operator, target: usize) -> Extension {
        let n = self.q.nrows();
        while self.len < target {
            let j = self.len;
            let mut w = vec![0.0; n];
            op.apply(self.q.col_as_slice(j), self.mq.col_as_slice(j), &mut w);
            let before = self.b_norm(op, &w);
            let coef = self.orthogonalise(j + 1, &mut w);
            self.h[(j, j)] = coef[j];
            let mut z = vec![0.0; n];
            op.b_mul(&w, &mut z);
            let beta = dot(&w, &z).max(0.0).sqrt();
            self.len = j + 1;
            if beta > BREAKDOWN * before && beta.is_finite() {
                self.q
                    .col_as_slice_mut(j + 1)
                    .iter_mut()
                    .zip(&w)
                    .for_each(|(d, s)| *d = s / beta);
                self.mq
                    .col_as_slice_mut(j + 1)
                    .iter_mut()
                    .zip(&z)
                    .for_each(|(d, s)| *d = s / beta);
                self.beta = beta;
            } else {
                // invariant subspace: continue with a fresh direction, uncoupled
                self.beta = 0.0;
                if !(self.random_direction(op) || self.random_direction(op)) {
                    return Extension::Exhausted;
                }
            }
            if j + 1 < target {
                self.h[(j + 1, j)] = self.beta;
                self.h[(j, j + 1)] = self.beta;
            }
        }
        Extension::Full
    }

    pub(crate) fn ritz(&self) -> Option<Ritz> {
        let d = self.len;
        let evd = self
            .h
            .submatrix(0, 0, d, d)
            .self_adjoint_eigen(Side::Lower)
            .ok()?;
        let (s, u) = (evd.S().column_vector(), evd.U());
        let theta: Vec<f64> = (0..d).rev().map(|i| s[i]).collect();
        let s = Mat::from_fn(d, d, |i, j| u[(i, d - 1 - j)]);
        let estimates = (0..d).map(|j| (self.beta * s[(d - 1, j)]).abs()).collect();
        Some(Ritz {
            theta,
            s,
            estimates,
        })
    }

    /// Thick restart on the `keep` largest Ritz pairs.
    pub(crate) fn restart(&mut self, ritz: &Ritz, keep: usize) {
        let d = self.len;
        let sk = ritz.s.subcols(0, keep);
        for basis in [&mut self.q, &mut self.mq] {
            let y = basis.subcols(0, d) * sk;
            basis.subcols_mut(0, keep).copy_from(&y);
            let next = basis.col(d).to_owned();
            basis.col_mut(keep).copy_from(&next);
        }
        self.h.fill(0.0);
        for i in 0..keep {
            self.h[(i, i)] = ritz.theta[i];
            let b = self.beta * ritz.s[(d - 1, i)];
            self.h[(keep, i)] = b;
            self.h[(i, keep)] = b;
        }
        self.len = keep;
    }

    /// Locks the first `count` Ritz pairs, dropping their couplings, and puts a fresh
    /// random direction in column `count`; false if none is left.
    pub(crate) fn lock(&mut self, op: &mut impl Operator, ritz: &Ritz, count: usize) -> bool {
        self.restart(ritz, count);
        for i in 0..count {
            self.h[(count, i)] = 0.0;
            self.h[(i, count)] = 0.0;
        }
        self.random_direction(op)
    }

    /// The largest eigenvalue of H[from.., from..] (the block after the locked pairs).
    pub(crate) fn top_theta_from(&self, from: usize) -> Option<f64> {
        let d = self.len - from;
        let block = self.h.submatrix(from, from, d, d);
        let values = block.self_adjoint_eigenvalues(Side::Lower).ok()?;
        Some(values.last().copied().unwrap_or(0.0))
    }

    /// B y for the Ritz vectors y of the first `count` pairs of `ritz`, or for the
    /// first `count` (locked) basis columns.
    pub(crate) fn b_vectors(&self, ritz: Option<&Ritz>, count: usize) -> Mat<f64> {
        match ritz {
            Some(r) => self.mq.subcols(0, self.len) * r.s.subcols(0, count),
            None => self.mq.subcols(0, count).to_owned(),
        }
    }

    /// The Ritz vectors Q s_i of the first `count` pairs.
    pub(crate) fn ritz_vectors(&self, ritz: &Ritz, count: usize) -> Mat<f64> {
        self.q.subcols(0, self.len) * ritz.s.subcols(0, count)
    }
}

/// w <- (I - Q Q^T M) w for M-orthonormal columns Q (MQ = M Q), by two classical
/// Gram-Schmidt passes; returns the summed coefficients Q^T M w.
pub(crate) fn m_orthogonalise(q: MatRef<'_, f64>, mq: MatRef<'_, f64>, w: &mut [f64]) -> Vec<f64> {
    let (n, j) = (w.len(), q.ncols());
    let mut coef = vec![0.0; j];
    if j == 0 {
        return coef;
    }
    let mut h = Mat::<f64>::zeros(j, 1);
    for _ in 0..2 {
        let wr = MatRef::from_column_major_slice(w, n, 1);
        matmul(
            h.as_mut(),
            Accum::Replace,
            mq.transpose(),
            wr,
            1.0,
            Par::Seq,
        );
        let wm = MatMut::from_column_major_slice_mut(w, n, 1);
        matmul(wm, Accum::Add, q, h.as_ref(), -1.0, Par::Seq);
        coef.iter_mut()
            .enumerate()
            .for_each(|(i, c)| *c += h[(i, 0)]);
    }
    coef
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// xorshift64*: deterministic start vectors.
#[derive(Debug, Clone)]
pub(crate) struct XorShift(pub(crate) u64);

impl XorShift {
    /// Uniform in [-1, 1).
    pub(crate) fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (r >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}
