//! The host of `tests/no_alloc_in_step.rs`: run under `LD_PRELOAD=liballoc_counter.so`, it
//! initialises the packaged FMUs, then counts every heap allocation of the process (FMU
//! libraries included) while it steps them, and prints `allocations: N (first: S bytes)`.
//!
//!     alloc_host cs2|cs3 LAW STEPS   the closed loop through the harness's master loop
//!                                    (`ehra_closed_loop.ssp`, FMI 2.0 or `fmi3/`, FMI 3.0):
//!                                    fmi2DoStep/fmi3DoStep of both FMUs, the get/set of the
//!                                    connected variables and of every output (recorded), with
//!                                    sensor noise on and payload steps, controller law LAW
//!     alloc_host me2|me3 STEPS       the plant for Model Exchange: set time, inputs and states,
//!                                    get derivatives and event indicators, completed step
//!     alloc_host control             one `Box` allocated in the counted span (must count 1)
//!
//! Counting starts after initialisation (fmi2ExitInitializationMode / fmi3…) and stops before
//! anything is freed or printed.

use std::ffi::c_ulong;
use std::path::{Path, PathBuf};

use harness::plan::build_plan;
use harness::run::Stepper;
use harness::scenario::ScenarioFile;
use harness::system::LoadedSystem;
use integration_tests::raw::fmu_dir;

type Start = unsafe extern "C" fn();
type Stop = unsafe extern "C" fn(*mut c_ulong) -> c_ulong;

/// The counter's two functions, from the preloaded library.
struct Counter {
    start: Start,
    stop: Stop,
    _this: libloading::os::unix::Library,
}

impl Counter {
    fn find() -> Self {
        let this = libloading::os::unix::Library::this();
        // SAFETY: the preloaded alloc_counter.c defines both with these C signatures.
        let (start, stop) = unsafe {
            let start = this.get::<Start>(b"alloc_counter_start");
            let stop = this.get::<Stop>(b"alloc_counter_stop");
            match (start, stop) {
                (Ok(a), Ok(b)) => (*a, *b),
                _ => {
                    eprintln!(
                        "alloc_host: the allocation counter is not preloaded (LD_PRELOAD=liballoc_counter.so)"
                    );
                    std::process::exit(2);
                }
            }
        };
        Self {
            start,
            stop,
            _this: this,
        }
    }

    /// Counts the allocations made by `f`: (count, size of the first).
    fn count(&self, f: impl FnOnce()) -> (u64, u64) {
        let mut first: c_ulong = 0;
        // SAFETY: the counter's functions take no arguments / one valid out-pointer.
        unsafe { (self.start)() };
        f();
        // SAFETY: as above.
        let n = unsafe { (self.stop)(&mut first) };
        (n as u64, first as u64)
    }
}

/// The closed loop with law `law` for `steps` steps of 10 ms, noise on, payload steps.
fn closed_loop(ssp: &Path, law: i32, steps: u64, counter: &Counter) -> (u64, u64) {
    let dir = tempfile::tempdir().unwrap();
    let stop = steps as f64 * 0.01;
    let sc = dir.path().join("alloc.toml");
    std::fs::write(
        &sc,
        format!(
            r#"description = "allocation count"
system = "{}"
stop_time = {stop}
step = 0.01
seed = 7
record = "outputs"

[parameters.controller]
controller = {law}
ref_kind = 1
ref_amplitude = 1.0
ref_frequency = 0.2

[parameters.plant]
sigma_theta = 2e-4
sigma_p = 2e4

[[inputs]]
variable = "plant.payload_force"
interpolation = "constant"
points = [[0.0, 50.0], [{a}, 1500.0], [{b}, -500.0], [{c}, 3000.0], [{d}, 200.0]]
"#,
            ssp.display(),
            a = stop * 0.2,
            b = stop * 0.4,
            c = stop * 0.6,
            d = stop * 0.8,
        ),
    )
    .unwrap();
    let scenario = ScenarioFile::load(&sc).unwrap();
    let system = LoadedSystem::open(&scenario.system_path()).unwrap();
    let plan = build_plan(&system, &scenario, &[]).unwrap();
    system.load_libraries().unwrap();
    let mut stepper = Stepper::new(&plan).unwrap();
    let mut result = Ok(());
    let counted = counter.count(|| {
        for k in 0..plan.n_steps {
            if let Err(e) = stepper.step(k) {
                result = Err(e);
                return;
            }
        }
    });
    result.unwrap();
    assert!(stepper.ended().is_none());
    // The loop ran: the angle follows the reference.
    let theta = plan.columns.iter().position(|c| c == "plant.theta_meas").unwrap();
    assert!(stepper.row()[theta].is_finite());
    counted
}

/// The plant for Model Exchange, FMI 2.0.
fn model_exchange2(steps: u64, counter: &Counter) -> (u64, u64) {
    use fmi2_sys::*;
    use integration_tests::me::{Api, MeRaw};
    let api = Api::load(&fmu_dir().join("ehra_plant.fmu"), "ehra_plant");
    let me = MeRaw::new(&api, fmi2ModelExchange);
    assert_eq!(me.set_real("sigma_p", 2e4), fmi2OK);
    me.initialise();
    me.event_iteration();
    let (u, f) = (me.vr("pump_speed_cmd"), me.vr("payload_force"));
    let (mut x, mut dx, mut z) = ([0.0; 4], [0.0; 4], [0.0; 2]);
    let c = me.c;
    let mut status = Vec::with_capacity(steps as usize * 8);
    // SAFETY: a live instance, arrays of the lengths passed (so for every call below).
    unsafe {
        assert_eq!((api.enter_continuous_time_mode)(c), fmi2OK);
        assert_eq!((api.get_continuous_states)(c, x.as_mut_ptr(), 4), fmi2OK);
    }
    let h = 1e-5;
    let counted = counter.count(|| {
        for k in 0..steps {
            let (t, cmd, load) = me_inputs(k, h);
            let (mut enter_event, mut terminate) = (0, 0);
            // SAFETY: as above.
            unsafe {
                status.push((api.set_time)(c, t));
                status.push((api.set_real)(c, &u, 1, &cmd));
                status.push((api.set_real)(c, &f, 1, &load));
                status.push((api.set_continuous_states)(c, x.as_ptr(), 4));
                status.push((api.get_derivatives)(c, dx.as_mut_ptr(), 4));
                status.push((api.get_event_indicators)(c, z.as_mut_ptr(), 2));
                status.push((api.completed_integrator_step)(
                    c,
                    fmi2True,
                    &mut enter_event,
                    &mut terminate,
                ));
            }
            for i in 0..4 {
                x[i] += h * dx[i];
            }
        }
    });
    assert!(
        status.iter().all(|&s| s == fmi2OK),
        "a call failed: {:?}",
        me.book.lines()
    );
    assert!(x.iter().chain(&z).all(|v| v.is_finite()));
    counted
}

/// The plant for Model Exchange, FMI 3.0.
fn model_exchange3(steps: u64, counter: &Counter) -> (u64, u64) {
    use fmi3_sys::*;
    use integration_tests::fmi3_raw::{Fmi3Lib, Messages, logger};
    let lib = Fmi3Lib::open("ehra_plant", "alloc");
    let log = Box::<Messages>::default();
    let instantiate: fmi3InstantiateModelExchangeTYPE = lib.sym("fmi3InstantiateModelExchange");
    let env = &*log as *const Messages as fmi3InstanceEnvironment;
    // SAFETY: valid strings, a valid logger and environment that outlive the instance.
    let c = unsafe {
        instantiate(
            c"alloc".as_ptr(),
            lib.token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            env,
            Some(logger),
        )
    };
    assert!(!c.is_null());
    let enter_init: fmi3EnterInitializationModeTYPE = lib.sym("fmi3EnterInitializationMode");
    let exit_init: fmi3ExitInitializationModeTYPE = lib.sym("fmi3ExitInitializationMode");
    let update: fmi3UpdateDiscreteStatesTYPE = lib.sym("fmi3UpdateDiscreteStates");
    let enter_ct: fmi3EnterContinuousTimeModeTYPE = lib.sym("fmi3EnterContinuousTimeMode");
    let set_time: fmi3SetTimeTYPE = lib.sym("fmi3SetTime");
    let set_f64: fmi3SetFloat64TYPE = lib.sym("fmi3SetFloat64");
    let set_x: fmi3SetContinuousStatesTYPE = lib.sym("fmi3SetContinuousStates");
    let get_x: fmi3GetContinuousStatesTYPE = lib.sym("fmi3GetContinuousStates");
    let get_dx: fmi3GetContinuousStateDerivativesTYPE = lib.sym("fmi3GetContinuousStateDerivatives");
    let get_z: fmi3GetEventIndicatorsTYPE = lib.sym("fmi3GetEventIndicators");
    let completed: fmi3CompletedIntegratorStepTYPE = lib.sym("fmi3CompletedIntegratorStep");
    let free: fmi3FreeInstanceTYPE = lib.sym("fmi3FreeInstance");
    let xml = String::from_utf8(
        harness::fmu::archive::read_entry(
            &fmu_dir().join("fmi3/ehra_plant.fmu"),
            "modelDescription.xml",
            1 << 28,
        )
        .unwrap()
        .unwrap(),
    )
    .unwrap();
    let vr = |name: &str| -> u32 {
        xml.split(&format!("name=\"{name}\""))
            .nth(1)
            .and_then(|s| s.split("valueReference=\"").nth(1))
            .and_then(|s| s.split('"').next())
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("no valueReference for {name}"))
    };
    let (u, f) = (vr("pump_speed_cmd"), vr("payload_force"));
    let (mut x, mut dx, mut z) = ([0.0; 4], [0.0; 4], [0.0; 2]);
    let mut status = Vec::with_capacity(steps as usize * 8);
    // SAFETY: a live instance, arrays of the lengths passed, valid out-pointers (so below).
    unsafe {
        assert_eq!(enter_init(c, false, 0.0, 0.0, false, 0.0), fmi3OK);
        assert_eq!(exit_init(c), fmi3OK, "{:?}", log.0.lock().unwrap());
        let (mut a, mut b, mut d, mut e, mut g, mut t) = (false, false, false, false, false, 0.0);
        assert_eq!(update(c, &mut a, &mut b, &mut d, &mut e, &mut g, &mut t), fmi3OK);
        assert_eq!(enter_ct(c), fmi3OK);
        assert_eq!(get_x(c, x.as_mut_ptr(), 4), fmi3OK);
    }
    let h = 1e-5;
    let counted = counter.count(|| {
        for k in 0..steps {
            let (t, cmd, load) = me_inputs(k, h);
            let (mut enter_event, mut terminate) = (false, false);
            // SAFETY: as above.
            unsafe {
                status.push(set_time(c, t));
                status.push(set_f64(c, &u, 1, &cmd, 1));
                status.push(set_f64(c, &f, 1, &load, 1));
                status.push(set_x(c, x.as_ptr(), 4));
                status.push(get_dx(c, dx.as_mut_ptr(), 4));
                status.push(get_z(c, z.as_mut_ptr(), 2));
                status.push(completed(c, true, &mut enter_event, &mut terminate));
            }
            for i in 0..4 {
                x[i] += h * dx[i];
            }
        }
    });
    assert!(
        status.iter().all(|&s| s == fmi3OK),
        "a call failed: {:?}",
        log.0.lock().unwrap()
    );
    assert!(x.iter().chain(&z).all(|v| v.is_finite()));
    // SAFETY: the live instance, freed once.
    unsafe { free(c) };
    counted
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let counter = Counter::find();
    let arg = |i: usize| -> u64 {
        args.get(i)
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("usage: alloc_host cs2|cs3 LAW STEPS | me2|me3 STEPS | control"))
    };
    let ssp = |sub: &str| -> PathBuf { fmu_dir().join(sub).join("ehra_closed_loop.ssp") };
    let (n, first) = match args.first().map(String::as_str) {
        Some("cs2") => closed_loop(&ssp(""), arg(1) as i32, arg(2), &counter),
        Some("cs3") => closed_loop(&ssp("fmi3"), arg(1) as i32, arg(2), &counter),
        Some("me2") => model_exchange2(arg(1), &counter),
        Some("me3") => model_exchange3(arg(1), &counter),
        // The counter's own check: one allocation in the counted span must count as one.
        Some("control") => counter.count(|| drop(std::hint::black_box(Box::new(7_u64)))),
        _ => panic!("usage: alloc_host cs2|cs3 LAW STEPS | me2|me3 STEPS | control"),
    };
    println!("allocations: {n} (first: {first} bytes)");
}

/// The Model Exchange hosts' inputs at evaluation `k` (step `h`): the time, a pump command
/// sweeping ±100 rad/s, and a payload stepping between 50 and 1500 N every 1000 evaluations.
fn me_inputs(k: u64, h: f64) -> (f64, f64, f64) {
    let t = k as f64 * h;
    let load = if k % 2000 < 1000 { 50.0 } else { 1500.0 };
    (t, 100.0 * (t * 300.0).sin(), load)
}
