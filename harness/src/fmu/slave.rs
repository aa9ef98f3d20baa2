//! What the master's loops need of one co-simulation slave, independent of the FMI version: the
//! [`Slave`] trait, the outcome of a step and the error of a failed call. The FMI 2.0
//! implementation is [`crate::fmu::Instance`], the FMI 3.0 one [`crate::fmu::Instance3`]
//! ([`crate::fmu::AnyInstance`] picks one by the FMU's description), and every FMI-version detail (C types, status values, the function names) stays inside the
//! implementations.
//!
//! Call order (as libcosim documents its slave): `setup_experiment` → (set parameters) →
//! `enter_initialization_mode` → (set inputs) → `exit_initialization_mode` → { set inputs, get
//! outputs, `do_step` } … → `terminate`; `reset` goes back to just instantiated; the slave is
//! freed when dropped. An implementation refuses a call that is illegal in its current state
//! without reaching the FMU, and after a fatal status refuses everything (it is then not even
//! freed: the standard allows no further call).

use std::fmt;

use super::model_description::{ModelDescription, Value, VarType};

/// The status an FMU returned, in the version-neutral spelling (FMI 2.0 and 3.0 have the same six).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
}

impl Status {
    /// The standard's spelling, with the version's prefix: `Status::Discard.spelled("fmi2")` is
    /// `fmi2Discard`.
    pub fn spelled(self, prefix: &str) -> String {
        let name = match self {
            Status::Ok => "OK",
            Status::Warning => "Warning",
            Status::Discard => "Discard",
            Status::Error => "Error",
            Status::Fatal => "Fatal",
            Status::Pending => "Pending",
        };
        format!("{prefix}{name}")
    }
}

/// Why a call failed: the FMU answered with a bad status, or the slave refused to make the call.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The FMU returned this status.
    Returned(Status),
    /// The call was not made: why (the state it is illegal in, or a bad argument).
    Refused(Box<str>),
    /// The call was made and returned OK or Warning, but with outputs the harness does not accept
    /// (an FMI 3.0 early return it did not allow): why.
    Rejected(Box<str>),
}

/// A failed FMI call: which function, which instance, when, and what the FMU said last.
#[derive(Debug, Clone, PartialEq)]
pub struct FmiCallError {
    pub function: &'static str,
    pub instance: String,
    pub time: f64,
    pub failure: Failure,
    pub last_message: Option<String>,
    /// The FMU file's name (e.g. `ehra_plant.fmu`).
    pub fmu: String,
}

impl FmiCallError {
    /// The status the FMU returned (`None`: the call was refused before it reached the FMU).
    pub fn status(&self) -> Option<Status> {
        match self.failure {
            Failure::Returned(status) => Some(status),
            Failure::Refused(_) | Failure::Rejected(_) => None,
        }
    }
}

impl fmt::Display for FmiCallError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} on instance \"{}\" at t = {} s ",
            self.function, self.instance, self.time
        )?;
        match &self.failure {
            Failure::Returned(status) => {
                // The function's name carries the version's prefix (fmi2DoStep, fmi3DoStep).
                let prefix = self.function.get(..4).unwrap_or("fmi");
                write!(f, "returned {} (FMU {})", status.spelled(prefix), self.fmu)?
            }
            Failure::Refused(why) => write!(f, "was not called: {why} (FMU {})", self.fmu)?,
            Failure::Rejected(why) => write!(
                f,
                "answered what the harness does not accept: {why} (FMU {})",
                self.fmu
            )?,
        }
        match &self.last_message {
            Some(m) => write!(f, "; the FMU's last message: {m}"),
            None => write!(f, " (the FMU logged no message)"),
        }
    }
}

impl std::error::Error for FmiCallError {}

/// How a step ended (see [`Slave::do_step`]).
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    /// OK or Warning: the slave is at t + h.
    Done,
    /// The FMU ended the simulation at `at` (FMI 2.0: fmi2Discard with fmi2Terminated = true;
    /// `at` is fmi2LastSuccessfulTime, or the step's start when the FMU does not say).
    Terminated { at: f64, message: Option<String> },
    /// Only part of the step (up to `last_successful`, when the FMU says) was computed; only
    /// outputs, statuses, restoring an FMU state and terminating may follow.
    Discarded {
        last_successful: Option<f64>,
        message: Option<String>,
    },
}

/// One co-simulation slave (an instantiated FMU), as the master's loops drive it. Every method
/// goes through the implementation's one checked call point.
pub trait Slave: Send {
    /// A recorded FMU state, owned by the slave that recorded it; free it with
    /// [`Slave::free_state`]. `Default` is "no state recorded yet".
    type State: Default;

    fn name(&self) -> &str;
    fn model_description(&self) -> &ModelDescription;
    /// The slave's time: the start time, then the end of the last step (or where it stopped).
    fn time(&self) -> f64;

    /// Record the experiment (tolerance, start, stop); before initialisation.
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiCallError>;
    fn enter_initialization_mode(&mut self) -> Result<(), FmiCallError>;
    fn exit_initialization_mode(&mut self) -> Result<(), FmiCallError>;

    fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiCallError>;
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiCallError>;
    fn get_integers(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiCallError>;
    fn set_integers(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiCallError>;
    fn get_booleans(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), FmiCallError>;
    fn set_booleans(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmiCallError>;
    /// Each string is copied out before the next call may invalidate it.
    fn get_strings(&mut self, vrs: &[u32], out: &mut [String]) -> Result<(), FmiCallError>;
    /// Refused (naming the value) when a string holds a NUL byte.
    fn set_strings(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmiCallError>;

    /// Get variables of any type `ty` as [`Value`]s (`out` is cleared first). The default serves
    /// the types both versions have through the typed methods above and refuses the others (FMI
    /// 2.0 has no Float32, Int8 ... UInt64 but Int32, Binary); an FMI 3.0 slave serves every
    /// scalar type.
    fn get_values(&mut self, ty: VarType, vrs: &[u32], out: &mut Vec<Value>) -> Result<(), FmiCallError> {
        get_typed_values(self, ty, vrs, out)
    }

    /// Set one variable of type `ty` (the value must be of that type; see [`Slave::get_values`]).
    fn set_value(&mut self, ty: VarType, vr: u32, value: &Value) -> Result<(), FmiCallError> {
        set_typed_value(self, ty, vr, value)
    }

    /// The error for a type this slave's FMI version has no functions for (or a value of the
    /// wrong type): refused before any call.
    fn unsupported_type(&self, ty: VarType) -> FmiCallError {
        FmiCallError {
            function: "get/set",
            failure: Failure::Refused(
                format!("this slave has no functions for type {ty} (or the value is not of it)").into(),
            ),
            last_message: None,
            ..self.discard_error()
        }
    }

    /// Step from `t` by `h`. A discarded step is an [`StepOutcome`], not an error; an
    /// asynchronous step (FMI 2.0 fmi2Pending) is cancelled and is an error.
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome, FmiCallError>;
    /// Cancel an asynchronous step in progress (legal only then).
    fn cancel_step(&mut self) -> Result<(), FmiCallError>;
    /// The error to report for a discarded step the caller does not retry.
    fn discard_error(&self) -> FmiCallError;

    /// Record the FMU state into `state` (reusing its memory when it already holds one).
    fn get_state(&mut self, state: &mut Self::State) -> Result<(), FmiCallError>;
    /// Back to a recorded state at `time` (also after a discarded step); the slave can step again.
    fn set_state(&mut self, state: &Self::State, time: f64) -> Result<(), FmiCallError>;
    /// Free a recorded state (one never recorded is left alone).
    fn free_state(&mut self, state: Self::State) -> Result<(), FmiCallError>;
    /// The bytes of a recorded state, to store or send elsewhere.
    fn serialize_state(&mut self, state: &Self::State) -> Result<Vec<u8>, FmiCallError>;
    /// A state from the bytes [`Slave::serialize_state`] gave (of an instance of the same FMU).
    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<Self::State, FmiCallError>;

    fn terminate(&mut self) -> Result<(), FmiCallError>;
    /// Back to the just-instantiated state (start values, no experiment), to run again without
    /// instantiating anew.
    fn reset(&mut self) -> Result<(), FmiCallError>;
}

/// [`Slave::get_values`] through the typed methods: Real, Integer, Boolean and String (the types
/// both versions have); any other type is refused.
pub(crate) fn get_typed_values<S: Slave + ?Sized>(
    slave: &mut S,
    ty: VarType,
    vrs: &[u32],
    out: &mut Vec<Value>,
) -> Result<(), FmiCallError> {
    out.clear();
    match ty.api() {
        VarType::Real => {
            let mut v = vec![0.0; vrs.len()];
            slave.get_reals(vrs, &mut v)?;
            out.extend(v.into_iter().map(Value::Real));
        }
        VarType::Integer => {
            let mut v = vec![0; vrs.len()];
            slave.get_integers(vrs, &mut v)?;
            out.extend(v.into_iter().map(Value::Integer));
        }
        VarType::Boolean => {
            let mut v = vec![false; vrs.len()];
            slave.get_booleans(vrs, &mut v)?;
            out.extend(v.into_iter().map(Value::Boolean));
        }
        VarType::String => {
            let mut v = vec![String::new(); vrs.len()];
            slave.get_strings(vrs, &mut v)?;
            out.extend(v.into_iter().map(Value::String));
        }
        other => return Err(slave.unsupported_type(other)),
    }
    Ok(())
}

/// [`Slave::set_value`] through the typed methods (see [`get_typed_values`]).
pub(crate) fn set_typed_value<S: Slave + ?Sized>(
    slave: &mut S,
    ty: VarType,
    vr: u32,
    value: &Value,
) -> Result<(), FmiCallError> {
    match (ty.api(), value) {
        (VarType::Real, Value::Real(v)) => slave.set_reals(&[vr], &[*v]),
        (VarType::Integer, Value::Integer(v)) => slave.set_integers(&[vr], &[*v]),
        (VarType::Boolean, Value::Boolean(v)) => slave.set_booleans(&[vr], &[*v]),
        (VarType::String, Value::String(v)) => slave.set_strings(&[vr], &[v.as_str()]),
        (other, _) => Err(slave.unsupported_type(other)),
    }
}
