//! Test helper: a child process that does not finish within its time limit is killed, and the
//! call fails with an error naming the command, the limit and what the child printed so far,
//! instead of the test waiting forever.
//!
//! ```no_run
//! use child_timeout::CommandExt;
//! let out = std::process::Command::new("harness").arg("--version").timed_output().unwrap();
//! assert!(out.status.success());
//! ```
//!
//! The default limit is [`DEFAULT_LIMIT`]; `CHILD_TIMEOUT_SECS` in the environment overrides it
//! (a slow machine, a debugger).

use std::io::{self, Read};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::Duration;

use wait_timeout::ChildExt;

/// Five minutes: well above any single child of the test suite (the slowest, valgrind over the
/// FMU lifecycle, takes under a minute), well below CI's limit.
pub const DEFAULT_LIMIT: Duration = Duration::from_secs(300);

/// [`DEFAULT_LIMIT`], or `CHILD_TIMEOUT_SECS` seconds when that is set to a positive number.
pub fn default_limit() -> Duration {
    std::env::var("CHILD_TIMEOUT_SECS")
        .ok()
        .and_then(|s| s.trim().parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0)
        .map_or(DEFAULT_LIMIT, Duration::from_secs_f64)
}

/// `Command::output` and `Command::status` with a time limit.
pub trait CommandExt {
    /// Like [`Command::output`] (stdin closed, stdout and stderr captured), but a child still
    /// running after [`default_limit`] is killed and the result is an error of kind
    /// [`io::ErrorKind::TimedOut`] naming the command.
    fn timed_output(&mut self) -> io::Result<Output>;
    /// [`CommandExt::timed_output`] with an explicit limit.
    fn timed_output_within(&mut self, limit: Duration) -> io::Result<Output>;
}

impl CommandExt for Command {
    fn timed_output(&mut self) -> io::Result<Output> {
        self.timed_output_within(default_limit())
    }

    fn timed_output_within(&mut self, limit: Duration) -> io::Result<Output> {
        let what = describe(self);
        let mut child = self
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| io::Error::new(e.kind(), format!("cannot start {what}: {e}")))?;
        // Read both pipes while waiting, so that a child printing a lot never blocks on a full
        // pipe (which would look like a hang).
        let stdout = drain(child.stdout.take());
        let stderr = drain(child.stderr.take());
        match wait_or_kill(&mut child, &what, limit) {
            Ok(status) => Ok(Output {
                status,
                stdout: stdout.recv().unwrap_or_default(),
                stderr: stderr.recv().unwrap_or_default(),
            }),
            Err(e) => {
                // A grandchild may still hold the pipe open: what was printed so far, briefly.
                let stderr = stderr.recv_timeout(Duration::from_secs(2)).unwrap_or_default();
                Err(io::Error::new(
                    e.kind(),
                    format!("{e}\n--- its stderr ---\n{}", String::from_utf8_lossy(&stderr)),
                ))
            }
        }
    }
}

/// Wait for a spawned child for at most `limit`; past that, kill it and return a
/// [`io::ErrorKind::TimedOut`] error naming `what`.
pub fn wait_or_kill(child: &mut Child, what: &str, limit: Duration) -> io::Result<ExitStatus> {
    match child.wait_timeout(limit)? {
        Some(status) => Ok(status),
        None => {
            // Kill, then reap, so that no zombie is left; an error here means it just ended.
            let _ = child.kill();
            let _ = child.wait();
            Err(io::Error::new(
                io::ErrorKind::TimedOut,
                format!(
                    "{what} did not finish within {:.0} s: killed (a hang; CHILD_TIMEOUT_SECS \
                     sets the limit)",
                    limit.as_secs_f64()
                ),
            ))
        }
    }
}

fn describe(cmd: &Command) -> String {
    let mut s = format!("`{}", cmd.get_program().to_string_lossy());
    for a in cmd.get_args() {
        s.push(' ');
        s.push_str(&a.to_string_lossy());
    }
    s.push('`');
    s
}

/// All of a pipe, read on a thread of its own, delivered once it closes.
fn drain(pipe: Option<impl Read + Send + 'static>) -> Receiver<Vec<u8>> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut buf = Vec::new();
        if let Some(mut p) = pipe {
            let _ = p.read_to_end(&mut buf);
        }
        let _ = tx.send(buf);
    });
    rx
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    #[test]
    fn a_child_that_finishes_gives_its_output() {
        let out = Command::new("sh")
            .args(["-c", "echo out; echo err >&2; exit 3"])
            .timed_output_within(Duration::from_secs(60))
            .unwrap();
        assert_eq!(out.status.code(), Some(3));
        assert_eq!(out.stdout, b"out\n");
        assert_eq!(out.stderr, b"err\n");
    }

    #[test]
    fn a_hanging_child_is_killed_and_named() {
        let t0 = Instant::now();
        let e = Command::new("sh")
            .args(["-c", "echo started >&2; exec sleep 60"])
            .timed_output_within(Duration::from_millis(500))
            .unwrap_err();
        assert!(t0.elapsed() < Duration::from_secs(30), "{:?}", t0.elapsed());
        assert_eq!(e.kind(), io::ErrorKind::TimedOut);
        let msg = e.to_string();
        assert!(msg.contains("`sh -c echo started >&2; exec sleep 60`"), "{msg}");
        assert!(msg.contains("killed") && msg.contains("started"), "{msg}");
    }

    #[test]
    fn a_child_that_cannot_start_is_named() {
        let e = Command::new("/nonexistent/program").timed_output().unwrap_err();
        assert!(e.to_string().contains("/nonexistent/program"), "{e}");
    }
}

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
