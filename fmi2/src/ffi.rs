//! The C side of the adapter: raw pointers in, safe [`Instance`] calls out.
//!
//! Every entry point (1) checks the instance pointer, (2) runs the body under `catch_unwind` so
//! that a panic becomes `fmi2Error` plus a log line instead of unwinding into the importing tool,
//! and (3) turns the other pointers into slices and strings and calls the one
//! [`Instance`] method of its function, which makes every decision: the state table, the status,
//! the log line. Only a NULL array or string that the function refuses before its state check
//! (get/set, fmi2SetDebugLogging, the status getters' `value`) is refused here, which keeps the
//! order of checks the state-matrix test pins. The `export_fmu!` macro emits one
//! `#[no_mangle] extern "C"` forwarder per function into these.
//!
//! Limits of what can be checked: a NULL pointer is always refused; a non-NULL pointer that is
//! not an instance (or FMU state) of this FMU is refused when its first word is not our tag,
//! which catches most mistakes but, being a read through a foreign pointer, cannot be a guarantee.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use fmi2_sys::*;

use fmi_ffi::{fmu_state, slice, slice_mut, string};

use crate::instance::Instance;

use crate::model::{ContinuousModel, Jacobian, Model};

/// Runs `body` on the instance behind `c`, catching panics ([`fmi_ffi::with_instance`]).
///
/// # Safety
/// `c` must be NULL or a pointer returned by `instantiate::<M>` and not yet freed.
unsafe fn with_instance<M: Model>(
    c: fmi2Component,
    function: &str,
    body: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { fmi_ffi::with_instance::<Instance<M>>(c, function, body) }
}

// ------------------------------------------------------------------ instantiate / free

/// # Safety
/// The pointers must follow the FMI 2.0 contract of `fmi2Instantiate` (strings NUL-terminated,
/// `functions` NULL or valid for the call).
/// `model_exchange_exported`: the binary exports the Model Exchange functions.
#[allow(clippy::too_many_arguments)] // the C signature plus our GUID and the export form
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
    guid: &'static str,
    model_exchange_exported: bool,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            eprintln!("fmi2Instantiate: the callback functions pointer is NULL; cannot create an instance");
            return ptr::null_mut();
        }
        // SAFETY: non-NULL, and the caller promises a valid fmi2CallbackFunctions for the call.
        let callbacks = unsafe { *functions };
        // SAFETY: NULL or a NUL-terminated string (FMI contract).
        let name = unsafe { string(instance_name) };
        let logger = crate::logging::logger(
            callbacks.logger,
            callbacks.component_environment,
            name.unwrap_or("?"),
            M::info().log_categories,
            logging_on != 0,
        );
        if callbacks.logger.is_none() {
            eprintln!("fmi2Instantiate: functions->logger is NULL; FMI 2.0 requires a logger");
            return ptr::null_mut();
        }
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            logger.error("fmi2Instantiate: instanceName must be a non-empty UTF-8 string");
            return ptr::null_mut();
        };
        // SAFETY: NULL or a NUL-terminated string (FMI contract).
        let Some(given_guid) = (unsafe { string(fmu_guid) }) else {
            logger.error(&format!("fmi2Instantiate({name}): fmuGUID is NULL or not UTF-8"));
            return ptr::null_mut();
        };
        // SAFETY: NULL or a NUL-terminated string (FMI contract).
        match unsafe { string(fmu_resource_location) } {
            None => logger.log(
                fmi2Warning,
                "logStatusWarning",
                "fmi2Instantiate: fmuResourceLocation is NULL (this FMU needs no resources; continuing)",
            ),
            Some(loc) if !loc.starts_with("file:") => logger.log(
                fmi2Warning,
                "logStatusWarning",
                &format!("fmi2Instantiate: fmuResourceLocation '{loc}' is not a file: URI (continuing)"),
            ),
            Some(_) => {}
        }
        match Instance::<M>::new(logger, fmu_type, given_guid, guid, model_exchange_exported) {
            Ok(instance) => {
                instance
                    .logger
                    .log(fmi2OK, "logEvents", &format!("instantiated '{name}'"));
                Box::into_raw(Box::new(instance)).cast()
            }
            Err(message) => {
                // The logger was moved into the failed constructor; report through a fresh one.
                crate::logging::logger(
                    callbacks.logger,
                    callbacks.component_environment,
                    name,
                    &[],
                    false,
                )
                .error(&message);
                ptr::null_mut()
            }
        }
    }));
    result.unwrap_or(ptr::null_mut())
}

/// # Safety
/// `c` must be NULL or an instance of ours that is not used again afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // SAFETY: forwarded contract.
    unsafe { fmi_ffi::free_instance::<Instance<M>>(c) }
}

// ------------------------------------------------------------------ simple lifecycle calls

/// # Safety
/// `c`: see [`with_instance`]; `categories` NULL or `n` NUL-terminated strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: instance contract forwarded; array contract forwarded.
    unsafe {
        with_instance::<M>(c, "fmi2SetDebugLogging", |inst| {
            let Some(raw) = slice(categories, n) else {
                return inst.null_argument("fmi2SetDebugLogging", "categories", n);
            };
            let mut names = Vec::with_capacity(n);
            for &p in raw {
                match string(p) {
                    Some(s) => names.push(s.to_string()),
                    None => {
                        return inst.fail(fmi2Error, "fmi2SetDebugLogging: a category is NULL or not UTF-8");
                    }
                }
            }
            inst.set_debug_logging(on != 0, &names)
        })
    }
}

/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let tol = (tolerance_defined != 0).then_some(tolerance);
    let stop = (stop_time_defined != 0).then_some(stop_time);
    // SAFETY: instance contract forwarded.
    unsafe {
        with_instance::<M>(c, "fmi2SetupExperiment", |inst| {
            inst.setup_experiment(tol, start_time, stop)
        })
    }
}

/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: instance contract forwarded.
    unsafe {
        with_instance::<M>(c, "fmi2EnterInitializationMode", |i| {
            i.enter_initialization_mode()
        })
    }
}

/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: instance contract forwarded.
    unsafe { with_instance::<M>(c, "fmi2ExitInitializationMode", |i| i.exit_initialization_mode()) }
}

/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: instance contract forwarded.
    unsafe { with_instance::<M>(c, "fmi2Terminate", |i| i.terminate()) }
}

/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: instance contract forwarded.
    unsafe { with_instance::<M>(c, "fmi2Reset", |i| i.reset()) }
}

// ------------------------------------------------------------------ get / set

macro_rules! getter {
    ($(#[$doc:meta])* $name:ident, $fname:literal, $t:ty, $method:ident) => {
        $(#[$doc])*
        /// # Safety
        /// `c`: see `with_instance`; `vr` and `value` NULL or arrays of `nvr` elements.
        pub unsafe fn $name<M: Model>(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut $t) -> fmi2Status {
            // SAFETY: instance and array contracts forwarded from the caller.
            unsafe {
                with_instance::<M>(c, $fname, |inst| {
                    let Some(vrs) = slice(vr, nvr) else { return inst.null_argument($fname, "vr", nvr) };
                    let Some(values) = slice_mut(value, nvr) else { return inst.null_argument($fname, "value", nvr) };
                    inst.$method(vrs, values)
                })
            }
        }
    };
}

macro_rules! setter {
    ($name:ident, $fname:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// `c`: see `with_instance`; `vr` and `value` NULL or arrays of `nvr` elements.
        pub unsafe fn $name<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $t,
        ) -> fmi2Status {
            // SAFETY: instance and array contracts forwarded from the caller.
            unsafe {
                with_instance::<M>(c, $fname, |inst| {
                    let Some(vrs) = slice(vr, nvr) else {
                        return inst.null_argument($fname, "vr", nvr);
                    };
                    let Some(values) = slice(value, nvr) else {
                        return inst.null_argument($fname, "value", nvr);
                    };
                    inst.$method(vrs, values)
                })
            }
        }
    };
}

getter!(get_real, "fmi2GetReal", fmi2Real, get_real);
getter!(get_integer, "fmi2GetInteger", fmi2Integer, get_integer);
getter!(get_boolean, "fmi2GetBoolean", fmi2Boolean, get_boolean);
getter!(get_string, "fmi2GetString", fmi2String, get_string);
setter!(set_real, "fmi2SetReal", fmi2Real, set_real);
setter!(set_integer, "fmi2SetInteger", fmi2Integer, set_integer);
setter!(set_boolean, "fmi2SetBoolean", fmi2Boolean, set_boolean);

/// # Safety
/// `c`: see [`with_instance`]; `vr` and `value` NULL or arrays of `nvr` elements, each string
/// NUL-terminated.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetString";
    // SAFETY: instance and array contracts forwarded from the caller.
    unsafe {
        with_instance::<M>(c, F, |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return inst.null_argument(F, "vr", nvr);
            };
            let Some(raw) = slice(value, nvr) else {
                return inst.null_argument(F, "value", nvr);
            };
            let mut values = Vec::with_capacity(nvr);
            for &p in raw {
                match string(p) {
                    Some(s) => values.push(s.to_string()),
                    None => return inst.fail(fmi2Error, "fmi2SetString: a value is NULL or not UTF-8"),
                }
            }
            inst.set_string(vrs, &values)
        })
    }
}

// ------------------------------------------------------------------ stepping and status

/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_prior: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: instance contract forwarded.
    unsafe { with_instance::<M>(c, "fmi2DoStep", |inst| inst.do_step(t, h)) }
}

/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: instance contract forwarded.
    unsafe { with_instance::<M>(c, "fmi2CancelStep", |inst| inst.cancel_step()) }
}

macro_rules! status_getter {
    ($name:ident, $fname:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// `c`: see `with_instance`; `value` NULL or valid for one write.
        pub unsafe fn $name<M: Model>(c: fmi2Component, kind: fmi2StatusKind, value: *mut $t) -> fmi2Status {
            // SAFETY: instance and pointer contracts forwarded from the caller.
            unsafe {
                with_instance::<M>(c, $fname, |inst| match value.as_mut() {
                    Some(value) => inst.$method(kind, value),
                    None => inst.null_argument($fname, "value", 1),
                })
            }
        }
    };
}

status_getter!(get_status, "fmi2GetStatus", fmi2Status, get_status);
status_getter!(get_real_status, "fmi2GetRealStatus", fmi2Real, get_real_status);
status_getter!(
    get_boolean_status,
    "fmi2GetBooleanStatus",
    fmi2Boolean,
    get_boolean_status
);

/// `fmi2GetIntegerStatus` / `fmi2GetStringStatus`: no status kind has these types.
///
/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn status_of_unavailable_type<M: Model>(c: fmi2Component, function: &'static str) -> fmi2Status {
    // SAFETY: instance contract forwarded.
    unsafe { with_instance::<M>(c, function, |inst| inst.status_of_unavailable_type(function)) }
}

/// Functions whose capability flag is false: legal-state check, then `fmi2Error` with a reason.
///
/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn unsupported<M: Model>(
    c: fmi2Component,
    function: &'static str,
    interface: Option<crate::lifecycle::Interface>,
    mask: crate::lifecycle::StateMask,
    why: &'static str,
) -> fmi2Status {
    // SAFETY: instance contract forwarded.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            inst.unsupported(function, interface, mask, why)
        })
    }
}

// ------------------------------------------------------------------ Model Exchange

/// `fmi2SetTime`.
///
/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn set_time<M: ContinuousModel>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: instance contract forwarded.
    unsafe { with_instance::<M>(c, "fmi2SetTime", |inst| inst.set_time(time)) }
}

/// `fmi2SetContinuousStates`.
///
/// # Safety
/// `c`: see [`with_instance`]; `x` NULL or an array of `nx` elements.
pub unsafe fn set_continuous_states<M: ContinuousModel>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    const F: &str = "fmi2SetContinuousStates";
    // SAFETY: instance and array contracts forwarded.
    unsafe {
        with_instance::<M>(c, F, |inst| match slice(x, nx) {
            Some(x) => inst.set_continuous_states(x),
            None => inst.null_argument(F, "x", nx),
        })
    }
}

macro_rules! me_array_getter {
    ($name:ident, $fname:literal, $arg:literal, $method:ident) => {
        #[doc = concat!("`", $fname, "`.")]
        ///
        /// # Safety
        /// `c`: see `with_instance`; the array NULL or `n` writable elements.
        pub unsafe fn $name<M: ContinuousModel>(
            c: fmi2Component,
            values: *mut fmi2Real,
            n: usize,
        ) -> fmi2Status {
            // SAFETY: instance and array contracts forwarded from the caller.
            unsafe {
                with_instance::<M>(c, $fname, |inst| match slice_mut(values, n) {
                    Some(values) => inst.$method(values),
                    None => inst.null_argument($fname, $arg, n),
                })
            }
        }
    };
}

me_array_getter!(
    get_derivatives,
    "fmi2GetDerivatives",
    "derivatives",
    get_derivatives
);
me_array_getter!(
    get_event_indicators,
    "fmi2GetEventIndicators",
    "eventIndicators",
    get_event_indicators
);
me_array_getter!(
    get_continuous_states,
    "fmi2GetContinuousStates",
    "x",
    get_continuous_states
);
me_array_getter!(
    get_nominals_of_continuous_states,
    "fmi2GetNominalsOfContinuousStates",
    "x_nominal",
    get_nominals_of_continuous_states
);

/// `fmi2EnterEventMode`.
///
/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn enter_event_mode<M: ContinuousModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: instance contract forwarded.
    unsafe { with_instance::<M>(c, "fmi2EnterEventMode", |inst| inst.enter_event_mode()) }
}

/// `fmi2NewDiscreteStates`.
///
/// # Safety
/// `c`: see [`with_instance`]; `event_info` NULL or valid for a write.
pub unsafe fn new_discrete_states<M: ContinuousModel>(
    c: fmi2Component,
    event_info: *mut fmi2EventInfo,
) -> fmi2Status {
    const F: &str = "fmi2NewDiscreteStates";
    // SAFETY: instance and pointer contracts forwarded.
    unsafe {
        with_instance::<M>(c, F, |inst| match event_info.as_mut() {
            Some(info) => inst.new_discrete_states(info),
            None => inst.null_argument(F, "eventInfo", 1),
        })
    }
}

/// `fmi2EnterContinuousTimeMode`.
///
/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn enter_continuous_time_mode<M: ContinuousModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: instance contract forwarded.
    unsafe {
        with_instance::<M>(c, "fmi2EnterContinuousTimeMode", |inst| {
            inst.enter_continuous_time_mode()
        })
    }
}

/// `fmi2CompletedIntegratorStep`.
///
/// # Safety
/// `c`: see [`with_instance`]; the two out-pointers NULL or valid for a write.
pub unsafe fn completed_integrator_step<M: ContinuousModel>(
    c: fmi2Component,
    _no_set_fmu_state_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2CompletedIntegratorStep";
    // SAFETY: instance and pointer contracts forwarded.
    unsafe {
        with_instance::<M>(c, F, |inst| {
            match (enter_event_mode.as_mut(), terminate_simulation.as_mut()) {
                (Some(e), Some(t)) => inst.completed_integrator_step(e, t),
                (None, _) => inst.null_argument(F, "enterEventMode", 1),
                (_, None) => inst.null_argument(F, "terminateSimulation", 1),
            }
        })
    }
}

/// `fmi2GetDirectionalDerivative` of a model with a [`Jacobian`] (both interfaces).
///
/// # Safety
/// `c`: see [`with_instance`]; `unknowns`/`sensitivity` NULL or `n_unknown` elements,
/// `knowns`/`seed` NULL or `n_known` elements.
pub unsafe fn get_directional_derivative<M: Jacobian>(
    c: fmi2Component,
    unknowns: *const fmi2ValueReference,
    n_unknown: usize,
    knowns: *const fmi2ValueReference,
    n_known: usize,
    seed: *const fmi2Real,
    sensitivity: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    // SAFETY: instance and array contracts forwarded.
    unsafe {
        with_instance::<M>(c, F, |inst| {
            let Some(unknowns) = slice(unknowns, n_unknown) else {
                return inst.null_argument(F, "vUnknown_ref", n_unknown);
            };
            let Some(knowns) = slice(knowns, n_known) else {
                return inst.null_argument(F, "vKnown_ref", n_known);
            };
            let Some(seed) = slice(seed, n_known) else {
                return inst.null_argument(F, "dvKnown", n_known);
            };
            let Some(sensitivity) = slice_mut(sensitivity, n_unknown) else {
                return inst.null_argument(F, "dvUnknown", n_unknown);
            };
            inst.get_directional_derivative(unknowns, knowns, seed, sensitivity)
        })
    }
}

// ------------------------------------------------------------------ FMU state
// The six functions are `fmi_ffi::fmu_state`'s, over this adapter's `FmuStateHost` (fmu_state.rs).

/// # Safety
/// `c`: see [`with_instance`]; `s` NULL or valid for a read and a write, `*s` NULL or one of our states.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contracts.
    unsafe { fmu_state::get_fmu_state::<Instance<M>>(c, s) }
}

/// # Safety
/// `c`: see [`with_instance`]; `s` NULL or one of our states.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contracts.
    unsafe { fmu_state::set_fmu_state::<Instance<M>>(c, s) }
}

/// # Safety
/// As [`get_fmu_state`].
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contracts.
    unsafe { fmu_state::free_fmu_state::<Instance<M>>(c, s) }
}

/// # Safety
/// As [`set_fmu_state`]; `size` NULL or valid for a write.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    s: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: forwarded contracts.
    unsafe { fmu_state::serialized_fmu_state_size::<Instance<M>>(c, s, size) }
}

/// # Safety
/// As [`set_fmu_state`]; `bytes` NULL or valid for `size` writes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    s: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: forwarded contracts (fmi2Byte is one byte).
    unsafe { fmu_state::serialize_fmu_state::<Instance<M>>(c, s, bytes.cast(), size) }
}

/// # Safety
/// As [`get_fmu_state`]; `bytes` NULL or `size` readable bytes.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: forwarded contracts (fmi2Byte is one byte).
    unsafe { fmu_state::deserialize_fmu_state::<Instance<M>>(c, bytes.cast(), size, s) }
}
