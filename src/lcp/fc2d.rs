//! 2-D frictional contact problems in Siconos' FC2D (local) and GFC2D (global) formats
//! (references/siconos/README.md), their conversion to an LCP, their own residual,
//! and a block Gauss-Seidel solver (docs/method.md section 4; docs/verification.md section 6).
//!
//! Problem: for each contact i, with the local velocity `u_i = (u_n, u_t) = (W r + q)_i` and
//! reaction `r_i = (r_n, r_t)` (normal first), Coulomb's law with coefficient `mu_i`:
//! `0 <= r_n _|_ u_n >= 0`, `|r_t| <= mu r_n`, `u_t = 0` if `|r_t| < mu r_n`, and
//! `r_t = -mu r_n sign(u_t)` if `u_t != 0`. (Siconos states it with De Saxce's modified velocity
//! `u_n + mu |u_t|`; for 2-D the two statements have the same solutions.)

use super::siconos::{
    read_numerics_matrix, read_text, NumericsMatrix, SiconosError, Tokens, MAX_SPARSE_DIM,
};
use super::LcpStatus;
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};
use std::path::Path;

/// Largest LCP dimension `4 nc` that [`Fc2d::to_lcp`] builds (the LCP is dense: 4000^2
/// doubles are 128 MB, and Lemke keeps a second matrix of that size).
pub const MAX_LCP_DIM: usize = 4000;

/// Largest number of global dofs for which a non-diagonal GFC2D mass matrix is factored dense.
const MAX_DENSE_MASS: usize = 3000;

/// A 2-D frictional contact problem `u = W r + q` with Coulomb coefficients `mu`.
#[derive(Debug, Clone)]
pub struct Fc2d {
    /// W by rows: `rows[a]` holds `(b, W_ab)` for the nonzeros of row a (2 nc rows).
    rows: Vec<Vec<(usize, f64)>>,
    /// q (2 nc values, contact by contact: normal, tangent).
    pub q: Vec<f64>,
    /// mu (one per contact).
    pub mu: Vec<f64>,
}

/// How a [`Nsgs`] solve of an [`Fc2d`] ended.
#[derive(Debug, Clone)]
pub struct Fc2dSolution {
    /// Reactions (normal, tangent) per contact.
    pub r: Vec<f64>,
    /// Velocities u = W r + q.
    pub u: Vec<f64>,
    /// `Solved` if [`Fc2d::residual`] reached the tolerance, `MaxPivots` at the sweep limit,
    /// `NumericalFailure` on a non-finite iterate.
    pub status: LcpStatus,
    /// Gauss-Seidel sweeps done.
    pub sweeps: usize,
    /// Active-set Newton iterations done after the sweeps (0 for [`Nsgs`];
    /// see [`super::fc2d_active_set::ActiveSet`]).
    pub newton_iterations: usize,
    /// [`Fc2d::residual`] of r.
    pub residual: f64,
}

impl Fc2d {
    /// The problem from W's nonzero entries `(row, col, value)` (repeats add up).
    ///
    /// # Panics
    /// If `q.len() != 2 mu.len()` or an entry is outside 2 nc x 2 nc.
    pub fn new(entries: &[(usize, usize, f64)], q: Vec<f64>, mu: Vec<f64>) -> Self {
        let n = q.len();
        assert_eq!(n, 2 * mu.len(), "Fc2d::new: q needs 2 values per contact");
        let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        for &(a, b, v) in entries {
            assert!(
                a < n && b < n,
                "Fc2d::new: entry ({a}, {b}) outside {n}x{n}"
            );
            match rows[a].iter_mut().find(|e| e.0 == b) {
                Some(e) => e.1 += v,
                None => rows[a].push((b, v)),
            }
        }
        Fc2d { rows, q, mu }
    }

    /// Number of contacts.
    pub(crate) fn n_contacts(&self) -> usize {
        self.mu.len()
    }

    /// W by rows: `(column, value)` for the nonzeros of each row.
    pub(crate) fn rows(&self) -> &[Vec<(usize, f64)>] {
        &self.rows
    }

    /// Contact i's diagonal block `[W_nn, W_nt, W_tn, W_tt]`.
    pub(crate) fn diagonal_block(&self, i: usize) -> [f64; 4] {
        let get = |a: usize, b: usize| {
            self.rows[a]
                .iter()
                .filter(|e| e.0 == b)
                .map(|e| e.1)
                .sum::<f64>()
        };
        let (n, t) = (2 * i, 2 * i + 1);
        [get(n, n), get(n, t), get(t, n), get(t, t)]
    }

    /// `u = W r + q`.
    pub fn velocity(&self, r: &[f64]) -> Vec<f64> {
        self.rows
            .iter()
            .zip(&self.q)
            .map(|(row, qa)| qa + row.iter().map(|&(b, v)| v * r[b]).sum::<f64>())
            .collect()
    }

    /// Relative residual of Coulomb's law at r (zero exactly at a solution):
    /// the maximum over contacts of `max(-r_n, 0)/R`, `max(|r_t| - mu r_n, 0)/R`,
    /// `max(-u_n, 0)/U`, `|r_n u_n|/(R U)`, `|u_t| (mu r_n - |r_t|)/(R U)` (no slip inside the
    /// cone) and `max(r_t u_t, 0)/(R U)` (friction opposes slip), with `u = W r + q`,
    /// `R = max(|r|_inf, 1e-300)` and `U = max(|q|_inf, |W|_inf |r|_inf, 1e-300)`; infinite if
    /// any term is not finite.
    pub fn residual(&self, r: &[f64]) -> f64 {
        let errs = self.contact_residuals(r);
        if errs.iter().all(|e| e.is_finite()) {
            errs.into_iter().fold(0.0, f64::max)
        } else {
            f64::INFINITY
        }
    }

    /// Each contact's share of [`Fc2d::residual`] (the same terms and scales; NaN if r or u
    /// is not finite).
    pub(crate) fn contact_residuals(&self, r: &[f64]) -> Vec<f64> {
        let u = self.velocity(r);
        let inf = |v: &[f64]| v.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
        let w_norm = self.rows.iter().fold(0.0_f64, |acc, row| {
            acc.max(row.iter().map(|e| e.1.abs()).sum::<f64>())
        });
        let rs = inf(r).max(1e-300);
        let us = inf(&self.q).max(w_norm * inf(r)).max(1e-300);
        self.mu
            .iter()
            .enumerate()
            .map(|(i, &mu)| {
                let (rn, rt, un, ut) = (r[2 * i], r[2 * i + 1], u[2 * i], u[2 * i + 1]);
                let terms = [
                    (-rn).max(0.0) / rs,
                    (rt.abs() - mu * rn).max(0.0) / rs,
                    (-un).max(0.0) / us,
                    (rn * un).abs() / (rs * us),
                    ut.abs() * (mu * rn - rt.abs()).max(0.0) / (rs * us),
                    (rt * ut).max(0.0) / (rs * us),
                ];
                if terms.iter().all(|t| t.is_finite()) {
                    terms.into_iter().fold(0.0, f64::max)
                } else {
                    f64::NAN
                }
            })
            .collect()
    }

    /// The equivalent LCP `w = M z + q_lcp` (n = 4 nc), with per contact
    /// `z = (r_n, r_t+, r_t-, lambda)` and `w = (u_n, lambda + u_t, lambda - u_t,
    /// mu r_n - r_t+ - r_t-)`, where `r_t = r_t+ - r_t-` and lambda is the slip speed |u_t|.
    /// Complementarity gives Signorini in the first pair and Coulomb in the others: if
    /// `u_t > 0` then `lambda >= u_t > 0`, so `r_t+ + r_t- = mu r_n`, `r_t+ = 0` and
    /// `r_t = -mu r_n`; if `u_t = 0` the cone condition `|r_t| <= mu r_n` remains.
    /// `None` if `4 nc > MAX_LCP_DIM`.
    pub fn to_lcp(&self) -> Option<(Mat<f64>, Vec<f64>)> {
        let nc = self.n_contacts();
        if 4 * nc > MAX_LCP_DIM {
            return None;
        }
        let mut m = Mat::zeros(4 * nc, 4 * nc);
        let mut q = vec![0.0; 4 * nc];
        // Rows of u_n and u_t in the LCP, with their signs: u_n -> row 4i; u_t -> +row 4i+1,
        // -row 4i+2. Columns of r_n and r_t: r_n -> col 4j; r_t -> +col 4j+1, -col 4j+2.
        let u_rows = |a: usize| -> Vec<(usize, f64)> {
            let i = a / 2;
            match a % 2 {
                0 => vec![(4 * i, 1.0)],
                _ => vec![(4 * i + 1, 1.0), (4 * i + 2, -1.0)],
            }
        };
        let r_cols = u_rows;
        for (a, row) in self.rows.iter().enumerate() {
            for &(ra, sa) in &u_rows(a) {
                q[ra] += sa * self.q[a];
                for &(b, v) in row {
                    for &(cb, sb) in &r_cols(b) {
                        m[(ra, cb)] += sa * sb * v;
                    }
                }
            }
        }
        for (i, &mu) in self.mu.iter().enumerate() {
            m[(4 * i + 1, 4 * i + 3)] = 1.0;
            m[(4 * i + 2, 4 * i + 3)] = 1.0;
            m[(4 * i + 3, 4 * i)] = mu;
            m[(4 * i + 3, 4 * i + 1)] = -1.0;
            m[(4 * i + 3, 4 * i + 2)] = -1.0;
        }
        Some((m, q))
    }

    /// The opposite pairs of [`Fc2d::to_lcp`]'s variables for `nc` contacts, in the
    /// form of [`super::solve_by_paired_exchanges`]: r_t+ and r_t- of each contact
    /// (entries 4i + 1 and 4i + 2), whose columns of M are opposite but in the cone's
    /// row (both -1 there). Both basic means r_t+ = r_t- + r_t for any split of r_t:
    /// without the slip basic too that block of M is singular, and no solution needs
    /// both.
    pub fn opposite_pairs(nc: usize) -> Vec<usize> {
        (0..4 * nc)
            .map(|i| match i % 4 {
                1 => i + 1,
                2 => i - 1,
                _ => usize::MAX,
            })
            .collect()
    }

    /// The reactions `r = (r_n, r_t+ - r_t-)` per contact of an LCP solution z of
    /// [`Fc2d::to_lcp`].
    pub fn reaction(&self, z: &[f64]) -> Vec<f64> {
        (0..self.n_contacts())
            .flat_map(|i| [z[4 * i], z[4 * i + 1] - z[4 * i + 2]])
            .collect()
    }
}

/// Non-smooth (block) Gauss-Seidel on an [`Fc2d`]: sweeps the contacts in order, solving each
/// contact's 2 x 2 Coulomb problem `u_i = W_ii r_i + b_i` exactly with the other reactions
/// fixed (`b_i = q_i + sum_{j != i} W_ij r_j`), from r = 0 or a given r. The local problem is solved by
/// cases: `r_i = 0` if `b_n >= 0`; else sticking `r_i = -W_ii^-1 b_i` if it lies in the cone;
/// else sliding `r_t = -s mu r_n`, `u_n = 0`, with `s = sign(u_t)` consistent; if no case
/// applies (singular W_ii), r_i is left unchanged.
#[derive(Debug, Clone, PartialEq)]
pub struct Nsgs {
    /// Stop when [`Fc2d::residual`] is at most this.
    pub tolerance: f64,
    /// Sweep limit.
    pub max_sweeps: usize,
}

impl Default for Nsgs {
    /// `tolerance = 1e-10`, `max_sweeps = 10 000`.
    fn default() -> Self {
        Nsgs {
            tolerance: 1e-10,
            max_sweeps: 10_000,
        }
    }
}

impl Nsgs {
    /// Solves the problem (see the type doc).
    pub fn solve(&self, p: &Fc2d) -> Fc2dSolution {
        self.solve_from(p, vec![0.0; 2 * p.n_contacts()])
    }

    /// The same sweeps from the reactions `r` (2 nc values) instead of 0.
    pub(crate) fn solve_from(&self, p: &Fc2d, mut r: Vec<f64>) -> Fc2dSolution {
        let nc = p.n_contacts();
        let diag: Vec<[f64; 4]> = (0..nc).map(|i| p.diagonal_block(i)).collect();
        let (mut status, mut sweeps, mut residual) = (LcpStatus::MaxPivots, 0, p.residual(&r));
        if residual <= self.tolerance {
            status = LcpStatus::Solved;
        }
        while status == LcpStatus::MaxPivots && sweeps < self.max_sweeps {
            for i in 0..nc {
                let [wnn, wnt, wtn, wtt] = diag[i];
                let b = |a: usize| {
                    p.q[a]
                        + p.rows[a]
                            .iter()
                            .filter(|e| e.0 / 2 != i)
                            .map(|&(c, v)| v * r[c])
                            .sum::<f64>()
                };
                let (bn, bt) = (b(2 * i), b(2 * i + 1));
                if let Some((rn, rt)) = local_coulomb([wnn, wnt, wtn, wtt], bn, bt, p.mu[i]) {
                    r[2 * i] = rn;
                    r[2 * i + 1] = rt;
                }
            }
            sweeps += 1;
            residual = p.residual(&r);
            if !residual.is_finite() {
                status = LcpStatus::NumericalFailure;
            } else if residual <= self.tolerance {
                status = LcpStatus::Solved;
            }
        }
        Fc2dSolution {
            u: p.velocity(&r),
            r,
            status,
            sweeps,
            newton_iterations: 0,
            residual,
        }
    }
}

/// One contact's Coulomb problem `u = W r + b` with `W = [[wnn, wnt], [wtn, wtt]]` (see
/// [`Nsgs`]); `None` if no case applies.
fn local_coulomb(w: [f64; 4], bn: f64, bt: f64, mu: f64) -> Option<(f64, f64)> {
    let [wnn, wnt, wtn, wtt] = w;
    if bn >= 0.0 {
        return Some((0.0, 0.0));
    }
    let det = wnn * wtt - wnt * wtn;
    if det != 0.0 {
        let rn = -(wtt * bn - wnt * bt) / det;
        let rt = -(-wtn * bn + wnn * bt) / det;
        if rn >= 0.0 && rt.abs() <= mu * rn {
            return Some((rn, rt));
        }
    }
    for s in [1.0, -1.0] {
        let denom = wnn - s * mu * wnt;
        if denom > 0.0 {
            let rn = -bn / denom;
            let ut = (wtn - s * mu * wtt) * rn + bt;
            if s * ut >= 0.0 {
                return Some((rn, -s * mu * rn));
            }
        }
    }
    None
}

/// Largest dense M^-1 [H | q] of a GFC2D conversion (800 MB).
const MAX_DENSE_RHS: f64 = 1e8;

/// Reads a local FC2D file: dimension (2), nc, W (a NumericsMatrix, 2nc x 2nc), q (2nc), mu
/// (nc).
pub fn read_fc2d(path: &Path) -> Result<Fc2d, SiconosError> {
    let text = read_text(path)?;
    let mut tok = Tokens::new(path, &text);
    let nc = header(&mut tok)?;
    let w = read_numerics_matrix(&mut tok, "W", Some((2 * nc, 2 * nc)))?;
    let q = tok.vector(2 * nc, "q")?;
    let mu = tok.vector(nc, "mu")?;
    check_mu(&tok, &mu)?;
    Ok(Fc2d::new(&w.entries(), q, mu))
}

/// Reads a global GFC2D file: dimension (2), nc, M (n x n), H (n x 2nc), q (n), b (2nc), mu
/// (nc), for Siconos' `M v = q + H r`, `u = H^T v + b` (GlobalFrictionContactProblem), and
/// returns the local problem `W = H^T M^-1 H`, `q_local = b + H^T M^-1 q`. M is inverted
/// exactly if diagonal, else by dense LU up to n = 3000.
pub fn read_gfc2d(path: &Path) -> Result<Fc2d, SiconosError> {
    let text = read_text(path)?;
    let mut tok = Tokens::new(path, &text);
    let nc = header(&mut tok)?;
    let mass = read_numerics_matrix(&mut tok, "M", None)?;
    let n = mass.nrows();
    if mass.ncols() != n {
        return Err(tok.unsupported(format!("M is {}x{}, not square", n, mass.ncols())));
    }
    if n as f64 * (2 * nc + 1) as f64 > MAX_DENSE_RHS {
        return Err(tok.unsupported(format!(
            "M^-1 [H | q] would be a dense {n}x{} matrix: more than {MAX_DENSE_RHS:e} entries",
            2 * nc + 1
        )));
    }
    let h = read_numerics_matrix(&mut tok, "H", Some((n, 2 * nc)))?;
    let qg = tok.vector(n, "q")?;
    let b = tok.vector(2 * nc, "b")?;
    let mu = tok.vector(nc, "mu")?;
    check_mu(&tok, &mu)?;
    // X = M^-1 [H | q]
    let mut rhs = h.to_dense();
    let hq = Mat::from_fn(
        n,
        2 * nc + 1,
        |i, j| if j < 2 * nc { rhs[(i, j)] } else { qg[i] },
    );
    let entries = mass.entries();
    let x = if entries.iter().all(|e| e.0 == e.1) {
        let mut d = vec![0.0; n];
        for &(i, _, v) in &entries {
            d[i] += v;
        }
        if let Some(i) = d.iter().position(|&v| v == 0.0) {
            return Err(tok.format_error(format!("M[{i},{i}] = 0: the mass matrix is singular")));
        }
        Mat::from_fn(n, 2 * nc + 1, |i, j| hq[(i, j)] / d[i])
    } else if n <= MAX_DENSE_MASS {
        mass.to_dense().partial_piv_lu().solve(&hq)
    } else {
        return Err(tok.unsupported(format!(
            "a non-diagonal {n}x{n} mass matrix (dense factorisation is limited to {MAX_DENSE_MASS})"
        )));
    };
    rhs = h.to_dense();
    let ht = rhs.transpose();
    let w: Mat<f64> = ht * x.as_ref().subcols(0, 2 * nc);
    let hq_local: Mat<f64> = ht * x.as_ref().subcols(2 * nc, 1);
    if !(w.norm_max().is_finite() && hq_local.norm_max().is_finite()) {
        return Err(tok.format_error("H^T M^-1 H is not finite: M is singular".into()));
    }
    let q = (0..2 * nc).map(|a| b[a] + hq_local[(a, 0)]).collect();
    Ok(Fc2d::new(&dense_entries(w.as_ref()), q, mu))
}

/// Dimension (must be 2) and number of contacts.
fn header(tok: &mut Tokens<'_>) -> Result<usize, SiconosError> {
    let dim = tok.usize("dimension")?;
    if dim != 2 {
        return Err(tok.unsupported(format!("dimension {dim} (only 2-D problems are read)")));
    }
    let nc = tok.usize("number of contacts")?;
    if nc > MAX_SPARSE_DIM / 2 {
        return Err(tok.unsupported(format!(
            "{nc} contacts: more than the limit {} (2 nc rows of at most {MAX_SPARSE_DIM})",
            MAX_SPARSE_DIM / 2
        )));
    }
    Ok(nc)
}

/// Friction coefficients must be nonnegative.
fn check_mu(tok: &Tokens<'_>, mu: &[f64]) -> Result<(), SiconosError> {
    match mu.iter().position(|&m| m < 0.0) {
        Some(i) => Err(tok.format_error(format!("mu[{i}] = {} is negative", mu[i]))),
        None => Ok(()),
    }
}

/// Nonzeros of a dense matrix as `(row, col, value)`.
fn dense_entries(m: MatRef<'_, f64>) -> Vec<(usize, usize, f64)> {
    NumericsMatrix::Dense(m.to_owned()).entries()
}
