//! The builds of the shipped binaries on an x86_64 Linux host, one [`CrossTarget`] per platform:
//! `linux64` ([`LINUX64`], x86_64 Linux), `aarch64-linux` ([`AARCH64_LINUX`]) and `win64`
//! ([`WIN64`], `x86_64-pc-windows-gnu`).
//!
//! **The Linux binaries load on glibc 2.17.** Linked by the build machine's gcc, a `.so` binds
//! to the newest version of each glibc symbol that machine has (Debian 12: GLIBC_2.34, for
//! `pthread_key_create` & co.), and no older glibc loads it. Both Linux targets are therefore
//! linked by zig (PyPI's `ziglang`) through `cargo-zigbuild` (PyPI), with the targets
//! `x86_64-unknown-linux-gnu.2.17` and `aarch64-unknown-linux-gnu.2.17`: zig links against the
//! glibc 2.17 symbol stubs it ships, whatever glibc the build machine has. `scripts/setup_zig.sh`
//! installs both into `.venv-zig/` (idempotent). The compiler is unchanged, so the machine code
//! of the model is too: only the link differs (`cargo xtask glibc-audit` checks the result).
//!
//! **The compilers.** `linux64` is built by the rustup toolchain that runs xtask (its std for
//! x86_64 Linux is prebuilt). rustup cannot add targets on this machine, and Debian ships no
//! prebuilt std for aarch64 or Windows that its rustc could use, so those two use Debian's Rust
//! toolchain (`rustc-web`, `cargo-web`, with the std sources from `rust-web-src`), which compiles
//! std for the target from source (`-Zbuild-std`, allowed on a stable compiler by
//! `RUSTC_BOOTSTRAP=1`), in a target directory of their own (`target/aarch64-linux`,
//! `target/win64`): another compiler's artifacts must not mix with the host's, and std is built
//! once there and shared by every later build. win64 is linked by MinGW-w64's gcc.

use std::path::PathBuf;

use anyhow::{Context, bail};

use crate::paths::{repo_root, target_dir};
use crate::platform::Platform;
use crate::run::{cargo_program, command_line, run};

const DEBIAN_CARGO: &str = "/usr/bin/cargo";
const DEBIAN_RUSTC: &str = "/usr/bin/rustc";

/// Which Rust toolchain compiles a target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Compiler {
    /// The rustup toolchain that runs xtask, with its prebuilt std.
    Rustup,
    /// Debian's, with std compiled from its sources (`-Zbuild-std`).
    DebianBuildStd,
}

/// What links a target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Linker {
    /// The target's gcc (`CARGO_TARGET_<TRIPLE>_LINKER`).
    Gcc(&'static str),
    /// zig through `cargo zigbuild --target <this>` (a triple with a glibc version suffix).
    Zig(&'static str),
}

/// One build target: where it builds, with what, and what it leaves.
pub struct CrossTarget {
    pub platform: Platform,
    /// The Rust target triple.
    pub triple: &'static str,
    /// The folder under `target/` of its builds; `None`: the workspace's target directory itself.
    pub dir: Option<&'static str>,
    pub compiler: Compiler,
    pub linker: Linker,
    /// The C compiler of the FMI 3.0 C test host for this platform (never shipped).
    pub gcc: &'static str,
    /// The rustflags of the target (`CARGO_TARGET_<TRIPLE>_RUSTFLAGS`).
    pub rustflags: &'static str,
    pub setup_scripts: &'static [&'static str],
}

/// The setup script of the zig linker.
pub const SETUP_ZIG: &str = "scripts/setup_zig.sh";

pub const LINUX64: CrossTarget = CrossTarget {
    platform: Platform::X86_64Linux,
    triple: "x86_64-unknown-linux-gnu",
    dir: None,
    compiler: Compiler::Rustup,
    linker: Linker::Zig("x86_64-unknown-linux-gnu.2.17"),
    gcc: "gcc",
    rustflags: "",
    setup_scripts: &[SETUP_ZIG],
};

pub const WIN64: CrossTarget = CrossTarget {
    platform: Platform::X86_64Windows,
    triple: "x86_64-pc-windows-gnu",
    dir: Some("win64"),
    compiler: Compiler::DebianBuildStd,
    linker: Linker::Gcc("x86_64-w64-mingw32-gcc"),
    gcc: "x86_64-w64-mingw32-gcc",
    // No link time in the PE header, and the raw-dylib import libraries made without the path
    // of rustc's temporary folder (scripts/dlltool-deterministic.sh, named bare and found on
    // the PATH, where the build puts scripts/: rustc runs in std's source folder for std and in
    // the workspace root for ours, so a relative path fails, and an absolute one would put the
    // checkout path into the flags): the same sources give the same DLL bytes in any checkout
    // and target directory.
    rustflags: "-C link-arg=-Wl,--no-insert-timestamp -C dlltool=dlltool-deterministic.sh",
    setup_scripts: &["scripts/setup_windows_toolchain.sh"],
};

pub const AARCH64_LINUX: CrossTarget = CrossTarget {
    platform: Platform::Aarch64Linux,
    triple: "aarch64-unknown-linux-gnu",
    dir: Some("aarch64-linux"),
    compiler: Compiler::DebianBuildStd,
    linker: Linker::Zig("aarch64-unknown-linux-gnu.2.17"),
    gcc: "aarch64-linux-gnu-gcc",
    // The GNU build-id is a hash of the contents: the ELF is reproducible as it is.
    rustflags: "",
    // The Debian toolchain (and the aarch64 gcc and qemu of the tests), then zig.
    setup_scripts: &["scripts/setup_aarch64_toolchain.sh", SETUP_ZIG],
};

/// The target that builds `platform` on this (x86_64 Linux) host, if any.
pub fn of(platform: Platform) -> Option<&'static CrossTarget> {
    [&LINUX64, &WIN64, &AARCH64_LINUX]
        .into_iter()
        .find(|t| t.platform == platform)
}

/// The zig tool venv's `bin/` (`scripts/setup_zig.sh`): `cargo-zigbuild`, and the Python that
/// runs `python -m ziglang`, where cargo-zigbuild looks for zig.
pub fn zig_bin_dir() -> PathBuf {
    repo_root().join(".venv-zig").join("bin")
}

/// The fault FMU's libraries that the tests ship to FMI hosts (FMI 3.0, `tests/fault-fmu/export-fmi3`,
/// for both Linux targets), as built by `cargo xtask fmi3-check`.
pub fn fault_fmu_outputs() -> anyhow::Result<Vec<(&'static str, PathBuf)>> {
    Ok(vec![
        (
            "the FMI 3.0 fault FMU, x86_64-linux",
            LINUX64.output("fault_fmu3"),
        ),
        (
            "the FMI 3.0 fault FMU, aarch64-linux",
            AARCH64_LINUX.output("fault_fmu3"),
        ),
    ])
}

impl CrossTarget {
    /// The build's own target directory.
    pub fn target_root(&self) -> PathBuf {
        match self.dir {
            Some(dir) => target_dir().join(dir),
            None => target_dir(),
        }
    }

    /// Where the build leaves the library of `identifier` (`<id>.dll`, `lib<id>.so`).
    pub fn output(&self, identifier: &str) -> PathBuf {
        let file = match self.platform.library_extension() {
            "dll" => format!("{identifier}.dll"),
            ext => format!("lib{identifier}.{ext}"),
        };
        self.output_program(&file)
    }

    /// Where the build leaves the program (or any file) `name`.
    pub fn output_program(&self, name: &str) -> PathBuf {
        self.target_root().join(self.triple).join("release").join(name)
    }

    /// Installs the toolchain if missing (idempotent), then builds `packages` in one cargo
    /// invocation (std and the shared crates are compiled once for all of them).
    pub fn build(&self, packages: &[&str]) -> anyhow::Result<()> {
        let args: Vec<&str> = packages.iter().flat_map(|p| ["-p", *p]).collect();
        self.build_args(&args)
    }

    /// Installs the toolchain if missing, then `cargo build --release --target <triple> <args>`
    /// (`cargo zigbuild` for a zig-linked target).
    pub fn build_args(&self, extra: &[&str]) -> anyhow::Result<()> {
        for script in self.setup_scripts {
            run("bash", &[script])?;
        }
        let target = self.target_root();
        let env_triple = self.triple.to_uppercase().replace('-', "_");
        let cargo = match self.compiler {
            Compiler::Rustup => cargo_program(),
            Compiler::DebianBuildStd => DEBIAN_CARGO.to_owned(),
        };
        let (program, mut args) = match self.linker {
            Linker::Gcc(_) => (cargo.clone(), vec!["build", "--release", "--target", self.triple]),
            Linker::Zig(zig_target) => (
                zig_bin_dir()
                    .join("cargo-zigbuild")
                    .to_string_lossy()
                    .into_owned(),
                vec!["zigbuild", "--release", "--target", zig_target],
            ),
        };
        if self.compiler == Compiler::DebianBuildStd {
            args.push("-Zbuild-std=std,panic_unwind");
        }
        args.extend(extra);
        let mut cmd = std::process::Command::new(&program);
        cmd.args(&args)
            .current_dir(repo_root())
            .env_remove("RUSTFLAGS")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .env("CARGO_TARGET_DIR", &target)
            .env(format!("CARGO_TARGET_{env_triple}_RUSTFLAGS"), self.rustflags);
        match self.compiler {
            Compiler::Rustup => {
                cmd.env("CARGO", &cargo);
            }
            Compiler::DebianBuildStd => {
                // The rustup toolchain that runs xtask must not leak into Debian's cargo.
                cmd.env_remove("RUSTUP_TOOLCHAIN")
                    .env("CARGO", DEBIAN_CARGO)
                    .env("RUSTC", DEBIAN_RUSTC)
                    .env("RUSTC_BOOTSTRAP", "1");
            }
        }
        // scripts/ holds the tools the rustflags name bare (dlltool-deterministic.sh).
        let mut dirs = vec![repo_root().join("scripts")];
        match self.linker {
            Linker::Gcc(gcc) => {
                cmd.env(format!("CARGO_TARGET_{env_triple}_LINKER"), gcc);
            }
            Linker::Zig(_) => {
                // cargo-zigbuild runs zig as `python3 -m ziglang` from the PATH: the tool venv's.
                dirs.push(zig_bin_dir());
            }
        }
        let path = std::env::var_os("PATH").unwrap_or_default();
        dirs.extend(std::env::split_paths(&path));
        cmd.env("PATH", std::env::join_paths(dirs).context("joining PATH")?);
        let toolchain = match self.compiler {
            Compiler::Rustup => "rustup's toolchain",
            Compiler::DebianBuildStd => "Debian's toolchain",
        };
        let shown = format!(
            "{} ({toolchain}, {})",
            command_line(&program, &args),
            target.display()
        );
        println!("$ {shown}");
        let started = std::time::Instant::now();
        let status = cmd
            .status()
            .map_err(|e| anyhow::anyhow!("could not start `{shown}`: {e}"))?;
        if !status.success() {
            bail!("`{shown}` failed ({status})");
        }
        println!(
            "{} build: {:.0} s",
            self.platform.fmi3_tuple(),
            started.elapsed().as_secs_f64()
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_target_leaves_its_platforms_library() {
        assert!(
            WIN64
                .output("m")
                .ends_with("win64/x86_64-pc-windows-gnu/release/m.dll")
        );
        assert!(
            AARCH64_LINUX
                .output("m")
                .ends_with("aarch64-linux/aarch64-unknown-linux-gnu/release/libm.so")
        );
        assert_eq!(
            LINUX64.output("m"),
            target_dir().join("x86_64-unknown-linux-gnu/release/libm.so")
        );
        assert_eq!(
            of(Platform::Aarch64Linux).map(|t| t.triple),
            Some("aarch64-unknown-linux-gnu")
        );
        assert!(of(Platform::X86_64Darwin).is_none());
    }

    /// Seen to fail with LINUX64 linked by `Linker::Gcc("gcc")` (the binaries of the old build,
    /// which need GLIBC_2.34; `cargo xtask glibc-audit` names them).
    #[test]
    fn both_linux_targets_link_against_glibc_2_17() {
        for t in [&LINUX64, &AARCH64_LINUX] {
            let Linker::Zig(zig_target) = t.linker else {
                panic!("{} is not linked by zig", t.triple);
            };
            assert_eq!(zig_target.strip_suffix(".2.17"), Some(t.triple));
        }
        assert_eq!(crate::glibc_audit::GLIBC_FLOOR, (2, 17));
    }
}
