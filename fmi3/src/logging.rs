//! Messages to the importer's logger: the FMI 3.0 callback (`fmi3LogMessageCallback`, not
//! variadic: the message is passed as text, with the instance name put in front since the
//! callback has no argument for it). Which messages are delivered is decided once, in
//! `fmi_model::logger`, as for the FMI 2.0 adapter.

use fmi_model::logger::Emit;
pub use fmi_model::logger::to_cstring;
use fmi3_sys::*;
use model_description::LogCategory;

/// The FMI 3.0 logger callback of one instance.
#[derive(Debug)]
pub struct Callback {
    callback: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
    instance_name: String,
}

// SAFETY: the instance environment is an opaque token of the importer that we only hand back to
// the importer's own logger; FMI 3.0 lets an instance be used from one thread at a time.
unsafe impl Send for Callback {}

/// Where an instance's messages go, and which OK-level categories are enabled.
pub type Logger = fmi_model::logger::Logger<Callback>;

/// A logger for `instance_name` that sends to the importer's `callback`.
pub fn logger(
    callback: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
    instance_name: &str,
    categories: &'static [LogCategory],
    logging_on: bool,
) -> Logger {
    let emitter = Callback {
        callback,
        environment,
        instance_name: instance_name.to_owned(),
    };
    Logger::new(emitter, categories, logging_on)
}

impl Emit for Callback {
    type Status = fmi3Status;
    const OK: fmi3Status = fmi3OK;
    const ERROR: fmi3Status = fmi3Error;

    fn instance_name(&self) -> &str {
        &self.instance_name
    }

    fn emit(&self, status: fmi3Status, category: &str, message: &str) {
        let Some(callback) = self.callback else { return };
        let category = to_cstring(category);
        let message = to_cstring(&format!("[{}] {message}", self.instance_name));
        // SAFETY: the importer gave us this callback at instantiation and promised it stays
        // valid for the instance's lifetime; both strings are live and NUL-terminated.
        unsafe { callback(self.environment, status, category.as_ptr(), message.as_ptr()) }
    }
}
