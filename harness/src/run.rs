//! Executing a [`Plan`]: the fixed-step co-simulation loop with integer time t_k = t0 + k·h.
//!
//! Order: instantiate all → fmi2SetupExperiment → parameters → fmi2EnterInitializationMode →
//! inputs (bound start values and schedules at t0) → fmi2ExitInitializationMode. Then at each
//! communication point t_k, k = 0..=N: set scheduled inputs, run the exchanges in dependency order
//! (for the paper's loop exactly SPEC §4: plant outputs → controller inputs → pump_speed_cmd →
//! plant input), record a row, and unless k = N call fmi2DoStep(t_k, h) on every instance.
//!
//! An FMU that ends the simulation (fmi2Discard from fmi2DoStep with fmi2Terminated = true, FMI
//! 2.0.1 §4.2.3) stops the run cleanly: the CSV holds every communication point up to the last
//! one reached and is complete ([`RunReport::ended`] says who ended it and when). A Discard
//! without termination is an error here (a system's step is not retried).
//!
//! The loop is written once, [`Stepper::run`]; what is recorded are its [`Observer`]s: the CSV
//! file ([`CsvRecorder`], or [`ParquetRecorder`] for `-o x.parquet`: [`Recorder`]), the in-memory series ([`Samples`]; the Python `simulate` and the paper
//! study), the sweep's rows (`ehra-study`), progress messages ([`LogProgress`]). Initialisation
//! and the reading of a step's outcome are shared with `harness simulate` ([`crate::master`]).

use std::path::{Path, PathBuf};

use anyhow::Result;

use crate::algorithm::Direction;
use crate::fmu::{AnyInstance, Slave, VarType};
use crate::master::{self, Stepped};
use crate::parquet_out::ParquetRecorder;
use crate::plan::Plan;
use crate::realtime::{NoPace, Pace};
use crate::recorder::CsvRecorder;

pub use crate::master::Ended;

#[derive(Debug, Clone)]
pub struct RunReport {
    /// The CSV written (`*.incomplete.csv` if the run failed), when one was asked for.
    pub csv: Option<PathBuf>,
    pub complete: bool,
    pub steps_done: u64,
    /// Why the run stopped early.
    pub error: Option<String>,
    /// Set when an FMU ended the simulation before the stop time (the run is complete).
    pub ended: Option<Ended>,
    /// The recorded samples, when asked for (exactly what the CSV holds: its float format
    /// round-trips).
    pub samples: Option<Samples>,
}

/// Recorded samples of one run: `columns[j][k]` is column `plan.columns[j]` at `time[k]`.
#[derive(Debug, Clone, Default)]
pub struct Samples {
    pub time: Vec<f64>,
    pub columns: Vec<Vec<f64>>,
}

impl Samples {
    /// Room for every communication point of `plan`.
    pub fn for_plan(plan: &Plan) -> Self {
        let n = plan.n_steps as usize + 1;
        Self {
            time: Vec::with_capacity(n),
            columns: vec![Vec::with_capacity(n); plan.columns.len()],
        }
    }
}

/// What watches the master loop ([`Stepper::run`]): called at every communication point t_k
/// reached, with the recorded values in `plan.columns` order, read after the exchange and before
/// the step (so a failing fmi2DoStep leaves the row of its start recorded). An error stops the
/// run like a failed FMU call.
pub trait Observer {
    fn observe(&mut self, k: u64, t: f64, row: &[f64]) -> Result<()>;
}

impl Observer for Samples {
    fn observe(&mut self, _k: u64, t: f64, row: &[f64]) -> Result<()> {
        self.time.push(t);
        for (c, v) in self.columns.iter_mut().zip(row) {
            c.push(*v);
        }
        Ok(())
    }
}

impl Observer for CsvRecorder {
    #[inline]
    fn observe(&mut self, _k: u64, t: f64, row: &[f64]) -> Result<()> {
        self.write_row(t, row)
    }
}

/// The run's file: CSV, or Parquet for a name ending in `.parquet`.
pub enum Recorder {
    Csv(CsvRecorder),
    Parquet(Box<ParquetRecorder>),
}

impl Recorder {
    /// A recorder for `path`, by its extension.
    pub fn create(path: &Path, columns: &[String]) -> Result<Self> {
        Ok(if crate::parquet_out::is_parquet(path) {
            Self::Parquet(Box::new(ParquetRecorder::create(path, columns)?))
        } else {
            Self::Csv(CsvRecorder::create(path, columns)?)
        })
    }

    /// Close a complete run; returns its path.
    pub fn finish(self) -> Result<PathBuf> {
        match self {
            Self::Csv(r) => r.finish(),
            Self::Parquet(r) => r.finish(),
        }
    }

    /// Close what was computed as `*.incomplete.csv` / `*.incomplete.parquet`; returns the path.
    pub fn abandon(self) -> Result<PathBuf> {
        match self {
            Self::Csv(r) => r.abandon(),
            Self::Parquet(r) => r.abandon(),
        }
    }
}

impl Observer for Recorder {
    #[inline]
    fn observe(&mut self, _k: u64, t: f64, row: &[f64]) -> Result<()> {
        match self {
            Self::Csv(r) => r.write_row(t, row),
            Self::Parquet(r) => r.write_row(t, row),
        }
    }
}

/// Progress as `log` messages (debug level: `harness run -vv`), at every tenth of the run.
pub struct LogProgress {
    name: String,
    every: u64,
    n_steps: u64,
}

impl LogProgress {
    pub fn new(name: &str, plan: &Plan) -> Self {
        Self {
            name: name.to_string(),
            every: (plan.n_steps / 10).max(1),
            n_steps: plan.n_steps,
        }
    }
}

impl Observer for LogProgress {
    fn observe(&mut self, k: u64, t: f64, _row: &[f64]) -> Result<()> {
        if k % self.every == 0 || k == self.n_steps {
            log::debug!("{}: t = {t} s, step {k} of {}", self.name, self.n_steps);
        }
        Ok(())
    }
}

/// Scratch buffers reused at every step, so the loop does not allocate for Real and Integer
/// exchanges (`Instance::get_booleans`/`set_booleans` still convert through a temporary `Vec`).
struct Buffers {
    slots: Vec<f64>,
    reals: Vec<f64>,
    ints: Vec<i32>,
    bools: Vec<bool>,
    row: Vec<f64>,
}

/// Instantiate and initialise the plan's instances.
pub fn initialise(plan: &Plan, logging: bool) -> Result<Vec<AnyInstance>> {
    let mut insts = Vec::with_capacity(plan.instances.len());
    for ip in &plan.instances {
        insts.push(AnyInstance::new(ip.fmu.clone(), &ip.name, logging)?);
    }
    initialise_instances(plan, &mut insts)?;
    Ok(insts)
}

/// Initialise instantiated (or reset) slaves, one per `plan.instances`, in that order.
fn initialise_instances<S: Slave>(plan: &Plan, insts: &mut [S]) -> Result<()> {
    let setups: Vec<master::Setup<'_>> = plan
        .instances
        .iter()
        .map(|ip| master::Setup {
            tolerance: None,
            start: plan.start_time,
            stop: Some(plan.stop_time()),
            settings: &ip.settings,
        })
        .collect();
    master::initialise(insts, &setups, |insts| {
        for si in &plan.inputs {
            insts[si.instance].set_reals(&[si.vr], &[si.schedule.value_at(plan.start_time)])?;
        }
        Ok(())
    })
}

/// The exchanges and recording at one communication point.
#[inline]
fn communicate<S: Slave>(plan: &Plan, insts: &mut [S], b: &mut Buffers, t: f64) -> Result<()> {
    for si in &plan.inputs {
        insts[si.instance].set_reals(&[si.vr], &[si.schedule.value_at(t)])?;
    }
    for ex in &plan.exchanges {
        let inst = &mut insts[ex.instance];
        let n = ex.vrs.len();
        match (ex.direction, ex.api) {
            (Direction::Get, VarType::Real) => {
                inst.get_reals(&ex.vrs, &mut b.reals[..n])?;
                for (k, &s) in ex.slots.iter().enumerate() {
                    b.slots[s] = b.reals[k];
                }
            }
            (Direction::Set, VarType::Real) => {
                for (k, &s) in ex.slots.iter().enumerate() {
                    b.reals[k] = b.slots[s];
                }
                inst.set_reals(&ex.vrs, &b.reals[..n])?;
            }
            (Direction::Get, VarType::Integer) => {
                inst.get_integers(&ex.vrs, &mut b.ints[..n])?;
                for (k, &s) in ex.slots.iter().enumerate() {
                    b.slots[s] = b.ints[k] as f64;
                }
            }
            (Direction::Set, VarType::Integer) => {
                for (k, &s) in ex.slots.iter().enumerate() {
                    b.ints[k] = b.slots[s] as i32;
                }
                inst.set_integers(&ex.vrs, &b.ints[..n])?;
            }
            (Direction::Get, _) => {
                inst.get_booleans(&ex.vrs, &mut b.bools[..n])?;
                for (k, &s) in ex.slots.iter().enumerate() {
                    b.slots[s] = if b.bools[k] { 1.0 } else { 0.0 };
                }
            }
            (Direction::Set, _) => {
                for (k, &s) in ex.slots.iter().enumerate() {
                    b.bools[k] = b.slots[s] != 0.0;
                }
                inst.set_booleans(&ex.vrs, &b.bools[..n])?;
            }
        }
    }
    for g in &plan.record {
        let inst = &mut insts[g.instance];
        let n = g.vrs.len();
        match g.api {
            VarType::Real => inst.get_reals(&g.vrs, &mut b.row[g.columns.clone()])?,
            VarType::Integer => {
                inst.get_integers(&g.vrs, &mut b.ints[..n])?;
                for (k, c) in g.columns.clone().enumerate() {
                    b.row[c] = b.ints[k] as f64;
                }
            }
            _ => {
                inst.get_booleans(&g.vrs, &mut b.bools[..n])?;
                for (k, c) in g.columns.clone().enumerate() {
                    b.row[c] = if b.bools[k] { 1.0 } else { 0.0 };
                }
            }
        }
    }
    Ok(())
}

fn buffers(plan: &Plan) -> Buffers {
    let widest = plan
        .exchanges
        .iter()
        .map(|e| e.vrs.len())
        .chain(plan.record.iter().map(|g| g.vrs.len()))
        .max()
        .unwrap_or(0);
    Buffers {
        slots: vec![0.0; plan.n_slots],
        reals: vec![0.0; widest],
        ints: vec![0; widest],
        bools: vec![false; widest],
        row: vec![0.0; plan.columns.len()],
    }
}

/// Run `plan`, writing the CSV to `out`. An error during the run leaves `*.incomplete.csv` and is
/// returned in the report (an error before the first row is returned as `Err`).
pub fn execute(plan: &Plan, out: &Path, logging: bool) -> Result<RunReport> {
    execute_into(plan, Some(out), logging, false)
}

/// [`execute`], also returning the samples in memory when `keep_samples` (saves reading the CSV
/// back).
pub fn execute_with(plan: &Plan, out: &Path, logging: bool, keep_samples: bool) -> Result<RunReport> {
    execute_into(plan, Some(out), logging, keep_samples)
}

/// Run `plan` with its observers: the CSV when `csv` names one, the samples in memory when
/// `keep_samples`, progress messages; then terminate the instances.
pub fn execute_into(plan: &Plan, csv: Option<&Path>, logging: bool, keep_samples: bool) -> Result<RunReport> {
    execute_paced(plan, csv, logging, keep_samples, &mut NoPace)
}

/// [`execute_into`] with `pace` called before each communication point ([`Stepper::run_paced`]).
pub fn execute_paced(
    plan: &Plan,
    csv: Option<&Path>,
    logging: bool,
    keep_samples: bool,
    pace: &mut dyn Pace,
) -> Result<RunReport> {
    let mut samples = keep_samples.then(|| Samples::for_plan(plan));
    let mut stepper = Stepper::with_logging(plan, logging)?;
    let mut rec = csv.map(|p| Recorder::create(p, &plan.columns)).transpose()?;
    let mut progress = LogProgress::new("run", plan);
    let mut observers: Vec<&mut dyn Observer> = vec![&mut progress];
    if let Some(r) = rec.as_mut() {
        observers.push(r);
    }
    if let Some(s) = samples.as_mut() {
        observers.push(s);
    }
    let run = stepper.run_paced(&mut observers, pace);
    drop(observers);
    let result = run.result.and_then(|ended| {
        stepper.terminate()?;
        Ok(ended)
    });
    drop(stepper);
    let steps_done = run.steps_done;
    match result {
        Ok(ended) => Ok(RunReport {
            csv: rec.map(Recorder::finish).transpose()?,
            complete: true,
            steps_done,
            error: None,
            ended,
            samples,
        }),
        Err(e) => Ok(RunReport {
            csv: rec.map(Recorder::abandon).transpose()?,
            complete: false,
            steps_done,
            error: Some(format!("{e:#}")),
            ended: None,
            samples,
        }),
    }
}

/// How far [`Stepper::run`] got.
#[derive(Debug)]
pub struct Run {
    /// Steps completed (communication points reached minus one).
    pub steps_done: u64,
    /// `Ok(Some)` when an FMU ended the simulation; the error that stopped the run.
    pub result: Result<Option<Ended>>,
}

/// The master's loop state over slaves `S` ([`AnyInstance`], FMI 2.0 or 3.0 by the FMU, by default): [`Stepper::run`]
/// is the loop; [`Stepper::step`] one communication point of it (benchmarks, tools).
pub struct Stepper<'p, S: Slave = AnyInstance> {
    plan: &'p Plan,
    instances: Vec<S>,
    buffers: Buffers,
    ended: Option<Ended>,
}

impl<'p> Stepper<'p, AnyInstance> {
    /// Instantiate and initialise the plan's instances.
    pub fn new(plan: &'p Plan) -> Result<Self> {
        Self::with_logging(plan, false)
    }

    /// [`Stepper::new`], passing the FMUs' log messages on when `logging` (fmi2Instantiate
    /// loggingOn).
    pub fn with_logging(plan: &'p Plan, logging: bool) -> Result<Self> {
        Ok(Self {
            plan,
            instances: initialise(plan, logging)?,
            buffers: buffers(plan),
            ended: None,
        })
    }
}

impl<'p, S: Slave> Stepper<'p, S> {
    /// Run `plan` again on the instances of an earlier run of a plan with the same instances (a
    /// sweep changes only parameter values between runs): reset each (fmi2Reset), then
    /// initialise them with `plan`'s settings. Saves instantiating per run.
    pub fn reuse(plan: &'p Plan, mut instances: Vec<S>) -> Result<Self> {
        anyhow::ensure!(
            instances.len() == plan.instances.len()
                && instances
                    .iter()
                    .zip(&plan.instances)
                    .all(|(i, p)| i.name() == p.name),
            "Stepper::reuse: the instances are not those of this plan"
        );
        for inst in instances.iter_mut() {
            inst.reset()?;
        }
        initialise_instances(plan, &mut instances)?;
        Ok(Self {
            plan,
            instances,
            buffers: buffers(plan),
            ended: None,
        })
    }

    /// The instances, to [`Self::reuse`] them for the next run.
    pub fn into_instances(self) -> Vec<S> {
        self.instances
    }

    /// The master loop: at each communication point t_k = t0 + k·h, k = 0..=N, the exchanges
    /// and the recorded row ([`Self::step`]), shown to every observer, then (unless k = N) one
    /// step of every instance; it stops early when an FMU ends the simulation or a call fails.
    /// The instances are not terminated (the caller terminates them, or resets them for the next
    /// run).
    pub fn run(&mut self, observers: &mut [&mut dyn Observer]) -> Run {
        self.run_paced(observers, &mut NoPace)
    }

    /// [`Self::run`], calling `pace` before each communication point (before its inputs are set):
    /// `harness run --real-time` waits there for the point's wall-clock deadline, and Ctrl-C
    /// stops the run there ([`crate::realtime::Pacer`]). An error of `pace` stops the run like a
    /// failed FMU call, with every earlier point recorded.
    pub fn run_paced(&mut self, observers: &mut [&mut dyn Observer], pace: &mut dyn Pace) -> Run {
        let mut steps_done = 0;
        let result = (|| -> Result<Option<Ended>> {
            for k in 0..=self.plan.n_steps {
                pace.at_point(k, self.plan.start_time + k as f64 * self.plan.step)?;
                let t = self.communicate(k)?;
                for o in observers.iter_mut() {
                    o.observe(k, t, &self.buffers.row)?;
                }
                if k == self.plan.n_steps {
                    break;
                }
                if let Some(e) = self.do_steps(t)? {
                    self.ended = Some(e.clone());
                    return Ok(Some(e));
                }
                steps_done = k + 1;
            }
            Ok(None)
        })();
        Run { steps_done, result }
    }

    /// Terminate every instance (after a complete run).
    pub fn terminate(&mut self) -> Result<()> {
        for inst in self.instances.iter_mut() {
            inst.terminate()?;
        }
        Ok(())
    }

    /// Communication point k: set inputs, exchange in dependency order, read the recorded values
    /// (see [`Self::row`]), and unless k is the last point step every instance to t_{k+1}.
    /// When an FMU ends the simulation in that step, [`Self::ended`] says so and the caller stops.
    #[inline]
    pub fn step(&mut self, k: u64) -> Result<()> {
        let t = self.communicate(k)?;
        if k < self.plan.n_steps {
            self.ended = self.do_steps(t)?;
        }
        Ok(())
    }

    /// Set once an FMU has ended the simulation (fmi2Terminated).
    pub fn ended(&self) -> Option<&Ended> {
        self.ended.as_ref()
    }

    /// The exchanges and recording at communication point k; returns t_k = t0 + k·h.
    #[inline]
    fn communicate(&mut self, k: u64) -> Result<f64> {
        let t = self.plan.start_time + k as f64 * self.plan.step;
        communicate(self.plan, &mut self.instances, &mut self.buffers, t)?;
        Ok(t)
    }

    /// fmi2DoStep(t, h) on every instance; stops at the first that ends the simulation.
    #[inline]
    fn do_steps(&mut self, t: f64) -> Result<Option<Ended>> {
        for inst in self.instances.iter_mut() {
            match master::step(inst, t, self.plan.step)? {
                Stepped::Done => {}
                Stepped::Ended(e) => return Ok(Some(e)),
                Stepped::Discarded => {
                    return Err(master::discarded(
                        inst,
                        "the FMU discarded the step without ending the simulation; \
                         `harness run` does not retry a system's step (`harness simulate` retries \
                         one FMU's step in smaller pieces when it can)",
                    ));
                }
            }
        }
        Ok(None)
    }

    /// The recorded values of the last communication point, in `plan.columns` order.
    pub fn row(&self) -> &[f64] {
        &self.buffers.row
    }

    pub fn instances(&self) -> &[S] {
        &self.instances
    }
}
