//! 10 000 instantiate/free cycles and 1 000 FMU-state get/free cycles of both packaged FMUs
//! (through dlopen) with no memory growth. Alone in its test binary because it reads the memory
//! of the whole process: a concurrent test would make the measurement meaningless.
//!
//! Two measures: the bytes glibc's malloc has handed out and not had back (`mallinfo2`: every
//! arena's in-use chunks plus mmapped blocks; the FMUs' Rust code allocates through the same
//! malloc, being `cdylib`s on the system allocator), which must not grow by even one smallest
//! chunk per cycle, and the resident set, which may grow only by what the allocator keeps for
//! itself.

use fmi2_sys::*;
use integration_tests::raw::{Raw, load};

/// glibc's `struct mallinfo2` (malloc.h, glibc ≥ 2.33).
#[repr(C)]
#[derive(Default)]
struct MallInfo2 {
    arena: usize,
    ordblks: usize,
    smblks: usize,
    hblks: usize,
    hblkhd: usize,
    usmblks: usize,
    fsmblks: usize,
    uordblks: usize,
    fordblks: usize,
    keepcost: usize,
}

unsafe extern "C" {
    fn mallinfo2() -> MallInfo2;
}

/// Bytes malloc has handed out and not had back: in-use chunks of every arena (`uordblks`, the
/// chunks in thread caches included) plus mmapped blocks (`hblkhd`).
fn heap_in_use() -> usize {
    // SAFETY: mallinfo2 takes no argument and returns a plain struct by value; glibc's
    // implementation locks each arena while it sums it.
    let m = unsafe { mallinfo2() };
    m.uordblks + m.hblkhd
}

fn signed(bytes: usize) -> i64 {
    i64::try_from(bytes).expect("a heap size fits in i64")
}

/// The smallest chunk glibc's malloc hands out on x86-64 (and aarch64): 32 bytes (a 24-byte
/// payload and its size word, 16-byte aligned). One leaked allocation per cycle, however
/// small, grows the heap in use by at least this much per cycle.
const MIN_CHUNK: usize = 32;

/// glibc's default M_TRIM_THRESHOLD: free memory at the top of the heap up to 128 KiB is kept,
/// not returned to the kernel, so the resident set may stay this much above what is in use.
/// One page more for the page granularity of the resident set.
const ALLOCATOR_KEEPS: usize = 128 * 1024 + 4096;

/// Resident set size of this process in bytes (Linux).
fn rss_bytes() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: usize = statm
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse().ok())
        .expect("rss field");
    pages * 4096
}

#[test]
fn instantiate_free_and_state_cycles_do_not_grow_memory() {
    for name in ["ehra_plant", "ehra_controller"] {
        let fmu = load(name);
        // Warm up allocator pools, then measure.
        for _ in 0..500 {
            let raw = Raw::new(&fmu);
            raw.initialise();
        }
        let before = rss_bytes();
        let heap_before = heap_in_use();
        for _ in 0..10_000 {
            let raw = Raw::new(&fmu);
            raw.initialise();
        }
        let after_instances = rss_bytes();
        let heap_after_instances = heap_in_use();
        let raw = Raw::new(&fmu);
        raw.initialise();
        let lib = fmu.library();
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        for _ in 0..100 {
            // SAFETY: live instance; the state is freed right after.
            unsafe {
                assert_eq!((lib.get_fmu_state)(raw.c, &mut state), fmi2OK);
                assert_eq!((lib.free_fmu_state)(raw.c, &mut state), fmi2OK);
            }
        }
        let before_states = rss_bytes();
        let heap_before_states = heap_in_use();
        for _ in 0..1_000 {
            // SAFETY: live instance; the state is freed right after and set to NULL by the FMU.
            unsafe {
                assert_eq!((lib.get_fmu_state)(raw.c, &mut state), fmi2OK);
                assert_eq!((lib.free_fmu_state)(raw.c, &mut state), fmi2OK);
            }
            assert!(state.is_null());
        }
        let after_states = rss_bytes();
        let heap_after_states = heap_in_use();
        let grow_instances = after_instances.saturating_sub(before);
        let grow_states = after_states.saturating_sub(before_states);
        let heap_instances = signed(heap_after_instances) - signed(heap_before);
        let heap_states = signed(heap_after_states) - signed(heap_before_states);
        println!(
            "{name}: heap in use {heap_instances:+} B and RSS {grow_instances:+} B over 10000 \
             instances; heap {heap_states:+} B and RSS {grow_states:+} B over 1000 states"
        );
        // Not one leaked chunk per cycle: a leak of the smallest allocation in every cycle
        // would be 10 000 x 32 B = 320 000 B here.
        assert!(
            heap_instances < signed(10_000 * MIN_CHUNK) / 10,
            "{name}: the heap in use grew by {heap_instances} B over 10 000 cycles"
        );
        assert!(
            heap_states < signed(1_000 * MIN_CHUNK) / 10,
            "{name}: the heap in use grew by {heap_states} B over 1 000 state cycles"
        );
        // The resident set: what the allocator keeps past that (its trim threshold, a page).
        assert!(
            grow_instances <= ALLOCATOR_KEEPS,
            "{name}: RSS grew by {grow_instances} B over 10 000 cycles"
        );
        assert!(
            grow_states <= ALLOCATOR_KEEPS,
            "{name}: RSS grew by {grow_states} B over 1 000 state cycles"
        );
    }
}
