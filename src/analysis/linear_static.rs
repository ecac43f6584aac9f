//! Linear static solution without contact: K_ff u_f = P_f(t) - K_fp u_p(t).

use crate::error::{Error, Result};
use crate::fem::assembly::{free_block, mul_add};
use crate::fem::model::Model;
use crate::linalg::factor::Factor;

/// Displacements on the numbered dofs under the loads and prescribed values at `t`.
pub fn solve(model: &Model, t: f64) -> Result<Vec<f64>> {
    let nf = model.n_free();
    let mut u = vec![0.0; model.n_dofs()];
    for (d, f) in &model.prescribed {
        u[*d] = f.value(t);
    }
    let mut rhs = model.load_vector(t);
    mul_add(&model.stiffness, &u, -1.0, &mut rhs);
    let k = free_block(&model.stiffness, nf);
    let singular = || {
        Error::Model(
            "the stiffness matrix is singular on the free dofs: the model has a rigid-body motion (add supports)".into(),
        )
    };
    let factor = Factor::new(k.as_ref()).map_err(|_| singular())?;
    u[..nf].copy_from_slice(&rhs[..nf]);
    factor.solve_in_place(&mut u[..nf]);
    Ok(u)
}
