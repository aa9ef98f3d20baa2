//! The FMI 3.0 Co-Simulation implementation of [`Slave`]: [`Instance3`], beside the FMI 2.0
//! [`super::Instance`]. Every C call goes through [`Instance3::call`], the one call point, which
//! reads the call's entry of [`super::call::v3`] (its name, the states it is legal in, how its
//! status is judged) exactly as the FMI 2.0 call point reads [`super::call`].
//!
//! How the master uses FMI 3.0 (FMI 3.0.2 §4): `fmi3InstantiateCoSimulation` with
//! `eventModeUsed = false` and `earlyReturnAllowed = false`, no intermediate variables and no
//! intermediate-update callback, as fmpy's `simulate_fmu` does by default. So Event Mode is never
//! entered: an `eventHandlingNeeded = true` from `fmi3DoStep` is logged and the step goes on (with
//! `eventModeUsed = false` the FMU handles its events inside the step). An FMU that returns early
//! all the same (`earlyReturn = true`, which it may not do unless allowed) is an error naming it.
//! `terminateSimulation = true` ends the run at the step's end (at `lastSuccessfulTime` after a
//! Discard); a Discard without it is a discarded step, which `harness simulate` redoes in halves
//! as for FMI 2.0. The experiment (`setup_experiment`) is kept and passed to
//! `fmi3EnterInitializationMode` (FMI 3.0 has no fmi3SetupExperiment).

use std::ffi::{CStr, CString};
use std::sync::Arc;

use anyhow::{Context, Result, anyhow, bail};
use fmi3_sys::loader::Fmi3Library;
use fmi3_sys::*;

use super::call::{self, Call, Judge, State, v3};
use super::instance::Fmu;
use super::logger::LoggerEnv;
use super::model_description::{ModelDescription, Value, VarType};
use super::slave::{Failure, FmiCallError, Slave, StepOutcome};

/// A recorded FMU state (`fmi3FMUState`) of an [`Instance3`].
pub struct Fmu3State(fmi3FMUState);

impl Default for Fmu3State {
    fn default() -> Self {
        Self(std::ptr::null_mut())
    }
}

/// An instance of an FMI 3.0 Co-Simulation FMU; terminated and freed on drop.
pub struct Instance3 {
    fmu: Arc<Fmu>,
    name: String,
    instance: fmi3Instance,
    state: State,
    time: f64,
    /// The experiment recorded by `setup_experiment`: tolerance, start, stop.
    experiment: (Option<f64>, f64, Option<f64>),
    // Must outlive `instance` (the FMU keeps a pointer to it): dropped after Drop::drop.
    env: Box<LoggerEnv>,
}

// SAFETY: an FMI 3.0 instance may be moved between threads as long as it is used by one thread at
// a time (`&mut self` on every call ensures that). The logger environment is Sync (a Mutex).
unsafe impl Send for Instance3 {}

/// A bool the FMU writes: read as a byte, so that no byte value can be an invalid Rust `bool`.
fn flag_ptr(b: &mut u8) -> *mut fmi3Boolean {
    (b as *mut u8).cast()
}

impl Instance3 {
    /// `fmi3InstantiateCoSimulation` with the description's instantiation token.
    pub fn new(fmu: Arc<Fmu>, name: &str, logging_on: bool) -> Result<Self> {
        let lib = match fmu.loaded()? {
            super::instance::Library::V3(lib) => lib,
            super::instance::Library::V2(_) => bail!(
                "{} is an FMI 2.0 FMU: instantiate it as an FMI 2.0 slave",
                fmu.source().display()
            ),
        };
        let md = fmu.model_description();
        let env = LoggerEnv::new(name);
        let c_name = CString::new(name).map_err(|_| anyhow!("instance name {name:?} contains a NUL byte"))?;
        let c_token =
            CString::new(md.guid.as_str()).map_err(|_| anyhow!("instantiationToken contains a NUL byte"))?;
        let resources = fmu.resource_dir().context("the FMU is not unpacked")?;
        let c_res = CString::new(resources).map_err(|_| anyhow!("resource path contains a NUL"))?;
        let env_ptr: fmi3InstanceEnvironment = (&*env as *const LoggerEnv).cast_mut().cast();
        // SAFETY: all strings are NUL-terminated and live across the call; no intermediate
        // variables (null, 0); `env` is boxed (a stable address) and kept in the instance until
        // after fmi3FreeInstance; the logger is a plain extern "C" function that never unwinds.
        let instance = unsafe {
            (lib.instantiate_co_simulation)(
                c_name.as_ptr(),
                c_token.as_ptr(),
                c_res.as_ptr(),
                fmi3False,
                logging_on,
                fmi3False, // eventModeUsed
                fmi3False, // earlyReturnAllowed
                std::ptr::null(),
                0,
                env_ptr,
                LoggerEnv::fmi3_callback(),
                None,
            )
        };
        if instance.is_null() {
            let said = env
                .last_message()
                .map(|m| format!("; the FMU's last message: {m}"))
                .unwrap_or_default();
            bail!(
                "{} of \"{name}\" from {} failed (returned NULL; instantiationToken {}){said}",
                v3::INSTANTIATE_NAME,
                fmu.source().display(),
                md.guid
            );
        }
        Ok(Self {
            fmu,
            name: name.to_string(),
            instance,
            state: State::Instantiated,
            time: 0.0,
            experiment: (None, 0.0, None),
            env,
        })
    }

    /// The one call point (see the module doc and [`super::Instance`]'s, which it mirrors): a call
    /// illegal in the current state is refused without reaching the FMU; otherwise `f` makes the
    /// C call, which is traced, and its status is judged by `call.judge`.
    #[inline]
    fn call(
        &mut self,
        call: &Call,
        f: impl FnOnce(&Fmi3Library, fmi3Instance) -> fmi3Status,
    ) -> Result<fmi3Status, FmiCallError> {
        if !call.allows(self.state) {
            return Err(self.refused(call));
        }
        let status = f(self.fmu.library3(), self.instance);
        log::trace!(
            "{}(\"{}\") at t = {} s: {}",
            call.name,
            self.name,
            self.time,
            status_name(status)
        );
        match status {
            fmi3_sys::fmi3OK => Ok(status),
            fmi3_sys::fmi3Warning => {
                log::warn!(
                    "{} on \"{}\" at t = {} s returned fmi3Warning{}",
                    call.name,
                    self.name,
                    self.time,
                    self.env
                        .last_message()
                        .map(|m| format!(": {m}"))
                        .unwrap_or_default()
                );
                Ok(status)
            }
            _ => self.judge_bad(call, status),
        }
    }

    #[cold]
    fn judge_bad(&mut self, call: &Call, status: fmi3Status) -> Result<fmi3Status, FmiCallError> {
        if status == fmi3Fatal {
            self.state = State::Fatal;
            log::error!(
                "{} on \"{}\" returned fmi3Fatal: the instance accepts no further call",
                call.name,
                self.name
            );
            return Err(self.call_error(call.name, status));
        }
        match call.judge {
            Judge::Step if status == fmi3Discard => Ok(status),
            Judge::Lenient => Ok(status),
            Judge::Strict | Judge::Step => {
                self.state = State::Error;
                Err(self.call_error(call.name, status))
            }
        }
    }

    #[cold]
    fn refused(&self, call: &Call) -> FmiCallError {
        let why = if self.state == State::Fatal {
            "the instance returned fmi3Fatal earlier, after which the standard allows no call".to_string()
        } else {
            format!(
                "it is illegal in state {} (FMI 3.0.2 section 4.3.1, Co-Simulation state machine)",
                self.state.describe()
            )
        };
        self.refusal(call.name, why)
    }

    fn refusal(&self, function: &'static str, why: String) -> FmiCallError {
        FmiCallError {
            failure: Failure::Refused(why.into()),
            ..self.call_error(function, fmi3Error)
        }
    }

    fn call_error(&self, function: &'static str, status: fmi3Status) -> FmiCallError {
        FmiCallError {
            function,
            instance: self.name.clone(),
            time: self.time,
            failure: Failure::Returned(call::status3(status)),
            last_message: self.env.last_message(),
            fmu: self
                .fmu
                .source()
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        }
    }
}

/// Get `vrs` of a numeric type through `$f` into `Value`s.
macro_rules! get_num {
    ($self:ident, $call:expr, $f:ident, $t:ty, $vrs:ident, $out:ident, $wrap:expr) => {{
        let mut v: Vec<$t> = vec![<$t>::default(); $vrs.len()];
        // SAFETY: `v` has room for vrs.len() values of the function's type, what the FMU writes
        // for scalar variables.
        $self.call(&$call, |lib, c| unsafe {
            (lib.$f)(c, $vrs.as_ptr(), $vrs.len(), v.as_mut_ptr(), v.len())
        })?;
        $out.extend(v.into_iter().map($wrap));
    }};
}

/// Set one value of an integer type other than Int32 through `$f`, refused when out of range.
macro_rules! set_int {
    ($self:ident, $call:expr, $f:ident, $t:ty, $vr:ident, $i:expr) => {{
        let x = <$t>::try_from($i).map_err(|_| {
            $self.refusal(
                $call.name,
                format!("the value {} does not fit the variable's type", $i),
            )
        })?;
        // SAFETY: one value reference and one value, read by the FMU during the call only.
        $self.call(&$call, |lib, c| unsafe { (lib.$f)(c, &$vr, 1, &x, 1) })?;
        Ok(())
    }};
}

impl Slave for Instance3 {
    type State = Fmu3State;

    fn name(&self) -> &str {
        &self.name
    }

    fn model_description(&self) -> &ModelDescription {
        self.fmu.model_description()
    }

    fn time(&self) -> f64 {
        self.time
    }

    /// Records the experiment for `fmi3EnterInitializationMode` (legal where it is).
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiCallError> {
        if !v3::ENTER_INITIALIZATION_MODE.allows(self.state) {
            return Err(self.refused(&v3::ENTER_INITIALIZATION_MODE));
        }
        self.experiment = (tolerance, start, stop);
        self.time = start;
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Result<(), FmiCallError> {
        let (tolerance, start, stop) = self.experiment;
        self.time = start;
        // SAFETY: `c` is a live instance of this library (freed only in Drop).
        self.call(&v3::ENTER_INITIALIZATION_MODE, |lib, c| unsafe {
            (lib.enter_initialization_mode)(
                c,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        })?;
        self.state = State::InitializationMode;
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Result<(), FmiCallError> {
        // SAFETY: live instance.
        self.call(&v3::EXIT_INITIALIZATION_MODE, |lib, c| unsafe {
            (lib.exit_initialization_mode)(c)
        })?;
        // eventModeUsed = false: straight into Step Mode.
        self.state = State::StepComplete;
        Ok(())
    }

    #[inline]
    fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        // SAFETY: `out` has room for vrs.len() values, which is what the FMU writes.
        self.call(&v3::GET_FLOAT64, |lib, c| unsafe {
            (lib.get_float64)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        })?;
        Ok(())
    }

    #[inline]
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), values.len());
        // SAFETY: both slices have vrs.len() elements; the FMU only reads them during the call.
        self.call(&v3::SET_FLOAT64, |lib, c| unsafe {
            (lib.set_float64)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
        })?;
        Ok(())
    }

    fn get_integers(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        // SAFETY: as get_reals.
        self.call(&v3::GET_INT32, |lib, c| unsafe {
            (lib.get_int32)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        })?;
        Ok(())
    }

    fn set_integers(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), values.len());
        // SAFETY: as set_reals.
        self.call(&v3::SET_INT32, |lib, c| unsafe {
            (lib.set_int32)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
        })?;
        Ok(())
    }

    fn get_booleans(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        // Bytes, not bools: the FMU may write any byte.
        let mut v = vec![0u8; vrs.len()];
        // SAFETY: `v` has vrs.len() one-byte slots (fmi3Boolean is C's one-byte bool).
        self.call(&v3::GET_BOOLEAN, |lib, c| unsafe {
            (lib.get_boolean)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr().cast(), v.len())
        })?;
        for (o, b) in out.iter_mut().zip(v) {
            *o = b != 0;
        }
        Ok(())
    }

    fn set_booleans(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), values.len());
        // SAFETY: as set_reals; Rust's bool is C's bool.
        self.call(&v3::SET_BOOLEAN, |lib, c| unsafe {
            (lib.set_boolean)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
        })?;
        Ok(())
    }

    fn get_strings(&mut self, vrs: &[u32], out: &mut [String]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        let mut ptrs: Vec<fmi3String> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: `ptrs` has room for vrs.len() pointers, which is what the FMU writes.
        self.call(&v3::GET_STRING, |lib, c| unsafe {
            (lib.get_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr(), ptrs.len())
        })?;
        for (o, p) in out.iter_mut().zip(ptrs) {
            o.clear();
            if !p.is_null() {
                // SAFETY: the FMU returned a NUL-terminated string, valid until its next call.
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
                    v3::SET_STRING.name,
                    format!("the string value {v:?} contains a NUL byte"),
                )
            })?);
        }
        let ptrs: Vec<fmi3String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: vrs.len() value references and as many NUL-terminated strings, which live
        // across the call.
        self.call(&v3::SET_STRING, |lib, c| unsafe {
            (lib.set_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr(), ptrs.len())
        })?;
        Ok(())
    }

    /// Every scalar type of FMI 3.0 (Clock refused: the master does not drive clocks).
    fn get_values(&mut self, ty: VarType, vrs: &[u32], out: &mut Vec<Value>) -> Result<(), FmiCallError> {
        out.clear();
        match ty {
            VarType::Real => get_num!(self, v3::GET_FLOAT64, get_float64, f64, vrs, out, Value::Real),
            VarType::Float32 => get_num!(self, v3::GET_FLOAT32, get_float32, f32, vrs, out, Value::Float32),
            VarType::Integer => get_num!(self, v3::GET_INT32, get_int32, i32, vrs, out, Value::Integer),
            VarType::Int8 => get_num!(self, v3::GET_INT8, get_int8, i8, vrs, out, |x| Value::Int(
                x.into()
            )),
            VarType::UInt8 => get_num!(self, v3::GET_UINT8, get_uint8, u8, vrs, out, |x| Value::Int(
                x.into()
            )),
            VarType::Int16 => get_num!(self, v3::GET_INT16, get_int16, i16, vrs, out, |x| Value::Int(
                x.into()
            )),
            VarType::UInt16 => {
                get_num!(self, v3::GET_UINT16, get_uint16, u16, vrs, out, |x| Value::Int(
                    x.into()
                ))
            }
            VarType::UInt32 => {
                get_num!(self, v3::GET_UINT32, get_uint32, u32, vrs, out, |x| Value::Int(
                    x.into()
                ))
            }
            VarType::Int64 => get_num!(self, v3::GET_INT64, get_int64, i64, vrs, out, |x| Value::Int(
                x.into()
            )),
            VarType::UInt64 => {
                get_num!(self, v3::GET_UINT64, get_uint64, u64, vrs, out, |x| Value::Int(
                    x.into()
                ))
            }
            VarType::Boolean => {
                let mut v = vec![false; vrs.len()];
                self.get_booleans(vrs, &mut v)?;
                out.extend(v.into_iter().map(Value::Boolean));
            }
            VarType::String => {
                let mut v = vec![String::new(); vrs.len()];
                self.get_strings(vrs, &mut v)?;
                out.extend(v.into_iter().map(Value::String));
            }
            VarType::Binary => {
                let mut sizes = vec![0usize; vrs.len()];
                let mut ptrs: Vec<fmi3Binary> = vec![std::ptr::null(); vrs.len()];
                // SAFETY: `sizes` and `ptrs` have room for vrs.len() entries, what the FMU writes.
                self.call(&v3::GET_BINARY, |lib, c| unsafe {
                    (lib.get_binary)(
                        c,
                        vrs.as_ptr(),
                        vrs.len(),
                        sizes.as_mut_ptr(),
                        ptrs.as_mut_ptr(),
                        ptrs.len(),
                    )
                })?;
                for (p, n) in ptrs.into_iter().zip(sizes) {
                    out.push(Value::Binary(if p.is_null() || n == 0 {
                        Vec::new()
                    } else {
                        // SAFETY: the FMU returned `n` bytes at `p`, valid until its next call;
                        // they are copied out here.
                        unsafe { std::slice::from_raw_parts(p, n) }.to_vec()
                    }));
                }
            }
            VarType::Enumeration | VarType::Clock => return Err(self.unsupported_type(ty)),
        }
        Ok(())
    }

    fn set_value(&mut self, ty: VarType, vr: u32, value: &Value) -> Result<(), FmiCallError> {
        match (ty, value) {
            (VarType::Real, Value::Real(v)) => self.set_reals(&[vr], &[*v]),
            (VarType::Integer, Value::Integer(v)) => self.set_integers(&[vr], &[*v]),
            (VarType::Boolean, Value::Boolean(v)) => self.set_booleans(&[vr], &[*v]),
            (VarType::String, Value::String(v)) => self.set_strings(&[vr], &[v.as_str()]),
            (VarType::Float32, Value::Float32(x)) => {
                // SAFETY: one value reference and one value, read during the call only.
                self.call(&v3::SET_FLOAT32, |lib, c| unsafe {
                    (lib.set_float32)(c, &vr, 1, x, 1)
                })?;
                Ok(())
            }
            (VarType::Int8, Value::Int(i)) => set_int!(self, v3::SET_INT8, set_int8, i8, vr, *i),
            (VarType::UInt8, Value::Int(i)) => set_int!(self, v3::SET_UINT8, set_uint8, u8, vr, *i),
            (VarType::Int16, Value::Int(i)) => set_int!(self, v3::SET_INT16, set_int16, i16, vr, *i),
            (VarType::UInt16, Value::Int(i)) => set_int!(self, v3::SET_UINT16, set_uint16, u16, vr, *i),
            (VarType::UInt32, Value::Int(i)) => set_int!(self, v3::SET_UINT32, set_uint32, u32, vr, *i),
            (VarType::Int64, Value::Int(i)) => set_int!(self, v3::SET_INT64, set_int64, i64, vr, *i),
            (VarType::UInt64, Value::Int(i)) => set_int!(self, v3::SET_UINT64, set_uint64, u64, vr, *i),
            (VarType::Binary, Value::Binary(b)) => {
                let size = b.len();
                let p = b.as_ptr();
                // SAFETY: one value reference, one size and one pointer to `size` bytes, which
                // live across the call (the FMU copies what it keeps).
                self.call(&v3::SET_BINARY, |lib, c| unsafe {
                    (lib.set_binary)(c, &vr, 1, &size, &p, 1)
                })?;
                Ok(())
            }
            _ => Err(self.unsupported_type(ty)),
        }
    }

    /// `fmi3DoStep(t, h)`, its outputs read as the module doc says.
    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome, FmiCallError> {
        self.time = t;
        let (mut event, mut terminate, mut early) = (0u8, 0u8, 0u8);
        let mut last: fmi3Float64 = t;
        // SAFETY: live instance; the four out pointers are locals (the booleans as bytes).
        let s = self.call(&v3::DO_STEP, |lib, c| unsafe {
            (lib.do_step)(
                c,
                t,
                h,
                fmi3True,
                flag_ptr(&mut event),
                flag_ptr(&mut terminate),
                flag_ptr(&mut early),
                &mut last,
            )
        })?;
        let last_successful = last.is_finite().then_some(last);
        if s == fmi3Discard {
            self.state = State::StepFailed;
            self.time = last_successful.unwrap_or(t);
            let message = self.env.last_message();
            return Ok(if terminate != 0 {
                StepOutcome::Terminated {
                    at: self.time,
                    message,
                }
            } else {
                StepOutcome::Discarded {
                    last_successful,
                    message,
                }
            });
        }
        if early != 0 {
            self.state = State::Error;
            return Err(FmiCallError {
                failure: Failure::Rejected(
                    format!(
                        "the FMU returned early (earlyReturn = true, lastSuccessfulTime = {last}) although \
                         the harness instantiated it with earlyReturnAllowed = false"
                    )
                    .into(),
                ),
                ..self.call_error(v3::DO_STEP.name, s)
            });
        }
        if event != 0 {
            log::debug!(
                "fmi3DoStep({t}, {h}) on \"{}\": eventHandlingNeeded = true, ignored (instantiated with \
                 eventModeUsed = false: the FMU handles its events within the step)",
                self.name
            );
        }
        self.time = t + h;
        if terminate != 0 {
            self.state = State::StepFailed;
            return Ok(StepOutcome::Terminated {
                at: self.time,
                message: self.env.last_message(),
            });
        }
        Ok(StepOutcome::Done)
    }

    /// FMI 3.0 has no asynchronous step: always refused.
    fn cancel_step(&mut self) -> Result<(), FmiCallError> {
        Err(self.refusal(
            "fmi2CancelStep",
            "FMI 3.0 has no asynchronous step and no fmi3CancelStep".to_string(),
        ))
    }

    fn discard_error(&self) -> FmiCallError {
        self.call_error(v3::DO_STEP.name, fmi3Discard)
    }

    fn get_state(&mut self, state: &mut Fmu3State) -> Result<(), FmiCallError> {
        // SAFETY: live instance; `state.0` is null or a state this instance returned earlier.
        self.call(&v3::GET_FMU_STATE, |lib, c| unsafe {
            (lib.get_fmu_state)(c, &mut state.0)
        })?;
        Ok(())
    }

    fn set_state(&mut self, state: &Fmu3State, time: f64) -> Result<(), FmiCallError> {
        // SAFETY: live instance; the state was recorded by fmi3GetFMUState of this instance.
        self.call(&v3::SET_FMU_STATE, |lib, c| unsafe {
            (lib.set_fmu_state)(c, state.0)
        })?;
        self.state = State::StepComplete;
        self.time = time;
        Ok(())
    }

    fn free_state(&mut self, mut state: Fmu3State) -> Result<(), FmiCallError> {
        if state.0.is_null() {
            return Ok(());
        }
        // SAFETY: live instance; the state came from its fmi3GetFMUState and is freed once.
        let s = self.call(&v3::FREE_FMU_STATE, |lib, c| unsafe {
            (lib.free_fmu_state)(c, &mut state.0)
        })?;
        if s > fmi3Warning {
            return Err(self.call_error(v3::FREE_FMU_STATE.name, s));
        }
        Ok(())
    }

    fn serialize_state(&mut self, state: &Fmu3State) -> Result<Vec<u8>, FmiCallError> {
        let mut size = 0usize;
        // SAFETY: live instance, a state of it, and a local out pointer.
        self.call(&v3::SERIALIZED_FMU_STATE_SIZE, |lib, c| unsafe {
            (lib.serialized_fmu_state_size)(c, state.0, &mut size)
        })?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` has the `size` bytes the FMU asked for.
        self.call(&v3::SERIALIZE_FMU_STATE, |lib, c| unsafe {
            (lib.serialize_fmu_state)(c, state.0, bytes.as_mut_ptr(), size)
        })?;
        Ok(bytes)
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<Fmu3State, FmiCallError> {
        let mut state = Fmu3State::default();
        // SAFETY: `bytes` is valid for its length during the call; the out pointer is a local.
        self.call(&v3::DESERIALIZE_FMU_STATE, |lib, c| unsafe {
            (lib.deserialize_fmu_state)(c, bytes.as_ptr(), bytes.len(), &mut state.0)
        })?;
        Ok(state)
    }

    fn terminate(&mut self) -> Result<(), FmiCallError> {
        // SAFETY: live instance.
        self.call(&v3::TERMINATE, |lib, c| unsafe { (lib.terminate)(c) })?;
        self.state = State::Terminated;
        Ok(())
    }

    fn reset(&mut self) -> Result<(), FmiCallError> {
        // SAFETY: live instance.
        self.call(&v3::RESET, |lib, c| unsafe { (lib.reset)(c) })?;
        self.state = State::Instantiated;
        self.time = 0.0;
        self.experiment = (None, 0.0, None);
        Ok(())
    }
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        if self.state == State::Fatal {
            log::error!(
                "instance \"{}\" reported fmi3Fatal: not freeing it (the standard forbids any call)",
                self.name
            );
            return;
        }
        if matches!(self.state, State::StepComplete | State::StepFailed) {
            // SAFETY: live instance; the call point lets it through only where it is legal.
            match self.call(&v3::TERMINATE_ON_DROP, |lib, c| unsafe { (lib.terminate)(c) }) {
                Ok(s) if s > fmi3Warning => {
                    log::warn!("fmi3Terminate on \"{}\" returned {}", self.name, status_name(s))
                }
                Ok(_) => {}
                Err(_) => return,
            }
        }
        let _ = self.call(&v3::FREE_INSTANCE, |lib, c| {
            // SAFETY: the instance came from this library's fmi3InstantiateCoSimulation and is
            // freed exactly once (the call point refuses it only after fmi3Fatal).
            unsafe { (lib.free_instance)(c) };
            fmi3OK
        });
    }
}
