//! The generalized-momentum observer and its mapping to F_Φ, re-exported from
//! [`control::observer`], where it lives so that a robot adapter can use it without the
//! simulator. The simulator feeds it the exact torque integral of its plant
//! ([`crate::sensors`]).

pub use control::observer::*;
