//! Test-only FMI 2.0 Co-Simulation FMUs written in C against the raw ABI (`c/*.c`, compiled by
//! `build.rs`), each with a hand-written `modelDescription.xml` (`xml/*.xml`), as a tool other
//! than ours would ship them. They check the harness as a general master, against fmpy:
//!
//! | FMU | what it exercises |
//! |---|---|
//! | [`FALLING_BALL`] | the FMU ends the simulation: fmi2Discard + fmi2Terminated at the impact time |
//! | [`ALL_TYPES`] | Integer, Boolean, Enumeration and String outputs and parameters |
//! | [`FEEDTHROUGH`] | Real/Integer/Boolean inputs and an output that depends on them directly |
//! | [`STIFF_DECAY`] | steps longer than `max_step` are discarded without terminating |
//!
//! The FMI 3.0 ones ([`ALL_FMI3`], `c/*3.c` on `c/fmu3_common.h`, `fmiVersion="3.0"`):
//!
//! | FMU | what it exercises |
//! |---|---|
//! | [`ALL_TYPES3`] | every FMI 3.0 scalar type as parameter, input and output: wrap-around, > 2^53 |
//! | [`FALLING_BALL3`] | terminateSimulation = true with lastSuccessfulTime = the impact time |
//! | [`EARLY_RETURN3`] | earlyReturn at an internal event, only if earlyReturnAllowed |
//! | [`DISCARD3`] | steps longer than `max_step` return fmi3Discard without terminating |
//!
//! [`TestFmu::write`] packages one into a real `.fmu` (byte-reproducible: fixed order and
//! timestamps); `cargo xtask package` writes the FMI 2.0 ones to `target/test-fmu/` and the
//! FMI 3.0 ones to `target/test-fmu/fmi3/`.

use std::io::Write;
use std::path::Path;

use anyhow::Context;

/// One test FMU: its model identifier, compiled binary and model description.
#[derive(Debug, Clone, Copy)]
pub struct TestFmu {
    pub identifier: &'static str,
    /// The shared object compiled by the build script.
    pub binary: &'static str,
    pub model_description: &'static str,
    /// The archive's folder for the Linux binary: `linux64` (FMI 2.0) or `x86_64-linux` (FMI 3.0).
    pub binary_dir: &'static str,
}

macro_rules! test_fmu {
    ($name:ident, $id:literal) => {
        test_fmu!($name, $id, "linux64");
    };
    ($name:ident, $id:literal, $dir:literal) => {
        pub const $name: TestFmu = TestFmu {
            identifier: $id,
            binary: concat!(env!("OUT_DIR"), "/", $id, ".so"),
            model_description: include_str!(concat!("../xml/", $id, ".xml")),
            binary_dir: $dir,
        };
    };
}

test_fmu!(FALLING_BALL, "falling_ball");
test_fmu!(ALL_TYPES, "all_types");
test_fmu!(FEEDTHROUGH, "feedthrough");
test_fmu!(STIFF_DECAY, "stiff_decay");
test_fmu!(ALL_TYPES3, "all_types3", "x86_64-linux");
test_fmu!(FALLING_BALL3, "falling_ball3", "x86_64-linux");
test_fmu!(EARLY_RETURN3, "early_return3", "x86_64-linux");
test_fmu!(DISCARD3, "discard3", "x86_64-linux");

/// A broken build of [`STIFF_DECAY`] whose fmi2DoStep returns fmi2Pending (an asynchronous step)
/// although its description does not declare canRunAsynchronuously; fmi2CancelStep succeeds.
/// Not in [`ALL`]: for the harness's test of an undeclared fmi2Pending.
pub const STIFF_DECAY_PENDING: TestFmu = TestFmu {
    identifier: "stiff_decay",
    binary: concat!(env!("OUT_DIR"), "/stiff_decay_pending.so"),
    model_description: include_str!("../xml/stiff_decay.xml"),
    binary_dir: "linux64",
};

/// [`STIFF_DECAY_PENDING`] whose fmi2CancelStep returns fmi2Error ("the step cannot be cancelled").
pub const STIFF_DECAY_PENDING_CANCEL_FAILS: TestFmu = TestFmu {
    identifier: "stiff_decay",
    binary: concat!(env!("OUT_DIR"), "/stiff_decay_pending_cancel_fails.so"),
    model_description: include_str!("../xml/stiff_decay.xml"),
    binary_dir: "linux64",
};

/// A broken build of [`STIFF_DECAY`] whose fmi2DoStep returns fmi2Fatal; any call after that
/// aborts the process (the standard allows none). Not in [`ALL`].
pub const STIFF_DECAY_FATAL: TestFmu = TestFmu {
    identifier: "stiff_decay",
    binary: concat!(env!("OUT_DIR"), "/stiff_decay_fatal.so"),
    model_description: include_str!("../xml/stiff_decay.xml"),
    binary_dir: "linux64",
};

/// A build of [`STIFF_DECAY`] whose every fmi2DoStep also sleeps 20 ms of wall time: longer than
/// a 10 ms communication step, so a real-time master must report every step late. Not in [`ALL`].
pub const STIFF_DECAY_SLOW: TestFmu = TestFmu {
    identifier: "stiff_decay",
    binary: concat!(env!("OUT_DIR"), "/stiff_decay_slow.so"),
    model_description: include_str!("../xml/stiff_decay.xml"),
    binary_dir: "linux64",
};

/// Every FMI 2.0 test FMU.
pub const ALL: &[TestFmu] = &[FALLING_BALL, ALL_TYPES, FEEDTHROUGH, STIFF_DECAY];

/// Every FMI 3.0 test FMU (Co-Simulation).
pub const ALL_FMI3: &[TestFmu] = &[ALL_TYPES3, FALLING_BALL3, EARLY_RETURN3, DISCARD3];

impl TestFmu {
    /// Write `<dir>/<identifier>.fmu`; returns its path.
    pub fn write(&self, dir: &Path) -> anyhow::Result<std::path::PathBuf> {
        let path = dir.join(format!("{}.fmu", self.identifier));
        self.write_with(&path, self.model_description)?;
        Ok(path)
    }

    /// Write the FMU to `path` with another model description (tests that change a capability
    /// flag: the binary is the same).
    pub fn write_with(&self, path: &Path, model_description: &str) -> anyhow::Result<()> {
        let binary = std::fs::read(self.binary).with_context(|| format!("reading {}", self.binary))?;
        let file = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let mut z = zip::ZipWriter::new(file);
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default());
        z.start_file("modelDescription.xml", options)?;
        z.write_all(model_description.as_bytes())?;
        z.start_file(
            format!("binaries/{}/{}.so", self.binary_dir, self.identifier),
            options.unix_permissions(0o755),
        )?;
        z.write_all(&binary)?;
        z.finish()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_binary_was_built_and_every_description_names_its_identifier() {
        for f in ALL.iter().chain(ALL_FMI3) {
            assert!(Path::new(f.binary).is_file(), "{} missing", f.binary);
            assert!(
                f.model_description
                    .contains(&format!("modelIdentifier=\"{}\"", f.identifier)),
                "{}",
                f.identifier
            );
        }
    }

    #[test]
    fn packaging_is_reproducible() {
        let a = tempfile_dir("a");
        let b = tempfile_dir("b");
        for f in ALL.iter().chain(ALL_FMI3) {
            let x = std::fs::read(f.write(&a).unwrap()).unwrap();
            let y = std::fs::read(f.write(&b).unwrap()).unwrap();
            assert_eq!(x, y, "{}", f.identifier);
        }
        let _ = std::fs::remove_dir_all(a);
        let _ = std::fs::remove_dir_all(b);
    }

    #[test]
    fn fmi3_descriptions_say_3_0_and_the_binary_folder_is_the_fmi3_tuple() {
        for f in ALL_FMI3 {
            assert!(
                f.model_description.contains("fmiVersion=\"3.0\""),
                "{}",
                f.identifier
            );
            assert_eq!(f.binary_dir, "x86_64-linux", "{}", f.identifier);
        }
        for f in ALL {
            assert!(
                f.model_description.contains("fmiVersion=\"2.0\""),
                "{}",
                f.identifier
            );
        }
    }

    fn tempfile_dir(tag: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("foreign-fmus-{}-{tag}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }
}

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
