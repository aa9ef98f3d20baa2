//! An FMI 3.0 binary of a packaged archive (`target/fmu/fmi3/<id>.fmu`), unpacked and loaded for
//! the tests that drive its C ABI directly (`fmi3_abi.rs`, `fmi3_state_matrix.rs`,
//! `fmi3_misuse.rs`), and a logger callback that keeps the messages.

use std::ffi::{CStr, CString};
use std::path::PathBuf;
use std::sync::Mutex;

use fmi3_sys::*;

use crate::raw::fmu_dir;

/// One FMI 3.0 binary (x86_64-linux), unpacked from its archive and loaded, with the archive's
/// instantiation token.
pub struct Fmi3Lib {
    pub lib: libloading::Library,
    pub token: CString,
    dir: PathBuf,
}

impl Fmi3Lib {
    /// `target/fmu/fmi3/<identifier>.fmu` (or `$EHRA_FMU_DIR/fmi3/`), unpacked into a directory
    /// of its own (`tag`, the process and the thread make it unique, so tests may run at once).
    pub fn open(identifier: &str, tag: &str) -> Self {
        let fmu = fmu_dir().join("fmi3").join(format!("{identifier}.fmu"));
        assert!(
            fmu.is_file(),
            "{} is missing: run `cargo xtask package`",
            fmu.display()
        );
        let limit = 1 << 28;
        let xml = harness::fmu::archive::read_entry(&fmu, "modelDescription.xml", limit)
            .unwrap()
            .expect("modelDescription.xml");
        let xml = String::from_utf8(xml).unwrap();
        let token = xml
            .split("instantiationToken=\"")
            .nth(1)
            .and_then(|s| s.split('"').next())
            .expect("an instantiationToken")
            .to_string();
        let so =
            harness::fmu::archive::read_entry(&fmu, &format!("binaries/x86_64-linux/{identifier}.so"), limit)
                .unwrap()
                .expect("binaries/x86_64-linux/<id>.so");
        let dir = std::env::temp_dir().join(format!(
            "fmi3-{tag}-{identifier}-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("{identifier}.so"));
        std::fs::write(&path, so).unwrap();
        // SAFETY: our own FMU binary; loading runs no initialisers with preconditions.
        let lib = unsafe { libloading::Library::new(&path) }.unwrap();
        Self {
            lib,
            token: CString::new(token).unwrap(),
            dir,
        }
    }

    /// The function `name` of the binary, as the function-pointer type `T` (an `fmi3-sys` type).
    pub fn sym<T: Copy>(&self, name: &str) -> T {
        // SAFETY: `T` is the fmi3-sys type of `name` (the caller's choice, checked against the
        // standard's header by fmi3-sys's own test); the library outlives the copy's use in a test.
        *unsafe { self.lib.get::<T>(name.as_bytes()) }.unwrap_or_else(|e| panic!("{name}: {e}"))
    }
}

impl Drop for Fmi3Lib {
    fn drop(&mut self) {
        // The unpacked copy (unlinking a loaded shared object is harmless on Linux).
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The messages an instance logged, in order; passed as its `fmi3InstanceEnvironment`.
#[derive(Debug, Default)]
pub struct Messages(pub Mutex<Vec<String>>);

/// The `fmi3LogMessageCallback` that appends to the [`Messages`] behind the environment.
///
/// # Safety
/// `env` must point to a live [`Messages`]; `message` must be a NUL-terminated string.
pub unsafe extern "C" fn logger(
    env: fmi3InstanceEnvironment,
    _s: fmi3Status,
    _c: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the caller's contract.
    let (messages, text) = unsafe { (&*(env as *const Messages), CStr::from_ptr(message)) };
    messages
        .0
        .lock()
        .unwrap()
        .push(text.to_string_lossy().into_owned());
}
