"""The shipped `.ssp` run as a user runs it: `fmpy.ssp.simulate_ssp(ssp, stop_time=20,
step_size=0.01)` with no `parameter_set`. fmpy parses the parameter bindings but does not apply
them, so the FMUs run on their own start values. The controller's start values are the
master-independent ones the `.ssp` binds (`timing` = 2, one-sample delay, `s2_estimator` = 2,
finite difference), so fmpy's Jacobi master computes the harness's loop; with the old defaults
(`timing` = 1, zero delay) HOSMC + EHGO oscillated at the pump limit (683 mrad RMS).

Seen failing: on a copy of the .ssp whose controller.ssv binds timing = 1 (a binding that is not
the FMU's start value, as timing = 2 was against the old defaults), the first test named
`controller.timing` and the second found the plain run and the harness's apart.
"""

import math
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.ssp.simulation import simulate_ssp

from test_cross_master import N, STEP, STOP, assert_same, harness_run, scenario, ssp_bindings


def start_values(ssp_path, tmp_path):
    """instance -> {variable: start value as text} of the FMUs inside the .ssp."""
    out = {}
    with zipfile.ZipFile(ssp_path) as z:
        for inst in ["plant", "controller"]:
            fmu = tmp_path / f"{inst}.fmu"
            fmu.write_bytes(z.read(f"resources/ehra_{inst}.fmu"))
            md = read_model_description(str(fmu), validate=False)
            out[inst] = {v.name: v.start for v in md.modelVariables}
    return out


def differs(ty, bound, start):
    if start is None:
        return True
    if ty == "Real":
        return float(bound) != float(start)
    return int(bound) != int(start)


def test_the_controller_binds_nothing_but_its_own_start_values(ssp_path, tmp_path):
    starts = start_values(ssp_path, tmp_path)
    off = sorted(
        f"{inst}.{name}"
        for inst, bound in ssp_bindings(ssp_path).items()
        for name, (ty, value) in bound.items()
        if differs(ty, value, starts[inst][name])
    )
    assert off == [], f"bindings that a master ignoring them would miss: {off}"
    assert starts["controller"]["timing"] == "2" and starts["controller"]["s2_estimator"] == "2"


def rms_after_2s(t, theta):
    late = t >= 2.0 - 1e-9
    ref = np.sin(2 * math.pi * 0.1 * t[late])
    return math.sqrt(float(np.mean((ref - theta[late]) ** 2)))


def test_plain_simulate_ssp_is_the_harness_loop(ssp_path, tmp_path):
    """Row i of simulate_ssp holds the connectors at t_{i+1} (see test_cross_master.py). Against
    `harness run` of the same .ssp (bindings applied): every binding is an FMU start value (test
    above), the FMUs are deterministic and the command depends on no current input, so any master
    order gives the same values, compared bit for bit (test_cross_master's assert_same)."""
    plain = simulate_ssp(str(ssp_path), stop_time=STOP, step_size=STEP)
    assert len(plain) == N and plain["time"][0] == 0.0
    theta = np.asarray(plain["plant.theta_meas"])
    u = np.asarray(plain["controller.pump_speed_cmd"])
    assert np.all(np.isfinite(theta)) and np.all(np.isfinite(u))

    same = harness_run(scenario(tmp_path, ssp_path), tmp_path / "h.csv")
    for name, theirs in [("plant.theta_meas", theta), ("controller.pump_speed_cmd", u)]:
        assert_same(f"plain simulate_ssp {name}", theirs, same[name][1:])

    t_next = np.asarray(plain["time"]) + STEP
    plain_rms = rms_after_2s(t_next, theta)
    print(f"S1 HOSMC + EHGO, plain simulate_ssp: RMS e {1e3 * plain_rms:.3f} mrad")
    assert plain_rms < 10e-3, "the loop oscillates (683 mrad with the zero-delay defaults)"
