//! A system ready to run: its SSP structure and each component's FMU, unpacked and loaded once
//! (instances of a run are created from these, so many runs share one unpacked copy).
//!
//! Two stages, so that bad input never runs FMU code: [`LoadedSystem::open`] reads the system
//! file and each FMU's `modelDescription.xml` (unpacking the archives, no `dlopen`); the caller
//! then checks the scenario against that ([`crate::plan::build_plan`]); only then
//! [`LoadedSystem::load_libraries`] loads the binaries. [`LoadedSystem::load`] does both at once.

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
    /// Read the system and every component's model description; load no binary.
    pub fn open(path: &Path) -> Result<Self> {
        let structure = read_system(path)?;
        let mut fmus: Vec<Arc<Fmu>> = Vec::new();
        let mut by_path: Vec<(PathBuf, Arc<Fmu>)> = Vec::new();
        for c in &structure.components {
            let fmu = match by_path.iter().find(|(p, _)| *p == c.fmu_path) {
                Some((_, f)) => f.clone(),
                None => {
                    let f = Fmu::open(&c.fmu_path).with_context(|| component_context(path, c))?;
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

    /// Load every component's shared library (each distinct FMU once).
    pub fn load_libraries(&self) -> Result<()> {
        for (c, f) in self.structure.components.iter().zip(&self.fmus) {
            f.load_library()
                .with_context(|| component_context(&self.path, c))?;
        }
        Ok(())
    }

    /// [`LoadedSystem::open`] and [`LoadedSystem::load_libraries`].
    pub fn load(path: &Path) -> Result<Self> {
        let me = Self::open(path)?;
        me.load_libraries()?;
        Ok(me)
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

fn component_context(system: &Path, c: &crate::ssp::Component) -> String {
    format!(
        "component \"{}\" of {} (source \"{}\")",
        c.name,
        system.display(),
        c.source
    )
}
