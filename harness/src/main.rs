//! The `harness` command line: run one scenario, inspect an FMU or system; any other command is an
//! external one (`harness-NAME`, see `harness::external`).

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use harness::cli;
use harness::plan::Override;

/// harness: an FMI 2.0 and FMI 3.0 Co-Simulation master for FMUs wired by an SSP 1.0 system file.
///
/// It loads `.fmu` files through their C API, as any FMI tool does, steps them with a fixed
/// communication step in the order their declared dependencies require, and writes CSV files
/// (the `fmpy simulate` layout: "time" then `<instance>.<variable>` columns).
///
/// Typical use:
///   cargo xtask package                      # builds target/fmu/*.fmu and ehra_closed_loop.ssp
///   harness run scenarios/S1.toml -o s1.csv  # one scenario
///   harness paper                            # every scenario × every controller → results/paper/
///   harness info target/fmu/ehra_plant.fmu   # what an FMU exposes
///   harness simulate model.fmu -o out.csv    # one FMU alone, as `fmpy simulate model.fmu`
#[derive(Parser)]
#[command(name = "harness", version, verbatim_doc_comment)]
struct Cli {
    /// Show FMU log messages (-v) and the master's own progress messages (-vv).
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one scenario file (TOML; see scenarios/README.md) and write its CSV.
    Run {
        /// The scenario file, e.g. scenarios/S1.toml.
        scenario: PathBuf,
        /// Where to write the CSV [default: <scenario name>.csv in the current directory]; a name
        /// ending in .parquet writes the same columns as a Parquet file (float64, bit for bit).
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Override a parameter or input start value after everything else, e.g.
        /// `--set controller.controller=4`; an Enumeration also takes its item's name. Setting an
        /// input that the scenario schedules replaces the schedule by that constant. Repeatable.
        #[arg(long = "set", value_name = "INSTANCE.VARIABLE=VALUE")]
        overrides: Vec<Override>,
        /// Pace the run to the wall clock: each communication point waits for its absolute
        /// deadline (start + simulated time / factor). The lateness of the points, the overruns and
        /// the achieved factor are printed and written beside the CSV (<out stem>.realtime.json).
        #[arg(long)]
        real_time: bool,
        /// Simulated seconds per wall-clock second with --real-time (2: twice as fast as real time).
        #[arg(long, value_name = "F", default_value_t = 1.0, requires = "real_time")]
        real_time_factor: f64,
        /// With --real-time, spin (busy-wait) the last 100 us before each deadline instead of
        /// sleeping: less lateness, one core kept busy.
        #[arg(long, requires = "real_time")]
        real_time_spin: bool,
        /// With --real-time, what a late communication point does: continue (catch up), skip
        /// (give up the periods missed) or fail (stop the run, naming the late point).
        #[arg(long, value_enum, default_value_t = harness::realtime::Overrun::Continue, requires = "real_time")]
        overrun: harness::realtime::Overrun,
    },
    /// Simulate one FMU without a system file, as `fmpy simulate` does, and write its CSV in
    /// fmpy's result layout. Times default to the FMU's DefaultExperiment.
    Simulate {
        /// The .fmu file.
        fmu: PathBuf,
        /// Where to write the CSV [default: <model file stem>_out.csv].
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Start time in s [default: DefaultExperiment startTime, else 0].
        #[arg(long)]
        start_time: Option<f64>,
        /// Stop time in s [default: DefaultExperiment stopTime, else start + 1].
        #[arg(long)]
        stop_time: Option<f64>,
        /// Communication step in s [default, as fmpy: the output interval if given, else the
        /// DefaultExperiment stepSize doubled until at most 1000 steps, else fmpy's automatic interval].
        #[arg(long)]
        step: Option<f64>,
        /// Output interval in s. Alone, it is the communication step too (as in fmpy); with
        /// --step, a whole multiple of it [default: the step].
        #[arg(long)]
        output_interval: Option<f64>,
        /// A start value NAME=VALUE, typed by the variable (an enumeration by item name or
        /// number; a Boolean as true/false). Repeatable.
        #[arg(long = "start", value_name = "NAME=VALUE")]
        start_values: Vec<String>,
        /// Input signals: a CSV with "time" and one column per input (fmpy's layout); Real inputs
        /// are interpolated linearly, the others held; a repeated time is an event.
        #[arg(long)]
        input: Option<PathBuf>,
        /// A variable to record [default, as fmpy: every output; else up to five continuous
        /// states; else the first five variables]. Repeatable.
        #[arg(long = "output", value_name = "NAME")]
        outputs: Vec<String>,
    },
    /// Print the variables of an FMU (or the components and connections of a .ssp/.ssd).
    Info {
        /// A .fmu, .ssp or .ssd file.
        file: PathBuf,
    },
    /// Any other command NAME runs the program `harness-NAME` (next to harness, or on PATH) with
    /// the remaining arguments: `harness paper` and `harness sweep` are the EHRA study's
    /// (crate ehra-study), `harness write-ssp` writes its closed loop as an SSP archive.
    #[command(external_subcommand)]
    External(Vec<OsString>),
}

fn main() -> ExitCode {
    let args = Cli::parse();
    let args_verbose = args.verbose;
    cli::init_logging(args.verbose);
    let result = match args.command {
        Command::Run {
            scenario,
            out,
            overrides,
            real_time,
            real_time_factor,
            real_time_spin,
            overrun,
        } => (|| {
            let pacing = real_time
                .then(|| harness::realtime::RealTime::new(real_time_factor, real_time_spin, overrun))
                .transpose()?;
            cli::run_one_paced(&scenario, out.as_deref(), &overrides, args.verbose > 0, pacing)
        })(),
        Command::Simulate {
            fmu,
            out,
            start_time,
            stop_time,
            step,
            output_interval,
            start_values,
            input,
            outputs,
        } => {
            let options = harness::simulate::SimulateOptions {
                start_time,
                stop_time,
                step,
                output_interval,
                start_values,
                input,
                outputs,
                logging: args.verbose > 0,
            };
            cli::simulate_one(&fmu, out.as_deref(), &options)
        }
        Command::Info { file } => cli::info(&file),
        Command::External(args) => {
            return harness::external::run(&args, args_verbose).unwrap_or_else(|e| {
                eprintln!("error: {e:#}");
                ExitCode::FAILURE
            });
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
