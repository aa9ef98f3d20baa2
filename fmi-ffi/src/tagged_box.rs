//! Opaque pointers handed to the importer (FMU states): a box whose first field is a tag, so that
//! the adapter recognises its own pointers again, refuses others, and frees each exactly once.

use std::ffi::c_void;

/// A boxed value handed out as an opaque pointer.
#[derive(Debug)]
pub struct TaggedBox<S> {
    tag: u64,
    pub value: S,
}

/// What an opaque-pointer argument points to.
#[derive(Debug)]
pub enum BoxRef<'a, S> {
    Null,
    Ours(&'a mut TaggedBox<S>),
    /// Non-NULL, but its tag is not ours.
    Foreign,
}

impl<S> TaggedBox<S> {
    /// A new box with `tag`, as the opaque pointer the importer receives.
    pub fn into_raw(tag: u64, value: S) -> *mut c_void {
        Box::into_raw(Box::new(Self { tag, value })).cast()
    }

    /// Frees the box; its tag is cleared first, so that a dangling copy of the pointer the
    /// importer may still hold is (usually) refused as foreign rather than used.
    ///
    /// # Safety
    /// `b` must come from [`TaggedBox::into_raw`] (as [`box_ref`] found it) and not be used
    /// afterwards; the caller sets the importer's slot to NULL.
    pub unsafe fn free(b: &mut Self) {
        b.tag = 0;
        // SAFETY: from Box::into_raw (caller's contract), freed exactly once here.
        drop(unsafe { Box::from_raw(std::ptr::from_mut(b)) });
    }
}

/// What `p` points to: NULL, one of our boxes (by `tag`), or something else.
///
/// # Safety
/// `p` must be NULL or point to at least a readable `u64`; if its first word is `tag` it must be
/// a live `TaggedBox<S>` from [`TaggedBox::into_raw`], used by nothing else during `'a`.
pub unsafe fn box_ref<'a, S>(p: *mut c_void, tag: u64) -> BoxRef<'a, S> {
    let ptr = p.cast::<TaggedBox<S>>();
    if ptr.is_null() {
        return BoxRef::Null;
    }
    // SAFETY: non-NULL and readable (caller's contract); best-effort tag check.
    if unsafe { (*ptr).tag } != tag {
        return BoxRef::Foreign;
    }
    // SAFETY: our box (tag), alive and unaliased (caller's contract).
    BoxRef::Ours(unsafe { &mut *ptr })
}

/// An out-argument `void**`: its slot (`None` if NULL) and what the slot points to now.
///
/// # Safety
/// `p` must be NULL or valid for a read and a write, and `*p` as in [`box_ref`].
pub unsafe fn box_slot<'a, S>(p: *mut *mut c_void, tag: u64) -> (Option<&'a mut *mut c_void>, BoxRef<'a, S>) {
    // SAFETY: NULL or valid for a read and a write (caller's contract).
    match unsafe { p.as_mut() } {
        Some(slot) => {
            // SAFETY: `*slot` as in box_ref (caller's contract).
            let current = unsafe { box_ref::<S>(*slot, tag) };
            (Some(slot), current)
        }
        None => (None, BoxRef::Null),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TAG: u64 = 0x5354_4154;

    #[test]
    fn a_box_is_found_again_by_its_tag_and_another_tag_is_foreign() {
        let mut p = TaggedBox::into_raw(TAG, 42_u32);
        // SAFETY: `p` is our live box; the slot is a valid local.
        unsafe {
            match box_slot::<u32>(&mut p, TAG) {
                (Some(_), BoxRef::Ours(b)) => assert_eq!(b.value, 42),
                other => panic!("expected our box, got {other:?}"),
            }
            assert!(matches!(box_ref::<u32>(p, TAG + 1), BoxRef::Foreign));
            assert!(matches!(box_ref::<u32>(std::ptr::null_mut(), TAG), BoxRef::Null));
            assert!(matches!(
                box_slot::<u32>(std::ptr::null_mut(), TAG),
                (None, BoxRef::Null)
            ));
            let BoxRef::Ours(b) = box_ref::<u32>(p, TAG) else {
                unreachable!()
            };
            TaggedBox::free(b);
        }
    }
}
