//! Turning a scenario and a loaded system into a checked run plan: every name resolved to a value
//! reference, every type and causality checked, the exchange order computed, all before any FMU is
//! instantiated. Errors from the scenario point at its line and key.

use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;

use anyhow::{Result, anyhow, bail};

use crate::algorithm::{Exchange, Link, exchange_order};
use crate::fmu::{Causality, Fmu, ModelDescription, Value, VarType, Variability};
use crate::scenario::{InputSchedule, Record, ScenarioFile, split_name, toml_to_value};
use crate::ssp::{SystemStructure, read_ssv};
use crate::system::LoadedSystem;

/// A value to set before initialisation (parameters) or in initialisation mode (inputs).
#[derive(Debug, Clone)]
pub struct Setting {
    pub name: String,
    pub vr: u32,
    pub value: Value,
    pub causality: Causality,
    /// The variable's type (which C function sets it).
    pub ty: VarType,
}

pub struct InstancePlan {
    pub name: String,
    pub fmu: Arc<Fmu>,
    pub settings: Vec<Setting>,
}

/// A scheduled Real input.
pub struct ScheduledInput {
    pub instance: usize,
    pub vr: u32,
    pub schedule: InputSchedule,
}

/// Recorded variables of one instance and one type, stored in columns `columns`.
pub struct RecordGroup {
    pub instance: usize,
    pub api: VarType,
    pub vrs: Vec<u32>,
    pub columns: Range<usize>,
}

pub struct Plan {
    pub instances: Vec<InstancePlan>,
    pub start_time: f64,
    pub step: f64,
    pub n_steps: u64,
    pub exchanges: Vec<Exchange>,
    pub n_slots: usize,
    pub inputs: Vec<ScheduledInput>,
    pub record: Vec<RecordGroup>,
    pub columns: Vec<String>,
}

impl Plan {
    pub fn stop_time(&self) -> f64 {
        self.start_time + self.n_steps as f64 * self.step
    }
}

/// An extra override (from the command line or the paper study), applied last.
#[derive(Debug, Clone)]
pub struct Override {
    pub instance: String,
    pub variable: String,
    pub value: Value,
}

impl std::str::FromStr for Override {
    type Err = String;
    /// `instance.variable=value`; the value is read as TOML (`4`, `0.5`, `true`, `"text"`).
    fn from_str(s: &str) -> Result<Self, String> {
        let (lhs, rhs) = s
            .split_once('=')
            .ok_or_else(|| format!("`{s}`: expected instance.variable=value"))?;
        let (i, v) = split_name(lhs.trim()).ok_or_else(|| format!("`{lhs}`: expected instance.variable"))?;
        let rhs = rhs.trim();
        let table: toml::Table = format!("v = {rhs}")
            .parse()
            .or_else(|_| format!("v = \"{rhs}\"").parse())
            .map_err(|e| format!("`{rhs}`: {e}"))?;
        let value = toml_to_value(&table["v"])?;
        Ok(Self {
            instance: i.to_string(),
            variable: v.to_string(),
            value,
        })
    }
}

/// Make `value` fit variable `name` (enumeration item names become integers), then check it can be set.
pub fn resolve_setting(md: &ModelDescription, instance: &str, name: &str, value: &Value) -> Result<Setting> {
    let mut value = value.clone();
    if let (Some(var), Value::String(item)) = (md.variable(name), &value) {
        if var.var_type == VarType::Enumeration {
            let items = var.declared_type.as_ref().and_then(|t| md.enumerations.get(t));
            let found = items
                .and_then(|it| it.iter().find(|(n, _)| n == item))
                .map(|(_, v)| *v);
            value = Value::Integer(found.ok_or_else(|| {
                let names: Vec<&str> = items.into_iter().flatten().map(|(n, _)| n.as_str()).collect();
                anyhow!(
                    "\"{instance}.{name}\" has no enumeration item \"{item}\" (items: {})",
                    names.join(", ")
                )
            })?);
        }
    }
    // FMI 3.0's other numeric types take the scenario's integers and reals (checked for range).
    if let Some(var) = md.variable(name) {
        match (var.var_type, &value) {
            (VarType::Float32, Value::Real(x)) => value = Value::Float32(*x as f32),
            (VarType::Float32, Value::Integer(i)) => value = Value::Float32(*i as f32),
            (t, Value::Integer(i)) if t.integer_range().is_some() && t.api() != VarType::Integer => {
                value = Value::Int(i128::from(*i))
            }
            _ => {}
        }
        if let (Some((lo, hi)), Value::Int(i)) = (var.var_type.integer_range(), &value) {
            if *i < lo || *i > hi {
                bail!(
                    "\"{instance}.{name}\" is of type {}, whose range {lo} ..= {hi} does not hold {i}",
                    var.var_type
                );
            }
        }
    }
    let (vr, ty) = settable(md, instance, name, &value)?;
    if let (VarType::Real, Value::Integer(i)) = (ty, &value) {
        value = Value::Real(*i as f64);
    }
    let causality = md.variable(name).expect("checked by settable").causality;
    Ok(Setting {
        name: name.to_string(),
        vr,
        value,
        causality,
        ty,
    })
}

/// Put `s` into `settings`, replacing an earlier value for the same variable (later wins).
fn upsert(settings: &mut Vec<Setting>, s: Setting) {
    match settings.iter_mut().find(|x| x.vr == s.vr && x.name == s.name) {
        Some(x) => *x = s,
        None => settings.push(s),
    }
}

pub fn build_plan(system: &LoadedSystem, sc: &ScenarioFile, overrides: &[Override]) -> Result<Plan> {
    let scen = &sc.scenario;
    let comps = &system.structure.components;
    let mds: Vec<&ModelDescription> = system.fmus.iter().map(|f| f.model_description()).collect();
    let names = system.instance_names();
    let known = names.join(", ");
    let instance_at = |name: &str, span: Range<usize>, key: &str| -> Result<usize> {
        system.index_of(name).ok_or_else(|| {
            sc.error(
                span,
                format!("key `{key}`: the system has no instance \"{name}\" (instances: {known})"),
            )
            .into()
        })
    };

    // Settings: SSP bindings, then parameter files, then the scenario's table, then the seed, then overrides.
    let mut settings: Vec<Vec<Setting>> = vec![Vec::new(); comps.len()];
    for (i, c) in comps.iter().enumerate() {
        for (n, v) in &c.parameters {
            let s = resolve_setting(mds[i], &c.name, n, v).map_err(|e| {
                anyhow!(
                    "{}: parameter binding of component \"{}\": {e}",
                    system.structure.at(c.line),
                    c.name
                )
            })?;
            upsert(&mut settings[i], s);
        }
    }
    for pf in &scen.parameter_files {
        let i = instance_at(
            pf.instance.get_ref(),
            pf.instance.span(),
            "parameter_files.instance",
        )?;
        let path = sc.resolve(pf.file.get_ref());
        let values = read_ssv(&path)
            .map_err(|e| sc.error(pf.file.span(), format!("key `parameter_files.file`: {e:#}")))?;
        for (n, v) in values {
            let s = resolve_setting(mds[i], names[i], &n, &v)
                .map_err(|e| sc.error(pf.file.span(), format!("parameter file {}: {e}", path.display())))?;
            upsert(&mut settings[i], s);
        }
    }
    for (inst, table) in &scen.parameters {
        let i = instance_at(
            inst.get_ref(),
            inst.span(),
            &format!("parameters.{}", inst.get_ref()),
        )?;
        for (var, val) in table {
            let key = format!("parameters.{}.{}", inst.get_ref(), var.get_ref());
            let v = toml_to_value(val.get_ref())
                .map_err(|e| sc.error(val.span(), format!("key `{key}`: {e}")))?;
            let s = resolve_setting(mds[i], inst.get_ref(), var.get_ref(), &v)
                .map_err(|e| sc.error(var.span(), format!("key `{key}`: {e}")))?;
            upsert(&mut settings[i], s);
        }
    }
    if let Some(seed) = &scen.seed {
        let v = Value::Integer(*seed.get_ref() as i32);
        for i in 0..comps.len() {
            if mds[i].variable("seed").is_some() {
                let s = resolve_setting(mds[i], names[i], "seed", &v)
                    .map_err(|e| sc.error(seed.span(), format!("key `seed`: {e}")))?;
                upsert(&mut settings[i], s);
            }
        }
    }
    for o in overrides {
        let i = system.index_of(&o.instance).ok_or_else(|| {
            anyhow!(
                "override {}.{}: the system has no instance \"{}\" (instances: {known})",
                o.instance,
                o.variable,
                o.instance
            )
        })?;
        let s = resolve_setting(mds[i], &o.instance, &o.variable, &o.value)
            .map_err(|e| anyhow!("override {}.{}={}: {e}", o.instance, o.variable, o.value))?;
        upsert(&mut settings[i], s);
    }

    let links = resolve_links(&system.structure, &mds)?;
    let inst_mds: Vec<(&str, &ModelDescription)> = names.iter().copied().zip(mds.iter().copied()).collect();
    let (exchanges, n_slots) = exchange_order(&inst_mds, &links)
        .map_err(|e| anyhow!("{}: {e:#}", system.structure.file.display()))?;
    for (k, e) in exchanges.iter().enumerate() {
        log::debug!(target: "harness", "exchange {k}: {:?} {}.[{}]", e.direction, names[e.instance], e.names.join(", "));
    }

    // Scheduled inputs.
    let mut inputs = Vec::new();
    for inp in &scen.inputs {
        let (iname, vname) = split_name(inp.variable.get_ref()).expect("checked at parse");
        let i = instance_at(iname, inp.variable.span(), "inputs.variable")?;
        let e = |m: String| {
            sc.error(
                inp.variable.span(),
                format!("key `inputs.variable` = \"{}\": {m}", inp.variable.get_ref()),
            )
        };
        let idx = mds[i]
            .index_of(vname)
            .ok_or_else(|| e(format!("instance \"{iname}\" has no variable \"{vname}\"")))?;
        let v = &mds[i].variables[idx];
        if v.causality != Causality::Input || v.var_type != VarType::Real {
            return Err(e(format!(
                "is a {} {} variable; a schedule drives a Real input",
                v.var_type, v.causality
            ))
            .into());
        }
        if links.iter().any(|l| l.to == (i, idx)) {
            return Err(e("is already driven by a connection".into()).into());
        }
        if inputs
            .iter()
            .any(|s: &ScheduledInput| s.instance == i && s.vr == v.value_reference)
        {
            return Err(e("is already driven by an earlier schedule".into()).into());
        }
        // An override of a scheduled input replaces its schedule: the value it sets in
        // initialisation mode then holds for the whole run (`--set plant.payload_force=1000`).
        if overrides
            .iter()
            .any(|o| o.instance == iname && o.variable == vname)
        {
            continue;
        }
        inputs.push(ScheduledInput {
            instance: i,
            vr: v.value_reference,
            schedule: inp.clone(),
        });
    }

    // Recorded variables.
    let mut wanted: Vec<(usize, usize)> = Vec::new();
    match scen.record.as_ref().map(|r| (r.get_ref(), r.span())) {
        None => wanted = all_outputs(&mds),
        Some((Record::All(s), span)) => {
            if s != "outputs" {
                return Err(sc
                    .error(
                        span,
                        format!("key `record`: \"{s}\" is not \"outputs\" nor a list of variables"),
                    )
                    .into());
            }
            wanted = all_outputs(&mds);
        }
        Some((Record::Variables(list), span)) => {
            for full in list {
                let e = |m: String| sc.error(span.clone(), format!("key `record`: \"{full}\": {m}"));
                let (iname, vname) =
                    split_name(full).ok_or_else(|| e("expected <instance>.<variable>".into()))?;
                let i = system
                    .index_of(iname)
                    .ok_or_else(|| e(format!("no instance \"{iname}\" (instances: {known})")))?;
                let idx = mds[i].index_of(vname).ok_or_else(|| {
                    let sim = mds[i].similar_names(vname);
                    e(format!(
                        "instance \"{iname}\" has no variable \"{vname}\"{}",
                        if sim.is_empty() {
                            String::new()
                        } else {
                            format!(" (similar: {})", sim.join(", "))
                        }
                    ))
                })?;
                if mds[i].variables[idx].var_type == VarType::String {
                    return Err(e("String variables cannot be recorded in the CSV".into()).into());
                }
                if !exchanged(mds[i].variables[idx].var_type) {
                    return Err(e(format!(
                        "{} variables are not recorded by `harness run` (Float64/Real, Int32/Integer, \
                         Enumeration and Boolean are; `harness simulate` records every FMI 3.0 type)",
                        mds[i].variables[idx].var_type
                    ))
                    .into());
                }
                if !wanted.contains(&(i, idx)) {
                    wanted.push((i, idx));
                }
            }
        }
    }
    let (record, columns) = group_record(&wanted, &mds, &names);

    // Time grid.
    let exp = &system.structure.default_experiment;
    let start_time = scen
        .start_time
        .as_ref()
        .map(|s| *s.get_ref())
        .or(exp.start_time)
        .unwrap_or(0.0);
    let stop_time = scen
        .stop_time
        .as_ref()
        .map(|s| *s.get_ref())
        .or(exp.stop_time)
        .ok_or_else(|| {
            sc.error(
                0..0,
                "no `stop_time` in the scenario and none in the system's DefaultExperiment",
            )
        })?;
    let step = scen
        .step
        .as_ref()
        .map(|s| *s.get_ref())
        .or(exp.step_size)
        .ok_or_else(|| {
            sc.error(
                0..0,
                "no `step` in the scenario and no step annotation in the system",
            )
        })?;
    if stop_time <= start_time {
        // One of the two comes from the system's DefaultExperiment: point at the scenario's one.
        let (span, key) = match (&scen.stop_time, &scen.start_time) {
            (Some(s), _) => (s.span(), "stop_time"),
            (None, Some(s)) => (s.span(), "start_time"),
            (None, None) => (0..0, "stop_time"),
        };
        return Err(sc
            .error(
                span,
                format!(
                    "key `{key}`: stop time {stop_time} is not after start time {start_time} (with {}'s DefaultExperiment)",
                    system.structure.file.display()
                ),
            )
            .into());
    }
    let n = ((stop_time - start_time) / step).round();
    if (n * step - (stop_time - start_time)).abs() > 1e-9 * (stop_time - start_time).abs().max(1.0) {
        let span = scen.step.as_ref().map(|s| s.span()).unwrap_or(0..0);
        return Err(sc
            .error(
                span,
                format!("key `step`: {stop_time} − {start_time} is not a whole number of steps of {step}"),
            )
            .into());
    }

    let instances = comps
        .iter()
        .enumerate()
        .map(|(i, c)| InstancePlan {
            name: c.name.clone(),
            fmu: system.fmus[i].clone(),
            settings: std::mem::take(&mut settings[i]),
        })
        .collect();
    Ok(Plan {
        instances,
        start_time,
        step,
        n_steps: n as u64,
        exchanges,
        n_slots,
        inputs,
        record,
        columns,
    })
}

/// Check every connection of `structure` (variables exist, output → input, same type, declared
/// connector types agree, one source per input) and resolve it to variable indices.
pub fn resolve_links(structure: &SystemStructure, mds: &[&ModelDescription]) -> Result<Vec<Link>> {
    let mut links = Vec::new();
    for c in &structure.connections {
        let from_i = structure
            .components
            .iter()
            .position(|k| k.name == c.start_element)
            .expect("checked by the SSP reader");
        let to_i = structure
            .components
            .iter()
            .position(|k| k.name == c.end_element)
            .expect("checked by the SSP reader");
        let what = format!(
            "{}: connection {}.{} → {}.{}",
            structure.at(c.line),
            c.start_element,
            c.start_connector,
            c.end_element,
            c.end_connector
        );
        let var = |i: usize, n: &str| -> Result<usize> {
            mds[i].index_of(n).ok_or_else(|| {
                anyhow!(
                    "{what}: instance \"{}\" has no variable \"{n}\"",
                    structure.components[i].name
                )
            })
        };
        let (a, b) = (var(from_i, &c.start_connector)?, var(to_i, &c.end_connector)?);
        let (va, vb) = (&mds[from_i].variables[a], &mds[to_i].variables[b]);
        if va.causality != Causality::Output {
            bail!(
                "{what}: the start \"{}.{}\" is {} (must be an output)",
                c.start_element,
                va.name,
                va.causality
            );
        }
        if vb.causality != Causality::Input {
            bail!(
                "{what}: the end \"{}.{}\" is {} (must be an input)",
                c.end_element,
                vb.name,
                vb.causality
            );
        }
        if va.var_type.api() != vb.var_type.api() {
            bail!(
                "{what}: connects a {} output to a {} input",
                va.var_type,
                vb.var_type
            );
        }
        if !exchanged(va.var_type) {
            bail!(
                "{what}: connects {} variables; `harness run` exchanges Float64/Real, Int32/Integer, \
                 Enumeration and Boolean only (FMI 3.0's other types are read and set by `harness simulate`)",
                va.var_type
            );
        }
        for (comp, conn, v) in [
            (&c.start_element, &c.start_connector, va),
            (&c.end_element, &c.end_connector, vb),
        ] {
            let declared = structure
                .component(comp)
                .and_then(|k| k.connectors.iter().find(|x| &x.name == conn));
            if let Some(t) = declared.and_then(|d| d.var_type) {
                if t.api() != v.var_type.api() {
                    bail!(
                        "{what}: connector {comp}.{conn} is declared {t} but the FMU variable is {}",
                        v.var_type
                    );
                }
            }
        }
        let link = Link {
            from: (from_i, a),
            to: (to_i, b),
        };
        if links.iter().any(|l: &Link| l.to == link.to) {
            bail!(
                "{what}: input {}.{} is connected more than once",
                c.end_element,
                vb.name
            );
        }
        links.push(link);
    }
    Ok(links)
}

/// The types `harness run` exchanges and records (through the f64 slots of its loop).
fn exchanged(t: VarType) -> bool {
    matches!(t.api(), VarType::Real | VarType::Integer | VarType::Boolean)
}

fn all_outputs(mds: &[&ModelDescription]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for (i, md) in mds.iter().enumerate() {
        for (k, v) in md.variables.iter().enumerate() {
            if v.causality == Causality::Output && exchanged(v.var_type) {
                out.push((i, k));
            }
        }
    }
    out
}

/// Group recorded variables by (instance, api) so each group is one FMI call; columns follow the
/// grouped order.
fn group_record(
    wanted: &[(usize, usize)],
    mds: &[&ModelDescription],
    names: &[&str],
) -> (Vec<RecordGroup>, Vec<String>) {
    let mut groups: Vec<RecordGroup> = Vec::new();
    let mut columns = Vec::new();
    let mut order: HashMap<(usize, VarType), Vec<usize>> = HashMap::new();
    let mut keys = Vec::new();
    for &(i, k) in wanted {
        let api = mds[i].variables[k].var_type.api();
        order.entry((i, api)).or_insert_with(|| {
            keys.push((i, api));
            Vec::new()
        });
        order.get_mut(&(i, api)).expect("inserted").push(k);
    }
    for key in keys {
        let ks = &order[&key];
        let start = columns.len();
        for &k in ks {
            columns.push(format!("{}.{}", names[key.0], mds[key.0].variables[k].name));
        }
        groups.push(RecordGroup {
            instance: key.0,
            api: key.1,
            vrs: ks
                .iter()
                .map(|&k| mds[key.0].variables[k].value_reference)
                .collect(),
            columns: start..columns.len(),
        });
    }
    (groups, columns)
}

/// Check that `name` can be given `value` on an instance of `md` before initialisation; returns its
/// value reference and type.
pub fn settable(md: &ModelDescription, instance: &str, name: &str, value: &Value) -> Result<(u32, VarType)> {
    let Some(v) = md.variable(name) else {
        let similar = md.similar_names(name);
        let hint = if similar.is_empty() {
            String::new()
        } else {
            format!(" (similar: {})", similar.join(", "))
        };
        bail!(
            "instance \"{instance}\" ({}) has no variable \"{name}\"{hint}",
            md.model_name
        );
    };
    if !matches!(v.causality, Causality::Parameter | Causality::Input)
        || v.variability == Variability::Constant
    {
        bail!(
            "\"{instance}.{name}\" is a {} {} variable: only parameters and inputs can be set",
            format!("{:?}", v.variability).to_lowercase(),
            v.causality
        );
    }
    let ok = matches!(
        (v.var_type.api(), value),
        (VarType::Real, Value::Real(_) | Value::Integer(_))
            | (VarType::Integer, Value::Integer(_))
            | (VarType::Boolean, Value::Boolean(_))
            | (VarType::String, Value::String(_))
            | (VarType::Float32, Value::Float32(_))
            | (VarType::Binary, Value::Binary(_))
            | (
                VarType::Int8
                    | VarType::UInt8
                    | VarType::Int16
                    | VarType::UInt16
                    | VarType::UInt32
                    | VarType::Int64
                    | VarType::UInt64,
                Value::Int(_)
            )
    );
    if !ok {
        let given = match value {
            Value::Real(_) => "a Real",
            Value::Integer(_) => "an Integer",
            Value::Boolean(_) => "a Boolean",
            Value::String(_) => "a String",
            Value::Float32(_) => "a Float32",
            Value::Int(_) => "an integer",
            Value::Binary(_) => "a Binary",
        };
        // An Integer that stands for a choice usually lists its codes in its description.
        let described = match &v.description {
            Some(d) if v.var_type == VarType::Integer => format!(" (its description: {d})"),
            _ => String::new(),
        };
        bail!(
            "\"{instance}.{name}\" is of type {}, but {given} value ({value}) was given{described}",
            v.var_type
        );
    }
    Ok((v.value_reference, v.var_type))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmu::model_description::tests_support::SAMPLE;
    use crate::ssp::{Component, Connection};
    use std::path::Path;

    fn md(text_vars: &str) -> ModelDescription {
        let text = format!(
            r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><CoSimulation modelIdentifier="m"/>
            <ModelVariables>{text_vars}</ModelVariables></fmiModelDescription>"#
        );
        ModelDescription::parse(Path::new("m.xml"), &text).unwrap()
    }

    fn system(conns: &[(&str, &str, &str, &str)]) -> SystemStructure {
        let comp = |n: &str| Component {
            name: n.into(),
            source: format!("{n}.fmu"),
            fmu_path: format!("{n}.fmu").into(),
            mime_type: "application/x-fmu-sharedlibrary".into(),
            implementation: "CoSimulation".into(),
            connectors: vec![],
            parameters: vec![],
            line: 0,
        };
        SystemStructure {
            file: "sys.ssd".into(),
            name: "s".into(),
            system_name: "s".into(),
            components: vec![comp("a"), comp("b")],
            connections: conns
                .iter()
                .map(|(a, b, c, d)| Connection {
                    start_element: a.to_string(),
                    start_connector: b.to_string(),
                    end_element: c.to_string(),
                    end_connector: d.to_string(),
                    line: 0,
                })
                .collect(),
            default_experiment: Default::default(),
            _unpacked: None,
        }
    }

    const VARS: &str = r#"
        <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
        <ScalarVariable name="n" valueReference="2" causality="output"><Integer/></ScalarVariable>
        <ScalarVariable name="u" valueReference="3" causality="input"><Real start="0"/></ScalarVariable>
        <ScalarVariable name="k" valueReference="4" causality="input"><Integer start="0"/></ScalarVariable>
        <ScalarVariable name="p" valueReference="5" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>"#;

    fn links(conns: &[(&str, &str, &str, &str)]) -> Result<Vec<Link>> {
        let (a, b) = (md(VARS), md(VARS));
        resolve_links(&system(conns), &[&a, &b])
    }

    #[test]
    fn connections_are_checked_before_the_run() {
        let ok = links(&[("a", "y", "b", "u"), ("b", "n", "a", "k")]).unwrap();
        assert_eq!(ok.len(), 2);
        let e = |c: &[(&str, &str, &str, &str)]| links(c).unwrap_err().to_string();
        let out_out = e(&[("a", "y", "b", "y")]);
        assert!(
            out_out.contains("the end \"b.y\" is output (must be an input)"),
            "{out_out}"
        );
        let in_start = e(&[("a", "u", "b", "u")]);
        assert!(
            in_start.contains("the start \"a.u\" is input (must be an output)"),
            "{in_start}"
        );
        let to_param = e(&[("a", "y", "b", "p")]);
        assert!(to_param.contains("is parameter (must be an input)"), "{to_param}");
        let real_int = e(&[("a", "y", "b", "k")]);
        assert!(
            real_int.contains("connects a Real output to a Integer input"),
            "{real_int}"
        );
        let unknown = e(&[("a", "yy", "b", "u")]);
        assert!(
            unknown.starts_with("sys.ssd: connection a.yy → b.u") && unknown.contains("no variable \"yy\""),
            "{unknown}"
        );
        let twice = e(&[("a", "y", "b", "u"), ("b", "y", "b", "u")]);
        assert!(twice.contains("connected more than once"), "{twice}");
    }

    #[test]
    fn overrides_parse_as_toml_values() {
        let o: Override = "controller.controller=4".parse().unwrap();
        assert_eq!(
            (o.instance.as_str(), o.variable.as_str(), &o.value),
            ("controller", "controller", &Value::Integer(4))
        );
        let o: Override = "plant.T_c = 1.5".parse().unwrap();
        assert_eq!(o.value, Value::Real(1.5));
        let o: Override = "controller.controller=HOSMC_EHGO".parse().unwrap();
        assert_eq!(o.value, Value::String("HOSMC_EHGO".into()));
        assert!("nodot=1".parse::<Override>().is_err());
    }

    #[test]
    fn settable_checks_name_causality_and_type() {
        let md = ModelDescription::parse(Path::new("md.xml"), SAMPLE).unwrap();
        assert_eq!(
            settable(&md, "g", "k", &Value::Real(1.0)).unwrap(),
            (3, VarType::Real)
        );
        assert_eq!(
            settable(&md, "g", "k", &Value::Integer(1)).unwrap(),
            (3, VarType::Real),
            "an integer for a Real"
        );
        assert_eq!(
            settable(&md, "g", "u", &Value::Real(1.0)).unwrap().0,
            0,
            "inputs can be set"
        );
        assert_eq!(
            settable(&md, "g", "law", &Value::Integer(2)).unwrap().1,
            VarType::Enumeration
        );
        let e = |n: &str, v: Value| settable(&md, "g", n, &v).unwrap_err().to_string();
        assert!(e("y", Value::Real(1.0)).contains("only parameters and inputs can be set"));
        assert!(
            e("k", Value::Boolean(true)).contains("is of type Real, but a Boolean value (true) was given")
        );
        assert!(e("on", Value::Integer(1)).contains("is of type Boolean, but an Integer"));
        assert!(e("law", Value::Real(1.5)).contains("is of type Enumeration, but a Real"));
        let unknown = e("kk", Value::Real(1.0));
        assert!(
            unknown.contains("has no variable \"kk\"") && unknown.contains("similar: k"),
            "{unknown}"
        );
    }
}
