"""The Python package's `simulate` (ehra_harness, PyO3) against the `harness run` command: the same
scenario and overrides give the CSV's values to the bit, and bad input raises HarnessError with
the Rust message (file:line for a bad scenario file); the result goes into a pandas DataFrame as
fmpy's does; and the GIL is released while a run steps, so two threads simulate at once."""

import os
import pickle
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import ehra_harness  # installed into the venv by scripts/setup_venv.sh

from conftest import REPO_ROOT, harness_cmd, scenario_copy


def harness_run_csv(scenario, out, sets):
    cmd = harness_cmd() + ["run", str(scenario), "-o", str(out)]
    for name, value in sets.items():
        cmd += ["--set", f"{name}={value}"]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO_ROOT, timeout=120)
    assert r.returncode == 0, f"{' '.join(cmd)} failed:\n{r.stderr}"
    header = out.read_text().splitlines()[0]
    return [c.strip('"') for c in header.split(",")], np.loadtxt(out, delimiter=",", skiprows=1)


@pytest.mark.parametrize("sets", [{}, {"controller.controller": 1, "plant.seed": 7, "controller.ref_frequency": 0.2}])
def test_simulate_equals_harness_run_to_the_bit(tmp_path, sets):
    scenario = scenario_copy("S1", tmp_path)
    names, csv = harness_run_csv(scenario, tmp_path / "cli.csv", sets)
    result = ehra_harness.simulate(scenario, set=sets, out=tmp_path / "py.csv")
    assert list(result.dtype.names) == names
    assert result.shape == (csv.shape[0],) == (2001,)
    for j, name in enumerate(names):
        assert np.array_equal(result[name], csv[:, j]), name
    # `out` writes the same file as `harness run -o`
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    # a live closed loop, not two equal dead runs
    assert np.ptp(result["plant.theta"]) > 1.5


def test_simulate_overrides_change_the_run(tmp_path):
    scenario = scenario_copy("S1", tmp_path)
    a = ehra_harness.simulate(scenario)
    b = ehra_harness.simulate(scenario, set={"controller.ref_amplitude": 0.5})
    assert np.max(np.abs(b["controller.theta_ref"])) == pytest.approx(0.5, rel=1e-6)
    assert np.max(np.abs(a["controller.theta_ref"])) == pytest.approx(1.0, rel=1e-6)


def test_bad_scenario_raises_with_file_and_line(tmp_path):
    bad = tmp_path / "bad.toml"
    text = scenario_copy("S1", tmp_path).read_text()
    text = text.replace("step = 0.01", "step = 0.01\nstpo_time = 3.0")
    bad.write_text(text)
    line = text.splitlines().index("stpo_time = 3.0") + 1
    with pytest.raises(ehra_harness.HarnessError, match=rf"bad\.toml:{line}:.*stpo_time") as e:
        ehra_harness.simulate(bad)
    # it pickles (Dask carries a worker's errors to the client that way)
    again = pickle.loads(pickle.dumps(e.value))
    assert type(again) is ehra_harness.HarnessError and str(again) == str(e.value)


@pytest.mark.parametrize(
    "sets,message",
    [
        ({"plant.no_such_variable": 1.0}, "no_such_variable"),
        ({"nowhere": 1.0}, "instance.variable"),
        ({"controller.controller": "NOT_A_LAW"}, "NOT_A_LAW"),
        ({"plant.seed": 2**40}, "32-bit"),
    ],
)
def test_bad_overrides_raise(tmp_path, sets, message):
    with pytest.raises(ehra_harness.HarnessError, match=message):
        ehra_harness.simulate(scenario_copy("S1", tmp_path), set=sets)


def test_the_command_line_form(tmp_path):
    """`python -m ehra_harness simulate … -o` writes the file that `simulate(…, out=…)` writes and
    holds every column of the returned array, bit for bit (on a copy of S1 whose system is the .ssp
    under test). Seen to fail with the command line given `plant.seed=8` (the noisy measured columns
    and everything downstream of them differ) and with one column of the array shifted by a row."""
    scenario = scenario_copy("S1", tmp_path)
    sets = {"controller.controller": 1, "plant.seed": 7}
    out = tmp_path / "s1.csv"
    cmd = [sys.executable, "-m", "ehra_harness", "simulate", str(scenario),
           "--set", "controller.controller=1", "--set", "plant.seed=7", "-o", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    ours = ehra_harness.simulate(scenario, set=sets, out=tmp_path / "py.csv")
    assert out.read_bytes() == (tmp_path / "py.csv").read_bytes()
    header = [c.strip('"') for c in out.read_text().splitlines()[0].split(",")]
    assert header == list(ours.dtype.names)
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (ours.shape[0], len(header)) == (2001, len(header))
    for j, name in enumerate(header):
        assert np.array_equal(data[:, j], ours[name]), name
    # a live PID loop on that seed, not two equal dead runs
    assert np.ptp(ours["plant.theta"]) > 1.5


def test_the_result_is_a_pandas_dataframe(tmp_path):
    import pandas as pd  # in tests/python/requirements.txt

    result = ehra_harness.simulate(scenario_copy("S1", tmp_path))
    df = pd.DataFrame(result)
    assert list(df.columns) == list(result.dtype.names) and df.columns[0] == "time"
    assert len(df) == 2001 and (df.dtypes == np.float64).all()
    assert np.array_equal(df["plant.theta"].to_numpy(), result["plant.theta"])
    assert df["time"].iloc[-1] == pytest.approx(20.0) and df["time"].is_monotonic_increasing


def _wall_time(work, threads):
    """Seconds for `threads` threads each running `work()`, started together."""
    ts = [threading.Thread(target=work) for _ in range(threads)]
    t0 = time.perf_counter()
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    return time.perf_counter() - t0


def _parallel_ratio(work, tries=7):
    """The best (lowest) over a few tries of: two threads' wall time / one thread's. About 1 when
    the work releases the GIL and two cores are free, about 2 or more when it holds the GIL (a
    C call that holds it, `sum(range(n))` of the same length, measured 1.86 to 1.95 this way).
    Short tries, and the best of them: on a machine loaded by other processes, some try finds two
    cores free (at load 14 on 2 cores the best of 7 was 0.94 to 1.19 for simulate)."""
    return min(_wall_time(work, 2) / _wall_time(work, 1) for _ in range(tries))


def test_two_threads_simulate_in_about_the_time_of_one(tmp_path):
    assert len(os.sched_getaffinity(0)) >= 2, "this test needs two cores to run two threads at once"
    scenario = scenario_copy("S1", tmp_path)
    first = ehra_harness.simulate(scenario)  # loads the FMUs' libraries once
    assert len(first) == 2001
    results = []

    def run():
        results.append(ehra_harness.simulate(scenario))

    ratio = _parallel_ratio(run)
    # every run computed the full loop, the same in every thread
    assert len(results) == 7 * 3 and all(np.array_equal(r, first) for r in results)
    assert ratio < 1.6, f"two threads took {ratio:.2f}x one thread's time: the GIL is held while simulating"
