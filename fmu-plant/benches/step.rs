//! Cost of one 10 ms plant step in process (no FMI layer), at the default solver settings.
//!
//! The inputs come from a simple PD loop tracking a 1 rad, 0.1 Hz sine (SPEC S1-like), so the
//! states are representative of closed-loop use: valves mostly shut, occasional openings.
//! `cargo bench -p ehra-plant-model` prints the time per step over the whole 20 s trajectory,
//! and the RHS-evaluation statistics per step.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use ehra_plant_model::{Plant, PlantParams};

const TS: f64 = 0.01;

/// Snapshots (plant before the step, its input, its time) along a 20 s closed-loop run.
fn trajectory() -> Vec<(Plant, f64, f64)> {
    let mut plant = Plant::new(PlantParams::default(), 50.0).unwrap();
    let mut e_prev = 0.0;
    let mut out = Vec::new();
    for k in 0..2000u32 {
        let t = f64::from(k) * TS;
        let reference = (2.0 * std::f64::consts::PI * 0.1 * t).sin();
        let e = reference - plant.outputs().theta_meas;
        let u = 500.0 * e + 50.0 * (e - e_prev) / TS;
        e_prev = e;
        plant.set_pump_speed_cmd(u);
        out.push((plant.clone(), u, t));
        plant.step(t, TS).unwrap();
    }
    out
}

fn bench(c: &mut Criterion) {
    let snapshots = trajectory();
    let mut evals: Vec<u32> = snapshots
        .iter()
        .map(|(p, _, t)| {
            let mut p = p.clone();
            p.step(*t, TS).unwrap();
            p.solver_stats().rhs_evaluations
        })
        .collect();
    evals.sort_unstable();
    println!(
        "RHS evaluations per 10 ms step: median {}, 90th percentile {}, max {}",
        evals[evals.len() / 2],
        evals[evals.len() * 9 / 10],
        evals[evals.len() - 1]
    );
    let mut i = 0;
    c.bench_function("plant_step_10ms_closed_loop_average", |b| {
        b.iter_batched(
            || {
                i = (i + 1) % snapshots.len();
                snapshots[i].clone()
            },
            |(mut plant, _, t)| {
                plant.step(t, TS).unwrap();
                plant
            },
            BatchSize::SmallInput,
        )
    });
    // A step of median cost: valves shut, accuracy-limited steps.
    let median_index = (0..snapshots.len())
        .find(|&k| {
            let mut p = snapshots[k].0.clone();
            p.step(snapshots[k].2, TS).unwrap();
            p.solver_stats().rhs_evaluations == evals[evals.len() / 2] && k > 500
        })
        .unwrap_or(1000);
    let (plant, _, t) = snapshots[median_index].clone();
    c.bench_function("plant_step_10ms_median_state", |b| {
        b.iter_batched(
            || plant.clone(),
            |mut plant| {
                plant.step(t, TS).unwrap();
                plant
            },
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
