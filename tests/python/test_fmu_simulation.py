"""Each FMU alone under fmpy's Co-Simulation master (20 s, 10 ms), with physically sensible
results: finite, in the right direction, within the bounds the physics sets."""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import start_value

STOP_TIME = 20.0
STEP = 0.01


def simulate(path, **kwargs):
    result = simulate_fmu(
        str(path),
        fmi_type="CoSimulation",
        stop_time=STOP_TIME,
        step_size=STEP,
        output_interval=STEP,
        **kwargs,
    )
    # One row per communication point, 0 … 20 s.
    assert len(result) == round(STOP_TIME / STEP) + 1
    assert result["time"][-1] == pytest.approx(STOP_TIME)
    return result


def assert_finite(result, names):
    for name in names:
        assert np.all(np.isfinite(result[name])), f"{name} is not finite"


PLANT_OUTPUTS = [
    "theta_meas", "p1_meas", "p2_meas", "theta", "omega", "p1", "p2", "load_torque", "zeta4",
    "q_check1", "q_check2", "q_relief1", "q_relief2",
]


def constant_inputs(path, pump_speed):
    """Both plant inputs over the whole run: the pump speed given, the payload at its start value."""
    payload = start_value(path, "payload_force")
    return np.array(
        [(0.0, pump_speed, payload), (STOP_TIME, pump_speed, payload)],
        dtype=[("time", np.float64), ("pump_speed_cmd", np.float64), ("payload_force", np.float64)],
    )


@pytest.mark.parametrize("pump_speed", [20.0, -20.0])
def test_plant_under_constant_pump_speed(plant_fmu, pump_speed):
    # σ_θ = 0 set here (it is also the default), so that the encoder check below always runs.
    result = simulate(plant_fmu, input=constant_inputs(plant_fmu, pump_speed), output=PLANT_OUTPUTS,
                      start_values={"sigma_theta": 0.0})
    assert_finite(result, PLANT_OUTPUTS)
    theta, p1, p2 = result["theta"], result["p1"], result["p2"]
    direction = math.copysign(1.0, pump_speed)

    # Positive pump speed pumps oil into chamber 1 and turns θ positive (SPEC §0), at the speed
    # of the steady flow and torque balance (T_c = 0): D_R·ω = D_p·u − k_lk·ΔP and
    # D_R·ΔP = T_L + B·ω, so ω_ss = (D_p·u − k_lk·T_L/D_R) / (D_R + k_lk·B/D_R). The valve flows
    # the formula leaves out bound the deviation: with the pressures steady up to a common drift,
    # D_R·ω + k_lk·ΔP = D_p·u + (V2·q1 − V1·q2)/(V1 + V2), q_i the check minus relief flow of
    # chamber i, so |ω − ω_ss| ≤ max|q_i| / (D_R + k_lk·B/D_R). At 1 s the start-up transient is
    # gone: the linearised (ω, ΔP) modes decay at ≥ 24 s⁻¹ (computed below), e^(−24) ≈ 4e-11.
    # Seen to fail with B taken 10 % larger in ω_ss (ω_ss 4 % lower).
    par = {n: start_value(plant_fmu, n) for n in
           ["D_p", "D_R", "k_lk", "B", "J", "payload_force", "r", "beta_e", "V01", "V02", "T_c"]}
    assert par["T_c"] == 0.0, "the default case of SPEC §1.4 is assumed"
    t_load = par["payload_force"] * par["r"]
    a = par["k_lk"] / par["D_R"]
    omega_ss = (par["D_p"] * pump_speed - a * t_load) / (par["D_R"] + a * par["B"])
    stiff = par["beta_e"] * (1 / par["V01"] + 1 / par["V02"])
    lin = np.array([[-par["B"] / par["J"], par["D_R"] / par["J"]],
                    [-stiff * par["D_R"], -stiff * par["k_lk"]]])
    rates = -np.linalg.eigvals(lin).real
    assert np.min(rates) * 1.0 > 20, f"slowest mode {np.min(rates)} s⁻¹: the transient is not over at 1 s"
    i1 = round(1.0 / STEP)
    q = max(abs(result[f"q_check{c}"][i1] - result[f"q_relief{c}"][i1]) for c in (1, 2))
    omega_tol = q / (par["D_R"] + a * par["B"])
    assert abs(result["omega"][i1] - omega_ss) <= omega_tol, (
        f"ω(1 s) = {result['omega'][i1]}, ω_ss = {omega_ss} ± {omega_tol}")
    # θ(1 s) = ω_ss·(1 s − lag): the linearised system's step-response lag is Σ 1/rate; allow
    # twice that for the nonlinear start (the suction side's check valve opens on the way).
    lag = float(np.sum(1 / rates))
    assert direction * omega_ss > 0
    assert abs(omega_ss) * (1.0 - 2 * lag) <= direction * theta[i1] <= abs(omega_ss) * 1.0, (
        f"θ(1 s) = {theta[i1]}, ω_ss = {omega_ss}, lag {lag:.4f} s")
    # Ideal flow balance, an upper bound on the speed: ω ≤ D_p·|u| / D_R.
    ideal_speed = par["D_p"] * abs(pump_speed) / par["D_R"]
    assert direction * theta[i1] < ideal_speed * 1.0

    # It runs into the end stop, which holds (k_es = 1e5 N·m/rad: well under 0.05 rad deep).
    theta_max = start_value(plant_fmu, "theta_max")
    assert direction * theta[-1] > theta_max - 0.05
    assert np.max(np.abs(theta)) < theta_max + 0.05

    # Pressures stay physical: above about −P_cr (check valves), below P_set + margin (relief).
    p_set, p_cr = start_value(plant_fmu, "P_set"), start_value(plant_fmu, "P_cr")
    bar = 1e5
    for p in (p1, p2):
        assert np.min(p) > -1 * bar
        assert np.max(p) < p_set + 5 * bar
    assert np.min(np.minimum(p1, p2)) > -p_cr - 0.2 * bar

    # Held at the stop (ω = 0), the pump flow leaks across the ports: ΔP = D_p·u / k_lk (±18.5 bar
    # for |u| = 20 rad/s), in the direction of u. Exactly so up to the valve flows the formula
    # leaves out: with both pressures steady up to a common drift, k_lk·ΔP = D_p·u +
    # (V2·q1 − V1·q2)/(V1 + V2), so |ΔP − D_p·u/k_lk| ≤ max|q_i| / k_lk (q_i: check minus relief
    # flow of chamber i, read from the FMU at the end). The stop is reached by ~7 s and the
    # pressure mode decays at β_e·k_lk·(1/V1 + 1/V2) ≈ 125 s⁻¹ (SPEC §1.4), so at 20 s ΔP is
    # steady. (The bound is 4e-4 of ΔP here; it was 5 % before. Seen to fail with k_lk taken
    # 1 % larger in the formula.)
    dp_expected = par["D_p"] * pump_speed / par["k_lk"]
    assert abs(dp_expected) < p_set  # the relief valves stay closed, the formula holds
    assert np.max(np.abs(result["omega"][-100:])) < 1e-6, "held at the stop"
    dp_end = p1[-1] - p2[-1]
    q_end = max(abs(result[f"q_check{c}"][-1] - result[f"q_relief{c}"][-1]) for c in (1, 2))
    assert abs(dp_end - dp_expected) <= q_end / par["k_lk"], (
        f"ΔP(20 s) = {dp_end}, D_p·u/k_lk = {dp_expected} ± {q_end / par['k_lk']}")

    # Sensors: the encoder quantises θ (σ_θ = 0, set above); pressure noise σ_P = 0.05 bar.
    # Seen to fail with σ_θ = 1e-3 rad set instead.
    q = 2 * math.pi / start_value(plant_fmu, "enc_counts")
    assert np.max(np.abs(result["theta_meas"] - theta)) <= q / 2 + 1e-12
    sigma_p = start_value(plant_fmu, "sigma_p")
    assert np.max(np.abs(result["p1_meas"] - p1)) <= 6 * sigma_p + 1e-9
    assert sigma_p > 0, "the default has pressure noise (SPEC §1.4: 5e3 Pa)"
    assert_white_noise_of_sigma(result["p1_meas"] - p1, sigma_p, "p1")
    assert_white_noise_of_sigma(result["p2_meas"] - p2, sigma_p, "p2")


# Two-sided standard-normal quantile for a false-alarm rate of 1e-6 per check: a correct sensor
# fails one of these checks with probability < 1e-5 over the suite (and, being seeded, the
# outcome is the same on every run).
Z = 4.892


def assert_white_noise_of_sigma(noise, sigma, what):
    """n independent N(0, σ²) samples: the sample mean is within Z·σ/√n of 0 and the sample
    standard deviation within Z·σ/√(2(n−1)) of σ (its large-n normal approximation; n = 2001
    gives ±7.7 %). Seen to fail with 1.1·σ_P (5.5e3 Pa) expected of the FMU's 5e3 Pa (measured
    σ 4980 Pa: off by 9.4 %, beyond the bound's 7.7 %)."""
    n = len(noise)
    mean, sd = float(np.mean(noise)), float(np.std(noise, ddof=1))
    assert abs(mean) <= Z * sigma / math.sqrt(n), f"{what}: noise mean {mean:.1f} Pa"
    assert abs(sd - sigma) <= Z * sigma / math.sqrt(2 * (n - 1)), f"{what}: noise σ {sd:.1f} Pa, expected {sigma}"


def test_plant_at_rest_creeps_at_the_leakage_rate(plant_fmu):
    """u = 0 with the default payload. The initial pressures hold the payload statically, but
    the cross-port leakage lets it creep down at a rate fixed by hand-computable physics. In
    steady creep the chambers' flows balance, D_R·ω = −k_lk·ΔP, and so do the torques,
    D_R·ΔP = T_L + B·ω, hence ω = −k_lk·T_L / (D_R² + B·k_lk) with T_L = F·r (T_c = 0).

    The tolerance is what the formula leaves out, bounded from the FMU's own outputs:
    - the valve flows and the compressibility: V2·(chamber 1's balance) − V1·(chamber 2's) gives
      D_R·ω + k_lk·ΔP = (V2·q1 − V1·q2)/(V1 + V2) − V1·V2/(β_e·(V1 + V2))·dΔP/dt, whose right
      side is at most q = max|q_i| + C·max|dΔP/dt| over [10 s, 20 s] (q_i: check minus relief
      flow of chamber i, a shut valve's regularised K·ε²/(4|x|); C with V_i ≤ V0i + D_R·θ_max;
      the pressure mode decays at β_e·k_lk·(1/V1 + 1/V2) ≈ 125 s⁻¹, so dΔP/dt is the creep's);
    - the inertia: D_R·ΔP = T_L + B·ω + J_eff·ω̇, with J_eff ≤ J + F·r²/g (payload inertia on
      or off) and ω̇ the largest change of ω per second over [10 s, 20 s].
    Eliminating ΔP: ω − ω_creep = (D_R·δq − k_lk·J_eff·ω̇)/(D_R² + B·k_lk) with |δq| ≤ q, so
    |ω − ω_creep| ≤ (D_R·q + k_lk·J_eff·|ω̇|)/(D_R² + B·k_lk) =: δω, and
    |D_R·ΔP − (T_L + B·ω_creep)| ≤ B·δω + J_eff·|ω̇|. The measured mean rate over [10 s, 20 s]
    obeys the same δω (taken with q and ω̇ over that interval). Added to each: the plant
    solver's own error, 1e-9 relative to the quantity (its tolerance; the README's 8.6e-9 rad is
    over a 20 s run of a 1 rad motion). Seen to fail with k_lk taken 1 % larger in ω_creep
    (the old 2 % passed that)."""
    result = simulate(plant_fmu, input=constant_inputs(plant_fmu, 0.0), output=PLANT_OUTPUTS)
    assert_finite(result, PLANT_OUTPUTS)
    p = {n: start_value(plant_fmu, n) for n in
         ["payload_force", "r", "k_lk", "D_R", "B", "T_c", "theta0", "J", "beta_e", "V01", "V02", "theta_max"]}
    assert p["payload_force"] > 0 and p["T_c"] == 0.0, "the default case of SPEC §1.4 is assumed"
    load_torque = p["payload_force"] * p["r"]
    assert result["load_torque"][-1] == pytest.approx(load_torque, rel=1e-12)
    omega_creep = -p["k_lk"] * load_torque / (p["D_R"] ** 2 + p["B"] * p["k_lk"])
    # Starting from the static equilibrium it settles into the creep within a second or so.
    i10 = round(10.0 / STEP)
    late = slice(i10, None)
    v1, v2 = p["V01"] + p["D_R"] * p["theta_max"], p["V02"] + p["D_R"] * p["theta_max"]
    dp_dot = float(np.max(np.abs(np.diff(result["p1"][late] - result["p2"][late])))) / STEP
    q_valves = max(float(np.max(np.abs(result[f"q_check{c}"][late] - result[f"q_relief{c}"][late]))) for c in (1, 2))
    q = q_valves + v1 * v2 / (p["beta_e"] * (v1 + v2)) * dp_dot
    omega_dot = float(np.max(np.abs(np.diff(result["omega"][late])))) / STEP
    j_eff = p["J"] + p["payload_force"] * p["r"] ** 2 / 9.80665
    denominator = p["D_R"] ** 2 + p["B"] * p["k_lk"]
    d_omega = (p["D_R"] * q + p["k_lk"] * j_eff * omega_dot) / denominator + 1e-9 * abs(omega_creep)
    d_torque = p["B"] * d_omega + j_eff * omega_dot + 1e-9 * load_torque
    print(f"creep {omega_creep:.6e} rad/s: q ≤ {q:.3e} m³/s, |ω̇| ≤ {omega_dot:.3e} rad/s², "
          f"tolerance {d_omega / abs(omega_creep):.3e} relative (ω), {d_torque / load_torque:.3e} (torque)")
    measured_rate = (result["theta"][-1] - result["theta"][i10]) / (STOP_TIME - 10.0)
    assert abs(measured_rate - omega_creep) <= d_omega, f"mean rate {measured_rate}, ω_creep {omega_creep} ± {d_omega}"
    assert abs(result["omega"][-1] - omega_creep) <= d_omega, f"ω(20 s) {result['omega'][-1]}, ω_creep {omega_creep} ± {d_omega}"
    # The pressure difference that holds the load: D_R·ΔP = T_L + B·ω.
    dp = result["p1"][-1] - result["p2"][-1]
    assert abs(dp * p["D_R"] - (load_torque + p["B"] * omega_creep)) <= d_torque, (
        f"D_R·ΔP = {dp * p['D_R']}, T_L + B·ω_creep = {load_torque + p['B'] * omega_creep} ± {d_torque}")
    # Still far from the end stops: nothing but leakage moved it.
    assert abs(result["theta"][-1] - p["theta0"]) < start_value(plant_fmu, "theta_max")


CONTROLLER_OUTPUTS = [
    "pump_speed_cmd", "theta_ref", "zeta1_hat", "zeta2_hat", "zeta3_hat", "zeta4_hat", "s1",
    "s2_hat", "u_r",
]


@pytest.mark.parametrize("controller", [1, 2, 3, 4], ids=["PID", "SMC", "SMC_EHGO", "HOSMC_EHGO"])
def test_controller_with_constant_inputs(controller_fmu, controller):
    start_values = {
        "controller": controller,
        # The paper's zero delay (the FMU's default is the one-sample delay, whose ζ̂ outputs are
        # the one-step prediction and so do not settle on the measurement under a moving command).
        "timing": 1,
        "s2_estimator": 1,
        "theta_meas": 0.0,
        "p1_meas": 10e5,
        "p2_meas": 10e5,
        "theta_ref_ext": 0.0,
    }
    result = simulate(controller_fmu, start_values=start_values, output=CONTROLLER_OUTPUTS)
    assert_finite(result, CONTROLLER_OUTPUTS)
    u = result["pump_speed_cmd"]
    u_max = start_value(controller_fmu, "u_max")
    assert np.max(np.abs(u)) <= u_max * (1 + 1e-12)
    # The plant does not move while the reference does: the controller must ask for motion.
    assert np.max(np.abs(u)) > 1.0

    # The default reference is the sine x1d = A·sin(2πf·t) + offset (SPEC §3.1).
    if start_value(controller_fmu, "ref_kind") == 1:
        a = start_value(controller_fmu, "ref_amplitude")
        f = start_value(controller_fmu, "ref_frequency")
        offset = start_value(controller_fmu, "ref_offset")
        expected = a * np.sin(2 * np.pi * f * result["time"]) + offset
        assert np.max(np.abs(result["theta_ref"] - expected)) < 1e-9

    # With y ≡ 0 the observer's position estimate converges to the measurement.
    if controller in (3, 4):
        assert abs(result["zeta1_hat"][-1]) < 1e-3
