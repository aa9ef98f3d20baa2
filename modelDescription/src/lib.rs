//! The FMI 2.0 variable model: one table per FMU is the single source of truth for
//! value references, names, causality, variability, start values, units and
//! descriptions. The `modelDescription.xml` is rendered from it; the GUID is a hash of that XML
//! (its own attribute left out).
//!
//! ```
//! use model_description::*;
//! static VARS: [ScalarVariable; 2] = [
//!     ScalarVariable::real("u", 1).input().start(0.0).unit("rad/s"),
//!     ScalarVariable::real("y", 2).output().unit("rad").depends_on(&[]),
//! ];
//! let info = ModelInfo {
//!     model_name: "demo",
//!     model_identifier: "demo",
//!     description: "",
//!     author: "",
//!     version: "1",
//!     generation_tool: "doc test",
//!     variables: &VARS,
//!     enumeration_types: &[],
//!     real_types: &[],
//!     log_categories: STANDARD_LOG_CATEGORIES,
//!     default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 20.0, tolerance: None, step_size: 0.01 },
//!     capabilities: ModelCapabilities::DEFAULT,
//!     model_exchange: None,
//! };
//! validate(&info).unwrap();
//! let xml = render(&info).unwrap();
//! assert!(xml.contains(&guid(&info)));
//! ```

pub mod checks;
mod float;
mod guid;
pub(crate) mod render;
mod render_fmi3;
mod rules;
pub mod units;
mod validate;
mod variable;

#[cfg(test)]
mod test_model;

pub use checks::value_error;
pub use float::xs_double;
pub use guid::guid;
pub use render::{RenderError, render};
pub use render_fmi3::{fmi3_time_value_reference, render_fmi3};
pub use validate::validate;
pub use variable::*;

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
