//! The FMI 2.0 state machines as data: Co-Simulation (standard §4.2.4) and Model Exchange
//! (§3.2.3). The instance's state and, for every function, the set of states in which calling it
//! is legal. One instance lives in one of the two machines: a Co-Simulation instance is never in
//! event or continuous-time mode, a Model Exchange instance never in step complete or step failed,
//! so a function of both interfaces has one mask, the union of its two columns of states.

pub use fmi_model::instance::Interface;

/// State of one instance. `StepInProgress` and `StepCanceled` never occur: our `fmi2DoStep`
/// is synchronous, so `fmi2CancelStep` is always an illegal call.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum LifecycleState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
    /// Model Exchange only.
    EventMode,
    /// Model Exchange only.
    ContinuousTimeMode,
}

impl fmi_model::instance::States for LifecycleState {
    fn index(self) -> u16 {
        self as u16
    }

    fn name(self) -> &'static str {
        match self {
            Self::Instantiated => "instantiated",
            Self::InitializationMode => "initialization mode",
            Self::StepComplete => "step complete",
            Self::StepFailed => "step failed",
            Self::Terminated => "terminated",
            Self::Error => "error",
            Self::Fatal => "fatal",
            Self::EventMode => "event mode",
            Self::ContinuousTimeMode => "continuous-time mode",
        }
    }
}

/// A set of states in which a function may be called.
pub type StateMask = fmi_model::instance::StateMask<LifecycleState>;

use LifecycleState::*;

/// Which states each function is legal in (FMI 2.0.1: the Co-Simulation state table of §4.2.4
/// and the Model Exchange state table of §3.2.3). Functions of one interface only are refused on
/// an instance of the other before their mask is asked (`Instance::require`).
pub mod allowed {
    use super::*;
    use fmi_model::instance::{Function, ModelExchangeFunctions};
    use fmi_model::state_mask;

    const fn f(name: &'static str, mask: StateMask) -> Function<LifecycleState> {
        Function { name, mask }
    }

    /// Every state but fatal: reset, FMU-state functions. (fmi2FreeInstance is legal in every
    /// state, fatal included, so it has no mask.)
    pub const ANY_BUT_FATAL: StateMask = state_mask![
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ];
    pub const SET_DEBUG_LOGGING: StateMask = ANY_BUT_FATAL;
    pub const RESET: StateMask = ANY_BUT_FATAL;
    pub const FMU_STATE: StateMask = ANY_BUT_FATAL;
    pub const SETUP_EXPERIMENT: StateMask = state_mask![Instantiated];
    pub const ENTER_INITIALIZATION_MODE: StateMask = state_mask![Instantiated];
    pub const EXIT_INITIALIZATION_MODE: StateMask = state_mask![InitializationMode];
    pub const TERMINATE: StateMask = state_mask![StepComplete, StepFailed, EventMode, ContinuousTimeMode];
    pub const GET: StateMask = state_mask![
        InitializationMode,
        StepComplete,
        StepFailed,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ];
    /// `fmi2SetReal`: in continuous-time mode only for continuous inputs (checked per variable).
    pub const SET_REAL: StateMask = state_mask![
        Instantiated,
        InitializationMode,
        StepComplete,
        EventMode,
        ContinuousTimeMode,
    ];
    /// `fmi2SetInteger`, `fmi2SetBoolean`, `fmi2SetString`: not in continuous-time mode.
    pub const SET_NON_REAL: StateMask =
        state_mask![Instantiated, InitializationMode, StepComplete, EventMode];
    pub const GET_DIRECTIONAL_DERIVATIVE: StateMask = GET;

    // Co-Simulation only.
    pub const SET_REAL_INPUT_DERIVATIVES: StateMask =
        state_mask![Instantiated, InitializationMode, StepComplete];
    pub const GET_REAL_OUTPUT_DERIVATIVES: StateMask =
        state_mask![StepComplete, StepFailed, Terminated, Error];
    pub const DO_STEP: StateMask = state_mask![StepComplete];
    /// Only legal while an asynchronous step is in progress, which never happens here.
    pub const CANCEL_STEP: StateMask = state_mask![];
    pub const GET_STATUS: StateMask = state_mask![StepComplete, StepFailed, Terminated];

    // Model Exchange only.
    pub const ENTER_EVENT_MODE: StateMask = state_mask![EventMode, ContinuousTimeMode];
    pub const NEW_DISCRETE_STATES: StateMask = state_mask![EventMode];
    pub const ENTER_CONTINUOUS_TIME_MODE: StateMask = state_mask![EventMode];
    pub const COMPLETED_INTEGRATOR_STEP: StateMask = state_mask![ContinuousTimeMode];
    pub const SET_TIME: StateMask = state_mask![EventMode, ContinuousTimeMode];
    pub const SET_CONTINUOUS_STATES: StateMask = state_mask![ContinuousTimeMode];
    pub const GET_EVENT_INDICATORS: StateMask = state_mask![
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ];
    pub const GET_CONTINUOUS_STATES: StateMask = GET_EVENT_INDICATORS;
    pub const GET_DERIVATIVES: StateMask = state_mask![EventMode, ContinuousTimeMode, Terminated, Error];
    pub const GET_NOMINALS_OF_CONTINUOUS_STATES: StateMask =
        state_mask![Instantiated, EventMode, ContinuousTimeMode, Terminated, Error];

    /// The Model Exchange functions the version-neutral core implements: names and masks.
    pub const MODEL_EXCHANGE: ModelExchangeFunctions<LifecycleState> = ModelExchangeFunctions {
        set_time: f("fmi2SetTime", SET_TIME),
        set_continuous_states: f("fmi2SetContinuousStates", SET_CONTINUOUS_STATES),
        get_continuous_states: f("fmi2GetContinuousStates", GET_CONTINUOUS_STATES),
        get_derivatives: f("fmi2GetDerivatives", GET_DERIVATIVES),
        get_event_indicators: f("fmi2GetEventIndicators", GET_EVENT_INDICATORS),
        get_nominals: f(
            "fmi2GetNominalsOfContinuousStates",
            GET_NOMINALS_OF_CONTINUOUS_STATES,
        ),
        enter_event_mode: f("fmi2EnterEventMode", ENTER_EVENT_MODE),
        update_discrete_states: f("fmi2NewDiscreteStates", NEW_DISCRETE_STATES),
        enter_continuous_time_mode: f("fmi2EnterContinuousTimeMode", ENTER_CONTINUOUS_TIME_MODE),
        completed_integrator_step: f("fmi2CompletedIntegratorStep", COMPLETED_INTEGRATOR_STEP),
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_after_initialisation() {
        assert!(allowed::DO_STEP.allows(StepComplete));
        for s in [
            Instantiated,
            InitializationMode,
            StepFailed,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
            Fatal,
        ] {
            assert!(!allowed::DO_STEP.allows(s), "{s:?}");
        }
    }

    #[test]
    fn nothing_but_free_in_fatal() {
        for mask in [
            allowed::GET,
            allowed::SET_REAL,
            allowed::RESET,
            allowed::DO_STEP,
            allowed::FMU_STATE,
        ] {
            assert!(!mask.allows(Fatal));
        }
        assert!(!allowed::CANCEL_STEP.allows(StepComplete));
    }
}
