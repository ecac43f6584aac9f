//! Heap allocations of a PQP Newmark time step in the steady state, counted by this
//! binary's global allocator (its own test binary: the allocator is process-wide).
//! The count is per thread, so the tests of this binary may run side by side; a step
//! runs on its caller's thread (the substitutions are sequential, `Par::Seq`, and the
//! small dense LCP work spawns nothing).
//!
//! What a step may allocate (docs/method.md section 4.7: a step is one forward and one
//! back substitution plus the LCP): the contact records of the [`StepReport`] it
//! returns (one vector, when the model has contacts), and what the contact LCP
//! allocates (`src/contact/step_lcp.rs`, `src/lcp`), which these tests count
//! separately. Everything else, the effective load, delta_hat and the rigid
//! surfaces' increments, the free increment and its workspace, s_free, the LCP's
//! solution lambda and p, the recovery, the update, K u, the work terms, the frames
//! and the rigid surfaces' placements, writes into the vectors of the step before.

use pqcontact::{Scene, Simulation};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    ALLOCATIONS.with(|n| n.set(n.get() + 1));
}

// SAFETY: every call is forwarded to the system allocator unchanged; the counter is
// a const-initialised thread local, which allocates nothing itself.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc(layout)
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc_zeroed(layout)
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        System.realloc(ptr, layout, new_size)
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations (and reallocations) made on this thread by `f`.
fn allocations<R>(f: impl FnOnce() -> R) -> (usize, R) {
    let before = ALLOCATIONS.with(Cell::get);
    let out = f();
    (ALLOCATIONS.with(Cell::get) - before, out)
}

/// The allocations of each step of `sim` after its first `warm_up` steps, until
/// `steps` in all, and the contact operators built during those steps.
fn per_step(sim: &mut Simulation, warm_up: usize, steps: usize) -> (Vec<usize>, usize) {
    for _ in 0..warm_up {
        sim.step().expect("step");
    }
    let builds = sim.operator_builds();
    let counts = (warm_up..steps)
        .map(|_| allocations(|| sim.step().expect("step")).0)
        .collect();
    (counts, sim.operator_builds() - builds)
}

const PUNCH: &str = include_str!("../scenes/punch_friction.toml");

/// The friction punch, its block meshed by n x n elements, without output files.
fn punch(n: usize) -> Scene {
    let text = PUNCH
        .replace("nx = 10\n", &format!("nx = {n}\n"))
        .replace("ny = 10\n", &format!("ny = {n}\n"))
        .replace("vtk_every = 6", "plot = false");
    Scene::from_toml(&text, "punch_friction.toml", "punch").expect("scene")
}

/// Without contacts a step allocates nothing at all once its vectors exist: the
/// block of the punch scene (lumped mass, undamped) without the punch, under a sine
/// load on its top corner node, at 10 x 10 Q4 (a simplicial factor) and 100 x 100
/// (supernodal: the workspace of faer's supernodal solve is kept by the factor).
#[test]
fn a_contact_free_step_allocates_nothing() {
    let surface = PUNCH.find("[[rigid_surfaces]]").expect("surface table");
    for (n, supernodal) in [(10, false), (100, true)] {
        let text = format!(
            "{}[[loads]]\nnode = \"body.{}\"\ncomponent = \"y\"\nforce = {{ kind = \"sine\", amplitude = 1.0, frequency = 50.0 }}\n\n[output]\nplot = false\n",
            &PUNCH[..surface],
            (n + 1) * (n + 1) - 1,
        )
        .replace("nx = 10\n", &format!("nx = {n}\n"))
        .replace("ny = 10\n", &format!("ny = {n}\n"));
        let scene = Scene::from_toml(&text, "block.toml", "block").expect("scene");
        let mut sim = scene.simulation().expect("simulation");
        assert_eq!(sim.condensation().factor().is_supernodal(), supernodal);
        let (counts, _) = per_step(&mut sim, 2, 20);
        assert!(counts.iter().all(|&n| n == 0), "{n} x {n}: {counts:?}");
        // the load did move the block: the steps did their work
        let v = sim.state().v.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(v > 0.0);
    }
}

/// With contacts, a steady step of the friction punch (10 x 10, the rows of B
/// unchanged, steps 40 to 60) allocates the report's contact records (one vector)
/// and what the contact LCP allocates, nothing else: [`LCP_ALLOCATIONS`].
#[test]
fn a_steady_contact_step_allocates_only_in_the_lcp() {
    let mut sim = punch(10).simulation().expect("simulation");
    let (counts, builds) = per_step(&mut sim, 40, 60);
    assert_eq!(builds, 0, "the rows of B changed: not a steady stretch");
    assert!(
        counts.iter().all(|&n| n <= 1 + LCP_ALLOCATIONS),
        "{counts:?}"
    );
}

/// The most the contact LCP (`ContactLcp::solve` with its block principal pivoting,
/// Lemke, `PrincipalInverse` and faer's small dense products inside it) allocates in
/// one of those steps. At e4698b3 the steps allocated 22 to 102 times and callgrind
/// attributed every allocation of a step to those but the report's vector of records
/// (`ContactSet::all_records`); the safeguarded exchanges with a carried M_JJ^-1
/// (merge 48004c1) allocated 25 to 110 times a step, and with s_C, q_C, the start
/// basis, p_C's products and the basic point's in kept vectors 16 to 68 (04ba9af).
/// The passes' slots, contact flags, C's rows and multipliers, lambda_C and p_C, the
/// exchanges' next basis, the accepted z and w (handed back to the basis factor),
/// a fresh M_JJ^-1 (faer's LU and inverse in kept matrices and stack) and, when the
/// contact set changes, the restricted operators' and the basis factor's vectors are
/// now kept too, and the variables leaving and entering J: 3 a step in 17 of the 20
/// (the records, and lambda and p of the `ContactSolution` the step consumes), and
/// 20, 29 and 45 in the three steps whose exchanges move M_JJ^-1 by the block
/// bordering formulas (one: faer's products allocate their results) or whose contact
/// set changes (two: W_CC^-1's update in `PrincipalInverse` allocates its blocks).
/// With the column of W_CC^-1 G_C^T kept that forms M_C when the contact set changes,
/// and the block updates' sums and differences formed in place, those three take 19,
/// 26 and 43 (the other 17 still 3). With lambda and p written into a
/// `ContactSolution` the solver keeps (`ContactLcp::solve`), the 17 take 1 (the
/// records: nothing in the LCP) and the three 17, 24 and 41.
const LCP_ALLOCATIONS: usize = 40;
