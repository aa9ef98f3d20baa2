//! `cargo xtask glibc-audit`: every Linux binary the project ships loads on glibc 2.17
//! (manylinux2014: RHEL 7 and 8, Ubuntu 20.04, Debian 11, SLES 15 and every later one).
//!
//! For each ELF file ([`shipped_binaries`]: the `.so` files inside every packaged FMU, FMI 2.0
//! and 3.0, x86_64 and aarch64; the fault FMU's; the harness programs; the wheel's extension
//! module) the audit reads with `readelf` (binutils' reads every processor's ELF):
//!
//! - the undefined dynamic symbols and the `GLIBC_x.y` version each binds to (`--dyn-syms`), and
//!   the versions the `.gnu.version_r` section asks the loader for (`-V`): none may be above
//!   [`GLIBC_FLOOR`];
//! - the `DT_NEEDED` libraries (`-d`): only [`SYSTEM_LIBRARIES`].
//!
//! It fails naming every offending file, symbol and version, after checking all of them.

use std::collections::BTreeSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail, ensure};

use crate::package::{fmu_dir, test_fmu_dir};
use crate::paths::{repo_root, target_dir};

/// The newest glibc symbol version a shipped binary may need: 2.17, the floor of manylinux2014
/// (PEP 599) and of Rust's own `*-linux-gnu` targets.
pub const GLIBC_FLOOR: (u32, u32) = (2, 17);

/// The shared libraries a shipped binary may need (`DT_NEEDED`): glibc's own (libc, libm, the
/// dynamic loaders, and the libpthread/libdl/librt that a link against glibc < 2.34 names, where
/// those still were separate libraries) and libgcc_s (the unwinder), all on every glibc system.
pub const SYSTEM_LIBRARIES: &[&str] = &[
    "libc.so.6",
    "libm.so.6",
    "libgcc_s.so.1",
    "ld-linux-x86-64.so.2",
    "ld-linux-aarch64.so.1",
    "libpthread.so.0",
    "libdl.so.2",
    "librt.so.1",
];

/// What one binary needs of the system.
#[derive(Debug, PartialEq)]
pub struct ElfNeeds {
    /// `DT_NEEDED`, in the file's order.
    pub needed: Vec<String>,
    /// The highest `GLIBC_x.y` the file binds to (symbols or version needs), as (x, y).
    pub max_glibc: Option<(u32, u32)>,
    /// The undefined symbols with their glibc version, as `name@GLIBC_x.y`, highest first.
    pub glibc_symbols: Vec<(String, (u32, u32))>,
    /// The glibc versions of `.gnu.version_r`.
    pub version_needs: BTreeSet<(u32, u32)>,
}

impl ElfNeeds {
    /// Everything in this file the floor and the library list forbid, one line each.
    pub fn violations(&self, shown: &str) -> Vec<String> {
        let mut out = Vec::new();
        for (symbol, v) in &self.glibc_symbols {
            if *v > GLIBC_FLOOR {
                out.push(format!(
                    "{shown}: symbol {symbol} needs GLIBC_{}.{} (the floor is GLIBC_{}.{})",
                    v.0, v.1, GLIBC_FLOOR.0, GLIBC_FLOOR.1
                ));
            }
        }
        for v in &self.version_needs {
            let named = self.glibc_symbols.iter().any(|(_, s)| s == v);
            if *v > GLIBC_FLOOR && !named {
                out.push(format!(
                    "{shown}: the version needs (.gnu.version_r) ask for GLIBC_{}.{} (the floor is GLIBC_{}.{})",
                    v.0, v.1, GLIBC_FLOOR.0, GLIBC_FLOOR.1
                ));
            }
        }
        for lib in &self.needed {
            if !SYSTEM_LIBRARIES.contains(&lib.as_str()) {
                out.push(format!(
                    "{shown}: needs {lib} (DT_NEEDED), which is not a system library (allowed: {})",
                    SYSTEM_LIBRARIES.join(", ")
                ));
            }
        }
        if self.needed.is_empty() {
            out.push(format!(
                "{shown}: readelf shows no DT_NEEDED entry (not a dynamic ELF?)"
            ));
        }
        out
    }

    pub fn max_glibc_text(&self) -> String {
        self.max_glibc
            .map_or("none".to_owned(), |(a, b)| format!("GLIBC_{a}.{b}"))
    }
}

/// `GLIBC_2.2.5` → (2, 2); `GLIBC_2.34` → (2, 34); anything else → None.
fn glibc_version(text: &str) -> Option<(u32, u32)> {
    let v = text.strip_prefix("GLIBC_")?;
    let mut parts = v.split('.');
    let major = parts.next()?.parse().ok()?;
    let minor = parts.next().map_or(Some(0), |p| p.parse().ok())?;
    Some((major, minor))
}

/// The undefined symbols of `readelf --dyn-syms -W` output that bind to a glibc version,
/// highest version first (then by name).
pub fn parse_dyn_syms(text: &str) -> Vec<(String, (u32, u32))> {
    let mut out = Vec::new();
    for line in text.lines() {
        // "     1: 0000000000000000     0 FUNC    GLOBAL DEFAULT  UND memcpy@GLIBC_2.14 (2)"
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() < 8 || fields[6] != "UND" {
            continue;
        }
        let Some((name, version)) = fields[7].split_once('@') else {
            continue;
        };
        // As the file names it: `GLIBC_2.2.5`, not the (2, 2) it is compared as.
        let version = version.trim_start_matches('@');
        if let Some(v) = glibc_version(version) {
            out.push((format!("{name}@{version}"), v));
        }
    }
    out.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    out.dedup();
    out
}

/// The glibc versions the `Version needs section` of `readelf -V -W` output names.
pub fn parse_version_needs(text: &str) -> BTreeSet<(u32, u32)> {
    let mut out = BTreeSet::new();
    let mut in_needs = false;
    for line in text.lines() {
        if line.starts_with("Version needs section") {
            in_needs = true;
            continue;
        }
        if line.starts_with("Version ") {
            in_needs = false;
        }
        if !in_needs {
            continue;
        }
        // "  0x0070:   Name: GLIBC_2.14  Flags: none  Version: 2"
        if let Some((_, rest)) = line.split_once("Name: ")
            && let Some(v) = rest.split_whitespace().next().and_then(glibc_version)
        {
            out.insert(v);
        }
    }
    out
}

/// The `Shared library: [name]` entries of `readelf -d` output.
pub fn parse_needed(readelf_d: &str) -> Vec<String> {
    readelf_d
        .lines()
        .filter(|l| l.contains("(NEEDED)"))
        .filter_map(|l| l.split_once('[').and_then(|(_, r)| r.split_once(']')))
        .map(|(name, _)| name.to_owned())
        .collect()
}

fn readelf(args: &[&str], file: &Path) -> anyhow::Result<String> {
    let out = Command::new("readelf")
        .args(args)
        .arg(file)
        .output()
        .context("running readelf (Debian package binutils)")?;
    ensure!(
        out.status.success(),
        "readelf {} {} failed: {}",
        args.join(" "),
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// What the ELF file at `path` needs of the system.
pub fn elf_needs(path: &Path) -> anyhow::Result<ElfNeeds> {
    let needed = parse_needed(&readelf(&["-d", "-W"], path)?);
    let glibc_symbols = parse_dyn_syms(&readelf(&["--dyn-syms", "-W"], path)?);
    let version_needs = parse_version_needs(&readelf(&["-V", "-W"], path)?);
    let max_glibc = glibc_symbols
        .iter()
        .map(|(_, v)| *v)
        .chain(version_needs.iter().copied())
        .max();
    Ok(ElfNeeds {
        needed,
        max_glibc,
        glibc_symbols,
        version_needs,
    })
}

/// One binary to audit: the name it is reported by, and the file holding its bytes.
#[derive(Debug)]
pub struct Binary {
    pub shown: String,
    pub path: PathBuf,
}

/// Every ELF member of the zip archive `archive` (an FMU or a wheel) under `prefix`, unpacked
/// into `scratch`.
fn elf_members(archive: &Path, prefix: &str, scratch: &Path) -> anyhow::Result<Vec<Binary>> {
    let file = std::fs::File::open(archive)
        .with_context(|| format!("opening {} (run `cargo xtask package`)", archive.display()))?;
    let mut zip = zip::ZipArchive::new(file).with_context(|| format!("reading {}", archive.display()))?;
    let stem = archive
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("archive")
        .to_owned();
    let mut out = Vec::new();
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i)?;
        let name = entry
            .name()
            .with_context(|| format!("a member name of {}", archive.display()))?
            .into_owned();
        if !name.starts_with(prefix) || name.ends_with('/') {
            continue;
        }
        let mut data = Vec::new();
        entry.read_to_end(&mut data)?;
        if !data.starts_with(b"\x7fELF") {
            continue;
        }
        let path = scratch.join(&stem).join(&name);
        std::fs::create_dir_all(path.parent().context("a member has a folder")?)?;
        std::fs::write(&path, data)?;
        out.push(Binary {
            shown: format!("{}!{name}", shown_path(archive)),
            path,
        });
    }
    Ok(out)
}

/// `path` relative to the repository root when it is inside it.
fn shown_path(path: &Path) -> String {
    path.strip_prefix(repo_root())
        .unwrap_or(path)
        .display()
        .to_string()
}

/// The harness programs, as `cargo xtask package` builds them (linked against glibc 2.17 by
/// zig, [`crate::cross::LINUX64`]).
pub const HARNESS_PROGRAMS: &[&str] = &["harness", "harness-paper", "harness-sweep", "harness-write-ssp"];

/// Every shipped Linux binary, unpacked into `scratch` where it lives in an archive: the
/// `binaries/` of every FMU in `target/fmu/`, `target/fmu/fmi3/` and `target/test-fmu/` that
/// this project builds (the C FMUs of `tests/foreign-fmus` imitate other exporters and are
/// not ours); the fault FMUs; the harness programs; the `.so` inside every wheel in
/// `target/wheels/`. Fails if one of them is missing.
pub fn shipped_binaries(scratch: &Path) -> anyhow::Result<Vec<Binary>> {
    let mut out = Vec::new();
    let mut archives = Vec::new();
    for f in crate::fmus::all() {
        archives.push(fmu_dir().join(f.fmu_file_name()));
        archives.push(fmu_dir().join("fmi3").join(f.fmu_file_name()));
    }
    for f in crate::fmus::test_only() {
        archives.push(test_fmu_dir().join(f.fmu_file_name()));
    }
    for a in &archives {
        let found = elf_members(a, "binaries/", scratch)?;
        ensure!(!found.is_empty(), "{} carries no Linux binary", a.display());
        out.extend(found);
    }
    for (what, path) in crate::cross::fault_fmu_outputs()? {
        ensure!(path.is_file(), "{} is missing ({what})", path.display());
        out.push(Binary {
            shown: format!("{} ({what})", shown_path(&path)),
            path,
        });
    }
    for program in HARNESS_PROGRAMS {
        let path = crate::cross::LINUX64.output_program(program);
        ensure!(
            path.is_file(),
            "{} is missing (run `cargo xtask package`)",
            path.display()
        );
        out.push(Binary {
            shown: shown_path(&path),
            path,
        });
    }
    let wheels = target_dir().join("wheels");
    let mut found_wheel = false;
    if let Ok(dir) = std::fs::read_dir(&wheels) {
        let mut names: Vec<PathBuf> = dir
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("ehra_harness-") && n.ends_with(".whl"))
            })
            .collect();
        names.sort();
        for wheel in names {
            let found = elf_members(&wheel, "ehra_harness/", scratch)?;
            ensure!(
                !found.is_empty(),
                "{} carries no extension module",
                wheel.display()
            );
            out.extend(found);
            found_wheel = true;
        }
    }
    ensure!(
        found_wheel,
        "no ehra_harness wheel in {} (scripts/setup_venv.sh builds it)",
        wheels.display()
    );
    Ok(out)
}

/// Builds the shipped binaries that `cargo xtask package` does not put into an archive: the
/// FMI 3.0 fault FMU for both Linux targets and the harness programs (both no-ops when built).
pub fn build_unpackaged() -> anyhow::Result<()> {
    for t in [&crate::cross::LINUX64, &crate::cross::AARCH64_LINUX] {
        t.build(&["fault-fmu3"])?;
    }
    crate::package::build_harness_programs()?;
    Ok(())
}

/// Audits `binaries`; prints one line per file and fails naming every violation.
pub fn audit(binaries: &[Binary]) -> anyhow::Result<()> {
    let mut violations = Vec::new();
    for b in binaries {
        let needs = elf_needs(&b.path).with_context(|| format!("reading {}", b.shown))?;
        let top: Vec<&str> = needs
            .glibc_symbols
            .iter()
            .take_while(|(_, v)| Some(*v) == needs.max_glibc)
            .map(|(s, _)| s.as_str())
            .collect();
        println!(
            "glibc audit: {}: newest {} ({}); needs {}",
            b.shown,
            needs.max_glibc_text(),
            if top.is_empty() {
                "-".to_owned()
            } else {
                top.join(", ")
            },
            needs.needed.join(", ")
        );
        violations.extend(needs.violations(&b.shown));
    }
    if !violations.is_empty() {
        bail!(
            "{} of {} binaries would not load on glibc {}.{}:\n  {}",
            binaries
                .iter()
                .filter(|b| violations.iter().any(|v| v.starts_with(&format!("{}:", b.shown))))
                .count(),
            binaries.len(),
            GLIBC_FLOOR.0,
            GLIBC_FLOOR.1,
            violations.join("\n  ")
        );
    }
    println!(
        "glibc audit: {} passed, 0 failed (all load on glibc >= {}.{} and need only system libraries)",
        binaries.len(),
        GLIBC_FLOOR.0,
        GLIBC_FLOOR.1
    );
    Ok(())
}

/// `cargo xtask glibc-audit [FILE…]`: the named ELF files, or every shipped binary.
pub fn run(files: &[PathBuf]) -> anyhow::Result<()> {
    if !files.is_empty() {
        let binaries: Vec<Binary> = files
            .iter()
            .map(|p| Binary {
                shown: p.display().to_string(),
                path: p.clone(),
            })
            .collect();
        return audit(&binaries);
    }
    build_unpackaged()?;
    let scratch = target_dir().join("glibc-audit");
    let _ = std::fs::remove_dir_all(&scratch);
    std::fs::create_dir_all(&scratch)?;
    let binaries = shipped_binaries(&scratch)?;
    audit(&binaries)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DYN_SYMS: &str = "\
Symbol table '.dynsym' contains 6 entries:
   Num:    Value          Size Type    Bind   Vis      Ndx Name
     0: 0000000000000000     0 NOTYPE  LOCAL  DEFAULT  UND 
     1: 0000000000000000     0 FUNC    GLOBAL DEFAULT  UND memcpy@GLIBC_2.14 (2)
     2: 0000000000000000     0 FUNC    WEAK   DEFAULT  UND __cxa_finalize@GLIBC_2.2.5 (3)
     3: 0000000000000000     0 FUNC    GLOBAL DEFAULT  UND pthread_key_create@GLIBC_2.34 (4)
     4: 0000000000000000     0 FUNC    GLOBAL DEFAULT  UND __tls_get_addr@GLIBC_2.3 (5)
     5: 0000000000000000     0 FUNC    GLOBAL DEFAULT  UND stat64@GLIBC_2.33 (6)
     6: 00000000000123a0    33 FUNC    GLOBAL DEFAULT   12 fmi2DoStep@@GLIBC_9.9
";
    const VERSIONS: &str = "\
Version symbols section '.gnu.version' contains 6 entries:
 Addr: 0x0000000000000b80  Offset: 0x00000b80  Link: 5 (.dynsym)
  000:   0 (*local*)       2 (GLIBC_2.14)    3 (GLIBC_2.2.5)   4 (GLIBC_2.34)

Version needs section '.gnu.version_r' contains 2 entries:
 Addr: 0x0000000000000bc8  Offset: 0x00000bc8  Link: 6 (.dynstr)
  000000: Version: 1  File: libc.so.6  Cnt: 3
  0x0040:   Name: GLIBC_2.2.5  Flags: none  Version: 3
  0x0050:   Name: GLIBC_2.34  Flags: none  Version: 4
  0x0060:   Name: GLIBC_2.35  Flags: none  Version: 7
  0x0010: Version: 1  File: ld-linux-x86-64.so.2  Cnt: 1
  0x0080:   Name: GLIBC_2.3  Flags: none  Version: 5
";

    /// Seen to fail with the comparison against the floor turned round (`<` for `>`: every old
    /// symbol was reported and pthread_key_create@GLIBC_2.34 passed) and with the minor version
    /// parsed as text ("2.3" sorted above "2.14").
    #[test]
    fn a_symbol_above_the_floor_is_named_with_its_file_and_version() {
        let needs = ElfNeeds {
            needed: vec!["libc.so.6".into(), "libgcc_s.so.1".into()],
            max_glibc: Some((2, 35)),
            glibc_symbols: parse_dyn_syms(DYN_SYMS),
            version_needs: parse_version_needs(VERSIONS),
        };
        assert_eq!(
            needs.glibc_symbols,
            [
                ("pthread_key_create@GLIBC_2.34".to_owned(), (2, 34)),
                ("stat64@GLIBC_2.33".to_owned(), (2, 33)),
                ("memcpy@GLIBC_2.14".to_owned(), (2, 14)),
                ("__tls_get_addr@GLIBC_2.3".to_owned(), (2, 3)),
                ("__cxa_finalize@GLIBC_2.2.5".to_owned(), (2, 2)),
            ]
        );
        assert_eq!(
            needs.version_needs,
            [(2, 2), (2, 3), (2, 34), (2, 35)].into_iter().collect()
        );
        assert_eq!(
            needs.violations("x.fmu!binaries/linux64/x.so"),
            [
                "x.fmu!binaries/linux64/x.so: symbol pthread_key_create@GLIBC_2.34 needs GLIBC_2.34 (the floor is GLIBC_2.17)",
                "x.fmu!binaries/linux64/x.so: symbol stat64@GLIBC_2.33 needs GLIBC_2.33 (the floor is GLIBC_2.17)",
                "x.fmu!binaries/linux64/x.so: the version needs (.gnu.version_r) ask for GLIBC_2.35 (the floor is GLIBC_2.17)",
            ]
        );
    }

    /// Seen to fail with the library check against `needed.is_empty()` only.
    #[test]
    fn only_system_libraries_may_be_needed() {
        let readelf = "\
 0x0000000000000001 (NEEDED)             Shared library: [libgcc_s.so.1]
 0x0000000000000001 (NEEDED)             Shared library: [libstdc++.so.6]
 0x0000000000000001 (NEEDED)             Shared library: [libpthread.so.0]
 0x000000000000000e (SONAME)             Library soname: [x.so]
";
        let needs = ElfNeeds {
            needed: parse_needed(readelf),
            max_glibc: Some((2, 17)),
            glibc_symbols: vec![("memcpy@GLIBC_2.14".into(), (2, 14))],
            version_needs: [(2, 14)].into_iter().collect(),
        };
        assert_eq!(
            needs.needed,
            ["libgcc_s.so.1", "libstdc++.so.6", "libpthread.so.0"]
        );
        let v = needs.violations("harness");
        assert_eq!(v.len(), 1, "{v:?}");
        assert!(
            v[0].starts_with("harness: needs libstdc++.so.6 (DT_NEEDED)"),
            "{v:?}"
        );
        let static_elf = ElfNeeds {
            needed: vec![],
            max_glibc: None,
            glibc_symbols: vec![],
            version_needs: BTreeSet::new(),
        };
        assert_eq!(static_elf.violations("a").len(), 1);
        assert_eq!(glibc_version("GLIBC_2.17"), Some((2, 17)));
        assert_eq!(glibc_version("GLIBC_PRIVATE"), None);
        assert_eq!(glibc_version("GCC_3.0"), None);
    }
}
