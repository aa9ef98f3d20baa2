//! Master overhead per communication step, beyond the FMUs' own work.
//!
//! Two loops drive the same packaged FMUs through the same loaded library over scenario S1
//! (HOSMC + EHGO) for 2000 steps of 10 ms, with nothing recorded:
//! - `direct`: the SPEC §4 sequence as hand-written raw C calls (3 gets, 3 sets, 1 get, 1 set,
//!   2 doSteps, status compared with fmi2OK) on instances of this crate's raw helper
//!   ([`integration_tests::raw::Raw`], given the plan's settings) — the least any master must do;
//! - `harness`: [`harness::run::Stepper`], i.e. the plan built from the SSP and the scenario, the
//!   dependency-ordered exchanges, the slot buffer and the status checks.
//!
//! - `harness_fmi3`: the same Stepper on the FMI 3.0 pair (`target/fmu/fmi3/ehra_closed_loop.ssp`,
//!   the same models behind the `fmi3` adapter, driven by the harness's FMI 3.0 slave).
//!
//! The difference of the `direct` and `harness` per-step times is the master's overhead (target
//! ≤ 0.3 µs); `harness_fmi3` − `harness` is what the FMI 3.0 path costs against the FMI 2.0 one
//! (both adapters and both slaves together).
//! Needs the packaged FMUs (`cargo xtask package`; `$EHRA_FMU_DIR` or `<repo>/target/fmu`).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use fmi2_sys::{fmi2OK, fmi2True};
use harness::fmu::Value;
use harness::plan::{Override, Plan, build_plan};
use harness::run::Stepper;
use harness::scenario::ScenarioFile;
use harness::system::LoadedSystem;
use integration_tests::fmu_dir::fmu_dir;
use integration_tests::raw::{Raw, RawFmu};

const STEPS: u64 = 2000;

fn load_plan(ssp: std::path::PathBuf) -> (LoadedSystem, tempfile::TempDir, Plan) {
    assert!(
        ssp.is_file(),
        "{} is missing: run `cargo xtask package` (or set EHRA_FMU_DIR)",
        ssp.display()
    );
    let tmp = tempfile::tempdir().unwrap();
    let sc_path = tmp.path().join("bench.toml");
    let text = format!(
        "system = \"{}\"\nstop_time = 20.0\nstep = 0.01\nseed = 1\nrecord = []\n\
         [[inputs]]\nvariable = \"plant.payload_force\"\npoints = [[0.0, 50.0]]\n",
        ssp.display()
    );
    std::fs::write(&sc_path, text).unwrap();
    let sc = ScenarioFile::load(&sc_path).unwrap();
    let system = LoadedSystem::load(&ssp).unwrap();
    let ov: Override = "controller.controller=4".parse().unwrap();
    let plan = build_plan(&system, &sc, &[ov]).unwrap();
    (system, tmp, plan)
}

/// Time `iters` communication steps, re-initialising (untimed, with `init`) every STEPS steps.
fn timed<S>(iters: u64, mut init: impl FnMut() -> S, mut run: impl FnMut(&mut S, u64)) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters;
    while left > 0 {
        let mut st = init();
        let n = left.min(STEPS);
        let t0 = Instant::now();
        for k in 0..n {
            run(&mut st, k);
        }
        total += t0.elapsed();
        left -= n;
    }
    total
}

/// Raw instances of the plan's FMUs, initialised with the plan's settings.
fn raw_instances(plan: &Plan, fmus: &[std::sync::Arc<RawFmu>]) -> Vec<Raw> {
    plan.instances
        .iter()
        .zip(fmus)
        .map(|(ip, fmu)| {
            let (mut reals, mut ints, mut bools) = (vec![], vec![], vec![]);
            for s in &ip.settings {
                match &s.value {
                    Value::Real(v) => reals.push((s.name.as_str(), *v)),
                    Value::Integer(v) => ints.push((s.name.as_str(), *v)),
                    Value::Boolean(v) => bools.push((s.name.as_str(), *v)),
                    other => panic!("{}: no {other:?} settings expected", s.name),
                }
            }
            let raw = Raw::new(fmu);
            raw.initialise_with(&reals, &ints, &bools);
            raw
        })
        .collect()
}

fn vr(plan: &Plan, instance: usize, name: &str) -> u32 {
    plan.instances[instance]
        .fmu
        .model_description()
        .variable(name)
        .unwrap()
        .value_reference
}

fn bench(c: &mut Criterion) {
    let (_system, _tmp, plan) = load_plan(fmu_dir().join("ehra_closed_loop.ssp"));
    let (_system3, _tmp3, plan3) = load_plan(fmu_dir().join("fmi3").join("ehra_closed_loop.ssp"));
    let plant_out = ["theta_meas", "p1_meas", "p2_meas"].map(|n| vr(&plan, 0, n));
    let ctrl_in = ["theta_meas", "p1_meas", "p2_meas"].map(|n| vr(&plan, 1, n));
    let ctrl_u = [vr(&plan, 1, "pump_speed_cmd")];
    let plant_u = [vr(&plan, 0, "pump_speed_cmd")];
    let payload = [vr(&plan, 0, "payload_force")];
    let h = plan.step;
    let fmus: Vec<_> = plan
        .instances
        .iter()
        .map(|ip| RawFmu::from_fmu(ip.fmu.clone()).unwrap())
        .collect();

    let mut g = c.benchmark_group("communication_step");
    g.bench_function("direct", |b| {
        b.iter_custom(|iters| {
            timed(
                iters,
                || raw_instances(&plan, &fmus),
                |raws, k| {
                    let (pl, pc) = (raws[0].lib(), raws[0].c);
                    let (cl, cc) = (raws[1].lib(), raws[1].c);
                    let t = k as f64 * h;
                    let mut y = [0.0; 3];
                    let mut u = [0.0];
                    // SAFETY: live, initialised instances of these libraries; buffers sized to the
                    // value-reference arrays.
                    unsafe {
                        let mut s = (pl.set_real)(pc, payload.as_ptr(), 1, [50.0].as_ptr());
                        s |= (pl.get_real)(pc, plant_out.as_ptr(), 3, y.as_mut_ptr());
                        s |= (cl.set_real)(cc, ctrl_in.as_ptr(), 3, y.as_ptr());
                        s |= (cl.get_real)(cc, ctrl_u.as_ptr(), 1, u.as_mut_ptr());
                        s |= (pl.set_real)(pc, plant_u.as_ptr(), 1, u.as_ptr());
                        s |= (pl.do_step)(pc, t, h, fmi2True);
                        s |= (cl.do_step)(cc, t, h, fmi2True);
                        assert_eq!(s, fmi2OK);
                    }
                    black_box(u);
                },
            )
        })
    });
    g.bench_function("harness", |b| {
        b.iter_custom(|iters| {
            timed(
                iters,
                || Stepper::new(&plan).unwrap(),
                |st, k| st.step(black_box(k)).unwrap(),
            )
        })
    });
    g.bench_function("harness_fmi3", |b| {
        b.iter_custom(|iters| {
            timed(
                iters,
                || Stepper::new(&plan3).unwrap(),
                |st, k| st.step(black_box(k)).unwrap(),
            )
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(5)).sample_size(30);
    targets = bench
}
criterion_main!(benches);
