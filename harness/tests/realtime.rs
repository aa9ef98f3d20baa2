//! `harness run --real-time`: the run takes at least the simulated time divided by the factor,
//! its report counts the CSV's rows, an FMU slower than its step makes every step an overrun,
//! `--overrun fail` stops naming the first late point, `--overrun skip` does not rush to catch
//! up, and Ctrl-C stops at a communication point with the CSV complete up to there
//! (`*.incomplete.csv`). Only lower bounds on wall time are asserted (a loaded machine makes a
//! run slower, never faster), so none of this is a timed test.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;
use foreign_fmus::{STIFF_DECAY, STIFF_DECAY_SLOW, TestFmu};

/// A one-FMU system (instance `decay`) and a scenario of `stop` s in 10 ms steps.
fn system(dir: &Path, fmu: &TestFmu, stop: f64) -> PathBuf {
    let p = dir.join("decay.fmu");
    fmu.write_with(&p, fmu.model_description).unwrap();
    let ssd = write_ssd(dir, "sys.ssd", &[("decay", &p)], &[]);
    write_scenario(
        dir,
        "s.toml",
        &ssd,
        &format!("stop_time = {stop}\nstep = 0.01\nrecord = [\"decay.x\"]"),
    )
}

fn report(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn rows(path: &Path) -> usize {
    read_csv(path).1.len()
}

/// Seen failing with the deadlines taken as k·h·F instead of k·h/F (factor 10 then took 20 s),
/// and with no wait at all (both runs took milliseconds).
#[test]
fn a_paced_run_takes_at_least_the_simulated_time_over_the_factor() {
    let dir = tempfile::tempdir().unwrap();
    let sc = system(dir.path(), &STIFF_DECAY, 2.0);
    for factor in [1.0, 10.0] {
        let t = Instant::now();
        let run = harness(
            &[
                "run",
                sc.to_str().unwrap(),
                "-o",
                "out.csv",
                "--real-time",
                "--real-time-factor",
                &factor.to_string(),
            ],
            dir.path(),
        );
        let wall = t.elapsed().as_secs_f64();
        assert!(run.out.status.success(), "{}", run.stderr());
        assert!(
            wall >= 2.0 / factor,
            "factor {factor}: the run took {wall} s, less than 2 s / {factor}"
        );
        let r = report(&dir.path().join("out.realtime.json"));
        let n = rows(&dir.path().join("out.csv"));
        assert_eq!(n, 201);
        assert_eq!(r["points"].as_u64().unwrap() as usize, n, "{r}");
        assert_eq!(r["steps"].as_u64().unwrap() as usize, n - 1, "{r}");
        assert_eq!(r["real_time_factor"].as_f64().unwrap(), factor);
        let wall_s = r["wall_s"].as_f64().unwrap();
        assert!(wall_s >= 2.0 / factor, "{r}");
        // The last point went on at its deadline, 2 s / factor after the first, plus its own
        // lateness: not later (with `continue`, whatever the load).
        let max_late = r["lateness_s"]["max"].as_f64().unwrap();
        assert!(wall_s <= 2.0 / factor + max_late + 1e-6, "{r}");
        let achieved = r["achieved_real_time_factor"].as_f64().unwrap();
        assert!(
            achieved <= factor && achieved > 0.0,
            "factor {factor}: achieved {achieved} (never faster than asked)"
        );
        for q in ["p50", "p99", "p99_9", "max"] {
            assert!(r["lateness_s"][q].as_f64().unwrap() >= 0.0, "{r}");
        }
        assert!(
            run.stdout().contains("lateness p50") && run.stdout().contains("achieved factor"),
            "{}",
            run.stdout()
        );
    }
}

/// An FMU sleeping 20 ms in each 10 ms step: every step overruns; with `continue` the lateness
/// grows by ≈ 10 ms a step, with `skip` it does not. Seen failing with overruns not counted, and
/// with `skip` moving no deadline (as `continue`).
#[test]
fn an_fmu_slower_than_its_step_makes_every_step_an_overrun() {
    let dir = tempfile::tempdir().unwrap();
    let sc = system(dir.path(), &STIFF_DECAY_SLOW, 0.2);
    let mut max_late = Vec::new();
    for policy in ["continue", "skip"] {
        let run = harness(
            &[
                "run",
                sc.to_str().unwrap(),
                "-o",
                "out.csv",
                "--real-time",
                "--overrun",
                policy,
            ],
            dir.path(),
        );
        assert!(run.out.status.success(), "{}", run.stderr());
        let r = report(&dir.path().join("out.realtime.json"));
        let n = rows(&dir.path().join("out.csv"));
        assert_eq!(n, 21);
        assert_eq!(r["points"].as_u64().unwrap() as usize, n, "{r}");
        assert_eq!(
            r["overruns"].as_u64().unwrap(),
            20,
            "{policy}: every step late: {r}"
        );
        assert_eq!(r["overruns"], r["steps"], "{r}");
        assert_eq!(r["first_overrun"]["point"].as_u64(), Some(1), "{r}");
        assert!(r["min_slack_s"].as_f64().unwrap() < 0.0, "{r}");
        // Each step sleeps at least 20 ms: at least 10 ms late at the first point.
        assert!(r["first_overrun"]["late_s"].as_f64().unwrap() >= 0.0099, "{r}");
        max_late.push(r["lateness_s"]["max"].as_f64().unwrap());
    }
    // continue: point 20 comes ≥ 20 × 20 ms after the start, due at 200 ms: ≥ 200 ms late.
    assert!(max_late[0] >= 0.199, "continue: {max_late:?}");
    // skip: each point is due one period after the slot the late one was moved to: the lateness
    // is the step's own excess (≈ 10-20 ms), not the sum of all before it.
    assert!(
        max_late[1] < max_late[0] / 2.0,
        "skip catches nothing up: {max_late:?}"
    );
}

/// Seen failing with `fail` treated as `continue` (exit 0, a complete out.csv).
#[test]
fn overrun_fail_exits_non_zero_naming_the_first_late_step() {
    let dir = tempfile::tempdir().unwrap();
    let sc = system(dir.path(), &STIFF_DECAY_SLOW, 0.2);
    let run = harness(
        &[
            "run",
            sc.to_str().unwrap(),
            "-o",
            "out.csv",
            "--real-time",
            "--overrun",
            "fail",
        ],
        dir.path(),
    );
    run.assert_failed_cleanly("--overrun fail");
    run.assert_stderr_has(
        "--overrun fail",
        &[
            "real-time overrun: communication point 1 (t = 0.01 s) was reached",
            "the step from t = 0 s took longer than its 10.000 ms of wall time",
            "out.incomplete.csv",
        ],
    );
    assert!(!dir.path().join("out.csv").exists());
    assert_eq!(
        rows(&dir.path().join("out.incomplete.csv")),
        1,
        "only t = 0 was recorded"
    );
    let r = report(&dir.path().join("out.realtime.json"));
    assert_eq!(r["overruns"].as_u64(), Some(1), "{r}");
    assert_eq!(r["first_overrun"]["point"].as_u64(), Some(1), "{r}");
}

#[test]
fn the_options_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let sc = system(dir.path(), &STIFF_DECAY, 0.1);
    let run = harness(
        &[
            "run",
            sc.to_str().unwrap(),
            "--real-time",
            "--real-time-factor",
            "0",
        ],
        dir.path(),
    );
    run.assert_failed_cleanly("factor 0");
    run.assert_stderr_has("factor 0", &["--real-time-factor must be a positive number"]);
    // A factor without --real-time would be ignored silently: refused.
    let run = harness(
        &["run", sc.to_str().unwrap(), "--real-time-factor", "2"],
        dir.path(),
    );
    assert!(!run.out.status.success());
    run.assert_stderr_has("factor alone", &["--real-time"]);
    // Without --real-time no report is written.
    let run = harness(&["run", sc.to_str().unwrap(), "-o", "plain.csv"], dir.path());
    assert!(run.out.status.success(), "{}", run.stderr());
    assert!(!dir.path().join("plain.realtime.json").exists());
}

/// Ctrl-C (SIGINT) half a second into a 2 s real-time run: the harness stops at the next
/// communication point, every row before it is in `out.incomplete.csv` (t = 0, 0.01, … without
/// a gap), there is no `out.csv`, and the report counts those rows. Seen failing with the handler
/// not installed (the process died of SIGINT, exit status without a code, no CSV renamed).
#[test]
fn ctrl_c_stops_at_the_next_communication_point() {
    let dir = tempfile::tempdir().unwrap();
    let sc = system(dir.path(), &STIFF_DECAY, 2.0);
    let tmp = tempfile::tempdir_in(dir.path()).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["run", sc.to_str().unwrap(), "-o", "out.csv", "--real-time"])
        .current_dir(dir.path())
        .env("TMPDIR", tmp.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run is under way (its CSV exists), then half a second more.
    let t = Instant::now();
    while !dir.path().join("out.csv").exists() && t.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status =
        child_timeout::wait_or_kill(&mut child, "harness run --real-time", Duration::from_secs(60)).unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(
        status.code(),
        Some(1),
        "an error exit, not death by SIGINT: {err}"
    );
    assert!(
        err.contains("interrupted (Ctrl-C) before the communication point"),
        "{err}"
    );
    assert!(!dir.path().join("out.csv").exists());
    let got = read_csv(&dir.path().join("out.incomplete.csv")).1;
    assert!(got.len() > 10 && got.len() < 201, "{} rows", got.len());
    for (k, r) in got.iter().enumerate() {
        assert!((r[0] - k as f64 * 0.01).abs() < 1e-12, "row {k}: {r:?}");
    }
    let r = report(&dir.path().join("out.realtime.json"));
    assert_eq!(r["points"].as_u64().unwrap() as usize, got.len(), "{r}");
}
