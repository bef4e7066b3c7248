//! What a law needs to run on a robot: [`Supervisor`] wraps a shipped law with
//! - the **force pipeline** ([`ft`]): sensor frame → tool, payload compensation with gravity
//!   from the current orientation, taring without a jump, spike rejection, a low-pass filter,
//!   the mapping to the pressing force the laws expect; the same stages for the momentum
//!   observer's τ^ext;
//! - the **guards** ([`guards`]): braking before the joint position and velocity limits, the
//!   torque and torque-rate limits, a maximum contact force, non-finite or stale input → the
//!   safe command (gravity with joint damping), never a NaN to the motors;
//! - the **task phases** ([`Phase`]): approach from free space at a bounded speed, contact
//!   detection, the blend into the force law (the paper's activation), tracking, lift-off and
//!   retreat; a lost contact → re-approach at the bounded speed, or retreat;
//! - **bumpless online changes** of the gains, the F_des level and the path speed, ramped.
//!
//! Every guard is on by default with the documented values of [`SupervisorConfig`]; every
//! phase change, fault and guard that switches on is an [`Event`] and shows in
//! [`crate::Diagnostics::robot`] (the simulator's log columns `phase` and `guard_flags`). No
//! allocation per tick. Nothing here knows a robot's protocol: the `hfic-franka` crate and
//! the simulator drive it through [`crate::Controller`].

pub mod config;
pub mod events;
pub mod ft;
pub mod guards;
mod phases;
mod ramp;
mod supervisor;

pub use config::{FtConfig, GuardConfig, LostContact, PhaseConfig, RampConfig, SupervisorConfig};
pub use events::{Event, EventKind, EventLog, Fault, GuardFlags, Phase};
pub use ft::{FtOutput, FtPipeline, FtSource};
pub use guards::{Guards, JointLimits};
pub use supervisor::Supervisor;
