//! C arrays and strings from the importer, as slices and `&str`.
//!
//! A length of zero gives an empty slice whatever the pointer (C callers often pass NULL with
//! n = 0); NULL with n > 0 gives `None`, for the adapter to refuse with the argument's name.

use std::ffi::{CStr, c_char};

/// A slice from a C array; `None` if the pointer is NULL while `n > 0`.
///
/// # Safety
/// If non-NULL, `p` must point to `n` valid elements that live for `'a`.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL and, by the caller's contract, `n` valid elements.
    Some(unsafe { std::slice::from_raw_parts(p, n) })
}

/// # Safety
/// As [`slice`], and nothing else may alias the elements during `'a`.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL, `n` valid elements, exclusively ours for the call (caller's contract).
    Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A C string as UTF-8; `None` if NULL or not UTF-8.
///
/// # Safety
/// `s` must be NULL or a NUL-terminated string that lives for `'a`.
pub unsafe fn string<'a>(s: *const c_char) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(s) }.to_str().ok()
}

/// An importer's array of one-byte C booleans, read byte by byte (any non-zero byte is true), so
/// that no byte an importer passes can become an invalid Rust `bool`.
///
/// # Safety
/// As [`slice`], for `n` bytes.
pub unsafe fn booleans(p: *const u8, n: usize) -> Option<Vec<bool>> {
    // SAFETY: forwarded contract.
    unsafe { slice(p, n) }.map(|b| b.iter().map(|&x| x != 0).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn null_is_none_unless_the_length_is_zero() {
        // SAFETY: NULL is allowed by the contract.
        unsafe {
            assert_eq!(slice::<f64>(std::ptr::null(), 0), Some(&[][..]));
            assert_eq!(slice::<f64>(std::ptr::null(), 2), None);
            assert!(slice_mut::<i32>(std::ptr::null_mut(), 1).is_none());
            assert_eq!(string(std::ptr::null()), None);
            assert_eq!(booleans(std::ptr::null(), 3), None);
        }
    }

    #[test]
    fn arrays_strings_and_booleans_read_through() {
        let values = [1.5, -2.0];
        let bytes = [0u8, 1, 255];
        let text = c"plant.theta";
        let bad = [0xFFu8, 0];
        // SAFETY: valid arrays and NUL-terminated strings that outlive the calls.
        unsafe {
            assert_eq!(slice(values.as_ptr(), 2), Some(&values[..]));
            assert_eq!(booleans(bytes.as_ptr(), 3), Some(vec![false, true, true]));
            assert_eq!(string(text.as_ptr()), Some("plant.theta"));
            assert_eq!(string(bad.as_ptr().cast()), None, "not UTF-8");
        }
    }
}
