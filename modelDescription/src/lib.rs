//! The FMI 2.0 variable model: one table per FMU is the single source of truth for
//! value references, names, causality, variability, start values, units and
//! descriptions. The `modelDescription.xml` is rendered from it and the GUID is a hash of it.

mod variable;

pub use variable::*;
