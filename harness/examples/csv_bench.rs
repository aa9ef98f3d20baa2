//! Bench command: the cost of the run CSV per value, for the libcosim bench's shape (20 001 rows
//! of time + 29 columns), against the recorder before it formatted in place (ryu into a `String`
//! per row, then a 64 KiB `BufWriter`).
//!
//!     cargo run --release -p harness --example csv_bench [-- ROUNDS]
//!
//! The values are full-precision doubles (17 significant digits, like a plant's states and noisy
//! measurements: the slowest case of a shortest round-trip formatter) and the time column
//! t_k = k·0.01. The file goes to a temporary directory; each round writes it whole, with
//! `finish` (every byte handed to the kernel). Prints the median and the minimum over the rounds
//! in ns per value (values = rows × 30), and checks that both files parse back to the same bits.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::time::Instant;

use harness::recorder::CsvRecorder;

const ROWS: usize = 20_001;
const COLUMNS: usize = 29;

/// The recorder as it was: ryu into a reused `String`, one `write_all` per row into a 64 KiB
/// `BufWriter`, flushed every 200 rows.
fn before(path: &Path, names: &[String], rows: &[Vec<f64>]) {
    let mut out = BufWriter::with_capacity(1 << 16, File::create(path).unwrap());
    let mut header = String::from("\"time\"");
    for c in names {
        header.push_str(",\"");
        header.push_str(c);
        header.push('"');
    }
    header.push('\n');
    out.write_all(header.as_bytes()).unwrap();
    let mut line = String::with_capacity(4096);
    for (k, row) in rows.iter().enumerate() {
        line.clear();
        let mut f = ryu::Buffer::new();
        line.push_str(f.format(k as f64 * 0.01));
        for &v in row {
            line.push(',');
            line.push_str(f.format(v));
        }
        line.push('\n');
        out.write_all(line.as_bytes()).unwrap();
        if (k + 1) % 200 == 0 {
            out.flush().unwrap();
        }
    }
    out.flush().unwrap();
}

fn now(path: &Path, names: &[String], rows: &[Vec<f64>]) {
    let mut r = CsvRecorder::create(path, names).unwrap();
    for (k, row) in rows.iter().enumerate() {
        r.write_row(k as f64 * 0.01, row).unwrap();
    }
    r.finish().unwrap();
}

fn parse(path: &Path) -> Vec<u64> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .flat_map(|l| {
            l.split(',')
                .map(|s| s.parse::<f64>().unwrap().to_bits())
                .collect::<Vec<_>>()
        })
        .collect()
}

fn main() {
    let rounds: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(15);
    let names: Vec<String> = (0..COLUMNS).map(|j| format!("plant.variable_{j}")).collect();
    let rows: Vec<Vec<f64>> = (0..ROWS)
        .map(|k| {
            (0..COLUMNS)
                .map(|j| {
                    let t = k as f64 * 0.01;
                    (t * (1.0 + j as f64 * 0.37)).sin() * 10f64.powi(j as i32 % 9 - 3) + 1.0 / 3.0
                })
                .collect()
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("before.csv"), dir.path().join("now.csv"));
    let values = (ROWS * (COLUMNS + 1)) as f64;
    let mut times = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        let t = Instant::now();
        before(&a, &names, &rows);
        times.0.push(t.elapsed().as_secs_f64() * 1e9 / values);
        let t = Instant::now();
        now(&b, &names, &rows);
        times.1.push(t.elapsed().as_secs_f64() * 1e9 / values);
    }
    assert_eq!(parse(&a), parse(&b), "both files hold the same float64 bits");
    let expected: Vec<u64> = rows
        .iter()
        .enumerate()
        .flat_map(|(k, r)| std::iter::once((k as f64 * 0.01).to_bits()).chain(r.iter().map(|v| v.to_bits())))
        .collect();
    assert_eq!(
        parse(&b),
        expected,
        "the file holds the values written, bit for bit"
    );
    let stats = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v[0])
    };
    let (bm, bmin) = stats(&mut times.0);
    let (nm, nmin) = stats(&mut times.1);
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "{ROWS} rows x {} values, {rounds} rounds (load average {}):",
        COLUMNS + 1,
        load.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    );
    println!("  before (ryu, String per row, BufWriter): median {bm:.1} ns/value, min {bmin:.1}");
    println!("  now (zmij in place, one write per 64 KiB): median {nm:.1} ns/value, min {nmin:.1}");
    println!("  file size {} bytes", std::fs::metadata(&b).unwrap().len());
}
