//! The FMI 3.0 state machine as data (FMI 3.0.2 §3.2 for Model Exchange, §4.2 for
//! Co-Simulation): the instance's state and, for every function, the set of states in which
//! calling it is legal. Scheduled Execution is not offered (its instantiation is refused), so
//! Clock Activation Mode never occurs; nor do Configuration and Reconfiguration Mode, which need
//! structural parameters that no table here declares (`fmi3EnterConfigurationMode` is refused
//! with that reason).

pub use fmi_model::instance::Interface;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum State {
    Instantiated,
    /// Never entered here: no structural parameters (the state exists so the table is complete).
    ConfigurationMode,
    InitializationMode,
    /// Co-Simulation.
    StepMode,
    /// Model Exchange (and Co-Simulation with eventModeUsed, which this FMU refuses).
    EventMode,
    /// Model Exchange.
    ContinuousTimeMode,
    Terminated,
    Error,
    Fatal,
}

impl fmi_model::instance::States for State {
    fn index(self) -> u16 {
        self as u16
    }

    fn name(self) -> &'static str {
        match self {
            Self::Instantiated => "Instantiated",
            Self::ConfigurationMode => "Configuration Mode",
            Self::InitializationMode => "Initialization Mode",
            Self::StepMode => "Step Mode",
            Self::EventMode => "Event Mode",
            Self::ContinuousTimeMode => "Continuous-Time Mode",
            Self::Terminated => "Terminated",
            Self::Error => "Error",
            Self::Fatal => "Fatal",
        }
    }
}

/// A set of states in which a function may be called.
pub type StateMask = fmi_model::instance::StateMask<State>;

use State::*;

/// Which states each function is legal in. Functions of one interface only are refused on an
/// instance of the other before their mask is asked.
pub mod allowed {
    use super::*;
    use fmi_model::instance::{Function, ModelExchangeFunctions};
    use fmi_model::state_mask;

    const fn f(name: &'static str, mask: StateMask) -> Function<State> {
        Function { name, mask }
    }

    /// Every state but Fatal (fmi3FreeInstance is legal in every state and has no mask).
    pub const ANY_BUT_FATAL: StateMask = state_mask![
        Instantiated,
        ConfigurationMode,
        InitializationMode,
        StepMode,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ];
    pub const SET_DEBUG_LOGGING: StateMask = ANY_BUT_FATAL;
    pub const RESET: StateMask = ANY_BUT_FATAL;
    /// fmi3GetFMUState … fmi3DeserializeFMUState.
    pub const FMU_STATE: StateMask = state_mask![
        Instantiated,
        InitializationMode,
        StepMode,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ];
    pub const ENTER_CONFIGURATION_MODE: StateMask = state_mask![Instantiated, StepMode, EventMode];
    pub const EXIT_CONFIGURATION_MODE: StateMask = state_mask![ConfigurationMode];
    pub const ENTER_INITIALIZATION_MODE: StateMask = state_mask![Instantiated];
    pub const EXIT_INITIALIZATION_MODE: StateMask = state_mask![InitializationMode];
    pub const TERMINATE: StateMask = state_mask![StepMode, EventMode, ContinuousTimeMode];
    /// fmi3Get{Float64, Int32, …}: Error for debugging (§3.2.2 of FMI 3.0: "may be called").
    pub const GET: StateMask = state_mask![
        ConfigurationMode,
        InitializationMode,
        StepMode,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ];
    /// fmi3Set*: which variables may be set is decided per variable (causality, variability,
    /// initial, state); in Continuous-Time Mode only continuous inputs.
    pub const SET: StateMask = state_mask![
        Instantiated,
        ConfigurationMode,
        InitializationMode,
        StepMode,
        EventMode,
        ContinuousTimeMode,
    ];
    pub const PARTIAL_DERIVATIVE: StateMask = state_mask![
        InitializationMode,
        StepMode,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ];
    pub const ENTER_EVENT_MODE: StateMask = state_mask![StepMode, ContinuousTimeMode];
    pub const UPDATE_DISCRETE_STATES: StateMask = state_mask![EventMode];
    pub const EVALUATE_DISCRETE_STATES: StateMask =
        state_mask![InitializationMode, StepMode, EventMode, ContinuousTimeMode];
    pub const VARIABLE_DEPENDENCIES: StateMask = ANY_BUT_FATAL;

    // Co-Simulation only.
    pub const DO_STEP: StateMask = state_mask![StepMode];
    pub const ENTER_STEP_MODE: StateMask = state_mask![EventMode];
    pub const GET_OUTPUT_DERIVATIVES: StateMask = state_mask![StepMode, Terminated, Error];

    // Model Exchange only.
    pub const ENTER_CONTINUOUS_TIME_MODE: StateMask = state_mask![EventMode];
    pub const COMPLETED_INTEGRATOR_STEP: StateMask = state_mask![ContinuousTimeMode];
    pub const SET_TIME: StateMask = state_mask![EventMode, ContinuousTimeMode];
    pub const SET_CONTINUOUS_STATES: StateMask = state_mask![ContinuousTimeMode];
    pub const GET_CONTINUOUS_STATES: StateMask = state_mask![
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ];
    pub const GET_EVENT_INDICATORS: StateMask = GET_CONTINUOUS_STATES;
    pub const GET_DERIVATIVES: StateMask = GET_CONTINUOUS_STATES;
    pub const GET_NOMINALS: StateMask =
        state_mask![Instantiated, EventMode, ContinuousTimeMode, Terminated, Error];
    pub const GET_NUMBER_OF: StateMask = ANY_BUT_FATAL;

    /// The Model Exchange functions the version-neutral core implements: names and masks.
    pub const MODEL_EXCHANGE: ModelExchangeFunctions<State> = ModelExchangeFunctions {
        set_time: f("fmi3SetTime", SET_TIME),
        set_continuous_states: f("fmi3SetContinuousStates", SET_CONTINUOUS_STATES),
        get_continuous_states: f("fmi3GetContinuousStates", GET_CONTINUOUS_STATES),
        get_derivatives: f("fmi3GetContinuousStateDerivatives", GET_DERIVATIVES),
        get_event_indicators: f("fmi3GetEventIndicators", GET_EVENT_INDICATORS),
        get_nominals: f("fmi3GetNominalsOfContinuousStates", GET_NOMINALS),
        enter_event_mode: f("fmi3EnterEventMode", ENTER_EVENT_MODE),
        update_discrete_states: f("fmi3UpdateDiscreteStates", UPDATE_DISCRETE_STATES),
        enter_continuous_time_mode: f("fmi3EnterContinuousTimeMode", ENTER_CONTINUOUS_TIME_MODE),
        completed_integrator_step: f("fmi3CompletedIntegratorStep", COMPLETED_INTEGRATOR_STEP),
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seen to fail with `DO_STEP` including `EventMode`.
    #[test]
    fn do_step_only_in_step_mode_and_nothing_but_free_in_fatal() {
        for s in [
            Instantiated,
            ConfigurationMode,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
            Fatal,
        ] {
            assert!(!allowed::DO_STEP.allows(s), "{s:?}");
        }
        assert!(allowed::DO_STEP.allows(StepMode));
        for mask in [
            allowed::GET,
            allowed::SET,
            allowed::RESET,
            allowed::FMU_STATE,
            allowed::TERMINATE,
            allowed::PARTIAL_DERIVATIVE,
        ] {
            assert!(!mask.allows(Fatal));
        }
        assert!(!allowed::SET_CONTINUOUS_STATES.allows(EventMode));
        assert!(allowed::UPDATE_DISCRETE_STATES.allows(EventMode));
        assert!(!allowed::UPDATE_DISCRETE_STATES.allows(ContinuousTimeMode));
    }
}
