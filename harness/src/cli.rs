//! The commands behind the `harness` binary (kept in the library so tests and xtask can call them).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::fmu::archive::FmuArchive;
use crate::plan::{Override, build_plan};
use crate::scenario::ScenarioFile;
use crate::system::LoadedSystem;

/// A minimal `log` backend writing to stderr: warnings always, FMU messages with -v, master
/// progress with -vv.
struct StderrLogger {
    level: log::LevelFilter,
}

impl log::Log for StderrLogger {
    fn enabled(&self, m: &log::Metadata<'_>) -> bool {
        m.level() <= self.level
    }
    fn log(&self, r: &log::Record<'_>) {
        if self.enabled(r.metadata()) {
            let _ = writeln!(
                std::io::stderr().lock(),
                "[{} {}] {}",
                r.level(),
                r.target(),
                r.args()
            );
        }
    }
    fn flush(&self) {}
}

pub fn init_logging(verbose: u8) {
    let level = match verbose {
        0 => log::LevelFilter::Warn,
        1 => log::LevelFilter::Info,
        _ => log::LevelFilter::Debug,
    };
    if log::set_logger(Box::leak(Box::new(StderrLogger { level }))).is_ok() {
        log::set_max_level(level);
    }
}

/// `harness run`.
pub fn run_one(scenario: &Path, out: Option<&Path>, overrides: &[Override], logging: bool) -> Result<()> {
    run_one_paced(scenario, out, overrides, logging, None)
}

/// `harness run`, paced to the wall clock with `real_time` (`--real-time`); Ctrl-C stops it at
/// the next communication point either way.
pub fn run_one_paced(
    scenario: &Path,
    out: Option<&Path>,
    overrides: &[Override],
    logging: bool,
    real_time: Option<crate::realtime::RealTime>,
) -> Result<()> {
    let sc = ScenarioFile::load(scenario)?;
    // Everything that needs only the files is checked before any FMU binary is loaded.
    let system = LoadedSystem::open(&sc.system_path())?;
    let plan = build_plan(&system, &sc, overrides)?;
    system.load_libraries()?;
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from(format!("{}.csv", sc.id())));
    let t = std::time::Instant::now();
    let interrupt = crate::realtime::install_interrupt_handler();
    let mut pacer = crate::realtime::Pacer::new(real_time, plan.step, Some(interrupt));
    let report = crate::run::execute_paced(&plan, Some(&out), logging, false, &mut pacer)?;
    if let Some(rt) = pacer.report() {
        let json = crate::realtime::report_path(&out);
        std::fs::write(&json, serde_json::to_string_pretty(&rt)? + "\n")
            .with_context(|| format!("cannot write {}", json.display()))?;
        println!("{} → {}", rt.summary(), json.display());
    }
    match report.error {
        None => {
            if let Some(e) = &report.ended {
                println!(
                    "{e}: the run ends there; the result up to t = {} s is complete",
                    plan.start_time + report.steps_done as f64 * plan.step
                );
            }
            println!(
                "{}: {} steps of {} s, {} columns → {} ({:.3} s)",
                sc.id(),
                plan.n_steps,
                plan.step,
                plan.columns.len(),
                report.csv.as_deref().unwrap_or(&out).display(),
                t.elapsed().as_secs_f64()
            );
            Ok(())
        }
        Some(e) => bail!(
            "{e}\n(the run stopped after {} steps; what it computed is in {})",
            report.steps_done,
            report.csv.as_deref().unwrap_or(&out).display()
        ),
    }
}

/// `harness simulate`.
pub fn simulate_one(
    fmu: &Path,
    out: Option<&Path>,
    options: &crate::simulate::SimulateOptions,
) -> Result<()> {
    let out = out.map(Path::to_path_buf).unwrap_or_else(|| {
        let stem = fmu
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        PathBuf::from(format!("{stem}_out.csv"))
    });
    let t = std::time::Instant::now();
    let r = crate::simulate::simulate(fmu, &out, options)?;
    if let Some(e) = &r.error {
        bail!(
            "{e}\n(the simulation stopped at t = {} s; the {} rows computed are in {})",
            r.end_time,
            r.rows,
            r.csv.display()
        );
    }
    if let Some(m) = &r.ended {
        println!("{m}; the result up to t = {} s is complete", r.end_time);
    }
    if r.retried_steps > 0 {
        println!(
            "{} discarded steps were redone in smaller pieces (the FMU can restore its state)",
            r.retried_steps
        );
    }
    println!(
        "{}: {} rows, t = {} … {} s (step {} s) → {} ({:.3} s)",
        fmu.display(),
        r.rows,
        r.start_time,
        r.end_time,
        r.step,
        r.csv.display(),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `harness info`.
pub fn info(file: &Path) -> Result<()> {
    let ext = file
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if ext == "ssp" || ext == "ssd" {
        let sys = crate::ssp::read_system(file)?;
        println!("system \"{}\" ({})", sys.name, file.display());
        for c in &sys.components {
            println!(
                "  component {} ← {} ({} bound parameters)",
                c.name,
                c.source,
                c.parameters.len()
            );
            for (n, v) in &c.parameters {
                println!("      {n} = {v}");
            }
        }
        for c in &sys.connections {
            println!(
                "  {}.{} → {}.{}",
                c.start_element, c.start_connector, c.end_element, c.end_connector
            );
        }
        let e = sys.default_experiment;
        println!(
            "  experiment: start {:?} stop {:?} step {:?}",
            e.start_time, e.stop_time, e.step_size
        );
        return Ok(());
    }
    // Read from the archive: nothing is unpacked, however large the archive is.
    let fmu = FmuArchive::open(file)?;
    let md = &fmu.model_description;
    match &md.fmi3 {
        None => {
            println!(
                "{} (modelIdentifier {}, guid {})",
                md.model_name, md.model_identifier, md.guid
            );
            println!(
                "  canHandleVariableCommunicationStepSize={} canGetAndSetFMUstate={} canRunAsynchronuously={}",
                md.can_handle_variable_step, md.can_get_and_set_state, md.can_run_asynchronously
            );
        }
        Some(f3) => {
            println!(
                "{} (FMI {}, modelIdentifier {}, instantiationToken {})",
                md.model_name, f3.version_text, md.model_identifier, md.guid
            );
            let interfaces: Vec<&str> = [
                (f3.co_simulation, "CoSimulation"),
                (f3.model_exchange, "ModelExchange"),
                (f3.scheduled_execution, "ScheduledExecution"),
            ]
            .into_iter()
            .filter_map(|(has, name)| has.then_some(name))
            .collect();
            println!(
                "  interfaces: {} (the harness imports CoSimulation)",
                interfaces.join(", ")
            );
            println!(
                "  canHandleVariableCommunicationStepSize={} canGetAndSetFMUState={} canSerializeFMUState={} \
                 needsExecutionTool={}",
                md.can_handle_variable_step,
                md.can_get_and_set_state,
                f3.can_serialize_state,
                md.needs_execution_tool
            );
            println!(
                "  hasEventMode={} providesIntermediateUpdate={} mightReturnEarlyFromDoStep={} \
                 canReturnEarlyAfterIntermediateUpdate={} fixedInternalStepSize={} maxOutputDerivativeOrder={}",
                f3.has_event_mode,
                f3.provides_intermediate_update,
                f3.might_return_early,
                f3.can_return_early_after_intermediate_update,
                f3.fixed_internal_step_size
                    .map(|s| s.to_string())
                    .unwrap_or_else(|| "-".into()),
                f3.max_output_derivative_order
            );
        }
    }
    for u in md.unsupported() {
        println!("  the harness cannot run it: {u}");
    }
    if let Some(e) = md.default_experiment {
        println!(
            "  default experiment: start {:?} stop {:?} step {:?} tolerance {:?}",
            e.start_time, e.stop_time, e.step_size, e.tolerance
        );
    }
    println!(
        "{:<22} {:>4} {:<12} {:<11} {:<11} {:>14} unit",
        "name", "vr", "causality", "variability", "type", "start"
    );
    for v in &md.variables {
        let start = v.start.as_ref().map(|s| s.to_string()).unwrap_or_default();
        println!(
            "{:<22} {:>4} {:<12} {:<11} {:<11} {:>14} {}",
            v.name,
            v.value_reference,
            v.causality.to_string(),
            format!("{:?}", v.variability).to_lowercase(),
            if md.fmi3.is_some() {
                v.var_type.fmi3_name().to_string()
            } else {
                v.var_type.to_string()
            },
            start,
            v.unit.as_deref().unwrap_or("")
        );
    }
    for o in &md.outputs {
        let deps = match &o.dependencies {
            None => "all inputs (not declared)".to_string(),
            Some(d) if d.is_empty() => "none".into(),
            Some(d) => d
                .iter()
                .map(|&i| md.variables[i].name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        };
        println!(
            "  output {} depends directly on: {deps}",
            md.variables[o.variable].name
        );
    }
    Ok(())
}
