//! Messages to the master's logger: the FMI 2.0 callback. The logger is C-variadic; we always
//! pass `"%s"` as the format and the message as its one argument, so a `%` in a message is never
//! interpreted. Which messages are delivered is decided once, in `fmi_model::logger`.

use std::ffi::CString;

use fmi_model::logger::Emit;
pub use fmi_model::logger::to_cstring;
use fmi2_sys::*;
use model_description::LogCategory;

/// The FMI 2.0 logger callback of one instance.
#[derive(Debug)]
pub struct Callback {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
}

// SAFETY: the component environment is an opaque token of the master that we only hand back to
// the master's own logger; FMI 2.0 lets an instance be used from any one thread at a time.
unsafe impl Send for Callback {}

/// Where an instance's messages go, and which OK-level categories are enabled.
pub type Logger = fmi_model::logger::Logger<Callback>;

/// A logger for `instance_name` that sends to the master's `callback`.
pub fn logger(
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: &str,
    categories: &'static [LogCategory],
    logging_on: bool,
) -> Logger {
    let emitter = Callback {
        callback,
        environment,
        instance_name: to_cstring(instance_name),
    };
    Logger::new(emitter, categories, logging_on)
}

impl Emit for Callback {
    type Status = fmi2Status;
    const OK: fmi2Status = fmi2OK;
    const ERROR: fmi2Status = fmi2Error;

    fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    fn emit(&self, status: fmi2Status, category: &str, message: &str) {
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
}
