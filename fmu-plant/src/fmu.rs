//! [`PlantFmu`]: the plant behind the version-neutral [`Model`] trait (`fmi-model`).
//!
//! Parameters are stored as set and validated together at `exit_initialization`, so a bad value
//! is reported there with its name and value (`fmi2Error`). What the variable table decides is
//! checked by the adapter before the model sees a call: a non-finite input, a parameter set after
//! initialisation, a value outside its declared min/max. Finite but absurd values are accepted:
//! `pump_speed_cmd` is saturated at ±u_max by the motor limit, and an extreme `payload_force`
//! either drives the actuator into an end stop or makes the solver give up, in which case the
//! step returns `fmi2Discard` with the reason. Outputs are computed on demand from the state and
//! the inputs as currently set, so `zeta4` and `load_torque` reflect inputs set since the last
//! step, and reading twice gives the same values. Before initialisation, outputs are those of
//! the start-value state (static equilibrium, noise-free quantised measurements). A master reads
//! the outputs one value reference at a time, so the computed set is cached until the next set,
//! step or initialisation (derived data, not serialised): reading all thirteen costs one
//! evaluation of ζ4 and the valve flows, not thirteen.

use std::borrow::Cow;
use std::cell::{Cell, OnceCell};

use fmi_model::{
    ContinuousModel, DiscreteStatesUpdate, Jacobian, Log, Model, ModelError, ModelResult, StepOutcome,
};
use model_description::ModelInfo;
use serde::{Deserialize, Serialize};

use crate::dynamics::State;
use crate::jacobian::{self, KNOWN_PAYLOAD_FORCE, KNOWN_PUMP_SPEED_CMD, KNOWNS, Partials, Row};
use crate::params::PlantParams;
use crate::plant::{Plant, PlantOutputs};
use crate::variables::{INFO, vr};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlantFmu {
    // The fields the variable table binds to (`crate::variables`).
    pub(crate) params: PlantParams,
    pub(crate) pump_speed_cmd: f64,
    pub(crate) payload_force: f64,
    start_time: f64,
    /// `None` until `exit_initialization` succeeds.
    plant: Option<Plant>,
    /// The outputs for the current state and inputs; emptied by every `&mut self` call.
    #[serde(skip)]
    cache: Cell<Option<PlantOutputs>>,
    /// The Jacobian for the current state and inputs, emptied likewise: an importer asks for it
    /// one seed (one `fmi2GetDirectionalDerivative`) at a time, at one point.
    #[serde(skip)]
    jacobian: OnceCell<Partials>,
}

// The Jacobian's rows and columns by value reference stay here, beside `crate::jacobian`: they are
// not bindings of a variable to a field (a state's row is a unit row, a sampled output's a zero
// row), so the table's `get`/`set` bindings do not describe them.

/// The column of the Jacobian of a known's value reference (a state or an input).
fn known_column(vr: u32) -> Option<usize> {
    Some(match vr {
        vr::THETA => jacobian::KNOWN_THETA,
        vr::OMEGA => jacobian::KNOWN_OMEGA,
        vr::P1 => jacobian::KNOWN_P1,
        vr::P2 => jacobian::KNOWN_P2,
        vr::PUMP_SPEED_CMD => KNOWN_PUMP_SPEED_CMD,
        vr::PAYLOAD_FORCE => KNOWN_PAYLOAD_FORCE,
        _ => return None,
    })
}

/// The Jacobian row of an unknown's value reference (a state derivative or an output).
fn unknown_row(j: &Partials, vr: u32) -> Option<Row> {
    let unit = |column: usize| {
        let mut row = [0.0; KNOWNS];
        row[column] = 1.0;
        row
    };
    Some(match vr {
        vr::DER_THETA => j.derivatives[0],
        vr::DER_OMEGA => j.derivatives[1],
        vr::DER_P1 => j.derivatives[2],
        vr::DER_P2 => j.derivatives[3],
        vr::THETA => unit(jacobian::KNOWN_THETA),
        vr::OMEGA => unit(jacobian::KNOWN_OMEGA),
        vr::P1 => unit(jacobian::KNOWN_P1),
        vr::P2 => unit(jacobian::KNOWN_P2),
        // Sampled: constant between samples.
        vr::THETA_MEAS | vr::P1_MEAS | vr::P2_MEAS => [0.0; KNOWNS],
        vr::LOAD_TORQUE => j.load_torque,
        vr::ZETA4 => j.zeta4,
        vr::Q_CHECK1 => j.valve_flows[0],
        vr::Q_CHECK2 => j.valve_flows[1],
        vr::Q_RELIEF1 => j.valve_flows[2],
        vr::Q_RELIEF2 => j.valve_flows[3],
        _ => return None,
    })
}

fn row_of(j: &Partials, vr: u32) -> ModelResult<Row> {
    unknown_row(j, vr).ok_or_else(|| {
        ModelError::error(format!(
            "value reference {vr} is not an output or state derivative of the plant"
        ))
    })
}

fn column_of(vr: u32) -> ModelResult<usize> {
    known_column(vr).ok_or_else(|| {
        ModelError::error(format!(
            "value reference {vr} is not a continuous state or input of the plant"
        ))
    })
}

impl PlantFmu {
    /// The plant once initialised.
    pub fn plant(&self) -> Option<&Plant> {
        self.plant.as_ref()
    }

    pub fn params(&self) -> &PlantParams {
        &self.params
    }

    /// The plant as it stands, or before initialisation the plant the start values would give
    /// (so that derivatives read in Initialization Mode are those of the initial state).
    fn current(&self) -> ModelResult<Cow<'_, Plant>> {
        match &self.plant {
            Some(plant) => Ok(Cow::Borrowed(plant)),
            None => {
                let mut plant =
                    Plant::new(self.params.clone(), self.payload_force).map_err(ModelError::error)?;
                plant.set_pump_speed_cmd(self.pump_speed_cmd);
                plant.set_start_time(self.start_time);
                Ok(Cow::Owned(plant))
            }
        }
    }

    fn plant_mut(&mut self, function: &str) -> ModelResult<&mut Plant> {
        self.invalidate();
        self.plant
            .as_mut()
            .ok_or_else(|| ModelError::error(format!("{function} before initialisation")))
    }

    /// Forgets what was computed from the state and inputs (every `&mut self` call).
    fn invalidate(&mut self) {
        self.cache.set(None);
        self.jacobian = OnceCell::new();
    }

    /// The Jacobian at the current state and inputs.
    fn partials(&self) -> ModelResult<&Partials> {
        if let Some(j) = self.jacobian.get() {
            return Ok(j);
        }
        let of = |plant: &Plant| {
            jacobian::partials(
                plant.contact(),
                &plant.state(),
                plant.pump_speed_cmd(),
                plant.payload_force(),
                plant.params(),
            )
        };
        let j = match &self.plant {
            Some(plant) => of(plant),
            None => of(self.current()?.as_ref()),
        };
        Ok(self.jacobian.get_or_init(|| j))
    }

    /// After a set: the inputs reach the plant, and what was computed from the old values goes.
    fn variables_set(&mut self) {
        self.invalidate();
        if let Some(plant) = &mut self.plant {
            plant.set_pump_speed_cmd(self.pump_speed_cmd);
            plant.set_payload_force(self.payload_force);
        }
    }

    /// The state derivatives at the current time, states and inputs (the `der(…)` variables).
    pub(crate) fn state_derivatives(&self) -> ModelResult<State> {
        Ok(self.current()?.derivatives())
    }

    /// The event indicators at the current state (FMI 3.0's event-indicator variables).
    pub(crate) fn event_indicator_values(&self) -> ModelResult<[f64; 2]> {
        Ok(self.current()?.event_indicators())
    }

    /// The outputs at the current state and inputs (cached).
    pub(crate) fn outputs(&self) -> ModelResult<PlantOutputs> {
        if let Some(out) = self.cache.get() {
            return Ok(out);
        }
        let out = match &self.plant {
            Some(plant) => plant.outputs(),
            None => Plant::start_outputs(&self.params, self.pump_speed_cmd, self.payload_force)
                .map_err(ModelError::error)?,
        };
        self.cache.set(Some(out));
        Ok(out)
    }
}

impl Model for PlantFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new() -> Self {
        Self {
            params: PlantParams::default(),
            pump_speed_cmd: 0.0,
            payload_force: 0.0,
            start_time: 0.0,
            plant: None,
            cache: Cell::new(None),
            jacobian: OnceCell::new(),
        }
    }
    fmi_model::bound_accessors!(after_set = variables_set);

    fn enter_initialization(
        &mut self,
        start_time: f64,
        _stop_time: Option<f64>,
        _tolerance: Option<f64>,
    ) -> ModelResult {
        self.invalidate();
        self.start_time = start_time;
        Ok(())
    }

    fn exit_initialization(&mut self, log: &mut Log) -> ModelResult {
        self.invalidate();
        let mut plant = Plant::new(self.params.clone(), self.payload_force).map_err(ModelError::error)?;
        plant.set_pump_speed_cmd(self.pump_speed_cmd);
        plant.set_start_time(self.start_time);
        let x = plant.state();
        log.event(format!(
            "plant initialised at t = {}: theta = {} rad, p1 = {} Pa, p2 = {} Pa (static equilibrium for \
             payload_force = {} N)",
            self.start_time, x[0], x[2], x[3], self.payload_force
        ));
        self.plant = Some(plant);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &mut Log) -> ModelResult<StepOutcome> {
        self.invalidate();
        let plant = self
            .plant
            .as_mut()
            .ok_or_else(|| ModelError::error("fmi2DoStep before initialisation"))?;
        plant.step(t, h).map_err(ModelError::discard)?;
        Ok(StepOutcome::completed(t + h))
    }
}

/// Model Exchange: the importer's solver integrates `[θ, ω, P1, P2]`; the end stops' regime and
/// the sensor samples are discrete states, changed at events only.
impl ContinuousModel for PlantFmu {
    fn set_time(&mut self, time: f64) -> ModelResult {
        self.plant_mut("fmi2SetTime")?.set_time(time);
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> ModelResult {
        let state: State = x.try_into().map_err(|_| {
            ModelError::error(format!("{} continuous states given, the plant has 4", x.len()))
        })?;
        self.plant_mut("fmi2SetContinuousStates")?.set_state(state);
        Ok(())
    }

    fn continuous_states(&self, x: &mut [f64]) -> ModelResult {
        x.copy_from_slice(&self.current()?.state());
        Ok(())
    }

    fn derivatives(&self, dx: &mut [f64]) -> ModelResult {
        match &self.plant {
            // The hot path of an importer's solver: no copy of the plant.
            Some(plant) => dx.copy_from_slice(&plant.derivatives()),
            None => dx.copy_from_slice(&self.current()?.derivatives()),
        }
        Ok(())
    }

    fn nominals_of_continuous_states(&self, nominals: &mut [f64]) -> ModelResult {
        // Angles of order 1 rad (the stroke is ±2.36 rad), speeds of order 1 rad/s, pressures of
        // order 10 MPa (the relief setting).
        nominals.copy_from_slice(&[1.0, 1.0, 1e7, 1e7]);
        Ok(())
    }

    fn event_indicators(&self, z: &mut [f64]) -> ModelResult {
        z.copy_from_slice(&self.current()?.event_indicators());
        Ok(())
    }

    fn update_discrete_states(&mut self, log: &mut Log) -> ModelResult<DiscreteStatesUpdate> {
        let plant = self.plant_mut("fmi2NewDiscreteStates")?;
        let before = plant.contact();
        if plant.update_discrete_states() {
            log.event(format!(
                "t = {}: end stops {:?} -> {:?} at theta = {} rad",
                plant.time(),
                before,
                plant.contact(),
                plant.state()[0]
            ));
        }
        Ok(DiscreteStatesUpdate {
            next_event_time: Some(plant.next_sample_time()),
            ..DiscreteStatesUpdate::default()
        })
    }
}

/// The analytic Jacobian ([`crate::jacobian`]) behind `fmi2GetDirectionalDerivative`.
impl Jacobian for PlantFmu {
    fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> ModelResult {
        let j = self.partials()?;
        for (out, &unknown) in sensitivity.iter_mut().zip(unknowns) {
            let row = row_of(j, unknown)?;
            let mut sum = 0.0;
            for (&known, s) in knowns.iter().zip(seed) {
                sum += row[column_of(known)?] * s;
            }
            *out = sum;
        }
        Ok(())
    }

    fn adjoint_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> ModelResult {
        let j = self.partials()?;
        sensitivity.fill(0.0);
        for (&unknown, s) in unknowns.iter().zip(seed) {
            let row = row_of(j, unknown)?;
            for (out, &known) in sensitivity.iter_mut().zip(knowns) {
                *out += s * row[column_of(known)?];
            }
        }
        Ok(())
    }
}
