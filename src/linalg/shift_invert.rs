//! Lowest natural frequencies: the `count` smallest eigenpairs of the symmetric
//! pencil K phi = omega^2 M phi, with K and M positive semi-definite (rigid-body
//! modes and massless dofs allowed; a massless dof has an infinite frequency and
//! never appears among the lowest ones). Mode shapes are M-normalised,
//! phi^T M phi = 1, frequencies ascending.
//!
//! Method: shift-invert Lanczos. With sigma below the spectrum (sigma < 0 when K is
//! singular) A = K - sigma M is positive definite and is factored once (sparse
//! Cholesky). The operator T = A^-1 M is self-adjoint in the M inner product and
//! K phi = lambda M phi <=> T phi = theta phi with theta = 1 / (lambda - sigma), so
//! the lowest lambda are the largest theta and infinite ones map to theta = 0.
//! Lanczos on T (crate::linalg::lanczos) with full (two-pass Gram-Schmidt)
//! M-reorthogonalisation and thick restarts; every Lanczos vector lies in the range of T, which leaves out the
//! null space of M. Ritz vectors y are purified, phi = T y / theta, and omega^2 is
//! the Rayleigh quotient phi^T K phi. Small problems use a dense solver instead.
//!
//! Matrices are square, compressed-column, with both triangles stored.

use crate::linalg::factor::Factor;
use crate::linalg::lanczos::{dot, m_orthogonalise, Extension, Krylov, Operator, Ritz, XorShift};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::{Mat, MatMut, Par, Side};
use std::fmt;

/// First automatic shift: sigma = -PILOT_SHIFT * scale, scale = ||K||_1 / ||M||_1.
const PILOT_SHIFT: f64 = 1.5e-8;
/// Eigenvalues below FLOOR * scale count as rigid-body (zero) modes, and the
/// automatic shift never gets closer to zero than -FLOOR * scale.
const FLOOR: f64 = 1e4 * f64::EPSILON;
/// The automatic shift aims at sigma = -TARGET * (lowest non-zero eigenvalue).
const TARGET: f64 = 1e-3;
/// Number of automatic re-shifts after the pilot shift.
const MAX_RESHIFTS: usize = 2;
/// Dense solver: theta below this times n eps theta_max is an infinite mode.
const DENSE_NULL: f64 = 100.0;

/// Settings of [`lowest_modes`].
#[derive(Debug, Clone, PartialEq)]
pub struct ModalSettings {
    /// Number of lowest modes wanted.
    pub count: usize,
    /// A Ritz pair (theta, y) of T = (K - sigma M)^-1 M is converged when
    /// ||T y - theta y||_M <= tolerance * theta ||y||_M, which is
    /// ||(K - sigma M)^-1 (K y - omega^2 M y)||_M <= tolerance ||y||_M: the pencil
    /// residual measured after the spectral transformation (where its rounding floor
    /// stays far below the one of ||K y - omega^2 M y|| / ||K y|| on ill-conditioned
    /// models).
    pub tolerance: f64,
    /// Maximum number of Lanczos steps (solves with K - sigma M), restarts and
    /// re-shifts included.
    pub max_iterations: usize,
    /// The shift sigma: must lie below the lowest eigenvalue (negative if K is
    /// singular). `None` chooses it: a pilot -1.5e-8 ||K||_1 / ||M||_1, then (at most
    /// twice) -1e-3 times the lowest non-zero Ritz value if that is 10 times closer
    /// to zero.
    pub shift: Option<f64>,
    /// Problems with at most this many dofs are solved by the dense solver.
    pub dense_threshold: usize,
}

impl Default for ModalSettings {
    fn default() -> Self {
        Self {
            count: 10,
            tolerance: 1e-10,
            max_iterations: 2000,
            shift: None,
            dense_threshold: 200,
        }
    }
}

/// The lowest modes, ascending.
#[derive(Debug, Clone)]
pub struct Modes {
    /// omega_j^2 = phi_j^T K phi_j (rigid-body modes may show rounding of either sign).
    pub omega_squared: Vec<f64>,
    /// n x count, column j M-normalised (phi_j^T M phi_j = 1); its first entry of at
    /// least half the largest magnitude is positive.
    pub shapes: Mat<f64>,
    /// ||K phi - omega^2 M phi||_2 / (||K phi||_2 + |sigma| ||M phi||_2) per mode.
    /// Rounding in K phi alone makes this about eps ||K|| / (omega^2 + |sigma|) (for
    /// M ~ I), so on ill-conditioned models it can exceed `tolerance` while the
    /// eigenvalues are accurate to near machine precision.
    pub residuals: Vec<f64>,
    /// Solves with K - sigma M (Lanczos steps, start vectors, purification); 0 for
    /// the dense solver.
    pub iterations: usize,
    /// The shift sigma finally used.
    pub shift: f64,
}

impl Modes {
    /// f_j = omega_j / (2 pi) in Hz (omega^2 clamped at zero).
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega_squared
            .iter()
            .map(|w2| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect()
    }
}

/// Why the modes could not be computed.
#[derive(Debug, Clone, PartialEq)]
pub enum ModalError {
    /// K - sigma M is not positive definite.
    NotPositiveDefinite,
    /// Lanczos did not converge within `max_iterations`.
    NoConvergence { converged: usize, requested: usize },
    /// The model has fewer finite modes (dofs with mass) than requested.
    TooFewDofs { dofs: usize, requested: usize },
}

impl fmt::Display for ModalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotPositiveDefinite => write!(
                f,
                "K - sigma M is not positive definite; try: check that every dof has \
                 stiffness or mass, that K and M are symmetric positive semi-definite, \
                 and that the shift lies below the lowest eigenvalue"
            ),
            Self::NoConvergence {
                converged,
                requested,
            } => write!(
                f,
                "modal analysis converged {converged} of {requested} modes; try: more \
                 max_iterations, a looser tolerance or fewer modes"
            ),
            Self::TooFewDofs { dofs, requested } => write!(
                f,
                "{requested} modes requested but the model has only {dofs} finite modes; \
                 try: count <= {dofs}"
            ),
        }
    }
}

impl std::error::Error for ModalError {}

/// The `settings.count` lowest eigenpairs of K phi = omega^2 M phi (shift-invert
/// Lanczos; the dense solver when n <= `settings.dense_threshold`).
///
/// # Panics
/// If K and M are not square of the same size.
pub fn lowest_modes(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    settings: &ModalSettings,
) -> Result<Modes, ModalError> {
    let n = check_shapes(k, m);
    if n <= settings.dense_threshold {
        return lowest_modes_dense(k, m, settings);
    }
    if let Some(trivial) = trivial(n, settings)? {
        return Ok(trivial);
    }
    lanczos(k, m, settings)
}

/// The same eigenpairs by a dense solver (O(n^3)): Cholesky A = K - sigma M = L L^T,
/// then the eigenpairs of L^-1 M L^-T psi = theta psi, phi = L^-T psi. Settings
/// other than `count` and `shift` are ignored.
///
/// # Panics
/// If K and M are not square of the same size.
pub fn lowest_modes_dense(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    settings: &ModalSettings,
) -> Result<Modes, ModalError> {
    let n = check_shapes(k, m);
    if let Some(trivial) = trivial(n, settings)? {
        return Ok(trivial);
    }
    let count = settings.count;
    let (kd, md) = (k.to_dense(), m.to_dense());
    let scale = scale(k, m);
    let mut sigma = settings.shift.unwrap_or(-PILOT_SHIFT * scale);
    let mut eig = dense_shift_invert(&kd, &md, sigma, count)?;
    if settings.shift.is_none() {
        let lambdas: Vec<f64> = eig.0.iter().map(|t| sigma + 1.0 / t).collect();
        if let Some(better) = refined_shift(sigma, &lambdas, FLOOR * scale) {
            sigma = better;
            eig = dense_shift_invert(&kd, &md, sigma, count)?;
        }
    }
    finish(k, m, sigma, eig.1, 0)
}

fn check_shapes(k: SparseColMatRef<'_, usize, f64>, m: SparseColMatRef<'_, usize, f64>) -> usize {
    let n = k.nrows();
    assert!(
        k.ncols() == n && m.nrows() == n && m.ncols() == n,
        "K and M must be square of the same size"
    );
    n
}

/// Handles count = 0 and count > n.
fn trivial(n: usize, settings: &ModalSettings) -> Result<Option<Modes>, ModalError> {
    let requested = settings.count;
    if requested > n {
        return Err(ModalError::TooFewDofs { dofs: n, requested });
    }
    Ok((requested == 0).then(|| Modes {
        omega_squared: Vec::new(),
        shapes: Mat::zeros(n, 0),
        residuals: Vec::new(),
        iterations: 0,
        shift: settings.shift.unwrap_or(0.0),
    }))
}

/// ||K||_1 / ||M||_1 (1 if K = 0): the scale of omega^2 the shifts refer to.
fn scale(k: SparseColMatRef<'_, usize, f64>, m: SparseColMatRef<'_, usize, f64>) -> f64 {
    let norm1 = |a: SparseColMatRef<'_, usize, f64>| {
        (0..a.ncols())
            .map(|j| a.val_of_col(j).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let (nk, nm) = (norm1(k), norm1(m));
    if nk > 0.0 && nm > 0.0 && (nk / nm).is_finite() {
        nk / nm
    } else {
        1.0
    }
}

/// The automatic re-shift: sigma' = -max(1e-3 rho, floor), rho the lowest estimate
/// above the rigid-body floor, if |sigma'| <= |sigma| / 10.
fn refined_shift(sigma: f64, lambdas: &[f64], floor: f64) -> Option<f64> {
    let rho = lambdas
        .iter()
        .copied()
        .filter(|&l| l > floor)
        .fold(f64::INFINITY, f64::min);
    let better = -(TARGET * rho).max(floor);
    (rho.is_finite() && better.abs() <= 0.1 * sigma.abs()).then_some(better)
}

/// Dense shift-invert: the `count` largest theta of L^-1 M L^-T (descending) and
/// the vectors L^-T psi (not normalised).
fn dense_shift_invert(
    kd: &Mat<f64>,
    md: &Mat<f64>,
    sigma: f64,
    count: usize,
) -> Result<(Vec<f64>, Mat<f64>), ModalError> {
    let n = kd.nrows();
    let a = Mat::from_fn(n, n, |i, j| {
        0.5 * (kd[(i, j)] + kd[(j, i)]) - sigma * 0.5 * (md[(i, j)] + md[(j, i)])
    });
    if !a.as_ref().is_all_finite() {
        return Err(ModalError::NotPositiveDefinite);
    }
    let llt = a
        .llt(Side::Lower)
        .map_err(|_| ModalError::NotPositiveDefinite)?;
    let l = llt.L();
    let mut x = md.clone();
    solve_lower_triangular_in_place(l, x.as_mut(), Par::Seq);
    let mut c = x.transpose().to_owned();
    solve_lower_triangular_in_place(l, c.as_mut(), Par::Seq);
    let c = Mat::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let evd = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| ModalError::NoConvergence {
            converged: 0,
            requested: count,
        })?;
    let s = evd.S().column_vector();
    let theta: Vec<f64> = (0..n).rev().map(|i| s[i]).collect();
    let null = DENSE_NULL * n as f64 * f64::EPSILON * theta[0].max(0.0);
    let finite = theta.iter().take_while(|&&t| t > null).count();
    if finite < count {
        return Err(ModalError::TooFewDofs {
            dofs: finite,
            requested: count,
        });
    }
    let u = evd.U();
    let mut phi = Mat::from_fn(n, count, |i, j| u[(i, n - 1 - j)]);
    solve_upper_triangular_in_place(l.transpose(), phi.as_mut(), Par::Seq);
    Ok((theta[..count].to_vec(), phi))
}

/// M-normalises the columns of `phi`, fixes their sign, computes omega^2 (Rayleigh
/// quotients) and residuals, and sorts ascending.
fn finish(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    sigma: f64,
    mut phi: Mat<f64>,
    iterations: usize,
) -> Result<Modes, ModalError> {
    let (n, count) = (phi.nrows(), phi.ncols());
    let mut mphi = Mat::<f64>::zeros(n, count);
    let (mut kx, mut mx) = (vec![0.0; n], vec![0.0; n]);
    let mut pairs = Vec::with_capacity(count);
    for j in 0..count {
        // M-orthogonalise against the columns of larger theta: in phi = T y / theta,
        // T amplifies their rounding-level components in y by theta_i / theta_j
        let mut x = phi.col_as_slice(j).to_vec();
        m_orthogonalise(phi.subcols(0, j), mphi.subcols(0, j), &mut x);
        mul(m, &x, &mut mx);
        let mu = dot(&x, &mx);
        if !(mu > 0.0 && mu.is_finite()) {
            return Err(ModalError::NoConvergence {
                converged: j,
                requested: count,
            });
        }
        let f = sign(&x) / mu.sqrt();
        x.iter_mut().for_each(|v| *v *= f);
        mx.iter_mut().for_each(|v| *v *= f);
        phi.col_as_slice_mut(j).copy_from_slice(&x);
        mphi.col_as_slice_mut(j).copy_from_slice(&mx);
        mul(k, &x, &mut kx);
        let lambda = dot(&x, &kx);
        let r = kx
            .iter()
            .zip(&mx)
            .map(|(a, b)| (a - lambda * b).powi(2))
            .sum::<f64>()
            .sqrt();
        let res = r / (norm2(&kx) + sigma.abs() * norm2(&mx));
        pairs.push((lambda, res, j));
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(Modes {
        omega_squared: pairs.iter().map(|p| p.0).collect(),
        shapes: Mat::from_fn(n, count, |i, j| phi[(i, pairs[j].2)]),
        residuals: pairs.iter().map(|p| p.1).collect(),
        iterations,
        shift: sigma,
    })
}

/// A = K - sigma M factored, and products with M.
struct ShiftInvert<'a> {
    m: SparseColMatRef<'a, usize, f64>,
    factor: Factor,
    solves: usize,
}

impl<'a> ShiftInvert<'a> {
    fn new(
        k: SparseColMatRef<'_, usize, f64>,
        m: SparseColMatRef<'a, usize, f64>,
        sigma: f64,
        previous: Option<&Factor>,
    ) -> Result<Self, ModalError> {
        let n = k.nrows();
        let mut t = Vec::with_capacity(k.compute_nnz() + m.compute_nnz());
        for (a, f) in [(k, 1.0), (m, -sigma)] {
            for j in 0..n {
                for (&i, &v) in a.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
                    t.push(Triplet::new(i, j, f * v));
                }
            }
        }
        if t.iter().any(|e| !e.val.is_finite()) {
            return Err(ModalError::NotPositiveDefinite);
        }
        let a = SparseColMat::try_new_from_triplets(n, n, &t)
            .map_err(|_| ModalError::NotPositiveDefinite)?;
        let factor = match previous {
            Some(f) => f.refactor(a.as_ref()),
            None => Factor::new(a.as_ref()),
        }
        .map_err(|_| ModalError::NotPositiveDefinite)?;
        Ok(Self {
            m,
            factor,
            solves: 0,
        })
    }

    /// x <- A^-1 x for the columns of x.
    fn solve(&mut self, x: MatMut<'_, f64>) {
        self.solves += x.ncols();
        self.factor.solve_columns_in_place(x);
    }
}

impl Operator for ShiftInvert<'_> {
    fn b_mul(&self, x: &[f64], y: &mut [f64]) {
        mul(self.m, x, y);
    }

    /// w = A^-1 (M x).
    fn apply(&mut self, _: &[f64], mx: &[f64], w: &mut [f64]) {
        w.copy_from_slice(mx);
        let n = w.len();
        self.solve(MatMut::from_column_major_slice_mut(w, n, 1));
    }
}

/// Purified vectors T y = A^-1 M y of the first `count` Ritz pairs of `ritz`, or of
/// the first `count` (locked) basis columns.
fn purified(kr: &Krylov, op: &mut ShiftInvert<'_>, ritz: Option<&Ritz>, count: usize) -> Mat<f64> {
    let mut phi = kr.b_vectors(ritz, count);
    op.solve(phi.as_mut());
    phi
}

/// Shift-invert Lanczos with thick restarts. Once the wanted pairs converge they
/// are locked (couplings b_i <= tolerance theta_i dropped) and the rest of the
/// spectrum is probed from a fresh random vector for a missed (e.g. repeated)
/// eigenvalue; the pairs are accepted when the probe finds no theta above theirs.
fn lanczos(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    settings: &ModalSettings,
) -> Result<Modes, ModalError> {
    let (n, count, tol) = (k.nrows(), settings.count, settings.tolerance);
    let massive = (0..n)
        .filter(|&j| m.val_of_col(j).iter().any(|&v| v != 0.0))
        .count();
    if count > massive {
        return Err(ModalError::TooFewDofs {
            dofs: massive,
            requested: count,
        });
    }
    let ncv = (2 * count + 20).max(40).min(massive);
    let scale = scale(k, m);
    let mut sigma = settings.shift.unwrap_or(-PILOT_SHIFT * scale);
    let mut reshifts = if settings.shift.is_some() {
        0
    } else {
        MAX_RESHIFTS
    };
    // the factor of the previous shift, whose analysis the next one reuses
    let mut previous: Option<Factor> = None;
    let mut solves = 0;
    let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
    let mut start: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
    let no_convergence = |converged| ModalError::NoConvergence {
        converged,
        requested: count,
    };
    'shift: loop {
        let mut op = ShiftInvert::new(k, m, sigma, previous.as_ref())?;
        let mut kr = Krylov::new(n, ncv, rng.clone());
        if !(kr.put_direction(&mut op, &start) || kr.random_direction(&mut op)) {
            return Err(ModalError::TooFewDofs {
                dofs: 0,
                requested: count,
            });
        }
        let mut first_cycle = true;
        // while probing: the smallest locked theta
        let mut probe: Option<f64> = None;
        loop {
            let budget = settings.max_iterations.saturating_sub(solves + op.solves);
            let target = ncv.min(kr.len + budget);
            if target == kr.len {
                return Err(no_convergence(if probe.is_some() { count } else { 0 }));
            }
            let exhausted = matches!(kr.extend(&mut op, target), Extension::Exhausted);
            if let Some(locked) = probe.take() {
                let found = kr.top_theta_from(count).ok_or(no_convergence(count))?;
                if found <= locked * (1.0 + tol) {
                    let phi = purified(&kr, &mut op, None, count);
                    return finish(k, m, sigma, phi, solves + op.solves);
                }
            }
            let ritz = kr.ritz().ok_or(no_convergence(0))?;
            if exhausted && kr.len < count {
                return Err(ModalError::TooFewDofs {
                    dofs: kr.len,
                    requested: count,
                });
            }
            let converged = (0..count.min(kr.len))
                .take_while(|&i| exhausted || ritz.estimates[i] <= tol * ritz.theta[i])
                .count();
            if converged == count {
                if ritz.theta[..count].iter().any(|&t| t.is_nan() || t <= 0.0) {
                    return Err(no_convergence(0));
                }
                if exhausted || ncv == count {
                    let phi = purified(&kr, &mut op, Some(&ritz), count);
                    return finish(k, m, sigma, phi, solves + op.solves);
                }
                if !kr.lock(&mut op, &ritz, count) {
                    // the locked vectors span the range of T
                    let phi = purified(&kr, &mut op, None, count);
                    return finish(k, m, sigma, phi, solves + op.solves);
                }
                probe = Some(ritz.theta[count - 1]);
                first_cycle = false;
                continue;
            }
            if first_cycle && reshifts > 0 {
                let lambdas: Vec<f64> = ritz.theta[..count.min(kr.len)]
                    .iter()
                    .map(|t| sigma + 1.0 / t)
                    .collect();
                if let Some(better) = refined_shift(sigma, &lambdas, FLOOR * scale) {
                    let y = kr.ritz_vectors(&ritz, count.min(kr.len));
                    start = (0..n).map(|i| y.row(i).iter().sum()).collect();
                    solves += op.solves;
                    sigma = better;
                    reshifts -= 1;
                    rng = kr.rng.clone();
                    previous = Some(op.factor);
                    continue 'shift;
                }
            }
            first_cycle = false;
            let keep = (count + (ncv - count) / 2).min(ncv - 1);
            if keep < count || solves + op.solves >= settings.max_iterations {
                return Err(no_convergence(converged));
            }
            kr.restart(&ritz, keep);
        }
    }
}

/// y = A x.
fn mul(a: SparseColMatRef<'_, usize, f64>, x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    for (j, &xj) in x.iter().enumerate() {
        if xj != 0.0 {
            for (&i, &v) in a.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
                y[i] += v * xj;
            }
        }
    }
}

/// The sign making the first entry of at least half the largest magnitude positive.
fn sign(x: &[f64]) -> f64 {
    let big = x.iter().fold(0.0f64, |b, v| b.max(v.abs()));
    x.iter()
        .find(|v| v.abs() >= 0.5 * big)
        .map_or(1.0, |v| v.signum())
}

fn norm2(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}
