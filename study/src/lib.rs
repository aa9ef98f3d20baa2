//! `ehra-study`: the applications of the `harness` master to the EHRA of the paper. It is the only
//! crate that knows the variables `plant.theta`, the controller ids, the claim thresholds and the
//! closed loop's wiring; the master itself stays a general FMI 2.0 and 3.0 Co-Simulation master.
//!
//! - [`paper`]: `harness paper`, every scenario × the four controllers, then [`write_study`];
//! - [`write_study`] and its modules: from the recorded runs (scenario × controller) to the SPEC §6
//!   metrics, the verdict on each claim of the paper, `metrics.json`, `report.md` and the plots
//!   that mirror the paper's figures;
//! - [`closed_loop`]: the paper's closed loop written as an SSP 1.0 archive;
//! - [`sweep`]: `harness sweep`, studies of thousands of closed loops (grids, Monte Carlo) on
//!   every core, with streamed, resumable results.
//!
//! ```no_run
//! use std::path::Path;
//! use ehra_study::{StudyMeta, read_csv, write_study};
//!
//! let out = Path::new("results/paper");
//! let runs = vec![read_csv(&out.join("S1/pid.csv"), "S1", "pid")?];
//! let summary = write_study(out, &runs, &StudyMeta::default())?;
//! println!("{}", summary.report_md.display());
//! # anyhow::Ok(())
//! ```

pub mod claims;

/// Points `scenario` at another system file (`harness paper --system`, `harness sweep
/// --system`): `system`, resolved against the working directory, replaces the one the file
/// names. `cargo xtask paper` and `sweep` use it to run on their host-only packages in
/// `target/fmu-host/` while the scenario files name `target/fmu/`.
pub fn use_system(
    scenario: &mut harness::scenario::ScenarioFile,
    system: &std::path::Path,
) -> anyhow::Result<()> {
    use anyhow::Context;
    let abs = std::path::absolute(system).with_context(|| format!("--system {}", system.display()))?;
    let s = &mut scenario.scenario;
    s.system = toml::Spanned::new(s.system.span(), abs.display().to_string());
    Ok(())
}
pub mod closed_loop;
pub mod filter;
pub mod metrics;
pub mod paper;
pub mod plots;
pub mod queue;
pub mod report;
pub mod series;
pub mod sweep;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow, bail};
use serde::Serialize;

pub use claims::{Claim, MetricsTable, Verdict};
pub use metrics::{Limits, RunMetrics};
pub use plots::PlotFile;
pub use series::{RunSeries, read_csv};

/// What the caller knows about the study and wants reported with it.
#[derive(Debug, Clone, Default, Serialize)]
pub struct StudyMeta {
    /// Parameter values used, by name, as they should be shown (e.g. `controller.Ts` → `0.01 s`).
    pub parameters: BTreeMap<String, String>,
    /// Assumptions and choices in words (the SPEC's [A] and [N] items that shape the results).
    pub assumptions: Vec<String>,
    /// One line per scenario id: reference, payload, gain set, paper figures.
    pub scenarios: BTreeMap<String, String>,
    /// Saturation and stops for the sanity metrics of a run that has no entry in `run_limits`.
    pub limits: Limits,
    /// The limits of each run (`"S1/pid"`), from the values the run actually used (what its
    /// scenario set, else the FMU's default); see [`Self::limits_of`].
    pub run_limits: BTreeMap<String, Limits>,
}

impl StudyMeta {
    /// The key of a run in `run_limits`.
    pub fn run_key(scenario: &str, controller: &str) -> String {
        format!("{scenario}/{controller}")
    }

    /// The limits the metrics of one run use: its entry in `run_limits`, else `limits`.
    pub fn limits_of(&self, scenario: &str, controller: &str) -> Limits {
        self.run_limits
            .get(&Self::run_key(scenario, controller))
            .copied()
            .unwrap_or(self.limits)
    }
}

/// What [`write_study`] wrote and found.
#[derive(Debug, Clone)]
pub struct StudySummary {
    pub metrics_json: PathBuf,
    pub report_md: PathBuf,
    pub plots: Vec<PlotFile>,
    pub table: MetricsTable,
    pub claims: Vec<Claim>,
    pub orders: Vec<Claim>,
    /// Wall time of the whole study (metrics, report, plots).
    pub elapsed: Duration,
}

/// The metrics of every run and the verdicts, before anything is written.
#[derive(Debug, Clone)]
pub struct Analysis {
    pub table: MetricsTable,
    pub claims: Vec<Claim>,
    pub orders: Vec<Claim>,
}

/// Computes the metrics of every run and judges the claims and the order-of-magnitude checks.
pub fn analyse(runs: &[RunSeries], meta: &StudyMeta) -> Result<Analysis> {
    let mut table = MetricsTable::new();
    for run in runs {
        let m = metrics::compute(run, &meta.limits_of(&run.scenario, &run.controller))?;
        if table
            .entry(run.scenario.clone())
            .or_default()
            .insert(run.controller.clone(), m)
            .is_some()
        {
            bail!("run {}/{} is given twice", run.scenario, run.controller);
        }
    }
    let claims = claims::evaluate_claims(&table);
    let orders = claims::evaluate_orders(&table);
    Ok(Analysis {
        table,
        claims,
        orders,
    })
}

/// Computes the metrics of every run, judges the claims and writes `metrics.json`, `report.md` and
/// `plots/<scenario>/<kind>.{png,svg}` into `out_dir`. Plots of different scenarios are drawn in parallel.
pub fn write_study(out_dir: &Path, runs: &[RunSeries], meta: &StudyMeta) -> Result<StudySummary> {
    write_study_with(out_dir, runs, meta, |table| plot_all(out_dir, runs, table))
}

/// [`write_study`] with the plots already drawn (by [`plots::plot_scenario`], one entry per
/// scenario, in any order), as `harness paper` draws them while its other runs go on.
pub fn write_study_plotted(
    out_dir: &Path,
    runs: &[RunSeries],
    meta: &StudyMeta,
    plotted: Vec<(String, Result<Vec<PlotFile>>)>,
) -> Result<StudySummary> {
    write_study_with(out_dir, runs, meta, |_| in_paper_order(plotted))
}

fn write_study_with(
    out_dir: &Path,
    runs: &[RunSeries],
    meta: &StudyMeta,
    plot: impl FnOnce(&MetricsTable) -> Result<Vec<PlotFile>>,
) -> Result<StudySummary> {
    let start = Instant::now();
    std::fs::create_dir_all(out_dir).with_context(|| format!("cannot create {}", out_dir.display()))?;
    let Analysis {
        table,
        claims,
        orders,
    } = analyse(runs, meta)?;
    let plots = plot(&table)?;

    let data = report::StudyData {
        table: &table,
        claims: &claims,
        orders: &orders,
        plots: &plots,
        meta,
    };
    let metrics_json = out_dir.join("metrics.json");
    report::write_json(&metrics_json, &data)?;
    let report_md = out_dir.join("report.md");
    std::fs::write(&report_md, report::render_markdown(&data))
        .with_context(|| format!("cannot write {}", report_md.display()))?;
    Ok(StudySummary {
        metrics_json,
        report_md,
        plots,
        table,
        claims,
        orders,
        elapsed: start.elapsed(),
    })
}

/// Plots every scenario, spreading the scenarios over the available cores.
fn plot_all(out_dir: &Path, runs: &[RunSeries], table: &MetricsTable) -> Result<Vec<PlotFile>> {
    let mut scenarios: Vec<&String> = table.keys().collect();
    scenarios.sort_by_key(|s| claims::paper_order(s));
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, scenarios.len().max(1));
    let results: Mutex<Vec<(String, Result<Vec<PlotFile>>)>> = Mutex::new(Vec::new());
    queue::work_queue(
        &scenarios,
        vec![(); threads],
        |(), _, scenario| {
            let of_scenario: Vec<&RunSeries> = runs.iter().filter(|r| &r.scenario == *scenario).collect();
            // A panic while drawing is an error of that scenario's plots.
            let drawn = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                plots::plot_scenario(out_dir, scenario, &of_scenario)
            }))
            .unwrap_or_else(|_| Err(anyhow!("drawing the plots of {scenario} panicked")));
            results
                .lock()
                .expect("no panics while holding the lock")
                .push((scenario.to_string(), drawn));
            true
        },
        || (),
    );
    let results = results.into_inner().expect("threads joined");
    in_paper_order(results)
}

/// The plots of every scenario, scenarios in paper order; the first scenario that failed fails all.
fn in_paper_order(mut plotted: Vec<(String, Result<Vec<PlotFile>>)>) -> Result<Vec<PlotFile>> {
    plotted.sort_by_key(|(scenario, _)| claims::paper_order(scenario));
    let mut all = Vec::new();
    for (_, r) in plotted {
        all.extend(r?);
    }
    Ok(all)
}

#[cfg(test)]
mod tests;

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
