//! Loading an FMU's shared library and resolving the FMI 3.0 functions a Co-Simulation master
//! calls, up front, so that a missing symbol is reported at load time, not mid-run (feature
//! `loader`). The raw function table, for the master (`harness`, which keeps it private behind its
//! checked call point) and for tests that call the C ABI themselves.

use std::fmt;
use std::path::Path;

use crate::*;

/// A binary that cannot be loaded, or lacks FMI functions; the message names the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadError(pub String);

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for LoadError {}

macro_rules! library {
    ($( $field:ident : $name:literal => $ty:ty, )*) => {
        /// The resolved FMI 3.0 Co-Simulation C API of one FMU binary. The `Library` is kept
        /// alive as long as the pointers.
        pub struct Fmi3Library {
            $( #[doc = concat!("`", $name, "`")] pub $field: $ty, )*
            /// Declared last so that it is dropped (unloaded) after nothing can use the pointers.
            _lib: libloading::Library,
        }

        /// The functions [`Fmi3Library::load`] resolves: every common and Co-Simulation function
        /// a master calls (not the Model Exchange or Scheduled Execution ones, nor the clock,
        /// interval and derivative functions the master does not use).
        pub const MASTER_FUNCTIONS: &[&str] = &[$($name),*];

        impl Fmi3Library {
            /// Load `path` and resolve every function of [`MASTER_FUNCTIONS`].
            pub fn load(path: &Path) -> Result<Self, LoadError> {
                // SAFETY: loading a shared library runs its initialisers. An FMU binary is code
                // the user asked us to run; there is no way to load it without trusting them.
                let lib = unsafe { libloading::Library::new(path) }.map_err(|e| {
                    LoadError(format!("cannot load the FMU binary {}: {}", path.display(), with_cause(&e)))
                })?;
                let missing: Vec<&str> = MASTER_FUNCTIONS
                    .iter()
                    .copied()
                    // SAFETY: only looks the symbol up; the pointer is not called here.
                    .filter(|name| unsafe { lib.get::<*const ()>(name.as_bytes()) }.is_err())
                    .collect();
                if !missing.is_empty() {
                    return Err(LoadError(format!(
                        "the FMU binary {} does not export {} of the FMI 3.0 Co-Simulation functions: {}",
                        path.display(),
                        missing.len(),
                        missing.join(", ")
                    )));
                }
                Ok(Self {
                    $( $field: {
                        // SAFETY: the symbol exists (checked above) and the FMI 3.0 standard
                        // fixes its C signature, which `$ty` transcribes (checked against the
                        // standard's fmi3FunctionTypes.h by tests/c_headers.rs). The pointer stays
                        // valid while `_lib` is loaded, and `_lib` lives in the same struct.
                        let s: libloading::Symbol<'_, $ty> = unsafe { lib.get($name.as_bytes()) }
                            .map_err(|e| LoadError(format!("{}: {}: {}", path.display(), $name, with_cause(&e))))?;
                        *s
                    }, )*
                    _lib: lib,
                })
            }
        }
    };
}

library! {
    get_version: "fmi3GetVersion" => fmi3GetVersionTYPE,
    set_debug_logging: "fmi3SetDebugLogging" => fmi3SetDebugLoggingTYPE,
    instantiate_co_simulation: "fmi3InstantiateCoSimulation" => fmi3InstantiateCoSimulationTYPE,
    free_instance: "fmi3FreeInstance" => fmi3FreeInstanceTYPE,
    enter_initialization_mode: "fmi3EnterInitializationMode" => fmi3EnterInitializationModeTYPE,
    exit_initialization_mode: "fmi3ExitInitializationMode" => fmi3ExitInitializationModeTYPE,
    terminate: "fmi3Terminate" => fmi3TerminateTYPE,
    reset: "fmi3Reset" => fmi3ResetTYPE,
    get_float32: "fmi3GetFloat32" => fmi3GetFloat32TYPE,
    get_float64: "fmi3GetFloat64" => fmi3GetFloat64TYPE,
    get_int8: "fmi3GetInt8" => fmi3GetInt8TYPE,
    get_uint8: "fmi3GetUInt8" => fmi3GetUInt8TYPE,
    get_int16: "fmi3GetInt16" => fmi3GetInt16TYPE,
    get_uint16: "fmi3GetUInt16" => fmi3GetUInt16TYPE,
    get_int32: "fmi3GetInt32" => fmi3GetInt32TYPE,
    get_uint32: "fmi3GetUInt32" => fmi3GetUInt32TYPE,
    get_int64: "fmi3GetInt64" => fmi3GetInt64TYPE,
    get_uint64: "fmi3GetUInt64" => fmi3GetUInt64TYPE,
    get_boolean: "fmi3GetBoolean" => fmi3GetBooleanTYPE,
    get_string: "fmi3GetString" => fmi3GetStringTYPE,
    get_binary: "fmi3GetBinary" => fmi3GetBinaryTYPE,
    set_float32: "fmi3SetFloat32" => fmi3SetFloat32TYPE,
    set_float64: "fmi3SetFloat64" => fmi3SetFloat64TYPE,
    set_int8: "fmi3SetInt8" => fmi3SetInt8TYPE,
    set_uint8: "fmi3SetUInt8" => fmi3SetUInt8TYPE,
    set_int16: "fmi3SetInt16" => fmi3SetInt16TYPE,
    set_uint16: "fmi3SetUInt16" => fmi3SetUInt16TYPE,
    set_int32: "fmi3SetInt32" => fmi3SetInt32TYPE,
    set_uint32: "fmi3SetUInt32" => fmi3SetUInt32TYPE,
    set_int64: "fmi3SetInt64" => fmi3SetInt64TYPE,
    set_uint64: "fmi3SetUInt64" => fmi3SetUInt64TYPE,
    set_boolean: "fmi3SetBoolean" => fmi3SetBooleanTYPE,
    set_string: "fmi3SetString" => fmi3SetStringTYPE,
    set_binary: "fmi3SetBinary" => fmi3SetBinaryTYPE,
    get_fmu_state: "fmi3GetFMUState" => fmi3GetFMUStateTYPE,
    set_fmu_state: "fmi3SetFMUState" => fmi3SetFMUStateTYPE,
    free_fmu_state: "fmi3FreeFMUState" => fmi3FreeFMUStateTYPE,
    serialized_fmu_state_size: "fmi3SerializedFMUStateSize" => fmi3SerializedFMUStateSizeTYPE,
    serialize_fmu_state: "fmi3SerializeFMUState" => fmi3SerializeFMUStateTYPE,
    deserialize_fmu_state: "fmi3DeserializeFMUState" => fmi3DeserializeFMUStateTYPE,
    do_step: "fmi3DoStep" => fmi3DoStepTYPE,
}

/// libloading's error with the loader's own words (its `source`: "undefined symbol: ...").
fn with_cause(e: &libloading::Error) -> String {
    match std::error::Error::source(e) {
        Some(cause) => format!("{e}: {cause}"),
        None => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seen failing with a misspelt name in the table ("fmi3DoStepp" was reported missing from
    /// every binary, the FMUs' too).
    #[test]
    fn a_library_without_fmi3_symbols_is_a_clear_error() {
        for name in MASTER_FUNCTIONS {
            assert!(
                SIGNATURES.iter().any(|s| s.name == *name),
                "{name} is not an FMI 3.0 function"
            );
        }
        let e = Fmi3Library::load(Path::new("libm.so.6"))
            .err()
            .unwrap()
            .to_string();
        let n = MASTER_FUNCTIONS.len();
        assert!(e.contains(&format!("does not export {n} of the FMI 3.0")), "{e}");
        assert!(e.contains("fmi3DoStep"), "{e}");
        let e = Fmi3Library::load(Path::new("/nonexistent/x.so"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("cannot load the FMU binary /nonexistent/x.so"), "{e}");
    }
}
