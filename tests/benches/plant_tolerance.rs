//! Cost of one 10 ms plant step in process at two solver tolerances, in the same bench run (so
//! the comparison holds on a shared machine): the plant's shipped default and the one before the
//! work–precision study (issue 15 item 7: rel 1e-8, abs 1e-10 rad, 1e-8 rad/s, 0.1 Pa).
//!
//! The inputs are the paper's: S1 and S3 with HOSMC + EHGO and SMC + EHGO, recorded from the
//! in-process closed loop and replayed open loop (`integration_tests::work_precision`). Each
//! iteration steps a snapshot of the replay taken at a random communication point, so the figure
//! is the mean over the whole 20 s trajectory. Besides criterion's estimates it prints the mean
//! RHS evaluations per step.
//!
//! Also, in the same run, Dormand–Prince 8(5,3) (`solver = 8`) at the shipped tolerance and at
//! rel 1e-10 (where the work–precision study finds it about as accurate as the shipped
//! Dormand–Prince 5(4) at 1e-9): the CPU per closed-loop plant step.
//!
//! Run: `cargo bench -p integration-tests --bench plant_tolerance` (no FMU needed).

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use ehra_controller_model::ControllerKind;
use ehra_plant_model::{Plant, PlantParams};
use integration_tests::scenario_loop::ScenarioModels;
use integration_tests::work_precision::{replay, with_rel_tol, with_solver};

/// The relative tolerance of the defaults before the study (absolute ones scaled alike).
const PREVIOUS_REL_TOL: f64 = 1e-8;

/// Plants along the replay of `rec` with `params`, before each step, and the step's start time.
fn snapshots(params: &PlantParams, rec: &integration_tests::scenario_loop::InputRecord) -> Vec<(Plant, f64)> {
    let mut plant = Plant::new(params.clone(), rec.payload_force[0]).unwrap();
    let mut out = Vec::with_capacity(rec.len());
    for (k, (&u, &f)) in rec.pump_speed_cmd.iter().zip(&rec.payload_force).enumerate() {
        let t = k as f64 * rec.step;
        plant.set_pump_speed_cmd(u);
        plant.set_payload_force(f);
        out.push((plant.clone(), t));
        plant.step(t, rec.step).unwrap();
    }
    out
}

fn bench(c: &mut Criterion) {
    let shipped = PlantParams::default().solver_rel_tol;
    let mut group = c.benchmark_group("plant_step_10ms");
    for (scenario, kind) in [
        ("S1", ControllerKind::HosmcEhgo),
        ("S1", ControllerKind::SmcEhgo),
        ("S3", ControllerKind::HosmcEhgo),
        ("S3", ControllerKind::SmcEhgo),
    ] {
        let sc = ScenarioModels::load(scenario).unwrap();
        let base = sc.plant_params().clone();
        let rec = sc.record_inputs(kind, &base).unwrap();
        for (label, rel, solver) in [
            ("previous_1e-8", PREVIOUS_REL_TOL, base.solver),
            ("shipped", shipped, base.solver),
            ("solver8", shipped, 8),
            // the accuracy-matched candidate of the work–precision study
            ("solver8_1e-10", 1e-10, 8),
        ] {
            let params = with_solver(&with_rel_tol(&base, rel), solver);
            let r = replay(&params, &rec).unwrap();
            println!(
                "{scenario} {} {label} (rel {rel:e}): {:.1} RHS evaluations per step",
                kind.name(),
                r.per_step(r.rhs_evaluations)
            );
            let snaps = snapshots(&params, &rec);
            let mut i = 0usize;
            group.bench_function(format!("{scenario}_{}_{label}", kind.name()), |b| {
                b.iter_batched(
                    || {
                        // A fixed stride through the run (coprime with its 2000 steps).
                        i = (i + 761) % snaps.len();
                        snaps[i].clone()
                    },
                    |(mut plant, t)| {
                        plant.step(t, rec.step).unwrap();
                        black_box(plant)
                    },
                    BatchSize::SmallInput,
                )
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
