//! One FMU instance: the FMI 2.0 state machine around a [`Model`], in safe Rust.
//!
//! Every public method is one FMI function with its C arguments already turned into slices and
//! strings by `ffi.rs`, which decides nothing itself (the FMU-state functions are `fmi_ffi`'s, over
//! `FmuStateHost` in `fmu_state.rs`). Each method checks the
//! state table ("illegal call sequence"), the arguments left to check after it (a NULL FMU state
//! pointer), folds the result into an `fmi2Status`, logs the reason of any failure, and moves the
//! instance to the error (or fatal) state when the standard says so.

use fmi_model::adapter::StatusCodes;
use fmi_model::instance::{Core, ModelExchangeFunctions, Version, fold};
use fmi2_sys::*;
use model_description::{BaseType, ScalarVariable, VarType};

use crate::lifecycle::{Interface, LifecycleState, StateMask, allowed};
use crate::logging::{Callback, Logger};
use crate::model::{Log, Model, Severity, StepOutcome};
use fmi_model::table::CheckedValue;

/// First field of every instance, so that a pointer that is not ours is (usually) refused.
pub const INSTANCE_TAG: u64 = 0x4548_5241_464d_5532; // "2UMFARHE"

/// FMI 2.0 for the version-neutral core: its status, states, logger and names.
#[derive(Debug)]
pub enum Fmi2 {}

impl Version for Fmi2 {
    type Status = fmi2Status;
    type State = LifecycleState;
    type Emitter = Callback;
    const STATUS: StatusCodes<fmi2Status> = STATUS;
    const INSTANTIATED: LifecycleState = LifecycleState::Instantiated;
    const INITIALIZATION_MODE: LifecycleState = LifecycleState::InitializationMode;
    const STEP_MODE: LifecycleState = LifecycleState::StepComplete;
    const EVENT_MODE: LifecycleState = LifecycleState::EventMode;
    const CONTINUOUS_TIME_MODE: LifecycleState = LifecycleState::ContinuousTimeMode;
    const TERMINATED: LifecycleState = LifecycleState::Terminated;
    const ERROR: LifecycleState = LifecycleState::Error;
    const FATAL: LifecycleState = LifecycleState::Fatal;
    fn describe(state: LifecycleState) -> String {
        format!("state '{}'", fmi_model::instance::States::name(state))
    }
    fn type_name(v: &ScalarVariable) -> String {
        format!("{:?}", v.base_type())
    }
    const REAL: &'static str = "Real";
    const NX_ARG: &'static str = "nx";
    const NZ_ARG: &'static str = "ni";
    const X_ARG: &'static str = "x";
    const ME: ModelExchangeFunctions<LifecycleState> = allowed::MODEL_EXCHANGE;
}

pub struct Instance<M: Model> {
    pub(crate) tag: u64,
    /// What both versions keep alike (state, times, logger, model).
    pub(crate) core: Core<Fmi2, M>,
    pub(crate) guid: &'static str,
    /// `fmi2SetupExperiment`'s tolerance, passed on at `fmi2EnterInitializationMode`.
    tolerance: Option<f64>,
    pub(crate) last_successful_time: f64,
}

/// This version's status values, for the version-neutral folding in `fmi_model::adapter`.
pub(crate) const STATUS: StatusCodes<fmi2Status> = StatusCodes {
    ok: fmi2OK,
    warning: fmi2Warning,
    discard: fmi2Discard,
    error: fmi2Error,
    fatal: fmi2Fatal,
};

fmi_model::adapter_instance!(Instance, Fmi2, INSTANCE_TAG);

fn any_type(_: &VarType) -> bool {
    true
}

impl<M: Model> Instance<M> {
    /// `fmi2Instantiate` after the C arguments were checked. Fails with a message for the logger.
    /// `model_exchange_exported`: the binary exports the Model Exchange functions (the
    /// `export_fmu!(M, model_exchange)` form); an ME instance also needs the table to offer ME.
    pub fn new(
        logger: Logger,
        fmu_type: fmi2Type,
        guid_given: &str,
        guid: &'static str,
        model_exchange_exported: bool,
    ) -> Result<Self, String> {
        let offers_me = model_exchange_exported && M::info().model_exchange.is_some();
        let interface = match fmu_type {
            fmi2CoSimulation => Interface::CoSimulation,
            fmi2ModelExchange if offers_me => Interface::ModelExchange,
            fmi2ModelExchange => {
                return Err(format!(
                    "fmi2Instantiate: fmuType fmi2ModelExchange ({fmi2ModelExchange}) requested, this FMU only \
                     supports Co-Simulation ({fmi2CoSimulation})"
                ));
            }
            other => {
                let supported = if offers_me {
                    format!(
                        "fmi2ModelExchange ({fmi2ModelExchange}) or fmi2CoSimulation ({fmi2CoSimulation})"
                    )
                } else {
                    format!("only Co-Simulation ({fmi2CoSimulation})")
                };
                return Err(format!(
                    "fmi2Instantiate: fmuType {other} requested, this FMU supports {supported}"
                ));
            }
        };
        if guid_given != guid {
            return Err(format!(
                "fmi2Instantiate: GUID {guid_given} does not match this FMU's GUID {guid}: the modelDescription.xml \
                 and the binary come from different builds"
            ));
        }
        Ok(Self {
            tag: INSTANCE_TAG,
            // The FMI 3.0-only event-indicator variables are not FMI 2.0 variables.
            core: Core::new(logger, interface, |v| !v.event_indicator)?,
            guid,
            tolerance: None,
            last_successful_time: 0.0,
        })
    }

    // ---------------------------------------------------------------- common API

    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> fmi2Status {
        self.core
            .set_debug_logging("fmi2SetDebugLogging", allowed::SET_DEBUG_LOGGING, on, categories)
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> fmi2Status {
        const F: &str = "fmi2SetupExperiment";
        let outcome = (|| {
            self.enter(F, allowed::SETUP_EXPERIMENT)?;
            self.check_experiment(F, tolerance, start, stop)?;
            self.start_time = start;
            self.tolerance = tolerance;
            self.time = start;
            self.last_successful_time = start;
            self.stop_time = stop;
            Ok(fmi2OK)
        })();
        fold(outcome)
    }

    pub fn enter_initialization_mode(&mut self) -> fmi2Status {
        const F: &str = "fmi2EnterInitializationMode";
        if let Err(s) = self.enter(F, allowed::ENTER_INITIALIZATION_MODE) {
            return s;
        }
        let (start, stop, tolerance) = (self.start_time, self.stop_time, self.tolerance);
        if let Err(e) = self.model.enter_initialization(start, stop, tolerance) {
            return self.model_failure(F, e);
        }
        self.state = LifecycleState::InitializationMode;
        self.event("entered initialization mode");
        fmi2OK
    }

    /// FMI 2.0 §3.2.3: a Model Exchange instance leaves initialisation in event mode.
    pub fn exit_initialization_mode(&mut self) -> fmi2Status {
        self.core
            .exit_initialization_mode("fmi2ExitInitializationMode", allowed::EXIT_INITIALIZATION_MODE)
    }

    pub fn terminate(&mut self) -> fmi2Status {
        self.core.terminate("fmi2Terminate", allowed::TERMINATE)
    }

    pub fn reset(&mut self) -> fmi2Status {
        match self.core.reset("fmi2Reset", allowed::RESET) {
            Ok(()) => {
                self.tolerance = None;
                self.last_successful_time = 0.0;
                fmi2OK
            }
            Err(s) => s,
        }
    }

    // ---------------------------------------------------------------- get / set

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> fmi2Status {
        self.get_with("fmi2GetReal", BaseType::Real, vrs, values, M::get_float64)
    }
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> fmi2Status {
        self.get_with("fmi2GetInteger", BaseType::Integer, vrs, values, M::get_int32)
    }
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [fmi2Boolean]) -> fmi2Status {
        let mut flags = vec![false; vrs.len()];
        let status = self.get_with(
            "fmi2GetBoolean",
            BaseType::Boolean,
            vrs,
            &mut flags,
            M::get_boolean,
        );
        if status == fmi2OK {
            for (slot, &b) in values.iter_mut().zip(&flags) {
                *slot = if b { fmi2True } else { fmi2False };
            }
        }
        status
    }

    /// `fmi2GetString`: the returned pointers stay valid until the next `fmi2GetString` call,
    /// or until the instance is freed.
    pub fn get_string(&mut self, vrs: &[u32], values: &mut [fmi2String]) -> fmi2Status {
        self.core.get_string("fmi2GetString", allowed::GET, vrs, values)
    }

    /// One `fmi2Get*`: the state check, every value reference against the table, then one call
    /// of the model for the whole slice.
    fn get_with<T>(
        &mut self,
        function: &str,
        base: BaseType,
        vrs: &[u32],
        values: &mut [T],
        get: impl Fn(&M, &[u32], &mut [T]) -> crate::model::ModelResult,
    ) -> fmi2Status {
        // A constant name: no allocation in a get/set call (tests/tests/no_alloc_in_step.rs).
        let wanted = base.name();
        let core = &mut self.core;
        if let Err(s) = core.check_get(function, allowed::GET, vrs, values.len(), base, wanted, any_type) {
            return s;
        }
        core.call_get(function, vrs, values, get)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        self.set_with(
            "fmi2SetReal",
            allowed::SET_REAL,
            BaseType::Real,
            vrs,
            values,
            M::set_float64,
        )
    }
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        self.set_with(
            "fmi2SetInteger",
            allowed::SET_NON_REAL,
            BaseType::Integer,
            vrs,
            values,
            M::set_int32,
        )
    }
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[fmi2Boolean]) -> fmi2Status {
        let flags: Vec<bool> = values.iter().map(|&v| v != fmi2False).collect();
        self.set_with(
            "fmi2SetBoolean",
            allowed::SET_NON_REAL,
            BaseType::Boolean,
            vrs,
            &flags,
            M::set_boolean,
        )
    }
    pub fn set_string(&mut self, vrs: &[u32], values: &[String]) -> fmi2Status {
        let strs: Vec<&str> = values.iter().map(String::as_str).collect();
        self.set_with(
            "fmi2SetString",
            allowed::SET_NON_REAL,
            BaseType::String,
            vrs,
            &strs,
            |m, vrs, v| m.set_string(vrs, v),
        )
    }

    /// One `fmi2Set*` (`fmi_model::instance::Core::set_with`: a refused value sets nothing).
    fn set_with<T: CheckedValue>(
        &mut self,
        function: &str,
        mask: StateMask,
        base: BaseType,
        vrs: &[u32],
        values: &[T],
        set: impl Fn(&mut M, &[u32], &[T]) -> crate::model::ModelResult,
    ) -> fmi2Status {
        // A constant name: no allocation in a get/set call (tests/tests/no_alloc_in_step.rs).
        let wanted = base.name();
        self.core
            .set_with(function, mask, base, wanted, any_type, vrs, values, set)
    }

    // ---------------------------------------------------------------- stepping

    pub fn do_step(&mut self, t: f64, h: f64) -> fmi2Status {
        const F: &str = "fmi2DoStep";
        let outcome = (|| {
            self.require(F, Interface::CoSimulation)?;
            self.enter(F, allowed::DO_STEP)?;
            self.check_step(F, t, h)?;
            let mut log = Log::default();
            let result = self.model.do_step(t, h, &mut log);
            let status = self.flush(log);
            let outcome = match result {
                Ok(outcome) => outcome,
                Err(e) => {
                    if e.severity == Severity::Discard {
                        self.state = LifecycleState::StepFailed;
                        self.last_successful_time = t;
                    }
                    return Err(self.model_failure(F, e));
                }
            };
            if !outcome.is_complete() {
                return Err(self.step_ended_early(t, h, outcome));
            }
            self.time = t + h;
            self.last_successful_time = self.time;
            self.check_outputs_finite(F)?;
            Ok(status)
        })();
        fold(outcome)
    }

    /// FMI 2.0 has no early return: a step that ended before `t + h` (or asks to terminate) is
    /// `fmi2Discard`, with the time reached in `fmi2LastSuccessfulTime` and the request to end in
    /// `fmi2Terminated` (FMI 2.0.1 §4.2.3).
    fn step_ended_early(&mut self, t: f64, h: f64, outcome: StepOutcome) -> fmi2Status {
        let reached = outcome.last_successful_time;
        if let Err(s) = self.check_reached("fmi2DoStep", t, h, reached) {
            return s;
        }
        self.state = LifecycleState::StepFailed;
        self.time = reached;
        self.last_successful_time = reached;
        self.terminated = outcome.terminate;
        let why = if outcome.terminate {
            "the model ends the simulation"
        } else {
            "the step ended early"
        };
        self.fail(
            fmi2Discard,
            &format!("fmi2DoStep: {why} at t = {reached} (step [{t}, {}])", t + h),
        )
    }

    /// `fmi2CancelStep`: our steps are synchronous, so the state table never allows it.
    pub fn cancel_step(&mut self) -> fmi2Status {
        match self
            .require("fmi2CancelStep", Interface::CoSimulation)
            .and_then(|()| self.enter("fmi2CancelStep", allowed::CANCEL_STEP))
        {
            Ok(()) => fmi2OK,
            Err(s) => s,
        }
    }

    /// `fmi2GetStatus`, after `ffi.rs` refused a NULL `value`.
    pub fn get_status(&mut self, kind: fmi2StatusKind, value: &mut fmi2Status) -> fmi2Status {
        self.status_of("fmi2GetStatus", kind, value, |v| match v {
            StatusValue::Status(s) => Some(s),
            _ => None,
        })
    }

    /// `fmi2GetRealStatus`, after `ffi.rs` refused a NULL `value`.
    pub fn get_real_status(&mut self, kind: fmi2StatusKind, value: &mut f64) -> fmi2Status {
        self.status_of("fmi2GetRealStatus", kind, value, |v| match v {
            StatusValue::Real(t) => Some(t),
            _ => None,
        })
    }

    /// `fmi2GetBooleanStatus`, after `ffi.rs` refused a NULL `value`.
    pub fn get_boolean_status(&mut self, kind: fmi2StatusKind, value: &mut fmi2Boolean) -> fmi2Status {
        self.status_of("fmi2GetBooleanStatus", kind, value, |v| match v {
            StatusValue::Boolean(b) => Some(if b { fmi2True } else { fmi2False }),
            _ => None,
        })
    }

    /// `fmi2GetIntegerStatus` / `fmi2GetStringStatus`: no status kind has these types.
    pub fn status_of_unavailable_type(&mut self, function: &str) -> fmi2Status {
        if let Err(s) = self
            .require(function, Interface::CoSimulation)
            .and_then(|()| self.enter(function, allowed::GET_STATUS))
        {
            return s;
        }
        self.logger.log(
            fmi2Discard,
            "logStatusDiscard",
            &format!("{function}: no status of this type"),
        );
        fmi2Discard
    }

    /// One `fmi2Get*Status`: the state check, the value of `kind`, Discard if it has another type.
    fn status_of<T>(
        &mut self,
        function: &str,
        kind: fmi2StatusKind,
        value: &mut T,
        typed: impl FnOnce(StatusValue) -> Option<T>,
    ) -> fmi2Status {
        let status = match self.status_value(function, kind) {
            Ok(status) => status,
            Err(s) => return s,
        };
        match typed(status) {
            Some(v) => {
                *value = v;
                fmi2OK
            }
            None => {
                let m = format!("{function}: status kind {kind} has another type");
                self.logger.log(fmi2Discard, "logStatusDiscard", &m);
                fmi2Discard
            }
        }
    }

    fn status_value(&mut self, function: &str, kind: fmi2StatusKind) -> Result<StatusValue, fmi2Status> {
        self.require(function, Interface::CoSimulation)?;
        self.enter(function, allowed::GET_STATUS)?;
        match kind {
            fmi2LastSuccessfulTime => Ok(StatusValue::Real(self.last_successful_time)),
            fmi2Terminated => Ok(StatusValue::Boolean(self.terminated)),
            fmi2DoStepStatus => Ok(StatusValue::Status(match self.state {
                LifecycleState::StepFailed => fmi2Discard,
                _ => fmi2OK,
            })),
            _ => {
                let m = format!("{function}: status kind {kind} is not provided (fmi2DoStep is synchronous)");
                self.logger.log(fmi2Discard, "logStatusDiscard", &m);
                Err(fmi2Discard)
            }
        }
    }

    /// A function whose capability flag is false. `interface`: the one interface it belongs to
    /// (`None`: both), refused first on an instance of the other.
    pub fn unsupported(
        &mut self,
        function: &str,
        interface: Option<Interface>,
        mask: StateMask,
        why: &str,
    ) -> fmi2Status {
        self.core.unsupported(function, interface, mask, why)
    }
}

/// Values returned by the `fmi2Get*Status` family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StatusValue {
    Status(fmi2Status),
    Real(f64),
    Boolean(bool),
}
