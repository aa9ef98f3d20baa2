"""The ehra_harness wheel as a user gets it: the wheel FILE that scripts/setup_venv.sh built
(target/wheels/, recorded in .venv/.ehra-harness-wheel) is tagged manylinux_2_17 (manylinux2014: it
installs on every glibc >= 2.17), and auditwheel agrees that its extension keeps to that policy; installed from that file into a fresh venv (no
source tree on the path, its dependency numpy from the wheels folder, no network) it imports and
simulates a short scenario, with the same numbers as the package under test."""

import os
import pathlib
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest

ehra_harness = pytest.importorskip("ehra_harness", reason="run scripts/setup_venv.sh: it installs ./python")

from conftest import REPO_ROOT, scenario_copy

VENV = pathlib.Path(sys.prefix)


def the_wheel() -> pathlib.Path:
    """EHRA_WHEEL, else the wheel file scripts/setup_venv.sh built and installed."""
    given = os.environ.get("EHRA_WHEEL")
    if given:
        path = pathlib.Path(given)
    else:
        record = VENV / ".ehra-harness-wheel"
        assert record.is_file(), f"{record} is missing: run scripts/setup_venv.sh (it builds the wheel)"
        path = pathlib.Path(record.read_text().strip())
    assert path.is_file(), f"the wheel {path} is missing: run scripts/setup_venv.sh"
    return path


def test_the_wheel_is_tagged_manylinux_2_17_and_auditwheel_agrees():
    wheel = the_wheel()
    # name-version-python-abi-platform.whl: one abi3 wheel for CPython >= 3.11, manylinux_2_17
    # (maturin may add the legacy alias manylinux2014)
    m = re.fullmatch(r"ehra_harness-[^-]+-cp311-abi3-(.+)\.whl", wheel.name)
    assert m, wheel.name
    platforms = m.group(1).split(".")
    assert "manylinux_2_17_x86_64" in platforms, wheel.name
    assert set(platforms) <= {"manylinux_2_17_x86_64", "manylinux2014_x86_64"}, wheel.name
    r = subprocess.run([sys.executable, "-m", "auditwheel", "show", str(wheel)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    shown = " ".join(r.stdout.split())
    # "... is consistent with the following platform tag: "manylinux_2_17_x86_64"."
    policy = re.search(r'consistent with the following platform tag: "(manylinux_2_\d+_x86_64)"', shown)
    assert policy, shown
    assert policy.group(1) == "manylinux_2_17_x86_64", f"auditwheel: {policy.group(1)}, the file: {wheel.name}"


def test_the_wheel_file_installs_into_a_clean_venv_and_simulates(tmp_path):
    wheel = the_wheel()
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    py = venv / "bin" / "python"
    # Only the wheels folder as the index: the wheel itself and numpy, put there by setup_venv.sh.
    r = subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-index",
                        "--find-links", str(wheel.parent), str(wheel)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    scenario = scenario_copy("S1", tmp_path)
    scenario.write_text(scenario.read_text().replace("stop_time = 20.0", "stop_time = 2.0"))
    script = textwrap.dedent("""
        import sys, ehra_harness
        print(ehra_harness.__file__)
        r = ehra_harness.simulate(sys.argv[1])
        print(len(r), ",".join(r.dtype.names))
        print(repr(float(r["plant.theta"][-1])))
    """)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    r = subprocess.run([str(py), "-c", script, str(scenario)], capture_output=True, text=True,
                       cwd=tmp_path, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    where, shape, last = r.stdout.splitlines()
    # the package came from the fresh venv, not from the source tree or the test venv
    assert pathlib.Path(where).resolve().is_relative_to(venv.resolve()), where
    assert not pathlib.Path(where).resolve().is_relative_to(REPO_ROOT.resolve()), where
    ours = ehra_harness.simulate(scenario)
    assert shape == f"{len(ours)} {','.join(ours.dtype.names)}" and len(ours) == 201
    assert float(last) == float(ours["plant.theta"][-1]) and np.ptp(ours["plant.theta"]) > 0
