//! The closed loop the C host runs (resolved by the harness from the scenario and the packaged
//! `.ssp`), the harness's own run of the same plan, and the bit-for-bit comparison of traces.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail, ensure};

use super::hosts::{dll_arg, path_arg};
use crate::package::fmu_dir;
use crate::paths::repo_root;

/// The closed loop: the scenario, the controller law (4 = HOSMC + EHGO) and what is recorded.
pub(super) const SCENARIO: &str = "scenarios/S1.toml";
pub(super) const CONTROLLER_LAW: i32 = 4;
pub(super) const RECORDED: &[(&str, &str)] = &[
    ("plant", "theta"),
    ("controller", "theta_ref"),
    ("controller", "pump_speed_cmd"),
    ("plant", "p1"),
    ("plant", "p2"),
];

/// The closed loop as the C host's arguments, resolved by the harness (the same plan its own run
/// of the scenario uses): settings, the exchange order, the recorded value references.
pub(super) struct LoopSpec {
    pub(super) guids: [String; 2],
    pub(super) stop: f64,
    pub(super) step: f64,
    pub(super) specs: Vec<String>,
    /// The harness's own run of the same plan: the recorded columns as the C host writes them.
    pub(super) harness_rows: Vec<String>,
}

impl LoopSpec {
    pub(super) fn args_for(&self, libraries: &[PathBuf], trace: &Path) -> Vec<String> {
        let windows = libraries[0].extension().is_some_and(|e| e == "dll");
        let lib = |p: &PathBuf| if windows { dll_arg(p) } else { path_arg(p) };
        let trace = if windows { dll_arg(trace) } else { path_arg(trace) };
        let mut args = vec![
            lib(&libraries[0]),
            self.guids[0].clone(),
            lib(&libraries[1]),
            self.guids[1].clone(),
            format!("{:?}", self.stop),
            format!("{:?}", self.step),
            trace,
        ];
        args.extend(self.specs.iter().cloned());
        args
    }
}

pub(super) fn loop_spec() -> anyhow::Result<LoopSpec> {
    use harness::algorithm::Direction;
    use harness::fmu::Value;

    let scenario = harness::scenario::ScenarioFile::load(&repo_root().join(SCENARIO))?;
    let system = harness::system::LoadedSystem::open(&fmu_dir().join("ehra_closed_loop.ssp"))?;
    let law: harness::plan::Override = format!("controller.controller={CONTROLLER_LAW}")
        .parse()
        .map_err(|e: String| anyhow::anyhow!(e))?;
    let plan = harness::plan::build_plan(&system, &scenario, &[law])?;
    let names: Vec<&str> = plan.instances.iter().map(|i| i.name.as_str()).collect();
    ensure!(
        names == ["plant", "controller"],
        "the closed loop's instances are {names:?}"
    );
    let letter = |i: usize| if i == 0 { 'p' } else { 'c' };
    let mut specs = Vec::new();
    for (i, inst) in plan.instances.iter().enumerate() {
        for s in &inst.settings {
            let (t, v) = match &s.value {
                Value::Real(x) => ('r', format!("{x:?}")),
                Value::Integer(x) => ('i', x.to_string()),
                other => bail!(
                    "{}.{} = {other}: the C host sets Reals and Integers only",
                    inst.name,
                    s.name
                ),
            };
            let when = if s.causality == harness::fmu::Causality::Input {
                "input"
            } else {
                "set"
            };
            specs.push(format!("{when}:{}:{t}:{}:{v}", letter(i), s.vr));
        }
    }
    // Constant schedules become inputs set once in initialisation mode (the value then holds).
    for input in &plan.inputs {
        let v0 = input.schedule.value_at(plan.start_time);
        for k in 0..=plan.n_steps {
            let t = plan.start_time + k as f64 * plan.step;
            ensure!(
                input.schedule.value_at(t) == v0,
                "{SCENARIO}: the C host supports constant input schedules only"
            );
        }
        specs.push(format!("input:{}:r:{}:{v0:?}", letter(input.instance), input.vr));
    }
    // Each Set reads slots a Get wrote: one wire per value, in the exchange order.
    let mut source = vec![None; plan.n_slots];
    for ex in &plan.exchanges {
        ensure!(
            ex.api == harness::fmu::VarType::Real,
            "the C host wires Reals only ({:?})",
            ex.names
        );
        for (&vr, &slot) in ex.vrs.iter().zip(&ex.slots) {
            match ex.direction {
                Direction::Get => source[slot] = Some((ex.instance, vr)),
                Direction::Set => {
                    let (from, from_vr) = source[slot].context("a Set before its Get")?;
                    specs.push(format!(
                        "wire:{}:{from_vr}:{}:{vr}",
                        letter(from),
                        letter(ex.instance)
                    ));
                }
            }
        }
    }
    for (inst, var) in RECORDED {
        let i = system.index_of(inst).context("instance")?;
        let v = system.fmus[i]
            .model_description()
            .variable(var)
            .with_context(|| format!("{inst} has no variable {var}"))?;
        specs.push(format!("record:{}:{}", letter(i), v.value_reference));
    }
    let guids = [0, 1].map(|i| system.fmus[i].model_description().guid.clone());
    let harness_rows = harness_rows(&system, &plan)?;
    Ok(LoopSpec {
        guids,
        stop: plan.stop_time(),
        step: plan.step,
        specs,
        harness_rows,
    })
}

/// Runs the plan with the harness (linux64 binaries, in this process) and formats the recorded
/// columns as the C host does.
pub(super) fn harness_rows(
    system: &harness::system::LoadedSystem,
    plan: &harness::plan::Plan,
) -> anyhow::Result<Vec<String>> {
    system.load_libraries()?;
    let columns: Vec<usize> = RECORDED
        .iter()
        .map(|(inst, var)| {
            let name = format!("{inst}.{var}");
            plan.columns
                .iter()
                .position(|c| *c == name)
                .with_context(|| format!("{SCENARIO} does not record {name}"))
        })
        .collect::<anyhow::Result<_>>()?;
    let mut stepper = harness::run::Stepper::new(plan)?;
    let mut rows = Vec::new();
    for k in 0..=plan.n_steps {
        // `step` records the row of t_k, then steps to t_{k+1}.
        stepper.step(k)?;
        let row = stepper.row();
        let hex: Vec<String> = columns
            .iter()
            .map(|&j| format!("{:016x}", row[j].to_bits()))
            .collect();
        rows.push(hex.join(" "));
    }
    Ok(rows)
}

/// Compares two traces line by line (hex of the doubles' bits); returns the number of rows and
/// the largest tracking error |θ − θ_ref| over t ≥ 2 s, which must be small: a wrongly wired loop
/// would be bit-identical too.
pub(super) fn compare_traces(linux: &Path, windows: &Path) -> anyhow::Result<(usize, f64)> {
    compare_traces_as(linux, windows, ("linux64", "win64"))
}

/// [`compare_traces`], naming the two runs `labels` in a difference.
pub(super) fn compare_traces_as(
    linux: &Path,
    windows: &Path,
    (la_name, lb_name): (&str, &str),
) -> anyhow::Result<(usize, f64)> {
    let a = std::fs::read_to_string(linux).with_context(|| format!("reading {}", linux.display()))?;
    let b = std::fs::read_to_string(windows).with_context(|| format!("reading {}", windows.display()))?;
    let (la, lb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    ensure!(
        la.len() == 2001,
        "the Linux trace has {} rows, expected 2001",
        la.len()
    );
    ensure!(
        la.len() == lb.len(),
        "the traces have {} and {} rows",
        la.len(),
        lb.len()
    );
    for (k, (x, y)) in la.iter().zip(&lb).enumerate() {
        ensure!(
            x == y,
            "{la_name} and {lb_name} differ first at t = {:.2} s (row {k}):\n  {la_name} {x}\n  {lb_name} {y}",
            k as f64 * 0.01
        );
    }
    let mut max_error: f64 = 0.0;
    for line in la.iter().skip(200) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|h| u64::from_str_radix(h, 16).map(f64::from_bits))
            .collect::<Result<_, _>>()
            .context("a trace value is not hex")?;
        max_error = max_error.max((v[0] - v[1]).abs());
    }
    ensure!(
        max_error < 0.02,
        "S1 from the C host does not track: max |theta - theta_ref| = {max_error} rad"
    );
    Ok((la.len(), max_error))
}

/// The Model Exchange trace: one FMU's ME interface integrated by the C host's fixed-step
/// explicit Euler (`fmu_host me`), with the open-loop input schedule as input events.
pub(super) struct MeTrace {
    pub(super) guid: String,
    pub(super) nx: usize,
    pub(super) nz: usize,
    pub(super) stop: f64,
    /// The Euler step, and every how many steps a row is written.
    pub(super) step: f64,
    pub(super) every: usize,
    pub(super) specs: Vec<String>,
}

impl MeTrace {
    /// From the FMU's table: `set` Real parameters, `inputs` as (name, time, value) and the
    /// recorded Real variables.
    pub(super) fn new(
        info: &model_description::ModelInfo,
        (stop, step, every): (f64, f64, usize),
        set: &[(&str, f64)],
        inputs: &[(&str, f64, f64)],
        record: &[&str],
    ) -> anyhow::Result<Self> {
        let vr = |name: &str| {
            info.by_name(name)
                .map(|v| v.value_reference)
                .with_context(|| format!("{} has no variable {name:?}", info.model_identifier))
        };
        let mut specs = Vec::new();
        for &(name, value) in set {
            specs.push(format!("set:{}:{value:?}", vr(name)?));
        }
        for &(name, time, value) in inputs {
            specs.push(format!("input:{}:{time:?}:{value:?}", vr(name)?));
        }
        for &name in record {
            specs.push(format!("record:{}", vr(name)?));
        }
        let me = info
            .model_exchange
            .with_context(|| format!("{} offers no Model Exchange", info.model_identifier))?;
        Ok(Self {
            guid: model_description::guid(info),
            nx: info
                .variables
                .iter()
                .filter(|v| v.derivative_of.is_some())
                .count(),
            nz: me.number_of_event_indicators,
            stop,
            step,
            every,
            specs,
        })
    }

    pub(super) fn args_for(&self, library: &Path, trace: &Path) -> Vec<String> {
        let windows = library.extension().is_some_and(|e| e == "dll");
        let p = |x: &Path| if windows { dll_arg(x) } else { path_arg(x) };
        let mut args = vec![
            "me".to_owned(),
            p(library),
            self.guid.clone(),
            self.nx.to_string(),
            self.nz.to_string(),
            format!("{:?}", self.stop),
            format!("{:?}", self.step),
            self.every.to_string(),
            p(trace),
        ];
        args.extend(self.specs.iter().cloned());
        args
    }

    /// The rows a complete run writes: one per `every` Euler steps, both ends included.
    pub(super) fn rows(&self) -> usize {
        (self.stop / self.step / self.every as f64).round() as usize + 1
    }
}

/// The open-loop input schedule of the plant's ME tests (`tests/python/test_model_exchange.py`):
/// over the k-th 10 ms interval the pump speed 220·sin(2π·0.4·t) rad/s, plus 150 rad/s for
/// 80 <= k < 120, which reverses the shaft and opens the relief valves against the payload.
pub(super) fn open_loop_pump_speed(steps: usize) -> Vec<(f64, f64)> {
    (0..steps)
        .map(|k| {
            let t = k as f64 * 0.01;
            let bump = if (80..120).contains(&k) { 150.0 } else { 0.0 };
            (t, 220.0 * (2.0 * std::f64::consts::PI * 0.4 * t).sin() + bump)
        })
        .collect()
}

/// Two ME traces must be equal line for line (hex of the bits), with `rows` rows.
pub(super) fn compare_me_traces(linux: &Path, windows: &Path, rows: usize) -> anyhow::Result<()> {
    compare_me_traces_as(linux, windows, rows, ("linux64", "win64"))
}

/// [`compare_me_traces`], naming the two runs `labels` in a difference.
pub(super) fn compare_me_traces_as(
    linux: &Path,
    windows: &Path,
    rows: usize,
    (la_name, lb_name): (&str, &str),
) -> anyhow::Result<()> {
    let a = std::fs::read_to_string(linux).with_context(|| format!("reading {}", linux.display()))?;
    let b = std::fs::read_to_string(windows).with_context(|| format!("reading {}", windows.display()))?;
    let (la, lb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    ensure!(
        la.len() == rows,
        "the Linux ME trace {} has {} rows, expected {rows}",
        linux.display(),
        la.len()
    );
    ensure!(
        la.len() == lb.len(),
        "the ME traces have {} and {} rows",
        la.len(),
        lb.len()
    );
    for (k, (x, y)) in la.iter().zip(&lb).enumerate() {
        ensure!(
            x == y,
            "the ME traces differ first at row {k}:\n  {la_name} {x}\n  {lb_name} {y}"
        );
    }
    Ok(())
}

#[cfg(test)]
mod me_tests {
    use super::*;

    /// Seen to fail with the bump's interval written 80..=120 (s[120] had the 150 added).
    #[test]
    fn the_open_loop_schedule_is_the_python_tests_one() {
        let s = open_loop_pump_speed(300);
        assert_eq!(s.len(), 300);
        assert_eq!(s[0], (0.0, 0.0));
        let sine = |t: f64| 220.0 * (2.0 * std::f64::consts::PI * 0.4 * t).sin();
        assert_eq!(s[79].1, sine(0.79));
        assert_eq!(s[80].1, sine(0.8) + 150.0);
        assert_eq!(s[119].1, sine(1.19) + 150.0);
        assert_eq!(s[120].1, sine(1.2));
    }

    #[test]
    fn different_me_traces_are_refused_naming_the_row() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        std::fs::write(&a, "0 1\n2 3\n").unwrap();
        std::fs::write(&b, "0 1\n2 4\n").unwrap();
        let err = compare_me_traces(&a, &b, 2).unwrap_err().to_string();
        assert!(err.contains("differ first at row 1"), "{err}");
        assert!(compare_me_traces(&a, &a, 2).is_ok());
        assert!(
            compare_me_traces(&a, &a, 3)
                .unwrap_err()
                .to_string()
                .contains("expected 3")
        );
    }
}
