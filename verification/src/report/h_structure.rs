//! The H structure page: Table 2 against closed forms for the chosen geometry, the
//! contact pattern of Figs. 6-7, convergence in dt and h against a Richardson
//! reference, the penalty limit and a work-precision chart.

use super::sections::{self, Method};
use super::{table, Context, Page};
use crate::fit;
use crate::h_structure::{probe, with_dt, DTS, H_STUDY_DT, QUANTITIES, SAMPLE, WINDOW};
use crate::observe::observe;
use crate::parallel;
use pqcontact::error::{Error, Result};
use pqcontact::io::chart::{line_chart, Series};
use pqcontact::run::simulate;
use pqcontact::scene::{ChatterRemedy, Scene, SceneFile};
use serde_json::json;

/// Table 2 of the paper: (mode, analytical, NAS-JIGFEX).
const TABLE2: [(&str, f64, f64); 3] = [
    ("1", 6.9996, 6.8247),
    ("2,3", 240.2, 234.8),
    ("4,5", 629.7, 614.7),
];

pub fn page(ctx: &Context) -> Result<Page> {
    let (raw, file) = ctx.scene("scenes/h_structure_4hz.toml")?;
    let mut md = String::new();
    let mut headline = Vec::new();

    // the independent parts concurrently: the modes, the full runs of Figs. 6-7, the
    // dt study (then its work-precision runs), the h study and the penalty sweep;
    // their errors in this order
    let (((modes, pattern), dt_part), (h_study, sweep)) = rayon::join(
        || {
            rayon::join(
                || rayon::join(|| table2(&raw, &file), || contact_pattern(ctx)),
                || -> Result<_> {
                    let (dt_levels, dt_study) = crate::h_structure::dt_study(&raw, &file)?;
                    zoom(ctx, &dt_levels, &dt_study.reference[0])?;
                    let s_wp =
                        work_precision(ctx, &raw, &file, &dt_levels, &dt_study.reference[0])?;
                    Ok((dt_study, s_wp))
                },
            )
        },
        || {
            rayon::join(
                || crate::h_structure::h_study(&raw, &file),
                || crate::h_structure::penalty_sweep(&raw, &file),
            )
        },
    );
    let (modes_md, modes) = modes?;
    md += &modes_md;
    let (pattern_md, pattern, pattern_lines) = pattern?;
    md += &pattern_md;
    headline.extend(pattern_lines);
    let (dt_study, s_wp) = dt_part?;
    let s_dt = sections::refinement(ctx, "h_structure_dt", "H structure 4 Hz", &dt_study)?;
    let h_study = h_study?;
    let s_h = sections::refinement(ctx, "h_structure_h", "H structure 4 Hz", &h_study)?;
    for (what, s) in [("dt", &dt_study), ("h", &h_study)] {
        headline.push(format!(
            "fitted orders in {what}: mass displacement RMS {:.2}, contact impulse RMS {:.2} / at t = {WINDOW} s {:.2}",
            s.quantities[0].fitted_rms, s.quantities[1].fitted_rms, s.quantities[1].fitted_end
        ));
    }

    let sweep = sweep?;
    headline.push(format!(
        "penalty -> PQP at rate {:.3} in 1/eps",
        sweep.fitted_rate
    ));
    let s_pen = sections::penalty(ctx, "h_structure_penalty", "H structure 4 Hz", &sweep)?;

    md += &format!(
        "## Convergence in dt (beams of {} elements, t in [0, {WINDOW}] s)\n\nQuantities: {}; sampled every {SAMPLE} s. The impulse history converges at first order in max and RMS (an impact starts on the step grid, so its onset moves by O(dt)), its value after the impacts at second order.\n\n{}## Convergence in h (dt = {H_STUDY_DT})\n\n{}## Penalty limit (dt = {}, plain Newmark, t in [0, {WINDOW}] s)\n\nThe bumper is already a spring k1 = 175.8 lb/in with a dashpot between the beam and an auxiliary tip; the PQP contact is the rigid unilateral constraint between the tip and the mass. The penalty law replaces that constraint by a spring eps in series with k1, so the closed bumper's stiffness becomes k1 eps / (k1 + eps), a relative change of about k1/eps. Reference: PQP with plain Newmark at the same dt, whose massless-like tip chatters (docs/method.md section 8); the fit uses the stiffnesses at which the penalty run does not chatter (the fewest switches). Quantities as above; error: max over both.\n\n{}## Work-precision (t in [0, {WINDOW}] s)\n\n{}",
        raw.frames[0].elements,
        QUANTITIES.join(", "),
        s_dt.markdown,
        s_h.markdown,
        raw.time.dt,
        s_pen.markdown,
        s_wp.markdown
    );
    let summary = json!({
        "modes": modes,
        "contact_pattern": pattern,
        "dt_study": s_dt.summary,
        "h_study": s_h.summary,
        "penalty_limit": s_pen.summary,
        "work_precision": s_wp.summary,
    });
    Ok(Page {
        markdown: md,
        summary,
        headline,
    })
}

/// Table 2: our lowest five frequencies against the paper's and against closed forms
/// for the chosen geometry. Mode 1: the mass on two springs, each k0 in series with
/// the beam's midspan stiffness 192 EI / L^3 (beam mass neglected). Beam modes:
/// clamped-clamped f_i = (beta_i L)^2 / (2 pi L^2) sqrt(EI / rho A), beta_1 L = 4.7300,
/// beta_2 L = 7.8532; the first (symmetric) one stiffened by k0 at midspan to first
/// order (Rayleigh quotient): f_1 sqrt(1 + k0 / (0.3965 rho A L (2 pi f_1)^2)), 0.3965
/// being the modal mass of the mode scaled to unit midspan deflection; the second
/// (antisymmetric) one has a node at midspan.
fn table2(raw: &SceneFile, file: &str) -> Result<(String, serde_json::Value)> {
    let scene = Scene::from_raw(raw.clone(), file, "h_structure")?;
    let ours = pqcontact::analysis::modal::model_modes(&scene.model, 5)?.frequencies_hz();
    let f = &raw.frames[0];
    let m = raw
        .materials
        .iter()
        .find(|m| m.name == f.material)
        .ok_or_else(|| Error::Model(format!("{file}: no material '{}'", f.material)))?;
    let length = ((f.end[0] - f.start[0]).powi(2) + (f.end[1] - f.start[1]).powi(2)).sqrt();
    let beam = |bl: f64| {
        bl * bl / (2.0 * std::f64::consts::PI * length * length)
            * (m.youngs_modulus * f.inertia / (m.density * f.area)).sqrt()
    };
    let (k0, mass) = (
        raw.springs[0].stiffness.unwrap_or(f64::NAN),
        raw.point_masses[0].mass,
    );
    let two_pi = 2.0 * std::f64::consts::PI;
    let kb = 192.0 * m.youngs_modulus * f.inertia / length.powi(3);
    let f1 = beam(4.7300);
    let modal_mass = 0.3965 * m.density * f.area * length;
    let exact = [
        (2.0 * k0 * kb / (k0 + kb) / mass).sqrt() / two_pi,
        f1 * (1.0 + k0 / (modal_mass * (two_pi * f1).powi(2))).sqrt(),
        beam(7.8532),
    ];
    let ours_by_row = [
        ours[0],
        0.5 * (ours[1] + ours[2]),
        0.5 * (ours[3] + ours[4]),
    ];
    let rows: Vec<Vec<String>> = (0..3)
        .map(|i| {
            vec![
                TABLE2[i].0.into(),
                format!("{}", TABLE2[i].1),
                format!("{}", TABLE2[i].2),
                format!("{:.4}", exact[i]),
                format!("{:.4}", ours_by_row[i]),
                format!("{:.2}%", 100.0 * (ours_by_row[i] - exact[i]) / exact[i]),
                format!(
                    "{:.2}%",
                    100.0 * (ours_by_row[i] - TABLE2[i].1) / TABLE2[i].1
                ),
            ]
        })
        .collect();
    let md = format!(
        "## Natural frequencies (Table 2), Hz\n\nOur model: `{file}` (two clamped-clamped beams, L = {length} in, {} elements each, contacts open; modes 2-3 and 4-5 are pairs, the mean is shown; our five lowest: {}). Reference: closed forms for this geometry: mode 1 the mass on k0 in series with the beams' midspan stiffness 192 EI/L^3; clamped-clamped beam modes, the symmetric one stiffened by k0 at midspan (Rayleigh quotient).\n\n{}",
        f.elements,
        ours.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(", "),
        table(&["mode", "paper analytical", "paper NAS-JIGFEX", "reference (closed form)", "ours", "ours vs reference", "ours vs paper"], &rows)
    );
    Ok((
        md,
        json!({ "paper_analytical": TABLE2.map(|r| r.1), "reference": exact, "ours": ours }),
    ))
}

/// Figs. 6-7 redrawn from full runs at 4 and 3 Hz, and the contacts per excitation
/// period in the steady state (t >= 1 s): the paper reports single contact at 4 Hz
/// and double contact at 3 Hz per half-cycle, and no penetration.
fn contact_pattern(ctx: &Context) -> Result<(String, serde_json::Value, Vec<String>)> {
    const CASES: [(&str, f64, &str); 2] = [
        ("h_structure_4hz", 4.0, "single"),
        ("h_structure_3hz", 3.0, "double"),
    ];
    // the two full runs concurrently, then in order
    let runs = parallel::try_map(&CASES, |&(name, hz, paper)| {
        let (raw, file) = ctx.scene(&format!("scenes/{name}.toml"))?;
        let scene = Scene::from_raw(raw.clone(), &file, name)?;
        let nodes: Vec<(String, usize)> = scene.probes.clone();
        let mut curves: Vec<Series> = nodes
            .iter()
            .map(|(n, _)| Series {
                name: n.clone(),
                points: vec![],
            })
            .collect();
        let (summary, error) = simulate(&scene, |sim, r| {
            if r.step % 100 == 0 {
                for (c, (_, node)) in curves.iter_mut().zip(&nodes) {
                    c.points.push((
                        r.t,
                        sim.model()
                            .dofs
                            .dof(*node, 0)
                            .map_or(0.0, |d| sim.state().u[d]),
                    ));
                }
            }
            Ok(())
        });
        if let Some(e) = error {
            return Err(e);
        }
        line_chart(
            &ctx.figure(&format!("{name}.svg")),
            &format!(
                "H structure, {hz} Hz base excitation (paper Fig. {})",
                if hz == 4.0 { 6 } else { 7 }
            ),
            "displacement (in)",
            &curves,
        )?;
        let steady = raw.time.t_end - 1.0;
        let per_period: Vec<f64> = summary
            .contacts
            .iter()
            .map(|c| {
                c.closed_intervals.iter().filter(|i| i.0 >= 1.0).count() as f64 / (steady * hz)
            })
            .collect();
        let penetration = summary
            .contacts
            .iter()
            .fold(0.0f64, |m, c| m.max(c.max_penetration));
        let row = vec![
            format!("{hz} Hz"),
            paper.into(),
            per_period
                .iter()
                .map(|x| format!("{x:.2}"))
                .collect::<Vec<_>>()
                .join(" / "),
            "none".into(),
            format!("{penetration:.1e}"),
            format!("{:.2}", summary.wall_time_s),
        ];
        let line = format!("{hz} Hz: closed intervals per excitation period (left / right) {} (paper: {paper} contact per half-cycle)", per_period.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(" / "));
        let data = json!({ "contacts_per_period": per_period, "max_penetration": penetration, "wall_time_s": summary.wall_time_s, "switches": summary.contacts.iter().map(|c| c.switches).collect::<Vec<_>>() });
        Ok((row, line, data))
    })?;
    let (mut rows, mut headline, mut out) = (Vec::new(), Vec::new(), json!({}));
    for ((name, _, _), (row, line, data)) in CASES.iter().zip(runs) {
        rows.push(row);
        headline.push(line);
        out[*name] = data;
    }
    let md = format!(
        "## Contact pattern (Figs. 6-7)\n\nFull runs of the shipped scenes (dt = 2e-5, 3 s, contact-stabilised); closed intervals of each bumper per excitation period for t >= 1 s (each bumper is hit once per period in a half-cycle of the excitation).\n\n{}![Fig. 6 redrawn](h_structure_4hz.svg)\n\n![Fig. 7 redrawn](h_structure_3hz.svg)\n\n",
        table(&["excitation", "paper", "ours (left / right)", "paper penetration", "our max penetration (in)", "wall s"], &rows)
    );
    Ok((md, out, headline))
}

/// The mass history at each dt level with the Richardson reference, t in the window.
fn zoom(
    ctx: &Context,
    levels: &[(f64, crate::observe::Observation)],
    reference: &[f64],
) -> Result<()> {
    let mut series: Vec<Series> = levels
        .iter()
        .take(2)
        .map(|(dt, o)| Series {
            name: format!("dt = {dt:e}"),
            points: o.against_time(&o.histories[0]),
        })
        .collect();
    series.push(Series {
        name: "Richardson reference".into(),
        points: levels[0].1.against_time(reference),
    });
    line_chart(
        &ctx.figure("h_structure_mass_window.svg"),
        "H structure 4 Hz: mass displacement, coarse dt against the reference",
        "u (in)",
        &series,
    )
}

/// RMS error of the mass displacement against the dt study's reference, and wall
/// time: PQP contact-stabilised (the dt study's runs), PQP plain Newmark, penalty
/// 1e4 and 1e6 (plain Newmark), at the four coarsest dt.
fn work_precision(
    ctx: &Context,
    raw: &SceneFile,
    file: &str,
    stabilised: &[(f64, crate::observe::Observation)],
    reference: &[f64],
) -> Result<sections::Section> {
    let scale = fit::max_abs(reference);
    let error =
        |o: &crate::observe::Observation| fit::rms_difference(&o.histories[0], reference) / scale;
    let mut methods = vec![Method {
        name: "PQP, contact-stabilised".into(),
        runs: stabilised[..4]
            .iter()
            .map(|(dt, o)| (format!("dt {dt:e}"), o.wall_time_s, error(o)))
            .collect(),
    }];
    let variants = [
        ("PQP, no remedy", None),
        ("penalty 1e4, no remedy", Some(1e4)),
        ("penalty 1e6, no remedy", Some(1e6)),
    ];
    methods.extend(parallel::try_map(&variants, |&(name, eps)| {
        let mut r = raw.clone();
        r.contact_method.remedy = ChatterRemedy::None;
        r.contact_method.set_penalty(eps);
        let runs = parallel::try_map(&DTS[..4], |&dt| {
            let o = observe(&with_dt(&r, WINDOW, dt), file, SAMPLE, &probe)?;
            Ok((format!("dt {dt:e}"), o.wall_time_s, error(&o)))
        })?;
        Ok(Method {
            name: name.into(),
            runs,
        })
    })?);
    sections::work_precision(ctx, "h_structure_work_precision", "H structure 4 Hz", "RMS of the mass displacement minus the Richardson reference of the dt study, / max |reference|", &methods)
}
