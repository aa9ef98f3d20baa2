"""Shared fixtures for the FMU verification: where the packaged FMUs and the harness are, their
descriptions, the closed-loop .ssp, and the fmpy-based test master (`FmpySlave`,
`fmpy_closed_loop`: the closed loop of a scenario driven by fmpy's FMU2Slave from the SPEC text).

`cargo xtask test` sets EHRA_FMU_DIR to the directory `cargo xtask package` wrote and HARNESS_BIN
to the release `harness` binary it built; run by hand, the defaults are `fmu/` and
`release/harness` in cargo's target directory ($CARGO_TARGET_DIR, else target/ of the repository).
The tests never use scenarios/*.toml's relative `../target/fmu/` path (it can point at another,
stale build): `scenario_copy` rewrites it to the .ssp under test.
"""

import copy
import os
import pathlib
import shutil
import tomllib
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.ssd import read_ssd, read_ssv

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]

# Every FMU the project ships (SPEC §4). A missing one is a failure, not a skip.
FMU_IDS = ["ehra_plant", "ehra_controller"]


def target_dir() -> pathlib.Path:
    """Cargo's target directory: $CARGO_TARGET_DIR (relative to the repository root), else target/."""
    d = os.environ.get("CARGO_TARGET_DIR")
    return REPO_ROOT / d if d else REPO_ROOT / "target"


def fmu_dir() -> pathlib.Path:
    d = os.environ.get("EHRA_FMU_DIR")
    return pathlib.Path(d) if d else target_dir() / "fmu"


def harness_bin() -> pathlib.Path:
    """The `harness` binary under test: $HARNESS_BIN, else the release build in the target directory.
    Never `cargo run`: it can wait on cargo's build lock with its message hidden in captured output."""
    exe = os.environ.get("HARNESS_BIN")
    path = pathlib.Path(exe) if exe else target_dir() / "release" / "harness"
    assert path.is_file(), f"{path} is missing: `cargo build --release -p harness` or set HARNESS_BIN"
    return path


def harness_cmd() -> list:
    return [str(harness_bin())]


def fmu_path(identifier: str) -> pathlib.Path:
    path = fmu_dir() / f"{identifier}.fmu"
    assert path.is_file(), f"{path} is missing: run `cargo xtask package`"
    return path


@pytest.fixture(scope="session")
def ssp_path() -> pathlib.Path:
    """The closed-loop .ssp `cargo xtask package` writes beside the FMUs."""
    path = fmu_dir() / "ehra_closed_loop.ssp"
    assert path.is_file(), f"{path} is missing: run `cargo xtask package` (it writes the closed-loop SSP)"
    return path


@pytest.fixture(params=FMU_IDS)
def fmu_id(request) -> str:
    return request.param


@pytest.fixture
def fmu(fmu_id) -> pathlib.Path:
    return fmu_path(fmu_id)


@pytest.fixture
def plant_fmu() -> pathlib.Path:
    return fmu_path("ehra_plant")


@pytest.fixture
def controller_fmu() -> pathlib.Path:
    return fmu_path("ehra_controller")


def model_description(path: pathlib.Path):
    return read_model_description(str(path), validate=False)


def variables_by_name(path: pathlib.Path) -> dict:
    return {v.name: v for v in model_description(path).modelVariables}


def start_value(path: pathlib.Path, name: str) -> float:
    """The start value of a variable as declared in the FMU's modelDescription.xml."""
    v = variables_by_name(path)[name]
    assert v.start is not None, f"{name} has no start value"
    return float(v.start)


def read_member(path: pathlib.Path, member: str) -> bytes:
    with zipfile.ZipFile(path) as z:
        return z.read(member)


def scenario_copy(scenario_id: str, dest: pathlib.Path) -> pathlib.Path:
    """A copy of scenarios/<id>.toml in `dest` whose system is the .ssp under test (in fmu_dir())
    and whose gain files are found from there."""
    ssp = fmu_dir() / "ehra_closed_loop.ssp"
    assert ssp.is_file(), f"{ssp} is missing: run `cargo xtask package`"
    text = (REPO_ROOT / "scenarios" / f"{scenario_id}.toml").read_text()
    lines = [f'system = "{ssp}"' if l.startswith("system =") else l for l in text.splitlines()]
    text = "\n".join(lines).replace('file = "gains/', f'file = "{REPO_ROOT / "scenarios" / "gains"}/')
    path = dest / f"{scenario_id}.toml"
    path.write_text(text)
    return path


# The fmpy-based test master.

CONTROLLERS = {"pid": 1, "smc": 2, "smc_ehgo": 3, "hosmc_ehgo": 4}
PLANT_TO_CONTROLLER = ["theta_meas", "p1_meas", "p2_meas"]


class FmpySlave:
    """One FMU instance of fmpy's FMU2Slave, addressed by variable names: the test masters' slave."""

    def __init__(self, path, name, unpacked=None):
        """`unpacked`: (model description, unzip directory) read once by the caller (fmpy's
        pattern for many runs of one FMU); by default the FMU is read and extracted here."""
        self.md, self.dir = unpacked or (read_model_description(str(path), validate=False), extract(str(path)))
        self.var = {v.name: v for v in self.md.modelVariables}
        self.enums = {t.name: {i.name: int(i.value) for i in t.items} for t in self.md.typeDefinitions}
        self.fmu = FMU2Slave(
            guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name
        )

    def set_value(self, name, value):
        v = self.var[name]
        if v.type == "Real":
            self.fmu.setReal([v.valueReference], [float(value)])
        elif v.type == "Boolean":
            self.fmu.setBoolean([v.valueReference], [value in (True, "true", "1", 1)])
        elif v.type == "Enumeration" and isinstance(value, str) and not value.lstrip("-").isdigit():
            self.fmu.setInteger([v.valueReference], [self.enums[v.declaredType.name][value]])
        else:
            self.fmu.setInteger([v.valueReference], [int(value)])

    def get(self, name):
        v = self.var[name]
        if v.type == "Real":
            return self.fmu.getReal([v.valueReference])[0]
        if v.type == "Boolean":
            return 1.0 if self.fmu.getBoolean([v.valueReference])[0] else 0.0
        return float(self.fmu.getInteger([v.valueReference])[0])

    def set_reals(self, **values):
        self.fmu.setReal([self.var[n].valueReference for n in values], [float(x) for x in values.values()])

    def set_integers(self, **values):
        self.fmu.setInteger([self.var[n].valueReference for n in values], [int(x) for x in values.values()])

    def get_reals(self, *names):
        return self.fmu.getReal([self.var[n].valueReference for n in names])

    def close(self):
        """fmi2Terminate, fmi2FreeInstance, and the unzip directory removed."""
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def settings(ssp_path, scenario_path, controller):
    """instance -> ordered {name: value}: SSP bindings, parameter files, [parameters], seed, override."""
    sc = tomllib.loads(scenario_path.read_text())
    out = {"plant": {}, "controller": {}}
    for comp in read_ssd(str(ssp_path)).system.elements:
        for b in comp.parameterBindings:
            for ps in b.parameterValues:
                for p in ps.parameters:
                    out[comp.name][p.name] = p.value
    for pf in sc.get("parameter_files", []):
        for p in read_ssv(str(scenario_path.parent / pf["file"])).parameters:
            out[pf["instance"]][p.name] = p.value
    for inst, table in sc.get("parameters", {}).items():
        out[inst].update(table)
    if "seed" in sc:
        out["plant"]["seed"] = sc["seed"]
    out["controller"]["controller"] = CONTROLLERS[controller]
    return sc, out


def schedule_at(points, t):
    value = points[0][1]
    for (t0, v0) in points:
        if t0 <= t:
            value = v0
    return value


def unpack_ssp(ssp_path):
    """The .ssp's FMUs, each read and extracted once: {instance: (model description, directory)}."""
    unpacked = pathlib.Path(extract(str(ssp_path)))
    out = {}
    for name in ["plant", "controller"]:
        fmu = str(unpacked / "resources" / f"ehra_{name}.fmu")
        out[name] = (read_model_description(fmu, validate=False), extract(fmu))
    return out


def fmpy_closed_loop(ssp_path, scenario_path, controller, columns, overrides=None, unpacked=None, base=None):
    """The closed loop of the scenario with `controller`; `overrides` ({"plant.beta_e": v}) are
    set last, like `harness run --set`. To reuse across runs: `unpacked` is `unpack_ssp(ssp_path)`,
    `base` is `settings(ssp_path, scenario_path, controller)`."""
    sc, values = copy.deepcopy(base) if base else settings(ssp_path, scenario_path, controller)
    for full, v in (overrides or {}).items():
        inst, var = full.split(".", 1)
        values[inst][var] = v
    for inp in sc.get("inputs", []):
        assert inp.get("interpolation", "constant") == "constant", "this oracle implements constant schedules"
        assert inp["variable"] not in (overrides or {}), "this oracle does not override a scheduled input"
    unpacked = unpacked or unpack_ssp(ssp_path)
    slaves = {name: FmpySlave(None, name, unpacked[name]) for name in ["plant", "controller"]}
    h, stop = sc["step"], sc["stop_time"]
    n = round(stop / h)
    for s in slaves.values():
        s.fmu.instantiate()
        s.fmu.setupExperiment(startTime=0.0, stopTime=stop)
    for name, s in slaves.items():
        for k, v in values[name].items():
            if s.var[k].causality != "input":
                s.set_value(k, v)
    for s in slaves.values():
        s.fmu.enterInitializationMode()
    for name, s in slaves.items():
        for k, v in values[name].items():
            if s.var[k].causality == "input":
                s.set_value(k, v)

    def apply_inputs(t):
        for inp in sc.get("inputs", []):
            inst, var = inp["variable"].split(".", 1)
            slaves[inst].set_value(var, schedule_at(inp["points"], t))

    apply_inputs(0.0)
    for s in slaves.values():
        s.fmu.exitInitializationMode()
    plant, ctrl = slaves["plant"], slaves["controller"]
    # Recorded columns, read with one fmi2GetReal per instance (as any efficient master would).
    real_cols = {name: [] for name in slaves}
    other_cols = []
    for j, c in enumerate(columns):
        inst, var = c.split(".", 1)
        if slaves[inst].var[var].type == "Real":
            real_cols[inst].append((j, slaves[inst].var[var].valueReference))
        else:
            other_cols.append((j, inst, var))
    row = np.zeros(len(columns) + 1)
    rows = []
    for k in range(n + 1):
        t = k * h
        apply_inputs(t)
        for name in PLANT_TO_CONTROLLER:
            ctrl.set_value(name, plant.get(name))
        plant.set_value("pump_speed_cmd", ctrl.get("pump_speed_cmd"))
        row[0] = t
        for inst, cols in real_cols.items():
            if cols:
                values = slaves[inst].fmu.getReal([vr for _, vr in cols])
                for (j, _), v in zip(cols, values):
                    row[j + 1] = v
        for j, inst, var in other_cols:
            row[j + 1] = slaves[inst].get(var)
        rows.append(row.copy())
        if k < n:
            plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    for s in slaves.values():
        s.fmu.terminate()
        s.fmu.freeInstance()
    return np.array(rows)


# ---------------------------------------------------------------- harness simulate vs fmpy

#: Relative agreement asked of `harness simulate` and `fmpy.simulate_fmu` on a Real/Float column.
SIMULATE_REL = 1e-12


def harness_simulate(fmu, out, *args):
    """Run `harness simulate`; returns (completed process, header, rows as lists of cells)."""
    import csv
    import subprocess

    run = subprocess.run(
        harness_cmd() + ["simulate", str(fmu), "-o", str(out), *map(str, args)],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    with open(out, newline="") as f:
        lines = list(csv.reader(f))
    return run, lines[0], lines[1:]


def assert_same_as_fmpy(ours_header, ours_rows, theirs, tmp_path):
    """Every column fmpy recorded, in fmpy's order and header: integer and Boolean columns equal
    (integers parsed exactly, so a UInt64 beyond 2^53 is compared as itself, not as a float),
    floating-point ones to SIMULATE_REL relative."""
    from fmpy.util import write_csv

    fmpy_csv = tmp_path / "fmpy.csv"
    write_csv(fmpy_csv, theirs)
    fmpy_header = fmpy_csv.read_text().splitlines()[0]
    names = list(theirs.dtype.names)
    assert ours_header[: len(names)] == names
    assert ",".join(f'"{n}"' for n in ours_header[: len(names)]) == fmpy_header
    assert len(ours_rows) == len(theirs), f"{len(ours_rows)} rows, fmpy {len(theirs)}"
    for k, row in enumerate(ours_rows):
        for j, name in enumerate(names):
            text, b = row[j], theirs[name][k]
            if text in ("True", "False"):
                assert (text == "True") == bool(b), f"{name} at row {k}: harness {text}, fmpy {b!r}"
            elif np.issubdtype(theirs.dtype[name], np.integer):
                assert int(text) == int(b), f"{name} at row {k}: harness {text}, fmpy {b!r}"
            else:
                a, b = float(text), float(b)
                assert abs(a - b) <= SIMULATE_REL * max(abs(a), abs(b)), (
                    f"{name} at t = {row[0]}: harness {a!r}, fmpy {b!r}"
                )


# ---------------------------------------------------------------- exact CSV reading

def read_csv_exact(path):
    """(header, float64 array) of a harness CSV, every cell parsed by Python's `float()`, which
    rounds correctly: the harness writes the shortest text that reads back to the same float64
    (ryu), so the array holds the very bits the harness recorded."""
    import csv

    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(c) for c in row] for row in rows[1:]], dtype=np.float64)


def first_different_bits(ours, theirs):
    """Index of the first element whose float64 bit patterns differ (-0.0 is not 0.0, one unit
    in the last place is a difference), else None."""
    ours, theirs = np.asarray(ours, dtype=np.float64), np.asarray(theirs, dtype=np.float64)
    assert ours.shape == theirs.shape, (ours.shape, theirs.shape)
    bad = ours.view(np.uint64) != theirs.view(np.uint64)
    return tuple(int(i) for i in np.argwhere(bad)[0]) if bad.any() else None
