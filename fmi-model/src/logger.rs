//! Messages to the importer's logger, whatever the FMI version: which OK-level categories are
//! enabled (`fmi2SetDebugLogging` / `fmi3SetDebugLogging`), and that a message with any other
//! status is always delivered (an importer must never lose the reason of a failure). The C call
//! itself is the version's ([`Emit`], in `fmi2/src/logging.rs` and `fmi3/src/logging.rs`).

use std::ffi::CString;

use model_description::LogCategory;

/// A version's C logger callback: delivers one message (already filtered).
pub trait Emit {
    /// The version's status type.
    type Status: Copy + PartialEq;
    /// The version's OK (only OK-level messages are filtered by category).
    const OK: Self::Status;
    /// The version's Error (for [`Logger::error`]).
    const ERROR: Self::Status;
    /// Calls the importer's callback (nothing if the importer gave none).
    fn emit(&self, status: Self::Status, category: &str, message: &str);
    fn instance_name(&self) -> &str;
}

/// Where an instance's messages go, and which OK-level categories are enabled.
#[derive(Debug)]
pub struct Logger<E> {
    emitter: E,
    categories: &'static [LogCategory],
    enabled: Vec<bool>,
    /// Whether `logAll` is on, kept beside `enabled`: it is asked on every set call (tracing).
    all: bool,
}

impl<E: Emit> Logger<E> {
    pub fn new(emitter: E, categories: &'static [LogCategory], logging_on: bool) -> Self {
        Self {
            emitter,
            categories,
            enabled: vec![logging_on; categories.len()],
            all: logging_on && categories.iter().any(|c| c.name == "logAll"),
        }
    }

    pub fn instance_name(&self) -> &str {
        self.emitter.instance_name()
    }

    /// `fmiXSetDebugLogging`: with no categories, all of them follow `on`; otherwise the named
    /// ones. Returns the names that are not categories of this FMU.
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

    /// Delivers a message: an OK-status one only if its category is enabled.
    pub fn log(&self, status: E::Status, category: &str, message: &str) {
        if status == E::OK && !self.is_enabled(category) {
            return;
        }
        self.emitter.emit(status, category, message);
    }

    pub fn error(&self, message: &str) {
        self.log(E::ERROR, "logStatusError", message);
    }
}

/// A C string from any Rust string: interior NULs become spaces instead of failing.
pub fn to_cstring(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;

    use super::*;

    struct Recorder(RefCell<Vec<(i32, String)>>);
    impl Emit for Recorder {
        type Status = i32;
        const OK: i32 = 0;
        const ERROR: i32 = 3;
        fn emit(&self, status: i32, category: &str, _message: &str) {
            self.0.borrow_mut().push((status, category.to_string()));
        }
        fn instance_name(&self) -> &str {
            "r"
        }
    }

    const CATEGORIES: &[LogCategory] = &[
        LogCategory {
            name: "logEvents",
            description: "",
        },
        LogCategory {
            name: "logAll",
            description: "",
        },
    ];

    /// Seen to fail with the `status == E::OK` filter removed from `log`.
    #[test]
    fn ok_messages_follow_their_category_and_failures_always_pass() {
        let mut logger = Logger::new(Recorder(RefCell::default()), CATEGORIES, false);
        logger.log(0, "logEvents", "dropped");
        logger.error("kept");
        assert_eq!(
            logger.set_debug_logging(true, &["logEvents".into(), "nope".into()]),
            ["nope"]
        );
        assert!(!logger.logs_all());
        logger.log(0, "logEvents", "kept");
        logger.log(0, "logOther", "dropped");
        logger.set_debug_logging(true, &[]);
        assert!(logger.logs_all());
        logger.log(0, "logOther", "kept");
        let seen = logger.emitter.0.borrow();
        assert_eq!(
            *seen,
            [
                (3, "logStatusError".to_string()),
                (0, "logEvents".to_string()),
                (0, "logOther".to_string())
            ]
        );
    }
}
