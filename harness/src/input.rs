//! Input signals for `harness simulate`, read from a CSV in fmpy's input layout and applied the way
//! fmpy's `simulation.Input` applies them (fmpy 0.3.32), so that both masters feed an FMU the same
//! values:
//!
//! - the first column is the time (non-decreasing), every other column names an input or a
//!   tunable parameter of the FMU (any other name is an error here; fmpy ignores it);
//! - a Real input of variability continuous is interpolated linearly between rows; every other
//!   column (Integer, Boolean, Enumeration, and Real of variability discrete or tunable) is held
//!   constant from its row until the next;
//! - a time that appears twice is an event: at exactly that time the value *after* it (the last
//!   row of that time) applies; before the first row the first value holds, after the last row
//!   the last value;
//! - events (repeated times, and the times at which a discrete column changes) are communication
//!   points for an FMU that can handle variable communication steps.
//!
//! Times are compared as fmpy does, with Python's `math.isclose` (relative 1e-9, no absolute
//! tolerance).

use std::path::Path;

use anyhow::{Context, Result, bail};

use crate::fmu::{Causality, ModelDescription, VarType, Variability};

/// `math.isclose(a, b)` with its defaults: |a − b| ≤ 1e-9 · max(|a|, |b|).
pub fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// One column: the variable it drives and its values, one per row.
#[derive(Debug, Clone)]
pub struct InputColumn {
    pub name: String,
    pub vr: u32,
    /// The FMI function family (Real, Integer, Boolean; Enumeration travels as Integer).
    pub api: VarType,
    /// Interpolated linearly (continuous Real) or held (everything else).
    pub continuous: bool,
    pub values: Vec<f64>,
}

/// A value to set: what [`InputTable::value`] returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InputValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

#[derive(Debug, Clone)]
pub struct InputTable {
    pub time: Vec<f64>,
    pub columns: Vec<InputColumn>,
    /// Sorted event times, ending with +∞.
    events: Vec<f64>,
}

impl InputTable {
    /// Read `path` against the FMU's variables. Inputs without a column keep their start values
    /// (a warning names them, as fmpy prints one).
    pub fn read(path: &Path, md: &ModelDescription) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::parse(&text, md).with_context(|| format!("input file {}", path.display()))
    }

    pub fn parse(text: &str, md: &ModelDescription) -> Result<Self> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let Some((_, header)) = lines.next() else {
            bail!("the file is empty: expected a header \"time\",\"<input>\",...")
        };
        let names: Vec<String> = header
            .split(',')
            .map(|n| n.trim().trim_matches('"').to_string())
            .collect();
        if names[0] != "time" {
            bail!("line 1: the first column must be \"time\", not \"{}\"", names[0]);
        }
        let mut columns = Vec::new();
        for name in &names[1..] {
            let Some(v) = md.variable(name) else {
                bail!("line 1: column \"{name}\": the FMU has no variable of that name");
            };
            if v.causality != Causality::Input && v.variability != Variability::Tunable {
                bail!(
                    "line 1: column \"{name}\" is a {} {} variable: only inputs and tunable parameters can be driven",
                    format!("{:?}", v.variability).to_lowercase(),
                    v.causality
                );
            }
            if v.var_type == VarType::String {
                bail!("line 1: column \"{name}\" is a String: String inputs are not supported");
            }
            if !matches!(
                v.var_type.api(),
                VarType::Real | VarType::Integer | VarType::Boolean
            ) {
                bail!(
                    "line 1: column \"{name}\" is an FMI 3.0 {}: input files drive Float64, Int32, \
                     Enumeration and Boolean inputs only",
                    v.var_type
                );
            }
            columns.push(InputColumn {
                name: name.clone(),
                vr: v.value_reference,
                api: v.var_type.api(),
                continuous: v.var_type == VarType::Real
                    && !matches!(v.variability, Variability::Discrete | Variability::Tunable),
                values: Vec::new(),
            });
        }
        for v in &md.variables {
            if v.causality == Causality::Input && !names.contains(&v.name) {
                log::warn!(
                    "the input file has no column for input \"{}\": it keeps its start value",
                    v.name
                );
            }
        }
        let mut time = Vec::new();
        for (i, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != names.len() {
                bail!(
                    "line {}: {} values, but the header has {} columns",
                    i + 1,
                    cells.len(),
                    names.len()
                );
            }
            let t: f64 = cells[0]
                .parse()
                .ok()
                .filter(|t: &f64| t.is_finite())
                .with_context(|| format!("line {}: time `{}` is not a finite number", i + 1, cells[0]))?;
            if time.last().is_some_and(|&last| t < last) {
                bail!("line {}: time {t} is before the previous row's time", i + 1);
            }
            time.push(t);
            for (c, cell) in columns.iter_mut().zip(&cells[1..]) {
                let v = parse_cell(cell, c.api)
                    .with_context(|| format!("line {}: column \"{}\": `{cell}`", i + 1, c.name))?;
                c.values.push(v);
            }
        }
        if time.is_empty() {
            bail!("the file has a header but no rows");
        }
        let events = find_events(&time, &columns);
        Ok(Self {
            time,
            columns,
            events,
        })
    }

    /// The next event strictly after `time` (not close to it), or +∞ (fmpy's `Input.nextEvent`).
    pub fn next_event(&self, time: f64) -> f64 {
        self.events
            .iter()
            .copied()
            .find(|&t| t > time && !isclose(t, time))
            .unwrap_or(f64::INFINITY)
    }

    /// The value of column `c` at `time`, right after any event at that time (fmpy's
    /// `Input.interpolate(..., after_event=True)`).
    pub fn value(&self, c: usize, time: f64) -> InputValue {
        let col = &self.columns[c];
        let v = if col.continuous {
            interpolate(&self.time, &col.values, time)
        } else {
            held(&self.time, &col.values, time)
        };
        match col.api {
            VarType::Real => InputValue::Real(v),
            VarType::Boolean => InputValue::Boolean(v != 0.0),
            _ => InputValue::Integer(v as i32),
        }
    }
}

/// A cell as a number; Integer columns must hold integers, Boolean columns 0/1 or true/false.
fn parse_cell(cell: &str, api: VarType) -> Result<f64> {
    let cell = cell.trim_matches('"');
    if api == VarType::Boolean {
        return match cell {
            "1" | "1.0" | "true" | "True" => Ok(1.0),
            "0" | "0.0" | "false" | "False" => Ok(0.0),
            _ => bail!("not a Boolean (0, 1, true, false)"),
        };
    }
    let v: f64 = cell.parse().ok().context("not a number")?;
    if api == VarType::Integer && (v.fract() != 0.0 || v < i32::MIN as f64 || v > i32::MAX as f64) {
        bail!("not a 32-bit integer");
    }
    if api == VarType::Real && v.is_nan() {
        bail!("NaN is not a value an input can take");
    }
    Ok(v)
}

/// fmpy's `Input.findEvents`: repeated times, and for held columns the row at which the value
/// changes.
fn find_events(time: &[f64], columns: &[InputColumn]) -> Vec<f64> {
    let mut events = vec![f64::INFINITY];
    if time.len() >= 2 {
        for i in 0..time.len() - 1 {
            if time[i + 1] == time[i] {
                events.push(time[i]);
            }
            for c in columns.iter().filter(|c| !c.continuous) {
                if c.values[i + 1] != c.values[i] {
                    events.push(time[i + 1]);
                }
            }
        }
    }
    events.sort_by(f64::total_cmp);
    events.dedup();
    events
}

/// numpy's `searchsorted(t, time)` (side left): the first index whose time is ≥ `time`.
fn search_left(t: &[f64], time: f64) -> usize {
    t.partition_point(|&x| x < time)
}

/// A continuous column at `time`.
fn interpolate(t: &[f64], v: &[f64], time: f64) -> f64 {
    if t.len() < 2 {
        return v[0];
    }
    let mut i0 = search_left(t, time);
    if i0 == 0 {
        return v[0];
    }
    if i0 == t.len() {
        return v[t.len() - 1];
    }
    if isclose(time, t[i0]) && i0 < t.len() - 1 && isclose(t[i0], t[i0 + 1]) {
        // At an event: the value after it.
        while i0 < t.len() - 1 && isclose(t[i0], t[i0 + 1]) {
            i0 += 1;
        }
        return v[i0];
    }
    let (t0, t1) = (t[i0 - 1], t[i0]);
    // The same operations in the same order as fmpy, so the last bit agrees.
    let w0 = (t1 - time) / (t1 - t0);
    let w1 = 1.0 - w0;
    w0 * v[i0 - 1] + w1 * v[i0]
}

/// A held column at `time`.
fn held(t: &[f64], v: &[f64], time: f64) -> f64 {
    if t.len() < 2 {
        return v[0];
    }
    let i0 = search_left(t, time);
    if i0 == 0 {
        return v[0];
    }
    if i0 == t.len() {
        return v[t.len() - 1];
    }
    let mut i = i0 - 1;
    while i + 1 < t.len() && (t[i + 1] < time || isclose(time, t[i + 1])) {
        i += 1;
    }
    v[i]
}

#[cfg(test)]
mod tests {
    use super::*;

    const MD: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><CoSimulation modelIdentifier="m"/>
      <ModelVariables>
        <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
        <ScalarVariable name="k" valueReference="1" causality="input" variability="discrete"><Integer start="1"/></ScalarVariable>
        <ScalarVariable name="on" valueReference="2" causality="input" variability="discrete"><Boolean start="true"/></ScalarVariable>
        <ScalarVariable name="p" valueReference="3" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
        <ScalarVariable name="y" valueReference="4" causality="output"><Real/></ScalarVariable>
      </ModelVariables></fmiModelDescription>"#;

    fn md() -> ModelDescription {
        ModelDescription::parse(Path::new("md.xml"), MD).unwrap()
    }

    fn table(text: &str) -> InputTable {
        InputTable::parse(text, &md()).unwrap()
    }

    #[test]
    fn real_is_interpolated_others_held_events_take_the_value_after() {
        let t = table("\"time\",\"u\",\"k\",\"on\"\n0,0,1,1\n1,1,1,1\n1,3,2,0\n2,5,3,1\n");
        let u = |x| t.value(0, x);
        assert_eq!(
            u(-1.0),
            InputValue::Real(0.0),
            "before the first row: the first value"
        );
        assert_eq!(u(0.5), InputValue::Real(0.5));
        assert_eq!(u(1.0), InputValue::Real(3.0), "at the event: the value after it");
        assert_eq!(u(1.5), InputValue::Real(4.0));
        assert_eq!(
            u(9.0),
            InputValue::Real(5.0),
            "after the last row: the last value"
        );
        assert_eq!(t.value(1, 0.99), InputValue::Integer(1));
        assert_eq!(t.value(1, 1.0), InputValue::Integer(2));
        assert_eq!(t.value(1, 1.999), InputValue::Integer(2));
        assert_eq!(t.value(1, 2.0), InputValue::Integer(3));
        assert_eq!(t.value(2, 1.0), InputValue::Boolean(false));
        assert_eq!(t.value(2, 2.5), InputValue::Boolean(true));
        assert_eq!(t.next_event(0.0), 1.0);
        assert_eq!(t.next_event(1.0), 2.0, "k changes at 2");
        assert_eq!(t.next_event(2.0), f64::INFINITY);
    }

    #[test]
    fn bad_files_are_named() {
        let e = |text: &str| format!("{:#}", InputTable::parse(text, &md()).unwrap_err());
        assert!(e("").contains("empty"));
        assert!(e("t,u\n0,1\n").contains("first column must be \"time\""));
        assert!(e("time,w\n0,1\n").contains("no variable of that name"));
        assert!(e("time,y\n0,1\n").contains("only inputs and tunable parameters"));
        assert!(e("time,p\n0,1\n").contains("only inputs and tunable parameters"));
        assert!(e("time,u\n0,1\n1\n").contains("line 3: 1 values, but the header has 2"));
        assert!(e("time,u\n1,1\n0,1\n").contains("line 3: time 0 is before"));
        assert!(e("time,k\n0,1.5\n").contains("not a 32-bit integer"));
        assert!(e("time,on\n0,2\n").contains("not a Boolean"));
        assert!(e("time,u\n0,x\n").contains("not a number"));
    }

    #[test]
    fn isclose_is_pythons() {
        assert!(isclose(1.0, 1.0 + 1e-10));
        assert!(!isclose(1.0, 1.0 + 1e-8));
        assert!(!isclose(0.0, 1e-300));
    }
}
