//! [`ControllerFmu`]: the controller behind the safe FMI 2.0 [`Model`] trait.
//!
//! Parameters are stored as set (enumerations as raw integers) and validated together at
//! `exit_initialization`, so that a bad value is reported there with its name. Outputs are
//! computed on demand from the committed state and the inputs of the current instant (cached
//! until the next set or step; the cache is derived data and is not serialised), so reading
//! them twice gives the same value and they always reflect the inputs set at t_k.
//! `do_step(t, h)` accepts h = n·Ts and commits n samples with the inputs held; the first is
//! the cached evaluation when the master has read the outputs, so it is not computed twice.

use std::cell::Cell;

use fmi2::{Log, Model, ModelError, ModelResult};
use model_description::ModelInfo;
use serde::{Deserialize, Serialize};

use crate::controller::{Controller, ControllerInputs, ControllerOutputs, Evaluation};
use crate::laws::hosmc::S2Estimator;
use crate::params::{ControllerKind, ControllerParams};
use crate::reference::ReferenceKind;
use crate::variables::{INFO, vr};

/// Relative tolerance on h = n·Ts.
const STEP_TOLERANCE: f64 = 1e-9;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ControllerFmu {
    /// Real parameters as set (the enumeration fields are overwritten from the raw values).
    params: ControllerParams,
    controller_index: i32,
    ref_kind_index: i32,
    s2_estimator_index: i32,
    inputs: ControllerInputs,
    start_time: f64,
    /// `None` until `exit_initialization` succeeds.
    controller: Option<Controller>,
    /// Sample k for the current inputs, once the outputs have been read (before initialisation:
    /// of a controller built from the parameters as set).
    #[serde(skip)]
    cache: Cell<Option<Evaluation>>,
}

/// The Real parameter behind a value reference.
fn real_param(p: &mut ControllerParams, vr: u32) -> Option<&mut f64> {
    Some(match vr {
        vr::TS => &mut p.ts,
        vr::REF_AMPLITUDE => &mut p.reference.amplitude,
        vr::REF_FREQUENCY => &mut p.reference.frequency,
        vr::REF_OFFSET => &mut p.reference.offset,
        vr::REF_STEP_TIME => &mut p.reference.step_time,
        vr::REF_RISE_TIME => &mut p.reference.rise_time,
        vr::REF_FILTER_TAU => &mut p.reference.filter_tau,
        vr::KP => &mut p.pid.kp,
        vr::KI => &mut p.pid.ki,
        vr::KD => &mut p.pid.kd,
        vr::N_D => &mut p.pid.n_d,
        vr::C0 => &mut p.surface.c0,
        vr::C1 => &mut p.surface.c1,
        vr::K3 => &mut p.surface.k3,
        vr::ETA => &mut p.eta,
        vr::T_HOSMC => &mut p.t_hosmc,
        vr::ALPHA0 => &mut p.alpha0,
        vr::LAMBDA1 => &mut p.lambda[0],
        vr::LAMBDA2 => &mut p.lambda[1],
        vr::LAMBDA3 => &mut p.lambda[2],
        vr::LAMBDA4 => &mut p.lambda[3],
        vr::DIFF_TAU => &mut p.diff_tau,
        vr::U_MAX => &mut p.u_max,
        vr::J_NOM => &mut p.nominal.j,
        vr::D_R_NOM => &mut p.nominal.d_r,
        vr::D_P_NOM => &mut p.nominal.d_p,
        vr::BETA_E_NOM => &mut p.nominal.beta_e,
        vr::V01_NOM => &mut p.nominal.v01,
        vr::V02_NOM => &mut p.nominal.v02,
        _ => return None,
    })
}

fn input_slot(i: &mut ControllerInputs, vr: u32) -> Option<(&mut f64, &'static str)> {
    Some(match vr {
        vr::THETA_MEAS => (&mut i.theta_meas, "theta_meas"),
        vr::P1_MEAS => (&mut i.p1_meas, "p1_meas"),
        vr::P2_MEAS => (&mut i.p2_meas, "p2_meas"),
        vr::THETA_REF_EXT => (&mut i.theta_ref_ext, "theta_ref_ext"),
        _ => return None,
    })
}

fn output_value(o: &ControllerOutputs, vr: u32) -> Option<f64> {
    Some(match vr {
        vr::PUMP_SPEED_CMD => o.pump_speed_cmd,
        vr::THETA_REF => o.reference.x,
        vr::THETA_REF_DOT => o.reference.xd,
        vr::THETA_REF_DDOT => o.reference.xdd,
        vr::THETA_REF_DDDOT => o.reference.xddd,
        vr::ZETA1_HAT => o.zeta_hat[0],
        vr::ZETA2_HAT => o.zeta_hat[1],
        vr::ZETA3_HAT => o.zeta_hat[2],
        vr::ZETA4_HAT => o.zeta_hat[3],
        vr::S1 => o.s1,
        vr::S2_HAT => o.s2_hat,
        vr::U_R => o.u_r,
        vr::PUMP_SPEED_UNSAT => o.pump_speed_unsat,
        vr::INNOVATION => o.innovation,
        vr::DIFF_VELOCITY => o.diff_velocity,
        vr::DIFF_ACCELERATION => o.diff_acceleration,
        _ => return None,
    })
}

impl ControllerFmu {
    /// The parameters as they would be used, enumerations decoded; errors name the parameter.
    pub fn resolved_params(&self) -> Result<ControllerParams, String> {
        let mut p = self.params;
        p.kind = ControllerKind::from_index(self.controller_index).ok_or_else(|| {
            format!(
                "controller = {}: must be 1 (PID), 2 (SMC), 3 (SMC_EHGO) or 4 (HOSMC_EHGO)",
                self.controller_index
            )
        })?;
        p.reference.kind = ReferenceKind::from_index(self.ref_kind_index).ok_or_else(|| {
            format!(
                "ref_kind = {}: must be 1 (Sine), 2 (Step) or 3 (External)",
                self.ref_kind_index
            )
        })?;
        p.s2_estimator = S2Estimator::from_index(self.s2_estimator_index).ok_or_else(|| {
            format!(
                "s2_estimator = {}: must be 1 (Innovation) or 2 (FiniteDifference)",
                self.s2_estimator_index
            )
        })?;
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
            ref_kind_index: params.reference.kind as i32,
            s2_estimator_index: params.s2_estimator as i32,
            params,
            inputs: ControllerInputs::default(),
            start_time: 0.0,
            controller: None,
            cache: Cell::new(None),
        }
    }

    fn get_real(&self, vr: u32) -> ModelResult<f64> {
        let mut inputs = self.inputs;
        if let Some((v, _)) = input_slot(&mut inputs, vr) {
            return Ok(*v);
        }
        let mut params = self.params;
        if let Some(v) = real_param(&mut params, vr) {
            return Ok(*v);
        }
        let out = self.evaluation()?.outputs;
        output_value(&out, vr)
            .ok_or_else(|| ModelError::error(format!("no Real variable with value reference {vr}")))
    }

    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult {
        if let Some((slot, name)) = input_slot(&mut self.inputs, vr) {
            if !value.is_finite() {
                return Err(ModelError::error(format!(
                    "{name} = {value}: an input must be finite"
                )));
            }
            *slot = value;
        } else if let Some(slot) = real_param(&mut self.params, vr) {
            // Checked with all the others at exit_initialization.
            *slot = value;
        } else {
            return Err(ModelError::error(format!(
                "Real variable with value reference {vr} cannot be set"
            )));
        }
        self.cache.set(None);
        Ok(())
    }

    fn get_integer(&self, vr: u32) -> ModelResult<i32> {
        match vr {
            vr::CONTROLLER => Ok(self.controller_index),
            vr::REF_KIND => Ok(self.ref_kind_index),
            vr::S2_ESTIMATOR => Ok(self.s2_estimator_index),
            _ => Err(ModelError::error(format!(
                "no Integer variable with value reference {vr}"
            ))),
        }
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult {
        match vr {
            vr::CONTROLLER => self.controller_index = value,
            vr::REF_KIND => self.ref_kind_index = value,
            vr::S2_ESTIMATOR => self.s2_estimator_index = value,
            _ => {
                return Err(ModelError::error(format!(
                    "no Integer variable with value reference {vr}"
                )));
            }
        }
        self.cache.set(None);
        Ok(())
    }

    fn setup_experiment(
        &mut self,
        start_time: f64,
        _stop_time: Option<f64>,
        _tolerance: Option<f64>,
    ) -> ModelResult {
        if !start_time.is_finite() {
            return Err(ModelError::error(format!(
                "start time = {start_time}: must be finite"
            )));
        }
        self.start_time = start_time;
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
            "controller {} at Ts = {} s; EHGO gain M = [{:.6e}, {:.6e}, {:.6e}, {:.6e}]",
            c.params().kind.name(),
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

    fn do_step(&mut self, _t: f64, h: f64, _log: &mut Log) -> ModelResult {
        // A bound on the work of one call, so that an absurd step cannot hang the master
        // (1e7 samples are about 28 h of controller time at Ts = 10 ms, a few seconds of CPU).
        const MAX_SAMPLES_PER_STEP: f64 = 1e7;
        let Some(c) = self.controller.as_mut() else {
            return Err(ModelError::error("do_step before exit_initialization"));
        };
        let ts = c.params().ts;
        let n = (h / ts).round();
        if n < 1.0 || (h - n * ts).abs() > STEP_TOLERANCE * h {
            return Err(ModelError::error(format!(
                "communication step h = {h} s is not a whole multiple of Ts = {ts} s"
            )));
        }
        if n > MAX_SAMPLES_PER_STEP {
            return Err(ModelError::error(format!(
                "communication step h = {h} s is {n:e} samples of Ts = {ts} s; at most {MAX_SAMPLES_PER_STEP:e} per step"
            )));
        }
        // The cache, if any, holds sample k of this controller for these inputs.
        let mut evaluated = self.cache.take();
        for _ in 0..n as u64 {
            match evaluated.take() {
                Some(e) => c.commit(e),
                None => {
                    let t_k = self.start_time + c.samples() as f64 * ts;
                    c.advance(t_k, &self.inputs);
                }
            }
        }
        self.cache.set(None);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::{Causality, VarType};

    /// What the adapter does after `new()`: every parameter and input gets its start value.
    fn fresh() -> ControllerFmu {
        let mut m = ControllerFmu::new();
        for v in INFO.variables.iter().filter(|v| v.causality != Causality::Output) {
            match v.var_type {
                VarType::Real { start: Some(s), .. } => m.set_real(v.value_reference, s).unwrap(),
                VarType::Enumeration { start: Some(s), .. } => m.set_integer(v.value_reference, s).unwrap(),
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
    fn non_finite_inputs_are_rejected_naming_the_variable() {
        let mut m = initialised();
        let err = m.set_real(vr::THETA_MEAS, f64::NAN).unwrap_err();
        assert!(err.message.contains("theta_meas"), "{err}");
        let err = m.set_real(vr::P2_MEAS, f64::INFINITY).unwrap_err();
        assert!(err.message.contains("p2_meas"), "{err}");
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
        assert!(err.message.contains("controller = 7"), "{err}");
    }

    #[test]
    fn outputs_reflect_the_inputs_of_the_instant_and_are_repeatable() {
        let mut m = initialised();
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

    #[test]
    fn steps_that_are_not_whole_multiples_of_ts_are_rejected() {
        let mut m = initialised();
        for h in [0.015, 0.005, 0.0100001] {
            let err = m.do_step(0.0, h, &mut Log::default()).unwrap_err();
            assert!(
                err.message.contains(&format!("h = {h}")) && err.message.contains("Ts = 0.01"),
                "{err}"
            );
        }
        // Rounding noise of a master's time arithmetic is accepted.
        m.do_step(0.0, 0.03 * (1.0 + 1e-12), &mut Log::default()).unwrap();
        assert_eq!(m.controller().unwrap().samples(), 3);
    }

    /// do_step commits the evaluation cached by a read of the outputs: the run must be the one
    /// of an FMU whose outputs are never read, bit for bit, for every law and multi-sample steps.
    #[test]
    fn reading_the_outputs_before_a_step_does_not_change_the_run() {
        for kind in ControllerKind::ALL {
            let start = || {
                let mut m = fresh();
                m.set_integer(vr::CONTROLLER, kind as i32).unwrap();
                m.exit_initialization(&mut Log::default()).unwrap();
                m
            };
            let (mut read, mut unread) = (start(), start());
            let mut t = 0.0f64;
            for k in 0..60u32 {
                let h = if k % 7 == 3 { 0.03 } else { 0.01 };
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
                    "{} at step {k}",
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
