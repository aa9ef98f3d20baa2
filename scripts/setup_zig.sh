#!/usr/bin/env bash
# Installs (idempotently) the linker of every shipped Linux binary: zig (PyPI's `ziglang`) and
# `cargo-zigbuild` (PyPI), pinned in scripts/zig-requirements.txt, into a tool venv of their own,
# `.venv-zig/` at the repository root (not `.venv/`: packaging must not need the test
# environment, and a `cargo clean` must not remove it). zig links against the glibc 2.17 symbol
# stubs it ships, so the `.so` files and programs it links load on every glibc >= 2.17
# (manylinux2014: RHEL 7/8, Ubuntu 20.04, Debian 11, SLES 15 and later), whatever the glibc of
# the build machine.
# Run from anywhere; `cargo xtask package`, `cargo xtask test` and scripts/setup_venv.sh call it.
# Safe to run repeatedly: pip runs only when the pins changed (a stamp holds them).
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo_root/.venv-zig"
requirements="$repo_root/scripts/zig-requirements.txt"

# shellcheck source=apt_install.sh
source "$repo_root/scripts/apt_install.sh"
# shellcheck source=venv_install.sh
source "$repo_root/scripts/venv_install.sh"

venv_with_requirements setup_zig "$venv" "$requirements"

echo "setup_zig: zig $("$venv/bin/python" -m ziglang version), $("$venv/bin/cargo-zigbuild" --version) ready in $venv"
