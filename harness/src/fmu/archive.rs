//! Reading a `.fmu` (a zip archive): [`FmuArchive::open`] reads `modelDescription.xml` straight
//! from the archive and checks that the binary for this platform is listed, writing nothing;
//! [`FmuArchive::unpack`] extracts it into a private temporary directory that is removed when the
//! [`UnpackedFmu`] is dropped, refusing archives that would expand beyond [`unpack_limit`].

use std::fs::File;
use std::io::{self, Read};
use std::path::{Component, Path, PathBuf};

use anyhow::{Context, Result, bail};
use fmi_platform::Platform;

use super::model_description::ModelDescription;

/// Default of [`unpack_limit`]: 1 GiB, far above any real FMU (the EHRA FMUs are < 1 MB).
pub const DEFAULT_UNPACK_LIMIT: u64 = 1 << 30;

/// The environment variable that sets [`unpack_limit`] (bytes; suffixes K, M, G accepted).
pub const UNPACK_LIMIT_VAR: &str = "HARNESS_MAX_UNPACKED_SIZE";

/// How many bytes an archive may expand to when unpacked (the sum over its entries), from
/// [`UNPACK_LIMIT_VAR`] or [`DEFAULT_UNPACK_LIMIT`].
pub fn unpack_limit() -> Result<u64> {
    match std::env::var(UNPACK_LIMIT_VAR) {
        Err(_) => Ok(DEFAULT_UNPACK_LIMIT),
        Ok(text) => parse_size(&text).with_context(|| {
            format!("{UNPACK_LIMIT_VAR}=\"{text}\": expected a number of bytes, e.g. 4096, 512M or 2G")
        }),
    }
}

fn parse_size(text: &str) -> Result<u64> {
    let t = text.trim();
    let (digits, factor) = match t.char_indices().last() {
        Some((i, 'K' | 'k')) => (&t[..i], 1u64 << 10),
        Some((i, 'M' | 'm')) => (&t[..i], 1 << 20),
        Some((i, 'G' | 'g')) => (&t[..i], 1 << 30),
        _ => (t, 1),
    };
    let n: u64 = digits.trim().parse()?;
    n.checked_mul(factor).context("too large")
}

fn open_zip(archive: &Path) -> Result<zip::ZipArchive<File>> {
    let file = File::open(archive).with_context(|| format!("cannot open {}", archive.display()))?;
    zip::ZipArchive::new(file).map_err(|e| anyhow::anyhow!("{}: not a zip archive ({e})", archive.display()))
}

/// Read one entry (by its normalised name, e.g. `modelDescription.xml`) into memory, at most
/// `limit` bytes, without extracting anything else. `Ok(None)` when the archive has no such entry.
pub fn read_entry(archive: &Path, wanted: &str, limit: u64) -> Result<Option<Vec<u8>>> {
    let mut zip = open_zip(archive)?;
    let wanted = Path::new(wanted);
    let index = (0..zip.len()).find(|&i| {
        zip.name_for_index(i)
            .and_then(|n| n.ok())
            .and_then(|n| safe_relative_path(&n))
            .is_some_and(|p| p == wanted)
    });
    let Some(i) = index else { return Ok(None) };
    let label = entry_label(&zip, i);
    check_method(
        archive,
        &label,
        zip.by_index_raw(i)
            .with_context(|| format!("{}: entry \"{label}\": cannot read its header", archive.display()))?
            .compression(),
    )?;
    let entry = zip
        .by_index(i)
        .with_context(|| format!("{}: cannot read entry {}", archive.display(), wanted.display()))?;
    if entry.size() > limit {
        bail!(
            "{}: {} declares {} bytes, more than the limit of {limit} bytes (set {UNPACK_LIMIT_VAR} to raise it)",
            archive.display(),
            wanted.display(),
            entry.size()
        );
    }
    let mut data = Vec::with_capacity(entry.size() as usize);
    entry
        .take(limit + 1)
        .read_to_end(&mut data)
        .with_context(|| format!("{}: cannot extract {}", archive.display(), wanted.display()))?;
    if data.len() as u64 > limit {
        bail!(
            "{}: {} expands beyond the limit of {limit} bytes (its size header is wrong; set {UNPACK_LIMIT_VAR} to raise the limit)",
            archive.display(),
            wanted.display()
        );
    }
    Ok(Some(data))
}

/// The normalised names of the archive's file entries (directories left out).
fn entry_names(archive: &Path) -> Result<Vec<PathBuf>> {
    let zip = open_zip(archive)?;
    Ok(zip
        .file_names()
        .filter_map(|n| n.ok())
        .filter(|n| !n.ends_with(['/', '\\']))
        .filter_map(|n| safe_relative_path(&n))
        .collect())
}

/// An FMU archive whose model description has been read (nothing unpacked).
pub struct FmuArchive {
    pub source: PathBuf,
    pub model_description: ModelDescription,
    /// `binaries/<this host's folder>/<modelIdentifier>.<so|dll|dylib>`, relative to the root.
    pub library_entry: PathBuf,
}

/// The binaries folder of the host the master runs on (FMI 2.0's folder name, or FMI 3.0's
/// platform tuple), and the library's entry in it.
fn host_library_entry(archive: &Path, md: &ModelDescription) -> Result<PathBuf> {
    let model_identifier = md.model_identifier.as_str();
    let host = Platform::host().with_context(|| format!("{}: cannot load its binary", archive.display()))?;
    if md.fmi_version == super::model_description::FmiVersion::V3 {
        return Ok(Path::new("binaries")
            .join(host.fmi3_tuple())
            .join(host.library_file(model_identifier)));
    }
    let folder = host.fmi2_folder().ok_or_else(|| {
        anyhow::anyhow!(
            "{}: FMI 2.0 names no binaries folder for this host's platform ({}), so no FMI 2.0 FMU can \
             carry a binary for it",
            archive.display(),
            host.fmi3_tuple()
        )
    })?;
    Ok(Path::new("binaries")
        .join(folder)
        .join(host.library_file(model_identifier)))
}

/// The platform folders under `binaries/` that hold a file, in name order.
fn carried_platforms(entries: &[PathBuf]) -> Vec<String> {
    let mut folders: Vec<String> = entries
        .iter()
        .filter_map(|e| {
            let mut parts = e.components();
            match (parts.next(), parts.next(), parts.next()) {
                (Some(b), Some(folder), Some(_)) if b.as_os_str() == "binaries" => {
                    Some(folder.as_os_str().to_string_lossy().into_owned())
                }
                _ => None,
            }
        })
        .collect();
    folders.sort();
    folders.dedup();
    folders
}

impl FmuArchive {
    /// Read `modelDescription.xml` straight from the archive and check that the shared library
    /// for this platform is listed in it. Writes nothing, however large the archive.
    pub fn open(fmu: &Path) -> Result<Self> {
        let limit = unpack_limit()?;
        let bytes = read_entry(fmu, "modelDescription.xml", limit)?.ok_or_else(|| {
            anyhow::anyhow!(
                "{}: the archive has no modelDescription.xml at its root",
                fmu.display()
            )
        })?;
        let text = String::from_utf8(bytes)
            .map_err(|_| anyhow::anyhow!("{}: modelDescription.xml is not UTF-8", fmu.display()))?;
        // Name the file inside the archive so that positions make sense to the user.
        let shown = PathBuf::from(format!("{}!/modelDescription.xml", fmu.display()));
        let model_description = ModelDescription::parse(&shown, &text)?;
        let library_entry = host_library_entry(fmu, &model_description)?;
        let entries = entry_names(fmu)?;
        if !entries.contains(&library_entry) {
            let carried = carried_platforms(&entries);
            let carried = if carried.is_empty() {
                "it carries no binaries at all".to_string()
            } else {
                format!("it carries binaries for: {}", carried.join(", "))
            };
            bail!(
                "{}: missing binary {} (modelIdentifier \"{}\"): this FMU has no shared library for this \
                 platform ({}); {carried}",
                fmu.display(),
                library_entry.display(),
                model_description.model_identifier,
                Platform::host().map(|p| p.to_string()).unwrap_or_default(),
            );
        }
        Ok(Self {
            source: fmu.to_path_buf(),
            model_description,
            library_entry,
        })
    }

    /// Extract the whole archive into a fresh temporary directory (see [`unzip_into`]).
    pub fn unpack(&self) -> Result<tempfile::TempDir> {
        let dir = tempfile::Builder::new()
            .prefix("harness-fmu-")
            .tempdir()
            .context("cannot create a temporary directory")?;
        unzip_into(&self.source, dir.path())?;
        Ok(dir)
    }
}

/// An FMU unpacked on disk, with its parsed model description.
pub struct UnpackedFmu {
    /// Kept for its `Drop`, which removes the directory.
    dir: tempfile::TempDir,
    pub source: PathBuf,
    pub model_description: ModelDescription,
    library_entry: PathBuf,
}

impl UnpackedFmu {
    /// [`FmuArchive::open`], then unpack it.
    pub fn open(fmu: &Path) -> Result<Self> {
        let archive = FmuArchive::open(fmu)?;
        let dir = archive.unpack()?;
        Ok(Self::from_parts(archive, dir))
    }

    /// An archive already read and the directory it was unpacked into.
    pub fn from_parts(archive: FmuArchive, dir: tempfile::TempDir) -> Self {
        Self {
            dir,
            source: archive.source,
            model_description: archive.model_description,
            library_entry: archive.library_entry,
        }
    }

    pub fn root(&self) -> &Path {
        self.dir.path()
    }

    /// The host's shared library in the unpacked tree.
    pub fn library_path(&self) -> PathBuf {
        self.dir.path().join(&self.library_entry)
    }

    /// The `resources` directory as a native path with a trailing separator, as
    /// `fmi3InstantiateCoSimulation` expects its `resourcePath`.
    pub fn resource_dir(&self) -> String {
        format!(
            "{}{}",
            self.dir.path().join("resources").display(),
            std::path::MAIN_SEPARATOR
        )
    }

    /// `file://` URI of the `resources` directory, as `fmi2Instantiate` expects.
    pub fn resource_uri(&self) -> String {
        format!("file://{}/", self.dir.path().join("resources").display())
    }
}

/// Extract every entry of the zip `archive` into `dest`, refusing entries that would escape it
/// and archives that expand beyond [`unpack_limit`] (see [`unzip_into_limited`]).
pub fn unzip_into(archive: &Path, dest: &Path) -> Result<()> {
    unzip_into_limited(archive, dest, unpack_limit()?)
}

/// The name of entry `i` as the archive spells it, for messages.
fn entry_label<R: Read + io::Seek>(zip: &zip::ZipArchive<R>, i: usize) -> String {
    match zip.name_for_index(i) {
        Some(Ok(n)) => n.to_string(),
        _ => format!("<entry {i} with an unreadable name>"),
    }
}

/// FMI 2.0 §2.3: "The compression method used for the ZIP file must be deflate"; stored entries
/// (as every zip reader reads, and many writers use for small files) are read too. Any other
/// method is refused, naming it, before anything is read.
fn check_method(archive: &Path, label: &str, method: zip::CompressionMethod) -> Result<()> {
    use zip::CompressionMethod::{Deflated, Stored};
    if matches!(method, Stored | Deflated) {
        return Ok(());
    }
    bail!(
        "{}: entry \"{label}\" is compressed with {method}; FMI 2.0 (section 2.3) requires deflate for \
         an FMU's zip entries (stored entries are read too): repack it with deflate",
        archive.display()
    )
}

/// The uncompressed sizes the archive declares for its entries, summed. Each comes from the
/// entry's central-directory record (its zip64 extra field when large). A streaming writer
/// (general-purpose flag bit 3) leaves the local header's sizes at zero and writes them in a data
/// descriptor after the data, then in the central directory: those are known sizes, read here; an
/// unknown size is never taken as infinite. The declared sizes are not trusted either: the
/// extraction counts the bytes actually inflated (see [`unzip_into_limited`]).
fn declared_size<R: Read + io::Seek>(archive: &Path, zip: &mut zip::ZipArchive<R>) -> Result<u128> {
    let mut total = 0u128;
    for i in 0..zip.len() {
        let label = entry_label(zip, i);
        let entry = zip
            .by_index_raw(i)
            .with_context(|| format!("{}: entry \"{label}\": cannot read its header", archive.display()))?;
        check_method(archive, &label, entry.compression())?;
        total += u128::from(entry.size());
    }
    Ok(total)
}

/// [`unzip_into`] with an explicit limit in bytes. The declared sizes ([`declared_size`]) are
/// summed before anything is written; then each entry is inflated through a counter, so that an
/// entry that inflates beyond its declared size (the zip reader refuses it at that size) or an
/// archive beyond `limit` stops while inflating, never more than `limit` + 1 bytes written.
/// Every error names the archive and the entry.
pub fn unzip_into_limited(archive: &Path, dest: &Path, limit: u64) -> Result<()> {
    let mut zip = open_zip(archive)?;
    let declared = declared_size(archive, &mut zip)?;
    if declared > limit as u128 {
        bail!(
            "{}: the archive's entries expand to {declared} bytes, more than the limit of {limit} bytes; \
             refusing to unpack (set {UNPACK_LIMIT_VAR} to raise the limit)",
            archive.display()
        );
    }
    let mut remaining = limit;
    for i in 0..zip.len() {
        let name = entry_label(&zip, i);
        let mut entry = zip
            .by_index(i)
            .with_context(|| format!("{}: entry \"{name}\": cannot read it", archive.display()))?;
        let rel = safe_relative_path(&name).ok_or_else(|| {
            anyhow::anyhow!(
                "{}: entry \"{name}\" points outside the archive; refusing to unpack",
                archive.display()
            )
        })?;
        let out = dest.join(rel);
        let cannot_write = |what: &Path| {
            format!(
                "{}: entry \"{name}\": cannot write {}",
                archive.display(),
                what.display()
            )
        };
        if entry.is_dir() || name.ends_with('\\') {
            std::fs::create_dir_all(&out).with_context(|| cannot_write(&out))?;
            continue;
        }
        if let Some(parent) = out.parent() {
            std::fs::create_dir_all(parent).with_context(|| cannot_write(parent))?;
        }
        let mut f = File::create(&out).with_context(|| cannot_write(&out))?;
        let written = io::copy(&mut (&mut entry).take(remaining + 1), &mut f)
            .with_context(|| format!("{}: entry \"{name}\": cannot extract it", archive.display()))?;
        if written > remaining {
            bail!(
                "{}: entry \"{name}\" expands beyond the limit of {limit} bytes for the whole archive \
                 (its size header is wrong); refusing to unpack (set {UNPACK_LIMIT_VAR} to raise the limit)",
                archive.display()
            );
        }
        remaining -= written;
    }
    Ok(())
}

/// `name` as a path relative to the archive root, or `None` if it is absolute or climbs out.
/// A leading `./` is dropped and `\` is read as `/`, as the FMI implementers' guide asks of
/// importers ("Pathnames and Prefixes") for archives from not-quite-conforming writers.
fn safe_relative_path(name: &str) -> Option<PathBuf> {
    let name = name.replace('\\', "/");
    let p = Path::new(&name);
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

    /// Replace the uncompressed size of the first entry in its local header and in the central
    /// directory, as a forged archive would.
    fn lie_about_size(path: &Path, declared: u32) {
        let mut b = std::fs::read(path).unwrap();
        let local = 22; // PK\x03\x04 header: uncompressed size at offset 22
        assert_eq!(&b[..4], b"PK\x03\x04");
        b[local..local + 4].copy_from_slice(&declared.to_le_bytes());
        let cd = b.windows(4).position(|w| w == b"PK\x01\x02").unwrap();
        b[cd + 24..cd + 28].copy_from_slice(&declared.to_le_bytes());
        std::fs::write(path, b).unwrap();
    }

    #[test]
    fn a_lying_size_header_does_not_get_past_the_limit() {
        let dir = tempfile::tempdir().unwrap();
        let z = dir.path().join("liar.zip");
        let mut w = zip::ZipWriter::new(File::create(&z).unwrap());
        let deflated =
            zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        w.start_file("zeros.bin", deflated).unwrap();
        w.write_all(&vec![0u8; 1 << 20]).unwrap();
        w.finish().unwrap();
        lie_about_size(&z, 100);
        let out = dir.path().join("out");
        let e = format!("{:#}", unzip_into_limited(&z, &out, 4096).unwrap_err());
        // Refused while inflating, at the size the headers declare (the zip reader counts the
        // inflated bytes against it), naming the archive and the entry; at most those 100 bytes
        // are written. The old assertion (any error naming the entry) also passed on an error
        // from anywhere else. Seen to fail once: with the extraction's message put back to
        // the old `cannot extract "zeros.bin"` (which the old assertion accepted).
        assert_eq!(
            e,
            format!(
                "{}: entry \"zeros.bin\": cannot extract it: File is larger than its declared uncompressed size",
                z.display()
            )
        );
        let written = std::fs::metadata(out.join("zeros.bin"))
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(written <= 100, "{written} bytes written");
    }

    /// An archive written by a streaming writer: every entry with general-purpose flag bit 3,
    /// zero sizes in the local headers, the sizes in data descriptors and the central directory.
    fn write_streamed_zip(path: &Path, entries: &[(&str, &[u8])], large_file: bool) {
        let mut z = zip::ZipWriter::new_stream(File::create(path).unwrap());
        for (name, data) in entries {
            let o = zip::write::SimpleFileOptions::default()
                .compression_method(zip::CompressionMethod::Deflated)
                .large_file(large_file);
            z.start_file(*name, o).unwrap();
            z.write_all(data).unwrap();
        }
        z.finish().unwrap();
    }

    #[test]
    fn entries_with_data_descriptors_are_sized_from_what_is_known() {
        let dir = tempfile::tempdir().unwrap();
        for large_file in [false, true] {
            let z = dir.path().join(format!("streamed-{large_file}.zip"));
            write_streamed_zip(
                &z,
                &[("a/one.bin", &[1u8; 3000]), ("two.bin", &[2u8; 3000])],
                large_file,
            );
            let bytes = std::fs::read(&z).unwrap();
            let flags = u16::from_le_bytes([bytes[6], bytes[7]]);
            assert_eq!(flags & 8, 8, "the writer set bit 3 (data descriptor)");
            let out = dir.path().join(format!("out-{large_file}"));
            // Once refused as "expand to 340282366920938463463374607431768211455 bytes" (u128::MAX).
            let e = unzip_into_limited(&z, &out, 5999).unwrap_err().to_string();
            assert!(
                e.contains("expand to 6000 bytes, more than the limit of 5999 bytes"),
                "{e}"
            );
            assert!(!out.exists(), "nothing may be written");
            unzip_into_limited(&z, &out, 6000).unwrap();
            assert_eq!(std::fs::read(out.join("a/one.bin")).unwrap(), [1u8; 3000]);
            assert_eq!(std::fs::read(out.join("two.bin")).unwrap(), [2u8; 3000]);
        }
    }

    #[test]
    fn a_compression_method_fmi_does_not_allow_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let z = dir.path().join("bz.fmu");
        write_zip(&z, &[("modelDescription.xml", b"<x/>")]);
        // Method 12 (BZIP2) in the local header (offset 8) and the central directory (offset 10).
        let mut b = std::fs::read(&z).unwrap();
        b[8..10].copy_from_slice(&12u16.to_le_bytes());
        let cd = b.windows(4).position(|w| w == b"PK\x01\x02").unwrap();
        b[cd + 10..cd + 12].copy_from_slice(&12u16.to_le_bytes());
        std::fs::write(&z, b).unwrap();
        let want = format!(
            "{}: entry \"modelDescription.xml\" is compressed with Bzip2; FMI 2.0 (section 2.3) \
             requires deflate for an FMU's zip entries (stored entries are read too): repack it with deflate",
            z.display()
        );
        let out = dir.path().join("out");
        assert_eq!(
            format!("{:#}", unzip_into_limited(&z, &out, 1 << 20).unwrap_err()),
            want
        );
        assert!(!out.exists(), "nothing may be written");
        assert_eq!(
            format!(
                "{:#}",
                read_entry(&z, "modelDescription.xml", 1 << 20).unwrap_err()
            ),
            want
        );
    }

    #[test]
    fn declared_sizes_beyond_the_limit_are_refused_before_writing() {
        let dir = tempfile::tempdir().unwrap();
        let z = dir.path().join("big.zip");
        write_zip(&z, &[("a.bin", &[0u8; 3000]), ("b.bin", &[0u8; 3000])]);
        let out = dir.path().join("out");
        let e = unzip_into_limited(&z, &out, 5000).unwrap_err().to_string();
        assert!(
            e.contains("expand to 6000 bytes, more than the limit of 5000 bytes"),
            "{e}"
        );
        assert!(!out.exists(), "nothing may be written");
        unzip_into_limited(&z, &out, 6000).unwrap();
        assert_eq!(parse_size("2G").unwrap(), 2 << 30);
        assert_eq!(parse_size(" 512k ").unwrap(), 512 << 10);
        assert!(parse_size("x").is_err());
    }

    #[test]
    fn the_description_is_read_without_unpacking() {
        let dir = tempfile::tempdir().unwrap();
        let ok = dir.path().join("ok.fmu");
        let md = crate::fmu::model_description::tests_support::SAMPLE.as_bytes();
        write_zip(
            &ok,
            &[("./modelDescription.xml", md), ("binaries/linux64/gain.so", b"")],
        );
        let a = FmuArchive::open(&ok).unwrap();
        assert_eq!(a.model_description.model_identifier, "gain");
        assert_eq!(a.library_entry, Path::new("binaries/linux64/gain.so"));
        let e = format!("{:#}", read_entry(&ok, "modelDescription.xml", 10).unwrap_err());
        assert!(e.contains("more than the limit of 10 bytes"), "{e}");
    }

    #[test]
    fn path_traversal_is_rejected() {
        assert!(safe_relative_path("../evil").is_none());
        assert!(safe_relative_path("/etc/passwd").is_none());
        assert!(safe_relative_path("a/../../b").is_none());
        assert!(safe_relative_path("..\\evil").is_none());
        assert!(safe_relative_path("a\\..\\..\\b").is_none());
        assert_eq!(
            safe_relative_path("binaries\\linux64\\x.so"),
            Some(PathBuf::from("binaries/linux64/x.so"))
        );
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
        assert!(e.ends_with("it carries no binaries at all"), "{e}");

        // Binaries for other platforms only: the error names them (and the host's).
        let other = dir.path().join("other.fmu");
        write_zip(
            &other,
            &[
                ("modelDescription.xml", md),
                ("binaries/win64/gain.dll", b""),
                ("binaries/darwin64/gain.dylib", b""),
                ("binaries/linux64/", b""),
            ],
        );
        let e = FmuArchive::open(&other).err().unwrap().to_string();
        assert!(
            e.ends_with(
                "missing binary binaries/linux64/gain.so (modelIdentifier \"gain\"): this FMU has no \
                 shared library for this platform (linux64); it carries binaries for: darwin64, win64"
            ),
            "{e}"
        );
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
