//! # hfic — hybrid force-impedance control for fast end-effector motions
//!
//! Umbrella crate of the workspace that turns Iskandar, Ott, Albu-Schäffer, Siciliano and
//! Dietrich, *Hybrid Force-Impedance Control for Fast End-Effector Motions*, IEEE RA-L 2023,
//! into reusable Rust crates. It re-exports them and hosts the examples, integration tests and
//! benchmarks.
//!
//! - [`rbd`]: URDF model, kinematics, Jacobians, RNEA, CRBA, Coriolis matrix, ABA.
//! - [`constraints`]: surface contact constraints Φ, J_Φ, J̇_Φq̇ and free surface coordinates.
//! - [`nullspace`]: dynamically consistent projectors and the extended Jacobian (eq. 9–12).
//! - [`control`]: impedance (eq. 3–4), conventional force law (eq. 5–6), proposed law (eq. 14–20).
//! - [`lwr_sim`]: flexible-joint LWR IV+ plant, torque loop, contact, sensors.
//! - [`scenario`], [`reproduce`], [`metrics`], [`plot`]: the paper's reproduction.
//! - [`conformance`]: evaluation in the JSON format of the Pinocchio oracle, for cross-checks.

pub use constraints;
pub use control;
pub use lwr_sim;
pub use nullspace;
pub use rbd;

// The README's examples compile and run as doctests of this crate.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

pub mod conformance;
pub mod metrics;
pub mod plot;
pub mod reproduce;
pub mod scenario;
