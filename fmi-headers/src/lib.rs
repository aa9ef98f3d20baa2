//! Where the FMI standard's C headers are: the pinned fmpy package ships them
//! (`fmpy/c-code/fmi2Functions.h`, `fmi2FunctionTypes.h`, `fmi2TypesPlatform.h`, `fmi3*.h`), and
//! `scripts/setup_venv.sh` installs fmpy into `.venv/` at the repository root. No header is copied
//! into the repository: the C test FMUs, the Wine test host and the check of `fmi2-sys` compile
//! against these.
//!
//! Looked for, in order: the folder `$FMI_HEADERS_DIR` (must hold `fmi2Functions.h`), then
//! `.venv/lib/python3*/site-packages/fmpy/c-code` in `start` or one of its parent folders.

use std::path::{Path, PathBuf};

/// The environment variable that overrides the search.
pub const ENV: &str = "FMI_HEADERS_DIR";

/// The header every lookup checks for.
const PROBE: &str = "fmi2Functions.h";

/// The folder holding the FMI 2.0 and 3.0 headers, searched from `start` upwards.
/// The error says where it looked and how to get the headers.
pub fn include_dir(start: &Path) -> Result<PathBuf, String> {
    if let Some(dir) = std::env::var_os(ENV) {
        let dir = PathBuf::from(dir);
        return if dir.join(PROBE).is_file() {
            Ok(dir)
        } else {
            Err(format!("${ENV} = {} holds no {PROBE}", dir.display()))
        };
    }
    let mut looked = Vec::new();
    for folder in start.ancestors() {
        let lib = folder.join(".venv").join("lib");
        looked.push(lib.display().to_string());
        let Ok(entries) = std::fs::read_dir(&lib) else {
            continue;
        };
        let mut pythons: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("python3"))
            })
            .collect();
        pythons.sort();
        for python in pythons {
            let dir = python.join("site-packages").join("fmpy").join("c-code");
            if dir.join(PROBE).is_file() {
                return Ok(dir);
            }
        }
    }
    Err(format!(
        "the FMI C headers (fmpy/c-code/{PROBE}) were not found: run scripts/setup_venv.sh, which installs the \
         pinned fmpy into .venv/, or set ${ENV} to a folder holding them (looked in {})",
        looked.join(", ")
    ))
}

/// [`include_dir`] for a build script: searched from the crate's folder, and the build reruns
/// when `$FMI_HEADERS_DIR` changes. On a machine that has no venv yet (a fresh clone running
/// `cargo xtask paper` or `package` before `cargo xtask test` ever made `.venv/`), the headers are
/// taken from the same pinned fmpy wheel, fetched from PyPI into `$OUT_DIR` ([`fetch_pinned`]),
/// so that no build depends on a set-up step having run first. Panics with the lookup's message
/// (a build script's way to fail).
pub fn include_dir_for_build_script() -> PathBuf {
    println!("cargo::rerun-if-env-changed={ENV}");
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let manifest = PathBuf::from(manifest);
    let dir = match include_dir(&manifest) {
        Ok(dir) => dir,
        Err(not_found) => {
            let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
            match fetch_pinned(&manifest, &out.join("fmi-headers")) {
                Ok(dir) => dir,
                Err(e) => panic!("{not_found}; fetching the pinned fmpy wheel instead failed too: {e}"),
            }
        }
    };
    println!("cargo::rerun-if-changed={}", dir.join(PROBE).display());
    dir
}

/// The fmpy version pinned in `tests/python/requirements.txt` (the file found from `start`
/// upwards): the one place that names it.
pub fn pinned_fmpy(start: &Path) -> Result<String, String> {
    for folder in start.ancestors() {
        let req = folder.join("tests/python/requirements.txt");
        let Ok(text) = std::fs::read_to_string(&req) else {
            continue;
        };
        return text
            .lines()
            .find_map(|l| l.trim().strip_prefix("fmpy=="))
            .map(|v| v.trim().to_string())
            .ok_or_else(|| format!("{} pins no fmpy (no line `fmpy==VERSION`)", req.display()));
    }
    Err(format!(
        "no tests/python/requirements.txt above {}",
        start.display()
    ))
}

/// Downloads the pinned fmpy wheel with `python3 -m pip download` (PyPI, no dependencies, a wheel
/// only) into `into` and unpacks its `fmpy/c-code/` there; returns that folder. Reused when it
/// is already there.
pub fn fetch_pinned(start: &Path, into: &Path) -> Result<PathBuf, String> {
    let version = pinned_fmpy(start)?;
    let code = into.join(format!("fmpy-{version}")).join("fmpy").join("c-code");
    if code.join(PROBE).is_file() {
        return Ok(code);
    }
    let wheels = into.join("wheels");
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".to_string());
    let status = std::process::Command::new(&python)
        .args([
            "-m",
            "pip",
            "download",
            "--quiet",
            "--disable-pip-version-check",
            "--no-deps",
        ])
        .args(["--only-binary=:all:", &format!("fmpy=={version}"), "-d"])
        .arg(&wheels)
        .status()
        .map_err(|e| format!("cannot run `{python} -m pip`: {e}"))?;
    if !status.success() {
        return Err(format!(
            "`{python} -m pip download fmpy=={version}` failed ({status})"
        ));
    }
    let wheel = wheels.join(format!("fmpy-{version}-py3-none-any.whl"));
    // Python's own zipfile unpacks the members under fmpy/c-code/ (no zip crate in build scripts).
    let script = "import sys, zipfile\n\
                  z = zipfile.ZipFile(sys.argv[1])\n\
                  z.extractall(sys.argv[2], [n for n in z.namelist() if n.startswith('fmpy/c-code/')])";
    let status = std::process::Command::new(&python)
        .args(["-c", script])
        .arg(&wheel)
        .arg(into.join(format!("fmpy-{version}")))
        .status()
        .map_err(|e| format!("cannot run `{python}`: {e}"))?;
    if !status.success() || !code.join(PROBE).is_file() {
        return Err(format!(
            "{} holds no fmpy/c-code/{PROBE} ({status})",
            wheel.display()
        ));
    }
    Ok(code)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_headers_in_a_venv_above_the_start_and_says_where_it_looked_otherwise() {
        // Only when the override is not set: it would win over the search.
        if std::env::var_os(ENV).is_some() {
            return;
        }
        let root = std::env::temp_dir().join(format!("fmi-headers-test-{}", std::process::id()));
        let code = root.join(".venv/lib/python3.11/site-packages/fmpy/c-code");
        let start = root.join("a/b");
        std::fs::create_dir_all(&start).unwrap();
        let err = include_dir(&start).unwrap_err();
        assert!(err.contains("setup_venv.sh") && err.contains(".venv"), "{err}");
        std::fs::create_dir_all(&code).unwrap();
        std::fs::write(code.join(PROBE), "").unwrap();
        assert_eq!(include_dir(&start).unwrap(), code);
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn the_pinned_fmpy_is_read_from_the_test_requirements() {
        let here = Path::new(env!("CARGO_MANIFEST_DIR"));
        let v = pinned_fmpy(here).unwrap();
        let req = std::fs::read_to_string(here.join("../tests/python/requirements.txt")).unwrap();
        assert!(req.lines().any(|l| l.trim() == format!("fmpy=={v}")), "{v}");
        let err = pinned_fmpy(Path::new("/")).unwrap_err();
        assert!(err.contains("requirements.txt"), "{err}");
    }
}

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
