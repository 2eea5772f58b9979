//! What every C interface built on this crate needs at the boundary (the `fmi2*` exports of
//! `crate::ffi`, and any native API an FMU crate adds beside them): one panic boundary
//! that keeps the panic's message and place for the log and prints nothing on the host's
//! stderr, and the guards that turn C pointers into Rust slices and strings.

#![allow(unsafe_code)]

use std::cell::RefCell;
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, PanicHookInfo, catch_unwind};
use std::sync::Once;

thread_local! {
    /// Set while a boundary runs on this thread; the message of a panic inside it.
    static INSIDE: RefCell<Option<Option<String>>> = const { RefCell::new(None) };
}

/// Installs, once, a panic hook that keeps quiet about panics inside a boundary (they are
/// reported through the API: fmi2Fatal with a logged message, or a native API's own
/// internal-error status) and records their message and place; panics elsewhere go to the
/// hook that was there before.
fn install_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info: &PanicHookInfo<'_>| {
            let inside = INSIDE.with(|s| {
                let mut s = s.borrow_mut();
                match s.as_mut() {
                    Some(slot) => {
                        *slot = Some(describe(info));
                        true
                    }
                    None => false,
                }
            });
            if !inside {
                previous(info);
            }
        }));
    });
}

fn describe(info: &PanicHookInfo<'_>) -> String {
    let payload = info.payload();
    let text = payload
        .downcast_ref::<&str>()
        .map(ToString::to_string)
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".to_string());
    match info.location() {
        Some(l) => format!("{text} (at {}:{})", l.file(), l.line()),
        None => text,
    }
}

/// Runs `f`; a panic inside becomes `Err(message)` and never crosses into C. Nested
/// boundaries are fine (the innermost reports).
pub fn catch<R>(f: impl FnOnce() -> R) -> Result<R, String> {
    install_hook();
    let outer = INSIDE.with(|s| s.borrow_mut().replace(None));
    let result = catch_unwind(AssertUnwindSafe(f));
    let message = INSIDE.with(|s| {
        let mut s = s.borrow_mut();
        let mine = s.take().flatten();
        *s = outer;
        mine
    });
    result.map_err(|_| message.unwrap_or_else(|| "a panic".to_string()))
}

/// Under the `fault-injection` feature, panics when `FFI_FAULT_INJECT` names `func` (the
/// tests of the panic boundaries use it); compiled out otherwise.
#[inline]
pub fn inject_fault(func: &str) {
    #[cfg(feature = "fault-injection")]
    if std::env::var("FFI_FAULT_INJECT").is_ok_and(|f| f == func) {
        panic!("fault injected into {func}");
    }
    #[cfg(not(feature = "fault-injection"))]
    let _ = func;
}

/// Borrows `n` elements at `p`; a null pointer is only allowed for `n == 0`.
///
/// # Safety
/// A non-null `p` must point to `n` readable elements that stay valid during the call.
pub unsafe fn slice_in<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: guaranteed by the caller (the C contract for array arguments).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// Mutable counterpart of [`slice_in`].
///
/// # Safety
/// A non-null `p` must point to `n` writable elements that stay valid during the call.
pub unsafe fn slice_out<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: guaranteed by the caller (the C contract for array arguments).
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A C string as UTF-8; `None` for a null pointer or invalid UTF-8.
///
/// # Safety
/// A non-null `s` must be a NUL-terminated string valid during the call.
pub unsafe fn text<'a>(s: *const c_char) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: guaranteed by the caller.
    unsafe { CStr::from_ptr(s) }.to_str().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_a_message_with_its_place_and_the_boundary_nests() {
        let r: Result<(), String> = catch(|| panic!("boom {}", 7));
        let m = r.unwrap_err();
        assert!(m.starts_with("boom 7 (at ") && m.contains("ffi_toolkit.rs"), "{m}");
        let r = catch(|| catch(|| -> u8 { panic!("inner") }).unwrap_err());
        assert!(r.unwrap().starts_with("inner"));
        assert_eq!(catch(|| 3), Ok(3));
    }
}
