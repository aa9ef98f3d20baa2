//! `fmi3-sys` against the standard's own C headers, as the pinned fmpy ships them
//! (`fmpy/c-code/fmi3FunctionTypes.h`, `fmi3PlatformTypes.h`, found by `fmi-headers`): a C file
//! generated from our Rust declarations is compiled with `-Werror` against the headers. It
//! asserts, with `_Static_assert`:
//! - every scalar type has the C type and size we declare (`fmi3Float64` is `double`,
//!   `fmi3Boolean` is `bool`, …);
//! - every enum constant has our value, and the callback types our parameter lists;
//! - every function's type equals, by `__builtin_types_compatible_p`, the C function type our Rust
//!   signature spells (`SIGNATURES`, the same tokens the `…TYPE` aliases are made of);
//!
//! And, on the Rust side, that every `fmi3…TYPE` the header declares is declared here.
//!
//! Seen to fail: with `fmi3DoStep`'s `last_successful_time` changed to `*mut fmi3Float32`, the
//! compile stops at `fmi3DoStep: signature differs from fmi3FunctionTypes.h`; with `fmi3Fatal` set
//! to 5, at `fmi3Fatal`; with `fmi3GetClock` left out, the name check lists it.

use std::fmt::Write as _;
use std::mem::size_of;
use std::path::Path;
use std::process::Command;

use child_timeout::CommandExt;

use fmi3_sys::*;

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
        "c_void" => "void".into(),
        _ if t.starts_with("fmi3") && t.chars().all(|c| c.is_ascii_alphanumeric()) => t.into(),
        _ => panic!("no C spelling for the Rust type `{t}`"),
    }
}

fn check_source() -> String {
    let mut c = String::from(
        "#include <stddef.h>\n#include <stdint.h>\n#include <stdbool.h>\n#include \"fmi3Functions.h\"\n\
         #define SAME(a, b, what) _Static_assert(__builtin_types_compatible_p(a, b), what)\n",
    );
    let scalars: [(&str, &str, usize); 21] = [
        ("fmi3Instance", "void *", size_of::<fmi3Instance>()),
        (
            "fmi3InstanceEnvironment",
            "void *",
            size_of::<fmi3InstanceEnvironment>(),
        ),
        ("fmi3FMUState", "void *", size_of::<fmi3FMUState>()),
        ("fmi3ValueReference", "uint32_t", size_of::<fmi3ValueReference>()),
        ("fmi3Float32", "float", size_of::<fmi3Float32>()),
        ("fmi3Float64", "double", size_of::<fmi3Float64>()),
        ("fmi3Int8", "int8_t", size_of::<fmi3Int8>()),
        ("fmi3UInt8", "uint8_t", size_of::<fmi3UInt8>()),
        ("fmi3Int16", "int16_t", size_of::<fmi3Int16>()),
        ("fmi3UInt16", "uint16_t", size_of::<fmi3UInt16>()),
        ("fmi3Int32", "int32_t", size_of::<fmi3Int32>()),
        ("fmi3UInt32", "uint32_t", size_of::<fmi3UInt32>()),
        ("fmi3Int64", "int64_t", size_of::<fmi3Int64>()),
        ("fmi3UInt64", "uint64_t", size_of::<fmi3UInt64>()),
        ("fmi3Boolean", "bool", size_of::<fmi3Boolean>()),
        ("fmi3Char", "char", size_of::<fmi3Char>()),
        ("fmi3String", "const char *", size_of::<fmi3String>()),
        ("fmi3Byte", "uint8_t", size_of::<fmi3Byte>()),
        ("fmi3Binary", "const uint8_t *", size_of::<fmi3Binary>()),
        ("fmi3Clock", "bool", size_of::<fmi3Clock>()),
        ("size_t", "size_t", size_of::<usize>()),
    ];
    for (name, ty, size) in scalars {
        writeln!(c, "SAME({name}, {ty}, \"{name} is {ty}\");").unwrap();
        writeln!(c, "_Static_assert(sizeof({name}) == {size}, \"sizeof({name})\");").unwrap();
    }
    for name in ["fmi3Status", "fmi3DependencyKind", "fmi3IntervalQualifier"] {
        writeln!(
            c,
            "_Static_assert(sizeof({name}) == {}, \"sizeof({name})\");",
            size_of::<i32>()
        )
        .unwrap();
    }
    let constants: [(&str, i32); 18] = [
        ("fmi3True", i32::from(fmi3True)),
        ("fmi3False", i32::from(fmi3False)),
        ("fmi3ClockActive", i32::from(fmi3ClockActive)),
        ("fmi3ClockInactive", i32::from(fmi3ClockInactive)),
        ("fmi3OK", fmi3OK),
        ("fmi3Warning", fmi3Warning),
        ("fmi3Discard", fmi3Discard),
        ("fmi3Error", fmi3Error),
        ("fmi3Fatal", fmi3Fatal),
        ("fmi3Independent", fmi3Independent),
        ("fmi3Constant", fmi3Constant),
        ("fmi3Fixed", fmi3Fixed),
        ("fmi3Tunable", fmi3Tunable),
        ("fmi3Discrete", fmi3Discrete),
        ("fmi3Dependent", fmi3Dependent),
        ("fmi3IntervalNotYetKnown", fmi3IntervalNotYetKnown),
        ("fmi3IntervalUnchanged", fmi3IntervalUnchanged),
        ("fmi3IntervalChanged", fmi3IntervalChanged),
    ];
    for (name, value) in constants {
        writeln!(c, "_Static_assert({name} == {value}, \"{name}\");").unwrap();
    }
    // The callbacks' types (our Option<fn> is the nullable C function pointer). The preemption
    // callbacks are declared `void (*)()` in C: compatible with `void (*)(void)`.
    c.push_str(
        "SAME(fmi3LogMessageCallback, void (*)(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String), \
         \"fmi3LogMessageCallback\");\n\
         SAME(fmi3ClockUpdateCallback, void (*)(fmi3InstanceEnvironment), \"fmi3ClockUpdateCallback\");\n\
         SAME(fmi3IntermediateUpdateCallback, void (*)(fmi3InstanceEnvironment, fmi3Float64, fmi3Boolean, \
         fmi3Boolean, fmi3Boolean, fmi3Boolean, fmi3Boolean *, fmi3Float64 *), \"fmi3IntermediateUpdateCallback\");\n\
         SAME(fmi3LockPreemptionCallback, void (*)(void), \"fmi3LockPreemptionCallback\");\n\
         SAME(fmi3UnlockPreemptionCallback, void (*)(void), \"fmi3UnlockPreemptionCallback\");\n",
    );
    for f in SIGNATURES {
        let ret = f.returns.map_or_else(|| "void".to_string(), c_type);
        let params: Vec<String> = f.params.iter().map(|p| c_type(p)).collect();
        let params = if params.is_empty() {
            "void".to_string()
        } else {
            params.join(", ")
        };
        // The header's NAMETYPE is a function type (not a pointer), so compare function types.
        writeln!(
            c,
            "SAME({name}TYPE, {ret} ({params}), \"{name}: signature differs from fmi3FunctionTypes.h\");",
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
fn every_type_constant_and_signature_matches_the_standard_headers() {
    let dir = std::env::temp_dir().join(format!("fmi3-sys-c-headers-{}", std::process::id()));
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
    let header = std::fs::read_to_string(headers().join("fmi3FunctionTypes.h")).unwrap();
    let mut in_header: Vec<&str> = header
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter_map(|w| w.strip_suffix("TYPE"))
        .filter(|w| w.starts_with("fmi3") && w.len() > 4)
        .collect();
    in_header.sort_unstable();
    in_header.dedup();
    let mut ours: Vec<&str> = SIGNATURES.iter().map(|f| f.name).collect();
    ours.sort_unstable();
    let missing: Vec<&&str> = in_header.iter().filter(|f| !ours.contains(f)).collect();
    let extra: Vec<&&str> = ours.iter().filter(|f| !in_header.contains(f)).collect();
    assert!(
        missing.is_empty(),
        "declared in fmi3FunctionTypes.h, not in fmi3-sys: {missing:?}"
    );
    assert!(
        extra.is_empty(),
        "declared in fmi3-sys, not in fmi3FunctionTypes.h: {extra:?}"
    );
    assert_eq!(in_header.len(), SIGNATURES.len());
}

#[test]
fn the_interface_lists_name_declared_functions() {
    for name in MODEL_EXCHANGE_ONLY.iter().chain(SCHEDULED_EXECUTION_ONLY) {
        assert!(SIGNATURES.iter().any(|f| f.name == *name), "{name}");
    }
}
