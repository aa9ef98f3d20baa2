//! The FMI 2.0 hardening misuse cases (`hardening_inputs.rs`, `adapter_contract.rs`) carried over
//! to the FMI 3.0 API of the packaged binaries (dlopen of `target/fmu/fmi3/*.fmu`): a test per
//! case class, each asserting the status *and* that the logged message names what was wrong
//! (the function, the variable or value reference, the argument). The state-machine misuse
//! (a call in the wrong state, a step from the wrong time, the wrong interface) is in
//! `fmi3_abi.rs` and, call by call, in `fmi3_state_matrix.rs`.
//!
//! Calls after fmi3FreeInstance are not made: the instance pointer is dangling then, and the
//! standard gives such a call no meaning (any answer, or a crash, would be the importer's fault).
//!
//! SAFETY (whole file): every `unsafe` block calls a function of the loaded FMU binary through
//! its `fmi3-sys` type (checked against the standard's header by fmi3-sys's own test) with a
//! live instance (or the NULL instance the test is about) and arguments that are either valid or
//! the invalid argument under test, which the binary must detect before using it: NULL arrays,
//! lengths larger than the arrays are never passed together with a dereference the FMU could
//! not check (an array shorter than its count is only passed where the count mismatch is the
//! error and the FMU must refuse before reading).
#![allow(clippy::undocumented_unsafe_blocks)]

use std::ptr;

use fmi3_sys::*;
use integration_tests::fmi3_raw::{Fmi3Lib as Lib, Messages, logger};

// Value references (fmu-plant/src/variables.rs, fmu-controller/src/variables.rs).
const PLANT_PUMP_SPEED_CMD: u32 = 1;
const PLANT_PAYLOAD_FORCE: u32 = 2;
const PLANT_THETA: u32 = 13;
const PLANT_D_P: u32 = 100;
const PLANT_SEED: u32 = 121;
const CTRL_THETA_MEAS: u32 = 1;
const CTRL_CONTROLLER: u32 = 100;

fn open(identifier: &str, tag: &str) -> Lib {
    Lib::open(identifier, &format!("misuse-{tag}"))
}

struct Inst<'a> {
    lib: &'a Lib,
    c: fmi3Instance,
    log: Box<Messages>,
}

impl<'a> Inst<'a> {
    fn cs(lib: &'a Lib) -> Self {
        let log = Box::<Messages>::default();
        let env: fmi3InstanceEnvironment = ptr::from_ref(&*log).cast_mut().cast();
        let f: fmi3InstantiateCoSimulationTYPE = lib.sym("fmi3InstantiateCoSimulation");
        let c = unsafe {
            f(
                c"misuse".as_ptr(),
                lib.token.as_ptr(),
                ptr::null(),
                false,
                false,
                false,
                false,
                ptr::null(),
                0,
                env,
                Some(logger),
                None,
            )
        };
        assert!(!c.is_null(), "{:?}", log.0.lock().unwrap());
        Self { lib, c, log }
    }
    fn call0(&self, name: &str) -> fmi3Status {
        let f: unsafe extern "C" fn(fmi3Instance) -> fmi3Status = self.lib.sym(name);
        unsafe { f(self.c) }
    }
    fn enter_init(&self) -> fmi3Status {
        let f: fmi3EnterInitializationModeTYPE = self.lib.sym("fmi3EnterInitializationMode");
        unsafe { f(self.c, false, 0.0, 0.0, false, 0.0) }
    }
    fn initialised(self) -> Self {
        assert_eq!(self.enter_init(), fmi3OK);
        assert_eq!(
            self.call0("fmi3ExitInitializationMode"),
            fmi3OK,
            "{:?}",
            self.log()
        );
        self.log();
        self
    }
    fn step(&self, t: f64, h: f64) -> fmi3Status {
        let f: fmi3DoStepTYPE = self.lib.sym("fmi3DoStep");
        let (mut a, mut b, mut c, mut d) = (false, false, false, 0.0);
        unsafe { f(self.c, t, h, true, &mut a, &mut b, &mut c, &mut d) }
    }
    fn set_f64(&self, vrs: &[u32], v: &[f64]) -> fmi3Status {
        let f: fmi3SetFloat64TYPE = self.lib.sym("fmi3SetFloat64");
        unsafe { f(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }
    fn get_f64(&self, vrs: &[u32]) -> (fmi3Status, Vec<f64>) {
        let f: fmi3GetFloat64TYPE = self.lib.sym("fmi3GetFloat64");
        let mut v = vec![f64::NAN; vrs.len()];
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) };
        (s, v)
    }
    fn set_i32(&self, vrs: &[u32], v: &[i32]) -> fmi3Status {
        let f: fmi3SetInt32TYPE = self.lib.sym("fmi3SetInt32");
        unsafe { f(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }
    fn get_state(&self) -> fmi3FMUState {
        let f: fmi3GetFMUStateTYPE = self.lib.sym("fmi3GetFMUState");
        let mut s: fmi3FMUState = ptr::null_mut();
        assert_eq!(unsafe { f(self.c, &mut s) }, fmi3OK, "{:?}", self.log());
        s
    }
    fn free_state(&self, mut s: fmi3FMUState) {
        let f: fmi3FreeFMUStateTYPE = self.lib.sym("fmi3FreeFMUState");
        assert_eq!(unsafe { f(self.c, &mut s) }, fmi3OK);
    }
    fn log(&self) -> Vec<String> {
        std::mem::take(&mut self.log.0.lock().unwrap())
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        let f: fmi3FreeInstanceTYPE = self.lib.sym("fmi3FreeInstance");
        unsafe { f(self.c) };
    }
}

/// `status` is fmi3Error and one logged message contains every one of `words`.
#[track_caller]
fn refused(i: &Inst, status: fmi3Status, words: &[&str]) {
    let log = i.log();
    if std::env::var_os("FMI3_MISUSE_SHOW").is_some() {
        eprintln!("{words:?} -> {log:?}");
    }
    assert_eq!(status, fmi3Error, "expected fmi3Error; log: {log:?}");
    assert!(
        log.iter().any(|m| words.iter().all(|w| m.contains(w))),
        "no message names {words:?}: {log:?}"
    );
}

/// Seen to fail (SIGSEGV of the test binary) with the NULL-instance check of `ffi::with_instance`
/// disabled in a rebuilt plant binary.
#[test]
fn a_null_instance_is_refused_by_every_function_without_a_crash() {
    for id in ["ehra_plant", "ehra_controller"] {
        let lib = open(id, "null");
        let null: fmi3Instance = ptr::null_mut();
        for name in [
            "fmi3ExitInitializationMode",
            "fmi3EnterEventMode",
            "fmi3Terminate",
            "fmi3Reset",
            "fmi3EnterConfigurationMode",
            "fmi3ExitConfigurationMode",
            "fmi3EvaluateDiscreteStates",
            "fmi3EnterContinuousTimeMode",
            "fmi3EnterStepMode",
        ] {
            let f: unsafe extern "C" fn(fmi3Instance) -> fmi3Status = lib.sym(name);
            assert_eq!(unsafe { f(null) }, fmi3Error, "{id} {name}(NULL)");
        }
        let init: fmi3EnterInitializationModeTYPE = lib.sym("fmi3EnterInitializationMode");
        assert_eq!(unsafe { init(null, false, 0.0, 0.0, false, 0.0) }, fmi3Error);
        let step: fmi3DoStepTYPE = lib.sym("fmi3DoStep");
        let (mut a, mut b, mut c, mut d) = (false, false, false, 0.0);
        assert_eq!(
            unsafe { step(null, 0.0, 0.01, true, &mut a, &mut b, &mut c, &mut d) },
            fmi3Error
        );
        let get: fmi3GetFloat64TYPE = lib.sym("fmi3GetFloat64");
        let mut v = [0.0];
        assert_eq!(
            unsafe { get(null, [1].as_ptr(), 1, v.as_mut_ptr(), 1) },
            fmi3Error
        );
        let set: fmi3SetFloat64TYPE = lib.sym("fmi3SetFloat64");
        assert_eq!(
            unsafe { set(null, [1].as_ptr(), 1, [0.0].as_ptr(), 1) },
            fmi3Error
        );
        let gs: fmi3GetFMUStateTYPE = lib.sym("fmi3GetFMUState");
        let mut s: fmi3FMUState = ptr::null_mut();
        assert_eq!(unsafe { gs(null, &mut s) }, fmi3Error);
        assert!(s.is_null());
        let dbg: fmi3SetDebugLoggingTYPE = lib.sym("fmi3SetDebugLogging");
        assert_eq!(unsafe { dbg(null, true, 0, ptr::null()) }, fmi3Error);
        // fmi3FreeInstance(NULL) is a no-op (the standard: "if instance is NULL, nothing happens").
        let free: fmi3FreeInstanceTYPE = lib.sym("fmi3FreeInstance");
        unsafe { free(null) };
    }
}

/// Seen to fail (SIGSEGV of the test binary) with `fmi3DoStep`'s NULL check of `earlyReturn`
/// disabled in a rebuilt plant binary.
#[test]
fn null_arrays_and_short_counts_are_named() {
    let lib = open("ehra_plant", "arrays");
    let i = Inst::cs(&lib).initialised();
    let get: fmi3GetFloat64TYPE = lib.sym("fmi3GetFloat64");
    let mut v = [0.0; 2];
    refused(
        &i,
        unsafe { get(i.c, ptr::null(), 1, v.as_mut_ptr(), 1) },
        &["fmi3GetFloat64", "valueReferences"],
    );
    let i = Inst::cs(&lib).initialised();
    refused(
        &i,
        unsafe { get(i.c, [PLANT_THETA].as_ptr(), 1, ptr::null_mut(), 1) },
        &["fmi3GetFloat64", "values"],
    );
    let i = Inst::cs(&lib).initialised();
    let set: fmi3SetFloat64TYPE = lib.sym("fmi3SetFloat64");
    refused(
        &i,
        unsafe {
            set(
                i.c,
                [PLANT_PUMP_SPEED_CMD, PLANT_PAYLOAD_FORCE].as_ptr(),
                2,
                [1.0].as_ptr(),
                1,
            )
        },
        &["fmi3SetFloat64", "nValues = 1", "nValueReferences = 2"],
    );
    // DoStep's out-pointers are all required.
    let i = Inst::cs(&lib).initialised();
    let step: fmi3DoStepTYPE = lib.sym("fmi3DoStep");
    let (mut a, mut b, mut d) = (false, false, 0.0);
    refused(
        &i,
        unsafe { step(i.c, 0.0, 0.01, true, &mut a, &mut b, ptr::null_mut(), &mut d) },
        &["fmi3DoStep", "earlyReturn"],
    );
    // fmi3GetFMUState with NULL for the state pointer.
    let i = Inst::cs(&lib).initialised();
    let gs: fmi3GetFMUStateTYPE = lib.sym("fmi3GetFMUState");
    refused(
        &i,
        unsafe { gs(i.c, ptr::null_mut()) },
        &["fmi3GetFMUState", "NULL"],
    );
}

/// Not broken on purpose: the messages asserted here were read from the binary's log (they name
/// the function, the reference and both types).
#[test]
fn unknown_value_references_and_wrong_types_are_named() {
    let lib = open("ehra_plant", "refs");
    let i = Inst::cs(&lib).initialised();
    let (s, _) = i.get_f64(&[9999]);
    refused(&i, s, &["fmi3GetFloat64", "9999"]);
    let i = Inst::cs(&lib).initialised();
    refused(&i, i.set_f64(&[9999], &[1.0]), &["fmi3SetFloat64", "9999"]);
    // Int32 setter on a Float64 input, Float64 setter on the Int32 seed.
    let i = Inst::cs(&lib);
    refused(
        &i,
        i.set_i32(&[PLANT_PUMP_SPEED_CMD], &[1]),
        &["pump_speed_cmd", "Float64"],
    );
    let i = Inst::cs(&lib);
    refused(&i, i.set_f64(&[PLANT_SEED], &[1.0]), &["seed", "Int32"]);
    // Types the plant declares no variable of.
    let i = Inst::cs(&lib).initialised();
    let get: fmi3GetUInt16TYPE = lib.sym("fmi3GetUInt16");
    let mut v = [0u16];
    refused(
        &i,
        unsafe { get(i.c, [PLANT_THETA].as_ptr(), 1, v.as_mut_ptr(), 1) },
        &["theta", "UInt16"],
    );
}

/// Seen to fail ("expected fmi3Error; log: []") with `check_input_f64` disabled in a rebuilt
/// plant binary.
#[test]
fn non_finite_inputs_are_refused_naming_the_input() {
    for (id, vr, name) in [
        ("ehra_plant", PLANT_PUMP_SPEED_CMD, "pump_speed_cmd"),
        ("ehra_controller", CTRL_THETA_MEAS, "theta_meas"),
    ] {
        let lib = open(id, "nan");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let i = Inst::cs(&lib).initialised();
            refused(&i, i.set_f64(&[vr], &[bad]), &[name, "must be finite"]);
        }
    }
}

/// Seen to fail with the output branch of `Instance::check_settable` disabled in a rebuilt plant
/// binary (setting `theta` succeeded).
#[test]
fn fixed_parameters_cannot_be_set_after_initialisation() {
    let lib = open("ehra_plant", "fixed");
    let i = Inst::cs(&lib).initialised();
    refused(
        &i,
        i.set_f64(&[PLANT_D_P], &[1e-7]),
        &["D_p", "non-tunable parameter"],
    );
    let lib = open("ehra_controller", "fixed");
    let i = Inst::cs(&lib).initialised();
    refused(
        &i,
        i.set_i32(&[CTRL_CONTROLLER], &[2]),
        &["controller", "non-tunable parameter"],
    );
    // ... and no output ever.
    let lib = open("ehra_plant", "fixed-out");
    let i = Inst::cs(&lib);
    refused(&i, i.set_f64(&[PLANT_THETA], &[0.0]), &["theta", "output"]);
}

/// Out-of-range values: the declared min/max are checked when Initialization Mode is left (as
/// the FMI 2.0 adapter does: a value may be set out of range on the way to a consistent set),
/// and fmi3ExitInitializationMode is refused naming the variable and its range; a NaN parameter
/// too (at the set or at the exit). Seen failing: this test first asserted the refusal at the set (the
/// adapter accepted controller = 7 there, by design).
#[test]
fn out_of_range_values_are_refused_naming_the_variable_and_its_range() {
    let lib = open("ehra_controller", "range");
    let i = Inst::cs(&lib);
    assert_eq!(i.set_i32(&[CTRL_CONTROLLER], &[7]), fmi3OK);
    assert_eq!(i.enter_init(), fmi3OK);
    refused(
        &i,
        i.call0("fmi3ExitInitializationMode"),
        &["controller = 7", "<= 4"],
    );
    let lib = open("ehra_plant", "range");
    let i = Inst::cs(&lib);
    assert_eq!(i.set_f64(&[PLANT_D_P], &[-1.0]), fmi3OK);
    assert_eq!(i.enter_init(), fmi3OK);
    refused(&i, i.call0("fmi3ExitInitializationMode"), &["D_p = -1", ">= 0"]);
    // NaN: refused at the set or, at the latest, when Initialization Mode is left.
    let i = Inst::cs(&lib);
    assert_eq!(i.enter_init(), fmi3OK);
    let set = i.set_f64(&[PLANT_D_P], &[f64::NAN]);
    let status = if set == fmi3OK {
        i.call0("fmi3ExitInitializationMode")
    } else {
        set
    };
    refused(&i, status, &["D_p = NaN", "finite"]);
}

/// Not broken on purpose: the messages asserted here (the owner tag, the frame's length, magic
/// and GUID) were read from the binary's log.
#[test]
fn an_fmu_state_of_another_fmu_or_garbage_bytes_are_refused() {
    let plant = open("ehra_plant", "state");
    let ctrl = open("ehra_controller", "state");
    let p = Inst::cs(&plant).initialised();
    let c = Inst::cs(&ctrl).initialised();
    let foreign = c.get_state();
    let set: fmi3SetFMUStateTYPE = plant.sym("fmi3SetFMUState");
    refused(
        &p,
        unsafe { set(p.c, foreign) },
        &["fmi3SetFMUState", "not an FMU state of this FMU"],
    );
    c.free_state(foreign);
    // The plant still works after the refusal ... only after a reset (error state).
    assert_eq!(p.call0("fmi3Reset"), fmi3OK);
    let p = p.initialised();
    assert_eq!(p.step(0.0, 0.001), fmi3OK, "{:?}", p.log());
    // Deserialising bytes that are not one of its states: empty, short, random, another FMU's.
    let de: fmi3DeserializeFMUStateTYPE = plant.sym("fmi3DeserializeFMUState");
    let size: fmi3SerializedFMUStateSizeTYPE = ctrl.sym("fmi3SerializedFMUStateSize");
    let ser: fmi3SerializeFMUStateTYPE = ctrl.sym("fmi3SerializeFMUState");
    let cs = c.get_state();
    let mut n = 0;
    assert_eq!(unsafe { size(c.c, cs, &mut n) }, fmi3OK);
    let mut ctrl_bytes = vec![0u8; n];
    assert_eq!(unsafe { ser(c.c, cs, ctrl_bytes.as_mut_ptr(), n) }, fmi3OK);
    c.free_state(cs);
    let random: Vec<u8> = (0..4096u32)
        .map(|k| (k.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    for (what, bytes, words) in [
        ("empty", &[][..], &["truncated", "0 bytes"][..]),
        ("short", &[1u8, 2, 3][..], &["truncated", "3 bytes"][..]),
        ("random", &random[..], &["bad magic"][..]),
        (
            "the controller's",
            &ctrl_bytes[..],
            &["belongs to another FMU"][..],
        ),
    ] {
        let p = Inst::cs(&plant).initialised();
        let mut out: fmi3FMUState = ptr::null_mut();
        let status = unsafe { de(p.c, bytes.as_ptr(), bytes.len(), &mut out) };
        assert!(out.is_null(), "{what}: a state was made");
        let mut words = words.to_vec();
        words.push("fmi3DeserializeFMUState");
        refused(&p, status, &words);
    }
}

/// Seen to fail with `Instance::terminate` not entering Terminated, in a rebuilt plant binary
/// (the step after it succeeded; `fmi3_state_matrix.rs` then reported 17 disagreements).
#[test]
fn calls_after_terminate_are_refused_naming_the_call_and_the_state() {
    for id in ["ehra_plant", "ehra_controller"] {
        let lib = open(id, "terminated");
        let i = Inst::cs(&lib).initialised();
        assert_eq!(i.call0("fmi3Terminate"), fmi3OK);
        refused(&i, i.step(0.0, 0.01), &["fmi3DoStep", "Terminated"]);
        let i = Inst::cs(&lib).initialised();
        assert_eq!(i.call0("fmi3Terminate"), fmi3OK);
        refused(&i, i.call0("fmi3Terminate"), &["fmi3Terminate", "Terminated"]);
        let i = Inst::cs(&lib).initialised();
        assert_eq!(i.call0("fmi3Terminate"), fmi3OK);
        refused(&i, i.enter_init(), &["fmi3EnterInitializationMode", "Terminated"]);
        // Reset brings it back to Instantiated.
        assert_eq!(i.call0("fmi3Reset"), fmi3OK);
        let i = i.initialised();
        assert_eq!(i.step(0.0, 0.001), fmi3OK, "{:?}", i.log());
    }
}
