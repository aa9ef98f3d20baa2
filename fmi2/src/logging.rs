//! Messages to the master's logger. The logger is C-variadic; we always pass `"%s"` as the
//! format and the message as its one argument, so a `%` in a message is never interpreted.

use std::ffi::CString;

use fmi2_sys::*;
use model_description::LogCategory;

/// Where an instance's messages go, and which OK-level categories are enabled.
///
/// Messages with a status other than OK (warnings, discards, errors) are always delivered:
/// a master must never lose the reason for a failure. `fmi2SetDebugLogging` switches the
/// OK-level categories (`logEvents`, `logAll`, ...).
#[derive(Debug)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    categories: &'static [LogCategory],
    enabled: Vec<bool>,
    /// Whether `logAll` is on, kept beside `enabled`: it is asked on every set call (tracing).
    all: bool,
}

// SAFETY: the component environment is an opaque token of the master that we only hand back to
// the master's own logger; FMI 2.0 lets an instance be used from any one thread at a time.
unsafe impl Send for Logger {}

impl Logger {
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        categories: &'static [LogCategory],
        logging_on: bool,
    ) -> Self {
        Self {
            callback,
            environment,
            instance_name: to_cstring(instance_name),
            categories,
            enabled: vec![logging_on; categories.len()],
            all: logging_on && categories.iter().any(|c| c.name == "logAll"),
        }
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    /// `fmi2SetDebugLogging`: with no categories, all of them follow `on`; otherwise the named ones.
    /// Returns the names that are not categories of this FMU.
    pub fn set_debug_logging(&mut self, on: bool, names: &[String]) -> Vec<String> {
        let mut unknown = Vec::new();
        if names.is_empty() {
            self.enabled.iter_mut().for_each(|e| *e = on);
        }
        for name in names {
            match self.categories.iter().position(|c| c.name == name.as_str()) {
                Some(i) => self.enabled[i] = on,
                None => unknown.push(name.clone()),
            }
        }
        self.all = self.find("logAll").unwrap_or(false);
        unknown
    }

    fn find(&self, name: &str) -> Option<bool> {
        self.categories
            .iter()
            .position(|c| c.name == name)
            .map(|i| self.enabled[i])
    }

    /// Whether every message is wanted (`logAll`): cheap, asked on hot paths.
    pub fn logs_all(&self) -> bool {
        self.all
    }

    pub fn is_enabled(&self, category: &str) -> bool {
        self.all || self.find(category).unwrap_or(false)
    }

    /// Deliver a message. OK-status messages only if their category is enabled.
    pub fn log(&self, status: fmi2Status, category: &str, message: &str) {
        if status == fmi2OK && !self.is_enabled(category) {
            return;
        }
        let Some(callback) = self.callback else { return };
        let category = to_cstring(category);
        let message = to_cstring(message);
        // SAFETY: the master gave us this logger in fmi2Instantiate and promised it stays valid for
        // the instance's lifetime; every pointer passed is a live NUL-terminated string, and the
        // format "%s" consumes exactly the one string argument that follows it.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }

    pub fn error(&self, message: &str) {
        self.log(fmi2Error, "logStatusError", message);
    }
}

/// A C string from any Rust string: interior NULs become spaces instead of failing.
pub fn to_cstring(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

/// The log category under which a message of this status is reported.
pub fn category_of(status: fmi2Status) -> &'static str {
    crate::instance::STATUS.log_category(status)
}
