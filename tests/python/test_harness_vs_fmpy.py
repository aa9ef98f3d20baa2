"""Verification of the harness against an independent master: the same closed loop (same FMUs,
same parameters, same seed, the SPEC §4 protocol) driven by fmpy's FMU2Slave must give the harness's
CSV bit for bit, for S1 with HOSMC + EHGO and S3 with PID (and the others for good measure): the
harness writes each float64 in the shortest form that reads back to the same value (ryu), Python's
`float()` reads it back correctly rounded, and the two float64 arrays are compared as their
64-bit patterns (so -0.0 against 0.0, or one unit in the last place, is a failure).

The fmpy master (`conftest.fmpy_closed_loop`) reads the same inputs the harness does — the .ssp's bindings, the scenario
TOML, the .ssv gain file — but implements the stepping itself, from the SPEC text:
  parameters before fmi2EnterInitializationMode, inputs during it, then at each t_k = k·h:
  plant outputs → controller inputs → pump_speed_cmd → plant input → record → doStep both.
"""

import math
import subprocess

import numpy as np
import pytest

from conftest import CONTROLLERS, REPO_ROOT, first_different_bits, fmpy_closed_loop, harness_cmd, read_csv_exact


def harness_csv(ssp_path, scenario_id, controller, tmp_path):
    """Run the harness on a copy of scenarios/<id>.toml whose system is the .ssp under test."""
    src = REPO_ROOT / "scenarios" / f"{scenario_id}.toml"
    text = src.read_text()
    lines = [f'system = "{ssp_path}"' if l.startswith("system =") else l for l in text.splitlines()]
    text = "\n".join(lines).replace('file = "gains/', f'file = "{REPO_ROOT / "scenarios" / "gains"}/')
    sc = tmp_path / f"{scenario_id}.toml"
    sc.write_text(text)
    out = tmp_path / f"{scenario_id}_{controller}.csv"
    cmd = harness_cmd() + ["run", str(sc), "-o", str(out), "--set", f"controller.controller={CONTROLLERS[controller]}"]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO_ROOT, timeout=120)
    assert r.returncode == 0, f"{' '.join(cmd)} failed:\n{r.stderr}"
    names, data = read_csv_exact(out)
    return sc, names, data


@pytest.mark.parametrize(
    "scenario_id,controller",
    [("S1", "hosmc_ehgo"), ("S3", "pid"), ("S1", "smc"), ("S2", "smc_ehgo"), ("E2x", "hosmc_ehgo")],
)
def test_harness_equals_an_independent_fmpy_master(ssp_path, scenario_id, controller, tmp_path):
    sc, names, ours = harness_csv(ssp_path, scenario_id, controller, tmp_path)
    assert names[0] == "time"
    for needed in ["controller.theta_ref", "plant.theta", "plant.theta_meas", "controller.pump_speed_cmd", "plant.p1",
                   "plant.p2", "plant.zeta4", "controller.zeta4_hat"]:
        assert needed in names, needed
    theirs = fmpy_closed_loop(ssp_path, sc, controller, names[1:])
    assert ours.shape == theirs.shape == (2001, len(names))
    assert ours.dtype == theirs.dtype == np.float64
    where = first_different_bits(ours, theirs)
    if where is not None:
        k, j = where
        pytest.fail(f"{names[j]} at t = {ours[k, 0]}: harness {ours[k, j]!r}, fmpy {theirs[k, j]!r} "
                    f"(bits {ours[k, j:j + 1].view(np.uint64)[0]:#018x} vs {theirs[k, j:j + 1].view(np.uint64)[0]:#018x})")
    # Not a trivially equal pair of dead runs: the loop tracks the 1 rad sine.
    e = ours[:, names.index("controller.theta_ref")] - ours[:, names.index("plant.theta")]
    assert math.sqrt(np.mean(e[200:] ** 2)) < 0.3  # PID under the 20 N·m payload of S3: ~0.1 rad
    assert np.ptp(ours[:, names.index("plant.theta")]) > 1.5


def test_the_bitwise_comparison_sees_one_ulp_and_the_sign_of_zero(tmp_path):
    """The comparison itself: the CSV text reads back to the very bits written, and one unit in
    the last place or -0.0 for 0.0 is a difference."""
    values = np.array([[0.0, 0.1, 1e-7, -2.5e-310, 1.0 / 3.0, 6.02214076e23]])
    path = tmp_path / "x.csv"
    path.write_text('"time","a","b","c","d","e"\n' + ",".join(repr(float(v)) for v in values[0]) + "\n")
    _, back = read_csv_exact(path)
    assert first_different_bits(back, values) is None
    one_ulp = values.copy()
    one_ulp[0, 4] = np.nextafter(one_ulp[0, 4], 1.0)
    assert first_different_bits(one_ulp, values) == (0, 4)
    signed = values.copy()
    signed[0, 0] = -0.0
    assert first_different_bits(signed, values) == (0, 0)
