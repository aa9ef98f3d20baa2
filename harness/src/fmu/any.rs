//! [`AnyInstance`]: a slave of either FMI version, picked from the FMU's description, so that the
//! master's loops (`harness run`, `simulate`, `paper`, the sweep) take FMI 2.0 and FMI 3.0 FMUs
//! alike, and mixed systems. It only forwards each call to [`Instance`] or [`Instance3`], whose
//! call points check them.

use std::sync::Arc;

use anyhow::Result;

use super::instance::{FmuState, Instance};
use super::instance3::{Fmu3State, Instance3};
use super::loaded::Fmu;
use super::model_description::{FmiVersion, ModelDescription, Value, VarType};
use super::slave::{Failure, FmiCallError, Slave, StepOutcome};

/// An instance of an FMI 2.0 or FMI 3.0 Co-Simulation FMU.
pub enum AnyInstance {
    V2(Instance),
    V3(Instance3),
}

/// A recorded FMU state of an [`AnyInstance`] (none recorded yet: [`AnyState::None`]).
#[derive(Default)]
pub enum AnyState {
    #[default]
    None,
    V2(FmuState),
    V3(Fmu3State),
}

impl AnyInstance {
    /// Instantiate `fmu` in Co-Simulation with the API of the version its description declares.
    pub fn new(fmu: Arc<Fmu>, name: &str, logging_on: bool) -> Result<Self> {
        Ok(match fmu.fmi_version() {
            FmiVersion::V2 => Self::V2(Instance::new(fmu, name, logging_on)?),
            FmiVersion::V3 => Self::V3(Instance3::new(fmu, name, logging_on)?),
        })
    }

    #[cold]
    fn foreign_state(&self, function: &'static str) -> FmiCallError {
        FmiCallError {
            function,
            failure: Failure::Refused(
                "the FMU state was recorded by an instance of another FMI version".into(),
            ),
            ..self.discard_error()
        }
    }
}

macro_rules! forward {
    ($self:ident, $s:ident => $e:expr) => {
        match $self {
            AnyInstance::V2($s) => $e,
            AnyInstance::V3($s) => $e,
        }
    };
}

impl Slave for AnyInstance {
    type State = AnyState;

    fn name(&self) -> &str {
        forward!(self, s => s.name())
    }
    fn model_description(&self) -> &ModelDescription {
        forward!(self, s => s.model_description())
    }
    fn time(&self) -> f64 {
        forward!(self, s => s.time())
    }
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmiCallError> {
        forward!(self, s => s.setup_experiment(tolerance, start, stop))
    }
    fn enter_initialization_mode(&mut self) -> Result<(), FmiCallError> {
        forward!(self, s => s.enter_initialization_mode())
    }
    fn exit_initialization_mode(&mut self) -> Result<(), FmiCallError> {
        forward!(self, s => s.exit_initialization_mode())
    }
    #[inline]
    fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmiCallError> {
        forward!(self, s => s.get_reals(vrs, out))
    }
    #[inline]
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiCallError> {
        forward!(self, s => s.set_reals(vrs, values))
    }
    fn get_integers(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmiCallError> {
        forward!(self, s => s.get_integers(vrs, out))
    }
    fn set_integers(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiCallError> {
        forward!(self, s => s.set_integers(vrs, values))
    }
    fn get_booleans(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), FmiCallError> {
        forward!(self, s => s.get_booleans(vrs, out))
    }
    fn set_booleans(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmiCallError> {
        forward!(self, s => s.set_booleans(vrs, values))
    }
    fn get_strings(&mut self, vrs: &[u32], out: &mut [String]) -> Result<(), FmiCallError> {
        forward!(self, s => s.get_strings(vrs, out))
    }
    fn set_strings(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmiCallError> {
        forward!(self, s => s.set_strings(vrs, values))
    }
    fn get_values(&mut self, ty: VarType, vrs: &[u32], out: &mut Vec<Value>) -> Result<(), FmiCallError> {
        forward!(self, s => s.get_values(ty, vrs, out))
    }
    fn set_value(&mut self, ty: VarType, vr: u32, value: &Value) -> Result<(), FmiCallError> {
        forward!(self, s => s.set_value(ty, vr, value))
    }
    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome, FmiCallError> {
        forward!(self, s => s.do_step(t, h))
    }
    fn cancel_step(&mut self) -> Result<(), FmiCallError> {
        forward!(self, s => s.cancel_step())
    }
    fn discard_error(&self) -> FmiCallError {
        forward!(self, s => s.discard_error())
    }
    fn get_state(&mut self, state: &mut AnyState) -> Result<(), FmiCallError> {
        match (self, state) {
            (AnyInstance::V2(s), AnyState::V2(st)) => s.get_state(st),
            (AnyInstance::V3(s), AnyState::V3(st)) => s.get_state(st),
            (AnyInstance::V2(s), st @ AnyState::None) => {
                let mut new = FmuState::default();
                s.get_state(&mut new)?;
                *st = AnyState::V2(new);
                Ok(())
            }
            (AnyInstance::V3(s), st @ AnyState::None) => {
                let mut new = Fmu3State::default();
                s.get_state(&mut new)?;
                *st = AnyState::V3(new);
                Ok(())
            }
            (me, _) => Err(me.foreign_state("get FMU state")),
        }
    }
    fn set_state(&mut self, state: &AnyState, time: f64) -> Result<(), FmiCallError> {
        match (self, state) {
            (AnyInstance::V2(s), AnyState::V2(st)) => s.set_state(st, time),
            (AnyInstance::V3(s), AnyState::V3(st)) => s.set_state(st, time),
            (me, _) => Err(me.foreign_state("set FMU state")),
        }
    }
    fn free_state(&mut self, state: AnyState) -> Result<(), FmiCallError> {
        match (self, state) {
            (_, AnyState::None) => Ok(()),
            (AnyInstance::V2(s), AnyState::V2(st)) => s.free_state(st),
            (AnyInstance::V3(s), AnyState::V3(st)) => s.free_state(st),
            (me, _) => Err(me.foreign_state("free FMU state")),
        }
    }
    fn serialize_state(&mut self, state: &AnyState) -> Result<Vec<u8>, FmiCallError> {
        match (self, state) {
            (AnyInstance::V2(s), AnyState::V2(st)) => s.serialize_state(st),
            (AnyInstance::V3(s), AnyState::V3(st)) => s.serialize_state(st),
            (me, _) => Err(me.foreign_state("serialize FMU state")),
        }
    }
    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<AnyState, FmiCallError> {
        match self {
            AnyInstance::V2(s) => s.deserialize_state(bytes).map(AnyState::V2),
            AnyInstance::V3(s) => s.deserialize_state(bytes).map(AnyState::V3),
        }
    }
    fn terminate(&mut self) -> Result<(), FmiCallError> {
        forward!(self, s => s.terminate())
    }
    fn reset(&mut self) -> Result<(), FmiCallError> {
        forward!(self, s => s.reset())
    }
}
