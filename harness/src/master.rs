//! What both master loops share, written once over any [`Slave`]: initialisation (the FMI call
//! order from instantiated to stepping), setting a value by its type, and how a step's outcome
//! is read. `harness run` ([`crate::run`], a system of FMUs, fixed step, observers) and `harness
//! simulate` ([`crate::simulate`], one FMU as fmpy runs it: rows after the step, input events,
//! discarded steps redone in halves) differ in what they do between steps, not in these.

use anyhow::{Context, Result};

use crate::fmu::{Causality, Slave, StepOutcome, Value};
use crate::plan::Setting;

/// How one slave is initialised.
#[derive(Debug, Clone, Copy)]
pub struct Setup<'a> {
    /// fmi2SetupExperiment's tolerance (`None`: not defined).
    pub tolerance: Option<f64>,
    pub start: f64,
    pub stop: Option<f64>,
    /// Parameters (set before entering initialisation) and inputs (set in it).
    pub settings: &'a [Setting],
}

/// Set one value (a parameter or an input's start value) by its type.
pub fn apply<S: Slave>(inst: &mut S, s: &Setting) -> Result<()> {
    let r = match &s.value {
        Value::Real(v) => inst.set_reals(&[s.vr], &[*v]),
        Value::Integer(v) => inst.set_integers(&[s.vr], &[*v]),
        Value::Boolean(v) => inst.set_booleans(&[s.vr], &[*v]),
        Value::String(v) => inst.set_strings(&[s.vr], &[v.as_str()]),
        Value::Float32(_) | Value::Int(_) | Value::Binary(_) => inst.set_value(s.ty, s.vr, &s.value),
    };
    r.with_context(|| format!("setting {}.{} = {}", inst.name(), s.name, s.value))
}

/// Initialise instantiated (or reset) slaves, `setups[i]` for `slaves[i]`, each phase for all of
/// them before the next: setup experiment → parameters → enter initialisation → inputs (the
/// settings, then `inputs_at_start`, e.g. scheduled or tabulated inputs at t0) → exit.
pub fn initialise<S: Slave>(
    slaves: &mut [S],
    setups: &[Setup<'_>],
    inputs_at_start: impl FnOnce(&mut [S]) -> Result<()>,
) -> Result<()> {
    debug_assert_eq!(slaves.len(), setups.len());
    for (inst, s) in slaves.iter_mut().zip(setups) {
        inst.setup_experiment(s.tolerance, s.start, s.stop)?;
    }
    for (inst, s) in slaves.iter_mut().zip(setups) {
        for v in s.settings.iter().filter(|v| v.causality != Causality::Input) {
            apply(inst, v)?;
        }
    }
    for inst in slaves.iter_mut() {
        inst.enter_initialization_mode()?;
    }
    for (inst, s) in slaves.iter_mut().zip(setups) {
        for v in s.settings.iter().filter(|v| v.causality == Causality::Input) {
            apply(inst, v)?;
        }
    }
    inputs_at_start(slaves)?;
    for inst in slaves.iter_mut() {
        inst.exit_initialization_mode()?;
    }
    Ok(())
}

/// An FMU ended the simulation: fmi2DoStep returned fmi2Discard and fmi2Terminated was true.
#[derive(Debug, Clone, PartialEq)]
pub struct Ended {
    pub instance: String,
    /// Where the FMU says it stopped (fmi2LastSuccessfulTime).
    pub at: f64,
    /// The step that it ended: fmi2DoStep(step_start, ·).
    pub step_start: f64,
    pub message: Option<String>,
    /// The FMU is an FMI 3.0 one (it said so by fmi3DoStep's terminateSimulation).
    pub fmi3: bool,
}

impl std::fmt::Display for Ended {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.fmi3 {
            write!(
                f,
                "instance \"{}\" ended the simulation at t = {} s (fmi3DoStep({} s, ·) returned terminateSimulation = true)",
                self.instance, self.at, self.step_start
            )?;
        } else {
            write!(
                f,
                "instance \"{}\" ended the simulation at t = {} s (fmi2DoStep({} s, ·) returned fmi2Discard with fmi2Terminated = true)",
                self.instance, self.at, self.step_start
            )?;
        }
        if let Some(m) = &self.message {
            write!(f, "; the FMU's last message: {m}")?;
        }
        Ok(())
    }
}

/// A step's outcome as the loops act on it.
#[derive(Debug, Clone, PartialEq)]
pub enum Stepped {
    /// The slave is at t + h.
    Done,
    /// The FMU ended the simulation; the run stops there, complete.
    Ended(Ended),
    /// Only part of the step was computed: redo it ([`Slave::set_state`]) or stop
    /// ([`discarded`]).
    Discarded,
}

/// One step of `slave` from `t` by `h`, its outcome read as FMI 2.0.1 §4.2.3 reads it (see
/// [`Slave::do_step`]).
#[inline]
pub fn step<S: Slave>(slave: &mut S, t: f64, h: f64) -> Result<Stepped> {
    Ok(match slave.do_step(t, h)? {
        StepOutcome::Done => Stepped::Done,
        StepOutcome::Terminated { at, message } => Stepped::Ended(Ended {
            instance: slave.name().to_string(),
            at,
            step_start: t,
            message,
            fmi3: slave.model_description().fmi3.is_some(),
        }),
        StepOutcome::Discarded { .. } => Stepped::Discarded,
    })
}

/// The error that stops a run at a discarded step it does not redo, saying `why`.
#[cold]
pub fn discarded<S: Slave>(slave: &S, why: &str) -> anyhow::Error {
    anyhow::Error::new(slave.discard_error()).context(why.to_string())
}
