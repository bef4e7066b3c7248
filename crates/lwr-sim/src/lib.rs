//! # lwr-sim — flexible-joint LWR IV+ plant for hybrid force-impedance control
//!
//! The plant side of Iskandar, Ott, Albu-Schäffer, Siciliano, Dietrich, *Hybrid
//! Force-Impedance Control for Fast End-Effector Motions*, IEEE RA-L 2023, Sec. IV: a
//! torque-controlled DLR-KUKA LWR IV+ with elastic joints, a 3 kHz joint torque loop under a
//! 1 kHz Cartesian controller, rigid or compliant (wool-pad) contact of the tool with a surface,
//! and force sensing by the true force, an F/T sensor model or the momentum observer.
//!
//! Flow: an [`rbd::Model`] + a tool frame + a [`constraints::Surface`] + a [`PlantConfig`] →
//! [`Simulator::new`] (validates, allocates) → [`Simulator::run`] with any
//! `&mut dyn` [`Controller`] → [`Log`] (struct of arrays, [`Log::write_csv`]). For a
//! hand-driven loop: [`Simulator::start`], then [`Simulator::tick`] per control period, or,
//! for a controller outside this crate, the stepping API [`Simulator::sense`] →
//! [`Simulator::input`] → (your τ) → [`Simulator::apply`] → [`Simulator::record`] →
//! [`Simulator::integrate`] (MuJoCo's `mj_step1` / `mj_step2`); no allocation per tick.
//!
//! ## Modules (one concern each)
//! | module | content |
//! |---|---|
//! | [`plant`] | link dynamics (rbd), elastic joints, motor friction, energy |
//! | [`torque_loop`] | DLR joint torque controller τ_m = u + K_T(u − τ_J) − K_Sτ̇_J (+ τ̂_f) |
//! | [`integrator`] | integration in one place: fixed-step RK4 (the reference), the semi-implicit step (the default), the rigid contact's events located inside a step; selected by `rates.integrator` |
//! | [`contact`] | compliant pad force, rigid contact λ, impact |
//! | [`sensors`] | F/T sensor model, joint torque sensor, measurement delay, the dispatch on the selected force sensor |
//! | [`observer`] | generalized-momentum observer and its mapping to F_Φ |
//! | [`log`] | the per-tick log: one table of columns ([`COLUMNS`]), CSV export |
//! | [`config`] | serde configuration with documented defaults and key-naming validation |
//! | [`sim`] | the simulator: start states, the tick's stages as a stepping API (`sense` → `apply` → `record` → `integrate`), whole runs |
//! | [`error`] | [`SimError`] |
//!
//! ## Model and notation
//! | symbol | meaning | where |
//! |---|---|---|
//! | q, q̇ | link positions and velocities | [`PlantState::q`] |
//! | θ, θ̇ | motor positions/velocities, link side | [`PlantState::theta`] |
//! | M, C, g | link inertia, Coriolis matrix, gravity (rbd) | [`plant`] |
//! | K, D, B | joint stiffness, damping, reflected rotor inertia | [`config::FlexibleJoints`] |
//! | τ_J = K(θ − q) + D(θ̇ − q̇) | joint (torque-sensor) torque | [`Log::tau_j`] |
//! | τ_m | motor torque (link side) from the torque loop | [`TorqueLoop::tau_m`] |
//! | τ_d | the 1 kHz command, after the effort clamp | [`Log::tau_d`] |
//! | τ_f = F_Vθ̇ + F_S tanh(θ̇/v_s) | motor friction | [`config::FrictionConfig`] |
//! | Φ, J_Φ, J̇_Φq̇ | constraint, its Jacobian and derivative term (constraints crate) | [`Log::phi`] |
//! | λ, f_n | pressing force F_Φ^ext (rigid, compliant) | [`Log::f_true`] |
//! | r, K_O | momentum-observer residual and gain | [`observer`] |
//!
//! Equations: link side M(q)q̈ + C q̇ + g = τ_J + τ^ext; motor side B θ̈ + τ_J = τ_m − τ_f
//! (sheet §3, P9); rigid joints take τ_J = τ_d (ideal torque source, Simulation #1).
//!
//! ## Conventions
//! - SI units; gravity from the model (rbd's default (0, 0, −9.81) m/s²).
//! - Jacobians [linear; angular], world axes at the frame origin (rbd's LOCAL_WORLD_ALIGNED).
//! - Φ > 0 outside the surface, n outward, J_Φ = nᵀJ_p. F^ext is the force the robot exerts on
//!   the environment (positive normal component = pressing), τ^ext = −Jᵀ F^ext (eq. 2). The
//!   force passed to the controller as `ControlInput::f_phi_ext` is the pressing force
//!   (λ or f_n, ≥ 0); `f_x_ext` and `f_v_ext` are not provided (`None`).
//! - Rates: control 1 kHz, torque loop 3 kHz (paper Sec. IV); the plant is integrated by the
//!   semi-implicit step at 3 kHz (6 kHz with rigid joints), or by RK4 at 6 kHz with the rigid
//!   contact or when selected ([`config::RatesConfig`], [`config::Integrator`]).
//!
//! Sources of numbers: P1..P20 are the source keys listed in the crate's `SOURCES.md` (shipped
//! with the package), which also says what "sheet §n" refers to; every default is listed with
//! its source in [`config`].

// The README's example compiles and runs as a doctest of this crate.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

// The crates of the API (model, surface, vectors), at the versions the types are built with.
pub use constraints;
pub use nalgebra;
pub use rbd;

pub mod config;
pub mod contact;
pub mod error;
pub mod integrator;
pub mod log;
pub mod observer;
pub mod plant;
pub mod sensors;
pub mod sim;
pub mod torque_loop;

pub use config::{
    CompliantContact, ContactConfig, ContactModel, FlexibleJoints, ForceTorqueSensor, FrictionConfig,
    Integrator, JointsConfig, LimitsConfig, ObserverConfig, ObserverMapping, PerJoint, PlantConfig,
    RatesConfig, RigidContact, SensorConfig, TorqueLoopConfig,
};
// The controller interface the simulator calls (its signatures use these items).
pub use control::{ControlError, ControlInput, Controller, Diagnostics};
pub use error::{Result, SimError};
pub use log::{COLUMNS, Column, ColumnData, ColumnKind, ImpactEvent, Log, Row, RunSummary};
pub use plant::{ContactSample, Energy, PlantParams, PlantState};
pub use sim::{PartialRun, Simulator, run_ticks};
pub use torque_loop::TorqueLoop;
