//! Cross-building the cdylibs on an x86_64 Linux host: for Windows (`x86_64-pc-windows-gnu`,
//! [`WIN64`]) and for 64-bit ARM Linux (`aarch64-unknown-linux-gnu`, [`AARCH64_LINUX`]).
//!
//! rustup cannot add targets on this machine, and Debian ships no prebuilt std for either
//! target that its rustc could use, so each build uses Debian's Rust toolchain (`rustc-web`,
//! `cargo-web`, with the std sources from `rust-web-src`), which compiles std for the target from
//! source (`-Zbuild-std`, allowed on a stable compiler by `RUSTC_BOOTSTRAP=1`), and the target's
//! gcc as the linker (MinGW-w64's, `gcc-aarch64-linux-gnu`). A setup script per target installs
//! all of it when missing. Each target has its own target directory (`target/win64`,
//! `target/aarch64-linux`): another compiler's artifacts must not mix with the host's, and std
//! is built once there and shared by every later build.

use std::path::PathBuf;

use anyhow::bail;

use crate::paths::target_dir;
use crate::platform::Platform;
use crate::run::{command_line, run};

const DEBIAN_CARGO: &str = "/usr/bin/cargo";
const DEBIAN_RUSTC: &str = "/usr/bin/rustc";

/// One cross target: where it builds, with what, and what it leaves.
pub struct CrossTarget {
    pub platform: Platform,
    /// The Rust target triple.
    pub triple: &'static str,
    /// The folder under `target/` of its builds.
    pub dir: &'static str,
    /// The C compiler that links (and compiles the C test host).
    pub gcc: &'static str,
    /// The rustflags of the target (`CARGO_TARGET_<TRIPLE>_RUSTFLAGS`).
    pub rustflags: &'static str,
    pub setup_script: &'static str,
}

pub const WIN64: CrossTarget = CrossTarget {
    platform: Platform::X86_64Windows,
    triple: "x86_64-pc-windows-gnu",
    dir: "win64",
    gcc: "x86_64-w64-mingw32-gcc",
    // No link time in the PE header: the same sources give the same DLL bytes.
    rustflags: "-C link-arg=-Wl,--no-insert-timestamp",
    setup_script: "scripts/setup_windows_toolchain.sh",
};

pub const AARCH64_LINUX: CrossTarget = CrossTarget {
    platform: Platform::Aarch64Linux,
    triple: "aarch64-unknown-linux-gnu",
    dir: "aarch64-linux",
    gcc: "aarch64-linux-gnu-gcc",
    // The GNU build-id is a hash of the contents: the ELF is reproducible as it is.
    rustflags: "",
    setup_script: "scripts/setup_aarch64_toolchain.sh",
};

/// The cross target that builds `platform` on this (x86_64 Linux) host, if any.
pub fn of(platform: Platform) -> Option<&'static CrossTarget> {
    [&WIN64, &AARCH64_LINUX]
        .into_iter()
        .find(|t| t.platform == platform)
}

impl CrossTarget {
    /// The cross build's own target directory.
    pub fn target_root(&self) -> PathBuf {
        target_dir().join(self.dir)
    }

    /// Where the cross build leaves the library of `identifier` (`<id>.dll`, `lib<id>.so`).
    pub fn output(&self, identifier: &str) -> PathBuf {
        let file = match self.platform.library_extension() {
            "dll" => format!("{identifier}.dll"),
            ext => format!("lib{identifier}.{ext}"),
        };
        self.target_root().join(self.triple).join("release").join(file)
    }

    /// Installs the toolchain if missing (idempotent), then builds `packages` in one cargo
    /// invocation (std and the shared crates are compiled once for all of them).
    pub fn build(&self, packages: &[&str]) -> anyhow::Result<()> {
        run("bash", &[self.setup_script])?;
        let mut args = vec![
            "build",
            "--release",
            "--target",
            self.triple,
            "-Zbuild-std=std,panic_unwind",
        ];
        for p in packages {
            args.extend(["-p", p]);
        }
        let target = self.target_root();
        let env_triple = self.triple.to_uppercase().replace('-', "_");
        let mut cmd = std::process::Command::new(DEBIAN_CARGO);
        cmd.args(&args)
            .current_dir(crate::paths::repo_root())
            // The rustup toolchain that runs xtask must not leak into Debian's cargo.
            .env_remove("RUSTUP_TOOLCHAIN")
            .env_remove("CARGO")
            .env_remove("RUSTFLAGS")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .env("RUSTC", DEBIAN_RUSTC)
            .env("RUSTC_BOOTSTRAP", "1")
            .env("CARGO_TARGET_DIR", &target)
            .env(format!("CARGO_TARGET_{env_triple}_LINKER"), self.gcc)
            .env(format!("CARGO_TARGET_{env_triple}_RUSTFLAGS"), self.rustflags);
        let shown = format!(
            "{} (Debian's toolchain, {})",
            command_line(DEBIAN_CARGO, &args),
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
        println!("{} build: {:.0} s", self.dir, started.elapsed().as_secs_f64());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_cross_target_leaves_its_platforms_library() {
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
            of(Platform::Aarch64Linux).map(|t| t.triple),
            Some("aarch64-unknown-linux-gnu")
        );
        assert!(of(Platform::X86_64Linux).is_none());
    }
}
