"""`harness simulate` against `fmpy.simulate_fmu` on the FMI 3.0 test FMUs (issue 16 item 5).

The FMUs are tests/foreign-fmus' FMI 3.0 ones: C against the standard's fmi3 headers, hand-written
modelDescription.xml files, none of the project's adapter code (`cargo xtask package` writes them
to target/test-fmu/fmi3/). Both masters run each FMU with the same start values, step and output
interval, with no event mode and no early return (the harness's FMI 3.0 import instantiates as
fmpy does by default); every column fmpy records (Float32, Float64, Int8 … UInt64, Boolean,
Enumeration) must agree to 1e-12 relative, integers exactly (UInt64 beyond 2^53 included), in
fmpy's column order and header. fmpy records no String or Binary output: the harness's String
and Binary columns are checked against the model's definition instead (the C file's comment).

Seen failing: with the harness given start_u64 = 2^64 - 5 and fmpy 2^64 - 6, the comparison
names y_u64 at row 0 (the old float comparison of integer columns could not tell them apart).
"""

import math
import os
import pathlib

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import assert_same_as_fmpy, harness_simulate, target_dir


def foreign_fmu3(name: str) -> pathlib.Path:
    d = pathlib.Path(os.environ.get("TEST_FMU_DIR") or target_dir() / "test-fmu") / "fmi3"
    path = d / f"{name}.fmu"
    assert path.is_file(), f"{path} is missing: run `cargo xtask package`"
    return path


def test_every_scalar_type_as_output_parameter_and_input(tmp_path):
    fmu = foreign_fmu3("all_types3")
    starts = {"start_u8": 255, "start_i64": -9223372036854775807, "start_u64": 18446744073709551610,
              "inc_i16": -9, "start_f32": 16777215, "start_bool": True, "start_mode": 3,
              "start_str": "x"}
    args = []
    for name, value in starts.items():
        args += ["--start", f"{name}={str(value).lower() if isinstance(value, bool) else value}"]
    run, header, rows = harness_simulate(fmu, tmp_path / "h.csv", "--stop-time", 1, "--step", 0.1, *args)
    theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=1, output_interval=0.1,
                          start_values=starts)
    assert len(theirs) == 11
    for kind in ["y_f32", "y_f64", "y_i8", "y_u8", "y_i16", "y_u16", "y_i32", "y_u32", "y_i64",
                 "y_u64", "y_bool", "y_mode"]:
        assert kind in theirs.dtype.names, kind
    assert_same_as_fmpy(header, rows, theirs, tmp_path)
    # The wide integers were compared as integers: UInt64 wrapped past 2^64 (not a float cast).
    u64 = header.index("y_u64")
    assert [int(r[u64]) for r in rows[:3]] == [18446744073709551610, 18446744073709551613, 0]
    # String and Binary, which fmpy does not record: y_str = start_str followed by n copies of
    # inc_str ("ab"); y_bin = start_bin (00 7f ff) plus n * inc_bin (01 80) bytewise, modulo 256,
    # the missing byte of inc_bin counted as 1 (the rule of all_types3.c, also checked by
    # test_fmi3_foreign.py through FMU3Slave).
    s, b = header.index("y_str"), header.index("y_bin")
    for n, row in enumerate(rows):
        assert row[s] == "x" + "ab" * n, (n, row[s])
        assert bytes.fromhex(row[b]) == bytes([n % 256, (0x7F + 0x80 * n) % 256, (0xFF + n) % 256]), n


def test_terminate_simulation_ends_the_run_at_the_impact(tmp_path):
    fmu = foreign_fmu3("falling_ball3")
    run, header, rows = harness_simulate(fmu, tmp_path / "h.csv", "--start", "h0=2", "--start", "g=9.0",
                                         "--stop-time", 1, "--step", 0.1)
    theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=1, output_interval=0.1,
                          start_values={"h0": 2.0, "g": 9.0})
    assert_same_as_fmpy(header, rows, theirs, tmp_path)
    t_hit = math.sqrt(2 * 2.0 / 9.0)  # 0.667 s: inside the seventh 0.1 s step
    # Both masters end with the row of that step (status OK, so the step is complete; FMI 3.0
    # gives lastSuccessfulTime a meaning only for an early return), the ball on the ground.
    assert len(rows) == 8 and abs(float(rows[-1][0]) - 0.7) < 1e-12 and float(rows[-1][1]) == 0.0
    assert "ended the simulation" in run.stdout and f"{t_hit:.17g}"[:12] in run.stdout, run.stdout


def test_no_early_return_when_neither_master_allows_it(tmp_path):
    fmu = foreign_fmu3("early_return3")
    _, header, rows = harness_simulate(fmu, tmp_path / "h.csv", "--stop-time", 2, "--step", 0.1)
    theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=2, output_interval=0.1)
    assert_same_as_fmpy(header, rows, theirs, tmp_path)
    times = np.array([float(r[0]) for r in rows])
    assert np.allclose(np.diff(times), 0.1, rtol=0, atol=1e-12), "every step completed in full"


def test_discarded_steps_are_redone_in_pieces(tmp_path):
    fmu = foreign_fmu3("discard3")
    # discard3 refuses steps over max_step = 0.05 s (fmi3Discard, not terminating); the harness
    # restores its FMU state and halves the step. fmpy cannot retry: it is given the step the
    # FMU accepts, and its rows at 0.1 s are compared.
    run, header, rows = harness_simulate(fmu, tmp_path / "h.csv", "--stop-time", 1, "--step", 0.1)
    assert "discarded steps were redone" in run.stdout, run.stdout
    theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=1, output_interval=0.05)
    assert_same_as_fmpy(header, rows, theirs[::2], tmp_path)
    _, header, rows = harness_simulate(fmu, tmp_path / "h2.csv", "--stop-time", 1, "--step", 0.05)
    assert_same_as_fmpy(header, rows, theirs, tmp_path)
