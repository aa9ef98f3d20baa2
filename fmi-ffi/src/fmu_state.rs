//! The six FMU-state functions (FMI 2.0 §2.1.8, FMI 3.0 §2.2.6.4), which are the same in both
//! versions but for their names: get (a new box, or overwrite one of ours), set, free, the
//! serialised size, serialise and deserialise. The adapter gives what differs through
//! [`FmuStateHost`] — its names, its state check, its snapshot and its byte format — and exports
//! `get_fmu_state::<Instance<M>>` and the rest as its C functions.

use std::ffi::c_void;

use crate::guard::{Guarded, with_instance};
use crate::pointers::{slice, slice_mut};
use crate::tagged_box::{BoxRef, TaggedBox, box_ref, box_slot};

/// The names an FMI version gives the six functions and the state pointer.
#[derive(Debug, Clone, Copy)]
pub struct FmuStateNames {
    pub get: &'static str,
    pub set: &'static str,
    pub free: &'static str,
    pub serialized_size: &'static str,
    pub serialize: &'static str,
    pub deserialize: &'static str,
    /// The argument's name in the standard: `FMUstate` (2.0) or `FMUState` (3.0).
    pub pointer: &'static str,
}

/// What an adapter's instance provides for the FMU-state functions.
pub trait FmuStateHost: Guarded {
    /// Everything about an instance that determines its future.
    type Snapshot: Clone;
    const OK: Self::Status;
    const NAMES: FmuStateNames;
    /// The tag of this adapter's state boxes (not the instance tag).
    const STATE_TAG: u64;

    /// The state-table check of an FMU-state function (Error and a log line if not allowed).
    fn enter_fmu_state_function(&mut self, function: &str) -> Result<(), Self::Status>;
    /// Logs `message` with Error and moves the instance to its Error state.
    fn error(&mut self, message: &str) -> Self::Status;
    /// A NULL argument `what` of length `n`.
    fn null_argument(&mut self, function: &str, what: &str, n: usize) -> Self::Status;
    fn snapshot(&self) -> Self::Snapshot;
    /// Restores a snapshot; `Err` says why it does not fit this instance (nothing changed then).
    fn restore(&mut self, snapshot: &Self::Snapshot) -> Result<(), String>;
    fn encode(&self, snapshot: &Self::Snapshot) -> Result<Vec<u8>, String>;
    fn decode(&self, bytes: &[u8]) -> Result<Self::Snapshot, String>;
}

type Slot<'a> = Option<&'a mut *mut c_void>;

fn state_slot<'a, I: FmuStateHost>(
    inst: &mut I,
    function: &str,
    slot: Slot<'a>,
) -> Result<&'a mut *mut c_void, I::Status> {
    inst.enter_fmu_state_function(function)?;
    slot.ok_or_else(|| inst.null_argument(function, I::NAMES.pointer, 1))
}

fn ours<'a, I: FmuStateHost>(
    inst: &mut I,
    function: &str,
    state: BoxRef<'a, I::Snapshot>,
) -> Result<&'a mut TaggedBox<I::Snapshot>, I::Status> {
    match state {
        BoxRef::Ours(b) => Ok(b),
        BoxRef::Null | BoxRef::Foreign => Err(inst.error(&format!(
            "{function}: {} is NULL or not an FMU state of this FMU",
            I::NAMES.pointer
        ))),
    }
}

fn not_ours<I: FmuStateHost>(inst: &mut I, function: &str) -> I::Status {
    inst.error(&format!(
        "{function}: *{} is not an FMU state of this FMU",
        I::NAMES.pointer
    ))
}

fn encoded<I: FmuStateHost>(
    inst: &mut I,
    function: &str,
    snapshot: &I::Snapshot,
) -> Result<Vec<u8>, I::Status> {
    inst.encode(snapshot)
        .map_err(|m| inst.error(&format!("{function}: {m}")))
}

/// Get: `slot` is the out-argument (`None`: NULL), `current` what it points to: NULL asks for a
/// new state, one of ours is overwritten.
pub fn get<I: FmuStateHost>(inst: &mut I, slot: Slot<'_>, current: BoxRef<'_, I::Snapshot>) -> I::Status {
    let f = I::NAMES.get;
    let slot = match state_slot(inst, f, slot) {
        Ok(slot) => slot,
        Err(s) => return s,
    };
    match current {
        BoxRef::Null => {
            *slot = TaggedBox::into_raw(I::STATE_TAG, inst.snapshot());
            I::OK
        }
        BoxRef::Ours(existing) => {
            existing.value = inst.snapshot();
            I::OK
        }
        BoxRef::Foreign => not_ours(inst, f),
    }
}

pub fn set<I: FmuStateHost>(inst: &mut I, state: BoxRef<'_, I::Snapshot>) -> I::Status {
    let f = I::NAMES.set;
    let b = match inst
        .enter_fmu_state_function(f)
        .and_then(|()| ours(inst, f, state))
    {
        Ok(b) => b,
        Err(s) => return s,
    };
    match inst.restore(&b.value) {
        Ok(()) => I::OK,
        Err(why) => inst.error(&format!("{f}: {why}")),
    }
}

/// Free: one of our boxes is released and the slot set to NULL; a NULL state is nothing to free.
pub fn free<I: FmuStateHost>(inst: &mut I, slot: Slot<'_>, current: BoxRef<'_, I::Snapshot>) -> I::Status {
    let f = I::NAMES.free;
    let slot = match state_slot(inst, f, slot) {
        Ok(slot) => slot,
        Err(s) => return s,
    };
    match current {
        BoxRef::Null => I::OK,
        BoxRef::Ours(b) => {
            // SAFETY: one of our boxes (its tag said so); the slot is set to NULL right after,
            // so it is freed exactly once.
            unsafe { TaggedBox::free(b) };
            *slot = std::ptr::null_mut();
            I::OK
        }
        BoxRef::Foreign => not_ours(inst, f),
    }
}

/// The serialised size; `size` is `None` when the pointer is NULL.
pub fn serialized_size<I: FmuStateHost>(
    inst: &mut I,
    state: BoxRef<'_, I::Snapshot>,
    size: Option<&mut usize>,
) -> I::Status {
    let f = I::NAMES.serialized_size;
    if let Err(s) = inst.enter_fmu_state_function(f) {
        return s;
    }
    let Some(size) = size else {
        return inst.null_argument(f, "size", 1);
    };
    match ours(inst, f, state).and_then(|b| encoded(inst, f, &b.value)) {
        Ok(bytes) => {
            *size = bytes.len();
            I::OK
        }
        Err(s) => s,
    }
}

/// Serialise into `buffer` (`None`: a NULL pointer with `size > 0`).
pub fn serialize<I: FmuStateHost>(
    inst: &mut I,
    state: BoxRef<'_, I::Snapshot>,
    buffer: Option<&mut [u8]>,
    size: usize,
) -> I::Status {
    let f = I::NAMES.serialize;
    let data = match inst
        .enter_fmu_state_function(f)
        .and_then(|()| ours(inst, f, state))
        .and_then(|b| encoded(inst, f, &b.value))
    {
        Ok(d) => d,
        Err(s) => return s,
    };
    if size < data.len() {
        return inst.error(&format!(
            "{f}: buffer of {size} bytes is too small, {} needed",
            data.len()
        ));
    }
    match buffer {
        Some(out) => out[..data.len()].copy_from_slice(&data),
        None if data.is_empty() => {}
        None => return inst.null_argument(f, "serializedState", size),
    }
    I::OK
}

/// Deserialise: `bytes` is `None` for a NULL pointer with `size > 0`; `slot` and `current` as in
/// [`get`] (one of ours is overwritten, NULL gets a new box).
pub fn deserialize<I: FmuStateHost>(
    inst: &mut I,
    bytes: Option<&[u8]>,
    size: usize,
    slot: Slot<'_>,
    current: BoxRef<'_, I::Snapshot>,
) -> I::Status {
    let f = I::NAMES.deserialize;
    let slot = match state_slot(inst, f, slot) {
        Ok(slot) => slot,
        Err(s) => return s,
    };
    let Some(data) = bytes else {
        return inst.null_argument(f, "serializedState", size);
    };
    let snapshot = match inst.decode(data) {
        Ok(s) => s,
        Err(m) => return inst.error(&format!("{f}: {m}")),
    };
    match current {
        BoxRef::Ours(existing) => existing.value = snapshot,
        BoxRef::Null => *slot = TaggedBox::into_raw(I::STATE_TAG, snapshot),
        BoxRef::Foreign => return not_ours(inst, f),
    }
    I::OK
}

// ------------------------------------------------------------------ the C functions

/// # Safety
/// `c` as in [`with_instance`]; `s` NULL or valid for a read and a write, `*s` NULL or a state
/// pointer this adapter handed out.
pub unsafe fn get_fmu_state<I: FmuStateHost>(c: *mut c_void, s: *mut *mut c_void) -> I::Status {
    // SAFETY: forwarded contracts.
    unsafe {
        with_instance::<I>(c, I::NAMES.get, |inst| {
            let (slot, current) = box_slot(s, I::STATE_TAG);
            get(inst, slot, current)
        })
    }
}

/// # Safety
/// `c` as in [`with_instance`]; `s` NULL or a state pointer this adapter handed out.
pub unsafe fn set_fmu_state<I: FmuStateHost>(c: *mut c_void, s: *mut c_void) -> I::Status {
    // SAFETY: forwarded contracts.
    unsafe { with_instance::<I>(c, I::NAMES.set, |inst| set(inst, box_ref(s, I::STATE_TAG))) }
}

/// # Safety
/// As [`get_fmu_state`].
pub unsafe fn free_fmu_state<I: FmuStateHost>(c: *mut c_void, s: *mut *mut c_void) -> I::Status {
    // SAFETY: forwarded contracts.
    unsafe {
        with_instance::<I>(c, I::NAMES.free, |inst| {
            let (slot, current) = box_slot(s, I::STATE_TAG);
            free(inst, slot, current)
        })
    }
}

/// # Safety
/// As [`set_fmu_state`]; `size` NULL or valid for a write.
pub unsafe fn serialized_fmu_state_size<I: FmuStateHost>(
    c: *mut c_void,
    s: *mut c_void,
    size: *mut usize,
) -> I::Status {
    // SAFETY: forwarded contracts.
    unsafe {
        with_instance::<I>(c, I::NAMES.serialized_size, |inst| {
            serialized_size(inst, box_ref(s, I::STATE_TAG), size.as_mut())
        })
    }
}

/// # Safety
/// As [`set_fmu_state`]; `bytes` NULL or valid for `size` writes.
pub unsafe fn serialize_fmu_state<I: FmuStateHost>(
    c: *mut c_void,
    s: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> I::Status {
    // SAFETY: forwarded contracts.
    unsafe {
        with_instance::<I>(c, I::NAMES.serialize, |inst| {
            serialize(inst, box_ref(s, I::STATE_TAG), slice_mut(bytes, size), size)
        })
    }
}

/// # Safety
/// As [`get_fmu_state`]; `bytes` NULL or `size` readable bytes.
pub unsafe fn deserialize_fmu_state<I: FmuStateHost>(
    c: *mut c_void,
    bytes: *const u8,
    size: usize,
    s: *mut *mut c_void,
) -> I::Status {
    // SAFETY: forwarded contracts.
    unsafe {
        with_instance::<I>(c, I::NAMES.deserialize, |inst| {
            let (slot, current) = box_slot(s, I::STATE_TAG);
            deserialize(inst, slice(bytes, size), size, slot, current)
        })
    }
}
