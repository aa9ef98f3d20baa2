//! The platforms an FMU carries a binary for are [`fmi_platform::Platform`], the type the master
//! loads by; this module adds what packaging needs of them: the FMI 2.0 folder (every platform
//! `cargo xtask package` accepts has one), which of them this host can build, and where a host
//! build leaves its library.
//!
//! On Linux, `cargo xtask package` builds `linux64` natively and `win64` and `aarch64-linux` with
//! cross toolchains ([`crate::cross`]); on macOS and Windows it builds the host's own binary
//! (`darwin64`, `win64`).

use std::path::PathBuf;

use anyhow::anyhow;
pub use fmi_platform::Platform;

use crate::paths::target_dir;

/// `--platform NAME`: an FMI 2.0 folder name (`linux64`, `win64`, `darwin64`) or an FMI 3.0
/// tuple: of a platform that has an FMI 2.0 folder, or `aarch64-linux` (FMI 3.0 archives only).
pub fn parse(name: &str) -> Result<Platform, String> {
    match name.parse::<Platform>() {
        Ok(Platform::Aarch64Linux) => Ok(Platform::Aarch64Linux),
        _ => parse_fmi2(name),
    }
}

/// An FMI 2.0 folder name (`linux64`, `win64`, `darwin64`) or an FMI 3.0 tuple of a platform
/// that has one.
pub fn parse_fmi2(name: &str) -> Result<Platform, String> {
    let p: Platform = name
        .parse()
        .map_err(|e: fmi_platform::UnknownPlatform| e.to_string())?;
    match p.fmi2_folder() {
        Some(_) => Ok(p),
        None => Err(format!(
            "FMI 2.0 names no binaries folder for {}: the FMUs are FMI 2.0, so they cannot carry one",
            p.fmi3_tuple()
        )),
    }
}

/// What packaging asks of a platform.
pub trait Packaging: Sized {
    /// The folder under `binaries/` (FMI 2.0 §2.1.10).
    fn fmi_name(self) -> &'static str;
    /// The library's file name inside the FMU: `<modelIdentifier>.<so|dll|dylib>`.
    fn fmu_library_name(self, identifier: &str) -> String;
    /// Where a host build (plain `cargo build --release`) leaves the cdylib of `identifier`.
    fn host_build_output(self, identifier: &str) -> PathBuf;
}

impl Packaging for Platform {
    fn fmi_name(self) -> &'static str {
        self.fmi2_folder()
            .expect("xtask accepts only platforms with an FMI 2.0 folder (parse_fmi2, host)")
    }

    fn fmu_library_name(self, identifier: &str) -> String {
        self.library_file(identifier)
    }

    fn host_build_output(self, identifier: &str) -> PathBuf {
        let file = match self.library_extension() {
            "dll" => format!("{identifier}.dll"),
            ext => format!("lib{identifier}.{ext}"),
        };
        target_dir().join("release").join(file)
    }
}

/// The platforms of `platforms` that FMI 2.0 archives can carry (those with an FMI 2.0 folder).
pub fn fmi2_only(platforms: &[Platform]) -> Vec<Platform> {
    platforms
        .iter()
        .copied()
        .filter(|p| p.fmi2_folder().is_some())
        .collect()
}

/// The platform this xtask runs on, if an FMI 2.0 FMU can carry a binary for it.
pub fn host() -> anyhow::Result<Platform> {
    let host = Platform::host()?;
    parse_fmi2(host.fmi3_tuple()).map_err(|e| anyhow!("this host: {e}"))
}

/// What `cargo xtask package` builds without `--platform`: the host's binary, and on Linux
/// also win64 and aarch64-linux (cross-built; aarch64-linux goes into the FMI 3.0 archives only,
/// FMI 2.0 names no folder for it).
pub fn default_set() -> anyhow::Result<Vec<Platform>> {
    let host = host()?;
    Ok(if host == Platform::X86_64Linux {
        vec![
            Platform::X86_64Linux,
            Platform::X86_64Windows,
            Platform::Aarch64Linux,
        ]
    } else {
        vec![host]
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seen to fail with `parse` delegating to `parse_fmi2` alone (aarch64-linux refused).
    #[test]
    fn aarch64_linux_is_a_package_platform_for_fmi3_only() {
        assert_eq!(parse("aarch64-linux"), Ok(Platform::Aarch64Linux));
        assert_eq!(parse("linux64"), Ok(Platform::X86_64Linux));
        assert!(parse("aarch64-darwin").is_ok() && parse("linux32").is_err());
        assert!(parse_fmi2("aarch64-linux").is_err());
        let all = [
            Platform::X86_64Linux,
            Platform::X86_64Windows,
            Platform::Aarch64Linux,
        ];
        assert_eq!(fmi2_only(&all), [Platform::X86_64Linux, Platform::X86_64Windows]);
    }
}
