//! The crate's tests: they call the C entry points from Rust as a C program would (there is no
//! `rlib` to link an integration test against, see Cargo.toml).

// The tests call the C functions with handles and buffers they made themselves, one unsafe
// call per line; a SAFETY comment on each would repeat that.
#![allow(clippy::undocumented_unsafe_blocks)]

mod api;
mod bitwise;
mod header;
mod no_alloc;

use std::ffi::{CStr, CString};
use std::path::PathBuf;

use crate::*;

/// A path in the repository.
pub(super) fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").join(p)
}

pub(super) fn c(s: &str) -> CString {
    CString::new(s).expect("no NUL")
}

/// This thread's last error message.
pub(super) fn last_error() -> String {
    unsafe { CStr::from_ptr(hfic_last_error_message()) }.to_str().expect("UTF-8").to_string()
}

/// Assert success, showing the message otherwise.
#[track_caller]
pub(super) fn ok(status: HficStatus) {
    assert_eq!(status, HficStatus::HficOk, "{}", last_error());
}

/// The scenario file `name` with `duration` replaced (read as if from the file itself, so its
/// relative paths resolve).
pub(super) fn scenario_text(name: &str, duration: f64) -> (String, PathBuf) {
    let path = repo(&format!("scenarios/{name}.toml"));
    let text = std::fs::read_to_string(&path).expect("scenario file");
    let mut out = String::new();
    let mut replaced = false;
    for line in text.lines() {
        if !replaced && line.starts_with("duration = ") {
            out.push_str(&format!("duration = {duration}\n"));
            replaced = true;
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    assert!(replaced, "{name}: no top-level duration");
    (out, path)
}

/// A scenario handle from TOML text read as if from `path`.
pub(super) fn scenario_from(text: &str, path: &std::path::Path) -> *mut HficScenario {
    let mut s = std::ptr::null_mut();
    let (t, p) = (c(text), c(path.to_str().expect("UTF-8 path")));
    ok(unsafe { hfic_scenario_from_toml(t.as_ptr(), p.as_ptr(), &mut s) });
    s
}

/// The law `law` of a scenario handle.
pub(super) fn controller(s: *const HficScenario, law: &str) -> *mut HficController {
    let mut ctrl = std::ptr::null_mut();
    let l = c(law);
    ok(unsafe { hfic_controller_create(s, l.as_ptr(), 1.0, &mut ctrl) });
    ctrl
}

/// The buffers of a C loop over a simulator and a controller, as a C++ program holds them.
pub(super) struct Buffers {
    pub(super) q: Vec<f64>,
    pub(super) qd: Vec<f64>,
    pub(super) tau_ext: Vec<f64>,
    pub(super) tau: Vec<f64>,
    pub(super) sensed: HficSensed,
}

impl Buffers {
    pub(super) fn new(n: usize) -> Self {
        Self {
            q: vec![0.0; n],
            qd: vec![0.0; n],
            tau_ext: vec![0.0; n],
            tau: vec![0.0; n],
            sensed: HficSensed::default(),
        }
    }

    /// `hfic_simulator_sense`, then `hfic_controller_step` on what it measured (NULL for a
    /// signal the sensor does not give) into `tau`.
    ///
    /// # Safety
    /// `sim` and `ctrl` are live handles of `n` = the buffers' length joints.
    pub(super) unsafe fn sense_and_step(&mut self, sim: *mut HficSimulator, ctrl: *mut HficController) {
        let n = self.q.len();
        unsafe {
            ok(hfic_simulator_sense(
                sim,
                &mut self.sensed,
                self.q.as_mut_ptr(),
                self.qd.as_mut_ptr(),
                self.tau_ext.as_mut_ptr(),
                n,
            ));
            let sensed = &self.sensed;
            let te = if sensed.has_tau_ext { self.tau_ext.as_ptr() } else { std::ptr::null() };
            let ft = if sensed.has_f_tool { sensed.f_tool.as_ptr() } else { std::ptr::null() };
            ok(hfic_controller_step(
                ctrl,
                sensed.t,
                self.q.as_ptr(),
                self.qd.as_ptr(),
                n,
                sensed.f_meas,
                te,
                ft,
                self.tau.as_mut_ptr(),
            ));
        }
    }
}
