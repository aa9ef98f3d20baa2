//! Cost of the FMUs' own work through the C ABI of the packaged `.so` (dlopen), on the paper's
//! closed loop S1 (sine 0.1 Hz, 50 N, 10 ms), so that the plant's solver sees realistic valve
//! activity:
//! - `plant_do_step`: one 10 ms `fmi2DoStep` of the plant at default accuracy;
//! - `controller_update/<law>`: one controller sample: `fmi2SetReal(theta_meas)`,
//!   `fmi2GetReal(pump_speed_cmd)` and `fmi2DoStep(Ts)`.
//!
//! Besides criterion's estimates (means over batches) it prints the median of individually
//! timed calls over whole 20 s runs, which is the figure the targets are stated in.
//! Run: `cargo xtask package && cargo bench -p integration-tests --bench fmu_step`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use integration_tests::step_loop::{Loop, STEPS};

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn per_call_medians() {
    let mut lp = Loop::new(4);
    let mut plant = Vec::with_capacity(5 * STEPS);
    for _ in 0..5 * STEPS {
        lp.restart_if_done();
        let u = lp.controller_sample();
        lp.plant_input(u);
        let t0 = Instant::now();
        lp.plant_step();
        plant.push(t0.elapsed());
        lp.k += 1;
    }
    let p90 = {
        let mut v = plant.clone();
        v.sort();
        v[v.len() * 9 / 10]
    };
    println!(
        "plant fmi2DoStep (10 ms, defaults, S1 loop): median {:?}, p90 {p90:?}",
        median(plant)
    );
    for (law, name) in [(1, "pid"), (2, "smc"), (3, "smc_ehgo"), (4, "hosmc_ehgo")] {
        let mut lp = Loop::new(law);
        let mut samples = Vec::with_capacity(5 * STEPS);
        for _ in 0..5 * STEPS {
            lp.restart_if_done();
            let t0 = Instant::now();
            let u = lp.controller_sample();
            samples.push(t0.elapsed());
            lp.plant_input(u);
            lp.plant_step();
            lp.k += 1;
        }
        println!(
            "controller update {name} (set y, get u, doStep): median {:?}",
            median(samples)
        );
    }
}

fn benches(c: &mut Criterion) {
    per_call_medians();
    c.bench_function("plant_do_step", |b| {
        let mut lp = Loop::new(4);
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                lp.restart_if_done();
                let u = lp.controller_sample();
                lp.plant_input(u);
                let t0 = Instant::now();
                lp.plant_step();
                total += t0.elapsed();
                lp.k += 1;
            }
            total
        })
    });
    let mut group = c.benchmark_group("controller_update");
    for (law, name) in [(1, "pid"), (2, "smc"), (3, "smc_ehgo"), (4, "hosmc_ehgo")] {
        group.bench_function(name, |b| {
            let mut lp = Loop::new(law);
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    lp.restart_if_done();
                    let t0 = Instant::now();
                    let u = black_box(lp.controller_sample());
                    total += t0.elapsed();
                    lp.plant_input(u);
                    lp.plant_step();
                    lp.k += 1;
                }
                total
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = fmu_step;
    config = Criterion::default().sample_size(30).measurement_time(Duration::from_secs(3));
    targets = benches
}
criterion_main!(fmu_step);
