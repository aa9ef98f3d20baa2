//! EHRA plant model: the electro-hydraulic rotary actuator of SPEC §1 as plain, safe Rust
//! (pump, chambers, check and relief valves, friction, payload, end stops, sensors), its own
//! adaptive solver, its FMI variable table and its [`fmi_model::Model`] implementation.
//!
//! In-process use goes through [`Plant`]; the FMU goes through [`PlantFmu`].
//!
//! ```
//! use ehra_plant_model::{Plant, PlantParams};
//!
//! let mut plant = Plant::new(PlantParams::default(), 50.0)?; // static equilibrium, t = 0
//! let ts = 0.01;
//! for k in 0..100 {
//!     let t = f64::from(k) * ts;
//!     let y = plant.outputs();
//!     plant.set_pump_speed_cmd(500.0 * (0.5 - y.theta_meas)); // saturated at ±u_max inside
//!     plant.step(t, ts)?;
//! }
//! assert!((plant.outputs().theta - 0.5).abs() < 0.05);
//! let snapshot = plant.clone(); // continues bit for bit, noise included
//! assert_eq!(snapshot.state(), plant.state());
//! # Ok::<(), String>(())
//! ```

#![forbid(unsafe_code)]

pub mod dynamics;
pub mod fmu;
pub mod hydraulics;
pub mod jacobian;
pub mod mechanics;
pub mod params;
pub mod plant;
pub mod sensors;
pub mod solver;
pub mod variables;

pub use fmu::PlantFmu;
pub use params::PlantParams;
pub use plant::{Plant, PlantOutputs};

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
