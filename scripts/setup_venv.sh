#!/usr/bin/env bash
# Creates (idempotently) the test environment: the Python environment the FMU verification needs
#   (.venv/ with pinned fmpy, pytest, pytest-timeout, lxml, libcosimpy, numpy, pandas, pyarrow, dask[distributed],
#   maturin, auditwheel and pythonfmu from PyPI, and the project's own Python package: a manylinux
#   wheel built from python/ into target/wheels/ and installed from that file), xmllint (Debian
#   package libxml2-utils), valgrind (Debian package valgrind) for the memory-safety test of the
#   Rust suite, and the zip writers the archive tests use (Debian packages zip and 7zip).
# Run from anywhere; `cargo xtask test` calls it. Safe to run repeatedly: it only installs what is missing.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo_root/.venv"
requirements="$repo_root/tests/python/requirements.txt"

# shellcheck source=apt_install.sh
source "$repo_root/scripts/apt_install.sh"
# shellcheck source=venv_install.sh
source "$repo_root/scripts/venv_install.sh"

if ! command -v xmllint >/dev/null 2>&1; then
    echo "setup_venv: installing xmllint (libxml2-utils)"
    apt_install libxml2-utils
fi

if ! command -v valgrind >/dev/null 2>&1; then
    echo "setup_venv: installing valgrind"
    apt_install valgrind
fi

# The archive writers of tests/python/test_archive_writers.py: Info-ZIP zip and 7-Zip (7zz).
if ! command -v zip >/dev/null 2>&1; then
    echo "setup_venv: installing zip"
    apt_install zip
fi
if ! command -v 7zz >/dev/null 2>&1; then
    echo "setup_venv: installing 7zip"
    apt_install 7zip
fi

venv_with_requirements setup_venv "$venv" "$requirements"

# The Python package (python/, maturin + PyO3): a wheel FILE built from this tree into
# target/wheels/, tagged manylinux_2_17 (manylinux2014, PEP 599: it installs on every glibc >= 2.17).
# maturin links it with zig (`--zig`; zig and cargo-zigbuild from scripts/setup_zig.sh, found
# through CARGO_ZIGBUILD_PYTHON_PATH) against zig's glibc 2.17 stubs, checks the extension against
# the policy, as auditwheel does, and refuses to build one that needs a newer glibc; then the wheel
# is installed into the venv from that file; tests/python/test_python_wheel.py installs the same file into a fresh venv. A stamp holding
# a hash of every source the wheel is built from, and the wheel's path: the (minutes-long) release
# build runs only when one of them changed or the file is gone. maturin comes pinned from the
# requirements.
wheel_sources() {
    (cd "$repo_root" && find Cargo.toml Cargo.lock python fmi2-sys harness study \
        -path python/target -prune -o -path study/benches -prune -o -path '*/__pycache__' -prune -o -type f \
        \( -name '*.rs' -o -name '*.c' -o -name '*.toml' -o -name '*.py' -o -name Cargo.lock \) -print \
        | LC_ALL=C sort | xargs sha256sum | sha256sum | cut -d' ' -f1)
}
wheel_dir="$repo_root/target/wheels"
wheel_policy=manylinux_2_17
wheel_stamp="$venv/.ehra-harness-installed"
wheel_record="$venv/.ehra-harness-wheel"
wheel_hash="$(wheel_sources) $wheel_policy zig $(tr "\n" " " < "$repo_root/scripts/zig-requirements.txt")"
if [ ! -f "$wheel_stamp" ] || [ "$(cat "$wheel_stamp")" != "$wheel_hash" ] \
    || [ ! -f "$wheel_record" ] || [ ! -f "$(cat "$wheel_record")" ]; then
    echo "setup_venv: building the ehra_harness wheel ($wheel_policy) into $wheel_dir and installing it"
    mkdir -p "$wheel_dir"
    rm -f "$wheel_dir"/ehra_harness-*.whl
    bash "$repo_root/scripts/setup_zig.sh"
    PATH="$venv/bin:$PATH" CARGO_ZIGBUILD_PYTHON_PATH="$repo_root/.venv-zig/bin/python" \
        "$venv/bin/maturin" build --release --quiet --zig \
        --manifest-path "$repo_root/python/Cargo.toml" --compatibility "$wheel_policy" --out "$wheel_dir"
    wheel="$(ls "$wheel_dir"/ehra_harness-*.whl)"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$wheel"
    echo "$wheel" > "$wheel_record"
    echo "$wheel_hash" > "$wheel_stamp"
fi
# numpy, the wheel's one dependency, as a file beside it: the fresh-venv test installs from that
# folder alone (no network during the tests).
numpy_pin="$(sed -n 's/^numpy==//p' "$requirements")"
if ! ls "$wheel_dir"/numpy-"$numpy_pin"-*.whl >/dev/null 2>&1; then
    echo "setup_venv: fetching the numpy $numpy_pin wheel into $wheel_dir"
    "$venv/bin/python" -m pip download --quiet --disable-pip-version-check --no-deps --only-binary :all: \
        -d "$wheel_dir" "numpy==$numpy_pin"
fi

"$venv/bin/python" -c "import fmpy, pytest, pytest_timeout, pandas, pyarrow, auditwheel, lxml, libcosimpy, dask.distributed, ehra_harness; print('setup_venv: fmpy', fmpy.__version__, 'and ehra_harness ready in', '$venv')"
