//! The sweeps run their simulations concurrently (src/parallel.rs): the results must
//! be the serial run's bit for bit, whatever the number of threads.

use pqcontact::error::Error;
use pqcontact::scene::SceneFile;
use pqcontact_verification::convergence::run_levels;
use pqcontact_verification::methods::{self, Method, BARS};
use pqcontact_verification::observe::Observation;
use pqcontact_verification::{parallel, punch, stability};

fn scene(name: &str) -> (SceneFile, String) {
    let path = format!("{}/../scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let raw = SceneFile::parse(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
    (raw, path)
}

/// `f` on a pool of `threads` threads.
fn on<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        assert_eq!(rayon::current_num_threads(), threads);
        f()
    })
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Everything an observation holds but its wall time, as bits: the level, the sample
/// times, the histories, the open/close decisions, the switches and the penetration.
type Fingerprint = (u64, Vec<u64>, Vec<Vec<u64>>, Vec<u32>, usize, u64);

fn fingerprint(levels: &[(f64, Observation)]) -> Vec<Fingerprint> {
    levels
        .iter()
        .map(|(v, o)| {
            (
                v.to_bits(),
                bits(&o.times),
                o.histories.iter().map(|h| bits(h)).collect(),
                o.decisions.clone(),
                o.switches,
                o.max_penetration.to_bits(),
            )
        })
        .collect()
}

/// The frictional punch's dt sweep (five levels, dt 1e-3 to 6.25e-5) on 1 thread
/// and on 4: every sample of both histories, every open/close decision, the
/// switches and the penetration identical; so is the Richardson study built on them.
#[test]
fn convergence_sweep_is_the_serial_one() {
    let (raw, file) = scene("punch_friction");
    let sweep = || {
        run_levels(
            &raw,
            &file,
            punch::SAMPLE,
            &punch::DTS,
            punch::with_dt,
            &punch::probe,
        )
        .unwrap()
    };
    let serial = on(1, sweep);
    let parallel = on(4, sweep);
    assert_eq!(serial.len(), punch::DTS.len());
    assert!(serial.iter().all(|(_, o)| o.histories[0].len() > 20));
    assert_eq!(fingerprint(&serial), fingerprint(&parallel));
    let study = |levels| {
        pqcontact_verification::convergence::against_richardson("dt", &punch::QUANTITIES, levels)
    };
    let (a, b) = (study(&serial), study(&parallel));
    for (qa, qb) in a.quantities.iter().zip(&b.quantities) {
        assert_eq!(qa.richardson_order.to_bits(), qb.richardson_order.to_bits());
        assert_eq!(bits(&qa.max_error), bits(&qb.max_error));
        assert_eq!(bits(&qa.rms_error), bits(&qb.rms_error));
    }
}

/// A stability map row of the bars (PQP, plain Newmark, seven Courant numbers) on 1
/// thread and on 4: the same outcomes, energies and penetrations to the bit (serde's
/// shortest round-trip decimal of an f64 names its bits).
#[test]
fn stability_map_is_the_serial_one() {
    let (raw, file) = scene(BARS.scene);
    let courant = methods::courant_step(&raw, &file, &BARS).unwrap();
    let e_ref = stability::reference_energy(&raw, &file, &BARS).unwrap();
    let map = || {
        let m = stability::map(&raw, &file, &BARS, Method::PqpPlain, courant, e_ref);
        serde_json::to_string(&m).unwrap()
    };
    let serial = on(1, map);
    assert!(serial.contains("\"outcome\":\"stable\""), "{serial}");
    assert_eq!(serial, on(4, map));
}

/// The error of a concurrent sweep is the one the serial loop would meet first (the
/// lowest item that fails), not the first to finish.
#[test]
fn first_error_in_item_order() {
    let items: Vec<usize> = (0..64).collect();
    let fail = |&i: &usize| {
        if i % 7 == 3 {
            Err(Error::Model(format!("item {i}")))
        } else {
            Ok(i * i)
        }
    };
    for threads in [1, 4] {
        let e = on(threads, || parallel::try_map(&items, fail)).unwrap_err();
        assert_eq!(e.to_string(), Error::Model("item 3".into()).to_string());
    }
    let ok = on(4, || parallel::try_map(&items[..3], fail)).unwrap();
    assert_eq!(ok, vec![0, 1, 4]);
}

/// Longest-first scheduling ([`parallel::map_longest_first`]) only changes when each
/// item starts: on 1 and on 4 threads, with costs that put the items in reverse, in
/// a scrambled order and all equal, every item is run exactly once and the results
/// are in item order, those of the plain [`parallel::map`].
#[test]
fn longest_first_keeps_the_item_order() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let items: Vec<usize> = (0..97).collect();
    let plain = on(4, || parallel::map(&items, |&i| i * i + 1));
    let costs: [fn(&usize) -> f64; 3] = [|&i| i as f64, |&i| ((i * 37) % 97) as f64, |_| 1.0];
    for threads in [1, 4] {
        for cost in costs {
            let runs: Vec<AtomicUsize> = items.iter().map(|_| AtomicUsize::new(0)).collect();
            let out = on(threads, || {
                parallel::map_longest_first(
                    &items,
                    cost,
                    |i| format!("item {i}"),
                    |&i| {
                        runs[i].fetch_add(1, Ordering::Relaxed);
                        i * i + 1
                    },
                )
            });
            assert_eq!(out, plain);
            assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 1));
        }
    }
}

/// On one thread the items start in decreasing cost, ties in item order.
#[test]
fn longest_first_starts_the_longest() {
    let items = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];
    let started = std::sync::Mutex::new(Vec::new());
    on(1, || {
        parallel::map_longest_first(
            &items,
            |&c| c,
            |c| c.to_string(),
            |&c| started.lock().unwrap().push(c),
        )
    });
    assert_eq!(
        started.into_inner().unwrap(),
        [9.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0, 1.0]
    );
}
