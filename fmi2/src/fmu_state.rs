//! FMU state snapshots (`fmi2GetFMUstate` …) and their serialised form.
//!
//! Layout of the serialised bytes (all integers little-endian):
//! `b"EHRAFMU\x02"` magic (8) · format version u16 · GUID length u16 · GUID bytes ·
//! payload length u32 · payload (postcard: lifecycle data + the model) · FNV-1a 64 checksum of
//! everything before it (8). A buffer from another FMU (GUID), of another format version, cut short
//! or altered is rejected with a message saying which.

use serde::{Deserialize, Serialize};

use fmi_ffi::{BoxRef, TaggedBox};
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

/// A boxed snapshot handed to the master as an opaque `fmi2FMUstate`. The tag lets us reject
/// (best effort) a pointer that is not one of ours.
pub type StateBox<M> = TaggedBox<Snapshot<M>>;

pub const STATE_TAG: u64 = 0x5354_4154_4546_4d55; // "UMFETATS"

/// What `ffi.rs` found behind an `fmi2FMUstate` argument, for [`crate::instance::Instance`] to
/// decide on: a NULL pointer, one of our boxes, or a pointer whose tag is not ours.
pub type StateRef<'a, M> = BoxRef<'a, Snapshot<M>>;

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

/// The FMU-state functions of an instance (FMI 2.0 §2.1.8): the state check, the pointer
/// checks left after `ffi.rs`, and the snapshot itself.
impl<M: Model> Instance<M> {
    /// `fmi2GetFMUstate`. `slot` is the `FMUstate` out-argument (`None`: NULL), `current` what
    /// it points to: NULL asks for a new state, one of ours is overwritten.
    pub fn get_fmu_state(&mut self, slot: Option<&mut fmi2FMUstate>, current: StateRef<'_, M>) -> fmi2Status {
        const F: &str = "fmi2GetFMUstate";
        let slot = match self.fmu_state_slot(F, slot) {
            Ok(slot) => slot,
            Err(s) => return s,
        };
        match current {
            StateRef::Null => {
                *slot = TaggedBox::into_raw(STATE_TAG, self.snapshot());
                fmi2OK
            }
            StateRef::Ours(existing) => {
                existing.value = self.snapshot();
                fmi2OK
            }
            StateRef::Foreign => self.not_our_state(F),
        }
    }

    /// `fmi2SetFMUstate`.
    pub fn set_fmu_state(&mut self, state: StateRef<'_, M>) -> fmi2Status {
        const F: &str = "fmi2SetFMUstate";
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
                self.fail(fmi2Error, &m)
            }
            Ok(b) => {
                self.restore(&b.value);
                fmi2OK
            }
            Err(s) => s,
        }
    }

    /// `fmi2FreeFMUstate`: `free` releases one of our boxes (the pointer work stays in `ffi.rs`),
    /// after which the slot is set to NULL; a NULL state is nothing to free.
    pub fn free_fmu_state(
        &mut self,
        slot: Option<&mut fmi2FMUstate>,
        current: StateRef<'_, M>,
        free: impl FnOnce(&mut StateBox<M>),
    ) -> fmi2Status {
        const F: &str = "fmi2FreeFMUstate";
        let slot = match self.fmu_state_slot(F, slot) {
            Ok(slot) => slot,
            Err(s) => return s,
        };
        match current {
            StateRef::Null => fmi2OK,
            StateRef::Ours(b) => {
                free(b);
                *slot = std::ptr::null_mut();
                fmi2OK
            }
            StateRef::Foreign => self.not_our_state(F),
        }
    }

    /// `fmi2SerializedFMUstateSize`; `size` is `None` when the pointer is NULL.
    pub fn serialized_fmu_state_size(
        &mut self,
        state: StateRef<'_, M>,
        size: Option<&mut usize>,
    ) -> fmi2Status {
        const F: &str = "fmi2SerializedFMUstateSize";
        if let Err(s) = self.enter(F, allowed::FMU_STATE) {
            return s;
        }
        let Some(size) = size else {
            return self.null_argument(F, "size", 1);
        };
        match self
            .our_state(F, state)
            .and_then(|b| self.serialize_state(&b.value))
        {
            Ok(bytes) => {
                *size = bytes.len();
                fmi2OK
            }
            Err(s) => s,
        }
    }

    /// `fmi2SerializeFMUstate` into `buffer` (`None`: a NULL pointer with `size > 0`).
    pub fn serialize_fmu_state(
        &mut self,
        state: StateRef<'_, M>,
        buffer: Option<&mut [u8]>,
        size: usize,
    ) -> fmi2Status {
        const F: &str = "fmi2SerializeFMUstate";
        let data = match self
            .enter(F, allowed::FMU_STATE)
            .and_then(|()| self.our_state(F, state))
            .and_then(|b| self.serialize_state(&b.value))
        {
            Ok(d) => d,
            Err(s) => return s,
        };
        if size < data.len() {
            let m = format!("{F}: buffer of {size} bytes is too small, {} needed", data.len());
            return self.fail(fmi2Error, &m);
        }
        match buffer {
            Some(out) => out[..data.len()].copy_from_slice(&data),
            None if data.is_empty() => {}
            None => return self.null_argument(F, "serializedState", size),
        }
        fmi2OK
    }

    /// `fmi2DeSerializeFMUstate`: `bytes` is `None` for a NULL pointer with `size > 0`; `slot`
    /// and `current` as in [`Self::get_fmu_state`].
    pub fn deserialize_fmu_state(
        &mut self,
        bytes: Option<&[u8]>,
        size: usize,
        slot: Option<&mut fmi2FMUstate>,
        current: StateRef<'_, M>,
    ) -> fmi2Status {
        const F: &str = "fmi2DeSerializeFMUstate";
        let slot = match self.fmu_state_slot(F, slot) {
            Ok(slot) => slot,
            Err(s) => return s,
        };
        let Some(data) = bytes else {
            return self.null_argument(F, "serializedState", size);
        };
        let snapshot = match self.deserialize_state(data) {
            Ok(s) => s,
            Err(s) => return s,
        };
        match current {
            StateRef::Ours(existing) => existing.value = snapshot,
            StateRef::Null => {
                *slot = TaggedBox::into_raw(STATE_TAG, snapshot);
            }
            StateRef::Foreign => return self.not_our_state(F),
        }
        fmi2OK
    }

    /// The state check of an FMU-state function with an `FMUstate` out-argument, then its NULL check.
    fn fmu_state_slot<'a>(
        &mut self,
        function: &str,
        slot: Option<&'a mut fmi2FMUstate>,
    ) -> Result<&'a mut fmi2FMUstate, fmi2Status> {
        self.enter(function, allowed::FMU_STATE)?;
        slot.ok_or_else(|| self.null_argument(function, "FMUstate", 1))
    }

    fn our_state<'a>(
        &mut self,
        function: &str,
        state: StateRef<'a, M>,
    ) -> Result<&'a mut StateBox<M>, fmi2Status> {
        match state {
            StateRef::Ours(b) => Ok(b),
            StateRef::Null | StateRef::Foreign => Err(self.fail(
                fmi2Error,
                &format!("{function}: FMUstate is NULL or not an FMU state of this FMU"),
            )),
        }
    }

    fn not_our_state(&mut self, function: &str) -> fmi2Status {
        self.fail(
            fmi2Error,
            &format!("{function}: *FMUstate is not an FMU state of this FMU"),
        )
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

    fn restore(&mut self, snapshot: &Snapshot<M>) {
        self.state = snapshot.state;
        self.time = snapshot.time;
        self.start_time = snapshot.start_time;
        self.stop_time = snapshot.stop_time;
        self.last_successful_time = snapshot.last_successful_time;
        self.terminated = snapshot.terminated;
        self.model = snapshot.model.clone();
    }

    fn serialize_state(&mut self, snapshot: &Snapshot<M>) -> Result<Vec<u8>, fmi2Status> {
        serialize(snapshot, self.guid)
            .map_err(|m| self.fail(fmi2Error, &format!("fmi2SerializeFMUstate: {m}")))
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<Snapshot<M>, fmi2Status> {
        deserialize::<M>(bytes, self.guid)
            .map_err(|m| self.fail(fmi2Error, &format!("fmi2DeSerializeFMUstate: {m}")))
    }
}
