//! Builds the C shim for the variadic FMI logger callback (see src/fmu/logger_shim.c).
fn main() {
    println!("cargo:rerun-if-changed=src/fmu/logger_shim.c");
    cc::Build::new()
        .file("src/fmu/logger_shim.c")
        .warnings(true)
        .compile("harness_logger_shim");
}
