"""Every test of tests/python runs under pytest-timeout: the configured default limit is the
300 s that docs/verification.md states and uses the thread method, and a test that hangs past its limit fails
with every thread's stack printed, instead of the suite waiting forever. Every child process a
test waits on has a limit of its own (`timeout=`), so that a hung child fails its test and is
killed, instead of pytest-timeout ending the session with the child left running."""

import ast
import pathlib
import subprocess
import sys
import textwrap

import pytest

pytest.importorskip("pytest_timeout", reason="run scripts/setup_venv.sh: it installs pytest-timeout")

from conftest import REPO_ROOT

INI = REPO_ROOT / "tests" / "python" / "pytest.ini"


def test_a_default_timeout_with_stack_dumps_is_configured(pytestconfig):
    assert pytestconfig.inipath == INI, f"pytest read {pytestconfig.inipath}, not {INI}"
    assert float(pytestconfig.getini("timeout")) == 300, "docs/verification.md states 300 s per test"
    assert pytestconfig.getini("timeout_method") == "thread"
    # and it is in force for this run (not overridden to 0 on the command line)
    assert float(pytestconfig.getoption("timeout") or pytestconfig.getini("timeout")) > 0


def test_a_hanging_test_fails_with_its_stack(tmp_path):
    test = tmp_path / "test_hangs.py"
    test.write_text(textwrap.dedent("""
        import threading

        def test_waits_forever():
            threading.Event().wait()
    """))
    # the same settings file, with the limit lowered so that this takes seconds
    cmd = [sys.executable, "-m", "pytest", "-c", str(INI), "--rootdir", str(tmp_path),
           "-o", "timeout=2", "-p", "no:cacheprovider", str(test)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 1, out
    assert "Timeout" in out and "test_waits_forever" in out, out
    # the thread method's stack dump names where the test waited
    assert "Stack of MainThread" in out and "threading.Event().wait()" in out, out


#: The subprocess functions that wait for the child and take a `timeout=`.
WAITING = {"run", "call", "check_call", "check_output"}


def calls_without_a_timeout(source: str, name: str) -> list:
    """`file:line` of every `subprocess.run(...)` (and call/check_call/check_output) in `source`
    that passes no `timeout=` (a `**kwargs` is not taken on trust)."""
    out = []
    for node in ast.walk(ast.parse(source, name)):
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr in WAITING
            and isinstance(node.func.value, ast.Name)
            and node.func.value.id == "subprocess"
            and not any(k.arg == "timeout" for k in node.keywords)
        ):
            out.append(f"{name}:{node.lineno}")
    return out


def test_every_subprocess_wait_in_tests_python_has_its_own_timeout():
    """Seen failing with the timeout= of test_harness_vs_fmpy.py's harness run removed
    ("test_harness_vs_fmpy.py:30")."""
    here = pathlib.Path(__file__).parent
    files = sorted(here.glob("*.py"))
    assert len(files) > 20, files
    missing = [m for f in files for m in calls_without_a_timeout(f.read_text(), f.name)]
    assert missing == [], f"subprocess calls without timeout=: {missing}"
    # The scan itself finds a call without one, over several lines too.
    assert calls_without_a_timeout("import subprocess\nsubprocess.run(\n    ['true'],\n    check=True)\n", "x.py") == ["x.py:2"]
    assert calls_without_a_timeout("import subprocess\nsubprocess.run(['true'], timeout=5)\n", "x.py") == []
