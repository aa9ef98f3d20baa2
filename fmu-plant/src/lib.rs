//! EHRA plant model: the electro-hydraulic rotary actuator of SPEC §1 as plain, safe Rust
//! (pump, chambers, check and relief valves, friction, payload, end stops, sensors), its own
//! adaptive solver, its FMI variable table and its [`fmi2::Model`] implementation.
//!
//! In-process use goes through [`Plant`]; the FMU goes through [`PlantFmu`].

#![forbid(unsafe_code)]

pub mod dynamics;
pub mod fmu;
pub mod hydraulics;
pub mod mechanics;
pub mod params;
pub mod plant;
pub mod sensors;
pub mod solver;
pub mod variables;

pub use fmu::PlantFmu;
pub use params::PlantParams;
pub use plant::{Plant, PlantOutputs};
