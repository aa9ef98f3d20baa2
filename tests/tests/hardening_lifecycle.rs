//! Lifecycle and concurrency of both packaged FMUs through dlopen: 10 000 instantiate/free
//! cycles and 1 000 FMU-state get/free cycles with no memory growth, eight instances stepped
//! from eight threads equal to sequential runs, and a valgrind run of a short co-simulation.

use std::process::Command;

use fmi2_sys::*;
use integration_tests::raw::{Raw, fmu_dir, load};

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

/// 2 s of an open-loop drive of one FMU; returns every Real output at every step, as bits.
fn drive(fmu: &std::sync::Arc<harness::fmu::Fmu>, input: &str, scale: f64) -> Vec<u64> {
    let mut raw = Raw::new(fmu);
    raw.initialise();
    let mut trace = Vec::new();
    for k in 0..200 {
        let t = k as f64 * 0.01;
        assert_eq!(
            raw.set_real(input, scale * (2.0 * std::f64::consts::PI * 0.5 * t).sin()),
            fmi2OK
        );
        assert_eq!(raw.step(0.01), fmi2OK);
        trace.extend(raw.real_outputs().into_iter().map(|(_, v)| v.to_bits()));
    }
    trace
}

#[test]
fn eight_threads_give_the_same_results_as_sequential_runs() {
    for (name, input, scale) in [
        ("ehra_plant", "pump_speed_cmd", 200.0),
        ("ehra_controller", "theta_meas", 1.0),
    ] {
        let fmu = load(name);
        let sequential = drive(&fmu, input, scale);
        let concurrent: Vec<Vec<u64>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..8).map(|_| s.spawn(|| drive(&fmu, input, scale))).collect();
            handles.into_iter().map(|h| h.join().expect("thread")).collect()
        });
        for (i, trace) in concurrent.iter().enumerate() {
            assert!(
                trace == &sequential,
                "{name}: thread {i} differs from the sequential run"
            );
        }
    }
}

#[test]
fn valgrind_reports_no_errors_or_leaks_in_a_short_cosimulation() {
    let valgrind = Command::new("valgrind").arg("--version").output();
    assert!(
        valgrind.as_ref().is_ok_and(|o| o.status.success()),
        "valgrind is missing: `cargo xtask test` installs it (apt-get install valgrind)"
    );
    let out = Command::new("valgrind")
        .args([
            "--error-exitcode=1",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite,indirect",
            "--show-leak-kinds=definite,indirect",
            "--quiet",
        ])
        .arg(env!("CARGO_BIN_EXE_short_cosim"))
        .arg(fmu_dir())
        .output()
        .expect("run valgrind");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "valgrind found problems:\n{stdout}\n{stderr}"
    );
    assert!(stdout.contains("short co-simulation ok"), "{stdout}\n{stderr}");
}
