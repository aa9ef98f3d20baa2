//! The study's programs against the packaged FMUs: `harness-write-ssp` (the closed-loop SSP) and
//! `harness-paper` (the paper study), run as processes the way `harness write-ssp` and
//! `harness paper` run them.
//!
//! The FMUs are looked for in `$EHRA_FMU_DIR`, else `<repo>/target/fmu/` (the
//! test command packages first). If they are absent the tests fail with a message saying so.

use std::path::Path;
use std::process::{Command, Output};

use child_timeout::CommandExt as _;

use integration_tests::fmu_dir::packaged_fmu_dir as fmu_dir;

fn run(program: &str, args: &[&str], cwd: &Path) -> Output {
    Command::new(program)
        .args(args)
        .current_dir(cwd)
        .timed_output()
        .expect("the program runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// RMS of θ_ref − θ and Σ|Δu| per second over t ≥ 2 s of a run's CSV, computed here.
fn rms_and_tv(csv: &Path) -> (f64, f64) {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|c| c.trim_matches('"'))
        .collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|c| *c == name)
            .unwrap_or_else(|| panic!("{name} in {}", csv.display()))
    };
    let (t, r, th, u) = (
        col("time"),
        col("controller.theta_ref"),
        col("plant.theta"),
        col("controller.pump_speed_cmd"),
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .filter(|row: &Vec<f64>| row[t] >= 2.0 - 1e-9)
        .collect();
    let sq: f64 = rows.iter().map(|row| (row[r] - row[th]).powi(2)).sum();
    let tv: f64 = rows.windows(2).map(|w| (w[1][u] - w[0][u]).abs()).sum();
    let span = rows.last().unwrap()[t] - rows[0][t];
    ((sq / rows.len() as f64).sqrt(), tv / span)
}

#[test]
fn the_closed_loop_ssp_is_byte_reproducible_and_reads_back() {
    let fmus = fmu_dir();
    let dir = tempfile::tempdir().unwrap();
    let (p, c) = (fmus.join("ehra_plant.fmu"), fmus.join("ehra_controller.fmu"));
    for out in ["a.ssp", "b.ssp"] {
        let o = run(
            env!("CARGO_BIN_EXE_harness-write-ssp"),
            &[
                "--plant",
                p.to_str().unwrap(),
                "--controller",
                c.to_str().unwrap(),
                "-o",
                out,
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let a = std::fs::read(dir.path().join("a.ssp")).unwrap();
    assert_eq!(
        a,
        std::fs::read(dir.path().join("b.ssp")).unwrap(),
        "fixed timestamps and order"
    );
    let sys = harness::ssp::read_system(&dir.path().join("a.ssp")).unwrap();
    let names: Vec<&str> = sys.components.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["plant", "controller"]);
    assert_eq!(sys.connections.len(), 4);
    assert_eq!(sys.default_experiment.step_size, Some(0.01));
    assert!(sys.components.iter().all(|c| c.fmu_path.is_file()));
    let ctrl = sys.component("controller").unwrap();
    assert!(
        ctrl.parameters
            .contains(&("controller".to_string(), harness::fmu::Value::Integer(4)))
    );
    // The same FMUs inside the archive.
    assert_eq!(
        std::fs::read(&sys.components[0].fmu_path).unwrap(),
        std::fs::read(&p).unwrap()
    );
}

#[test]
fn paper_runs_every_controller_in_parallel_like_single_runs() {
    let fmus = fmu_dir();
    let ssp = fmus.join("ehra_closed_loop.ssp");
    assert!(
        ssp.is_file(),
        "{} is missing: run `cargo xtask package`",
        ssp.display()
    );
    let dir = tempfile::tempdir().unwrap();
    let scen = dir.path().join("scenarios");
    std::fs::create_dir_all(&scen).unwrap();
    let repo_scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    for id in ["S1", "E1"] {
        let text = std::fs::read_to_string(repo_scenarios.join(format!("{id}.toml"))).unwrap();
        let text: String = text
            .lines()
            .map(|l| {
                if l.starts_with("system =") {
                    format!("system = \"{}\"", ssp.display())
                } else {
                    l.to_string()
                }
            })
            .map(|l| {
                l.replace(
                    "file = \"gains/",
                    &format!("file = \"{}/gains/", repo_scenarios.display()),
                ) + "\n"
            })
            .collect();
        std::fs::write(scen.join(format!("{id}.toml")), text.clone()).unwrap();
        if id == "S1" {
            // S1 with a lower pump limit: its runs must be judged against it.
            let low = text.replace("Ts = 0.01\n", "Ts = 0.01\nu_max = 15.0\n");
            assert_ne!(low, text);
            std::fs::write(scen.join("U1.toml"), low).unwrap();
        }
    }
    let o = run(
        env!("CARGO_BIN_EXE_harness-paper"),
        &["--scenarios", "scenarios", "--out", "out", "--jobs", "2"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for id in ["S1", "E1"] {
        for c in ["pid", "smc", "smc_ehgo", "hosmc_ehgo"] {
            assert!(dir.path().join(format!("out/{id}/{c}.csv")).is_file(), "{id}/{c}");
        }
    }
    // The written numbers are those of the written runs: RMS e and TV(u) per second over
    // t >= 2 s (SPEC §6), recomputed here from each run's CSV, equal metrics.json's; the report
    // gives a verdict on each claim (was: both files non-empty).
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/metrics.json")).unwrap()).unwrap();
    for id in ["S1", "E1", "U1"] {
        for c in ["pid", "smc", "smc_ehgo", "hosmc_ehgo"] {
            let (rms, tv) = rms_and_tv(&dir.path().join(format!("out/{id}/{c}.csv")));
            let m = &json["runs"][id][c];
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
            assert!(
                close(m["rms_error"].as_f64().unwrap(), rms),
                "{id}/{c}: {m} vs RMS {rms}"
            );
            assert!(
                close(m["tv_u_per_s"].as_f64().unwrap(), tv),
                "{id}/{c}: {m} vs TV {tv}"
            );
        }
    }
    // Each claim's verdict, exactly: (a)-(c) are judged on S1 and E1 and hold there; (d) and (e)
    // need S2 and S3, which this run leaves out (every claim on the whole study:
    // tests/paper_study.rs). Was: any verdict, "does not hold" included.
    let report = std::fs::read_to_string(dir.path().join("out/report.md")).unwrap();
    for (claim, verdict) in [
        ("a", "holds"),
        ("b", "holds"),
        ("c", "holds"),
        ("d", "not evaluated"),
        ("e", "not evaluated"),
    ] {
        let line = format!("**Claim ({claim}): {verdict}**");
        assert!(report.contains(&line), "{line} in the report:\n{report}");
        assert_eq!(
            json["claims"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|c| c["id"] == claim)
                .count(),
            1
        );
        let c = json["claims"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == claim)
            .unwrap();
        assert_eq!(
            c["verdict"],
            verdict.replace(' ', "_"),
            "claim ({claim}) in metrics.json"
        );
    }
    // Each run's sanity metrics use the limits it ran with: PID saturates at the lowered
    // u_max = 15 rad/s of U1 (the sine needs ~18 rad/s of pump speed at its peak velocity),
    // which the FMU default (100π) would never count.
    let limits = &json["metadata"]["run_limits"];
    assert_eq!(limits["U1/pid"]["u_max"], 15.0);
    assert_eq!(limits["S1/pid"]["u_max"], 100.0 * std::f64::consts::PI);
    assert_eq!(limits["S1/pid"]["theta_max"], 0.75 * std::f64::consts::PI);
    let saturation = |id: &str| {
        json["runs"][id]["pid"]["sanity"]["saturation_fraction"]
            .as_f64()
            .unwrap()
    };
    assert!(saturation("U1") > 0.0, "{}", saturation("U1"));
    // A run inside the parallel study equals the same run on its own, bit for bit.
    let single = dir.path().join("single.csv");
    harness::cli::run_one(
        &scen.join("E1.toml"),
        Some(&single),
        &["controller.controller=4".parse().unwrap()],
        false,
    )
    .unwrap();
    assert_eq!(
        std::fs::read(dir.path().join("single.csv")).unwrap(),
        std::fs::read(dir.path().join("out/E1/hosmc_ehgo.csv")).unwrap()
    );
}
