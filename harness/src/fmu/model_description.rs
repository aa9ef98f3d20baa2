//! Reading a `modelDescription.xml` of FMI 2.0 or FMI 3.0: what the master needs to address
//! variables by name, check types and causalities, and order the calls by the declared output
//! dependencies. Both versions read into the one [`ModelDescription`]; FMI 3.0's own facts (event
//! mode, early return, clocks, arrays, Scheduled Execution) are in [`Fmi3Facts`], so that the
//! master can refuse, naming them, what it does not do ([`ModelDescription::unsupported`]).

use std::collections::HashMap;
use std::fmt;
use std::path::Path;

use roxmltree::Node;

use crate::xml::{XmlError, XmlFile, child, children, parse_bool, parse_double};

/// Causality, variability and initial are the writer's types (`model-description`, which renders
/// the FMUs' descriptions): one schema model for reading and writing.
pub use model_description::{Causality, Initial, Variability};

/// The value type of a variable: the schema model's [`model_description::ValueKind`], which the
/// writer's variables report too ([`model_description::ScalarVariable::kind`]).
pub use model_description::ValueKind as VarType;

/// A value of one of the FMI types. Every integer type of FMI 3.0 but Int32 is held as
/// [`Value::Int`] (an i128 holds Int8 ... UInt64 exactly); the variable's [`VarType`] says which
/// C function carries it.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
    /// FMI 3.0 Float32.
    Float32(f32),
    /// FMI 3.0 Int8, UInt8, Int16, UInt16, UInt32, Int64, UInt64 (and Enumeration).
    Int(i128),
    /// FMI 3.0 Binary.
    Binary(Vec<u8>),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(v) => write!(f, "{v:?}"),
            Value::Integer(v) => write!(f, "{v}"),
            Value::Boolean(v) => write!(f, "{v}"),
            Value::String(v) => write!(f, "{v:?}"),
            Value::Float32(v) => write!(f, "{v:?}"),
            Value::Int(v) => write!(f, "{v}"),
            Value::Binary(v) => {
                for b in v {
                    write!(f, "{b:02x}")?;
                }
                Ok(())
            }
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub var_type: VarType,
    pub start: Option<Value>,
    pub unit: Option<String>,
    pub declared_type: Option<String>,
    pub description: Option<String>,
    /// `Real/@derivative`: the variable (1-based index as written) this one is the derivative of
    /// (FMI 3.0 names it by value reference; the reader turns that into the same index).
    pub derivative: Option<usize>,
    /// FMI 3.0: the `<Dimension>`s of an array variable (empty for a scalar).
    pub dimensions: usize,
    /// FMI 3.0 `clocks`: the value references of the clocks this variable is clocked by.
    pub clocks: Vec<u32>,
}

/// The FMI version of a description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    V2,
    V3,
}

impl fmt::Display for FmiVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        })
    }
}

/// What an FMI 3.0 description says beyond what both versions share.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Fmi3Facts {
    /// The exact `fmiVersion` (e.g. `3.0`, `3.0.2`).
    pub version_text: String,
    /// `<CoSimulation>` is present (else only Model Exchange / Scheduled Execution).
    pub co_simulation: bool,
    pub model_exchange: bool,
    pub scheduled_execution: bool,
    /// `CoSimulation/@hasEventMode`.
    pub has_event_mode: bool,
    /// `CoSimulation/@providesIntermediateUpdate`.
    pub provides_intermediate_update: bool,
    /// `CoSimulation/@mightReturnEarlyFromDoStep`.
    pub might_return_early: bool,
    /// `CoSimulation/@canReturnEarlyAfterIntermediateUpdate`.
    pub can_return_early_after_intermediate_update: bool,
    /// `CoSimulation/@fixedInternalStepSize`.
    pub fixed_internal_step_size: Option<f64>,
    /// `CoSimulation/@canSerializeFMUState`.
    pub can_serialize_state: bool,
    /// `CoSimulation/@maxOutputDerivativeOrder`.
    pub max_output_derivative_order: u32,
    /// `CoSimulation/@recommendedIntermediateInputSmoothness`.
    pub recommended_intermediate_input_smoothness: i32,
}

/// One `<Unknown>` of `<ModelStructure><Outputs>`.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputDependency {
    /// Index into `ModelDescription::variables` (0-based).
    pub variable: usize,
    /// Indices (0-based) of the variables this output depends on at the same instant;
    /// `None` when the attribute is absent, which FMI 2.0 reads as "may depend on all inputs".
    pub dependencies: Option<Vec<usize>>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: FmiVersion,
    pub model_name: String,
    /// FMI 2.0 `guid`, FMI 3.0 `instantiationToken`: what instantiation passes back.
    pub guid: String,
    pub model_identifier: String,
    /// `CoSimulation/@canBeInstantiatedOnlyOncePerProcess`: the master must not run two
    /// instances of it at the same time.
    pub only_once_per_process: bool,
    /// `CoSimulation/@canHandleVariableCommunicationStepSize`.
    pub can_handle_variable_step: bool,
    /// `CoSimulation/@canGetAndSetFMUstate`.
    pub can_get_and_set_state: bool,
    /// `CoSimulation/@canRunAsynchronuously` (the standard's spelling): fmi2DoStep may return
    /// fmi2Pending, which the harness refuses.
    pub can_run_asynchronously: bool,
    /// `CoSimulation/@needsExecutionTool` (both versions).
    pub needs_execution_tool: bool,
    /// FMI 3.0 only.
    pub fmi3: Option<Fmi3Facts>,
    pub variables: Vec<ScalarVariable>,
    pub outputs: Vec<OutputDependency>,
    /// `<ModelStructure><Derivatives>`: indices (0-based) of the state derivatives, in order.
    pub derivatives: Vec<usize>,
    pub default_experiment: Option<DefaultExperiment>,
    /// Enumeration type name → (item name, value).
    pub enumerations: HashMap<String, Vec<(String, i32)>>,
    by_name: HashMap<String, usize>,
}

impl ModelDescription {
    /// Parse the text of a modelDescription.xml; `file` is only used in error messages.
    pub fn parse(file: &Path, text: &str) -> Result<Self, XmlError> {
        let x = XmlFile::parse(file, text)?;
        let root = x.doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(x.error(
                root,
                format!(
                    "root element is <{}>, not <fmiModelDescription>",
                    root.tag_name().name()
                ),
            ));
        }
        let version = x.req(root, "fmiVersion")?;
        let v = version.trim();
        if v.starts_with("3.") {
            return parse_fmi3(&x, root, v);
        }
        if v != "2.0" {
            return Err(x.attr_error(
                root,
                "fmiVersion",
                format!("fmiVersion is \"{version}\": only FMI 2.0 and FMI 3.0 are supported"),
            ));
        }
        let model_name = x.req(root, "modelName")?.to_string();
        let guid = x.req(root, "guid")?.to_string();
        let cs = child(root, "CoSimulation")
            .ok_or_else(|| x.error(root, "no <CoSimulation> element: this is not a Co-Simulation FMU"))?;
        let model_identifier = x.req(cs, "modelIdentifier")?.to_string();
        if model_identifier.is_empty()
            || model_identifier.contains(['/', '\\'])
            || model_identifier.contains("..")
        {
            return Err(x.attr_error(
                cs,
                "modelIdentifier",
                format!("invalid modelIdentifier \"{model_identifier}\""),
            ));
        }

        let flag = |name: &str| match cs.attribute(name) {
            None => Ok(false),
            Some(v) => parse_bool(v).map_err(|e| x.attr_error(cs, name, format!("attribute `{name}`: {e}"))),
        };
        let only_once_per_process = flag("canBeInstantiatedOnlyOncePerProcess")?;
        let can_handle_variable_step = flag("canHandleVariableCommunicationStepSize")?;
        let can_get_and_set_state = flag("canGetAndSetFMUstate")?;
        let can_run_asynchronously = flag("canRunAsynchronuously")?;
        let needs_execution_tool = flag("needsExecutionTool")?;
        let enumerations = parse_enumerations(&x, root)?;

        let mut variables = Vec::new();
        let mut by_name = HashMap::new();
        if let Some(mv) = child(root, "ModelVariables") {
            for sv in children(mv, "ScalarVariable") {
                let v = parse_variable(&x, sv)?;
                if by_name.insert(v.name.clone(), variables.len()).is_some() {
                    return Err(x.attr_error(
                        sv,
                        "name",
                        format!("variable name \"{}\" is declared twice", v.name),
                    ));
                }
                variables.push(v);
            }
        }

        let mut outputs = Vec::new();
        if let Some(outs) = child(root, "ModelStructure").and_then(|ms| child(ms, "Outputs")) {
            for u in children(outs, "Unknown") {
                let index: usize = x.req_parse(u, "index")?;
                if index == 0 || index > variables.len() {
                    return Err(x.attr_error(
                        u,
                        "index",
                        format!("index {index} is not in 1..={}", variables.len()),
                    ));
                }
                let dependencies = match u.attribute("dependencies") {
                    None => None,
                    Some(list) => {
                        let mut deps = Vec::new();
                        for tok in list.split_whitespace() {
                            let d: usize = tok.parse().ok().filter(|&d| d >= 1 && d <= variables.len()).ok_or_else(|| {
                                x.attr_error(u, "dependencies", format!("attribute `dependencies`: `{tok}` is not a variable index in 1..={}", variables.len()))
                            })?;
                            deps.push(d - 1);
                        }
                        Some(deps)
                    }
                };
                outputs.push(OutputDependency {
                    variable: index - 1,
                    dependencies,
                });
            }
        }

        let mut derivatives = Vec::new();
        if let Some(ders) = child(root, "ModelStructure").and_then(|ms| child(ms, "Derivatives")) {
            for u in children(ders, "Unknown") {
                let index: usize = x.req_parse(u, "index")?;
                if index == 0 || index > variables.len() {
                    return Err(x.attr_error(
                        u,
                        "index",
                        format!("index {index} is not in 1..={}", variables.len()),
                    ));
                }
                derivatives.push(index - 1);
            }
        }

        let default_experiment = match child(root, "DefaultExperiment") {
            None => None,
            Some(de) => Some(DefaultExperiment {
                start_time: x.opt_double(de, "startTime")?,
                stop_time: x.opt_double(de, "stopTime")?,
                tolerance: x.opt_double(de, "tolerance")?,
                step_size: x.opt_double(de, "stepSize")?,
            }),
        };

        Ok(Self {
            fmi_version: FmiVersion::V2,
            model_name,
            guid,
            model_identifier,
            only_once_per_process,
            can_handle_variable_step,
            can_get_and_set_state,
            can_run_asynchronously,
            needs_execution_tool,
            fmi3: None,
            variables,
            outputs,
            derivatives,
            default_experiment,
            enumerations,
            by_name,
        })
    }

    /// What this master does not do that the FMU needs, each named (empty: it can run it). The
    /// master refuses to load an FMU with any (see [`crate::fmu::Fmu::open`]).
    ///
    /// `needsExecutionTool="true"` is not among them: exporters set it for a runtime the binary
    /// finds itself (pythonfmu: a Python interpreter, `tests/python/test_third_party_exporters.py`),
    /// and fmpy runs such FMUs; `harness info` shows the flag, and a binary that cannot find its
    /// tool fails at load or instantiation with its own message.
    pub fn unsupported(&self) -> Vec<String> {
        let mut out = Vec::new();
        let Some(f3) = &self.fmi3 else { return out };
        if !f3.co_simulation {
            let has = match (f3.model_exchange, f3.scheduled_execution) {
                (true, true) => "only Model Exchange and Scheduled Execution",
                (true, false) => "only Model Exchange",
                (false, true) => "only Scheduled Execution",
                (false, false) => "no interface",
            };
            out.push(format!(
                "no <CoSimulation> element: the FMU offers {has}, and the master imports FMI 3.0 \
                 Co-Simulation only"
            ));
        }
        let named = |pred: &dyn Fn(&ScalarVariable) -> bool| -> Vec<&str> {
            self.variables
                .iter()
                .filter(|v| pred(v))
                .map(|v| v.name.as_str())
                .take(5)
                .collect()
        };
        let clocks = named(&|v| v.var_type == VarType::Clock);
        if !clocks.is_empty() {
            out.push(format!(
                "Clock variables ({}): the master does not drive clocks (no event mode, no \
                 fmi3GetClock/fmi3SetClock)",
                clocks.join(", ")
            ));
        }
        let clocked = named(&|v| !v.clocks.is_empty());
        if !clocked.is_empty() {
            out.push(format!(
                "clocked variables (attribute `clocks`: {}): the master does not drive clocks",
                clocked.join(", ")
            ));
        }
        let arrays = named(&|v| v.dimensions > 0);
        if !arrays.is_empty() {
            out.push(format!(
                "array variables (<Dimension>: {}): the master exchanges scalars only",
                arrays.join(", ")
            ));
        }
        out
    }

    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.index_of(name).map(|i| &self.variables[i])
    }

    /// Names of variables close to `name` (same prefix or containing it), for "did you mean" hints.
    pub fn similar_names(&self, name: &str) -> Vec<&str> {
        let lower = name.to_lowercase();
        let mut out: Vec<&str> = self
            .variables
            .iter()
            .map(|v| v.name.as_str())
            .filter(|n| {
                let nl = n.to_lowercase();
                nl.contains(&lower) || lower.contains(&nl) || nl.split('_').next() == lower.split('_').next()
            })
            .collect();
        out.truncate(8);
        out
    }
}

fn parse_enumerations(
    x: &XmlFile<'_>,
    root: Node<'_, '_>,
) -> Result<HashMap<String, Vec<(String, i32)>>, XmlError> {
    let mut map = HashMap::new();
    if let Some(td) = child(root, "TypeDefinitions") {
        for st in children(td, "SimpleType") {
            if let Some(en) = child(st, "Enumeration") {
                let name = x.req(st, "name")?.to_string();
                let mut items = Vec::new();
                for item in children(en, "Item") {
                    items.push((
                        x.req(item, "name")?.to_string(),
                        x.req_parse::<i32>(item, "value")?,
                    ));
                }
                map.insert(name, items);
            }
        }
    }
    Ok(map)
}

fn parse_variable(x: &XmlFile<'_>, sv: Node<'_, '_>) -> Result<ScalarVariable, XmlError> {
    let name = x.req(sv, "name")?.to_string();
    let value_reference: u32 = x.req_parse(sv, "valueReference")?;
    let unknown = |attr: &str, other: &str| {
        x.attr_error(
            sv,
            attr,
            format!("variable \"{name}\": unknown {attr} \"{other}\""),
        )
    };
    let text = sv.attribute("causality").unwrap_or("local");
    let causality = Causality::parse(text).ok_or_else(|| unknown("causality", text))?;
    let text = sv.attribute("variability").unwrap_or("continuous");
    let variability = Variability::parse(text).ok_or_else(|| unknown("variability", text))?;
    let initial = match sv.attribute("initial") {
        None => None,
        Some(text) => Some(Initial::parse(text).ok_or_else(|| unknown("initial", text))?),
    };
    let description = sv.attribute("description").map(str::to_string);
    let tnode = sv
        .children()
        .find(|c| c.is_element() && c.tag_name().name() != "Annotations")
        .ok_or_else(|| {
            x.error(
                sv,
                format!("variable \"{name}\" has no type element (<Real/>, <Integer/>, ...)"),
            )
        })?;
    let var_type = match tnode.tag_name().name() {
        "Real" => VarType::Real,
        "Integer" => VarType::Integer,
        "Boolean" => VarType::Boolean,
        "String" => VarType::String,
        "Enumeration" => VarType::Enumeration,
        other => {
            return Err(x.error(
                tnode,
                format!("variable \"{name}\": unknown type element <{other}>"),
            ));
        }
    };
    let start = match tnode.attribute("start") {
        None => None,
        Some(s) => {
            let bad = |e: String| {
                x.attr_error(
                    tnode,
                    "start",
                    format!("variable \"{name}\": attribute `start`: {e}"),
                )
            };
            Some(match var_type {
                VarType::Real => Value::Real(parse_double(s).map_err(bad)?),
                VarType::Integer | VarType::Enumeration => Value::Integer(
                    s.trim()
                        .parse()
                        .map_err(|e| bad(format!("`{s}` is not an integer: {e}")))?,
                ),
                VarType::Boolean => Value::Boolean(parse_bool(s).map_err(bad)?),
                VarType::String => Value::String(s.to_string()),
                other => unreachable!("FMI 2.0 has no {other} element"),
            })
        }
    };
    let derivative = match tnode.attribute("derivative") {
        None => None,
        Some(d) => Some(d.trim().parse().map_err(|_| {
            x.attr_error(
                tnode,
                "derivative",
                format!("variable \"{name}\": `derivative` is `{d}`, not a variable index"),
            )
        })?),
    };
    Ok(ScalarVariable {
        name,
        value_reference,
        causality,
        variability,
        initial,
        var_type,
        start,
        unit: tnode.attribute("unit").map(str::to_string),
        declared_type: tnode.attribute("declaredType").map(str::to_string),
        description,
        derivative,
        dimensions: 0,
        clocks: Vec::new(),
    })
}

/// FMI 3.0 (`fmiVersion` 3.x): the same model, read from FMI 3.0's elements (FMI 3.0.2 §2.4).
fn parse_fmi3(x: &XmlFile<'_>, root: Node<'_, '_>, version: &str) -> Result<ModelDescription, XmlError> {
    let model_name = x.req(root, "modelName")?.to_string();
    let guid = x.req(root, "instantiationToken")?.to_string();
    let cs = child(root, "CoSimulation");
    let me = child(root, "ModelExchange");
    let se = child(root, "ScheduledExecution");
    // The identifier of the interface the master would use (CS), else of any, for `info`.
    let interface = cs.or(me).or(se).ok_or_else(|| {
        x.error(
            root,
            "no <CoSimulation>, <ModelExchange> or <ScheduledExecution> element: the FMU offers no interface",
        )
    })?;
    let model_identifier = x.req(interface, "modelIdentifier")?.to_string();
    if model_identifier.is_empty()
        || model_identifier.contains(['/', '\\'])
        || model_identifier.contains("..")
    {
        return Err(x.attr_error(
            interface,
            "modelIdentifier",
            format!("invalid modelIdentifier \"{model_identifier}\""),
        ));
    }
    let flag = |name: &str| match interface.attribute(name) {
        None => Ok(false),
        Some(v) => {
            parse_bool(v).map_err(|e| x.attr_error(interface, name, format!("attribute `{name}`: {e}")))
        }
    };
    let facts = Fmi3Facts {
        version_text: version.to_string(),
        co_simulation: cs.is_some(),
        model_exchange: me.is_some(),
        scheduled_execution: se.is_some(),
        has_event_mode: flag("hasEventMode")?,
        provides_intermediate_update: flag("providesIntermediateUpdate")?,
        might_return_early: flag("mightReturnEarlyFromDoStep")?,
        can_return_early_after_intermediate_update: flag("canReturnEarlyAfterIntermediateUpdate")?,
        fixed_internal_step_size: x.opt_double(interface, "fixedInternalStepSize")?,
        can_serialize_state: flag("canSerializeFMUState")?,
        max_output_derivative_order: x.opt_parse(interface, "maxOutputDerivativeOrder")?.unwrap_or(0),
        recommended_intermediate_input_smoothness: x
            .opt_parse(interface, "recommendedIntermediateInputSmoothness")?
            .unwrap_or(0),
    };
    let only_once_per_process = flag("canBeInstantiatedOnlyOncePerProcess")?;
    let can_handle_variable_step = flag("canHandleVariableCommunicationStepSize")?;
    let can_get_and_set_state = flag("canGetAndSetFMUState")?;
    let needs_execution_tool = flag("needsExecutionTool")?;

    let mut enumerations = HashMap::new();
    if let Some(td) = child(root, "TypeDefinitions") {
        for et in children(td, "EnumerationType") {
            let name = x.req(et, "name")?.to_string();
            let mut items = Vec::new();
            for item in children(et, "Item") {
                let value: i64 = x.req_parse(item, "value")?;
                let value = i32::try_from(value).map_err(|_| {
                    x.attr_error(
                        item,
                        "value",
                        format!("enumeration item value {value} is beyond Int32"),
                    )
                })?;
                items.push((x.req(item, "name")?.to_string(), value));
            }
            enumerations.insert(name, items);
        }
    }

    let mut variables = Vec::new();
    let mut by_name = HashMap::new();
    let mut by_vr: HashMap<u32, usize> = HashMap::new();
    let mut derivative_vrs = Vec::new();
    if let Some(mv) = child(root, "ModelVariables") {
        for node in mv.children().filter(|c| c.is_element()) {
            let (v, der) = parse_variable3(x, node)?;
            if by_name.insert(v.name.clone(), variables.len()).is_some() {
                return Err(x.attr_error(
                    node,
                    "name",
                    format!("variable name \"{}\" is declared twice", v.name),
                ));
            }
            if by_vr.insert(v.value_reference, variables.len()).is_some() {
                return Err(x.attr_error(
                    node,
                    "valueReference",
                    format!(
                        "variable \"{}\": value reference {} is used twice",
                        v.name, v.value_reference
                    ),
                ));
            }
            derivative_vrs.push((node, der));
            variables.push(v);
        }
    }
    for (i, (node, der)) in derivative_vrs.into_iter().enumerate() {
        if let Some(vr) = der {
            let index = *by_vr.get(&vr).ok_or_else(|| {
                x.attr_error(
                    node,
                    "derivative",
                    format!(
                        "variable \"{}\": `derivative` names value reference {vr}, which no variable has",
                        variables[i].name
                    ),
                )
            })?;
            variables[i].derivative = Some(index + 1);
        }
    }
    let index_of_vr = |node: Node<'_, '_>, attr: &str, vr: u32| {
        by_vr.get(&vr).copied().ok_or_else(|| {
            x.attr_error(
                node,
                attr,
                format!("attribute `{attr}`: no variable has value reference {vr}"),
            )
        })
    };
    let mut outputs = Vec::new();
    let mut derivatives = Vec::new();
    if let Some(ms) = child(root, "ModelStructure") {
        for u in children(ms, "Output") {
            let variable = index_of_vr(u, "valueReference", x.req_parse(u, "valueReference")?)?;
            let dependencies = match u.attribute("dependencies") {
                None => None,
                Some(list) => {
                    let mut deps = Vec::new();
                    for tok in list.split_whitespace() {
                        let vr: u32 = tok.parse().map_err(|_| {
                            x.attr_error(
                                u,
                                "dependencies",
                                format!("attribute `dependencies`: `{tok}` is not a value reference"),
                            )
                        })?;
                        deps.push(index_of_vr(u, "dependencies", vr)?);
                    }
                    Some(deps)
                }
            };
            outputs.push(OutputDependency {
                variable,
                dependencies,
            });
        }
        for u in children(ms, "ContinuousStateDerivative") {
            derivatives.push(index_of_vr(
                u,
                "valueReference",
                x.req_parse(u, "valueReference")?,
            )?);
        }
    }
    let default_experiment = match child(root, "DefaultExperiment") {
        None => None,
        Some(de) => Some(DefaultExperiment {
            start_time: x.opt_double(de, "startTime")?,
            stop_time: x.opt_double(de, "stopTime")?,
            tolerance: x.opt_double(de, "tolerance")?,
            step_size: x.opt_double(de, "stepSize")?,
        }),
    };
    Ok(ModelDescription {
        fmi_version: FmiVersion::V3,
        model_name,
        guid,
        model_identifier,
        only_once_per_process,
        can_handle_variable_step,
        can_get_and_set_state,
        can_run_asynchronously: false,
        needs_execution_tool,
        fmi3: Some(facts),
        variables,
        outputs,
        derivatives,
        default_experiment,
        enumerations,
        by_name,
    })
}

/// One FMI 3.0 variable element, and the value reference its `derivative` names.
fn parse_variable3(x: &XmlFile<'_>, node: Node<'_, '_>) -> Result<(ScalarVariable, Option<u32>), XmlError> {
    let tag = node.tag_name().name();
    let name = x.req(node, "name")?.to_string();
    let var_type = VarType::from_fmi3_name(tag)
        .ok_or_else(|| x.error(node, format!("variable \"{name}\": unknown type element <{tag}>")))?;
    let value_reference: u32 = x.req_parse(node, "valueReference")?;
    let unknown = |attr: &str, other: &str| {
        x.attr_error(
            node,
            attr,
            format!("variable \"{name}\": unknown {attr} \"{other}\""),
        )
    };
    let text = node.attribute("causality").unwrap_or("local");
    let causality = Causality::parse(text).ok_or_else(|| unknown("causality", text))?;
    let float = matches!(var_type, VarType::Real | VarType::Float32);
    let text = node
        .attribute("variability")
        .unwrap_or(if float { "continuous" } else { "discrete" });
    let variability = Variability::parse(text).ok_or_else(|| unknown("variability", text))?;
    let initial = match node.attribute("initial") {
        None => None,
        Some(text) => Some(Initial::parse(text).ok_or_else(|| unknown("initial", text))?),
    };
    let dimensions = children(node, "Dimension").count();
    let start_text: Option<String> = match var_type {
        // String and Binary starts are <Start value="..."/> children (one per element).
        VarType::String | VarType::Binary => child(node, "Start")
            .and_then(|s| s.attribute("value"))
            .map(str::to_string),
        _ => node.attribute("start").map(str::to_string),
    };
    let start = match start_text {
        // An array's start lists every element: not a scalar value.
        Some(_) if dimensions > 0 => None,
        None => None,
        Some(s) => {
            let bad = |e: String| {
                x.attr_error(
                    node,
                    "start",
                    format!("variable \"{name}\": attribute `start`: {e}"),
                )
            };
            Some(match var_type {
                VarType::Real => Value::Real(parse_double(&s).map_err(bad)?),
                VarType::Float32 => Value::Float32(parse_double(&s).map_err(bad)? as f32),
                VarType::Integer => Value::Integer(
                    s.trim()
                        .parse()
                        .map_err(|e| bad(format!("`{s}` is not an Int32: {e}")))?,
                ),
                VarType::Boolean => Value::Boolean(parse_bool(&s).map_err(bad)?),
                VarType::String => Value::String(s),
                VarType::Binary => Value::Binary(parse_hex(&s).map_err(bad)?),
                VarType::Clock => return Err(bad("a Clock has no start value".into())),
                t => {
                    let v: i128 = s
                        .trim()
                        .parse()
                        .map_err(|e| bad(format!("`{s}` is not an integer: {e}")))?;
                    let (lo, hi) = t.integer_range().expect("an integer type");
                    if v < lo || v > hi {
                        return Err(bad(format!("{v} is outside the range of {tag} ({lo} ..= {hi})")));
                    }
                    Value::Int(v)
                }
            })
        }
    };
    let derivative = match node.attribute("derivative") {
        None => None,
        Some(d) => Some(d.trim().parse::<u32>().map_err(|_| {
            x.attr_error(
                node,
                "derivative",
                format!("variable \"{name}\": `derivative` is `{d}`, not a value reference"),
            )
        })?),
    };
    let clocks = match node.attribute("clocks") {
        None => Vec::new(),
        Some(list) => list
            .split_whitespace()
            .map(|t| {
                t.parse().map_err(|_| {
                    x.attr_error(
                        node,
                        "clocks",
                        format!("variable \"{name}\": `clocks`: `{t}` is not a value reference"),
                    )
                })
            })
            .collect::<Result<_, _>>()?,
    };
    Ok((
        ScalarVariable {
            name,
            value_reference,
            causality,
            variability,
            initial,
            var_type,
            start,
            unit: node.attribute("unit").map(str::to_string),
            declared_type: node.attribute("declaredType").map(str::to_string),
            description: node.attribute("description").map(str::to_string),
            derivative: None,
            dimensions,
            clocks,
        },
        derivative,
    ))
}

/// An `xs:hexBinary` start value of a Binary variable.
fn parse_hex(s: &str) -> Result<Vec<u8>, String> {
    let t = s.trim();
    if t.len() % 2 != 0 {
        return Err(format!("`{s}` is not hexBinary (an odd number of digits)"));
    }
    (0..t.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&t[i..i + 2], 16).map_err(|_| format!("`{s}` is not hexBinary")))
        .collect()
}

#[cfg(test)]
pub(crate) mod tests_support {
    pub(crate) const SAMPLE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="gain" guid="{abc}">
  <CoSimulation modelIdentifier="gain"/>
  <TypeDefinitions>
    <SimpleType name="Law"><Enumeration><Item name="P" value="1"/><Item name="PI" value="2"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous"><Real start="0" unit="rad"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous" initial="exact"><Real start="1e-7"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="3" causality="parameter" variability="fixed"><Real start="2"/></ScalarVariable>
    <ScalarVariable name="law" valueReference="4" causality="parameter" variability="fixed"><Enumeration declaredType="Law" start="1"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="5" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="1"/>
      <Unknown index="3" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>"#;
}

#[cfg(test)]
mod tests {
    use super::tests_support::SAMPLE;
    use super::*;

    #[test]
    fn parses_variables_structure_and_experiment() {
        let md = ModelDescription::parse(Path::new("md.xml"), SAMPLE).unwrap();
        assert_eq!(md.model_identifier, "gain");
        assert!(!md.only_once_per_process);
        assert_eq!(md.guid, "{abc}");
        assert_eq!(md.variables.len(), 6);
        let u = md.variable("u").unwrap();
        assert_eq!(
            (u.causality, u.var_type, u.unit.as_deref()),
            (Causality::Input, VarType::Real, Some("rad"))
        );
        assert_eq!(md.variable("x").unwrap().start, Some(Value::Real(1e-7)));
        assert_eq!(md.variable("law").unwrap().var_type, VarType::Enumeration);
        assert_eq!(md.variable("law").unwrap().declared_type.as_deref(), Some("Law"));
        assert_eq!(md.variable("on").unwrap().start, Some(Value::Boolean(true)));
        assert_eq!(
            md.enumerations["Law"],
            vec![("P".to_string(), 1), ("PI".to_string(), 2)]
        );
        assert_eq!(
            md.outputs[0],
            OutputDependency {
                variable: 1,
                dependencies: Some(vec![0])
            }
        );
        assert_eq!(
            md.outputs[1],
            OutputDependency {
                variable: 2,
                dependencies: Some(vec![])
            }
        );
        assert_eq!(md.default_experiment.unwrap().step_size, Some(0.01));
    }

    /// The reader's causality, variability and initial are the writer's types: every value the
    /// writer spells reads back as itself, and an unknown `initial` is an error naming it (seen
    /// failing with unknown values read as absent: "sometimes" was accepted).
    #[test]
    fn the_schema_types_are_shared_with_the_writer() {
        for &c in Causality::ALL {
            assert_eq!(Causality::parse(&c.to_string()), Some(c));
        }
        for &v in Variability::ALL {
            assert_eq!(Variability::parse(v.as_str()), Some(v));
        }
        let md = ModelDescription::parse(Path::new("md.xml"), SAMPLE).unwrap();
        assert_eq!(md.variable("x").unwrap().initial, Some(Initial::Exact));
        assert_eq!(md.variable("k").unwrap().initial, None);
        let text = SAMPLE.replace("initial=\"exact\"", "initial=\"sometimes\"");
        let e = ModelDescription::parse(Path::new("md.xml"), &text)
            .unwrap_err()
            .to_string();
        assert!(e.contains("variable \"x\": unknown initial \"sometimes\""), "{e}");
        assert!(e.starts_with("md.xml:11:"), "{e}");
    }

    /// One schema model: what the writer renders, in either version, the reader reads back as the
    /// same kinds, causalities, variabilities and value references (seen failing with the FMI 3.0
    /// reader mapping `Int32` to Int64: the Integer variable came back as Int64).
    #[test]
    fn the_writer_and_the_reader_share_the_value_kinds() {
        use model_description as w;
        static VARS: [w::ScalarVariable; 5] = [
            w::ScalarVariable::real("u", 1).input().start(0.0).unit("rad"),
            w::ScalarVariable::real("y", 2)
                .output()
                .unit("rad")
                .depends_on(&[1]),
            w::ScalarVariable::integer("n", 3).parameter().start_int(2),
            w::ScalarVariable::boolean("on", 4).parameter().start_bool(true),
            w::ScalarVariable::enumeration("law", 5, "Law")
                .parameter()
                .start_int(1),
        ];
        static LAW: [w::EnumerationType; 1] = [w::EnumerationType {
            name: "Law",
            items: &[("P", 1, "proportional"), ("PI", 2, "with integral")],
        }];
        let info = w::ModelInfo {
            model_name: "kinds",
            model_identifier: "kinds",
            description: "",
            author: "",
            version: "1",
            generation_tool: "test",
            variables: &VARS,
            enumeration_types: &LAW,
            real_types: &[],
            log_categories: w::STANDARD_LOG_CATEGORIES,
            default_experiment: w::DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                tolerance: None,
                step_size: 0.1,
            },
            capabilities: w::ModelCapabilities::DEFAULT,
            model_exchange: None,
        };
        for (xml, fmi3) in [
            (w::render(&info).unwrap(), false),
            (w::render_fmi3(&info).unwrap(), true),
        ] {
            let md = ModelDescription::parse(Path::new("kinds.xml"), &xml).unwrap();
            for v in &VARS {
                let r = md
                    .variable(v.name)
                    .unwrap_or_else(|| panic!("{} not read back", v.name));
                let kind = if fmi3 { v.kind().in_fmi3() } else { v.kind() };
                assert_eq!(
                    (r.var_type, r.causality, r.variability, r.value_reference),
                    (kind, v.causality, v.variability, v.value_reference),
                    "{} (FMI 3.0: {fmi3})",
                    v.name
                );
            }
        }
    }

    #[test]
    fn wrong_version_names_file_line_and_attribute() {
        let text = SAMPLE.replace("fmiVersion=\"2.0\"", "fmiVersion=\"4.0\"");
        let e = ModelDescription::parse(Path::new("some/md.xml"), &text).unwrap_err();
        assert_eq!((e.line, e.file.to_str().unwrap()), (2, "some/md.xml"));
        assert!(e.to_string().contains("fmiVersion"), "{e}");
        assert!(e.to_string().starts_with("some/md.xml:2:"), "{e}");
    }

    const SAMPLE3: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="all" instantiationToken="{tok}">
  <CoSimulation modelIdentifier="all" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" hasEventMode="true" mightReturnEarlyFromDoStep="true" fixedInternalStepSize="0.001"/>
  <TypeDefinitions>
    <EnumerationType name="Mode"><Item name="off" value="0"/><Item name="on" value="1"/></EnumerationType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" start="1" initial="exact"/>
    <Float64 name="der(x)" valueReference="2" derivative="1"/>
    <Float32 name="f" valueReference="3" causality="output" initial="exact" start="0.1"/>
    <Int8 name="i8" valueReference="4" causality="parameter" variability="fixed" start="-128"/>
    <UInt64 name="u64" valueReference="5" causality="output" initial="exact" start="18446744073709551615"/>
    <Boolean name="b" valueReference="6" causality="input" start="true"/>
    <String name="s" valueReference="7" causality="parameter" variability="fixed"><Start value="hi"/></String>
    <Binary name="bin" valueReference="8" causality="parameter" variability="fixed"><Start value="0aff"/></Binary>
    <Enumeration name="mode" valueReference="9" declaredType="Mode" causality="parameter" variability="fixed" start="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="3" dependencies="6"/>
    <Output valueReference="5"/>
    <ContinuousStateDerivative valueReference="2"/>
  </ModelStructure>
</fmiModelDescription>"#;

    /// FMI 3.0 reads into the same model: the types by element, dependencies and `derivative` by
    /// value reference turned into indices, the CS flags into Fmi3Facts, nothing unsupported.
    #[test]
    fn fmi3_descriptions_read_into_the_same_model() {
        let md = ModelDescription::parse(Path::new("md3.xml"), SAMPLE3).unwrap();
        assert_eq!((md.fmi_version, md.guid.as_str()), (FmiVersion::V3, "{tok}"));
        let f3 = md.fmi3.clone().unwrap();
        assert!(f3.co_simulation && f3.has_event_mode && f3.might_return_early && !f3.model_exchange);
        assert_eq!(f3.fixed_internal_step_size, Some(0.001));
        assert!(md.can_handle_variable_step && md.can_get_and_set_state);
        let ty = |n: &str| md.variable(n).unwrap().var_type;
        assert_eq!(
            [
                ty("x"),
                ty("f"),
                ty("i8"),
                ty("u64"),
                ty("b"),
                ty("s"),
                ty("bin"),
                ty("mode")
            ],
            [
                VarType::Real,
                VarType::Float32,
                VarType::Int8,
                VarType::UInt64,
                VarType::Boolean,
                VarType::String,
                VarType::Binary,
                VarType::Int64
            ]
        );
        assert_eq!(md.variable("f").unwrap().start, Some(Value::Float32(0.1)));
        assert_eq!(md.variable("i8").unwrap().start, Some(Value::Int(-128)));
        assert_eq!(
            md.variable("u64").unwrap().start,
            Some(Value::Int(u64::MAX.into()))
        );
        assert_eq!(md.variable("s").unwrap().start, Some(Value::String("hi".into())));
        assert_eq!(
            md.variable("bin").unwrap().start,
            Some(Value::Binary(vec![0x0a, 0xff]))
        );
        assert_eq!(md.variable("b").unwrap().variability, Variability::Discrete);
        assert_eq!(md.enumerations["Mode"][1], ("on".to_string(), 1));
        assert_eq!(
            md.outputs,
            [
                OutputDependency {
                    variable: 1,
                    dependencies: Some(vec![])
                },
                OutputDependency {
                    variable: 3,
                    dependencies: Some(vec![6])
                },
                OutputDependency {
                    variable: 5,
                    dependencies: None
                },
            ]
        );
        assert_eq!(md.derivatives, [2]);
        assert_eq!(md.variable("der(x)").unwrap().derivative, Some(2));
        assert!(md.unsupported().is_empty(), "{:?}", md.unsupported());
    }

    /// What the master does not do is named (seen failing with the clock check removed: the
    /// Clock variable passed), and value references are checked (seen failing with the
    /// dependencies taken as written: the unknown 66 passed).
    #[test]
    fn fmi3_features_the_master_does_not_do_are_named() {
        let with = |from: &str, to: &str| {
            let text = SAMPLE3.replace(from, to);
            ModelDescription::parse(Path::new("md3.xml"), &text)
                .unwrap()
                .unsupported()
                .join("; ")
        };
        let clock = with(
            "<Boolean name=\"b\"",
            "<Clock name=\"tick\" valueReference=\"99\" causality=\"input\" intervalVariability=\"constant\"/>\n    <Boolean name=\"b\"",
        );
        assert!(clock.contains("Clock variables (tick)"), "{clock}");
        let clocked = with(
            "name=\"b\" valueReference=\"6\"",
            "name=\"b\" valueReference=\"6\" clocks=\"99\"",
        );
        assert!(
            clocked.contains("clocked variables (attribute `clocks`: b)"),
            "{clocked}"
        );
        let array = with(
            "<Float64 name=\"x\" valueReference=\"1\" causality=\"output\" start=\"1\" initial=\"exact\"/>",
            "<Float64 name=\"x\" valueReference=\"1\" causality=\"output\" start=\"1 2\" initial=\"exact\"><Dimension start=\"2\"/></Float64>",
        );
        assert!(array.contains("array variables (<Dimension>: x)"), "{array}");
        let se = with("<CoSimulation ", "<ScheduledExecution ");
        assert!(se.contains("only Scheduled Execution"), "{se}");
        let tool = with(
            "modelIdentifier=\"all\"",
            "modelIdentifier=\"all\" needsExecutionTool=\"true\"",
        );
        assert!(
            tool.is_empty(),
            "needsExecutionTool alone is run, not refused: {tool}"
        );
        let e = ModelDescription::parse(
            Path::new("md3.xml"),
            &SAMPLE3.replace("dependencies=\"6\"", "dependencies=\"66\""),
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("no variable has value reference 66"),
            "{e}"
        );
        let e = ModelDescription::parse(
            Path::new("md3.xml"),
            &SAMPLE3.replace("start=\"-128\"", "start=\"-129\""),
        )
        .unwrap_err();
        assert!(e.to_string().contains("outside the range of Int8"), "{e}");
    }

    #[test]
    fn bad_value_reference_points_at_the_attribute() {
        let text = SAMPLE.replace(
            "name=\"k\" valueReference=\"3\"",
            "name=\"k\" valueReference=\"three\"",
        );
        let e = ModelDescription::parse(Path::new("md.xml"), &text).unwrap_err();
        assert_eq!(e.line, 12);
        assert!(
            e.message.contains("valueReference") && e.message.contains("three"),
            "{e}"
        );
    }

    #[test]
    fn a_variable_declared_twice_points_at_the_second_declaration() {
        let text = SAMPLE.replace(
            "name=\"k\" valueReference=\"3\"",
            "name=\"u\" valueReference=\"3\"",
        );
        let e = ModelDescription::parse(Path::new("md.xml"), &text).unwrap_err();
        assert_eq!(e.line, 12, "{e}");
        assert!(e.to_string().starts_with("md.xml:12:"), "{e}");
        assert!(e.message.contains("variable name \"u\" is declared twice"), "{e}");
    }

    #[test]
    fn cosimulation_capabilities_are_read() {
        let md = ModelDescription::parse(Path::new("md.xml"), SAMPLE).unwrap();
        assert!(!md.can_handle_variable_step && !md.can_get_and_set_state && !md.can_run_asynchronously);
        let text = SAMPLE.replace(
            "<CoSimulation modelIdentifier=\"gain\"/>",
            "<CoSimulation modelIdentifier=\"gain\" canHandleVariableCommunicationStepSize=\"true\" \
             canGetAndSetFMUstate=\"1\" canRunAsynchronuously=\"true\"/>",
        );
        let md = ModelDescription::parse(Path::new("md.xml"), &text).unwrap();
        assert!(md.can_handle_variable_step && md.can_get_and_set_state && md.can_run_asynchronously);
        let bad = SAMPLE.replace(
            "<CoSimulation modelIdentifier=\"gain\"/>",
            "<CoSimulation modelIdentifier=\"gain\" canGetAndSetFMUstate=\"yes\"/>",
        );
        let e = ModelDescription::parse(Path::new("md.xml"), &bad).unwrap_err();
        assert!(e.message.contains("canGetAndSetFMUstate"), "{e}");
    }

    #[test]
    fn dependency_out_of_range_is_rejected() {
        let text = SAMPLE.replace("dependencies=\"1\"", "dependencies=\"9\"");
        let e = ModelDescription::parse(Path::new("md.xml"), &text).unwrap_err();
        assert!(
            e.message.contains("dependencies") && e.message.contains('9'),
            "{e}"
        );
    }

    #[test]
    fn missing_cosimulation_and_malformed_xml() {
        let e = ModelDescription::parse(
            Path::new("md.xml"),
            &SAMPLE.replace("<CoSimulation modelIdentifier=\"gain\"/>", ""),
        )
        .unwrap_err();
        assert!(e.message.contains("CoSimulation"), "{e}");
        let e = ModelDescription::parse(Path::new("md.xml"), "<fmiModelDescription").unwrap_err();
        assert_eq!(e.line, 1);
    }
}
