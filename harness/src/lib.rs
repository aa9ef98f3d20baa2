//! `harness`: an FMI 2.0 and FMI 3.0 Co-Simulation master. It loads FMUs through their C ABI (never by linking
//! a model crate), wires them from an SSP 1.0 system description, runs TOML scenarios with a
//! fixed-step algorithm ordered by the FMUs' declared dependencies, and records CSV files.

pub mod algorithm;
pub mod cli;
pub mod external;
pub mod fmu;
pub mod input;
pub mod master;
pub mod parquet_out;
pub mod plan;
pub mod realtime;
pub mod recorder;
pub mod result_csv;
pub mod run;
pub mod scenario;
pub mod simulate;
pub mod ssp;
pub mod system;
pub mod xml;
pub mod zip_writer;

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
