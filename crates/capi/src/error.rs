//! Status codes, the thread's last error message, and [`guard`]: the `catch_unwind` every entry
//! point runs its body in, so no panic crosses the C boundary.

use std::cell::RefCell;
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What an entry point returns: `HFIC_OK` (0) or the kind of failure. The message of the last
/// failure on the calling thread is `hfic_last_error_message()`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HficStatus {
    /// Success.
    HficOk = 0,
    /// A required pointer argument was null.
    HficErrNullPointer = 1,
    /// An argument is invalid: a length that is not the handle's `nv`, a string that is not
    /// UTF-8, a non-finite time or value, an unknown law name, a speed factor ≤ 0.
    HficErrInvalidArgument = 2,
    /// The scenario could not be read, parsed, validated or built (the message names the file
    /// and the key).
    HficErrScenario = 3,
    /// A control law refused its input or settings (e.g. a non-finite state, a negative gain).
    HficErrControl = 4,
    /// The law does not offer the operation (e.g. online tuning).
    HficErrUnsupported = 5,
    /// The simulator refused the call (out of order, a non-finite command, a blown-up state).
    HficErrSimulation = 6,
    /// Reading or writing a file failed.
    HficErrIo = 7,
    /// A bug inside the library was caught at the boundary (a Rust panic). The handle it
    /// happened on is left poisoned: every later call on it but `destroy` returns this code.
    HficErrPanic = 8,
}

/// A failure of an entry point: its status and the message, in the user's terms.
#[derive(Debug)]
pub(crate) struct Failure {
    pub(crate) status: HficStatus,
    pub(crate) message: String,
}

impl Failure {
    pub(crate) fn new(status: HficStatus, message: impl Into<String>) -> Self {
        Self { status, message: message.into() }
    }
    pub(crate) fn null(what: &str) -> Self {
        Self::new(HficStatus::HficErrNullPointer, format!("{what} is a null pointer"))
    }
    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        Self::new(HficStatus::HficErrInvalidArgument, message)
    }
}

impl From<control::ControlError> for Failure {
    fn from(e: control::ControlError) -> Self {
        let status = match e {
            control::ControlError::Unsupported { .. } => HficStatus::HficErrUnsupported,
            _ => HficStatus::HficErrControl,
        };
        Self::new(status, e.to_string())
    }
}

impl From<lwr_sim::SimError> for Failure {
    fn from(e: lwr_sim::SimError) -> Self {
        Self::new(HficStatus::HficErrSimulation, e.to_string())
    }
}

impl From<repro::scenario::ScenarioError> for Failure {
    fn from(e: repro::scenario::ScenarioError) -> Self {
        Self::new(HficStatus::HficErrScenario, e.to_string())
    }
}

impl From<repro::reproduce::ReproduceError> for Failure {
    fn from(e: repro::reproduce::ReproduceError) -> Self {
        let status = match e {
            repro::reproduce::ReproduceError::Scenario(_) => HficStatus::HficErrScenario,
            _ => HficStatus::HficErrSimulation,
        };
        Self::new(status, e.to_string())
    }
}

thread_local! {
    /// The message of the last failure on this thread, NUL-terminated (empty before any).
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// Store `message` as this thread's last error (interior NULs become spaces).
fn set_last_error(message: &str) {
    let bytes: Vec<u8> = message.bytes().map(|b| if b == 0 { b' ' } else { b }).collect();
    let c = CString::new(bytes).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// The text of a panic payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> &str {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s
    } else {
        "a panic without a message"
    }
}

/// Run the body of an entry point: its `Err` becomes the status code and this thread's last
/// error message, a panic becomes `HficErrPanic`. Nothing is allocated unless it fails.
pub(crate) fn guard(body: impl FnOnce() -> Result<(), Failure>) -> HficStatus {
    // AssertUnwindSafe: a handle a panic went through is marked poisoned by `Poison` and refused
    // afterwards, so no broken invariant is observed after the unwind.
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => HficStatus::HficOk,
        Ok(Err(f)) => {
            set_last_error(&f.message);
            f.status
        }
        Err(payload) => {
            set_last_error(&format!(
                "internal error in the hfic library (a bug; please report it): {}",
                panic_text(payload.as_ref())
            ));
            HficStatus::HficErrPanic
        }
    }
}

/// Run a getter that cannot fail but for a panic: the panic gives `fallback`.
pub(crate) fn guard_value<T>(fallback: T, body: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(v) => v,
        Err(payload) => {
            set_last_error(&format!(
                "internal error in the hfic library (a bug; please report it): {}",
                panic_text(payload.as_ref())
            ));
            fallback
        }
    }
}

/// The message of the last failed call on the calling thread (the Display of the Rust error:
/// what was wrong, naming the argument, file or key), or "" if none failed yet. The text stays
/// valid until the next failing call on this thread; copy it to keep it. Never null.
#[unsafe(no_mangle)]
pub extern "C" fn hfic_last_error_message() -> *const c_char {
    static EMPTY: &[u8] = b"\0";
    guard_value(EMPTY.as_ptr().cast(), || {
        // The pointer stays valid after the borrow ends: the CString's buffer lives in the
        // thread-local until the next `set_last_error` on this thread replaces it.
        LAST_ERROR.with(|e| e.borrow().as_ptr())
    })
}

/// A static, NUL-terminated name of `status` ("HFIC_OK", "HFIC_ERR_NULL_POINTER", …; "unknown
/// status" for a value outside the enum). Never null.
#[unsafe(no_mangle)]
pub extern "C" fn hfic_status_name(status: i32) -> *const c_char {
    let name: &'static [u8] = match status {
        0 => b"HFIC_OK\0",
        1 => b"HFIC_ERR_NULL_POINTER\0",
        2 => b"HFIC_ERR_INVALID_ARGUMENT\0",
        3 => b"HFIC_ERR_SCENARIO\0",
        4 => b"HFIC_ERR_CONTROL\0",
        5 => b"HFIC_ERR_UNSUPPORTED\0",
        6 => b"HFIC_ERR_SIMULATION\0",
        7 => b"HFIC_ERR_IO\0",
        8 => b"HFIC_ERR_PANIC\0",
        _ => b"unknown status\0",
    };
    name.as_ptr().cast()
}
