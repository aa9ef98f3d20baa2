//! Support for the cross-crate tests: a real C-variadic FMI logger that records messages.
//!
//! `LogBook` is passed as the component environment; the harness's C logger shim
//! (`harness/src/fmu/logger_shim.c`, the workspace's one variadic logger) formats each message and
//! the book's sink appends it to the book behind that pointer.

use std::ffi::{CStr, c_char, c_int, c_void};
use std::sync::Mutex;

use fmi2_sys::*;
use harness::fmu::logger::{LoggerEnv, Sink};

pub mod fmi3_raw;
pub mod fmu_dir;
pub mod me;
pub mod raw;
pub mod rk4;
pub mod scenario_loop;
pub mod standard;
pub mod step_loop;
pub mod work_precision;

/// One message the FMU sent to the logger.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLine {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    pub message: String,
}

/// The messages of one component environment. `#[repr(C)]` with the sink first: the shim reads
/// that field (`harness::fmu::logger::Sink`).
#[repr(C)]
#[derive(Debug)]
pub struct LogBook {
    sink: Sink,
    lines: Mutex<Vec<LogLine>>,
}

impl Default for LogBook {
    fn default() -> Self {
        Self {
            sink: log_sink,
            lines: Mutex::default(),
        }
    }
}

impl LogBook {
    pub fn lines(&self) -> Vec<LogLine> {
        self.lines.lock().map(|l| l.clone()).unwrap_or_default()
    }
    /// Whether any message contains `needle`.
    pub fn contains(&self, needle: &str) -> bool {
        self.lines().iter().any(|l| l.message.contains(needle))
    }
    pub fn clear(&self) {
        if let Ok(mut l) = self.lines.lock() {
            l.clear();
        }
    }
    /// Callback functions whose environment is this book. The book must outlive the instance.
    pub fn callbacks(&self) -> fmi2CallbackFunctions {
        fmi2CallbackFunctions {
            logger: LoggerEnv::callback(),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: (self as *const LogBook).cast_mut().cast(),
        }
    }
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        return String::from("(null)");
    }
    // SAFETY: the C logger passes NUL-terminated strings (its own buffer or the FMU's strings).
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// Called by the logger shim with the formatted message.
///
/// # Safety
/// `env` must be NULL or point to a live `LogBook`; the strings must be NULL or NUL-terminated.
unsafe extern "C" fn log_sink(
    env: *const c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: the environment is the LogBook that `callbacks()` registered, alive for the test.
    let book = unsafe { &*(env as *const LogBook) };
    let line = LogLine {
        instance: text(instance),
        status,
        category: text(category),
        message: text(message),
    };
    if let Ok(mut lines) = book.lines.lock() {
        lines.push(line);
    }
}

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
