//! The C side of the FMI 3.0 adapter: raw pointers in, safe [`Instance`] calls out.
//!
//! Every entry point (1) checks the instance pointer, (2) runs the body under `catch_unwind` so
//! that a panic becomes `fmi3Error` plus a log line instead of unwinding into the importer, and
//! (3) turns the other pointers into slices and strings and calls the one [`Instance`] method of
//! its function, which makes every decision. Arrays of `fmi3Boolean` from the importer are read
//! as bytes (any non-zero byte is true), so no byte an importer passes can be an invalid Rust
//! `bool`. `export_fmu!` emits one `#[no_mangle] extern "C"` forwarder per function into these.
//!
//! As in `fmi2`: a NULL pointer is always refused; a non-NULL pointer that is not an instance
//! (or FMU state) of this FMU is refused when its first word is not our tag — best effort.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use fmi3_sys::*;

use fmi_ffi::{fmu_state, slice, slice_mut, string};

use crate::instance::{EventIndicatorsFn, Instance, StepReport};

use crate::model_exchange::UpdateReport;
use crate::state::{Interface, StateMask};
use crate::{ContinuousModel, Jacobian, Model};

/// Runs `body` on the instance behind `c`, catching panics ([`fmi_ffi::with_instance`]).
///
/// # Safety
/// `c` must be NULL or a pointer returned by one of our instantiate functions, not yet freed.
unsafe fn with_instance<M: Model>(
    c: fmi3Instance,
    function: &str,
    body: impl FnOnce(&mut Instance<M>) -> fmi3Status,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { fmi_ffi::with_instance::<Instance<M>>(c, function, body) }
}

/// An importer's `fmi3Boolean` array, read byte by byte.
///
/// # Safety
/// If non-NULL, `p` must point to `n` valid bytes.
unsafe fn booleans(p: *const fmi3Boolean, n: usize) -> Option<Vec<bool>> {
    // SAFETY: fmi3Boolean is one byte (checked against the header); forwarded contract.
    unsafe { fmi_ffi::booleans(p.cast::<u8>(), n) }
}

/// What an instantiate function needs besides the importer's arguments.
#[derive(Debug, Clone, Copy)]
pub struct Build<M: Model> {
    pub token: &'static str,
    /// The binary exports Model Exchange (`export_fmu!(M, model_exchange)`).
    pub model_exchange: bool,
    pub event_indicators: Option<EventIndicatorsFn<M>>,
}

/// The checks every instantiate function shares; returns the new instance or NULL.
///
/// # Safety
/// The strings must be NULL or NUL-terminated; `log` NULL or a valid callback.
#[allow(clippy::too_many_arguments)] // the C arguments plus the function's name and our build
unsafe fn instantiate<M: Model>(
    function: &str,
    interface: Interface,
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: bool,
    environment: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    build: Build<M>,
    refuse: Option<String>,
) -> fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or a NUL-terminated string (FMI contract).
        let name = unsafe { string(instance_name) };
        let logger = crate::logging::logger(
            log,
            environment,
            name.unwrap_or("?"),
            M::info().log_categories,
            logging_on,
        );
        if log.is_none() {
            eprintln!("{function}: logMessage is NULL; messages of this instance are lost");
        }
        if let Some(reason) = refuse {
            logger.error(&format!("{function}: {reason}"));
            return ptr::null_mut();
        }
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            logger.error(&format!(
                "{function}: instanceName must be a non-empty UTF-8 string"
            ));
            return ptr::null_mut();
        };
        // SAFETY: NULL or a NUL-terminated string (FMI contract).
        let Some(given) = (unsafe { string(token) }) else {
            logger.error(&format!(
                "{function}({name}): instantiationToken is NULL or not UTF-8"
            ));
            return ptr::null_mut();
        };
        // SAFETY: NULL or a NUL-terminated string (FMI contract). This FMU needs no resources.
        if unsafe { string(resource_path) }.is_none() && !resource_path.is_null() {
            logger.log(
                fmi3Warning,
                "logStatusWarning",
                &format!("{function}: resourcePath is not UTF-8 (this FMU needs no resources; continuing)"),
            );
        }
        match Instance::<M>::new(logger, interface, given, build.token, build.event_indicators) {
            Ok(instance) => {
                instance.logger.log(
                    fmi3OK,
                    "logEvents",
                    &format!("instantiated '{name}' for {}", interface.name()),
                );
                Box::into_raw(Box::new(instance)).cast()
            }
            Err(message) => {
                crate::logging::logger(log, environment, name, &[], false)
                    .error(&format!("{function}: {message}"));
                ptr::null_mut()
            }
        }
    }));
    result.unwrap_or(ptr::null_mut())
}

/// # Safety
/// The FMI 3.0 contract of `fmi3InstantiateCoSimulation`.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    early_return_allowed: fmi3Boolean,
    _required_intermediate: *const fmi3ValueReference,
    n_required_intermediate: usize,
    environment: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
    build: Build<M>,
) -> fmi3Instance {
    const F: &str = "fmi3InstantiateCoSimulation";
    let refuse = if event_mode_used {
        Some(
            "eventModeUsed = true, but this FMU has no Event Mode in Co-Simulation (hasEventMode=false)"
                .to_string(),
        )
    } else if n_required_intermediate > 0 {
        Some(format!(
            "{n_required_intermediate} requiredIntermediateVariables asked for, but this FMU provides no \
             intermediate update (providesIntermediateUpdate=false)"
        ))
    } else {
        None
    };
    // SAFETY: the importer's contract is forwarded.
    let c = unsafe {
        instantiate::<M>(
            F,
            Interface::CoSimulation,
            instance_name,
            token,
            resource_path,
            logging_on,
            environment,
            log,
            build,
            refuse,
        )
    };
    if !c.is_null() {
        // SAFETY: just created by `instantiate` above and not yet handed out.
        unsafe { (*c.cast::<Instance<M>>()).early_return_allowed = early_return_allowed };
    }
    c
}

/// # Safety
/// The FMI 3.0 contract of `fmi3InstantiateModelExchange`.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_model_exchange<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    build: Build<M>,
) -> fmi3Instance {
    let refuse = (!(build.model_exchange && M::info().model_exchange.is_some()))
        .then(|| "this FMU supports Co-Simulation only (no <ModelExchange> in its description)".to_string());
    // SAFETY: the importer's contract is forwarded.
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateModelExchange",
            Interface::ModelExchange,
            instance_name,
            token,
            resource_path,
            logging_on,
            environment,
            log,
            build,
            refuse,
        )
    }
}

/// `fmi3InstantiateScheduledExecution`: refused, with the reason sent to the importer's logger.
///
/// # Safety
/// `log` NULL or a valid callback.
pub unsafe fn instantiate_scheduled_execution(
    environment: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(|| {
        crate::logging::logger(log, environment, "?", &[], false).error(
            "fmi3InstantiateScheduledExecution: this FMU does not support Scheduled Execution (no \
             <ScheduledExecution> in its description); use Co-Simulation or Model Exchange",
        );
    });
    ptr::null_mut()
}

/// # Safety
/// `c` must be NULL or an instance of ours that is not used again afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi3Instance) {
    // SAFETY: forwarded contract.
    unsafe { fmi_ffi::free_instance::<Instance<M>>(c) }
}

/// # Safety
/// `c`: see [`with_instance`]; `categories` NULL or `n` NUL-terminated strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, F, |inst| {
            let Some(raw) = slice(categories, n) else {
                return inst.null_argument(F, "categories", n);
            };
            let mut names = Vec::with_capacity(n);
            for &p in raw {
                match string(p) {
                    Some(s) => names.push(s.to_string()),
                    None => return inst.fail(fmi3Error, &format!("{F}: a category is NULL or not UTF-8")),
                }
            }
            inst.set_debug_logging(on, &names)
        })
    }
}

/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start: fmi3Float64,
    stop_defined: fmi3Boolean,
    stop: fmi3Float64,
) -> fmi3Status {
    // SAFETY: contract forwarded.
    unsafe {
        with_instance::<M>(c, "fmi3EnterInitializationMode", |inst| {
            inst.enter_initialization_mode(
                tolerance_defined.then_some(tolerance),
                start,
                stop_defined.then_some(stop),
            )
        })
    }
}

/// A function of no arguments but the instance.
///
/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn simple<M: Model>(
    c: fmi3Instance,
    function: &str,
    body: impl FnOnce(&mut Instance<M>) -> fmi3Status,
) -> fmi3Status {
    // SAFETY: contract forwarded.
    unsafe { with_instance::<M>(c, function, body) }
}

/// A refused function: the interface and state checks, then the reason.
///
/// # Safety
/// `c`: see [`with_instance`].
pub unsafe fn unsupported<M: Model>(
    c: fmi3Instance,
    function: &str,
    interface: Option<Interface>,
    mask: StateMask,
    why: &str,
) -> fmi3Status {
    // SAFETY: contract forwarded.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            inst.unsupported(function, interface, mask, why)
        })
    }
}

/// A getter or setter of a type this FMU has no variables of.
///
/// # Safety
/// `c`: see [`with_instance`]; `vr` NULL or `nvr` value references.
pub unsafe fn no_such_type<M: Model>(
    c: fmi3Instance,
    function: &str,
    setter: bool,
    wanted: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, function, |inst| match slice(vr, nvr) {
            Some(vrs) => inst.no_such_type(function, setter, wanted, vrs),
            None => inst.null_argument(function, "valueReferences", nvr),
        })
    }
}

/// One typed getter: `get(inst, vrs, values)` after the NULL checks.
///
/// # Safety
/// `c`: see [`with_instance`]; `vr` / `values` NULL or `nvr` / `n_values` elements.
pub unsafe fn get<M: Model, T>(
    c: fmi3Instance,
    function: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut T,
    n_values: usize,
    get: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> fmi3Status,
) -> fmi3Status {
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return inst.null_argument(function, "valueReferences", nvr);
            };
            let Some(values) = slice_mut(values, n_values) else {
                return inst.null_argument(function, "values", n_values);
            };
            get(inst, vrs, values)
        })
    }
}

/// One typed setter.
///
/// # Safety
/// As [`get`].
pub unsafe fn set<M: Model, T>(
    c: fmi3Instance,
    function: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    n_values: usize,
    set: impl FnOnce(&mut Instance<M>, &[u32], &[T]) -> fmi3Status,
) -> fmi3Status {
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return inst.null_argument(function, "valueReferences", nvr);
            };
            let Some(values) = slice(values, n_values) else {
                return inst.null_argument(function, "values", n_values);
            };
            set(inst, vrs, values)
        })
    }
}

/// # Safety
/// As [`set`]; the values are read as bytes.
pub unsafe fn set_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetBoolean";
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, F, |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return inst.null_argument(F, "valueReferences", nvr);
            };
            let Some(values) = booleans(values, n_values) else {
                return inst.null_argument(F, "values", n_values);
            };
            inst.set_boolean(vrs, &values)
        })
    }
}

/// # Safety
/// As [`set`]; every string NUL-terminated.
pub unsafe fn set_string<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3String,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetString";
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, F, |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return inst.null_argument(F, "valueReferences", nvr);
            };
            let Some(raw) = slice(values, n_values) else {
                return inst.null_argument(F, "values", n_values);
            };
            let mut strings = Vec::with_capacity(raw.len());
            for (i, &p) in raw.iter().enumerate() {
                match string(p) {
                    Some(s) => strings.push(s.to_string()),
                    None => return inst.fail(fmi3Error, &format!("{F}: values[{i}] is NULL or not UTF-8")),
                }
            }
            inst.set_string(vrs, &strings)
        })
    }
}

// ------------------------------------------------------------------ FMU state
// The six functions are `fmi_ffi::fmu_state`'s, over this adapter's `FmuStateHost` (fmu_state.rs).

/// # Safety
/// `c`: see [`with_instance`]; `s` NULL or valid for a read and a write, `*s` NULL or one of our states.
pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: forwarded contracts.
    unsafe { fmu_state::get_fmu_state::<Instance<M>>(c, s) }
}

/// # Safety
/// `c`: see [`with_instance`]; `s` NULL or one of our states.
pub unsafe fn set_fmu_state<M: Model>(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
    // SAFETY: forwarded contracts.
    unsafe { fmu_state::set_fmu_state::<Instance<M>>(c, s) }
}

/// # Safety
/// As [`get_fmu_state`].
pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: forwarded contracts.
    unsafe { fmu_state::free_fmu_state::<Instance<M>>(c, s) }
}

/// # Safety
/// As [`set_fmu_state`]; `size` NULL or valid for a write.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi3Instance,
    s: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: forwarded contracts.
    unsafe { fmu_state::serialized_fmu_state_size::<Instance<M>>(c, s, size) }
}

/// # Safety
/// As [`set_fmu_state`]; `bytes` NULL or valid for `size` writes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi3Instance,
    s: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: forwarded contracts (fmi3Byte is one byte).
    unsafe { fmu_state::serialize_fmu_state::<Instance<M>>(c, s, bytes.cast(), size) }
}

/// # Safety
/// As [`get_fmu_state`]; `bytes` NULL or `size` readable bytes.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    s: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: forwarded contracts (fmi3Byte is one byte).
    unsafe { fmu_state::deserialize_fmu_state::<Instance<M>>(c, bytes.cast(), size, s) }
}

// ------------------------------------------------------------------ Co-Simulation

/// # Safety
/// `c`: see [`with_instance`]; the out-pointers NULL or valid.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, F, |inst| {
            for (p, what) in [
                (event_handling_needed.is_null(), "eventHandlingNeeded"),
                (terminate_simulation.is_null(), "terminateSimulation"),
                (early_return.is_null(), "earlyReturn"),
                (last_successful_time.is_null(), "lastSuccessfulTime"),
            ] {
                if p {
                    return inst.null_argument(F, what, 1);
                }
            }
            let mut report = StepReport::default();
            let status = inst.do_step(t, h, &mut report);
            *event_handling_needed = report.event_handling_needed;
            *terminate_simulation = report.terminate_simulation;
            *early_return = report.early_return;
            *last_successful_time = report.last_successful_time;
            status
        })
    }
}

// ------------------------------------------------------------------ Model Exchange

/// A Model Exchange array function: `body(inst, slice)` after the NULL check.
///
/// # Safety
/// `c`: see [`with_instance`]; `p` NULL or `n` elements.
pub unsafe fn me_array_mut<M: Model>(
    c: fmi3Instance,
    function: &str,
    p: *mut fmi3Float64,
    n: usize,
    body: impl FnOnce(&mut Instance<M>, &mut [f64]) -> fmi3Status,
) -> fmi3Status {
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, function, |inst| match slice_mut(p, n) {
            Some(x) => body(inst, x),
            None => inst.null_argument(function, "array", n),
        })
    }
}

/// # Safety
/// `c`: see [`with_instance`]; `x` NULL or `n` elements.
pub unsafe fn set_continuous_states<M: ContinuousModel>(
    c: fmi3Instance,
    x: *const fmi3Float64,
    n: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetContinuousStates";
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, F, |inst| match slice(x, n) {
            Some(x) => inst.set_continuous_states(x),
            None => inst.null_argument(F, "continuousStates", n),
        })
    }
}

/// # Safety
/// `c`: see [`with_instance`]; the out-pointers NULL or valid.
pub unsafe fn update_discrete_states<M: ContinuousModel>(
    c: fmi3Instance,
    need_update: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_defined: *mut fmi3Boolean,
    next_time: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3UpdateDiscreteStates";
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, F, |inst| {
            for (p, what) in [
                (need_update.is_null(), "discreteStatesNeedUpdate"),
                (terminate.is_null(), "terminateSimulation"),
                (nominals_changed.is_null(), "nominalsOfContinuousStatesChanged"),
                (values_changed.is_null(), "valuesOfContinuousStatesChanged"),
                (next_defined.is_null(), "nextEventTimeDefined"),
                (next_time.is_null(), "nextEventTime"),
            ] {
                if p {
                    return inst.null_argument(F, what, 1);
                }
            }
            let mut r = UpdateReport::default();
            let status = inst.update_discrete_states(&mut r);
            *need_update = r.discrete_states_need_update;
            *terminate = r.terminate_simulation;
            *nominals_changed = r.nominals_changed;
            *values_changed = r.values_changed;
            *next_defined = r.next_event_time.is_some();
            *next_time = r.next_event_time.unwrap_or(0.0);
            status
        })
    }
}

/// # Safety
/// `c`: see [`with_instance`]; the out-pointers NULL or valid.
pub unsafe fn completed_integrator_step<M: ContinuousModel>(
    c: fmi3Instance,
    enter_event_mode: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
) -> fmi3Status {
    const F: &str = "fmi3CompletedIntegratorStep";
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, F, |inst| {
            if enter_event_mode.is_null() {
                return inst.null_argument(F, "enterEventMode", 1);
            }
            if terminate.is_null() {
                return inst.null_argument(F, "terminateSimulation", 1);
            }
            let (mut e, mut t) = (false, false);
            let status = inst.completed_integrator_step(&mut e, &mut t);
            *enter_event_mode = e;
            *terminate = t;
            status
        })
    }
}

/// # Safety
/// `c`: see [`with_instance`]; `n` NULL or valid.
pub unsafe fn get_number_of<M: Model>(
    c: fmi3Instance,
    function: &str,
    n: *mut usize,
    body: impl FnOnce(&mut Instance<M>, &mut usize) -> fmi3Status,
) -> fmi3Status {
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, function, |inst| match n.as_mut() {
            Some(n) => body(inst, n),
            None => inst.null_argument(function, "n", 1),
        })
    }
}

/// `fmi3GetDirectionalDerivative` (`adjoint = false`) or `fmi3GetAdjointDerivative`.
///
/// # Safety
/// `c`: see [`with_instance`]; each array NULL or of its length.
#[allow(clippy::too_many_arguments)]
pub unsafe fn partial_derivative<M: Jacobian>(
    c: fmi3Instance,
    adjoint: bool,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    let f = if adjoint {
        "fmi3GetAdjointDerivative"
    } else {
        "fmi3GetDirectionalDerivative"
    };
    // SAFETY: contracts forwarded.
    unsafe {
        with_instance::<M>(c, f, |inst| {
            let Some(u) = slice(unknowns, n_unknowns) else {
                return inst.null_argument(f, "unknowns", n_unknowns);
            };
            let Some(k) = slice(knowns, n_knowns) else {
                return inst.null_argument(f, "knowns", n_knowns);
            };
            let Some(s) = slice(seed, n_seed) else {
                return inst.null_argument(f, "seed", n_seed);
            };
            let Some(out) = slice_mut(sensitivity, n_sensitivity) else {
                return inst.null_argument(f, "sensitivity", n_sensitivity);
            };
            if adjoint {
                inst.get_adjoint_derivative(u, k, s, out)
            } else {
                inst.get_directional_derivative(u, k, s, out)
            }
        })
    }
}
