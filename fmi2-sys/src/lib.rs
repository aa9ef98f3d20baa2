//! FMI 2.0 C types, written by hand from the standard's headers
//! (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`), and checked against those headers as the pinned
//! fmpy ships them by `tests/c_headers.rs` (type sizes and layouts, enum values, and the signature
//! of every function, Model Exchange included).
//!
//! Nothing here is `unsafe` to *declare*; using the raw pointers is the
//! business of the export shim (`fmi2`) and of the master's loader (`harness`).
//! Enumerations of the C API are plain integer aliases with constants, never Rust
//! enums: a master may pass any integer, and turning an unknown value into a Rust
//! enum would be undefined behaviour.

#![allow(non_camel_case_types, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_uint, c_void};

#[cfg(feature = "loader")]
pub mod loader;

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2Status` (a C enum, passed as `int`).
pub type fmi2Status = c_int;
pub const fmi2OK: fmi2Status = 0;
pub const fmi2Warning: fmi2Status = 1;
pub const fmi2Discard: fmi2Status = 2;
pub const fmi2Error: fmi2Status = 3;
pub const fmi2Fatal: fmi2Status = 4;
pub const fmi2Pending: fmi2Status = 5;

/// `fmi2Type`.
pub type fmi2Type = c_int;
pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;

/// `fmi2StatusKind`.
pub type fmi2StatusKind = c_int;
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

/// The master's logger. It is C-variadic: `message` is a printf format.
/// Callers from Rust always pass `"%s"` as the format and the text as the one argument,
/// so that a `%` inside a message can never be read as a conversion.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        component_environment: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    ),
>;
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
pub type fmi2StepFinished =
    Option<unsafe extern "C" fn(component_environment: fmi2ComponentEnvironment, status: fmi2Status)>;

#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocate_memory: fmi2CallbackAllocateMemory,
    pub free_memory: fmi2CallbackFreeMemory,
    pub step_finished: fmi2StepFinished,
    pub component_environment: fmi2ComponentEnvironment,
}

/// Platform string returned by `fmi2GetTypesPlatform`.
pub const fmi2TypesPlatform: &std::ffi::CStr = c"default";
/// Version string returned by `fmi2GetVersion`.
pub const fmi2Version: &std::ffi::CStr = c"2.0";

/// `fmi2EventInfo` (Model Exchange: the outcome of `fmi2NewDiscreteStates`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct fmi2EventInfo {
    pub new_discrete_states_needed: fmi2Boolean,
    pub terminate_simulation: fmi2Boolean,
    pub nominals_of_continuous_states_changed: fmi2Boolean,
    pub values_of_continuous_states_changed: fmi2Boolean,
    pub next_event_time_defined: fmi2Boolean,
    pub next_event_time: fmi2Real,
}

/// One function of the C API as declared here: its name, and the Rust spelling of its return
/// type (`None`: void) and parameter types. `tests/c_headers.rs` compiles these against the
/// standard's own `fmi2FunctionTypes.h`.
#[derive(Debug, Clone, Copy)]
pub struct Signature {
    pub name: &'static str,
    pub returns: Option<&'static str>,
    pub params: &'static [&'static str],
}

/// `NAMETYPE = NAME(params) -> ret;` declares `pub type NAMETYPE = unsafe extern "C" fn(params) -> ret`
/// and records the signature in [`SIGNATURES`]: the types used and the types checked against the
/// standard's header are the same tokens.
macro_rules! functions {
    ($( $alias:ident = $name:ident ($($param:ident : $ty:ty),* $(,)?) $(-> $ret:ty)?; )*) => {
        $(
            #[doc = concat!("`", stringify!($name), "`")]
            pub type $alias = unsafe extern "C" fn($($param: $ty),*) $(-> $ret)?;
        )*
        /// Every function of the FMI 2.0 C API (common, Co-Simulation, Model Exchange), in the
        /// order of the standard's `fmi2FunctionTypes.h`.
        pub const SIGNATURES: &[Signature] = &[$(Signature {
            name: stringify!($name),
            returns: functions!(@ret $($ret)?),
            params: &[$(stringify!($ty)),*],
        }),*];
    };
    (@ret) => { None };
    (@ret $ret:ty) => { Some(stringify!($ret)) };
}

functions! {
    fmi2GetTypesPlatformTYPE = fmi2GetTypesPlatform() -> *const c_char;
    fmi2GetVersionTYPE = fmi2GetVersion() -> *const c_char;
    fmi2SetDebugLoggingTYPE = fmi2SetDebugLogging(
        c: fmi2Component, logging_on: fmi2Boolean, n_categories: usize, categories: *const fmi2String,
    ) -> fmi2Status;
    fmi2InstantiateTYPE = fmi2Instantiate(
        instance_name: fmi2String,
        fmu_type: fmi2Type,
        fmu_guid: fmi2String,
        fmu_resource_location: fmi2String,
        functions: *const fmi2CallbackFunctions,
        visible: fmi2Boolean,
        logging_on: fmi2Boolean,
    ) -> fmi2Component;
    fmi2FreeInstanceTYPE = fmi2FreeInstance(c: fmi2Component);
    fmi2SetupExperimentTYPE = fmi2SetupExperiment(
        c: fmi2Component,
        tolerance_defined: fmi2Boolean,
        tolerance: fmi2Real,
        start_time: fmi2Real,
        stop_time_defined: fmi2Boolean,
        stop_time: fmi2Real,
    ) -> fmi2Status;
    fmi2EnterInitializationModeTYPE = fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status;
    fmi2ExitInitializationModeTYPE = fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status;
    fmi2TerminateTYPE = fmi2Terminate(c: fmi2Component) -> fmi2Status;
    fmi2ResetTYPE = fmi2Reset(c: fmi2Component) -> fmi2Status;
    fmi2GetRealTYPE = fmi2GetReal(
        c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real,
    ) -> fmi2Status;
    fmi2GetIntegerTYPE = fmi2GetInteger(
        c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer,
    ) -> fmi2Status;
    fmi2GetBooleanTYPE = fmi2GetBoolean(
        c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean,
    ) -> fmi2Status;
    fmi2GetStringTYPE = fmi2GetString(
        c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String,
    ) -> fmi2Status;
    fmi2SetRealTYPE = fmi2SetReal(
        c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real,
    ) -> fmi2Status;
    fmi2SetIntegerTYPE = fmi2SetInteger(
        c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer,
    ) -> fmi2Status;
    fmi2SetBooleanTYPE = fmi2SetBoolean(
        c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean,
    ) -> fmi2Status;
    fmi2SetStringTYPE = fmi2SetString(
        c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String,
    ) -> fmi2Status;
    fmi2GetFMUstateTYPE = fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status;
    fmi2SetFMUstateTYPE = fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status;
    fmi2FreeFMUstateTYPE = fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status;
    fmi2SerializedFMUstateSizeTYPE = fmi2SerializedFMUstateSize(
        c: fmi2Component, state: fmi2FMUstate, size: *mut usize,
    ) -> fmi2Status;
    fmi2SerializeFMUstateTYPE = fmi2SerializeFMUstate(
        c: fmi2Component, state: fmi2FMUstate, serialized: *mut fmi2Byte, size: usize,
    ) -> fmi2Status;
    fmi2DeSerializeFMUstateTYPE = fmi2DeSerializeFMUstate(
        c: fmi2Component, serialized: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate,
    ) -> fmi2Status;
    fmi2GetDirectionalDerivativeTYPE = fmi2GetDirectionalDerivative(
        c: fmi2Component,
        v_unknown_ref: *const fmi2ValueReference,
        n_unknown: usize,
        v_known_ref: *const fmi2ValueReference,
        n_known: usize,
        dv_known: *const fmi2Real,
        dv_unknown: *mut fmi2Real,
    ) -> fmi2Status;
    fmi2EnterEventModeTYPE = fmi2EnterEventMode(c: fmi2Component) -> fmi2Status;
    fmi2NewDiscreteStatesTYPE = fmi2NewDiscreteStates(c: fmi2Component, event_info: *mut fmi2EventInfo) -> fmi2Status;
    fmi2EnterContinuousTimeModeTYPE = fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status;
    fmi2CompletedIntegratorStepTYPE = fmi2CompletedIntegratorStep(
        c: fmi2Component,
        no_set_fmu_state_prior_to_current_point: fmi2Boolean,
        enter_event_mode: *mut fmi2Boolean,
        terminate_simulation: *mut fmi2Boolean,
    ) -> fmi2Status;
    fmi2SetTimeTYPE = fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status;
    fmi2SetContinuousStatesTYPE = fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status;
    fmi2GetDerivativesTYPE = fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status;
    fmi2GetEventIndicatorsTYPE = fmi2GetEventIndicators(
        c: fmi2Component, event_indicators: *mut fmi2Real, ni: usize,
    ) -> fmi2Status;
    fmi2GetContinuousStatesTYPE = fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status;
    fmi2GetNominalsOfContinuousStatesTYPE = fmi2GetNominalsOfContinuousStates(
        c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize,
    ) -> fmi2Status;
    fmi2SetRealInputDerivativesTYPE = fmi2SetRealInputDerivatives(
        c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *const fmi2Real,
    ) -> fmi2Status;
    fmi2GetRealOutputDerivativesTYPE = fmi2GetRealOutputDerivatives(
        c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *mut fmi2Real,
    ) -> fmi2Status;
    fmi2DoStepTYPE = fmi2DoStep(
        c: fmi2Component,
        current_communication_point: fmi2Real,
        communication_step_size: fmi2Real,
        no_set_fmu_state_prior_to_current_point: fmi2Boolean,
    ) -> fmi2Status;
    fmi2CancelStepTYPE = fmi2CancelStep(c: fmi2Component) -> fmi2Status;
    fmi2GetStatusTYPE = fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status;
    fmi2GetRealStatusTYPE = fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status;
    fmi2GetIntegerStatusTYPE = fmi2GetIntegerStatus(
        c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Integer,
    ) -> fmi2Status;
    fmi2GetBooleanStatusTYPE = fmi2GetBooleanStatus(
        c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean,
    ) -> fmi2Status;
    fmi2GetStringStatusTYPE = fmi2GetStringStatus(
        c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2String,
    ) -> fmi2Status;
}

/// Every common and Co-Simulation function name, in the order of the standard's header.
/// A Co-Simulation FMU exports all of them; a master may resolve them all up front.
pub const COSIMULATION_FUNCTIONS: &[&str] = &[
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// Every Model Exchange function name, in the order of the standard's header. An FMU that offers
/// Model Exchange exports these beside [`COSIMULATION_FUNCTIONS`].
pub const MODEL_EXCHANGE_FUNCTIONS: &[&str] = &[
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// Human-readable name of a status value (any integer).
pub fn status_name(status: fmi2Status) -> &'static str {
    match status {
        fmi2OK => "fmi2OK",
        fmi2Warning => "fmi2Warning",
        fmi2Discard => "fmi2Discard",
        fmi2Error => "fmi2Error",
        fmi2Fatal => "fmi2Fatal",
        fmi2Pending => "fmi2Pending",
        _ => "unknown fmi2Status",
    }
}

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
