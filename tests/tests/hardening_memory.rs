//! 10 000 instantiate/free cycles and 1 000 FMU-state get/free cycles of both packaged FMUs
//! (through dlopen) with no memory growth. Alone in its test binary because it reads the RSS of
//! the whole process: a concurrent test would make the measurement meaningless.

use fmi2_sys::*;
use integration_tests::raw::{Raw, load};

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
        for _ in 0..10_000 {
            let raw = Raw::new(&fmu);
            raw.initialise();
        }
        let after_instances = rss_bytes();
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
        for _ in 0..1_000 {
            // SAFETY: live instance; the state is freed right after and set to NULL by the FMU.
            unsafe {
                assert_eq!((lib.get_fmu_state)(raw.c, &mut state), fmi2OK);
                assert_eq!((lib.free_fmu_state)(raw.c, &mut state), fmi2OK);
            }
            assert!(state.is_null());
        }
        let after_states = rss_bytes();
        let grow_instances = after_instances.saturating_sub(before);
        let grow_states = after_states.saturating_sub(before_states);
        println!(
            "{name}: RSS growth {grow_instances} B over 10000 instances, {grow_states} B over 1000 states"
        );
        // One leaked instance is several hundred bytes; 10 000 of them would be megabytes.
        assert!(
            grow_instances < 512 * 1024,
            "{name}: RSS grew by {grow_instances} B over 10 000 cycles"
        );
        assert!(
            grow_states < 256 * 1024,
            "{name}: RSS grew by {grow_states} B over 1 000 state cycles"
        );
    }
}
