//! FMU state snapshots (`fmi2GetFMUstate` …) and their serialised form.
//!
//! Layout of the serialised bytes (all integers little-endian):
//! `b"EHRAFMU\x02"` magic (8) · format version u16 · GUID length u16 · GUID bytes ·
//! payload length u32 · payload (postcard: lifecycle data + the model) · FNV-1a 64 checksum of
//! everything before it (8). A buffer from another FMU (GUID), of another format version, cut short
//! or altered is refused with a message saying which.

use fmi_ffi::fmu_state::{FmuStateHost, FmuStateNames};
use fmi_model::table::{decode_state, encode_state};
use fmi2_sys::*;

use crate::instance::Instance;
use crate::lifecycle::{LifecycleState, allowed};
use crate::model::Model;

const MAGIC: &[u8; 8] = b"EHRAFMU\x02";
/// 3: the snapshot carries the instance's interface (Co-Simulation or Model Exchange) and the
/// Model Exchange states (event mode, continuous-time mode).
const FORMAT_VERSION: u16 = 3;

/// Everything about an instance that determines its future, except its identity and logger
/// (`fmi_model::instance::Snapshot`, with FMI 2.0's last successful time besides).
pub type Snapshot<M> = fmi_model::instance::Snapshot<LifecycleState, M, f64>;

/// The tag of our `fmi2FMUstate` boxes (`fmi_ffi::TaggedBox`).
pub const STATE_TAG: u64 = 0x5354_4154_4546_4d55; // "UMFETATS"

/// The FMU-state functions of an instance (FMI 2.0 §2.1.8) are `fmi_ffi::fmu_state`'s, with the
/// FMI 2.0 names, state check and byte format given here; the snapshot is the core's.
impl<M: Model> FmuStateHost for Instance<M> {
    type Snapshot = Snapshot<M>;
    const OK: fmi2Status = fmi2OK;
    const NAMES: FmuStateNames = FmuStateNames {
        get: "fmi2GetFMUstate",
        set: "fmi2SetFMUstate",
        free: "fmi2FreeFMUstate",
        serialized_size: "fmi2SerializedFMUstateSize",
        serialize: "fmi2SerializeFMUstate",
        deserialize: "fmi2DeSerializeFMUstate",
        pointer: "FMUstate",
    };
    const STATE_TAG: u64 = STATE_TAG;

    fn enter_fmu_state_function(&mut self, function: &str) -> Result<(), fmi2Status> {
        self.enter(function, allowed::FMU_STATE)
    }

    fn error(&mut self, message: &str) -> fmi2Status {
        self.fail(fmi2Error, message)
    }

    fn null_argument(&mut self, function: &str, what: &str, n: usize) -> fmi2Status {
        self.core.null_argument(function, what, n)
    }

    fn snapshot(&self) -> Snapshot<M> {
        self.core.snapshot(self.last_successful_time)
    }

    fn restore(&mut self, snapshot: &Snapshot<M>) -> Result<(), String> {
        self.last_successful_time = self.core.restore(snapshot)?;
        Ok(())
    }

    fn encode(&self, snapshot: &Snapshot<M>) -> Result<Vec<u8>, String> {
        encode_state(MAGIC, FORMAT_VERSION, self.guid, snapshot)
    }

    fn decode(&self, bytes: &[u8]) -> Result<Snapshot<M>, String> {
        decode_state(bytes, MAGIC, FORMAT_VERSION, self.guid)
    }
}
