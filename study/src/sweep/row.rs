//! One row of `runs.csv`: a run's id, law, varied values, status, metrics and message, with the
//! exact text written for it and its parser (for `--resume` and for rows coming back from
//! workers). Floats are written in the shortest round-trip form (ryu), so a row read back and
//! written again is the same bytes, and pandas reads every column as is (`NaN` for missing).

use anyhow::{Result, anyhow, bail, ensure};
use harness::fmu::{Value, VarType};

use super::spec::Study;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunStatus {
    /// Reached the stop time inside the physical range.
    Ok,
    /// Reached the stop time (or stopped) with non-finite values or θ beyond the stops.
    Diverged,
    /// An FMU refused a setting or a step, or the master failed: the metrics are NaN.
    Failed,
}

impl RunStatus {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::Diverged => "diverged",
            Self::Failed => "failed",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        [Self::Ok, Self::Diverged, Self::Failed]
            .into_iter()
            .find(|k| k.as_str() == s)
    }
}

/// The metrics of one run (SPEC §6, window t >= 2 s), NaN when the run failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowMetrics {
    /// RMS of e = θ_ref − θ [rad].
    pub rms_error: f64,
    /// max |e| [rad].
    pub max_error: f64,
    /// Total variation of u per second [rad/s per s].
    pub tv_u: f64,
    /// Share of window samples with |u| at the saturation.
    pub saturation: f64,
    /// Lowest and highest chamber pressure in the window [Pa].
    pub p_min: f64,
    pub p_max: f64,
    /// max |θ| over the whole run [rad].
    pub theta_abs_max: f64,
}

impl RowMetrics {
    pub const NAN: Self = Self {
        rms_error: f64::NAN,
        max_error: f64::NAN,
        tv_u: f64::NAN,
        saturation: f64::NAN,
        p_min: f64::NAN,
        p_max: f64::NAN,
        theta_abs_max: f64::NAN,
    };
    pub const COLUMNS: [&'static str; 7] = [
        "rms_error",
        "max_error",
        "tv_u",
        "saturation",
        "p_min",
        "p_max",
        "theta_abs_max",
    ];

    fn values(&self) -> [f64; 7] {
        [
            self.rms_error,
            self.max_error,
            self.tv_u,
            self.saturation,
            self.p_min,
            self.p_max,
            self.theta_abs_max,
        ]
    }

    fn from_values(v: [f64; 7]) -> Self {
        Self {
            rms_error: v[0],
            max_error: v[1],
            tv_u: v[2],
            saturation: v[3],
            p_min: v[4],
            p_max: v[5],
            theta_abs_max: v[6],
        }
    }
}

/// One run's result.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    pub id: usize,
    /// The law id (`pid`, `smc`, `smc_ehgo`, `hosmc_ehgo`).
    pub law: String,
    pub sample: usize,
    /// The varied values, in [`Study::varied`] order.
    pub values: Vec<Value>,
    pub status: RunStatus,
    pub metrics: RowMetrics,
    /// Why the run failed or diverged; empty when ok.
    pub message: String,
}

/// Leading columns before the varied variables.
const HEAD: [&str; 3] = ["run", "law", "sample"];

impl Study {
    /// The columns of `runs.csv`.
    pub fn header(&self) -> Vec<String> {
        let mut h: Vec<String> = HEAD.iter().map(|s| s.to_string()).collect();
        h.extend(self.varied().iter().map(|v| v.full.clone()));
        h.push("status".into());
        h.extend(RowMetrics::COLUMNS.iter().map(|s| s.to_string()));
        h.push("message".into());
        h
    }

    /// The header line of `runs.csv` (no newline).
    pub fn header_line(&self) -> String {
        self.header()
            .iter()
            .map(|c| quote(c))
            .collect::<Vec<_>>()
            .join(",")
    }
}

/// A CSV field: quoted when it holds a comma, quote or line break (it never holds a line break:
/// those become spaces, so one row is one line).
fn quote(s: &str) -> String {
    let s = s.replace(['\n', '\r'], " ");
    if s.contains([',', '"']) || s.is_empty() {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s
    }
}

fn float(x: f64) -> String {
    ryu::Buffer::new().format(x).to_string()
}

fn value_text(v: &Value) -> String {
    match v {
        Value::Real(x) => float(*x),
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => b.to_string(),
        Value::String(s) => quote(s),
        Value::Float32(x) => float(f64::from(*x)),
        Value::Int(i) => i.to_string(),
        Value::Binary(_) => quote(&v.to_string()),
    }
}

impl RunRow {
    /// The row with every metric NaN, for a run that did not produce any.
    pub fn failed(study: &Study, id: usize, message: String) -> Self {
        let (law, sample, values) = if id < study.run_count() {
            let p = study.point(id);
            (p.law.id.to_string(), p.sample, p.values)
        } else {
            (String::new(), 0, Vec::new())
        };
        Self {
            id,
            law,
            sample,
            values,
            status: RunStatus::Failed,
            metrics: RowMetrics::NAN,
            message,
        }
    }

    /// Exactly the line written to `runs.csv` for this run (no newline).
    pub fn csv_line(&self) -> String {
        let mut f: Vec<String> = vec![self.id.to_string(), self.law.clone(), self.sample.to_string()];
        f.extend(self.values.iter().map(value_text));
        f.push(self.status.as_str().into());
        f.extend(self.metrics.values().iter().map(|x| float(*x)));
        f.push(quote(&self.message));
        f.join(",")
    }

    /// Parse a line of `runs.csv` written for `study`; refuses a line whose law, sample or values
    /// are not those of its run id in this study (a file from another study or another version
    /// of it).
    pub fn parse_csv_line(study: &Study, line: &str) -> Result<RunRow> {
        let line = line.trim_end_matches(['\n', '\r']);
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(line.as_bytes());
        let rec = rdr
            .records()
            .next()
            .ok_or_else(|| anyhow!("empty line"))?
            .map_err(|e| anyhow!("not a CSV line: {e}"))?;
        let n = study.header().len();
        ensure!(rec.len() == n, "{} fields, the study's table has {n}", rec.len());
        let id: usize = rec[0]
            .parse()
            .map_err(|_| anyhow!("run id `{}` is not a number", &rec[0]))?;
        ensure!(
            id < study.run_count(),
            "run id {id} is beyond the study's {} runs",
            study.run_count()
        );
        let point = study.point(id);
        let vars = study.varied();
        let mut values = Vec::with_capacity(vars.len());
        for (k, var) in vars.iter().enumerate() {
            let t = &rec[3 + k];
            let bad = || anyhow!("`{t}` is not a value of {}", var.full);
            values.push(match var.var_type.api() {
                VarType::Real => Value::Real(t.parse().map_err(|_| bad())?),
                VarType::Integer => Value::Integer(t.parse().map_err(|_| bad())?),
                VarType::Boolean => Value::Boolean(t.parse().map_err(|_| bad())?),
                _ => Value::String(t.to_string()),
            });
        }
        let law = rec[1].to_string();
        let sample: usize = rec[2]
            .parse()
            .map_err(|_| anyhow!("sample `{}` is not a number", &rec[2]))?;
        if law != point.law.id || sample != point.sample || values != point.values {
            bail!(
                "run {id} does not set what this study sets for it (was the file written by another study?)"
            );
        }
        let s = 3 + vars.len();
        let status = RunStatus::parse(&rec[s]).ok_or_else(|| anyhow!("unknown status `{}`", &rec[s]))?;
        let mut m = [0.0; 7];
        for (k, x) in m.iter_mut().enumerate() {
            let t = &rec[s + 1 + k];
            *x = t
                .parse()
                .map_err(|_| anyhow!("{} `{t}` is not a number", RowMetrics::COLUMNS[k]))?;
        }
        Ok(RunRow {
            id,
            law,
            sample,
            values,
            status,
            metrics: RowMetrics::from_values(m),
            message: rec[s + 8].to_string(),
        })
    }
}
