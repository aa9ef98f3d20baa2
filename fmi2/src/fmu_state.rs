//! FMU state snapshots (`fmi2GetFMUstate` …) and their serialised form.
//!
//! Layout of the serialised bytes (all integers little-endian):
//! `b"EHRAFMU\x02"` magic (8) · format version u16 · GUID length u16 · GUID bytes ·
//! payload length u32 · payload (postcard: lifecycle data + the model) · FNV-1a 64 checksum of
//! everything before it (8). A buffer from another FMU (GUID), of another format version, cut short
//! or altered is rejected with a message saying which.

use serde::{Deserialize, Serialize};

use fmi_ffi::fmu_state::{FmuStateHost, FmuStateNames};
use fmi2_sys::*;

use crate::instance::Instance;
use crate::lifecycle::{Interface, LifecycleState, allowed};
use crate::model::Model;

const MAGIC: &[u8; 8] = b"EHRAFMU\x02";
/// 3: the snapshot carries the instance's interface (Co-Simulation or Model Exchange) and the
/// Model Exchange states (event mode, continuous-time mode).
const FORMAT_VERSION: u16 = 3;

/// Everything about an instance that determines its future, except its identity and logger.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(bound = "M: Model")]
pub struct Snapshot<M: Model> {
    /// The interface of the instance it was taken from; restored only into one of the same.
    pub interface: Interface,
    pub state: LifecycleState,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
    pub terminated: bool,
    pub model: M,
}

/// The tag of our `fmi2FMUstate` boxes (`fmi_ffi::TaggedBox`).
pub const STATE_TAG: u64 = 0x5354_4154_4546_4d55; // "UMFETATS"

pub fn serialize<M: Model>(snapshot: &Snapshot<M>, guid: &str) -> Result<Vec<u8>, String> {
    let payload = postcard::to_allocvec(snapshot).map_err(|e| format!("cannot encode the FMU state: {e}"))?;
    fmi_model::table::frame(MAGIC, FORMAT_VERSION, guid, &payload)
}

pub fn deserialize<M: Model>(bytes: &[u8], guid: &str) -> Result<Snapshot<M>, String> {
    let payload = fmi_model::table::unframe(bytes, MAGIC, FORMAT_VERSION, guid)?;
    let snapshot: Snapshot<M> =
        postcard::from_bytes(payload).map_err(|e| format!("serialized FMU state cannot be decoded: {e}"))?;
    Ok(snapshot)
}

/// The FMU-state functions of an instance (FMI 2.0 §2.1.8) are `fmi_ffi::fmu_state`'s, with the
/// FMI 2.0 names, state check, snapshot and byte format given here.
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
        Snapshot {
            interface: self.interface,
            state: self.state,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            last_successful_time: self.last_successful_time,
            terminated: self.terminated,
            model: self.model.clone(),
        }
    }

    fn restore(&mut self, snapshot: &Snapshot<M>) -> Result<(), String> {
        if snapshot.interface != self.interface {
            return Err(format!(
                "the FMU state was taken from a {} instance, this instance is {}",
                snapshot.interface.name(),
                self.interface.name()
            ));
        }
        self.state = snapshot.state;
        self.time = snapshot.time;
        self.start_time = snapshot.start_time;
        self.stop_time = snapshot.stop_time;
        self.last_successful_time = snapshot.last_successful_time;
        self.terminated = snapshot.terminated;
        self.model = snapshot.model.clone();
        Ok(())
    }

    fn encode(&self, snapshot: &Snapshot<M>) -> Result<Vec<u8>, String> {
        serialize(snapshot, self.guid)
    }

    fn decode(&self, bytes: &[u8]) -> Result<Snapshot<M>, String> {
        deserialize::<M>(bytes, self.guid)
    }
}
