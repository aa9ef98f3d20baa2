//! What the study's integration tests share: the packaged closed loop and a folder holding a
//! short base scenario and a study file, and the documentation's text.
// Each test binary uses only some of these.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Spawns the sweep `cmd` held at `point` by the test-only `EHRA_SWEEP_TEST_STALL` hook and
/// returns it once it prints `stalled at <point>`, still running there (stdout discarded). A
/// sweep that ends first, or takes longer than `limit`, fails the test (killed, if running).
pub fn spawn_stalled(mut cmd: Command, point: &str, limit: Duration) -> Child {
    let mut child = cmd
        .env("EHRA_SWEEP_TEST_STALL", point)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let want = format!("stalled at {point}");
    let t0 = Instant::now();
    let mut seen = Vec::new();
    loop {
        match rx.recv_timeout(Duration::from_millis(200)) {
            Ok(l) if l == want => return child,
            Ok(l) => seen.push(l),
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                // stderr closed: the sweep is exiting; give it the rest of the limit.
                while t0.elapsed() < limit {
                    if let Some(s) = child.try_wait().unwrap() {
                        panic!("{point}: the sweep ended ({s}) without reaching the point: {seen:?}");
                    }
                    std::thread::sleep(Duration::from_millis(5));
                }
            }
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{point}: not reached in {limit:?}: {seen:?}");
        }
    }
}

/// The text of the documentation the numbers a test pins are quoted in: the top `README.md` and
/// every `docs/*.md` page, one after the other (a table is found wherever it lives).
pub fn documentation() -> String {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut pages = vec![repo.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(repo.join("docs"))
        .map(|d| d.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default();
    docs.retain(|p| p.extension().is_some_and(|e| e == "md"));
    docs.sort();
    pages.extend(docs);
    pages
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The packaged `.ssp` under test (`EHRA_FMU_DIR`, else `target/fmu`).
pub fn ssp() -> PathBuf {
    let p = integration_tests::raw::fmu_dir().join("ehra_closed_loop.ssp");
    assert!(
        p.is_file(),
        "{} is missing: run `cargo xtask package` first (or set EHRA_FMU_DIR)",
        p.display()
    );
    p
}

/// A folder with a 3 s base scenario `base.toml` and the study `study.toml`.
pub fn study_dir(study: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let base = format!(
        r#"description = "short base"
system = "{}"
stop_time = 3.0
step = 0.01
seed = 1

[parameters.controller]
ref_frequency = 0.1

[[inputs]]
variable = "plant.payload_force"
points = [[0.0, 50.0]]
"#,
        ssp().display()
    );
    std::fs::write(dir.path().join("base.toml"), base).unwrap();
    let path = dir.path().join("study.toml");
    std::fs::write(&path, study).unwrap();
    (dir, path)
}
