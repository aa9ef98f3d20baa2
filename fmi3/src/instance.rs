//! One FMU instance: the FMI 3.0 state machine around a [`Model`], in safe Rust.
//!
//! Every public method is one FMI 3.0 function with its C arguments already turned into slices
//! and strings by `ffi.rs`, which decides nothing itself. Each method checks the state table
//! ("illegal call sequence"), the interface, the arguments (lengths, value references and their
//! types, whether a variable may be set now, the table's value checks), then makes one call of
//! the model, folds the result into an `fmi3Status`, logs the reason of any failure, and moves
//! the instance to Error (or Fatal) when the standard says so.

use std::ffi::CString;

use fmi_model::adapter::{self, StatusCodes};
use fmi_model::table::{CheckedValue, SetPhase, VrLookup, check_ranges, check_settable, fresh_model};
use fmi3_sys::*;
use model_description::{BaseType, Causality, ScalarVariable, VarType};

use crate::logging::{Logger, category_of, to_cstring};
use crate::state::{Interface, State, StateMask, allowed};
use crate::{Log, Model, ModelError, ModelResult};

/// First field of every instance, so that a pointer that is not ours is (usually) refused.
pub const INSTANCE_TAG: u64 = 0x4548_5241_464d_5533; // "3UMFARHE"

/// Relative tolerance when comparing a communication point with the end of the previous step.
const TIME_TOLERANCE: f64 = 1e-9;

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

pub struct Instance<M: Model> {
    pub(crate) tag: u64,
    pub(crate) logger: Logger,
    pub(crate) interface: Interface,
    pub(crate) token: &'static str,
    pub(crate) state: State,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    /// The model asked to end the simulation (`terminateSimulation`).
    pub(crate) terminated: bool,
    /// `fmi3InstantiateCoSimulation`'s earlyReturnAllowed.
    pub(crate) early_return_allowed: bool,
    pub(crate) lookup: VrLookup,
    pub(crate) nx: usize,
    pub(crate) nz: usize,
    /// Value references of the event-indicator variables, in indicator order.
    event_indicator_vrs: Vec<u32>,
    /// The value reference of `time`, the independent variable the FMI 3.0 description adds.
    time_vr: u32,
    pub(crate) event_indicators: Option<EventIndicatorsFn<M>>,
    /// Strings returned by the last `fmi3GetString`, alive until the next call.
    returned_strings: Vec<CString>,
    pub(crate) model: M,
}

type Outcome = Result<fmi3Status, fmi3Status>;

/// This version's status values, for the version-neutral folding in `fmi_model::adapter`.
pub(crate) const STATUS: StatusCodes<fmi3Status> = StatusCodes {
    ok: fmi3OK,
    warning: fmi3Warning,
    discard: fmi3Discard,
    error: fmi3Error,
    fatal: fmi3Fatal,
};

impl<M: Model> fmi_ffi::Guarded for Instance<M> {
    type Status = fmi3Status;
    const REFUSED: fmi3Status = fmi3Error;
    const TAG: u64 = INSTANCE_TAG;
    fn tag(&self) -> u64 {
        self.tag
    }
    fn clear_tag(&mut self) {
        self.tag = 0;
    }
    fn internal_error(&mut self, message: &str) -> fmi3Status {
        self.fail(fmi3Error, message)
    }
}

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
        let model = fresh_model::<M>()?;
        Ok(Self {
            tag: INSTANCE_TAG,
            logger,
            interface,
            token,
            state: State::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            terminated: false,
            early_return_allowed: false,
            lookup: VrLookup::new(info, |_| true),
            nx: info
                .variables
                .iter()
                .filter(|v| v.derivative_of.is_some())
                .count(),
            nz: info.model_exchange.map_or(0, |me| me.number_of_event_indicators),
            event_indicator_vrs: info
                .event_indicator_variables()
                .map(|v| v.value_reference)
                .collect(),
            event_indicators,
            time_vr: model_description::fmi3_time_value_reference(info),
            returned_strings: Vec::new(),
            model,
        })
    }

    pub fn state(&self) -> State {
        self.state
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn interface(&self) -> Interface {
        self.interface
    }

    // ---------------------------------------------------------------- helpers

    pub(crate) fn enter(&mut self, function: &str, mask: StateMask) -> Result<(), fmi3Status> {
        if mask.allows(self.state) {
            return Ok(());
        }
        let message = adapter::illegal_call_sequence(function, self.state.name());
        Err(self.fail(fmi3Error, &message))
    }

    pub(crate) fn require(&mut self, function: &str, interface: Interface) -> Result<(), fmi3Status> {
        if self.interface == interface {
            return Ok(());
        }
        let message = adapter::wrong_interface(function, interface.name(), self.interface.name());
        Err(self.fail(fmi3Error, &message))
    }

    /// A NULL array or pointer argument of `function` (`n` is its length).
    pub fn null_argument(&mut self, function: &str, what: &str, n: usize) -> fmi3Status {
        self.fail(fmi3Error, &adapter::null_argument(function, what, n))
    }

    /// Logs `message` with `status` and applies the state change the standard implies.
    pub fn fail(&mut self, status: fmi3Status, message: &str) -> fmi3Status {
        self.logger.log(status, category_of(status), message);
        match status {
            fmi3Error if self.state != State::Fatal => self.state = State::Error,
            fmi3Fatal => self.state = State::Fatal,
            _ => {}
        }
        status
    }

    pub(crate) fn model_failure(&mut self, function: &str, error: ModelError) -> fmi3Status {
        let status = STATUS.of_severity(error.severity);
        self.fail(status, &format!("{function}: {}", error.message))
    }

    pub(crate) fn flush(&self, log: Log) -> fmi3Status {
        STATUS.flush(log, |status, category, message| {
            self.logger.log(status, category, message)
        })
    }

    fn finish(outcome: Outcome) -> fmi3Status {
        match outcome {
            Ok(s) | Err(s) => s,
        }
    }

    /// The variable of `vr` if it has one of the types `accept` takes (`wanted` names them).
    pub(crate) fn variable(
        &mut self,
        function: &str,
        vr: u32,
        base: BaseType,
        wanted: &str,
        accept: fn(&VarType) -> bool,
    ) -> Result<&'static ScalarVariable, fmi3Status> {
        if let Some(v) = self.lookup.find(vr, base)
            && accept(&v.var_type)
        {
            return Ok(v);
        }
        let message =
            adapter::no_such_variable(&self.lookup, function, vr, wanted, |v| type_name(v).to_string());
        Err(self.fail(fmi3Error, &message))
    }

    /// The current state as far as setting a variable goes (`fmi_model::table::SetPhase`).
    fn set_phase(&self) -> SetPhase {
        match self.state {
            State::Instantiated => SetPhase::Instantiated,
            State::InitializationMode => SetPhase::Initialization,
            State::ContinuousTimeMode => SetPhase::ContinuousTime,
            _ => SetPhase::Initialised,
        }
    }

    /// May this variable be set in the current state? (the one rule of `fmi_model::table`)
    fn check_settable(&mut self, function: &str, var: &ScalarVariable) -> Result<(), fmi3Status> {
        check_settable(function, var, self.set_phase()).map_err(|message| self.fail(fmi3Error, &message))
    }

    /// Scalars only: `nValues` equals `nValueReferences` (FMI 3.0 §2.2.6.2 for arrays).
    fn check_counts(&mut self, function: &str, nvr: usize, n_values: usize) -> Result<(), fmi3Status> {
        if nvr == n_values {
            return Ok(());
        }
        let m = format!(
            "{function}: nValues = {n_values} for nValueReferences = {nvr}: every variable of this FMU is a scalar"
        );
        Err(self.fail(fmi3Error, &m))
    }

    // ---------------------------------------------------------------- common API

    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> fmi3Status {
        if let Err(s) = self.enter("fmi3SetDebugLogging", allowed::SET_DEBUG_LOGGING) {
            return s;
        }
        let unknown = self.logger.set_debug_logging(on, categories);
        if unknown.is_empty() {
            return fmi3OK;
        }
        self.logger.log(
            fmi3Warning,
            "logStatusWarning",
            &format!(
                "fmi3SetDebugLogging: unknown log categories ignored: {}",
                unknown.join(", ")
            ),
        );
        fmi3Warning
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
            if !start.is_finite() {
                return Err(self.fail(fmi3Error, &format!("{F}: startTime {start} is not finite")));
            }
            if let Some(stop) = stop
                && !(stop.is_finite() && stop >= start)
            {
                let m = format!("{F}: stopTime {stop} must be finite and >= startTime {start}");
                return Err(self.fail(fmi3Error, &m));
            }
            if let Some(tol) = tolerance
                && !(tol.is_finite() && tol > 0.0)
            {
                let m = format!("{F}: tolerance {tol} must be a positive number");
                return Err(self.fail(fmi3Error, &m));
            }
            if let Err(e) = self.model.enter_initialization(start, stop, tolerance) {
                return Err(self.model_failure(F, e));
            }
            self.start_time = start;
            self.time = start;
            self.stop_time = stop;
            self.state = State::InitializationMode;
            self.logger
                .log(fmi3OK, "logEvents", "entered Initialization Mode");
            Ok(fmi3OK)
        })();
        Self::finish(outcome)
    }

    pub fn exit_initialization_mode(&mut self) -> fmi3Status {
        const F: &str = "fmi3ExitInitializationMode";
        if let Err(s) = self.enter(F, allowed::EXIT_INITIALIZATION_MODE) {
            return s;
        }
        if let Err(reason) = check_ranges(&self.model) {
            return self.fail(fmi3Error, &format!("{F}: {reason}"));
        }
        let mut log = Log::default();
        match self.model.exit_initialization(&mut log) {
            Ok(()) => {
                let status = self.flush(log);
                self.state = match self.interface {
                    Interface::CoSimulation => State::StepMode,
                    // FMI 3.0 §3.2: Model Exchange leaves initialisation into Event Mode.
                    Interface::ModelExchange => State::EventMode,
                };
                self.logger
                    .log(fmi3OK, "logEvents", &format!("initialised at t = {}", self.time));
                status
            }
            Err(e) => {
                self.flush(log);
                self.model_failure(F, e)
            }
        }
    }

    pub fn terminate(&mut self) -> fmi3Status {
        if let Err(s) = self.enter("fmi3Terminate", allowed::TERMINATE) {
            return s;
        }
        self.state = State::Terminated;
        self.logger
            .log(fmi3OK, "logEvents", &format!("terminated at t = {}", self.time));
        fmi3OK
    }

    pub fn reset(&mut self) -> fmi3Status {
        if let Err(s) = self.enter("fmi3Reset", allowed::RESET) {
            return s;
        }
        match fresh_model::<M>() {
            Ok(model) => {
                self.model = model;
                self.state = State::Instantiated;
                self.time = 0.0;
                self.start_time = 0.0;
                self.stop_time = None;
                self.terminated = false;
                self.returned_strings.clear();
                self.logger
                    .log(fmi3OK, "logEvents", "reset to the just-instantiated state");
                fmi3OK
            }
            Err(message) => self.fail(fmi3Fatal, &format!("fmi3Reset: {message}")),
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
        if let Some(interface) = interface
            && let Err(s) = self.require(function, interface)
        {
            return s;
        }
        if let Err(s) = self.enter(function, mask) {
            return s;
        }
        self.fail(
            fmi3Error,
            &format!("{function}: not supported by this FMU ({why})"),
        )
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
        Self::finish(outcome)
    }

    pub fn get_int32(&mut self, vrs: &[u32], values: &mut [i32]) -> fmi3Status {
        const F: &str = "fmi3GetInt32";
        if let Err(s) = self.check_get(F, vrs, values.len(), BaseType::Integer, "Int32", is_integer) {
            return s;
        }
        self.call_get(F, vrs, values, M::get_int32)
    }

    /// `fmi3GetInt64`: the Enumeration variables (FMI 3.0 passes them as Int64).
    pub fn get_int64(&mut self, vrs: &[u32], values: &mut [i64]) -> fmi3Status {
        const F: &str = "fmi3GetInt64";
        if let Err(s) = self.check_get(F, vrs, values.len(), BaseType::Integer, "Int64", is_enumeration) {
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
        if let Err(s) = self.check_get(F, vrs, values.len(), BaseType::Boolean, "Boolean", |_| true) {
            return s;
        }
        self.call_get(F, vrs, values, M::get_boolean)
    }

    /// `fmi3GetString`: the returned pointers stay valid until the next `fmi3GetString` call or
    /// until the instance is freed.
    pub fn get_string(&mut self, vrs: &[u32], values: &mut [fmi3String]) -> fmi3Status {
        const F: &str = "fmi3GetString";
        if let Err(s) = self.check_get(F, vrs, values.len(), BaseType::String, "String", |_| true) {
            return s;
        }
        let mut strings = vec![String::new(); vrs.len()];
        let status = self.call_get(F, vrs, &mut strings, M::get_string);
        if status == fmi3OK {
            let strings: Vec<CString> = strings.iter().map(|s| to_cstring(s)).collect();
            for (slot, s) in values.iter_mut().zip(&strings) {
                *slot = s.as_ptr();
            }
            self.returned_strings = strings;
        }
        status
    }

    fn check_get(
        &mut self,
        function: &str,
        vrs: &[u32],
        n_values: usize,
        base: BaseType,
        wanted: &str,
        accept: fn(&VarType) -> bool,
    ) -> Result<(), fmi3Status> {
        self.enter(function, allowed::GET)?;
        self.check_counts(function, vrs.len(), n_values)?;
        for &vr in vrs {
            self.variable(function, vr, base, wanted, accept)?;
        }
        Ok(())
    }

    fn call_get<T>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &mut [T],
        get: impl Fn(&M, &[u32], &mut [T]) -> ModelResult,
    ) -> fmi3Status {
        if vrs.is_empty() {
            return fmi3OK;
        }
        match get(&self.model, vrs, values) {
            Ok(()) => fmi3OK,
            Err(e) => self.model_failure(function, e),
        }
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

    /// One `fmi3Set*`: the state check, the counts, then for every value reference its
    /// variable, whether it may be set now and whether the value passes the table's checks;
    /// only then one call of the model for the whole slice, so that a refused value sets nothing.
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
        let outcome = (|| {
            self.enter(function, allowed::SET)?;
            self.check_counts(function, vrs.len(), values.len())?;
            for (&vr, value) in vrs.iter().zip(values) {
                let var = self.variable(function, vr, base, wanted, accept)?;
                self.check_settable(function, var)?;
                if let Err(reason) = value.check(var, self.set_phase()) {
                    return Err(self.fail(fmi3Error, &format!("{function}: {reason}")));
                }
                if self.logger.logs_all() {
                    self.logger
                        .log(fmi3OK, "logAll", &format!("{function}: {} = {value:?}", var.name));
                }
            }
            if vrs.is_empty() {
                return Ok(fmi3OK);
            }
            match set(&mut self.model, vrs, values) {
                Ok(()) => Ok(fmi3OK),
                Err(e) => Err(self.model_failure(function, e)),
            }
        })();
        Self::finish(outcome)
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
            if !(h.is_finite() && h > 0.0) {
                let m = format!("{F}: communicationStepSize {h} must be a positive finite number");
                return Err(self.fail(fmi3Error, &m));
            }
            let tolerance = TIME_TOLERANCE * self.time.abs().max(h).max(1.0);
            if !t.is_finite() || (t - self.time).abs() > tolerance {
                let m = format!(
                    "{F}: currentCommunicationPoint {t} does not match the end of the previous step {} \
                     (FMU state not restored?)",
                    self.time
                );
                return Err(self.fail(fmi3Error, &m));
            }
            if let Some(stop) = self.stop_time
                && t + h > stop + tolerance
            {
                let m = format!("{F}: step to {} goes beyond the stopTime {stop}", t + h);
                return Err(self.fail(fmi3Error, &m));
            }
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
                self.check_outputs_finite()?;
                return Ok(status);
            }
            let reached = outcome.last_successful_time;
            if !(reached.is_finite() && reached >= t && reached <= t + h) {
                let m = format!(
                    "{F}: the model reports reaching t = {reached}, outside the step [{t}, {}]",
                    t + h
                );
                return Err(self.fail(fmi3Error, &m));
            }
            self.time = reached;
            report.last_successful_time = reached;
            report.terminate_simulation = outcome.terminate;
            if outcome.terminate {
                self.terminated = true;
                self.logger.log(
                    fmi3OK,
                    "logEvents",
                    &format!("{F}: the model ends the simulation at t = {reached}"),
                );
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
        Self::finish(outcome)
    }

    /// A step never returns OK with non-finite outputs.
    fn check_outputs_finite(&mut self) -> Result<(), fmi3Status> {
        for var in M::info().variables {
            if var.causality != Causality::Output || var.base_type() != BaseType::Real {
                continue;
            }
            let mut v = [0.0];
            match self.model.get_float64(&[var.value_reference], &mut v) {
                Ok(()) if v[0].is_finite() => {}
                Ok(()) => {
                    let m = format!(
                        "fmi3DoStep: output '{}' is {} at t = {}",
                        var.name, v[0], self.time
                    );
                    return Err(self.fail(fmi3Error, &m));
                }
                Err(e) => return Err(self.model_failure("fmi3DoStep", e)),
            }
        }
        Ok(())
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

fn is_real(t: &VarType) -> bool {
    matches!(t, VarType::Real { .. })
}
fn is_integer(t: &VarType) -> bool {
    matches!(t, VarType::Integer { .. })
}
fn is_enumeration(t: &VarType) -> bool {
    matches!(t, VarType::Enumeration { .. })
}
