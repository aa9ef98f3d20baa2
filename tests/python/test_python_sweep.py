"""The Python package's `sweep` against the `harness sweep` command: locally and on a real Dask
LocalCluster with two worker processes, a 200-run study gives exactly the command's runs.csv; a
worker process killed in the middle costs at most its chunk in flight (and a chunk it had just
finished whose rows had not reached the client yet), which Dask runs again, and the table is still
complete and identical; a worker that stops answering (SIGSTOP) makes the sweep fail after its
stall timeout, naming the chunks it held and what the scheduler says of them, and the sweep
resumes from there; a bad study file raises with file:line."""

import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import pytest

import distributed  # both installed by scripts/setup_venv.sh
import ehra_harness

from conftest import REPO_ROOT, harness_bin, scenario_copy
from ehra_harness.sweep import EVENT_TOPIC

CHUNK = 5
# The stall timeout of the SIGSTOP test: far above one 5-run chunk (~50 ms, ~1 s under load) and
# a fresh worker's first chunk (unpacking the bundle, loading the FMUs: it took over 6 s at load
# 17, just after the kill test's nanny restart, and the stall was reported with 32 chunks queued).
STALL = 20.0


def sweep_cmd() -> list:
    """`harness sweep` as the CLI runs it: harness-sweep next to the harness under test (never
    `cargo run`, which can wait on cargo's build lock with its message hidden)."""
    exe = harness_bin().parent / "harness-sweep"
    assert exe.is_file(), f"{exe} is missing: `cargo build --release -p ehra-study`"
    return [str(exe)]


STUDY = """description = "Python/Dask test: 5 payloads x 2 frequencies x 5 draws x 4 laws = 200 runs"
scenario = "S1.toml"
controllers = ["PID", "SMC", "SMC_EHGO", "HOSMC_EHGO"]
seed = 3
samples = 5

[grid]
"plant.payload_force" = { from = 0.0, to = 2000.0, steps = 5 }
"controller.ref_frequency" = [0.1, 0.4]

[random]
"plant.beta_e" = { uniform = [1.0e9, 1.7e9] }
"plant.T_c" = { uniform = [0.0, 2.0] }
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> pathlib.Path:
    """The study file, next to a copy of S1 whose system is the .ssp under test."""
    d = tmp_path_factory.mktemp("study")
    scenario_copy("S1", d)
    path = d / "dask200.toml"
    path.write_text(STUDY)
    return path


@pytest.fixture(scope="module")
def cli_table(study, tmp_path_factory) -> bytes:
    out = tmp_path_factory.mktemp("cli")
    cmd = sweep_cmd() + [str(study), "-o", str(out), "-q"]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO_ROOT, timeout=240)
    assert r.returncode == 0, f"{' '.join(cmd)} failed:\n{r.stderr}"
    table = (out / "runs.csv").read_bytes()
    assert table.count(b"\n") == 201
    return table


@pytest.fixture(scope="module")
def cluster():
    """Two worker processes with one thread each; the scheduler holds a worker to one task at
    a time, so a killed worker had exactly one chunk in flight."""
    import dask

    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        with distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as c, distributed.Client(c) as client:
            yield c, client


def test_local_sweep_equals_the_cli(study, cli_table, tmp_path):
    res = ehra_harness.sweep(study, out=tmp_path, jobs=1)
    assert res["computed"] == 200
    assert pathlib.Path(res["runs_csv"]).read_bytes() == cli_table
    assert (tmp_path / "summary.json").is_file() and (tmp_path / "report.md").is_file()
    # the table as pandas reads it: one row per run, in run order, the laws and numbers typed
    pd = pytest.importorskip("pandas", reason="run scripts/setup_venv.sh: pandas is in the requirements")
    df = pd.read_csv(res["runs_csv"])
    header = cli_table.decode().splitlines()[0].split(",")
    assert list(df.columns) == [h.strip('"') for h in header]
    assert len(df) == 200 and list(df["run"]) == list(range(200))
    assert set(df["law"]) == {"pid", "smc", "smc_ehgo", "hosmc_ehgo"} and (df["status"] == "ok").all()
    assert df["rms_error"].dtype == float and (df["rms_error"] > 0).all()
    assert list(df.groupby("law").size()) == [50] * 4


def test_dask_sweep_equals_the_cli(study, cli_table, cluster, tmp_path):
    _, client = cluster
    assert len(client.nthreads()) == 2
    res = ehra_harness.sweep(study, client=client, out=tmp_path, chunk_size=CHUNK)
    assert res["computed"] == 200 and res["chunks"] == 200 // CHUNK
    assert (tmp_path / "runs.csv").read_bytes() == cli_table
    assert (tmp_path / "report.md").is_file() and res["plots"]
    # both worker processes took part
    starts = [m for _, m in client.get_events(EVENT_TOPIC) if m["event"] == "start"]
    assert len({m["pid"] for m in starts}) == 2


def test_the_scheduler_address_works_too(study, cli_table, cluster, tmp_path, monkeypatch):
    c, client = cluster
    # The fixture's `with Client(...)` made that client the current default of this thread, and
    # the sweep makes a second client from the address. It must wait for its futures on its own
    # client: Dask's default client (what `as_completed` without `loop=` uses) is the fixture's,
    # whose event loop misses wake-ups set from the other client's thread, and the sweep hung
    # forever now and then. So asking for the default client (as `as_completed`, `wait` and
    # `Client.current` do) is an error here: with `as_completed(futures)` this raised at once.
    import distributed.client

    assert distributed.default_client() is client

    def no_default_client(c=None):
        raise AssertionError("the sweep asked for Dask's default client")

    monkeypatch.setattr(distributed.client, "default_client", no_default_client)
    res = ehra_harness.sweep(study, client=c.scheduler_address, out=tmp_path)
    assert (tmp_path / "runs.csv").read_bytes() == cli_table
    assert res["chunks"] > 2


def rows_in(out: pathlib.Path) -> int:
    try:
        return max(0, (out / "runs.partial.csv").read_bytes().count(b"\n") - 1)
    except FileNotFoundError:
        return 0


def test_a_killed_worker_costs_at_most_its_chunk(study, cli_table, cluster, tmp_path):
    c, client = cluster
    pids = client.run(os.getpid)  # worker address -> process id
    victim_addr, victim = sorted(pids.items())[0]
    seen_before = len(client.get_events(EVENT_TOPIC))
    killed = {}

    def kill_in_the_middle():
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            n = rows_in(tmp_path)
            if n >= 40:
                killed["rows"] = n
                os.kill(victim, signal.SIGKILL)
                return
            time.sleep(0.005)

    t = threading.Thread(target=kill_in_the_middle)
    t.start()
    res = ehra_harness.sweep(study, client=client, out=tmp_path, chunk_size=CHUNK)
    t.join()
    assert "rows" in killed, "the study ended before the worker could be killed"
    assert killed["rows"] < 200, "the kill did not happen in the middle of the study"
    # the process is gone, and the nanny started a fresh one
    assert victim not in client.run(os.getpid).values()
    # complete and identical
    assert res["computed"] == 200
    assert (tmp_path / "runs.csv").read_bytes() == cli_table
    # what it cost: the chunks started more than once are at most the one the victim was running
    events = [m for _, m in client.get_events(EVENT_TOPIC)[seen_before:]]
    starts = {}
    for m in events:
        if m["event"] == "start":
            starts.setdefault(m["first"], []).append(m["pid"])
    assert len(starts) == 200 // CHUNK
    rerun = {first: p for first, p in starts.items() if len(p) > 1}
    # The chunk the victim was running; and if it had just finished one whose rows were still on
    # their way to the client (a Dask result lives on its worker until fetched), that one too.
    assert len(rerun) <= 2, f"chunks run twice: {rerun}"
    for first, p in rerun.items():
        assert p[0] == victim and victim not in p[1:], f"chunk {first}: {p}"
    assert sum(len(p) for p in starts.values()) * CHUNK <= 200 + 2 * CHUNK
    # the victim did take part before it was killed (the kill was not of an idle bystander)
    assert any(victim in p for p in starts.values()), victim_addr


def test_a_stopped_worker_is_a_stall_that_names_its_chunks(study, cli_table, cluster, tmp_path):
    """SIGSTOP one worker process mid-sweep: it holds its chunk (and maybe one finished result)
    and answers nothing, while the scheduler keeps it. The other worker computes the rest; then no
    result comes for STALL seconds, and the sweep fails naming the stopped worker's chunks,
    instead of waiting forever. Run again with resume=True, it computes only those."""
    c, client = cluster
    pids = client.run(os.getpid)  # worker address -> process id
    victim_addr, victim = sorted(pids.items())[0]
    stopped = {}

    def stop_in_the_middle():
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            n = rows_in(tmp_path)
            if n >= 40:
                os.kill(victim, signal.SIGSTOP)
                stopped["rows"] = n
                return
            time.sleep(0.005)

    t = threading.Thread(target=stop_in_the_middle)
    t0 = time.monotonic()
    t.start()
    try:
        with pytest.raises(ehra_harness.SweepStalled) as e:
            ehra_harness.sweep(study, client=client, out=tmp_path, chunk_size=CHUNK, stall_timeout=STALL)
        waited = time.monotonic() - t0
    finally:
        t.join()
        os.kill(victim, signal.SIGCONT)
    assert "rows" in stopped and stopped["rows"] < 200, stopped
    assert STALL <= waited < STALL + 90, waited
    msg = str(e.value)
    outstanding = e.value.outstanding
    # the running chunk, and a finished one whose result could not be fetched from it
    assert 1 <= len(outstanding) <= 2, msg
    for key, info in outstanding.items():
        assert key in msg and info["worker"] == victim_addr, msg
        assert info["state"] in ("processing", "memory"), msg
        assert info["last_heartbeat_s"] >= STALL / 2, msg
        assert f"runs {info['runs'][0]}..{info['runs'][-1]}" in msg, msg
    assert victim_addr in msg and f"{STALL:g} s (stall_timeout)" in msg and "resume=True" in msg, msg
    # every other chunk's rows arrived and are kept
    missing = sum(len(info["runs"]) for info in outstanding.values())
    assert rows_in(tmp_path) == 200 - missing
    assert isinstance(e.value, ehra_harness.HarnessError)

    res = ehra_harness.sweep(study, client=client, out=tmp_path, chunk_size=CHUNK, resume=True)
    assert res["computed"] == missing
    assert (tmp_path / "runs.csv").read_bytes() == cli_table


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), "60", True])
def test_a_bad_stall_timeout_is_refused(study, tmp_path, bad):
    with pytest.raises(ValueError, match=r"stall_timeout must be a positive number of seconds"):
        ehra_harness.sweep(study, client="tcp://127.0.0.1:1", out=tmp_path / "out", stall_timeout=bad)
    assert not (tmp_path / "out").exists()


def test_bad_study_file_raises_with_file_and_line(study, tmp_path):
    bad = tmp_path / "bad.toml"
    text = STUDY.replace("samples = 5", "samples = 5\nsamplse = 3").replace('scenario = "S1.toml"', f'scenario = "{study.parent / "S1.toml"}"')
    bad.write_text(text)
    line = text.splitlines().index("samplse = 3") + 1
    with pytest.raises(ehra_harness.HarnessError, match=rf"bad\.toml:{line}"):
        ehra_harness.sweep(bad, out=tmp_path / "out")
    # the same on the Dask path: refused before any task is submitted
    with pytest.raises(ehra_harness.HarnessError, match=rf"bad\.toml:{line}"):
        ehra_harness.sweep(bad, client="tcp://127.0.0.1:1", out=tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_dask_sweep_resumes_an_interrupted_table(study, cli_table, cluster, tmp_path):
    _, client = cluster
    # an interrupted study: the header, 50 complete rows (any order) and a torn last line
    lines = cli_table.decode().splitlines(keepends=True)
    kept = lines[1:51]
    (tmp_path / "runs.partial.csv").write_text(lines[0] + "".join(reversed(kept)) + lines[51][:20])
    with pytest.raises(ehra_harness.HarnessError, match="resume"):
        ehra_harness.sweep(study, client=client, out=tmp_path)
    res = ehra_harness.sweep(study, client=client, out=tmp_path, resume=True)
    assert res["computed"] == 150
    assert (tmp_path / "runs.csv").read_bytes() == cli_table


def test_the_command_line_form(study, cli_table, cluster, tmp_path):
    c, _ = cluster
    cmd = [sys.executable, "-m", "ehra_harness", "sweep", str(study), "--scheduler", c.scheduler_address,
           "-o", str(tmp_path), "--chunk-size", "20", "-q"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr
    assert "200 runs computed" in r.stdout and "10 chunks" in r.stdout, r.stdout
    assert (tmp_path / "runs.csv").read_bytes() == cli_table
    bad = subprocess.run([sys.executable, "-m", "ehra_harness", "sweep", str(tmp_path / "missing.toml")],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 1 and "missing.toml" in bad.stderr
