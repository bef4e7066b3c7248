//! The crate's error type: every reason a run refuses to start or stops, in the user's terms.

use std::path::PathBuf;

/// Why a robot run did not start, or stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RobotError {
    /// The scenario has no `[robot]` table.
    #[error("{path}: no [robot] table: say which robot to run on (kind = \"franka\", address = \"…\")")]
    NoRobot {
        /// The scenario file.
        path: String,
    },
    /// The scenario has no law of that name.
    #[error("{path}: no law named `{name}` (laws: {available})")]
    UnknownLaw {
        /// The scenario file.
        path: String,
        /// The name asked for.
        name: String,
        /// The laws the scenario has, comma separated.
        available: String,
    },
    /// A scenario feature the robot run does not support.
    #[error("{path}: key `{key}` is not supported on a robot: {why}")]
    Unsupported {
        /// The scenario file.
        path: String,
        /// The key.
        key: String,
        /// Why.
        why: String,
    },
    /// The scenario could not be loaded or built.
    #[error(transparent)]
    Scenario(#[from] hfic_repro::scenario::ScenarioError),
    /// The robot could not be reached or answered with an error (franka-rs).
    #[error("robot at {address}: {source}")]
    Robot {
        /// The address.
        address: String,
        /// What franka-rs reported.
        #[source]
        source: franka::FrankaError,
    },
    /// The robot's own model (`GetRobotModel`) could not be loaded.
    #[error("the model the robot serves (GetRobotModel) is not a valid URDF: {0}")]
    RobotModel(#[source] rbd::RbdError),
    /// The scenario's model and the robot's own differ.
    #[error(
        "the scenario's model ({scenario_urdf}) is not the robot's: {what} \
         (scenario {scenario}, robot {robot}); use the URDF the robot serves, `hfic robot run` \
         writes it to robot_model.urdf in the output folder"
    )]
    ModelMismatch {
        /// The scenario's URDF.
        scenario_urdf: String,
        /// What differs (e.g. "joint 4 (joint4): upper position limit").
        what: String,
        /// The scenario model's value.
        scenario: String,
        /// The robot model's value.
        robot: String,
    },
    /// The start pose q0 lies outside a joint's limits (or closer to them than the margin).
    #[error(
        "start pose: q0[{index}] = {value} rad for joint `{joint}` is outside its limits \
         [{lower}, {upper}] rad less the margin {margin} rad (`robot.limit_margin`)"
    )]
    StartOutOfLimits {
        /// Joint index.
        index: usize,
        /// Joint name.
        joint: String,
        /// q0 of that joint.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
        /// The margin.
        margin: f64,
    },
    /// The tool at q0 is inside the surface or farther from it than the law should approach.
    #[error(
        "start pose: the tool at q0 is {distance:.4} m from the surface (Φ); it must start outside \
         the surface and at most {max} m from it (`robot.max_approach`): move q0 or the surface"
    )]
    StartOutOfReach {
        /// Φ(q0) \[m\] (negative: inside).
        distance: f64,
        /// `robot.max_approach` \[m\].
        max: f64,
    },
    /// The robot did not reach q0 with the move before the run.
    #[error("the move to q0 ended {error:.4} rad from it (joint `{joint}`): the robot did not follow")]
    StartNotReached {
        /// Joint name.
        joint: String,
        /// The largest remaining error \[rad\].
        error: f64,
    },
    /// The robot reports an error state before the run.
    #[error("the robot is in an error state ({errors}): recover it (automatic error recovery) first")]
    RobotInError {
        /// The active error flags.
        errors: String,
    },
    /// The controller failed in the torque callback (the motion was stopped).
    #[error("controller `{law}` failed at t = {t:.3} s: {source}")]
    Controller {
        /// The law.
        law: String,
        /// Run time \[s\].
        t: f64,
        /// The law's error.
        #[source]
        source: control::ControlError,
    },
    /// The command would have been non-finite (the motion was stopped, nothing sent).
    #[error("the torque command of joint {joint} is not finite at t = {t:.3} s (the motion was stopped)")]
    NonFiniteCommand {
        /// Joint index.
        joint: usize,
        /// Run time \[s\].
        t: f64,
    },
    /// The controller stalled: the robot's time moved on by more than `robot.max_gap` between
    /// two callbacks (the callback blocked or overran).
    #[error(
        "the controller stalled at t = {t:.3} s: {gap:.3} s of robot time passed between two \
         callbacks (limit {limit} s, `robot.max_gap`); the motion was stopped"
    )]
    Stalled {
        /// Run time of the late callback \[s\].
        t: f64,
        /// The gap \[s\].
        gap: f64,
        /// `robot.max_gap` \[s\].
        limit: f64,
    },
    /// The motion ended with a robot error (reflex, limit violation, lost connection).
    #[error("the robot stopped the motion at t = {t:.3} s: {source}")]
    Aborted {
        /// Run time of the last callback \[s\].
        t: f64,
        /// What franka-rs reported.
        #[source]
        source: franka::FrankaError,
    },
    /// Writing the outputs failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// An error of the dynamics layer outside the callback.
    #[error(transparent)]
    Rbd(#[from] rbd::RbdError),
    /// An error of the contact geometry outside the callback.
    #[error(transparent)]
    Constraint(#[from] constraints::ConstraintError),
    /// An error of the control layer outside the callback (observer set-up).
    #[error(transparent)]
    Control(#[from] control::ControlError),
}

/// Shorthand for `Result<T, RobotError>`.
pub type Result<T> = std::result::Result<T, RobotError>;
