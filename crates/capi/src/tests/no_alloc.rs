//! Zero heap allocations in the per-tick calls of the C API: `hfic_controller_step` and the
//! simulator's `sense`, `apply`, `record`, `integrate` (and the getters a loop calls:
//! `diagnostics`, `get_tuning`, `time`), counted by a global allocator on the test thread as in
//! the workspace's `tests/no_alloc.rs`, for each kind of measurement (true force, observer
//! τ_ext, F/T tool force).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use super::*;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(Cell::get)
}

#[test]
fn the_counter_counts() {
    assert!(allocations(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
}

#[test]
fn per_tick_calls_do_not_allocate() {
    for (case, law) in
        [("sim1_circle", "proposed"), ("exp1_eight", "proposed"), ("exp2_arc", "proposed + PI (eq. 20)")]
    {
        let (text, path) = scenario_text(case, 3.0);
        let s = scenario_from(&text, &path);
        let ctrl = controller(s, law);
        let mut sim = std::ptr::null_mut();
        unsafe {
            ok(hfic_simulator_create(s, ctrl, &mut sim));
            let n = hfic_simulator_nv(sim);
            let mut buf = Buffers::new(n);
            let (mut diag, mut tuning) = (HficDiagnostics::default(), HficTuning::default());
            let mut tick = |buf: &mut Buffers| {
                buf.sense_and_step(sim, ctrl);
                ok(hfic_controller_diagnostics(ctrl, &mut diag));
                ok(hfic_controller_get_tuning(ctrl, &mut tuning));
                ok(hfic_simulator_apply(sim, buf.tau.as_ptr(), n));
                ok(hfic_simulator_record(sim, ctrl));
                ok(hfic_simulator_integrate(sim));
                assert!(hfic_simulator_time(sim).is_finite());
            };
            // one tick before counting (nothing is lazily allocated, but the rule of the workspace test)
            tick(&mut buf);
            let count = allocations(|| {
                for _ in 0..200 {
                    tick(&mut buf);
                }
            });
            assert_eq!(count, 0, "{case}/{law}: {count} allocations in 200 ticks through the C API");
            // set_tuning too (a supervisor retunes between ticks)
            let count = allocations(|| ok(hfic_controller_set_tuning(ctrl, &tuning)));
            assert_eq!(count, 0, "{case}/{law}: set_tuning allocated {count} times");
            assert_eq!(hfic_simulator_log_len(sim), 201);
            hfic_simulator_destroy(sim);
            hfic_controller_destroy(ctrl);
            hfic_scenario_destroy(s);
        }
    }
}
