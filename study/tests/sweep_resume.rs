//! `harness sweep --resume` after a SIGKILL, tested the way it is used: a real `harness-sweep`
//! process is killed (SIGKILL, `Child::kill`) at every point of the table's finish and the
//! report (held there by the test-only `EHRA_SWEEP_TEST_STALL` hook, so each kill lands exactly
//! there), after a random number of rows, and at random times; then `--resume` must exit 0 and
//! write a `runs.csv`, `summary.json` and `report.md` byte-identical to an uninterrupted run's
//! (neither holds a timing: the sweep prints those on stdout), with no partial or temporary table
//! left over. Every kill is of a running process: the child is polled just before it and must
//! still be running, and its exit status must be SIGKILL's (the random kills hold the child at
//! the last point, before `report.md`, so that it cannot finish first and "resume" a completed
//! study). Every child process has a timeout. A 40-run study of 3 s loops keeps it to a few
//! seconds.
//!
//! Seen failing: with `summary.json`'s file list and `report.md`'s plots section leaving out the
//! plots a killed run had already written (`plots::plot_all` skipping existing files), which the
//! `runs.csv` comparison let through; and with the random kills not held at the last point and
//! drawn over three times the run's time, the "still running" assertion fired.
//!
//! Seen failing: with a torn header that was not the start of this study's (written by mistake
//! as "id,law"), resume exited 1 naming the file, as it must; before the fix an empty
//! `runs.partial.csv` (a kill right after it was created) made `--resume` exit 1 with "empty (no
//! header)" (by reading the old code). The ENOENT of issue 18 came from `harness sweep` running
//! `harness-sweep` as a child: a SIGKILL of `harness` orphaned the sweep, which then raced the
//! `--resume` run for the same files; `harness` now execs it (harness/tests/cli.rs checks that).

use std::os::unix::process::ExitStatusExt as _;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::{Rng, SeedableRng};

const BIN: &str = env!("CARGO_BIN_EXE_harness-sweep");
/// No child may take longer than this (a whole uninterrupted run takes about a second).
const CHILD_TIMEOUT: Duration = Duration::from_secs(120);

mod common;

/// The last point the stall hook can hold a sweep at (`summary.json` written, `report.md` not):
/// a random kill of a child held there lands while it runs, wherever the random draw falls.
const LAST_POINT: &str = "summary";

/// A 40-run study (2 laws × 5 payloads × 4 samples) over the 3 s base scenario.
const STUDY: &str = r#"description = "resume after a kill"
scenario = "base.toml"
controllers = ["PID", "HOSMC_EHGO"]
seed = 3
samples = 4

[grid]
"plant.payload_force" = { from = 0.0, to = 1000.0, steps = 5 }

[random]
"plant.beta_e" = { uniform = [1.0e9, 1.7e9] }
"plant.seed" = { integers = [1, 1000] }
"#;

fn sweep_cmd(study: &Path, out: &Path, resume: bool) -> Command {
    let mut c = Command::new(BIN);
    c.args([
        study.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
        "--jobs",
        "2",
    ]);
    if resume {
        c.arg("--resume");
    }
    c.env_remove("EHRA_SWEEP_TEST_STALL");
    c
}

/// Waits for `child` at most [`CHILD_TIMEOUT`]; kills it and fails the test past that.
fn wait_bounded(child: &mut Child, what: &str) -> ExitStatus {
    let t0 = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if t0.elapsed() > CHILD_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running after {CHILD_TIMEOUT:?}, killed");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Runs a sweep to its end (bounded); returns its stderr, failing the test if it did not exit 0.
fn run_ok(mut cmd: Command, what: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let err_path = dir.path().join("stderr");
    cmd.stdout(Stdio::null())
        .stderr(std::fs::File::create(&err_path).unwrap());
    let mut child = cmd.spawn().unwrap();
    let status = wait_bounded(&mut child, what);
    let stderr = std::fs::read_to_string(&err_path).unwrap();
    assert!(status.success(), "{what}: exit {status}: {stderr}");
    stderr
}

/// SIGKILLs `child`, which must still be running: polled just before the kill, and ended by the
/// signal (not by exiting on its own between the poll and the kill).
fn sigkill(child: &mut Child, what: &str) {
    assert!(
        child.try_wait().unwrap().is_none(),
        "{what}: the child had already exited before the kill"
    );
    child.kill().unwrap(); // SIGKILL on Unix
    let s = child.wait().unwrap();
    assert_eq!(
        s.signal(),
        Some(9),
        "{what}: the child was not ended by the SIGKILL but {s}"
    );
}

/// Starts a sweep stalled at `point` and SIGKILLs it there.
fn kill_at_point(study: &Path, out: &Path, point: &str, resume: bool) {
    let mut child = common::spawn_stalled(sweep_cmd(study, out, resume), point, CHILD_TIMEOUT);
    sigkill(&mut child, point);
}

fn rows_in(p: &Path) -> usize {
    std::fs::read(p).map_or(0, |t| t.iter().filter(|&&b| b == b'\n').count().saturating_sub(1))
}

/// What the uninterrupted run wrote, to compare with.
struct Reference {
    files: Vec<(&'static str, Vec<u8>)>,
}

/// The files a resumed run must write byte for byte as the uninterrupted run.
const COMPARED: [&str; 3] = ["runs.csv", "summary.json", "report.md"];

impl Reference {
    fn read(out: &Path) -> Self {
        Self {
            files: COMPARED
                .iter()
                .map(|f| (*f, std::fs::read(out.join(f)).unwrap()))
                .collect(),
        }
    }
}

/// Resumes (bounded) and checks the table, summary and report against the reference, and that
/// nothing is left over.
fn resume_and_check(study: &Path, out: &Path, reference: &Reference, what: &str) {
    run_ok(sweep_cmd(study, out, true), &format!("--resume after {what}"));
    for (name, bytes) in &reference.files {
        let got = std::fs::read(out.join(name)).unwrap_or_else(|e| panic!("{what}: no {name}: {e}"));
        assert!(
            got == *bytes,
            "{what}: the resumed {name} differs from an uninterrupted run's"
        );
    }
    for left in ["runs.partial.csv", "runs.csv.tmp"] {
        assert!(!out.join(left).exists(), "{what}: {left} left over");
    }
}

#[test]
fn resume_after_a_sigkill_anywhere_exits_0_with_the_same_table() {
    let (dir, study) = common::study_dir(STUDY);
    let ref_out = dir.path().join("ref");
    let t0 = Instant::now();
    run_ok(sweep_cmd(&study, &ref_out, false), "the uninterrupted sweep");
    let whole = t0.elapsed();
    let reference = Reference::read(&ref_out);
    assert_eq!(reference.files[0].1.iter().filter(|&&b| b == b'\n').count(), 41);
    // Neither file holds anything that changes from run to run.
    let again = dir.path().join("again");
    run_ok(sweep_cmd(&study, &again, false), "a second uninterrupted sweep");
    let second = Reference::read(&again);
    assert!(reference.files == second.files, "two uninterrupted runs differ");

    // Every point of the finish and the report, in a fresh directory each.
    let points = ["sorting", "sorted", "renamed", "table", "plots", "summary"];
    for point in points {
        let out = dir.path().join(format!("at_{point}"));
        kill_at_point(&study, &out, point, false);
        resume_and_check(&study, &out, &reference, point);
    }
    // Killed twice: in the report, then again in the resumed run's rename.
    let out = dir.path().join("twice");
    kill_at_point(&study, &out, "plots", false);
    kill_at_point(&study, &out, "sorted", true);
    resume_and_check(&study, &out, &reference, "two kills");

    // An empty partial table (a kill right after it was created) and a torn header.
    for (name, text) in [("empty", String::new()), ("torn_header", "run,law".to_string())] {
        let out = dir.path().join(name);
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("runs.partial.csv"), text).unwrap();
        resume_and_check(&study, &out, &reference, name);
    }

    // Random points: after a random number of rows, and at a random time of the whole run.
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos() as u64;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    for k in 0..3 {
        let rows = 1 + (rng.next_u64() % 38) as usize;
        let out = dir.path().join(format!("rows_{k}"));
        let partial = out.join("runs.partial.csv");
        let mut child = sweep_cmd(&study, &out, false)
            .env("EHRA_SWEEP_TEST_STALL", LAST_POINT)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let t = Instant::now();
        while rows_in(&partial) < rows && child.try_wait().unwrap().is_none() {
            assert!(t.elapsed() < CHILD_TIMEOUT, "seed {seed}: no rows appear");
            std::thread::sleep(Duration::from_micros(200));
        }
        let what = format!("{rows} rows (seed {seed})");
        sigkill(&mut child, &what);
        resume_and_check(&study, &out, &reference, &what);
    }
    for k in 0..3 {
        let at = whole.mul_f64((rng.next_u64() % 1000) as f64 / 1000.0);
        let out = dir.path().join(format!("time_{k}"));
        let mut child = sweep_cmd(&study, &out, false)
            .env("EHRA_SWEEP_TEST_STALL", LAST_POINT)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(at);
        let what = format!("{at:?} of {whole:?} (seed {seed})");
        sigkill(&mut child, &what);
        resume_and_check(&study, &out, &reference, &what);
    }
}
