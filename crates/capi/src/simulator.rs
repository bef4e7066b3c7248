//! `HficSimulator`: lwr-sim's stepping API (`sense` → the caller's τ → `apply` → `record` →
//! `integrate`) behind a handle, built and started as a run of the scenario is
//! (`repro::case_sim`), so a C loop with the same law reproduces `hfic run` bit for bit — as
//! `hfic.Simulator` in Python.

use std::cell::Cell;
use std::ffi::c_char;

use constraints::Surface;
use lwr_sim::{Log, PlantState};
use nalgebra::DVector;

use crate::controller::HficController;
use crate::error::{Failure, HficStatus, guard, guard_value};
use crate::ffi::{
    Handle, check_disjoint, check_len, check_ptr, drop_handle, handle, into_handle, session, slice_arg,
    slice_out, str_arg, write_out,
};
use crate::scenario::HficScenario;
use crate::types::{HficDiagnostics, HficSensed};

/// The simulated LWR IV+ of a scenario (opaque), stepped one control tick at a time. Free it
/// with `hfic_simulator_destroy`.
pub struct HficSimulator {
    sim: lwr_sim::Simulator<Box<dyn Surface>>,
    start: PlantState,
    log: Log,
    tau: DVector<f64>,
    n: usize,
    ticks: usize,
    busy: Cell<bool>,
}

impl std::fmt::Debug for HficSimulator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HficSimulator").field("n", &self.n).field("ticks", &self.ticks).finish()
    }
}

impl Handle for HficSimulator {
    const KIND: &'static str = "simulator";
    fn busy(&self) -> &Cell<bool> {
        &self.busy
    }
}

impl HficSimulator {
    /// (Re)start a run with `c`: reset it, the plant at the start state, the rigid contact
    /// closed with its first command, an empty log with room for the scenario's ticks.
    fn start(&mut self, c: &mut HficController) -> Result<(), Failure> {
        self.sim.start(c.ctrl.as_mut(), &self.start)?;
        self.log = Log::with_capacity(self.n, self.ticks);
        self.log.joint_names = self.sim.model().joint_names().map(str::to_string).collect();
        self.log.controller = c.ctrl.name().to_string();
        Ok(())
    }
}

/// The simulator of `scenario` (its plant, surface and start state: at rest on the surface,
/// the pad carrying F_des(0)), started with `controller` (reset; a rigid contact is closed
/// with its first command, as `hfic run` starts a law), into `*out`. The log has room for the
/// scenario's `duration` (`hfic_simulator_ticks`); recording more rows allocates.
///
/// # Safety
/// `scenario` and `controller` are live handles; `out` points to writable memory for a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_create(
    scenario: *const HficScenario,
    controller: *mut HficController,
    out: *mut *mut HficSimulator,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let s = unsafe { handle(scenario, "scenario") }?;
        // SAFETY: forwarded contract of this function.
        let mut c = unsafe { session(controller, "controller") }?;
        check_ptr(out, "out")?; // before building: a refused `out` would leak the handle
        let (sim, start) = repro::case_sim::case_simulator(&s.scenario, &s.built, c.law_name())?;
        let n = sim.model().nv();
        let ticks = sim.ticks_for(s.scenario.duration)?;
        let mut h = HficSimulator {
            sim,
            start,
            log: Log::default(),
            tau: DVector::zeros(n),
            n,
            ticks,
            busy: Cell::new(false),
        };
        h.start(&mut c)?;
        // SAFETY: forwarded contract of this function.
        unsafe { write_out(out, into_handle(h), "out") }
    })
}

/// Start a new run with `controller` (reset it, the plant back at the start state, the log
/// cleared), as `hfic_simulator_create` does.
///
/// # Safety
/// `simulator` and `controller` are live handles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_start(
    simulator: *mut HficSimulator,
    controller: *mut HficController,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let mut sim = unsafe { session(simulator, "simulator") }?;
        // SAFETY: forwarded contract of this function.
        let mut c = unsafe { session(controller, "controller") }?;
        sim.start(&mut c)
    })
}

/// Free a simulator (NULL: nothing).
///
/// # Safety
/// `simulator` is NULL or a handle from this library not destroyed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_destroy(simulator: *mut HficSimulator) {
    // SAFETY: forwarded contract of this function.
    guard_value((), || unsafe { drop_handle(simulator) });
}

/// Stage 1: measure at the current tick. Writes q and q̇ (`n` = nv doubles each), τ_ext into
/// `tau_ext` (n doubles; NULL: not written; NaN when not measured) and the rest into `*out`:
/// together the arguments of `hfic_controller_step`. Allocates nothing.
///
/// # Safety
/// `simulator` is a live handle; `out` points to writable memory for an `HficSensed`; `q`, `qd`
/// (and `tau_ext` unless NULL) to `n` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_sense(
    simulator: *mut HficSimulator,
    out: *mut HficSensed,
    q: *mut f64,
    qd: *mut f64,
    tau_ext: *mut f64,
    n: usize,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let mut h = unsafe { session(simulator, "simulator") }?;
        check_len("q, qd, tau_ext", n, h.n)?;
        let (qc, qdc, tc) = (q.cast_const(), qd.cast_const(), tau_ext.cast_const());
        check_disjoint((qc, n, "q"), &[(qdc, n, "qd"), (tc, n, "tau_ext")])?;
        check_disjoint((qdc, n, "qd"), &[(tc, n, "tau_ext")])?;
        // SAFETY: forwarded contract of this function (n = nv checked).
        let q = unsafe { slice_out(q, n, "q") }?;
        // SAFETY: as above.
        let qd = unsafe { slice_out(qd, n, "qd") }?;
        let tau_ext = if tau_ext.is_null() {
            None
        } else {
            // SAFETY: as above.
            Some(unsafe { slice_out(tau_ext, n, "tau_ext") }?)
        };
        check_ptr(out, "out")?;
        h.sim.sense()?;
        let input = h.sim.input();
        q.copy_from_slice(input.q.as_slice());
        qd.copy_from_slice(input.qd.as_slice());
        if let Some(dst) = tau_ext {
            match input.tau_ext {
                Some(r) => dst.copy_from_slice(r.as_slice()),
                None => dst.fill(f64::NAN),
            }
        }
        let sensed = HficSensed {
            t: input.t,
            f_meas: input.f_phi_ext.unwrap_or(f64::NAN),
            f_tool: input.f_tool_ext.map_or([f64::NAN; 3], |f| [f.x, f.y, f.z]),
            has_f_tool: input.f_tool_ext.is_some(),
            has_tau_ext: input.tau_ext.is_some(),
        };
        // SAFETY: forwarded contract of this function.
        unsafe { write_out(out, sensed, "out") }
    })
}

/// Stage 2: apply the joint torque `tau` (`n` = nv doubles) for this control period (a
/// non-finite entry is `HFIC_ERR_SIMULATION` naming the joint; clamped to the URDF effort
/// limits). Allocates nothing.
///
/// # Safety
/// `simulator` is a live handle; `tau` points to `n` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_apply(
    simulator: *mut HficSimulator,
    tau: *const f64,
    n: usize,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let mut h = unsafe { session(simulator, "simulator") }?;
        let h = &mut *h;
        check_len("tau", n, h.n)?;
        // SAFETY: forwarded contract of this function (n = nv checked).
        h.tau.as_mut_slice().copy_from_slice(unsafe { slice_arg(tau, n, "tau") }?);
        Ok(h.sim.apply(&h.tau)?)
    })
}

/// Stage 3 (optional): log this tick's row, with the diagnostics of `controller` (F_des,
/// F_Φ^ctrl, the eq. 19 terms, …), or zero diagnostics if `controller` is NULL. Allocates
/// nothing while the log has room (`hfic_simulator_ticks` rows).
///
/// # Safety
/// `simulator` is a live handle; `controller` NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_record(
    simulator: *mut HficSimulator,
    controller: *const HficController,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let mut h = unsafe { session(simulator, "simulator") }?;
        let h = &mut *h;
        let diag = if controller.is_null() {
            control::Diagnostics::default()
        } else {
            // SAFETY: forwarded contract of this function.
            unsafe { handle(controller, "controller") }?.ctrl.diagnostics()
        };
        Ok(h.sim.record(&mut h.log, &diag)?)
    })
}

/// Stage 3 with diagnostics of your own (e.g. a law outside this library): log this tick's
/// row with `*diagnostics`.
///
/// # Safety
/// `simulator` is a live handle; `diagnostics` points to an initialised `HficDiagnostics`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_record_diagnostics(
    simulator: *mut HficSimulator,
    diagnostics: *const HficDiagnostics,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let d = unsafe { crate::ffi::ref_arg(diagnostics, "diagnostics") }?;
        let diag = control::Diagnostics::from(d);
        // SAFETY: forwarded contract of this function.
        let mut h = unsafe { session(simulator, "simulator") }?;
        let h = &mut *h;
        Ok(h.sim.record(&mut h.log, &diag)?)
    })
}

/// Stage 4: integrate one control period and advance to the next tick. Allocates nothing.
///
/// # Safety
/// `simulator` is a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_integrate(simulator: *mut HficSimulator) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let mut h = unsafe { session(simulator, "simulator") }?;
        Ok(h.sim.integrate()?)
    })
}

/// Write the recorded rows as the CSV of `hfic run` (`results/<case>/<case>_<k>_<law>.csv`:
/// the same columns, the same float format) to `path`, with the run's counters copied in.
///
/// # Safety
/// `simulator` is a live handle; `path` a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_write_log(
    simulator: *mut HficSimulator,
    path: *const c_char,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let path = unsafe { str_arg(path, "path") }?;
        // SAFETY: forwarded contract of this function.
        let mut h = unsafe { session(simulator, "simulator") }?;
        let h = &mut *h;
        h.sim.finish(&mut h.log);
        h.log.write_csv_file(path).map_err(|e| Failure::new(HficStatus::HficErrIo, format!("{path}: {e}")))
    })
}

/// Time of the next control tick [s], or NaN if `simulator` is NULL.
///
/// # Safety
/// `simulator` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_time(simulator: *const HficSimulator) -> f64 {
    guard_value(f64::NAN, || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(simulator, "simulator") }.map_or(f64::NAN, |h| h.sim.time())
    })
}

/// Control ticks of the scenario's run (its `duration`), or 0 if `simulator` is NULL.
///
/// # Safety
/// `simulator` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_ticks(simulator: *const HficSimulator) -> usize {
    guard_value(0, || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(simulator, "simulator") }.map_or(0, |h| h.ticks)
    })
}

/// Rows recorded since the start, or 0 if `simulator` is NULL.
///
/// # Safety
/// `simulator` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_log_len(simulator: *const HficSimulator) -> usize {
    guard_value(0, || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(simulator, "simulator") }.map_or(0, |h| h.log.len())
    })
}

/// Number of joints nv, or 0 if `simulator` is NULL.
///
/// # Safety
/// `simulator` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_simulator_nv(simulator: *const HficSimulator) -> usize {
    guard_value(0, || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(simulator, "simulator") }.map_or(0, |h| h.n)
    })
}
