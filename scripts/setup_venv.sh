#!/usr/bin/env bash
# Creates (idempotently) the Python environment the FMU verification needs:
#   .venv/ with pinned fmpy, pytest and lxml from PyPI, and xmllint (Debian package libxml2-utils).
# Run from anywhere; `cargo xtask test` calls it. Safe to run repeatedly: it only installs what is missing.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo_root/.venv"
requirements="$repo_root/tests/python/requirements.txt"

if ! command -v xmllint >/dev/null 2>&1; then
    echo "setup_venv: installing xmllint (libxml2-utils)"
    sudo_cmd=()
    if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
    "${sudo_cmd[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq libxml2-utils >/dev/null
fi

if [ ! -x "$venv/bin/python" ]; then
    echo "setup_venv: creating $venv"
    python3 -m venv "$venv"
fi

# A stamp holding the requirements' content: pip runs only when they changed.
stamp="$venv/.requirements-installed"
if [ ! -f "$stamp" ] || ! cmp -s "$requirements" "$stamp"; then
    echo "setup_venv: installing $(tr '\n' ' ' < "$requirements")"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$requirements"
    cp "$requirements" "$stamp"
fi

"$venv/bin/python" -c "import fmpy, pytest, lxml; print('setup_venv: fmpy', fmpy.__version__, 'ready in', '$venv')"
