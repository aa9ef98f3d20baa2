//! A loaded FMU ([`Fmu`]: unpacked archive + resolved library, shared by all its instances), of
//! either FMI version; its instances are [`super::Instance`] (FMI 2.0) and [`super::Instance3`].

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use anyhow::{Context, Result, bail};
use fmi2_sys::loader::Fmi2Library;
use fmi3_sys::loader::Fmi3Library;

use super::archive::{FmuArchive, UnpackedFmu};
use super::model_description::{FmiVersion, ModelDescription};

/// The loaded C API of an FMU binary, of the version its description declares.
pub(crate) enum Library {
    V2(Fmi2Library),
    V3(Fmi3Library),
}

/// An FMU unpacked once and loaded once; instantiate it as many times as needed (also from several
/// threads: each instance is used by one thread at a time).
///
/// Opening ([`Fmu::open`]) only reads `modelDescription.xml` from the archive (nothing is
/// unpacked); [`Fmu::load_library`], at the latest the first [`super::Instance::new`], unpacks the
/// archive and loads (`dlopen`) the shared library. The master checks everything that needs only
/// the XML (scenario, connections, algebraic loops) between the two, so that a bad input never
/// runs an FMU's code.
pub struct Fmu {
    // Field order matters: the library must be unloaded before its directory is removed.
    lib: OnceLock<Library>,
    /// Serialises the first load (OnceLock cannot run a fallible initialiser on stable Rust).
    loading: Mutex<()>,
    /// Filled by the first load; dropped (directory removed) after the library is unloaded.
    unpacked: OnceLock<UnpackedFmu>,
    archive: FmuArchive,
}

impl Fmu {
    /// Parse the model description (read from the archive, nothing unpacked); check that the
    /// binary for this platform is in the archive. Does not load it.
    pub fn open(path: &Path) -> Result<Arc<Self>> {
        if !path.exists() {
            bail!("FMU file {} does not exist", path.display());
        }
        let archive = FmuArchive::open(path)?;
        let unsupported = archive.model_description.unsupported();
        if !unsupported.is_empty() {
            bail!(
                "FMU {} (FMI {}) needs what the harness does not do: {}; refusing to load it",
                path.display(),
                archive.model_description.fmi_version,
                unsupported.join("; ")
            );
        }
        Ok(Arc::new(Self {
            lib: OnceLock::new(),
            loading: Mutex::new(()),
            unpacked: OnceLock::new(),
            archive,
        }))
    }

    /// [`Fmu::open`], then [`Fmu::load_library`].
    pub fn load(path: &Path) -> Result<Arc<Self>> {
        let fmu = Self::open(path)?;
        fmu.load_library()?;
        Ok(fmu)
    }

    /// Unpack the archive, load the shared library and resolve the FMI functions (once; later
    /// calls return it).
    pub fn load_library(&self) -> Result<()> {
        self.library_table().map(|_| ())
    }

    /// Load the library (see [`Fmu::load_library`]) and return it.
    pub(crate) fn library_table(&self) -> Result<&Library> {
        if let Some(lib) = self.lib.get() {
            return Ok(lib);
        }
        let _guard = self.loading.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(lib) = self.lib.get() {
            return Ok(lib);
        }
        if self.archive.model_description.can_run_asynchronously {
            bail!(
                "FMU {} declares canRunAsynchronuously=\"true\": the harness steps synchronously and \
                 does not support asynchronous steps (fmi2Pending); refusing to load it",
                self.archive.source.display()
            );
        }
        let source = || format!("FMU {}", self.archive.source.display());
        let unpacked = match self.unpacked.get() {
            Some(u) => u,
            None => {
                // Its errors name the archive already.
                let dir = self.archive.unpack()?;
                let parts = FmuArchive {
                    source: self.archive.source.clone(),
                    model_description: self.archive.model_description.clone(),
                    library_entry: self.archive.library_entry.clone(),
                };
                self.unpacked.get_or_init(|| UnpackedFmu::from_parts(parts, dir))
            }
        };
        let lib = match self.archive.model_description.fmi_version {
            FmiVersion::V2 => Library::V2(Fmi2Library::load(&unpacked.library_path()).with_context(source)?),
            FmiVersion::V3 => Library::V3(Fmi3Library::load(&unpacked.library_path()).with_context(source)?),
        };
        Ok(self.lib.get_or_init(|| lib))
    }

    /// Whether the binary has been loaded: checks made before loading (a sweep's study file, a
    /// plan) can prove they loaded nothing.
    pub fn is_loaded(&self) -> bool {
        self.lib.get().is_some()
    }

    pub fn model_description(&self) -> &ModelDescription {
        &self.archive.model_description
    }

    pub fn source(&self) -> &Path {
        &self.archive.source
    }

    /// `file://` URI of the unpacked `resources` directory (after [`Fmu::load_library`]).
    pub(crate) fn resource_uri(&self) -> Option<String> {
        self.unpacked.get().map(UnpackedFmu::resource_uri)
    }

    /// The unpacked `resources` directory with a trailing separator (FMI 3.0's `resourcePath`).
    pub(crate) fn resource_dir(&self) -> Option<String> {
        self.unpacked.get().map(UnpackedFmu::resource_dir)
    }

    /// Where the unpacked shared library is (after [`Fmu::load_library`]), for tools that load
    /// it themselves (the tests that drive the C ABI the way a careless master would).
    pub fn library_path(&self) -> Option<PathBuf> {
        self.unpacked.get().map(UnpackedFmu::library_path)
    }

    /// The FMI version the description declares (and the binary is loaded as).
    pub fn fmi_version(&self) -> FmiVersion {
        self.archive.model_description.fmi_version
    }

    /// The loaded FMI 2.0 C API; only FMI 2.0 instances call it (through their call point).
    #[inline]
    pub(crate) fn library(&self) -> &Fmi2Library {
        match self.lib.get() {
            Some(Library::V2(lib)) => lib,
            _ => unreachable!("an FMI 2.0 Instance exists only after its FMU's FMI 2.0 library was loaded"),
        }
    }

    /// The loaded FMI 3.0 C API; only FMI 3.0 instances call it (through their call point).
    #[inline]
    pub(crate) fn library3(&self) -> &Fmi3Library {
        match self.lib.get() {
            Some(Library::V3(lib)) => lib,
            _ => unreachable!("an FMI 3.0 instance exists only after its FMU's FMI 3.0 library was loaded"),
        }
    }
}
