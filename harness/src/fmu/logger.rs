//! The logger passed to every FMU instance. The C shim (`logger_shim.c`) formats the variadic
//! message; [`sink`] routes the text to the `log` crate with the instance name and keeps the last
//! message of the instance, which error reports quote.
//!
//! A format with a `%n` conversion is never formatted (printf would write through a pointer the
//! FMU may not have passed): the shim passes its raw text through, after a note saying so.

use std::ffi::{CStr, c_char, c_int, c_void};
use std::sync::Mutex;

use fmi2_sys::{fmi2CallbackLogger, fmi2Status};

unsafe extern "C" {
    /// Defined in logger_shim.c. Its environment must point to a [`LoggerEnv`].
    fn harness_fmi2_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        format: *const c_char,
        ...
    );
}

/// What the C shim calls with the formatted text: `(env, instance, status, category, message)`.
/// Any component environment given to [`LoggerEnv::callback`]'s logger must be a `#[repr(C)]`
/// struct whose first field is such a sink (the shim reads it there); the tests' log book is one.
pub type Sink = unsafe extern "C" fn(*const c_void, *const c_char, c_int, *const c_char, *const c_char);

/// The component environment of one instance. `#[repr(C)]` with the sink first: the C shim reads
/// that field.
#[repr(C)]
pub struct LoggerEnv {
    sink: Sink,
    instance: String,
    last: Mutex<Option<String>>,
}

impl LoggerEnv {
    pub fn new(instance: &str) -> Box<Self> {
        Box::new(Self {
            sink,
            instance: instance.to_string(),
            last: Mutex::new(None),
        })
    }

    /// The last message the FMU logged, if any.
    pub fn last_message(&self) -> Option<String> {
        self.last.lock().map(|g| g.clone()).unwrap_or(None)
    }

    /// The callback to place in `fmi2CallbackFunctions::logger`.
    pub fn callback() -> fmi2CallbackLogger {
        Some(harness_fmi2_logger)
    }

    /// The FMI 3.0 logger (not variadic: the FMU formats the message itself).
    pub fn fmi3_callback() -> fmi3_sys::fmi3LogMessageCallback {
        Some(fmi3_sink)
    }

    fn record(&self, status: fmi2Status, category: &str, message: &str) {
        self.record_as(status, fmi2_sys::status_name(status), category, message)
    }

    /// FMI 2.0 and 3.0 number their statuses alike (OK 0 … Fatal 4); `name` is the version's spelling.
    fn record_as(&self, status: fmi2Status, name: &str, category: &str, message: &str) {
        let level = match status {
            fmi2_sys::fmi2OK | fmi2_sys::fmi2Pending => log::Level::Info,
            // A Discard is the FMU declining a request; the master decides what follows and says so.
            fmi2_sys::fmi2Warning | fmi2_sys::fmi2Discard => log::Level::Warn,
            _ => log::Level::Error,
        };
        log::log!(target: "fmu", level, "[{}] {name} ({category}): {message}", self.instance);
        if let Ok(mut g) = self.last.lock() {
            *g = Some(message.to_string());
        }
    }
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: the FMU passes NUL-terminated strings (FMI 2.0 §2.1.5); the shim's own buffer is
    // NUL-terminated by vsnprintf. Non-null checked above.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// Called by the C shim with the formatted text. Never unwinds into C.
unsafe extern "C" fn sink(
    env: *const c_void,
    _instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: `env` is the pointer the master passed as component environment, a Box<LoggerEnv>
        // that outlives the instance (it is dropped after fmi2FreeInstance).
        let Some(env) = (unsafe { env.cast::<LoggerEnv>().as_ref() }) else {
            return;
        };
        env.record(status, &text(category), &text(message));
    });
}

/// The FMI 3.0 log callback: the message is plain text. Never unwinds into C.
unsafe extern "C" fn fmi3_sink(
    env: fmi3_sys::fmi3InstanceEnvironment,
    status: fmi3_sys::fmi3Status,
    category: fmi3_sys::fmi3String,
    message: fmi3_sys::fmi3String,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: `env` is the instance environment the master passed to
        // fmi3InstantiateCoSimulation, a Box<LoggerEnv> that outlives the instance.
        let Some(env) = (unsafe { env.cast::<LoggerEnv>().cast_const().as_ref() }) else {
            return;
        };
        env.record_as(
            status,
            fmi3_sys::status_name(status),
            &text(category),
            &text(message),
        );
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn call(env: &LoggerEnv, format: &CStr) {
        let f = LoggerEnv::callback().unwrap();
        // SAFETY: the environment is a live LoggerEnv, the strings are NUL-terminated, and the
        // format has no conversion that reads an argument (`%%` only, or a `%n` format, which the
        // shim refuses to format: that refusal is what the tests check).
        unsafe {
            f(
                env as *const LoggerEnv as *mut c_void,
                c"inst".as_ptr(),
                fmi2_sys::fmi2Warning,
                c"logStatusWarning".as_ptr(),
                format.as_ptr(),
            )
        };
    }

    #[test]
    fn literal_text_passes_through_and_is_kept() {
        let env = LoggerEnv::new("inst");
        assert_eq!(env.last_message(), None);
        call(&env, c"step size 0.01 is not a multiple of Ts = 100%% off");
        assert_eq!(
            env.last_message().as_deref(),
            Some("step size 0.01 is not a multiple of Ts = 100% off")
        );
    }

    #[test]
    fn arguments_are_formatted_like_printf() {
        let env = LoggerEnv::new("inst");
        let f = LoggerEnv::callback().unwrap();
        // SAFETY: the format's conversions (%s, %d) match the arguments passed.
        unsafe {
            f(
                &*env as *const LoggerEnv as *mut c_void,
                c"inst".as_ptr(),
                fmi2_sys::fmi2OK,
                c"cat".as_ptr(),
                c"%s = %d".as_ptr(),
                c"answer".as_ptr(),
                42 as c_int,
            )
        };
        assert_eq!(env.last_message().as_deref(), Some("answer = 42"));
    }

    #[test]
    fn a_percent_n_format_is_passed_raw_never_formatted() {
        let env = LoggerEnv::new("inst");
        // No argument follows: a naive vsnprintf would write through a garbage pointer.
        for format in [c"%n", c"bad %hhn here", c"%5$ln", c"x = %d%n"] {
            call(&env, format);
            let got = env.last_message().unwrap();
            let raw = format.to_str().unwrap();
            assert!(
                got.ends_with(raw),
                "{got:?} should end with the raw format {raw:?}"
            );
            assert!(got.contains("did not format this message"), "{got}");
        }
        // `%%n` is a literal percent followed by `n`: formatted normally.
        call(&env, c"100%%n");
        assert_eq!(env.last_message().as_deref(), Some("100%n"));
        let long = format!("{}%n", "y".repeat(3000));
        call(&env, &std::ffi::CString::new(long.clone()).unwrap());
        assert!(
            env.last_message().unwrap().ends_with(&long),
            "long raw text kept whole"
        );
    }

    #[test]
    fn long_messages_are_not_truncated() {
        let env = LoggerEnv::new("inst");
        let long = "x".repeat(5000);
        let c = std::ffi::CString::new(long.clone()).unwrap();
        call(&env, &c);
        assert_eq!(env.last_message().unwrap(), long);
    }
}
