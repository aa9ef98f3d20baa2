//! The run as a Parquet file (`harness run … -o run.parquet`): the CSV's columns (`time`, then
//! `<instance>.<variable>`), each a non-null float64 column holding the values as computed, bit
//! for bit (no decimal conversion), written with the `arrow`/`parquet` crates: plain encoding, no
//! dictionary, no compression, one row group per [`ROW_GROUP`] rows. pandas (`read_parquet`,
//! through pyarrow) and polars read it.
//!
//! A Parquet file is readable only once its footer is written, so rows are handed to the writer
//! in batches of [`BATCH`] rows and the file is closed at the end of the run either way: a run
//! that does not finish closes what it computed and renames the file `*.incomplete.parquet`, the
//! convention of the CSV (`crate::recorder`). A process killed outright leaves no readable file.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result};
use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::file::properties::{WriterProperties, WriterVersion};

/// Rows gathered before they go to the writer.
pub const BATCH: usize = 4096;
/// Rows per row group.
pub const ROW_GROUP: usize = 65_536;

/// Whether `path` names a Parquet output (`.parquet`, any case).
pub fn is_parquet(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"))
}

/// A run being written to a Parquet file.
pub struct ParquetRecorder {
    path: PathBuf,
    schema: SchemaRef,
    writer: ArrowWriter<File>,
    /// `time`, then the plan's columns: the rows not yet handed to the writer.
    columns: Vec<Vec<f64>>,
}

impl ParquetRecorder {
    /// Creates `path` (after removing a stale `*.incomplete.parquet`) for `time` + `columns`.
    pub fn create(path: &Path, columns: &[String]) -> Result<Self> {
        let _ = std::fs::remove_file(crate::recorder::incomplete_path(path));
        let fields: Vec<Field> = std::iter::once("time")
            .chain(columns.iter().map(String::as_str))
            .map(|name| Field::new(name, DataType::Float64, false))
            .collect();
        let schema = Arc::new(Schema::new(fields));
        let props = WriterProperties::builder()
            .set_writer_version(WriterVersion::PARQUET_2_0)
            .set_dictionary_enabled(false)
            .set_max_row_group_size(ROW_GROUP)
            .build();
        let file = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let writer = ArrowWriter::try_new(file, schema.clone(), Some(props))
            .with_context(|| format!("cannot start the Parquet file {}", path.display()))?;
        Ok(Self {
            path: path.to_path_buf(),
            columns: (0..=columns.len()).map(|_| Vec::with_capacity(BATCH)).collect(),
            schema,
            writer,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends one row: the time and one value per column.
    pub fn write_row(&mut self, time: f64, values: &[f64]) -> Result<()> {
        debug_assert_eq!(values.len() + 1, self.columns.len());
        self.columns[0].push(time);
        for (c, &v) in self.columns[1..].iter_mut().zip(values) {
            c.push(v);
        }
        if self.columns[0].len() >= BATCH {
            self.write_batch()?;
        }
        Ok(())
    }

    fn write_batch(&mut self) -> Result<()> {
        if self.columns[0].is_empty() {
            return Ok(());
        }
        let arrays: Vec<ArrayRef> = self
            .columns
            .iter_mut()
            .map(|c| {
                Arc::new(Float64Array::from(std::mem::replace(
                    c,
                    Vec::with_capacity(BATCH),
                ))) as ArrayRef
            })
            .collect();
        let batch = RecordBatch::try_new(self.schema.clone(), arrays)?;
        self.writer
            .write(&batch)
            .with_context(|| format!("cannot write {}", self.path.display()))
    }

    fn close(mut self) -> Result<PathBuf> {
        self.write_batch()?;
        self.writer
            .close()
            .with_context(|| format!("cannot finish {}", self.path.display()))?;
        Ok(self.path)
    }

    /// Writes the rest and the footer of a complete run.
    pub fn finish(self) -> Result<PathBuf> {
        self.close()
    }

    /// Writes what was computed, closes the file and renames it `*.incomplete.parquet`; returns
    /// the new path.
    pub fn abandon(self) -> Result<PathBuf> {
        let path = self.close()?;
        let dest = crate::recorder::incomplete_path(&path);
        std::fs::rename(&path, &dest)?;
        Ok(dest)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

    fn read(path: &Path) -> (Vec<String>, Vec<Vec<u64>>) {
        let reader = ParquetRecordBatchReaderBuilder::try_new(File::open(path).unwrap())
            .unwrap()
            .build()
            .unwrap();
        let mut names = Vec::new();
        let mut columns: Vec<Vec<u64>> = Vec::new();
        for batch in reader {
            let batch = batch.unwrap();
            if names.is_empty() {
                names = batch.schema().fields().iter().map(|f| f.name().clone()).collect();
                columns = vec![Vec::new(); names.len()];
            }
            for (c, a) in columns.iter_mut().zip(batch.columns()) {
                let a = a.as_any().downcast_ref::<Float64Array>().unwrap();
                c.extend(a.values().iter().map(|v| v.to_bits()));
            }
        }
        (names, columns)
    }

    /// Values of every kind (NaN with its payload, −0, subnormals, ±inf) come back bit for bit,
    /// across batch and row-group boundaries; an abandoned run is a readable
    /// `*.incomplete.parquet` with every row written. Seen failing with the last partial batch
    /// not written on close (the rows after the last multiple of BATCH were missing).
    #[test]
    fn rows_read_back_bit_for_bit_and_an_abandoned_run_is_marked() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("run.parquet");
        let names = vec!["plant.theta".to_string(), "controller.u".to_string()];
        let special = [
            f64::from_bits(0x7ff8_0000_dead_beef),
            -0.0,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let n = ROW_GROUP + BATCH + 17;
        let row = |k: usize| [special[k % special.len()], (k as f64 * 0.37).sin() / 3.0];
        let mut r = ParquetRecorder::create(&p, &names).unwrap();
        for k in 0..n {
            r.write_row(k as f64 * 0.01, &row(k)).unwrap();
        }
        assert_eq!(r.finish().unwrap(), p);
        let (got_names, cols) = read(&p);
        assert_eq!(got_names, ["time", "plant.theta", "controller.u"]);
        assert_eq!(cols[0].len(), n);
        for (k, t) in cols[0].iter().enumerate() {
            assert_eq!(*t, (k as f64 * 0.01).to_bits());
            assert_eq!([cols[1][k], cols[2][k]], row(k).map(f64::to_bits), "row {k}");
        }

        let mut r = ParquetRecorder::create(&p, &names).unwrap();
        for k in 0..10 {
            r.write_row(k as f64, &row(k)).unwrap();
        }
        let inc = r.abandon().unwrap();
        assert_eq!(inc, dir.path().join("run.incomplete.parquet"));
        assert!(!p.exists(), "a complete-looking file must not remain");
        assert_eq!(read(&inc).1[0].len(), 10);
    }
}
