//! What an FMI adapter says and returns, whatever its version: the status a model's
//! [`Severity`] becomes, the log category of a status, how the model's [`Log`] is forwarded, and
//! the one wording of the messages every adapter logs when it refuses a call. `fmi2` and `fmi3`
//! each give their status constants once ([`StatusCodes`]); the state machine that a failure moves
//! stays in each adapter, since the states differ between the versions.

use model_description::{BaseType, ScalarVariable};

use crate::table::VrLookup;
use crate::{Log, Severity};

/// An FMI version's status values (`fmi2OK` … / `fmi3OK` …).
#[derive(Debug, Clone, Copy)]
pub struct StatusCodes<S> {
    pub ok: S,
    pub warning: S,
    pub discard: S,
    pub error: S,
    pub fatal: S,
}

impl<S: Copy + PartialEq> StatusCodes<S> {
    /// The status of a failed model call.
    pub fn of_severity(&self, severity: Severity) -> S {
        match severity {
            Severity::Discard => self.discard,
            Severity::Error => self.error,
            Severity::Fatal => self.fatal,
        }
    }

    /// The standard's log category of a message logged with `status` (FMI 3.0 §2.4.5 names
    /// them; the FMI 2.0 adapter declares the same ones).
    pub fn log_category(&self, status: S) -> &'static str {
        if status == self.warning {
            "logStatusWarning"
        } else if status == self.discard {
            "logStatusDiscard"
        } else if status == self.error {
            "logStatusError"
        } else if status == self.fatal {
            "logStatusFatal"
        } else {
            "logEvents"
        }
    }

    /// Forwards the model's messages to `emit(status, category, message)`; the result is
    /// Warning if any message was a warning, else OK.
    pub fn flush(&self, log: Log, mut emit: impl FnMut(S, &'static str, &str)) -> S {
        let mut status = self.ok;
        for entry in log.into_entries() {
            if entry.warning {
                status = self.warning;
                emit(self.warning, "logStatusWarning", &entry.message);
            } else {
                emit(self.ok, "logEvents", &entry.message);
            }
        }
        status
    }
}

/// `function` is not allowed in the instance's state (`state` as the version names it).
pub fn illegal_call_sequence(function: &str, state: &str) -> String {
    format!("{function}: illegal call sequence: not allowed in {state}")
}

/// A function of one interface called on an instance of the other.
pub fn wrong_interface(function: &str, called: &str, instantiated: &str) -> String {
    format!("{function}: a {called} function, but this instance was instantiated for {instantiated}")
}

/// A NULL array or pointer argument (`n` is its length).
pub fn null_argument(function: &str, what: &str, n: usize) -> String {
    format!("{function}: argument '{what}' is NULL while its length is {n}")
}

/// No variable of the wanted type at `vr`: names the variable of another type that has it, if
/// any (`type_name` spells a variable's type as the version does).
pub fn no_such_variable(
    lookup: &VrLookup,
    function: &str,
    vr: u32,
    wanted: &str,
    type_name: impl Fn(&ScalarVariable) -> String,
) -> String {
    let other = [
        BaseType::Real,
        BaseType::Integer,
        BaseType::Boolean,
        BaseType::String,
    ]
    .into_iter()
    .find_map(|b| lookup.find(vr, b));
    match other {
        Some(v) => {
            let kind = type_name(v);
            format!(
                "{function}: value reference {vr} is '{}', {} {kind} variable, not {wanted}",
                v.name,
                a_or_an(&kind)
            )
        }
        None => format!("{function}: no {wanted} variable has value reference {vr}"),
    }
}

/// The indefinite article of a type name: "an Int32", "a Float64".
pub fn a_or_an(word: &str) -> &'static str {
    match word.chars().next() {
        Some(c) if "AEIOUaeiou".contains(c) => "an",
        _ => "a",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CODES: StatusCodes<i32> = StatusCodes {
        ok: 0,
        warning: 1,
        discard: 2,
        error: 3,
        fatal: 4,
    };

    #[test]
    fn severities_and_categories_map_to_the_versions_codes() {
        assert_eq!(CODES.of_severity(Severity::Discard), 2);
        assert_eq!(CODES.of_severity(Severity::Error), 3);
        assert_eq!(CODES.of_severity(Severity::Fatal), 4);
        assert_eq!(CODES.log_category(1), "logStatusWarning");
        assert_eq!(CODES.log_category(4), "logStatusFatal");
        assert_eq!(CODES.log_category(0), "logEvents");
    }

    #[test]
    fn type_names_get_their_article() {
        assert_eq!(a_or_an("Int32"), "an");
        assert_eq!(a_or_an("Enumeration (Int64)"), "an");
        assert_eq!(a_or_an("Float64"), "a");
        assert_eq!(a_or_an("Real"), "a");
    }

    #[test]
    fn flush_forwards_every_entry_and_is_warning_if_one_was() {
        let mut log = Log::default();
        log.event("a");
        log.warning("b");
        let mut seen = Vec::new();
        let status = CODES.flush(log, |s, c, m| seen.push((s, c, m.to_string())));
        assert_eq!(status, 1);
        assert_eq!(
            seen,
            [
                (0, "logEvents", "a".to_string()),
                (1, "logStatusWarning", "b".to_string())
            ]
        );
        assert_eq!(CODES.flush(Log::default(), |_, _, _| unreachable!()), 0);
    }
}
