//! FMU state snapshots (`fmi3GetFMUState` …) and their serialised form: the frame of
//! `fmi_model::table::frame` (magic `EHRAFMU\x03`, format version, instantiation token, postcard
//! payload, checksum), shared with the FMI 2.0 adapter. A buffer of another FMU, of the FMI 2.0
//! adapter, of another format version, cut short or altered is refused with a message saying which.

use serde::{Deserialize, Serialize};

use fmi_ffi::{BoxRef, TaggedBox};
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

/// A boxed snapshot handed to the importer as an opaque `fmi3FMUState`.
pub type StateBox<M> = TaggedBox<Snapshot<M>>;

pub const STATE_TAG: u64 = 0x5354_4154_4546_4d33; // "3MFETATS"

/// What `ffi.rs` found behind an `fmi3FMUState` argument.
pub type StateRef<'a, M> = BoxRef<'a, Snapshot<M>>;

pub fn serialize<M: Model>(snapshot: &Snapshot<M>, token: &str) -> Result<Vec<u8>, String> {
    let payload = postcard::to_allocvec(snapshot).map_err(|e| format!("cannot encode the FMU state: {e}"))?;
    frame(MAGIC, FORMAT_VERSION, token, &payload)
}

pub fn deserialize<M: Model>(bytes: &[u8], token: &str) -> Result<Snapshot<M>, String> {
    let payload = unframe(bytes, MAGIC, FORMAT_VERSION, token)?;
    postcard::from_bytes(payload).map_err(|e| format!("serialized FMU state cannot be decoded: {e}"))
}

impl<M: Model> Instance<M> {
    /// `fmi3GetFMUState`: `slot` is the out-argument (`None`: NULL), `current` what it points
    /// to: NULL asks for a new state, one of ours is overwritten.
    pub fn get_fmu_state(&mut self, slot: Option<&mut fmi3FMUState>, current: StateRef<'_, M>) -> fmi3Status {
        const F: &str = "fmi3GetFMUState";
        let slot = match self.fmu_state_slot(F, slot) {
            Ok(slot) => slot,
            Err(s) => return s,
        };
        match current {
            StateRef::Null => {
                *slot = TaggedBox::into_raw(STATE_TAG, self.snapshot());
                fmi3OK
            }
            StateRef::Ours(existing) => {
                existing.value = self.snapshot();
                fmi3OK
            }
            StateRef::Foreign => self.not_our_state(F),
        }
    }

    pub fn set_fmu_state(&mut self, state: StateRef<'_, M>) -> fmi3Status {
        const F: &str = "fmi3SetFMUState";
        match self
            .enter(F, allowed::FMU_STATE)
            .and_then(|()| self.our_state(F, state))
        {
            Ok(b) if b.value.interface != self.interface => {
                let m = format!(
                    "{F}: the FMU state was taken from a {} instance, this instance is {}",
                    b.value.interface.name(),
                    self.interface.name()
                );
                self.fail(fmi3Error, &m)
            }
            Ok(b) => {
                let s = b.value.clone();
                self.state = s.state;
                self.time = s.time;
                self.start_time = s.start_time;
                self.stop_time = s.stop_time;
                self.terminated = s.terminated;
                self.model = s.model;
                fmi3OK
            }
            Err(s) => s,
        }
    }

    pub fn free_fmu_state(
        &mut self,
        slot: Option<&mut fmi3FMUState>,
        current: StateRef<'_, M>,
        free: impl FnOnce(&mut StateBox<M>),
    ) -> fmi3Status {
        const F: &str = "fmi3FreeFMUState";
        let slot = match self.fmu_state_slot(F, slot) {
            Ok(slot) => slot,
            Err(s) => return s,
        };
        match current {
            StateRef::Null => fmi3OK,
            StateRef::Ours(b) => {
                free(b);
                *slot = std::ptr::null_mut();
                fmi3OK
            }
            StateRef::Foreign => self.not_our_state(F),
        }
    }

    pub fn serialized_fmu_state_size(
        &mut self,
        state: StateRef<'_, M>,
        size: Option<&mut usize>,
    ) -> fmi3Status {
        const F: &str = "fmi3SerializedFMUStateSize";
        if let Err(s) = self.enter(F, allowed::FMU_STATE) {
            return s;
        }
        let Some(size) = size else {
            return self.null_argument(F, "size", 1);
        };
        match self
            .our_state(F, state)
            .and_then(|b| self.serialize_state(F, &b.value))
        {
            Ok(bytes) => {
                *size = bytes.len();
                fmi3OK
            }
            Err(s) => s,
        }
    }

    pub fn serialize_fmu_state(
        &mut self,
        state: StateRef<'_, M>,
        buffer: Option<&mut [u8]>,
        size: usize,
    ) -> fmi3Status {
        const F: &str = "fmi3SerializeFMUState";
        let data = match self
            .enter(F, allowed::FMU_STATE)
            .and_then(|()| self.our_state(F, state))
            .and_then(|b| self.serialize_state(F, &b.value))
        {
            Ok(d) => d,
            Err(s) => return s,
        };
        if size < data.len() {
            let m = format!("{F}: buffer of {size} bytes is too small, {} needed", data.len());
            return self.fail(fmi3Error, &m);
        }
        match buffer {
            Some(out) => out[..data.len()].copy_from_slice(&data),
            None => return self.null_argument(F, "serializedState", size),
        }
        fmi3OK
    }

    pub fn deserialize_fmu_state(
        &mut self,
        bytes: Option<&[u8]>,
        size: usize,
        slot: Option<&mut fmi3FMUState>,
        current: StateRef<'_, M>,
    ) -> fmi3Status {
        const F: &str = "fmi3DeserializeFMUState";
        let slot = match self.fmu_state_slot(F, slot) {
            Ok(slot) => slot,
            Err(s) => return s,
        };
        let Some(data) = bytes else {
            return self.null_argument(F, "serializedState", size);
        };
        let snapshot = match deserialize::<M>(data, self.token) {
            Ok(s) => s,
            Err(m) => return self.fail(fmi3Error, &format!("{F}: {m}")),
        };
        match current {
            StateRef::Ours(existing) => existing.value = snapshot,
            StateRef::Null => {
                *slot = TaggedBox::into_raw(STATE_TAG, snapshot);
            }
            StateRef::Foreign => return self.not_our_state(F),
        }
        fmi3OK
    }

    fn fmu_state_slot<'a>(
        &mut self,
        function: &str,
        slot: Option<&'a mut fmi3FMUState>,
    ) -> Result<&'a mut fmi3FMUState, fmi3Status> {
        self.enter(function, allowed::FMU_STATE)?;
        slot.ok_or_else(|| self.null_argument(function, "FMUState", 1))
    }

    fn our_state<'a>(
        &mut self,
        function: &str,
        state: StateRef<'a, M>,
    ) -> Result<&'a mut StateBox<M>, fmi3Status> {
        match state {
            StateRef::Ours(b) => Ok(b),
            StateRef::Null | StateRef::Foreign => Err(self.fail(
                fmi3Error,
                &format!("{function}: FMUState is NULL or not an FMU state of this FMU"),
            )),
        }
    }

    fn not_our_state(&mut self, function: &str) -> fmi3Status {
        self.fail(
            fmi3Error,
            &format!("{function}: *FMUState is not an FMU state of this FMU"),
        )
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

    fn serialize_state(&mut self, function: &str, snapshot: &Snapshot<M>) -> Result<Vec<u8>, fmi3Status> {
        serialize(snapshot, self.token).map_err(|m| self.fail(fmi3Error, &format!("{function}: {m}")))
    }
}
