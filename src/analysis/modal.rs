//! Modal analysis of a model with every contact open: K phi = omega^2 M phi on the
//! free dofs (the solver is [`crate::linalg::shift_invert`]), and mode-shape output.

use crate::error::{Error, Result};
use crate::fem::assembly::free_block;
use crate::fem::model::{component_name, Model};
use crate::linalg::shift_invert::{lowest_modes, ModalError, ModalSettings, Modes};
use std::io::Write;
use std::path::Path;

/// The `count` lowest modes of `model` on its free dofs (fixed and prescribed dofs
/// held at zero, contacts open). A count of 0, or more than the model's finite modes
/// (its free dofs with mass), is an error that says which count works.
pub fn model_modes(model: &Model, count: usize) -> Result<Modes> {
    let nf = model.n_free();
    let k = free_block(&model.stiffness, nf);
    let m = free_block(&model.mass, nf);
    if count == 0 {
        return Err(count_error(count, "must be at least 1"));
    }
    let massive = (0..nf)
        .filter(|&j| m.as_ref().val_of_col(j).iter().any(|&v| v != 0.0))
        .count();
    if count > massive {
        return Err(too_few(count, massive));
    }
    let settings = ModalSettings {
        count,
        ..ModalSettings::default()
    };
    lowest_modes(k.as_ref(), m.as_ref(), &settings).map_err(|e| match e {
        ModalError::TooFewDofs { dofs, requested } => too_few(requested, dofs),
        other => Error::Model(other.to_string()),
    })
}

/// The error for `--count` above the `finite` modes the model has.
fn too_few(count: usize, finite: usize) -> Error {
    let reason = match finite {
        0 => "the model has no free dof with mass, so no finite mode".to_string(),
        _ => format!(
            "the model has only {finite} finite modes (free dofs with mass): use --count {finite} or fewer"
        ),
    };
    count_error(count, &reason)
}

fn count_error(count: usize, reason: &str) -> Error {
    Error::Argument {
        argument: "modes --count".into(),
        value: count.to_string(),
        reason: reason.into(),
    }
}

/// Writes the mode shapes as CSV: `node,dof,mode_1,...` with one row per free dof.
pub fn write_shapes(model: &Model, modes: &Modes, path: &Path) -> Result<()> {
    let io = |e| Error::io(path, e);
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    let n = modes.shapes.ncols();
    let header: Vec<String> = (1..=n).map(|i| format!("mode_{i}")).collect();
    writeln!(out, "node,dof,{}", header.join(",")).map_err(io)?;
    let owners = model.dof_owners();
    for (dof, &(node, comp)) in owners.iter().enumerate().take(model.n_free()) {
        let values: Vec<String> = (0..n)
            .map(|j| format!("{:e}", modes.shapes[(dof, j)]))
            .collect();
        writeln!(
            out,
            "{},{},{}",
            model.nodes[node].name,
            component_name(comp),
            values.join(",")
        )
        .map_err(io)?;
    }
    out.flush().map_err(io)
}
