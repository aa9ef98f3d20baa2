//! Loading FMI 2.0 Co-Simulation FMUs through their C ABI.

pub mod archive;
pub mod instance;
pub mod library;
pub mod logger;
pub mod model_description;

pub use instance::{FmiCallError, Fmu, Instance};
pub use model_description::{Causality, ModelDescription, ScalarVariable, Value, VarType, Variability};
