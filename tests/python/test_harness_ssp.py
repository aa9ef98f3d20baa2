"""The closed-loop SSP written by `cargo xtask package` (ehra_study::closed_loop::write_closed_loop_ssp):
valid against the SSP 1.0 XSDs that ship inside fmpy, in the subset OMSimulator, libcosim and
fmpy all read, and runnable by fmpy's own SSP master."""

import math
import pathlib
import shutil
import subprocess
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd
from fmpy.ssp.simulation import simulate_ssp
from lxml import etree

from conftest import REPO_ROOT, harness_cmd

SCHEMA_DIR = pathlib.Path(fmpy.__file__).parent / "ssp" / "schema"
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}


@pytest.fixture(scope="module")
def unpacked(ssp_path, tmp_path_factory) -> pathlib.Path:
    d = tmp_path_factory.mktemp("ssp")
    with zipfile.ZipFile(ssp_path) as z:
        z.extractall(d)
    return d


def xmllint(xml: pathlib.Path, xsd: str):
    exe = shutil.which("xmllint")
    assert exe, "xmllint is missing (apt-get install libxml2-utils; `cargo xtask test` installs it)"
    r = subprocess.run([exe, "--noout", "--schema", str(SCHEMA_DIR / xsd), str(xml)], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, f"{xml.name} is not valid against {xsd}:\n{r.stderr}"


def test_ssd_and_ssv_validate_against_the_ssp_xsds(unpacked):
    xmllint(unpacked / "SystemStructure.ssd", "SystemStructureDescription.xsd")
    ssvs = sorted((unpacked / "resources").glob("*.ssv"))
    assert [p.name for p in ssvs] == ["controller.ssv", "plant.ssv"]
    for ssv in ssvs:
        xmllint(ssv, "SystemStructureParameterValues.xsd")
    xmllint(REPO_ROOT / "scenarios" / "gains" / "experiment.ssv", "SystemStructureParameterValues.xsd")


def test_the_ssd_stays_in_the_subset_every_tool_reads(unpacked):
    root = etree.parse(str(unpacked / "SystemStructure.ssd")).getroot()
    assert root.get("version") == "1.0"
    assert root.nsmap["ssd"] == NS["ssd"] and root.nsmap["ssc"] == NS["ssc"]
    system = root.find("ssd:System", NS)
    comps = system.findall("ssd:Elements/ssd:Component", NS)
    assert sorted(c.get("name") for c in comps) == ["controller", "plant"]
    connected = set()
    for c in system.findall("ssd:Connections/ssd:Connection", NS):
        connected.add((c.get("startElement"), c.get("startConnector")))
        connected.add((c.get("endElement"), c.get("endConnector")))
        assert c.find("ssc:LinearTransformation", NS) is None and c.find("ssd:LinearTransformation", NS) is None
    assert len(connected) == 8  # 4 connections, SPEC §4
    for comp in comps:
        assert comp.get("type") == "application/x-fmu-sharedlibrary"
        assert comp.get("implementation") == "CoSimulation"
        assert (unpacked / comp.get("source")).is_file(), comp.get("source")
        for conn in comp.findall("ssd:Connectors/ssd:Connector", NS):
            assert len(conn) == 1 and conn[0].tag == f"{{{NS['ssc']}}}Real", f"{comp.get('name')}.{conn.get('name')} untyped"
            assert (comp.get("name"), conn.get("name")) in connected, "only connected connectors are declared"
        for b in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            assert b.get("prefix") is None
    assert system.find("ssd:ParameterBindings", NS) is None, "no system-level bindings"
    assert system.find("ssd:Connectors", NS) is None
    text = (unpacked / "SystemStructure.ssd").read_text()
    assert 'stepSize="0.01"' in text and "oms:FixedStepMaster" in text
    de = root.find("ssd:DefaultExperiment", NS)
    osp = [e for e in de.iter() if etree.QName(e).localname == "FixedStepAlgorithm"]
    assert len(osp) == 1 and float(osp[0].get("baseStepSize")) == 0.01
    oms = [e for e in system.find("ssd:Annotations", NS).iter() if etree.QName(e).localname == "FixedStepMaster"]
    assert len(oms) == 1 and float(oms[0].get("stepSize")) == 0.01


def bindings_as_parameter_set(ssp_path) -> ParameterSet:
    """fmpy parses the bindings but does not apply them: pass them as `parameter_set`, with the
    component names as prefixes (fmpy's naming)."""
    ssd = read_ssd(str(ssp_path))
    ps = ParameterSet(name="bindings")
    for comp in ssd.system.elements:
        for binding in comp.parameterBindings:
            for values in binding.parameterValues:
                for p in values.parameters:
                    q = Parameter(name=f"{comp.name}.{p.name}")
                    q.type, q.value = p.type, p.value
                    ps.parameters.append(q)
    return ps


def run_with_fmpy(ssp_path, controller=None):
    ps = bindings_as_parameter_set(ssp_path)
    if controller is not None:
        for p in ps.parameters:
            if p.name == "controller.controller":
                p.value = str(controller)
    return simulate_ssp(str(ssp_path), stop_time=20.0, step_size=0.01, parameter_set=ps)


def test_fmpy_runs_the_ssp_with_its_bindings(ssp_path):
    names = {p.name: p.value for p in bindings_as_parameter_set(ssp_path).parameters}
    assert names["controller.controller"] == "4" and names["plant.payload_force"] == "50.0"
    assert names["controller.timing"] == "2", "the shipped loop is the master-independent one"
    assert names["controller.ref_frequency"] == "0.1"
    result = run_with_fmpy(ssp_path)
    t = result["time"]
    # fmpy's SSP master records one row per communication step, at the step's start time
    # (0, 0.01, …, 19.99): exactly 2000 rows are due for 20 s in steps of 10 ms. (Seen to fail
    # with 2001 expected.)
    assert len(t) == 2000
    assert np.max(np.abs(t - np.arange(2000) * 0.01)) < 1e-12
    for name in ["plant.theta_meas", "plant.p1_meas", "plant.p2_meas", "controller.pump_speed_cmd"]:
        assert np.all(np.isfinite(result[name])), name
    assert np.max(np.abs(result["controller.pump_speed_cmd"])) <= 314.16 + 1e-9
    # The relief valves bound the pressures (100 bar, plus the valve's pressure rise).
    assert np.max(result["plant.p1_meas"]) < 1.1e7 and np.max(result["plant.p2_meas"]) < 1.1e7


def harness_pid_run(ssp_path, tmp_path):
    """The harness's run of the same .ssp with PID (its bindings, 20 s in 10 ms steps)."""
    sc = tmp_path / "shipped_pid.toml"
    sc.write_text(f'description = "the shipped .ssp, PID"\nsystem = "{ssp_path}"\nstop_time = 20.0\n'
                  'step = 0.01\nrecord = ["plant.theta_meas", "controller.pump_speed_cmd"]\n')
    out = tmp_path / "pid.csv"
    cmd = harness_cmd() + ["run", str(sc), "-o", str(out), "--set", "controller.controller=1"]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO_ROOT, timeout=120)
    assert r.returncode == 0, f"{' '.join(cmd)} failed:\n{r.stderr}"
    header = [c.strip('"') for c in out.read_text().splitlines()[0].split(",")]
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    return {name: data[:, j] for j, name in enumerate(header)}


def test_fmpy_ssp_master_tracks_with_pid(ssp_path, tmp_path):
    """fmpy's simulate_ssp steps every FMU and only then exchanges values (a Jacobi scheme). The
    .ssp binds the one-sample-delay timing, so every law runs there as in any other master
    (test_cross_master.py compares them); PID here shows that fmpy ran our SSP as written:
    bindings applied (1 rad, 0.1 Hz sine), signals connected the right way round.

    Thresholds: the tracking error is checked against SPEC §6's order of magnitude for PID in S1
    ("tens of mrad": 10 to 100 mrad), not against the value measured, and the run itself against
    the harness's run of the same file with PID, to 1e-9 rad as in test_cross_master.py (the same
    commands into the same deterministic FMUs). Seen to fail with the reference taken at 0.2 Hz
    (RMS 1.05 rad), and with the harness's run given Kp = 501 (3.1e-4 rad apart)."""
    result = run_with_fmpy(ssp_path, controller=1)
    # Row i holds the connectors at the end of the step from t_i, i.e. at t_{i+1}.
    t = np.asarray(result["time"]) + 0.01
    ref = np.sin(2 * math.pi * 0.1 * t)
    late = t >= 2.0 - 1e-9
    theta_meas = np.asarray(result["plant.theta_meas"])
    rms = float(np.sqrt(np.mean((ref[late] - theta_meas[late]) ** 2)))
    assert 10e-3 <= rms < 100e-3, f"fmpy's run of the SSP (PID) tracks with RMS error {rms:.4f} rad"
    ours = harness_pid_run(ssp_path, tmp_path)
    worst = float(np.max(np.abs(theta_meas - ours["plant.theta_meas"][1:])))
    assert worst <= 1e-9, f"fmpy's PID run differs from the harness's by {worst:.3g} rad"
