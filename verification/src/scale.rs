//! Cost per step at scale: a punch scene refined to n x n elements, its mean step
//! against one forward and back substitution with the factor of K0bar (issue 18's
//! acceptance: within 1.3x from 40 x 40 up, mean and last 10 steps, and within 2x
//! at 10 x 10), with the step's parts.
//!
//! The timings are wall-clock times, sampled in blocks: a batch of cache-hot solves,
//! whole runs of the scene's steps, a batch of solves, more runs, and so on
//! ([`measure`]). Each block's runs are set against the solves timed just before
//! and just after them, so that both halves of its ratio see the same state of the
//! shared machine, whose speed drifts by tens of percent over seconds; the reported
//! ratio is the median of the blocks' ratios. Meshes set up in under a second are
//! run from copies of the set-up simulation, [`BLOCK_STEPPING`] a block, until 0.5 s
//! of stepping and at least [`MIN_BLOCKS`] blocks; larger ones once, between two
//! batches. Criterion's `cargo bench --bench scenes -- punch_scale` gives the sizes
//! up to 224 x 224 with confidence intervals; this study also reaches 10^6 dofs,
//! where ten samples of a whole run would take minutes.

use pqcontact::error::{Error, Result};
use pqcontact::linalg::factor::Factor;
use pqcontact::scene::{Scene, SceneFile};
use pqcontact::time::Simulation;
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
    /// The median of every cache-hot forward/back substitution of every batch
    /// (`blocks + 1` batches, each of at least `repeats` solves and [`SOLVE_BATCH`]).
    pub solve_s: f64,
    pub steps: usize,
    /// Blocks timed, each between two solve batches, and whole runs in them: for
    /// meshes set up in under a second, runs of copies of the set-up simulation
    /// back to back until [`BLOCK_STEPPING`] per block and blocks until 0.5 s of
    /// stepping and at least [`MIN_BLOCKS`]; otherwise one run, one block.
    pub blocks: usize,
    pub runs: usize,
    /// Mean step over all the runs' steps, and over their last 10 steps.
    pub step_s: f64,
    pub late_step_s: f64,
    /// The parts of the mean step over all the runs' steps
    /// ([`pqcontact::time::StepTimes`]): the forward and back substitutions, the
    /// LCP, the correction for the forces.
    pub free_increment_s: f64,
    pub lcp_s: f64,
    pub recovery_s: f64,
    /// The median over the blocks of each block's ratio: its mean step (of its
    /// runs' last 10 steps) against the median solve of the batches before and
    /// after it, pooled ([`Paired`]).
    pub ratio: f64,
    pub late_ratio: f64,
    /// The smallest and largest of the blocks' ratios.
    pub ratio_range: [f64; 2],
    pub late_ratio_range: [f64; 2],
}

/// A solve batch lasts at least this long (and at least `repeats` solves): 1 000
/// solves at 10 x 10 (5 us each) and 28 at 40 x 40, enough for a median that one
/// interrupted solve does not move, and short against the seconds over which the
/// machine's speed drifts, so that the two batches around a block see the machine
/// that ran it.
pub const SOLVE_BATCH: Duration = Duration::from_millis(5);

/// A block of a mesh set up in under a second runs whole runs back to back for at
/// least this long: 30 runs of 0.7 ms at 10 x 10, 2 of 15 ms at 40 x 40, 1 from
/// 100 x 100 on. With one run a block instead, a run after a solve batch starts
/// with the step's code and data out of the caches: at 10 x 10 its mean step was
/// no cheaper than its last 10 steps (those with the most contacts, 5 % dearer
/// back to back) and the median block ratio was 2.10-2.28 in five rounds against
/// 2.06-2.13 with 20 ms blocks (alternating, 2026-12-18 17:22).
pub const BLOCK_STEPPING: Duration = Duration::from_millis(20);

/// Stepping time that meshes set up in under a second are run for, at least.
pub const STEPPING: Duration = Duration::from_millis(500);

/// Blocks that meshes set up in under a second are run for, at least: a median
/// and a range of at least five ratios even where one run takes more than 0.1 s.
pub const MIN_BLOCKS: usize = 5;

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

/// One block's wall times: its whole runs' steps, their last `late` steps each, and
/// the parts of their steps, summed over its `runs` runs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BlockTimes {
    pub runs: usize,
    pub total: Duration,
    pub late: Duration,
    pub free_increment: Duration,
    pub lcp: Duration,
    pub recovery: Duration,
}

impl BlockTimes {
    /// `d` in seconds per step of `count` steps in each of the block's runs.
    fn per_step(&self, d: Duration, count: usize) -> f64 {
        d.as_secs_f64() / (self.runs * count).max(1) as f64
    }

    /// The block's mean step over all its runs' steps, and over their last steps.
    fn mean_steps(&self, steps: usize, late: usize) -> [f64; 2] {
        [
            self.per_step(self.total, steps),
            self.per_step(self.late, late),
        ]
    }
}

/// What [`paired`] makes of the batches and blocks.
#[derive(Debug, Clone, PartialEq)]
pub struct Paired {
    /// The median of all the solves of all the batches.
    pub solve_s: f64,
    /// Block k's mean step (over all its steps, and over its runs' last steps)
    /// against the median of batches k and k + 1 pooled, block by block.
    pub ratios: Vec<f64>,
    pub late_ratios: Vec<f64>,
}

/// The element at len / 2 of the sorted `values` (for an even count, the upper of
/// the two middle ones, as the one solve has always been taken).
pub fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    sorted[sorted.len() / 2]
}

/// The smallest and the largest of `values`.
pub fn range(values: &[f64]) -> [f64; 2] {
    values
        .iter()
        .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], &v| {
            [lo.min(v), hi.max(v)]
        })
}

/// Pairs block k of `blocks` (runs of `steps` steps, the last `late` of each run
/// late) with solve batches k and k + 1 of `batches` (one more batch than blocks:
/// batch k was timed just before block k, batch k + 1 just after it).
pub fn paired(batches: &[Vec<f64>], blocks: &[BlockTimes], steps: usize, late: usize) -> Paired {
    assert_eq!(
        batches.len(),
        blocks.len() + 1,
        "a batch before and after each block"
    );
    let (mut ratios, mut late_ratios) = (Vec::new(), Vec::new());
    for (k, block) in blocks.iter().enumerate() {
        let solve = median(&batches[k..k + 2].concat());
        let [step, late_step] = block.mean_steps(steps, late);
        ratios.push(step / solve);
        late_ratios.push(late_step / solve);
    }
    Paired {
        solve_s: median(&batches.concat()),
        ratios,
        late_ratios,
    }
}

/// At least `repeats` forward/back substitutions of a vector of ones with `factor`
/// and at least `at_least` of them, in seconds each (this study's batches and the
/// ordering study's median solve).
pub fn timed_solves(factor: &Factor, repeats: usize, at_least: Duration) -> Vec<f64> {
    let rhs = vec![1.0; factor.n()];
    let (mut solves, mut spent) = (Vec::new(), Duration::ZERO);
    while solves.len() < repeats.max(1) || spent < at_least {
        let mut x = rhs.clone();
        let start = Instant::now();
        factor.solve_in_place(&mut x);
        let dt = start.elapsed();
        std::hint::black_box(&x);
        spent += dt;
        solves.push(dt.as_secs_f64());
    }
    solves
}

/// A batch of [`timed_solves`], cache-hot: at least `repeats` and [`SOLVE_BATCH`] of
/// them after one untimed solve that brings L back into the caches from which the
/// runs before it may have evicted it.
fn solve_batch(factor: &Factor, repeats: usize) -> Vec<f64> {
    factor.solve_in_place(&mut vec![1.0; factor.n()]);
    timed_solves(factor, repeats, SOLVE_BATCH)
}

/// Runs `sim`'s `steps` steps, timing each, and adds them to `block`.
fn timed_run(
    sim: &mut Simulation,
    steps: usize,
    late: usize,
    block: &mut BlockTimes,
) -> Result<()> {
    for k in 0..steps {
        let start = Instant::now();
        sim.step()?;
        let dt = start.elapsed();
        block.total += dt;
        if k + late >= steps {
            block.late += dt;
        }
    }
    let times = sim.times();
    block.free_increment += times.free_increment;
    block.lcp += times.lcp;
    block.recovery += times.recovery;
    block.runs += 1;
    Ok(())
}

/// The study's blocks on the set-up simulation `sim`: a solve batch, then per block
/// its runs and a solve batch. With `repeated` (a cheap set-up) each run steps a
/// copy of `sim`, a block runs until [`BLOCK_STEPPING`] and the blocks go on until
/// [`STEPPING`] and [`MIN_BLOCKS`]; otherwise `sim` itself runs once, one block.
fn blocks(
    mut sim: Simulation,
    steps: usize,
    late: usize,
    repeats: usize,
    repeated: bool,
) -> Result<(Vec<Vec<f64>>, Vec<BlockTimes>)> {
    let mut batches = vec![solve_batch(sim.condensation().factor(), repeats)];
    let mut blocks: Vec<BlockTimes> = Vec::new();
    loop {
        let mut block = BlockTimes::default();
        if repeated {
            while block.total < BLOCK_STEPPING {
                timed_run(&mut sim.clone(), steps, late, &mut block)?;
            }
        } else {
            timed_run(&mut sim, steps, late, &mut block)?;
        }
        blocks.push(block);
        batches.push(solve_batch(sim.condensation().factor(), repeats));
        let stepped: Duration = blocks.iter().map(|b| b.total).sum();
        if !repeated || (stepped >= STEPPING && blocks.len() >= MIN_BLOCKS) {
            return Ok((batches, blocks));
        }
    }
}

/// Builds the scene `raw` at n x n elements and times its solves and runs in
/// blocks: a solve batch, then per block its runs and a solve batch, paired by
/// [`paired`].
pub fn measure(raw: &SceneFile, file: &str, n: usize, repeats: usize) -> Result<ScalePoint> {
    let scene = Scene::from_raw(refined(raw, n)?, file, "scale")?;
    let start = Instant::now();
    let sim = scene.simulation()?;
    let setup_s = start.elapsed().as_secs_f64();
    let condensation = sim.condensation();
    let factor = condensation.factor();
    let (ordering, contact_dofs, factor_nnz, contact_columns_nnz) = (
        factor.ordering(),
        condensation.contact_dofs(),
        factor.nnz(),
        condensation.contact_columns_nnz(),
    );
    let steps = scene.steps();
    let late = steps.min(10);
    let (batches, blocks) = blocks(sim, steps, late, repeats, setup_s < 1.0)?;
    let pair = paired(&batches, &blocks, steps, late);
    let pooled = blocks
        .iter()
        .fold(BlockTimes::default(), |a, b| BlockTimes {
            runs: a.runs + b.runs,
            total: a.total + b.total,
            late: a.late + b.late,
            free_increment: a.free_increment + b.free_increment,
            lcp: a.lcp + b.lcp,
            recovery: a.recovery + b.recovery,
        });
    let [step_s, late_step_s] = pooled.mean_steps(steps, late);
    let per_step = |d: Duration| pooled.per_step(d, steps);
    Ok(ScalePoint {
        n,
        dofs: scene.model.n_dofs(),
        contact_dofs,
        ordering: crate::ordering::name(ordering).into(),
        factor_nnz,
        contact_columns_nnz,
        setup_s,
        solve_s: pair.solve_s,
        steps,
        blocks: blocks.len(),
        runs: pooled.runs,
        step_s,
        late_step_s,
        free_increment_s: per_step(pooled.free_increment),
        lcp_s: per_step(pooled.lcp),
        recovery_s: per_step(pooled.recovery),
        ratio: median(&pair.ratios),
        late_ratio: median(&pair.late_ratios),
        ratio_range: range(&pair.ratios),
        late_ratio_range: range(&pair.late_ratios),
    })
}
