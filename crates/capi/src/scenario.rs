//! `HficScenario`: a scenario file (`scenarios/*.toml`) read, validated and built (models,
//! surface), the source of controllers and simulators — as `hfic.Scenario` in Python.

use std::cell::Cell;
use std::ffi::{CString, c_char};
use std::path::Path;

use repro::scenario::{Built, LawSpec, Scenario};

use crate::error::{Failure, HficStatus, guard, guard_value};
use crate::ffi::{Handle, check_ptr, drop_handle, handle, into_handle, str_arg, write_out};

/// A scenario, built (opaque). From `hfic_scenario_load` or `hfic_scenario_from_toml`; free it
/// with `hfic_scenario_destroy`. Controllers and simulators made from it do not borrow it.
#[derive(Debug)]
pub struct HficScenario {
    pub(crate) scenario: Scenario,
    pub(crate) built: Built,
    name: CString,
    law_names: Vec<CString>,
    busy: Cell<bool>,
}

impl Handle for HficScenario {
    const KIND: &'static str = "scenario";
    fn busy(&self) -> &Cell<bool> {
        &self.busy
    }
}

/// A C string of `s` (interior NULs, which TOML strings may hold, become spaces).
pub(crate) fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl HficScenario {
    pub(crate) fn new(scenario: Scenario) -> Result<Self, Failure> {
        let built = scenario.build()?;
        let name = c_string(&scenario.name);
        let law_names = scenario.laws.iter().map(|l| c_string(&l.name)).collect();
        Ok(Self { scenario, built, name, law_names, busy: Cell::new(false) })
    }

    /// The law named `name`, or the error listing the scenario's laws.
    pub(crate) fn law(&self, name: &str) -> Result<&LawSpec, Failure> {
        let laws = &self.scenario.laws;
        laws.iter().find(|l| l.name == name).ok_or_else(|| {
            let names: Vec<String> = laws.iter().map(|l| format!("'{}'", l.name)).collect();
            Failure::invalid(format!("unknown law '{name}' (the scenario's laws: {})", names.join(", ")))
        })
    }
}

/// Read, validate and build the scenario file `path` (UTF-8; paths inside it are relative to
/// its folder) into `*out`. On failure `*out` is left unchanged.
///
/// # Safety
/// `path` is a NUL-terminated string; `out` points to writable memory for a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_scenario_load(path: *const c_char, out: *mut *mut HficScenario) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let path = unsafe { str_arg(path, "path") }?;
        check_ptr(out, "out")?; // before building: a refused `out` would leak the handle
        let s = HficScenario::new(Scenario::load(Path::new(path))?)?;
        // SAFETY: forwarded contract of this function.
        unsafe { write_out(out, into_handle(s), "out") }
    })
}

/// A scenario from TOML `text`, as if read from the file `path` (which need not exist; NULL
/// means "scenario.toml" in the working directory): messages name it and relative paths in it
/// resolve against its folder.
///
/// # Safety
/// `text` and `path` (unless NULL) are NUL-terminated strings; `out` points to writable memory
/// for a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_scenario_from_toml(
    text: *const c_char,
    path: *const c_char,
    out: *mut *mut HficScenario,
) -> HficStatus {
    guard(|| {
        // SAFETY: forwarded contract of this function.
        let text = unsafe { str_arg(text, "text") }?;
        let path = if path.is_null() {
            "scenario.toml"
        } else {
            // SAFETY: forwarded contract of this function.
            unsafe { str_arg(path, "path") }?
        };
        check_ptr(out, "out")?; // before building: a refused `out` would leak the handle
        let s = HficScenario::new(Scenario::parse(text, Path::new(path))?)?;
        // SAFETY: forwarded contract of this function.
        unsafe { write_out(out, into_handle(s), "out") }
    })
}

/// Free a scenario (NULL: nothing).
///
/// # Safety
/// `scenario` is NULL or a handle from this library not destroyed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_scenario_destroy(scenario: *mut HficScenario) {
    // SAFETY: forwarded contract of this function.
    guard_value((), || unsafe { drop_handle(scenario) });
}

/// The scenario's short name (owned by the handle), or NULL if `scenario` is NULL.
///
/// # Safety
/// `scenario` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_scenario_name(scenario: *const HficScenario) -> *const c_char {
    guard_value(std::ptr::null(), || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(scenario, "scenario") }.map_or(std::ptr::null(), |s| s.name.as_ptr())
    })
}

/// Simulated time of the scenario's run [s] (its `duration`), or NaN if `scenario` is NULL.
///
/// # Safety
/// `scenario` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_scenario_duration(scenario: *const HficScenario) -> f64 {
    guard_value(f64::NAN, || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(scenario, "scenario") }.map_or(f64::NAN, |s| s.scenario.duration)
    })
}

/// The control period [s] (the plant's `rates.control_hz`), or NaN if `scenario` is NULL.
///
/// # Safety
/// `scenario` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_scenario_control_period(scenario: *const HficScenario) -> f64 {
    guard_value(f64::NAN, || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(scenario, "scenario") }.map_or(f64::NAN, |s| s.scenario.plant.rates.control_period())
    })
}

/// Number of joints nv of the robot, or 0 if `scenario` is NULL.
///
/// # Safety
/// `scenario` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_scenario_nv(scenario: *const HficScenario) -> usize {
    guard_value(0, || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(scenario, "scenario") }.map_or(0, |s| s.built.plant_model.nv())
    })
}

/// Number of laws in the scenario, or 0 if `scenario` is NULL.
///
/// # Safety
/// `scenario` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_scenario_law_count(scenario: *const HficScenario) -> usize {
    guard_value(0, || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(scenario, "scenario") }.map_or(0, |s| s.law_names.len())
    })
}

/// The name of law `index` (file order; owned by the handle), or NULL if out of range.
///
/// # Safety
/// `scenario` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hfic_scenario_law_name(
    scenario: *const HficScenario,
    index: usize,
) -> *const c_char {
    guard_value(std::ptr::null(), || {
        // SAFETY: forwarded contract of this function.
        unsafe { handle(scenario, "scenario") }
            .ok()
            .and_then(|s| s.law_names.get(index))
            .map_or(std::ptr::null(), |n| n.as_ptr())
    })
}
