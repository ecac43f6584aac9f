//! The initial state (docs/method.md section 3, initial state): consistent
//! accelerations a0 from M a0 = P(0) - C v0 - K u0, and the forces of the contacts
//! resting at t = 0 from the acceleration-level LCP.

use super::{lcp_failure, State};
use crate::contact::condense::Condensation;
use crate::contact::reaction::solve_reaction;
use crate::contact::{Law, SparseRow};
use crate::error::{Error, Result};
use crate::fem::assembly::{column_entries, mul_add, TripletAssembler};
use crate::fem::model::Model;
use crate::lcp::{LcpSolution, LcpStatus, Lemke};
use crate::linalg::factor::Factor;

/// Initial state: u = 0 (or the prescribed values), v = v0, and a0 from
/// M a0 = P(0) - C v0 - K u0 on the dofs that carry mass (a0 = 0 on massless ones).
pub(super) fn initial_state(model: &Model) -> Result<State> {
    let nf = model.n_free();
    let State { u, v, mut a, .. } = State::start(model);
    let mut r = model.load_vector(0.0);
    mul_add(&model.damping, &v, -1.0, &mut r);
    mul_add(&model.stiffness, &u, -1.0, &mut r);
    mul_add(&model.mass, &a, -1.0, &mut r);

    // restrict M to the free dofs that carry mass
    let mut with_mass = vec![None; nf];
    let mut count = 0;
    for (j, col) in column_entries(&model.mass) {
        if j < nf && col.iter().any(|&(i, v)| i == j && v > 0.0) {
            with_mass[j] = Some(count);
            count += 1;
        }
    }
    if count > 0 {
        let mut m = TripletAssembler::default();
        for (j, col) in column_entries(&model.mass) {
            for (i, val) in col {
                if let (Some(Some(ri)), Some(Some(cj))) = (with_mass.get(i), with_mass.get(j)) {
                    m.add(*ri, *cj, val);
                }
            }
        }
        let rows: Vec<usize> = (0..nf).filter(|&i| with_mass[i].is_some()).collect();
        let mut acc: Vec<f64> = rows.iter().map(|&i| r[i]).collect();
        let mm = m.build(count);
        let factor = Factor::new(mm.as_ref()).map_err(|_| mass_not_spd())?;
        factor.solve_in_place(&mut acc);
        for (k, &i) in rows.iter().enumerate() {
            a[i] = acc[k];
        }
    }
    Ok(State { t: 0.0, u, v, a })
}

/// Contact forces at t = 0 for the contacts resting at rest (zero gap, zero relative
/// velocity), and the accelerations they imply: the acceleration-level LCP on M,
/// w = M_lcp z + q with s = B a_free (docs/method.md section 4 with K0bar -> M and
/// delta_hat = 0), so a0 = a_free - M^-1 B^T p0. Newmark averages p_k with p_k-1,
/// so starting a resting contact from p0 = 0 makes its force alternate between 0 and
/// twice its value. Returns p0 per contact row (zeros where a contact is open,
/// moving, or the mass matrix is singular on the free dofs).
pub(super) fn resting_contact_forces(
    model: &Model,
    state: &mut State,
    candidates: &[usize],
    lemke: &Lemke,
    gap_tol: f64,
) -> Result<Vec<f64>> {
    let contacts = &model.contacts;
    let (rows, frames) = contacts.rows_at(&model.nodes, &model.dofs, &state.u, 0.0);
    let mut p0 = vec![0.0; rows.len()];
    let v_scale = state.v.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let rate = |row: &SparseRow| row.iter().map(|&(d, c)| c * state.v[d]).sum::<f64>();
    let still = |rows: &[SparseRow]| rows.iter().all(|r| rate(r).abs() <= 1e-12 * v_scale);
    let resting: Vec<usize> = (contacts.slots().iter().zip(&frames))
        .filter(|(s, f)| f.gap <= gap_tol && still(&rows[s.rows.clone()]))
        .map(|(s, _)| s.contact)
        .collect();
    if resting.is_empty() {
        return Ok(p0);
    }
    let Ok(cond) = Condensation::new(model.mass.columns().clone(), model.n_free(), candidates)
    else {
        return Ok(p0); // massless dofs: no inertia to be consistent with
    };
    let sub_rows = contacts.select_rows(&rows, &resting);
    let n = sub_rows.len();
    let (a, g) = contacts.law_matrices(&resting);
    // dependent rows (a box on two corners with friction): the reaction form
    // (docs/method.md section 5.13)
    let op = cond.any_rank_operator(sub_rows, a, g);
    let s = op.contact_strain(&state.a, &vec![0.0; n]);
    let failed = |f: LcpSolution| lcp_failure(0, 0.0, f.status, f.pivots, f.residual);
    let p = if op.is_dependent() {
        let laws: Vec<Law> = resting.iter().map(|&k| contacts.law(k)).collect();
        solve_reaction(op.delassus(), &s, &laws, lemke)
            .map_err(failed)?
            .p
    } else {
        let lemke = contacts.with_covering(lemke.clone(), &resting);
        let sol = lemke.solve(op.lcp_matrix().as_ref(), &op.lcp_vector(&s));
        if sol.status != LcpStatus::Solved {
            return Err(failed(sol));
        }
        op.forces(&s, &sol.z)
    };
    // a_free came from `initial_state`: the correction -M^-1 B^T p is the back
    // substitution of -Y B_c^T p alone
    let mut correction = cond.zero_increment();
    op.apply_forces(&cond, &p, &mut correction);
    let mut da = vec![0.0; state.a.len()];
    cond.back(correction, &mut da);
    (state.a.iter_mut().zip(&da).take(model.n_free())).for_each(|(a, d)| *a += d);
    let resting_rows = resting.iter().flat_map(|&k| contacts.slot(k).rows.clone());
    for (r, p) in resting_rows.zip(p) {
        p0[r] = p;
    }
    Ok(p0)
}

fn mass_not_spd() -> Error {
    Error::Model("the mass matrix is not positive definite on the dofs that carry mass".into())
}
