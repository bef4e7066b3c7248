//! The few places that turn C pointers into Rust references: each checks null (and alignment)
//! first and names the argument in its error, and states in its SAFETY comment what the caller
//! of the C function promised (documented in `hfic.h`).

use std::cell::Cell;
use std::ffi::{CStr, c_char};

use crate::error::{Failure, HficStatus};

/// A handle that refuses use after a panic went through it.
pub(crate) trait Handle {
    /// The handle's kind for messages ("controller", …).
    const KIND: &'static str;
    /// Set while a call runs on the handle; still set after a call panicked.
    fn busy(&self) -> &Cell<bool>;
}

/// Box `value` and hand its pointer out.
pub(crate) fn into_handle<T>(value: T) -> *mut T {
    Box::into_raw(Box::new(value))
}

/// Drop the handle behind `ptr` (null: nothing).
///
/// # Safety
/// `ptr` is null or a pointer returned by [`into_handle`] for this `T`, not destroyed before.
pub(crate) unsafe fn drop_handle<T>(ptr: *mut T) {
    if !ptr.is_null() {
        // SAFETY: the caller passes a pointer from `into_handle::<T>` (Box::into_raw) that was not
        // freed yet, so reclaiming the Box is sound and happens once.
        drop(unsafe { Box::from_raw(ptr) });
    }
}

/// The handle behind `ptr`, checked for null, alignment and an earlier panic.
///
/// # Safety
/// `ptr` is null or a live handle of type `T` from this library, used by no other thread during
/// the call (the threading rule of `hfic.h`).
pub(crate) unsafe fn handle<'a, T: Handle>(ptr: *const T, what: &str) -> Result<&'a T, Failure> {
    check_ptr(ptr, what)?;
    // SAFETY: non-null and aligned (checked); the caller promises a live handle of this type
    // that no other thread mutates during the call.
    let h = unsafe { &*ptr };
    if h.busy().get() {
        return Err(poisoned::<T>());
    }
    Ok(h)
}

/// The handle behind `ptr` for a mutating call (see [`session`]).
///
/// # Safety
/// As [`handle`], and no other reference to the handle exists during the call.
unsafe fn handle_mut<'a, T: Handle>(ptr: *mut T, what: &str) -> Result<&'a mut T, Failure> {
    check_ptr(ptr, what)?;
    // SAFETY: non-null and aligned (checked); the caller promises a live handle of this type
    // that nothing else references during the call.
    Ok(unsafe { &mut *ptr })
}

/// Refuse a null or misaligned pointer, naming it.
pub(crate) fn check_ptr<T>(ptr: *const T, what: &str) -> Result<(), Failure> {
    if ptr.is_null() {
        return Err(Failure::null(what));
    }
    if !ptr.is_aligned() {
        return Err(Failure::invalid(format!("{what} is not a handle of this library (misaligned pointer)")));
    }
    Ok(())
}

/// The handle behind `ptr` for a mutating call: refused when poisoned, and marked busy until
/// the returned session drops. A panic unwinding through the session leaves the mark, so the
/// handle stays poisoned (every later call but `destroy` is refused).
///
/// # Safety
/// As [`handle_mut`]; the session must not outlive the C call.
pub(crate) unsafe fn session<'a, T: Handle>(ptr: *mut T, what: &str) -> Result<Session<'a, T>, Failure> {
    // SAFETY: forwarded contract of this function.
    let h = unsafe { handle_mut(ptr, what) }?;
    if h.busy().get() {
        return Err(poisoned::<T>());
    }
    h.busy().set(true);
    Ok(Session { h })
}

/// Exclusive use of a handle during one call (see [`session`]).
pub(crate) struct Session<'a, T: Handle> {
    h: &'a mut T,
}

impl<T: Handle> Drop for Session<'_, T> {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            self.h.busy().set(false);
        }
    }
}

impl<T: Handle> std::ops::Deref for Session<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        self.h
    }
}

impl<T: Handle> std::ops::DerefMut for Session<'_, T> {
    fn deref_mut(&mut self) -> &mut T {
        self.h
    }
}

/// The error for a handle a panic went through.
pub(crate) fn poisoned<T: Handle>() -> Failure {
    Failure::new(
        HficStatus::HficErrPanic,
        format!("this {} was left inconsistent by an earlier internal error; destroy it", T::KIND),
    )
}

/// The UTF-8 string behind `ptr`.
///
/// # Safety
/// `ptr` is null or points to a NUL-terminated string readable for the call.
pub(crate) unsafe fn str_arg<'a>(ptr: *const c_char, what: &str) -> Result<&'a str, Failure> {
    if ptr.is_null() {
        return Err(Failure::null(what));
    }
    // SAFETY: non-null; the caller promises a NUL-terminated string that stays readable during
    // the call.
    let c = unsafe { CStr::from_ptr(ptr) };
    c.to_str().map_err(|e| Failure::invalid(format!("{what} is not UTF-8 ({e})")))
}

/// The `n` doubles behind `ptr`.
///
/// # Safety
/// `ptr` is null or points to `n` readable doubles that no one writes during the call.
pub(crate) unsafe fn slice_arg<'a>(ptr: *const f64, n: usize, what: &str) -> Result<&'a [f64], Failure> {
    check_ptr(ptr, what)?;
    // SAFETY: non-null and aligned (checked); the caller promises `n` readable doubles (n is
    // checked against the handle's nv before, so n * 8 is far below isize::MAX).
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// The `n` doubles behind `ptr`, to write.
///
/// # Safety
/// `ptr` is null or points to `n` writable doubles that nothing else accesses during the call.
pub(crate) unsafe fn slice_out<'a>(ptr: *mut f64, n: usize, what: &str) -> Result<&'a mut [f64], Failure> {
    check_ptr(ptr, what)?;
    // SAFETY: non-null and aligned (checked); the caller promises `n` writable doubles that
    // nothing else accesses during the call.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// The value behind `ptr`, to read.
///
/// # Safety
/// `ptr` is null or points to a readable, initialised `T`.
pub(crate) unsafe fn ref_arg<'a, T>(ptr: *const T, what: &str) -> Result<&'a T, Failure> {
    check_ptr(ptr, what)?;
    // SAFETY: non-null and aligned (checked); the caller promises an initialised `T`.
    Ok(unsafe { &*ptr })
}

/// Write `value` to `ptr`.
///
/// # Safety
/// `ptr` is null or points to writable memory for a `T`.
pub(crate) unsafe fn write_out<T>(ptr: *mut T, value: T, what: &str) -> Result<(), Failure> {
    check_ptr(ptr, what)?;
    // SAFETY: non-null and aligned (checked); the caller promises writable memory for a `T`
    // (`write` does not read or drop what was there).
    unsafe { ptr.write(value) };
    Ok(())
}

/// Refuse an array `written` that overlaps one of `others` (`(pointer, length in doubles,
/// name)`; null ones are skipped): Rust may not hold a `&mut` to memory another reference reads.
pub(crate) fn check_disjoint(
    written: (*const f64, usize, &str),
    others: &[(*const f64, usize, &str)],
) -> Result<(), Failure> {
    let (a, na, wa) = written;
    for &(b, nb, wb) in others {
        if a.is_null() || b.is_null() {
            continue;
        }
        let (a0, b0) = (a as usize, b as usize);
        let (a1, b1) = (a0 + na * size_of::<f64>(), b0 + nb * size_of::<f64>());
        if a0 < b1 && b0 < a1 {
            return Err(Failure::invalid(format!("{wa} and {wb} overlap in memory")));
        }
    }
    Ok(())
}

/// Check a caller's array length against the handle's.
pub(crate) fn check_len(what: &str, n: usize, nv: usize) -> Result<(), Failure> {
    if n == nv {
        Ok(())
    } else {
        Err(Failure::invalid(format!("n = {n}: this model has nv = {nv} joints ({what})")))
    }
}
