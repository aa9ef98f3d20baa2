//! The FMI 3.0 Co-Simulation implementation of [`Slave`]: [`Instance3`], beside the FMI 2.0
//! [`super::Instance`]: the FMI 3.0 [`Api`] of the generic slave ([`super::generic`], with the one
//! call point, which reads the call's entry of [`super::call::v3`] as it reads [`super::call`] for
//! FMI 2.0). Here are only the calls through the FMI 3.0 function table, each with its
//! `// SAFETY:` reason, and what only FMI 3.0 does: the experiment passed to
//! fmi3EnterInitializationMode, the step's outputs, the types FMI 2.0 does not have.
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

use std::ffi::{CString, c_char};
use std::sync::Arc;

use anyhow::{Context, Result, anyhow, bail};
use fmi3_sys::loader::Fmi3Library;
use fmi3_sys::*;

use super::call::{self, State, v3};
use super::generic::{Api, Calls, FmuStateOf, GenericInstance, Handle};
use super::loaded::{Fmu, Library};
use super::logger::LoggerEnv;
use super::model_description::{Value, VarType};
use super::slave::{Failure, FmiCallError, Slave, StepOutcome};

/// FMI 3.0, as the generic slave sees it.
pub enum V3 {}

/// An instance of an FMI 3.0 Co-Simulation FMU; terminated and freed on drop.
pub type Instance3 = GenericInstance<V3>;

/// A recorded FMU state (`fmi3FMUState`) of an [`Instance3`].
pub type Fmu3State = FmuStateOf<V3>;

/// The experiment recorded by `setup_experiment`: tolerance, start, stop (FMI 3.0 has no
/// fmi3SetupExperiment: it is passed to fmi3EnterInitializationMode).
type Experiment = (Option<f64>, f64, Option<f64>);

/// A bool the FMU writes: read as a byte, so that no byte value can be an invalid Rust `bool`.
fn flag_ptr(b: &mut u8) -> *mut fmi3Boolean {
    (b as *mut u8).cast()
}

impl Instance3 {
    /// `fmi3InstantiateCoSimulation` with the description's instantiation token.
    pub fn new(fmu: Arc<Fmu>, name: &str, logging_on: bool) -> Result<Self> {
        let lib = match fmu.library_table()? {
            Library::V3(lib) => lib,
            Library::V2(_) => bail!(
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
        Ok(Self::from_parts(fmu, name, instance, (None, 0.0, None), env))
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

/// An integer of any FMI 3.0 width as a [`Value`].
fn int<T: Into<i128>>(x: T) -> Value {
    Value::Int(x.into())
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

impl Api for V3 {
    type Lib = Fmi3Library;
    type Status = fmi3Status;
    /// Bytes, not bools: the FMU may write any byte (fmi3Boolean is C's one-byte bool).
    type Bool = u8;
    type Extra = Experiment;
    const OK: fmi3Status = fmi3OK;
    const WARNING: fmi3Status = fmi3Warning;
    const DISCARD: fmi3Status = fmi3Discard;
    const ERROR: fmi3Status = fmi3Error;
    const FATAL: fmi3Status = fmi3Fatal;
    const PENDING: Option<fmi3Status> = None;
    const FALSE: u8 = 0;
    const TRUE: u8 = 1;
    const PREFIX: &'static str = "fmi3";
    const STATE_MACHINE: &'static str = "FMI 3.0.2 section 4.3.1, Co-Simulation state machine";
    const CALLS: Calls = Calls {
        exit_initialization_mode: &v3::EXIT_INITIALIZATION_MODE,
        get_real: &v3::GET_FLOAT64,
        set_real: &v3::SET_FLOAT64,
        get_integer: &v3::GET_INT32,
        set_integer: &v3::SET_INT32,
        get_boolean: &v3::GET_BOOLEAN,
        set_boolean: &v3::SET_BOOLEAN,
        get_string: &v3::GET_STRING,
        set_string: &v3::SET_STRING,
        do_step: &v3::DO_STEP,
        get_fmu_state: &v3::GET_FMU_STATE,
        set_fmu_state: &v3::SET_FMU_STATE,
        free_fmu_state: &v3::FREE_FMU_STATE,
        serialized_fmu_state_size: &v3::SERIALIZED_FMU_STATE_SIZE,
        serialize_fmu_state: &v3::SERIALIZE_FMU_STATE,
        deserialize_fmu_state: &v3::DESERIALIZE_FMU_STATE,
        terminate: &v3::TERMINATE,
        terminate_on_drop: &v3::TERMINATE_ON_DROP,
        reset: &v3::RESET,
        free_instance: &v3::FREE_INSTANCE,
    };

    #[inline]
    fn library(fmu: &Fmu) -> &Fmi3Library {
        fmu.library3()
    }
    fn status(s: fmi3Status) -> super::slave::Status {
        call::status3(s)
    }
    fn status_name(s: fmi3Status) -> &'static str {
        status_name(s)
    }

    fn exit_initialization_mode(lib: &Fmi3Library, c: Handle) -> fmi3Status {
        // SAFETY: live instance (the call point's contract).
        unsafe { (lib.exit_initialization_mode)(c) }
    }
    fn get_real(lib: &Fmi3Library, c: Handle, vrs: &[u32], out: &mut [f64]) -> fmi3Status {
        // SAFETY: `out` has room for vrs.len() values, which is what the FMU writes.
        unsafe { (lib.get_float64)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
    }
    fn set_real(lib: &Fmi3Library, c: Handle, vrs: &[u32], values: &[f64]) -> fmi3Status {
        // SAFETY: both slices have vrs.len() elements; the FMU only reads them during the call.
        unsafe { (lib.set_float64)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
    }
    fn get_integer(lib: &Fmi3Library, c: Handle, vrs: &[u32], out: &mut [i32]) -> fmi3Status {
        // SAFETY: as get_real.
        unsafe { (lib.get_int32)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
    }
    fn set_integer(lib: &Fmi3Library, c: Handle, vrs: &[u32], values: &[i32]) -> fmi3Status {
        // SAFETY: as set_real.
        unsafe { (lib.set_int32)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
    }
    fn get_boolean(lib: &Fmi3Library, c: Handle, vrs: &[u32], out: &mut [u8]) -> fmi3Status {
        // SAFETY: `out` has vrs.len() one-byte slots (fmi3Boolean is C's one-byte bool), read back
        // as bytes, so any byte the FMU writes is valid.
        unsafe { (lib.get_boolean)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr().cast(), out.len()) }
    }
    fn set_boolean(lib: &Fmi3Library, c: Handle, vrs: &[u32], values: &[u8]) -> fmi3Status {
        // SAFETY: as set_real; every byte is 0 or 1, a valid C bool.
        unsafe { (lib.set_boolean)(c, vrs.as_ptr(), vrs.len(), values.as_ptr().cast(), values.len()) }
    }
    fn get_string(lib: &Fmi3Library, c: Handle, vrs: &[u32], out: &mut [*const c_char]) -> fmi3Status {
        // SAFETY: `out` has room for vrs.len() pointers, which is what the FMU writes.
        unsafe { (lib.get_string)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
    }
    fn set_string(lib: &Fmi3Library, c: Handle, vrs: &[u32], values: &[*const c_char]) -> fmi3Status {
        // SAFETY: vrs.len() value references and as many NUL-terminated strings, which live
        // across the call.
        unsafe { (lib.set_string)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
    }
    fn get_fmu_state(lib: &Fmi3Library, c: Handle, state: &mut Handle) -> fmi3Status {
        // SAFETY: live instance; `state` is null or a state this instance returned earlier.
        unsafe { (lib.get_fmu_state)(c, state) }
    }
    fn set_fmu_state(lib: &Fmi3Library, c: Handle, state: Handle) -> fmi3Status {
        // SAFETY: live instance; the state was recorded by fmi3GetFMUState of this instance.
        unsafe { (lib.set_fmu_state)(c, state) }
    }
    fn free_fmu_state(lib: &Fmi3Library, c: Handle, state: &mut Handle) -> fmi3Status {
        // SAFETY: live instance; the state came from its fmi3GetFMUState and is freed once.
        unsafe { (lib.free_fmu_state)(c, state) }
    }
    fn serialized_fmu_state_size(
        lib: &Fmi3Library,
        c: Handle,
        state: Handle,
        size: &mut usize,
    ) -> fmi3Status {
        // SAFETY: live instance, a state of it, and a local out pointer.
        unsafe { (lib.serialized_fmu_state_size)(c, state, size) }
    }
    fn serialize_fmu_state(lib: &Fmi3Library, c: Handle, state: Handle, bytes: &mut [u8]) -> fmi3Status {
        // SAFETY: `bytes` has the size the FMU asked for.
        unsafe { (lib.serialize_fmu_state)(c, state, bytes.as_mut_ptr(), bytes.len()) }
    }
    fn deserialize_fmu_state(lib: &Fmi3Library, c: Handle, bytes: &[u8], state: &mut Handle) -> fmi3Status {
        // SAFETY: `bytes` is valid for its length during the call; the out pointer is a local.
        unsafe { (lib.deserialize_fmu_state)(c, bytes.as_ptr(), bytes.len(), state) }
    }
    fn terminate(lib: &Fmi3Library, c: Handle) -> fmi3Status {
        // SAFETY: live instance; the call point lets it through only where it is legal.
        unsafe { (lib.terminate)(c) }
    }
    fn reset(lib: &Fmi3Library, c: Handle) -> fmi3Status {
        // SAFETY: live instance.
        unsafe { (lib.reset)(c) }
    }
    fn free_instance(lib: &Fmi3Library, c: Handle) {
        // SAFETY: the instance came from this library's fmi3InstantiateCoSimulation and is freed
        // exactly once (the call point refuses it only after fmi3Fatal).
        unsafe { (lib.free_instance)(c) }
    }

    /// Records the experiment for `fmi3EnterInitializationMode` (legal where it is).
    fn setup_experiment(
        s: &mut Instance3,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiCallError> {
        if !v3::ENTER_INITIALIZATION_MODE.allows(s.state) {
            return Err(s.refused(&v3::ENTER_INITIALIZATION_MODE));
        }
        s.extra = (tolerance, start, stop);
        s.time = start;
        Ok(())
    }

    fn enter_initialization_mode(s: &mut Instance3) -> Result<(), FmiCallError> {
        let (tolerance, start, stop) = s.extra;
        s.time = start;
        // SAFETY: `c` is a live instance of this library (freed only in Drop).
        s.call(&v3::ENTER_INITIALIZATION_MODE, |lib, c| unsafe {
            (lib.enter_initialization_mode)(
                c,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        })?;
        Ok(())
    }

    /// `fmi3DoStep(t, h)`, its outputs read as the module doc says.
    #[inline]
    fn do_step(s: &mut Instance3, t: f64, h: f64) -> Result<StepOutcome, FmiCallError> {
        let (mut event, mut terminate, mut early) = (0u8, 0u8, 0u8);
        let mut last: fmi3Float64 = t;
        // SAFETY: live instance; the four out pointers are locals (the booleans as bytes).
        let status = s.call(&v3::DO_STEP, |lib, c| unsafe {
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
        if status == fmi3Discard {
            return Ok(s.discarded(t, terminate != 0, last_successful));
        }
        if early != 0 {
            s.state = State::Error;
            return Err(FmiCallError {
                failure: Failure::Rejected(
                    format!(
                        "the FMU returned early (earlyReturn = true, lastSuccessfulTime = {last}) although \
                         the harness instantiated it with earlyReturnAllowed = false"
                    )
                    .into(),
                ),
                ..s.call_error(v3::DO_STEP.name, status)
            });
        }
        if event != 0 {
            log::debug!(
                "fmi3DoStep({t}, {h}) on \"{}\": eventHandlingNeeded = true, ignored (instantiated with \
                 eventModeUsed = false: the FMU handles its events within the step)",
                s.name
            );
        }
        s.time = t + h;
        if terminate != 0 {
            return Ok(s.terminated_at_end());
        }
        Ok(StepOutcome::Done)
    }

    /// FMI 3.0 has no asynchronous step: always refused.
    fn cancel_step(s: &mut Instance3) -> Result<(), FmiCallError> {
        Err(s.refusal(
            "fmi2CancelStep",
            "FMI 3.0 has no asynchronous step and no fmi3CancelStep".to_string(),
        ))
    }

    fn reset_extra(experiment: &mut Experiment) {
        *experiment = (None, 0.0, None);
    }

    /// Every scalar type of FMI 3.0 (Clock refused: the master does not drive clocks).
    fn get_values(
        s: &mut Instance3,
        ty: VarType,
        vrs: &[u32],
        out: &mut Vec<Value>,
    ) -> Result<(), FmiCallError> {
        out.clear();
        match ty {
            VarType::Real => get_num!(s, v3::GET_FLOAT64, get_float64, f64, vrs, out, Value::Real),
            VarType::Float32 => get_num!(s, v3::GET_FLOAT32, get_float32, f32, vrs, out, Value::Float32),
            VarType::Integer => get_num!(s, v3::GET_INT32, get_int32, i32, vrs, out, Value::Integer),
            VarType::Int8 => get_num!(s, v3::GET_INT8, get_int8, i8, vrs, out, int),
            VarType::UInt8 => get_num!(s, v3::GET_UINT8, get_uint8, u8, vrs, out, int),
            VarType::Int16 => get_num!(s, v3::GET_INT16, get_int16, i16, vrs, out, int),
            VarType::UInt16 => get_num!(s, v3::GET_UINT16, get_uint16, u16, vrs, out, int),
            VarType::UInt32 => get_num!(s, v3::GET_UINT32, get_uint32, u32, vrs, out, int),
            VarType::Int64 => get_num!(s, v3::GET_INT64, get_int64, i64, vrs, out, int),
            VarType::UInt64 => get_num!(s, v3::GET_UINT64, get_uint64, u64, vrs, out, int),
            VarType::Boolean => {
                let mut v = vec![false; vrs.len()];
                s.get_booleans(vrs, &mut v)?;
                out.extend(v.into_iter().map(Value::Boolean));
            }
            VarType::String => {
                let mut v = vec![String::new(); vrs.len()];
                s.get_strings(vrs, &mut v)?;
                out.extend(v.into_iter().map(Value::String));
            }
            VarType::Binary => {
                let mut sizes = vec![0usize; vrs.len()];
                let mut ptrs: Vec<fmi3Binary> = vec![std::ptr::null(); vrs.len()];
                // SAFETY: `sizes` and `ptrs` have room for vrs.len() entries, what the FMU writes.
                s.call(&v3::GET_BINARY, |lib, c| unsafe {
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
            VarType::Enumeration | VarType::Clock => return Err(s.unsupported_type(ty)),
        }
        Ok(())
    }

    fn set_value(s: &mut Instance3, ty: VarType, vr: u32, value: &Value) -> Result<(), FmiCallError> {
        match (ty, value) {
            (VarType::Real, Value::Real(v)) => s.set_reals(&[vr], &[*v]),
            (VarType::Integer, Value::Integer(v)) => s.set_integers(&[vr], &[*v]),
            (VarType::Boolean, Value::Boolean(v)) => s.set_booleans(&[vr], &[*v]),
            (VarType::String, Value::String(v)) => s.set_strings(&[vr], &[v.as_str()]),
            (VarType::Float32, Value::Float32(x)) => {
                // SAFETY: one value reference and one value, read during the call only.
                s.call(&v3::SET_FLOAT32, |lib, c| unsafe {
                    (lib.set_float32)(c, &vr, 1, x, 1)
                })?;
                Ok(())
            }
            (VarType::Int8, Value::Int(i)) => set_int!(s, v3::SET_INT8, set_int8, i8, vr, *i),
            (VarType::UInt8, Value::Int(i)) => set_int!(s, v3::SET_UINT8, set_uint8, u8, vr, *i),
            (VarType::Int16, Value::Int(i)) => set_int!(s, v3::SET_INT16, set_int16, i16, vr, *i),
            (VarType::UInt16, Value::Int(i)) => set_int!(s, v3::SET_UINT16, set_uint16, u16, vr, *i),
            (VarType::UInt32, Value::Int(i)) => set_int!(s, v3::SET_UINT32, set_uint32, u32, vr, *i),
            (VarType::Int64, Value::Int(i)) => set_int!(s, v3::SET_INT64, set_int64, i64, vr, *i),
            (VarType::UInt64, Value::Int(i)) => set_int!(s, v3::SET_UINT64, set_uint64, u64, vr, *i),
            (VarType::Binary, Value::Binary(b)) => {
                let size = b.len();
                let p = b.as_ptr();
                // SAFETY: one value reference, one size and one pointer to `size` bytes, which
                // live across the call (the FMU copies what it keeps).
                s.call(&v3::SET_BINARY, |lib, c| unsafe {
                    (lib.set_binary)(c, &vr, 1, &size, &p, 1)
                })?;
                Ok(())
            }
            _ => Err(s.unsupported_type(ty)),
        }
    }
}
