//! The FMI 3.0 slave ([`harness::fmu::Instance3`]) on the packaged FMI 3.0 pair
//! (`target/fmu/fmi3/`, built by `cargo xtask package`):
//! - the closed loop through the FMI 3.0 `.ssp` writes the same CSV, byte for byte, as through the
//!   FMI 2.0 one (S1 with HOSMC + EHGO, and a payload step);
//! - calls out of order are refused without reaching the FMU; an fmi3Error is judged as such
//!   and what follows is refused;
//! - FMU states round-trip (get, set, serialise);
//! - what the master does not do (clocks, arrays, Scheduled Execution only)
//!   is refused by name, on copies of the FMI 3.0 controller with an edited modelDescription.xml.

mod common;

use std::path::{Path, PathBuf};

use harness::fmu::{Failure, Fmu, Instance3, Slave, Status, StepOutcome};
use harness::plan::{Override, build_plan};
use harness::scenario::ScenarioFile;
use harness::system::LoadedSystem;

fn fmi3_dir() -> PathBuf {
    common::fmu_dir().join("fmi3")
}

/// Run `body` (a scenario without its `system` line) on `ssp` with `controller`, return the CSV.
fn run_csv(dir: &Path, tag: &str, ssp: &Path, body: &str, controller: i32) -> Vec<u8> {
    let sc_path = common::write_scenario(dir, &format!("{tag}.toml"), ssp, body);
    let sc = ScenarioFile::load(&sc_path).unwrap();
    let system = LoadedSystem::open(&sc.system_path()).unwrap();
    let ov: Override = format!("controller.controller={controller}").parse().unwrap();
    let plan = build_plan(&system, &sc, &[ov]).unwrap();
    system.load_libraries().unwrap();
    let out = dir.join(format!("{tag}.csv"));
    let report = harness::run::execute(&plan, &out, false).unwrap();
    assert!(report.error.is_none(), "{tag}: {:?}", report.error);
    std::fs::read(&out).unwrap()
}

/// The paper's closed loop through the FMI 3.0 pair is bit-identical to the FMI 2.0 pair's, for
/// S1 with HOSMC + EHGO (as `scenarios/S1.toml` sets it) and for a payload step (0 → 1000 N at
/// 0.5 s, a scenario of this test). Seen failing with the FMI 3.0 slave's set_reals flipping the
/// last bit of every value it passes (one ulp).
#[test]
fn the_fmi3_pair_gives_the_fmi2_pairs_csv_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let fmi2 = common::fmu_dir().join("ehra_closed_loop.ssp");
    let fmi3 = fmi3_dir().join("ehra_closed_loop.ssp");
    assert!(
        fmi3.is_file(),
        "{} is missing: run `cargo xtask package`",
        fmi3.display()
    );
    let s1 =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/S1.toml")).unwrap();
    let s1_body: String = s1
        .lines()
        .filter(|l| !l.starts_with("system") && !l.starts_with("description"))
        .collect::<Vec<_>>()
        .join("\n");
    let step_body = "start_time = 0.0\nstop_time = 2.0\nstep = 0.01\nseed = 3\nrecord = \"outputs\"\n\
        [parameters.controller]\ntiming = 1\ns2_estimator = 1\nref_kind = 2\nref_amplitude = 0.5\n\
        [[inputs]]\nvariable = \"plant.payload_force\"\ninterpolation = \"constant\"\n\
        points = [[0.0, 0.0], [0.5, 1000.0]]\n";
    for (tag, body) in [("s1", s1_body.as_str()), ("payload_step", step_body)] {
        let a = run_csv(dir.path(), &format!("{tag}_fmi2"), &fmi2, body, 4);
        let b = run_csv(dir.path(), &format!("{tag}_fmi3"), &fmi3, body, 4);
        assert!(a.len() > 10_000, "{tag}: a short CSV ({} bytes)", a.len());
        assert!(
            a == b,
            "{tag}: the FMI 3.0 pair's CSV differs from the FMI 2.0 pair's"
        );
    }
}

fn controller() -> std::sync::Arc<Fmu> {
    Fmu::load(&fmi3_dir().join("ehra_controller.fmu")).unwrap()
}

fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.model_description().variable(name).unwrap().value_reference
}

fn refused_because(e: &harness::fmu::FmiCallError, why: &str) {
    match &e.failure {
        Failure::Refused(w) => assert!(w.contains(why), "{e}"),
        other => panic!("not refused but {other:?}: {e}"),
    }
}

/// Calls out of order are refused before the FMU sees them, naming the function and the state
/// (seen failing with the state check skipped for fmi3DoStep in Instance3::call: the step before
/// initialisation reached the FMU, which answered fmi3Error instead).
#[test]
fn calls_out_of_order_are_refused_without_reaching_the_fmu() {
    let fmu = controller();
    let y = vr(&fmu, "pump_speed_cmd");
    let mut c = Instance3::new(fmu.clone(), "c", false).unwrap();
    let e = c.do_step(0.0, 0.01).unwrap_err();
    assert_eq!(e.function, "fmi3DoStep");
    refused_because(&e, "illegal in state instantiated");
    let mut out = [0.0];
    refused_because(
        &c.get_reals(&[y], &mut out).unwrap_err(),
        "illegal in state instantiated",
    );
    refused_because(
        &c.exit_initialization_mode().unwrap_err(),
        "illegal in state instantiated",
    );
    c.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    c.enter_initialization_mode().unwrap();
    refused_because(
        &c.setup_experiment(None, 0.0, None).unwrap_err(),
        "initializationMode",
    );
    c.exit_initialization_mode().unwrap();
    assert_eq!(c.do_step(0.0, 0.01).unwrap(), StepOutcome::Done);
    assert_eq!(c.time(), 0.01);
    c.terminate().unwrap();
    let e = c.set_reals(&[vr(&fmu, "theta_meas")], &[0.1]).unwrap_err();
    assert_eq!(e.function, "fmi3SetFloat64");
    refused_because(&e, "illegal in state terminated");
    refused_because(&c.cancel_step().unwrap_err(), "no asynchronous step");
    // Reset brings it back to instantiated: it initialises and steps again.
    c.reset().unwrap();
    c.setup_experiment(None, 0.0, None).unwrap();
    c.enter_initialization_mode().unwrap();
    c.exit_initialization_mode().unwrap();
    assert_eq!(c.do_step(0.0, 0.01).unwrap(), StepOutcome::Done);
}

/// A non-finite input makes the controller answer fmi3Error: the error carries Status::Error and
/// the FMU's message, and the instance then refuses to step (seen failing with fmi3Error passed
/// like fmi3Warning by the call point).
#[test]
fn an_fmi3_error_is_judged_and_stops_the_instance() {
    let fmu = controller();
    let mut c = Instance3::new(fmu.clone(), "c", false).unwrap();
    c.setup_experiment(None, 0.0, None).unwrap();
    c.enter_initialization_mode().unwrap();
    c.exit_initialization_mode().unwrap();
    let e = c.set_reals(&[vr(&fmu, "theta_meas")], &[f64::NAN]).unwrap_err();
    assert_eq!((e.function, e.status()), ("fmi3SetFloat64", Some(Status::Error)));
    let text = e.to_string();
    assert!(
        text.contains("returned fmi3Error (FMU ehra_controller.fmu)"),
        "{text}"
    );
    assert!(e.last_message.is_some(), "{text}");
    refused_because(&c.do_step(0.0, 0.01).unwrap_err(), "illegal in state error");
}

/// fmi3GetFMUState / fmi3SetFMUState / serialisation: stepping again from a restored state gives
/// the same outputs (seen failing with set_state not calling the FMU: the outputs moved on).
#[test]
fn fmu_states_round_trip() {
    let fmu = controller();
    let (y, th) = (vr(&fmu, "pump_speed_cmd"), vr(&fmu, "theta_meas"));
    let mut c = Instance3::new(fmu.clone(), "c", false).unwrap();
    c.setup_experiment(None, 0.0, None).unwrap();
    c.enter_initialization_mode().unwrap();
    c.exit_initialization_mode().unwrap();
    let mut t = 0.0;
    let run = |c: &mut Instance3, n: usize, t: &mut f64| {
        let mut out = vec![];
        for k in 0..n {
            c.set_reals(&[th], &[0.01 * k as f64]).unwrap();
            c.do_step(*t, 0.01).unwrap();
            *t += 0.01;
            let mut u = [0.0];
            c.get_reals(&[y], &mut u).unwrap();
            out.push(u[0]);
        }
        out
    };
    run(&mut c, 5, &mut t);
    let mut st = Default::default();
    c.get_state(&mut st).unwrap();
    let bytes = c.serialize_state(&st).unwrap();
    assert!(!bytes.is_empty());
    let t0 = t;
    let first = run(&mut c, 5, &mut t);
    c.set_state(&st, t0).unwrap();
    t = t0;
    let again = run(&mut c, 5, &mut t);
    assert_eq!(first, again);
    let restored = c.deserialize_state(&bytes).unwrap();
    c.set_state(&restored, t0).unwrap();
    t = t0;
    assert_eq!(run(&mut c, 5, &mut t), first);
    c.free_state(st).unwrap();
    c.free_state(restored).unwrap();
}

/// `harness info` prints the FMI 3.0 facts and type names (seen failing before info knew FMI 3.0:
/// it printed "guid" and "Real").
#[test]
fn info_prints_the_fmi3_facts() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = fmi3_dir().join("ehra_controller.fmu");
    let run = common::harness(&["info", fmu.to_str().unwrap()], dir.path());
    let out = run.stdout();
    for needle in [
        "EHRA controller (FMI 3.0, modelIdentifier ehra_controller, instantiationToken {",
        "interfaces: CoSimulation (the harness imports CoSimulation)",
        "hasEventMode=false",
        "canSerializeFMUState=true",
    ] {
        assert!(out.contains(needle), "expected `{needle}` in:\n{out}");
    }
    let timing = out.lines().find(|l| l.starts_with("timing ")).unwrap();
    assert!(timing.contains(" Int32 "), "{timing}");
}

/// A copy of the FMI 3.0 controller with its modelDescription.xml edited by `edit`.
fn edited_controller(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let dst = dir.join(name);
    common::rewrite_fmu(&fmi3_dir().join("ehra_controller.fmu"), &dst, |entry, data| {
        Some(if entry == "modelDescription.xml" {
            edit(String::from_utf8(data).unwrap()).into_bytes()
        } else {
            data
        })
    });
    dst
}

/// What the master does not do is refused when the FMU is opened, naming the FMU file and the
/// feature, by the library and by `harness simulate` (seen failing with the refusal taken out of
/// Fmu::open: the Clock FMU loaded and simulated).
#[test]
fn clocks_arrays_scheduled_execution_and_execution_tools_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    type Edit = Box<dyn Fn(String) -> String>;
    let cases: [(&str, Edit, &str); 4] = [
        (
            "clock.fmu",
            Box::new(|md: String| {
                md.replace(
                    "  </ModelVariables>",
                    "    <Clock name=\"tick\" valueReference=\"9000\" causality=\"input\" intervalVariability=\"constant\" intervalDecimal=\"0.01\"/>\n  </ModelVariables>",
                )
            }),
            "Clock variables (tick)",
        ),
        (
            "clocked.fmu",
            Box::new(|md: String| {
                md.replace(
                    "name=\"theta_meas\" valueReference=\"1\"",
                    "name=\"theta_meas\" valueReference=\"1\" clocks=\"9000\"",
                )
            }),
            "clocked variables (attribute `clocks`: theta_meas)",
        ),
        (
            "array.fmu",
            Box::new(|md: String| {
                md.replace(
                    "  </ModelVariables>",
                    "    <Float64 name=\"gains\" valueReference=\"9001\" causality=\"parameter\" variability=\"fixed\" start=\"1 2\"><Dimension start=\"2\"/></Float64>\n  </ModelVariables>",
                )
            }),
            "array variables (<Dimension>: gains)",
        ),
        (
            "se_only.fmu",
            Box::new(|md: String| md.replace("<CoSimulation ", "<ScheduledExecution ")),
            "only Scheduled Execution",
        ),
    ];
    for (file, edit, feature) in cases {
        let fmu = edited_controller(dir.path(), file, edit);
        let e = match Fmu::open(&fmu) {
            Ok(_) => panic!("{file} was opened"),
            Err(e) => format!("{e:#}"),
        };
        assert!(e.contains(file) && e.contains(feature), "{file}: {e}");
        assert!(e.contains("refusing to load it"), "{e}");
    }
    // needsExecutionTool alone is not refused (pythonfmu sets it for the Python runtime its binary
    // finds itself; fmpy runs such FMUs): the edited controller opens.
    let tool = edited_controller(dir.path(), "tool.fmu", |md: String| {
        md.replacen("needsExecutionTool=\"false\"", "needsExecutionTool=\"true\"", 1)
    });
    if let Err(e) = Fmu::open(&tool) {
        panic!("an FMI 3.0 FMU with needsExecutionTool=\"true\" was refused: {e:#}");
    }
    let clock = dir.path().join("clock.fmu");
    let run = common::harness(&["simulate", clock.to_str().unwrap(), "-o", "x.csv"], dir.path());
    run.assert_stderr_has(
        "harness simulate on a Clock FMU",
        &["clock.fmu", "Clock variables (tick)"],
    );
    assert!(!dir.path().join("x.csv").exists());
}

/// fmi3DoStep's Discard (the plant's solver limited to one internal step per communication step,
/// which needs two) is a discarded step, not an error: the outcome carries lastSuccessfulTime,
/// fmi3DoStep is then refused, outputs and terminate still allowed (seen failing with Discard
/// judged as strictly as Error: do_step returned Err). `harness simulate` redoes such steps in
/// halves (five internal steps allowed), and its CSV is the FMI 2.0 plant's byte for byte.
#[test]
fn a_discarded_fmi3_step_is_an_outcome_and_simulate_redoes_it_as_for_fmi2() {
    let fmu = Fmu::load(&fmi3_dir().join("ehra_plant.fmu")).unwrap();
    let mut p = Instance3::new(fmu.clone(), "p", false).unwrap();
    p.set_integers(&[vr(&fmu, "solver_max_substeps")], &[1]).unwrap();
    p.setup_experiment(None, 0.0, None).unwrap();
    p.enter_initialization_mode().unwrap();
    p.exit_initialization_mode().unwrap();
    match p.do_step(0.0, 0.01).unwrap() {
        StepOutcome::Discarded { last_successful, .. } => {
            let t = last_successful.expect("the plant says where it stopped");
            assert!((0.0..0.01).contains(&t), "{t}");
        }
        other => panic!("not discarded: {other:?}"),
    }
    refused_because(&p.do_step(0.0, 0.01).unwrap_err(), "illegal in state stepFailed");
    let mut y = [0.0];
    p.get_reals(&[vr(&fmu, "theta")], &mut y).unwrap();
    p.terminate().unwrap();

    let dir = tempfile::tempdir().unwrap();
    let mut csvs = Vec::new();
    for (tag, path) in [
        ("fmi2", common::fmu_dir().join("ehra_plant.fmu")),
        ("fmi3", fmi3_dir().join("ehra_plant.fmu")),
    ] {
        let out = format!("{tag}.csv");
        let args = [
            "simulate",
            path.to_str().unwrap(),
            "-o",
            &out,
            "--stop-time",
            "0.05",
            "--step",
            "0.01",
            "--start",
            "solver_max_substeps=5",
            "--start",
            "pump_speed_cmd=100",
        ];
        let run = common::harness(&args, dir.path());
        assert_eq!(run.out.status.code(), Some(0), "{tag}: {}", run.stderr());
        // The steps were discarded and redone (the FMU's Discard messages), not taken whole.
        assert!(
            run.stderr().contains(&format!("{tag}Discard")),
            "{tag}: {}",
            run.stderr()
        );
        csvs.push(std::fs::read(dir.path().join(&out)).unwrap());
    }
    assert!(
        csvs[0].len() > 200 && csvs[0] == csvs[1],
        "the FMI 3.0 plant's CSV differs"
    );
}
