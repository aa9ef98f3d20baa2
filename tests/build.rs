//! Compiles the allocation counter that `tests/no_alloc_in_step.rs` preloads under its host
//! (`alloc-counter/alloc_counter.c` → `$OUT_DIR/liballoc_counter.so`, path in
//! `ALLOC_COUNTER_SO`), with the C compiler the `cc` crate finds.
use std::path::PathBuf;

fn main() {
    println!("cargo::rerun-if-changed=alloc-counter/alloc_counter.c");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let so = out.join("liballoc_counter.so");
    let status = cc::Build::new()
        .get_compiler()
        .to_command()
        .args(["-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-Werror", "-o"])
        .arg(&so)
        .arg("alloc-counter/alloc_counter.c")
        .status()
        .expect("the C compiler runs");
    assert!(
        status.success(),
        "compiling alloc-counter/alloc_counter.c failed: {status}"
    );
    println!("cargo::rustc-env=ALLOC_COUNTER_SO={}", so.display());
}
