//! FMI 2.0 Co-Simulation export shim.
//!
//! A model crate implements the safe [`Model`] trait; a thin `cdylib` crate calls
//! [`export_fmu!`] once, which emits every `fmi2*` symbol of the common and Co-Simulation API
//! as a few-line forwarder into the generic adapter of this crate.

mod model;

pub use model::*;
pub use model_description;
