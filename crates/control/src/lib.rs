//! # control — impedance, conventional force and hybrid force-impedance laws
pub mod controller;
pub mod error;

pub use controller::{ControlInput, Controller, Diagnostics};
pub use error::{ControlError, Result};
