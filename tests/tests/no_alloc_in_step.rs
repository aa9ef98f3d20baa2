//! After initialisation the packaged FMUs make no heap allocation in a step: counted from outside
//! by `alloc-counter/alloc_counter.c`, preloaded (`LD_PRELOAD`) under the host
//! `src/bin/alloc_host.rs`, which counts every malloc/calloc/realloc/memalign of the whole process
//! (the FMU libraries, the harness's master loop and the host) while it runs
//! - 10 000 closed-loop steps of 10 ms through the harness's master loop, with sensor noise on and
//!   payload steps, for each of the four control laws, FMI 2.0 and FMI 3.0: `fmi2DoStep` /
//!   `fmi3DoStep` of both FMUs and the get/set calls of the connected and recorded variables;
//! - 10 000 Model Exchange evaluations of the plant, FMI 2.0 and FMI 3.0: set time, inputs and
//!   states, get derivatives and event indicators, completed integrator step.
//!
//! Logging is off (the FMUs' logging calls are the documented exception). A control run checks
//! that the counter sees an allocation made inside the counted span, so a zero is not a counter
//! that counts nothing. Seen failing with a `Vec` allocated in the plant's step (see
//! docs/realtime.md).

use std::process::Command;

use child_timeout::CommandExt;
use integration_tests::raw::fmu_dir;

const STEPS: &str = "10000";

/// Runs the host under the counter; returns the number of allocations it counted.
fn allocations(args: &[&str]) -> u64 {
    let out = Command::new(env!("CARGO_BIN_EXE_alloc_host"))
        .args(args)
        .env("LD_PRELOAD", env!("ALLOC_COUNTER_SO"))
        .env("EHRA_FMU_DIR", fmu_dir())
        .timed_output()
        .expect("run alloc_host");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "alloc_host {args:?} failed:\n{stdout}\n{stderr}"
    );
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix("allocations: "))
        .unwrap_or_else(|| panic!("alloc_host {args:?} printed no count:\n{stdout}\n{stderr}"));
    line.split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("alloc_host {args:?}: unreadable count {line:?}"))
}

#[test]
fn the_counter_sees_an_allocation_in_the_counted_span() {
    assert_eq!(allocations(&["control"]), 1);
}

#[test]
fn closed_loop_steps_allocate_nothing_fmi2() {
    for law in ["1", "2", "3", "4"] {
        assert_eq!(
            allocations(&["cs2", law, STEPS]),
            0,
            "FMI 2.0 closed loop, law {law}: heap allocations in {STEPS} steps"
        );
    }
}

#[test]
fn closed_loop_steps_allocate_nothing_fmi3() {
    for law in ["1", "2", "3", "4"] {
        assert_eq!(
            allocations(&["cs3", law, STEPS]),
            0,
            "FMI 3.0 closed loop, law {law}: heap allocations in {STEPS} steps"
        );
    }
}

#[test]
fn model_exchange_evaluations_allocate_nothing() {
    for api in ["me2", "me3"] {
        assert_eq!(
            allocations(&[api, STEPS]),
            0,
            "{api}: heap allocations in {STEPS} Model Exchange evaluations"
        );
    }
}
