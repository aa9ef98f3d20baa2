//! Issue 5, harness side, case 2: FMUs that misbehave mid-run. The test-only crate `fault-fmu`
//! provides them: `libfault_fmu.so` (safe Rust through `fmi2::export_fmu!`; cargo builds it next to
//! this test binary because `fault-fmu` is a dev-dependency) and `percent_n_fmu.so` (raw C,
//! compiled by that crate's build script), packaged into `.fmu` archives here.
//!
//! For each fault: `harness run` exits with code 1 (no crash), the error names the instance, the
//! FMU file, the time and the FMU's last message, the rows computed before the failure are on
//! disk in `*.incomplete.csv` (and no complete-looking `*.csv`), and the temp dir is clean.

mod common;

use std::path::{Path, PathBuf};

use common::*;

/// `libfault_fmu.so`, built by cargo beside the test binaries (target/<profile>/deps/).
fn fault_fmu_so() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let so = exe.parent().unwrap().join("libfault_fmu.so");
    assert!(
        so.is_file(),
        "{} is missing (fault-fmu is a dev-dependency)",
        so.display()
    );
    so
}

/// Zip `fault.fmu` into `dir` from the built library and the rendered model description.
fn package_fault_fmu(dir: &Path) -> PathBuf {
    let p = dir.join("fault.fmu");
    let so = std::fs::read(fault_fmu_so()).unwrap();
    write_zip(
        &p,
        &[
            (
                "modelDescription.xml",
                fault_fmu::model_description_xml().as_bytes(),
            ),
            ("binaries/linux64/fault_fmu.so", &so),
        ],
    );
    p
}

fn package_percent_n_fmu(dir: &Path) -> PathBuf {
    let p = dir.join("percent_n.fmu");
    let so = std::fs::read(fault_fmu::PERCENT_N_FMU_SO).unwrap();
    write_zip(
        &p,
        &[
            (
                "modelDescription.xml",
                fault_fmu::PERCENT_N_MODEL_DESCRIPTION.as_bytes(),
            ),
            ("binaries/linux64/percent_n_fmu.so", &so),
        ],
    );
    p
}

/// Two instances of the fault FMU: `steady` (no fault) and `faulty` (`kind` at t = 0.5 s);
/// 1 s in steps of 0.01 s. Returns the run and the directory.
fn run_fault(kind: i32) -> (Run, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let fmu = package_fault_fmu(dir.path());
    let ssd = write_ssd(dir.path(), "sys.ssd", &[("steady", &fmu), ("faulty", &fmu)], &[]);
    let sc = write_scenario(
        dir.path(),
        "s.toml",
        &ssd,
        &format!(
            "stop_time = 1.0\nstep = 0.01\nrecord = [\"steady.y\", \"faulty.y\"]\n\
             [parameters.faulty]\nfault_kind = {kind}\nfault_time = 0.5"
        ),
    );
    let run = harness(&["run", sc.to_str().unwrap(), "-o", "out.csv"], dir.path());
    (run, dir)
}

/// The incomplete CSV holds exactly the rows t = 0, 0.01, …, 0.5 (recorded before the failing
/// fmi2DoStep(0.5, 0.01)), each with y = t on both instances; no complete-looking CSV exists.
fn assert_partial_results(dir: &Path, what: &str) {
    assert!(
        !dir.join("out.csv").exists(),
        "{what}: a failed run must not look complete"
    );
    let (header, rows) = read_csv(&dir.join("out.incomplete.csv"));
    assert_eq!(header.len(), rows[0].len());
    let cols: Vec<usize> = ["steady.y", "faulty.y"]
        .iter()
        .map(|c| header.iter().position(|h| h == c).unwrap())
        .collect();
    assert_eq!(rows.len(), 51, "{what}: rows t = 0 … 0.5");
    for (k, row) in rows.iter().enumerate() {
        let t = k as f64 * 0.01;
        assert_eq!(row[0], t, "{what}: time of row {k}");
        for &c in &cols {
            assert!(
                (row[c] - t).abs() < 1e-12,
                "{what}: {} at t = {t} is {}",
                header[c],
                row[c]
            );
        }
    }
}

/// Run with fault `kind` and check what every fault must give (module doc): exit code 1, `needles`
/// on stderr, the partial results, a clean temp dir.
fn assert_fault_fails_cleanly(kind: i32, what: &str, needles: &[&str]) {
    let (run, dir) = run_fault(kind);
    run.assert_failed_cleanly(what);
    run.assert_stderr_has(what, needles);
    assert_partial_results(dir.path(), what);
    run.assert_temp_clean(what);
}

#[test]
fn without_a_fault_the_run_completes() {
    let (run, dir) = run_fault(fault_fmu::kind::NONE);
    assert!(run.out.status.success(), "{}", run.stderr());
    let (_, rows) = read_csv(&dir.path().join("out.csv"));
    assert_eq!(rows.len(), 101);
    assert!(!dir.path().join("out.incomplete.csv").exists());
    run.assert_temp_clean("no fault");
}

#[test]
fn an_fmu_returning_fmi2error_mid_run() {
    assert_fault_fails_cleanly(
        fault_fmu::kind::ERROR,
        "error",
        &[
            "fmi2DoStep on instance \"faulty\" at t = 0.5 s returned fmi2Error (FMU fault.fmu); \
             the FMU's last message: fmi2DoStep: fault_fmu: injected fmi2Error at t = 0.5",
            "the run stopped after 50 steps; what it computed is in out.incomplete.csv",
        ],
    );
}

#[test]
fn an_fmu_returning_fmi2discard_mid_run() {
    assert_fault_fails_cleanly(
        fault_fmu::kind::DISCARD,
        "discard",
        &[
            "fmi2DoStep on instance \"faulty\" at t = 0.5 s returned fmi2Discard (FMU fault.fmu); \
             the FMU's last message: fmi2DoStep: fault_fmu: injected fmi2Discard at t = 0.5",
            "out.incomplete.csv",
        ],
    );
}

#[test]
fn an_fmu_panicking_in_its_model_code_mid_run() {
    assert_fault_fails_cleanly(
        fault_fmu::kind::PANIC,
        "panic",
        &[
            "fmi2DoStep on instance \"faulty\" at t = 0.5 s returned fmi2Error (FMU fault.fmu); \
             the FMU's last message: fmi2DoStep: internal error (panic): fault_fmu: injected panic at t = 0.5",
            "out.incomplete.csv",
        ],
    );
}

#[test]
fn percent_conversions_in_fmu_messages_reach_the_user_literally() {
    assert_fault_fails_cleanly(
        fault_fmu::kind::PERCENT_MESSAGE,
        "percent",
        &[
            // The warning (always shown) and the error, both verbatim.
            fault_fmu::PERCENT_WARNING,
            "fmi2DoStep on instance \"faulty\" at t = 0.5 s returned fmi2Error (FMU fault.fmu); \
             the FMU's last message: fmi2DoStep: fault_fmu: an error with %n, %s, %d at t = 0.5",
        ],
    );
}

/// The C FMU calls the logger with "%n" as the format and no argument. The harness's logger must
/// not hand that to vsnprintf (which would write through a garbage pointer): it passes the raw
/// text with a note, and the run fails cleanly with that text as the FMU's last message.
#[test]
fn an_fmu_logging_percent_n_as_the_format_does_not_corrupt_the_master() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = package_percent_n_fmu(dir.path());
    let ssd = write_ssd(dir.path(), "sys.ssd", &[("buggy", &fmu)], &[]);
    let sc = write_scenario(dir.path(), "s.toml", &ssd, "stop_time = 1.0\nstep = 0.01");
    let run = harness(&["run", sc.to_str().unwrap(), "-o", "out.csv"], dir.path());
    run.assert_failed_cleanly("%n format");
    run.assert_stderr_has(
        "%n format",
        &[
            "fmi2DoStep on instance \"buggy\" at t = 0.5 s returned fmi2Error (FMU percent_n.fmu); \
             the FMU's last message: (the harness did not format this message: its format has a %n conversion) %n",
            "out.incomplete.csv",
        ],
    );
    let (header, rows) = read_csv(&dir.path().join("out.incomplete.csv"));
    assert_eq!(header, ["time", "buggy.y"]);
    assert_eq!(rows.len(), 51, "rows t = 0 … 0.5");
    for (k, row) in rows.iter().enumerate() {
        assert!((row[1] - k as f64 * 0.01).abs() < 1e-12, "row {k}: {row:?}");
    }
    run.assert_temp_clean("%n format");
}
