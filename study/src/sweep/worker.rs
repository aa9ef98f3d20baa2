//! One worker: the study's plan built once, its FMU instances created once and reused for every
//! run with `fmi2Reset` (a run only changes parameter values), the samples of the metric columns
//! in buffers kept across runs. A failing run yields a row with status `failed`; after a failure
//! the instances are dropped and the next run instantiates fresh ones.

use std::panic::{AssertUnwindSafe, catch_unwind};

use anyhow::{Result, bail};
use harness::fmu::{AnyInstance, Causality, Value};
use harness::plan::Plan;
use harness::run::{Observer, Stepper};

use super::row::{RowMetrics, RunRow, RunStatus};
use super::spec::{LAW_INSTANCE, LAW_VARIABLE, RECORDED, Study};
use crate::metrics::{self, Limits};
use crate::series::RunSeries;

pub struct Worker {
    study: Study,
    plan: Plan,
    /// (instance, setting) of the law selector and of each varied variable in `plan`.
    law_slot: (usize, usize),
    slots: Vec<(usize, usize)>,
    instances: Option<Vec<AnyInstance>>,
    series: RunSeries,
}

fn slot(plan: &Plan, instance: &str, variable: &str) -> Result<(usize, usize)> {
    for (i, ip) in plan.instances.iter().enumerate() {
        if ip.name == instance {
            if let Some(j) = ip.settings.iter().position(|s| s.name == variable) {
                return Ok((i, j));
            }
        }
    }
    bail!("the plan has no setting {instance}.{variable}")
}

impl Worker {
    /// Build the plan and load the FMU binaries (once per process; instances are created at the
    /// first run).
    pub fn new(study: &Study) -> Result<Worker> {
        let plan = study.plan_for(&study.overrides(0))?;
        study.system().load_libraries()?;
        let law_slot = slot(&plan, LAW_INSTANCE, LAW_VARIABLE)?;
        let slots = study
            .varied()
            .iter()
            .map(|v| slot(&plan, &v.instance, &v.variable))
            .collect::<Result<_>>()?;
        let mut series = RunSeries::new(&study.name, "", Vec::with_capacity(plan.n_steps as usize + 1));
        for c in RECORDED {
            series
                .columns
                .insert(c.to_string(), Vec::with_capacity(plan.n_steps as usize + 1));
        }
        Ok(Worker {
            study: study.clone(),
            plan,
            law_slot,
            slots,
            instances: None,
            series,
        })
    }

    /// Run `id`; never panics: a failure is a row with status `failed` and the reason.
    pub fn run(&mut self, id: usize) -> RunRow {
        if id >= self.study.run_count() {
            return RunRow::failed(
                &self.study,
                id,
                format!(
                    "run id {id} is beyond the study's {} runs",
                    self.study.run_count()
                ),
            );
        }
        match catch_unwind(AssertUnwindSafe(|| self.run_inner(id))) {
            Ok(row) => row,
            Err(_) => {
                self.instances = None;
                RunRow::failed(&self.study, id, "internal error: the run panicked".into())
            }
        }
    }

    fn run_inner(&mut self, id: usize) -> RunRow {
        let point = self.study.point(id);
        let (i, j) = self.law_slot;
        self.plan.instances[i].settings[j].value = Value::Integer(point.law.value);
        for (&(i, j), v) in self.slots.iter().zip(&point.values) {
            self.plan.instances[i].settings[j].value = v.clone();
        }
        let limits = self.limits();
        self.series.controller = point.law.id.to_string();
        self.series.time.clear();
        for c in self.series.columns.values_mut() {
            c.clear();
        }
        let outcome = self.simulate();
        let mut row = RunRow {
            id,
            law: point.law.id.to_string(),
            sample: point.sample,
            values: point.values,
            status: RunStatus::Ok,
            metrics: RowMetrics::NAN,
            message: String::new(),
        };
        match outcome {
            Err(e) => {
                self.instances = None;
                row.status = RunStatus::Failed;
                row.message = format!("{e:#}");
                return row;
            }
            Ok(Some(ended)) => row.message = ended,
            Ok(None) => {}
        }
        match metrics::compute(&self.series, &limits) {
            Err(e) => {
                row.status = RunStatus::Failed;
                row.message = format!("metrics: {e:#}");
            }
            Ok(m) => {
                row.metrics = RowMetrics {
                    rms_error: m.rms_error,
                    max_error: m.max_abs_error,
                    tv_u: m.tv_u_per_s,
                    saturation: m.sanity.saturation_fraction,
                    p_min: m.sanity.p_min.unwrap_or(f64::NAN),
                    p_max: m.sanity.p_max.unwrap_or(f64::NAN),
                    theta_abs_max: m.sanity.theta_abs_max,
                };
                if m.sanity.diverged {
                    row.status = RunStatus::Diverged;
                    row.message = m.sanity.divergence.unwrap_or_default();
                }
            }
        }
        row
    }

    /// One closed loop into `self.series` (an observer of the master's loop); says so if an FMU
    /// ended it before the stop time.
    fn simulate(&mut self) -> Result<Option<String>> {
        let mut stepper = match self.instances.take() {
            Some(insts) => Stepper::reuse(&self.plan, insts)?,
            None => Stepper::new(&self.plan)?,
        };
        let mut into = SeriesObserver::new(&self.plan, &mut self.series);
        let ended = stepper.run(&mut [&mut into]).result?.map(|e| e.to_string());
        // Instances an FMU terminated are not reused: the next run instantiates fresh ones.
        let instances = stepper.into_instances();
        self.instances = ended.is_none().then_some(instances);
        Ok(ended)
    }

    /// Saturation and stops of this run: its settings, else the FMUs' start values, else the
    /// defaults.
    fn limits(&self) -> Limits {
        let value = |instance: &str, name: &str| -> Option<f64> {
            let ip = self.plan.instances.iter().find(|p| p.name == instance)?;
            let set = ip
                .settings
                .iter()
                .find(|s| s.name == name)
                .map(|s| s.value.clone());
            let start = || {
                let v = ip.fmu.model_description().variable(name)?;
                (v.causality == Causality::Parameter)
                    .then(|| v.start.clone())
                    .flatten()
            };
            match set.or_else(start)? {
                Value::Real(x) if x > 0.0 => Some(x),
                _ => None,
            }
        };
        let d = Limits::default();
        Limits {
            u_max: value("controller", "u_max").unwrap_or(d.u_max),
            theta_max: value("plant", "theta_max").unwrap_or(d.theta_max),
        }
    }
}

/// Appends each communication point to a [`RunSeries`]: the time, and the recorded columns (in plan
/// order) to the series' columns of the same names.
struct SeriesObserver<'s> {
    time: &'s mut Vec<f64>,
    columns: Vec<&'s mut Vec<f64>>,
}

impl<'s> SeriesObserver<'s> {
    fn new(plan: &Plan, series: &'s mut RunSeries) -> Self {
        let mut by_name: Vec<(&String, &mut Vec<f64>)> = series.columns.iter_mut().collect();
        let columns = plan
            .columns
            .iter()
            .map(|name| {
                let k = by_name
                    .iter()
                    .position(|(n, _)| *n == name)
                    .expect("the plan records RECORDED");
                by_name.swap_remove(k).1
            })
            .collect();
        Self {
            time: &mut series.time,
            columns,
        }
    }
}

impl Observer for SeriesObserver<'_> {
    fn observe(&mut self, _k: u64, t: f64, row: &[f64]) -> Result<()> {
        self.time.push(t);
        for (c, v) in self.columns.iter_mut().zip(row) {
            c.push(*v);
        }
        Ok(())
    }
}
