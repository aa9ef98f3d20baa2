"""Static checks of every packaged FMU: fmpy's validation, the FMI 2.0 XSD, the archive layout,
the golden modelDescription.xml, the documentation and the SPEC §4 interface contract."""

import math
import pathlib
import shutil
import subprocess
import zipfile

import fmpy
import pytest
from fmpy.validation import validate_fmu

from conftest import REPO_ROOT, model_description, read_member, variables_by_name

FMI2_XSD = pathlib.Path(fmpy.__file__).parent / "schema" / "fmi2" / "fmi2ModelDescription.xsd"


def test_fmpy_validation_finds_no_problem(fmu):
    problems = validate_fmu(str(fmu))
    assert problems == [], "\n".join(problems)


def test_model_description_matches_the_fmi2_schema(fmu, tmp_path):
    assert FMI2_XSD.is_file(), f"fmpy ships no FMI 2.0 schema at {FMI2_XSD}"
    xmllint = shutil.which("xmllint")
    assert xmllint, "xmllint is missing: scripts/setup_venv.sh installs libxml2-utils"
    xml = tmp_path / "modelDescription.xml"
    xml.write_bytes(read_member(fmu, "modelDescription.xml"))
    result = subprocess.run(
        [xmllint, "--noout", "--schema", str(FMI2_XSD), str(xml)], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr


def test_archive_layout(fmu, fmu_id):
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        assert names == [
            "modelDescription.xml",
            f"binaries/linux64/{fmu_id}.so",
            f"binaries/win64/{fmu_id}.dll",
            "documentation/index.html",
        ]
        # Fixed metadata: what makes the archive byte-reproducible.
        for info in z.infolist():
            assert info.date_time == (1980, 1, 1, 0, 0, 0), info
    md = model_description(fmu)
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.coSimulation.modelIdentifier == fmu_id
    # The plant offers Model Exchange from the same binary; the controller does not.
    if fmu_id == "ehra_plant":
        assert md.modelExchange is not None and md.modelExchange.modelIdentifier == fmu_id
    else:
        assert md.modelExchange is None
    assert read_member(fmu, f"binaries/linux64/{fmu_id}.so")[:4] == b"\x7fELF"
    # A PE image (the "MZ" stub) for x86-64 (machine 0x8664 in the COFF header at e_lfanew + 4).
    dll = read_member(fmu, f"binaries/win64/{fmu_id}.dll")
    pe = int.from_bytes(dll[0x3C:0x40], "little")
    assert dll[:2] == b"MZ" and dll[pe : pe + 4] == b"PE\0\0", "not a PE image"
    assert int.from_bytes(dll[pe + 4 : pe + 6], "little") == 0x8664, "not an x86-64 image"
    # fmpy reads the same platforms from the archive.
    assert sorted(fmpy.supported_platforms(str(fmu))) == ["linux64", "win64"]


def test_model_description_is_the_committed_golden_file(fmu, fmu_id):
    """A change detector, not an oracle: `cargo xtask golden` writes the golden file from the same
    variable tables the FMU is built from, so this only says "the interface did not change
    unnoticed". Each fact it pins is checked independently elsewhere in this file:
    - well-formed FMI 2.0 (elements, attributes, types): the XSD shipped in fmpy
      (test_model_description_matches_the_fmi2_schema) and fmpy's own rules
      (test_fmpy_validation_finds_no_problem: unique value references, min <= start <= max,
      ModelStructure indices, GUID present);
    - variable names and causalities: SPEC §4's hand-written lists (test_plant_interface,
      test_controller_interface);
    - units: SPEC §4's units (test_plant_interface, test_controller_interface) and the hand-listed
      dimensionless Reals against <UnitDefinitions> (test_no_dimensionless_surprises);
    - start values of the physical parameters and gains: SPEC §1.4 and §3.6, written by hand
      (test_start_values_are_the_spec_defaults);
    - ModelStructure dependencies: SPEC §4's protocol (test_plant_model_structure_follows_the_protocol,
      test_controller_output_feeds_through_from_its_inputs);
    - Integer choices, their ranges and codes: test_controller_interface;
    - descriptions: test_every_variable_is_described and the documentation test;
    - the default experiment: test_default_experiment_is_the_papers (0 to 20 s in steps of 10 ms);
    - the GUID's meaning (a stale description is refused): tests/tests/adapter_contract.rs
      (instantiate_checks_guid_type_and_callbacks) and the Wine check's wrong-GUID case; every
      fmpy run here instantiates with the archive's GUID.
    Value reference numbers are pinned by the golden file alone: no outside party relies on
    them (every master here addresses variables by name)."""
    golden = REPO_ROOT / "modelDescription" / "golden" / f"{fmu_id}.xml"
    assert read_member(fmu, "modelDescription.xml") == golden.read_bytes(), (
        f"the packaged modelDescription.xml differs from {golden}: run `cargo xtask golden`"
    )


def test_documentation_lists_every_variable(fmu, fmu_id):
    html = read_member(fmu, "documentation/index.html").decode("utf-8")
    md = model_description(fmu)
    assert md.guid in html
    # The platforms the FMU carries.
    for binary in [f"binaries/linux64/{fmu_id}.so", f"binaries/win64/{fmu_id}.dll"]:
        assert f"<code>{binary}</code>" in html, f"the documentation does not list {binary}"
    for v in md.modelVariables:
        assert f"<code>{v.name}</code>" in html, f"{v.name} is not documented"
    # The hand-written part (equations, assumptions) is there, not only the generated tables.
    assert "missing from this build" not in html
    assert html.count("<h2>") >= 2


def test_default_experiment_is_the_papers(fmu):
    de = model_description(fmu).defaultExperiment
    assert (float(de.startTime), float(de.stopTime), float(de.stepSize)) == (0.0, 20.0, 0.01)


# The Reals that are pure numbers (SPEC §3: the coefficients λ1..λ4 of the EHGO's characteristic
# polynomial, s⁴ + λ1·s³ + λ2·s² + λ3·s + λ4 after scaling by the observer gain). Every other Real
# must carry a unit. Written here by hand, not read from the FMU.
DIMENSIONLESS_REALS = {
    "ehra_plant": set(),
    "ehra_controller": {"lambda1", "lambda2", "lambda3", "lambda4"},
}


def test_no_dimensionless_surprises(fmu, fmu_id):
    """Every Real has a unit (or a declared type giving one) that the FMU defines, except the
    hand-listed dimensionless coefficients. (Seen to fail with "lambda4" taken out of the list.)"""
    md = model_description(fmu)
    units = {u.name for u in md.unitDefinitions}
    unitless = set()
    for v in md.modelVariables:
        if v.type == "Real":
            unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
            if unit is None:
                unitless.add(v.name)
            else:
                assert unit in units, f"{v.name}: unit {unit!r} is not in <UnitDefinitions>"
    assert unitless == DIMENSIONLESS_REALS[fmu_id], (
        f"Reals without a unit: {sorted(unitless)}, expected {sorted(DIMENSIONLESS_REALS[fmu_id])}"
    )


# --- SPEC §1.4 and §3.6: the defaults, written here by hand from the SPEC's source values -----

TAU = 2 * math.pi
PLANT_DEFAULTS = {  # SPEC §1.4: the exact conversions of the note column
    "D_p": 0.97e-6 / TAU,  # 0.97 cc/rev
    "D_R": 27.54e-6 / TAU,  # 27.54 cc/rev
    "J": 1.0,
    "beta_e": 1.5e9,
    "k_lk": 0.01e-3 / 60 / 1e5,  # 0.01 l/min/bar
    "B": 10.0,
    "T_c": 0.0,
    "v_c": 1e-3,
    "r": 0.02,
    "V01": 40e-6,
    "V02": 40e-6,
    "P_T": 0.0,
    "P_cr": 3e4,  # 0.3 bar
    "K_cv": 2e-3 / 60 / 1e5,  # 2 l/min/bar
    "P_set": 1e7,  # 100 bar
    "K_rv": 1e-3 / 60 / 1e5,  # 1 l/min/bar
    "theta_max": 3 * math.pi / 4,  # 135°
    "u_max": 100 * math.pi,  # 3000 rpm
    "enc_counts": 20000,  # 5000 P/R × 4
    "sigma_theta": 0.0,
    "sigma_p": 5e3,
    "seed": 1,
    "payload_force": 50.0,  # S1's 50 N (SPEC §5)
}
CONTROLLER_DEFAULTS = {  # SPEC §3.6, simulation gains (S1–S3); the nominal model is §1.4's
    "Ts": 0.01,
    "Kp": 500.0, "Ki": 0.0, "Kd": 50.0,
    "c1": 83.5, "c0": 280.0, "k3": 50.0,
    "eta": 1000.0,
    "alpha0": 80.0, "lambda1": 4.0, "lambda2": 6.0, "lambda3": 4.0, "lambda4": 1.0,
    "T_hosmc": 1.0,
    "u_max": 100 * math.pi,
    "ref_amplitude": 1.0, "ref_frequency": 0.1, "ref_offset": 0.0,  # S1: 1 rad at 0.1 Hz
    "J_nom": 1.0, "D_R_nom": 27.54e-6 / TAU, "D_p_nom": 0.97e-6 / TAU, "beta_e_nom": 1.5e9,
    "V01_nom": 40e-6, "V02_nom": 40e-6,
}


def test_start_values_are_the_spec_defaults(fmu, fmu_id):
    """The start values against SPEC §1.4/§3.6, to 1e-15 relative (the SPEC gives the conversions,
    so only the last bit may differ). Independent of the golden file, which is generated from the
    same tables as the FMU. Seen to fail with K_cv entered as 1e-3/60/1e5 (1 l/min/bar, half SPEC's)."""
    expected = PLANT_DEFAULTS if fmu_id == "ehra_plant" else CONTROLLER_DEFAULTS
    v = variables_by_name(fmu)
    wrong = []
    for name, value in expected.items():
        start = float(v[name].start)
        if not math.isclose(start, value, rel_tol=1e-15, abs_tol=0.0):
            wrong.append(f"{name} = {start!r}, SPEC: {value!r}")
    assert not wrong, wrong


# --- SPEC §4: the public interface -------------------------------------------------------------

PLANT_INPUTS = ["pump_speed_cmd", "payload_force"]
PLANT_STATE_OUTPUTS = ["theta_meas", "p1_meas", "p2_meas", "theta", "omega", "p1", "p2"]
PLANT_FLOW_OUTPUTS = ["q_check1", "q_check2", "q_relief1", "q_relief2"]
PLANT_PARAMETERS = [
    "D_p", "D_R", "J", "beta_e", "k_lk", "B", "T_c", "v_c", "r", "V01", "V02", "P_T", "P_cr",
    "K_cv", "P_set", "K_rv", "theta_max", "u_max", "enc_counts", "sigma_theta", "sigma_p", "seed",
    "sensor_period",
    "theta0", "payload_inertia",
]
CONTROLLER_INPUTS = ["theta_meas", "p1_meas", "p2_meas", "theta_ref_ext"]
CONTROLLER_OUTPUTS = [
    "pump_speed_cmd", "theta_ref", "zeta1_hat", "zeta2_hat", "zeta3_hat", "zeta4_hat", "s1",
    "s2_hat", "u_r",
]
CONTROLLER_PARAMETERS = [
    "controller", "timing", "Ts", "ref_kind", "ref_amplitude", "ref_frequency", "ref_offset", "Kp", "Ki", "Kd", "N_d",
    "c0", "c1", "k3", "eta", "T_hosmc", "alpha0", "lambda1", "lambda2", "lambda3", "lambda4",
    "diff_tau", "u_max", "J_nom", "D_R_nom", "D_p_nom", "beta_e_nom", "V01_nom", "V02_nom",
]


def assert_causality(variables, names, causality):
    missing = [n for n in names if n not in variables]
    assert not missing, f"missing variables: {missing}"
    wrong = [f"{n} is {variables[n].causality}" for n in names if variables[n].causality != causality]
    assert not wrong, f"expected causality {causality}: {wrong}"


def dependencies_of(path):
    """Output name -> list of dependency names (None when the attribute is omitted)."""
    md = model_description(path)
    return {
        u.variable.name: (None if u.dependencies is None else [d.name for d in u.dependencies])
        for u in md.outputs
    }


def test_plant_interface(plant_fmu):
    v = variables_by_name(plant_fmu)
    assert_causality(v, PLANT_INPUTS, "input")
    assert_causality(v, PLANT_STATE_OUTPUTS + PLANT_FLOW_OUTPUTS + ["load_torque", "zeta4"], "output")
    assert_causality(v, PLANT_PARAMETERS, "parameter")
    units = {"pump_speed_cmd": "rad/s", "payload_force": "N", "theta": "rad", "omega": "rad/s",
             "p1": "Pa", "p2": "Pa", "load_torque": "N.m", "zeta4": "rad/s3", "q_relief1": "m3/s"}
    for name, unit in units.items():
        assert v[name].unit == unit, f"{name} has unit {v[name].unit}, SPEC §4 says {unit}"


def test_plant_model_structure_follows_the_protocol(plant_fmu):
    """No output depends directly on an input except load_torque and zeta4 (what a CS master
    needs for the loop order); with the continuous states declared (Model Exchange) the true
    states and valve flows depend on their own state only, the sampled measurements on nothing."""
    deps = dependencies_of(plant_fmu)
    inputs = {"pump_speed_cmd", "payload_force"}
    own_state = {"theta": "theta", "omega": "omega", "p1": "p1", "p2": "p2",
                 "q_check1": "p1", "q_relief1": "p1", "q_check2": "p2", "q_relief2": "p2"}
    for name in PLANT_STATE_OUTPUTS + PLANT_FLOW_OUTPUTS:
        expected = [own_state[name]] if name in own_state else []
        assert deps[name] == expected, f"{name} depends on {deps[name]}, expected {expected}"
        assert not inputs & set(deps[name]), f"{name} must not depend directly on an input"
    assert deps["load_torque"] == ["payload_force"]
    assert deps["zeta4"] is not None and set(deps["zeta4"]) == {"theta", "omega", "p1", "p2"} | inputs


def test_controller_interface(controller_fmu):
    v = variables_by_name(controller_fmu)
    assert_causality(v, CONTROLLER_INPUTS, "input")
    assert_causality(v, CONTROLLER_OUTPUTS, "output")
    assert_causality(v, CONTROLLER_PARAMETERS, "parameter")
    assert v["pump_speed_cmd"].unit == "rad/s"
    assert v["theta_ref"].unit == "rad"
    # The choices are Integer codes with min/max and the codes in the description, not
    # Enumerations: libcosim exposes no Enumeration variable, so an SSP binding of one would be
    # silently dropped there.
    choices = {
        "controller": (1, 4, ["1 PID", "2 SMC", "3 SMC_EHGO", "4 HOSMC_EHGO"]),
        "timing": (1, 2, ["1 zero_delay", "2 one_sample_delay"]),
        "ref_kind": (1, 3, ["1 Sine", "2 Step", "3 External"]),
        "s2_estimator": (1, 2, ["1 Innovation", "2 FiniteDifference"]),
    }
    for name, (lo, hi, codes) in choices.items():
        var = v[name]
        assert var.type == "Integer" and var.declaredType is None, name
        assert (int(var.min), int(var.max)) == (lo, hi), name
        assert lo <= int(var.start) <= hi, name
        for code in codes:
            assert code in var.description, f"{name}: {code!r} not in {var.description!r}"
    assert all(var.type != "Enumeration" for var in v.values())
    assert int(v["timing"].start) == 2, "the FMU's default is the master-independent one-sample delay"
    assert int(v["s2_estimator"].start) == 2, "with the finite-difference s2 estimate, as the .ssp binds"


def test_controller_output_feeds_through_from_its_inputs(controller_fmu):
    deps = dependencies_of(controller_fmu)
    # Direct feed-through, declared so that a master orders plant -> controller -> plant. It is
    # declared for the zero-delay timing (the most dependencies; `timing` is a fixed parameter and
    # the XML static): with the one-sample delay the output depends on no input, and the
    # declaration is a harmless superset.
    assert deps["pump_speed_cmd"] is not None and "theta_meas" in deps["pump_speed_cmd"]


def test_every_variable_is_described(fmu, fmu_id):
    for v in model_description(fmu).modelVariables:
        assert v.description, f"{fmu_id}: {v.name} has no description"
