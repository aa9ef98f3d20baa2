//! The safe interface a model implements. Model crates see only this file's types:
//! no raw pointers, no C types, no `unsafe`.

use model_description::ModelInfo;
use serde::{Serialize, de::DeserializeOwned};

/// Severity of a failed model call, mapped to the FMI status the C API returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// `fmi2Discard`: the step was not completed; the instance may be rolled back or reset.
    Discard,
    /// `fmi2Error`: the call failed; the instance is in an error state (may be reset or freed).
    Error,
    /// `fmi2Fatal`: the instance can no longer be used.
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
    pub(crate) entries: Vec<LogEntry>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct LogEntry {
    /// `true`: reported with `fmi2Warning` status under `logStatusWarning`; else `fmi2OK` under `logEvents`.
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
    /// A warning (category `logStatusWarning`); the call then returns `fmi2Warning`.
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
}

/// A Co-Simulation model. One value of the implementing type is one FMU instance's state.
///
/// Call flow (the adapter enforces the FMI 2.0 state machine before calling in):
/// `new` → start values of the table applied through `set_*` → (`set_*` of parameters and inputs)
/// → `exit_initialization` → (`set_*` of inputs / `get_*` / `do_step`)* .
/// `fmi2Reset` drops the value and starts again from `new`.
///
/// The FMU state (`fmi2GetFMUstate`, serialisation) is the value itself: `Clone` for
/// get/set, serde for the serialised form. Everything that influences the future (solver
/// state, noise generator) must therefore live in the struct.
pub trait Model: Clone + Send + Serialize + DeserializeOwned + 'static {
    /// The variable table: the single source of truth for the interface.
    fn info() -> &'static ModelInfo;

    /// A fresh instance. The adapter then sets every parameter and input to the table's start value.
    fn new() -> Self;

    /// Get a Real by value reference. The adapter has already checked that `vr` is a Real of the table.
    fn get_real(&self, vr: u32) -> ModelResult<f64>;
    /// Set a Real. The adapter has already checked the vr, its type and that causality/variability
    /// allow setting it in the current state. Reject non-finite or out-of-range values here.
    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult;

    fn get_integer(&self, vr: u32) -> ModelResult<i32> {
        Err(ModelError::error(format!(
            "no Integer variable with value reference {vr}"
        )))
    }
    fn set_integer(&mut self, vr: u32, _value: i32) -> ModelResult {
        Err(ModelError::error(format!(
            "no Integer variable with value reference {vr}"
        )))
    }
    fn get_boolean(&self, vr: u32) -> ModelResult<bool> {
        Err(ModelError::error(format!(
            "no Boolean variable with value reference {vr}"
        )))
    }
    fn set_boolean(&mut self, vr: u32, _value: bool) -> ModelResult {
        Err(ModelError::error(format!(
            "no Boolean variable with value reference {vr}"
        )))
    }
    fn get_string(&self, vr: u32) -> ModelResult<String> {
        Err(ModelError::error(format!(
            "no String variable with value reference {vr}"
        )))
    }
    fn set_string(&mut self, vr: u32, _value: &str) -> ModelResult {
        Err(ModelError::error(format!(
            "no String variable with value reference {vr}"
        )))
    }

    /// `fmi2SetupExperiment`: start time, optional stop time and tolerance.
    fn setup_experiment(
        &mut self,
        _start_time: f64,
        _stop_time: Option<f64>,
        _tolerance: Option<f64>,
    ) -> ModelResult {
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: validate every parameter (an error names the parameter and
    /// its value) and compute the initial state and outputs.
    fn exit_initialization(&mut self, log: &mut Log) -> ModelResult;

    /// `fmi2DoStep`: advance from `t` to `t + h`. The adapter guarantees `h > 0`, `t` finite and
    /// equal to the end of the previous step. Outputs read afterwards refer to `t + h`.
    fn do_step(&mut self, t: f64, h: f64, log: &mut Log) -> ModelResult;
}

/// A GUID kept in a fixed-size buffer, so that caching it in a `static` allocates nothing on the
/// heap: a heap block owned by a static of a shared library is reported as lost once the master
/// unloads the library (`dlclose`), and over many load/unload cycles it really is lost.
#[derive(Debug, Clone, Copy)]
pub struct GuidText {
    bytes: [u8; 64],
    len: usize,
}

impl GuidText {
    /// Copies `guid` (at most 64 bytes; GUIDs are 38).
    pub fn new(guid: &str) -> Self {
        let mut bytes = [0u8; 64];
        let len = guid.len().min(64);
        bytes[..len].copy_from_slice(&guid.as_bytes()[..len]);
        Self { bytes, len }
    }
    pub fn as_str(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}
