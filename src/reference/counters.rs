//! Counts of the tests the reference's BVH walks make, for `bench limit`'s achieved
//! rate: the walk is the shader's twin, so the reference's counts are the tests the GPU
//! makes for the same image. Counting is off unless [`counting`] runs; then every
//! thread's tests are added up.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

static ON: AtomicBool = AtomicBool::new(false);
static RAYS: AtomicU64 = AtomicU64::new(0);
static BOXES: AtomicU64 = AtomicU64::new(0);
static PRIMITIVES: AtomicU64 = AtomicU64::new(0);
/// One count at a time.
static COUNTING: Mutex<()> = Mutex::new(());

/// What the walks of one run tested.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TestCounts {
    /// Rays that walked the tree (closest hits and shadow rays).
    pub rays: u64,
    /// Ray-box tests (a node's box, the root's included).
    pub boxes: u64,
    /// Ray-primitive tests (triangles, spheres, shapes in the leaves).
    pub primitives: u64,
}

/// Runs `f` with counting on and returns what its walks tested.
pub fn counting<T>(f: impl FnOnce() -> T) -> (T, TestCounts) {
    let _one = COUNTING.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    for counter in [&RAYS, &BOXES, &PRIMITIVES] {
        counter.store(0, Ordering::Relaxed);
    }
    ON.store(true, Ordering::SeqCst);
    let out = f();
    ON.store(false, Ordering::SeqCst);
    let read = |c: &AtomicU64| c.load(Ordering::Relaxed);
    (out, TestCounts { rays: read(&RAYS), boxes: read(&BOXES), primitives: read(&PRIMITIVES) })
}

fn count(counter: &AtomicU64) {
    if ON.load(Ordering::Relaxed) {
        counter.fetch_add(1, Ordering::Relaxed);
    }
}

pub(super) fn ray() {
    count(&RAYS);
}

pub(super) fn box_test() {
    count(&BOXES);
    super::inspect_log::count_box();
}

pub(super) fn primitive_test() {
    count(&PRIMITIVES);
    super::inspect_log::count_primitive();
}
