//! From the sorted `runs.csv`, read once row by row: per-law percentiles, the worst case and the
//! first failure of each law, and the aggregates the plots draw. Memory: two floats per
//! successful run (RMS error and TV(u), for exact percentiles and the ECDF), plus aggregates whose
//! size depends on the grid and a fixed cap of scatter points, never on the rows themselves.

use std::path::Path;

use anyhow::{Context, Result};
use harness::fmu::Value;
use serde::Serialize;

use super::row::{RunRow, RunStatus};
use super::spec::Study;
use super::table::read_rows;

/// Scatter points kept per law and random variable (every k-th run, k fixed by the run count).
pub const SCATTER_CAP: usize = 4000;

#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Percentiles {
    pub p5: f64,
    pub p25: f64,
    pub p50: f64,
    pub p75: f64,
    pub p95: f64,
    pub max: f64,
    pub min: f64,
}

/// Linear-interpolated percentile of sorted values (numpy's default); NaN when empty.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let x = q * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    if i + 1 < sorted.len() {
        sorted[i] + f * (sorted[i + 1] - sorted[i])
    } else {
        sorted[i]
    }
}

impl Percentiles {
    fn of(sorted: &[f64]) -> Self {
        Self {
            p5: percentile(sorted, 0.05),
            p25: percentile(sorted, 0.25),
            p50: percentile(sorted, 0.5),
            p75: percentile(sorted, 0.75),
            p95: percentile(sorted, 0.95),
            max: sorted.last().copied().unwrap_or(f64::NAN),
            min: sorted.first().copied().unwrap_or(f64::NAN),
        }
    }
}

/// A run singled out in the report.
#[derive(Debug, Clone, Serialize)]
pub struct NotableRun {
    pub run: usize,
    pub status: String,
    pub rms_error: f64,
    pub tv_u: f64,
    /// The varied values by name, as text (a JSON object, in the study file's order).
    #[serde(serialize_with = "as_map")]
    pub values: Vec<(String, String)>,
    pub message: String,
    /// `harness run SCENARIO --set ...`: reproduces the run.
    pub command: String,
}

fn as_map<S: serde::Serializer>(pairs: &[(String, String)], s: S) -> Result<S::Ok, S::Error> {
    s.collect_map(pairs.iter().map(|(k, v)| (k, v)))
}

#[derive(Debug, Clone, Serialize)]
pub struct LawStats {
    pub law: String,
    pub runs: usize,
    pub ok: usize,
    pub diverged: usize,
    pub failed: usize,
    /// Over the runs with status ok [rad].
    pub rms_error: Percentiles,
    /// Over the runs with status ok [rad/s per s].
    pub tv_u: Percentiles,
    /// The ok run with the largest RMS error.
    pub worst: Option<NotableRun>,
    /// The first run (by id) that diverged or failed.
    pub first_failure: Option<NotableRun>,
    #[serde(skip)]
    pub rms_sorted: Vec<f64>,
    #[serde(skip)]
    pub tv_sorted: Vec<f64>,
}

/// Mean RMS error per cell of the first two grid axes (over the other axes and the samples).
#[derive(Debug, Clone)]
pub struct GridMap {
    pub axes: (usize, Option<usize>),
    /// [law][i0 * n1 + i1]: (sum of ok RMS, ok count, not-ok count).
    pub cells: Vec<Vec<(f64, usize, usize)>>,
}

/// (value, RMS error) points of ok runs, per random variable and law, and binned means.
#[derive(Debug, Clone)]
pub struct Scatter {
    /// [variable][law] → points.
    pub points: Vec<Vec<Vec<(f64, f64)>>>,
}

#[derive(Debug, Clone)]
pub struct Aggregates {
    pub laws: Vec<LawStats>,
    pub grid: Option<GridMap>,
    pub scatter: Scatter,
}

fn value_f64(v: &Value) -> f64 {
    match v {
        Value::Real(x) => *x,
        Value::Integer(i) => f64::from(*i),
        Value::Boolean(b) => f64::from(u8::from(*b)),
        Value::String(_) | Value::Binary(_) => f64::NAN,
        Value::Float32(x) => f64::from(*x),
        Value::Int(i) => *i as f64,
    }
}

fn notable(study: &Study, row: &RunRow) -> NotableRun {
    NotableRun {
        run: row.id,
        status: row.status.as_str().into(),
        rms_error: row.metrics.rms_error,
        tv_u: row.metrics.tv_u,
        values: study
            .varied()
            .iter()
            .zip(&row.values)
            .map(|(n, v)| (n.full.clone(), v.to_string()))
            .collect(),
        message: row.message.clone(),
        command: study.reproduce_command(row.id),
    }
}

/// Read `runs.csv` once and aggregate it.
pub fn aggregate(study: &Study, runs_csv: &Path) -> Result<Aggregates> {
    let nl = study.laws.len();
    let mut laws: Vec<LawStats> = study
        .laws
        .iter()
        .map(|l| LawStats {
            law: l.id.to_string(),
            runs: 0,
            ok: 0,
            diverged: 0,
            failed: 0,
            rms_error: Percentiles::of(&[]),
            tv_u: Percentiles::of(&[]),
            worst: None,
            first_failure: None,
            rms_sorted: Vec::new(),
            tv_sorted: Vec::new(),
        })
        .collect();
    let grid = match study.grid.len() {
        0 => None,
        n => {
            let n0 = study.grid[0].values.len();
            let n1 = if n >= 2 { study.grid[1].values.len() } else { 1 };
            Some(GridMap {
                axes: (0, (n >= 2).then_some(1)),
                cells: vec![vec![(0.0, 0, 0); n0 * n1]; nl],
            })
        }
    };
    let mut grid = grid;
    let per_law = study.run_count() / nl;
    let stride = per_law.div_ceil(SCATTER_CAP).max(1);
    let ng = study.grid.len();
    let mut scatter = Scatter {
        points: vec![vec![Vec::new(); nl]; study.random.len()],
    };
    for row in read_rows(study, runs_csv)? {
        let row = row?;
        let li = row.id % nl;
        let s = &mut laws[li];
        s.runs += 1;
        let ok = row.status == RunStatus::Ok;
        match row.status {
            RunStatus::Ok => {
                s.ok += 1;
                s.rms_sorted.push(row.metrics.rms_error);
                s.tv_sorted.push(row.metrics.tv_u);
                if s.worst
                    .as_ref()
                    .is_none_or(|w| row.metrics.rms_error > w.rms_error)
                {
                    s.worst = Some(notable(study, &row));
                }
            }
            RunStatus::Diverged => s.diverged += 1,
            RunStatus::Failed => s.failed += 1,
        }
        if !ok && s.first_failure.is_none() {
            s.first_failure = Some(notable(study, &row));
        }
        if let Some(g) = grid.as_mut() {
            let idx = study.grid_indices(row.id / nl / study.samples_per_point());
            let n1 = g.axes.1.map_or(1, |a| study.grid[a].values.len());
            let cell = &mut g.cells[li][idx[0] * n1 + g.axes.1.map_or(0, |a| idx[a])];
            if ok {
                cell.0 += row.metrics.rms_error;
                cell.1 += 1;
            } else {
                cell.2 += 1;
            }
        }
        if ok && (row.id / nl) % stride == 0 {
            for (k, pts) in scatter.points.iter_mut().enumerate() {
                pts[li].push((value_f64(&row.values[ng + k]), row.metrics.rms_error));
            }
        }
    }
    for s in &mut laws {
        s.rms_sorted.sort_by(f64::total_cmp);
        s.tv_sorted.sort_by(f64::total_cmp);
        s.rms_error = Percentiles::of(&s.rms_sorted);
        s.tv_u = Percentiles::of(&s.tv_sorted);
    }
    Ok(Aggregates { laws, grid, scatter })
}

#[derive(Serialize)]
struct SummaryJson<'a> {
    study: &'a str,
    description: &'a str,
    scenario: &'a str,
    runs: usize,
    laws: &'a [LawStats],
    varied: Vec<String>,
    files: &'a [String],
}

pub fn write_json(study: &Study, agg: &Aggregates, files: &[String], path: &Path) -> Result<()> {
    let j = SummaryJson {
        study: &study.name,
        description: &study.description,
        scenario: &study.scenario_shown,
        runs: study.run_count(),
        laws: &agg.laws,
        varied: study.varied().iter().map(|v| v.full.clone()).collect(),
        files,
    };
    let text = serde_json::to_string_pretty(&j)?;
    std::fs::write(path, text + "\n").with_context(|| format!("cannot write {}", path.display()))
}

fn mrad(x: f64) -> String {
    if x.is_finite() {
        format!("{:.3}", x * 1e3)
    } else {
        "-".into()
    }
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.0}")
    } else {
        "-".into()
    }
}

/// `report.md`.
pub fn render_markdown(study: &Study, agg: &Aggregates, plots: &[String]) -> String {
    let mut md = format!("# Sweep `{}`\n\n{}\n\n", study.name, study.description);
    md += &format!(
        "Base scenario `{}`; {} runs = {} grid point(s) × {} sample(s) × {} law(s); seed {}.\n\n",
        study.scenario_shown,
        study.run_count(),
        study.points(),
        study.samples_per_point(),
        study.laws.len(),
        study.seed
    );
    md += "Varied:\n\n";
    for a in &study.grid {
        let vals: Vec<String> = a.values.iter().map(|v| v.to_string()).collect();
        let shown = if vals.len() > 8 {
            format!("{} … {} ({} values)", vals[0], vals[vals.len() - 1], vals.len())
        } else {
            vals.join(", ")
        };
        md += &format!("- grid `{}`: {shown}\n", a.variable.full);
    }
    for r in &study.random {
        md += &format!("- random `{}`: {:?}\n", r.variable.full, r.distribution);
    }
    md += "\nMetrics over t ≥ 2 s of the runs with status ok (SPEC §6): RMS of e = θ_ref − θ, and the total variation of the pump command per second.\n\n";
    md += "| law | runs | ok | diverged | failed | RMS e p5 / p50 / p95 / max [mrad] | TV(u) p5 / p50 / p95 / max [rad/s per s] |\n|---|---:|---:|---:|---:|---|---|\n";
    for s in &agg.laws {
        let r = &s.rms_error;
        let t = &s.tv_u;
        md += &format!(
            "| {} | {} | {} | {} | {} | {} / {} / {} / {} | {} / {} / {} / {} |\n",
            crate::plots::display_name(&s.law),
            s.runs,
            s.ok,
            s.diverged,
            s.failed,
            mrad(r.p5),
            mrad(r.p50),
            mrad(r.p95),
            mrad(r.max),
            num(t.p5),
            num(t.p50),
            num(t.p95),
            num(t.max)
        );
    }
    md += "\n## Worst case of each law\n\nThe ok run with the largest RMS error, and the first run that diverged or failed; each command reproduces the run with the master alone.\n";
    for s in &agg.laws {
        md += &format!("\n### {}\n\n", crate::plots::display_name(&s.law));
        for (what, run) in [("worst ok run", &s.worst), ("first failure", &s.first_failure)] {
            let Some(w) = run else {
                md += &format!("- {what}: none\n");
                continue;
            };
            let vals: Vec<String> = w.values.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            md += &format!(
                "- {what}: run {} ({}), RMS e {} mrad, TV(u) {}; {}{}\n\n  ```sh\n  {}\n  ```\n",
                w.run,
                w.status,
                mrad(w.rms_error),
                num(w.tv_u),
                if vals.is_empty() {
                    "base case".into()
                } else {
                    vals.join(", ")
                },
                if w.message.is_empty() {
                    String::new()
                } else {
                    format!(": {}", w.message)
                },
                w.command
            );
        }
    }
    if !plots.is_empty() {
        md += "\n## Plots\n\n";
        for p in plots {
            md += &format!("![{p}]({p})\n\n");
        }
    }
    md
}
