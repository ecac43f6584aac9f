//! A run's VTK output: one `.vtu` per written step in `vtk/` and `history.pvd`,
//! with displacement, velocity and contact state on the nodes and stress on the
//! plane elements (lines for bars and frames carry zero stress). Rigid bodies are
//! polygons of their outline's points (a disc's rim by 32 points) with zero stress.

use crate::contact::ContactState;
use crate::error::{Error, Result};
use crate::fem::continuum::{quad4_stress, tri3_stress};
use crate::io::vtk::{write_vtu, CellKind, Collection, Field, Grid};
use crate::time::stepper::Stepper;
use crate::time::StepReport;
use std::path::{Path, PathBuf};

/// Writes the VTK files of a run as it goes.
pub(crate) struct VtkSeries {
    dir: PathBuf,
    every: usize,
    collection: Collection,
}

impl VtkSeries {
    /// Output into `dir/vtk/` and `dir/history.pvd`, every `every`-th step.
    pub fn new(dir: &Path, every: usize) -> Result<Self> {
        let vtk = dir.join("vtk");
        std::fs::create_dir_all(&vtk).map_err(|e| Error::io(&vtk, e))?;
        Ok(Self {
            dir: vtk,
            every,
            collection: Collection::new(dir.join("history.pvd")),
        })
    }

    /// Writes the step's file if it is one to write.
    pub fn record(&mut self, sim: &dyn Stepper, report: &StepReport) -> Result<()> {
        if !report.step.is_multiple_of(self.every) {
            return Ok(());
        }
        let model = sim.model();
        let state = sim.state();
        let dofs = &model.dofs;
        let node_value = |v: &[f64], node: usize| -> [f64; 2] {
            let mut out = [0.0; 2];
            for (c, o) in out.iter_mut().enumerate().take(model.dim) {
                *o = dofs.dof(node, c).map_or(0.0, |d| v[d]);
            }
            out
        };
        let n = model.nodes.len();
        let mut points: Vec<[f64; 2]> = model.nodes.iter().map(|nd| nd.position).collect();
        let mut displacement: Vec<[f64; 2]> = (0..n).map(|i| node_value(&state.u, i)).collect();
        let mut velocity: Vec<[f64; 2]> = (0..n).map(|i| node_value(&state.v, i)).collect();
        let mut contact = vec![-1i32; n];
        for (c, rec) in model.contacts.iter().zip(&report.contacts) {
            contact[c.node] = match rec.state {
                ContactState::Open => 0,
                ContactState::Closed | ContactState::Stick => 1,
                ContactState::Slip => 2,
            };
        }
        let mut cells: Vec<(CellKind, Vec<usize>)> = Vec::new();
        let mut stress: Vec<[f64; 3]> = Vec::new();
        for e in &model.plane_elements {
            let xy = e.coordinates(&model.nodes);
            let u: Vec<f64> = e.nodes.iter().flat_map(|&nd| displacement[nd]).collect();
            let sigma = match (xy.as_slice(), u.as_slice()) {
                ([a, b, c], u) => tri3_stress(&e.material, &[*a, *b, *c], u.try_into().expect("6")),
                ([a, b, c, d], u) => {
                    quad4_stress(&e.material, &[*a, *b, *c, *d], u.try_into().expect("8"))
                }
                _ => unreachable!("plane elements have 3 or 4 nodes"),
            }
            .map_err(|err| Error::Model(err.to_string()))?;
            let kind = if e.nodes.len() == 3 {
                CellKind::Triangle
            } else {
                CellKind::Quad
            };
            cells.push((kind, e.nodes.clone()));
            stress.push(sigma);
        }
        for nodes in model.line_elements() {
            cells.push((CellKind::Line, nodes.to_vec()));
            stress.push([0.0; 3]);
        }
        for body in &model.rigid_bodies {
            let outline = crate::fem::rigid::outline_motion(body, model, &state.u, &state.v);
            let first = points.len();
            for (x0, u, v) in outline {
                points.push(x0);
                displacement.push(u);
                velocity.push(v);
                contact.push(-1);
            }
            cells.push((CellKind::Polygon, (first..points.len()).collect()));
            stress.push([0.0; 3]);
        }
        let file = format!("step_{:06}.vtu", report.step);
        write_vtu(
            &self.dir.join(&file),
            &Grid {
                points: &points,
                cells: &cells,
            },
            &[
                ("displacement", Field::Vector2(&displacement)),
                ("velocity", Field::Vector2(&velocity)),
                ("contact_state", Field::Int(&contact)),
            ],
            &[("stress", Field::Tensor2(&stress))],
        )?;
        self.collection.push(report.t, &format!("vtk/{file}"));
        Ok(())
    }

    /// Writes `history.pvd`.
    pub fn finish(self) -> Result<()> {
        Ok(self.collection.write()?)
    }
}
