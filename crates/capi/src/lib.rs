//! # hfic-capi — the C interface (`libhfic.so` / `libhfic.a`, header `include/hfic.h`)
//!
//! The laws of the `control` crate and the simulated LWR IV+ of `lwr-sim`, built from a
//! scenario file, for C and C++ programs (ros2_control controllers, libfranka loops): opaque
//! handles (`HficScenario`, `HficController`, `HficSimulator`), C structs that mirror
//! `control::Diagnostics` and `control::Tuning`, integer status codes ([`HficStatus`]) and the
//! message of the last failure per thread (`hfic_last_error_message`). The same things as the
//! Python bindings (`crates/py`), in the same way; see `docs/c-api.md`.
//!
//! Every entry point runs inside `catch_unwind` (a panic is `HFIC_ERR_PANIC`, never an unwind
//! into C), checks its pointers for null and its lengths against the handle's `nv`, and
//! allocates nothing on the per-tick paths (`hfic_controller_step`, `hfic_simulator_sense`,
//! `apply`, `record`, `integrate`; see the counting-allocator test in `src/tests/no_alloc.rs`).
//!
//! Modules: `error` (status codes, the last error, the `catch_unwind` guard), `ffi` (the only
//! pointer-to-reference conversions), `types` (the C structs), `scenario`, `controller`,
//! `simulator` (one handle each).

// An FFI crate cannot be written without `unsafe`: `#[unsafe(no_mangle)]` exports and raw
// pointers from C. The workspace denies `unsafe_code`; this crate alone allows it, keeps each
// unsafe block to one pointer conversion in `ffi` (or a forwarded call to it) and requires a
// SAFETY comment on every block.
#![allow(unsafe_code)]
#![deny(clippy::undocumented_unsafe_blocks, unsafe_op_in_unsafe_fn)]

mod controller;
mod error;
mod ffi;
mod scenario;
mod simulator;
mod types;

#[cfg(test)]
mod tests;

pub use controller::{
    HficController, hfic_controller_create, hfic_controller_destroy, hfic_controller_diagnostics,
    hfic_controller_from_file, hfic_controller_get_tuning, hfic_controller_name, hfic_controller_nv,
    hfic_controller_reset, hfic_controller_set_tuning, hfic_controller_step,
};
pub use error::{HficStatus, hfic_last_error_message, hfic_status_name};
pub use scenario::{
    HficScenario, hfic_scenario_control_period, hfic_scenario_destroy, hfic_scenario_duration,
    hfic_scenario_from_toml, hfic_scenario_law_count, hfic_scenario_law_name, hfic_scenario_load,
    hfic_scenario_name, hfic_scenario_nv,
};
pub use simulator::{
    HficSimulator, hfic_simulator_apply, hfic_simulator_create, hfic_simulator_destroy,
    hfic_simulator_integrate, hfic_simulator_log_len, hfic_simulator_nv, hfic_simulator_record,
    hfic_simulator_record_diagnostics, hfic_simulator_sense, hfic_simulator_start, hfic_simulator_ticks,
    hfic_simulator_time, hfic_simulator_write_log,
};
pub use types::{
    HficDiagnostics, HficForceGains, HficForceTerms, HficImpedanceGains, HficSensed, HficTuning,
};

/// The library's version ("0.1.0"), static, NUL-terminated.
#[unsafe(no_mangle)]
pub extern "C" fn hfic_version() -> *const std::ffi::c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}
