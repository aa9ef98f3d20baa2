//! `cargo xtask package`: release-build the cdylibs for every platform asked for (by default the
//! host's and, on Linux, win64: [`crate::platform::default_set`]), render each `modelDescription.xml`
//! from its table (host-side), write the documentation, and zip everything into
//! `target/fmu/<id>.fmu` with one `binaries/<platform>/` folder per platform.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::cross;
use crate::fmus::{self, Fmu};
use crate::paths::{repo_root, target_dir};
use crate::platform::{self, Packaging, Platform};
use crate::run::cargo;
use harness::zip_writer::{Entry, write_zip};

/// Where the packaged FMUs go: `<target>/fmu` (`target/fmu` unless `CARGO_TARGET_DIR` is set).
pub fn fmu_dir() -> PathBuf {
    target_dir().join("fmu")
}

/// Where the quick host-only packaging of `cargo xtask paper` and `sweep` goes:
/// `<target>/fmu-host` (only the host's binary in each archive). Never [`fmu_dir`]: that one
/// always holds the full archives of `cargo xtask package`, whatever ran since.
pub fn host_fmu_dir() -> PathBuf {
    target_dir().join("fmu-host")
}

/// Packages the host's binaries only into [`host_fmu_dir`] (no cross build) for a study to run
/// on; returns the `.ssp` there, which the study is pointed at with `--system`.
pub fn package_host_only() -> anyhow::Result<PathBuf> {
    let dir = host_fmu_dir();
    package(&dir, &[platform::host()?])?;
    Ok(dir.join(SSP_FILE_NAME))
}

/// The closed loop's file name in a packaging directory.
pub const SSP_FILE_NAME: &str = "ehra_closed_loop.ssp";

/// `harness_args` with `--system <ssp>` in front, unless they name a system already.
pub fn with_system(ssp: &Path, harness_args: &[String]) -> Vec<String> {
    if harness_args
        .iter()
        .any(|a| a == "--system" || a.starts_with("--system="))
    {
        return harness_args.to_vec();
    }
    let mut args = vec!["--system".to_string(), ssp.to_string_lossy().into_owned()];
    args.extend(harness_args.iter().cloned());
    args
}

/// Where the test-only FMUs (`tests/foreign-fmus`, [`fmus::test_only`]) go: `<target>/test-fmu`
/// (not shipped).
pub fn test_fmu_dir() -> PathBuf {
    target_dir().join("test-fmu")
}

/// Writes the test-only FMUs into `dir`: those of `tests/foreign-fmus` (C, compiled by that
/// crate's build script when xtask is built; for `tests/python/test_simulate_vs_fmpy.py`; the
/// FMI 3.0 ones into `dir/fmi3/`, for `tests/python/test_fmi3_foreign.py`) and the
/// Rust ones of [`fmus::test_only`] (built here for `platforms`; the Model Exchange tests).
pub fn package_test_fmus(dir: &Path, platforms: &[Platform]) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    for f in foreign_fmus::ALL {
        let path = f.write(dir)?;
        println!("packaged {} (test only)", path.display());
        written.push(path);
    }
    // The FMI 3.0 ones (x86_64-linux only) in <dir>/fmi3/.
    let fmi3_dir = dir.join("fmi3");
    std::fs::create_dir_all(&fmi3_dir).with_context(|| format!("creating {}", fmi3_dir.display()))?;
    for f in foreign_fmus::ALL_FMI3 {
        let path = f.write(&fmi3_dir)?;
        println!("packaged {} (test only)", path.display());
        written.push(path);
    }
    let mut platforms = platform::fmi2_only(platforms);
    platforms.sort();
    platforms.dedup();
    let rust_fmus = fmus::test_only();
    let packages: Vec<&str> = rust_fmus.iter().map(|f| f.cdylib_package).collect();
    for &p in &platforms {
        build(p, &packages)?;
    }
    for f in &rust_fmus {
        let path = dir.join(f.fmu_file_name());
        write_fmu(f, &platforms, &path)?;
        println!("packaged {} (test only)", path.display());
        written.push(path);
    }
    Ok(written)
}

/// Builds the cdylibs for `platforms` and writes every FMU into `out_dir`. Returns the written
/// paths.
pub fn package(out_dir: &Path, platforms: &[Platform]) -> anyhow::Result<Vec<PathBuf>> {
    let fmus = fmus::all();
    if fmus.is_empty() {
        bail!("no FMUs are registered in xtask/src/fmus.rs");
    }
    let mut all_platforms = platforms.to_vec();
    all_platforms.sort();
    all_platforms.dedup();
    // aarch64-linux has no FMI 2.0 folder: the FMI 2.0 archives stay as they were.
    let platforms = platform::fmi2_only(&all_platforms);
    let packages: Vec<&str> = fmus.iter().map(|f| f.cdylib_package).collect();
    for &p in &platforms {
        build(p, &packages)?;
    }
    let mut written = Vec::new();
    for f in &fmus {
        let path = out_dir.join(f.fmu_file_name());
        write_fmu(f, &platforms, &path)?;
        println!("packaged {}", path.display());
        written.push(path);
    }
    written.push(closed_loop_ssp(out_dir)?);
    // The FMI 3.0 archives of the same models, in <out_dir>/fmi3/, and their closed loop beside
    // them (<out_dir>/fmi3/ehra_closed_loop.ssp: the same system, bindings and connections).
    written.extend(crate::fmi3::package(&out_dir.join("fmi3"), &all_platforms)?);
    written.push(closed_loop_ssp(&out_dir.join("fmi3"))?);
    Ok(written)
}

/// The SSP 1.0 file of the paper's closed loop, `<out_dir>/ehra_closed_loop.ssp` (the two FMUs
/// and their connections), written by the harness after both FMUs. The scenarios refer to the
/// FMI 2.0 one; `harness paper --system target/fmu/fmi3/ehra_closed_loop.ssp` runs the FMI 3.0 one.
fn closed_loop_ssp(out_dir: &Path) -> anyhow::Result<PathBuf> {
    let ssp = out_dir.join(SSP_FILE_NAME);
    ehra_study::closed_loop::write_closed_loop_ssp(
        &out_dir.join("ehra_plant.fmu"),
        &out_dir.join("ehra_controller.fmu"),
        &ssp,
    )
    .with_context(|| format!("writing {}", ssp.display()))?;
    println!("packaged {}", ssp.display());
    Ok(ssp)
}

/// Release-builds `packages` (cdylibs) for one platform: on x86_64 Linux with the platform's
/// [`cross::CrossTarget`] (linux64, win64, aarch64-linux), elsewhere the host's own binary with
/// the host's cargo.
pub fn build(platform: Platform, packages: &[&str]) -> anyhow::Result<()> {
    // One cargo invocation per FMU: cargo unifies the features of everything one invocation
    // builds, and the controller's nalgebra turns on num-traits' `std`, with which the plant's
    // normal sampler (rand_distr, through num-traits) would call the platform's exp/ln instead
    // of libm's, and the binaries would no longer be bit-identical across platforms (the Wine
    // check's import test catches it). Each FMU gets exactly its own dependency graph.
    let host = platform::host()?;
    // On x86_64 Linux every platform has its target (linux64 too: linked by zig against
    // glibc 2.17); elsewhere the host's own cargo builds the host's binary.
    match (host, cross::of(platform)) {
        (Platform::X86_64Linux, Some(target)) => {
            for p in packages {
                target.build(&[p])?;
            }
            Ok(())
        }
        _ if platform == host => {
            for p in packages {
                cargo(&["build", "--release", "-p", p])?;
            }
            Ok(())
        }
        _ => {
            bail!("cannot build the {platform} binary on this {host} host: package with `--platform {host}`")
        }
    }
}

/// The harness programs ([`crate::glibc_audit::HARNESS_PROGRAMS`]: `harness` and the study's
/// `harness-paper`, `harness-sweep`, `harness-write-ssp`) in release; returns their folder. On
/// x86_64 Linux they are linked by zig against glibc 2.17 ([`cross::LINUX64`]), as the FMUs are.
pub fn build_harness_programs() -> anyhow::Result<PathBuf> {
    let args = ["-p", "harness", "-p", "ehra-study", "--bins"];
    if platform::host()? == Platform::X86_64Linux {
        cross::LINUX64.build_args(&args)?;
        return Ok(cross::LINUX64.output_program(""));
    }
    let mut all = vec!["build", "--release"];
    all.extend(args);
    cargo(&all)?;
    Ok(target_dir().join("release"))
}

/// The built shared library of an FMU for one platform.
fn library_path(f: &Fmu, platform: Platform) -> anyhow::Result<PathBuf> {
    cross_or_host_output(platform, f.identifier)
}

/// Where the build of `platform` leaves the library `identifier`: the host build's folder for
/// the host, the cross build's for a cross target.
pub fn cross_or_host_output(platform: Platform, identifier: &str) -> anyhow::Result<PathBuf> {
    let host = platform::host()?;
    match (host, cross::of(platform)) {
        (Platform::X86_64Linux, Some(target)) => Ok(target.output(identifier)),
        _ if platform == host => Ok(platform.host_build_output(identifier)),
        _ => bail!("no build for {platform} on this {host} host"),
    }
}

/// The entries of one `.fmu`, in their fixed order: the description, one binary per platform
/// (in [`Platform`] order), the documentation.
pub fn fmu_entries(f: &Fmu, platforms: &[Platform]) -> anyhow::Result<Vec<Entry>> {
    let info = f.model_info()?;
    let xml = model_description::render(info)
        .map_err(|e| anyhow::anyhow!("{}: {e}", f.identifier))
        .context("rendering modelDescription.xml")?;
    let mut binaries = Vec::new();
    for &p in platforms {
        let lib = library_path(f, p)?;
        let data = std::fs::read(&lib)
            .with_context(|| format!("reading {} (is `{}` a cdylib?)", lib.display(), f.cdylib_package))?;
        binaries.push(Entry {
            path: format!(
                "binaries/{}/{}",
                p.fmi_name(),
                p.fmu_library_name(info.model_identifier)
            ),
            data,
            executable: true,
            stored: false,
        });
    }
    let sources = f.doc_sources();
    let doc_path = sources
        .iter()
        .map(|s| repo_root().join(s))
        .find(|p| p.is_file())
        .with_context(|| {
            format!(
                "{} has no hand-written documentation (equations, assumptions): write {} or {}",
                f.identifier, sources[0], sources[1]
            )
        })?;
    let hand_written =
        std::fs::read_to_string(&doc_path).with_context(|| format!("reading {}", doc_path.display()))?;
    let binary_paths: Vec<&str> = binaries.iter().map(|b| b.path.as_str()).collect();
    let html = crate::docs::index_html(info, &binary_paths, Some(&hand_written));
    let mut entries = vec![Entry {
        path: "modelDescription.xml".into(),
        data: xml.into_bytes(),
        executable: false,
        stored: false,
    }];
    entries.extend(binaries);
    entries.push(Entry {
        path: "documentation/index.html".into(),
        data: html.into_bytes(),
        executable: false,
        stored: false,
    });
    Ok(entries)
}

fn write_fmu(f: &Fmu, platforms: &[Platform], out: &Path) -> anyhow::Result<()> {
    write_zip(&fmu_entries(f, platforms)?, out).with_context(|| format!("writing {}", out.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seen failing with `host_fmu_dir` returning `target_dir().join("fmu")` (what `paper` and
    /// `sweep` packaged into before): the host-only archives would replace the full ones.
    #[test]
    fn host_only_packaging_never_writes_into_the_full_packages_folder() {
        let (full, host) = (fmu_dir(), host_fmu_dir());
        assert_ne!(full, host);
        assert!(
            !host.starts_with(&full) && !full.starts_with(&host),
            "{} vs {}",
            host.display(),
            full.display()
        );
        let ssp = host.join(SSP_FILE_NAME);
        assert!(!ssp.starts_with(&full));
    }

    #[test]
    fn the_study_is_pointed_at_the_host_only_system_unless_told_otherwise() {
        let ssp = host_fmu_dir().join(SSP_FILE_NAME);
        let args = with_system(&ssp, &["--only".into(), "S1".into()]);
        assert_eq!(
            args[..2],
            ["--system".to_string(), ssp.to_string_lossy().into_owned()]
        );
        assert_eq!(args[2..], ["--only", "S1"]);
        for own in [
            vec!["--system".to_string(), "x.ssp".into()],
            vec!["--system=x.ssp".into()],
        ] {
            assert_eq!(with_system(&ssp, &own), own);
        }
    }
}
