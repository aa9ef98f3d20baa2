//! The Model Exchange functions of an instance (FMI 3.0 §3) and the partial derivatives
//! (`fmi3GetDirectionalDerivative`, `fmi3GetAdjointDerivative`, both interfaces), in safe Rust:
//! the interface check, the state table, the lengths against the table, non-finite time and
//! states, then one call of [`ContinuousModel`] or [`Jacobian`].

use fmi3_sys::*;

use crate::instance::Instance;
use crate::state::{Interface, allowed};
use crate::{ContinuousModel, Jacobian, Model};

/// What `fmi3UpdateDiscreteStates` reports besides its status.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateReport {
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
}

impl<M: Model> Instance<M> {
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

/// The Model Exchange functions are `fmi_model::instance::Core`'s (the instance dereferences to
/// it), with the FMI 3.0 names and masks of `allowed::MODEL_EXCHANGE`; here only what FMI 3.0
/// adds: the Co-Simulation refusals and the update report.
impl<M: ContinuousModel> Instance<M> {
    /// `fmi3EnterEventMode` (Model Exchange: from Continuous-Time Mode).
    pub fn enter_event_mode(&mut self) -> fmi3Status {
        if self.interface == Interface::CoSimulation {
            return self.enter_event_mode_co_simulation();
        }
        self.core.enter_event_mode()
    }

    /// `fmi3UpdateDiscreteStates` from [`ContinuousModel::update_discrete_states`].
    pub fn update_discrete_states(&mut self, report: &mut UpdateReport) -> fmi3Status {
        *report = UpdateReport::default();
        if self.interface == Interface::CoSimulation {
            return self.update_discrete_states_unsupported();
        }
        let (update, status) = match self.core.update_discrete_states() {
            Ok(done) => done,
            Err(s) => return s,
        };
        *report = UpdateReport {
            discrete_states_need_update: update.needs_update,
            terminate_simulation: update.terminate,
            nominals_changed: update.nominals_changed,
            values_changed: update.states_changed,
            next_event_time: update.next_event_time,
        };
        status
    }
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
        for &vr in unknowns {
            if let Err(s) = self.check_unknown(function, vr) {
                return s;
            }
        }
        for &vr in knowns {
            if let Err(s) = self.check_known(function, vr) {
                return s;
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
