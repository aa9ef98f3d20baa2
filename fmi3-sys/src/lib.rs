//! FMI 3.0 C types, written by hand from the standard (`fmi3PlatformTypes.h`,
//! `fmi3FunctionTypes.h` of FMI 3.0.x), and checked against those headers as the pinned fmpy
//! ships them by `tests/c_headers.rs`: type sizes, enum values, callback types and the signature
//! of every function (common, Model Exchange, Co-Simulation, Scheduled Execution).
//!
//! As in `fmi2-sys`, C enumerations are integer aliases with constants, never Rust enums: an
//! importer may pass any integer. `fmi3Boolean` is C's `bool` (one byte); an FMU reading an
//! array of booleans from an importer reads bytes and treats every non-zero byte as true (see the
//! `fmi3` adapter), so no byte value can be undefined behaviour on the Rust side.

#![allow(non_camel_case_types, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_void};

#[cfg(feature = "loader")]
pub mod loader;

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C `bool`.
pub type fmi3Boolean = bool;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
/// C `bool`.
pub type fmi3Clock = bool;

pub const fmi3True: fmi3Boolean = true;
pub const fmi3False: fmi3Boolean = false;
pub const fmi3ClockActive: fmi3Clock = true;
pub const fmi3ClockInactive: fmi3Clock = false;

/// `fmi3Status` (a C enum, passed as `int`).
pub type fmi3Status = c_int;
pub const fmi3OK: fmi3Status = 0;
pub const fmi3Warning: fmi3Status = 1;
pub const fmi3Discard: fmi3Status = 2;
pub const fmi3Error: fmi3Status = 3;
pub const fmi3Fatal: fmi3Status = 4;

/// `fmi3DependencyKind`.
pub type fmi3DependencyKind = c_int;
pub const fmi3Independent: fmi3DependencyKind = 0;
pub const fmi3Constant: fmi3DependencyKind = 1;
pub const fmi3Fixed: fmi3DependencyKind = 2;
pub const fmi3Tunable: fmi3DependencyKind = 3;
pub const fmi3Discrete: fmi3DependencyKind = 4;
pub const fmi3Dependent: fmi3DependencyKind = 5;

/// `fmi3IntervalQualifier`.
pub type fmi3IntervalQualifier = c_int;
pub const fmi3IntervalNotYetKnown: fmi3IntervalQualifier = 0;
pub const fmi3IntervalUnchanged: fmi3IntervalQualifier = 1;
pub const fmi3IntervalChanged: fmi3IntervalQualifier = 2;

/// The importer's logger. Unlike FMI 2.0's it is not variadic: `message` is plain text.
pub type fmi3LogMessageCallback = Option<
    unsafe extern "C" fn(
        instance_environment: fmi3InstanceEnvironment,
        status: fmi3Status,
        category: fmi3String,
        message: fmi3String,
    ),
>;
pub type fmi3ClockUpdateCallback =
    Option<unsafe extern "C" fn(instance_environment: fmi3InstanceEnvironment)>;
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        instance_environment: fmi3InstanceEnvironment,
        intermediate_update_time: fmi3Float64,
        intermediate_variable_set_requested: fmi3Boolean,
        intermediate_variable_get_allowed: fmi3Boolean,
        intermediate_step_finished: fmi3Boolean,
        can_return_early: fmi3Boolean,
        early_return_requested: *mut fmi3Boolean,
        early_return_time: *mut fmi3Float64,
    ),
>;
/// C declares these with an empty parameter list `()`; they are called with no arguments.
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// Version string returned by `fmi3GetVersion`.
pub const fmi3Version: &std::ffi::CStr = c"3.0";

/// One function of the C API as declared here: its name, and the Rust spelling of its return
/// type (`None`: void) and parameter types. `tests/c_headers.rs` compiles these against the
/// standard's own `fmi3FunctionTypes.h`.
#[derive(Debug, Clone, Copy)]
pub struct Signature {
    pub name: &'static str,
    pub returns: Option<&'static str>,
    pub params: &'static [&'static str],
}

/// `NAMETYPE = NAME(params) -> ret;` declares `pub type NAMETYPE = unsafe extern "C" fn(params) -> ret`
/// (the function-pointer type; the header's `NAMETYPE` is the function type itself) and records
/// the signature in [`SIGNATURES`]: the types used and the types checked are the same tokens.
macro_rules! functions {
    ($( $alias:ident = $name:ident ($($param:ident : $ty:ty),* $(,)?) $(-> $ret:ty)?; )*) => {
        $(
            #[doc = concat!("`", stringify!($name), "`")]
            pub type $alias = unsafe extern "C" fn($($param: $ty),*) $(-> $ret)?;
        )*
        /// Every function of the FMI 3.0 C API, in the order of the standard's `fmi3FunctionTypes.h`.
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
    // ---- common functions
    fmi3GetVersionTYPE = fmi3GetVersion() -> *const c_char;
    fmi3SetDebugLoggingTYPE = fmi3SetDebugLogging(
        instance: fmi3Instance, logging_on: fmi3Boolean, n_categories: usize, categories: *const fmi3String,
    ) -> fmi3Status;
    fmi3InstantiateModelExchangeTYPE = fmi3InstantiateModelExchange(
        instance_name: fmi3String,
        instantiation_token: fmi3String,
        resource_path: fmi3String,
        visible: fmi3Boolean,
        logging_on: fmi3Boolean,
        instance_environment: fmi3InstanceEnvironment,
        log_message: fmi3LogMessageCallback,
    ) -> fmi3Instance;
    fmi3InstantiateCoSimulationTYPE = fmi3InstantiateCoSimulation(
        instance_name: fmi3String,
        instantiation_token: fmi3String,
        resource_path: fmi3String,
        visible: fmi3Boolean,
        logging_on: fmi3Boolean,
        event_mode_used: fmi3Boolean,
        early_return_allowed: fmi3Boolean,
        required_intermediate_variables: *const fmi3ValueReference,
        n_required_intermediate_variables: usize,
        instance_environment: fmi3InstanceEnvironment,
        log_message: fmi3LogMessageCallback,
        intermediate_update: fmi3IntermediateUpdateCallback,
    ) -> fmi3Instance;
    fmi3InstantiateScheduledExecutionTYPE = fmi3InstantiateScheduledExecution(
        instance_name: fmi3String,
        instantiation_token: fmi3String,
        resource_path: fmi3String,
        visible: fmi3Boolean,
        logging_on: fmi3Boolean,
        instance_environment: fmi3InstanceEnvironment,
        log_message: fmi3LogMessageCallback,
        clock_update: fmi3ClockUpdateCallback,
        lock_preemption: fmi3LockPreemptionCallback,
        unlock_preemption: fmi3UnlockPreemptionCallback,
    ) -> fmi3Instance;
    fmi3FreeInstanceTYPE = fmi3FreeInstance(instance: fmi3Instance);
    fmi3EnterInitializationModeTYPE = fmi3EnterInitializationMode(
        instance: fmi3Instance,
        tolerance_defined: fmi3Boolean,
        tolerance: fmi3Float64,
        start_time: fmi3Float64,
        stop_time_defined: fmi3Boolean,
        stop_time: fmi3Float64,
    ) -> fmi3Status;
    fmi3ExitInitializationModeTYPE = fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status;
    fmi3EnterEventModeTYPE = fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status;
    fmi3TerminateTYPE = fmi3Terminate(instance: fmi3Instance) -> fmi3Status;
    fmi3ResetTYPE = fmi3Reset(instance: fmi3Instance) -> fmi3Status;
    // ---- getters
    fmi3GetFloat32TYPE = fmi3GetFloat32(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float32, n_values: usize,
    ) -> fmi3Status;
    fmi3GetFloat64TYPE = fmi3GetFloat64(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float64, n_values: usize,
    ) -> fmi3Status;
    fmi3GetInt8TYPE = fmi3GetInt8(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int8, n_values: usize,
    ) -> fmi3Status;
    fmi3GetUInt8TYPE = fmi3GetUInt8(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt8, n_values: usize,
    ) -> fmi3Status;
    fmi3GetInt16TYPE = fmi3GetInt16(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int16, n_values: usize,
    ) -> fmi3Status;
    fmi3GetUInt16TYPE = fmi3GetUInt16(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt16, n_values: usize,
    ) -> fmi3Status;
    fmi3GetInt32TYPE = fmi3GetInt32(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int32, n_values: usize,
    ) -> fmi3Status;
    fmi3GetUInt32TYPE = fmi3GetUInt32(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt32, n_values: usize,
    ) -> fmi3Status;
    fmi3GetInt64TYPE = fmi3GetInt64(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int64, n_values: usize,
    ) -> fmi3Status;
    fmi3GetUInt64TYPE = fmi3GetUInt64(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt64, n_values: usize,
    ) -> fmi3Status;
    fmi3GetBooleanTYPE = fmi3GetBoolean(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Boolean, n_values: usize,
    ) -> fmi3Status;
    fmi3GetStringTYPE = fmi3GetString(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3String, n_values: usize,
    ) -> fmi3Status;
    fmi3GetBinaryTYPE = fmi3GetBinary(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        value_sizes: *mut usize,
        values: *mut fmi3Binary,
        n_values: usize,
    ) -> fmi3Status;
    fmi3GetClockTYPE = fmi3GetClock(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Clock,
    ) -> fmi3Status;
    // ---- setters
    fmi3SetFloat32TYPE = fmi3SetFloat32(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float32, n_values: usize,
    ) -> fmi3Status;
    fmi3SetFloat64TYPE = fmi3SetFloat64(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float64, n_values: usize,
    ) -> fmi3Status;
    fmi3SetInt8TYPE = fmi3SetInt8(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int8, n_values: usize,
    ) -> fmi3Status;
    fmi3SetUInt8TYPE = fmi3SetUInt8(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt8, n_values: usize,
    ) -> fmi3Status;
    fmi3SetInt16TYPE = fmi3SetInt16(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int16, n_values: usize,
    ) -> fmi3Status;
    fmi3SetUInt16TYPE = fmi3SetUInt16(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt16, n_values: usize,
    ) -> fmi3Status;
    fmi3SetInt32TYPE = fmi3SetInt32(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int32, n_values: usize,
    ) -> fmi3Status;
    fmi3SetUInt32TYPE = fmi3SetUInt32(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt32, n_values: usize,
    ) -> fmi3Status;
    fmi3SetInt64TYPE = fmi3SetInt64(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int64, n_values: usize,
    ) -> fmi3Status;
    fmi3SetUInt64TYPE = fmi3SetUInt64(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt64, n_values: usize,
    ) -> fmi3Status;
    fmi3SetBooleanTYPE = fmi3SetBoolean(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Boolean, n_values: usize,
    ) -> fmi3Status;
    fmi3SetStringTYPE = fmi3SetString(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3String, n_values: usize,
    ) -> fmi3Status;
    fmi3SetBinaryTYPE = fmi3SetBinary(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        value_sizes: *const usize,
        values: *const fmi3Binary,
        n_values: usize,
    ) -> fmi3Status;
    fmi3SetClockTYPE = fmi3SetClock(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Clock,
    ) -> fmi3Status;
    // ---- variable dependencies
    fmi3GetNumberOfVariableDependenciesTYPE = fmi3GetNumberOfVariableDependencies(
        instance: fmi3Instance, value_reference: fmi3ValueReference, n_dependencies: *mut usize,
    ) -> fmi3Status;
    fmi3GetVariableDependenciesTYPE = fmi3GetVariableDependencies(
        instance: fmi3Instance,
        dependent: fmi3ValueReference,
        element_indices_of_dependent: *mut usize,
        independents: *mut fmi3ValueReference,
        element_indices_of_independents: *mut usize,
        dependency_kinds: *mut fmi3DependencyKind,
        n_dependencies: usize,
    ) -> fmi3Status;
    // ---- FMU state
    fmi3GetFMUStateTYPE = fmi3GetFMUState(instance: fmi3Instance, fmu_state: *mut fmi3FMUState) -> fmi3Status;
    fmi3SetFMUStateTYPE = fmi3SetFMUState(instance: fmi3Instance, fmu_state: fmi3FMUState) -> fmi3Status;
    fmi3FreeFMUStateTYPE = fmi3FreeFMUState(instance: fmi3Instance, fmu_state: *mut fmi3FMUState) -> fmi3Status;
    fmi3SerializedFMUStateSizeTYPE = fmi3SerializedFMUStateSize(
        instance: fmi3Instance, fmu_state: fmi3FMUState, size: *mut usize,
    ) -> fmi3Status;
    fmi3SerializeFMUStateTYPE = fmi3SerializeFMUState(
        instance: fmi3Instance, fmu_state: fmi3FMUState, serialized_state: *mut fmi3Byte, size: usize,
    ) -> fmi3Status;
    fmi3DeserializeFMUStateTYPE = fmi3DeserializeFMUState(
        instance: fmi3Instance, serialized_state: *const fmi3Byte, size: usize, fmu_state: *mut fmi3FMUState,
    ) -> fmi3Status;
    // ---- partial derivatives
    fmi3GetDirectionalDerivativeTYPE = fmi3GetDirectionalDerivative(
        instance: fmi3Instance,
        unknowns: *const fmi3ValueReference,
        n_unknowns: usize,
        knowns: *const fmi3ValueReference,
        n_knowns: usize,
        seed: *const fmi3Float64,
        n_seed: usize,
        sensitivity: *mut fmi3Float64,
        n_sensitivity: usize,
    ) -> fmi3Status;
    fmi3GetAdjointDerivativeTYPE = fmi3GetAdjointDerivative(
        instance: fmi3Instance,
        unknowns: *const fmi3ValueReference,
        n_unknowns: usize,
        knowns: *const fmi3ValueReference,
        n_knowns: usize,
        seed: *const fmi3Float64,
        n_seed: usize,
        sensitivity: *mut fmi3Float64,
        n_sensitivity: usize,
    ) -> fmi3Status;
    // ---- configuration mode and clocks
    fmi3EnterConfigurationModeTYPE = fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status;
    fmi3ExitConfigurationModeTYPE = fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status;
    fmi3GetIntervalDecimalTYPE = fmi3GetIntervalDecimal(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        intervals: *mut fmi3Float64,
        qualifiers: *mut fmi3IntervalQualifier,
    ) -> fmi3Status;
    fmi3GetIntervalFractionTYPE = fmi3GetIntervalFraction(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        counters: *mut fmi3UInt64,
        resolutions: *mut fmi3UInt64,
        qualifiers: *mut fmi3IntervalQualifier,
    ) -> fmi3Status;
    fmi3GetShiftDecimalTYPE = fmi3GetShiftDecimal(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, shifts: *mut fmi3Float64,
    ) -> fmi3Status;
    fmi3GetShiftFractionTYPE = fmi3GetShiftFraction(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        counters: *mut fmi3UInt64,
        resolutions: *mut fmi3UInt64,
    ) -> fmi3Status;
    fmi3SetIntervalDecimalTYPE = fmi3SetIntervalDecimal(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, intervals: *const fmi3Float64,
    ) -> fmi3Status;
    fmi3SetIntervalFractionTYPE = fmi3SetIntervalFraction(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        counters: *const fmi3UInt64,
        resolutions: *const fmi3UInt64,
    ) -> fmi3Status;
    fmi3SetShiftDecimalTYPE = fmi3SetShiftDecimal(
        instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, shifts: *const fmi3Float64,
    ) -> fmi3Status;
    fmi3SetShiftFractionTYPE = fmi3SetShiftFraction(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        counters: *const fmi3UInt64,
        resolutions: *const fmi3UInt64,
    ) -> fmi3Status;
    fmi3EvaluateDiscreteStatesTYPE = fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status;
    fmi3UpdateDiscreteStatesTYPE = fmi3UpdateDiscreteStates(
        instance: fmi3Instance,
        discrete_states_need_update: *mut fmi3Boolean,
        terminate_simulation: *mut fmi3Boolean,
        nominals_of_continuous_states_changed: *mut fmi3Boolean,
        values_of_continuous_states_changed: *mut fmi3Boolean,
        next_event_time_defined: *mut fmi3Boolean,
        next_event_time: *mut fmi3Float64,
    ) -> fmi3Status;
    // ---- Model Exchange
    fmi3EnterContinuousTimeModeTYPE = fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status;
    fmi3CompletedIntegratorStepTYPE = fmi3CompletedIntegratorStep(
        instance: fmi3Instance,
        no_set_fmu_state_prior_to_current_point: fmi3Boolean,
        enter_event_mode: *mut fmi3Boolean,
        terminate_simulation: *mut fmi3Boolean,
    ) -> fmi3Status;
    fmi3SetTimeTYPE = fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status;
    fmi3SetContinuousStatesTYPE = fmi3SetContinuousStates(
        instance: fmi3Instance, continuous_states: *const fmi3Float64, n_continuous_states: usize,
    ) -> fmi3Status;
    fmi3GetContinuousStateDerivativesTYPE = fmi3GetContinuousStateDerivatives(
        instance: fmi3Instance, derivatives: *mut fmi3Float64, n_continuous_states: usize,
    ) -> fmi3Status;
    fmi3GetEventIndicatorsTYPE = fmi3GetEventIndicators(
        instance: fmi3Instance, event_indicators: *mut fmi3Float64, n_event_indicators: usize,
    ) -> fmi3Status;
    fmi3GetContinuousStatesTYPE = fmi3GetContinuousStates(
        instance: fmi3Instance, continuous_states: *mut fmi3Float64, n_continuous_states: usize,
    ) -> fmi3Status;
    fmi3GetNominalsOfContinuousStatesTYPE = fmi3GetNominalsOfContinuousStates(
        instance: fmi3Instance, nominals: *mut fmi3Float64, n_continuous_states: usize,
    ) -> fmi3Status;
    fmi3GetNumberOfEventIndicatorsTYPE = fmi3GetNumberOfEventIndicators(
        instance: fmi3Instance, n_event_indicators: *mut usize,
    ) -> fmi3Status;
    fmi3GetNumberOfContinuousStatesTYPE = fmi3GetNumberOfContinuousStates(
        instance: fmi3Instance, n_continuous_states: *mut usize,
    ) -> fmi3Status;
    // ---- Co-Simulation
    fmi3EnterStepModeTYPE = fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status;
    fmi3GetOutputDerivativesTYPE = fmi3GetOutputDerivatives(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        orders: *const fmi3Int32,
        values: *mut fmi3Float64,
        n_values: usize,
    ) -> fmi3Status;
    fmi3DoStepTYPE = fmi3DoStep(
        instance: fmi3Instance,
        current_communication_point: fmi3Float64,
        communication_step_size: fmi3Float64,
        no_set_fmu_state_prior_to_current_point: fmi3Boolean,
        event_handling_needed: *mut fmi3Boolean,
        terminate_simulation: *mut fmi3Boolean,
        early_return: *mut fmi3Boolean,
        last_successful_time: *mut fmi3Float64,
    ) -> fmi3Status;
    // ---- Scheduled Execution
    fmi3ActivateModelPartitionTYPE = fmi3ActivateModelPartition(
        instance: fmi3Instance, clock_reference: fmi3ValueReference, activation_time: fmi3Float64,
    ) -> fmi3Status;
}

/// The functions only Scheduled Execution uses.
pub const SCHEDULED_EXECUTION_ONLY: &[&str] =
    &["fmi3InstantiateScheduledExecution", "fmi3ActivateModelPartition"];

/// The functions only Model Exchange uses (FMI 3.0 §3.3).
pub const MODEL_EXCHANGE_ONLY: &[&str] = &[
    "fmi3InstantiateModelExchange",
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
];

/// Human-readable name of a status value (any integer).
pub fn status_name(status: fmi3Status) -> &'static str {
    match status {
        fmi3OK => "fmi3OK",
        fmi3Warning => "fmi3Warning",
        fmi3Discard => "fmi3Discard",
        fmi3Error => "fmi3Error",
        fmi3Fatal => "fmi3Fatal",
        _ => "unknown fmi3Status",
    }
}

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
