"""`harness simulate` against `fmpy.simulate_fmu` on FMUs the harness was not written for.

The FMUs are the test-only ones of tests/foreign-fmus: written in C against the raw FMI 2.0 ABI
with hand-written modelDescription.xml files (none of the project's export shim), packaged by
`cargo xtask package` into target/test-fmu/ (`cargo xtask test` sets TEST_FMU_DIR). For each case
both masters run the same FMU with the same start values, inputs, step and output interval; the
CSVs must agree to 1e-12 relative (conftest.assert_same_as_fmpy) on every column fmpy records (Real, Integer, Enumeration,
Boolean) and have fmpy's header. fmpy records no String variable: the harness's String column is
checked against the model's definition instead.
"""

import os
import pathlib

import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv, write_csv
from fmpy.validation import validate_fmu

from conftest import assert_same_as_fmpy as assert_same, harness_simulate, target_dir

TEST_FMUS = ["falling_ball", "all_types", "feedthrough", "stiff_decay"]


def foreign_fmu(name: str) -> pathlib.Path:
    d = pathlib.Path(os.environ.get("TEST_FMU_DIR") or target_dir() / "test-fmu")
    path = d / f"{name}.fmu"
    assert path.is_file(), f"{path} is missing: run `cargo xtask package`"
    return path


@pytest.mark.parametrize("name", TEST_FMUS)
def test_fmpy_validates_the_test_fmus(name):
    assert validate_fmu(str(foreign_fmu(name))) == []


def test_an_fmu_that_ends_the_simulation(tmp_path):
    fmu = foreign_fmu("falling_ball")
    run, header, rows = harness_simulate(fmu, tmp_path / "h.csv", "--start", "h0=2", "--start", "g=9.0")
    theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", output_interval=0.01,
                          start_values={"h0": 2.0, "g": 9.0})
    assert_same(header, rows, theirs, tmp_path)
    t_hit = (2 * 2.0 / 9.0) ** 0.5
    assert abs(float(rows[-1][0]) - t_hit) <= 1e-15 and float(rows[-1][1]) == 0.0
    assert "ended the simulation" in run.stdout


def test_every_type_of_output_and_parameter(tmp_path):
    fmu = foreign_fmu("all_types")
    starts = {"increment": 5, "invert": True, "first_mode": 3, "prefix": "steps:"}
    run, header, rows = harness_simulate(
        fmu, tmp_path / "h.csv", "--start", "increment=5", "--start", "invert=true",
        "--start", "first_mode=Fast", "--start", "prefix=steps:", "--stop-time", 2, "--step", 0.1)
    theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=2, output_interval=0.1,
                          start_values=starts)
    assert list(theirs.dtype.names) == ["time", "clock", "count", "mode", "odd"]
    assert_same(header, rows, theirs, tmp_path)
    # The String output, which fmpy does not record: "<prefix> <count>" by the model's definition.
    assert header[-1] == "label"
    for row, count in zip(rows, theirs["count"]):
        assert row[-1] == f"steps: {count}"


def test_direct_feedthrough_with_inputs_events_and_a_stop_between_steps(tmp_path):
    fmu = foreign_fmu("feedthrough")
    inputs = tmp_path / "in.csv"
    # Starts after t0 (first value held), an event between communication points (1.05, twice),
    # Integer and Boolean columns held, and rows ending before the stop time (last value held).
    inputs.write_text('"time","u","k","on"\n0.2,0.5,1,1\n0.5,1,1,1\n1.05,1,2,1\n1.05,3,2,0\n'
                      '1.3,3,3,1\n1.5,-1,3,1\n')
    _, header, rows = harness_simulate(fmu, tmp_path / "h.csv", "--input", inputs,
                                       "--stop-time", 1.95, "--start", "gain=1.5")
    theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=1.95, output_interval=0.1,
                          input=read_csv(inputs), start_values={"gain": 1.5})
    assert_same(header, rows, theirs, tmp_path)
    times = [float(r[0]) for r in rows]
    assert 1.05 in times and times[-1] == 1.95, times


def test_discarded_steps_are_redone_in_pieces(tmp_path):
    fmu = foreign_fmu("stiff_decay")
    # The FMU refuses steps over max_step = 0.05 s; the harness restores its state and halves.
    run, header, rows = harness_simulate(fmu, tmp_path / "h.csv", "--step", 0.1)
    assert "10 discarded steps were redone" in run.stdout
    # fmpy cannot retry: it is given the step the FMU accepts, and its rows at 0.1 s are compared.
    theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", output_interval=0.05)
    assert_same(header, rows, theirs[::2], tmp_path)
    # Same step, no retry: identical.
    _, header, rows = harness_simulate(fmu, tmp_path / "h2.csv", "--step", 0.05)
    assert_same(header, rows, theirs, tmp_path)


def test_the_shipped_fmus_give_fmpys_csv_byte_for_byte(tmp_path):
    """The project's own FMUs: `harness simulate` writes exactly the text fmpy's write_csv writes."""
    from conftest import fmu_path

    inputs = tmp_path / "in.csv"
    inputs.write_text("time,pump_speed_cmd,payload_force\n0,20,50\n5,20,50\n5,-30,1000\n20,10,0\n")
    cases = [
        ("ehra_plant", ["--input", inputs, "--output", "theta", "--output", "p1", "--output", "zeta4"],
         dict(input=read_csv(inputs), output=["theta", "p1", "zeta4"])),
        ("ehra_controller", ["--start", "controller=4", "--start", "theta_meas=0.1"],
         dict(start_values={"controller": 4, "theta_meas": 0.1})),
    ]
    for name, args, kwargs in cases:
        fmu = fmu_path(name)
        ours = tmp_path / f"{name}_harness.csv"
        harness_simulate(fmu, ours, "--stop-time", 20, "--step", 0.01, *args)
        theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=20, output_interval=0.01,
                              **kwargs)
        write_csv(tmp_path / f"{name}_fmpy.csv", theirs)
        assert ours.read_text() == (tmp_path / f"{name}_fmpy.csv").read_text(), name
