//! Loading FMUs through their C ABI and driving them as co-simulation slaves: [`Slave`] is what
//! the master needs of one, [`Instance`] its FMI 2.0 implementation and [`Instance3`] its FMI 3.0
//! one, each of whose calls goes through one checked call point ([`call`] describes each call
//! once, `call::v3` the FMI 3.0 ones); [`AnyInstance`] is either, by the FMU's `fmiVersion`.

pub mod any;
pub mod archive;
mod call;
mod generic;
pub mod instance;
pub mod instance3;
pub mod loaded;
pub mod logger;
pub mod model_description;
pub mod slave;

pub use any::{AnyInstance, AnyState};
pub use generic::{FmuStateOf, GenericInstance};
pub use instance::{FmuState, Instance};
pub use instance3::{Fmu3State, Instance3};
pub use loaded::Fmu;
pub use model_description::{
    Causality, FmiVersion, ModelDescription, ScalarVariable, Value, VarType, Variability,
};
pub use slave::{Failure, FmiCallError, Slave, Status, StepOutcome};
