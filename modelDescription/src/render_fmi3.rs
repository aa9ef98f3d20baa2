//! Renders the same variable table as an FMI 3.0 `modelDescription.xml` (`fmiVersion="3.0"`):
//! `<ModelExchange>` (when the table offers it) and `<CoSimulation>` with FMI 3.0's attribute
//! names, `<Float64>`/`<Int32>`/`<Boolean>`/`<String>`/`<Enumeration>` variables, units, type
//! definitions, log categories and the DefaultExperiment as in FMI 2.0, and a `<ModelStructure>`
//! of `<Output>`, `<ContinuousStateDerivative>`, `<InitialUnknown>` and `<EventIndicator>`
//! elements that name variables by value reference.
//!
//! - `instantiationToken` is the FMI 2.0 GUID of the same table ([`crate::guid`]): one table,
//!   one identity, whichever version an importer reads.
//! - FMI 3.0 wants exactly one independent variable; the tables, written for FMI 2.0, have none,
//!   so a `time` variable is added (`causality="independent"`) with the value reference
//!   [`fmi3_time_value_reference`], which the `fmi3` adapter serves.
//! - The event indicators are the table's `event_indicator` variables (local continuous Reals);
//!   a table that offers Model Exchange must declare as many as it counts.
//! - Which initial unknowns there are follows the same rule as FMI 2.0 (`is_initial_unknown`),
//!   written without dependencies, for the same reason.

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, Event};

use crate::float::xs_double;
use crate::render::{
    Attrs, RenderError, Xml, flag, is_initial_unknown, push_nonempty, push_opt, write_default_experiment,
    write_log_categories, write_units,
};
use crate::rules::{causality_name, effective_initial, initial_name, variability_name};
use crate::units::used_units;
use crate::{AdapterCapabilities, Causality, Dependencies, ModelInfo, ScalarVariable, VarType};

/// The value reference of the independent variable `time` that the FMI 3.0 description adds:
/// 0 if the table leaves it free, else one past the largest value reference of the table.
pub fn fmi3_time_value_reference(info: &ModelInfo) -> u32 {
    if info.variables.iter().all(|v| v.value_reference != 0) {
        0
    } else {
        info.variables
            .iter()
            .map(|v| v.value_reference)
            .max()
            .unwrap_or(0)
            + 1
    }
}

/// The complete FMI 3.0 `modelDescription.xml` of `info`.
pub fn render_fmi3(info: &ModelInfo) -> Result<String, RenderError> {
    let units = used_units(info)?;
    crate::validate(info).map_err(RenderError::Invalid)?;
    if let Some(me) = info.model_exchange {
        let declared = info.event_indicator_variables().count();
        if declared != me.number_of_event_indicators {
            return Err(RenderError::Invalid(vec![format!(
                "FMI 3.0 Model Exchange needs a variable for each of the {} event indicators; the table declares {declared} \
                 (mark them with ScalarVariable::event_indicator())",
                me.number_of_event_indicators
            )]));
        }
    }
    let mut xml = Xml {
        writer: Writer::new_with_indent(Vec::new(), b' ', 2),
    };
    xml.writer
        .write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let mut root: Attrs = vec![
        ("fmiVersion", "3.0".to_owned()),
        ("modelName", info.model_name.to_owned()),
        ("instantiationToken", crate::guid(info)),
    ];
    push_nonempty(&mut root, "description", info.description);
    push_nonempty(&mut root, "author", info.author);
    push_nonempty(&mut root, "version", info.version);
    push_nonempty(&mut root, "generationTool", info.generation_tool);
    root.push(("variableNamingConvention", "flat".to_owned()));
    xml.start("fmiModelDescription", root)?;
    write_interfaces(&mut xml, info)?;
    write_units(&mut xml, &units)?;
    write_type_definitions(&mut xml, info)?;
    write_log_categories(&mut xml, info)?;
    write_default_experiment(&mut xml, info)?;
    write_model_variables(&mut xml, info)?;
    write_model_structure(&mut xml, info)?;
    xml.end("fmiModelDescription")?;
    let mut bytes = xml.writer.into_inner();
    bytes.push(b'\n');
    String::from_utf8(bytes).map_err(|e| RenderError::Xml(e.to_string()))
}

/// The attributes FMI 3.0's `<ModelExchange>` and `<CoSimulation>` share (fmi3InterfaceType.xsd).
fn common_interface_attributes(info: &ModelInfo) -> Attrs {
    let c = &info.capabilities;
    let a = AdapterCapabilities::FMI2;
    vec![
        ("modelIdentifier", info.model_identifier.to_owned()),
        ("needsExecutionTool", flag(c.needs_execution_tool)),
        (
            "canBeInstantiatedOnlyOncePerProcess",
            flag(c.can_be_instantiated_only_once_per_process),
        ),
        ("canGetAndSetFMUState", flag(a.can_get_and_set_fmu_state)),
        ("canSerializeFMUState", flag(a.can_serialize_fmu_state)),
        (
            "providesDirectionalDerivatives",
            flag(c.provides_directional_derivative),
        ),
        // The adapter serves fmi3GetAdjointDerivative through the same `Jacobian`.
        (
            "providesAdjointDerivatives",
            flag(c.provides_directional_derivative),
        ),
    ]
}

fn write_interfaces(xml: &mut Xml, info: &ModelInfo) -> Result<(), RenderError> {
    if let Some(me) = info.model_exchange {
        let mut attrs = common_interface_attributes(info);
        attrs.push((
            "needsCompletedIntegratorStep",
            flag(!me.completed_integrator_step_not_needed),
        ));
        xml.empty("ModelExchange", attrs)?;
    }
    let c = &info.capabilities;
    let mut attrs = common_interface_attributes(info);
    attrs.extend([
        (
            "canHandleVariableCommunicationStepSize",
            flag(c.can_handle_variable_communication_step_size),
        ),
        ("maxOutputDerivativeOrder", "0".to_owned()),
        ("hasEventMode", flag(false)),
        ("providesIntermediateUpdate", flag(false)),
        ("canReturnEarlyAfterIntermediateUpdate", flag(false)),
    ]);
    xml.empty("CoSimulation", attrs)
}

fn write_type_definitions(xml: &mut Xml, info: &ModelInfo) -> Result<(), RenderError> {
    if info.real_types.is_empty() && info.enumeration_types.is_empty() {
        return Ok(());
    }
    xml.start("TypeDefinitions", vec![])?;
    for t in info.real_types {
        let mut attrs = vec![("name", t.name.to_owned())];
        push_nonempty(&mut attrs, "quantity", t.quantity);
        attrs.push(("unit", t.unit.to_owned()));
        push_opt(&mut attrs, "displayUnit", t.display_unit, str::to_owned);
        xml.empty("Float64Type", attrs)?;
    }
    for t in info.enumeration_types {
        xml.start("EnumerationType", vec![("name", t.name.to_owned())])?;
        for (name, value, description) in t.items {
            let mut attrs = vec![("name", (*name).to_owned()), ("value", value.to_string())];
            push_nonempty(&mut attrs, "description", description);
            xml.empty("Item", attrs)?;
        }
        xml.end("EnumerationType")?;
    }
    xml.end("TypeDefinitions")
}

fn write_model_variables(xml: &mut Xml, info: &ModelInfo) -> Result<(), RenderError> {
    xml.start("ModelVariables", vec![])?;
    xml.empty(
        "Float64",
        vec![
            ("name", "time".to_owned()),
            ("valueReference", fmi3_time_value_reference(info).to_string()),
            ("description", "Simulation time".to_owned()),
            ("causality", "independent".to_owned()),
            ("variability", "continuous".to_owned()),
        ],
    )?;
    for v in info.variables {
        write_variable(xml, v)?;
    }
    xml.end("ModelVariables")
}

fn write_variable(xml: &mut Xml, v: &ScalarVariable) -> Result<(), RenderError> {
    let mut attrs = vec![
        ("name", v.name.to_owned()),
        ("valueReference", v.value_reference.to_string()),
    ];
    push_nonempty(&mut attrs, "description", v.description);
    attrs.push(("causality", causality_name(v.causality).to_owned()));
    attrs.push(("variability", variability_name(v.variability).to_owned()));
    push_opt(
        &mut attrs,
        "initial",
        effective_initial(v.causality, v.variability, v.initial),
        |i| initial_name(i).to_owned(),
    );
    let element = match v.var_type {
        VarType::Real {
            start,
            unit,
            display_unit,
            min,
            max,
            declared_type,
        } => {
            push_opt(&mut attrs, "declaredType", declared_type, str::to_owned);
            push_opt(&mut attrs, "unit", unit, str::to_owned);
            push_opt(&mut attrs, "displayUnit", display_unit, str::to_owned);
            push_opt(&mut attrs, "min", min, xs_double);
            push_opt(&mut attrs, "max", max, xs_double);
            push_opt(&mut attrs, "start", start, xs_double);
            push_opt(&mut attrs, "derivative", v.derivative_of, |vr| vr.to_string());
            "Float64"
        }
        VarType::Integer { start, min, max } => {
            push_opt(&mut attrs, "min", min, |x| x.to_string());
            push_opt(&mut attrs, "max", max, |x| x.to_string());
            push_opt(&mut attrs, "start", start, |x| x.to_string());
            "Int32"
        }
        VarType::Boolean { start } => {
            push_opt(&mut attrs, "start", start, flag);
            "Boolean"
        }
        VarType::String { start } => {
            // FMI 3.0: a String's start value is a child element.
            xml.start("String", attrs)?;
            if let Some(s) = start {
                xml.empty("Start", vec![("value", s.to_owned())])?;
            }
            return xml.end("String");
        }
        VarType::Enumeration { declared_type, start } => {
            attrs.push(("declaredType", declared_type.to_owned()));
            push_opt(&mut attrs, "start", start, |x| x.to_string());
            "Enumeration"
        }
    };
    xml.empty(element, attrs)
}

/// Declared dependencies as sorted value references; `None` for "unknown" (attribute omitted).
fn dependencies(v: &ScalarVariable) -> Option<String> {
    match v.dependencies {
        Dependencies::Unknown => None,
        Dependencies::On(vrs) => {
            let mut vrs = vrs.to_vec();
            vrs.sort_unstable();
            Some(vrs.iter().map(u32::to_string).collect::<Vec<_>>().join(" "))
        }
    }
}

fn write_model_structure(xml: &mut Xml, info: &ModelInfo) -> Result<(), RenderError> {
    type Entry = (&'static str, Attrs);
    let mut entries: Vec<Entry> = Vec::new();
    let with_deps = |v: &ScalarVariable, deps: bool| {
        let mut attrs = vec![("valueReference", v.value_reference.to_string())];
        if deps {
            push_opt(&mut attrs, "dependencies", dependencies(v), |d| d);
        }
        attrs
    };
    // XSD order: Output*, ContinuousStateDerivative*, ClockedState*, InitialUnknown*, EventIndicator*.
    for v in info.variables.iter().filter(|v| v.causality == Causality::Output) {
        entries.push(("Output", with_deps(v, true)));
    }
    for v in info.variables.iter().filter(|v| v.derivative_of.is_some()) {
        entries.push(("ContinuousStateDerivative", with_deps(v, true)));
    }
    for v in info.variables.iter().filter(|v| is_initial_unknown(info, v)) {
        entries.push(("InitialUnknown", with_deps(v, false)));
    }
    if info.model_exchange.is_some() {
        for v in info.event_indicator_variables() {
            entries.push(("EventIndicator", with_deps(v, false)));
        }
    }
    if entries.is_empty() {
        return xml.empty("ModelStructure", vec![]);
    }
    xml.start("ModelStructure", vec![])?;
    for (element, attrs) in entries {
        xml.empty(element, attrs)?;
    }
    xml.end("ModelStructure")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ScalarVariable as SV;
    use crate::test_model::SMALL;

    /// Every type of the table in FMI 3.0 form, with the added `time`. Seen to fail with the
    /// String start written as an attribute (FMI 2.0's form, which the FMI 3.0 XSD rejects).
    #[test]
    fn every_variable_type_renders_in_fmi3_form() {
        let xml = render_fmi3(&SMALL).unwrap();
        assert!(xml.starts_with(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"3.0\""
        ));
        assert!(xml.contains(&format!("instantiationToken=\"{}\"", crate::guid(&SMALL))));
        assert!(xml.contains(
            "<Float64 name=\"time\" valueReference=\"0\" description=\"Simulation time\" causality=\"independent\" \
             variability=\"continuous\"/>"
        ));
        assert!(xml.contains("<Float64 name=\"u\" valueReference=\"1\""), "{xml}");
        assert!(xml.contains("<Int32 name=\"n\" valueReference=\"8\""));
        assert!(xml.contains("<Boolean name=\"flag\" valueReference=\"7\""));
        assert!(xml.contains("<Enumeration name=\"mode\" valueReference=\"5\""));
        assert!(xml.contains("declaredType=\"Mode\" start=\"2\"/>"));
        assert!(
            xml.contains("<Start value=\"a &quot;quoted&quot; label\"/>\n    </String>"),
            "{xml}"
        );
        assert!(
            xml.contains("<Float64Type name=\"Angle\" quantity=\"Angle\" unit=\"rad\" displayUnit=\"deg\"/>")
        );
        assert!(xml.contains("<EnumerationType name=\"Mode\">"));
        // Dependencies by value reference; no <ModelExchange> without it in the table.
        assert!(xml.contains("<Output valueReference=\"2\" dependencies=\"1\"/>"));
        assert!(!xml.contains("<ModelExchange"));
        assert!(xml.contains("hasEventMode=\"false\""));
    }

    /// A Model Exchange table: its derivatives name their states by value reference, and it
    /// needs a variable per event indicator. Seen to fail with the count check removed.
    #[test]
    fn model_exchange_needs_event_indicator_variables() {
        static VARS: [SV; 3] = [
            SV::real("x", 1).output().depends_on(&[]),
            SV::real("der(x)", 2).derivative_of(1).depends_on(&[1]),
            SV::real("z", 3).event_indicator(),
        ];
        let me = Some(crate::ModelExchangeInfo {
            number_of_event_indicators: 1,
            completed_integrator_step_not_needed: true,
        });
        let info = ModelInfo {
            variables: &VARS,
            model_exchange: me,
            ..SMALL
        };
        let xml = render_fmi3(&info).unwrap();
        assert!(xml.contains("<Float64 name=\"der(x)\" valueReference=\"2\" causality=\"local\" variability=\"continuous\" initial=\"calculated\" derivative=\"1\"/>"), "{xml}");
        assert!(xml.contains("<ContinuousStateDerivative valueReference=\"2\" dependencies=\"1\"/>"));
        assert!(xml.contains("<EventIndicator valueReference=\"3\"/>"));
        assert!(xml.contains("needsCompletedIntegratorStep=\"false\""));
        // FMI 2.0 leaves the indicator out.
        assert!(!crate::render(&info).unwrap().contains("name=\"z\""));
        let without = ModelInfo {
            variables: &VARS[..2],
            ..info
        };
        let e = render_fmi3(&without).unwrap_err().to_string();
        assert!(
            e.contains("needs a variable for each of the 1 event indicators"),
            "{e}"
        );
        static LATE: [SV; 3] = [
            SV::real("z", 3).event_indicator(),
            SV::real("x", 1).output().depends_on(&[]),
            SV::real("der(x)", 2).derivative_of(1),
        ];
        let problems = crate::validate(&ModelInfo {
            variables: &LATE,
            ..info
        })
        .unwrap_err();
        assert!(
            problems
                .iter()
                .any(|p| p.contains("event indicators are the last")),
            "{problems:?}"
        );
    }
}
