//! Builds the C logger used by the tests: the FMI logger is C-variadic, which Rust cannot define.
fn main() {
    println!("cargo::rerun-if-changed=c/test_logger.c");
    cc::Build::new()
        .file("c/test_logger.c")
        .warnings(true)
        .compile("ehra_test_logger");
}
