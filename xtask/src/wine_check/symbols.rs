//! The symbol audit of the packaged binaries: each FMI 2.0 DLL and `.so` exports exactly the
//! FMI 2.0 functions of its interfaces (the Co-Simulation set, and the Model Exchange set too when
//! its table offers Model Exchange); each FMI 3.0 one exactly the FMI 3.0 API ([`Api`]); each DLL
//! imports only DLLs every Windows has, each `.so` only the C runtime's libraries; no binary
//! imports a transcendental function of the platform's C library.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

use anyhow::{Context, ensure};
use child_timeout::CommandExt;

use super::MINGW_OBJDUMP;

/// The C runtime functions whose results differ between platforms' math libraries. An FMU binary
/// that imports one of them would not compute the same numbers everywhere.
pub(super) const PLATFORM_MATH: &[&str] = &[
    "sin", "cos", "tan", "sincos", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "exp", "exp2",
    "expm1", "log", "log2", "log10", "log1p", "pow", "cbrt", "hypot",
];

/// Platform math the controller may call: nalgebra's matrix exponential (scaling and squaring,
/// used once at initialisation for the reference filter and the observer gain) takes
/// `ceil(log2(x))` to choose its integer scaling and multiplies by `exp2(-s)` for integer `s`.
/// An integer from a ceil and an exact power of two are the same bits from every math library
/// (on win64 MinGW links its own, on linux64 glibc's); the S1 trace comparison below proves the
/// loop bit-identical all the same.
pub(super) const CONTROLLER_EXPM_MATH: &[&str] = &["exp2", "log2"];

/// The DLLs every 64-bit Windows 10+ has, lower-cased (`api-ms-win-*` API sets are also allowed).
pub(super) const SYSTEM_DLLS: &[&str] = &[
    "kernel32.dll",
    "msvcrt.dll",
    "ntdll.dll",
    "ws2_32.dll",
    "userenv.dll",
    "advapi32.dll",
    "bcrypt.dll",
    "bcryptprimitives.dll",
];

/// What `objdump -p` says a PE file exports and imports.
#[derive(Debug, Default, PartialEq)]
pub(super) struct PeInterface {
    pub(super) exports: BTreeSet<String>,
    /// Lower-cased DLL name, with the functions imported from it.
    pub(super) imports: Vec<(String, Vec<String>)>,
}

/// Reads the export name table and the import tables of `objdump -p` output.
pub(super) fn parse_objdump_p(text: &str) -> PeInterface {
    let mut pe = PeInterface::default();
    let mut in_exports = false;
    let mut in_import_names = false;
    for line in text.lines() {
        let trimmed = line.trim();
        if trimmed.starts_with("[Ordinal/Name Pointer] Table") {
            in_exports = true;
            continue;
        }
        if let Some(dll) = trimmed.strip_prefix("DLL Name:") {
            pe.imports.push((dll.trim().to_lowercase(), Vec::new()));
            in_import_names = false;
            continue;
        }
        if trimmed.starts_with("Hint/Ord") || trimmed.starts_with("vma:  Hint/Ord") {
            in_import_names = true;
            continue;
        }
        if trimmed.is_empty() {
            in_exports = false;
            in_import_names = false;
            continue;
        }
        if in_exports {
            // "[   2] fmi2DoStep"
            if let Some((_, name)) = trimmed.split_once(']') {
                pe.exports.insert(name.trim().to_owned());
            }
        } else if in_import_names {
            // "2dc8	  1234  sin" (the address, the hint, the name)
            if let (Some((_, names)), Some(name)) = (pe.imports.last_mut(), trimmed.split_whitespace().last())
            {
                names.push(name.to_owned());
            }
        }
    }
    pe
}

/// The exported API a binary is audited against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Api {
    /// FMI 2.0: the common and Co-Simulation functions, plus the Model Exchange ones when the
    /// FMU offers Model Exchange (FMI 2.0 has a binary export the functions of its interfaces).
    Fmi2 { model_exchange: bool },
    /// FMI 3.0: every function of `fmi3Functions.h` (`fmi3_sys::SIGNATURES`), whatever the
    /// interfaces the description declares: FMI 3.0 (made explicit in 3.0.1) has a binary export
    /// the whole API, functions of interfaces it does not declare included (they return
    /// fmi3Error; fmpy resolves them all when it loads an FMI 3.0 binary).
    Fmi3,
}

impl Api {
    pub(super) fn expected(self) -> BTreeSet<String> {
        match self {
            Api::Fmi2 { model_exchange } => expected_exports(model_exchange),
            Api::Fmi3 => fmi3_sys::SIGNATURES.iter().map(|s| s.name.to_owned()).collect(),
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Api::Fmi2 { model_exchange } => {
                if model_exchange {
                    "FMI 2.0 Co-Simulation and Model Exchange"
                } else {
                    "FMI 2.0 Co-Simulation"
                }
            }
            Api::Fmi3 => "FMI 3.0 API",
        }
    }
}

/// The shared libraries an FMU `.so` may need (`DT_NEEDED`): the system libraries of the glibc
/// audit (glibc's own, with the libpthread/libdl stubs a link against glibc 2.17 names, and
/// libgcc_s).
pub(super) use crate::glibc_audit::SYSTEM_LIBRARIES as ALLOWED_NEEDED;

/// The functions a binary must export: the common and Co-Simulation ones, plus the Model
/// Exchange ones when the FMU offers Model Exchange.
pub(super) fn expected_exports(model_exchange: bool) -> BTreeSet<String> {
    let me: &[&str] = if model_exchange {
        fmi2_sys::MODEL_EXCHANGE_FUNCTIONS
    } else {
        &[]
    };
    fmi2_sys::COSIMULATION_FUNCTIONS
        .iter()
        .chain(me)
        .map(|s| s.to_string())
        .collect()
}

/// The exports must be exactly `api`'s; the error names the extra and the missing ones.
fn check_exports(binary: &Path, exports: &BTreeSet<String>, api: Api) -> anyhow::Result<()> {
    let expected = api.expected();
    ensure!(
        *exports == expected,
        "{} must export exactly the {} {} functions; extra: {:?}, missing: {:?}",
        binary.display(),
        expected.len(),
        api.describe(),
        exports.difference(&expected).collect::<Vec<_>>(),
        expected.difference(exports).collect::<Vec<_>>()
    );
    Ok(())
}

/// The objdump that reads an ELF of this processor (the host's binutils read x86_64 only).
pub(super) fn objdump_for(so: &Path) -> &'static str {
    if so.components().any(|c| c.as_os_str() == "aarch64-linux") {
        "aarch64-linux-gnu-objdump"
    } else {
        "objdump"
    }
}

fn objdump_t(so: &Path) -> anyhow::Result<String> {
    let objdump = objdump_for(so);
    let out = Command::new(objdump)
        .arg("-T")
        .arg(so)
        .timed_output()
        .with_context(|| format!("running {objdump} -T"))?;
    ensure!(out.status.success(), "{objdump} -T {} failed", so.display());
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The defined dynamic symbols of an ELF shared object (`objdump -T`, not `*UND*`), which must
/// be exactly the FMI functions of its interfaces.
pub(super) fn check_elf_exports(so: &Path, model_exchange: bool) -> anyhow::Result<()> {
    check_elf_api(so, Api::Fmi2 { model_exchange })
}

/// [`check_elf_exports`] for any [`Api`].
pub(super) fn check_elf_api(so: &Path, api: Api) -> anyhow::Result<()> {
    let exports = elf_exports(&objdump_t(so)?);
    check_exports(so, &exports, api)?;
    println!(
        "wine check: {} exports the {} {} functions only",
        so.display(),
        exports.len(),
        api.describe()
    );
    Ok(())
}

/// What an ELF shared object needs of the system: its `DT_NEEDED` libraries (`readelf -d`,
/// which reads every processor's ELF) and the newest glibc symbol version it binds to.
#[derive(Debug, PartialEq)]
pub(super) struct ElfNeeds {
    pub(super) needed: Vec<String>,
    /// The highest `GLIBC_x.y` of its undefined dynamic symbols, as (x, y).
    pub(super) max_glibc: Option<(u32, u32)>,
    /// The symbols that bind to `max_glibc`.
    pub(super) max_glibc_symbols: Vec<String>,
}

/// The `Shared library: [name]` entries of `readelf -d` output (the glibc audit's parser).
pub(super) use crate::glibc_audit::parse_needed;

/// The highest `GLIBC_x.y` version of the undefined symbols of `objdump -T` output, with the
/// symbols that need it.
pub(super) fn max_glibc_version(objdump_t: &str) -> (Option<(u32, u32)>, Vec<String>) {
    let mut best: Option<(u32, u32)> = None;
    let mut symbols = Vec::new();
    for line in objdump_t.lines().filter(|l| l.contains("*UND*")) {
        let Some(v) = line
            .split_once("GLIBC_")
            .and_then(|(_, r)| r.split(|c: char| c == ')' || c.is_whitespace()).next())
        else {
            continue;
        };
        let mut parts = v.split('.').map(|p| p.parse::<u32>());
        let (Some(Ok(major)), Some(Ok(minor))) = (parts.next(), parts.next().or(Some(Ok(0)))) else {
            continue;
        };
        let name = line.split_whitespace().last().unwrap_or("?").to_owned();
        match best {
            Some(b) if b > (major, minor) => {}
            Some(b) if b == (major, minor) => symbols.push(name),
            _ => {
                best = Some((major, minor));
                symbols = vec![name];
            }
        }
    }
    (best, symbols)
}

/// The `.so` needs only [`ALLOWED_NEEDED`] libraries; returns what it needs, for the report.
pub(super) fn check_elf_needs(so: &Path) -> anyhow::Result<ElfNeeds> {
    let out = Command::new("readelf")
        .args(["-d", "-W"])
        .arg(so)
        .timed_output()
        .context("running readelf -d")?;
    ensure!(out.status.success(), "readelf -d {} failed", so.display());
    let needed = parse_needed(&String::from_utf8_lossy(&out.stdout));
    let foreign: Vec<&String> = needed
        .iter()
        .filter(|n| !ALLOWED_NEEDED.contains(&n.as_str()))
        .collect();
    ensure!(
        foreign.is_empty(),
        "{} needs {foreign:?}, which is not the C runtime (allowed: {ALLOWED_NEEDED:?})",
        so.display()
    );
    ensure!(
        !needed.is_empty(),
        "{}: readelf shows no NEEDED entry",
        so.display()
    );
    let (max_glibc, max_glibc_symbols) = max_glibc_version(&objdump_t(so)?);
    let glibc = max_glibc.map_or("none".to_owned(), |(a, b)| format!("GLIBC_{a}.{b}"));
    println!(
        "wine check: {} needs {} only; newest glibc symbol version {glibc} ({})",
        so.display(),
        needed.join(", "),
        max_glibc_symbols.join(", ")
    );
    Ok(ElfNeeds {
        needed,
        max_glibc,
        max_glibc_symbols,
    })
}

/// The names of the defined symbols of `objdump -T` output.
pub(super) fn elf_exports(text: &str) -> BTreeSet<String> {
    text.lines()
        .filter(|l| l.contains(" DF ") && !l.contains("*UND*"))
        .filter_map(|l| l.split_whitespace().last())
        .map(str::to_owned)
        .collect()
}

pub(super) fn check_pe_interface(dll: &Path, model_exchange: bool) -> anyhow::Result<()> {
    check_pe_api(dll, Api::Fmi2 { model_exchange })
}

/// [`check_pe_interface`] for any [`Api`].
pub(super) fn check_pe_api(dll: &Path, api: Api) -> anyhow::Result<()> {
    let out = Command::new(MINGW_OBJDUMP)
        .arg("-p")
        .arg(dll)
        .timed_output()
        .with_context(|| {
            format!("running {MINGW_OBJDUMP} (scripts/setup_windows_toolchain.sh installs it)")
        })?;
    ensure!(
        out.status.success(),
        "{MINGW_OBJDUMP} -p {} failed",
        dll.display()
    );
    let pe = parse_objdump_p(&String::from_utf8_lossy(&out.stdout));
    check_exports(dll, &pe.exports, api)?;
    ensure!(
        !pe.imports.is_empty(),
        "{}: objdump shows no import table",
        dll.display()
    );
    for (name, functions) in &pe.imports {
        ensure!(
            SYSTEM_DLLS.contains(&name.as_str()) || name.starts_with("api-ms-win-"),
            "{} imports {name}, which is not a Windows system DLL (a user would have to find it)",
            dll.display()
        );
        let math: Vec<&String> = functions
            .iter()
            .filter(|f| PLATFORM_MATH.contains(&f.as_str()))
            .collect();
        ensure!(
            math.is_empty(),
            "{} imports the platform's math functions {math:?} from {name}: use the libm crate",
            dll.display()
        );
    }
    let names: Vec<&str> = pe.imports.iter().map(|(n, _)| n.as_str()).collect();
    println!(
        "wine check: {} exports the {} {} functions only, imports {}",
        dll.display(),
        pe.exports.len(),
        api.describe(),
        names.join(", ")
    );
    Ok(())
}

/// The undefined dynamic symbols of an ELF shared object must not include the platform's math
/// (but for `allowed`).
pub(super) fn check_no_platform_math_in_elf(so: &Path, allowed: &[&str]) -> anyhow::Result<()> {
    let text = objdump_t(so)?;
    let math: Vec<&str> = text
        .lines()
        .filter(|l| l.contains("*UND*"))
        .filter_map(|l| l.split_whitespace().last())
        .filter(|name| PLATFORM_MATH.contains(name) && !allowed.contains(name))
        .collect();
    ensure!(
        math.is_empty(),
        "{} imports the platform's math functions {math:?}: use the libm crate",
        so.display()
    );
    if allowed.is_empty() {
        println!("wine check: {} imports no platform math function", so.display());
    } else {
        println!(
            "wine check: {} imports no platform math function but {allowed:?} (nalgebra's expm: exact)",
            so.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seen to fail with `expected_exports` ignoring its argument (the ME set was missing: 34
    /// expected for a two-interface FMU).
    #[test]
    fn the_expected_exports_follow_the_interfaces() {
        let cs = expected_exports(false);
        let both = expected_exports(true);
        assert_eq!(cs.len(), 34);
        assert_eq!(both.len(), 44);
        assert!(both.is_superset(&cs));
        assert!(both.contains("fmi2GetDerivatives") && !cs.contains("fmi2GetDerivatives"));
        // A CS-only binary with one ME symbol too many is named.
        let mut extra = cs.clone();
        extra.insert("fmi2SetTime".into());
        let err = check_exports(
            Path::new("x.so"),
            &extra,
            Api::Fmi2 {
                model_exchange: false,
            },
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("extra: [\"fmi2SetTime\"]"), "{err}");
        let err = check_exports(Path::new("x.dll"), &cs, Api::Fmi2 { model_exchange: true })
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("44 FMI 2.0 Co-Simulation and Model Exchange functions"),
            "{err}"
        );
    }

    #[test]
    fn objdump_t_defined_symbols_are_read() {
        let text = "\
DYNAMIC SYMBOL TABLE:
0000000000000000      DF *UND*\t0000000000000000 (GLIBC_2.2.5) free
00000000000123a0 g    DF .text\t0000000000000021  Base        fmi2SetTime
00000000000123d0 g    DF .text\t0000000000000021  Base        fmi2DoStep
";
        let names: Vec<String> = elf_exports(text).into_iter().collect();
        assert_eq!(names, ["fmi2DoStep", "fmi2SetTime"]);
    }

    #[test]
    fn objdump_exports_and_imports_are_read() {
        let text = "\
[Ordinal/Name Pointer] Table
\t[   0] fmi2DoStep
\t[   1] fmi2GetReal

The Import Tables (interpreted .idata section contents)
\tDLL Name: KERNEL32.dll
\tvma:  Hint/Ord Member-Name Bound-To
\t1f3a8\t  120  GetLastError

\tDLL Name: msvcrt.dll
\tvma:  Hint/Ord Member-Name Bound-To
\t1f400\t  1000  sin
";
        let pe = parse_objdump_p(text);
        assert_eq!(
            pe.exports.iter().map(String::as_str).collect::<Vec<_>>(),
            ["fmi2DoStep", "fmi2GetReal"]
        );
        assert_eq!(
            pe.imports,
            vec![
                ("kernel32.dll".to_owned(), vec!["GetLastError".to_owned()]),
                ("msvcrt.dll".to_owned(), vec!["sin".to_owned()]),
            ]
        );
    }

    /// Seen to fail with the FMI 3.0 set built from the FMI 2.0 lists (44 names, not 75), and
    /// with the version comparison turned round (GLIBC_2.2 "won" over 2.34).
    #[test]
    fn the_fmi3_set_and_the_elf_needs_are_read() {
        let fmi3 = Api::Fmi3.expected();
        assert_eq!(fmi3.len(), 75);
        assert!(fmi3.contains("fmi3InstantiateScheduledExecution") && fmi3.contains("fmi3DoStep"));
        assert!(fmi3.iter().all(|n| n.starts_with("fmi3")));
        let mut one_short = fmi3.clone();
        one_short.remove("fmi3GetAdjointDerivative");
        let err = check_exports(Path::new("x.so"), &one_short, Api::Fmi3)
            .unwrap_err()
            .to_string();
        assert!(err.contains("missing: [\"fmi3GetAdjointDerivative\"]"), "{err}");

        let readelf = "\
 0x0000000000000001 (NEEDED)             Shared library: [libgcc_s.so.1]
 0x0000000000000001 (NEEDED)             Shared library: [libc.so.6]
 0x000000000000000e (SONAME)             Library soname: [x.so]
";
        assert_eq!(parse_needed(readelf), ["libgcc_s.so.1", "libc.so.6"]);
        let objdump = "\
0000000000000000      DF *UND*\t0000000000000000 (GLIBC_2.9)  pipe2
0000000000000000      DF *UND*\t0000000000000000 (GLIBC_2.34) __libc_start_main
0000000000000000      DF *UND*\t0000000000000000  GLIBC_2.34  dlsym
0000000000000000  w   D  *UND*\t0000000000000000  Base        __gmon_start__
0000000000000000      DF *UND*\t0000000000000000 (GLIBC_2.2.5) free
00000000000123a0 g    DF .text\t0000000000000021 (GLIBC_9.9) fmi3DoStep
";
        assert_eq!(
            max_glibc_version(objdump),
            (
                Some((2, 34)),
                vec!["__libc_start_main".to_owned(), "dlsym".to_owned()]
            )
        );
        assert_eq!(max_glibc_version("").0, None);
    }
}
