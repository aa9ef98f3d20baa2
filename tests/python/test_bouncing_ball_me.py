"""The fmi2 adapter's Model Exchange interface, through fmpy, on the test-only bouncing ball
(tests/bouncing-ball, packaged by `cargo xtask package` into target/test-fmu/; `cargo xtask test`
sets TEST_FMU_DIR): the two-interface description validates, and fmpy's CVode integrates the
Model Exchange interface with the time event (release) and the state events (bounces) at the
analytic times, as the Co-Simulation interface of the same binary steps them.
"""

import math
import os
import pathlib
import shutil
import subprocess
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import target_dir

H0, G, E, T_RELEASE, V_MIN, STOP = 1.0, 9.81, 0.7, 0.2, 0.1, 2.0


def ball_fmu() -> pathlib.Path:
    d = pathlib.Path(os.environ.get("TEST_FMU_DIR") or target_dir() / "test-fmu")
    path = d / "bouncing_ball.fmu"
    assert path.is_file(), f"{path} is missing: run `cargo xtask package`"
    return path


def analytic_bounces(e=E):
    """t_1 = t_release + sqrt(2 h0/g), t_{k+1} = t_k + 2 e^k v_1 / g (u = 0)."""
    v = math.sqrt(2 * G * H0)
    t = T_RELEASE + math.sqrt(2 * H0 / G)
    times = []
    while t <= STOP:
        times.append(t)
        v *= e
        if v < V_MIN:
            break
        t += 2 * v / G
    return times


def bounce_times(result):
    """The first sample of each new bounce count: fmpy records a row at every event."""
    b, t = result["bounces"], result["time"]
    return [float(t[i + 1]) for i in np.nonzero(np.diff(b))[0]]


def test_the_two_interface_description_validates(tmp_path):
    """fmpy's validation and the FMI 2.0 XSD (which allows either order of <ModelExchange> and
    <CoSimulation>). Seen to fail: with <ModelExchange> rendered without its modelIdentifier
    ("The attribute 'modelIdentifier' is required but missing")."""
    path = ball_fmu()
    assert validate_fmu(str(path)) == []
    xsd = pathlib.Path(fmpy.__file__).parent / "schema" / "fmi2" / "fmi2ModelDescription.xsd"
    xmllint = shutil.which("xmllint")
    assert xmllint, "xmllint is missing: scripts/setup_venv.sh installs libxml2-utils"
    xml = tmp_path / "modelDescription.xml"
    with zipfile.ZipFile(path) as z:
        xml.write_bytes(z.read("modelDescription.xml"))
    run = subprocess.run([xmllint, "--noout", "--schema", str(xsd), str(xml)], capture_output=True, text=True,
                         timeout=60)
    assert run.returncode == 0, run.stderr
    md = read_model_description(str(path))
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "bouncing_ball"
    assert md.numberOfEventIndicators == 1
    assert [d.variable.name for d in md.derivatives] == ["der(h)", "der(v)"]
    assert md.modelExchange.providesDirectionalDerivative


@pytest.mark.timeout(60)
def test_cvode_model_exchange_bounces_at_the_analytic_times():
    """The time event (release at 0.2 s) and three state events; the bounce times to 1e-8 s.
    Seen to fail: with update_discrete_states not returning next_event_time (the release time
    event never came: no bounce at all), and with the event indicator held at 1 (no state event:
    no bounce, the ball fell through the floor)."""
    result = simulate_fmu(
        str(ball_fmu()),
        fmi_type="ModelExchange",
        solver="CVode",
        stop_time=STOP,
        relative_tolerance=1e-10,
        output_interval=0.001,
        output=["h", "bounces"],
    )
    expected = analytic_bounces()
    assert len(expected) == 3
    got = bounce_times(result)
    assert len(got) == len(expected), (got, expected)
    for t, x in zip(got, expected):
        assert abs(t - x) < 1e-8, (got, expected)
    # Held until the release: h stays h0 exactly before 0.2 s.
    held = result["time"] < T_RELEASE
    assert np.all(result["h"][held] == H0)
    assert np.all(result["h"] >= -1e-9)


@pytest.mark.timeout(60)
def test_model_exchange_and_co_simulation_of_one_binary_agree():
    """CS steps the parabola exactly; the ME run with CVode meets it to the solver's accuracy."""
    common = dict(stop_time=STOP, output_interval=0.01, output=["h", "bounces"])
    me = simulate_fmu(str(ball_fmu()), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, **common)
    cs = simulate_fmu(str(ball_fmu()), fmi_type="CoSimulation", **common)
    assert me["bounces"][-1] == cs["bounces"][-1] == 3
    assert abs(me["h"][-1] - cs["h"][-1]) < 1e-6, (me["h"][-1], cs["h"][-1])
