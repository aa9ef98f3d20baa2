"""`harness run … -o run.parquet`: pandas (through pyarrow) reads the Parquet file, and it holds
the same columns, in the same order, with the same float64 bits as the CSV of the same run read
back (numpy's correctly rounded parser). S1 with noisy sensors (seeded), so that the
values use all 17 digits; and an interrupted run's `*.incomplete.parquet` is readable."""

import signal
import subprocess
import time

import numpy as np
import pandas as pd

from conftest import REPO_ROOT, harness_cmd, scenario_copy

TIMEOUT = 120  # s, for each harness run


def run(sc, out, *extra):
    cmd = harness_cmd() + ["run", str(sc), "-o", str(out), *extra]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=REPO_ROOT, timeout=TIMEOUT)


def bits(frame):
    return frame.to_numpy(dtype=np.float64).view(np.uint64)


def test_the_parquet_file_holds_the_csvs_values_bit_for_bit(tmp_path):
    sc = scenario_copy("S1", tmp_path)
    noise = ["--set", "plant.sigma_theta=2e-4", "--set", "plant.sigma_p=2e4"]
    for out in ["run.csv", "run.parquet"]:
        r = run(sc, tmp_path / out, *noise)
        assert r.returncode == 0, f"{out}: {r.stderr}"
        assert not (tmp_path / out.replace("run.", "run.incomplete.")).exists()
    csv_names = pd.read_csv(tmp_path / "run.csv", nrows=0).columns
    csv = np.loadtxt(tmp_path / "run.csv", delimiter=",", skiprows=1)  # correctly rounded parsing
    pq = pd.read_parquet(tmp_path / "run.parquet")
    assert list(pq.columns) == list(csv_names)
    assert list(pq.columns[:1]) == ["time"] and len(pq.columns) > 20
    assert pq.shape == csv.shape == (2001, len(csv_names))
    assert all(pq.dtypes == np.float64)
    assert np.array_equal(bits(pq), csv.view(np.uint64))
    # The noise is on: the measured angle is not the true one.
    assert not np.array_equal(pq["plant.theta_meas"], pq["plant.theta"])


def test_an_interrupted_run_leaves_a_readable_incomplete_parquet(tmp_path):
    """Ctrl-C (SIGINT) half a second into a paced 20 s run: the file is closed at the next
    communication point and renamed; pandas reads every row up to there, t = 0, 0.01, …"""
    sc = scenario_copy("S1", tmp_path)
    out = tmp_path / "run.parquet"
    cmd = harness_cmd() + ["run", str(sc), "-o", str(out), "--real-time"]
    child = subprocess.Popen(cmd, cwd=REPO_ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not out.exists() and time.monotonic() < deadline and child.poll() is None:
            time.sleep(0.01)
        time.sleep(0.5)
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=TIMEOUT)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait(timeout=10)
    assert child.returncode == 1, err
    assert "interrupted (Ctrl-C)" in err, err
    assert not out.exists()
    pq = pd.read_parquet(tmp_path / "run.incomplete.parquet")
    assert 10 < len(pq) < 2001, len(pq)
    assert np.array_equal(pq["time"].to_numpy(), np.arange(len(pq)) * 0.01)
