//! FMI 2.0 export shim: Co-Simulation, and Model Exchange for models that implement
//! [`ContinuousModel`] and [`Jacobian`].
//!
//! Call flow: `extern "C" fn fmi2DoStep` (emitted by [`export_fmu!`] in a thin cdylib crate)
//! → [`ffi::do_step`] (pointer checks, `catch_unwind`) → `Instance::do_step` (state machine,
//! time checks, status folding, logging) → [`Model::do_step`] (the physics, safe Rust).
//! Model Exchange alike: `fmi2GetDerivatives` → [`ffi::get_derivatives`] →
//! `Instance::get_derivatives` (interface, state, `nx`; `model_exchange.rs`) →
//! [`ContinuousModel::derivatives`].
//!
//! All `unsafe` of the export side lives in `ffi.rs`, `logging.rs` and the macro's forwarders.

// The C API's names (fmi2OK, fmi2Error, ...) are used as they are in the standard.
#![allow(non_upper_case_globals)]

#[doc(hidden)]
pub mod export;
pub mod ffi;
pub mod fmu_state;
pub mod instance;
pub mod lifecycle;
pub mod logging;
mod model;
pub mod model_exchange;

pub use fmi2_sys;
pub use model::*;
pub use model_description;
