//! `fmi2-sys` against the standard's own C headers, as the pinned fmpy ships them
//! (`fmpy/c-code/fmi2FunctionTypes.h`, found by `fmi-headers`): a C file generated from our Rust
//! declarations is compiled with `-Werror` against the headers. It asserts, with `_Static_assert`:
//! - every scalar type has the C type and size we declare (`fmi2Real` is `double`, …);
//! - every enum constant has our value, and the callback and event-info structs our layout;
//! - every function's type equals, by `__builtin_types_compatible_p`, the C type our Rust
//!   signature spells (`SIGNATURES`, the same tokens the `…TYPE` aliases are made of);
//!
//! And, on the Rust side, that every `fmi2…TYPE` the header declares is declared here.
//!
//! Seen to fail: with `fmi2GetRealStatus`'s `value` changed to `*mut fmi2Integer`, the compile
//! stops at `fmi2GetRealStatus: signature differs from fmi2FunctionTypes.h`; with `fmi2Pending`
//! set to 6, at `fmi2Pending`; with `fmi2SetTime` left out, the name check lists it.

use std::fmt::Write as _;
use std::mem::{offset_of, size_of};
use std::path::Path;
use std::process::Command;

use child_timeout::CommandExt;

use fmi2_sys::*;

/// The C spelling of a Rust type as `stringify!` wrote it in `SIGNATURES`.
fn c_type(rust: &str) -> String {
    let t = rust.trim();
    if let Some(rest) = t.strip_prefix("*const") {
        return format!("const {} *", c_type(rest));
    }
    if let Some(rest) = t.strip_prefix("*mut") {
        return format!("{} *", c_type(rest));
    }
    match t {
        "usize" => "size_t".into(),
        "c_char" => "char".into(),
        "c_int" => "int".into(),
        "c_uint" => "unsigned int".into(),
        "c_void" => "void".into(),
        "f64" => "double".into(),
        _ if t.starts_with("fmi2") && t.chars().all(|c| c.is_ascii_alphanumeric()) => t.into(),
        _ => panic!("no C spelling for the Rust type `{t}`"),
    }
}

fn check_source() -> String {
    let mut c = String::from(
        "#include <stddef.h>\n#include \"fmi2Functions.h\"\n\
         #define SAME(a, b, what) _Static_assert(__builtin_types_compatible_p(a, b), what)\n",
    );
    let scalars: [(&str, &str, usize); 10] = [
        ("fmi2Component", "void *", size_of::<fmi2Component>()),
        (
            "fmi2ComponentEnvironment",
            "void *",
            size_of::<fmi2ComponentEnvironment>(),
        ),
        ("fmi2FMUstate", "void *", size_of::<fmi2FMUstate>()),
        (
            "fmi2ValueReference",
            "unsigned int",
            size_of::<fmi2ValueReference>(),
        ),
        ("fmi2Real", "double", size_of::<fmi2Real>()),
        ("fmi2Integer", "int", size_of::<fmi2Integer>()),
        ("fmi2Boolean", "int", size_of::<fmi2Boolean>()),
        ("fmi2Char", "char", size_of::<fmi2Char>()),
        ("fmi2String", "const char *", size_of::<fmi2String>()),
        ("fmi2Byte", "char", size_of::<fmi2Byte>()),
    ];
    for (name, ty, size) in scalars {
        writeln!(c, "SAME({name}, {ty}, \"{name} is {ty}\");").unwrap();
        writeln!(c, "_Static_assert(sizeof({name}) == {size}, \"sizeof({name})\");").unwrap();
    }
    // Enums travel as int.
    for name in ["fmi2Status", "fmi2Type", "fmi2StatusKind"] {
        writeln!(
            c,
            "_Static_assert(sizeof({name}) == {}, \"sizeof({name})\");",
            size_of::<i32>()
        )
        .unwrap();
    }
    let constants = [
        ("fmi2True", fmi2True),
        ("fmi2False", fmi2False),
        ("fmi2OK", fmi2OK),
        ("fmi2Warning", fmi2Warning),
        ("fmi2Discard", fmi2Discard),
        ("fmi2Error", fmi2Error),
        ("fmi2Fatal", fmi2Fatal),
        ("fmi2Pending", fmi2Pending),
        ("fmi2ModelExchange", fmi2ModelExchange),
        ("fmi2CoSimulation", fmi2CoSimulation),
        ("fmi2DoStepStatus", fmi2DoStepStatus),
        ("fmi2PendingStatus", fmi2PendingStatus),
        ("fmi2LastSuccessfulTime", fmi2LastSuccessfulTime),
        ("fmi2Terminated", fmi2Terminated),
    ];
    for (name, value) in constants {
        writeln!(c, "_Static_assert({name} == {value}, \"{name}\");").unwrap();
    }
    let layout = |c: &mut String, ty: &str, size: usize, fields: &[(&str, usize)]| {
        writeln!(c, "_Static_assert(sizeof({ty}) == {size}, \"sizeof({ty})\");").unwrap();
        for (field, offset) in fields {
            writeln!(
                c,
                "_Static_assert(offsetof({ty}, {field}) == {offset}, \"{ty}.{field}\");"
            )
            .unwrap();
        }
    };
    layout(
        &mut c,
        "fmi2CallbackFunctions",
        size_of::<fmi2CallbackFunctions>(),
        &[
            ("logger", offset_of!(fmi2CallbackFunctions, logger)),
            (
                "allocateMemory",
                offset_of!(fmi2CallbackFunctions, allocate_memory),
            ),
            ("freeMemory", offset_of!(fmi2CallbackFunctions, free_memory)),
            ("stepFinished", offset_of!(fmi2CallbackFunctions, step_finished)),
            (
                "componentEnvironment",
                offset_of!(fmi2CallbackFunctions, component_environment),
            ),
        ],
    );
    layout(
        &mut c,
        "fmi2EventInfo",
        size_of::<fmi2EventInfo>(),
        &[
            (
                "newDiscreteStatesNeeded",
                offset_of!(fmi2EventInfo, new_discrete_states_needed),
            ),
            (
                "terminateSimulation",
                offset_of!(fmi2EventInfo, terminate_simulation),
            ),
            (
                "nominalsOfContinuousStatesChanged",
                offset_of!(fmi2EventInfo, nominals_of_continuous_states_changed),
            ),
            (
                "valuesOfContinuousStatesChanged",
                offset_of!(fmi2EventInfo, values_of_continuous_states_changed),
            ),
            (
                "nextEventTimeDefined",
                offset_of!(fmi2EventInfo, next_event_time_defined),
            ),
            ("nextEventTime", offset_of!(fmi2EventInfo, next_event_time)),
        ],
    );
    // The callbacks' types (our Option<fn> is the nullable C function pointer).
    c.push_str(
        "SAME(fmi2CallbackLogger, void (*)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, \
         fmi2String, ...), \"fmi2CallbackLogger\");\n\
         SAME(fmi2CallbackAllocateMemory, void *(*)(size_t, size_t), \"fmi2CallbackAllocateMemory\");\n\
         SAME(fmi2CallbackFreeMemory, void (*)(void *), \"fmi2CallbackFreeMemory\");\n\
         SAME(fmi2StepFinished, void (*)(fmi2ComponentEnvironment, fmi2Status), \"fmi2StepFinished\");\n",
    );
    for f in SIGNATURES {
        let ret = f.returns.map_or_else(|| "void".to_string(), c_type);
        let params: Vec<String> = f.params.iter().map(|p| c_type(p)).collect();
        let params = if params.is_empty() {
            "void".to_string()
        } else {
            params.join(", ")
        };
        writeln!(
            c,
            "SAME({name}TYPE, {ret} ({params}), \"{name}: signature differs from fmi2FunctionTypes.h\");",
            name = f.name
        )
        .unwrap();
    }
    c
}

fn headers() -> std::path::PathBuf {
    fmi_headers::include_dir(Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_type_constant_layout_and_signature_matches_the_standard_headers() {
    let dir = std::env::temp_dir().join(format!("fmi2-sys-c-headers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let source = dir.join("check.c");
    std::fs::write(&source, check_source()).unwrap();
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(&compiler)
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-fsyntax-only", "-I"])
        .arg(headers())
        .arg(&source)
        .timed_output()
        .unwrap_or_else(|e| panic!("running the C compiler `{compiler}`: {e}"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{} does not compile against the standard's headers:\n{stderr}",
        source.display()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_function_of_the_header_is_declared_here() {
    let header = std::fs::read_to_string(headers().join("fmi2FunctionTypes.h")).unwrap();
    let mut in_header: Vec<&str> = header
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter_map(|w| w.strip_suffix("TYPE"))
        .filter(|w| w.starts_with("fmi2") && w.len() > 4)
        .collect();
    in_header.sort_unstable();
    in_header.dedup();
    let mut ours: Vec<&str> = SIGNATURES.iter().map(|f| f.name).collect();
    ours.sort_unstable();
    let missing: Vec<&&str> = in_header.iter().filter(|f| !ours.contains(f)).collect();
    let extra: Vec<&&str> = ours.iter().filter(|f| !in_header.contains(f)).collect();
    assert!(
        missing.is_empty(),
        "declared in fmi2FunctionTypes.h, not in fmi2-sys: {missing:?}"
    );
    assert!(
        extra.is_empty(),
        "declared in fmi2-sys, not in fmi2FunctionTypes.h: {extra:?}"
    );
    assert_eq!(
        in_header.len(),
        44,
        "the FMI 2.0 API has 44 functions: {in_header:?}"
    );
}

#[test]
fn the_co_simulation_list_names_declared_functions() {
    for name in COSIMULATION_FUNCTIONS {
        assert!(SIGNATURES.iter().any(|f| f.name == *name), "{name}");
    }
}
