//! The sampled-data controller (SPEC §3.1, §4): at t_k it reads y_k = θ_meas (and the external
//! reference), computes u_k, and u_k is held until t_{k+1} (zero-order hold, no computation
//! delay). [`Controller::output`] evaluates sample k without changing anything, so it can be
//! called any number of times; [`Controller::advance`] evaluates and commits it.
//!
//! The EHGO runs for every law (with the saturated u actually applied), so `zeta_hat` is always
//! the observer's estimate: for PID and SMC it is a monitor that does not act on the pump.

use serde::{Deserialize, Serialize};

use crate::ehgo::Ehgo;
use crate::laws::differentiator::{self, DiffState};
use crate::laws::hosmc::{self, S2Estimator, UrDynamics};
use crate::laws::pid::{self, PidState};
use crate::laws::sliding;
use crate::laws::{saturate, sgn};
use crate::params::{ControllerKind, ControllerParams};
use crate::reference::{FilterState, RefSample, ReferenceGenerator};

/// What the controller reads at t_k. The pressures are part of the interface (SPEC §4) but no
/// law uses them: the EHGO estimates ẋ2 from the angle alone, as in the paper.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ControllerInputs {
    pub theta_meas: f64,
    pub p1_meas: f64,
    pub p2_meas: f64,
    pub theta_ref_ext: f64,
}

/// Everything the controller computes at t_k.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ControllerOutputs {
    /// u_k, saturated [rad/s].
    pub pump_speed_cmd: f64,
    /// u_k before saturation [rad/s].
    pub pump_speed_unsat: f64,
    /// x1d(t_k) and its derivatives.
    pub reference: RefSample,
    /// EHGO posterior ζ̂_k.
    pub zeta_hat: [f64; 4],
    /// EHGO innovation ν_k [rad].
    pub innovation: f64,
    /// The first sliding surface of the active law's states (EHGO states for PID) [rad/s²].
    pub s1: f64,
    /// ŝ2 by the chosen estimator, with the HOSMC u_r (zero for the other laws) [rad/s³].
    pub s2_hat: f64,
    /// HOSMC u_r,k (zero for the other laws) [rad/s³].
    pub u_r: f64,
    /// Model-free differentiator velocity and acceleration (the SMC's states).
    pub diff_velocity: f64,
    pub diff_acceleration: f64,
}

/// What sample k leaves for sample k+1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Memory {
    y_prev: f64,
    /// The saturated command held over [t_k, t_{k+1}).
    u_prev: f64,
    zeta: [f64; 4],
    pid: PidState,
    diff: DiffState,
    s1_prev: f64,
    /// u_r,k+1.
    u_r: f64,
    filter: FilterState,
}

/// Sample k evaluated but not committed: what [`Controller::commit`] needs to commit it without
/// evaluating it again (the FMU evaluates sample k when the master reads the outputs at t_k,
/// then commits it in `do_step`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Evaluation {
    pub outputs: ControllerOutputs,
    memory: Memory,
    /// k of the sample evaluated.
    sample: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    params: ControllerParams,
    ehgo: Ehgo,
    reference: ReferenceGenerator,
    ur_dynamics: UrDynamics,
    diff_coef: f64,
    /// `None` before the first sample.
    memory: Option<Memory>,
    samples: u64,
}

impl Controller {
    /// Validates the parameters (the message names the parameter and its value) and computes
    /// the observer gain and the discretisations.
    pub fn new(params: ControllerParams) -> Result<Controller, String> {
        params.validate()?;
        let ehgo = Ehgo::new(params.alpha0, &params.lambda, params.ts, params.nominal)?;
        let reference = ReferenceGenerator::new(params.reference, params.ts)?;
        Ok(Controller {
            ur_dynamics: UrDynamics::new(params.t_hosmc, params.ts),
            diff_coef: differentiator::coefficient(params.ts, params.diff_tau),
            params,
            ehgo,
            reference,
            memory: None,
            samples: 0,
        })
    }

    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// The EHGO gain M computed at initialisation.
    pub fn observer_gain(&self) -> [f64; 4] {
        self.ehgo.m
    }

    /// Samples committed so far (k of the next sample).
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// The outputs at t_k for these inputs; changes nothing.
    pub fn output(&self, t_k: f64, inputs: &ControllerInputs) -> ControllerOutputs {
        self.evaluate(t_k, inputs).outputs
    }

    /// Evaluates sample k and commits it; returns the outputs at t_k (those `output` gives).
    pub fn advance(&mut self, t_k: f64, inputs: &ControllerInputs) -> ControllerOutputs {
        let e = self.evaluate(t_k, inputs);
        self.commit(e);
        e.outputs
    }

    /// Commits an evaluation of the next sample, as [`Controller::advance`] with the same
    /// `t_k` and inputs would (the caller keeps it only while neither has changed).
    pub(crate) fn commit(&mut self, e: Evaluation) {
        debug_assert_eq!(e.sample, self.samples, "evaluation of another sample");
        self.memory = Some(e.memory);
        self.samples += 1;
    }

    pub(crate) fn evaluate(&self, t_k: f64, inputs: &ControllerInputs) -> Evaluation {
        let p = &self.params;
        let prev = self.memory.as_ref();
        let y = inputs.theta_meas;
        let filter = prev.and_then(|m| m.filter);
        let (r, filter) = self.reference.sample(t_k, inputs.theta_ref_ext, &filter);

        let (zeta, innovation) = match prev {
            None => (Ehgo::initial(y), 0.0),
            Some(m) => {
                let upd = self.ehgo.update(&m.zeta, m.y_prev, m.u_prev, y);
                (upd.posterior, upd.innovation)
            }
        };
        let diff = differentiator::differentiate(self.diff_coef, p.ts, prev.map(|m| &m.diff), y);

        // The states the law acts on: the differentiator for SMC, the observer otherwise.
        let (zeta2, zeta3, zeta4) = match p.kind {
            ControllerKind::Smc => (diff.v, diff.a, 0.0),
            _ => (zeta[1], zeta[2], zeta[3]),
        };
        let surf = sliding::surface(&p.surface, y, zeta2, zeta3, &r);
        let s1_prev = prev.map_or(surf.s1, |m| m.s1_prev);
        let hosmc = p.kind == ControllerKind::HosmcEhgo;
        let u_r = if hosmc { prev.map_or(0.0, |m| m.u_r) } else { 0.0 };
        let s2_hat = match p.s2_estimator {
            S2Estimator::Innovation => hosmc::s2_from_innovation(u_r, self.ehgo.m[2], p.ts, innovation),
            S2Estimator::FiniteDifference => hosmc::s2_from_difference(surf.s1, s1_prev, p.ts, p.surface.k3),
        };

        let mut pid_state = prev.map_or_else(PidState::default, |m| m.pid);
        let mut u_r_next = 0.0;
        let u_unsat = match p.kind {
            ControllerKind::Pid => {
                let (u, s) = pid::pid_step(&p.pid, p.ts, p.u_max, prev.map(|m| &m.pid), r.x - y);
                pid_state = s;
                u
            }
            ControllerKind::Smc | ControllerKind::SmcEhgo | ControllerKind::HosmcEhgo => {
                let u_eq = sliding::equivalent_control(&p.surface, &p.nominal, y, zeta2, zeta4, &r, &surf);
                let u_sw = if hosmc {
                    u_r_next = self.ur_dynamics.next(u_r, -p.eta * sgn(s2_hat));
                    u_r
                } else {
                    -p.eta * sgn(surf.s1)
                };
                sliding::command(&p.nominal, y, u_eq, u_sw)
            }
        };
        let u = saturate(u_unsat, p.u_max);

        let out = ControllerOutputs {
            pump_speed_cmd: u,
            pump_speed_unsat: u_unsat,
            reference: r,
            zeta_hat: zeta,
            innovation,
            s1: surf.s1,
            s2_hat,
            u_r,
            diff_velocity: diff.v,
            diff_acceleration: diff.a,
        };
        let memory = Memory {
            y_prev: y,
            u_prev: u,
            zeta,
            pid: pid_state,
            diff,
            s1_prev: surf.s1,
            u_r: u_r_next,
            filter,
        };
        Evaluation {
            outputs: out,
            memory,
            sample: self.samples,
        }
    }
}
