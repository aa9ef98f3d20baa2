//! One FMU instance: the FMI 2.0 state machine around a [`Model`], in safe Rust.
//!
//! Every public method is one FMI function with its C arguments already turned into slices and
//! strings by `ffi.rs`, which decides nothing itself (the FMU-state functions are `fmi_ffi`'s, over
//! `FmuStateHost` in `fmu_state.rs`). Each method checks the
//! state table ("illegal call sequence"), the arguments left to check after it (a NULL FMU state
//! pointer), folds the result into an `fmi2Status`, logs the reason of any failure, and moves the
//! instance to the error (or fatal) state when the standard says so.

use std::ffi::CString;

use fmi_model::adapter::{self, StatusCodes};
use fmi2_sys::*;
use model_description::{BaseType, Causality, ScalarVariable};

use crate::lifecycle::{Interface, LifecycleState, StateMask, allowed};
use crate::logging::{Logger, category_of};
use crate::lookup::VrLookup;
use crate::model::{Log, Model, ModelError, Severity, StepOutcome};
use fmi_model::table::{CheckedValue, SetPhase, check_settable};

/// First field of every instance, so that a pointer that is not ours is (usually) refused.
pub const INSTANCE_TAG: u64 = 0x4548_5241_464d_5532; // "2UMFARHE"

/// Relative tolerance when comparing a communication point with the end of the previous step:
/// masters compute `t0 + k·h` or accumulate `t += h`, which differ by rounding only.
const TIME_TOLERANCE: f64 = 1e-9;

pub struct Instance<M: Model> {
    pub(crate) tag: u64,
    pub(crate) logger: Logger,
    /// The interface `fmi2Instantiate` asked for; fixed for the instance's life (reset keeps it).
    pub(crate) interface: Interface,
    pub(crate) guid: &'static str,
    pub(crate) state: LifecycleState,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    /// `fmi2SetupExperiment`'s tolerance, passed on at `fmi2EnterInitializationMode`.
    tolerance: Option<f64>,
    /// The model asked to end the simulation (`fmi2Terminated`).
    pub(crate) terminated: bool,
    pub(crate) last_successful_time: f64,
    pub(crate) lookup: VrLookup,
    /// Number of continuous states and of event indicators the table declares (Model Exchange).
    pub(crate) nx: usize,
    /// The value references of the continuous states, in state order (the knowns a directional
    /// derivative may name besides the inputs).
    pub(crate) state_vrs: Vec<u32>,
    pub(crate) nz: usize,
    /// Strings returned by the last `fmi2GetString`, alive until the next call (FMI 2.0 §2.1.7).
    returned_strings: Vec<CString>,
    pub(crate) model: M,
}

type Outcome = Result<fmi2Status, fmi2Status>;

/// This version's status values, for the version-neutral folding in `fmi_model::adapter`.
pub(crate) const STATUS: StatusCodes<fmi2Status> = StatusCodes {
    ok: fmi2OK,
    warning: fmi2Warning,
    discard: fmi2Discard,
    error: fmi2Error,
    fatal: fmi2Fatal,
};

impl<M: Model> fmi_ffi::Guarded for Instance<M> {
    type Status = fmi2Status;
    const REFUSED: fmi2Status = fmi2Error;
    const TAG: u64 = INSTANCE_TAG;
    fn tag(&self) -> u64 {
        self.tag
    }
    fn clear_tag(&mut self) {
        self.tag = 0;
    }
    fn internal_error(&mut self, message: &str) -> fmi2Status {
        self.fail(fmi2Error, message)
    }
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
        let model = fresh_model::<M>()?;
        Ok(Self {
            tag: INSTANCE_TAG,
            logger,
            interface,
            guid,
            state: LifecycleState::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            terminated: false,
            last_successful_time: 0.0,
            lookup: VrLookup::new(M::info(), |v| !v.event_indicator),
            nx: crate::model_exchange::number_of_states::<M>(),
            state_vrs: M::info()
                .variables
                .iter()
                .filter_map(|v| v.derivative_of)
                .collect(),
            nz: crate::model_exchange::number_of_event_indicators::<M>(),
            returned_strings: Vec::new(),
            model,
        })
    }

    pub fn state(&self) -> LifecycleState {
        self.state
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn interface(&self) -> Interface {
        self.interface
    }

    // ---------------------------------------------------------------- helpers

    /// The state-table check every function starts with.
    pub(crate) fn enter(&mut self, function: &str, mask: StateMask) -> Result<(), fmi2Status> {
        if mask.allows(self.state) {
            return Ok(());
        }
        let message = adapter::illegal_call_sequence(function, &format!("state '{}'", self.state.name()));
        Err(self.fail(fmi2Error, &message))
    }

    /// A function of one interface only, called on an instance of the other: `fmi2Error`, the
    /// message naming the call and both interfaces.
    pub(crate) fn require(&mut self, function: &str, interface: Interface) -> Result<(), fmi2Status> {
        if self.interface == interface {
            return Ok(());
        }
        let message = adapter::wrong_interface(function, interface.name(), self.interface.name());
        Err(self.fail(fmi2Error, &message))
    }

    /// A NULL array or pointer argument of `function` (`n` is its length).
    pub fn null_argument(&mut self, function: &str, what: &str, n: usize) -> fmi2Status {
        self.fail(fmi2Error, &adapter::null_argument(function, what, n))
    }

    /// Logs `message` with `status` and applies the state change the standard implies.
    pub fn fail(&mut self, status: fmi2Status, message: &str) -> fmi2Status {
        self.logger.log(status, category_of(status), message);
        match status {
            fmi2Error if self.state != LifecycleState::Fatal => self.state = LifecycleState::Error,
            fmi2Fatal => self.state = LifecycleState::Fatal,
            _ => {}
        }
        status
    }

    pub(crate) fn model_failure(&mut self, function: &str, error: ModelError) -> fmi2Status {
        let status = STATUS.of_severity(error.severity);
        self.fail(status, &format!("{function}: {}", error.message))
    }

    /// Forwards the model's messages; the status is Warning if any was a warning.
    pub(crate) fn flush(&self, log: Log) -> fmi2Status {
        STATUS.flush(log, |status, category, message| {
            self.logger.log(status, category, message)
        })
    }

    fn trace(&self, message: impl FnOnce() -> String) {
        if self.logger.logs_all() {
            self.logger.log(fmi2OK, "logAll", &message());
        }
    }

    pub(crate) fn variable(
        &mut self,
        function: &str,
        vr: u32,
        base: BaseType,
    ) -> Result<&'static ScalarVariable, fmi2Status> {
        match self.lookup.find(vr, base) {
            Some(v) => Ok(v),
            None => {
                let wanted = format!("{base:?}");
                let message = adapter::no_such_variable(&self.lookup, function, vr, &wanted, |v| {
                    format!("{:?}", v.base_type())
                });
                Err(self.fail(fmi2Error, &message))
            }
        }
    }

    /// The current state as far as setting a variable goes (`fmi_model::table::SetPhase`).
    fn set_phase(&self) -> SetPhase {
        match self.state {
            LifecycleState::Instantiated => SetPhase::Instantiated,
            LifecycleState::InitializationMode => SetPhase::Initialization,
            LifecycleState::ContinuousTimeMode => SetPhase::ContinuousTime,
            _ => SetPhase::Initialised,
        }
    }

    /// May this variable be set in the current state? (the one rule of `fmi_model::table`)
    fn check_settable(&mut self, function: &str, var: &ScalarVariable) -> Result<(), fmi2Status> {
        check_settable(function, var, self.set_phase()).map_err(|message| self.fail(fmi2Error, &message))
    }

    fn finish(&self, outcome: Outcome) -> fmi2Status {
        match outcome {
            Ok(s) | Err(s) => s,
        }
    }

    // ---------------------------------------------------------------- common API

    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> fmi2Status {
        if let Err(s) = self.enter("fmi2SetDebugLogging", allowed::SET_DEBUG_LOGGING) {
            return s;
        }
        let unknown = self.logger.set_debug_logging(on, categories);
        if unknown.is_empty() {
            return fmi2OK;
        }
        self.logger.log(
            fmi2Warning,
            "logStatusWarning",
            &format!(
                "fmi2SetDebugLogging: unknown log categories ignored: {}",
                unknown.join(", ")
            ),
        );
        fmi2Warning
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> fmi2Status {
        let outcome = (|| {
            self.enter("fmi2SetupExperiment", allowed::SETUP_EXPERIMENT)?;
            if !start.is_finite() {
                return Err(self.fail(
                    fmi2Error,
                    &format!("fmi2SetupExperiment: startTime {start} is not finite"),
                ));
            }
            if let Some(stop) = stop
                && !(stop.is_finite() && stop >= start)
            {
                let m =
                    format!("fmi2SetupExperiment: stopTime {stop} must be finite and >= startTime {start}");
                return Err(self.fail(fmi2Error, &m));
            }
            if let Some(tol) = tolerance
                && !(tol.is_finite() && tol > 0.0)
            {
                let m = format!("fmi2SetupExperiment: tolerance {tol} must be a positive number");
                return Err(self.fail(fmi2Error, &m));
            }
            self.start_time = start;
            self.tolerance = tolerance;
            self.time = start;
            self.last_successful_time = start;
            self.stop_time = stop;
            Ok(fmi2OK)
        })();
        self.finish(outcome)
    }

    pub fn enter_initialization_mode(&mut self) -> fmi2Status {
        const F: &str = "fmi2EnterInitializationMode";
        if let Err(s) = self.enter(F, allowed::ENTER_INITIALIZATION_MODE) {
            return s;
        }
        if let Err(e) = self
            .model
            .enter_initialization(self.start_time, self.stop_time, self.tolerance)
        {
            return self.model_failure(F, e);
        }
        self.state = LifecycleState::InitializationMode;
        self.logger
            .log(fmi2OK, "logEvents", "entered initialization mode");
        fmi2OK
    }

    pub fn exit_initialization_mode(&mut self) -> fmi2Status {
        if let Err(s) = self.enter("fmi2ExitInitializationMode", allowed::EXIT_INITIALIZATION_MODE) {
            return s;
        }
        if let Err(reason) = self.check_ranges() {
            return self.fail(fmi2Error, &format!("fmi2ExitInitializationMode: {reason}"));
        }
        let mut log = Log::default();
        match self.model.exit_initialization(&mut log) {
            Ok(()) => {
                let status = self.flush(log);
                self.state = match self.interface {
                    Interface::CoSimulation => LifecycleState::StepComplete,
                    // FMI 2.0 §3.2.3: initialisation ends in event mode.
                    Interface::ModelExchange => LifecycleState::EventMode,
                };
                self.logger
                    .log(fmi2OK, "logEvents", &format!("initialised at t = {}", self.time));
                status
            }
            Err(e) => {
                self.flush(log);
                self.model_failure("fmi2ExitInitializationMode", e)
            }
        }
    }

    /// Every parameter and input that declares a `min`/`max` in the table, within it.
    fn check_ranges(&self) -> Result<(), String> {
        fmi_model::table::check_ranges(&self.model)
    }

    pub fn terminate(&mut self) -> fmi2Status {
        if let Err(s) = self.enter("fmi2Terminate", allowed::TERMINATE) {
            return s;
        }
        self.state = LifecycleState::Terminated;
        self.logger
            .log(fmi2OK, "logEvents", &format!("terminated at t = {}", self.time));
        fmi2OK
    }

    pub fn reset(&mut self) -> fmi2Status {
        if let Err(s) = self.enter("fmi2Reset", allowed::RESET) {
            return s;
        }
        match fresh_model::<M>() {
            Ok(model) => {
                self.model = model;
                self.state = LifecycleState::Instantiated;
                self.time = 0.0;
                self.start_time = 0.0;
                self.stop_time = None;
                self.tolerance = None;
                self.terminated = false;
                self.last_successful_time = 0.0;
                self.returned_strings.clear();
                self.logger
                    .log(fmi2OK, "logEvents", "reset to the just-instantiated state");
                fmi2OK
            }
            Err(message) => self.fail(fmi2Fatal, &format!("fmi2Reset: {message}")),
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
        let mut strings = vec![String::new(); vrs.len()];
        let status = self.get_with(
            "fmi2GetString",
            BaseType::String,
            vrs,
            &mut strings,
            M::get_string,
        );
        if status == fmi2OK {
            let strings: Vec<CString> = strings.iter().map(|s| crate::logging::to_cstring(s)).collect();
            for (slot, s) in values.iter_mut().zip(&strings) {
                *slot = s.as_ptr();
            }
            self.returned_strings = strings;
        }
        status
    }

    /// One `fmi2Get*`: the state check, every value reference against the table, then one call
    /// of the model for the whole slice.
    fn get_with<T>(
        &mut self,
        function: &str,
        base: BaseType,
        vrs: &[u32],
        values: &mut [T],
        get: impl Fn(&M, &[u32], &mut [T]) -> Result<(), ModelError>,
    ) -> fmi2Status {
        if let Err(s) = self.enter(function, allowed::GET) {
            return s;
        }
        for &vr in vrs {
            if let Err(s) = self.variable(function, vr, base) {
                return s;
            }
        }
        if vrs.is_empty() {
            return fmi2OK;
        }
        match get(&self.model, vrs, values) {
            Ok(()) => fmi2OK,
            Err(e) => self.model_failure(function, e),
        }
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

    /// One `fmi2Set*`: the state check, then for every value reference its variable, whether it
    /// may be set now and whether the value passes the table's checks ([`CheckedValue`]); only then one
    /// call of the model for the whole slice, so that a refused value sets nothing.
    #[allow(clippy::too_many_arguments)]
    fn set_with<T: CheckedValue>(
        &mut self,
        function: &str,
        mask: StateMask,
        base: BaseType,
        vrs: &[u32],
        values: &[T],
        set: impl Fn(&mut M, &[u32], &[T]) -> Result<(), ModelError>,
    ) -> fmi2Status {
        if let Err(s) = self.enter(function, mask) {
            return s;
        }
        for (&vr, value) in vrs.iter().zip(values) {
            let var = match self.variable(function, vr, base) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if let Err(s) = self.check_settable(function, var) {
                return s;
            }
            if let Err(reason) = value.check(var, self.set_phase()) {
                return self.fail(fmi2Error, &format!("{function}: {reason}"));
            }
            self.trace(|| format!("{function}: {} = {value:?}", var.name));
        }
        if vrs.is_empty() {
            return fmi2OK;
        }
        match set(&mut self.model, vrs, values) {
            Ok(()) => fmi2OK,
            Err(e) => self.model_failure(function, e),
        }
    }

    // ---------------------------------------------------------------- stepping

    pub fn do_step(&mut self, t: f64, h: f64) -> fmi2Status {
        let outcome = (|| {
            self.require("fmi2DoStep", Interface::CoSimulation)?;
            self.enter("fmi2DoStep", allowed::DO_STEP)?;
            if !(h.is_finite() && h > 0.0) {
                let m = format!("fmi2DoStep: communicationStepSize {h} must be a positive finite number");
                return Err(self.fail(fmi2Error, &m));
            }
            let tolerance = TIME_TOLERANCE * self.time.abs().max(h).max(1.0);
            if !t.is_finite() || (t - self.time).abs() > tolerance {
                let m = format!(
                    "fmi2DoStep: currentCommunicationPoint {t} does not match the end of the previous step {} \
                     (FMU state not restored?)",
                    self.time
                );
                return Err(self.fail(fmi2Error, &m));
            }
            if let Some(stop) = self.stop_time
                && t + h > stop + tolerance
            {
                let m = format!("fmi2DoStep: step to {} goes beyond the stopTime {stop}", t + h);
                return Err(self.fail(fmi2Error, &m));
            }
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
                    return Err(self.model_failure("fmi2DoStep", e));
                }
            };
            if !outcome.is_complete() {
                return Err(self.step_ended_early(t, h, outcome));
            }
            self.time = t + h;
            self.last_successful_time = self.time;
            self.check_outputs_finite()?;
            Ok(status)
        })();
        self.finish(outcome)
    }

    /// FMI 2.0 has no early return: a step that ended before `t + h` (or asks to terminate) is
    /// `fmi2Discard`, with the time reached in `fmi2LastSuccessfulTime` and the request to end in
    /// `fmi2Terminated` (FMI 2.0.1 §4.2.3).
    fn step_ended_early(&mut self, t: f64, h: f64, outcome: StepOutcome) -> fmi2Status {
        let reached = outcome.last_successful_time;
        if !(reached.is_finite() && reached >= t && reached <= t + h) {
            let m = format!(
                "fmi2DoStep: the model reports reaching t = {reached}, outside the step [{t}, {}]",
                t + h
            );
            return self.fail(fmi2Error, &m);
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

    /// A step never returns OK with non-finite outputs: that would propagate silently into the master.
    fn check_outputs_finite(&mut self) -> Result<(), fmi2Status> {
        for var in M::info().variables {
            if var.causality != Causality::Output || var.base_type() != BaseType::Real {
                continue;
            }
            let mut v = [0.0];
            match self.model.get_float64(&[var.value_reference], &mut v) {
                Ok(()) if v[0].is_finite() => {}
                Ok(()) => {
                    let v = v[0];
                    let m = format!("fmi2DoStep: output '{}' is {v} at t = {}", var.name, self.time);
                    return Err(self.fail(fmi2Error, &m));
                }
                Err(e) => return Err(self.model_failure("fmi2DoStep", e)),
            }
        }
        Ok(())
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
        if let Some(interface) = interface
            && let Err(s) = self.require(function, interface)
        {
            return s;
        }
        if let Err(s) = self.enter(function, mask) {
            return s;
        }
        self.fail(
            fmi2Error,
            &format!("{function}: not supported by this FMU ({why})"),
        )
    }
}

/// Values returned by the `fmi2Get*Status` family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StatusValue {
    Status(fmi2Status),
    Real(f64),
    Boolean(bool),
}

/// A new model with every parameter and input at the table's start value.
fn fresh_model<M: Model>() -> Result<M, String> {
    fmi_model::table::fresh_model::<M>()
}
