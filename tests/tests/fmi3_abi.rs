//! The FMI 3.0 archives' binaries through their C ABI (dlopen of the packaged
//! `target/fmu/fmi3/*.fmu`, every call through `fmi3-sys` function types): the exports, the
//! instantiation refusals, the FMI 3.0 state machine's misuse cases (as the FMI 2.0 hardening
//! tests do them), `fmi3DoStep`'s outputs, the typed getters and setters, the FMU state, and the
//! plant's Model Exchange variables. Every refusal is checked for its status *and* for a message
//! that names what was wrong; the small oracle at the end predicts the status of a set of calls
//! in each state from the standard's state table, written here independently of `fmi3/src/state.rs`.

use std::ffi::CStr;
use std::ptr;
use std::sync::Mutex;

use fmi3_sys::*;
use integration_tests::fmi3_raw::Fmi3Lib as Lib;

fn open(identifier: &str) -> Lib {
    Lib::open(identifier, "abi")
}

/// What the FMU logged, collected through the instance environment.
#[derive(Default)]
struct Messages(Mutex<Vec<(fmi3Status, String)>>);

impl Messages {
    fn take(&self) -> Vec<(fmi3Status, String)> {
        std::mem::take(&mut self.0.lock().unwrap())
    }
    fn last_error(&self) -> String {
        let all = self.take();
        all.iter()
            .rev()
            .find(|(s, _)| *s >= fmi3Error)
            .map(|(_, m)| m.clone())
            .unwrap_or_else(|| panic!("no error was logged; messages: {all:?}"))
    }
}

unsafe extern "C" fn logger(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: `env` is the `Messages` the test passed at instantiation and keeps alive; the
    // message is a NUL-terminated string for the duration of the call.
    let (messages, text) = unsafe { (&*(env as *const Messages), CStr::from_ptr(message)) };
    messages
        .0
        .lock()
        .unwrap()
        .push((status, text.to_string_lossy().into_owned()));
}

/// One instance with typed calls.
struct Inst<'a> {
    lib: &'a Lib,
    c: fmi3Instance,
    log: Box<Messages>,
}

fn env(log: &Messages) -> fmi3InstanceEnvironment {
    ptr::from_ref(log).cast_mut().cast()
}

fn instantiate_cs(
    lib: &Lib,
    token: &CStr,
    event_mode_used: bool,
    early_return: bool,
) -> (fmi3Instance, Box<Messages>) {
    let log = Box::<Messages>::default();
    let f: fmi3InstantiateCoSimulationTYPE = lib.sym("fmi3InstantiateCoSimulation");
    // SAFETY: valid strings, a valid logger and environment.
    let c = unsafe {
        f(
            c"cs".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            event_mode_used,
            early_return,
            ptr::null(),
            0,
            env(&log),
            Some(logger),
            None,
        )
    };
    (c, log)
}

impl<'a> Inst<'a> {
    fn cs(lib: &'a Lib) -> Self {
        let (c, log) = instantiate_cs(lib, &lib.token, false, false);
        assert!(!c.is_null(), "{:?}", log.take());
        Self { lib, c, log }
    }
    fn me(lib: &'a Lib) -> Self {
        let log = Box::<Messages>::default();
        let f: fmi3InstantiateModelExchangeTYPE = lib.sym("fmi3InstantiateModelExchange");
        // SAFETY: valid strings, a valid logger and environment.
        let c = unsafe {
            f(
                c"me".as_ptr(),
                lib.token.as_ptr(),
                ptr::null(),
                false,
                false,
                env(&log),
                Some(logger),
            )
        };
        assert!(!c.is_null(), "{:?}", log.take());
        Self { lib, c, log }
    }
    fn call0(&self, name: &str) -> fmi3Status {
        let f: unsafe extern "C" fn(fmi3Instance) -> fmi3Status = self.lib.sym(name);
        // SAFETY: a live instance of this library.
        unsafe { f(self.c) }
    }
    fn init(&self, start: f64) -> fmi3Status {
        let f: fmi3EnterInitializationModeTYPE = self.lib.sym("fmi3EnterInitializationMode");
        // SAFETY: a live instance.
        unsafe { f(self.c, false, 0.0, start, false, 0.0) }
    }
    fn initialised(self) -> Self {
        assert_eq!(self.init(0.0), fmi3OK);
        assert_eq!(
            self.call0("fmi3ExitInitializationMode"),
            fmi3OK,
            "{:?}",
            self.log.take()
        );
        self
    }
    fn step(&self, t: f64, h: f64) -> (fmi3Status, bool, bool, bool, f64) {
        let f: fmi3DoStepTYPE = self.lib.sym("fmi3DoStep");
        let (mut e, mut term, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: a live instance and valid out-pointers.
        let s = unsafe { f(self.c, t, h, true, &mut e, &mut term, &mut early, &mut last) };
        (s, e, term, early, last)
    }
    fn get(&self, vrs: &[u32]) -> (fmi3Status, Vec<f64>) {
        let f: fmi3GetFloat64TYPE = self.lib.sym("fmi3GetFloat64");
        let mut v = vec![f64::NAN; vrs.len()];
        // SAFETY: a live instance, arrays of the given lengths.
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) };
        (s, v)
    }
    fn set(&self, vrs: &[u32], v: &[f64]) -> fmi3Status {
        let f: fmi3SetFloat64TYPE = self.lib.sym("fmi3SetFloat64");
        // SAFETY: a live instance, arrays of the given lengths.
        unsafe { f(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        let f: fmi3FreeInstanceTYPE = self.lib.sym("fmi3FreeInstance");
        // SAFETY: our instance, freed once.
        unsafe { f(self.c) }
    }
}

// Value references of the plant's table (fmu-plant/src/variables.rs).
const PUMP_SPEED_CMD: u32 = 1;
const THETA: u32 = 13;
const OMEGA: u32 = 14;
const EI_UPPER: u32 = 150;
const EI_LOWER: u32 = 151;

/// Seen to fail with fmi3GetClock left out of the export macro (the symbol lookup panics).
#[test]
fn each_binary_exports_every_fmi3_function_and_no_fmi2_function() {
    for id in ["ehra_plant", "ehra_controller"] {
        let lib = open(id);
        for f in SIGNATURES {
            // SAFETY: only the address is looked up.
            let result = unsafe { lib.lib.get::<*const ()>(f.name.as_bytes()) };
            assert!(result.is_ok(), "{id}: {} missing", f.name);
        }
        // SAFETY: as above.
        let result = unsafe { lib.lib.get::<*const ()>(b"fmi2DoStep") };
        assert!(result.is_err(), "{id} exports fmi2 functions");
        let v: fmi3GetVersionTYPE = lib.sym("fmi3GetVersion");
        // SAFETY: returns a static NUL-terminated string.
        assert_eq!(unsafe { CStr::from_ptr(v()) }, c"3.0");
    }
}

/// Seen to fail with the token check removed from `Instance::new` (the wrong token instantiated).
#[test]
fn instantiation_refuses_a_wrong_token_event_mode_scheduled_execution_and_me_of_a_cs_fmu() {
    let plant = open("ehra_plant");
    let (c, log) = instantiate_cs(&plant, c"{00000000-0000-0000-0000-000000000000}", false, false);
    assert!(c.is_null());
    assert!(log.last_error().contains("instantiationToken {00000000"));
    let (c, log) = instantiate_cs(&plant, &plant.token, true, false);
    assert!(c.is_null());
    assert!(log.last_error().contains("eventModeUsed"));
    let se: fmi3InstantiateScheduledExecutionTYPE = plant.sym("fmi3InstantiateScheduledExecution");
    let log = Messages::default();
    // SAFETY: valid strings and callbacks (NULL preemption callbacks are never called).
    let c = unsafe {
        se(
            c"se".as_ptr(),
            plant.token.as_ptr(),
            ptr::null(),
            false,
            false,
            env(&log),
            Some(logger),
            None,
            None,
            None,
        )
    };
    assert!(c.is_null());
    assert!(log.last_error().contains("does not support Scheduled Execution"));
    let controller = open("ehra_controller");
    let me: fmi3InstantiateModelExchangeTYPE = controller.sym("fmi3InstantiateModelExchange");
    let log = Messages::default();
    // SAFETY: valid strings and logger.
    let c = unsafe {
        me(
            c"me".as_ptr(),
            controller.token.as_ptr(),
            ptr::null(),
            false,
            false,
            env(&log),
            Some(logger),
        )
    };
    assert!(c.is_null());
    assert!(log.last_error().contains("Co-Simulation only"));
}

/// The FMI 2.0 hardening misuse cases, in FMI 3.0 terms. Seen to fail with `allowed::DO_STEP`
/// including Instantiated (the first DoStep returned OK).
#[test]
fn misuse_of_the_state_machine_is_refused_with_a_message_naming_the_call() {
    let plant = open("ehra_plant");
    let i = Inst::cs(&plant);
    assert_eq!(i.step(0.0, 0.01).0, fmi3Error);
    assert!(
        i.log
            .last_error()
            .contains("fmi3DoStep: illegal call sequence: not allowed in Instantiated")
    );
    // Error state: only reset/free (and getters) help.
    assert_eq!(i.call0("fmi3ExitInitializationMode"), fmi3Error);
    assert_eq!(i.call0("fmi3Reset"), fmi3OK);
    assert_eq!(i.call0("fmi3EnterConfigurationMode"), fmi3Error);
    assert!(i.log.last_error().contains("no structural parameters"));
    assert_eq!(i.call0("fmi3Reset"), fmi3OK);
    assert_eq!(i.call0("fmi3ExitConfigurationMode"), fmi3Error);
    assert!(i.log.last_error().contains("not allowed in Instantiated"));
    assert_eq!(i.call0("fmi3Reset"), fmi3OK);
    let i = i.initialised();
    // An output cannot be set; a wrong type names the value reference; counts must agree.
    assert_eq!(i.set(&[THETA], &[1.0]), fmi3Error);
    assert!(
        i.log
            .last_error()
            .contains("cannot set 'theta' now: it is an output")
    );
    assert_eq!(i.call0("fmi3Reset"), fmi3OK);
    let i = i.initialised();
    let f32get: fmi3GetFloat32TYPE = plant.sym("fmi3GetFloat32");
    let mut x = [0f32];
    // SAFETY: a live instance and arrays of length 1.
    let result = unsafe { f32get(i.c, [THETA].as_ptr(), 1, x.as_mut_ptr(), 1) };
    assert_eq!(result, fmi3Error);
    assert!(
        i.log
            .last_error()
            .contains("value reference 13 is 'theta', a Float64 variable, not Float32")
    );
    assert_eq!(i.call0("fmi3Reset"), fmi3OK);
    let i = i.initialised();
    let f: fmi3GetFloat64TYPE = plant.sym("fmi3GetFloat64");
    let mut v = [0.0; 1];
    // SAFETY: nValues (1) is what we pass for two value references: the array holds 1.
    let result = unsafe { f(i.c, [THETA, OMEGA].as_ptr(), 2, v.as_mut_ptr(), 1) };
    assert_eq!(result, fmi3Error);
    assert!(
        i.log
            .last_error()
            .contains("nValues = 1 for nValueReferences = 2")
    );
    assert_eq!(i.call0("fmi3Reset"), fmi3OK);
    let i = i.initialised();
    // A step from the wrong time, a non-positive step, a ME function on a CS instance.
    assert_eq!(i.step(0.5, 0.01).0, fmi3Error);
    assert!(
        i.log
            .last_error()
            .contains("currentCommunicationPoint 0.5 does not match")
    );
    assert_eq!(i.call0("fmi3Reset"), fmi3OK);
    let i = i.initialised();
    assert_eq!(i.step(0.0, -0.01).0, fmi3Error);
    assert!(i.log.last_error().contains("communicationStepSize -0.01"));
    assert_eq!(i.call0("fmi3Reset"), fmi3OK);
    let i = i.initialised();
    assert_eq!(i.call0("fmi3EnterContinuousTimeMode"), fmi3Error);
    assert!(
        i.log
            .last_error()
            .contains("a Model Exchange function, but this instance was instantiated for Co-Simulation")
    );
    assert_eq!(i.call0("fmi3Reset"), fmi3OK);
    let i = i.initialised();
    assert_eq!(i.call0("fmi3EnterEventMode"), fmi3Error);
    assert!(i.log.last_error().contains("hasEventMode=false"));
    // A NULL instance is refused without touching anything.
    let step: fmi3DoStepTYPE = plant.sym("fmi3DoStep");
    let (mut a, mut b, mut c, mut d) = (false, false, false, 0.0);
    // SAFETY: a NULL instance is what is tested; the out-pointers are valid.
    let result = unsafe { step(ptr::null_mut(), 0.0, 0.01, true, &mut a, &mut b, &mut c, &mut d) };
    assert_eq!(result, fmi3Error);
}

/// Seen to fail with `StepReport::last_successful_time` left at the start of the step.
#[test]
fn do_step_reports_its_outputs_and_outputs_follow_the_input() {
    let plant = open("ehra_plant");
    let i = Inst::cs(&plant).initialised();
    assert_eq!(i.set(&[PUMP_SPEED_CMD], &[100.0]), fmi3OK);
    let mut t = 0.0;
    for k in 0..50 {
        let (s, event, terminate, early, last) = i.step(t, 0.01);
        assert_eq!(
            (s, event, terminate, early),
            (fmi3OK, false, false, false),
            "step {k}"
        );
        t = (k + 1) as f64 * 0.01;
        assert_eq!(last, 0.0 + (k as f64) * 0.01 + 0.01);
    }
    let (s, v) = i.get(&[OMEGA, 0]);
    assert_eq!(s, fmi3OK);
    assert!(v[0] > 1.0, "the pump drove the shaft: omega = {}", v[0]);
    assert_eq!(v[1], t, "value reference 0 is the independent variable time");
    assert_eq!(i.call0("fmi3Terminate"), fmi3OK);
    assert_eq!(i.step(t, 0.01).0, fmi3Error);
}

/// Get/set/serialise/deserialise the FMU state: a restored instance repeats its future bit for
/// bit; altered bytes are refused by name. Seen to fail with `set_fmu_state` not restoring `time`
/// (the repeated step was refused: currentCommunicationPoint does not match).
#[test]
fn fmu_state_round_trips_and_bad_bytes_are_refused() {
    let plant = open("ehra_plant");
    let i = Inst::cs(&plant).initialised();
    assert_eq!(i.set(&[PUMP_SPEED_CMD], &[80.0]), fmi3OK);
    for k in 0..10 {
        assert_eq!(i.step(k as f64 * 0.01, 0.01).0, fmi3OK);
    }
    let get: fmi3GetFMUStateTYPE = plant.sym("fmi3GetFMUState");
    let set: fmi3SetFMUStateTYPE = plant.sym("fmi3SetFMUState");
    let free: fmi3FreeFMUStateTYPE = plant.sym("fmi3FreeFMUState");
    let size: fmi3SerializedFMUStateSizeTYPE = plant.sym("fmi3SerializedFMUStateSize");
    let ser: fmi3SerializeFMUStateTYPE = plant.sym("fmi3SerializeFMUState");
    let de: fmi3DeserializeFMUStateTYPE = plant.sym("fmi3DeserializeFMUState");
    let mut state: fmi3FMUState = ptr::null_mut();
    // SAFETY: a live instance and a valid out-pointer.
    assert_eq!(unsafe { get(i.c, &mut state) }, fmi3OK);
    let run = |i: &Inst| -> Vec<u64> {
        (10..20)
            .flat_map(|k| {
                assert_eq!(i.step(k as f64 * 0.01, 0.01).0, fmi3OK);
                i.get(&[THETA, OMEGA]).1.into_iter().map(f64::to_bits)
            })
            .collect()
    };
    let first = run(&i);
    // SAFETY: our state, from this instance.
    assert_eq!(unsafe { set(i.c, state) }, fmi3OK);
    assert_eq!(run(&i), first);
    let mut n = 0usize;
    // SAFETY: valid pointers.
    assert_eq!(unsafe { size(i.c, state, &mut n) }, fmi3OK);
    let mut bytes = vec![0u8; n];
    // SAFETY: a buffer of `n` bytes.
    assert_eq!(unsafe { ser(i.c, state, bytes.as_mut_ptr(), n) }, fmi3OK);
    let j = Inst::cs(&plant);
    let mut restored: fmi3FMUState = ptr::null_mut();
    // SAFETY: `n` bytes and a valid out-pointer.
    assert_eq!(unsafe { de(j.c, bytes.as_ptr(), n, &mut restored) }, fmi3OK);
    // SAFETY: our state.
    assert_eq!(unsafe { set(j.c, restored) }, fmi3OK);
    assert_eq!(run(&j), first, "a deserialised state continues as the original");
    bytes[n / 2] ^= 0x40;
    let mut other: fmi3FMUState = ptr::null_mut();
    // SAFETY: as above.
    assert_eq!(unsafe { de(j.c, bytes.as_ptr(), n, &mut other) }, fmi3Error);
    assert!(j.log.last_error().contains("checksum"));
    // SAFETY: our states, freed once each.
    unsafe {
        assert_eq!(free(i.c, &mut state), fmi3OK);
        assert_eq!(free(j.c, &mut restored), fmi3OK);
    }
    assert!(state.is_null() && restored.is_null());
}

/// The plant in Model Exchange: sizes, the event-indicator variables equal
/// fmi3GetEventIndicators, and the ME-only calls follow the state table. Seen to fail with the
/// event-indicator variables served in reverse order.
#[test]
fn model_exchange_sizes_event_indicator_variables_and_modes() {
    let plant = open("ehra_plant");
    let i = Inst::me(&plant);
    let nx: fmi3GetNumberOfContinuousStatesTYPE = plant.sym("fmi3GetNumberOfContinuousStates");
    let nz: fmi3GetNumberOfEventIndicatorsTYPE = plant.sym("fmi3GetNumberOfEventIndicators");
    let (mut a, mut b) = (0usize, 0usize);
    // SAFETY: valid out-pointers.
    assert_eq!(unsafe { (nx(i.c, &mut a), nz(i.c, &mut b)) }, (fmi3OK, fmi3OK));
    assert_eq!((a, b), (4, 2));
    let i = i.initialised();
    let z: fmi3GetEventIndicatorsTYPE = plant.sym("fmi3GetEventIndicators");
    let mut zs = [0.0; 2];
    // SAFETY: 2 elements.
    assert_eq!(unsafe { z(i.c, zs.as_mut_ptr(), 2) }, fmi3OK);
    let (s, as_variables) = i.get(&[EI_UPPER, EI_LOWER]);
    assert_eq!(s, fmi3OK);
    assert_eq!(as_variables, zs);
    assert!(zs[0] < 0.0 && zs[1] > 0.0, "theta between the stops: {zs:?}");
    // SAFETY: 3 elements requested of a 2-indicator FMU: refused before anything is written.
    assert_eq!(unsafe { z(i.c, zs.as_mut_ptr(), 3) }, fmi3Error);
    assert!(
        i.log
            .last_error()
            .contains("nEventIndicators = 3, this FMU has 2 event indicators")
    );
    assert_eq!(i.call0("fmi3Reset"), fmi3OK);
    let i = i.initialised();
    let update: fmi3UpdateDiscreteStatesTYPE = plant.sym("fmi3UpdateDiscreteStates");
    let (mut need, mut term, mut nom, mut val, mut next_defined, mut next) =
        (true, true, true, true, false, 0.0);
    // SAFETY: valid out-pointers.
    let s = unsafe {
        update(
            i.c,
            &mut need,
            &mut term,
            &mut nom,
            &mut val,
            &mut next_defined,
            &mut next,
        )
    };
    assert_eq!(s, fmi3OK);
    assert!(!term);
    assert!(
        next_defined && next > 0.0,
        "the sensor clock's next sample is a time event: {next}"
    );
    // Continuous states only in Continuous-Time Mode.
    let setx: fmi3SetContinuousStatesTYPE = plant.sym("fmi3SetContinuousStates");
    let x = [0.0, 0.0, 1e5, 1e5];
    // SAFETY: 4 elements.
    assert_eq!(unsafe { setx(i.c, x.as_ptr(), 4) }, fmi3Error);
    assert!(i.log.last_error().contains("not allowed in Event Mode"));
    assert_eq!(i.call0("fmi3Reset"), fmi3OK);
    let i = i.initialised();
    assert_eq!(i.call0("fmi3EnterContinuousTimeMode"), fmi3OK);
    // SAFETY: 4 elements.
    let result = unsafe { setx(i.c, [0.0, 0.0, f64::NAN, 1e5].as_ptr(), 4) };
    assert_eq!(result, fmi3Error);
    assert!(
        i.log
            .last_error()
            .contains("continuousStates[2] (p1) = NaN is not finite")
    );
    assert_eq!(
        i.step(0.0, 0.01).0,
        fmi3Error,
        "fmi3DoStep on a Model Exchange instance"
    );
}

/// The oracle: for each state reachable here, which of a handful of calls the standard's state
/// tables (FMI 3.0.2 §3.2 and §4.2) allow, written from the tables and not from
/// `fmi3/src/state.rs`; each call is made on a fresh instance brought to that state, and an
/// allowed call must not fail with "illegal call sequence" while a refused one must. Seen to fail
/// with `allowed::TERMINATE` including Initialization Mode. (The modelica Reference-FMUs also
/// accept `fmi3Get*` in Instantiated and `fmi3Set*` in Terminated; this adapter refuses both, by
/// choice: `fmi_model::Model`'s getters are defined from Initialization Mode on, and nothing set
/// after the end can matter. The table below encodes that choice for those two cells.)
#[test]
fn a_small_oracle_of_the_state_table_agrees_with_the_binary() {
    #[derive(Debug, Clone, Copy)]
    enum At {
        Instantiated,
        Initialization,
        Step,
        Terminated,
    }
    // (call, allowed in Instantiated, Initialization Mode, Step Mode, Terminated)
    let table: [(&str, [bool; 4]); 7] = [
        ("fmi3EnterInitializationMode", [true, false, false, false]),
        ("fmi3ExitInitializationMode", [false, true, false, false]),
        ("fmi3Terminate", [false, false, true, false]),
        ("fmi3DoStep", [false, false, true, false]),
        ("fmi3GetFloat64", [false, true, true, true]),
        ("fmi3SetFloat64", [true, true, true, false]),
        ("fmi3Reset", [true, true, true, true]),
    ];
    let plant = open("ehra_plant");
    let mut checked = 0;
    for (call, allowed) in table {
        for (k, at) in [At::Instantiated, At::Initialization, At::Step, At::Terminated]
            .into_iter()
            .enumerate()
        {
            let i = Inst::cs(&plant);
            if !matches!(at, At::Instantiated) {
                assert_eq!(i.init(0.0), fmi3OK);
            }
            if matches!(at, At::Step | At::Terminated) {
                assert_eq!(i.call0("fmi3ExitInitializationMode"), fmi3OK);
            }
            if matches!(at, At::Terminated) {
                assert_eq!(i.call0("fmi3Terminate"), fmi3OK);
            }
            i.log.take();
            let status = match call {
                "fmi3EnterInitializationMode" => i.init(0.0),
                "fmi3DoStep" => i.step(0.0, 0.01).0,
                "fmi3GetFloat64" => i.get(&[THETA]).0,
                "fmi3SetFloat64" => i.set(&[PUMP_SPEED_CMD], &[1.0]),
                other => i.call0(other),
            };
            let illegal = i
                .log
                .take()
                .iter()
                .any(|(_, m)| m.contains("illegal call sequence"));
            assert_eq!(
                !illegal,
                allowed[k],
                "{call} in {at:?}: the oracle says {}, the binary returned {}",
                if allowed[k] { "allowed" } else { "refused" },
                status_name(status)
            );
            if allowed[k] {
                assert!(status <= fmi3Warning, "{call} in {at:?}: {}", status_name(status));
            } else {
                assert_eq!(status, fmi3Error);
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 28);
}
