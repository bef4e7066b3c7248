//! The controller a scenario runs on a robot (`hfic robot run`, the `hfic-franka` crate).
//!
//! [`robot_controller`] is the one place that decides what runs in the robot's torque
//! callback: today the scenario's law as the simulator runs it (with its activation, if the
//! law has one); a supervisor (guards, F/T pipeline, task phases) wraps it here, so every robot
//! adapter gets it from the same call.

use control::Controller;

use crate::scenario::{Built, LawSpec, Scenario, ScenarioError};

/// The controller of law `law` of `scenario` for a robot, on the models of `built` (whose
/// controller model a robot adapter replaces by the robot's own).
///
/// # Errors
/// [`ScenarioError::Build`] when the law cannot be built on `built`.
pub fn robot_controller(
    scenario: &Scenario,
    built: &Built,
    law: &LawSpec,
) -> Result<Box<dyn Controller>, ScenarioError> {
    scenario.make_controller(built, law, 1.0)
}
