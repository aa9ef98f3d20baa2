//! The version-neutral model API: what a model implements, whatever FMI version exports it.
//!
//! A model crate implements [`Model`] (Co-Simulation) and, if the model can be integrated by the
//! importer's solver, [`ContinuousModel`] (Model Exchange). It sees no C type, no raw pointer and
//! no FMI state machine: one adapter per FMI version (`fmi2` today, `fmi3` beside it later) turns
//! the C calls into calls of these traits, after it has checked everything the variable table
//! ([`ModelInfo`]) decides — the call's state, value references and their types, whether a
//! variable may be set now, that an input is finite, that a value lies in its declared range.
//!
//! A model declares each variable once, with its binding to the model's fields or outputs, in
//! [`variables!`](macro@crate::variables) (the `vr` constants, the table's `ScalarVariable`s and the get/set dispatch,
//! [`Bindings`]); [`bound_accessors!`] gives the slice-wise getters and setters of [`Model`].
//!
//! Call order, as every adapter drives it:
//! ```text
//! new ─► set (start values of the table, then the master's parameters and inputs)
//!     ─► enter_initialization(start, stop, tolerance) ─► set / get ─► exit_initialization
//!     ─► ( set inputs ─► do_step ─► get outputs )*          (Co-Simulation)
//!     ─► ( set_time / set_continuous_states ─► derivatives / event_indicators … )*   (Model Exchange)
//! ```
//! A reset drops the value and starts again from `new`. The FMU state (get/set, serialise) is the
//! value itself: `Clone` and serde, so everything that shapes the future lives in the struct.
//!
//! Types are named as FMI 3.0 names them (Float64, Int32, Boolean, String); FMI 2.0's Real,
//! Integer (and Enumeration) are the same C types. Every getter and setter takes a slice of value
//! references with a slice of values of the same length (the adapter guarantees the lengths and
//! that every value reference is a variable of that type).

use serde::{Serialize, de::DeserializeOwned};

pub use model_description;
use model_description::ModelInfo;

pub mod adapter;
pub mod instance;
pub mod logger;
pub mod table;
pub use table::VrLookup;
pub mod variables;
pub use variables::{Bindings, OneValue};

/// Severity of a failed model call; each adapter maps it to its version's status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// The step (or call) was not completed; the instance may be rolled back or reset
    /// (`fmi2Discard` / `fmi3Discard`).
    Discard,
    /// The call failed; the instance may be reset or freed (`fmi2Error` / `fmi3Error`).
    Error,
    /// The instance can no longer be used (`fmi2Fatal` / `fmi3Fatal`).
    Fatal,
}

/// An error from a model call, with a message that names what was wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError {
    pub severity: Severity,
    pub message: String,
}

impl ModelError {
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Error,
            message: message.into(),
        }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Discard,
            message: message.into(),
        }
    }
    pub fn fatal(message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Fatal,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ModelError {}

pub type ModelResult<T = ()> = Result<T, ModelError>;

/// Messages a model wants to pass to the master's logger (warnings, events).
/// The adapter forwards them after the call, filtered by the enabled categories.
#[derive(Debug, Default)]
pub struct Log {
    entries: Vec<LogEntry>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LogEntry {
    /// `true`: reported with Warning status (category `logStatusWarning`); else OK under `logEvents`.
    pub warning: bool,
    pub message: String,
}

impl Log {
    /// An event worth telling (category `logEvents`, status OK).
    pub fn event(&mut self, message: impl Into<String>) {
        self.entries.push(LogEntry {
            warning: false,
            message: message.into(),
        });
    }
    /// A warning (category `logStatusWarning`); the call then returns Warning.
    pub fn warning(&mut self, message: impl Into<String>) {
        self.entries.push(LogEntry {
            warning: true,
            message: message.into(),
        });
    }
    pub fn has_warning(&self) -> bool {
        self.entries.iter().any(|e| e.warning)
    }
    pub fn entries(&self) -> &[LogEntry] {
        &self.entries
    }
    /// The messages, for the adapter to forward.
    pub fn into_entries(self) -> Vec<LogEntry> {
        self.entries
    }
}

/// How a Co-Simulation step ended (FMI 3.0 `fmi3DoStep`'s outputs; FMI 2.0 reads them as
/// Discard and `fmi2Get*Status`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// The model asks the master to stop the simulation (FMI 2.0: `fmi2Terminated`).
    pub terminate: bool,
    /// The step ended before `t + h` (at `last_successful_time`), e.g. at an event.
    pub early_return: bool,
    /// The time the model reached: `t + h` unless `early_return` or `terminate`.
    pub last_successful_time: f64,
}

impl StepOutcome {
    /// The step reached its end `t_end = t + h`.
    pub fn completed(t_end: f64) -> Self {
        Self {
            terminate: false,
            early_return: false,
            last_successful_time: t_end,
        }
    }
    /// `true` when the step reached its end and the simulation may go on.
    pub fn is_complete(&self) -> bool {
        !self.terminate && !self.early_return
    }
}

/// A model: one value of the implementing type is one FMU instance's state.
///
/// Getters are called in every state after `enter_initialization`; outputs read before
/// `exit_initialization` are those of the start values. Setters are called only for variables
/// the table lets the master set in the current state, with values that passed the table's
/// checks (finite inputs, declared min/max). What is left to the model is what the table cannot
/// say: parameters that must agree with each other, which it checks in `exit_initialization`.
pub trait Model: Clone + Send + Serialize + DeserializeOwned + 'static {
    /// The variable table: the single source of truth for the interface.
    fn info() -> &'static ModelInfo;

    /// A fresh instance. The adapter then sets every parameter and input to the table's start value.
    fn new() -> Self;

    /// Float64 (FMI 2.0 Real) values of `vrs` into `values`.
    fn get_float64(&self, vrs: &[u32], values: &mut [f64]) -> ModelResult;
    /// Sets Float64 (FMI 2.0 Real) variables.
    fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> ModelResult;

    /// Int32 (FMI 2.0 Integer and Enumeration) values.
    fn get_int32(&self, vrs: &[u32], _values: &mut [i32]) -> ModelResult {
        none_of("Int32", vrs)
    }
    fn set_int32(&mut self, vrs: &[u32], _values: &[i32]) -> ModelResult {
        none_of("Int32", vrs)
    }
    fn get_boolean(&self, vrs: &[u32], _values: &mut [bool]) -> ModelResult {
        none_of("Boolean", vrs)
    }
    fn set_boolean(&mut self, vrs: &[u32], _values: &[bool]) -> ModelResult {
        none_of("Boolean", vrs)
    }
    fn get_string(&self, vrs: &[u32], _values: &mut [String]) -> ModelResult {
        none_of("String", vrs)
    }
    fn set_string(&mut self, vrs: &[u32], _values: &[&str]) -> ModelResult {
        none_of("String", vrs)
    }

    /// Initialisation begins (FMI 2.0: `fmi2EnterInitializationMode` with what
    /// `fmi2SetupExperiment` gave; FMI 3.0: `fmi3EnterInitializationMode`). The adapter has
    /// checked that `start` is finite, `stop >= start` and `tolerance > 0`.
    fn enter_initialization(
        &mut self,
        _start: f64,
        _stop: Option<f64>,
        _tolerance: Option<f64>,
    ) -> ModelResult {
        Ok(())
    }

    /// Initialisation ends: validate the parameters together (an error names the parameter and
    /// its value) and compute the initial state and outputs.
    fn exit_initialization(&mut self, log: &mut Log) -> ModelResult;

    /// Co-Simulation: advance from `t` to `t + h`. The adapter guarantees `h > 0`, `t` finite and
    /// equal to the end of the previous step. Outputs read afterwards refer to the time reached.
    /// A step that cannot be done at all is an `Err` (Discard: the master may retry smaller).
    fn do_step(&mut self, t: f64, h: f64, log: &mut Log) -> ModelResult<StepOutcome>;
}

/// What a model offers an importer's solver (Model Exchange), for the FMI 2.0 and FMI 3.0
/// adapters alike. The table ([`ModelInfo::model_exchange`]) declares that the model offers it and
/// how many event indicators it has; the continuous states are the table's variables that a
/// `derivative_of` entry names, in the order of those derivative entries. The adapter checks the
/// lengths (`nx`, `nz`) and that states and time are finite before the model sees a call.
///
/// Call order, as the adapter drives it (FMI 2.0 §3.2.3, FMI 3.0 §3.2):
/// ```text
/// enter_initialization ─► exit_initialization ─► update_discrete_states* (event mode)
///   ─► ( set_time ─► set_continuous_states ─► set inputs ─► derivatives / event_indicators / get
///        ─► completed_integrator_step )*                       (continuous-time mode)
///   ─► at an event: enter_event_mode ─► update_discrete_states until !needs_update ─► …
/// ```
/// Between events the right-hand side must be smooth: anything that switches (a contact regime,
/// a sampled sensor) is a discrete state, changed only in `update_discrete_states`.
pub trait ContinuousModel: Model {
    /// The independent variable (continuous-time and event mode).
    fn set_time(&mut self, time: f64) -> ModelResult;
    /// Sets the continuous states, in the order of the table's state derivatives.
    fn set_continuous_states(&mut self, x: &[f64]) -> ModelResult;
    /// The continuous states.
    fn continuous_states(&self, x: &mut [f64]) -> ModelResult;
    /// The state derivatives at the current time, states, inputs and discrete states.
    fn derivatives(&self, dx: &mut [f64]) -> ModelResult;
    /// Scale of each state for the importer's error control (e.g. 1e7 for a pressure in Pa).
    fn nominals_of_continuous_states(&self, nominals: &mut [f64]) -> ModelResult;
    /// Event indicators: a state event happens where one changes sign.
    fn event_indicators(&self, z: &mut [f64]) -> ModelResult;

    /// The importer's solver stops at an event (state, time or step event) or after
    /// initialisation; `update_discrete_states` follows.
    fn enter_event_mode(&mut self) -> ModelResult {
        Ok(())
    }
    /// Event iteration: update the discrete states once, from the current time and states.
    fn update_discrete_states(&mut self, log: &mut Log) -> ModelResult<DiscreteStatesUpdate>;
    /// An integrator step was accepted; `Ok(true)` asks for an event iteration (a step event).
    fn completed_integrator_step(&mut self) -> ModelResult<bool> {
        Ok(false)
    }
}

/// The outcome of one [`ContinuousModel::update_discrete_states`] (FMI 2.0 `fmi2EventInfo`,
/// FMI 3.0 `fmi3UpdateDiscreteStates`'s outputs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DiscreteStatesUpdate {
    /// Iterate again before continuous-time mode.
    pub needs_update: bool,
    pub terminate: bool,
    /// The values of the continuous states changed: the importer must reinitialise its solver.
    pub states_changed: bool,
    pub nominals_changed: bool,
    /// The next time event, if any.
    pub next_event_time: Option<f64>,
}

/// Partial derivatives of a model (FMI 2.0 `fmi2GetDirectionalDerivative`, FMI 3.0
/// `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative`), offered when the table's
/// capabilities say `provides_directional_derivative`. Value references: `unknowns` are outputs
/// or state derivatives, `knowns` are inputs or continuous states (the adapter checks both, and
/// the lengths). The derivatives are taken at the current time, states, inputs and discrete
/// states, with the discrete states held.
pub trait Jacobian: Model {
    /// `sensitivity[i] = Σ_j ∂unknowns[i]/∂knowns[j] · seed[j]` (forward mode).
    fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> ModelResult;
    /// `sensitivity[j] = Σ_i seed[i] · ∂unknowns[i]/∂knowns[j]` (reverse mode; FMI 3.0 only).
    fn adjoint_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> ModelResult;
}

/// The default of a type the model has no variables of: nothing to do for no value references,
/// else an error naming the first.
fn none_of(kind: &str, vrs: &[u32]) -> ModelResult {
    match vrs.first() {
        None => Ok(()),
        Some(vr) => Err(ModelError::error(format!(
            "no {kind} variable with value reference {vr}"
        ))),
    }
}

/// One value per value reference, each from `get`: for models whose accessors go one value
/// reference at a time.
pub fn get_each<T>(vrs: &[u32], values: &mut [T], mut get: impl FnMut(u32) -> ModelResult<T>) -> ModelResult {
    for (&vr, slot) in vrs.iter().zip(values.iter_mut()) {
        *slot = get(vr)?;
    }
    Ok(())
}

/// `set` for each value reference and its value, in order; stops at the first error.
pub fn set_each<T: Clone>(
    vrs: &[u32],
    values: &[T],
    mut set: impl FnMut(u32, T) -> ModelResult,
) -> ModelResult {
    for (&vr, value) in vrs.iter().zip(values) {
        set(vr, value.clone())?;
    }
    Ok(())
}

/// The slice-wise getters and setters of [`Model`] from a model's accessors of one value
/// reference, written once for every model that keeps such accessors. Inside `impl Model for X`:
/// ```text
/// fmi_model::scalar_accessors! {
///     Float64 => get_real, set_real;   // fn get_real(&self, vr: u32) -> ModelResult<f64>, fn set_real(&mut self, vr: u32, v: f64) -> ModelResult
///     Int32 => get_integer, set_integer;
///     Boolean => get_bool, set_bool;
///     String => get_str, set_str;      // fn get_str(&self, vr) -> ModelResult<String>, fn set_str(&mut self, vr, v: &str)
/// }
/// ```
/// Kinds left out keep the trait's default (no variable of that type).
#[macro_export]
macro_rules! scalar_accessors {
    ($($kind:ident => $get:ident, $set:ident;)*) => {
        $($crate::scalar_accessors!(@one $kind, $get, $set);)*
    };
    (@one Float64, $get:ident, $set:ident) => {
        $crate::scalar_accessors!(@pair get_float64, set_float64, f64, f64, $get, $set);
    };
    (@one Int32, $get:ident, $set:ident) => {
        $crate::scalar_accessors!(@pair get_int32, set_int32, i32, i32, $get, $set);
    };
    (@one Boolean, $get:ident, $set:ident) => {
        $crate::scalar_accessors!(@pair get_boolean, set_boolean, bool, bool, $get, $set);
    };
    (@one String, $get:ident, $set:ident) => {
        $crate::scalar_accessors!(@pair get_string, set_string, String, &str, $get, $set);
    };
    (@pair $get_slice:ident, $set_slice:ident, $out:ty, $in:ty, $get:ident, $set:ident) => {
        fn $get_slice(&self, vrs: &[u32], values: &mut [$out]) -> $crate::ModelResult {
            $crate::get_each(vrs, values, |vr| self.$get(vr))
        }
        fn $set_slice(&mut self, vrs: &[u32], values: &[$in]) -> $crate::ModelResult {
            $crate::set_each(vrs, values, |vr, v| self.$set(vr, v))
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn get_each_and_set_each_stop_at_the_first_error() {
        let mut seen = Vec::new();
        let r = set_each(&[1, 2, 3], &[10.0, 20.0, 30.0], |vr, v| {
            if vr == 2 {
                return Err(ModelError::error("two"));
            }
            seen.push((vr, v));
            Ok(())
        });
        assert_eq!(r.unwrap_err().message, "two");
        assert_eq!(seen, vec![(1, 10.0)]);
        let mut out = [0.0; 2];
        get_each(&[4, 5], &mut out, |vr| Ok(f64::from(vr) * 2.0)).unwrap();
        assert_eq!(out, [8.0, 10.0]);
    }

    #[test]
    fn a_completed_step_reaches_its_end() {
        let o = StepOutcome::completed(1.5);
        assert!(o.is_complete());
        assert_eq!(o.last_successful_time, 1.5);
        let early = StepOutcome {
            early_return: true,
            ..o
        };
        assert!(!early.is_complete());
    }
}
