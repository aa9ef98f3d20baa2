//! The FMI 3.0 state matrix: every `fmi3*` function the packaged FMI 3.0 binaries export, called
//! on a fresh instance in every reachable state (Co-Simulation instances of the plant and the
//! controller: Instantiated, Initialization Mode, Step Mode, Terminated, the error state; a Model
//! Exchange instance of the plant: Instantiated, Initialization Mode, Event Mode, Continuous-Time
//! Mode, Terminated, the error state), through the real C ABI (dlopen of
//! `target/fmu/fmi3/*.fmu`), against the oracle [`expected`] below.
//!
//! The oracle is written from the FMI 3.0 standard's description of the states and of which
//! functions each allows (FMI 3.0.2 §2.3 "common states", §3.2 Model Exchange, §4.2
//! Co-Simulation), not from `fmi3/src/state.rs`. A *refused* call returns fmi3Error and logs
//! "illegal call sequence" or "instantiated for" (the wrong interface); a *legal* one returns
//! fmi3OK or fmi3Warning, with no exception but those of [`LEGAL_BUT_ERROR`] (each with its
//! reason and the message it must log). A function that the description says the FMU does not
//! offer at all ([`not_offered`]: a capability flag is false, or the FMU has no clocks, no
//! Scheduled Execution) is refused in every state, by the state or with "not supported by this
//! FMU"; no other function may answer "not supported". Where the standard leaves a cell to the
//! FMU, or the cell concerns something these FMUs do not have (clocks, Configuration Mode), the
//! oracle says [`Cell::Either`]: the call must still answer with a status (no crash, no
//! fmi3Fatal) and log why if it fails.
//! Configuration Mode and Reconfiguration Mode are unreachable (no structural parameters),
//! Event Mode for Co-Simulation too (eventModeUsed is refused), and fmi3Fatal is never
//! returned by these binaries (no call can make them), so those states have no column.
//!
//! Getters and setters are called with zero value references (the state is what varies, not
//! the arguments), ME calls with the instance's own nx and nz.
//!
//! SAFETY (whole file): every `unsafe` block calls a function of the loaded FMU binary through
//! its `fmi3-sys` type (checked against the standard's header by fmi3-sys's own test) with a
//! live instance and arguments valid for that function: arrays at least as long as the lengths
//! passed, FMU states that the same binary created, out-pointers to live locals.
#![allow(clippy::undocumented_unsafe_blocks)]

use std::ptr;

use fmi3_sys::*;
use integration_tests::fmi3_raw::{Fmi3Lib as Lib, Messages, logger};

/// Where a call stands in a state, by the standard.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Cell {
    /// Legal: not refused for the state (it may still fail for a reason it logs).
    Legal,
    /// Refused: fmi3Error with "illegal call sequence" (or "instantiated for").
    Refused,
    /// Left to the FMU, or about something these FMUs lack: any status but fmi3Fatal.
    Either,
}
use Cell::*;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    Initialization,
    Step,
    Event,
    ContinuousTime,
    Terminated,
    Error,
}
use St::*;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Iface {
    Cs,
    Me,
}

const CS_STATES: &[St] = &[Instantiated, Initialization, Step, Terminated, Error];
const ME_STATES: &[St] = &[
    Instantiated,
    Initialization,
    Event,
    ContinuousTime,
    Terminated,
    Error,
];

/// Every function that takes an instance (fmi3GetVersion and the fmi3Instantiate* take none;
/// fmi3FreeInstance is checked in every state separately).
const FUNCTIONS: &[&str] = &[
    "fmi3SetDebugLogging",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// The oracle: the standard's answer for `function` in state `s` of an instance of `iface`.
fn expected(function: &str, iface: Iface, s: St) -> Cell {
    let me = iface == Iface::Me;
    let cs = !me;
    // The states in which the model's variables are defined (§2.3: from Initialization Mode on,
    // and still after fmi3Terminate, for the final values).
    let evaluated = matches!(s, Initialization | Step | Event | ContinuousTime | Terminated);
    let is = |allowed: &[St]| if allowed.contains(&s) { Legal } else { Refused };
    // After fmi3Error (§2.2.3) only fmi3Reset, fmi3FreeInstance and, for an FMU that can, a
    // return to a saved state (fmi3SetFMUState) are named; getters for diagnosis are not
    // excluded: left to the FMU, as is every call that does not advance the instance.
    if s == Error {
        return match function {
            "fmi3Reset" | "fmi3SetFMUState" => Legal,
            "fmi3EnterInitializationMode"
            | "fmi3ExitInitializationMode"
            | "fmi3DoStep"
            | "fmi3EnterEventMode"
            | "fmi3EnterContinuousTimeMode"
            | "fmi3EnterStepMode"
            | "fmi3CompletedIntegratorStep"
            | "fmi3UpdateDiscreteStates"
            | "fmi3SetTime"
            | "fmi3SetContinuousStates" => Refused,
            f if f.starts_with("fmi3Set")
                && !f.contains("Interval")
                && !f.contains("Shift")
                && f != "fmi3SetDebugLogging"
                && f != "fmi3SetClock" =>
            {
                Refused
            }
            _ => Either,
        };
    }
    match function {
        "fmi3SetDebugLogging" | "fmi3Reset" => Legal,
        "fmi3EnterInitializationMode" => is(&[Instantiated]),
        "fmi3ExitInitializationMode" => is(&[Initialization]),
        // §3.2: Continuous-Time Mode -> Event Mode; for CS only with eventModeUsed (refused at
        // instantiation here), which the FMU may refuse as "hasEventMode=false".
        "fmi3EnterEventMode" if me => is(&[ContinuousTime]),
        "fmi3EnterEventMode" => {
            if s == Step {
                Either
            } else {
                Refused
            }
        }
        // §3.2/§4.2: the simulation ends from Event, Continuous-Time or Step Mode.
        "fmi3Terminate" if me => is(&[Event, ContinuousTime]),
        "fmi3Terminate" => is(&[Step]),
        // Clocks: none declared; legal only in Event Mode / Clock Activation Mode, which is
        // where the FMU would say "no clocks".
        "fmi3GetClock" | "fmi3SetClock" => Either,
        f if f.starts_with("fmi3Get")
            && (f.ends_with("Float32")
                || f.ends_with("Float64")
                || f.ends_with("Int8")
                || f.ends_with("Int16")
                || f.ends_with("Int32")
                || f.ends_with("Int64")
                || f.ends_with("Boolean")
                || f.ends_with("String")
                || f.ends_with("Binary")) =>
        {
            // Instantiated: the standard lists the setters of exact/approx variables there,
            // not the getters (the Reference-FMUs accept them; this adapter refuses: Either).
            if s == Instantiated {
                Either
            } else if evaluated {
                Legal
            } else {
                Refused
            }
        }
        f if f.starts_with("fmi3Set")
            && (f.ends_with("Float32")
                || f.ends_with("Float64")
                || f.ends_with("Int8")
                || f.ends_with("Int16")
                || f.ends_with("Int32")
                || f.ends_with("Int64")
                || f.ends_with("Boolean")
                || f.ends_with("String")
                || f.ends_with("Binary")) =>
        {
            // Parameters and inputs before and during the run; nothing after fmi3Terminate
            // (Terminated allows the getters, the FMU state functions, reset and free).
            is(&[Instantiated, Initialization, Step, Event, ContinuousTime])
        }
        "fmi3GetNumberOfVariableDependencies" | "fmi3GetVariableDependencies" => {
            // Structural information: after instantiation (§2.2.10); Either where the variables
            // are not yet evaluated.
            if evaluated { Legal } else { Either }
        }
        "fmi3GetFMUState"
        | "fmi3SetFMUState"
        | "fmi3FreeFMUState"
        | "fmi3SerializedFMUStateSize"
        | "fmi3SerializeFMUState"
        | "fmi3DeserializeFMUState" => Legal,
        "fmi3GetDirectionalDerivative" | "fmi3GetAdjointDerivative" => {
            // §2.2.11: Initialization, Event, Continuous-Time and Step Mode, and Terminated.
            if evaluated { Legal } else { Refused }
        }
        // No structural parameters: Configuration Mode is never entered; entering it from
        // Instantiated (or Reconfiguration Mode from Step/Event Mode) is what the FMU refuses by
        // that reason.
        "fmi3EnterConfigurationMode" => {
            if matches!(s, Instantiated | Step | Event) {
                Either
            } else {
                Refused
            }
        }
        "fmi3ExitConfigurationMode" => Refused,
        f if f.contains("Interval") || f.contains("Shift") => Either,
        // Event Mode functions (ME, and CS with event mode).
        "fmi3UpdateDiscreteStates" => is(&[Event]),
        "fmi3EvaluateDiscreteStates" => {
            if s == Event {
                Either
            } else {
                Refused
            }
        }
        // Model Exchange only.
        "fmi3EnterContinuousTimeMode" if me => is(&[Event]),
        "fmi3CompletedIntegratorStep" if me => is(&[ContinuousTime]),
        "fmi3SetTime" if me => is(&[Event, ContinuousTime]),
        "fmi3SetContinuousStates" if me => is(&[ContinuousTime]),
        "fmi3GetContinuousStateDerivatives" | "fmi3GetEventIndicators" | "fmi3GetContinuousStates" if me => {
            is(&[Initialization, Event, ContinuousTime, Terminated])
        }
        "fmi3GetNominalsOfContinuousStates" if me => match s {
            Event | ContinuousTime | Terminated => Legal,
            _ => Either,
        },
        "fmi3GetNumberOfEventIndicators" | "fmi3GetNumberOfContinuousStates" if me => Legal,
        // In the header's Model Exchange section; the standard does not forbid a CS instance
        // from asking its (structural) sizes, and this adapter answers (0 for the controller).
        "fmi3GetNumberOfEventIndicators" | "fmi3GetNumberOfContinuousStates" => Either,
        "fmi3EnterContinuousTimeMode"
        | "fmi3CompletedIntegratorStep"
        | "fmi3SetTime"
        | "fmi3SetContinuousStates"
        | "fmi3GetContinuousStateDerivatives"
        | "fmi3GetEventIndicators"
        | "fmi3GetContinuousStates"
        | "fmi3GetNominalsOfContinuousStates" => Refused,
        // Co-Simulation only.
        "fmi3EnterStepMode" if cs => {
            // From Event Mode (unreachable here); some FMUs also accept it from
            // Initialization Mode.
            if s == Initialization { Either } else { Refused }
        }
        "fmi3GetOutputDerivatives" if cs => match s {
            Step => Legal,
            Terminated => Either,
            _ => Refused,
        },
        "fmi3DoStep" if cs => is(&[Step]),
        "fmi3EnterStepMode" | "fmi3GetOutputDerivatives" | "fmi3DoStep" => Refused,
        // Scheduled Execution only (never instantiated here).
        "fmi3ActivateModelPartition" => Refused,
        other => panic!("the oracle has no row for {other}"),
    }
}

/// The functions the FMU does not offer at all, by its modelDescription.xml, with the attribute
/// that says so (checked against the packaged description by [`check_not_offered`]). FMI 3.0
/// forbids calling them (§2.2.10: the dependency functions only with
/// providesPerElementDependencies; §2.2.11: the partial derivatives only with their flag;
/// §4.2.1: output derivatives up to maxOutputDerivativeOrder; clocks and
/// fmi3EvaluateDiscreteStates only with clocks; fmi3ActivateModelPartition only in Scheduled
/// Execution), so "not supported by this FMU" is a refusal as good as "illegal call sequence".
fn not_offered(identifier: &str, function: &str) -> Option<&'static str> {
    match function {
        "fmi3GetNumberOfVariableDependencies" | "fmi3GetVariableDependencies" => {
            Some("providesPerElementDependencies absent (false)")
        }
        "fmi3GetDirectionalDerivative" if identifier == "ehra_controller" => {
            Some("providesDirectionalDerivatives=\"false\"")
        }
        "fmi3GetAdjointDerivative" if identifier == "ehra_controller" => {
            Some("providesAdjointDerivatives=\"false\"")
        }
        "fmi3GetOutputDerivatives" => Some("maxOutputDerivativeOrder=\"0\""),
        "fmi3EvaluateDiscreteStates"
        | "fmi3GetClock"
        | "fmi3SetClock"
        | "fmi3GetIntervalDecimal"
        | "fmi3GetIntervalFraction"
        | "fmi3GetShiftDecimal"
        | "fmi3GetShiftFraction"
        | "fmi3SetIntervalDecimal"
        | "fmi3SetIntervalFraction"
        | "fmi3SetShiftDecimal"
        | "fmi3SetShiftFraction" => Some("no <Clock> variable"),
        "fmi3ActivateModelPartition" => Some("no <ScheduledExecution>"),
        _ => None,
    }
}

/// The reasons of [`not_offered`] hold in the packaged description of `identifier`.
fn check_not_offered(identifier: &str) {
    let fmu = integration_tests::raw::fmu_dir()
        .join("fmi3")
        .join(format!("{identifier}.fmu"));
    let xml = harness::fmu::archive::read_entry(&fmu, "modelDescription.xml", 1 << 28)
        .unwrap()
        .expect("modelDescription.xml");
    let xml = String::from_utf8(xml).unwrap();
    for function in FUNCTIONS {
        let Some(reason) = not_offered(identifier, function) else {
            continue;
        };
        let holds = match reason {
            "providesPerElementDependencies absent (false)" => {
                !xml.contains("providesPerElementDependencies=")
            }
            "no <Clock> variable" => !xml.contains("<Clock"),
            "no <ScheduledExecution>" => !xml.contains("<ScheduledExecution"),
            attribute => xml.contains(attribute),
        };
        assert!(
            holds,
            "{identifier}: {function} is taken as not offered ({reason}), but the description says otherwise"
        );
    }
    // and the functions taken as offered are: the controller's partial derivatives aside, the
    // plant declares both flags true.
    if identifier == "ehra_plant" {
        assert!(
            xml.contains("providesDirectionalDerivatives=\"true\"")
                && xml.contains("providesAdjointDerivatives=\"true\"")
        );
    }
}

/// Legal cells in which the binary answers fmi3Error, each with the message it must log and why
/// that is right. Nothing else legal may fail.
const LEGAL_BUT_ERROR: &[(&str, Iface, St, &str, &str)] = &[];

// ---- loading and instances --------------------------------------------------------------------

fn open(identifier: &str) -> Lib {
    Lib::open(identifier, "matrix")
}

struct Inst<'a> {
    lib: &'a Lib,
    c: fmi3Instance,
    log: Box<Messages>,
    nx: usize,
    nz: usize,
}

impl<'a> Inst<'a> {
    fn new(lib: &'a Lib, iface: Iface) -> Self {
        let log = Box::<Messages>::default();
        let env: fmi3InstanceEnvironment = ptr::from_ref(&*log).cast_mut().cast();
        let c = match iface {
            Iface::Cs => {
                let f: fmi3InstantiateCoSimulationTYPE = lib.sym("fmi3InstantiateCoSimulation");
                unsafe {
                    f(
                        c"m".as_ptr(),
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
                }
            }
            Iface::Me => {
                let f: fmi3InstantiateModelExchangeTYPE = lib.sym("fmi3InstantiateModelExchange");
                unsafe {
                    f(
                        c"m".as_ptr(),
                        lib.token.as_ptr(),
                        ptr::null(),
                        false,
                        false,
                        env,
                        Some(logger),
                    )
                }
            }
        };
        assert!(!c.is_null(), "{:?}", log.0.lock().unwrap());
        let mut i = Self {
            lib,
            c,
            log,
            nx: 0,
            nz: 0,
        };
        if iface == Iface::Me {
            let f: fmi3GetNumberOfContinuousStatesTYPE = lib.sym("fmi3GetNumberOfContinuousStates");
            let g: fmi3GetNumberOfEventIndicatorsTYPE = lib.sym("fmi3GetNumberOfEventIndicators");
            let (mut nx, mut nz) = (0, 0);
            assert_eq!(unsafe { f(c, &mut nx) }, fmi3OK);
            assert_eq!(unsafe { g(c, &mut nz) }, fmi3OK);
            (i.nx, i.nz) = (nx, nz);
        }
        i
    }

    fn call0(&self, name: &str) -> fmi3Status {
        let f: unsafe extern "C" fn(fmi3Instance) -> fmi3Status = self.lib.sym(name);
        unsafe { f(self.c) }
    }

    fn enter_init(&self) -> fmi3Status {
        let f: fmi3EnterInitializationModeTYPE = self.lib.sym("fmi3EnterInitializationMode");
        unsafe { f(self.c, false, 0.0, 0.0, false, 0.0) }
    }

    fn do_step(&self) -> fmi3Status {
        let f: fmi3DoStepTYPE = self.lib.sym("fmi3DoStep");
        let (mut a, mut b, mut c, mut d) = (false, false, false, 0.0);
        unsafe { f(self.c, 0.0, 1e-3, true, &mut a, &mut b, &mut c, &mut d) }
    }

    fn get_state(&self) -> fmi3FMUState {
        let f: fmi3GetFMUStateTYPE = self.lib.sym("fmi3GetFMUState");
        let mut s: fmi3FMUState = ptr::null_mut();
        assert_eq!(
            unsafe { f(self.c, &mut s) },
            fmi3OK,
            "{:?}",
            self.log.0.lock().unwrap()
        );
        s
    }

    fn serialize(&self, s: fmi3FMUState) -> Vec<u8> {
        let size: fmi3SerializedFMUStateSizeTYPE = self.lib.sym("fmi3SerializedFMUStateSize");
        let ser: fmi3SerializeFMUStateTYPE = self.lib.sym("fmi3SerializeFMUState");
        let mut n = 0;
        assert_eq!(unsafe { size(self.c, s, &mut n) }, fmi3OK);
        let mut bytes = vec![0u8; n];
        assert_eq!(unsafe { ser(self.c, s, bytes.as_mut_ptr(), n) }, fmi3OK);
        bytes
    }

    /// Brings a fresh instance to `s` (every transition must succeed).
    fn to(self, iface: Iface, s: St) -> Self {
        let ok =
            |st: fmi3Status, what: &str| assert_eq!(st, fmi3OK, "{what}: {:?}", self.log.0.lock().unwrap());
        match s {
            Instantiated => {}
            Error => {
                // An illegal call puts the instance into the error state.
                assert_eq!(self.call0("fmi3ExitInitializationMode"), fmi3Error);
            }
            _ => {
                ok(self.enter_init(), "enter init");
                if s != Initialization {
                    ok(self.call0("fmi3ExitInitializationMode"), "exit init");
                    if s == ContinuousTime {
                        ok(self.call0("fmi3EnterContinuousTimeMode"), "enter CT");
                    }
                    if s == Terminated {
                        ok(self.call0("fmi3Terminate"), "terminate");
                    }
                }
            }
        }
        let _ = iface;
        self.log.0.lock().unwrap().clear();
        self
    }

    /// Calls `function` with arguments valid for it. `donor` is a sibling instance of the same
    /// binary and interface, whose FMU states this call may use.
    fn call(&self, function: &str, donor: &Inst) -> fmi3Status {
        let c = self.c;
        let vr: [fmi3ValueReference; 0] = [];
        macro_rules! get0 {
            ($ty:ty, $t:ty, $init:expr) => {{
                let f: $ty = self.lib.sym(function);
                let mut v: [$t; 1] = [$init];
                unsafe { f(c, vr.as_ptr(), 0, v.as_mut_ptr(), 0) }
            }};
        }
        macro_rules! set0 {
            ($ty:ty, $t:ty, $init:expr) => {{
                let f: $ty = self.lib.sym(function);
                let v: [$t; 1] = [$init];
                unsafe { f(c, vr.as_ptr(), 0, v.as_ptr(), 0) }
            }};
        }
        let mut out = vec![0.0f64; self.nx.max(self.nz).max(1)];
        let n_out = |which: &str| if which == "z" { self.nz } else { self.nx };
        match function {
            "fmi3SetDebugLogging" => {
                let f: fmi3SetDebugLoggingTYPE = self.lib.sym(function);
                unsafe { f(c, true, 0, ptr::null()) }
            }
            "fmi3EnterInitializationMode" => self.enter_init(),
            "fmi3DoStep" => self.do_step(),
            "fmi3ExitInitializationMode"
            | "fmi3EnterEventMode"
            | "fmi3Terminate"
            | "fmi3Reset"
            | "fmi3EnterConfigurationMode"
            | "fmi3ExitConfigurationMode"
            | "fmi3EvaluateDiscreteStates"
            | "fmi3EnterContinuousTimeMode"
            | "fmi3EnterStepMode" => self.call0(function),
            "fmi3GetFloat32" => get0!(fmi3GetFloat32TYPE, f32, 0.0),
            "fmi3GetFloat64" => get0!(fmi3GetFloat64TYPE, f64, 0.0),
            "fmi3GetInt8" => get0!(fmi3GetInt8TYPE, i8, 0),
            "fmi3GetUInt8" => get0!(fmi3GetUInt8TYPE, u8, 0),
            "fmi3GetInt16" => get0!(fmi3GetInt16TYPE, i16, 0),
            "fmi3GetUInt16" => get0!(fmi3GetUInt16TYPE, u16, 0),
            "fmi3GetInt32" => get0!(fmi3GetInt32TYPE, i32, 0),
            "fmi3GetUInt32" => get0!(fmi3GetUInt32TYPE, u32, 0),
            "fmi3GetInt64" => get0!(fmi3GetInt64TYPE, i64, 0),
            "fmi3GetUInt64" => get0!(fmi3GetUInt64TYPE, u64, 0),
            "fmi3GetBoolean" => get0!(fmi3GetBooleanTYPE, bool, false),
            "fmi3GetString" => get0!(fmi3GetStringTYPE, fmi3String, ptr::null()),
            "fmi3GetBinary" => {
                let f: fmi3GetBinaryTYPE = self.lib.sym(function);
                let mut sizes = [0usize; 1];
                let mut v: [fmi3Binary; 1] = [ptr::null()];
                unsafe { f(c, vr.as_ptr(), 0, sizes.as_mut_ptr(), v.as_mut_ptr(), 0) }
            }
            "fmi3GetClock" => {
                let f: fmi3GetClockTYPE = self.lib.sym(function);
                let mut v = [false; 1];
                unsafe { f(c, vr.as_ptr(), 0, v.as_mut_ptr()) }
            }
            "fmi3SetFloat32" => set0!(fmi3SetFloat32TYPE, f32, 0.0),
            "fmi3SetFloat64" => set0!(fmi3SetFloat64TYPE, f64, 0.0),
            "fmi3SetInt8" => set0!(fmi3SetInt8TYPE, i8, 0),
            "fmi3SetUInt8" => set0!(fmi3SetUInt8TYPE, u8, 0),
            "fmi3SetInt16" => set0!(fmi3SetInt16TYPE, i16, 0),
            "fmi3SetUInt16" => set0!(fmi3SetUInt16TYPE, u16, 0),
            "fmi3SetInt32" => set0!(fmi3SetInt32TYPE, i32, 0),
            "fmi3SetUInt32" => set0!(fmi3SetUInt32TYPE, u32, 0),
            "fmi3SetInt64" => set0!(fmi3SetInt64TYPE, i64, 0),
            "fmi3SetUInt64" => set0!(fmi3SetUInt64TYPE, u64, 0),
            "fmi3SetBoolean" => set0!(fmi3SetBooleanTYPE, bool, false),
            "fmi3SetString" => set0!(fmi3SetStringTYPE, fmi3String, c"".as_ptr()),
            "fmi3SetBinary" => {
                let f: fmi3SetBinaryTYPE = self.lib.sym(function);
                let sizes = [0usize; 1];
                let v: [fmi3Binary; 1] = [ptr::null()];
                unsafe { f(c, vr.as_ptr(), 0, sizes.as_ptr(), v.as_ptr(), 0) }
            }
            "fmi3SetClock" => {
                let f: fmi3SetClockTYPE = self.lib.sym(function);
                let v = [false; 1];
                unsafe { f(c, vr.as_ptr(), 0, v.as_ptr()) }
            }
            "fmi3GetNumberOfVariableDependencies" => {
                let f: fmi3GetNumberOfVariableDependenciesTYPE = self.lib.sym(function);
                let mut n = 0;
                unsafe { f(c, 0, &mut n) }
            }
            "fmi3GetVariableDependencies" => {
                let f: fmi3GetVariableDependenciesTYPE = self.lib.sym(function);
                let (mut a, mut b, mut d, mut k) =
                    ([0usize; 1], [0u32; 1], [0usize; 1], [0 as fmi3DependencyKind; 1]);
                unsafe {
                    f(
                        c,
                        0,
                        a.as_mut_ptr(),
                        b.as_mut_ptr(),
                        d.as_mut_ptr(),
                        k.as_mut_ptr(),
                        0,
                    )
                }
            }
            "fmi3GetFMUState" => {
                let f: fmi3GetFMUStateTYPE = self.lib.sym(function);
                let mut s: fmi3FMUState = ptr::null_mut();
                let st = unsafe { f(c, &mut s) };
                if !s.is_null() {
                    let free: fmi3FreeFMUStateTYPE = self.lib.sym("fmi3FreeFMUState");
                    unsafe { free(c, &mut s) };
                }
                st
            }
            "fmi3SetFMUState" => {
                let f: fmi3SetFMUStateTYPE = self.lib.sym(function);
                let mut s = donor.get_state();
                let st = unsafe { f(c, s) };
                let free: fmi3FreeFMUStateTYPE = self.lib.sym("fmi3FreeFMUState");
                unsafe { free(donor.c, &mut s) };
                st
            }
            "fmi3FreeFMUState" => {
                let f: fmi3FreeFMUStateTYPE = self.lib.sym(function);
                let mut s = donor.get_state();
                let st = unsafe { f(c, &mut s) };
                if !s.is_null() {
                    unsafe { f(donor.c, &mut s) };
                }
                st
            }
            "fmi3SerializedFMUStateSize" | "fmi3SerializeFMUState" => {
                let mut s = donor.get_state();
                let st = if function == "fmi3SerializedFMUStateSize" {
                    let f: fmi3SerializedFMUStateSizeTYPE = self.lib.sym(function);
                    let mut n = 0;
                    unsafe { f(c, s, &mut n) }
                } else {
                    let n = donor.serialize(s).len();
                    let f: fmi3SerializeFMUStateTYPE = self.lib.sym(function);
                    let mut bytes = vec![0u8; n];
                    unsafe { f(c, s, bytes.as_mut_ptr(), n) }
                };
                let free: fmi3FreeFMUStateTYPE = self.lib.sym("fmi3FreeFMUState");
                unsafe { free(donor.c, &mut s) };
                st
            }
            "fmi3DeserializeFMUState" => {
                let mut s = donor.get_state();
                let bytes = donor.serialize(s);
                let free: fmi3FreeFMUStateTYPE = self.lib.sym("fmi3FreeFMUState");
                unsafe { free(donor.c, &mut s) };
                let f: fmi3DeserializeFMUStateTYPE = self.lib.sym(function);
                let mut out_state: fmi3FMUState = ptr::null_mut();
                let st = unsafe { f(c, bytes.as_ptr(), bytes.len(), &mut out_state) };
                if !out_state.is_null() {
                    unsafe { free(donor.c, &mut out_state) };
                }
                st
            }
            "fmi3GetDirectionalDerivative" | "fmi3GetAdjointDerivative" => {
                let f: fmi3GetDirectionalDerivativeTYPE = self.lib.sym(function);
                let seed = [0.0f64; 1];
                let mut sens = [0.0f64; 1];
                unsafe {
                    f(
                        c,
                        vr.as_ptr(),
                        0,
                        vr.as_ptr(),
                        0,
                        seed.as_ptr(),
                        0,
                        sens.as_mut_ptr(),
                        0,
                    )
                }
            }
            "fmi3GetIntervalDecimal" => {
                let f: fmi3GetIntervalDecimalTYPE = self.lib.sym(function);
                let (mut a, mut q) = ([0.0f64; 1], [0 as fmi3IntervalQualifier; 1]);
                unsafe { f(c, vr.as_ptr(), 0, a.as_mut_ptr(), q.as_mut_ptr()) }
            }
            "fmi3GetIntervalFraction" => {
                let f: fmi3GetIntervalFractionTYPE = self.lib.sym(function);
                let (mut a, mut b, mut q) = ([0u64; 1], [0u64; 1], [0 as fmi3IntervalQualifier; 1]);
                unsafe { f(c, vr.as_ptr(), 0, a.as_mut_ptr(), b.as_mut_ptr(), q.as_mut_ptr()) }
            }
            "fmi3GetShiftDecimal" => {
                let f: fmi3GetShiftDecimalTYPE = self.lib.sym(function);
                let mut a = [0.0f64; 1];
                unsafe { f(c, vr.as_ptr(), 0, a.as_mut_ptr()) }
            }
            "fmi3GetShiftFraction" => {
                let f: fmi3GetShiftFractionTYPE = self.lib.sym(function);
                let (mut a, mut b) = ([0u64; 1], [0u64; 1]);
                unsafe { f(c, vr.as_ptr(), 0, a.as_mut_ptr(), b.as_mut_ptr()) }
            }
            "fmi3SetIntervalDecimal" | "fmi3SetShiftDecimal" => {
                let f: fmi3SetIntervalDecimalTYPE = self.lib.sym(function);
                let a = [0.0f64; 1];
                unsafe { f(c, vr.as_ptr(), 0, a.as_ptr()) }
            }
            "fmi3SetIntervalFraction" | "fmi3SetShiftFraction" => {
                let f: fmi3SetIntervalFractionTYPE = self.lib.sym(function);
                let (a, b) = ([0u64; 1], [1u64; 1]);
                unsafe { f(c, vr.as_ptr(), 0, a.as_ptr(), b.as_ptr()) }
            }
            "fmi3UpdateDiscreteStates" => {
                let f: fmi3UpdateDiscreteStatesTYPE = self.lib.sym(function);
                let (mut a, mut b, mut d, mut e, mut g, mut t) = (false, false, false, false, false, 0.0);
                unsafe { f(c, &mut a, &mut b, &mut d, &mut e, &mut g, &mut t) }
            }
            "fmi3CompletedIntegratorStep" => {
                let f: fmi3CompletedIntegratorStepTYPE = self.lib.sym(function);
                let (mut a, mut b) = (false, false);
                unsafe { f(c, true, &mut a, &mut b) }
            }
            "fmi3SetTime" => {
                let f: fmi3SetTimeTYPE = self.lib.sym(function);
                unsafe { f(c, 0.0) }
            }
            "fmi3SetContinuousStates" => {
                // Set the states the instance has (read first where legal; else zeros).
                let f: fmi3SetContinuousStatesTYPE = self.lib.sym(function);
                let x = vec![0.0f64; self.nx.max(1)];
                unsafe { f(c, x.as_ptr(), self.nx) }
            }
            "fmi3GetContinuousStateDerivatives"
            | "fmi3GetContinuousStates"
            | "fmi3GetNominalsOfContinuousStates"
            | "fmi3GetEventIndicators" => {
                let f: fmi3GetContinuousStatesTYPE = self.lib.sym(function);
                let n = n_out(if function == "fmi3GetEventIndicators" {
                    "z"
                } else {
                    "x"
                });
                unsafe { f(c, out.as_mut_ptr(), n) }
            }
            "fmi3GetNumberOfEventIndicators" | "fmi3GetNumberOfContinuousStates" => {
                let f: fmi3GetNumberOfEventIndicatorsTYPE = self.lib.sym(function);
                let mut n = 0;
                unsafe { f(c, &mut n) }
            }
            "fmi3GetOutputDerivatives" => {
                let f: fmi3GetOutputDerivativesTYPE = self.lib.sym(function);
                let orders = [1i32; 1];
                let mut v = [0.0f64; 1];
                unsafe { f(c, vr.as_ptr(), 0, orders.as_ptr(), v.as_mut_ptr(), 0) }
            }
            "fmi3ActivateModelPartition" => {
                let f: fmi3ActivateModelPartitionTYPE = self.lib.sym(function);
                unsafe { f(c, 0, 0.0) }
            }
            other => panic!("no call for {other}"),
        }
    }

    fn messages(&self) -> Vec<String> {
        std::mem::take(&mut self.log.0.lock().unwrap())
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        if !self.c.is_null() {
            let f: fmi3FreeInstanceTYPE = self.lib.sym("fmi3FreeInstance");
            unsafe { f(self.c) };
        }
    }
}

fn status_name(s: fmi3Status) -> &'static str {
    const NAMES: [&str; 5] = ["fmi3OK", "fmi3Warning", "fmi3Discard", "fmi3Error", "fmi3Fatal"];
    usize::try_from(s)
        .ok()
        .and_then(|k| NAMES.get(k))
        .copied()
        .unwrap_or("an unknown status")
}

/// Runs the matrix for one binary and interface; returns the number of calls checked and the
/// disagreements (empty when the binary follows the oracle).
fn matrix(identifier: &str, iface: Iface) -> (usize, usize, Vec<String>) {
    let lib = open(identifier);
    let states = if iface == Iface::Me { ME_STATES } else { CS_STATES };
    let donor = Inst::new(&lib, iface).to(iface, Initialization);
    check_not_offered(identifier);
    let mut checked = 0;
    let mut strict = 0;
    let mut wrong = Vec::new();
    for &s in states {
        for &function in FUNCTIONS {
            if std::env::var_os("FMI3_MATRIX_TRACE").is_some() {
                eprintln!("{identifier} {iface:?} {s:?} {function}");
            }
            let i = Inst::new(&lib, iface).to(iface, s);
            let status = i.call(function, &donor);
            let log = i.messages();
            // Refused for the state or the interface ...
            let by_state = status == fmi3Error
                && log
                    .iter()
                    .any(|m| m.contains("illegal call sequence") || m.contains("instantiated for"));
            // ... or, for a function this FMU does not offer at all, by that reason.
            let unsupported =
                status == fmi3Error && log.iter().any(|m| m.contains("not supported by this FMU"));
            let cell = expected(function, iface, s);
            strict += usize::from(cell != Either);
            let answered = status != fmi3Fatal && (status <= fmi3Warning || !log.is_empty());
            let offered = not_offered(identifier, function).is_none();
            let exception = LEGAL_BUT_ERROR
                .iter()
                .find(|&&(f, i, st, _, _)| f == function && i == iface && st == s);
            let ok = match cell {
                Either => answered,
                // Not offered: refused in every state the standard would allow it in, too.
                _ if !offered => by_state || unsupported,
                Legal => match exception {
                    None => status <= fmi3Warning,
                    Some(&(_, _, _, message, _)) => {
                        status == fmi3Error && log.iter().any(|m| m.contains(message))
                    }
                },
                Refused => by_state,
            };
            if !ok {
                wrong.push(format!(
                    "{identifier} {iface:?} {function} in {s:?}: the oracle says {cell:?}, the binary returned {} (log: {log:?})",
                    status_name(status)
                ));
            }
            checked += 1;
        }
        // fmi3FreeInstance in this state: returns, and the binary stays usable.
        let mut i = Inst::new(&lib, iface).to(iface, s);
        let f: fmi3FreeInstanceTYPE = lib.sym("fmi3FreeInstance");
        unsafe { f(i.c) };
        i.c = ptr::null_mut();
        checked += 1;
    }
    eprintln!("{identifier} {iface:?}: {checked} calls, {strict} of them against a Legal/Refused cell");
    (checked, strict, wrong)
}

/// Calls of the two Co-Simulation matrices held to a Legal or Refused cell (of 710).
const CS_STRICT: usize = 474;
/// Calls of the Model Exchange matrix held to a Legal or Refused cell (of 426).
const ME_STRICT: usize = 305;

/// Seen to fail: with `expected` saying fmi3DoStep is legal in Initialization Mode, the CS
/// matrices report that one cell per binary ("the oracle says Legal, the binary returned
/// fmi3Error (log: [\"fmi3DoStep: illegal call sequence: not allowed in Initialization Mode\"])").
#[test]
fn co_simulation_state_matrix_of_both_binaries() {
    let mut total = 0;
    let mut strict = 0;
    let mut wrong = Vec::new();
    for id in ["ehra_plant", "ehra_controller"] {
        let (n, k, w) = matrix(id, Iface::Cs);
        total += n;
        strict += k;
        wrong.extend(w);
    }
    assert!(
        wrong.is_empty(),
        "{} disagreements:\n{}",
        wrong.len(),
        wrong.join("\n")
    );
    // 70 functions and fmi3FreeInstance in 5 states, for two binaries.
    assert_eq!(total, 2 * 5 * (FUNCTIONS.len() + 1));
    // The cells held to Legal/Refused (the rest are Either): pinned, so that a cell moved to
    // Either shows up here.
    assert_eq!(
        strict, CS_STRICT,
        "strict cells of the two Co-Simulation matrices"
    );
    eprintln!("FMI 3.0 Co-Simulation state matrix: {total} calls checked, {strict} strictly");
}

/// Seen to fail with `expected` allowing fmi3SetContinuousStates in Event Mode.
#[test]
fn model_exchange_state_matrix_of_the_plant() {
    let (n, strict, wrong) = matrix("ehra_plant", Iface::Me);
    assert!(
        wrong.is_empty(),
        "{} disagreements:\n{}",
        wrong.len(),
        wrong.join("\n")
    );
    assert_eq!(n, 6 * (FUNCTIONS.len() + 1));
    assert_eq!(strict, ME_STRICT, "strict cells of the Model Exchange matrix");
    eprintln!("FMI 3.0 Model Exchange state matrix: {n} calls checked, {strict} strictly");
}
