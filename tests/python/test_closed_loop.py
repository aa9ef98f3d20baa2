"""The paper's closed loop (SPEC §4 protocol) run by fmpy's own FMI 2.0 API, independently of our
harness: plant and controller FMUs, 10 ms steps, 20 s, scenario S1 at the FMUs' defaults."""

import shutil

import numpy as np
import pytest
from fmpy import extract
from fmpy.fmi2 import FMU2Slave

from conftest import model_description

TS = 0.01
STEPS = 2000

PLANT_TO_CONTROLLER = ["theta_meas", "p1_meas", "p2_meas"]


class Slave:
    """One FMU instance addressed by variable names."""

    def __init__(self, path, instance_name):
        md = model_description(path)
        self.dir = extract(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)

    def set(self, **values):
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def set_int(self, **values):
        self.fmu.setInteger([self.vr[n] for n in values], list(values.values()))

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def run_closed_loop(plant_fmu, controller_fmu, controller):
    plant = Slave(plant_fmu, "plant")
    ctrl = Slave(controller_fmu, "controller")
    try:
        ctrl.set_int(controller=controller)
        for s in (plant, ctrl):
            s.fmu.enterInitializationMode()
            s.fmu.exitInitializationMode()
        log = []
        for k in range(STEPS + 1):
            t = k * TS  # integer step count, never t += h
            # 1. plant outputs at t_k  2. into the controller, read u_k  3. u_k into the plant
            meas = plant.get(*PLANT_TO_CONTROLLER)
            ctrl.set(**dict(zip(PLANT_TO_CONTROLLER, meas)))
            u, theta_ref = ctrl.get("pump_speed_cmd", "theta_ref")
            plant.set(pump_speed_cmd=u)
            theta, p1, p2 = plant.get("theta", "p1", "p2")
            log.append((t, theta_ref, theta, u, p1, p2))
            if k < STEPS:
                # 4. step both from t_k
                plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=TS)
                ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=TS)
        return np.array(log)
    finally:
        plant.close()
        ctrl.close()


@pytest.fixture(scope="module")
def runs():
    from conftest import fmu_path

    plant, controller = fmu_path("ehra_plant"), fmu_path("ehra_controller")
    return {c: run_closed_loop(plant, controller, c) for c in (1, 2, 3, 4)}


def rms_error(log):
    t, ref, theta = log[:, 0], log[:, 1], log[:, 2]
    after = t >= 2.0
    return float(np.sqrt(np.mean((ref[after] - theta[after]) ** 2)))


def total_variation(log):
    return float(np.sum(np.abs(np.diff(log[:, 3]))))


@pytest.mark.parametrize("controller", [1, 2, 3, 4], ids=["PID", "SMC", "SMC_EHGO", "HOSMC_EHGO"])
def test_closed_loop_is_sane(runs, controller):
    log = runs[controller]
    assert np.all(np.isfinite(log))
    # Tracking a 1 rad sine: every controller stays within the stroke and follows roughly.
    assert np.max(np.abs(log[:, 2])) < 2.3562
    assert rms_error(log) < 0.1, f"RMS error {rms_error(log):.4f} rad"
    assert np.max(np.abs(log[:, 3])) <= 314.16 * (1 + 1e-12)
    assert np.min(log[:, 4:6]) > -1e5 and np.max(log[:, 4:6]) < 1.05e7


def test_observer_based_controllers_track_best(runs):
    """The paper's claim, checked loosely through fmpy: the EHGO-based laws track better than PID
    and SMC, and the HOSMC's input is smoother than the SMC + EHGO's."""
    rms = {c: rms_error(runs[c]) for c in runs}
    tv = {c: total_variation(runs[c]) for c in runs}
    print(f"RMS error after 2 s [rad]: {rms}; TV(u) [rad/s]: {tv}")
    # Measured when written: RMS 0.046 (PID), 0.015 (SMC), 0.005 (SMC+EHGO), 0.003 (HOSMC+EHGO);
    # TV(u) 2.5e5 (SMC+EHGO) vs 1.9e4 (HOSMC+EHGO). The margins below are looser than that.
    assert 2 * max(rms[3], rms[4]) < min(rms[1], rms[2]), rms
    assert 5 * tv[4] < tv[3], tv
