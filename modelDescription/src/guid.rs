//! The GUID of an FMU: a SHA-256 over a canonical serialisation of its whole table, so any change
//! of the interface (a name, a unit, a start value, a flag) is a new GUID, and a stale
//! `modelDescription.xml` is rejected by `fmi2Instantiate`.
//!
//! The serialisation covers everything that goes into the XML except the GUID itself, including
//! the definitions of the units used. Each field is written with a tag and, for strings, a
//! length prefix, so that no two different tables serialise to the same bytes.

use sha2::{Digest, Sha256};

use crate::units::{lookup, used_unit_names};
use crate::{
    Causality, Dependencies, Initial, ModelInfo, ScalarVariable, VarType, Variability, rules::causality_name,
    rules::initial_name, rules::variability_name,
};

/// Bumped when the serialisation below changes shape, so old and new GUIDs never collide.
const FORMAT: &str = "ehra-model-description-guid/1";

struct Canon(Sha256);

impl Canon {
    fn tag(&mut self, t: &str) {
        self.str(t);
    }
    fn str(&mut self, s: &str) {
        self.0.update((s.len() as u64).to_le_bytes());
        self.0.update(s.as_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.0.update(x.to_bits().to_le_bytes());
    }
    fn i64(&mut self, x: i64) {
        self.0.update(x.to_le_bytes());
    }
    fn bool(&mut self, b: bool) {
        self.0.update([u8::from(b)]);
    }
    fn opt<T>(&mut self, x: Option<T>, f: impl FnOnce(&mut Self, T)) {
        match x {
            None => self.bool(false),
            Some(v) => {
                self.bool(true);
                f(self, v);
            }
        }
    }
}

/// The GUID of `info`, formatted `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}` in lower-case hex.
pub fn guid(info: &ModelInfo) -> String {
    let mut c = Canon(Sha256::new());
    c.tag(FORMAT);
    model(&mut c, info);
    let digest = c.0.finalize();
    let hex: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

fn model(c: &mut Canon, info: &ModelInfo) {
    c.tag("model");
    for s in [
        info.model_name,
        info.model_identifier,
        info.description,
        info.author,
        info.version,
        info.generation_tool,
    ] {
        c.str(s);
    }

    let cap = &info.capabilities;
    c.tag("capabilities");
    for b in [
        cap.can_handle_variable_communication_step_size,
        cap.can_interpolate_inputs,
        cap.can_get_and_set_fmu_state,
        cap.can_serialize_fmu_state,
        cap.provides_directional_derivative,
        cap.can_be_instantiated_only_once_per_process,
        cap.needs_execution_tool,
        cap.can_not_use_memory_management_functions,
    ] {
        c.bool(b);
    }
    c.i64(i64::from(cap.max_output_derivative_order));

    let e = &info.default_experiment;
    c.tag("experiment");
    c.f64(e.start_time);
    c.f64(e.stop_time);
    c.opt(e.tolerance, Canon::f64);
    c.f64(e.step_size);

    c.tag("units");
    for (name, _) in used_unit_names(info) {
        c.str(name);
        // An unknown unit cannot be rendered anyway; hashing its name alone keeps this total.
        c.opt(lookup(name), |c, u| {
            for (_, e) in u.base.attributes() {
                c.i64(i64::from(e));
            }
            c.f64(u.factor);
            c.f64(u.offset);
            for d in u.display_units {
                c.str(d.name);
                c.f64(d.factor);
                c.f64(d.offset);
            }
        });
    }

    c.tag("real types");
    for t in info.real_types {
        c.str(t.name);
        c.str(t.quantity);
        c.str(t.unit);
        c.opt(t.display_unit, Canon::str);
    }
    c.tag("enumeration types");
    for t in info.enumeration_types {
        c.str(t.name);
        for (name, value, description) in t.items {
            c.str(name);
            c.i64(i64::from(*value));
            c.str(description);
        }
        c.tag("end items");
    }
    c.tag("log categories");
    for l in info.log_categories {
        c.str(l.name);
        c.str(l.description);
    }
    c.tag("variables");
    for v in info.variables {
        variable(c, v);
    }
}

fn variable(c: &mut Canon, v: &ScalarVariable) {
    c.tag("variable");
    c.str(v.name);
    c.i64(i64::from(v.value_reference));
    c.str(v.description);
    c.str(causality_name(v.causality));
    c.str(variability_name(v.variability));
    c.opt(v.initial, |c, i: Initial| c.str(initial_name(i)));
    match v.var_type {
        VarType::Real {
            start,
            unit,
            display_unit,
            min,
            max,
            declared_type,
        } => {
            c.tag("Real");
            c.opt(start, Canon::f64);
            c.opt(unit, Canon::str);
            c.opt(display_unit, Canon::str);
            c.opt(min, Canon::f64);
            c.opt(max, Canon::f64);
            c.opt(declared_type, Canon::str);
        }
        VarType::Integer { start, min, max } => {
            c.tag("Integer");
            for x in [start, min, max] {
                c.opt(x, |c, x| c.i64(i64::from(x)));
            }
        }
        VarType::Boolean { start } => {
            c.tag("Boolean");
            c.opt(start, Canon::bool);
        }
        VarType::String { start } => {
            c.tag("String");
            c.opt(start, Canon::str);
        }
        VarType::Enumeration { declared_type, start } => {
            c.tag("Enumeration");
            c.str(declared_type);
            c.opt(start, |c, x| c.i64(i64::from(x)));
        }
    }
    match v.dependencies {
        Dependencies::Unknown => c.tag("dependencies unknown"),
        Dependencies::On(vrs) => {
            c.tag("dependencies");
            c.i64(vrs.len() as i64);
            for vr in vrs {
                c.i64(i64::from(*vr));
            }
        }
    }
}

// Exhaustiveness guards: adding a field or variant to these types breaks the build here, as a
// reminder that the GUID must cover it.
#[allow(dead_code)]
fn covers_every_field(v: &ScalarVariable, info: &ModelInfo) {
    let ScalarVariable {
        name: _,
        value_reference: _,
        description: _,
        causality: _,
        variability: _,
        initial: _,
        var_type: _,
        dependencies: _,
    } = v;
    let ModelInfo {
        model_name: _,
        model_identifier: _,
        description: _,
        author: _,
        version: _,
        generation_tool: _,
        variables: _,
        enumeration_types: _,
        real_types: _,
        log_categories: _,
        default_experiment: _,
        capabilities: _,
    } = info;
    let _: fn(Causality) -> &'static str = causality_name;
    let _: fn(Variability) -> &'static str = variability_name;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ScalarVariable as SV;
    use crate::test_model::{SMALL, VARIABLES};

    fn with_variable(i: usize, f: impl FnOnce(SV) -> SV) -> ModelInfo {
        let mut v = VARIABLES.to_vec();
        v[i] = f(v[i]);
        ModelInfo {
            variables: Vec::leak(v),
            ..SMALL
        }
    }

    #[test]
    fn format_is_braced_lower_case_8_4_4_4_12() {
        let g = guid(&SMALL);
        assert_eq!(g.len(), 38, "{g}");
        assert!(g.starts_with('{') && g.ends_with('}'));
        let groups: Vec<usize> = g[1..37].split('-').map(str::len).collect();
        assert_eq!(groups, [8, 4, 4, 4, 12]);
        assert!(
            g[1..37]
                .chars()
                .all(|ch| ch == '-' || ch.is_ascii_digit() || ch.is_ascii_lowercase())
        );
    }

    #[test]
    fn same_table_same_guid() {
        assert_eq!(guid(&SMALL), guid(&ModelInfo { ..SMALL }));
        // A copy of the table in different memory is the same interface.
        assert_eq!(guid(&SMALL), guid(&with_variable(0, |v| v)));
    }

    #[test]
    fn changing_the_interface_changes_the_guid() {
        let base = guid(&SMALL);
        let changed = [
            ("unit", with_variable(0, |v| v.unit("rpm"))),
            ("start", with_variable(3, |v| v.start(1.0000000000000002e5))),
            ("name", with_variable(0, |v| SV { name: "u2", ..v })),
            ("description", with_variable(0, |v| v.describe("Input speed."))),
            ("causality", with_variable(2, |v| v.causality(Causality::Local))),
            ("dependencies", with_variable(2, |v| v.depends_on(&[1]))),
            (
                "value reference",
                with_variable(0, |v| SV {
                    value_reference: 100,
                    ..v
                }),
            ),
            ("max", with_variable(3, |v| v.max(1e9))),
            (
                "step size",
                ModelInfo {
                    default_experiment: crate::DefaultExperiment {
                        step_size: 0.001,
                        ..SMALL.default_experiment
                    },
                    ..SMALL
                },
            ),
            (
                "capability",
                ModelInfo {
                    capabilities: crate::CoSimulationCapabilities {
                        can_serialize_fmu_state: false,
                        ..SMALL.capabilities
                    },
                    ..SMALL
                },
            ),
        ];
        let mut seen = vec![base.clone()];
        for (what, info) in changed {
            let g = guid(&info);
            assert!(!seen.contains(&g), "changing the {what} did not change the GUID");
            seen.push(g);
        }
    }

    #[test]
    fn string_boundaries_matter() {
        // Without length prefixes ("ab","c") and ("a","bc") would hash alike.
        let a = ModelInfo {
            model_name: "ab",
            model_identifier: "c",
            ..SMALL
        };
        let b = ModelInfo {
            model_name: "a",
            model_identifier: "bc",
            ..SMALL
        };
        assert_ne!(guid(&a), guid(&b));
    }
}
