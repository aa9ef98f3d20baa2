//! `cargo xtask sweep [STUDY.toml ...]`: package the host's binaries into `target/fmu-host/`,
//! build the master and the study programs, then `harness sweep --system
//! target/fmu-host/ehra_closed_loop.ssp` every shipped study (`studies/*.toml`) or the ones
//! named, into `results/<study name>/`. `target/fmu/` is not touched.

use std::path::PathBuf;

use anyhow::{Result, bail};

use crate::{package, paths, run};

pub fn sweep(studies: &[String], extra: &[String]) -> Result<()> {
    let root = paths::repo_root();
    // The host's binary only (the sweep loads nothing else), beside target/fmu/, which keeps
    // the full archives; the study's scenario names target/fmu/: `--system` overrides it.
    let ssp = package::package_host_only()?;
    let programs = package::build_harness_programs()?;
    let files: Vec<PathBuf> = if studies.is_empty() {
        let mut f: Vec<PathBuf> = std::fs::read_dir(root.join("studies"))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        f.sort();
        f
    } else {
        studies.iter().map(PathBuf::from).collect()
    };
    if files.is_empty() {
        bail!("no study files in studies/");
    }
    let harness = programs.join("harness");
    for f in files {
        let t = std::time::Instant::now();
        let mut args = vec!["sweep".to_string(), f.to_string_lossy().into_owned()];
        args.extend(package::with_system(&ssp, extra));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        run::run(&harness.to_string_lossy(), &args)?;
        println!("{}: {:.1} s wall", f.display(), t.elapsed().as_secs_f64());
    }
    Ok(())
}
