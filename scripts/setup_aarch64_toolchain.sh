#!/usr/bin/env bash
# Installs (idempotently) what the aarch64-linux FMU binaries need on this Debian (bookworm)
# machine:
#   - Debian's Rust toolchain with the std sources (debian_rust.sh): Debian ships no prebuilt
#     std for aarch64-unknown-linux-gnu that this rustc could use (rustup cannot add targets
#     here), so std is compiled for it from rust-web-src (-Zbuild-std), as for win64;
#   - the aarch64 cross C toolchain (gcc-aarch64-linux-gnu, with libc6-dev-arm64-cross, the
#     aarch64 glibc in /usr/aarch64-linux-gnu), the linker of that target and the compiler of
#     the FMI 3.0 C test host;
#   - qemu-user (qemu-aarch64), which runs the aarch64 test host and the .so files in the test
#     suite, with -L /usr/aarch64-linux-gnu.
# Run from anywhere; `cargo xtask package` and `cargo xtask test` call it. Safe to run
# repeatedly: it only installs what is missing.
set -euo pipefail

here="$(dirname "${BASH_SOURCE[0]}")"
# shellcheck source=apt_install.sh
source "$here/apt_install.sh"
# shellcheck source=debian_rust.sh
source "$here/debian_rust.sh"

install_debian_rust

if ! command -v aarch64-linux-gnu-gcc >/dev/null 2>&1 || [ ! -f /usr/aarch64-linux-gnu/lib/libc.so.6 ]; then
    echo "setup_aarch64_toolchain: installing gcc-aarch64-linux-gnu libc6-dev-arm64-cross"
    apt_install gcc-aarch64-linux-gnu libc6-dev-arm64-cross
fi

if ! command -v qemu-aarch64 >/dev/null 2>&1; then
    echo "setup_aarch64_toolchain: installing qemu-user"
    apt_install qemu-user
fi

echo "setup_aarch64_toolchain: $(/usr/bin/rustc --version), $(aarch64-linux-gnu-gcc --version | head -n1), $(qemu-aarch64 --version | head -n1) ready"
