//! Benchmarks of the shipped scenes: whole runs (no file output) and their parts.

use criterion::{criterion_group, criterion_main, Criterion};
use pqcontact::run::simulate;
use pqcontact::scene::Scene;
use pqcontact::time::{Simulation, StepTimes};
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

fn load(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{name}.toml"));
    Scene::load(&path).expect("shipped scene")
}

fn new_simulation(s: &Scene) -> Simulation {
    s.simulation().expect("builds")
}

fn bars(c: &mut Criterion) {
    for name in ["bar_impact", "bar_impact_dissimilar"] {
        let scene = load(name);
        c.bench_function(&format!("{name}/run (80 steps)"), |b| {
            b.iter(|| {
                let (summary, err) = simulate(black_box(&scene), |_, _| Ok(()));
                assert!(err.is_none());
                black_box(summary)
            })
        });
    }
    let scene = load("bar_impact");
    c.bench_function("bar_impact/setup (assemble, factor, condense)", |b| {
        b.iter(|| black_box(new_simulation(black_box(&scene))))
    });
    c.bench_function("bar_impact/step (closed contact)", |b| {
        b.iter_batched_ref(
            || new_simulation(&scene),
            |sim| black_box(sim.step().expect("step")),
            criterion::BatchSize::SmallInput,
        )
    });
}

fn h_structure(c: &mut Criterion) {
    let scene = load("h_structure_4hz");
    c.bench_function("h_structure_4hz/setup (assemble, factor, condense)", |b| {
        b.iter(|| black_box(new_simulation(black_box(&scene))))
    });
    c.bench_function("h_structure_4hz/1000 steps", |b| {
        b.iter_batched_ref(
            || new_simulation(&scene),
            |sim| {
                for _ in 0..1000 {
                    black_box(sim.step().expect("step"));
                }
            },
            criterion::BatchSize::LargeInput,
        )
    });
    c.bench_function("h_structure_4hz/modes (5)", |b| {
        b.iter(|| {
            black_box(pqcontact::analysis::modal::model_modes(&scene.model, 5).expect("modes"))
        })
    });
}

/// Modal analysis at scale: a fixed-free chain of 10^5 springs and masses, 10 modes.
fn modal_scale(c: &mut Criterion) {
    use faer::sparse::{SparseColMat, Triplet};
    let n = 100_000;
    let (mut k, mut m) = (Vec::new(), Vec::new());
    for i in 0..n {
        k.push(Triplet::new(i, i, if i + 1 < n { 2.0 } else { 1.0 }));
        if i + 1 < n {
            k.push(Triplet::new(i, i + 1, -1.0));
            k.push(Triplet::new(i + 1, i, -1.0));
        }
        m.push(Triplet::new(i, i, if i + 1 < n { 1.0 } else { 0.5 }));
    }
    let k = SparseColMat::try_new_from_triplets(n, n, &k).unwrap();
    let m = SparseColMat::try_new_from_triplets(n, n, &m).unwrap();
    let settings = pqcontact::linalg::shift_invert::ModalSettings {
        count: 10,
        ..Default::default()
    };
    let mut group = c.benchmark_group("modal");
    group.sample_size(10);
    group.bench_function("chain of 1e5 dofs (10 modes)", |b| {
        b.iter(|| {
            black_box(
                pqcontact::linalg::shift_invert::lowest_modes(k.as_ref(), m.as_ref(), &settings)
                    .unwrap(),
            )
        })
    });
    group.finish();
}

/// Mean time per step over the 10 steps after the first `skip` of a copy of `sim`,
/// `iters` times over: of the whole step, or of the part `part` of [`StepTimes`].
/// The skipped steps run untimed in the same copy, so the timed ones find the
/// caches and the allocator as a run leaves them.
fn per_step(
    sim: &Simulation,
    skip: usize,
    iters: u64,
    part: Option<fn(&StepTimes) -> Duration>,
) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        let mut s = sim.clone();
        for _ in 0..skip {
            s.step().expect("step");
        }
        let before = s.times();
        let start = Instant::now();
        for _ in 0..10 {
            black_box(s.step().expect("step"));
        }
        total += match part {
            None => start.elapsed(),
            Some(part) => part(&s.times()) - part(&before),
        };
    }
    total / 10
}

/// The punch at growing meshes (10x10 up to 224x224 Q4, about 10^5 dofs): set-up,
/// one forward/back substitution with the factor of K0bar (cache-hot, and after
/// flushing the caches), the mean of steps 1-10
/// and 51-60 (of 60) and of their parts (free increment, LCP, recovery; the contact
/// rows of the punch never change, so no operator is rebuilt), and one build of the
/// contact operator.
fn punch_scale(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/punch_friction.toml");
    let text = std::fs::read_to_string(path).expect("shipped scene");
    let mut group = c.benchmark_group("punch_scale");
    group.sample_size(10);
    for n in [10usize, 40, 100, 224] {
        let t = text
            .replace("nx = 10\n", &format!("nx = {n}\n"))
            .replace("ny = 10\n", &format!("ny = {n}\n"))
            .replace("vtk_every = 6", "plot = false");
        let scene = Scene::from_toml(&t, "punch", "punch").expect("scene");
        let dofs = scene.model.n_dofs();
        let sim = new_simulation(&scene);
        let name = |part: &str| format!("{n}x{n} ({dofs} dofs)/{part}");
        group.bench_function(name("setup"), |b| {
            b.iter(|| black_box(new_simulation(black_box(&scene))))
        });
        let factor = sim.condensation().factor();
        let rhs = vec![1.0; factor.n()];
        group.bench_function(name("one solve"), |b| {
            b.iter(|| {
                let mut x = black_box(&rhs).clone();
                factor.solve_in_place(&mut x);
                black_box(x)
            })
        });
        // the same solve after 64 MB of other data have passed through the caches
        let mut flush = vec![0u8; 64 << 20];
        group.bench_function(name("one solve, cold cache"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for k in 0..iters {
                    flush.iter_mut().for_each(|x| *x = x.wrapping_add(k as u8));
                    black_box(&flush);
                    let mut x = black_box(&rhs).clone();
                    let start = Instant::now();
                    factor.solve_in_place(&mut x);
                    total += start.elapsed();
                    black_box(x);
                }
                total
            })
        });
        // the first steps (few contacts closed) and the last ones (60% of the top)
        for (steps, skip) in [("1-10", 0), ("51-60", 50)] {
            group.bench_function(name(&format!("step {steps}")), |b| {
                b.iter_custom(|iters| per_step(&sim, skip, iters, None))
            });
            group.bench_function(name(&format!("free increment {steps}")), |b| {
                b.iter_custom(|iters| per_step(&sim, skip, iters, Some(|t| t.free_increment)))
            });
            group.bench_function(name(&format!("LCP {steps}")), |b| {
                b.iter_custom(|iters| per_step(&sim, skip, iters, Some(|t| t.lcp)))
            });
            group.bench_function(name(&format!("recovery {steps}")), |b| {
                b.iter_custom(|iters| per_step(&sim, skip, iters, Some(|t| t.recovery)))
            });
        }
        // a whole run, as `pqcontact run` steps it: 60 steps in sequence, setup not timed
        group.bench_function(name("step, whole run"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let mut s = new_simulation(&scene);
                    let start = Instant::now();
                    for _ in 0..scene.steps() {
                        black_box(s.step().expect("step"));
                    }
                    total += start.elapsed() / scene.steps() as u32;
                }
                total
            })
        });
        let op = sim.operator();
        let (a, g) = op.law();
        group.bench_function(name("operator build"), |b| {
            b.iter(|| {
                let rows = op.rows().to_vec();
                black_box(
                    sim.condensation()
                        .operator(rows, a.to_owned(), g.to_owned()),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bars, h_structure, modal_scale, punch_scale);
criterion_main!(benches);
