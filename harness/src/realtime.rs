//! Pacing a run to the wall clock (`harness run --real-time`) and stopping it on Ctrl-C.
//!
//! The master loop ([`crate::run::Stepper::run_paced`]) calls a [`Pace`] before each
//! communication point t_k. [`Pacer`] makes it wait for that point's **absolute** deadline
//!
//! d_k = w_0 + (t_k − t_0) / F (+ the whole periods given up after an overrun with
//! [`Overrun::Skip`]),
//!
//! where w_0 is the wall time of the first point and F the real-time factor (1: wall time =
//! simulated time; 10: ten times faster). Each deadline is computed from w_0, never from the
//! previous wake-up, so the error of one sleep does not carry over to the next: no drift
//! accumulates.
//!
//! The **lateness** of point k is how long after d_k the loop went on with it: the wake-up
//! delay of the operating system when the step before it finished in time, or the time by
//! which that step overran its deadline (an **overrun**: the step before the point finished
//! after d_k). Its distribution (p50, p99, p99.9, max) is kept in an HDR histogram with 3
//! significant digits; [`RealTimeReport`] is what `harness run` prints and writes beside the CSV.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use hdrhistogram::Histogram;
use serde::Serialize;

/// What the loop does when a communication point is reached after its deadline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Overrun {
    /// Go on at once; the later deadlines stay where they were (the loop catches up).
    Continue,
    /// Go on at once and give up the whole periods missed: the later deadlines move back by
    /// them, so the loop does not rush to catch up (the achieved factor falls below the target).
    /// Simulated time is never skipped: every step is computed.
    Skip,
    /// Stop the run there, as a failed run (`*.incomplete.csv`), naming the late point.
    Fail,
}

/// `--real-time`, `--real-time-factor`, `--real-time-spin`, `--overrun`.
#[derive(Debug, Clone, Copy)]
pub struct RealTime {
    /// Simulated seconds per wall-clock second (> 0).
    pub factor: f64,
    /// Sleep until [`SPIN_WINDOW`] before a deadline, then spin (busy-wait) to it.
    pub spin: bool,
    pub overrun: Overrun,
}

impl RealTime {
    /// Checks the factor: a positive finite number.
    pub fn new(factor: f64, spin: bool, overrun: Overrun) -> Result<Self> {
        if !(factor.is_finite() && factor > 0.0) {
            bail!(
                "--real-time-factor must be a positive number (1 = wall time equals simulated time), not {factor}"
            );
        }
        Ok(Self {
            factor,
            spin,
            overrun,
        })
    }
}

/// With `--real-time-spin`, the last part of each wait is spent spinning, not sleeping.
pub const SPIN_WINDOW: Duration = Duration::from_micros(100);

/// Called by the master loop before each communication point t_k (k = 0..=N); an error stops
/// the run there, like a failed FMU call (nothing of point k is recorded).
pub trait Pace {
    fn at_point(&mut self, k: u64, t: f64) -> Result<()>;
}

/// No pacing, no interruption.
#[derive(Debug, Default)]
pub struct NoPace;

impl Pace for NoPace {
    #[inline]
    fn at_point(&mut self, _k: u64, _t: f64) -> Result<()> {
        Ok(())
    }
}

/// Set by the Ctrl-C handler ([`install_interrupt_handler`]).
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Installs a Ctrl-C (SIGINT) handler that asks the run to stop at its next communication point;
/// a second Ctrl-C exits at once (for a step that does not return). Returns the flag the loop
/// reads. Installing it twice in one process is harmless.
pub fn install_interrupt_handler() -> &'static AtomicBool {
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            eprintln!("harness: interrupted again, exiting at once");
            std::process::exit(130);
        }
    });
    &INTERRUPTED
}

/// The first late point.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct LatePoint {
    /// The communication point reached late (the step before it, from t_{k−1}, overran).
    pub point: u64,
    /// Its simulated time t_k in s.
    pub t: f64,
    /// How late it was reached, in s.
    pub late_s: f64,
}

/// The lateness distribution in s.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Lateness {
    pub p50: f64,
    pub p99: f64,
    pub p99_9: f64,
    pub max: f64,
}

/// What a paced run measured: printed at its end and written beside the CSV as JSON.
#[derive(Debug, Clone, Serialize)]
pub struct RealTimeReport {
    pub real_time_factor: f64,
    pub spin: bool,
    pub overrun_policy: Overrun,
    /// Communication points the loop went through (for a complete run: the CSV's rows).
    pub points: u64,
    /// Steps between them (points − 1).
    pub steps: u64,
    /// Points reached after their deadline.
    pub overruns: u64,
    pub first_overrun: Option<LatePoint>,
    /// The lateness of the points after the first (which sets the clock).
    pub lateness_s: Lateness,
    /// The least time to spare: the deadline minus the time the step before a point finished
    /// (negative: an overrun).
    pub min_slack_s: f64,
    /// Simulated time from the first point to the last, in s.
    pub simulated_s: f64,
    /// Wall time from the first point to the last, in s.
    pub wall_s: f64,
    /// simulated_s / wall_s.
    pub achieved_real_time_factor: f64,
}

/// The [`Pace`] of `harness run`: Ctrl-C at every point; with [`RealTime`], waiting for each
/// point's deadline and measuring its lateness. Allocates nothing after [`Pacer::new`].
pub struct Pacer {
    real_time: Option<RealTime>,
    interrupt: Option<&'static AtomicBool>,
    /// The communication step h in s.
    step: f64,
    /// w_0, t_0 and k_0 of the first point.
    origin: Option<(Instant, f64, u64)>,
    /// Whole periods given up by [`Overrun::Skip`].
    slipped: Duration,
    last: Option<(Instant, f64)>,
    points: u64,
    overruns: u64,
    first_overrun: Option<LatePoint>,
    min_slack_ns: i128,
    /// Lateness in ns.
    lateness: Histogram<u64>,
}

/// The largest lateness the histogram resolves (larger values count as this).
const MAX_LATENESS_NS: u64 = 3_600_000_000_000;

impl Pacer {
    /// Paced by `real_time` (none: only Ctrl-C), for a plan of step `step` s; stops at the next
    /// point once `interrupt` is set.
    pub fn new(real_time: Option<RealTime>, step: f64, interrupt: Option<&'static AtomicBool>) -> Self {
        Self {
            real_time,
            interrupt,
            step,
            origin: None,
            slipped: Duration::ZERO,
            last: None,
            points: 0,
            overruns: 0,
            first_overrun: None,
            min_slack_ns: i128::MAX,
            lateness: Histogram::new_with_max(MAX_LATENESS_NS, 3).expect("valid histogram bounds"),
        }
    }

    /// The measurements, once the run is over (none without `--real-time`).
    pub fn report(&self) -> Option<RealTimeReport> {
        let rt = self.real_time?;
        let secs = |ns: u64| ns as f64 * 1e-9;
        let h = &self.lateness;
        let (simulated_s, wall_s) = match (self.origin, self.last) {
            (Some((w0, t0, _)), Some((w, t))) => (t - t0, (w - w0).as_secs_f64()),
            _ => (0.0, 0.0),
        };
        Some(RealTimeReport {
            real_time_factor: rt.factor,
            spin: rt.spin,
            overrun_policy: rt.overrun,
            points: self.points,
            steps: self.points.saturating_sub(1),
            overruns: self.overruns,
            first_overrun: self.first_overrun,
            lateness_s: Lateness {
                p50: secs(h.value_at_quantile(0.5)),
                p99: secs(h.value_at_quantile(0.99)),
                p99_9: secs(h.value_at_quantile(0.999)),
                max: secs(h.max()),
            },
            min_slack_s: if self.min_slack_ns == i128::MAX {
                0.0
            } else {
                self.min_slack_ns as f64 * 1e-9
            },
            simulated_s,
            wall_s,
            achieved_real_time_factor: if wall_s > 0.0 { simulated_s / wall_s } else { 0.0 },
        })
    }

    /// The wall-clock length of `n` steps.
    fn span(&self, rt: &RealTime, n: u64) -> Duration {
        Duration::from_secs_f64(n as f64 * self.step / rt.factor)
    }
}

/// Sleep (and with `spin`, spin the last [`SPIN_WINDOW`]) until `deadline`; returns the wake-up.
fn wait_until(deadline: Instant, spin: bool) -> Instant {
    let now = Instant::now();
    if spin {
        if let Some(rest) = deadline.checked_duration_since(now) {
            if rest > SPIN_WINDOW {
                std::thread::sleep(rest - SPIN_WINDOW);
            }
        }
        loop {
            let now = Instant::now();
            if now >= deadline {
                return now;
            }
            std::hint::spin_loop();
        }
    }
    if let Some(rest) = deadline.checked_duration_since(now) {
        std::thread::sleep(rest);
    }
    Instant::now()
}

impl Pace for Pacer {
    fn at_point(&mut self, k: u64, t: f64) -> Result<()> {
        if let Some(flag) = self.interrupt {
            if flag.load(Ordering::Relaxed) {
                bail!("interrupted (Ctrl-C) before the communication point t = {t} s (point {k})");
            }
        }
        let Some(rt) = self.real_time else {
            return Ok(());
        };
        let now = Instant::now();
        let Some((w0, _, k0)) = self.origin else {
            self.origin = Some((now, t, k));
            self.last = Some((now, t));
            self.points = 1;
            return Ok(());
        };
        self.points += 1;
        let deadline = w0 + self.span(&rt, k - k0) + self.slipped;
        let slack = if now <= deadline {
            (deadline - now).as_nanos() as i128
        } else {
            -((now - deadline).as_nanos() as i128)
        };
        self.min_slack_ns = self.min_slack_ns.min(slack);
        let went_on = if now > deadline {
            let late = now - deadline;
            self.overruns += 1;
            if self.first_overrun.is_none() {
                self.first_overrun = Some(LatePoint {
                    point: k,
                    t,
                    late_s: late.as_secs_f64(),
                });
            }
            match rt.overrun {
                Overrun::Continue => {}
                Overrun::Skip => {
                    let period = self.span(&rt, 1).as_nanos().max(1);
                    let missed = late.as_nanos().div_ceil(period);
                    self.slipped += Duration::from_nanos((missed * period) as u64);
                }
                Overrun::Fail => {
                    self.lateness.saturating_record(late.as_nanos() as u64);
                    self.last = Some((now, t));
                    bail!(
                        "real-time overrun: communication point {k} (t = {t} s) was reached {:.3} ms after its deadline \
                         (the step from t = {} s took longer than its {:.3} ms of wall time; --overrun fail)",
                        late.as_secs_f64() * 1e3,
                        t - self.step,
                        self.span(&rt, 1).as_secs_f64() * 1e3
                    );
                }
            }
            now
        } else {
            wait_until(deadline, rt.spin)
        };
        self.lateness
            .saturating_record(went_on.saturating_duration_since(deadline).as_nanos() as u64);
        self.last = Some((went_on, t));
        Ok(())
    }
}

impl RealTimeReport {
    /// One paragraph for the terminal.
    pub fn summary(&self) -> String {
        let us = |s: f64| s * 1e6;
        let first = match &self.first_overrun {
            Some(p) => format!(
                " (first: point {} at t = {} s, {:.3} ms late)",
                p.point,
                p.t,
                p.late_s * 1e3
            ),
            None => String::new(),
        };
        format!(
            "real time x{}: {} points, lateness p50 {:.1} us, p99 {:.1} us, p99.9 {:.1} us, max {:.1} us; \
             {} overruns{first}; achieved factor {:.4} ({:.3} s simulated in {:.3} s)",
            self.real_time_factor,
            self.points,
            us(self.lateness_s.p50),
            us(self.lateness_s.p99),
            us(self.lateness_s.p99_9),
            us(self.lateness_s.max),
            self.overruns,
            self.achieved_real_time_factor,
            self.simulated_s,
            self.wall_s
        )
    }
}

/// Where the report of a run writing `csv` goes: `x.csv` → `x.realtime.json`.
pub fn report_path(csv: &std::path::Path) -> std::path::PathBuf {
    let stem = csv
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem = stem.strip_suffix(".incomplete").unwrap_or(&stem);
    csv.with_file_name(format!("{stem}.realtime.json"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_factor_is_refused_by_name() {
        for f in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = RealTime::new(f, false, Overrun::Continue).unwrap_err();
            assert!(e.to_string().contains("--real-time-factor"), "{e}");
        }
    }

    #[test]
    fn the_report_sits_beside_the_csv() {
        assert_eq!(
            report_path(std::path::Path::new("out/run.csv")),
            std::path::Path::new("out/run.realtime.json")
        );
        assert_eq!(
            report_path(std::path::Path::new("run.incomplete.csv")),
            std::path::Path::new("run.realtime.json")
        );
    }
}
