//! A system ready to run: its SSP structure and each component's FMU, unpacked and loaded once
//! (instances of a run are created from these, so many runs share one unpacked copy).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result};

use crate::fmu::Fmu;
use crate::ssp::{SystemStructure, read_system};

pub struct LoadedSystem {
    pub path: PathBuf,
    pub structure: SystemStructure,
    /// One per component, in component order (components with the same source share one).
    pub fmus: Vec<Arc<Fmu>>,
}

impl LoadedSystem {
    pub fn load(path: &Path) -> Result<Self> {
        let structure = read_system(path)?;
        let mut fmus: Vec<Arc<Fmu>> = Vec::new();
        let mut by_path: Vec<(PathBuf, Arc<Fmu>)> = Vec::new();
        for c in &structure.components {
            let fmu = match by_path.iter().find(|(p, _)| *p == c.fmu_path) {
                Some((_, f)) => f.clone(),
                None => {
                    let f = Fmu::load(&c.fmu_path).with_context(|| {
                        format!(
                            "component \"{}\" of {} (source \"{}\")",
                            c.name,
                            path.display(),
                            c.source
                        )
                    })?;
                    by_path.push((c.fmu_path.clone(), f.clone()));
                    f
                }
            };
            fmus.push(fmu);
        }
        Ok(Self {
            path: path.to_path_buf(),
            structure,
            fmus,
        })
    }

    pub fn index_of(&self, instance: &str) -> Option<usize> {
        self.structure.components.iter().position(|c| c.name == instance)
    }

    pub fn instance_names(&self) -> Vec<&str> {
        self.structure
            .components
            .iter()
            .map(|c| c.name.as_str())
            .collect()
    }
}
