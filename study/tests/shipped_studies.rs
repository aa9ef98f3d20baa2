//! The sweep results the README quotes, on the shipped study files (`studies/*.toml`) run on the
//! packaged `.ssp` as `harness sweep --system` runs them: every law's RMS-error percentiles to the
//! digits the README prints, "all ok: none diverged or failed", and the Monte Carlo study's
//! verdicts (HOSMC + EHGO the most accurate law at every percentile, 14× less TV(u) than
//! SMC + EHGO); and the sweep's memory staying flat in the number of runs (peak RSS of a real
//! `harness-sweep`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use ehra_study::sweep::{LawStats, Percentiles, Study, SweepOptions, sweep};

mod common;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A number as the README prints it, and half a unit of its last printed digit.
fn printed(cell: &str) -> (f64, f64) {
    let s = cell.trim();
    let decimals = s.split_once('.').map_or(0, |(_, d)| d.len());
    let v: f64 = s
        .parse()
        .unwrap_or_else(|_| panic!("not a number in the README's sweep table: {cell:?}"));
    (v, 0.5 * 10f64.powi(-(decimals as i32)))
}

/// The README's sweep table row that starts with `label`: law → p5 / p50 / p95 / max [mrad].
fn readme_row(label: &str) -> BTreeMap<&'static str, [(f64, f64); 4]> {
    let readme = common::documentation();
    let line = readme
        .lines()
        .find(|l| l.starts_with(&format!("| {label} |")))
        .unwrap_or_else(|| panic!("the README's sweep table has no row {label:?}"));
    let cells: Vec<&str> = line.trim().trim_matches('|').split('|').map(str::trim).collect();
    assert_eq!(cells.len(), 5, "{line}");
    let mut row = BTreeMap::new();
    for (law, cell) in ehra_study::claims::CONTROLLERS.into_iter().zip(&cells[1..]) {
        let v: Vec<(f64, f64)> = cell.split('/').map(printed).collect();
        row.insert(law, v.try_into().expect("p5 / p50 / p95 / max"));
    }
    row
}

/// Runs a shipped study on the packaged `.ssp` into `out`.
fn run_shipped(file: &str, out: &Path) -> Vec<LawStats> {
    let study = Study::load_on(&repo().join("studies").join(file), Some(&common::ssp())).unwrap();
    let t0 = Instant::now();
    let opts = SweepOptions {
        jobs: Some(2),
        quiet: true,
        ..Default::default()
    };
    let s = sweep(&study, out, &opts).unwrap();
    eprintln!(
        "{file}: {} runs in {:.1} s",
        study.run_count(),
        t0.elapsed().as_secs_f64()
    );
    s.laws
}

/// Every run ok, and the RMS-error percentiles the README prints for the study.
fn check_readme_row(laws: &[LawStats], label: &str) {
    let row = readme_row(label);
    let mut wrong = Vec::new();
    for s in laws {
        assert_eq!(
            (s.ok, s.diverged, s.failed),
            (s.runs, 0, 0),
            "{label}, {}: the README says all ok",
            s.law
        );
        let r = &s.rms_error;
        let got = [r.p5, r.p50, r.p95, r.max].map(|x| 1e3 * x);
        for ((name, g), (shown, rounding)) in ["p5", "p50", "p95", "max"]
            .iter()
            .zip(got)
            .zip(row[s.law.as_str()])
        {
            eprintln!("{label}, {} {name}: {g:.4} mrad, README {shown}", s.law);
            if (g - shown).abs() > rounding {
                wrong.push(format!(
                    "{} {name}: the sweep gives {g:.4} mrad, the README says {shown}",
                    s.law
                ));
            }
        }
    }
    assert!(wrong.is_empty(), "{label}, RMS e: {wrong:#?}");
}

fn law<'a>(laws: &'a [LawStats], name: &str) -> &'a LawStats {
    laws.iter().find(|s| s.law == name).unwrap()
}

fn all(p: &Percentiles) -> [f64; 7] {
    [p.min, p.p5, p.p25, p.p50, p.p75, p.p95, p.max]
}

/// The payload × frequency map (336 runs of 20 s): the README's percentiles, none diverged, and
/// every law's worst point the corner 2000 N at 0.4 Hz.
///
/// Seen failing on the README as it was: 6 of its 16 percentiles were not the sweep's (SMC p5
/// 14.9 mrad against 15.03, HOSMC + EHGO p5 1.19 against 1.149, ...), left from before the plant
/// solver's tolerance change that the README said had not moved them.
#[test]
fn the_payload_map_is_what_the_readme_quotes() {
    let dir = tempfile::tempdir().unwrap();
    let laws = run_shipped("payload_frequency.toml", dir.path());
    check_readme_row(&laws, "payload × frequency (84 points)");
    for s in &laws {
        let w = s.worst.as_ref().unwrap();
        let values: BTreeMap<&str, f64> = w
            .values
            .iter()
            .map(|(k, v)| (k.as_str(), v.parse().unwrap()))
            .collect();
        let corner = (values["plant.payload_force"], values["controller.ref_frequency"]);
        assert_eq!(corner, (2000.0, 0.4), "{}: {:?}", s.law, w.values);
    }
}

/// The Monte Carlo study (1000 plants × 4 laws): the README's percentiles, none diverged,
/// HOSMC + EHGO the most accurate law at every percentile from p5 up, and its TV(u) 14× below
/// SMC + EHGO's (the medians, to the unit the README prints).
///
/// Seen failing on the README as it was: 4 of its 16 percentiles were not the sweep's (HOSMC +
/// EHGO p50 4.61 mrad against 4.660, p95 9.06 against 9.030, ...).
#[test]
fn the_monte_carlo_study_is_what_the_readme_quotes() {
    let dir = tempfile::tempdir().unwrap();
    let laws = run_shipped("monte_carlo.toml", dir.path());
    check_readme_row(&laws, "Monte Carlo (1000 plants, 500 N)");
    // At every percentile the README prints and between them (p5, p25, p50, p75, p95, max); not
    // at the single best plant, which is SMC + EHGO's.
    let hosmc = all(&law(&laws, "hosmc_ehgo").rms_error);
    let mut not_best = Vec::new();
    for other in ["pid", "smc", "smc_ehgo"] {
        let o = all(&law(&laws, other).rms_error);
        eprintln!("Monte Carlo RMS e min, p5, p25, p50, p75, p95, max: hosmc_ehgo {hosmc:?}, {other} {o:?}");
        for (k, (h, o)) in hosmc.iter().zip(o).enumerate().skip(1) {
            if *h >= o {
                not_best.push(format!("percentile #{k}: {h} vs {other} {o}"));
            }
        }
    }
    assert!(
        not_best.is_empty(),
        "hosmc_ehgo is not the most accurate: {not_best:#?}"
    );
    let ratio = law(&laws, "smc_ehgo").tv_u.p50 / law(&laws, "hosmc_ehgo").tv_u.p50;
    eprintln!("Monte Carlo: median TV(u) SMC + EHGO / HOSMC + EHGO = {ratio:.3}");
    assert!(
        (ratio - 14.0).abs() <= 0.5,
        "TV(u) ratio {ratio:.3}, the README says 14×"
    );
}

/// Peak RSS (VmHWM) of a real `harness-sweep` of `runs` short loops (4 laws × runs/4 plants,
/// 2.1 s each), read while the test hook holds it after its table, summary and plots, before
/// `report.md`; then it is killed.
fn peak_rss_kib(runs: usize) -> u64 {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("base.toml"),
        format!(
            "system = \"{}\"\nstop_time = 2.1\nstep = 0.01\n[[inputs]]\nvariable = \"plant.payload_force\"\npoints = [[0.0, 50.0]]\n",
            common::ssp().display()
        ),
    )
    .unwrap();
    let study = dir.path().join("short.toml");
    std::fs::write(
        &study,
        format!(
            "scenario = \"base.toml\"\ncontrollers = [\"PID\", \"SMC\", \"SMC_EHGO\", \"HOSMC_EHGO\"]\nsamples = {}\n[random]\n\"plant.beta_e\" = {{ uniform = [1.0e9, 1.7e9] }}\n",
            runs / 4
        ),
    )
    .unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_harness-sweep"));
    cmd.arg(&study)
        .arg("-o")
        .arg(dir.path().join("out"))
        .args(["-q", "--jobs", "2"]);
    let t0 = Instant::now();
    let mut child = common::spawn_stalled(cmd, "summary", Duration::from_secs(300));
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    let hwm = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM in /proc/PID/status");
    eprintln!(
        "{runs} runs of 2.1 s: peak RSS {hwm} KiB ({:.1} s)",
        t0.elapsed().as_secs_f64()
    );
    hwm
}

/// The sweep's memory is flat in the number of runs: nothing holds the rows, which stream to
/// `runs.partial.csv`; what grows is the sort index (12 bytes a run) and two floats a run for the
/// percentiles (16 bytes a run per law's share), 28 bytes a run in all. The bound allows twice that
/// plus 512 KiB for the allocator, the thread arenas and the page granularity (measured: the
/// 6000-run sweep peaked 484 KiB above its 1000-run one; another time 8000 runs peaked 60 KiB
/// below 1000); a row
/// kept in memory costs far more. The README's 20 000 runs take too long for the suite.
///
/// Seen failing with every row also kept in a `Vec` by `finish_table` until the end: grew
/// 1924 KiB (~390 bytes a row), against the 785 KiB allowed.
#[test]
fn sweep_memory_is_flat_in_the_number_of_runs() {
    let (small, large) = (1_000usize, 6_000usize);
    let (a, b) = (peak_rss_kib(small), peak_rss_kib(large));
    let allowed = (2 * 28 * (large - small)) as u64 / 1024 + 512;
    assert!(
        b <= a + allowed,
        "peak RSS {a} KiB for {small} runs, {b} KiB for {large}: grew {} KiB, more than {allowed} KiB",
        b.saturating_sub(a)
    );
}
