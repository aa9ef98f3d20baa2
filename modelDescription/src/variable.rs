//! The variable model of an FMI 2.0 FMU, declared once per FMU as a `static` table.
//!
//! Each model crate writes its table with the `const` builders below, e.g.
//! ```
//! use model_description::*;
//! const THETA: ScalarVariable = ScalarVariable::real("theta", 5)
//!     .output()
//!     .unit("rad")
//!     .describe("True shaft angle")
//!     .depends_on(&[]);
//! assert_eq!(THETA.causality, Causality::Output);
//! ```

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// The type of a scalar variable with its type-specific attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VarType {
    Real {
        start: Option<f64>,
        /// Unit name; must be one of [`crate::units::KNOWN_UNITS`].
        unit: Option<&'static str>,
        display_unit: Option<&'static str>,
        min: Option<f64>,
        max: Option<f64>,
        /// Name of a `<SimpleType>` in the model's type definitions.
        declared_type: Option<&'static str>,
    },
    Integer {
        start: Option<i32>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
    String {
        start: Option<&'static str>,
    },
    /// An enumeration; `declared_type` names an [`EnumerationType`] of the model.
    Enumeration {
        declared_type: &'static str,
        start: Option<i32>,
    },
}

/// The base type as the C API sees it (Enumeration travels as Integer).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl BaseType {
    /// The type's name as FMI 2.0 spells it (for messages): a constant, so that the hot get/set
    /// paths of the adapters name it without allocating.
    pub const fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

/// The value type of a variable, for both versions: FMI 2.0's Real and Integer are FMI 3.0's
/// Float64 and Int32 (the same C types), so that a connection or a setting checks the same way
/// in either. FMI 2.0 Enumerations travel through the Integer API; an FMI 3.0 `<Enumeration>`
/// is read as [`ValueKind::Int64`] (its API) with its `declaredType`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueKind {
    /// FMI 2.0 Real, FMI 3.0 Float64.
    Real,
    /// FMI 2.0 Integer, FMI 3.0 Int32.
    Integer,
    Boolean,
    String,
    /// FMI 2.0 Enumeration (through the Integer API).
    Enumeration,
    // FMI 3.0 only:
    Float32,
    Int8,
    UInt8,
    Int16,
    UInt16,
    UInt32,
    Int64,
    UInt64,
    Binary,
    Clock,
}

impl ValueKind {
    /// The FMI function family used to get/set this type.
    pub fn api(self) -> ValueKind {
        if self == ValueKind::Enumeration {
            ValueKind::Integer
        } else {
            self
        }
    }

    /// The kind an FMI 3.0 description gives this one: an Enumeration travels as Int64 there.
    pub fn in_fmi3(self) -> ValueKind {
        if self == ValueKind::Enumeration {
            ValueKind::Int64
        } else {
            self
        }
    }

    /// The type element's name in an FMI 3.0 description (`Float64`, `Int32`, ...).
    pub fn fmi3_name(self) -> &'static str {
        match self {
            ValueKind::Real => "Float64",
            ValueKind::Integer => "Int32",
            ValueKind::Enumeration => "Enumeration",
            other => other.fmi2_or_own_name(),
        }
    }

    fn fmi2_or_own_name(self) -> &'static str {
        match self {
            ValueKind::Real => "Real",
            ValueKind::Integer => "Integer",
            ValueKind::Boolean => "Boolean",
            ValueKind::String => "String",
            ValueKind::Enumeration => "Enumeration",
            ValueKind::Float32 => "Float32",
            ValueKind::Int8 => "Int8",
            ValueKind::UInt8 => "UInt8",
            ValueKind::Int16 => "Int16",
            ValueKind::UInt16 => "UInt16",
            ValueKind::UInt32 => "UInt32",
            ValueKind::Int64 => "Int64",
            ValueKind::UInt64 => "UInt64",
            ValueKind::Binary => "Binary",
            ValueKind::Clock => "Clock",
        }
    }

    /// The FMI 3.0 type element `name`.
    pub fn from_fmi3_name(name: &str) -> Option<ValueKind> {
        Some(match name {
            "Float64" => ValueKind::Real,
            "Int32" => ValueKind::Integer,
            "Boolean" => ValueKind::Boolean,
            "String" => ValueKind::String,
            "Enumeration" => ValueKind::Int64,
            "Float32" => ValueKind::Float32,
            "Int8" => ValueKind::Int8,
            "UInt8" => ValueKind::UInt8,
            "Int16" => ValueKind::Int16,
            "UInt16" => ValueKind::UInt16,
            "UInt32" => ValueKind::UInt32,
            "Int64" => ValueKind::Int64,
            "UInt64" => ValueKind::UInt64,
            "Binary" => ValueKind::Binary,
            "Clock" => ValueKind::Clock,
            _ => return None,
        })
    }

    /// An integer type of FMI 3.0 other than Int32, with its range.
    pub fn integer_range(self) -> Option<(i128, i128)> {
        Some(match self {
            ValueKind::Int8 => (i8::MIN.into(), i8::MAX.into()),
            ValueKind::UInt8 => (0, u8::MAX.into()),
            ValueKind::Int16 => (i16::MIN.into(), i16::MAX.into()),
            ValueKind::UInt16 => (0, u16::MAX.into()),
            ValueKind::Integer | ValueKind::Enumeration => (i32::MIN.into(), i32::MAX.into()),
            ValueKind::UInt32 => (0, u32::MAX.into()),
            ValueKind::Int64 => (i64::MIN.into(), i64::MAX.into()),
            ValueKind::UInt64 => (0, u64::MAX.into()),
            _ => return None,
        })
    }
}

impl std::fmt::Display for ValueKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
}

/// Output dependencies in `<ModelStructure>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dependencies {
    /// Attribute omitted: the output may depend on every input and state (the FMI default).
    Unknown,
    /// Depends on exactly these variables (value references), possibly none (`dependencies=""`).
    On(&'static [u32]),
}

/// One `<ScalarVariable>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalarVariable {
    pub name: &'static str,
    pub value_reference: u32,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// `None`: the standard's default for the combination (rendering writes that default out).
    pub initial: Option<Initial>,
    pub var_type: VarType,
    /// Only meaningful for outputs (and initial unknowns).
    pub dependencies: Dependencies,
    /// A state derivative: the value reference of the continuous state it is the derivative of
    /// (FMI 2.0 `derivative="index"` and `<Derivatives>`; FMI 3.0 `derivative="vr"` and
    /// `<ContinuousStateDerivative>`). `None` for every other variable.
    pub derivative_of: Option<u32>,
    /// An event indicator of Model Exchange: FMI 3.0 declares each as a (local, continuous Real)
    /// variable listed in `<ModelStructure><EventIndicator>`, in table order = the order of
    /// `ContinuousModel::event_indicators`. FMI 2.0 has no such variables (it only counts
    /// `numberOfEventIndicators`), so its description leaves them out and its adapter does not
    /// serve them; they come after every other variable of the table (validate() checks it),
    /// which keeps the FMI 2.0 indices and GUID what they were without them.
    pub event_indicator: bool,
}

impl ScalarVariable {
    const fn new(name: &'static str, value_reference: u32, var_type: VarType) -> Self {
        Self {
            name,
            value_reference,
            description: "",
            causality: Causality::Local,
            variability: Variability::Continuous,
            initial: None,
            var_type,
            dependencies: Dependencies::Unknown,
            derivative_of: None,
            event_indicator: false,
        }
    }

    /// A Real variable (local, continuous until told otherwise).
    pub const fn real(name: &'static str, value_reference: u32) -> Self {
        Self::new(
            name,
            value_reference,
            VarType::Real {
                start: None,
                unit: None,
                display_unit: None,
                min: None,
                max: None,
                declared_type: None,
            },
        )
    }
    pub const fn integer(name: &'static str, value_reference: u32) -> Self {
        Self::new(
            name,
            value_reference,
            VarType::Integer {
                start: None,
                min: None,
                max: None,
            },
        )
        .variability(Variability::Discrete)
    }
    pub const fn boolean(name: &'static str, value_reference: u32) -> Self {
        Self::new(name, value_reference, VarType::Boolean { start: None }).variability(Variability::Discrete)
    }
    pub const fn string(name: &'static str, value_reference: u32) -> Self {
        Self::new(name, value_reference, VarType::String { start: None }).variability(Variability::Discrete)
    }
    pub const fn enumeration(name: &'static str, value_reference: u32, declared_type: &'static str) -> Self {
        Self::new(
            name,
            value_reference,
            VarType::Enumeration {
                declared_type,
                start: None,
            },
        )
        .variability(Variability::Discrete)
    }

    pub const fn describe(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }
    pub const fn causality(mut self, causality: Causality) -> Self {
        self.causality = causality;
        self
    }
    pub const fn variability(mut self, variability: Variability) -> Self {
        self.variability = variability;
        self
    }
    pub const fn initial(mut self, initial: Initial) -> Self {
        self.initial = Some(initial);
        self
    }

    /// A fixed parameter (`causality="parameter" variability="fixed" initial="exact"`).
    pub const fn parameter(self) -> Self {
        self.causality(Causality::Parameter)
            .variability(Variability::Fixed)
            .initial(Initial::Exact)
    }
    /// A tunable parameter: may be changed between steps.
    pub const fn tunable_parameter(self) -> Self {
        self.causality(Causality::Parameter)
            .variability(Variability::Tunable)
            .initial(Initial::Exact)
    }
    /// A continuous input (Real) or discrete input (others). Inputs need a start value.
    pub const fn input(self) -> Self {
        self.causality(Causality::Input)
    }
    /// An output; `initial` is left to the standard's default (`calculated`).
    pub const fn output(self) -> Self {
        self.causality(Causality::Output)
    }
    /// This variable is the derivative of the continuous state with value reference `state`.
    pub const fn derivative_of(mut self, state: u32) -> Self {
        self.derivative_of = Some(state);
        self
    }
    /// This (local, continuous Real) variable is the next event indicator (FMI 3.0 only).
    pub const fn event_indicator(mut self) -> Self {
        self.event_indicator = true;
        self
    }
    pub const fn depends_on(mut self, vrs: &'static [u32]) -> Self {
        self.dependencies = Dependencies::On(vrs);
        self
    }

    /// Sets the start value of a Real variable. Panics (at compile time in a `const`) on other types.
    pub const fn start(mut self, value: f64) -> Self {
        match &mut self.var_type {
            VarType::Real { start, .. } => *start = Some(value),
            _ => panic!("start(f64) on a non-Real variable"),
        }
        self
    }
    /// Start value of an Integer or Enumeration variable.
    pub const fn start_int(mut self, value: i32) -> Self {
        match &mut self.var_type {
            VarType::Integer { start, .. } | VarType::Enumeration { start, .. } => *start = Some(value),
            _ => panic!("start_int on a non-Integer variable"),
        }
        self
    }
    pub const fn start_bool(mut self, value: bool) -> Self {
        match &mut self.var_type {
            VarType::Boolean { start } => *start = Some(value),
            _ => panic!("start_bool on a non-Boolean variable"),
        }
        self
    }
    pub const fn start_str(mut self, value: &'static str) -> Self {
        match &mut self.var_type {
            VarType::String { start } => *start = Some(value),
            _ => panic!("start_str on a non-String variable"),
        }
        self
    }
    pub const fn unit(mut self, value: &'static str) -> Self {
        match &mut self.var_type {
            VarType::Real { unit, .. } => *unit = Some(value),
            _ => panic!("unit on a non-Real variable"),
        }
        self
    }
    pub const fn display_unit(mut self, value: &'static str) -> Self {
        match &mut self.var_type {
            VarType::Real { display_unit, .. } => *display_unit = Some(value),
            _ => panic!("display_unit on a non-Real variable"),
        }
        self
    }
    pub const fn declared_type(mut self, value: &'static str) -> Self {
        match &mut self.var_type {
            VarType::Real { declared_type, .. } => *declared_type = Some(value),
            _ => panic!("declared_type on a non-Real variable"),
        }
        self
    }
    /// Bounds of a Real variable.
    pub const fn min(mut self, value: f64) -> Self {
        match &mut self.var_type {
            VarType::Real { min, .. } => *min = Some(value),
            _ => panic!("min(f64) on a non-Real variable"),
        }
        self
    }
    pub const fn max(mut self, value: f64) -> Self {
        match &mut self.var_type {
            VarType::Real { max, .. } => *max = Some(value),
            _ => panic!("max(f64) on a non-Real variable"),
        }
        self
    }
    /// Bounds of an Integer variable.
    pub const fn range_int(mut self, lo: i32, hi: i32) -> Self {
        match &mut self.var_type {
            VarType::Integer { min, max, .. } => {
                *min = Some(lo);
                *max = Some(hi);
            }
            _ => panic!("range_int on a non-Integer variable"),
        }
        self
    }

    /// The kind of its value, as the master's reader reads it back from either rendering.
    pub const fn kind(&self) -> ValueKind {
        match self.var_type {
            VarType::Real { .. } => ValueKind::Real,
            VarType::Integer { .. } => ValueKind::Integer,
            VarType::Boolean { .. } => ValueKind::Boolean,
            VarType::String { .. } => ValueKind::String,
            VarType::Enumeration { .. } => ValueKind::Enumeration,
        }
    }

    /// The base type of the C API.
    pub const fn base_type(&self) -> BaseType {
        match self.var_type {
            VarType::Real { .. } => BaseType::Real,
            VarType::Integer { .. } | VarType::Enumeration { .. } => BaseType::Integer,
            VarType::Boolean { .. } => BaseType::Boolean,
            VarType::String { .. } => BaseType::String,
        }
    }
}

/// A `<SimpleType>` with an `<Enumeration>`: items are (name, value, description).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnumerationType {
    pub name: &'static str,
    pub items: &'static [(&'static str, i32, &'static str)],
}

/// A `<SimpleType>` with a `<Real>` restriction (quantity and unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealType {
    pub name: &'static str,
    pub quantity: &'static str,
    pub unit: &'static str,
    pub display_unit: Option<&'static str>,
}

/// A log category the FMU understands (`<LogCategories>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogCategory {
    pub name: &'static str,
    pub description: &'static str,
}

/// The standard log categories our shim knows, declared once.
pub const STANDARD_LOG_CATEGORIES: &[LogCategory] = &[
    LogCategory {
        name: "logEvents",
        description: "Log events: initialisation, terminate, reset",
    },
    LogCategory {
        name: "logStatusWarning",
        description: "Log messages with status fmi2Warning",
    },
    LogCategory {
        name: "logStatusDiscard",
        description: "Log messages with status fmi2Discard",
    },
    LogCategory {
        name: "logStatusError",
        description: "Log messages with status fmi2Error",
    },
    LogCategory {
        name: "logStatusFatal",
        description: "Log messages with status fmi2Fatal",
    },
    LogCategory {
        name: "logAll",
        description: "Log everything, including every API call",
    },
];

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub tolerance: Option<f64>,
    pub step_size: f64,
}

/// The capability flags a model decides (`<CoSimulation>` attributes that depend on the
/// model's equations or code, not on the adapter): whether a variable communication step makes
/// sense for it, whether it has a Jacobian, whether it keeps process-global state, whether it
/// needs a tool beside it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelCapabilities {
    pub can_handle_variable_communication_step_size: bool,
    pub provides_directional_derivative: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub needs_execution_tool: bool,
}

impl ModelCapabilities {
    /// A self-contained model that accepts any communication step and has no Jacobian.
    pub const DEFAULT: Self = Self {
        can_handle_variable_communication_step_size: true,
        provides_directional_derivative: false,
        can_be_instantiated_only_once_per_process: false,
        needs_execution_tool: false,
    };
}

/// What the FMI 2.0 adapter (`fmi2`) provides for every model: FMU state get/set and
/// serialisation, no input interpolation or output derivatives, no use of the master's memory
/// functions. Rendered into `<CoSimulation>` beside the model's [`ModelCapabilities`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AdapterCapabilities {
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub can_not_use_memory_management_functions: bool,
}

impl AdapterCapabilities {
    pub const FMI2: Self = Self {
        can_interpolate_inputs: false,
        max_output_derivative_order: 0,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        can_not_use_memory_management_functions: true,
    };
}

/// Everything needed to render `modelDescription.xml` and to serve the C API of one FMU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    pub model_name: &'static str,
    /// Also the shared library's file name (`binaries/linux64/<model_identifier>.so`).
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub version: &'static str,
    pub generation_tool: &'static str,
    pub variables: &'static [ScalarVariable],
    pub enumeration_types: &'static [EnumerationType],
    pub real_types: &'static [RealType],
    pub log_categories: &'static [LogCategory],
    pub default_experiment: DefaultExperiment,
    /// What the model decides; the adapter adds its own ([`AdapterCapabilities`]).
    pub capabilities: ModelCapabilities,
    /// `Some` when the model also offers Model Exchange (it implements `fmi_model::ContinuousModel`):
    /// `<ModelExchange>` is rendered beside `<CoSimulation>`, with the same model identifier.
    pub model_exchange: Option<ModelExchangeInfo>,
}

/// What the table says of a model's Model Exchange interface. The continuous states are the
/// variables named by the `derivative_of` entries, in the order of those entries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelExchangeInfo {
    /// `nz` (FMI 2.0 `numberOfEventIndicators`; FMI 3.0 counts `<EventIndicator>` entries).
    pub number_of_event_indicators: usize,
    /// `completedIntegratorStepNotNeeded`: the model has no step events.
    pub completed_integrator_step_not_needed: bool,
}

impl ModelInfo {
    /// The variable with this value reference and base type, if any.
    /// (Value references are unique per base type in FMI 2.0; our tables make them globally unique.)
    pub fn variable(&self, vr: u32, base: BaseType) -> Option<&'static ScalarVariable> {
        self.variables
            .iter()
            .find(|v| v.value_reference == vr && v.base_type() == base)
    }
    /// The variables an FMI 2.0 description declares: all but the event indicators.
    pub fn fmi2_variables(&self) -> impl Iterator<Item = &'static ScalarVariable> + use<> {
        self.variables.iter().filter(|v| !v.event_indicator)
    }
    /// The event-indicator variables, in the order of `ContinuousModel::event_indicators`.
    pub fn event_indicator_variables(&self) -> impl Iterator<Item = &'static ScalarVariable> + use<> {
        self.variables.iter().filter(|v| v.event_indicator)
    }
    /// The variable with this name.
    pub fn by_name(&self, name: &str) -> Option<&'static ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

// The attribute values as FMI 2.0 spells them (`crate::rules` holds the one spelling), read back
// by the master's `modelDescription.xml` reader (`harness`), which shares these types.
macro_rules! xml_names {
    ($ty:ident, $name_of:path, [$($v:ident),* $(,)?]) => {
        impl $ty {
            /// Every value, in the standard's order.
            pub const ALL: &'static [$ty] = &[$($ty::$v),*];

            /// The value as the XML attribute spells it.
            pub fn as_str(self) -> &'static str {
                $name_of(self)
            }

            /// The value an XML attribute spells (`None`: not a value of this attribute).
            pub fn parse(text: &str) -> Option<Self> {
                Self::ALL.iter().copied().find(|v| v.as_str() == text)
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}
xml_names!(
    Causality,
    crate::rules::causality_name,
    [Parameter, CalculatedParameter, Input, Output, Local, Independent]
);
xml_names!(
    Variability,
    crate::rules::variability_name,
    [Constant, Fixed, Tunable, Discrete, Continuous]
);
xml_names!(Initial, crate::rules::initial_name, [Exact, Approx, Calculated]);
