//! [`Guarded`]: the mutex of a class's buffers, which refuses a re-entrant call instead of
//! waiting for itself forever.
//!
//! Every argument is converted before the lock is taken (Python code — `__array__`,
//! `__float__`, `tolist` — may run during a conversion and call the same object), so no Python
//! code runs while a lock is held; the owner check is the guard should that ever change.

use std::ops::{Deref, DerefMut};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

use pyo3::prelude::*;
use pyo3::sync::MutexExt;

use crate::convert::errors::HficError;

thread_local! {
    /// One byte per thread: its address names the thread while it lives (never 0).
    static THREAD_TOKEN: u8 = const { 0 };
}

fn this_thread() -> usize {
    THREAD_TOKEN.with(|t| std::ptr::from_ref(t) as usize)
}

/// A mutex around `T` that knows the thread holding it.
#[derive(Debug)]
pub(crate) struct Guarded<T> {
    /// The class, for the message (`hfic.Model`).
    class: &'static str,
    inner: Mutex<T>,
    /// [`this_thread`] of the holder, 0 when free.
    owner: AtomicUsize,
}

/// The locked buffers; unlocking clears the owner.
pub(crate) struct GuardedRef<'a, T> {
    guard: MutexGuard<'a, T>,
    owner: &'a AtomicUsize,
}

impl<T> Guarded<T> {
    pub(crate) fn new(class: &'static str, value: T) -> Self {
        Self { class, inner: Mutex::new(value), owner: AtomicUsize::new(0) }
    }

    /// Lock for this call. A call from another thread is waited for with the GIL released (no
    /// deadlock); a call from this thread while it holds the lock (a re-entrant call) is an
    /// `HficError`. A lock poisoned by a panic is taken over: every call rewrites its inputs
    /// before reading them.
    pub(crate) fn lock(&self, py: Python<'_>) -> PyResult<GuardedRef<'_, T>> {
        let me = this_thread();
        if self.owner.load(Ordering::Acquire) == me {
            return Err(HficError::new_err(format!(
                "{} is in use by a call on this thread (a re-entrant call, e.g. from an argument's \
                 __array__ or __float__): convert the arguments first",
                self.class
            )));
        }
        let guard = self.inner.lock_py_attached(py).unwrap_or_else(|e| e.into_inner());
        self.owner.store(me, Ordering::Release);
        Ok(GuardedRef { guard, owner: &self.owner })
    }
}

impl<T> Drop for GuardedRef<'_, T> {
    fn drop(&mut self) {
        // before the guard itself is dropped (fields drop after this)
        self.owner.store(0, Ordering::Release);
    }
}

impl<T> Deref for GuardedRef<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.guard
    }
}

impl<T> DerefMut for GuardedRef<'_, T> {
    fn deref_mut(&mut self) -> &mut T {
        &mut self.guard
    }
}
