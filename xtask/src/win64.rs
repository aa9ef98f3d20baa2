//! Cross-building the cdylibs for Windows (`x86_64-pc-windows-gnu`) on a Linux host: the
//! [`crate::cross::WIN64`] target (Debian's Rust toolchain with `-Zbuild-std`, MinGW-w64's gcc
//! as the linker, its own target directory `target/win64`).

use std::path::PathBuf;

use crate::cross::WIN64;

pub const MINGW_GCC: &str = WIN64.gcc;

/// Where the cross build leaves the DLL of `identifier`.
pub fn output(identifier: &str) -> PathBuf {
    WIN64.output(identifier)
}

/// Installs the toolchain if missing (idempotent), then builds `packages` for win64 in one
/// cargo invocation.
pub fn build(packages: &[&str]) -> anyhow::Result<()> {
    WIN64.build(packages)
}
