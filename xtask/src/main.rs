//! Project automation, run as `cargo xtask <command>` (alias in `.cargo/config.toml`):
//!
//! - `package`: build the cdylibs in release (host and, on Linux, win64) and write
//!   `target/fmu/<id>.fmu` (and the test-only FMUs of `tests/foreign-fmus` to `target/test-fmu/`)
//! - `test`: the whole test suite (fmt, clippy, package, cargo test, fmpy checks)
//! - `paper`: package the host's binaries into `target/fmu-host/`, then run the paper's study
//!   with the harness on them (`target/fmu/` is left as `package` wrote it)
//! - `sweep`: the same packaging, then run the shipped studies with `harness sweep`
//! - `golden`: rewrite `modelDescription/golden/*.xml` from the variable tables
//! - `glibc-audit`: every shipped Linux binary needs glibc <= 2.17 and system libraries only
//! - `wine-check`: the win64 binaries' checks under Wine (the last step of `test`)
//! - `work-precision`: the plant solver's work–precision study into `target/work-precision/`

mod cross;
mod docs;
mod fmi3;
mod fmus;
mod glibc_audit;
mod golden;
mod package;
mod paths;
mod platform;
mod reproducibility;
mod run;
mod sweep;
mod test_suite;
mod win64;
mod wine_check;
mod work_precision;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "cargo xtask",
    bin_name = "cargo xtask",
    about = "EHRA FMU toolkit automation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build the FMUs: target/fmu/ehra_plant.fmu, target/fmu/ehra_controller.fmu (and the .ssp).
    Package {
        /// Platforms to carry binaries for (repeat or comma-separate); by default the host's and,
        /// on Linux, win64 and aarch64-linux (cross-built; aarch64-linux in the FMI 3.0 archives
        /// only). `--platform linux64` is the quick local loop.
        #[arg(long = "platform", value_parser = platform::parse, value_delimiter = ',')]
        platforms: Vec<platform::Platform>,
    },
    /// Run the whole test suite, stopping at the first failure.
    Test,
    /// Package the host's binaries into target/fmu-host/, then reproduce the paper's study on them
    /// (`harness paper --system target/fmu-host/ehra_closed_loop.ssp`); extra arguments go to
    /// the harness. target/fmu/ is not touched.
    Paper {
        /// Arguments for `harness paper` (e.g. `--only S1 --jobs 2`).
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        harness_args: Vec<String>,
    },
    /// Rewrite modelDescription/golden/*.xml from the variable tables (review the diff).
    Golden,
    /// Check the packaged win64 binaries (exports, imports; S1 and hardening under Wine), the
    /// last step of `cargo xtask test`.
    WineCheck,
    /// Check that every shipped Linux binary (the FMUs' `.so` files of both FMI versions and
    /// both processors, the fault FMU's, the harness programs, the wheel's extension module)
    /// needs glibc <= 2.17 and only system libraries; names each file, symbol and version that
    /// does not (builds the fault FMU and the harness programs first).
    GlibcAudit {
        /// ELF files to audit instead of the shipped ones (e.g. an older build's).
        files: Vec<std::path::PathBuf>,
    },
    /// Check the packaged FMI 3.0 binaries of every platform (exports, imports, glibc versions;
    /// S1 and the plant's ME through the FMI 3.0 C host on x86_64-linux, under Wine and under
    /// qemu-aarch64, bit-identical to the FMI 2.0 host), a step of `cargo xtask test`.
    Fmi3Check,
    /// Package the host's binaries into target/fmu-host/, then run every study in studies/ (or
    /// those named) with `harness sweep --system target/fmu-host/ehra_closed_loop.ssp`.
    Sweep {
        /// Study files [default: studies/*.toml].
        studies: Vec<String>,
        /// Arguments for every `harness sweep` (e.g. `--jobs 2`), after `--`.
        #[arg(last = true)]
        harness_args: Vec<String>,
    },
    /// The plant solver's work–precision study (RHS evaluations, time and error against a tight
    /// reference per tolerance, over the paper's scenarios) into target/work-precision/.
    WorkPrecision {
        /// Arguments for the study program (e.g. `--scenarios S1,S3 --rk4-substeps 0`), after `--`.
        #[arg(last = true)]
        args: Vec<String>,
    },
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Package { platforms } => {
            let platforms = if platforms.is_empty() {
                platform::default_set()?
            } else {
                platforms
            };
            package::package(&package::fmu_dir(), &platforms)?;
            package::package_test_fmus(&package::test_fmu_dir(), &platforms)?;
        }
        Command::Test => test_suite::run_all()?,
        Command::Paper { harness_args } => {
            // The study loads the host's binary only, so only that one is built (no cross build
            // slows the study down), into target/fmu-host/: target/fmu/ keeps the full archives
            // of `cargo xtask package`. The scenario files name target/fmu/: `--system` points
            // them at the host-only .ssp.
            let ssp = package::package_host_only()?;
            // `harness paper` runs `harness-paper` from the folder of `harness`: build both.
            let harness = package::build_harness_programs()?.join("harness");
            let mut args = vec!["paper".to_string()];
            args.extend(package::with_system(&ssp, &harness_args));
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            run::run(&harness.to_string_lossy(), &args)?;
        }
        Command::Golden => golden::write()?,
        Command::WineCheck => wine_check::run()?,
        Command::Fmi3Check => wine_check::run_fmi3()?,
        Command::GlibcAudit { files } => glibc_audit::run(&files)?,
        Command::Sweep {
            studies,
            harness_args,
        } => sweep::sweep(&studies, &harness_args)?,
        Command::WorkPrecision { args } => work_precision::run(&args)?,
    }
    Ok(())
}
