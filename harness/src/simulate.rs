//! `harness simulate MODEL.fmu`: one FMU without a system file, as `fmpy simulate` and `fmusim`
//! run it, and with fmpy's semantics where they matter for the numbers (fmpy 0.3.32,
//! `simulation.simulateCS`), so that both give the same CSV:
//!
//! - experiment: start, stop and step from the options, else the DefaultExperiment, else start 0,
//!   stop start + 1; the step is `--step`, else the output interval (fmpy takes the output interval
//!   as the communication step), else the DefaultExperiment's stepSize doubled until there are at
//!   most 1000 intervals, else fmpy's `auto_interval`; the output interval is the step unless
//!   given with `--step` too (then a whole multiple of it);
//! - recorded: the variables asked for, else what fmpy records (`default_recorded`: the outputs,
//!   else up to five continuous states, else the first five variables);
//! - initialisation ([`crate::master::initialise`], as `harness run` does it):
//!   fmi2SetupExperiment(DefaultExperiment tolerance, start, stop) → `--start` values of
//!   parameters → enter initialisation → `--start` values of inputs, the inputs at t0 → exit; a
//!   row at t0;
//! - the loop: communication points t_n = t0 + n·h (integer n, never accumulated). An FMU that
//!   declares canHandleVariableCommunicationStepSize also gets a communication point at every
//!   input event (a repeated time, or a change of a held column) and at the stop time. Before
//!   each fmi2DoStep the inputs at its start are set; **the row at the end of a step is read right
//!   after fmi2DoStep, before the next inputs are set** (as fmpy and fmusim do: a direct-feedthrough
//!   output shows the input held during the step). Rows are written at output points, events and
//!   the stop time;
//! - statuses (FMI 2.0.1 §4.2.3): fmi2Discard with fmi2Terminated = true ends the simulation
//!   cleanly — a last row at fmi2LastSuccessfulTime, complete CSV, exit code 0 and a message. A
//!   Discard without termination is retried when the FMU can redo a step — it declares both
//!   canHandleVariableCommunicationStepSize and canGetAndSetFMUstate: the state recorded before the
//!   step (fmi2GetFMUstate) is restored (fmi2SetFMUstate, allowed in stepFailed) and the step is
//!   done in two halves, each retried the same way, down to 1/2^[`MAX_HALVINGS`] of the step;
//!   inputs are set at each piece's start. fmpy cannot retry here (after a Discard it repeats the
//!   same step, which the standard forbids in stepFailed). Otherwise the run stops with the FMU's
//!   message and the rows so far in `*.incomplete.csv`. Without fmi2GetFMUstate a discarded step
//!   cannot be redone (fmi2DoStep is not allowed in stepFailed), so the FMU's own partial step
//!   (fmi2LastSuccessfulTime) is reported, not continued. An FMU that declares
//!   canRunAsynchronuously (fmi2Pending) is refused before it is loaded.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};

use crate::fmu::{
    AnyInstance, AnyState, Causality, FmiVersion, Fmu, ModelDescription, Slave, Value, VarType,
};
use crate::input::{InputTable, InputValue, isclose};
use crate::master::{self, Setup, Stepped};
use crate::result_csv::{Cell, ResultCsv};

/// How many times a discarded step is halved before the run gives up.
pub const MAX_HALVINGS: u32 = 10;

/// The name of the one instance.
const INSTANCE: &str = "model";

#[derive(Debug, Clone, Default)]
pub struct SimulateOptions {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step: Option<f64>,
    pub output_interval: Option<f64>,
    /// `NAME=VALUE`, the value read by the variable's type (enumerations by item name or number).
    pub start_values: Vec<String>,
    pub input: Option<PathBuf>,
    /// Variables to record; empty: every output.
    pub outputs: Vec<String>,
    /// Pass the FMU's log messages on (fmi2Instantiate loggingOn).
    pub logging: bool,
}

/// How a simulation ended.
#[derive(Debug, Clone)]
pub struct SimulateReport {
    /// The CSV written (`*.incomplete.csv` if the run failed).
    pub csv: PathBuf,
    pub complete: bool,
    pub rows: usize,
    pub start_time: f64,
    /// The time of the last row.
    pub end_time: f64,
    pub stop_time: f64,
    pub step: f64,
    /// Set when the FMU ended the simulation (fmi2Terminated): what it said.
    pub ended: Option<String>,
    /// How many discarded steps (or pieces) were redone in halves.
    pub retried_steps: u64,
    /// Why the run stopped early (the CSV is then incomplete).
    pub error: Option<String>,
}

/// The resolved experiment: times and the output decimation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// Output interval = `every` steps.
    pub every: u64,
}

/// fmpy's `util.auto_interval`: a round step giving 500–1000 intervals.
fn auto_interval(t: f64) -> f64 {
    let mut h = 10f64.powf(t.log10().round() - 3.0);
    let n = t / h;
    if n >= 2500.0 {
        h *= 5.0;
    } else if n >= 2000.0 {
        h *= 4.0;
    } else if n >= 1000.0 {
        h *= 2.0;
    } else if n <= 200.0 {
        h /= 5.0;
    } else if n <= 250.0 {
        h /= 4.0;
    } else if n <= 500.0 {
        h /= 2.0;
    }
    h
}

/// fmpy's treatment of the DefaultExperiment's stepSize in `simulate_fmu`: doubled until the
/// run has at most 1000 intervals.
fn at_most_1000_intervals(span: f64, mut h: f64) -> f64 {
    if h.is_finite() && h > 0.0 {
        while span / h > 1000.0 {
            h *= 2.0;
        }
    }
    h
}

pub fn experiment(md: &ModelDescription, o: &SimulateOptions) -> Result<Experiment> {
    let de = md.default_experiment;
    let start = o.start_time.or(de.and_then(|d| d.start_time)).unwrap_or(0.0);
    let stop = o
        .stop_time
        .or(de.and_then(|d| d.stop_time))
        .unwrap_or(start + 1.0);
    if !(start.is_finite() && stop.is_finite()) || stop <= start {
        bail!("the stop time ({stop} s) must be after the start time ({start} s), both finite");
    }
    // fmpy's simulate_fmu has no step of its own for Co-Simulation: the output interval is the
    // communication step. Hence: the step given; else the output interval given; else the
    // DefaultExperiment's stepSize, doubled to at most 1000 intervals; else auto_interval.
    let step = match (o.step, o.output_interval) {
        (Some(h), _) => h,
        (None, Some(interval)) => interval,
        (None, None) => match de.and_then(|d| d.step_size) {
            Some(h) => at_most_1000_intervals(stop - start, h),
            None => auto_interval(stop - start),
        },
    };
    if !(step.is_finite() && step > 0.0) {
        bail!("the step ({step} s) must be positive and finite");
    }
    let interval = o.output_interval.unwrap_or(step);
    let every = (interval / step).round();
    if !(interval.is_finite() && interval > 0.0) || every < 1.0 || !isclose(every * step, interval) {
        bail!("the output interval ({interval} s) must be a whole multiple of the step ({step} s)");
    }
    Ok(Experiment {
        start,
        stop,
        step,
        every: every as u64,
    })
}

/// `NAME=VALUE` read by the type of variable NAME.
fn parse_start(md: &ModelDescription, text: &str) -> Result<crate::plan::Setting> {
    let (name, raw) = text
        .split_once('=')
        .ok_or_else(|| anyhow!("--start `{text}`: expected NAME=VALUE"))?;
    let (name, raw) = (name.trim(), raw.trim());
    let bad = |what: &str| anyhow!("--start {name}={raw}: `{raw}` is not {what}");
    let value = match md.variable(name).map(|v| v.var_type) {
        Some(VarType::Real) => Value::Real(raw.parse().map_err(|_| bad("a number"))?),
        Some(VarType::Integer) => Value::Integer(raw.parse().map_err(|_| bad("an integer"))?),
        Some(VarType::Enumeration) => match raw.parse() {
            Ok(i) => Value::Integer(i),
            Err(_) => Value::String(raw.to_string()), // an item name, resolved below
        },
        Some(VarType::Boolean) => Value::Boolean(match raw {
            "true" | "True" | "1" => true,
            "false" | "False" | "0" => false,
            _ => return Err(bad("a Boolean (true, false, 1, 0)")),
        }),
        Some(VarType::String) | None => Value::String(raw.to_string()),
        Some(VarType::Float32) => Value::Float32(raw.parse().map_err(|_| bad("a number"))?),
        Some(VarType::Binary) => Value::Binary(
            (0..raw.len() / 2)
                .map(|i| {
                    raw.get(2 * i..2 * i + 2)
                        .and_then(|h| u8::from_str_radix(h, 16).ok())
                })
                .collect::<Option<Vec<u8>>>()
                .filter(|_| raw.len() % 2 == 0)
                .ok_or_else(|| bad("hex bytes (e.g. 0aff)"))?,
        ),
        Some(VarType::Clock) => return Err(bad("settable: the master does not drive clocks")),
        Some(_) => Value::Int(raw.parse().map_err(|_| bad("an integer"))?),
    };
    crate::plan::resolve_setting(md, INSTANCE, name, &value).with_context(|| format!("--start {text}"))
}

/// What fmpy records when no variable is chosen (`simulation._get_output_variables`, fmpy
/// 0.3.32): every output; else up to five continuous states (the variables the
/// `<ModelStructure><Derivatives>` are derivatives of, in that order); else up to five "locals",
/// which fmpy looks for by `variability == "local"`, a value FMI 2.0 does not have, so that in
/// effect it takes the first five variables of any kind. Indices into `md.variables`.
fn default_recorded(md: &ModelDescription) -> Vec<usize> {
    let outputs: Vec<usize> = (0..md.variables.len())
        .filter(|&i| md.variables[i].causality == Causality::Output)
        .collect();
    if !outputs.is_empty() {
        return outputs;
    }
    let states: Vec<usize> = md
        .derivatives
        .iter()
        .filter_map(|&d| md.variables[d].derivative)
        .filter(|s| (1..=md.variables.len()).contains(s))
        .map(|s| s - 1)
        .take(5)
        .collect();
    if !states.is_empty() {
        return states;
    }
    (0..md.variables.len().min(5)).collect()
}

/// The recorded variables, in fmpy's column order: Real, then Integer and Enumeration, then
/// Boolean, each in model-description order; then String (which fmpy does not record).
struct Recording {
    names: Vec<String>,
    groups: Vec<(VarType, Vec<u32>)>,
}

fn recording(md: &ModelDescription, chosen: &[String]) -> Result<Recording> {
    for n in chosen {
        if md.variable(n).is_none() {
            let similar = md.similar_names(n);
            bail!(
                "--output {n}: the FMU has no variable of that name{}",
                if similar.is_empty() {
                    String::new()
                } else {
                    format!(" (similar: {})", similar.join(", "))
                }
            );
        }
    }
    let defaults = if chosen.is_empty() {
        default_recorded(md)
    } else {
        Vec::new()
    };
    let wanted = |i: usize| {
        if chosen.is_empty() {
            defaults.contains(&i)
        } else {
            chosen.contains(&md.variables[i].name)
        }
    };
    let mut names = Vec::new();
    let mut groups = Vec::new();
    // fmpy's column order by type (FMI 3.0: Float32, Float64, Int8 … UInt64, Boolean), then
    // String (and Binary, as hex), which fmpy does not record.
    let order: &[VarType] = match md.fmi_version {
        FmiVersion::V2 => &[VarType::Real, VarType::Integer, VarType::Boolean, VarType::String],
        FmiVersion::V3 => &[
            VarType::Float32,
            VarType::Real,
            VarType::Int8,
            VarType::UInt8,
            VarType::Int16,
            VarType::UInt16,
            VarType::Integer,
            VarType::UInt32,
            VarType::Int64,
            VarType::UInt64,
            VarType::Boolean,
            VarType::String,
            VarType::Binary,
        ],
    };
    for &api in order {
        let vars: Vec<_> = (0..md.variables.len())
            .filter(|&i| wanted(i))
            .map(|i| &md.variables[i])
            .filter(|v| v.var_type.api() == api && v.name != "time")
            .collect();
        if !vars.is_empty() {
            names.extend(vars.iter().map(|v| v.name.clone()));
            groups.push((api, vars.iter().map(|v| v.value_reference).collect()));
        }
    }
    Ok(Recording { names, groups })
}

/// Read the recorded variables into `row`.
fn sample(inst: &mut AnyInstance, rec: &Recording, row: &mut Vec<Cell>) -> Result<()> {
    row.clear();
    let mut values = Vec::new();
    for (api, vrs) in &rec.groups {
        match api {
            VarType::Real => {
                let mut v = vec![0.0; vrs.len()];
                inst.get_reals(vrs, &mut v)?;
                row.extend(v.into_iter().map(Cell::Real));
            }
            VarType::Integer => {
                let mut v = vec![0; vrs.len()];
                inst.get_integers(vrs, &mut v)?;
                row.extend(v.into_iter().map(Cell::Integer));
            }
            VarType::Boolean => {
                let mut v = vec![false; vrs.len()];
                inst.get_booleans(vrs, &mut v)?;
                row.extend(v.into_iter().map(Cell::Boolean));
            }
            VarType::String => {
                let mut v = vec![String::new(); vrs.len()];
                inst.get_strings(vrs, &mut v)?;
                row.extend(v.into_iter().map(Cell::String));
            }
            &ty => {
                inst.get_values(ty, vrs, &mut values)?;
                row.extend(values.drain(..).map(|v| match v {
                    Value::Float32(x) => Cell::Float32(x),
                    Value::Int(i) => Cell::Int(i),
                    Value::Real(x) => Cell::Real(x),
                    Value::Integer(i) => Cell::Integer(i),
                    Value::Boolean(b) => Cell::Boolean(b),
                    other @ (Value::String(_) | Value::Binary(_)) => Cell::String(other.to_string()),
                }));
            }
        }
    }
    Ok(())
}

fn apply_inputs(inst: &mut AnyInstance, input: Option<&InputTable>, t: f64) -> Result<()> {
    let Some(table) = input else { return Ok(()) };
    for (c, col) in table.columns.iter().enumerate() {
        match table.value(c, t) {
            InputValue::Real(v) => inst.set_reals(&[col.vr], &[v])?,
            InputValue::Integer(v) => inst.set_integers(&[col.vr], &[v])?,
            InputValue::Boolean(v) => inst.set_booleans(&[col.vr], &[v])?,
        }
    }
    Ok(())
}

/// What became of one communication step.
enum Advance {
    Done,
    Ended { at: f64, message: Option<String> },
}

struct Stepping<'a> {
    inst: AnyInstance,
    input: Option<&'a InputTable>,
    can_retry: bool,
    state: AnyState,
    retried: u64,
}

impl Stepping<'_> {
    /// fmi2DoStep(t, h), redone in halves after a Discard when the FMU can (module doc).
    fn advance(&mut self, t: f64, h: f64, depth: u32) -> Result<Advance> {
        if self.can_retry {
            self.inst.get_state(&mut self.state)?;
        }
        match master::step(&mut self.inst, t, h)? {
            Stepped::Done => Ok(Advance::Done),
            Stepped::Ended(e) => Ok(Advance::Ended {
                at: e.at,
                message: e.message,
            }),
            Stepped::Discarded if self.can_retry && depth < MAX_HALVINGS => {
                self.inst.set_state(&self.state, t)?;
                self.retried += 1;
                log::info!("fmi2DoStep({t}, {h}) was discarded: redoing it in two halves");
                let half = h / 2.0;
                if let ended @ Advance::Ended { .. } = self.advance(t, half, depth + 1)? {
                    return Ok(ended);
                }
                apply_inputs(&mut self.inst, self.input, t + half)?;
                self.advance(t + half, h - half, depth + 1)
            }
            Stepped::Discarded => {
                let why = if !self.can_retry {
                    "the FMU discarded the step without ending the simulation, and it cannot redo a \
                     step (it does not declare both canHandleVariableCommunicationStepSize and \
                     canGetAndSetFMUstate)"
                        .to_string()
                } else {
                    format!("the FMU discarded the step even in pieces of 1/2^{MAX_HALVINGS} of the step")
                };
                Err(master::discarded(&self.inst, &why))
            }
        }
    }
}

/// Simulate `fmu`, writing the CSV to `out`. Errors before the first row are returned as `Err`;
/// an error during the run leaves `*.incomplete.csv` and is returned in the report.
pub fn simulate(fmu: &Path, out: &Path, o: &SimulateOptions) -> Result<SimulateReport> {
    let fmu = Fmu::open(fmu)?;
    let md = fmu.model_description();
    let exp = experiment(md, o)?;
    let settings = o
        .start_values
        .iter()
        .map(|s| parse_start(md, s))
        .collect::<Result<Vec<_>>>()?;
    let input = o.input.as_deref().map(|p| InputTable::read(p, md)).transpose()?;
    let rec = recording(md, &o.outputs)?;
    let variable_step = md.can_handle_variable_step;
    let can_retry = variable_step && md.can_get_and_set_state;

    let mut inst = AnyInstance::new(fmu.clone(), INSTANCE, o.logging)?;
    // As fmpy: the DefaultExperiment's tolerance, if any, and the stop time; the `--start`
    // values (parameters before initialisation, inputs in it), then the inputs at t0.
    let setup = Setup {
        tolerance: md.default_experiment.and_then(|d| d.tolerance),
        start: exp.start,
        stop: Some(exp.stop),
        settings: &settings,
    };
    master::initialise(std::slice::from_mut(&mut inst), &[setup], |one| {
        apply_inputs(&mut one[0], input.as_ref(), exp.start)
    })?;

    let mut csv = ResultCsv::create(out, &rec.names)?;
    let mut row = Vec::new();
    let mut st = Stepping {
        inst,
        input: input.as_ref(),
        can_retry,
        state: AnyState::default(),
        retried: 0,
    };
    let mut rows = 0;
    let mut time = exp.start;
    let mut ended = None;
    let result = (|| -> Result<()> {
        sample(&mut st.inst, &rec, &mut row)?;
        csv.write_row(time, &row)?;
        rows += 1;
        let mut n: u64 = 0;
        loop {
            if time > exp.stop || isclose(time, exp.stop) {
                break;
            }
            let regular = exp.start + (n + 1) as f64 * exp.step;
            let mut next = regular;
            let event = input.as_ref().map_or(f64::INFINITY, |i| i.next_event(time));
            if variable_step && next > event && !isclose(next, event) {
                next = event;
            }
            if next > exp.stop && !isclose(next, exp.stop) {
                if !variable_step {
                    break;
                }
                next = exp.stop;
            }
            apply_inputs(&mut st.inst, input.as_ref(), time)?;
            match st.advance(time, next - time, 0)? {
                Advance::Done => time = next,
                Advance::Ended { at, message } => {
                    sample(&mut st.inst, &rec, &mut row)?;
                    csv.write_row(at, &row)?;
                    rows += 1;
                    time = at;
                    ended = Some(match message {
                        Some(m) => format!("the FMU ended the simulation at t = {at} s: {m}"),
                        None => format!("the FMU ended the simulation at t = {at} s"),
                    });
                    return Ok(());
                }
            }
            let on_grid = isclose(time, regular);
            if on_grid {
                n += 1;
            }
            if !on_grid || n % exp.every == 0 {
                sample(&mut st.inst, &rec, &mut row)?;
                csv.write_row(time, &row)?;
                rows += 1;
            }
        }
        st.inst.terminate()?;
        Ok(())
    })();
    let state = std::mem::take(&mut st.state);
    if let Err(e) = st.inst.free_state(state) {
        log::warn!("{e}");
    }
    let retried_steps = st.retried;
    drop(st);
    let report = |csv: PathBuf, complete: bool, error: Option<String>| SimulateReport {
        csv,
        complete,
        rows,
        start_time: exp.start,
        end_time: time,
        stop_time: exp.stop,
        step: exp.step,
        ended: ended.clone(),
        retried_steps,
        error,
    };
    match result {
        Ok(()) => Ok(report(csv.finish()?, true, None)),
        Err(e) => Ok(report(csv.abandon()?, false, Some(format!("{e:#}")))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmu::model_description::tests_support::SAMPLE;

    fn md() -> ModelDescription {
        ModelDescription::parse(Path::new("md.xml"), SAMPLE).unwrap()
    }

    #[test]
    fn experiment_from_options_then_default_experiment_then_fmpys_defaults() {
        let md = md();
        let o = SimulateOptions::default();
        let e = experiment(&md, &o).unwrap();
        assert_eq!((e.start, e.stop, e.step, e.every), (0.0, 2.0, 0.01, 1));
        let o = SimulateOptions {
            stop_time: Some(3.0),
            step: Some(0.1),
            output_interval: Some(0.5),
            ..Default::default()
        };
        let e = experiment(&md, &o).unwrap();
        assert_eq!((e.stop, e.step, e.every), (3.0, 0.1, 5));
        let mut bare = md.clone();
        bare.default_experiment = None;
        let e = experiment(&bare, &SimulateOptions::default()).unwrap();
        // fmpy.util.auto_interval(1.0) = 0.002 and (20.0) = 0.04 (run with fmpy 0.3.32).
        assert_eq!((e.start, e.stop, e.step), (0.0, 1.0, 0.002));
        assert_eq!(auto_interval(20.0), 0.04);
        let err = |o: SimulateOptions| experiment(&md, &o).unwrap_err().to_string();
        assert!(
            err(SimulateOptions {
                step: Some(0.01),
                output_interval: Some(0.015),
                ..Default::default()
            })
            .contains("whole multiple of the step")
        );
        // fmpy: the output interval alone is the communication step (once refused as "the output
        // interval (0.006 s) must be a whole multiple of the step (0.01 s)").
        let o = SimulateOptions {
            output_interval: Some(0.006),
            ..Default::default()
        };
        let e = experiment(&md, &o).unwrap();
        assert_eq!((e.step, e.every), (0.006, 1));
        // The DefaultExperiment's stepSize is doubled to at most 1000 intervals (fmpy 0.3.32
        // simulate_fmu: 20 s at 0.01 s becomes 0.02 s), not when the step is given.
        let o = SimulateOptions {
            stop_time: Some(20.0),
            ..Default::default()
        };
        assert_eq!(experiment(&md, &o).unwrap().step, 0.02);
        let o = SimulateOptions {
            stop_time: Some(20.0),
            step: Some(0.01),
            ..Default::default()
        };
        assert_eq!(experiment(&md, &o).unwrap().step, 0.01);
        // auto_interval's finer branches: 0.4 s gives 0.0005, 5 s gives 0.005 (both fmpy 0.3.32).
        assert_eq!(auto_interval(0.4), 0.0005);
        assert_eq!(auto_interval(5.0), 0.005);
        assert!(
            err(SimulateOptions {
                stop_time: Some(-1.0),
                ..Default::default()
            })
            .contains("must be after the start time")
        );
        assert!(
            err(SimulateOptions {
                step: Some(0.0),
                ..Default::default()
            })
            .contains("must be positive")
        );
    }

    #[test]
    fn start_values_are_typed_by_the_variable() {
        let md = md();
        let s = |t: &str| parse_start(&md, t).map(|s| s.value);
        assert_eq!(s("k=2.5").unwrap(), Value::Real(2.5));
        assert_eq!(s("k=3").unwrap(), Value::Real(3.0));
        assert_eq!(
            s("law=PI").unwrap(),
            Value::Integer(2),
            "an enumeration by item name"
        );
        assert_eq!(s("law=1").unwrap(), Value::Integer(1), "or by number");
        assert_eq!(s("on=false").unwrap(), Value::Boolean(false));
        assert_eq!(s("u=-1").unwrap(), Value::Real(-1.0), "inputs too");
        let e = |t: &str| format!("{:#}", parse_start(&md, t).unwrap_err());
        assert!(e("k").contains("expected NAME=VALUE"));
        assert!(e("k=fast").contains("`fast` is not a number"));
        assert!(e("on=yes").contains("not a Boolean"));
        assert!(e("law=PID").contains("no enumeration item \"PID\""));
        assert!(e("y=1").contains("only parameters and inputs can be set"));
        assert!(e("kk=1").contains("has no variable \"kk\""));
    }

    #[test]
    fn recorded_columns_follow_fmpys_order() {
        let md = md();
        let r = recording(&md, &[]).unwrap();
        assert_eq!(r.names, ["y", "x"], "every output, Reals first");
        let r = recording(&md, &["on".into(), "law".into(), "k".into()]).unwrap();
        assert_eq!(r.names, ["k", "law", "on"], "Real, Integer/Enumeration, Boolean");
        let e = recording(&md, &["yy".into()]).err().unwrap().to_string();
        assert!(e.contains("no variable of that name (similar: y"), "{e}");
    }

    #[test]
    fn without_outputs_what_fmpy_records() {
        // No outputs, x a state (y its derivative): fmpy records the states only.
        let no_outputs = SAMPLE
            .replace("causality=\"output\"", "causality=\"local\"")
            .replace("<Unknown index=\"2\" dependencies=\"1\"/>", "")
            .replace("<Unknown index=\"3\" dependencies=\"\"/>", "")
            .replace(
                "initial=\"calculated\"><Real/>",
                "initial=\"calculated\"><Real derivative=\"3\"/>",
            );
        let states = no_outputs.replace(
            "</Outputs>",
            "</Outputs><Derivatives><Unknown index=\"2\"/></Derivatives>",
        );
        let md = ModelDescription::parse(Path::new("md.xml"), &states).unwrap();
        assert_eq!(recording(&md, &[]).unwrap().names, ["x"]);
        // No states either: the first five variables, whatever their causality (fmpy's search
        // for variability "local" finds none in FMI 2.0), in fmpy's column order.
        let md = ModelDescription::parse(Path::new("md.xml"), &no_outputs).unwrap();
        assert_eq!(recording(&md, &[]).unwrap().names, ["u", "y", "x", "k", "law"]);
    }
}
