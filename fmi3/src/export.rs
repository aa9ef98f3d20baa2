//! `export_fmu!`: every function of the FMI 3.0 C API (all of `fmi3FunctionTypes.h`: common,
//! Model Exchange, Co-Simulation, Scheduled Execution) as a forwarder into [`crate::ffi`].
//! What this FMU does not offer (Scheduled Execution, clocks, Binary and the integer and float
//! types no table uses, intermediate update, Event Mode in Co-Simulation, and for the first form
//! Model Exchange and partial derivatives) is exported too and refuses every call with a message
//! naming the function and why, so an importer that resolves the whole API up front finds it.
//!
//! The module it emits is `__fmi3_export` and its helper `fmi3_instantiation_token`: nothing
//! clashes with `fmi2::export_fmu!`, so one cdylib could carry both APIs (see the crate README
//! for why ours do not).

/// Exports the FMI 3.0 C API for a type implementing [`crate::Model`].
///
/// ```text
/// fmi3::export_fmu!(ehra_controller_model::ControllerFmu);            // Co-Simulation only
/// fmi3::export_fmu!(ehra_plant_model::PlantFmu, model_exchange);      // + Model Exchange, Jacobian
/// ```
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        $crate::export_fmu!(@emit $model, false, None, {
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::simple::<M>(c, "fmi3EnterEventMode", |i| i.enter_event_mode_co_simulation()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(c: fmi3Instance, _a: *mut fmi3Boolean, _b: *mut fmi3Boolean, _nominals: *mut fmi3Boolean, _d: *mut fmi3Boolean, _e: *mut fmi3Boolean, _f: *mut fmi3Float64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::simple::<M>(c, "fmi3UpdateDiscreteStates", |i| i.update_discrete_states_unsupported()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(c: fmi3Instance, _u: *const fmi3ValueReference, n_u: usize, _k: *const fmi3ValueReference, n_k: usize, _s: *const fmi3Float64, n_s: usize, _out: *mut fmi3Float64, n_out: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetDirectionalDerivative", None, $crate::state::allowed::PARTIAL_DERIVATIVE, "providesDirectionalDerivatives=false") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(c: fmi3Instance, _u: *const fmi3ValueReference, n_u: usize, _k: *const fmi3ValueReference, n_k: usize, _s: *const fmi3Float64, n_s: usize, _out: *mut fmi3Float64, n_out: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetAdjointDerivative", None, $crate::state::allowed::PARTIAL_DERIVATIVE, "providesAdjointDerivatives=false") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3EnterContinuousTimeMode", Some($crate::state::Interface::ModelExchange), $crate::state::allowed::ENTER_CONTINUOUS_TIME_MODE, "Co-Simulation only") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(c: fmi3Instance, _n: fmi3Boolean, _e: *mut fmi3Boolean, _t: *mut fmi3Boolean) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3CompletedIntegratorStep", Some($crate::state::Interface::ModelExchange), $crate::state::allowed::COMPLETED_INTEGRATOR_STEP, "Co-Simulation only") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, _t: fmi3Float64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3SetTime", Some($crate::state::Interface::ModelExchange), $crate::state::allowed::SET_TIME, "Co-Simulation only") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetContinuousStates(c: fmi3Instance, _x: *const fmi3Float64, _n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3SetContinuousStates", Some($crate::state::Interface::ModelExchange), $crate::state::allowed::SET_CONTINUOUS_STATES, "Co-Simulation only") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetContinuousStateDerivatives", Some($crate::state::Interface::ModelExchange), $crate::state::allowed::GET_DERIVATIVES, "Co-Simulation only") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetEventIndicators(c: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetEventIndicators", Some($crate::state::Interface::ModelExchange), $crate::state::allowed::GET_EVENT_INDICATORS, "Co-Simulation only") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStates(c: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetContinuousStates", Some($crate::state::Interface::ModelExchange), $crate::state::allowed::GET_CONTINUOUS_STATES, "Co-Simulation only") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetNominalsOfContinuousStates", Some($crate::state::Interface::ModelExchange), $crate::state::allowed::GET_NOMINALS, "Co-Simulation only") }
            }
        });
    };
    ($model:ty, model_exchange) => {
        $crate::export_fmu!(@emit $model, true, Some(<M as $crate::ContinuousModel>::event_indicators), {
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::simple::<M>(c, "fmi3EnterEventMode", |i| i.enter_event_mode()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(c: fmi3Instance, a: *mut fmi3Boolean, b: *mut fmi3Boolean, d: *mut fmi3Boolean, e: *mut fmi3Boolean, f: *mut fmi3Boolean, g: *mut fmi3Float64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::update_discrete_states::<M>(c, a, b, d, e, f, g) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(c: fmi3Instance, u: *const fmi3ValueReference, nu: usize, k: *const fmi3ValueReference, nk: usize, s: *const fmi3Float64, ns: usize, out: *mut fmi3Float64, nout: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::partial_derivative::<M>(c, false, u, nu, k, nk, s, ns, out, nout) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(c: fmi3Instance, u: *const fmi3ValueReference, nu: usize, k: *const fmi3ValueReference, nk: usize, s: *const fmi3Float64, ns: usize, out: *mut fmi3Float64, nout: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::partial_derivative::<M>(c, true, u, nu, k, nk, s, ns, out, nout) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::simple::<M>(c, "fmi3EnterContinuousTimeMode", |i| i.enter_continuous_time_mode()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(c: fmi3Instance, _n: fmi3Boolean, e: *mut fmi3Boolean, t: *mut fmi3Boolean) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::completed_integrator_step::<M>(c, e, t) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, t: fmi3Float64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::simple::<M>(c, "fmi3SetTime", |i| i.set_time(t)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetContinuousStates(c: fmi3Instance, x: *const fmi3Float64, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::set_continuous_states::<M>(c, x, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::me_array_mut::<M>(c, "fmi3GetContinuousStateDerivatives", x, n, |i, x| i.get_derivatives(x)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetEventIndicators(c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::me_array_mut::<M>(c, "fmi3GetEventIndicators", x, n, |i, x| i.get_event_indicators(x)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::me_array_mut::<M>(c, "fmi3GetContinuousStates", x, n, |i, x| i.get_continuous_states(x)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::me_array_mut::<M>(c, "fmi3GetNominalsOfContinuousStates", x, n, |i, x| i.get_nominals_of_continuous_states(x)) }
            }
        });
    };
    (@emit $model:ty, $me:expr, $indicators:expr, { $($interface:tt)* }) => {
        mod __fmi3_export {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::*;
            use $crate::ffi;
            use $crate::fmi3_sys::*;
            type M = $model;

            /// The instantiation token: the GUID of the FMI 2.0 description of the same table
            /// (`model_description::guid`), computed once and kept off the heap.
            pub fn fmi3_instantiation_token() -> &'static str {
                static TOKEN: std::sync::OnceLock<$crate::TokenText> = std::sync::OnceLock::new();
                TOKEN
                    .get_or_init(|| {
                        $crate::TokenText::new(&$crate::model_description::guid(<M as $crate::Model>::info()))
                    })
                    .as_str()
            }

            fn build() -> ffi::Build<M> {
                ffi::Build {
                    token: fmi3_instantiation_token(),
                    model_exchange: $me,
                    event_indicators: $indicators,
                }
            }

            $($interface)*

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3GetVersion() -> *const std::ffi::c_char {
                fmi3Version.as_ptr()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Float64, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::get::<M, _>(c, "fmi3GetFloat64", vr, nvr, v, n, |i, vrs, v| i.get_float64(vrs, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Float64, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::set::<M, _>(c, "fmi3SetFloat64", vr, nvr, v, n, |i, vrs, v| i.set_float64(vrs, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int32, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::get::<M, _>(c, "fmi3GetInt32", vr, nvr, v, n, |i, vrs, v| i.get_int32(vrs, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int32, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::set::<M, _>(c, "fmi3SetInt32", vr, nvr, v, n, |i, vrs, v| i.set_int32(vrs, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int64, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::get::<M, _>(c, "fmi3GetInt64", vr, nvr, v, n, |i, vrs, v| i.get_int64(vrs, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int64, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::set::<M, _>(c, "fmi3SetInt64", vr, nvr, v, n, |i, vrs, v| i.set_int64(vrs, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetBoolean(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Boolean, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::get::<M, _>(c, "fmi3GetBoolean", vr, nvr, v, n, |i, vrs, v| i.get_boolean(vrs, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetBoolean(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Boolean, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::set_boolean::<M>(c, vr, nvr, v, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetString(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3String, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::get::<M, _>(c, "fmi3GetString", vr, nvr, v, n, |i, vrs, v| i.get_string(vrs, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetString(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3String, n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::set_string::<M>(c, vr, nvr, v, n) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetDebugLogging(c: fmi3Instance, on: fmi3Boolean, n: usize, cats: *const fmi3String) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(name: fmi3String, token: fmi3String, resources: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback) -> fmi3Instance {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::instantiate_model_exchange::<M>(name, token, resources, visible, logging_on, env, log, build()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(name: fmi3String, token: fmi3String, resources: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, event_mode_used: fmi3Boolean, early_return_allowed: fmi3Boolean, required: *const fmi3ValueReference, n_required: usize, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback, update: fmi3IntermediateUpdateCallback) -> fmi3Instance {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::instantiate_co_simulation::<M>(name, token, resources, visible, logging_on, event_mode_used, early_return_allowed, required, n_required, env, log, update, build()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(_name: fmi3String, _token: fmi3String, _resources: fmi3String, _visible: fmi3Boolean, _logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback, _clock: fmi3ClockUpdateCallback, _lock: fmi3LockPreemptionCallback, _unlock: fmi3UnlockPreemptionCallback) -> fmi3Instance {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::instantiate_scheduled_execution(env, log) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(c: fmi3Instance, tol_defined: fmi3Boolean, tol: fmi3Float64, start: fmi3Float64, stop_defined: fmi3Boolean, stop: fmi3Float64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::enter_initialization_mode::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::simple::<M>(c, "fmi3ExitInitializationMode", |i| i.exit_initialization_mode()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::simple::<M>(c, "fmi3EnterConfigurationMode", |i| i.enter_configuration_mode()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::simple::<M>(c, "fmi3ExitConfigurationMode", |i| i.exit_configuration_mode()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::simple::<M>(c, "fmi3Terminate", |i| i.terminate()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::simple::<M>(c, "fmi3Reset", |i| i.reset()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::get_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::set_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::free_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: fmi3Instance, s: fmi3FMUState, size: *mut usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializeFMUState(c: fmi3Instance, s: fmi3FMUState, bytes: *mut fmi3Byte, size: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::serialize_fmu_state::<M>(c, s, bytes, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(c: fmi3Instance, bytes: *const fmi3Byte, size: usize, s: *mut fmi3FMUState) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DoStep(c: fmi3Instance, t: fmi3Float64, h: fmi3Float64, no_prior: fmi3Boolean, event: *mut fmi3Boolean, terminate: *mut fmi3Boolean, early: *mut fmi3Boolean, last: *mut fmi3Float64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::do_step::<M>(c, t, h, no_prior, event, terminate, early, last) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::get_number_of::<M>(c, "fmi3GetNumberOfContinuousStates", n, |i, n| i.get_number_of_continuous_states(n)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::get_number_of::<M>(c, "fmi3GetNumberOfEventIndicators", n, |i, n| i.get_number_of_event_indicators(n)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFloat32(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Float32, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3GetFloat32", false, "Float32", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFloat32(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Float32, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3SetFloat32", true, "Float32", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt8(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Int8, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3GetInt8", false, "Int8", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt8(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Int8, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3SetInt8", true, "Int8", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt8(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt8, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3GetUInt8", false, "UInt8", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt8(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt8, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3SetUInt8", true, "UInt8", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt16(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Int16, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3GetInt16", false, "Int16", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt16(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Int16, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3SetInt16", true, "Int16", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt16(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt16, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3GetUInt16", false, "UInt16", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt16(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt16, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3SetUInt16", true, "UInt16", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt32(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt32, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3GetUInt32", false, "UInt32", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt32(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt32, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3SetUInt32", true, "UInt32", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt64(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt64, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3GetUInt64", false, "UInt64", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt64(
                c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt64, _n: usize,
            ) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3SetUInt64", true, "UInt64", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetClock(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Clock) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetClock", None, $crate::state::allowed::GET, "this FMU has no clocks") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetClock(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Clock) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3SetClock", None, $crate::state::allowed::SET, "this FMU has no clocks") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _i: *mut fmi3Float64, _q: *mut fmi3IntervalQualifier) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetIntervalDecimal", None, $crate::state::allowed::GET, "this FMU has no clocks") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *mut fmi3UInt64, _r: *mut fmi3UInt64, _q: *mut fmi3IntervalQualifier) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetIntervalFraction", None, $crate::state::allowed::GET, "this FMU has no clocks") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _s: *mut fmi3Float64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetShiftDecimal", None, $crate::state::allowed::GET, "this FMU has no clocks") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetShiftFraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *mut fmi3UInt64, _r: *mut fmi3UInt64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetShiftFraction", None, $crate::state::allowed::GET, "this FMU has no clocks") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _i: *const fmi3Float64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3SetIntervalDecimal", None, $crate::state::allowed::SET, "this FMU has no clocks") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *const fmi3UInt64, _r: *const fmi3UInt64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3SetIntervalFraction", None, $crate::state::allowed::SET, "this FMU has no clocks") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _s: *const fmi3Float64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3SetShiftDecimal", None, $crate::state::allowed::SET, "this FMU has no clocks") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetShiftFraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *const fmi3UInt64, _r: *const fmi3UInt64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3SetShiftFraction", None, $crate::state::allowed::SET, "this FMU has no clocks") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _s: *mut usize, _v: *mut fmi3Binary, _n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3GetBinary", false, "Binary", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _s: *const usize, _v: *const fmi3Binary, _n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::no_such_type::<M>(c, "fmi3SetBinary", true, "Binary", vr, nvr) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3EvaluateDiscreteStates", None, $crate::state::allowed::EVALUATE_DISCRETE_STATES, "no clocked partitions or Event Mode in Co-Simulation") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(c: fmi3Instance, _clock: fmi3ValueReference, _t: fmi3Float64) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3ActivateModelPartition", None, $crate::state::allowed::ANY_BUT_FATAL, "no Scheduled Execution") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(c: fmi3Instance, _vr: fmi3ValueReference, _n: *mut usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetNumberOfVariableDependencies", None, $crate::state::allowed::VARIABLE_DEPENDENCIES, "providesPerElementDependencies=false: the dependencies are in <ModelStructure>") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(c: fmi3Instance, _d: fmi3ValueReference, _ed: *mut usize, _i: *mut fmi3ValueReference, _ei: *mut usize, _k: *mut fmi3DependencyKind, _n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetVariableDependencies", None, $crate::state::allowed::VARIABLE_DEPENDENCIES, "providesPerElementDependencies=false: the dependencies are in <ModelStructure>") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _o: *const fmi3Int32, _v: *mut fmi3Float64, _n: usize) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3GetOutputDerivatives", Some($crate::state::Interface::CoSimulation), $crate::state::allowed::GET_OUTPUT_DERIVATIVES, "maxOutputDerivativeOrder=0") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
                // SAFETY: the importer's FMI 3.0 contract is forwarded unchanged.
                unsafe { ffi::unsupported::<M>(c, "fmi3EnterStepMode", Some($crate::state::Interface::CoSimulation), $crate::state::allowed::ENTER_STEP_MODE, "hasEventMode=false: Step Mode follows initialisation directly") }
            }
        }
        pub use __fmi3_export::*;
    };
}
