//! # hfic-franka — the laws on a Franka Research 3
//!
//! Runs any law of a scenario (the proposed `hybrid`, the `conventional`, the `impedance`) in
//! the robot's 1 kHz torque callback through [franka-rs](https://docs.rs/franka-rs) 0.4 (a
//! pure-Rust libfranka client, FCI v10), on the real FR3 or on `franka-sim` (a MuJoCo FR3 that
//! speaks the same protocol).
//!
//! What a run does ([`run::run`], the `hfic robot run` command):
//! 1. connects with `RealtimeConfig::Ignore`: the callback runs at normal priority (this
//!    project is tested on machines without a `PREEMPT_RT` kernel; on a real arm use a
//!    realtime kernel, where the same code runs unchanged, and watch the report's lost cycles
//!    and tick times);
//! 2. asks the robot for its URDF (`GetRobotModel`, which franka-rs and franka-sim both
//!    support) and loads it through `rbd`; the scenario's own model must be the same robot
//!    ([`checks::check_models`]: joints, axes, placements, limits, masses, inertias), and the
//!    law then runs on the robot's model with the scenario's tool frame
//!    ([`checks::robot_built`]);
//! 3. refuses to start when q0 is outside the joint limits less a margin, or the tool at q0 is
//!    inside the surface or too far from it ([`checks`]), or the robot is in an error state;
//! 4. moves to q0 in joint position control, then runs the law from
//!    [`hfic_repro::robot::robot_controller`] (the one call that builds what runs on a robot);
//! 5. each callback: the contact force from the project's momentum observer on the measured
//!    τ_J ([`estimator`]; franka-sim reports no external force), the law's τ (gravity
//!    included), the command τ − g(q) (the robot compensates gravity itself in torque mode),
//!    limited to 1000 Nm/s per joint (the FR3's torque-rate limit; a faster change aborts the
//!    motion with `controller_torque_discontinuity`), a final finiteness check, and a log row
//!    ([`log`], the project's CSV column names and units);
//! 6. stops the motion with a typed [`RobotError`] when the law fails, a command is not
//!    finite, or the robot time jumped by more than `robot.max_gap` between two callbacks (a
//!    stalled controller; [`run::Stall`] injects one for tests).

// The README's example compiles as a doctest of this crate (no_run: it needs a robot).
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

pub mod checks;
pub mod error;
pub mod estimator;
pub mod log;
pub mod run;

pub use error::{Result, RobotError};
pub use run::{RunOptions, RunReport, Stall, run};
