//! The archives are byte-reproducible from any checkout path and any target directory
//! (`cargo xtask test`, step "reproducible packaging").
//!
//! The check copies the sources of this checkout (every file git tracks or would track:
//! `git ls-files --cached --others --exclude-standard`, modification times kept) to
//! `<target>/reproducibility/checkout/`, and runs that copy's own `cargo xtask package` with the
//! target directory `<target>/reproducibility/target/`: a different source path and a different
//! target directory, so any absolute path that reached a binary or an archive shows up as a
//! difference. Every archive that packaging writes (`fmu/`, `fmu/fmi3/`, `test-fmu/`) must equal
//! the one of this checkout byte for byte. The second target directory is kept between runs
//! (std of the cross targets and the registry crates are compiled once); the copy is made afresh
//! each time, with the sources' modification times, so cargo rebuilds only what changed.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail, ensure};

use crate::package::{fmu_dir, test_fmu_dir};
use crate::paths::{repo_root, target_dir};
use crate::run::{cargo_program, command_line};

/// The files of the checkout at `root` that a copy needs, relative to it, sorted.
fn source_files(root: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let out = Command::new("git")
        .args(["ls-files", "-z", "--cached", "--others", "--exclude-standard"])
        .current_dir(root)
        .output()
        .context("running git ls-files (the check copies the checkout's files)")?;
    ensure!(
        out.status.success(),
        "git ls-files in {} failed: {}",
        root.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let mut files: Vec<PathBuf> = out
        .stdout
        .split(|b| *b == 0)
        .filter(|name| !name.is_empty())
        .map(|name| PathBuf::from(String::from_utf8_lossy(name).into_owned()))
        // A tracked file deleted in the working tree is not part of it.
        .filter(|name| root.join(name).is_file())
        .collect();
    files.sort();
    Ok(files)
}

/// Copies `files` (relative to `from`) into `to`, keeping each file's modification time.
fn copy_tree(from: &Path, files: &[PathBuf], to: &Path) -> anyhow::Result<()> {
    for name in files {
        let (src, dst) = (from.join(name), to.join(name));
        if let Some(parent) = dst.parent() {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::copy(&src, &dst)
            .with_context(|| format!("copying {} to {}", src.display(), dst.display()))?;
        let modified = std::fs::metadata(&src)?.modified()?;
        std::fs::File::options()
            .write(true)
            .open(&dst)?
            .set_modified(modified)
            .with_context(|| format!("setting the modification time of {}", dst.display()))?;
    }
    Ok(())
}

/// Every file under `dir`, relative to it, sorted.
fn files_under(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for entry in std::fs::read_dir(&d).with_context(|| format!("listing {}", d.display()))? {
            let path = entry?.path();
            if path.is_dir() {
                todo.push(path);
            } else {
                out.push(path.strip_prefix(dir).context("under its folder")?.to_path_buf());
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Compares every archive under `second` with its namesake under `first`; returns how many
/// were compared, failing at the first that differs or is missing.
pub fn compare_dirs(first: &Path, second: &Path) -> anyhow::Result<usize> {
    let names = files_under(second)?;
    ensure!(
        !names.is_empty(),
        "the second packaging wrote nothing into {}",
        second.display()
    );
    for name in &names {
        let (a, b) = (first.join(name), second.join(name));
        let x = std::fs::read(&a)
            .with_context(|| format!("reading {} (run `cargo xtask package`)", a.display()))?;
        let y = std::fs::read(&b)?;
        if x != y {
            let at = x
                .iter()
                .zip(&y)
                .position(|(p, q)| p != q)
                .unwrap_or(x.len().min(y.len()));
            bail!(
                "not reproducible: {} ({} bytes) and {} ({} bytes) differ from byte {at} on",
                a.display(),
                x.len(),
                b.display(),
                y.len()
            );
        }
        println!("reproducible: {} ({} bytes)", a.display(), x.len());
    }
    Ok(names.len())
}

/// The check (see the module documentation). The archives of this checkout must be packaged.
pub fn run() -> anyhow::Result<()> {
    let root = repo_root();
    let work = target_dir().join("reproducibility");
    let checkout = work.join("checkout");
    let second_target = work.join("target");
    ensure!(
        !second_target.starts_with(&checkout),
        "the second target directory must lie outside the copy"
    );
    let _ = std::fs::remove_dir_all(&checkout);
    let files = source_files(&root)?;
    copy_tree(&root, &files, &checkout)?;
    println!(
        "reproducibility: {} files copied to {}; packaging there into {}",
        files.len(),
        checkout.display(),
        second_target.display()
    );
    let cargo = cargo_program();
    let args = ["run", "--quiet", "--package", "xtask", "--", "package"];
    let started = std::time::Instant::now();
    let status = Command::new(&cargo)
        .args(args)
        .current_dir(&checkout)
        .env("CARGO_TARGET_DIR", &second_target)
        .env_remove("CARGO_MANIFEST_DIR")
        .status()
        .with_context(|| format!("running {}", command_line(&cargo, &args)))?;
    ensure!(
        status.success(),
        "`{}` in {} failed ({status})",
        command_line(&cargo, &args),
        checkout.display()
    );
    println!(
        "reproducibility: second build and packaging {:.0} s",
        started.elapsed().as_secs_f64()
    );
    let mut compared = compare_dirs(&fmu_dir(), &second_target.join("fmu"))?;
    compared += compare_dirs(&test_fmu_dir(), &second_target.join("test-fmu"))?;
    println!(
        "reproducibility: {compared} archives equal byte for byte, built from {} and from {}",
        root.display(),
        checkout.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seen to fail with `compare_dirs` comparing the file names only (the changed byte passed).
    #[test]
    fn a_changed_or_missing_archive_is_named() {
        let dir = std::env::temp_dir().join(format!("xtask-repro-{}", std::process::id()));
        let (a, b) = (dir.join("a"), dir.join("b"));
        for d in [&a, &b] {
            std::fs::create_dir_all(d.join("fmi3")).unwrap();
        }
        std::fs::write(a.join("x.fmu"), b"PK same").unwrap();
        std::fs::write(b.join("x.fmu"), b"PK same").unwrap();
        std::fs::write(a.join("fmi3/y.fmu"), b"PK one").unwrap();
        std::fs::write(b.join("fmi3/y.fmu"), b"PK two").unwrap();
        let err = compare_dirs(&a, &b).unwrap_err().to_string();
        assert!(err.contains("y.fmu") && err.contains("from byte 3"), "{err}");
        std::fs::write(b.join("fmi3/y.fmu"), b"PK one").unwrap();
        assert_eq!(compare_dirs(&a, &b).unwrap(), 2);
        std::fs::write(b.join("z.fmu"), b"PK").unwrap();
        let err = format!("{:#}", compare_dirs(&a, &b).unwrap_err());
        assert!(err.contains("z.fmu"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
