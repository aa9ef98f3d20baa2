//! The Model Exchange functions of an instance (FMI 3.0 §3) and the partial derivatives
//! (`fmi3GetDirectionalDerivative`, `fmi3GetAdjointDerivative`, both interfaces), in safe Rust:
//! the interface check, the state table, the lengths against the table, non-finite time and
//! states, then one call of [`ContinuousModel`] or [`Jacobian`].

use fmi3_sys::*;
use model_description::{BaseType, Causality, VarType};

use crate::instance::Instance;
use crate::state::{Interface, State, StateMask, allowed};
use crate::{ContinuousModel, Jacobian, Log, Model, ModelResult};

/// What `fmi3UpdateDiscreteStates` reports besides its status.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateReport {
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
}

#[derive(Clone, Copy)]
enum Counted {
    States,
    EventIndicators,
}

impl<M: Model> Instance<M> {
    fn enter_me(
        &mut self,
        function: &str,
        mask: StateMask,
        n: Option<(usize, Counted)>,
    ) -> Result<(), fmi3Status> {
        self.require(function, Interface::ModelExchange)?;
        self.enter(function, mask)?;
        if let Some((given, counted)) = n {
            let (expected, what, arg) = match counted {
                Counted::States => (self.nx, "continuous states", "nContinuousStates"),
                Counted::EventIndicators => (self.nz, "event indicators", "nEventIndicators"),
            };
            if given != expected {
                let m = format!("{function}: {arg} = {given}, this FMU has {expected} {what}");
                return Err(self.fail(fmi3Error, &m));
            }
        }
        Ok(())
    }

    fn finish_me(&mut self, function: &str, result: ModelResult) -> fmi3Status {
        match result {
            Ok(()) => fmi3OK,
            Err(e) => self.model_failure(function, e),
        }
    }

    /// `fmi3GetNumberOfContinuousStates` (both interfaces may ask; Co-Simulation has the same
    /// states inside).
    pub fn get_number_of_continuous_states(&mut self, n: &mut usize) -> fmi3Status {
        if let Err(s) = self.enter("fmi3GetNumberOfContinuousStates", allowed::GET_NUMBER_OF) {
            return s;
        }
        *n = self.nx;
        fmi3OK
    }

    pub fn get_number_of_event_indicators(&mut self, n: &mut usize) -> fmi3Status {
        if let Err(s) = self.enter("fmi3GetNumberOfEventIndicators", allowed::GET_NUMBER_OF) {
            return s;
        }
        *n = self.nz;
        fmi3OK
    }

    /// `fmi3UpdateDiscreteStates` on an instance whose model has no discrete-state iteration
    /// (a Co-Simulation-only binary): the state check (never Event Mode), then refused.
    pub fn update_discrete_states_unsupported(&mut self) -> fmi3Status {
        self.unsupported(
            "fmi3UpdateDiscreteStates",
            None,
            allowed::UPDATE_DISCRETE_STATES,
            "no Event Mode",
        )
    }
}

impl<M: ContinuousModel> Instance<M> {
    pub fn set_time(&mut self, time: f64) -> fmi3Status {
        const F: &str = "fmi3SetTime";
        if let Err(s) = self.enter_me(F, allowed::SET_TIME, None) {
            return s;
        }
        if !time.is_finite() {
            return self.fail(fmi3Error, &format!("{F}: time {time} is not finite"));
        }
        let result = self.model.set_time(time);
        if result.is_ok() {
            self.time = time;
        }
        self.finish_me(F, result)
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> fmi3Status {
        const F: &str = "fmi3SetContinuousStates";
        if let Err(s) = self.enter_me(
            F,
            allowed::SET_CONTINUOUS_STATES,
            Some((x.len(), Counted::States)),
        ) {
            return s;
        }
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let name = state_variable::<M>(i).map_or("?", |v| v.name);
            return self.fail(
                fmi3Error,
                &format!("{F}: continuousStates[{i}] ({name}) = {v} is not finite"),
            );
        }
        let result = self.model.set_continuous_states(x);
        self.finish_me(F, result)
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> fmi3Status {
        const F: &str = "fmi3GetContinuousStates";
        if let Err(s) = self.enter_me(
            F,
            allowed::GET_CONTINUOUS_STATES,
            Some((x.len(), Counted::States)),
        ) {
            return s;
        }
        let result = self.model.continuous_states(x);
        self.finish_me(F, result)
    }

    /// `fmi3GetContinuousStateDerivatives`: a non-finite derivative is `fmi3Discard`, naming it.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> fmi3Status {
        const F: &str = "fmi3GetContinuousStateDerivatives";
        if let Err(s) = self.enter_me(F, allowed::GET_DERIVATIVES, Some((dx.len(), Counted::States))) {
            return s;
        }
        if let Err(e) = self.model.derivatives(dx) {
            return self.model_failure(F, e);
        }
        if let Some((i, v)) = dx.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let name = derivative_variable::<M>(i).map_or("?", |v| v.name);
            let m = format!("{F}: derivative {i} ({name}) is {v} at t = {}", self.time);
            return self.fail(fmi3Discard, &m);
        }
        fmi3OK
    }

    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> fmi3Status {
        const F: &str = "fmi3GetEventIndicators";
        if let Err(s) = self.enter_me(
            F,
            allowed::GET_EVENT_INDICATORS,
            Some((z.len(), Counted::EventIndicators)),
        ) {
            return s;
        }
        let result = if z.is_empty() {
            Ok(())
        } else {
            self.model.event_indicators(z)
        };
        self.finish_me(F, result)
    }

    pub fn get_nominals_of_continuous_states(&mut self, nominals: &mut [f64]) -> fmi3Status {
        const F: &str = "fmi3GetNominalsOfContinuousStates";
        if let Err(s) = self.enter_me(F, allowed::GET_NOMINALS, Some((nominals.len(), Counted::States))) {
            return s;
        }
        let result = self.model.nominals_of_continuous_states(nominals);
        self.finish_me(F, result)
    }

    /// `fmi3EnterEventMode` (Model Exchange: from Continuous-Time Mode).
    pub fn enter_event_mode(&mut self) -> fmi3Status {
        const F: &str = "fmi3EnterEventMode";
        if self.interface == Interface::CoSimulation {
            return self.enter_event_mode_co_simulation();
        }
        if let Err(s) = self.enter_me(F, allowed::ENTER_EVENT_MODE, None) {
            return s;
        }
        match self.model.enter_event_mode() {
            Ok(()) => {
                self.state = State::EventMode;
                fmi3OK
            }
            Err(e) => self.model_failure(F, e),
        }
    }

    /// `fmi3UpdateDiscreteStates` from [`ContinuousModel::update_discrete_states`].
    pub fn update_discrete_states(&mut self, report: &mut UpdateReport) -> fmi3Status {
        const F: &str = "fmi3UpdateDiscreteStates";
        *report = UpdateReport::default();
        if self.interface == Interface::CoSimulation {
            return self.update_discrete_states_unsupported();
        }
        if let Err(s) = self.enter_me(F, allowed::UPDATE_DISCRETE_STATES, None) {
            return s;
        }
        let mut log = Log::default();
        let result = self.model.update_discrete_states(&mut log);
        let status = self.flush(log);
        let update = match result {
            Ok(update) => update,
            Err(e) => return self.model_failure(F, e),
        };
        if let Some(t) = update.next_event_time
            && !(t.is_finite() && t >= self.time)
        {
            let m = format!(
                "{F}: the model's next time event t = {t} is not a finite time at or after t = {}",
                self.time
            );
            return self.fail(fmi3Error, &m);
        }
        *report = UpdateReport {
            discrete_states_need_update: update.needs_update,
            terminate_simulation: update.terminate,
            nominals_changed: update.nominals_changed,
            values_changed: update.states_changed,
            next_event_time: update.next_event_time,
        };
        if update.terminate {
            self.terminated = true;
            self.logger.log(
                fmi3OK,
                "logEvents",
                &format!("{F}: the model ends the simulation at t = {}", self.time),
            );
        }
        status
    }

    pub fn enter_continuous_time_mode(&mut self) -> fmi3Status {
        const F: &str = "fmi3EnterContinuousTimeMode";
        if let Err(s) = self.enter_me(F, allowed::ENTER_CONTINUOUS_TIME_MODE, None) {
            return s;
        }
        self.state = State::ContinuousTimeMode;
        fmi3OK
    }

    pub fn completed_integrator_step(
        &mut self,
        enter_event_mode: &mut bool,
        terminate: &mut bool,
    ) -> fmi3Status {
        const F: &str = "fmi3CompletedIntegratorStep";
        if let Err(s) = self.enter_me(F, allowed::COMPLETED_INTEGRATOR_STEP, None) {
            return s;
        }
        match self.model.completed_integrator_step() {
            Ok(step_event) => {
                *enter_event_mode = step_event;
                *terminate = false;
                fmi3OK
            }
            Err(e) => self.model_failure(F, e),
        }
    }
}

/// The `i`-th state derivative of the table.
fn derivative_variable<M: Model>(i: usize) -> Option<&'static model_description::ScalarVariable> {
    M::info()
        .variables
        .iter()
        .filter(|v| v.derivative_of.is_some())
        .nth(i)
}

/// The `i`-th continuous state: the variable the `i`-th derivative names.
fn state_variable<M: Model>(i: usize) -> Option<&'static model_description::ScalarVariable> {
    let state = derivative_variable::<M>(i)?.derivative_of?;
    M::info().variable(state, BaseType::Real)
}

fn is_state<M: Model>(vr: u32) -> bool {
    M::info().variables.iter().any(|d| d.derivative_of == Some(vr))
}

/// Forward or reverse mode.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    Directional,
    Adjoint,
}

impl<M: Jacobian> Instance<M> {
    /// `fmi3GetDirectionalDerivative`: `sensitivity = J · seed`, `nSeed = nKnowns`,
    /// `nSensitivity = nUnknowns`.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> fmi3Status {
        self.partial(
            "fmi3GetDirectionalDerivative",
            Mode::Directional,
            unknowns,
            knowns,
            seed,
            sensitivity,
        )
    }

    /// `fmi3GetAdjointDerivative`: `sensitivity = seedᵀ · J`, `nSeed = nUnknowns`,
    /// `nSensitivity = nKnowns`.
    pub fn get_adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> fmi3Status {
        self.partial(
            "fmi3GetAdjointDerivative",
            Mode::Adjoint,
            unknowns,
            knowns,
            seed,
            sensitivity,
        )
    }

    fn partial(
        &mut self,
        function: &str,
        mode: Mode,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> fmi3Status {
        if let Err(s) = self.enter(function, allowed::PARTIAL_DERIVATIVE) {
            return s;
        }
        if !M::info().capabilities.provides_directional_derivative {
            return self.fail(
                fmi3Error,
                &format!("{function}: not supported by this FMU (providesDirectionalDerivatives=false)"),
            );
        }
        let (seed_of, sens_of, seed_arg, sens_arg) = match mode {
            Mode::Directional => (knowns.len(), unknowns.len(), "nKnowns", "nUnknowns"),
            Mode::Adjoint => (unknowns.len(), knowns.len(), "nUnknowns", "nKnowns"),
        };
        if seed.len() != seed_of || sensitivity.len() != sens_of {
            let m = format!(
                "{function}: nSeed = {} must equal {seed_arg} = {seed_of} and nSensitivity = {} must equal \
                 {sens_arg} = {sens_of}",
                seed.len(),
                sensitivity.len()
            );
            return self.fail(fmi3Error, &m);
        }
        let is_real = |t: &VarType| matches!(t, VarType::Real { .. });
        for &vr in unknowns {
            let var = match self.variable(function, vr, BaseType::Real, "Float64", is_real) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if var.causality != Causality::Output && var.derivative_of.is_none() {
                let m = format!(
                    "{function}: unknown '{}' (vr {vr}) is neither an output nor a state derivative",
                    var.name
                );
                return self.fail(fmi3Error, &m);
            }
        }
        for &vr in knowns {
            let var = match self.variable(function, vr, BaseType::Real, "Float64", is_real) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if var.causality != Causality::Input && !is_state::<M>(vr) {
                let m = format!(
                    "{function}: known '{}' (vr {vr}) is neither an input nor a continuous state",
                    var.name
                );
                return self.fail(fmi3Error, &m);
            }
        }
        if let Some((i, v)) = seed.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return self.fail(fmi3Error, &format!("{function}: seed[{i}] = {v} is not finite"));
        }
        if unknowns.is_empty() || knowns.is_empty() {
            sensitivity.fill(0.0);
            return fmi3OK;
        }
        let result = match mode {
            Mode::Directional => self
                .model
                .directional_derivative(unknowns, knowns, seed, sensitivity),
            Mode::Adjoint => self.model.adjoint_derivative(unknowns, knowns, seed, sensitivity),
        };
        match result {
            Ok(()) => fmi3OK,
            Err(e) => self.model_failure(function, e),
        }
    }
}
