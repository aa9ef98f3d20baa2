//! `cargo xtask work-precision [-- ARGS]`: the work–precision study of the plant's Co-Simulation
//! solver (issue 15 item 7). Builds and runs `tests/src/bin/work_precision.rs` in release (the
//! wall times per step it reports are only meaningful optimised), which writes
//! `target/work-precision/{work_precision.md, work_precision.csv, work_precision.svg,
//! reference_check.csv, steps.csv}`: every candidate method (`solver` 5 and 8) against the
//! independent reference (`tests/reference`), where the steps go, the cost of forced stops and the
//! Jacobian's spectrum along the runs.
//! It needs no FMU: the plant and the controller run in process.

use anyhow::Result;

use crate::run;

pub fn run(extra: &[String]) -> Result<()> {
    let mut args = vec![
        "run",
        "--release",
        "--quiet",
        "-p",
        "integration-tests",
        "--bin",
        "work_precision",
        "--",
    ];
    args.extend(extra.iter().map(String::as_str));
    run::cargo(&args)
}
