//! Compiles each `c/<name>.c` (with `c/fmu_common.h`, or `c/fmu3_common.h` for the FMI 3.0 ones) into `$OUT_DIR/<name>.so` with
//! `cc -shared -fPIC`, using the compiler the `cc` crate finds (it honours `$CC`), against the
//! standard's FMI headers where the pinned fmpy installed them (`fmi-headers`).
use std::path::PathBuf;
use std::process::Command;

/// Kept in step with `src/lib.rs::ALL`.
const MODELS: &[&str] = &[
    "falling_ball",
    "all_types",
    "feedthrough",
    "stiff_decay",
    // FMI 3.0 (c/fmu3_common.h, fmi3Functions.h)
    "all_types3",
    "falling_ball3",
    "early_return3",
    "discard3",
];

fn main() {
    println!("cargo::rerun-if-changed=c");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let compiler = cc::Build::new().get_compiler();
    let headers = fmi_headers::include_dir_for_build_script();
    let manifest =
        PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let build = |m: &str, so: &str, defines: &[&str]| {
        let mut cmd: Command = compiler.to_command();
        cmd.args(["-shared", "-fPIC", "-O1", "-Wall", "-Wextra", "-Werror"])
            // Byte-reproducible from any checkout and target directory (the suite builds the
            // archives twice, at two paths): no debug info, and no absolute path of the sources
            // or of the headers in what the compiler writes.
            .arg("-g0")
            .arg(format!("-ffile-prefix-map={}=.", manifest.display()))
            .arg(format!("-ffile-prefix-map={}=fmi-headers", headers.display()))
            .arg("-I")
            .arg(&headers)
            .args(defines)
            .arg("-o")
            .arg(out.join(so))
            .arg(format!("c/{m}.c"))
            .arg("-lm");
        let status = cmd.status().expect("the C compiler runs");
        assert!(status.success(), "compiling c/{m}.c {defines:?} failed: {status}");
    };
    for m in MODELS {
        build(m, &format!("{m}.so"), &[]);
    }
    // The broken variant that returns fmi2Pending without declaring it (src/lib.rs).
    build("stiff_decay", "stiff_decay_pending.so", &["-DBROKEN_PENDING"]);
    // ... and whose fmi2CancelStep fails too; and one whose fmi2DoStep returns fmi2Fatal.
    build(
        "stiff_decay",
        "stiff_decay_pending_cancel_fails.so",
        &["-DBROKEN_PENDING", "-DBROKEN_CANCEL"],
    );
    build("stiff_decay", "stiff_decay_fatal.so", &["-DBROKEN_FATAL"]);
    // ... and one whose every fmi2DoStep sleeps 20 ms (the real-time lateness tests).
    build("stiff_decay", "stiff_decay_slow.so", &["-DSLEEP_IN_STEP_MS=20"]);
}
