//! Cost per step at scale: a punch scene refined to n x n elements, its mean step
//! against one forward and back substitution with the factor of K0bar (issue 18's
//! acceptance: within 1.3x from 40 x 40 up, mean and last 10 steps, and within 2x
//! at 10 x 10), with the step's parts.
//!
//! The timings are wall-clock times of one run per mesh (criterion's
//! `cargo bench --bench scenes -- punch_scale` gives the sizes up to 224 x 224 with
//! confidence intervals; this study also reaches 10^6 dofs, where ten samples of a
//! whole run would take minutes).

use pqcontact::error::{Error, Result};
use pqcontact::scene::{Scene, SceneFile};
use serde::Serialize;
use std::time::{Duration, Instant};

/// One mesh of the study.
#[derive(Debug, Clone, Serialize)]
pub struct ScalePoint {
    /// Elements along each side.
    pub n: usize,
    pub dofs: usize,
    /// Candidate contact dofs: the columns of Y = L^-1 P E_c.
    pub contact_dofs: usize,
    /// The fill-reducing ordering of L ("amd" or "nested dissection").
    pub ordering: String,
    /// Stored entries of L and of Y.
    pub factor_nnz: usize,
    pub contact_columns_nnz: usize,
    /// Assembly, factorisation and condensation.
    pub setup_s: f64,
    /// The median of at least `repeats` forward/back substitutions, and of 50 ms of
    /// them (cache-hot).
    pub solve_s: f64,
    pub steps: usize,
    /// Whole runs timed (from copies of the set-up simulation, for meshes set up in
    /// under a second: until 0.5 s of stepping).
    pub runs: usize,
    /// Mean step over the whole runs, and over their last 10 steps.
    pub step_s: f64,
    pub late_step_s: f64,
    /// The parts of the mean step ([`pqcontact::time::StepTimes`]): the
    /// forward and back substitutions, the LCP, the correction for the forces.
    pub free_increment_s: f64,
    pub lcp_s: f64,
    pub recovery_s: f64,
    /// step_s / solve_s and late_step_s / solve_s.
    pub ratio: f64,
    pub late_ratio: f64,
}

/// `raw` with its one block meshed by n x n elements and no file output.
pub fn refined(raw: &SceneFile, n: usize) -> Result<SceneFile> {
    let mut raw = raw.clone();
    let [block] = raw.blocks.as_mut_slice() else {
        return Err(Error::Model("a scale study needs exactly one block".into()));
    };
    block.nx = Some(n);
    block.ny = Some(n);
    raw.output.plot = false;
    raw.output.vtk_every = None;
    Ok(raw)
}

/// Builds the scene `raw` at n x n elements, times its solves and runs it.
pub fn measure(raw: &SceneFile, file: &str, n: usize, repeats: usize) -> Result<ScalePoint> {
    let scene = Scene::from_raw(refined(raw, n)?, file, "scale")?;
    let start = Instant::now();
    let mut sim = scene.simulation()?;
    let setup_s = start.elapsed().as_secs_f64();
    let condensation = sim.condensation();
    let factor = condensation.factor();
    let rhs = vec![1.0; factor.n()];
    // at least `repeats` solves and 50 ms of them; the median
    let mut solves = Vec::new();
    while solves.len() < repeats.max(1)
        || solves.iter().sum::<Duration>() < Duration::from_millis(50)
    {
        let mut x = rhs.clone();
        let start = Instant::now();
        factor.solve_in_place(&mut x);
        solves.push(start.elapsed());
    }
    solves.sort_unstable();
    let solve_s = solves[solves.len() / 2].as_secs_f64();
    let (ordering, contact_dofs, factor_nnz, contact_columns_nnz) = (
        factor.ordering(),
        condensation.contact_dofs(),
        factor.nnz(),
        condensation.contact_columns_nnz(),
    );
    let steps = scene.steps();
    let late_from = steps.saturating_sub(10);
    // small meshes: whole runs from copies of the set-up simulation until 0.5 s of
    // stepping, so that a mean over microsecond steps is not one run's noise
    let template = (setup_s < 1.0).then(|| sim.clone());
    let (mut total, mut late, mut runs) = (Duration::ZERO, Duration::ZERO, 0);
    let (mut free, mut lcp, mut recovery) = (Duration::ZERO, Duration::ZERO, Duration::ZERO);
    loop {
        for k in 0..steps {
            let start = Instant::now();
            sim.step()?;
            let dt = start.elapsed();
            total += dt;
            if k >= late_from {
                late += dt;
            }
        }
        let times = sim.times();
        (free, lcp, recovery) = (
            free + times.free_increment,
            lcp + times.lcp,
            recovery + times.recovery,
        );
        runs += 1;
        match &template {
            Some(t) if total < Duration::from_millis(500) => sim = t.clone(),
            _ => break,
        }
    }
    let per_step = |d: Duration| d.as_secs_f64() / (runs * steps).max(1) as f64;
    let step_s = per_step(total);
    let late_step_s = late.as_secs_f64() / (runs * (steps - late_from)).max(1) as f64;
    Ok(ScalePoint {
        n,
        dofs: scene.model.n_dofs(),
        contact_dofs,
        ordering: crate::ordering::name(ordering).into(),
        factor_nnz,
        contact_columns_nnz,
        setup_s,
        solve_s,
        steps,
        step_s,
        late_step_s,
        runs,
        free_increment_s: per_step(free),
        lcp_s: per_step(lcp),
        recovery_s: per_step(recovery),
        ratio: step_s / solve_s,
        late_ratio: late_step_s / solve_s,
    })
}
