//! One CSV per run in the layout `fmpy simulate` writes: a header of quoted names, `"time"` first,
//! then `<instance>.<variable>` columns; values in the shortest round-trip float format (zmij: `0.1`, `1e-7`, `1e+21`, `NaN`, `inf`).
//!
//! Rows are flushed every [`FLUSH_EVERY`] rows, so that a failing run leaves what it computed.
//! A run that does not finish is **marked incomplete by its file name**: `out.csv` is renamed to
//! `out.incomplete.csv` (and any stale `out.csv` from an earlier run is removed), so that a
//! complete-looking file always holds a complete run.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

pub const FLUSH_EVERY: usize = 200;

/// Bytes gathered before one `write` to the file.
const BUFFER: usize = 1 << 16;

/// A CSV file being written: created with its header (after removing a stale
/// `*.incomplete.csv`), rows flushed every [`FLUSH_EVERY`] rows (or 64 KiB, whichever comes
/// first), and either finished or abandoned (renamed to `*.incomplete.csv`). The run CSV
/// ([`CsvRecorder`]) and fmpy's result layout (`crate::result_csv`) format their rows differently
/// and share this.
///
/// Rows are formatted straight into one byte buffer ([`Self::row_buffer`]), which goes to the file
/// in one `write` call when full: no per-value write call, no per-row copy through a
/// `BufWriter`, no UTF-8 check, no allocation after the first rows.
pub struct CsvFile {
    path: PathBuf,
    file: File,
    buf: Vec<u8>,
    rows_since_flush: usize,
}

impl CsvFile {
    /// Create `path` (and its folder) and write `header` (a whole line, newline included).
    pub fn create(path: &Path, header: &str) -> Result<Self> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
        }
        let _ = std::fs::remove_file(incomplete_path(path));
        let file = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let mut buf = Vec::with_capacity(BUFFER + 4096);
        buf.extend_from_slice(header.as_bytes());
        Ok(Self {
            path: path.to_path_buf(),
            file,
            buf,
            rows_since_flush: 0,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Write one row (a whole line, newline included), flushing every [`FLUSH_EVERY`] rows.
    pub fn write_line(&mut self, line: &str) -> Result<()> {
        self.buf.extend_from_slice(line.as_bytes());
        self.end_row()
    }

    /// The buffer to append one row's bytes to (then call [`Self::end_row`]).
    #[inline]
    pub fn row_buffer(&mut self) -> &mut Vec<u8> {
        &mut self.buf
    }

    /// One row has been appended to [`Self::row_buffer`]: write the buffer out when it is full or
    /// every [`FLUSH_EVERY`] rows.
    #[inline]
    pub fn end_row(&mut self) -> Result<()> {
        self.rows_since_flush += 1;
        if self.buf.len() >= BUFFER || self.rows_since_flush >= FLUSH_EVERY {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        self.file
            .write_all(&self.buf)
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        self.buf.clear();
        self.rows_since_flush = 0;
        Ok(())
    }

    /// Flush and close a complete run.
    pub fn finish(mut self) -> Result<PathBuf> {
        self.flush()?;
        Ok(self.path)
    }

    /// Flush what was computed and rename the file to `*.incomplete.csv`; returns the new path.
    pub fn abandon(mut self) -> Result<PathBuf> {
        self.flush()?;
        let dest = incomplete_path(&self.path);
        drop(self.file);
        std::fs::rename(&self.path, &dest)?;
        Ok(dest)
    }
}

/// The run CSV: `time` and the plan's columns, each value in the shortest decimal that parses
/// back to the same float64 (zmij, the Schubfach/yy algorithm; `1e-7`, `1e+21`, `NaN`, `inf`).
pub struct CsvRecorder {
    file: CsvFile,
    columns: usize,
}

/// The file name that marks `path` incomplete: `x.csv` → `x.incomplete.csv`, `x.parquet` →
/// `x.incomplete.parquet` (no extension: `.csv`).
pub fn incomplete_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map_or_else(|| "csv".into(), |e| e.to_string_lossy());
    path.with_file_name(format!("{stem}.incomplete.{ext}"))
}

/// Append the shortest round-trip decimal of `v`.
#[inline(always)]
fn push_f64(buf: &mut Vec<u8>, v: f64) {
    let mut f = zmij::Buffer::new();
    buf.extend_from_slice(f.format(v).as_bytes());
}

/// The longest value zmij writes (`-2.2250738585072014e-308`), with its comma.
const MAX_VALUE_LEN: usize = 25;

impl CsvRecorder {
    pub fn create(path: &Path, columns: &[String]) -> Result<Self> {
        let mut header = String::from("\"time\"");
        for c in columns {
            header.push_str(",\"");
            header.push_str(&c.replace('"', "\"\""));
            header.push('"');
        }
        header.push('\n');
        Ok(Self {
            file: CsvFile::create(path, &header)?,
            columns: columns.len(),
        })
    }

    pub fn path(&self) -> &Path {
        self.file.path()
    }

    #[inline]
    pub fn write_row(&mut self, time: f64, values: &[f64]) -> Result<()> {
        debug_assert_eq!(values.len(), self.columns);
        let buf = self.file.row_buffer();
        buf.reserve((values.len() + 1) * MAX_VALUE_LEN + 1);
        push_f64(buf, time);
        for &v in values {
            buf.push(b',');
            push_f64(buf, v);
        }
        buf.push(b'\n');
        self.file.end_row()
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

    #[test]
    fn layout_round_trip_and_incomplete_marker() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("run.csv");
        let mut r = CsvRecorder::create(&p, &["plant.theta".into(), "controller.u".into()]).unwrap();
        let x = 0.1 + 0.2;
        r.write_row(0.0, &[x, 1e-300]).unwrap();
        r.write_row(0.01, &[-2.5, f64::MAX]).unwrap();
        let done = r.finish().unwrap();
        let text = std::fs::read_to_string(&done).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], r#""time","plant.theta","controller.u""#);
        let vals: Vec<f64> = lines[1].split(',').map(|s| s.parse().unwrap()).collect();
        assert_eq!(vals, vec![0.0, x, 1e-300]);
        assert_eq!(
            lines[2].split(',').nth(2).unwrap().parse::<f64>().unwrap(),
            f64::MAX
        );

        let mut r = CsvRecorder::create(&p, &["a".into()]).unwrap();
        for k in 0..(FLUSH_EVERY + 5) {
            r.write_row(k as f64, &[1.0]).unwrap();
        }
        let inc = r.abandon().unwrap();
        assert_eq!(inc, dir.path().join("run.incomplete.csv"));
        assert!(!p.exists(), "a complete-looking file must not remain");
        assert_eq!(
            std::fs::read_to_string(inc).unwrap().lines().count(),
            FLUSH_EVERY + 6
        );
    }

    /// Every value read back from the file is the float64 written, bit for bit: 200 000 random
    /// bit patterns (every exponent and sign, subnormals), the extremes, ±0 and ±inf; NaN reads
    /// back as a NaN. Seen failing with the values written by `{:.15e}` (15 digits are too few).
    #[test]
    fn every_value_parses_back_to_the_same_bits() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bits.csv");
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut rows = Vec::new();
        for _ in 0..20_000 {
            let row: Vec<f64> = (0..10)
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    f64::from_bits(x)
                })
                .collect();
            rows.push(row);
        }
        rows.push(vec![
            0.0,
            -0.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e21,
        ]);
        let mut r = CsvRecorder::create(&p, &(0..10).map(|j| format!("c{j}")).collect::<Vec<_>>()).unwrap();
        for (k, row) in rows.iter().enumerate() {
            r.write_row(k as f64 * 0.01, row).unwrap();
        }
        r.finish().unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let mut lines = text.lines();
        lines.next();
        let mut n = 0;
        for (k, (line, row)) in lines.zip(&rows).enumerate() {
            let vals: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
            assert_eq!(vals[0].to_bits(), (k as f64 * 0.01).to_bits());
            for (got, want) in vals[1..].iter().zip(row) {
                if want.is_nan() {
                    assert!(got.is_nan(), "row {k}: {got} for NaN");
                } else {
                    assert_eq!(got.to_bits(), want.to_bits(), "row {k}: {got:e} for {want:e}");
                }
            }
            n += 1;
        }
        assert_eq!(n, rows.len());
    }
}
