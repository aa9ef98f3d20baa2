//! Writing SSP 1.0 archives of FMU systems in the subset that OMSimulator, libcosim and fmpy all read (see the issue):
//! `version="1.0"`, the standard prefixes, `type="application/x-fmu-sharedlibrary"` and
//! `implementation="CoSimulation"` on every component, every connector typed, only connected
//! connectors declared, no system-level bindings / prefix / LinearTransformation, and both vendor
//! step annotations (OMSimulator's on the system, OSP's in the DefaultExperiment).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};

use crate::fmu::archive::FmuArchive;
use crate::fmu::{Causality, ModelDescription, Value, VarType};
use crate::zip_writer::{Entry, write_zip};

const NS: &str = concat!(
    r#"xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" "#,
    r#"xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" "#,
    r#"xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" "#,
    r#"xmlns:oms="https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd" "#,
    r#"xmlns:osp="https://opensimulationplatform.com/xsd/OspModelDescription""#
);

/// A component to write: name, FMU path inside the archive, its connectors and its .ssv.
pub struct ComponentSpec<'a> {
    pub name: &'a str,
    pub source: String,
    pub connectors: Vec<(String, &'static str, VarType)>,
    /// Written to `resources/<name>.ssv` and bound with `source=`; empty = no binding.
    pub parameters: Vec<(String, Value)>,
}

pub struct SystemSpec<'a> {
    pub name: &'a str,
    pub components: Vec<ComponentSpec<'a>>,
    /// (start element, start connector, end element, end connector)
    pub connections: Vec<(&'a str, &'a str, &'a str, &'a str)>,
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// Escapes text for XML attribute values and content (`& < > " '`).
fn esc(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

/// xs:double in a round-trip form.
fn dbl(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "INF".into() } else { "-INF".into() }
    } else {
        format!("{v:?}")
    }
}

fn type_element(t: VarType) -> &'static str {
    match t {
        VarType::Real => "<ssc:Real/>",
        VarType::Integer => "<ssc:Integer/>",
        VarType::Boolean => "<ssc:Boolean/>",
        VarType::String => "<ssc:String/>",
        // SSP 1.0 requires a `name` on ssc:Enumeration; enumerations are exchanged as integers here.
        VarType::Enumeration => "<ssc:Integer/>",
        // SSP 1.0 has no other types: FMI 3.0's sized integers and Float32 are exchanged as these.
        VarType::Float32 => "<ssc:Real/>",
        VarType::Binary => "<ssc:Binary/>",
        VarType::Clock => "<ssc:Boolean/>",
        _ => "<ssc:Integer/>",
    }
}

pub fn ssv_path(component: &str) -> String {
    format!("resources/{component}.ssv")
}

/// The text of `SystemStructure.ssd`.
pub fn render_ssd(sys: &SystemSpec<'_>) -> String {
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        s,
        r#"<ssd:SystemStructureDescription {NS} version="1.0" name="{}">"#,
        esc(sys.name)
    );
    let _ = writeln!(s, r#"  <ssd:System name="{}">"#, esc(sys.name));
    let _ = writeln!(s, "    <ssd:Elements>");
    for c in &sys.components {
        let _ = writeln!(
            s,
            r#"      <ssd:Component name="{}" type="application/x-fmu-sharedlibrary" source="{}" implementation="CoSimulation">"#,
            esc(c.name),
            esc(&c.source)
        );
        let _ = writeln!(s, "        <ssd:Connectors>");
        for (name, kind, t) in &c.connectors {
            let _ = writeln!(
                s,
                r#"          <ssd:Connector name="{}" kind="{kind}">{}</ssd:Connector>"#,
                esc(name),
                type_element(*t)
            );
        }
        let _ = writeln!(s, "        </ssd:Connectors>");
        if !c.parameters.is_empty() {
            let _ = writeln!(s, "        <ssd:ParameterBindings>");
            let _ = writeln!(
                s,
                r#"          <ssd:ParameterBinding type="application/x-ssp-parameter-set" source="{}"/>"#,
                ssv_path(c.name)
            );
            let _ = writeln!(s, "        </ssd:ParameterBindings>");
        }
        let _ = writeln!(s, "      </ssd:Component>");
    }
    let _ = writeln!(s, "    </ssd:Elements>");
    let _ = writeln!(s, "    <ssd:Connections>");
    for (se, sc, ee, ec) in &sys.connections {
        let _ = writeln!(
            s,
            r#"      <ssd:Connection startElement="{}" startConnector="{}" endElement="{}" endConnector="{}"/>"#,
            esc(se),
            esc(sc),
            esc(ee),
            esc(ec)
        );
    }
    let _ = writeln!(s, "    </ssd:Connections>");
    let _ = writeln!(s, "    <ssd:Annotations>");
    let _ = writeln!(s, r#"      <ssc:Annotation type="org.openmodelica">"#);
    let _ = writeln!(s, "        <oms:Annotations>");
    let _ = writeln!(s, "          <oms:SimulationInformation>");
    let _ = writeln!(
        s,
        r#"            <oms:FixedStepMaster description="oms-ma" stepSize="{}"/>"#,
        dbl(sys.step_size)
    );
    let _ = writeln!(s, "          </oms:SimulationInformation>");
    let _ = writeln!(s, "        </oms:Annotations>");
    let _ = writeln!(s, "      </ssc:Annotation>");
    let _ = writeln!(s, "    </ssd:Annotations>");
    let _ = writeln!(s, "  </ssd:System>");
    let _ = writeln!(
        s,
        r#"  <ssd:DefaultExperiment startTime="{}" stopTime="{}">"#,
        dbl(sys.start_time),
        dbl(sys.stop_time)
    );
    let _ = writeln!(s, "    <ssd:Annotations>");
    // libcosim reads the step from osp:Algorithm/osp:FixedStepAlgorithm and refuses a bare one
    // ("No such node (osp:Algorithm)").
    let _ = writeln!(s, r#"      <ssc:Annotation type="com.opensimulationplatform">"#);
    let _ = writeln!(s, "        <osp:Algorithm>");
    let _ = writeln!(
        s,
        r#"          <osp:FixedStepAlgorithm baseStepSize="{}"/>"#,
        dbl(sys.step_size)
    );
    let _ = writeln!(s, "        </osp:Algorithm>");
    let _ = writeln!(s, "      </ssc:Annotation>");
    let _ = writeln!(s, "    </ssd:Annotations>");
    let _ = writeln!(s, "  </ssd:DefaultExperiment>");
    let _ = writeln!(s, "</ssd:SystemStructureDescription>");
    s
}

/// The text of a `.ssv` parameter set.
pub fn render_ssv(name: &str, parameters: &[(String, Value)]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        s,
        r#"<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="{}">"#,
        esc(name)
    );
    let _ = writeln!(s, "  <ssv:Parameters>");
    for (n, v) in parameters {
        let value = match v {
            Value::Real(x) => format!(r#"<ssv:Real value="{}"/>"#, dbl(*x)),
            Value::Integer(i) => format!(r#"<ssv:Integer value="{i}"/>"#),
            Value::Boolean(b) => format!(r#"<ssv:Boolean value="{b}"/>"#),
            Value::String(t) => format!(r#"<ssv:String value="{}"/>"#, esc(t)),
            Value::Float32(x) => format!(r#"<ssv:Real value="{}"/>"#, dbl(f64::from(*x))),
            Value::Int(i) => format!(r#"<ssv:Integer value="{i}"/>"#),
            Value::Binary(b) => format!(r#"<ssv:String value="{}"/>"#, Value::Binary(b.clone())),
        };
        let _ = writeln!(
            s,
            r#"    <ssv:Parameter name="{}">{value}</ssv:Parameter>"#,
            esc(n)
        );
    }
    let _ = writeln!(s, "  </ssv:Parameters>");
    let _ = writeln!(s, "</ssv:ParameterSet>");
    s
}

/// One component of a system to write with [`write_system_ssp`]: its instance name, the FMU file
/// to embed, and the parameter values to bind in its `.ssv` (none: no binding).
pub struct SspComponent<'a> {
    pub name: &'a str,
    pub fmu: &'a Path,
    pub parameters: Vec<(String, Value)>,
}

/// Check a binding against the FMU's variables and adapt its type (Integer for an Enumeration and a
/// Real given as Integer), so a renamed variable fails here and not in another tool.
fn checked_binding(
    md: &ModelDescription,
    instance: &str,
    name: &str,
    value: &Value,
) -> Result<(String, Value)> {
    let Some(var) = md.variable(name) else {
        bail!("the {instance} FMU has no variable \"{name}\" (bound in the .ssp)")
    };
    let v = match (var.var_type, value) {
        (VarType::Real, Value::Integer(i)) => Value::Real(*i as f64),
        (VarType::Real, Value::Real(_))
        | (VarType::Integer | VarType::Enumeration, Value::Integer(_))
        | (VarType::Boolean, Value::Boolean(_)) => value.clone(),
        (t, v) => bail!("\"{instance}.{name}\" is {t}, the binding gives {v}"),
    };
    Ok((name.to_string(), v))
}

/// The connectors a component needs: each connection end on it, checked against its FMU (the
/// variable exists and has the causality the connection needs).
fn connectors_of(
    name: &str,
    fmu: &Path,
    md: &ModelDescription,
    connections: &[(&str, &str, &str, &str)],
) -> Result<Vec<(String, &'static str, VarType)>> {
    let mut connectors = Vec::new();
    for (se, sc, ee, ec) in connections {
        let (var, kind, want) = if *se == name {
            (*sc, "output", Causality::Output)
        } else if *ee == name {
            (*ec, "input", Causality::Input)
        } else {
            continue;
        };
        let v = md.variable(var).with_context(|| {
            format!(
                "{}: no variable \"{var}\" (connected in the system)",
                fmu.display()
            )
        })?;
        if v.causality != want {
            bail!(
                "{}: \"{var}\" is {}, the connection needs an {want}",
                fmu.display(),
                v.causality
            );
        }
        connectors.push((var.to_string(), kind, v.var_type));
    }
    Ok(connectors)
}

/// Write an SSP 1.0 archive of a system of FMUs: `SystemStructure.ssd`, `resources/<fmu file>`
/// for each component and `resources/<component>.ssv` for its bindings. Connections are
/// (start element, start connector, end element, end connector); every connector and binding is
/// checked against the FMU's `modelDescription.xml` first. Byte-reproducible (fixed timestamps
/// and order).
pub fn write_system_ssp(
    name: &str,
    components: &[SspComponent<'_>],
    connections: &[(&str, &str, &str, &str)],
    (start_time, stop_time, step_size): (f64, f64, f64),
    out: &Path,
) -> Result<()> {
    let mut specs = Vec::new();
    for c in components {
        let fmu = FmuArchive::open(c.fmu)?;
        let md = &fmu.model_description;
        let parameters = c
            .parameters
            .iter()
            .map(|(n, v)| checked_binding(md, c.name, n, v))
            .collect::<Result<Vec<_>>>()?;
        let file = c
            .fmu
            .file_name()
            .context("FMU path has no file name")?
            .to_string_lossy()
            .into_owned();
        specs.push(ComponentSpec {
            name: c.name,
            source: format!("resources/{file}"),
            connectors: connectors_of(c.name, c.fmu, md, connections)?,
            parameters,
        });
    }
    let spec = SystemSpec {
        name,
        components: specs,
        connections: connections.to_vec(),
        start_time,
        stop_time,
        step_size,
    };
    let entry = |path: String, data: Vec<u8>| Entry {
        // An .fmu is already a deflated zip: store it as is, so readers inflate it only once.
        stored: path.ends_with(".fmu"),
        path,
        data,
        executable: false,
    };
    let mut entries = vec![entry(
        "SystemStructure.ssd".into(),
        render_ssd(&spec).into_bytes(),
    )];
    for (c, component) in spec.components.iter().zip(components) {
        let bytes = std::fs::read(component.fmu)
            .with_context(|| format!("cannot read {}", component.fmu.display()))?;
        entries.push(entry(c.source.clone(), bytes));
        if !c.parameters.is_empty() {
            entries.push(entry(
                ssv_path(c.name),
                render_ssv(c.name, &c.parameters).into_bytes(),
            ));
        }
    }
    write_zip(&entries, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ssp::reader::{parse_ssd, read_ssv};

    fn spec() -> SystemSpec<'static> {
        SystemSpec {
            name: "loop",
            components: vec![
                ComponentSpec {
                    name: "a",
                    source: "resources/a.fmu".into(),
                    connectors: vec![("y".into(), "output", VarType::Real)],
                    parameters: vec![("k".into(), Value::Real(1e-7)), ("n".into(), Value::Integer(3))],
                },
                ComponentSpec {
                    name: "b",
                    source: "resources/b.fmu".into(),
                    connectors: vec![("u".into(), "input", VarType::Real)],
                    parameters: vec![],
                },
            ],
            connections: vec![("a", "y", "b", "u")],
            start_time: 0.0,
            stop_time: 20.0,
            step_size: 0.01,
        }
    }

    #[test]
    fn what_is_written_reads_back() {
        let dir = tempfile::tempdir().unwrap();
        let s = spec();
        std::fs::create_dir_all(dir.path().join("resources")).unwrap();
        std::fs::write(
            dir.path().join(ssv_path("a")),
            render_ssv("a", &s.components[0].parameters),
        )
        .unwrap();
        let text = render_ssd(&s);
        let sys = parse_ssd(Path::new("x.ssd"), &text, dir.path()).unwrap();
        assert_eq!(sys.components.len(), 2);
        assert_eq!(
            sys.components[0].parameters,
            vec![("k".into(), Value::Real(1e-7)), ("n".into(), Value::Integer(3))]
        );
        assert_eq!(sys.components[1].connectors[0].var_type, Some(VarType::Real));
        assert_eq!(sys.connections[0].end_connector, "u");
        assert_eq!(sys.default_experiment.step_size, Some(0.01));
        assert_eq!(sys.default_experiment.stop_time, Some(20.0));
        assert_eq!(read_ssv(&dir.path().join("resources/a.ssv")).unwrap().len(), 2);
        for needle in [
            "version=\"1.0\"",
            "implementation=\"CoSimulation\"",
            "oms:FixedStepMaster",
            "<osp:Algorithm>\n          <osp:FixedStepAlgorithm baseStepSize=\"0.01\"/>\n        </osp:Algorithm>",
        ] {
            assert!(text.contains(needle), "{needle}");
        }
        assert!(!text.contains("LinearTransformation") && !text.contains("prefix="));
    }

    #[test]
    fn unknown_element_in_connection_is_an_error_with_position() {
        let mut s = spec();
        s.components[0].parameters.clear();
        let text = render_ssd(&s).replace("endElement=\"b\"", "endElement=\"c\"");
        let e = parse_ssd(Path::new("x.ssd"), &text, Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("x.ssd:") && e.contains("unknown element \"c\""),
            "{e}"
        );
    }
}
