//! Active-set (semismooth Newton) solver for an [`Fc2d`] problem (docs/method.md section 4;
//! docs/verification.md section 6), for problems too large for the dense LCP or where the block
//! Gauss-Seidel [`Nsgs`] stalls.
//!
//! Coulomb's law in 2-D is piecewise linear: once every contact is classified as
//! open (`r_i = 0`), stick (`u_n = u_t = 0`) or slip with sign s (`u_n = 0`,
//! `r_t = -s mu r_n`, `s u_t >= 0`), the reactions solve a sparse linear system. A Newton step
//! on the Alart-Curnier function solves exactly that system for the classification given by
//! the current iterate, so the method alternates: classify (Alart-Curnier projections),
//! solve the classified system by sparse LU, reclassify, until [`Fc2d::residual`] reaches the
//! tolerance. Each iteration takes the first of: the Newton step, if it lowers the residual;
//! block pivoting from it (`repair`: the violating contacts move to the piece their violation
//! points to, and the system is solved again); the best of every piece assignment to the few
//! worst violating contacts (`switch_violators`); else `restart_sweeps` Gauss-Seidel sweeps
//! from the current iterate. Granular W are rank-deficient (more contact rows than body dofs), so the
//! classified matrix A can be singular: it is solved by iterated Tikhonov regularisation
//! (proximal point) `x_{k+1} = x_k + (A + delta I)^-1 (b - A x_k)` from the current reactions,
//! which converges to a solution of a consistent singular system and leaves the components
//! of r that W does not see (where r is not unique) at their starting values.

use super::fc2d::{Fc2d, Fc2dSolution, Nsgs};
use super::LcpStatus;
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::Col;

/// A contact's piece of Coulomb's law (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
enum ContactState {
    /// `r_n = r_t = 0`.
    Open,
    /// `u_n = u_t = 0`.
    Stick,
    /// `u_n = 0`, `r_t = -s mu r_n` for the slip direction `s = +-1`.
    Slip(f64),
}

/// [`Nsgs`] from r = 0 for at most `warm_sweeps` sweeps, then active-set Newton iterations
/// (module doc) from its reactions.
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveSet {
    /// Stop when [`Fc2d::residual`] is at most this.
    pub tolerance: f64,
    /// Sweeps of the Gauss-Seidel warm start.
    pub warm_sweeps: usize,
    /// Limit on the Newton (classify and solve) iterations.
    pub max_iterations: usize,
    /// delta relative to the largest diagonal entry of W.
    pub regularisation: f64,
    /// Iterated-Tikhonov corrections per Newton iteration (one LU factorisation each).
    pub refinements: usize,
    /// How many of the worst violating contacts get every combination of pieces when
    /// neither the Newton step nor the repair lowers the residual.
    pub max_switched: usize,
    /// Gauss-Seidel sweeps from the current iterate when no step lowers the residual.
    pub restart_sweeps: usize,
    /// Block-pivoting passes after a Newton step that does not improve.
    pub repair_passes: usize,
}

impl Default for ActiveSet {
    /// `tolerance = 1e-10`, 2000 warm sweeps, 50 iterations, `delta = 1e-4 max W_aa`, 50
    /// refinements, 3 switched contacts, 100 restart sweeps, 10 repair passes (the values
    /// that solve the granular FC2D files 02020 and 07002; smaller delta or fewer
    /// refinements leave the 07002 file at 1.4e-10).
    fn default() -> Self {
        ActiveSet {
            tolerance: 1e-10,
            warm_sweeps: 2000,
            max_iterations: 50,
            regularisation: 1e-4,
            refinements: 50,
            max_switched: 3,
            restart_sweeps: 100,
            repair_passes: 10,
        }
    }
}

impl ActiveSet {
    /// Solves the problem (module doc); `sweeps` counts the Gauss-Seidel sweeps,
    /// `newton_iterations` the active-set iterations. The returned r is the iterate of smallest residual.
    pub fn solve(&self, p: &Fc2d) -> Fc2dSolution {
        let warm = Nsgs {
            tolerance: self.tolerance,
            max_sweeps: self.warm_sweeps,
        }
        .solve(p);
        if warm.status == LcpStatus::Solved {
            return warm;
        }
        let mut best = warm;
        let (mut r, mut current) = (best.r.clone(), best.residual);
        for it in 1..=self.max_iterations {
            let states = classify(p, &r, &p.velocity(&r));
            let improves = |t: &Vec<f64>| p.residual(t) < current;
            let newton = self.solve_states(p, &states, &r);
            let step = newton
                .clone()
                .filter(improves)
                .or_else(|| {
                    newton
                        .as_ref()
                        .and_then(|t| self.repair(p, &states, t, current))
                })
                .or_else(|| self.switch_violators(p, &states, &r).filter(improves));
            r = match step {
                Some(next) => next,
                None => {
                    let sweeps = Nsgs {
                        tolerance: self.tolerance,
                        max_sweeps: self.restart_sweeps,
                    }
                    .solve_from(p, r);
                    best.sweeps += sweeps.sweeps;
                    sweeps.r
                }
            };
            current = p.residual(&r);
            best.newton_iterations = it;
            if current < best.residual {
                best.u = p.velocity(&r);
                best.r = r.clone();
                best.residual = current;
            }
            if current <= self.tolerance {
                best.status = LcpStatus::Solved;
                break;
            }
        }
        best
    }

    /// Block pivoting from the classified solution `t` of `states`: each violating contact
    /// moves to the piece its violation points to (open with `u_n < 0` to stick; stick or slip
    /// with `r_n < 0` to open; stick outside the cone to slip; slip against `u_t` to stick),
    /// and the system is solved again, up to `repair_passes` times; the first solution with
    /// residual below `target`.
    fn repair(
        &self,
        p: &Fc2d,
        states: &[ContactState],
        t: &[f64],
        target: f64,
    ) -> Option<Vec<f64>> {
        let mut states = states.to_vec();
        let mut t = t.to_vec();
        for _ in 0..self.repair_passes {
            let errs = p.contact_residuals(&t);
            let u = p.velocity(&t);
            for (i, s) in states.iter_mut().enumerate() {
                if errs[i] <= self.tolerance {
                    continue;
                }
                let (rn, rt, un, ut) = (t[2 * i], t[2 * i + 1], u[2 * i], u[2 * i + 1]);
                *s = match *s {
                    ContactState::Open if un < 0.0 => ContactState::Stick,
                    ContactState::Stick | ContactState::Slip(_) if rn < 0.0 => ContactState::Open,
                    ContactState::Stick if rt.abs() > p.mu[i] * rn => {
                        ContactState::Slip(-rt.signum())
                    }
                    ContactState::Slip(sign) if sign * ut < 0.0 => ContactState::Stick,
                    other => other,
                };
            }
            t = self.solve_states(p, &states, &t)?;
            let res = p.residual(&t);
            if res < target {
                return Some(t);
            }
        }
        None
    }

    /// The best classified solution (smallest residual) over every assignment of pieces to
    /// the `max_switched` worst violating contacts of r, the others keeping `states`
    /// (`4^max_switched - 1` solves).
    fn switch_violators(&self, p: &Fc2d, states: &[ContactState], r: &[f64]) -> Option<Vec<f64>> {
        let errs = p.contact_residuals(r);
        let mut violators: Vec<usize> = (0..errs.len())
            .filter(|&i| errs[i].is_nan() || errs[i] > self.tolerance)
            .collect();
        violators.sort_by(|&a, &b| errs[b].total_cmp(&errs[a]));
        violators.truncate(self.max_switched);
        let pieces = [
            ContactState::Open,
            ContactState::Stick,
            ContactState::Slip(1.0),
            ContactState::Slip(-1.0),
        ];
        let mut best: Option<(f64, Vec<f64>)> = None;
        // Every assignment of pieces to the violators but the current one (base-4 digits).
        for code in 0..4_usize.pow(violators.len() as u32) {
            let mut switched = states.to_vec();
            let mut c = code;
            for &i in &violators {
                switched[i] = pieces[c % 4];
                c /= 4;
            }
            if switched == states {
                continue;
            }
            if let Some(t) = self.solve_states(p, &switched, r) {
                let res = p.residual(&t);
                if best.as_ref().is_none_or(|b| res < b.0) {
                    best = Some((res, t));
                }
            }
        }
        best.map(|b| b.1)
    }

    /// The reactions of the classified linear system (module doc), from `r0`: the rows
    /// `u_a = (W r + q)_a = 0` of the stick and slip contacts in the unknowns x (stick:
    /// `(r_n, r_t)`, slip: `r_n` with `r_t = -s mu r_n`, open: none), solved by `refinements`
    /// corrections `(A + delta I) dx = -u_eq`. `None` if the LU factorisation fails or the
    /// result is not finite.
    fn solve_states(&self, p: &Fc2d, states: &[ContactState], r0: &[f64]) -> Option<Vec<f64>> {
        // Unknown (and equation) offset of each contact: stick 2, slip 1, open 0.
        let mut offset = Vec::with_capacity(states.len());
        let mut m = 0;
        for s in states {
            offset.push(m);
            m += match s {
                ContactState::Open => 0,
                ContactState::Stick => 2,
                ContactState::Slip(_) => 1,
            };
        }
        if m == 0 {
            return Some(vec![0.0; r0.len()]);
        }
        let w_max = (0..p.n_contacts())
            .flat_map(|i| {
                let [wnn, _, _, wtt] = p.diagonal_block(i);
                [wnn, wtt]
            })
            .fold(0.0_f64, f64::max);
        let delta = self.regularisation * w_max.max(f64::MIN_POSITIVE);
        // Equation rows: the W rows a whose u_a vanishes.
        let eq_rows: Vec<usize> = states
            .iter()
            .enumerate()
            .flat_map(|(i, s)| match s {
                ContactState::Open => vec![],
                ContactState::Stick => vec![2 * i, 2 * i + 1],
                ContactState::Slip(_) => vec![2 * i],
            })
            .collect();
        let mut triplets = Vec::new();
        for (e, &a) in eq_rows.iter().enumerate() {
            triplets.push(Triplet::new(e, e, delta));
            for &(b, v) in &p.rows()[a] {
                let j = b / 2;
                match states[j] {
                    ContactState::Open => {}
                    ContactState::Stick => triplets.push(Triplet::new(e, offset[j] + b % 2, v)),
                    ContactState::Slip(s) => {
                        let c = if b % 2 == 0 { 1.0 } else { -s * p.mu[j] };
                        triplets.push(Triplet::new(e, offset[j], c * v));
                    }
                }
            }
        }
        let lu = SparseColMat::<usize, f64>::try_new_from_triplets(m, m, &triplets)
            .ok()?
            .sp_lu()
            .ok()?;
        let mut x: Vec<f64> = states
            .iter()
            .enumerate()
            .flat_map(|(i, s)| match s {
                ContactState::Open => vec![],
                ContactState::Stick => vec![r0[2 * i], r0[2 * i + 1]],
                ContactState::Slip(_) => vec![r0[2 * i]],
            })
            .collect();
        let mut r = expand(p, states, &offset, &x);
        for _ in 0..self.refinements {
            let u = p.velocity(&r);
            let rhs = Col::from_fn(m, |e| -u[eq_rows[e]]);
            let dx = lu.solve(&rhs);
            for (xe, d) in x.iter_mut().zip(dx.iter()) {
                *xe += d;
            }
            r = expand(p, states, &offset, &x);
        }
        r.iter().all(|v| v.is_finite()).then_some(r)
    }
}

/// The reactions of the unknowns x of the classified system.
fn expand(p: &Fc2d, states: &[ContactState], offset: &[usize], x: &[f64]) -> Vec<f64> {
    states
        .iter()
        .enumerate()
        .flat_map(|(i, s)| match s {
            ContactState::Open => [0.0, 0.0],
            ContactState::Stick => [x[offset[i]], x[offset[i] + 1]],
            ContactState::Slip(s) => [x[offset[i]], -s * p.mu[i] * x[offset[i]]],
        })
        .collect()
}

/// Each contact's piece from the Alart-Curnier projections `p_n = r_n - rho_n u_n`,
/// `p_t = r_t - rho_t u_t` with `rho = 1/W_nn, 1/W_tt`: open if `p_n <= 0`, stick if
/// `|p_t| <= mu p_n`, else slip with `s = -sign(p_t)`.
fn classify(p: &Fc2d, r: &[f64], u: &[f64]) -> Vec<ContactState> {
    (0..p.n_contacts())
        .map(|i| {
            let [wnn, _, _, wtt] = p.diagonal_block(i);
            let inv = |w: f64| if w > 0.0 { 1.0 / w } else { 1.0 };
            let pn = r[2 * i] - inv(wnn) * u[2 * i];
            let pt = r[2 * i + 1] - inv(wtt) * u[2 * i + 1];
            if pn <= 0.0 {
                ContactState::Open
            } else if pt.abs() <= p.mu[i] * pn {
                ContactState::Stick
            } else {
                ContactState::Slip(-pt.signum())
            }
        })
        .collect()
}
