//! `cargo xtask test`: the whole test suite, in order, stopping at the first failure.
//!
//! 1. `cargo fmt --all --check`
//! 2. `scripts/setup_venv.sh`: the test environment (venv with pinned fmpy, xmllint, valgrind).
//!    It comes before anything compiles the workspace: the C test FMUs (`tests/foreign-fmus`,
//!    `tests/fault-fmu`) and the `fmi2-sys` header check compile against the FMI headers that
//!    fmpy ships (`fmi-headers` finds them in `.venv/`)
//! 3. `cargo clippy --workspace --all-targets -- -D warnings`
//! 4. `cargo xtask package` (linux64 and the cross-built win64; the FMI 3.0 archives also carry
//!    the cross-built aarch64-linux), then a second build and packaging from a copy of the
//!    sources at another path into another target directory, compared byte for byte
//!    ([`crate::reproducibility`])
//! 5. `cargo xtask glibc-audit`: every shipped Linux binary (the FMUs' `.so` files, the fault
//!    FMU's, the harness programs, the wheel's extension module) needs glibc <= 2.17 and only
//!    system libraries ([`crate::glibc_audit`])
//! 6. `cargo test --workspace` (includes the golden-file test in xtask and the valgrind test)
//! 7. the Python verification: `pytest tests/python` against the packaged FMUs (fmpy validate,
//!    XSD, simulate, closed loop against the harness), with the release `harness` binary as
//!    `HARNESS_BIN`; fails if pytest skips any test (read from its JUnit XML report)
//! 8. the win64 binaries: exports and imports, and under Wine the S1 closed loop bit-identical to
//!    linux64 and the hardening cases ([`crate::wine_check`])
//! 9. the FMI 3.0 binaries of all three platforms: exports, imports and glibc versions, and the
//!    FMI 3.0 C host's S1 and plant ME traces natively, under Wine and under qemu-aarch64, equal
//!    bit for bit to each other and to the FMI 2.0 host's ([`crate::wine_check::run_fmi3`])

use std::time::Instant;

use std::path::PathBuf;

use anyhow::{Context, bail};

use crate::package::{fmu_dir, package, package_test_fmus, test_fmu_dir};
use crate::paths::{repo_root, target_dir};
use crate::platform;
use crate::run::{cargo, cargo_program, run, status_of};

struct Step {
    name: &'static str,
    action: fn() -> anyhow::Result<()>,
}

const STEPS: &[Step] = &[
    Step {
        name: "format (cargo fmt --check)",
        action: || cargo(&["fmt", "--all", "--check"]),
    },
    Step {
        name: "test environment: venv, xmllint, valgrind (scripts/setup_venv.sh)",
        action: || run("bash", &["scripts/setup_venv.sh"]),
    },
    Step {
        name: "lints (cargo clippy -D warnings)",
        action: || cargo(&["clippy", "--workspace", "--all-targets", "--", "-D", "warnings"]),
    },
    Step {
        name: "package FMUs",
        action: || {
            package(&fmu_dir(), &platform::default_set()?)?;
            package_test_fmus(&test_fmu_dir(), &platform::default_set()?).map(|_| ())
        },
    },
    Step {
        name: "reproducible packaging: built again from a copy at another path, archives byte-identical",
        action: crate::reproducibility::run,
    },
    Step {
        name: "glibc audit: every shipped Linux binary needs glibc <= 2.17 and system libraries only",
        action: || crate::glibc_audit::run(&[]),
    },
    Step {
        name: "Rust tests (cargo test --workspace)",
        action: rust_tests,
    },
    Step {
        name: "FMU verification with fmpy (pytest tests/python)",
        action: python_tests,
    },
    Step {
        name: "win64 binaries: exports, imports, S1 under Wine bit-identical to linux64, hardening",
        action: crate::wine_check::run,
    },
    Step {
        name: "FMI 3.0 binaries (x86_64-linux, x86_64-windows, aarch64-linux): exports, imports, S1 and ME \
               through the FMI 3.0 C host natively, under Wine and under qemu-aarch64, bit-identical to FMI 2.0",
        action: crate::wine_check::run_fmi3,
    },
];

/// `cargo test --workspace`, told where the packaged FMUs are (`EHRA_FMU_DIR`, read by every
/// test that loads them: tests/src/fmu_dir.rs).
fn rust_tests() -> anyhow::Result<()> {
    let (fmus, test_fmus) = (fmu_dir(), test_fmu_dir());
    let status = status_of(
        &cargo_program(),
        &["test", "--workspace"],
        &[
            ("EHRA_FMU_DIR", fmus.as_os_str()),
            ("TEST_FMU_DIR", test_fmus.as_os_str()),
        ],
    )?;
    if !status.success() {
        bail!("`cargo test --workspace` failed ({status})");
    }
    Ok(())
}

/// The release `harness` binary and its external subcommands (`harness-paper`, `harness-sweep`,
/// `harness-write-ssp`, which the documentation's examples call) that the Python tests run
/// (`HARNESS_BIN`): the
/// shipped ones ([`crate::package::build_harness_programs`], linked against glibc 2.17), built
/// here so that no test calls `cargo run` (which can wait on cargo's build lock with its message
/// swallowed by the test's captured output).
fn release_harness() -> anyhow::Result<PathBuf> {
    let bin =
        crate::package::build_harness_programs()?.join(format!("harness{}", std::env::consts::EXE_SUFFIX));
    if !bin.is_file() {
        bail!("the release build did not produce {}", bin.display());
    }
    Ok(bin)
}

fn python_tests() -> anyhow::Result<()> {
    let python = repo_root().join(".venv/bin/python");
    let fmus = fmu_dir();
    let harness = release_harness()?;
    let junit = target_dir().join("pytest-junit.xml");
    // A report left from an earlier run must not be read as this run's.
    if junit.exists() {
        std::fs::remove_file(&junit).with_context(|| format!("cannot remove the old {}", junit.display()))?;
    }
    let junit_arg = format!("--junitxml={}", junit.display());
    let status = status_of(
        &python.to_string_lossy(),
        &[
            "-m",
            "pytest",
            "tests/python",
            "-v",
            "-rs",
            "-p",
            "no:cacheprovider",
            &junit_arg,
        ],
        &[
            ("EHRA_FMU_DIR", fmus.as_os_str()),
            ("TEST_FMU_DIR", test_fmu_dir().as_os_str()),
            ("HARNESS_BIN", harness.as_os_str()),
        ],
    )?;
    match status.code() {
        Some(0) => {}
        // pytest's "no tests were collected": a suite that checks nothing is a failure.
        Some(5) => bail!("pytest collected no tests in tests/python"),
        _ => bail!("pytest failed ({status})"),
    }
    let xml = std::fs::read_to_string(&junit)
        .with_context(|| format!("pytest wrote no report at {}", junit.display()))?;
    let report = JunitReport::parse(&xml).with_context(|| format!("in {}", junit.display()))?;
    if report.tests == 0 {
        bail!("pytest ran no tests in tests/python");
    }
    // Every test in tests/python is one CI is meant to run: a skip (a missing FMU, module or
    // tool turned into `pytest.skip`/`importorskip`, or an xfail) would let a regression through.
    if !report.skipped.is_empty() {
        bail!(
            "pytest skipped {} of {} tests; every test in tests/python must run:\n  {}",
            report.skipped.len(),
            report.tests,
            report.skipped.join("\n  ")
        );
    }
    println!("pytest: {} tests run, 0 skipped", report.tests);
    Ok(())
}

/// What pytest's JUnit XML report says: the number of test cases and the skipped ones
/// (`<testcase><skipped message=…/></testcase>`, xfails included) as `id: reason`.
#[derive(Debug, PartialEq)]
struct JunitReport {
    tests: usize,
    skipped: Vec<String>,
}

impl JunitReport {
    fn parse(xml: &str) -> anyhow::Result<Self> {
        let doc = roxmltree::Document::parse(xml).context("not a JUnit XML report")?;
        let mut tests = 0;
        let mut skipped = Vec::new();
        for case in doc.descendants().filter(|n| n.has_tag_name("testcase")) {
            tests += 1;
            if let Some(skip) = case.children().find(|n| n.has_tag_name("skipped")) {
                skipped.push(format!(
                    "{}::{}: {}",
                    case.attribute("classname").unwrap_or("?"),
                    case.attribute("name").unwrap_or("?"),
                    skip.attribute("message").unwrap_or("(no reason given)")
                ));
            }
        }
        // The suites' own counts must agree (a report cut short would not).
        let declared: usize = doc
            .descendants()
            .filter(|n| n.has_tag_name("testsuite"))
            .map(|n| {
                n.attribute("skipped")
                    .and_then(|v| v.parse::<usize>().ok())
                    .unwrap_or(0)
            })
            .sum();
        if declared != skipped.len() {
            bail!(
                "the report declares {declared} skipped tests but lists {}",
                skipped.len()
            );
        }
        Ok(Self { tests, skipped })
    }
}

pub fn run_all() -> anyhow::Result<()> {
    let started = Instant::now();
    let mut timings = Vec::new();
    for (i, step) in STEPS.iter().enumerate() {
        println!("\n=== xtask test [{}/{}]: {}", i + 1, STEPS.len(), step.name);
        let t = Instant::now();
        if let Err(e) = (step.action)() {
            eprintln!(
                "\nxtask test: FAILED at step {}/{} ({}) after {:.0} s: {e:#}",
                i + 1,
                STEPS.len(),
                step.name,
                started.elapsed().as_secs_f64()
            );
            std::process::exit(1);
        }
        timings.push((step.name, t.elapsed().as_secs_f64()));
    }
    println!();
    for (name, secs) in &timings {
        println!("  {secs:>7.1} s  {name}");
    }
    println!(
        "xtask test: all {} steps passed in {:.0} s",
        STEPS.len(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::JunitReport;

    /// Seen to fail with the `skipped` child ignored (every report then passes).
    #[test]
    fn skipped_tests_are_found_in_the_junit_report() {
        let xml = r#"<?xml version="1.0" encoding="utf-8"?><testsuites><testsuite name="pytest" errors="0" failures="0" skipped="1" tests="3">
<testcase classname="test_a" name="test_one" time="0.1"/>
<testcase classname="test_a" name="test_two" time="0.1"><skipped type="pytest.skip" message="could not import 'distributed'">skip</skipped></testcase>
<testcase classname="test_b" name="test_three[ehra_plant]" time="0.2"><system-out>x</system-out></testcase>
</testsuite></testsuites>"#;
        let r = JunitReport::parse(xml).unwrap();
        assert_eq!(r.tests, 3);
        assert_eq!(r.skipped, ["test_a::test_two: could not import 'distributed'"]);
        let clean = xml.replace(r#"skipped="1""#, r#"skipped="0""#).replace(
            r#"<skipped type="pytest.skip" message="could not import 'distributed'">skip</skipped>"#,
            "",
        );
        assert_eq!(JunitReport::parse(&clean).unwrap().skipped, Vec::<String>::new());
        // A count that disagrees with the cases listed is an error, not a pass.
        assert!(JunitReport::parse(&xml.replace(r#"skipped="1""#, r#"skipped="2""#)).is_err());
        assert!(JunitReport::parse("not xml").is_err());
    }
}
