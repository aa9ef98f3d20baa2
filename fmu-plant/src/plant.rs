//! The in-process plant: state, inputs, solver and sensors in one plain-data value.

use serde::{Deserialize, Serialize};

use crate::dynamics::{Inputs, OMEGA, P1, P2, State, THETA, rhs, static_equilibrium, zeta4};
use crate::hydraulics::{Flows, volumes};
use crate::mechanics::load_torque;
use crate::params::PlantParams;
use crate::sensors::{self, Measurements, Sensors};
use crate::solver::{Dopri5, StepStats, Tolerances};

/// Every output of the plant FMU (SPEC §4), with the same names.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlantOutputs {
    /// Encoder reading [rad].
    pub theta_meas: f64,
    /// Chamber 1 pressure transducer reading [Pa].
    pub p1_meas: f64,
    /// Chamber 2 pressure transducer reading [Pa].
    pub p2_meas: f64,
    /// True angle [rad].
    pub theta: f64,
    /// True angular velocity [rad/s].
    pub omega: f64,
    /// True chamber 1 pressure [Pa].
    pub p1: f64,
    /// True chamber 2 pressure [Pa].
    pub p2: f64,
    /// Payload torque `F·r` for the current payload force [N·m].
    pub load_torque: f64,
    /// Lumped disturbance ζ4 for the current state and inputs [rad/s³].
    pub zeta4: f64,
    /// Check valve flow, tank → chamber 1 [m³/s].
    pub q_check1: f64,
    /// Check valve flow, tank → chamber 2 [m³/s].
    pub q_check2: f64,
    /// Relief valve flow, chamber 1 → tank [m³/s].
    pub q_relief1: f64,
    /// Relief valve flow, chamber 2 → tank [m³/s].
    pub q_relief2: f64,
}

/// The EHRA plant: clone it to snapshot it, serialise it to store it; both continue bit for bit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    params: PlantParams,
    tolerances: Tolerances,
    state: State,
    time: f64,
    /// Commanded pump speed as set (saturation happens in [`Inputs::new`]).
    pump_speed_cmd: f64,
    payload_force: f64,
    solver: Dopri5,
    sensors: Sensors,
    measured: Measurements,
}

impl Plant {
    /// Validates the parameters and starts at t = 0 in the static equilibrium that holds
    /// `payload_force` at θ0, with the first sensor sample already taken.
    pub fn new(params: PlantParams, payload_force: f64) -> Result<Plant, String> {
        params.validate()?;
        check_input("payload_force", payload_force)?;
        let state = static_equilibrium(payload_force, &params);
        let mut sensors = Sensors::new(params.seed);
        let measured = sensors.sample(&state, &params);
        Ok(Plant {
            tolerances: Tolerances::from_params(&params),
            params,
            state,
            time: 0.0,
            pump_speed_cmd: 0.0,
            payload_force,
            solver: Dopri5::new(),
            sensors,
            measured,
        })
    }

    /// The outputs a plant built from these parameters and inputs would show before its first
    /// sample: static-equilibrium state, noise-free (quantised) measurements.
    pub fn start_outputs(
        params: &PlantParams,
        pump_speed_cmd: f64,
        payload_force: f64,
    ) -> Result<PlantOutputs, String> {
        params.validate()?;
        check_input("pump_speed_cmd", pump_speed_cmd)?;
        check_input("payload_force", payload_force)?;
        let state = static_equilibrium(payload_force, params);
        let measured = sensors::ideal(&state, params);
        Ok(outputs_of(
            &state,
            &measured,
            pump_speed_cmd,
            payload_force,
            params,
        ))
    }

    /// Sets the commanded pump speed [rad/s]; the model saturates it at ±u_max (the motor limit).
    /// A non-finite value makes the next [`Plant::step`] fail.
    pub fn set_pump_speed_cmd(&mut self, u: f64) {
        self.pump_speed_cmd = u;
    }

    /// Sets the payload force [N] (positive pulls towards −θ). A non-finite value makes the
    /// next [`Plant::step`] fail.
    pub fn set_payload_force(&mut self, f: f64) {
        self.payload_force = f;
    }

    /// Advances from `t` to `t + h` with the inputs held, then samples the sensors.
    /// On error nothing changes (state, time, noise generator) and the message says why.
    pub fn step(&mut self, t: f64, h: f64) -> Result<(), String> {
        if !(h > 0.0 && h.is_finite() && t.is_finite()) {
            return Err(format!(
                "step from t = {t} with h = {h}: t must be finite and h > 0"
            ));
        }
        check_input("pump_speed_cmd", self.pump_speed_cmd)?;
        check_input("payload_force", self.payload_force)?;
        let params = &self.params;
        let inputs = Inputs::new(self.pump_speed_cmd, self.payload_force, params);
        let mut state = self.state;
        let mut solver = self.solver;
        let result = solver.advance(|x| rhs(x, &inputs, params), &mut state, t, h, &self.tolerances);
        // Keep the work counters even of a failed step (they explain the failure).
        self.solver.stats = solver.stats;
        result?;
        let (v1, v2) = volumes(state[THETA], params);
        if v1 <= 0.0 || v2 <= 0.0 {
            return Err(format!(
                "at t = {}: θ = {} rad leaves a non-positive chamber volume (V1 = {v1:e}, V2 = {v2:e} m³); \
                 the end stops (k_es) are too soft for the load",
                t + h,
                state[THETA]
            ));
        }
        self.solver = solver;
        self.state = state;
        self.time = t + h;
        self.measured = self.sensors.sample(&self.state, &self.params);
        Ok(())
    }

    /// All outputs; `zeta4` and `load_torque` use the inputs as currently set.
    pub fn outputs(&self) -> PlantOutputs {
        outputs_of(
            &self.state,
            &self.measured,
            self.pump_speed_cmd,
            self.payload_force,
            &self.params,
        )
    }

    /// The true state `[θ, ω, P1, P2]`.
    pub fn state(&self) -> [f64; 4] {
        self.state
    }

    pub fn params(&self) -> &PlantParams {
        &self.params
    }

    /// Sets the time of the current state (the FMU's start time); the model itself is autonomous.
    pub fn set_start_time(&mut self, t0: f64) {
        self.time = t0;
    }

    /// Time reached by the last step (0 after [`Plant::new`]).
    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn pump_speed_cmd(&self) -> f64 {
        self.pump_speed_cmd
    }

    pub fn payload_force(&self) -> f64 {
        self.payload_force
    }

    /// Work done by the solver in the last step (sub-steps, RHS evaluations).
    pub fn solver_stats(&self) -> StepStats {
        self.solver.stats
    }
}

fn check_input(name: &str, value: f64) -> Result<(), String> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(format!("input {name} = {value} is not finite"))
    }
}

fn outputs_of(x: &State, m: &Measurements, u_cmd: f64, force: f64, p: &PlantParams) -> PlantOutputs {
    let inputs = Inputs::new(u_cmd, force, p);
    let flows = Flows::at(x[P1], x[P2], inputs.u, p);
    PlantOutputs {
        theta_meas: m.theta,
        p1_meas: m.p1,
        p2_meas: m.p2,
        theta: x[THETA],
        omega: x[OMEGA],
        p1: x[P1],
        p2: x[P2],
        load_torque: load_torque(force, p),
        zeta4: zeta4(x, &inputs, p),
        q_check1: flows.check1,
        q_check2: flows.check2,
        q_relief1: flows.relief1,
        q_relief2: flows.relief2,
    }
}
