//! The documented bounds of scenario values (docs/errors-and-limits-scenarios.md). A value
//! beyond one is a [`ScenarioError::TooLarge`](super::ScenarioError::TooLarge) naming its key; a
//! non-finite or wrongly signed value a [`ScenarioError::Invalid`](super::ScenarioError::Invalid).

/// Longest `duration` \[s\].
pub const MAX_DURATION: f64 = 3600.0;
/// Most `[[laws]]` of one scenario.
pub const MAX_LAWS: usize = 32;
/// Most `sweep.speeds`.
pub const MAX_SWEEP_POINTS: usize = 64;
/// Most integrator steps of a whole scenario (every law, once and at every sweep speed).
pub const MAX_TOTAL_STEPS: f64 = 5e8;
/// Largest `sweep.speeds` factor.
pub const MAX_SPEED_FACTOR: f64 = 100.0;
/// Largest |force| of `reference.force` and the activation thresholds \[N\].
pub const MAX_FORCE: f64 = 1e4;
/// Largest |length| of positions, radii, offsets and path sizes \[m\].
pub const MAX_LENGTH: f64 = 100.0;
/// Largest |angle| of `q0`, `rpy`, `yaw`, phases \[rad\].
pub const MAX_ANGLE: f64 = 1e3;
/// Largest |rate| of a cruise timing \[1/s\] and |ratio| of a Lissajous path.
pub const MAX_RATE: f64 = 1e3;
/// Largest |s| of a quintic or oscillating timing.
pub const MAX_PATH_PARAMETER: f64 = 1e6;
/// Most steps of a `steps` force profile.
pub const MAX_FORCE_STEPS: usize = 10_000;
/// Largest impedance or force-feedback gain (SI units).
pub const MAX_GAIN: f64 = 1e7;
/// Largest damping ratio `zeta`.
pub const MAX_DAMPING_RATIO: f64 = 100.0;
/// Largest `model.controller_inertia_scale`.
pub const MAX_INERTIA_SCALE: f64 = 10.0;
/// Largest entry of `model.controller_armature` \[kg·m²\].
pub const MAX_ARMATURE: f64 = 1e3;
/// Largest `surface.scale` of a mesh file (file units to m).
pub const MAX_MESH_SCALE: f64 = 1e3;
