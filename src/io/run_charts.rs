//! The charts of one run (`history.svg`, `contact_force.svg`, `deformed.svg`):
//! what they need is gathered step by step, then drawn once at the end (feature
//! `plots`).

use crate::error::Result;
use crate::io::chart::Series;
use crate::io::shape_chart::Snapshot;
use crate::run::{base_displacement, Totals};
use crate::scene::Scene;
use crate::time::stepper::Stepper;
use crate::time::StepReport;
use std::path::Path;

/// The curves and deformed shapes a run's charts draw.
pub(crate) struct RunCharts {
    /// x displacement of each probe (and the base's), empty without `write_plot`.
    curves: Vec<Series>,
    /// Total normal and tangential force, drawn with more than one contact.
    forces: [Series; 2],
    /// Steps whose deformed shape is drawn.
    shapes_at: Vec<usize>,
    shapes: Vec<Snapshot>,
}

impl RunCharts {
    pub(crate) fn new(scene: &Scene, steps: usize) -> Self {
        let shapes_at = if scene.write_plot && crate::io::shape_chart::applies(&scene.model) {
            crate::io::shape_chart::snapshot_steps(steps)
        } else {
            Vec::new()
        };
        let series = |name: &str| Series {
            name: name.into(),
            points: Vec::new(),
        };
        Self {
            curves: plot_series(scene),
            forces: [
                series("total normal force -p_n"),
                series("total tangential force p_tau"),
            ],
            shapes_at,
            shapes: Vec::new(),
        }
    }

    /// Takes what the charts need from the step just reported.
    pub(crate) fn record(&mut self, scene: &Scene, sim: &dyn Stepper, report: &StepReport) {
        if self.shapes_at.contains(&report.step) {
            self.shapes.push(Snapshot::of(sim, report));
        }
        if !scene.write_plot {
            return;
        }
        record_plot(scene, sim, report.t, &mut self.curves);
        if scene.model.contacts.len() > 1 {
            let t = Totals::of(report);
            self.forces[0].points.push((report.t, -t.normal));
            self.forces[1].points.push((report.t, t.tangential));
        }
    }

    /// Draws the charts into `dir`; an incomplete run's titles say so.
    pub(crate) fn write(&self, dir: &Path, scene: &Scene, complete: bool) -> Result<()> {
        let title = if complete {
            scene.name.clone()
        } else {
            format!("{} (incomplete)", scene.name)
        };
        crate::io::shape_chart::deformed_shapes(
            &dir.join("deformed.svg"),
            &format!("{title}: deformed shapes"),
            &scene.model,
            &self.shapes,
        )?;
        if scene.write_plot && !self.curves.is_empty() {
            crate::io::chart::line_chart(
                &dir.join("history.svg"),
                &title,
                "displacement (x)",
                &self.curves,
            )?;
        }
        if scene.write_plot && scene.model.contacts.len() > 1 {
            crate::io::chart::line_chart(
                &dir.join("contact_force.svg"),
                &scene.name,
                "force",
                &self.forces,
            )?;
        }
        Ok(())
    }
}

/// Empty curves for history.svg: the x displacement of each probe, and the base's.
fn plot_series(scene: &Scene) -> Vec<Series> {
    let mut out: Vec<Series> = scene
        .probes
        .iter()
        .map(|(name, _)| Series {
            name: if scene.model.base_excitation.is_some() {
                format!("{name} (u_x relative to the base)")
            } else {
                format!("{name} (u_x)")
            },
            points: Vec::new(),
        })
        .collect();
    if scene.model.base_excitation.is_some() && !out.is_empty() {
        out.push(Series {
            name: "base (u_x)".into(),
            points: Vec::new(),
        });
    }
    out
}

fn record_plot(scene: &Scene, sim: &dyn Stepper, t: f64, curves: &mut [Series]) {
    let dofs = &sim.model().dofs;
    for (curve, &(_, node)) in curves.iter_mut().zip(&scene.probes) {
        let u = dofs.dof(node, 0).map_or(0.0, |d| sim.state().u[d]);
        curve.points.push((t, u));
    }
    if let Some((b, _)) = &scene.model.base_excitation {
        if let Some(last) = curves.get_mut(scene.probes.len()) {
            last.points
                .push((t, base_displacement(scene, t) * b.direction[0]));
        }
    }
}
