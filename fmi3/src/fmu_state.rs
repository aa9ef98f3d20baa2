//! FMU state snapshots (`fmi3GetFMUState` …) and their serialised form: the frame of
//! `fmi_model::table::frame` (magic `EHRAFMU\x03`, format version, instantiation token, postcard
//! payload, checksum), shared with the FMI 2.0 adapter. A buffer of another FMU, of the FMI 2.0
//! adapter, of another format version, cut short or altered is refused with a message saying which.

use fmi_ffi::fmu_state::{FmuStateHost, FmuStateNames};
use fmi_model::table::{decode_state, encode_state};
use fmi3_sys::*;

use crate::Model;
use crate::instance::Instance;
use crate::state::{State, allowed};

const MAGIC: &[u8; 8] = b"EHRAFMU\x03";
const FORMAT_VERSION: u16 = 1;

/// Everything about an instance that determines its future, except its identity and logger
/// (`fmi_model::instance::Snapshot`; FMI 3.0 keeps nothing besides).
pub type Snapshot<M> = fmi_model::instance::Snapshot<State, M, ()>;

/// The tag of our `fmi3FMUState` boxes (`fmi_ffi::TaggedBox`).
pub const STATE_TAG: u64 = 0x5354_4154_4546_4d33; // "3MFETATS"

/// The FMU-state functions of an instance (FMI 3.0 §2.2.6.4) are `fmi_ffi::fmu_state`'s, with
/// the FMI 3.0 names, state check and byte format given here; the snapshot is the core's.
impl<M: Model> FmuStateHost for Instance<M> {
    type Snapshot = Snapshot<M>;
    const OK: fmi3Status = fmi3OK;
    const NAMES: FmuStateNames = FmuStateNames {
        get: "fmi3GetFMUState",
        set: "fmi3SetFMUState",
        free: "fmi3FreeFMUState",
        serialized_size: "fmi3SerializedFMUStateSize",
        serialize: "fmi3SerializeFMUState",
        deserialize: "fmi3DeserializeFMUState",
        pointer: "FMUState",
    };
    const STATE_TAG: u64 = STATE_TAG;

    fn enter_fmu_state_function(&mut self, function: &str) -> Result<(), fmi3Status> {
        self.enter(function, allowed::FMU_STATE)
    }

    fn error(&mut self, message: &str) -> fmi3Status {
        self.fail(fmi3Error, message)
    }

    fn null_argument(&mut self, function: &str, what: &str, n: usize) -> fmi3Status {
        self.core.null_argument(function, what, n)
    }

    fn snapshot(&self) -> Snapshot<M> {
        self.core.snapshot(())
    }

    fn restore(&mut self, snapshot: &Snapshot<M>) -> Result<(), String> {
        self.core.restore(snapshot)
    }

    fn encode(&self, snapshot: &Snapshot<M>) -> Result<Vec<u8>, String> {
        encode_state(MAGIC, FORMAT_VERSION, self.token, snapshot)
    }

    fn decode(&self, bytes: &[u8]) -> Result<Snapshot<M>, String> {
        decode_state(bytes, MAGIC, FORMAT_VERSION, self.token)
    }
}
