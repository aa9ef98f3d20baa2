//! Scenario files (TOML): which system to run, for how long, with which parameter overrides,
//! time-varying inputs and recorded variables. Every error names the file, the line:column and
//! the key, and is raised before any FMU is instantiated.
//!
//! ```toml
//! description = "S1: sine 0.1 Hz, 50 N payload, simulation gains"
//! figures = ["4", "5", "6", "7", "8"]
//! system = "../target/fmu/ehra_closed_loop.ssp"   # relative to this file
//! start_time = 0.0
//! stop_time = 20.0
//! step = 0.01
//! seed = 1                      # sets the parameter `seed` of every instance that has one
//! parameter_files = [{ instance = "controller", file = "gains/experiment.ssv" }]
//! record = "outputs"            # or a list: ["plant.theta", "controller.pump_speed_cmd"]
//!
//! [parameters.controller]
//! ref_frequency = 0.1
//!
//! [[inputs]]
//! variable = "plant.payload_force"
//! interpolation = "constant"    # or "linear"
//! points = [[0.0, 50.0], [10.0, 100.0]]
//! ```

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use crate::fmu::Value;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default)]
    pub description: String,
    /// The paper figures this scenario reproduces.
    #[serde(default)]
    pub figures: Vec<String>,
    pub system: Spanned<String>,
    pub start_time: Option<Spanned<f64>>,
    pub stop_time: Option<Spanned<f64>>,
    pub step: Option<Spanned<f64>>,
    pub seed: Option<Spanned<i64>>,
    #[serde(default)]
    pub parameter_files: Vec<ParameterFile>,
    /// instance → variable → value.
    #[serde(default)]
    pub parameters: BTreeMap<Spanned<String>, BTreeMap<Spanned<String>, Spanned<toml::Value>>>,
    #[serde(default)]
    pub inputs: Vec<InputSchedule>,
    #[serde(default)]
    pub record: Option<Spanned<Record>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterFile {
    pub instance: Spanned<String>,
    /// An `.ssv` parameter set, relative to the scenario file.
    pub file: Spanned<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// The value of the last point at or before t.
    Constant,
    /// Linear between points, constant outside.
    Linear,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSchedule {
    /// `<instance>.<variable>`, a Real input.
    pub variable: Spanned<String>,
    #[serde(default = "default_interpolation")]
    pub interpolation: Interpolation,
    /// `[time, value]` pairs, times increasing.
    pub points: Spanned<Vec<(f64, f64)>>,
}

fn default_interpolation() -> Interpolation {
    Interpolation::Constant
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Record {
    /// `"outputs"`: every output of every instance.
    All(String),
    Variables(Vec<String>),
}

/// An error located in a scenario file.
#[derive(Debug, Clone)]
pub struct ScenarioError {
    pub file: PathBuf,
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file.display(),
            self.line,
            self.column,
            self.message
        )
    }
}

impl std::error::Error for ScenarioError {}

/// A scenario together with its file and text, so that later checks can point at lines.
#[derive(Debug, Clone)]
pub struct ScenarioFile {
    pub path: PathBuf,
    pub text: String,
    pub scenario: Scenario,
}

/// 1-based line and column of byte offset `pos` in `text`.
pub fn line_col(text: &str, pos: usize) -> (usize, usize) {
    let before = &text[..pos.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(before.len(), |i| before.len() - i - 1) + 1;
    (line, col)
}

impl ScenarioFile {
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("cannot read scenario file {}: {e}", path.display()))?;
        Ok(Self::parse(path, text)?)
    }

    pub fn parse(path: &Path, text: String) -> Result<Self, ScenarioError> {
        let scenario: Scenario = toml::from_str(&text).map_err(|e| {
            let (line, column) = e.span().map_or((0, 0), |s| line_col(&text, s.start));
            ScenarioError {
                file: path.to_path_buf(),
                line,
                column,
                message: e.message().trim().to_string(),
            }
        })?;
        let me = Self {
            path: path.to_path_buf(),
            text,
            scenario,
        };
        me.check_times()?;
        me.check_inputs()?;
        Ok(me)
    }

    /// An error at `span` of this file.
    pub fn error(&self, span: Range<usize>, message: impl Into<String>) -> ScenarioError {
        let (line, column) = line_col(&self.text, span.start);
        ScenarioError {
            file: self.path.clone(),
            line,
            column,
            message: message.into(),
        }
    }

    fn check_times(&self) -> Result<(), ScenarioError> {
        let s = &self.scenario;
        if let Some(h) = &s.step {
            if !(*h.get_ref() > 0.0 && h.get_ref().is_finite()) {
                return Err(self.error(
                    h.span(),
                    format!(
                        "key `step`: the step must be positive and finite, got {}",
                        h.get_ref()
                    ),
                ));
            }
        }
        if let (Some(a), Some(b)) = (&s.start_time, &s.stop_time) {
            if b.get_ref() <= a.get_ref() {
                return Err(self.error(
                    b.span(),
                    format!(
                        "key `stop_time`: stop time {} is not after start time {}",
                        b.get_ref(),
                        a.get_ref()
                    ),
                ));
            }
        }
        if let Some(seed) = &s.seed {
            if i32::try_from(*seed.get_ref()).is_err() {
                return Err(self.error(seed.span(), "key `seed`: must fit in a 32-bit integer"));
            }
        }
        Ok(())
    }

    fn check_inputs(&self) -> Result<(), ScenarioError> {
        for inp in &self.scenario.inputs {
            let pts = inp.points.get_ref();
            if pts.is_empty() {
                return Err(self.error(
                    inp.points.span(),
                    "key `points`: an input schedule needs at least one [time, value] point",
                ));
            }
            if pts.windows(2).any(|w| w[1].0 < w[0].0)
                || pts.iter().any(|p| !p.0.is_finite() || !p.1.is_finite())
            {
                return Err(self.error(
                    inp.points.span(),
                    "key `points`: times must be finite and non-decreasing, values finite",
                ));
            }
            if split_name(inp.variable.get_ref()).is_none() {
                return Err(self.error(
                    inp.variable.span(),
                    "key `variable`: expected `<instance>.<variable>`",
                ));
            }
        }
        Ok(())
    }

    /// The system file, resolved against the scenario's directory.
    pub fn system_path(&self) -> PathBuf {
        self.resolve(self.scenario.system.get_ref())
    }

    pub fn resolve(&self, rel: &str) -> PathBuf {
        let p = Path::new(rel);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.path.parent().unwrap_or(Path::new(".")).join(p)
        }
    }

    /// The scenario's name: the file stem (e.g. `S1`).
    pub fn id(&self) -> String {
        self.path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    }
}

/// `a.b.c` → (`a`, `b.c`): instance names have no dot, variable names may.
pub fn split_name(full: &str) -> Option<(&str, &str)> {
    let (i, v) = full.split_once('.')?;
    if i.is_empty() || v.is_empty() {
        None
    } else {
        Some((i, v))
    }
}

/// A TOML value as an FMI value (integers stay integers; the variable's type decides later).
pub fn toml_to_value(v: &toml::Value) -> Result<Value, String> {
    match v {
        toml::Value::Float(f) => Ok(Value::Real(*f)),
        toml::Value::Integer(i) => i32::try_from(*i)
            .map(Value::Integer)
            .map_err(|_| format!("integer {i} does not fit in an fmi2Integer")),
        toml::Value::Boolean(b) => Ok(Value::Boolean(*b)),
        toml::Value::String(s) => Ok(Value::String(s.clone())),
        other => Err(format!(
            "a {} cannot be a parameter value (use a number, boolean or string)",
            other.type_str()
        )),
    }
}

impl InputSchedule {
    /// The scheduled value at time `t`.
    pub fn value_at(&self, t: f64) -> f64 {
        let pts = self.points.get_ref();
        // Index of the last point with time <= t.
        let k = pts.partition_point(|p| p.0 <= t);
        if k == 0 {
            return pts[0].1;
        }
        let (t0, v0) = pts[k - 1];
        match (self.interpolation, pts.get(k)) {
            (Interpolation::Linear, Some(&(t1, v1))) if t1 > t0 => v0 + (v1 - v0) * (t - t0) / (t1 - t0),
            _ => v0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<ScenarioFile, ScenarioError> {
        ScenarioFile::parse(Path::new("sc.toml"), text.to_string())
    }

    const OK: &str = r#"
description = "test"
figures = ["4"]
system = "sys.ssd"
start_time = 0.0
stop_time = 2.0
step = 0.01
seed = 3
record = ["a.y"]

[parameters.a]
k = 2.5
law = "PI"

[[inputs]]
variable = "a.u"
interpolation = "linear"
points = [[0.0, 0.0], [1.0, 10.0]]
"#;

    #[test]
    fn a_good_file_parses() {
        let s = parse(OK).unwrap();
        assert_eq!(s.scenario.step.as_ref().unwrap().get_ref(), &0.01);
        assert_eq!(
            s.scenario.record.as_ref().unwrap().get_ref(),
            &Record::Variables(vec!["a.y".into()])
        );
        let a = s.scenario.parameters.get("a").unwrap();
        assert_eq!(
            toml_to_value(a.get("k").unwrap().get_ref()).unwrap(),
            Value::Real(2.5)
        );
        assert_eq!(s.system_path(), PathBuf::from("sys.ssd"));
        assert_eq!(s.id(), "sc");
    }

    #[test]
    fn unknown_key_is_rejected_with_line() {
        let e = parse(&OK.replace("seed = 3", "sead = 3")).unwrap_err();
        assert_eq!(e.line, 8, "{e}");
        assert!(e.message.contains("sead"), "{e}");
    }

    #[test]
    fn wrong_type_is_rejected_with_line() {
        let e = parse(&OK.replace("step = 0.01", "step = \"fast\"")).unwrap_err();
        assert_eq!(e.line, 7, "{e}");
        assert!(e.to_string().starts_with("sc.toml:7:"), "{e}");
    }

    #[test]
    fn negative_step_and_stop_before_start() {
        let e = parse(&OK.replace("step = 0.01", "step = -0.01")).unwrap_err();
        assert_eq!(e.line, 7);
        assert!(e.message.contains("positive"), "{e}");
        let e = parse(&OK.replace("stop_time = 2.0", "stop_time = -1.0")).unwrap_err();
        assert_eq!(e.line, 6);
        assert!(e.message.contains("not after start"), "{e}");
    }

    #[test]
    fn schedules_interpolate() {
        let s = parse(OK).unwrap();
        let inp = &s.scenario.inputs[0];
        assert_eq!(inp.value_at(-1.0), 0.0);
        assert_eq!(inp.value_at(0.5), 5.0);
        assert_eq!(inp.value_at(3.0), 10.0);
        let c = parse(&OK.replace("\"linear\"", "\"constant\"")).unwrap();
        let inp = &c.scenario.inputs[0];
        assert_eq!((inp.value_at(0.999), inp.value_at(1.0)), (0.0, 10.0));
        let e = parse(&OK.replace("[[0.0, 0.0], [1.0, 10.0]]", "[[1.0, 0.0], [0.5, 10.0]]")).unwrap_err();
        assert!(e.message.contains("non-decreasing"), "{e}");
    }

    #[test]
    fn line_col_counts_from_one() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }
}
