//! Unpacking a `.fmu` (a zip archive) into a private temporary directory that is removed when the
//! [`UnpackedFmu`] is dropped.

use std::fs::File;
use std::io;
use std::path::{Component, Path, PathBuf};

use anyhow::{Context, Result, bail};

use super::model_description::ModelDescription;

/// An FMU unpacked on disk, with its parsed model description.
pub struct UnpackedFmu {
    /// Kept for its `Drop`, which removes the directory.
    dir: tempfile::TempDir,
    pub source: PathBuf,
    pub model_description: ModelDescription,
}

impl UnpackedFmu {
    /// Unpack `fmu` and parse its `modelDescription.xml`; checks that the shared library for this
    /// platform is present.
    pub fn open(fmu: &Path) -> Result<Self> {
        let dir = tempfile::Builder::new()
            .prefix("harness-fmu-")
            .tempdir()
            .context("cannot create a temporary directory")?;
        unzip_into(fmu, dir.path())?;
        let md_path = dir.path().join("modelDescription.xml");
        if !md_path.is_file() {
            bail!(
                "{}: the archive has no modelDescription.xml at its root",
                fmu.display()
            );
        }
        let text = std::fs::read_to_string(&md_path)
            .with_context(|| format!("{}: cannot read modelDescription.xml", fmu.display()))?;
        // Name the file inside the archive so that positions make sense to the user.
        let shown = PathBuf::from(format!("{}!/modelDescription.xml", fmu.display()));
        let model_description = ModelDescription::parse(&shown, &text)?;
        let me = Self {
            dir,
            source: fmu.to_path_buf(),
            model_description,
        };
        let lib = me.library_path();
        if !lib.is_file() {
            bail!(
                "{}: missing binary binaries/{}/{}.so (modelIdentifier \"{}\"): this FMU has no shared library for this platform",
                fmu.display(),
                PLATFORM,
                me.model_description.model_identifier,
                me.model_description.model_identifier
            );
        }
        Ok(me)
    }

    pub fn root(&self) -> &Path {
        self.dir.path()
    }

    pub fn library_path(&self) -> PathBuf {
        self.dir
            .path()
            .join("binaries")
            .join(PLATFORM)
            .join(format!("{}.so", self.model_description.model_identifier))
    }

    /// `file://` URI of the `resources` directory, as `fmi2Instantiate` expects.
    pub fn resource_uri(&self) -> String {
        format!("file://{}/", self.dir.path().join("resources").display())
    }
}

/// The FMI platform folder of this build.
pub const PLATFORM: &str = "linux64";

/// Extract every entry of the zip `archive` into `dest`, refusing entries that would escape it.
pub fn unzip_into(archive: &Path, dest: &Path) -> Result<()> {
    let file = File::open(archive).with_context(|| format!("cannot open {}", archive.display()))?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| anyhow::anyhow!("{}: not a zip archive ({e})", archive.display()))?;
    for i in 0..zip.len() {
        let mut entry = zip
            .by_index(i)
            .with_context(|| format!("{}: cannot read entry {i}", archive.display()))?;
        let name = entry
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| format!("<entry {i} with an unreadable name>"));
        let rel = safe_relative_path(&name).ok_or_else(|| {
            anyhow::anyhow!(
                "{}: entry \"{name}\" points outside the archive; refusing to unpack",
                archive.display()
            )
        })?;
        let out = dest.join(rel);
        if entry.is_dir() {
            std::fs::create_dir_all(&out)?;
            continue;
        }
        if let Some(parent) = out.parent() {
            std::fs::create_dir_all(parent)?;
        }
        let mut f = File::create(&out).with_context(|| format!("cannot write {}", out.display()))?;
        io::copy(&mut entry, &mut f)
            .with_context(|| format!("{}: cannot extract \"{name}\"", archive.display()))?;
    }
    Ok(())
}

/// `name` as a path relative to the archive root, or `None` if it is absolute or climbs out.
fn safe_relative_path(name: &str) -> Option<PathBuf> {
    let p = Path::new(name);
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::Normal(s) => out.push(s),
            Component::CurDir => {}
            Component::ParentDir | Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    if out.as_os_str().is_empty() {
        None
    } else {
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
        let mut z = zip::ZipWriter::new(File::create(path).unwrap());
        for (name, data) in entries {
            z.start_file(*name, zip::write::SimpleFileOptions::default())
                .unwrap();
            z.write_all(data).unwrap();
        }
        z.finish().unwrap();
    }

    #[test]
    fn path_traversal_is_rejected() {
        assert!(safe_relative_path("../evil").is_none());
        assert!(safe_relative_path("/etc/passwd").is_none());
        assert!(safe_relative_path("a/../../b").is_none());
        assert_eq!(
            safe_relative_path("./binaries/linux64/x.so"),
            Some(PathBuf::from("binaries/linux64/x.so"))
        );
        let dir = tempfile::tempdir().unwrap();
        let z = dir.path().join("evil.fmu");
        write_zip(&z, &[("../evil.txt", b"x")]);
        let e = unzip_into(&z, &dir.path().join("out")).unwrap_err().to_string();
        assert!(e.contains("outside the archive"), "{e}");
        assert!(!dir.path().join("evil.txt").exists());
    }

    #[test]
    fn clear_errors_for_not_a_zip_no_description_no_binary() {
        let dir = tempfile::tempdir().unwrap();
        let junk = dir.path().join("junk.fmu");
        std::fs::write(&junk, b"not a zip").unwrap();
        let e = UnpackedFmu::open(&junk).err().unwrap().to_string();
        assert!(e.contains("not a zip"), "{e}");

        let empty = dir.path().join("empty.fmu");
        write_zip(&empty, &[("documentation/index.html", b"")]);
        let e = UnpackedFmu::open(&empty).err().unwrap().to_string();
        assert!(e.contains("no modelDescription.xml"), "{e}");

        let nobin = dir.path().join("nobin.fmu");
        let md = crate::fmu::model_description::tests_support::SAMPLE.as_bytes();
        write_zip(&nobin, &[("modelDescription.xml", md)]);
        let e = UnpackedFmu::open(&nobin).err().unwrap().to_string();
        assert!(e.contains("binaries/linux64/gain.so"), "{e}");
    }

    #[test]
    fn temp_dir_is_removed_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let ok = dir.path().join("ok.fmu");
        let md = crate::fmu::model_description::tests_support::SAMPLE.as_bytes();
        write_zip(
            &ok,
            &[("modelDescription.xml", md), ("binaries/linux64/gain.so", b"")],
        );
        let fmu = UnpackedFmu::open(&ok).unwrap();
        let root = fmu.root().to_path_buf();
        assert!(root.join("binaries/linux64/gain.so").is_file());
        assert!(fmu.resource_uri().starts_with("file:///"));
        drop(fmu);
        assert!(!root.exists());
    }
}
