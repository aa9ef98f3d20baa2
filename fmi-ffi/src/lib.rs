//! The C side that the FMI 2.0 and FMI 3.0 export adapters (`fmi2`, `fmi3`) share: what does not
//! depend on the FMI version, only on C.
//!
//! - [`guard`]: every entry point checks the instance pointer (NULL, then our tag) and runs its
//!   body under `catch_unwind`, so that no panic unwinds into the importer;
//! - [`pointers`]: C arrays and strings as slices and `&str` (`None` for NULL);
//! - [`tagged_box`]: an opaque pointer handed to the importer (an FMU state) that is recognised
//!   again by its tag, and freed exactly once;
//! - [`fmu_state`]: the six FMU-state functions, the same in FMI 2.0 and 3.0 but for their names.
//!
//! The status and instance types stay in each adapter: the guard is generic over them
//! ([`guard::Guarded`]). All `unsafe` of this crate is here, each block with its `// SAFETY:`
//! reason; a NULL pointer is always refused, and a non-NULL pointer that is not ours is refused
//! when its first word is not our tag — best effort, since the tag is read through the
//! importer's pointer.

pub mod fmu_state;
pub mod guard;
pub mod pointers;
pub mod tagged_box;

pub use guard::{Guarded, free_instance, panic_message, with_instance};
pub use pointers::{booleans, slice, slice_mut, string};
pub use tagged_box::{BoxRef, TaggedBox, box_ref, box_slot};
