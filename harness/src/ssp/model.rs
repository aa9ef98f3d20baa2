//! The parts of an SSP 1.0 system structure the master uses: a flat system of FMU components,
//! typed connectors, connections by name, parameter bindings and the default experiment.

use std::path::PathBuf;

use crate::fmu::{Value, VarType};

#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    pub name: String,
    /// `input`, `output`, `parameter`, `calculatedParameter`, `inout`.
    pub kind: String,
    /// From `<ssc:Real/>` etc.; `None` when the connector is untyped.
    pub var_type: Option<VarType>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    pub name: String,
    /// The `source` attribute as written.
    pub source: String,
    /// `source` resolved against the directory of the .ssd (or the unpacked .ssp).
    pub fmu_path: PathBuf,
    pub mime_type: String,
    pub implementation: String,
    pub connectors: Vec<Connector>,
    /// Parameter values from every binding, in document order (later ones win).
    pub parameters: Vec<(String, Value)>,
    /// Line of the `<ssd:Component>` element in the .ssd (for messages; 0 if not from a file).
    pub line: u32,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub start_element: String,
    pub start_connector: String,
    pub end_element: String,
    pub end_connector: String,
    /// Line of the `<ssd:Connection>` element in the .ssd (for messages; 0 if not from a file).
    pub line: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SsdExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// From `osp:FixedStepAlgorithm baseStepSize` or `oms:FixedStepMaster stepSize`.
    pub step_size: Option<f64>,
}

#[derive(Debug)]
pub struct SystemStructure {
    /// The .ssd as shown in messages (`x.ssp!/SystemStructure.ssd` inside an archive).
    pub file: PathBuf,
    pub name: String,
    pub system_name: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub default_experiment: SsdExperiment,
    /// For a `.ssp`: the unpacked archive, removed on drop.
    pub(crate) _unpacked: Option<tempfile::TempDir>,
}

impl SystemStructure {
    pub fn component(&self, name: &str) -> Option<&Component> {
        self.components.iter().find(|c| c.name == name)
    }

    /// `file:line` of an element, for messages (just the file when the line is unknown).
    pub fn at(&self, line: u32) -> String {
        if line == 0 {
            self.file.display().to_string()
        } else {
            format!("{}:{line}", self.file.display())
        }
    }
}
