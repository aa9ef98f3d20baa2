//! The guard around every exported function: pointer check, tag check, `catch_unwind`.

use std::ffi::c_void;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// An adapter's instance, as the guard sees it. The tag must be the first field of a
/// `#[repr(C)]`-free struct read only through [`Guarded::tag`], so it is read as a field of the
/// (assumed) instance type, never by offset.
pub trait Guarded {
    /// The adapter's status type (`fmi2Status`, `fmi3Status`).
    type Status: Copy;
    /// What the function returns when the pointer is NULL or not ours (there is no instance to
    /// log to): the version's `Error`.
    const REFUSED: Self::Status;
    /// The value every live instance of this type carries in its tag field.
    const TAG: u64;

    fn tag(&self) -> u64;

    /// Overwrites the tag (with 0) just before the instance is freed, so that a second free of
    /// the same pointer is (usually) a no-op.
    fn clear_tag(&mut self);

    /// Records a panic of `function`'s body: log it and move to the Error state.
    fn internal_error(&mut self, message: &str) -> Self::Status;
}

/// The text of a panic payload (`&str` or `String`; anything else says so).
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic payload".to_string())
}

/// Runs `body` on the instance behind `c`, catching panics: NULL or a pointer without our tag
/// gives [`Guarded::REFUSED`], a panic gives [`Guarded::internal_error`]'s status.
///
/// # Safety
/// `c` must be NULL or a pointer to a live `I` created by the adapter (not yet freed), and no
/// other call may use the same instance at the same time (FMI forbids concurrent calls on one
/// instance).
pub unsafe fn with_instance<I: Guarded>(
    c: *mut c_void,
    function: &str,
    body: impl FnOnce(&mut I) -> I::Status,
) -> I::Status {
    let ptr = c.cast::<I>();
    if ptr.is_null() {
        return I::REFUSED;
    }
    // SAFETY: non-NULL and, by the caller's contract, an instance of ours; the tag read is the
    // best-effort check documented at the top of the crate.
    if unsafe { (*ptr).tag() } != I::TAG {
        return I::REFUSED;
    }
    match catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: checked above; the only reference for the duration of the call (no concurrent
        // calls, caller's contract).
        body(unsafe { &mut *ptr })
    })) {
        Ok(status) => status,
        Err(payload) => {
            let message = format!(
                "{function}: internal error (panic): {}",
                panic_message(payload.as_ref())
            );
            // SAFETY: the instance memory is still valid after an unwind (Rust keeps it
            // memory-safe); the model may be inconsistent, which the Error state records.
            unsafe { &mut *ptr }.internal_error(&message)
        }
    }
}

/// Frees an instance created by `Box::into_raw(Box::new(instance))`: NULL and pointers without
/// our tag are ignored (there is no status to return), and a panic in the model's `Drop` is
/// caught.
///
/// # Safety
/// `c` must be NULL or a pointer to a live `I` from `Box::into_raw`, not used again afterwards.
pub unsafe fn free_instance<I: Guarded>(c: *mut c_void) {
    let ptr = c.cast::<I>();
    if ptr.is_null() {
        return;
    }
    // SAFETY: non-NULL instance pointer (caller's contract); best-effort tag check.
    if unsafe { (*ptr).tag() } != I::TAG {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: from Box::into_raw (caller's contract) and freed exactly once; the cleared tag
        // makes a second free of the same pointer (usually) a no-op.
        unsafe {
            (*ptr).clear_tag();
            drop(Box::from_raw(ptr));
        }
    }));
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Fake {
        tag: u64,
        errors: Vec<String>,
    }

    impl Guarded for Fake {
        type Status = i32;
        const REFUSED: i32 = -1;
        const TAG: u64 = 0xABCD;
        fn tag(&self) -> u64 {
            self.tag
        }
        fn clear_tag(&mut self) {
            self.tag = 0;
        }
        fn internal_error(&mut self, message: &str) -> i32 {
            self.errors.push(message.to_string());
            -2
        }
    }

    fn call(fake: &mut Fake, body: impl FnOnce(&mut Fake) -> i32) -> i32 {
        // SAFETY: a live Fake, used by nothing else during the call.
        unsafe { with_instance::<Fake>(std::ptr::from_mut(fake).cast(), "f", body) }
    }

    #[test]
    fn null_and_foreign_pointers_are_refused_without_running_the_body() {
        // SAFETY: NULL is allowed by the contract.
        let status = unsafe { with_instance::<Fake>(std::ptr::null_mut(), "f", |_| 0) };
        assert_eq!(status, -1);
        let mut foreign = Fake {
            tag: 7,
            errors: vec![],
        };
        assert_eq!(
            call(&mut foreign, |_| unreachable!("body of a foreign pointer")),
            -1
        );
    }

    #[test]
    fn a_panic_becomes_an_internal_error_naming_the_function_and_the_message() {
        let mut ours = Fake {
            tag: Fake::TAG,
            errors: vec![],
        };
        assert_eq!(call(&mut ours, |_| 5), 5);
        let status = call(&mut ours, |_| panic!("boom {}", 3));
        assert_eq!(status, -2);
        assert_eq!(ours.errors, ["f: internal error (panic): boom 3"]);
    }

    #[test]
    fn free_ignores_null_and_foreign_pointers_and_frees_ours() {
        let ours = Box::into_raw(Box::new(Fake {
            tag: Fake::TAG,
            errors: vec![],
        }));
        let mut foreign = Fake {
            tag: 1,
            errors: vec![],
        };
        // SAFETY: NULL, a foreign (stack) instance that must not be freed, and our boxed one.
        unsafe {
            free_instance::<Fake>(std::ptr::null_mut());
            free_instance::<Fake>(std::ptr::from_mut(&mut foreign).cast());
            free_instance::<Fake>(ours.cast());
        }
        assert_eq!(foreign.tag, 1, "a foreign instance is left alone");
    }
}
