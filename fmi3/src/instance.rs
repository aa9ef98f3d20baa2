//! One FMU instance: the FMI 3.0 state machine around a [`Model`], in safe Rust.
//!
//! Every public method is one FMI 3.0 function with its C arguments already turned into slices
//! and strings by `ffi.rs`, which decides nothing itself. Each method checks the state table
//! ("illegal call sequence"), the interface, the arguments (lengths, value references and their
//! types, whether a variable may be set now, the table's value checks), then makes one call of
//! the model, folds the result into an `fmi3Status`, logs the reason of any failure, and moves
//! the instance to Error (or Fatal) when the standard says so.

use fmi_model::adapter::{self, StatusCodes};
use fmi_model::instance::{Core, ModelExchangeFunctions, Version, fold, is_real};
use fmi_model::table::CheckedValue;
use fmi3_sys::*;
use model_description::{BaseType, ScalarVariable, VarType};

use crate::logging::{Callback, Logger};
use crate::state::{Interface, State, StateMask, allowed};
use crate::{Log, Model, ModelResult};

/// First field of every instance, so that a pointer that is not ours is (usually) refused.
pub const INSTANCE_TAG: u64 = 0x4548_5241_464d_5533; // "3UMFARHE"

/// The event indicators of a Model Exchange model (`ContinuousModel::event_indicators`), kept as
/// a function so that the Co-Simulation code needs no `ContinuousModel` bound: the FMI 3.0
/// event-indicator variables are read through it.
pub type EventIndicatorsFn<M> = fn(&M, &mut [f64]) -> ModelResult;

/// What `fmi3DoStep` reports besides its status.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// FMI 3.0 for the version-neutral core: its status, states, logger and names.
#[derive(Debug)]
pub enum Fmi3 {}

impl Version for Fmi3 {
    type Status = fmi3Status;
    type State = State;
    type Emitter = Callback;
    const STATUS: StatusCodes<fmi3Status> = STATUS;
    const INSTANTIATED: State = State::Instantiated;
    const INITIALIZATION_MODE: State = State::InitializationMode;
    const STEP_MODE: State = State::StepMode;
    const EVENT_MODE: State = State::EventMode;
    const CONTINUOUS_TIME_MODE: State = State::ContinuousTimeMode;
    const TERMINATED: State = State::Terminated;
    const ERROR: State = State::Error;
    const FATAL: State = State::Fatal;
    fn describe(state: State) -> String {
        fmi_model::instance::States::name(state).to_string()
    }
    fn type_name(v: &ScalarVariable) -> String {
        type_name(v).to_string()
    }
    const REAL: &'static str = "Float64";
    const NX_ARG: &'static str = "nContinuousStates";
    const NZ_ARG: &'static str = "nEventIndicators";
    const X_ARG: &'static str = "continuousStates";
    const ME: ModelExchangeFunctions<State> = allowed::MODEL_EXCHANGE;
}

pub struct Instance<M: Model> {
    pub(crate) tag: u64,
    /// What both versions keep alike (state, times, logger, model).
    pub(crate) core: Core<Fmi3, M>,
    pub(crate) token: &'static str,
    /// `fmi3InstantiateCoSimulation`'s earlyReturnAllowed.
    pub(crate) early_return_allowed: bool,
    /// Value references of the event-indicator variables, in indicator order.
    event_indicator_vrs: Vec<u32>,
    /// The value reference of `time`, the independent variable the FMI 3.0 description adds.
    time_vr: u32,
    pub(crate) event_indicators: Option<EventIndicatorsFn<M>>,
}

/// This version's status values, for the version-neutral folding in `fmi_model::adapter`.
pub(crate) const STATUS: StatusCodes<fmi3Status> = StatusCodes {
    ok: fmi3OK,
    warning: fmi3Warning,
    discard: fmi3Discard,
    error: fmi3Error,
    fatal: fmi3Fatal,
};

fmi_model::adapter_instance!(Instance, Fmi3, INSTANCE_TAG);

/// The FMI 3.0 type name of a variable (FMI 2.0 Real is Float64, Integer is Int32; Enumeration
/// travels as Int64 in FMI 3.0).
pub fn type_name(v: &ScalarVariable) -> &'static str {
    match v.var_type {
        VarType::Real { .. } => "Float64",
        VarType::Integer { .. } => "Int32",
        VarType::Enumeration { .. } => "Enumeration (Int64)",
        VarType::Boolean { .. } => "Boolean",
        VarType::String { .. } => "String",
    }
}

impl<M: Model> Instance<M> {
    /// After the C arguments were checked. `token_given` must be this build's instantiation
    /// token. Fails with a message for the logger.
    pub fn new(
        logger: Logger,
        interface: Interface,
        token_given: &str,
        token: &'static str,
        event_indicators: Option<EventIndicatorsFn<M>>,
    ) -> Result<Self, String> {
        if token_given != token {
            return Err(format!(
                "instantiationToken {token_given} does not match this FMU's token {token}: the modelDescription.xml \
                 and the binary come from different builds"
            ));
        }
        let info = M::info();
        Ok(Self {
            tag: INSTANCE_TAG,
            core: Core::new(logger, interface, |_| true)?,
            token,
            early_return_allowed: false,
            event_indicator_vrs: info
                .event_indicator_variables()
                .map(|v| v.value_reference)
                .collect(),
            event_indicators,
            time_vr: model_description::fmi3_time_value_reference(info),
        })
    }

    // ---------------------------------------------------------------- common API

    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> fmi3Status {
        self.core
            .set_debug_logging("fmi3SetDebugLogging", allowed::SET_DEBUG_LOGGING, on, categories)
    }

    /// `fmi3EnterConfigurationMode`: no table here declares structural parameters.
    pub fn enter_configuration_mode(&mut self) -> fmi3Status {
        const F: &str = "fmi3EnterConfigurationMode";
        if let Err(s) = self.enter(F, allowed::ENTER_CONFIGURATION_MODE) {
            return s;
        }
        self.fail(
            fmi3Error,
            &format!("{F}: this FMU has no structural parameters, so it has no Configuration Mode"),
        )
    }

    pub fn exit_configuration_mode(&mut self) -> fmi3Status {
        match self.enter("fmi3ExitConfigurationMode", allowed::EXIT_CONFIGURATION_MODE) {
            Ok(()) => fmi3OK,
            Err(s) => s,
        }
    }

    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> fmi3Status {
        const F: &str = "fmi3EnterInitializationMode";
        let outcome = (|| {
            self.enter(F, allowed::ENTER_INITIALIZATION_MODE)?;
            self.check_experiment(F, tolerance, start, stop)?;
            if let Err(e) = self.model.enter_initialization(start, stop, tolerance) {
                return Err(self.model_failure(F, e));
            }
            self.start_time = start;
            self.time = start;
            self.stop_time = stop;
            self.state = State::InitializationMode;
            self.event("entered Initialization Mode");
            Ok(fmi3OK)
        })();
        fold(outcome)
    }

    /// FMI 3.0 §3.2: Model Exchange leaves initialisation into Event Mode.
    pub fn exit_initialization_mode(&mut self) -> fmi3Status {
        self.core
            .exit_initialization_mode("fmi3ExitInitializationMode", allowed::EXIT_INITIALIZATION_MODE)
    }

    pub fn terminate(&mut self) -> fmi3Status {
        self.core.terminate("fmi3Terminate", allowed::TERMINATE)
    }

    pub fn reset(&mut self) -> fmi3Status {
        match self.core.reset("fmi3Reset", allowed::RESET) {
            Ok(()) => fmi3OK,
            Err(s) => s,
        }
    }

    /// A function of a capability this FMU does not have: the interface and state checks, then
    /// `fmi3Error` naming the function and why.
    pub fn unsupported(
        &mut self,
        function: &str,
        interface: Option<Interface>,
        mask: StateMask,
        why: &str,
    ) -> fmi3Status {
        self.core.unsupported(function, interface, mask, why)
    }

    /// A getter or setter of a type no variable of this FMU has (Float32, Int8 … UInt64 but
    /// Enumeration, Binary, Clock): OK for no value references, else `fmi3Error` naming the
    /// first value reference and what it is.
    pub fn no_such_type(&mut self, function: &str, setter: bool, wanted: &str, vrs: &[u32]) -> fmi3Status {
        let mask = if setter { allowed::SET } else { allowed::GET };
        if let Err(s) = self.enter(function, mask) {
            return s;
        }
        let Some(&vr) = vrs.first() else {
            return fmi3OK;
        };
        let what =
            adapter::no_such_variable(&self.lookup, function, vr, wanted, |v| type_name(v).to_string());
        self.fail(
            fmi3Error,
            &format!("{what} (this FMU declares Float64, Int32, Boolean and String variables only)"),
        )
    }

    // ---------------------------------------------------------------- get

    /// `fmi3GetFloat64`. Besides the table's Float64 variables, the adapter serves the ones the
    /// FMI 3.0 description adds: `time` (the independent variable) and the event indicators
    /// (from `ContinuousModel::event_indicators`).
    pub fn get_float64(&mut self, vrs: &[u32], values: &mut [f64]) -> fmi3Status {
        const F: &str = "fmi3GetFloat64";
        let outcome = (|| {
            self.enter(F, allowed::GET)?;
            self.check_counts(F, vrs.len(), values.len())?;
            for &vr in vrs {
                if vr != self.time_vr {
                    self.variable(F, vr, BaseType::Real, "Float64", is_real)?;
                }
            }
            if vrs.is_empty() {
                return Ok(fmi3OK);
            }
            let special = |vr: &u32| *vr == self.time_vr || self.event_indicator_vrs.contains(vr);
            if !vrs.iter().any(special) {
                return match self.model.get_float64(vrs, values) {
                    Ok(()) => Ok(fmi3OK),
                    Err(e) => Err(self.model_failure(F, e)),
                };
            }
            let mut z = vec![0.0; self.event_indicator_vrs.len()];
            if vrs.iter().any(|vr| self.event_indicator_vrs.contains(vr)) {
                let Some(indicators) = self.event_indicators else {
                    return Err(self.fail(fmi3Error, &format!("{F}: this binary serves no event indicators")));
                };
                if let Err(e) = indicators(&self.model, &mut z) {
                    return Err(self.model_failure(F, e));
                }
            }
            for (i, &vr) in vrs.iter().enumerate() {
                if vr == self.time_vr {
                    values[i] = self.time;
                } else if let Some(k) = self.event_indicator_vrs.iter().position(|&e| e == vr) {
                    values[i] = z[k];
                } else if let Err(e) = self
                    .model
                    .get_float64(std::slice::from_ref(&vr), std::slice::from_mut(&mut values[i]))
                {
                    return Err(self.model_failure(F, e));
                }
            }
            Ok(fmi3OK)
        })();
        fold(outcome)
    }

    pub fn get_int32(&mut self, vrs: &[u32], values: &mut [i32]) -> fmi3Status {
        const F: &str = "fmi3GetInt32";
        if let Err(s) = self.core.check_get(
            F,
            allowed::GET,
            vrs,
            values.len(),
            BaseType::Integer,
            "Int32",
            is_integer,
        ) {
            return s;
        }
        self.call_get(F, vrs, values, M::get_int32)
    }

    /// `fmi3GetInt64`: the Enumeration variables (FMI 3.0 passes them as Int64).
    pub fn get_int64(&mut self, vrs: &[u32], values: &mut [i64]) -> fmi3Status {
        const F: &str = "fmi3GetInt64";
        if let Err(s) = self.core.check_get(
            F,
            allowed::GET,
            vrs,
            values.len(),
            BaseType::Integer,
            "Int64",
            is_enumeration,
        ) {
            return s;
        }
        let mut v = vec![0i32; vrs.len()];
        let status = self.call_get(F, vrs, &mut v, M::get_int32);
        if status == fmi3OK {
            for (slot, x) in values.iter_mut().zip(v) {
                *slot = i64::from(x);
            }
        }
        status
    }

    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> fmi3Status {
        const F: &str = "fmi3GetBoolean";
        if let Err(s) = self.core.check_get(
            F,
            allowed::GET,
            vrs,
            values.len(),
            BaseType::Boolean,
            "Boolean",
            |_| true,
        ) {
            return s;
        }
        self.call_get(F, vrs, values, M::get_boolean)
    }

    /// `fmi3GetString`: the returned pointers stay valid until the next `fmi3GetString` call or
    /// until the instance is freed.
    pub fn get_string(&mut self, vrs: &[u32], values: &mut [fmi3String]) -> fmi3Status {
        self.core.get_string("fmi3GetString", allowed::GET, vrs, values)
    }

    // ---------------------------------------------------------------- set

    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> fmi3Status {
        self.set_with(
            "fmi3SetFloat64",
            BaseType::Real,
            "Float64",
            is_real,
            vrs,
            values,
            |m, v, x| m.set_float64(v, x),
        )
    }
    pub fn set_int32(&mut self, vrs: &[u32], values: &[i32]) -> fmi3Status {
        self.set_with(
            "fmi3SetInt32",
            BaseType::Integer,
            "Int32",
            is_integer,
            vrs,
            values,
            |m, v, x| m.set_int32(v, x),
        )
    }
    /// `fmi3SetInt64`: Enumeration variables; a value outside Int32 is refused by name.
    pub fn set_int64(&mut self, vrs: &[u32], values: &[i64]) -> fmi3Status {
        const F: &str = "fmi3SetInt64";
        let mut narrow = Vec::with_capacity(values.len());
        for (&vr, &x) in vrs.iter().zip(values) {
            match i32::try_from(x) {
                Ok(x) => narrow.push(x),
                Err(_) => {
                    return self.fail(
                        fmi3Error,
                        &format!("{F}: value {x} for value reference {vr} is not an item of its enumeration"),
                    );
                }
            }
        }
        if values.len() != vrs.len() {
            narrow.resize(values.len(), 0);
        }
        self.set_with(
            F,
            BaseType::Integer,
            "Int64",
            is_enumeration,
            vrs,
            &narrow,
            |m, v, x| m.set_int32(v, x),
        )
    }
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> fmi3Status {
        self.set_with(
            "fmi3SetBoolean",
            BaseType::Boolean,
            "Boolean",
            |_| true,
            vrs,
            values,
            |m, v, x| m.set_boolean(v, x),
        )
    }
    pub fn set_string(&mut self, vrs: &[u32], values: &[String]) -> fmi3Status {
        let strs: Vec<&str> = values.iter().map(String::as_str).collect();
        self.set_with(
            "fmi3SetString",
            BaseType::String,
            "String",
            |_| true,
            vrs,
            &strs,
            |m, v, x| m.set_string(v, x),
        )
    }

    /// One `fmi3Set*` (`fmi_model::instance::Core::set_with`: a refused value sets nothing).
    #[allow(clippy::too_many_arguments)]
    fn set_with<T: CheckedValue>(
        &mut self,
        function: &str,
        base: BaseType,
        wanted: &str,
        accept: fn(&VarType) -> bool,
        vrs: &[u32],
        values: &[T],
        set: impl Fn(&mut M, &[u32], &[T]) -> ModelResult,
    ) -> fmi3Status {
        self.core
            .set_with(function, allowed::SET, base, wanted, accept, vrs, values, set)
    }

    // ---------------------------------------------------------------- Co-Simulation

    /// `fmi3DoStep`. The model's [`crate::StepOutcome`] gives terminateSimulation, earlyReturn
    /// and lastSuccessfulTime; an early return the importer did not allow
    /// (`earlyReturnAllowed = false`) is `fmi3Discard` with the time reached.
    /// eventHandlingNeeded is never set: Event Mode in Co-Simulation is not offered
    /// (`hasEventMode="false"`; `eventModeUsed` is refused at instantiation).
    pub fn do_step(&mut self, t: f64, h: f64, report: &mut StepReport) -> fmi3Status {
        const F: &str = "fmi3DoStep";
        *report = StepReport {
            last_successful_time: self.time,
            ..StepReport::default()
        };
        let outcome = (|| {
            self.require(F, Interface::CoSimulation)?;
            self.enter(F, allowed::DO_STEP)?;
            if self.terminated {
                let m = format!(
                    "{F}: the model ended the simulation at t = {} (terminateSimulation): call fmi3Terminate",
                    self.time
                );
                return Err(self.fail(fmi3Error, &m));
            }
            self.check_step(F, t, h)?;
            let mut log = Log::default();
            let result = self.model.do_step(t, h, &mut log);
            let status = self.flush(log);
            let outcome = match result {
                Ok(outcome) => outcome,
                Err(e) => return Err(self.model_failure(F, e)),
            };
            if outcome.is_complete() {
                self.time = t + h;
                report.last_successful_time = self.time;
                self.check_outputs_finite(F)?;
                return Ok(status);
            }
            let reached = outcome.last_successful_time;
            self.check_reached(F, t, h, reached)?;
            self.time = reached;
            report.last_successful_time = reached;
            report.terminate_simulation = outcome.terminate;
            if outcome.terminate {
                self.terminated = true;
                self.event(&format!("{F}: the model ends the simulation at t = {reached}"));
            }
            let early = outcome.early_return || reached < t + h;
            if early && !self.early_return_allowed {
                let m = format!(
                    "{F}: the step ended early at t = {reached} (step [{t}, {}]) and the importer did not allow \
                     early return",
                    t + h
                );
                return Err(self.fail(fmi3Discard, &m));
            }
            report.early_return = early;
            Ok(status)
        })();
        fold(outcome)
    }

    /// `fmi3EnterEventMode` on a Co-Simulation instance: Event Mode is not offered.
    pub fn enter_event_mode_co_simulation(&mut self) -> fmi3Status {
        self.unsupported(
            "fmi3EnterEventMode",
            None,
            allowed::ENTER_EVENT_MODE,
            "hasEventMode=false: this Co-Simulation FMU has no Event Mode",
        )
    }
}

fn is_integer(t: &VarType) -> bool {
    matches!(t, VarType::Integer { .. })
}
fn is_enumeration(t: &VarType) -> bool {
    matches!(t, VarType::Enumeration { .. })
}
