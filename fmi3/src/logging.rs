//! Messages to the importer's logger (`fmi3LogMessageCallback`, not variadic: the message is
//! passed as text). The design is the FMI 2.0 adapter's: messages with a status other than OK
//! are always delivered (an importer must never lose the reason of a failure); the OK-level
//! categories of the table (`logEvents`, `logAll`, …) are switched by `fmi3SetDebugLogging`.

use std::ffi::CString;

use fmi3_sys::*;
use model_description::LogCategory;

#[derive(Debug)]
pub struct Logger {
    callback: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
    instance_name: String,
    categories: &'static [LogCategory],
    enabled: Vec<bool>,
    all: bool,
}

// SAFETY: the instance environment is an opaque token of the importer that we only hand back to
// the importer's own logger; FMI 3.0 lets an instance be used from one thread at a time.
unsafe impl Send for Logger {}

impl Logger {
    pub fn new(
        callback: fmi3LogMessageCallback,
        environment: fmi3InstanceEnvironment,
        instance_name: &str,
        categories: &'static [LogCategory],
        logging_on: bool,
    ) -> Self {
        Self {
            callback,
            environment,
            instance_name: instance_name.to_owned(),
            categories,
            enabled: vec![logging_on; categories.len()],
            all: logging_on && categories.iter().any(|c| c.name == "logAll"),
        }
    }

    pub fn instance_name(&self) -> &str {
        &self.instance_name
    }

    /// `fmi3SetDebugLogging`: with no categories all follow `on`; else the named ones. Returns
    /// the names that are not categories of this FMU.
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
        self.all = self
            .categories
            .iter()
            .position(|c| c.name == "logAll")
            .is_some_and(|i| self.enabled[i]);
        unknown
    }

    pub fn logs_all(&self) -> bool {
        self.all
    }

    pub fn is_enabled(&self, category: &str) -> bool {
        self.all
            || self
                .categories
                .iter()
                .position(|c| c.name == category)
                .is_some_and(|i| self.enabled[i])
    }

    /// Delivers a message (an OK-status one only if its category is enabled). The instance
    /// name is put in front: FMI 3.0's callback has no argument for it.
    pub fn log(&self, status: fmi3Status, category: &str, message: &str) {
        if status == fmi3OK && !self.is_enabled(category) {
            return;
        }
        let Some(callback) = self.callback else { return };
        let category = to_cstring(category);
        let message = to_cstring(&format!("[{}] {message}", self.instance_name));
        // SAFETY: the importer gave us this callback at instantiation and promised it stays
        // valid for the instance's lifetime; both strings are live and NUL-terminated.
        unsafe { callback(self.environment, status, category.as_ptr(), message.as_ptr()) }
    }

    pub fn error(&self, message: &str) {
        self.log(fmi3Error, "logStatusError", message);
    }
}

/// A C string from any Rust string: interior NULs become spaces instead of failing.
pub fn to_cstring(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

/// The log category under which a message of this status is reported.
pub fn category_of(status: fmi3Status) -> &'static str {
    crate::instance::STATUS.log_category(status)
}
