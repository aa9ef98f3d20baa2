"""The FMI 3.0 test FMUs of tests/foreign-fmus (C against fmpy's fmi3 headers, hand-written
modelDescription.xml; `cargo xtask package` writes them to target/test-fmu/fmi3/, `cargo xtask
test` sets TEST_FMU_DIR): fmpy's validate_fmu finds no problem in any of them, and each runs under
fmpy.simulate_fmu (and fmpy's FMU3Slave) with exactly the values worked out here by hand from the
model's definition (the C files' header comments): an oracle independent of the FMU's own output.

Seen failing (each broken on purpose in the C once): Int64/UInt64 steps through a double cast in
all_types3.c (three all_types tests fail, e.g. -9223372036854775808 != 9223372036854775803);
early_return3.c returning early without earlyReturnAllowed (fmpy raises "FMU returned early from
doStep() but Early Return is not allowed"); discard3.c discarding only above 2 * max_step (the
discard test: "DID NOT RAISE"); and a wrong value reference in this file (the FMU's log named it:
"value reference 211 (y_bool) is a Boolean variable, not String").
"""

import math
import os
import pathlib
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from conftest import target_dir

NAMES = ["all_types3", "falling_ball3", "early_return3", "discard3"]


def foreign_fmu3(name: str) -> pathlib.Path:
    d = pathlib.Path(os.environ.get("TEST_FMU_DIR") or target_dir() / "test-fmu") / "fmi3"
    path = d / f"{name}.fmu"
    assert path.is_file(), f"{path} is missing: run `cargo xtask package`"
    return path


class Slave:
    """An FMU3Slave of one test FMU, with its log collected (`messages`)."""

    def __init__(self, name, tmp_path, early_return_allowed=False):
        path = foreign_fmu3(name)
        self.md = read_model_description(str(path))
        self.dir = extract(str(path), unzipdir=str(tmp_path / name))
        self.messages = []

        def log(env, status, category, message):
            self.messages.append((status, message.decode()))

        self.fmu = FMU3Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="t",
        )
        self.fmu.instantiate(earlyReturnAllowed=early_return_allowed, logMessage=log)

    def start(self, t0=0.0):
        self.fmu.enterInitializationMode(startTime=t0)
        self.fmu.exitInitializationMode()

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)

    def last_message(self):
        assert self.messages, "the FMU logged nothing"
        return self.messages[-1][1]


def vr(md, name):
    return next(v.valueReference for v in md.modelVariables if v.name == name)


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validates_the_fmi3_test_fmus(name):
    path = foreign_fmu3(name)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.fmiVersion == "3.0"
    assert md.coSimulation is not None and md.modelExchange is None
    assert md.defaultExperiment is not None and md.defaultExperiment.stepSize
    assert md.outputs, "outputs declared in ModelStructure"


# ---- all_types3 -------------------------------------------------------------------------------

# type: (start, inc, bits, signed) as in all_types3.xml
INTS = {
    "i8": (120, 5, 8, True),
    "u8": (250, 3, 8, False),
    "i16": (32760, 7, 16, True),
    "u16": (65530, 4, 16, False),
    "i32": (2147483640, 5, 32, True),
    "u32": (4294967290, 3, 32, False),
    "i64": (9223372036854775800, 3, 64, True),
    "u64": (18446744073709551610, 3, 64, False),
}


def wrapped(start, inc, n, bits, signed):
    """start + n * inc modulo 2^bits, in the type's range (Python integers: exact)."""
    x = (start + n * inc) % (1 << bits)
    return x - (1 << bits) if signed and x >= 1 << (bits - 1) else x


def test_all_types_every_output_through_simulate_fmu():
    seen = {}

    def step_finished(time, recorder):
        fmu = recorder.fmu
        seen[round(time, 9)] = (fmu.getString([212])[0], fmu.getBinary([213])[0])
        return True

    res = simulate_fmu(str(foreign_fmu3("all_types3")), fmi_type="CoSimulation", step_finished=step_finished)
    assert len(res) == 11 and res["time"][-1] == pytest.approx(1.0)
    for n in range(11):
        row = res[n]
        for t, (start, inc, bits, signed) in INTS.items():
            assert int(row[f"y_{t}"]) == wrapped(start, inc, n, bits, signed), (t, n)
        assert bool(row["y_bool"]) == (n % 2 == 1)
        assert int(row["y_mode"]) == (2 - 1 + n) % 3 + 1
    # Wrap-around seen: UInt8 250 + 3 -> 253, then 256 -> 0; Int64 ... 806 -> wraps negative.
    assert [int(v) for v in res["y_u8"][:4]] == [250, 253, 0, 3]
    assert int(res["y_i8"][2]) == -126  # 120 + 10 - 256
    assert int(res["y_i64"][3]) == -9223372036854775807  # 2^63 - 8 + 9 - 2^64
    assert int(res["y_u64"][2]) == 0  # 2^64 - 6 + 6
    assert int(res["y_u64"][10]) == 24  # a float64 cast could not tell 2^64 - 6 from 2^64
    # Float32 beyond 2^24 and Float64 beyond 2^53 round each sum to even (worked by hand: the
    # exact sums 16777230 and 9007199254741010 are not what IEEE addition step by step gives).
    assert float(res["y_f32"][10]) == 16777232.0
    assert float(res["y_f64"][10]) == 9007199254741016.0
    f32, f64 = np.float32(16777200), 9007199254740980.0
    for n in range(11):
        assert res["y_f32"][n] == f32 and res["y_f64"][n] == f64, n
        f32, f64 = np.float32(f32 + np.float32(3)), f64 + 3.0
    # String and Binary (not recorded by fmpy): read after every step.
    assert len(seen) == 10
    for n in range(1, 11):
        s, b = seen[round(n * 0.1, 9)]
        assert s == "s" + "ab" * n
        assert b == bytes([n % 256, (0x7F + 0x80 * n) % 256, (0xFF + n) % 256])


def test_all_types_parameters_and_inputs_are_applied(tmp_path):
    s = Slave("all_types3", tmp_path)
    md = s.md
    f = s.fmu
    f.setUInt8([vr(md, "start_u8")], [255])
    f.setInt64([vr(md, "start_i64")], [-9223372036854775807])
    f.setString([vr(md, "start_str")], ["x"])
    f.setBinary([vr(md, "start_bin")], [b"\x10\x20"])
    f.setInt64([vr(md, "start_mode")], [3])  # Enumeration: through fmi3SetInt64
    s.start()
    f.setInt64([vr(md, "inc_i64")], [-2])
    f.setString([vr(md, "inc_str")], ["yz"])
    f.setBinary([vr(md, "inc_bin")], [b"\xf0"])
    f.setBoolean([vr(md, "inc_bool")], [False])
    f.doStep(0.0, 0.5)
    assert f.getUInt8([vr(md, "y_u8")]) == [2]  # 255 + 3 wraps
    assert f.getInt64([vr(md, "y_i64")]) == [-9223372036854775807 - 2 + (1 << 64)]  # wraps to 2^63 - 1
    assert f.getString([vr(md, "y_str")]) == ["xyz"]
    assert f.getBinary([vr(md, "y_bin")]) == [b"\x00\x10"]
    assert f.getBoolean([vr(md, "y_bool")]) == [False]
    assert f.getInt64([vr(md, "y_mode")]) == [1]
    # A fixed parameter in Step Mode, an output, a wrong type, an unknown vr: refused, and said why.
    for call, words in [
        (lambda: f.setUInt8([vr(md, "start_u8")], [1]), ["start_u8", "fixed parameter", "Step Mode"]),
        (lambda: f.setUInt8([vr(md, "y_u8")], [1]), ["y_u8", "output"]),
        (lambda: f.setFloat64([vr(md, "inc_u8")], [1.0]), ["inc_u8", "UInt8", "not Float64"]),
        (lambda: f.getInt32([999]), ["unknown value reference 999"]),
        (lambda: f.setFloat64([vr(md, "inc_f64")], [math.nan]), ["inc_f64", "NaN"]),
    ]:
        with pytest.raises(FMICallException) as e:
            call()
        assert e.value.status == 3
        for w in words:
            assert w in s.last_message(), (w, s.last_message())
    s.close()


def test_all_types_fmu_state_round_trip_and_garbage(tmp_path):
    s = Slave("all_types3", tmp_path)
    s.start()
    f, y = s.fmu, vr(s.md, "y_u64")
    f.doStep(0.0, 0.1)
    state = f.getFMUState()
    blob = f.serializeFMUState(state)
    f.doStep(0.1, 0.1)
    assert f.getUInt64([y]) == [0]
    f.setFMUState(f.deserializeFMUState(blob))
    assert f.getUInt64([y]) == [18446744073709551613]
    f.doStep(0.1, 0.1)  # continues from t = 0.1 again
    assert f.getUInt64([y]) == [0]
    with pytest.raises(FMICallException):
        f.deserializeFMUState(b"\x00" * len(blob))
    assert "not a serialised FMU state" in s.last_message()
    f.freeFMUState(state)
    s.close()


# ---- falling_ball3 ----------------------------------------------------------------------------


def test_falling_ball_terminates_at_the_impact_under_simulate_fmu():
    res = simulate_fmu(str(foreign_fmu3("falling_ball3")), fmi_type="CoSimulation")
    h0, g = 1.0, 9.81
    t_hit = math.sqrt(2 * h0 / g)  # 0.4515...: inside the fifth 0.1 s step
    # fmpy stops at terminateSimulation; it stamps the last sample at the step's end.
    assert len(res) == 6
    for t, h, v in zip(res["time"][:5], res["h"][:5], res["v"][:5]):
        assert h == pytest.approx(h0 - 0.5 * g * t * t, rel=1e-14, abs=1e-15)
        assert v == pytest.approx(-g * t, rel=1e-14, abs=1e-15)
    assert res["h"][5] == 0.0
    assert res["v"][5] == -g * t_hit


def test_falling_ball_returns_terminate_simulation_and_last_successful_time(tmp_path):
    s = Slave("falling_ball3", tmp_path)
    f = s.fmu
    f.setFloat64([vr(s.md, "h0")], [5.0])
    f.setFloat64([vr(s.md, "g")], [10.0])  # t_hit = sqrt(2 * 5 / 10) = 1 exactly
    s.start()
    assert f.doStep(0.0, 0.75) == (False, False, False, 0.75)
    assert f.getFloat64([vr(s.md, "h")]) == [5.0 - 0.5 * 10.0 * 0.75 * 0.75]
    event, terminate, early, last = f.doStep(0.75, 0.5)
    assert (event, terminate, early, last) == (False, True, False, 1.0)
    assert f.getFloat64([vr(s.md, "h"), vr(s.md, "v")]) == [0.0, -10.0]
    assert "reached the ground at t = 1" in s.last_message()
    with pytest.raises(FMICallException):
        f.doStep(1.0, 0.1)
    assert "only fmi3Terminate" in s.last_message()
    s.close()


# ---- early_return3 ----------------------------------------------------------------------------

PERIOD = 0.37  # events at 0.37 and 0.74 in [0, 1]


def test_early_return_at_each_event_when_allowed():
    res = simulate_fmu(str(foreign_fmu3("early_return3")), fmi_type="CoSimulation", early_return_allowed=True)
    times = [0.0, 0.1, 0.2, 0.3, PERIOD, 0.4, 0.5, 0.6, 0.7, 2 * PERIOD, 0.8, 0.9, 1.0]
    assert list(res["time"]) == pytest.approx(times, abs=1e-15)
    assert res["time"][4] == PERIOD and res["time"][9] == 2 * PERIOD  # lastSuccessfulTime exactly
    count = [0, 0, 0, 0, 1, 1, 1, 1, 1, 2, 2, 2, 2]
    last_event = [0.0] * 4 + [PERIOD] * 5 + [2 * PERIOD] * 4
    assert list(res["count"]) == count
    for t, since, e in zip(res["time"], res["since"], last_event):
        assert since == pytest.approx(t - e, abs=1e-15)


def test_no_early_return_when_the_master_did_not_allow_it():
    res = simulate_fmu(str(foreign_fmu3("early_return3")), fmi_type="CoSimulation", early_return_allowed=False)
    assert list(res["time"]) == pytest.approx([n / 10 for n in range(11)], abs=1e-15)
    assert list(res["count"]) == [0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2]
    for t, since, n in zip(res["time"], res["since"], res["count"]):
        assert since == pytest.approx(t - n * PERIOD, abs=1e-15)


def test_early_return_outputs_of_do_step(tmp_path):
    s = Slave("early_return3", tmp_path, early_return_allowed=True)
    s.start()
    f = s.fmu
    assert f.doStep(0.0, 1.0) == (False, False, True, PERIOD)
    assert f.getInt32([0]) == [1]
    assert f.doStep(PERIOD, 1.0 - PERIOD) == (False, False, True, 2 * PERIOD)
    assert f.doStep(2 * PERIOD, 1.0 - 2 * PERIOD) == (False, False, False, 1.0)
    assert f.getInt32([0]) == [2]
    s.close()


# ---- discard3 ---------------------------------------------------------------------------------


def euler(x, h, lam=7.0):
    """One explicit Euler step of x' = -lam x, in the order of operations the model states."""
    return x + h * (-lam * x)


def test_discard_none_at_max_step_under_simulate_fmu():
    res = simulate_fmu(str(foreign_fmu3("discard3")), fmi_type="CoSimulation")
    assert len(res) == 21
    # x_n = (1 - 7 h)^n with h = 0.05: 0.65^n (h from fmpy's grid differs from 0.05 by an ulp).
    for n, x in enumerate(res["x"]):
        assert x == pytest.approx(0.65**n, rel=1e-12), n


def test_discard_a_long_step_without_terminating_then_shorter_steps(tmp_path):
    s = Slave("discard3", tmp_path)
    s.start()
    f = s.fmu
    with pytest.raises(FMICallException) as e:
        f.doStep(0.0, 0.1)
    assert e.value.status == 2  # fmi3Discard
    assert "exceeds max_step = 0.05" in s.last_message()
    assert f.getFloat64([0]) == [1.0]  # unchanged
    f.doStep(0.0, 0.05)
    f.doStep(0.05, 0.025)  # a shorter step (canHandleVariableCommunicationStepSize)
    assert f.getFloat64([0]) == [euler(euler(1.0, 0.05), 0.025)]
    s.close()


def test_simulate_fmu_fails_on_the_discard():
    with pytest.raises(Exception, match="discard"):
        simulate_fmu(str(foreign_fmu3("discard3")), fmi_type="CoSimulation", output_interval=0.1)


def test_discard_fmu_state_rolls_back_a_step(tmp_path):
    s = Slave("discard3", tmp_path)
    s.start()
    f = s.fmu
    f.doStep(0.0, 0.05)
    state = f.getFMUState()
    f.doStep(0.05, 0.05)
    x1 = euler(1.0, 0.05)
    assert f.getFloat64([0]) == [euler(x1, 0.05)]
    f.setFMUState(state)  # back to t = 0.05: the step from there is accepted again
    assert f.getFloat64([0]) == [x1]
    f.doStep(0.05, 0.02)
    assert f.getFloat64([0]) == [euler(x1, 0.02)]
    f.freeFMUState(state)
    s.close()
