//! Test-only FMUs that misbehave on purpose, for the harness's hardening tests (issue 5).
//!
//! - [`FaultFmu`], exported as `libfault_fmu.so` with `fmi2::export_fmu!`: a safe-Rust model with
//!   an output `y` (the time) that, from `t >= fault_time` on, does what `fault_kind` says:
//!   0 nothing, 1 returns `fmi2Error`, 2 returns `fmi2Discard`, 3 panics inside the model code
//!   (the shim turns that into `fmi2Error` and a "panic" message), 4 logs a warning and returns
//!   an error whose texts contain `%n`, `%s`, `%d` (they must reach the master literally).
//! - [`PERCENT_N_FMU_SO`]: a minimal FMU written in C against the raw ABI (`c/percent_n_fmu.c`,
//!   compiled by `build.rs`) that calls the master's logger with `"%n"` *as the format* and no
//!   argument; its modelDescription is [`PERCENT_N_MODEL_DESCRIPTION`].
//!
//! The tests package them into `.fmu` archives themselves (see `harness/tests/hardening_faults.rs`).

use fmi_model::{Log, Model, ModelError, ModelResult, StepOutcome};
use model_description::{
    DefaultExperiment, ModelCapabilities, ModelInfo, STANDARD_LOG_CATEGORIES, ScalarVariable as V,
};
use serde::{Deserialize, Serialize};

/// Value references.
pub mod vr {
    pub const FAULT_KIND: u32 = 1;
    pub const FAULT_TIME: u32 = 2;
    pub const Y: u32 = 3;
}

/// What the FMU does from `fault_time` on.
pub mod kind {
    pub const NONE: i32 = 0;
    pub const ERROR: i32 = 1;
    pub const DISCARD: i32 = 2;
    pub const PANIC: i32 = 3;
    pub const PERCENT_MESSAGE: i32 = 4;
}

static VARIABLES: &[V] = &[
    V::integer("fault_kind", vr::FAULT_KIND)
        .parameter()
        .start_int(0)
        .range_int(0, 4)
        .describe("0 none, 1 fmi2Error, 2 fmi2Discard, 3 panic, 4 messages with %n %s %d"),
    V::real("fault_time", vr::FAULT_TIME)
        .parameter()
        .start(0.5)
        .unit("s")
        .describe("the first fmi2DoStep starting at or after this time misbehaves"),
    V::real("y", vr::Y)
        .output()
        .unit("s")
        .depends_on(&[])
        .describe("the current time"),
];

pub static INFO: ModelInfo = ModelInfo {
    model_name: "fault injection test FMU",
    model_identifier: "fault_fmu",
    description: "misbehaves on purpose at fault_time (test only)",
    author: "EHRA FMU toolkit developers",
    version: env!("CARGO_PKG_VERSION"),
    generation_tool: "fault-fmu (Rust, test only)",
    variables: VARIABLES,
    enumeration_types: &[],
    real_types: &[],
    log_categories: STANDARD_LOG_CATEGORIES,
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 1.0,
        tolerance: None,
        step_size: 0.01,
    },
    capabilities: ModelCapabilities::DEFAULT,
    model_exchange: None,
};

/// The faulty model's state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FaultFmu {
    fault_kind: i32,
    fault_time: f64,
    time: f64,
}

/// The warning kind 4 logs: every printf conversion a naive logger would act on.
pub const PERCENT_WARNING: &str = "fault_fmu: a warning with %n, %s, %d and 100% literal";

/// The accessors of one value reference, behind the slice-wise [`Model`] methods.
impl FaultFmu {
    pub fn get_real(&self, vr: u32) -> ModelResult<f64> {
        match vr {
            vr::FAULT_TIME => Ok(self.fault_time),
            vr::Y => Ok(self.time),
            _ => Err(ModelError::error(format!("no Real with value reference {vr}"))),
        }
    }
    pub fn set_real(&mut self, vr: u32, value: f64) -> ModelResult {
        match vr {
            vr::FAULT_TIME if value.is_finite() => {
                self.fault_time = value;
                Ok(())
            }
            vr::FAULT_TIME => Err(ModelError::error(format!("fault_time = {value} is not finite"))),
            _ => Err(ModelError::error(format!("Real {vr} cannot be set"))),
        }
    }
    pub fn get_integer(&self, vr: u32) -> ModelResult<i32> {
        match vr {
            vr::FAULT_KIND => Ok(self.fault_kind),
            _ => Err(ModelError::error(format!("no Integer with value reference {vr}"))),
        }
    }
    pub fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult {
        match vr {
            vr::FAULT_KIND => {
                self.fault_kind = value;
                Ok(())
            }
            _ => Err(ModelError::error(format!("no Integer with value reference {vr}"))),
        }
    }
}

impl Model for FaultFmu {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new() -> Self {
        Self {
            fault_kind: kind::NONE,
            fault_time: 0.5,
            time: 0.0,
        }
    }
    fmi_model::scalar_accessors! {
        Float64 => get_real, set_real;
        Int32 => get_integer, set_integer;
    }

    fn enter_initialization(
        &mut self,
        start_time: f64,
        _stop: Option<f64>,
        _tol: Option<f64>,
    ) -> ModelResult {
        self.time = start_time;
        Ok(())
    }

    fn exit_initialization(&mut self, _log: &mut Log) -> ModelResult {
        if !(kind::NONE..=kind::PERCENT_MESSAGE).contains(&self.fault_kind) {
            return Err(ModelError::error(format!(
                "fault_kind = {} is not one of 0..=4",
                self.fault_kind
            )));
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &mut Log) -> ModelResult<StepOutcome> {
        if t >= self.fault_time - 1e-9 {
            match self.fault_kind {
                kind::ERROR => {
                    return Err(ModelError::error(format!(
                        "fault_fmu: injected fmi2Error at t = {t}"
                    )));
                }
                kind::DISCARD => {
                    return Err(ModelError::discard(format!(
                        "fault_fmu: injected fmi2Discard at t = {t}"
                    )));
                }
                kind::PANIC => panic!("fault_fmu: injected panic at t = {t}"),
                kind::PERCENT_MESSAGE => {
                    log.warning(PERCENT_WARNING);
                    return Err(ModelError::error(format!(
                        "fault_fmu: an error with %n, %s, %d at t = {t}"
                    )));
                }
                _ => {}
            }
        }
        self.time = t + h;
        Ok(StepOutcome::completed(self.time))
    }
}

#[cfg(feature = "fmi2-export")]
fmi2::export_fmu!(crate::FaultFmu);

/// The rendered `modelDescription.xml` of [`FaultFmu`] (with its GUID).
pub fn model_description_xml() -> String {
    model_description::render(&INFO).expect("the fault FMU's table is valid (unit-tested)")
}

/// The shared object compiled from `c/percent_n_fmu.c` by the build script.
pub const PERCENT_N_FMU_SO: &str = concat!(env!("OUT_DIR"), "/percent_n_fmu.so");

/// The modelDescription.xml of the C FMU: one output `y` (vr 1), the GUID its fmi2Instantiate checks.
pub const PERCENT_N_MODEL_DESCRIPTION: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="percent_n_fmu" guid="{7e0b5a3c-percent-n-test-fmu}">
  <CoSimulation modelIdentifier="percent_n_fmu"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1" dependencies=""/></Outputs></ModelStructure>
</fmiModelDescription>
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_valid_and_renders() {
        model_description::validate(&INFO).unwrap();
        let xml = model_description_xml();
        assert!(xml.contains("fault_kind") && xml.contains(&model_description::guid(&INFO)));
    }

    #[test]
    fn each_kind_fires_at_fault_time_only() {
        let mut m = FaultFmu::new();
        m.set_integer(vr::FAULT_KIND, kind::ERROR).unwrap();
        m.exit_initialization(&mut Log::default()).unwrap();
        m.do_step(0.49, 0.01, &mut Log::default()).unwrap();
        assert_eq!(m.get_real(vr::Y).unwrap(), 0.5);
        let e = m.do_step(0.5, 0.01, &mut Log::default()).unwrap_err();
        assert!(e.message.contains("injected fmi2Error at t = 0.5"), "{e}");
        m.set_integer(vr::FAULT_KIND, kind::DISCARD).unwrap();
        let e = m.do_step(0.5, 0.01, &mut Log::default()).unwrap_err();
        assert_eq!(e.severity, fmi_model::Severity::Discard);
        m.set_integer(vr::FAULT_KIND, kind::PERCENT_MESSAGE).unwrap();
        let mut log = Log::default();
        assert!(m.do_step(0.5, 0.01, &mut log).is_err());
        assert!(log.has_warning() && log.entries()[0].message.contains("%n"));
        m.set_integer(vr::FAULT_KIND, 9).unwrap();
        assert!(m.exit_initialization(&mut Log::default()).is_err());
    }

    #[test]
    fn the_c_fmu_was_built() {
        assert!(std::path::Path::new(PERCENT_N_FMU_SO).is_file());
    }
}

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
