//! FMU state snapshots (`fmi3GetFMUState` …) and their serialised form: the frame of
//! `fmi_model::table::frame` (magic `EHRAFMU\x03`, format version, instantiation token, postcard
//! payload, checksum), shared with the FMI 2.0 adapter. A buffer of another FMU, of the FMI 2.0
//! adapter, of another format version, cut short or altered is refused with a message saying which.

use serde::{Deserialize, Serialize};

use fmi_ffi::fmu_state::{FmuStateHost, FmuStateNames};
use fmi_model::table::{frame, unframe};
use fmi3_sys::*;

use crate::Model;
use crate::instance::Instance;
use crate::state::{Interface, State, allowed};

const MAGIC: &[u8; 8] = b"EHRAFMU\x03";
const FORMAT_VERSION: u16 = 1;

/// Everything about an instance that determines its future, except its identity and logger.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(bound = "M: Model")]
pub struct Snapshot<M: Model> {
    pub interface: Interface,
    pub state: State,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub terminated: bool,
    pub model: M,
}

/// The tag of our `fmi3FMUState` boxes (`fmi_ffi::TaggedBox`).
pub const STATE_TAG: u64 = 0x5354_4154_4546_4d33; // "3MFETATS"

pub fn serialize<M: Model>(snapshot: &Snapshot<M>, token: &str) -> Result<Vec<u8>, String> {
    let payload = postcard::to_allocvec(snapshot).map_err(|e| format!("cannot encode the FMU state: {e}"))?;
    frame(MAGIC, FORMAT_VERSION, token, &payload)
}

pub fn deserialize<M: Model>(bytes: &[u8], token: &str) -> Result<Snapshot<M>, String> {
    let payload = unframe(bytes, MAGIC, FORMAT_VERSION, token)?;
    postcard::from_bytes(payload).map_err(|e| format!("serialized FMU state cannot be decoded: {e}"))
}

/// The FMU-state functions of an instance (FMI 3.0 §2.2.6.4) are `fmi_ffi::fmu_state`'s, with
/// the FMI 3.0 names, state check, snapshot and byte format given here.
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
        Snapshot {
            interface: self.interface,
            state: self.state,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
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
        self.terminated = snapshot.terminated;
        self.model = snapshot.model.clone();
        Ok(())
    }

    fn encode(&self, snapshot: &Snapshot<M>) -> Result<Vec<u8>, String> {
        serialize(snapshot, self.token)
    }

    fn decode(&self, bytes: &[u8]) -> Result<Snapshot<M>, String> {
        deserialize::<M>(bytes, self.token)
    }
}
