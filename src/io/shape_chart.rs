//! SVG of deformed shapes at a few times (the paper's Fig. 9): the plane elements'
//! edges at X + u, the undeformed mesh faintly behind, the rigid surfaces at d(t)
//! and each contact node coloured by its state.

use crate::contact::{ContactState, Counterpart};
use crate::error::Result;
use crate::fem::model::Model;
use crate::io::chart::{svg, Canvas, Drawn};
use crate::time::stepper::Stepper;
use crate::time::StepReport;
use plotters::prelude::*;
use std::path::Path;

/// The geometry of one output time.
pub struct Snapshot {
    pub t: f64,
    /// Deformed position X + u of every node.
    pub positions: Vec<[f64; 2]>,
    /// Each rigid surface's polyline at d(t).
    pub surfaces: Vec<Vec<[f64; 2]>>,
    /// `(node, state)` of each contact.
    pub contacts: Vec<(usize, ContactState)>,
}

impl Snapshot {
    /// The snapshot of `sim` after the step that produced `report`.
    pub fn of(sim: &dyn Stepper, report: &StepReport) -> Self {
        let model = sim.model();
        let u = &sim.state().u;
        let positions = model
            .nodes
            .iter()
            .enumerate()
            .map(|(n, node)| {
                let d = |c| model.dofs.dof(n, c).map_or(0.0, |i| u[i]);
                [node.position[0] + d(0), node.position[1] + d(1)]
            })
            .collect();
        let surfaces = (model.contacts.surfaces().rigid.iter())
            .map(|s| {
                let o = s.offset(report.t);
                s.points()
                    .iter()
                    .map(|p| [p[0] + o[0], p[1] + o[1]])
                    .collect()
            })
            .collect();
        let contacts = model
            .contacts
            .iter()
            .zip(&report.contacts)
            .map(|(c, r)| (c.node, r.state))
            .collect();
        Self {
            t: report.t,
            positions,
            surfaces,
            contacts,
        }
    }
}

/// The steps (of `steps`) at which [`deformed_shapes`] draws: thirds of the run.
pub fn snapshot_steps(steps: usize) -> Vec<usize> {
    let mut out: Vec<usize> = (1..=3).map(|i| (i * steps).div_ceil(3)).collect();
    out.dedup();
    out
}

/// Writes one panel per snapshot to `path`, all at the same scale (displacements
/// not magnified), framed on the body.
pub fn deformed_shapes(
    path: &Path,
    title: &str,
    model: &Model,
    snapshots: &[Snapshot],
) -> Result<()> {
    if snapshots.is_empty() || model.plane_elements.is_empty() {
        return Ok(());
    }
    let body = bounding_box(
        model
            .nodes
            .iter()
            .map(|n| n.position)
            .chain(snapshots.iter().flat_map(|s| s.positions.iter().copied())),
    );
    let pad = 0.08 * (body[1][0] - body[0][0]).max(body[1][1] - body[0][1]);
    let view = [
        [body[0][0] - pad, body[0][1] - pad],
        [body[1][0] + pad, body[1][1] + 3.0 * pad],
    ];
    let panel = 420u32;
    let aspect = (view[1][1] - view[0][1]) / (view[1][0] - view[0][0]);
    let height = (f64::from(panel) * aspect).round() as u32 + 70;
    let width = panel * snapshots.len() as u32;
    svg(path, (width, height), |root| {
        let root = root.titled(title, ("sans-serif", 20))?;
        for (area, snap) in root
            .split_evenly((1, snapshots.len()))
            .iter()
            .zip(snapshots)
        {
            draw_snapshot(area, model, snap, view)?;
        }
        let legend = "contact nodes: open (grey), closed or stick (blue), slip (orange)";
        root.draw(&Text::new(
            legend,
            (10, height as i32 - 50),
            ("sans-serif", 14),
        ))
    })
}

/// One panel: the undeformed and deformed edges, the rigid surfaces clipped to
/// `view` and the contact nodes coloured by state.
fn draw_snapshot(area: &Canvas<'_>, model: &Model, snap: &Snapshot, view: [[f64; 2]; 2]) -> Drawn {
    let mut chart = ChartBuilder::on(area)
        .caption(format!("t = {:.4}", snap.t), ("sans-serif", 16))
        .margin(8)
        .build_cartesian_2d(view[0][0]..view[1][0], view[0][1]..view[1][1])?;
    let grey = RGBColor(200, 200, 200);
    let undeformed: Vec<[f64; 2]> = model.nodes.iter().map(|n| n.position).collect();
    for (positions, style) in [
        (&undeformed, grey.stroke_width(1)),
        (&snap.positions, BLACK.stroke_width(1)),
    ] {
        for e in &model.plane_elements {
            let mut ring: Vec<(f64, f64)> = e
                .nodes
                .iter()
                .map(|&n| (positions[n][0], positions[n][1]))
                .collect();
            ring.push(ring[0]);
            chart.draw_series(std::iter::once(PathElement::new(ring, style)))?;
        }
    }
    for surface in &snap.surfaces {
        for w in surface.windows(2) {
            if let Some(seg) = clip(w[0], w[1], view) {
                chart.draw_series(std::iter::once(PathElement::new(
                    seg.to_vec(),
                    RED.stroke_width(3),
                )))?;
            }
        }
    }
    for &(node, state) in &snap.contacts {
        let p = snap.positions[node];
        chart.draw_series(std::iter::once(Circle::new(
            (p[0], p[1]),
            4,
            state_color(state).filled(),
        )))?;
    }
    Ok(())
}

/// Whether a model has anything [`deformed_shapes`] draws.
pub fn applies(model: &Model) -> bool {
    !model.plane_elements.is_empty()
        && model
            .contacts
            .iter()
            .any(|c| matches!(c.counterpart, Counterpart::Surface { .. }))
}

fn state_color(state: ContactState) -> RGBColor {
    match state {
        ContactState::Open => RGBColor(150, 150, 150),
        ContactState::Closed | ContactState::Stick => RGBColor(31, 119, 180),
        ContactState::Slip => RGBColor(255, 127, 14),
    }
}

fn bounding_box(points: impl Iterator<Item = [f64; 2]>) -> [[f64; 2]; 2] {
    points.fold(
        [[f64::INFINITY; 2], [f64::NEG_INFINITY; 2]],
        |[lo, hi], p| {
            [
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            ]
        },
    )
}

/// The part of the segment a-b inside the box (Liang-Barsky), if any.
fn clip(a: [f64; 2], b: [f64; 2], view: [[f64; 2]; 2]) -> Option<[(f64, f64); 2]> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for c in 0..2 {
        for (p, q) in [(-d[c], a[c] - view[0][c]), (d[c], view[1][c] - a[c])] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
    }
    (t0 <= t1).then(|| {
        let at = |t: f64| (a[0] + t * d[0], a[1] + t * d[1]);
        [at(t0), at(t1)]
    })
}
