//! The FMI 2.0 calls the master makes, each described once: its name, the states of the
//! Co-Simulation state machine it is legal in (FMI 2.0.1 §4.2.4, the master's view of it), and how
//! its status is judged. [`crate::fmu::Instance::call`] is the one call point that reads these.
//! (The models: FMPy's `_call`, which names, traces and judges every C call in one place, and the
//! Reference-FMUs' per-function state masks.)

use fmi2_sys::*;

use super::slave::Status;

/// The state of one instance as the master tracks it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    /// fmi2DoStep returned fmi2Pending: only fmi2CancelStep and the status queries are legal.
    StepInProgress,
    /// After fmi2Discard from fmi2DoStep: outputs, statuses, fmi2SetFMUstate and fmi2Terminate are
    /// still allowed (§4.2.4, "stepFailed").
    StepFailed,
    Terminated,
    /// After fmi2Discard or fmi2Error from any other call (or a cancelled step): getters (for
    /// debugging), the FMU-state functions, fmi2Reset and fmi2FreeInstance remain.
    Error,
    /// After fmi2Fatal: nothing may be called any more, not even fmi2FreeInstance.
    Fatal,
}

impl State {
    /// Every state.
    #[cfg(test)]
    #[allow(dead_code)]
    pub(crate) const ALL: [State; 8] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    const fn bit(self) -> u16 {
        1 << self as u16
    }

    /// The state's name as the standard's state machine calls it.
    pub(crate) fn describe(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepInProgress => "stepInProgress",
            State::StepFailed => "stepFailed",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
        }
    }
}

/// How a call's status is judged at the call point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Judge {
    /// OK passes; Warning is logged and passes; Discard and Error are errors and move the instance
    /// to [`State::Error`]; Fatal is an error and moves it to [`State::Fatal`].
    Strict,
    /// fmi2DoStep: Discard and Pending are outcomes the caller reads (the state moves to
    /// stepFailed or stepInProgress); the rest as [`Judge::Strict`].
    Step,
    /// A status query (fmi2Get*Status) or a clean-up (fmi2FreeFMUstate, fmi2Terminate while
    /// dropping): any status but Fatal is only an answer, the state stays; the caller decides.
    Lenient,
}

/// One FMI function the master calls.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Call {
    pub(crate) name: &'static str,
    allowed: u16,
    pub(crate) judge: Judge,
}

impl Call {
    pub(crate) const fn new(name: &'static str, states: &[State], judge: Judge) -> Self {
        let mut allowed = 0;
        let mut i = 0;
        while i < states.len() {
            allowed |= states[i].bit();
            i += 1;
        }
        Self { name, allowed, judge }
    }

    #[inline]
    pub(crate) fn allows(&self, state: State) -> bool {
        self.allowed & state.bit() != 0
    }
}

use State::*;

/// Every state but fatal and stepInProgress (reset, FMU states, freeing, logging).
const SETTLED: &[State] = &[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
];
const GETTERS: &[State] = &[InitializationMode, StepComplete, StepFailed, Terminated, Error];
const SETTERS: &[State] = &[Instantiated, InitializationMode, StepComplete];
const STATUS: &[State] = &[StepComplete, StepInProgress, StepFailed, Terminated];

/// fmi2Instantiate has no instance yet, hence no state to check: only its name is shared.
pub(crate) const INSTANTIATE_NAME: &str = "fmi2Instantiate";
pub(crate) const SETUP_EXPERIMENT: Call = Call::new("fmi2SetupExperiment", &[Instantiated], Judge::Strict);
pub(crate) const ENTER_INITIALIZATION_MODE: Call =
    Call::new("fmi2EnterInitializationMode", &[Instantiated], Judge::Strict);
pub(crate) const EXIT_INITIALIZATION_MODE: Call =
    Call::new("fmi2ExitInitializationMode", &[InitializationMode], Judge::Strict);
pub(crate) const TERMINATE: Call = Call::new("fmi2Terminate", &[StepComplete, StepFailed], Judge::Strict);
/// fmi2Terminate while dropping an instance: a failure is only logged.
pub(crate) const TERMINATE_ON_DROP: Call =
    Call::new("fmi2Terminate", &[StepComplete, StepFailed], Judge::Lenient);
pub(crate) const RESET: Call = Call::new("fmi2Reset", SETTLED, Judge::Strict);
pub(crate) const FREE_INSTANCE: Call = Call::new("fmi2FreeInstance", SETTLED, Judge::Lenient);
pub(crate) const GET_REAL: Call = Call::new("fmi2GetReal", GETTERS, Judge::Strict);
pub(crate) const GET_INTEGER: Call = Call::new("fmi2GetInteger", GETTERS, Judge::Strict);
pub(crate) const GET_BOOLEAN: Call = Call::new("fmi2GetBoolean", GETTERS, Judge::Strict);
pub(crate) const GET_STRING: Call = Call::new("fmi2GetString", GETTERS, Judge::Strict);
pub(crate) const SET_REAL: Call = Call::new("fmi2SetReal", SETTERS, Judge::Strict);
pub(crate) const SET_INTEGER: Call = Call::new("fmi2SetInteger", SETTERS, Judge::Strict);
pub(crate) const SET_BOOLEAN: Call = Call::new("fmi2SetBoolean", SETTERS, Judge::Strict);
pub(crate) const SET_STRING: Call = Call::new("fmi2SetString", SETTERS, Judge::Strict);
pub(crate) const GET_FMU_STATE: Call = Call::new("fmi2GetFMUstate", SETTLED, Judge::Strict);
pub(crate) const SET_FMU_STATE: Call = Call::new("fmi2SetFMUstate", SETTLED, Judge::Strict);
pub(crate) const FREE_FMU_STATE: Call = Call::new("fmi2FreeFMUstate", SETTLED, Judge::Lenient);
pub(crate) const SERIALIZED_FMU_STATE_SIZE: Call =
    Call::new("fmi2SerializedFMUstateSize", SETTLED, Judge::Strict);
pub(crate) const SERIALIZE_FMU_STATE: Call = Call::new("fmi2SerializeFMUstate", SETTLED, Judge::Strict);
pub(crate) const DE_SERIALIZE_FMU_STATE: Call = Call::new("fmi2DeSerializeFMUstate", SETTLED, Judge::Strict);
pub(crate) const DO_STEP: Call = Call::new("fmi2DoStep", &[StepComplete], Judge::Step);
pub(crate) const CANCEL_STEP: Call = Call::new("fmi2CancelStep", &[StepInProgress], Judge::Strict);
pub(crate) const GET_REAL_STATUS: Call = Call::new("fmi2GetRealStatus", STATUS, Judge::Lenient);
pub(crate) const GET_BOOLEAN_STATUS: Call = Call::new("fmi2GetBooleanStatus", STATUS, Judge::Lenient);

/// The FMI 3.0 Co-Simulation calls the master makes, over the same states (FMI 3.0.2 §4.3.1, as
/// the master uses it: eventModeUsed = false, so Event Mode and Configuration Mode are never
/// entered; stepComplete is Step Mode; there is no asynchronous step, so stepInProgress never
/// occurs).
pub(crate) mod v3 {
    use super::State::{self, *};
    use super::{Call, Judge};

    const SETTLED: &[State] = super::SETTLED;
    const GETTERS: &[State] = super::GETTERS;
    /// fmi3Set*: in Instantiated (parameters and start values), Initialization Mode and Step Mode
    /// (inputs, tunable parameters).
    const SETTERS: &[State] = super::SETTERS;

    pub(crate) const INSTANTIATE_NAME: &str = "fmi3InstantiateCoSimulation";
    pub(crate) const ENTER_INITIALIZATION_MODE: Call =
        Call::new("fmi3EnterInitializationMode", &[Instantiated], Judge::Strict);
    pub(crate) const EXIT_INITIALIZATION_MODE: Call =
        Call::new("fmi3ExitInitializationMode", &[InitializationMode], Judge::Strict);
    pub(crate) const TERMINATE: Call = Call::new("fmi3Terminate", &[StepComplete, StepFailed], Judge::Strict);
    pub(crate) const TERMINATE_ON_DROP: Call =
        Call::new("fmi3Terminate", &[StepComplete, StepFailed], Judge::Lenient);
    pub(crate) const RESET: Call = Call::new("fmi3Reset", SETTLED, Judge::Strict);
    pub(crate) const FREE_INSTANCE: Call = Call::new("fmi3FreeInstance", SETTLED, Judge::Lenient);
    pub(crate) const DO_STEP: Call = Call::new("fmi3DoStep", &[StepComplete], Judge::Step);
    pub(crate) const GET_FMU_STATE: Call = Call::new("fmi3GetFMUState", SETTLED, Judge::Strict);
    pub(crate) const SET_FMU_STATE: Call = Call::new("fmi3SetFMUState", SETTLED, Judge::Strict);
    pub(crate) const FREE_FMU_STATE: Call = Call::new("fmi3FreeFMUState", SETTLED, Judge::Lenient);
    pub(crate) const SERIALIZED_FMU_STATE_SIZE: Call =
        Call::new("fmi3SerializedFMUStateSize", SETTLED, Judge::Strict);
    pub(crate) const SERIALIZE_FMU_STATE: Call = Call::new("fmi3SerializeFMUState", SETTLED, Judge::Strict);
    pub(crate) const DESERIALIZE_FMU_STATE: Call =
        Call::new("fmi3DeserializeFMUState", SETTLED, Judge::Strict);

    macro_rules! getset {
        ($($get:ident $set:ident $g:literal $s:literal;)*) => {
            $(
                pub(crate) const $get: Call = Call::new($g, GETTERS, Judge::Strict);
                pub(crate) const $set: Call = Call::new($s, SETTERS, Judge::Strict);
            )*
        };
    }
    getset! {
        GET_FLOAT32 SET_FLOAT32 "fmi3GetFloat32" "fmi3SetFloat32";
        GET_FLOAT64 SET_FLOAT64 "fmi3GetFloat64" "fmi3SetFloat64";
        GET_INT8 SET_INT8 "fmi3GetInt8" "fmi3SetInt8";
        GET_UINT8 SET_UINT8 "fmi3GetUInt8" "fmi3SetUInt8";
        GET_INT16 SET_INT16 "fmi3GetInt16" "fmi3SetInt16";
        GET_UINT16 SET_UINT16 "fmi3GetUInt16" "fmi3SetUInt16";
        GET_INT32 SET_INT32 "fmi3GetInt32" "fmi3SetInt32";
        GET_UINT32 SET_UINT32 "fmi3GetUInt32" "fmi3SetUInt32";
        GET_INT64 SET_INT64 "fmi3GetInt64" "fmi3SetInt64";
        GET_UINT64 SET_UINT64 "fmi3GetUInt64" "fmi3SetUInt64";
        GET_BOOLEAN SET_BOOLEAN "fmi3GetBoolean" "fmi3SetBoolean";
        GET_STRING SET_STRING "fmi3GetString" "fmi3SetString";
        GET_BINARY SET_BINARY "fmi3GetBinary" "fmi3SetBinary";
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        /// As the FMI 2.0 table: nothing after fmi3Fatal, fmi3DoStep only in Step Mode, the
        /// setters not after a discarded step (seen failing with StepFailed added to SETTERS).
        #[test]
        fn fatal_allows_nothing_and_do_step_only_in_step_mode() {
            for call in [
                ENTER_INITIALIZATION_MODE,
                EXIT_INITIALIZATION_MODE,
                TERMINATE,
                RESET,
                DO_STEP,
                GET_FLOAT64,
                SET_FLOAT64,
                GET_FMU_STATE,
                SET_FMU_STATE,
                FREE_INSTANCE,
            ] {
                assert!(!call.allows(Fatal), "{} allowed after fmi3Fatal", call.name);
            }
            let step: Vec<State> = State::ALL.into_iter().filter(|&s| DO_STEP.allows(s)).collect();
            assert_eq!(step, [StepComplete]);
            assert!(GET_FLOAT64.allows(StepFailed) && !SET_FLOAT64.allows(StepFailed));
            assert!(!SET_INT8.allows(Terminated) && GET_UINT64.allows(Terminated));
        }
    }
}

/// The version-neutral status of an fmi3Status (no Pending in FMI 3.0).
pub(crate) fn status3(s: fmi3_sys::fmi3Status) -> Status {
    match s {
        fmi3_sys::fmi3OK => Status::Ok,
        fmi3_sys::fmi3Warning => Status::Warning,
        fmi3_sys::fmi3Discard => Status::Discard,
        fmi3_sys::fmi3Error => Status::Error,
        fmi3_sys::fmi3Fatal => Status::Fatal,
        // An FMU that returns no status of the standard is broken: as bad as an error.
        _ => Status::Error,
    }
}

/// The version-neutral status of an fmi2Status.
pub(crate) fn status(s: fmi2Status) -> Status {
    match s {
        fmi2_sys::fmi2OK => Status::Ok,
        fmi2_sys::fmi2Warning => Status::Warning,
        fmi2_sys::fmi2Discard => Status::Discard,
        fmi2_sys::fmi2Error => Status::Error,
        fmi2_sys::fmi2Fatal => Status::Fatal,
        fmi2_sys::fmi2Pending => Status::Pending,
        // An FMU that returns no status of the standard is broken: as bad as an error.
        _ => Status::Error,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [State; 8] = State::ALL;

    /// Nothing is legal after fmi2Fatal, and fmi2DoStep only in stepComplete (checked against the
    /// table by breaking it: with `Fatal` added to SETTLED this test failed).
    #[test]
    fn fatal_allows_nothing_and_do_step_only_step_complete() {
        let table = [
            SETUP_EXPERIMENT,
            ENTER_INITIALIZATION_MODE,
            EXIT_INITIALIZATION_MODE,
            TERMINATE,
            TERMINATE_ON_DROP,
            RESET,
            FREE_INSTANCE,
            GET_REAL,
            GET_INTEGER,
            GET_BOOLEAN,
            GET_STRING,
            SET_REAL,
            SET_INTEGER,
            SET_BOOLEAN,
            SET_STRING,
            GET_FMU_STATE,
            SET_FMU_STATE,
            FREE_FMU_STATE,
            SERIALIZED_FMU_STATE_SIZE,
            SERIALIZE_FMU_STATE,
            DE_SERIALIZE_FMU_STATE,
            DO_STEP,
            CANCEL_STEP,
            GET_REAL_STATUS,
            GET_BOOLEAN_STATUS,
        ];
        for call in table {
            assert!(!call.allows(Fatal), "{} allowed after fmi2Fatal", call.name);
        }
        let step_states: Vec<State> = ALL.into_iter().filter(|&s| DO_STEP.allows(s)).collect();
        assert_eq!(step_states, [StepComplete]);
        let cancel: Vec<State> = ALL.into_iter().filter(|&s| CANCEL_STEP.allows(s)).collect();
        assert_eq!(cancel, [StepInProgress]);
        assert!(GET_REAL.allows(StepFailed) && !SET_REAL.allows(StepFailed));
    }
}
