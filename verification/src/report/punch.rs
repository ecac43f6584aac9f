//! The punch page: Fig. 10 (total normal force) with the scikit-fem penalty golden,
//! Fig. 9 (deformed shapes), convergence in dt and h against a Richardson
//! reference, the penalty limit and a work-precision chart.

use super::sections::{self, Method};
use super::{sci, table, Context, Page};
use crate::fit;
use crate::observe::observe;
use crate::parallel;
use crate::punch::{probe, with_dt, DTS, QUANTITIES, SAMPLE};
use pqcontact::error::{Error, Result};
use pqcontact::io::chart::{line_chart, Series};
use pqcontact::io::shape_chart::{deformed_shapes, snapshot_steps, Snapshot};
use pqcontact::scene::{ChatterRemedy, Scene, SceneFile};
use serde_json::{json, Value};

pub fn page(ctx: &Context) -> Result<Page> {
    let mut md = String::new();
    let mut summary = json!({});
    let mut headline = Vec::new();
    let mut rows = Vec::new();
    let mut forces = Vec::new();
    const CASES: [(&str, &str, &str); 2] = [
        ("punch_frictionless", "frictionless", "punch_penalty"),
        ("punch_friction", "mu = 0.3", "punch_penalty_friction"),
    ];
    // the two cases concurrently (and the runs inside each), then in order
    let cases = parallel::try_map(&CASES, |&(name, label, golden)| {
        let (mut forces, mut headline) = (Vec::new(), Vec::new());
        let (raw, file) = ctx.scene(&format!("scenes/{name}.toml"))?;
        let o = observe(&with_dt(&raw, raw.time.dt), &file, raw.time.dt, &probe)?;
        forces.push(Series {
            name: format!("{label}, PQP"),
            points: o.against_time(&o.histories[0]),
        });
        let (pen_raw, pen_file) = ctx.scene(&format!("references/scenes/{golden}.toml"))?;
        let pen = observe(&pen_raw, &pen_file, pen_raw.time.dt, &probe)?;
        let reference = golden_force(ctx, golden)?;
        forces.push(Series {
            name: format!(
                "{label}, scikit-fem penalty eps = {:.0e}",
                pen_raw.contact_method.penalty.unwrap_or(f64::NAN)
            ),
            points: pen.against_time(&reference),
        });
        let agreement =
            fit::max_difference(&pen.histories[0], &reference) / fit::max_abs(&reference);
        let f_end = *o.histories[0].last().expect("samples");
        let row = vec![
            label.into(),
            "Fig. 10 only".into(),
            format!("{:.2}", reference.last().copied().unwrap_or(f64::NAN)),
            format!(
                "{:.2}",
                pen.histories[0].last().copied().unwrap_or(f64::NAN)
            ),
            sci(agreement),
            format!("{f_end:.2}"),
        ];
        if label == "mu = 0.3" {
            deformed(ctx, &raw, &file)?;
        }
        // the dt study (then its work-precision runs), the h study and the penalty
        // sweep concurrently
        let (dt_part, (h_study, sweep)) = rayon::join(
            || -> Result<_> {
                let dt_study = crate::punch::dt_study(&raw, &file)?;
                let s_wp = work_precision(ctx, name, label, &raw, &file, &dt_study.reference[0])?;
                Ok((dt_study, s_wp))
            },
            || {
                rayon::join(
                    || crate::punch::h_study(&raw, &file),
                    || crate::punch::penalty_sweep(&raw, &file),
                )
            },
        );
        let (dt_study, s_wp) = dt_part?;
        let s_dt = sections::refinement(
            ctx,
            &format!("{name}_dt"),
            &format!("punch {label}"),
            &dt_study,
        )?;
        let h_study = h_study?;
        let s_h = sections::refinement(
            ctx,
            &format!("{name}_h"),
            &format!("punch {label}"),
            &h_study,
        )?;
        for (what, s) in [("dt", &dt_study), ("h", &h_study)] {
            headline.push(format!(
                "{label}: fitted orders in {what}: contact force RMS {:.2}, strain energy RMS {:.2}",
                s.quantities[0].fitted_rms, s.quantities[1].fitted_rms
            ));
        }
        let sweep = sweep?;
        headline.push(format!(
            "{label}: penalty -> PQP at rate {:.3} in 1/eps",
            sweep.fitted_rate
        ));
        let s_pen = sections::penalty(
            ctx,
            &format!("{name}_penalty"),
            &format!("punch {label}"),
            &sweep,
        )?;
        let section = format!(
            "## {label} (`{file}`)\n\n### Convergence in dt (10 x 10 mesh)\n\nQuantities: {}, sampled every {SAMPLE} s to t = 0.03.\n\n{}### Convergence in h (dt = {})\n\nThe contact force jumps whenever one more surface node enters contact, so it converges slowly in h and unevenly.\n\n{}### Penalty limit (dt = {}, remedy {:?})\n\n{}### Work-precision\n\n{}",
            QUANTITIES.join(", "),
            s_dt.markdown,
            raw.time.dt,
            s_h.markdown,
            raw.time.dt,
            raw.contact_method.remedy,
            s_pen.markdown,
            s_wp.markdown
        );
        let data = json!({ "force_at_t_end": f_end, "golden_agreement": agreement, "dt_study": s_dt.summary, "h_study": s_h.summary, "penalty_limit": s_pen.summary, "work_precision": s_wp.summary });
        Ok((row, forces, headline, section, data))
    })?;
    for ((name, _, _), (row, curves, lines, section, data)) in CASES.iter().zip(cases) {
        rows.push(row);
        forces.extend(curves);
        headline.extend(lines);
        md += &section;
        summary[*name] = data;
    }
    line_chart(
        &ctx.figure("punch_force.svg"),
        "Punch: total normal contact force, half model (paper Fig. 10)",
        "force",
        &forces,
    )?;
    let head = format!(
        "## Total normal contact force at t = 0.03 (half model)\n\nThe paper gives Fig. 10 only (the force grows about linearly in t; friction lowers it slightly). Reference value: scikit-fem's run of the penalty model (references/scenes, eps = 1e5, plain Newmark, which chatters); ours of the same model beside it, with the max relative difference over the whole history; then our PQP value.\n\n{}![Fig. 10 redrawn](punch_force.svg)\n\n![Fig. 9 redrawn](punch_deformed.svg)\n\n",
        table(&["case", "paper", "reference (scikit-fem penalty)", "ours (same penalty)", "max rel. difference of history", "ours (PQP)"], &rows)
    );
    headline.insert(
        0,
        format!(
            "total normal force at t = 0.03: {} (frictionless), {} (mu = 0.3)",
            rows[0][5], rows[1][5]
        ),
    );
    Ok(Page {
        markdown: head + &md,
        summary,
        headline,
    })
}

/// The scikit-fem golden total normal force history (compression positive).
fn golden_force(ctx: &Context, golden: &str) -> Result<Vec<f64>> {
    let path = ctx
        .root
        .join(format!("references/golden/{golden}_skfem.json"));
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let g: Value = serde_json::from_str(&text)
        .map_err(|e| Error::Model(format!("{}: {e}", path.display())))?;
    Ok(g["history"]["contacts.normal_force"]
        .as_array()
        .ok_or_else(|| {
            Error::Model(format!(
                "{}: no history 'contacts.normal_force'",
                path.display()
            ))
        })?
        .iter()
        .map(|v| -v.as_f64().unwrap_or(f64::NAN))
        .collect())
}

/// Fig. 9: deformed shapes of the frictional case at thirds of the run.
fn deformed(ctx: &Context, raw: &SceneFile, file: &str) -> Result<()> {
    let scene = Scene::from_raw(with_dt(raw, raw.time.dt), file, "punch_friction")?;
    let steps = snapshot_steps(scene.steps());
    let mut shapes = Vec::new();
    let (_, error) = pqcontact::run::simulate(&scene, |sim, r| {
        if steps.contains(&r.step) {
            shapes.push(Snapshot::of(sim, r));
        }
        Ok(())
    });
    if let Some(e) = error {
        return Err(e);
    }
    deformed_shapes(
        &ctx.figure("punch_deformed.svg"),
        "Punch, mu = 0.3: deformed shapes (paper Fig. 9)",
        &scene.model,
        &shapes,
    )
}

/// RMS error of the total force against the dt study's reference and wall time: PQP
/// with and without mass redistribution, penalty 1e5 and 1e7 (mass redistribution),
/// at the four coarsest dt.
fn work_precision(
    ctx: &Context,
    name: &str,
    label: &str,
    raw: &SceneFile,
    file: &str,
    reference: &[f64],
) -> Result<sections::Section> {
    let scale = fit::max_abs(reference);
    let variants = [
        (
            "PQP, mass redistribution",
            ChatterRemedy::MassRedistribution,
            None,
        ),
        ("PQP, no remedy", ChatterRemedy::None, None),
        (
            "penalty 1e5, mass redistribution",
            ChatterRemedy::MassRedistribution,
            Some(1e5),
        ),
        (
            "penalty 1e7, mass redistribution",
            ChatterRemedy::MassRedistribution,
            Some(1e7),
        ),
    ];
    let methods = parallel::try_map(&variants, |&(m, remedy, eps)| {
        let mut r = raw.clone();
        r.contact_method.remedy = remedy;
        r.contact_method.set_penalty(eps);
        let runs = parallel::try_map(&DTS[..4], |&dt| {
            let o = observe(&with_dt(&r, dt), file, SAMPLE, &probe)?;
            Ok((
                format!("dt {dt:e}"),
                o.wall_time_s,
                fit::rms_difference(&o.histories[0], reference) / scale,
            ))
        })?;
        Ok(Method {
            name: m.into(),
            runs,
        })
    })?;
    sections::work_precision(ctx, &format!("{name}_work_precision"), &format!("punch {label}"), "RMS of the total normal force minus the Richardson reference of the dt study, / max |reference|", &methods)
}
