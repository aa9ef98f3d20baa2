//! Bench command: the distribution of the step time of each packaged FMU (FMI 2.0 `.so`, dlopen),
//! over 10⁶ steps, pinned to one core, for its worst case.
//!
//!     cargo xtask package --platform linux64
//!     cargo run --release -p integration-tests --bin step_worst_case -- [--steps N] [--core C]
//!
//! For each control law (1 PID, 2 SMC, 3 SMC + EHGO, 4 HOSMC + EHGO) it runs N steps (default
//! 10⁶) of the paper's closed loop S1 (sine 0.1 Hz, 10 ms; a new 20 s run every 2000 steps,
//! reset and initialisation not timed) and times each call on its own:
//! - the controller's sample: `fmi2GetReal` of the plant's `theta_meas`, `fmi2SetReal`,
//!   `fmi2GetReal(pump_speed_cmd)`, `fmi2DoStep` (one histogram per law);
//! - the plant's 10 ms `fmi2DoStep` (one histogram over the four laws' loops: 4·N steps).
//!
//! Before it starts, the process pins itself to core C (default: the last one) with
//! `sched_setaffinity`. The times go into HDR histograms (3 significant digits, 1 ns to 10 s); it
//! prints p50, p99, p99.99 and max, and the machine's load average before and after, since a
//! non-real-time kernel's other work shows up in the tail.

use std::time::Instant;

use hdrhistogram::Histogram;
use integration_tests::step_loop::Loop;

fn histogram() -> Histogram<u64> {
    Histogram::new_with_bounds(1, 10_000_000_000, 3).expect("valid histogram bounds")
}

/// Pins the calling thread (the whole, single-threaded process) to `core`.
fn pin(core: usize) -> Result<(), String> {
    // SAFETY: a zeroed cpu_set_t is the empty set; CPU_SET writes inside it for core < CPU_SETSIZE
    // (checked), and sched_setaffinity reads `size_of::<cpu_set_t>()` bytes of it.
    unsafe {
        if core >= libc::CPU_SETSIZE as usize {
            return Err(format!("core {core} is beyond CPU_SETSIZE"));
        }
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_SET(core, &mut set);
        if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(format!(
                "sched_setaffinity to core {core}: {}",
                std::io::Error::last_os_error()
            ));
        }
    }
    Ok(())
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .unwrap_or_default()
        .split_whitespace()
        .take(3)
        .collect::<Vec<_>>()
        .join(" ")
}

fn row(what: &str, h: &Histogram<u64>) {
    let us = |ns: u64| ns as f64 / 1e3;
    println!(
        "| {what} | {} | {:.2} | {:.2} | {:.2} | {:.1} |",
        h.len(),
        us(h.value_at_quantile(0.5)),
        us(h.value_at_quantile(0.99)),
        us(h.value_at_quantile(0.9999)),
        us(h.max())
    );
}

fn main() {
    let mut steps: u64 = 1_000_000;
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let mut core = cores - 1;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| -> u64 {
            args.next()
                .and_then(|v| v.parse().ok())
                .unwrap_or_else(|| fail(&format!("{name} needs a whole number")))
        };
        match a.as_str() {
            "--steps" => steps = value("--steps").max(1),
            "--core" => core = value("--core") as usize,
            other => fail(&format!(
                "unknown argument {other:?} (usage: step_worst_case [--steps N] [--core C])"
            )),
        }
    }
    if let Err(e) = pin(core) {
        fail(&e);
    }
    let before = load_average();
    let mut plant = histogram();
    let mut controllers = Vec::new();
    for (law, name) in [(1, "PID"), (2, "SMC"), (3, "SMC + EHGO"), (4, "HOSMC + EHGO")] {
        let mut lp = Loop::new(law);
        let mut controller = histogram();
        for _ in 0..steps {
            lp.restart_if_done();
            let t0 = Instant::now();
            let u = std::hint::black_box(lp.controller_sample());
            let t1 = Instant::now();
            lp.plant_input(u);
            let t2 = Instant::now();
            lp.plant_step();
            let t3 = Instant::now();
            controller.saturating_record((t1 - t0).as_nanos() as u64);
            plant.saturating_record((t3 - t2).as_nanos() as u64);
            lp.k += 1;
        }
        controllers.push((name, controller));
    }
    println!(
        "{steps} steps per law, pinned to core {core} of {cores}; load average {before} before, {} after",
        load_average()
    );
    println!("| call | calls | p50 µs | p99 µs | p99.99 µs | max µs |");
    println!("|---|---|---|---|---|---|");
    row("plant fmi2DoStep (10 ms)", &plant);
    for (name, h) in &controllers {
        row(&format!("controller sample, {name}"), h);
    }
}

fn fail(message: &str) -> ! {
    eprintln!("step_worst_case: {message}");
    std::process::exit(2);
}
