//! The result CSV of `harness simulate`, in the layout `fmpy.util.write_csv` writes (fmpy 0.3.32):
//! a header of double-quoted names, `"time"` first; Reals as Python's `str(float)` (`0.1`,
//! `1e-05`, `1e+16`, `100.0`, `nan`, `inf`), Integers and Enumerations as integers, Booleans as
//! `True`/`False`. fmpy does not record String variables; here they are written as CSV-quoted text
//! (`"a ""quoted"" word"`). Names containing `"` have it doubled (fmpy writes it as is).
//!
//! Rows are flushed every [`crate::recorder::FLUSH_EVERY`] rows (by [`crate::recorder::CsvFile`]); a run that does not finish is
//! renamed `*.incomplete.csv`, as [`crate::recorder`] does.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Result;

use crate::recorder::CsvFile;

/// One recorded value.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
    /// FMI 3.0 Float32.
    Float32(f32),
    /// FMI 3.0 Int8 … UInt64 (but Int32).
    Int(i128),
}

/// `f64` as Python's `repr`/`str` writes it: the shortest digits that round-trip, in fixed
/// notation for decimal exponents −4 … 15 and scientific (`1e-05`, `1.5e+16`) otherwise.
pub fn python_float(v: f64, out: &mut String) {
    if v.is_nan() {
        out.push_str("nan");
        return;
    }
    if v.is_infinite() {
        out.push_str(if v > 0.0 { "inf" } else { "-inf" });
        return;
    }
    // Rust's `{:e}` gives the shortest round-trip digits: "-1.2345e-5", "1e16", "0e0".
    python_digits(&format!("{v:e}"), out)
}

/// `f32` as NumPy's `str(numpy.float32(v))` writes it (what fmpy's CSV holds for a Float32): the
/// shortest digits that round-trip as an f32, in Python's fixed/scientific choice.
pub fn python_float32(v: f32, out: &mut String) {
    if v.is_nan() {
        out.push_str("nan");
        return;
    }
    if v.is_infinite() {
        out.push_str(if v > 0.0 { "inf" } else { "-inf" });
        return;
    }
    python_digits(&format!("{v:e}"), out)
}

/// Rust's shortest `{:e}` spelling of a finite float, laid out as Python's repr.
fn python_digits(sci: &str, out: &mut String) {
    let (mantissa, exp) = sci.split_once('e').expect("{:e} always has an exponent");
    let exp: i32 = exp.parse().expect("{:e} writes an integer exponent");
    let (sign, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => ("-", m),
        None => ("", mantissa),
    };
    out.push_str(sign);
    if !(-4..16).contains(&exp) {
        let _ = write!(
            out,
            "{mantissa}e{}{:02}",
            if exp < 0 { '-' } else { '+' },
            exp.abs()
        );
        return;
    }
    let digits: String = mantissa.chars().filter(|c| *c != '.').collect();
    if exp >= 0 {
        let int_len = exp as usize + 1;
        if digits.len() <= int_len {
            out.push_str(&digits);
            out.extend(std::iter::repeat_n('0', int_len - digits.len()));
            out.push_str(".0");
        } else {
            out.push_str(&digits[..int_len]);
            out.push('.');
            out.push_str(&digits[int_len..]);
        }
    } else {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', (-exp - 1) as usize));
        out.push_str(&digits);
    }
}

fn quoted(text: &str, out: &mut String) {
    out.push('"');
    out.push_str(&text.replace('"', "\"\""));
    out.push('"');
}

pub struct ResultCsv {
    file: CsvFile,
    line: String,
}

impl ResultCsv {
    /// Create `path` with the header `"time",<names>`.
    pub fn create(path: &Path, names: &[String]) -> Result<Self> {
        let mut header = String::from("\"time\"");
        for n in names {
            header.push(',');
            quoted(n, &mut header);
        }
        header.push('\n');
        Ok(Self {
            file: CsvFile::create(path, &header)?,
            line: String::new(),
        })
    }

    pub fn write_row(&mut self, time: f64, cells: &[Cell]) -> Result<()> {
        self.line.clear();
        python_float(time, &mut self.line);
        for c in cells {
            self.line.push(',');
            match c {
                Cell::Real(v) => python_float(*v, &mut self.line),
                Cell::Integer(v) => {
                    let _ = write!(self.line, "{v}");
                }
                Cell::Boolean(b) => self.line.push_str(if *b { "True" } else { "False" }),
                Cell::String(s) => quoted(s, &mut self.line),
                Cell::Float32(v) => python_float32(*v, &mut self.line),
                Cell::Int(v) => {
                    let _ = write!(self.line, "{v}");
                }
            }
        }
        self.line.push('\n');
        self.file.write_line(&self.line)
    }

    /// Flush and close a complete run.
    pub fn finish(self) -> Result<PathBuf> {
        self.file.finish()
    }

    /// Flush what was computed and rename the file to `*.incomplete.csv`; returns the new path.
    pub fn abandon(self) -> Result<PathBuf> {
        self.file.abandon()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn py(v: f64) -> String {
        let mut s = String::new();
        python_float(v, &mut s);
        s
    }

    #[test]
    fn floats_are_written_as_python_writes_them() {
        // Each right-hand side is what CPython's repr() prints.
        for (v, s) in [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1.0, "1.0"),
            (0.1, "0.1"),
            (0.1 + 0.2, "0.30000000000000004"),
            (100.0, "100.0"),
            (123.456, "123.456"),
            (0.0001, "0.0001"),
            (0.00001, "1e-05"),
            (-1.5e-7, "-1.5e-07"),
            (1e15, "1000000000000000.0"),
            (1e16, "1e+16"),
            (1.2345e100, "1.2345e+100"),
            (5e-324, "5e-324"),
            (f64::MAX, "1.7976931348623157e+308"),
            (2.0f64.sqrt(), "1.4142135623730951"),
            (f64::NAN, "nan"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(py(v), s, "{v:e}");
        }
    }

    #[test]
    fn layout_and_incomplete_marker() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.csv");
        let mut w = ResultCsv::create(&p, &["x".into(), "n".into(), "b".into(), "s".into()]).unwrap();
        w.write_row(
            0.5,
            &[
                Cell::Real(2.0),
                Cell::Integer(-3),
                Cell::Boolean(true),
                Cell::String("a \"b\"".into()),
            ],
        )
        .unwrap();
        let text = std::fs::read_to_string(w.finish().unwrap()).unwrap();
        assert_eq!(
            text,
            "\"time\",\"x\",\"n\",\"b\",\"s\"\n0.5,2.0,-3,True,\"a \"\"b\"\"\"\n"
        );
        let w = ResultCsv::create(&p, &[]).unwrap();
        assert_eq!(w.abandon().unwrap(), dir.path().join("out.incomplete.csv"));
        assert!(!p.exists());
    }
}
