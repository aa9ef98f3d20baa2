//! A loaded FMU ([`Fmu`]: unpacked archive + resolved library, shared by all its instances) and a
//! safe FMI 2.0 co-simulation [`Instance`] of it, the FMI 2.0 implementation of [`Slave`]. Every C
//! call goes through [`Instance::call`], the one call point: it refuses a call that is illegal in
//! the instance's state (and every call after fmi2Fatal) without reaching the FMU, traces the call,
//! and judges its status by the call's entry in [`super::call`]. The instance is terminated and
//! freed on drop.

use std::ffi::{CString, c_void};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use anyhow::{Context, Result, anyhow, bail};
use fmi2_sys::*;

use fmi2_sys::loader::Fmi2Library;
use fmi3_sys::loader::Fmi3Library;

use super::archive::{FmuArchive, UnpackedFmu};
use super::call::{self, Call, Judge, State};
use super::logger::LoggerEnv;
use super::model_description::{FmiVersion, ModelDescription};
use super::slave::{Failure, FmiCallError, Slave, StepOutcome};

/// An FMU unpacked once and loaded once; instantiate it as many times as needed (also from several
/// threads: each instance is used by one thread at a time).
///
/// Opening ([`Fmu::open`]) only reads `modelDescription.xml` from the archive (nothing is
/// unpacked); [`Fmu::load_library`], at the latest the first [`Instance::new`], unpacks the
/// archive and loads (`dlopen`) the shared library. The master checks everything that needs only the XML (scenario, connections,
/// algebraic loops) between the two, so that a bad input never runs an FMU's code.
/// The loaded C API of an FMU binary, of the version its description declares.
pub(crate) enum Library {
    V2(Fmi2Library),
    V3(Fmi3Library),
}

pub struct Fmu {
    // Field order matters: the library must be unloaded before its directory is removed.
    lib: OnceLock<Library>,
    /// Serialises the first load (OnceLock cannot run a fallible initialiser on stable Rust).
    loading: Mutex<()>,
    /// Filled by the first load; dropped (directory removed) after the library is unloaded.
    unpacked: OnceLock<UnpackedFmu>,
    archive: FmuArchive,
}

impl Fmu {
    /// Parse the model description (read from the archive, nothing unpacked); check that the
    /// binary for this platform is in the archive. Does not load it.
    pub fn open(path: &Path) -> Result<Arc<Self>> {
        if !path.exists() {
            bail!("FMU file {} does not exist", path.display());
        }
        let archive = FmuArchive::open(path)?;
        let unsupported = archive.model_description.unsupported();
        if !unsupported.is_empty() {
            bail!(
                "FMU {} (FMI {}) needs what the harness does not do: {}; refusing to load it",
                path.display(),
                archive.model_description.fmi_version,
                unsupported.join("; ")
            );
        }
        Ok(Arc::new(Self {
            lib: OnceLock::new(),
            loading: Mutex::new(()),
            unpacked: OnceLock::new(),
            archive,
        }))
    }

    /// [`Fmu::open`], then [`Fmu::load_library`].
    pub fn load(path: &Path) -> Result<Arc<Self>> {
        let fmu = Self::open(path)?;
        fmu.load_library()?;
        Ok(fmu)
    }

    /// Unpack the archive, load the shared library and resolve the FMI functions (once; later
    /// calls return it).
    pub fn load_library(&self) -> Result<()> {
        self.library_table().map(|_| ())
    }

    fn library_table(&self) -> Result<&Library> {
        if let Some(lib) = self.lib.get() {
            return Ok(lib);
        }
        let _guard = self.loading.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(lib) = self.lib.get() {
            return Ok(lib);
        }
        if self.archive.model_description.can_run_asynchronously {
            bail!(
                "FMU {} declares canRunAsynchronuously=\"true\": the harness steps synchronously and \
                 does not support asynchronous steps (fmi2Pending); refusing to load it",
                self.archive.source.display()
            );
        }
        let source = || format!("FMU {}", self.archive.source.display());
        let unpacked = match self.unpacked.get() {
            Some(u) => u,
            None => {
                // Its errors name the archive already.
                let dir = self.archive.unpack()?;
                let parts = FmuArchive {
                    source: self.archive.source.clone(),
                    model_description: self.archive.model_description.clone(),
                    library_entry: self.archive.library_entry.clone(),
                };
                self.unpacked.get_or_init(|| UnpackedFmu::from_parts(parts, dir))
            }
        };
        let lib = match self.archive.model_description.fmi_version {
            FmiVersion::V2 => Library::V2(Fmi2Library::load(&unpacked.library_path()).with_context(source)?),
            FmiVersion::V3 => Library::V3(Fmi3Library::load(&unpacked.library_path()).with_context(source)?),
        };
        Ok(self.lib.get_or_init(|| lib))
    }

    /// Whether the binary has been loaded: checks made before loading (a sweep's study file, a
    /// plan) can prove they loaded nothing.
    pub fn is_loaded(&self) -> bool {
        self.lib.get().is_some()
    }

    pub fn model_description(&self) -> &ModelDescription {
        &self.archive.model_description
    }

    pub fn source(&self) -> &Path {
        &self.archive.source
    }

    /// `file://` URI of the unpacked `resources` directory (after [`Fmu::load_library`]).
    pub(crate) fn resource_uri(&self) -> Option<String> {
        self.unpacked.get().map(UnpackedFmu::resource_uri)
    }

    /// The unpacked `resources` directory with a trailing separator (FMI 3.0's `resourcePath`).
    pub(crate) fn resource_dir(&self) -> Option<String> {
        self.unpacked.get().map(UnpackedFmu::resource_dir)
    }

    /// Where the unpacked shared library is (after [`Fmu::load_library`]), for tools that load
    /// it themselves (the tests that drive the C ABI the way a careless master would).
    pub fn library_path(&self) -> Option<PathBuf> {
        self.unpacked.get().map(UnpackedFmu::library_path)
    }

    /// The FMI version the description declares (and the binary is loaded as).
    pub fn fmi_version(&self) -> FmiVersion {
        self.archive.model_description.fmi_version
    }

    /// Load the library (see [`Fmu::load_library`]) and return it.
    pub(crate) fn loaded(&self) -> Result<&Library> {
        self.library_table()
    }

    /// The loaded FMI 2.0 C API; only instances call it (through [`Instance::call`]).
    #[inline]
    fn library(&self) -> &Fmi2Library {
        match self.lib.get() {
            Some(Library::V2(lib)) => lib,
            _ => unreachable!("an FMI 2.0 Instance exists only after its FMU's FMI 2.0 library was loaded"),
        }
    }

    /// The loaded FMI 3.0 C API; only FMI 3.0 instances call it (through their call point).
    #[inline]
    pub(crate) fn library3(&self) -> &Fmi3Library {
        match self.lib.get() {
            Some(Library::V3(lib)) => lib,
            _ => unreachable!("an FMI 3.0 instance exists only after its FMU's FMI 3.0 library was loaded"),
        }
    }
}

/// A recorded FMU state (`fmi2FMUstate`), owned by the instance that recorded it; free it with
/// [`Slave::free_state`].
pub struct FmuState(fmi2FMUstate);

impl Default for FmuState {
    fn default() -> Self {
        Self(std::ptr::null_mut())
    }
}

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

pub struct Instance {
    fmu: Arc<Fmu>,
    name: String,
    component: fmi2Component,
    state: State,
    time: f64,
    // Both must outlive `component` (the FMU keeps pointers to them): dropped after Drop::drop.
    _callbacks: Box<fmi2CallbackFunctions>,
    env: Box<LoggerEnv>,
}

// SAFETY: an FMI 2.0 instance may be moved between threads as long as it is used by one thread at
// a time (`&mut self` on every call ensures that). The logger environment is Sync (a Mutex).
unsafe impl Send for Instance {}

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
        Ok(Self {
            fmu,
            name: name.to_string(),
            component,
            state: State::Instantiated,
            time: 0.0,
            _callbacks: callbacks,
            env,
        })
    }

    /// The one call point: every FMI function the instance calls goes through here with its
    /// entry of [`super::call`]. A call illegal in the current state (every call after fmi2Fatal)
    /// is refused with an error naming the function and the state, and `f` is not run; otherwise
    /// `f` makes the C call, which is traced, and its status is judged by `call.judge`
    /// (see [`Judge`]). Returns the status for the caller to read what the judge let pass.
    #[inline]
    fn call(
        &mut self,
        call: &Call,
        f: impl FnOnce(&Fmi2Library, fmi2Component) -> fmi2Status,
    ) -> Result<fmi2Status, FmiCallError> {
        if !call.allows(self.state) {
            return Err(self.refused(call));
        }
        let status = f(self.fmu.library(), self.component);
        log::trace!(
            "{}(\"{}\") at t = {} s: {}",
            call.name,
            self.name,
            self.time,
            status_name(status)
        );
        match status {
            fmi2_sys::fmi2OK => Ok(status),
            fmi2_sys::fmi2Warning => {
                log::warn!(
                    "{} on \"{}\" at t = {} s returned fmi2Warning{}",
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

    /// The judge's verdict on a status other than OK and Warning.
    #[cold]
    fn judge_bad(&mut self, call: &Call, status: fmi2Status) -> Result<fmi2Status, FmiCallError> {
        if status == fmi2Fatal {
            self.state = State::Fatal;
            log::error!(
                "{} on \"{}\" returned fmi2Fatal: the instance accepts no further call",
                call.name,
                self.name
            );
            return Err(self.call_error(call.name, status));
        }
        match call.judge {
            Judge::Step if status == fmi2Discard || status == fmi2Pending => Ok(status),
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
            "the instance returned fmi2Fatal earlier, after which the standard allows no call".to_string()
        } else {
            format!(
                "it is illegal in state {} (FMI 2.0.1 section 4.2.4)",
                self.state.describe()
            )
        };
        FmiCallError {
            failure: Failure::Refused(why.into()),
            ..self.call_error(call.name, fmi2Error)
        }
    }

    /// The error for a failed call (see [`FmiCallError`]).
    fn call_error(&self, function: &'static str, status: fmi2Status) -> FmiCallError {
        FmiCallError {
            function,
            instance: self.name.clone(),
            time: self.time,
            failure: Failure::Returned(call::status(status)),
            last_message: self.env.last_message(),
            fmu: self
                .fmu
                .source()
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        }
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
        self.time = last_successful.unwrap_or(t);
        let message = self.env.last_message();
        Ok(if terminated {
            StepOutcome::Terminated {
                at: self.time,
                message,
            }
        } else {
            StepOutcome::Discarded {
                last_successful,
                message,
            }
        })
    }

    /// A NUL byte in a string value: refused before the call.
    fn bad_string(&self, call: &Call, value: &str) -> FmiCallError {
        FmiCallError {
            failure: Failure::Refused(format!("the string value {value:?} contains a NUL byte").into()),
            ..self.call_error(call.name, fmi2Error)
        }
    }
}

impl Slave for Instance {
    type State = FmuState;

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
        self.time = start;
        // SAFETY: `c` is a live instance of this library (freed only in Drop).
        self.call(&call::SETUP_EXPERIMENT, |lib, c| unsafe {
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

    fn enter_initialization_mode(&mut self) -> Result<(), FmiCallError> {
        // SAFETY: live instance.
        self.call(&call::ENTER_INITIALIZATION_MODE, |lib, c| unsafe {
            (lib.enter_initialization_mode)(c)
        })?;
        self.state = State::InitializationMode;
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Result<(), FmiCallError> {
        // SAFETY: live instance.
        self.call(&call::EXIT_INITIALIZATION_MODE, |lib, c| unsafe {
            (lib.exit_initialization_mode)(c)
        })?;
        self.state = State::StepComplete;
        Ok(())
    }

    #[inline]
    fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        // SAFETY: `out` has room for vrs.len() values, which is what the FMU writes.
        self.call(&call::GET_REAL, |lib, c| unsafe {
            (lib.get_real)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        })?;
        Ok(())
    }

    #[inline]
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), values.len());
        // SAFETY: both slices have vrs.len() elements; the FMU only reads them during the call.
        self.call(&call::SET_REAL, |lib, c| unsafe {
            (lib.set_real)(c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })?;
        Ok(())
    }

    fn get_integers(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        // SAFETY: as get_reals.
        self.call(&call::GET_INTEGER, |lib, c| unsafe {
            (lib.get_integer)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        })?;
        Ok(())
    }

    fn set_integers(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), values.len());
        // SAFETY: as set_reals.
        self.call(&call::SET_INTEGER, |lib, c| unsafe {
            (lib.set_integer)(c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })?;
        Ok(())
    }

    fn get_booleans(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        let mut v = vec![0 as fmi2Boolean; vrs.len()];
        // SAFETY: as get_reals.
        self.call(&call::GET_BOOLEAN, |lib, c| unsafe {
            (lib.get_boolean)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr())
        })?;
        for (o, b) in out.iter_mut().zip(v) {
            *o = b != fmi2False;
        }
        Ok(())
    }

    fn set_booleans(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), values.len());
        let v: Vec<fmi2Boolean> = values.iter().map(|&b| b as fmi2Boolean).collect();
        // SAFETY: as set_reals.
        self.call(&call::SET_BOOLEAN, |lib, c| unsafe {
            (lib.set_boolean)(c, vrs.as_ptr(), vrs.len(), v.as_ptr())
        })?;
        Ok(())
    }

    fn get_strings(&mut self, vrs: &[u32], out: &mut [String]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), out.len());
        let mut ptrs: Vec<fmi2String> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: `ptrs` has room for vrs.len() pointers, which is what the FMU writes.
        self.call(&call::GET_STRING, |lib, c| unsafe {
            (lib.get_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr())
        })?;
        for (o, p) in out.iter_mut().zip(ptrs) {
            o.clear();
            if !p.is_null() {
                // SAFETY: the FMU returned a NUL-terminated string, valid until its next call.
                o.push_str(&unsafe { std::ffi::CStr::from_ptr(p) }.to_string_lossy());
            }
        }
        Ok(())
    }

    fn set_strings(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmiCallError> {
        debug_assert_eq!(vrs.len(), values.len());
        let mut owned = Vec::with_capacity(values.len());
        for v in values {
            owned.push(CString::new(*v).map_err(|_| self.bad_string(&call::SET_STRING, v))?);
        }
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: vrs.len() value references and as many NUL-terminated strings, which live across
        // the call.
        self.call(&call::SET_STRING, |lib, c| unsafe {
            (lib.set_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr())
        })?;
        Ok(())
    }

    /// `fmi2DoStep(t, h)`; on success the instance's time becomes t + h. A Discard is judged as
    /// FMI 2.0.1 §4.2.3 reads it: with `fmi2GetBooleanStatus(fmi2Terminated) = true` the FMU ended
    /// the simulation ([`StepOutcome::Terminated`] at `fmi2LastSuccessfulTime`); otherwise the step
    /// is [`StepOutcome::Discarded`] and only outputs, statuses, fmi2SetFMUstate and fmi2Terminate
    /// may follow. fmi2Pending (an asynchronous step) is an error: the step is cancelled.
    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome, FmiCallError> {
        self.time = t;
        // SAFETY: live instance.
        let s = self.call(&call::DO_STEP, |lib, c| unsafe {
            (lib.do_step)(c, t, h, fmi2True)
        })?;
        match s {
            fmi2_sys::fmi2Discard => self.after_discard(t),
            fmi2_sys::fmi2Pending => Err(self.cancel_pending()),
            _ => {
                self.time = t + h;
                Ok(StepOutcome::Done)
            }
        }
    }

    fn cancel_step(&mut self) -> Result<(), FmiCallError> {
        // SAFETY: live instance (the call point lets this through only with a step in progress).
        self.call(&call::CANCEL_STEP, |lib, c| unsafe { (lib.cancel_step)(c) })?;
        // §4.2.4: after fmi2CancelStep only fmi2Reset and fmi2FreeInstance (and the getters) remain.
        self.state = State::Error;
        Ok(())
    }

    fn discard_error(&self) -> FmiCallError {
        self.call_error(call::DO_STEP.name, fmi2Discard)
    }

    fn get_state(&mut self, state: &mut FmuState) -> Result<(), FmiCallError> {
        // SAFETY: live instance; `state.0` is null or a state this instance returned earlier.
        self.call(&call::GET_FMU_STATE, |lib, c| unsafe {
            (lib.get_fmu_state)(c, &mut state.0)
        })?;
        Ok(())
    }

    /// `fmi2SetFMUstate`: back to a recorded state (also from stepFailed, §4.2.4).
    fn set_state(&mut self, state: &FmuState, time: f64) -> Result<(), FmiCallError> {
        // SAFETY: live instance; the state was recorded by fmi2GetFMUstate of this instance.
        self.call(&call::SET_FMU_STATE, |lib, c| unsafe {
            (lib.set_fmu_state)(c, state.0)
        })?;
        self.state = State::StepComplete;
        self.time = time;
        Ok(())
    }

    fn free_state(&mut self, mut state: FmuState) -> Result<(), FmiCallError> {
        if state.0.is_null() {
            return Ok(());
        }
        // SAFETY: live instance; the state came from its fmi2GetFMUstate and is freed once.
        let s = self.call(&call::FREE_FMU_STATE, |lib, c| unsafe {
            (lib.free_fmu_state)(c, &mut state.0)
        })?;
        if s > fmi2Warning {
            return Err(self.call_error(call::FREE_FMU_STATE.name, s));
        }
        Ok(())
    }

    fn serialize_state(&mut self, state: &FmuState) -> Result<Vec<u8>, FmiCallError> {
        let mut size = 0usize;
        // SAFETY: live instance, a state of it, and a local out pointer.
        self.call(&call::SERIALIZED_FMU_STATE_SIZE, |lib, c| unsafe {
            (lib.serialized_fmu_state_size)(c, state.0, &mut size)
        })?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` has the `size` bytes the FMU asked for.
        self.call(&call::SERIALIZE_FMU_STATE, |lib, c| unsafe {
            (lib.serialize_fmu_state)(c, state.0, bytes.as_mut_ptr().cast(), size)
        })?;
        Ok(bytes)
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<FmuState, FmiCallError> {
        let mut state = FmuState::default();
        // SAFETY: `bytes` is valid for its length during the call; the out pointer is a local.
        self.call(&call::DE_SERIALIZE_FMU_STATE, |lib, c| unsafe {
            (lib.de_serialize_fmu_state)(c, bytes.as_ptr().cast(), bytes.len(), &mut state.0)
        })?;
        Ok(state)
    }

    fn terminate(&mut self) -> Result<(), FmiCallError> {
        // SAFETY: live instance.
        self.call(&call::TERMINATE, |lib, c| unsafe { (lib.terminate)(c) })?;
        self.state = State::Terminated;
        Ok(())
    }

    fn reset(&mut self) -> Result<(), FmiCallError> {
        // SAFETY: live instance.
        self.call(&call::RESET, |lib, c| unsafe { (lib.reset)(c) })?;
        self.state = State::Instantiated;
        self.time = 0.0;
        Ok(())
    }
}

impl Instance {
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

impl Drop for Instance {
    fn drop(&mut self) {
        if self.state == State::Fatal {
            log::error!(
                "instance \"{}\" reported fmi2Fatal: not freeing it (the standard forbids any call)",
                self.name
            );
            return;
        }
        // fmi2Terminate is allowed after initialisation only (not in initialization mode).
        if matches!(self.state, State::StepComplete | State::StepFailed) {
            // SAFETY: live instance; the call point lets it through only where it is legal.
            match self.call(&call::TERMINATE_ON_DROP, |lib, c| unsafe { (lib.terminate)(c) }) {
                Ok(s) if s > fmi2Warning => {
                    log::warn!("fmi2Terminate on \"{}\" returned {}", self.name, status_name(s))
                }
                Ok(_) => {}
                // Fatal: the instance may not even be freed.
                Err(_) => return,
            }
        }
        // SAFETY: the component came from this library's fmi2Instantiate and is freed exactly once
        // (the call point refuses it only after fmi2Fatal, when it must not be freed).
        let _ = self.call(&call::FREE_INSTANCE, |lib, c| {
            // SAFETY: as above: a live instance of this library, freed here once.
            unsafe { (lib.free_instance)(c) };
            fmi2OK
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmu::slave::Status;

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
