//! The C hosts, against the standard's FMI headers from the pinned fmpy (`fmi-headers`): the
//! FMI 2.0 one (`tests/wine/fmu_host.c`) built twice, with gcc for Linux and with MinGW-w64 as a
//! Windows program; the FMI 3.0 one (`tests/wine/fmi3_host.c`) three times, for x86_64 Linux,
//! Windows and aarch64 Linux (`aarch64-linux-gnu-gcc`, run under qemu-aarch64).

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, ensure};
use child_timeout::CommandExt;

use crate::cross::AARCH64_LINUX;
use crate::paths::repo_root;
use crate::win64::MINGW_GCC;

pub(super) struct Hosts {
    pub(super) linux: PathBuf,
    pub(super) windows: PathBuf,
}

/// Compiles the C host for both platforms and the stand-in DLL next to the Windows one.
pub(super) fn build_hosts(work: &Path) -> anyhow::Result<Hosts> {
    let source = repo_root().join("tests/wine/fmu_host.c");
    let standin = repo_root().join("tests/wine/bcryptprimitives_standin.c");
    let linux = work.join("linux64").join("fmu_host");
    let windows = work.join("win64").join("fmu_host.exe");
    let headers = fmi_headers::include_dir(&repo_root()).map_err(anyhow::Error::msg)?;
    let include = format!("-I{}", headers.display());
    for dir in ["linux64", "win64"] {
        std::fs::create_dir_all(work.join(dir))?;
    }
    compile(
        "gcc",
        &[
            path_arg(&source),
            include.clone(),
            "-O2".into(),
            "-Wall".into(),
            "-Werror".into(),
            "-o".into(),
            path_arg(&linux),
            "-ldl".into(),
        ],
    )?;
    compile(
        MINGW_GCC,
        &[
            path_arg(&source),
            include.clone(),
            "-O2".into(),
            "-Wall".into(),
            "-Werror".into(),
            "-static".into(),
            "-o".into(),
            path_arg(&windows),
        ],
    )?;
    compile(
        MINGW_GCC,
        &[
            path_arg(&standin),
            "-O2".into(),
            "-Wall".into(),
            "-Werror".into(),
            "-shared".into(),
            "-o".into(),
            path_arg(&work.join("win64").join("bcryptprimitives.dll")),
            "-ladvapi32".into(),
        ],
    )?;
    Ok(Hosts { linux, windows })
}

pub(super) struct Fmi3Hosts {
    pub(super) linux: PathBuf,
    pub(super) windows: PathBuf,
    pub(super) aarch64: PathBuf,
}

/// Compiles the FMI 3.0 host for x86_64 Linux, Windows (next to the bcryptprimitives stand-in
/// that [`build_hosts`] put in `<work>/win64`) and aarch64 Linux.
pub(super) fn build_fmi3_hosts(work: &Path) -> anyhow::Result<Fmi3Hosts> {
    let source = path_arg(&repo_root().join("tests/wine/fmi3_host.c"));
    let headers = fmi_headers::include_dir(&repo_root()).map_err(anyhow::Error::msg)?;
    let include = format!("-I{}", headers.display());
    let hosts = Fmi3Hosts {
        linux: work.join("linux64").join("fmi3_host"),
        windows: work.join("win64").join("fmi3_host.exe"),
        aarch64: work.join("aarch64-linux").join("fmi3_host"),
    };
    for dir in ["linux64", "win64", "aarch64-linux"] {
        std::fs::create_dir_all(work.join(dir))?;
    }
    // -ffp-contract=off: GCC's default for GNU C (`fast`) fuses the Euler update
    // `x += h * dx` into one fused multiply-add where the processor has one (every aarch64; not
    // x86_64 without -mfma), and the aarch64 ME trace was then 1 ULP off in theta from row 1 on
    // (0xbeefec0effaf6a2c against 0xbeefec0effaf6a2b). The host must do what the x86_64 builds
    // do: a rounded product, then a rounded sum. (Rust never contracts, so the FMUs need nothing.)
    let common = [
        source,
        include,
        "-O2".into(),
        "-ffp-contract=off".into(),
        "-Wall".into(),
        "-Werror".into(),
    ];
    let with = |extra: &[&str], out: &Path| {
        let mut args = common.to_vec();
        args.extend(["-o".to_owned(), path_arg(out)]);
        args.extend(extra.iter().map(|s| s.to_string()));
        args
    };
    compile("gcc", &with(&["-ldl"], &hosts.linux))?;
    compile(MINGW_GCC, &with(&["-static"], &hosts.windows))?;
    compile(AARCH64_LINUX.gcc, &with(&["-ldl"], &hosts.aarch64))?;
    Ok(hosts)
}

pub(super) fn compile(compiler: &str, args: &[String]) -> anyhow::Result<()> {
    // Under a time limit (child-timeout's, 300 s by default): a compiler never hangs the check.
    let out = Command::new(compiler)
        .args(args)
        .timed_output()
        .with_context(|| format!("running {compiler}"))?;
    ensure!(
        out.status.success(),
        "{compiler} {} failed ({}):\n{}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    Ok(())
}

pub(super) fn path_arg(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// A library path as the Windows host sees it: Wine maps `/` to drive `Z:`.
pub(super) fn dll_arg(p: &Path) -> String {
    format!("Z:{}", p.to_string_lossy().replace('/', "\\"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wine_paths_are_on_drive_z() {
        assert_eq!(
            dll_arg(Path::new("/work/target/x.dll")),
            "Z:\\work\\target\\x.dll"
        );
    }
}
