#!/usr/bin/env bash
# Installs (idempotently) what the win64 FMU binaries need on this Debian (bookworm) machine:
#   - Debian's Rust toolchain with the std sources (rustc-web, cargo-web, rust-web-src, Rust 1.96,
#     from the bookworm-security suite): rustup cannot add targets here, but this toolchain can
#     build std for x86_64-pc-windows-gnu from its sources (-Zbuild-std);
#   - the MinGW-w64 cross C toolchain (gcc-mingw-w64-x86-64), the linker of that target and the
#     compiler of the C test host;
#   - wine64, which runs the Windows test host and the DLLs in the test suite.
# Run from anywhere; `cargo xtask package` and `cargo xtask test` call it. Safe to run repeatedly:
# it only installs what is missing (and adds the bookworm-security suite only if no apt source
# lists it).
set -euo pipefail

here="$(dirname "${BASH_SOURCE[0]}")"
# shellcheck source=apt_install.sh
source "$here/apt_install.sh"
# shellcheck source=debian_rust.sh
source "$here/debian_rust.sh"

install_debian_rust

if ! command -v x86_64-w64-mingw32-gcc >/dev/null 2>&1; then
    echo "setup_windows_toolchain: installing gcc-mingw-w64-x86-64"
    apt_install gcc-mingw-w64-x86-64
fi

if [ ! -x /usr/lib/wine/wine64 ]; then
    echo "setup_windows_toolchain: installing wine64"
    apt_install wine64
fi

echo "setup_windows_toolchain: $(/usr/bin/rustc --version), $(x86_64-w64-mingw32-gcc --version | head -n1), $(/usr/lib/wine/wine64 --version) ready"
