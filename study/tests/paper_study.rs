//! The whole paper study, run once per test binary the way `harness paper` runs it (every
//! scenario of `scenarios/` × the four laws, on the packaged FMI 2.0 `.ssp`), and what the README
//! says of it:
//! - claims (a)–(e) and the order-of-magnitude checks hold, judged by the rules of
//!   `study/src/claims.rs` on the metrics of these real runs (not on synthetic ones), and the
//!   verdicts written to `metrics.json` and `report.md` are those;
//! - the numbers the README's claims paragraph quotes (3.2×, 12.5–19.5×, 2.3×, 7.0×, 1 %, 4.6), to
//!   the digits it prints;
//! - the S1 metrics table of the README, to the digits it prints plus the solver's share (derived
//!   at [`the_readmes_s1_table_is_the_studys`]);
//! - the same study through the FMI 3.0 `.ssp` writes every CSV and `metrics.json` (and
//!   `report.md`) byte for byte as through the FMI 2.0 one.
//!
//! The FMUs are looked for in `$EHRA_FMU_DIR`, else `<repo>/target/fmu/`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Instant;

use child_timeout::CommandExt as _;
use ehra_study::claims::{CONTROLLERS, Verdict};
use ehra_study::{RunSeries, StudyMeta, analyse, read_csv};
use integration_tests::fmu_dir::packaged_fmu_dir as fmu_dir;

mod common;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The paper's scenario ids: every `scenarios/*.toml`, as `harness paper` finds them.
fn scenario_ids() -> Vec<String> {
    let ids: Vec<String> = ehra_study::paper::scenario_files(&repo().join("scenarios"))
        .unwrap()
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        ids,
        ["E1", "E1x", "E2", "E2x", "S1", "S2", "S3"],
        "the paper's scenarios"
    );
    ids
}

/// `harness-paper --scenarios <repo>/scenarios --system SYSTEM --out OUT --jobs 2`.
fn run_paper(system: &Path, out: &Path) {
    assert!(
        system.is_file(),
        "{} is missing: run `cargo xtask package`",
        system.display()
    );
    let t0 = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_harness-paper"))
        .arg("--scenarios")
        .arg(repo().join("scenarios"))
        .arg("--system")
        .arg(system)
        .arg("--out")
        .arg(out)
        .args(["--jobs", "2"])
        .timed_output()
        .expect("harness-paper runs");
    assert!(
        o.status.success(),
        "harness-paper on {}: {}",
        system.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    eprintln!(
        "the paper study on {} took {:.1} s",
        system.display(),
        t0.elapsed().as_secs_f64()
    );
}

/// The FMI 2.0 study, run by the first test that needs it; the others wait for it.
fn fmi2_study() -> &'static Path {
    static STUDY: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, out) = STUDY.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("fmi2");
        run_paper(&fmu_dir().join("ehra_closed_loop.ssp"), &out);
        (dir, out)
    });
    out
}

fn runs_of(out: &Path) -> Vec<RunSeries> {
    let mut runs = Vec::new();
    for id in scenario_ids() {
        for c in CONTROLLERS {
            runs.push(read_csv(&out.join(&id).join(format!("{c}.csv")), &id, c).unwrap());
        }
    }
    runs
}

fn json_of(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap()
}

/// Every claim (a)–(e) holds on the real study, in every scenario its rule names, with nothing
/// missing; so does every order-of-magnitude check; and `metrics.json` and `report.md` say so.
///
/// Seen failing: with the experiment gain set's observer bandwidth α0 halved (70 → 35 in
/// `scenarios/gains/experiment.ssv`), claim (a) did not hold in E1, E1x, E2 and E2x (factor 0.97
/// in E1), which the S1-only checks cannot see.
#[test]
fn every_claim_holds_on_the_real_study() {
    let out = fmi2_study();
    let runs = runs_of(out);
    assert_eq!(runs.len(), 7 * 4);
    for r in &runs {
        assert!(r.complete, "{}/{} stopped early", r.scenario, r.controller);
    }
    let analysis = analyse(&runs, &StudyMeta::default()).unwrap();
    // How many scenario checks each rule makes on the 7 scenarios: (a) S1, S3, E1, E2 and the
    // variants E1x, E2x; (b) and (c) the five cases and the two variants; (d) four laws + "EHGO
    // best" in S2; (e) four laws S3 vs S1.
    let expected_checks = BTreeMap::from([("a", 6), ("b", 7), ("c", 7), ("d", 5), ("e", 4)]);
    assert_eq!(analysis.claims.len(), 5);
    for c in &analysis.claims {
        let failed: Vec<_> = c.checks.iter().filter(|k| !k.passed).collect();
        assert_eq!(
            c.verdict,
            Verdict::Holds,
            "claim ({}) on the real study: {failed:?}",
            c.id
        );
        assert!(c.missing.is_empty(), "claim ({}): missing {:?}", c.id, c.missing);
        assert_eq!(c.checks.len(), expected_checks[c.id.as_str()], "claim ({})", c.id);
    }
    for c in &analysis.orders {
        assert_eq!(c.verdict, Verdict::Holds, "check {}: {:?}", c.id, c.checks);
        assert!(c.missing.is_empty(), "check {}: missing {:?}", c.id, c.missing);
    }
    // What the study wrote is this judgement: the same claims, checks and numbers.
    let json = json_of(out);
    assert_eq!(
        json["claims"],
        serde_json::to_value(&analysis.claims).unwrap(),
        "metrics.json's claims are the rules' verdicts on the runs' CSVs"
    );
    assert_eq!(
        json["order_of_magnitude_checks"],
        serde_json::to_value(&analysis.orders).unwrap()
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for c in &analysis.claims {
        let line = format!("**Claim ({}): holds**", c.id);
        assert!(report.contains(&line), "{line} in report.md");
    }
    // Every claim verdict the report prints (in its summary and in each claim's section) holds.
    let verdicts: Vec<&str> = report.lines().filter(|l| l.contains("**Claim (")).collect();
    assert_eq!(verdicts.len(), 10, "two verdict lines per claim: {verdicts:?}");
    for l in verdicts {
        assert!(l.contains("): holds**"), "report.md: {l}");
    }
}

/// The figures the README's claims paragraph quotes, each formatted with the digits it prints and
/// looked for in the text as printed: (a) holds in S1 "by the thinnest margin, 3.2×" of S1, S3,
/// E1, E2; (b) "12.5–19.5× less TV(u)" over the cases and variants; (e) S3 "hurts PID (2.3×) and SMC
/// (7.0×)" while the EHGO-based laws "stay within 1%"; the S2/S1 error ratio 4.6 of the proposed
/// law.
///
/// Seen failing on the README as it was: it said 12.5–19.5× for (b), the study gives 12.56–19.44×
/// (now printed as 12.6–19.4×).
#[test]
fn the_readmes_claim_figures_are_the_studys() {
    let out = fmi2_study();
    let analysis = analyse(&runs_of(out), &StudyMeta::default()).unwrap();
    let t = &analysis.table;
    let rms = |s: &str, c: &str| t[s][c].rms_error;
    let tv = |s: &str, c: &str| t[s][c].tv_u_per_s;
    // As printed, line breaks as spaces.
    let doc = common::documentation()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let quoted = |phrase: String| {
        assert!(
            doc.contains(&phrase),
            "the README does not say \"{phrase}\", which is what the study gives"
        );
    };
    let factor_a = |s: &str| rms(s, "pid").min(rms(s, "smc")) / rms(s, "smc_ehgo").max(rms(s, "hosmc_ehgo"));
    let a: Vec<(f64, &str)> = ["S1", "S3", "E1", "E2"]
        .iter()
        .map(|s| (factor_a(s), *s))
        .collect();
    eprintln!("(a) factors: {a:?}");
    let thinnest = a
        .iter()
        .copied()
        .fold((f64::INFINITY, ""), |m, x| if x.0 < m.0 { x } else { m });
    assert_eq!(thinnest.1, "S1", "(a)'s thinnest margin: {a:?}");
    quoted(format!("S1 by the thinnest margin, {:.1}×", thinnest.0));
    // Claim (b)'s rule judges every case and variant: all 7 scenarios.
    let b: Vec<f64> = t
        .keys()
        .map(|s| tv(s, "smc_ehgo") / tv(s, "hosmc_ehgo"))
        .collect();
    eprintln!("(b) ratios {:?}: {b:?}", t.keys().collect::<Vec<_>>());
    let (lo, hi) = b
        .iter()
        .fold((f64::INFINITY, 0f64), |(l, h), &x| (l.min(x), h.max(x)));
    quoted(format!("{lo:.1}–{hi:.1}× less"));
    let hurt = |c: &str| rms("S3", c) / rms("S1", c);
    quoted(format!(
        "hurts PID ({:.1}×) and SMC ({:.1}×)",
        hurt("pid"),
        hurt("smc")
    ));
    for c in ["smc_ehgo", "hosmc_ehgo"] {
        eprintln!("(e) {c}: S3 / S1 RMS e = {:.4}", hurt(c));
        assert!(
            (hurt(c) - 1.0).abs() < 0.01,
            "(e): {c} moves {:.4}× from S1 to S3",
            hurt(c)
        );
    }
    quoted("controllers stay within 1%".into());
    quoted(format!(
        "S2/S1 error ratio {:.1}",
        rms("S2", "hosmc_ehgo") / rms("S1", "hosmc_ehgo")
    ));
}

/// A number as the README prints it: its value and half a unit of its last printed digit (the
/// README's rounding). "1 485" (thin space between thousands) is 1485 ± 0.5.
fn printed(cell: &str) -> (f64, f64) {
    let s: String = cell.chars().filter(|c| !c.is_whitespace()).collect();
    let decimals = s.split_once('.').map_or(0, |(_, d)| d.len());
    let v: f64 = s
        .parse()
        .unwrap_or_else(|_| panic!("not a number in the README's S1 table: {cell:?}"));
    (v, 0.5 * 10f64.powi(-(decimals as i32)))
}

/// The README's S1 table: law → [RMS e mrad, max |e| mrad, TV(u) rad/s per s] as printed.
fn readme_s1_table() -> BTreeMap<&'static str, [(f64, f64); 3]> {
    let readme = common::documentation();
    let start = readme
        .find("S1, metrics over t ≥ 2 s (SPEC §6):")
        .expect("the README's S1 metrics table");
    let names = [
        ("PID", "pid"),
        ("SMC", "smc"),
        ("SMC + EHGO", "smc_ehgo"),
        ("HOSMC + EHGO (proposed)", "hosmc_ehgo"),
    ];
    let mut table = BTreeMap::new();
    let lines = readme[start..]
        .lines()
        .skip(1)
        .skip_while(|l| l.trim().is_empty());
    for line in lines.take_while(|l| !l.trim().is_empty()) {
        let cells: Vec<&str> = line.trim().trim_matches('|').split('|').map(str::trim).collect();
        if let Some((_, id)) = names.iter().find(|(n, _)| *n == cells[0]) {
            assert_eq!(cells.len(), 4, "{line}");
            table.insert(*id, [printed(cells[1]), printed(cells[2]), printed(cells[3])]);
        }
    }
    assert_eq!(table.len(), 4, "four laws in the README's S1 table");
    table
}

/// [RMS e mrad, max |e| mrad, TV(u) rad/s per s] of a run's metrics.
fn s1_figures(m: &ehra_study::RunMetrics) -> [f64; 3] {
    [1e3 * m.rms_error, 1e3 * m.max_abs_error, m.tv_u_per_s]
}

/// The README's S1 table (RMS e, max |e|, TV(u) of each law) is what the study computes, within
/// the README's rounding plus the solver's share. The solver's share is how far each figure moves
/// when the plant's solver runs 1000× tighter: the adaptive solver's error scales with its
/// tolerances, so the tight run's own error is ~1/1000 of the default run's and the difference
/// of the two is the default run's error to within 0.1 %. The solver's share must be below the
/// rounding: every printed digit is significant. (The controller is a sampled, fixed-step law, so
/// the solver is the only source of numerical error in a figure.)
///
/// Seen failing: with S1's switching gain η raised by 2 % (`eta = 1020.0` in `scenarios/S1.toml`):
/// SMC's RMS e 15.04 mrad against the README's 15.7, inside the [10, 100) mrad and half-decade
/// ranges of the order-of-magnitude checks. The solver's share measured here is ~1e-9 mrad.
#[test]
fn the_readmes_s1_table_is_the_studys() {
    let out = fmi2_study();
    let readme = readme_s1_table();
    // S1 again, every law, the plant's solver 1000× tighter than its defaults (rel 1e-9, abs
    // 1e-11 rad, 1e-9 rad/s, 0.01 Pa).
    let dir = tempfile::tempdir().unwrap();
    let s1 = std::fs::read_to_string(repo().join("scenarios/S1.toml")).unwrap();
    let system = fmu_dir().join("ehra_closed_loop.ssp");
    let s1: String = s1
        .lines()
        .map(|l| {
            if l.starts_with("system =") {
                format!("system = \"{}\"\n", system.display())
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let scenario = dir.path().join("S1.toml");
    std::fs::write(&scenario, s1).unwrap();
    let tight = [
        "plant.solver_rel_tol=1e-12",
        "plant.solver_abs_tol_theta=1e-14",
        "plant.solver_abs_tol_omega=1e-12",
        "plant.solver_abs_tol_p=1e-5",
    ];
    let json = json_of(out);
    for (index, c) in CONTROLLERS.iter().enumerate() {
        let csv = dir.path().join(format!("{c}.csv"));
        let mut sets: Vec<harness::plan::Override> = tight.iter().map(|s| s.parse().unwrap()).collect();
        sets.push(format!("controller.controller={}", index + 1).parse().unwrap());
        harness::cli::run_one(&scenario, Some(&csv), &sets, false).unwrap();
        let tight_run = read_csv(&csv, "S1", c).unwrap();
        let fine = s1_figures(&ehra_study::metrics::compute(&tight_run, &Default::default()).unwrap());
        let study: [f64; 3] = {
            let m = &json["runs"]["S1"][*c];
            [
                1e3 * m["rms_error"].as_f64().unwrap(),
                1e3 * m["max_abs_error"].as_f64().unwrap(),
                m["tv_u_per_s"].as_f64().unwrap(),
            ]
        };
        for (k, what) in ["RMS e [mrad]", "max |e| [mrad]", "TV(u) [rad/s per s]"]
            .iter()
            .enumerate()
        {
            let (shown, rounding) = readme[c][k];
            let solver = (study[k] - fine[k]).abs();
            eprintln!(
                "S1 {c} {what}: study {:.6}, solver 1000x tighter {:.6}, README {shown} (± {rounding})",
                study[k], fine[k]
            );
            assert!(
                solver < rounding,
                "S1 {c} {what}: the solver's share {solver:.3e} is not below the README's rounding {rounding}"
            );
            assert!(
                (study[k] - shown).abs() <= rounding + solver,
                "S1 {c} {what}: the study computes {:.6}, the README says {shown} (± {rounding} rounding, ± {solver:.2e} solver)",
                study[k]
            );
        }
    }
}

/// Every file of `dir` below it, sorted, whose name ends with one of `exts`.
fn files(dir: &Path, exts: &[&str]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if exts.iter().any(|x| p.to_string_lossy().ends_with(x)) {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// `harness paper --system target/fmu/fmi3/ehra_closed_loop.ssp` gives the FMI 2.0 study byte for
/// byte: all 28 CSVs, `metrics.json` and `report.md`.
///
/// Seen failing: with the harness's FMI 3.0 `set_integers` passing 3 as 4 (SMC + EHGO run as
/// HOSMC + EHGO): `E1/smc_ehgo.csv` differs; the one-law test of harness/tests/fmi3_slave.rs
/// (HOSMC + EHGO, code 4) cannot see it.
#[test]
fn the_fmi3_study_is_the_fmi2_study_byte_for_byte() {
    let fmi2 = fmi2_study();
    let dir = tempfile::tempdir().unwrap();
    let fmi3 = dir.path().join("fmi3");
    run_paper(&fmu_dir().join("fmi3").join("ehra_closed_loop.ssp"), &fmi3);
    let exts = [".csv", "metrics.json", "report.md"];
    let (a, b) = (files(fmi2, &exts), files(&fmi3, &exts));
    assert_eq!(a, b, "the same files");
    assert_eq!(
        a.iter()
            .filter(|p| p.extension().is_some_and(|e| e == "csv"))
            .count(),
        28
    );
    for f in &a {
        let (x, y) = (
            std::fs::read(fmi2.join(f)).unwrap(),
            std::fs::read(fmi3.join(f)).unwrap(),
        );
        assert!(x.len() > 1000, "{}: {} bytes", f.display(), x.len());
        assert!(
            x == y,
            "{}: the FMI 3.0 study's file differs from the FMI 2.0 study's",
            f.display()
        );
    }
}
