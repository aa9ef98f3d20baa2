//! The checked core of an exported FMU instance, once for both FMI versions: the state machine
//! (each version gives its states and masks as data, [`Version`]), the time checks, the table
//! checks of every get and set, status folding, the Model Exchange functions with their event
//! iteration, and the logging. The adapters `fmi2` and `fmi3` keep only what is their version's:
//! C names and types, the state table, the status enum, the event-info shape, and the functions
//! that exist in one version only; each wraps a [`Core`] in its `Instance`.
//!
//! Every method takes the C function's name (for the messages) and the mask of states it is
//! legal in from the adapter, so that this module names no version.

use std::ffi::CString;
use std::fmt::Debug;
use std::marker::PhantomData;

use model_description::{BaseType, Causality, ScalarVariable, VarType};

use crate::adapter::{self, StatusCodes};
use crate::logger::{Emit, Logger, to_cstring};
use crate::table::{CheckedValue, SetPhase, VrLookup, check_ranges, check_settable, fresh_model};
use crate::{ContinuousModel, DiscreteStatesUpdate, Log, Model, ModelError, ModelResult};

/// Relative tolerance when comparing a communication point with the end of the previous step:
/// masters compute `t0 + k·h` or accumulate `t += h`, which differ by rounding only.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// The interface an instance was created for; fixed for the instance's life (reset keeps it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Interface {
    pub const fn name(self) -> &'static str {
        match self {
            Self::CoSimulation => "Co-Simulation",
            Self::ModelExchange => "Model Exchange",
        }
    }
}

/// A version's instance states (a field-less enum): its index for [`StateMask`], its name.
pub trait States: Copy + PartialEq + Debug + serde::Serialize + serde::de::DeserializeOwned {
    fn index(self) -> u16;
    fn name(self) -> &'static str;
}

/// A set of states in which a function may be called. Built in `const` context with
/// [`state_mask!`](crate::state_mask).
pub struct StateMask<S>(u16, PhantomData<fn() -> S>);

impl<S> Clone for StateMask<S> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<S> Copy for StateMask<S> {}
impl<S> PartialEq for StateMask<S> {
    fn eq(&self, other: &Self) -> bool {
        self.0 == other.0
    }
}
impl<S> Eq for StateMask<S> {}
impl<S> Debug for StateMask<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "StateMask({:#b})", self.0)
    }
}

impl<S> StateMask<S> {
    #[doc(hidden)]
    pub const fn from_bits(bits: u16) -> Self {
        Self(bits, PhantomData)
    }
}

impl<S: States> StateMask<S> {
    pub fn allows(self, state: S) -> bool {
        self.0 & (1 << state.index()) != 0
    }
}

/// `state_mask![A, B]`: the [`StateMask`] of the listed states (variants of a field-less enum).
/// What every adapter's `Instance<M>` (a struct with a `tag: u64` and a `core: Core<V, M>` field)
/// implements alike: `Deref`/`DerefMut` to its core, and `fmi_ffi::Guarded` (the calling crate
/// depends on `fmi_ffi`): its tag, the version's Error for a refused pointer, a panic logged as
/// Error. `adapter_instance!(Instance, Fmi2, INSTANCE_TAG)`.
#[macro_export]
macro_rules! adapter_instance {
    ($instance:ident, $version:ty, $tag:expr) => {
        impl<M: $crate::Model> ::std::ops::Deref for $instance<M> {
            type Target = $crate::instance::Core<$version, M>;
            fn deref(&self) -> &Self::Target {
                &self.core
            }
        }
        impl<M: $crate::Model> ::std::ops::DerefMut for $instance<M> {
            fn deref_mut(&mut self) -> &mut Self::Target {
                &mut self.core
            }
        }
        impl<M: $crate::Model> ::fmi_ffi::Guarded for $instance<M> {
            type Status = $crate::instance::Status<$version>;
            const REFUSED: Self::Status = <$version as $crate::instance::Version>::STATUS.error;
            const TAG: u64 = $tag;
            fn tag(&self) -> u64 {
                self.tag
            }
            fn clear_tag(&mut self) {
                self.tag = 0;
            }
            fn internal_error(&mut self, message: &str) -> Self::Status {
                self.core.fail(Self::REFUSED, message)
            }
        }
    };
}

#[macro_export]
macro_rules! state_mask {
    ($($state:expr),* $(,)?) => {
        $crate::instance::StateMask::from_bits(0 $(| (1u16 << ($state as u16)))*)
    };
}

/// What an FMI version gives the core: its status and state types, its logger callback, and the
/// states the core moves an instance to.
pub trait Version: 'static {
    type Status: Copy + PartialEq + Debug;
    type State: States;
    type Emitter: Emit<Status = Self::Status>;
    const STATUS: StatusCodes<Self::Status>;
    const INSTANTIATED: Self::State;
    const INITIALIZATION_MODE: Self::State;
    /// Where a Co-Simulation instance goes after initialisation.
    const STEP_MODE: Self::State;
    const EVENT_MODE: Self::State;
    const CONTINUOUS_TIME_MODE: Self::State;
    const TERMINATED: Self::State;
    const ERROR: Self::State;
    const FATAL: Self::State;
    /// How the illegal-call message names a state.
    fn describe(state: Self::State) -> String;
    /// How a message names a variable's type.
    fn type_name(v: &ScalarVariable) -> String;
    /// The name of the Float64 / Real type in messages.
    const REAL: &'static str;
    /// The names of the state-count and indicator-count arguments, and of the state array.
    const NX_ARG: &'static str;
    const NZ_ARG: &'static str;
    const X_ARG: &'static str;
    /// The Model Exchange functions' names and masks.
    const ME: ModelExchangeFunctions<Self::State>;
}

/// One C function of a version: its name (for the messages) and the states it is legal in.
pub struct Function<S> {
    pub name: &'static str,
    pub mask: StateMask<S>,
}

impl<S> Clone for Function<S> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<S> Copy for Function<S> {}

/// The Model Exchange functions of a version, which [`Core`] implements once: their names and
/// masks (the adapter calls them through its instance, which dereferences to the core).
pub struct ModelExchangeFunctions<S> {
    pub set_time: Function<S>,
    pub set_continuous_states: Function<S>,
    pub get_continuous_states: Function<S>,
    pub get_derivatives: Function<S>,
    pub get_event_indicators: Function<S>,
    pub get_nominals: Function<S>,
    pub enter_event_mode: Function<S>,
    pub update_discrete_states: Function<S>,
    pub enter_continuous_time_mode: Function<S>,
    pub completed_integrator_step: Function<S>,
}

/// The version's status type.
pub type Status<V> = <V as Version>::Status;

/// One instance of a model, as far as both versions see it alike.
pub struct Core<V: Version, M> {
    pub logger: Logger<V::Emitter>,
    pub interface: Interface,
    pub state: V::State,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// The model asked to end the simulation.
    pub terminated: bool,
    pub lookup: VrLookup,
    /// Number of continuous states and of event indicators the table declares.
    pub nx: usize,
    pub nz: usize,
    /// Strings returned by the last `Get*String`, alive until the next call.
    pub returned_strings: Vec<CString>,
    pub model: M,
}

pub fn is_real(t: &VarType) -> bool {
    matches!(t, VarType::Real { .. })
}

/// Everything about an instance that determines its future, except its identity and logger (the
/// FMU state of `fmi2GetFMUstate` / `fmi3GetFMUState`): what the core keeps, and `extra`, what
/// the version keeps besides (FMI 2.0: its last successful time; FMI 3.0: nothing).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(bound = "S: States, M: Model, X: serde::Serialize + serde::de::DeserializeOwned")]
pub struct Snapshot<S, M, X> {
    /// The interface of the instance it was taken from; restored only into one of the same.
    pub interface: Interface,
    pub state: S,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// Before `terminated`: where FMI 2.0's last successful time always stood in its byte form.
    pub extra: X,
    pub terminated: bool,
    pub model: M,
}

/// A snapshot of a [`Core`] of version `V`.
pub type SnapshotOf<V, M, X> = Snapshot<<V as Version>::State, M, X>;

impl<V: Version, M: Model> Core<V, M> {
    /// The instance's snapshot, with the version's `extra`.
    pub fn snapshot<X>(&self, extra: X) -> SnapshotOf<V, M, X> {
        Snapshot {
            interface: self.interface,
            state: self.state,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            extra,
            terminated: self.terminated,
            model: self.model.clone(),
        }
    }

    /// Back to `snapshot`, returning its `extra` for the version to restore; `Err` says why it does
    /// not fit this instance (nothing changed then).
    pub fn restore<X: Clone>(&mut self, snapshot: &SnapshotOf<V, M, X>) -> Result<X, String> {
        if snapshot.interface != self.interface {
            return Err(format!(
                "the FMU state was taken from a {} instance, this instance is {}",
                snapshot.interface.name(),
                self.interface.name()
            ));
        }
        self.state = snapshot.state;
        self.time = snapshot.time;
        self.start_time = snapshot.start_time;
        self.stop_time = snapshot.stop_time;
        self.terminated = snapshot.terminated;
        self.model = snapshot.model.clone();
        Ok(snapshot.extra.clone())
    }
}

impl<V: Version, M: Model> Core<V, M> {
    /// A new instance of a fresh model (every parameter and input at its start value).
    /// `keep`: which variables of the table the version's getters and setters reach.
    pub fn new(
        logger: Logger<V::Emitter>,
        interface: Interface,
        keep: impl Fn(&ScalarVariable) -> bool,
    ) -> Result<Self, String> {
        let info = M::info();
        Ok(Self {
            logger,
            interface,
            state: V::INSTANTIATED,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            terminated: false,
            lookup: VrLookup::new(info, keep),
            nx: info
                .variables
                .iter()
                .filter(|v| v.derivative_of.is_some())
                .count(),
            nz: info.model_exchange.map_or(0, |me| me.number_of_event_indicators),
            returned_strings: Vec::new(),
            model: fresh_model::<M>()?,
        })
    }

    pub fn state(&self) -> V::State {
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
    pub fn enter(&mut self, function: &str, mask: StateMask<V::State>) -> Result<(), Status<V>> {
        if mask.allows(self.state) {
            return Ok(());
        }
        let message = adapter::illegal_call_sequence(function, &V::describe(self.state));
        Err(self.fail(V::STATUS.error, &message))
    }

    /// A function of one interface only, called on an instance of the other.
    pub fn require(&mut self, function: &str, interface: Interface) -> Result<(), Status<V>> {
        if self.interface == interface {
            return Ok(());
        }
        let message = adapter::wrong_interface(function, interface.name(), self.interface.name());
        Err(self.fail(V::STATUS.error, &message))
    }

    /// A NULL array or pointer argument of `function` (`n` is its length).
    pub fn null_argument(&mut self, function: &str, what: &str, n: usize) -> Status<V> {
        self.fail(V::STATUS.error, &adapter::null_argument(function, what, n))
    }

    /// Logs `message` with `status` and applies the state change the standard implies.
    pub fn fail(&mut self, status: Status<V>, message: &str) -> Status<V> {
        self.logger.log(status, V::STATUS.log_category(status), message);
        if status == V::STATUS.error && self.state != V::FATAL {
            self.state = V::ERROR;
        } else if status == V::STATUS.fatal {
            self.state = V::FATAL;
        }
        status
    }

    pub fn model_failure(&mut self, function: &str, error: ModelError) -> Status<V> {
        let status = V::STATUS.of_severity(error.severity);
        self.fail(status, &format!("{function}: {}", error.message))
    }

    /// Forwards the model's messages; the status is Warning if any was a warning.
    pub fn flush(&self, log: Log) -> Status<V> {
        V::STATUS.flush(log, |status, category, message| {
            self.logger.log(status, category, message)
        })
    }

    /// OK, or the failure of a model call.
    pub fn finish_call(&mut self, function: &str, result: ModelResult) -> Status<V> {
        match result {
            Ok(()) => V::STATUS.ok,
            Err(e) => self.model_failure(function, e),
        }
    }

    /// Logs an OK-level message under `logEvents`.
    pub fn event(&self, message: &str) {
        self.logger.log(V::STATUS.ok, "logEvents", message);
    }

    /// The variable of `vr` if it has one of the types `accept` takes (`wanted` names them).
    pub fn variable(
        &mut self,
        function: &str,
        vr: u32,
        base: BaseType,
        wanted: &str,
        accept: fn(&VarType) -> bool,
    ) -> Result<&'static ScalarVariable, Status<V>> {
        if let Some(v) = self.lookup.find(vr, base)
            && accept(&v.var_type)
        {
            return Ok(v);
        }
        let message = adapter::no_such_variable(&self.lookup, function, vr, wanted, V::type_name);
        Err(self.fail(V::STATUS.error, &message))
    }

    /// The current state as far as setting a variable goes (`fmi_model::table::SetPhase`).
    pub fn set_phase(&self) -> SetPhase {
        if self.state == V::INSTANTIATED {
            SetPhase::Instantiated
        } else if self.state == V::INITIALIZATION_MODE {
            SetPhase::Initialization
        } else if self.state == V::CONTINUOUS_TIME_MODE {
            SetPhase::ContinuousTime
        } else {
            SetPhase::Initialised
        }
    }

    /// Scalars only: `nValues` equals `nValueReferences` (FMI 3.0 §2.2.6.2 for arrays; in
    /// FMI 2.0 the two are one argument).
    pub fn check_counts(&mut self, function: &str, nvr: usize, n_values: usize) -> Result<(), Status<V>> {
        if nvr == n_values {
            return Ok(());
        }
        let m = format!(
            "{function}: nValues = {n_values} for nValueReferences = {nvr}: every variable of this FMU is a scalar"
        );
        Err(self.fail(V::STATUS.error, &m))
    }

    // ---------------------------------------------------------------- common API

    pub fn set_debug_logging(
        &mut self,
        function: &str,
        mask: StateMask<V::State>,
        on: bool,
        categories: &[String],
    ) -> Status<V> {
        if let Err(s) = self.enter(function, mask) {
            return s;
        }
        let unknown = self.logger.set_debug_logging(on, categories);
        if unknown.is_empty() {
            return V::STATUS.ok;
        }
        self.logger.log(
            V::STATUS.warning,
            "logStatusWarning",
            &format!(
                "{function}: unknown log categories ignored: {}",
                unknown.join(", ")
            ),
        );
        V::STATUS.warning
    }

    /// The experiment's times: a finite start, a stop at or after it, a positive tolerance.
    pub fn check_experiment(
        &mut self,
        function: &str,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Status<V>> {
        let error = V::STATUS.error;
        if !start.is_finite() {
            return Err(self.fail(error, &format!("{function}: startTime {start} is not finite")));
        }
        if let Some(stop) = stop
            && !(stop.is_finite() && stop >= start)
        {
            let m = format!("{function}: stopTime {stop} must be finite and >= startTime {start}");
            return Err(self.fail(error, &m));
        }
        if let Some(tol) = tolerance
            && !(tol.is_finite() && tol > 0.0)
        {
            let m = format!("{function}: tolerance {tol} must be a positive number");
            return Err(self.fail(error, &m));
        }
        Ok(())
    }

    /// Checks the table's ranges, lets the model finish initialising, and moves to Step Mode
    /// (Co-Simulation) or Event Mode (Model Exchange: both versions leave initialisation there).
    pub fn exit_initialization_mode(&mut self, function: &str, mask: StateMask<V::State>) -> Status<V> {
        if let Err(s) = self.enter(function, mask) {
            return s;
        }
        if let Err(reason) = check_ranges(&self.model) {
            return self.fail(V::STATUS.error, &format!("{function}: {reason}"));
        }
        let mut log = Log::default();
        match self.model.exit_initialization(&mut log) {
            Ok(()) => {
                let status = self.flush(log);
                self.state = match self.interface {
                    Interface::CoSimulation => V::STEP_MODE,
                    Interface::ModelExchange => V::EVENT_MODE,
                };
                self.event(&format!("initialised at t = {}", self.time));
                status
            }
            Err(e) => {
                self.flush(log);
                self.model_failure(function, e)
            }
        }
    }

    pub fn terminate(&mut self, function: &str, mask: StateMask<V::State>) -> Status<V> {
        if let Err(s) = self.enter(function, mask) {
            return s;
        }
        self.state = V::TERMINATED;
        self.event(&format!("terminated at t = {}", self.time));
        V::STATUS.ok
    }

    /// Back to the just-instantiated state with a fresh model. `Ok`: the adapter resets what
    /// it keeps besides.
    pub fn reset(&mut self, function: &str, mask: StateMask<V::State>) -> Result<(), Status<V>> {
        self.enter(function, mask)?;
        match fresh_model::<M>() {
            Ok(model) => {
                self.model = model;
                self.state = V::INSTANTIATED;
                self.time = 0.0;
                self.start_time = 0.0;
                self.stop_time = None;
                self.terminated = false;
                self.returned_strings.clear();
                self.event("reset to the just-instantiated state");
                Ok(())
            }
            Err(message) => Err(self.fail(V::STATUS.fatal, &format!("{function}: {message}"))),
        }
    }

    /// A function of a capability this FMU does not have: the interface and state checks, then
    /// Error naming the function and why. `interface`: the one it belongs to (`None`: both).
    pub fn unsupported(
        &mut self,
        function: &str,
        interface: Option<Interface>,
        mask: StateMask<V::State>,
        why: &str,
    ) -> Status<V> {
        if let Some(interface) = interface
            && let Err(s) = self.require(function, interface)
        {
            return s;
        }
        if let Err(s) = self.enter(function, mask) {
            return s;
        }
        self.fail(
            V::STATUS.error,
            &format!("{function}: not supported by this FMU ({why})"),
        )
    }

    // ---------------------------------------------------------------- get / set

    /// The checks of one `Get*`: the state, the counts, every value reference against the table.
    #[allow(clippy::too_many_arguments)]
    pub fn check_get(
        &mut self,
        function: &str,
        mask: StateMask<V::State>,
        vrs: &[u32],
        n_values: usize,
        base: BaseType,
        wanted: &str,
        accept: fn(&VarType) -> bool,
    ) -> Result<(), Status<V>> {
        self.enter(function, mask)?;
        self.check_counts(function, vrs.len(), n_values)?;
        for &vr in vrs {
            self.variable(function, vr, base, wanted, accept)?;
        }
        Ok(())
    }

    /// One call of the model for a whole checked `Get*` (none for no value references).
    pub fn call_get<T>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &mut [T],
        get: impl Fn(&M, &[u32], &mut [T]) -> ModelResult,
    ) -> Status<V> {
        if vrs.is_empty() {
            return V::STATUS.ok;
        }
        let result = get(&self.model, vrs, values);
        self.finish_call(function, result)
    }

    /// `Get*String`: the returned pointers stay valid until the next call, or until the
    /// instance is freed.
    pub fn get_string(
        &mut self,
        function: &str,
        mask: StateMask<V::State>,
        vrs: &[u32],
        values: &mut [*const std::ffi::c_char],
    ) -> Status<V> {
        if let Err(s) = self.check_get(
            function,
            mask,
            vrs,
            values.len(),
            BaseType::String,
            "String",
            |_| true,
        ) {
            return s;
        }
        let mut strings = vec![String::new(); vrs.len()];
        let status = self.call_get(function, vrs, &mut strings, M::get_string);
        if status == V::STATUS.ok {
            let strings: Vec<CString> = strings.iter().map(|s| to_cstring(s)).collect();
            for (slot, s) in values.iter_mut().zip(&strings) {
                *slot = s.as_ptr();
            }
            self.returned_strings = strings;
        }
        status
    }

    /// One `Set*`: the state check, the counts, then for every value reference its variable,
    /// whether it may be set now and whether the value passes the table's checks
    /// ([`CheckedValue`]); only then one call of the model for the whole slice, so that a
    /// refused value sets nothing.
    #[allow(clippy::too_many_arguments)]
    pub fn set_with<T: CheckedValue>(
        &mut self,
        function: &str,
        mask: StateMask<V::State>,
        base: BaseType,
        wanted: &str,
        accept: fn(&VarType) -> bool,
        vrs: &[u32],
        values: &[T],
        set: impl Fn(&mut M, &[u32], &[T]) -> ModelResult,
    ) -> Status<V> {
        let outcome = (|| {
            self.enter(function, mask)?;
            self.check_counts(function, vrs.len(), values.len())?;
            for (&vr, value) in vrs.iter().zip(values) {
                let var = self.variable(function, vr, base, wanted, accept)?;
                check_settable(function, var, self.set_phase())
                    .map_err(|message| self.fail(V::STATUS.error, &message))?;
                if let Err(reason) = value.check(var, self.set_phase()) {
                    return Err(self.fail(V::STATUS.error, &format!("{function}: {reason}")));
                }
                if self.logger.logs_all() {
                    self.logger.log(
                        V::STATUS.ok,
                        "logAll",
                        &format!("{function}: {} = {value:?}", var.name),
                    );
                }
            }
            if vrs.is_empty() {
                return Ok(V::STATUS.ok);
            }
            let result = set(&mut self.model, vrs, values);
            Ok(self.finish_call(function, result))
        })();
        fold(outcome)
    }

    // ---------------------------------------------------------------- stepping

    /// The time checks of a Co-Simulation step: a positive finite step size, a communication
    /// point at the end of the previous step, no step beyond the stop time.
    pub fn check_step(&mut self, function: &str, t: f64, h: f64) -> Result<(), Status<V>> {
        let error = V::STATUS.error;
        if !(h.is_finite() && h > 0.0) {
            let m = format!("{function}: communicationStepSize {h} must be a positive finite number");
            return Err(self.fail(error, &m));
        }
        let tolerance = TIME_TOLERANCE * self.time.abs().max(h).max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tolerance {
            let m = format!(
                "{function}: currentCommunicationPoint {t} does not match the end of the previous step {} \
                 (FMU state not restored?)",
                self.time
            );
            return Err(self.fail(error, &m));
        }
        if let Some(stop) = self.stop_time
            && t + h > stop + tolerance
        {
            let m = format!("{function}: step to {} goes beyond the stopTime {stop}", t + h);
            return Err(self.fail(error, &m));
        }
        Ok(())
    }

    /// The time a step that ended early reports lies within the step.
    pub fn check_reached(&mut self, function: &str, t: f64, h: f64, reached: f64) -> Result<(), Status<V>> {
        if reached.is_finite() && reached >= t && reached <= t + h {
            return Ok(());
        }
        let m = format!(
            "{function}: the model reports reaching t = {reached}, outside the step [{t}, {}]",
            t + h
        );
        Err(self.fail(V::STATUS.error, &m))
    }

    /// A step never returns OK with non-finite outputs: that would propagate silently into the
    /// master.
    pub fn check_outputs_finite(&mut self, function: &str) -> Result<(), Status<V>> {
        for var in M::info().variables {
            if var.causality != Causality::Output || var.base_type() != BaseType::Real {
                continue;
            }
            let mut v = [0.0];
            match self.model.get_float64(&[var.value_reference], &mut v) {
                Ok(()) if v[0].is_finite() => {}
                Ok(()) => {
                    let v = v[0];
                    let m = format!("{function}: output '{}' is {v} at t = {}", var.name, self.time);
                    return Err(self.fail(V::STATUS.error, &m));
                }
                Err(e) => return Err(self.model_failure(function, e)),
            }
        }
        Ok(())
    }

    // ---------------------------------------------------------------- partial derivatives

    /// An unknown of a partial derivative: an output or a state derivative.
    pub fn check_unknown(&mut self, function: &str, vr: u32) -> Result<(), Status<V>> {
        let var = self.variable(function, vr, BaseType::Real, V::REAL, is_real)?;
        if var.causality != Causality::Output && var.derivative_of.is_none() {
            let m = format!(
                "{function}: unknown '{}' (vr {vr}) is neither an output nor a state derivative",
                var.name
            );
            return Err(self.fail(V::STATUS.error, &m));
        }
        Ok(())
    }

    /// A known of a partial derivative: an input or a continuous state.
    pub fn check_known(&mut self, function: &str, vr: u32) -> Result<&'static ScalarVariable, Status<V>> {
        let var = self.variable(function, vr, BaseType::Real, V::REAL, is_real)?;
        let is_state = M::info().variables.iter().any(|d| d.derivative_of == Some(vr));
        if var.causality != Causality::Input && !is_state {
            let m = format!(
                "{function}: known '{}' (vr {vr}) is neither an input nor a continuous state",
                var.name
            );
            return Err(self.fail(V::STATUS.error, &m));
        }
        Ok(var)
    }
}

/// What a length argument of a Model Exchange function counts.
#[derive(Debug, Clone, Copy)]
pub enum Counted {
    States,
    EventIndicators,
}

impl<V: Version, M: ContinuousModel> Core<V, M> {
    /// Interface, state and length checks every Model Exchange function starts with.
    pub fn enter_me(
        &mut self,
        function: &str,
        mask: StateMask<V::State>,
        n: Option<(usize, Counted)>,
    ) -> Result<(), Status<V>> {
        self.require(function, Interface::ModelExchange)?;
        self.enter(function, mask)?;
        if let Some((given, counted)) = n {
            let (expected, what, arg) = match counted {
                Counted::States => (self.nx, "continuous states", V::NX_ARG),
                Counted::EventIndicators => (self.nz, "event indicators", V::NZ_ARG),
            };
            if given != expected {
                let m = format!("{function}: {arg} = {given}, this FMU has {expected} {what}");
                return Err(self.fail(V::STATUS.error, &m));
            }
        }
        Ok(())
    }

    pub fn set_time(&mut self, time: f64) -> Status<V> {
        let Function { name: function, mask } = V::ME.set_time;
        if let Err(s) = self.enter_me(function, mask, None) {
            return s;
        }
        if !time.is_finite() {
            return self.fail(V::STATUS.error, &format!("{function}: time {time} is not finite"));
        }
        let result = self.model.set_time(time);
        if result.is_ok() {
            self.time = time;
        }
        self.finish_call(function, result)
    }

    /// Every state finite, or nothing is set.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status<V> {
        let Function { name: function, mask } = V::ME.set_continuous_states;
        if let Err(s) = self.enter_me(function, mask, Some((x.len(), Counted::States))) {
            return s;
        }
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let name = state_variable::<M>(i).map_or("?", |v| v.name);
            let m = format!("{function}: {}[{i}] ({name}) = {v} is not finite", V::X_ARG);
            return self.fail(V::STATUS.error, &m);
        }
        let result = self.model.set_continuous_states(x);
        self.finish_call(function, result)
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Status<V> {
        let Function { name: function, mask } = V::ME.get_continuous_states;
        if let Err(s) = self.enter_me(function, mask, Some((x.len(), Counted::States))) {
            return s;
        }
        let result = self.model.continuous_states(x);
        self.finish_call(function, result)
    }

    /// A non-finite derivative is Discard (the importer's solver may retry with a smaller
    /// step), naming the derivative.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Status<V> {
        let Function { name: function, mask } = V::ME.get_derivatives;
        if let Err(s) = self.enter_me(function, mask, Some((dx.len(), Counted::States))) {
            return s;
        }
        if let Err(e) = self.model.derivatives(dx) {
            return self.model_failure(function, e);
        }
        if let Some((i, v)) = dx.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let name = derivative_variable::<M>(i).map_or("?", |v| v.name);
            let m = format!("{function}: derivative {i} ({name}) is {v} at t = {}", self.time);
            return self.fail(V::STATUS.discard, &m);
        }
        V::STATUS.ok
    }

    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Status<V> {
        let Function { name: function, mask } = V::ME.get_event_indicators;
        if let Err(s) = self.enter_me(function, mask, Some((z.len(), Counted::EventIndicators))) {
            return s;
        }
        let result = if z.is_empty() {
            Ok(())
        } else {
            self.model.event_indicators(z)
        };
        self.finish_call(function, result)
    }

    pub fn get_nominals_of_continuous_states(&mut self, nominals: &mut [f64]) -> Status<V> {
        let Function { name: function, mask } = V::ME.get_nominals;
        if let Err(s) = self.enter_me(function, mask, Some((nominals.len(), Counted::States))) {
            return s;
        }
        let result = self.model.nominals_of_continuous_states(nominals);
        self.finish_call(function, result)
    }

    pub fn enter_event_mode(&mut self) -> Status<V> {
        let Function { name: function, mask } = V::ME.enter_event_mode;
        if let Err(s) = self.enter_me(function, mask, None) {
            return s;
        }
        match self.model.enter_event_mode() {
            Ok(()) => {
                self.state = V::EVENT_MODE;
                V::STATUS.ok
            }
            Err(e) => self.model_failure(function, e),
        }
    }

    /// One step of the event iteration: the model's update, its next time event checked (finite,
    /// not in the past), a request to terminate recorded. `Ok`: the update (for the version's
    /// event-info shape) and the status.
    pub fn update_discrete_states(&mut self) -> Result<(DiscreteStatesUpdate, Status<V>), Status<V>> {
        let Function { name: function, mask } = V::ME.update_discrete_states;
        self.enter_me(function, mask, None)?;
        let mut log = Log::default();
        let result = self.model.update_discrete_states(&mut log);
        let status = self.flush(log);
        let update = result.map_err(|e| self.model_failure(function, e))?;
        if let Some(t) = update.next_event_time
            && !(t.is_finite() && t >= self.time)
        {
            let m = format!(
                "{function}: the model's next time event t = {t} is not a finite time at or after t = {}",
                self.time
            );
            return Err(self.fail(V::STATUS.error, &m));
        }
        if update.terminate {
            self.terminated = true;
            self.event(&format!(
                "{function}: the model ends the simulation at t = {}",
                self.time
            ));
        }
        Ok((update, status))
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status<V> {
        let Function { name: function, mask } = V::ME.enter_continuous_time_mode;
        if let Err(s) = self.enter_me(function, mask, None) {
            return s;
        }
        self.state = V::CONTINUOUS_TIME_MODE;
        V::STATUS.ok
    }

    /// `enter_event_mode`: whether the model asks for an event iteration (a step event);
    /// `terminate`: never (the model ends a simulation in the event iteration). Both are written
    /// only when the call succeeds.
    pub fn completed_integrator_step(
        &mut self,
        enter_event_mode: &mut bool,
        terminate: &mut bool,
    ) -> Status<V> {
        let Function { name: function, mask } = V::ME.completed_integrator_step;
        if let Err(s) = self.enter_me(function, mask, None) {
            return s;
        }
        match self.model.completed_integrator_step() {
            Ok(step_event) => {
                *enter_event_mode = step_event;
                *terminate = false;
                V::STATUS.ok
            }
            Err(e) => self.model_failure(function, e),
        }
    }
}

/// The status of a function whose checks returned early (`Err`) or that ran through (`Ok`).
pub fn fold<S>(outcome: Result<S, S>) -> S {
    match outcome {
        Ok(s) | Err(s) => s,
    }
}

/// The `i`-th state derivative of the table.
pub fn derivative_variable<M: Model>(i: usize) -> Option<&'static ScalarVariable> {
    M::info()
        .variables
        .iter()
        .filter(|v| v.derivative_of.is_some())
        .nth(i)
}

/// The `i`-th continuous state: the variable the `i`-th derivative names.
pub fn state_variable<M: Model>(i: usize) -> Option<&'static ScalarVariable> {
    let state = derivative_variable::<M>(i)?.derivative_of?;
    M::info().variable(state, BaseType::Real)
}

#[cfg(test)]
mod tests {
    use super::{Interface, Snapshot, States};
    use crate::Model;
    use crate::variables::tests::Toy;

    #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
    enum Two {
        A,
        B,
    }

    impl States for Two {
        fn index(self) -> u16 {
            self as u16
        }
        fn name(self) -> &'static str {
            match self {
                Two::A => "a",
                Two::B => "b",
            }
        }
    }

    fn snapshot<X>(extra: X) -> Snapshot<Two, Toy, X> {
        Snapshot {
            interface: Interface::ModelExchange,
            state: Two::B,
            time: 1.5,
            start_time: 0.5,
            stop_time: Some(2.0),
            extra,
            terminated: true,
            model: Toy::new(),
        }
    }

    /// The byte form of both adapters' FMU states stayed what it was before the snapshot moved
    /// here: FMI 2.0's last successful time (`extra`) before the termination flag, and no bytes
    /// for FMI 3.0's `()`. Seen to fail with `extra` moved after `terminated`.
    #[test]
    fn a_snapshot_encodes_its_fields_in_the_order_the_adapters_always_wrote() {
        let old2 = (
            Interface::ModelExchange,
            Two::B,
            1.5,
            0.5,
            Some(2.0),
            1.25f64,
            true,
            Toy::new(),
        );
        assert_eq!(bytes(&snapshot(1.25f64)), bytes(&old2));
        let old3 = (
            Interface::ModelExchange,
            Two::B,
            1.5,
            0.5,
            Some(2.0),
            true,
            Toy::new(),
        );
        assert_eq!(bytes(&snapshot(())), bytes(&old3));
        assert_ne!(Two::A.name(), Two::B.name());
    }

    fn bytes<T: serde::Serialize>(value: &T) -> Vec<u8> {
        postcard::to_allocvec(value).expect("a snapshot encodes")
    }
}
