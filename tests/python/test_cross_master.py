"""The shipped closed loop (`target/fmu/ehra_closed_loop.ssp`, one-sample-delay timing) gives the
same θ(t) in every master: the harness, fmpy's FMU2Slave driven Jacobi-style and
Gauss-Seidel-style, fmpy's `simulate_ssp` and libcosim (libcosimpy from PyPI). The controller's
command at t_k then depends on no input at t_k, so the order in which a master exchanges values
does not matter.

Each master's own semantics, and how the rows are matched:
- fmpy's `simulate_ssp` records a row per step with the step's *start* time and the outputs at
  its *end*: row i holds θ(t_{i+1}). It also starts every connection at 0.0 instead of
  exchanging the values at t_0: the controller's first measurement is 0 (θ_meas(t_0) is 0 here
  as well, θ0 = 0) and its pressures 0 (read by no law), and the plant's first command 0 (the
  delayed controller's own u_0). So the match is exact all the same.
- libcosim initialises by exchanging values during initialisation, then steps (Jacobi) and
  transfers after each step; a last-value observer read after step k holds θ(t_k).
"""

import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.simulation import simulate_ssp

from conftest import REPO_ROOT, first_different_bits, harness_cmd, read_csv_exact, scenario_copy
from test_harness_ssp import bindings_as_parameter_set

STOP, STEP = 20.0, 0.01
N = round(STOP / STEP)
#: fmpy's masters (FMU2Slave in either order, simulate_ssp) call the same FMU functions with the
#: same arguments (t_k = k·h) as the harness: the same float64 bits, compared exactly.
TOLERANCE = 0.0  # rad
#: libcosim passes t_k from an integer nanosecond clock, so its t_k differ from k·h in the last
#: bits; measured: 1.24e-14 rad over the 20 s. Bounded at 1e-13 rad.
LIBCOSIM_TOLERANCE = 1e-13  # rad


def scenario(tmp_path, ssp, body=""):
    sc = tmp_path / "shipped.toml"
    sc.write_text(
        f'description = "the shipped .ssp"\nsystem = "{ssp}"\nstop_time = {STOP}\nstep = {STEP}\n'
        f'record = ["plant.theta", "plant.theta_meas", "controller.theta_ref", "controller.pump_speed_cmd"]\n{body}'
    )
    return sc


def harness_run(scenario_path, out, *sets):
    cmd = harness_cmd() + ["run", str(scenario_path), "-o", str(out)]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO_ROOT, timeout=120)
    assert r.returncode == 0, f"{' '.join(cmd)} failed:\n{r.stderr}"
    header, data = read_csv_exact(out)
    return {name: data[:, j] for j, name in enumerate(header)}


@pytest.fixture(scope="module")
def harness_theta(ssp_path, tmp_path_factory):
    d = tmp_path_factory.mktemp("harness")
    return harness_run(scenario(d, ssp_path), d / "h.csv")


def ssp_bindings(ssp_path):
    """instance -> {variable: value} of the .ssp's parameter bindings."""
    out = {"plant": {}, "controller": {}}
    for p in bindings_as_parameter_set(ssp_path).parameters:
        inst, name = p.name.split(".", 1)
        out[inst][name] = (p.type, p.value)
    return out


def fmu2slave_loop(ssp_path, order, controller=None, record=None):
    """θ(t_k), k = 0..N, from both FMUs driven by fmpy's FMU2Slave API. `order` "gauss-seidel":
    plant outputs → controller inputs → controller output → plant input, then step; "jacobi":
    read every output first, then set every input, then step. `controller`: Integer settings
    bound over the .ssp's ({"timing": 1}); `record`: a dict that gets u(t_k) as "u"."""
    unpacked = pathlib.Path(extract(str(ssp_path)))
    bindings = ssp_bindings(ssp_path)
    for name, value in (controller or {}).items():
        assert bindings["controller"].get(name, ("Integer",))[0] == "Integer", name
        bindings["controller"][name] = ("Integer", value)
    fmus, var = {}, {}
    for name in ["plant", "controller"]:
        path = unpacked / "resources" / f"ehra_{name}.fmu"
        md = read_model_description(str(path), validate=False)
        var[name] = {v.name: v for v in md.modelVariables}
        fmus[name] = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                               modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        f = fmus[name]
        f.instantiate()
        f.setupExperiment(startTime=0.0, stopTime=STOP)
        for k, (ty, value) in bindings[name].items():
            vr = [var[name][k].valueReference]
            if ty == "Real":
                f.setReal(vr, [float(value)])
            else:
                f.setInteger(vr, [int(value)])
    for f in fmus.values():
        f.enterInitializationMode()
        f.exitInitializationMode()
    plant, ctrl = fmus["plant"], fmus["controller"]
    vr = lambda inst, n: var[inst][n].valueReference  # noqa: E731
    meas = ["theta_meas", "p1_meas", "p2_meas"]
    theta, commands = [], []
    for k in range(N + 1):
        t = k * STEP
        theta.append(plant.getReal([vr("plant", "theta")])[0])
        commands.append(ctrl.getReal([vr("controller", "pump_speed_cmd")])[0])
        if order == "jacobi":
            y = plant.getReal([vr("plant", n) for n in meas])
            u = ctrl.getReal([vr("controller", "pump_speed_cmd")])
            ctrl.setReal([vr("controller", n) for n in meas], y)
            plant.setReal([vr("plant", "pump_speed_cmd")], u)
        else:
            ctrl.setReal([vr("controller", n) for n in meas], plant.getReal([vr("plant", n) for n in meas]))
            plant.setReal([vr("plant", "pump_speed_cmd")], ctrl.getReal([vr("controller", "pump_speed_cmd")]))
        if k < N:
            plant.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            ctrl.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
    for f in fmus.values():
        f.terminate()
        f.freeInstance()
    if record is not None:
        record["u"] = np.array(commands)
    return np.array(theta)


def fmpy_ssp_run(ssp_path):
    """fmpy's own SSP master: its row i holds the connectors at t_{i+1}, i = 0..N-1."""
    result = simulate_ssp(str(ssp_path), stop_time=STOP, step_size=STEP,
                          parameter_set=bindings_as_parameter_set(ssp_path))
    assert len(result) == N and result["time"][0] == 0.0
    return result


def libcosim_theta(ssp_path, tmp_path):
    """θ(t_k), k = 1..N, from libcosim's own SSP loader, run in a subprocess so that its log
    (warnings such as "No such variable") can be checked."""
    script = tmp_path / "libcosim_run.py"
    script.write_text(f'''
import sys
import numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimLogging import log_output_level, CosimLogLevel
log_output_level(CosimLogLevel.WARNING)
ex = CosimExecution.from_ssp_file({str(ssp_path)!r})
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
index = {{s.name.decode(): s.index for s in ex.slave_infos()}}
theta_vr = [v.reference for v in ex.slave_variables(index["plant"]) if v.name.decode() == "theta"]
theta = []
for k in range({N}):
    ex.step()
    theta.append(obs.last_real_values(index["plant"], theta_vr)[0])
assert abs(ex.status().current_time * 1e-9 - {STOP}) < 1e-9, ex.status().current_time
np.save(sys.argv[1], np.array(theta))
''')
    out = tmp_path / "theta.npy"
    r = subprocess.run([sys.executable, str(script), str(out)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"libcosim run failed:\n{r.stdout}\n{r.stderr}"
    return np.load(out), r.stdout + r.stderr


def assert_same(name, theirs, ours, tolerance=TOLERANCE):
    """Within `tolerance`; at TOLERANCE (0) the float64 bit patterns must be equal (so that -0.0
    against 0.0 counts too)."""
    theirs, ours = np.asarray(theirs, dtype=np.float64), np.asarray(ours, dtype=np.float64)
    assert theirs.shape == ours.shape, (name, theirs.shape, ours.shape)
    worst = np.max(np.abs(theirs - ours))
    k = int(np.argmax(np.abs(theirs - ours)))
    assert worst <= tolerance, f"{name}: max |Δθ| = {worst:.3g} rad at row {k}"
    if tolerance == 0.0:
        where = first_different_bits(theirs, ours)
        assert where is None, f"{name}: row {where[0]}: {theirs[where]!r} vs {ours[where]!r} (bits differ)"
    print(f"{name}: max |Δ| = {worst:.3g}")


def test_fmu2slave_gauss_seidel_and_jacobi_equal_the_harness(ssp_path, harness_theta):
    ours = harness_theta["plant.theta"]
    for order in ["gauss-seidel", "jacobi"]:
        assert_same(f"FMU2Slave {order}", fmu2slave_loop(ssp_path, order), ours)


def test_fmpy_simulate_ssp_equals_the_harness(ssp_path, harness_theta):
    """fmpy records only the connectors, and θ is none: the same command sequence into the same
    deterministic plant FMU is the same θ(t), so the command and the measured angle (what the
    plant outputs) are compared bit for bit."""
    result = fmpy_ssp_run(ssp_path)
    ours = harness_theta
    assert_same("fmpy simulate_ssp θ_meas", np.asarray(result["plant.theta_meas"]), ours["plant.theta_meas"][1:])
    assert_same("fmpy simulate_ssp u", np.asarray(result["controller.pump_speed_cmd"]),
                ours["controller.pump_speed_cmd"][1:])


def test_libcosim_loads_without_warnings_and_equals_the_harness(ssp_path, harness_theta, tmp_path):
    theta, log = libcosim_theta(ssp_path, tmp_path)
    assert "warning" not in log.lower() and "error" not in log.lower(), log
    assert_same("libcosim", theta, harness_theta["plant.theta"][1:], LIBCOSIM_TOLERANCE)


def test_the_shipped_loop_tracks_within_1_5x_of_the_zero_delay_paper_loop(ssp_path, harness_theta, tmp_path):
    """S1 with HOSMC + EHGO: the .ssp as shipped (delay) against scenarios/S1.toml (zero delay)."""
    def rms(run):
        late = run["time"] >= 2.0 - 1e-9
        e = run["controller.theta_ref"][late] - run["plant.theta"][late]
        return math.sqrt(np.mean(e**2))

    delayed = rms(harness_theta)
    scenario_copy("S1", tmp_path)  # the .ssp under test
    zero_delay = rms(harness_run(tmp_path / "S1.toml", tmp_path / "s1.csv", "controller.controller=4"))
    print(f"S1 HOSMC + EHGO: delayed {1e3 * delayed:.3f} mrad, zero delay {1e3 * zero_delay:.3f} mrad")
    assert delayed <= 1.5 * zero_delay, f"{delayed:.3e} vs {zero_delay:.3e}"
    assert zero_delay < 5e-3, "the zero-delay S1 result is the paper study's (3.2 mrad)"


DELAYED = ["controller.timing=2", "controller.s2_estimator=2"]
LAWS = {"pid": 1, "smc": 2, "smc_ehgo": 3, "hosmc_ehgo": 4}


def metrics(run):
    """RMS e and TV(u) per second over t ≥ 2 s (SPEC §6)."""
    late = run["time"] >= 2.0 - 1e-9
    e = run["controller.theta_ref"][late] - run["plant.theta"][late]
    u = run["controller.pump_speed_cmd"][late]
    t = run["time"][late]
    return math.sqrt(np.mean(e**2)), float(np.sum(np.abs(np.diff(u))) / (t[-1] - t[0]))


# The factors the documentation quotes for the delayed timing (README.md, docs/using-the-fmus.md)
# as printed (one decimal): claim (a)'s min(RMS pid, RMS smc) / max(RMS smc_ehgo, RMS hosmc_ehgo)
# and claim (b)'s TV(u) smc_ehgo / TV(u) hosmc_ehgo, in each scenario it names.
DELAYED_FACTORS = {"S1": (3.3, 10.2), "S3": (13.0, 11.0), "E1": (3.2, 18.3)}


@pytest.mark.parametrize("scenario_id", sorted(DELAYED_FACTORS))
def test_claims_a_and_b_hold_with_the_delayed_timing(scenario_id, ssp_path, tmp_path):
    """The rules of study/src/claims.rs (CLAIM_A_FACTOR = 3, CLAIM_B_FACTOR = 10) on S1, S3 and E1
    run with the shipped .ssp's timing: (a) both EHGO-based laws are at least 3x more accurate than
    PID and than SMC; (b) HOSMC + EHGO has at least 10x less TV(u) than SMC + EHGO. Both factors
    also equal the documented ones to the one decimal printed (within half a unit of it: the
    solver's own error moves these metrics by less than 1e-3 of a unit, as the S1 table's test in
    study/tests/paper_study.rs measures).

    Seen failing (in E1 only, which the S1-only test this replaces could not see) with E1's payload
    set to 100 N in scenarios/E1.toml: (a) 4.33x against the documented 3.2x."""
    scenario_copy(scenario_id, tmp_path)  # the .ssp under test
    m = {}
    for law, code in LAWS.items():
        run = harness_run(tmp_path / f"{scenario_id}.toml", tmp_path / f"{law}.csv",
                          f"controller.controller={code}", *DELAYED)
        m[law] = metrics(run)
        print(f"{scenario_id} delayed {law}: RMS e {1e3 * m[law][0]:.2f} mrad, TV(u) {m[law][1]:.0f} rad/s per s")
    worst_ehgo = max(m["smc_ehgo"][0], m["hosmc_ehgo"][0])
    best_other = min(m["pid"][0], m["smc"][0])
    factor_a = best_other / worst_ehgo
    factor_b = m["smc_ehgo"][1] / m["hosmc_ehgo"][1]
    print(f"{scenario_id} delayed: (a) {factor_a:.3f}x, (b) {factor_b:.3f}x")
    assert factor_a >= 3.0, f"(a) in {scenario_id}: {best_other:.4g} vs {worst_ehgo:.4g}"
    assert factor_b >= 10.0, f"(b) in {scenario_id}: {m['smc_ehgo'][1]:.0f} vs {m['hosmc_ehgo'][1]:.0f}"
    readme_a, readme_b = DELAYED_FACTORS[scenario_id]
    assert abs(factor_a - readme_a) <= 0.05, f"(a) in {scenario_id}: {factor_a:.3f}x, README says {readme_a}x"
    assert abs(factor_b - readme_b) <= 0.05, f"(b) in {scenario_id}: {factor_b:.3f}x, README says {readme_b}x"


def test_zero_delay_timing_oscillates_under_a_jacobi_master_and_tracks_under_ours(ssp_path, tmp_path):
    """The documented limit (docs/limits.md): with `timing` = 1 (zero delay) the command at
    t_k depends on θ_meas(t_k), so the master's order matters. A Jacobi master (fmpy's FMU2Slave
    reading every output before setting any input, as simulate_ssp and libcosim do) pairs u_k
    with y_k−1 and the EHGO laws oscillate at the pump limit; the Gauss-Seidel order the
    dependencies ask for (plant → controller → plant) gives the harness's own run bit for bit,
    which tracks. The shipped .ssp (HOSMC + EHGO, the S1 reference and payload) with only
    timing = 1 and s2_estimator = 1 bound over it."""
    zero_delay = {"timing": 1, "s2_estimator": 1}
    jac, gs = {}, {}
    theta_jacobi = fmu2slave_loop(ssp_path, "jacobi", zero_delay, jac)
    theta_gs = fmu2slave_loop(ssp_path, "gauss-seidel", zero_delay, gs)
    ours = harness_run(scenario(tmp_path, ssp_path), tmp_path / "zero.csv",
                       "controller.timing=1", "controller.s2_estimator=1")
    assert_same("FMU2Slave gauss-seidel, zero delay", theta_gs, ours["plant.theta"])

    t = np.arange(N + 1) * STEP
    late = t >= 2.0 - 1e-9
    ref = ours["controller.theta_ref"]

    def rms(theta):
        return math.sqrt(float(np.mean((ref[late] - theta[late]) ** 2)))

    u_limit = float(np.max(np.abs(jac["u"])))
    at_limit = float(np.mean(np.abs(jac["u"][late]) >= 0.999 * u_limit))
    flips = int(np.sum(np.diff(np.sign(jac["u"][late])) != 0))
    print(f"zero delay: Jacobi RMS e {1e3 * rms(theta_jacobi):.1f} mrad, |u| at {u_limit:.1f} rad/s "
          f"{100 * at_limit:.0f} % of the time, {flips} sign changes; Gauss-Seidel {1e3 * rms(theta_gs):.2f} mrad")
    # The limit as documented: ≈ 683 mrad RMS (measured 683.2), the command at the pump limit
    # most of the time and switching sign back and forth (measured: 84 %, 30 sign changes)...
    assert abs(1e3 * rms(theta_jacobi) - 683) < 1.0, f"Jacobi, zero delay: {1e3 * rms(theta_jacobi):.1f} mrad"
    assert u_limit == pytest.approx(100 * math.pi, rel=1e-3), u_limit  # the pump's limit, 3000 rpm
    assert at_limit > 0.5 and flips >= 10, (at_limit, flips)
    # ...while the order by the dependencies tracks: the S1 zero-delay figure, 3.23 mrad.
    assert abs(1e3 * rms(theta_gs) - 3.23) < 0.01, f"Gauss-Seidel, zero delay: {1e3 * rms(theta_gs):.3f} mrad"
