"""Bench command (not part of the suite): the shipped closed loop for 200 s (20 000 steps of 10 ms)
in `harness run` and in libcosim, as whole processes, alternately, then where the harness's time
goes.

    .venv/bin/python tests/benches/harness_vs_libcosim.py [--rounds 7] [--harness target/release/harness] [--no-perf]

- the same file, `$EHRA_FMU_DIR/ehra_closed_loop.ssp` (default target/fmu): the same FMUs and
  bindings (timing 2, HOSMC + EHGO, S1), same step, same stop time;
- `harness run` of a scenario that names the .ssp with `stop_time = 200`, recording the
  system's outputs to CSV (its default), the same to Parquet (`-o rec.parquet`) and recording
  nothing;
- libcosim (libcosimpy, `CosimExecution.from_ssp_file`, `simulate_until(200 s)`, the whole loop
  inside libcosim's C++) with a time-series observer on every output of both instances (the
  same variables the harness records) and, as a second variant, with no observer;
- each round runs the variants in turn (alternating, so load drifts hit all alike); every process
  is timed whole (start to exit, including unpacking the FMUs); medians are printed with the
  ratio libcosim / harness (target: the harness ≥ 5× faster);
- the breakdown: one-step `harness run` (startup: unpack, load, instantiate, initialise, finish)
  against the 20 000-step ones gives startup, loop and recording; `perf record` of one
  recording `harness run` (if `perf` works) splits the loop into the two FMUs' code (model
  calls), the harness's own code (master) and the CSV writing (recording), by shared object
  and symbol.
"""

import argparse
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

REPO = pathlib.Path(__file__).resolve().parents[2]
STOP, STEP = 200.0, 0.01
TIMEOUT = 300  # s, for every child process

LIBCOSIM = """
import sys
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimLogging import log_output_level, CosimLogLevel
from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
log_output_level(CosimLogLevel.ERROR)
ex = CosimExecution.from_ssp_file(sys.argv[1])
if sys.argv[3] == "record":
    obs = CosimObserver.create_time_series()
    ex.add_observer(obs)
    n = 0
    for s in ex.slave_infos():
        for v in ex.slave_variables(s.index):
            # every output of every instance: the columns `harness run` records (record = "outputs")
            if v.causality == CosimVariableCausality.OUTPUT.value:
                obs.start_time_series(s.index, value_reference=v.reference, variable_type=CosimVariableType(v.type))
                n += 1
    print(f"recorded: {n}")
assert ex.simulate_until(int(round(float(sys.argv[2]) * 1e9)))
assert abs(ex.status().current_time * 1e-9 - float(sys.argv[2])) < 1e-6, ex.status().current_time
"""


def timed(cmd, **kw):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT, **kw)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return dt


def scenario(tmp, ssp, stop, record):
    p = tmp / f"bench_{stop:g}_{'rec' if record else 'norec'}.toml"
    rec = 'record = "outputs"' if record else "record = []"
    p.write_text(f'description = "the shipped .ssp, {stop:g} s"\nsystem = "{ssp}"\nstop_time = {stop}\nstep = {STEP}\n{rec}\n')
    return p


def perf_breakdown(harness, sc, out_csv, tmp):
    if shutil.which("perf") is None:
        print("perf: not installed (apt-get install linux-perf): no profile")
        return
    data = tmp / "perf.data"
    r = subprocess.run(["perf", "record", "-F", "20000", "-o", str(data), "--", harness, "run", str(sc), "-o", str(out_csv)],
                       capture_output=True, text=True, timeout=TIMEOUT)
    if r.returncode != 0:
        print(f"perf record failed: {r.stderr.strip()[:300]}")
        return
    by_dso = subprocess.run(["perf", "report", "-i", str(data), "--stdio", "--no-children", "--sort", "dso"],
                            capture_output=True, text=True, timeout=TIMEOUT)
    print("perf profile of one recording `harness run`, by shared object (all samples):")
    for line in by_dso.stdout.splitlines():
        if line.strip() and not line.lstrip().startswith("#"):
            print("  " + line.strip())
    rep = subprocess.run(["perf", "report", "-i", str(data), "--stdio", "--no-children", "--sort", "dso,sym",
                          "--percent-limit", "0.3"], capture_output=True, text=True, timeout=TIMEOUT)
    groups = {"model calls (ehra_plant.so, ehra_controller.so)": 0.0, "master (harness, outside recording)": 0.0,
              "recording (CSV formatting and writing)": 0.0, "startup (unzip, load, XML)": 0.0, "other (libc, kernel, ld.so)": 0.0}
    lines = []
    for line in rep.stdout.splitlines():
        if not line.strip() or line.lstrip().startswith("#") or "%" not in line:
            continue
        parts = line.split()
        try:
            pct = float(parts[0].rstrip("%"))
        except ValueError:
            continue
        dso, sym = parts[1], " ".join(parts[3:])
        lines.append(f"  {pct:6.2f} %  {dso:<24} {sym[:90]}")
        low = sym.lower()
        if dso.startswith("ehra_plant") or dso.startswith("ehra_controller"):
            g = "model calls (ehra_plant.so, ehra_controller.so)"
        elif any(k in low for k in ["csv", "ryu", "write", "fmt::", "format", "flush", "copy_user", "ext4", "vfs_"]):
            g = "recording (CSV formatting and writing)"
        elif any(k in low for k in ["inflate", "zip", "xml", "roxmltree", "quick_xml", "dl_", "do_lookup", "elf", "page_fault", "mmap"]):
            g = "startup (unzip, load, XML)"
        elif dso == "harness":
            g = "master (harness, outside recording)"
        else:
            g = "other (libc, kernel, ld.so)"
        groups[g] += pct
    print("perf profile of one recording `harness run` (samples above 0.3 %):")
    print("\n".join(lines[:40]))
    print("by group (of the samples listed):")
    for g, pct in groups.items():
        print(f"  {pct:6.1f} %  {g}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--harness", default=str(REPO / "target" / "release" / "harness"))
    ap.add_argument("--no-perf", action="store_true")
    args = ap.parse_args()
    fmu_dir = pathlib.Path(os.environ.get("EHRA_FMU_DIR", REPO / "target" / "fmu"))
    ssp = (fmu_dir / "ehra_closed_loop.ssp").resolve()
    assert ssp.is_file(), f"{ssp} is missing: run `cargo xtask package`"
    assert pathlib.Path(args.harness).is_file(), f"{args.harness} is missing: cargo build --release -p harness"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        script = tmp / "libcosim_run.py"
        script.write_text(LIBCOSIM)
        sc_rec, sc_norec = scenario(tmp, ssp, STOP, True), scenario(tmp, ssp, STOP, False)
        sc_one = scenario(tmp, ssp, STEP, False)
        runs = {
            "harness run (records outputs to CSV)": [args.harness, "run", str(sc_rec), "-o", str(tmp / "rec.csv")],
            "harness run (records outputs to Parquet)": [args.harness, "run", str(sc_rec), "-o", str(tmp / "rec.parquet")],
            "harness run (records nothing)": [args.harness, "run", str(sc_norec), "-o", str(tmp / "norec.csv")],
            "harness run, 1 step (startup)": [args.harness, "run", str(sc_one), "-o", str(tmp / "one.csv")],
            "libcosim (time-series observer on every output)": [sys.executable, str(script), str(ssp), str(STOP), "record"],
            "libcosim (no observer)": [sys.executable, str(script), str(ssp), str(STOP), "none"],
            "libcosim, 1 step (startup)": [sys.executable, str(script), str(ssp), str(STEP), "none"],
            "python -c pass (interpreter start)": [sys.executable, "-c", "import libcosimpy.CosimExecution"],
        }
        times = {k: [] for k in runs}
        for cmd in runs.values():  # warm the page cache
            timed(cmd)
        for _ in range(args.rounds):
            for k, cmd in runs.items():
                times[k].append(timed(cmd))
        rows = (tmp / "rec.csv").read_text().count("\n") - 1
        assert rows == round(STOP / STEP) + 1, rows
        # libcosim records as many variables as the harness's CSV has columns besides time
        out = subprocess.run(runs["libcosim (time-series observer on every output)"], capture_output=True, text=True,
                             timeout=TIMEOUT).stdout
        columns = (tmp / "rec.csv").read_text().splitlines()[0].count(",")
        assert f"recorded: {columns}" in out, (out, columns)
        med = {k: statistics.median(v) for k, v in times.items()}
        print(f"{args.rounds} alternating rounds, {round(STOP / STEP)} steps of {STEP} s, whole processes, median [min-max] wall:")
        for k, v in times.items():
            print(f"  {med[k] * 1e3:8.1f} ms [{min(v) * 1e3:.1f}-{max(v) * 1e3:.1f}]  {k}")
        h, hn = med["harness run (records outputs to CSV)"], med["harness run (records nothing)"]
        lc, lcn = med["libcosim (time-series observer on every output)"], med["libcosim (no observer)"]
        hp = med["harness run (records outputs to Parquet)"]
        print(f"ratio libcosim / harness, recording: {lc / h:.2f}x (CSV), {lc / hp:.2f}x (Parquet); "
              f"nothing recorded: {lcn / hn:.2f}x (target >= 5x)")
        start = med["harness run, 1 step (startup)"]
        print(f"harness: startup {start * 1e3:.1f} ms, loop {(hn - start) * 1e3:.1f} ms "
              f"({(hn - start) / round(STOP / STEP) * 1e6:.2f} us/step), recording {(h - hn) * 1e3:.1f} ms")
        lstart = med["libcosim, 1 step (startup)"]
        print(f"libcosim: startup {lstart * 1e3:.1f} ms (Python + libcosimpy import {med['python -c pass (interpreter start)'] * 1e3:.1f} ms), "
              f"loop {(lcn - lstart) * 1e3:.1f} ms ({(lcn - lstart) / round(STOP / STEP) * 1e6:.2f} us/step), observer {(lc - lcn) * 1e3:.1f} ms")
        print(f"loop only (startup subtracted): libcosim / harness {(lcn - lstart) / max(hn - start, 1e-9):.2f}x")
        if not args.no_perf:
            perf_breakdown(args.harness, sc_rec, tmp / "perf.csv", tmp)


if __name__ == "__main__":
    main()
