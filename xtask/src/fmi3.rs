//! The FMI 3.0 archives: `target/fmu/fmi3/<id>.fmu`, written by `cargo xtask package` beside the
//! FMI 2.0 ones from the same model crates and tables, through the `fmi3` adapter.
//!
//! Each FMI 3.0 binary is its own cdylib (`fmu-plant/export-fmi3`, `fmu-controller/export-fmi3`)
//! rather than extra exports of the FMI 2.0 one: the FMI 2.0 archives stay byte-identical, and
//! each archive's binary exports exactly the API of its description (see fmi3/README.md). The
//! model rlibs are shared, so the second library costs one link per platform, not a build.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::fmus::{self, Fmu};
use crate::paths::repo_root;
use crate::platform::{Packaging, Platform};
use harness::zip_writer::{Entry, write_zip};

/// One FMI 3.0 FMU: the FMI 2.0 entry it shares its model and table with, and its own cdylib.
#[derive(Clone, Copy)]
pub struct Fmu3 {
    pub fmu: Fmu,
    pub cdylib_package: &'static str,
    /// The cdylib's library name (`lib<name>.so`); packaged as `<modelIdentifier>.so`.
    pub library: &'static str,
}

impl Fmu3 {
    pub fn golden_path(&self) -> String {
        format!("modelDescription/golden/fmi3/{}.xml", self.fmu.identifier)
    }
}

/// The FMI 3.0 FMUs, in packaging order.
pub fn all() -> Vec<Fmu3> {
    let by_id = |id: &str| {
        fmus::all()
            .into_iter()
            .find(|f| f.identifier == id)
            .expect("registered in fmus.rs")
    };
    vec![
        Fmu3 {
            fmu: by_id("ehra_plant"),
            cdylib_package: "ehra-plant-fmu3",
            library: "ehra_plant_fmi3",
        },
        Fmu3 {
            fmu: by_id("ehra_controller"),
            cdylib_package: "ehra-controller-fmu3",
            library: "ehra_controller_fmi3",
        },
    ]
}

/// FMI 3.0's platform tuple (`binaries/<tuple>/`, FMI 3.0 §2.5.1.1).
pub fn platform_tuple(p: Platform) -> &'static str {
    p.fmi3_tuple()
}

/// The FMI 3.0 description of `f`.
pub fn render(f: &Fmu3) -> anyhow::Result<String> {
    let info = f.fmu.model_info()?;
    model_description::render_fmi3(info).map_err(|e| anyhow::anyhow!("{} (FMI 3.0): {e}", f.fmu.identifier))
}

/// The built FMI 3.0 library of `f` for one platform.
fn library_path(f: &Fmu3, platform: Platform) -> anyhow::Result<PathBuf> {
    crate::package::cross_or_host_output(platform, f.library)
}

/// The entries of one FMI 3.0 `.fmu`, in their fixed order: description, one binary per
/// platform, documentation.
pub fn fmu_entries(f: &Fmu3, platforms: &[Platform]) -> anyhow::Result<Vec<Entry>> {
    let info = f.fmu.model_info()?;
    let xml = render(f).context("rendering the FMI 3.0 modelDescription.xml")?;
    let mut entries = vec![Entry {
        path: "modelDescription.xml".into(),
        data: xml.into_bytes(),
        executable: false,
        stored: false,
    }];
    let mut binary_paths = Vec::new();
    for &p in platforms {
        let lib = library_path(f, p)?;
        let data = std::fs::read(&lib)
            .with_context(|| format!("reading {} (is `{}` built?)", lib.display(), f.cdylib_package))?;
        let path = format!(
            "binaries/{}/{}",
            platform_tuple(p),
            p.fmu_library_name(info.model_identifier)
        );
        binary_paths.push(path.clone());
        entries.push(Entry {
            path,
            data,
            executable: true,
            stored: false,
        });
    }
    let sources = f.fmu.doc_sources();
    let doc = sources
        .iter()
        .map(|s| repo_root().join(s))
        .find(|p| p.is_file())
        .with_context(|| format!("{} has no hand-written documentation", f.fmu.identifier))?;
    let hand_written = std::fs::read_to_string(&doc).with_context(|| format!("reading {}", doc.display()))?;
    let paths: Vec<&str> = binary_paths.iter().map(String::as_str).collect();
    let html = crate::docs::index_html(info, &paths, Some(&hand_written));
    entries.push(Entry {
        path: "documentation/index.html".into(),
        data: html.into_bytes(),
        executable: false,
        stored: false,
    });
    Ok(entries)
}

/// Builds the FMI 3.0 cdylibs for `platforms` and writes every FMI 3.0 FMU into `dir`.
pub fn package(dir: &Path, platforms: &[Platform]) -> anyhow::Result<Vec<PathBuf>> {
    let fmus = all();
    let packages: Vec<&str> = fmus.iter().map(|f| f.cdylib_package).collect();
    for &p in platforms {
        crate::package::build(p, &packages)?;
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    for f in &fmus {
        let path = dir.join(f.fmu.fmu_file_name());
        write_zip(&fmu_entries(f, platforms)?, &path)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("packaged {} (FMI 3.0)", path.display());
        written.push(path);
    }
    Ok(written)
}
