//! The in-process plant: state, inputs, solver and sensors in one plain-data value.

use serde::{Deserialize, Serialize};

use crate::dynamics::{Inputs, OMEGA, P1, P2, State, THETA, rhs, rhs_in, static_equilibrium, zeta4};
use crate::hydraulics::{Flows, volumes};
use crate::mechanics::{Contact, load_torque};
use crate::params::PlantParams;
use crate::sensors::{self, Measurements, Sensors};
use crate::solver::{Integrator, StepStats, Tolerances};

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
    solver: Integrator,
    sensors: Sensors,
    measured: Measurements,
    /// The sensors' clock: sample `k` is taken at `sample_origin + k·sensor_period`;
    /// `next_sample` is the `k` of the next one.
    sample_origin: f64,
    next_sample: u64,
    /// The end stops' regime: taken from θ after every Co-Simulation step, changed only at
    /// events in Model Exchange.
    contact: Contact,
}

/// Two instants closer than this fraction of the sensor period are one instant: masters compute
/// communication points as `t0 + k·h` or by accumulating `t += h`, which differ by rounding only.
const SAMPLE_TIME_TOLERANCE: f64 = 1e-6;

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
            contact: Contact::of(state[THETA], &params),
            params,
            state,
            time: 0.0,
            pump_speed_cmd: 0.0,
            payload_force,
            solver: Integrator::new(),
            sensors,
            measured,
            sample_origin: 0.0,
            next_sample: 1,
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
            Contact::of(state[THETA], params),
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

    /// Advances from `t` to `t + h` with the inputs held, sampling the sensors at every sample
    /// instant the step reaches (one at its end when the step is a sensor period, none or
    /// several otherwise): the integration stops at each instant inside the step, so a master's
    /// step size changes neither the sample instants nor the noise sequence.
    /// On error nothing changes (state, time, sensor clock, noise generator) and the message
    /// says why.
    pub fn step(&mut self, t: f64, h: f64) -> Result<(), String> {
        if !(h > 0.0 && h.is_finite() && t.is_finite()) {
            return Err(format!(
                "step from t = {t} with h = {h}: t must be finite and h > 0"
            ));
        }
        check_input("pump_speed_cmd", self.pump_speed_cmd)?;
        check_input("payload_force", self.payload_force)?;
        let t_end = t + h;
        let params = &self.params;
        let inputs = Inputs::new(self.pump_speed_cmd, self.payload_force, params);
        let mut state = self.state;
        let mut solver = self.solver;
        let mut sensors = self.sensors.clone();
        let mut measured = self.measured;
        let mut next_sample = self.next_sample;
        let mut t_now = t;
        let mut work = StepStats::default();
        loop {
            let t_sample = self.sample_time(next_sample);
            let sample_at_end = self.same_instant(t_sample, t_end);
            // The segment ends at the step's end or at a sample instant inside the step.
            let (t_to, at_end, samples) = if sample_at_end || t_sample > t_end {
                (t_end, true, sample_at_end)
            } else {
                (t_sample.max(t_now), false, true)
            };
            // A step that is one segment integrates over exactly the master's h, so that a
            // master stepping at the sensor period integrates as it did before the sensor clock.
            let segment = if at_end && t_now == t { h } else { t_to - t_now };
            if segment > 0.0 {
                // One budget of solver_max_substeps for the whole communication step, however
                // many sample instants split it (a tiny sensor_period cannot make a step endless).
                let used = work.accepted + work.rejected;
                if used >= self.tolerances.max_substeps {
                    return Err(format!(
                        "step from t = {t} with h = {h}: more than solver_max_substeps = {} internal steps, \
                         {} sensor samples (sensor_period = {} s) reached by t = {t_now}",
                        self.tolerances.max_substeps,
                        next_sample - self.next_sample,
                        params.sensor_period
                    ));
                }
                let budget = Tolerances {
                    max_substeps: self.tolerances.max_substeps - used,
                    ..self.tolerances
                };
                let rhs = |x: &State| rhs(x, &inputs, params);
                let result = solver.advance(rhs, &mut state, t_now, segment, &budget);
                work.accepted += solver.stats.accepted;
                work.rejected += solver.stats.rejected;
                work.rhs_evaluations += solver.stats.rhs_evaluations;
                // Keep the work counters even of a failed step (they explain the failure).
                self.solver.stats = work;
                result?;
                check_volumes(&state, t_to, params)?;
            }
            t_now = t_to;
            if samples {
                measured = sensors.sample(&state, params);
                next_sample += 1;
            }
            if at_end {
                break;
            }
        }
        solver.stats = work;
        self.solver = solver;
        self.state = state;
        self.time = t_end;
        self.sensors = sensors;
        self.measured = measured;
        self.next_sample = next_sample;
        self.contact = Contact::of(state[THETA], params);
        Ok(())
    }

    /// The instant of sample `k` [s].
    pub fn sample_time(&self, k: u64) -> f64 {
        self.sample_origin + k as f64 * self.params.sensor_period
    }

    /// The instant of the next sensor sample (a time event in Model Exchange) [s].
    pub fn next_sample_time(&self) -> f64 {
        self.sample_time(self.next_sample)
    }

    fn same_instant(&self, a: f64, b: f64) -> bool {
        (a - b).abs() <= SAMPLE_TIME_TOLERANCE * self.params.sensor_period
    }

    // ----------------------------------------------------------------- Model Exchange

    /// Sets the time (Model Exchange: the importer's solver owns it).
    pub fn set_time(&mut self, t: f64) {
        self.time = t;
    }

    /// Sets the continuous state `[θ, ω, P1, P2]` (Model Exchange).
    pub fn set_state(&mut self, x: State) {
        self.state = x;
    }

    /// `ẋ` at the current state and inputs, with the end stops' regime held (Model Exchange).
    pub fn derivatives(&self) -> State {
        let inputs = Inputs::new(self.pump_speed_cmd, self.payload_force, &self.params);
        rhs_in(self.contact, &self.state, &inputs, &self.params)
    }

    /// The event indicators `[θ − θ_max, θ + θ_max]`: the end stops are met where they change sign.
    pub fn event_indicators(&self) -> [f64; 2] {
        let theta = self.state[THETA];
        [theta - self.params.theta_max, theta + self.params.theta_max]
    }

    /// The event iteration of Model Exchange: the end stops' regime from θ and ω
    /// ([`Contact::after_event`]), and the
    /// sensor samples that are due (every instant up to the current time, so an importer that
    /// stepped past one keeps the noise sequence). Returns `true` when the regime changed.
    pub fn update_discrete_states(&mut self) -> bool {
        let contact = self
            .contact
            .after_event(self.state[THETA], self.state[OMEGA], &self.params);
        let changed = contact != self.contact;
        self.contact = contact;
        while self.next_sample_time() <= self.time || self.same_instant(self.next_sample_time(), self.time) {
            self.measured = self.sensors.sample(&self.state, &self.params);
            self.next_sample += 1;
        }
        changed
    }

    /// The end stops' regime.
    pub fn contact(&self) -> Contact {
        self.contact
    }

    /// All outputs; `zeta4` and `load_torque` use the inputs as currently set.
    pub fn outputs(&self) -> PlantOutputs {
        outputs_of(
            self.contact,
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

    /// Sets the time of the current state (the FMU's start time), which is also the instant of
    /// the first sensor sample; the model itself is autonomous.
    pub fn set_start_time(&mut self, t0: f64) {
        self.time = t0;
        self.sample_origin = t0;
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

/// Both chambers must keep a positive volume (the end stops hold θ well inside the stroke).
fn check_volumes(state: &State, t: f64, params: &PlantParams) -> Result<(), String> {
    let (v1, v2) = volumes(state[THETA], params);
    if v1 <= 0.0 || v2 <= 0.0 {
        return Err(format!(
            "at t = {t}: θ = {} rad leaves a non-positive chamber volume (V1 = {v1:e}, V2 = {v2:e} m³); \
             the end stops (k_es) are too soft for the load",
            state[THETA]
        ));
    }
    Ok(())
}

fn outputs_of(
    contact: Contact,
    x: &State,
    m: &Measurements,
    u_cmd: f64,
    force: f64,
    p: &PlantParams,
) -> PlantOutputs {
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
        zeta4: zeta4(contact, x, &inputs, p),
        q_check1: flows.check1,
        q_check2: flows.check2,
        q_relief1: flows.relief1,
        q_relief2: flows.relief2,
    }
}
