//! SSP 1.0 system structures: reading `.ssd`/`.ssp`/`.ssv` and writing the paper's closed loop.

pub mod model;
pub mod reader;
pub mod writer;

pub use model::{Component, Connection, Connector, SsdExperiment, SystemStructure};
pub use reader::{read_ssv, read_system};
pub use writer::write_closed_loop_ssp;
