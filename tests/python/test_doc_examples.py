"""Every command and code example in the project's Markdown runs, so none rots.

Each tracked `*.md` file (README.md, docs/, the crates' READMEs) is read for fenced blocks:

- ```sh / ```bash blocks run as one bash script each (`set -euo pipefail`), in a sandbox folder
  that looks like the repository to the example: `scenarios/` and `studies/` copied (the
  scenarios' `../target/fmu/` pointed at the FMUs under test), `target/fmu` and `target/release`
  linked to the packaged FMUs and the release binaries, `harness` and the venv's `fmpy`/`python`
  first on PATH, and `cargo` run from the repository root, as a user types it there.
- ```python blocks of one file run in order as one script (a later block may use an earlier
  block's imports, as a reader does), with the venv's Python, in the same sandbox.
- ```rust blocks are the crates' doc tests (`cargo test --doc`), not run here.

A few commands are not run here because the suite runs them as its own steps, or because they
need other hosts or would overwrite what the suite is testing; `NOT_RUN` lists each with where it
is covered. A listed pattern that no longer matches any example fails, so the list cannot go
stale.
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

from conftest import REPO_ROOT, fmu_dir, harness_bin

# (regex on one command line, why it is not run here). Matched against each command with its
# comment removed.
NOT_RUN = [
    (r"^cargo xtask test\b", "the suite itself"),
    (r"^cargo xtask package( --platform linux64(,aarch64-linux)?)?$", "step 4 of the suite (every platform); rerun here it would repack target/fmu mid-suite"),
    (r"^cargo xtask golden$", "it rewrites the committed golden files; xtask's golden-file test checks they equal what it would write"),
    (r"^cargo xtask sweep$", "every shipped study (over 5,000 runs, minutes); studies/README.md runs `cargo xtask sweep STUDY`, which is the same code for one study"),
    (r"^cargo xtask work-precision$", "minutes of reference solves; tests/tests/solver_work_precision.rs runs the study's code on the guarded cases"),
    (r"^cargo xtask wine-check$", "step 8 of the suite"),
    (r"^cargo xtask fmi3-check$", "step 9 of the suite"),
    (r"^python -m venv \.venv && \.venv/bin/pip install \./python$", "scripts/setup_venv.sh (step 2) builds and installs the wheel"),
    (r"^\.venv/bin/pip install \"\./python\[dask\]\"$", "scripts/setup_venv.sh (step 2) installs dask[distributed]"),
    (r"^pip install ehra_harness-.*\.whl", "tests/python/test_python_wheel.py installs the wheel into a fresh venv"),
    (r"^dask (scheduler|worker)\b", "a server on another host; the Dask path runs on a LocalCluster in tests/python/test_python_sweep.py"),
    (r"--scheduler tcp://scheduler-host:8786", "needs a scheduler on another host; test_python_sweep.py::test_the_command_line_form runs this form on a LocalCluster"),
]

PYTHON_NOT_RUN = [
    (r"client=\"tcp://scheduler-host:8786\"", "needs a scheduler on another host; test_python_sweep.py::test_the_scheduler_address_works_too passes an address"),
]

FENCE = re.compile(r"^```([\w-]*)[^\n]*\n(.*?)^```", re.M | re.S)


def markdown_files():
    out = subprocess.run(
        ["git", "ls-files", "*.md"], cwd=REPO_ROOT, capture_output=True, text=True, timeout=60, check=True
    ).stdout.split()
    files = [REPO_ROOT / f for f in out]
    assert any(f.name == "README.md" and f.parent == REPO_ROOT for f in files), out
    return files


def blocks(path, langs):
    return [body for lang, body in FENCE.findall(path.read_text()) if lang in langs]


def commands(script):
    """The script's command lines: continuations joined, comments and blank lines left out."""
    joined = re.sub(r"\\\n\s*", " ", script)
    out = []
    for line in joined.split("\n"):
        code = re.sub(r"(^|\s)#.*$", "", line).strip()
        if code:
            out.append(code)
    return out


def not_run_reason(command, table):
    for pattern, why in table:
        if re.search(pattern, command):
            return pattern, why
    return None


def filter_script(script):
    """The script without the lines NOT_RUN names (each such line replaced by a note)."""
    joined = re.sub(r"\\\n\s*", " ", script)
    kept = []
    for line in joined.split("\n"):
        code = re.sub(r"(^|\s)#.*$", "", line).strip()
        hit = not_run_reason(code, NOT_RUN) if code else None
        if hit:
            kept.append(f": not run here: {hit[1]!r}")
        else:
            kept.append(line)
    return "\n".join(kept)


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory):
    """A folder that looks like the repository to the examples (see the module's doc)."""
    box = tmp_path_factory.mktemp("doc-examples")
    fmus = fmu_dir().resolve()
    for d in ["scenarios", "studies"]:
        shutil.copytree(REPO_ROOT / d, box / d)
    for toml in (box / "scenarios").rglob("*.toml"):
        toml.write_text(toml.read_text().replace("../target/fmu/", f"{fmus}/"))
    (box / "target").mkdir()
    (box / "target" / "fmu").symlink_to(fmus)
    (box / "target" / "release").symlink_to(harness_bin().resolve().parent)
    return box


def environment():
    venv_bin = pathlib.Path(sys.executable).parent
    env = dict(os.environ)
    env["PATH"] = f"{harness_bin().resolve().parent}{os.pathsep}{venv_bin}{os.pathsep}{env['PATH']}"
    env["REPO_ROOT"] = str(REPO_ROOT)
    return env


def run_bash(script, cwd, timeout):
    prelude = 'set -euo pipefail\ncargo() { (cd "$REPO_ROOT" && command cargo "$@"); }\n'
    return subprocess.run(
        ["bash", "-c", prelude + script], cwd=cwd, env=environment(), capture_output=True, text=True, timeout=timeout
    )


def shell_cases():
    return [
        pytest.param(path, i, id=f"{path.relative_to(REPO_ROOT)}#sh{i + 1}")
        for path in markdown_files()
        for i, _ in enumerate(blocks(path, {"sh", "bash"}))
    ]


def python_cases():
    return [
        pytest.param(path, id=str(path.relative_to(REPO_ROOT)))
        for path in markdown_files()
        if blocks(path, {"python"})
    ]



@pytest.mark.parametrize("path,index", shell_cases())
def test_shell_example_runs(path, index, sandbox):
    script = blocks(path, {"sh", "bash"})[index]
    runnable = filter_script(script)
    r = run_bash(runnable, sandbox, timeout=280)
    assert r.returncode == 0, (
        f"{path.relative_to(REPO_ROOT)}, shell block {index + 1} failed ({r.returncode}):\n{script}\n"
        f"--- stdout\n{r.stdout[-3000:]}\n--- stderr\n{r.stderr[-3000:]}"
    )


@pytest.mark.parametrize("path", python_cases())
def test_python_example_runs(path, sandbox):
    code = "\n".join(blocks(path, {"python"}))
    kept = []
    for line in code.split("\n"):
        hit = not_run_reason(line, PYTHON_NOT_RUN)
        indent = line[: len(line) - len(line.lstrip())]
        kept.append(f"{indent}pass  # not run here: {hit[1]}" if hit else line)
    script = sandbox / f"example_{path.parent.name}_{path.stem}.py"
    script.write_text("\n".join(kept))
    r = subprocess.run(
        [sys.executable, str(script)], cwd=sandbox, env=environment(), capture_output=True, text=True, timeout=280
    )
    assert r.returncode == 0, (
        f"{path.relative_to(REPO_ROOT)}: its Python examples failed ({r.returncode}):\n{code}\n"
        f"--- stdout\n{r.stdout[-3000:]}\n--- stderr\n{r.stderr[-3000:]}"
    )


def test_every_not_run_entry_still_matches_an_example():
    """An entry of NOT_RUN that matches no example any more is stale: the list must shrink with
    the docs (read from the files, so it does not depend on which tests ran before)."""
    lines = [c for p in markdown_files() for b in blocks(p, {"sh", "bash"}) for c in commands(b)]
    py = [line for p in markdown_files() for b in blocks(p, {"python"}) for line in b.split("\n")]
    for pattern, why in NOT_RUN:
        assert any(re.search(pattern, c) for c in lines), f"NOT_RUN entry {pattern!r} ({why}) matches no example"
    for pattern, why in PYTHON_NOT_RUN:
        assert any(re.search(pattern, c) for c in py), f"PYTHON_NOT_RUN entry {pattern!r} ({why}) matches no example"


def test_the_readme_shows_the_two_commands():
    """The README's contract: `cargo xtask paper` and `cargo xtask test` are its first commands."""
    first = commands(blocks(REPO_ROOT / "README.md", {"sh"})[0])
    assert first[:2] == ["cargo xtask paper", "cargo xtask test"], first


LINK = re.compile(r"\]\(([^)\s]+)\)")


def slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[`*_]", "", heading.strip().lower())
    return re.sub(r"\s", "-", re.sub(r"[^\w\- ]", "", text))


def test_every_relative_link_resolves():
    """Every relative link in the Markdown names a file that exists, and an anchor into a
    Markdown file names one of its headings (the README's reference material moved into docs/:
    a link left pointing at the old place fails here)."""
    broken = []
    for path in markdown_files():
        text = FENCE.sub("", path.read_text())
        for url in LINK.findall(text):
            if re.match(r"[a-z]+:", url):
                continue
            target, _, anchor = url.partition("#")
            dest = (path.parent / target).resolve() if target else path
            if not dest.exists():
                broken.append(f"{path.relative_to(REPO_ROOT)}: {url} (no such file)")
                continue
            if anchor and dest.suffix == ".md":
                anchors = {slug(h) for h in re.findall(r"^#+ (.*)$", FENCE.sub("", dest.read_text()), re.M)}
                if anchor not in anchors:
                    broken.append(f"{path.relative_to(REPO_ROOT)}: {url} (no heading #{anchor})")
    assert not broken, "broken links:\n  " + "\n  ".join(broken)


def test_no_internal_issue_numbers_in_the_docs():
    """User-facing documentation names features, not the tracker's issue numbers."""
    hits = [
        f"{p.relative_to(REPO_ROOT)}:{n}: {line.strip()}"
        for p in markdown_files()
        for n, line in enumerate(p.read_text().split("\n"), 1)
        if re.search(r"\b[Ii]ssues? \d+|\bitem \d+\b", line)
    ]
    assert not hits, "\n".join(hits)
