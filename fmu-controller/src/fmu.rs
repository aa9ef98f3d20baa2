//! [`ControllerFmu`]: the controller behind the safe FMI 2.0 [`Model`] trait.
//!
//! Parameters are stored as set (the codes of `controller`, `timing`, `ref_kind` and
//! `s2_estimator` as raw integers) and validated together at `exit_initialization`, so that a bad
//! value is reported there with its name. Outputs are computed on demand from the committed state
//! and the inputs of the current instant (cached until the next set or step; the cache is derived
//! data and is not serialised), so reading them twice gives the same value and they always
//! reflect the inputs set at t_k.
//!
//! Any communication step h > 0 is accepted: `do_step(t, h)` runs every sample t_k = t0 + k·Ts
//! with t ≤ t_k < t + h, in order, all with the inputs as set for this step (held), and holds
//! each command until the next sample. Sample instants are counted, never accumulated: sample k
//! is reached when (t + h − t0)/Ts exceeds k by more than a tolerance (a sample at t + h belongs
//! to the next step, where the master has set the inputs of that instant). At a communication
//! point that is a sample instant the outputs are those of that sample (zero delay: computed from
//! the current inputs); between two samples they are those of the last sample, held. The first
//! sample of a step is the cached evaluation when the master has read the outputs, so it is not
//! computed twice.

use std::cell::Cell;

use fmi_model::{Log, Model, ModelError, ModelResult, StepOutcome};
use model_description::ModelInfo;
use serde::{Deserialize, Serialize};

use crate::controller::{Controller, ControllerInputs, ControllerOutputs, Evaluation};
use crate::laws::hosmc::S2Estimator;
use crate::params::{ControllerKind, ControllerParams, Timing};
use crate::reference::ReferenceKind;
use crate::variables::INFO;

/// How close, in samples relative to the sample count (at least 1e-9 of a sample), a
/// communication point must be to a sample instant to be that instant: absorbs the rounding of a
/// master's time arithmetic (fmpy accumulates t += h), far below any real step.
const SAMPLE_TOLERANCE: f64 = 1e-9;

/// `position` (a time in samples since t0) rounded to the sample it is at, if it is at one.
fn sample_at(position: f64) -> Option<f64> {
    let k = position.round();
    ((position - k).abs() <= SAMPLE_TOLERANCE * position.abs().max(1.0)).then_some(k)
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ControllerFmu {
    // The fields the variable table binds to (`crate::variables`).
    /// Real parameters as set (the coded fields are overwritten from the raw values).
    pub(crate) params: ControllerParams,
    pub(crate) controller_index: i32,
    pub(crate) timing_index: i32,
    pub(crate) ref_kind_index: i32,
    pub(crate) s2_estimator_index: i32,
    pub(crate) inputs: ControllerInputs,
    start_time: f64,
    /// The current communication point (t + h of the last step).
    time: f64,
    /// `None` until `exit_initialization` succeeds.
    controller: Option<Controller>,
    /// Sample k for the current inputs, once the outputs have been read (before initialisation:
    /// of a controller built from the parameters as set).
    #[serde(skip)]
    cache: Cell<Option<Evaluation>>,
}

/// The value behind an Integer code, or the error naming the parameter and the codes its
/// description lists (the one place they are written).
fn decode<T>(name: &str, value: i32, from_index: fn(i32) -> Option<T>) -> Result<T, String> {
    from_index(value).ok_or_else(|| {
        let codes = INFO.by_name(name).map_or("", |v| v.description);
        format!("{name} = {value}: not one of its codes ({codes})")
    })
}

impl ControllerFmu {
    /// The parameters as they would be used, codes decoded; errors name the parameter.
    pub fn resolved_params(&self) -> Result<ControllerParams, String> {
        let mut p = self.params;
        p.kind = decode("controller", self.controller_index, ControllerKind::from_index)?;
        p.timing = decode("timing", self.timing_index, Timing::from_index)?;
        p.reference.kind = decode("ref_kind", self.ref_kind_index, ReferenceKind::from_index)?;
        p.s2_estimator = decode("s2_estimator", self.s2_estimator_index, S2Estimator::from_index)?;
        Ok(p)
    }

    /// The controller, once initialised.
    pub fn controller(&self) -> Option<&Controller> {
        self.controller.as_ref()
    }

    /// t_k of the next sample: integer sample count, never an accumulated sum.
    fn sample_time(&self, c: &Controller) -> f64 {
        self.start_time + c.samples() as f64 * c.params().ts
    }

    /// Whether the current communication point is the instant of the next sample (else it lies
    /// between the last committed sample and the next).
    fn at_next_sample(&self, c: &Controller) -> bool {
        let position = (self.time - self.start_time) / c.params().ts;
        sample_at(position) == Some(c.samples() as f64)
    }

    /// After a set: the outputs of the instant are computed again from the new values.
    fn variables_set(&mut self) {
        self.cache.set(None);
    }

    /// The outputs at the current communication point.
    pub(crate) fn outputs(&self) -> ModelResult<ControllerOutputs> {
        if let Some(c) = &self.controller {
            if !self.at_next_sample(c) {
                return Ok(*c
                    .held_outputs()
                    .expect("a sample precedes every point between samples"));
            }
            if c.params().timing == Timing::OneSampleDelay {
                // Computed during the previous step: no evaluation, nothing to cache.
                return Ok(c.output(self.sample_time(c), &self.inputs));
            }
        }
        Ok(self.evaluation()?.outputs)
    }

    fn evaluation(&self) -> ModelResult<Evaluation> {
        if let Some(e) = self.cache.get() {
            return Ok(e);
        }
        let e = match &self.controller {
            Some(c) => c.evaluate(self.sample_time(c), &self.inputs),
            // Initialization Mode: the outputs the first sample would give with these parameters.
            None => {
                let c = self
                    .resolved_params()
                    .and_then(Controller::new)
                    .map_err(|e| ModelError::error(format!("cannot compute outputs: {e}")))?;
                c.evaluate(self.start_time, &self.inputs)
            }
        };
        self.cache.set(Some(e));
        Ok(e)
    }
}

impl Model for ControllerFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new() -> Self {
        let params = ControllerParams::default();
        Self {
            controller_index: params.kind as i32,
            timing_index: params.timing as i32,
            ref_kind_index: params.reference.kind as i32,
            s2_estimator_index: params.s2_estimator as i32,
            params,
            inputs: ControllerInputs::default(),
            start_time: 0.0,
            time: 0.0,
            controller: None,
            cache: Cell::new(None),
        }
    }
    fmi_model::bound_accessors!(after_set = variables_set);

    fn enter_initialization(
        &mut self,
        start_time: f64,
        _stop_time: Option<f64>,
        _tolerance: Option<f64>,
    ) -> ModelResult {
        self.start_time = start_time;
        self.time = start_time;
        self.cache.set(None);
        Ok(())
    }

    fn exit_initialization(&mut self, log: &mut Log) -> ModelResult {
        let c = self
            .resolved_params()
            .and_then(Controller::new)
            .map_err(|e| ModelError::error(format!("invalid parameter: {e}")))?;
        let m = c.observer_gain();
        log.event(format!(
            "controller {} ({}) at Ts = {} s; EHGO gain M = [{:.6e}, {:.6e}, {:.6e}, {:.6e}]",
            c.params().kind.name(),
            c.params().timing.name(),
            c.params().ts,
            m[0],
            m[1],
            m[2],
            m[3]
        ));
        self.controller = Some(c);
        self.cache.set(None);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &mut Log) -> ModelResult<StepOutcome> {
        // A bound on the work of one call, so that an absurd step cannot hang the master
        // (1e7 samples are about 28 h of controller time at Ts = 10 ms, a few seconds of CPU).
        const MAX_SAMPLES_PER_STEP: f64 = 1e7;
        let Some(c) = self.controller.as_mut() else {
            return Err(ModelError::error("do_step before exit_initialization"));
        };
        let ts = c.params().ts;
        // Samples k with t0 + k·Ts < t + h: all below the end's position, a sample at the end
        // itself excepted.
        let end = (t + h - self.start_time) / ts;
        let reached = sample_at(end).unwrap_or_else(|| end.ceil());
        let n = reached - c.samples() as f64;
        if n > MAX_SAMPLES_PER_STEP {
            return Err(ModelError::error(format!(
                "communication step h = {h} s is {n:e} samples of Ts = {ts} s; at most {MAX_SAMPLES_PER_STEP:e} per step"
            )));
        }
        // The cache, if any, holds the next sample for these inputs (read at its instant).
        let mut evaluated = self.cache.take();
        for _ in 0..n.max(0.0) as u64 {
            match evaluated.take() {
                Some(e) => c.commit(e),
                None => {
                    let t_k = self.start_time + c.samples() as f64 * ts;
                    c.advance(t_k, &self.inputs);
                }
            }
        }
        self.time = t + h;
        self.cache.set(None);
        Ok(StepOutcome::completed(self.time))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::vr;
    use fmi_model::OneValue;
    use model_description::{Causality, VarType};

    /// What the adapter does after `new()`: every parameter and input gets its start value.
    fn fresh() -> ControllerFmu {
        let mut m = ControllerFmu::new();
        for v in INFO.variables.iter().filter(|v| v.causality != Causality::Output) {
            match v.var_type {
                VarType::Real { start: Some(s), .. } => m.set_real(v.value_reference, s).unwrap(),
                VarType::Integer { start: Some(s), .. } => m.set_integer(v.value_reference, s).unwrap(),
                _ => panic!("{} has no start value", v.name),
            }
        }
        m
    }

    #[test]
    fn an_absurd_step_is_refused_instead_of_looping() {
        let mut m = initialised();
        let err = m.do_step(0.0, 1e12, &mut Log::default()).unwrap_err();
        assert!(err.message.contains("at most 1e7 per step"), "{}", err.message);
    }

    fn initialised() -> ControllerFmu {
        let mut m = fresh();
        m.exit_initialization(&mut Log::default()).unwrap();
        m
    }

    fn set(m: &mut ControllerFmu, name: &str, value: f64) {
        m.set_real(INFO.by_name(name).unwrap().value_reference, value)
            .unwrap();
    }

    fn get(m: &ControllerFmu, name: &str) -> f64 {
        m.get_real(INFO.by_name(name).unwrap().value_reference).unwrap()
    }

    #[test]
    fn table_start_values_are_the_default_parameters() {
        assert_eq!(fresh().resolved_params().unwrap(), ControllerParams::default());
    }

    #[test]
    fn every_real_variable_of_the_table_can_be_read() {
        let m = initialised();
        for v in INFO.variables {
            if let VarType::Real { .. } = v.var_type {
                assert!(m.get_real(v.value_reference).unwrap().is_finite(), "{}", v.name);
            }
        }
    }

    #[test]
    fn bad_parameters_are_rejected_at_exit_initialization_by_name() {
        let cases: [(&str, f64, &str); 6] = [
            ("alpha0", 0.0, "alpha0"),
            ("Ts", -0.01, "Ts"),
            ("c0", -280.0, "c0"),
            ("c1", 0.0, "c1"),
            ("lambda2", f64::NAN, "lambda2"),
            ("eta", f64::NAN, "eta"),
        ];
        for (name, value, expect) in cases {
            let mut m = fresh();
            set(&mut m, name, value);
            let err = m.exit_initialization(&mut Log::default()).unwrap_err();
            assert!(err.message.contains(expect), "{name}: {err}");
        }
        let mut m = fresh();
        m.set_integer(vr::CONTROLLER, 7).unwrap();
        let err = m.exit_initialization(&mut Log::default()).unwrap_err();
        assert!(
            err.message
                .contains("controller = 7: not one of its codes (Control law: 1 PID"),
            "{err}"
        );
        let mut m = fresh();
        m.set_integer(vr::TIMING, 0).unwrap();
        let err = m.exit_initialization(&mut Log::default()).unwrap_err();
        assert!(err.message.contains("timing = 0: not one of its codes"), "{err}");
    }

    #[test]
    fn outputs_reflect_the_inputs_of_the_instant_and_are_repeatable() {
        // Zero delay: only there does the command depend on the input of the instant.
        let mut m = initialised_with(ControllerKind::HosmcEhgo, Timing::ZeroDelay);
        m.do_step(0.0, 0.01, &mut Log::default()).unwrap();
        set(&mut m, "theta_meas", 0.01);
        let u1 = get(&m, "pump_speed_cmd");
        assert_eq!(u1, get(&m, "pump_speed_cmd"));
        set(&mut m, "theta_meas", 0.02);
        let u2 = get(&m, "pump_speed_cmd");
        assert_ne!(u1, u2);
        // The same number as the in-process API at t_1.
        let c = m.controller().unwrap();
        let inputs = ControllerInputs {
            theta_meas: 0.02,
            ..Default::default()
        };
        assert_eq!(u2, c.output(0.01, &inputs).pump_speed_cmd);
    }

    #[test]
    fn a_step_of_n_samples_equals_n_single_steps_with_held_inputs() {
        let mut a = initialised();
        let mut b = initialised();
        set(&mut a, "theta_meas", 0.003);
        set(&mut b, "theta_meas", 0.003);
        a.do_step(0.0, 0.03, &mut Log::default()).unwrap();
        for k in 0..3 {
            b.do_step(k as f64 * 0.01, 0.01, &mut Log::default()).unwrap();
        }
        for name in ["pump_speed_cmd", "zeta2_hat", "zeta4_hat", "u_r", "theta_ref"] {
            assert_eq!(get(&a, name), get(&b, name), "{name}");
        }
        assert_eq!(a.controller().unwrap().samples(), 3);
    }

    fn initialised_with(kind: ControllerKind, timing: Timing) -> ControllerFmu {
        let mut m = fresh();
        m.set_integer(vr::CONTROLLER, kind as i32).unwrap();
        m.set_integer(vr::TIMING, timing as i32).unwrap();
        m.exit_initialization(&mut Log::default()).unwrap();
        m
    }

    /// A measurement rich enough to move every law's states.
    fn measured(t: f64) -> f64 {
        0.4 * (0.9 * t).sin() + 0.05 * (7.0 * t).cos()
    }

    /// Drives the FMU with communication step `h` (`steps` steps, time by integer count) and the
    /// measurement set at each communication point; returns (t, pump_speed_cmd, zeta2_hat) read
    /// there, before the step.
    fn run_with_step(kind: ControllerKind, timing: Timing, h: f64, steps: u32) -> Vec<(f64, f64, f64)> {
        let mut m = initialised_with(kind, timing);
        let mut trace = Vec::new();
        for j in 0..steps {
            let t = f64::from(j) * h;
            set(&mut m, "theta_meas", measured(t));
            trace.push((t, get(&m, "pump_speed_cmd"), get(&m, "zeta2_hat")));
            m.do_step(t, h, &mut Log::default()).unwrap();
        }
        trace
    }

    /// Any communication step: the samples at k·Ts run with the inputs set for the step that
    /// reaches them, and the command is held in between. So every read equals the read, at the
    /// last sample instant before it, of a run at h = Ts fed the same held measurement; where a
    /// sample instant is a communication point (every one for h = 1 and 2.5 ms, every 1st, 2nd,
    /// 3rd for 10, 20, 30 ms) that is the command of the sample itself, bit for bit.
    #[test]
    fn any_communication_step_samples_at_k_ts_and_holds_between() {
        let ts = 0.01;
        for kind in ControllerKind::ALL {
            for timing in [Timing::ZeroDelay, Timing::OneSampleDelay] {
                for (h_ms, steps) in [(1.0, 1200), (2.5, 480), (10.0, 120), (20.0, 60), (30.0, 40)] {
                    let h = h_ms * 1e-3;
                    // The reference at h = Ts sees at sample k the measurement of the last
                    // communication point at or before t_k of the run at h.
                    let held = |k: u32| {
                        let tk = f64::from(k) * ts;
                        measured((tk / h + 1e-9).floor() * h)
                    };
                    let mut r = initialised_with(kind, timing);
                    let mut reference = Vec::new();
                    for k in 0..121u32 {
                        set(&mut r, "theta_meas", held(k));
                        reference.push((get(&r, "pump_speed_cmd"), get(&r, "zeta2_hat")));
                        r.do_step(f64::from(k) * ts, ts, &mut Log::default()).unwrap();
                    }
                    let mut at_samples = 0;
                    for (j, (t, u, z2)) in run_with_step(kind, timing, h, steps).into_iter().enumerate() {
                        let k = (t / ts + 1e-9).floor() as usize;
                        let what = format!("{kind:?} {timing:?} h = {h_ms} ms, read {j} at t = {t}");
                        assert_eq!((u, z2), reference[k], "{what} (sample {k})");
                        at_samples += usize::from((t / ts - k as f64).abs() < 1e-9);
                    }
                    let expected = if h >= ts { steps as usize } else { 120 };
                    assert_eq!(at_samples, expected, "h = {h_ms} ms: reads at sample instants");
                }
            }
        }
    }

    #[test]
    fn a_step_that_reaches_no_sample_changes_nothing_but_the_time() {
        let mut m = initialised_with(ControllerKind::HosmcEhgo, Timing::ZeroDelay);
        set(&mut m, "theta_meas", 0.01);
        m.do_step(0.0, 0.004, &mut Log::default()).unwrap();
        assert_eq!(
            m.controller().unwrap().samples(),
            1,
            "the sample at t = 0 is reached"
        );
        let held = get(&m, "pump_speed_cmd");
        set(&mut m, "theta_meas", 0.5); // between samples: the outputs hold
        assert_eq!(get(&m, "pump_speed_cmd"), held);
        m.do_step(0.004, 0.004, &mut Log::default()).unwrap();
        assert_eq!(
            m.controller().unwrap().samples(),
            1,
            "t = 0.01 is not reached by [0.004, 0.008)"
        );
        // [0.008, 0.01) ends at the sample: it belongs to the next step, read at its instant.
        m.do_step(0.008, 0.002, &mut Log::default()).unwrap();
        assert_eq!(m.controller().unwrap().samples(), 1);
        assert_ne!(
            get(&m, "pump_speed_cmd"),
            held,
            "at t = 0.01 the command is sample 1's"
        );
        // Rounding noise of a master's time arithmetic is absorbed.
        m.do_step(0.01 * (1.0 + 1e-13), 0.03 * (1.0 + 1e-12), &mut Log::default())
            .unwrap();
        assert_eq!(m.controller().unwrap().samples(), 4);
    }

    /// With the one-sample delay no output depends on an input of the current instant.
    #[test]
    fn the_delayed_outputs_do_not_depend_on_the_current_inputs() {
        for kind in ControllerKind::ALL {
            let mut m = initialised_with(kind, Timing::OneSampleDelay);
            assert_eq!(
                get(&m, "pump_speed_cmd"),
                0.0,
                "no command before the first sample"
            );
            for k in 0..30 {
                let t = f64::from(k) * 0.01;
                set(&mut m, "theta_meas", measured(t));
                let before: Vec<f64> = INFO
                    .variables
                    .iter()
                    .filter(|v| v.causality == Causality::Output)
                    .map(|v| get(&m, v.name))
                    .collect();
                set(&mut m, "theta_meas", measured(t) + 0.3);
                set(&mut m, "theta_ref_ext", 0.7);
                let after: Vec<f64> = INFO
                    .variables
                    .iter()
                    .filter(|v| v.causality == Causality::Output)
                    .map(|v| get(&m, v.name))
                    .collect();
                assert_eq!(before, after, "{kind:?} at t = {t}");
                set(&mut m, "theta_meas", measured(t));
                set(&mut m, "theta_ref_ext", 0.0);
                m.do_step(t, 0.01, &mut Log::default()).unwrap();
            }
        }
    }

    /// do_step commits the evaluation cached by a read of the outputs: the run must be the one
    /// of an FMU whose outputs are never read, bit for bit, for every law and multi-sample steps.
    #[test]
    fn reading_the_outputs_before_a_step_does_not_change_the_run() {
        for (kind, timing) in ControllerKind::ALL
            .into_iter()
            .flat_map(|k| [(k, Timing::ZeroDelay), (k, Timing::OneSampleDelay)])
        {
            let start = || initialised_with(kind, timing);
            let (mut read, mut unread) = (start(), start());
            let mut t = 0.0f64;
            for k in 0..60u32 {
                let h = match k % 7 {
                    3 => 0.03,
                    5 => 0.004,
                    _ => 0.01,
                };
                let y = 0.4 * (0.9 * t).sin() + 1e-4 * f64::from(k % 3);
                for m in [&mut read, &mut unread] {
                    set(m, "theta_meas", y);
                }
                let _ = get(&read, "zeta4_hat");
                read.do_step(t, h, &mut Log::default()).unwrap();
                unread.do_step(t, h, &mut Log::default()).unwrap();
                t += h;
                assert_eq!(
                    postcard::to_allocvec(&read).unwrap(),
                    postcard::to_allocvec(&unread).unwrap(),
                    "{} {timing:?} at step {k}",
                    kind.name()
                );
            }
        }
    }

    #[test]
    fn serialised_state_restores_bit_identically() {
        let mut m = initialised();
        for k in 0..50 {
            set(&mut m, "theta_meas", 0.001 * k as f64);
            m.do_step(k as f64 * 0.01, 0.01, &mut Log::default()).unwrap();
        }
        let _ = get(&m, "pump_speed_cmd"); // fill the cache: it must not leak into the state
        let bytes = postcard::to_allocvec(&m).unwrap();
        let run = |m: &mut ControllerFmu| {
            let mut trace = Vec::new();
            for k in 50..80 {
                set(m, "theta_meas", 0.05 + 0.002 * (k as f64).sin());
                trace.push(get(m, "pump_speed_cmd").to_bits());
                trace.push(get(m, "zeta4_hat").to_bits());
                m.do_step(k as f64 * 0.01, 0.01, &mut Log::default()).unwrap();
            }
            trace
        };
        let first = run(&mut m);
        let mut restored: ControllerFmu = postcard::from_bytes(&bytes).unwrap();
        assert_eq!(first, run(&mut restored));
    }
}
