//! The EHRA position controllers of SPEC §3 as plain Rust: PID, SMC (model-free
//! differentiator), SMC + EHGO and the proposed HOSMC + EHGO, the extended high-gain observer as
//! a discrete current estimator, the reference generator, and the FMI 2.0 model ([`ControllerFmu`])
//! that the thin `ehra-controller-fmu` crate exports as `ehra_controller.fmu`.
//!
//! In-process use (no FMI):
//! ```
//! use ehra_controller_model::{Controller, ControllerInputs, ControllerParams};
//! let mut c = Controller::new(ControllerParams::default()).unwrap();
//! let inputs = ControllerInputs { theta_meas: 0.0, ..Default::default() };
//! let u0 = c.output(0.0, &inputs).pump_speed_cmd; // read u_k at t_k (as often as you like)
//! let committed = c.advance(0.0, &inputs);       // commit sample k, state ready for t_{k+1}
//! assert_eq!(u0, committed.pump_speed_cmd);
//! ```

#![forbid(unsafe_code)]
// Index loops mirror the matrix formulas (a[i][j]); iterator chains would hide them.
#![allow(clippy::needless_range_loop)]

pub mod char_poly;
mod check;
pub mod controller;
pub mod ehgo;
pub mod fmu;
pub mod laws;
pub mod params;
pub mod reference;
pub mod variables;

pub use controller::{Controller, ControllerInputs, ControllerOutputs};
pub use fmu::ControllerFmu;
pub use laws::hosmc::S2Estimator;
pub use params::{ControllerKind, ControllerParams, GainSet, Timing};
pub use reference::{ReferenceKind, ReferenceParams};

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
