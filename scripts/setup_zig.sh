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

if [ ! -x "$venv/bin/python" ]; then
    echo "setup_zig: creating $venv"
    if ! python3 -m venv "$venv"; then
        rm -rf "$venv"
        echo "setup_zig: installing python3-venv"
        apt_install python3-venv
        python3 -m venv "$venv"
    fi
fi

stamp="$venv/.requirements-installed"
if [ ! -f "$stamp" ] || ! cmp -s "$requirements" "$stamp"; then
    echo "setup_zig: installing $(tr '\n' ' ' < "$requirements")"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$requirements"
    cp "$requirements" "$stamp"
fi

echo "setup_zig: zig $("$venv/bin/python" -m ziglang version), $("$venv/bin/cargo-zigbuild" --version) ready in $venv"
