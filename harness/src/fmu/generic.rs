//! The master's slave once for both FMI versions: [`GenericInstance`] implements [`Slave`] over
//! an [`Api`], which is all a version gives — its status values, its table of calls
//! ([`super::call`], [`super::call::v3`]), and one safe function per C call through its function
//! table (`instance.rs` for FMI 2.0, `instance3.rs` for FMI 3.0, each unsafe call there with its
//! `// SAFETY:` reason). Everything else lives here, once: the one checked call point (state check,
//! trace, judging the status), the error messages, the buffers of booleans and strings, the
//! FMU-state handling, what a discarded step means, terminating and freeing on drop.

use std::ffi::{CStr, CString, c_char, c_void};
use std::marker::PhantomData;
use std::sync::Arc;

use super::call::{Call, Judge, State};
use super::loaded::Fmu;
use super::logger::LoggerEnv;
use super::model_description::{ModelDescription, Value, VarType};
use super::slave::{self, Failure, FmiCallError, Slave, StepOutcome};

/// The calls the version-neutral code makes, from the version's table.
pub struct Calls {
    pub(crate) exit_initialization_mode: &'static Call,
    pub(crate) get_real: &'static Call,
    pub(crate) set_real: &'static Call,
    pub(crate) get_integer: &'static Call,
    pub(crate) set_integer: &'static Call,
    pub(crate) get_boolean: &'static Call,
    pub(crate) set_boolean: &'static Call,
    pub(crate) get_string: &'static Call,
    pub(crate) set_string: &'static Call,
    pub(crate) do_step: &'static Call,
    pub(crate) get_fmu_state: &'static Call,
    pub(crate) set_fmu_state: &'static Call,
    pub(crate) free_fmu_state: &'static Call,
    pub(crate) serialized_fmu_state_size: &'static Call,
    pub(crate) serialize_fmu_state: &'static Call,
    pub(crate) deserialize_fmu_state: &'static Call,
    pub(crate) terminate: &'static Call,
    pub(crate) terminate_on_drop: &'static Call,
    pub(crate) reset: &'static Call,
    pub(crate) free_instance: &'static Call,
}

/// A C handle (`fmi2Component`, `fmi3Instance`, FMU states): both versions use `void*`.
pub(crate) type Handle = *mut c_void;

/// What an FMI version gives the generic slave. Every `fn` taking `lib` and `c` is one C call
/// through the version's function table, on the live instance `c` of `lib` (the call point
/// guarantees it: only [`GenericInstance::call`] runs them). Public only to bound
/// [`GenericInstance`]: its module is private, so no other crate can name or implement it.
pub trait Api: Sized + 'static {
    type Lib: 'static;
    type Status: Copy + PartialEq + PartialOrd;
    /// A C boolean as the FMU writes it (read as a plain integer, so any value is valid).
    type Bool: Copy + Default + PartialEq;
    /// What the version keeps besides (FMI 2.0: its callbacks; FMI 3.0: the experiment).
    type Extra;
    const OK: Self::Status;
    const WARNING: Self::Status;
    const DISCARD: Self::Status;
    const ERROR: Self::Status;
    const FATAL: Self::Status;
    /// `fmi2Pending` (FMI 3.0 has no asynchronous step).
    const PENDING: Option<Self::Status>;
    const FALSE: Self::Bool;
    const TRUE: Self::Bool;
    /// `fmi2` / `fmi3`: how statuses are spelled in messages.
    const PREFIX: &'static str;
    /// The standard's section of the Co-Simulation state machine, for refusals.
    const STATE_MACHINE: &'static str;
    const CALLS: Calls;

    fn library(fmu: &Fmu) -> &Self::Lib;
    fn status(s: Self::Status) -> slave::Status;
    fn status_name(s: Self::Status) -> &'static str;

    fn exit_initialization_mode(lib: &Self::Lib, c: Handle) -> Self::Status;
    fn get_real(lib: &Self::Lib, c: Handle, vrs: &[u32], out: &mut [f64]) -> Self::Status;
    fn set_real(lib: &Self::Lib, c: Handle, vrs: &[u32], values: &[f64]) -> Self::Status;
    fn get_integer(lib: &Self::Lib, c: Handle, vrs: &[u32], out: &mut [i32]) -> Self::Status;
    fn set_integer(lib: &Self::Lib, c: Handle, vrs: &[u32], values: &[i32]) -> Self::Status;
    fn get_boolean(lib: &Self::Lib, c: Handle, vrs: &[u32], out: &mut [Self::Bool]) -> Self::Status;
    fn set_boolean(lib: &Self::Lib, c: Handle, vrs: &[u32], values: &[Self::Bool]) -> Self::Status;
    fn get_string(lib: &Self::Lib, c: Handle, vrs: &[u32], out: &mut [*const c_char]) -> Self::Status;
    fn set_string(lib: &Self::Lib, c: Handle, vrs: &[u32], values: &[*const c_char]) -> Self::Status;
    fn get_fmu_state(lib: &Self::Lib, c: Handle, state: &mut Handle) -> Self::Status;
    fn set_fmu_state(lib: &Self::Lib, c: Handle, state: Handle) -> Self::Status;
    fn free_fmu_state(lib: &Self::Lib, c: Handle, state: &mut Handle) -> Self::Status;
    fn serialized_fmu_state_size(lib: &Self::Lib, c: Handle, state: Handle, size: &mut usize)
    -> Self::Status;
    fn serialize_fmu_state(lib: &Self::Lib, c: Handle, state: Handle, bytes: &mut [u8]) -> Self::Status;
    fn deserialize_fmu_state(lib: &Self::Lib, c: Handle, bytes: &[u8], state: &mut Handle) -> Self::Status;
    fn terminate(lib: &Self::Lib, c: Handle) -> Self::Status;
    fn reset(lib: &Self::Lib, c: Handle) -> Self::Status;
    fn free_instance(lib: &Self::Lib, c: Handle);

    // What the versions do differently: the experiment, the step and its outputs.
    fn setup_experiment(
        s: &mut GenericInstance<Self>,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiCallError>;
    fn enter_initialization_mode(s: &mut GenericInstance<Self>) -> Result<(), FmiCallError>;
    fn do_step(s: &mut GenericInstance<Self>, t: f64, h: f64) -> Result<StepOutcome, FmiCallError>;
    fn cancel_step(s: &mut GenericInstance<Self>) -> Result<(), FmiCallError>;
    /// After a reset: back to no experiment (FMI 3.0 keeps one).
    fn reset_extra(_extra: &mut Self::Extra) {}
    /// Every type the version has (FMI 2.0: the four of [`slave::get_typed_values`]).
    fn get_values(
        s: &mut GenericInstance<Self>,
        ty: VarType,
        vrs: &[u32],
        out: &mut Vec<Value>,
    ) -> Result<(), FmiCallError> {
        slave::get_typed_values(s, ty, vrs, out)
    }
    fn set_value(
        s: &mut GenericInstance<Self>,
        ty: VarType,
        vr: u32,
        value: &Value,
    ) -> Result<(), FmiCallError> {
        slave::set_typed_value(s, ty, vr, value)
    }
}

/// A recorded FMU state of a [`GenericInstance`], owned by the instance that recorded it; free
/// it with [`Slave::free_state`].
pub struct FmuStateOf<A>(pub(crate) Handle, PhantomData<A>);

impl<A> Default for FmuStateOf<A> {
    fn default() -> Self {
        Self(std::ptr::null_mut(), PhantomData)
    }
}

/// An instance of a Co-Simulation FMU of the version `A`; terminated and freed on drop.
pub struct GenericInstance<A: Api> {
    pub(crate) fmu: Arc<Fmu>,
    pub(crate) name: String,
    pub(crate) handle: Handle,
    pub(crate) state: State,
    pub(crate) time: f64,
    pub(crate) extra: A::Extra,
    // Must outlive `handle` (the FMU keeps a pointer to it): dropped after Drop::drop.
    pub(crate) env: Box<LoggerEnv>,
}

// SAFETY: an FMI instance may be moved between threads as long as it is used by one thread at a
// time (`&mut self` on every call ensures that). The logger environment is Sync (a Mutex); what a
// version keeps besides (`Extra`) is only handed to the FMU it belongs to.
unsafe impl<A: Api> Send for GenericInstance<A> {}

impl<A: Api> GenericInstance<A> {
    /// After the version's instantiate returned `handle` (not NULL).
    pub(crate) fn from_parts(
        fmu: Arc<Fmu>,
        name: &str,
        handle: Handle,
        extra: A::Extra,
        env: Box<LoggerEnv>,
    ) -> Self {
        Self {
            fmu,
            name: name.to_string(),
            handle,
            state: State::Instantiated,
            time: 0.0,
            extra,
            env,
        }
    }

    /// The one call point: every FMI function the instance calls goes through here with its
    /// entry of [`super::call`]. A call illegal in the current state (every call after Fatal) is
    /// refused with an error naming the function and the state, and `f` is not run; otherwise
    /// `f` makes the C call, which is traced, and its status is judged by `call.judge`
    /// (see [`Judge`]). Returns the status for the caller to read what the judge let pass.
    #[inline]
    pub(crate) fn call(
        &mut self,
        call: &Call,
        f: impl FnOnce(&A::Lib, Handle) -> A::Status,
    ) -> Result<A::Status, FmiCallError> {
        if !call.allows(self.state) {
            return Err(self.refused(call));
        }
        let status = f(A::library(&self.fmu), self.handle);
        log::trace!(
            "{}(\"{}\") at t = {} s: {}",
            call.name,
            self.name,
            self.time,
            A::status_name(status)
        );
        if status == A::OK {
            return Ok(status);
        }
        if status == A::WARNING {
            log::warn!(
                "{} on \"{}\" at t = {} s returned {}Warning{}",
                call.name,
                self.name,
                self.time,
                A::PREFIX,
                self.env
                    .last_message()
                    .map(|m| format!(": {m}"))
                    .unwrap_or_default()
            );
            return Ok(status);
        }
        self.judge_bad(call, status)
    }

    /// The judge's verdict on a status other than OK and Warning.
    #[cold]
    fn judge_bad(&mut self, call: &Call, status: A::Status) -> Result<A::Status, FmiCallError> {
        if status == A::FATAL {
            self.state = State::Fatal;
            log::error!(
                "{} on \"{}\" returned {}Fatal: the instance accepts no further call",
                call.name,
                self.name,
                A::PREFIX
            );
            return Err(self.call_error(call.name, status));
        }
        match call.judge {
            Judge::Step if status == A::DISCARD || Some(status) == A::PENDING => Ok(status),
            Judge::Lenient => Ok(status),
            Judge::Strict | Judge::Step => {
                self.state = State::Error;
                Err(self.call_error(call.name, status))
            }
        }
    }

    #[cold]
    pub(crate) fn refused(&self, call: &Call) -> FmiCallError {
        let why = if self.state == State::Fatal {
            format!(
                "the instance returned {}Fatal earlier, after which the standard allows no call",
                A::PREFIX
            )
        } else {
            format!(
                "it is illegal in state {} ({})",
                self.state.describe(),
                A::STATE_MACHINE
            )
        };
        self.refusal(call.name, why)
    }

    /// A call not made: `why`.
    pub(crate) fn refusal(&self, function: &'static str, why: String) -> FmiCallError {
        FmiCallError {
            failure: Failure::Refused(why.into()),
            ..self.call_error(function, A::ERROR)
        }
    }

    /// The error for a failed call (see [`FmiCallError`]).
    pub(crate) fn call_error(&self, function: &'static str, status: A::Status) -> FmiCallError {
        FmiCallError {
            function,
            instance: self.name.clone(),
            time: self.time,
            failure: Failure::Returned(A::status(status)),
            last_message: self.env.last_message(),
            fmu: self
                .fmu
                .source()
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        }
    }

    /// A step the FMU discarded (`Discard` from DoStep): it ended the simulation
    /// (`terminated`), or only part of the step (up to `last_successful`, when it says) was
    /// computed. The instance is in stepFailed, at `last_successful` (or the step's start `t`).
    #[cold]
    pub(crate) fn discarded(
        &mut self,
        t: f64,
        terminated: bool,
        last_successful: Option<f64>,
    ) -> StepOutcome {
        self.state = State::StepFailed;
        self.time = last_successful.unwrap_or(t);
        let message = self.env.last_message();
        if terminated {
            StepOutcome::Terminated {
                at: self.time,
                message,
            }
        } else {
            StepOutcome::Discarded {
                last_successful,
                message,
            }
        }
    }

    /// The FMU ended the simulation at the end of a completed step.
    pub(crate) fn terminated_at_end(&mut self) -> StepOutcome {
        self.state = State::StepFailed;
        StepOutcome::Terminated {
            at: self.time,
            message: self.env.last_message(),
        }
    }
}

impl<A: Api> Slave for GenericInstance<A> {
    type State = FmuStateOf<A>;

    fn name(&self) -> &str {
        &self.name
    }

    fn model_description(&self) -> &ModelDescription {
        self.fmu.model_description()
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiCallError> {
        A::setup_experiment(self, tolerance, start, stop)
    }

    fn enter_initialization_mode(&mut self) -> Result<(), FmiCallError> {
        A::enter_initialization_mode(self)?;
        self.state = State::InitializationMode;
        Ok(())
    }

    /// Into stepComplete (FMI 3.0: Step Mode, as eventModeUsed = false).
    fn exit_initialization_mode(&mut self) -> Result<(), FmiCallError> {
        self.call(A::CALLS.exit_initialization_mode, A::exit_initialization_mode)?;
        self.state = State::StepComplete;
        Ok(())
    }

    #[inline]
    fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        self.call(A::CALLS.get_real, |lib, c| A::get_real(lib, c, vrs, out))?;
        Ok(())
    }

    #[inline]
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), values.len());
        self.call(A::CALLS.set_real, |lib, c| A::set_real(lib, c, vrs, values))?;
        Ok(())
    }

    fn get_integers(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        self.call(A::CALLS.get_integer, |lib, c| A::get_integer(lib, c, vrs, out))?;
        Ok(())
    }

    fn set_integers(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), values.len());
        self.call(A::CALLS.set_integer, |lib, c| A::set_integer(lib, c, vrs, values))?;
        Ok(())
    }

    fn get_booleans(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        // The version's C booleans, not Rust bools: the FMU may write any value.
        let mut v = vec![A::Bool::default(); vrs.len()];
        self.call(A::CALLS.get_boolean, |lib, c| A::get_boolean(lib, c, vrs, &mut v))?;
        for (o, b) in out.iter_mut().zip(v) {
            *o = b != A::FALSE;
        }
        Ok(())
    }

    fn set_booleans(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), values.len());
        let v: Vec<A::Bool> = values
            .iter()
            .map(|&b| if b { A::TRUE } else { A::FALSE })
            .collect();
        self.call(A::CALLS.set_boolean, |lib, c| A::set_boolean(lib, c, vrs, &v))?;
        Ok(())
    }

    fn get_strings(&mut self, vrs: &[u32], out: &mut [String]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        let mut ptrs: Vec<*const c_char> = vec![std::ptr::null(); vrs.len()];
        self.call(A::CALLS.get_string, |lib, c| {
            A::get_string(lib, c, vrs, &mut ptrs)
        })?;
        for (o, p) in out.iter_mut().zip(ptrs) {
            o.clear();
            if !p.is_null() {
                // SAFETY: the FMU returned a NUL-terminated string, valid until its next call;
                // it is copied out here.
                o.push_str(&unsafe { CStr::from_ptr(p) }.to_string_lossy());
            }
        }
        Ok(())
    }

    fn set_strings(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), values.len());
        let mut owned = Vec::with_capacity(values.len());
        for v in values {
            owned.push(CString::new(*v).map_err(|_| {
                self.refusal(
                    A::CALLS.set_string.name,
                    format!("the string value {v:?} contains a NUL byte"),
                )
            })?);
        }
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        self.call(A::CALLS.set_string, |lib, c| A::set_string(lib, c, vrs, &ptrs))?;
        Ok(())
    }

    fn get_values(&mut self, ty: VarType, vrs: &[u32], out: &mut Vec<Value>) -> Result<(), FmiCallError> {
        A::get_values(self, ty, vrs, out)
    }

    fn set_value(&mut self, ty: VarType, vr: u32, value: &Value) -> Result<(), FmiCallError> {
        A::set_value(self, ty, vr, value)
    }

    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome, FmiCallError> {
        self.time = t;
        A::do_step(self, t, h)
    }

    fn cancel_step(&mut self) -> Result<(), FmiCallError> {
        A::cancel_step(self)
    }

    fn discard_error(&self) -> FmiCallError {
        self.call_error(A::CALLS.do_step.name, A::DISCARD)
    }

    fn get_state(&mut self, state: &mut FmuStateOf<A>) -> Result<(), FmiCallError> {
        // `state.0` is null or a state this instance returned earlier (reused).
        self.call(A::CALLS.get_fmu_state, |lib, c| {
            A::get_fmu_state(lib, c, &mut state.0)
        })?;
        Ok(())
    }

    /// Back to a recorded state (also from stepFailed, FMI 2.0.1 §4.2.4).
    fn set_state(&mut self, state: &FmuStateOf<A>, time: f64) -> Result<(), FmiCallError> {
        self.call(A::CALLS.set_fmu_state, |lib, c| A::set_fmu_state(lib, c, state.0))?;
        self.state = State::StepComplete;
        self.time = time;
        Ok(())
    }

    fn free_state(&mut self, mut state: FmuStateOf<A>) -> Result<(), FmiCallError> {
        if state.0.is_null() {
            return Ok(());
        }
        let s = self.call(A::CALLS.free_fmu_state, |lib, c| {
            A::free_fmu_state(lib, c, &mut state.0)
        })?;
        if s > A::WARNING {
            return Err(self.call_error(A::CALLS.free_fmu_state.name, s));
        }
        Ok(())
    }

    fn serialize_state(&mut self, state: &FmuStateOf<A>) -> Result<Vec<u8>, FmiCallError> {
        let mut size = 0usize;
        self.call(A::CALLS.serialized_fmu_state_size, |lib, c| {
            A::serialized_fmu_state_size(lib, c, state.0, &mut size)
        })?;
        let mut bytes = vec![0u8; size];
        self.call(A::CALLS.serialize_fmu_state, |lib, c| {
            A::serialize_fmu_state(lib, c, state.0, &mut bytes)
        })?;
        Ok(bytes)
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<FmuStateOf<A>, FmiCallError> {
        let mut state = FmuStateOf::default();
        self.call(A::CALLS.deserialize_fmu_state, |lib, c| {
            A::deserialize_fmu_state(lib, c, bytes, &mut state.0)
        })?;
        Ok(state)
    }

    fn terminate(&mut self) -> Result<(), FmiCallError> {
        self.call(A::CALLS.terminate, A::terminate)?;
        self.state = State::Terminated;
        Ok(())
    }

    fn reset(&mut self) -> Result<(), FmiCallError> {
        self.call(A::CALLS.reset, A::reset)?;
        self.state = State::Instantiated;
        self.time = 0.0;
        A::reset_extra(&mut self.extra);
        Ok(())
    }
}

impl<A: Api> Drop for GenericInstance<A> {
    fn drop(&mut self) {
        if self.state == State::Fatal {
            log::error!(
                "instance \"{}\" reported {}Fatal: not freeing it (the standard forbids any call)",
                self.name,
                A::PREFIX
            );
            return;
        }
        // Terminate is allowed after initialisation only (not in initialization mode).
        if matches!(self.state, State::StepComplete | State::StepFailed) {
            let call = A::CALLS.terminate_on_drop;
            match self.call(call, A::terminate) {
                Ok(s) if s > A::WARNING => {
                    log::warn!(
                        "{} on \"{}\" returned {}",
                        call.name,
                        self.name,
                        A::status_name(s)
                    )
                }
                Ok(_) => {}
                // Fatal: the instance may not even be freed.
                Err(_) => return,
            }
        }
        // Freed exactly once: the call point refuses it only after Fatal, when it must not be.
        let _ = self.call(A::CALLS.free_instance, |lib, c| {
            A::free_instance(lib, c);
            A::OK
        });
    }
}
