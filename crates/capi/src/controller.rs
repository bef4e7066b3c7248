//! `HficController`: a control law of a scenario (`Box<dyn control::Controller>`) with its
//! preallocated input and output buffers — as `hfic.Controller` in Python, plus online tuning.

use std::cell::Cell;
use std::ffi::{CString, c_char};
use std::path::Path;

use control::ControlInput;
use nalgebra::{DVector, Vector3};

use crate::error::{Failure, HficStatus, guard, guard_value};
use crate::ffi::{
    Handle, check_disjoint, check_len, check_ptr, drop_handle, handle, into_handle, ref_arg, session,
    slice_arg, slice_out, str_arg, write_out,
};
use crate::scenario::{HficScenario, c_string};
use crate::types::{HficDiagnostics, HficTuning};

/// A control law built from a scenario (opaque). One `hfic_controller_step` per control tick;
/// stateful (force integrators, activation): one controller per run, `hfic_controller_reset`
/// between runs. Free it with `hfic_controller_destroy`.
pub struct HficController {
    pub(crate) ctrl: Box<dyn control::Controller>,
    pub(crate) law: CString,
    n: usize,
    q: DVector<f64>,
    qd: DVector<f64>,
    tau_ext: DVector<f64>,
    tau: DVector<f64>,
    busy: Cell<bool>,
}

impl std::fmt::Debug for HficController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HficController").field("law", &self.law).field("n", &self.n).finish()
    }
}

impl Handle for HficController {
    const KIND: &'static str = "controller";
    fn busy(&self) -> &Cell<bool> {
        &self.busy
    }
}

impl HficController {
    fn new(s: &HficScenario, law: &str, speed: f64) -> Result<Self, Failure> {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(Failure::invalid(format!(
                "speed = {speed}: the path-speed factor must be positive and finite"
            )));
        }
        let spec = s.law(law)?;
        let ctrl = s.scenario.make_controller(&s.built, spec, speed)?;
        let n = ctrl.nv();
        Ok(Self {
            ctrl,
            law: c_string(&spec.name),
            n,
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
            tau_ext: DVector::zeros(n),
            tau: DVector::zeros(n),
            busy: Cell::new(false),
        })
    }

    /// The law's name as the scenario spells it.
    pub(crate) fn law_name(&self) -> &str {
        self.law.to_str().unwrap_or("")
    }
}

/// Copy `src` into `dst`, refusing a non-finite entry (naming `what[i]`).
fn copy_finite(dst: &mut DVector<f64>, src: &[f64], what: &str) -> Result<(), Failure> {
    if let Some(i) = src.iter().position(|v| !v.is_finite()) {
        return Err(Failure::invalid(format!("{what}[{i}] = {} is not finite", src[i])));
    }
    dst.as_mut_slice().copy_from_slice(src);
    Ok(())
}

/// The law named `law` of `scenario`, built exactly as a run builds it, with the path speed
/// scaled by `speed` (1 = as written), into `*out`. An unknown law is
/// `HFIC_ERR_INVALID_ARGUMENT` listing the scenario's laws.
///
/// # Safety
/// `scenario` is a live handle; `law` a NUL-terminated string; `out` points to writable memory
/// for a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_controller_create(
    scenario: *const HficScenario,
    law: *const c_char,
    speed: f64,
    out: *mut *mut HficController,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let s = unsafe { handle(scenario, "scenario") }?;
        // SAFETY: forwarded contract of this function.
        let law = unsafe { str_arg(law, "law") }?;
        check_ptr(out, "out")?; // before building: a refused `out` would leak the handle
        let c = HficController::new(s, law, speed)?;
        // SAFETY: forwarded contract of this function.
        unsafe { write_out(out, into_handle(c), "out") }
    })
}

/// Load the scenario file `path` and build its law `law` at the written speed (the scenario is
/// not kept: use `hfic_scenario_load` to build several laws or a simulator from one file).
///
/// # Safety
/// `path` and `law` are NUL-terminated strings; `out` points to writable memory for a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_controller_from_file(
    path: *const c_char,
    law: *const c_char,
    out: *mut *mut HficController,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let path = unsafe { str_arg(path, "path") }?;
        // SAFETY: forwarded contract of this function.
        let law = unsafe { str_arg(law, "law") }?;
        check_ptr(out, "out")?; // before building: a refused `out` would leak the handle
        let s = HficScenario::new(repro::scenario::Scenario::load(Path::new(path))?)?;
        let c = HficController::new(&s, law, 1.0)?;
        // SAFETY: forwarded contract of this function.
        unsafe { write_out(out, into_handle(c), "out") }
    })
}

/// Free a controller (NULL: nothing).
///
/// # Safety
/// `controller` is NULL or a handle from this library not destroyed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_controller_destroy(controller: *mut HficController) {
    // SAFETY: forwarded contract of this function.
    guard_value((), || unsafe { drop_handle(controller) });
}

/// One control tick: writes the joint torque τ (`n` doubles) at time `t` [s] for positions
/// `q` and velocities `qd` (`n` = nv doubles each), with what is measured:
/// - `f_meas`: the contact force along the constraint direction [N], **positive when
///   pressing**; **NaN = not measured**;
/// - `tau_ext`: the external joint torque (n doubles, e.g. a momentum observer's residual);
///   **NULL = not measured**;
/// - `f_tool`: the force (3 doubles) the tool exerts on the environment, world axes [N] (an
///   F/T sensor); **NULL = not measured**; the proposed law prefers it to `tau_ext`.
///
/// A non-finite entry of `q`, `qd`, `tau_ext` or `f_tool`, or `n` ≠ nv, is
/// `HFIC_ERR_INVALID_ARGUMENT`; what the law refuses is `HFIC_ERR_CONTROL`. On failure `tau` is
/// left unchanged. Allocates nothing (on success).
///
/// # Safety
/// `controller` is a live handle; `q`, `qd`, `tau` (and `tau_ext` unless NULL) point to `n`
/// doubles, `f_tool` (unless NULL) to 3; `tau` is writable and overlaps no input.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_controller_step(
    controller: *mut HficController,
    t: f64,
    q: *const f64,
    qd: *const f64,
    n: usize,
    f_meas: f64,
    tau_ext: *const f64,
    f_tool: *const f64,
    tau: *mut f64,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let mut c = unsafe { session(controller, "controller") }?;
        let c = &mut *c;
        check_len("q, qd, tau", n, c.n)?;
        if !t.is_finite() {
            return Err(Failure::invalid(format!("t = {t} is not finite")));
        }
        // SAFETY: forwarded contract of this function (n = nv checked).
        copy_finite(&mut c.q, unsafe { slice_arg(q, n, "q") }?, "q")?;
        // SAFETY: as above.
        copy_finite(&mut c.qd, unsafe { slice_arg(qd, n, "qd") }?, "qd")?;
        let has_tau_ext = !tau_ext.is_null();
        if has_tau_ext {
            // SAFETY: as above.
            copy_finite(&mut c.tau_ext, unsafe { slice_arg(tau_ext, n, "tau_ext") }?, "tau_ext")?;
        }
        let f_tool = if f_tool.is_null() {
            None
        } else {
            // SAFETY: forwarded contract of this function (3 doubles).
            let f = unsafe { slice_arg(f_tool, 3, "f_tool") }?;
            if let Some(i) = f.iter().position(|v| !v.is_finite()) {
                return Err(Failure::invalid(format!("f_tool[{i}] = {} is not finite", f[i])));
            }
            Some(Vector3::new(f[0], f[1], f[2]))
        };
        check_disjoint((tau.cast_const(), n, "tau"), &[(q, n, "q"), (qd, n, "qd"), (tau_ext, n, "tau_ext")])?;
        // SAFETY: forwarded contract of this function (n = nv checked, no overlap with an input).
        let out = unsafe { slice_out(tau, n, "tau") }?;
        let mut input = ControlInput::new(t, &c.q, &c.qd);
        if !f_meas.is_nan() {
            input = input.with_f_phi_ext(f_meas);
        }
        if has_tau_ext {
            input = input.with_tau_ext(&c.tau_ext);
        }
        if let Some(f) = f_tool {
            input = input.with_f_tool_ext(f);
        }
        c.ctrl.step(&input, &mut c.tau)?;
        out.copy_from_slice(c.tau.as_slice());
        Ok(())
    })
}

/// What the last tick computed (F_des, F_Φ^ctrl and its eq. 19 terms, p_des, Φ, activation,
/// σ_min) into `*out`; all zero before the first step.
///
/// # Safety
/// `controller` is a live handle; `out` points to writable memory for an `HficDiagnostics`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_controller_diagnostics(
    controller: *const HficController,
    out: *mut HficDiagnostics,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let c = unsafe { handle(controller, "controller") }?;
        // SAFETY: forwarded contract of this function.
        unsafe { write_out(out, HficDiagnostics::from(c.ctrl.diagnostics()), "out") }
    })
}

/// The law's current online-changeable settings into `*out`; `HFIC_ERR_UNSUPPORTED` for a law
/// without online tuning.
///
/// # Safety
/// `controller` is a live handle; `out` points to writable memory for an `HficTuning`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_controller_get_tuning(
    controller: *const HficController,
    out: *mut HficTuning,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let c = unsafe { handle(controller, "controller") }?;
        let Some(t) = c.ctrl.tuning() else {
            return Err(Failure::new(
                HficStatus::HficErrUnsupported,
                format!("{}: online tuning is not supported", c.law_name()),
            ));
        };
        // SAFETY: forwarded contract of this function.
        unsafe { write_out(out, HficTuning::from(t), "out") }
    })
}

/// Apply `*tuning` from the next tick on, at once (validated first: a non-finite or negative
/// value is `HFIC_ERR_CONTROL` naming the field, and nothing changes). The force integrator is
/// rescaled so k_I ∫F̃ stays continuous; a stiffness or F_des change acts as a step (ramp it
/// yourself over a few ticks for a smooth change). Start from `hfic_controller_get_tuning`.
///
/// # Safety
/// `controller` is a live handle; `tuning` points to an initialised `HficTuning`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_controller_set_tuning(
    controller: *mut HficController,
    tuning: *const HficTuning,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let t = unsafe { ref_arg(tuning, "tuning") }?;
        let t = control::Tuning::from(t);
        // SAFETY: forwarded contract of this function.
        let mut c = unsafe { session(controller, "controller") }?;
        Ok(c.ctrl.set_tuning(&t)?)
    })
}

/// Clear the internal state (force integrators, activation) before a new run.
///
/// # Safety
/// `controller` is a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_controller_reset(controller: *mut HficController) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let mut c = unsafe { session(controller, "controller") }?;
        c.ctrl.reset();
        Ok(())
    })
}

/// Number of joints nv (the length of q, q̇, τ), or 0 if `controller` is NULL.
///
/// # Safety
/// `controller` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_controller_nv(controller: *const HficController) -> usize {
    guard_value(0, || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(controller, "controller") }.map_or(0, |c| c.n)
    })
}

/// The law's name in the scenario (owned by the handle), or NULL if `controller` is NULL.
///
/// # Safety
/// `controller` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_controller_name(controller: *const HficController) -> *const c_char {
    guard_value(std::ptr::null(), || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(controller, "controller") }.map_or(std::ptr::null(), |c| c.law.as_ptr())
    })
}
