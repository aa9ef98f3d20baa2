//! The FMI 2.0 co-simulation [`Instance`]: the FMI 2.0 [`Api`] of the generic slave
//! ([`super::generic`], where the call point, the messages, the buffers, the FMU-state handling and
//! the drop logic live once), that is the calls through the FMI 2.0 function table, each with its
//! `// SAFETY:` reason, and what only FMI 2.0 does: fmi2SetupExperiment, the discarded step read
//! through fmi2Get*Status, and cancelling an asynchronous step (fmi2Pending).

use std::ffi::{CString, c_char, c_void};
use std::sync::Arc;

use anyhow::{Context, Result, anyhow, bail};
use fmi2_sys::loader::Fmi2Library;
use fmi2_sys::*;

use super::call::{self, State};
use super::generic::{Api, Calls, FmuStateOf, GenericInstance, Handle};
use super::loaded::{Fmu, Library};
use super::logger::LoggerEnv;
use super::slave::{FmiCallError, Slave, StepOutcome};

/// FMI 2.0, as the generic slave sees it.
pub enum V2 {}

/// An instance of an FMI 2.0 Co-Simulation FMU; terminated and freed on drop.
pub type Instance = GenericInstance<V2>;

/// A recorded FMU state (`fmi2FMUstate`), owned by the instance that recorded it; free it with
/// [`Slave::free_state`].
pub type FmuState = FmuStateOf<V2>;

unsafe extern "C" {
    fn calloc(nobj: usize, size: usize) -> *mut c_void;
    fn free(obj: *mut c_void);
}

unsafe extern "C" fn fmu_calloc(nobj: usize, size: usize) -> *mut c_void {
    // SAFETY: plain C calloc; the FMU owns the block and returns it through fmu_free.
    unsafe { calloc(nobj, size) }
}

unsafe extern "C" fn fmu_free(obj: *mut c_void) {
    // SAFETY: `obj` was allocated by fmu_calloc (or is null, which free accepts).
    unsafe { free(obj) }
}

impl Instance {
    /// `fmi2Instantiate` in Co-Simulation mode, with the model description's GUID.
    pub fn new(fmu: Arc<Fmu>, name: &str, logging_on: bool) -> Result<Self> {
        let lib = match fmu.library_table()? {
            Library::V2(lib) => lib,
            Library::V3(_) => bail!(
                "{} is an FMI 3.0 FMU: instantiate it as an FMI 3.0 slave (fmu::AnyInstance::new picks the version)",
                fmu.source().display()
            ),
        };
        let md = fmu.model_description();
        let env = LoggerEnv::new(name);
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: LoggerEnv::callback(),
            allocate_memory: Some(fmu_calloc),
            free_memory: Some(fmu_free),
            step_finished: None,
            component_environment: &*env as *const LoggerEnv as *mut c_void,
        });
        let c_name = CString::new(name).map_err(|_| anyhow!("instance name {name:?} contains a NUL byte"))?;
        let c_guid = CString::new(md.guid.as_str()).map_err(|_| anyhow!("GUID contains a NUL byte"))?;
        let resources = fmu.resource_uri().context("the FMU is not unpacked")?;
        let c_res = CString::new(resources).map_err(|_| anyhow!("resource path contains a NUL"))?;
        // SAFETY: all strings are NUL-terminated and live across the call; `callbacks` and `env` are
        // boxed (stable addresses) and kept in the Instance until after fmi2FreeInstance.
        let component = unsafe {
            (lib.instantiate)(
                c_name.as_ptr(),
                fmi2CoSimulation,
                c_guid.as_ptr(),
                c_res.as_ptr(),
                &*callbacks,
                fmi2False,
                if logging_on { fmi2True } else { fmi2False },
            )
        };
        if component.is_null() {
            let said = env
                .last_message()
                .map(|m| format!("; the FMU's last message: {m}"))
                .unwrap_or_default();
            bail!(
                "{} of \"{name}\" from {} failed (returned NULL; GUID {}){said}",
                call::INSTANTIATE_NAME,
                fmu.source().display(),
                md.guid
            );
        }
        Ok(Self::from_parts(fmu, name, component, callbacks, env))
    }

    /// After fmi2DoStep(t, ·) returned fmi2Discard: did the FMU terminate, and where did it stop?
    #[cold]
    fn after_discard(&mut self, t: f64) -> Result<StepOutcome, FmiCallError> {
        self.state = State::StepFailed;
        let mut terminated: fmi2Boolean = fmi2False;
        // SAFETY: live instance in stepFailed, where the status functions are allowed; the out
        // pointer is a local.
        let s = self.call(&call::GET_BOOLEAN_STATUS, |lib, c| unsafe {
            (lib.get_boolean_status)(c, fmi2Terminated, &mut terminated)
        })?;
        let terminated = s == fmi2OK && terminated != fmi2False;
        let mut last: fmi2Real = t;
        // SAFETY: as above.
        let s = self.call(&call::GET_REAL_STATUS, |lib, c| unsafe {
            (lib.get_real_status)(c, fmi2LastSuccessfulTime, &mut last)
        })?;
        let last_successful = (s == fmi2OK && last.is_finite()).then_some(last);
        Ok(self.discarded(t, terminated, last_successful))
    }

    /// fmi2DoStep returned fmi2Pending: cancel the asynchronous step (its status judged like any
    /// other call's) and report the step as failed.
    #[cold]
    fn cancel_pending(&mut self) -> FmiCallError {
        // What the FMU said about the step, before fmi2CancelStep can log anything else.
        let mut e = self.call_error(call::DO_STEP.name, fmi2Pending);
        self.state = State::StepInProgress;
        let cancelled = match self.cancel_step() {
            Ok(()) => "cancelled it".to_string(),
            Err(c) => format!("could not cancel it: {c}"),
        };
        if self.state != State::Fatal {
            self.state = State::Error;
        }
        e.last_message = Some(format!(
            "{} (an asynchronous step: the harness does not support fmi2Pending and {cancelled})",
            e.last_message.unwrap_or_default()
        ));
        e
    }
}

impl Api for V2 {
    type Lib = Fmi2Library;
    type Status = fmi2Status;
    type Bool = fmi2Boolean;
    /// Must outlive the component (the FMU keeps a pointer to it).
    type Extra = Box<fmi2CallbackFunctions>;
    const OK: fmi2Status = fmi2OK;
    const WARNING: fmi2Status = fmi2Warning;
    const DISCARD: fmi2Status = fmi2Discard;
    const ERROR: fmi2Status = fmi2Error;
    const FATAL: fmi2Status = fmi2Fatal;
    const PENDING: Option<fmi2Status> = Some(fmi2Pending);
    const FALSE: fmi2Boolean = fmi2False;
    const TRUE: fmi2Boolean = fmi2True;
    const PREFIX: &'static str = "fmi2";
    const STATE_MACHINE: &'static str = "FMI 2.0.1 section 4.2.4";
    const CALLS: Calls = Calls {
        exit_initialization_mode: &call::EXIT_INITIALIZATION_MODE,
        get_real: &call::GET_REAL,
        set_real: &call::SET_REAL,
        get_integer: &call::GET_INTEGER,
        set_integer: &call::SET_INTEGER,
        get_boolean: &call::GET_BOOLEAN,
        set_boolean: &call::SET_BOOLEAN,
        get_string: &call::GET_STRING,
        set_string: &call::SET_STRING,
        do_step: &call::DO_STEP,
        get_fmu_state: &call::GET_FMU_STATE,
        set_fmu_state: &call::SET_FMU_STATE,
        free_fmu_state: &call::FREE_FMU_STATE,
        serialized_fmu_state_size: &call::SERIALIZED_FMU_STATE_SIZE,
        serialize_fmu_state: &call::SERIALIZE_FMU_STATE,
        deserialize_fmu_state: &call::DE_SERIALIZE_FMU_STATE,
        terminate: &call::TERMINATE,
        terminate_on_drop: &call::TERMINATE_ON_DROP,
        reset: &call::RESET,
        free_instance: &call::FREE_INSTANCE,
    };

    #[inline]
    fn library(fmu: &Fmu) -> &Fmi2Library {
        fmu.library()
    }
    fn status(s: fmi2Status) -> super::slave::Status {
        call::status(s)
    }
    fn status_name(s: fmi2Status) -> &'static str {
        status_name(s)
    }

    fn exit_initialization_mode(lib: &Fmi2Library, c: Handle) -> fmi2Status {
        // SAFETY: live instance (the call point's contract).
        unsafe { (lib.exit_initialization_mode)(c) }
    }
    fn get_real(lib: &Fmi2Library, c: Handle, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        // SAFETY: `out` has room for vrs.len() values, which is what the FMU writes.
        unsafe { (lib.get_real)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }
    fn set_real(lib: &Fmi2Library, c: Handle, vrs: &[u32], values: &[f64]) -> fmi2Status {
        // SAFETY: both slices have vrs.len() elements; the FMU only reads them during the call.
        unsafe { (lib.set_real)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    fn get_integer(lib: &Fmi2Library, c: Handle, vrs: &[u32], out: &mut [i32]) -> fmi2Status {
        // SAFETY: as get_real.
        unsafe { (lib.get_integer)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }
    fn set_integer(lib: &Fmi2Library, c: Handle, vrs: &[u32], values: &[i32]) -> fmi2Status {
        // SAFETY: as set_real.
        unsafe { (lib.set_integer)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    fn get_boolean(lib: &Fmi2Library, c: Handle, vrs: &[u32], out: &mut [fmi2Boolean]) -> fmi2Status {
        // SAFETY: as get_real.
        unsafe { (lib.get_boolean)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }
    fn set_boolean(lib: &Fmi2Library, c: Handle, vrs: &[u32], values: &[fmi2Boolean]) -> fmi2Status {
        // SAFETY: as set_real.
        unsafe { (lib.set_boolean)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    fn get_string(lib: &Fmi2Library, c: Handle, vrs: &[u32], out: &mut [*const c_char]) -> fmi2Status {
        // SAFETY: `out` has room for vrs.len() pointers, which is what the FMU writes.
        unsafe { (lib.get_string)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }
    fn set_string(lib: &Fmi2Library, c: Handle, vrs: &[u32], values: &[*const c_char]) -> fmi2Status {
        // SAFETY: vrs.len() value references and as many NUL-terminated strings, which live across
        // the call.
        unsafe { (lib.set_string)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    fn get_fmu_state(lib: &Fmi2Library, c: Handle, state: &mut Handle) -> fmi2Status {
        // SAFETY: live instance; `state` is null or a state this instance returned earlier.
        unsafe { (lib.get_fmu_state)(c, state) }
    }
    fn set_fmu_state(lib: &Fmi2Library, c: Handle, state: Handle) -> fmi2Status {
        // SAFETY: live instance; the state was recorded by fmi2GetFMUstate of this instance.
        unsafe { (lib.set_fmu_state)(c, state) }
    }
    fn free_fmu_state(lib: &Fmi2Library, c: Handle, state: &mut Handle) -> fmi2Status {
        // SAFETY: live instance; the state came from its fmi2GetFMUstate and is freed once.
        unsafe { (lib.free_fmu_state)(c, state) }
    }
    fn serialized_fmu_state_size(
        lib: &Fmi2Library,
        c: Handle,
        state: Handle,
        size: &mut usize,
    ) -> fmi2Status {
        // SAFETY: live instance, a state of it, and a local out pointer.
        unsafe { (lib.serialized_fmu_state_size)(c, state, size) }
    }
    fn serialize_fmu_state(lib: &Fmi2Library, c: Handle, state: Handle, bytes: &mut [u8]) -> fmi2Status {
        // SAFETY: `bytes` has the size the FMU asked for.
        unsafe { (lib.serialize_fmu_state)(c, state, bytes.as_mut_ptr().cast(), bytes.len()) }
    }
    fn deserialize_fmu_state(lib: &Fmi2Library, c: Handle, bytes: &[u8], state: &mut Handle) -> fmi2Status {
        // SAFETY: `bytes` is valid for its length during the call; the out pointer is a local.
        unsafe { (lib.de_serialize_fmu_state)(c, bytes.as_ptr().cast(), bytes.len(), state) }
    }
    fn terminate(lib: &Fmi2Library, c: Handle) -> fmi2Status {
        // SAFETY: live instance; the call point lets it through only where it is legal.
        unsafe { (lib.terminate)(c) }
    }
    fn reset(lib: &Fmi2Library, c: Handle) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { (lib.reset)(c) }
    }
    fn free_instance(lib: &Fmi2Library, c: Handle) {
        // SAFETY: the component came from this library's fmi2Instantiate and is freed exactly once
        // (the call point refuses it only after fmi2Fatal, when it must not be freed).
        unsafe { (lib.free_instance)(c) }
    }

    fn setup_experiment(
        s: &mut Instance,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiCallError> {
        s.time = start;
        // SAFETY: `c` is a live instance of this library (freed only in Drop).
        s.call(&call::SETUP_EXPERIMENT, |lib, c| unsafe {
            (lib.setup_experiment)(
                c,
                tolerance.is_some() as fmi2Boolean,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        })?;
        Ok(())
    }

    fn enter_initialization_mode(s: &mut Instance) -> Result<(), FmiCallError> {
        // SAFETY: live instance.
        s.call(&call::ENTER_INITIALIZATION_MODE, |lib, c| unsafe {
            (lib.enter_initialization_mode)(c)
        })?;
        Ok(())
    }

    /// `fmi2DoStep(t, h)`; on success the instance's time becomes t + h. A Discard is judged as
    /// FMI 2.0.1 §4.2.3 reads it: with `fmi2GetBooleanStatus(fmi2Terminated) = true` the FMU ended
    /// the simulation ([`StepOutcome::Terminated`] at `fmi2LastSuccessfulTime`); otherwise the step
    /// is [`StepOutcome::Discarded`] and only outputs, statuses, fmi2SetFMUstate and fmi2Terminate
    /// may follow. fmi2Pending (an asynchronous step) is an error: the step is cancelled.
    #[inline]
    fn do_step(s: &mut Instance, t: f64, h: f64) -> Result<StepOutcome, FmiCallError> {
        // SAFETY: live instance.
        let status = s.call(&call::DO_STEP, |lib, c| unsafe {
            (lib.do_step)(c, t, h, fmi2True)
        })?;
        match status {
            fmi2_sys::fmi2Discard => s.after_discard(t),
            fmi2_sys::fmi2Pending => Err(s.cancel_pending()),
            _ => {
                s.time = t + h;
                Ok(StepOutcome::Done)
            }
        }
    }

    fn cancel_step(s: &mut Instance) -> Result<(), FmiCallError> {
        // SAFETY: live instance (the call point lets this through only with a step in progress).
        s.call(&call::CANCEL_STEP, |lib, c| unsafe { (lib.cancel_step)(c) })?;
        // §4.2.4: after fmi2CancelStep only fmi2Reset and fmi2FreeInstance (and the getters) remain.
        s.state = State::Error;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::fmu::slave::{Failure, FmiCallError, Status};

    #[test]
    fn call_errors_say_who_when_and_what_the_fmu_said() {
        let e = FmiCallError {
            function: "fmi2DoStep",
            instance: "plant".into(),
            time: 1.25,
            failure: Failure::Returned(Status::Discard),
            last_message: Some("step rejected".into()),
            fmu: "ehra_plant.fmu".into(),
        };
        assert_eq!(
            e.to_string(),
            "fmi2DoStep on instance \"plant\" at t = 1.25 s returned fmi2Discard (FMU ehra_plant.fmu); the FMU's last message: step rejected"
        );
        assert_eq!(e.status(), Some(Status::Discard));
    }
}
